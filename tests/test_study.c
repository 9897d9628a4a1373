/* ihsim_study.h: the threshold search against a criterion known in closed form (x >= c) and the
 * number of halvings its bounds give; ih_critical_speed on the shipped fishhook against a
 * brute-force scan of the same model at fixed amplitude; the Pareto front against a pairwise
 * dominance check and, in two objectives, against a sort-and-sweep; the rank order and the
 * competition ranks against hand-made cases; hostile arguments refused with the field named. */
#include <dirent.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "ihsim/ihsim_io.h"
#include "ihsim/ihsim_study.h"

static unsigned long long rng_state;
static double urand01(void) { /* xorshift64, uniform in [0, 1) */
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}

/* ------------------------------------------------------------------ the search, closed form */

/* Drive b against met(x) = x >= c; the points reported, at most max, into xs. */
static int drive(ih_bracket *b, double c, double *xs, int max) {
    int n = 0;
    for (double x; ih_bracket_next(b, &x) && n < max;) {
        xs[n++] = x;
        CHECK(ih_bracket_report(b, x, x >= c) == IH_OK);
    }
    return n;
}

/* Halvings of width down to res, counted from the closed form: the least k with width / 2^k <= res. */
static int halvings(double width, double res) { return width <= res ? 0 : (int)ceil(log2(width / res) - 1e-12); }

static void one_search(double lo, double hi, double step, double res, double c) {
    ih_bracket b;
    double xs[20000];
    CHECK(ih_bracket_init(&b, lo, hi, step, res) == IH_OK);
    int n = drive(&b, c, xs, 20000), k0 = step == 0 ? 1 : (int)ceil((c - lo) / step - 1e-12);
    double last = step == 0 ? hi : fmin(lo + (double)(b.grid - 1) * step, hi);
    CHECK(n == b.runs && n <= ih_bracket_max_runs(&b));
    if (c <= lo) { CHECK(b.state == IH_BRACKET_MET_AT_LO && n == 1 && b.above == lo); return; }
    if (c > last) { CHECK_MSG(b.state == IH_BRACKET_NOT_MET && n == b.grid && b.below == last, "c %g last %g", c, last); return; }
    CHECK_MSG(b.state == IH_BRACKET_FOUND, "lo %g hi %g step %g res %g c %g: state %d", lo, hi, step, res, c, b.state);
    CHECK_MSG(b.below < c && c <= b.above && b.above - b.below <= res, "c %.17g in (%.17g, %.17g]?", c, b.below, b.above);
    /* the scan stops at its first point at or above c, then halves one step down to the resolution */
    double width = step == 0 ? hi - lo : fmin(lo + k0 * step, hi) - (lo + (k0 - 1) * step);
    CHECK_MSG(n == k0 + 1 + halvings(width, res), "runs %d, closed form %d + 1 + %d", n, k0, halvings(width, res));
    for (int i = 0; i < n; i++) /* the bracket's ends are the tightest reported points on either side */
        CHECK((xs[i] >= c) ? xs[i] >= b.above : xs[i] <= b.below);
}

void test_study_bracket_closed_form(void) {
    rng_state = 0x2545F4914F6CDD1DULL;
    one_search(30, 60, 0, 0.5, 41.3);   /* batch --critical-speed 30:60 --resolution 0.5 */
    one_search(30, 60, 0, 0.5, 30.0);   /* met at LO */
    one_search(30, 60, 0, 0.5, 60.0);   /* met at HI only */
    one_search(30, 60, 0, 0.5, 60.01);  /* not met up to HI */
    one_search(30, 100, 5, 0.5, 77.7);  /* sweep's defaults */
    one_search(30, 100, 15, 0.5, 95);   /* the scan ends at 90, below HI: not met */
    for (int t = 0; t < 300; t++) {
        double lo = 100 * urand01(), hi = lo + 1e-3 + 200 * urand01(), range = hi - lo;
        double step = urand01() < 0.3 ? 0 : range * (1e-3 + urand01()), res = range * (1e-6 + 0.1 * urand01());
        one_search(lo, hi, step, res, lo - 0.1 * range + 1.2 * range * urand01());
    }
}

static int has(const char *msg, const char *a, const char *b) { return strstr(msg, a) && strstr(msg, b); }

void test_study_bracket_hostile(void) {
    ih_bracket b;
    CHECK(ih_bracket_init_sized(NULL, sizeof b, 0, 1, 0, 0.1) == IH_ERR_INPUT && has(ih_last_error(), "b is NULL", ""));
    CHECK(ih_bracket_init_sized(&b, sizeof b - 8, 0, 1, 0, 0.1) == IH_ERR_INPUT && has(ih_last_error(), "sizeof *b", "bytes"));
    static const double bad[][4] = { { 1, 1, 0, 0.1 }, { 2, 1, 0, 0.1 }, { NAN, 1, 0, 0.1 }, { 0, INFINITY, 0, 0.1 },
                                     { 0, 1, -1, 0.1 }, { 0, 1, NAN, 0.1 }, { 0, 1, 1e-5, 0.1 }, { 0, 1, 1e-12, 0.1 },
                                     { 0, 1, 0, 0 }, { 0, 1, 0, -1 }, { 0, 1, 0, NAN }, { 0, 1, 0, 1e-10 } };
    static const char *const field[] = { "lo", "lo", "lo", "hi", "step", "step", "step", "step",
                                         "resolution", "resolution", "resolution", "resolution" };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        ih_status st = ih_bracket_init(&b, bad[i][0], bad[i][1], bad[i][2], bad[i][3]);
        CHECK_MSG(st == IH_ERR_INPUT && has(ih_last_error(), field[i], "valid"), "case %zu: %d %s", i, st, ih_last_error());
    }
    CHECK(ih_bracket_init(&b, 0, 1, 0, 0.1) == IH_OK);
    CHECK(ih_bracket_report(&b, 0.5, 1) == IH_ERR_INPUT && has(ih_last_error(), "x = 0.5", "valid"));
    CHECK(b.runs == 0 && b.index == 0);                          /* refused: unchanged */
    CHECK(ih_bracket_report(&b, 0, 1) == IH_OK && b.state == IH_BRACKET_MET_AT_LO);
    double x = -1;
    CHECK(ih_bracket_next(&b, &x) == 0 && x == -1);
    CHECK(ih_bracket_report(&b, 0, 1) == IH_ERR_INPUT && has(ih_last_error(), "still running", "valid"));
    b.size = 1;
    CHECK(ih_bracket_report(&b, 0, 1) == IH_ERR_INPUT && has(ih_last_error(), "b->size", "bytes"));
    CHECK(ih_bracket_report(NULL, 0, 1) == IH_ERR_INPUT && has(ih_last_error(), "b is NULL", ""));
}

/* ------------------------------------------------------------------ critical speed of a model */

static int count_run(void *user, const ih_critical_run *r) {
    int *n = user;
    CHECK(r->summary && r->summary->size == sizeof(ih_summary) && (r->status == IH_OK || r->status == IH_ERR_SOLVER));
    CHECK(r->met == (r->summary->two_wheel_lift != 0));
    return ++*n >= 1000;
}

static int stop_first(void *user, const ih_critical_run *r) { (void)user; (void)r; return 1; }

typedef struct speeds { int n; double v_mps[64]; int dir_ok[64]; } speeds;

static int note_speed(void *user, const ih_critical_run *r) {
    speeds *s = user;
    char want[64];
    snprintf(want, sizeof want, "/v%06.2f", 3.6 * r->speed_mps);
    if (s->n < 64) s->dir_ok[s->n] = r->outdir && strstr(r->outdir, want) != NULL, s->v_mps[s->n++] = r->speed_mps;
    return 0;
}

static int lifts_at(double amp_deg, double v_mps) {
    ih_model *m = NULL;
    char a[64];
    ih_summary s;
    CHECK(ih_model_load("scenarios/fishhook.ini", (const char *[]){ "scenario.suspension=../models/suspensions/U1.ini" }, 1, &m) == IH_OK);
    snprintf(a, sizeof a, "scenario.speed_mps=%.17g", v_mps);
    CHECK(m && ih_model_set(m, a) == IH_OK);
    snprintf(a, sizeof a, "steer.amplitude_deg=%.6f", amp_deg);
    CHECK(m && ih_model_set(m, a) == IH_OK);
    ih_status st = m ? ih_model_run(m, NULL, &s) : IH_ERR_INPUT;
    CHECK(st == IH_OK || st == IH_ERR_SOLVER);
    ih_model_free(m);
    return st <= IH_ERR_SOLVER && s.two_wheel_lift;
}

