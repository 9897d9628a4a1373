/* `ihsim report DIR`: one self-contained HTML page for a run folder (summary.json + trace.csv), a
 * batch folder (summary.csv + SCENARIO/RUN/ folders), a batch --critical-speed folder (critical.csv)
 * or a synthesis folder (catalogue.csv,
 * pareto.csv): the comparison table, overlaid traces of chosen columns, bar charts of the metrics
 * that decide each kind of scenario, FRF magnitude and phase of every FRF csv in the folder, the
 * synthesis Pareto front. Invariants: the page needs nothing but itself (inline SVG and CSS, no
 * script, no network); the same folder gives the same bytes (no dates, fixed formats, natural
 * order); it is written under a temporary name and renamed; every section has a fixed element id
 * (report-table, trace-COLUMN, bars-SCENARIO-METRIC, frf-mag-FILE, frf-phase-FILE, pareto-*). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "args.h"
#include "commands.h"
#include "report.h"
#include "critical.h"
#include "ihsim/ihsim_study.h"
#include "ihsim/ihsim.h"

#define RP_MAX_COLS 16
#define RP_MAX_RUNS 512

static const char usage_report[] =
    "usage: ihsim report DIR [-o FILE] [--columns COL[,COL...]] [--frf FILE.csv[,FILE.csv...]] [--baseline RUN]\n"
    "  One self-contained HTML page (inline SVG, no network) for a run, batch, batch --critical-speed\n"
    "  or synthesis folder: the comparison table, the traces of COLs overlaid per scenario, bar\n"
    "  charts of the deciding metrics, FRF magnitude and phase of every FRF csv in DIR, the\n"
    "  synthesis Pareto front.\n"
    "  -o, --out FILE     the page (default DIR/report.html)\n"
    "  --columns LIST     trace columns to plot (default: ride az_mps2,pitch_deg,roll_deg,seat_az_mps2;\n"
    "                     handling ay_mps2,roll_deg,ltr,yaw_rate_dps)\n"
    "  --frf LIST         FRF tables written by ihsim frf -o elsewhere, drawn after DIR's own (named\n"
    "                     by the file's stem; read as given, DIR's MANIFEST does not cover them)\n"
    "  --baseline RUN     the run the tables' percentages and \"(=)\" refer to (default each scenario's first,\n"
    "                     as batch's summary.md and critical.md)\n"
    "  -h, --help         this text\n"
    "exit: 0 ok, 2 bad input (not such a folder, unknown column), 3 I/O error\n";

typedef struct rp_args { const char *out, *columns, *frf; } rp_args;

/* ---------------------------------------------------------------- a CSV of text */

typedef struct rp_table { int ncol; long nrow; char **cell; } rp_table; /* row 0: the header */

static const char *cell(const rp_table *t, long r, int c) { return c >= 0 && c < t->ncol ? t->cell[(r + 1) * t->ncol + c] : ""; }
static int tcol(const rp_table *t, const char *name) {
    for (int c = 0; c < t->ncol; c++)
        if (!strcmp(t->cell[c], name)) return c;
    return -1;
}
static double tnum(const rp_table *t, long r, int c) {
    const char *s = cell(t, r, c);
    char *e;
    double v = strtod(s, &e);
    return *s && e != s ? v : NAN;
}

static void table_free(rp_table *t) {
    if (t->cell)
        for (long i = 0; i < (t->nrow + 1) * t->ncol; i++) free(t->cell[i]);
    free(t->cell);
    memset(t, 0, sizeof *t);
}

/* Fields of one line (RFC 4180 quotes; a quoted field does not span lines here). */
static int split(const char *line, char ***out) {
    int n = 0, cap = 16;
    char **v = malloc(cap * sizeof *v);
    size_t len = strlen(line);
    char *buf = malloc(len + 1);
    const char *p = line;
    for (;;) {
        size_t k = 0;
        if (*p == '"') {
            for (p++; *p && !(*p == '"' && p[1] != '"'); p++) {
                if (*p == '"') p++;
                buf[k++] = *p;
            }
            if (*p == '"') p++;
        }
        while (*p && *p != ',' && *p != '\n' && *p != '\r') buf[k++] = *p++;
        buf[k] = '\0';
        if (n == cap) v = realloc(v, (cap *= 2) * sizeof *v);
        v[n++] = strdup(buf);
        if (*p != ',') break;
        p++;
    }
    free(buf);
    *out = v;
    return n;
}

/* 0, or -1 when the file cannot be read. */
static int table_read(const char *path, rp_table *t) {
    memset(t, 0, sizeof *t);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char *line = NULL;
    size_t cap = 0;
    long cells = 0, capc = 0;
    while (getline(&line, &cap, f) > 0) {
        if (line[0] == '#' || line[0] == '\n') continue;
        char **v;
        int n = split(line, &v);
        if (t->ncol == 0) t->ncol = n;
        for (int c = 0; c < t->ncol; c++) {
            if (cells == capc) t->cell = realloc(t->cell, (capc = capc ? 2 * capc : 1024) * sizeof *t->cell);
            if (c < n && v[c][0] == '\'') { /* a text cell neutralised against formula injection (ih_csv_cell) */
                char *u = strdup(ih_csv_uncell(v[c]));
                free(v[c]);
                v[c] = u;
            }
            t->cell[cells++] = c < n ? v[c] : strdup("");
        }
        for (int c = t->ncol; c < n; c++) free(v[c]);
        free(v);
        t->nrow++;
    }
    free(line);
    fclose(f);
    if (t->nrow == 0) return -1;
    t->nrow--; /* the header */
    return 0;
}

/* ---------------------------------------------------------------- page */

static const char *g_baseline; /* --baseline RUN */

