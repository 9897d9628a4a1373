/* The fishhook's SIS pre-run shared across a study (issue 20 item 3): the library gives a model's
 * SIS key and result and takes a result handed in (ih_model_sis_key, ih_model_sis,
 * ih_model_sis_put); batch runs each SIS that two or more of its runs make once on the pool and
 * hands the angle to their workers. A run that took its SIS from the cache says so in summary.json
 * (timing.sis_pre_run_s = 0; > 0 for a run that integrated its own), and its trace and summary (up
 * to "timing") are the bytes of the same study with every run making its own (--keep-sis: a kept
 * SIS trace is always run, never shared). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "run/run_internal.h"

/* The number at a dotted key path of a JSON file (NAN: absent). */
static double json_num(const char *path, const char *key) { return th_json_number(path, key); }

/* 1 if a and b hold the same bytes up to the first "timing" (both readable; whole files without one). */
static int same_upto_timing(const char *a, const char *b) {
    char *x = th_slurp(a), *y = th_slurp(b);
    int ok = 0;
    if (x && y) {
        char *ex = strstr(x, "\"timing\""), *ey = strstr(y, "\"timing\"");
        if (ex) *ex = '\0';
        if (ey) *ey = '\0';
        ok = !strcmp(x, y);
    }
    free(x);
    free(y);
    return ok;
}

/* Every trace.csv and run summary.json under a against b's at the same place: the count compared,
 * *differ those that differ; *own (may be NULL) the runs of a that integrated their own SIS
 * (timing.sis_pre_run_s > 0), *taken those that took it from the cache (= 0). */
static int compare_runs(const char *a, const char *b, int *differ, int *own, int *taken) {
    char cmd[2400], rel[1200];
    snprintf(cmd, sizeof cmd, "cd '%s' && find . -mindepth 3 \\( -name trace.csv -o -name summary.json \\) ! -path '*/sis/*' | LC_ALL=C sort", a);
    FILE *f = popen(cmd, "r");
    int n = 0;
    *differ = 0;
    if (own) *own = 0;
    if (taken) *taken = 0;
    while (f && fgets(rel, sizeof rel, f)) {
        rel[strcspn(rel, "\n")] = '\0';
        char pa[2600], pb[2600];
        snprintf(pa, sizeof pa, "%s/%s", a, rel);
        snprintf(pb, sizeof pb, "%s/%s", b, rel);
        n++;
        if (!same_upto_timing(pa, pb)) { (*differ)++; printf("  %s differs\n", rel); }
        if (strstr(rel, "summary.json")) {
            double s = json_num(pa, "timing.sis_pre_run_s");
            if (own && s > 0) (*own)++;
            if (taken && s == 0) (*taken)++;
        }
    }
    if (f) pclose(f);
    return n;
}

/* The API: equal keys for the same vehicle and suspension at two speeds, another key for another
 * suspension, none without a pre-run; ih_model_sis is the angle a run finds; an angle handed in is
 * what a run of the same SIS inputs takes (no pre-run integrated), and only such a run: a model of
 * another suspension runs its own. */
