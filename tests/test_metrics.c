/* The one metric table (src/run/metrics.c) against what it drives: every figure of summary.json is
 * a row (keys parsed here, so a figure written without a row fails), each row's value in
 * summary.json is ih_result_get's, the values are the trace's where the trace has the quantity
 * (an independent reference: a row reading the wrong field fails), the comparison tables' columns
 * are rows, and the lookup's errors name the metric and where the valid ones are. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ihsim/ihsim_study.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "run/metrics.h"

typedef struct trace {
    int ncol;
    char name[256][48];
    long nrow, cap;
    double *v;
} trace;

static int tr_columns(void *user, int ncol, const char *const *names) {
    trace *t = user;
    t->ncol = ncol < 256 ? ncol : 256;
    for (int i = 0; i < t->ncol; i++) snprintf(t->name[i], sizeof t->name[i], "%s", names[i]);
    return 0;
}

static int tr_row(void *user, int ncol, const double *v) {
    trace *t = user;
    if (t->nrow == t->cap) {
        t->cap = t->cap ? 2 * t->cap : 4096;
        double *p = realloc(t->v, sizeof(double) * (size_t)t->cap * (size_t)ncol);
        if (!p) return 1;
        t->v = p;
    }
    memcpy(t->v + t->nrow * ncol, v, sizeof(double) * (size_t)ncol);
    t->nrow++;
    return 0;
}

/* Largest (sign +1) or smallest (-1) of the columns whose names match fmt with each corner (or
 * fmt itself); absolute values when abs is set. */
static double tr_extreme(const trace *t, const char *fmt, int sign, int abs_) {
    double best = NAN;
    for (int c = 0; c < t->ncol; c++) {
        int match = !strcmp(t->name[c], fmt);
        for (int k = 0; k < T_NS && !match; k++) {
            char n[48];
            snprintf(n, sizeof n, fmt, ih_corner_name[k]);
            match = strchr(fmt, '%') && !strcmp(t->name[c], n);
        }
        for (long r = 0; match && r < t->nrow; r++) {
            double x = t->v[r * t->ncol + c];
            if (abs_) x = fabs(x);
            if (isnan(best) || sign * (x - best) > 0) best = x;
        }
    }
    return best;
}

/* Run a scenario with overrides; the summary, its JSON (parsed) and the trace. */
static json_t *run_scenario(const char *path, const char *const *ov, int nov, ih_summary *s, trace *t) {
    ih_model *m = NULL;
    if (ih_model_load(path, ov, nov, &m) != IH_OK) { CHECK_MSG(0, "%s: %s", path, ih_last_error()); return NULL; }
    char *text = NULL;
    ih_run_options o = ih_run_default_options();
    o.user = t;
    o.on_columns = tr_columns;
    o.on_row = tr_row;
    o.summary_json = &text;
    ih_status st = ih_model_run(m, &o, s);
    ih_model_free(m);
    CHECK_MSG(st == IH_OK && text, "%s: %s", path, ih_last_error());
    json_t *j = text ? json_loads(text, 0, NULL) : NULL;
    ih_free(text);
    CHECK(j != NULL);
    return j;
}

static const ih_metric *find(const char *name) {
    for (int i = 0; i < ih_metric_count(); i++)
        if (!strcmp(ih_metric_info(i)->name, name)) return ih_metric_info(i);
    return NULL;
}

/* Every top-level number and yes/no of j is a table row, in the table's order, and every run row
 * of the run's kind is in j. */
static void check_keys(json_t *j, int handling) {
    const char *k;
    json_t *v;
    int next = 0, n = 0;
    json_object_foreach(j, k, v) {
        if (json_is_string(v) || json_is_object(v) || json_is_array(v)) continue;
        const ih_metric *m = find(k);
        CHECK_MSG(m && !m->study, "summary.json's \"%s\" is not a run metric of the table (src/run/metrics.c)", k);
        while (next < ih_metric_count() && ih_metric_info(next) != m) next++;
        CHECK_MSG(next < ih_metric_count(), "summary.json's \"%s\" is out of the table's order", k);
        n++;
    }
    int want = 0;
    for (int i = 0; i < ih_metric_count(); i++) {
        const ih_metric *m = ih_metric_info(i);
        if (m->study || (m->handling_only && !handling)) continue;
        want++;
        CHECK_MSG(json_object_get(j, m->name) != NULL, "the table's %s is not in summary.json", m->name);
    }
    CHECK_MSG(n == want, "%d figures in summary.json, %d run metrics in the table", n, want);
}

