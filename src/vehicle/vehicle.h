/* The vehicle: sprung body on a strut per wheel station, unsprung masses on vertical tyres
 * (MODEL.md 5). Ride core: 3 + ns DOF (bounce, roll, pitch, a wheel hop per station; 7 for two
 * axles). The mechanical state is addressed through sim_layout so the handling DOF can be added as
 * further blocks. */
#ifndef IH_VEHICLE_VEHICLE_H
#define IH_VEHICLE_VEHICLE_H

#include "ihsim/ihsim.h"
#include <stddef.h>

#include "core/defs.h"

/* Position block of the state; the velocity block follows with the same order. The ride core has
 * vh_model.npos = 3 + ns positions (at most VH_NPOS_MAX); handling runs add the planar positions X,
 * Y, psi after them (velocities u, v, r): at npos + VH_DX, VH_DY, VH_DPSI. */
enum { VH_Z = 0, VH_PHI = 1, VH_THETA = 2, VH_ZU = 3, VH_NPOS_MAX = 3 + IH_MAX_STATION };
enum { VH_DX = 0, VH_DY = 1, VH_DPSI = 2, VH_NPLANAR = 3 };

/* Loads from the handling model on the ride core: a roll and a pitch moment on the body (N m)
 * and a vertical force on each wheel (N, up), the geometric load transfer through the roll and
 * pitch centres. */
typedef struct vh_ext { double Fz, Mx, My, fw[IH_MAX_STATION]; } vh_ext; /* external loads on the ride core */

typedef struct vh_model {
    int na, ns, npos;                      /* axles, wheel stations (2 na), ride positions (3 + ns) */
    double m, Ixx, Iyy;
    double x[IH_MAX_STATION], y[IH_MAX_STATION];   /* strut positions from the CG (x forward, y left) */
    double mu[IH_MAX_STATION], kt[IH_MAX_STATION], ct[IH_MAX_STATION];
    double tyre_ds[IH_MAX_STATION];            /* static tyre compression under the static corner load (m) */
    double ts[IH_MAX_AXLE], bar[IH_MAX_AXLE]; /* strut half spacing and anti-roll bar rate per axle */
    double track[IH_MAX_AXLE];             /* tyre track per axle */
    double lever_self[IH_MAX_AXLE], lever_other[IH_MAX_AXLE];  /* strut-point height per wheel height of the axle (rigid beam) */
    double bump[IH_MAX_STATION], rebound[IH_MAX_STATION], stop_k[IH_MAX_STATION], stop_w[IH_MAX_STATION];
    double s0[IH_MAX_STATION];                 /* road distance of each wheel at t = 0 */
} vh_model;

/* Forces at one corner for the current state. */
typedef struct vh_corner {
    double defl, ddefl;     /* strut compression (m) and its rate (m/s) */
    double tyre_defl;       /* tyre compression (m); negative: lifted */
    double fz;              /* tyre load (N), >= 0 */
    double fstop;           /* bump/rebound stop force (N, pushes the body up) */
    double fbar;            /* anti-roll bar force at the strut (N, up on the body) */
} vh_corner;

void vh_model_init(vh_model *vm, const def_vehicle *v, const def_suspension *s);
/* Position of axle a ahead of the sprung CG (m): lf_m and -lr_m for two axles, else its x_m. */
double vh_axle_x(const def_vehicle *v, int a);
/* Axle a's section name in the vehicle file: "axle.front", "axle.rear" or "axle.K" (K from 1). */
void vh_axle_section(const def_vehicle *v, int a, char *sec, size_t len);
/* Share of the sprung weight each axle carries at rest, as a first estimate (the trim then solves
 * the load split through the suspension and tyre compliances): lr / L and lf / L for two axles
 * (statically determinate); for more, the rigid body on the axles' tyre springs (a statically
 * indeterminate beam: force and moment balance plus compatibility). */
void vh_static_shares(const def_vehicle *v, double share[IH_MAX_AXLE]);
/* The axle loads (N, up on the axles) per unit pitch moment (N m, nose down positive as sum F_a
 * x_a) on the same rigid body: zero sum, unit moment; 1/L, -1/L for two axles (1/m). */
void vh_moment_shares(const def_vehicle *v, double g[IH_MAX_AXLE]);
/* Strut compression and rate of corner c from the position and velocity blocks. The wheel
 * coordinates zu are the heights of the tyre contact points (at +-track/2) of a rigid axle beam;
 * its strut points (at +-ts) move by lever_self zu_c + lever_other zu_other. */
void vh_corner_kinematics(const vh_model *vm, const double *pos, const double *vel, int c, double *defl, double *ddefl);
/* One-sided smooth stop force (N) at compression defl (m). */
double vh_stop_force(const vh_model *vm, int c, double defl);
/* d(vh_stop_force)/d(defl) (N/m): zero while neither stop touches. */
double vh_stop_stiffness(const vh_model *vm, int c, double defl);
/* Tyre load (N) at compression delta (m) and rate ddelta (m/s): a spring-damper that cannot pull,
 * its damping growing with the compression (Hunt and Crossley) so that the load is continuous at
 * touch-down. */
double vh_tyre_force(const vh_model *vm, int c, double delta, double ddelta);
/* Partial derivatives of vh_tyre_force by delta (k, N/m) and by ddelta (d, N s/m); zero when lifted. */
void vh_tyre_force_slope(const vh_model *vm, int c, double delta, double ddelta, double *k, double *d);
/* Anti-roll bar forces on the body at the struts (N). */
void vh_bar_forces(const vh_model *vm, const double defl[IH_MAX_STATION], double fbar[IH_MAX_STATION]);
/* The bar forces' (linear) gain: K[i][j] = d fbar_i / d defl_j (N/m). */
void vh_bar_gain(const vh_model *vm, double K[IH_MAX_STATION][IH_MAX_STATION]);
/* Ride equations: accelerations of the npos position DOF from the strut forces fs (N, up on body,
 * all contributions) and tyre loads fz (N). The strut forces reach the wheel coordinates through
 * the transpose of the strut-point map (virtual work), so the stiffness stays symmetric. */
void vh_ride_accel(const vh_model *vm, const double fs[IH_MAX_STATION], const double fz[IH_MAX_STATION], const vh_ext *ext,
                   double acc[VH_NPOS_MAX]);
/* vh_ride_accel is linear in fs and fz (ext fixed): its gains d acc_i / d fs_c and d acc_i / d fz_c
 * (m/s^2 per N, rad/s^2 per N). */
void vh_ride_accel_gain(const vh_model *vm, double dfs[VH_NPOS_MAX][IH_MAX_STATION], double dfz[VH_NPOS_MAX][IH_MAX_STATION]);

#endif
