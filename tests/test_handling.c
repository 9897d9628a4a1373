/* Handling: the .tir reader and Magic Formula against hand calculations from the measured truck
 * tyre, and the 14-DOF vehicle against the linear bicycle model and the static roll, pitch and
 * load-transfer formulas (with the suspension's quasi-static forces from the analysis module). */
#include <stdio.h>
#include <string.h>

#include "analysis/props.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "tyre/mf.h"

#define TIR "tests/fixtures/335_65R22_5_G275MSA_95psi.tir"
#define G 9.80665
#define D2R (M_PI / 180.0)

/* The measured tyre loads; its cornering stiffness at FNOMIN and its peak friction agree with
 * the values worked out by hand from the file's coefficients. */
void test_tir_measured_truck_tyre(void) {
    mf_tyre t;
    char err[512];
    CHECK_MSG(mf_read_tir(TIR, &t, err, sizeof err) == 0, "%s", err);
    CHECK(t.combined == MF_COMBINED_ELLIPSE);           /* FE_METHOD = 'YES' */
    CHECK_NEAR(t.FNOMIN, 29912, 1e-9);
    CHECK_NEAR(t.R0, 0.4990, 1e-12);
    /* by hand: Kya = |PKY1| FNOMIN sin(2 atan(1 / PKY2)) with PKY1 = -9.5432, PKY2 = 2.4559 */
    double Ky = 9.5432 * 29912 * sin(2 * atan(1 / 2.4559));
    CHECK_REL(mf_cornering_stiffness(&t, 29912), Ky, 0.01);
    /* by hand: peak longitudinal friction = PDX1 = 0.84003 at FNOMIN (PCX1 = 1.4 > 1: the peak is reached) */
    double mux = 0;
    for (double k = 0; k < 1.0; k += 1e-4) mux = fmax(mux, mf_fx0(&t, 29912, k, 1.0) / 29912);
    CHECK_REL(mux, 0.84003, 0.001);
    /* slip stiffness by hand: FNOMIN PKX1 = 29912 x 6.3425 */
    CHECK_REL(mf_slip_stiffness(&t, 29912), 29912 * 6.3425, 0.001);
    /* Fy0 at alpha = 0.1 rad by hand (Eq. 4.E19-4.E30 with the file's values, dfz = 0, camber 0,
     * argument alpha + S_Hy as MSC's PAC2002 Eq. 31 and TNO MF-Tyre take it) */
    double Cy = 0.54764, Dy = -1.1188 * 29912, SHy = 3.5499e-3, SVy = 29912 * 3.1041e-3;
    double ay = 0.1 + SHy, Ey = 5.6372e-2 * (1 - (-2.8765e-1)), By = -Ky / (Cy * Dy);
    double by = By * ay, fy = Dy * sin(Cy * atan(by - Ey * (by - atan(by)))) + SVy;
    CHECK_REL(mf_fy0(&t, 29912, 0.1, 1.0), fy, 1e-6);
    /* lateral peak friction: C < 1, so |Fy| approaches |Dy| sin(C pi/2) and never exceeds it */
    double fmax = 0;
    for (double a = 0; a < 1.5; a += 1e-3) fmax = fmax < fabs(mf_fy0(&t, 29912, a, 1.0) - SVy) ? fabs(mf_fy0(&t, 29912, a, 1.0) - SVy) : fmax;
    CHECK(fmax <= fabs(Dy) * sin(Cy * M_PI / 2) * 1.0001);
    CHECK(fmax > 0.9 * fabs(Dy) * sin(Cy * M_PI / 2));
    /* road friction scales the peak */
    CHECK_REL(mf_fx0(&t, 29912, 0.15, 0.5), 0.5 * mf_fx0(&t, 29912, 0.15, 1.0), 0.05);
}

/* The friction ellipse written as MSC's PAC2002 documentation prints it (independently of
 * mf.c's form): shifted slips kc = kappa + SHx + SVx/Kx, ac = sin(alpha + SHy + SVy/Ky), tan(beta) =
 * |ac| / |kc|, mu_x = 1 / sqrt(1/mu_xa^2 + tan^2 beta / mu_ym^2), mu_y = tan beta / sqrt(1/mu_xm^2 +
 * tan^2 beta / mu_ya^2), Fx = Fx0 mu_x / mu_xa, Fy = Fy0 mu_y / mu_ya. The measured file at FNOMIN
 * (dfz = 0): SHx = SVx = 0, Kx = FNOMIN PKX1, Ky = PKY1 FNOMIN sin(2 atan(1/PKY2)). */
static void msc_ellipse(double k, double a, double fx0, double fy0, double *fx, double *fy) {
    const double Fz = 29912, SHy = 3.5499e-3, SVy = Fz * 3.1041e-3, Ky = -9.5432 * Fz * sin(2 * atan(1 / 2.4559));
    double kc = k, ac = sin(a + SHy + SVy / Ky), tb = fabs(ac) / fabs(kc);
    double mxa = fabs(fx0) / Fz, mya = fabs(fy0 - SVy) / Fz, mxm = 0.84003, mym = 1.1188;
    double mx = 1 / sqrt(1 / (mxa * mxa) + tb * tb / (mym * mym)), my = tb / sqrt(1 / (mxm * mxm) + tb * tb / (mya * mya));
    *fx = fx0 * mx / mxa;
    *fy = fy0 * my / mya;
}

