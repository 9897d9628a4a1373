/* `ihsim sweep`: the lowest entrance speed of a scenario (the fishhook) that lifts both wheels of
 * one side: argument parsing, the worker pool and printing over the library's ih_sweep
 * (ihsim_study.h: the points of each round, their folders, the search's order, sweep.csv).
 * Invariants: the options are checked here in the CLI's wording, from the library's bounds (at most
 * IH_BRACKET_MAX_GRID on the grid, a step and a resolution of at least IH_BRACKET_MIN_REL of the
 * range and IH_SWEEP_MIN_KMH); a ride scenario is refused by ih_sweep_create; each round's points run on the pool (-j 1 in this
 * process), each worker hands its run back through its shared slot, and the round is taken in the
 * search's order in the parent; one sweep at a time writes OUTDIR (the library holds its lock). */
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

typedef struct sweep {
    const char *scenario, *outdir;
    const char *sets[MAX_SETS];
    int nset, use_height, jobs;
    double lo, hi, step, tol;
    ih_sweep *s;               /* the search, its folders and sweep.csv (ihsim_study.h) */
    int dec;                   /* the folder names' decimals */
} sweep;

/* The worker of the round's point i (ih_sweep_run) into its shared slot, the slot's size last: a
 * worker that ended before it left a slot of size 0 (no result). */
static int run_point(void *ctx, long i, void *result) {
    const sweep *w = ctx;
    ih_sweep_point p, *slot = result;
    if (ih_sweep_run(w->s, (int)i, &p) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 1; }
    size_t size = p.size;
    p.size = 0;
    *slot = p;
    slot->size = size;
    return 0;
}

static void point_done(void *ctx, long i, int status, const void *result, int stopping) {
    (void)status, (void)stopping;
    const sweep *w = ctx;
    const ih_sweep_point *p = result;
    ih_sweep_report(w->s, (int)i, p->size ? p : NULL);
}

/* A point the search took: its stderr line. */
static void on_take(void *user, const ih_sweep_point *p, int lift) {
    const sweep *w = user;
    fprintf(stderr, "  %7.*f km/h: %s (LTR max %.3f, roll max %.2f deg)\n", w->dec, p->speed_kmh, lift ? "two-wheel lift" : "no lift",
            p->summary.ltr_max, p->summary.roll_max_deg);
}

/* The search to its end, a round of up to -j points at a time on the pool (ih_sweep_round: the
 * first alone; -j 1 in this process, as sweep always ran); 0, 2 after a failed run's message, 3 when
 * fork failed (nothing written), 130 interrupted. */
static int search(sweep *w) {
    for (int n; (n = ih_sweep_round(w->s)) > 0;) {
        const cli_pool p = { w->jobs, n, w, NULL, run_point, point_done, sizeof(ih_sweep_point), NULL, NULL, 0, 1 };
        int rc = cli_pool_run(&p);
        if (rc == CLI_POOL_FORK) { fprintf(stderr, "ihsim sweep: the search could not go on (no worker started): sweep.csv not written; rerun\n"); return 3; }
        if (rc != CLI_POOL_OK) return 130; /* interrupted (sweep has no wall-clock limit) */
        if (ih_sweep_take(w->s, on_take, w) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 2; }
    }
    ih_sweep_result r;
    ih_sweep_result_get(w->s, &r);
    if (r.state == IH_BRACKET_RUNNING) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 2; } /* out of memory */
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
        if (cli_int("sweep", "-j", arg, 1, IH_SWEEP_MAX_JOBS, &j) != 0) return -1;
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

/* 0, 1 (help shown) or -1. */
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
    if (w->step < IH_BRACKET_MIN_REL * range || w->step < IH_SWEEP_MIN_KMH || grid > IH_BRACKET_MAX_GRID)
        return cli_error("sweep", "--speed %g:%g:%g gives %.0f runs (valid: STEP at least %g of the range and %g km/h, at most %d runs)",
                         w->lo, w->hi, w->step, grid, IH_BRACKET_MIN_REL, IH_SWEEP_MIN_KMH, IH_BRACKET_MAX_GRID);
    if (w->tol < IH_BRACKET_MIN_REL * range || w->tol < IH_SWEEP_MIN_KMH)
        return cli_error("sweep", "--resolution %g km/h (valid: at least %g of the --speed range, %g km/h, and %g km/h)", w->tol,
                         IH_BRACKET_MIN_REL, IH_BRACKET_MIN_REL * range, IH_SWEEP_MIN_KMH);
    return 0; /* a ride scenario is the library's refusal (ih_sweep_create) */
}

/* The library's sweep of the parsed options: 0, or the exit status after a message. */
static int make_sweep(sweep *w) {
    ih_sweep_def d = ih_sweep_default_def();
    d.scenario = w->scenario;
    d.sets = w->sets;
    d.nsets = w->nset;
    d.outdir = w->outdir;
    d.lo_kmh = w->lo, d.hi_kmh = w->hi, d.step_kmh = w->step, d.resolution_kmh = w->tol;
    d.criterion = w->use_height ? IH_CRITERION_LIFT_HEIGHT : IH_CRITERION_LIFT;
    d.jobs = w->jobs;
    d.io = &cli_io;
    ih_status st = ih_sweep_create(&d, &w->s);
    if (st != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return st == IH_ERR_IO ? 3 : 2; }
    ih_sweep_result r;
    ih_sweep_result_get(w->s, &r);
    w->dec = r.decimals;
    return 0;
}

int cmd_sweep(int argc, char **argv) {
    static sweep w;
    int rc = parse(&w, argc, argv);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    if ((rc = make_sweep(&w)) != 0) return rc;
    fprintf(stderr, "sweep %s (%s criterion):\n", w.scenario, w.use_height ? "height" : "load");
    rc = search(&w);
    ih_sweep_result r;
    ih_sweep_result_get(w.s, &r);
    if (rc == 0 && ih_sweep_finish(w.s) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); rc = 3; }
    ih_sweep_free(w.s);
    w.s = NULL;
    if (rc != 0) return rc;
    if (isnan(r.above_kmh)) printf("%s: no two-wheel lift up to %.*f km/h\n", w.scenario, w.dec, w.hi);
    else if (isnan(r.below_kmh)) printf("%s: two-wheel lift already at %.*f km/h (lower --speed MIN)\n", w.scenario, w.dec, r.above_kmh);
    else printf("%s: critical speed %.*f km/h (no lift at %.*f km/h), runs in %s/\n", w.scenario, w.dec, r.above_kmh, w.dec, r.below_kmh, w.outdir);
    return 0;
}
