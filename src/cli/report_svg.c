/* Inline SVG charts for `ihsim report`. Invariants: output depends on the data only (fixed
 * geometry, fixed number formats: the same folder gives the same bytes); every chart is an <svg>
 * element with the caller's id, a <title> and labelled axes with units; legends sit outside the
 * plot area; long series are thinned to the minimum and maximum per pixel column, so peaks stay;
 * non-finite values break a line instead of drawing to zero. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"
#include "ihsim/ihsim_study.h"

/* 13 colours apart on white (tab10 without its light ones, plus black, navy, dark green, magenta) */
static const char *const COLORS[13] = { "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#c20088",
                                        "#222222", "#17becf", "#bcbd22", "#003380", "#005c31", "#7f7f7f" };

const char *rp_color(int i) { return COLORS[(i < 0 ? -i : i) % 13]; }
/* solid for the first 13 series, then a dash pattern of its own per further 13 (dash 3 j + 4,
 * gap 4), so every series has its own colour and pattern, as tools/plotstyle.py's style() */
const char *rp_dash(int i) {
    static char pat[64][16];
    int j = (i < 0 ? -i : i) / 13;
    if (j == 0) return "none";
    if (j > 63) j = 63; /* beyond 832 series (RP_MAX_RUNS is 512) */
    snprintf(pat[j], sizeof pat[j], "%d 4", 3 * j + 4);
    return pat[j];
}

void rp_html(FILE *f, const char *s) {
    for (; s && *s; s++)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        default: fputc(*s, f);
        }
}

/* ---------------------------------------------------------------- units */

typedef struct unit_row { const char *suffix, *unit; } unit_row;
/* longest suffixes first: "_Nm_per_rad" before "_rad" */
static const unit_row UNITS[] = {
    { "_Nm_per_rad", "N m/rad" }, { "_N_per_m", "N/m" }, { "_mps1p75", "m/s^1.75" }, { "_radps2", "rad/s^2" },
    { "_mps2", "m/s^2" },         { "_m3ps", "m^3/s" },  { "_radps", "rad/s" },      { "_dps", "deg/s" },
    { "_mps", "m/s" },            { "_deg", "deg" },     { "_rad", "rad" },          { "_Hz", "Hz" },
    { "_kmh", "km/h" },   { "_Nm", "N m" },             { "_Pa", "Pa" },       { "_N", "N" },              { "_m", "m" },
    { "_s", "s" },                { NULL, NULL } };

static const unit_row *unit_of(const char *col) {
    size_t n = strlen(col);
    for (const unit_row *u = UNITS; u->suffix; u++) {
        size_t k = strlen(u->suffix);
        if (n > k && !strcmp(col + n - k, u->suffix)) return u;
    }
    return NULL;
}

const char *rp_unit(const char *col) {
    const unit_row *u = unit_of(col);
    return u ? u->unit : "-";
}

/* sign conventions of the trace (README, Outputs) */
static const char *convention(const char *q) {
    if (!strcmp(q, "roll")) return ", left up +";
    if (!strcmp(q, "pitch")) return ", nose down +";
    if (!strncmp(q, "defl_", 5)) return ", compression +";
    if (!strcmp(q, "z") || !strcmp(q, "az") || !strcmp(q, "seat_az")) return ", up +";
    if (!strcmp(q, "ay") || !strcmp(q, "seat_ay")) return ", left +";
    if (!strcmp(q, "ax") || !strcmp(q, "seat_ax")) return ", forward +";
    return "";
}

void rp_label(const char *col, char *out, size_t len) {
    const unit_row *u = unit_of(col);
    char q[128];
    size_t n = strlen(col) - (u ? strlen(u->suffix) : 0);
    snprintf(q, sizeof q, "%.*s", (int)(n < sizeof q ? n : sizeof q - 1), col);
    snprintf(out, len, "%s (%s%s)", q, u ? u->unit : "-", convention(q));
}

/* ---------------------------------------------------------------- natural order */

int rp_natcmp(const char *a, const char *b) { return ih_natcmp(a, b); }

/* ---------------------------------------------------------------- axes */

typedef struct axis { double lo, hi; int log; double px0, px1; } axis;

