/* The public analysis API (include/ihsim/ihsim_analysis.h) against references it does not compute:
 * the eigenvalues of its A (LAPACK on the row-major matrix, i.e. on A transposed) against
 * ih_modes; the FRF at a low frequency against the DC gain D - C A^-1 B solved here by Gaussian
 * elimination and against the static compliance; the trim's tyre loads against the vehicle's
 * weight; the sized suspension's bounce frequencies against the design's target; and the public
 * results against the CLI's `ihsim linearize` / `ihsim frf` / `ihsim analyze` files on one scenario.
 * Two threads give the bytes one after the other gives. Only the public headers are included
 * (as an embedder would). */
#include <complex.h>
#include <jansson.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "ihsim/ihsim_analysis.h"

void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda, double *wr, double *wi,
            double *vl, const int *ldvl, double *vr, const int *ldvr, double *work, const int *lwork, int *info);

static int name_index(char *const *names, int n, const char *name) {
    for (int i = 0; i < n; i++)
        if (!strcmp(names[i], name)) return i;
    return -1;
}

static ih_model *load(const char *scenario) {
    ih_model *m = NULL;
    CHECK_MSG(ih_model_load(scenario, NULL, 0, &m) == IH_OK, "%s", ih_last_error());
    return m;
}

/* x = M^-1 b by Gaussian elimination with partial pivoting (M n x n row-major, overwritten). 0 ok. */
static int solve(double complex *M, double complex *b, int n) {
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (cabs(M[i * n + k]) > cabs(M[p * n + k])) p = i;
        if (M[p * n + k] == 0) return -1;
        for (int j = 0; j < n; j++) { double complex t = M[k * n + j]; M[k * n + j] = M[p * n + j]; M[p * n + j] = t; }
        double complex t = b[k]; b[k] = b[p]; b[p] = t;
        for (int i = k + 1; i < n; i++) {
            double complex f = M[i * n + k] / M[k * n + k];
            for (int j = k; j < n; j++) M[i * n + j] -= f * M[k * n + j];
            b[i] -= f * b[k];
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        for (int j = k + 1; j < n; j++) b[k] -= M[k * n + j] * b[j];
        b[k] /= M[k * n + k];
    }
    return 0;
}

/* Every mode ih_modes reports is an eigenvalue of the public A (row-major), found by LAPACK on
 * the matrix as stored (A transposed: the same spectrum), with f = |lambda| / 2 pi and
 * zeta = -Re lambda / |lambda|; the energy shares sum to 1. */
void test_analysis_api_modes_are_eigenvalues(void) {
    ih_model *m = load("scenarios/bump.ini");
    ih_linear *L = NULL;
    if (!m) return;
    CHECK_MSG(ih_linearize(m, 0, &L) == IH_OK && L, "%s", ih_last_error());
    ih_mode modes[32];
    int n = 0, nr = ih_ride_coord_count(ih_model_vehicle(m)->naxle);
    double share[32 * 7];
    CHECK(nr == 7 && !strcmp(ih_ride_coord(2, 3), "zu_fl_m") && ih_ride_coord(2, 7) == NULL && ih_ride_coord_count(3) == 9 &&
          !strcmp(ih_ride_coord(3, 8), "zu_3r_m") && ih_ride_coord_count(7) == 0);
    CHECK_MSG(ih_modes(m, 0, 30.0, modes, 32, &n, share, nr) == IH_OK, "%s", ih_last_error());
    CHECK(n >= 7);
    if (L) {
        int nx = L->nx, lwork = 8 * nx, info = 0, one = 1;
        CHECK(L->size == sizeof *L && nx > 14 && L->nu > 0 && L->ny > 0);
        CHECK(!strcmp(L->state_names[0], "z_m") && name_index(L->output_names, L->ny, "az_mps2") >= 0);
        double *a = malloc(sizeof *a * (size_t)nx * nx), *wr = malloc(sizeof *wr * nx), *wi = malloc(sizeof *wi * nx);
        double *work = malloc(sizeof *work * (size_t)lwork), v[1];
        memcpy(a, L->A, sizeof *a * (size_t)nx * nx);
        dgeev_("N", "N", &nx, a, &nx, wr, wi, v, &one, v, &one, work, &lwork, &info);
        CHECK(info == 0);
        for (int i = 0; i < n && info == 0; i++) {
            double best = INFINITY, w = hypot(modes[i].re, modes[i].im);
            for (int k = 0; k < nx; k++) best = fmin(best, hypot(wr[k] - modes[i].re, wi[k] - modes[i].im) / w);
            CHECK_MSG(best < 1e-8, "mode %s %.4f Hz: nearest eigenvalue of A %.3g away", modes[i].name, modes[i].f_Hz, best);
            CHECK_REL(modes[i].f_Hz, w / (2 * M_PI), 1e-12);
            CHECK_REL(modes[i].zeta, -modes[i].re / w, 1e-12);
            double sum = 0;
            CHECK(modes[i].share == share + i * nr); /* into the caller's array */
            for (int c = 0; c < nr; c++) sum += modes[i].share[c];
            CHECK_NEAR(sum, 1.0, 1e-9);
            CHECK(modes[i].name[0] != '\0' && (i == 0 || modes[i].f_Hz >= modes[i - 1].f_Hz));
        }
        free(a), free(wr), free(wi), free(work);
    }
    /* the body modes of a truck on hydro-pneumatic struts lie around 1-3 Hz, the wheel hops near 10 */
    CHECK(n > 0 && modes[0].f_Hz > 0.5 && modes[0].f_Hz < 3.0);
    ih_linear_free(L);
    ih_model_free(m);
}

