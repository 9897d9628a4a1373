/* `ihsim synth`: every way to interconnect four struts, classified, sized and ranked: argument
 * parsing, the chunks' dispatch on the pool and printing over the library's synthesis
 * (ihsim_study.h: ih_synth for the plan, ih_synth_files for its chunk files and catalogue), plus
 * --show and --evaluate's ranking. Invariants: the plan is the wirings of the space that are mirror
 * representatives and pass --types and --max-pipes; it is cut into chunks of fixed index ranges,
 * each evaluated by one worker into its own file (ih_synth_chunk_write, written atomically), so an
 * interrupted run keeps every finished chunk and a rerun (or another shard) does only what is
 * missing; the outputs are rebuilt from the chunk files in index order (ih_synth_catalogue), so
 * shards merged give the same bytes as one run. */
#define _GNU_SOURCE
#include <ctype.h>
#include <errno.h>
#include <glob.h>
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "args.h"
#include "commands.h"
#include "pool.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

#define MAX_TYPES 16

typedef struct synth {
    const char *outdir, *show, *evaluate, *design_path, *vehicle_path;
    char types[MAX_TYPES][5];
    int ntypes, max_pipes, jobs, shard_k, shard_n, merge, top, load_cases;
    double weight[4];
    ih_suspension_def design;  /* the templates (ih_synth_def's) */
    ih_vehicle_def vehicle;
    ih_synth *syn;             /* the space, the plan's filters, the evaluation (ihsim_study.h) */
    ih_synth_files *files;     /* its folder: the chunks, shards and catalogue (ihsim_study.h) */
} synth;

/* ---------------------------------------------------------------- plan */

/* 1 if chunk k holds a wiring of the plan's types (ih_synth_range_in_plan: a chunk outside every
 * chosen type's index range has nothing to evaluate; it is neither forked nor written, nor read back). */

/* ---------------------------------------------------------------- workers */

/* The pool's view of the chunks (pool.h): the plan, and the chunks that could not be written. */
typedef struct chunk_tally { const synth *y; long failed; } chunk_tally;

/* The worker of chunk k (pool.c: a signal removes its temporary and ends it): 0, or 1 after a message. */
static int run_chunk(void *ctx, long k, void *result) {
    (void)result;
    const synth *y = ((chunk_tally *)ctx)->y;
    if (ih_synth_chunk_write(y->files, k) != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 1; }
    return 0;
}

/* Chunk k is this shard's and of the plan: 1, else 0. */
static int mine(const synth *y, long k) {
    return ih_synth_chunk_in_shard(k, y->shard_k, y->shard_n) && ih_synth_chunk_in_plan(y->files, k);
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Chunk k is this shard's, of the plan and not on disk yet: 0 evaluate it, else -1 (not counted). */
static int chunk_prepare(void *ctx, long k) {
    const synth *y = ((chunk_tally *)ctx)->y;
    return mine(y, k) && !ih_synth_chunk_done(y->files, k) ? 0 : -1;
}

/* After chunk k's worker: a failure counted; one that did not end cleanly may have left its
 * temporary (SIGKILL, or a signal between its open() and its registration): the temporaries of
 * processes that are gone removed, as batch's reap does (this worker's pid is gone, having been
 * reaped; the running workers' are kept). */
static void chunk_reaped(void *ctx, long k, int status, const void *result, int stopping) {
    (void)k, (void)result, (void)stopping;
    chunk_tally *t = ctx;
    int failed = !WIFEXITED(status) || WEXITSTATUS(status) != 0;
    t->failed += failed;
    if (failed) ih_dir_recover(ih_synth_files_parts_dir(t->y->files));
}

/* Evaluate every missing chunk of this shard with -j workers on the pool; progress with ETA on stderr. */
static int compute(synth *y) {
    long n = ih_synth_chunk_count(y->files), todo = 0, own = 0;
    for (long k = 0; k < n; k++) {
        int m = mine(y, k);
        own += m;
        todo += m && !ih_synth_chunk_done(y->files, k);
    }
    if (todo == 0) return 0;
    fprintf(stderr, "synth: %ld chunks of %d wirings to evaluate (%ld done before), %d workers, into %s/\n", todo, IH_SYNTH_CHUNK,
            own - todo, y->jobs, y->outdir);
    const char *dir = ih_synth_files_parts_dir(y->files);
    if (ih_mkdirs(dir) != 0) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 3; }
    ih_dir_recover(dir); /* chunk temporaries of runs that were killed */
    double t0 = now_s();
    chunk_tally tally = { y, 0 };
    const cli_pool p = { y->jobs, n, &tally, chunk_prepare, run_chunk, chunk_reaped, 0, "synth", "chunks", todo, 0 };
    int rc = cli_pool_run(&p);
    if (rc == CLI_POOL_WALL) return 1; /* the limit's message is out; finished chunks are kept */
    if (rc == CLI_POOL_INTERRUPTED) { fprintf(stderr, "ihsim synth: interrupted: finished chunks are kept; rerun to continue\n"); return 130; }
    if (rc == CLI_POOL_FORK) { fprintf(stderr, "ihsim synth: the chunks not started are missing; rerun to continue\n"); return 3; }
    if (tally.failed) {
        fprintf(stderr, "ihsim synth: %ld chunks could not be written into %s (see above); the others are kept\n", tally.failed, dir);
        return 3;
    }
    fprintf(stderr, "synth: %ld chunks in %.1f s\n", todo, now_s() - t0);
    return 0;
}

