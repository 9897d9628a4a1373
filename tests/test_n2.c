/* Real nitrogen (issue 23 item 3; docs/MODEL.md, Real nitrogen), against references independent of
 * ihsim's equation of state: the reference equation of Span et al. (2000, tests/n2_span.h), itself
 * first checked against the tables of Jacobsen, Stewart and Jahangiri (1986); then ihsim's Z at 250-350
 * K and 1-20 MPa, the gas laws that use it (polytropic, isothermal, thermal) at a compressed state,
 * and the trimmed static height of a strut whose closed form is p V = Z N R T at the static load. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fluid/n2.h"
#include "fluid/network.h"
#include "fluid/statics.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "n2_span.h"

/* The reference implementation against published table values: Jacobsen, Stewart and Jahangiri,
 * "Thermodynamic Properties of Nitrogen from the Freezing Line to 2000 K at Pressures to 1000 MPa",
 * J. Phys. Chem. Ref. Data 15(2) (1986) 735-908, Table 22 (densities, mol/L). The two equations
 * agree to about 0.05 % there, so 0.1 %. */
void test_n2_reference_tables(void) {
    static const double tab[][3] = { /* T (K), p (MPa), rho (mol/L) */
                                     { 300, 0.101325, 0.04063 }, { 300, 8, 3.2057 },   { 440, 4, 1.0773 },
                                     { 370, 40, 10.462 },        { 950, 10, 1.2218 } };
    for (size_t i = 0; i < sizeof tab / sizeof *tab; i++) {
        double rho = span_rho(tab[i][1] * 1e6, tab[i][0]) * 1e-3;
        printf("  Span 2000 at %g K, %g MPa: %.5f mol/L, Jacobsen 1986 %.5g (%+.3f %%)\n", tab[i][0], tab[i][1], rho,
               tab[i][2], 100.0 * (rho / tab[i][2] - 1.0));
        CHECK_REL(rho, tab[i][2], 1e-3);
    }
}

/* ihsim's Z at (p, T) (its density from fl_n2_density) against the reference's, within 0.5 %: at
 * 300 K for 1, 5, 10, 15, 20 MPa (issue 23 item 3) and at 250, 275, 325, 350 K. Its derivatives
 * against central differences of its own Z and p, and p(rho) rising (the Newton inversions need it). */
void test_n2_eos_vs_reference(void) {
    static const double T[] = { 300, 250, 275, 325, 350 }, P[] = { 1, 5, 10, 15, 20 };
    double worst = 0.0;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++) {
            double p = P[j] * 1e6, rho = fl_n2_density(p, T[i]), rr = span_rho(p, T[i]);
            double Z = p / (rho * FL_N2_R * T[i]), Zr = p / (rr * SPAN_R * T[i]);
            if (i == 0) printf("  300 K, %2g MPa: Z %.5f, reference %.5f (%+.3f %%)\n", P[j], Z, Zr, 100.0 * (Z / Zr - 1.0));
            CHECK_REL(Z, Zr, 5e-3);
            CHECK_REL(fl_n2_Z(rho, T[i], NULL, NULL), Z, 1e-12); /* the inversion returns its own law's density */
            worst = fmax(worst, fabs(Z / Zr - 1.0));
            double zr, zT, h = 1e-5;
            fl_n2_Z(rho, T[i], &zr, &zT);
            double zr_fd = (fl_n2_Z(rho * (1 + h), T[i], NULL, NULL) - fl_n2_Z(rho * (1 - h), T[i], NULL, NULL)) / (2 * h);
            double zT_fd = (fl_n2_Z(rho, T[i] * (1 + h), NULL, NULL) - fl_n2_Z(rho, T[i] * (1 - h), NULL, NULL)) / (2 * h);
            CHECK_NEAR(zr, zr_fd, 1e-8);
            CHECK_NEAR(zT, zT_fd, 1e-8);
            double rdp, Tdp, pp = fl_n2_pressure(rho, T[i], &rdp, &Tdp);
            CHECK_REL(pp, p, 1e-12);
            CHECK_REL(rdp, (fl_n2_pressure(rho * (1 + h), T[i], NULL, NULL) - fl_n2_pressure(rho * (1 - h), T[i], NULL, NULL)) / (2 * h), 1e-8);
            CHECK_REL(Tdp, (fl_n2_pressure(rho, T[i] * (1 + h), NULL, NULL) - fl_n2_pressure(rho, T[i] * (1 - h), NULL, NULL)) / (2 * h), 1e-8);
        }
    printf("  largest |Z / Z_ref - 1| at 250-350 K, 1-20 MPa: %.3f %%\n", 100.0 * worst);
    /* the fit achieves 0.037 % here (docs/MODEL.md): 0.06 %, so a coefficient changed by a few percent
     * or T_c moved by 0.3 K shows */
    CHECK(worst < 6e-4);
    for (double Tk = 150; Tk <= 600; Tk += 50) /* p rises with rho well past the struts' range (to 60 MPa) */
        for (double rho = 0; rho < 16000; rho += 100) {
            double rdp;
            fl_n2_pressure(rho + 50, Tk, &rdp, NULL);
            CHECK_MSG(rdp > 0, "dp/drho <= 0 at %g K, %g mol/m^3", Tk, rho + 50);
        }
    CHECK(fl_n2_density(-1, 300) < 0 && fl_n2_density(1e6, 0) < 0);
}

