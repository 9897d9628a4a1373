/* The laws beyond the paper's idealisations (issue 23), each against a closed form independent of
 * the program: seal friction (a Coulomb oscillator's linear decay of 4 F / k per cycle and its rest
 * in the stick band; the Stribeck, viscous and pressure terms at points where the law has a closed
 * value), the bump with friction settling, the thermal gas (a step compression relaxing from the
 * adiabatic to the isothermal pressure with the time constant; the loop area of a sinusoidal stroke
 * against the linear model's pi P V eps^2 (gamma - 1) w tau / (1 + (w tau)^2); gas and oil mass over
 * a run), the steady turn's roll creep towards the isothermal gas, and that the optional laws leave
 * the paper's files alone. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/network.h"
#include "fluid/oil.h"
#include "fluid/seal.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "solver/sim.h"

/* A strut with seal friction only (no Stribeck peak, no viscous part, no pressure term). */
static ih_strut_def coulomb_strut(double F, double ve) {
    ih_strut_def s = ih_strut_default_def();
    s.friction_coulomb_N = F;
    s.friction_smoothing_mps = ve;
    return s;
}

/* Single-DOF quarter car (sprung mass m on the strut's spring k, the wheel held), the strut's seal
 * friction the only dissipation: m x'' + k x + F(x') = 0 (x the strut's compression, so the
 * friction opposes x'). Classical RK4 with a fixed step. Each maximum of |x| after the start goes
 * into peaks[] (signed), and the final state into *x_end, *v_end. */
static int coulomb_oscillator(const ih_strut_def *s, double m, double k, double x0, double T, double dt, double *peaks,
                              int maxp, double *x_end, double *v_end) {
    double x = x0, v = 0.0, vprev = 0.0;
    int np = 0;
    long n = (long)(T / dt);
    for (long i = 0; i < n; i++) {
        double k1x = v, k1v = -(k * x + fl_seal_force(s, v, 0.0, NULL, NULL)) / m;
        double k2x = v + 0.5 * dt * k1v, k2v = -(k * (x + 0.5 * dt * k1x) + fl_seal_force(s, k2x, 0.0, NULL, NULL)) / m;
        double k3x = v + 0.5 * dt * k2v, k3v = -(k * (x + 0.5 * dt * k2x) + fl_seal_force(s, k3x, 0.0, NULL, NULL)) / m;
        double k4x = v + dt * k3v, k4v = -(k * (x + dt * k3x) + fl_seal_force(s, k4x, 0.0, NULL, NULL)) / m;
        x += dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        v += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
        /* a velocity reversal (above the regularisation band: a real turning point, not creep) */
        if (i > 0 && ((vprev > 0 && v <= 0) || (vprev < 0 && v >= 0)) && np < maxp &&
            fabs(x) > 1.5 * s->friction_coulomb_N / k)
            peaks[np++] = x;
        vprev = v;
    }
    *x_end = x;
    *v_end = v;
    return np;
}

/* Coulomb friction F on a linear oscillator: each half cycle the amplitude falls by 2 F / k, each
 * cycle by 4 F / k (Den Hartog, Mechanical Vibrations, 4th ed., 1956, sec. 8.3), and motion stops at
 * the first turning point inside the stick band |x| <= F / k. */
