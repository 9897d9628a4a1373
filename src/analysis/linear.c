/* Linearisation and what follows from it (linear.h).
 * Invariants: the linear model is the derivative of the same sim_eval CVODE integrates, at the
 * trim: A is the ride model's analytic Jacobian (its valves' laminar branch spans a few pascals,
 * less than any difference step would move a pressure) or, for handling models, central
 * differences with state-scaled steps; B, C and D are central differences in the inputs and the
 * states, except the acceleration outputs, which are rows of A and B, so that y = C x + D u is
 * exactly the model's own acceleration; frequency responses solve (j w I - A) X = B u with LAPACK
 * zgesv; nothing here changes the model but its lin_u input hook and the network's
 * equivalent-conductance table, both restored before returning. */
#include "analysis/linear.h"

#include <complex.h>

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/iso2631.h"
#include "core/core.h"
#include "fluid/pipe.h"

void zgesv_(const int *n, const int *nrhs, double complex *a, const int *lda, int *ipiv, double complex *b, const int *ldb,
            int *info);
void dsteqr_(const char *compz, const int *n, double *d, double *e, double *z, const int *ldz, double *work, int *info);

/* ---------------------------------------------------------------- names */

/* Station c's name ("fl" .. "rr" for two axles). */
static const char *corner(const sim *S, int c) { return ih_station_name(S->vm.na, c); }

static void input_names(const sim *S, ln_model *M) {
    int k = 0;
    for (int c = 0; c < S->vm.ns; c++) snprintf(M->uname[k++], LN_NAME, "road_%s_m", corner(S, c));
    for (int c = 0; c < S->vm.ns; c++) snprintf(M->uname[k++], LN_NAME, "road_rate_%s_mps", corner(S, c));
    snprintf(M->uname[k++], LN_NAME, "force_z_N");
    snprintf(M->uname[k++], LN_NAME, "moment_roll_Nm");
    snprintf(M->uname[k++], LN_NAME, "moment_pitch_Nm");
    if (S->handling) snprintf(M->uname[k++], LN_NAME, "steer_rad");
    M->nu = k;
}

/* Output kinds, in order: body position and acceleration, corners, node pressures, handling. */
enum { OUT_Z, OUT_ROLL, OUT_PITCH, OUT_AZ, OUT_ROLL_ACC, OUT_PITCH_ACC, OUT_NBODY };

static int output_count(const sim *S) { return OUT_NBODY + 3 * S->vm.ns + S->net.nnode + (S->handling ? 3 : 0); }

static void output_names(const sim *S, ln_model *M) {
    static const char *const body[OUT_NBODY] = { "z_m", "roll_rad", "pitch_rad", "az_mps2", "roll_acc_radps2",
                                                 "pitch_acc_radps2" };
    int k = 0;
    for (int i = 0; i < OUT_NBODY; i++) snprintf(M->yname[k++], LN_NAME, "%s", body[i]);
    for (int c = 0; c < S->vm.ns; c++) snprintf(M->yname[k++], LN_NAME, "defl_%s_m", corner(S, c));
    for (int c = 0; c < S->vm.ns; c++) snprintf(M->yname[k++], LN_NAME, "zu_%s_m", corner(S, c));
    for (int c = 0; c < S->vm.ns; c++) snprintf(M->yname[k++], LN_NAME, "fz_%s_N", corner(S, c));
    for (int i = 0; i < S->net.nnode; i++) snprintf(M->yname[k++], LN_NAME, "p_%s_Pa", S->net.node[i].name);
    if (S->handling) {
        snprintf(M->yname[k++], LN_NAME, "ay_mps2");
        snprintf(M->yname[k++], LN_NAME, "yaw_rate_radps");
        snprintf(M->yname[k++], LN_NAME, "v_mps");
    }
    M->ny = k;
}

/* The outputs at state y and inputs u (also the acceleration rows, overwritten from A and B). */
static int outputs(sim *S, const double *y, const double *u, double *out) {
    sim_sample smp;
    double *f = malloc((size_t)S->L.n * sizeof *f);
    if (!f) return -1;
    S->lin_u = u;
    int rc = sim_eval(S, 0.0, y, f, &smp);
    S->lin_u = NULL;
    const double *pos = y + S->L.pos;
    int k = 0;
    out[k++] = pos[VH_Z];
    out[k++] = pos[VH_PHI];
    out[k++] = pos[VH_THETA];
    out[k++] = smp.acc[VH_Z];
    out[k++] = smp.acc[VH_PHI];
    out[k++] = smp.acc[VH_THETA];
    for (int c = 0; c < S->vm.ns; c++) out[k++] = smp.corner[c].defl;
    for (int c = 0; c < S->vm.ns; c++) out[k++] = pos[VH_ZU + c];
    for (int c = 0; c < S->vm.ns; c++) out[k++] = smp.corner[c].fz;
    for (int i = 0; i < S->net.nnode; i++) out[k++] = smp.p[i];
    if (S->handling) {
        const sim_layout *L = &S->L;
        out[k++] = f[L->vel + L->iy] + y[L->vel + L->ix] * y[L->vel + L->ipsi]; /* ay = v' + u r */
        out[k++] = y[L->vel + L->ipsi];
        out[k++] = y[L->vel + L->iy];
    }
    free(f);
    return rc;
}

