/* The linear model (analysis/linear.c) against independent references: the two-mass quarter car
 * in closed form, ihsim's own time domain with small sine road inputs, and the time-domain random
 * road against the spectral RMS of the equivalent linearisation. (SciPy reading the export is in
 * python/tests/test_linear.py.) */
#include <complex.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/iso2631.h"
#include "analysis/linear.h"
#include "analysis/modes.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "io/model_files.h"
#include "run/run_internal.h"

static sim *load_scn(const char *scenario, const char *const *sets, int nset, double **y0) {
    ih_model *m = NULL;
    if (ih_model_load(scenario, sets, nset, &m) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); return NULL; }
    sim *S = calloc(1, sizeof *S);
    int ok = sim_init(S, run_model_veh(m), run_model_susp(m), run_model_scn(m)) == 0;
    ih_model_free(m);
    *y0 = ok ? calloc((size_t)S->L.n, sizeof **y0) : NULL;
    if (!ok || sim_trim(S, *y0) != 0) { CHECK_MSG(0, "%s", ih_last_error()); free(S); free(*y0); return NULL; }
    return S;
}

static void unload(sim *S, double *y0) {
    if (S) sim_free(S);
    free(S);
    free(y0);
}

/* A symmetric vehicle (lf = lr, both axles alike, every strut U1's front strut, each corner
 * carrying its design load) shaken at all four wheels at once moves in bounce only: a quarter car
 * of a quarter of the body on one wheel. Its strut, linearised: oil of capacitance c1 = V13 / beta
 * in the bore and annulus (one node: a13 is open), the gas c2 = V40 / (n p_abs), the bleed's
 * laminar conductance G = 2 delta^2 a D_h / mu between them (Merritt 3.3), so the strut's
 * impedance is K(s) = (A_e^2 / c1) (s + G/c2) / (s + G/c1 + G/c2), A_e = A1 - A3; the tyre is kt,
 * ct. Body acceleration per road height:
 *   s^2 K (kt + ct s) / ((M s^2 + K)(m_u s^2 + K + kt + ct s) - K^2). */
