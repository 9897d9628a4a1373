/* Road profiles.
 * Invariants: heights are continuous in s for every shape (a ramp_step is a linear ramp, then
 * level); the CSV distances are strictly increasing; outside the CSV range the end heights hold;
 * a splined profile passes through every sample with continuous slope and curvature. */
#include "road/road.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"

static double bump_height(const ih_bump_def *b, double s, double *slope) {
    double x = s - b->start_m, L = b->length_m, h = b->height_m;
    *slope = 0.0;
    if (x <= 0.0) return 0.0;
    switch (b->shape) {
    case IH_BUMP_HALF_SINE:
        if (x >= L) return 0.0;
        *slope = h * M_PI / L * cos(M_PI * x / L);
        return h * sin(M_PI * x / L);
    case IH_BUMP_HAVERSINE:
        if (x >= L) return 0.0;
        *slope = h * M_PI / L * sin(2.0 * M_PI * x / L);
        return 0.5 * h * (1.0 - cos(2.0 * M_PI * x / L));
    case IH_BUMP_RAMP_STEP:
        if (x >= L) return h;
        *slope = h / L;
        return h * x / L;
    case IH_BUMP_TRAPEZOID: {
        double r = b->ramp_m;
        if (x >= L) return 0.0;
        if (x < r) { *slope = h / r; return h * x / r; }
        if (x > L - r) { *slope = -h / r; return h * (L - x) / r; }
        return h;
    }
    }
    return 0.0;
}

/* Index lo of the sample interval [s[lo], s[lo+1]] holding s (s strictly inside the range):
 * directly for evenly spaced samples (random profiles, most measured ones), else by bisection. */
static size_t interval(const rd_road *r, double s) {
    if (isnan(s)) return 0; /* no interval; the caller's result is NaN anyway */
    if (r->ds > 0.0) {
        size_t i = (size_t)((s - r->s[0]) / r->ds);
        if (i > r->n - 2) i = r->n - 2;
        while (i > 0 && r->s[i] > s) i--;          /* rounding of the division */
        while (i + 2 < r->n && r->s[i + 1] <= s) i++;
        return i;
    }
    size_t lo = 0, hi = r->n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (r->s[mid] <= s) lo = mid;
        else hi = mid;
    }
    return lo;
}

static double csv_height(const rd_road *r, int track, double s, double *slope) {
    *slope = 0.0;
    if (!r->n) return 0.0;
    if (s <= r->s[0]) return r->scale * r->z[track][0];
    if (s >= r->s[r->n - 1]) return r->scale * r->z[track][r->n - 1];
    size_t lo = interval(r, s), hi = lo + 1;
    double h = r->s[hi] - r->s[lo], zl = r->z[track][lo], zh = r->z[track][hi];
    double b = (s - r->s[lo]) / h, a = 1.0 - b;
    if (!r->m[track]) {
        *slope = r->scale * (zh - zl) / h;
        return r->scale * (a * zl + b * zh);
    }
    /* cubic spline on the interval (Press et al., Numerical Recipes, 2nd ed., Eq. 3.3.3 and 3.3.5) */
    double ml = r->m[track][lo], mh = r->m[track][hi];
    *slope = r->scale * ((zh - zl) / h - (3.0 * a * a - 1.0) / 6.0 * h * ml + (3.0 * b * b - 1.0) / 6.0 * h * mh);
    return r->scale * (a * zl + b * zh + ((a * a * a - a) * ml + (b * b * b - b) * mh) * h * h / 6.0);
}

/* Natural cubic spline through the samples: the second derivatives m solve the tridiagonal system
 * of slope continuity (Numerical Recipes Eq. 3.3.7) with m = 0 at both ends. */
static int spline_fit(rd_road *r) {
    size_t n = r->n;
    double *c = malloc(n * sizeof *c); /* the eliminated super-diagonal */
    if (!c) return -1;
    for (int t = 0; t < 2; t++) {
        double *m = r->m[t] = malloc(n * sizeof *m);
        if (!m) { free(c); return -1; }
        const double *s = r->s, *z = r->z[t];
        m[0] = c[0] = 0.0;
        for (size_t i = 1; i + 1 < n; i++) { /* forward elimination (Thomas algorithm) */
            double hl = s[i] - s[i - 1], hr = s[i + 1] - s[i];
            double rhs = 6.0 * ((z[i + 1] - z[i]) / hr - (z[i] - z[i - 1]) / hl);
            double den = 2.0 * (hl + hr) - hl * c[i - 1];
            c[i] = hr / den;
            m[i] = (rhs - hl * m[i - 1]) / den;
        }
        m[n - 1] = 0.0;
        for (size_t i = n - 2; i > 0; i--) m[i] -= c[i] * m[i + 1];
    }
    free(c);
    return 0;
}

