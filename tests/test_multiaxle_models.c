/* The shipped multi-axle models (issue 22): the 6x4 rigid truck on unconnected struts, on its bogie
 * equalisation circuit and on its roll-plane circuits, and the 8x8 crane on its roll-and-pitch
 * circuits. Their sizing against the design targets by closed forms (load capacity, gas spring
 * rate), the static trim (at design height where the circuits make the vehicle statically
 * determinate, else the linear solution of the statically indeterminate rigid body), bogie
 * equalisation on a 50 mm block, Maxwell-Betti symmetry of the trimmed compliance and oil
 * conservation. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "harness.h"
#include "io/model_files.h"
#include "solver/sim.h"

#define G 9.80665
#define SCN "scenarios/multiaxle/"

/* The shipped scenario of each model (its vehicle and suspension) and the design it was sized from. */
static const struct { const char *scenario, *design; int naxle; } model[4] = {
    { SCN "truck_6x4_bump_unconnected.ini", "models/designs/multiaxle/truck_6x4_unconnected.ini", 3 },
    { SCN "truck_6x4_bump_bogie.ini", "models/designs/multiaxle/truck_6x4_bogie.ini", 3 },
    { SCN "truck_6x4_bump_rollplane.ini", "models/designs/multiaxle/truck_6x4_rollplane.ini", 3 },
    { SCN "crane_8x8_bump.ini", "models/designs/multiaxle/crane_8x8_rollpitch.ini", 4 },
};

/* The vehicle and suspension of a scenario, and a simulation of them (the caller frees it). */
static int load_model(const char *scenario, sim *S, def_suspension *s) {
    static def_scenario scn;
    static def_vehicle v;
    if (ih_scenario_load_src(scenario, NULL, 0, NULL, 0, &scn) != IH_OK ||
        ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, s) != IH_OK)
        return -1;
    return sim_init(S, &v, s, &scn);
}

/* Trimmed at rest: the strut compressions (m) and the tyre loads (N) of every station. */
static int trimmed(const char *scenario, double defl[IH_MAX_STATION], double fz[IH_MAX_STATION], def_suspension *s) {
    static sim S;
    if (load_model(scenario, &S, s) != 0) return -1;
    double *y = calloc((size_t)S.L.n, sizeof *y), *f = calloc((size_t)S.L.n, sizeof *f);
    sim_sample smp;
    int rc = y && f && sim_trim(&S, y) == 0 && sim_eval(&S, 0.0, y, f, &smp) == 0 ? 0 : -1;
    for (int c = 0; rc == 0 && c < s->nstrut; c++) defl[c] = smp.corner[c].defl, fz[c] = smp.corner[c].fz;
    free(y);
    free(f);
    sim_free(&S);
    return rc;
}

/* A sized suspension meets its design targets, checked from the sized file's numbers alone: each
 * strut B carries its station's sprung weight at the design pressure, p0 (A1 - A3) = m_a g (load
 * capacity with p3 = p0, MODEL.md section 4); and where the struts are unconnected, or a bogie
 * circuit joins the bores of a side (one gas group, the struts' gas volumes in parallel), each
 * axle's fixed-body bounce frequency is that of its station mass on the polytropic gas rate
 * k_i = n p_abs A_i sum_g(A) / sum_g(V40) (incompressible oil, the group g's gas compressed by the
 * oil all its struts displace: Eq. 4 linearised), f = sqrt(k / m_a) / (2 pi). The numbers are
 * written to 9 digits: 1e-7. */