/* ---------------------------------------------------------------- outputs */

/* The catalogue step (ih_synth_catalogue): the exit status after its message or line. */
static int outputs(synth *y) {
    if (cli_wall_expired) return 1; /* the limit's message is out: no output claims the plan */
    ih_synth_catalogue_info c;
    ih_status st = ih_synth_catalogue(y->files, &c);
    if (st == IH_ERR_INPUT) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 2; } /* a chunk missing */
    if (st != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    if (cli_wall_expired) return 1;
    printf("%s/catalogue.csv: %ld configurations, %ld feasible; pareto.csv, summary.md, top/ (%ld)\n", y->outdir, c.configurations,
           c.feasible, c.top);
    return 0;
}

/* s with every glob character (* ? [ ] \\) escaped, for a pattern or a batch list that globs:
 * a user's folder name matches only itself. 0, or -1 when it does not fit (out empty). */
static int glob_quote(const char *s, char *out, size_t len) {
    size_t k = 0;
    for (; *s && k + 2 < len; s++) {
        if (strchr("*?[]\\", *s)) out[k++] = '\\';
        out[k++] = *s;
    }
    out[k] = '\0';
    if (*s) out[0] = '\0';
    return *s ? -1 : 0;
}

/* A folder beside the design template's (its designs/ folder's sibling `sub`, or the folder itself). */
static void models_dir(const synth *y, const char *sub, char *out, size_t len) {
    char d[PATH_MAX];
    const char *slash = strrchr(y->design_path, '/');
    snprintf(d, sizeof d, "%.*s", slash ? (int)(slash - y->design_path) : 1, slash ? y->design_path : ".");
    if (sub) {
        int k = snprintf(out, len, "%s/../%s", d, sub);
        if (k < 0 || (size_t)k >= len) out[0] = '\0'; /* no folder (the design path is at most IH_PATH_MAX) */
    }
    else snprintf(out, len, "%s", d);
}

/* ---------------------------------------------------------------- one wiring, evaluation */