/* The fit's largest error on its whole range, 200-450 K and 0-30 MPa, on a 5 K x 0.1 MPa grid (0.1
 * to 30 MPa; finer than the fit's 0.25 MPa grid): the number n2.c, n2.h and docs/MODEL.md quote,
 * 0.086 % at 200 K, 13.3 MPa, and below 0.1 % everywhere. */
void test_n2_fit_error(void) {
    double worst = 0.0, wT = 0.0, wp = 0.0;
    for (double T = 200; T <= 450.001; T += 5)
        for (double p = 0.1e6; p <= 30.0001e6; p += 0.1e6) {
            double rho = fl_n2_density(p, T), e = fabs(span_rho(p, T) / rho - 1.0); /* Z / Z_ref = rho_ref / rho */
            if (e > worst) worst = e, wT = T, wp = p;
        }
    printf("  largest |Z / Z_ref - 1| on 200-450 K, 0.1-30 MPa: %.4f %% at %g K, %.1f MPa\n", 100 * worst, wT, wp * 1e-6);
    CHECK(worst < 1e-3);
    CHECK_NEAR(100 * worst, 0.086, 5e-4); /* the documented figure */
    CHECK_NEAR(wT, 200, 1e-9);
    CHECK_NEAR(wp, 13.3e6, 1.0);
}

/* The U1 network with every gas 4 on real nitrogen (and the laws in `sets`); n: fl's gas node. */
static int n2_net(fl_network *net, const char *const *sets, int nset, int *n) {
    def_suspension d;
    if (ih_suspension_load_src("models/suspensions/U1.ini", NULL, sets, nset, &d) != IH_OK) return -1;
    for (int c = 0; c < T_NS; c++) d.strut[c].gas4_eos = IH_EOS_NITROGEN;
    char err[256];
    int line;
    if (fl_network_build(&d, net, err, sizeof err, &line) != 0) return -1;
    *n = net->chamber[IH_FL][2];
    return 0;
}

/* The gas laws with real nitrogen at gas volume 0.7 Vg0, against the reference: the amount N is
 * the design state's, N = rho_ref(P_d, T_w) Vg0 (so the gas mass is the charge's, whatever the
 * volume); the polytropic law's temperature path T = T_w (Vg0 / Vg)^(n - 1), n = 1.4 and 1
 * (isothermal); the thermal law's T = T* (Vg0 / Vg)^(gamma - 1). Pressure = rho R T Z_ref(rho, T)
 * with rho = N / Vg, within 0.5 %. The slopes against central differences; the inverse laws
 * (fl_gas_volume, fl_node_inventory, fl_node_thermal_rest) against the forward ones. */
