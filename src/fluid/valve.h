/* Damper valves and orifices: opening area (paper Eq. 3) and regularised turbulent flow. */
#ifndef IH_FLUID_VALVE_H
#define IH_FLUID_VALVE_H

#include "ihsim/ihsim.h"

/* Effective flow area (m^2) at pressure difference dp (Pa, positive = compression direction). */
double fl_valve_area(const ih_valve_def *v, double dp);
/* Flow (m^3/s, positive from the high side a to b for dp = pa - pb > 0) through area a (m^2). */
double fl_orifice_flow(double area, double dp, double Cd, double rho, double dp_lam);
/* Flow through a valve: fl_orifice_flow(fl_valve_area(v, dp), dp, ...). */
double fl_valve_flow(const ih_valve_def *v, double dp, double Cd, double rho, double dp_lam);
/* dQ/d(dp) of fl_valve_flow (m^3/(s Pa)), opening included: the valve's small-signal conductance. */
double fl_valve_conductance(const ih_valve_def *v, double dp, double Cd, double rho, double dp_lam);
/* Pressure difference (Pa) that drives flow q (m^3/s) through the valve (inverse, by bisection). */
double fl_valve_dp(const ih_valve_def *v, double q, double Cd, double rho, double dp_lam);

#endif
