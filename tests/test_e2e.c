/* End-to-end tests through the CLI on the shipped files: physics against closed forms, solver
 * convergence, events, determinism and every bad-input class. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"

static double col_absmax(const th_csv *c, const char *name, long from) {
    int k = th_csv_col(c, name);
    double m = 0.0;
    for (long r = from; r < c->nrow; r++)
        if (fabs(th_csv_at(c, r, k)) > m) m = fabs(th_csv_at(c, r, k));
    return k < 0 ? NAN : m;
}

/* Flat road: the trimmed vehicle stays at rest. */
void test_flat_road_at_rest(void) {
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/flat.ini -o %s", th_tmp("flat"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("flat/trace.csv"), &c) == 0);
    CHECK(c.nrow > 900);
    CHECK(col_absmax(&c, "az_mps2", 0) < 1e-3);
    CHECK(col_absmax(&c, "roll_acc_radps2", 0) < 1e-3);
    CHECK(col_absmax(&c, "pitch_acc_radps2", 0) < 1e-3);
    CHECK(col_absmax(&c, "z_m", 0) < 1e-6);
    th_csv_free(&c);
}

/* Mean period from upward zero crossings of x - mean(x) over rows [from, nrow). */
static double crossing_period(const th_csv *c, int tcol, int xcol, long from) {
    double mean = 0.0;
    for (long r = from; r < c->nrow; r++) mean += th_csv_at(c, r, xcol);
    mean /= (double)(c->nrow - from);
    double first = -1, last = -1;
    int n = 0;
    for (long r = from + 1; r < c->nrow; r++) {
        double a = th_csv_at(c, r - 1, xcol) - mean, b = th_csv_at(c, r, xcol) - mean;
        if (a < 0 && b >= 0) {
            double t0 = th_csv_at(c, r - 1, tcol), t1 = th_csv_at(c, r, tcol);
            double t = t0 + (t1 - t0) * (-a) / (b - a);
            if (first < 0) first = t;
            else n++;
            last = t;
        }
    }
    return n > 0 ? (last - first) / n : NAN;
}

/* U1 small-amplitude bounce frequency against sqrt(k/m)/(2 pi), k = n p0_abs A2^2 / V40 per
 * strut (paper Eq. 4 linearised at x = 0). The test makes the paper's assumptions explicit:
 * nearly rigid tyres, a 2 mm step and bleeds opened 10x, so that the valves' turbulent force at the
 * struts' speeds is about 1 % of the springs' and only the gas springs set the period. */
void test_u1_bounce_frequency(void) {
    def_suspension s;
    def_vehicle v;
    CHECK(ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &s) == IH_OK);
    CHECK(ih_vehicle_load_src("models/vehicles/truck_2axle.ini", NULL, NULL, 0, &v) == IH_OK);
    double k = 0.0;
    for (int c = 0; c < T_NS; c++) {
        const ih_strut_def *t = &s.strut[c];
        double A2 = t->A1_m2 - t->A3_m2;
        k += s.fluid.gas_n * (t->p0_Pa + IH_PATM_PA) * A2 * A2 / t->V40_m3;
    }
    double f_closed = sqrt(k / v.mass_kg) / (2 * M_PI);
    char cmd[2048], err[2048], bleeds[512] = "";
    for (int c = 0; c < T_NS; c++) /* valves opened 10x: their force at the step's speeds ~1 % of the springs' */
        snprintf(bleeds + strlen(bleeds), sizeof bleeds - strlen(bleeds), " --set strut.%s.a12_bleed_m2=%.9g",
                 ih_corner_name[c], 10 * s.strut[c].a12.bleed_m2);
    snprintf(cmd, sizeof cmd,
             "run scenarios/bump.ini -o %s --set scenario.suspension=../models/suspensions/U1.ini "
             "--set bump.1.shape=ramp_step --set bump.1.height_m=0.002 --set bump.1.length_m=0.05 "
             "--set scenario.duration_s=8 --set axle.front.tyre_k_N_per_m=1e9 --set axle.rear.tyre_k_N_per_m=1e9 "
             "--set solver.max_step_s=0.002 %s",
             th_tmp("u1_freq"), bleeds);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("u1_freq/trace.csv"), &c) == 0);
    long from = (long)(c.nrow * 0.3); /* after both axles have passed the step (at 0.9 s and 1.35 s) */
    double T = crossing_period(&c, th_csv_col(&c, "t_s"), th_csv_col(&c, "z_m"), from);
    CHECK_REL(1.0 / T, f_closed, 0.02);
    CHECK_REL(f_closed, 1.5, 0.02); /* the file was sized for 1.5 Hz */
    th_csv_free(&c);
}

