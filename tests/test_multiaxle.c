/* Vehicles of more than two axles (issue 22): the numbered vehicle and suspension files, the
 * statically indeterminate static load split against the closed form of a rigid beam on equal
 * springs, and the reciprocity of the trimmed compliance. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "io/model_files.h"
#include "analysis/linear.h"
#include "analysis/modes.h"
#include "run/run_internal.h"
#include "solver/sim.h"

#define RIGID3 "tests/fixtures/rigid_3axle_flat.ini"

static int load3(sim *S, const char *scenario) {
    static def_scenario scn;
    static def_vehicle v;
    static def_suspension s;
    if (ih_scenario_load_src(scenario, NULL, 0, NULL, 0, &scn) != IH_OK ||
        ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &s) != IH_OK)
        return -1;
    return sim_init(S, &v, &s, &scn);
}

/* Three axles at x = 2.5, -1.0, -2.5 m on equal tyre springs under a body many times stiffer
 * (struts ~250 kt): a rigid beam on three equal springs. With the positions x_a taken from the
 * mass centre of the whole vehicle (body and wheels, weight W), force balance sum F = W, moment
 * balance sum F x = 0 and compatibility F_a = k (z - x_a theta) give
 * F_a = W (S2 - x_a S1) / (n S2 - S1^2), S1 = sum x, S2 = sum x^2 (Timoshenko and Young,
 * Elements of Strength of Materials, statically indeterminate beams on elastic supports). The
 * two-axle lever rule would put no load where a third axle stands. The struts' compliance differs
 * between the axles by their load (the gas stiffens with pressure): 1/250 of a tyre's, a few 1e-5
 * of the split. */
void test_three_axle_static_loads(void) {
    static sim S;
    if (load3(&S, RIGID3) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    CHECK(S.vm.na == 3 && S.vm.ns == 6 && S.vm.npos == 9);
    double *y = calloc((size_t)S.L.n, sizeof *y), *f = calloc((size_t)S.L.n, sizeof *f);
    sim_sample smp;
    CHECK_MSG(sim_trim(&S, y) == 0, "%s", ih_last_error());
    CHECK(sim_eval(&S, 0.0, y, f, &smp) == 0);
    const double x[3] = { 2.5, -1.0, -2.5 }, ms = 20000.0, mu = 50.0;
    double M = ms + 6 * mu, xc = 0.0, S1 = 0.0, S2 = 0.0;
    for (int a = 0; a < 3; a++) xc += 2 * mu * x[a] / M;
    for (int a = 0; a < 3; a++) S1 += x[a] - xc, S2 += (x[a] - xc) * (x[a] - xc);
    for (int a = 0; a < 3; a++) {
        double ref = M * 9.80665 * (S2 - (x[a] - xc) * S1) / (3 * S2 - S1 * S1);
        CHECK_REL(smp.corner[2 * a].fz + smp.corner[2 * a + 1].fz, ref, 5e-4);
        CHECK_REL(smp.corner[2 * a].fz, smp.corner[2 * a + 1].fz, 1e-9); /* laterally symmetric */
    }
    free(y);
    free(f);
    sim_free(&S);
}

/* Maxwell-Betti: the n x n compliance C (row-major) is symmetric, |C_ij - C_ji| below 1e-7 of
 * sqrt(C_ii C_jj), with a positive diagonal. */
static void check_maxwell_betti(const double *C, int n) {
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        CHECK(C[i * n + i] > 0);
        for (int j = 0; j < n; j++) worst = fmax(worst, fabs(C[i * n + j] - C[j * n + i]) / sqrt(fabs(C[i * n + i] * C[j * n + j])));
    }
    CHECK_MSG(worst < 1e-7, "compliance asymmetry %.3g", worst);
}

/* Maxwell-Betti for three axles: the trimmed compliance (9 ride coordinates) is symmetric, as for
 * two (test_compliance_symmetry). */
void test_three_axle_compliance_symmetry(void) {
    static sim S;
    if (load3(&S, RIGID3) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    int n = S.vm.npos;
    double *y0 = calloc((size_t)S.L.n, sizeof *y0), C[9 * 9];
    CHECK(n == 9 && sim_trim(&S, y0) == 0);
    CHECK_MSG(sim_compliance(&S, y0, C) == 0, "%s", ih_last_error());
    check_maxwell_betti(C, n);
    /* a load on the middle axle's wheels lifts the outer axles' (the body pivots on it) */
    CHECK(C[(VH_ZU + 2) * n + VH_ZU] < C[(VH_ZU + 2) * n + VH_ZU + 2]);
    free(y0);
    sim_free(&S);
}

/* A copy of the three-axle vehicle (or suspension) with one text replaced must be refused with
 * the message part want. */
static void refused(const char *src, const char *from, const char *to, const char *want) {
    const char *p = th_tmp(strstr(src, "susp") ? "multi_susp.ini" : "multi_vehicle.ini");
    CHECK(th_copy_edit(src, p, from, to) == 0);
    static def_vehicle v;
    static def_suspension s;
    ih_status st = strstr(src, "susp") ? ih_suspension_load_src(p, NULL, NULL, 0, &s) : ih_vehicle_load_src(p, NULL, NULL, 0, &v);
    CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), want), "%s -> %s: %s (want '%s')", from, to, ih_last_error(), want);
}

/* Numbered axles and stations: names, the checks of the vehicle and suspension files (each
 * naming the file, line, key and valid range), the CLI run, and the two-axle aliases. */
