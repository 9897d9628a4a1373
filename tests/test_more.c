/* Road profiles, documentation drift, tyre relaxation and the other driver inputs. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "analysis/iso2631.h"
#include "road/road.h"
#include "io/ini.h"

/* Bump shapes: closed-form heights at their key points; continuity at the edges; the CSV profile
 * interpolates linearly and holds its end heights. */
void test_road_shapes(void) {
    def_road d;
    memset(&d, 0, sizeof d);
    d.csv_scale = 1;
    ih_bump_def b[4] = { { IH_BUMP_HALF_SINE, IH_TRACK_LEFT, 10, 2, 0.1, 0 }, { IH_BUMP_HAVERSINE, IH_TRACK_RIGHT, 10, 2, 0.1, 0 },
                         { IH_BUMP_RAMP_STEP, IH_TRACK_BOTH, 20, 1, 0.05, 0 }, { IH_BUMP_TRAPEZOID, IH_TRACK_LEFT, 30, 4, 0.2, 1 } };
    memcpy(d.bump, b, sizeof b);
    d.nbump = 4;
    rd_road r;
    char err[256];
    CHECK(rd_road_init(&r, &d, err, sizeof err) == 0);
    double sl;
    CHECK_NEAR(rd_height(&r, RD_LEFT, 11.0, &sl), 0.1, 1e-12);          /* half-sine peak */
    CHECK_NEAR(sl, 0.0, 1e-12);
    CHECK_NEAR(rd_height(&r, RD_RIGHT, 11.0, &sl), 0.1, 1e-12);         /* haversine peak */
    CHECK_NEAR(rd_height(&r, RD_RIGHT, 10.5, &sl), 0.05, 1e-12);        /* haversine quarter */
    CHECK_NEAR(rd_height(&r, RD_LEFT, 10.5, &sl), 0.1 * sin(M_PI / 4), 1e-12);
    CHECK_NEAR(rd_height(&r, RD_LEFT, 20.5, &sl), 0.025, 1e-12);        /* ramp midway */
    CHECK_NEAR(rd_height(&r, RD_RIGHT, 25.0, &sl), 0.05, 1e-12);        /* step holds */
    CHECK_NEAR(rd_height(&r, RD_LEFT, 32.0, &sl), 0.05 + 0.2, 1e-12);   /* trapezoid top + step */
    for (double s = 9; s < 36; s += 0.001) { /* continuity */
        double a = rd_height(&r, RD_LEFT, s, &sl), c = rd_height(&r, RD_LEFT, s + 1e-7, &sl);
        CHECK(fabs(a - c) < 1e-6);
    }
    rd_road_free(&r);
    const char *csv = th_tmp("road.csv");
    FILE *f = fopen(csv, "w");
    fprintf(f, "distance_m,left_m,right_m\n0,0,0\n10,0.1,-0.1\n20,0.1,0\n");
    fclose(f);
    snprintf(d.csv_path, sizeof d.csv_path, "%s", csv);
    d.nbump = 0;
    CHECK(rd_road_init(&r, &d, err, sizeof err) == 0);
    CHECK_NEAR(rd_height(&r, RD_LEFT, 5, &sl), 0.05, 1e-12);
    CHECK_NEAR(sl, 0.01, 1e-12);
    CHECK_NEAR(rd_height(&r, RD_RIGHT, 15, &sl), -0.05, 1e-12);
    CHECK_NEAR(rd_height(&r, RD_LEFT, 50, &sl), 0.1, 1e-12);
    rd_road_free(&r);
    f = fopen(csv, "w");
    fprintf(f, "0,0,0\n10,0.1,0.1\n5,0,0\n");
    fclose(f);
    CHECK(rd_road_init(&r, &d, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "road.csv:3: distance 5 m is not greater") != NULL, "%s", err);
}