void test_study_critical_vs_scan(void) {
    ih_model *m = NULL;
    CHECK(ih_model_load("scenarios/fishhook.ini", (const char *[]){ "scenario.suspension=../models/suspensions/U1.ini" }, 1, &m) == IH_OK);
    if (!m) return;
    unsigned long long fp = ih_model_fingerprint(m);
    ih_critical_def d = ih_critical_default_def();
    int nrun = 0;
    d.lo_mps = 30 / 3.6, d.hi_mps = 60 / 3.6, d.resolution_mps = 0.25 / 3.6;
    d.on_run = count_run, d.user = &nrun;
    ih_critical_result r;
    CHECK_MSG(ih_critical_speed(m, &d, &r) == IH_OK, "%s", ih_last_error());
    CHECK(ih_model_fingerprint(m) == fp && fabs(ih_model_scenario(m)->speed_mps - 50 / 3.6) < 1e-12); /* only read */
    printf("  U1 fishhook: critical %.4f km/h (%.4f..%.4f), amplitude %.3f deg, %d runs\n", 3.6 * r.critical_mps,
           3.6 * r.below_mps, 3.6 * r.above_mps, r.amplitude_deg, r.runs);
    CHECK(r.state == IH_BRACKET_FOUND && r.stopped == 0 && r.runs == nrun && r.critical_mps == r.above_mps);
    CHECK(r.above_mps - r.below_mps <= d.resolution_mps * (1 + 1e-9) && r.below_mps >= d.lo_mps && r.above_mps <= d.hi_mps);
    CHECK(isfinite(r.amplitude_deg) && r.amplitude_deg > 0);
    /* brute force: a 1 km/h scan of 30..60 at the same amplitude; the first speed that lifts and the
     * last that does not bracket the crossing too, so the two brackets overlap, and the search's
     * ends themselves lift / do not */
    double first_met = NAN, last_not = NAN;
    for (int v = 30; v <= 60; v++) {
        int met = lifts_at(r.amplitude_deg, v / 3.6);
        if (met && isnan(first_met)) first_met = v / 3.6;
        if (!met && isnan(first_met)) last_not = v / 3.6;
        CHECK_MSG(!isfinite(first_met) || met, "not monotone at %d km/h", v);
    }
    CHECK_MSG(last_not < r.above_mps && r.below_mps < first_met, "scan %.4f..%.4f km/h", 3.6 * last_not, 3.6 * first_met);
    CHECK(lifts_at(r.amplitude_deg, r.above_mps) && !lifts_at(r.amplitude_deg, r.below_mps));
    ih_model_free(m);
}

void test_study_critical_stops_and_folders(void) {
    ih_model *m = NULL;
    CHECK(ih_model_load("scenarios/fishhook.ini", NULL, 0, &m) == IH_OK);
    if (!m) return;
    ih_critical_def d = ih_critical_default_def();
    ih_critical_result r;
    d.lo_mps = 30 / 3.6, d.hi_mps = 60 / 3.6, d.step_mps = 10 / 3.6, d.resolution_mps = 5 / 3.6;
    d.on_run = stop_first;
    CHECK(ih_critical_speed(m, &d, &r) == IH_OK && r.stopped == 1 && r.runs == 1 && r.state == IH_BRACKET_RUNNING);
    CHECK(isnan(r.critical_mps));
    d.on_run = NULL, d.wall_limit_s = 1e-9; /* spent before the first run starts */
    CHECK(ih_critical_speed(m, &d, &r) == IH_OK && r.stopped == 2 && r.runs == 0);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", th_tmp("study_crit"));
    CHECK(system(cmd) == 0);
    speeds got = { 0 };
    d.wall_limit_s = 0, d.outdir = th_tmp("study_crit"), d.on_run = note_speed, d.user = &got;
    CHECK_MSG(ih_critical_speed(m, &d, &r) == IH_OK, "%s", ih_last_error());
    int nfolder = 0;
    DIR *dir = opendir(d.outdir);
    for (struct dirent *e; dir && (e = readdir(dir));) nfolder += e->d_name[0] == 'v';
    if (dir) closedir(dir);
    CHECK_MSG(nfolder == r.runs && r.runs >= 2 && got.n == r.runs, "%d folders, %d runs, %d reported", nfolder, r.runs, got.n);
    for (int i = 0; i < got.n; i++) { /* each run in the folder sweep would name it (2 decimals for 5 km/h / 2) */
        char p[1400];
        snprintf(p, sizeof p, "%s/v%06.2f/summary.json", d.outdir, 3.6 * got.v_mps[i]);
        FILE *f = fopen(p, "r");
        CHECK_MSG(f != NULL && got.dir_ok[i], "%s", p);
        if (f) fclose(f);
    }
    ih_model_free(m);
}

void test_study_critical_hostile(void) {
    ih_model *m = NULL, *ride = NULL;
    CHECK(ih_model_load("scenarios/fishhook.ini", NULL, 0, &m) == IH_OK);
    CHECK(ih_model_load("scenarios/bump.ini", NULL, 0, &ride) == IH_OK);
    ih_critical_def d = ih_critical_default_def(), e;
    ih_critical_result r;
    r.runs = -7;
    CHECK(ih_critical_speed(NULL, &d, &r) == IH_ERR_INPUT && has(ih_last_error(), "model is NULL", ""));
    CHECK(ih_critical_speed(m, NULL, &r) == IH_ERR_INPUT && has(ih_last_error(), "def is NULL", ""));
    CHECK(ih_critical_speed_sized(m, &d, NULL, sizeof r) == IH_ERR_INPUT && has(ih_last_error(), "out is NULL", ""));
    CHECK(ih_critical_speed_sized(m, &d, &r, sizeof r - 8) == IH_ERR_INPUT && has(ih_last_error(), "sizeof *out", "bytes"));
    e = d, e.size = 8;
    CHECK(ih_critical_speed(m, &e, &r) == IH_ERR_INPUT && has(ih_last_error(), "def->size", "bytes"));
    CHECK(ih_critical_speed(ride, &d, &r) == IH_ERR_INPUT && has(ih_last_error(), "ride scenario", "valid: a handling"));
    struct { double lo, hi, step, res, wall; int crit; const char *field; } bad[] = {
        { 20, 10, 0, 0.1, 0, 0, "lo_mps" }, { 10, 10, 0, 0.1, 0, 0, "lo_mps" }, { NAN, 10, 0, 0.1, 0, 0, "lo_mps" },
        { -1, 10, 0, 0.1, 0, 0, "lo_mps" }, { 1, 101, 0, 0.1, 0, 0, "hi_mps" }, { 1, 10, 0, 0, 0, 0, "resolution_mps" },
        { 1, 10, 0, -1, 0, 0, "resolution_mps" }, { 1, 10, 0, NAN, 0, 0, "resolution_mps" },
        { 1, 10, 0, 1e-7, 0, 0, "resolution_mps" }, /* below IH_CRITICAL_MIN_RES_MPS, sweep's 1e-6 km/h */
        { 1, 10, -1, 0.1, 0, 0, "step_mps" }, { 1, 10, 1e-8, 0.1, 0, 0, "step_mps" }, { 1, 10, NAN, 0.1, 0, 0, "step_mps" },
        { 1, 10, 0, 0.1, -1, 0, "wall_limit_s" }, { 1, 10, 0, 0.1, NAN, 0, "wall_limit_s" }, { 1, 10, 0, 0.1, 0, 3, "criterion" },
        { 1, 10, 0, 0.1, 0, -1, "criterion" } };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        e = d;
        e.lo_mps = bad[i].lo, e.hi_mps = bad[i].hi, e.step_mps = bad[i].step, e.resolution_mps = bad[i].res;
        e.wall_limit_s = bad[i].wall, e.criterion = (ih_criterion)bad[i].crit;
        ih_status st = ih_critical_speed(m, &e, &r);
        CHECK_MSG(st == IH_ERR_INPUT && has(ih_last_error(), bad[i].field, "valid"), "case %zu (%s): %d %s", i, bad[i].field, st,
                  ih_last_error());
    }
    e = d, e.outdir = "";
    CHECK(ih_critical_speed(m, &e, &r) == IH_ERR_INPUT && has(ih_last_error(), "outdir", "valid: NULL"));
    ih_run_options o = ih_run_default_options();
    o.size = 4, e = d, e.run_options = &o;
    CHECK(ih_critical_speed(m, &e, &r) == IH_ERR_INPUT && has(ih_last_error(), "run_options->size", "bytes"));
    CHECK(r.runs == -7); /* never written on an error */
    ih_model_free(m);
    ih_model_free(ride);
}

typedef struct crit_job { const ih_model *m; ih_criterion c; ih_critical_result r; ih_status st; } crit_job;

static void *crit_run(void *arg) {
    crit_job *j = arg;
    ih_critical_def d = ih_critical_default_def();
    d.criterion = j->c, d.lo_mps = 30 / 3.6, d.hi_mps = 60 / 3.6, d.resolution_mps = 4 / 3.6;
    j->st = ih_critical_speed(j->m, &d, &j->r);
    return NULL;
}

/* Two searches of one model at once (it is only read) give what they give one after the other
 * (make tsan runs the tests named *reentrant*). */
