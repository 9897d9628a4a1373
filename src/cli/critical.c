/* `ihsim batch --critical-speed LO:HI`: a bisection of the entrance speed per run of the plan.
 * Invariants: every bisection runs LO first (without an amplitude: a fishhook finds its own by its
 * SIS pre-run, once per suspension and vehicle), then HI and the midpoints with that amplitude
 * (steer.amplitude_deg, as ihsim sweep passes it), so batch and sweep over LO:HI:HI-LO run the same
 * speeds and find the same bracket (the speeds are the library's ih_bracket's, step 0; this file
 * runs, reads and tabulates them); the speeds are run as "%.4f" and bisected unrounded, as sweep
 * does; a bisection ends when above - below <= resolution, after at most crit_runs_per_item runs
 * (the plan is bounded before any run starts); all bisections advance together, one round at a
 * time, each round on batch's worker pool; a run counts only from a folder whose MANIFEST is
 * complete and whose summary carries the run's inputs fingerprint, so --resume reuses, --merge
 * replays the bisection from the folders, and the same plan gives the same tables whatever -j;
 * the tables are committed as one set with OUTDIR/MANIFEST. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "critical.h"
#include "table.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

static const char *const crit_names[] = { "lift", "height", "rollover" };
static const char *const crit_keys[] = { "two_wheel_lift", "two_wheel_lift_height", "rollover" };

/* ---------------------------------------------------------------- options */

int crit_parse_range(crit_opts *o, const char *arg) {
    char buf[128];
    const char *colon = strchr(arg, ':');
    if (strlen(arg) >= sizeof buf || !colon) goto bad;
    snprintf(buf, sizeof buf, "%.*s", (int)(colon - arg), arg);
    if (ih_parse_double(buf, &o->lo_kmh) || ih_parse_double(colon + 1, &o->hi_kmh)) goto bad;
    if (!(o->lo_kmh >= 0) || !(o->hi_kmh > o->lo_kmh) || !(o->hi_kmh <= 360)) goto bad;
    o->on = 1;
    return 0;
bad:
    return cli_error("batch", "--critical-speed '%.40s': LO:HI in km/h (valid: 0 <= LO < HI <= 360)", arg);
}

int crit_parse_criterion(crit_opts *o, const char *arg) {
    for (int c = 0; c < 3; c++)
        if (!strcmp(arg, crit_names[c])) { o->criterion = (crit_criterion)c; o->criterion_set = 1; return 0; }
    if (!strcmp(arg, "load")) { o->criterion = CRIT_LIFT; o->criterion_set = 1; return 0; } /* sweep's name */
    return cli_error("batch", "--criterion '%.40s' (valid: lift, height, rollover)", arg);
}

int crit_parse_resolution(crit_opts *o, const char *arg) {
    if (ih_parse_double(arg, &o->res_kmh) || !(o->res_kmh >= CRIT_MIN_RES_KMH) || !isfinite(o->res_kmh))
        return cli_error("batch", "--resolution '%.40s': a speed in km/h (valid: a finite number >= %g; the runs' speeds "
                         "are named to 4 decimals)", arg, CRIT_MIN_RES_KMH);
    o->res_set = 1;
    return 0;
}

/* LO, HI, and the halvings from HI - LO down to the resolution (ih_bracket's bound; 2 for bounds it
 * refuses, which crit_check refuses before it counts). */
int crit_runs_per_item(const crit_opts *o) {
    ih_bracket b;
    return ih_bracket_init(&b, o->lo_kmh, o->hi_kmh, 0, o->res_kmh) == IH_OK ? ih_bracket_max_runs(&b) : 2;
}

