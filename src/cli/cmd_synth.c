/* `ihsim synth`: every way to interconnect four struts, classified, sized and ranked.
 * Invariants: the plan is the wirings of the space (ihsim_study.h's ih_synth) that are mirror
 * representatives and pass --types and --max-pipes; it is cut into chunks of fixed index ranges,
 * each evaluated by one worker into its own file (written atomically), so an interrupted run keeps
 * every finished chunk and a rerun (or another shard) does only what is missing; the outputs are
 * rebuilt from the chunk files in index order, so shards merged give the same bytes as one run. */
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
#include "table.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

#define CHUNK 512
#define MAX_TYPES 16

typedef struct synth {
    const char *outdir, *show, *evaluate, *design_path, *vehicle_path;
    char types[MAX_TYPES][5];
    int ntypes, max_pipes, jobs, shard_k, shard_n, merge, top, load_cases;
    double weight[4];
    ih_suspension_def design;  /* the templates (ih_synth_def's) */
    ih_vehicle_def vehicle;
    ih_synth *syn;             /* the space, the plan's filters, the evaluation (ihsim_study.h) */
    char plan_id[32];
} synth;

/* ---------------------------------------------------------------- plan */

/* 1 if chunk k holds a wiring of the plan's types (ih_synth_range_in_plan: a chunk outside every
 * chosen type's index range has nothing to evaluate; it is neither forked nor written, nor read back). */
static int chunk_in_plan(const synth *y, long k) { return ih_synth_range_in_plan(y->syn, k * CHUNK, k * CHUNK + CHUNK); }

/* The plan's id (the chunk files' folder): its filters, ihsim's version and the bytes of the design
 * and vehicle templates, so that changing any of them starts a new plan instead of mixing rows. */
static void plan_id(synth *y) {
    char buf[512];
    int n = snprintf(buf, sizeof buf, "%s|%d|%d|", IH_VERSION, y->max_pipes, y->load_cases);
    for (int i = 0; i < y->ntypes; i++) n += snprintf(buf + n, sizeof buf - (size_t)n, "%s,", y->types[i]);
    unsigned long long h = ih_fnv(IH_FNV_START, buf, (size_t)n);
    h = ih_fnv_file(ih_fnv_file(h, y->design_path), y->vehicle_path);
    snprintf(y->plan_id, sizeof y->plan_id, "%016llx", h);
}

static long nchunks(const synth *y) { return (ih_synth_space_size(y->syn) + CHUNK - 1) / CHUNK; }

static void chunk_path(const synth *y, long k, char *out, size_t len) {
    snprintf(out, len, "%s/parts/%s/chunk_%06ld.csv", y->outdir, y->plan_id, k);
}

/* ---------------------------------------------------------------- rows as CSV */

static const char *const row_cols =
    "index,wiring,types,pipes,lines,dof,lesis_order,feasible,reason,k_bounce_front_N_per_m,k_bounce_rear_N_per_m,"
    "f_bounce_front_Hz,f_bounce_rear_Hz,k_roll_Nm_per_rad,k_pitch_Nm_per_rad,k_warp_Nm_per_rad,rsdr,"
    "k_roll_m004_Nm_per_rad,k_roll_p004_Nm_per_rad,k_pitch_m004_Nm_per_rad,k_pitch_p004_Nm_per_rad,"
    "k_warp_m004_Nm_per_rad,k_warp_p004_Nm_per_rad,rsdr_m004,rsdr_p004,c_bounce_front_N,c_bounce_rear_N,"
    "c_roll_front_Nm,c_roll_rear_Nm,vpi_scale_bounce,vpi_scale_roll,vpi_scale_pitch,vpi_scale_warp,vpi,"
    "p_load_min_Pa,p_load_max_Pa,level_deg_max,esis";

static void num(FILE *f, double x) {
    if (isfinite(x)) fprintf(f, ",%.9g", x);
    else fprintf(f, ",");
}

static void write_row(FILE *f, const ih_synth_row *r) {
    fprintf(f, "%ld,\"%s\",%.4s,%d,%d,%d,%d,%d,\"%s\"", r->index, r->wiring, r->wiring, r->pipes, r->lines, r->dof, r->lesis_order,
            r->feasible, r->reason);
    int ok = r->feasible;
    const double v[] = { r->k_bounce_front[0], r->k_bounce_rear[0], r->f_bounce_front_Hz, r->f_bounce_rear_Hz, r->k_roll[0],
                         r->k_pitch[0], r->k_warp[0], r->rsdr[0], r->k_roll[1], r->k_roll[2], r->k_pitch[1], r->k_pitch[2],
                         r->k_warp[1], r->k_warp[2], r->rsdr[1], r->rsdr[2], r->c_bounce_front, r->c_bounce_rear,
                         r->c_roll_front, r->c_roll_rear, r->vpi_scale[0], r->vpi_scale[1], r->vpi_scale[2], r->vpi_scale[3],
                         r->vpi, r->p_load_min_Pa, r->p_load_max_Pa, r->level_deg_max };
    int has_props = r->k_bounce_front[0] > 0;
    for (size_t i = 0; i < sizeof v / sizeof *v; i++) num(f, has_props || ok ? v[i] : NAN);
    fprintf(f, ",%s\n", r->esis);
}