static int is_file(const char *dir, const char *name) {
    char p[2600];
    struct stat st;
    snprintf(p, sizeof p, "%.2200s/%.300s", dir, name);
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static void page_head(FILE *f, const char *kind, const char *dir) {
    fprintf(f, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>ihsim report: ");
    rp_html(f, kind);
    fprintf(f, " ");
    rp_html(f, dir);
    fprintf(f, "</title>\n<style>\n"
               "body{font-family:sans-serif;margin:16px;color:#111;max-width:1000px}\n"
               "h1{font-size:20px}h2{font-size:17px;margin-top:28px}h3{font-size:15px}\n"
               "table{border-collapse:collapse;font-size:12px;margin:8px 0}\n"
               "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}td.t,th.t{text-align:left}\n"
               "th{background:#eee}td.best{font-weight:bold}\n"
               "svg.chart{display:block;margin:6px 0 14px 0;font-family:sans-serif}\n"
               ".pa{fill:#fff;stroke:#444;stroke-width:1}.g0{stroke:#444;stroke-width:1}\n"
               ".g1{stroke:#ddd;stroke-width:1}.g2{stroke:#f0f0f0;stroke-width:1}\n"
               ".tk{font-size:11px;fill:#222}.al{font-size:12px;fill:#111}.tt{font-size:13px;font-weight:bold;fill:#111}\n"
               ".nf{fill:#000;fill-opacity:0.08;stroke:none}.ln{fill:none;stroke-width:1.4}.lg{stroke-width:2.2}.bg circle{fill:#bbb}.best{stroke:#000;stroke-width:1.5}\n"
               "</style>\n</head>\n<body>\n<h1 id=\"report-title\">ihsim report: ");
    rp_html(f, kind);
    fprintf(f, " <code>");
    rp_html(f, dir);
    fprintf(f, "</code></h1>\n<p>ihsim %s. Every chart is drawn by ihsim itself as inline SVG; hover a bar or a point for its value.</p>\n",
            IH_VERSION);
}

/* An id fragment: letters, digits, '-', '_' and '.' kept, anything else '_'. */
static void idpart(char *out, size_t len, const char *s) {
    size_t k = 0;
    for (; *s && k + 1 < len; s++) {
        char c = *s;
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
        out[k++] = ok ? c : '_';
    }
    out[k] = '\0';
}

/* ---------------------------------------------------------------- columns */

typedef struct colset { char name[RP_MAX_COLS][64]; int n; int given; } colset;

static int parse_columns(const char *list, colset *c) {
    memset(c, 0, sizeof *c);
    if (!list) return 0;
    c->given = 1;
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", list);
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (c->n == RP_MAX_COLS) return cli_error("report", "--columns: at most %d columns", RP_MAX_COLS);
        snprintf(c->name[c->n++], sizeof c->name[0], "%s", t);
    }
    if (c->n == 0) return cli_error("report", "--columns: no column given");
    return 0;
}

static void default_columns(colset *c, int handling) {
    static const char *const ride[] = { "az_mps2", "pitch_deg", "roll_deg", "seat_az_mps2" };
    static const char *const hand[] = { "ay_mps2", "roll_deg", "ltr", "yaw_rate_dps" };
    if (c->given) return;
    c->n = 4;
    for (int i = 0; i < 4; i++) snprintf(c->name[i], sizeof c->name[i], "%s", handling ? hand[i] : ride[i]);
}

/* ---------------------------------------------------------------- file checks */

/* What the page says about the files it read: those not verified (no MANIFEST lists them) and
 * those left out (they differ from their MANIFEST); printed at the page's end and to stderr. */
static char g_checks[64][600];
static int g_nchecks;

static void note_check(const char *path, const char *what) {
    char msg[3000];
    snprintf(msg, sizeof msg, "%.2400s: %.500s", path, what);
    if (g_nchecks < 64) { /* kept to the slot's size */
        size_t l = strlen(msg);
        if (l >= sizeof g_checks[0]) l = sizeof g_checks[0] - 1;
        memcpy(g_checks[g_nchecks], msg, l);
        g_checks[g_nchecks++][l] = '\0';
    }
    fprintf(stderr, "ihsim: report: warning: %s\n", msg);
}

/* dir/name against dir/MANIFEST: 0 to read it (verified, or not listed: then flagged), -1 when it
 * differs (truncated or changed: flagged, or with must, refused with a message; the caller exits 2). */
static int check_file(const char *dir, const char *name, int must) {
    char why[200], path[2400];
    int v = ih_manifest_verify(dir, name, why, sizeof why);
    snprintf(path, sizeof path, "%.1100s/%.1100s", dir, name);
    if (v == IH_MANIFEST_OK) return 0;
    if (v == IH_MANIFEST_UNLISTED) { note_check(path, "not verified (no complete MANIFEST lists it)"); return 0; }
    if (must) {
        fprintf(stderr, "ihsim: report: %s: %s: truncated or changed since it was written (valid: a folder whose files "
                        "match its MANIFEST; rerun the command that wrote it)\n", path, why);
        return -1;
    }
    char what[400];
    snprintf(what, sizeof what, "%s: truncated or changed since it was written; left out of the report", why);
    note_check(path, what);
    return -1;
}

/* NULL for a regular file (lstat: a link is not followed), else why the trace is left out. */
static const char *trace_kind(const char *path) {
    struct stat st;
    if (lstat(path, &st) != 0)
        return errno == ENOENT ? "missing; left out of the report" : "cannot be examined; left out of the report";
    if (S_ISLNK(st.st_mode)) return "a symbolic link (not followed); left out of the report";
    if (S_ISFIFO(st.st_mode)) return "a FIFO, not a regular file; left out of the report";
    if (S_ISDIR(st.st_mode)) return "a folder, not a regular file; left out of the report";
    if (!S_ISREG(st.st_mode)) return "not a regular file; left out of the report";
    return NULL;
}

static void checks_section(FILE *f) {
    if (g_nchecks == 0) return;
    fprintf(f, "<h2 id=\"report-checks\">File checks</h2>\n<ul>\n");
    for (int i = 0; i < g_nchecks; i++) { fprintf(f, "<li class=\"warn\">"); rp_html(f, g_checks[i]); fprintf(f, "</li>\n"); }
    fprintf(f, "</ul>\n");
}

/* ---------------------------------------------------------------- traces, streamed */

/* The traces are read line by line (no size limit: a long run still gives a report), only the
 * columns drawn; beyond RP_TRACE_BUCKETS rows each column keeps the minimum and the maximum of
 * every bucket of consecutive rows (with their times), so peaks stay and memory is bounded. */
#define RP_TRACE_BUCKETS 4000
typedef struct rp_trace {
    int nall;
    char **all;              /* every column's name (the header) */
    int nw;
    char name[RP_MAX_COLS][64];
    double *x[RP_MAX_COLS], *y[RP_MAX_COLS];
    long n[RP_MAX_COLS];
} rp_trace;

static void trace_free(rp_trace *t) {
    for (int i = 0; i < t->nall; i++) free(t->all[i]);
    free(t->all);
    for (int k = 0; k < t->nw; k++) { free(t->x[k]); free(t->y[k]); }
    memset(t, 0, sizeof *t);
}

static int trace_has(const rp_trace *t, const char *col) {
    for (int i = 0; i < t->nall; i++)
        if (!strcmp(t->all[i], col)) return 1;
    return 0;
}

/* The columns cols of path (t_s the x of each); 0, or -1 with the reason in err. */
static int trace_read(const char *path, const colset *cols, rp_trace *t, char *err, size_t errlen) {
    memset(t, 0, sizeof *t);
    /* never through a symbolic link, never blocking on a FIFO: a regular file or nothing */
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot read: %s", path, errno == ELOOP ? "a symbolic link (not followed)" : strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: cannot read: not a regular file", path);
        close(fd);
        return -1;
    }
    FILE *f = fdopen(fd, "r");
    if (!f) { snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno)); close(fd); return -1; }
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    long head_line = 0;
    while ((got = getline(&line, &cap, f)) > 0 && (line[0] == '#')) head_line++;
    if (got <= 0) { snprintf(err, errlen, "%s: no header line", path); free(line); fclose(f); return -1; }
    line[strcspn(line, "\r\n")] = '\0';
    for (char *p = line, *q; p; p = q) {
        q = strchr(p, ',');
        if (q) *q++ = '\0';
        t->all = realloc(t->all, (size_t)(t->nall + 1) * sizeof *t->all);
        t->all[t->nall++] = strdup(p);
    }
    int ct = -1, wc[RP_MAX_COLS];
    for (int i = 0; i < t->nall; i++)
        if (!strcmp(t->all[i], "t_s")) ct = i;
    for (int k = 0; k < cols->n; k++) {
        wc[t->nw] = -1;
        for (int i = 0; i < t->nall; i++)
            if (!strcmp(t->all[i], cols->name[k])) wc[t->nw] = i;
        if (wc[t->nw] >= 0) snprintf(t->name[t->nw++], sizeof t->name[0], "%s", cols->name[k]);
    }
    if (ct < 0) { fclose(f); free(line); t->nw = 0; return 0; } /* no time column: nothing to draw */
    /* the rows: counted first, then bucketed */
    long start = ftell(f), rows = 0;
    int c;
    while ((c = getc(f)) != EOF) rows += c == '\n';
    fseek(f, start, SEEK_SET);
    long per = rows > RP_TRACE_BUCKETS ? (rows + RP_TRACE_BUCKETS - 1) / RP_TRACE_BUCKETS : 1;
    long capn = per > 1 ? 2 * RP_TRACE_BUCKETS + 2 : rows + 1;
    for (int k = 0; k < t->nw; k++) {
        t->x[k] = malloc((size_t)capn * sizeof(double));
        t->y[k] = malloc((size_t)capn * sizeof(double));
    }
    double bmin[RP_MAX_COLS], bmax[RP_MAX_COLS], tmin[RP_MAX_COLS], tmax[RP_MAX_COLS];
    int has[RP_MAX_COLS] = { 0 };
    long in_bucket = 0;
    double *v = malloc((size_t)t->nall * sizeof *v);
