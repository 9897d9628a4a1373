/* Physics that must hold by construction, each against an independent reference: conservation of
 * the oil (its mass per circuit is an invariant), reciprocity of the static compliance
 * (Maxwell-Betti), the roll gradient with tyre compliance against the hand formula, damping that
 * follows the fluid's viscosity, closed forms for the laws the suite did not pin down (stop ramp,
 * asymmetric valve, pipe inertance, tyre relaxation, laminar pipe loss), the measured tyre's
 * convergence and validity ranges, the VPI scale, and a continuity guard over every law. None of
 * the closed-form tests reads a shipped model file: their models are built here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/modes.h"
#include "analysis/props.h"
#include "fluid/network.h"
#include "fluid/pipe.h"
#include "fluid/seal.h"
#include "fluid/statics.h"
#include "fluid/valve.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "solver/sim.h"
#include "tyre/mf.h"
#include "vehicle/vehicle.h"

void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda, double *wr, double *wi,
            double *vl, const int *ldvl, double *vr, const int *ldvr, double *work, const int *lwork, int *info);

/* Mean of column col over the rows with t_s >= t0. */
static double mean_after(const th_csv *c, const char *col, double t0) {
    int k = th_csv_col(c, col), tc = th_csv_col(c, "t_s");
    double s = 0.0;
    long n = 0;
    for (long r = 0; r < c->nrow; r++)
        if (th_csv_at(c, r, tc) >= t0) { s += th_csv_at(c, r, k); n++; }
    return n ? s / (double)n : NAN;
}

/* After a disturbance and a long flat road the vehicle is back at its trim: every strut's mean
 * deflection over the last seconds equals its value at t = 0 (the static equilibrium is unique for
 * the oil each circuit holds). Before the oil became the state, the body sank 1.07 mm after
 * bump.ini + 30 s (the flows were volumes at the local density: a loss ~ dissipated work / beta). */
static void check_returns(const char *dir, double t0, double tol_m) {
    char path[1100];
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(!"trace readable"); return; }
    CHECK_MSG(fabs(mean_after(&c, "z_m", t0)) < tol_m, "%s: body %.3g m from its trim", dir, mean_after(&c, "z_m", t0));
    static const char *const d[4] = { "defl_fl_m", "defl_fr_m", "defl_rl_m", "defl_rr_m" };
    for (int k = 0; k < 4; k++) {
        double drift = mean_after(&c, d[k], t0) - th_csv_at(&c, 0, th_csv_col(&c, d[k]));
        CHECK_MSG(fabs(drift) < tol_m, "%s: %s drifted %.3g m", dir, d[k], drift);
    }
    th_csv_free(&c);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    double e = th_json_number(path, "oil_mass_error_rel_max");
    CHECK_MSG(e >= 0 && e < 1e-10, "%s: oil mass drift %.3g", dir, e);
}