void test_seal_coulomb_decay(void) {
    double m = 2000.0, k = 2.0e5, F = 400.0, x0 = 0.021, dx = 4 * F / k; /* 8 mm per cycle, stick band 2 mm */
    ih_strut_def s = coulomb_strut(F, 1e-5);
    double peaks[64], xe, ve;
    double wn = sqrt(k / m), T = 2 * M_PI / wn;
    int np = coulomb_oscillator(&s, m, k, x0, 8 * T, T / 20000, peaks, 64, &xe, &ve);
    /* x0 = 21 mm: turning points at -17, +13, -9, +5 mm (half cycles of 2F/k = 4 mm), then -1 mm, inside
     * the stick band: rest there */
    CHECK_MSG(np == 4, "%d turning points", np);
    printf("  Coulomb oscillator: turning points");
    for (int i = 0; i < np; i++) printf(" %+.4f", peaks[i] * 1e3);
    printf(" mm (4F/k = %.1f mm per cycle), rest at %+.4f mm (stick band +-%.1f mm)\n", dx * 1e3, xe * 1e3, F / k * 1e3);
    for (int i = 0; i + 2 < np; i++) /* same-sign maxima one cycle apart: 4 F / k lower */
        CHECK_REL(fabs(peaks[i]) - fabs(peaks[i + 2]), dx, 0.01);
    for (int i = 0; i + 1 < np; i++) { /* half cycles: 2 F / k, and the sign alternates */
        CHECK_REL(fabs(peaks[i]) - fabs(peaks[i + 1]), 0.5 * dx, 0.01);
        CHECK(peaks[i] * peaks[i + 1] < 0);
    }
    CHECK_REL(fabs(peaks[0]), x0 - 0.5 * dx, 0.01);
    /* at rest inside the stick band |x| <= F / k, at the last turning point -(x0 - 5 x 2F/k) = -1 mm (the
     * regularised law creeps at v_e atanh(k x / F) only: 1e-5 x 0.55 m/s here, 0.02 mm in 3.5 s) */
    CHECK_MSG(fabs(xe) <= F / k, "rests at %g m, stick band %g m", xe, F / k);
    CHECK_NEAR(xe, -(x0 - 5 * 0.5 * dx), 5e-5);
    CHECK(fabs(ve) < 1e-4);
}

/* The law's closed values: odd in v; at |v| >> v_s the Coulomb level plus the viscous part; at v = v_s
 * the Stribeck excess decayed to 1/e; the breakaway peak r F_C near v = 0+ (v_e << |v| << v_s); the
 * pressure term F_C0 + k_p p_abs; the slope at 0, r F_C / v_e + c_v; the analytic slopes against
 * central differences. */
void test_seal_law_values(void) {
    ih_strut_def s = ih_strut_default_def();
    s.friction_coulomb_N = 300;
    s.friction_pressure_m2 = 4e-5;
    s.friction_static_ratio = 1.6;
    s.friction_stribeck_mps = 0.02;
    s.friction_viscous_Ns_per_m = 500;
    s.friction_smoothing_mps = 1e-5;
    double p = 5.1e6, Fc = 300 + 4e-5 * p;
    CHECK(fl_seal_on(&s));
    CHECK_REL(fl_seal_force(&s, 1.0, p, NULL, NULL), Fc + 500 * 1.0, 1e-9);           /* exp(-2500) = 0 */
    CHECK_REL(fl_seal_force(&s, -1.0, p, NULL, NULL), -(Fc + 500 * 1.0), 1e-9);
    CHECK_REL(fl_seal_force(&s, 0.02, p, NULL, NULL), Fc * (1 + 0.6 / M_E) + 500 * 0.02, 1e-9);
    CHECK_REL(fl_seal_force(&s, 2e-4, p, NULL, NULL), 1.6 * Fc, 2e-3);                /* the breakaway peak */
    CHECK(fl_seal_force(&s, 0.0, p, NULL, NULL) == 0.0);
    double dv, dp;
    fl_seal_force(&s, 0.0, p, &dv, &dp);
    CHECK_REL(dv, 1.6 * Fc / 1e-5 + 500, 1e-12);
    for (double v = -0.1; v <= 0.1; v += 0.0123) {
        double h = 1e-7, hp = 10.0;
        fl_seal_force(&s, v, p, &dv, &dp);
        double ndv = (fl_seal_force(&s, v + h, p, NULL, NULL) - fl_seal_force(&s, v - h, p, NULL, NULL)) / (2 * h);
        double ndp = (fl_seal_force(&s, v, p + hp, NULL, NULL) - fl_seal_force(&s, v, p - hp, NULL, NULL)) / (2 * hp);
        CHECK_REL(dv, ndv, 1e-5);
        CHECK_REL(dp, ndp, 1e-6);
        /* pressure-dependent seal load: the force scales with F_C0 + k_p p */
        CHECK_REL(fl_seal_force(&s, v, 2 * p, NULL, NULL) - 500 * v, (300 + 8e-5 * p) / Fc * (fl_seal_force(&s, v, p, NULL, NULL) - 500 * v), 1e-9);
    }
    ih_strut_def off = ih_strut_default_def();
    CHECK(!fl_seal_on(&off));
}

