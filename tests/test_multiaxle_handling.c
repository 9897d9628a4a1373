/* The handling model with more than two axles (issue 22): a 6x4 rigid truck (steer axle and a
 * tandem drive bogie, tests/fixtures/truck_6x4*.ini) against the three-axle linear bicycle model,
 * its manoeuvres end to end (step steer, fishhook with its SIS pre-run, braking in a turn,
 * linearisation), oil conservation, byte-identical reruns, and the per-axle steer and drive keys'
 * refusals. */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "tyre/mf.h"

#define G 9.80665
#define D2R (M_PI / 180.0)
#define T6X4 "tests/fixtures/truck_6x4.ini"

static double last(const th_csv *c, const char *col) { return th_csv_at(c, c->nrow - 1, th_csv_col(c, col)); }

/* The linear bicycle model of a vehicle of n axles, axle i steered by g_i delta (g_0 = 1: delta is the
 * first axle's angle; a rear steer g_i < 0) (Winkler, "Simplified analysis of the steady-state turning
 * of complex vehicles", Vehicle System Dynamics 29, 1998; Gillespie, Fundamentals of Vehicle
 * Dynamics, sec. 6 on tandem axles): axle i at x_i ahead of the mass centre with cornering stiffness
 * C_i has the slip angle alpha_i = g_i delta - (v + x_i r)/u, so the force balance sum C_i alpha_i =
 * M a_y and the moment balance sum C_i x_i alpha_i = 0 give, with S_k = sum C_i x_i^k and D_k = sum
 * C_i g_i x_i^k, delta = L_eff r/u + K a_y: L_eff = (S0 S2 - S1^2) / (D1 S0 - D0 S1) (the effective
 * wheelbase: with the first axle alone steered, a tandem's scrub, its axles' slip angles differing
 * by their spread, lengthens it) and the understeer gradient K = -M S1 / (D1 S0 - D0 S1). For two
 * axles, the first steered, L_eff = L and K = W_f/(g C_f) - W_r/(g C_r). */
static void bicycle(int n, const double *x, const double *C, const double *g, double M, double *Leff, double *K) {
    double S0 = 0, S1 = 0, S2 = 0, D0 = 0, D1 = 0;
    for (int i = 0; i < n; i++) {
        S0 += C[i], S1 += C[i] * x[i], S2 += C[i] * x[i] * x[i];
        D0 += C[i] * g[i], D1 += C[i] * g[i] * x[i];
    }
    double den = D1 * S0 - D0 * S1;
    *Leff = (S0 * S2 - S1 * S1) / den;
    *K = -M * S1 / den;
}

/* The steady state of the 6x4's step steer at speed_kmh to the handwheel angle sw_deg: speed,
 * yaw rate, road-wheel steer (the handwheel over the ratio 20), lateral acceleration at the end of
 * 10 s, and the axles' static loads (the trimmed tyre loads of the first row, N). */
typedef struct steady { double u, r, delta, ay, W[3]; } steady;

static int steady_turn(double speed_kmh, double sw_deg, const char *set, const char *dir, steady *st) {
    char cmd[600], err[2048], path[600];
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_step.ini -o %s --set scenario.speed_kmh=%g --set steer.amplitude_deg=%g "
             "--set scenario.duration_s=10 %s", th_tmp(dir), speed_kmh, sw_deg, set);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp(dir));
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(!"trace readable"); return -1; }
    static const char *const fz[3] = { "fz_1l_N", "fz_2l_N", "fz_3l_N" };
    for (int a = 0; a < 3; a++) st->W[a] = 2 * th_csv_at(&c, 0, th_csv_col(&c, fz[a]));
    st->u = last(&c, "u_mps");
    st->r = last(&c, "yaw_rate_dps") * D2R;
    st->ay = last(&c, "ay_mps2");
    st->delta = last(&c, "delta_sw_deg") * D2R / 20.0;
    th_csv_free(&c);
    return 0;
}

/* A vehicle's data for the bicycle model (its file, as the step steer loads it with sets): axle
 * positions from the sprung CG, unsprung masses per wheel, tyres per wheel and tyre files; the
 * sprung mass. 0, or -1 after a failed check. */
typedef struct axles3 { double xs[3], mu[3], nt[3], ms; mf_tyre tyre[3]; } axles3;

