/* The vehicle: sprung body on four struts, unsprung masses on vertical tyres (MODEL.md 5).
 * Ride core: 7 DOF (bounce, roll, pitch, four wheel hops). The mechanical state is addressed
 * through vh_layout so the handling DOF can be added as further blocks. */
#ifndef IH_VEHICLE_VEHICLE_H
#define IH_VEHICLE_VEHICLE_H

#include "ihsim/ihsim.h"
#include "core/defs.h"

/* Position block of the state; the velocity block follows with the same order. The ride core has
 * VH_NPOS positions; handling runs add the planar positions X, Y, psi (velocities u, v, r). */
enum { VH_Z = 0, VH_PHI = 1, VH_THETA = 2, VH_ZU = 3, VH_NPOS = 7, VH_X = 7, VH_Y = 8, VH_PSI = 9, VH_NPOS_HANDLING = 10 };

/* Loads from the handling model on the ride core: a roll and a pitch moment on the body (N m)
 * and a vertical force on each wheel (N, up), the geometric load transfer through the roll and
 * pitch centres. */
typedef struct vh_ext { double Fz, Mx, My, fw[IH_NCORNER]; } vh_ext; /* external loads on the ride core */

typedef struct vh_model {
    double m, Ixx, Iyy;
    double x[IH_NCORNER], y[IH_NCORNER];   /* strut positions from the CG (x forward, y left) */
    double mu[IH_NCORNER], kt[IH_NCORNER], ct[IH_NCORNER];
    double tyre_ds[IH_NCORNER];            /* static tyre compression under the static corner load (m) */
    double ts[2], bar[2];                  /* strut half spacing and anti-roll bar rate per axle */
    double track[2];                       /* tyre track per axle */
    double lever_self[2], lever_other[2];  /* strut-point height per wheel height of the axle (rigid beam) */
    double bump[IH_NCORNER], rebound[IH_NCORNER], stop_k[IH_NCORNER], stop_w[IH_NCORNER];
    double s0[IH_NCORNER];                 /* road distance of each wheel at t = 0 */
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
/* Anti-roll bar forces on the body at the four struts (N). */
void vh_bar_forces(const vh_model *vm, const double defl[IH_NCORNER], double fbar[IH_NCORNER]);
/* The bar forces' (linear) gain: K[i][j] = d fbar_i / d defl_j (N/m). */
void vh_bar_gain(const vh_model *vm, double K[IH_NCORNER][IH_NCORNER]);
/* Ride equations: accelerations of the 7 position DOF from the strut forces fs (N, up on body,
 * all contributions) and tyre loads fz (N). The strut forces reach the wheel coordinates through
 * the transpose of the strut-point map (virtual work), so the stiffness stays symmetric. */
void vh_ride_accel(const vh_model *vm, const double fs[IH_NCORNER], const double fz[IH_NCORNER], const vh_ext *ext,
                   double acc[VH_NPOS]);
/* vh_ride_accel is linear in fs and fz (ext fixed): its gains d acc_i / d fs_c and d acc_i / d fz_c
 * (m/s^2 per N, rad/s^2 per N). */
void vh_ride_accel_gain(const vh_model *vm, double dfs[VH_NPOS][IH_NCORNER], double dfz[VH_NPOS][IH_NCORNER]);

#endif
