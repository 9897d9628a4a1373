/* Fixed-body properties of any axle count (issue 22, docs/ANALYSIS.md "Any number of axles"): the
 * mode shapes' orthogonality and their two-axle reduction to the paper's Fig. 14, the mode
 * stiffnesses of equal unconnected struts and of a bogie circuit against closed forms derived
 * here, Maxwell-Betti symmetry of the fixed-body stiffness, feasibility and the CLI. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "analysis/props.h"
#include "io/model_files.h"
#include "ihsim/ihsim_analysis.h"

#define SYM3_V "tests/fixtures/sym_3axle.ini"
#define SYM3_U "tests/fixtures/sym_3axle_susp.ini"
#define SYM3_B "tests/fixtures/sym_3axle_bogie_susp.ini"

/* A fixed body of suspension sp with vehicle vp (NULL: none), or NULL with a failed check. */
static ih_fixed_body *body(const char *sp, const char *vp, ih_suspension_def *s, ih_vehicle_def *v) {
    ih_fixed_body *b = NULL;
    int ok = ih_suspension_load(sp, NULL, 0, s) == IH_OK && (!vp || ih_vehicle_load(vp, NULL, 0, v) == IH_OK) &&
             ih_fixed_body_create(s, vp ? v : NULL, &b) == IH_OK;
    CHECK_MSG(ok, "%s: %s", sp, ih_last_error());
    return ok ? b : NULL;
}

static void release(ih_fixed_body *b, ih_suspension_def *s, ih_vehicle_def *v, int have_v) {
    ih_fixed_body_free(b);
    ih_suspension_def_release(s);
    if (have_v) ih_vehicle_def_release(v);
}

/* Every pair of the body's 2N shapes orthogonal over the stations, each with max |entry| 1. */
static void check_orthogonal(const ih_fixed_body *b) {
    int n = ih_fixed_body_mode_count(b), ns = 2 * ih_fixed_body_axles(b);
    CHECK(n == ns);
    double S[IH_PROPS_MAX_MODE][IH_PROPS_MAX_MODE];
    for (int i = 0; i < n; i++) {
        CHECK(ih_fixed_body_mode_shape(b, i, S[i]) == IH_OK);
        double mx = 0.0;
        for (int c = 0; c < ns; c++) mx = fmax(mx, fabs(S[i][c]));
        CHECK_NEAR(mx, 1.0, 1e-15);
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < i; j++) {
            double d = 0.0;
            for (int c = 0; c < ns; c++) d += S[i][c] * S[j][c];
            CHECK_MSG(fabs(d) < 1e-12, "%s . %s = %g", ih_fixed_body_mode_name(b, i), ih_fixed_body_mode_name(b, j), d);
        }
}

/* Shapes: two axles the paper's Fig. 14 exactly (bounce, roll, pitch, warp); three symmetric axles
 * at x = 2, 0, -2 m the Legendre-like polynomials 1, x / 2 and (3 x^2 / 8 - 1) scaled to max 1, i.e.
 * {1, 0, -1} and {0.5, -1, 0.5}; orthogonal for asymmetric three axles, six axles and no vehicle. */
