/* `ihsim sweep`: the lowest entrance speed of a scenario (the fishhook) that lifts both wheels of
 * one side. Invariants: the fishhook amplitude is found once (the SIS at 50 mph does not depend on
 * the entrance speed) and then fixed for every run; the speed grid is scanned upwards and the first
 * bracket is refined by bisection to the requested resolution; every run keeps its own folder. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "ihsim/ihsim.h"
#include "io/output.h"

#define MAX_SETS 64

typedef struct sweep {
    const char *scenario, *outdir;
    const char *sets[MAX_SETS + 4];
    int nset, use_height;
    double lo, hi, step, tol;
    char amp[64];
    FILE *csv;
} sweep;

/* Run at speed v (km/h): 1 if it lifts two wheels, 0 if not, -1 on failure. */
static int run_at(sweep *w, double v) {
    char speed[64], dir[1100];
    snprintf(speed, sizeof speed, "scenario.speed_kmh=%.4f", v);
    snprintf(dir, sizeof dir, "%s/v%06.2f", w->outdir, v);
    int n = w->nset;
    w->sets[n++] = speed;
    if (w->amp[0]) w->sets[n++] = w->amp;
    ih_summary m;
    ih_status st = ih_run_scenario(w->scenario, w->sets, n, dir, &m, 0);
    if (st != IH_OK && st != IH_ERR_SOLVER) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        return -1;
    }
    if (!w->amp[0] && !isnan(m.fishhook_amplitude_deg))
        snprintf(w->amp, sizeof w->amp, "steer.amplitude_deg=%.6f", m.fishhook_amplitude_deg);
    int lift = w->use_height ? m.two_wheel_lift_height : m.two_wheel_lift;
    fprintf(w->csv, "%.4f,%d,%d,%.6g,%.6g,%.6g,%d,%s\n", v, m.two_wheel_lift, m.two_wheel_lift_height, m.ltr_max,
            m.roll_max_deg, m.ay_max_mps2, m.rollover, st == IH_OK ? "ok" : "solver_failure");
    fprintf(stderr, "  %7.2f km/h: %s (LTR max %.3f, roll max %.2f deg)\n", v, lift ? "two-wheel lift" : "no lift",
            m.ltr_max, m.roll_max_deg);
    return lift;
}

static int parse(sweep *w, int argc, char **argv) {
    memset(w, 0, sizeof *w);
    w->outdir = "out/sweep";
    w->lo = 30; w->hi = 100; w->step = 5; w->tol = 0.5;
    for (int i = 0; i < argc; i++) {
        int more = i + 1 < argc;
        if (!strcmp(argv[i], "-o") && more) w->outdir = argv[++i];
        else if (!strcmp(argv[i], "--speed") && more) {
            if (sscanf(argv[++i], "%lf:%lf:%lf", &w->lo, &w->hi, &w->step) != 3 || !(w->hi > w->lo) || !(w->step > 0)) {
                fprintf(stderr, "ihsim: --speed takes MIN:MAX:STEP in km/h with MIN < MAX and STEP > 0\n");
                return -1;
            }
        } else if (!strcmp(argv[i], "--resolution") && more) w->tol = atof(argv[++i]);
        else if (!strcmp(argv[i], "--criterion") && more) {
            const char *c = argv[++i];
            if (strcmp(c, "load") && strcmp(c, "height")) { fprintf(stderr, "ihsim: --criterion load|height\n"); return -1; }
            w->use_height = !strcmp(c, "height");
        } else if (!strcmp(argv[i], "--set") && more && w->nset < MAX_SETS) w->sets[w->nset++] = argv[++i];
        else if (argv[i][0] == '-') { fprintf(stderr, "ihsim: unknown option '%s'\n", argv[i]); return -1; }
        else w->scenario = argv[i];
    }
    if (!w->scenario) { fprintf(stderr, "ihsim: sweep needs a scenario\n"); return -1; }
    if (!(w->tol > 0)) w->tol = 0.5;
    return 0;
}

int cmd_sweep(int argc, char **argv) {
    sweep w;
    if (parse(&w, argc, argv) != 0) return 2;
    io_file f;
    if (io_mkdirs(w.outdir) != 0 || io_open(&f, w.outdir, "sweep.csv") != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    w.csv = f.f;
    fprintf(w.csv, "speed_kmh,two_wheel_lift,two_wheel_lift_height,ltr_max,roll_max_deg,ay_max_mps2,rollover,status\n");
    fprintf(stderr, "sweep %s (%s criterion):\n", w.scenario, w.use_height ? "height" : "load");
    double below = NAN, above = NAN;
    for (double v = w.lo; v <= w.hi + 1e-9; v += w.step) {
        int r = run_at(&w, v);
        if (r < 0) { io_abort(&f); return 2; }
        if (r) { above = v; break; }
        below = v;
    }
    while (!isnan(above) && !isnan(below) && above - below > w.tol) {
        double mid = 0.5 * (above + below);
        int r = run_at(&w, mid);
        if (r < 0) { io_abort(&f); return 2; }
        if (r) above = mid;
        else below = mid;
    }
    if (io_commit(&f) != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    if (isnan(above)) printf("%s: no two-wheel lift up to %.2f km/h\n", w.scenario, w.hi);
    else if (isnan(below)) printf("%s: two-wheel lift already at %.2f km/h (lower --speed MIN)\n", w.scenario, above);
    else printf("%s: critical speed %.2f km/h (no lift at %.2f km/h), runs in %s/\n", w.scenario, above, below, w.outdir);
    return 0;
}
