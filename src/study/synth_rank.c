/* synth --evaluate's ranking (ihsim_study.h, ih_synth_evaluate_rank): the runs batch made of the top
 * configurations and the paper's, per scenario their deciding value and competition rank, and
 * their mean rank, beside each one's static score and rank in the catalogue; written as
 * DIR/evaluate/ranking.md and ranking.csv. Invariants: a run ranks ahead of another only beyond the
 * metric's noise floor (the comparison tables' floors, docs/TABLES.md); a run that did not end ok
 * has no rank in that scenario and a mean over the scenarios it ran (NAN: none, listed last); the
 * order of equal means is the names' natural order, so the files depend only on the folders;
 * nothing here forks, prints or touches signals. */
#define _GNU_SOURCE
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "ihsim/ihsim_io.h"
#include "ihsim/ihsim_study.h"
#include "study/synth_catalogue.h"

#define EV_MAX_RUNS IH_SYNTH_EVAL_MAX_RUNS
#define EV_MAX_SCEN IH_SYNTH_EVAL_MAX_SCENARIOS

typedef struct ev_run {
    char name[64], wiring[160];
    double score;               /* the static score (catalogue), NAN if unknown */
    long static_rank;           /* 1 + rows of a lower score, 0 if unknown */
    double key[EV_MAX_SCEN];    /* the scenario's deciding value as a sort key, lower is better (NAN: failed) */
    double val[EV_MAX_SCEN];    /* that value itself, in the unit of what[] */
    const char *what[EV_MAX_SCEN]; /* which summary.json metric it is */
    char shown[EV_MAX_SCEN][48];
    int rank[EV_MAX_SCEN];
    double mean_rank;
} ev_run;

static double jnum(json_t *o, const char *k) {
    json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : json_is_boolean(v) ? (json_is_true(v) ? 1.0 : 0.0) : NAN;
}

/* The value that decides a scenario, lower is better: ride, the Wk-weighted vertical acceleration
 * RMS; braking, the stopping distance; other handling, no rollover first, then a later rollover,
 * then the lowest peak load transfer ratio (ISO 8855 LTR). */
static void deciding(json_t *j, double *key, double *val, const char **what, char *shown, size_t len) {
    const char *status = json_string_value(json_object_get(j, "status")), *model = json_string_value(json_object_get(j, "model"));
    *key = *val = NAN;
    *what = "";
    snprintf(shown, len, "%s", status ? status : "missing");
    if (!status || strcmp(status, "ok") != 0) return;
    double wk = jnum(j, "az_wk_rms_mps2"), stop = jnum(j, "stopping_distance_m"), roll = jnum(j, "rollover"), ltr = jnum(j, "ltr_max");
    if (!model || strcmp(model, "handling") != 0) *val = wk, *key = wk, *what = "az_wk_rms_mps2";
    else if (isfinite(stop)) *val = stop, *key = stop, *what = "stopping_distance_m";
    else if (roll == 1.0) *val = jnum(j, "rollover_time_s"), *key = 1e6 - *val, *what = "rollover_time_s";
    else *val = ltr, *key = ltr, *what = "ltr_max";
    snprintf(shown, len, "%s %.4g", *what, *val);
}

/* Is name one of the '/'-separated names of list ("C3" in "C3/C4")? */
static int name_in(const char *name, const char *list) {
    size_t n = strlen(name);
    for (const char *p = list; *p; p += strcspn(p, "/"), p += *p == '/')
        if (strncmp(p, name, n) == 0 && (p[n] == '/' || p[n] == '\0')) return 1;
    return 0;
}

/* The catalogue's score and rank of each run (by its wiring, for top files, or by the paper
 * name), in one pass over the catalogue. */