/* Peak body acceleration on bump.ini converges as the tolerances tighten. */
void test_bump_convergence(void) {
    char cmd[1024], err[2048];
    double peak[2];
    const char *rt[2] = { "1e-4", "1e-6" };
    for (int i = 0; i < 2; i++) {
        char dir[64];
        snprintf(dir, sizeof dir, "bump_rtol_%d", i);
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set solver.rtol=%s --set solver.atol_p_Pa=%s",
                 th_tmp(dir), rt[i], i ? "1" : "100");
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char path[1100];
        snprintf(path, sizeof path, "%s/summary.json", th_tmp(dir));
        peak[i] = th_json_number(path, "az_max_mps2");
    }
    CHECK(peak[1] > 1.0);
    CHECK_REL(peak[0], peak[1], 0.01);
}

/* The rear wheels see the profile one wheelbase later; a left-track bump rolls the body. */
void test_road_delay_and_track(void) {
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s", th_tmp("bump_left"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("bump_left/trace.csv"), &c) == 0);
    int t = th_csv_col(&c, "t_s"), fl = th_csv_col(&c, "road_fl_m"), rl = th_csv_col(&c, "road_rl_m");
    long rfl = 0, rrl = 0;
    for (long r = 0; r < c.nrow; r++) {
        if (th_csv_at(&c, r, fl) > th_csv_at(&c, rfl, fl)) rfl = r;
        if (th_csv_at(&c, r, rl) > th_csv_at(&c, rrl, rl)) rrl = r;
    }
    double wheelbase = 3.265 + 1.735, u = 40.0 / 3.6;
    CHECK_NEAR(th_csv_at(&c, rrl, t) - th_csv_at(&c, rfl, t), wheelbase / u, 0.0011);
    CHECK_NEAR(th_csv_at(&c, rfl, fl), 0.1, 1e-4); /* half-sine peak height */
    CHECK(col_absmax(&c, "road_fr_m", 0) == 0.0);
    CHECK(col_absmax(&c, "roll_deg", 0) > 0.1);
    th_csv_free(&c);
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s", th_tmp("bump_both"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    /* both tracks: no roll beyond numerical noise. At the default tolerances the lightly damped roll
     * mode (valves laminar at vanishing amplitude, damping ratio 0.003) carries the solver's noise,
     * ~1e-3 deg (1 % of the one-sided bump's roll above); at rtol 1e-6 and 1 Pa it is 1e-6 deg. */
    CHECK(th_json_number(th_tmp("bump_both/summary.json"), "roll_max_deg") < 3e-3);
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set solver.rtol=1e-6 --set solver.atol_p_Pa=1", th_tmp("bump_both_tight"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(th_json_number(th_tmp("bump_both_tight/summary.json"), "roll_max_deg") < 1e-5);
}

/* Lift-off events are found by root finding and agree with the tyre loads in the trace. */
void test_events_and_lift(void) {
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s", th_tmp("bump_events"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    const char *sum = th_tmp("bump_events/summary.json");
    double lift = th_json_number(sum, "wheel_lift"), n = th_json_number(sum, "events_total");
    th_csv c;
    CHECK(th_csv_read(th_tmp("bump_events/trace.csv"), &c) == 0);
    double fzmin = 1e30;
    const char *cols[] = { "fz_fl_N", "fz_fr_N", "fz_rl_N", "fz_rr_N" };
    for (int k = 0; k < 4; k++) {
        int j = th_csv_col(&c, cols[k]);
        for (long r = 0; r < c.nrow; r++)
            if (th_csv_at(&c, r, j) < fzmin) fzmin = th_csv_at(&c, r, j);
    }
    CHECK(fzmin >= 0.0);
    CHECK((lift == 1.0) == (fzmin == 0.0));
    if (lift == 1.0) CHECK(n >= 2);
    th_csv_free(&c);
}

/* Same inputs, byte-identical trace. */
void test_determinism(void) {
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s", th_tmp("bump_left_2"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    unsigned long long a = th_file_hash(th_tmp("bump_left/trace.csv")), b = th_file_hash(th_tmp("bump_left_2/trace.csv"));
    CHECK(a != 0 && a == b);
}

/* A solver failure exits 1, says when and which state, and keeps the trace up to it. The first
 * case asks for an unreachable accuracy (CVODE's error test fails at the first bump edge; at rest
 * the pressures' tolerance is atol_p alone, 1e-5 Pa, reachable there), the
 * second hits the run's step limit. */
void test_solver_failure_keeps_trace(void) {
    char cmd[1024], err[4096];
    snprintf(cmd, sizeof cmd,
             "run scenarios/bump.ini -o %s --set solver.rtol=1e-12 --set solver.atol_p_Pa=1e-5 "
             "--set solver.atol_pos_m=1e-15 --set solver.atol_vel_mps=1e-15", th_tmp("fail"));
    CHECK(th_run(cmd, err, sizeof err) == 1);
    CHECK_MSG(strstr(err, "ihsim: solver failure at t = 0.9") != NULL, "%s", err);
    CHECK_MSG(strstr(err, "largest local error in ") != NULL, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("fail/trace.csv"), &c) == 0);
    CHECK(c.nrow >= 450 && c.nrow < 2000); /* rows up to 0.9 s at 2 ms */
    th_csv_free(&c);
    CHECK_NEAR(th_json_number(th_tmp("fail/summary.json"), "fail_time_s"), 0.9, 1e-3);
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set solver.max_steps=300", th_tmp("fail2"));
    CHECK(th_run(cmd, err, sizeof err) == 1);
    CHECK_MSG(strstr(err, "step limit solver.max_steps = 300 reached") != NULL, "%s", err);
}