#define PUT(k, tt, yy) do { if (t->n[k] < capn) { t->x[k][t->n[k]] = (tt); t->y[k][t->n[k]] = (yy); t->n[k]++; } } while (0)
#define FLUSH_BUCKET() do { for (int k = 0; k < t->nw; k++) if (has[k]) { \
        if (tmin[k] <= tmax[k]) { PUT(k, tmin[k], bmin[k]); if (tmax[k] != tmin[k]) PUT(k, tmax[k], bmax[k]); } \
        else { PUT(k, tmax[k], bmax[k]); PUT(k, tmin[k], bmin[k]); } has[k] = 0; } in_bucket = 0; } while (0)
    while ((got = getline(&line, &cap, f)) > 0) {
        if (line[0] == '#' || line[0] == '\n') continue;
        char *p = line;
        for (int i = 0; i < t->nall; i++) {
            char *e;
            v[i] = strtod(p, &e);
            if (e == p) v[i] = NAN;
            p = strchr(e, ',');
            if (!p) { for (int r = i + 1; r < t->nall; r++) v[r] = NAN; break; }
            p++;
        }
        double tt = v[ct];
        for (int k = 0; k < t->nw; k++) {
            double y = v[wc[k]];
            if (per == 1) { PUT(k, tt, y); continue; }
            if (!isfinite(y)) continue;
            if (!has[k]) { bmin[k] = bmax[k] = y; tmin[k] = tmax[k] = tt; has[k] = 1; }
            else {
                if (y < bmin[k]) { bmin[k] = y; tmin[k] = tt; }
                if (y > bmax[k]) { bmax[k] = y; tmax[k] = tt; }
            }
        }
        if (per > 1 && ++in_bucket == per) FLUSH_BUCKET();
    }
    if (per > 1) FLUSH_BUCKET();
#undef FLUSH_BUCKET
#undef PUT
    free(v);
    free(line);
    fclose(f);
    return 0;
}

/* A trace's columns must hold every asked column: else exit 2 naming the valid ones. */
static int check_columns(const colset *c, const rp_trace *tr, const char *path) {
    for (int i = 0; i < c->n; i++) {
        if (trace_has(tr, c->name[i])) continue;
        char valid[1200];
        size_t k = 0;
        valid[0] = '\0';
        for (int j = 0; j < tr->nall && k + 70 < sizeof valid; j++)
            k += (size_t)snprintf(valid + k, sizeof valid - k, "%s%s", j ? ", " : "", tr->all[j]);
        fprintf(stderr, "ihsim: report: --columns: '%s' is not a column of %s (valid: %s%s)\n", c->name[i], path, valid,
                k + 70 >= sizeof valid ? ", ..." : "");
        return -1;
    }
    return 0;
}

/* Overlaid traces of one column: n traces named names[] (palette index colors[]). */
static void trace_chart(FILE *f, const char *idpre, const char *col, rp_trace *const *tr, const char *const *names, const int *colors,
                        int n) {
    rp_series s[RP_MAX_RUNS];
    int ns = 0, cs[RP_MAX_RUNS];
    for (int k = 0; k < n && ns < RP_MAX_RUNS; k++)
        for (int w = 0; w < tr[k]->nw; w++)
            if (!strcmp(tr[k]->name[w], col)) { s[ns] = (rp_series){ names[k], tr[k]->x[w], tr[k]->y[w], tr[k]->n[w] }; cs[ns++] = colors[k]; }
    char id[200], ylabel[200], ic[80];
    idpart(ic, sizeof ic, col);
    snprintf(id, sizeof id, "%strace-%s", idpre, ic);
    rp_label(col, ylabel, sizeof ylabel);
    rp_lines p = { id, ylabel, "time (s)", ylabel, 0, 0, NAN, NAN, s, ns, cs };
    rp_svg_lines(f, &p);
}

/* ---------------------------------------------------------------- FRF files */

/* Every CSV of dir whose first column is f_Hz (up to 26, in natural order of their names): per
 * output, one magnitude chart (log-log) and one phase chart over the files' frequency range, a
 * line per file; a file without phase (a power sum over independent tracks) is named instead. */
#define RP_MAX_FRF 26
static char g_frf[RP_MAX_FRF][1100]; /* --frf: the files named on the command line */
static int g_nfrf;

/* path as an FRF table (first column f_Hz) into c, its stem (the name without folder and .csv)
 * into stem: 0, or -1 with the reason in err. */
static int frf_read(const char *path, ih_csv *c, char *stem, size_t sl, char *err, size_t el) {
    if (ih_csv_read(path, "frf", 2, IH_CSV_MAX_COL, IH_CSV_TEXT_NAN, c) != IH_OK) { snprintf(err, el, "%s", ih_last_error()); return -1; }
    if (!c->names || strcmp(c->names[0], "f_Hz") != 0) {
        snprintf(err, el, "%s: not an FRF table (valid: a csv of ihsim frf, first column f_Hz)", path);
        ih_csv_free(c);
        return -1;
    }
    const char *b = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    size_t l = strlen(b);
    if (l > 4 && !strcmp(b + l - 4, ".csv")) l -= 4;
    snprintf(stem, sl, "%.*s", (int)(l < 255 ? l : 255), b);
    return 0;
}

