/* The critical-speed study of ihsim_study.h (`ihsim batch --critical-speed LO:HI`): a bisection
 * of the entrance speed per run of a plan, and its tables (OUTDIR/critical.csv, critical.md, the
 * console's text).
 * Invariants: every bisection runs LO first (without an amplitude: a fishhook finds its own by
 * its SIS pre-run, once per suspension and vehicle), then HI and the midpoints with that
 * amplitude (steer.amplitude_deg, as ihsim sweep passes it), so batch and sweep over LO:HI:HI-LO
 * run the same speeds and find the same bracket (the speeds are ih_bracket's, step 0); the
 * speeds are run as "%.4f" and bisected unrounded, as sweep does; a bisection ends when above -
 * below <= resolution, after at most ih_bracket_max_runs runs; all bisections advance together,
 * one round at a time, the client running each round; a run counts only from a folder whose
 * MANIFEST is complete and whose summary carries the run's inputs fingerprint, so a resumed or
 * merged study replays the bisections from the folders, and the same plan gives the same tables
 * whoever ran the runs; the tables are committed as one set with OUTDIR/MANIFEST; nothing here
 * forks, touches signals or prints. */
#define _GNU_SOURCE
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "study/plan.h"


static const char *const crit_names[] = { "lift", "height", "rollover" };
static const char *const crit_keys[] = { "two_wheel_lift", "two_wheel_lift_height", "rollover" };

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

/* The status of a summary for a run of fingerprint fp: its own (valid 1: ok or solver_failure,
 * which still tells whether the criterion was met, as in sweep), bad_input, stale or no_result. */
static void judge(json_t *s, const char *fp, const char *flagkey, crit_result *out) {
    json_t *sfp = json_object_get(s, "inputs_fingerprint"), *st = json_object_get(s, "status"), *flag = json_object_get(s, flagkey);
    const char *sts = json_is_string(st) ? json_string_value(st) : "";
    if (!fp[0] && !strcmp(sts, "bad_input")) /* the inputs did not load: no fingerprint on either side */
        snprintf(out->status, sizeof out->status, "bad_input");
    else if (!json_is_string(sfp) || strcmp(json_string_value(sfp), fp) != 0 || !fp[0])
        snprintf(out->status, sizeof out->status, "stale");
    else if ((strcmp(sts, "ok") && strcmp(sts, "solver_failure")) || !json_is_boolean(flag))
        snprintf(out->status, sizeof out->status, "%.31s", sts[0] ? sts : "no_result");
    else {
        out->valid = 1;
        out->met = json_is_true(flag);
        snprintf(out->status, sizeof out->status, "%s", sts);
    }
}

/* The run's summary, if its folder holds this plan's result, with the criterion's flag. */
static void read_run(const plan_run *r, int exit_status, ih_criterion c, crit_result *out) {
    memset(out, 0, sizeof *out);
    snprintf(out->status, sizeof out->status, "missing");
    json_t *s = st_load_summary(r->dir);
    if (!s) { if (exit_status == 3) snprintf(out->status, sizeof out->status, "io_error"); return; }
    judge(s, r->fingerprint, crit_keys[c], out);
    out->ltr = num(s, "ltr_max");
    out->roll_deg = num(s, "roll_max_deg");
    out->ay_mps2 = num(s, "ay_max_mps2");
    out->amp_deg = num(s, "fishhook_amplitude_deg");
    json_decref(s);
}

/* ---------------------------------------------------------------- bisections */

typedef struct side { double v_kmh; char *dir; crit_result res; } side;

typedef struct bisection {
    ih_bracket br;           /* the speeds (km/h): LO, HI, then the midpoints */
    int failed;              /* a run without a result ended it (status names that run's) */
    char status[32];         /* at the end: ok, met_at_lo, not_met_up_to_hi, or the failing run's status */
    char amp[64];            /* steer.amplitude_deg=... from the LO run ("" without) */
    double amp_deg;
    int runs;
    side below, above;       /* the bracket: criterion not met / met */
} bisection;

struct ih_critical_study {
    const ih_plan *plan;
    ih_critical_study_def def;
    char *baseline;
    bisection *s;
    ih_plan *round;          /* the last round's runs (next), item of each in round_item */
    int *round_item;
};

static const char *const state_status[] = { "incomplete", "ok", "met_at_lo", "not_met_up_to_hi" }; /* of ih_bracket_state */