typedef struct bad_case {
    const char *what, *file, *from, *to, *expect;
} bad_case;

/* Every bad-input class: exit 2 and one "FILE:LINE: ..." message naming the key and range. */
void test_bad_inputs(void) {
    static const bad_case cases[] = {
        { "unknown section", "vehicle", "[body]", "[bodyy]", "unknown section [bodyy]" },
        { "unknown key", "vehicle", "mass_kg = 13000", "mas_kg = 13000", "unknown key 'mas_kg'" },
        { "missing key", "vehicle", "mass_kg = 13000", "; no mass", "missing required key 'mass_kg'" },
        { "not a number", "vehicle", "mass_kg = 13000", "mass_kg = heavy", "is not a number (valid: > 0" },
        { "negative mass", "vehicle", "mass_kg = 13000", "mass_kg = -5", "out of range (valid: > 0" },
        { "A3 >= A1", "suspension", "A3_m2 = ", "A3_m2 = 0.01 ; ", "A3_m2 = 0.01 must be less than A1_m2" },
        { "zero pipe diameter", "suspension", "diameter_m = ", "diameter_m = 0 ; ", "diameter_m = 0 is out of range" },
        { "oil to gas pipe", "suspension", "to = rr.3", "to = rr.4", "a pipe joins oil to oil or gas to gas" },
        { "missing file", "scenario", "bad_vehicle.ini", "nothere.ini", "cannot open" },
        { "bad enum", "suspension", "type = B", "type = Q", "is not valid (valid: one of: B A)" },
        { "duplicate key", "vehicle", "mass_kg = 13000", "mass_kg = 13000\nmass_kg = 14000", "mass_kg is set twice (first at line" },
        { "unterminated section", "vehicle", "[axle.rear]", "[axle.rear", "section header without ']'" },
        { "too small bore", "suspension", "V10_m3 = ", "V10_m3 = 1e-6 ; ", "V10_m3 = 1e-06 m^3 must exceed A1_m2 x (bump_stop_m" },
        { "trace too long", "scenario", "step_s = 0.002", "step_s = 1e-9", "valid: at most 1e7 rows" },
    };
    char dst_v[1100], dst_s[1100], dst_c[1100], cmd[4096], err[4096];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const bad_case *b = &cases[i];
        snprintf(dst_v, sizeof dst_v, "%s", th_tmp("bad_vehicle.ini"));
        snprintf(dst_s, sizeof dst_s, "%s", th_tmp("bad_suspension.ini"));
        snprintf(dst_c, sizeof dst_c, "%s", th_tmp("bad_scenario.ini"));
        int v = !strcmp(b->file, "vehicle"), s = !strcmp(b->file, "suspension");
        /* the copy lives elsewhere: point its tyre files back at models/tyres */
        char cwd[900], tyres[1000], tmpv[1100];
        CHECK(getcwd(cwd, sizeof cwd) != NULL);
        snprintf(tyres, sizeof tyres, "tyre_file = %s/models/tyres/", cwd);
        snprintf(tmpv, sizeof tmpv, "%s", th_tmp("bad_vehicle_t1.ini"));
        CHECK(th_copy_edit("models/vehicles/truck_2axle.ini", tmpv, "tyre_file = ../tyres/", tyres) == 0);
        CHECK(th_copy_edit(tmpv, th_tmp("bad_vehicle_t2.ini"), "tyre_file = ../tyres/", tyres) == 0);
        CHECK(th_copy_edit(th_tmp("bad_vehicle_t2.ini"), dst_v, v ? b->from : NULL, b->to) == 0);
        CHECK(th_copy_edit("models/suspensions/C1.ini", dst_s, s ? b->from : NULL, b->to) == 0);
        CHECK(th_copy_edit("scenarios/bump.ini", dst_c, "../models/vehicles/truck_2axle.ini", "bad_vehicle.ini") == 0);
        char tmp[1100];
        snprintf(tmp, sizeof tmp, "%s", th_tmp("bad_scenario2.ini"));
        CHECK(th_copy_edit(dst_c, tmp, "../models/suspensions/C1.ini", "bad_suspension.ini") == 0);
        if (!strcmp(b->file, "scenario")) CHECK(th_copy_edit(tmp, dst_c, b->from, b->to) == 0);
        else CHECK(th_copy_edit(tmp, dst_c, NULL, NULL) == 0);
        snprintf(cmd, sizeof cmd, "run %s -o %s", dst_c, th_tmp("bad_out"));
        int rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 2, "%s: exit %d, %s", b->what, rc, err);
        CHECK_MSG(strstr(err, b->expect) != NULL, "%s: message '%s'", b->what, err);
        const char *file = v ? "bad_vehicle.ini:" : s ? "bad_suspension.ini:" : "bad_scenario.ini:";
        const char *at = strstr(err, file);
        CHECK_MSG(at && at[strlen(file)] >= '1' && at[strlen(file)] <= '9', "%s: no FILE:LINE in '%s'", b->what, err);
        int lines = 0;
        for (const char *p = err; *p; p++) lines += *p == '\n';
        CHECK_MSG(lines == 1, "%s: %d lines of message", b->what, lines);
    }
    /* a bad --set is reported too, and leaves an earlier complete output untouched */
    unsigned long long before = th_file_hash(th_tmp("flat/trace.csv"));
    snprintf(cmd, sizeof cmd, "run scenarios/flat.ini -o %s --set body.mass_kg=-1", th_tmp("flat"));
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "--set: [body] mass_kg = -1 is out of range") != NULL, "%s", err);
    CHECK(th_file_hash(th_tmp("flat/trace.csv")) == before);
}

