/* Fixed-body properties. Invariants: the body is held fixed and the struts are driven with the
 * paper's mode shapes (Fig. 14); stiffness is the central-difference derivative of the quasi-static
 * forces (incompressible oil, polytropic gas, no flow), damping the steady-flow dissipative force. */
#include "analysis/props.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/statics.h"
#include "solver/sim.h"
#include "core/core.h"
#include "vehicle/vehicle.h"

const char *const pm_mode_name[4] = { "bounce", "roll", "pitch", "warp" };

/* Paper section 5.1: bounce all equal; roll fl, rl one way; pitch front one way; warp fl, rr. */
static const double shape[4][PM_NSTRUT] = { { 1, 1, 1, 1 }, { 1, -1, 1, -1 }, { 1, 1, -1, -1 }, { 1, -1, -1, 1 } };

void pm_mode_shape(pm_mode mode, double x, double defl[IH_MAX_STATION]) {
    for (int c = 0; c < PM_NSTRUT; c++) defl[c] = shape[mode][c] * x;
}

/* The static modes' names for 3+ axles (index i: degree i / 2 in the axle position, side-symmetric
 * for even i, antisymmetric for odd); two axles name 3 "warp" (pm_mode_name). */
static const char *const mode_name_n[PM_MAX_MODE] = { "bounce", "roll", "pitch", "twist1", "bend2", "twist2",
                                                      "bend3", "twist3", "bend4", "twist4", "bend5", "twist5" };

/* Shapes of N axles (docs/ANALYSIS.md "Any number of axles"): the discrete orthogonal polynomials
 * P_0 .. P_{N-1} in the axle positions (Gram-Schmidt of 1, u, u^2, ... over the axles, equal
 * weights; Forsythe, J. SIAM 5 (1957) 74), each scaled to max |P_d| = 1 and positive at the first
 * axle. Mode i: P_{i/2} on both sides (even i) or +P_{i/2} left, -P_{i/2} right (odd i). Two axles
 * give the paper's Fig. 14 shapes exactly: P_0 = {1, 1}, P_1 = {1, -1}. */
static void shapes_n(pm_model *m) {
    int N = m->naxle;
    if (N == 2) { /* the paper's table itself: two-axle results bit for bit */
        for (int i = 0; i < 4; i++) pm_mode_shape((pm_mode)i, 1.0, m->shape[i]);
        return;
    }
    double P[IH_MAX_AXLE][IH_MAX_AXLE], xm = 0.0, span = fabs(m->x[0] - m->x[N - 1]);
    for (int a = 0; a < N; a++) xm += m->x[a] / N;
    for (int d = 0; d < N; d++) {
        for (int a = 0; a < N; a++) P[d][a] = pow((m->x[a] - xm) / span, d); /* u in [-1, 1]: conditioned */
        for (int e = 0; e < d; e++) { /* modified Gram-Schmidt against the lower degrees */
            double pe = 0.0, ee = 0.0;
            for (int a = 0; a < N; a++) pe += P[d][a] * P[e][a], ee += P[e][a] * P[e][a];
            for (int a = 0; a < N; a++) P[d][a] -= pe / ee * P[e][a];
        }
        double mx = 0.0;
        for (int a = 0; a < N; a++) mx = fmax(mx, fabs(P[d][a]));
        double sgn = P[d][0] < 0 ? -1.0 : 1.0;
        for (int a = 0; a < N; a++) P[d][a] = fabs(P[d][a]) < 1e-12 * mx ? 0.0 : sgn * P[d][a] / mx;
    }
    for (int i = 0; i < m->ns; i++)
        for (int c = 0; c < m->ns; c++) m->shape[i][c] = (i % 2 && c % 2 ? -1.0 : 1.0) * P[i / 2][c / 2] + 0.0; /* no -0 */
}

/* The load each wheel station's strut carries with the vehicle at rest on a flat road (sim_trim:
 * the statically indeterminate split of three or more axles through the struts' and tyres'
 * compliances, circuits included), into F (N, up on the body). 0, or -1 with ih_last_error. */
