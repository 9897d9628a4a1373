/* Where a linearisation stops describing its vehicle (ihsim_analysis.h, ih_linear_validity): the
 * trim resting on a stop, and with road RMS values a 3-sigma stroke that reaches a stop or a
 * 3-sigma dynamic tyre load above the static one (the wheel lifts; a Gaussian response exceeds
 * 3 sigma 0.27 % of the time). Invariants: one line per wheel station at most, the first that
 * applies, in station order; nothing is printed; the text is the caller's (ih_free). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "ihsim/ihsim_analysis.h"

static int output_index(const ih_linear *L, const char *name) {
    for (int i = 0; i < L->ny; i++)
        if (!strcmp(L->output_names[i], name)) return i;
    return -1;
}

/* L's operating-point value of output "PREFIX_STATION_UNIT", NAN when L has no such output. */
static double trim_value(const ih_linear *L, const char *prefix, const char *station, const char *unit) {
    char name[48];
    snprintf(name, sizeof name, "%s_%s_%s", prefix, station, unit);
    int i = output_index(L, name);
    return i >= 0 ? L->y0[i] : NAN;
}

/* Station c's warning into msg (len bytes; "" none). */
static void station_warning(const ih_linear *L, const ih_strut_def *t, const char *sn, double travel, double fz, char *msg,
                            size_t len) {
    double d0 = trim_value(L, "defl", sn, "m"), fz0 = trim_value(L, "fz", sn, "N");
    msg[0] = '\0';
    if (d0 >= t->bump_m || -d0 >= t->rebound_m)
        snprintf(msg, len, "the trim rests on strut %s's %s stop (deflection %.4f m): the linear model holds its stiffness", sn,
                 d0 > 0 ? "bump" : "rebound", d0);
    else if (isfinite(travel) && (d0 + 3 * travel > t->bump_m || d0 - 3 * travel < -t->rebound_m))
        snprintf(msg, len, "strut %s: 3 x travel RMS (%.1f mm) from the trim (%.1f mm) reaches a stop (+%.0f / -%.0f mm), "
                 "which the linear model does not see", sn, 3e3 * travel, 1e3 * d0, 1e3 * t->bump_m, 1e3 * t->rebound_m);
    else if (isfinite(fz) && isfinite(fz0) && 3 * fz > fz0)
        snprintf(msg, len, "tyre %s: 3 x dynamic load RMS (%.0f N) exceeds the static load (%.0f N): the wheel lifts, "
                 "which the linear model does not see", sn, 3 * fz, fz0);
}

ih_status ih_linear_validity(const ih_linear *L, const ih_model *m, const double *travel_rms_m, const double *fz_rms_N,
                             char **text) {
    if (!L || !m || !text) { ih_set_error("ih_linear_validity: %s is NULL", !L ? "L" : !m ? "m" : "text"); return IH_ERR_INPUT; }
    const ih_suspension_def *s = ih_model_suspension(m);
    int naxle = ih_model_vehicle(m)->naxle;
    for (int c = 0; c < s->nstrut; c++) /* an r.m.s. is >= 0; NAN means "not given" for that station */
        if ((travel_rms_m && travel_rms_m[c] < 0) || (fz_rms_N && fz_rms_N[c] < 0)) {
            ih_set_error("ih_linear_validity: %s[%d] (station %s) = %g (valid: an r.m.s. >= 0, or NAN)",
                         travel_rms_m && travel_rms_m[c] < 0 ? "travel_rms_m" : "fz_rms_N", c, ih_station_name(naxle, c),
                         travel_rms_m && travel_rms_m[c] < 0 ? travel_rms_m[c] : fz_rms_N[c]);
            return IH_ERR_INPUT;
        }
    size_t cap = 1, n = 0;
    char *out = calloc(1, 1), msg[400];
    for (int c = 0; out && c < s->nstrut; c++) {
        station_warning(L, &s->strut[c], ih_station_name(naxle, c), travel_rms_m ? travel_rms_m[c] : NAN,
                        fz_rms_N ? fz_rms_N[c] : NAN, msg, sizeof msg);
        size_t k = strlen(msg);
        if (!k) continue;
        char *grown = realloc(out, cap + k + 1);
        if (!grown) { free(out); out = NULL; break; }
        out = grown, cap += k + 1;
        memcpy(out + n, msg, k), n += k;
        out[n++] = '\n', out[n] = '\0';
    }
    if (!out) { ih_set_error("ih_linear_validity: out of memory"); return IH_ERR_IO; }
    *text = out;
    return IH_OK;
}
