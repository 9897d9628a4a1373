/* The sweep of ihsim_study.h (ih_sweep): the critical entrance speed search of `ihsim sweep` and
 * Python's ihsim.sweep, in rounds the caller runs. Invariants: the points are decided by one
 * ih_bracket over km/h, exactly as the search alone would ask for them; a round's first point is
 * the search's next, the others the points it would ask for after each outcome (breadth first over
 * copies of the search, the scan's "not met" first), never one whose folder exists already (it
 * could be another sweep's run the search never takes); the round is taken in the search's order
 * while the fishhook amplitude stays the one the round ran with, so each taken point is the run
 * the search alone would make; folders run ahead and not taken are removed at the end, so any
 * number of workers leaves the runs, folders and sweep.csv of one. Run folders are named with
 * enough decimals (2 .. 8) that two speeds never share one; the speed is passed unrounded
 * (%.17g) and written to sweep.csv with 12 digits. */
#define _XOPEN_SOURCE 700 /* nftw */
#include <ftw.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/core.h"
#include "ihsim/ihsim_study.h"

#define SWEEP_MAX_SETS 64
#define SWEEP_MAX_KMH 360.0

struct ih_sweep {
    char *scenario, *outdir, **sets;
    int nsets, use_height, dec, jobs, lock, n, taken_runs;
    const ih_io_hooks *io;
    ih_bracket b;
    char amp[64];             /* "steer.amplitude_deg=..." once the first run found it */
    ih_file_set *set;
    FILE *csv;
    double pts[IH_SWEEP_MAX_JOBS];       /* the round's speeds (pts[0] the search's next) */
    ih_sweep_point res[IH_SWEEP_MAX_JOBS];
    int filled[IH_SWEEP_MAX_JOBS];
    char **ahead;             /* folders run ahead of the search, removed unless it took them */
    int *taken, nahead, cap;
};

ih_sweep_def ih_sweep_default_def(void) {
    ih_sweep_def d;
    memset(&d, 0, sizeof d);
    d.size = sizeof d;
    d.outdir = "out/sweep";
    d.lo_kmh = 30, d.hi_kmh = 100, d.step_kmh = 5, d.resolution_kmh = 0.5;
    d.criterion = IH_CRITERION_LIFT;
    d.jobs = 1;
    return d;
}

/* The bounds, criterion and counts of def: IH_OK or IH_ERR_INPUT naming the field. */
static ih_status def_ok(const ih_sweep_def *d) {
    static const char fn[] = "ih_sweep_create";
    if (ih_check_size(fn, "def->size", d->size, sizeof *d) != IH_OK) return IH_ERR_INPUT;
    if (!d->scenario || !d->outdir) { ih_set_error("%s: def->scenario or def->outdir is NULL", fn); return IH_ERR_INPUT; }
    if (!(d->lo_kmh >= 0 && d->lo_kmh < d->hi_kmh && d->hi_kmh <= SWEEP_MAX_KMH) || !(d->step_kmh > 0)) {
        ih_set_error("%s: def->lo_kmh %g, hi_kmh %g, step_kmh %g (valid: 0 <= lo < hi <= 360, step > 0)", fn, d->lo_kmh,
                     d->hi_kmh, d->step_kmh);
        return IH_ERR_INPUT;
    }
    double range = d->hi_kmh - d->lo_kmh, min = fmax(IH_BRACKET_MIN_REL * range, IH_SWEEP_MIN_KMH);
    if (!(d->step_kmh >= min) || !(d->resolution_kmh >= min) || !isfinite(d->resolution_kmh)) {
        ih_set_error("%s: def->step_kmh %g, resolution_kmh %g (valid: finite, at least %g of hi - lo and %g km/h)", fn,
                     d->step_kmh, d->resolution_kmh, IH_BRACKET_MIN_REL, IH_SWEEP_MIN_KMH);
        return IH_ERR_INPUT;
    }
    if (d->criterion != IH_CRITERION_LIFT && d->criterion != IH_CRITERION_LIFT_HEIGHT) {
        ih_set_error("%s: def->criterion %d (valid: IH_CRITERION_LIFT, IH_CRITERION_LIFT_HEIGHT)", fn, (int)d->criterion);
        return IH_ERR_INPUT;
    }
    if (d->jobs < 1 || d->jobs > IH_SWEEP_MAX_JOBS || d->nsets < 0 || d->nsets > SWEEP_MAX_SETS || (d->nsets && !d->sets)) {
        ih_set_error("%s: def->jobs %d, nsets %d (valid: jobs 1 .. %d, nsets 0 .. %d with sets)", fn, d->jobs, d->nsets,
                     IH_SWEEP_MAX_JOBS, SWEEP_MAX_SETS);
        return IH_ERR_INPUT;
    }
    return IH_OK;
}

