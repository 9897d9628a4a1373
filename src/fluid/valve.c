/* Valve opening and orifice flow.
 * Invariants: the area is continuous with a continuous first derivative in dp, even in |dp| and
 * between bleed and bleed + full valve area; the flow is odd in dp, strictly increasing, smooth at
 * dp = 0 (finite slope) and tends to the turbulent orifice law Q = Cd a sqrt(2|dp|/rho) sign(dp). */
#include "fluid/valve.h"

#include <math.h>

/* Paper Eq. 3 (read with the subscripts it intends): between the cracking pressure P_l and the
 * full-open pressure P_h the valve area grows as s - sin(2 pi s)/(2 pi), s = (|dp|-P_l)/(P_h-P_l),
 * which has zero slope at both ends, so the area is C1. */
static double opening(double adp, double crack, double open, double area) {
    if (area <= 0.0 || adp <= crack) return 0.0;
    if (adp >= open) return area;
    double s = (adp - crack) / (open - crack);
    return area * (s - sin(2.0 * M_PI * s) / (2.0 * M_PI));
}

/* d(opening)/d|dp| of the same law: area (1 - cos(2 pi s)) / (P_h - P_l), zero outside. */
static double opening_slope(double adp, double crack, double open, double area) {
    if (area <= 0.0 || adp <= crack || adp >= open) return 0.0;
    double s = (adp - crack) / (open - crack);
    return area * (1.0 - cos(2.0 * M_PI * s)) / (open - crack);
}

double fl_valve_area(const ih_valve_def *v, double dp) {
    if (dp >= 0.0) return v->bleed_m2 + opening(dp, v->crack_comp_Pa, v->open_comp_Pa, v->comp_m2);
    return v->bleed_m2 + opening(-dp, v->crack_reb_Pa, v->open_reb_Pa, v->reb_m2);
}

/* Turbulent orifice (e.g. Merritt, Hydraulic Control Systems, Eq. 3-8) with the square root
 * regularised as dp / (dp^2 + dp_lam^2)^(1/4): equal to sqrt(|dp|) sign(dp) for |dp| >> dp_lam,
 * linear (laminar-like) for |dp| << dp_lam, and C-infinity, so the Jacobian stays finite. */
double fl_orifice_flow(double area, double dp, double Cd, double rho, double dp_lam) {
    return Cd * area * sqrt(2.0 / rho) * dp / sqrt(sqrt(dp * dp + dp_lam * dp_lam)); /* (.)^(1/4) */
}

double fl_valve_flow(const ih_valve_def *v, double dp, double Cd, double rho, double dp_lam) {
    return fl_orifice_flow(fl_valve_area(v, dp), dp, Cd, rho, dp_lam);
}

/* dQ/d(dp) of fl_orifice_flow at fixed area: with g = dp (dp^2 + l^2)^(-1/4),
 * g' = (dp^2 / 2 + l^2) (dp^2 + l^2)^(-5/4), positive everywhere. */
static double orifice_shape(double dp, double dp_lam, double *slope) {
    double r = dp * dp + dp_lam * dp_lam, q = 1.0 / sqrt(sqrt(r)); /* r^(-1/4) */
    *slope = (0.5 * dp * dp + dp_lam * dp_lam) * q / r;
    return dp * q;
}

double fl_valve_conductance(const ih_valve_def *v, double dp, double Cd, double rho, double dp_lam) {
    double gs, g = orifice_shape(dp, dp_lam, &gs);
    double da = dp >= 0.0 ? opening_slope(dp, v->crack_comp_Pa, v->open_comp_Pa, v->comp_m2)
                          : -opening_slope(-dp, v->crack_reb_Pa, v->open_reb_Pa, v->reb_m2); /* d a / d dp */
    return Cd * sqrt(2.0 / rho) * (da * g + fl_valve_area(v, dp) * gs); /* product rule on a(dp) g(dp) */
}

double fl_valve_dp(const ih_valve_def *v, double q, double Cd, double rho, double dp_lam) {
    double lo = 0.0, hi = 1.0e3, target = fabs(q);
    while (fl_valve_flow(v, q >= 0 ? hi : -hi, Cd, rho, dp_lam) * (q >= 0 ? 1 : -1) < target && hi < 1e12) hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-9 * hi; i++) {
        double mid = 0.5 * (lo + hi);
        double f = fabs(fl_valve_flow(v, q >= 0 ? mid : -mid, Cd, rho, dp_lam));
        if (f < target) lo = mid;
        else hi = mid;
    }
    return q >= 0 ? 0.5 * (lo + hi) : -0.5 * (lo + hi);
}
