/* Comparison tables: the library's metric table's compared rows (unit, direction, noise floor) and
 * the one writer.
 * Invariants: a difference of at most the metric's floor is shown as "=" and never makes a row
 * best (bold) or counts as a ranking; a column prints every number in one notation with 4
 * significant digits of its largest value; a yes/no metric (unit "") prints yes/no and its floor is
 * half a step; the same input gives the same bytes. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ihsim/ihsim_study.h"
#include "ihsim/ihsim.h"

/* The comparison tables' metrics are the library's metric table's rows with a noise floor
 * (src/run/metrics.c, through ih_metric_info: the floors are the smallest difference a run of the
 * shipped scenarios resolves beyond its solver tolerances and output step; docs/TABLES.md lists
 * them and make test checks it does), and the deciding columns its ride/handling positions. */
#define TAB_MAX 64
static ih_table_metric metrics[TAB_MAX + 1];
static const char *deciding[2][TAB_MAX + 1];
static pthread_once_t once = PTHREAD_ONCE_INIT;

/* The deciding columns of one kind (handling 0/1) in their positions, NULL-terminated. */
static void build_deciding(int handling) {
    int n = 0;
    for (int pos = 1; pos <= ih_metric_count() && n < TAB_MAX; pos++)
        for (int i = 0; i < ih_metric_count(); i++) {
            const ih_metric *m = ih_metric_info(i);
            if ((handling ? m->handling_column : m->ride_column) == pos) deciding[handling][n++] = m->name;
        }
    deciding[handling][n] = NULL;
}

static void build(void) {
    int n = 0;
    for (int i = 0; i < ih_metric_count() && n < TAB_MAX; i++) {
        const ih_metric *m = ih_metric_info(i);
        if (m->floor > 0) metrics[n++] = (ih_table_metric){ m->name, m->label, m->unit, m->better, m->floor };
    }
    metrics[n] = (ih_table_metric){ NULL, NULL, NULL, 0, 0.0 };
    build_deciding(0);
    build_deciding(1);
}

const ih_table_metric *ih_table_metrics(void) {
    pthread_once(&once, build);
    return metrics;
}

const char *const *ih_table_deciding(int handling) {
    pthread_once(&once, build);
    return deciding[handling ? 1 : 0];
}

const ih_table_metric *ih_table_metric_find(const char *key) {
    if (!key) return NULL;
    for (const ih_table_metric *m = ih_table_metrics(); m->key; m++)
        if (!strcmp(m->key, key)) return m;
    return NULL;
}

double ih_table_floor(const ih_table_metric *m, double a, double b) {
    double rel = 1e-9 * fmax(fabs(a), fabs(b));
    return fmax(m ? m->floor_abs : 0.0, rel);
}

int ih_table_differ(const ih_table_metric *m, double a, double b) { return fabs(a - b) > ih_table_floor(m, a, b); }

ih_table_fmt ih_table_column_format(const double *v, size_t n, size_t stride) {
    double mx = 0.0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i * stride])) mx = fmax(mx, fabs(v[i * stride]));
    ih_table_fmt f = { 0, 0 };
    if (mx == 0.0) return f;
    /* the decade of the largest value as printed with 4 digits (9.99996 is 1.000e+01, 99999.7 is
     * 1.000e+05): the notation and the decimals follow the rounded value, not the raw one */
    char b[32];
    snprintf(b, sizeof b, "%.3e", mx);
    int e = atoi(strchr(b, 'e') + 1);
    if (e >= 5 || e < -3) { f.sci = 1; return f; }
    f.decimals = 3 - e;
    return f;
}

void ih_table_number(char *buf, size_t len, ih_table_fmt f, double v) {
    if (!isfinite(v)) { snprintf(buf, len, "-"); return; }
    if (f.sci) { snprintf(buf, len, "%.3e", v); return; }
    if (f.decimals >= 0) { snprintf(buf, len, "%.*f", f.decimals, v); return; }
    double q = pow(10.0, -f.decimals); /* 11364 with 4 digits: 11360 */
    snprintf(buf, len, "%.0f", round(v / q) * q);
}

