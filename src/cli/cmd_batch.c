#define _GNU_SOURCE
/* `ihsim batch`: every scenario x suspension x parameter combination, in worker processes.
 * Invariants: each run has its own folder OUTDIR/SCENARIO/SUSPENSION[__key=value...], unique per
 * input file (colliding stems get a stable suffix) and inside OUTDIR whatever the values say; its
 * files are committed as a pair (the library's run folders), so an interrupted batch leaves every
 * finished run intact; one batch at a time writes into an OUTDIR (a lock); a failing run (bad input, solver
 * failure, crash) is recorded with its status and message and never stops the others; the tables
 * are rebuilt from the run folders, taking a row only from a run whose inputs fingerprint is the
 * current plan's, so --merge over shards gives the same tables as one batch; the tables hold no
 * wall-clock figure (those go to timing.csv), so the same plan gives byte-identical summary.csv
 * and summary.md whatever -j. */
#include <errno.h>
#include <fcntl.h>
#include <glob.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "commands.h"
#include "critical.h"
#include "pool.h"
#include "table.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

#define MAX_FILES 256
#define MAX_VARY 8
#define MAX_VALUES 32
#define MAX_SETS 64
#define MAX_RUNS IH_PLAN_MAX_RUNS
#define MAX_KEYS 96

typedef struct vary_def { char key[128]; char values[MAX_VALUES][64]; int nvalues; } vary_def;

/* A run of the plan: the library's view of it (ih_plan_run, the plan's strings and model) and how its
 * worker ended. */
typedef struct run_item {
    int scen, susp;             /* indices into the file lists (susp -1: the scenario's own) */
    const int *value;           /* index into each vary_def's values */
    const char *name;           /* the run's folder name under OUTDIR/SCENARIO: SUSPENSION[__k=v...] */
    const char *dir, *tags;
    const char *const *sets;    /* its --set list */
    int nsets;
    const char *fingerprint;    /* inputs fingerprint the run must carry ("" if its inputs do not load) */
    const ih_model *model;      /* the inputs, loaded once by the plan for the fingerprint; the forked run
                                   takes them from there (NULL: they did not load) */
    int exit_status;            /* the worker's (3: it could not write its folder) */
    int sis;                    /* its shared SIS pre-run (index into batch's sis; -1: none, it runs its own) */
} run_item;

/* An SIS pre-run that two or more of a round's runs make (fishhooks of one vehicle and suspension
 * at several speeds): run once, on the pool, before them. */
typedef struct shared_sis {
    const ih_model *model;      /* the first run's model that needs it: its result is keyed by its inputs */
    unsigned long long key;     /* ih_model_sis_key: the runs that share it */
    int users, ok;
    double delta_deg;           /* its 0.3 g handwheel angle (ok), handed to each worker that needs it */
} shared_sis;

typedef struct batch {
    const char *self, *outdir, *baseline;
    char *scen[MAX_FILES], *susp[MAX_FILES];
    int nscen, nsusp;
    const char *sets[MAX_SETS];
    int nset;
    vary_def vary[MAX_VARY];
    int nvary;
    int jobs, resume, list, merge, keep_sis, shard_k, shard_n;
    ih_plan *plan;              /* the runs' names, folders, --sets and fingerprints (ihsim_study.h) */
    run_item *runs;
    int nruns;
    int reused, ran, io_failed;
    crit_opts crit;             /* --critical-speed (critical.c) */
    shared_sis *sis;            /* the round's shared pre-runs (execute) */
    int nsis;
} batch;

/* ---------------------------------------------------------------- options */

static int natural(const void *a, const void *b) { return cli_natcmp(*(char *const *)a, *(char *const *)b); }

/* Comma-separated paths or globs, each glob in the one natural order (U1..U4, C1, C2, ..., C10, C18:
 * cli_natcmp), duplicates dropped. */
static int expand(const char *opt, const char *arg, char **out, int *n) {
    char buf[8192];
    if (strlen(arg) >= sizeof buf) return cli_error("batch", "%s: a list of %zu characters (valid: at most %zu)", opt, strlen(arg), sizeof buf - 1);
    snprintf(buf, sizeof buf, "%s", arg);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        glob_t g;
        int rc = glob(tok, 0, NULL, &g);
        char eb[IH_ECHO_LEN];
        if (rc == GLOB_NOMATCH) return cli_error("batch", "%s: '%s' matches no file", opt, ih_echo(tok, eb, sizeof eb));
        if (rc != 0) return cli_error("batch", "%s: cannot expand '%s'", opt, cli_echo(tok));
        qsort(g.gl_pathv, g.gl_pathc, sizeof *g.gl_pathv, natural);
        for (size_t i = 0; i < g.gl_pathc; i++) {
            int dup = 0;
            for (int j = 0; j < *n; j++) dup |= !strcmp(out[j], g.gl_pathv[i]);
            if (dup) continue;
            if (*n == MAX_FILES) { globfree(&g); return cli_error("batch", "%s: more than %d files", opt, MAX_FILES); }
            out[(*n)++] = strdup(g.gl_pathv[i]);
        }
        globfree(&g);
    }
    return 0;
}