void test_oil_conservation(void) {
    char cmd[1024], err[2048];
    const char *susp[2] = { "C1", "U1" };
    for (int i = 0; i < 2; i++) { /* bump.ini, then 30 s of flat road; the mean over the last 14 s
                                   * sees through the lightly damped, beating ring (0.1-0.5 mm) */
        char dir[64];
        snprintf(dir, sizeof dir, "conserve_bump_%s", susp[i]);
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set scenario.duration_s=34 --set output.step_s=0.005 "
                 "--set scenario.suspension=../models/suspensions/%s.ini", th_tmp(dir), susp[i]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        check_returns(th_tmp(dir), 20.0, 1e-5);
    }
    /* 2 km of ISO 8608 class C road at 60 km/h (flat before and after, 50 m fades), then 35 s */
    snprintf(cmd, sizeof cmd, "run scenarios/random_road.ini -o %s --set road.random_length_m=2010 "
             "--set road.random_taper_m=50 --set scenario.duration_s=155 --set output.step_s=0.01", th_tmp("conserve_road"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    check_returns(th_tmp("conserve_road"), 141.0, 5e-5);
}

/* ------------------------------------------------------------------ reciprocity */

static int load_sim(sim *S, const char *scenario, const char *susp_path) {
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    if (ih_scenario_load_src(scenario, NULL, 0, NULL, 0, &scn) != IH_OK || ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(susp_path ? susp_path : scn.suspension_path, NULL, NULL, 0, &s) != IH_OK)
        return -1;
    return sim_init(S, &v, &s, &scn);
}

/* Maxwell-Betti: the static compliance of the trimmed vehicle (loads on z, roll, pitch and the
 * four wheels) is symmetric, |C_ij - C_ji| <= 1e-7 sqrt(C_ii C_jj), for every shipped suspension.
 * The axle is a rigid beam whose strut points and tyre points are linked by one map and its
 * transpose; the old lever correction (forces mapped, kinematics not) broke this by ~14 %. */
void test_compliance_symmetry(void) {
    static const char *const names[] = { "U1", "U1bar", "U2", "U2bar", "U3", "U3bar", "U4", "U4bar", "C1", "C2",
                                         "C3", "C4", "C5", "C6", "C7", "C8", "C9", "C10", "C11", "C12", "C13",
                                         "C14", "C15", "C16", "C17", "C18" };
    static sim S;
    for (size_t k = 0; k < sizeof names / sizeof *names; k++) {
        char path[128];
        snprintf(path, sizeof path, "models/suspensions/%s.ini", names[k]);
        if (load_sim(&S, "scenarios/bump.ini", path) != 0) { CHECK_MSG(0, "%s: %s", names[k], ih_last_error()); continue; }
        double *y0 = calloc((size_t)S.L.n, sizeof *y0), C[T_NPOS][T_NPOS];
        CHECK(sim_trim(&S, y0) == 0);
        CHECK_MSG(sim_compliance(&S, y0, &C[0][0]) == 0, "%s: %s", names[k], ih_last_error());
        double worst = 0.0;
        for (int i = 0; i < T_NPOS; i++) {
            CHECK(C[i][i] > 0);
            for (int j = 0; j < T_NPOS; j++) worst = fmax(worst, fabs(C[i][j] - C[j][i]) / sqrt(fabs(C[i][i] * C[j][j])));
        }
        CHECK_MSG(worst < 1e-7, "%s: compliance asymmetry %.3g", names[k], worst);
        /* a unit load on one wheel moves the other wheel of its axle (the beam), not a wheel of the
         * other axle more than its own */
        CHECK(fabs(C[VH_ZU][VH_ZU + 1]) < C[VH_ZU][VH_ZU]);
        free(y0);
        sim_free(&S);
    }
}

/* Steady-turn roll with compliant tyres (U1, independent axles) against the hand formula
 * (Gillespie ch. 8, roll about the roll axis, with a tyre term): axle a rolls on its tyres by
 * psi_a = (Fz_r - Fz_l) / (kt T) (the tyre compliance dzu over the track), and its struts roll the
 * body by phi - psi_a with the moment M_a(phi - psi_a) of the suspension's own quasi-static forces:
 *   M_f(phi - psi_f) + M_r(phi - psi_r) = sum_a m_a (h - h_a) ay + m g (h - h_ra) phi
 *   psi_a kt_a T_a^2 / 2 = M_a(phi - psi_a) + m_a ay h_a + 2 m_u ay R0. */
typedef struct { pm_model m; def_vehicle v; double ay, R0; int tyres; } roll_eq;

/* Axle a's struts with the body rolled by th against the axle and raised by -b (deflections
 * b -+ th ts): the roll moment (F_r - F_l) ts and the vertical force F_l + F_r. */
static void axle_forces(const roll_eq *e, int a, double th, double b, double *M, double *Fv) {
    double d[IH_MAX_STATION] = { 0 }, F[IH_MAX_STATION], ts = e->v.axle[a].strut_half_m;
    d[2 * a] = b - th * ts;
    d[2 * a + 1] = b + th * ts;
    pm_forces(&e->m, d, F);
    *M = (F[2 * a + 1] - F[2 * a]) * ts;
    *Fv = F[2 * a] + F[2 * a + 1];
}

/* Unknowns x = (phi, psi_f, psi_r, b_f, b_r): the body's roll, the axles' rolls on their tyres and
 * the struts' mean compression (the gas springs are not symmetric: a roll jacks the body). */
static void roll_res(const roll_eq *e, const double x[5], double r[5]) {
    const def_vehicle *v = &e->v;
    double L = v->lf_m + v->lr_m, ma[2] = { v->mass_kg * v->lr_m / L, v->mass_kg * v->lf_m / L }, h = v->cg_height_m;
    double hr[2] = { v->axle[0].roll_centre_m, v->axle[1].roll_centre_m }, hra = (hr[0] * ma[0] + hr[1] * ma[1]) / v->mass_kg;
    double W = v->mass_kg * IH_G_MPS2, M[2], Fv[2], M0, F0[2];
    for (int a = 0; a < 2; a++) {
        axle_forces(e, a, x[0] - x[1 + a], x[3 + a], &M[a], &Fv[a]);
        axle_forces(e, a, 0.0, 0.0, &M0, &F0[a]);
    }
    r[0] = M[0] + M[1] - (ma[0] * (h - hr[0]) + ma[1] * (h - hr[1])) * e->ay - W * (h - hra) * x[0];
    for (int a = 0; a < 2; a++) {
        double kt = v->axle[a].tyre_k_N_per_m, T = v->axle[a].track_m;
        double rhs = M[a] + ma[a] * e->ay * hr[a] + 2 * v->axle[a].unsprung_kg * e->ay * e->R0;
        r[1 + a] = e->tyres ? x[1 + a] * kt * T * T / 2 - rhs : x[1 + a] * W;
        r[3 + a] = Fv[a] - F0[a]; /* each axle still carries its static load */
    }
    for (int k = 0; k < 5; k++) r[k] /= W;
}

static double roll_solve(const roll_eq *e) { /* Newton with a difference Jacobian */
    double x[5] = { 0.01, 0.0, 0.0, 0.0, 0.0 }, r[5], rp[5], J[5][6];
    for (int it = 0; it < 40; it++) {
        roll_res(e, x, r);
        for (int j = 0; j < 5; j++) {
            double sv = x[j];
            x[j] = sv + 1e-8;
            roll_res(e, x, rp);
            x[j] = sv;
            for (int i = 0; i < 5; i++) J[i][j] = (rp[i] - r[i]) / 1e-8;
        }
        for (int i = 0; i < 5; i++) J[i][5] = -r[i];
        for (int c = 0; c < 5; c++) { /* Gaussian elimination with partial pivoting */
            int pv = c;
            for (int i = c + 1; i < 5; i++)
                if (fabs(J[i][c]) > fabs(J[pv][c])) pv = i;
            for (int k = 0; k < 6; k++) { double t = J[c][k]; J[c][k] = J[pv][k]; J[pv][k] = t; }
            for (int i = c + 1; i < 5; i++) {
                double f = J[i][c] / J[c][c];
                for (int k = c; k < 6; k++) J[i][k] -= f * J[c][k];
            }
        }
        for (int i = 4; i >= 0; i--) {
            double sv = J[i][5];
            for (int k = i + 1; k < 5; k++) sv -= J[i][k] * rp[k];
            rp[i] = sv / J[i][i];
        }
        for (int k = 0; k < 5; k++) x[k] += rp[k];
    }
    return x[0];
}

void test_roll_gradient_compliant_tyres(void) {
    char cmd[1024], err[2048], path[1100];
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set steer.amplitude_deg=25 --set scenario.duration_s=15 "
             "--set scenario.suspension=../models/suspensions/U1.ini", th_tmp("roll_gradient"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp("roll_gradient"));
    if (th_csv_read(path, &c) != 0) { CHECK(!"trace"); return; }
    static roll_eq e;
    e.ay = mean_after(&c, "ay_mps2", 12.0);
    double roll = mean_after(&c, "roll_deg", 12.0) * M_PI / 180.0;
    th_csv_free(&c);
    CHECK(e.ay > 0.1 * IH_G_MPS2 && e.ay < 0.3 * IH_G_MPS2);
    def_suspension s;
    CHECK(ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &s) == IH_OK);
    CHECK(ih_vehicle_load_src("models/vehicles/truck_2axle.ini", NULL, NULL, 0, &e.v) == IH_OK);
    CHECK(pm_model_init(&e.m, &s, &e.v) == 0);
    e.R0 = 0.538;
    e.tyres = 1;
    double phi = roll_solve(&e);
    CHECK_REL(roll, phi, 0.02);
    e.tyres = 0; /* the tyres' share is real: without it the formula is more than 5 % off */
    CHECK(fabs(roll - roll_solve(&e)) > 0.05 * roll);
}

/* ------------------------------------------------------------------ damping from physics */

/* The valves' small-amplitude (laminar) damping scales with the oil's viscosity, as the laminar
 * orifice law says (Q = 2 delta^2 a D dp / mu): twice mu, twice the bounce damping ratio of the
 * linearised vehicle (within the tyres' own small share). No numerical parameter enters. */
void test_damping_from_physics(void) {
    const char *susp[2] = { "models/suspensions/C1.ini", "models/suspensions/U1.ini" };
    for (int i = 0; i < 2; i++) {
        double zeta[2];
        for (int k = 0; k < 2; k++) {
            static sim S;
            def_scenario scn;
            def_vehicle v;
            def_suspension s;
            CHECK(ih_scenario_load_src("scenarios/bump.ini", NULL, 0, NULL, 0, &scn) == IH_OK);
            CHECK(ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) == IH_OK);
            CHECK(ih_suspension_load_src(susp[i], NULL, NULL, 0, &s) == IH_OK);
            s.fluid.mu_Pa_s *= k ? 2.0 : 1.0;
            v.axle[0].tyre_c_Ns_per_m = v.axle[1].tyre_c_Ns_per_m = 0.0; /* the valves alone */
            CHECK(sim_init(&S, &v, &s, &scn) == 0);
            double *y0 = calloc((size_t)S.L.n, sizeof *y0);
            md_mode md[MD_MAX];
            CHECK(sim_trim(&S, y0) == 0);
            int n = md_modes(&S, y0, 30.0, md, MD_MAX);
            zeta[k] = NAN;
            for (int j = 0; j < n; j++)
                if (!strcmp(md[j].dof, "bounce")) zeta[k] = md[j].zeta;
            free(y0);
            sim_free(&S);
        }
        CHECK_MSG(zeta[0] > 0 && zeta[0] < 0.05, "%s: bounce zeta %g", susp[i], zeta[0]);
        CHECK_REL(zeta[1], 2.0 * zeta[0], 0.05);
    }
}

