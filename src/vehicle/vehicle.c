/* Ride-core vehicle equations (MODEL.md 5; Gillespie, Fundamentals of Vehicle Dynamics, ch. 5).
 * Invariants: small-angle kinematics z_b = z + y phi - x theta; strut forces act up on the body
 * and down on the wheel; gravity acts on every mass; the tyre force is never negative. */
#include <math.h>
#include <stdio.h>

#include "vehicle/vehicle.h"

double vh_axle_x(const def_vehicle *v, int a) {
    if (v->naxle == 2) return a == 0 ? v->lf_m : -v->lr_m;
    return v->axle[a].x_m;
}

void vh_axle_section(const def_vehicle *v, int a, char *sec, size_t len) {
    if (v->naxle == 2 && v->axle[0].x_m == 0.0) snprintf(sec, len, "axle.%s", a ? "rear" : "front"); /* numbered: x_1 > 0 */
    else snprintf(sec, len, "axle.%d", a + 1);
}

/* S_k = sum_a K_a x_a^k, k = 0, 1, 2, of the axles' tyre springs K_a = 2 kt_a. */
static void tyre_spring_moments(const def_vehicle *v, double S[3]) {
    S[0] = S[1] = S[2] = 0.0;
    for (int a = 0; a < v->naxle; a++) {
        double K = 2.0 * v->axle[a].tyre_k_N_per_m, x = v->axle[a].x_m;
        S[0] += K, S[1] += K * x, S[2] += K * x * x;
    }
}

/* Two axles: the lever rule. More: loads F_a = K_a (z - x_a theta) on springs K_a = 2 kt_a (the
 * axle's two tyres) with sum F_a = W and sum F_a x_a = 0 (moments about the CG), so
 * F_a / W = K_a (S2 - x_a S1) / (S0 S2 - S1^2), S_k = sum K_a x_a^k (Timoshenko and Young,
 * Elements of Strength of Materials, a rigid bar on elastic supports). */
void vh_static_shares(const def_vehicle *v, double share[IH_MAX_AXLE]) {
    if (v->naxle == 2) {
        double L = v->lf_m + v->lr_m;
        share[0] = v->lr_m / L;
        share[1] = v->lf_m / L;
        return;
    }
    double S[3];
    tyre_spring_moments(v, S);
    for (int a = 0; a < v->naxle; a++)
        share[a] = 2.0 * v->axle[a].tyre_k_N_per_m * (S[2] - v->axle[a].x_m * S[1]) / (S[0] * S[2] - S[1] * S[1]);
}

/* The same rigid body under a pure pitch moment M (sum F_a = 0, sum F_a x_a = M): F_a / M =
 * K_a (S0 x_a - S1) / (S0 S2 - S1^2); two axles: 1 / L and -1 / L. */
void vh_moment_shares(const def_vehicle *v, double g[IH_MAX_AXLE]) {
    if (v->naxle == 2) {
        double L = v->lf_m + v->lr_m;
        g[0] = 1.0 / L;
        g[1] = -1.0 / L;
        return;
    }
    double S[3];
    tyre_spring_moments(v, S);
    for (int a = 0; a < v->naxle; a++)
        g[a] = 2.0 * v->axle[a].tyre_k_N_per_m * (S[0] * v->axle[a].x_m - S[1]) / (S[0] * S[2] - S[1] * S[1]);
}

