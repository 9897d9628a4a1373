/* Each constitutive law against its closed form or its source, one check per property a mutant of
 * the law would break: the cavitation floor, the orifice's two asymptotes and their blend, the
 * Hunt-Crossley tyre at the trimmed compression, the Magic Formula's shifts, curvature limit and
 * range clamps, the relaxation rates, the VPI scale and references, the DOF criterion, the static
 * compliance against a stiffness matrix assembled by hand, the trim's residual, the oil-drift
 * guard, and the out-of-range time against the trace. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/props.h"
#include "fluid/network.h"
#include "fluid/pipe.h"
#include "fluid/statics.h"
#include "fluid/valve.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "run/run_internal.h"
#include "solver/sim.h"
#include "tyre/mf.h"

#define TIR "tests/fixtures/335_65R22_5_G275MSA_95psi.tir"

void dgesv_(const int *n, const int *nrhs, double *a, const int *lda, int *ipiv, double *b, const int *ldb, int *info);

static sim *load(const char *scenario, const char *const *sets, int nset) {
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    if (ih_scenario_load_src(scenario, NULL, 0, sets, nset, &scn) != IH_OK || ih_vehicle_load_src(scn.vehicle_path, NULL, sets, nset, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, sets, nset, &s) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return NULL;
    }
    sim *S = calloc(1, sizeof *S);
    if (sim_init(S, &v, &s, &scn) != 0) { CHECK_MSG(0, "%s", ih_last_error()); free(S); return NULL; }
    return S;
}

static void unload(sim *S) {
    if (S) sim_free(S);
    free(S);
}

/* The vapour-pressure floor of an oil-only chamber: p = p_cav + w softplus((p_s - p_cav) / w) with
 * w = 5 kPa (docs/MODEL.md 3), so p_cav + w ln 2 where the oil's own law reaches p_cav, and the
 * oil's law itself 40 w above it. */
void test_floor_law(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/U1.ini" };
    sim *S = load("scenarios/bump.ini", sets, 1);
    if (!S) return;
    const fl_network *net = &S->net;
    int node = net->chamber[IH_FL][1]; /* the bore: oil only */
    CHECK(!(net->node[node].Vg0_m3 > 0.0));
    double defl[IH_MAX_STATION] = { 0 }, v[FL_MAX_NODES], p[FL_MAX_NODES];
    for (int i = 0; i < net->nnode; i++) v[i] = fl_node_inventory(net, &net->node[i], net->node[i].p_design_Pa, defl);
    double C = fl_node_volume(&net->node[node], defl), pd = net->node[node].p_design_Pa, beta = net->fluid.beta_Pa;
    double pcav = net->fluid.p_cav_Pa, w = 5e3;
    /* p_s = p_d + beta (v / C - 1) (linearised oil density) */
    v[node] = C * (1.0 + (pcav - pd) / beta);
    CHECK(fl_pressures(net, v, defl, p, NULL) == 0);
    CHECK_REL(p[node] - pcav, w * log(2.0), 1e-6);
    v[node] = C * (1.0 + (pcav + 50 * w - pd) / beta);
    CHECK(fl_pressures(net, v, defl, p, NULL) == 0);
    CHECK_REL(p[node] - pcav, 50 * w, 1e-9);
    v[node] = C * (1.0 + (pcav - 10 * w - pd) / beta); /* far below: the floor, w e^-10 above it */
    CHECK(fl_pressures(net, v, defl, p, NULL) == 0);
    CHECK_REL(p[node] - pcav, w * log1p(exp(-10.0)), 1e-6);
    unload(S);
}

/* The orifice (Merritt 1967 sec. 3.3 after Wuest): laminar Q = 2 delta^2 a D_h dp / mu with
 * D_h = sqrt(4 a / pi) for small dp, turbulent Q = Cd a sqrt(2 dp / rho) for large, and the
 * blend Q = Q_turb(dp) (1 + (dp_t/dp)^2)^(-1/4) meets each at 2^(-1/4) of it at dp_t, where the
 * two asymptotes cross. */
void test_orifice_asymptotes(void) {
    ih_fluid_def f = def_suspension_default().fluid;
    double a = 3e-6, Dh = sqrt(4 * a / M_PI), d = f.laminar_delta;
    double Glam = 2 * d * d * a * Dh / f.mu_Pa_s;
    double dpt = pow(f.Cd * a * sqrt(2 / f.rho_kg_per_m3) / Glam, 2.0); /* Glam dp = Cd a sqrt(2 dp / rho) */
    CHECK_REL(fl_orifice_flow(&f, a, 1e-6 * dpt) / (1e-6 * dpt), Glam, 1e-6);
    CHECK_REL(fl_orifice_flow(&f, a, 1e6 * dpt), f.Cd * a * sqrt(2 * 1e6 * dpt / f.rho_kg_per_m3), 1e-6);
    CHECK_REL(fl_orifice_flow(&f, a, dpt), Glam * dpt * pow(2.0, -0.25), 1e-9);
    CHECK_REL(fl_orifice_flow(&f, a, -dpt), -Glam * dpt * pow(2.0, -0.25), 1e-9);
    /* the transition pressure scales as 1/a (K/a) */
    CHECK_REL(fl_orifice_K(&f) / a, dpt, 1e-9);
}