/* ------------------------------------------------------------------ closed forms */

/* Bump and rebound stop: quadratic engagement k e^2 / (2 w) over the ramp w, then k (e - w/2). */
void test_stop_force_closed_form(void) {
    def_vehicle v = def_vehicle_default();
    def_suspension s = def_suspension_default();
    v.mass_kg = 10000;
    v.lf_m = v.lr_m = 2;
    for (int a = 0; a < 2; a++) {
        v.axle[a].unsprung_kg = 500;
        v.axle[a].track_m = 2;
        v.axle[a].strut_half_m = 0.9;
        v.axle[a].tyre_k_N_per_m = 1e6;
    }
    s.strut[0].bump_m = 0.1;
    s.strut[0].rebound_m = 0.08;
    s.strut[0].stop_k_N_per_m = 4e6;
    s.strut[0].stop_ramp_m = 0.015;
    vh_model vm;
    vh_model_init(&vm, &v, &s);
    const double k = 4e6, w = 0.015;
    for (double e = -0.01; e <= 0.05; e += 0.0005) {
        double want = e <= 0 ? 0 : (e < w ? k * e * e / (2 * w) : k * (e - w / 2));
        CHECK_NEAR(vh_stop_force(&vm, 0, 0.1 + e), want, 1e-6 * (1 + fabs(want)));
        CHECK_NEAR(vh_stop_force(&vm, 0, -0.08 - e), -want, 1e-6 * (1 + fabs(want)));
        double slope = e <= 0 ? 0 : (e < w ? k * e / w : k);
        CHECK_NEAR(vh_stop_stiffness(&vm, 0, 0.1 + e), slope, 1e-6 * (1 + slope));
    }
}

/* An asymmetric valve (different cracking and full-open pressures and areas each way) against
 * Eq. 3 written out here, both ways; its flow well above the laminar range is Eq. 3's orifice. */
