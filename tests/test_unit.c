/* Unit tests of the fluid components against closed forms. */
#include <string.h>

#include "fluid/network.h"
#include "fluid/valve.h"
#include "core/xxh64.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"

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

/* Sharp-edged orifice: the laminar branch is the closed form of Wuest (Merritt, Hydraulic Control
 * Systems, sec. 3.3: Cd = delta sqrt(Re), delta = 0.2, i.e. Q = pi d^3 dp / (50 mu) for a round
 * hole of diameter d), the turbulent branch is Eq. 3, they cross at Re = (Cd/delta)^2, and the law
 * is odd and strictly increasing. Nothing in it is a numerical parameter. */
void test_orifice_regularisation(void) {
    ih_fluid_def f = def_suspension_default().fluid;
    const double d = 4e-3, a = M_PI * d * d / 4, mu = f.mu_Pa_s, rho = f.rho_kg_per_m3, Cd = f.Cd;
    double dpt = fl_orifice_K(&f) / a; /* transition pressure */
    for (double dp = 1e-3 * dpt; dp < 1e8; dp *= 1.7)
        CHECK_NEAR(fl_orifice_flow(&f, a, -dp), -fl_orifice_flow(&f, a, dp), 1e-18);
    double lam = 1e-4 * dpt; /* laminar: Q = pi d^3 dp / (50 mu) */
    CHECK_REL(fl_orifice_flow(&f, a, lam), M_PI * d * d * d * lam / (50.0 * mu), 1e-7);
    double tur = 1e4 * dpt; /* turbulent: Eq. 3 */
    CHECK_REL(fl_orifice_flow(&f, a, tur), Cd * a * sqrt(2.0 * tur / rho), 1e-7);
    /* the two asymptotes meet where the turbulent jet's Reynolds number is (Cd / delta)^2 */
    double v = Cd * sqrt(2.0 * dpt / rho), re = rho * v * d / mu;
    CHECK_REL(re, (Cd / 0.2) * (Cd / 0.2), 1e-9);
    /* viscosity enters the laminar branch only: 4x the viscosity, 1/4 the laminar flow */
    ih_fluid_def g = f;
    g.mu_Pa_s *= 4;
    CHECK_REL(fl_orifice_flow(&g, a, lam / 100), 0.25 * fl_orifice_flow(&f, a, lam / 100), 1e-6);
    CHECK_REL(fl_orifice_flow(&g, a, 1e6 * dpt), fl_orifice_flow(&f, a, 1e6 * dpt), 1e-5);
    double prev = -1e9;
    for (double p = -5e6; p <= 5e6; p += 997.0) {
        double q = fl_orifice_flow(&f, a, p);
        CHECK(q > prev);
        prev = q;
    }
    /* the slopes against central differences, across the transition */
    for (double p = -30 * dpt; p < 30 * dpt; p += 0.37 * dpt) {
        double qp, qa, h = 1e-6 * (fabs(p) + dpt), ha = 1e-7 * a;
        fl_orifice_slopes(&f, a, p, &qp, &qa);
        CHECK_REL(qp, (fl_orifice_flow(&f, a, p + h) - fl_orifice_flow(&f, a, p - h)) / (2 * h), 1e-6);
        double fd = (fl_orifice_flow(&f, a + ha, p) - fl_orifice_flow(&f, a - ha, p)) / (2 * ha);
        CHECK_NEAR(qa, fd, 1e-6 * fabs(fd) + 1e-15);
    }
    /* the valve inverse gives back the pressure difference */
    ih_valve_def vv = test_valve();
    double q = fl_valve_flow(&vv, &f, 1.2e6);
    CHECK_REL(fl_valve_dp(&vv, &f, q), 1.2e6, 1e-6);
}

static def_suspension twin_gas_def(void) {
    def_suspension d = def_suspension_default();
    for (int c = 0; c < T_NS; c++) {
        ih_strut_def *s = &d.strut[c];
        s->type = IH_STRUT_A;
        s->A1_m2 = 6e-3; s->A3_m2 = 2e-3;
        s->V10_m3 = 1e-3; s->V20_m3 = 1e-3; s->V30_m3 = 8e-4; s->V40_m3 = 1e-3;
        s->p0_Pa = 5e6; s->p3_Pa = 3e6;
        s->a12.bleed_m2 = 2e-5;
    }
    return d;
}

/* Polytropic gas node (strut A annulus): its pressure is p_abs V^n = const at any stroke (closed
 * form); and integrating the inventories through a stroke with valve flows keeps every static
 * group's oil to rounding (the network's rates are a conservation law). */