/* ---------------------------------------------------------------- workers */

/* The pool's view of the chunks (pool.h): the plan, and the chunks that could not be written. */
typedef struct chunk_tally { const synth *y; long failed; } chunk_tally;

/* The worker of chunk k (pool.c: a signal removes its temporary and ends it): 0, or 1 after a message. */
static int run_chunk(void *ctx, long k, void *result) {
    (void)result;
    const synth *y = ((chunk_tally *)ctx)->y;
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s/parts/%s", y->outdir, y->plan_id);
    ih_file *f;
    char name[64];
    snprintf(name, sizeof name, "chunk_%06ld.csv", k);
    if (ih_file_open(dir, name, &cli_io, &f) != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 1; }
    long size = ih_synth_space_size(y->syn), lo = k * CHUNK, hi = lo + CHUNK < size ? lo + CHUNK : size;
    for (long i = lo; i < hi; i++) {
        if (!ih_synth_in_plan(y->syn, i)) continue;
        ih_synth_row r;
        if (ih_synth_evaluate(y->syn, i, &r) == IH_ERR_SOLVER) { r.feasible = 0; snprintf(r.reason, sizeof r.reason, "internal error"); }
        write_row(ih_file_stream(f), &r);
    }
    if (ih_file_commit(f) != IH_OK) { fprintf(stderr, "ihsim synth: %s\n", ih_last_error()); return 1; }
    return 0;
}

static int chunk_done(const synth *y, long k) {
    char p[PATH_MAX];
    chunk_path(y, k, p, sizeof p);
    return access(p, R_OK) == 0;
}

static int mine(const synth *y, long k) { return y->shard_n == 0 || k % y->shard_n == y->shard_k - 1; }

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Chunk k is this shard's, of the plan and not on disk yet: 0 evaluate it, else -1 (not counted). */
static int chunk_prepare(void *ctx, long k) {
    const synth *y = ((chunk_tally *)ctx)->y;
    return mine(y, k) && chunk_in_plan(y, k) && !chunk_done(y, k) ? 0 : -1;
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
    if (failed) {
        char dir[PATH_MAX];
        snprintf(dir, sizeof dir, "%s/parts/%s", t->y->outdir, t->y->plan_id);
        ih_dir_recover(dir);
    }
}