/* ---------------------------------------------------------------- matrices */

/* Difference step of state j (handling models; the ride model's Jacobian is analytic). Every step
 * must keep the valves inside their laminar branch, a few pascals wide, or the central difference
 * measures a secant of the turbulent law instead of the tangent: a position (m, rad) moves the
 * oil pressures by about beta A / V = 4e9 Pa/m, so its step is 1e-11 (0.04 Pa; a 1e-7 step made
 * the roll gain 2.5 times too small); 1e-7 for a velocity (m/s, rad/s, which only change
 * pressure rates); for an oil inventory the change that moves its pressure by 0.01 Pa; 1e-12
 * m^3/s for a pipe flow. */
static double state_step(const sim *S, const double *y0, int j) {
    if (j >= S->L.th) return 1e-6; /* a thermal temperature (K): ~0.02 Pa of its pressure */
    if (j >= S->L.q) return 1e-12;
    if (j < S->L.vel) return 1e-11 * fmax(1.0, fabs(y0[j]));
    if (j < S->L.p) return 1e-7 * fmax(1.0, fabs(y0[j]));
    double defl[IH_MAX_STATION], dd;
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, y0 + S->L.pos, y0 + S->L.vel, c, &defl[c], &dd);
    return fl_node_capacitance(&S->net, j - S->L.p, y0 + S->L.p, defl) * 1e-2;
}

static double input_step(int ns, int k) {
    if (k >= SIM_U_FZ(ns) && k <= SIM_U_MY(ns)) return 1.0;
    return 1e-6;
}

/* A: the analytic ride Jacobian, or central differences (handling). */
static int state_matrix(sim *S, const double *y0, double *A) {
    int n = S->L.n;
    double *y = malloc((size_t)n * sizeof *y), *fp = malloc((size_t)n * sizeof *fp), *fm = malloc((size_t)n * sizeof *fm);
    int rc = y && fp && fm ? 0 : -1;
    if (rc == 0 && !S->handling) rc = sim_eval(S, 0.0, y0, fp, NULL) == 0 && sim_jacobian(S, 0.0, y0, fp, A) == 0 ? 0 : -1;
    else
        for (int j = 0; rc == 0 && j < n; j++) {
            memcpy(y, y0, (size_t)n * sizeof *y);
            double h = state_step(S, y0, j);
            y[j] = y0[j] + h;
            rc |= sim_eval(S, 0.0, y, fp, NULL);
            y[j] = y0[j] - h;
            rc |= sim_eval(S, 0.0, y, fm, NULL);
            for (int i = 0; i < n; i++) A[i + (size_t)j * n] = (fp[i] - fm[i]) / (2 * h);
        }
    free(y);
    free(fp);
    free(fm);
    return rc;
}

/* B and D: central differences in each input. */
static int input_matrices(sim *S, const double *y0, ln_model *M) {
    int n = M->nx, ny = M->ny;
    double u[SIM_NU_MAX] = { 0 }, *fp = malloc((size_t)n * sizeof *fp), *fm = malloc((size_t)n * sizeof *fm);
    double *gp = malloc((size_t)ny * sizeof *gp), *gm = malloc((size_t)ny * sizeof *gm);
    int rc = fp && fm && gp && gm ? 0 : -1;
    for (int k = 0; rc == 0 && k < M->nu; k++) {
        double h = input_step(S->vm.ns, k);
        u[k] = h;
        S->lin_u = u;
        rc |= sim_eval(S, 0.0, y0, fp, NULL);
        rc |= outputs(S, y0, u, gp);
        u[k] = -h;
        S->lin_u = u;
        rc |= sim_eval(S, 0.0, y0, fm, NULL);
        rc |= outputs(S, y0, u, gm);
        S->lin_u = NULL;
        u[k] = 0.0;
        for (int i = 0; i < n; i++) M->B[i + (size_t)k * n] = (fp[i] - fm[i]) / (2 * h);
        for (int r = 0; r < ny; r++) M->D[r + (size_t)k * ny] = (gp[r] - gm[r]) / (2 * h);
    }
    free(fp);
    free(fm);
    free(gp);
    free(gm);
    return rc;
}

