/* Issue 23 review: the defects an independent reviewer found in the seal friction, thermal gas and
 * oil temperature laws, each checked against a hand computation or a closed form, not against the
 * program's own output: friction from its viscous or pressure term alone (F = c_v v, F = k_p p1_abs
 * tanh(v / v_e)) and the strut force column p1 A1 - p3 A3 + F_fric from the trace's own pressure
 * columns and the file's areas; the Walther fit at 100 deg C and at 0 deg C by hand; the refusals
 * (file, line, key, the computed value and the valid range); the thermal states' tolerances by their
 * defining formulas; the writer's round trip of every friction, thermal and oil key. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fluid/oil.h"
#include "fluid/seal.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "io/model_files.h"
#include "run/run_internal.h"
#include "solver/sim.h"

static const char *all4(const char *key, const char *val, char *buf, size_t n) {
    snprintf(buf, n, "--set strut.fl.%s=%s --set strut.fr.%s=%s --set strut.rl.%s=%s --set strut.rr.%s=%s", key, val, key,
             val, key, val, key, val);
    return buf;
}

/* C1's front strut areas (models/suspensions/C1.ini [strut.fl]). */
#define C1_A1 0.00520444684
#define C1_A3 0.000780667026

/* A friction law with only its viscous part (friction_viscous_Ns_per_m = 1000, no Coulomb level)
 * applies: F = c_v v. The C1 bump: the trace has ffric_fl_N = 1000 ddefl_fl_mps in every row, and
 * fstrut_fl_N = p_fl_1 A1 - p_fl_3 A3 + ffric_fl_N (the strut's oil force and its seals; rows away
 * from the stops, whose force the column also holds). */
void test_seal_viscous_alone(void) {
    ih_strut_def s = ih_strut_default_def();
    s.friction_viscous_Ns_per_m = 1000;
    CHECK(fl_seal_on(&s));
    CHECK_REL(fl_seal_force(&s, 0.05, 5.1e6, NULL, NULL), 50.0, 1e-15);
    CHECK_REL(fl_seal_force(&s, -0.2, 5.1e6, NULL, NULL), -200.0, 1e-15);
    char err[1024], cmd[1400], set[400], path[1100];
    const char *dir = th_tmp("review23_viscous");
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s %s", dir, all4("friction_viscous_Ns_per_m", "1000", set, sizeof set));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(0); return; }
    int cf = th_csv_col(&c, "ffric_fl_N"), cv = th_csv_col(&c, "ddefl_fl_mps"), cs = th_csv_col(&c, "fstrut_fl_N");
    int c1 = th_csv_col(&c, "p_fl_1_Pa"), c3 = th_csv_col(&c, "p_fl_3_Pa"), cd = th_csv_col(&c, "defl_fl_m");
    CHECK_MSG(cf >= 0, "no ffric column: the viscous friction was ignored");
    if (cf < 0 || cv < 0 || cs < 0 || c1 < 0 || c3 < 0 || cd < 0) { th_csv_free(&c); return; }
    double worst_f = 0, worst_s = 0, fmax_ = 0;
    long n = 0;
    for (long r = 0; r < c.nrow; r++) {
        double v = th_csv_at(&c, r, cv), f = th_csv_at(&c, r, cf);
        worst_f = fmax(worst_f, fabs(f - 1000.0 * v) - 1e-8 * fabs(f));
        fmax_ = fmax(fmax_, fabs(f));
        if (fabs(th_csv_at(&c, r, cd)) > 0.08) continue; /* the bump stops at 0.12 m act from 0.11 m */
        double oil = th_csv_at(&c, r, c1) * C1_A1 - th_csv_at(&c, r, c3) * C1_A3;
        worst_s = fmax(worst_s, fabs(th_csv_at(&c, r, cs) - (oil + f)));
        n++;
    }
    printf("  viscous only: |ffric - c_v v| <= %.3g N (|ffric| up to %.0f N); |fstrut - (p1 A1 - p3 A3 + ffric)| <= %.3g N "
           "over %ld rows\n", worst_f, fmax_, worst_s, n);
    CHECK(fmax_ > 100.0); /* the bump strokes the strut: a test with teeth */
    CHECK(worst_f < 1e-6);
    CHECK(worst_s < 0.05);
    CHECK(n > 1000);
    th_csv_free(&c);
}

/* A pressure-energised seal alone (friction_pressure_m2 = 4e-5, no F_C0): F = k_p p1_abs tanh(v / v_e)
 * (static ratio 1), so off the regularisation band (|v| > 10 v_e: tanh = 1 to 4e-9) |F| = k_p (p1 +
 * p_atm) from the trace's own bore pressure. */
