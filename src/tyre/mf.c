/* Magic Formula 5.2 forces (Pacejka, Tyre and Vehicle Dynamics, 2nd ed., sections 4.3.2 and 4.3.3;
 * the PAC2002 coefficient names; MSC Adams PAC2002 documentation for the argument alpha and the
 * friction ellipse), camber zero, no turn slip.
 * Invariants: forces are finite for any finite slip and Fz >= 0 (zero at Fz = 0) and continuous
 * in kappa, alpha and Fz everywhere, across zero slip and across the clamping of the inputs at the
 * file's validity ranges (a kink there, never a jump); mu scales both peak friction factors as LMUX
 * and LMUY do; combined slip reduces to pure slip when the other slip is zero, for both the
 * weighting functions and the friction ellipse. */
#include <math.h>

#include "tyre/mf.h"

#define EPS 1e-9

/* cos(atan x) = 1 / sqrt(1 + x^2) and sin(2 atan x) = 2 x / (1 + x^2): the MF's transcendental
 * compositions in closed form (exact identities; fewer libm calls per wheel). */
static double cos_atan(double x) { return 1.0 / sqrt(1.0 + x * x); }
static double sin_2atan(double x) { return 2.0 * x / (1.0 + x * x); }

static double sgn(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }
static double upto1(double e) { return e > 1.0 ? 1.0 : e; } /* the curvature factors E <= 1 (4.E14, 4.E24, ...) */

/* The Magic Formula y = D sin(C atan(B x - E (B x - atan(B x)))) */
static double magic(double B, double C, double D, double E, double x) {
    double bx = B * x;
    return D * sin(C * atan(bx - E * (bx - atan(bx))));
}

static double dfz_of(const mf_tyre *t, double Fz) {
    double fz0 = t->FNOMIN * t->LFZO;
    return (Fz - fz0) / fz0;
}

/* Parameters of the pure longitudinal curve at load Fz, Eq. 4.E9-4.E18. */
typedef struct { double SH, SV, C, D, K, mu; double dfz; } mf_x;
static mf_x long_params(const mf_tyre *t, double Fz, double mu) {
    mf_x p;
    p.dfz = dfz_of(t, Fz);
    p.SH = (t->PHX1 + t->PHX2 * p.dfz) * t->LHX;
    p.C = t->PCX1 * t->LCX;
    p.mu = (t->PDX1 + t->PDX2 * p.dfz) * t->LMUX * mu;
    p.D = p.mu * Fz;
    p.K = Fz * (t->PKX1 + t->PKX2 * p.dfz) * (t->PKX3 != 0.0 ? exp(t->PKX3 * p.dfz) : 1.0) * t->LKX; /* exp(0) = 1 */
    p.SV = Fz * (t->PVX1 + t->PVX2 * p.dfz) * t->LVX * t->LMUX * mu;
    return p;
}

/* Parameters of the pure lateral curve at load Fz, Eq. 4.E19-4.E30 with camber zero. */
static mf_x lat_params(const mf_tyre *t, double Fz, double mu) {
    mf_x p;
    double fz0 = t->FNOMIN * t->LFZO;
    p.dfz = dfz_of(t, Fz);
    p.SH = (t->PHY1 + t->PHY2 * p.dfz) * t->LHY;
    p.C = t->PCY1 * t->LCY;
    p.mu = (t->PDY1 + t->PDY2 * p.dfz) * t->LMUY * mu;
    p.D = p.mu * Fz;
    p.K = t->PKY1 * fz0 * sin_2atan(Fz / (t->PKY2 * fz0)) * t->LKY;
    p.SV = Fz * (t->PVY1 + t->PVY2 * p.dfz) * t->LVY * t->LMUY * mu;
    return p;
}