int crit_check(const crit_opts *o, long long items, long long max_runs) {
    if (!o->on) {
        if (o->criterion_set || o->res_set) return cli_error("batch", "--criterion and --resolution need --critical-speed LO:HI");
        return 0;
    }
    double range = o->hi_kmh - o->lo_kmh;
    if (!(o->res_kmh < range)) /* one bracket, LO and HI only: no bisection at all */
        return cli_error("batch", "--resolution %g km/h (valid: %g <= resolution < HI - LO = %g km/h of --critical-speed %g:%g)", o->res_kmh,
                         fmax(CRIT_MIN_RES_KMH, CRIT_MIN_REL * range), range, o->lo_kmh, o->hi_kmh);
    if (o->res_kmh < CRIT_MIN_REL * range)
        return cli_error("batch", "--resolution %g km/h (valid: at least %g of the --critical-speed range, %g km/h)", o->res_kmh,
                         CRIT_MIN_REL, CRIT_MIN_REL * range);
    long long runs = items * crit_runs_per_item(o);
    if (runs > max_runs)
        return cli_error("batch", "--critical-speed: %lld bisections of up to %d runs are %lld runs (valid: at most %lld): "
                         "fewer files or values, or a coarser --resolution", items, crit_runs_per_item(o), runs, max_runs);
    return 0;
}

int crit_check_scenario(const char *path, const char *const *sets, int nset) {
    ih_model *m = NULL;
    if (ih_model_load(path, sets, nset, &m) != IH_OK) return cli_error("batch", "%s", ih_last_error());
    int ride = ih_model_scenario(m)->model != IH_MODEL_HANDLING;
    ih_model_free(m);
    if (ride)
        return cli_error("batch", "--critical-speed: %s is a ride scenario (valid: a handling scenario, e.g. "
                         "scenarios/fishhook.ini)", path);
    return 0;
}

/* ---------------------------------------------------------------- one run's result */

typedef struct crit_result {
    int valid, met;
    char status[32];
    double ltr, roll_deg, ay_mps2, amp_deg;
} crit_result;