static int trimmed_strut_loads(const def_vehicle *veh, const def_suspension *s, double F[IH_MAX_STATION]) {
    def_scenario scn = def_scenario_default(); /* a ride model at rest */
    sim *S = calloc(1, sizeof *S);
    if (!S) { ih_set_error("%s with %s: out of memory", s->path, veh->path); return -1; }
    if (sim_init(S, veh, s, &scn) != 0) { free(S); return -1; } /* a ride model: nothing to free on failure */
    double *y = calloc((size_t)S->L.n, sizeof *y), *f = calloc((size_t)S->L.n, sizeof *f);
    sim_sample smp;
    int rc = y && f && sim_trim(S, y) == 0 && sim_eval(S, 0.0, y, f, &smp) == 0 ? 0 : -1;
    for (int c = 0; rc == 0 && c < s->nstrut; c++) F[c] = smp.fstrut[c];
    if (rc != 0) { /* the trim's own message names the vehicle alone */
        char why[1100];
        snprintf(why, sizeof why, "%s", !y || !f ? "out of memory" : ih_last_error());
        ih_set_error("%s with %s: the fixed-body properties of %d axles take their corner masses from the trim at "
                     "rest, which failed: %s", s->path, veh->path, veh->naxle, why);
    }
    free(y);
    free(f);
    sim_free(S);
    free(S);
    return rc;
}

/* Masses and levers of a vehicle: two axles the lever rule (vh_static_shares); three or more the
 * mass each axle's struts carry on the vehicle at rest, their trimmed static loads over g (the
 * split is statically indeterminate: a rigid-beam estimate on the tyres would ignore circuits that
 * move load between axles, as a bogie's equalisation does). 0, or -1. */
static int geometry_of_vehicle(pm_model *m, const def_vehicle *veh, const def_suspension *s) {
    double share[IH_MAX_AXLE], F[IH_MAX_STATION];
    vh_static_shares(veh, share);
    if (m->naxle > 2 && trimmed_strut_loads(veh, s, F) != 0) return -1;
    for (int a = 0; a < m->naxle; a++) {
        m->m_corner[a] = m->naxle == 2 ? 0.5 * veh->mass_kg * share[a] : 0.5 * (F[2 * a] + F[2 * a + 1]) / IH_G_MPS2;
        m->ts[a] = veh->axle[a].strut_half_m;
        m->x[a] = vh_axle_x(veh, a);
    }
    m->lf = veh->lf_m;
    m->lr = veh->lr_m;
    m->has_geometry = 1;
    return 0;
}

/* The geometry without a vehicle: two axles the [design]'s, or unit levers; more axles (no
 * [design] of theirs) equally spaced 1 m apart with unit half spacings, shapes only. */
static void geometry_default(pm_model *m, const def_suspension *s) {
    int N = m->naxle;
    for (int a = 0; a < N; a++) m->ts[a] = 1.0, m->x[a] = 0.5 * (N - 1) - a;
    m->lf = m->lr = 1.0;
    if (N == 2) m->x[0] = 1.0, m->x[1] = -1.0;
    if (N == 2 && s->design.present) {
        for (int a = 0; a < 2; a++) {
            m->m_corner[a] = s->design.m_corner_kg[a];
            m->ts[a] = s->design.ts_m[a];
        }
        m->lf = s->design.lf_m;
        m->lr = s->design.lr_m;
        m->x[0] = m->lf, m->x[1] = -m->lr;
        m->has_geometry = 1;
    } else if (N > 2) {
        m->lf = m->x[0], m->lr = -m->x[N - 1];
    }
}

int pm_model_init(pm_model *m, const def_suspension *s, const def_vehicle *veh) {
    memset(m, 0, sizeof *m);
    m->susp = *s;
    char err[512];
    int line;
    if (s->nstrut < 4 || s->nstrut > IH_MAX_STATION || s->nstrut % 2) {
        ih_set_error("%s: %d struts (valid: two per axle, 4 to %d)", s->path, s->nstrut, IH_MAX_STATION);
        return -1;
    }
    if (veh && 2 * veh->naxle != s->nstrut) {
        ih_set_error("%s: this vehicle has %d axles, the suspension %s %d struts (valid: two struts per axle)", veh->path,
                     veh->naxle, s->path, s->nstrut);
        return -1;
    }
    m->ns = s->nstrut;
    m->naxle = s->nstrut / 2;
    if (fl_network_build(s, &m->net, err, sizeof err, &line) != 0) {
        ih_set_error("%s:%d: %s", s->path, line, err);
        return -1;
    }
    if (veh && geometry_of_vehicle(m, veh, s) != 0) return -1;
    if (!veh) geometry_default(m, s);
    shapes_n(m);
    return 0;
}