double rd_height(const rd_road *r, int track, double s, double *slope) {
    double z = csv_height(r, track, s, slope);
    int mask = track == RD_LEFT ? IH_TRACK_LEFT : IH_TRACK_RIGHT;
    for (int i = 0; i < r->nbump; i++) {
        if (!(r->bump[i].track & mask)) continue;
        double ds;
        z += bump_height(&r->bump[i], s, &ds);
        *slope += ds;
    }
    return z;
}

int rd_breaks(const rd_road *r, double *out, int max) {
    int n = 0;
    for (int i = 0; i < r->nbump && n + 4 <= max; i++) {
        const ih_bump_def *b = &r->bump[i];
        out[n++] = b->start_m;
        out[n++] = b->start_m + b->length_m;
        if (b->shape == IH_BUMP_TRAPEZOID) {
            out[n++] = b->start_m + b->ramp_m;
            out[n++] = b->start_m + b->length_m - b->ramp_m;
        }
    }
    return n;
}

/* A measured profile: rows distance_m,left_m,right_m (core_csv), distances increasing. */
static int read_csv(rd_road *r, const char *path, char *err, size_t errlen) {
    core_csv c;
    if (core_csv_read(path, "road profile", 3, 3, 0, &c, err, errlen) != 0) return -1;
    int rc = 0;
    if (c.nrow < 2) { snprintf(err, errlen, "%s: a road profile needs at least two rows", path); rc = -1; }
    if (rc == 0 && (!(r->s = malloc(c.nrow * sizeof(double))) || !(r->z[0] = malloc(c.nrow * sizeof(double))) ||
                    !(r->z[1] = malloc(c.nrow * sizeof(double))))) {
        snprintf(err, errlen, "%s: out of memory", path);
        rc = -1;
    }
    for (size_t i = 0; rc == 0 && i < c.nrow; i++) {
        const double *v = c.v + 3 * i;
        if (i > 0 && !(v[0] > r->s[i - 1])) {
            snprintf(err, errlen, "%s:%d: distance %g m is not greater than the previous %g m", path, c.line[i], v[0],
                     r->s[i - 1]);
            rc = -1;
        } else if (fabs(v[1]) > 10 || fabs(v[2]) > 10) {
            snprintf(err, errlen, "%s:%d: heights must be within +-10 m (valid: -10..10 m)", path, c.line[i]);
            rc = -1;
        } else {
            r->s[i] = v[0];
            r->z[0][i] = v[1];
            r->z[1][i] = v[2];
            r->n = i + 1;
        }
    }
    core_csv_free(&c);
    return rc;
}

/* ISO 8608 displacement PSD at the reference n0 = 0.1 cycles/m (geometric mean of the class), m^3. */
static double iso8608_gd0(int cls) { return 16e-6 * pow(4.0, cls - 1); }

static unsigned long long xorshift(unsigned long long *st) {
    *st ^= *st << 13;
    *st ^= *st >> 7;
    *st ^= *st << 17;
    return *st;
}

/* A random profile of ISO 8608 class cls as a sum of cosines (Cebon, Handbook of Vehicle-Road
 * Interaction, ch. 2): components at log-spaced spatial frequencies n_k over 0.011..2.83 cycles/m
 * with amplitude sqrt(2 Gd(n_k) dn_k), Gd(n) = Gd(n0) (n/n0)^-2, random phases; sampled every
 * 0.05 m and then read like a measured CSV profile, splined by default (the sum is smooth; the
 * spline's error on the shortest wave, 7 samples long, is about 0.3 % of its amplitude). */
/* Flat road before distance 0 and after the last sample, raised-cosine fades of length T between
 * (C1: the road and its slope are continuous). */
static void taper(rd_road *r, size_t n, double T) {
    double end = r->s[n - 1];
    for (size_t i = 0; i < n; i++) {
        double s = r->s[i], w = 1.0;
        if (s <= 0.0 || s >= end) w = 0.0;
        else if (s < T) w = 0.5 * (1.0 - cos(M_PI * s / T));
        else if (s > end - T) w = 0.5 * (1.0 - cos(M_PI * (end - s) / T));
        r->z[0][i] *= w;
        r->z[1][i] *= w;
    }
}