void test_study_critical_reentrant(void) {
    ih_model *m = NULL;
    CHECK(ih_model_load("scenarios/fishhook.ini", NULL, 0, &m) == IH_OK);
    if (!m) return;
    crit_job serial[2] = { { m, IH_CRITERION_LIFT, { 0 }, 0 }, { m, IH_CRITERION_LIFT_HEIGHT, { 0 }, 0 } }, par[2];
    memcpy(par, serial, sizeof par);
    for (int i = 0; i < 2; i++) crit_run(&serial[i]);
    pthread_t th[2];
    for (int i = 0; i < 2; i++) CHECK(pthread_create(&th[i], NULL, crit_run, &par[i]) == 0);
    for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; i++) {
        CHECK_MSG(serial[i].st == IH_OK && par[i].st == IH_OK && serial[i].r.state == IH_BRACKET_FOUND, "%d %d", serial[i].st, par[i].st);
        const ih_critical_result *a = &serial[i].r, *b = &par[i].r; /* field by field: the struct has padding */
        CHECK(a->state == b->state && a->stopped == b->stopped && a->runs == b->runs && a->runs > 2);
        CHECK(a->critical_mps == b->critical_mps && a->below_mps == b->below_mps && a->above_mps == b->above_mps);
        CHECK(a->amplitude_deg == b->amplitude_deg);
    }
    /* lifted by lift_height_m comes no earlier than unloaded */
    CHECK(serial[1].r.critical_mps >= serial[0].r.below_mps);
    ih_model_free(m);
}

/* ------------------------------------------------------------------ Pareto front and ranks */

/* j dominates i, written as counts of better and worse objectives (a different form from the library's). */
static int ref_dominates(const double *a, const double *b, int nobj, const int *minimise) {
    int better = 0, worse = 0;
    for (int k = 0; k < nobj; k++) {
        double d = minimise[k] ? b[k] - a[k] : a[k] - b[k]; /* > 0: a better */
        better += d > 0;
        worse += d < 0;
    }
    return worse == 0 && better > 0;
}

static void pareto_random_set(int n, int nobj, int with_eligible) {
    double obj[80 * 4];
    int minimise[4], elig[80], front[80];
    for (int k = 0; k < nobj; k++) minimise[k] = urand01() < 0.5;
    for (int i = 0; i < n; i++) {
        elig[i] = !with_eligible || urand01() < 0.7;
        for (int k = 0; k < nobj; k++) obj[i * nobj + k] = floor(6 * urand01()); /* coarse: ties and duplicates */
    }
    CHECK(ih_pareto_front(obj, n, nobj, minimise, with_eligible ? elig : NULL, front) == IH_OK);
    for (int i = 0; i < n; i++) {
        int dominated = 0;
        for (int j = 0; j < n; j++) dominated |= j != i && elig[j] && ref_dominates(obj + j * nobj, obj + i * nobj, nobj, minimise);
        CHECK_MSG(front[i] == (elig[i] && !dominated), "n %d nobj %d row %d: front %d, eligible %d, dominated %d", n, nobj, i,
                  front[i], elig[i], dominated);
    }
}

/* Two objectives, both minimised, distinct values: sorted by the first, a row is on the front iff
 * its second is below every earlier row's (the staircase). */
static void pareto_staircase(int n) {
    double obj[2 * 200];
    int minimise[2] = { 1, 1 }, front[200], idx[200];
    for (int i = 0; i < n; i++) obj[2 * i] = i + 0.5 * urand01(), obj[2 * i + 1] = urand01(), idx[i] = i;
    for (int i = n - 1; i > 0; i--) { /* shuffle the rows */
        int j = (int)(urand01() * (i + 1)), t = idx[i];
        idx[i] = idx[j], idx[j] = t;
    }
    double sh[2 * 200] = { 0 };
    for (int i = 0; i < n; i++) sh[2 * idx[i]] = obj[2 * i], sh[2 * idx[i] + 1] = obj[2 * i + 1];
    CHECK(ih_pareto_front(sh, n, 2, minimise, NULL, front) == IH_OK);
    double best = INFINITY;
    for (int i = 0; i < n; i++) {
        int on = obj[2 * i + 1] < best;
        best = fmin(best, obj[2 * i + 1]);
        CHECK_MSG(front[idx[i]] == on, "row %d (x %g, y %g): front %d, staircase %d", i, obj[2 * i], obj[2 * i + 1], front[idx[i]], on);
    }
}

void test_study_pareto(void) {
    rng_state = 0x9E3779B97F4A7C15ULL;
    for (int t = 0; t < 200; t++) pareto_random_set(1 + (int)(urand01() * 80), 1 + (int)(urand01() * 4), t % 2);
    for (int t = 0; t < 20; t++) pareto_staircase(2 + (int)(urand01() * 198));
    /* a hand-made set: maximise a, minimise b; (3,1) and (1,0) and (4,5) on the front, (2,2) dominated by (3,1),
     * (3,1) twice (equal rows do not dominate each other), (0, 0) dominated by (1, 0), NaN neither way */
    double h[] = { 3, 1, 1, 0, 4, 5, 2, 2, 3, 1, 0, 0, NAN, 0 };
    int mn[2] = { 0, 1 }, f[7], want[7] = { 1, 1, 1, 0, 1, 0, 1 };
    CHECK(ih_pareto_front(h, 7, 2, mn, NULL, f) == IH_OK);
    for (int i = 0; i < 7; i++) CHECK_MSG(f[i] == want[i], "row %d: %d", i, f[i]);
    int el[7] = { 0, 1, 1, 1, 0, 1, 1 }, want_el[7] = { 0, 1, 1, 1, 0, 0, 1 }; /* without (3,1), (2,2) is on it */
    CHECK(ih_pareto_front(h, 7, 2, mn, el, f) == IH_OK);
    for (int i = 0; i < 7; i++) CHECK_MSG(f[i] == want_el[i], "eligible row %d: %d", i, f[i]);
    CHECK(ih_pareto_front(h, 0, 2, mn, NULL, f) == IH_OK);
    CHECK(ih_pareto_front(NULL, 7, 2, mn, NULL, f) == IH_ERR_INPUT && has(ih_last_error(), "objectives is NULL", "valid"));
    CHECK(ih_pareto_front(h, 7, 2, NULL, NULL, f) == IH_ERR_INPUT && has(ih_last_error(), "minimise is NULL", "valid"));
    CHECK(ih_pareto_front(h, 7, 2, mn, NULL, NULL) == IH_ERR_INPUT && has(ih_last_error(), "on_front is NULL", "valid"));
    CHECK(ih_pareto_front(h, -1, 2, mn, NULL, f) == IH_ERR_INPUT && has(ih_last_error(), "n < 0", "n >= 0"));
    CHECK(ih_pareto_front(h, 7, 0, mn, NULL, f) == IH_ERR_INPUT && has(ih_last_error(), "nobj < 1", "nobj >= 1"));
}

void test_study_ranks(void) {
    /* score, pipes: (0.5, 3) (0.2, 4) (0.5, 2) (inf, 1) (NaN, 0) (0.2, 4) -> 1, 5, 2, 0, 3, 4 */
    double k[] = { 0.5, 3, 0.2, 4, 0.5, 2, INFINITY, 1, NAN, 0, 0.2, 4 };
    int order[6], want[6] = { 1, 5, 2, 0, 3, 4 };
    CHECK(ih_rank_order(k, 6, 2, order) == IH_OK);
    for (int i = 0; i < 6; i++) CHECK_MSG(order[i] == want[i], "rank %d: %d", i + 1, order[i]);
    int one[6], want1[6] = { 1, 5, 0, 2, 3, 4 }; /* by score alone: ties by index */
    double s[] = { 0.5, 0.2, 0.5, INFINITY, NAN, 0.2 };
    CHECK(ih_rank_order(s, 6, 1, one) == IH_OK);
    for (int i = 0; i < 6; i++) CHECK_MSG(one[i] == want1[i], "rank %d: %d", i + 1, one[i]);
    /* competition: within a floor of 0.1 the keys tie; a pair is apart by the larger of its two floors
     * (1.05 with 0.1 and 1.12 with none tie); 2.0 is behind five; NaN has none */
    double key[] = { 1.0, 1.05, 2.0, NAN, 1.0, 1.2, 1.12 }, fl[] = { 0.1, 0.1, 0.1, 0.1, 0.1, 0, 0 };
    int rank[7], want_r[7] = { 1, 1, 6, 0, 1, 5, 3 };
    CHECK(ih_competition_rank(key, fl, 7, rank) == IH_OK);
    for (int i = 0; i < 7; i++) CHECK_MSG(rank[i] == want_r[i], "key %d: rank %d", i, rank[i]);
    int want0[7] = { 1, 3, 6, 0, 1, 5, 4 }; /* no floors: 1e-9 of the magnitude only */
    CHECK(ih_competition_rank(key, NULL, 7, rank) == IH_OK);
    for (int i = 0; i < 7; i++) CHECK_MSG(rank[i] == want0[i], "key %d: rank %d without floors", i, rank[i]);
    CHECK(ih_rank_order(NULL, 6, 1, one) == IH_ERR_INPUT && has(ih_last_error(), "keys is NULL", "valid"));
    CHECK(ih_rank_order(s, 6, 0, one) == IH_ERR_INPUT && has(ih_last_error(), "nkey < 1", "valid"));
    CHECK(ih_rank_order(s, -1, 1, one) == IH_ERR_INPUT && has(ih_last_error(), "n < 0", "valid"));
    double badfl[] = { 0.1, -0.1, 0, 0, 0, 0, 0 };
    CHECK(ih_competition_rank(key, badfl, 7, rank) == IH_ERR_INPUT && has(ih_last_error(), "floor_abs[1]", "valid: >= 0"));
    badfl[1] = NAN;
    CHECK(ih_competition_rank(key, badfl, 7, rank) == IH_ERR_INPUT && has(ih_last_error(), "floor_abs[1]", "valid"));
    CHECK(ih_competition_rank(NULL, NULL, 7, rank) == IH_ERR_INPUT && has(ih_last_error(), "key is NULL", "valid"));
}

