/* Driver inputs. Invariants: the handwheel angle is continuous in time for every input (ramps,
 * holds, linear tables); the fishhook follows NHTSA's road-edge-recovery procedure (steer to A at
 * the given rate, dwell, steer to -A, hold, return to zero) with A = amplitude_deg; the brake
 * demand is a step at start_s (the vehicle's air-brake lag smooths it). */
#include "scenario/driver.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/model_files.h"

/* "t, a" as two finite numbers: 0; not numbers at all: -1; numbers with junk or non-finite: 1. */
static int parse_pair(const char *s, double *t, double *a) {
    char *end;
    *t = strtod(s, &end);
    if (end == s) return -1;
    while (*end == ' ' || *end == '\t') end++;
    if (*end++ != ',') return 1;
    const char *q = end;
    *a = strtod(q, &end);
    if (end == q) return 1;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n') end++;
    return (*end == '\0' && isfinite(*t) && isfinite(*a)) ? 0 : 1;
}

static int read_csv(dr_driver *d, const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) { ih_set_error("%s: cannot open steering CSV: %s", path, strerror(errno)); return -1; }
    char buf[256];
    size_t cap = 0;
    int line = 0;
    while (fgets(buf, sizeof buf, f)) {
        line++;
        double t, a;
        int got = parse_pair(buf, &t, &a);
        if (got != 0) {
            if (line == 1 && got < 0) continue; /* a header */
            if (buf[strspn(buf, " \t\r\n")] == '\0' || buf[0] == '#') continue;
            ih_set_error("%s:%d: expected t_s,handwheel_deg as two finite numbers", path, line);
            fclose(f);
            return -1;
        }
        if (d->ncsv > 0 && !(t > d->csv_t[d->ncsv - 1])) {
            ih_set_error("%s:%d: time %g s is not after the previous row", path, line, t);
            fclose(f);
            return -1;
        }
        if (d->ncsv == cap) {
            cap = cap ? 2 * cap : 256;
            d->csv_t = realloc(d->csv_t, cap * sizeof(double));
            d->csv_deg = realloc(d->csv_deg, cap * sizeof(double));
            if (!d->csv_t || !d->csv_deg) { fclose(f); ih_set_error("out of memory"); return -1; }
        }
        d->csv_t[d->ncsv] = t;
        d->csv_deg[d->ncsv++] = a;
    }
    fclose(f);
    if (d->ncsv < 2) { ih_set_error("%s: a steering CSV needs at least two rows", path); return -1; }
    return 0;
}

int dr_init(dr_driver *d, const ih_scenario_def *s) {
    memset(d, 0, sizeof *d);
    d->steer = s->steer;
    d->brake = s->brake;
    d->speed = s->speed;
    d->amplitude_deg = s->steer.amplitude_deg;
    d->t_switch = -1.0;
    if (s->steer.kind == IH_STEER_CSV) return read_csv(d, s->steer.csv_path);
    return 0;
}

void dr_free(dr_driver *d) {
    free(d->csv_t);
    free(d->csv_deg);
    d->csv_t = d->csv_deg = NULL;
}

static double interp(const double *t, const double *y, size_t n, double x) {
    if (x <= t[0]) return y[0];
    if (x >= t[n - 1]) return y[n - 1];
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t m = (lo + hi) / 2;
        if (t[m] <= x) lo = m;
        else hi = m;
    }
    return y[lo] + (y[hi] - y[lo]) * (x - t[lo]) / (t[hi] - t[lo]);
}

/* Ramp from a at t0 towards b at the given rate. */
static double ramp(double a, double b, double t0, double rate, double t) {
    double dt = t - t0, span = fabs(b - a) / rate;
    if (dt <= 0) return a;
    if (dt >= span) return b;
    return a + (b > a ? 1 : -1) * rate * dt;
}

/* Fishhook times: t1 end of the first ramp, t_sw countersteer start, t2 at -A, t3 end of hold. */
static void fishhook_times(const dr_driver *d, double *t1, double *tsw, double *t2, double *t3) {
    double A = d->amplitude_deg, rate = d->steer.rate_dps;
    *t1 = d->steer.start_s + A / rate;
    *tsw = d->steer.dwell_fixed ? *t1 + d->steer.dwell_s : d->t_switch;
    *t2 = *tsw >= 0 ? *tsw + 2 * A / rate : HUGE_VAL;
    *t3 = *t2 + d->steer.hold_s;
}

static double fishhook(const dr_driver *d, double t) {
    double A = d->amplitude_deg, rate = d->steer.rate_dps, t1, tsw, t2, t3;
    fishhook_times(d, &t1, &tsw, &t2, &t3);
    if (tsw < 0 || t < tsw) return ramp(0, A, d->steer.start_s, rate, t);
    if (t < t3) return ramp(A, -A, tsw, rate, t);
    return ramp(-A, 0, t3, rate, t);
}

double dr_handwheel_deg(const dr_driver *d, double t) {
    const ih_steer_def *s = &d->steer;
    double sign = s->right_first ? -1.0 : 1.0;
    switch (s->kind) {
    case IH_STEER_NONE: return 0.0;
    case IH_STEER_TABLE: return interp(s->table_t, s->table_deg, (size_t)s->ntable, t);
    case IH_STEER_CSV: return interp(d->csv_t, d->csv_deg, d->ncsv, t);
    case IH_STEER_SIS: return t > s->start_s ? sign * s->rate_dps * (t - s->start_s) : 0.0;
    case IH_STEER_STEP: return sign * ramp(0, s->amplitude_deg, s->start_s, s->rate_dps, t);
    case IH_STEER_FISHHOOK: return sign * fishhook(d, t);
    }
    return 0.0;
}

int dr_braking(const dr_driver *d, double t) { return d->brake.kind != IH_BRAKE_NONE && t >= d->brake.start_s; }

int dr_waiting_for_roll_rate(const dr_driver *d, double t) {
    if (d->steer.kind != IH_STEER_FISHHOOK || d->steer.dwell_fixed || d->t_switch >= 0) return 0;
    return t > d->steer.start_s + d->amplitude_deg / d->steer.rate_dps;
}

int dr_breaks(const dr_driver *d, double T, double *out, int max) {
    double c[DR_MAX_BREAKS];
    int n = 0;
    const ih_steer_def *s = &d->steer;
    if (s->kind == IH_STEER_TABLE)
        for (int i = 0; i < s->ntable && n < DR_MAX_BREAKS - 8; i++) c[n++] = s->table_t[i];
    if (s->kind == IH_STEER_SIS || s->kind == IH_STEER_STEP || s->kind == IH_STEER_FISHHOOK) c[n++] = s->start_s;
    if (s->kind == IH_STEER_STEP) c[n++] = s->start_s + s->amplitude_deg / s->rate_dps;
    if (s->kind == IH_STEER_FISHHOOK) {
        double t1, tsw, t2, t3;
        fishhook_times(d, &t1, &tsw, &t2, &t3);
        c[n++] = t1;
        if (tsw >= 0) { c[n++] = tsw; c[n++] = t2; c[n++] = t3; c[n++] = t3 + d->amplitude_deg / s->rate_dps; }
    }
    if (d->brake.kind != IH_BRAKE_NONE) c[n++] = d->brake.start_s;
    int k = 0;
    for (int i = 0; i < n && k < max; i++)
        if (c[i] > 0 && c[i] < T) out[k++] = c[i];
    return k;
}