void test_n2_gas_law(void) {
    /* cases: polytropic (n = 1.4, T_w 293.15 K), isothermal, thermal with gas_n = 1.3 (the thermal law
     * takes gamma = 1.4, not gas_n), polytropic with the charge at T_w = 250 and 350 K (the design
     * density rho_ref(P_d, T_w) at T_w, not at 293.15 K) */
    static const char *const sets[5][2] = { { NULL, NULL }, { "fluid.gas_n=1", NULL },
                                            { "strut.fl.gas4_model=thermal", "fluid.gas_n=1.3" },
                                            { "fluid.gas_T_K=250", NULL }, { "fluid.gas_T_K=350", NULL } };
    static const int nsets[5] = { 0, 1, 2, 1, 1 }, lawof[5] = { 0, 1, 2, 0, 0 };
    for (int cs = 0; cs < 5; cs++) {
        int law = lawof[cs];
        fl_network net;
        int n;
        if (n2_net(&net, sets[cs], nsets[cs], &n) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
        const fl_node *nd = &net.node[n];
        double Tw = net.fluid.gas_T_K, Pd = nd->p_design_Pa + IH_PATM_PA, V0 = nd->Vg0_m3, V1 = 0.7 * V0, zero[IH_MAX_STATION] = { 0 };
        double v[FL_MAX_NODES + FL_MAX_EDGES + FL_MAX_NODES] = { 0 }, p[FL_MAX_NODES];
        for (int i = 0; i < net.nnode; i++) v[i] = fl_node_inventory(&net, &net.node[i], net.node[i].p_design_Pa, zero);
        double Ts = 301.0; /* thermal: a T* off the wall's */
        if (law == 2) {
            for (int i = 0; i < net.nnode; i++)
                if (net.node[i].thermal) v[net.nnode + net.nq + net.node[i].th] = fl_node_thermal_rest(&net, &net.node[i], net.node[i].p_design_Pa, zero);
            CHECK_REL(v[net.nnode + net.nq + nd->th], Tw, 1e-12); /* at rest at the design state: T* = T_w */
            v[net.nnode + net.nq + nd->th] = Ts;
        }
        CHECK(fl_pressures(&net, v, zero, p, NULL) == 0);
        if (law < 2) CHECK_REL(p[n], nd->p_design_Pa, 1e-12); /* the design state */
        double N = span_rho(Pd, Tw) * V0;
        v[n] = fl_node_volume(nd, zero) - V1;
        fl_slopes s;
        CHECK(fl_pressures(&net, v, zero, p, &s) == 0);
        if (cs >= 3) CHECK_REL(Tw, cs == 3 ? 250.0 : 350.0, 1e-15);
        double T = law == 0 ? Tw * pow(V0 / V1, 0.4) : law == 1 ? Tw : Ts * pow(V0 / V1, 0.4), rho = N / V1;
        double pref = rho * SPAN_R * T * span_Z(rho, T);
        printf("  law %d (case %d) at 0.7 Vg0: p_abs %.6g Pa, reference %.6g Pa (%+.3f %%), Z_ref %.4f at %.1f K\n", law, cs,
               p[n] + IH_PATM_PA, pref, 100 * ((p[n] + IH_PATM_PA) / pref - 1), span_Z(rho, T), T);
        CHECK_REL(p[n] + IH_PATM_PA, pref, 5e-3);
        /* slopes by the inventory and by T* */
        double h = 1e-6 * V1, pp[FL_MAX_NODES], pm[FL_MAX_NODES], v0 = v[n];
        v[n] = v0 + h; fl_pressures(&net, v, zero, pp, NULL);
        v[n] = v0 - h; fl_pressures(&net, v, zero, pm, NULL);
        v[n] = v0;
        CHECK_REL(s.dv[n], (pp[n] - pm[n]) / (2 * h), 1e-6);
        CHECK_REL(s.dC[n], -s.dv[n], 1e-15);
        CHECK_REL(fl_node_capacitance(&net, n, v, zero), 1.0 / s.dv[n], 1e-12);
        if (law == 2) {
            int it = net.nnode + net.nq + nd->th;
            v[it] = Ts + 1e-3; fl_pressures(&net, v, zero, pp, NULL);
            v[it] = Ts - 1e-3; fl_pressures(&net, v, zero, pm, NULL);
            v[it] = Ts;
            CHECK_REL(s.dT[n], (pp[n] - pm[n]) / 2e-3, 1e-6);
            /* at rest with the wall at p: the real gas's isothermal volume */
            double pr = 7e6, Vr = fl_node_volume(nd, zero) - fl_node_inventory(&net, nd, pr, zero);
            CHECK_REL(Vr, N / span_rho(pr + IH_PATM_PA, Tw), 5e-3);
            v[n] = fl_node_volume(nd, zero) - Vr;
            v[it] = fl_node_thermal_rest(&net, nd, pr, zero);
            CHECK(fl_pressures(&net, v, zero, p, NULL) == 0);
            CHECK_REL(p[n], pr, 1e-10);
        } else {
            double Vg = fl_gas_volume(&net, nd, p[n]);
            CHECK_REL(Vg, V1, 1e-10);
        }
    }
    /* the fixed-body statics (fluid/statics.c: `ihsim size`, analyze's properties): U1's fl strut
     * compressed by 2 cm, oil incompressible there, so its gas volume is Vg0 - (A1 - A3) 0.02 and
     * the pressure the reference's at N / Vg on the polytropic path (n = 1.4) */
    {
        fl_network net;
        int n;
        if (n2_net(&net, NULL, 0, &n) != 0) { CHECK_MSG(0, "%s", ih_last_error()); return; }
        double defl[IH_MAX_STATION] = { 0.02, 0, 0, 0 }, p[FL_MAX_NODES], Tw = net.fluid.gas_T_K;
        const fl_node *nd = &net.node[n];
        double Pd = nd->p_design_Pa + IH_PATM_PA, V0 = nd->Vg0_m3, Vg = V0 - (net.A1[IH_FL] - net.A3[IH_FL]) * 0.02;
        double rho = span_rho(Pd, Tw) * V0 / Vg, T = Tw * pow(V0 / Vg, 0.4), pref = rho * SPAN_R * T * span_Z(rho, T);
        CHECK(fl_static_pressures(&net, defl, p) == 0);
        printf("  statics, fl compressed 2 cm: p_abs %.6g Pa, reference %.6g Pa (%+.3f %%)\n", p[n] + IH_PATM_PA, pref,
               100 * ((p[n] + IH_PATM_PA) / pref - 1));
        CHECK_REL(p[n] + IH_PATM_PA, pref, 5e-3);
        CHECK_REL(p[net.chamber[IH_FR][2]], nd->p_design_Pa, 1e-12); /* the other struts at their design state */
        /* the statics' Newton slope d Vg / d p (fl_gas_volume_slope) at that state: -Vg / (rho dp/drho + (n - 1)
         * T dp/dT) from the reference's central differences, and a central difference of fl_gas_volume */
        double dVdp = 0, Vs = fl_gas_volume_slope(&net, nd, p[n], &dVdp), hh = 1e-5;
#define SPAN_P(r, t) ((r) * SPAN_R * (t) * span_Z((r), (t)))
        double rdp = (SPAN_P(rho * (1 + hh), T) - SPAN_P(rho * (1 - hh), T)) / (2 * hh);
        double Tdp = (SPAN_P(rho, T * (1 + hh)) - SPAN_P(rho, T * (1 - hh)) ) / (2 * hh);
#undef SPAN_P
        double dp = 1e-4 * (p[n] + IH_PATM_PA);
        double fd = (fl_gas_volume(&net, nd, p[n] + dp) - fl_gas_volume(&net, nd, p[n] - dp)) / (2 * dp);
        printf("  statics' dVg/dp %.6g m^3/Pa, reference %.6g, difference of the volume law %.6g\n", dVdp,
               -Vg / (rdp + 0.4 * Tdp), fd);
        CHECK_REL(Vs, Vg, 5e-3);
        CHECK_REL(dVdp, -Vg / (rdp + 0.4 * Tdp), 5e-3);
        CHECK_REL(dVdp, fd, 1e-6);
    }
    /* a type A strut's annulus (chamber 3) takes gas3_eos, its chamber 2 gas4_eos: U2's fl (no pipes)
     * with the annulus on nitrogen and gas 4 ideal, then the reverse,
     * each chamber's gas at 0.8 Vg0 against the reference (nitrogen) or P_d (Vg0 / Vg)^n (ideal) */
    for (int rev = 0; rev < 2; rev++) {
        def_suspension d;
        if (ih_suspension_load_src("models/suspensions/U2.ini", NULL, NULL, 0, &d) != IH_OK) { CHECK(0); return; }
        CHECK(d.strut[IH_FL].type == IH_STRUT_A);
        if (rev) d.strut[IH_FL].gas4_eos = IH_EOS_NITROGEN;
        else d.strut[IH_FL].gas3_eos = IH_EOS_NITROGEN;
        fl_network net;
        char err[256];
        int line;
        if (fl_network_build(&d, &net, err, sizeof err, &line) != 0) { CHECK_MSG(0, "%s", err); return; }
        double zero[IH_MAX_STATION] = { 0 }, v[FL_MAX_NODES + FL_MAX_EDGES + FL_MAX_NODES] = { 0 }, p[FL_MAX_NODES];
        for (int i = 0; i < net.nnode; i++) v[i] = fl_node_inventory(&net, &net.node[i], net.node[i].p_design_Pa, zero);
        double Tw = net.fluid.gas_T_K, g = net.fluid.gas_n;
        for (int ch = 2; ch <= 3; ch++) {
            int i = net.chamber[IH_FL][ch];
            const fl_node *nd = &net.node[i];
            CHECK(nd->Vg0_m3 > 0);
            double save = v[i], Pd = nd->p_design_Pa + IH_PATM_PA, V0 = nd->Vg0_m3, V1 = 0.8 * V0;
            v[i] = fl_node_volume(nd, zero) - V1;
            CHECK(fl_pressures(&net, v, zero, p, NULL) == 0);
            int real = (ch == 3) != rev;
            double rho = span_rho(Pd, Tw) * V0 / V1, T = Tw * pow(V0 / V1, g - 1.0);
            double pref = real ? rho * SPAN_R * T * span_Z(rho, T) : Pd * pow(V0 / V1, g);
            printf("  U2 fl chamber %d (%s) at 0.8 Vg0: p_abs %.6g Pa, %s %.6g Pa\n", ch, real ? "nitrogen" : "ideal",
                   p[i] + IH_PATM_PA, real ? "reference" : "P_d (Vg0 / Vg)^n", pref);
            CHECK_REL(p[i] + IH_PATM_PA, pref, real ? 5e-3 : 1e-12);
            v[i] = save;
        }
    }
    /* spaces joined by a gas pipe need one equation of state */
    def_suspension d;
    if (ih_suspension_load_src("models/suspensions/C2.ini", NULL, NULL, 0, &d) != IH_OK) { CHECK(0); return; }
    d.strut[IH_FL].gas4_eos = IH_EOS_NITROGEN;
    fl_network net;
    char err[256];
    int line;
    int rc = fl_network_build(&d, &net, err, sizeof err, &line);
    CHECK_MSG(rc != 0 && strstr(err, "gas*_eos") && line > 0, "%d %s", rc, err);
}

/* A strut trims where p V = Z N R T puts it. U1 with every strut recharged to P_d = 12 MPa (areas and
 * gas volumes a third, so the truck's static load holds 15 MPa and the gas sits at 0.8 Vg0, away
 * from the stops) and the isothermal gas (gas_n = 1): the static load fixes the pressure P (the
 * same ideal or real), so the gas volumes differ by Vg0 (P_d / P) (Z(P) / Z(P_d) - 1), the strut
 * deflections by that over A1 - A3 (the oil, at the same pressure in both, cancels). Z from the
 * reference at T_w. */
void test_n2_static_height(void) {
    def_suspension d;
    if (ih_suspension_load_src("models/suspensions/U1.ini", NULL, NULL, 0, &d) != IH_OK) { CHECK(0); return; }
    char sets[2048] = "--set fluid.gas_n=1 --set scenario.duration_s=0.02";
    for (int c = 0; c < T_NS; c++) {
        const ih_strut_def *t = &d.strut[c];
        size_t len = strlen(sets);
        snprintf(sets + len, sizeof sets - len, " --set strut.%s.p0_Pa=12e6 --set strut.%s.A1_m2=%.12g --set strut.%s.A3_m2=%.12g "
                 "--set strut.%s.V40_m3=%.12g", ih_corner_name[c], ih_corner_name[c], t->A1_m2 / 3, ih_corner_name[c],
                 t->A3_m2 / 3, ih_corner_name[c], t->V40_m3 / 3);
    }
    double defl[2], P[2];
    for (int k = 0; k < 2; k++) {
        const char *dir = th_tmp(k ? "n2_trim_real" : "n2_trim_ideal");
        char cmd[4096], err[512], path[1100];
        snprintf(cmd, sizeof cmd, "run scenarios/flat.ini -o %s --set scenario.suspension=../models/suspensions/U1.ini %s%s", dir,
                 sets, k ? " --set strut.fl.gas4_eos=nitrogen --set strut.fr.gas4_eos=nitrogen --set strut.rl.gas4_eos=nitrogen"
                           " --set strut.rr.gas4_eos=nitrogen" : "");
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(path, sizeof path, "%s/trace.csv", dir);
        th_csv c;
        if (th_csv_read(path, &c) != 0) { CHECK(0); return; }
        int cd = th_csv_col(&c, "defl_fl_m"), cp = th_csv_col(&c, "p_fl_2_Pa");
        CHECK(cd >= 0 && cp >= 0);
        defl[k] = th_csv_at(&c, 0, cd);
        P[k] = th_csv_at(&c, 0, cp) + IH_PATM_PA;
        th_csv_free(&c);
    }
    const ih_strut_def *t = &d.strut[IH_FL];
    double Tw = d.fluid.gas_T_K, Pd = 12e6 + IH_PATM_PA, V0 = t->V40_m3 / 3, A2 = (t->A1_m2 - t->A3_m2) / 3;
    double Zd = Pd / (span_rho(Pd, Tw) * SPAN_R * Tw), Z = P[1] / (span_rho(P[1], Tw) * SPAN_R * Tw);
    double expect = V0 * (Pd / P[1]) * (1.0 - Z / Zd) / A2;
    printf("  static P %.6g / %.6g Pa (ideal / real), deflection %.5f / %.5f m: real - ideal %+.3f mm, p V = Z N R T %+.3f mm\n",
           P[0], P[1], defl[0], defl[1], 1e3 * (defl[1] - defl[0]), 1e3 * expect);
    CHECK_REL(P[1], P[0], 1e-6);
    CHECK(P[1] > 1.2 * Pd); /* well off the design state */
    CHECK(fabs(expect) > 1e-3);
    CHECK_NEAR(defl[1] - defl[0], expect, 0.1 * fabs(expect));
}

/* `ihsim size` with real nitrogen: the sizing matches the bounce rate k = A2^2 d p_abs / d Vg of
 * each strut (U1: one gas space per strut, no coupling), and d p_abs / d Vg = -(rho dp/drho + (n -
 * 1) T dp/dT) / Vg on the polytropic path (docs/MODEL.md, Real nitrogen) against n P / Vg of the
 * ideal gas. So at one target rate the real gas's V40 is the ideal's times (rho dp/drho + (n - 1)
 * T dp/dT) / (n P) at the design state, the derivatives from the reference (central differences). */
void test_n2_size(void) {
    const char *id = th_tmp("n2_size_ideal.ini"), *re = th_tmp("n2_size_real.ini");
    const char *d1 = th_tmp("n2_design1.ini"), *d2 = th_tmp("n2_design2.ini"), *d3 = th_tmp("n2_design3.ini"), *d4 = th_tmp("n2_design4.ini");
    CHECK(th_copy_edit("models/designs/U1.ini", d1, "[strut.fl]\ntype = B\n", "[strut.fl]\ntype = B\ngas4_eos = nitrogen\n") == 0);
    CHECK(th_copy_edit(d1, d2, "[strut.fr]\ntype = B\n", "[strut.fr]\ntype = B\ngas4_eos = nitrogen\n") == 0);
    CHECK(th_copy_edit(d2, d3, "[strut.rl]\ntype = B\n", "[strut.rl]\ntype = B\ngas4_eos = nitrogen\n") == 0);
    CHECK(th_copy_edit(d3, d4, "[strut.rr]\ntype = B\n", "[strut.rr]\ntype = B\ngas4_eos = nitrogen\n") == 0);
    char cmd[2048], err[512];
    snprintf(cmd, sizeof cmd, "size models/designs/U1.ini -o %s", id);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "size %s -o %s", d4, re);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    def_suspension a, b;
    if (ih_suspension_load_src(id, NULL, NULL, 0, &a) != IH_OK || ih_suspension_load_src(re, NULL, NULL, 0, &b) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return;
    }
    double T = a.fluid.gas_T_K, n = a.fluid.gas_n, P = a.design.p0_Pa + IH_PATM_PA, rho = span_rho(P, T), h = 1e-5;
#define SPAN_P(r, t) ((r) * SPAN_R * (t) * span_Z((r), (t)))
    double rdp = (SPAN_P(rho * (1 + h), T) - SPAN_P(rho * (1 - h), T)) / (2 * h);
    double Tdp = (SPAN_P(rho, T * (1 + h)) - SPAN_P(rho, T * (1 - h))) / (2 * h);
#undef SPAN_P
    double ratio = (rdp + (n - 1) * Tdp) / (n * P);
    for (int c = 0; c < T_NS; c++) {
        CHECK(b.strut[c].gas4_eos == IH_EOS_NITROGEN && a.strut[c].gas4_eos == IH_EOS_IDEAL); /* written back */
        CHECK_REL(b.strut[c].A1_m2, a.strut[c].A1_m2, 1e-12); /* the load fixes the areas */
        if (c == 0)
            printf("  sized V40 real / ideal %.5f, reference (rho dp/drho + (n - 1) T dp/dT) / (n P) %.5f\n",
                   b.strut[c].V40_m3 / a.strut[c].V40_m3, ratio);
        CHECK_REL(b.strut[c].V40_m3 / a.strut[c].V40_m3, ratio, 2e-3);
    }
}