void ih_table_header(char *buf, size_t len, const ih_table_metric *m) {
    if (!buf || !len) return;
    if (!m || !m->label) snprintf(buf, len, "%s", "");
    else if (m->unit && m->unit[0]) snprintf(buf, len, "%s (%s)", m->label, m->unit);
    else snprintf(buf, len, "%s", m->label);
}

static double at(const ih_table_spec *t, int r, int c) { return t->v[(size_t)r * (size_t)t->ncols + (size_t)c]; }
static int rankable(const ih_table_spec *t, int r) { return !t->rankable || t->rankable[r]; }

int ih_table_is_best(const ih_table_spec *t, int r, int c) {
    const ih_table_metric *m = &t->cols[c];
    if (m->better == 0 || !rankable(t, r) || !isfinite(at(t, r, c))) return 0;
    int best = -1, apart = 0;
    for (int q = 0; q < t->nrows; q++)
        if (rankable(t, q) && isfinite(at(t, q, c)) && (best < 0 || m->better * (at(t, q, c) - at(t, best, c)) > 0)) best = q;
    for (int q = 0; q < t->nrows; q++)
        if (rankable(t, q) && isfinite(at(t, q, c))) apart |= ih_table_differ(m, at(t, q, c), at(t, best, c));
    return apart && !ih_table_differ(m, at(t, r, c), at(t, best, c));
}

void ih_table_cell(const ih_table_spec *t, int r, int c, ih_table_fmt f, char *buf, size_t len) {
    const ih_table_metric *m = &t->cols[c];
    double v = at(t, r, c);
    const char *note = t->notes ? t->notes[(size_t)r * (size_t)t->ncols + (size_t)c] : NULL;
    if (note) { snprintf(buf, len, "%s", note); return; }
    if (!isfinite(v)) { snprintf(buf, len, "-"); return; }
    char num[48];
    if (!m->unit[0]) snprintf(num, sizeof num, "%s", v != 0 ? "yes" : "no");
    else ih_table_number(num, sizeof num, f, v);
    double b = t->baseline >= 0 && t->baseline < t->nrows && t->baseline != r ? /* a baseline of no row: none */ at(t, t->baseline, c) : NAN;
    if (!isfinite(b) || !m->unit[0]) snprintf(buf, len, "%s", num);
    else if (!ih_table_differ(m, v, b)) snprintf(buf, len, "%s (=)", num);
    else if (fabs(b) > ih_table_floor(m, b, b)) snprintf(buf, len, "%s (%+.1f %%)", num, 100.0 * (v / b - 1.0));
    else snprintf(buf, len, "%s", num); /* a baseline within the floor of zero: no percentage of noise */
}

static void header(const ih_table_spec *t, int c, char *buf, size_t len) {
    if (c < t->nlabels) snprintf(buf, len, "%s", t->label_heads[c]);
    else ih_table_header(buf, len, &t->cols[c - t->nlabels]);
}

/* The text of cell (r, c) of the whole table (labels first), bold marks included. */
static void text(const ih_table_spec *t, const ih_table_fmt *fmt, int r, int c, char *buf, size_t len) {
    if (c < t->nlabels) { /* a name: neutralised in Markdown (a leading = + - @, '|') */
        const char *s = t->labels[(size_t)r * (size_t)t->nlabels + (size_t)c];
        if (t->md) ih_md_escape(buf, len, s);
        else snprintf(buf, len, "%s", s);
        return;
    }
    int k = c - t->nlabels;
    char cell[96];
    ih_table_cell(t, r, k, fmt[k], cell, sizeof cell);
    int best = ih_table_is_best(t, r, k);
    if (best && t->md) snprintf(buf, len, "**%s**", cell);
    else snprintf(buf, len, "%s%s", cell, best ? " *" : "");
}