/* ---------------------------------------------------------------- batch plans (ih_plan) */

/* Two scenarios x three suspensions (two of them files named C1.ini in different folders) x two
 * values: the runs in batch's order with the names written out here by hand, each fingerprint the
 * one of the model the test loads itself from the run's --set list, a shard the every-n-th runs of
 * the whole, ih_plan_run_done true only for a folder this test ran the run into, a variant's name
 * and --sets extended, and the bounds refused with their reason. */
void test_study_plan(void) {
    char c1copy[700], dup_dir[600];
    snprintf(dup_dir, sizeof dup_dir, "%s", th_tmp("plan_dup"));
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dup_dir, dup_dir);
    CHECK(system(cmd) == 0);
    snprintf(c1copy, sizeof c1copy, "%s/C1.ini", dup_dir);
    CHECK(th_copy_edit("models/suspensions/C1.ini", c1copy, NULL, NULL) == 0);
    const char *scen[] = { "scenarios/bump.ini", "scenarios/flat.ini" };
    const char *susp[] = { "models/suspensions/C1.ini", "models/suspensions/U1.ini", c1copy };
    const char *vals[] = { "6000", "7000" }, *sets[] = { "solver.rtol=1e-6" };
    ih_plan_vary vary = { sizeof vary, "body.mass_kg", vals, 2 };
    char out[600];
    snprintf(out, sizeof out, "%s", th_tmp("plan_out"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", out);
    CHECK(system(cmd) == 0);
    ih_plan_def d = ih_plan_default_def();
    d.outdir = out;
    d.scenarios = scen, d.nscenarios = 2;
    d.suspensions = susp, d.nsuspensions = 3;
    d.sets = sets, d.nsets = 1;
    d.vary = &vary, d.nvary = 1;
    CHECK(ih_plan_size(&d) == 12);
    ih_plan *p = NULL;
    CHECK(ih_plan_create(&d, &p) == IH_OK && ih_plan_count(p) == 12);
    if (!p) return;
    const char *s0 = ih_plan_suspension_name(p, 0), *s2 = ih_plan_suspension_name(p, 2);
    CHECK_MSG(s0 && s2 && !strncmp(s0, "C1~", 3) && !strncmp(s2, "C1~", 3) && strlen(s0) == 9 && strcmp(s0, s2) != 0,
              "colliding stems: %s, %s", s0 ? s0 : "-", s2 ? s2 : "-");
    CHECK(!strcmp(ih_plan_suspension_name(p, 1), "U1") && !strcmp(ih_plan_suspension_name(p, -1), "default"));
    CHECK(!strcmp(ih_plan_scenario_name(p, 0), "bump") && !strcmp(ih_plan_scenario_name(p, 1), "flat"));
    for (int i = 0; i < 12; i++) {
        ih_plan_run r;
        CHECK(ih_plan_get(p, i, &r) == IH_OK);
        int sc = i / 6, su = (i / 2) % 3, v = i % 2; /* scenario outer, suspension, the value fastest */
        char name[300], dir[1000];
        snprintf(name, sizeof name, "%s__body.mass_kg=%s", su == 1 ? "U1" : su == 0 ? s0 : s2, vals[v]);
        snprintf(dir, sizeof dir, "%s/%s/%s", out, sc ? "flat" : "bump", name);
        CHECK_MSG(r.scenario == sc && r.suspension == su && r.value[0] == v && !strcmp(r.name, name) && !strcmp(r.dir, dir),
                  "run %d: %d %d %d %s", i, r.scenario, r.suspension, r.value[0], r.dir);
        char abs[PATH_MAX], want[PATH_MAX + 32];
        CHECK(realpath(susp[su], abs) != NULL);
        snprintf(want, sizeof want, "scenario.suspension=%s", abs);
        CHECK(r.nsets == 3 && !strcmp(r.sets[0], sets[0]) && !strcmp(r.sets[1], want) && !strncmp(r.sets[2], "body.mass_kg=", 13));
        ih_model *m = NULL;
        char fp[20] = "";
        if (ih_model_load(scen[sc], r.sets, r.nsets, &m) == IH_OK) snprintf(fp, sizeof fp, "%016llx", ih_model_fingerprint(m));
        ih_model_free(m);
        CHECK_MSG(fp[0] && !strcmp(fp, r.fingerprint) && r.model, "run %d: fingerprint %s, the plan's %s", i, fp, r.fingerprint);
        CHECK(strstr(r.tags, "scenario_file=") == r.tags && strstr(r.tags, ";body.mass_kg="));
        CHECK(!ih_plan_run_done(p, i));
    }
    /* a run committed into its folder is done; the others are not */
    ih_plan_run r0;
    CHECK(ih_plan_get(p, 0, &r0) == IH_OK);
    ih_run_options o = ih_run_default_options();
    o.outdir = r0.dir;
    ih_summary sum;
    CHECK(ih_mkdirs(r0.dir) == 0 && ih_model_run(r0.model, &o, &sum) == IH_OK);
    CHECK(ih_plan_run_done(p, 0) && !ih_plan_run_done(p, 1));
    /* the same folder under another plan's inputs (another --set) is not done */
    const char *sets2[] = { "solver.rtol=1e-7" };
    ih_plan_def d2 = d;
    d2.sets = sets2;
    ih_plan *p2 = NULL;
    CHECK(ih_plan_create(&d2, &p2) == IH_OK && !ih_plan_run_done(p2, 0));
    ih_plan_free(p2);
    /* a shard: every fifth run from the second */
    d2 = d;
    d2.shard_k = 2, d2.shard_n = 5;
    CHECK(ih_plan_create(&d2, &p2) == IH_OK && ih_plan_count(p2) == 3);
    for (int k = 0; p2 && k < 3; k++) {
        ih_plan_run a, b;
        CHECK(ih_plan_get(p2, k, &a) == IH_OK && ih_plan_get(p, 1 + 5 * k, &b) == IH_OK && !strcmp(a.dir, b.dir));
    }
    ih_plan_free(p2);
    /* a variant: more --sets and a name suffix */
    const char *extra[] = { "scenario.speed_kmh=40", "" };
    ih_plan_variant var = { sizeof var, 3, extra, 2, "__v40" };
    CHECK(ih_plan_variants(p, &var, 1, &p2) == IH_OK && ih_plan_count(p2) == 1);
    ih_plan_run a, b;
    if (p2 && ih_plan_get(p2, 0, &a) == IH_OK && ih_plan_get(p, 3, &b) == IH_OK) {
        char want[400];
        snprintf(want, sizeof want, "%s__v40", b.name);
        CHECK(!strcmp(a.name, want) && a.nsets == b.nsets + 1 && !strcmp(a.sets[a.nsets - 1], extra[0]));
        CHECK(a.fingerprint[0] && strcmp(a.fingerprint, b.fingerprint) != 0);
    }
    ih_plan_free(p2);
    ih_plan_free(p);
    /* a value outside the folder-name characters: '_' and a stable suffix; inputs that do not load: no fingerprint */
    const char *odd[] = { "a/b c" };
    ih_plan_vary vo = { sizeof vo, "body.mass_kg", odd, 1 };
    d2 = d;
    d2.vary = &vo, d2.nsuspensions = 0;
    CHECK(ih_plan_create(&d2, &p2) == IH_OK && ih_plan_get(p2, 0, &a) == IH_OK);
    CHECK_MSG(p2 && !strncmp(a.name, "default__body.mass_kg=a_b_c~", 28) && !strchr(a.name, '/') && !a.fingerprint[0] && !a.model,
              "%s", p2 ? a.name : "-");
    ih_plan_free(p2);
    /* bounds: more than IH_PLAN_MAX_RUNS, a name past NAME_MAX, a ';' in a tag, a size mismatch */
    static const char *many[32];
    static char manyv[32][16];
    for (int i = 0; i < 32; i++) { snprintf(manyv[i], sizeof manyv[i], "%d", i); many[i] = manyv[i]; }
    ih_plan_vary big[3] = { { sizeof big[0], "body.mass_kg", many, 32 }, { sizeof big[0], "body.ixx", many, 32 },
                             { sizeof big[0], "body.iyy", many, 32 } };
    d2 = d;
    d2.vary = big, d2.nvary = 3;
    CHECK(ih_plan_size(&d2) > IH_PLAN_MAX_RUNS);
    CHECK(ih_plan_create(&d2, &p2) == IH_ERR_INPUT && !p2 && strstr(ih_last_error(), "8192"));
    static char longv[300];
    memset(longv, '1', sizeof longv - 1);
    const char *lv[] = { longv }, *semi[] = { "1;2" };
    ih_plan_vary vl = { sizeof vl, "body.mass_kg", lv, 1 }, vs = { sizeof vs, "body.mass_kg", semi, 1 };
    d2 = d;
    d2.vary = &vl;
    CHECK(ih_plan_create(&d2, &p2) == IH_ERR_INPUT && strstr(ih_last_error(), "NAME_MAX"));
    d2.vary = &vs;
    CHECK(ih_plan_create(&d2, &p2) == IH_ERR_INPUT && strstr(ih_last_error(), "';'"));
    CHECK(ih_plan_create_sized(&d, sizeof d - 8, &p2) == IH_ERR_INPUT && !p2);
    ih_plan_vary vz = vary;
    vz.size = 8;
    d2 = d;
    d2.vary = &vz;
    CHECK(ih_plan_create(&d2, &p2) == IH_ERR_INPUT && !p2 && strstr(ih_last_error(), "size"));
    d2 = d;
    d2.nscenarios = 0;
    CHECK(ih_plan_create(&d2, &p2) == IH_ERR_INPUT && !p2);
}

/* The batch-execution functions' argument checks (ihsim_study.h, "Batch execution"), each
 * refusal IH_ERR_INPUT with a message naming what was wrong, and one real run through them: a
 * run that cannot load its inputs gets its failure summary, and the table reads it back. */
static ih_plan *small_plan(const char *out, const char *scenario, const char *const *sets, int nsets) {
    const char *scen[] = { scenario };
    ih_plan_def d = ih_plan_default_def();
    d.outdir = out;
    d.scenarios = scen, d.nscenarios = 1;
    d.sets = sets, d.nsets = nsets;
    ih_plan *p = NULL;
    CHECK(ih_plan_create(&d, &p) == IH_OK && ih_plan_count(p) == 1);
    return p;
}

static void batch_run_checks(ih_plan *p) {
    CHECK(ih_batch_run(NULL, 0, NULL, NAN) == IH_ERR_INPUT && strstr(ih_last_error(), "plan is NULL"));
    CHECK(ih_batch_run(p, 1, NULL, NAN) == IH_ERR_INPUT && strstr(ih_last_error(), "out of range"));
    CHECK(ih_batch_run(p, -1, NULL, NAN) == IH_ERR_INPUT);
    ih_run_options o = ih_run_default_options();
    o.size = 8;
    CHECK(ih_batch_run(p, 0, &o, NAN) == IH_ERR_INPUT && strstr(ih_last_error(), "size"));
    CHECK(ih_batch_run_failed(p, 0, NULL, "x", NULL) == IH_ERR_INPUT && ih_batch_run_failed(p, 2, "crash", "x", NULL) == IH_ERR_INPUT);
    ih_batch_table *t = NULL;
    CHECK(ih_batch_table_read(NULL, NULL, &t) == IH_ERR_INPUT && !t && ih_batch_table_read(p, NULL, NULL) == IH_ERR_INPUT);
    CHECK(ih_batch_table_write(NULL, NULL, NULL) == IH_ERR_INPUT && ih_batch_table_csv(NULL, NULL) == IH_ERR_INPUT);
    CHECK(ih_batch_table_count(NULL) == 0 && ih_batch_table_not_ok(NULL) == -1 && !ih_batch_table_status(NULL, 0));
}

static void critical_study_checks(ih_plan *ride, ih_plan *handling) {
    ih_critical_study *s = NULL;
    ih_critical_study_def d = ih_critical_study_default_def();
    CHECK(d.size == sizeof d && d.resolution_kmh == 0.5 && d.criterion == IH_CRITERION_LIFT);
    CHECK(ih_critical_study_create(handling, &d, &s) == IH_ERR_INPUT && !s && strstr(ih_last_error(), "0 <= lo < hi <= 360"));
    d.lo_kmh = 30, d.hi_kmh = 70;
    CHECK(ih_critical_study_create(ride, &d, &s) == IH_ERR_INPUT && !s && strstr(ih_last_error(), "is a ride scenario"));
    d.resolution_kmh = 40; /* not below HI - LO: no bisection */
    CHECK(ih_critical_study_create(handling, &d, &s) == IH_ERR_INPUT && strstr(ih_last_error(), "resolution_kmh 40 (valid:"));
    d.resolution_kmh = 1e-4;
    CHECK(ih_critical_study_create(handling, &d, &s) == IH_ERR_INPUT && strstr(ih_last_error(), "resolution_kmh"));
    d.resolution_kmh = 10, d.criterion = (ih_criterion)7;
    CHECK(ih_critical_study_create(handling, &d, &s) == IH_ERR_INPUT && strstr(ih_last_error(), "criterion 7"));
    d.criterion = IH_CRITERION_LIFT, d.size = 8;
    CHECK(ih_critical_study_create(handling, &d, &s) == IH_ERR_INPUT && strstr(ih_last_error(), "size"));
    d.size = sizeof d;
    CHECK(ih_critical_study_create(NULL, &d, &s) == IH_ERR_INPUT && ih_critical_study_create(handling, NULL, &s) == IH_ERR_INPUT);
    CHECK(ih_critical_study_create(handling, &d, &s) == IH_OK && s);
    CHECK(ih_critical_study_take(s, NULL) == IH_ERR_INPUT && strstr(ih_last_error(), "no round"));
    const ih_plan *round = NULL;
    CHECK(ih_critical_study_next(s, NULL) == IH_ERR_INPUT && ih_critical_study_next(NULL, &round) == IH_ERR_INPUT);
    CHECK(ih_critical_study_next(s, &round) == IH_OK && ih_plan_count(round) == 1);
    ih_plan_run r;
    CHECK(round && ih_plan_get(round, 0, &r) == IH_OK && strstr(r.name, "__scenario.speed_kmh=30.0000"));
    CHECK(ih_critical_study_take(s, NULL) == IH_OK); /* nothing run: the folder is missing, the bisection ends */
    CHECK(ih_critical_study_next(s, &round) == IH_OK && !round && ih_critical_study_not_found(s) == 1);
    char *text = NULL;
    CHECK(ih_critical_study_text(s, 1, &text) == IH_OK && text && strstr(text, ",lift,missing,"));
    ih_free(text);
    CHECK(ih_critical_study_text(s, 0, NULL) == IH_ERR_INPUT && ih_critical_study_not_found(NULL) == -1);
    ih_critical_study_free(s);
    ih_critical_study_free(NULL);
}

void test_study_batch_checks(void) {
    char out[600];
    snprintf(out, sizeof out, "%s", th_fresh_tmp("batch_checks"));
    const char *bad[] = { "body.mass_kg=-1" };
    ih_plan *p = small_plan(out, "scenarios/bump.ini", bad, 1), *h = small_plan(out, "scenarios/fishhook.ini", NULL, 0);
    ih_plan *ride = small_plan(out, "scenarios/bump.ini", NULL, 0);
    if (!p || !h || !ride) { ih_plan_free(p); ih_plan_free(h); ih_plan_free(ride); return; }
    batch_run_checks(p);
    critical_study_checks(ride, h);
    /* the run whose inputs do not load: IH_ERR_INPUT, the failure summary in its folder, a bad_input row */
    CHECK(ih_batch_run(p, 0, NULL, NAN) == IH_ERR_INPUT && strstr(ih_last_error(), "mass_kg"));
    ih_batch_table *t = NULL;
    CHECK(ih_batch_table_read(p, NULL, &t) == IH_OK && ih_batch_table_count(t) == 1 && ih_batch_table_not_ok(t) == 1);
    CHECK(t && !strcmp(ih_batch_table_status(t, 0), "bad_input") && strstr(ih_batch_table_message(t, 0), "mass_kg"));
    CHECK(ih_batch_table_status(t, 1) == NULL && ih_batch_table_message(t, -1) == NULL);
    CHECK(ih_batch_table_write(t, "C9", NULL) == IH_ERR_INPUT && strstr(ih_last_error(), "baseline 'C9' names no run"));
    CHECK(ih_batch_table_write(t, "default", NULL) == IH_OK);
    char path[700];
    snprintf(path, sizeof path, "%s/summary.md", out);
    CHECK(access(path, R_OK) == 0);
    ih_batch_table_free(t);
    ih_batch_table_free(NULL);
    ih_plan_free(p);
    ih_plan_free(h);
    ih_plan_free(ride);
}

/* ih_batch_sis_groups: fishhook x {U1, C1} x 3 speeds makes two pre-runs, each shared by one
 * suspension's three runs (the amplitude search does not depend on the entrance speed's runs but on
 * the vehicle and suspension: docs/MODEL.md), in the order of their first runs; a bump makes none;
 * a third suspension at one speed shares nothing (a group of one makes its own). */
void test_study_sis_groups(void) {
    const char *scen[] = { "scenarios/fishhook.ini", "scenarios/bump.ini" };
    const char *susp[] = { "models/suspensions/U1.ini", "models/suspensions/C1.ini" };
    const char *kmh[] = { "40", "45", "50" };
    ih_plan_vary v = { sizeof v, "scenario.speed_kmh", kmh, 3 };
    ih_plan_def d = ih_plan_default_def();
    d.outdir = th_tmp("sis_groups");
    d.scenarios = scen, d.nscenarios = 2;
    d.suspensions = susp, d.nsuspensions = 2;
    d.vary = &v, d.nvary = 1;
    ih_plan *p = NULL;
    CHECK(ih_plan_create(&d, &p) == IH_OK && ih_plan_count(p) == 12);
    if (!p) return;
    int group[12], lead[12], ng = -1;
    CHECK(ih_batch_sis_groups(NULL, 0, group, lead, &ng) == IH_ERR_INPUT && strstr(ih_last_error(), "plan"));
    CHECK(ih_batch_sis_groups(p, 0, NULL, lead, &ng) == IH_ERR_INPUT && ih_batch_sis_groups(p, 0, group, lead, NULL) == IH_ERR_INPUT);
    CHECK(ih_batch_sis_groups(p, 0, group, lead, &ng) == IH_OK);
    const int want[12] = { 0, 0, 0, 1, 1, 1, -1, -1, -1, -1, -1, -1 }; /* fishhook U1 x 3, C1 x 3, then the bumps */
    int same = ng == 2;
    for (int i = 0; i < 12; i++) same &= group[i] == want[i];
    CHECK_MSG(same && lead[0] == 0 && lead[1] == 3, "%d groups, leads %d %d", ng, lead[0], lead[1]);
    CHECK(ih_batch_sis_groups(p, 0, group, NULL, &ng) == IH_OK && ng == 2); /* lead may be NULL */
    /* resume: U1's first fishhook done (its folder reused), its other two still share one pre-run,
     * led by the second; without resume the done run still counts */
    ih_run_options opt = ih_run_default_options();
    CHECK_MSG(ih_batch_run(p, 0, &opt, 60.0) == IH_OK && ih_plan_run_done(p, 0), "%s", ih_last_error());
    CHECK(ih_batch_sis_groups(p, 1, group, lead, &ng) == IH_OK);
    CHECK_MSG(ng == 2 && group[0] == -1 && group[1] == 0 && group[2] == 0 && group[3] == 1 && lead[0] == 1 && lead[1] == 3,
              "resume: %d groups, group[0] %d, leads %d %d", ng, group[0], lead[0], lead[1]);
    CHECK(ih_batch_sis_groups(p, 0, group, lead, &ng) == IH_OK && ng == 2 && group[0] == 0 && lead[0] == 0);
    ih_plan_free(p);
    /* one speed: every group has one run, nothing is shared */
    v.nvalues = 1;
    CHECK(ih_plan_create(&d, &p) == IH_OK && ih_batch_sis_groups(p, 0, group, lead, &ng) == IH_OK && ng == 0);
    for (int i = 0; p && i < ih_plan_count(p); i++) CHECK(group[i] == -1);
    ih_plan_free(p);
}

/* Write text to dir/name (dirs made). */
static void put_file(const char *dir, const char *name, const char *text) {
    char p[900];
    snprintf(p, sizeof p, "mkdir -p '%s'", dir);
    CHECK(system(p) == 0);
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    CHECK(f != NULL);
    if (f) { fputs(text, f); fclose(f); }
}

/* ih_synth_evaluate_rank on folders written by hand: ride Wk RMS 1.000, 1.005 and 2.000 m/s^2 and a
 * failed run. Competition ranking ("1224") with ties within the metric's 0.01 m/s^2 floor
 * (docs/TABLES.md): 1, 1, 3; the failed run unranked and listed last; the table in order of the
 * mean rank, equal means in the names' natural order (C2 before C10). Bad arguments name themselves. */
void test_study_evaluate_rank(void) {
    char out[600], d[800];
    snprintf(out, sizeof out, "%s", th_fresh_tmp("evaluate_rank"));
    static const struct { const char *run, *json; } r[] = {
        { "C10", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 1.005}\n" },
        { "C2", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 1.0}\n" },
        { "U1", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 2.0}\n" },
        { "U2", "{\"status\": \"solver_failure\", \"model\": \"ride\"}\n" },
    };
    const char *runs[4], *scen[] = { "bump" };
    for (int i = 0; i < 4; i++) {
        snprintf(d, sizeof d, "%s/evaluate/bump/%s", out, r[i].run);
        put_file(d, "summary.json", r[i].json);
        runs[i] = r[i].run;
    }
    CHECK(ih_synth_evaluate_rank(NULL, scen, 1, runs, 4, NULL) == IH_ERR_INPUT && strstr(ih_last_error(), "outdir"));
    CHECK(ih_synth_evaluate_rank(out, scen, 0, runs, 4, NULL) == IH_ERR_INPUT && strstr(ih_last_error(), "1..16"));
    CHECK(ih_synth_evaluate_rank(out, scen, 1, runs, IH_SYNTH_EVAL_MAX_RUNS + 1, NULL) == IH_ERR_INPUT);
    const char *bad[] = { "../x" };
    CHECK(ih_synth_evaluate_rank(out, bad, 1, runs, 4, NULL) == IH_ERR_INPUT && strstr(ih_last_error(), "without '/'"));
    CHECK(ih_synth_evaluate_rank(out, scen, 1, runs, 4, NULL) == IH_OK);
    snprintf(d, sizeof d, "%s/evaluate/ranking.csv", out);
    FILE *f = fopen(d, "r");
    char line[4][512] = { "", "", "", "" }, head[512] = "";
    CHECK(f && fgets(head, sizeof head, f));
    for (int i = 0; f && i < 4; i++) CHECK(fgets(line[i], sizeof line[i], f) != NULL);
    if (f) fclose(f);
    CHECK_MSG(!strncmp(head, "run,wiring,static_score,static_rank,bump_metric,bump_value,bump_rank,mean_rank", 78), "%s", head);
    CHECK_MSG(!strcmp(line[0], "C2,\"\",,,az_wk_rms_mps2,1,1,1\n"), "%s", line[0]);
    CHECK_MSG(!strcmp(line[1], "C10,\"\",,,az_wk_rms_mps2,1.005,1,1\n"), "%s", line[1]);
    CHECK_MSG(!strcmp(line[2], "U1,\"\",,,az_wk_rms_mps2,2,3,3\n"), "%s", line[2]);
    CHECK_MSG(!strcmp(line[3], "U2,\"\",,,,,,\n"), "%s", line[3]);
}

/* ranking.md's cells hold the folders' text (review r3): a run or scenario name with '|' and a
 * failed run's status with '|' and a line break stay in their cell (every row has the header's
 * cells), and ranking.csv's wiring cell doubles a quote of the top file's wiring. */
void test_study_evaluate_rank_text(void) {
    char out[600], d[800];
    snprintf(out, sizeof out, "%s", th_fresh_tmp("evaluate_rank_text"));
    const char *runs[] = { "a|b", "top9", "c" }, *scen[] = { "s|t" };
    snprintf(d, sizeof d, "%s/evaluate/s|t/a|b", out);
    put_file(d, "summary.json", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 1.0}\n");
    snprintf(d, sizeof d, "%s/evaluate/s|t/top9", out);
    put_file(d, "summary.json", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 2.0}\n");
    snprintf(d, sizeof d, "%s/evaluate/s|t/c", out);
    put_file(d, "summary.json", "{\"status\": \"crash|x\\ny\", \"model\": \"ride\"}\n");
    snprintf(d, sizeof d, "%s/top", out);
    put_file(d, "top9.ini", "; top 9\n; wiring BBBB:fl1-rr3|\"q\"\n");
    CHECK(ih_synth_evaluate_rank(out, scen, 1, runs, 3, NULL) == IH_OK);
    snprintf(d, sizeof d, "%s/evaluate/ranking.md", out);
    FILE *f = fopen(d, "r");
    char line[1024];
    int rows = 0, want = -1;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] != '|') continue;
        int cells = 0; /* the unescaped '|' of the line */
        for (char *c = line; *c; c++) cells += *c == '|' && (c == line || c[-1] != '\\');
        if (want < 0) want = cells;
        CHECK_MSG(cells == want, "%d cells, the header's %d: %s", cells, want, line);
        rows++;
    }
    if (f) fclose(f);
    CHECK_MSG(rows == 5, "%d table lines (header, rule, 3 runs)", rows);
    snprintf(d, sizeof d, "%s/evaluate/ranking.csv", out);
    f = fopen(d, "r");
    int quoted = 0;
    while (f && fgets(line, sizeof line, f)) quoted |= strstr(line, "top9,\"BBBB:fl1-rr3|\"\"q\"\"\",") != NULL;
    if (f) fclose(f);
    CHECK_MSG(quoted, "ranking.csv's wiring cell of top9 with its quotes doubled");
}