/* C: central differences in each state; the acceleration rows from A and B. */
static int output_matrix(sim *S, const double *y0, ln_model *M) {
    int n = M->nx, ny = M->ny;
    double *y = malloc((size_t)n * sizeof *y), *gp = malloc((size_t)ny * sizeof *gp), *gm = malloc((size_t)ny * sizeof *gm);
    int rc = y && gp && gm ? 0 : -1;
    for (int j = 0; rc == 0 && j < n; j++) {
        memcpy(y, y0, (size_t)n * sizeof *y);
        double h = state_step(S, y0, j);
        y[j] = y0[j] + h;
        rc |= outputs(S, y, NULL, gp);
        y[j] = y0[j] - h;
        rc |= outputs(S, y, NULL, gm);
        for (int r = 0; r < ny; r++) M->C[r + (size_t)j * ny] = (gp[r] - gm[r]) / (2 * h);
    }
    static const int acc_state[3] = { VH_Z, VH_PHI, VH_THETA };
    for (int a = 0; a < 3; a++) { /* exactly the model's accelerations */
        int r = OUT_AZ + a, i = S->L.vel + acc_state[a];
        for (int j = 0; j < n; j++) M->C[r + (size_t)j * ny] = M->A[i + (size_t)j * n];
        for (int k = 0; k < M->nu; k++) M->D[r + (size_t)k * ny] = M->B[i + (size_t)k * n];
    }
    free(y);
    free(gp);
    free(gm);
    return rc;
}

static int alloc_model(ln_model *M, int nx, int nu, int ny) {
    M->A = calloc((size_t)nx * nx, sizeof(double));
    M->B = calloc((size_t)nx * nu, sizeof(double));
    M->C = calloc((size_t)ny * nx, sizeof(double));
    M->D = calloc((size_t)ny * nu, sizeof(double));
    M->xname = calloc((size_t)nx, sizeof *M->xname);
    M->uname = calloc((size_t)nu, sizeof *M->uname);
    M->yname = calloc((size_t)ny, sizeof *M->yname);
    M->x0 = calloc((size_t)nx, sizeof(double));
    M->y0 = calloc((size_t)ny, sizeof(double));
    return M->A && M->B && M->C && M->D && M->xname && M->uname && M->yname && M->x0 && M->y0 ? 0 : -1;
}

void ln_free(ln_model *M) {
    free(M->A), free(M->B), free(M->C), free(M->D);
    free(M->xname), free(M->uname), free(M->yname), free(M->x0), free(M->y0);
    memset(M, 0, sizeof *M);
}

/* The tangent of seal friction at rest is its presliding damper r F_C / v_e + c_v, some 1e5 N s/m:
 * it locks the struts, so the tangent model describes motion below v_e only, not a road's (the
 * realistic C1 on class C: Wk 1.248 m/s^2 linear against 0.571 in the time domain). Said on stderr. */
static void seal_warning(const sim *S) {
    for (int c = 0; c < S->vm.ns; c++) {
        if (!S->seal[c]) continue;
        const ih_strut_def *t = &S->susp.strut[c];
        double p1 = S->susp.strut[c].p0_Pa + IH_PATM_PA, Fc = t->friction_coulomb_N + t->friction_pressure_m2 * p1;
        fprintf(stderr, "warning: the tangent linearisation includes strut %s's seal friction as its presliding damper "
                "r F_C / v_e + c_v = %.4g N s/m (at the design bore pressure), which locks the strut: the linear model "
                "holds for motion below friction_smoothing_mps = %g m/s only, not for a road's (the time domain, `ihsim "
                "run`, is the reference)\n", corner(S, c),
                t->friction_static_ratio * Fc / t->friction_smoothing_mps + t->friction_viscous_Ns_per_m, t->friction_smoothing_mps);
        return; /* once: the first strut with friction */
    }
}

int ln_linearize(sim *S, const double *y0, ln_model *M) {
    memset(M, 0, sizeof *M);
    int nx = S->L.n;
    if (alloc_model(M, nx, SIM_NU(S->vm.ns), output_count(S)) != 0) { ln_free(M); ih_set_error("linearize: out of memory"); return -1; }
    M->nx = nx;
    M->handling = S->handling;
    M->speed_mps = S->speed_mps;
    M->wheelbase_m = S->veh.lf_m + S->veh.lr_m;
    M->ns = S->vm.ns;
    for (int c = 0; c < S->vm.ns; c++) M->lag_m[c] = -S->vm.s0[c]; /* s0: 0 at the front axle, behind it negative */
    M->same_tracks = S->scn.road.random_same_tracks;
    M->equivalent = S->net.lin_equivalent;
    snprintf(M->scenario, sizeof M->scenario, "%s", S->scn.name);
    snprintf(M->suspension, sizeof M->suspension, "%s", S->susp.name);
    input_names(S, M);
    output_names(S, M);
    for (int i = 0; i < nx; i++) sim_state_name(S, i, M->xname[i], LN_NAME);
    memcpy(M->x0, y0, (size_t)nx * sizeof *y0);
    int rc = state_matrix(S, y0, M->A) == 0 && input_matrices(S, y0, M) == 0 && output_matrix(S, y0, M) == 0 &&
             outputs(S, y0, NULL, M->y0) == 0 ? 0 : -1;
    S->lin_u = NULL;
    if (rc != 0) { ln_free(M); ih_set_error("linearize: the model cannot be evaluated near its trim"); }
    else seal_warning(S);
    return rc;
}

int ln_output(const ln_model *M, const char *name) {
    for (int i = 0; i < M->ny; i++)
        if (!strcmp(M->yname[i], name)) return i;
    return -1;
}