static double tx(const axis *a, double v) {
    double u = a->log ? (log10(v) - log10(a->lo)) / (log10(a->hi) - log10(a->lo)) : (v - a->lo) / (a->hi - a->lo);
    return a->px0 + u * (a->px1 - a->px0);
}

/* A step of 1, 2 or 5 times a power of ten giving about n ticks over the range. */
static double nice_step(double range, int n) {
    double raw = range / n, p = pow(10.0, floor(log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

/* Pad a linear range to whole ticks; a flat or empty range gets a unit width. */
static void settle(axis *a, int nticks) {
    if (!(a->hi > a->lo) || !isfinite(a->lo) || !isfinite(a->hi)) {
        double c = isfinite(a->lo) ? a->lo : 0.0, w = fabs(c) > 0 ? 0.1 * fabs(c) : 1.0;
        a->lo = c - w;
        a->hi = c + w;
    }
    if (a->log) {
        if (!(a->lo > 0)) a->lo = a->hi / 1e3;
        return;
    }
    double st = nice_step(a->hi - a->lo, nticks);
    a->lo = floor(a->lo / st + 1e-9) * st;
    a->hi = ceil(a->hi / st - 1e-9) * st;
}

static void fmt_tick(double v, double step, char *buf, size_t len) {
    if (fabs(v) < 1e-9 * step) { snprintf(buf, len, "0"); return; }
    if (fabs(v) >= 1e5 || (fabs(v) > 0 && fabs(v) < 1e-3)) snprintf(buf, len, "%.3g", v);
    else {
        int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
        snprintf(buf, len, "%.*f", dec > 6 ? 6 : dec, v);
    }
}

/* Grid lines and tick labels of one axis (horizontal: along x). */
static void draw_ticks(FILE *f, const axis *a, int horizontal, double o0, double o1) {
    char buf[32];
    if (a->log) {
        for (double d = pow(10, floor(log10(a->lo))); d <= a->hi * 1.0001; d *= 10)
            for (int m = 1; m < 10; m++) {
                double v = d * m;
                if (v < a->lo * 0.9999 || v > a->hi * 1.0001) continue;
                double p = tx(a, v);
                int major = m == 1;
                if (horizontal) fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>\n", p, o0, p, o1, major ? "g1" : "g2");
                else fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>\n", o0, p, o1, p, major ? "g1" : "g2");
                if (!major && !(m == 2 || m == 5) && a->hi / a->lo > 20) continue;
                snprintf(buf, sizeof buf, "%g", v);
                if (horizontal) fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\" text-anchor=\"middle\">%s</text>\n", p, o0 + 14, buf);
                else fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\" text-anchor=\"end\">%s</text>\n", o0 - 4, p + 4, buf);
            }
        return;
    }
    double st = nice_step(a->hi - a->lo, horizontal ? 8 : 5);
    for (double v = ceil(a->lo / st - 1e-9) * st; v <= a->hi + 1e-9 * st; v += st) {
        double p = tx(a, v);
        fmt_tick(v, st, buf, sizeof buf);
        const char *cl = fabs(v) < 1e-9 * st ? "g0" : "g1";
        if (horizontal) {
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>\n", p, o0, p, o1, cl);
            fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\" text-anchor=\"middle\">%s</text>\n", p, o0 + 14, buf);
        } else {
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" class=\"%s\"/>\n", o0, p, o1, p, cl);
            fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\" text-anchor=\"end\">%s</text>\n", o0 - 4, p + 4, buf);
        }
    }
}

static void svg_open(FILE *f, const char *id, const char *title, double w, double h) {
    fprintf(f, "<svg id=\"");
    rp_html(f, id);
    fprintf(f, "\" class=\"chart\" xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
               "role=\"img\">\n<title>", w, h, w, h);
    rp_html(f, title);
    fprintf(f, "</title>\n<text x=\"%.1f\" y=\"16\" class=\"tt\" text-anchor=\"middle\">", w / 2);
    rp_html(f, title);
    fprintf(f, "</text>\n");
}

