#define _GNU_SOURCE
/* `ihsim batch`: every scenario x suspension x parameter combination, in worker processes: the
 * options, the pool's dispatch and the messages over the library's batch execution
 * (ihsim_study.h: ih_plan, ih_batch_run, ih_batch_table_*, ih_critical_study_*).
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
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

#define MAX_FILES 256
#define MAX_VARY 8
#define MAX_VALUES 32
#define MAX_SETS 64
#define MAX_RUNS IH_PLAN_MAX_RUNS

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
    const ih_model *model;      /* its lead run's model (ih_batch_sis_groups): its result is keyed by its inputs */
    int ok;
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

static int natural(const void *a, const void *b) { return ih_natcmp(*(char *const *)a, *(char *const *)b); }

/* Comma-separated paths or globs, each glob in the one natural order (U1..U4, C1, C2, ..., C10, C18:
 * ih_natcmp), duplicates dropped. */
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

/* ---------------------------------------------------------------- run folders */

/* The worker of run i (pool.c has set its signals): the run into its folder (ih_batch_run, with
 * the shared pre-run's angle when it has one), its exit status. */
static int child(void *ctx, long i, void *result) {
    (void)result;
    const batch *b = ctx;
    const run_item *r = &b->runs[i];
    ih_run_options o = cli_run_options();
    o.keep_sis_trace = b->keep_sis;
    double sis = r->sis >= 0 && b->sis[r->sis].ok ? b->sis[r->sis].delta_deg : NAN;
    ih_status st = ih_batch_run(b->plan, (int)i, &o, sis);
    if (st == IH_ERR_IO) /* the reason, as it happened, naming the folder once */
        fprintf(stderr, "ihsim: %s%s%s\n", strncmp(ih_last_error(), r->dir, strlen(r->dir)) ? r->dir : "",
                strncmp(ih_last_error(), r->dir, strlen(r->dir)) ? ": " : "", ih_last_error());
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
        ih_batch_run_failed(b->plan, (int)i, "crash", msg, &cli_io);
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
    size_t n = (size_t)(b->nruns > 0 ? b->nruns : 1);
    int *group = calloc(n, sizeof *group), *lead = calloc(n, sizeof *lead), nshared = 0, users = 0;
    b->sis = calloc(n, sizeof *b->sis);
    if (!group || !lead || !b->sis || ih_batch_sis_groups(b->plan, b->resume, group, lead, &nshared) != IH_OK) {
        free(group), free(lead), free(b->sis), b->sis = NULL; /* each run its own */
        return CLI_POOL_OK;
    }
    for (int i = 0; i < b->nruns; i++) users += (b->runs[i].sis = group[i]) >= 0;
    for (int g = 0; g < nshared; g++) b->sis[g] = (shared_sis){ b->runs[lead[g]].model, 0, NAN };
    free(group);
    free(lead);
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

/* Rebuild the tables from the run folders (the library's ih_batch_table; a shard only reads them:
 * the tables are --merge's), the runs not ok named on stderr; the number of runs that did not end
 * "ok", or -1 when the tables could not be written. */
static int summarise(const batch *b) {
    int *exit_status = calloc((size_t)(b->nruns > 0 ? b->nruns : 1), sizeof *exit_status);
    ih_batch_table *t = NULL;
    for (int r = 0; exit_status && r < b->nruns; r++) exit_status[r] = b->runs[r].exit_status;
    ih_status st = exit_status ? ih_batch_table_read(b->plan, exit_status, &t) : IH_ERR_IO;
    free(exit_status);
    if (st != IH_OK) return -1;
    int bad = ih_batch_table_not_ok(t), missing = 0, stale = 0;
    int rc = b->shard_n && !b->merge ? 0 : ih_batch_table_write(t, b->baseline, &cli_io) != IH_OK;
    if (rc) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    for (int r = 0; r < b->nruns && !rc; r++) {
        const char *status = ih_batch_table_status(t, r);
        if (!strcmp(status, "missing")) missing++;
        else if (!strcmp(status, "stale")) stale++;
        else if (strcmp(status, "ok") != 0) fprintf(stderr, "  %s: %s %s\n", b->runs[r].dir, status, ih_batch_table_message(t, r));
    }
    if (missing) fprintf(stderr, "  %d runs have no results yet (missing)\n", missing);
    if (stale) fprintf(stderr, "  %d runs hold results of other inputs or of an older ihsim (stale: rerun them)\n", stale);
    ih_batch_table_free(t);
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

/* One round of the bisections: the study's runs (round) on the worker pool, in place of the
 * plan's for the pool's callbacks (--merge: only named); each run's exit status into exit_status
 * (round's count). 0, -1 when stopped, -3 when fork failed (its message printed). */
static int crit_round(batch *b, const ih_plan *round, int *exit_status) {
    run_item *base = b->runs;
    ih_plan *whole = b->plan;
    int nbase = b->nruns;
    b->runs = NULL;
    b->plan = (ih_plan *)round; /* only read: ih_plan_get, ih_plan_run_done, ih_batch_run */
    int rc = take_runs(b, round);
    if (rc == 0 && !b->merge) rc = execute(b); /* -1, -2 stopped; -3 fork failed */
    for (int i = 0; rc == 0 && i < b->nruns; i++) exit_status[i] = b->runs[i].exit_status;
    free(b->runs);
    b->runs = base;
    b->nruns = nbase;
    b->plan = whole;
    return rc == 0 ? 0 : rc == -3 ? -3 : -1;
}

/* Rounds until every bisection has ended (the library's bookkeeping, ih_critical_study): 0, -1
 * when a round was stopped, -3 when its fork failed. */
static int bisect_all(batch *b, ih_critical_study *s) {
    int *exit_status = calloc((size_t)(b->nruns > 0 ? b->nruns : 1), sizeof *exit_status);
    if (!exit_status) return cli_error("batch", "out of memory");
    int rc = 0;
    for (;;) {
        const ih_plan *round = NULL;
        if (ih_critical_study_next(s, &round) != IH_OK) { rc = cli_error("batch", "%s", ih_last_error()); break; }
        if (!round) break;
        if ((rc = crit_round(b, round, exit_status)) != 0) break;
        ih_critical_study_take(s, exit_status);
    }
    free(exit_status);
    return rc;
}

/* The bounds of --critical-speed, before any run (too many runs, --list; a ride scenario is refused
 * when the study is created). */
static int critical_check(batch *b) {
    if (crit_check(&b->crit, plan_size(b), MAX_RUNS) != 0) return -1;
    if (!b->crit.on) return 0;
    if (b->list) return cli_error("batch", "--list with --critical-speed: a bisection's speeds depend on its runs "
                                  "(valid: --shard K/N, then --merge)");
    return 0;
}

/* The study's tables: OUTDIR's (not a shard's), the console's; the exit status after ended. */
static int crit_report(const batch *b, const ih_critical_study *s, int ended) {
    int bad = ih_critical_study_not_found(s), write = !b->shard_n || b->merge;
    int io = write && ih_critical_study_write(s, &cli_io) != IH_OK;
    if (io) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    char *text = NULL;
    if (ih_critical_study_text(s, 0, &text) == IH_OK) fputs(text, stdout);
    ih_free(text);
    if (write) printf("%s/critical.csv, %s/critical.md: %d bisections, %d without a critical speed\n", b->outdir, b->outdir,
                      b->nruns, bad);
    if (ended == -3) fprintf(stderr, "ihsim: batch: the bisections not finished are incomplete; rerun to continue\n");
    return ended == -1 ? 130 : io || ended == -3 ? 3 : bad ? 1 : 0;
}

/* The study of --critical-speed over the plan (the library refuses a ride scenario), before OUTDIR is
 * touched: 0, or the exit status after a message. */
static int crit_create(const batch *b, ih_critical_study **s) {
    ih_critical_study_def d = ih_critical_study_default_def();
    d.lo_kmh = b->crit.lo_kmh;
    d.hi_kmh = b->crit.hi_kmh;
    d.resolution_kmh = b->crit.res_kmh;
    d.criterion = b->crit.criterion;
    d.baseline = b->crit.baseline;
    ih_status st = ih_critical_study_create(b->plan, &d, s);
    if (st != IH_OK) { cli_error("batch", "%s", ih_last_error()); return st == IH_ERR_IO ? 3 : 2; }
    return 0;
}

/* Every run of the plan bisected (s is freed here); the exit status. */
static int critical(batch *b, ih_critical_study *s) {
    fprintf(stderr, "batch: %d critical-speed bisections of up to %d runs, %d workers, into %s/\n", b->nruns,
            crit_runs_per_item(&b->crit), b->jobs, b->outdir);
    int rc = crit_report(b, s, bisect_all(b, s));
    ih_critical_study_free(s);
    if (b->resume) fprintf(stderr, "batch: %d runs reused (same inputs), %d run\n", b->reused, b->ran);
    if (rc == 130) fprintf(stderr, "ihsim: batch interrupted: finished runs are kept; rerun with --resume to continue\n");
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
        if (!strcmp(ih_plan_suspension_name(b->plan, b->runs[r].susp), b->baseline)) return 0;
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
    ih_critical_study *cs = NULL;
    int rc = b->crit.on ? crit_create(b, &cs) : 0;
    if (rc != 0 || cli_dry_run) { ih_critical_study_free(cs); return rc; } /* dry run: the options fuzzer */
    if (b->list) return list_commands(b) == 0 ? 0 : 2;
    if (lock_outdir(b) != 0) { ih_critical_study_free(cs); return 3; }
    if (cs) return critical(b, cs);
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