void test_multiaxle_sizing_targets(void) {
    for (int k = 0; k < 4; k++) {
        static def_suspension d, s;
        CHECK_MSG(ih_suspension_load_design_src(model[k].design, NULL, &d) == IH_OK, "%s", ih_last_error());
        char sized[256];
        snprintf(sized, sizeof sized, "models/suspensions/multiaxle/%s", strrchr(model[k].design, '/') + 1);
        CHECK_MSG(ih_suspension_load_src(sized, NULL, NULL, 0, &s) == IH_OK, "%s", ih_last_error());
        CHECK(s.nstrut == 2 * model[k].naxle && d.design.naxle == model[k].naxle && s.design.naxle == model[k].naxle);
        for (int c = 0; c < s.nstrut; c++) {
            const ih_strut_def *t = &s.strut[c];
            CHECK_REL(t->p0_Pa * (t->A1_m2 - t->A3_m2), d.design.m_corner_kg[c / 2] * G, 1e-7);
            CHECK_REL(t->p0_Pa, d.design.p0_Pa, 1e-12);
        }
        /* analyze --vehicle's per-axle bounce frequency is the target too where the trim stands at
         * design height (not unconnected: its indeterminate split moves the loads off the design's):
         * its corner masses are the struts' trimmed loads (a rigid-beam split of the vehicle's weight
         * gave the bogie's axles 1.401 and 1.587 Hz) */
        static def_scenario scn;
        static def_vehicle v;
        ih_props p;
        CHECK(ih_scenario_load_src(model[k].scenario, NULL, 0, NULL, 0, &scn) == IH_OK &&
              ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) == IH_OK && an_props_of(&s, &v, &p) == IH_OK);
        for (int a = 0; k > 0 && a < model[k].naxle; a++) CHECK_REL(p.f_bounce_axle_Hz[a], d.design.f_bounce_Hz, 1e-6);
        if (k > 1) continue; /* the roll-plane circuits join bores to annuli: no parallel-gas closed form */
        for (int c = 0; c < s.nstrut; c++) {
            int mate = k == 1 && c >= 2 ? (c < 4 ? c + 2 : c - 2) : c; /* bogie: 2l-3l, 2r-3r */
            double A = s.strut[c].A1_m2 - s.strut[c].A3_m2, Am = s.strut[mate].A1_m2 - s.strut[mate].A3_m2;
            double sumA = mate == c ? A : A + Am, sumV = s.strut[c].V40_m3 + (mate == c ? 0 : s.strut[mate].V40_m3);
            double kc = s.fluid.gas_n * (s.strut[c].p0_Pa + IH_PATM_PA) * A * sumA / sumV;
            CHECK_REL(sqrt(kc / d.design.m_corner_kg[c / 2]) / (2 * M_PI), d.design.f_bounce_Hz, 1e-7);
        }
    }
}

/* Static trim. Where the circuits make the vehicle statically determinate (the bogie's sides one
 * pressure each; the 8x8's equal stations) the struts stand at design height: the steer axle's
 * (and the 8x8's every) compression below 1e-6 m, the bogie's mean on each side too (their
 * group keeps its oil: one strut rises as the other falls). Unconnected, the three axles share
 * the load as a rigid body on three series spring pairs: per axle the struts' rate ks_a (the gas
 * rate 2 n p_abs A^2 / V40 in series with the oil (V10 + V30) / beta) and the tyres' kt_a; with
 * e_a = (S_a + m_u,a g) / kt_a the static tyre deflection under the design strut load S_a and
 * k*_a = ks_a kt_a / (ks_a + kt_a), the body's heave z and pitch t solve
 * sum k*_a (z + x_a t + e_a) = 0 and sum k*_a x_a (z + x_a t + e_a) = 0 (force and moment balance
 * at unchanged total load) and c_a = -(z + x_a t + e_a) k*_a / ks_a (the strut's share of the
 * mismatch). Linear: within 5 % of the largest compression (the gas stiffens over a few mm). */