void test_quarter_car_closed_form(void) {
    const char *dir = th_tmp("quarter");
    char vdir[1100], vpath[1200], spath[1200];
    snprintf(vdir, sizeof vdir, "%s", dir);
    char cmd[1300];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", vdir);
    CHECK(system(cmd) == 0);
    def_suspension s;
    CHECK(ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &s) == IH_OK);
    double mc = s.design.m_corner_kg[0];
    for (int c = 1; c < T_NS; c++) s.strut[c] = s.strut[0];
    s.design.m_corner_kg[1] = mc;
    snprintf(spath, sizeof spath, "%s/U1_front_all.ini", vdir);
    FILE *f = fopen(spath, "w");
    if (!f) { CHECK(0); return; }
    io_suspension_write(f, &s, "; U1's front strut at every corner (test_quarter_car_closed_form)\n");
    fclose(f);
    char cwd[900];
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(vpath, sizeof vpath, "%s/symmetric.ini", vdir);
    f = fopen(vpath, "w");
    if (!f) { CHECK(0); return; }
    fprintf(f, "[vehicle]\nname = symmetric\n[body]\nmass_kg = %.17g\nIxx_kg_m2 = 15000\nIyy_kg_m2 = 40000\nIzz_kg_m2 = 45000\n"
               "cg_height_m = 1.6\nlf_m = 2.5\nlr_m = 2.5\n", 4 * mc);
    for (int a = 0; a < 2; a++)
        fprintf(f, "[axle.%s]\nunsprung_mass_kg = 500\ntrack_m = 2.05\nstrut_half_spacing_m = 0.9\nroll_centre_height_m = 0.7\n"
                   "tyre_k_N_per_m = 8.5e5\ntyre_c_Ns_per_m = 1000\ntyre_radius_m = 0.538\n", a ? "rear" : "front");
    fclose(f);
    char s1[2300], s2[2300];
    snprintf(s1, sizeof s1, "scenario.vehicle=%s/%s", cwd, vpath);
    snprintf(s2, sizeof s2, "scenario.suspension=%s/%s", cwd, spath);
    const char *sets[] = { s1, s2 };
    double *y0 = NULL;
    sim *S = load_scn("scenarios/flat.ini", sets, 2, &y0);
    if (!S) return;
    ln_model M;
    CHECK(ln_linearize(S, y0, &M) == 0);
    /* the trim is at design height, at the design pressure */
    double defl, dd;
    vh_corner_kinematics(&S->vm, y0 + S->L.pos, y0 + S->L.vel, 0, &defl, &dd);
    CHECK_NEAR(defl, 0.0, 1e-9);
    const ih_strut_def *t = &s.strut[0];
    const ih_fluid_def *fl = &S->net.fluid;
    double Ae = t->A1_m2 - t->A3_m2, c1 = (t->V10_m3 + t->V30_m3) / fl->beta_Pa;
    double c2 = t->V40_m3 / (fl->gas_n * (t->p0_Pa + IH_PATM_PA));
    double a = t->a12.bleed_m2, Dh = sqrt(4 * a / M_PI), G = 2 * fl->laminar_delta * fl->laminar_delta * a * Dh / fl->mu_Pa_s;
    double Mb = mc, mu = 500, kt = 8.5e5, ct = 1000;
    ln_input_spec in;
    CHECK(ln_input_spec_parse(&M, "both_m", &in) == 0);
    int out[2] = { ln_output(&M, "az_mps2"), ln_output(&M, "pitch_rad") };
    const double freqs[6] = { 0.3, 1.2, 1.6, 4.0, 8.0, 20.0 };
    for (int i = 0; i < 6; i++) {
        double complex sv = I * 2 * M_PI * freqs[i], H[2];
        double complex K = Ae * Ae / c1 * (sv + G / c2) / (sv + G / c1 + G / c2), tyre = kt + ct * sv;
        double complex ref = sv * sv * K * tyre / ((Mb * sv * sv + K) * (mu * sv * sv + K + tyre) - K * K);
        CHECK(ln_frf(&M, &in, out, 2, freqs[i], H, NULL) == 0);
        CHECK_MSG(cabs(H[0] - ref) <= 1e-6 * cabs(ref), "%g Hz: model %g%+gj, closed form %g%+gj (rel %.3g)", freqs[i], creal(H[0]),
                  cimag(H[0]), creal(ref), cimag(ref), cabs(H[0] - ref) / cabs(ref));
        CHECK_MSG(cabs(H[1]) < 1e-9 * cabs(ref), "%g Hz: pitch %g", freqs[i], cabs(H[1])); /* bounce only */
    }
    /* its bounce mode is labelled bounce, with nearly all its kinetic energy there */
    md_mode modes[MD_MAX];
    int nm = md_modes_of(S, &M, y0, 30.0, modes, MD_MAX);
    int found = 0;
    for (int k = 0; k < nm; k++) found |= !strcmp(modes[k].dof, "bounce") && modes[k].share[VH_Z] > 0.9;
    CHECK(found);
    ln_free(&M);
    unload(S, y0);
}

/* Complex amplitude Y (y = Re(Y e^(j w t)) + c) of samples y(t) by least squares over the rows
 * with t in [t0, t1]. */
static double complex phasor(const th_csv *c, int tc, int yc, double w, double t0, double t1) {
    double S[3][3] = { { 0 } }, r[3] = { 0 };
    for (long i = 0; i < c->nrow; i++) {
        double t = th_csv_at(c, i, tc);
        if (t < t0 || t > t1) continue;
        double b[3] = { cos(w * t), -sin(w * t), 1.0 }, y = th_csv_at(c, i, yc);
        for (int p = 0; p < 3; p++) {
            r[p] += b[p] * y;
            for (int q = 0; q < 3; q++) S[p][q] += b[p] * b[q];
        }
    }
    /* 3 x 3 solve by Cramer's rule */
    double det = S[0][0] * (S[1][1] * S[2][2] - S[1][2] * S[2][1]) - S[0][1] * (S[1][0] * S[2][2] - S[1][2] * S[2][0]) +
                 S[0][2] * (S[1][0] * S[2][1] - S[1][1] * S[2][0]);
    double x[2];
    for (int k = 0; k < 2; k++) {
        double M[3][3];
        memcpy(M, S, sizeof M);
        for (int p = 0; p < 3; p++) M[p][k] = r[p];
        x[k] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
    }
    return x[0] + I * x[1];
}

