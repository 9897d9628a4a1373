/* Batch execution of ihsim_study.h: one run of a plan into its folder, and the tables of a
 * plan's folders (OUTDIR/summary.csv, summary.md, timing.csv), as `ihsim batch` writes them.
 * Invariants: a run's files are committed as a set under its folder's lock, so an interrupted
 * batch leaves every finished run intact; a run that produced no summary of its own gets one
 * that says why (status, message, fingerprint); a table row takes a run's numbers only from a
 * committed summary.json carrying the run's inputs fingerprint ("stale" otherwise, "missing"
 * without one), so --merge over shards gives the tables of one batch; the tables hold no
 * wall-clock figure (those go to timing.csv), so the same folders give byte-identical
 * summary.csv and summary.md whoever ran them, in whatever order; nothing here forks, touches
 * signals or prints: messages go to ih_last_error. */
#define _GNU_SOURCE
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "study/plan.h"

#define MAX_KEYS 96

/* ---------------------------------------------------------------- one run */

static const ih_io_hooks *hooks_or_none(const ih_io_hooks *h) {
    static const ih_io_hooks none = { sizeof(ih_io_hooks), NULL, NULL, 0 };
    return h ? h : &none;
}

static ih_status write_failure(const plan_run *r, const char *status, const char *msg, const ih_io_hooks *hooks) {
    int lock = ih_dir_lock(r->dir);
    if (lock < 0) return IH_ERR_IO;
    ih_file_set *set = NULL;
    FILE *f = ih_file_set_new(r->dir, hooks_or_none(hooks), &set) == IH_OK ? ih_file_set_open(set, "summary.json") : NULL;
    if (!f) { ih_file_set_abort(set); ih_dir_unlock(lock); return IH_ERR_IO; }
    json_t *j = json_object();
    json_object_set_new(j, "status", json_string(status));
    json_object_set_new(j, "end_reason", json_string("not started"));
    json_object_set_new(j, "message", json_string(msg));
    json_object_set_new(j, "inputs_fingerprint", json_string(r->fingerprint));
    if (json_dumpf(j, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_ENSURE_ASCII) == 0) fputc('\n', f);
    json_decref(j);
    ih_status st = ih_file_set_commit(set, NULL);
    ih_dir_unlock(lock);
    return st;
}

ih_status ih_batch_run_failed(const ih_plan *p, int i, const char *status, const char *message, const ih_io_hooks *hooks) {
    if (!p || i < 0 || i >= p->nruns || !status || !message) {
        ih_set_error("ih_batch_run_failed: %s", !p ? "plan is NULL" : !status || !message ? "status or message is NULL" : "run index out of range");
        return IH_ERR_INPUT;
    }
    return write_failure(&p->runs[i], status, message, hooks);
}

/* The run from its loaded model, or (inputs that did not load for the plan) loaded again, which
 * says why (or runs it, if its files have been mended since). */
static ih_status run_one(const ih_plan *p, const plan_run *r, const ih_run_options *o, double sis_deg, ih_summary *m) {
    if (r->model) { /* loaded by the plan: no file is read again */
        /* a shared pre-run's result into the cache, keyed by this run's model: taken only if its
         * own SIS inputs are exactly those (else it runs its own) */
        if (isfinite(sis_deg)) ih_model_sis_put(r->model, sis_deg);
        return ih_model_run(r->model, o, m);
    }
    ih_model *model = NULL;
    ih_status st = ih_model_load(p->scen[r->scen], (const char *const *)r->sets, r->nsets, &model);
    if (st == IH_OK) st = ih_model_run(model, o, m);
    ih_model_free(model);
    return st;
}

ih_status ih_batch_run(const ih_plan *p, int i, const ih_run_options *options, double sis_deg) {
    if (!p || i < 0 || i >= p->nruns) { ih_set_error("ih_batch_run: %s", !p ? "plan is NULL" : "run index out of range"); return IH_ERR_INPUT; }
    ih_run_options o = options ? *options : ih_run_default_options();
    if (o.size != sizeof o) return ih_check_size("ih_batch_run", "options->size", o.size, sizeof o);
    const plan_run *r = &p->runs[i];
    if (ih_mkdirs(r->dir) != IH_OK) return IH_ERR_IO;
    o.outdir = r->dir;
    o.tags = r->tags;
    ih_summary m;
    memset(&m, 0, sizeof m);
    ih_status st = run_one(p, r, &o, sis_deg, &m);
    if (st != IH_OK && (!m.end_reason[0] || st == IH_ERR_IO)) { /* no summary of its own: say why, keep the reason */
        char *why = strdup(ih_last_error());
        const ih_io_hooks h = { sizeof h, o.on_temp, o.user, o.fsync };
        write_failure(r, st == IH_ERR_INPUT ? "bad_input" : st == IH_ERR_IO ? "io_error" : "solver_failure", why ? why : "", &h);
        ih_set_error("%s", why ? why : "out of memory");
        free(why);
    }
    return st;
}