/* Pure longitudinal slip, Eq. 4.E9-4.E18 */
double mf_fx0(const mf_tyre *t, double Fz, double kappa, double mu) {
    if (Fz <= 0) return 0.0;
    mf_x p = long_params(t, Fz, mu);
    double kx = kappa + p.SH;
    double Ex = upto1((t->PEX1 + t->PEX2 * p.dfz + t->PEX3 * p.dfz * p.dfz) * (1.0 - t->PEX4 * sgn(kx)) * t->LEX);
    double Bx = p.K / (p.C * p.D + (p.D >= 0 ? EPS : -EPS));
    return magic(Bx, p.C, p.D, Ex, kx) + p.SV;
}

/* Pure lateral slip, Eq. 4.E19-4.E30 with camber zero. The argument is alpha_y = alpha + S_Hy
 * (MSC PAC2002 Eq. 31; TNO MF-Tyre), not the book's tan(alpha). */
double mf_fy0(const mf_tyre *t, double Fz, double alpha, double mu) {
    if (Fz <= 0) return 0.0;
    mf_x p = lat_params(t, Fz, mu);
    double ay = alpha + p.SH;
    double Ey = upto1((t->PEY1 + t->PEY2 * p.dfz) * (1.0 - t->PEY3 * sgn(ay)) * t->LEY);
    double By = p.K / (p.C * p.D + (p.D >= 0 ? EPS : -EPS));
    return magic(By, p.C, p.D, Ey, ay) + p.SV;
}

/* The weighting function's shape cos(C atan(B x - E (B x - atan(B x)))), Eq. 4.E55 / 4.E63; 1 at
 * x = 0 (atan 0 = 0, cos 0 = 1: exactly, so a zero shift S_H skips its libm calls). */
static double g_shape(double B, double C, double E, double x) {
    if (x == 0.0) return 1.0;
    double bx = B * x;
    return cos(C * atan(bx - E * (bx - atan(bx))));
}

/* Combined slip weighting functions, Eq. 4.E50-4.E67 (argument alpha, as in PAC2002). */
static void weighted(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    double dfz = dfz_of(t, Fz);
    double Bxa = t->RBX1 * cos_atan(t->RBX2 * kappa) * t->LXAL, Cxa = t->RCX1, Exa = upto1(t->REX1 + t->REX2 * dfz);
    double SHxa = t->RHX1, as = alpha + SHxa;
    double Gxa = g_shape(Bxa, Cxa, Exa, as) / g_shape(Bxa, Cxa, Exa, SHxa);
    *Fx = Gxa * mf_fx0(t, Fz, kappa, mu);
    double Byk = t->RBY1 * cos_atan(t->RBY2 * (alpha - t->RBY3)) * t->LYKA, Cyk = t->RCY1;
    double Eyk = upto1(t->REY1 + t->REY2 * dfz), SHyk = t->RHY1 + t->RHY2 * dfz, ks = kappa + SHyk;
    double Gyk = g_shape(Byk, Cyk, Eyk, ks) / g_shape(Byk, Cyk, Eyk, SHyk);
    double muy = (t->PDY1 + t->PDY2 * dfz) * t->LMUY * mu;
    double DVyk = muy * Fz * (t->RVY1 + t->RVY2 * dfz) * cos_atan(t->RVY4 * alpha);
    /* Eq. 4.E66-4.E67; DVyk = 0 (no RVY1, RVY2) makes SVyk 0 whatever the sine */
    double SVyk = DVyk != 0.0 ? DVyk * sin(t->RVY5 * atan(t->RVY6 * kappa)) * t->LVYKA : 0.0;
    *Fy = Gyk * mf_fy0(t, Fz, alpha, mu) + SVyk;
}