/* `ihsim size` writes gas3_eos back: U2 (type A) with the fl annulus on nitrogen, sized, reloads with
 * it (and only it) on nitrogen. */
void test_n2_write_gas3(void) {
    const char *d1 = th_tmp("n2_design_u2.ini"), *out = th_tmp("n2_size_u2.ini");
    CHECK(th_copy_edit("models/designs/U2.ini", d1, "[strut.fl]\ntype = A\n", "[strut.fl]\ntype = A\ngas3_eos = nitrogen\n") == 0);
    char cmd[2048], err[512];
    snprintf(cmd, sizeof cmd, "size %s -o %s", d1, out);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    def_suspension b;
    if (ih_suspension_load_src(out, NULL, NULL, 0, &b) != IH_OK) { CHECK_MSG(0, "%s", ih_last_error()); return; }
    for (int c = 0; c < T_NS; c++) {
        CHECK(b.strut[c].type == IH_STRUT_A && b.strut[c].gas4_eos == IH_EOS_IDEAL);
        CHECK(b.strut[c].gas3_eos == (c == IH_FL ? IH_EOS_NITROGEN : IH_EOS_IDEAL));
    }
}

/* Bad gas*_eos values and places: the error names the file, line, key and the valid values. */
void test_n2_inputs(void) {
    const char *tmp = th_tmp("n2_bad.ini");
    def_suspension s;
    char err[1024];
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\ngas4_eos = argon\n") == 0);
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "n2_bad.ini") && strstr(err, ":62:") && strstr(err, "gas4_eos") && strstr(err, "ideal") &&
              strstr(err, "nitrogen"), "%s", err);
    CHECK(th_copy_edit("models/suspensions/U1.ini", tmp, "stop_ramp_m = 0.01\n", "stop_ramp_m = 0.01\ngas3_eos = nitrogen\n") == 0);
    CHECK(ih_suspension_load_src(tmp, NULL, NULL, 0, &s) == IH_ERR_INPUT);
    snprintf(err, sizeof err, "%s", ih_last_error());
    CHECK_MSG(strstr(err, "gas3_eos") && strstr(err, ":62:") && strstr(err, "type B"), "%s", err);
    /* a type A annulus may take it; a run's --set too */
    CHECK(ih_suspension_load_src("models/suspensions/C2.ini", NULL, (const char *[]){ "strut.fl.gas3_eos=nitrogen" }, 1, &s) == IH_OK);
    CHECK(s.strut[IH_FL].gas3_eos == IH_EOS_NITROGEN && s.strut[IH_FR].gas3_eos == IH_EOS_IDEAL);
    CHECK(ih_suspension_load_src("models/suspensions/C1.ini", NULL, (const char *[]){ "strut.rr.gas4_eos=nitrogen" }, 1, &s) == IH_OK);
    CHECK(s.strut[IH_RR].gas4_eos == IH_EOS_NITROGEN && s.strut[IH_FL].gas4_eos == IH_EOS_IDEAL);
}