static double max_dev_after(const th_csv *c, int col, double t0, double ref) {
    double d = 0;
    for (long r = 0; r < c->nrow; r++)
        if (th_csv_at(c, r, 0) >= t0) d = fmax(d, fabs(th_csv_at(c, r, col) - ref));
    return d;
}

/* The C1 bump (0.1 m half sine, front axle on it at 0.9 s) with the realistic variant's seal
 * friction (gas polytropic, so friction alone acts): the body's height stays within 0.01 mm of its
 * final rest from 5 s on; without friction it is still moving by about a millimetre then (issue 23). */
void test_bump_settles_with_friction(void) {
    char err[512], cmd[1024];
    const char *dirs[2] = { th_tmp("beyond_bump_friction"), NULL };
    static char d2[1024];
    snprintf(d2, sizeof d2, "%s", th_tmp("beyond_bump_plain"));
    dirs[1] = d2;
    const char *poly = "--set strut.fl.gas4_model=polytropic --set strut.fr.gas4_model=polytropic "
                       "--set strut.rl.gas4_model=polytropic --set strut.rr.gas4_model=polytropic";
    for (int k = 0; k < 2; k++) {
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set scenario.duration_s=10 %s %s", dirs[k],
                 k == 0 ? "--set scenario.suspension=../models/suspensions/realistic/C1.ini" : "", k == 0 ? poly : "");
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char path[1100];
        snprintf(path, sizeof path, "%s/trace.csv", dirs[k]);
        th_csv c;
        if (th_csv_read(path, &c) != 0) { CHECK(0); continue; }
        int z = th_csv_col(&c, "z_m");
        double zend = th_csv_at(&c, c.nrow - 1, z), dev = max_dev_after(&c, z, 5.0, zend);
        printf("  bump %s: max |z - z(10 s)| after 5 s = %.4g mm\n", k == 0 ? "with friction" : "without", dev * 1e3);
        if (k == 0) {
            CHECK_MSG(dev < 1e-5, "friction: %g m", dev);
            CHECK(th_csv_col(&c, "ffric_fl_N") >= 0);
        } else {
            CHECK_MSG(dev > 1e-4, "no friction: %g m", dev);
            CHECK(th_csv_col(&c, "ffric_fl_N") < 0 && th_csv_col(&c, "T_fl_2_K") < 0); /* the paper's columns only */
        }
        th_csv_free(&c);
    }
}

/* A U1 network with gas 4 of every strut thermal (time constant tau); node n is fl's gas node. */
static int thermal_net(fl_network *net, double tau, int *n) {
    def_suspension d;
    if (ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &d) != IH_OK) return -1;
    for (int c = 0; c < T_NS; c++) {
        d.strut[c].gas4_model = IH_GAS_THERMAL;
        d.strut[c].gas4_tau_s = tau;
    }
    char err[256];
    int line;
    if (fl_network_build(&d, net, err, sizeof err, &line) != 0) return -1;
    *n = net->chamber[IH_FL][2];
    return 0;
}

/* The state array of the network (inventories | flows | T*) with node n's gas at volume Vg and
 * every other node at its design state. */
static void set_state(const fl_network *net, int n, double Vg, double Ts, double *v) {
    double zero[IH_MAX_STATION] = { 0 };
    for (int i = 0; i < net->nnode; i++) {
        v[i] = fl_node_inventory(net, &net->node[i], net->node[i].p_design_Pa, zero);
        if (net->node[i].thermal) v[net->nnode + net->nq + net->node[i].th] = net->fluid.gas_T_K;
    }
    v[n] = fl_node_volume(&net->node[n], zero) - Vg;
    v[net->nnode + net->nq + net->node[n].th] = Ts;
}

/* Step compression at fixed volume afterwards: the ideal gas with a thermal time constant gives
 * p(t) = p_iso + (p_adi - p_iso) exp(-t / tau) exactly (Pourmovahed and Otis 1990, the thermal
 * time-constant model at constant volume), p_adi = P_d (V0 / V1)^gamma, p_iso = P_d V0 / V1 (absolute). */
