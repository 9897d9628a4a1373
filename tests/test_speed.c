/* Issue 19's cheaper handling runs against their references: the Magic Formula's weighting
 * functions (whose zero shifts skip libm calls) against Pacejka's equations written out here,
 * the comfort samples from a step's Taylor polynomial against CVodeGetDky per sample, and the
 * 0.3 g root's lateral acceleration against the full model evaluation's. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "run/run_internal.h"
#include "solver/sim.h"
#include "tyre/mf.h"

static double sgn(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }
static double min1(double e) { return e > 1.0 ? 1.0 : e; }

/* Pacejka, Tyre and Vehicle Dynamics (2nd ed.), Eq. 4.E9-4.E30 (camber zero, PAC2002 names and
 * argument alpha + S_Hy) and the cosine weighting functions Eq. 4.E50-4.E67, term by term and
 * without shortcuts. */
static void mf_reference(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    double fz0 = t->FNOMIN * t->LFZO, dfz = (Fz - fz0) / fz0;
    /* pure longitudinal slip */
    double SHx = (t->PHX1 + t->PHX2 * dfz) * t->LHX, kx = kappa + SHx, Cx = t->PCX1 * t->LCX;
    double mux = (t->PDX1 + t->PDX2 * dfz) * t->LMUX * mu, Dx = mux * Fz;
    double Ex = min1((t->PEX1 + t->PEX2 * dfz + t->PEX3 * dfz * dfz) * (1.0 - t->PEX4 * sgn(kx)) * t->LEX);
    double Kx = Fz * (t->PKX1 + t->PKX2 * dfz) * exp(t->PKX3 * dfz) * t->LKX;
    double Bx = Kx / (Cx * Dx + (Dx >= 0 ? 1e-9 : -1e-9));
    double SVx = Fz * (t->PVX1 + t->PVX2 * dfz) * t->LVX * t->LMUX * mu;
    double Fx0 = Dx * sin(Cx * atan(Bx * kx - Ex * (Bx * kx - atan(Bx * kx)))) + SVx;
    /* pure lateral slip */
    double SHy = (t->PHY1 + t->PHY2 * dfz) * t->LHY, ay = alpha + SHy, Cy = t->PCY1 * t->LCY;
    double muy = (t->PDY1 + t->PDY2 * dfz) * t->LMUY * mu, Dy = muy * Fz;
    double Ey = min1((t->PEY1 + t->PEY2 * dfz) * (1.0 - t->PEY3 * sgn(ay)) * t->LEY);
    double Ky = t->PKY1 * fz0 * sin(2.0 * atan(Fz / (t->PKY2 * fz0))) * t->LKY;
    double By = Ky / (Cy * Dy + (Dy >= 0 ? 1e-9 : -1e-9));
    double SVy = Fz * (t->PVY1 + t->PVY2 * dfz) * t->LVY * t->LMUY * mu;
    double Fy0 = Dy * sin(Cy * atan(By * ay - Ey * (By * ay - atan(By * ay)))) + SVy;
    /* combined slip */
    double Bxa = t->RBX1 * cos(atan(t->RBX2 * kappa)) * t->LXAL, Cxa = t->RCX1, Exa = min1(t->REX1 + t->REX2 * dfz);
    double SHxa = t->RHX1, as = alpha + SHxa;
    double Gxa = cos(Cxa * atan(Bxa * as - Exa * (Bxa * as - atan(Bxa * as)))) /
                 cos(Cxa * atan(Bxa * SHxa - Exa * (Bxa * SHxa - atan(Bxa * SHxa))));
    double Byk = t->RBY1 * cos(atan(t->RBY2 * (alpha - t->RBY3))) * t->LYKA, Cyk = t->RCY1;
    double Eyk = min1(t->REY1 + t->REY2 * dfz), SHyk = t->RHY1 + t->RHY2 * dfz, ks = kappa + SHyk;
    double Gyk = cos(Cyk * atan(Byk * ks - Eyk * (Byk * ks - atan(Byk * ks)))) /
                 cos(Cyk * atan(Byk * SHyk - Eyk * (Byk * SHyk - atan(Byk * SHyk))));
    double DVyk = muy * Fz * (t->RVY1 + t->RVY2 * dfz) * cos(atan(t->RVY4 * alpha));
    double SVyk = DVyk * sin(t->RVY5 * atan(t->RVY6 * kappa)) * t->LVYKA;
    *Fx = Gxa * Fx0;
    *Fy = Gyk * Fy0 + SVyk;
}

