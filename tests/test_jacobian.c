/* The ride model's analytic Jacobian (solver/jac.c) against central differences of sim_eval, the
 * function CVODE integrates: every shipped suspension, plus one with an inertance pipe (flow
 * states), at states away from trim where the bump stops, the valves' opening ramps, the tyre
 * damping and the cavitation floor all act; every nonzero inside sim_jacobian_pattern (the
 * structure KLU is given). On the same matrices, the Newton systems solved by KLU against SUNDIALS'
 * dense LU. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "solver/sim.h"

#define RNG_SEED 0x9E3779B97F4A7C15ULL
static unsigned long long rng = RNG_SEED; /* reseeded by each test: its states do not depend on which ran before */
static double urand(void) { /* xorshift64, uniform in [-1, 1) */
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 4503599627370496.0 - 1.0;
}

static double trim_cap[FL_MAX_NODES], trim_p[FL_MAX_NODES]; /* each node's capacitance (m^3/Pa) and pressure at trim */

/* Typical change of state i in a run: scales the error test, so a row's entries compare at the
 * size of the rate changes they cause; an oil inventory's is the change that moves its pressure
 * by 1e5 Pa. */
static double state_scale(const sim *S, int i) {
    const sim_layout *L = &S->L;
    if (i < L->vel) return 0.01; /* m or rad */
    if (i < L->p) return 0.1;
    if (i < L->q) return 1e5 * trim_cap[i - L->p];
    if (i >= L->th) return 5.0; /* a thermal gas temperature T* (K) */
    return 1e-4;
}

/* Put corner c (0 or 1, the front axle) at strut deflection d by moving the axle's wheels: the
 * strut points are lever_self zu_c + lever_other zu_o (vehicle/vehicle.c). */
static void set_front_defl(const sim *S, double *y, const double d[2]) {
    const sim_layout *L = &S->L;
    double zb[2], gs = S->vm.lever_self[0], go = S->vm.lever_other[0];
    for (int c = 0; c < 2; c++)
        zb[c] = y[L->pos + VH_Z] + S->vm.y[c] * y[L->pos + VH_PHI] - S->vm.x[c] * y[L->pos + VH_THETA] + d[c];
    double det = gs * gs - go * go;
    y[L->pos + VH_ZU + 0] = (gs * zb[0] - go * zb[1]) / det;
    y[L->pos + VH_ZU + 1] = (gs * zb[1] - go * zb[0]) / det;
}

/* The inventory of oil node i that gives liquid pressure p at the deflections of y. */
static double inventory_at(const sim *S, const double *y, int i, double p) {
    double defl[IH_MAX_STATION], dd;
    for (int c = 0; c < T_NS; c++) vh_corner_kinematics(&S->vm, y + S->L.pos, y + S->L.vel, c, &defl[c], &dd);
    return fl_node_inventory(&S->net, &S->net.node[i], p, defl);
}

/* A state away from trim: velocities, pressures and positions perturbed; variant 1 pushes the
 * front-left strut onto its bump stop and the rear-right oil bore near the cavitation pressure. */
static void perturb(const sim *S, double *y, int variant) {
    const sim_layout *L = &S->L;
    for (int i = 0; i < T_NPOS; i++) {
        y[L->pos + i] += (i == VH_PHI || i == VH_THETA ? 0.01 : 0.02) * urand();
        y[L->vel + i] = 0.6 * urand();
    }
    for (int k = 0; k < S->net.nq; k++) y[L->q + k] = 2e-4 * urand();
    for (int k = L->th; k < L->n; k++) y[k] += 8.0 * urand(); /* thermal gas temperatures off their wall's */
    if (variant == 1) { /* fl on its bump stop, fr on its rebound stop */
        double d[2] = { S->vm.bump[0] + 0.3 * S->vm.stop_w[0], -S->vm.rebound[1] - 1.7 * S->vm.stop_w[1] };
        set_front_defl(S, y, d);
    }
    /* the oil held at pressures around the trim's at the new deflections (the pure gas spaces keep
     * no oil), and in variant 1 two oil bores near the vapour pressure */
    for (int i = 0; i < S->net.nnode; i++)
        y[L->p + i] = S->net.node[i].oil0_m3 > 0.0 ? inventory_at(S, y, i, trim_p[i] + 4e5 * urand()) : 0.0;
    if (variant == 1) {
        int r = S->net.chamber[3][1], f = S->net.chamber[0][1];
        y[L->p + r] = inventory_at(S, y, r, S->net.fluid.p_cav_Pa + 3e3);
        y[L->p + f] = inventory_at(S, y, f, S->net.fluid.p_cav_Pa - 2e3);
    }
}

