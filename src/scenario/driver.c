/* Driver inputs. Invariants: the handwheel angle is continuous in time for every input (ramps,
 * holds, linear tables); the fishhook follows NHTSA's road-edge-recovery procedure (steer to A at
 * the given rate, dwell, steer to -A, hold, return to zero) with A = amplitude_deg; the brake
 * demand is a step at start_s (the vehicle's air-brake lag smooths it). */
#include "scenario/driver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "core/csv.h"

/* A steering input: rows t_s,handwheel_deg (core_csv), times increasing, angles within 3600 deg. */
static int read_csv(dr_driver *d, const char *path) {
    core_csv c;
    char err[1024];
    if (core_csv_read(path, "steering CSV", 2, 2, 0, &c, err, sizeof err) != 0) { ih_set_error("%s", err); return -1; }
    int rc = 0;
    if (c.nrow < 2) { ih_set_error("%s: a steering CSV needs at least two rows", path); rc = -1; }
    if (rc == 0 && (!(d->csv_t = malloc(c.nrow * sizeof(double))) || !(d->csv_deg = malloc(c.nrow * sizeof(double))))) {
        ih_set_error("%s: out of memory", path);
        rc = -1;
    }
    for (size_t i = 0; rc == 0 && i < c.nrow; i++) {
        double t = c.v[2 * i], a = c.v[2 * i + 1];
        if (i > 0 && !(t > d->csv_t[i - 1])) {
            ih_set_error("%s:%d: time %g s is not after the previous row's %g s", path, c.line[i], t, d->csv_t[i - 1]);
            rc = -1;
        } else if (fabs(a) > 3600.0) {
            ih_set_error("%s:%d: handwheel angle %g deg out of range (valid: -3600..3600 deg)", path, c.line[i], a);
            rc = -1;
        } else {
            d->csv_t[i] = t;
            d->csv_deg[i] = a;
            d->ncsv = i + 1;
        }
    }
    core_csv_free(&c);
    return rc;
}

int dr_init(dr_driver *d, const def_scenario *s) {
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
    const def_steer *s = &d->steer;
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
    const def_steer *s = &d->steer;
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