/* Each run row's value in j is ih_result_get's (summary.json prints 9 significant digits). */
static void check_values(json_t *j, const ih_summary *s) {
    for (int i = 0; i < ih_metric_count(); i++) {
        const ih_metric *m = ih_metric_info(i);
        json_t *v = json_object_get(j, m->name);
        if (m->study || !v) continue;
        double got = -1.0;
        CHECK_MSG(ih_result_get(s, m->name, &got) == IH_OK, "%s: %s", m->name, ih_last_error());
        if (json_is_null(v)) { CHECK_MSG(isnan(got), "%s: %g, summary.json null", m->name, got); continue; }
        double want = json_is_boolean(v) ? json_is_true(v) : json_number_value(v);
        CHECK_MSG(fabs(got - want) <= 5e-9 * fabs(want), "%s: ih_result_get %.17g, summary.json %.17g", m->name, got, want);
    }
}

static double get(const ih_summary *s, const char *name) {
    double v = NAN;
    CHECK_MSG(ih_result_get(s, name, &v) == IH_OK, "%s: %s", name, ih_last_error());
    return v;
}

/* The ride metrics that the trace shows, from the trace; the solver's from the struct's fields. */
static void check_ride_references(const ih_summary *s, const trace *t) {
    CHECK(get(s, "pitch_max_deg") == tr_extreme(t, "pitch_deg", 1, 1));
    CHECK(get(s, "roll_max_deg") == tr_extreme(t, "roll_deg", 1, 1));
    CHECK(get(s, "az_max_mps2") == tr_extreme(t, "az_mps2", 1, 1));
    CHECK(get(s, "defl_max_m") == tr_extreme(t, "defl_%s_m", 1, 0));
    CHECK(get(s, "defl_min_m") == tr_extreme(t, "defl_%s_m", -1, 0));
    CHECK(get(s, "fz_min_N") == tr_extreme(t, "fz_%s_N", -1, 0));
    CHECK(get(s, "wheel_lift") == (tr_extreme(t, "fz_%s_N", -1, 0) == 0.0));
    CHECK(get(s, "rows") == (double)t->nrow);
    CHECK(get(s, "sim_s") == t->v[(t->nrow - 1) * t->ncol]);
    double az2 = 0;
    for (long r = 0; r < t->nrow; r++) az2 += t->v[r * t->ncol + 4] * t->v[r * t->ncol + 4]; /* az_mps2 */
    CHECK_REL(get(s, "az_rms_mps2"), sqrt(az2 / (double)t->nrow), 1e-12);
    int pcols = 0;
    for (int c = 0; c < t->ncol; c++) pcols += !strncmp(t->name[c], "p_", 2) && strstr(t->name[c], "_Pa");
    CHECK(get(s, "nodes") == pcols);
    CHECK(get(s, "events_total") == s->nevents && get(s, "nonlin_conv_fails") == s->nonlin_fails);
    CHECK(get(s, "steps") == s->steps && s->steps > 0);
    CHECK(s->fail_time_s == -1 && isnan(get(s, "fail_time_s"))); /* null in summary.json */
}

/* A ride (bump, C1) and a handling run (braking): summary.json, ih_result_get and the trace agree. */
void test_metrics_summary_json(void) {
    static const char *const ov[] = { "scenario.suspension=../models/suspensions/C1.ini" };
    ih_summary s;
    trace t = { 0 };
    json_t *j = run_scenario("scenarios/bump.ini", ov, 1, &s, &t);
    if (j) { check_keys(j, 0); check_values(j, &s); check_ride_references(&s, &t); }
    CHECK(isnan(get(&s, "ltr_max")) && isnan(get(&s, "seat_yaw_we_rms_radps2"))); /* handling only */
    json_decref(j);
    free(t.v);
    trace h = { 0 };
    j = run_scenario("scenarios/braking.ini", NULL, 0, &s, &h);
    if (j) { check_keys(j, 1); check_values(j, &s); check_ride_references(&s, &h); }
    CHECK(get(&s, "ay_max_mps2") == tr_extreme(&h, "ay_mps2", 1, 1));
    CHECK(get(&s, "ltr_max") == tr_extreme(&h, "ltr", 1, 1));
    CHECK(get(&s, "yaw_rate_max_dps") == tr_extreme(&h, "yaw_rate_dps", 1, 1));
    CHECK(get(&s, "stopping_distance_m") == s.stopping_distance_m && s.stopping_distance_m > 10);
    CHECK(get(&s, "rollover") == 0 && isnan(get(&s, "rollover_time_s")));
    json_decref(j);
    free(h.v);
}