/* Combined slip: pure slip where the other (shifted) slip is zero; both methods reduce the forces;
 * the ellipse against MSC's printed form; every force continuous across zero slip (the measured
 * file's ply-steer offset made Fy jump by 615 N between kappa = 0 and 1e-9 under the old ellipse). */
void test_mf_combined_slip(void) {
    mf_tyre m, o;
    char err[512];
    CHECK(mf_read_tir(TIR, &m, err, sizeof err) == 0);
    CHECK(mf_read_tir("models/tyres/ihsim_steer_315_80R22_5.tir", &o, err, sizeof err) == 0);
    CHECK(o.combined == MF_COMBINED_WEIGHTING);
    double Fz = 29912, fx, fy;
    /* the measured file was fitted on braking slip only (KPUMAX = 0): clamping driving slip there
     * would leave a driven wheel no force at all, so the range is mirrored (with a note), and a
     * driving slip gives a driving force about as large as the braking one of the same slip; beyond
     * the mirrored limit the slip is evaluated at the limit and flagged */
    CHECK(m.KPUMIN == -0.8 && m.KPUMAX == 0.8 && strstr(m.note, "KPUMAX") != NULL);
    CHECK(o.note[0] == '\0');
    CHECK(mf_forces(&m, Fz, 0.1, 0.0, 1.0, &fx, &fy) == 0);
    double fxb;
    CHECK(mf_forces(&m, Fz, -0.1, 0.0, 1.0, &fxb, &fy) == 0);
    CHECK_MSG(fx > 0.0 && fabs(fx + fxb) < 0.1 * fabs(fxb), "Fx(+0.1) %g vs Fx(-0.1) %g", fx, fxb);
    CHECK(mf_forces(&m, Fz, 0.9, 0.0, 1.0, &fx, &fy) == MF_OUT_KAPPA);
    CHECK(mf_forces(&m, Fz, 0.8, 0.0, 1.0, &fxb, &fy) == 0);
    CHECK(fx == fxb);
    CHECK(mf_forces(&m, Fz, -0.1, 0.25, 1.0, &fx, &fy) == MF_OUT_ALPHA); /* ALPMAX 0.19687 */
    CHECK(mf_forces(&m, 50000, -0.1, 0.05, 1.0, &fx, &fy) == MF_OUT_FZ_HIGH); /* FZMAX 42193 */
    CHECK(mf_forces(&m, 5000, -0.1, 0.05, 1.0, &fx, &fy) == MF_OUT_FZ_LOW);   /* FZMIN 8852 */
    CHECK(mf_forces(&m, Fz, -0.1, 0.05, 1.0, &fx, &fy) == 0);
    m.clamp = 0;
    /* weighting: exact pure slip at the other slip zero */
    mf_forces(&o, Fz, 0.08, 0.0, 1.0, &fx, &fy);
    CHECK_REL(fx, mf_fx0(&o, Fz, 0.08, 1.0), 1e-12);
    mf_forces(&o, Fz, 0.0, 0.06, 1.0, &fx, &fy);
    CHECK_REL(fy, mf_fy0(&o, Fz, 0.06, 1.0), 1e-12);
    /* ellipse: pure lateral force at kc = 0 (kappa = 0 here), pure longitudinal at ac = 0 */
    mf_forces(&m, Fz, 0.0, 0.06, 1.0, &fx, &fy);
    CHECK_REL(fy, mf_fy0(&m, Fz, 0.06, 1.0), 1e-12);
    CHECK_NEAR(fx, 0.0, 1e-9);
    double Ky = -9.5432 * Fz * sin(2 * atan(1 / 2.4559)), a0 = -(3.5499e-3 + Fz * 3.1041e-3 / Ky);
    mf_forces(&m, Fz, 0.08, a0, 1.0, &fx, &fy);
    CHECK_REL(fx, mf_fx0(&m, Fz, 0.08, 1.0), 1e-12);
    for (int i = 0; i < 2; i++) { /* both slips: below both pure-slip forces */
        const mf_tyre *t = i ? &o : &m;
        mf_forces(t, Fz, 0.08, 0.06, 1.0, &fx, &fy);
        CHECK(fabs(fx) < fabs(mf_fx0(t, Fz, 0.08, 1.0)));
        CHECK(fabs(fy) < fabs(mf_fy0(t, Fz, 0.06, 1.0)));
    }
    for (double k = -0.3; k <= 0.301; k += 0.1) /* the ellipse against MSC's printed form */
        for (double a = -0.15; a <= 0.151; a += 0.05) {
            if (fabs(k) < 1e-9) continue;
            double ex, ey;
            mf_forces(&m, Fz, k, a, 1.0, &fx, &fy);
            msc_ellipse(k, a, mf_fx0(&m, Fz, k, 1.0), mf_fy0(&m, Fz, a, 1.0), &ex, &ey);
            CHECK_REL(fx, ex, 1e-9);
            CHECK_REL(fy, ey, 1e-9);
        }
    /* continuity across zero longitudinal slip and zero slip angle, for both methods and loads */
    for (int i = 0; i < 2; i++)
        for (double load = 5000; load <= 60000; load += 11000)
            for (double a = -0.1; a <= 0.1001; a += 0.025) {
                const mf_tyre *t = i ? &o : &m;
                double x0, y0, x1, y1, xz, yz;
                mf_forces(t, load, -1e-9, a, 1.0, &x0, &y0);
                mf_forces(t, load, 0.0, a, 1.0, &xz, &yz);
                mf_forces(t, load, 1e-9, a, 1.0, &x1, &y1);
                CHECK_MSG(fabs(y1 - yz) < 1e-3 && fabs(y0 - yz) < 1e-3 && fabs(x1 - x0) < 1e-3,
                          "tyre %d Fz %g alpha %g: Fy %g / %g / %g, Fx %g -> %g", i, load, a, y0, yz, y1, x0, x1);
                mf_forces(t, load, a, -1e-9, 1.0, &x0, &y0);
                mf_forces(t, load, a, 1e-9, 1.0, &x1, &y1);
                CHECK_MSG(fabs(y1 - y0) < 1e-3 && fabs(x1 - x0) < 1e-3, "tyre %d Fz %g kappa %g: Fy %g -> %g, Fx %g -> %g",
                          i, load, a, y0, y1, x0, x1);
            }
    /* weighting function of the ihsim drive tyre by hand (Eq. 4.E54-4.E57, argument alpha): Fx =
     * Gxa Fx0 with Gxa = cos(RCX1 atan(Bxa alpha)) and Bxa = RBX1 cos(atan(RBX2 kappa)), RBX1 = 12,
     * RBX2 = 10 */
    mf_tyre d;
    CHECK(mf_read_tir("models/tyres/ihsim_drive_315_80R22_5.tir", &d, err, sizeof err) == 0);
    double kap = 0.05, al = 0.05, Bxa = 12.0 * cos(atan(10.0 * kap)), Gxa = cos(1.0 * atan(Bxa * al));
    mf_forces(&d, 30000, kap, al, 1.0, &fx, &fy);
    CHECK_REL(fx, Gxa * mf_fx0(&d, 30000, kap, 1.0), 1e-9);
    double Byk = 10.0 * cos(atan(8.0 * al)), Gyk = cos(1.0 * atan(Byk * kap));
    CHECK_REL(fy, Gyk * mf_fy0(&d, 30000, al, 1.0), 1e-9);
    mf_forces(&m, 0.0, 0.05, 0.04, 1.0, &fx, &fy);
    CHECK(fx == 0 && fy == 0); /* a lifted wheel carries nothing */
}