/* The FRF of body heave, roll and pitch to a force / moment on the body at 1e-5 Hz: against
 * C (j w I - A)^-1 B + D solved here from the public (row-major) matrices, and against the static
 * compliance of the trimmed vehicle (sim_compliance: a different computation, on the nonlinear
 * statics). (A itself is singular: each static group's oil is conserved.) */
void test_analysis_api_frf_low_frequency(void) {
    ih_model *m = load("scenarios/bump.ini");
    ih_linear *L = NULL;
    if (!m) return;
    CHECK_MSG(ih_linearize(m, 0, &L) == IH_OK && L, "%s", ih_last_error());
    enum { NR = 7 }; /* two axles: heave, roll, pitch and four wheel hops */
    double C[NR * NR];
    CHECK(ih_compliance(m, C, 6) == IH_ERR_INPUT && strstr(ih_last_error(), "n 6 (valid: 7"));
    CHECK_MSG(ih_compliance(m, C, NR) == IH_OK, "%s", ih_last_error());
    static const char *const in[3] = { "force_z_N", "moment_roll_Nm", "moment_pitch_Nm" };
    static const char *const out[3] = { "z_m", "roll_rad", "pitch_rad" };
    for (int k = 0; L && k < 3; k++) {
        double f = 1e-5, mag[3], ph[3];
        CHECK_MSG(ih_frf(L, in[k], out, 3, &f, 1, mag, ph) == IH_OK, "%s", ih_last_error());
        int u = name_index(L->input_names, L->nu, in[k]), nx = L->nx;
        CHECK(u >= 0);
        if (u < 0) continue;
        double complex *M = malloc(sizeof *M * (size_t)nx * nx), *b = malloc(sizeof *b * nx);
        double w = 2 * M_PI * f;
        for (int i = 0; i < nx; i++)
            for (int j = 0; j < nx; j++) M[i * nx + j] = (i == j ? I * w : 0.0) - L->A[i * nx + j];
        for (int i = 0; i < nx; i++) b[i] = L->B[i * L->nu + u];
        CHECK(solve(M, b, nx) == 0); /* b = (j w I - A)^-1 B u */
        for (int o = 0; o < 3; o++) {
            int r = name_index(L->output_names, L->ny, out[o]);
            double complex g = L->D[r * L->nu + u];
            for (int j = 0; j < nx; j++) g += L->C[r * nx + j] * b[j];
            /* the cross terms vanish by symmetry (roll from a heave force): absolute on the direct term's scale */
            double scale = C[k * NR + k];
            CHECK_NEAR(mag[o], cabs(g), 1e-6 * fmax(cabs(g), scale));
            if (cabs(g) > 1e-3 * scale) CHECK_NEAR(ph[o], carg(g) * 180 / M_PI, 1e-3);
            if (o == k) {
                CHECK_REL(mag[o], C[k * NR + k], 2e-3);
                CHECK_NEAR(ph[o], 0.0, 0.1); /* a load raises the coordinate it acts on */
            }
        }
        free(M), free(b);
    }
    ih_linear_free(L);
    ih_model_free(m);
}

/* The trim: the tyres carry the whole vehicle (sprung and unsprung) at standard gravity; the
 * linear model's operating point is that trim. */