/* mf_forces with the cosine weighting against mf_reference, on the shipped steer tyre (no
 * combined-slip shifts: the shortcuts taken) and on it with every shift the shortcuts test for set
 * (RHX1, RHY1, RHY2, RVY1, RVY2, PKX3), across zero and nonzero slips and three loads; 1e-12 of
 * the force (the library writes cos(atan x) as 1 / sqrt(1 + x^2)). */
void test_mf_weighting_reference(void) {
    mf_tyre base, t;
    char err[512];
    CHECK_MSG(mf_read_tir("models/tyres/ihsim_steer_315_80R22_5.tir", &base, err, sizeof err) == 0, "%s", err);
    CHECK(base.combined == MF_COMBINED_WEIGHTING && base.RHX1 == 0.0 && base.RHY1 == 0.0 && base.RVY1 == 0.0);
    base.clamp = 0;
    static const double kap[] = { 0.0, 0.004, -0.02, 0.1, -0.3 }, alp[] = { 0.0, 0.01, -0.04, 0.12 }, fzs[] = { 12000, 29912, 41000 };
    int n = 0;
    double worst = 0.0;
    for (int variant = 0; variant < 2; variant++) {
        t = base;
        if (variant) {
            t.RHX1 = 0.02, t.RHY1 = 0.01, t.RHY2 = -0.004, t.RVY1 = 0.03, t.RVY2 = 0.01, t.RVY4 = 12.0, t.RVY5 = 1.9;
            t.RVY6 = 9.0, t.PKX3 = 0.3, t.REX1 = 0.2, t.REY2 = 0.1;
        }
        for (size_t i = 0; i < sizeof fzs / sizeof *fzs; i++)
            for (size_t a = 0; a < sizeof kap / sizeof *kap; a++)
                for (size_t b = 0; b < sizeof alp / sizeof *alp; b++) {
                    double fx, fy, rx, ry;
                    mf_forces(&t, fzs[i], kap[a], alp[b], 0.9, &fx, &fy);
                    mf_reference(&t, fzs[i], kap[a], alp[b], 0.9, &rx, &ry);
                    double ex = fabs(fx - rx) / (fabs(rx) + 1e-6), ey = fabs(fy - ry) / (fabs(ry) + 1e-6);
                    worst = fmax(worst, fmax(ex, ey));
                    CHECK_MSG(ex < 1e-12 && ey < 1e-12, "variant %d Fz %g kappa %g alpha %g: Fx %.17g vs %.17g, Fy %.17g vs %.17g",
                              variant, fzs[i], kap[a], alp[b], fx, rx, fy, ry);
                    n++;
                }
    }
    printf("  %d points, largest relative difference %.2g\n", n, worst);
}

/* The comfort figures from the steps' Taylor polynomials against those from CVodeGetDky at every
 * sample (run_comfort_poly_enable(0)): the same polynomial, so equal to rounding (1e-10 allowed;
 * a wrong derivative term moves them by percent), on a bump (ride) and a fishhook (handling). */
void test_comfort_poly_vs_dky(void) {
    static const char *const bump[] = { "scenario.suspension=../models/suspensions/C1.ini" };
    static const char *const hook[] = { "scenario.suspension=../models/suspensions/U1.ini", "scenario.speed_kmh=40",
                                        "steer.amplitude_deg=343", "scenario.duration_s=6" };
    struct { const char *path; const char *const *ov; int nov; } c[2] = { { "scenarios/bump.ini", bump, 1 },
                                                                          { "scenarios/fishhook.ini", hook, 4 } };
    for (int k = 0; k < 2; k++) {
        ih_summary s[2];
        for (int off = 0; off < 2; off++) {
            run_comfort_poly_enable(!off);
            CHECK_MSG(ih_run_scenario(c[k].path, c[k].ov, c[k].nov, NULL, &s[off], 0) == IH_OK, "%s", ih_last_error());
        }
        run_comfort_poly_enable(1);
        static const size_t fig[] = { offsetof(ih_summary, az_wk_rms_mps2), offsetof(ih_summary, seat_ax_wd_rms_mps2),
            offsetof(ih_summary, seat_ax_crest), offsetof(ih_summary, seat_ax_mtvv_mps2), offsetof(ih_summary, seat_ax_vdv_mps1p75),
            offsetof(ih_summary, seat_ay_wd_rms_mps2), offsetof(ih_summary, seat_ay_mtvv_mps2), offsetof(ih_summary, seat_ay_vdv_mps1p75),
            offsetof(ih_summary, seat_az_wk_rms_mps2), offsetof(ih_summary, seat_az_crest), offsetof(ih_summary, seat_az_mtvv_mps2),
            offsetof(ih_summary, seat_az_vdv_mps1p75), offsetof(ih_summary, seat_roll_we_rms_radps2),
            offsetof(ih_summary, seat_pitch_we_rms_radps2), offsetof(ih_summary, seat_yaw_we_rms_radps2),
            offsetof(ih_summary, seat_av_comfort_mps2) };
        int nfig = (int)(sizeof fig / sizeof *fig);
        double worst = 0.0;
        for (int i = 0; i < nfig; i++) {
            double a = *(const double *)((const char *)&s[0] + fig[i]), b = *(const double *)((const char *)&s[1] + fig[i]);
            double e = b != 0.0 ? fabs(a / b - 1.0) : fabs(a);
            worst = fmax(worst, e);
            CHECK_MSG(isfinite(a) && e < 1e-10, "%s: figure %d: %.17g from the polynomial, %.17g from CVodeGetDky", c[k].path, i, a, b);
        }
        CHECK(s[0].steps == s[1].steps && s[0].rhs_evals == s[1].rhs_evals); /* the samples do not touch the integration */
        printf("  %s: %d figures, largest relative difference %.2g\n", c[k].path, nfig, worst);
    }
}