static void static_ranks(const char *outdir, ev_run *ev, int nrun) {
    char p[PATH_MAX];
    snprintf(p, sizeof p, "%s/catalogue.csv", outdir);
    for (int r = 0; r < nrun; r++) ev[r].score = NAN, ev[r].static_rank = 0;
    FILE *f = fopen(p, "r");
    if (!f) return;
    char *line = NULL, w[160], name[32];
    size_t cap = 0;
    double *all = NULL;
    long n = 0, cap2 = 0;
    while (getline(&line, &cap, f) > 0) {
        if (strncmp(line, "index", 5) == 0) continue;
        char *last = strrchr(line, ','), *prev;
        if (!last) continue;
        snprintf(name, sizeof name, "%.*s", (int)strcspn(last + 1, "\r\n"), last + 1);
        *last = '\0';
        prev = strrchr(line, ',');
        double sc = NAN;
        if (prev && prev[1]) ih_parse_double(prev + 1, &sc);
        if (n == cap2) { cap2 = cap2 ? 2 * cap2 : 4096; double *t = realloc(all, sizeof *all * (size_t)cap2); if (!t) break; all = t; }
        all[n++] = isfinite(sc) ? sc : INFINITY;
        if (sc_field(line, 1, w, sizeof w) != 0) w[0] = '\0'; /* index,"WIRING",...: the catalogue's wiring */
        for (int r = 0; r < nrun; r++)
            if ((ev[r].wiring[0] && !strcmp(w, ev[r].wiring)) || (!ev[r].wiring[0] && name[0] && name_in(ev[r].name, name))) ev[r].score = sc;
    }
    for (int r = 0; r < nrun; r++) {
        if (!isfinite(ev[r].score)) continue;
        ev[r].static_rank = 1;
        for (long i = 0; i < n; i++) ev[r].static_rank += all[i] < ev[r].score;
    }
    free(all);
    free(line);
    fclose(f);
}

static int cmp_mean(const void *a, const void *b) {
    const ev_run *x = a, *y = b;
    if (isnan(x->mean_rank) != isnan(y->mean_rank)) return isnan(x->mean_rank) ? 1 : -1; /* never ranked: last */
    if (x->mean_rank != y->mean_rank) return x->mean_rank < y->mean_rank ? -1 : 1;
    return ih_natcmp(x->name, y->name); /* ties: U1..U4bar, C1..C18 */
}

/* The deciding value as ranking.md shows it: the metric's label, the value in the notation of the
 * scenario's values of that metric (table.c: 4 significant digits), the unit. */
static void ev_shown(ev_run *ev, int nrun, int r, int s) {
    double v[EV_MAX_RUNS];
    int n = 0;
    for (int q = 0; q < nrun; q++)
        if (ev[q].rank[s] && !strcmp(ev[q].what[s], ev[r].what[s])) v[n++] = ev[q].val[s];
    const ih_table_metric *m = ih_table_metric_find(ev[r].what[s]);
    char num[48];
    ih_table_number(num, sizeof num, ih_table_column_format(v, (size_t)n, 1), ev[r].val[s]);
    if (m) snprintf(ev[r].shown[s], sizeof ev[r].shown[s], "%.26s %.12s%s%.6s", m->label, num, m->unit[0] ? " " : "", m->unit);
}

/* Competition ranking of scenario s among the ok runs (ih_competition_rank), a run ahead only beyond
 * the metrics' noise floors (table.c); a failed run has none (0). */
static void competition_ranks(ev_run *ev, int nrun, int s) {
    double key[EV_MAX_RUNS], floor_abs[EV_MAX_RUNS];
    int rank[EV_MAX_RUNS];
    for (int r = 0; r < nrun; r++) {
        const ih_table_metric *m = ih_table_metric_find(ev[r].what[s]);
        key[r] = ev[r].key[s];
        floor_abs[r] = m ? m->floor_abs : 0.0;
    }
    if (ih_competition_rank(key, floor_abs, nrun, rank) != IH_OK)
        for (int r = 0; r < nrun; r++) rank[r] = 0; /* a floor below 0 in table.c: none ranked */
    for (int r = 0; r < nrun; r++) ev[r].rank[s] = rank[r];
}

/* DIR/evaluate/ranking.md and ranking.csv: each run's deciding value and rank per scenario, and its
 * mean rank over the scenarios (the order of the table), beside its static score and rank. */
