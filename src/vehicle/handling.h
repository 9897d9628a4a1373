/* The handling extension of the ride core (MODEL.md 5; a 14-DOF full-vehicle model in the manner
 * of Shim and Ghike, Vehicle System Dynamics 45, 2007, with 2 to 6 axles): longitudinal, lateral
 * and yaw motion, position and heading, a wheel spin per station, Magic Formula tyres. */
#ifndef IH_VEHICLE_HANDLING_H
#define IH_VEHICLE_HANDLING_H

#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "tyre/mf.h"
#include "vehicle/vehicle.h"

typedef struct hd_model {
    int na, ns;                 /* axles (2 to 6) and wheel stations (2 na) */
    mf_tyre tyre[IH_MAX_AXLE];  /* per axle */
    double ntyre[IH_MAX_AXLE];  /* tyres per wheel (duals: 2) */
    double M, Izz;              /* total mass, yaw inertia about the sprung CG (body + wheels) */
    double xc;                  /* mass centre of the whole vehicle ahead of the sprung CG */
    double ms, ms_axle[IH_MAX_AXLE];      /* sprung mass and its static share per axle (two: lever rule; more: the trim's) */
    double mu_axle[IH_MAX_AXLE];          /* unsprung mass per corner of each axle */
    double xw[IH_MAX_STATION], yw[IH_MAX_STATION]; /* tyre contact positions from the CG */
    double Iw[IH_MAX_STATION], R0[IH_MAX_STATION];
    double relax_long[IH_MAX_AXLE], relax_lat[IH_MAX_AXLE];
    double h_cg, h_rc[IH_MAX_AXLE], h_pc, track[IH_MAX_AXLE], L;
    double h_ra;                /* roll-axis height at the CG (the roll centres weighted by axle load) */
    double kmx, mur;            /* sum ms_a (h_cg - h_rc,a) (kg m) and sum mu_a R0,a (kg m): of the split */
    double fx_wheel[IH_MAX_AXLE]; /* share per wheel of the longitudinal transfer (two axles -1/2, 1/2;
                                   more: L/2 times the rigid body's vh_moment_shares, sign flipped) */
    double steer_ratio[IH_MAX_AXLE]; /* handwheel / road-wheel angle per axle (0: not steered) */
    double drive_share[IH_MAX_AXLE]; /* share of the drive force per axle (sum 1) */
    int drive_ref;              /* the axle whose wheel torque the trace's drive_Nm is (the most driven) */
} hd_model;

/* One wheel's tyre evaluation. */
typedef struct hd_wheel {
    double delta;           /* road-wheel steer angle (rad) */
    double Re;              /* effective rolling radius (m) */
    double vcx, vcy;        /* contact-point velocity in the wheel frame (m/s) */
    double kappa, alpha;    /* practical slip and slip angle (rad) as seen by the tyre */
    double kappa_ss, alpha_ss; /* steady-state slips from the kinematics (relaxation targets) */
    double fx, fy;          /* tyre forces in the wheel frame (N) */
    double fxv, fyv;        /* the same in the vehicle frame (N) */
    int out_of_range;       /* MF_OUT_* flags: inputs outside the tyre file's validity ranges */
} hd_wheel;

/* Build from the vehicle (2 to 6 axles); reads the .tir files. 0 or -1 with ih_last_error. */
int hd_model_init(hd_model *h, const def_vehicle *v);
/* The static tyre load of each axle W (N, the trim's): the sprung mass each carries, W_a / g less
 * its unsprung masses, and the roll-axis height weighted by them. */
void hd_set_static_loads(hd_model *h, const double W[IH_MAX_AXLE]);
/* Road-wheel steer angle of axle a (rad) at the handwheel angle sw_deg (deg); 0 if unsteered. */
double hd_road_steer(const hd_model *h, int a, double sw_deg);
/* Drive torque on each wheel of axle a (N m) for the drive force F (N) of the speed control. */
double hd_drive_torque(const hd_model *h, int a, double F);
/* Effective rolling radius at tyre compression d (m). */
double hd_rolling_radius(const hd_model *h, int c, double d);
/* Tyre kinematics and forces of wheel c: planar velocity (u, v, r), wheel spin omega, steer delta,
 * load Fz, tyre compression d, road friction mu; relaxed slips (kr, ar) when relaxation is on. */
void hd_wheel_eval(const hd_model *h, int c, double u, double v, double r, double omega, double delta, double Fz,
                   double d, double mu, const double *kr, const double *ar, hd_wheel *w);

#endif