static void frf_sections(FILE *f, const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return;
    char names[64][256];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < 64) {
        size_t l = strlen(e->d_name);
        if (l > 4 && !strcmp(e->d_name + l - 4, ".csv") && l < sizeof names[0]) snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], (int (*)(const void *, const void *))rp_natcmp);
    ih_csv c[RP_MAX_FRF];
    char stem[RP_MAX_FRF][256];
    int nf = 0;
    for (int i = 0; i < n && nf < RP_MAX_FRF; i++) {
        char path[2400], err[1200];
        snprintf(path, sizeof path, "%.1000s/%.255s", dir, names[i]);
        if (!strcmp(names[i], "summary.csv") || !strcmp(names[i], "trace.csv") || !strcmp(names[i], "critical.csv") ||
            !strcmp(names[i], "catalogue.csv") || !strcmp(names[i], "pareto.csv") || !strcmp(names[i], "timing.csv"))
            continue; /* the folder's own tables are no FRF */
        if (check_file(dir, names[i], 0) != 0) continue;
        if (frf_read(path, &c[nf], stem[nf], sizeof stem[0], err, sizeof err) == 0) nf++;
    }
    for (int i = 0; i < g_nfrf && nf < RP_MAX_FRF; i++) { /* checked readable by cmd_report */
        char err[1200];
        if (frf_read(g_frf[i], &c[nf], stem[nf], sizeof stem[0], err, sizeof err) == 0) nf++;
    }
    if (nf == 0) return;
    fprintf(f, "<h2 id=\"report-frf\">Frequency responses</h2>\n<p>From");
    for (int k = 0; k < nf; k++) { fprintf(f, "%s <code>", k ? "," : ""); rp_html(f, stem[k]); fprintf(f, ".csv</code>"); }
    fprintf(f, ".</p>\n");
    double *x[RP_MAX_FRF];
    for (int k = 0; k < nf; k++) {
        x[k] = malloc((c[k].nrow ? c[k].nrow : 1) * sizeof(double));
        for (size_t r = 0; r < c[k].nrow; r++) x[k][r] = c[k].v[r * c[k].ncol];
    }
    /* the outputs: the magnitude columns of the first file, OUTPUT_per_UNIT_mag */
    for (int col = 1; col < c[0].ncol; col++) {
        const char *mname = c[0].names[col], *per = strstr(mname, "_per_");
        size_t l = strlen(mname);
        if (!per || l < 4 || strcmp(mname + l - 4, "_mag") != 0) continue;
        char out[128], inu[64], phname[160], ylabel[200], id[300], io[140], tmp[80];
        snprintf(out, sizeof out, "%.*s", (int)(per - mname), mname);
        snprintf(inu, sizeof inu, "%.*s", (int)(mname + l - 4 - (per + 5)), per + 5);
        snprintf(phname, sizeof phname, "%s_phase_deg", out);
        snprintf(tmp, sizeof tmp, "x_%s", inu);
        snprintf(ylabel, sizeof ylabel, "|H| (%s per %s)", rp_unit(out), rp_unit(tmp));
        rp_series mag[RP_MAX_FRF], ph[RP_MAX_FRF];
        double *ym[RP_MAX_FRF], *yp[RP_MAX_FRF];
        int nm = 0, np = 0, ci_m[RP_MAX_FRF], ci_p[RP_MAX_FRF];
        char nophase[1024] = "";
        for (int k = 0; k < nf; k++) {
            int cm = ih_csv_col(&c[k], mname), cp = ih_csv_col(&c[k], phname), any = 0;
            if (cm < 0) continue;
            ym[nm] = malloc((c[k].nrow ? c[k].nrow : 1) * sizeof(double));
            for (size_t r = 0; r < c[k].nrow; r++) ym[nm][r] = c[k].v[r * c[k].ncol + cm];
            mag[nm] = (rp_series){ stem[k], x[k], ym[nm], (long)c[k].nrow };
            ci_m[nm++] = k;
            if (cp >= 0) {
                yp[np] = malloc((c[k].nrow ? c[k].nrow : 1) * sizeof(double));
                for (size_t r = 0; r < c[k].nrow; r++) any |= isfinite(yp[np][r] = c[k].v[r * c[k].ncol + cp]);
                if (any) { ph[np] = (rp_series){ stem[k], x[k], yp[np], (long)c[k].nrow }; ci_p[np++] = k; }
                else free(yp[np]);
            }
            if (!any) {
                size_t q = strlen(nophase);
                snprintf(nophase + q, sizeof nophase - q, "%s%s", q ? ", " : "", stem[k]);
            }
        }
        idpart(io, sizeof io, out);
        fprintf(f, "<h3>");
        rp_html(f, out);
        fprintf(f, "</h3>\n");
        snprintf(id, sizeof id, "frf-mag-%s", io);
        char title[200];
        snprintf(title, sizeof title, "%s: magnitude", out);
        rp_lines pm = { id, title, "frequency (Hz)", ylabel, 1, 1, NAN, NAN, mag, nm, ci_m };
        rp_svg_lines(f, &pm);
        snprintf(id, sizeof id, "frf-phase-%s", io);
        if (np > 0) {
            snprintf(title, sizeof title, "%s: phase", out);
            rp_lines pp = { id, title, "frequency (Hz)", "phase (deg)", 1, 0, NAN, NAN, ph, np, ci_p };
            rp_svg_lines(f, &pp);
        }
        if (nophase[0]) {
            fprintf(f, "<p%s%s%s>No phase in ", np ? "" : " id=\"", np ? "" : id, np ? "" : "\"");
            rp_html(f, nophase);
            fprintf(f, ": the magnitude there is the power sum of two independent tracks' responses, which has no phase.</p>\n");
        }
        for (int k = 0; k < nm; k++) free(ym[k]);
        for (int k = 0; k < np; k++) free(yp[k]);
    }
    for (int k = 0; k < nf; k++) { free(x[k]); ih_csv_free(&c[k]); }
}

/* DIR/name, checked against DIR's MANIFEST (must match: else exit 2) and read into t (else exit 3,
 * naming what the table is); its path into path. 0 when read. */
static int folder_table(const char *dir, const char *name, const char *what, rp_table *t, char *path, size_t len) {
    snprintf(path, len, "%s/%s", dir, name);
    if (check_file(dir, name, 1) != 0) return 2;
    if (table_read(path, t) != 0) { fprintf(stderr, "ihsim: report: %s: cannot read the %s\n", path, what); return 3; }
    return 0;
}

/* ---------------------------------------------------------------- run folder */

static int report_run(FILE *f, const char *dir, colset *cols) {
    char path[2200];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (check_file(dir, "summary.json", 1) != 0 || check_file(dir, "trace.csv", 1) != 0) return 2;
    json_error_t je;
    json_t *s = json_load_file(path, 0, &je);
    if (!s) { fprintf(stderr, "ihsim: report: %s:%d: %s\n", path, je.line, je.text); return 2; }
    const char *model = json_string_value(json_object_get(s, "model"));
    int handling = model && !strcmp(model, "handling");
    default_columns(cols, handling);
    page_head(f, "run", dir);
    /* one row per quantity: its name (the metric table's label where it has one), summary.json's
     * key, the value with 4 significant digits (table.c's formatter: each row is its own quantity,
     * so its own column of one value) and the unit */
    fprintf(f, "<h2>Summary</h2>\n<table id=\"report-table\">\n<tr><th class=\"t\">quantity</th><th class=\"t\">key</th>"
               "<th>value</th><th class=\"t\">unit</th></tr>\n");
    const char *k;
    json_t *v;
    json_object_foreach(s, k, v) {
        if (json_is_object(v) || json_is_array(v)) continue;
        const ih_table_metric *m = ih_table_metric_find(k);
        char name[160];
        if (m) snprintf(name, sizeof name, "%s", m->label);
        else {
            snprintf(name, sizeof name, "%.120s", k);
            const char *u = rp_unit(k);
            size_t nk = strlen(name), su = 0;
            if (strcmp(u, "-")) { const char *us = strrchr(name, '_'); su = us ? nk - (size_t)(us - name) : 0; }
            if (su && su < nk && strcmp(u, "N m/rad") && strcmp(u, "N/m")) name[nk - su] = '\0';
            for (char *c = name; *c; c++) if (*c == '_') *c = ' ';
        }
        fprintf(f, "<tr><td class=\"t\">");
        rp_html(f, name);
        fprintf(f, "</td><td class=\"t\"><code>");
        rp_html(f, k);
        fprintf(f, "</code></td><td>");
        if (json_is_integer(v)) fprintf(f, "%lld", (long long)json_integer_value(v));
        else if (json_is_number(v)) {
            double x = json_number_value(v);
            char num[48];
            ih_table_number(num, sizeof num, ih_table_column_format(&x, 1, 1), x);
            fprintf(f, "%s", num);
        } else if (json_is_boolean(v)) fprintf(f, "%s", json_is_true(v) ? "yes" : "no");
        else if (json_is_string(v)) rp_html(f, json_string_value(v));
        else fprintf(f, "-");
        fprintf(f, "</td><td class=\"t\">%s</td></tr>\n", json_is_integer(v) ? "" : json_is_number(v) ? (m && m->unit[0] ? m->unit : rp_unit(k)) : "");
    }
    fprintf(f, "</table>\n");
    json_t *w = json_object_get(s, "warnings");
    for (size_t i = 0; i < json_array_size(w); i++) {
        fprintf(f, "<p class=\"warn\">warning: ");
        rp_html(f, json_string_value(json_array_get(w, i)));
        fprintf(f, "</p>\n");
    }
    json_decref(s);
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    rp_trace tr;
    char err[2600];
    if (trace_read(path, cols, &tr, err, sizeof err) != 0) { fprintf(stderr, "ihsim: report: %s\n", err); return 2; }
    if (check_columns(cols, &tr, path) != 0) { trace_free(&tr); return 2; }
    fprintf(f, "<h2 id=\"report-traces\">Traces</h2>\n");
    rp_trace *one = &tr;
    const char *nm = strrchr(dir, '/') && strrchr(dir, '/')[1] ? strrchr(dir, '/') + 1 : dir; /* the folder's name */
    int c0 = 0;
    for (int i = 0; i < cols->n; i++) trace_chart(f, "", cols->name[i], &one, &nm, &c0, 1);
    trace_free(&tr);
    frf_sections(f, dir);
    return 0;
}