/* ih_synth_evaluate_rank over two scenarios (review r3): a handling scenario ranks no rollover
 * first, then the later rollover; a run that failed one scenario has the mean of the one it ran;
 * the catalogue's static rank is competition ranking of the scores, lower better (ties share it),
 * a paper name matched whole (C1 is not C10). */
void test_study_evaluate_rank_mean(void) {
    char out[600], d[800];
    snprintf(out, sizeof out, "%s", th_fresh_tmp("evaluate_rank_mean"));
    static const struct { const char *scen, *run, *json; } r[] = {
        { "ride", "top1", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 1.0}\n" },
        { "ride", "C1", "{\"status\": \"ok\", \"model\": \"ride\", \"az_wk_rms_mps2\": 1.5}\n" },
        { "ride", "U2", "{\"status\": \"solver_failure\", \"model\": \"ride\"}\n" },
        { "hand", "top1", "{\"status\": \"ok\", \"model\": \"handling\", \"rollover\": true, \"rollover_time_s\": 2.0, \"ltr_max\": 1.0}\n" },
        { "hand", "C1", "{\"status\": \"ok\", \"model\": \"handling\", \"rollover\": true, \"rollover_time_s\": 3.0, \"ltr_max\": 1.0}\n" },
        { "hand", "U2", "{\"status\": \"ok\", \"model\": \"handling\", \"rollover\": false, \"ltr_max\": 0.5}\n" },
    };
    for (int i = 0; i < 6; i++) {
        snprintf(d, sizeof d, "%s/evaluate/%s/%s", out, r[i].scen, r[i].run);
        put_file(d, "summary.json", r[i].json);
    }
    snprintf(d, sizeof d, "%s/top", out);
    put_file(d, "top1.ini", "; top 1\n; wiring W:b\n");
    put_file(out, "catalogue.csv", "index,wiring,score,paper_name\n1,\"W:a\",0.5,\n2,\"W:b\",0.5,\n3,\"W:c\",0.7,C1\n"
                                   "4,\"W:d\",0.7,\nodd line\n\n5,\"W:e\",0.9,C2/C3\n6,\"W:f\",0.1,C10\n"); /* C10 is not C1 */
    const char *runs[] = { "top1", "C1", "U2" }, *scen[] = { "ride", "hand" };
    CHECK(ih_synth_evaluate_rank(out, scen, 2, runs, 3, NULL) == IH_OK);
    snprintf(d, sizeof d, "%s/evaluate/ranking.csv", out);
    FILE *f = fopen(d, "r");
    char line[4][512] = { "", "", "", "" };
    for (int i = 0; f && i < 4; i++) CHECK(fgets(line[i], sizeof line[i], f) != NULL);
    if (f) fclose(f);
    CHECK_MSG(!strcmp(line[0], "run,wiring,static_score,static_rank,ride_metric,ride_value,ride_rank,hand_metric,hand_value,hand_rank,"
                               "mean_rank\n"), "%s", line[0]);
    CHECK_MSG(!strcmp(line[1], "U2,\"\",,,,,,ltr_max,0.5,1,1\n"), "%s", line[1]);
    CHECK_MSG(!strcmp(line[2], "C1,\"\",0.7,4,az_wk_rms_mps2,1.5,2,rollover_time_s,3,2,2\n"), "%s", line[2]);
    CHECK_MSG(!strcmp(line[3], "top1,\"W:b\",0.5,2,az_wk_rms_mps2,1,1,rollover_time_s,2,3,2\n"), "%s", line[3]);
}