static int parse_vary(batch *b, const char *spec) {
    if (b->nvary == MAX_VARY) return cli_error("batch", "at most %d --vary options", MAX_VARY);
    vary_def *v = &b->vary[b->nvary];
    const char *eq = strchr(spec, '=');
    if (!eq || eq == spec || (size_t)(eq - spec) >= sizeof v->key || !memchr(spec, '.', (size_t)(eq - spec)))
        { char eb[IH_ECHO_LEN]; return cli_error("batch", "--vary '%s' is not section.key=v1,v2,...", ih_echo(spec, eb, sizeof eb)); }
    snprintf(v->key, sizeof v->key, "%.*s", (int)(eq - spec), spec);
    char buf[2048];
    if (strlen(eq + 1) >= sizeof buf) return cli_error("batch", "--vary %.*s: values of %zu characters (valid: at most %zu)", (int)(eq - spec), spec, strlen(eq + 1), sizeof buf - 1);
    snprintf(buf, sizeof buf, "%s", eq + 1);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (v->nvalues == MAX_VALUES) return cli_error("batch", "--vary '%s': at most %d values", cli_echo(spec), MAX_VALUES);
        if (strlen(tok) >= sizeof v->values[0])
            return cli_error("batch", "--vary value '%.40s...' has %zu characters (valid: at most %zu)", tok, strlen(tok), sizeof v->values[0] - 1);
        snprintf(v->values[v->nvalues++], sizeof v->values[0], "%s", tok);
    }
    if (v->nvalues == 0) return cli_error("batch", "--vary '%s' has no values", cli_echo(spec));
    b->nvary++;
    return 0;
}

/* ---------------------------------------------------------------- the plan */

/* The library's definition of the plan (ihsim_study.h) over the options; its vary lists in v and vals. */
typedef struct plan_lists { ih_plan_vary v[MAX_VARY]; const char *vals[MAX_VARY][MAX_VALUES]; } plan_lists;
static ih_plan_def plan_def(const batch *b, plan_lists *l) {
    ih_plan_def d = ih_plan_default_def();
    for (int k = 0; k < b->nvary; k++) {
        for (int j = 0; j < b->vary[k].nvalues; j++) l->vals[k][j] = b->vary[k].values[j];
        l->v[k] = (ih_plan_vary){ sizeof(ih_plan_vary), b->vary[k].key, l->vals[k], b->vary[k].nvalues };
    }
    d.outdir = b->outdir;
    d.scenarios = (const char *const *)b->scen, d.nscenarios = b->nscen; /* each list with its count */
    d.suspensions = (const char *const *)b->susp, d.nsuspensions = b->nsusp;
    d.sets = b->sets, d.nsets = b->nset;
    d.vary = l->v, d.nvary = b->nvary;
    d.shard_k = b->shard_k, d.shard_n = b->shard_n;
    return d;
}

/* The number of runs before sharding (capped past MAX_RUNS: ih_plan_size). */
static long long plan_size(const batch *b) {
    plan_lists l;
    ih_plan_def d = plan_def(b, &l);
    return ih_plan_size(&d);
}

/* The runs of plan p as batch's items (b->runs, allocated). 0, or -1 after a message. */
static int take_runs(batch *b, const ih_plan *p) {
    int n = ih_plan_count(p);
    free(b->runs);
    b->nruns = 0;
    if (!(b->runs = calloc((size_t)(n > 0 ? n : 1), sizeof *b->runs))) return cli_error("batch", "out of memory");
    for (int i = 0; i < n; i++) {
        ih_plan_run r;
        if (ih_plan_get(p, i, &r) != IH_OK) return cli_error("batch", "%s", ih_last_error());
        b->runs[i] = (run_item){ r.scenario, r.suspension, r.value, r.name, r.dir, r.tags, r.sets, r.nsets, r.fingerprint, r.model, 0, -1 };
    }
    b->nruns = n;
    return 0;
}

/* Cartesian product: scenario (outer), suspension, then each --vary in order (ih_plan_create). */
static int plan(batch *b) {
    plan_lists l;
    ih_plan_def d = plan_def(b, &l);
    if (ih_plan_create(&d, &b->plan) != IH_OK) return cli_error("batch", "%s", ih_last_error());
    return take_runs(b, b->plan);
}

static const char *scen_name(const batch *b, int i) { return ih_plan_scenario_name(b->plan, i); }

/* ---------------------------------------------------------------- run folders */

/* The summary of a run folder whose MANIFEST is complete and lists it, or NULL. */
static json_t *load_summary(const char *dir) {
    char path[PATH_MAX];
    if (!ih_manifest_ok(dir, "summary.json") || ih_path_join(path, sizeof path, dir, "summary.json") != 0) return NULL;
    json_error_t e;
    return json_load_file(path, 0, &e);
}

static const char *jstr(json_t *o, const char *key) {
    json_t *v = json_object_get(o, key);
    return json_is_string(v) ? json_string_value(v) : "";
}

/* A run that produced no summary (bad input, a failed pre-run, a crash): record why, as JSON. */
static void write_failure(const run_item *r, const char *status, const char *msg) {
    int lock = ih_dir_lock(r->dir);
    if (lock < 0) return;
    ih_file_set *set = NULL;
    FILE *f = ih_file_set_new(r->dir, &cli_io, &set) == IH_OK ? ih_file_set_open(set, "summary.json") : NULL;
    if (!f) { ih_file_set_abort(set); ih_dir_unlock(lock); return; }
    json_t *j = json_object();
    json_object_set_new(j, "status", json_string(status));
    json_object_set_new(j, "end_reason", json_string("not started"));
    json_object_set_new(j, "message", json_string(msg));
    json_object_set_new(j, "inputs_fingerprint", json_string(r->fingerprint));
    if (json_dumpf(j, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_ENSURE_ASCII) == 0) fputc('\n', f);
    json_decref(j);
    if (ih_file_set_commit(set, NULL) != IH_OK) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    ih_dir_unlock(lock);
}