void test_seal_pressure_alone(void) {
    ih_strut_def s = ih_strut_default_def();
    s.friction_pressure_m2 = 4e-5;
    CHECK(fl_seal_on(&s));
    CHECK_REL(fl_seal_force(&s, 1.0, 5.1e6, NULL, NULL), 4e-5 * 5.1e6, 1e-12); /* 204 N: exp(-1e4) = 0, tanh(1e3) = 1 */
    char err[1024], cmd[1400], set[400], path[1100];
    const char *dir = th_tmp("review23_pressure");
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s %s", dir, all4("friction_pressure_m2", "4e-5", set, sizeof set));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(0); return; }
    int cf = th_csv_col(&c, "ffric_rr_N"), cv = th_csv_col(&c, "ddefl_rr_mps"), c1 = th_csv_col(&c, "p_rr_1_Pa");
    CHECK_MSG(cf >= 0, "no ffric column: the pressure-only friction was ignored");
    if (cf < 0 || cv < 0 || c1 < 0) { th_csv_free(&c); return; }
    double worst = 0;
    long n = 0;
    for (long r = 0; r < c.nrow; r++) {
        double v = th_csv_at(&c, r, cv);
        if (fabs(v) < 10 * 1e-3) continue;
        double F = 4e-5 * (th_csv_at(&c, r, c1) + IH_PATM_PA) * (v > 0 ? 1 : -1);
        worst = fmax(worst, fabs(th_csv_at(&c, r, cf) - F) / fabs(F));
        n++;
    }
    printf("  pressure only: |ffric - k_p p1_abs| / |ffric| <= %.3g over %ld sliding rows\n", worst, n);
    CHECK(n > 100);
    CHECK(worst < 1e-6);
    th_csv_free(&c);
}

/* A Stribeck peak without a Coulomb level to scale is refused, naming file, line and key; so is
 * the equivalent linearisation of viscous-only friction (it is friction). */
void test_seal_static_ratio_alone_refused(void) {
    const char *tmp = th_tmp("review23_ratio.ini");
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\nfriction_static_ratio = 3\n") == 0);
    def_suspension s;
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    const char *e = ih_last_error();
    CHECK_MSG(strstr(e, tmp) && strstr(e, ":62:") && strstr(e, "friction_static_ratio") && strstr(e, "friction_coulomb_N") &&
              strstr(e, "friction_pressure_m2"), "%s", e);
    char err[1024], cmd[1400], set[400];
    snprintf(cmd, sizeof cmd, "linearize scenarios/bump.ini --road-class C -o %s %s", th_tmp("review23_visc_eq.json"),
             all4("friction_viscous_Ns_per_m", "1000", set, sizeof set));
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "seal friction") && strstr(err, "friction_viscous_Ns_per_m"), "%s", err);
}

/* Walther through its data-sheet points returns them (a 1 K error in the 100 deg C point moves
 * nu100 by 2 %), and at 0 deg C the hand value of the D341 form for nu40 = 32, nu100 = 5.4 cSt:
 * W = log10 log10 (nu + 0.7): W40 = 0.180283, W100 = -0.104948, B = (W40 - W100) / log10(373.15 /
 * 313.15) = 3.74658, W(273.15) = W40 - B log10(273.15 / 313.15) = 0.402647, nu = 10^10^W - 0.7 =
 * 336.00 cSt; at 80 deg C 8.5332 cSt. */
