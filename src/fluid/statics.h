/* Fixed-body properties of the network (paper section 5, Fig. 14): quasi-static strut forces
 * (no flow, incompressible oil, polytropic gas) and steady-flow dissipative forces. */
#ifndef IH_FLUID_STATICS_H
#define IH_FLUID_STATICS_H

#include "fluid/network.h"

/* Node pressures (Pa) at strut deflections defl (m) with the fluid charged at design height.
 * Returns 0, or -1 when a group has no gas (hydraulic lock) or a gas volume would vanish. */
int fl_static_pressures(const fl_network *net, const double defl[IH_MAX_STATION], double *p);
/* Quasi-static fluid strut forces F (N). 0 or -1 as above. */
int fl_static_forces(const fl_network *net, const double defl[IH_MAX_STATION], double F[IH_MAX_STATION]);
/* Dissipative strut forces Fd (N, opposing compression positive) at strut velocities vel (m/s,
 * compression positive) at design height: steady flows through valves and pipes with the gas
 * pressures at their static values. 0, or -1 if the flow balance has no solution. */
/* The steady-flow node pressures behind fl_damping_forces. 0 or -1. */
int fl_damping_pressures(const fl_network *net, const double vel[IH_MAX_STATION], double *p);
int fl_damping_forces(const fl_network *net, const double vel[IH_MAX_STATION], double Fd[IH_MAX_STATION]);

#endif