/* ---------------------------------------------------------------- shared SIS pre-runs */

/* The key of run i's SIS pre-run, or 0 with *key untouched: it makes none, does not load, or
 * resume reuses its folder. */
static int sis_key_of(const ih_plan *p, int i, int resume, unsigned long long *key) {
    const plan_run *r = &p->runs[i];
    if (!r->model || (resume && ih_plan_run_done(p, i))) return 0;
    return ih_model_sis_key(r->model, key);
}

/* Groups of runs by their pre-run's key, in the order of each group's first run; then only the
 * groups of two or more runs kept, renumbered in that order (the others' runs make their own). */
ih_status ih_batch_sis_groups(const ih_plan *p, int resume, int *group, int *lead, int *ngroups) {
    if (!p || !group || !ngroups) { ih_set_error("ih_batch_sis_groups: %s is NULL", !p ? "plan" : !group ? "group" : "ngroups"); return IH_ERR_INPUT; }
    int n = p->nruns > 0 ? p->nruns : 1, ng = 0, nshared = 0;
    unsigned long long *key = calloc((size_t)n, sizeof *key);
    int *first = calloc((size_t)n, sizeof *first), *users = calloc((size_t)n, sizeof *users);
    if (!key || !first || !users) { free(key); free(first); free(users); ih_set_error("ih_batch_sis_groups: out of memory"); return IH_ERR_IO; }
    for (int i = 0; i < p->nruns; i++) {
        unsigned long long k;
        group[i] = -1;
        if (!sis_key_of(p, i, resume, &k)) continue;
        int g = 0;
        while (g < ng && key[g] != k) g++;
        if (g == ng) key[ng] = k, first[ng++] = i;
        users[g]++;
        group[i] = g;
    }
    for (int g = 0; g < ng; g++) { /* users[g] becomes the shared number, -1 for a group of one */
        int shared = users[g] >= 2 ? nshared++ : -1;
        if (shared >= 0 && lead) lead[shared] = first[g];
        users[g] = shared;
    }
    for (int i = 0; i < p->nruns; i++) group[i] = group[i] >= 0 ? users[group[i]] : -1;
    *ngroups = nshared;
    free(key); free(first); free(users);
    return IH_OK;
}

/* ---------------------------------------------------------------- the table */

typedef struct row {
    char status[32], end_reason[64], model[16], message[1024], fingerprint[20];
    double v[MAX_KEYS];
    int has[MAX_KEYS];
    double wall_s, rtf;
} row;

struct ih_batch_table {
    const ih_plan *plan;
    char key[MAX_KEYS][64];
    int nkey;
    row *rows;
};

static int key_find(const ih_batch_table *t, const char *k) {
    for (int i = 0; i < t->nkey; i++)
        if (!strcmp(t->key[i], k)) return i;
    return -1;
}

/* The column of key k, added when new (-1 past MAX_KEYS). */
static int key_index(ih_batch_table *t, const char *k) {
    int i = key_find(t, k);
    if (i >= 0 || t->nkey == MAX_KEYS) return i;
    snprintf(t->key[t->nkey], sizeof t->key[0], "%.63s", k);
    return t->nkey++;
}

static const char *jstr(json_t *o, const char *key) {
    json_t *v = json_object_get(o, key);
    return json_is_string(v) ? json_string_value(v) : "";
}

/* A folder without this plan's summary: io_error (its run could not write it), stale (an older
 * ihsim's format), else missing. */
static void no_summary(row *w, const plan_run *r, int exit_status) {
    if (exit_status == 3) {
        snprintf(w->status, sizeof w->status, "io_error");
        snprintf(w->message, sizeof w->message, "the run could not write its folder (the reason was printed when it happened)");
    } else if (ih_manifest_older(r->dir)) {
        snprintf(w->status, sizeof w->status, "stale");
        snprintf(w->message, sizeof w->message, "written by an older ihsim (MANIFEST format 1): rerun it (--resume runs it again)");
    }
}

