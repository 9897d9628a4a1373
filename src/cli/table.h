/* Comparison tables (batch's summary.md, --critical-speed's critical.md and console table, synth's
 * ranking.md, ihsim report): one table of metrics with their unit, direction and noise floor, and
 * one writer. A difference within a metric's floor is no difference: shown as "=", never bolded
 * or ranked. Every number has 4 significant digits, in one notation per column. */
#ifndef IH_CLI_TABLE_H
#define IH_CLI_TABLE_H

#include <stddef.h>
#include <stdio.h>

typedef struct tab_metric {
    const char *key;    /* summary.json's */
    const char *label;  /* the header, without the unit */
    const char *unit;   /* "-" for a ratio, "" for yes/no */
    int better;         /* +1 higher, -1 lower, 0 neither */
    double floor_abs;   /* differences up to this are noise (absolute, in the unit) */
} tab_metric;

/* The metrics that decide a ride (0) or handling (1) scenario, NULL-terminated: the columns of
 * batch's summary.md and of ihsim report's tables. */
const char *const *tab_deciding(int handling);
/* The compared metrics: the rows of the library's metric table with a noise floor (ih_metric_info),
 * ended by a NULL key (docs/TABLES.md lists them). */
const tab_metric *tab_metrics(void);
/* The metric's entry in the one table, or NULL. */
const tab_metric *tab_metric_find(const char *key);
/* The floor of a difference between a and b: the metric's absolute floor, at least 1e-9 |a|, |b|. */
double tab_floor(const tab_metric *m, double a, double b);
/* 1 if a and b differ by more than the metric's floor. */
int tab_differ(const tab_metric *m, double a, double b);

/* The notation of a column: 4 significant digits, fixed (decimals for the largest value) or, when
 * the largest |v| rounded to 4 digits is >= 1e5 or < 1e-3, scientific for every value (the decade
 * is the rounded value's: 9.99996 gives 2 decimals, "10.00"). */
typedef struct tab_fmt { int sci, decimals; } tab_fmt;
tab_fmt tab_column_format(const double *v, size_t n, size_t stride);
void tab_number(char *buf, size_t len, tab_fmt f, double v);
/* "label (unit)", or the label alone without a unit. */
void tab_header(char *buf, size_t len, const tab_metric *m);

typedef struct tab_spec {
    const tab_metric *cols;
    int ncols, nrows;
    const double *v;                  /* nrows x ncols, row-major; NAN: an empty cell */
    const char *const *labels;        /* nrows x nlabels text columns before the numbers */
    int nlabels;
    const char *const *label_heads;
    int md;                           /* 1: a markdown table, 0: aligned text for the console */
    int baseline;                     /* the row differences refer to (-1: none) */
    const int *rankable;              /* rows that may be bold (the ok runs; NULL: all) */
    const char *const *notes;         /* nrows x ncols: a text shown instead of the cell's number
                                         (e.g. "below LO"; NULL, or a NULL entry: the number) */
} tab_spec;

/* Best of a column: 1 for the rows within the floor of the best value among the rankable rows,
 * when some rankable row is farther than the floor from it (otherwise no row is best). */
int tab_is_best(const tab_spec *t, int r, int c);
/* The cell's text (value, and beside the baseline "(=)" or "(+x.x %)"), bold marks excluded. */
void tab_cell(const tab_spec *t, int r, int c, tab_fmt f, char *buf, size_t len);
void tab_write(FILE *f, const tab_spec *t);

/* The columns of critical.md (keys of critical.csv; ihsim report shows the same), the speeds'
 * noise floor the resolution; their number (at most max). */
int crit_columns(tab_metric *out, int max, double res_kmh);
/* The critical speed's cell of a bisection that ended with status: "below LO" (met at LO), "above
 * HI" (not met up to HI), else NULL (the number, or "-" without one). */
const char *crit_note(const char *status);

/* The reference of every metric of the library's table (Markdown, `ihsim keys`'s last section,
 * so docs/FILES.md): key, unit, meaning, which runs have it, how the comparison tables treat it. */
void tab_write_metric_reference(FILE *f);

/* ---- text cells and names of the CLI's tables */

/* One text cell of a CSV that ihsim writes (names, tags, messages: user text), into f: quoted per
 * RFC 4180 when it holds a comma, a quote or a line break, and neutralised against formula
 * injection (OWASP, CSV Injection): a cell starting with '=', '+', '-', '@', a tab or a carriage
 * return gets a leading single quote and is quoted, unless the whole cell is a number (-5, +1e3
 * stay numbers); a cell starting with a single quote gets one more, so cli_csv_uncell reverses
 * it exactly. */
void cli_csv_cell(FILE *f, const char *s);
/* The text cli_csv_cell wrote (after the RFC 4180 unquoting): its leading quote dropped. */
const char *cli_csv_uncell(const char *s);
/* A name in Markdown (a table cell or a line of summary.md, critical.md, ranking.md): a leading
 * '=', '+', '-' or '@' escaped with a backslash (a cell pasted into a spreadsheet stays text, as
 * cli_csv_cell does), every '|' written "\|" (it would split the table's cell) and line breaks
 * and tabs as spaces. cli_md_escape writes into out (truncated to len), cli_md_text to f. */
void cli_md_escape(char *out, size_t len, const char *s);
void cli_md_text(FILE *f, const char *s);

/* The one natural order of names (batch's files and tables, ihsim report, tools/plotstyle.py's
 * natural_key): by the name after the last '/', the unconnected U<digit>... first (U1..U4, as the
 * paper lists them), then the others, runs of digits compared as numbers (C1, C2, ..., C10, C18);
 * equal names by their full text. */
int cli_natcmp(const char *a, const char *b);

#endif
