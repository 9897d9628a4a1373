/* `ihsim sweep`: the lowest entrance speed of a scenario (the fishhook) that lifts both wheels of
 * one side. Invariants: the fishhook amplitude is found once (the SIS at 50 mph does not depend on
 * the entrance speed) and then fixed for every run; the speed grid is scanned upwards and the first
 * bracket is refined by bisection to the requested resolution, the points decided by the library's
 * ih_bracket (ihsim_study.h; this file runs and prints them); every run keeps its own folder;
 * the number of runs is bounded before the first starts (at most SWEEP_MAX_RUNS on the grid, a
 * step and a resolution of at least 1e-9 of the range and SWEEP_MIN_KMH, so the bisection ends
 * within 30 halvings); the grid is walked by an integer index (v = min(MIN + i STEP, MAX), exactly
 * the runs counted); run folders are named with enough decimals (w->dec) that two speeds never share one,
 * the speed is passed to the run unrounded (%.17g) and written to sweep.csv with 12 digits (steps
 * are at least 1e-6 km/h, speeds at most 360: 9 digits tell them apart);
 * one sweep at a time writes OUTDIR (its lock), sweep.csv committed with OUTDIR/MANIFEST. */
#define _XOPEN_SOURCE 700 /* nftw */
#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"
#include "commands.h"
#include "pool.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

#define MAX_SETS 64
#define SWEEP_MAX_RUNS 10000
#define SWEEP_MIN_REL 1e-9
#define SWEEP_MIN_KMH 1e-6 /* the finest step and resolution: folder names need at most 8 decimals */

#define SWEEP_MAX_JOBS 256

/* One point's run as the worker hands it back (pool.h's shared slot). */
typedef struct sweep_point {
    int filled;                 /* 0: the worker ended without a result (killed, crashed) */
    ih_status st;
    ih_summary m;
    char err[1024];
} sweep_point;

typedef struct sweep {
    const char *scenario, *outdir;
    const char *sets[MAX_SETS + 4];
    int nset, use_height, dec, jobs; /* dec: the decimals of the run folders' names */
    double lo, hi, step, tol;
    char amp[64];
    FILE *csv;
    double pts[SWEEP_MAX_JOBS];      /* the round's speeds (pts[0] the search's next point) */
    sweep_point res[SWEEP_MAX_JOBS]; /* their runs */
    char **ahead;                    /* folders run ahead of the search (allocated), removed unless it took them */
    int *taken, nahead, cap;
} sweep;

/* The folder of the run at v (km/h): 0, or -1 after a message. */
static int point_dir(const sweep *w, double v, char *dir, size_t len) {
    char name[32];
    snprintf(name, sizeof name, "v%0*.*f", w->dec + 4, w->dec, v);
    if (ih_path_join(dir, len, w->outdir, name) != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return -1; }
    return 0;
}

/* The worker of the round's point i: the run at its speed (unrounded), with the amplitude known
 * when the round started, into its folder; the summary and status into the shared slot. */
static int run_point(void *ctx, long i, void *result) {
    sweep *w = ctx;
    sweep_point *r = result;
    char speed[64], dir[PATH_MAX];
    double v = w->pts[i];
    snprintf(speed, sizeof speed, "scenario.speed_kmh=%.17g", v);
    if (point_dir(w, v, dir, sizeof dir) != 0) return 1;
    int n = w->nset;
    w->sets[n++] = speed;
    if (w->amp[0]) w->sets[n++] = w->amp;
    ih_run_def d = cli_run_def(); /* ih_run_scenario with the CLI's temp-file hook and fsync */
    d.scenario_path = w->scenario;
    d.overrides = w->sets;
    d.noverride = n;
    d.outdir = dir;
    r->st = ih_run(&d, &r->m);
    snprintf(r->err, sizeof r->err, "%s", ih_last_error());
    r->filled = 1;
    return 0;
}

static void point_done(void *ctx, long i, int status, const void *result, int stopping) {
    (void)status, (void)stopping;
    sweep *w = ctx;
    w->res[i] = *(const sweep_point *)result;
}

/* The run at v the search asked for (the round's point k): 1 if it meets the criterion, 0 if
 * not, -1 on failure (after the message); its sweep.csv line and stderr line as it is taken. */