/* The Newton matrix I - gamma J of this Jacobian, solved by KLU and by SUNDIALS' dense LU: largest
 * difference relative to the largest solution entry. */
static double newton_solve_diff(const double *J, int n, double gamma) {
    double *A = malloc(sizeof(double) * (size_t)(n * n)), b[64];
    for (int k = 0; k < n * n; k++) A[k] = -gamma * J[k];
    for (int i = 0; i < n; i++) {
        A[i + i * n] += 1.0;
        b[i] = urand();
    }
    double d = th_klu_vs_dense(A, n, b);
    free(A);
    return d;
}

/* max over entries of the scaled error |Ja - Jd| s_j / (row scale), row scale = max_j |Jd| s_j. */
static double jac_error(sim *S, double t, const double *y0, const double *Ja, int *worst_i, int *worst_j) {
    int n = S->L.n;
    double *y = malloc(sizeof(double) * (size_t)n * 4), *fp = y + n, *fm = fp + n, *Jd = malloc(sizeof(double) * (size_t)(n * n));
    for (int j = 0; j < n; j++) {
        /* positions move the stiff oil's pressures by beta A / V per metre (~4e9 Pa/m): their steps
         * are 100x smaller, so the difference stays inside the cavitation floor's 5 kPa blend */
        double h = (j < S->L.vel ? 1e-8 : 1e-6) * state_scale(S, j);
        memcpy(y, y0, sizeof(double) * (size_t)n);
        y[j] = y0[j] + h;
        sim_eval(S, t, y, fp, NULL);
        y[j] = y0[j] - h;
        sim_eval(S, t, y, fm, NULL);
        for (int i = 0; i < n; i++) Jd[i + j * n] = (fp[i] - fm[i]) / (2.0 * h);
    }
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        double rs = 0.0;
        for (int j = 0; j < n; j++) rs = fmax(rs, fabs(Jd[i + j * n]) * state_scale(S, j));
        if (rs == 0.0) rs = 1.0;
        for (int j = 0; j < n; j++) {
            double e = fabs(Ja[i + j * n] - Jd[i + j * n]) * state_scale(S, j) / rs;
            if (e > worst) { worst = e; *worst_i = i; *worst_j = j; }
        }
    }
    free(y);
    free(Jd);
    return worst;
}