void test_sis_share_api(void) {
    const char *ov40[] = { "scenario.speed_kmh=40", "scenario.duration_s=4" };
    const char *ov50[] = { "scenario.speed_kmh=50", "scenario.duration_s=4" };
    const char *ovu1[] = { "scenario.speed_kmh=40", "scenario.duration_s=4", "scenario.suspension=../models/suspensions/U1.ini" };
    const char *ovamp[] = { "steer.amplitude_deg=200" };
    ih_model *a = NULL, *b = NULL, *c = NULL, *d = NULL, *e = NULL;
    CHECK_MSG(ih_model_load("scenarios/fishhook.ini", ov40, 2, &a) == IH_OK, "%s", ih_last_error());
    CHECK(ih_model_load("scenarios/fishhook.ini", ov50, 2, &b) == IH_OK);
    CHECK_MSG(ih_model_load("scenarios/fishhook.ini", ovu1, 3, &c) == IH_OK, "%s", ih_last_error());
    CHECK(ih_model_load("scenarios/fishhook.ini", ovamp, 1, &d) == IH_OK);
    CHECK(ih_model_load("scenarios/bump.ini", NULL, 0, &e) == IH_OK);
    if (!a || !b || !c || !d || !e) { ih_model_free(a); ih_model_free(b); ih_model_free(c); ih_model_free(d); ih_model_free(e); return; }
    unsigned long long ka = 1, kb = 2, kc = 3, kd = 4, ke = 5;
    CHECK(ih_model_sis_key(a, &ka) == 1 && ih_model_sis_key(b, &kb) == 1 && ih_model_sis_key(c, &kc) == 1);
    CHECK_MSG(ka == kb && ka != kc && ka != 0, "%016llx %016llx %016llx", ka, kb, kc);
    CHECK(ih_model_sis_key(d, &kd) == 0 && kd == 0 && ih_model_sis_key(e, &ke) == 0 && ke == 0);
    CHECK(ih_model_sis_key(NULL, NULL) == 0);
    double x = 0;
    CHECK(ih_model_sis(d, NULL, &x) == IH_ERR_INPUT && strstr(ih_last_error(), "no SIS pre-run") && isnan(x));
    CHECK(ih_model_sis_put(e, 50.0) == IH_ERR_INPUT && ih_model_sis_put(a, NAN) == IH_ERR_INPUT);
    /* the angle a run finds */
    ih_summary s;
    long r0 = run_sis_cache_runs();
    CHECK(ih_model_sis(a, NULL, &x) == IH_OK && x > 10);
    CHECK(ih_model_run(b, NULL, &s) == IH_OK); /* from the cache ih_model_sis filled */
    CHECK_MSG(run_sis_cache_runs() <= r0 + 1 && s.fishhook_sis_delta_sw_0p3g_deg == x && s.fishhook_amplitude_deg == 6.5 * x,
              "%ld pre-runs, %.17g vs %.17g", run_sis_cache_runs() - r0, s.fishhook_sis_delta_sw_0p3g_deg, x);
    /* an angle handed in: taken by a run of the same SIS inputs, not by one of another suspension */
    CHECK(ih_model_sis_put(a, 33.25) == IH_OK);
    long r1 = run_sis_cache_runs();
    CHECK(ih_model_run(b, NULL, &s) == IH_OK);
    CHECK_MSG(run_sis_cache_runs() == r1 && s.fishhook_sis_delta_sw_0p3g_deg == 33.25 && s.fishhook_amplitude_deg == 6.5 * 33.25,
              "%.17g", s.fishhook_sis_delta_sw_0p3g_deg);
    CHECK(ih_model_run(c, NULL, &s) == IH_OK);
    CHECK_MSG(run_sis_cache_runs() == r1 + 1 && s.fishhook_sis_delta_sw_0p3g_deg != 33.25 && s.fishhook_sis_delta_sw_0p3g_deg > 10,
              "U1: %ld pre-runs, %.17g", run_sis_cache_runs() - r1, s.fishhook_sis_delta_sw_0p3g_deg);
    CHECK(ih_model_sis_put(a, x) == IH_OK); /* the true angle back, for the tests after this one */
    ih_model_free(a);
    ih_model_free(b);
    ih_model_free(c);
    ih_model_free(d);
    ih_model_free(e);
}

/* A batch of a fishhook x 2 suspensions x 3 speeds runs 2 SIS pre-runs, none in the 6 runs, and
 * gives the traces, summaries and tables of the same batch with each run making its own
 * (--keep-sis; every one of those runs integrates its SIS). */