void vh_model_init(vh_model *vm, const def_vehicle *v, const def_suspension *s) {
    vm->m = v->mass_kg;
    vm->Ixx = v->Ixx_kg_m2;
    vm->Iyy = v->Iyy_kg_m2;
    vm->na = v->naxle;
    vm->ns = 2 * v->naxle;
    vm->npos = 3 + vm->ns;
    double share[IH_MAX_AXLE];
    vh_static_shares(v, share);
    for (int c = 0; c < vm->ns; c++) {
        int a = c / 2; /* axle, front to rear */
        const def_axle *ax = &v->axle[a];
        vm->x[c] = vh_axle_x(v, a);
        vm->y[c] = ((c % 2 == 0) ? ax->strut_half_m : -ax->strut_half_m) - v->cg_lateral_m; /* from the CG */
        vm->mu[c] = ax->unsprung_kg;
        vm->kt[c] = ax->tyre_k_N_per_m;
        vm->ct[c] = ax->tyre_c_Ns_per_m;
        vm->bump[c] = s->strut[c].bump_m;
        vm->rebound[c] = s->strut[c].rebound_m;
        vm->stop_k[c] = s->strut[c].stop_k_N_per_m;
        vm->stop_w[c] = s->strut[c].stop_ramp_m;
        /* front axle at road distance 0 at t = 0; two axles: the rear at -(lf + lr) */
        vm->s0[c] = a == 0 ? 0.0 : v->naxle == 2 ? -(v->lf_m + v->lr_m) : ax->x_m - v->axle[0].x_m;
        /* the first estimate of the tyre's static compression (the trim sets it where the tyre
         * carries load): of three or more axles the rigid-beam share can be negative (the CG close
         * to an end axle): that tyre hangs free at first and ds stays a compression, its wheel's */
        vm->tyre_ds[c] = (0.5 * v->mass_kg * fmax(share[a], 0.0) + ax->unsprung_kg) * IH_G_MPS2 / ax->tyre_k_N_per_m;
    }
    for (int a = 0; a < vm->na; a++) {
        vm->ts[a] = v->axle[a].strut_half_m;
        vm->track[a] = v->axle[a].track_m;
        vm->bar[a] = s->bar_Nm_per_rad[a];
        /* rigid axle beam (MODEL.md 5): heights zl, zr at the tyres (+-T/2), so a strut at +-ts
         * moves by (1/2 + ts/T) of its own wheel's height and (1/2 - ts/T) of the other's; a
         * tyre compliance dzu rolls the axle by dzu / T */
        double r = vm->ts[a] / vm->track[a];
        vm->lever_self[a] = 0.5 + r;
        vm->lever_other[a] = 0.5 - r;
    }
}

void vh_corner_kinematics(const vh_model *vm, const double *pos, const double *vel, int c, double *defl, double *ddefl) {
    int a = c / 2, o = c ^ 1; /* the other wheel of the axle */
    double gs = vm->lever_self[a], go = vm->lever_other[a];
    double zb = pos[VH_Z] + vm->y[c] * pos[VH_PHI] - vm->x[c] * pos[VH_THETA];
    double vb = vel[VH_Z] + vm->y[c] * vel[VH_PHI] - vm->x[c] * vel[VH_THETA];
    *defl = gs * pos[VH_ZU + c] + go * pos[VH_ZU + o] - zb;
    *ddefl = gs * vel[VH_ZU + c] + go * vel[VH_ZU + o] - vb;
}

/* Quadratic engagement over the ramp w, then linear: C1 and exactly zero before contact. */
static double engage(double e, double w) {
    if (e <= 0.0) return 0.0;
    if (e < w) return 0.5 * e * e / w;
    return e - 0.5 * w;
}

double vh_stop_force(const vh_model *vm, int c, double defl) {
    double k = vm->stop_k[c], w = vm->stop_w[c];
    return k * engage(defl - vm->bump[c], w) - k * engage(-defl - vm->rebound[c], w);
}

/* d engage / d e: 0 before contact, e / w on the ramp, 1 beyond. */
static double engage_slope(double e, double w) {
    if (e <= 0.0) return 0.0;
    return e < w ? e / w : 1.0;
}

double vh_stop_stiffness(const vh_model *vm, int c, double defl) {
    double k = vm->stop_k[c], w = vm->stop_w[c];
    return k * engage_slope(defl - vm->bump[c], w) + k * engage_slope(-defl - vm->rebound[c], w);
}

/* Unilateral tyre with damping proportional to the compression (Hunt and Crossley, ASME J. Appl.
 * Mech. 42, 1975): F = delta (kt + (ct / ds) ddelta) for delta > 0, never below zero. At the static
 * compression ds it is the spring-damper kt, ct (so the linearised tyre at trim is that), and it
 * vanishes with delta, so touch-down is continuous (a plain kt delta + ct ddelta jumps by ct ddelta). */