/* reverse: the restriction edges named *_a12 swap their ends a and b (test_analytic_jacobian) */
static void check_suspension_rev(const char *path, const char *label, int reverse) {
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    const char *sets[1] = { "scenario.suspension=../models/suspensions/C1.ini" };
    if (ih_scenario_load_src("scenarios/bump.ini", NULL, 0, sets, 1, &scn) != IH_OK || ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(path, NULL, NULL, 0, &s) != IH_OK) {
        CHECK_MSG(0, "%s: %s", label, ih_last_error());
        return;
    }
    sim *S = calloc(1, sizeof *S);
    CHECK(sim_init(S, &v, &s, &scn) == 0);
    int nrev = 0;
    for (int k = 0; reverse && k < S->net.nedge; k++) {
        fl_edge *e = &S->net.edge[k];
        size_t nl = strlen(e->name);
        if (e->q < 0 && nl > 4 && !strcmp(e->name + nl - 4, "_a12")) {
            int t = e->a;
            e->a = e->b;
            e->b = t;
            nrev += S->net.node[e->a].thermal;
        }
    }
    CHECK_MSG(!reverse || nrev == T_NS, "%s: %d reversed a12 valves with a thermal gas node as a", label, nrev);
    int n = S->L.n;
    double *y0 = calloc((size_t)n, sizeof(double)), *y = calloc((size_t)n, sizeof(double)), *yd = calloc((size_t)n, sizeof(double));
    double *J = calloc((size_t)(n * n), sizeof(double));
    unsigned char *mask = calloc((size_t)(n * n), 1);
    sim_jacobian_pattern(S, mask);
    CHECK_MSG(sim_trim(S, y0) == 0, "%s: %s", label, ih_last_error());
    double defl0[IH_MAX_STATION], dd;
    for (int c = 0; c < T_NS; c++) vh_corner_kinematics(&S->vm, y0 + S->L.pos, y0 + S->L.vel, c, &defl0[c], &dd);
    fl_pressures(&S->net, y0 + S->L.p, defl0, trim_p, NULL);
    for (int i = 0; i < S->net.nnode; i++) trim_cap[i] = fl_node_capacitance(&S->net, i, y0 + S->L.p, defl0);
    for (int variant = 0; variant < 2; variant++) {
        memcpy(y, y0, sizeof(double) * (size_t)n);
        perturb(S, y, variant);
        double t = 0.95; /* the front wheels on the bump: the tyre damping sees the road's rate */
        CHECK(sim_eval(S, t, y, yd, NULL) == 0);
        CHECK(sim_jacobian(S, t, y, yd, J) == 0);
        if (variant == 1) { /* the stops are engaged where the test means them to be */
            double d0, d1, v0, v1;
            vh_corner_kinematics(&S->vm, y + S->L.pos, y + S->L.vel, 0, &d0, &v0);
            vh_corner_kinematics(&S->vm, y + S->L.pos, y + S->L.vel, 1, &d1, &v1);
            CHECK(vh_stop_stiffness(&S->vm, 0, d0) > 0 && vh_stop_stiffness(&S->vm, 1, d1) > 0 &&
                  vh_stop_stiffness(&S->vm, 0, d0) < S->vm.stop_k[0] && vh_stop_stiffness(&S->vm, 1, d1) == S->vm.stop_k[1]);
        }
        for (int k = 0; k < T_NPOS; k++) /* the kinematic rows x' = v exactly */
            for (int j = 0; j < n; j++) CHECK(J[S->L.pos + k + j * n] == (j == S->L.vel + k ? 1.0 : 0.0));
        for (int k = 0; k < n * n; k++) /* every nonzero inside the structure KLU is given */
            if (J[k] != 0.0 && !mask[k]) { CHECK_MSG(0, "%s: d f_%d / d y_%d outside sim_jacobian_pattern", label, k % n, k / n); break; }
        int wi = -1, wj = -1;
        double e = jac_error(S, t, y, J, &wi, &wj);
        char ni[96] = "", nj[96] = "";
        if (wi >= 0) { sim_state_name(S, wi, ni, sizeof ni); sim_state_name(S, wj, nj, sizeof nj); }
        CHECK_MSG(e < 1e-6, "%s variant %d: scaled error %.3g at d(%s)/d(%s)", label, variant, e, ni, nj);
        for (double g = 1e-5; g < 0.2; g *= 30.0) { /* CVODE's gamma = h l0: steps of 10 us to 0.1 s */
            double d = newton_solve_diff(J, n, g);
            CHECK_MSG(d < 1e-9, "%s variant %d gamma %g: KLU vs dense LU %.3g", label, variant, g, d);
        }
    }
    free(y0);
    free(y);
    free(yd);
    free(J);
    free(mask);
    sim_free(S);
    free(S);
}

static void check_suspension(const char *path, const char *label) { check_suspension_rev(path, label, 0); }