void test_analysis_api_trim(void) {
    ih_model *m = load("scenarios/bump.ini");
    if (!m) return;
    ih_trim_result *t = NULL;
    ih_linear *L = NULL;
    CHECK_MSG(ih_trim(m, &t) == IH_OK && t, "%s", ih_last_error());
    CHECK(ih_linearize(m, 0, &L) == IH_OK);
    if (t && L) {
        const ih_vehicle_def *v = ih_model_vehicle(m);
        double fz = 0, mass = v->mass_kg + 2 * (v->axle[0].unsprung_kg + v->axle[1].unsprung_kg);
        for (int c = 0; c < T_NS; c++) {
            char name[32];
            snprintf(name, sizeof name, "fz_%s_N", ih_corner_name[c]);
            int i = name_index(t->output_names, t->ny, name);
            CHECK(i >= 0);
            if (i >= 0) fz += t->y[i];
        }
        CHECK_REL(fz, mass * IH_G_MPS2, 1e-6);
        CHECK(t->nx == L->nx && t->ny == L->ny && t->size == sizeof *t);
        for (int i = 0; i < t->nx && t->nx == L->nx; i++) {
            CHECK(t->x[i] == L->x0[i]);
            CHECK(!strcmp(t->state_names[i], L->state_names[i]));
        }
    }
    ih_trim_free(t);
    ih_linear_free(L);
    ih_model_free(m);
}

static double json_at(json_t *o, const char *key, int i, int j) {
    json_t *row = json_array_get(json_object_get(o, key), (size_t)i);
    return json_number_value(j < 0 ? row : json_array_get(row, (size_t)j));
}

/* The public results equal the CLI's files on one scenario: `ihsim linearize` (A..D, names, the
 * operating point), `ihsim frf` (magnitude and phase at its log-spaced frequencies) and `ihsim
 * analyze --json` (modes and fixed-body properties). */