/* The frequency response of the road as the vehicle meets it against ihsim's own time domain:
 * C1 with an oil 100 times more viscous (its valves stay laminar, so the model is linear at these
 * amplitudes and its transients decay in seconds), sine roads of 1.3 mm/s at five frequencies
 * from 0.5 to 15 Hz through the bounce, pitch and wheel-hop resonances; body acceleration and
 * front strut travel within 2 % and 3 deg. */
void test_frf_against_time_domain(void) {
    const double freqs[5] = { 0.5, 1.5, 3.0, 7.5, 15.0 }, u = 40 / 3.6;
    const char *common = "--set fluid.mu_Pa_s=3 --set road.random_tracks=same --set solver.rtol=1e-8 --set solver.atol_pos_m=1e-12 "
                         "--set solver.atol_ang_rad=1e-12 --set solver.atol_vel_mps=1e-11 --set solver.atol_rate_radps=1e-11 "
                         "--set solver.atol_p_Pa=1e-3 --set solver.max_step_s=0.002";
    char sets_mu[64] = "fluid.mu_Pa_s=3", sets_tr[64] = "road.random_tracks=same";
    const char *sets[] = { sets_mu, sets_tr };
    double *y0 = NULL;
    sim *S = load_scn("scenarios/flat.ini", sets, 2, &y0);
    if (!S) return;
    ln_model M;
    CHECK(ln_linearize(S, y0, &M) == 0);
    ln_input_spec in;
    CHECK(ln_input_spec_parse(&M, "road_m", &in) == 0);
    int out[2] = { ln_output(&M, "az_mps2"), ln_output(&M, "defl_fl_m") };
    static const char *const cols[2] = { "az_mps2", "defl_fl_m" };
    for (int i = 0; i < 5; i++) {
        double f = freqs[i], w = 2 * M_PI * f, amp = 2e-4 / f, settle = fmax(4.0, 6.0 / f), fit = fmax(2.0, 4.0 / f);
        double T = 1.0 + settle + fit, L = u * T + 20.0;
        char csv[1100], cmd[4096], err[4096], dir[64];
        snprintf(dir, sizeof dir, "frf_sine_%d", i);
        snprintf(csv, sizeof csv, "%s.csv", th_tmp(dir));
        FILE *fp = fopen(csv, "w");
        if (!fp) { CHECK(0); break; }
        fprintf(fp, "distance_m,left_m,right_m\n");
        for (double s = -10.0; s <= L; s += 0.01) { /* ramped in over the first second's distance */
            double ramp = s <= 0 ? 0.0 : (s < u ? 0.5 * (1 - cos(M_PI * s / u)) : 1.0);
            double z = amp * ramp * sin(w * s / u);
            fprintf(fp, "%.6f,%.12e,%.12e\n", s, z, z);
        }
        fclose(fp);
        char cwd[900];
        CHECK(getcwd(cwd, sizeof cwd) != NULL);
        snprintf(cmd, sizeof cmd, "run scenarios/flat.ini -o %s %s --set road.csv_file=%s/%s --set scenario.duration_s=%g "
                 "--set output.step_s=0.001", th_tmp(dir), common, cwd, csv, T);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char path[1200];
        snprintf(path, sizeof path, "%s/trace.csv", th_tmp(dir));
        th_csv c;
        if (th_csv_read(path, &c) != 0) { CHECK(0); continue; }
        int tc = th_csv_col(&c, "t_s"), rc = th_csv_col(&c, "road_fl_m");
        double complex Z = phasor(&c, tc, rc, w, T - fit, T), H[2];
        CHECK(ln_frf(&M, &in, out, 2, f, H, NULL) == 0);
        for (int o = 0; o < 2; o++) {
            double complex Y = phasor(&c, tc, th_csv_col(&c, cols[o]), w, T - fit, T), Ht = Y / Z;
            double mag = cabs(Ht) / cabs(H[o]) - 1.0, ph = carg(Ht / H[o]) * 180 / M_PI;
            printf("  %5.2f Hz %-9s |H| %.5g (time domain %+.3f %%, %+.3f deg)\n", f, cols[o], cabs(H[o]), 100 * mag, ph);
            CHECK_MSG(fabs(mag) < 0.02 && fabs(ph) < 3.0, "%g Hz %s: time domain |H| %.6g, linear %.6g (%+.2f %%), phase %+.2f deg",
                      f, cols[o], cabs(Ht), cabs(H[o]), 100 * mag, ph);
        }
        th_csv_free(&c);
    }
    ln_free(&M);
    unload(S, y0);
}