static int axles_of(const char *const *sets, int nset, axles3 *d) {
    ih_model *m = NULL;
    CHECK_MSG(ih_model_load("tests/fixtures/truck_6x4_step.ini", sets, nset, &m) == IH_OK, "%s", ih_last_error());
    if (!m) return -1;
    const ih_vehicle_def *v = ih_model_vehicle(m);
    int rc = v->naxle == 3 ? 0 : -1;
    CHECK(rc == 0);
    for (int a = 0; a < 3 && rc == 0; a++) {
        char e2[256];
        d->xs[a] = v->axle[a].x_m, d->mu[a] = v->axle[a].unsprung_kg, d->nt[a] = (double)v->axle[a].tyres_per_wheel;
        rc = mf_read_tir(v->axle[a].tyre_file, &d->tyre[a], e2, sizeof e2);
        CHECK_MSG(rc == 0, "%s", e2);
    }
    d->ms = v->mass_kg;
    ih_model_free(m);
    return rc;
}

/* The steady-state yaw-rate gain and understeer gradient of a 6x4 (the step steer's vehicle, or
 * another through vsets: --set lines for steady_turn, sets[] the same for ih_model_load) at low
 * lateral acceleration against the three-axle bicycle model with each axle's cornering stiffness
 * from its .tir file at its static load (the trimmed tyre loads, as the two-axle
 * test_bicycle_model takes them), at 80 and 25 km/h: one speed fixes only L_eff + K u^2, two
 * separate the tandem's effective wheelbase from the understeer gradient. Tolerance 2 %: the
 * linear model leaves out the lateral load transfer (the cornering stiffness is concave in the
 * load), the drive slip of the bogie (combined slip), the wheels' lateral offsets in the slip
 * kinematics and the steer's cosine, each below 0.5 % at a_y < 0.05 g. With rear (rs) also the last
 * axle steered against the first at a third of its angle ([axle.3] steering_ratio = -60). */
static void understeer_check(const char *name, const char *vsets, const char *const *sets, int nset, int rear) {
    steady hi, lo, rs;
    char set_rs[700], d80[64], d25[64], drs[64];
    snprintf(d80, sizeof d80, "bicycle3_%s_80", name), snprintf(d25, sizeof d25, "bicycle3_%s_25", name);
    snprintf(drs, sizeof drs, "bicycle3_%s_rear", name);
    snprintf(set_rs, sizeof set_rs, "%s --set axle.3.steering_ratio=-60", vsets);
    axles3 d;
    if (axles_of(sets, nset, &d) != 0 || steady_turn(80, 4, vsets, d80, &hi) != 0 || steady_turn(25, 40, vsets, d25, &lo) != 0 ||
        (rear && steady_turn(80, 4, set_rs, drs, &rs) != 0))
        return;
    double M = d.ms, xc = 0;
    for (int a = 0; a < 3; a++) M += 2 * d.mu[a], xc += 2 * d.mu[a] * d.xs[a];
    xc /= M;
    double x[3], C[3], x2[2], C2[2];
    for (int a = 0; a < 3; a++) {
        x[a] = d.xs[a] - xc;
        C[a] = 2 * d.nt[a] * mf_cornering_stiffness(&d.tyre[a], hi.W[a] / (2 * d.nt[a]));
    }
    double Leff, K, L2, K2, Lrs, Krs;
    static const double front[3] = { 1, 0, 0 }, rear3[3] = { 1, 0, 20.0 / -60.0 };
    bicycle(3, x, C, front, M, &Leff, &K);
    bicycle(3, x, C, rear3, M, &Lrs, &Krs);
    /* the bogie lumped into one axle at its centre (no scrub): the two-axle model of the same tyres */
    x2[0] = x[0], C2[0] = C[0], x2[1] = 0.5 * (x[1] + x[2]), C2[1] = C[1] + C[2];
    bicycle(2, x2, C2, front, M, &L2, &K2);
    const steady *run[2] = { &hi, &lo };
    for (int k = 0; k < 2; k++) {
        const steady *s = run[k];
        double gain = s->r / s->delta, g3 = s->u / (Leff + K * s->u * s->u), g2 = s->u / (L2 + K2 * s->u * s->u);
        printf("  %s at %.1f m/s: a_y %.3f m/s^2, r/delta %.5f 1/s; three-axle bicycle %.5f (L_eff %.4f m, K %.5f "
               "rad/(m/s^2)), bogie lumped %.5f (L %.4f m, K %.5f)\n", name, s->u, s->ay, gain, g3, Leff, K, g2, L2, K2);
        CHECK(s->ay > 0.1 && s->ay < 0.05 * G);
        CHECK_REL(gain, g3, 0.02);
        if (k == 1) CHECK(fabs(g2 / gain - 1) > 0.04); /* the test tells the tandem's scrub at low speed */
    }
    /* the understeer gradient from the two speeds: delta u / r = L_eff + K u^2 */
    double q_hi = hi.delta * hi.u / hi.r, q_lo = lo.delta * lo.u / lo.r;
    double Kr = (q_hi - q_lo) / (hi.u * hi.u - lo.u * lo.u), Lr = q_lo - Kr * lo.u * lo.u;
    printf("  %s from the runs: L_eff %.4f m, K %.5f rad/(m/s^2)\n", name, Lr, Kr);
    CHECK_REL(Lr, Leff, 0.02);
    CHECK_REL(Kr, K, 0.05); /* a difference of two runs: their 0.1-0.5 % errors count twice, over a smaller K u^2 */
    if (!rear) return;
    double grs = rs.r / rs.delta, g3 = rs.u / (Lrs + Krs * rs.u * rs.u);
    printf("  %s with rear steer: r/delta %.5f 1/s, bicycle %.5f (L_eff %.4f m, K %.5f); without it %.5f\n", name, grs, g3, Lrs,
           Krs, hi.r / hi.delta);
    CHECK_REL(grs, g3, 0.02);
    CHECK(grs > 1.1 * hi.r / hi.delta); /* the counter-phase rear steer turns the truck more */
}