static int running(const bisection *s) { return !s->failed && s->br.state == IH_BRACKET_RUNNING; }

static double next_speed(const bisection *s) {
    double v = NAN;
    ih_bracket_next(&s->br, &v);
    return v;
}

/* The bisection after its run r at speed v (the run's folder read). */
static void step(ih_criterion c, bisection *s, double v, const plan_run *r, int exit_status) {
    crit_result res;
    read_run(r, exit_status, c, &res);
    int first = s->runs++ == 0;
    if (!res.valid) { s->failed = 1; snprintf(s->status, sizeof s->status, "%s", res.status); return; }
    if (first && isfinite(res.amp_deg)) {
        s->amp_deg = res.amp_deg;
        snprintf(s->amp, sizeof s->amp, "steer.amplitude_deg=%.6f", res.amp_deg);
    }
    side *d = res.met ? &s->above : &s->below;
    free(d->dir);
    d->v_kmh = v;
    d->dir = strdup(r->dir);
    d->res = res;
    ih_bracket_report(&s->br, v, res.met);
    if (s->br.state != IH_BRACKET_RUNNING) snprintf(s->status, sizeof s->status, "%s", state_status[s->br.state]);
}

ih_critical_study_def ih_critical_study_default_def(void) {
    ih_critical_study_def d;
    memset(&d, 0, sizeof d);
    d.size = sizeof d;
    d.lo_kmh = d.hi_kmh = NAN;
    d.resolution_kmh = 0.5;
    d.criterion = IH_CRITERION_LIFT;
    return d;
}

/* The bounds of def (as `ihsim batch --critical-speed` states them) and the plan's runs. */
static ih_status check_def(const ih_plan *p, const ih_critical_study_def *d) {
    double range = d->hi_kmh - d->lo_kmh, res = d->resolution_kmh;
    if (!(d->lo_kmh >= 0) || !(d->hi_kmh > d->lo_kmh) || !(d->hi_kmh <= 360)) {
        ih_set_error("critical speed: lo_kmh %g, hi_kmh %g (valid: 0 <= lo < hi <= 360)", d->lo_kmh, d->hi_kmh);
        return IH_ERR_INPUT;
    }
    if (!isfinite(res) || !(res >= IH_CRITICAL_STUDY_MIN_RES_KMH) || !(res < range) || res < IH_BRACKET_MIN_REL * range) {
        ih_set_error("critical speed: resolution_kmh %g (valid: %g <= resolution < hi - lo = %g km/h)", res,
                     fmax(IH_CRITICAL_STUDY_MIN_RES_KMH, IH_BRACKET_MIN_REL * range), range);
        return IH_ERR_INPUT;
    }
    if ((unsigned)d->criterion > IH_CRITERION_ROLLOVER) {
        ih_set_error("critical speed: criterion %d (valid: 0 lift, 1 height, 2 rollover)", (int)d->criterion);
        return IH_ERR_INPUT;
    }
    ih_bracket b;
    long long runs = ih_bracket_init(&b, d->lo_kmh, d->hi_kmh, 0, res) == IH_OK ? (long long)p->nruns * ih_bracket_max_runs(&b) : 0;
    if (runs > IH_PLAN_MAX_RUNS) {
        ih_set_error("critical speed: %d bisections of up to %d runs are %lld runs (valid: at most %d): fewer files or values, "
                     "or a coarser resolution", p->nruns, ih_bracket_max_runs(&b), runs, IH_PLAN_MAX_RUNS);
        return IH_ERR_INPUT;
    }
    for (int i = 0; i < p->nruns; i++)
        if (p->runs[i].model && ih_model_scenario(p->runs[i].model)->model != IH_MODEL_HANDLING) {
            ih_set_error("critical speed: %s is a ride scenario (valid: a handling scenario, e.g. scenarios/fishhook.ini)",
                         p->scen[p->runs[i].scen]);
            return IH_ERR_INPUT;
        }
    return IH_OK;
}

