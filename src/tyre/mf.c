/* Magic Formula 5.2 forces (Pacejka, Tyre and Vehicle Dynamics, 2nd ed., sections 4.3.2 and 4.3.3;
 * the PAC2002 coefficient names), camber zero, no turn slip.
 * Invariants: forces are finite for any finite slip and Fz >= 0 (zero at Fz = 0); mu scales both
 * peak friction factors as LMUX and LMUY do; combined slip reduces to pure slip when the other slip
 * is zero, for both the weighting functions and the friction ellipse. */
#include <math.h>

#include "tyre/mf.h"

#define EPS 1e-9

/* cos(atan x) = 1 / sqrt(1 + x^2) and sin(2 atan x) = 2 x / (1 + x^2): the MF's transcendental
 * compositions in closed form (exact identities; fewer libm calls per wheel). */
static double cos_atan(double x) { return 1.0 / sqrt(1.0 + x * x); }
static double sin_2atan(double x) { return 2.0 * x / (1.0 + x * x); }

static double sgn(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

/* The Magic Formula y = D sin(C atan(B x - E (B x - atan(B x)))) */
static double magic(double B, double C, double D, double E, double x) {
    double bx = B * x;
    return D * sin(C * atan(bx - E * (bx - atan(bx))));
}

static double dfz_of(const mf_tyre *t, double Fz) {
    double fz0 = t->FNOMIN * t->LFZO;
    return (Fz - fz0) / fz0;
}

/* Pure longitudinal slip, Eq. 4.E9-4.E18 */
double mf_fx0(const mf_tyre *t, double Fz, double kappa, double mu) {
    if (Fz <= 0) return 0.0;
    double dfz = dfz_of(t, Fz);
    double SHx = (t->PHX1 + t->PHX2 * dfz) * t->LHX;
    double kx = kappa + SHx;
    double Cx = t->PCX1 * t->LCX;
    double mux = (t->PDX1 + t->PDX2 * dfz) * t->LMUX * mu;
    double Dx = mux * Fz;
    double Ex = (t->PEX1 + t->PEX2 * dfz + t->PEX3 * dfz * dfz) * (1.0 - t->PEX4 * sgn(kx)) * t->LEX;
    if (Ex > 1.0) Ex = 1.0; /* Eq. 4.E14 requires Ex <= 1 */
    double Kx = Fz * (t->PKX1 + t->PKX2 * dfz) * exp(t->PKX3 * dfz) * t->LKX;
    double Bx = Kx / (Cx * Dx + (Dx >= 0 ? EPS : -EPS));
    double SVx = Fz * (t->PVX1 + t->PVX2 * dfz) * t->LVX * t->LMUX * mu;
    return magic(Bx, Cx, Dx, Ex, kx) + SVx;
}

/* Pure lateral slip, Eq. 4.E19-4.E30 with camber zero */
double mf_fy0(const mf_tyre *t, double Fz, double alpha, double mu) {
    if (Fz <= 0) return 0.0;
    double fz0 = t->FNOMIN * t->LFZO, dfz = dfz_of(t, Fz);
    double SHy = (t->PHY1 + t->PHY2 * dfz) * t->LHY;
    double ay = tan(alpha) + SHy; /* MF 5.2 takes alpha* = tan(alpha) (Eq. 4.E3) */
    double Cy = t->PCY1 * t->LCY;
    double muy = (t->PDY1 + t->PDY2 * dfz) * t->LMUY * mu;
    double Dy = muy * Fz;
    double Ey = (t->PEY1 + t->PEY2 * dfz) * (1.0 - t->PEY3 * sgn(ay)) * t->LEY;
    if (Ey > 1.0) Ey = 1.0;
    double Ky = t->PKY1 * fz0 * sin_2atan(Fz / (t->PKY2 * fz0)) * t->LKY;
    double By = Ky / (Cy * Dy + (Dy >= 0 ? EPS : -EPS));
    double SVy = Fz * (t->PVY1 + t->PVY2 * dfz) * t->LVY * t->LMUY * mu;
    return magic(By, Cy, Dy, Ey, ay) + SVy;
}

/* Combined slip weighting functions, Eq. 4.E50-4.E67 */
static void weighted(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    double dfz = dfz_of(t, Fz);
    double ta = tan(alpha);
    double Bxa = t->RBX1 * cos_atan(t->RBX2 * kappa) * t->LXAL, Cxa = t->RCX1, Exa = t->REX1 + t->REX2 * dfz;
    double SHxa = t->RHX1, as = ta + SHxa;
    double Gxa = cos(Cxa * atan(Bxa * as - Exa * (Bxa * as - atan(Bxa * as)))) /
                 cos(Cxa * atan(Bxa * SHxa - Exa * (Bxa * SHxa - atan(Bxa * SHxa))));
    *Fx = Gxa * mf_fx0(t, Fz, kappa, mu);
    double Byk = t->RBY1 * cos_atan(t->RBY2 * (ta - t->RBY3)) * t->LYKA, Cyk = t->RCY1;
    double Eyk = t->REY1 + t->REY2 * dfz, SHyk = t->RHY1 + t->RHY2 * dfz, ks = kappa + SHyk;
    double Gyk = cos(Cyk * atan(Byk * ks - Eyk * (Byk * ks - atan(Byk * ks)))) /
                 cos(Cyk * atan(Byk * SHyk - Eyk * (Byk * SHyk - atan(Byk * SHyk))));
    double muy = (t->PDY1 + t->PDY2 * dfz) * t->LMUY * mu;
    double DVyk = muy * Fz * (t->RVY1 + t->RVY2 * dfz) * cos_atan(t->RVY4 * ta);
    double SVyk = DVyk * sin(t->RVY5 * atan(t->RVY6 * kappa)) * t->LVYKA;
    *Fy = Gyk * mf_fy0(t, Fz, alpha, mu) + SVyk;
}

/* Friction ellipse on the resultant practical slip s = sqrt(kappa^2 + tan^2 alpha): the force
 * points along the slip, with (Fx / Fx0(s))^2 + (Fy / Fy0(s))^2 = 1, which is the pure-slip curve
 * when either slip is zero. */
static void ellipse(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    double ta = tan(alpha), s = sqrt(kappa * kappa + ta * ta);
    if (s < 1e-12) {
        *Fx = mf_fx0(t, Fz, kappa, mu);
        *Fy = mf_fy0(t, Fz, alpha, mu);
        return;
    }
    *Fx = fabs(kappa) / s * mf_fx0(t, Fz, kappa >= 0 ? s : -s, mu);
    *Fy = fabs(ta) / s * mf_fy0(t, Fz, alpha >= 0 ? atan(s) : -atan(s), mu);
}

void mf_forces(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy) {
    if (Fz <= 0) { *Fx = *Fy = 0.0; return; }
    if (t->fe_method) ellipse(t, Fz, kappa, alpha, mu, Fx, Fy);
    else weighted(t, Fz, kappa, alpha, mu, Fx, Fy);
}

double mf_cornering_stiffness(const mf_tyre *t, double Fz) {
    const double h = 1e-6;
    return -(mf_fy0(t, Fz, h, 1.0) - mf_fy0(t, Fz, -h, 1.0)) / (2 * h);
}

double mf_slip_stiffness(const mf_tyre *t, double Fz) {
    const double h = 1e-7;
    return (mf_fx0(t, Fz, h, 1.0) - mf_fx0(t, Fz, -h, 1.0)) / (2 * h);
}