/* The numbers and booleans at the top level of a summary (by key), and its timing. */
static void take_numbers(ih_batch_table *t, row *w, json_t *s) {
    const char *k;
    json_t *v;
    json_object_foreach(s, k, v) {
        if (json_is_null(v)) key_index(t, k); /* a figure the run has not got (no failure time): an empty cell */
        if (!json_is_number(v) && !json_is_boolean(v)) continue;
        int i = key_index(t, k);
        if (i < 0) continue;
        w->has[i] = 1;
        w->v[i] = json_is_boolean(v) ? (json_is_true(v) ? 1.0 : 0.0) : json_number_value(v);
    }
    json_t *tm = json_object_get(s, "timing");
    if (json_is_number(json_object_get(tm, "wall_s"))) w->wall_s = json_number_value(json_object_get(tm, "wall_s"));
    if (json_is_number(json_object_get(tm, "realtime_factor"))) w->rtf = json_number_value(json_object_get(tm, "realtime_factor"));
}

/* Run r's row from its summary.json: "stale" when the folder holds another plan's result,
 * "missing" when it holds none. */
static void read_row(ih_batch_table *t, row *w, const plan_run *r, int exit_status) {
    snprintf(w->status, sizeof w->status, "missing");
    w->wall_s = w->rtf = NAN;
    json_t *s = st_load_summary(r->dir);
    if (!s) { no_summary(w, r, exit_status); return; }
    snprintf(w->fingerprint, sizeof w->fingerprint, "%s", jstr(s, "inputs_fingerprint"));
    snprintf(w->status, sizeof w->status, "%s", jstr(s, "status"));
    snprintf(w->end_reason, sizeof w->end_reason, "%s", jstr(s, "end_reason"));
    snprintf(w->model, sizeof w->model, "%s", jstr(s, "model")[0] ? jstr(s, "model") : "ride");
    snprintf(w->message, sizeof w->message, "%s", jstr(s, "message"));
    if (strcmp(w->fingerprint, r->fingerprint) != 0 || !r->fingerprint[0]) {
        if (r->fingerprint[0] || strcmp(w->status, "bad_input") != 0) {
            snprintf(w->status, sizeof w->status, "stale");
            snprintf(w->message, sizeof w->message, "the folder holds results of other inputs (rerun without --merge)");
        }
    } else take_numbers(t, w, s);
    json_decref(s);
}

ih_status ih_batch_table_read(const ih_plan *p, const int *exit_status, ih_batch_table **out) {
    if (!out || !p) { ih_set_error("ih_batch_table_read: %s is NULL", !p ? "plan" : "out"); if (out) *out = NULL; return IH_ERR_INPUT; }
    *out = NULL;
    ih_batch_table *t = calloc(1, sizeof *t);
    if (!t || !(t->rows = calloc((size_t)(p->nruns > 0 ? p->nruns : 1), sizeof *t->rows))) {
        free(t);
        ih_set_error("ih_batch_table_read: out of memory");
        return IH_ERR_IO;
    }
    t->plan = p;
    for (int r = 0; r < p->nruns; r++) read_row(t, &t->rows[r], &p->runs[r], exit_status ? exit_status[r] : 0);
    *out = t;
    return IH_OK;
}

int ih_batch_table_count(const ih_batch_table *t) { return t ? t->plan->nruns : 0; }

const char *ih_batch_table_status(const ih_batch_table *t, int i) {
    return t && i >= 0 && i < t->plan->nruns ? t->rows[i].status : NULL;
}

const char *ih_batch_table_message(const ih_batch_table *t, int i) {
    return t && i >= 0 && i < t->plan->nruns ? t->rows[i].message : NULL;
}

int ih_batch_table_not_ok(const ih_batch_table *t) {
    if (!t) return -1;
    int bad = 0;
    for (int r = 0; r < t->plan->nruns; r++) bad += strcmp(t->rows[r].status, "ok") != 0;
    return bad;
}

void ih_batch_table_free(ih_batch_table *t) {
    if (!t) return;
    free(t->rows);
    free(t);
}

/* ---------------------------------------------------------------- summary.csv, timing.csv */

static const char *susp_label(const ih_plan *p, const plan_run *r) { return ih_plan_suspension_name(p, r->susp); }