/* The summary.md line of run name (a table row "| name |"), into line; 1 if found. */
static int md_row(const char *path, const char *name, char *line, size_t len) {
    char want[64];
    snprintf(want, sizeof want, "| %s |", name);
    FILE *f = fopen(path, "r");
    int found = 0;
    while (f && !found && fgets(line, (int)len, f)) found = !strncmp(line, want, strlen(want));
    if (f) fclose(f);
    return found;
}

/* A fresh folder th_tmp(name) into out, and the plan of a 0.3 s bump on U1 and C1 in it (NULL, a
 * failed check, when it cannot be made). */
static ih_plan *bump_u1_c1_plan(const char *name, char *out, size_t len) {
    snprintf(out, len, "%s", th_fresh_tmp(name));
    const char *scen[] = { "scenarios/bump.ini" }, *susp[] = { "models/suspensions/U1.ini", "models/suspensions/C1.ini" };
    const char *sets[] = { "scenario.duration_s=0.3" };
    ih_plan_def d = ih_plan_default_def();
    d.outdir = out;
    d.scenarios = scen, d.nscenarios = 1;
    d.suspensions = susp, d.nsuspensions = 2;
    d.sets = sets, d.nsets = 1;
    ih_plan *p = NULL;
    CHECK(ih_plan_create(&d, &p) == IH_OK && ih_plan_count(p) == 2);
    return p;
}