/* The worker of run i (pool.c has set its signals): the run into its folder, its exit status. */
static int child(void *ctx, long i, void *result) {
    (void)result;
    const batch *b = ctx;
    const run_item *r = &b->runs[i];
    ih_summary m;
    memset(&m, 0, sizeof m);
    ih_status st;
    if (r->model) { /* loaded before the fork: no file is read again */
        ih_run_options o = cli_run_options();
        o.outdir = r->dir;
        o.tags = r->tags;
        o.keep_sis_trace = b->keep_sis;
        /* the shared pre-run's result into this worker's cache, keyed by the model it was run for:
         * the run takes it only if its own SIS inputs are exactly those (else it runs its own) */
        if (r->sis >= 0 && b->sis[r->sis].ok) ih_model_sis_put(b->sis[r->sis].model, b->sis[r->sis].delta_deg);
        st = ih_model_run(r->model, &o, &m);
    } else { /* the inputs do not load: ih_run says why */
        ih_run_def d = cli_run_def();
        d.scenario_path = b->scen[r->scen];
        d.overrides = r->sets;
        d.noverride = r->nsets;
        d.outdir = r->dir;
        d.tags = r->tags;
        d.keep_sis_trace = b->keep_sis;
        st = ih_run(&d, &m);
    }
    if (st == IH_ERR_IO) /* the reason, as it happened, naming the folder once */
        fprintf(stderr, "ihsim: %s%s%s\n", strncmp(ih_last_error(), r->dir, strlen(r->dir)) ? r->dir : "",
                strncmp(ih_last_error(), r->dir, strlen(r->dir)) ? ": " : "", ih_last_error());
    if (st != IH_OK && (!m.end_reason[0] || st == IH_ERR_IO)) /* no summary of its own */
        write_failure(r, st == IH_ERR_INPUT ? "bad_input" : st == IH_ERR_IO ? "io_error" : "solver_failure", ih_last_error());
    return (int)st;
}

/* Before run i: reused (--resume and its folder holds this plan's result: 1), its folder made (0),
 * or not run (-1: the folder cannot be made, io_error). */
static int prepare(void *ctx, long i) {
    batch *b = ctx;
    run_item *r = &b->runs[i];
    if (b->resume && ih_plan_run_done(b->plan, (int)i)) { b->reused++; return 1; }
    if (ih_mkdirs(r->dir) != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); r->exit_status = 3; return -1; }
    b->ran++;
    return 0;
}

/* After run i's worker: its status; a crash recorded (not a run the interrupt stopped). */
static void reap(void *ctx, long i, int status, const void *result, int stopping) {
    (void)result;
    batch *b = ctx;
    b->runs[i].exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (WIFSIGNALED(status) && !stopping) {
        char msg[128];
        snprintf(msg, sizeof msg, "the run crashed with signal %d", WTERMSIG(status));
        write_failure(&b->runs[i], "crash", msg);
    }
    ih_dir_recover(b->runs[i].dir); /* under the folder's lock, when free: a killed run's temporaries (its pid is gone) */
}

/* The worker of shared pre-run i: its angle into the shared slot (ok 0: it failed; each run that
 * needs it then runs its own and reports why, as without the sharing). */
static int sis_child(void *ctx, long i, void *result) {
    const batch *b = ctx;
    shared_sis *r = result;
    ih_run_options o = cli_run_options();
    r->ok = ih_model_sis(b->sis[i].model, &o, &r->delta_deg) == IH_OK;
    return 0;
}

static void sis_reap(void *ctx, long i, int status, const void *result, int stopping) {
    (void)status, (void)stopping;
    batch *b = ctx;
    const shared_sis *r = result;
    b->sis[i].ok = r->ok && isfinite(r->delta_deg);
    b->sis[i].delta_deg = r->delta_deg;
}

/* The SIS pre-runs that two or more runs to run make (ih_model_sis_key), each once on the pool,
 * before the runs: each worker of a run that needs one is handed its result (child), so a batch of a
 * fishhook at N speeds runs its SIS once, not N times, with the same bytes. None with --keep-sis (a
 * kept trace is every run's own). 0, or the pool's code when it was stopped. */
static int share_sis(batch *b) {
    free(b->sis);
    b->sis = NULL;
    b->nsis = 0;
    for (int i = 0; i < b->nruns; i++) b->runs[i].sis = -1;
    if (b->keep_sis) return CLI_POOL_OK;
    shared_sis *all = calloc((size_t)(b->nruns > 0 ? b->nruns : 1), sizeof *all);
    int *group = calloc((size_t)(b->nruns > 0 ? b->nruns : 1), sizeof *group);
    int n = 0;
    for (int i = 0; all && group && i < b->nruns; i++) {
        const run_item *r = &b->runs[i];
        unsigned long long k;
        group[i] = -1;
        if (!r->model || (b->resume && ih_plan_run_done(b->plan, i)) || !ih_model_sis_key(r->model, &k)) continue;
        int g = 0;
        while (g < n && all[g].key != k) g++;
        if (g == n) all[n++] = (shared_sis){ r->model, k, 0, 0, NAN };
        all[g].users++;
        group[i] = g;
    }
    int *task = calloc((size_t)(n > 0 ? n : 1), sizeof *task);
    if (!all || !group || !task) { free(all); free(group); free(task); return CLI_POOL_OK; } /* each run its own */
    int nshared = 0, users = 0;
    for (int g = 0; g < n; g++) {
        task[g] = all[g].users >= 2 ? nshared : -1;
        if (all[g].users >= 2) all[nshared++] = all[g], users += all[g].users;
    }
    for (int i = 0; i < b->nruns; i++) b->runs[i].sis = group[i] >= 0 ? task[group[i]] : -1;
    free(group);
    free(task);
    b->sis = all;
    b->nsis = nshared;
    if (nshared == 0) return CLI_POOL_OK;
    fprintf(stderr, "batch: %d SIS pre-runs first, shared by %d fishhook runs\n", nshared, users);
    const cli_pool p = { b->jobs, nshared, b, NULL, sis_child, sis_reap, sizeof(shared_sis), NULL, NULL, 0, 0 };
    int rc = cli_pool_run(&p);
    return rc == CLI_POOL_FORK ? CLI_POOL_OK : rc; /* not forked: the runs make their own */
}