static void write_csv(FILE *f, const ih_batch_table *t) {
    const ih_plan *p = t->plan;
    fprintf(f, "scenario,suspension,run");
    for (int k = 0; k < p->nvary; k++) { fputc(',', f); ih_csv_cell(f, p->vary_key[k]); }
    fprintf(f, ",status,end_reason,message,inputs_fingerprint");
    for (int i = 0; i < t->nkey; i++) { fputc(',', f); ih_csv_cell(f, t->key[i]); } /* read from the folders: quoted */
    fprintf(f, "\n");
    for (int r = 0; r < p->nruns; r++) {
        const plan_run *it = &p->runs[r];
        const row *w = &t->rows[r];
        ih_csv_cell(f, p->scen_name[it->scen]);
        fputc(',', f);
        ih_csv_cell(f, susp_label(p, it));
        fputc(',', f);
        ih_csv_cell(f, it->name);
        for (int k = 0; k < p->nvary; k++) { fputc(',', f); ih_csv_cell(f, p->vary_val[k][it->value[k]]); }
        fputc(',', f);
        ih_csv_cell(f, w->status);
        fputc(',', f);
        ih_csv_cell(f, w->end_reason);
        fputc(',', f);
        ih_csv_cell(f, w->message);
        fputc(',', f);
        ih_csv_cell(f, w->fingerprint);
        for (int i = 0; i < t->nkey; i++)
            if (w->has[i]) fprintf(f, ",%.9g", w->v[i]);
            else fprintf(f, ",");
        fprintf(f, "\n");
    }
}

/* Wall-clock figures, which differ from run to run: beside the tables, not in them. */
static void write_timing(FILE *f, const ih_batch_table *t) {
    const ih_plan *p = t->plan;
    fprintf(f, "scenario,run,wall_s,realtime_factor\n");
    for (int r = 0; r < p->nruns; r++) {
        ih_csv_cell(f, p->scen_name[p->runs[r].scen]);
        fputc(',', f);
        ih_csv_cell(f, p->runs[r].name);
        fprintf(f, ",%.6g,%.6g\n", t->rows[r].wall_s, t->rows[r].rtf);
    }
}

/* ---------------------------------------------------------------- summary.md */

static int find_baseline(const ih_plan *p, const char *baseline, int sc) {
    for (int r = 0; r < p->nruns; r++) {
        if (p->runs[r].scen != sc) continue;
        if (!baseline || !strcmp(susp_label(p, &p->runs[r]), baseline)) return r;
    }
    return -1;
}

/* The deciding metrics (table.c) that some run of scenario sc has: their columns and keys. */
static int md_columns(const ih_batch_table *t, int sc, ih_table_metric *cols, int *idx, int max) {
    const ih_plan *p = t->plan;
    int handling = 0, nc = 0;
    for (int r = 0; r < p->nruns; r++) handling |= p->runs[r].scen == sc && !strcmp(t->rows[r].model, "handling");
    const char *const *list = ih_table_deciding(handling);
    for (int m = 0; list[m] && nc < max; m++) {
        int i = key_find(t, list[m]), any = 0;
        for (int r = 0; r < p->nruns && i >= 0; r++) any |= p->runs[r].scen == sc && t->rows[r].has[i] && !isnan(t->rows[r].v[i]);
        if (any) { idx[nc] = i; cols[nc++] = *ih_table_metric_find(list[m]); }
    }
    return nc;
}

static void md_heading(FILE *f, const ih_plan *p, int sc, int base) {
    fprintf(f, "## ");
    ih_md_text(f, p->scen_name[sc]);
    fprintf(f, " (");
    ih_md_text(f, p->scen[sc]);
    fprintf(f, ")\n\n");
    if (base >= 0) { /* the run's name and path as the user wrote them: neutralised (ih_md_text) */
        fprintf(f, "Percentages relative to run ");
        ih_md_text(f, p->runs[base].name);
        fprintf(f, " (");
        ih_md_text(f, p->runs[base].susp >= 0 ? p->susp[p->runs[base].susp] : "the scenario's own suspension");
        fprintf(f, "); \"(=)\": within the metric's noise floor of it.");
    }
    fprintf(f, " In **bold**: the best value of a column among the ok runs, where it stands out of the noise floor.\n\n");
}

/* A scenario's table (table.c: the deciding metrics with units, directions and noise floors): the
 * runs of the scenario in plan order, bold and "=" from the floors, percentages of the baseline. */