void test_thermal_step_relaxation(void) {
    fl_network net;
    int n;
    double tau = 2.0;
    if (thermal_net(&net, tau, &n) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    double Pd = net.node[n].p_design_Pa + IH_PATM_PA, V0 = net.node[n].Vg0_m3, V1 = 0.7 * V0, g = 1.4;
    double v[FL_MAX_NODES + FL_MAX_EDGES + FL_MAX_NODES], p[FL_MAX_NODES], dth[FL_MAX_NODES], zero[IH_MAX_STATION] = { 0 };
    /* the adiabatic step keeps T* (the temperature referred back to V0) at its wall value */
    double Ts = net.fluid.gas_T_K;
    set_state(&net, n, V1, Ts, v);
    CHECK(fl_pressures(&net, v, zero, p, NULL) == 0);
    double padi = Pd * pow(V0 / V1, g), piso = Pd * V0 / V1;
    CHECK_REL(p[n] + IH_PATM_PA, padi, 1e-12);
    int it = net.nnode + net.nq + net.node[n].th;
    double dt = 1e-3, t = 0;
    for (int step = 1; step <= 8000; step++) { /* RK4 in T* */
        double k[4], y0 = v[it];
        for (int s = 0; s < 4; s++) {
            v[it] = y0 + (s == 0 ? 0 : (s == 3 ? dt : 0.5 * dt)) * (s == 0 ? 0 : k[s - 1]);
            fl_thermal_rates(&net, v, zero, dth, NULL);
            k[s] = dth[net.node[n].th];
        }
        v[it] = y0 + dt / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3]);
        t = step * dt;
        if (step % 1000 == 0) {
            CHECK(fl_pressures(&net, v, zero, p, NULL) == 0);
            CHECK_REL(p[n] + IH_PATM_PA, piso + (padi - piso) * exp(-t / tau), 1e-9);
        }
    }
    /* the gas temperature: T = T* (V0 / V1)^(gamma - 1), adiabatic at first, the wall's at the end */
    double T[FL_MAX_NODES];
    fl_thermal_rates(&net, v, zero, NULL, T);
    CHECK_REL(T[n] - net.fluid.gas_T_K, net.fluid.gas_T_K * (pow(V0 / V1, g - 1) - 1) * exp(-t / tau), 1e-6);
}

/* Work done on the gas per cycle of a sinusoidal stroke Vg = V0 (1 + eps sin w t), after the start
 * transient (RK4 in T*, trapezoid in p dV). */
static double loop_work(const fl_network *net, int n, double w, double eps) {
    double v[FL_MAX_NODES + FL_MAX_EDGES + FL_MAX_NODES], p[FL_MAX_NODES], dth[FL_MAX_NODES], zero[IH_MAX_STATION] = { 0 };
    double V0 = net->node[n].Vg0_m3, tau = net->node[n].tau_s, Tp = 2 * M_PI / w;
    int it = net->nnode + net->nq + net->node[n].th, per = 2000;
    if (Tp / per > 0.02 * tau) per = (int)ceil(Tp / (0.02 * tau)); /* RK4 well inside its stability */
    double dt = Tp / per, t_start = ceil(8 * tau / Tp + 2) * Tp, W = 0, pprev = 0, Vprev = 0;
    set_state(net, n, V0, net->fluid.gas_T_K * 1.0, v);
    long nsteps = (long)llround(t_start / dt) + per;
    for (long i = 0; i <= nsteps; i++) {
        double t = i * dt, Vg = V0 * (1 + eps * sin(w * t));
        v[n] = fl_node_volume(&net->node[n], zero) - Vg;
        fl_pressures(net, v, zero, p, NULL);
        if (i > nsteps - per) W -= 0.5 * (p[n] + pprev + 2 * IH_PATM_PA) * (Vg - Vprev);
        pprev = p[n];
        Vprev = Vg;
        /* RK4 for T* over [t, t + dt] with the prescribed volume */
        double k[4], y0 = v[it];
        for (int s = 0; s < 4; s++) {
            double ts = t + (s == 0 ? 0 : (s == 3 ? dt : 0.5 * dt));
            v[n] = fl_node_volume(&net->node[n], zero) - V0 * (1 + eps * sin(w * ts));
            v[it] = y0 + (s == 0 ? 0 : (s == 3 ? dt : 0.5 * dt)) * (s == 0 ? 0 : k[s - 1]);
            fl_thermal_rates(net, v, zero, dth, NULL);
            k[s] = dth[net->node[n].th];
        }
        v[it] = y0 + dt / 6 * (k[0] + 2 * k[1] + 2 * k[2] + k[3]);
    }
    return W;
}