void test_sis_share_batch(void) {
    char d[600], ref[600], cmd[4096], err[16384], p[700], q[700];
    snprintf(d, sizeof d, "%s", th_tmp("sis_share"));
    snprintf(ref, sizeof ref, "%s", th_tmp("sis_share_ref"));
    const char *plan = "batch --scenarios scenarios/fishhook.ini --suspensions models/suspensions/U1.ini,models/suspensions/C1.ini "
                       "--vary scenario.speed_kmh=40,45,50 --set scenario.duration_s=6 -j 2";
    snprintf(cmd, sizeof cmd, "rm -rf '%s' '%s'", d, ref);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s -o '%s'", plan, d);
    int rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0 && strstr(err, "batch: 2 SIS pre-runs first, shared by 6 fishhook runs"), "exit %d, %s", rc, err);
    snprintf(cmd, sizeof cmd, "%s --keep-sis -o '%s'", plan, ref);
    rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0 && !strstr(err, "SIS pre-runs first"), "--keep-sis: exit %d, %s", rc, err);
    int differ, own, taken, own_ref, taken_ref;
    int n = compare_runs(d, ref, &differ, &own, &taken);
    int m = compare_runs(ref, d, &differ, &own_ref, &taken_ref);
    printf("  shared: %d runs took the SIS, %d ran their own; --keep-sis: %d ran their own\n", taken, own, own_ref);
    CHECK_MSG(n == 12 && m == 12 && differ == 0, "%d/%d files, %d differ", n, m, differ);
    CHECK_MSG(taken == 6 && own == 0, "shared: %d taken, %d own", taken, own);
    CHECK_MSG(own_ref == 6 && taken_ref == 0, "--keep-sis: %d own, %d taken", own_ref, taken_ref);
    for (int i = 0; i < 2; i++) {
        const char *t = i ? "summary.md" : "summary.csv";
        snprintf(p, sizeof p, "%s/%s", d, t);
        snprintf(q, sizeof q, "%s/%s", ref, t);
        CHECK_MSG(same_upto_timing(p, q), "%s differs", t);
    }
    /* the two suspensions' amplitudes differ: a key that ignored the suspension would show here */
    snprintf(p, sizeof p, "%s/fishhook/U1__scenario.speed_kmh=40/summary.json", d);
    snprintf(q, sizeof q, "%s/fishhook/C1__scenario.speed_kmh=40/summary.json", d);
    double au = json_num(p, "fishhook_amplitude_deg"), ac = json_num(q, "fishhook_amplitude_deg");
    CHECK_MSG(au > 0 && ac > 0 && au != ac, "U1 %.9g, C1 %.9g", au, ac);
}

/* batch --critical-speed over 2 suspensions x 2 durations (the SIS overrides the duration: one
 * pre-run per suspension for the 4 bisections' first runs): the tables and runs of --keep-sis. */
void test_sis_share_critical(void) {
    char d[600], ref[600], cmd[4096], err[16384], p[700], q[700];
    snprintf(d, sizeof d, "%s", th_tmp("sis_share_crit"));
    snprintf(ref, sizeof ref, "%s", th_tmp("sis_share_crit_ref"));
    const char *plan = "batch --scenarios scenarios/fishhook.ini --suspensions models/suspensions/C1.ini,models/suspensions/U1.ini "
                       "--vary scenario.duration_s=8,10 --critical-speed 30:60 --resolution 2 -j 2";
    snprintf(cmd, sizeof cmd, "rm -rf '%s' '%s'", d, ref);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s -o '%s'", plan, d);
    int rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0 && strstr(err, "batch: 2 SIS pre-runs first, shared by 4 fishhook runs"), "exit %d, %s", rc, err);
    snprintf(cmd, sizeof cmd, "%s --keep-sis -o '%s'", plan, ref);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    int differ, own, taken, own_ref;
    int n = compare_runs(d, ref, &differ, &own, &taken);
    compare_runs(ref, d, &differ, &own_ref, NULL);
    CHECK_MSG(n > 8 && differ == 0, "%d files, %d differ", n, differ);
    CHECK_MSG(taken == 4 && own == 0 && own_ref == 4, "%d taken, %d own; --keep-sis %d own", taken, own, own_ref);
    for (int i = 0; i < 2; i++) {
        const char *t = i ? "critical.md" : "critical.csv";
        snprintf(p, sizeof p, "%s/%s", d, t);
        snprintf(q, sizeof q, "%s/%s", ref, t);
        CHECK_MSG(same_upto_timing(p, q), "%s differs", t);
    }
}