/* A measured profile in CSV that samples the analytic bump gives the same run (1 %). */
void test_csv_road_matches_bump(void) {
    const char *csv = th_tmp("bump_profile.csv");
    FILE *f = fopen(csv, "w");
    fprintf(f, "distance_m,left_m,right_m\n");
    for (int i = 0; i <= 4000; i++) {
        double s = 8.0 + i * 0.001, h = (s > 10 && s < 12) ? 0.1 * sin(M_PI * (s - 10) / 2) : 0.0;
        fprintf(f, "%.4f,%.9f,%.9f\n", s, h, h);
    }
    fclose(f);
    char cwd[900], cmd[2048], err[2048];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set bump.1.height_m=0 --set road.csv_file=%s/%s",
             th_tmp("csv_bump"), cwd, csv);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s", th_tmp("ana_bump"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    const char *keys[] = { "az_max_mps2", "pitch_max_deg", "defl_max_m" };
    for (int k = 0; k < 3; k++)
        CHECK_REL(th_json_number(th_tmp("csv_bump/summary.json"), keys[k]), th_json_number(th_tmp("ana_bump/summary.json"), keys[k]), 0.01);
}

/* docs/FILES.md is what `ihsim keys` prints: the key reference cannot drift from the parser. */
void test_docs_in_sync(void) {
    char err[256];
    CHECK(th_run("keys", err, sizeof err) == 0);
    CHECK_MSG(th_file_hash(th_tmp("last_stderr.txt.out")) == th_file_hash("docs/FILES.md"), "run make docs");
}

/* Every shipped suspension is what `ihsim size` makes of its design input. */
void test_size_all_shipped(void) {
    static const char *const names[] = { "U1", "U2", "U3", "U4", "U1bar", "U2bar", "U3bar", "U4bar", "C1", "C2", "C3", "C4",
                                         "C5", "C6", "C7", "C8", "C9", "C10", "C11", "C12", "C13", "C14", "C15", "C16",
                                         "C17", "C18" };
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char cmd[512], err[1024], out[64], ship[128];
        snprintf(out, sizeof out, "sized_%s.ini", names[i]);
        snprintf(cmd, sizeof cmd, "size models/designs/%s.ini -o %s", names[i], th_tmp(out));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(ship, sizeof ship, "models/suspensions/%s.ini", names[i]);
        CHECK_MSG(th_file_hash(th_tmp(out)) == th_file_hash(ship), "%s differs from ihsim size output (run make models)", ship);
    }
}

static double final(const char *dir, const char *col) {
    char p[1200];
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(p, &c) != 0) return NAN;
    double v = th_csv_at(&c, c.nrow - 1, th_csv_col(&c, col));
    th_csv_free(&c);
    return v;
}

static double at_time(const char *dir, const char *col, double t) {
    char p[1200];
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(p, &c) != 0) return NAN;
    int tc = th_csv_col(&c, "t_s"), k = th_csv_col(&c, col);
    double v = NAN;
    for (long r = 0; r < c.nrow; r++)
        if (th_csv_at(&c, r, tc) >= t - 1e-9) { v = th_csv_at(&c, r, k); break; }
    th_csv_free(&c);
    return v;
}

/* Relaxation lengths delay the lateral response but leave the steady state alone; a CSV handwheel
 * input equal to a table gives the same run; a pressure brake demand decelerates by gain x p. */