/* Thermal damping: the linear model (p / P = theta - gamma nu, tau theta' = (gamma - 1) nu - theta)
 * dissipates W = pi P V0 eps^2 (gamma - 1) w tau / (1 + (w tau)^2) per cycle: none when adiabatic
 * (w tau >> 1) or isothermal (w tau << 1), the most, pi P V0 eps^2 (gamma - 1) / 2, at w tau = 1. */
void test_thermal_loop_area(void) {
    fl_network net;
    int n;
    double tau = 0.5, eps = 1e-3;
    if (thermal_net(&net, tau, &n) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    double P = net.node[n].p_design_Pa + IH_PATM_PA, V0 = net.node[n].Vg0_m3, g = 1.4;
    double wt[] = { 0.01, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0 }, Wmax = M_PI * P * V0 * eps * eps * (g - 1) / 2, best = 0;
    int ibest = -1;
    for (int i = 0; i < 7; i++) {
        double W = loop_work(&net, n, wt[i] / tau, eps);
        double Wc = M_PI * P * V0 * eps * eps * (g - 1) * wt[i] / (1 + wt[i] * wt[i]);
        printf("  w tau %6.2f: loop work %.5g J, linear theory %.5g J\n", wt[i], W, Wc);
        CHECK_REL(W, Wc, 0.01);
        if (W > best) { best = W; ibest = i; }
    }
    CHECK(ibest == 3); /* the peak at w tau = 1 */
    CHECK_REL(best, Wmax, 0.01);
    CHECK(loop_work(&net, n, 0.001 / tau, eps) < 0.01 * Wmax && loop_work(&net, n, 1000 / tau, eps) < 0.01 * Wmax);
}

/* Over a C1 bump with thermal gas: each gas space's mass, p_abs Vg / T, stays P_d Vg0 / T_w (ideal
 * gas; the trace's pressure and temperature with the gas volume from the oil balance), and the oil
 * of every static group stays as charged (the summary's drift). */
void test_thermal_mass_conserved(void) {
    const char *dir = th_tmp("beyond_thermal_mass");
    char err[512], cmd[1024], path[1100];
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set scenario.suspension=../models/suspensions/U1.ini "
             "--set strut.fl.gas4_model=thermal --set strut.fl.gas4_tau_s=0.5", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    CHECK(th_json_number(path, "oil_mass_error_rel_max") < 1e-9);
    /* U1's fl strut: the bore-annulus oil space (fl_1_fl_3, V = V10 - A1 d + V30 + A3 d, linear oil)
     * and chamber 2 over the gas (container V20 + V40) share the strut's oil */
    def_suspension s;
    CHECK(ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &s) == IH_OK);
    const ih_strut_def *t = &s.strut[IH_FL];
    double beta = s.fluid.beta_Pa, p0 = t->p0_Pa, Pd = p0 + IH_PATM_PA;
    double oil = t->V10_m3 + t->V30_m3 + t->V20_m3; /* at design, the oil's reference density */
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(0); return; }
    int cd = th_csv_col(&c, "defl_fl_m"), c13 = th_csv_col(&c, "p_fl_1_fl_3_Pa"), c2 = th_csv_col(&c, "p_fl_2_Pa"),
        cT = th_csv_col(&c, "T_fl_2_K");
    CHECK(cd >= 0 && c13 >= 0 && c2 >= 0 && cT >= 0 && th_csv_col(&c, "T_fr_2_K") < 0);
    double worst = 0, Tmin = 1e9, Tmax = 0;
    long used = 0;
    for (long r = 0; r < c.nrow && cT >= 0; r++) {
        double d = th_csv_at(&c, r, cd), p13 = th_csv_at(&c, r, c13), p2 = th_csv_at(&c, r, c2), T = th_csv_at(&c, r, cT);
        if (p13 < s.fluid.p_cav_Pa + 2e5) continue; /* the bore's vapour floor: its oil law is not p(v) there */
        double C13 = t->V10_m3 - t->A1_m2 * d + t->V30_m3 + t->A3_m2 * d;
        double v13 = C13 * (1 + (p13 - p0) / beta), Vg = t->V20_m3 + t->V40_m3 - (oil - v13);
        double m = (p2 + IH_PATM_PA) * Vg / T, m0 = Pd * t->V40_m3 / s.fluid.gas_T_K;
        worst = fmax(worst, fabs(m / m0 - 1));
        used++;
        Tmin = fmin(Tmin, T);
        Tmax = fmax(Tmax, T);
    }
    printf("  gas mass: largest relative change %.3g over %ld rows (gas temperature %.2f .. %.2f K)\n", worst, used, Tmin, Tmax);
    CHECK(worst < 1e-7 && used > c.nrow / 2); /* the trace's 9 significant digits */
    CHECK(Tmax - Tmin > 5.0);  /* the bump does heat and cool the gas */
    th_csv_free(&c);
}