void test_asymmetric_valve(void) {
    ih_valve_def v = { 1e-5, 1e-4, 3e-4, 2e5, 1.5e6, 4e5, 3e6 };
    ih_fluid_def f = def_suspension_default().fluid;
    for (double dp = -4e6; dp <= 4e6; dp += 1e4) {
        double pl = dp >= 0 ? 2e5 : 4e5, ph = dp >= 0 ? 1.5e6 : 3e6, av = dp >= 0 ? 1e-4 : 3e-4, x = fabs(dp), a;
        if (x <= pl) a = 1e-5;
        else if (x >= ph) a = 1e-5 + av;
        else a = 1e-5 + av * ((x - pl) / (ph - pl) - sin(2 * M_PI * (x - pl) / (ph - pl)) / (2 * M_PI));
        CHECK_NEAR(fl_valve_area(&v, dp), a, 1e-15);
        if (x > 1e4) {
            double q = f.Cd * a * sqrt(2 * x / f.rho_kg_per_m3) * (dp > 0 ? 1 : -1);
            CHECK_REL(fl_valve_flow(&v, &f, dp), q, 1e-6);
        }
    }
    /* the compression side opens first, the rebound side is the wider one fully open */
    CHECK(fl_valve_area(&v, 3e5) > fl_valve_area(&v, -3e5));
    CHECK(fl_valve_area(&v, -3.5e6) > fl_valve_area(&v, 3.5e6));
}

/* A twin-strut test network: fl and fr type B struts whose bores are joined by an oil pipe (with
 * fluid inertance when asked), wide a12 bleeds (their laminar conductance joins bore and gas at
 * low frequency), rl and rr plain. */
static def_suspension pipe_def(int inertance, double L, double D) {
    def_suspension d = def_suspension_default();
    snprintf(d.name, sizeof d.name, "pipe test");
    for (int c = 0; c < T_NS; c++) {
        ih_strut_def *s = &d.strut[c];
        s->A1_m2 = 5e-3;
        s->A3_m2 = 1e-3;
        s->V10_m3 = s->V20_m3 = 1.5e-3;
        s->V30_m3 = 5e-4;
        s->V40_m3 = c == IH_FL ? 1e-3 : 2e-3;
        s->p0_Pa = 5e6;
        s->a12.bleed_m2 = c < 2 ? 2e-3 : 2e-5;
    }
    d.fluid.beta_Pa = 3e9;
    ih_pipe_def p = { IH_FL, 1, IH_FR, 1, L, D, inertance, 0 };
    d.pipe[0] = p;
    d.npipe = 1;
    return d;
}

/* Pipe inertance against the LC natural frequency of the oil column between the two gas volumes:
 * omega^2 = (1/C_fl + 1/C_fr) / I with I = rho L / (pi D^2 / 4) and C = V / (n p_abs) (+ the bore
 * oil's V / beta), from the eigenvalues of the network's Jacobian with the struts held. */
void test_pipe_inertance_frequency(void) {
    const double L = 8.0, D = 0.01;
    def_suspension d = pipe_def(1, L, D);
    fl_network net;
    char err[256];
    int line;
    CHECK_MSG(fl_network_build(&d, &net, err, sizeof err, &line) == 0, "%s", err);
    int n = net.nnode + net.nq;
    double defl[IH_MAX_STATION] = { 0 }, v[FL_MAX_NODES], p[FL_MAX_NODES], dr[FL_MAX_NODES + FL_MAX_EDGES][IH_MAX_STATION];
    for (int i = 0; i < net.nnode; i++) v[i] = fl_node_inventory(&net, &net.node[i], net.node[i].p_design_Pa, defl);
    fl_slopes sl;
    CHECK(fl_pressures(&net, v, defl, p, &sl) == 0);
    double *J = calloc((size_t)(n * n), sizeof *J), wr[64], wi[64], work[1024], vl[1], vr[1];
    fl_jac_map m = { n, 0, net.nnode, net.nnode + net.nq };
    double q0[1] = { 0.0 };
    fl_network_jacobian(&net, p, q0, &sl, &m, J, dr);
    int lw = 1024, info = 0, one = 1;
    dgeev_("N", "N", &n, J, &n, wr, wi, vl, &one, vr, &one, work, &lw, &info);
    CHECK(info == 0);
    double w = 0.0, zeta = 0.0; /* the oscillatory pair: |lambda| and its damping ratio */
    for (int i = 0; i < n; i++)
        if (wi[i] > 0) { w = hypot(wr[i], wi[i]); zeta = -wr[i] / w; }
    double P = 5e6 + IH_PATM_PA, n_gas = d.fluid.gas_n, A = M_PI * D * D / 4;
    double Vb = 1.5e-3 + 5e-4 + 0.5 * A * L; /* bore + annulus (one oil space) + half the pipe */
    double Cl = 1e-3 / (n_gas * P) + Vb / 3e9, Cr = 2e-3 / (n_gas * P) + Vb / 3e9;
    double I = d.fluid.rho_kg_per_m3 * L / A;
    double w0 = sqrt((1 / Cl + 1 / Cr) / I), R = 128 * d.fluid.mu_Pa_s * L / (M_PI * pow(D, 4));
    CHECK_REL(w, w0, 0.01);
    CHECK_REL(zeta, R / (2 * I * w0), 0.02); /* the pipe's laminar resistance damps it */
    free(J);
}

/* Laminar pipe loss in a steady flow: the struts move at a steady bounce speed, the fl bore pushes
 * its oil through the pipe into fr, and the pressure drop across the pipe is 128 mu L Q / (pi D^4)
 * with Q the flow the kinematics demand (fixed-body steady flow, KINSOL). */
void test_laminar_pipe_loss(void) {
    const double L = 6.0, D = 0.012;
    def_suspension d = pipe_def(0, L, D);
    d.strut[IH_FR].a12.bleed_m2 = 2e-5; /* fr's valve restricts: the pipe must carry a share */
    fl_network net;
    char err[256];
    int line;
    CHECK(fl_network_build(&d, &net, err, sizeof err, &line) == 0);
    double vel[IH_MAX_STATION] = { 0.2, -0.2, 0, 0 }, p[FL_MAX_NODES];
    CHECK(fl_damping_pressures(&net, vel, p) == 0);
    int a = net.chamber[IH_FL][1], b = net.chamber[IH_FR][1];
    /* fr extends: its one oil space (bore and annulus) needs (A1 - A3) 0.2 of oil; fr's valve and
     * the pipe supply it; the pipe's share follows from fr's node balance: Q_pipe + Q_a12,fr = 0.2 (A1 - A3) */
    double Qv = fl_valve_flow(&d.strut[IH_FR].a12, &d.fluid, p[net.chamber[IH_FR][2]] - p[b]);
    double Qp = 0.2 * 4e-3 - Qv;
    CHECK(Qp > 1e-5);
    CHECK_REL(p[a] - p[b], 128 * d.fluid.mu_Pa_s * L * Qp / (M_PI * pow(D, 4)), 1e-6);
}