static ih_status rank_evaluation(const char *outdir, const char *const *scen, int nscen, const char *const *run, int nrun, const ih_io_hooks *io,
                                 ev_run *ev) {
    char p[PATH_MAX];
    for (int r = 0; r < nrun; r++) {
        ev_run *e = &ev[r];
        memset(e, 0, sizeof *e);
        snprintf(e->name, sizeof e->name, "%.63s", run[r]);
        if (!strncmp(run[r], "top", 3)) { /* the top file's second comment line names its wiring */
            snprintf(p, sizeof p, "%s/top/%.63s.ini", outdir, run[r]);
            FILE *f = fopen(p, "r");
            char l1[700], l2[700];
            if (!(f && fgets(l1, sizeof l1, f) && fgets(l2, sizeof l2, f) && sscanf(l2, "; wiring %159s", e->wiring) == 1)) e->wiring[0] = 0;
            if (f) fclose(f);
        }
        for (int s = 0; s < nscen; s++) {
            snprintf(p, sizeof p, "%s/evaluate/%.63s/%.63s/summary.json", outdir, scen[s], run[r]);
            json_error_t je;
            json_t *j = json_load_file(p, 0, &je);
            if (j) { deciding(j, &e->key[s], &e->val[s], &e->what[s], e->shown[s], sizeof e->shown[s]); json_decref(j); }
            else { e->key[s] = e->val[s] = NAN; e->what[s] = ""; snprintf(e->shown[s], sizeof e->shown[s], "missing"); }
        }
    }
    static_ranks(outdir, ev, nrun);
    for (int s = 0; s < nscen; s++) competition_ranks(ev, nrun, s);
    for (int r = 0; r < nrun; r++) { /* over the scenarios it ran; NAN when it ran none */
        int nok = 0;
        ev[r].mean_rank = 0;
        for (int s = 0; s < nscen; s++) { nok += ev[r].rank[s] > 0; ev[r].mean_rank += ev[r].rank[s]; }
        ev[r].mean_rank = nok ? ev[r].mean_rank / nok : NAN;
    }
    qsort(ev, (size_t)nrun, sizeof *ev, cmp_mean);
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s/evaluate", outdir);
    ih_file *mdf, *csf;
    if (ih_file_open(dir, "ranking.md", io, &mdf) != IH_OK) return IH_ERR_IO;
    if (ih_file_open(dir, "ranking.csv", io, &csf) != IH_OK) { ih_file_abort(mdf); return IH_ERR_IO; }
    struct { FILE *f; } md = { ih_file_stream(mdf) }, cs = { ih_file_stream(csf) };
    fprintf(md.f, "# ihsim synth --evaluate: %d configurations on %d scenarios\n\n"
                  "Per scenario the deciding value (ride: Wk-weighted vertical acceleration RMS; braking: stopping distance; "
                  "handling: no rollover, then a later one, then the lowest peak LTR) and the rank in it (a run is ahead only "
                  "beyond the metric's noise floor, docs/TABLES.md: values within it tie); the table is in order "
                  "of the mean rank. Static: the score and rank in catalogue.csv.\n\n| run | wiring / paper | static score (rank) |",
            nrun, nscen);
    fprintf(cs.f, "run,wiring,static_score,static_rank");
    for (int s = 0; s < nscen; s++) { /* header cells from the scenarios' names: user text (ih_csv_cell) */
        static const char *const part[] = { "metric", "value", "rank" };
        fputc(' ', md.f), ih_md_text(md.f, scen[s]), fputs(" |", md.f); /* names and texts of the folders: ih_md_text */
        for (int k = 0; k < 3; k++) {
            char h[96];
            snprintf(h, sizeof h, "%.63s_%s", scen[s], part[k]);
            fputc(',', cs.f);
            ih_csv_cell(cs.f, h);
        }
    }
    fprintf(md.f, " mean rank |\n|---|---|---|");
    fprintf(cs.f, ",mean_rank\n");
    for (int s = 0; s <= nscen; s++) fprintf(md.f, "---|");
    fprintf(md.f, "\n");
    for (int r = 0; r < nrun; r++) {
        const ev_run *e = &ev[r];
        fputs("| ", md.f), ih_md_text(md.f, e->name), fputs(" | ", md.f);
        if (e->wiring[0]) fputc('`', md.f), ih_md_text(md.f, e->wiring), fputs("` | ", md.f);
        else fputs("paper | ", md.f);
        if (isfinite(e->score)) fprintf(md.f, "%.3f (%ld) |", e->score, e->static_rank);
        else fprintf(md.f, "- |");
        ih_csv_cell(cs.f, e->name);
        fputs(",\"", cs.f); /* a wiring string: always quoted (it holds commas), a quote in it doubled */
        for (const char *c = e->wiring; *c; c++) { if (*c == '"') fputc('"', cs.f); fputc(*c, cs.f); }
        fputs("\",", cs.f);
        if (isfinite(e->score)) fprintf(cs.f, "%.6g,%ld", e->score, e->static_rank);
        else fprintf(cs.f, ",");
        for (int s = 0; s < nscen; s++) {
            if (e->rank[s]) ev_shown(ev, nrun, r, s);
            fputc(' ', md.f), ih_md_text(md.f, e->shown[s]); /* a failed run's status: the folder's text */
            if (e->rank[s]) fprintf(md.f, " (%d) |", e->rank[s]);
            else fputs(" (not ranked) |", md.f);
            if (isfinite(e->val[s]) && e->rank[s]) fprintf(cs.f, ",%s,%.6g,%d", e->what[s], e->val[s], e->rank[s]);
            else fprintf(cs.f, ",,,");
        }
        if (isnan(e->mean_rank)) { fprintf(md.f, " - |\n"); fprintf(cs.f, ",\n"); }
        else { fprintf(md.f, " %.2f |\n", e->mean_rank); fprintf(cs.f, ",%.4g\n", e->mean_rank); }
    }
    if (ih_file_commit(mdf) != IH_OK) { ih_file_abort(csf); return IH_ERR_IO; }
    return ih_file_commit(csf);
}