void test_analytic_jacobian(void) {
    rng = RNG_SEED;
    static const char *const names[] = { "U1", "U1bar", "U2", "U2bar", "U3", "U3bar", "U4", "U4bar", "C1", "C2",
                                         "C3", "C4", "C5", "C6", "C7", "C8", "C9", "C10", "C11", "C12", "C13",
                                         "C14", "C15", "C16", "C17", "C18" };
    char path[128];
    for (size_t k = 0; k < sizeof names / sizeof *names; k++) {
        snprintf(path, sizeof path, "models/suspensions/%s.ini", names[k]);
        check_suspension(path, names[k]);
    }
    /* the pipe's fluid inertance makes its flow a state: C1 with one inertance pipe */
    const char *tmp = th_tmp("C1_inertance.ini");
    CHECK(th_copy_edit("models/suspensions/C1.ini", tmp, "[pipe.fl_1-rr_3]\n", "[pipe.fl_1-rr_3]\ninertance = true\n") == 0);
    check_suspension(tmp, "C1 with an inertance pipe");
    /* the optional laws: seal friction (with its pressure-dependent load, the Stribeck peak and a
     * viscous part) and thermal gas spaces, on C1 (oil-coupled, strut B) and C2 (gas-coupled strut A:
     * merged thermal annulus and gas 4 spaces) */
    /* and real nitrogen (gas*_eos = nitrogen, docs/MODEL.md, Real nitrogen), on the polytropic gas
     * (variant 1) and with the thermal gas (variant 2) */
    static const char *const opt[] = { "C1", "C2", "U3" };
    for (size_t kv = 0; kv < 3 * sizeof opt / sizeof *opt; kv++) {
        size_t k = kv % 3, var = kv / 3;
        char src[128], lab[96], *text = NULL;
        snprintf(src, sizeof src, "models/suspensions/%s.ini", opt[k]);
        snprintf(lab, sizeof lab, "%s_laws%zu.ini", opt[k], var);
        const char *out = th_tmp(lab);
        FILE *f = fopen(src, "r"), *g = fopen(out, "w");
        CHECK(f && g);
        if (!f || !g) { if (f) fclose(f); if (g) fclose(g); continue; }
        size_t cap = 0;
        ssize_t len;
        while ((len = getline(&text, &cap, f)) > 0) {
            fputs(text, g);
            if (!strncmp(text, "type = ", 7) && var > 0) {
                int a = text[7] == 'A';
                fprintf(g, "gas4_eos = nitrogen\n%s", a ? "gas3_eos = nitrogen\n" : "");
                if (var == 2) fprintf(g, "gas4_model = thermal\ngas4_tau_s = 2.5\n%s", a ? "gas3_model = thermal\ngas3_tau_s = 4\n" : "");
            } else if (!strncmp(text, "type = ", 7)) {
                int a = text[7] == 'A';
                fprintf(g, "friction_coulomb_N = 250\nfriction_pressure_m2 = 4e-5\nfriction_static_ratio = 1.5\n"
                        "friction_stribeck_mps = 0.05\nfriction_viscous_Ns_per_m = 800\nfriction_smoothing_mps = 0.003\n"
                        "gas4_model = thermal\ngas4_tau_s = 2.5\n%s", a ? "gas3_model = thermal\ngas3_tau_s = 4\n" : "");
            }
        }
        free(text);
        fclose(f);
        fclose(g);
        static const char *const what[] = { "with friction and thermal gas", "with real nitrogen",
                                            "with real nitrogen, thermal gas" };
        snprintf(lab, sizeof lab, "%s %s", opt[k], what[var]);
        check_suspension(out, lab);
    }
    /* A thermal gas node on the "a" end of a restriction edge: no loadable file makes one (a12 runs
     * from the oil bore 1 to the gas-4 node 2, a13 and oil pipes join oil nodes, gas pipes merge
     * nodes), so the network of C2 with thermal gas (friction variant) gets its a12 valves reversed
     * after the build, flow Q(p_2 - p_1) leaving node 2: the terms J[ra + ct ld] of edge_terms
     * (fluid/network.c) for e->a thermal. */
    check_suspension_rev(th_tmp("C2_laws0.ini"), "C2 with thermal gas, a12 valves reversed", 1);
}

