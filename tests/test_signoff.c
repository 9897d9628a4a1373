/* Issue 21's review: the random road's end, the pipe-inertia warning's criterion, CSV cells of
 * user text, the seat figures at the shipped output steps. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"

/* A run that outlives its random road says so (console and summary.json), naming the length it
 * needs: 60 km/h for 4 s is 66.7 m of road (by hand), so 50 m warns and 100 m does not. */
void test_random_road_outlived(void) {
    char cmd[2048], err[8192], path[1200];
    snprintf(cmd, sizeof cmd, "run scenarios/random_road.ini --set road.random_length_m=50 --set scenario.duration_s=4 -o %s",
             th_tmp("rr_short"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(strstr(err, "warning: the run covers 66.7 m of road but [road] random_length_m = 50 m") &&
              strstr(err, "at least 67"), "%s", err);
    snprintf(path, sizeof path, "%s/summary.json", th_tmp("rr_short"));
    char *s = th_slurp(path);
    CHECK(s && strstr(s, "random_length_m = 50 m"));
    free(s);
    snprintf(cmd, sizeof cmd, "run scenarios/random_road.ini --set road.random_length_m=100 --set scenario.duration_s=4 -o %s",
             th_tmp("rr_long"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(!strstr(err, "random_length_m"), "%s", err);
}

/* CSV cells of user text (names, tags, messages) against formula injection, per OWASP's "CSV
 * Injection": a cell starting with =, +, -, @, tab or CR gets a leading ' and quotes; a number
 * (-5, +1e3) stays a number; quotes and commas per RFC 4180. Expected cells written by hand. */
#include "ihsim/ihsim_study.h"

void test_csv_injection(void) {
    static const struct { const char *in, *out; } c[] = {
        { "=HYPERLINK(\"http://x\")", "\"'=HYPERLINK(\"\"http://x\"\")\"" }, { "+cmd", "\"'+cmd\"" }, { "-2+3", "\"'-2+3\"" },
        { "@SUM(A1)", "\"'@SUM(A1)\"" }, { "\tx", "\"'\tx\"" }, { "\rx", "\"'\rx\"" }, { "'=x", "\"''=x\"" },
        { "-5", "-5" }, { "-1.5e3", "-1.5e3" }, { "+7", "+7" }, { "U1__body.mass_kg=-5", "U1__body.mass_kg=-5" },
        { "a,b", "\"a,b\"" }, { "C1", "C1" }, { "", "" }, { "-", "\"'-\"" } };
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        ih_csv_cell(f, c[i].in);
        fclose(f);
        CHECK_MSG(buf && !strcmp(buf, c[i].out), "'%s' written %s, want %s", c[i].in, buf ? buf : "?", c[i].out);
        free(buf);
    }
    CHECK(!strcmp(ih_csv_uncell("'=x"), "=x") && !strcmp(ih_csv_uncell("''x"), "'x") && !strcmp(ih_csv_uncell("-5"), "-5"));
    /* end to end: a suspension file named =HYPERLINK(1).ini (its run named =HYPERLINK_1_~HASH) in batch's summary.csv,
     * and the report still finds its run */
    char cmd[4096], err[8192], dir[1000], path[1200];
    snprintf(dir, sizeof dir, "%s", th_tmp("csvinj"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s' && cp models/suspensions/U1.ini '%s/=HYPERLINK(1).ini'", dir, dir, dir);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/bump.ini --suspensions '%s/=HYPERLINK(1).ini' --set scenario.duration_s=0.5 "
             "-o %s/out", dir, dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/out/summary.csv", dir);
    FILE *f = fopen(path, "r");
    char line[8192] = "";
    int found = 0;
    while (f && fgets(line, sizeof line, f)) found |= !strncmp(line, "bump,\"'=HYPERLINK_1_", 20) && strstr(line, "\",\"'=HYPERLINK_1_") && strstr(line, "\",ok,");
    if (f) fclose(f);
    CHECK_MSG(found, "no neutralised row in %s", path);
    for (const char *name = "timing.csv"; name; name = NULL) {
        snprintf(path, sizeof path, "%s/out/%s", dir, name);
        f = fopen(path, "r");
        int bad = 0;
        while (f && fgets(line, sizeof line, f)) bad |= strstr(line, ",=") != NULL || line[0] == '=';
        if (f) fclose(f);
        CHECK(!bad);
    }
    snprintf(cmd, sizeof cmd, "report %s/out", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/out/report.html", dir);
    char *page = th_slurp(path);
    CHECK(page && strstr(page, "id=\"bump-trace-az_mps2\"") && strstr(page, ">=HYPERLINK_1_"));
    free(page);
}

/* ISO 2631-1 at the shipped output steps: the weighting sees the dense output on the comfort grid
 * (summary.json seat_weighting_step_s), so the fishhook's 0.01 s rows give seat figures, and the
 * weighted r.m.s. of a pure sine on that grid is the standard's tabulated weight (Table 3: Wk, Wd;
 * Table 4: We; factors x 1000 at the 1/3-octave centres, written out here) within 1.5 % up to
 * 80 Hz. (At the old 5 ms grid Wk came out 15-88 % low above 40 Hz.) */
#include "analysis/iso2631.h"

static double sine_rms(iso_weighting w, double f, double dt) {
    iso_axis a;
    if (iso_axis_init(&a, w, dt) != 0) return NAN;
    double settle = fmax(20.0, 30.0 / f); /* the 0.4 Hz band limit's transient */
    long n0 = lround(settle / dt), n1 = lround((settle + fmax(10.0, 50.0 / f)) / dt);
    for (long k = 0; k < n1; k++) {
        if (k == n0) { a.sum2 = 0; a.n = 0; }
        iso_axis_add(&a, sin(2 * M_PI * f * (double)k * dt));
    }
    double r = iso_axis_rms(&a);
    iso_axis_free(&a);
    return r;
}

void test_iso2631_sine_at_run_grid(void) {
    static const double f[] = { 0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80 };
    static const double wk[] = { 418, 459, 477, 482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036, 988, 902, 768, 636, 513, 405, 314,
                                 246, 186, 132 };
    static const double wd[] = { 853, 944, 992, 1011, 1008, 968, 890, 776, 642, 512, 409, 323, 253, 202, 161, 125, 100, 80.0, 63.2,
                                 49.4, 38.8, 29.5, 21.1 };
    static const double we[] = { 862, 939, 941, 880, 772, 632, 512, 409, 323, 253, 202, 160, 125, 100, 80.1, 62.5, 50.0, 39.9, 31.6,
                                 24.7, 19.4, 14.8, 10.5 };
    /* the grid of the shipped fishhook (output step 0.01 s): seat figures, on a grid of at most 1 ms */
    char cmd[1024], err[8192], path[1200];
    snprintf(cmd, sizeof cmd, "run scenarios/fishhook.ini -o %s", th_tmp("seat_fishhook"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/summary.json", th_tmp("seat_fishhook"));
    double dt = th_json_number(path, "seat_weighting_step_s");
    CHECK_MSG(dt > 0 && dt <= 1e-3 && fabs(0.01 / dt - lround(0.01 / dt)) < 1e-9, "seat_weighting_step_s %g", dt);
    static const char *const keys[] = { "seat_az_wk_rms_mps2", "seat_ay_wd_rms_mps2", "seat_av_comfort_mps2", "seat_az_vdv_mps1p75",
                                        "az_wk_rms_mps2" };
    for (int i = 0; i < 5; i++) {
        double v = th_json_number(path, keys[i]);
        CHECK_MSG(isfinite(v) && v > 0, "%s = %g at output step 0.01 s", keys[i], v);
    }
    if (!(dt > 0 && dt <= 1e-3)) dt = 5e-4;
    int n = (int)(sizeof f / sizeof f[0]);
    double worst = 0;
    for (int i = 0; i < n; i++) {
        const double *tab[3] = { wk, wd, we };
        for (int w = 0; w < 3; w++) {
            double r = sine_rms((iso_weighting)w, f[i], dt), want = tab[w][i] / 1000.0 / sqrt(2.0);
            worst = fmax(worst, fabs(r / want - 1));
            CHECK_MSG(fabs(r / want - 1) <= 0.015, "%s at %g Hz: r.m.s. %.5f, Table %.5f (%+.2f %%)", w == 0 ? "Wk" : w == 1 ? "Wd" : "We",
                      f[i], r, want, 100 * (r / want - 1));
        }
    }
    printf("  weighted sine r.m.s. on the %.3g ms grid: within %.2f %% of Tables 3 and 4 at 0.5..80 Hz\n", dt * 1e3, 100 * worst);
}

/* The seat's totals against clause 6.5's closed form with the standard's factors, written out here
 * (health 7.2.3: 1.4, 1.4, 1 on x, y, z; comfort 8.2.3 at the seat surface: 1, 1, 1 on x, y, z and
 * 0.63, 0.40, 0.20 m/rad on roll, pitch, yaw), from the run's own per-axis figures; the crest flag
 * is the largest crest factor above 9 (6.2.1). A ride run and a handling run. */
void test_seat_totals(void) {
    static const char *const scen[2] = { "bump", "fishhook" };
    for (int i = 0; i < 2; i++) {
        char cmd[1024], err[8192], path[1200];
        snprintf(cmd, sizeof cmd, "run scenarios/%s.ini -o %s_%s", scen[i], th_tmp("seat_tot"), scen[i]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(path, sizeof path, "%s_%s/summary.json", th_tmp("seat_tot"), scen[i]);
        double x = th_json_number(path, "seat_ax_wd_rms_mps2"), y = th_json_number(path, "seat_ay_wd_rms_mps2"),
               z = th_json_number(path, "seat_az_wk_rms_mps2"), rr = th_json_number(path, "seat_roll_we_rms_radps2"),
               rp = th_json_number(path, "seat_pitch_we_rms_radps2"), ry = i ? th_json_number(path, "seat_yaw_we_rms_radps2") : 0.0;
        double health = sqrt(1.96 * x * x + 1.96 * y * y + z * z);
        double comfort = sqrt(x * x + y * y + z * z + 0.63 * 0.63 * rr * rr + 0.40 * 0.40 * rp * rp + 0.20 * 0.20 * ry * ry);
        CHECK_REL(th_json_number(path, "seat_av_health_mps2"), health, 1e-6);
        CHECK_REL(th_json_number(path, "seat_av_comfort_mps2"), comfort, 1e-6);
        /* the flag: crest_max above 9, crest_max at least every axis's */
        double cm = th_json_number(path, "seat_crest_max");
        double c[3] = { th_json_number(path, "seat_ax_crest"), th_json_number(path, "seat_ay_crest"), th_json_number(path, "seat_az_crest") };
        for (int k = 0; k < 3; k++) CHECK(!(c[k] > cm));
        CHECK_MSG(th_json_number(path, "seat_crest_over_9") == (cm > 9.0), "%s: crest %g", scen[i], cm);
        printf("  %s: seat health a_v %.4g, comfort a_v %.4g m/s^2, crest %.3g\n", scen[i], health, comfort, cm);
    }
    /* the flag on signals of known crest: a pulse train of duty D has crest (1/D)^(1/2): 10 at D = 1 %, 8 at 1/64 */
    static const struct { long period; double crest; int over; } pulse[] = { { 100, 10.0, 1 }, { 64, 8.0, 0 } };
    for (int p = 0; p < 2; p++) {
        iso_axis a[2];
        CHECK(iso_axis_init(&a[0], ISO_NONE, 1e-3) == 0 && iso_axis_init(&a[1], ISO_NONE, 1e-3) == 0);
        for (long k = 0; k < 100 * pulse[p].period; k++) {
            iso_axis_add(&a[0], k % pulse[p].period == 0 ? 2.5 : 0.0);
            iso_axis_add(&a[1], 0.1 * sin(0.01 * (double)k)); /* crest 2^(1/2) */
        }
        double cm;
        int over = iso_crest_over_9(a, 2, &cm);
        CHECK_REL(cm, pulse[p].crest, 1e-9);
        CHECK(over == pulse[p].over);
        iso_axis_free(&a[0]);
        iso_axis_free(&a[1]);
    }
    double k3[3] = { 1.4, 1.4, 1.0 }, a3[3] = { 3, 4, 12 };
    CHECK_REL(iso_total(k3, a3, 3), sqrt(1.96 * 9 + 1.96 * 16 + 144), 1e-12);
}

/* The pipe-inertia warning fires when inertance would change the strut forces (the inertial
 * pressure over half the pressure swing of the chambers a pipe joins: docs/MODEL.md), not on every
 * run: bump_left with C1's 6 m, 25 mm pipes does not warn, and there inertance changes the peak
 * roll and the seat's Wk r.m.s. by under 3 %; with 20 m, 15 mm pipes it warns, and inertance changes
 * the peak roll by more than 5 %. Each claim is checked by running with inertance on. The runs are
 * at tight tolerances (issue 19's -t reference), where the ratio has converged (C1: 0.395 at
 * rtol 1e-6 and at 1e-8): without inertance its dQ/dt is a difference of quasi-static flows
 * between rows, and at flow reversal those follow the solver's error (C1 at the defaults: 0.39 to
 * 1.01 as atol_vel_mps goes from 1e-6 to 1e-4; docs/MODEL.md, Pipes). */
static const char *const inert_tight = " --set solver.rtol=1e-8 --set solver.atol_pos_m=1e-10 --set solver.atol_ang_rad=1e-9"
                                       " --set solver.atol_vel_mps=1e-8 --set solver.atol_rate_radps=1e-8"
                                       " --set solver.atol_p_Pa=0.1 --set solver.atol_q_m3ps=1e-11";
static double rel_change(const char *a, const char *b, const char *key) {
    double x = th_json_number(a, key), y = th_json_number(b, key);
    return fabs(y / x - 1);
}

void test_pipe_inertia_warning(void) {
    static const char *const pipes[4] = { "fl_1-rr_3", "fl_3-rr_1", "fr_1-rl_3", "fr_3-rl_1" };
    for (int thin = 0; thin < 2; thin++) {
        char geo[1024] = "", on[1024] = "", cmd[4096], err[8192], off_s[1200], on_s[1200];
        for (int k = 0; k < 4; k++) {
            size_t g = strlen(geo), o = strlen(on);
            if (thin) snprintf(geo + g, sizeof geo - g, " --set pipe.%s.length_m=20 --set pipe.%s.diameter_m=0.015", pipes[k], pipes[k]);
            snprintf(on + o, sizeof on - o, " --set pipe.%s.inertance=true", pipes[k]);
        }
        snprintf(off_s, sizeof off_s, "%s/summary.json", th_tmp(thin ? "inert_thin_off" : "inert_c1_off"));
        snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s%s%s", th_tmp(thin ? "inert_thin_off" : "inert_c1_off"), geo,
                 inert_tight);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        int warned = strstr(err, "warning: pipe_inertia_force_ratio_max") != NULL;
        double ratio = th_json_number(off_s, "pipe_inertia_force_ratio_max");
        CHECK_MSG(warned == thin && (ratio > 0.5) == thin, "%s pipes: ratio %g, %s", thin ? "thin" : "C1", ratio, warned ? "warned" : "no warning");
        CHECK(!strstr(err, "pipe_inertia_ratio_max"));
        snprintf(on_s, sizeof on_s, "%s/summary.json", th_tmp(thin ? "inert_thin_on" : "inert_c1_on"));
        snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s%s%s%s", th_tmp(thin ? "inert_thin_on" : "inert_c1_on"), geo, on,
                 inert_tight);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        CHECK(!strstr(err, "pipe_inertia")); /* modelled: nothing to warn of */
        double droll = rel_change(off_s, on_s, "roll_max_deg"), dseat = rel_change(off_s, on_s, "seat_az_wk_rms_mps2");
        printf("  %s pipes: pipe_inertia_force_ratio_max %.3g; inertance on changes peak roll %.2f %%, seat Wk r.m.s. %.2f %%\n",
               thin ? "20 m, 15 mm" : "C1's 6 m, 25 mm", ratio, 100 * droll, 100 * dseat);
        if (thin) CHECK(droll > 0.05);
        else CHECK(droll < 0.03 && dseat < 0.03);
    }
}