/* summary.md's percentages refer to the baseline named (a suspension's folder name), not to the
 * scenario's first run: the baseline's row carries no comparison and names it in the heading,
 * the other run's cells compare with it ("(=)": within the floor); a baseline run that is not ok
 * is no reference (no comparison on any row) rather than a row of empty numbers. */
void test_study_batch_baseline(void) {
    char out[600], path[700], line[4096];
    ih_plan *p = bump_u1_c1_plan("batch_baseline", out, sizeof out);
    if (!p) return;
    int iu = -1, ic = -1;
    for (int i = 0; i < 2; i++) {
        ih_plan_run r;
        CHECK(ih_plan_get(p, i, &r) == IH_OK && ih_batch_run(p, i, NULL, NAN) == IH_OK);
        if (!strcmp(r.suspension_name, "U1")) iu = i;
        if (!strcmp(r.suspension_name, "C1")) ic = i;
    }
    CHECK(iu == 0 && ic == 1);
    snprintf(path, sizeof path, "%s/summary.md", out);
    ih_batch_table *t = NULL;
    CHECK(ih_batch_table_read(p, NULL, &t) == IH_OK && ih_batch_table_not_ok(t) == 0);
    CHECK(ih_batch_table_write(t, "C1", NULL) == IH_OK);
    ih_batch_table_free(t);
    char *md = th_slurp(path);
    CHECK_MSG(md && strstr(md, "Percentages relative to run C1 ("), "%s", md ? md : "(no summary.md)");
    free(md);
    CHECK_MSG(md_row(path, "C1", line, sizeof line) && !strstr(line, "(=)") && !strstr(line, "%"), "C1: %s", line);
    CHECK_MSG(md_row(path, "U1", line, sizeof line) && strstr(line, "(=)"), "U1: %s", line);
    /* the baseline's run recorded as failed: no row compares with it */
    CHECK(ih_batch_run_failed(p, ic, "crash", "the run crashed with signal 9", NULL) == IH_OK);
    CHECK(ih_batch_table_read(p, NULL, &t) == IH_OK && ih_batch_table_not_ok(t) == 1);
    CHECK(ih_batch_table_write(t, "C1", NULL) == IH_OK);
    ih_batch_table_free(t);
    CHECK_MSG(md_row(path, "U1", line, sizeof line) && !strstr(line, "(=)") && !strstr(line, "%"), "U1: %s", line);
    ih_plan_free(p);
}

/* Run i's summary.json rewritten with from replaced by to, committed as a run's (its MANIFEST
 * then vouches for it: a folder copied in from elsewhere, a merged shard). */
static int forge_summary(const ih_plan *p, int i, const char *from, const char *to) {
    ih_plan_run r;
    char src[700], tmp[720];
    if (ih_plan_get(p, i, &r) != IH_OK) return -1;
    snprintf(src, sizeof src, "%s/summary.json", r.dir);
    snprintf(tmp, sizeof tmp, "%s.forged", src);
    if (th_copy_edit(src, tmp, from, to) != 0) return -1;
    char *text = th_slurp(tmp);
    ih_file_set *set = NULL;
    static const ih_io_hooks none = { sizeof(ih_io_hooks), NULL, NULL, 0 };
    FILE *f = text && ih_file_set_new(r.dir, &none, &set) == IH_OK ? ih_file_set_open(set, "summary.json") : NULL;
    if (f) fputs(text, f);
    free(text);
    remove(tmp);
    return f && ih_file_set_commit(set, NULL) == IH_OK ? 0 : -1;
}

/* The fields of each RFC 4180 record of text into counts (at most max records); the count of
 * records, or -1 when a field starts with a formula character outside quotes-and-apostrophe. */
static int csv_records(const char *text, int *counts, int max) {
    int n = 0, fields = 1, quoted = 0, start = 1;
    for (const char *c = text; *c; c++) {
        if (start && !quoted && strchr("=+@", *c)) return -1;
        start = 0;
        if (quoted) {
            if (*c == '"' && c[1] == '"') c++;
            else if (*c == '"') quoted = 0;
        } else if (*c == '"') quoted = 1;
        else if (*c == ',') fields++, start = 1;
        else if (*c == '\n') {
            if (n < max) counts[n] = fields;
            n++, fields = 1, start = 1;
        }
    }
    return n;
}

/* summary.csv from folders whose committed summary.json holds hostile text (a status, a metric
 * name, an inputs fingerprint with commas, quotes, line breaks and a leading '='): every cell
 * quoted as RFC 4180 and formula-neutralised, so the table keeps one record per run, each of the
 * header's width (the status, fingerprint and metric names were written raw: a forged folder
 * could add rows and shift columns). critical.csv's status likewise. */