static int take(sweep *w, int k) {
    const sweep_point *r = &w->res[k];
    double v = w->pts[k];
    if (!r->filled) { fprintf(stderr, "ihsim: the run at %.*f km/h ended without a result (killed or crashed)\n", w->dec, v); return -1; }
    if (r->st != IH_OK && r->st != IH_ERR_SOLVER) {
        fprintf(stderr, "ihsim: %s\n", r->err);
        return -1;
    }
    const ih_summary *m = &r->m;
    if (!w->amp[0] && !isnan(m->fishhook_amplitude_deg))
        snprintf(w->amp, sizeof w->amp, "steer.amplitude_deg=%.6f", m->fishhook_amplitude_deg);
    int lift = w->use_height ? m->two_wheel_lift_height : m->two_wheel_lift;
    fprintf(w->csv, "%.12g,%d,%d,%.6g,%.6g,%.6g,%d,%s\n", v, m->two_wheel_lift, m->two_wheel_lift_height, m->ltr_max,
            m->roll_max_deg, m->ay_max_mps2, m->rollover, r->st == IH_OK ? "ok" : "solver_failure");
    fprintf(stderr, "  %7.*f km/h: %s (LTR max %.3f, roll max %.2f deg)\n", w->dec, v, lift ? "two-wheel lift" : "no lift",
            m->ltr_max, m->roll_max_deg);
    return lift;
}

/* The round's speeds: the search's next point, then (up to -j) the points it would ask for after
 * each outcome, breadth first over copies of the search (ih_bracket is the caller's value), the
 * scan's "not met" first; a point ahead whose folder exists already is left to the search itself
 * (running it ahead could replace another sweep's run the search never takes). The count. */
static int choose(sweep *w, const ih_bracket *b, int max) {
    enum { QCAP = 4 * SWEEP_MAX_JOBS + 4 };
    static ih_bracket q[QCAP];
    int head = 0, tail = 0, n = 0;
    q[tail++] = *b;
    while (head < tail && n < max) {
        ih_bracket c = q[head++];
        double v;
        char dir[PATH_MAX];
        if (!ih_bracket_next(&c, &v)) continue;
        int dup = 0;
        for (int k = 0; k < n; k++) dup |= !memcmp(&w->pts[k], &v, sizeof v);
        if (!dup && (n == 0 || (point_dir(w, v, dir, sizeof dir) == 0 && access(dir, F_OK) != 0))) w->pts[n++] = v;
        for (int met = 0; met < 2 && tail < QCAP; met++) {
            q[tail] = c;
            ih_bracket_report(&q[tail++], v, met);
        }
    }
    return n;
}

/* Note the folders of the round's points run ahead (1..n-1), and the one the search took. */
static int note_ahead(sweep *w, int n) {
    for (int k = 1; k < n; k++) {
        char dir[PATH_MAX];
        if (w->nahead == w->cap) {
            int cap = w->cap ? 2 * w->cap : 64;
            char **a = realloc(w->ahead, (size_t)cap * sizeof *a);
            if (a) w->ahead = a;
            int *t = a ? realloc(w->taken, (size_t)cap * sizeof *t) : NULL;
            if (t) w->taken = t;
            if (!a || !t) return cli_error("sweep", "out of memory");
            w->cap = cap;
        }
        if (point_dir(w, w->pts[k], dir, sizeof dir) != 0 || !(w->ahead[w->nahead] = strdup(dir))) return -1;
        w->taken[w->nahead++] = 0;
    }
    return 0;
}

static void mark_taken(sweep *w, double v) {
    char dir[PATH_MAX];
    if (point_dir(w, v, dir, sizeof dir) != 0) return;
    for (int i = 0; i < w->nahead; i++) w->taken[i] |= !strcmp(w->ahead[i], dir);
}

static int rm_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st, (void)flag, (void)ftw;
    return remove(path);
}

/* The folders run ahead that the search did not take: removed (this sweep made them), so any -j
 * leaves the folders -j 1 leaves. */
static void drop_ahead(sweep *w) {
    for (int i = 0; i < w->nahead; i++) {
        if (!w->taken[i]) nftw(w->ahead[i], rm_entry, 16, FTW_DEPTH | FTW_PHYS);
        free(w->ahead[i]);
    }
    free(w->ahead);
    free(w->taken);
}

/* The search to its end, a round of up to -j points at a time on the pool (the first alone: its
 * fishhook amplitude is every later run's; -j 1 in this process, as sweep always ran); 0, 2 after
 * a failed run's message, 3 when fork failed (nothing written), 130 interrupted. */