static void axis_labels(FILE *f, const char *xl, const char *yl, double x0, double x1, double y0, double y1) {
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"al\" text-anchor=\"middle\">", 0.5 * (x0 + x1), y1 + 32);
    rp_html(f, xl);
    fprintf(f, "</text>\n<text transform=\"translate(14 %.1f) rotate(-90)\" class=\"al\" text-anchor=\"middle\">", 0.5 * (y0 + y1));
    rp_html(f, yl);
    fprintf(f, "</text>\n");
}

/* The frame every x-y plot shares: the svg element, the plot area, both axes' ticks and labels. */
static void plot_frame(FILE *f, const char *id, const char *title, const axis *ax, const axis *ay, const char *xlabel,
                       const char *ylabel, double W, double H, double left, double right, double top, double bottom) {
    svg_open(f, id, title, W, H);
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" class=\"pa\"/>\n", left, top, right - left, bottom - top);
    draw_ticks(f, ax, 1, bottom, top);
    draw_ticks(f, ay, 0, left, right);
    axis_labels(f, xlabel, ylabel, left, right, top, bottom);
}

/* ---------------------------------------------------------------- lines */

/* One series as polylines (broken at non-finite values), thinned to min/max per pixel column. */
static void draw_series(FILE *f, const rp_series *s, const axis *ax, const axis *ay, int ci) {
    int open = 0;
    long bucket = -1;
    double bmin = 0, bmax = 0, bxmin = 0, bxmax = 0;
    int has = 0;
#define FLUSH()                                                                                       \
    do {                                                                                              \
        if (has) {                                                                                    \
            if (!open) { fprintf(f, "<polyline class=\"ln\" stroke=\"%s\" stroke-dasharray=\"%s\" points=\"", rp_color(ci), rp_dash(ci)); open = 1; } \
            double y1_ = bxmin <= bxmax ? bmin : bmax, y2_ = bxmin <= bxmax ? bmax : bmin;           \
            fprintf(f, "%.1f,%.1f ", tx(ax, 0.5 * (bxmin + bxmax)), tx(ay, y1_));                     \
            if (bmax != bmin) fprintf(f, "%.1f,%.1f ", tx(ax, 0.5 * (bxmin + bxmax)), tx(ay, y2_));   \
            has = 0;                                                                                  \
        }                                                                                             \
    } while (0)
    for (long i = 0; i < s->n; i++) {
        double x = s->x[i], y = s->y[i];
        if (!isfinite(x) || !isfinite(y) || (ax->log && !(x > 0)) || (ay->log && !(y > 0)) || x < ax->lo || x > ax->hi) {
            FLUSH();
            if (open) { fprintf(f, "\"/>\n"); open = 0; }
            continue;
        }
        double px = tx(ax, x);
        long b = (long)floor(px * 2.0); /* half-pixel columns */
        if (b != bucket) { FLUSH(); bucket = b; }
        if (!has) { bmin = bmax = y; bxmin = bxmax = x; has = 1; }
        else {
            if (y < bmin) { bmin = y; bxmin = x; }
            if (y > bmax) { bmax = y; bxmax = x; }
        }
    }
    FLUSH();
    if (open) fprintf(f, "\"/>\n");
#undef FLUSH
}