static void md_scenario(FILE *f, const ih_batch_table *t, const char *baseline, int sc) {
    const ih_plan *p = t->plan;
    ih_table_metric cols[32];
    int idx[32], n = 0, bpos = -1, base = find_baseline(p, baseline, sc);
    int nc = md_columns(t, sc, cols, idx, 32);
    double *v = calloc((size_t)p->nruns * (size_t)(nc ? nc : 1), sizeof *v);
    const char **labels = calloc((size_t)p->nruns * 3, sizeof *labels);
    int *ok = calloc((size_t)p->nruns, sizeof *ok);
    if (!v || !labels || !ok) { free(v); free(labels); free(ok); return; }
    for (int r = 0; r < p->nruns; r++) {
        if (p->runs[r].scen != sc) continue;
        const row *w = &t->rows[r];
        for (int c = 0; c < nc; c++) v[(size_t)n * (size_t)nc + (size_t)c] = w->has[idx[c]] ? w->v[idx[c]] : NAN;
        labels[3 * n] = p->runs[r].name;
        labels[3 * n + 1] = w->status;
        labels[3 * n + 2] = w->end_reason[0] ? w->end_reason : "-";
        ok[n] = !strcmp(w->status, "ok");
        if (r == base && ok[n]) bpos = n;
        n++;
    }
    md_heading(f, p, sc, base);
    static const char *const heads[] = { "run", "status", "end" };
    ih_table_spec ts = { cols, nc, n, v, labels, 3, heads, 1, bpos, ok, NULL };
    ih_table_write(f, &ts);
    free(v);
    free(labels);
    free(ok);
}

static void write_md(FILE *f, const ih_batch_table *t, const char *baseline) {
    fprintf(f, "# ihsim batch: %d runs\n\n", t->plan->nruns);
    for (int sc = 0; sc < t->plan->nscen; sc++) md_scenario(f, t, baseline, sc);
}

/* The baseline names a run's suspension, or none: IH_ERR_INPUT listing the names. */
static ih_status check_baseline(const ih_plan *p, const char *baseline) {
    if (!baseline) return IH_OK;
    for (int r = 0; r < p->nruns; r++)
        if (!strcmp(susp_label(p, &p->runs[r]), baseline)) return IH_OK;
    char names[1024] = "", eb[IH_ECHO_LEN];
    size_t k = 0;
    for (int i = 0; i < (p->nsusp ? p->nsusp : 1) && k < sizeof names; i++)
        k += (size_t)snprintf(names + k, sizeof names - k, " %s", ih_plan_suspension_name(p, p->nsusp ? i : -1));
    ih_set_error("baseline '%s' names no run; the runs are:%s", ih_echo(baseline, eb, sizeof eb), names);
    return IH_ERR_INPUT;
}

ih_status ih_batch_table_write(const ih_batch_table *t, const char *baseline, const ih_io_hooks *hooks) {
    if (!t) { ih_set_error("ih_batch_table_write: table is NULL"); return IH_ERR_INPUT; }
    ih_status st = check_baseline(t->plan, baseline);
    if (st != IH_OK) return st;
    ih_file_set *set = NULL;
    if ((st = ih_file_set_new(t->plan->outdir, hooks_or_none(hooks), &set)) != IH_OK) return st;
    FILE *csv = ih_file_set_open(set, "summary.csv"), *md = csv ? ih_file_set_open(set, "summary.md") : NULL,
         *tm = md ? ih_file_set_open(set, "timing.csv") : NULL;
    if (!tm) { ih_file_set_abort(set); return IH_ERR_IO; }
    write_csv(csv, t);
    write_md(md, t, baseline);
    write_timing(tm, t);
    return ih_file_set_commit(set, NULL);
}

ih_status ih_batch_table_csv(const ih_batch_table *t, char **text) {
    if (!t || !text) { ih_set_error("ih_batch_table_csv: %s is NULL", !t ? "table" : "text"); return IH_ERR_INPUT; }
    size_t n = 0;
    FILE *f = open_memstream(text, &n);
    if (!f) { *text = NULL; ih_set_error("ih_batch_table_csv: out of memory"); return IH_ERR_IO; }
    write_csv(f, t);
    if (fclose(f) != 0) { free(*text); *text = NULL; ih_set_error("ih_batch_table_csv: out of memory"); return IH_ERR_IO; }
    return IH_OK;
}