void test_props_n_shapes(void) {
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_fixed_body *b = body("models/suspensions/U1.ini", NULL, &s, &v);
    static const double fig14[4][4] = { { 1, 1, 1, 1 }, { 1, -1, 1, -1 }, { 1, 1, -1, -1 }, { 1, -1, -1, 1 } };
    static const char *const names2[4] = { "bounce", "roll", "pitch", "warp" };
    for (int i = 0; b && i < 4; i++) {
        double d[4];
        CHECK(ih_fixed_body_mode_shape(b, i, d) == IH_OK && !strcmp(ih_fixed_body_mode_name(b, i), names2[i]));
        for (int c = 0; c < 4; c++) CHECK(d[c] == fig14[i][c]);
    }
    CHECK(b && ih_fixed_body_mode_count(b) == 4 && ih_fixed_body_mode_shape(b, 4, (double[4]){ 0 }) == IH_ERR_INPUT);
    if (b) release(b, &s, &v, 0);
    b = body(SYM3_U, SYM3_V, &s, &v);
    static const char *const names3[6] = { "bounce", "roll", "pitch", "twist1", "bend2", "twist2" };
    static const double sym3[6][6] = { { 1, 1, 1, 1, 1, 1 },         { 1, -1, 1, -1, 1, -1 },       { 1, 1, 0, 0, -1, -1 },
                                       { 1, -1, 0, 0, -1, 1 },       { 0.5, 0.5, -1, -1, 0.5, 0.5 }, { 0.5, -0.5, -1, 1, 0.5, -0.5 } };
    for (int i = 0; b && i < 6; i++) {
        double d[6];
        CHECK(ih_fixed_body_mode_shape(b, i, d) == IH_OK && !strcmp(ih_fixed_body_mode_name(b, i), names3[i]));
        for (int c = 0; c < 6; c++) CHECK_NEAR(d[c], sym3[i][c], 1e-15);
    }
    if (b) { check_orthogonal(b); release(b, &s, &v, 1); }
    const char *more[][2] = { { "tests/fixtures/asym_3axle_susp.ini", "tests/fixtures/asym_3axle.ini" },
                              { "tests/fixtures/six_axle_susp.ini", NULL }, { SYM3_B, NULL } };
    for (size_t k = 0; k < sizeof more / sizeof *more; k++) {
        if (more[k][1]) {
            char *t = th_slurp(more[k][1]);
            CHECK(t && strstr(t, "[axle.3]"));
            free(t);
        }
        b = body(more[k][0], more[k][1], &s, &v);
        if (b) { check_orthogonal(b); release(b, &s, &v, more[k][1] != NULL); }
    }
}

/* The gas rate of a strut B at design height, the fixed-body model's (incompressible oil,
 * src/fluid/statics.c): k = n p_abs A^2 / V40 with p0 A = W / 6 (sym_3axle_susp.ini). */
static double gas_rate(void) {
    const double A = 0.006 - 0.0009, p0 = 18000 * 9.80665 / 6 / A, V = 0.0007, n = 1.4;
    return n * (p0 + 101325.0) * A * A / V;
}

/* Mode i's stiffness at design height (body free for articulations) and the per-axle rates. */
static double mode_k(const ih_fixed_body *b, int i, double *axle) {
    double kt = NAN, kf;
    CHECK_MSG(ih_fixed_body_mode_stiffness(b, i, 0.0, axle, &kt, &kf) == IH_OK, "%s", ih_last_error());
    return kt;
}

/* The symmetric three-axle vehicle with suspension sp: its body (NULL with a failed check), *k the
 * strut's gas rate, and the bounce both suspensions share checked: 6 k, 2 k per axle (each pair
 * of the bogie circuit compresses its joint gas 2 V40 by 2 A x: (k/2) 2 per strut). */
static ih_fixed_body *sym3(const char *sp, ih_suspension_def *s, ih_vehicle_def *v, double *k) {
    ih_fixed_body *b = body(sp, SYM3_V, s, v);
    double ax[6];
    *k = gas_rate();
    if (!b) return NULL;
    CHECK_REL(mode_k(b, 0, ax), 6 * *k, 1e-7);
    for (int a = 0; a < 3; a++) CHECK_REL(ax[a], 2 * *k, 1e-7);
    return b;
}

/* Six equal unconnected struts of rate k on axles at x = 2, 0, -2 m, half spacing ts = 0.9 m:
 * bounce sum k s^2 = 6 k (2 k per axle), roll 2 k ts^2 per axle, pitch sum k x^2 = 16 k, and, the
 * shapes orthogonal to the body's heave, roll and pitch under equal struts, each articulation
 * sum k s_i^2 (the body's condensation adds nothing): twist1 4 k, bend2 and twist2 3 k. */