ih_status ih_critical_study_create(const ih_plan *p, const ih_critical_study_def *def, ih_critical_study **out) {
    if (!out || !p || !def) { ih_set_error("ih_critical_study_create: %s is NULL", !out ? "out" : !p ? "plan" : "def"); if (out) *out = NULL; return IH_ERR_INPUT; }
    *out = NULL;
    if (ih_check_size("ih_critical_study_create", "def->size", def->size, sizeof *def) != IH_OK) return IH_ERR_INPUT;
    ih_status st = check_def(p, def);
    if (st != IH_OK) return st;
    ih_critical_study *s = calloc(1, sizeof *s);
    if (!s || !(s->s = calloc((size_t)(p->nruns > 0 ? p->nruns : 1), sizeof *s->s)) || (def->baseline && !(s->baseline = strdup(def->baseline)))) {
        ih_critical_study_free(s);
        ih_set_error("ih_critical_study_create: out of memory");
        return IH_ERR_IO;
    }
    s->plan = p;
    s->def = *def;
    s->def.baseline = s->baseline;
    for (int i = 0; i < p->nruns; i++) {
        snprintf(s->s[i].status, sizeof s->s[i].status, "incomplete");
        if (ih_bracket_init(&s->s[i].br, def->lo_kmh, def->hi_kmh, 0, def->resolution_kmh) != IH_OK) s->s[i].failed = 1;
    }
    *out = s;
    return IH_OK;
}

void ih_critical_study_free(ih_critical_study *s) {
    if (!s) return;
    for (int i = 0; s->s && i < s->plan->nruns; i++) { free(s->s[i].below.dir); free(s->s[i].above.dir); }
    free(s->s);
    free(s->baseline);
    ih_plan_free(s->round);
    free(s->round_item);
    free(s);
}

/* The variant of item i at its next speed: its speed, its amplitude after the first run. */
typedef struct variant_sets { char speed[64], amp[64], suffix[64]; const char *sets[2]; } variant_sets;

static ih_plan_variant variant(const bisection *b, int item, variant_sets *w) {
    double v = next_speed(b);
    snprintf(w->speed, sizeof w->speed, "scenario.speed_kmh=%.4f", v);
    snprintf(w->amp, sizeof w->amp, "%s", b->runs == 0 ? "" : b->amp);
    snprintf(w->suffix, sizeof w->suffix, "__scenario.speed_kmh=%.4f", v);
    w->sets[0] = w->speed;
    w->sets[1] = w->amp;
    return (ih_plan_variant){ sizeof(ih_plan_variant), item, w->sets, 2, w->suffix };
}

ih_status ih_critical_study_next(ih_critical_study *s, const ih_plan **round) {
    if (!s || !round) { ih_set_error("ih_critical_study_next: %s is NULL", !s ? "study" : "round"); return IH_ERR_INPUT; }
    *round = NULL;
    ih_plan_free(s->round);
    s->round = NULL;
    int nitems = s->plan->nruns, n = 0;
    ih_plan_variant *v = calloc((size_t)(nitems > 0 ? nitems : 1), sizeof *v);
    variant_sets *w = calloc((size_t)(nitems > 0 ? nitems : 1), sizeof *w);
    int *item = realloc(s->round_item, sizeof *item * (size_t)(nitems > 0 ? nitems : 1));
    if (item) s->round_item = item;
    if (!v || !w || !item) { free(v); free(w); ih_set_error("ih_critical_study_next: out of memory"); return IH_ERR_IO; }
    for (int i = 0; i < nitems; i++)
        if (running(&s->s[i])) { item[n] = i; v[n] = variant(&s->s[i], i, &w[n]); n++; }
    ih_status st = n > 0 ? ih_plan_variants(s->plan, v, n, &s->round) : IH_OK;
    free(v);
    free(w);
    *round = s->round;
    return st;
}

ih_status ih_critical_study_take(ih_critical_study *s, const int *exit_status) {
    if (!s || !s->round) { ih_set_error("ih_critical_study_take: %s", !s ? "study is NULL" : "no round to take (ih_critical_study_next)"); return IH_ERR_INPUT; }
    for (int k = 0; k < s->round->nruns; k++) {
        bisection *b = &s->s[s->round_item[k]];
        step(s->def.criterion, b, next_speed(b), &s->round->runs[k], exit_status ? exit_status[k] : 0);
    }
    ih_plan_free(s->round);
    s->round = NULL;
    return IH_OK;
}

/* Only a bracket is a critical speed: met at LO says "below LO", not LO's number. */
static double crit_speed(const bisection *s) { return !strcmp(s->status, "ok") ? s->above.v_kmh : NAN; }

int ih_critical_study_not_found(const ih_critical_study *s) {
    if (!s) return -1;
    int bad = 0;
    for (int i = 0; i < s->plan->nruns; i++) bad += strcmp(s->s[i].status, "ok") != 0;
    return bad;
}

/* ---------------------------------------------------------------- tables */