/* ---------------------------------------------------------------- batch folder */

static const rp_table *g_sort_t; /* qsort's context (one report at a time in a process) */
static int g_sort_col;
static int by_run(const void *a, const void *b) {
    long x = *(const long *)a, y = *(const long *)b;
    int c = rp_natcmp(cell(g_sort_t, x, g_sort_col), cell(g_sort_t, y, g_sort_col));
    return c ? c : (x < y ? -1 : x > y);
}

/* The rows of scenario sc (at most RP_MAX_RUNS), in natural order of their run names; their count. */
static int scenario_rows(const rp_table *t, int csc, int crun, const char *sc, long *rows) {
    int n = 0;
    for (long q = 0; q < t->nrow && n < RP_MAX_RUNS; q++)
        if (!strcmp(cell(t, q, csc), sc)) rows[n++] = q;
    g_sort_t = t;
    g_sort_col = crun;
    qsort(rows, (size_t)n, sizeof rows[0], by_run);
    return n;
}

/* A scenario's heading, and its id part (sid) for the elements under it. */
static void scenario_heading(FILE *f, const char *sc, const char *kind, char *sid, size_t len) {
    idpart(sid, len, sc);
    fprintf(f, "<h2 id=\"scenario-%s\">Scenario ", sid);
    rp_html(f, sc);
    fprintf(f, " (%s)</h2>\n", kind);
}

/* The deciding metrics (table.c: units, directions, noise floors) that some of the rows have, and
 * their columns (as batch's summary.md). */
static int deciding_cols(const rp_table *t, const long *rows, int n, const char *const *list, ih_table_metric *cols, int *tc) {
    int nc = 0;
    for (int m = 0; list[m] && nc < 32; m++) {
        int any = 0;
        if ((tc[nc] = tcol(t, list[m])) < 0) continue;
        for (int i = 0; i < n; i++) any |= isfinite(tnum(t, rows[i], tc[nc]));
        if (any) cols[nc++] = *ih_table_metric_find(list[m]);
    }
    return nc;
}

/* The rows' values (row-major) and which rows are ok (only those may be best). */
static void fill_spec(const rp_table *t, const long *rows, int n, int cst, const int *tc, int nc, double *v, int *ok) {
    for (int i = 0; i < n; i++) {
        ok[i] = !strcmp(cell(t, rows[i], cst), "ok");
        for (int c = 0; c < nc; c++) v[(size_t)i * (size_t)nc + (size_t)c] = tnum(t, rows[i], tc[c]);
    }
}

/* A table of the given columns (table.c's notation, floors and best), the rows in order; cend < 0: no end column. */
static void spec_table(FILE *f, const rp_table *t, const long *rows, int n, const ih_table_metric *cols, const int *tc, int nc, int cst,
                       int cend, int crun, const char *sid) {
    double *v = calloc((size_t)(n ? n : 1) * (size_t)(nc ? nc : 1), sizeof *v);
    int *ok = calloc((size_t)(n ? n : 1), sizeof *ok);
    if (!v || !ok) { free(v); free(ok); return; }
    fill_spec(t, rows, n, cst, tc, nc, v, ok);
    const char **notes = calloc((size_t)(n ? n : 1) * (size_t)(nc ? nc : 1), sizeof *notes);
    if (!notes) { free(v); free(ok); return; }
    for (int i = 0; i < n; i++) /* a critical speed found only as "below LO" or "above HI" says so */
        for (int c = 0; c < nc; c++)
            if (!strcmp(cols[c].key, "critical_speed_kmh")) notes[(size_t)i * (size_t)nc + (size_t)c] = ih_table_critical_note(cell(t, rows[i], cst));
    /* differences beside the baseline (--baseline RUN, else the first run, as batch's summary.md and
     * critical.md): "(=)" within the metric's floor, a percentage beyond it */
    int base = n > 0 ? 0 : -1;
    for (int i = 0; g_baseline && i < n; i++)
        if (!strcmp(cell(t, rows[i], crun), g_baseline)) base = i;
    if (base >= 0) {
        fprintf(f, "<p class=\"base\">Percentages relative to run ");
        rp_html(f, cell(t, rows[base], crun));
        fprintf(f, "; \"(=)\": within the metric's noise floor of it.</p>\n");
    }
    ih_table_spec ts = { cols, nc, n, v, NULL, 0, NULL, 1, base, ok, notes };
    fprintf(f, "<table id=\"report-table-%s\">\n<tr><th class=\"t\">run</th><th class=\"t\">status</th>%s", sid,
            cend >= 0 ? "<th class=\"t\">end</th>" : "");
    char buf[160];
    for (int c = 0; c < nc; c++) { ih_table_header(buf, sizeof buf, &cols[c]); fprintf(f, "<th>"); rp_html(f, buf); fprintf(f, "</th>"); }
    fprintf(f, "</tr>\n");
    ih_table_fmt fmt[32];
    for (int c = 0; c < nc; c++) fmt[c] = ih_table_column_format(v + c, (size_t)n, (size_t)nc);
    for (int i = 0; i < n; i++) {
        long r = rows[i];
        fprintf(f, "<tr><td class=\"t\">");
        rp_html(f, cell(t, r, crun));
        fprintf(f, "</td><td class=\"t\">");
        rp_html(f, cell(t, r, cst));
        fprintf(f, "</td>");
        if (cend >= 0) { fprintf(f, "<td class=\"t\">"); rp_html(f, cell(t, r, cend)); fprintf(f, "</td>"); }
        for (int c = 0; c < nc; c++) {
            ih_table_cell(&ts, i, c, fmt[c], buf, sizeof buf);
            fprintf(f, "<td%s>", ih_table_is_best(&ts, i, c) ? " class=\"best\"" : "");
            rp_html(f, buf);
            fprintf(f, "</td>");
        }
        fprintf(f, "</tr>\n");
    }
    fprintf(f, "</table>\n");
    free(notes);
    free(v);
    free(ok);
}