/* ---- handling models: the tyre and planar terms (solver/jac.c) ---- */

/* Typical change of handling state i: positions 1 cm / 0.01 rad, velocities 0.1, wheel spins
 * 1 rad/s, brake torques 100 N m, the PI integral 0.01 m, relaxed slips 1e-3, inventories as
 * the ride's state_scale, flows 1e-4 m^3/s. */
static double hstate_scale(const sim *S, int i) {
    const sim_layout *L = &S->L;
    if (i < L->vel) return 0.01;
    if (i < L->vel + L->npos) return 0.1;
    if (i < L->w + S->vm.ns) return 1.0;
    if (i < L->brk + S->vm.na) return 100.0;
    if (i == L->pi) return 0.01;
    if (L->rel >= 0 && i < L->rel + 2 * S->vm.ns) return 1e-3;
    if (i < L->q) return 1e5 * trim_cap[i - L->p];
    return 1e-4;
}

/* Perturb every coefficient of the Magic Formula by up to +-frac (the mutated tyres). */
static void mutate_tyre(mf_tyre *t, double frac) {
    double *c[] = { &t->LFZO, &t->LCX, &t->LMUX, &t->LEX, &t->LKX, &t->LHX, &t->LVX, &t->LCY, &t->LMUY, &t->LEY,
                    &t->LKY, &t->LHY, &t->LVY, &t->LXAL, &t->LYKA, &t->LVYKA, &t->PCX1, &t->PDX1, &t->PDX2,
                    &t->PEX1, &t->PEX2, &t->PEX3, &t->PEX4, &t->PKX1, &t->PKX2, &t->PKX3, &t->PHX1, &t->PHX2,
                    &t->PVX1, &t->PVX2, &t->RBX1, &t->RBX2, &t->RCX1, &t->REX1, &t->REX2, &t->RHX1, &t->PCY1,
                    &t->PDY1, &t->PDY2, &t->PDY3, &t->PEY1, &t->PEY2, &t->PEY3, &t->PEY4, &t->PKY1, &t->PKY2,
                    &t->PKY3, &t->PHY1, &t->PHY2, &t->PHY3, &t->PVY1, &t->PVY2, &t->RBY1, &t->RBY2, &t->RBY3,
                    &t->RCY1, &t->REY1, &t->REY2, &t->RHY1, &t->RHY2, &t->RVY1, &t->RVY2, &t->RVY3, &t->RVY4,
                    &t->RVY5, &t->RVY6 };
    for (size_t k = 0; k < sizeof c / sizeof *c; k++) {
        *c[k] *= 1.0 + frac * urand();
        if (*c[k] == 0.0) *c[k] = 0.01 * frac * urand(); /* absent shifts become small ones */
    }
}

/* sim_jacobian of a handling model at (t, y) against central differences of sim_eval with steps
 * 1e-6 of each state's typical change (the ride positions 1e-8, as in jac_error):
 * the largest scaled error; every nonzero inside sim_jacobian_pattern. */