void test_multiaxle_files(void) {
    CHECK(!strcmp(ih_station_name(2, 2), "rl") && !strcmp(ih_station_name(3, 2), "2l") && !strcmp(ih_station_name(6, 11), "6r"));
    CHECK(ih_station_name(7, 0) == NULL && ih_station_name(3, 6) == NULL && ih_station_name(1, 0) == NULL);
    const char *veh = "tests/fixtures/rigid_3axle.ini", *susp = "tests/fixtures/rigid_3axle_susp.ini";
    refused(veh, "[axle.2]", "[axle.4]", "missing section [axle.2] (the axles are numbered 1 to 4");
    refused(veh, "x_m = -1.0", "x_m = 3.0", "[axle.2] x_m = 3 m is not behind [axle.1] x_m = 2.5 m");
    refused(veh, "x_m = -2.5", "", "[axle.3] missing required key 'x_m'");
    refused(veh, "[axle.3]", "[axle.rear]", "[axle.front]/[axle.rear] and numbered [axle.N] sections in one file");
    refused(veh, "cg_height_m = 1.5", "cg_height_m = 1.5\nlf_m = 2.5", "[body] lf_m: numbered axles are placed by their x_m");
    refused(veh, "x_m = 2.5", "x_m = -0.5", "the sprung CG must lie between the first and the last axle");
    refused(veh, "[axle.1]", "[axle.7]", "unknown section [axle.7]");
    refused("models/vehicles/truck_2axle.ini", "track_m = 2.05", "track_m = 2.05\nx_m = 3", "[axle.front] x_m: [axle.front] and [axle.rear] are placed by [body] lf_m");
    refused("models/vehicles/truck_2axle.ini", "lr_m = 1.735", "", "[body] missing required key 'lr_m'");
    refused(susp, "[strut.3l]", "[strut.rl]", "struts named both fl fr rl rr and 1l 1r 2l");
    refused(susp, "[suspension]", "[bar.rear]\nk_Nm_per_rad = 1e5\n\n[suspension]", "[bar.rear] names the rear axle of two");
    refused(susp, "[suspension]", "[bar.4]\nk_Nm_per_rad = 1e5\n\n[suspension]", "[bar.4]: this suspension has 3 axles");
    refused(susp, "[suspension]", "[pipe.x]\nfrom = rl.1\nto = 3l.1\nlength_m = 2\ndiameter_m = 0.02\n\n[suspension]",
            "from = 'rl.1' is not a port");
    /* the CLI runs it; a two-axle suspension on it is refused naming both files */
    char err[2048], cmd[512];
    snprintf(cmd, sizeof cmd, "run %s -o %s", RIGID3, th_tmp("rigid3"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    char *head = th_slurp(th_tmp("rigid3/trace.csv"));
    CHECK(head && strstr(head, ",fz_3r_N,") && strstr(head, ",zu_2l_m,") && !strstr(head, "_rr_"));
    free(head);
    snprintf(cmd, sizeof cmd, "run %s -o %s --set scenario.suspension=../../models/suspensions/U1.ini", RIGID3, th_tmp("rigid3_u1"));
    CHECK(th_run(cmd, err, sizeof err) == 2 && strstr(err, "has 4 struts") && strstr(err, "3 axles"));
    /* a two-axle vehicle in the numbered form is the same vehicle as in the named one (the text
     * read as if it stood beside the shipped one, for its tyre files) */
    char *t = th_slurp("models/vehicles/truck_2axle.ini"), *num = t ? malloc(strlen(t) + 64) : NULL;
    char *fr = t ? strstr(t, "[axle.front]") : NULL, *rr = t ? strstr(t, "[axle.rear]") : NULL;
    char *lf = t ? strstr(t, "lf_m = 3.265") : NULL, *lr = t ? strstr(t, "lr_m = 1.735") : NULL;
    if (num && fr && rr && lf && lr) {
        *lf = *lr = ';'; /* comment both out */
        sprintf(num, "%.*s[axle.1]\nx_m = 3.265\n%.*s[axle.2]\nx_m = -1.735\n%s", (int)(fr - t), t, (int)(rr - fr - 12), fr + 12,
                rr + 11);
        static def_vehicle v1, v2;
        CHECK(ih_vehicle_load_src("models/vehicles/truck_2axle.ini", NULL, NULL, 0, &v1) == IH_OK);
        CHECK_MSG(ih_vehicle_load_src("models/vehicles/numbered.ini", num, NULL, 0, &v2) == IH_OK, "%s", ih_last_error());
        CHECK(v2.naxle == 2 && v2.lf_m == v1.lf_m && v2.lr_m == v1.lr_m && v2.axle[1].tyre_k_N_per_m == v1.axle[1].tyre_k_N_per_m);
        CHECK(vh_axle_x(&v2, 1) == vh_axle_x(&v1, 1));
    } else CHECK_MSG(0, "models/vehicles/truck_2axle.ini changed: update this test");
    free(t);
    free(num);
}

/* What stays two-axle refuses more axles, naming the file and what is valid, and x_m strictly
 * decreasing (two axles at one position are refused). */
void test_multiaxle_refusals(void) {
    refused("tests/fixtures/rigid_3axle.ini", "x_m = -1.0", "x_m = 2.5", "[axle.2] x_m = 2.5 m is not behind [axle.1] x_m = 2.5 m");
    /* a fourth axle's left strut on a three-axle suspension makes it four axles, its right one missing (it is not
     * dropped) */
    refused("tests/fixtures/rigid_3axle_susp.ini", "[strut.3r]", "[strut.4l]\ntype = B\nA1_m2 = 0.02\nA3_m2 = 0.003\nV10_m3 = 0.003\n"
            "V20_m3 = 0.003\nV30_m3 = 0.0005\nV40_m3 = 4.5e-6\np0_Pa = 2e6\na12_bleed_m2 = 2e-5\n\n[strut.3r]", "missing section [strut.4r]");
    /* station i of a numbered suspension is axle i / 2, side i % 2 (0 left): each strut where its name puts it */
    {
        static def_suspension s;
        const char *p = th_tmp("multi_stations.ini");
        CHECK(th_copy_edit("tests/fixtures/rigid_3axle_susp.ini", p, "[strut.2r]\ntype = B\nA1_m2 = 0.02", "[strut.2r]\ntype = B\nA1_m2 = 0.021") == 0);
        CHECK(th_copy_edit(p, p, "[strut.3l]\ntype = B\nA1_m2 = 0.02", "[strut.3l]\ntype = B\nA1_m2 = 0.022") == 0);
        CHECK_MSG(ih_suspension_load_src(p, NULL, NULL, 0, &s) == IH_OK, "%s", ih_last_error());
        for (int c = 0; c < 6; c++) CHECK_MSG(s.strut[c].A1_m2 == (c == 3 ? 0.021 : c == 4 ? 0.022 : 0.02), "station %d A1 %g", c, s.strut[c].A1_m2);
    }
    /* [bar.front] is [bar.1], [bar.rear] [bar.2]: one axle's bar under both names is refused (the last read won) */
    refused("models/suspensions/U1.ini", "[strut.fl]", "[bar.front]\nk_Nm_per_rad = 1e5\n\n[bar.1]\nk_Nm_per_rad = 9e5\n\n[strut.fl]",
            "multi_susp.ini:46: [bar.1] and [bar.front] are both the bar of axle 1 (valid: one of them)");
    refused("models/suspensions/U1.ini", "[strut.fl]", "[bar.2]\nk_Nm_per_rad = 1e5\n\n[bar.rear]\nk_Nm_per_rad = 9e5\n\n[strut.fl]",
            "[bar.rear] and [bar.2] are both the bar of axle 2");
    char err[2048], cmd[512];
    snprintf(cmd, sizeof cmd, "run %s -o %s --set scenario.model=handling", RIGID3, th_tmp("rigid3_handling"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, "rigid_3axle.ini: [axle.1] tyre_file is needed for a handling run"),
              "%s", err); /* a handling model of any axle count needs its tyres */
    /* the fixed-body properties of three axles (tests/test_props_n.c): roll needs the geometry (a vehicle) */
    CHECK_MSG(th_run("props tests/fixtures/rigid_3axle_susp.ini --mode roll", err, sizeof err) == 2 &&
              strstr(err, "rigid_3axle_susp.ini has no [design] geometry: give --vehicle FILE"), "%s", err);
    snprintf(cmd, sizeof cmd, "props tests/fixtures/rigid_3axle_susp.ini --mode roll --vehicle tests/fixtures/rigid_3axle.ini -o %s",
             th_tmp("rigid3_roll.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    /* a four-strut suspension with a three-axle vehicle: the counts that do not fit, both named */
    CHECK_MSG(th_run("props models/suspensions/U1.ini --mode roll --vehicle tests/fixtures/rigid_3axle.ini", err, sizeof err) == 2 &&
              strstr(err, "rigid_3axle.ini: this vehicle has 3 axles, the suspension models/suspensions/U1.ini 4 struts (valid: "
                     "two struts per axle)"), "%s", err);
    /* the synthesis is four-strut: a three-axle vehicle for the load cases refused before any wiring is evaluated (they
     * were run through, every wiring infeasible); a design of six struts takes the numbered per-axle keys */
    snprintf(cmd, sizeof cmd, "synth --vehicle tests/fixtures/rigid_3axle.ini --types BBBB --max-pipes 0 -o %s", th_tmp("synth3"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, "rigid_3axle.ini has 3 axles: the synthesis wires four struts on "
              "two axles (valid: a two-axle vehicle)"), "%s", err);
    char *d = th_slurp("models/designs/C1.ini"), *fl = d ? strstr(d, "[vpi]") : NULL; /* C1 up to its two-axle VPI scales */
    FILE *f = fl ? fopen(th_tmp("design6.ini"), "w") : NULL;
    if (f) {
        fprintf(f, "%.*s", (int)(fl - d), d);
        for (int c = 0; c < 6; c++) fprintf(f, "[strut.%d%c]\ntype = B\n\n", c / 2 + 1, c % 2 ? 'r' : 'l');
        fclose(f);
        static def_suspension ds;
        ih_status st = ih_suspension_load_design_src(th_tmp("design6.ini"), NULL, &ds);
        CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), "design6.ini:") &&
                  strstr(ih_last_error(), ": [design] sprung_mass_front_kg: this design has 3 axles (valid: sprung_mass_N_kg and "
                         "strut_half_spacing_N_m for N = 1 .. 3; the front/rear keys are for two axles)"), "%s", ih_last_error());
        snprintf(cmd, sizeof cmd, "size %s -o %s", th_tmp("design6.ini"), th_tmp("sized6.ini"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, "this design has 3 axles"), "%s", err);
    } else CHECK_MSG(0, "models/designs/C1.ini changed: update this test");
    free(d);
}

/* Lower natural frequency (Hz) of the two-DOF system M = diag(m1, m2), K = [k11 k12; k12 k22]:
 * w^2 = (k11/m1 + k22/m2 - sqrt((k11/m1 - k22/m2)^2 + 4 k12^2 / (m1 m2))) / 2. */
static double lower_f(double m1, double m2, double k11, double k12, double k22) {
    double a = k11 / m1, b = k22 / m2;
    return sqrt(0.5 * (a + b - sqrt((a - b) * (a - b) + 4 * k12 * k12 / (m1 * m2)))) / (2 * M_PI);
}

/* Bounce and pitch of a symmetric three-axle vehicle (axles at +a, 0, -a from the CG, equal
 * stations) against the closed form. By symmetry they decouple. Each strut is a gas spring in
 * series with its oil: k_s = A^2 / (V_g / (n p_abs) + V_oil / beta) (A = A1 - A3, the bore and
 * annulus joined by the open a13; V_g = V40 at design height, where the charge carries the load;
 * V_oil = V10 + V30, the oil-only node; the gas node's oil is incompressible, MODEL.md). Bounce:
 * body m on 6 k_s over the six wheels (6 m_u) on 6 k_t. Pitch: the middle axle stands still; the
 * outer wheels move opposite (z_f = -z_r), so theta and z_f with M = diag(Iyy, 4 m_u) and
 * K = [4 k_s a^2, 4 k_s a; 4 k_s a, 4 (k_s + k_t)]. The linear model's bounce and pitch modes
 * (|lambda| / 2 pi; the wide bleeds leave them all but undamped: 9e-9 apart here) within 1e-5. */
void test_three_axle_bounce_pitch(void) {
    static sim S;
    if (load3(&S, "tests/fixtures/sym_3axle_flat.ini") != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    const double m = 18000, Iyy = 60000, mu = 60, kt = 8e5, a = 2.0, A1 = 0.006, A3 = 0.0009;
    const double A = A1 - A3, p0 = m * 9.80665 / 6 / A, Vg = 0.0007, Voil = 0.0013 + 0.0002, n = 1.4, beta = 1e9;
    double ks = A * A / (Vg / (n * (p0 + 101325.0)) + Voil / beta);
    double fb = lower_f(m, 6 * mu, 6 * ks, -6 * ks, 6 * (ks + kt));
    double fp = lower_f(Iyy, 4 * mu, 4 * ks * a * a, 4 * ks * a, 4 * (ks + kt));
    double *y0 = calloc((size_t)S.L.n, sizeof *y0);
    md_mode md[MD_MAX];
    CHECK(sim_trim(&S, y0) == 0);
    int k = md_modes(&S, y0, 30.0, md, MD_MAX), found = 0;
    for (int i = 0; i < k; i++) {
        int b = !strcmp(md[i].dof, "bounce"), p = !strcmp(md[i].dof, "pitch");
        if (b || p) CHECK_REL(md[i].f_Hz, b ? fb : fp, 1e-5);
        found |= b | 2 * p;
    }
    CHECK_MSG(found == 3, "bounce and pitch modes among %d", k);
    free(y0);
    sim_free(&S);
}

/* The symmetric three-axle vehicle over a bump at 10 m/s: each axle meets it (spacing / speed =
 * 0.2 s) after the one before, as the road under each station is read at its own distance; the
 * oil of every circuit is kept (its relative drift below 1e-9, as for two axles), after the bump
 * and on a class C road with the bogie circuit. */
void test_three_axle_bump(void) {
    char err[2048], cmd[512];
    snprintf(cmd, sizeof cmd, "run tests/fixtures/sym_3axle_bump.ini -o %s", th_tmp("sym3_bump"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    if (th_csv_read(th_tmp("sym3_bump/trace.csv"), &c) != 0) { CHECK(0); return; }
    double first[3] = { NAN, NAN, NAN };
    for (int a = 0; a < 3; a++) {
        char name[32];
        snprintf(name, sizeof name, "road_%dl_m", a + 1);
        int k = th_csv_col(&c, name), t = th_csv_col(&c, "t_s");
        for (long r = 0; k >= 0 && r < c.nrow && isnan(first[a]); r++)
            if (th_csv_at(&c, r, k) > 0) first[a] = th_csv_at(&c, r, t);
    }
    th_csv_free(&c);
    CHECK_NEAR(first[0], 0.5, 0.0021); /* 5 m at 10 m/s, to the output step */
    CHECK_NEAR(first[1] - first[0], 0.2, 0.0021);
    CHECK_NEAR(first[2] - first[1], 0.2, 0.0021);
    snprintf(cmd, sizeof cmd, "%s", th_tmp("sym3_bump/summary.json"));
    CHECK(th_json_number(cmd, "oil_mass_error_rel_max") < 1e-9);
    CHECK(th_json_number(cmd, "pitch_max_deg") > 0.1); /* the bump pitches the body */
    /* 10 s of an ISO 8608 class C road at 60 km/h with the bogie circuit (oil flowing between
     * the tandem's struts): each circuit keeps its oil */
    snprintf(cmd, sizeof cmd, "run tests/fixtures/sym_3axle_bump.ini -o %s --set scenario.suspension=sym_3axle_bogie_susp.ini "
             "--set road.random_class=C --set road.random_length_m=200 --set scenario.speed_kmh=60 --set scenario.duration_s=10 "
             "--set output.step_s=0.01", th_tmp("sym3_road"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "%s", th_tmp("sym3_road/summary.json"));
    CHECK(th_json_number(cmd, "oil_mass_error_rel_max") < 1e-9 && th_json_number(cmd, "az_rms_mps2") > 0.1);
}

/* Static axle loads (sum of the axle's two tyres) of a trimmed three-axle scenario. */
static int axle_loads(const char *scenario, double F[3]) {
    static sim S;
    if (load3(&S, scenario) != 0) return -1;
    double *y = calloc((size_t)S.L.n, sizeof *y), *f = calloc((size_t)S.L.n, sizeof *f);
    sim_sample smp;
    int rc = y && f && sim_trim(&S, y) == 0 && sim_eval(&S, 0.0, y, f, &smp) == 0 ? 0 : -1;
    for (int a = 0; rc == 0 && a < 3; a++) F[a] = smp.corner[2 * a].fz + smp.corner[2 * a + 1].fz;
    free(y);
    free(f);
    sim_free(&S);
    return rc;
}

/* Bogie equalisation: the symmetric three-axle vehicle with its rear left wheel on a 50 mm block.
 * With the tandem's bores piped per side each side of the bogie is one static group: one pressure
 * on equal areas, so its two struts carry equal forces whatever the block, the two bogie axles
 * equal loads, and the vehicle is statically determinate: the front axle (x = 2 m) carries
 * W (0 - x_b) / (2 - x_b) of the whole weight W about the bogie's centre x_b = -1 m, a third (the
 * wheels' masses stand symmetrically about the CG). Unconnected, the blocked axle takes more: the
 * block compresses its station's springs (here some 9 % between the bogie axles). */
void test_three_axle_bogie_equalisation(void) {
    double Fb[3], Fu[3], W = (18000 + 6 * 60) * 9.80665;
    CHECK_MSG(axle_loads("tests/fixtures/sym_3axle_block_bogie.ini", Fb) == 0, "%s", ih_last_error());
    CHECK_MSG(axle_loads("tests/fixtures/sym_3axle_block.ini", Fu) == 0, "%s", ih_last_error());
    CHECK_REL(Fb[1], Fb[2], 1e-9);
    CHECK_REL(Fb[0], W / 3, 1e-6);
    CHECK_REL(Fb[0] + Fb[1] + Fb[2], W, 1e-9);
    CHECK_MSG(Fu[2] / Fu[1] - 1 > 0.05, "unconnected: bogie axles %.6g and %.6g N", Fu[1], Fu[2]);
}

/* The asymmetric three-axle scenario with the sprung mass scaled by k, trimmed; its sample. */
static int trim_asym(double k, sim *S, double **y, sim_sample *smp) {
    static def_scenario scn;
    static def_vehicle v;
    static def_suspension s;
    if (ih_scenario_load_src("tests/fixtures/asym_3axle_flat.ini", NULL, 0, NULL, 0, &scn) != IH_OK ||
        ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &s) != IH_OK)
        return -1;
    v.mass_kg *= k;
    if (sim_init(S, &v, &s, &scn) != 0) return -1;
    *y = calloc((size_t)S->L.n, sizeof **y);
    double *f = calloc((size_t)S->L.n, sizeof *f);
    int rc = *y && f && sim_trim(S, *y) == 0 && sim_eval(S, 0.0, *y, f, smp) == 0 ? 0 : -1;
    free(f);
    return rc;
}

/* Every per-axle quantity read from its own axle: a three-axle vehicle whose axles differ in
 * position, track, strut spacing, tyre rate and unsprung mass, the CG 5 cm left of the centre line,
 * bars of different rates on axles 1 and 3. (1) The trim is an equilibrium of the whole vehicle:
 * the tyre loads carry its weight (body and wheels), their moments about the CG balance the
 * wheels' weights (pitch) and the body's offset weight (roll). (2) The trimmed compliance C (9
 * ride coordinates) inverts a stiffness built here from the kinematics of MODEL.md, Vehicle: strut
 * i at y_i = +-ts_a - e, x_a on the rigid beam of axle a (it moves (1/2 + ts/T) of its own wheel's
 * height and (1/2 - ts/T) of the other's), defl_i = g_i . q with
 * g_i = (1/2 + ts/T) e_own + (1/2 - ts/T) e_other - e_z - y_i e_phi + x_a e_theta, so
 * K = sum_i k_i g_i g_i^T + sum_a k_bar,a r_a r_a^T (r_a = (g_l - g_r) / (2 ts_a)) + kt_a on each
 * wheel; k_i each strut's static rate from two trims with the sprung mass 0.5 % lighter and heavier
 * (its gas force against its compression: the strut's law alone). (3) The linear model's road
 * inputs lag by the axles' distances behind the first, 3.5 and 5 m. */
void test_three_axle_asym_compliance(void) {
    static sim S, Sm, Sp;
    double *y = NULL, *ym = NULL, *yp = NULL;
    sim_sample smp, sm, sp;
    int ok = trim_asym(1.0, &S, &y, &smp) == 0 && trim_asym(0.995, &Sm, &ym, &sm) == 0 && trim_asym(1.005, &Sp, &yp, &sp) == 0;
    CHECK_MSG(ok, "%s", ih_last_error());
    const double x[3] = { 2.6, -0.9, -2.4 }, T[3] = { 2.1, 1.9, 2.0 }, ts[3] = { 0.9, 0.75, 0.85 };
    const double kt[3] = { 6e5, 8e5, 1e6 }, mu[3] = { 80, 60, 70 }, kbar[3] = { 3e5, 0, 1e5 }, ms = 18000, e = 0.05, g = 9.80665;
    if (ok) {
        double Fz = 0, My = 0, Mx = 0, Wu = 0, Mu = 0;
        for (int c = 0; c < 6; c++) {
            int a = c / 2;
            double yt = (c % 2 ? -0.5 : 0.5) * T[a];
            Fz += smp.corner[c].fz;
            My += smp.corner[c].fz * x[a];
            Mx += smp.corner[c].fz * yt;
            Wu += mu[a] * g;
            Mu += mu[a] * g * x[a];
        }
        CHECK_REL(Fz, ms * g + Wu, 1e-9);
        CHECK_NEAR(My, Mu, 1e-9 * ms * g);
        CHECK_NEAR(Mx, ms * g * e, 1e-9 * ms * g);
        double ks[6];
        for (int c = 0; c < 6; c++) {
            double fm = sm.fstrut[c] - sm.corner[c].fstop - sm.corner[c].fbar, fp = sp.fstrut[c] - sp.corner[c].fstop - sp.corner[c].fbar;
            ks[c] = (fp - fm) / (sp.corner[c].defl - sm.corner[c].defl);
            CHECK(ks[c] > 1e5 && ks[c] < 1e6);
        }
        enum { N = 9 };
        double K[N][N] = { { 0 } }, G[6][N] = { { 0 } }, C[N * N];
        for (int c = 0; c < 6; c++) {
            int a = c / 2, side = c % 2 ? -1 : 1;
            G[c][3 + c] += 0.5 + ts[a] / T[a];
            G[c][3 + (c ^ 1)] += 0.5 - ts[a] / T[a];
            G[c][0] -= 1.0;
            G[c][1] -= side * ts[a] - e;
            G[c][2] += x[a];
            K[3 + c][3 + c] += kt[a];
        }
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++) {
                for (int c = 0; c < 6; c++) K[i][j] += ks[c] * G[c][i] * G[c][j];
                for (int a = 0; a < 3; a++) {
                    double ri = (G[2 * a][i] - G[2 * a + 1][i]) / (2 * ts[a]), rj = (G[2 * a][j] - G[2 * a + 1][j]) / (2 * ts[a]);
                    K[i][j] += kbar[a] * ri * rj;
                }
            }
        for (int c = 0; c < 6; c++) CHECK(S.vm.tyre_ds[c] == smp.corner[c].tyre_defl); /* the trim's, every station */
        CHECK_MSG(sim_compliance(&S, y, C) == 0, "%s", ih_last_error());
        double worst = 0.0;
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++) {
                double ck = 0.0;
                for (int k = 0; k < N; k++) ck += C[i * N + k] * K[k][j];
                worst = fmax(worst, fabs(ck - (i == j)));
            }
        CHECK_MSG(worst < 2e-4, "C K - I: %.3g", worst); /* measured 1.9e-5 */
        ln_model M;
        CHECK(ln_linearize(&S, y, &M) == 0);
        const double lag[6] = { 0, 0, 3.5, 3.5, 5.0, 5.0 };
        for (int c = 0; c < 6; c++) CHECK_NEAR(M.lag_m[c], lag[c], 1e-12);
        ln_free(&M);
    }
    free(y);
    free(ym);
    free(yp);
    sim_free(&S);
    sim_free(&Sm);
    sim_free(&Sp);
}

/* The analytic ride Jacobian of three axles against central differences of the right-hand side,
 * on the ride core's rows and columns (positions and velocities): the asymmetric vehicle with
 * damped tyres of different rates per axle and seal friction on every strut, its rear axle on the 5 cm bump (t = 1.05 s: the road's
 * rate reaches the last stations' tyre damping), the body and wheels moving. Each entry is scaled
 * by its column's typical change (1 cm, 0.1 m/s) against its row's largest. */
void test_three_axle_jacobian(void) {
    static def_scenario scn;
    static def_vehicle v;
    static def_suspension s;
    static sim S;
    if (ih_scenario_load_src("tests/fixtures/sym_3axle_bump.ini", NULL, 0, NULL, 0, &scn) != IH_OK ||
        ih_vehicle_load_src("tests/fixtures/asym_3axle.ini", NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src("tests/fixtures/asym_3axle_susp.ini", NULL, NULL, 0, &s) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return;
    }
    for (int a = 0; a < 3; a++) v.axle[a].tyre_c_Ns_per_m = 1000.0 * (a + 1);
    for (int c = 0; c < 6; c++) { /* seal friction as test_analytic_jacobian's, heavier towards the rear */
        ih_strut_def *st = &s.strut[c];
        st->friction_coulomb_N = 100.0 * (c + 1);
        st->friction_pressure_m2 = 4e-5;
        st->friction_static_ratio = 1.5;
        st->friction_stribeck_mps = 0.05;
        st->friction_viscous_Ns_per_m = 800;
        st->friction_smoothing_mps = 0.003;
    }
    if (sim_init(&S, &v, &s, &scn) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    int n = S.L.n, np = S.vm.npos;
    double *y = calloc((size_t)n, sizeof *y), *f = calloc((size_t)n, sizeof *f), *fp = calloc((size_t)n, sizeof *fp);
    double *fm = calloc((size_t)n, sizeof *fm), *J = calloc((size_t)n * (size_t)n, sizeof *J);
    CHECK(sim_trim(&S, y) == 0);
    for (int i = 0; i < np; i++) y[S.L.vel + i] = 0.05 * sin(1.0 + 2.0 * i); /* every coordinate moving */
    const double t = 1.05;
    CHECK(sim_eval(&S, t, y, f, NULL) == 0 && sim_jacobian(&S, t, y, f, J) == 0);
    double worst = 0.0;
    for (int r = 0; r < np; r++) {
        int i = S.L.vel + r;
        double Jd[2 * VH_NPOS_MAX], rs = 0.0;
        for (int k = 0; k < 2 * np; k++) {
            int j = k < np ? S.L.pos + k : S.L.vel + k - np;
            double sc = k < np ? 0.01 : 0.1, h = (k < np ? 1e-8 : 1e-6), y0 = y[j];
            y[j] = y0 + h;
            sim_eval(&S, t, y, fp, NULL);
            y[j] = y0 - h;
            sim_eval(&S, t, y, fm, NULL);
            y[j] = y0;
            Jd[k] = (fp[i] - fm[i]) / (2 * h);
            rs = fmax(rs, fabs(Jd[k]) * sc);
        }
        for (int k = 0; k < 2 * np; k++) {
            int j = k < np ? S.L.pos + k : S.L.vel + k - np;
            worst = fmax(worst, fabs(J[i + (size_t)j * n] - Jd[k]) * (k < np ? 0.01 : 0.1) / rs);
        }
    }
    CHECK_MSG(worst < 1e-6, "scaled error %.3g", worst); /* measured 1.6e-9 */
    free(y);
    free(f);
    free(fp);
    free(fm);
    free(J);
    sim_free(&S);
}

/* Six axles (the most the engine takes): unequal spacings, tyres and wheels, two circuits (the
 * front pair and the rear tandem piped per side). The trimmed compliance (15 ride coordinates) is
 * symmetric (Maxwell-Betti); over a bump under the left track each axle meets it its distance
 * behind the first / speed later and every circuit keeps its oil; a second run is byte-identical. */
void test_six_axle(void) {
    static sim S;
    if (load3(&S, "tests/fixtures/six_axle_bump.ini") != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    int n = S.vm.npos;
    CHECK(S.vm.na == 6 && S.vm.ns == 12 && n == 15);
    double *y0 = calloc((size_t)S.L.n, sizeof *y0), *C = calloc((size_t)(n * n), sizeof *C);
    CHECK(sim_trim(&S, y0) == 0);
    CHECK_MSG(sim_compliance(&S, y0, C) == 0, "%s", ih_last_error());
    check_maxwell_betti(C, n);
    free(y0);
    free(C);
    sim_free(&S);
    char err[2048], cmd[512];
    for (int k = 0; k < 2; k++) {
        snprintf(cmd, sizeof cmd, "run tests/fixtures/six_axle_bump.ini -o %s", th_tmp(k ? "six_bump2" : "six_bump"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    }
    char *t1 = th_slurp(th_tmp("six_bump/trace.csv")), *t2 = th_slurp(th_tmp("six_bump2/trace.csv"));
    CHECK(t1 && t2 && !strcmp(t1, t2));
    free(t1);
    free(t2);
    th_csv c;
    if (th_csv_read(th_tmp("six_bump/trace.csv"), &c) != 0) { CHECK(0); return; }
    const double x[6] = { 4.0, 2.6, 1.2, -0.8, -2.2, -3.6 };
    int tc = th_csv_col(&c, "t_s");
    /* the summary's extremes are over all twelve stations (here the largest compression is the last axle's) */
    double dmax = -INFINITY, fmin = INFINITY;
    int amax = -1;
    for (int k = 0; k < 12; k++) {
        char name[32];
        snprintf(name, sizeof name, "defl_%d%c_m", k / 2 + 1, k % 2 ? 'r' : 'l');
        int jd = th_csv_col(&c, name);
        snprintf(name, sizeof name, "fz_%d%c_N", k / 2 + 1, k % 2 ? 'r' : 'l');
        int jf = th_csv_col(&c, name);
        CHECK(jd >= 0 && jf >= 0);
        for (long r = 0; jd >= 0 && jf >= 0 && r < c.nrow; r++) {
            if (th_csv_at(&c, r, jd) > dmax) dmax = th_csv_at(&c, r, jd), amax = k / 2;
            fmin = fmin < th_csv_at(&c, r, jf) ? fmin : th_csv_at(&c, r, jf);
        }
    }
    CHECK(amax == 5);
    CHECK_REL(th_json_number(th_tmp("six_bump/summary.json"), "defl_max_m"), dmax, 1e-8);
    CHECK_REL(th_json_number(th_tmp("six_bump/summary.json"), "fz_min_N"), fmin, 1e-8);
    for (int a = 0; a < 6; a++) {
        char name[32];
        double first = NAN;
        snprintf(name, sizeof name, "road_%dl_m", a + 1);
        int k = th_csv_col(&c, name);
        for (long r = 0; k >= 0 && r < c.nrow && isnan(first); r++)
            if (th_csv_at(&c, r, k) > 0) first = th_csv_at(&c, r, tc);
        CHECK_NEAR(first, 0.5 + (x[0] - x[a]) / 10.0, 0.0021); /* 5 m, then the axle's distance, at 10 m/s */
        snprintf(name, sizeof name, "road_%dr_m", a + 1);
        k = th_csv_col(&c, name);
        for (long r = 0; k >= 0 && r < c.nrow; r++) CHECK(th_csv_at(&c, r, k) == 0.0);
    }
    th_csv_free(&c);
    snprintf(cmd, sizeof cmd, "%s", th_tmp("six_bump/summary.json"));
    CHECK(th_json_number(cmd, "oil_mass_error_rel_max") < 1e-9 && th_json_number(cmd, "roll_max_deg") > 0.1);
}

/* CVODE stops where each axle's wheels meet a kink of the road: the symmetric three-axle vehicle's
 * bump (5 to 6 m, 10 m/s) gives its edges for every axle, 0.2 s apart (axles 2 m apart). */
void test_three_axle_breaks(void) {
    run_ctx *R = calloc(1, sizeof *R);
    if (!R || load3(&R->S, "tests/fixtures/sym_3axle_bump.ini") != 0) { CHECK_MSG(0, "%s", ih_last_error()); free(R); return; }
    run_find_breaks(R);
    for (int a = 0; a < 3; a++)
        for (int e = 0; e < 2; e++) {
            double t = 0.5 + 0.1 * e + 0.2 * a;
            int found = 0;
            for (int i = 0; i < R->nbreak; i++) found |= fabs(R->breaks[i] - t) < 1e-12;
            CHECK_MSG(found, "no stop at %g s (axle %d)", t, a + 1);
        }
    sim_free(&R->S);
    free(R);
}

/* The tyre damping's reference compression ds (F = delta (kt + ct / ds delta')) of a wheel that
 * hangs free at the trim keeps its first estimate, which must stay a compression: six axles with
 * the sprung CG 0.3 m behind the first, where the rigid-beam estimate gives the last axle a negative
 * share (-12 %). A negative ds would turn that tyre's damping into a source when it touches down. */
void test_six_axle_lifted_tyre_damping(void) {
    static def_scenario scn;
    static def_vehicle v;
    static def_suspension s;
    static sim S;
    if (ih_scenario_load_src("tests/fixtures/six_axle_bump.ini", NULL, 0, NULL, 0, &scn) != IH_OK ||
        ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &s) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return;
    }
    const double x[6] = { 0.3, -0.2, -2, -4, -6, -8 };
    for (int a = 0; a < 6; a++) v.axle[a].x_m = x[a];
    v.lf_m = x[0], v.lr_m = -x[5];
    double share[IH_MAX_AXLE];
    vh_static_shares(&v, share);
    CHECK(share[5] < 0); /* the case this test is about */
    if (sim_init(&S, &v, &s, &scn) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    double *y = calloc((size_t)S.L.n, sizeof *y);
    CHECK(sim_trim(&S, y) == 0);
    for (int c = 0; c < S.vm.ns; c++) CHECK_MSG(S.vm.tyre_ds[c] > 0, "station %d: ds %g m", c, S.vm.tyre_ds[c]);
    /* the last axle hangs free at the trim (its share is its weight's alone) */
    double *f = calloc((size_t)S.L.n, sizeof *f);
    sim_sample smp;
    CHECK(sim_eval(&S, 0.0, y, f, &smp) == 0 && smp.corner[10].fz == 0.0);
    free(y);
    free(f);
    sim_free(&S);
}

/* The linear model's road inputs reach every axle: at 0.001 Hz (quasi-static) the symmetric
 * three-axle vehicle's body follows a rise of the left track by half of it and rolls by it over
 * the track (2 m); the road met by both tracks independently gives |H| = sqrt(0.5^2 + 0.5^2); and
 * the response of the three-axle rigid body to a class C road (independent tracks of one spectrum)
 * is left-right symmetric at every axle and the road's spectrum through the frequency responses. */
void test_three_axle_frf(void) {
    char err[2048], cmd[512];
    const char *F = "tests/fixtures/sym_3axle_bump.ini";
    snprintf(cmd, sizeof cmd, "frf %s --in track_left_m --out z_m,roll_rad --f 0.001:0.001:1 -o %s", F, th_tmp("sym3_frf_left.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "frf %s --in road_m --out z_m --f 0.001:0.001:1 -o %s", F, th_tmp("sym3_frf_road.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    if (th_csv_read(th_tmp("sym3_frf_left.csv"), &c) == 0) {
        CHECK_REL(th_csv_at(&c, 0, th_csv_col(&c, "z_m_per_m_mag")), 0.5, 1e-5);
        CHECK_REL(th_csv_at(&c, 0, th_csv_col(&c, "roll_rad_per_m_mag")), 0.5, 1e-5);
        th_csv_free(&c);
    } else CHECK(0);
    if (th_csv_read(th_tmp("sym3_frf_road.csv"), &c) == 0) {
        CHECK_REL(th_csv_at(&c, 0, th_csv_col(&c, "z_m_per_m_mag")), sqrt(0.5), 1e-5);
        th_csv_free(&c);
    } else CHECK(0);
    /* the road: the three-axle rigid body on its damped tyres (the symmetric vehicle's modes are all but undamped: its
     * resonances are narrower than any frequency grid) */
    snprintf(cmd, sizeof cmd, "frf %s --road-class C --tangent -o %s", RIGID3, th_tmp("sym3_frf_C.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    char *j = th_slurp(th_tmp("sym3_frf_C.json"));
    for (int a = 0; j && a < 3; a++) { /* "travel_rms_m": { "1l": v, "1r": v, ... } */
        char key[16];
        double v[2] = { NAN, NAN };
        for (int side = 0; side < 2; side++) {
            snprintf(key, sizeof key, "\"%d%c\":", a + 1, side ? 'r' : 'l');
            const char *p = strstr(strstr(j, "\"travel_rms_m\"") ? strstr(j, "\"travel_rms_m\"") : j, key);
            if (p) v[side] = atof(p + strlen(key));
        }
        CHECK_MSG(v[0] > 1e-6 && fabs(v[1] / v[0] - 1) < 1e-4, "axle %d travel RMS %g and %g m", a + 1, v[0], v[1]);
    }
    CHECK(j != NULL);
    /* and its travel RMS is the road's spectrum through each axle's frequency response: Gd(n) =
     * Gd(n0) (n / n0)^-2 (class C: 256e-6 m^3, n0 = 0.1 cycles/m) over the generator's band 0.011 to
     * 2.83 cycles/m, G(f) = Gd(f / u) / u, integrated over |H|^2 of road_m (the two tracks' powers
     * summed), here by trapezoids on 1500 log-spaced frequencies */
    snprintf(cmd, sizeof cmd, "frf %s --in road_m --out defl_1l_m,defl_2l_m,defl_3l_m --f %.17g:%.17g:1500 -o %s", RIGID3,
             0.011 * 30 / 3.6, 2.83 * 30 / 3.6, th_tmp("sym3_frf_band.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    if (j && th_csv_read(th_tmp("sym3_frf_band.csv"), &c) == 0) {
        const double u = 30 / 3.6;
        for (int a = 0; a < 3; a++) {
            char col[32], key[16];
            snprintf(col, sizeof col, "defl_%dl_m_per_m_mag", a + 1);
            int k = th_csv_col(&c, col), fc = th_csv_col(&c, "f_Hz");
            double var = 0.0, prev = 0.0, prev_f = 0.0;
            for (long r = 0; k >= 0 && r < c.nrow; r++) {
                double f = th_csv_at(&c, r, fc), h = th_csv_at(&c, r, k), g = 256e-6 * pow(f / u / 0.1, -2.0) / u, v = h * h * g;
                if (r > 0) var += 0.5 * (v + prev) * (f - prev_f);
                prev = v, prev_f = f;
            }
            snprintf(key, sizeof key, "\"%dl\":", a + 1);
            const char *p = strstr(strstr(j, "\"travel_rms_m\""), key);
            CHECK_MSG(k >= 0 && p && fabs(sqrt(var) / atof(p + strlen(key)) - 1) < 2e-3, "axle %d: travel RMS %g m from the FRF, %g m",
                      a + 1, sqrt(var), p ? atof(p + strlen(key)) : NAN);
        }
        th_csv_free(&c);
    } else CHECK(0);
    free(j);
}