/* The bar charts of the deciding metrics: the best bar marked only where the table bolds it. */
static void spec_bars(FILE *f, const rp_table *t, const long *rows, int n, const ih_table_metric *cols, const int *tc, int nc, int cst,
                      int crun, const char *sid) {
    int colors[RP_MAX_RUNS];
    const char *labels[RP_MAX_RUNS];
    double *v = calloc((size_t)(n ? n : 1) * (size_t)(nc ? nc : 1), sizeof *v), col[RP_MAX_RUNS];
    int *ok = calloc((size_t)(n ? n : 1), sizeof *ok);
    if (!v || !ok) { free(v); free(ok); return; }
    fill_spec(t, rows, n, cst, tc, nc, v, ok);
    ih_table_spec ts = { cols, nc, n, v, NULL, 0, NULL, 1, -1, ok, NULL };
    for (int i = 0; i < n; i++) { labels[i] = cell(t, rows[i], crun); colors[i] = i; }
    ih_table_fmt fmt;
    char text[RP_MAX_RUNS][96], reft[96];
    const char *tp[RP_MAX_RUNS];
    int best[RP_MAX_RUNS];
    for (int c = 0; c < nc; c++) {
        int any = 0, ref = -1;
        for (int i = 0; i < n; i++) {
            col[i] = v[(size_t)i * (size_t)nc + (size_t)c];
            any |= isfinite(col[i]);
            best[i] = ih_table_is_best(&ts, i, c);
            if (ref < 0 && best[i]) ref = i;
        }
        if (!any || !cols[c].unit[0]) continue; /* no bars of yes/no */
        fmt = ih_table_column_format(col, (size_t)n, 1);
        for (int i = 0; i < n; i++) {
            const char *note = !strcmp(cols[c].key, "critical_speed_kmh") ? ih_table_critical_note(cell(t, rows[i], cst)) : NULL;
            if (note) snprintf(text[i], sizeof text[i], "%s", note);
            else ih_table_number(text[i], sizeof text[i], fmt, col[i]);
            tp[i] = text[i];
        }
        /* the band around the best (where one stands out), else around the first value there is */
        for (int i = 0; ref < 0 && i < n; i++)
            if (isfinite(col[i])) ref = i;
        snprintf(reft, sizeof reft, "%s", ref >= 0 ? labels[ref] : "");
        char id[300], mk[100];
        idpart(mk, sizeof mk, cols[c].key);
        snprintf(id, sizeof id, "bars-%s-%s", sid, mk);
        rp_bars b = { id, cols[c].label, cols[c].unit, labels, col, colors, best, n, cols[c].floor_abs,
                      ref >= 0 ? col[ref] : NAN, reft, tp };
        rp_svg_bars(f, &b);
    }
    free(v);
    free(ok);
}

static void batch_table(FILE *f, const rp_table *t, const long *rows, int n, const char *const *list, int cst, int cend, int crun, const char *sid) {
    ih_table_metric cols[32];
    int tc[32], nc = deciding_cols(t, rows, n, list, cols, tc);
    spec_table(f, t, rows, n, cols, tc, nc, cst, cend, crun, sid);
}

static void batch_bars(FILE *f, const rp_table *t, const long *rows, int n, const char *const *list, int cst, int crun, const char *sid) {
    ih_table_metric cols[32];
    int tc[32], nc = deciding_cols(t, rows, n, list, cols, tc);
    spec_bars(f, t, rows, n, cols, tc, nc, cst, crun, sid);
}

static int report_batch(FILE *f, const char *dir, colset *cols) {
    char path[2200];
    rp_table t;
    int rd = folder_table(dir, "summary.csv", "batch table", &t, path, sizeof path);
    if (rd != 0) return rd;
    int csc = tcol(&t, "scenario"), crun = tcol(&t, "run"), cst = tcol(&t, "status"), cend = tcol(&t, "end_reason");
    if (csc < 0 || crun < 0 || cst < 0) {
        fprintf(stderr, "ihsim: report: %s: not a batch table (valid: the summary.csv of ihsim batch, with scenario, run, status)\n", path);
        table_free(&t);
        return 2;
    }
    page_head(f, "batch", dir);
    fprintf(f, "<p id=\"report-table\">%ld runs. Bold: the best value of a column among the ok runs, where it stands out of the metric's noise floor (docs/TABLES.md). Runs in natural order.</p>\n", t.nrow);
    char done[64][128];
    int nsc = 0, rc = 0, any_traces = 0, col_found[RP_MAX_COLS] = { 0 };
    char valid[1200] = "";
    for (long r = 0; r < t.nrow && rc == 0; r++) {
        const char *sc = cell(&t, r, csc);
        int seen = 0;
        for (int i = 0; i < nsc; i++) seen |= !strcmp(done[i], sc);
        if (seen || nsc == 64) continue;
        snprintf(done[nsc++], sizeof done[0], "%s", sc);
        long rows[RP_MAX_RUNS];
        int n = scenario_rows(&t, csc, crun, sc, rows), handling = 0, cl = tcol(&t, "ltr_max");
        for (int i = 0; i < n; i++) handling |= cl >= 0 && isfinite(tnum(&t, rows[i], cl));
        char sid[140];
        scenario_heading(f, sc, handling ? "handling" : "ride", sid, sizeof sid);
        const char *const *list = ih_table_deciding(handling);
        batch_table(f, &t, rows, n, list, cst, cend, crun, sid);
        batch_bars(f, &t, rows, n, list, cst, crun, sid);
        const char *labels[RP_MAX_RUNS];
        int colors[RP_MAX_RUNS];
        for (int i = 0; i < n; i++) { labels[i] = cell(&t, rows[i], crun); colors[i] = i; }
        /* traces (each checked against its run folder's MANIFEST: one that differs is left out, and said so) */
        colset use = *cols;
        default_columns(&use, handling);
        rp_trace *tr[RP_MAX_RUNS];
        const char *names[RP_MAX_RUNS];
        int ntr = 0;
        for (int i = 0; i < n; i++) {
            char rdir[2200], err[2600];
            snprintf(rdir, sizeof rdir, "%.1000s/%.500s/%.500s", dir, sc, cell(&t, rows[i], crun));
            snprintf(path, sizeof path, "%.2100s/trace.csv", rdir);
            /* a trace that is missing, a link, a FIFO or a folder is named (never followed), as a truncated one */
            const char *bad = trace_kind(path);
            if (bad) { note_check(path, bad); continue; }
            if (check_file(rdir, "trace.csv", 0) != 0) continue;
            rp_trace *c = calloc(1, sizeof *c);
            if (!c || trace_read(path, &use, c, err, sizeof err) != 0) {
                if (c) note_check(path, "cannot be read; left out of the report");
                if (c) fprintf(stderr, "ihsim: report: %s\n", err);
                free(c);
                continue;
            }
            tr[ntr] = c;
            names[ntr] = labels[i];
            colors[ntr] = i;
            ntr++;
        }
        /* --columns per scenario: drawn where its traces have them, a column missing here said so
         * (naming the scenario); exit 2 only for a column in no scenario's traces (below) */
        for (int i = 0; ntr > 0 && use.given && i < use.n; i++) {
            if (trace_has(tr[0], use.name[i])) { col_found[i] = 1; continue; }
            char msg[400];
            snprintf(msg, sizeof msg, "--columns: '%.64s' is not a column of scenario %.120s's traces; not drawn for it", use.name[i], sc);
            note_check(sc, msg);
        }
        if (ntr > 0 && !any_traces) /* the valid columns, as the first traces have them */
            for (int j = 0, k = 0; j < tr[0]->nall && k + 70 < (int)sizeof valid; j++)
                k += snprintf(valid + k, sizeof valid - (size_t)k, "%s%s%s", j ? ", " : "", tr[0]->all[j],
                              j + 1 < tr[0]->nall && k + 140 >= (int)sizeof valid ? ", ..." : "");
        if (ntr > 0) any_traces = 1;
        if (ntr > 0 && rc == 0) {
            fprintf(f, "<h3>Traces</h3>\n");
            char pre[160];
            snprintf(pre, sizeof pre, "%s-", sid);
            for (int i = 0; i < use.n; i++)
                if (trace_has(tr[0], use.name[i])) trace_chart(f, pre, use.name[i], tr, names, colors, ntr);
        }
        for (int i = 0; i < ntr; i++) { trace_free(tr[i]); free(tr[i]); }
    }
    for (int i = 0; rc == 0 && any_traces && cols->given && i < cols->n; i++)
        if (!col_found[i]) {
            fprintf(stderr, "ihsim: report: --columns: '%s' is a column of no scenario's traces (scenarios:", cols->name[i]);
            for (int k = 0; k < nsc; k++) fprintf(stderr, "%s %s", k ? "," : "", done[k]);
            fprintf(stderr, "; valid: %s)\n", valid);
            rc = 2;
        }
    table_free(&t);
    if (rc == 0) frf_sections(f, dir);
    return rc;
}