static const char *rel(const ih_plan *p, const char *dir) {
    size_t n = strlen(p->outdir);
    if (!dir) return "";
    return !strncmp(dir, p->outdir, n) && dir[n] == '/' ? dir + n + 1 : dir;
}

static void csv_num(FILE *f, double v) { if (isfinite(v)) fprintf(f, ",%.9g", v); else fputc(',', f); }

static const char *item_scenario(const ih_critical_study *s, int i) { return s->plan->scen_name[s->plan->runs[i].scen]; }
static const char *item_file(const ih_critical_study *s, int i) { return s->plan->scen[s->plan->runs[i].scen]; }
static const char *item_run(const ih_critical_study *s, int i) { return s->plan->runs[i].name; }

static void csv_row(FILE *f, const ih_critical_study *s, int i) {
    const bisection *b = &s->s[i];
    ih_csv_cell(f, item_scenario(s, i));
    fputc(',', f);
    ih_csv_cell(f, item_run(s, i));
    fprintf(f, ",%s,", crit_names[s->def.criterion]);
    ih_csv_cell(f, b->status); /* a failing run's, from its folder: quoted */
    csv_num(f, crit_speed(b));
    csv_num(f, b->below.dir ? b->below.v_kmh : NAN);
    csv_num(f, b->above.dir ? b->above.v_kmh : NAN);
    csv_num(f, s->def.resolution_kmh);
    csv_num(f, b->amp[0] ? b->amp_deg : NAN);
    fprintf(f, ",%d", b->runs);
    csv_num(f, b->below.dir ? b->below.res.ltr : NAN);
    csv_num(f, b->above.dir ? b->above.res.ltr : NAN);
    csv_num(f, b->below.dir ? b->below.res.roll_deg : NAN);
    csv_num(f, b->above.dir ? b->above.res.roll_deg : NAN);
    csv_num(f, b->below.dir ? b->below.res.ay_mps2 : NAN);
    csv_num(f, b->above.dir ? b->above.res.ay_mps2 : NAN);
    fputc(',', f);
    ih_csv_cell(f, rel(s->plan, b->below.dir));
    fputc(',', f);
    ih_csv_cell(f, rel(s->plan, b->above.dir));
    fputc('\n', f);
}

static void write_csv(FILE *f, const ih_critical_study *s) {
    fprintf(f, "scenario,run,criterion,status,critical_speed_kmh,below_kmh,above_kmh,resolution_kmh,amplitude_deg,runs,"
               "ltr_below,ltr_above,roll_max_below_deg,roll_max_above_deg,ay_max_below_mps2,ay_max_above_mps2,run_below,run_above\n");
    for (int i = 0; i < s->plan->nruns; i++) csv_row(f, s, i);
}

/* The item of i0..i1-1 the differences refer to: the one the baseline names (a run's name, else,
 * as summary.md's --baseline, the first of the suspension's folder name), else i0. */
static int base_item(const ih_critical_study *s, int i0, int i1) {
    const char *b = s->def.baseline;
    for (int i = i0; b && i < i1; i++)
        if (!strcmp(item_run(s, i), b)) return i;
    for (int i = i0; b && i < i1; i++)
        if (!strcmp(ih_plan_suspension_name(s->plan, s->plan->runs[i].susp), b)) return i;
    return i0;
}

/* The table of one scenario, items i0..i1-1 (md: markdown, else the console's aligned text). */
static void write_table(FILE *f, const ih_critical_study *s, int i0, int i1, int md) {
    enum { NC = 6 };
    ih_table_metric all[NC];
    ih_table_critical_columns(all, NC, s->def.resolution_kmh);
    int n = i1 - i0;
    double *v = malloc(sizeof *v * (size_t)(n > 0 ? n : 1) * NC);
    const char **labels = malloc(sizeof *labels * (size_t)(n > 0 ? n : 1) * 2);
    const char **notes = calloc((size_t)(n > 0 ? n : 1) * NC, sizeof *notes);
    if (!v || !labels || !notes) { free(v); free(labels); free(notes); return; }
    for (int i = 0; i < n; i++) {
        const bisection *b = &s->s[i0 + i];
        double row[NC] = { crit_speed(b), b->below.dir ? b->below.v_kmh : NAN, b->below.dir ? b->below.res.ltr : NAN,
                           b->above.dir ? b->above.res.ltr : NAN, b->below.dir ? b->below.res.roll_deg : NAN,
                           b->above.dir ? b->above.res.roll_deg : NAN };
        memcpy(v + (size_t)i * NC, row, sizeof row);
        labels[2 * i] = item_run(s, i0 + i);
        labels[2 * i + 1] = b->status;
        notes[(size_t)i * NC] = ih_table_critical_note(b->status);
    }
    /* differences beside the baseline run (baseline, else the first): "(=)" within the floor, as summary.md */
    int base = n > 0 ? base_item(s, i0, i1) - i0 : -1;
    ih_table_spec t = { all, NC, n, v, labels, 2, (const char *[]){ "run", "status" }, md, base, NULL, notes };
    ih_table_write(f, &t);
    free(notes);
    free(v);
    free(labels);
}