/* The plan's runs on the pool: 0, -1 interrupted, -2 the wall-clock limit (a caller's: synth --evaluate),
 * -3 fork failed with no worker left (its message printed; the runs not started are missing). */
static int execute(batch *b) {
    int rc = share_sis(b);
    if (rc == CLI_POOL_OK) {
        const cli_pool p = { b->jobs, b->nruns, b, prepare, child, reap, 0, "batch", "runs", b->nruns, 0 };
        rc = cli_pool_run(&p);
    }
    free(b->sis);
    b->sis = NULL;
    b->nsis = 0;
    return rc == CLI_POOL_INTERRUPTED ? -1 : rc == CLI_POOL_WALL ? -2 : rc == CLI_POOL_FORK ? -3 : 0;
}

/* ---------------------------------------------------------------- tables */

typedef struct row {
    char status[32], end_reason[64], model[16], message[1024], fingerprint[20];
    double v[MAX_KEYS];
    int has[MAX_KEYS], is_bool[MAX_KEYS];
    double wall_s, rtf;
} row;
typedef struct table { char key[MAX_KEYS][64]; int nkey; row *rows; } table;

static int key_index(table *t, const char *k, int add) {
    for (int i = 0; i < t->nkey; i++)
        if (!strcmp(t->key[i], k)) return i;
    if (!add || t->nkey == MAX_KEYS) return -1;
    snprintf(t->key[t->nkey], sizeof t->key[0], "%.63s", k);
    return t->nkey++;
}

/* The numbers and booleans at the top level of the run's summary.json (by key, with jansson);
 * "stale" when the folder holds another plan's result, "missing" when it holds none. */
static void read_summary(table *t, row *w, const run_item *r) {
    snprintf(w->status, sizeof w->status, "missing");
    w->wall_s = w->rtf = NAN;
    json_t *s = load_summary(r->dir);
    if (!s && r->exit_status == 3) {
        snprintf(w->status, sizeof w->status, "io_error");
        snprintf(w->message, sizeof w->message, "the run could not write its folder (the reason was printed when it happened)");
    } else if (!s && ih_manifest_older(r->dir)) {
        snprintf(w->status, sizeof w->status, "stale");
        snprintf(w->message, sizeof w->message, "written by an older ihsim (MANIFEST format 1): rerun it (--resume runs it again)");
    }
    if (!s) return;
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
        json_decref(s);
        return;
    }
    const char *k;
    json_t *v;
    json_object_foreach(s, k, v) {
        if (json_is_null(v)) key_index(t, k, 1); /* a figure the run has not got (no failure time): an empty cell */
        if (!json_is_number(v) && !json_is_boolean(v)) continue;
        int i = key_index(t, k, 1);
        if (i < 0) continue;
        w->has[i] = 1;
        w->is_bool[i] = json_is_boolean(v);
        w->v[i] = json_is_boolean(v) ? (json_is_true(v) ? 1.0 : 0.0) : json_number_value(v);
    }
    json_t *tm = json_object_get(s, "timing");
    if (json_is_number(json_object_get(tm, "wall_s"))) w->wall_s = json_number_value(json_object_get(tm, "wall_s"));
    if (json_is_number(json_object_get(tm, "realtime_factor"))) w->rtf = json_number_value(json_object_get(tm, "realtime_factor"));
    json_decref(s);
}

/* A text cell: RFC 4180 quotes, formula injection neutralised (cli_csv_cell). */
static void csv_field(FILE *f, const char *s) { cli_csv_cell(f, s); }

static const char *susp_label(const batch *b, const run_item *it) { return ih_plan_suspension_name(b->plan, it->susp); }

typedef struct { FILE *f; } file_view;
static int write_csv(const batch *b, const table *t, ih_file_set *set) {
    file_view o = { ih_file_set_open(set, "summary.csv") };
    if (!o.f) return -1;
    fprintf(o.f, "scenario,suspension,run");
    for (int k = 0; k < b->nvary; k++) { fputc(',', o.f); csv_field(o.f, b->vary[k].key); }
    fprintf(o.f, ",status,end_reason,message,inputs_fingerprint");
    for (int i = 0; i < t->nkey; i++) fprintf(o.f, ",%s", t->key[i]);
    fprintf(o.f, "\n");
    for (int r = 0; r < b->nruns; r++) {
        const run_item *it = &b->runs[r];
        const row *w = &t->rows[r];
        csv_field(o.f, scen_name(b, it->scen));
        fputc(',', o.f);
        csv_field(o.f, susp_label(b, it));
        fputc(',', o.f);
        csv_field(o.f, it->name);
        for (int k = 0; k < b->nvary; k++) { fputc(',', o.f); csv_field(o.f, b->vary[k].values[it->value[k]]); }
        fprintf(o.f, ",%s,", w->status);
        csv_field(o.f, w->end_reason);
        fputc(',', o.f);
        csv_field(o.f, w->message);
        fprintf(o.f, ",%s", w->fingerprint);
        for (int i = 0; i < t->nkey; i++)
            if (w->has[i]) fprintf(o.f, ",%.9g", w->v[i]);
            else fprintf(o.f, ",");
        fprintf(o.f, "\n");
    }
    return 0;
}