/* The handling model linearised at straight running against its own time domain: a 2 deg
 * handwheel sine at 0.2 and 0.5 Hz on step_steer.ini (C1, 80 km/h), the
 * steady phasors of roll, yaw rate and lateral acceleration against the FRF from steer_rad:
 * magnitude within 2 %, phase within 3 deg. (A position step of 1e-7 m in the differences left
 * the valves' laminar branch and made the roll gain 2.5 times too small.) */
void test_handling_frf_against_time_domain(void) {
    const char *sets[] = { NULL };
    double *y0 = NULL;
    sim *S = load_scn("scenarios/step_steer.ini", sets, 0, &y0);
    if (!S) return;
    sim_start_rolling(S, y0, S->speed_mps); /* as ihsim linearize: straight running at the scenario speed */
    ln_model M;
    CHECK(ln_linearize(S, y0, &M) == 0);
    ln_input_spec in;
    CHECK(ln_input_spec_parse(&M, "steer_rad", &in) == 0);
    static const char *const outs[3] = { "roll_rad", "yaw_rate_radps", "ay_mps2" }, *const cols[3] = { "roll_deg", "yaw_rate_dps", "ay_mps2" };
    static const double to_si[3] = { M_PI / 180, M_PI / 180, 1.0 };
    int out[3];
    for (int o = 0; o < 3; o++) out[o] = ln_output(&M, outs[o]);
    const double freqs[2] = { 0.2, 0.5 }, amp_deg = 2.0; /* below the roll mode (1.45 Hz), where the tangent's
                                                            laminar damping does not decide the answer */
    for (int i = 0; i < 2; i++) {
        double f = freqs[i], w = 2 * M_PI * f, T = 11.0;
        char csv[1100], cmd[4096], err[4096], dir[64], cwd[900];
        snprintf(dir, sizeof dir, "frf_steer_%d", i);
        snprintf(csv, sizeof csv, "%s.csv", th_tmp(dir));
        FILE *fp = fopen(csv, "w");
        if (!fp) { CHECK(0); break; }
        fprintf(fp, "t_s,handwheel_deg\n");
        for (double t = 0; t <= T + 0.5; t += 0.005) { /* ramped in over the first second */
            double ramp = t < 1.0 ? 0.5 * (1 - cos(M_PI * t)) : 1.0;
            fprintf(fp, "%.4f,%.12e\n", t, amp_deg * ramp * sin(w * t));
        }
        fclose(fp);
        CHECK(getcwd(cwd, sizeof cwd) != NULL);
        snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set steer.input=csv --set steer.csv_file=%s/%s "
                 "--set scenario.duration_s=%g --set output.step_s=0.002 --set solver.rtol=1e-7 --set solver.atol_p_Pa=1e-2",
                 th_tmp(dir), cwd, csv, T);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char path[1200];
        snprintf(path, sizeof path, "%s/trace.csv", th_tmp(dir));
        th_csv c;
        if (th_csv_read(path, &c) != 0) { CHECK(0); continue; }
        int tc = th_csv_col(&c, "t_s"), dc = th_csv_col(&c, "delta_sw_deg");
        double complex Z = phasor(&c, tc, dc, w, T - 6.0, T) * (M_PI / 180), H[3];
        CHECK(ln_frf(&M, &in, out, 3, f, H, NULL) == 0);
        for (int o = 0; o < 3; o++) {
            double complex Y = phasor(&c, tc, th_csv_col(&c, cols[o]), w, T - 6.0, T) * to_si[o], Ht = Y / Z;
            double mag = cabs(Ht) / cabs(H[o]) - 1.0, ph = carg(Ht / H[o]) * 180 / M_PI;
            printf("  %4.2f Hz %-15s |H| %.5g (time domain %+.3f %%, %+.3f deg)\n", f, outs[o], cabs(H[o]), 100 * mag, ph);
            CHECK_MSG(fabs(mag) < 0.02 && fabs(ph) < 3.0, "%g Hz %s: time domain %.6g, linear %.6g", f, outs[o], cabs(Ht), cabs(H[o]));
        }
        th_csv_free(&c);
    }
    ln_free(&M);
    unload(S, y0);
}