void test_study_batch_hostile_summary(void) {
    char out[600];
    ih_plan *p = bump_u1_c1_plan("batch_hostile_summary", out, sizeof out);
    if (!p) return;
    for (int i = 0; i < 2; i++) CHECK(ih_batch_run(p, i, NULL, NAN) == IH_OK);
    ih_plan_run r1;
    CHECK(ih_plan_get(p, 1, &r1) == IH_OK);
    char fp[64], bad_fp[96];
    snprintf(fp, sizeof fp, "\"inputs_fingerprint\": \"%s\"", r1.fingerprint);
    snprintf(bad_fp, sizeof bad_fp, "\"inputs_fingerprint\": \"=1+1,\\\"x\\n|y\"");
    CHECK(forge_summary(p, 0, "\"status\": \"ok\"", "\"status\": \"ok\\n=cmd|x,y\\\"\", \"a,b\\n=c\": 1") == 0);
    CHECK(forge_summary(p, 1, fp, bad_fp) == 0);
    ih_batch_table *t = NULL;
    char *text = NULL;
    CHECK(ih_batch_table_read(p, NULL, &t) == IH_OK && ih_batch_table_csv(t, &text) == IH_OK);
    int counts[8] = { 0 }, n = text ? csv_records(text, counts, 8) : -2;
    CHECK_MSG(n == 3 && counts[1] == counts[0] && counts[2] == counts[0], "%d records (%d %d %d fields): %s", n, counts[0], counts[1],
              counts[2], text ? text : "");
    CHECK(t && !strcmp(ih_batch_table_status(t, 1), "stale"));
    ih_free(text);
    ih_batch_table_free(t);
    ih_plan_free(p);
    /* a critical-speed round's run whose folder says a hostile status: the bisection ends with it, quoted */
    const char *fh[] = { "scenarios/fishhook.ini" }, *u1[] = { "models/suspensions/U1.ini" };
    ih_plan_def d = ih_plan_default_def();
    d.outdir = out;
    d.scenarios = fh, d.nscenarios = 1;
    d.suspensions = u1, d.nsuspensions = 1;
    p = NULL;
    CHECK(ih_plan_create(&d, &p) == IH_OK);
    ih_critical_study_def cd = ih_critical_study_default_def();
    cd.lo_kmh = 40, cd.hi_kmh = 80, cd.resolution_kmh = 10;
    ih_critical_study *s = NULL;
    const ih_plan *round = NULL;
    CHECK(p && ih_critical_study_create(p, &cd, &s) == IH_OK && ih_critical_study_next(s, &round) == IH_OK && round);
    if (!round) { ih_critical_study_free(s); ih_plan_free(p); return; }
    CHECK(ih_batch_run(round, 0, NULL, NAN) == IH_OK);
    CHECK(forge_summary(round, 0, "\"status\": \"ok\"", "\"status\": \"=cmd,x\\n\\\"\"") == 0);
    CHECK(ih_critical_study_take(s, NULL) == IH_OK && ih_critical_study_not_found(s) == 1);
    text = NULL;
    CHECK(ih_critical_study_text(s, 1, &text) == IH_OK);
    n = text ? csv_records(text, counts, 8) : -2;
    CHECK_MSG(n == 2 && counts[1] == counts[0], "critical.csv: %d records (%d %d fields): %s", n, counts[0], counts[1], text ? text : "");
    ih_free(text);
    ih_critical_study_free(s);
    ih_plan_free(p);
}

/* critical.md's differences refer to the --baseline the CLI accepts, a suspension's folder name,
 * also when --vary gives its runs longer names (C1__body.mass_kg=6000): its first run, not
 * silently the scenario's first run; a run's full name still selects that run. */
void test_study_critical_baseline_vary(void) {
    char out[600], path[700];
    snprintf(out, sizeof out, "%s", th_tmp("critical_baseline_vary"));
    const char *scen[] = { "scenarios/fishhook.ini" }, *susp[] = { "models/suspensions/U1.ini", "models/suspensions/C1.ini" };
    const char *vals[] = { "6000", "7000" };
    ih_plan_vary v = { sizeof v, "body.mass_kg", vals, 2 };
    ih_plan_def d = ih_plan_default_def();
    d.outdir = out;
    d.scenarios = scen, d.nscenarios = 1;
    d.suspensions = susp, d.nsuspensions = 2;
    d.vary = &v, d.nvary = 1;
    ih_plan *p = NULL;
    CHECK(ih_plan_create(&d, &p) == IH_OK && ih_plan_count(p) == 4);
    CHECK(ih_mkdirs(out) == IH_OK);
    if (!p) return;
    static const char *const cases[][2] = { { "C1", "run C1__body.mass_kg=6000;" }, { "C1__body.mass_kg=7000", "run C1__body.mass_kg=7000;" },
                                            { "U1", "run U1__body.mass_kg=6000;" } };
    for (int c = 0; c < 3; c++) {
        ih_critical_study_def cd = ih_critical_study_default_def();
        cd.lo_kmh = 40, cd.hi_kmh = 80, cd.resolution_kmh = 10, cd.baseline = cases[c][0];
        ih_critical_study *s = NULL;
        CHECK(ih_critical_study_create(p, &cd, &s) == IH_OK && ih_critical_study_write(s, NULL) == IH_OK);
        snprintf(path, sizeof path, "%s/critical.md", out);
        char *md = th_slurp(path);
        CHECK_MSG(md && strstr(md, cases[c][1]), "baseline %s: %s", cases[c][0], md ? md : "(no critical.md)");
        free(md);
        ih_critical_study_free(s);
    }
    ih_plan_free(p);
}

/* A plan whose runs would share a folder is refused, naming the cause: a --vary value given twice
 * (the two runs wrote one folder: one failed as "in use" or, one after the other, overwrote the
 * other, the exit status depending on -j), a file listed twice under two spellings; distinct
 * files of one stem still get folders of their own. */
void test_study_plan_shared_folder(void) {
    const char *scen[] = { "scenarios/bump.ini" }, *two[] = { "scenarios/bump.ini", "scenarios/../scenarios/bump.ini" };
    const char *susp[] = { "models/suspensions/C1.ini", "models/suspensions/../suspensions/C1.ini" };
    const char *vals[] = { "6000", "7000", "6000" };
    ih_plan_vary v = { sizeof v, "body.mass_kg", vals, 3 };
    ih_plan_def d = ih_plan_default_def();
    d.outdir = th_tmp("plan_shared_folder");
    d.scenarios = scen, d.nscenarios = 1;
    d.vary = &v, d.nvary = 1;
    ih_plan *p = (ih_plan *)1;
    CHECK_MSG(ih_plan_create(&d, &p) == IH_ERR_INPUT && !p && strstr(ih_last_error(), "vary body.mass_kg: the value '6000' is given twice"),
              "%s", ih_last_error());
    d.nvary = 0;
    d.suspensions = susp, d.nsuspensions = 2;
    CHECK_MSG(ih_plan_create(&d, &p) == IH_ERR_INPUT && strstr(ih_last_error(), "suspensions 1 and 2 are one file"), "%s", ih_last_error());
    d.nsuspensions = 0;
    d.scenarios = two, d.nscenarios = 2;
    CHECK_MSG(ih_plan_create(&d, &p) == IH_ERR_INPUT && strstr(ih_last_error(), "scenarios 1 and 2 are one file"), "%s", ih_last_error());
    /* C1 of two folders: two names, two folders */
    const char *c1s[] = { "models/suspensions/C1.ini", "models/suspensions/realistic/C1.ini" };
    d.scenarios = scen, d.nscenarios = 1;
    d.suspensions = c1s, d.nsuspensions = 2;
    CHECK_MSG(ih_plan_create(&d, &p) == IH_OK && ih_plan_count(p) == 2, "%s", ih_last_error());
    ih_plan_free(p);
    char err[2048];
    snprintf(err, sizeof err, "batch --scenarios scenarios/bump.ini --vary body.mass_kg=6000,6000 -o %s", th_tmp("plan_shared_folder_cli"));
    CHECK_MSG(th_run(err, err, sizeof err) == 2 && strstr(err, "the value '6000' is given twice"), "%s", err);
}

/* A run without a summary is "io_error" exactly when its worker's exit status says it could not
 * write its folder (3), else "missing" (a mutant reading another status survived every test). */
void test_study_batch_table_io_error(void) {
    char out[600];
    snprintf(out, sizeof out, "%s", th_fresh_tmp("batch_table_io_error"));
    ih_plan *p = small_plan(out, "scenarios/bump.ini", NULL, 0);
    if (!p) return;
    static const int codes[] = { 0, 1, 2, 3, 130 };
    for (int i = 0; i < 5; i++) {
        ih_batch_table *t = NULL;
        CHECK(ih_batch_table_read(p, &codes[i], &t) == IH_OK && ih_batch_table_not_ok(t) == 1);
        const char *st = t ? ih_batch_table_status(t, 0) : "";
        CHECK_MSG(!strcmp(st, codes[i] == 3 ? "io_error" : "missing"), "exit %d: %s", codes[i], st);
        CHECK(codes[i] != 3 || strstr(ih_batch_table_message(t, 0), "could not write its folder"));
        ih_batch_table_free(t);
    }
    ih_plan_free(p);
}