/* A 20 s steady turn (step steer to 2 m/s^2 at 80 km/h on C1): with thermal gas the roll creeps
 * from the adiabatic towards the isothermal gas spring's, i.e. towards the polytropic model's roll
 * with n = 1; with the paper's polytropic n = 1.4 it holds. */
void test_thermal_roll_creep(void) {
    char err[512], cmd[1400], path[1100];
    const char *thermal = "--set strut.fl.gas4_model=thermal --set strut.fr.gas4_model=thermal "
                          "--set strut.rl.gas4_model=thermal --set strut.rr.gas4_model=thermal";
    const char *cases[3] = { "--set fluid.gas_n=1.0", thermal, "" };
    double r3[3], r20[3];
    for (int k = 0; k < 3; k++) {
        const char *dir = th_tmp(k == 0 ? "beyond_turn_iso" : k == 1 ? "beyond_turn_thermal" : "beyond_turn_poly");
        snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set scenario.duration_s=20 %s", dir, cases[k]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(path, sizeof path, "%s/trace.csv", dir);
        th_csv c;
        r3[k] = r20[k] = NAN;
        if (th_csv_read(path, &c) != 0) { CHECK(0); continue; }
        int col = th_csv_col(&c, "roll_deg");
        for (long r = 0; r < c.nrow; r++) {
            double t = th_csv_at(&c, r, 0);
            if (fabs(t - 3.0) < 1e-9) r3[k] = th_csv_at(&c, r, col);
            if (fabs(t - 20.0) < 1e-9) r20[k] = th_csv_at(&c, r, col);
        }
        th_csv_free(&c);
    }
    printf("  roll at 3 s / 20 s: isothermal %.3f / %.3f, thermal %.3f / %.3f, polytropic 1.4 %.3f / %.3f deg\n",
           r3[0], r20[0], r3[1], r20[1], r3[2], r20[2]);
    CHECK(r20[1] - r3[1] > 0.15);              /* creep */
    CHECK(fabs(r20[2] - r3[2]) < 0.05);        /* the polytropic model holds */
    CHECK_REL(r20[1], r20[0], 0.02);           /* the thermal gas ends near the isothermal spring */
    CHECK(fabs(r3[1] - r3[2]) < fabs(r3[1] - r3[0])); /* and starts nearer the adiabatic one */
}

/* Input checks name the file, line, key and range. */
void test_beyond_inputs(void) {
    char err[1024];
    const char *tmp = th_tmp("beyond_bad.ini");
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\nfriction_coulomb_N = -5\n") == 0);
    def_suspension s;
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "friction_coulomb_N") && strstr(err, ":62:") && strstr(err, "<= 100000 N"), "%s", err);
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\nfriction_smoothing_mps = 0.005\n") == 0);
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "friction_smoothing_mps") && strstr(err, ":62:") && strstr(err, "friction_stribeck_mps"), "%s", err);
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\ngas3_model = thermal\n") == 0);
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "gas3_model") && strstr(err, ":62:"), "%s", err);
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\ngas4_model = warm\n") == 0);
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "gas4_model") && strstr(err, "thermal"), "%s", err);
    /* gas spaces joined by an ideal link need one model: C2's fl.4-rr.3 with only fl thermal, refused
     * by the loader (the pipe named with its line; test_thermal_pipe_line has the key's line) */
    CHECK(ih_suspension_load_src("models/suspensions/C2.ini", NULL, (const char *[]){ "strut.fl.gas4_model=thermal" }, 1, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "gas4_model") && strstr(err, "[pipe.fl_4-rr_3] (line 130)"), "%s", err);
    /* and the network, built from a definition the loader did not check, still refuses it */
    CHECK(ih_suspension_load_src("models/suspensions/C2.ini", NULL, NULL, 0, &s) == IH_OK);
    s.strut[IH_FL].gas4_model = IH_GAS_THERMAL;
    fl_network net;
    int line;
    CHECK(fl_network_build(&s, &net, err, sizeof err, &line) != 0);
    CHECK_MSG(strstr(err, "gas*_model") != NULL && line > 0, "%s (line %d)", err, line);
}