/* RMS on an ISO 8608 class B road at 60 km/h, independent tracks: the spectral RMS of the
 * equivalent linearisation against the time domain over the same class (the middle of a 1500 m
 * run, away from the fades): body acceleration and its Wk-weighted RMS within 10 %. */
void test_road_rms_against_time_domain(void) {
    static const char *const susp[2] = { "C1", "U1" };
    for (int k = 0; k < 2; k++) {
        char set[160], cmd[2048], err[4096], dir[64];
        snprintf(set, sizeof set, "scenario.suspension=../models/suspensions/%s.ini", susp[k]);
        const char *sets[] = { set, "road.random_class=B", "road.random_length_m=1500" };
        double *y0 = NULL;
        sim *S = load_scn("scenarios/random_road.ini", sets, 3, &y0);
        if (!S) return;
        ln_model M;
        CHECK(ln_linearize(S, y0, &M) == 0);
        CHECK(ln_equivalent(S, y0, 2, &M) == 0);
        int out[1] = { ln_output(&M, "az_mps2") };
        double rms, wk;
        CHECK(ln_road_rms(&M, 2, out, 1, 2000, &rms, &wk) == 0);
        /* the modal integration against the direct frequency response, integrated here */
        ln_input_spec road;
        CHECK(ln_input_spec_parse(&M, "road_m", &road) == 0);
        double u = M.speed_mps, flo = 0.011 * u, fhi = 2.83 * u, var = 0, prev = 0, pf = 0;
        for (int i = 0; i < 2000; i++) {
            double f = flo * pow(fhi / flo, i / 1999.0), n = f / u, G = 64e-6 * pow(n / 0.1, -2.0) / u; /* class B */
            double complex H[1], H2[1];
            CHECK(ln_frf(&M, &road, out, 1, f, H, H2) == 0);
            double sp = (creal(H[0] * conj(H[0])) + (M.same_tracks ? 0 : creal(H2[0] * conj(H2[0])))) * G;
            if (i > 0) var += 0.5 * (sp + prev) * (f - pf);
            prev = sp;
            pf = f;
        }
        CHECK_REL(rms, sqrt(var), 1e-6);
        snprintf(dir, sizeof dir, "rms_b_%s", susp[k]);
        snprintf(cmd, sizeof cmd, "run scenarios/random_road.ini -o %s --set %s --set road.random_class=B --set road.random_length_m=1500 "
                 "--set scenario.duration_s=90 --set output.step_s=0.002", th_tmp(dir), set);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char path[1200];
        snprintf(path, sizeof path, "%s/trace.csv", th_tmp(dir));
        th_csv c;
        if (th_csv_read(path, &c) != 0) { CHECK(0); continue; }
        int tc = th_csv_col(&c, "t_s"), ac = th_csv_col(&c, "az_mps2");
        double s1 = 0, s2 = 0, w2 = 0;
        long n = 0;
        wk_filter wf;
        wk_init(&wf, 0.002);
        for (long i = 0; i < c.nrow; i++) {
            double t = th_csv_at(&c, i, tc), v = th_csv_at(&c, i, ac), vw = wk_step(&wf, v);
            if (t < 3.0 || t > 88.0) continue; /* the road's fades, the rear wheels' start, the filter's */
            s1 += v;
            s2 += v * v;
            w2 += vw * vw;
            n++;
        }
        th_csv_free(&c);
        double td = sqrt(s2 / n - (s1 / n) * (s1 / n)), td_wk = sqrt(w2 / n);
        printf("  %s class B: az RMS spectral %.4f, time domain %.4f m/s^2; Wk %.4f, %.4f m/s^2 (%d iterations)\n", susp[k], rms,
               td, wk, td_wk, M.iterations);
        CHECK_MSG(fabs(rms / td - 1) < 0.10, "%s az RMS: spectral %.4g, time domain %.4g", susp[k], rms, td);
        CHECK_MSG(fabs(wk / td_wk - 1) < 0.10, "%s Wk RMS: spectral %.4g, time domain %.4g", susp[k], wk, td_wk);
        ln_free(&M);
        unload(S, y0);
    }
}