/* A malformed .tir line is reported with FILE:LINE; unknown sections and tables are skipped. */
void test_tir_errors(void) {
    const char *bad = th_tmp("bad.tir");
    CHECK(th_copy_edit(TIR, bad, "PDX1                  =    8.4003e-001", "PDX1                  =    eight") == 0);
    mf_tyre t;
    char err[512];
    CHECK(mf_read_tir(bad, &t, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "bad.tir:136: PDX1 = 'eight' is not a number") != NULL, "%s", err);
    CHECK(th_copy_edit(TIR, bad, "[VERTICAL]", "[VERTICAL]\r\nthis line is nonsense") == 0);
    CHECK(mf_read_tir(bad, &t, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "bad.tir:77: expected KEY = value") != NULL, "%s", err);
    /* the fuzzer's find: FNOMIN 80 N with PKX3 6.3 made exp(PKX3 dfz) infinite at truck loads;
     * without FZMAX the file now holds up to 10 x FNOMIN, and every force over its ranges is finite */
    CHECK_MSG(mf_read_tir("tests/fixtures/fuzz_tir_load_overflow.tir", &t, err, sizeof err) == 0, "%s", err);
    CHECK_NEAR(t.FZMAX, 10 * t.FNOMIN, 1e-9);
    static const double Fz[3] = { 1000.0, 30000.0, 90000.0 }, k[4] = { -0.9, -0.05, 0.02, 0.6 }, a[3] = { -0.3, 0.0, 0.1 };
    int finite = 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++)
            for (int l = 0; l < 3; l++) {
                double fx, fy;
                mf_forces(&t, Fz[i], k[j], a[l], 1.0, &fx, &fy);
                finite &= isfinite(fx) && isfinite(fy);
            }
    CHECK(finite);
    /* with FZMAX given at truck loads the same terms overflow: refused, naming the load */
    char txt[2048];
    FILE *f = fopen("tests/fixtures/fuzz_tir_load_overflow.tir", "rb");
    size_t n = f ? fread(txt, 1, sizeof txt - 64, f) : 0;
    if (f) fclose(f);
    n += (size_t)snprintf(txt + n, sizeof txt - n, "\nFZMAX = 60000\n");
    CHECK(mf_read_tir_text("overflow.tir", txt, n, &t, err, sizeof err) != 0);
    CHECK_MSG(strstr(err, "no finite force") != NULL, "%s", err);
}