void ih_table_write(FILE *f, const ih_table_spec *t) {
    /* a table that cannot be read (no stream, no columns, negative sizes, labels missing)
     * writes nothing */
    if (!f || !t || t->nrows < 0 || t->ncols < 0 || t->nlabels < 0 || (t->ncols > 0 && !t->cols) ||
        (t->ncols > 0 && t->nrows > 0 && !t->v) || (t->nlabels > 0 && (!t->label_heads || (t->nrows > 0 && !t->labels))))
        return;
    int nc = t->nlabels + t->ncols;
    ih_table_fmt *fmt = calloc((size_t)(t->ncols > 0 ? t->ncols : 1), sizeof *fmt);
    int *w = calloc((size_t)(nc > 0 ? nc : 1), sizeof *w);
    if (!fmt || !w) { free(fmt); free(w); return; }
    for (int k = 0; k < t->ncols; k++) fmt[k] = ih_table_column_format(t->v + k, (size_t)t->nrows, (size_t)t->ncols);
    char buf[256];
    for (int c = 0; c < nc && !t->md; c++) {
        header(t, c, buf, sizeof buf);
        w[c] = (int)strlen(buf);
        for (int r = 0; r < t->nrows; r++) {
            text(t, fmt, r, c, buf, sizeof buf);
            if ((int)strlen(buf) > w[c]) w[c] = (int)strlen(buf);
        }
    }
    for (int r = -1; r < t->nrows; r++) {
        for (int c = 0; c < nc; c++) {
            if (r < 0) header(t, c, buf, sizeof buf);
            else text(t, fmt, r, c, buf, sizeof buf);
            if (t->md) fprintf(f, "%s %s", c ? " |" : "|", buf);
            else fprintf(f, "%s%*s", c ? "  " : "", c < t->nlabels ? -w[c] : w[c], buf);
        }
        fprintf(f, "%s\n", t->md ? " |" : "");
        if (r < 0 && t->md) {
            for (int c = 0; c < nc; c++) fprintf(f, "%s", c < t->nlabels ? "|---" : "|---:");
            fprintf(f, "|\n");
        }
    }
    if (t->md) fprintf(f, "\n");
    free(fmt);
    free(w);
}

/* One metric's row of the reference: key, unit, meaning, which runs, how the tables compare it. */
static void reference_row(FILE *f, const ih_metric *m) {
    char desc[512], cmp[96] = "";
    ih_md_escape(desc, sizeof desc, m->description);
    if (m->floor > 0)
        snprintf(cmp, sizeof cmp, "%s, floor %g", m->better > 0 ? "higher" : m->better < 0 ? "lower" : "neither", m->floor);
    fprintf(f, "| `%s` | %s | %s | %s | %s |\n", m->name, m->unit[0] ? m->unit : "yes/no", desc,
            m->study ? "study" : m->handling_only ? "handling" : "all", cmp);
}

void ih_table_write_metric_reference(FILE *f) {
    fprintf(f, "## summary.json metrics\n\n"
               "Every number and yes/no at the top level of a run's `summary.json`, in its order, from the one metric "
               "table (`src/run/metrics.c`): C reads them from a run's `ih_summary` with `ih_result_get(&s, \"pitch_max_deg\", "
               "&v)` and lists them with `ih_metric_count()` / `ih_metric_info(i)`; Python with `ihsim.metrics()` and "
               "`Result.metric(name)`. Unit `1` is a count, `-` a ratio; a yes/no is `true`/`false` (1/0). Runs: `all`, "
               "`handling` (absent from a ride run's summary), `study` (not a run's: `batch --critical-speed`'s "
               "`critical.csv`). Compared: the direction and noise floor of the comparison tables (docs/TABLES.md); "
               "null in `summary.json` is NaN.\n\n"
               "| key | unit | meaning | runs | compared |\n|---|---|---|---|---|\n");
    for (int i = 0; i < ih_metric_count(); i++) reference_row(f, ih_metric_info(i));
}

/* ---------------------------------------------------------------- text cells */

static int csv_is_number(const char *s) {
    char *e;
    if (!*s) return 0;
    double v = strtod(s, &e);
    (void)v;
    return *e == '\0' && e != s && strchr("+-.0123456789", s[0]) != NULL;
}

static int csv_risky(const char *s) { return s[0] && strchr("=+-@\t\r'", s[0]) != NULL && !csv_is_number(s); }