/* Mode labels of a left-right symmetric vehicle: the 7 mechanical modes are one each of bounce,
 * roll and pitch, and four wheel-hop shapes: per axle (bounce and roll of each, when the axles'
 * hop frequencies stand apart, as at rest) or of both axles (in phase, opposed, rolling together,
 * warping), each label's shape dominated by its own coordinates; U1 and C1 at rest and on a
 * class C road. */
void test_mode_labels(void) {
    static const char *const want[11] = { "bounce", "roll", "pitch", "hop_bounce", "hop_pitch", "hop_roll", "hop_warp",
                                          "hop_front_bounce", "hop_front_roll", "hop_rear_bounce", "hop_rear_roll" };
    static const char *const cases[4][2] = { { "U1", "" }, { "C1", "" }, { "U1", "--road-class C" }, { "C1", "--road-class C" } };
    for (int k = 0; k < 4; k++) {
        char cmd[1200], err[4096], out[600];
        snprintf(out, sizeof out, "%s", th_tmp("modes.json"));
        snprintf(cmd, sizeof cmd, "analyze scenarios/bump.ini --set scenario.suspension=../models/suspensions/%s.ini %s --json -o %s",
                 cases[k][0], cases[k][1], out);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        json_error_t je;
        json_t *j = json_load_file(out, 0, &je), *modes = j ? json_object_get(j, "modes") : NULL;
        CHECK(json_is_array(modes));
        int count[11] = { 0 }, other = 0;
        double other_of[11] = { 0 }; /* the body share that tells a hop pair apart */
        size_t i;
        json_t *m;
        char seen[400] = "";
        json_array_foreach(modes, i, m) {
            const char *dof = json_string_value(json_object_get(m, "dof"));
            json_t *sh = json_object_get(m, "share");
            int hit = 0;
            for (int w = 0; w < 11; w++)
                if (dof && !strcmp(dof, want[w])) { count[w]++, hit = 1; }
            other += !hit && dof && strcmp(dof, "fluid") != 0;
            if (dof && strlen(seen) + strlen(dof) + 2 < sizeof seen) strcat(strcat(seen, " "), dof);
            double body = json_number_value(json_object_get(sh, "bounce")) + json_number_value(json_object_get(sh, "roll")) +
                          json_number_value(json_object_get(sh, "pitch"));
            if (dof && (!strcmp(dof, "bounce") || !strcmp(dof, "roll") || !strcmp(dof, "pitch")))
                CHECK_MSG(json_number_value(json_object_get(sh, dof)) > 0.8, "%s %s: own share %.3f", cases[k][0], dof,
                          json_number_value(json_object_get(sh, dof)));
            if (dof && !strncmp(dof, "hop_", 4)) CHECK_MSG(body < 0.5, "%s %s: body share %.3f", cases[k][0], dof, body);
            /* the undamped natural frequency |lambda| / 2 pi */
            double re = json_number_value(json_object_get(m, "eigenvalue_re")), im = json_number_value(json_object_get(m, "eigenvalue_im"));
            CHECK_REL(json_number_value(json_object_get(m, "f_Hz")), hypot(re, im) / (2 * M_PI), 1e-9);
            double hf = json_number_value(json_object_get(sh, "hop_fl")) + json_number_value(json_object_get(sh, "hop_fr"));
            double hr = json_number_value(json_object_get(sh, "hop_rl")) + json_number_value(json_object_get(sh, "hop_rr"));
            if (dof && !strncmp(dof, "hop_front", 9)) CHECK_MSG(hf > hr, "%s %s: front %.3f, rear %.3f", cases[k][0], dof, hf, hr);
            if (dof && !strncmp(dof, "hop_rear", 8)) CHECK_MSG(hr > hf, "%s %s: front %.3f, rear %.3f", cases[k][0], dof, hf, hr);
            for (int w = 3; w < 7; w++)
                if (dof && !strcmp(dof, want[w])) other_of[w] = json_number_value(json_object_get(sh, w == 4 || w == 3 ? "pitch" : "roll"));
        }
        if (count[3] && count[4]) /* axles opposed: the body pitches; in phase it does not */
            CHECK_MSG(other_of[4] > other_of[3], "%s: hop_pitch pitch share %.3f, hop_bounce %.3f", cases[k][0], other_of[4], other_of[3]);
        if (count[5] && count[6]) /* rolling together: the body rolls; warping: it does not */
            CHECK_MSG(other_of[5] > other_of[6], "%s: hop_roll roll share %.3f, hop_warp %.3f", cases[k][0], other_of[5], other_of[6]);
        int both = 1, per_axle = 1;
        for (int w = 0; w < 3; w++) CHECK_MSG(count[w] == 1, "%s %s: %s %d times", cases[k][0], cases[k][1], want[w], count[w]);
        for (int w = 3; w < 7; w++) both &= count[w] == 1, per_axle &= count[w] == 0;
        for (int w = 7; w < 11; w++) both &= count[w] == 0, per_axle &= count[w] == 1;
        CHECK_MSG(other == 0 && (both || per_axle), "%s %s: labels%s", cases[k][0], cases[k][1], seen);
        printf("  %s %s:%s\n", cases[k][0], cases[k][1], seen);
        json_decref(j);
    }
}

