/* One simulation: the assembled model (vehicle + fluid network + road), its state layout and the
 * evaluation shared by the CVODE right-hand side, the trim residual and the trace output. */
#ifndef IH_SOLVER_SIM_H
#define IH_SOLVER_SIM_H

#include "fluid/network.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "road/road.h"
#include "scenario/driver.h"
#include "vehicle/handling.h"
#include "vehicle/vehicle.h"

/* Root functions: bump stop, rebound stop and tyre contact per wheel station (3 ns of them, at 3 c
 * + sim_event_kind), then for handling runs these, at S->hroot + index, so that the manoeuvre's
 * events and stops are found where they happen, independent of the output grid: */
#define SIM_ROOT_FISHHOOK 0 /* the fishhook's roll-rate countersteer trigger */
#define SIM_ROOT_ROLLOVER 1 /* |roll| reaches [stop] rollover_deg: the run ends */
#define SIM_ROOT_0P3G 2     /* |ay| reaches 0.3 g (the SIS angle; the pre-run ends) */
#define SIM_ROOT_STOPPED 3  /* braking: u falls to [stop] stopped_mps: the run ends */
#define SIM_ROOT_V08 4      /* braking: u falls to 0.8 of the speed at brake application */
#define SIM_ROOT_V01 5      /* braking: u falls to 0.1 of it (ECE R13's MFDD interval) */
#define SIM_NROOT_HANDLING 6
#define SIM_NROOT_MAX (3 * IH_MAX_STATION + SIM_NROOT_HANDLING)
#define SIM_MAX_EVENTS 256
/* the most states a model has: positions and velocities, wheel spins, brakes, PI, relaxed slips,
 * node inventories and flow states */
#define SIM_JAC_MAXN (2 * (VH_NPOS_MAX + VH_NPLANAR) + IH_MAX_STATION + IH_MAX_AXLE + 1 + 2 * IH_MAX_STATION + \
                      FL_MAX_NODES + FL_MAX_EDGES)

/* State vector: [positions | velocities | wheel spins | brake torques | PI integral |
 * relaxed slips | node pressures | pipe flows | thermal gas temperatures]. Ride runs have npos =
 * vm.npos (3 + ns) and no wheel, brake, PI or slip states (their offsets are -1); handling runs
 * have npos = vm.npos + 3, the planar X, Y, psi at ix, iy, ipsi of the position block (u, v, r at
 * the same of the velocity block; -1 in ride runs). */
typedef struct sim_layout {
    int npos, pos, vel, w, brk, pi, rel, p, q, th, n; /* th: thermal gas temperatures T* (K), after the flows */
    int ix, iy, ipsi;
} sim_layout;

typedef enum { EV_BUMP_STOP = 0, EV_REBOUND_STOP = 1, EV_TYRE = 2 } sim_event_kind;
typedef struct sim_event { double t; int corner; sim_event_kind kind; int on; } sim_event;

/* Everything derived from one state, for outputs. */
typedef struct sim_sample {
    vh_corner corner[IH_MAX_STATION];
    double fstrut[IH_MAX_STATION];  /* fluid force + stop + bar (N, up on the body) */
    double ffluid[IH_MAX_STATION];  /* p1 A1 - p3 A3 */
    double ffric[IH_MAX_STATION];   /* seal friction (N, up on the body; 0 without) */
    double p[FL_MAX_NODES];     /* chamber pressures (Pa) from the pressure states (cavitation floor) */
    double Tgas[FL_MAX_NODES];  /* gas temperature of thermal nodes (K; T_w for the others) */
    double acc[VH_NPOS_MAX];
    /* handling */
    hd_wheel wheel[IH_MAX_STATION];
    double ax, ay, delta_sw_deg, drive_Nm, brake_Nm[IH_MAX_AXLE];
    double yaw_acc;             /* dr/dt (rad/s^2) */
} sim_sample;

typedef struct sim {
    def_vehicle veh;
    def_suspension susp;
    def_scenario scn;
    fl_network net;
    rd_road road;
    vh_model vm;
    sim_layout L;
    double speed_mps;
    fl_diag diag;               /* accumulated over RHS calls */
    int seal[IH_MAX_STATION];   /* 1: the strut's seals have friction (fl_seal_on) */
    sim_event events[SIM_MAX_EVENTS];
    int nevents, nevents_total;
    /* handling */
    int handling, trimming, nroot;
    int hroot;                  /* index of the first handling root function (3 ns) */
    hd_model hd;
    dr_driver dr;
    double brake_T[IH_MAX_AXLE]; /* demanded brake torque per wheel of each axle when braking (N m) */
    double phi0, theta0;        /* trim attitude: gravity moments act on the change from it */
    /* which handling root functions are live (set by the run between root returns, so the roots
     * stay functions of (t, y) within each integration interval); a dead one is the constant 1 */
    int root_0p3g, root_v08, root_v01;
    double brake_v0;            /* speed at brake application (m/s); < 0 before it */
    /* inputs of the linearisation (analysis/linear.c), added to what the scenario gives; NULL in runs */
    const double *lin_u;        /* SIM_NU values: see the SIM_U_* indices */
} sim;