/* Evaluate every missing chunk of this shard with -j workers on the pool; progress with ETA on stderr. */
static int compute(synth *y) {
    long n = nchunks(y), todo = 0, own = 0;
    for (long k = 0; k < n; k++) {
        int m = mine(y, k) && chunk_in_plan(y, k);
        own += m;
        todo += m && !chunk_done(y, k);
    }
    if (todo == 0) return 0;
    fprintf(stderr, "synth: %ld chunks of %d wirings to evaluate (%ld done before), %d workers, into %s/\n", todo, CHUNK,
            own - todo, y->jobs, y->outdir);
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s/parts/%s", y->outdir, y->plan_id);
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

typedef struct cat_row {
    long index;
    char wiring[160], esis[160], paper[24];
    char *line;                /* the chunk file's CSV line, without its esis field */
    int pipes, dof, feasible, esis_id, lesis, pareto;
    double kb[2], kr, kp, kw, scale[4], vpi, score;
} cat_row;

typedef struct catalogue { cat_row *r; long n, cap; } catalogue;

static int field(const char *line, int k, char *out, size_t len) {
    const char *p = line;
    for (int i = 0; i < k; i++) {
        if (*p == '"') { p = strchr(p + 1, '"'); if (!p) return -1; }
        p = strchr(p, ',');
        if (!p) return -1;
        p++;
    }
    size_t n = *p == '"' ? strcspn(p + 1, "\"") : strcspn(p, ",\n");
    if (n >= len) n = len - 1; /* cut as snprintf would (the catalogue's fields are far shorter) */
    memcpy(out, *p == '"' ? p + 1 : p, n);
    out[n] = '\0';
    return 0;
}

/* The start of each field of line (quoted fields skipped whole), at most max: the count. Then
 * field(f[k], 0, ...) reads field k without scanning the line again. */
static int split_fields(const char *line, const char **f, int max) {
    const char *p = line;
    int n = 0;
    while (n < max) {
        f[n++] = p;
        if (*p == '"') { p = strchr(p + 1, '"'); if (!p) break; }
        p = strchr(p, ',');
        if (!p) break;
        p++;
    }
    return n;
}

static double fnum(const char *line, int k) {
    char b[64];
    double v;
    if (field(line, k, b, sizeof b) != 0 || ih_parse_double(b, &v) != 0) return NAN;
    return v;
}

/* Columns of row_cols used here. */
enum { C_INDEX = 0, C_WIRING = 1, C_PIPES = 3, C_DOF = 5, C_FEAS = 7, C_KBF = 9, C_KBR = 10, C_KR = 13, C_KP = 14, C_KW = 15,
       C_SB = 29, C_VPI = 33, C_ESIS = 37 };

static int read_chunks(const synth *y, catalogue *cat) {
    long n = nchunks(y);
    for (long k = 0; k < n; k++) {
        char p[PATH_MAX];
        if (!chunk_in_plan(y, k)) continue;
        chunk_path(y, k, p, sizeof p);
        FILE *f = fopen(p, "r");
        if (!f) {
            fprintf(stderr, "ihsim synth: %s is missing: run the shards that compute it first (the same --types, --max-pipes, "
                    "--design, --vehicle and load cases: the plan id %s hashes them)\n", p, y->plan_id);
            return -1;
        }
        char *line = NULL;
        size_t cap = 0;
        while (getline(&line, &cap, f) > 0) {
            if (cat->n == cat->cap) {
                cat->cap = cat->cap ? 2 * cat->cap : 4096;
                cat->r = realloc(cat->r, sizeof *cat->r * (size_t)cat->cap);
                if (!cat->r) { fclose(f); free(line); return -1; }
            }
            cat_row *r = &cat->r[cat->n++];
            memset(r, 0, sizeof *r);
            const char *fl[C_ESIS + 1];
            int nf = split_fields(line, fl, C_ESIS + 1);
#define F(k) ((k) < nf ? fl[k] : "")
            r->index = (long)fnum(F(C_INDEX), 0);
            field(F(C_WIRING), 0, r->wiring, sizeof r->wiring);
            field(F(C_ESIS), 0, r->esis, sizeof r->esis);
            r->pipes = (int)fnum(F(C_PIPES), 0);
            r->dof = (int)fnum(F(C_DOF), 0);
            r->feasible = (int)fnum(F(C_FEAS), 0);
            r->kb[0] = fnum(F(C_KBF), 0);
            r->kb[1] = fnum(F(C_KBR), 0);
            r->kr = fnum(F(C_KR), 0);
            r->kp = fnum(F(C_KP), 0);
            r->kw = fnum(F(C_KW), 0);
            for (int i = 0; i < 4; i++) r->scale[i] = fnum(F(C_SB + i), 0);
            r->vpi = fnum(F(C_VPI), 0);
#undef F
            char *last = strrchr(line, ',');
            if (last) *last = '\0';
            r->line = strdup(line);
        }
        free(line);
        fclose(f);
    }
    return 0;
}

static int cmp_esis(const void *a, const void *b) {
    const cat_row *x = *(cat_row *const *)a, *y = *(cat_row *const *)b;
    int c = strcmp(x->esis, y->esis);
    return c ? c : (x->index > y->index) - (x->index < y->index);
}

/* ESIS class ids (in order of each class's first index) and LESIS flags (fewest pipes in the class). */
static void classes(catalogue *cat) {
    cat_row **p = malloc(sizeof *p * (size_t)cat->n);
    if (!p) return;
    for (long i = 0; i < cat->n; i++) p[i] = &cat->r[i];
    qsort(p, (size_t)cat->n, sizeof *p, cmp_esis);
    int id = 0;
    for (long i = 0; i < cat->n;) {
        long j = i;
        int minp = 99;
        while (j < cat->n && !strcmp(p[j]->esis, p[i]->esis)) { minp = p[j]->pipes < minp ? p[j]->pipes : minp; j++; }
        for (long k = i; k < j; k++) { p[k]->esis_id = id; p[k]->lesis = p[k]->pipes == minp; }
        id++;
        i = j;
    }
    free(p);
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

/* The paper's configurations, found by the wirings of the design inputs beside the design template
 * (models/designs/: the same names wherever ihsim runs from). */
static void paper_names(const synth *y, catalogue *cat) {
    glob_t g;
    char pat[2 * PATH_MAX + 32], dir[PATH_MAX], q[2 * PATH_MAX];
    models_dir(y, NULL, dir, sizeof dir);
    if (glob_quote(dir, q, sizeof q) != 0 || (size_t)snprintf(pat, sizeof pat, "%s/[UC][0-9]*.ini", q) >= sizeof pat) return;
    if (glob(pat, 0, NULL, &g) != 0) return;
    for (size_t i = 0; i < g.gl_pathc; i++) {
        const char *b = strrchr(g.gl_pathv[i], '/');
        b = b ? b + 1 : g.gl_pathv[i];
        if (strstr(b, "bar")) continue; /* U1bar..U4bar: U1..U4 with bars, the same wiring */
        ih_suspension_def d;
        char s[IH_WIRING_LEN];
        if (ih_suspension_load_design(g.gl_pathv[i], &d) != IH_OK) continue;
        ih_status st = ih_wiring_of_suspension(&d, s, sizeof s);
        ih_suspension_def_release(&d);
        if (st != IH_OK) continue;
        for (long k = 0; k < cat->n; k++) /* mirror images are one configuration: C3 and C4 share a row, "C3/C4" */
            if (!strcmp(cat->r[k].wiring, s)) {
                size_t l = strlen(cat->r[k].paper);
                snprintf(cat->r[k].paper + l, sizeof cat->r[k].paper - l, "%s%.*s", l ? "/" : "", (int)strcspn(b, "."), b);
            }
    }
    globfree(&g);
}

/* Bounce rate within 2 % of the target on both axles (the Pareto front's constraint). */
static int bounce_on_target(const synth *y, const cat_row *r) {
    const ih_design_def *d = &y->design.design;
    for (int a = 0; a < 2; a++) {
        double w = 2 * M_PI * d->f_bounce_Hz, k = 2 * d->m_corner_kg[a] * w * w;
        if (!(fabs(r->kb[a] / k - 1) <= 0.02)) return 0;
    }
    return 1;
}

/* The Pareto front (ih_pareto_front): roll (up), pitch (up), warp (down), pipes (down), among the
 * feasible rows with the bounce rate on target. 0, or -1 (out of memory, message set). */
static int pareto(const synth *y, catalogue *cat) {
    static const int minimise[4] = { 0, 0, 1, 1 };
    int n = (int)cat->n, rc = -1;
    double *obj = malloc(sizeof *obj * 4 * (size_t)(n ? n : 1));
    int *elig = malloc(sizeof *elig * (size_t)(n ? n : 1)), *front = malloc(sizeof *front * (size_t)(n ? n : 1));
    if (obj && elig && front) {
        for (int i = 0; i < n; i++) {
            const cat_row *r = &cat->r[i];
            double o[4] = { r->kr, r->kp, r->kw, r->pipes };
            memcpy(obj + 4 * (size_t)i, o, sizeof o);
            elig[i] = r->feasible && bounce_on_target(y, r);
        }
        rc = ih_pareto_front(obj, n, 4, minimise, elig, front) == IH_OK ? 0 : -1;
        for (int i = 0; i < n && rc == 0; i++) cat->r[i].pareto = front[i];
    } else cli_set_error("out of memory");
    free(obj);
    free(elig);
    free(front);
    return rc;
}

/* The weighted distance of the quantitative scales from the paper's targets 3 / 5 / 5 / 1 (Eq. 1). */
static void scores(const synth *y, catalogue *cat) {
    static const double target[4] = { 3, 5, 5, 1 };
    for (long i = 0; i < cat->n; i++) {
        cat_row *r = &cat->r[i];
        r->score = 0;
        for (int k = 0; k < 4; k++) r->score += y->weight[k] * fabs(r->scale[k] - target[k]);
        if (!r->feasible || !isfinite(r->score)) r->score = INFINITY;
    }
}

static int write_catalogue(const catalogue *cat, ih_file_set *set) {
    struct { FILE *f; } f = { ih_file_set_open(set, "catalogue.csv") };
    if (!f.f) return -1;
    fprintf(f.f, "%s,esis_class,lesis,pareto,score,paper_name\n", row_cols);
    for (long i = 0; i < cat->n; i++) {
        const cat_row *r = &cat->r[i];
        fprintf(f.f, "%s,%s,%d,%d,%d", r->line, r->esis, r->esis_id, r->lesis, r->pareto);
        if (isfinite(r->score)) fprintf(f.f, ",%.6g", r->score);
        else fprintf(f.f, ",");
        fprintf(f.f, ",%s\n", r->paper);
    }
    if (!(f.f = ih_file_set_open(set, "pareto.csv"))) return -1;
    fprintf(f.f, "%s,esis_class,lesis,pareto,score,paper_name\n", row_cols);
    for (long i = 0; i < cat->n; i++) {
        const cat_row *r = &cat->r[i];
        if (!r->pareto) continue;
        fprintf(f.f, "%s,%s,%d,%d,%d,%.6g,%s\n", r->line, r->esis, r->esis_id, r->lesis, r->pareto, r->score, r->paper);
    }
    return 0;
}

/* The catalogue by score, then fewer pipes, then index (ih_rank_order) into ranked (cat->n). 0, or -1. */
static int rank_by_score(const catalogue *cat, cat_row **ranked) {
    int n = (int)cat->n, rc = -1;
    double *keys = malloc(sizeof *keys * 3 * (size_t)(n ? n : 1));
    int *order = malloc(sizeof *order * (size_t)(n ? n : 1));
    if (keys && order) {
        for (int i = 0; i < n; i++) {
            double k[3] = { cat->r[i].score, cat->r[i].pipes, (double)cat->r[i].index };
            memcpy(keys + 3 * (size_t)i, k, sizeof k);
        }
        rc = ih_rank_order(keys, n, 3, order) == IH_OK ? 0 : -1;
        for (int i = 0; i < n && rc == 0; i++) ranked[i] = &cat->r[order[i]];
    } else cli_set_error("out of memory");
    free(keys);
    free(order);
    return rc;
}

/* Sized suspension files of the best N feasible ones as top/topNN.ini of the set (the commit
 * removes an earlier plan's others); how many were written, or -1. */
static long write_top(synth *y, cat_row **ranked, long n, ih_file_set *set) {
    char dir[PATH_MAX];
    if (ih_path_join(dir, sizeof dir, y->outdir, "top") != 0 || ih_mkdirs(dir) != 0) return -1;
    long written = 0;
    for (long i = 0; i < n && written < y->top; i++) {
        if (!ranked[i]->feasible || !isfinite(ranked[i]->score)) break; /* ranked: the rest are worse */
        ih_synth_row r;
        ih_suspension_def s;
        if (ih_synth_evaluate_wiring(y->syn, ranked[i]->wiring, &r, &s) != IH_OK || !r.feasible) {
            cli_set_error("%s: cannot be sized again for top/", ranked[i]->wiring);
            return -1;
        }
        char name[64], comment[600], top[24]; /* "top" and any long */
        snprintf(name, sizeof name, "top/top%02ld.ini", written + 1);
        snprintf(top, sizeof top, "top%02ld", written + 1);
        s.name = top; /* the caller's string: the release below frees the library's block only */
        snprintf(comment, sizeof comment, "; %s: rank %ld of ihsim synth (score %.4g, %d pipes, DOF %d%s%s)\n; wiring %s\n",
                 s.name, written + 1, ranked[i]->score, ranked[i]->pipes, ranked[i]->dof, ranked[i]->paper[0] ? ", the paper's " : "",
                 ranked[i]->paper, ranked[i]->wiring);
        FILE *f = ih_file_set_open(set, name);
        ih_status st = f ? ih_suspension_write(f, &s, comment) : IH_ERR_IO;
        ih_suspension_def_release(&s);
        if (st != IH_OK) return -1;
        written++;
    }
    return written;
}

static int write_summary(const synth *y, const catalogue *cat, cat_row **ranked, ih_file_set *set) {
    FILE *o = ih_file_set_open(set, "summary.md");
    if (!o) return -1;
    long nf = 0, np = 0, ncls = 0;
    for (long i = 0; i < cat->n; i++) { nf += cat->r[i].feasible; np += cat->r[i].pareto; ncls = cat->r[i].esis_id + 1 > ncls ? cat->r[i].esis_id + 1 : ncls; }
    fprintf(o, "# ihsim synth: %ld configurations, %ld feasible, %ld ESIS classes, %ld on the Pareto front\n\n", cat->n, nf, ncls, np);
    fprintf(o, "Weights of the score (bounce, roll, pitch, warp): %g %g %g %g, targets 3 5 5 1 (the paper's Eq. 1 on the "
               "quantitative scales; lower is better).\n\n", y->weight[0], y->weight[1], y->weight[2], y->weight[3]);
    fprintf(o, "## Per DOF\n\n| DOF | configurations | feasible |\n|---|---|---|\n");
    for (int d = 1; d <= 8; d++) {
        long a = 0, b = 0;
        for (long i = 0; i < cat->n; i++) if (cat->r[i].dof == d) { a++; b += cat->r[i].feasible; }
        if (a) fprintf(o, "| %d | %ld | %ld |\n", d, a, b);
    }
    fprintf(o, "\n## Per type combination (fl fr rl rr)\n\nA configuration is listed under the smaller of its type string and "
               "its mirror's (ABAA stands for BAAA too).\n\n| types | and its mirror | configurations | feasible |\n|---|---|---|---|\n");
    for (int tc = 0; tc < 16; tc++) {
        char t[5];
        for (int c = 0; c < 4; c++) t[c] = (tc >> (3 - c)) & 1 ? 'B' : 'A';
        t[4] = 0;
        long a = 0, b = 0;
        for (long i = 0; i < cat->n; i++) if (!strncmp(cat->r[i].wiring, t, 4)) { a++; b += cat->r[i].feasible; }
        char m[5] = { t[1], t[0], t[3], t[2], 0 };
        if (a) fprintf(o, "| %s | %s | %ld | %ld |\n", t, strcmp(m, t) ? m : "(itself)", a, b);
    }
    fprintf(o, "\n## The best %d by score\n\n| rank | wiring | pipes | DOF | roll N m/rad | pitch N m/rad | warp N m/rad | score | paper |\n"
               "|---|---|---|---|---|---|---|---|---|\n", y->top);
    for (long i = 0; i < cat->n && i < y->top && isfinite(ranked[i]->score); i++)
        fprintf(o, "| %ld | `%s` | %d | %d | %.4g | %.4g | %.4g | %.3f | %s |\n", i + 1, ranked[i]->wiring, ranked[i]->pipes,
                ranked[i]->dof, ranked[i]->kr, ranked[i]->kp, ranked[i]->kw, ranked[i]->score, ranked[i]->paper);
    fprintf(o, "\n## The paper's configurations\n\n| paper | wiring | feasible | DOF | pipes | Pareto | rank by score |\n"
               "|---|---|---|---|---|---|---|\n");
    for (long i = 0; i < cat->n; i++) {
        const cat_row *r = ranked[i];
        if (!r->paper[0]) continue;
        fprintf(o, "| %s | `%s` | %s | %d | %d | %s | %ld |\n", r->paper, r->wiring, r->feasible ? "yes" : "no", r->dof,
                r->pipes, r->pareto ? "yes" : "no", isfinite(r->score) ? i + 1 : 0);
    }
    fprintf(o, "\n## The Pareto front (roll up, pitch up, warp down, pipes down; bounce rate within 2 %% of the target)\n\n"
               "| wiring | pipes | DOF | roll N m/rad | pitch N m/rad | warp N m/rad | paper |\n|---|---|---|---|---|---|---|\n");
    for (long i = 0; i < cat->n; i++) {
        const cat_row *r = ranked[i];
        if (r->pareto) fprintf(o, "| `%s` | %d | %d | %.4g | %.4g | %.4g | %s |\n", r->wiring, r->pipes, r->dof, r->kr, r->kp, r->kw, r->paper);
    }
    return 0;
}

/* catalogue.csv, pareto.csv, summary.md and top/ as one set: all of them, MANIFEST last, or the
 * folder's previous set untouched. How many top files, or -1. */
static long write_outputs(synth *y, const catalogue *cat, cat_row **ranked) {
    ih_file_set *set = NULL;
    long ntop = -1;
    if (ih_file_set_new(y->outdir, &cli_io, &set) != IH_OK) return -1;
    if (write_catalogue(cat, set) != 0 || write_summary(y, cat, ranked, set) != 0 || (ntop = write_top(y, ranked, cat->n, set)) < 0) {
        ih_file_set_abort(set);
        return -1;
    }
    return ih_file_set_commit(set, "top/top[0-9][0-9]*.ini") == IH_OK ? ntop : -1;
}

static int outputs(synth *y) {
    catalogue cat = { NULL, 0, 0 };
    if (cli_wall_expired) return 1; /* the limit's message is out: no output claims the plan */
    if (read_chunks(y, &cat) != 0) return 2;
    classes(&cat);
    paper_names(y, &cat);
    scores(y, &cat);
    cat_row **ranked = malloc(sizeof *ranked * (size_t)(cat.n ? cat.n : 1));
    int rc = ranked ? 0 : 3;
    if (rc == 0 && cat.n > INT_MAX) cli_set_error("synth: %ld configurations (valid: at most %d)", cat.n, INT_MAX);
    if (rc == 0 && (cat.n > INT_MAX || pareto(y, &cat) != 0 || rank_by_score(&cat, ranked) != 0)) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        rc = 3;
    }
    long ntop = 0;
    if (rc == 0 && cli_wall_expired) rc = 1;
    if (rc == 0 && (ntop = write_outputs(y, &cat, ranked)) < 0) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        rc = 3;
    }
    if (rc == 0) {
        long nf = 0;
        for (long i = 0; i < cat.n; i++) nf += cat.r[i].feasible;
        printf("%s/catalogue.csv: %ld configurations, %ld feasible; pareto.csv, summary.md, top/ (%ld)\n", y->outdir, cat.n, nf, ntop);
    }
    for (long i = 0; i < cat.n; i++) free(cat.r[i].line);
    free(cat.r);
    free(ranked);
    return rc;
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
    printf("%s\n", row_cols);
    write_row(stdout, &r);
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

#define EV_MAX_RUNS 1100
#define EV_MAX_SCEN 16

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
        field(line, C_WIRING, w, sizeof w);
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
    return cli_natcmp(x->name, y->name); /* ties: U1..U4bar, C1..C18 */
}