/* The frf command end to end against the library's own functions on the same model (what the CLI
 * adds: the class, the equivalent model, the default frequencies, the JSON fields, the tracks). */
void test_frf_command(void) {
    char cmd[1600], err[4096], js[600], csv[600];
    snprintf(js, sizeof js, "%s", th_tmp("frf_rms.json"));
    snprintf(csv, sizeof csv, "%s", th_tmp("frf_default.csv"));
    const char *sets[] = { NULL };
    double *y0 = NULL;
    sim *S = load_scn("scenarios/random_road.ini", sets, 0, &y0);
    if (!S) return;
    ln_model M;
    CHECK(ln_linearize(S, y0, &M) == 0 && ln_equivalent(S, y0, 3, &M) == 0);
    /* the RMS JSON: class C (given as c), the equivalent model's spectral RMS field by field */
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --road-class c -o %s", js);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    int idx[1 + 2 * T_NS], n = 0;
    idx[n++] = ln_output(&M, "az_mps2");
    static const char *const corner_key[4] = { "fl", "fr", "rl", "rr" };
    char name[32];
    for (int c = 0; c < 4; c++) { snprintf(name, sizeof name, "defl_%s_m", corner_key[c]); idx[n++] = ln_output(&M, name); }
    for (int c = 0; c < 4; c++) { snprintf(name, sizeof name, "fz_%s_N", corner_key[c]); idx[n++] = ln_output(&M, name); }
    double rms[9], wk;
    CHECK(ln_road_rms(&M, 3, idx, n, 2000, rms, &wk) == 0);
    json_error_t je;
    json_t *j = json_load_file(js, 0, &je);
    CHECK(j != NULL);
    CHECK(!strcmp(json_string_value(json_object_get(j, "road_class")), "C"));
    CHECK(!strcmp(json_string_value(json_object_get(j, "linearisation")), "equivalent"));
    CHECK_REL(json_number_value(json_object_get(j, "az_rms_mps2")), rms[0], 1e-6);
    CHECK_REL(json_number_value(json_object_get(j, "az_wk_rms_mps2")), wk, 1e-6);
    CHECK(wk < 0.98 * rms[0]); /* Wk weights the body's 1-2 Hz bounce below 1 */
    CHECK(json_array_size(json_object_get(j, "warnings")) == 0); /* class C is well inside the linear range */
    for (int c = 0; c < 4; c++) {
        CHECK_REL(json_number_value(json_object_get(json_object_get(j, "travel_rms_m"), corner_key[c])), rms[1 + c], 1e-6);
        CHECK_REL(json_number_value(json_object_get(json_object_get(j, "tyre_load_dynamic_rms_N"), corner_key[c])), rms[5 + c], 1e-6);
    }
    CHECK(fabs(rms[1] - rms[3]) > 1e-3 * rms[1]); /* front and rear travel differ: a swap would show */
    json_decref(j);
    /* --tangent: the laminar valves at rest damp far less, so the body moves more */
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --road-class C --tangent -o %s", js);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    double az_t = th_json_number(js, "az_rms_mps2");
    printf("  class C az RMS: equivalent %.4f, tangent %.4f m/s^2; Wk %.4f\n", rms[0], az_t, wk);
    CHECK(az_t > 1.5 * rms[0]);
    /* default frequencies: 300 from 0.1 to 30 Hz, log-spaced; with --road-class the equivalent model */
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --in road_m --out az_mps2 --road-class C -o %s", csv);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    th_csv c;
    if (th_csv_read(csv, &c) == 0) {
        int fc = th_csv_col(&c, "f_Hz"), mc = th_csv_col(&c, "az_mps2_per_m_mag");
        CHECK(c.nrow == 300);
        CHECK_REL(th_csv_at(&c, 0, fc), 0.1, 1e-9);
        CHECK_REL(th_csv_at(&c, (long)c.nrow - 1, fc), 30.0, 1e-9);
        CHECK_REL(th_csv_at(&c, 1, fc) / th_csv_at(&c, 0, fc), th_csv_at(&c, 200, fc) / th_csv_at(&c, 199, fc), 1e-6);
        ln_input_spec in;
        CHECK(ln_input_spec_parse(&M, "road_m", &in) == 0);
        int az = ln_output(&M, "az_mps2");
        double complex H, H2;
        double f = th_csv_at(&c, 150, fc);
        CHECK(ln_frf(&M, &in, &az, 1, f, &H, &H2) == 0);
        double mag = M.same_tracks ? cabs(H) : sqrt(creal(H * conj(H)) + creal(H2 * conj(H2)));
        CHECK_REL(th_csv_at(&c, 150, mc), mag, 1e-6);
        /* random_road.ini's tracks are independent: the power sum's phase is an empty field, said in a note */
        CHECK(!M.same_tracks && isnan(th_csv_at(&c, 150, th_csv_col(&c, "az_mps2_phase_deg"))));
        FILE *raw = fopen(csv, "r");
        char l1[300] = "", l2[300] = "", l3[300] = "";
        CHECK(raw && fgets(l1, sizeof l1, raw) && fgets(l2, sizeof l2, raw) && fgets(l3, sizeof l3, raw));
        if (raw) fclose(raw);
        CHECK_MSG(l1[0] == '#' && strstr(l1, "phase") && !strncmp(l2, "f_Hz,", 5), "%s%s", l1, l2);
        CHECK_MSG(!strstr(l3, "nan") && l3[strlen(l3) - 2] == ',', "%s", l3); /* mag, then an empty phase */
        th_csv_free(&c);
    }
    /* the tracks: a left-track rise rolls the body left side up (positive roll), the right the other way */
    double mag[2], ph[2];
    for (int t = 0; t < 2; t++) {
        snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --in track_%s_m --out roll_rad --f 0.2:0.2:1 -o %s", t ? "right" : "left", csv);
        CHECK(th_run(cmd, err, sizeof err) == 0);
        if (th_csv_read(csv, &c) != 0) { CHECK(0); continue; }
        mag[t] = th_csv_at(&c, 0, 1), ph[t] = th_csv_at(&c, 0, 2);
        th_csv_free(&c);
    }
    printf("  roll per track at 0.2 Hz: left %.4g rad/m at %.1f deg, right %.4g at %.1f deg\n", mag[0], ph[0], mag[1], ph[1]);
    CHECK_REL(mag[0], mag[1], 1e-6);
    CHECK(fabs(ph[0]) < 30 && fabs(fabs(ph[1]) - 180) < 30);
    ln_free(&M);
    unload(S, y0);
}

/* The equivalent linearisation's Gaussian means: the quadrature reproduces the standard normal's
 * moments E[1] = 1, E[Z^2] = 1, E[Z^4] = 3, E[Z^6] = 15, odd moments 0, and E[cos Z] = exp(-1/2). */
void test_gauss_hermite_moments(void) {
    double x[64], w[64];
    int n = ln_gauss_hermite(x, w);
    CHECK(n > 10 && n <= 64);
    double m[7] = { 0 }, c = 0;
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < 7; k++) m[k] += w[i] * pow(x[i], k);
        c += w[i] * cos(x[i]);
    }
    CHECK_NEAR(m[0], 1.0, 1e-12);
    CHECK_NEAR(m[1], 0.0, 1e-12);
    CHECK_NEAR(m[2], 1.0, 1e-11);
    CHECK_NEAR(m[3], 0.0, 1e-11);
    CHECK_NEAR(m[4], 3.0, 1e-10);
    CHECK_NEAR(m[6], 15.0, 1e-9);
    CHECK_NEAR(c, exp(-0.5), 1e-12);
}