/* The linear analyses and the new states: thermal gas temperatures are states of the linear model
 * (rows and columns of the analytic Jacobian, named); seal friction is linearised by its tangent at
 * rest only, and the equivalent linearisation refuses it by name. */
void test_beyond_linear(void) {
    char err[1024], cmd[1200];
    const char *out = th_tmp("beyond_linear.json");
    snprintf(cmd, sizeof cmd, "linearize scenarios/bump.ini --set scenario.suspension=../models/suspensions/U1.ini "
             "--set strut.fl.gas4_model=thermal -o %s", out);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    FILE *f = fopen(out, "r");
    char buf[1 << 16];
    size_t n = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f) fclose(f);
    buf[n] = 0;
    CHECK(strstr(buf, "Tstar_fl_2_K") != NULL);
    snprintf(cmd, sizeof cmd, "linearize scenarios/bump.ini --set scenario.suspension=../models/suspensions/realistic/C1.ini "
             "--road-class C -o %s", th_tmp("beyond_linear_eq.json"));
    CHECK(th_run(cmd, err, sizeof err) == IH_ERR_INPUT);
    CHECK_MSG(strstr(err, "seal friction") && strstr(err, "friction_coulomb_N"), "%s", err);
}

/* Gas spaces merged by an ideal pneumatic link (C2: fl.4-rr.3) add their heat capacities and wall
 * conductances: tau = (V_a + V_b) / (V_a / tau_a + V_b / tau_b); one temperature state per merged space. */