/* The test 6x4 (tests/fixtures/truck_6x4.ini), with and without rear steer, and the shipped one
 * (models/vehicles/truck_6x4.ini on its unconnected struts), each against its bicycle model. */
void test_six_by_four_understeer(void) {
    understeer_check("fixture", "", NULL, 0, 1);
    static const char *const shipped[2] = { "scenario.vehicle=../../models/vehicles/truck_6x4.ini",
                                            "scenario.suspension=../../models/suspensions/multiaxle/truck_6x4_unconnected.ini" };
    understeer_check("shipped", "--set scenario.vehicle=../../models/vehicles/truck_6x4.ini --set "
                     "scenario.suspension=../../models/suspensions/multiaxle/truck_6x4_unconnected.ini", shipped, 2, 0);
}

/* The run folder dir's summary.json figure key. */
static double figure(const char *dir, const char *key) {
    char path[600];
    snprintf(path, sizeof path, "%s/summary.json", th_tmp(dir));
    return th_json_number(path, key);
}

/* The trace of run folder dir read into c (0), a check failed if it cannot be. */
static int trace_of(const char *dir, th_csv *c) {
    char path[600];
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp(dir));
    int rc = th_csv_read(path, c);
    CHECK_MSG(rc == 0, "%s unreadable", path);
    return rc;
}

/* The 6x4's manoeuvres end to end (`ihsim run`): the fishhook with its SIS pre-run (A = 6.5 x the
 * SIS's 0.3 g angle), byte-identical when run again, oil kept; a 30 deg step steer whose bogie axles
 * share the drive equally (equal torque on equal radii: equal forces once the spins are steady, the
 * undriven steer axle near zero); braking in a turn whose brake torques are the demand shared by the
 * axles' static loads, 0.5 W_a / W M a R0 per wheel (M the whole mass); `ihsim linearize` of a
 * three-axle handling scenario names every station's spin and every axle's brake. */