static int search(sweep *w, ih_bracket *b) {
    for (int first = 1; b->state == IH_BRACKET_RUNNING; first = 0) {
        int n = choose(w, b, first ? 1 : w->jobs);
        if (note_ahead(w, n) != 0) return 2;
        const cli_pool p = { w->jobs, n, w, NULL, run_point, point_done, sizeof(sweep_point), NULL, NULL, 0, 1 };
        memset(w->res, 0, sizeof w->res[0] * (size_t)n);
        int rc = cli_pool_run(&p);
        if (rc == CLI_POOL_FORK) { fprintf(stderr, "ihsim sweep: the search could not go on (no worker started): sweep.csv not written; rerun\n"); return 3; }
        if (rc != CLI_POOL_OK) return 130; /* interrupted (sweep has no wall-clock limit) */
        char amp[64];
        snprintf(amp, sizeof amp, "%s", w->amp);
        for (double v; ih_bracket_next(b, &v) && !strcmp(amp, w->amp);) { /* a new amplitude: the rest ran without it */
            int k = 0;
            while (k < n && memcmp(&w->pts[k], &v, sizeof v)) k++;
            if (k == n) break; /* not run ahead: the next round's first */
            mark_taken(w, v);
            int r = take(w, k);
            if (r < 0) return 2;
            ih_bracket_report(b, v, r);
        }
    }
    return 0;
}

static const char usage_sweep[] =
    "usage: ihsim sweep SCENARIO [--speed MIN:MAX:STEP] [--criterion load|height] [--resolution KMH]\n"
    "                   [--set section.key=value]... [-j N] [-o OUTDIR]\n"
    "  The lowest entrance speed (km/h) of a handling scenario (e.g. the fishhook) that lifts both wheels\n"
    "  of one side: a scan from MIN upwards (default 30:100:5), then bisection to --resolution (0.5).\n"
    "  --criterion load     both tyres of a side unloaded (default); height: lifted by lift_height_m\n"
    "  -o, --out OUTDIR     one run folder per speed and sweep.csv (default out/sweep)\n"
    "  -j N                 runs at a time (default 1): the points the search would ask for next are run\n"
    "                       ahead of its answers; the same runs, folders and sweep.csv as -j 1\n"
    "  -h, --help           this text\n"
    "  Bounds: at most 10000 runs on the grid; STEP and --resolution at least 1e-9 of MAX - MIN and 1e-6 km/h.\n"
    "exit: 0 ok, 2 bad input (also a ride scenario), 3 I/O error (also OUTDIR in use by another ihsim, or no\n"
    "      worker could be started), 130 interrupted\n";

enum { OPT_SPEED = 1000, OPT_RESOLUTION, OPT_CRITERION, OPT_SET };

static int on_opt(void *user, int c, const char *arg) {
    sweep *w = user;
    long j;
    if (c == 'o') w->outdir = arg;
    else if (c == 'j') {
        if (cli_int("sweep", "-j", arg, 1, SWEEP_MAX_JOBS, &j) != 0) return -1;
        w->jobs = (int)j;
    }
    else if (c == OPT_SPEED) {
        char buf[128];
        snprintf(buf, sizeof buf, "%s", arg);
        char *a1 = strtok(buf, ":"), *a2 = strtok(NULL, ":"), *a3 = strtok(NULL, ":");
        if (strlen(arg) >= sizeof buf || strpbrk(arg, " \t\n\r\v\f") || !a3 || strtok(NULL, ":") || ih_parse_double(a1, &w->lo) || ih_parse_double(a2, &w->hi) ||
            ih_parse_double(a3, &w->step) || !(w->hi > w->lo) || !(w->step > 0) || w->lo < 0 || w->hi > 360)
            return cli_error("sweep", "--speed '%.40s': MIN:MAX:STEP in km/h (valid: 0 <= MIN < MAX <= 360, STEP > 0)", arg);
    } else if (c == OPT_RESOLUTION) {
        if (ih_parse_double(arg, &w->tol) || !(w->tol > 0) || !isfinite(w->tol))
            return cli_error("sweep", "--resolution '%.40s': a speed in km/h (valid: a finite number > 0)", arg);
    } else if (c == OPT_CRITERION) {
        if (strcmp(arg, "load") && strcmp(arg, "height")) { char eb[IH_ECHO_LEN]; return cli_error("sweep", "--criterion '%s' (valid: load, height)", ih_echo(arg, eb, sizeof eb)); }
        w->use_height = !strcmp(arg, "height");
    } else if (c == OPT_SET) {
        if (w->nset == MAX_SETS) return cli_error("sweep", "at most %d --set options", MAX_SETS);
        w->sets[w->nset++] = arg;
    }
    return 0;
}

/* The runs of the grid: MIN + i STEP for 0 <= i < grid, none beyond MAX (a quotient a rounding
 * below an integer counts that integer; ih_bracket's scan is the same). */
static double sweep_grid(const sweep *w) { return floor((w->hi - w->lo) / w->step + 1e-9) + 1; }