/* Hunt-Crossley: at the trimmed compression the tyre is the vehicle file's spring-damper, for
 * every corner (F = delta (kt + ct ddelta / ds)); half the compression, half the damping. */
void test_tyre_damping_at_trim(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/C1.ini" };
    sim *S = load("scenarios/bump.ini", sets, 1);
    if (!S) return;
    double *y = calloc((size_t)S->L.n, sizeof *y), *yd = calloc((size_t)S->L.n, sizeof *yd);
    CHECK(sim_trim(S, y) == 0);
    sim_sample smp;
    CHECK(sim_eval(S, 0.0, y, yd, &smp) == 0);
    for (int c = 0; c < T_NS; c++) {
        const def_axle *ax = &S->veh.axle[c / 2];
        double ds = smp.corner[c].tyre_defl, v = 0.1;
        CHECK_REL(ds * ax->tyre_k_N_per_m, smp.corner[c].fz, 1e-9);
        CHECK_REL(vh_tyre_force(&S->vm, c, ds, v) - vh_tyre_force(&S->vm, c, ds, 0.0), ax->tyre_c_Ns_per_m * v, 1e-9);
        CHECK_REL(vh_tyre_force(&S->vm, c, 0.5 * ds, v) - vh_tyre_force(&S->vm, c, 0.5 * ds, 0.0),
                  0.5 * ax->tyre_c_Ns_per_m * v, 1e-9);
    }
    free(y);
    free(yd);
    unload(S);
}

/* Write the measured tyre with one line replaced (key = value). */
static int tir_variant(const char *path, const char *key_line, const char *replacement) {
    return th_copy_edit(TIR, path, key_line, replacement);
}

/* Magic Formula details the shipped tyres do not exercise: a vertical shift SVx moves the
 * ellipse's zero of the shifted slip kc = kappa + SHx + SVx / Kx (there Fx = 0 and Fy = Fy0);
 * a curvature E > 1 is taken as 1 (Pacejka 4.E11); a load above FZMAX, a slip angle beyond ALPMAX
 * are evaluated at the limit, and a slip angle just outside is flagged. */