/* Lateral relaxation: d alpha' / dt = (u / sigma) (alpha - alpha'), a first-order lag of time
 * constant sigma / u (Pacejka sec. 7.2), at 80 km/h within the low-speed term's 0.1 %. */
void test_relaxation_time_constant(void) {
    static sim S;
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    CHECK(ih_scenario_load_src("scenarios/step_steer.ini", NULL, 0, NULL, 0, &scn) == IH_OK);
    CHECK(ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) == IH_OK);
    CHECK(ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &s) == IH_OK);
    v.axle[0].relax_lat_m = 0.8;
    v.axle[1].relax_lat_m = 1.2;
    CHECK(sim_init(&S, &v, &s, &scn) == 0);
    double *y = calloc((size_t)S.L.n, sizeof *y), *f = calloc((size_t)S.L.n, sizeof *f);
    CHECK(sim_trim(&S, y) == 0);
    sim_start_rolling(&S, y, S.speed_mps);
    y[S.L.vel + S.L.iy] = 0.5; /* a side slip: alpha = atan(0.5 / 22.2) at every wheel */
    for (int c = 0; c < T_NS; c++) y[S.L.rel + T_NS + c] = 0.0;
    CHECK(sim_eval(&S, 0.0, y, f, NULL) == 0);
    sim_sample smp;
    sim_eval(&S, 0.0, y, NULL, &smp);
    for (int c = 0; c < T_NS; c++) {
        double sigma = c < 2 ? 0.8 : 1.2, u = smp.wheel[c].vcx;
        double rate = f[S.L.rel + T_NS + c] / smp.wheel[c].alpha_ss; /* 1 / time constant */
        CHECK_REL(rate, u / sigma, 2e-3);
    }
    free(y);
    free(f);
    sim_free(&S);
}

/* ------------------------------------------------------------------ tyres */

/* With the measured tyre on both axles, the 5 deg step steer at 80 km/h and the SIS give at the
 * default tolerances what a run with 1 ms steps at rtol 1e-7 gives (2 %); the file's braking-only
 * slip range (KPUMAX = 0) is mirrored and the run says so, so the driven wheels keep the small
 * slip that holding the speed needs (clamped at zero slip they had no drive force and spun up to
 * slip 7.7 in the step steer); with limits extrapolated the step steer's results are the same
 * (its inputs stay inside the ranges), while the SIS, which ends at the grip limit past ALPMAX,
 * says that it left them; a version ihsim does not read is refused. */
void test_measured_tyre_runs(void) {
    char cwd[900], tir[1100], cmd[4096], err[4096];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(tir, sizeof tir, "%s/tests/fixtures/335_65R22_5_G275MSA_95psi.tir", cwd);
    static const char *const keys[3] = { "yaw_rate_max_dps", "ay_max_mps2", "delta_sw_0p3g_deg" };
    static const char *const scn[2] = { "step_steer.ini --set steer.amplitude_deg=5", "sis.ini" };
    for (int i = 0; i < 2; i++) {
        double r[2][3];
        for (int k = 0; k < 2; k++) {
            char dir[64], path[1200];
            snprintf(dir, sizeof dir, "measured_%d_%d", i, k);
            snprintf(cmd, sizeof cmd, "run scenarios/%s -o %s --set axle.front.tyre_file=%s --set axle.rear.tyre_file=%s %s",
                     scn[i], th_tmp(dir), tir, tir, k ? "--set solver.max_step_s=0.001 --set solver.rtol=1e-7" : "");
            CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
            CHECK_MSG(strstr(err, "KPUMAX = 0 covers one sign only; range mirrored to -0.8..0.8") != NULL, "%s", err);
            CHECK_MSG((strstr(err, "wheel spins") == NULL) == (i == 0), "%s", err); /* the SIS's inner rear wheel spins, and says so */
            snprintf(path, sizeof path, "%s/summary.json", th_tmp(dir));
            for (int j = 0; j < 3; j++) r[k][j] = th_json_number(path, keys[j]);
            if (i == 0) /* the SIS ends at the grip limit, past ALPMAX, where the unloaded inner rear wheel spins */
                CHECK_MSG(th_json_number(path, "wheel_slip_max") < 0.05, "%s: wheel slip %g", scn[i], th_json_number(path, "wheel_slip_max"));
            else CHECK_MSG(strstr(err, "warning: tyre inputs outside") && th_json_number(path, "tyre_out_of_range_s") > 0, "%s", err);
        }
        char xdir[64], xpath[1200];
        snprintf(xdir, sizeof xdir, "measured_%d_x", i);
        snprintf(cmd, sizeof cmd, "run scenarios/%s -o %s --set axle.front.tyre_file=%s --set axle.rear.tyre_file=%s "
                 "--set axle.front.tyre_limits=extrapolate --set axle.rear.tyre_limits=extrapolate", scn[i], th_tmp(xdir), tir, tir);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(xpath, sizeof xpath, "%s/summary.json", th_tmp(xdir));
        if (i == 0) CHECK_REL(th_json_number(xpath, "ay_max_mps2"), r[0][1], 0.005);
        for (int j = 0; j < 3; j++)
            if (i == 1 || j < 2) CHECK_MSG(fabs(r[0][j] - r[1][j]) <= 0.02 * fabs(r[1][j]), "%s %s: %g vs %g", scn[i], keys[j], r[0][j], r[1][j]);
    }
    /* the shipped tyres have no ranges to leave */
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s", th_tmp("shipped_tyre"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(th_json_number(th_tmp("shipped_tyre/summary.json"), "tyre_out_of_range_s") == 0);
    /* MF 6.2 and a millimetre file are refused with FILE:LINE */
    const char *bad = th_tmp("mf62.tir");
    CHECK(th_copy_edit("tests/fixtures/335_65R22_5_G275MSA_95psi.tir", bad, "FITTYP                =              5",
                       "FITTYP                =             62") == 0);
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set axle.front.tyre_file=%s/%s", th_tmp("mf62"), cwd, bad);
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "mf62.tir:49: FITTYP = 62") != NULL, "%s", err);
    CHECK(th_copy_edit("tests/fixtures/335_65R22_5_G275MSA_95psi.tir", bad, "'meter'", "'millimeter'") == 0);
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "mf62.tir:27: [UNITS] LENGTH = 'MILLIMETER'") != NULL, "%s", err);
}