static double last(const th_csv *c, const char *col) { return th_csv_at(c, c->nrow - 1, th_csv_col(c, col)); }

/* Mean of a column over the last 3 s: the steady state under a residual body oscillation (the
 * valves damp small motions little: their laminar range is a few pascals, so a ~0.05 deg roll
 * ring decays over tens of seconds; three seconds hold four roll periods). */
static double settled(const th_csv *c, const char *col) {
    int k = th_csv_col(c, col), tc = th_csv_col(c, "t_s");
    double tend = th_csv_at(c, c->nrow - 1, tc), sum = 0.0;
    long n = 0;
    for (long r = c->nrow - 1; r >= 0 && th_csv_at(c, r, tc) >= tend - 3.0; r--, n++) sum += th_csv_at(c, r, k);
    return sum / (double)n;
}

/* A straight run at constant speed on a flat road stays straight and level, within the solver's
 * noise: the valves' laminar range (a few Pa) is as narrow as the pressure tolerance, so at the
 * default tolerances a loosely converged Newton step meets the turbulent law's square root and
 * the lightly damped body modes carry a ring of ~1e-3 deg (1e-8 deg at rtol 1e-6, 1 Pa). Bounds:
 * 0.01 deg of roll and pitch, 1e-4 deg of yaw, 1 um of lateral drift. */
void test_straight_run(void) {
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set steer.input=none", th_tmp("straight"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("straight/trace.csv"), &c) == 0);
    double worst[4] = { 0 };
    static const char *const col[4] = { "y_m", "yaw_deg", "roll_deg", "pitch_deg" };
    for (long r = 0; r < c.nrow; r++)
        for (int k = 0; k < 4; k++) worst[k] = fmax(worst[k], fabs(th_csv_at(&c, r, th_csv_col(&c, col[k]))));
    CHECK_MSG(worst[0] < 1e-6 && worst[1] < 1e-4 && worst[2] < 0.01 && worst[3] < 0.01,
              "lateral %g m, yaw %g deg, roll %g deg, pitch %g deg", worst[0], worst[1], worst[2], worst[3]);
    CHECK_NEAR(last(&c, "u_mps"), 80 / 3.6, 1e-6); /* held by the PI speed control */
    CHECK_NEAR(last(&c, "x_m"), 80 / 3.6 * 6.0, 1e-5);
    th_csv_free(&c);
}

/* Steady state at low lateral acceleration: yaw-rate gain and understeer gradient of the linear
 * bicycle model from the tyres' cornering stiffness at the static loads (Gillespie, Eq. 6-15). */
void test_bicycle_model(void) {
    char cmd[512], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s --set steer.amplitude_deg=4 --set scenario.duration_s=10",
             th_tmp("bicycle"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("bicycle/trace.csv"), &c) == 0);
    mf_tyre tf, tr;
    char e2[256];
    CHECK(mf_read_tir("models/tyres/ihsim_steer_315_80R22_5.tir", &tf, e2, sizeof e2) == 0);
    CHECK(mf_read_tir("models/tyres/ihsim_drive_315_80R22_5.tir", &tr, e2, sizeof e2) == 0);
    double Wf = 2 * th_csv_at(&c, 0, th_csv_col(&c, "fz_fl_N")), Wr = 2 * th_csv_at(&c, 0, th_csv_col(&c, "fz_rl_N"));
    double Cf = 2 * mf_cornering_stiffness(&tf, Wf / 2), Cr = 4 * mf_cornering_stiffness(&tr, Wr / 4); /* rear duals */
    double L = 5.0, K = Wf / G / Cf - Wr / G / Cr; /* understeer gradient, rad per m/s^2 */
    double u = last(&c, "u_mps"), r = last(&c, "yaw_rate_dps") * D2R, ay = last(&c, "ay_mps2");
    double delta = last(&c, "delta_sw_deg") * D2R / 20.0;
    CHECK(ay < 0.05 * G);
    CHECK_REL(r / delta, u / (L + K * u * u), 0.05);
    CHECK_REL((delta - L * r / u) / ay, K, 0.05);
    CHECK(K > 0); /* the default truck understeers */
    th_csv_free(&c);
}

/* Quasi-static body equilibrium on rigid tyres: z, roll and pitch such that the struts (with the
 * suspension's own static forces) balance the roll and pitch moments m (h - hc) a + m g (h - hc) angle. */
typedef struct body_eq { pm_model m; double ms[2], hcg, hrc[2], hpc, ay, ax; double x[3]; } body_eq;