void test_relaxation_and_inputs(void) {
    char cmd[2048], err[2048];
    const char *base = "run scenarios/step_steer.ini --set steer.amplitude_deg=10 --set scenario.duration_s=8";
    snprintf(cmd, sizeof cmd, "%s -o %s", base, th_tmp("relax0"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "%s -o %s --set axle.front.relax_lat_m=1.5 --set axle.rear.relax_lat_m=1.5", base, th_tmp("relax1"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_REL(final(th_tmp("relax1"), "yaw_rate_dps"), final(th_tmp("relax0"), "yaw_rate_dps"), 0.005);
    CHECK(at_time(th_tmp("relax1"), "yaw_rate_dps", 1.1) < 0.8 * at_time(th_tmp("relax0"), "yaw_rate_dps", 1.1));
    /* table and CSV steering */
    const char *csv = th_tmp("steer.csv");
    FILE *f = fopen(csv, "w");
    fprintf(f, "t_s,handwheel_deg\n0,0\n1,0\n2,20\n6,20\n");
    fclose(f);
    char cwd[900];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set steer.input=table --set 'steer.table=0:0, 1:0, 2:20, 6:20'",
             th_tmp("steer_table"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set steer.input=csv --set steer.csv_file=%s/%s",
             th_tmp("steer_csv"), cwd, csv);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    /* the table's times are integrator stop times, the CSV's are not (the integrator steps over its
     * kinks): equal within the tolerances' effect on a peak (the default-tolerance test allows 1 %) */
    CHECK_REL(final(th_tmp("steer_csv"), "yaw_rate_dps"), final(th_tmp("steer_table"), "yaw_rate_dps"), 5e-3);
    CHECK_REL(at_time(th_tmp("steer_csv"), "delta_sw_deg", 1.5), 10.0, 1e-9);
    CHECK_REL(th_json_number(th_tmp("steer_csv/summary.json"), "roll_max_deg"),
              th_json_number(th_tmp("steer_table/summary.json"), "roll_max_deg"), 5e-3);
    /* pressure braking: 4 bar with gains 0.025 and 0.04 N m/Pa per wheel, no wheel lock */
    snprintf(cmd, sizeof cmd, "run scenarios/braking.ini -o %s --set brake.demand=pressure --set brake.pressure_Pa=4e5",
             th_tmp("brake_p"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    double F = 2 * (0.025 + 0.04) * 4e5 / 0.538, M = 13000 + 2 * 500 + 2 * 800;
    CHECK_REL(th_json_number(th_tmp("brake_p/summary.json"), "mean_decel_mps2"), F / M, 0.03);
}

/* ISO 2631-1 Wk: the weighting against the standard's Table 3 values, and the digital filter's
 * steady sine gain at a 2 ms sample interval (the bump trace's) against it. */
void test_iso2631_wk(void) {
    static const double f[] = { 0.5, 1, 2, 4, 8, 16, 31.5, 63 };
    static const double table[] = { 0.418, 0.482, 0.531, 0.967, 1.036, 0.768, 0.405, 0.186 }; /* ISO 2631-1 Table 3 */
    for (int i = 0; i < 8; i++) {
        CHECK_REL(wk_gain(f[i]), table[i], 0.005);
        if (f[i] > 20) continue;
        wk_filter w;
        double dt = 0.002, peak = 0;
        wk_init(&w, dt);
        int n = (int)(30.0 / (f[i] * dt)) + 10000;
        for (int k = 0; k < n; k++) {
            double y = wk_step(&w, sin(2 * M_PI * f[i] * k * dt));
            if (k > n / 2 && fabs(y) > peak) peak = fabs(y);
        }
        CHECK_REL(peak, table[i], 0.01);
    }
    char cmd[512], err[1024];
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s", th_tmp("wk_bump"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    double wk = th_json_number(th_tmp("wk_bump/summary.json"), "az_wk_rms_mps2"), rms = th_json_number(th_tmp("wk_bump/summary.json"), "az_rms_mps2");
    CHECK(wk > 0.3 * rms && wk < rms); /* the weighting takes energy away below 4 Hz and above 10 Hz */
}

/* ISO 8608 random road: the profile's variance equals the integral of the class's displacement PSD
 * Gd(n0) (n/n0)^-2 over 0.011..2.83 cycles/m, Gd(n0) = 256e-6 m^3 for class C (ISO 8608 Table 1);
 * one class up is 4x the variance; the same seed gives the same road. */
void test_iso8608_random_road(void) {
    def_road d;
    memset(&d, 0, sizeof d);
    d.csv_scale = 1.0;
    d.random_length_m = 5000;
    d.random_seed = 7;
    double var[2];
    for (int i = 0; i < 2; i++) {
        d.random_class = 3 + i; /* C, D */
        rd_road r;
        char err[256];
        CHECK(rd_road_init(&r, &d, err, sizeof err) == 0);
        double sum = 0, sum2 = 0, sl;
        long n = 0;
        for (double s = 0; s < 4990; s += 0.05, n++) {
            double z = rd_height(&r, RD_LEFT, s, &sl);
            sum += z;
            sum2 += z * z;
        }
        var[i] = sum2 / n - (sum / n) * (sum / n);
        rd_road_free(&r);
    }
    double theory = 256e-6 * 0.1 * 0.1 * (1 / 0.011 - 1 / 2.83);
    CHECK_REL(var[0], theory, 0.05);
    CHECK_REL(var[1], 4 * var[0], 1e-6);
    /* the scenario runs and gives a plausible weighted ride value, the same for the same seed */
    char cmd[512], err[1024];
    snprintf(cmd, sizeof cmd, "run scenarios/random_road.ini -o %s --set scenario.duration_s=5", th_tmp("rr1"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "run scenarios/random_road.ini -o %s --set scenario.duration_s=5", th_tmp("rr2"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(th_file_hash(th_tmp("rr1/trace.csv")) == th_file_hash(th_tmp("rr2/trace.csv")));
    double wk = th_json_number(th_tmp("rr1/summary.json"), "az_wk_rms_mps2");
    CHECK(wk > 0.05 && wk < 5.0);
}

/* random_length_m = L gives a road over the whole of 0..L (issue 21: it used to end 10 m short):
 * with the loader's default fades of 10 m, above 1 um from within 0.5 m of 0 to within 0.5 m of L,
 * flat outside, and full amplitude (no fade) from T to L - T. */
void test_random_road_length(void) {
    def_road d;
    memset(&d, 0, sizeof d);
    d.csv_scale = 1.0;
    d.random_class = 3;
    d.random_seed = 1;
    const double L = 2000, T = 10;
    d.random_length_m = L;
    d.random_taper_m = T;
    rd_road r;
    char err[256];
    CHECK(rd_road_init(&r, &d, err, sizeof err) == 0);
    double first = NAN, last = NAN, sl, outside = 0, tail2 = 0;
    long ntail = 0;
    for (double s = -20; s < L + 20; s += 0.01) {
        double z = rd_height(&r, RD_LEFT, s, &sl);
        if (fabs(z) > 1e-6) { if (isnan(first)) first = s; last = s; }
        if (s <= 0 || s >= L) outside = fmax(outside, fabs(z));
        if (s > L - 3 * T && s < L - T) { tail2 += z * z; ntail++; }
    }
    printf("  random road L = %g m: non-zero from %.2f to %.2f m, outside 0..L at most %.3g m\n", L, first, last, outside);
    CHECK(first < 0.5);
    CHECK(last > L - 0.5);
    CHECK(outside < 1e-6); /* the natural spline's ringing next to the flat samples: tens of nm */
    /* the stretch before the fade-out is the full-amplitude profile (class C: RMS of order mm) */
    CHECK(sqrt(tail2 / ntail) > 1e-3);
    rd_road_free(&r);
}

/* A splined profile (road.interpolation = spline) through samples of a sine 7 samples long: passes
 * through every sample, keeps slope continuous across the samples, and between them is within the
 * cubic-spline error bound (5/384) h^4 max|z''''| (de Boor, A Practical Guide to Splines, ch. IV)
 * away from the natural end conditions; the CSV default stays linear. */
void test_road_spline(void) {
    const char *csv = th_tmp("sine.csv");
    const double h = 0.05, lambda = 7 * h, A = 0.01, k = 2 * M_PI / lambda;
    FILE *f = fopen(csv, "w");
    CHECK(f != NULL);
    if (!f) return;
    fprintf(f, "distance_m,left_m,right_m\n");
    for (int i = 0; i <= 400; i++) fprintf(f, "%.17g,%.17g,%.17g\n", i * h, A * sin(k * i * h), 0.0);
    fclose(f);
    def_road d;
    memset(&d, 0, sizeof d);
    d.csv_scale = 1.0;
    snprintf(d.csv_path, sizeof d.csv_path, "%s", csv);
    rd_road lin, spl;
    char err[256];
    CHECK(rd_road_init(&lin, &d, err, sizeof err) == 0);
    d.interpolation = IH_INTERP_SPLINE;
    CHECK(rd_road_init(&spl, &d, err, sizeof err) == 0);
    double bound = 5.0 / 384.0 * pow(h, 4) * A * pow(k, 4), worst = 0, worst_lin = 0, sl, sr;
    for (int i = 40; i < 360; i++) {
        double s = i * h;
        CHECK_NEAR(rd_height(&spl, RD_LEFT, s, &sl), A * sin(k * s), 1e-15);
        rd_height(&spl, RD_LEFT, s - 1e-9, &sl);
        rd_height(&spl, RD_LEFT, s + 1e-9, &sr);
        CHECK_NEAR(sl, sr, 1e-6 * A * k);
        double m = s + 0.5 * h;
        worst = fmax(worst, fabs(rd_height(&spl, RD_LEFT, m, &sl) - A * sin(k * m)));
        worst_lin = fmax(worst_lin, fabs(rd_height(&lin, RD_LEFT, m, &sl) - A * sin(k * m)));
    }
    CHECK_MSG(worst <= bound, "spline error %g > bound %g", worst, bound);
    CHECK(worst_lin > 5 * worst); /* linear (the CSV default) is much worse: h^2 k^2 A / 8 */
    rd_road_free(&lin);
    rd_road_free(&spl);
}

/* Cavitation floor: chamber pressures never fall below p_cav. U1 over the bump cavitates in
 * rebound; at the default pressure tolerance and at 1e4 Pa it must still give the tight run's
 * peaks (a compliance raised near the floor instead held an overshot step far below it: at
 * 1000 Pa that model gave 31.9 instead of 10.3 m/s^2). */
void test_cavitation_floor(void) {
    char cmd[1024], err[2048];
    const char *runs[3] = { "cav_loose", "cav_tight", "cav_default" };
    const char *sets[3] = { "--set solver.atol_p_Pa=1e4",
                            "--set solver.rtol=1e-6 --set solver.atol_p_Pa=1 --set solver.atol_vel_mps=1e-7", "" };
    for (int i = 0; i < 3; i++) {
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set scenario.suspension=../models/suspensions/U1.ini %s",
                 th_tmp(runs[i]), sets[i]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    }
    char path[1100];
    snprintf(path, sizeof path, "%s/summary.json", th_tmp(runs[0]));
    double az0 = th_json_number(path, "az_max_mps2"), pitch0 = th_json_number(path, "pitch_max_deg");
    snprintf(path, sizeof path, "%s/summary.json", th_tmp(runs[2]));
    double az2 = th_json_number(path, "az_max_mps2"), pitch2 = th_json_number(path, "pitch_max_deg");
    snprintf(path, sizeof path, "%s/summary.json", th_tmp(runs[1]));
    CHECK_REL(az0, th_json_number(path, "az_max_mps2"), 0.01);
    CHECK_REL(pitch0, th_json_number(path, "pitch_max_deg"), 0.01);
    CHECK_REL(az2, th_json_number(path, "az_max_mps2"), 0.01);
    CHECK_REL(pitch2, th_json_number(path, "pitch_max_deg"), 0.01);
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp(runs[0]));
    th_csv c;
    CHECK(th_csv_read(path, &c) == 0);
    double pmin = 1e30;
    for (int j = 0; j < c.ncol; j++)
        if (!strncmp(c.names[j], "p_", 2))
            for (long r = 0; r < c.nrow; r++) pmin = fmin(pmin, th_csv_at(&c, r, j));
    th_csv_free(&c);
    const double pcav = -9.5e4; /* the shipped fluid.p_cav_Pa */
    CHECK_MSG(pmin >= pcav - 1e-6 && pmin < pcav + 1e3, "lowest chamber pressure %g Pa", pmin);
    /* and the summary says so (within 4 blend widths of the floor) */
    snprintf(path, sizeof path, "%s/summary.json", th_tmp(runs[2]));
    CHECK(th_json_number(path, "cavitation") == 1);
    CHECK(th_run("run scenarios/flat.ini -o build/test_tmp/cav_none --set scenario.duration_s=0.5", err, sizeof err) == 0);
    CHECK(th_json_number("build/test_tmp/cav_none/summary.json", "cavitation") == 0);
}

/* pipe_inertia_ratio_max against the closed form of a laminar pipe in sinusoidal flow: inertial
 * pressure (rho L / A) w Q0 over the Hagen-Poiseuille loss 128 mu L Q0 / (pi D^4), i.e.
 * rho w D^2 / (32 mu) whatever the length: C1 (D = 25 mm) with a 100x more viscous oil (its valves
 * and pipes stay laminar) on a 3 Hz antisymmetric sine road, inertance off (dQ/dt from the rows)
 * and on (from the state equation), within 3 %; no warning there, a warning above 1 (the bump). */
void test_pipe_inertia_ratio(void) {
    const double u = 40 / 3.6, f = 3.0, w = 2 * M_PI * f, amp = 2e-4 / f, T = 7.0, L = u * T + 20.0, mu = 3.0;
    const char *csv = th_tmp("pipe_sine.csv");
    FILE *fp = fopen(csv, "w");
    CHECK(fp != NULL);
    if (!fp) return;
    fprintf(fp, "distance_m,left_m,right_m\n");
    for (int i = 0; -10.0 + i * 0.01 < L; i++) {
        double s = -10.0 + i * 0.01, ramp = s <= 0 ? 0.0 : (s < u ? 0.5 * (1 - cos(M_PI * s / u)) : 1.0);
        double z = amp * ramp * sin(w * s / u);
        fprintf(fp, "%.6f,%.12e,%.12e\n", s, z, -z);
    }
    fclose(fp);
    char cwd[900], cmd[4096], err[2048];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    const double expect = 870.0 * w * 0.025 * 0.025 / (32.0 * mu); /* rho of C1's oil */
    for (int inert = 0; inert < 2; inert++) {
        const char *on = inert ? "true" : "false";
        snprintf(cmd, sizeof cmd, "run scenarios/flat.ini -o %s --set fluid.mu_Pa_s=%g --set road.csv_file=%s/%s "
                 "--set scenario.duration_s=%g --set output.step_s=0.001 --set solver.rtol=1e-7 --set solver.atol_p_Pa=0.1 "
                 "--set solver.atol_q_m3ps=1e-11 --set pipe.fl_1-rr_3.inertance=%s "
                 "--set pipe.fl_3-rr_1.inertance=%s --set pipe.fr_1-rl_3.inertance=%s --set pipe.fr_3-rl_1.inertance=%s",
                 th_tmp("pipe_ratio"), mu, cwd, csv, T, on, on, on, on);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        double r = th_json_number(th_tmp("pipe_ratio/summary.json"), "pipe_inertia_ratio_max");
        printf("  pipe inertia ratio, inertance %s: %.5g, closed form rho w D^2 / (32 mu) = %.5g\n", on, r, expect);
        CHECK_REL(r, expect, 0.03);
        CHECK(strstr(err, "pipe_inertia_ratio_max") == NULL);
    }
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s", th_tmp("pipe_ratio_bump"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    double r = th_json_number(th_tmp("pipe_ratio_bump/summary.json"), "pipe_inertia_ratio_max");
    CHECK(r > 1.0); /* inertia-dominated pipes, yet no warning: the forces hardly notice (test_pipe_inertia_warning) */
    FILE *js = fopen(th_tmp("pipe_ratio_bump/summary.json"), "r");
    char buf[1 << 16];
    size_t n = js ? fread(buf, 1, sizeof buf - 1, js) : 0;
    if (js) fclose(js);
    buf[n] = '\0';
    CHECK(strstr(buf, "\"fail_time_s\": null") != NULL); /* no sentinel for "no failure" */
}

/* The valid-range text of a number key agrees with in_range (src/io/ini.c): a key that must be
 * > 0 says "at least FLOOR" (0 is refused by the "> 0"), one >= 0 "0 or at least FLOOR", and one
 * that takes negative values "0 or at least FLOOR in size" (the floor is on |v|: x_m = -0.69 m of
 * the shipped 6x4 loads, though below FLOOR). m's floor 1e-9 (ihini_floor). */
void test_ini_range_text(void) {
    static const struct { double lo; unsigned flags; const char *want; } c[] = {
        { 0.0, IHINI_LO_OPEN, "> 0 and <= 5 m, at least 1e-09" },
        { 0.0, 0, ">= 0 and <= 5 m, 0 or at least 1e-09" },
        { -20.0, 0, ">= -20 and <= 5 m, 0 or at least 1e-09 in size" },
        { 1e-3, 0, ">= 0.001 and <= 5 m" },
    };
    CHECK_REL(ihini_floor("m"), 1e-9, 0);
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        ihini_key k = { .name = "x_m", .kind = IHINI_DOUBLE, .lo = c[i].lo, .hi = 5.0, .flags = c[i].flags, .unit = "m" };
        char buf[128];
        ihini_range_text(&k, buf, sizeof buf);
        CHECK_MSG(!strcmp(buf, c[i].want), "'%s', want '%s'", buf, c[i].want);
    }
    ih_vehicle_def v;
    CHECK_MSG(ih_vehicle_load("models/vehicles/truck_6x4.ini", NULL, 0, &v) == IH_OK && v.axle[1].x_m < 0, "%s", ih_last_error());
    ih_vehicle_def_release(&v);
}