void test_six_by_four_manoeuvres(void) {
    char cmd[640], err[2048];
    const char *dirs[2] = { "fishhook3_a", "fishhook3_b" };
    for (int k = 0; k < 2; k++) {
        snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_fishhook.ini -o %s", th_tmp(dirs[k]));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    }
    double sis = figure(dirs[0], "fishhook_sis_delta_sw_0p3g_deg");
    CHECK_MSG(sis > 10 && sis < 200, "SIS 0.3 g angle %g deg", sis);
    CHECK_REL(figure(dirs[0], "fishhook_amplitude_deg"), 6.5 * sis, 1e-6);
    CHECK(figure(dirs[0], "oil_mass_error_rel_max") < 1e-9);
    char pa[600], pb[600];
    snprintf(pa, sizeof pa, "%s/trace.csv", th_tmp(dirs[0]));
    snprintf(pb, sizeof pb, "%s/trace.csv", th_tmp(dirs[1]));
    CHECK_MSG(th_file_hash(pa) == th_file_hash(pb), "the fishhook's rerun differs");
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_step.ini -o %s", th_tmp("step3"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(figure("step3", "oil_mass_error_rel_max") < 1e-9);
    th_csv c;
    if (trace_of("step3", &c) == 0) {
        double f1 = last(&c, "fx_1l_N") + last(&c, "fx_1r_N"), f2 = last(&c, "fx_2l_N") + last(&c, "fx_2r_N");
        double f3 = last(&c, "fx_3l_N") + last(&c, "fx_3r_N");
        CHECK_MSG(f2 > 100 && fabs(f3 / f2 - 1) < 0.02 && fabs(f1) < 0.02 * f2, "fx per axle %g %g %g N", f1, f2, f3);
        CHECK(th_csv_col(&c, "brake_3_Nm") >= 0 && th_csv_col(&c, "brake_front_Nm") < 0);
        th_csv_free(&c);
    }
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_brake_turn.ini -o %s", th_tmp("brake3"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    if (trace_of("brake3", &c) == 0) {
        static const char *const fz[3] = { "fz_1l_N", "fz_2l_N", "fz_3l_N" }, *const bk[3] = { "brake_1_Nm", "brake_2_Nm", "brake_3_Nm" };
        double W[3], Wt = 0, M = 20000 + 2 * (500 + 800 + 800), R0[3];
        mf_tyre t;
        char e2[256];
        for (int a = 0; a < 3; a++) {
            CHECK(mf_read_tir(a ? "models/tyres/ihsim_drive_315_80R22_5.tir" : "models/tyres/ihsim_steer_315_80R22_5.tir", &t, e2, sizeof e2) == 0);
            R0[a] = t.R0;
            Wt += W[a] = 2 * th_csv_at(&c, 0, th_csv_col(&c, fz[a]));
        }
        for (int a = 0; a < 3; a++) /* 4 s after the demand: 13 brake lags of 0.3 s */
            CHECK_REL(last(&c, bk[a]), 0.5 * W[a] / Wt * M * 2.942 * R0[a], 1e-4);
        th_csv_free(&c);
    }
    snprintf(cmd, sizeof cmd, "linearize tests/fixtures/truck_6x4_step.ini -o %s", th_tmp("lin3.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    char *j = th_slurp(th_tmp("lin3.json"));
    CHECK(j && strstr(j, "\"omega_3r_radps\"") && strstr(j, "\"brake_3_Nm\"") && strstr(j, "\"zu_3r_m\""));
    free(j);
}

/* The per-axle steer and drive keys' refusals, each naming the file, line, key and valid range; a
 * two-axle brake share on three axles. */
void test_six_by_four_refusals(void) {
    static def_vehicle v;
    static const struct { const char *from, *to, *want; } bad[] = {
        { "x_m = 3.5\n", "x_m = 3.5\nsteering_ratio = 20\n", "truck_6x4.ini:21: [axle.1] steering_ratio: the first axle's ratio is [vehicle] steering_ratio" },
        { "x_m = -1.0\n", "x_m = -1.0\nsteering_ratio = 0.5\n", "[axle.2] steering_ratio = 0.5 (valid: 0 for an unsteered axle, or 1 to 100 in size" },
        { "x_m = -2.4\n", "x_m = -2.4\nsteering_ratio = -300\n", "[axle.3] steering_ratio = -300 is out of range (valid: >= -100 and <= 100" },
        { "brake_lag_s = 0.3\n", "brake_lag_s = 0.3\ndrive_axle = rear\n", "truck_6x4.ini:10: [vehicle] drive_axle and [axle.3] drive_share both say which axles drive (valid: one of them)" },
        { "x_m = 3.5\n", "x_m = 3.5\ndrive_share = -0.5\n", "[axle.1] drive_share = -0.5 is out of range (valid: >= 0 and <= 1" },
    };
    const char *p = th_tmp("truck_6x4.ini");
    for (size_t k = 0; k < sizeof bad / sizeof *bad; k++) {
        CHECK(th_copy_edit(T6X4, p, bad[k].from, bad[k].to) == 0);
        ih_status st = ih_vehicle_load_src(p, NULL, NULL, 0, &v);
        CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), bad[k].want), "%s: %s (want '%s')", bad[k].to, ih_last_error(), bad[k].want);
    }
    /* shares not summing to 1: the last axle's share is 0.4 */
    char *src = th_slurp(T6X4), *last_share = src ? strstr(strstr(src, "[axle.3]"), "drive_share = 0.5") : NULL;
    if (last_share) {
        last_share[strlen("drive_share = 0.")] = '4';
        FILE *f = fopen(p, "w");
        if (f) { fputs(src, f); fclose(f); }
        ih_status st = ih_vehicle_load_src(p, NULL, NULL, 0, &v);
        CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), "truck_6x4.ini:60: [axle.3] drive_share: the axles' drive shares sum to 0.9 "
                  "(valid: shares 0 to 1 summing to 1)"), "%s", ih_last_error());
    }
    free(src);
    /* the sum's tolerance is rounding's, not a loose one (r4 review): 1.0005 is refused, 1 + 1e-12 taken */
    static const char *const near_one[2] = { "axle.3.drive_share=0.5005", "axle.3.drive_share=0.500000000001" };
    for (int k = 0; k < 2; k++) {
        ih_status st = ih_vehicle_load_src(T6X4, NULL, &near_one[k], 1, &v);
        if (k == 0) CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), "drive shares sum to 1.0005 (valid: shares 0 to 1 summing to 1)"),
                              "%s", ih_last_error());
        else CHECK_MSG(st == IH_OK, "%s", ih_last_error());
    }
    char cmd[640], err[2048];
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_brake_turn.ini -o %s --set brake.front_share=0.4", th_tmp("brake3_share"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, "[brake] front_share = 0.4 is a two-axle share and") &&
              strstr(err, "truck_6x4.ini has 3 axles (valid: leave it out"), "%s", err);
}