int ln_input(const ln_model *M, const char *name) {
    for (int i = 0; i < M->nu; i++)
        if (!strcmp(M->uname[i], name)) return i;
    return -1;
}

/* ---------------------------------------------------------------- frequency response */

int ln_input_spec_parse(const ln_model *M, const char *name, ln_input_spec *in) {
    memset(in, 0, sizeof *in);
    snprintf(in->name, sizeof in->name, "%s", name);
    snprintf(in->unit, sizeof in->unit, "m");
    if (!strcmp(name, "track_left_m") || !strcmp(name, "track_right_m") || !strcmp(name, "both_m")) {
        in->kind = LN_IN_WHEELS;
        in->index = name[0] == 'b' ? 3 : (name[6] == 'l' ? 1 : 2); /* bit 1 left, bit 2 right */
        return 0;
    }
    if (!strcmp(name, "road_m")) { in->kind = LN_IN_ROAD; return 0; }
    int k = ln_input(M, name);
    if (k < 0 || (k >= SIM_U_ROAD_RATE(M->ns) && k < SIM_U_FZ(M->ns))) {
        char list[600] = "";
        size_t n = 0;
        for (int i = 0; i < M->nu; i++)
            if (i < SIM_U_ROAD_RATE(M->ns) || i >= SIM_U_FZ(M->ns)) n += (size_t)snprintf(list + n, sizeof list - n, "%s, ", M->uname[i]);
        ih_set_error("frf: input '%s' (valid: %strack_left_m, track_right_m, both_m, road_m)", name, list);
        return -1;
    }
    in->kind = LN_IN_SINGLE;
    in->index = k;
    const char *u = strrchr(name, '_');
    snprintf(in->unit, sizeof in->unit, "%s", !strcmp(u, "_Nm") ? "N m" : u + 1);
    return 0;
}

/* The complex input vector (nu) of one wheel's road height at angular frequency w, delayed by tau:
 * the height and its rate j w, times e^(-j w tau). */
static void add_wheel(const ln_model *M, double complex *u, int c, double w, double tau, double weight) {
    double complex e = weight * cexp(-I * w * tau);
    u[SIM_U_ROAD + c] += e;
    u[SIM_U_ROAD_RATE(M->ns) + c] += I * w * e;
}

/* The time station c meets the road after the front axle (s). */
static double rear_delay(const ln_model *M, int c) { return M->lag_m[c] > 0 && M->speed_mps > 0 ? M->lag_m[c] / M->speed_mps : 0.0; }

/* H = C X + D u with (j w I - A) X = B u, for the outputs out[]. */
static int respond(const ln_model *M, const double complex *u, double w, const int *out, int nout, double complex *H) {
    int n = M->nx, one = 1, info = 0;
    double complex *K = malloc(sizeof(double complex) * (size_t)n * n), *x = malloc(sizeof(double complex) * (size_t)n);
    int *piv = malloc(sizeof(int) * (size_t)n);
    if (!K || !x || !piv) { free(K), free(x), free(piv); return -1; }
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) K[i + (size_t)j * n] = (i == j ? I * w : 0.0) - M->A[i + (size_t)j * n];
    for (int i = 0; i < n; i++) {
        x[i] = 0.0;
        for (int k = 0; k < M->nu; k++) x[i] += M->B[i + (size_t)k * n] * u[k];
    }
    zgesv_(&n, &one, K, &n, piv, x, &n, &info);
    for (int o = 0; o < nout && info == 0; o++) {
        int r = out[o];
        double complex h = 0.0;
        for (int j = 0; j < n; j++) h += M->C[r + (size_t)j * M->ny] * x[j];
        for (int k = 0; k < M->nu; k++) h += M->D[r + (size_t)k * M->ny] * u[k];
        H[o] = h;
    }
    free(K), free(x), free(piv);
    return info == 0 ? 0 : -1;
}

int ln_frf(const ln_model *M, const ln_input_spec *in, const int *out, int nout, double f_Hz, double complex *H,
           double complex *H2) {
    double w = 2 * M_PI * f_Hz;
    double complex u[SIM_NU_MAX] = { 0 };
    if (in->kind == LN_IN_SINGLE) {
        u[in->index] = 1.0;
        if (in->index < SIM_U_ROAD_RATE(M->ns)) u[SIM_U_ROAD_RATE(M->ns) + in->index] = I * w;
        return respond(M, u, w, out, nout, H);
    }
    if (in->kind == LN_IN_WHEELS) {
        for (int c = 0; c < M->ns; c++)
            if (in->index & (c % 2 == 0 ? 1 : 2)) add_wheel(M, u, c, w, 0.0, 1.0);
        return respond(M, u, w, out, nout, H);
    }
    /* the road: rear wheels later; one profile for both tracks, or one per track */
    for (int c = 0; c < M->ns; c++)
        if (M->same_tracks || c % 2 == 0) add_wheel(M, u, c, w, rear_delay(M, c), 1.0);
    if (respond(M, u, w, out, nout, H) != 0) return -1;
    if (M->same_tracks || !H2) return 0;
    memset(u, 0, sizeof u);
    for (int c = 1; c < M->ns; c += 2) add_wheel(M, u, c, w, rear_delay(M, c), 1.0);
    return respond(M, u, w, out, nout, H2);
}

