/* Sizing a suspension from its design targets (MODEL.md section 4, paper section 6), for 2 to
 * IH_MAX_AXLE axles (2N struts, station i on axle i / 2).
 * Invariants of the result: every strut carries its station load at the design height with every
 * static group at p0 (load capacity F0 = p0 A1 - p3 A3 with p3 = p0); the fixed-body bounce rate of
 * each axle gives the target frequency with the design station mass; the bounce damping force per
 * axle at the cracking and full-open speeds is the target share of critical damping; anti-roll bars
 * (if any, two axles) make the static roll stiffness of each axle equal that of the matched
 * suspension. With three or more axles the load split is statically indeterminate: the design's
 * per-axle masses are the split, and since every group stands at p0 at design height, piped struts
 * (a bogie circuit: one group, one pressure) carry it there whatever the areas. */
#include "analysis/size.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/props.h"
#include "fluid/statics.h"
#include "core/core.h"
#include "io/model_files.h"


/* The sizing's unknowns u are logarithms of scale factors on the design's volumes or areas; their
 * residuals r(u) = 0 are scaled to O(1). Gauss-Newton from u = 0 with minimum-norm steps (LAPACK
 * dgelsd, singular values below 1e-3 of the largest dropped: the quotients carry ~1e-4 of noise): where the targets leave a
 * combination of the unknowns free (C13: the diagonal pipes share one gas volume between fl and
 * rr, whose split no bounce rate sees), the solution changes the design's start values least.
 * A forward-difference Jacobian (step 1e-6: the rates are central differences good to ~1e-10),
 * steps limited to a factor e per iteration. 0, or -1 (no convergence, or no unknown moves the
 * residuals: they cannot be set apart). */
typedef int (*res_fn)(void *user, const double *u, double *r);

void dgelsd_(const int *m, const int *n, const int *nrhs, double *a, const int *lda, double *b, const int *ldb,
             double *s, const double *rcond, int *rank, double *work, const int *lwork, int *iwork, int *info);

/* du := the minimum-norm least-squares solution of J du = -r (J column-major n x n); its rank. */
static int min_norm_step(int n, double *J, const double *r, double *du) {
    double b[IH_MAX_STATION], sv[IH_MAX_STATION], work[4096], rcond = 1e-3; /* above the quotients' noise, ~1e-4 */
    int iwork[512], rank = 0, info = 0, one = 1, lwork = 4096; /* dgelsd's minimum for n = 12 is 1528 and 168 */
    for (int i = 0; i < n; i++) b[i] = -r[i];
    dgelsd_(&n, &n, &one, J, &n, b, &n, sv, &rcond, &rank, work, &lwork, iwork, &info);
    for (int i = 0; i < n; i++) du[i] = b[i];
    return info == 0 ? rank : 0;
}

static int newton(res_fn f, void *user, int n, double *u) {
    double r[IH_MAX_STATION], rp[IH_MAX_STATION], J[IH_MAX_STATION * IH_MAX_STATION], du[IH_MAX_STATION];
    for (int it = 0; it < 80; it++) {
        if (f(user, u, r) != 0) return -1;
        double norm = 0;
        for (int i = 0; i < n; i++) norm = fmax(norm, fabs(r[i]));
        if (norm < 1e-9) return 0;
        for (int j = 0; j < n; j++) {
            double s = u[j], h = 1e-6;
            u[j] = s + h;
            if (f(user, u, rp) != 0) return -1;
            u[j] = s;
            for (int i = 0; i < n; i++) J[i + j * n] = (rp[i] - r[i]) / h;
        }
        if (min_norm_step(n, J, r, du) == 0) return -1;
        for (int j = 0; j < n; j++) u[j] += fmax(-1.0, fmin(1.0, du[j]));
    }
    return -1;
}