/* [output] trace = false: trace.csv holds the column names only, and summary.json every metric
 * as with the trace (the same values, and the same solver statistics: rows are still observed). */
void test_trace_off_keeps_metrics(void) {
    char cmd[2600], err[2048], a[1200], b[1200];
    static const char *const runs[2] = { "scenarios/bump.ini", "scenarios/fishhook.ini --set steer.amplitude_deg=300" };
    for (int i = 0; i < 2; i++) {
        snprintf(cmd, sizeof cmd, "run %s -o %s", runs[i], th_tmp("trace_on"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(cmd, sizeof cmd, "run %s -o %s --set output.trace=false", runs[i], th_tmp("trace_off"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(a, sizeof a, "%s/trace.csv", th_tmp("trace_on"));
        snprintf(b, sizeof b, "%s/trace.csv", th_tmp("trace_off"));
        th_csv on;
        CHECK(th_csv_read(a, &on) == 0 && on.nrow > 100);
        th_csv_free(&on);
        /* the file without the trace is the header line of the one with it */
        snprintf(cmd, sizeof cmd, "head -n 1 '%s' | cmp -s - '%s'", a, b);
        CHECK_MSG(system(cmd) == 0, "%s", cmd);
        static const char *const keys[] = { "az_max_mps2", "az_rms_mps2", "az_wk_rms_mps2", "defl_max_m", "defl_min_m", "fz_min_N",
                                             "pipe_reynolds_max", "oil_mass_error_rel_max", "roll_max_deg", "ltr_max", "steps",
                                             "rhs_evals", "rows" };
        snprintf(a, sizeof a, "%s/summary.json", th_tmp("trace_on"));
        snprintf(b, sizeof b, "%s/summary.json", th_tmp("trace_off"));
        for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
            double x = th_json_number(a, keys[k]), y = th_json_number(b, keys[k]);
            CHECK_MSG((isnan(x) && isnan(y)) || x == y, "%s: %s %.9g with the trace, %.9g without", runs[i], keys[k], x, y);
        }
    }
}