/* ---------------------------------------------------------------- road spectra */

#define N_LO 0.011 /* cycles/m: the band of the random road generator (road.c) */
#define N_HI 2.83
#define N_0 0.1

static double gd0(int cls) { return 16e-6 * pow(4.0, cls - 1); } /* ISO 8608 Table 1, geometric mean of the class */

/* The modal form of the model: A = V diag(lam) V^-1, so that the response of rows c to the input
 * vector u at w is sum_i (c V)_i (V^-1 B u)_i / (j w - lam_i) + d u: per frequency O(n (nu + k))
 * instead of a complex LU. */
typedef struct modal {
    int n, nu, k;
    double complex *lam, *VB, *CV; /* lam[n], VB = V^-1 B (n x nu), CV = c V (k x n), column-major */
} modal;

void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda, double *wr, double *wi,
            double *vl, const int *ldvl, double *vr, const int *ldvr, double *work, const int *lwork, int *info);

static void modal_free(modal *m) { free(m->lam), free(m->VB), free(m->CV); }

static int modal_init(const ln_model *M, const double *c_rows, int k, modal *m) {
    int n = M->nx, lwork = 8 * n, info = 0, one = 1;
    memset(m, 0, sizeof *m);
    m->n = n, m->nu = M->nu, m->k = k;
    double *A = malloc(sizeof(double) * (size_t)n * n), *vr = malloc(sizeof(double) * (size_t)n * n), vl[1];
    double *wr = malloc(sizeof(double) * (size_t)n), *wi = malloc(sizeof(double) * (size_t)n), *work = malloc(sizeof(double) * (size_t)lwork);
    double complex *V = malloc(sizeof(double complex) * (size_t)n * n);
    int *piv = malloc(sizeof(int) * (size_t)n);
    m->lam = malloc(sizeof(double complex) * (size_t)n);
    m->VB = malloc(sizeof(double complex) * (size_t)n * M->nu);
    m->CV = malloc(sizeof(double complex) * (size_t)k * n);
    int rc = A && vr && wr && wi && work && V && piv && m->lam && m->VB && m->CV ? 0 : -1;
    if (rc == 0) {
        memcpy(A, M->A, sizeof(double) * (size_t)n * n);
        dgeev_("N", "V", &n, A, &n, wr, wi, vl, &one, vr, &n, work, &lwork, &info);
        rc = info == 0 ? 0 : -1;
    }
    for (int j = 0; rc == 0 && j < n; j++) { /* complex eigenvectors from LAPACK's real pairs */
        m->lam[j] = wr[j] + I * wi[j];
        for (int i = 0; i < n; i++) {
            if (wi[j] == 0.0) V[i + (size_t)j * n] = vr[i + (size_t)j * n];
            else if (wi[j] > 0.0) V[i + (size_t)j * n] = vr[i + (size_t)j * n] + I * vr[i + (size_t)(j + 1) * n];
            else V[i + (size_t)j * n] = vr[i + (size_t)(j - 1) * n] - I * vr[i + (size_t)j * n];
        }
    }
    for (int r = 0; rc == 0 && r < k; r++) /* c V */
        for (int j = 0; j < n; j++) {
            double complex s = 0.0;
            for (int i = 0; i < n; i++) s += c_rows[(size_t)r * n + i] * V[i + (size_t)j * n];
            m->CV[r + (size_t)j * k] = s;
        }
    if (rc == 0) { /* V^-1 B: solve V X = B */
        for (int q = 0; q < M->nu; q++)
            for (int i = 0; i < n; i++) m->VB[i + (size_t)q * n] = M->B[i + (size_t)q * n];
        int nrhs = M->nu;
        zgesv_(&n, &nrhs, V, &n, piv, m->VB, &n, &info);
        rc = info == 0 ? 0 : -1;
    }
    free(A), free(vr), free(wr), free(wi), free(work), free(V), free(piv);
    if (rc != 0) modal_free(m);
    return rc;
}

/* Responses H[r] of the k rows to the complex input vector u (nu) at w. */
static void modal_respond(const modal *m, const double *d_rows, const double complex *u, double w, double complex *H,
                          double complex *z) {
    for (int i = 0; i < m->n; i++) {
        double complex s = 0.0;
        for (int q = 0; q < m->nu; q++) s += m->VB[i + (size_t)q * m->n] * u[q];
        z[i] = s / (I * w - m->lam[i]);
    }
    for (int r = 0; r < m->k; r++) {
        double complex h = 0.0;
        for (int i = 0; i < m->n; i++) h += m->CV[r + (size_t)i * m->k] * z[i];
        for (int q = 0; d_rows && q < m->nu; q++) h += d_rows[(size_t)r * m->nu + q] * u[q];
        H[r] = h;
    }
}