/* The suffix of a name and the unit it must carry (the brief's naming rule, written out here). */
static const char *unit_of_suffix(const char *name) {
    static const char *const map[][2] = { { "_mps1p75", "m/s^1.75" }, { "_radps2", "rad/s^2" }, { "_mps2", "m/s^2" },
                                          { "_dps", "deg/s" }, { "_deg", "deg" }, { "_kmh", "km/h" }, { "_m", "m" },
                                          { "_N", "N" }, { "_s", "s" } };
    size_t n = strlen(name);
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++) {
        size_t k = strlen(map[i][0]);
        if (n > k && !strcmp(name + n - k, map[i][0])) return map[i][1];
    }
    return NULL;
}

/* Names unique, units by suffix (no suffix: a ratio, count or yes/no), every row in docs/FILES.md. */
void test_metrics_names_units(void) {
    char *doc = th_slurp("docs/FILES.md");
    CHECK(doc != NULL && ih_metric_count() > 60);
    for (int i = 0; i < ih_metric_count(); i++) {
        const ih_metric *m = ih_metric_info(i);
        const char *u = unit_of_suffix(m->name);
        if (u) CHECK_MSG(!strcmp(m->unit, u), "%s: unit %s, its suffix says %s", m->name, m->unit, u);
        else CHECK_MSG(!strcmp(m->unit, "-") || !strcmp(m->unit, "1") || !m->unit[0], "%s: unit %s", m->name, m->unit);
        CHECK_MSG(m->label[0] && m->description[0], "%s", m->name);
        for (int k = 0; k < i; k++) CHECK_MSG(strcmp(ih_metric_info(k)->name, m->name), "%s twice", m->name);
        char row[200];
        snprintf(row, sizeof row, "| `%s` | %s |", m->name, m->unit[0] ? m->unit : "yes/no");
        CHECK_MSG(doc && strstr(doc, row), "docs/FILES.md lacks %s (make docs)", row);
    }
    CHECK(ih_metric_info(-1) == NULL && ih_metric_info(ih_metric_count()) == NULL);
    free(doc);
}

/* Each run row reads a field of its own, of its type's size, inside ih_summary (two rows on one
 * field, or a row past the struct, would write a figure twice or read another's); the study rows
 * and the rows with a rule read none. */
void test_metrics_rows_fields(void) {
    int n;
    const run_metric *t = run_metrics(&n);
    CHECK(n == ih_metric_count());
    for (int i = 0; i < n; i++) {
        size_t sz = t[i].type == RM_LONG ? sizeof(long) : t[i].type == RM_INT || t[i].type == RM_FLAG ? sizeof(int) : sizeof(double);
        CHECK_MSG(&t[i].pub == ih_metric_info(i), "%s", t[i].pub.name);
        if (t[i].type == RM_NONE || t[i].get) { CHECK_MSG(t[i].pub.study == (t[i].type == RM_NONE) && t[i].off == 0, "%s", t[i].pub.name); continue; }
        CHECK_MSG(t[i].off >= sizeof(size_t) && t[i].off + sz <= sizeof(ih_summary) && t[i].off % sz == 0, "%s", t[i].pub.name);
        for (int k = 0; k < i; k++)
            CHECK_MSG(t[k].get || t[k].type == RM_NONE || t[k].off != t[i].off, "%s and %s read one field", t[k].pub.name, t[i].pub.name);
    }
}

/* Unknown names, study metrics, NULLs and a summary of another size: IH_ERR_INPUT, *v untouched. */
void test_metrics_lookup_errors(void) {
    ih_summary s;
    memset(&s, 0, sizeof s);
    s.size = ih_summary_size();
    CHECK(ih_summary_size() == sizeof s);
    double v = 42.0;
    CHECK(ih_result_get(&s, "pitch_max", &v) == IH_ERR_INPUT && v == 42.0);
    CHECK_MSG(strstr(ih_last_error(), "'pitch_max'") && strstr(ih_last_error(), "ih_metric_count()") &&
              strstr(ih_last_error(), "docs/FILES.md"), "%s", ih_last_error());
    CHECK(ih_result_get(&s, "critical_speed_kmh", &v) == IH_ERR_INPUT && v == 42.0);
    CHECK_MSG(strstr(ih_last_error(), "critical_speed_kmh") && strstr(ih_last_error(), "critical.csv"), "%s", ih_last_error());
    CHECK(ih_result_get(NULL, "pitch_max_deg", &v) == IH_ERR_INPUT && ih_result_get(&s, NULL, &v) == IH_ERR_INPUT);
    CHECK(ih_result_get(&s, "pitch_max_deg", NULL) == IH_ERR_INPUT && v == 42.0);
    s.size = sizeof s - 8;
    CHECK(ih_result_get(&s, "pitch_max_deg", &v) == IH_ERR_INPUT && v == 42.0);
    CHECK_MSG(strstr(ih_last_error(), "size"), "%s", ih_last_error());
    s.size = sizeof s;
    s.pitch_max_deg = 1.25;
    s.nonlin_fails = 7;
    CHECK(ih_result_get(&s, "pitch_max_deg", &v) == IH_OK && v == 1.25);
    CHECK(ih_result_get(&s, "nonlin_conv_fails", &v) == IH_OK && v == 7.0);
}