void test_walther_points_by_hand(void) {
    CHECK_REL(fl_walther_nu_cSt(32, 5.4, 373.15), 5.4, 1e-12);
    CHECK_REL(fl_walther_nu_cSt(32, 5.4, 313.15), 32, 1e-12);
    CHECK_REL(fl_walther_nu_cSt(46, 6.8, 373.15), 6.8, 1e-12);
    CHECK_REL(fl_walther_nu_cSt(32, 5.4, 273.15), 336.00, 2e-5);
    CHECK_REL(fl_walther_nu_cSt(32, 5.4, 353.15), 8.5332, 2e-5);
    /* the realistic files' oil: named, with its data-sheet points */
    def_suspension s;
    if (ih_suspension_load_src("models/suspensions/realistic/C1.ini", NULL, NULL, 0, &s) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    CHECK(strstr(s.fluid.oil_name, "VG 32") != NULL && s.fluid.oil_nu40_cSt == 32 && s.fluid.oil_nu100_cSt == 5.4);
}

/* An extreme fit within the keys' ranges (nu40 10000, nu100 2 cSt at -40 deg C: 5.3e169 cSt by the
 * formula) is refused before the run (exit 2), naming both files' keys, the value and the range;
 * a temperature without a fit names the scenario file and the line of oil_temperature_C. */
void test_walther_range_refused(void) {
    char err[2048], cmd[1400];
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set fluid.oil_nu40_cSt=10000 --set fluid.oil_nu100_cSt=2 "
             "--set scenario.oil_temperature_C=-40", th_tmp("review23_walther"));
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "oil_temperature_C = -40") && strstr(err, "oil_nu40_cSt = 10000") && strstr(err, "oil_nu100_cSt = 2") &&
              strstr(err, "e+169") && strstr(err, "0.5 to 100000") && strstr(err, "scenarios/bump.ini") && strstr(err, "C1.ini"),
              "%s", err);
    char cwd[900], scn[1200];
    if (!getcwd(cwd, sizeof cwd)) { CHECK(0); return; }
    const char *path = th_tmp("review23_oilT.ini");
    FILE *f = fopen(path, "w");
    if (!f) { CHECK(0); return; }
    fprintf(f, "[scenario]\nname = oilT\nvehicle = %s/models/vehicles/truck_2axle.ini\nsuspension = %s/models/suspensions/C1.ini\n"
            "speed_kmh = 40\nduration_s = 0.5\noil_temperature_C = 20\n", cwd, cwd);
    fclose(f);
    snprintf(cmd, sizeof cmd, "run %s -o %s", path, th_tmp("review23_oilT"));
    CHECK(th_run(cmd, err, sizeof err) == 2);
    snprintf(scn, sizeof scn, "%s:7:", path);
    CHECK_MSG(strstr(err, scn) && strstr(err, "oil_temperature_C") && strstr(err, "oil_nu40_cSt"), "%s", err);
}

/* The thermal states' tolerances by their definitions (docs/MODEL.md, Thermal gas): the absolute
 * one is the T* change that moves the design pressure by atol_p, atol_p / (P_d + p_atm) T_w =
 * 30 / 5 101 325 x 293.15 = 1.72396e-3 K; the relative one is of the change from the trim, so a
 * T* 6.85 K above its trim value at rtol 3e-4 has the weight 1 / (3e-4 x 6.85 + atol). */
void test_thermal_tolerances(void) {
    CHECK_REL(run_thermal_atol(30.0, 5.0e6, 293.15), 1.72396387e-3, 1e-8);
    CHECK_REL(run_thermal_atol(1.0, 0.0, 300.0), 300.0 / 101325.0, 1e-12);
    CHECK_REL(run_thermal_weight(3e-4, 300.0, 293.15, 1.72396387e-3), 1.0 / (3e-4 * 6.85 + 1.72396387e-3), 1e-9);
    CHECK_REL(run_thermal_weight(3e-4, 293.15, 293.15, 2e-3), 500.0, 1e-12); /* at the trim: the absolute part alone */
}

/* ih_suspension_write and the loader round-trip every friction, thermal and oil key at values
 * other than their defaults (U1 for the gas behind the piston, C10 (struts A, fl.3 piped to rl.3) for the annulus gas). */