typedef struct size_ctx {
    def_suspension s;
    double k_target[IH_MAX_AXLE], f_target[2][IH_MAX_AXLE]; /* bounce rate per axle; damping force per axle at v_crack, v_open */
    double V40_base[IH_MAX_STATION];
    int nst, na; /* struts (stations) and axles */
    int stage;   /* 0 crack (bleed only), 1 full open */
    int nvar;    /* nst: one unknown per station; na: per axle; 1: one for all */
} size_ctx;

static int axle_of(int c) { return c / 2; }
/* The unknown that station c's value follows for the current grouping. */
static int var_of(const size_ctx *z, int c) { return z->nvar == z->nst ? c : (z->nvar == z->na ? axle_of(c) : 0); }

/* Residuals per station (nvar nst), per axle (na) or of the total (1), from station values v and targets t. */
static void group_residuals(const size_ctx *z, const double v[IH_MAX_STATION], const double t[IH_MAX_STATION], double *r) {
    double num[IH_MAX_STATION] = { 0 }, den[IH_MAX_STATION] = { 0 };
    for (int c = 0; c < z->nst; c++) {
        num[var_of(z, c)] += v[c];
        den[var_of(z, c)] += t[c];
    }
    for (int i = 0; i < z->nvar; i++) r[i] = num[i] / den[i] - 1.0;
}

static void set_gas(size_ctx *z, const double *u) {
    for (int c = 0; c < z->nst; c++) z->s.strut[c].V40_m3 = z->V40_base[c] * exp(u[var_of(z, c)]);
}

/* The quasi-static network of the current sizes (any station count). 0 or -1 with ih_last_error. */
static int build_net(const size_ctx *z, fl_network *net) {
    char err[512];
    int line;
    if (fl_network_build(&z->s, net, err, sizeof err, &line) == 0) return 0;
    ih_set_error("%s:%d: %s", z->s.path, line, err);
    return -1;
}

/* Fixed-body bounce rates d_c = dF_c/dx of the struts, every station deflected by x about 0
 * (central differences, step 1e-6 m, as pm_corner_rates; the anti-roll bars, twisted by a
 * difference of equal deflections, add nothing). 0 or -1. */
static int bounce_rates(const size_ctx *z, double d[IH_MAX_STATION]) {
    const double h = 1e-6;
    fl_network net;
    double dp[IH_MAX_STATION] = { 0 }, dm[IH_MAX_STATION] = { 0 }, Fp[IH_MAX_STATION], Fm[IH_MAX_STATION];
    for (int c = 0; c < z->nst; c++) dp[c] = h, dm[c] = -h;
    if (build_net(z, &net) != 0 || fl_static_forces(&net, dp, Fp) != 0 || fl_static_forces(&net, dm, Fm) != 0) return -1;
    for (int c = 0; c < z->nst; c++) d[c] = (Fp[c] - Fm[c]) / (2 * h);
    return 0;
}

/* Fixed-body bounce rate dF_c/dx of each strut against m_c w^2. */
static int bounce_res(void *user, const double *u, double *r) {
    size_ctx *z = user;
    set_gas(z, u);
    double d[IH_MAX_STATION], t[IH_MAX_STATION];
    if (bounce_rates(z, d) != 0) return -1;
    for (int c = 0; c < z->nst; c++) t[c] = 0.5 * z->k_target[axle_of(c)];
    group_residuals(z, d, t, r);
    return 0;
}

static void set_bleed(size_ctx *z, const double *u) {
    for (int c = 0; c < z->nst; c++) /* start values: the front axle's 2e-5, the others' 4e-5 m^2 */
        z->s.strut[c].a12.bleed_m2 = (axle_of(c) == 0 ? 2e-5 : 4e-5) * exp(u[var_of(z, c)]);
}