/* ---------------------------------------------------------------- synthesis folder */

/* ---------------------------------------------------------------- critical-speed folder */

/* A batch --critical-speed folder (critical.csv): per scenario critical.md's table (the same
 * columns, notation and floors, critical.c) and a bar chart of the critical speeds. */
static int report_critical(FILE *f, const char *dir) {
    char path[2200];
    rp_table t;
    int rd = folder_table(dir, "critical.csv", "critical-speed table", &t, path, sizeof path);
    if (rd != 0) return rd;
    int csc = tcol(&t, "scenario"), crun = tcol(&t, "run"), cst = tcol(&t, "status"), cres = tcol(&t, "resolution_kmh");
    if (csc < 0 || crun < 0 || cst < 0 || cres < 0 || t.nrow < 1) {
        fprintf(stderr, "ihsim: report: %s: not a critical-speed table (valid: the critical.csv of ihsim batch --critical-speed)\n", path);
        table_free(&t);
        return 2;
    }
    ih_table_metric cols[8];
    int tc[8], nc = ih_table_critical_columns(cols, 8, tnum(&t, 0, cres));
    for (int c = 0; c < nc; c++) tc[c] = tcol(&t, cols[c].key);
    page_head(f, "critical speeds", dir);
    fprintf(f, "<p id=\"report-table\">%ld bisections of ihsim batch --critical-speed (criterion %s, resolution %g km/h): the "
               "critical speed is the lowest entrance speed found to meet the criterion. Bold: the best among the ok bisections, "
               "where it stands out of the resolution. Runs in natural order.</p>\n",
            t.nrow, cell(&t, 0, tcol(&t, "criterion")), tnum(&t, 0, cres));
    char done[64][128];
    int nsc = 0;
    for (long r = 0; r < t.nrow; r++) {
        const char *sc = cell(&t, r, csc);
        int seen = 0;
        for (int i = 0; i < nsc; i++) seen |= !strcmp(done[i], sc);
        if (seen || nsc == 64) continue;
        snprintf(done[nsc++], sizeof done[0], "%s", sc);
        long rows[RP_MAX_RUNS];
        int n = scenario_rows(&t, csc, crun, sc, rows);
        char sid[140];
        scenario_heading(f, sc, "handling", sid, sizeof sid);
        spec_table(f, &t, rows, n, cols, tc, nc, cst, -1, crun, sid);
        spec_bars(f, &t, rows, n, cols, tc, 1, cst, crun, sid);
    }
    table_free(&t);
    return 0;
}

static int report_synth(FILE *f, const char *dir) {
    char path[2200];
    snprintf(path, sizeof path, "%s/catalogue.csv", dir);
    if (check_file(dir, "catalogue.csv", 1) != 0 || (is_file(dir, "pareto.csv") && check_file(dir, "pareto.csv", 1) != 0)) return 2;
    rp_table cat, par;
    if (table_read(path, &cat) != 0) { fprintf(stderr, "ihsim: report: %s: cannot read the catalogue\n", path); return 3; }
    snprintf(path, sizeof path, "%s/pareto.csv", dir);
    int have_par = table_read(path, &par) == 0;
    page_head(f, "synthesis", dir);
    int cr = tcol(&cat, "k_roll_Nm_per_rad"), cp = tcol(&cat, "k_pitch_Nm_per_rad"), cw = tcol(&cat, "k_warp_Nm_per_rad");
    int cfe = tcol(&cat, "feasible"), cpn = tcol(&cat, "paper_name");
    long nfeas = 0;
    for (long r = 0; r < cat.nrow; r++) nfeas += tnum(&cat, r, cfe) == 1;
    fprintf(f, "<p>%ld interconnections in the catalogue, %ld feasible, %ld on the Pareto front (roll and pitch stiffness up, warp "
               "stiffness and pipes down, bounce on target).</p>\n", cat.nrow, nfeas, have_par ? par.nrow : 0L);
    if (have_par) {
        static const char *const show[] = { "wiring", "paper_name", "pipes", "dof", "k_roll_Nm_per_rad", "k_pitch_Nm_per_rad",
                                            "k_warp_Nm_per_rad", "rsdr", "vpi", NULL };
        /* headers with names and units; the numbers with table.c's formatter: 4 significant digits
         * in one notation per column */
        static const char *const head[] = { "wiring", "paper name", "pipes", "DOF", "roll stiffness (N m/rad)",
                                            "pitch stiffness (N m/rad)", "warp stiffness (N m/rad)", "RSDR (-)", "VPI (-)" };
        ih_table_fmt fmt[9];
        for (int i = 0; show[i]; i++) {
            int c = tcol(&par, show[i]);
            double *col = malloc(((size_t)par.nrow + 1) * sizeof *col);
            for (long r = 0; col && r < par.nrow; r++) col[r] = c >= 0 ? tnum(&par, r, c) : NAN;
            fmt[i] = col ? ih_table_column_format(col, (size_t)par.nrow, 1) : (ih_table_fmt){ 0, 0 };
            free(col);
        }
        fprintf(f, "<h2>Pareto front</h2>\n<table id=\"report-table\">\n<tr>");
        for (int i = 0; show[i]; i++)
            if (tcol(&par, show[i]) >= 0) { fprintf(f, "<th class=\"%s\">", i < 2 ? "t" : "n"); rp_html(f, head[i]); fprintf(f, "</th>"); }
        fprintf(f, "</tr>\n");
        for (long r = 0; r < par.nrow; r++) {
            fprintf(f, "<tr>");
            for (int i = 0; show[i]; i++) {
                int c = tcol(&par, show[i]);
                if (c < 0) continue;
                double v = tnum(&par, r, c);
                int text = !isfinite(v) || i < 2;
                fprintf(f, "<td%s>", text ? " class=\"t\"" : "");
                char num[48];
                if (text) rp_html(f, cell(&par, r, c));
                else if (i < 4) fprintf(f, "%.0f", v); /* counts */
                else { ih_table_number(num, sizeof num, fmt[i], v); fprintf(f, "%s", num); }
                fprintf(f, "</td>");
            }
            fprintf(f, "</tr>\n");
        }
        fprintf(f, "</table>\n");
    } else fprintf(f, "<table id=\"report-table\"><tr><td>no pareto.csv</td></tr></table>\n");
    /* the front over the feasible catalogue, the paper's configurations marked */
    long nb = 0, nf = 0, nm = 0;
    double *bx = malloc((cat.nrow + 1) * sizeof *bx), *by = malloc((cat.nrow + 1) * sizeof *by), *bw = malloc((cat.nrow + 1) * sizeof *bw);
    double *mx = malloc((cat.nrow + 1) * sizeof *mx), *my = malloc((cat.nrow + 1) * sizeof *my), *mw = malloc((cat.nrow + 1) * sizeof *mw);
    const char **ml = malloc((cat.nrow + 1) * sizeof *ml);
    for (long r = 0; r < cat.nrow; r++) {
        if (tnum(&cat, r, cfe) != 1) continue;
        bx[nb] = tnum(&cat, r, cr); by[nb] = tnum(&cat, r, cp); bw[nb] = tnum(&cat, r, cw); nb++;
        if (cpn >= 0 && cell(&cat, r, cpn)[0]) { mx[nm] = tnum(&cat, r, cr); my[nm] = tnum(&cat, r, cp); mw[nm] = tnum(&cat, r, cw); ml[nm++] = cell(&cat, r, cpn); }
    }
    long np = have_par ? par.nrow : 0;
    double *fx = malloc((np + 1) * sizeof *fx), *fy = malloc((np + 1) * sizeof *fy), *fw = malloc((np + 1) * sizeof *fw);
    const char **fl = malloc((np + 1) * sizeof *fl);
    for (long r = 0; r < np; r++) {
        fx[nf] = tnum(&par, r, tcol(&par, "k_roll_Nm_per_rad"));
        fy[nf] = tnum(&par, r, tcol(&par, "k_pitch_Nm_per_rad"));
        fw[nf] = tnum(&par, r, tcol(&par, "k_warp_Nm_per_rad"));
        fl[nf++] = cell(&par, r, tcol(&par, "wiring"));
    }
    rp_scatter a = { "pareto-roll-pitch", "Pareto front: roll against pitch stiffness (grey: feasible catalogue; red: the paper's)",
                     "roll stiffness k_roll (N m/rad)", "pitch stiffness k_pitch (N m/rad)", 1, 1, bx, by, nb, fx, fy, nf, fl,
                     mx, my, nm, ml };
    rp_svg_scatter(f, &a);
    rp_scatter b = { "pareto-roll-warp", "Pareto front: roll against warp stiffness", "roll stiffness k_roll (N m/rad)",
                     "warp stiffness k_warp (N m/rad)", 1, 1, bx, bw, nb, fx, fw, nf, fl, mx, mw, nm, ml };
    rp_svg_scatter(f, &b);
    free(bx); free(by); free(bw); free(mx); free(my); free(mw); free(ml); free(fx); free(fy); free(fw); free(fl);
    table_free(&cat);
    if (have_par) table_free(&par);
    frf_sections(f, dir);
    return 0;
}