/* The road inputs of one track (or both, same_tracks) at w: each wheel's height and rate, the
 * rear wheels delayed. track: 0 left (or both), 1 right. */
static void road_vector(const ln_model *M, int track, double w, double complex *u) {
    memset(u, 0, sizeof(double complex) * SIM_NU(M->ns));
    for (int c = 0; c < M->ns; c++)
        if (M->same_tracks ? track == 0 : c % 2 == track) add_wheel(M, u, c, w, rear_delay(M, c), 1.0);
}

/* Response variances of the rows (c_rows: k x nx row-major, d_rows: k x nu) to the road of the
 * class at the model's speed, trapezoid over nf log-spaced frequencies; with wk, row 0 also
 * Wk-weighted into *wk_var. */
static int road_variance(const ln_model *M, int cls, const double *c_rows, const double *d_rows, int k, int nf, double *var,
                         double *wk_var) {
    modal m;
    if (!(M->speed_mps > 0) || modal_init(M, c_rows, k, &m) != 0) return -1;
    double complex *H = malloc(sizeof(double complex) * (size_t)k), *z = malloc(sizeof(double complex) * (size_t)M->nx);
    double *prev = calloc((size_t)k, sizeof(double)), u_ = M->speed_mps;
    if (!H || !z || !prev) { free(H), free(z), free(prev), modal_free(&m); return -1; }
    for (int r = 0; r < k; r++) var[r] = 0.0;
    if (wk_var) *wk_var = 0.0;
    double f_lo = N_LO * u_, f_hi = N_HI * u_, prev_f = 0.0, prev_w = 0.0;
    double complex u[SIM_NU_MAX];
    for (int i = 0; i < nf; i++) {
        double f = f_lo * pow(f_hi / f_lo, (double)i / (nf - 1)), n = f / u_, w = 2 * M_PI * f;
        double G = gd0(cls) * pow(n / N_0, -2.0) / u_; /* m^2/Hz: Gd(n) dn = G(f) df with n = f / u */
        double s0 = 0.0, acc[64], *s = k <= 64 ? acc : malloc(sizeof(double) * (size_t)k);
        if (!s) break;
        for (int r = 0; r < k; r++) s[r] = 0.0;
        for (int tr = 0; tr < (M->same_tracks ? 1 : 2); tr++) { /* independent tracks: powers add */
            road_vector(M, tr, w, u);
            modal_respond(&m, d_rows, u, w, H, z);
            for (int r = 0; r < k; r++) s[r] += creal(H[r] * conj(H[r])) * G;
        }
        for (int r = 0; r < k; r++) {
            if (i > 0) var[r] += 0.5 * (s[r] + prev[r]) * (f - prev_f);
            prev[r] = s[r];
        }
        if (wk_var) {
            double g = wk_gain(f);
            s0 = s[0] * g * g;
            if (i > 0) *wk_var += 0.5 * (s0 + prev_w) * (f - prev_f);
            prev_w = s0;
        }
        if (s != acc) free(s);
        prev_f = f;
    }
    free(H), free(z), free(prev);
    modal_free(&m);
    return 0;
}

int ln_road_rms(const ln_model *M, int cls, const int *out, int nout, int nf, double *rms, double *wk_rms) {
    double *c = calloc((size_t)nout * M->nx + 1, sizeof(double)), *d = calloc((size_t)nout * M->nu + 1, sizeof(double)), wk = 0;
    if (!c || !d) { free(c), free(d); return -1; }
    for (int r = 0; r < nout; r++) {
        for (int j = 0; j < M->nx; j++) c[(size_t)r * M->nx + j] = M->C[out[r] + (size_t)j * M->ny];
        for (int q = 0; q < M->nu; q++) d[(size_t)r * M->nu + q] = M->D[out[r] + (size_t)q * M->ny];
    }
    int rc = road_variance(M, cls, c, d, nout, nf, rms, wk_rms ? &wk : NULL);
    for (int r = 0; rc == 0 && r < nout; r++) rms[r] = sqrt(rms[r]);
    if (rc == 0 && wk_rms) *wk_rms = sqrt(wk);
    free(c), free(d);
    return rc;
}

/* ---------------------------------------------------------------- equivalent linearisation */

#define GH_N 40 /* Gauss-Hermite points for the Gaussian means */

/* Nodes x and weights w of Gauss-Hermite quadrature for E[g(Z)], Z ~ N(0, 1): the eigenvalues of
 * the Jacobi matrix of the probabilists' Hermite polynomials (Golub and Welsch 1969). */
static int gauss_hermite(double *x, double *w);
int ln_gauss_hermite(double *x, double *w) { return gauss_hermite(x, w) == 0 ? GH_N : -1; }
static int gauss_hermite(double *x, double *w) {
    double e[GH_N], z[GH_N * GH_N], work[2 * GH_N];
    int n = GH_N, info = 0;
    for (int i = 0; i < n; i++) { x[i] = 0.0; e[i] = i + 1 < n ? sqrt((double)(i + 1)) : 0.0; }
    dsteqr_("I", &n, x, e, z, &n, work, &info);
    for (int i = 0; i < n; i++) w[i] = z[(size_t)i * n] * z[(size_t)i * n];
    return info;
}