void test_write_roundtrip_beyond(void) {
    const char *u1[] = { "strut.fl.friction_coulomb_N=210", "strut.fl.friction_pressure_m2=3e-5",
                         "strut.fl.friction_static_ratio=1.7", "strut.fl.friction_stribeck_mps=0.03",
                         "strut.fl.friction_viscous_Ns_per_m=420", "strut.fl.friction_smoothing_mps=0.002",
                         "strut.fl.gas4_model=thermal", "strut.fl.gas4_tau_s=4.5", "strut.rr.friction_viscous_Ns_per_m=77",
                         "strut.rr.friction_smoothing_mps=0.0007", "fluid.gas_T_K=310", "fluid.oil_name=VG 46 test oil",
                         "fluid.oil_nu40_cSt=46", "fluid.oil_nu100_cSt=6.8" };
    const char *c10[] = { "strut.fl.gas3_model=thermal", "strut.fl.gas3_tau_s=7.25", "strut.rl.gas3_model=thermal",
                          "strut.fl.gas4_model=thermal", "strut.fl.gas4_tau_s=1.5" };
    const char *files[2] = { "models/suspensions/U1.ini", "models/suspensions/C10.ini" };
    for (int k = 0; k < 2; k++) {
        def_suspension a, b;
        if (ih_suspension_load_src(files[k], NULL, k == 0 ? u1 : c10, k == 0 ? 14 : 5, &a) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); continue; }
        char *text = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&text, &len);
        if (!m) { CHECK(0); continue; }
        io_suspension_write(m, &a, "");
        fclose(m);
        if (ih_suspension_load_src("roundtrip.ini", text, NULL, 0, &b) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); free(text); continue; }
        free(text);
        for (int c = 0; c < T_NS; c++) {
            const ih_strut_def *x = &a.strut[c], *y = &b.strut[c];
            CHECK_REL(y->friction_coulomb_N, x->friction_coulomb_N, 1e-9);
            CHECK_REL(y->friction_pressure_m2, x->friction_pressure_m2, 1e-9);
            CHECK_REL(y->friction_static_ratio, x->friction_static_ratio, 1e-9);
            CHECK_REL(y->friction_stribeck_mps, x->friction_stribeck_mps, 1e-9);
            CHECK_REL(y->friction_viscous_Ns_per_m, x->friction_viscous_Ns_per_m, 1e-9);
            CHECK_REL(y->friction_smoothing_mps, x->friction_smoothing_mps, 1e-9);
            CHECK(y->gas4_model == x->gas4_model && y->gas3_model == x->gas3_model);
            CHECK_REL(y->gas4_tau_s, x->gas4_tau_s, 1e-9);
            CHECK_REL(y->gas3_tau_s, x->gas3_tau_s, 1e-9);
        }
        CHECK_REL(b.fluid.gas_T_K, a.fluid.gas_T_K, 1e-9);
        CHECK(strcmp(b.fluid.oil_name, a.fluid.oil_name) == 0);
        CHECK_REL(b.fluid.oil_nu40_cSt + 1, a.fluid.oil_nu40_cSt + 1, 1e-9);
        CHECK_REL(b.fluid.oil_nu100_cSt + 1, a.fluid.oil_nu100_cSt + 1, 1e-9);
        if (k == 0) { /* the overrides took: non-default values really were written */
            CHECK(b.strut[IH_FL].friction_smoothing_mps == 0.002 && b.strut[IH_RR].friction_smoothing_mps == 0.0007);
            CHECK(b.strut[IH_RR].friction_viscous_Ns_per_m == 77 && b.fluid.gas_T_K == 310 && b.strut[IH_FL].gas4_tau_s == 4.5);
        } else {
            CHECK(b.strut[IH_FL].gas3_model == IH_GAS_THERMAL && b.strut[IH_FL].gas3_tau_s == 7.25);
        }
    }
}

/* A thermal gas on one end of a gas pipe: refused at the line where gas4_model is set, naming the
 * pipe and its line (C2: fl.4-rr.3). */
void test_thermal_pipe_line(void) {
    const char *tmp = th_tmp("review23_c2.ini");
    CHECK(th_copy_edit("models/suspensions/C2.ini", tmp, "[strut.fl]\n", "[strut.fl]\ngas4_model = thermal\n") == 0);
    def_suspension s;
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    char want[1200];
    snprintf(want, sizeof want, "%s:43:", tmp);
    const char *e = ih_last_error();
    CHECK_MSG(strstr(e, want) && strstr(e, "gas4_model") && strstr(e, "[pipe.fl_4-rr_3] (line 131)") && strstr(e, "gas3_model"),
              "%s", e);
}

/* The linear analyses and friction: the equivalent linearisation's refusal names what works
 * (--road-class X --tangent, or none), and the tangent with friction warns that the presliding
 * damper r F_C / v_e + c_v (realistic C1: 1.5 x (250 + 5e-5 x 5.1e6) / 0.005 = 1.515e5 N s/m)
 * locks the struts. */
void test_linear_friction_messages(void) {
    char err[4096], cmd[1400];
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --set scenario.suspension=../models/suspensions/realistic/C1.ini "
             "--road-class C -o %s", th_tmp("review23_eq.json"));
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "--road-class X --tangent") && !strstr(err, "(no --road-class)"), "%s", err);
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --set scenario.suspension=../models/suspensions/realistic/C1.ini "
             "--road-class C --tangent -o %s", th_tmp("review23_tan.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(strstr(err, "warning") && strstr(err, "presliding") && strstr(err, "1.515e+05"), "%s", err);
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --road-class C --tangent -o %s", th_tmp("review23_tan0.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(!strstr(err, "presliding"), "%s", err); /* the paper's files: no friction, no warning */
}