/* ---------------------------------------------------------------- command */

static int on_opt(void *user, int c, const char *arg) {
    rp_args *a = user;
    if (c == 'o') a->out = arg;
    else if (c == 'c') a->columns = arg;
    else if (c == 'f') a->frf = arg;
    else if (c == 'b') g_baseline = arg;
    return 0;
}

/* --frf LIST: each file an FRF table (else exit 2 naming it), at most RP_MAX_FRF. */
static int parse_frf(const char *list) {
    g_nfrf = 0;
    if (!list) return 0;
    const char *s = list;
    while (*s) {
        const char *e = strchr(s, ',');
        size_t l = e ? (size_t)(e - s) : strlen(s);
        if (l == 0 || l >= sizeof g_frf[0]) return cli_error("report", "--frf: an empty or too long path (valid: 1 to %d bytes)", (int)sizeof g_frf[0] - 1);
        if (g_nfrf == RP_MAX_FRF) return cli_error("report", "--frf: at most %d files", RP_MAX_FRF);
        snprintf(g_frf[g_nfrf], sizeof g_frf[0], "%.*s", (int)l, s);
        ih_csv c;
        char stem[256], err[1200];
        if (frf_read(g_frf[g_nfrf], &c, stem, sizeof stem, err, sizeof err) != 0) return cli_error("report", "--frf: %s", err);
        ih_csv_free(&c);
        g_nfrf++;
        s += l + (e ? 1 : 0);
    }
    return 0;
}

/* dir/name of an output path. */
static void split_path(const char *path, char *dir, size_t dl, char *name, size_t nl) {
    const char *s = strrchr(path, '/');
    if (!s) { snprintf(dir, dl, "."); snprintf(name, nl, "%s", path); return; }
    snprintf(dir, dl, "%.*s", (int)(s - path) ? (int)(s - path) : 1, (s - path) ? path : "/");
    snprintf(name, nl, "%s", s + 1);
}

/* A lock this reader cannot write (another user's folder, a read-only mount): held shared, so a
 * writer holding it exclusively is seen (-2 after the message); no lock file at all: no writer
 * (-1). flock works on a read-only descriptor. */
static int shared_lock(const char *dir) {
    char path[1200];
    snprintf(path, sizeof path, "%s/.ihsim.lock", dir);
    int fd = open(path, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT) return -1;
        fprintf(stderr, "ihsim: report: %s: cannot open the folder's lock: %s\n", path, strerror(errno));
        return -2;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        fprintf(stderr, "ihsim: report: %s: the folder's lock is not a regular file: refusing to read the folder\n", path);
        close(fd);
        return -2;
    }
    if (flock(fd, LOCK_SH | LOCK_NB) != 0) {
        fprintf(stderr, "ihsim: report: %s: in use by another ihsim (it holds %s): wait for it to end\n", dir, path);
        close(fd);
        return -2;
    }
    return fd;
}

/* The folder read under its lock, so that no batch, sweep, synth or run writes it meanwhile
 * (exit 3 naming the holder); a folder whose lock this reader cannot create or write is locked
 * shared (shared_lock). -2: held by another ihsim, or refused (printed). */
static int report_lock(const char *dir) {
    int fd = ih_dir_lock(dir);
    if (fd >= 0) return fd;
    if (errno == EROFS || errno == EACCES) return shared_lock(dir);
    fprintf(stderr, "ihsim: report: %s\n", ih_last_error());
    return -2;
}

/* The page of a checked folder of its kind (1 run, 2 batch, 3 synthesis, 4 critical speed),
 * written to a temporary name and renamed into place. */
static int report_write(const char *dir, const rp_args *a, colset *cols, int kind) {
    char odir[1100], oname[256];
    if (a->out) split_path(a->out, odir, sizeof odir, oname, sizeof oname);
    else { snprintf(odir, sizeof odir, "%s", dir); snprintf(oname, sizeof oname, "report.html"); }
    g_nchecks = 0;
    ih_file *o;
    if (ih_file_open(odir, oname, &cli_io, &o) != IH_OK) { fprintf(stderr, "ihsim: report: %s\n", ih_last_error()); return 3; }
    FILE *of = ih_file_stream(o);
    int rc = kind == 1 ? report_run(of, dir, cols) : kind == 2 ? report_batch(of, dir, cols) : kind == 4 ? report_critical(of, dir)
                                                                                     : report_synth(of, dir);
    if (rc != 0) { ih_file_abort(o); return rc; }
    checks_section(of);
    fprintf(of, "</body>\n</html>\n");
    if (ih_file_commit(o) != IH_OK) { fprintf(stderr, "ihsim: report: %s\n", ih_last_error()); return 3; }
    printf("%s/%s\n", odir, oname);
    return 0;
}

int cmd_report(int argc, char **argv) {
    static const struct option lo[] = { { "out", required_argument, NULL, 'o' }, { "columns", required_argument, NULL, 'c' },
                                        { "frf", required_argument, NULL, 'f' }, { "baseline", required_argument, NULL, 'b' },
                                        { NULL, 0, NULL, 0 } };
    const cli_parse p = { "report", usage_report, "o:c:", lo, 1, 1, NULL, 0 };
    rp_args a = { NULL, NULL, NULL };
    g_baseline = NULL;
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, &a, pos, &npos);
    if (rc != 0) return rc > 0 ? 0 : 2;
    const char *dir = pos[0];
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) { fprintf(stderr, "ihsim: report: %s: not a folder\n", dir); return 2; }
    colset cols;
    if (parse_columns(a.columns, &cols) != 0) return 2;
    if (parse_frf(a.frf) != 0) return 2;
    int kind = is_file(dir, "summary.json") && is_file(dir, "trace.csv") ? 1 : is_file(dir, "summary.csv") ? 2 : is_file(dir, "catalogue.csv") ? 3
             : is_file(dir, "critical.csv") ? 4 : 0;
    if (!kind) {
        fprintf(stderr, "ihsim: report: %s: not a run, batch, critical-speed or synthesis folder (valid: a folder with summary.json "
                        "and trace.csv, with summary.csv, with critical.csv, or with catalogue.csv)\n", dir);
        return 2;
    }
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    int lock = report_lock(dir);
    if (lock == -2) return 3;
    rc = report_write(dir, &a, &cols, kind);
    ih_dir_unlock(lock);
    return rc;
}