void rp_svg_lines(FILE *f, const rp_lines *p) {
    const double W = 980, legend_w = 210, left = 78, top = 30, right = W - legend_w - 10;
    double plot_h = 250, H = fmax(plot_h + top + 50, top + 16.0 * p->ns + 20);
    double bottom = top + plot_h;
    axis ax = { p->xmin, p->xmax, p->logx, left, right }, ay = { HUGE_VAL, -HUGE_VAL, p->logy, bottom, top };
    int autox = isnan(p->xmin) || isnan(p->xmax);
    if (autox) { ax.lo = HUGE_VAL; ax.hi = -HUGE_VAL; }
    for (int k = 0; k < p->ns; k++)
        for (long i = 0; i < p->s[k].n; i++) {
            double x = p->s[k].x[i], y = p->s[k].y[i];
            if (!isfinite(x) || !isfinite(y) || (p->logx && !(x > 0)) || (p->logy && !(y > 0))) continue;
            if (autox) { ax.lo = fmin(ax.lo, x); ax.hi = fmax(ax.hi, x); }
            else if (x < ax.lo || x > ax.hi) continue;
            ay.lo = fmin(ay.lo, y);
            ay.hi = fmax(ay.hi, y);
        }
    if (!p->logx && autox) { /* the data's range exactly: no padding on x */
        if (!(ax.hi > ax.lo)) settle(&ax, 8);
    } else if (p->logx && !(ax.hi > ax.lo && ax.lo > 0)) { ax.lo = 0.1; ax.hi = 10; }
    if (ay.log && ay.hi > ay.lo) { double r = pow(ay.hi / ay.lo, 0.05); ay.lo /= r; ay.hi *= r; } /* a twentieth either side */
    settle(&ay, 5);
    plot_frame(f, p->id, p->title, &ax, &ay, p->xlabel, p->ylabel, W, H, left, right, top, bottom);
    fprintf(f, "<g>\n");
    for (int k = 0; k < p->ns; k++) draw_series(f, &p->s[k], &ax, &ay, p->color ? p->color[k] : k);
    fprintf(f, "</g>\n");
    for (int k = 0; k < p->ns; k++) { /* the legend, right of the plot area */
        int ci = p->color ? p->color[k] : k;
        double y = top + 8 + 16.0 * k;
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-dasharray=\"%s\" class=\"lg\"/>"
                   "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\">", right + 16, y, right + 44, y, rp_color(ci), rp_dash(ci), right + 50, y + 4);
        rp_html(f, p->s[k].name);
        fprintf(f, "</text>\n");
    }
    fprintf(f, "</svg>\n");
}

/* ---------------------------------------------------------------- bars */

void rp_svg_bars(FILE *f, const rp_bars *b) {
    const double W = 980, left = 150, right = W - 130, top = 30, row = 18;
    int n = b->n;
    double H = top + row * n + 48;
    axis a = { 0.0, 0.0, 0, left, right };
    for (int i = 0; i < n; i++)
        if (isfinite(b->v[i])) { a.lo = fmin(a.lo, b->v[i]); a.hi = fmax(a.hi, b->v[i]); }
    settle(&a, 6);
    char xl[200];
    if (b->unit[0]) snprintf(xl, sizeof xl, "%s (%s)", b->title, b->unit);
    else snprintf(xl, sizeof xl, "%s", b->title);
    svg_open(f, b->id, xl, W, H);
    double bottom = top + row * n;
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" class=\"pa\"/>\n", left, top, right - left, bottom - top);
    /* the noise floor: a band of +- floor around the reference value (the best, else the first);
     * bars inside it are no different from it */
    if (isfinite(b->ref) && b->floor > 0) {
        double x0 = tx(&a, fmax(a.lo, b->ref - b->floor)), x1 = tx(&a, fmin(a.hi, b->ref + b->floor));
        fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" class=\"nf\"><title>noise floor: +-%g %s around %s</title></rect>\n",
                x0, top, fmax(x1 - x0, 1.0), bottom - top, b->floor, b->unit, b->ref_text ? b->ref_text : "");
    }
    draw_ticks(f, &a, 1, bottom, top);
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"al\" text-anchor=\"middle\">", 0.5 * (left + right), bottom + 32);
    rp_html(f, xl);
    if (b->floor > 0) fprintf(f, "; grey band: the noise floor, +-%g %s", b->floor, b->unit);
    fprintf(f, "</text>\n");
    double z = tx(&a, 0.0);
    for (int i = 0; i < n; i++) {
        double y = top + row * i;
        int best = b->best && b->best[i];
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\" text-anchor=\"end\">", left - 6, y + 13);
        rp_html(f, b->labels[i]);
        fprintf(f, "</text>\n");
        if (!isfinite(b->v[i])) {
            fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\">", z + 4, y + 13);
            rp_html(f, b->text && b->text[i] ? b->text[i] : "-");
            fprintf(f, "</text>\n");
            continue;
        }
        double p = tx(&a, b->v[i]), x0 = fmin(p, z), w = fabs(p - z);
        fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"%s><title>", x0, y + 3, w < 0.5 ? 0.5 : w,
                row - 6, rp_color(b->color ? b->color[i] : i), best ? " class=\"best\"" : "");
        rp_html(f, b->labels[i]);
        fprintf(f, ": %.6g %s</title></rect>\n", b->v[i], b->unit);
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" class=\"tk\">", fmax(p, z) + 4, y + 13);
        if (b->text && b->text[i]) rp_html(f, b->text[i]);
        else fprintf(f, "%.4g", b->v[i]);
        fprintf(f, "%s</text>\n", best ? " (best)" : "");
    }
    fprintf(f, "</svg>\n");
}