/* Wall-clock figures, which differ from run to run: beside the tables, not in them. */
static int write_timing(const batch *b, const table *t, ih_file_set *set) {
    file_view o = { ih_file_set_open(set, "timing.csv") };
    if (!o.f) return -1;
    fprintf(o.f, "scenario,run,wall_s,realtime_factor\n");
    for (int r = 0; r < b->nruns; r++) {
        csv_field(o.f, scen_name(b, b->runs[r].scen));
        fputc(',', o.f);
        csv_field(o.f, b->runs[r].name);
        fprintf(o.f, ",%.6g,%.6g\n", t->rows[r].wall_s, t->rows[r].rtf);
    }
    return 0;
}

static int find_baseline(const batch *b, const table *t, int sc) {
    for (int r = 0; r < b->nruns; r++) {
        if (b->runs[r].scen != sc) continue;
        if (!b->baseline || !strcmp(susp_label(b, &b->runs[r]), b->baseline)) return r;
    }
    (void)t;
    return -1;
}

/* A scenario's table (table.c: the deciding metrics with units, directions and noise floors): the
 * runs of the scenario in plan order, bold and "=" from the floors, percentages of the baseline. */
static void md_scenario(FILE *f, const batch *b, table *t, int sc) {
    int handling = 0, n = 0, nc = 0, base = find_baseline(b, t, sc);
    for (int r = 0; r < b->nruns; r++) handling |= b->runs[r].scen == sc && !strcmp(t->rows[r].model, "handling");
    const char *const *list = tab_deciding(handling);
    tab_metric cols[32];
    int idx[32];
    for (int m = 0; list[m] && nc < 32; m++) {
        int i = key_index(t, list[m], 0), any = 0;
        for (int r = 0; r < b->nruns && i >= 0; r++) any |= b->runs[r].scen == sc && t->rows[r].has[i] && !isnan(t->rows[r].v[i]);
        if (any) { idx[nc] = i; cols[nc++] = *tab_metric_find(list[m]); }
    }
    double *v = calloc((size_t)b->nruns * (size_t)(nc ? nc : 1), sizeof *v);
    const char **labels = calloc((size_t)b->nruns * 3, sizeof *labels);
    int *ok = calloc((size_t)b->nruns, sizeof *ok), bpos = -1;
    if (!v || !labels || !ok) { free(v); free(labels); free(ok); return; }
    for (int r = 0; r < b->nruns; r++) {
        if (b->runs[r].scen != sc) continue;
        const row *w = &t->rows[r];
        for (int c = 0; c < nc; c++) v[(size_t)n * (size_t)nc + (size_t)c] = w->has[idx[c]] ? w->v[idx[c]] : NAN;
        labels[3 * n] = b->runs[r].name;
        labels[3 * n + 1] = w->status;
        labels[3 * n + 2] = w->end_reason[0] ? w->end_reason : "-";
        ok[n] = !strcmp(w->status, "ok");
        if (r == base && ok[n]) bpos = n;
        n++;
    }
    fprintf(f, "## ");
    cli_md_text(f, scen_name(b, sc));
    fprintf(f, " (");
    cli_md_text(f, b->scen[sc]);
    fprintf(f, ")\n\n");
    if (base >= 0) { /* the run's name and path as the user wrote them: neutralised (cli_md_text) */
        fprintf(f, "Percentages relative to run ");
        cli_md_text(f, b->runs[base].name);
        fprintf(f, " (");
        cli_md_text(f, b->runs[base].susp >= 0 ? b->susp[b->runs[base].susp] : "the scenario's own suspension");
        fprintf(f, "); \"(=)\": within the metric's noise floor of it.");
    }
    fprintf(f, " In **bold**: the best value of a column among the ok runs, where it stands out of the noise floor.\n\n");
    static const char *const heads[] = { "run", "status", "end" };
    tab_spec ts = { cols, nc, n, v, labels, 3, heads, 1, bpos, ok, NULL };
    tab_write(f, &ts);
    free(v);
    free(labels);
    free(ok);
}

static int write_md(const batch *b, table *t, ih_file_set *set) {
    FILE *f = ih_file_set_open(set, "summary.md");
    if (!f) return -1;
    fprintf(f, "# ihsim batch: %d runs\n\n", b->nruns);
    for (int sc = 0; sc < b->nscen; sc++) md_scenario(f, b, t, sc);
    return 0;
}

/* The three tables, committed as one set (OUTDIR/MANIFEST written last). 0 or -1. */
static int write_tables(const batch *b, table *t) {
    ih_file_set *set = NULL;
    if (ih_file_set_new(b->outdir, &cli_io, &set) != IH_OK) return -1;
    if (write_csv(b, t, set) != 0 || write_md(b, t, set) != 0 || write_timing(b, t, set) != 0) { ih_file_set_abort(set); return -1; }
    return ih_file_set_commit(set, NULL) == IH_OK ? 0 : -1;
}

/* Rebuild the tables from the run folders (a shard only reads them: the tables are --merge's);
 * the number of runs that did not end "ok", or -1 when the tables could not be written. */
static int summarise(const batch *b) {
    table *t = calloc(1, sizeof *t);
    if (!t || !(t->rows = calloc((size_t)b->nruns, sizeof *t->rows))) { free(t); return -1; }
    for (int r = 0; r < b->nruns; r++) read_summary(t, &t->rows[r], &b->runs[r]);
    int bad = 0, missing = 0, stale = 0;
    for (int r = 0; r < b->nruns; r++) bad += strcmp(t->rows[r].status, "ok") != 0;
    int rc = b->shard_n && !b->merge ? 0 : write_tables(b, t) != 0;
    if (rc) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    for (int r = 0; r < b->nruns && !rc; r++) {
        const row *w = &t->rows[r];
        if (!strcmp(w->status, "missing")) missing++;
        else if (!strcmp(w->status, "stale")) stale++;
        else if (strcmp(w->status, "ok") != 0) fprintf(stderr, "  %s: %s %s\n", b->runs[r].dir, w->status, w->message);
    }
    if (missing) fprintf(stderr, "  %d runs have no results yet (missing)\n", missing);
    if (stale) fprintf(stderr, "  %d runs hold results of other inputs or of an older ihsim (stale: rerun them)\n", stale);
    free(t->rows);
    free(t);
    return rc ? -1 : bad;
}

