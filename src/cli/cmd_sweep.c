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
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

#define MAX_SETS 64
#define SWEEP_MAX_RUNS 10000
#define SWEEP_MIN_REL 1e-9
#define SWEEP_MIN_KMH 1e-6 /* the finest step and resolution: folder names need at most 8 decimals */

typedef struct sweep {
    const char *scenario, *outdir;
    const char *sets[MAX_SETS + 4];
    int nset, use_height, dec; /* dec: the decimals of the run folders' names */
    double lo, hi, step, tol;
    char amp[64];
    FILE *csv;
} sweep;

/* Run at speed v (km/h): 1 if it lifts two wheels, 0 if not, -1 on failure. */
static int run_at(sweep *w, double v) {
    char speed[64], dir[PATH_MAX], name[32];
    snprintf(speed, sizeof speed, "scenario.speed_kmh=%.17g", v);
    snprintf(name, sizeof name, "v%0*.*f", w->dec + 4, w->dec, v);
    if (ih_path_join(dir, sizeof dir, w->outdir, name) != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return -1; }
    int n = w->nset;
    w->sets[n++] = speed;
    if (w->amp[0]) w->sets[n++] = w->amp;
    ih_summary m;
    ih_run_def d = cli_run_def(); /* ih_run_scenario with the CLI's temp-file hook and fsync */
    d.scenario_path = w->scenario;
    d.overrides = w->sets;
    d.noverride = n;
    d.outdir = dir;
    ih_status st = ih_run(&d, &m);
    if (st != IH_OK && st != IH_ERR_SOLVER) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        return -1;
    }
    if (!w->amp[0] && !isnan(m.fishhook_amplitude_deg))
        snprintf(w->amp, sizeof w->amp, "steer.amplitude_deg=%.6f", m.fishhook_amplitude_deg);
    int lift = w->use_height ? m.two_wheel_lift_height : m.two_wheel_lift;
    fprintf(w->csv, "%.12g,%d,%d,%.6g,%.6g,%.6g,%d,%s\n", v, m.two_wheel_lift, m.two_wheel_lift_height, m.ltr_max,
            m.roll_max_deg, m.ay_max_mps2, m.rollover, st == IH_OK ? "ok" : "solver_failure");
    fprintf(stderr, "  %7.*f km/h: %s (LTR max %.3f, roll max %.2f deg)\n", w->dec, v, lift ? "two-wheel lift" : "no lift",
            m.ltr_max, m.roll_max_deg);
    return lift;
}

static const char usage_sweep[] =
    "usage: ihsim sweep SCENARIO [--speed MIN:MAX:STEP] [--criterion load|height] [--resolution KMH]\n"
    "                   [--set section.key=value]... [-o OUTDIR]\n"
    "  The lowest entrance speed (km/h) of a handling scenario (e.g. the fishhook) that lifts both wheels\n"
    "  of one side: a scan from MIN upwards (default 30:100:5), then bisection to --resolution (0.5).\n"
    "  --criterion load     both tyres of a side unloaded (default); height: lifted by lift_height_m\n"
    "  -o, --out OUTDIR     one run folder per speed and sweep.csv (default out/sweep)\n"
    "  -h, --help           this text\n"
    "  Bounds: at most 10000 runs on the grid; STEP and --resolution at least 1e-9 of MAX - MIN and 1e-6 km/h.\n"
    "exit: 0 ok, 2 bad input (also a ride scenario), 3 I/O error (also OUTDIR in use by another ihsim)\n";

enum { OPT_SPEED = 1000, OPT_RESOLUTION, OPT_CRITERION, OPT_SET };

static int on_opt(void *user, int c, const char *arg) {
    sweep *w = user;
    if (c == 'o') w->outdir = arg;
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
    static const struct option lo[] = { { "out", required_argument, NULL, 'o' }, { "speed", required_argument, NULL, OPT_SPEED },
                                         { "resolution", required_argument, NULL, OPT_RESOLUTION },
                                         { "criterion", required_argument, NULL, OPT_CRITERION },
                                         { "set", required_argument, NULL, OPT_SET }, { NULL, 0, NULL, 0 } };
    const cli_parse p = { "sweep", usage_sweep, "o:", lo, 1, 1, NULL, 0 };
    memset(w, 0, sizeof *w);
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
    sweep w;
    int rc = parse(&w, argc, argv);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    ih_file_set *set = NULL;
    if (ih_file_set_new(w.outdir, &cli_io, &set) != IH_OK || ih_dir_lock(w.outdir) < 0 || !(w.csv = ih_file_set_open(set, "sweep.csv"))) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        ih_file_set_abort(set); /* NULL when it was not made */
        return 3;
    }
    fprintf(w.csv, "speed_kmh,two_wheel_lift,two_wheel_lift_height,ltr_max,roll_max_deg,ay_max_mps2,rollover,status\n");
    fprintf(stderr, "sweep %s (%s criterion):\n", w.scenario, w.use_height ? "height" : "load");
    ih_bracket b; /* the scan and bisection (ihsim_study.h); parse checked its bounds */
    if (ih_bracket_init(&b, w.lo, w.hi, w.step, w.tol) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); ih_file_set_abort(set); return 2; }
    for (double v; ih_bracket_next(&b, &v);) {
        int r = run_at(&w, v);
        if (r < 0) { ih_file_set_abort(set); return 2; }
        ih_bracket_report(&b, v, r);
    }
    double below = b.below, above = b.above;
    if (ih_file_set_commit(set, NULL) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    if (isnan(above)) printf("%s: no two-wheel lift up to %.*f km/h\n", w.scenario, w.dec, w.hi);
    else if (isnan(below)) printf("%s: two-wheel lift already at %.*f km/h (lower --speed MIN)\n", w.scenario, w.dec, above);
    else printf("%s: critical speed %.*f km/h (no lift at %.*f km/h), runs in %s/\n", w.scenario, w.dec, above, w.dec, below, w.outdir);
    return 0;
}