static unsigned long long rng = 0x9e3779b97f4a7c15ULL;
static double urand(void) { /* xorshift64, uniform in [-1, 1) */
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 4503599627370496.0 - 1.0;
}

/* sim_lateral_accel (the 0.3 g root's) against sim_eval's sample: the same bits, on the fishhook
 * and the braking-in-turn models off their trim (side slip, yaw and roll, wheel slips, unsprung
 * and tyre motion) during the manoeuvre, and with linearisation inputs on the road. */
void test_root_lateral_accel(void) {
    static const char *const scn[] = { "scenarios/fishhook.ini", "scenarios/brake_in_turn.ini", "scenarios/step_steer.ini" };
    rng = 0x9e3779b97f4a7c15ULL;
    for (size_t k = 0; k < sizeof scn / sizeof *scn; k++) {
        def_scenario sd;
        def_vehicle v;
        def_suspension s;
        if (ih_scenario_load_src(scn[k], NULL, 0, NULL, 0, &sd) != IH_OK || ih_vehicle_load_src(sd.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
            ih_suspension_load_src(sd.suspension_path, NULL, NULL, 0, &s) != IH_OK) {
            CHECK_MSG(0, "%s: %s", scn[k], ih_last_error());
            continue;
        }
        sim *S = calloc(1, sizeof *S);
        CHECK(sim_init(S, &v, &s, &sd) == 0);
        int n = S->L.n, same = 0, tried = 0;
        double *y0 = calloc((size_t)n, sizeof(double)), *y = calloc((size_t)n, sizeof(double)), u[SIM_NU_MAX];
        CHECK(sim_trim(S, y0) == 0);
        sim_start_rolling(S, y0, S->speed_mps);
        const sim_layout *L = &S->L;
        for (int variant = 0; variant < 12; variant++) {
            memcpy(y, y0, sizeof(double) * (size_t)n);
            y[L->vel + L->iy] += 0.8 * urand();
            y[L->vel + L->ipsi] += 0.2 * urand();
            y[L->vel + VH_PHI] += 0.05 * urand();
            y[L->pos + VH_PHI] += 0.02 * urand();
            y[L->pos + L->ipsi] += 0.3 * urand();
            for (int c = 0; c < T_NS; c++) {
                y[L->w + c] *= 1.0 + 0.05 * urand();
                y[L->pos + VH_ZU + c] += 0.01 * urand();
                y[L->vel + VH_ZU + c] += 0.2 * urand();
            }
            for (int i = 0; i < SIM_NU(S->vm.ns); i++) u[i] = variant % 3 == 2 ? 0.005 * urand() : 0.0;
            S->lin_u = variant % 3 == 2 ? u : NULL;
            double t = sd.steer.start_s + 0.05 * variant;
            sim_sample smp;
            if (sim_eval(S, t, y, NULL, &smp) != 0) continue;
            double ay = sim_lateral_accel(S, t, y);
            tried++;
            same += ay == smp.ay;
            CHECK_MSG(ay == smp.ay && smp.ay != 0.0, "%s variant %d: %.17g vs sim_eval's %.17g", scn[k], variant, ay, smp.ay);
        }
        S->lin_u = NULL;
        CHECK(tried >= 10);
        printf("  %s: %d of %d states the same bits\n", scn[k], same, tried);
        free(y0), free(y);
        sim_free(S);
        free(S);
    }
}