/* Anti-roll bar forces as in the vehicle model (src/vehicle/vehicle.c). */
int pm_forces(const pm_model *m, const double defl[IH_MAX_STATION], double F[IH_MAX_STATION]) {
    if (fl_static_forces(&m->net, defl, F) != 0) return -1;
    for (int a = 0; a < m->naxle; a++) {
        double ts = m->ts[a], f = m->susp.bar_Nm_per_rad[a] * (defl[2 * a] - defl[2 * a + 1]) / (4.0 * ts * ts);
        F[2 * a] += f;
        F[2 * a + 1] -= f;
    }
    return 0;
}

int pm_corner_rates(const pm_model *m, pm_mode mode, double x, double d[IH_MAX_STATION]) {
    const double h = 1e-6;
    double dp[IH_MAX_STATION] = { 0 }, dm[IH_MAX_STATION] = { 0 }, Fp[IH_MAX_STATION], Fm[IH_MAX_STATION];
    for (int c = 0; c < m->ns; c++) dp[c] = m->shape[mode][c] * (x + h), dm[c] = m->shape[mode][c] * (x - h);
    if (pm_forces(m, dp, Fp) != 0 || pm_forces(m, dm, Fm) != 0) return -1;
    for (int c = 0; c < m->ns; c++) d[c] = (Fp[c] - Fm[c]) / (2 * h);
    return 0;
}

int pm_stiffness_matrix(const pm_model *m, const double defl[IH_MAX_STATION], double K[IH_MAX_STATION][IH_MAX_STATION]) {
    const double h = 1e-6;
    for (int j = 0; j < m->ns; j++) {
        double dp[IH_MAX_STATION], dm[IH_MAX_STATION], Fp[IH_MAX_STATION], Fm[IH_MAX_STATION];
        memcpy(dp, defl, sizeof dp);
        memcpy(dm, defl, sizeof dm);
        dp[j] += h;
        dm[j] -= h;
        if (pm_forces(m, dp, Fp) != 0 || pm_forces(m, dm, Fm) != 0) return -1;
        for (int i = 0; i < m->ns; i++) K[i][j] = (Fp[i] - Fm[i]) / (2 * h);
    }
    return 0;
}

/* Warp stiffness as Eq. 8 means it, for any wiring: the wheels at the struts are twisted by a warp
 * angle psi (front axle rolled by +psi/2, rear by -psi/2) while the body is free to roll, which is
 * what makes Eq. 8 a series combination; k_w is the second derivative of the strut energy at the
 * body's equilibrium roll, k_w = s'Ks - (s'Ky)^2 / (y'Ky), s the warp input and y the body roll's
 * map (defl = -y_c phi). For independent front and rear axles it is their roll stiffnesses in
 * series at any amplitude (Eq. 8); where a wiring couples the axles (pitch-plane or X pipes) Eq. 8's
 * per-axle rates are not independent and their series formula can even be negative (C12), while
 * k_w stays >= 0 for any positive semi-definite K (a gas-spring network's K is a sum of rank-one
 * terms n p_abs / V a a'). */
static int warp_condensed(const pm_model *m, const double K[IH_MAX_STATION][IH_MAX_STATION], double *kw) {
    double sw[IH_MAX_STATION] = { 0.5 * m->ts[0], -0.5 * m->ts[0], -0.5 * m->ts[1], 0.5 * m->ts[1] };
    double yv[IH_MAX_STATION] = { m->ts[0], -m->ts[0], m->ts[1], -m->ts[1] };
    double sks = 0.0, sky = 0.0, yky = 0.0;
    for (int i = 0; i < PM_NSTRUT; i++)
        for (int j = 0; j < PM_NSTRUT; j++) {
            sks += sw[i] * K[i][j] * sw[j];
            sky += sw[i] * K[i][j] * yv[j];
            yky += yv[i] * K[i][j] * yv[j];
        }
    if (!(yky > 0.0)) return -1; /* the body is not held in roll */
    *kw = sks - sky * sky / yky;
    return 0;
}