/* The deciding value as ranking.md shows it: the metric's label, the value in the notation of the
 * scenario's values of that metric (table.c: 4 significant digits), the unit. */
static void ev_shown(ev_run *ev, int nrun, int r, int s) {
    double v[EV_MAX_RUNS];
    int n = 0;
    for (int q = 0; q < nrun; q++)
        if (ev[q].rank[s] && !strcmp(ev[q].what[s], ev[r].what[s])) v[n++] = ev[q].val[s];
    const tab_metric *m = tab_metric_find(ev[r].what[s]);
    char num[48];
    tab_number(num, sizeof num, tab_column_format(v, (size_t)n, 1), ev[r].val[s]);
    if (m) snprintf(ev[r].shown[s], sizeof ev[r].shown[s], "%.26s %.12s%s%.6s", m->label, num, m->unit[0] ? " " : "", m->unit);
}

/* Competition ranking of scenario s among the ok runs (ih_competition_rank), a run ahead only beyond
 * the metrics' noise floors (table.c); a failed run has none (0). */
static void competition_ranks(ev_run *ev, int nrun, int s) {
    double key[EV_MAX_RUNS], floor_abs[EV_MAX_RUNS];
    int rank[EV_MAX_RUNS];
    for (int r = 0; r < nrun; r++) {
        const tab_metric *m = tab_metric_find(ev[r].what[s]);
        key[r] = ev[r].key[s];
        floor_abs[r] = m ? m->floor_abs : 0.0;
    }
    if (ih_competition_rank(key, floor_abs, nrun, rank) != IH_OK)
        for (int r = 0; r < nrun; r++) rank[r] = 0; /* a floor below 0 in table.c: none ranked */
    for (int r = 0; r < nrun; r++) ev[r].rank[s] = rank[r];
}