/* Decimals of the run folders' names: 10^-dec below the closest two speeds can be (gap), so that
 * their names differ; at least 2, at most 8 (gap >= SWEEP_MIN_KMH / 2). */
static int name_decimals(double gap) {
    int d = 2;
    while (d < 8 && pow(10, -d) >= gap) d++;
    return d;
}

/* 0, 1 (help shown) or -1; a ride scenario is refused (it has no entrance speed to find). */
static int parse(sweep *w, int argc, char **argv) {
    static const struct option lo[] = { { "out", required_argument, NULL, 'o' }, { "jobs", required_argument, NULL, 'j' }, { "speed", required_argument, NULL, OPT_SPEED },
                                         { "resolution", required_argument, NULL, OPT_RESOLUTION },
                                         { "criterion", required_argument, NULL, OPT_CRITERION },
                                         { "set", required_argument, NULL, OPT_SET }, { NULL, 0, NULL, 0 } };
    const cli_parse p = { "sweep", usage_sweep, "o:j:", lo, 1, 1, NULL, 0 };
    memset(w, 0, sizeof *w);
    w->jobs = 1;
    w->outdir = "out/sweep";
    w->lo = 30; w->hi = 100; w->step = 5; w->tol = 0.5;
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, w, pos, &npos);
    if (rc != 0) return rc;
    w->scenario = pos[0];
    double range = w->hi - w->lo, grid = sweep_grid(w);
    if (w->step < SWEEP_MIN_REL * range || w->step < SWEEP_MIN_KMH || grid > SWEEP_MAX_RUNS)
        return cli_error("sweep", "--speed %g:%g:%g gives %.0f runs (valid: STEP at least %g of the range and %g km/h, at most %d runs)",
                         w->lo, w->hi, w->step, grid, SWEEP_MIN_REL, SWEEP_MIN_KMH, SWEEP_MAX_RUNS);
    if (w->tol < SWEEP_MIN_REL * range || w->tol < SWEEP_MIN_KMH)
        return cli_error("sweep", "--resolution %g km/h (valid: at least %g of the --speed range, %g km/h, and %g km/h)", w->tol,
                         SWEEP_MIN_REL, SWEEP_MIN_REL * range, SWEEP_MIN_KMH);
    w->dec = name_decimals(fmin(w->step, 0.5 * w->tol));
    ih_model *m = NULL;
    if (ih_model_load(w->scenario, w->sets, w->nset, &m) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return -1; }
    int ride = ih_model_scenario(m)->model != IH_MODEL_HANDLING;
    ih_model_free(m);
    if (ride)
        return cli_error("sweep", "%s is a ride scenario: sweep looks for the entrance speed of a handling manoeuvre "
                         "that lifts two wheels (use ihsim batch --vary scenario.speed_kmh=... for ride speeds)", w->scenario);
    return 0;
}

int cmd_sweep(int argc, char **argv) {
    static sweep w; /* large (the round's summaries) */
    int rc = parse(&w, argc, argv);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    ih_file_set *set = NULL;
    if (ih_file_set_new(w.outdir, &cli_io, &set) != IH_OK || ih_dir_lock(w.outdir) < 0 || !(w.csv = ih_file_set_open(set, "sweep.csv"))) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        ih_file_set_abort(set); /* NULL-safe: what ih_file_set_new made */
        return 3;
    }
    fprintf(w.csv, "speed_kmh,two_wheel_lift,two_wheel_lift_height,ltr_max,roll_max_deg,ay_max_mps2,rollover,status\n");
    fprintf(stderr, "sweep %s (%s criterion):\n", w.scenario, w.use_height ? "height" : "load");
    ih_bracket b; /* the scan and bisection (ihsim_study.h); parse checked its bounds */
    if (ih_bracket_init(&b, w.lo, w.hi, w.step, w.tol) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); ih_file_set_abort(set); return 2; }
    rc = search(&w, &b);
    drop_ahead(&w);
    if (rc != 0) { ih_file_set_abort(set); return rc; }
    double below = b.below, above = b.above;
    if (ih_file_set_commit(set, NULL) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    if (isnan(above)) printf("%s: no two-wheel lift up to %.*f km/h\n", w.scenario, w.dec, w.hi);
    else if (isnan(below)) printf("%s: two-wheel lift already at %.*f km/h (lower --speed MIN)\n", w.scenario, w.dec, above);
    else printf("%s: critical speed %.*f km/h (no lift at %.*f km/h), runs in %s/\n", w.scenario, w.dec, above, w.dec, below, w.outdir);
    return 0;
}