/* Inputs of the linear model: road height and its rate under each wheel (m, m/s), a vertical force
 * and roll and pitch moments on the body (N, N m, the ride model's sign conventions), and for
 * handling models the handwheel angle (rad): road_c at SIM_U_ROAD + c, its rate at
 * SIM_U_ROAD_RATE(ns) + c, the others at SIM_U_*(ns) of a model of ns wheel stations, SIM_NU(ns) in
 * all (at most SIM_NU_MAX). */
#define SIM_U_ROAD 0
#define SIM_U_ROAD_RATE(ns) (ns)
#define SIM_U_FZ(ns) (2 * (ns))
#define SIM_U_MX(ns) (2 * (ns) + 1)
#define SIM_U_MY(ns) (2 * (ns) + 2)
#define SIM_U_STEER(ns) (2 * (ns) + 3)
#define SIM_NU(ns) (2 * (ns) + 4)
#define SIM_NU_MAX SIM_NU(IH_MAX_STATION)

/* Build the model from loaded definitions. 0 or -1 with ih_last_error set (IH_ERR_INPUT). */
int sim_init(sim *S, const def_vehicle *v, const def_suspension *s, const def_scenario *scn);
void sim_free(sim *S);
/* Evaluate the model at (t, y): ydot (may be NULL), sample (may be NULL). 0 ok, 1 recoverable. */
int sim_eval(sim *S, double t, const double *y, double *ydot, sim_sample *sample);
/* A handling model's lateral acceleration at (t, y): sim_eval's sample's ay, the same bits, from the
 * tyre loads and the tyre forces alone (the 0.3 g root function's). */
double sim_lateral_accel(sim *S, double t, const double *y);
/* Road height (m) under wheel c at (t, y) and its time rate (m/s). */
double sim_road_under(const sim *S, double t, const double *y, int c, double *rate);
/* Drive force (N, >= 0) of a handling model's PI speed control at (t, y), and the rate of its
 * integral into *dI; hd_drive_torque shares it out to the wheels. */
double sim_drive_force(const sim *S, double t, const double *y, double *dI);
/* The name of axle a's brake torque (state and trace column): brake_front_Nm, brake_rear_Nm for
 * two axles, brake_1_Nm .. brake_N_Nm for more. */
void sim_brake_name(int na, int a, char *buf, size_t len);
/* Jacobian d ydot / d y at (t, y), where sim_eval gave ydot, into the dense column-major J
 * (n x n, J[row + col n]): analytic for the ride model; a handling model adds its tyre and planar
 * terms by the chain rule through each wheel's tyre, whose slopes are local difference quotients
 * of hd_wheel_eval (solver/jac.c). 0; 1 recoverable (a non-physical gas pressure); -1 while a
 * handling model is trimming (its mechanical rates are held at zero then). */
int sim_jacobian(sim *S, double t, const double *y, const double *ydot, double *J);
/* The structure of sim_jacobian: mask[row + col n] = 1 wherever it can be nonzero. */
void sim_jacobian_pattern(const sim *S, unsigned char *mask);
/* Root functions (S->nroot values): the SIM_NROOT contact events, and for handling models the
 * SIM_ROOT_* functions above (each falls through zero at its event). */
void sim_roots(sim *S, double t, const double *y, double *g);
/* Name of state i for messages ("z_m", "p_fl_1_Pa"). */
void sim_state_name(const sim *S, int i, char *buf, size_t len);
/* Static equilibrium at t = 0 by KINSOL: fills y (velocities 0; handling: rolling straight at the
 * scenario speed with free-rolling wheels). 0 or -1 with ih_last_error. */
int sim_trim(sim *S, double *y);
/* Static compliance of the trimmed vehicle y0 (sim_trim): C[i + j n] = d q_i / d f_j (n = vm.npos,
 * C of n x n), the displacement of ride coordinate i (z, roll, pitch, a wheel height per station: m
 * or rad) per generalised load on coordinate j (N or N m), each group's oil held at its charge. 0
 * or -1 with ih_last_error. */
int sim_compliance(sim *S, const double *y0, double *C);
/* Handling: set the planar and wheel states of y for straight running at speed u (m/s). */
void sim_start_rolling(sim *S, double *y, double u);

#endif