/* The whole vehicle's moment balance in a steady manoeuvre (r4 review), independent of how the
 * model shares the transfer out: the changes of the tyre loads from the trim, dW_a per axle,
 * balance the inertial forces at the mass heights and the weight on the displaced CG (Gillespie,
 * Fundamentals of Vehicle Dynamics, eq. 2-5 and 8-3): in braking sum dW_a x_a = (m_s h_cg + 2 sum
 * m_u,a R_a) |a_x| + m_s g h_cg |dtheta| (pitch centre at the ground); in a steady turn with every
 * roll centre at h_rc, sum (W_l - W_r)_a t_a / 2 = (m_s h_cg + 2 sum m_u,a R_a) |a_y| + m_s g
 * (h_cg - h_rc) |dphi|. Within 1 %: the wheels' spin inertia and the steer's cosine are left out. */
void test_six_by_four_moment_balance(void) {
    static const double x[3] = { 3.5, -1.0, -2.4 }, tr[3] = { 2.05, 1.85, 1.85 }, mu[3] = { 500, 800, 800 };
    static const char *const fzl[3] = { "fz_1l_N", "fz_2l_N", "fz_3l_N" }, *const fzr[3] = { "fz_1r_N", "fz_2r_N", "fz_3r_N" };
    const double ms = 20000, h = 1.7, hrc = 0.8;
    double R[3];
    mf_tyre t;
    char e2[256], cmd[700], err[2048];
    for (int a = 0; a < 3; a++) {
        CHECK(mf_read_tir(a ? "models/tyres/ihsim_drive_315_80R22_5.tir" : "models/tyres/ihsim_steer_315_80R22_5.tir", &t, e2, sizeof e2) == 0);
        R[a] = t.R0;
    }
    double inert = ms * h;
    for (int a = 0; a < 3; a++) inert += 2 * mu[a] * R[a];
    th_csv c;
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_brake_turn.ini -o %s --set 'steer.table=0:0, 1:0'", th_tmp("balance_brake"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    if (trace_of("balance_brake", &c) == 0) {
        double mom = 0;
        for (int a = 0; a < 3; a++)
            mom += x[a] * (last(&c, fzl[a]) + last(&c, fzr[a]) - th_csv_at(&c, 0, th_csv_col(&c, fzl[a])) - th_csv_at(&c, 0, th_csv_col(&c, fzr[a])));
        double ax = last(&c, "ax_mps2"), dth = (last(&c, "pitch_deg") - th_csv_at(&c, 0, th_csv_col(&c, "pitch_deg"))) * D2R;
        printf("  braking at %.3f m/s^2: sum dW x %.1f N m, balance %.1f N m\n", ax, mom, inert * fabs(ax) + ms * G * h * fabs(dth));
        CHECK(ax < -2.5);
        CHECK_REL(mom, inert * fabs(ax) + ms * G * h * fabs(dth), 0.01);
        th_csv_free(&c);
    }
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_step.ini -o %s --set axle.1.roll_centre_height_m=%g --set steer.amplitude_deg=40 "
             "--set scenario.duration_s=8", th_tmp("balance_turn"), hrc);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    if (trace_of("balance_turn", &c) == 0) {
        double mom = 0;
        for (int a = 0; a < 3; a++) mom += 0.5 * tr[a] * (last(&c, fzl[a]) - last(&c, fzr[a]));
        double ay = last(&c, "ay_mps2"), dph = (last(&c, "roll_deg") - th_csv_at(&c, 0, th_csv_col(&c, "roll_deg"))) * D2R;
        printf("  turning at %.3f m/s^2: sum dW t/2 %.1f N m, balance %.1f N m\n", ay, mom, inert * fabs(ay) + ms * G * (h - hrc) * fabs(dph));
        CHECK(fabs(ay) > 1.5);
        CHECK_REL(fabs(mom), inert * fabs(ay) + ms * G * (h - hrc) * fabs(dph), 0.01);
        th_csv_free(&c);
    }
    /* roll centres 0.3, 0.8, 0.8 m: the struts' and the roll centres' shares of m_s h_cg a_y still add
     * up to it, the roll axis lying between the lowest and the highest centre */
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_step.ini -o %s --set axle.1.roll_centre_height_m=0.3 "
             "--set steer.amplitude_deg=40 --set scenario.duration_s=8", th_tmp("balance_turn_rc"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    if (trace_of("balance_turn_rc", &c) == 0) {
        double mom = 0;
        for (int a = 0; a < 3; a++) mom += 0.5 * tr[a] * (last(&c, fzl[a]) - last(&c, fzr[a]));
        double ay = last(&c, "ay_mps2"), dph = (last(&c, "roll_deg") - th_csv_at(&c, 0, th_csv_col(&c, "roll_deg"))) * D2R;
        double lo = inert * fabs(ay) + ms * G * (h - 0.8) * fabs(dph), hi = inert * fabs(ay) + ms * G * (h - 0.3) * fabs(dph);
        printf("  turning at %.3f m/s^2, roll centres 0.3, 0.8, 0.8 m: sum dW t/2 %.1f N m, balance %.1f .. %.1f N m\n", ay,
               mom, lo, hi);
        CHECK(fabs(ay) > 1.5);
        CHECK_MSG(fabs(mom) > 0.995 * lo && fabs(mom) < 1.005 * hi, "%g outside %g .. %g", fabs(mom), lo, hi);
        th_csv_free(&c);
    }
}