/* ------------------------------------------------------------------ VPI and feasibility */

/* The quantitative VPI scales stay on the paper's 1-5 scale and are monotone in stiffness; every
 * shipped configuration is feasible with positive mode stiffnesses (C12's body-free warp is
 * positive although Eq. 8's per-axle series is not); the rule reports a non-positive mode. */
void test_vpi_scale_and_feasibility(void) {
    double prev = 0.0;
    for (double r = 1e-3; r < 1e3; r *= 1.1) {
        double s = pm_vpi_scale(r, 1.0);
        CHECK(s > 1.0 && s < 5.0 && s > prev);
        prev = s;
    }
    CHECK_NEAR(pm_vpi_scale(1.0, 1.0), 3.0, 1e-12);
    static const char *const names[] = { "U1", "U1bar", "U2", "U3", "U4", "C1", "C2", "C3", "C4", "C5", "C6", "C7",
                                         "C8", "C9", "C10", "C11", "C12", "C13", "C14", "C15", "C16", "C17", "C18" };
    static pm_model m;
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        char path[128], why[256];
        snprintf(path, sizeof path, "models/suspensions/%s.ini", names[i]);
        def_suspension s;
        CHECK(ih_suspension_load_src(path, NULL, NULL, 0, &s) == IH_OK);
        CHECK(pm_model_init(&m, &s, NULL) == 0);
        pm_stiffness k[4];
        for (int mode = 0; mode < 4; mode++) CHECK(pm_stiffness_at(&m, (pm_mode)mode, 0.0, &k[mode]) == 0);
        double sc[4];
        pm_vpi_scales(&m, k, s.design.f_bounce_Hz, sc);
        for (int j = 0; j < 4; j++) CHECK_MSG(sc[j] >= 1.0 && sc[j] <= 5.0, "%s scale %d = %g", names[i], j, sc[j]);
        CHECK_MSG(pm_feasible(&m, k, why, sizeof why) == 1, "%s: %s", names[i], why);
        if (!strcmp(names[i], "C12")) {
            CHECK(k[PM_WARP].k_series < 0 && k[PM_WARP].k_total > 0);
            k[PM_WARP].k_total = -1.0;
            CHECK(pm_feasible(&m, k, why, sizeof why) == 0 && strstr(why, "warp stiffness") != NULL);
        }
    }
}

/* ------------------------------------------------------------------ continuity guard */

/* Sample f on n + 1 points of [a, b] (and exactly at the points of extra): fail on a non-finite
 * value or on a step |f_{i+1} - f_i| larger than 8x the larger neighbouring step plus tol, i.e.
 * a jump that the law's own slope over the grid step does not explain (a kink passes). */
typedef double (*law_fn)(void *ctx, double x);
static int jump_free(const char *what, law_fn f, void *ctx, double a, double b, int n, double tol) {
    double *v = malloc(sizeof(double) * (size_t)(n + 1));
    int ok = 1;
    for (int i = 0; i <= n; i++) {
        v[i] = f(ctx, a + (b - a) * i / n);
        if (!isfinite(v[i])) { ok = 0; printf("  %s: non-finite at %g\n", what, a + (b - a) * i / n); break; }
    }
    for (int i = 1; ok && i + 1 < n; i++) {
        double d = fabs(v[i + 1] - v[i]), nb = fmax(fabs(v[i] - v[i - 1]), fabs(v[i + 2 <= n ? i + 2 : n] - v[i + 1]));
        if (d > 8.0 * nb + tol) {
            ok = 0;
            printf("  %s: jump %g between %g and %g (neighbouring steps %g)\n", what, d, a + (b - a) * i / n,
                   a + (b - a) * (i + 1) / n, nb);
        }
    }
    free(v);
    return ok;
}

typedef struct { const ih_valve_def *v; const ih_fluid_def *f; double a; } valve_ctx;
static double law_orifice(void *c, double x) { valve_ctx *k = c; return fl_orifice_flow(k->f, k->a, x); }
static double law_valve(void *c, double x) { valve_ctx *k = c; return fl_valve_flow(k->v, k->f, x); }
static double law_conductance(void *c, double x) { valve_ctx *k = c; return fl_valve_conductance(k->v, k->f, x); }

typedef struct { const vh_model *vm; double rate; } mech_ctx;
static double law_stop(void *c, double x) { return vh_stop_force(((mech_ctx *)c)->vm, 0, x); }
static double law_tyre(void *c, double x) { mech_ctx *k = c; return vh_tyre_force(k->vm, 0, x, k->rate); }