/* E[g'(X)] for X ~ N(0, s^2): the equivalent conductance of edge k (or the loss slope of a flow
 * pipe) under a Gaussian pressure drop (or flow) of RMS s. */
static double gaussian_slope(const sim *S, int k, double s, const double *gx, const double *gw) {
    const fl_edge *e = &S->net.edge[k];
    double sum = 0.0;
    for (int i = 0; i < GH_N; i++) {
        double v = s * gx[i], g;
        if (e->q >= 0) fl_pipe_loss(&S->net.fluid, e->length_m, e->diameter_m, v, &g);
        else g = fl_edge_conductance_at(&S->net, k, v);
        sum += gw[i] * g;
    }
    return sum;
}

/* The rows whose RMS sets each edge's equivalent slope: p_a - p_b, or the flow state. */
static void edge_rows(const sim *S, const ln_model *M, double *c, double *d) {
    int np = OUT_NBODY + 3 * S->vm.ns;
    for (int k = 0; k < S->net.nedge; k++) {
        const fl_edge *e = &S->net.edge[k];
        double *cr = c + (size_t)k * M->nx, *dr = d + (size_t)k * M->nu;
        memset(cr, 0, sizeof(double) * (size_t)M->nx);
        memset(dr, 0, sizeof(double) * (size_t)M->nu);
        if (e->q >= 0) { cr[S->L.q + e->q] = 1.0; continue; }
        for (int j = 0; j < M->nx; j++) cr[j] = M->C[np + e->a + (size_t)j * M->ny] - M->C[np + e->b + (size_t)j * M->ny];
        for (int q = 0; q < M->nu; q++) dr[q] = M->D[np + e->a + (size_t)q * M->ny] - M->D[np + e->b + (size_t)q * M->ny];
    }
}

int ln_equivalent(sim *S, const double *y0, int cls, ln_model *M) {
    if (S->handling) { ih_set_error("equivalent linearisation: ride models only"); return -1; }
    for (int k = 0; k < S->vm.ns; k++)
        if (S->seal[k]) { /* its statistical slope is not modelled: the tangent would lock the strut */
            ih_set_error("equivalent linearisation: strut %s has seal friction, which it does not linearise (only the "
                         "valves and pipes); set friction_coulomb_N, friction_pressure_m2 and friction_viscous_Ns_per_m "
                         "to 0 on every strut, or take the tangent at rest: --road-class X --tangent (or no --road-class), "
                         "which holds the seals' presliding damper and so describes motion below friction_smoothing_mps "
                         "only", corner(S, k));
            return -1;
        }
    int ne = S->net.nedge, rc = 0, it = 0;
    double gx[GH_N], gw[GH_N], *c = malloc(sizeof(double) * (size_t)(ne + 1) * M->nx);
    double *d = malloc(sizeof(double) * (size_t)(ne + 1) * M->nu), var[FL_MAX_EDGES];
    if (!c || !d || gauss_hermite(gx, gw) != 0) { free(c), free(d); ih_set_error("equivalent linearisation: setup failed"); return -1; }
    for (; it < 200 && rc == 0; it++) {
        edge_rows(S, M, c, d);
        if (ne > 0 && road_variance(M, cls, c, d, ne, 300, var, NULL) != 0) { rc = -1; break; }
        double change = 0.0;
        for (int k = 0; k < ne; k++) {
            double g_old = S->net.lin_equivalent ? S->net.lin_G[k] : NAN;
            double g_new = gaussian_slope(S, k, sqrt(var[k]), gx, gw);
            double g = isnan(g_old) ? g_new : sqrt(g_old * g_new); /* geometric relaxation */
            if (!isnan(g_old)) change = fmax(change, fabs(log(g / g_old)));
            S->net.lin_G[k] = g;
        }
        int first = !S->net.lin_equivalent;
        S->net.lin_equivalent = 1;
        if (state_matrix(S, y0, M->A) != 0) { rc = -1; break; }
        if (!first && change < 1e-6) break;
    }
    free(c), free(d);
    S->net.lin_equivalent = 0; /* the model keeps its tangent laws; M keeps the equivalent A */
    M->equivalent = 1;
    M->road_class = cls;
    M->iterations = it + 1;
    if (rc == 0 && it >= 200) { ih_set_error("equivalent linearisation for class %c did not converge", 'A' + cls - 1); rc = -1; }
    return rc;
}

/* ---------------------------------------------------------------- export */

static json_t *names_json(char (*names)[LN_NAME], int n) {
    json_t *a = json_array();
    for (int i = 0; i < n; i++) json_array_append_new(a, json_string(names[i]));
    return a;
}

static json_t *real(double x) { return isfinite(x) ? json_real(x) : json_null(); }