/* Steady bounce damping force of each strut against its share of the axle target. */
static int damp_res(void *user, const double *u, double *r) {
    size_ctx *z = user;
    set_bleed(z, u);
    fl_network net;
    if (build_net(z, &net) != 0) return -1;
    double v = z->stage == 0 ? z->s.design.v_crack_mps : z->s.design.v_open_mps;
    double vel[IH_MAX_STATION] = { 0 }, Fd[IH_MAX_STATION], t[IH_MAX_STATION];
    for (int c = 0; c < z->nst; c++) vel[c] = v;
    if (fl_damping_forces(&net, vel, Fd) != 0) return -1;
    for (int c = 0; c < z->nst; c++) t[c] = 0.5 * z->f_target[z->stage][axle_of(c)];
    group_residuals(z, Fd, t, r);
    return 0;
}

/* Solve with one unknown per station, else per axle, else one for all; u (nst entries) is set on
 * return, start gives the start values (nst entries, u[i] = start[i] for i < nvar). A per-axle
 * solution (from start[2a]) that already meets every station's target is taken first: it keeps a
 * left-right symmetric design exactly symmetric (per-station unknowns would split a shared gas
 * volume by the quotients' noise, ~1e-6). */
static int solve_grouped(size_ctx *z, res_fn f, double u[IH_MAX_STATION], const double start[IH_MAX_STATION]) {
    const int tries[3] = { z->nst, z->na, 1 };
    double ua[IH_MAX_STATION] = { 0 }, r[IH_MAX_STATION];
    for (int a = 0; a < z->na; a++) ua[a] = start[2 * a];
    z->nvar = z->na;
    if (newton(f, z, z->na, ua) == 0) {
        double us[IH_MAX_STATION], big = 0;
        for (int c = 0; c < z->nst; c++) us[c] = ua[axle_of(c)];
        z->nvar = z->nst;
        if (f(z, us, r) == 0) {
            for (int i = 0; i < z->nst; i++) big = fmax(big, fabs(r[i]));
            if (big < 1e-9) { memcpy(u, us, z->nst * sizeof *us); return 0; }
        }
    }
    for (int k = 0; k < 3; k++) {
        z->nvar = tries[k];
        for (int i = 0; i < z->nst; i++) u[i] = start[i];
        if (newton(f, z, z->nvar, u) == 0) return 0;
    }
    return -1;
}

/* |p1 - p2| across a12 of each strut in steady bounce at speed v. */
static int valve_dp(size_ctx *z, double v, double dp[IH_MAX_STATION]) {
    fl_network net;
    if (build_net(z, &net) != 0) return -1;
    double vel[IH_MAX_STATION] = { 0 }, p[FL_MAX_NODES];
    for (int c = 0; c < z->nst; c++) vel[c] = v;
    if (fl_damping_pressures(&net, vel, p) != 0) return -1;
    for (int c = 0; c < z->nst; c++) dp[c] = fabs(p[net.chamber[c][1]] - p[net.chamber[c][2]]);
    return 0;
}