static void eq_resid(body_eq *b, const double q[3], double r[3]) {
    double defl[IH_MAX_STATION], F[IH_MAX_STATION], ys[4] = { 0.9, -0.9, 0.9, -0.9 }, xs[4] = { 3.265, 3.265, -1.735, -1.735 };
    for (int c = 0; c < 4; c++) defl[c] = -(q[0] + ys[c] * q[1] - xs[c] * q[2]);
    pm_forces(&b->m, defl, F);
    double ms = b->ms[0] + b->ms[1], hra = (b->hrc[0] * b->ms[0] + b->hrc[1] * b->ms[1]) / ms;
    double Mx = (b->ms[0] * (b->hcg - b->hrc[0]) + b->ms[1] * (b->hcg - b->hrc[1])) * b->ay + ms * G * (b->hcg - hra) * q[1];
    double My = -ms * b->ax * (b->hcg - b->hpc) + ms * G * (b->hcg - b->hpc) * q[2];
    double W = ms * G, sx = 0, sy = 0, sf = 0;
    for (int c = 0; c < 4; c++) { sf += F[c]; sy += F[c] * ys[c]; sx -= F[c] * xs[c]; }
    r[0] = (sf - W) / W;
    r[1] = (sy + Mx) / W;
    r[2] = (sx + My) / W;
}

static void body_solve(body_eq *b) {
    double q[3] = { 0, 0, 0 }, r[3], rp[3], J[3][4];
    for (int it = 0; it < 40; it++) {
        eq_resid(b, q, r);
        for (int j = 0; j < 3; j++) {
            double s = q[j];
            q[j] = s + 1e-7;
            eq_resid(b, q, rp);
            q[j] = s;
            for (int i = 0; i < 3; i++) J[i][j] = (rp[i] - r[i]) / 1e-7;
        }
        for (int i = 0; i < 3; i++) J[i][3] = -r[i];
        for (int c = 0; c < 3; c++)
            for (int a = c + 1; a < 3; a++) {
                double f = J[a][c] / J[c][c];
                for (int k = c; k < 4; k++) J[a][k] -= f * J[c][k];
            }
        double dq[3];
        for (int a = 2; a >= 0; a--) {
            double s = J[a][3];
            for (int k = a + 1; k < 3; k++) s -= J[a][k] * dq[k];
            dq[a] = s / J[a][a];
        }
        for (int i = 0; i < 3; i++) q[i] += dq[i];
    }
    memcpy(b->x, q, sizeof q);
}

static int body_init(body_eq *b, const char *susp) {
    memset(b, 0, sizeof *b);
    def_suspension s;
    def_vehicle v;
    char path[256];
    snprintf(path, sizeof path, "models/suspensions/%s.ini", susp);
    if (ih_suspension_load_src(path, NULL, NULL, 0, &s) != IH_OK || ih_vehicle_load_src("models/vehicles/truck_2axle.ini", NULL, NULL, 0, &v) != IH_OK)
        return -1;
    b->ms[0] = v.mass_kg * v.lr_m / 5.0;
    b->ms[1] = v.mass_kg * v.lf_m / 5.0;
    b->hcg = v.cg_height_m;
    b->hrc[0] = v.axle[0].roll_centre_m;
    b->hrc[1] = v.axle[1].roll_centre_m;
    b->hpc = v.pitch_centre_m;
    return pm_model_init(&b->m, &s, &v);
}

/* the static formulas assume rigid tyres and, with the paper, incompressible oil (mineral oil's
 * 2 GPa, the model's stiffest admitted 3 GPa less a margin, makes the oil's compression ~1 % of the
 * gas's under a pitch); a 1e9 N/m tyre turns a 1e-6 m position error into a kN, so the positions get
 * a tolerance to match */
#define RIGID "--set axle.front.tyre_k_N_per_m=1e9 --set axle.rear.tyre_k_N_per_m=1e9 --set fluid.beta_Pa=2e9 " \
              "--set solver.atol_pos_m=1e-9 --set solver.rtol=1e-6 --set solver.atol_vel_mps=1e-7"

/* Run SCENARIO_AND_SETS on rigid tyres with suspension susp into test folder "TAG_susp", read its
 * trace into c and the static-formula model of susp into b; -1 (with the check failed) if any step fails. */
static int rigid_run(const char *tag, const char *scenario_and_sets, const char *susp, th_csv *c, body_eq *b) {
    char cmd[1024], err[2048], dir[64], path[1100];
    snprintf(dir, sizeof dir, "%s_%s", tag, susp);
    snprintf(cmd, sizeof cmd, "run %s -o %s --set scenario.suspension=../models/suspensions/%s.ini " RIGID,
             scenario_and_sets, th_tmp(dir), susp);
    int rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp(dir));
    if (rc != 0 || th_csv_read(path, c) != 0) { CHECK(!"trace readable"); return -1; }
    if (body_init(b, susp) != 0) { CHECK(!"static model"); th_csv_free(c); return -1; }
    return 0;
}

/* Steady turn near 0.3 g on rigid tyres: roll angle and lateral load transfer per axle against the
 * static formulas; C1's smaller roll angle than U1's in the ratio the static formulas give. */