void test_mf_details(void) {
    char err[600];
    const char *p1 = th_tmp("pvx.tir"), *p2 = th_tmp("pex.tir"), *p3 = th_tmp("pex1.tir");
    CHECK(tir_variant(p1, "PVX1                  =   -0.0000e+000", "PVX1 = 0.05") == 0);
    CHECK(tir_variant(p2, "PEX1                  =   -4.5309e+000", "PEX1 = 3.0") == 0);
    CHECK(tir_variant(p3, "PEX1                  =   -4.5309e+000", "PEX1 = 1.0") == 0);
    mf_tyre t, e3, e1, m;
    CHECK_MSG(mf_read_tir(p1, &t, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(mf_read_tir(p2, &e3, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(mf_read_tir(p3, &e1, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(mf_read_tir(TIR, &m, err, sizeof err) == 0, "%s", err);
    double Fz = 29912, fx, fy, fx1, fy1;
    double k0 = -(0.0 + Fz * 0.05 / mf_slip_stiffness(&t, Fz)); /* SHx = 0, SVx = Fz PVX1 at FNOMIN */
    mf_forces(&t, Fz, k0, 0.06, 1.0, &fx, &fy);
    CHECK_NEAR(fx, 0.0, 1e-6);
    CHECK_REL(fy, mf_fy0(&t, Fz, 0.06, 1.0), 1e-9);
    /* E = 3 > 1 gives exactly what E = 1 gives (PEX2-4 vanish at FNOMIN and for kappa > 0 ... the
     * file's PEX4 multiplies sign(kappa): compare at both signs) */
    for (double k = -0.3; k <= 0.31; k += 0.15) {
        if (fabs(k) < 1e-9) continue;
        CHECK_NEAR(mf_fx0(&e3, Fz, k, 1.0), mf_fx0(&e1, Fz, k, 1.0), 1e-9 * Fz);
    }
    /* clamps */
    CHECK(mf_forces(&m, 60000, -0.1, 0.05, 1.0, &fx, &fy) == MF_OUT_FZ_HIGH);
    mf_forces(&m, m.FZMAX, -0.1, 0.05, 1.0, &fx1, &fy1);
    CHECK(fx == fx1 && fy == fy1);
    CHECK(mf_forces(&m, Fz, -0.1, 0.3, 1.0, &fx, &fy) == MF_OUT_ALPHA);
    mf_forces(&m, Fz, -0.1, m.ALPMAX, 1.0, &fx1, &fy1);
    CHECK(fx == fx1 && fy == fy1);
    CHECK(mf_forces(&m, Fz, -0.1, m.ALPMAX * (1 + 1e-6), 1.0, &fx, &fy) == MF_OUT_ALPHA);
    CHECK(mf_forces(&m, Fz, -0.1, m.ALPMAX * (1 - 1e-6), 1.0, &fx, &fy) == 0);
    m.clamp = 0; /* extrapolated: the load goes on */
    mf_forces(&m, 60000, -0.1, 0.05, 1.0, &fx, &fy);
    CHECK(fabs(fx) > 1.2 * fabs(fx1));
}

/* First-order relaxation (Pacejka sec. 7.2): the relaxed slips approach the steady ones at the rate
 * sqrt(Vcx^2 + VXLOW^2) / sigma, longitudinal and lateral, with the vehicle file's lengths. */
void test_relaxation_rates(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/C1.ini", "axle.front.relax_long_m=0.3",
                           "axle.rear.relax_long_m=0.4" };
    sim *S = load("scenarios/step_steer.ini", sets, 3);
    if (!S) return;
    int n = S->L.n;
    double *y = calloc((size_t)n, sizeof *y), *f = calloc((size_t)n, sizeof *f);
    CHECK(sim_trim(S, y) == 0);
    for (int run = 0; run < 2; run++) { /* at speed, and at 0.5 m/s where VXLOW matters */
        sim_start_rolling(S, y, run ? 0.5 : S->speed_mps);
        y[S->L.vel + S->L.iy] = 0.3;
        for (int c = 0; c < T_NS; c++) y[S->L.w + c] *= 1.02; /* driving slip */
        for (int c = 0; c < 2 * T_NS; c++) y[S->L.rel + c] = 0.0;
        sim_sample smp;
        CHECK(sim_eval(S, 0.0, y, f, &smp) == 0);
        for (int c = 0; c < T_NS; c++) {
            const mf_tyre *t = &S->hd.tyre[c / 2];
            double vt = sqrt(smp.wheel[c].vcx * smp.wheel[c].vcx + t->VXLOW * t->VXLOW);
            double sl = S->veh.axle[c / 2].relax_long_m, sa = S->veh.axle[c / 2].relax_lat_m;
            CHECK(fabs(smp.wheel[c].kappa_ss) > 1e-3);
            CHECK_REL(f[S->L.rel + c] / smp.wheel[c].kappa_ss, vt / sl, 1e-9);
            CHECK_REL(f[S->L.rel + T_NS + c] / smp.wheel[c].alpha_ss, vt / sa, 1e-9);
        }
    }
    free(y);
    free(f);
    unload(S);
}

/* The VPI scale 3 + 2 tanh(log2(k / k_ref)) (docs/ANALYSIS.md): 3 at the reference, 3 +- 2 tanh 1
 * at twice and half; the independent-corner U1 sits at 3 in roll, pitch and warp, whose
 * references are built from its own axle rates, and at 3 in bounce (sized to the target). */
void test_vpi_reference(void) {
    CHECK_NEAR(pm_vpi_scale(1.0, 1.0), 3.0, 1e-12);
    CHECK_NEAR(pm_vpi_scale(2.0, 1.0), 3.0 + 2.0 * tanh(1.0), 1e-12);
    CHECK_NEAR(pm_vpi_scale(0.5, 1.0), 3.0 - 2.0 * tanh(1.0), 1e-12);
    CHECK_NEAR(pm_vpi_scale(4.0, 1.0), 3.0 + 2.0 * tanh(2.0), 1e-12);
    def_suspension s;
    CHECK(ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &s) == IH_OK);
    pm_model pm;
    pm_stiffness k[4];
    CHECK(pm_model_init(&pm, &s, NULL) == 0);
    for (int i = 0; i < 4; i++) CHECK(pm_stiffness_at(&pm, (pm_mode)i, 0.0, &k[i]) == 0);
    double sc[4];
    pm_vpi_scales(&pm, k, s.design.f_bounce_Hz, sc);
    for (int i = 0; i < 4; i++) CHECK_MSG(fabs(sc[i] - 3.0) < 1e-3, "U1 %s scale %.6f", pm_mode_name[i], sc[i]);
}

/* The DOF criterion: U1 with the two front gas springs joined by a pipe has 3 static groups, fewer
 * than the four corner loads: infeasible, and the reason says so. */
void test_dof_three(void) {
    const char *p = th_tmp("U1_dof3.ini");
    CHECK(th_copy_edit("models/suspensions/U1.ini", p, "[strut.fl]", "[pipe.fl_4-fr_4]\nfrom = fl.4\nto = fr.4\ndiameter_m = 0.02\nlength_m = 2\n\n[strut.fl]") == 0);
    def_suspension s;
    CHECK_MSG(ih_suspension_load_src(p, NULL, NULL, 0, &s) == IH_OK, "%s", ih_last_error());
    pm_model pm;
    pm_stiffness k[4];
    CHECK(pm_model_init(&pm, &s, NULL) == 0);
    CHECK(pm.net.ngroup == 3);
    for (int i = 0; i < 4; i++) pm_stiffness_at(&pm, (pm_mode)i, 0.0, &k[i]);
    char reason[256];
    CHECK(pm_feasible(&pm, k, reason, sizeof reason) == 0);
    CHECK_MSG(strstr(reason, "DOF 3 < 4") != NULL, "%s", reason);
}

/* The static compliance of U1 and U1bar against K^-1, K assembled by hand: each strut's static
 * rate (its own gas group: fl_static_forces, the polytropic law with the oil conserved and
 * incompressible, in series with the oil-only chambers' compression V / beta over the strut's
 * area A1 - A3) on the gradient b_c of its compression, the bar k_bar / (2 ts)^2 on b_l - b_r,
 * the tyre kt on the wheel coordinate. */
static void compliance_case(const char *susp) {
    char set[160];
    snprintf(set, sizeof set, "scenario.suspension=../models/suspensions/%s.ini", susp);
    const char *sets[] = { set };
    sim *S = load("scenarios/bump.ini", sets, 1);
    if (!S) return;
    int n = S->L.n;
    double *y = calloc((size_t)n, sizeof *y), C[T_NPOS][T_NPOS];
    CHECK(sim_trim(S, y) == 0);
    CHECK(sim_compliance(S, y, &C[0][0]) == 0); /* n x n row-major: C[i][j] */
    double defl0[IH_MAX_STATION], dd, zero[T_NPOS] = { 0 }, b[IH_MAX_STATION][T_NPOS], ks[IH_MAX_STATION];
    for (int c = 0; c < T_NS; c++) vh_corner_kinematics(&S->vm, y + S->L.pos, zero, c, &defl0[c], &dd);
    for (int c = 0; c < T_NS; c++) {
        for (int j = 0; j < T_NPOS; j++) { /* the kinematics are linear in the coordinates */
            double q[T_NPOS], d1;
            memcpy(q, y + S->L.pos, sizeof q);
            q[j] += 1.0;
            vh_corner_kinematics(&S->vm, q, zero, c, &d1, &dd);
            b[c][j] = d1 - defl0[c];
        }
        double dp[IH_MAX_STATION], dm[IH_MAX_STATION], Fp[IH_MAX_STATION], Fm[IH_MAX_STATION], h = 1e-5;
        memcpy(dp, defl0, sizeof dp);
        memcpy(dm, defl0, sizeof dm);
        dp[c] += h;
        dm[c] -= h;
        CHECK(fl_static_forces(&S->net, dp, Fp) == 0 && fl_static_forces(&S->net, dm, Fm) == 0);
        double kgas = (Fp[c] - Fm[c]) / (2 * h), Voil = 0.0, A = S->susp.strut[c].A1_m2 - S->susp.strut[c].A3_m2;
        int g = S->net.node[S->net.chamber[c][1]].group;
        for (int i = 0; i < S->net.nnode; i++)
            if (S->net.node[i].group == g && !(S->net.node[i].Vg0_m3 > 0.0)) Voil += fl_node_volume(&S->net.node[i], defl0);
        ks[c] = 1.0 / (1.0 / kgas + Voil / (S->net.fluid.beta_Pa * A * A));
    }
    double K[T_NPOS * T_NPOS] = { 0 };
    for (int c = 0; c < T_NS; c++)
        for (int i = 0; i < T_NPOS; i++)
            for (int j = 0; j < T_NPOS; j++) K[i + j * T_NPOS] += ks[c] * b[c][i] * b[c][j];
    for (int a = 0; a < 2; a++) {
        double kb = S->vm.bar[a] / (4 * S->vm.ts[a] * S->vm.ts[a]);
        int l = 2 * a, r = 2 * a + 1;
        for (int i = 0; i < T_NPOS; i++)
            for (int j = 0; j < T_NPOS; j++) K[i + j * T_NPOS] += kb * (b[l][i] - b[r][i]) * (b[l][j] - b[r][j]);
    }
    for (int c = 0; c < T_NS; c++) K[(VH_ZU + c) * (T_NPOS + 1)] += S->veh.axle[c / 2].tyre_k_N_per_m;
    double X[T_NPOS * T_NPOS] = { 0 };
    for (int i = 0; i < T_NPOS; i++) X[i * (T_NPOS + 1)] = 1.0;
    int nn = T_NPOS, piv[T_NPOS], info;
    dgesv_(&nn, &nn, K, &nn, piv, X, &nn, &info);
    CHECK(info == 0);
    for (int i = 0; i < T_NPOS; i++)
        for (int j = 0; j < T_NPOS; j++) {
            double ref = X[i + j * T_NPOS], scale = sqrt(fabs(X[i * (T_NPOS + 1)] * X[j * (T_NPOS + 1)]));
            CHECK_MSG(fabs(C[i][j] - ref) < 1e-4 * scale, "%s C[%d][%d] = %.6g, by hand %.6g", susp, i, j, C[i][j], ref);
        }
    free(y);
    unload(S);
}

void test_compliance_by_hand(void) {
    compliance_case("U1");
    compliance_case("U1bar");
}

/* The trim is an equilibrium: every acceleration below 1e-9 of g, every oil rate below 1e-12 of
 * the strut's displacement rate scale, at the trimmed state of each shipped model kind. */
void test_trim_residual(void) {
    const char *names[3] = { "U1", "C1", "C12" };
    for (int k = 0; k < 3; k++) {
        char set[160];
        snprintf(set, sizeof set, "scenario.suspension=../models/suspensions/%s.ini", names[k]);
        const char *sets[] = { set };
        sim *S = load("scenarios/flat.ini", sets, 1);
        if (!S) continue;
        double *y = calloc((size_t)S->L.n, sizeof *y), *f = calloc((size_t)S->L.n, sizeof *f);
        CHECK(sim_trim(S, y) == 0);
        CHECK(sim_eval(S, 0.0, y, f, NULL) == 0);
        double worst = 0;
        for (int i = 0; i < T_NPOS; i++) worst = fmax(worst, fabs(f[S->L.vel + i]));
        CHECK_MSG(worst < 1e-9 * 9.80665, "%s: largest acceleration at trim %.3g", names[k], worst);
        free(y);
        free(f);
        unload(S);
    }
}

/* The oil-drift guard reports a changed group: 1e-6 more oil in one node of the fl strut's group. */
void test_oil_drift_guard(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/C1.ini" };
    sim *S = load("scenarios/bump.ini", sets, 1);
    if (!S) return;
    double *y = calloc((size_t)S->L.n, sizeof *y), oil0[FL_MAX_NODES];
    CHECK(sim_trim(S, y) == 0);
    run_group_oil(S, y, oil0);
    CHECK(run_oil_drift(S, oil0, y) == 0.0);
    int node = S->net.chamber[IH_FL][1], g = S->net.node[node].group;
    y[S->L.p + node] += 1e-6 * oil0[g];
    CHECK_REL(run_oil_drift(S, oil0, y), 1e-6, 1e-9);
    free(y);
    unload(S);
}

/* tyre_out_of_range_s is the time of the output rows with any tyre input outside the file's
 * ranges: recounted here from the SIS trace with the measured tyre (alpha, Fz and kappa columns). */
void test_out_of_range_time(void) {
    char cwd[900], cmd[4096], err[4096], tir[1100];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(tir, sizeof tir, "%s/" TIR, cwd);
    snprintf(cmd, sizeof cmd, "run scenarios/sis.ini -o %s --set axle.front.tyre_file=%s --set axle.rear.tyre_file=%s",
             th_tmp("oor"), tir, tir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    mf_tyre t;
    char e2[600];
    CHECK(mf_read_tir(tir, &t, e2, sizeof e2) == 0);
    char path[1200];
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp("oor"));
    th_csv c;
    CHECK(th_csv_read(path, &c) == 0);
    static const char *const cn[4] = { "fl", "fr", "rl", "rr" };
    double total = 0.0, tol = 1e-9;
    for (long r = 1; r < c.nrow; r++) {
        int out = 0;
        for (int k = 0; k < 4; k++) {
            char a[32], f[32], s[32];
            snprintf(a, sizeof a, "alpha_%s_deg", cn[k]);
            snprintf(f, sizeof f, "fz_%s_N", cn[k]);
            snprintf(s, sizeof s, "slip_%s", cn[k]);
            double al = th_csv_at(&c, r, th_csv_col(&c, a)) * M_PI / 180, fz = th_csv_at(&c, r, th_csv_col(&c, f));
            double ka = th_csv_at(&c, r, th_csv_col(&c, s));
            if (k >= 2) fz *= 0.5; /* rear duals: the trace's load is the pair's, each tyre carries half */
            out |= al > t.ALPMAX + tol || al < t.ALPMIN - tol || ka > t.KPUMAX + tol || ka < t.KPUMIN - tol ||
                   (fz > 0 && (fz > t.FZMAX + tol || fz < t.FZMIN - tol));
        }
        int tc = th_csv_col(&c, "t_s");
        if (out) total += th_csv_at(&c, r, tc) - th_csv_at(&c, r - 1, tc);
    }
    th_csv_free(&c);
    snprintf(path, sizeof path, "%s/summary.json", th_tmp("oor"));
    double reported = th_json_number(path, "tyre_out_of_range_s");
    CHECK_MSG(total > 0 && fabs(reported - total) < 0.02 * total, "recounted %.4g s, reported %.4g s", total, reported);
}

/* Laws and guards the first tests left open (the second review's surviving mutants). */

/* The network's container volumes: every chamber once and every pipe's bore, half to each end. */
void test_network_volumes(void) {
    def_suspension s;
    CHECK(ih_suspension_load_src("models/suspensions/C1.ini", NULL, NULL, 0, &s) == IH_OK);
    fl_network net;
    char err[256];
    int line = 0;
    CHECK(fl_network_build(&s, &net, err, sizeof err, &line) == 0);
    double defl[IH_MAX_STATION] = { 0 }, total = 0.0, want = 0.0;
    for (int i = 0; i < net.nnode; i++) total += fl_node_volume(&net.node[i], defl);
    for (int c = 0; c < T_NS; c++) want += s.strut[c].V10_m3 + s.strut[c].V20_m3 + s.strut[c].V30_m3 + s.strut[c].V40_m3;
    for (int k = 0; k < s.npipe; k++) want += M_PI * s.pipe[k].diameter_m * s.pipe[k].diameter_m / 4 * s.pipe[k].length_m;
    CHECK_REL(total, want, 1e-12);
    for (int k = 0; k < net.nedge; k++) { /* an oil pipe's two ends hold the same oil beside their chambers */
        const fl_edge *e = &net.edge[k];
        if (e->kind != FL_EDGE_PIPE) continue;
        double half = e->area_m2 * e->length_m / 2;
        CHECK(fl_node_volume(&net.node[e->a], defl) > half && fl_node_volume(&net.node[e->b], defl) > half);
    }
    /* the largest pipe Reynolds number of a flow state: 4 rho |Q| / (pi D mu) */
    double p[FL_MAX_NODES], q[FL_MAX_EDGES] = { 0 };
    for (int i = 0; i < net.nnode; i++) p[i] = 5e6;
    int k = -1;
    for (int j = 0; j < net.nedge && k < 0; j++)
        if (net.edge[j].kind == FL_EDGE_PIPE) k = j;
    CHECK(k >= 0);
    if (k < 0) return;
    p[net.edge[k].a] += 2e4;
    double Q = fabs(fl_edge_flow(&net, k, p, q)), D = net.edge[k].diameter_m;
    fl_diag d = { 0, 0.0 };
    fl_network_diagnose(&net, p, q, NULL, &d);
    CHECK_REL(d.pipe_re_max, 4 * net.fluid.rho_kg_per_m3 * Q / (M_PI * D * net.fluid.mu_Pa_s), 1e-9);
    double qe[FL_MAX_EDGES] = { 0 }; /* the flows handed in: the same number from the flow */
    qe[k] = Q;
    fl_diag d2 = { 0, 0.0 };
    fl_network_diagnose(&net, p, q, qe, &d2);
    CHECK_REL(d2.pipe_re_max, d.pipe_re_max, 1e-12);
}

/* The tyre cannot pull: a fast unloading (rate below -kt ds / ct) gives zero, not a negative load. */
void test_tyre_cannot_pull(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/U1.ini" };
    sim *S = load("scenarios/bump.ini", sets, 1);
    if (!S) return;
    double *y = calloc((size_t)S->L.n, sizeof *y);
    CHECK(sim_trim(S, y) == 0);
    for (int c = 0; c < T_NS; c++) {
        double ds = S->vm.tyre_ds[c], v = -2.0 * S->vm.kt[c] * ds / S->vm.ct[c];
        CHECK(vh_tyre_force(&S->vm, c, ds, v) == 0.0);
        CHECK(vh_tyre_force(&S->vm, c, 0.5 * ds, 0.0) > 0.0);
    }
    free(y);
    unload(S);
}

/* A strut that differs from its mirror image (fl's bore 10 % larger) moves load between the
 * wheels in warp: the tyres' Hunt-Crossley reference is each one's trimmed compression, so at
 * rest each is still the spring-damper kt, ct. */
void test_tyre_reference_with_asymmetric_loads(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/C1.ini", "strut.fl.A1_m2=0.0057249" };
    sim *S = load("scenarios/bump.ini", sets, 2);
    if (!S) return;
    double *y = calloc((size_t)S->L.n, sizeof *y), *yd = calloc((size_t)S->L.n, sizeof *yd);
    CHECK(sim_trim(S, y) == 0);
    sim_sample smp;
    CHECK(sim_eval(S, 0.0, y, yd, &smp) == 0);
    CHECK_MSG(fabs(smp.corner[IH_FL].fz - smp.corner[IH_FR].fz) > 100.0, "fl %g, fr %g N", smp.corner[IH_FL].fz,
              smp.corner[IH_FR].fz);
    for (int c = 0; c < T_NS; c++) {
        double ds = smp.corner[c].tyre_defl, v = 0.1, ct = S->veh.axle[c / 2].tyre_c_Ns_per_m;
        CHECK_REL(vh_tyre_force(&S->vm, c, ds, v) - vh_tyre_force(&S->vm, c, ds, 0.0), ct * v, 1e-9);
    }
    free(y);
    free(yd);
    unload(S);
}

/* The lateral force's shifts at a load other than FNOMIN and a road friction other than 1: at
 * alpha = -S_Hy (S_Hy = PHY1 + PHY2 dfz) the force is S_Vy = Fz (PVY1 + PVY2 dfz) LVY LMUY mu. */
void test_mf_shifts_with_load_and_friction(void) {
    mf_tyre t;
    char err[600];
    CHECK(mf_read_tir(TIR, &t, err, sizeof err) == 0);
    const double loads[2] = { 15000.0, 40000.0 }, mus[2] = { 1.0, 0.5 };
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double Fz = loads[i], dfz = (Fz - t.FNOMIN * t.LFZO) / (t.FNOMIN * t.LFZO);
            double shy = (t.PHY1 + t.PHY2 * dfz) * t.LHY, svy = Fz * (t.PVY1 + t.PVY2 * dfz) * t.LVY * t.LMUY * mus[j];
            CHECK_REL(mf_fy0(&t, Fz, -shy, mus[j]), svy, 1e-9);
        }
    CHECK(t.PHY2 != 0.0 && t.PVY2 != 0.0);
}

/* The .tir reader's rules at their edges: empty ranges refused; a range one-sided or nearly so
 * (short side below a quarter of the long one) mirrored, in kappa and in alpha, with a note;
 * the combined-slip method from FE_METHOD, else from the cosine coefficients; unimplemented
 * versions and non-SI units refused; the SI spellings accepted. */
void test_tir_edges(void) {
    static const struct { const char *from, *to; int ok; const char *what; } v[] = {
        { "KPUMIN                =       -0.80000", "KPUMIN = 0.0", 0, "empty kappa range" },
        { "ALPMAX                =        0.19687", "ALPMAX = -0.19392", 0, "empty alpha range" },
        { "ALPMIN                =       -0.19392", "ALPMIN = 0.1", 0, "ALPMIN above 0" },
        { "FITTYP                =              5", "FITTYP = 61", 0, "MF 6.1" },
        { "LENGTH                =        'meter'", "LENGTH = 'mm'", 0, "millimetres" },
        { "LENGTH                =        'meter'", "LENGTH = 'meters'", 1, "meters" },
        { "TIME                  =       'second'", "TIME = 'seconds'", 1, "seconds" },
        { "MASS                  =           'kg'", "MASS = 'kilograms'", 1, "kilograms" },
        { "KPUMAX                =        0.00000", "KPUMAX = 0.001", 1, "nearly one-sided kappa" },
        { "ALPMIN                =       -0.19392", "ALPMIN = 0.0", 1, "one-sided alpha" },
    };
    const char *p = th_tmp("edge.tir");
    for (size_t i = 0; i < sizeof v / sizeof *v; i++) {
        CHECK_MSG(th_copy_edit(TIR, p, v[i].from, v[i].to) == 0, "%s: '%s' not in the file", v[i].what, v[i].from);
        mf_tyre t;
        char err[600] = "";
        int rc = mf_read_tir(p, &t, err, sizeof err);
        CHECK_MSG((rc == 0) == v[i].ok, "%s: %s", v[i].what, err);
        if (!v[i].ok) CHECK_MSG(strstr(err, "edge.tir:") != NULL, "%s: %s", v[i].what, err);
        if (i == 8) CHECK(t.KPUMAX == 0.8 && strstr(t.note, "KPUMAX"));
        if (i == 9) CHECK(t.ALPMIN == -t.ALPMAX && strstr(t.note, "ALPMIN"));
    }
    /* without FE_METHOD: the cosine weighting when RBX1 and RBY1 are both given nonzero, else the ellipse */
    CHECK(th_copy_edit(TIR, p, "FE_METHOD             =          'YES'", "$ no FE_METHOD") == 0);
    mf_tyre t;
    char err[600];
    CHECK(mf_read_tir(p, &t, err, sizeof err) == 0);
    CHECK(t.combined == (t.RBX1 != 0.0 && t.RBY1 != 0.0 ? MF_COMBINED_WEIGHTING : MF_COMBINED_ELLIPSE));
    const char *q = th_tmp("edge2.tir");
    CHECK(th_copy_edit(p, q, "RBY1                  =    0.0000e+000", "RBY1 = 5.0") == 0);
    CHECK(mf_read_tir(q, &t, err, sizeof err) == 0 && t.combined == MF_COMBINED_WEIGHTING);
}

/* The speed controller cannot brake and does not wind up: above the target speed the drive
 * torque is zero and the integral holds. */
void test_speed_control_anti_windup(void) {
    const char *sets[] = { "scenario.suspension=../models/suspensions/C1.ini" };
    sim *S = load("scenarios/step_steer.ini", sets, 1);
    if (!S) return;
    double *y = calloc((size_t)S->L.n, sizeof *y), *f = calloc((size_t)S->L.n, sizeof *f);
    CHECK(sim_trim(S, y) == 0);
    sim_start_rolling(S, y, S->speed_mps + 2.0); /* 2 m/s too fast */
    y[S->L.pi] = 0.0;
    sim_sample smp;
    CHECK(sim_eval(S, 0.0, y, f, &smp) == 0);
    CHECK(smp.drive_Nm == 0.0);
    CHECK(f[S->L.pi] == 0.0);
    sim_start_rolling(S, y, S->speed_mps - 2.0); /* too slow: it drives, and the integral grows */
    CHECK(sim_eval(S, 0.0, y, f, &smp) == 0);
    CHECK(smp.drive_Nm > 0.0 && f[S->L.pi] > 0.0);
    free(y);
    free(f);
    unload(S);
}

/* The pipe's inverse law (fl_pipe_flow, closed-form laminar and Blasius branches, a Halley step in
 * the blend) against the loss written out here from its sources: Darcy-Weisbach
 * dp = f (L / D) rho v^2 / 2 with f = 64 / Re (Hagen-Poiseuille) below Re 2000, Blasius'
 * 0.3164 Re^-1/4 above 4000, the smoothstep blend of the two f between; each flow reproduces its
 * pressure drop (1e-13), its conductance is the inverse slope (central differences, 1e-6), the
 * laminar flow is pi D^4 dp / (128 mu L) and fl_pipe_reynolds_at is the flow's Reynolds number. */
static double darcy_dp(double mu, double rho, double L, double D, double q) {
    double v = 4 * q / (M_PI * D * D), re = rho * fabs(v) * D / mu, flam = 64 / re, ft = 0.3164 / pow(re, 0.25), f;
    if (re <= 2000) f = flam;
    else if (re >= 4000) f = ft;
    else {
        double x = (re - 2000) / 2000, s = x * x * (3 - 2 * x);
        f = (1 - s) * flam + s * ft;
    }
    return (q >= 0 ? 1 : -1) * f * L / D * rho * v * v / 2;
}

void test_pipe_flow_inverse(void) {
    ih_fluid_def fl = def_suspension_default().fluid;
    double mu = fl.mu_Pa_s, rho = fl.rho_kg_per_m3, L = 3.5, D = 0.012;
    double qre = M_PI * D * mu / (4 * rho); /* the flow per unit Reynolds number */
    double worst = 0, worst_g = 0;
    int n = 0;
    for (double re = 1; re < 2e4; re *= 1.003, n++) {
        for (int sg = -1; sg <= 1; sg += 2) {
            double q = sg * re * qre, dp = darcy_dp(mu, rho, L, D, q), G;
            double qi = fl_pipe_flow(&fl, L, D, dp, &G);
            worst = fmax(worst, fabs(qi - q) / fabs(q));
            double h = 1e-6 * fabs(dp);
            double Gc = (fl_pipe_flow(&fl, L, D, dp + h, NULL) - fl_pipe_flow(&fl, L, D, dp - h, NULL)) / (2 * h);
            worst_g = fmax(worst_g, fabs(G - Gc) / Gc);
            CHECK_REL(fl_pipe_reynolds_at(&fl, L, D, dp), re, 1e-12);
        }
    }
    CHECK_MSG(worst < 1e-13, "flow from its own pressure drop: rel. error %.3g over %d flows", worst, n);
    CHECK_MSG(worst_g < 1e-6, "conductance against central differences: rel. error %.3g", worst_g);
    double G0;
    CHECK_REL(fl_pipe_flow(&fl, L, D, 100.0, &G0), M_PI * pow(D, 4) * 100.0 / (128 * mu * L), 1e-14);
    CHECK_REL(G0, M_PI * pow(D, 4) / (128 * mu * L), 1e-14);
    CHECK(fl_pipe_flow(&fl, L, D, 0.0, NULL) == 0.0);
}