/* ---------------------------------------------------------------- scatter */

static void range_of(const double *v, long n, int lg, double *lo, double *hi) {
    for (long i = 0; i < n; i++)
        if (isfinite(v[i]) && (!lg || v[i] > 0)) { *lo = fmin(*lo, v[i]); *hi = fmax(*hi, v[i]); }
}

void rp_svg_scatter(FILE *f, const rp_scatter *p) {
    const double W = 980, H = 460, left = 90, right = W - 40, top = 30, bottom = H - 50;
    axis ax = { HUGE_VAL, -HUGE_VAL, p->logx, left, right }, ay = { HUGE_VAL, -HUGE_VAL, p->logy, bottom, top };
    range_of(p->bx, p->nb, p->logx, &ax.lo, &ax.hi);
    range_of(p->fx, p->nf, p->logx, &ax.lo, &ax.hi);
    range_of(p->by, p->nb, p->logy, &ay.lo, &ay.hi);
    range_of(p->fy, p->nf, p->logy, &ay.lo, &ay.hi);
    /* a log axis only over more than a decade (a shorter one reads better linear) */
    if (ax.log && !(ax.hi > 10 * ax.lo)) { ax.log = 0; ax.lo = HUGE_VAL; ax.hi = -HUGE_VAL; range_of(p->bx, p->nb, 0, &ax.lo, &ax.hi); range_of(p->fx, p->nf, 0, &ax.lo, &ax.hi); }
    if (ay.log && !(ay.hi > 10 * ay.lo)) { ay.log = 0; ay.lo = HUGE_VAL; ay.hi = -HUGE_VAL; range_of(p->by, p->nb, 0, &ay.lo, &ay.hi); range_of(p->fy, p->nf, 0, &ay.lo, &ay.hi); }
    /* log axes: the data's range and a tenth of it either side (in log terms), not whole decades */
    if (p->logx && ax.hi > ax.lo) { double r = pow(ax.hi / ax.lo, 0.1); ax.lo /= r; ax.hi *= r; }
    if (p->logy && ay.hi > ay.lo) { double r = pow(ay.hi / ay.lo, 0.1); ay.lo /= r; ay.hi *= r; }
    settle(&ax, 8);
    settle(&ay, 5);
    plot_frame(f, p->id, p->title, &ax, &ay, p->xlabel, p->ylabel, W, H, left, right, top, bottom);
#define INSIDE(x, y) (isfinite(x) && isfinite(y) && (!ax.log || (x) > 0) && (!ay.log || (y) > 0))
    fprintf(f, "<g class=\"bg\">\n");
    for (long i = 0; i < p->nb; i++)
        if (INSIDE(p->bx[i], p->by[i])) fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"1.6\"/>\n", tx(&ax, p->bx[i]), tx(&ay, p->by[i]));
    fprintf(f, "</g>\n<g class=\"fg\">\n");
    for (long i = 0; i < p->nf; i++) {
        if (!INSIDE(p->fx[i], p->fy[i])) continue;
        fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"%s\">", tx(&ax, p->fx[i]), tx(&ay, p->fy[i]), rp_color(0));
        if (p->flabel) { fprintf(f, "<title>"); rp_html(f, p->flabel[i]); fprintf(f, "</title>"); }
        fprintf(f, "</circle>\n");
    }
    fprintf(f, "</g>\n<g class=\"mk\">\n");
    for (long i = 0; i < p->nm; i++) {
        if (!INSIDE(p->mx[i], p->my[i])) continue;
        double x = tx(&ax, p->mx[i]), y = tx(&ay, p->my[i]);
        fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"6\" height=\"6\" fill=\"%s\"/><text x=\"%.1f\" y=\"%.1f\" class=\"tk\">", x - 3, y - 3,
                rp_color(1), x + 5, y - 4);
        rp_html(f, p->mlabel[i]);
        fprintf(f, "</text>\n");
    }
    fprintf(f, "</g>\n</svg>\n");
#undef INSIDE
}