double vh_tyre_force(const vh_model *vm, int c, double delta, double ddelta) {
    if (delta <= 0.0) return 0.0;
    double f = delta * (vm->kt[c] + vm->ct[c] / vm->tyre_ds[c] * ddelta);
    return f > 0.0 ? f : 0.0;
}

void vh_tyre_force_slope(const vh_model *vm, int c, double delta, double ddelta, double *k, double *d) {
    double cd = vm->ct[c] / vm->tyre_ds[c];
    int on = delta > 0.0 && vm->kt[c] + cd * ddelta > 0.0; /* the branch vh_tyre_force takes */
    *k = on ? vm->kt[c] + cd * ddelta : 0.0;
    *d = on ? cd * delta : 0.0;
}

/* The bar resists the axle's relative roll angle (defl_l - defl_r) / (2 ts) with rate k_bar:
 * moment k_bar * angle, carried by equal and opposite forces at the struts, lever 2 ts. */
void vh_bar_forces(const vh_model *vm, const double defl[IH_MAX_STATION], double fbar[IH_MAX_STATION]) {
    for (int a = 0; a < vm->na; a++) {
        int l = 2 * a, r = 2 * a + 1;
        double ts = vm->ts[a];
        double f = vm->bar[a] * (defl[l] - defl[r]) / (4.0 * ts * ts);
        fbar[l] = f;
        fbar[r] = -f;
    }
}

void vh_bar_gain(const vh_model *vm, double K[IH_MAX_STATION][IH_MAX_STATION]) {
    for (int i = 0; i < vm->ns; i++)
        for (int j = 0; j < vm->ns; j++) K[i][j] = 0.0;
    for (int a = 0; a < vm->na; a++) { /* the same law as vh_bar_forces */
        int l = 2 * a, r = 2 * a + 1;
        double g = vm->bar[a] / (4.0 * vm->ts[a] * vm->ts[a]);
        K[l][l] = K[r][r] = g;
        K[l][r] = K[r][l] = -g;
    }
}

void vh_ride_accel(const vh_model *vm, const double fs[IH_MAX_STATION], const double fz[IH_MAX_STATION], const vh_ext *ext,
                   double acc[VH_NPOS_MAX]) {
    double F = ext ? ext->Fz : 0.0, Mx = ext ? ext->Mx : 0.0, My = ext ? ext->My : 0.0;
    for (int c = 0; c < vm->ns; c++) {
        int a = c / 2, o = c ^ 1;
        F += fs[c];
        Mx += fs[c] * vm->y[c];  /* up-force on the left lifts the left side: +roll */
        My -= fs[c] * vm->x[c];  /* up-force at the front lifts the nose: -pitch */
        /* generalised force on zu_c: the strut forces through the transpose of the strut-point map */
        double fu = vm->lever_self[a] * fs[c] + vm->lever_other[a] * fs[o];
        acc[VH_ZU + c] = (fz[c] - fu + (ext ? ext->fw[c] : 0.0)) / vm->mu[c] - IH_G_MPS2;
    }
    acc[VH_Z] = F / vm->m - IH_G_MPS2;
    acc[VH_PHI] = Mx / vm->Ixx;
    acc[VH_THETA] = My / vm->Iyy;
}

void vh_ride_accel_gain(const vh_model *vm, double dfs[VH_NPOS_MAX][IH_MAX_STATION], double dfz[VH_NPOS_MAX][IH_MAX_STATION]) {
    for (int i = 0; i < vm->npos; i++)
        for (int c = 0; c < vm->ns; c++) dfs[i][c] = dfz[i][c] = 0.0;
    for (int c = 0; c < vm->ns; c++) { /* term by term as in vh_ride_accel */
        int a = c / 2;
        dfs[VH_Z][c] = 1.0 / vm->m;
        dfs[VH_PHI][c] = vm->y[c] / vm->Ixx;
        dfs[VH_THETA][c] = -vm->x[c] / vm->Iyy;
        dfs[VH_ZU + c][c] = -vm->lever_self[a] / vm->mu[c];
        dfs[VH_ZU + c][c ^ 1] = -vm->lever_other[a] / vm->mu[c];
        dfz[VH_ZU + c][c] = 1.0 / vm->mu[c];
    }
}