void test_steady_roll_and_load_transfer(void) {
    const char *names[2] = { "U1", "C1" };
    double roll[2] = { NAN, NAN }, pred[2] = { NAN, NAN }; /* a failed run leaves NaN: the checks below fail */
    for (int i = 0; i < 2; i++) {
        th_csv c;
        static body_eq b;
        if (rigid_run("turn", "scenarios/step_steer.ini --set steer.amplitude_deg=40 --set scenario.duration_s=15",
                      names[i], &c, &b) != 0)
            continue;
        b.ay = settled(&c, "ay_mps2");
        CHECK(b.ay > 0.25 * G && b.ay < 0.4 * G);
        body_solve(&b);
        roll[i] = settled(&c, "roll_deg");
        pred[i] = b.x[1] / D2R;
        /* a left turn (ay > 0): the body rolls right side down (ISO: positive), load moves right */
        CHECK(roll[i] > 0 && settled(&c, "ltr") > 0 && settled(&c, "fz_fr_N") > settled(&c, "fz_fl_N"));
        CHECK(settled(&c, "defl_fr_m") > settled(&c, "defl_fl_m"));
        CHECK_REL(roll[i], pred[i], 0.05);
        /* load transfer per axle: (Fz_r - Fz_l) t / 2 = strut moment + roll-centre couple + wheel inertia */
        double ys[4] = { 0.9, -0.9, 0.9, -0.9 }, xs[4] = { 3.265, 3.265, -1.735, -1.735 }, defl[IH_MAX_STATION], F[IH_MAX_STATION];
        for (int k = 0; k < 4; k++) defl[k] = -(b.x[0] + ys[k] * b.x[1] - xs[k] * b.x[2]);
        pm_forces(&b.m, defl, F);
        static const char *const fz[4] = { "fz_fl_N", "fz_fr_N", "fz_rl_N", "fz_rr_N" };
        double t[2] = { 2.05, 1.85 }, mu[2] = { 500, 800 }, R0 = 0.538;
        for (int a = 0; a < 2; a++) {
            double moment = (F[2 * a + 1] - F[2 * a]) * 0.9 + b.ms[a] * b.ay * b.hrc[a] + 2 * mu[a] * b.ay * R0;
            double llt = settled(&c, fz[2 * a + 1]) - settled(&c, fz[2 * a]);
            CHECK_REL(llt, 2 * moment / t[a], 0.05);
        }
        th_csv_free(&c);
    }
    CHECK(roll[1] < 0.8 * roll[0]); /* C1's higher roll stiffness: less roll */
    CHECK_REL(roll[1] / roll[0], pred[1] / pred[0], 0.05);
}

/* Steady braking at 0.3 g on rigid tyres: pitch angle and longitudinal load transfer against the
 * static formulas; C1 pitches less than U1 in the ratio they give. */
void test_braking_pitch_and_transfer(void) {
    const char *names[2] = { "U1", "C1" };
    double pitch[2] = { NAN, NAN }, pred[2] = { NAN, NAN };
    for (int i = 0; i < 2; i++) {
        th_csv c;
        static body_eq b;
        if (rigid_run("brake", "scenarios/braking.ini --set brake.decel_mps2=2.942 --set scenario.duration_s=6", names[i],
                      &c, &b) != 0)
            continue;
        b.ax = settled(&c, "ax_mps2");
        CHECK_REL(-b.ax, 2.942, 0.02); /* below the friction limit the demand is met */
        body_solve(&b);
        pitch[i] = settled(&c, "pitch_deg");
        pred[i] = b.x[2] / D2R;
        CHECK_REL(pitch[i], pred[i], 0.05);
        CHECK(pitch[i] > 0); /* nose down */
        CHECK(settled(&c, "defl_fl_m") > 0 && settled(&c, "defl_rl_m") < 0); /* front struts compress, rear extend */
        /* whole-vehicle longitudinal load transfer: dFz_front = -(m_s h + sum m_u R) ax / L */
        double dfront = settled(&c, "fz_fl_N") + settled(&c, "fz_fr_N") - th_csv_at(&c, 0, th_csv_col(&c, "fz_fl_N")) -
                        th_csv_at(&c, 0, th_csv_col(&c, "fz_fr_N"));
        CHECK_REL(dfront, -(13000 * 1.6 + 2 * (500 + 800) * 0.538) * b.ax / 5.0, 0.05);
        th_csv_free(&c);
    }
    CHECK(pitch[1] < 0.8 * pitch[0]);
    CHECK_REL(pitch[1] / pitch[0], pred[1] / pred[0], 0.05);
}

/* Braking: at 0.5 g the vehicle decelerates at the demand; above the friction limit the stopping
 * distance is not shorter than v^2 / (2 mu g) with the tyres' highest peak friction. */