static double num(json_t *s, const char *k) {
    json_t *v = json_object_get(s, k);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* The run's summary, if its folder holds this plan's result: ok or solver_failure (the run up to
 * the failure still tells whether the criterion was met, as in sweep), with the criterion's flag. */
static void read_run(const crit_run *r, crit_criterion c, crit_result *out) {
    memset(out, 0, sizeof *out);
    snprintf(out->status, sizeof out->status, "missing");
    char path[PATH_MAX];
    json_error_t e;
    json_t *s = r->dir && ih_manifest_ok(r->dir, "summary.json") && ih_path_join(path, sizeof path, r->dir, "summary.json") == 0
                    ? json_load_file(path, 0, &e) : NULL;
    if (!s) { if (r->exit_status == 3) snprintf(out->status, sizeof out->status, "io_error"); return; }
    json_t *fp = json_object_get(s, "inputs_fingerprint"), *st = json_object_get(s, "status"), *flag = json_object_get(s, crit_keys[c]);
    const char *sts = json_is_string(st) ? json_string_value(st) : "";
    if (!r->fingerprint[0] && !strcmp(sts, "bad_input")) /* the inputs did not load: no fingerprint on either side */
        snprintf(out->status, sizeof out->status, "bad_input");
    else if (!json_is_string(fp) || strcmp(json_string_value(fp), r->fingerprint) != 0 || !r->fingerprint[0])
        snprintf(out->status, sizeof out->status, "stale");
    else if ((strcmp(sts, "ok") && strcmp(sts, "solver_failure")) || !json_is_boolean(flag))
        snprintf(out->status, sizeof out->status, "%.31s", sts[0] ? sts : "no_result");
    else {
        out->valid = 1;
        out->met = json_is_true(flag);
        snprintf(out->status, sizeof out->status, "%s", sts);
    }
    out->ltr = num(s, "ltr_max");
    out->roll_deg = num(s, "roll_max_deg");
    out->ay_mps2 = num(s, "ay_max_mps2");
    out->amp_deg = num(s, "fishhook_amplitude_deg");
    json_decref(s);
}

/* ---------------------------------------------------------------- bisections */

typedef struct side { double v_kmh; char *dir; crit_result res; } side;

typedef struct bisection {
    ih_bracket br;           /* the speeds (ihsim_study.h, km/h): LO, HI, then the midpoints */
    int failed;              /* a run without a result ended it (status names that run's) */
    char status[32];         /* at the end: ok, met_at_lo, not_met_up_to_hi, or the failing run's status */
    char amp[64];            /* steer.amplitude_deg=... from the LO run ("" without) */
    double amp_deg;
    int runs;
    side below, above;       /* the bracket: criterion not met / met */
} bisection;

static const char *const state_status[] = { "incomplete", "ok", "met_at_lo", "not_met_up_to_hi" }; /* of ih_bracket_state */

static int running(const bisection *s) { return !s->failed && s->br.state == IH_BRACKET_RUNNING; }

static double next_speed(const bisection *s) {
    double v = NAN;
    ih_bracket_next(&s->br, &v);
    return v;
}

static void take(side *d, double v, crit_run *r, const crit_result *res) {
    free(d->dir);
    d->v_kmh = v;
    d->dir = r->dir;
    r->dir = NULL;
    d->res = *res;
}

/* The bisection after run r at speed v. */
static void step(const crit_opts *o, bisection *s, double v, crit_run *r) {
    crit_result res;
    read_run(r, o->criterion, &res);
    int first = s->runs++ == 0;
    if (!res.valid) { s->failed = 1; snprintf(s->status, sizeof s->status, "%s", res.status); return; }
    if (first && isfinite(res.amp_deg)) {
        s->amp_deg = res.amp_deg;
        snprintf(s->amp, sizeof s->amp, "steer.amplitude_deg=%.6f", res.amp_deg);
    }
    take(res.met ? &s->above : &s->below, v, r, &res);
    ih_bracket_report(&s->br, v, res.met);
    if (s->br.state != IH_BRACKET_RUNNING) snprintf(s->status, sizeof s->status, "%s", state_status[s->br.state]);
}

static void fill_run(const bisection *s, int item, crit_run *r) {
    double v = next_speed(s);
    memset(r, 0, sizeof *r);
    r->item = item;
    snprintf(r->speed_set, sizeof r->speed_set, "scenario.speed_kmh=%.4f", v);
    snprintf(r->amp_set, sizeof r->amp_set, "%s", s->runs == 0 ? "" : s->amp);
    snprintf(r->suffix, sizeof r->suffix, "__scenario.speed_kmh=%.4f", v);
}

/* Rounds until every bisection has ended; 0, -1 when a round was stopped, -3 when its fork failed. */
static int bisect_all(const crit_opts *o, const crit_plan *p, bisection *s, crit_run *runs) {
    for (;;) {
        int n = 0;
        for (int i = 0; i < p->nitems; i++)
            if (running(&s[i])) fill_run(&s[i], i, &runs[n++]);
        if (n == 0) return 0;
        int rc = p->round(p->ctx, runs, n, p->execute);
        for (int k = 0; k < n && rc == 0; k++) step(o, &s[runs[k].item], next_speed(&s[runs[k].item]), &runs[k]);
        for (int k = 0; k < n; k++) { free(runs[k].dir); runs[k].dir = NULL; }
        if (rc != 0) return rc == -3 ? -3 : -1;
    }
}

/* ---------------------------------------------------------------- tables */

static const char *rel(const crit_plan *p, const char *dir) {
    size_t n = strlen(p->outdir);
    if (!dir) return "";
    return !strncmp(dir, p->outdir, n) && dir[n] == '/' ? dir + n + 1 : dir;
}

/* Only a bracket is a critical speed: met at LO says "below LO", not LO's number. */
static double crit_speed(const bisection *s) { return !strcmp(s->status, "ok") ? s->above.v_kmh : NAN; }

const char *crit_note(const char *status) {
    return !strcmp(status, "met_at_lo") ? "below LO" : !strcmp(status, "not_met_up_to_hi") ? "above HI" : NULL;
}

static void csv_num(FILE *f, double v) { if (isfinite(v)) fprintf(f, ",%.9g", v); else fputc(',', f); }

static int write_csv(const crit_opts *o, const crit_plan *p, const bisection *s, ih_file_set *set) {
    FILE *f = ih_file_set_open(set, "critical.csv");
    if (!f) return -1;
    fprintf(f, "scenario,run,criterion,status,critical_speed_kmh,below_kmh,above_kmh,resolution_kmh,amplitude_deg,runs,"
               "ltr_below,ltr_above,roll_max_below_deg,roll_max_above_deg,ay_max_below_mps2,ay_max_above_mps2,run_below,run_above\n");
    for (int i = 0; i < p->nitems; i++) {
        const bisection *b = &s[i];
        cli_csv_cell(f, p->item_scenario[i]);
        fputc(',', f);
        cli_csv_cell(f, p->item_run[i]);
        fprintf(f, ",%s,%s", crit_names[o->criterion], b->status);
        csv_num(f, crit_speed(b));
        csv_num(f, b->below.dir ? b->below.v_kmh : NAN);
        csv_num(f, b->above.dir ? b->above.v_kmh : NAN);
        csv_num(f, o->res_kmh);
        csv_num(f, b->amp[0] ? b->amp_deg : NAN);
        fprintf(f, ",%d", b->runs);
        csv_num(f, b->below.dir ? b->below.res.ltr : NAN);
        csv_num(f, b->above.dir ? b->above.res.ltr : NAN);
        csv_num(f, b->below.dir ? b->below.res.roll_deg : NAN);
        csv_num(f, b->above.dir ? b->above.res.roll_deg : NAN);
        csv_num(f, b->below.dir ? b->below.res.ay_mps2 : NAN);
        csv_num(f, b->above.dir ? b->above.res.ay_mps2 : NAN);
        fputc(',', f);
        cli_csv_cell(f, rel(p, b->below.dir));
        fputc(',', f);
        cli_csv_cell(f, rel(p, b->above.dir));
        fputc('\n', f);
    }
    return 0;
}

int crit_columns(tab_metric *out, int max, double res_kmh) {
    static const tab_metric cols[] = {
        { "critical_speed_kmh", "critical speed", "km/h", +1, 0.0 }, { "below_kmh", "not met at", "km/h", 0, 0.0 },
        { "ltr_below", "LTR below", "-", 0, 1e-3 }, { "ltr_above", "LTR above", "-", 0, 1e-3 },
        { "roll_max_below_deg", "peak roll below", "deg", 0, 0.01 }, { "roll_max_above_deg", "peak roll above", "deg", 0, 0.01 } };
    int n = 0;
    for (; n < max && n < (int)(sizeof cols / sizeof cols[0]); n++) out[n] = cols[n];
    for (int i = 0; i < n; i++) /* the speeds are resolved to the bisection's resolution: their floor */
        if (!strcmp(out[i].unit, "km/h")) out[i].floor_abs = res_kmh;
    return n;
}

/* The table of one scenario, items i0..i1-1 (md: markdown, else the console's aligned text). */
static void write_table(FILE *f, const crit_opts *o, const crit_plan *p, const bisection *all_s, int i0, int i1, int md) {
    enum { NC = 6 };
    tab_metric all[NC];
    crit_columns(all, NC, o->res_kmh);
    int n = i1 - i0;
    const bisection *s = all_s + i0;
    double *v = malloc(sizeof *v * (size_t)(n > 0 ? n : 1) * NC);
    const char **labels = malloc(sizeof *labels * (size_t)(n > 0 ? n : 1) * 2);
    const char **notes = calloc((size_t)(n > 0 ? n : 1) * NC, sizeof *notes);
    if (!v || !labels || !notes) { free(v); free(labels); free(notes); return; }
    for (int i = 0; i < n; i++) {
        const bisection *b = &s[i];
        double row[NC] = { crit_speed(b), b->below.dir ? b->below.v_kmh : NAN, b->below.dir ? b->below.res.ltr : NAN,
                           b->above.dir ? b->above.res.ltr : NAN, b->below.dir ? b->below.res.roll_deg : NAN,
                           b->above.dir ? b->above.res.roll_deg : NAN };
        memcpy(v + (size_t)i * NC, row, sizeof row);
        labels[2 * i] = p->item_run[i0 + i];
        labels[2 * i + 1] = b->status;
        notes[(size_t)i * NC] = crit_note(b->status);
    }
    /* differences beside the baseline run (--baseline, else the first): "(=)" within the floor, as summary.md */
    int base = n > 0 ? 0 : -1;
    for (int i = 0; o->baseline && i < n; i++)
        if (!strcmp(p->item_run[i0 + i], o->baseline)) base = i;
    tab_spec t = { all, NC, n, v, labels, 2, (const char *[]){ "run", "status" }, md, base, NULL, notes };
    tab_write(f, &t);
    free(notes);
    free(v);
    free(labels);
}

/* One table per scenario (the plan's items are grouped by scenario), each under its name. */
static void write_tables_text(FILE *f, const crit_opts *o, const crit_plan *p, const bisection *s, int md) {
    for (int i0 = 0, i1; i0 < p->nitems; i0 = i1) {
        for (i1 = i0 + 1; i1 < p->nitems && !strcmp(p->item_scenario[i1], p->item_scenario[i0]); i1++) continue;
        if (md) {
            fprintf(f, "## ");
            cli_md_text(f, p->item_scenario[i0]);
            fprintf(f, " (");
            cli_md_text(f, p->item_scenario_file[i0]);
            fprintf(f, ")\n\n");
        }
        if (md && i1 > i0) {
            const char *base = p->item_run[i0];
            for (int i = i0; o->baseline && i < i1; i++)
                if (!strcmp(p->item_run[i], o->baseline)) base = p->item_run[i];
            fprintf(f, "Percentages relative to run ");
            cli_md_text(f, base);
            fprintf(f, "; \"(=)\": within the metric's floor of it (the resolution for the speeds).\n\n");
        }
        else fprintf(f, "%s (%s):\n", p->item_scenario[i0], p->item_scenario_file[i0]);
        write_table(f, o, p, s, i0, i1, md);
    }
}

static int write_md(const crit_opts *o, const crit_plan *p, const bisection *s, ih_file_set *set) {
    FILE *f = ih_file_set_open(set, "critical.md");
    if (!f) return -1;
    fprintf(f, "# ihsim batch --critical-speed %g:%g --criterion %s --resolution %g\n\n", o->lo_kmh, o->hi_kmh,
            crit_names[o->criterion], o->res_kmh);
    fprintf(f, "The lowest entrance speed at which `%s` is true (bisection of %g..%g km/h to %g km/h; the critical "
               "speed is the bracket's upper end, \"not met at\" its lower end; \"below LO\": met already at LO, \"above HI\": "
               "not met up to HI, neither a critical speed; LTR and peak roll of the bracket's runs). "
               "Differences within a column's noise floor are shown as \"=\"; in **bold** the best of the column where "
               "it stands out of the floor. Run folders in critical.csv.\n\n",
            crit_keys[o->criterion], o->lo_kmh, o->hi_kmh, o->res_kmh);
    write_tables_text(f, o, p, s, 1);
    return 0;
}

static int write_tables(const crit_opts *o, const crit_plan *p, const bisection *s) {
    ih_file_set *set = NULL;
    if (ih_file_set_new(p->outdir, &cli_io, &set) != IH_OK) return -1;
    if (write_csv(o, p, s, set) != 0 || write_md(o, p, s, set) != 0) { ih_file_set_abort(set); return -1; }
    return ih_file_set_commit(set, NULL) == IH_OK ? 0 : -1;
}

int crit_execute(const crit_opts *o, const crit_plan *p) {
    bisection *s = calloc((size_t)(p->nitems > 0 ? p->nitems : 1), sizeof *s);
    crit_run *runs = calloc((size_t)(p->nitems > 0 ? p->nitems : 1), sizeof *runs);
    if (!s || !runs) { free(s); free(runs); return cli_error("batch", "out of memory") ? 3 : 3; }
    for (int i = 0; i < p->nitems; i++) {
        snprintf(s[i].status, sizeof s[i].status, "incomplete");
        if (ih_bracket_init(&s[i].br, o->lo_kmh, o->hi_kmh, 0, o->res_kmh) != IH_OK) s[i].failed = 1; /* crit_check refused it */
    }
    int ended = bisect_all(o, p, s, runs), stopped = ended == -1, forkfail = ended == -3, bad = 0;
    for (int i = 0; i < p->nitems; i++) bad += strcmp(s[i].status, "ok") != 0;
    int io = p->write_tables && write_tables(o, p, s) != 0;
    if (io) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    write_tables_text(stdout, o, p, s, 0);
    if (p->write_tables) printf("%s/critical.csv, %s/critical.md: %d bisections, %d without a critical speed\n", p->outdir, p->outdir,
                                p->nitems, bad);
    for (int i = 0; i < p->nitems; i++) { free(s[i].below.dir); free(s[i].above.dir); }
    free(s);
    free(runs);
    if (forkfail) fprintf(stderr, "ihsim: batch: the bisections not finished are incomplete; rerun to continue\n");
    return stopped ? 130 : io || forkfail ? 3 : bad ? 1 : 0;
}
