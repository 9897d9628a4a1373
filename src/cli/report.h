/* `ihsim report`: one self-contained HTML page (inline SVG drawn here, no script, no network) for
 * a run, batch or synthesis folder. report_svg.c draws the charts, cmd_report.c reads the folders
 * and lays out the page. */
#ifndef IH_CLI_REPORT_H
#define IH_CLI_REPORT_H

#include <stdio.h>

#define RP_NPALETTE 26

/* One line of a chart: n points (x increasing for line charts). */
typedef struct rp_series { const char *name; const double *x, *y; long n; } rp_series;

typedef struct rp_lines {
    const char *id, *title, *xlabel, *ylabel;
    int logx, logy;           /* log-scaled axes (FRF) */
    double xmin, xmax;        /* NaN: the data's range */
    const rp_series *s;
    int ns;
    const int *color;         /* palette index per series (NULL: 0, 1, 2, ...) */
} rp_lines;

/* A line chart with its legend outside the data, right of the plot area. */
void rp_svg_lines(FILE *f, const rp_lines *p);
/* Horizontal bars, one per label (NaN: no bar, text[i] or "-"), a zero line when values change
 * sign; the bars with best[i] marked "(best)" (the table's bold rows: within the floor of the best,
 * where some row stands out of it; NULL: none); the noise floor drawn as a band of +-floor around
 * ref (NaN: none); text[i] the value as the table prints it (NULL: %.4g). The title is the
 * metric's label, the unit its unit. */
typedef struct rp_bars {
    const char *id, *title, *unit;
    const char *const *labels;
    const double *v;
    const int *color, *best;
    int n;
    double floor, ref;
    const char *ref_text;
    const char *const *text;
} rp_bars;
void rp_svg_bars(FILE *f, const rp_bars *b);
/* A scatter of background points (grey) and labelled foreground points (coloured, with a
 * tooltip); log axes when asked. */
typedef struct rp_scatter {
    const char *id, *title, *xlabel, *ylabel;
    int logx, logy;
    const double *bx, *by; long nb;          /* background */
    const double *fx, *fy; long nf;          /* foreground */
    const char *const *flabel;               /* tooltip per foreground point (may be NULL) */
    const double *mx, *my; long nm;          /* marked points, labelled on the chart */
    const char *const *mlabel;
} rp_scatter;
void rp_svg_scatter(FILE *f, const rp_scatter *p);

/* Palette: 13 colours, solid for the first 13 series, then one dash pattern per further 13, so
 * every series keeps its own colour and pattern (up to RP_MAX_RUNS and beyond). */
const char *rp_color(int i);
const char *rp_dash(int i);
/* Axis label of a column from its unit suffix: "roll_deg" -> "roll (deg)", with the sign
 * convention where the model has one. */
void rp_label(const char *col, char *out, size_t len);
/* The unit of a column's suffix ("deg", "m/s^2", "-" when none). */
const char *rp_unit(const char *col);
/* Text escaped for HTML. */
void rp_html(FILE *f, const char *s);
/* Natural order of names: U1 < U2 < C1 < C2 < C10 (ih_natcmp: batch, report and the plot tools agree). */
int rp_natcmp(const char *a, const char *b);

#endif