void test_braking_limits(void) {
    char cmd[1024], err[2048];
    snprintf(cmd, sizeof cmd, "run scenarios/braking.ini -o %s", th_tmp("brake_05g"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_REL(th_json_number(th_tmp("brake_05g/summary.json"), "mean_decel_mps2"), 0.5 * G, 0.01);
    snprintf(cmd, sizeof cmd, "run scenarios/braking.ini -o %s --set road.friction=0.5 --set brake.decel_mps2=9.80665",
             th_tmp("brake_slip"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    double v = 80 / 3.6, mu = 0.5 * (0.90 + 0.08); /* drive tyre PDX1 - PDX2 at zero load: the highest peak */
    double dist = th_json_number(th_tmp("brake_slip/summary.json"), "stopping_distance_m");
    CHECK(dist >= v * v / (2 * mu * G));
    CHECK(th_json_number(th_tmp("brake_slip/summary.json"), "mean_decel_mps2") <= mu * G);
}

/* Fishhook below the critical speed: peak roll and LTR converge as the tolerances tighten. */
void test_fishhook_convergence(void) {
    double roll[2], ltr[2];
    const char *tol[2] = { "--set solver.rtol=1e-5 --set solver.atol_p_Pa=10", "--set solver.rtol=1e-7 --set solver.atol_p_Pa=0.1" };
    for (int i = 0; i < 2; i++) {
        char cmd[1024], err[2048], dir[64], path[1100];
        snprintf(dir, sizeof dir, "fish_%d", i);
        snprintf(cmd, sizeof cmd, "run scenarios/fishhook.ini -o %s --set scenario.speed_kmh=40 --set steer.amplitude_deg=260 %s",
                 th_tmp(dir), tol[i]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(path, sizeof path, "%s/summary.json", th_tmp(dir));
        roll[i] = th_json_number(path, "roll_max_deg");
        ltr[i] = th_json_number(path, "ltr_max");
    }
    CHECK(roll[1] > 1.0 && ltr[1] > 0.5);
    CHECK_REL(roll[0], roll[1], 0.01);
    CHECK_REL(ltr[0], ltr[1], 0.01);
}

/* The SIS finds the 0.3 g angle; the fishhook uses 6.5 times it; the sweep brackets lift. */
void test_sis_fishhook_sweep(void) {
    char cmd[1024], err[4096];
    snprintf(cmd, sizeof cmd, "run scenarios/fishhook.ini -o %s --set scenario.speed_kmh=35", th_tmp("fish_auto"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    double a03 = th_json_number(th_tmp("fish_auto/summary.json"), "fishhook_sis_delta_sw_0p3g_deg");
    CHECK(a03 > 10 && a03 < 200);
    CHECK_REL(th_json_number(th_tmp("fish_auto/summary.json"), "fishhook_amplitude_deg"), 6.5 * a03, 1e-6);
    snprintf(cmd, sizeof cmd, "sweep scenarios/fishhook.ini --speed 30:60:10 --resolution 2 -o %s", th_tmp("sweep"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("sweep/sweep.csv"), &c) == 0);
    int lift = th_csv_col(&c, "two_wheel_lift"), any = 0, none = 0;
    for (long r = 0; r < c.nrow; r++) {
        any |= th_csv_at(&c, r, lift) == 1;
        none |= th_csv_at(&c, r, lift) == 0;
    }
    CHECK(any && none);
    th_csv_free(&c);
}

/* The fishhook restarts CVODE at its countersteer, which zeroes CVODE's counters: the summary's
 * step count must still be the whole run's. A run cut 0.2 s after the countersteer has taken at
 * least the steps of the run cut just before it (one that counted only the last segment has not). */
void test_counters_span_restarts(void) {
    const char *base = "run scenarios/fishhook.ini --set scenario.speed_kmh=40 --set steer.amplitude_deg=343";
    char cmd[512], err[2048], path[600];
    snprintf(cmd, sizeof cmd, "%s -o %s", base, th_tmp("restart_full"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/trace.csv", th_tmp("restart_full"));
    th_csv c;
    if (th_csv_read(path, &c) != 0) { CHECK(!"trace readable"); return; }
    int col = th_csv_col(&c, "delta_sw_deg"), ct = th_csv_col(&c, "t_s");
    double peak = 0.0, t_sw = -1.0;
    for (long r = 0; r < c.nrow && col >= 0 && ct >= 0; r++) {
        double d = th_csv_at(&c, r, col);
        if (d > peak) peak = d;
        else if (peak > 300.0 && d < peak - 1e-6) { t_sw = th_csv_at(&c, r - 1, ct); break; } /* the hold ends */
    }
    th_csv_free(&c);
    CHECK_MSG(t_sw > 1.0, "countersteer time %g", t_sw);
    if (t_sw <= 1.0) return;
    double steps[2];
    const double dt[2] = { -0.02, 0.2 };
    for (int k = 0; k < 2; k++) {
        char dir[32];
        snprintf(dir, sizeof dir, "restart_cut%d", k);
        snprintf(cmd, sizeof cmd, "%s --set scenario.duration_s=%.4f -o %s", base, t_sw + dt[k], th_tmp(dir));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(path, sizeof path, "%s/summary.json", th_tmp(dir));
        steps[k] = th_json_number(path, "steps");
    }
    CHECK_MSG(steps[1] > steps[0], "steps %g before the countersteer, %g 0.2 s after it", steps[0], steps[1]);
}

/* 1 if the summary at path holds the text s. */
static int summary_has(const char *path, const char *s) {
    static char buf[1 << 16];
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    return strstr(buf, s) != NULL;
}

/* Time (s) where column `col` of a trace first reaches level (|value| rising through it), by linear
 * interpolation between the rows around the crossing, and column `other` there; NAN if never. */
static double first_crossing(const th_csv *c, const char *col, double level, const char *other, double *at) {
    int j = th_csv_col(c, col), k = other ? th_csv_col(c, other) : -1, it = th_csv_col(c, "t_s");
    for (long r = 1; r < c->nrow; r++) {
        double a = fabs(th_csv_at(c, r - 1, j)), b = fabs(th_csv_at(c, r, j));
        if (a < level && b >= level) {
            double w = (level - a) / (b - a), t0 = th_csv_at(c, r - 1, it), t1 = th_csv_at(c, r, it);
            if (at && k >= 0) *at = th_csv_at(c, r - 1, k) + w * (th_csv_at(c, r, k) - th_csv_at(c, r - 1, k));
            return t0 + w * (t1 - t0);
        }
    }
    return NAN;
}

/* Rollover, the SIS's 0.3 g and the braking stop are root functions: with output.step_s = 10 (one
 * row at t = 0 and one at the event) each is found where a 1 ms trace puts it, and the runs end
 * there (before, a rolled-over fishhook U1 ran away until the wall-clock limit and the SIS angle
 * and the stopping distance came from whichever row came next). */
void test_events_off_grid(void) {
    char cmd[1024], err[4096];
    static const char *const run[3] = {
        "scenarios/fishhook.ini --set scenario.suspension=../models/suspensions/U1.ini --set steer.amplitude_deg=340",
        "scenarios/sis.ini", "scenarios/braking.ini" };
    th_csv fine[3];
    for (int i = 0; i < 3; i++) {
        snprintf(cmd, sizeof cmd, "run %s -o %s --set output.step_s=0.001", run[i], th_tmp("ev_fine"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        CHECK(th_csv_read(th_tmp("ev_fine/trace.csv"), &fine[i]) == 0);
        snprintf(cmd, sizeof cmd, "run %s -o %s --set output.step_s=10 --set solver.max_wall_s=60", run[i], th_tmp("ev_coarse"));
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        const char *sum = th_tmp("ev_coarse/summary.json");
        if (i == 0) { /* rollover at |roll| = 20 deg (U1 trims level: the trace's roll is the absolute one) */
            double t = first_crossing(&fine[0], "roll_deg", 20.0, NULL, NULL);
            CHECK(summary_has(sum, "\"end_reason\": \"rollover\""));
            CHECK_NEAR(th_json_number(sum, "rollover_time_s"), t, 2e-5);
            CHECK_NEAR(th_json_number(sum, "sim_s"), t, 2e-5);
        } else if (i == 1) { /* the handwheel angle where |ay| reaches 0.3 g */
            double dsw = NAN;
            first_crossing(&fine[1], "ay_mps2", 0.3 * G, "delta_sw_deg", &dsw);
            CHECK_REL(th_json_number(sum, "delta_sw_0p3g_deg"), fabs(dsw), 1e-4);
        } else { /* straight braking: stopped below 0.3 m/s, the distance from brake application at 1 s */
            th_csv *c = &fine[2];
            int iu = th_csv_col(c, "u_mps"), ix = th_csv_col(c, "x_m");
            double x0 = th_csv_at(c, 1000, ix), xs = NAN; /* row 1000: t = 1 s */
            for (long r = 1; r < c->nrow && isnan(xs); r++) {
                double u0 = th_csv_at(c, r - 1, iu), u1 = th_csv_at(c, r, iu);
                if (u0 > 0.3 && u1 <= 0.3)
                    xs = th_csv_at(c, r - 1, ix) + (0.3 - u0) / (u1 - u0) * (th_csv_at(c, r, ix) - th_csv_at(c, r - 1, ix));
            }
            CHECK(summary_has(sum, "\"end_reason\": \"stopped\""));
            CHECK_NEAR(th_json_number(sum, "stopping_distance_m"), xs - x0, 1e-3);
            CHECK_REL(th_json_number(sum, "mean_decel_mps2"), 0.5 * G, 0.01);
        }
        th_csv_free(&fine[i]);
    }
}

/* A .tir read again is taken from the reader's cache only when its path and bytes are the same:
 * an edited file (same path, same length) gives the edited coefficient. */
void test_tir_cache_follows_edits(void) {
    char err[512];
    const char *p = th_tmp("cache.tir");
    CHECK(th_copy_edit(TIR, p, NULL, NULL) == 0);
    mf_tyre a, b, c;
    CHECK_MSG(mf_read_tir(p, &a, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(mf_read_tir(p, &b, err, sizeof err) == 0, "%s", err);
    CHECK(a.PDX1 == b.PDX1 && !strcmp(a.path, b.path));
    CHECK(th_copy_edit(TIR, p, "PDX1                  =    8.4003e-001", "PDX1                  =    7.4003e-001") == 0);
    CHECK_MSG(mf_read_tir(p, &c, err, sizeof err) == 0, "%s", err);
    CHECK_NEAR(c.PDX1, 0.74003, 1e-12);
    CHECK_NEAR(a.PDX1, 0.84003, 1e-12);
}
