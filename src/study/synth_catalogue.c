/* The catalogue step of ihsim_study.h's synthesis files (ih_synth_catalogue, called by
 * synth_files.c): the chunk files read back in index order, the ESIS classes and LESIS flags, the
 * paper's names (the designs beside the design template), the scores (the paper's Eq. 1 distance),
 * the Pareto front (ih_pareto_front) and the rank by score (ih_rank_order), then catalogue.csv,
 * pareto.csv, summary.md and top/ as one committed set. Invariants: the rows are in index order
 * and every derived column is computed over the whole catalogue, so the bytes depend only on the
 * chunks' contents, never on how they were computed (shards, workers); the folder's previous set
 * is untouched unless every file of the new one was written. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fnmatch.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "ihsim/ihsim_study.h"
#include "study/synth_catalogue.h"

typedef struct cat_row {
    long index;
    char wiring[160], esis[160], paper[24];
    char *line;                /* the chunk file's CSV line, without its esis field */
    int pipes, dof, feasible, esis_id, lesis, pareto;
    double kb[2], kr, kp, kw, scale[4], vpi, score;
} cat_row;

typedef struct catalogue { cat_row *r; long n, cap; } catalogue;

int sc_field(const char *line, int k, char *out, size_t len) {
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
 * sc_field(f[k], 0, ...) reads field k without scanning the line again. */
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
    if (sc_field(line, k, b, sizeof b) != 0 || ih_parse_double(b, &v) != 0) return NAN;
    return v;
}

/* Columns of row_cols used here. */
enum { C_INDEX = 0, C_WIRING = 1, C_PIPES = 3, C_DOF = 5, C_FEAS = 7, C_KBF = 9, C_KBR = 10, C_KR = 13, C_KP = 14, C_KW = 15,
       C_SB = 29, C_VPI = 33, C_ESIS = 37 };

/* The first index of the plan from i on (space when none). */
static long next_in_plan(const ih_synth *y, long i, long space) {
    while (i < space && !ih_synth_in_plan(y, i)) i++;
    return i;
}

/* Why a chunk file's line (len bytes) is not the row of wiring want as ih_synth_row_write writes
 * it (a complete line of the columns, its index want), or NULL. */
static const char *chunk_line_bad(const char *line, ssize_t len, long want) {
    if (line[len - 1] != '\n') return "a line cut short";
    const char *fl[C_ESIS + 2];
    if (split_fields(line, fl, C_ESIS + 2) != C_ESIS + 1 || strchr(fl[C_ESIS], '"')) return "not the chunk columns";
    char *end;
    errno = 0;
    long idx = strtol(line, &end, 10);
    if (end == line || *end != ',' || errno) return "no wiring index";
    return idx == want ? NULL : "not the next wiring of the plan";
}

