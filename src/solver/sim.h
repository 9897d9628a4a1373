/* One simulation: the assembled model (vehicle + fluid network + road), its state layout and the
 * evaluation shared by the CVODE right-hand side, the trim residual and the trace output. */
#ifndef IH_SOLVER_SIM_H
#define IH_SOLVER_SIM_H

#include "fluid/network.h"
#include "ihsim/ihsim.h"
#include "road/road.h"
#include "vehicle/vehicle.h"

#define SIM_NROOT (3 * IH_NCORNER)   /* bump stop, rebound stop, tyre contact per corner */
#define SIM_MAX_EVENTS 256

/* State vector: [positions (VH_NPOS) | velocities (VH_NPOS) | node pressures | pipe flows]. */
typedef struct sim_layout {
    int pos, vel, p, q, n;
} sim_layout;

typedef enum { EV_BUMP_STOP = 0, EV_REBOUND_STOP = 1, EV_TYRE = 2 } sim_event_kind;
typedef struct sim_event { double t; int corner; sim_event_kind kind; int on; } sim_event;

/* Everything derived from one state, for outputs. */
typedef struct sim_sample {
    vh_corner corner[IH_NCORNER];
    double fstrut[IH_NCORNER];  /* fluid force + stop + bar (N, up on the body) */
    double ffluid[IH_NCORNER];  /* p1 A1 - p3 A3 */
    double acc[VH_NPOS];
} sim_sample;

typedef struct sim {
    ih_vehicle_def veh;
    ih_suspension_def susp;
    ih_scenario_def scn;
    fl_network net;
    rd_road road;
    vh_model vm;
    sim_layout L;
    double speed_mps;
    fl_diag diag;               /* accumulated over RHS calls */
    sim_event events[SIM_MAX_EVENTS];
    int nevents, nevents_total;
    long rhs_calls;
} sim;

/* Build the model from loaded definitions. 0 or -1 with ih_last_error set (IH_ERR_INPUT). */
int sim_init(sim *S, const ih_vehicle_def *v, const ih_suspension_def *s, const ih_scenario_def *scn);
void sim_free(sim *S);
/* Evaluate the model at (t, y): ydot (may be NULL), sample (may be NULL). 0 ok, 1 recoverable. */
int sim_eval(sim *S, double t, const double *y, double *ydot, sim_sample *sample);
/* Root functions for events (SIM_NROOT values). */
void sim_roots(sim *S, double t, const double *y, double *g);
/* Name of state i for messages ("z_m", "p_fl_1_Pa"). */
void sim_state_name(const sim *S, int i, char *buf, size_t len);
/* Static equilibrium at t = 0 by KINSOL: fills y (velocities 0). 0 or -1 with ih_last_error. */
int sim_trim(sim *S, double *y);

#endif
