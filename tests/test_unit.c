/* Unit tests of the fluid components against closed forms. */
#include <string.h>

#include "fluid/network.h"
#include "fluid/valve.h"
#include "harness.h"
#include "ihsim/ihsim.h"

static ih_valve_def test_valve(void) {
    ih_valve_def v = { 1e-5, 1e-4, 1e-4, 3e5, 2e6, 3e5, 2e6 };
    return v;
}

/* Eq. 3: continuous and C1 at the cracking and full-open pressures; symmetric data, even area. */
void test_valve_area_continuity_symmetry(void) {
    ih_valve_def v = test_valve();
    const double eps = 1e-3;
    double pts[2] = { v.crack_comp_Pa, v.open_comp_Pa };
    for (int i = 0; i < 2; i++) {
        double p = pts[i];
        CHECK_NEAR(fl_valve_area(&v, p - eps), fl_valve_area(&v, p + eps), 1e-12);
        double s_lo = (fl_valve_area(&v, p - eps) - fl_valve_area(&v, p - 1e3)) / (1e3 - eps);
        double s_hi = (fl_valve_area(&v, p + 1e3) - fl_valve_area(&v, p + eps)) / (1e3 - eps);
        CHECK_NEAR(s_lo, s_hi, 1e-13); /* slope is ~0 on both sides: m^2/Pa */
    }
    CHECK_NEAR(fl_valve_area(&v, 0.0), v.bleed_m2, 1e-18);
    CHECK_NEAR(fl_valve_area(&v, 5e6), v.bleed_m2 + v.comp_m2, 1e-18);
    /* the midpoint of the opening: s = 1/2 gives half the valve area (s - sin(2 pi s)/(2 pi)) */
    CHECK_NEAR(fl_valve_area(&v, 0.5 * (v.crack_comp_Pa + v.open_comp_Pa)), v.bleed_m2 + 0.5 * v.comp_m2, 1e-15);
    for (double p = 0; p < 3e6; p += 1.7e4) CHECK_NEAR(fl_valve_area(&v, p), fl_valve_area(&v, -p), 1e-18);
    ih_valve_def w = v;
    w.reb_m2 = 2e-4;
    CHECK(fl_valve_area(&w, -3e6) > fl_valve_area(&w, 3e6));
}

/* Regularised orifice: odd, monotone, finite slope at zero, turbulent law for |dp| >> dp_lam. */
void test_orifice_regularisation(void) {
    const double a = 2e-5, Cd = 0.7, rho = 870, dl = 2e4;
    for (double dp = 1e2; dp < 1e7; dp *= 1.7)
        CHECK_NEAR(fl_orifice_flow(a, -dp, Cd, rho, dl), -fl_orifice_flow(a, dp, Cd, rho, dl), 1e-18);
    double dp = 100.0 * dl;
    CHECK_REL(fl_orifice_flow(a, dp, Cd, rho, dl), Cd * a * sqrt(2.0 * dp / rho), 1e-4);
    double h = 1e-3;
    double slope0 = (fl_orifice_flow(a, h, Cd, rho, dl) - fl_orifice_flow(a, -h, Cd, rho, dl)) / (2 * h);
    CHECK_REL(slope0, Cd * a * sqrt(2.0 / rho) / sqrt(dl), 1e-6);
    double prev = -1e9;
    for (double p = -5e6; p <= 5e6; p += 1e3) {
        double q = fl_orifice_flow(a, p, Cd, rho, dl);
        CHECK(q > prev);
        prev = q;
    }
    /* the valve inverse gives back the pressure difference */
    ih_valve_def v = test_valve();
    double q = fl_valve_flow(&v, 1.2e6, Cd, rho, dl);
    CHECK_REL(fl_valve_dp(&v, q, Cd, rho, dl), 1.2e6, 1e-6);
}

static ih_suspension_def twin_gas_def(void) {
    ih_suspension_def d = ih_suspension_default_def();
    for (int c = 0; c < IH_NCORNER; c++) {
        ih_strut_def *s = &d.strut[c];
        s->type = IH_STRUT_A;
        s->A1_m2 = 6e-3; s->A3_m2 = 2e-3;
        s->V10_m3 = 1e-3; s->V20_m3 = 1e-3; s->V30_m3 = 8e-4; s->V40_m3 = 1e-3;
        s->p0_Pa = 5e6; s->p3_Pa = 3e6;
        s->a12.bleed_m2 = 2e-5;
    }
    return d;
}

/* Polytropic gas node (strut A annulus): integrating the chamber balance reproduces
 * p_abs V^n = const for a prescribed stroke (closed form). */
