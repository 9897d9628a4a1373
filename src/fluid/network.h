/* The strut fluid network: chambers merged into pressure nodes, restrictions as edges.
 * Built from a suspension definition alone; no configuration is a code path (MODEL.md 2-3). */
#ifndef IH_FLUID_NETWORK_H
#define IH_FLUID_NETWORK_H

#include <stddef.h>

#include "ihsim/ihsim.h"

#define FL_MAX_NODES 24
#define FL_MAX_EDGES 40
#define FL_MAX_TERMS 6

/* Container volume C = C0 + sum(a * defl[corner]): a = -A1 for a bore, +A3 for an annulus. */
typedef struct fl_term { int corner; double a_m2; } fl_term;

typedef struct fl_node {
    char name[48];          /* "fl_1", "fl_2" (chamber 2 with its gas 4), merged: "fl_2_rr_3" */
    double C0_m3;           /* container volume at design height (oil + gas) */
    fl_term term[FL_MAX_TERMS];
    int nterm;
    double Vg0_m3;          /* gas volume at design height; 0 for an oil-only node */
    double oil0_m3;         /* oil volume at design height */
    double p_design_Pa;     /* static gauge pressure at design height */
    int group;              /* static group (chambers joined by open restrictions) */
} fl_node;

typedef enum { FL_EDGE_VALVE, FL_EDGE_PIPE } fl_edge_kind;

typedef struct fl_edge {
    fl_edge_kind kind;
    int a, b;               /* node indices; positive flow a -> b */
    ih_valve_def valve;     /* FL_EDGE_VALVE */
    double R_Pa_s_per_m3;   /* FL_EDGE_PIPE: laminar resistance 128 mu L / (pi D^4) */
    double I_kg_per_m4;     /* FL_EDGE_PIPE with inertance: rho L / A; 0 otherwise */
    double area_m2, diameter_m;
    int q;                  /* index of the flow state, or -1 */
    int line;               /* pipes: line of the definition in the suspension file */
    char name[48];
} fl_edge;

typedef struct fl_network {
    fl_node node[FL_MAX_NODES];
    int nnode;
    fl_edge edge[FL_MAX_EDGES];
    int nedge;
    int nq;                         /* pipe-flow states */
    int ngroup;                     /* DOF: number of independent static pressures */
    int chamber[IH_NCORNER][5];     /* node of chamber 1..4 of each strut (index 2 and 4 equal) */
    int port3_piped[IH_NCORNER];
    double A1[IH_NCORNER], A3[IH_NCORNER];
    ih_fluid_def fluid;
} fl_network;

/* Diagnostics gathered while evaluating rates. */
typedef struct fl_diag {
    int cavitation;        /* an oil node's pressure came within 4 blend widths (20 kPa) of p_cav */
    double pipe_re_max;    /* largest pipe Reynolds number */
} fl_diag;

/* Build the network. On error returns -1 with a message and the suspension-file line. */
int fl_network_build(const ih_suspension_def *def, fl_network *net, char *err, size_t errlen, int *line);
/* Container volume of node n (m^3) at strut deflections defl (m). */
double fl_node_volume(const fl_node *n, const double defl[IH_NCORNER]);
/* Gas volume of node n (m^3) at gauge pressure p (polytropic from its design state); -1 if p_abs <= 0. */
double fl_gas_volume(const fl_network *net, const fl_node *n, double p);
/* Chamber pressures p (Pa) from the pressure states ps: gas nodes are their state; an oil-only
 * node's state is its liquid pressure, floored smoothly at the cavitation pressure p_cav. */
void fl_pressures(const fl_network *net, const double *ps, double *p);
/* Strut force p1 A1 - p3 A3 (N, pushes the body up) of corner c from the chamber pressures p. */
double fl_strut_force(const fl_network *net, const double *p, int c);
/* Rates of the pressure states, dp (per node, Pa/s), and of the flow states, dq, from the chamber
 * pressures p (fl_pressures). 0, or 1 if a gas pressure is non-physical (the caller's step is too
 * large). */
int fl_network_rates(const fl_network *net, const double *p, const double *q, const double defl[IH_NCORNER],
                     const double ddefl[IH_NCORNER], double *dp, double *dq, fl_diag *diag);
/* d p / d p_s of fl_pressures per node: 1 for gas nodes, the floor's slope (0..1) for oil nodes. */
void fl_pressures_slope(const fl_network *net, const double *ps, double *dp);
/* Where the network's rows and columns sit in a dense column-major Jacobian J[row + col ld]:
 * pressure states from rp, flow states from rq. */
typedef struct fl_jac_map { int ld, rp, rq; } fl_jac_map;
/* Partial derivatives of fl_network_rates at (ps, p = fl_pressures(ps), defl), whose pressure
 * rates there are dp: adds d(rate)/d(pressure and flow states) into J (which the caller zeroed)
 * and gives, per node, the derivatives of its pressure rate by each corner's deflection
 * (Pa/(s m)) and deflection rate (Pa/m). 0, or 1 where fl_network_rates would return 1. */
int fl_network_jacobian(const fl_network *net, const double *ps, const double *p, const double *dp,
                        const double defl[IH_NCORNER], const fl_jac_map *m, double *J, double dp_ddefl[][IH_NCORNER],
                        double dp_dddefl[][IH_NCORNER]);
/* Fluid inventory of node n at (p, defl), in m^3 of oil at design density (gas nodes: oil volume). */
double fl_node_inventory(const fl_network *net, const fl_node *n, double p, const double defl[IH_NCORNER]);

#endif