/* The public entry: arguments checked, then the ranking. Not thread-safe for one outdir (its files);
 * the work arrays are the call's own. */
ih_status ih_synth_evaluate_rank(const char *outdir, const char *const *scenarios, int nscen, const char *const *runs, int nrun,
                                 const ih_io_hooks *hooks) {
    if (!outdir || !*outdir || !scenarios || !runs) {
        ih_set_error("ih_synth_evaluate_rank: %s", !outdir || !*outdir ? "outdir is NULL or empty" : !scenarios ? "scenarios is NULL" : "runs is NULL");
        return IH_ERR_INPUT;
    }
    if (nscen < 1 || nscen > EV_MAX_SCEN || nrun < 1 || nrun > EV_MAX_RUNS) {
        ih_set_error("ih_synth_evaluate_rank: %d scenarios and %d runs: valid 1..%d and 1..%d", nscen, nrun, EV_MAX_SCEN, EV_MAX_RUNS);
        return IH_ERR_INPUT;
    }
    for (int i = 0; i < nscen + nrun; i++) {
        const char *n = i < nscen ? scenarios[i] : runs[i - nscen];
        if (!n || !*n || strlen(n) > 63 || strchr(n, '/') || !strcmp(n, "..") || !strcmp(n, ".")) {
            ih_set_error("ih_synth_evaluate_rank: %s %d '%.80s': a folder name of 1..63 bytes without '/'", i < nscen ? "scenario" : "run",
                         i < nscen ? i : i - nscen, n ? n : "(null)");
            return IH_ERR_INPUT;
        }
    }
    static const ih_io_hooks none = { sizeof(ih_io_hooks), NULL, NULL, 0 };
    ev_run *ev = calloc((size_t)nrun, sizeof *ev);
    if (!ev) { ih_set_error("ih_synth_evaluate_rank: out of memory"); return IH_ERR_IO; }
    ih_status st = rank_evaluation(outdir, scenarios, nscen, runs, nrun, hooks ? hooks : &none, ev);
    free(ev);
    return st;
}