int pm_stiffness_at(const pm_model *m, pm_mode mode, double x, pm_stiffness *o) {
    double d[IH_MAX_STATION];
    if (m->naxle != 2) {
        ih_set_error("%s: the paper's front/rear mode stiffness is of two axles; this suspension has %d (its %d modes: "
                     "pm_mode_stiffness)", m->susp.path, m->naxle, pm_mode_count(m));
        return -1;
    }
    if (pm_corner_rates(m, mode, x, d) != 0) return -1;
    double tf2 = m->ts[0] * m->ts[0], tr2 = m->ts[1] * m->ts[1];
    o->rsdr = o->k_series = NAN;
    switch (mode) {
    case PM_BOUNCE: /* Eq. 5 */
        o->k_front = d[IH_FL] + d[IH_FR];
        o->k_rear = d[IH_RL] + d[IH_RR];
        o->k_total = o->k_front + o->k_rear;
        break;
    case PM_ROLL: /* Eq. 6 */
        o->k_front = (d[IH_FL] - d[IH_FR]) * tf2;
        o->k_rear = (d[IH_RL] - d[IH_RR]) * tr2;
        o->k_total = o->k_front + o->k_rear;
        if (m->has_geometry) o->rsdr = (o->k_front / m->m_corner[0]) / (o->k_rear / m->m_corner[1]);
        break;
    case PM_PITCH: /* Eq. 7: rear forces enter with the rear deflection -x */
        o->k_front = (d[IH_FL] + d[IH_FR]) * m->lf;
        o->k_rear = -(d[IH_RL] + d[IH_RR]) * m->lr;
        o->k_total = (o->k_front + o->k_rear) * 0.5 * (m->lf + m->lr);
        break;
    case PM_WARP: { /* per axle: the roll moment under the paper's warp shape (the rear taken about
                     * its own warp deflection, rr compressing with fl); total: warp_condensed */
        o->k_front = (d[IH_FL] - d[IH_FR]) * tf2;
        o->k_rear = (d[IH_RR] - d[IH_RL]) * tr2;
        o->k_series = o->k_front * o->k_rear / (o->k_front + o->k_rear);
        double defl[IH_MAX_STATION], K[IH_MAX_STATION][IH_MAX_STATION];
        pm_mode_shape(PM_WARP, x, defl);
        if (pm_stiffness_matrix(m, defl, K) != 0 || warp_condensed(m, K, &o->k_total) != 0) return -1;
        break;
    }
    }
    return 0;
}

/* ---------------------------------------------------------------- any number of axles */

static int holds_four(const pm_model *m, const double kt[4], const char *what, const char *const unit[4], char *reason,
                      size_t len);

int pm_mode_count(const pm_model *m) { return m->ns; }

const char *pm_mode_label(const pm_model *m, int mode) {
    if (mode < 0 || mode >= m->ns) return NULL;
    return m->naxle == 2 ? pm_mode_name[mode] : mode_name_n[mode];
}

int pm_mode_index(const pm_model *m, const char *name) {
    for (int i = 0; name && i < m->ns; i++)
        if (!strcmp(name, pm_mode_label(m, i))) return i;
    return -1;
}

/* The strut deflections of the body's rigid motions: Y[0] heave (1 at every strut), Y[1] roll
 * (+-ts, left compressing), Y[2] pitch (x from the CG, the front compressing): the body-free
 * articulations condense these out. */
static void body_motions(const pm_model *m, double Y[3][IH_MAX_STATION]) {
    for (int c = 0; c < m->ns; c++) {
        int a = c / 2;
        Y[0][c] = 1.0;
        Y[1][c] = c % 2 ? -m->ts[a] : m->ts[a];
        Y[2][c] = m->x[a];
    }
}

/* u'Kv over the model's struts. */
static double quad(const pm_model *m, const double *u, const double K[IH_MAX_STATION][IH_MAX_STATION], const double *v) {
    double q = 0.0;
    for (int i = 0; i < m->ns; i++)
        for (int j = 0; j < m->ns; j++) q += u[i] * K[i][j] * v[j];
    return q;
}