void test_analysis_api_matches_cli(void) {
    ih_model *m = load("scenarios/bump.ini");
    if (!m) return;
    ih_linear *L = NULL;
    CHECK_MSG(ih_linearize(m, 0, &L) == IH_OK && L, "%s", ih_last_error());
    char js[512], csv[512], an[512], cmd[2048], err[4096];
    snprintf(js, sizeof js, "%s", th_tmp("api_linear.json"));
    snprintf(csv, sizeof csv, "%s", th_tmp("api_frf.csv"));
    snprintf(an, sizeof an, "%s", th_tmp("api_analyze.json"));
    snprintf(cmd, sizeof cmd, "linearize scenarios/bump.ini -o %s", js);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    json_error_t je;
    json_t *o = json_load_file(js, 0, &je);
    CHECK(o != NULL);
    if (o && L) {
        CHECK((int)json_array_size(json_object_get(o, "states")) == L->nx);
        CHECK((int)json_array_size(json_object_get(o, "inputs")) == L->nu);
        CHECK((int)json_array_size(json_object_get(o, "outputs")) == L->ny);
        for (int i = 0; i < L->ny; i++)
            CHECK(!strcmp(json_string_value(json_array_get(json_object_get(o, "outputs"), (size_t)i)), L->output_names[i]));
        double worst = 0;
        for (int i = 0; i < L->nx; i++)
            for (int j = 0; j < L->nx; j++) worst = fmax(worst, fabs(json_at(o, "A", i, j) - L->A[i * L->nx + j]) / (fabs(L->A[i * L->nx + j]) + 1e-300));
        for (int i = 0; i < L->nx; i++)
            for (int k = 0; k < L->nu; k++) worst = fmax(worst, fabs(json_at(o, "B", i, k) - L->B[i * L->nu + k]) / (fabs(L->B[i * L->nu + k]) + 1e-300));
        for (int r = 0; r < L->ny; r++) {
            for (int j = 0; j < L->nx; j++) worst = fmax(worst, fabs(json_at(o, "C", r, j) - L->C[r * L->nx + j]) / (fabs(L->C[r * L->nx + j]) + 1e-300));
            for (int k = 0; k < L->nu; k++) worst = fmax(worst, fabs(json_at(o, "D", r, k) - L->D[r * L->nu + k]) / (fabs(L->D[r * L->nu + k]) + 1e-300));
        }
        CHECK_MSG(worst < 1e-12, "largest relative difference of A, B, C, D from the CLI's %.3g", worst);
    }
    json_decref(o);

    snprintf(cmd, sizeof cmd, "frf scenarios/bump.ini --in road_fl_m --out az_mps2,pitch_rad --f 0.5:15:7 -o %s", csv);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    th_csv c;
    if (L && th_csv_read(csv, &c) == 0) {
        static const char *const outs[2] = { "az_mps2", "pitch_rad" };
        double f[7], mag[14], ph[14];
        for (int i = 0; i < 7; i++) f[i] = 0.5 * pow(15 / 0.5, i / 6.0);
        CHECK_MSG(ih_frf(L, "road_fl_m", outs, 2, f, 7, mag, ph) == IH_OK, "%s", ih_last_error());
        CHECK(c.nrow == 7);
        int cm[2] = { th_csv_col(&c, "az_mps2_per_m_mag"), th_csv_col(&c, "pitch_rad_per_m_mag") };
        int cp[2] = { th_csv_col(&c, "az_mps2_phase_deg"), th_csv_col(&c, "pitch_rad_phase_deg") };
        CHECK(cm[0] >= 0 && cm[1] >= 0 && cp[0] >= 0 && cp[1] >= 0);
        for (long i = 0; i < c.nrow && i < 7 && cm[1] >= 0 && cp[1] >= 0; i++) {
            CHECK_REL(th_csv_at(&c, i, 0), f[i], 1e-8);
            for (int k = 0; k < 2; k++) {
                CHECK_REL(th_csv_at(&c, i, cm[k]), mag[i * 2 + k], 1e-8);
                CHECK_NEAR(th_csv_at(&c, i, cp[k]), ph[i * 2 + k], 1e-6);
            }
        }
        th_csv_free(&c);
    } else CHECK(0);

    snprintf(cmd, sizeof cmd, "analyze scenarios/bump.ini --json -o %s", an);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    o = json_load_file(an, 0, &je);
    ih_props p;
    ih_mode modes[32];
    double share[32 * 7];
    int n = 0;
    CHECK_MSG(ih_props_of(m, &p) == IH_OK, "%s", ih_last_error());
    CHECK(ih_modes(m, 0, 30.0, modes, 32, &n, share, 7) == IH_OK);
    if (o) {
        const struct { const char *key; double v; } num[] = {
            { "k_bounce_front_N_per_m", p.k_bounce_front_N_per_m }, { "k_bounce_rear_N_per_m", p.k_bounce_rear_N_per_m },
            { "k_roll_front_Nm_per_rad", p.k_roll_front_Nm_per_rad }, { "k_roll_rear_Nm_per_rad", p.k_roll_rear_Nm_per_rad },
            { "k_pitch_Nm_per_rad", p.k_pitch_Nm_per_rad }, { "k_warp_Nm_per_rad", p.k_warp_Nm_per_rad },
            { "k_warp_series_Nm_per_rad", p.k_warp_series_Nm_per_rad }, { "rsdr", p.rsdr },
            { "f_bounce_front_Hz", p.f_bounce_front_Hz }, { "f_bounce_rear_Hz", p.f_bounce_rear_Hz },
            { "damping_bounce_front_at_crack_N", p.damping_bounce_crack_N[0] }, { "vpi_quantitative", p.vpi_quantitative } };
        for (size_t i = 0; i < sizeof num / sizeof *num; i++)
            CHECK_MSG(fabs(json_number_value(json_object_get(o, num[i].key)) - num[i].v) <= 1e-10 * fabs(num[i].v), "%s", num[i].key);
        CHECK((int)json_integer_value(json_object_get(o, "dof")) == p.dof && p.lesis_order == 8 - p.dof);
        CHECK(json_is_true(json_object_get(o, "feasible")) == (p.feasible == 1));
        json_t *jm = json_object_get(o, "modes");
        CHECK((int)json_array_size(jm) == n);
        for (int i = 0; i < n && i < (int)json_array_size(jm); i++) {
            json_t *e = json_array_get(jm, (size_t)i);
            CHECK(!strcmp(json_string_value(json_object_get(e, "dof")), modes[i].name));
            CHECK_REL(json_number_value(json_object_get(e, "f_Hz")), modes[i].f_Hz, 1e-10);
            CHECK_REL(json_number_value(json_object_get(e, "zeta")), modes[i].zeta, 1e-9);
        }
    } else CHECK(0);
    json_decref(o);
    /* the mode stiffness at design height is the props' */
    double k[3];
    CHECK(ih_mode_stiffness(ih_model_suspension(m), ih_model_vehicle(m), "bounce", 0.0, k) == IH_OK);
    CHECK(k[0] == p.k_bounce_front_N_per_m && k[1] == p.k_bounce_rear_N_per_m);
    ih_linear_free(L);
    ih_model_free(m);
}