/* Drive without shares on three axles (r4 review): [vehicle] drive_axle = rear drives the last
 * axle alone (front: the first); the trace's drive_Nm is the torque on a wheel of the most driven
 * axle, at steady speed its tyre's fx times the rolling radius (within 3 %: R0 against the loaded
 * rolling radius). */
void test_six_by_four_drive_axle(void) {
    char *src = th_slurp(T6X4), cmd[PATH_MAX + 200], err[2048];
    if (!src) { CHECK(!"fixture readable"); return; }
    for (char *p; (p = strstr(src, "drive_share = 0.5\n"));) memmove(p, p + strlen("drive_share = 0.5\n"), strlen(p + strlen("drive_share = 0.5\n")) + 1);
    /* the copy lives in the test folder (build/test_tmp, build/asan/test_tmp, ...): its tyre files
     * by absolute path, not the fixture's ../../models/tyres/ */
    char tyres[PATH_MAX], *abs_src = NULL;
    const char *rel = "../../models/tyres/";
    if (!realpath("models/tyres", tyres) || !(abs_src = malloc(strlen(src) * 2 + 8 * PATH_MAX))) {
        CHECK(!"models/tyres");
        free(src);
        free(abs_src);
        return;
    }
    abs_src[0] = '\0';
    for (const char *p = src, *q; *p; p = q + strlen(rel)) {
        if (!(q = strstr(p, rel))) { strcat(abs_src, p); break; }
        strncat(abs_src, p, (size_t)(q - p));
        strcat(abs_src, tyres);
        strcat(abs_src, "/");
    }
    free(src);
    src = abs_src;
    static const struct { const char *axle; int driven; } k[2] = { { "rear", 2 }, { "front", 0 } };
    for (int i = 0; i < 2; i++) {
        char path[PATH_MAX + 32], body[64], dir[64];
        char abs_tmp[PATH_MAX];
        if (!realpath(th_tmp("."), abs_tmp)) { CHECK(!"test folder"); break; }
        snprintf(path, sizeof path, "%s/%s", abs_tmp, i ? "truck_6x4_fwd.ini" : "truck_6x4_rwd.ini");
        snprintf(body, sizeof body, "brake_lag_s = 0.3\ndrive_axle = %s\n", k[i].axle);
        char *s2 = malloc(strlen(src) + 64), *q = strstr(src, "brake_lag_s = 0.3\n");
        if (!s2 || !q) { CHECK(!"edit"); free(s2); break; }
        snprintf(s2, strlen(src) + 64, "%.*s%s%s", (int)(q - src), src, body, q + strlen("brake_lag_s = 0.3\n"));
        FILE *f = fopen(path, "w");
        if (f) { fputs(s2, f); fclose(f); }
        free(s2);
        snprintf(dir, sizeof dir, "drive3_%s", k[i].axle);
        snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_step.ini -o %s --set scenario.vehicle=%s", th_tmp(dir), path);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        th_csv c;
        if (trace_of(dir, &c) != 0) continue;
        double fx[3];
        static const char *const l[3] = { "fx_1l_N", "fx_2l_N", "fx_3l_N" }, *const r[3] = { "fx_1r_N", "fx_2r_N", "fx_3r_N" };
        for (int a = 0; a < 3; a++) fx[a] = last(&c, l[a]) + last(&c, r[a]);
        int d = k[i].driven;
        CHECK_MSG(fx[d] > 100, "drive_axle %s: fx per axle %g %g %g N", k[i].axle, fx[0], fx[1], fx[2]);
        for (int a = 0; a < 3; a++)
            if (a != d) CHECK_MSG(fabs(fx[a]) < 0.05 * fx[d], "drive_axle %s: fx per axle %g %g %g N", k[i].axle, fx[0], fx[1], fx[2]);
        mf_tyre t;
        char e2[256];
        CHECK(mf_read_tir(d ? "models/tyres/ihsim_drive_315_80R22_5.tir" : "models/tyres/ihsim_steer_315_80R22_5.tir", &t, e2, sizeof e2) == 0);
        CHECK_REL(last(&c, "drive_Nm"), 0.5 * fx[d] * t.R0, 0.03);
        th_csv_free(&c);
    }
    /* the shipped shares 0.5, 0.5 on the bogie: drive_Nm is a bogie wheel's torque */
    snprintf(cmd, sizeof cmd, "run tests/fixtures/truck_6x4_step.ini -o %s", th_tmp("drive3_bogie"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    if (trace_of("drive3_bogie", &c) == 0) {
        mf_tyre t;
        char e2[256];
        CHECK(mf_read_tir("models/tyres/ihsim_drive_315_80R22_5.tir", &t, e2, sizeof e2) == 0);
        CHECK_REL(last(&c, "drive_Nm"), 0.5 * (last(&c, "fx_2l_N") + last(&c, "fx_2r_N")) * t.R0, 0.03);
        th_csv_free(&c);
    }
    free(src);
}