static double handling_error(sim *S, double t, const double *y, const char *label, char *where, size_t wlen) {
    int n = S->L.n;
    double *J = calloc((size_t)(n * n), sizeof(double)), *Jd = calloc((size_t)(n * n), sizeof(double));
    double *yp = calloc((size_t)n, sizeof(double)), *fp = calloc((size_t)n, sizeof(double)), *fm = calloc((size_t)n, sizeof(double));
    unsigned char *mask = calloc((size_t)(n * n), 1);
    sim_jacobian_pattern(S, mask);
    CHECK(sim_eval(S, t, y, fp, NULL) == 0);
    CHECK(sim_jacobian(S, t, y, fp, J) == 0);
    for (int k = 0; k < n * n; k++)
        if (J[k] != 0.0 && !mask[k]) { CHECK_MSG(0, "%s: d f_%d / d y_%d outside sim_jacobian_pattern", label, k % n, k / n); break; }
    for (int j = 0; j < n; j++) {
        double h = (j < S->L.pos + S->vm.npos ? 1e-8 : 1e-6) * hstate_scale(S, j); /* as jac_error's steps */
        memcpy(yp, y, sizeof(double) * (size_t)n);
        yp[j] = y[j] + h;
        sim_eval(S, t, yp, fp, NULL);
        yp[j] = y[j] - h;
        sim_eval(S, t, yp, fm, NULL);
        for (int i = 0; i < n; i++) Jd[i + j * n] = (fp[i] - fm[i]) / (2.0 * h);
    }
    double worst = 0.0;
    int wi = -1, wj = -1;
    for (int i = 0; i < n; i++) {
        double rs = 0.0;
        for (int j = 0; j < n; j++) rs = fmax(rs, fabs(Jd[i + j * n]) * hstate_scale(S, j));
        if (rs == 0.0) rs = 1.0;
        for (int j = 0; j < n; j++) {
            double e = fabs(J[i + j * n] - Jd[i + j * n]) * hstate_scale(S, j) / rs;
            if (e > worst) { worst = e; wi = i; wj = j; }
        }
    }
    char ni[96] = "", nj[96] = "";
    if (wi >= 0) { sim_state_name(S, wi, ni, sizeof ni); sim_state_name(S, wj, nj, sizeof nj); }
    snprintf(where, wlen, "d(%s)/d(%s)", ni, nj);
    free(J), free(Jd), free(yp), free(fp), free(fm), free(mask);
    return worst;
}

/* One handling scenario (with sets), optionally with mutated tyres: trimmed, rolling, then off
 * its trim (side slip, yaw and roll rates, wheel slips, brake torques, a drive force, relaxed
 * slips), at a time the handwheel (or the brakes) are acting. */
static void check_handling(const char *scenario, const char *const *sets, int nsets, int mutate, const char *label) {
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    if (ih_scenario_load_src(scenario, NULL, 0, NULL, 0, &scn) != IH_OK || ih_vehicle_load_src(scn.vehicle_path, NULL, sets, nsets, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &s) != IH_OK) {
        CHECK_MSG(0, "%s: %s", label, ih_last_error());
        return;
    }
    sim *S = calloc(1, sizeof *S);
    CHECK(sim_init(S, &v, &s, &scn) == 0);
    int n = S->L.n;
    double *y0 = calloc((size_t)n, sizeof(double)), *y = calloc((size_t)n, sizeof(double));
    CHECK_MSG(sim_trim(S, y0) == 0, "%s: %s", label, ih_last_error());
    double defl0[IH_MAX_STATION], dd;
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, y0 + S->L.pos, y0 + S->L.vel, c, &defl0[c], &dd);
    for (int i = 0; i < S->net.nnode; i++) trim_cap[i] = fl_node_capacitance(&S->net, i, y0 + S->L.p, defl0);
    sim_start_rolling(S, y0, S->speed_mps);
    if (mutate)
        for (int a = 0; a < S->hd.na; a++) {
            mutate_tyre(&S->hd.tyre[a], 0.2);
            S->hd.tyre[a].combined = mutate == 2 ? MF_COMBINED_ELLIPSE : MF_COMBINED_WEIGHTING;
        }
    double t = scn.steer.kind != IH_STEER_NONE ? scn.steer.start_s + 0.2 : scn.brake.start_s + 0.5;
    const sim_layout *L = &S->L;
    double worst = 0.0;
    char wworst[200] = "";
    for (int variant = 0; variant < 2; variant++) {
        memcpy(y, y0, sizeof(double) * (size_t)n);
        y[L->vel + L->iy] += 0.8 * urand();
        y[L->vel + L->ipsi] += 0.15 * urand();
        y[L->vel + VH_PHI] += 0.05 * urand();
        y[L->pos + VH_PHI] += 0.01 * urand();
        y[L->pos + L->ipsi] += 0.3 * urand();
        for (int c = 0; c < S->vm.ns; c++) {
            y[L->w + c] *= 1.0 + (variant ? 0.15 : 0.03) * urand(); /* variant 1: past the slip peak */
            y[L->vel + VH_ZU + c] += 0.2 * urand();
        }
        for (int a = 0; a < S->vm.na; a++) y[L->brk + a] = 3000.0 * fabs(urand());
        y[L->pi] = 0.3 + 0.1 * urand(); /* a drive force, away from the anti-windup kink */
        if (L->rel >= 0)
            for (int k = 0; k < 2 * S->vm.ns; k++) y[L->rel + k] = 0.02 * urand();
        char where[200];
        double e = handling_error(S, t, y, label, where, sizeof where);
        CHECK_MSG(e < 1e-5, "%s variant %d: scaled error %.3g at %s", label, variant, e, where);
        if (e > worst) { worst = e; snprintf(wworst, sizeof wworst, "%s", where); }
    }
    printf("  %s: largest scaled error %.2g at %s\n", label, worst, wworst);
    S->trimming = 1; /* the trim holds the mechanical rates at zero: no Jacobian of that */
    double *J = calloc((size_t)(n * n), sizeof(double));
    CHECK(sim_jacobian(S, 0.0, y0, y0, J) == -1);
    S->trimming = 0;
    free(J), free(y0), free(y);
    sim_free(S);
    free(S);
}