/* Friction ellipse (MSC Adams PAC2002 documentation, "combined slip: friction ellipse"; the same
 * algorithm in Project Chrono's ChPac02Tire): the pure forces at their own slips are scaled by
 * r_x, r_y <= 1 built from the slips shifted to the pure curves' zero-force points,
 *   kc = kappa + S_Hx + S_Vx / K_x,   ac = sin(alpha + S_Hy + S_Vy / K_y),
 * and from the actual (|F0 - S_V| / Fz) and peak (|D| / Fz) friction of each direction:
 *   r_x = |kc| mu_y,max / sqrt(kc^2 mu_y,max^2 + mu_x,act^2 ac^2)
 *   r_y = |ac| mu_x,max / sqrt(kc^2 mu_y,act^2 + ac^2 mu_x,max^2)
 * (MSC's mu_x = 1/sqrt(1/mu_x,act^2 + tan^2 beta / mu_y,max^2), F_x = F_x0 mu_x / mu_x,act, with
 * tan beta = |ac| / |kc|, written without its 0/0). r_x = 1 where ac = 0 and r_y = 1 where kc = 0,
 * so the pure curves, their ply-steer and conicity offsets included, are met continuously; at the
 * origin kc = ac = 0 both pure forces vanish to first order. */
static void ellipse(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    mf_x px = long_params(t, Fz, mu), py = lat_params(t, Fz, mu);
    double fx0 = mf_fx0(t, Fz, kappa, mu), fy0 = mf_fy0(t, Fz, alpha, mu);
    double kc = kappa + px.SH + (fabs(px.K) > EPS ? px.SV / px.K : 0.0);
    double ac = sin(alpha + py.SH + (fabs(py.K) > EPS ? py.SV / py.K : 0.0));
    double mxa = fabs(fx0 - px.SV) / Fz, mya = fabs(fy0 - py.SV) / Fz, mxm = fabs(px.D) / Fz, mym = fabs(py.D) / Fz;
    double dx = sqrt(kc * kc * mym * mym + mxa * mxa * ac * ac), dy = sqrt(kc * kc * mya * mya + ac * ac * mxm * mxm);
    double rx = dx > 0.0 ? fabs(kc) * mym / dx : 1.0, ry = dy > 0.0 ? fabs(ac) * mxm / dy : 1.0;
    *Fx = rx * fx0;
    *Fy = ry * fy0;
}

/* Validity ranges, as MF tools treat them (TNO MF-Tyre, MFeval with limits): kappa and alpha are
 * evaluated at the nearest limit, Fz above FZMAX at FZMAX; a load below FZMIN (but above 0) is
 * evaluated as it is and only flagged (MFeval uses FZMIN for the moments only). */
static double limit(double x, double lo, double hi, int flag, int *out) {
    const double tol = 1e-9; /* rounding-level excursions (kappa 1e-15 past a limit at 0) are not reported */
    if (x < lo) { if (x < lo - tol * (1.0 + fabs(lo))) *out |= flag; return lo; }
    if (x > hi) { if (x > hi + tol * (1.0 + fabs(hi))) *out |= flag; return hi; }
    return x;
}

int mf_forces(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    if (Fz <= 0) { *Fx = *Fy = 0.0; return 0; }
    int out = 0;
    double k = limit(kappa, t->KPUMIN, t->KPUMAX, MF_OUT_KAPPA, &out);
    double a = limit(alpha, t->ALPMIN, t->ALPMAX, MF_OUT_ALPHA, &out);
    double fz = limit(Fz, -HUGE_VAL, t->FZMAX, MF_OUT_FZ_HIGH, &out);
    if (Fz < t->FZMIN) out |= MF_OUT_FZ_LOW;
    if (!t->clamp) { k = kappa; a = alpha; fz = Fz; }
    if (t->combined == MF_COMBINED_ELLIPSE) ellipse(t, fz, k, a, mu, Fx, Fy);
    else weighted(t, fz, k, a, mu, Fx, Fy);
    return out;
}

double mf_cornering_stiffness(const mf_tyre *t, double Fz) {
    const double h = 1e-6;
    return -(mf_fy0(t, Fz, h, 1.0) - mf_fy0(t, Fz, -h, 1.0)) / (2 * h);
}

double mf_slip_stiffness(const mf_tyre *t, double Fz) {
    const double h = 1e-7;
    return (mf_fx0(t, Fz, h, 1.0) - mf_fx0(t, Fz, -h, 1.0)) / (2 * h);
}