/* ih_size on the C1 and U1 designs: the sized suspension's fixed-body bounce frequencies (from the
 * design's masses) are the design's target, docs/ANALYSIS.md "Sizing" step 2. */
void test_analysis_api_size(void) {
    static const char *const designs[2] = { "models/designs/C1.ini", "models/designs/U1.ini" };
    for (int i = 0; i < 2; i++) {
        ih_suspension_def d, s;
        char report[512];
        memset(&s, 0, sizeof s);
        CHECK_MSG(ih_suspension_load_design(designs[i], &d) == IH_OK, "%s", ih_last_error());
        CHECK_MSG(ih_size(&d, &s, report, sizeof report) == IH_OK, "%s: %s", designs[i], ih_last_error());
        ih_props p;
        CHECK_MSG(ih_suspension_props_of(&s, NULL, &p) == IH_OK, "%s", ih_last_error());
        CHECK_REL(p.f_bounce_front_Hz, d.design.f_bounce_Hz, 1e-3);
        CHECK_REL(p.f_bounce_rear_Hz, d.design.f_bounce_Hz, 1e-3);
        CHECK(p.feasible == 1);
        CHECK(s.alloc && s.nstrut == 4 && s.design.naxle == 2 && s.design.m_corner_kg[1] > 0); /* sized: its own block */
        ih_suspension_def_release(&d);
        ih_suspension_def_release(&s);
    }
}

/* Bad arguments: an ih_status and a message, nothing written; results of NULL freed quietly. */
void test_analysis_api_errors(void) {
    ih_linear *L = (ih_linear *)1;
    ih_trim_result *t = (ih_trim_result *)1;
    ih_mode md[4];
    int n = -1;
    double C[7 * 7], share[4 * 7];
    CHECK(ih_linearize(NULL, 0, &L) == IH_ERR_INPUT && L == NULL);
    CHECK(ih_trim(NULL, &t) == IH_ERR_INPUT && t == NULL);
    CHECK(ih_modes(NULL, 0, 30, md, 4, &n, share, 7) == IH_ERR_INPUT);
    CHECK(ih_modes(NULL, 0, 30, md, 4, &n, NULL, 7) == IH_ERR_INPUT && strstr(ih_last_error(), "share"));
    CHECK(ih_compliance(NULL, C, 7) == IH_ERR_INPUT);
    ih_linear_free(NULL);
    ih_trim_free(NULL);
    ih_model *m = load("scenarios/bump.ini");
    if (m) {
        CHECK(ih_linearize(m, 9, &L) == IH_ERR_INPUT && L == NULL && strstr(ih_last_error(), "road_class"));
        CHECK(ih_linearize(m, 0, NULL) == IH_ERR_INPUT);
        CHECK(ih_linearize(m, 0, &L) == IH_OK);
        const char *outs[1] = { "nope_m" };
        double f = 1.0, mag = -1, ph;
        CHECK(ih_frf(L, "road_fl_m", outs, 1, &f, 1, &mag, &ph) == IH_ERR_INPUT && strstr(ih_last_error(), "nope_m"));
        outs[0] = "z_m";
        CHECK(ih_frf(L, "no_input", outs, 1, &f, 1, &mag, &ph) == IH_ERR_INPUT);
        f = 0.0;
        CHECK(ih_frf(L, "road_fl_m", outs, 1, &f, 1, &mag, &ph) == IH_ERR_INPUT && mag == -1);
        CHECK(ih_frf(NULL, "road_fl_m", outs, 1, &f, 1, &mag, &ph) == IH_ERR_INPUT);
        CHECK(ih_modes(m, 0, 0.0, md, 4, &n, share, 7) == IH_ERR_INPUT);
        CHECK(ih_modes(m, 0, 30, md, 4, &n, share, 8) == IH_ERR_INPUT && strstr(ih_last_error(), "nride 8 (valid: 7"));
        CHECK(ih_modes(m, 0, 30, md, 4, &n, share, 7) == IH_OK && n == 4); /* at most max */
        ih_props p;
        CHECK(ih_props_sized(m, &p, sizeof p - 8) == IH_ERR_INPUT && strstr(ih_last_error(), "bytes"));
        double k[3];
        CHECK(ih_mode_stiffness(ih_model_suspension(m), NULL, "heave", 0, k) == IH_ERR_INPUT);
        ih_linear_free(L);
        ih_model_free(m);
    }
    /* a handling scenario: the tangent at straight running only */
    if ((m = load("scenarios/step_steer.ini"))) {
        L = NULL;
        CHECK(ih_linearize(m, 3, &L) == IH_ERR_INPUT && strstr(ih_last_error(), "ride scenario"));
        CHECK_MSG(ih_linearize(m, 0, &L) == IH_OK && L && L->handling == 1, "%s", ih_last_error());
        ih_linear_free(L);
        ih_model_free(m);
    }
    ih_suspension_def d, s;
    char report[64];
    memset(&d, 0, sizeof d);
    CHECK(ih_size(&d, &s, report, sizeof report) == IH_ERR_INPUT && strstr(ih_last_error(), "bytes"));
}