typedef struct { const ih_fluid_def *f; double L, D; int what; } pipe_ctx;
static double law_pipe(void *c, double x) { /* what 0: loss of flow x; 1: flow of drop x; 2: its conductance */
    pipe_ctx *k = c;
    double G;
    if (k->what == 0) return fl_pipe_loss(k->f, k->L, k->D, x, NULL);
    double q = fl_pipe_flow(k->f, k->L, k->D, x, &G);
    return k->what == 1 ? q : G;
}

typedef struct { const fl_network *net; int node; double defl; } node_ctx;
static double law_node(void *c, double x) { /* pressure of one node against its inventory */
    node_ctx *k = c;
    double v[FL_MAX_NODES] = { 0 }, p[FL_MAX_NODES], d[IH_MAX_STATION] = { k->defl, 0, 0, 0 };
    for (int i = 0; i < k->net->nnode; i++) v[i] = fl_node_inventory(k->net, &k->net->node[i], k->net->node[i].p_design_Pa, d);
    v[k->node] = x;
    if (fl_pressures(k->net, v, d, p, NULL) != 0) return NAN;
    return p[k->node];
}

typedef struct { const ih_strut_def *s; double p; int what; } seal_ctx;
static double law_seal(void *c, double x) { /* what 0: friction against the deflection rate; 1: its slope; 2: against p */
    seal_ctx *k = c;
    double dv;
    if (k->what == 2) return fl_seal_force(k->s, 0.01, x, NULL, NULL);
    double F = fl_seal_force(k->s, x, k->p, &dv, NULL);
    return k->what ? dv : F;
}

/* A thermal gas node: its pressure against the inventory (what 0) or the temperature state (1), and
 * the temperature state's rate against the inventory (2), the other nodes at design. */
typedef struct { const fl_network *net; int node, what; } thermal_ctx;
static double law_thermal(void *c, double x) {
    thermal_ctx *k = c;
    const fl_network *net = k->net;
    double v[FL_MAX_NODES + FL_MAX_EDGES + FL_MAX_NODES] = { 0 }, p[FL_MAX_NODES], dth[FL_MAX_NODES], d[IH_MAX_STATION] = { 0 };
    for (int i = 0; i < net->nnode; i++) {
        v[i] = fl_node_inventory(net, &net->node[i], net->node[i].p_design_Pa, d);
        if (net->node[i].thermal) v[net->nnode + net->nq + net->node[i].th] = net->fluid.gas_T_K;
    }
    if (k->what == 1) v[net->nnode + net->nq + net->node[k->node].th] = x;
    else v[k->node] = x;
    if (k->what == 2) {
        fl_thermal_rates(net, v, d, dth, NULL);
        return dth[net->node[k->node].th];
    }
    if (fl_pressures(net, v, d, p, NULL) != 0) return NAN;
    return p[k->node];
}

typedef struct { const mf_tyre *t; double fz, kappa, alpha; int which, var; } mf_ctx;
static double law_mf(void *c, double x) {
    mf_ctx *k = c;
    double fz = k->fz, ka = k->kappa, al = k->alpha, fx, fy;
    if (k->var == 0) ka = x;
    else if (k->var == 1) al = x;
    else fz = x;
    mf_forces(k->t, fz, ka, al, 1.0, &fx, &fy);
    return k->which ? fy : fx;
}