void test_polytropic_node(void) {
    ih_suspension_def d = twin_gas_def();
    fl_network net;
    char err[256];
    int line;
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    int g = net.chamber[IH_FL][3];
    double p[FL_MAX_NODES], dp[FL_MAX_NODES], k[4][FL_MAX_NODES], q[1], dq[1];
    for (int i = 0; i < net.nnode; i++) p[i] = net.node[i].p_design_Pa;
    const double T = 1.0, amp = -0.08, w = M_PI; /* rebound stroke of 8 cm over 1 s */
    int N = 4000;
    double h = T / N;
    for (int s = 0; s < N; s++) {
        double t = s * h;
        double cs[3] = { t, t + 0.5 * h, t + h };
        double ptmp[FL_MAX_NODES];
        for (int st = 0; st < 4; st++) {
            double tt = cs[(st + 1) / 2];
            double defl[4] = { amp * sin(w * tt), 0, 0, 0 }, dd[4] = { amp * w * cos(w * tt), 0, 0, 0 };
            const double *pin = p;
            if (st > 0) {
                for (int i = 0; i < net.nnode; i++) ptmp[i] = p[i] + (st == 3 ? h : 0.5 * h) * k[st - 1][i];
                pin = ptmp;
            }
            fl_network_rates(&net, pin, q, defl, dd, dp, dq, NULL);
            memcpy(k[st], dp, sizeof dp);
        }
        for (int i = 0; i < net.nnode; i++) p[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    double defl = amp * sin(w * T);
    double V = 8e-4 + 2e-3 * defl;
    double closed = (3e6 + IH_PATM_PA) * pow(8e-4 / V, 1.4) - IH_PATM_PA;
    CHECK_REL(p[g], closed, 1e-6);
}

static int same_group(const fl_network *n, int ca, int pa, int cb, int pb) {
    return n->node[n->chamber[ca][pa]].group == n->node[n->chamber[cb][pb]].group;
}

/* Network assembly from the shipped U1 and C1 files: counts and which chambers join. */
void test_network_u1_c1(void) {
    ih_suspension_def d;
    fl_network net;
    char err[256];
    int line;
    CHECK(ih_suspension_load("models/suspensions/U1.ini", NULL, 0, &d) == IH_OK);
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    CHECK(net.nnode == 12);
    CHECK(net.nedge == 8); /* a12 and a13 per strut */
    CHECK(net.ngroup == 4);
    for (int c = 0; c < IH_NCORNER; c++) {
        CHECK(same_group(&net, c, 1, c, 2) && same_group(&net, c, 1, c, 3));
        CHECK(!same_group(&net, c, 1, (c + 1) % 4, 1));
    }
    CHECK(ih_suspension_load("models/suspensions/C1.ini", NULL, 0, &d) == IH_OK);
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    CHECK(net.nnode == 12);
    CHECK(net.nedge == 8); /* a12 per strut and four oil pipes; a13 closed */
    CHECK(net.ngroup == 4);
    CHECK(same_group(&net, IH_FL, 1, IH_RR, 3) && same_group(&net, IH_FL, 3, IH_RR, 1));
    CHECK(same_group(&net, IH_FR, 1, IH_RL, 3) && same_group(&net, IH_FR, 3, IH_RL, 1));
    CHECK(!same_group(&net, IH_FL, 1, IH_FL, 3) && !same_group(&net, IH_FL, 1, IH_FR, 1));
    int pipes = 0;
    for (int k = 0; k < net.nedge; k++) pipes += net.edge[k].kind == FL_EDGE_PIPE;
    CHECK(pipes == 4);
    /* gas X-coupling (C2 wiring) merges gas 4 with the opposite annulus: 8 nodes, 4 groups */
    d = twin_gas_def();
    for (int c = 0; c < IH_NCORNER; c++) d.strut[c].p3_Pa = d.strut[c].p0_Pa;
    int w[4][4] = { { IH_FL, 4, IH_RR, 3 }, { IH_FL, 3, IH_RR, 4 }, { IH_FR, 4, IH_RL, 3 }, { IH_FR, 3, IH_RL, 4 } };
    d.npipe = 4;
    for (int k = 0; k < 4; k++) {
        ih_pipe_def p = { w[k][0], w[k][1], w[k][2], w[k][3], 6.0, 0.02, 0, 0 };
        d.pipe[k] = p;
    }
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    CHECK(net.nnode == 8);
    CHECK(net.ngroup == 4);
    CHECK(net.chamber[IH_FL][4] == net.chamber[IH_RR][3]);
}