static int random_profile(rd_road *r, const def_road *def, char *err, size_t errlen) {
    enum { NK = 300 };
    const double n_lo = 0.011, n_hi = 2.83, n0 = 0.1, ds = 0.05; /* 7 samples on the shortest wave */
    double nk[NK], ak[NK], ph[2][NK], gd0 = iso8608_gd0(def->random_class);
    double step = log(n_hi / n_lo) / NK;
    unsigned long long st = 0x9E3779B97F4A7C15ULL ^ (unsigned long long)(def->random_seed + 1);
    for (int k = 0; k < NK; k++) {
        nk[k] = n_lo * exp((k + 0.5) * step);
        double dn = nk[k] * step; /* d(ln n) = dn / n */
        ak[k] = sqrt(2.0 * gd0 * pow(nk[k] / n0, -2.0) * dn);
        for (int t = 0; t < 2; t++) ph[t][k] = 2.0 * M_PI * (double)(xorshift(&st) >> 11) / 9007199254740992.0;
    }
    if (def->random_same_tracks)
        for (int k = 0; k < NK; k++) ph[1][k] = ph[0][k];
    /* samples from 10 m before distance 0 (flat: the trim's level ground) to random_length_m, so the
     * profile covers the length asked for (it used to end 10 m short of it) */
    size_t n = (size_t)lround((def->random_length_m + 10.0) / ds) + 1, cap = n;
    r->s = malloc(cap * sizeof *r->s);
    r->z[0] = malloc(cap * sizeof *r->z[0]);
    r->z[1] = malloc(cap * sizeof *r->z[1]);
    if (!r->s || !r->z[0] || !r->z[1]) { snprintf(err, errlen, "random road: out of memory"); return -1; }
    for (size_t i = 0; i < n; i++) {
        r->s[i] = -10.0 + (double)i * ds;
        r->z[0][i] = r->z[1][i] = 0.0;
    }
    /* each cosine by the angle-addition recurrence along the evenly spaced samples, restarted from
     * cos/sin every 256 samples so rounding cannot accumulate (error below 1e-13 of the amplitude);
     * four components per pass (independent recurrences), added to z in the order of k */
    enum { B = 4 };
    _Static_assert(NK % B == 0, "whole blocks of components");
    for (int t = 0; t < 2; t++)
        for (int k0 = 0; k0 < NK; k0 += B) {
            double w[B], cd[B], sd[B], c[B] = { 0 }, sn[B] = { 0 };
            for (int j = 0; j < B; j++) {
                w[j] = 2.0 * M_PI * nk[k0 + j];
                cd[j] = cos(w[j] * ds);
                sd[j] = sin(w[j] * ds);
            }
            double *z = r->z[t];
            for (size_t i = 0; i < n; i++) {
                if (i % 256 == 0)
                    for (int j = 0; j < B; j++) {
                        double arg = w[j] * r->s[i] + ph[t][k0 + j];
                        c[j] = cos(arg);
                        sn[j] = sin(arg);
                    }
                double zi = z[i];
                for (int j = 0; j < B; j++) zi += ak[k0 + j] * c[j];
                z[i] = zi;
                for (int j = 0; j < B; j++) {
                    double c1 = c[j] * cd[j] - sn[j] * sd[j];
                    sn[j] = sn[j] * cd[j] + c[j] * sd[j];
                    c[j] = c1;
                }
            }
        }
    if (def->random_taper_m > 0.0) taper(r, n, def->random_taper_m);
    r->n = n;
    return 0;
}

int rd_road_init(rd_road *r, const def_road *def, char *err, size_t errlen) {
    memset(r, 0, sizeof *r);
    memcpy(r->bump, def->bump, sizeof r->bump);
    r->nbump = def->nbump;
    r->scale = def->csv_scale;
    int rc = 0;
    if (def->csv_path[0]) rc = read_csv(r, def->csv_path, err, errlen);
    else if (def->random_class > 0) rc = random_profile(r, def, err, errlen);
    if (rc == 0 && r->n > 1) { /* evenly spaced samples: a direct interval lookup */
        double ds = (r->s[r->n - 1] - r->s[0]) / (double)(r->n - 1);
        r->ds = ds;
        for (size_t i = 1; i < r->n && r->ds > 0.0; i++)
            if (fabs(r->s[i] - r->s[0] - (double)i * ds) > 1e-9 * ds) r->ds = 0.0;
    }
    int spline = def->interpolation == IH_INTERP_SPLINE || (def->interpolation == IH_INTERP_AUTO && def->random_class > 0);
    if (rc == 0 && r->n > 2 && spline && spline_fit(r) != 0) {
        snprintf(err, errlen, "road profile: out of memory");
        rc = -1;
    }
    if (rc != 0) rd_road_free(r);
    return rc;
}

void rd_road_free(rd_road *r) {
    free(r->s);
    free(r->z[0]);
    free(r->z[1]);
    free(r->m[0]);
    free(r->m[1]);
    r->s = r->z[0] = r->z[1] = r->m[0] = r->m[1] = NULL;
    r->n = 0;
}