static ih_status read_chunks(const sc_opts *y, catalogue *cat) {
    for (long k = 0; k < y->nchunks; k++) {
        char p[PATH_MAX + 64];
        if (!ih_synth_range_in_plan(y->syn, k * IH_SYNTH_CHUNK, (k + 1) * IH_SYNTH_CHUNK)) continue;
        snprintf(p, sizeof p, "%s/chunk_%06ld.csv", y->parts, k);
        FILE *f = fopen(p, "r");
        if (!f) {
            ih_set_error("%s is missing: run the shards that compute it first (the same --types, --max-pipes, "
                         "--design, --vehicle and load cases: the plan id %s hashes them)", p, y->plan_id);
            return IH_ERR_INPUT;
        }
        char *line = NULL;
        size_t cap = 0;
        long space = ih_synth_space_size(y->syn), next = next_in_plan(y->syn, k * IH_SYNTH_CHUNK, space), lineno = 0;
        ssize_t len;
        while ((len = getline(&line, &cap, f)) > 0) {
            const char *why = chunk_line_bad(line, len, next);
            lineno++;
            if (why) { /* a damaged file (not as ih_synth_chunk_write commits them): no row of it is taken */
                ih_set_error("%s is damaged (line %ld: %s): delete it and run the synthesis again (the other chunks are kept)", p,
                             lineno, why);
                free(line);
                fclose(f);
                return IH_ERR_INPUT;
            }
            next = next_in_plan(y->syn, next + 1, space);
            if (cat->n == cat->cap) {
                cat->cap = cat->cap ? 2 * cat->cap : 4096;
                cat->r = realloc(cat->r, sizeof *cat->r * (size_t)cat->cap);
                if (!cat->r) { fclose(f); free(line); ih_set_error("ih_synth_catalogue: out of memory"); return IH_ERR_IO; }
            }
            cat_row *r = &cat->r[cat->n++];
            memset(r, 0, sizeof *r);
            const char *fl[C_ESIS + 1];
            int nf = split_fields(line, fl, C_ESIS + 1);
#define F(k) ((k) < nf ? fl[k] : "")
            r->index = (long)fnum(F(C_INDEX), 0);
            sc_field(F(C_WIRING), 0, r->wiring, sizeof r->wiring);
            sc_field(F(C_ESIS), 0, r->esis, sizeof r->esis);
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
        if (next < (k + 1) * IH_SYNTH_CHUNK && next < space) {
            ih_set_error("%s is damaged (it ends before wiring %ld of the plan): delete it and run the synthesis again (the other "
                         "chunks are kept)", p, next);
            return IH_ERR_INPUT;
        }
    }
    return IH_OK;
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

static int cmp_name(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* The names [UC][0-9]*.ini of folder dir, sorted as glob(3) in the C locale (malloc'd, NULL when
 * none or out of memory); their count into *n. */
static char **design_names(const char *dir, size_t *n) {
    DIR *d = opendir(dir);
    char **v = NULL;
    size_t cap = 0;
    *n = 0;
    for (struct dirent *e; d && (e = readdir(d));) {
        if (fnmatch("[UC][0-9]*.ini", e->d_name, FNM_PERIOD) != 0) continue;
        if (*n == cap) {
            char **t = realloc(v, sizeof *v * (cap = cap ? 2 * cap : 64));
            if (!t) break;
            v = t;
        }
        if (!(v[*n] = strdup(e->d_name))) break;
        (*n)++;
    }
    if (d) closedir(d);
    if (v) qsort(v, *n, sizeof *v, cmp_name);
    return v;
}

/* The paper's configurations, found by the wirings of the design inputs beside the design template
 * (models/designs/: the same names wherever ihsim runs from). */
static void paper_names(const sc_opts *y, catalogue *cat) {
    char dir[PATH_MAX], path[2 * PATH_MAX];
    const char *slash = strrchr(y->design_path, '/');
    snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - y->design_path) : 1, slash ? y->design_path : ".");
    size_t n;
    char **names = design_names(dir, &n);
    for (size_t i = 0; i < n; i++) {
        const char *b = names[i];
        ih_suspension_def d;
        char s[IH_WIRING_LEN];
        snprintf(path, sizeof path, "%s/%s", dir, b);
        if (strstr(b, "bar") || ih_suspension_load_design(path, &d) != IH_OK) continue; /* U1bar..U4bar: U1..U4's wirings */
        ih_status st = ih_wiring_of_suspension(&d, s, sizeof s);
        ih_suspension_def_release(&d);
        for (long k = 0; k < cat->n && st == IH_OK; k++) /* mirror images are one configuration: C3 and C4 share a row, "C3/C4" */
            if (!strcmp(cat->r[k].wiring, s)) {
                size_t l = strlen(cat->r[k].paper);
                snprintf(cat->r[k].paper + l, sizeof cat->r[k].paper - l, "%s%.*s", l ? "/" : "", (int)strcspn(b, "."), b);
            }
    }
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
}

/* Bounce rate within 2 % of the target on both axles (the Pareto front's constraint). */
static int bounce_on_target(const sc_opts *y, const cat_row *r) {
    for (int a = 0; a < 2; a++) {
        double w = 2 * M_PI * y->f_bounce_Hz, k = 2 * y->m_corner_kg[a] * w * w;
        if (!(fabs(r->kb[a] / k - 1) <= 0.02)) return 0;
    }
    return 1;
}

/* The Pareto front (ih_pareto_front): roll (up), pitch (up), warp (down), pipes (down), among the
 * feasible rows with the bounce rate on target. 0, or -1 (out of memory, message set). */
static int pareto(const sc_opts *y, catalogue *cat) {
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
    } else ih_set_error("out of memory");
    free(obj);
    free(elig);
    free(front);
    return rc;
}