void test_multiaxle_static_trim(void) {
    static def_suspension s;
    double defl[IH_MAX_STATION], fz[IH_MAX_STATION];
    for (int k = 1; k < 4; k++) {
        if (trimmed(model[k].scenario, defl, fz, &s) != 0) { CHECK_MSG(0, "%s", ih_last_error()); continue; }
        for (int c = 0; c < s.nstrut; c++) {
            double mine = k == 3 || c < 2 ? defl[c] : 0.5 * (defl[c] + defl[c < 4 ? c + 2 : c - 2]);
            CHECK_MSG(fabs(mine) < 1e-6, "%s station %d compression %.3g m", model[k].scenario, c, mine);
        }
    }
    if (trimmed(model[0].scenario, defl, fz, &s) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    const double x[3] = { 2.912477, -0.692523, -2.062523 }, mu[3] = { 1000, 1600, 1600 }, kt[3] = { 1.7e6, 3.4e6, 3.4e6 };
    const double S[3] = { 2 * 3500 * G, 2 * 3700 * G, 2 * 3700 * G }; /* truck_6x4.ini, truck_6x4_unconnected's design */
    double ks[3], ka[3], e[3], m[2][2] = { { 0 } }, b[2] = { 0 };
    for (int a = 0; a < 3; a++) {
        const ih_strut_def *t = &s.strut[2 * a];
        double A = t->A1_m2 - t->A3_m2;
        ks[a] = 2 * A * A / (t->V40_m3 / (s.fluid.gas_n * (t->p0_Pa + IH_PATM_PA)) + (t->V10_m3 + t->V30_m3) / s.fluid.beta_Pa);
        ka[a] = ks[a] * kt[a] / (ks[a] + kt[a]);
        e[a] = (S[a] + mu[a] * G) / kt[a];
        double r[2] = { 1, x[a] };
        for (int i = 0; i < 2; i++) {
            for (int j = 0; j < 2; j++) m[i][j] += ka[a] * r[i] * r[j];
            b[i] -= ka[a] * r[i] * e[a];
        }
    }
    double det = m[0][0] * m[1][1] - m[0][1] * m[1][0], z = (b[0] * m[1][1] - m[0][1] * b[1]) / det;
    double th = (m[0][0] * b[1] - m[1][0] * b[0]) / det, c[3], big = 0;
    for (int a = 0; a < 3; a++) c[a] = -(z + x[a] * th + e[a]) * ka[a] / ks[a], big = fmax(big, fabs(c[a]));
    CHECK_MSG(big > 1e-3, "the unconnected 6x4 stands at design height: %.3g m", big); /* the split is indeterminate */
    for (int a = 0; a < 3; a++)
        for (int side = 0; side < 2; side++)
            CHECK_MSG(fabs(defl[2 * a + side] - c[a]) < 0.05 * big, "axle %d: trim %.4g m, linear %.4g m", a + 1,
                      defl[2 * a + side], c[a]);
}

/* Bogie equalisation (issue 22, item 4): the 6x4 at rest with its rear left wheel on a 50 mm
 * block. On the bogie circuit each side of the bogie is one static group, one pressure on equal
 * areas: the two bogie axles carry equal loads (at rest no oil flows, so the pipe's laminar loss
 * is zero: to 1e-9), and the front axle what the moment about the bogie centre leaves it, as
 * unblocked; unconnected the blocked axle takes more (the block compresses its station). */
void test_multiaxle_bogie_block(void) {
    static def_suspension s;
    double defl[IH_MAX_STATION], fb[IH_MAX_STATION], fu[IH_MAX_STATION], f0[IH_MAX_STATION];
    CHECK_MSG(trimmed(SCN "truck_6x4_block_bogie.ini", defl, fb, &s) == 0, "%s", ih_last_error());
    CHECK_MSG(trimmed(SCN "truck_6x4_block.ini", defl, fu, &s) == 0, "%s", ih_last_error());
    CHECK_MSG(trimmed(model[1].scenario, defl, f0, &s) == 0, "%s", ih_last_error());
    double W = (21800 + 2 * 500 + 4 * 800) * G;
    CHECK_REL(fb[2] + fb[3], fb[4] + fb[5], 1e-9);
    CHECK_REL(fb[0] + fb[1] + fb[2] + fb[3] + fb[4] + fb[5], W, 1e-9);
    CHECK_REL(fb[0] + fb[1], f0[0] + f0[1], 1e-6); /* statically determinate: the block moves no load to the front */
    double r = (fu[4] + fu[5]) / (fu[2] + fu[3]);
    CHECK_MSG(r > 1.05, "unconnected: blocked bogie axle / its neighbour %.4f", r);
}

/* Maxwell-Betti: the trimmed compliance of every shipped multi-axle model ((3 + 2N)^2, the ride
 * coordinates) is symmetric, |C_ij - C_ji| below 1e-7 of sqrt(C_ii C_jj), its diagonal positive. */
void test_multiaxle_models_maxwell_betti(void) {
    for (int k = 0; k < 4; k++) {
        static sim S;
        static def_suspension s;
        if (load_model(model[k].scenario, &S, &s) != 0) { CHECK_MSG(0, "%s", ih_last_error()); continue; }
        int n = S.vm.npos;
        double *y0 = calloc((size_t)S.L.n, sizeof *y0), *C = calloc((size_t)(n * n), sizeof *C), worst = 0.0;
        CHECK(n == 3 + 2 * model[k].naxle && y0 && C && sim_trim(&S, y0) == 0);
        CHECK_MSG(C && sim_compliance(&S, y0, C) == 0, "%s", ih_last_error());
        for (int i = 0; C && i < n; i++) {
            CHECK(C[i * n + i] > 0);
            for (int j = 0; j < n; j++) worst = fmax(worst, fabs(C[i * n + j] - C[j * n + i]) / sqrt(fabs(C[i * n + i] * C[j * n + j])));
        }
        CHECK_MSG(worst < 1e-7, "%s: compliance asymmetry %.3g", model[k].scenario, worst);
        free(y0);
        free(C);
        sim_free(&S);
    }
}

/* Oil conservation: each circuit keeps its oil (relative drift below 1e-9) over the bump of every
 * shipped multi-axle scenario, and over 10 s of an ISO 8608 class C road at 60 km/h on the bogie
 * and the roll-and-pitch circuits (oil flowing between the axles). */
void test_multiaxle_models_oil(void) {
    static const char *const bump[] = { "truck_6x4_bump_unconnected", "truck_6x4_bump_bogie", "truck_6x4_bump_rollplane",
                                        "truck_6x4_bump_left", "crane_8x8_bump" };
    char cmd[768], err[2048], out[256];
    for (int k = 0; k < 5; k++) {
        snprintf(out, sizeof out, "%s", th_tmp(bump[k]));
        snprintf(cmd, sizeof cmd, "run %s%s.ini -o %s", SCN, bump[k], out);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(cmd, sizeof cmd, "%s/summary.json", out);
        CHECK_MSG(th_json_number(cmd, "oil_mass_error_rel_max") < 1e-9, "%s", bump[k]);
        CHECK_MSG(th_json_number(cmd, "pitch_max_deg") > 0.1, "%s: the bump does not pitch the body", bump[k]);
    }
    for (int k = 1; k < 5; k += 3) {
        snprintf(out, sizeof out, "%s_road", th_tmp(bump[k]));
        snprintf(cmd, sizeof cmd, "run %s%s.ini -o %s --set road.random_class=C --set road.random_length_m=200 "
                 "--set scenario.speed_kmh=60 --set scenario.duration_s=10 --set output.step_s=0.01", SCN, bump[k], out);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(cmd, sizeof cmd, "%s/summary.json", out);
        CHECK_MSG(th_json_number(cmd, "oil_mass_error_rel_max") < 1e-9 && th_json_number(cmd, "az_rms_mps2") > 0.1, "%s road",
                  bump[k]);
    }
}

/* A copy of a design input with one text replaced must be refused by `ihsim size` (exit 2) with the
 * message part want, and by the design loader too unless only the sizing can tell (sizing_only). */
static void design_refused(const char *src, const char *from, const char *to, const char *want, int sizing_only) {
    const char *p = th_tmp("design_edit.ini");
    CHECK(th_copy_edit(src, p, from, to) == 0);
    static def_suspension d;
    ih_status st = ih_suspension_load_design_src(p, NULL, &d);
    if (sizing_only) CHECK_MSG(st == IH_OK, "%s", ih_last_error());
    else CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), want), "%s -> %s: %s (want '%s')", from, to, ih_last_error(), want);
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "size %s -o %s", p, th_tmp("design_edit_sized.ini"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, want), "%s", err);
}