/* check_handling of each scenario as it is, with the relaxation sets, with mutated tyres (the cosine
 * weighting if cosine) and with mutated tyres, the friction ellipse and the sets; what names the sets. */
static void check_scenarios(const char *const *scn, size_t n, const char *const *sets, int nsets, int cosine, const char *what) {
    char label[200];
    for (size_t k = 0; k < n; k++) {
        check_handling(scn[k], NULL, 0, 0, scn[k]);
        snprintf(label, sizeof label, "%s, %s", scn[k], what);
        check_handling(scn[k], sets, nsets, 0, label);
        snprintf(label, sizeof label, "%s, mutated tyres (cosine weighting)", scn[k]);
        if (cosine) check_handling(scn[k], NULL, 0, 1, label);
        snprintf(label, sizeof label, "%s, mutated tyres (friction ellipse), %s", scn[k], what);
        check_handling(scn[k], sets, nsets, 2, label);
    }
}

void test_handling_jacobian(void) {
    rng = RNG_SEED;
    static const char *const scn[] = { "scenarios/step_steer.ini", "scenarios/fishhook.ini", "scenarios/sis.ini",
                                       "scenarios/braking.ini", "scenarios/brake_in_turn.ini" };
    static const char *const relax[] = { "axle.front.relax_long_m=0.4", "axle.front.relax_lat_m=0.6",
                                         "axle.rear.relax_long_m=0.5", "axle.rear.relax_lat_m=0.7" };
    check_scenarios(scn, sizeof scn / sizeof *scn, relax, 4, 1, "relaxation lengths");
    /* three axles (a 6x4: steer axle, tandem bogie driven half each), a rear steer on the last
     * axle with the relaxation lengths set */
    static const char *const scn3[] = { "tests/fixtures/truck_6x4_step.ini", "tests/fixtures/truck_6x4_fishhook.ini",
                                        "tests/fixtures/truck_6x4_brake_turn.ini" };
    static const char *const relax3[] = { "axle.1.relax_long_m=0.4", "axle.1.relax_lat_m=0.6", "axle.2.relax_long_m=0.5",
                                          "axle.3.relax_lat_m=0.7", "axle.3.steering_ratio=-60" };
    check_scenarios(scn3, sizeof scn3 / sizeof *scn3, relax3, 5, 0, "relaxation lengths, rear steer");
}