/* The weighted distance of the quantitative scales from the paper's targets 3 / 5 / 5 / 1 (Eq. 1). */
static void scores(const sc_opts *y, catalogue *cat) {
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
    fprintf(f.f, "%s,esis_class,lesis,pareto,score,paper_name\n", ih_synth_row_columns());
    for (long i = 0; i < cat->n; i++) {
        const cat_row *r = &cat->r[i];
        fprintf(f.f, "%s,%s,%d,%d,%d", r->line, r->esis, r->esis_id, r->lesis, r->pareto);
        if (isfinite(r->score)) fprintf(f.f, ",%.6g", r->score);
        else fprintf(f.f, ",");
        fprintf(f.f, ",%s\n", r->paper);
    }
    if (!(f.f = ih_file_set_open(set, "pareto.csv"))) return -1;
    fprintf(f.f, "%s,esis_class,lesis,pareto,score,paper_name\n", ih_synth_row_columns());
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
    } else ih_set_error("out of memory");
    free(keys);
    free(order);
    return rc;
}

/* Sized suspension files of the best N feasible ones as top/topNN.ini of the set (the commit
 * removes an earlier plan's others); how many were written, or -1. */
static long write_top(const sc_opts *y, cat_row **ranked, long n, ih_file_set *set) {
    char dir[PATH_MAX];
    if (ih_path_join(dir, sizeof dir, y->outdir, "top") != 0 || ih_mkdirs(dir) != 0) return -1;
    long written = 0;
    for (long i = 0; i < n && written < y->top; i++) {
        if (!ranked[i]->feasible || !isfinite(ranked[i]->score)) break; /* ranked: the rest are worse */
        ih_synth_row r;
        ih_suspension_def s;
        if (ih_synth_evaluate_wiring(y->syn, ranked[i]->wiring, &r, &s) != IH_OK || !r.feasible) {
            ih_set_error("%s: cannot be sized again for top/", ranked[i]->wiring);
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

static int write_summary(const sc_opts *y, const catalogue *cat, cat_row **ranked, ih_file_set *set) {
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
static long write_outputs(const sc_opts *y, const catalogue *cat, cat_row **ranked) {
    ih_file_set *set = NULL;
    long ntop = -1;
    if (ih_file_set_new(y->outdir, y->io, &set) != IH_OK) return -1;
    if (write_catalogue(cat, set) != 0 || write_summary(y, cat, ranked, set) != 0 || (ntop = write_top(y, ranked, cat->n, set)) < 0) {
        ih_file_set_abort(set);
        return -1;
    }
    return ih_file_set_commit(set, "top/top[0-9][0-9]*.ini") == IH_OK ? ntop : -1;
}

static void catalogue_free(catalogue *cat, cat_row **ranked) {
    for (long i = 0; i < cat->n; i++) free(cat->r[i].line);
    free(cat->r);
    free(ranked);
}

ih_status sc_build(const sc_opts *y, ih_synth_catalogue_info *info) {
    catalogue cat = { NULL, 0, 0 };
    ih_status st = read_chunks(y, &cat);
    if (st != IH_OK) { catalogue_free(&cat, NULL); return st; }
    classes(&cat);
    paper_names(y, &cat);
    scores(y, &cat);
    cat_row **ranked = malloc(sizeof *ranked * (size_t)(cat.n ? cat.n : 1));
    if (!ranked) ih_set_error("ih_synth_catalogue: out of memory");
    else if (cat.n > INT_MAX) ih_set_error("ih_synth_catalogue: %ld configurations (valid: at most %d)", cat.n, INT_MAX);
    long ntop = -1;
    if (ranked && cat.n <= INT_MAX && pareto(y, &cat) == 0 && rank_by_score(&cat, ranked) == 0)
        ntop = write_outputs(y, &cat, ranked);
    for (long i = 0; i < cat.n; i++) {
        info->feasible += cat.r[i].feasible;
        info->pareto += cat.r[i].pareto;
    }
    info->configurations = cat.n;
    info->top = ntop;
    catalogue_free(&cat, ranked);
    return ntop < 0 ? IH_ERR_IO : IH_OK;
}