static int show(synth *y, const char *out) {
    char canon[IH_WIRING_LEN];
    int is_canonical = 0;
    if (ih_wiring_canonical(y->show, canon, sizeof canon, &is_canonical) != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 2; }
    ih_synth_row r;
    ih_suspension_def s;
    memset(&s, 0, sizeof s);
    if (ih_synth_evaluate_wiring(y->syn, y->show, &r, &s) != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 2; }
    if (!is_canonical) fprintf(stderr, "note: the mirror image's string is the canonical one\n");
    printf("%s\n", ih_synth_row_columns());
    ih_synth_row_write(stdout, &r);
    if (out && !r.feasible) {
        fprintf(stderr, "ihsim synth: %s is not feasible (%s): %s not written\n", r.wiring, r.reason, out);
        return 2;
    }
    if (fflush(stdout) != 0 || ferror(stdout)) {
        ih_suspension_def_release(&s);
        fprintf(stderr, "ihsim synth: stdout: cannot write\n");
        return 3;
    }
    if (out) {
        ih_file *f;
        char comment[400];
        snprintf(comment, sizeof comment, "; sized by ihsim synth --show %s\n", r.wiring);
        ih_status st = ih_file_open_path(out, &cli_io, &f);
        if (st == IH_OK && ih_suspension_write(ih_file_stream(f), &s, comment) != IH_OK) { ih_file_abort(f); st = IH_ERR_IO; }
        else if (st == IH_OK) st = ih_file_commit(f);
        ih_suspension_def_release(&s);
        if (st != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    }
    ih_suspension_def_release(&s);
    return 0;
}

/* ---------------------------------------------------------------- dynamic ranking */

#define EV_MAX_RUNS IH_SYNTH_EVAL_MAX_RUNS
#define EV_MAX_SCEN IH_SYNTH_EVAL_MAX_SCENARIOS

/* A path's stem (no folder, no .ini). */
static void stem(const char *path, char *out, size_t len) {
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strcspn(b, ".");
    snprintf(out, len, "%.*s", (int)n, b);
}

/* Append ",s" (or s when the list is empty) to the list *buf of length *n. 0, or -1 (out of memory). */
static int append(char **buf, size_t *n, size_t *cap, const char *s) {
    size_t need = *n + strlen(s) + 2;
    if (need > *cap) {
        char *b = realloc(*buf, need * 2);
        if (!b) { fprintf(stderr, "ihsim synth: out of memory\n"); return -1; }
        *buf = b;
        *cap = need * 2;
    }
    *n += (size_t)snprintf(*buf + *n, *cap - *n, "%s%s", *n ? "," : "", s);
    return 0;
}

/* Every scenario of --evaluate (comma-separated paths or globs) must load: 0, or -1 after the
 * loader's FILE:LINE message (a directory, a missing file, a bad key), before any run starts. */
static int check_scenarios(const char *list) {
    char *buf = strdup(list), *save = NULL;
    int rc = buf ? 0 : -1;
    for (char *t = buf ? strtok_r(buf, ",", &save) : NULL; t && rc == 0; t = strtok_r(NULL, ",", &save)) {
        glob_t g;
        if (glob(t, GLOB_NOCHECK, NULL, &g) != 0) { rc = -1; break; }
        for (size_t i = 0; i < g.gl_pathc && rc == 0; i++) {
            ih_model *m = NULL;
            if (ih_model_load(g.gl_pathv[i], NULL, 0, &m) != IH_OK) {
                fprintf(stderr, "ihsim: synth --evaluate: %s\n", ih_last_error());
                rc = -1;
            }
            ih_model_free(m);
        }
        globfree(&g);
    }
    free(buf);
    return rc;
}

/* What --evaluate needs before any run: --top N, a complete synth output (MANIFEST) with its
 * top01.ini, scenarios that load. 0, or 2 after a message. */
static int evaluate_ready(const synth *y) {
    char p[PATH_MAX];
    if (strchr(y->outdir, ',')) {
        fprintf(stderr, "ihsim synth: -o '%s': --evaluate needs a folder name without a comma (batch takes comma lists)\n", cli_echo(y->outdir));
        return 2;
    }
    if (y->top == 0) { fprintf(stderr, "ihsim synth: --evaluate needs --top N with N >= 1\n"); return 2; }
    snprintf(p, sizeof p, "%s/top/top01.ini", y->outdir);
    if (access(p, R_OK) != 0) {
        fprintf(stderr, "ihsim synth: %s/top/ has no top01.ini: run ihsim synth -o %s first\n", y->outdir, y->outdir);
        return 2;
    }
    if (!ih_manifest_ok(y->outdir, "top/top01.ini")) {
        fprintf(stderr, "ihsim synth: %s holds no complete synth output (its MANIFEST is missing or does not match the files): "
                "run ihsim synth -o %s again first\n", y->outdir, y->outdir);
        return 2;
    }
    return check_scenarios(y->evaluate) != 0 ? 2 : 0;
}

/* The --suspensions list (malloc'd; NULL when out of memory): the top N files, then the paper's
 * configurations beside the design template; their run names into run, counts into *nrun, *ntop. */
static char *suspension_list(const synth *y, char run[][64], int *nrun, int *ntop) {
    char *sus = NULL, p[PATH_MAX], pat[2 * PATH_MAX + 32], dir[PATH_MAX], q[2 * PATH_MAX];
    size_t n = 0, cap = 0;
    *nrun = 0;
    for (int i = 1; i <= y->top && *nrun < EV_MAX_RUNS; i++) {
        snprintf(p, sizeof p, "%s/top/top%02d.ini", y->outdir, i);
        if (access(p, R_OK) != 0) break;
        if (glob_quote(p, q, sizeof q) != 0 || append(&sus, &n, &cap, q) != 0) { free(sus); return NULL; } /* batch globs it */
        snprintf(run[(*nrun)++], 64, "top%02d", i);
    }
    *ntop = *nrun;
    glob_t g;
    models_dir(y, "suspensions", dir, sizeof dir);
    if (glob_quote(dir, q, sizeof q) != 0 || (size_t)snprintf(pat, sizeof pat, "%s/[UC][0-9]*.ini", q) >= sizeof pat) return sus;
    if (glob(pat, 0, NULL, &g) != 0) return sus;
    for (size_t i = 0; i < g.gl_pathc && *nrun < EV_MAX_RUNS; i++) {
        if (glob_quote(g.gl_pathv[i], q, sizeof q) != 0 || append(&sus, &n, &cap, q) != 0) { free(sus); sus = NULL; break; }
        stem(g.gl_pathv[i], run[(*nrun)++], 64);
    }
    globfree(&g);
    return sus;
}

/* The top N and the paper's configurations through ihsim batch on the scenarios, then ranked. */
static int evaluate(synth *y, const char *self) {
    static char run[EV_MAX_RUNS][64], scen[EV_MAX_SCEN][64], outdir[PATH_MAX], jobs[16];
    int nrun = 0, ntop = 0, nscen = 0, ready = evaluate_ready(y);
    if (ready != 0) return ready;
    char *sus = suspension_list(y, run, &nrun, &ntop), *list = strdup(y->evaluate);
    if (!sus || !list) { free(sus); free(list); fprintf(stderr, "ihsim synth: out of memory\n"); return 3; }
    for (char *s = NULL, *t = strtok_r(list, ",", &s); t && nscen < EV_MAX_SCEN; t = strtok_r(NULL, ",", &s)) stem(t, scen[nscen++], 64);
    free(list);
    snprintf(outdir, sizeof outdir, "%s/evaluate", y->outdir);
    snprintf(jobs, sizeof jobs, "%d", y->jobs);
    fprintf(stderr, "synth: ihsim batch --scenarios "); /* the plan as a command line: every word quoted for sh */
    cli_sh_word(stderr, y->evaluate);
    fprintf(stderr, " --suspensions "); /* the top ntop and the paper's configurations */
    cli_sh_word(stderr, sus);
    fprintf(stderr, " -j %s -o ", jobs);
    cli_sh_word(stderr, outdir);
    fputc('\n', stderr);
    fflush(NULL);
    const cli_batch_plan plan = { y->evaluate, sus, y->jobs, outdir, self }; /* batch's C call: no argv */
    int rc = cli_batch(&plan);
    free(sus);
    if (cli_wall_expired) return 1; /* the limit's message is out: no ranking of a part of the runs */
    if (rc > 1) return rc;
    const char *sp[EV_MAX_SCEN], *rp[EV_MAX_RUNS];
    for (int i = 0; i < nscen; i++) sp[i] = scen[i];
    for (int i = 0; i < nrun; i++) rp[i] = run[i];
    if (ih_synth_evaluate_rank(y->outdir, sp, nscen, rp, nrun, &cli_io) != IH_OK) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
    if (rc == 1) fprintf(stderr, "ihsim: synth --evaluate: some runs did not end ok: they are listed, not ranked, in %s/evaluate/ranking.md\n", y->outdir);
    printf("%s/evaluate/ranking.md: the top %d and the paper's %d configurations on %d scenarios, by mean rank; "
           "the batch's tables beside it\n", y->outdir, ntop, nrun - ntop, nscen);
    return rc;
}

/* ---------------------------------------------------------------- command */

/* One synth at a time writes OUTDIR's outputs (the folder's lock, for the whole process); a shard
 * that only computes chunks takes its own lock, so the shards of an array run side by side. */
static int lock_outdir(const synth *y) {
    char name[64];
    snprintf(name, sizeof name, ".ihsim.shard%d-%d.lock", y->shard_k, y->shard_n);
    int fd = y->shard_n && !y->merge && !y->evaluate ? ih_dir_lock_named(y->outdir, name) : ih_dir_lock(y->outdir);
    if (fd < 0) { fprintf(stderr, "ihsim: synth: %s\n", ih_last_error()); return -1; }
    return 0; /* held until the process ends (the workers inherit it) */
}

static const char usage_synth[] =
    "usage: ihsim synth [--types LIST] [--max-pipes N] [-j N] [--shard K/N] [--merge] [--top N] [--weights B,R,P,W]\n"
    "                   [--design FILE] [--vehicle FILE] [--no-load-cases] [-o DIR]\n"
    "       ihsim synth --show WIRING [-o SUSPENSION.ini]\n"
    "       ihsim synth --evaluate SCENARIOS [--top N] [-o DIR]\n"
    "  Enumerate every wiring of four struts (types A or B per corner, the 12 ports partitioned into lines;\n"
    "  left-right mirrors counted once: 125 714), classify each (DOF, LESIS order, ESIS class, feasibility),\n"
    "  size every feasible one as ihsim size does (1.5 Hz, 5 MPa, identical load capacity) and compute its\n"
    "  fixed-body properties at design height and +-0.04 m and four load cases (docs/SYNTHESIS.md).\n"
    "  Writes DIR/catalogue.csv, pareto.csv, summary.md and top/ (default DIR out/synth); a rerun resumes.\n"
    "  --types LIST      type strings in fl fr rl rr order, comma-separated (BBBB,AABB); default all 16\n"
    "  --max-pipes N     only wirings of at most N pipes\n"
    "  --shard K/N       evaluate every N-th chunk from the K-th; --merge then builds the outputs\n"
    "  --top N           ready-to-run suspension files of the best N (default 10) under --weights (default the\n"
    "                    paper's 0.3,0.5,0.1,0.1 on bounce, roll, pitch, warp)\n"
    "  --design FILE     the design template (default models/designs/C1.ini: loads, geometry, targets, fluid)\n"
    "  --vehicle FILE    the vehicle of the load cases (default models/vehicles/truck_2axle.ini)\n"
    "  --show WIRING     evaluate one wiring (e.g. BBBB:fl1-rr3,fl3-rr1,fr1-rl3,fr3-rl1); -o writes it sized\n"
    "  --evaluate SCENARIOS  run the top N and the paper's configurations through ihsim batch on them\n"
    "  --max-wall-s S    stop the workers (exit 1; finished chunks kept) after S seconds (default 3600)\n"
    "  -h, --help        this text\n"
    "exit: 0 ok, 1 some --evaluate runs not ok, 2 bad input, 3 I/O error (also DIR in use by another ihsim), 130 interrupted\n";

enum { OPT_TYPES = 1000, OPT_MAXP, OPT_SHARD, OPT_MERGE, OPT_TOP, OPT_WEIGHTS, OPT_SHOW, OPT_EVAL, OPT_DESIGN, OPT_VEHICLE, OPT_NOLOAD };

static int cmp_types(const void *a, const void *b) { return strcmp(a, b); }

/* Four finite weights >= 0, not all zero, comma-separated, nothing after them. */
static int parse_weights(const char *arg, double w[4]) {
    char buf[256], *p = buf;
    if (strlen(arg) >= sizeof buf) return -1;
    snprintf(buf, sizeof buf, "%s", arg);
    double sum = 0;
    for (int i = 0; i < 4; i++) {
        char *end = strchr(p, i < 3 ? ',' : '\0');
        if (!end) return -1;
        *end = '\0';
        if (ih_parse_double(p, &w[i]) != 0 || !isfinite(w[i]) || w[i] < 0 || w[i] > 1e6) return -1;
        sum += w[i];
        p = end + 1;
    }
    return sum > 0 ? 0 : -1;
}

static int on_opt(void *user, int c, const char *arg) {
    synth *y = user;
    long v;
    switch (c) {
    case 'o': y->outdir = arg; return 0;
    case 'j': if (cli_int("synth", "-j", arg, 1, 256, &v) != 0) return -1; y->jobs = (int)v; return 0;
    case OPT_MAXP: if (cli_int("synth", "--max-pipes", arg, 0, 20, &v) != 0) return -1; y->max_pipes = (int)v; return 0;
    case OPT_TOP: if (cli_int("synth", "--top", arg, 0, 1000, &v) != 0) return -1; y->top = (int)v; return 0;
    case OPT_MERGE: y->merge = 1; return 0;
    case OPT_NOLOAD: y->load_cases = 0; return 0;
    case OPT_SHOW: y->show = arg; return 0;
    case OPT_EVAL: y->evaluate = arg; return 0;
    case OPT_DESIGN: y->design_path = arg; return 0;
    case OPT_VEHICLE: y->vehicle_path = arg; return 0;
    case OPT_SHARD:
        if (cli_shard(arg, &y->shard_k, &y->shard_n) != 0)
            return cli_error("synth", "--shard '%s': K/N with 1 <= K <= N <= 100000", cli_echo(arg));
        return 0;
    case OPT_WEIGHTS:
        if (parse_weights(arg, y->weight) != 0)
            return cli_error("synth", "--weights '%s': four numbers B,R,P,W, each finite and 0..1e6, not all 0", cli_echo(arg));
        return 0;
    case OPT_TYPES: {
        char buf[256];
        if (strlen(arg) >= sizeof buf) return cli_error("synth", "--types: at most %zu characters", sizeof buf - 1);
        snprintf(buf, sizeof buf, "%s", arg);
        if (!buf[0] || buf[0] == ',' || buf[strlen(buf) - 1] == ',' || strstr(buf, ",,"))
            return cli_error("synth", "--types '%s': type strings such as BBBB,AABB, comma-separated, none empty", cli_echo(arg));
        for (char *s = NULL, *t = strtok_r(buf, ",", &s); t; t = strtok_r(NULL, ",", &s)) {
            char u[5] = "", m[5];
            for (int k = 0; k < 4 && t[k]; k++) u[k] = (char)toupper((unsigned char)t[k]);
            if (strlen(t) != 4 || strspn(u, "AB") != 4)
                return cli_error("synth", "--types '%s': four letters A or B (fl fr rl rr), comma-separated", cli_echo(t));
            /* a configuration is filed under the smaller of its type string and its mirror's */
            snprintf(m, sizeof m, "%c%c%c%c", u[1], u[0], u[3], u[2]);
            const char *key = strcmp(m, u) < 0 ? m : u;
            int dup = 0;
            for (int i = 0; i < y->ntypes; i++) dup |= !strcmp(y->types[i], key);
            if (dup) continue;
            if (y->ntypes == MAX_TYPES) return cli_error("synth", "--types: at most %d type strings", MAX_TYPES);
            snprintf(y->types[y->ntypes++], 5, "%s", key);
        }
        qsort(y->types, (size_t)y->ntypes, sizeof y->types[0], cmp_types); /* the plan does not depend on the order */
        return 0;
    }
    }
    return 0;
}

static int make_synth(synth *y);
static int run_plan(synth *y, const char *self);

int cmd_synth(int argc, char **argv, const char *self) {
    static const struct option lo[] = {
        { "out", required_argument, NULL, 'o' }, { "jobs", required_argument, NULL, 'j' }, { "types", required_argument, NULL, OPT_TYPES },
        { "max-pipes", required_argument, NULL, OPT_MAXP }, { "shard", required_argument, NULL, OPT_SHARD },
        { "merge", no_argument, NULL, OPT_MERGE }, { "top", required_argument, NULL, OPT_TOP },
        { "weights", required_argument, NULL, OPT_WEIGHTS }, { "show", required_argument, NULL, OPT_SHOW },
        { "evaluate", required_argument, NULL, OPT_EVAL }, { "design", required_argument, NULL, OPT_DESIGN },
        { "vehicle", required_argument, NULL, OPT_VEHICLE }, { "no-load-cases", no_argument, NULL, OPT_NOLOAD }, { NULL, 0, NULL, 0 } };
    static synth y;
    ih_suspension_def_release(&y.design); /* a previous call's (the options fuzzer calls this in one process) */
    ih_vehicle_def_release(&y.vehicle);
    memset(&y, 0, sizeof y);
    y.outdir = NULL;
    y.max_pipes = -1;
    y.top = 10;
    y.load_cases = 1;
    y.design_path = "models/designs/C1.ini";
    y.vehicle_path = "models/vehicles/truck_2axle.ini";
    y.weight[0] = 0.3, y.weight[1] = 0.5, y.weight[2] = 0.1, y.weight[3] = 0.1;
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    y.jobs = nc > 0 ? (int)nc : 1;
    const cli_parse p = { "synth", usage_synth, "o:j:", lo, 0, 0, NULL, 2 };
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, &y, pos, &npos);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (y.merge && y.shard_n) {
        cli_error("synth", "--shard %d/%d with --merge: a shard computes its chunks, --merge builds the outputs of all "
                  "(valid: --shard K/N alone for each K, then --merge alone)", y.shard_k, y.shard_n);
        return 2;
    }
    if (ih_suspension_load_design(y.design_path, &y.design) != IH_OK || ih_vehicle_load(y.vehicle_path, NULL, 0, &y.vehicle) != IH_OK) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        return 2;
    }
    { /* the load cases take masses and geometry from the design; say so when the vehicle differs */
        const ih_design_def *d = &y.design.design;
        double m = 2 * (d->m_corner_kg[0] + d->m_corner_kg[1]);
        if (fabs(y.vehicle.mass_kg - m) > 1e-6 * m || fabs(y.vehicle.lf_m - d->lf_m) > 1e-9 || fabs(y.vehicle.lr_m - d->lr_m) > 1e-9)
            fprintf(stderr, "note: %s has %.6g kg, lf %.4g m, lr %.4g m; the load cases use the design's %.6g kg, %.4g m, %.4g m "
                    "(%s) and the vehicle's tyres and unsprung masses\n", y.vehicle_path, y.vehicle.mass_kg, y.vehicle.lf_m,
                    y.vehicle.lr_m, m, d->lf_m, d->lr_m, y.design_path);
    }
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    rc = make_synth(&y);
    if (rc != 0) return rc;
    if (y.show) rc = show(&y, y.outdir);
    else rc = run_plan(&y, self);
    ih_synth_free(y.syn);
    y.syn = NULL;
    ih_suspension_def_release(&y.design);
    ih_vehicle_def_release(&y.vehicle);
    return rc;
}