/* Two threads analysing two models give the bytes that one after the other gives (ThreadSanitizer
 * runs this too: make tsan runs the tests named *reentrant*). */
typedef struct an_job {
    const char *set;
    double A00, mag[6], ph[6];
    ih_mode modes[16];
    double share[16 * 7];
    int nmodes, ok;
} an_job;

static void *an_run(void *p) {
    an_job *j = p;
    ih_model *m = NULL;
    ih_linear *L = NULL;
    const char *sets[1] = { j->set };
    static const char *const outs[2] = { "az_mps2", "pitch_rad" };
    double f[3] = { 0.7, 2.0, 9.0 };
    j->ok = ih_model_load("scenarios/bump.ini", sets, 1, &m) == IH_OK && ih_linearize(m, 0, &L) == IH_OK &&
            ih_frf(L, "road_m", outs, 2, f, 3, j->mag, j->ph) == IH_OK &&
            ih_modes(m, 0, 30.0, j->modes, 16, &j->nmodes, j->share, 7) == IH_OK;
    for (int i = 0; i < j->nmodes; i++) j->modes[i].share = NULL; /* each job's own array: compared below */
    if (L) j->A00 = L->A[L->nx + 7];
    ih_linear_free(L);
    ih_model_free(m);
    return NULL;
}

void test_analysis_api_reentrant(void) {
    static an_job serial[2], par[2];
    const char *sets[2] = { "scenario.suspension=../models/suspensions/C1.ini", "scenario.suspension=../models/suspensions/U1.ini" };
    for (int i = 0; i < 2; i++) {
        memset(&serial[i], 0, sizeof serial[i]);
        memset(&par[i], 0, sizeof par[i]);
        serial[i].set = par[i].set = sets[i];
        an_run(&serial[i]);
        CHECK_MSG(serial[i].ok, "%s", ih_last_error());
    }
    pthread_t th[2];
    for (int i = 0; i < 2; i++) CHECK(pthread_create(&th[i], NULL, an_run, &par[i]) == 0);
    for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; i++) {
        CHECK(par[i].ok);
        CHECK(memcmp(serial[i].mag, par[i].mag, sizeof par[i].mag) == 0 && memcmp(serial[i].ph, par[i].ph, sizeof par[i].ph) == 0);
        CHECK(serial[i].nmodes == par[i].nmodes && memcmp(serial[i].modes, par[i].modes, sizeof par[i].modes) == 0 &&
              memcmp(serial[i].share, par[i].share, sizeof par[i].share) == 0);
        CHECK(serial[i].A00 == par[i].A00);
    }
    CHECK(serial[0].mag[0] != serial[1].mag[0]); /* two different suspensions */
}

/* ih_linear_validity on C1 over the bump's trim: no warning at small RMS values; a travel RMS of a
 * third of the bump stop's clearance plus 1 mm reaches a stop at every station (3 sigma from the
 * trim), a tyre-load RMS above a third of the static load lifts the wheel (the static loads from
 * the weight: the four add up to the vehicle's weight), one line per station in station order. */