/* ---------------------------------------------------------------- command */

/* One argument of a listed command, quoted for sh, into f (NULL: only checked); 0, or -1 after a
 * message when it cannot be put on one line (a newline would split the command for parallel). */
static int list_word(FILE *f, const char *opt, const char *w) {
    if (!cli_sh_printable(w))
        return cli_error("batch", "--list: the value '%.40s...' holds a line break: it cannot be printed as one command line "
                         "(run the batch itself instead)", w);
    if (!f) return 0;
    if (opt) fprintf(f, " %s ", opt);
    cli_sh_word(f, w);
    return 0;
}

static int list_one(FILE *f, const batch *b, const run_item *it) {
    const char *const *sets = it->sets;
    int n = it->nsets;
    int rc = list_word(f, NULL, b->self) || list_word(f, "run", b->scen[it->scen]) || list_word(f, "-o", it->dir);
    for (int i = 0; i < n && rc == 0; i++) rc = list_word(f, "--set", sets[i]);
    char *tags = strdup(it->tags), *save = NULL;
    for (char *kv = tags ? strtok_r(tags, ";", &save) : NULL; kv && rc == 0; kv = strtok_r(NULL, ";", &save))
        rc = list_word(f, "--tag", kv);
    free(tags);
    if (f) fputc('\n', f);
    return rc;
}

/* One command per run, every argument quoted so that `sh -c` gets back exactly the argv the run
 * would have. Every word is checked first: all the lines or none. 0, or -1 after a message. */
static int list_commands(const batch *b) {
    for (int r = 0; r < b->nruns; r++)
        if (list_one(NULL, b, &b->runs[r]) != 0) return -1;
    for (int r = 0; r < b->nruns; r++) list_one(stdout, b, &b->runs[r]);
    return 0;
}

/* One batch at a time per OUTDIR (the folder's lock, held while this one runs, also by its
 * workers, which inherit it); a shard takes only its own lock (shards of one plan write disjoint
 * run folders and no tables). 0, or -1 after a message naming the holder or the OS's reason. */
static int lock_outdir(const batch *b) {
    char name[64];
    snprintf(name, sizeof name, ".ihsim.shard%d-%d.lock", b->shard_k, b->shard_n);
    int fd = b->shard_n && !b->merge ? ih_dir_lock_named(b->outdir, name) : ih_dir_lock(b->outdir);
    if (fd < 0) { fprintf(stderr, "ihsim: batch: %s\n", ih_last_error()); return -1; }
    return 0; /* the descriptor stays open until the process ends */
}

/* ---------------------------------------------------------------- --critical-speed (critical.c) */

/* One round of the bisections: the plan's runs at the speeds critical.c chose, on the worker pool
 * (run 0, --merge: only their folders and fingerprints). 0, -1 when stopped, -3 when fork failed. */
static int crit_round(void *ctx, crit_run *cr, int n, int run) {
    batch *b = ctx;
    run_item *base = b->runs;
    ih_plan *whole = b->plan, *round = NULL;
    int nbase = b->nruns, rc = 0;
    ih_plan_variant *v = calloc((size_t)(n > 0 ? n : 1), sizeof *v);
    const char *(*sets)[2] = calloc((size_t)(n > 0 ? n : 1), sizeof *sets);
    if (!v || !sets) rc = cli_error("batch", "out of memory");
    for (int i = 0; i < n && rc == 0; i++) {
        sets[i][0] = cr[i].speed_set;
        sets[i][1] = cr[i].amp_set;
        v[i] = (ih_plan_variant){ sizeof(ih_plan_variant), cr[i].item, sets[i], 2, cr[i].suffix };
    }
    if (rc == 0 && ih_plan_variants(whole, v, n, &round) != IH_OK) rc = cli_error("batch", "%s", ih_last_error());
    b->runs = NULL;
    b->plan = round;
    if (rc == 0) rc = take_runs(b, round);
    if (rc == 0 && run) rc = execute(b); /* -1, -2 stopped; -3 fork failed */
    for (int i = 0; rc == 0 && i < n; i++) {
        cr[i].dir = strdup(b->runs[i].dir);
        snprintf(cr[i].fingerprint, sizeof cr[i].fingerprint, "%s", b->runs[i].fingerprint);
        cr[i].exit_status = b->runs[i].exit_status;
        if (!cr[i].dir) rc = cli_error("batch", "out of memory");
    }
    free(b->runs);
    ih_plan_free(round);
    b->runs = base;
    b->nruns = nbase;
    b->plan = whole;
    free(v);
    free(sets);
    return rc;
}

/* The bounds of --critical-speed, before any run (a ride scenario, too many runs, --list). */
static int critical_check(batch *b) {
    if (crit_check(&b->crit, plan_size(b), MAX_RUNS) != 0) return -1;
    if (!b->crit.on) return 0;
    if (b->list) return cli_error("batch", "--list with --critical-speed: a bisection's speeds depend on its runs "
                                  "(valid: --shard K/N, then --merge)");
    for (int i = 0; i < b->nscen; i++)
        if (crit_check_scenario(b->scen[i], b->sets, b->nset) != 0) return -1;
    return 0;
}