void test_polytropic_node(void) {
    def_suspension d = twin_gas_def();
    fl_network net;
    char err[256];
    int line;
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    int g = net.chamber[IH_FL][3];
    double v[FL_MAX_NODES], p[FL_MAX_NODES], zero[IH_MAX_STATION] = { 0 };
    for (int i = 0; i < net.nnode; i++) v[i] = fl_node_inventory(&net, &net.node[i], net.node[i].p_design_Pa, zero);
    for (double x = -0.08; x <= 0.08; x += 0.004) {
        double defl[IH_MAX_STATION] = { x, 0, 0, 0 };
        CHECK(fl_pressures(&net, v, defl, p, NULL) == 0);
        double V = 8e-4 + 2e-3 * x;
        CHECK_REL(p[g], (3e6 + IH_PATM_PA) * pow(8e-4 / V, 1.4) - IH_PATM_PA, 1e-12);
    }
    /* RK4 through a rebound stroke of 8 cm over 1 s */
    double k[4][FL_MAX_NODES], q[1] = { 0 }, dq[1], tmp[FL_MAX_NODES], oil0 = 0, oil = 0;
    for (int i = 0; i < net.nnode; i++) oil0 += v[i];
    const double T = 1.0, amp = -0.08, w = M_PI, h = T / 2000;
    for (int st = 0; st < 2000; st++) {
        for (int j = 0; j < 4; j++) {
            double tt = st * h + (j == 0 ? 0 : (j == 3 ? h : 0.5 * h));
            double defl[IH_MAX_STATION] = { amp * sin(w * tt), 0, 0, 0 };
            for (int i = 0; i < net.nnode; i++) tmp[i] = v[i] + (j == 0 ? 0 : (j == 3 ? h : 0.5 * h)) * k[j > 0 ? j - 1 : 0][i];
            CHECK(fl_pressures(&net, tmp, defl, p, NULL) == 0);
            fl_network_rates(&net, p, q, k[j], dq, NULL);
        }
        for (int i = 0; i < net.nnode; i++) v[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    }
    for (int i = 0; i < net.nnode; i++) oil += v[i];
    CHECK_NEAR(oil, oil0, 1e-15 * oil0);
}

static int same_group(const fl_network *n, int ca, int pa, int cb, int pb) {
    return n->node[n->chamber[ca][pa]].group == n->node[n->chamber[cb][pb]].group;
}

/* Network assembly from the shipped U1 and C1 files: counts and which chambers join. */
void test_network_u1_c1(void) {
    def_suspension d;
    fl_network net;
    char err[256];
    int line;
    CHECK(ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &d) == IH_OK);
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    CHECK(net.nnode == 8); /* the open a13 passage makes bore and annulus one oil space (Eq. 19) */
    CHECK(net.nedge == 4); /* a12 per strut */
    CHECK(net.ngroup == 4);
    CHECK(net.chamber[IH_FL][1] == net.chamber[IH_FL][3]);
    for (int c = 0; c < T_NS; c++) {
        CHECK(same_group(&net, c, 1, c, 2) && same_group(&net, c, 1, c, 3));
        CHECK(!same_group(&net, c, 1, (c + 1) % 4, 1));
    }
    CHECK(ih_suspension_load_src("models/suspensions/C1.ini", NULL, NULL, 0, &d) == IH_OK);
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
    for (int c = 0; c < T_NS; c++) d.strut[c].p3_Pa = d.strut[c].p0_Pa;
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

/* XXH64 (src/core/xxh64.c, the MANIFEST's content hash) against the reference implementation:
 * the values below are xxhash.xxh64_intdigest of Debian's python3-xxhash 3.2.0 (the upstream C
 * library) on the bytes (131 i + 7) mod 256, every length across the 4-, 8- and 32-byte steps,
 * the empty and "abc" vectors of the specification, a nonzero seed; and the same value whatever
 * the pieces the bytes arrive in. */
void test_xxh64_reference(void) {
    static const struct { size_t n; unsigned long long seed, want; } v[] = {
        { 0, 0, 0xef46db3751d8e999ULL }, { 1, 0, 0xa96c7f0ce858bbb7ULL }, { 3, 0, 0xbed43740ee6332bbULL },
        { 4, 0, 0xfa212ae44b3bb23dULL }, { 7, 0, 0x2744460dd675d2c0ULL }, { 8, 0, 0x994b676b71ce94ddULL },
        { 31, 0, 0x6711d55e306b5d8fULL }, { 32, 0, 0x07f7b8e3bc5d6e25ULL }, { 33, 0, 0x09f85eeb4e1cbe9fULL },
        { 63, 0, 0xb7c9968c066cb6a5ULL }, { 64, 0, 0x50d4159a0411632eULL }, { 100, 0, 0x9ddada11d3dc2d8fULL },
        { 1000, 0, 0x0bf0bdbcc82eb373ULL }, { 100, 2654435761ULL, 0x5766be6782b96389ULL },
    };
    unsigned char data[1000];
    for (int i = 0; i < 1000; i++) data[i] = (unsigned char)((i * 131 + 7) & 0xff);
    for (size_t k = 0; k < sizeof v / sizeof *v; k++) {
        core_xxh64 x;
        core_xxh64_init(&x, v[k].seed);
        core_xxh64_add(&x, data, v[k].n);
        CHECK_MSG(core_xxh64_end(&x) == v[k].want, "%zu bytes: %016llx, want %016llx", v[k].n,
                  (unsigned long long)core_xxh64_end(&x), v[k].want);
        core_xxh64_init(&x, v[k].seed); /* in pieces of 1, 5, 13, ... bytes */
        for (size_t at = 0, step = 1; at < v[k].n; at += step, step = step * 2 + 3)
            core_xxh64_add(&x, data + at, at + step <= v[k].n ? step : v[k].n - at);
        CHECK(core_xxh64_end(&x) == v[k].want);
    }
    core_xxh64 x;
    core_xxh64_init(&x, 0);
    core_xxh64_add(&x, "abc", 3);
    CHECK(core_xxh64_end(&x) == 0x44bc2cf5ad770999ULL);
}
