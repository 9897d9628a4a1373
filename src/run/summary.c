/* summary.json through jansson. Invariants: the document is valid JSON whatever the run produced
 * (a non-finite number is null, text is escaped and invalid UTF-8 replaced); keys keep the order
 * they are added in, and the numbers their printed precision, so the same run gives the same
 * bytes; wall-clock figures sit under "timing" only; every top-level number and yes/no is a row of
 * the metric table (run/metrics.c), written from R->sum through it, so summary.json and
 * ih_result_get cannot disagree. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "run/metrics.h"
#include "run/run_internal.h"

#define RAD2DEG (180.0 / M_PI)

/* A number as JSON, or null when it is not finite; 9 significant digits as printed before
 * (io_fmt_num's text is printf's %.9g, but for -0, which is kept as it is). */
static json_t *num(double v) {
    if (!isfinite(v)) return json_null();
    if (v == 0.0) return json_real(v);
    char buf[48];
    buf[io_fmt_num(v, buf)] = '\0';
    return json_real(strtod(buf, NULL));
}

/* Text as JSON: bytes that are not UTF-8 become U+FFFD (file names and messages come from input). */
static json_t *text(const char *s) {
    json_t *j = json_string(s);
    if (j) return j;
    char buf[2048];
    size_t n = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p && n + 4 < sizeof buf; p++)
        if (*p < 0x80) buf[n++] = (char)*p;
        else { memcpy(buf + n, "\xEF\xBF\xBD", 3); n += 3; } /* U+FFFD for every byte above ASCII */
    buf[n] = '\0';
    return json_string(buf);
}

static void put(json_t *o, const char *key, json_t *v) { json_object_set_new(o, key, v ? v : json_null()); }

/* A metric's value as summary.json writes it: numbers (null when not finite), integers, yes/no. */
static json_t *metric_json(const run_metric *r, const ih_summary *m) {
    double v = run_metric_value(r, m);
    switch (r->type) {
    case RM_INT:
    case RM_LONG: return json_integer((json_int_t)v);
    case RM_FLAG: return json_boolean(v != 0);
    case RM_FLAG_REAL: return isnan(v) ? json_null() : json_boolean(v != 0);
    default: return num(v);
    }
}

/* The metrics of group g, in the table's order (handling-only ones in handling runs only). */
static void put_metrics(json_t *o, const run_ctx *R, rm_group g) {
    int n;
    const run_metric *t = run_metrics(&n);
    for (int i = 0; i < n; i++)
        if (t[i].group == g && (!t[i].pub.handling_only || R->S.handling)) put(o, t[i].pub.name, metric_json(&t[i], &R->sum));
}

static json_t *events_json(const sim *S) {
    static const char *const kind[] = { "bump_stop", "rebound_stop", "tyre" };
    json_t *a = json_array();
    for (int i = 0; i < S->nevents; i++) {
        const sim_event *e = &S->events[i];
        const char *what = e->kind == EV_TYRE ? (e->on ? "lift_off" : "touch_down") : (e->on ? "contact" : "release");
        json_t *o = json_object();
        char t[32];
        snprintf(t, sizeof t, "%.6f", e->t);
        put(o, "t_s", json_real(strtod(t, NULL)));
        put(o, "corner", json_string(ih_station_name(S->vm.na, e->corner)));
        put(o, "kind", json_string(kind[e->kind]));
        put(o, "what", json_string(what));
        json_array_append_new(a, o);
    }
    return a;
}

static json_t *trim_json(const run_ctx *R) {
    const sim *S = &R->S;
    const double *y = R->y0;
    json_t *o = json_object();
    put(o, "z_m", num(y[VH_Z]));
    put(o, "roll_deg", num(y[VH_PHI] * RAD2DEG));
    put(o, "pitch_deg", num(y[VH_THETA] * RAD2DEG));
    double defl[IH_MAX_STATION], dd, p[FL_MAX_NODES];
    char key[160];
    for (int c = 0; c < S->vm.ns; c++) {
        vh_corner_kinematics(&S->vm, y + S->L.pos, y + S->L.vel, c, &defl[c], &dd);
        snprintf(key, sizeof key, "defl_%s_m", ih_station_name(S->vm.na, c));
        put(o, key, num(defl[c]));
    }
    fl_pressures(&S->net, y + S->L.p, defl, p, NULL);
    for (int i = 0; i < S->net.nnode; i++) {
        snprintf(key, sizeof key, "p_%s_Pa", S->net.node[i].name);
        put(o, key, num(p[i]));
    }
    return o;
}