void ih_csv_cell(FILE *f, const char *s) {
    if (!s) s = "";
    int risky = csv_risky(s);
    if (!risky && !strpbrk(s, ",\"\n\r")) { fputs(s, f); return; }
    fputc('"', f);
    if (risky) fputc('\'', f);
    for (; *s; s++) { if (*s == '"') fputc('"', f); fputc(*s, f); }
    fputc('"', f);
}

const char *ih_csv_uncell(const char *s) { return !s ? "" : s[0] == '\'' && s[1] && strchr("=+-@\t\r'", s[1]) ? s + 1 : s; }

void ih_md_escape(char *out, size_t len, const char *s) {
    size_t k = 0;
    if (!len) return;
    if (!s) s = "";
    for (const char *c = s; *c; c++) {
        int esc = (c == s && strchr("=+-@", *c)) || *c == '|';
        if (k + (size_t)esc + 1 >= len) break; /* the character (and its backslash) and the '\0' */
        if (esc) out[k++] = '\\';
        out[k++] = *c == '\n' || *c == '\r' || *c == '\t' ? ' ' : *c;
    }
    out[k] = '\0';
}

void ih_md_text(FILE *f, const char *s) {
    if (!s) s = "";
    for (const char *c = s; *c; c++) {
        if ((c == s && strchr("=+-@", *c)) || *c == '|') fputc('\\', f);
        fputc(*c == '\n' || *c == '\r' || *c == '\t' ? ' ' : *c, f);
    }
}

/* ---------------------------------------------------------------- natural order */

static int nat_group(const char *s) { return s[0] == 'U' && s[1] >= '0' && s[1] <= '9' ? 0 : 1; }
static int is_digit(char c) { return c >= '0' && c <= '9'; }

static int nat_names(const char *a, const char *b) {
    int ga = nat_group(a), gb = nat_group(b);
    if (ga != gb) return ga - gb;
    while (*a && *b) {
        if (is_digit(*a) && is_digit(*b)) { /* numbers as numbers: without leading zeros, the longer is larger */
            while (*a == '0' && is_digit(a[1])) a++;
            while (*b == '0' && is_digit(b[1])) b++;
            size_t na = 0, nb = 0;
            while (is_digit(a[na])) na++;
            while (is_digit(b[nb])) nb++;
            if (na != nb) return na < nb ? -1 : 1;
            int c = strncmp(a, b, na);
            if (c) return c;
            a += na;
            b += nb;
            continue;
        }
        if (*a != *b) return (unsigned char)*a - (unsigned char)*b;
        a++;
        b++;
    }
    return (unsigned char)*a - (unsigned char)*b;
}

int ih_natcmp(const char *a, const char *b) {
    if (!a || !b) return !a - !b; /* NULL after every name, equal to itself */
    const char *sa = strrchr(a, '/'), *sb = strrchr(b, '/');
    int c = nat_names(sa ? sa + 1 : a, sb ? sb + 1 : b);
    return c ? c : strcmp(a, b);
}

/* ---------------------------------------------------------------- critical.md's columns */

int ih_table_critical_columns(ih_table_metric *out, int max, double res_kmh) {
    static const ih_table_metric cols[] = {
        { "critical_speed_kmh", "critical speed", "km/h", +1, 0.0 }, { "below_kmh", "not met at", "km/h", 0, 0.0 },
        { "ltr_below", "LTR below", "-", 0, 1e-3 }, { "ltr_above", "LTR above", "-", 0, 1e-3 },
        { "roll_max_below_deg", "peak roll below", "deg", 0, 0.01 }, { "roll_max_above_deg", "peak roll above", "deg", 0, 0.01 } };
    int n = 0;
    if (!out) return 0;
    for (; n < max && n < (int)(sizeof cols / sizeof cols[0]); n++) out[n] = cols[n];
    for (int i = 0; i < n; i++) /* the speeds are resolved to the bisection's resolution: their floor */
        if (!strcmp(out[i].unit, "km/h")) out[i].floor_abs = res_kmh;
    return n;
}

const char *ih_table_critical_note(const char *status) {
    return !status ? NULL : !strcmp(status, "met_at_lo") ? "below LO" : !strcmp(status, "not_met_up_to_hi") ? "above HI" : NULL;
}