static void static_design(size_ctx *z) {
    const def_design *d = &z->s.design;
    double pabs = d->p0_Pa + IH_PATM_PA, w = 2.0 * M_PI * d->f_bounce_Hz;
    for (int c = 0; c < z->nst; c++) {
        ih_strut_def *t = &z->s.strut[c];
        int a = axle_of(c);
        double F0 = d->m_corner_kg[a] * IH_G_MPS2, r = d->area_ratio, L = d->dead_length_m;
        t->p0_Pa = d->p0_Pa;
        t->p3_Pa = t->type == IH_STRUT_A ? d->p0_Pa : 0.0;
        t->A1_m2 = F0 / (d->p0_Pa * (1.0 - r)); /* F0 = p0 A1 - p0 A3 */
        t->A3_m2 = r * t->A1_m2;
        t->V10_m3 = t->A1_m2 * L;
        t->V20_m3 = t->A1_m2 * L;
        /* strut B: oil annulus; strut A: a gas column of gas3_length_m, comparable to gas 4's
         * V40/A1, so compression and rebound harden alike (paper section 2) */
        t->V30_m3 = t->A3_m2 * (t->type == IH_STRUT_A ? d->gas3_length_m : L);
        double A2 = t->A1_m2 - t->A3_m2, k = d->m_corner_kg[a] * w * w;
        z->V40_base[c] = z->s.fluid.gas_n * pabs * A2 * A2 / k; /* Eq. 4 linearised: the U1 value */
        memset(&t->a12, 0, sizeof t->a12);
        memset(&t->a13, 0, sizeof t->a13); /* an open passage where port 3 is unpiped (Eq. 19) */
    }
    for (int a = 0; a < z->na; a++) {
        z->k_target[a] = 2.0 * d->m_corner_kg[a] * w * w;
        double cc = 2.0 * sqrt(z->k_target[a] / 2.0 * d->m_corner_kg[a]); /* critical, per corner */
        z->f_target[0][a] = 2.0 * d->zeta_crack * cc * d->v_crack_mps;
        z->f_target[1][a] = 2.0 * d->zeta_open * cc * d->v_open_mps;
    }
    for (int k = 0; k < z->s.npipe; k++) {
        ih_pipe_def *p = &z->s.pipe[k];
        int gas = p->port_a == 4 || (p->port_a == 3 && z->s.strut[p->corner_a].type == IH_STRUT_A);
        if (!(p->diameter_m > 0)) p->diameter_m = gas ? d->gas_pipe_d_m : d->oil_pipe_d_m;
    }
}

/* The words for a grouping of nvar unknowns. */
static const char *grouping(const size_ctx *z, int nvar) {
    return nvar == 1 ? "in total" : nvar == z->na ? "per axle" : z->na == 2 ? "per corner" : "per station";
}

static int size_valves(size_ctx *z, char *report, size_t len) {
    double u[IH_MAX_STATION], zero[IH_MAX_STATION] = { 0 }, start[IH_MAX_STATION], ac[IH_MAX_STATION], dpc[IH_MAX_STATION],
        dpo[IH_MAX_STATION];
    z->stage = 0;
    if (solve_grouped(z, damp_res, u, zero) != 0) { ih_set_error("size: no bleed areas meet the crack damping"); return -1; }
    int n0 = z->nvar;
    if (valve_dp(z, z->s.design.v_crack_mps, dpc) != 0) return -1;
    for (int c = 0; c < z->nst; c++) ac[c] = z->s.strut[c].a12.bleed_m2;
    z->stage = 1;
    /* start from the area that keeps the orifice law's F ~ (v / a)^2 on target */
    const def_design *d = &z->s.design;
    double grow = d->v_open_mps / d->v_crack_mps * sqrt(d->zeta_crack * d->v_crack_mps / (d->zeta_open * d->v_open_mps));
    for (int i = 0; i < z->nst; i++) start[i] = u[i < n0 ? i : 0] + log(grow);
    if (solve_grouped(z, damp_res, u, start) != 0) { ih_set_error("size: no valve areas meet the full-open damping"); return -1; }
    if (valve_dp(z, z->s.design.v_open_mps, dpo) != 0) return -1;
    for (int c = 0; c < z->nst; c++) {
        ih_valve_def *v = &z->s.strut[c].a12;
        double full = v->bleed_m2;
        if (!(full > ac[c] && dpo[c] > dpc[c])) {
            ih_set_error("size: strut %s: the full-open damping target needs no extra valve area (check zeta_open)",
                         ih_station_name(z->na, c));
            return -1;
        }
        v->bleed_m2 = ac[c];
        v->comp_m2 = v->reb_m2 = full - ac[c];
        v->crack_comp_Pa = v->crack_reb_Pa = dpc[c];
        v->open_comp_Pa = v->open_reb_Pa = dpo[c];
    }
    size_t used = strlen(report);
    snprintf(report + used, len - used, "; damping matched %s", grouping(z, z->nvar < n0 ? z->nvar : n0));
    return 0;
}