/* "a=1;b=x" as an object. */
static json_t *tags_json(const char *tags) {
    json_t *o = json_object();
    char *buf = strdup(tags ? tags : ""), *save = NULL; /* whole, however long */
    for (char *kv = buf ? strtok_r(buf, ";", &save) : NULL; kv; kv = strtok_r(NULL, ";", &save)) {
        char *eq = strchr(kv, '=');
        if (!eq) continue;
        *eq = '\0';
        put(o, kv, text(eq + 1));
    }
    free(buf);
    return o;
}

static void handling_json(json_t *o, const run_ctx *R) {
    const sim *S = &R->S;
    put(o, "model", json_string("handling"));
    put_metrics(o, R, RM_HANDLING);
    json_t *notes = json_array();
    for (int a = 0; a < 2; a++)
        if (S->hd.tyre[a].note[0] && (a == 0 || strcmp(S->hd.tyre[0].note, S->hd.tyre[1].note)))
            json_array_append_new(notes, json_string(S->hd.tyre[a].note));
    put(o, "tyre_notes", notes);
    put_metrics(o, R, RM_ROLLOVER);
}

/* The translational axes' r.m.s., crest factor, MTVV and VDV (NaN without the axes). */
static void seat_translations(run_ctx *R, const double *rms, int on) {
    ih_summary *m = &R->sum;
    double *ax[3][4] = { { &m->seat_ax_wd_rms_mps2, &m->seat_ax_crest, &m->seat_ax_mtvv_mps2, &m->seat_ax_vdv_mps1p75 },
                         { &m->seat_ay_wd_rms_mps2, &m->seat_ay_crest, &m->seat_ay_mtvv_mps2, &m->seat_ay_vdv_mps1p75 },
                         { &m->seat_az_wk_rms_mps2, &m->seat_az_crest, &m->seat_az_mtvv_mps2, &m->seat_az_vdv_mps1p75 } };
    for (int i = 0; i < 3; i++) {
        *ax[i][0] = rms[i];
        *ax[i][1] = on ? iso_axis_crest(&R->seat[i]) : NAN;
        *ax[i][2] = on ? iso_axis_mtvv(&R->seat[i]) : NAN;
        *ax[i][3] = on ? iso_axis_vdv(&R->seat[i]) : NAN;
    }
}

/* ISO 2631-1 at the [comfort] point, weighted on the comfort grid (seat_weighting_step_s: the
 * output step in whole parts of at most 0.5 ms, so the figures exist and keep the weightings' gain
 * up to 80 Hz whatever the output step; null only without the axes). Totals, clause 6.5 Eq. for
 * a_v = (sum k_i^2 a_wi^2)^(1/2): health, 7.2.3 (seated, kx = ky = 1.4, kz = 1, translations only);
 * comfort, 8.2.3 (seat surface kx = ky = kz = 1, krx = 0.63, kry = 0.40, krz = 0.20 m/rad on the
 * We-weighted rotations). Crest factors above 9 (6.2.1) mean the basic r.m.s. method may underrate
 * the shocks: MTVV and VDV are the ones to read. */
static void seat_fill(run_ctx *R) {
    ih_summary *m = &R->sum;
    const sim *S = &R->S;
    int on = R->seat_on && R->comfort_n > 0;
    m->seat_x_m = S->scn.seat_x_m;
    m->seat_y_m = S->scn.seat_y_m;
    m->seat_z_m = S->scn.seat_z_m;
    m->seat_weighting_step_s = on ? R->comfort_dt : NAN;
    double rms[6], crest_max = 0;
    for (int i = 0; i < 6; i++) rms[i] = on ? iso_axis_rms(&R->seat[i]) : NAN;
    if (!S->handling) rms[5] = 0.0; /* the ride model has no yaw */
    seat_translations(R, rms, on);
    m->seat_roll_we_rms_radps2 = rms[3];
    m->seat_pitch_we_rms_radps2 = rms[4];
    m->seat_yaw_we_rms_radps2 = rms[5];
    static const double k_health[3] = { 1.4, 1.4, 1.0 }, k_comfort[6] = { 1.0, 1.0, 1.0, 0.63, 0.40, 0.20 };
    int over9 = on && iso_crest_over_9(R->seat, 6, &crest_max);
    m->seat_av_health_mps2 = on ? iso_total(k_health, rms, 3) : NAN;
    m->seat_av_comfort_mps2 = on ? iso_total(k_comfort, rms, 6) : NAN;
    m->seat_crest_max = on ? crest_max : NAN;
    m->seat_crest_over_9 = on ? over9 : NAN;
}