/* The library's synthesis of the templates and the plan's filters: 0, or the exit status after a
 * message. */
static int make_synth(synth *y) {
    const char *types[MAX_TYPES];
    for (int i = 0; i < y->ntypes; i++) types[i] = y->types[i];
    ih_synth_def def = ih_synth_default_def();
    def.design = &y->design;
    def.vehicle = &y->vehicle;
    def.load_cases = y->load_cases;
    def.types = types;
    def.ntypes = y->ntypes;
    def.max_pipes = y->max_pipes;
    ih_status st = ih_synth_create(&def, &y->syn);
    if (st == IH_ERR_IO) { fprintf(stderr, "ihsim synth: out of memory\n"); return 3; }
    if (st != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 2; }
    return 0;
}

/* The plan's chunks, then the outputs (or --evaluate's runs): the exit status. */
static int run_plan(synth *y, const char *self) {
    int rc;
    if (!y->outdir) y->outdir = "out/synth";
    if (strlen(y->outdir) > PATH_MAX - 200) /* room for parts/PLAN/chunk_N.csv, evaluate/SCENARIO/RUN/... */
        return cli_error("synth", "-o: %zu characters (valid: at most %d, the system's PATH_MAX less room for synth's own names)",
                         strlen(y->outdir), PATH_MAX - 200) ? 2 : 2;
    if (lock_outdir(y) != 0) return 3;
    if (y->evaluate) return evaluate(y, self);
    ih_synth_files_def fd = ih_synth_files_default_def();
    fd.outdir = y->outdir;
    fd.design_path = y->design_path;
    fd.vehicle_path = y->vehicle_path;
    fd.io = &cli_io;
    memcpy(fd.weight, y->weight, sizeof fd.weight);
    fd.top = y->top;
    ih_status st = ih_synth_files_create(y->syn, &fd, &y->files);
    if (st != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return st == IH_ERR_IO ? 3 : 2; }
    rc = y->merge ? 0 : compute(y);
    if (rc == 0 && (y->shard_n == 0 || y->merge)) rc = outputs(y);
    else if (rc == 0) printf("synth: shard %d/%d done; ihsim synth --merge (same plan, -o %s) builds the outputs\n", y->shard_k, y->shard_n, y->outdir);
    ih_synth_files_free(y->files);
    y->files = NULL;
    return rc;
}