static int size_bars(size_ctx *z, const char *design_path) {
    const char *rel = z->s.design.bar_match;
    if (!rel[0]) return 0;
    if (z->na != 2) {
        ih_set_error("%s: [design] bar_match: the bars are matched to a suspension's roll stiffness per axle for two axles; "
                     "this design has %d (valid: no bar_match, or [bar.N] rates in the sized file)", design_path, z->na);
        return -1;
    }
    char path[IH_PATH_MAX + 64];
    const char *slash = strrchr(design_path, '/');
    if (rel[0] == '/' || !slash) snprintf(path, sizeof path, "%s", rel);
    else snprintf(path, sizeof path, "%.*s/%s", (int)(slash - design_path), design_path, rel);
    def_suspension ref;
    if (ih_suspension_load_src(path, NULL, NULL, 0, &ref) != IH_OK) return -1;
    pm_model mr, ms;
    pm_stiffness kr, ks;
    z->s.bar_Nm_per_rad[0] = z->s.bar_Nm_per_rad[1] = 0.0;
    if (pm_model_init(&mr, &ref, NULL) != 0 || pm_model_init(&ms, &z->s, NULL) != 0) return -1;
    if (pm_stiffness_at(&mr, PM_ROLL, 0.0, &kr) != 0 || pm_stiffness_at(&ms, PM_ROLL, 0.0, &ks) != 0) return -1;
    double need[2] = { kr.k_front - ks.k_front, kr.k_rear - ks.k_rear };
    for (int a = 0; a < 2; a++) {
        if (need[a] < 0) {
            ih_set_error("size: %s is already stiffer in roll than %s: no bar can match it", z->s.name, path);
            return -1;
        }
        z->s.bar_Nm_per_rad[a] = need[a];
    }
    return 0;
}

/* The sizing steps on a context of their own (heap: the definition is large; no static state). */
static int size_steps(size_ctx *z, const def_suspension *design, char *report, size_t len) {
    z->nst = z->s.nstrut;
    z->na = z->nst / 2;
    if (z->s.design.naxle != z->na) {
        ih_set_error("%s: [design] gives targets for %d axles; its struts are on %d (valid: one target set per axle)",
                     design->path, z->s.design.naxle, z->na);
        return -1;
    }
    static_design(z);
    double u[IH_MAX_STATION], zero[IH_MAX_STATION] = { 0 };
    if (solve_grouped(z, bounce_res, u, zero) != 0) {
        ih_set_error("size: %s: no gas volumes give the target bounce rates", design->name);
        return -1;
    }
    set_gas(z, u);
    double d[IH_MAX_STATION];
    if (bounce_rates(z, d) != 0) return -1;
    snprintf(report, len, "bounce rates matched %s%s (", grouping(z, z->nvar),
             z->nvar != 1 ? "" : z->na == 2 ? ": shared gas keeps front and rear from being set apart"
                                            : ": shared gas keeps the axles from being set apart");
    for (int a = 0; a < z->na; a++) { /* Eq. 5: the axle's bounce rate on its two stations' mass */
        double f = sqrt((d[2 * a] + d[2 * a + 1]) / (2 * z->s.design.m_corner_kg[a])) / (2 * M_PI);
        size_t used = strlen(report);
        if (z->na == 2) snprintf(report + used, len - used, "%s%.3f Hz %s", a ? ", " : "", f, a ? "rear)" : "front");
        else snprintf(report + used, len - used, "%s%.3f Hz axle %d%s", a ? ", " : "", f, a + 1, a + 1 == z->na ? ")" : "");
    }
    if (size_valves(z, report, len) != 0) return -1;
    return size_bars(z, design->path);
}

int sz_size(const def_suspension *design, def_suspension *out, char *report, size_t len) {
    size_ctx *z = calloc(1, sizeof *z);
    if (!z) { ih_set_error("size: out of memory"); return -1; }
    z->s = *design;
    report[0] = '\0';
    int rc = size_steps(z, design, report, len);
    if (rc == 0) *out = z->s;
    free(z);
    return rc;
}