void test_props_n_unconnected(void) {
    ih_suspension_def s;
    ih_vehicle_def v;
    double k, ax[6];
    ih_fixed_body *b = sym3(SYM3_U, &s, &v, &k);
    if (!b) return;
    CHECK_REL(mode_k(b, 1, ax), 3 * 2 * k * 0.81, 1e-7);
    for (int a = 0; a < 3; a++) CHECK_REL(ax[a], 2 * k * 0.81, 1e-7);
    CHECK_REL(mode_k(b, 2, ax), 16 * k, 1e-7);
    static const double want[3] = { 4, 3, 3 };
    for (int i = 3; i < 6; i++) CHECK_REL(mode_k(b, i, NULL), want[i - 3] * k, 1e-7);
    ih_props p;
    CHECK(ih_suspension_props_of(&s, &v, &p) == IH_OK);
    CHECK(p.naxle == 3 && p.nmode == 6 && p.nfree == 0 && p.feasible && p.dof == 6 && p.lesis_order == 12 - 6);
    CHECK(isnan(p.k_warp_Nm_per_rad) && isnan(p.vpi_quantitative) && isnan(p.k_bounce_front_N_per_m));
    CHECK_REL(p.k_pitch_Nm_per_rad, 16 * k, 1e-7);
    /* each axle's corner mass: the rigid beam on equal tyres at symmetric axles, W / 6 */
    for (int a = 0; a < 3; a++) CHECK_REL(p.f_bounce_axle_Hz[a], sqrt(2 * k / (2 * 3000.0)) / (2 * M_PI), 1e-7);
    release(b, &s, &v, 1);
    /* a bar of rate kb on axle 2 only: its forces +-kb (dl - dr) / (4 ts^2) add kb / ts^2 to that
     * axle's d_l - d_r under the roll shape, so kb to its roll rate; the other axles keep 2 k ts^2 */
    const char *barred = th_tmp("sym3_bar2.ini");
    CHECK(th_copy_edit(SYM3_U, barred, "[strut.1l]", "[bar.2]\nk_Nm_per_rad = 1e5\n\n[strut.1l]") == 0);
    if (!(b = body(barred, SYM3_V, &s, &v))) return;
    CHECK_REL(mode_k(b, 1, ax), 3 * 2 * k * 0.81 + 1e5, 1e-7);
    for (int a = 0; a < 3; a++) CHECK_REL(ax[a], 2 * k * 0.81 + (a == 1 ? 1e5 : 0.0), 1e-7);
    release(b, &s, &v, 1);
    /* the same on the last axle, past the two-axle pair (r4 review) */
    CHECK(th_copy_edit(SYM3_U, barred, "[strut.1l]", "[bar.3]\nk_Nm_per_rad = 2e5\n\n[strut.1l]") == 0);
    if (!(b = body(barred, SYM3_V, &s, &v))) return;
    CHECK_REL(mode_k(b, 1, ax), 3 * 2 * k * 0.81 + 2e5, 1e-7);
    for (int a = 0; a < 3; a++) CHECK_REL(ax[a], 2 * k * 0.81 + (a == 2 ? 2e5 : 0.0), 1e-7);
    release(b, &s, &v, 1);
}

/* The bogie circuit (axles 2 and 3 piped per side): each side's pair is one gas of 2 V40, so its
 * fixed-body stiffness is (k / 2) [1 1; 1 1], blind to the pair moving opposite (incompressible
 * oil). bend2 {0.5, -1, 0.5} with the body free to heave c1 and pitch c2 (x = 2, 0, -2): c1 = 0,
 * c2 = 1/4 leave {0, -1, 1}, the bogie rocking alone: 0. twist1 {1, 0, -1} against the body's roll
 * c: E = 2 [k (1 - c)^2 + k/2 (1 + 2c)^2], least at c = 0: 3 k. twist2 {0.5, -1, 0.5}: E = 2 [k
 * (0.5 - c)^2 + k/2 (0.5 + 2c)^2], c = 0: 0.75 k. Fixed body: bounce 2 k per axle (as
 * unconnected), pitch 8 k + 0 + 4 k = 12 k. Two free articulations (each side's rocking), DOF 4. */