void test_thermal_merged_tau(void) {
    def_suspension s;
    const char *sets[] = { "strut.fl.gas4_model=thermal", "strut.fr.gas4_model=thermal", "strut.rl.gas4_model=thermal",
                           "strut.rr.gas4_model=thermal", "strut.fl.gas3_model=thermal", "strut.fr.gas3_model=thermal",
                           "strut.rl.gas3_model=thermal", "strut.rr.gas3_model=thermal", "strut.fl.gas4_tau_s=2",
                           "strut.rr.gas3_tau_s=5" };
    if (ih_suspension_load_src("models/suspensions/C2.ini", NULL, sets, 10, &s) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    fl_network net;
    char err[256];
    int line;
    CHECK(fl_network_build(&s, &net, err, sizeof err, &line) == 0);
    int n = net.chamber[IH_FL][4];
    CHECK(n == net.chamber[IH_RR][3] && net.node[n].thermal);
    double Va = s.strut[IH_FL].V40_m3, Vb = s.strut[IH_RR].V30_m3;
    CHECK_REL(net.node[n].tau_s, (Va + Vb) / (Va / 2.0 + Vb / 5.0), 1e-12);
    CHECK(net.nth == 4); /* C2's eight gas spaces in four merged nodes */
}

/* The trim of thermal gas spaces off their design load (20 % more sprung mass, so the static
 * pressures are well above the charge's): static equilibrium includes the heat balance, so every
 * gas must be at the wall temperature and a flat road must stay at rest, without a temperature
 * change or creep over 5 s. */
void test_thermal_trim_off_design(void) {
    const char *dir = th_tmp("beyond_thermal_laden");
    char err[512], cmd[1024], path[1100];
    snprintf(cmd, sizeof cmd, "run scenarios/flat.ini -o %s --set scenario.suspension=../models/suspensions/U1.ini "
             "--set body.mass_kg=15600 --set strut.fl.gas4_model=thermal --set strut.rr.gas4_model=thermal", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/trace.csv", dir);
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(0); return; }
    int cT = th_csv_col(&c, "T_fl_2_K"), cT2 = th_csv_col(&c, "T_rr_2_K"), cz = th_csv_col(&c, "z_m"), cp = th_csv_col(&c, "p_fl_2_Pa");
    CHECK(cT >= 0 && cT2 >= 0 && cz >= 0 && cp >= 0);
    double p0 = th_csv_at(&c, 0, cp);
    CHECK(p0 > 5.5e6); /* laden: the static pressure is well above the 5 MPa design charge */
    double worstT = 0, worstz = 0;
    for (long r = 0; r < c.nrow; r++) {
        worstT = fmax(worstT, fmax(fabs(th_csv_at(&c, r, cT) - 293.15), fabs(th_csv_at(&c, r, cT2) - 293.15)));
        worstz = fmax(worstz, fabs(th_csv_at(&c, r, cz)));
    }
    printf("  laden, thermal gas at rest: |T - T_w| <= %.3g K, |z| <= %.3g m over 5 s (p %.4g Pa)\n", worstT, worstz, p0);
    CHECK(worstT < 1e-6);
    CHECK(worstz < 1e-7);
    th_csv_free(&c);
}

/* Walther (ASTM D341) against published viscosities: Stachowiak and Batchelor, Engineering Tribology
 * (Butterworth-Heinemann), Table 2.3, dynamic viscosities at 30, 60 and 100 deg C (mPa s) of
 * mineral oils; fitted through 30 and 100 deg C (kinematic at one density, 870 kg/m^3: the density
 * ratio cancels to the few per cent the oil's expansion makes), the 60 deg C value is predicted
 * within 4 % for the heavy machine oils (153 / 34 / 9.1, 250 / 50.5 / 12.6), the spindle oil (18.6 /
 * 6.3 / 2.4) and a light machine oil (45 / 12 / 3.9). (The table's other light machine oil, 38 /
 * 12.1 / 5.3, is 11 % off: two parameters do not fit every oil.) Then the run: a scenario's
 * oil_temperature_C replaces the viscosity the pipes and valves use by rho nu(T). */
void test_walther_viscosity(void) {
    static const double oils[4][3] = { { 153, 34, 9.1 }, { 250, 50.5, 12.6 }, { 18.6, 6.3, 2.4 }, { 45, 12, 3.9 } };
    double rho = 870.0;
    for (int i = 0; i < 4; i++) {
        double n30 = oils[i][0] / rho * 1e3, n100 = oils[i][2] / rho * 1e3; /* mPa s -> mm^2/s */
        double n60 = fl_walther_fit_cSt(303.15, n30, 373.15, n100, 333.15);
        CHECK_REL(n60 * rho * 1e-3, oils[i][1], 0.04);
        CHECK_REL(fl_walther_fit_cSt(303.15, n30, 373.15, n100, 303.15), n30, 1e-12); /* through its points */
        CHECK_REL(fl_walther_fit_cSt(303.15, n30, 373.15, n100, 373.15), n100, 1e-12);
    }
    CHECK_REL(fl_walther_nu_cSt(32, 5.4, 313.15), 32, 1e-12);
    CHECK(fl_walther_nu_cSt(32, 5.4, 273.15) > 5 * 32); /* a cold morning: several-fold (issue 23) */
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    const char *sets[] = { "scenario.oil_temperature_C=-10", "fluid.oil_nu40_cSt=32", "fluid.oil_nu100_cSt=5.4" };
    if (ih_scenario_load_src("scenarios/bump.ini", NULL, 0, sets, 3, &scn) != IH_OK || ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, sets, 3, &s) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    sim *S = calloc(1, sizeof *S);
    CHECK(sim_init(S, &v, &s, &scn) == 0);
    CHECK_REL(S->net.fluid.mu_Pa_s, s.fluid.rho_kg_per_m3 * 1e-6 * fl_walther_nu_cSt(32, 5.4, 263.15), 1e-12);
    sim_free(S);
    s.fluid.oil_nu40_cSt = s.fluid.oil_nu100_cSt = 0; /* no fit: refused, naming the keys */
    CHECK(sim_init(S, &v, &s, &scn) != 0 && strstr(ih_last_error(), "oil_nu40_cSt"));
    free(S);
}