void run_fill_summary(run_ctx *R) {
    ih_summary *m = &R->sum;
    const sim *S = &R->S;
    m->dof_fluid = S->net.ngroup;
    m->nodes = S->net.nnode;
    m->states = S->L.n;
    m->cavitation = S->diag.cavitation != 0;
    m->rows = R->nrows;
    m->pipe_reynolds_max = S->diag.pipe_re_max;
    m->pipe_inertia_ratio_max = R->pipe_inertia_ratio_max;
    m->pipe_inertia_force_ratio_max = R->pipe_inertia_force_ratio_max;
    m->fishhook_sis_delta_sw_0p3g_deg = R->sis_delta_deg;
    seat_fill(R);
}

static json_t *timing_json(const run_ctx *R) {
    static const char *const phase[4] = { "load", "trim", "integrate", "write" };
    const ih_summary *m = &R->sum;
    json_t *o = json_object(), *ph = json_object();
    for (int i = 0; i < 4; i++) put(ph, phase[i], num(R->phase_s[i]));
    put(o, "phase_wall_s", ph);
    put(o, "output_s", num(m->output_s));
    put(o, "wall_s", num(m->wall_s));
    put(o, "realtime_factor", num(m->realtime_factor));
    put(o, "realtime_factor_total", num(m->realtime_factor_total));
    if (!isnan(R->sis_s)) put(o, "sis_pre_run_s", num(R->sis_s)); /* fishhook: 0 when taken from the cache */
    return o;
}

/* The summary as a JSON object (also what run.c hands back for the API's summary). */
static json_t *summary_json(const run_ctx *R, const char *status) {
    const sim *S = &R->S;
    json_t *o = json_object();
    char fp[20];
    snprintf(fp, sizeof fp, "%016llx", R->fingerprint);
    put(o, "status", json_string(status));
    put(o, "end_reason", json_string(R->sum.end_reason[0] ? R->sum.end_reason : "duration"));
    put(o, "message", text(R->fail_msg));
    put(o, "ihsim_version", json_string(IH_VERSION));
    put(o, "inputs_fingerprint", json_string(fp));
    put(o, "scenario", text(S->scn.name));
    put(o, "vehicle", text(S->veh.name));
    put(o, "suspension", text(S->susp.name));
    put(o, "tags", tags_json(R->opt ? R->opt->tags : NULL));
    put_metrics(o, R, RM_RIDE);
    put_metrics(o, R, RM_SEAT);
    if (S->handling) handling_json(o, R);
    put_metrics(o, R, RM_EVENTS);
    put(o, "events", events_json(S));
    put(o, "trim", trim_json(R));
    put_metrics(o, R, RM_SOLVER);
    json_t *w = json_array();
    for (int i = 0; i < R->nwarn; i++) json_array_append_new(w, text(R->warn[i]));
    put(o, "warnings", w);
    put(o, "timing", timing_json(R));
    return o;
}

int run_write_summary(run_ctx *R, const char *status) {
    json_t *o = summary_json(R, status);
    if (!o) { ih_set_error("summary: out of memory"); return -1; }
    int rc = json_dumpf(o, R->files.summary.f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9));
    if (rc == 0) fputc('\n', R->files.summary.f);
    json_decref(o);
    if (rc != 0) { ih_set_error("%s: cannot write the summary", R->files.summary.tmp); return -1; }
    return 0;
}

char *run_summary_text(run_ctx *R, const char *status) {
    json_t *o = summary_json(R, status);
    char *t = o ? json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9)) : NULL;
    json_decref(o);
    return t;
}