void test_props_n_bogie(void) {
    ih_suspension_def s;
    ih_vehicle_def v;
    double k;
    ih_fixed_body *b = sym3(SYM3_B, &s, &v, &k);
    if (!b) return;
    CHECK_REL(mode_k(b, 2, NULL), 12 * k, 1e-7);
    CHECK_REL(mode_k(b, 3, NULL), 3 * k, 1e-7);
    CHECK_NEAR(mode_k(b, 4, NULL), 0.0, 1e-7 * k);
    CHECK_REL(mode_k(b, 5, NULL), 0.75 * k, 1e-7);
    ih_props p;
    CHECK(ih_suspension_props_of(&s, &v, &p) == IH_OK);
    CHECK_MSG(p.nfree == 2 && p.feasible && p.dof == 4 && strstr(p.reason, "2 of 3 articulations free"), "%d %s", p.nfree, p.reason);
    release(b, &s, &v, 1);
}

/* Maxwell-Betti: the fixed-body stiffness K = dF_i / d defl_j is symmetric (a conservative gas
 * network: K = sum n p / V a a'), within the central differences' rounding, at design height and
 * at a deflection, for the bogie and the six-axle circuits. */
void test_props_n_maxwell_betti(void) {
    const char *files[2] = { SYM3_B, "tests/fixtures/six_axle_susp.ini" };
    for (int f = 0; f < 2; f++) {
        static def_suspension s;
        static pm_model m;
        CHECK_MSG(ih_suspension_load_src(files[f], NULL, NULL, 0, &s) == IH_OK && pm_model_init(&m, &s, NULL) == 0, "%s",
                  ih_last_error());
        for (int at = 0; at < 2; at++) {
            double defl[IH_MAX_STATION] = { 0 }, K[IH_MAX_STATION][IH_MAX_STATION], big = 0.0, asym = 0.0;
            for (int c = 0; at && c < m.ns; c++) defl[c] = 0.01 * (c % 3) - 0.005 * (c % 2);
            CHECK(pm_stiffness_matrix(&m, defl, K) == 0);
            for (int i = 0; i < m.ns; i++)
                for (int j = 0; j < m.ns; j++) big = fmax(big, fabs(K[i][j])), asym = fmax(asym, fabs(K[i][j] - K[j][i]));
            CHECK_MSG(asym < 1e-7 * big && big > 1e5, "%s: |K - K'| %g of %g", files[f], asym, big);
        }
    }
}

/* Feasibility of three axles: the bogie circuit feasible with DOF 4; piping each side's steer
 * strut into its bogie too leaves one pressure per side, DOF 2 < 4: infeasible (paper section 3);
 * analyze and props on three axles from the CLI, their refusals naming the valid modes. */