/* Every run of the plan bisected; the exit status. */
static int critical(batch *b) {
    const char **scen = calloc((size_t)b->nruns + 1, sizeof *scen), **run = calloc((size_t)b->nruns + 1, sizeof *run),
               **file = calloc((size_t)b->nruns + 1, sizeof *file);
    if (!scen || !run || !file) { free(scen); free(run); free(file); return cli_error("batch", "out of memory") ? 3 : 3; }
    for (int i = 0; i < b->nruns; i++) {
        scen[i] = scen_name(b, b->runs[i].scen);
        run[i] = b->runs[i].name;
        file[i] = b->scen[b->runs[i].scen];
    }
    crit_plan p = { b, crit_round, b->nruns, scen, run, file, b->outdir, !b->merge, !b->shard_n || b->merge };
    fprintf(stderr, "batch: %d critical-speed bisections of up to %d runs, %d workers, into %s/\n", b->nruns,
            crit_runs_per_item(&b->crit), b->jobs, b->outdir);
    int rc = crit_execute(&b->crit, &p);
    if (b->resume) fprintf(stderr, "batch: %d runs reused (same inputs), %d run\n", b->reused, b->ran);
    if (rc == 130) fprintf(stderr, "ihsim: batch interrupted: finished runs are kept; rerun with --resume to continue\n");
    free(scen);
    free(run);
    free(file);
    return rc;
}

static const char usage_batch[] =
    "usage: ihsim batch --scenarios LIST [--suspensions LIST] [--set K=V]... [--vary K=V1,V2,...]... [-j N]\n"
    "                   [-o OUTDIR] [--baseline RUN] [--resume] [--merge] [--list] [--shard K/N] [--keep-sis]\n"
    "                   [--critical-speed LO:HI [--criterion lift|height|rollover] [--resolution KMH]]\n"
    "  Every scenario x suspension x combination of the --vary values, N runs at a time (default: the\n"
    "  number of processors), each into OUTDIR/SCENARIO/RUN (default OUTDIR out/batch); then\n"
    "  OUTDIR/summary.csv and summary.md (deterministic: the same plan gives the same bytes whatever\n"
    "  -j) and timing.csv (wall-clock figures). LIST: comma-separated paths or quoted globs.\n"
    "  --baseline RUN   the run the percentages refer to, by its name in the tables (default the first)\n"
    "  --resume         keep every run whose folder holds this plan's result (same inputs fingerprint)\n"
    "  --merge          only rebuild the tables from the folders (e.g. after --shard runs)\n"
    "  --list           print the run commands and exit\n"
    "  --shard K/N      run every N-th combination, starting at the K-th\n"
    "  --keep-sis       keep each fishhook's SIS pre-run files in its folder's sis/\n"
    "  --critical-speed LO:HI  per run, bisect the lowest entrance speed (km/h) that meets --criterion\n"
    "                   (lift: both tyres of a side unloaded, default; height: lifted lift_height_m;\n"
    "                   rollover) to --resolution KMH (default 0.5); OUTDIR/critical.csv and critical.md\n"
    "  -h, --help       this text\n"
    "exit: 0 every run ok, 1 some not ok, 2 bad input, 3 I/O error (also OUTDIR in use, or no worker could be\n"
    "      started: the runs not started are missing), 130 interrupted\n";

enum { OPT_SCEN = 1000, OPT_SUSP, OPT_SET, OPT_VARY, OPT_BASE, OPT_RESUME, OPT_LIST, OPT_MERGE, OPT_SHARD, OPT_KEEP, OPT_CRIT, OPT_CRITERION, OPT_RES };

static int on_opt(void *user, int c, const char *arg) {
    batch *b = user;
    long v;
    switch (c) {
    case OPT_SCEN: return expand("--scenarios", arg, b->scen, &b->nscen);
    case OPT_SUSP: return expand("--suspensions", arg, b->susp, &b->nsusp);
    case OPT_SET:
        if (b->nset == MAX_SETS) return cli_error("batch", "at most %d --set options", MAX_SETS);
        b->sets[b->nset++] = arg;
        return 0;
    case OPT_VARY: return parse_vary(b, arg);
    case 'j':
        if (cli_int("batch", "-j", arg, 1, 256, &v) != 0) return -1;
        b->jobs = (int)v;
        return 0;
    case 'o': b->outdir = arg; return 0;
    case OPT_BASE: b->baseline = b->crit.baseline = arg; return 0;
    case OPT_RESUME: b->resume = 1; return 0;
    case OPT_LIST: b->list = 1; return 0;
    case OPT_MERGE: b->merge = 1; return 0;
    case OPT_KEEP: b->keep_sis = 1; return 0;
    case OPT_CRIT: return crit_parse_range(&b->crit, arg);
    case OPT_CRITERION: return crit_parse_criterion(&b->crit, arg);
    case OPT_RES: return crit_parse_resolution(&b->crit, arg);
    case OPT_SHARD:
        if (cli_shard(arg, &b->shard_k, &b->shard_n) != 0)
            return cli_error("batch", "--shard '%.40s': K/N with whole numbers 1 <= K <= N <= 100000, nothing else", arg);
        return 0;
    }
    return 0;
}

static int validate(batch *b);
static int parse(batch *b, int argc, char **argv) {
    static const struct option lo[] = {
        { "scenarios", required_argument, NULL, OPT_SCEN }, { "suspensions", required_argument, NULL, OPT_SUSP },
        { "set", required_argument, NULL, OPT_SET }, { "vary", required_argument, NULL, OPT_VARY },
        { "jobs", required_argument, NULL, 'j' }, { "out", required_argument, NULL, 'o' },
        { "baseline", required_argument, NULL, OPT_BASE }, { "resume", no_argument, NULL, OPT_RESUME },
        { "list", no_argument, NULL, OPT_LIST }, { "merge", no_argument, NULL, OPT_MERGE },
        { "shard", required_argument, NULL, OPT_SHARD }, { "keep-sis", no_argument, NULL, OPT_KEEP },
        { "critical-speed", required_argument, NULL, OPT_CRIT }, { "criterion", required_argument, NULL, OPT_CRITERION },
        { "resolution", required_argument, NULL, OPT_RES }, { NULL, 0, NULL, 0 } };
    const cli_parse p = { "batch", usage_batch, "j:o:", lo, 0, 0, "--scenarios", 0 };
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, b, pos, &npos);
    return rc != 0 ? rc : validate(b);
}