static void md_heading(FILE *f, const ih_critical_study *s, int i0, int i1) {
    fprintf(f, "## ");
    ih_md_text(f, item_scenario(s, i0));
    fprintf(f, " (");
    ih_md_text(f, item_file(s, i0));
    fprintf(f, ")\n\n");
    const char *base = item_run(s, base_item(s, i0, i1));
    fprintf(f, "Percentages relative to run ");
    ih_md_text(f, base);
    fprintf(f, "; \"(=)\": within the metric's floor of it (the resolution for the speeds).\n\n");
}

/* One table per scenario (the plan's items are grouped by scenario), each under its name. */
static void write_tables_text(FILE *f, const ih_critical_study *s, int md) {
    int n = s->plan->nruns;
    for (int i0 = 0, i1; i0 < n; i0 = i1) {
        for (i1 = i0 + 1; i1 < n && !strcmp(item_scenario(s, i1), item_scenario(s, i0)); i1++) continue;
        if (md) md_heading(f, s, i0, i1);
        else fprintf(f, "%s (%s):\n", item_scenario(s, i0), item_file(s, i0));
        write_table(f, s, i0, i1, md);
    }
}

static void write_md(FILE *f, const ih_critical_study *s) {
    const ih_critical_study_def *o = &s->def;
    fprintf(f, "# ihsim batch --critical-speed %g:%g --criterion %s --resolution %g\n\n", o->lo_kmh, o->hi_kmh,
            crit_names[o->criterion], o->resolution_kmh);
    fprintf(f, "The lowest entrance speed at which `%s` is true (bisection of %g..%g km/h to %g km/h; the critical "
               "speed is the bracket's upper end, \"not met at\" its lower end; \"below LO\": met already at LO, \"above HI\": "
               "not met up to HI, neither a critical speed; LTR and peak roll of the bracket's runs). "
               "Differences within a column's noise floor are shown as \"=\"; in **bold** the best of the column where "
               "it stands out of the floor. Run folders in critical.csv.\n\n",
            crit_keys[o->criterion], o->lo_kmh, o->hi_kmh, o->resolution_kmh);
    write_tables_text(f, s, 1);
}

ih_status ih_critical_study_write(const ih_critical_study *s, const ih_io_hooks *hooks) {
    if (!s) { ih_set_error("ih_critical_study_write: study is NULL"); return IH_ERR_INPUT; }
    static const ih_io_hooks none = { sizeof(ih_io_hooks), NULL, NULL, 0 };
    ih_file_set *set = NULL;
    ih_status st = ih_file_set_new(s->plan->outdir, hooks ? hooks : &none, &set);
    if (st != IH_OK) return st;
    FILE *csv = ih_file_set_open(set, "critical.csv"), *md = csv ? ih_file_set_open(set, "critical.md") : NULL;
    if (!md) { ih_file_set_abort(set); return IH_ERR_IO; }
    write_csv(csv, s);
    write_md(md, s);
    return ih_file_set_commit(set, NULL);
}

ih_status ih_critical_study_text(const ih_critical_study *s, int csv, char **text) {
    if (!s || !text) { ih_set_error("ih_critical_study_text: %s is NULL", !s ? "study" : "text"); return IH_ERR_INPUT; }
    size_t n = 0;
    FILE *f = open_memstream(text, &n);
    if (!f) { *text = NULL; ih_set_error("ih_critical_study_text: out of memory"); return IH_ERR_IO; }
    if (csv) write_csv(f, s);
    else write_tables_text(f, s, 0);
    if (fclose(f) != 0) { free(*text); *text = NULL; ih_set_error("ih_critical_study_text: out of memory"); return IH_ERR_IO; }
    return IH_OK;
}