void test_props_n_feasibility_cli(void) {
    const char *bad = th_tmp("sym3_side.ini");
    char pipes[512];
    snprintf(pipes, sizeof pipes, "[pipe.1l_1-2l_1]\nfrom = 1l.1\nto = 2l.1\nlength_m = 2\ndiameter_m = 0.02\n\n"
             "[pipe.1r_1-2r_1]\nfrom = 1r.1\nto = 2r.1\nlength_m = 2\ndiameter_m = 0.02\n\n[pipe.2l_1-3l_1]");
    CHECK(th_copy_edit(SYM3_B, bad, "[pipe.2l_1-3l_1]", pipes) == 0);
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_props p;
    ih_fixed_body *b = body(bad, SYM3_V, &s, &v);
    if (b) {
        CHECK(ih_suspension_props_of(&s, &v, &p) == IH_OK);
        CHECK_MSG(p.dof == 2 && !p.feasible && strstr(p.reason, "DOF 2 < 4"), "%d %s", p.dof, p.reason);
        release(b, &s, &v, 1);
    }
    char err[2048], cmd[512];
    snprintf(cmd, sizeof cmd, "analyze %s --vehicle %s -o %s", SYM3_B, SYM3_V, th_tmp("sym3_analyze.txt"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    char *t = th_slurp(th_tmp("sym3_analyze.txt"));
    CHECK_MSG(t && strstr(t, "DOF 4, LESIS order 8, feasible") && strstr(t, "VPI: not reported") &&
              strstr(t, "twist1 ") && strstr(t, "2 of 3 free"), "%s", t ? t : "(none)");
    free(t);
    snprintf(cmd, sizeof cmd, "analyze tests/fixtures/sym_3axle_flat.ini --json -o %s", th_tmp("sym3_analyze.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    t = th_slurp(th_tmp("sym3_analyze.json"));
    CHECK(t && strstr(t, "\"fixed_body_modes\"") && strstr(t, "\"bend2\"") && strstr(t, "\"compliance_matrix\"") &&
          strstr(t, "\"naxle\": 3"));
    free(t);
    snprintf(cmd, sizeof cmd, "props %s --vehicle %s --mode bend2 --defl -0.01:0.01:3 -o %s", SYM3_B, SYM3_V, th_tmp("bend2.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    if (th_csv_read(th_tmp("bend2.csv"), &c) == 0) {
        int kc = th_csv_col(&c, "k_bend2_N_per_m"), kf = th_csv_col(&c, "k_bend2_fixed_N_per_m");
        CHECK(c.nrow == 3 && kc >= 0 && kf >= 0 && fabs(th_csv_at(&c, 1, kc)) < 1e-7 * gas_rate());
        CHECK_REL(th_csv_at(&c, 1, kf), 0.75 * gas_rate(), 1e-7); /* s'Ks: steer 0.5 k, bogie (k/2) 2 (0.5)^2 */
        th_csv_free(&c);
    } else CHECK(0);
    snprintf(cmd, sizeof cmd, "props %s --vehicle %s --mode warp", SYM3_B, SYM3_V);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, "--mode warp is not a mode of its 3 axles (valid: bounce, roll, "
              "pitch, twist1, bend2, twist2)"), "%s", err);
    CHECK_MSG(th_run("props models/suspensions/U1.ini --mode bend2", err, sizeof err) == 2 &&
              strstr(err, "U1.ini: --mode bend2 is not a mode of its 2 axles (valid: bounce, roll, pitch, warp)"), "%s", err);
    CHECK_MSG(th_run("props models/suspensions/U1.ini --mode bend9", err, sizeof err) == 2 && strstr(err, "props needs --mode"), "%s", err);
}

/* Articulation damping, the generalised force sum s_c F_c (r4 review): for unconnected equal struts
 * each strut's force is one law F(v_c) of its own speed, so with bounce B(v) = 6 F(v) the modes of
 * the symmetric three axles are twist1 (B(v) - B(-v)) / 3, bend2 (B(v/2) - B(-v)) / 3 and twist2
 * (B(v/2) - B(-v/2) + B(v) - B(-v)) / 6, whether or not compression and rebound differ. */
void test_props_n_articulation_damping(void) {
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_fixed_body *b = body(SYM3_U, SYM3_V, &s, &v);
    if (!b) return;
    for (int k = 0; k < 3; k++) {
        double vel = k == 0 ? 0.05 : k == 1 ? 0.3 : 1.2, B[4], t[3];
        const double vs[4] = { vel, -vel, 0.5 * vel, -0.5 * vel };
        for (int i = 0; i < 4; i++) CHECK(ih_fixed_body_mode_damping(b, 0, vs[i], NULL, &B[i]) == IH_OK);
        for (int i = 0; i < 3; i++) CHECK(ih_fixed_body_mode_damping(b, 3 + i, vel, NULL, &t[i]) == IH_OK);
        CHECK_MSG(B[0] > 0 && B[1] < 0, "bounce %g, %g N", B[0], B[1]);
        CHECK_REL(t[0], (B[0] - B[1]) / 3, 1e-12);
        CHECK_REL(t[1], (B[2] - B[1]) / 3, 1e-12);
        CHECK_REL(t[2], (B[2] - B[3] + B[0] - B[1]) / 6, 1e-12);
    }
    release(b, &s, &v, 1);
}

/* The corner masses behind each axle's bounce frequency on an asymmetric three-axle vehicle (r4
 * review): m_a = k_a / (2 (2 pi f_a)^2) per station are the struts' trimmed static loads over g, so
 * they carry the sprung weight (sum 2 m_a = M) and put no moment about the CG (sum 2 m_a x_a = 0),
 * the body in equilibrium; on the bogie circuit (axles 2 and 3 piped per side: one pressure on equal
 * areas) the two bogie axles carry equal loads, which a rigid-beam split on the tyres would not. */
static void corner_masses(const char *susp, double m[3], double *sum, double *mom) {
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_fixed_body *b = body(susp, "tests/fixtures/asym_3axle.ini", &s, &v);
    *sum = *mom = NAN;
    if (!b) return;
    ih_props p;
    CHECK_MSG(ih_suspension_props_of(&s, &v, &p) == IH_OK, "%s", ih_last_error());
    *sum = *mom = 0;
    for (int a = 0; a < 3; a++) {
        double w = 2 * M_PI * p.f_bounce_axle_Hz[a];
        m[a] = p.k_bounce_axle_N_per_m[a] / (2 * w * w);
        *sum += 2 * m[a], *mom += 2 * m[a] * v.axle[a].x_m;
    }
    CHECK_REL(*sum, v.mass_kg, 1e-7);
    CHECK_MSG(fabs(*mom) < 1e-7 * v.mass_kg, "moment of the corner masses about the CG %g kg m", *mom);
    release(b, &s, &v, 1);
}

void test_props_n_corner_masses(void) {
    double m[3], sum, mom;
    corner_masses("tests/fixtures/asym_3axle_susp.ini", m, &sum, &mom);
    CHECK_MSG(fabs(m[0] - m[1]) > 10 && fabs(m[1] - m[2]) > 10, "the test needs unequal axle loads: %g %g %g kg", m[0], m[1], m[2]);
    corner_masses("tests/fixtures/sym_3axle_bogie_susp.ini", m, &sum, &mom);
    CHECK_REL(m[1], m[2], 1e-7);
    CHECK_MSG(fabs(m[0] - m[1]) > 10, "the bogie test needs the steer axle loaded otherwise: %g %g kg", m[0], m[1]);
}

/* Struts far too weak for the vehicle (p0 1 kPa, ~1/5000 of the bogie fixture's): the trim at rest
 * behind the corner masses of three axles finds no equilibrium, and the fixed body is refused with
 * a message naming both files (the trim's own names the vehicle alone), not built on garbage loads. */
void test_props_n_trim_fails(void) {
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_fixed_body *b = NULL;
    if (ih_suspension_load(SYM3_B, NULL, 0, &s) != IH_OK || ih_vehicle_load(SYM3_V, NULL, 0, &v) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return;
    }
    for (int c = 0; c < s.nstrut; c++) s.strut[c].p0_Pa = 1e3;
    ih_props p;
    CHECK(ih_fixed_body_create(&s, &v, &b) == IH_ERR_INPUT && !b);
    const char *e = ih_last_error();
    CHECK_MSG(strstr(e, SYM3_B) && strstr(e, SYM3_V) && strstr(e, "no static equilibrium"), "%s", e);
    CHECK(ih_suspension_props_of(&s, &v, &p) == IH_ERR_INPUT);
    release(b, &s, &v, 1);
}

/* Struts at 0.03 of the symmetric fixture's charge: the trim at rest sits on the bump stops, and the
 * corner masses (struts' loads: fluid, stops and bars) still carry the sprung weight, sum 2 m_a = M
 * (a mutant taking the fluid force alone leaves the stops' share out: 4 % of the weight). */
void test_props_n_corner_masses_on_stops(void) {
    ih_suspension_def s;
    ih_vehicle_def v;
    if (ih_suspension_load(SYM3_U, NULL, 0, &s) != IH_OK || ih_vehicle_load(SYM3_V, NULL, 0, &v) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return;
    }
    for (int c = 0; c < s.nstrut; c++) s.strut[c].p0_Pa *= 0.03;
    ih_props p;
    CHECK_MSG(ih_suspension_props_of(&s, &v, &p) == IH_OK, "%s", ih_last_error());
    double sum = 0;
    for (int a = 0; a < 3; a++) {
        double w = 2 * M_PI * p.f_bounce_axle_Hz[a];
        sum += 2 * p.k_bounce_axle_N_per_m[a] / (2 * w * w);
    }
    CHECK_REL(sum, v.mass_kg, 1e-7);
    release(NULL, &s, &v, 1);
}