/* Row-major nested arrays of a column-major r x c matrix. */
static json_t *matrix_json(const double *X, int r, int c) {
    json_t *a = json_array();
    for (int i = 0; i < r; i++) {
        json_t *row = json_array();
        for (int j = 0; j < c; j++) json_array_append_new(row, real(X[i + (size_t)j * r]));
        json_array_append_new(a, row);
    }
    return a;
}


static json_t *vector_json(const double *v, int n) {
    json_t *a = json_array();
    for (int i = 0; i < n; i++) json_array_append_new(a, real(v[i]));
    return a;
}

/* The stations' road distances behind the front axle into lag (the front's 0 written as 0, not -0). */
static const double *station_lags(const ln_model *M, double *lag) {
    for (int c = 0; c < M->ns; c++) lag[c] = M->lag_m[c] + 0.0;
    return lag;
}

void ln_write_json(const ln_model *M, FILE *f) {
    double lag[IH_MAX_STATION];
    json_t *o = json_object();
    json_object_set_new(o, "ihsim_version", json_string(IH_VERSION));
    json_object_set_new(o, "scenario", json_string(M->scenario));
    json_object_set_new(o, "suspension", json_string(M->suspension));
    json_object_set_new(o, "model", json_string(M->handling ? "handling" : "ride"));
    json_object_set_new(o, "linearisation", json_string(M->equivalent ? "equivalent" : "tangent"));
    if (M->equivalent) {
        char cls[2] = { (char)('A' + M->road_class - 1), 0 };
        json_object_set_new(o, "road_class", json_string(cls));
    }
    json_object_set_new(o, "speed_mps", json_real(M->speed_mps));
    json_object_set_new(o, "wheelbase_m", json_real(M->wheelbase_m));
    if (M->ns > 4) /* three axles or more: where each station meets the road (two: wheelbase_m says it) */
        json_object_set_new(o, "station_lag_m", vector_json(station_lags(M, lag), M->ns));
    json_object_set_new(o, "same_tracks", json_boolean(M->same_tracks));
    json_object_set_new(o, "states", names_json(M->xname, M->nx));
    json_object_set_new(o, "inputs", names_json(M->uname, M->nu));
    json_object_set_new(o, "outputs", names_json(M->yname, M->ny));
    json_object_set_new(o, "A", matrix_json(M->A, M->nx, M->nx));
    json_object_set_new(o, "B", matrix_json(M->B, M->nx, M->nu));
    json_object_set_new(o, "C", matrix_json(M->C, M->ny, M->nx));
    json_object_set_new(o, "D", matrix_json(M->D, M->ny, M->nu));
    json_object_set_new(o, "x0", vector_json(M->x0, M->nx));
    json_object_set_new(o, "y0", vector_json(M->y0, M->ny));
    json_dumpf(o, f, JSON_INDENT(1) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    fputc('\n', f);
    json_decref(o);
}

static void octave_matrix(FILE *f, const char *name, const double *X, int r, int c) {
    fprintf(f, "%s = [\n", name);
    for (int i = 0; i < r; i++) {
        for (int j = 0; j < c; j++) fprintf(f, "%s%.17g", j ? " " : "  ", X[i + (size_t)j * r]);
        fprintf(f, i + 1 < r ? ";\n" : "\n");
    }
    fprintf(f, "];\n");
}

static void octave_names(FILE *f, const char *name, char (*names)[LN_NAME], int n) {
    fprintf(f, "%s = {", name);
    for (int i = 0; i < n; i++) fprintf(f, "%s'%s'", i ? ", " : "", names[i]);
    fprintf(f, "};\n");
}

void ln_write_octave(const ln_model *M, FILE *f) {
    fprintf(f, "%% ihsim %s: %s with %s linearised at its trim (%s%s%s); x' = A x + B u, y = C x + D u in\n"
               "%% deviations from x0, y0 (SI units, named in state_names, input_names, output_names).\n"
               "%% Octave: pkg load control; sys = ss(A, B, C, D);  MATLAB: sys = ss(A, B, C, D);\n",
            IH_VERSION, M->scenario, M->suspension, M->equivalent ? "equivalent linearisation for road class " : "tangent",
            M->equivalent ? (char[2]){ (char)('A' + M->road_class - 1), 0 } : "", M->handling ? ", straight running" : "");
    octave_matrix(f, "A", M->A, M->nx, M->nx);
    octave_matrix(f, "B", M->B, M->nx, M->nu);
    octave_matrix(f, "C", M->C, M->ny, M->nx);
    octave_matrix(f, "D", M->D, M->ny, M->nu);
    octave_matrix(f, "x0", M->x0, M->nx, 1);
    octave_matrix(f, "y0", M->y0, M->ny, 1);
    octave_names(f, "state_names", M->xname, M->nx);
    octave_names(f, "input_names", M->uname, M->nu);
    octave_names(f, "output_names", M->yname, M->ny);
    fprintf(f, "speed_mps = %.17g;\nwheelbase_m = %.17g;\n", M->speed_mps, M->wheelbase_m);
    double lag[IH_MAX_STATION];
    if (M->ns > 4) octave_matrix(f, "station_lag_m", station_lags(M, lag), 1, M->ns);
}