/* A ride scenario has no entrance speed to find: IH_ERR_INPUT; a scenario that does not load, its error. */
static ih_status handling_ok(const ih_sweep_def *d) {
    ih_model *m = NULL;
    ih_status st = ih_model_load(d->scenario, d->sets, d->nsets, &m);
    if (st != IH_OK) return st;
    int ride = ih_model_scenario(m)->model != IH_MODEL_HANDLING;
    ih_model_free(m);
    if (!ride) return IH_OK;
    ih_set_error("sweep: %s is a ride scenario: sweep looks for the entrance speed of a handling manoeuvre that lifts two "
                 "wheels (use ihsim batch --vary scenario.speed_kmh=... for ride speeds)", d->scenario);
    return IH_ERR_INPUT;
}

/* Decimals of the run folders' names: 10^-dec below the closest two speeds can be (gap), so that
 * their names differ; at least 2, at most 8 (gap >= IH_SWEEP_MIN_KMH / 2). */
static int name_decimals(double gap) {
    int d = 2;
    while (d < 8 && pow(10, -d) >= gap) d++;
    return d;
}

/* The def's strings copied: IH_OK or IH_ERR_IO. */
static ih_status copy_def(ih_sweep *s, const ih_sweep_def *d) {
    s->scenario = strdup(d->scenario);
    s->outdir = strdup(d->outdir);
    s->sets = calloc((size_t)d->nsets + 2, sizeof *s->sets); /* room for the speed and the amplitude */
    int ok = s->scenario && s->outdir && s->sets;
    for (int i = 0; ok && i < d->nsets; i++) ok = (s->sets[i] = strdup(d->sets[i])) != NULL;
    s->nsets = d->nsets;
    if (ok) return IH_OK;
    ih_set_error("ih_sweep_create: out of memory");
    return IH_ERR_IO;
}

/* OUTDIR's lock and sweep.csv's header: IH_OK or IH_ERR_IO (the message set). */
static ih_status open_outputs(ih_sweep *s) {
    if (ih_file_set_new(s->outdir, s->io, &s->set) != IH_OK || (s->lock = ih_dir_lock(s->outdir)) < 0 ||
        !(s->csv = ih_file_set_open(s->set, "sweep.csv")))
        return IH_ERR_IO;
    fprintf(s->csv, "speed_kmh,two_wheel_lift,two_wheel_lift_height,ltr_max,roll_max_deg,ay_max_mps2,rollover,status\n");
    return IH_OK;
}