/* Leaving the fit's range (200-450 K, 0-30 MPa). A C1 with real nitrogen in every gas 4 over a 0.3 m
 * bump (three times the shipped one) compresses a front gas past 30 MPa: the run warns once, naming
 * the node, at its largest p_abs (the trace's, to the row) and at the temperature of the polytropic
 * path there from the reference: T = T_w (rho / rho_d)^(n - 1) with rho_ref(p, T) = rho, solved by
 * bisection (rho_d = rho_ref(P_d, T_w)). The shipped 0.1 m bump stays inside and does not warn. A
 * charge beyond 30 MPa is refused at load, one just inside accepted. */
void test_n2_range(void) {
    const char *n2 = "--set strut.fl.gas4_eos=nitrogen --set strut.fr.gas4_eos=nitrogen --set strut.rl.gas4_eos=nitrogen "
                     "--set strut.rr.gas4_eos=nitrogen --set scenario.duration_s=1.3";
    for (int k = 0; k < 2; k++) {
        const char *dir = th_tmp(k ? "n2_range_in" : "n2_range_out");
        char cmd[1024], err[4096], path[1100];
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s %s%s", dir, n2, k ? "" : " --set bump.1.height_m=0.3");
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        const char *w = strstr(err, "(gas*_eos = nitrogen) leaves the fit's range");
        if (k) { CHECK_MSG(!w, "%s", err); continue; }
        CHECK_MSG(w && strstr(err, "gas space fr_2 ") && !strstr(w + 50, "leaves the fit's range"), "%s", err);
        double pw = 0, Tw_ = 0;
        const char *f = w ? strstr(w, "farthest at p_abs ") : NULL;
        CHECK(f && sscanf(f, "farthest at p_abs %lf MPa, %lf K", &pw, &Tw_) == 2);
        snprintf(path, sizeof path, "%s/trace.csv", dir);
        th_csv c;
        if (th_csv_read(path, &c) != 0) { CHECK(0); return; }
        int cp = th_csv_col(&c, "p_fr_2_Pa");
        double pmax = 0;
        for (long r = 0; r < c.nrow; r++) pmax = fmax(pmax, th_csv_at(&c, r, cp) + IH_PATM_PA);
        th_csv_free(&c);
        def_suspension d;
        if (ih_suspension_load_src("models/suspensions/C1.ini", NULL, NULL, 0, &d) != IH_OK) { CHECK(0); return; }
        double T0 = d.fluid.gas_T_K, n = d.fluid.gas_n, rd = span_rho(d.strut[IH_FR].p0_Pa + IH_PATM_PA, T0), P = pw * 1e6;
        double lo = T0, hi = 700; /* rho_ref(P, T) falls with T, the path's rho(T) rises: one crossing */
        for (int i = 0; i < 60; i++) {
            double T = 0.5 * (lo + hi);
            if (span_rho(P, T) > rd * pow(T / T0, 1.0 / (n - 1.0))) lo = T;
            else hi = T;
        }
        printf("  0.3 m bump: warning at %.4g MPa, %.1f K; trace's largest p_abs %.6g MPa; the path's T there %.2f K\n", pw,
               Tw_, pmax * 1e-6, 0.5 * (lo + hi));
        CHECK(P > 30e6);
        CHECK_REL(P, pmax, 1e-3);
        CHECK_REL(Tw_, 0.5 * (lo + hi), 5e-3);
    }
    def_suspension s;
    const char *bad[] = { "strut.fl.gas4_eos=nitrogen", "strut.fl.p0_Pa=5e7" }, *ideal[] = { "strut.fl.p0_Pa=5e7" };
    const char *inside[] = { "strut.fl.gas4_eos=nitrogen", "strut.fl.p0_Pa=29.8e6" };
    const char *bad3[] = { "strut.fl.gas3_eos=nitrogen", "strut.fl.p3_Pa=30e6" };
    CHECK(ih_suspension_load_src("models/suspensions/C1.ini", NULL, bad, 2, &s) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "p0_Pa") && strstr(ih_last_error(), "0-30 MPa"), "%s", ih_last_error());
    CHECK(ih_suspension_load_src("models/suspensions/C1.ini", NULL, ideal, 1, &s) == IH_OK); /* the ideal gas: any charge */
    CHECK(ih_suspension_load_src("models/suspensions/C1.ini", NULL, inside, 2, &s) == IH_OK);
    CHECK(ih_suspension_load_src("models/suspensions/C2.ini", NULL, bad3, 2, &s) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "p3_Pa"), "%s", ih_last_error());
}