/* Solve the 3 x 3 system G z = b by Cramer's rule; -1 when G is singular (the body not held). */
static int solve3(const double G[3][3], const double b[3], double z[3]) {
    double det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) - G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
                 G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
    double scale = fabs(G[0][0] * G[1][1] * G[2][2]);
    if (!(fabs(det) > 1e-12 * scale) || !(scale > 0)) return -1;
    for (int k = 0; k < 3; k++) {
        double H[3][3];
        memcpy(H, G, sizeof H);
        for (int r = 0; r < 3; r++) H[r][k] = b[r];
        z[k] = (H[0][0] * (H[1][1] * H[2][2] - H[1][2] * H[2][1]) - H[0][1] * (H[1][0] * H[2][2] - H[1][2] * H[2][0]) +
                H[0][2] * (H[1][0] * H[2][1] - H[1][1] * H[2][0])) / det;
    }
    return 0;
}

/* Body-free condensation of the fixed-body K onto the articulation shapes S[0..n-1]: A = S'KS -
 * S'KY (Y'KY)^-1 Y'KS, the strut energy's Hessian at the body's equilibrium heave, roll and pitch
 * (static condensation, Guyan, AIAA J. 3 (1965) 380), as warp_condensed for the roll alone. */
static int condense(const pm_model *m, const double K[IH_MAX_STATION][IH_MAX_STATION], const double (*S)[IH_MAX_STATION],
                    int n, double A[PM_MAX_MODE][PM_MAX_MODE]) {
    double Y[3][IH_MAX_STATION], G[3][3], B[PM_MAX_MODE][3], Z[PM_MAX_MODE][3];
    body_motions(m, Y);
    for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) G[r][q] = quad(m, Y[r], K, Y[q]);
    for (int i = 0; i < n; i++) {
        for (int r = 0; r < 3; r++) B[i][r] = quad(m, Y[r], K, S[i]);
        if (solve3(G, B[i], Z[i]) != 0) return -1;
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) A[i][j] = quad(m, S[i], K, S[j]) - (B[i][0] * Z[j][0] + B[i][1] * Z[j][1] + B[i][2] * Z[j][2]);
    return 0;
}

/* Per-axle rates of the body modes from the strut rates d (N/m per m of amplitude): bounce and roll
 * paper Eq. 5-6 per axle; pitch Eq. 7 generalised: the shape is a rotation theta = x / c about the
 * axles' mean (c the largest |x_a - mean|), the moment about the CG sum F_a x_a, so each axle adds
 * c (d_l + d_r) x_a (two axles: Eq. 7's (k_f lf - k_r lr) L / 2). */
static void body_mode_rates(const pm_model *m, int mode, const double *d, pm_modek *o) {
    double xm = 0.0, c = 0.0;
    for (int a = 0; a < m->naxle; a++) xm += m->x[a] / m->naxle;
    for (int a = 0; a < m->naxle; a++) c = fmax(c, fabs(m->x[a] - xm));
    o->k_total = 0.0;
    for (int a = 0; a < m->naxle; a++) {
        double l = d[2 * a], r = d[2 * a + 1], ts2 = m->ts[a] * m->ts[a];
        o->k_axle[a] = mode == PM_BOUNCE ? l + r : mode == PM_ROLL ? (l - r) * ts2 : c * (l + r) * m->x[a];
        o->k_total += o->k_axle[a];
    }
}

int pm_mode_stiffness(const pm_model *m, int mode, double x, pm_modek *o) {
    if (mode < 0 || mode >= m->ns) { ih_set_error("mode %d (valid: 0 .. %d)", mode, m->ns - 1); return -1; }
    o->k_fixed = NAN;
    for (int a = 0; a < IH_MAX_AXLE; a++) o->k_axle[a] = NAN;
    if (m->naxle == 2) { /* the paper's four, as pm_stiffness_at */
        pm_stiffness k;
        if (pm_stiffness_at(m, (pm_mode)mode, x, &k) != 0) return -1;
        o->k_total = k.k_total;
        if (mode != PM_PITCH) o->k_axle[0] = k.k_front, o->k_axle[1] = k.k_rear;
        return 0;
    }
    double d[IH_MAX_STATION];
    if (mode < 3) {
        if (pm_corner_rates(m, (pm_mode)mode, x, d) != 0) return -1;
        body_mode_rates(m, mode, d, o);
        return 0;
    }
    double defl[IH_MAX_STATION] = { 0 }, K[IH_MAX_STATION][IH_MAX_STATION], A[PM_MAX_MODE][PM_MAX_MODE];
    for (int c = 0; c < m->ns; c++) defl[c] = m->shape[mode][c] * x;
    if (pm_stiffness_matrix(m, defl, K) != 0 || condense(m, K, &m->shape[mode], 1, A) != 0) return -1;
    o->k_fixed = quad(m, m->shape[mode], K, m->shape[mode]);
    o->k_total = A[0][0];
    return 0;
}