void test_linear_validity(void) {
    ih_model *m = NULL;
    CHECK_MSG(ih_model_load("scenarios/bump.ini", NULL, 0, &m) == IH_OK, "%s", ih_last_error());
    ih_linear *L = NULL;
    CHECK_MSG(m && ih_linearize(m, 0, &L) == IH_OK && L, "%s", ih_last_error());
    if (!L) { ih_model_free(m); return; }
    const ih_suspension_def *s = ih_model_suspension(m);
    int ns = s->nstrut;
    double small[12], travel[12], fz[12];
    char *t = NULL;
    for (int c = 0; c < ns; c++) small[c] = 1e-4;
    CHECK(ih_linear_validity(L, m, small, small, &t) == IH_OK && t && t[0] == '\0');
    ih_free(t);
    CHECK(ih_linear_validity(NULL, m, NULL, NULL, &t) == IH_ERR_INPUT && ih_linear_validity(L, m, NULL, NULL, NULL) == IH_ERR_INPUT);
    small[2] = -1e-4; /* an r.m.s. below zero is refused, naming the station */
    CHECK_MSG(ih_linear_validity(L, m, small, NULL, &t) == IH_ERR_INPUT && strstr(ih_last_error(), "travel_rms_m[2] (station rl)"),
              "%s", ih_last_error());
    small[2] = 1e-4, small[3] = -1e-4;
    CHECK(ih_linear_validity(L, m, NULL, small, &t) == IH_ERR_INPUT && strstr(ih_last_error(), "fz_rms_N[3] (station rr)"));
    small[3] = NAN; /* not given: no warning for that station */
    CHECK(ih_linear_validity(L, m, small, small, &t) == IH_OK && t && t[0] == '\0');
    ih_free(t);
    double d0[12], fz0[12], weight = 0;
    for (int c = 0; c < ns; c++) {
        char n[32];
        snprintf(n, sizeof n, "defl_%s_m", ih_station_name(2, c));
        for (int i = 0; i < L->ny; i++) if (!strcmp(L->output_names[i], n)) d0[c] = L->y0[i];
        snprintf(n, sizeof n, "fz_%s_N", ih_station_name(2, c));
        for (int i = 0; i < L->ny; i++) if (!strcmp(L->output_names[i], n)) fz0[c] = L->y0[i];
        travel[c] = (s->strut[c].bump_m - d0[c]) / 3 + 1e-3;
        fz[c] = fz0[c] / 3 * 1.01;
        weight += fz0[c];
    }
    const ih_vehicle_def *v = ih_model_vehicle(m);
    double mass = v->mass_kg;
    for (int a = 0; a < v->naxle; a++) mass += 2 * v->axle[a].unsprung_kg;
    CHECK_REL(weight, mass * IH_G_MPS2, 1e-3); /* the trim's tyre loads carry the weight */
    CHECK(ih_linear_validity(L, m, travel, NULL, &t) == IH_OK);
    int lines = 0;
    for (const char *p = t; p && (p = strstr(p, "reaches a stop")); p++) lines++;
    CHECK_MSG(lines == ns && !strncmp(t, "strut fl:", 9), "%s", t);
    ih_free(t);
    CHECK(ih_linear_validity(L, m, NULL, fz, &t) == IH_OK);
    lines = 0;
    for (const char *p = t; p && (p = strstr(p, "the wheel lifts")); p++) lines++;
    CHECK_MSG(lines == ns && strstr(t, "tyre rr:"), "%s", t);
    ih_free(t);
    ih_linear_free(L);
    ih_model_free(m);
}

/* ih_linear_validity's branches one station each (review r3): a heavy body on fl's lowered bump
 * stop (the trim on it, "bump"), fr 1 mm short of its bump stop at 3 x its travel RMS (nothing), rl
 * 1 mm past it with a rebound stop farther than the bump stop (the stroke reaches the bump stop),
 * rr past its close rebound stop at 3 sigma but not its bump stop; a light body on rl's rebound
 * stop ("rebound"). Each station's own RMS (fl's 0: the trim's warning does not need it). */
static int d0_of(const ih_linear *L, const char *sn, double *d0) {
    char n[32];
    snprintf(n, sizeof n, "defl_%s_m", sn);
    for (int i = 0; i < L->ny; i++) if (!strcmp(L->output_names[i], n)) return *d0 = L->y0[i], 1;
    return 0;
}