/* The header cells of a real batch's summary.md: after run, status and end, each is a compared
 * metric's "label (unit)". */
static void check_batch_headers(void) {
    char cmd[1400], err[2048];
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/bump.ini,scenarios/braking.ini --suspensions "
                              "models/suspensions/U1.ini -j 1 -o %s", th_tmp("metrics_batch"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "%s/summary.md", th_tmp("metrics_batch"));
    char *md = th_slurp(cmd), *save = NULL;
    int heads = 0, cells = 0;
    for (char *line = md ? strtok_r(md, "\n", &save) : NULL; line; line = strtok_r(NULL, "\n", &save)) {
        if (strncmp(line, "| run | status | end | ", 23)) continue;
        heads++;
        char *end = line + strlen(line);
        for (char *c = line + 23, *bar; c < end && (bar = strstr(c, " |")); c = bar + 3, cells++) {
            *bar = '\0';
            int found = 0;
            for (const ih_table_metric *t = ih_table_metrics(); t->key && !found; t++) {
                char h[160];
                ih_table_header(h, sizeof h, t);
                found = !strcmp(h, c) && find(t->key);
            }
            CHECK_MSG(found, "summary.md column '%s' is not a metric of the table", c);
        }
    }
    /* bump: the 10 ride columns; braking: the handling ones with a value (no SIS or fishhook angle) */
    CHECK_MSG(heads == 2 && cells == 10 + 11, "%d tables, %d metric columns", heads, cells);
    free(md);
}

/* The comparison tables' metrics are the table's rows with a floor, with its labels, units,
 * directions and floors; batch summary.md's deciding columns are the lists it had before the
 * table drove them (written out here), every one a table row. */
void test_metrics_table_columns(void) {
    static const char *const ride[] = { "az_wk_rms_mps2", "seat_az_wk_rms_mps2", "seat_av_comfort_mps2", "az_max_mps2",
                                        "roll_max_deg", "pitch_max_deg", "defl_max_m", "defl_min_m", "fz_min_N", "wheel_lift", NULL };
    static const char *const hand[] = { "rollover", "rollover_time_s", "two_wheel_lift", "ltr_max", "roll_max_deg",
                                        "delta_sw_0p3g_deg", "fishhook_amplitude_deg", "ay_max_mps2", "yaw_rate_max_dps",
                                        "stopping_distance_m", "mean_decel_mps2", "pitch_max_deg", "tyre_out_of_range_s",
                                        "wheel_slip_max", NULL };
    const char *const *want[2] = { ride, hand };
    for (int h = 0; h < 2; h++) {
        const char *const *got = ih_table_deciding(h);
        int i = 0;
        for (; want[h][i] && got[i]; i++) CHECK_MSG(!strcmp(want[h][i], got[i]), "%s column %d: %s, want %s", h ? "handling" : "ride", i, got[i], want[h][i]);
        CHECK_MSG(!want[h][i] && !got[i], "%s: %d columns differ in number", h ? "handling" : "ride", i);
        for (i = 0; got[i]; i++) CHECK_MSG(find(got[i]) && find(got[i])->floor > 0, "%s", got[i]);
    }
    int compared = 0, n = 0;
    for (int i = 0; i < ih_metric_count(); i++) compared += ih_metric_info(i)->floor > 0;
    for (const ih_table_metric *t = ih_table_metrics(); t->key; t++, n++) {
        const ih_metric *m = find(t->key);
        CHECK_MSG(m && !strcmp(m->label, t->label) && !strcmp(m->unit, t->unit) && m->better == t->better &&
                  m->floor == t->floor_abs, "%s", t->key);
    }
    CHECK_MSG(n == compared && n == 26, "%d compared metrics, %d rows with a floor", n, compared);
    check_batch_headers();
}