int pm_mode_damping(const pm_model *m, int mode, double v, double out[IH_MAX_AXLE], double *total) {
    double vel[IH_MAX_STATION] = { 0 }, Fd[IH_MAX_STATION];
    for (int a = 0; a < IH_MAX_AXLE; a++) out[a] = NAN;
    for (int c = 0; c < m->ns; c++) vel[c] = m->shape[mode][c] * v;
    if (fl_damping_forces(&m->net, vel, Fd) != 0) return -1;
    *total = 0.0;
    for (int a = 0; a < m->naxle; a++) {
        double l = Fd[2 * a], r = Fd[2 * a + 1];
        if (mode == PM_BOUNCE) out[a] = l + r;
        if (mode == PM_ROLL) out[a] = (l - r) * m->ts[a];
        *total += mode == PM_BOUNCE ? l + r : mode == PM_ROLL ? (l - r) * m->ts[a] : mode == PM_PITCH ? (l + r) * m->x[a]
                : m->shape[mode][2 * a] * l + m->shape[mode][2 * a + 1] * r; /* s'F of an articulation */
    }
    return 0;
}

/* The body-free articulation stiffness matrix at design height, its rank by a diagonally pivoted
 * Cholesky (Higham, Accuracy and Stability of Numerical Algorithms, 10.3): a pivot below 1e-7 of
 * the largest fixed-body articulation rate is a free (equalised) combination, below minus that a
 * negative one. */
int pm_articulation_rank(const pm_model *m, int *nfree, int *negative) {
    int n = m->ns - 3;
    double zero[IH_MAX_STATION] = { 0 }, K[IH_MAX_STATION][IH_MAX_STATION], A[PM_MAX_MODE][PM_MAX_MODE], big = 0.0;
    if (pm_stiffness_matrix(m, zero, K) != 0 || condense(m, K, &m->shape[3], n, A) != 0) return -1;
    for (int i = 0; i < n; i++) big = fmax(big, quad(m, m->shape[3 + i], K, m->shape[3 + i]));
    double tol = 1e-7 * big;
    *nfree = *negative = 0;
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (A[i][i] > A[p][p]) p = i;
        for (int i = 0; i < n; i++) { double t = A[k][i]; A[k][i] = A[p][i]; A[p][i] = t; }
        for (int i = 0; i < n; i++) { double t = A[i][k]; A[i][k] = A[i][p]; A[i][p] = t; }
        if (!(A[k][k] > tol)) { /* the rest is (numerically) semi-definite of rank 0, or negative */
            for (int i = k; i < n; i++) *negative |= A[i][i] < -tol;
            *nfree = n - k;
            return 0;
        }
        for (int i = k + 1; i < n; i++)
            for (int j = k + 1; j < n; j++) A[i][j] -= A[i][k] * A[k][j] / A[k][k];
    }
    return 0;
}

/* Feasibility of N axles (docs/ANALYSIS.md): the paper's four independent pressures for the body's
 * three load resultants (heave, roll, pitch) and the front-to-rear twist (two axles: the warp);
 * the other 2N - 4 articulations may be equalised (a bogie's pipes free its rocking) but not
 * negative. */
int pm_feasible_n(const pm_model *m, const pm_modek *k, int nfree, int negative, char *reason, size_t len) {
    static const char *const unit[4] = { "N/m", "N m/rad", "N m/rad", "N/m" };
    double kt[4] = { k[0].k_total, k[1].k_total, k[2].k_total, k[3].k_total };
    int dof = m->net.ngroup;
    if (!holds_four(m, kt, "the body's three load resultants and the twist", unit, reason, len)) return 0;
    if (negative) {
        snprintf(reason, len, "an articulation of the wheel set has a negative stiffness at design height (unstable)");
        return 0;
    }
    snprintf(reason, len, "DOF %d >= 4 and positive bounce, roll, pitch and twist1 stiffness at design height; %d of %d "
             "articulations free (equalised)", dof, nfree, m->ns - 3);
    return 1;
}