void test_linear_validity_branches(void) {
    const char *heavy[] = { "body.mass_kg=20000", "strut.fl.bump_stop_m=0.04", "strut.rl.rebound_stop_m=0.2",
                            "strut.rr.rebound_stop_m=0.03" };
    ih_model *m = NULL;
    ih_linear *L = NULL;
    CHECK_MSG(ih_model_load("scenarios/bump.ini", heavy, 4, &m) == IH_OK && ih_linearize(m, 0, &L) == IH_OK, "%s", ih_last_error());
    if (!L) { ih_model_free(m); return; }
    double d0[4] = { 0 }, travel[4];
    const char *sn[4] = { "fl", "fr", "rl", "rr" };
    for (int c = 0; c < 4; c++) CHECK(d0_of(L, sn[c], &d0[c]));
    travel[0] = 0;
    travel[1] = (0.12 - d0[1]) / 3 - 1e-3 / 3;
    travel[2] = (0.12 - d0[2]) / 3 + 1e-3 / 3;
    travel[3] = (0.12 - d0[3]) / 3 - 1e-3 / 3; /* 1 mm short of the bump stop; past the rebound stop at 0.03 */
    CHECK_MSG(d0[3] - 3 * travel[3] < -0.03 && d0[3] - 2 * travel[3] > -0.03, "rr: d0 %g, travel %g", d0[3], travel[3]);
    char *t = NULL;
    CHECK(ih_linear_validity(L, m, travel, NULL, &t) == IH_OK && t);
    char want[3][64] = { "", "", "" };
    snprintf(want[0], sizeof want[0], "the trim rests on strut fl's bump stop (deflection ");
    snprintf(want[1], sizeof want[1], "strut rl: 3 x travel RMS");
    snprintf(want[2], sizeof want[2], "strut rr: 3 x travel RMS");
    const char *p = t;
    for (int k = 0; k < 3 && p; k++) {
        CHECK_MSG(!strncmp(p, want[k], strlen(want[k])), "line %d: %s", k, p);
        p = strchr(p, '\n');
        if (p) p++;
    }
    CHECK_MSG(p && *p == '\0' && !strstr(t, "strut fr"), "three lines, none of fr: %s", t);
    ih_free(t);
    ih_linear_free(L), L = NULL;
    ih_model_free(m), m = NULL;
    const char *light[] = { "body.mass_kg=6000", "strut.rl.rebound_stop_m=0.11" };
    CHECK_MSG(ih_model_load("scenarios/bump.ini", light, 2, &m) == IH_OK && ih_linearize(m, 0, &L) == IH_OK, "%s", ih_last_error());
    if (L) {
        CHECK(ih_linear_validity(L, m, NULL, NULL, &t) == IH_OK && t);
        CHECK_MSG(t && !strncmp(t, "the trim rests on strut rl's rebound stop (deflection -0.", 56) && strchr(t, '\n')[1] == '\0', "%s", t);
        ih_free(t);
    }
    ih_linear_free(L);
    ih_model_free(m);
}

/* linearize's JSON for three axles or more names where each wheel station meets the road,
 * x_1 - x_a behind the front axle (the asymmetric fixture: axles at 2.6, -0.9, -2.4 m, so 0, 3.5
 * and 5.0 m, two stations each); for two axles wheelbase_m says it and the key is absent. */
void test_linear_json_station_lags(void) {
    const char *scen[2] = { "tests/fixtures/asym_3axle_flat.ini", "scenarios/bump.ini" };
    const double want[6] = { 0, 0, 3.5, 3.5, 5.0, 5.0 };
    for (int k = 0; k < 2; k++) {
        ih_model *m = NULL;
        ih_linear *L = NULL;
        CHECK_MSG(ih_model_load(scen[k], NULL, 0, &m) == IH_OK && ih_linearize(m, 0, &L) == IH_OK, "%s", ih_last_error());
        char path[256];
        snprintf(path, sizeof path, "%s", th_tmp("lin_lags.json"));
        FILE *f = fopen(path, "w");
        CHECK(f && L && ih_linear_write(L, "json", f) == IH_OK);
        if (f) fclose(f);
        json_error_t je;
        json_t *o = json_load_file(path, 0, &je), *lags = json_object_get(o, "station_lag_m");
        if (k == 0) {
            CHECK_MSG(json_array_size(lags) == 6, "%s", path);
            for (size_t i = 0; i < json_array_size(lags) && i < 6; i++) CHECK_NEAR(json_real_value(json_array_get(lags, i)), want[i], 1e-12);
            CHECK_NEAR(json_real_value(json_object_get(o, "wheelbase_m")), 5.0, 1e-12);
        } else CHECK(o && !lags);
        json_decref(o);
        ih_linear_free(L);
        ih_model_free(m);
    }
}