/* The per-axle keys of a design: one form for the struts' axle count, every axle's pair given. */
void test_multiaxle_design_keys(void) {
    const char *d3 = "models/designs/multiaxle/truck_6x4_bogie.ini", *d2 = "models/designs/C1.ini";
    design_refused(d3, "sprung_mass_2_kg = 3700\n", "",
                   "design_edit.ini:10: [design] missing required key 'sprung_mass_2_kg' (sprung mass per wheel station of "
                   "axle 2 (3 or more axles: required for each axle); valid: > 0 and <= 100000 kg)", 0);
    design_refused(d3, "lf_m", "sprung_mass_front_kg = 3500\nlf_m",
                   ":20: [design] sprung_mass_front_kg: this design has 3 axles (valid: sprung_mass_N_kg and "
                   "strut_half_spacing_N_m for N = 1 .. 3; the front/rear keys are for two axles)", 0);
    design_refused(d3, "lf_m", "sprung_mass_4_kg = 3500\nlf_m",
                   ":20: [design] sprung_mass_4_kg: this design has 3 axles (valid: the numbered keys of axles 1 .. N)", 0);
    design_refused(d2, "lf_m", "strut_half_spacing_1_m = 0.9\nlf_m",
                   "[design] strut_half_spacing_1_m: this design has 2 axles (valid: sprung_mass_front_kg .. "
                   "strut_half_spacing_rear_m for two axles)", 0);
    design_refused(d2, "sprung_mass_rear_kg = 4244.5\n", "", "[design] missing required key 'sprung_mass_rear_kg'", 0);
    /* the last axle's pair is required too (r4 review) */
    design_refused(d3, "sprung_mass_3_kg = 3700\n", "", "[design] missing required key 'sprung_mass_3_kg'", 0);
    design_refused(d3, "strut_half_spacing_3_m = 0.9\n", "", "[design] missing required key 'strut_half_spacing_3_m'", 0);
    /* a gap in the numbered struts is named as such, not as the missing [design] keys of the axle
     * count it implies (r4 review) */
    design_refused(d3, "[strut.2l]", "[strut.4l]", "missing section [strut.2l] (valid: [strut.1l] .. [strut.4r], numbered from the "
                   "front without gaps)", 0);
    design_refused(d3, "lf_m", "bar_match = ../../suspensions/multiaxle/truck_6x4_unconnected.ini\nlf_m",
                   "[design] bar_match: the bars are matched to a suspension's roll stiffness per axle for two axles; this "
                   "design has 3 (valid: no bar_match, or [bar.N] rates in the sized file)", 1);
    /* the paper's qualitative VPI scales (Table 1) are of two axles' four modes */
    design_refused(d3, "[strut.1l]", "[vpi]\nbounce = 3\nroll = 5\npitch = 5\nwarp = 3\n\n[strut.1l]",
                   "[vpi]: the paper's Table 1 scales are of two axles' four modes (bounce, roll, pitch, warp); this "
                   "suspension has 3 axles (valid: no [vpi] section)", 0);
}