/* Paper section 3: DOF + OLESIS = 8 for four struts of Fig. 1, whose two separately charged fluid
 * volumes each (bore side, annulus side) give at most 8 independent pressures, each LESIS pipe
 * removing one; for ns such struts the same count gives 2 ns. */
int pm_lesis_order(const pm_model *m) { return 2 * m->ns - m->net.ngroup; }

/* Quantitative VPI scales (docs/ANALYSIS.md): s = 3 + 2 tanh(log2(k / k_ref)), the paper's 1-5
 * scale with 3 for the independent-corner reference k_ref built from the same suspension's axle
 * bounce rates (2 k_c ts^2 per axle for roll, Eq. 7 with 2 k_c per axle for pitch, the two roll
 * references in series for warp; bounce against the design target rate), monotone in k, each
 * doubling of k taking 76 % (tanh 1) of the way to the end of the scale. */
double pm_vpi_scale(double k, double kref) {
    if (!(k > 0) || !(kref > 0)) return 1.0; /* no stiffness: the bottom of the scale */
    return 3.0 + 2.0 * tanh(log2(k / kref));
}

void pm_vpi_scales(const pm_model *m, const pm_stiffness k[4], double target_bounce_Hz, double scale[4]) {
    double kcf = k[PM_BOUNCE].k_front / 2, kcr = k[PM_BOUNCE].k_rear / 2;
    double tf2 = m->ts[0] * m->ts[0], tr2 = m->ts[1] * m->ts[1];
    double w = 2 * M_PI * target_bounce_Hz;
    double kb_ref = 2 * (m->m_corner[0] + m->m_corner[1]) * w * w;
    double kr_ref = 2 * kcf * tf2 + 2 * kcr * tr2;
    double kp_ref = (2 * kcf * m->lf + 2 * kcr * m->lr) * 0.5 * (m->lf + m->lr);
    double wf = 2 * kcf * tf2, wr = 2 * kcr * tr2, kw_ref = wf * wr / (wf + wr);
    double ref[4] = { kb_ref, kr_ref, kp_ref, kw_ref };
    for (int i = 0; i < 4; i++) scale[i] = pm_vpi_scale(k[i].k_total, ref[i]);
}

/* The checks both feasibilities share: DOF >= 4 (fewer pressures than what): 0 with the reason,
 * and the four modes' stiffnesses kt positive (names and units of the model's modes 0..3). */
static int holds_four(const pm_model *m, const double kt[4], const char *what, const char *const unit[4], char *reason,
                      size_t len) {
    int dof = m->net.ngroup;
    if (dof < 4) {
        snprintf(reason, len, "DOF %d < 4: fewer independent static pressures than %s, so load variations cannot be "
                 "carried at design height", dof, what);
        return 0;
    }
    for (int i = 0; i < 4; i++)
        if (!(kt[i] > 0)) {
            snprintf(reason, len, "%s stiffness %.4g %s is not positive at design height: the suspension does not hold "
                     "the body (or the wheels) in that mode", pm_mode_label(m, i), kt[i], unit[i]);
            return 0;
        }
    return 1;
}

int pm_feasible(const pm_model *m, const pm_stiffness k[4], char *reason, size_t len) {
    static const char *const unit[4] = { "N/m", "N m/rad", "N m/rad", "N m/rad" };
    double kt[4] = { k[0].k_total, k[1].k_total, k[2].k_total, k[3].k_total };
    if (!holds_four(m, kt, "corner loads", unit, reason, len)) return 0;
    snprintf(reason, len, "DOF %d >= 4 and positive bounce, roll, pitch and warp stiffness at design height", m->net.ngroup);
    return 1;
}