/* A fresh plan with batch's defaults (what an earlier call in this process allocated released). */
static void batch_release(batch *b);
static void begin(batch *b, const char *self) {
    batch_release(b);
    memset(b, 0, sizeof *b);
    b->self = self;
    b->outdir = "out/batch";
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    b->jobs = nc > 0 ? (int)nc : 1;
    b->crit.res_kmh = 0.5;
}

/* The options' bounds together, after they were all given: 0, or -1 after a message. */
static int validate(batch *b) {
    if (b->nscen == 0) return cli_error("batch", "--scenarios is needed (see ihsim batch --help)");
    /* the suspensions in the one natural order (U1..U4bar, C1..C18) whatever order they were given
     * in: the tables, the report and the plot tools list them alike */
    qsort(b->susp, (size_t)b->nsusp, sizeof *b->susp, natural);
    if (b->merge && b->shard_n)
        return cli_error("batch", "--shard %d/%d with --merge: a shard runs its part, --merge builds the tables of all "
                         "(valid: --shard K/N alone for each K, then --merge alone)", b->shard_k, b->shard_n);
    return critical_check(b);
}

/* --baseline names a run of the tables (a suspension's folder name). */
static int check_baseline(const batch *b) {
    if (!b->baseline) return 0;
    for (int r = 0; r < b->nruns; r++)
        if (!strcmp(susp_label(b, &b->runs[r]), b->baseline)) return 0;
    char eb[IH_ECHO_LEN];
    fprintf(stderr, "ihsim batch: --baseline '%s' names no run; the runs are:", ih_echo(b->baseline, eb, sizeof eb));
    for (int i = 0; i < b->nsusp; i++) fprintf(stderr, " %s", ih_plan_suspension_name(b->plan, i));
    fprintf(stderr, "\n");
    return -1;
}

/* What an earlier call in this process allocated (synth --evaluate, the options fuzzer). */
static void batch_release(batch *b) {
    free(b->runs);
    ih_plan_free(b->plan);
    for (int i = 0; i < b->nscen; i++) free(b->scen[i]);
    for (int i = 0; i < b->nsusp; i++) free(b->susp[i]);
}

/* The plan's runs and tables, after its options: the exit status. */
static int batch_main(batch *b) {
    if (plan(b) != 0 || check_baseline(b) != 0) return 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    if (b->list) return list_commands(b) == 0 ? 0 : 2;
    if (lock_outdir(b) != 0) return 3;
    if (b->crit.on) return critical(b);
    if (!b->merge) {
        fprintf(stderr, "batch: %d runs (%d scenarios x %d suspensions", b->nruns, b->nscen, b->nsusp ? b->nsusp : 1);
        for (int k = 0; k < b->nvary; k++) fprintf(stderr, " x %d %s", b->vary[k].nvalues, b->vary[k].key);
        fprintf(stderr, "%s), %d workers, into %s/\n", b->shard_n ? ", this shard" : "", b->jobs, b->outdir);
        int ex = execute(b);
        if (ex == -2) return 1; /* the wall-clock limit: its message is out; no table claims the plan */
        if (ex == -3) { /* fork failed: the tables of what finished (the rest "missing"), exit 3 as synth's chunks */
            summarise(b);
            fprintf(stderr, "ihsim: batch: the runs not started are missing; rerun with --resume to continue\n");
            return 3;
        }
        if (ex != 0) {
            summarise(b);
            fprintf(stderr, "ihsim: batch interrupted: finished runs are kept; rerun with --resume to continue\n");
            return 130;
        }
        if (b->resume) fprintf(stderr, "batch: %d runs reused (same inputs), %d run\n", b->reused, b->ran);
    }
    int bad = summarise(b), io = 0;
    for (int r = 0; r < b->nruns; r++) io += b->runs[r].exit_status == 3;
    if (bad < 0) return 3;
    if (b->shard_n && !b->merge) printf("batch: shard %d/%d: %d runs, %d not ok; ihsim batch <same plan> -o %s --merge builds the tables\n",
                                        b->shard_k, b->shard_n, b->nruns, bad, b->outdir);
    else printf("%s/summary.csv, %s/summary.md: %d runs, %d not ok\n", b->outdir, b->outdir, b->nruns, bad);
    if (io) { fprintf(stderr, "ihsim: batch: %d runs could not write their folders (the reasons above): exit 3\n", io); return 3; }
    return bad ? 1 : 0;
}

static batch the_batch; /* large; kept (reachable) until the next call releases it */

int cmd_batch(int argc, char **argv, const char *self) {
    begin(&the_batch, self);
    int rc = parse(&the_batch, argc, argv);
    if (rc != 0) return rc > 0 ? 0 : 2;
    return batch_main(&the_batch);
}

int cli_batch(const cli_batch_plan *p) {
    begin(&the_batch, p->self);
    batch *b = &the_batch;
    if (p->outdir) b->outdir = p->outdir;
    if (p->jobs > 0) b->jobs = p->jobs;
    if (!p->scenarios || expand("--scenarios", p->scenarios, b->scen, &b->nscen) != 0) return 2;
    if (p->suspensions && expand("--suspensions", p->suspensions, b->susp, &b->nsusp) != 0) return 2;
    return validate(b) != 0 ? 2 : batch_main(b);
}