/* DIR/evaluate/ranking.md and ranking.csv: each run's deciding value and rank per scenario, and its
 * mean rank over the scenarios (the order of the table), beside its static score and rank. */
static int rank_evaluation(const synth *y, char scen[][64], int nscen, char run[][64], int nrun) {
    static ev_run ev[EV_MAX_RUNS];
    char p[PATH_MAX];
    for (int r = 0; r < nrun; r++) {
        ev_run *e = &ev[r];
        memset(e, 0, sizeof *e);
        snprintf(e->name, sizeof e->name, "%.63s", run[r]);
        if (!strncmp(run[r], "top", 3)) { /* the top file's second comment line names its wiring */
            snprintf(p, sizeof p, "%s/top/%.63s.ini", y->outdir, run[r]);
            FILE *f = fopen(p, "r");
            char l1[700], l2[700];
            if (!(f && fgets(l1, sizeof l1, f) && fgets(l2, sizeof l2, f) && sscanf(l2, "; wiring %159s", e->wiring) == 1)) e->wiring[0] = 0;
            if (f) fclose(f);
        }
        for (int s = 0; s < nscen; s++) {
            snprintf(p, sizeof p, "%s/evaluate/%.63s/%.63s/summary.json", y->outdir, scen[s], run[r]);
            json_error_t je;
            json_t *j = json_load_file(p, 0, &je);
            if (j) { deciding(j, &e->key[s], &e->val[s], &e->what[s], e->shown[s], sizeof e->shown[s]); json_decref(j); }
            else { e->key[s] = e->val[s] = NAN; e->what[s] = ""; snprintf(e->shown[s], sizeof e->shown[s], "missing"); }
        }
    }
    static_ranks(y->outdir, ev, nrun);
    for (int s = 0; s < nscen; s++) competition_ranks(ev, nrun, s);
    for (int r = 0; r < nrun; r++) { /* over the scenarios it ran; NAN when it ran none */
        int nok = 0;
        ev[r].mean_rank = 0;
        for (int s = 0; s < nscen; s++) { nok += ev[r].rank[s] > 0; ev[r].mean_rank += ev[r].rank[s]; }
        ev[r].mean_rank = nok ? ev[r].mean_rank / nok : NAN;
    }
    qsort(ev, (size_t)nrun, sizeof *ev, cmp_mean);
    char dir[PATH_MAX];
    snprintf(dir, sizeof dir, "%s/evaluate", y->outdir);
    ih_file *mdf, *csf;
    if (ih_file_open(dir, "ranking.md", &cli_io, &mdf) != IH_OK) return -1;
    if (ih_file_open(dir, "ranking.csv", &cli_io, &csf) != IH_OK) { ih_file_abort(mdf); return -1; }
    struct { FILE *f; } md = { ih_file_stream(mdf) }, cs = { ih_file_stream(csf) };
    fprintf(md.f, "# ihsim synth --evaluate: %d configurations on %d scenarios\n\n"
                  "Per scenario the deciding value (ride: Wk-weighted vertical acceleration RMS; braking: stopping distance; "
                  "handling: no rollover, then a later one, then the lowest peak LTR) and the rank in it (a run is ahead only "
                  "beyond the metric's noise floor, docs/TABLES.md: values within it tie); the table is in order "
                  "of the mean rank. Static: the score and rank in catalogue.csv.\n\n| run | wiring / paper | static score (rank) |",
            nrun, nscen);
    fprintf(cs.f, "run,wiring,static_score,static_rank");
    for (int s = 0; s < nscen; s++) { /* header cells from the scenarios' names: user text (cli_csv_cell) */
        static const char *const part[] = { "metric", "value", "rank" };
        fprintf(md.f, " %s |", scen[s]);
        for (int k = 0; k < 3; k++) {
            char h[96];
            snprintf(h, sizeof h, "%.63s_%s", scen[s], part[k]);
            fputc(',', cs.f);
            cli_csv_cell(cs.f, h);
        }
    }
    fprintf(md.f, " mean rank |\n|---|---|---|");
    fprintf(cs.f, ",mean_rank\n");
    for (int s = 0; s <= nscen; s++) fprintf(md.f, "---|");
    fprintf(md.f, "\n");
    for (int r = 0; r < nrun; r++) {
        const ev_run *e = &ev[r];
        fprintf(md.f, "| %s | %s%s%s | ", e->name, e->wiring[0] ? "`" : "", e->wiring[0] ? e->wiring : "paper", e->wiring[0] ? "`" : "");
        if (isfinite(e->score)) fprintf(md.f, "%.3f (%ld) |", e->score, e->static_rank);
        else fprintf(md.f, "- |");
        cli_csv_cell(cs.f, e->name);
        fprintf(cs.f, ",\"%s\",", e->wiring); /* a wiring string: always quoted (it holds commas) */
        if (isfinite(e->score)) fprintf(cs.f, "%.6g,%ld", e->score, e->static_rank);
        else fprintf(cs.f, ",");
        for (int s = 0; s < nscen; s++) {
            if (e->rank[s]) { ev_shown(ev, nrun, r, s); fprintf(md.f, " %s (%d) |", e->shown[s], e->rank[s]); }
            else fprintf(md.f, " %s (not ranked) |", e->shown[s]);
            if (isfinite(e->val[s]) && e->rank[s]) fprintf(cs.f, ",%s,%.6g,%d", e->what[s], e->val[s], e->rank[s]);
            else fprintf(cs.f, ",,,");
        }
        if (isnan(e->mean_rank)) { fprintf(md.f, " - |\n"); fprintf(cs.f, ",\n"); }
        else { fprintf(md.f, " %.2f |\n", e->mean_rank); fprintf(cs.f, ",%.4g\n", e->mean_rank); }
    }
    if (ih_file_commit(mdf) != IH_OK) { ih_file_abort(csf); return -1; }
    return ih_file_commit(csf) == IH_OK ? 0 : -1;
}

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
    if (rank_evaluation(y, scen, nscen, run, nrun) != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); return 3; }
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
    plan_id(y);
    rc = y->merge ? 0 : compute(y);
    if (rc == 0 && (y->shard_n == 0 || y->merge)) rc = outputs(y);
    else if (rc == 0) printf("synth: shard %d/%d done; ihsim synth --merge (same plan, -o %s) builds the outputs\n", y->shard_k, y->shard_n, y->outdir);
    return rc;
}