int pm_damping_at(const pm_model *m, pm_mode mode, double v, double out[2]) {
    double vel[IH_MAX_STATION], Fd[IH_MAX_STATION];
    if (m->naxle != 2) { ih_set_error("%s: front/rear damping is of two axles (pm_mode_damping)", m->susp.path); return -1; }
    pm_mode_shape(mode, v, vel);
    if (fl_damping_forces(&m->net, vel, Fd) != 0) return -1;
    switch (mode) {
    case PM_BOUNCE:
        out[0] = Fd[IH_FL] + Fd[IH_FR];
        out[1] = Fd[IH_RL] + Fd[IH_RR];
        break;
    case PM_ROLL:
        out[0] = (Fd[IH_FL] - Fd[IH_FR]) * m->ts[0];
        out[1] = (Fd[IH_RL] - Fd[IH_RR]) * m->ts[1];
        break;
    case PM_WARP: /* rear taken about its own warp deflection, as in pm_stiffness_at */
        out[0] = (Fd[IH_FL] - Fd[IH_FR]) * m->ts[0];
        out[1] = (Fd[IH_RR] - Fd[IH_RL]) * m->ts[1];
        break;
    case PM_PITCH:
        out[0] = (Fd[IH_FL] + Fd[IH_FR]) * m->lf - (Fd[IH_RL] + Fd[IH_RR]) * m->lr;
        out[1] = NAN;
        break;
    }
    return 0;
}

double pm_vpi(double kb, double kr, double kp, double kw) {
    return 0.3 * fabs(kb - 3.0) + 0.5 * fabs(kr - 5.0) + 0.1 * fabs(kp - 5.0) + 0.1 * fabs(kw - 1.0);
}

static int vary_one(def_suspension *s, const char *target, double factor) {
    char cn[8], what[8];
    if (sscanf(target, "%2[a-z0-9].%3s", cn, what) != 2) goto bad;
    int c = -1;
    for (int i = 0; i < s->nstrut; i++)
        if (!strcmp(cn, ih_station_name(s->nstrut / 2, i))) c = i;
    if (c < 0) goto bad;
    ih_strut_def *t = &s->strut[c];
    if (!strcmp(what, "A3")) {
        double dA3 = t->A3_m2 * (factor - 1.0);
        double p3 = t->type == IH_STRUT_A ? t->p3_Pa : t->p0_Pa;
        t->A3_m2 += dA3;
        t->A1_m2 += dA3 * p3 / t->p0_Pa; /* F0 = p0 A1 - p3 A3 unchanged */
    } else if (!strcmp(what, "A1")) {
        double dA1 = t->A1_m2 * (factor - 1.0);
        double p3 = t->type == IH_STRUT_A ? t->p3_Pa : t->p0_Pa;
        t->A1_m2 += dA1;
        t->A3_m2 += dA1 * t->p0_Pa / p3;
    } else if (!strcmp(what, "V40")) {
        t->V40_m3 *= factor;
    } else {
        goto bad;
    }
    if (!(t->A3_m2 > 0 && t->A3_m2 < t->A1_m2)) {
        ih_set_error("--vary: %s leaves A3 = %g outside (0, A1 = %g) m^2", target, t->A3_m2, t->A1_m2);
        return -1;
    }
    return 0;
bad:
    if (s->nstrut == 4) ih_set_error("--vary: '%s' is not corner.PARAM with corner fl fr rl rr and PARAM A1, A3 or V40", target);
    else ih_set_error("--vary: '%s' is not station.PARAM with station 1l .. %dr and PARAM A1, A3 or V40", target, s->nstrut / 2);
    return -1;
}

int pm_apply_vary(def_suspension *s, const char *spec) {
    const char *eq = strchr(spec, '=');
    char *end;
    double pct = eq ? strtod(eq + 1, &end) : NAN;
    if (!eq || end == eq + 1 || strcmp(end, "%") != 0 || !(pct > -100 && pct < 1000)) {
        ih_set_error("--vary: '%s' is not TARGET[,TARGET]=+N%% (e.g. fl.A3,fr.A3=+20%%)", spec);
        return -1;
    }
    char targets[256];
    snprintf(targets, sizeof targets, "%.*s", (int)(eq - spec), spec);
    char *save = NULL;
    for (char *t = strtok_r(targets, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (vary_one(s, t, 1.0 + pct / 100.0) != 0) return -1;
    return 0;
}