/* Each axle's numbered design targets are its own (r4 review): unequal masses and half spacings per
 * axle read back axle by axle. */
void test_multiaxle_design_per_axle(void) {
    const char *p = th_tmp("design_axles.ini");
    char *src = th_slurp("models/designs/multiaxle/truck_6x4_bogie.ini");
    if (!src) { CHECK(!"design readable"); return; }
    static const char *const from[4] = { "sprung_mass_2_kg = 3700", "strut_half_spacing_2_m = 0.9", "sprung_mass_3_kg = 3700",
                                         "strut_half_spacing_3_m = 0.9" };
    static const char *const to[4] = { "sprung_mass_2_kg = 3600", "strut_half_spacing_2_m = 0.8", "sprung_mass_3_kg = 3800",
                                       "strut_half_spacing_3_m = 0.7" };
    for (int i = 0; i < 4; i++) {
        char *q = strstr(src, from[i]);
        CHECK(q && strlen(from[i]) == strlen(to[i]));
        if (q) memcpy(q, to[i], strlen(to[i]));
    }
    FILE *f = fopen(p, "w");
    if (f) { fputs(src, f); fclose(f); }
    free(src);
    static def_suspension d;
    CHECK_MSG(ih_suspension_load_design_src(p, NULL, &d) == IH_OK, "%s", ih_last_error());
    static const double m[3] = { 3500, 3600, 3800 }, ts[3] = { 0.9, 0.8, 0.7 };
    CHECK(d.design.naxle == 3);
    for (int a = 0; a < 3; a++) CHECK_MSG(d.design.m_corner_kg[a] == m[a] && d.design.ts_m[a] == ts[a], "axle %d: %g kg, %g m", a + 1,
                                          d.design.m_corner_kg[a], d.design.ts_m[a]);
}

/* The shipped multi-axle suspensions are exactly `ihsim size`'s output for their designs (as `make
 * models` writes them), and a design's public definition (ih_suspension_load_design: naxle and the
 * per-axle arrays) writes the same text as the engine's own. */
void test_multiaxle_models_sized_files(void) {
    for (int k = 0; k < 4; k++) {
        const char *base = strrchr(model[k].design, '/') + 1;
        char cmd[512], err[2048], shipped[256];
        snprintf(shipped, sizeof shipped, "models/suspensions/multiaxle/%s", base);
        snprintf(cmd, sizeof cmd, "size %s -o %s", model[k].design, th_tmp("resized.ini"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char *a = th_slurp(shipped), *b = th_slurp(th_tmp("resized.ini"));
        CHECK_MSG(a && b && !strcmp(a, b), "%s is not the sizing's output (make models)", shipped);
        free(a), free(b);
        static def_suspension e;
        ih_suspension_def d;
        char *ta = NULL, *tb = NULL;
        CHECK(ih_suspension_load_design_src(model[k].design, NULL, &e) == IH_OK && ih_suspension_load_design(model[k].design, &d) == IH_OK);
        CHECK(d.design.naxle == model[k].naxle && d.nstrut == 2 * model[k].naxle);
        for (int x = 0; x < d.design.naxle; x++)
            CHECK(d.design.m_corner_kg[x] == e.design.m_corner_kg[x] && d.design.ts_m[x] == e.design.ts_m[x]);
        CHECK(ih_suspension_text_of(&e, &ta) == IH_OK && ih_suspension_to_ini(&d, &tb) == IH_OK);
        CHECK_MSG(ta && tb && !strcmp(ta, tb) && strstr(ta, "sprung_mass_3_kg = ") && !strstr(ta, "sprung_mass_front_kg"),
                  "%s: the design's public definition writes another text", model[k].design);
        free(ta), ih_free(tb);
        ih_suspension_def_release(&d);
    }
}