ih_status ih_sweep_create(const ih_sweep_def *def, ih_sweep **out) {
    if (!def || !out) { ih_set_error("ih_sweep_create: def or out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    ih_status st = def_ok(def);
    if (st == IH_OK) st = handling_ok(def);
    if (st != IH_OK) return st;
    ih_sweep *s = calloc(1, sizeof *s);
    if (!s) { ih_set_error("ih_sweep_create: out of memory"); return IH_ERR_IO; }
    s->lock = -1;
    s->io = def->io;
    s->use_height = def->criterion == IH_CRITERION_LIFT_HEIGHT;
    s->jobs = def->jobs;
    s->dec = name_decimals(fmin(def->step_kmh, 0.5 * def->resolution_kmh));
    st = copy_def(s, def);
    if (st == IH_OK) st = ih_bracket_init(&s->b, def->lo_kmh, def->hi_kmh, def->step_kmh, def->resolution_kmh);
    if (st == IH_OK) st = open_outputs(s);
    if (st != IH_OK) { ih_sweep_free(s); return st; }
    *out = s;
    return IH_OK;
}

ih_status ih_sweep_point_dir(const ih_sweep *s, double v, char *dir, size_t len) {
    char name[32];
    if (!s || !dir) { ih_set_error("ih_sweep_point_dir: s or out is NULL"); return IH_ERR_INPUT; }
    snprintf(name, sizeof name, "v%0*.*f", s->dec + 4, s->dec, v);
    return ih_path_join(dir, len, s->outdir, name);
}

/* 1 if point v's folder exists already. */
static int point_exists(const ih_sweep *s, double v) {
    char dir[4096];
    return ih_sweep_point_dir(s, v, dir, sizeof dir) != IH_OK || access(dir, F_OK) == 0;
}

/* The round's speeds into s->pts: the search's next point, then (up to max) the points it would
 * ask for after each outcome, breadth first over copies of the search. The count. */
static int choose(ih_sweep *s, int max) {
    enum { QCAP = 4 * IH_SWEEP_MAX_JOBS + 4 };
    ih_bracket *q = malloc(QCAP * sizeof *q);
    int head = 0, tail = 0, n = 0;
    if (!q) return 0;
    q[tail++] = s->b;
    while (head < tail && n < max) {
        ih_bracket c = q[head++];
        double v;
        if (!ih_bracket_next(&c, &v)) continue;
        int dup = 0;
        for (int k = 0; k < n; k++) dup |= !memcmp(&s->pts[k], &v, sizeof v);
        if (!dup && (n == 0 || !point_exists(s, v))) s->pts[n++] = v;
        for (int met = 0; met < 2 && tail < QCAP; met++) {
            q[tail] = c;
            ih_bracket_report(&q[tail++], v, met);
        }
    }
    free(q);
    return n;
}

/* Note the folders of the round's points run ahead (1..n-1): 0, or -1 (out of memory). */
static int note_ahead(ih_sweep *s, int n) {
    for (int k = 1; k < n; k++) {
        char dir[4096];
        if (s->nahead == s->cap) {
            int cap = s->cap ? 2 * s->cap : 64;
            char **a = realloc(s->ahead, (size_t)cap * sizeof *a);
            if (a) s->ahead = a;
            int *t = a ? realloc(s->taken, (size_t)cap * sizeof *t) : NULL;
            if (t) s->taken = t;
            if (!a || !t) return -1;
            s->cap = cap;
        }
        if (ih_sweep_point_dir(s, s->pts[k], dir, sizeof dir) != IH_OK || !(s->ahead[s->nahead] = strdup(dir))) return -1;
        s->taken[s->nahead++] = 0;
    }
    return 0;
}

int ih_sweep_round(ih_sweep *s) {
    if (!s || s->b.state != IH_BRACKET_RUNNING) return 0;
    int n = choose(s, s->b.runs == 0 ? 1 : s->jobs); /* the first alone: its amplitude is every later run's */
    if (n == 0 || note_ahead(s, n) != 0) { ih_set_error("ih_sweep_round: out of memory"); return 0; }
    s->n = n;
    memset(s->filled, 0, sizeof s->filled);
    return n;
}

double ih_sweep_speed(const ih_sweep *s, int i) { return s && i >= 0 && i < s->n ? s->pts[i] : NAN; }

ih_status ih_sweep_run_sized(const ih_sweep *s, int i, ih_sweep_point *out, size_t out_size) {
    if (!s || !out) { ih_set_error("ih_sweep_run: %s is NULL", !s ? "the sweep" : "out"); return IH_ERR_INPUT; }
    if (i < 0 || i >= s->n) { ih_set_error("ih_sweep_run: point %d (valid: 0 .. %d of the round)", i, s->n - 1); return IH_ERR_INPUT; }
    if (ih_check_size("ih_sweep_run", "out_size", out_size, sizeof *out) != IH_OK) return IH_ERR_INPUT;
    char speed[64], dir[4096];
    const char *sets[SWEEP_MAX_SETS + 2];
    memset(out, 0, sizeof *out);
    out->size = sizeof *out;
    out->speed_kmh = s->pts[i];
    snprintf(speed, sizeof speed, "scenario.speed_kmh=%.17g", s->pts[i]);
    if (ih_sweep_point_dir(s, s->pts[i], dir, sizeof dir) != IH_OK) return IH_ERR_INPUT;
    int n = s->nsets;
    memcpy(sets, s->sets, sizeof *sets * (size_t)n);
    sets[n++] = speed;
    if (s->amp[0]) sets[n++] = s->amp;
    ih_run_def d = ih_run_default_def();
    d.scenario_path = s->scenario;
    d.overrides = sets;
    d.noverride = n;
    d.outdir = dir;
    if (s->io) d.on_temp = s->io->on_temp, d.user = s->io->user, d.fsync = s->io->fsync;
    out->status = ih_run(&d, &out->summary);
    if (out->status != IH_OK) snprintf(out->error, sizeof out->error, "%s", ih_last_error());
    return IH_OK;
}

ih_status ih_sweep_report(ih_sweep *s, int i, const ih_sweep_point *p) {
    if (!s || i < 0 || i >= s->n) { ih_set_error("ih_sweep_report: point %d (valid: 0 .. %d of the round)", i, s ? s->n - 1 : -1); return IH_ERR_INPUT; }
    if (p && (p->size != sizeof *p || memcmp(&p->speed_kmh, &s->pts[i], sizeof p->speed_kmh))) {
        ih_set_error("ih_sweep_report: point %d is not the run of %.17g km/h (size %zu, speed %.17g)", i, s->pts[i], p->size, p->speed_kmh);
        return IH_ERR_INPUT;
    }
    s->filled[i] = p != NULL;
    if (p) s->res[i] = *p;
    return IH_OK;
}

/* Point k taken: its sweep.csv line; 1 if it meets the criterion, 0 if not, -1 on failure (message set). */
static int take(ih_sweep *s, int k) {
    const ih_sweep_point *r = &s->res[k];
    if (!s->filled[k]) { ih_set_error("the run at %.*f km/h ended without a result (killed or crashed)", s->dec, s->pts[k]); return -1; }
    if (r->status != IH_OK && r->status != IH_ERR_SOLVER) { ih_set_error("%s", r->error); return -1; }
    const ih_summary *m = &r->summary;
    if (!s->amp[0] && !isnan(m->fishhook_amplitude_deg))
        snprintf(s->amp, sizeof s->amp, "steer.amplitude_deg=%.6f", m->fishhook_amplitude_deg);
    fprintf(s->csv, "%.12g,%d,%d,%.6g,%.6g,%.6g,%d,%s\n", s->pts[k], m->two_wheel_lift, m->two_wheel_lift_height, m->ltr_max,
            m->roll_max_deg, m->ay_max_mps2, m->rollover, r->status == IH_OK ? "ok" : "solver_failure");
    s->taken_runs++;
    return s->use_height ? m->two_wheel_lift_height : m->two_wheel_lift;
}

static void mark_taken(ih_sweep *s, double v) {
    char dir[4096];
    if (ih_sweep_point_dir(s, v, dir, sizeof dir) != IH_OK) return;
    for (int i = 0; i < s->nahead; i++) s->taken[i] |= !strcmp(s->ahead[i], dir);
}

ih_status ih_sweep_take(ih_sweep *s, void (*on_take)(void *user, const ih_sweep_point *p, int lift), void *user) {
    if (!s) { ih_set_error("ih_sweep_take: s is NULL"); return IH_ERR_INPUT; }
    char amp[64];
    snprintf(amp, sizeof amp, "%s", s->amp);
    for (double v; ih_bracket_next(&s->b, &v) && !strcmp(amp, s->amp);) { /* a new amplitude: the rest ran without it */
        int k = 0;
        while (k < s->n && memcmp(&s->pts[k], &v, sizeof v)) k++;
        if (k == s->n) break; /* not run ahead: the next round's first */
        mark_taken(s, v);
        int lift = take(s, k);
        if (lift < 0) return IH_ERR_INPUT;
        if (on_take) on_take(user, &s->res[k], lift);
        ih_bracket_report(&s->b, v, lift);
    }
    s->n = 0;
    return IH_OK;
}

ih_status ih_sweep_result_sized(const ih_sweep *s, ih_sweep_result *out, size_t out_size) {
    if (!s || !out) { ih_set_error("ih_sweep_result: s or out is NULL"); return IH_ERR_INPUT; }
    if (ih_check_size("ih_sweep_result", "out_size", out_size, sizeof *out) != IH_OK) return IH_ERR_INPUT;
    ih_sweep_result r = { sizeof r, s->b.state, s->b.below, s->b.above, s->taken_runs, s->dec };
    *out = r;
    return IH_OK;
}

static int rm_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st, (void)flag, (void)ftw;
    return remove(path);
}

/* The folders run ahead that the search did not take: removed (this sweep made them). */
static void drop_ahead(ih_sweep *s) {
    for (int i = 0; i < s->nahead; i++) {
        if (!s->taken[i]) nftw(s->ahead[i], rm_entry, 16, FTW_DEPTH | FTW_PHYS);
        free(s->ahead[i]);
    }
    free(s->ahead);
    free(s->taken);
    s->ahead = NULL, s->taken = NULL, s->nahead = s->cap = 0;
}

ih_status ih_sweep_finish(ih_sweep *s) {
    if (!s) { ih_set_error("ih_sweep_finish: the sweep is NULL"); return IH_ERR_INPUT; }
    if (!s->set || s->b.state == IH_BRACKET_RUNNING) {
        ih_set_error("ih_sweep_finish: %s", s->set ? "the search has not ended" : "the sweep is finished already");
        return IH_ERR_INPUT;
    }
    drop_ahead(s);
    ih_status st = ih_file_set_commit(s->set, NULL);
    s->set = NULL;
    return st;
}

void ih_sweep_free(ih_sweep *s) {
    if (!s) return;
    drop_ahead(s);
    ih_file_set_abort(s->set);
    ih_dir_unlock(s->lock);
    for (int i = 0; s->sets && i < s->nsets; i++) free(s->sets[i]);
    free(s->sets);
    free(s->scenario);
    free(s->outdir);
    free(s);
}