void test_laws_continuous(void) {
    ih_fluid_def f = def_suspension_default().fluid;
    ih_valve_def v = { 1e-5, 1e-4, 3e-4, 2e5, 1.5e6, 4e5, 3e6 };
    valve_ctx vc = { &v, &f, 1e-5 };
    double K = fl_orifice_K(&f);
    CHECK(jump_free("orifice near zero", law_orifice, &vc, -50 * K / 1e-5, 50 * K / 1e-5, 20000, 0));
    CHECK(jump_free("orifice", law_orifice, &vc, -5e6, 5e6, 20000, 0));
    CHECK(jump_free("valve", law_valve, &vc, -5e6, 5e6, 40000, 0));
    CHECK(jump_free("valve conductance", law_conductance, &vc, -5e6, 5e6, 40000, 0));
    /* pipe friction and its inverse across the laminar, blend and Blasius ranges (Re 0-8000) */
    pipe_ctx pc = { &f, 3.5, 0.012, 0 };
    double q8 = 8000 * M_PI * 0.012 * f.mu_Pa_s / (4 * f.rho_kg_per_m3), dp8 = fl_pipe_loss(&f, 3.5, 0.012, q8, NULL);
    CHECK(jump_free("pipe loss", law_pipe, &pc, -q8, q8, 40000, 0));
    pc.what = 1;
    CHECK(jump_free("pipe flow", law_pipe, &pc, -dp8, dp8, 40000, 0));
    pc.what = 2;
    CHECK(jump_free("pipe conductance", law_pipe, &pc, -dp8, dp8, 40000, 0));
    /* stops and the vertical tyre (every touch-down speed) */
    def_vehicle vd = def_vehicle_default();
    def_suspension sd = def_suspension_default();
    vd.mass_kg = 10000;
    vd.lf_m = vd.lr_m = 2;
    for (int a = 0; a < 2; a++) {
        vd.axle[a].unsprung_kg = 500;
        vd.axle[a].track_m = 2;
        vd.axle[a].strut_half_m = 0.9;
        vd.axle[a].tyre_k_N_per_m = 1e6;
        vd.axle[a].tyre_c_Ns_per_m = 3000;
    }
    vh_model vm;
    vh_model_init(&vm, &vd, &sd);
    mech_ctx mc = { &vm, 0 };
    CHECK(jump_free("stops", law_stop, &mc, -0.3, 0.3, 60000, 0));
    for (double r = -3; r <= 3; r += 0.5) {
        mc.rate = r;
        CHECK(jump_free("vertical tyre", law_tyre, &mc, -0.05, 0.1, 30000, 1e-9));
    }
    /* gas and oil nodes: pressure against inventory, across the cavitation floor */
    def_suspension pd = pipe_def(0, 5, 0.02);
    fl_network net;
    char err[256];
    int line;
    CHECK(fl_network_build(&pd, &net, err, sizeof err, &line) == 0);
    node_ctx oil = { &net, net.chamber[IH_FL][1], 0.02 }, gas = { &net, net.chamber[IH_FL][2], 0.02 };
    double C = fl_node_volume(&net.node[oil.node], (double[IH_MAX_STATION]){ 0.02, 0, 0, 0 });
    CHECK(jump_free("oil node and cavitation floor", law_node, &oil, C * (1 - 2e-4), C * (1 + 2e-3), 20000, 0));
    double Cg = fl_node_volume(&net.node[gas.node], (double[IH_MAX_STATION]){ 0 });
    CHECK(jump_free("gas node", law_node, &gas, 0.0, 0.9 * Cg, 20000, 0));
    /* seal friction (issue 23) across zero velocity, the Stribeck range and sliding, its slope, and
     * its pressure-dependent load */
    ih_strut_def st = ih_strut_default_def();
    st.friction_coulomb_N = 300;
    st.friction_pressure_m2 = 4e-5;
    st.friction_static_ratio = 1.6;
    st.friction_stribeck_mps = 0.02;
    st.friction_viscous_Ns_per_m = 500;
    st.friction_smoothing_mps = 1e-3;
    for (int w = 0; w < 2; w++) {
        seal_ctx sc = { &st, 5e6, w };
        CHECK(jump_free(w ? "seal friction slope" : "seal friction", law_seal, &sc, -0.5, 0.5, 40000, w ? 1e-9 : 0));
        CHECK(jump_free(w ? "seal friction slope near 0" : "seal friction near 0", law_seal, &sc, -0.01, 0.01, 20000, w ? 1e-9 : 0));
    }
    seal_ctx sp = { &st, 0, 2 };
    CHECK(jump_free("seal friction by pressure", law_seal, &sp, 0.0, 3e7, 20000, 0));
    /* a thermal gas node: pressure by inventory and by temperature, the temperature's rate */
    def_suspension td = pipe_def(0, 5, 0.02);
    for (int c = 0; c < T_NS; c++) td.strut[c].gas4_model = IH_GAS_THERMAL;
    fl_network tnet;
    CHECK(fl_network_build(&td, &tnet, err, sizeof err, &line) == 0 && tnet.nth == 4);
    int tn = tnet.chamber[IH_FL][2];
    double Ct = fl_node_volume(&tnet.node[tn], (double[IH_MAX_STATION]){ 0 });
    for (int w = 0; w < 3; w++) {
        thermal_ctx tc = { &tnet, tn, w };
        if (w == 1) CHECK(jump_free("thermal gas node by T*", law_thermal, &tc, 150.0, 450.0, 20000, 0));
        else CHECK(jump_free(w ? "thermal rate by inventory" : "thermal gas node", law_thermal, &tc, 0.0, 0.9 * Ct, 20000, 0));
    }
    /* real nitrogen (gas4_eos): a polytropic and a thermal gas node by inventory (to 10x compression,
     * past the fit's range: the series stays smooth) and by T* */
    def_suspension nd = pipe_def(0, 5, 0.02);
    for (int c = 0; c < T_NS; c++) nd.strut[c].gas4_eos = IH_EOS_NITROGEN;
    fl_network nnet;
    CHECK(fl_network_build(&nd, &nnet, err, sizeof err, &line) == 0);
    node_ctx ngas = { &nnet, nnet.chamber[IH_FL][2], 0.02 };
    CHECK(jump_free("nitrogen gas node", law_node, &ngas, 0.0, 0.9 * Cg, 20000, 0));
    for (int c = 0; c < T_NS; c++) td.strut[c].gas4_eos = IH_EOS_NITROGEN;
    CHECK(fl_network_build(&td, &tnet, err, sizeof err, &line) == 0 && tnet.nth == 4);
    for (int w = 0; w < 3; w++) {
        thermal_ctx tc = { &tnet, tn, w };
        if (w == 1) CHECK(jump_free("thermal nitrogen node by T*", law_thermal, &tc, 150.0, 450.0, 20000, 0));
        else CHECK(jump_free(w ? "thermal nitrogen rate by inventory" : "thermal nitrogen node", law_thermal, &tc, 0.0, 0.9 * Ct, 20000, 0));
    }
    /* Magic Formula, both combined-slip methods, across zero slip, the range limits and load */
    mf_tyre tm, ts;
    CHECK(mf_read_tir("tests/fixtures/335_65R22_5_G275MSA_95psi.tir", &tm, err, sizeof err) == 0);
    CHECK(mf_read_tir("models/tyres/ihsim_steer_315_80R22_5.tir", &ts, err, sizeof err) == 0);
    const mf_tyre *tt[2] = { &tm, &ts };
    for (int i = 0; i < 2; i++)
        for (int which = 0; which < 2; which++)
            for (double o = -0.1; o <= 0.1001; o += 0.05) {
                mf_ctx k = { tt[i], 30000, o, o, which, 0 };
                CHECK(jump_free("MF against kappa", law_mf, &k, -1.0, 1.0, 20000, 1e-6));
                k.var = 1;
                CHECK(jump_free("MF against alpha", law_mf, &k, -0.6, 0.6, 24000, 1e-6));
                k.var = 2;
                CHECK(jump_free("MF against Fz", law_mf, &k, 0.0, 80000, 16000, 1e-6));
            }
}
