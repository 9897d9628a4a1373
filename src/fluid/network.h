/* The strut fluid network: chambers merged into pressure nodes, restrictions as edges.
 * Built from a suspension definition alone; no configuration is a code path (MODEL.md 2-3). */
#ifndef IH_FLUID_NETWORK_H
#define IH_FLUID_NETWORK_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

#define FL_MAX_NODES (3 * IH_MAX_STATION)            /* chambers 1, 2+4 and 3 of every strut */
#define FL_MAX_EDGES (2 * IH_MAX_STATION + IH_MAX_PIPES) /* a12 and a13 of every strut, the pipes */
#define FL_MAX_TERMS 6

/* Container volume C = C0 + sum(a * defl[corner]): a = -A1 for a bore, +A3 for an annulus. */
typedef struct fl_term { int corner; double a_m2; } fl_term;

typedef struct fl_node {
    char name[96];          /* "fl_1", "fl_2" (chamber 2 with its gas 4), merged: "fl_2_rr_3", "fl_1_fl_3" */
    double C0_m3;           /* container volume at design height (oil + gas) */
    fl_term term[FL_MAX_TERMS];
    int nterm;
    double Vg0_m3;          /* gas volume at design height; 0 for an oil-only node */
    double oil0_m3;         /* oil volume at design height */
    double p_design_Pa;     /* static gauge pressure at design height */
    int group;              /* static group (chambers joined by open restrictions) */
    /* thermal gas model (gas*_model = thermal; docs/MODEL.md, Gas thermal model): the node's state
     * vector has a gas temperature T* (K), the temperature the gas would have if brought back to its
     * design volume adiabatically; p_abs = P_d (T* / T_w) (Vg0 / Vg)^gamma */
    int thermal;            /* 1: thermal, 0: polytropic (gas_n) */
    int th;                 /* index of its temperature among the thermal states, or -1 */
    double tau_s;           /* thermal time constant m c_v / (h A) */
    double Vth_m3, Vth_per_tau; /* merging: gas volume of the thermal chambers and its sum of Vg0 / tau */
    /* equation of state (gas*_eos; docs/MODEL.md, Real nitrogen): IH_EOS_IDEAL, or IH_EOS_NITROGEN
     * with the gas's molar density rho_d at the design state (p_design, gas_T_K), so its amount
     * rho_d Vg0 (mol) is fixed; p_abs = p(rho_d Vg0 / Vg, T) of fluid/n2.h with T = T_w (Vg0 /
     * Vg)^(gas_n - 1) (polytropic) or T* (Vg0 / Vg)^(gamma - 1) (thermal) */
    int eos;
    double rho_d;           /* mol/m^3 */
} fl_node;

typedef enum { FL_EDGE_VALVE, FL_EDGE_PIPE } fl_edge_kind;

typedef struct fl_edge {
    fl_edge_kind kind;
    int a, b;               /* node indices; positive flow a -> b */
    ih_valve_def valve;     /* FL_EDGE_VALVE */
    double length_m;        /* FL_EDGE_PIPE */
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
    int nth;                        /* thermal gas states (after the flow states) */
    int n2;                         /* gas spaces with gas*_eos = nitrogen */
    int ngroup;                     /* DOF: number of independent static pressures */
    int nstrut;                     /* struts (wheel stations) of the suspension */
    int chamber[IH_MAX_STATION][5];     /* node of chamber 1..4 of each strut (index 2 and 4 equal) */
    int port3_piped[IH_MAX_STATION];
    double A1[IH_MAX_STATION], A3[IH_MAX_STATION];
    ih_fluid_def fluid;
    /* equivalent linearisation (analysis/linear.c): with lin_equivalent set, fl_network_jacobian
     * takes lin_G[k] as edge k's conductance (m^3/(s Pa)), or for a pipe with a flow state as its
     * loss slope d(dp)/dq (Pa s/m^3), instead of the tangent at the state */
    int lin_equivalent;
    double lin_G[FL_MAX_EDGES];
} fl_network;

/* Diagnostics of a state (fl_network_diagnose), gathered over a run's output rows. */
typedef struct fl_diag {
    int cavitation;        /* an oil node's pressure came within 4 blend widths (20 kPa) of p_cav */
    double pipe_re_max;    /* largest pipe Reynolds number */
} fl_diag;
/* Small-signal conductance dQ/d(dp) of edge k (no flow state) at the pressure drop dp (m^3/(s Pa)). */
double fl_edge_conductance_at(const fl_network *net, int k, double dp);
/* Flow of edge k at chamber pressures p and flow states q (m^3/s, from a to b). */
double fl_edge_flow(const fl_network *net, int k, const double *p, const double *q);
/* Fold the state's pipe Reynolds numbers and cavitation into diag (p from fl_pressures, q the
 * flow states; qe, when not NULL, each pipe edge's flow at that state, already known to the
 * caller: the pipe law is not inverted again). */
void fl_network_diagnose(const fl_network *net, const double *p, const double *q, const double *qe, fl_diag *diag);

/* Slopes of the pressure law p_i(v_i, C_i) of each node (fl_pressures): by its inventory
 * (Pa/m^3) and by its container volume (Pa/m^3). */
typedef struct fl_slopes { double dv[FL_MAX_NODES], dC[FL_MAX_NODES], dT[FL_MAX_NODES]; } fl_slopes;
/* Ratio of specific heats of the thermal gas model: nitrogen as a diatomic ideal gas, c_p / c_v =
 * 7/2 R / (5/2 R) = 1.40 (NIST Chemistry WebBook, N2: c_p = 29.1 J/(mol K) at 300 K, 0.1 MPa). */
#define FL_GAMMA_N2 1.4

/* Build the network. On error returns -1 with a message and the suspension-file line. */
int fl_network_build(const def_suspension *def, fl_network *net, char *err, size_t errlen, int *line);
/* Container volume of node n (m^3) at strut deflections defl (m). */
double fl_node_volume(const fl_node *n, const double defl[IH_MAX_STATION]);
/* d(container volume of n)/d(defl of corner c) (m^2). */
double fl_node_dC(const fl_node *n, int c);
/* Gas volume of node n (m^3) at gauge pressure p (polytropic from its design state); -1 if p_abs <= 0. */
double fl_gas_volume(const fl_network *net, const fl_node *n, double p);
/* fl_gas_volume and its slope d Vg / d p (m^3/Pa) into *dV_dp (set only when the volume is positive). */
double fl_gas_volume_slope(const fl_network *net, const fl_node *n, double p, double *dV_dp);
/* The network's states are the nodes' oil inventories v (m^3 of oil at the reference density,
 * i.e. oil mass / rho), so that every static group's oil is a linear invariant of the equations;
 * with thermal gas nodes the array v continues as the state vector does: [inventories (nnode) |
 * pipe flows (nq) | thermal temperatures T* (nth)], node i's T* at v[nnode + nq + th].
 * Chamber pressures p (Pa) from v at deflections defl: a gas-holding node's gas volume is its
 * container minus its oil (p_abs V^n = const); an oil-only node's liquid pressure is
 * p_design + beta (v / C - 1), floored smoothly at the cavitation pressure. slopes may be NULL.
 * 0, or 1 if a gas volume is not positive (the caller's step is too large). */
int fl_pressures(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], double *p, fl_slopes *slopes);
/* fl_pressures (without slopes) and each node's fl_node_capacitance into cap, in one pass. 0 or 1 as
 * fl_pressures. */
int fl_pressures_caps(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], double *p, double *cap);
/* Strut force p1 A1 - p3 A3 (N, pushes the body up) of corner c from the chamber pressures p. */
double fl_strut_force(const fl_network *net, const double *p, int c);
/* Rates of the inventories, dv (per node, m^3/s: the sum of the edge flows into it), and of the
 * flow states, dq, from the chamber pressures p (fl_pressures). */
void fl_network_rates(const fl_network *net, const double *p, const double *q, double *dv, double *dq, fl_diag *diag);
/* Where the network's rows and columns sit in a dense column-major Jacobian J[row + col ld]:
 * inventory states from rv, flow states from rq. */
typedef struct fl_jac_map { int ld, rv, rq, rt; } fl_jac_map; /* rt: thermal states */
/* Partial derivatives of fl_network_rates and fl_thermal_rates at (v, q, defl), p = fl_pressures(v,
 * defl) with its slopes s: adds d(rate)/d(inventory, flow and thermal states) into J (which the
 * caller zeroed) and gives, per network row (nodes, flow states, thermal states), its derivative by each corner's deflection
 * (m^3/(s m) for nodes, m^3/(s^2 m) for flows). */
void fl_network_jacobian(const fl_network *net, const double *p, const double *q, const fl_slopes *s,
                         const fl_jac_map *m, double *J, double dr_ddefl[][IH_MAX_STATION]);
/* d(strut force of corner c)/d(inventory of each node) (N/m^3, into dF_dv[nnode]) and
 * /d(deflection of each corner) (N/m, into dF_ddefl), through the pressure slopes s. */
void fl_strut_force_slopes(const fl_network *net, const fl_slopes *s, int c, double *dF_dv, double dF_ddefl[IH_MAX_STATION]);
/* Oil inventory of node n at gauge pressure p and deflections defl (m^3 at the reference density):
 * the state that fl_pressures maps to p; a thermal node's in equilibrium with its wall (isothermal
 * from the design state, T = T_w). */
double fl_node_inventory(const fl_network *net, const fl_node *n, double p, const double defl[IH_MAX_STATION]);
/* Pressure-equivalent scale of node i's state at (v, defl): d v / d p (m^3/Pa) of its law (the
 * liquid's C / beta, or the gas's V / (n p_abs)), for error weights and difference steps. */
double fl_node_capacitance(const fl_network *net, int i, const double *v, const double defl[IH_MAX_STATION]);

/* T* (K) of thermal node n at rest with its wall at gauge pressure p and deflections defl (the state
 * that goes with fl_node_inventory's). */
double fl_node_thermal_rest(const fl_network *net, const fl_node *n, double p, const double defl[IH_MAX_STATION]);
/* Rates of the thermal states (K/s) into dth[nth], from v (with its T*, as fl_pressures): the
 * energy equation with wall heat transfer through the time constant (Pourmovahed and Otis 1990),
 * d(T*)/dt = (T_w (Vg / Vg0)^(gamma - 1) - T*) / tau. The gas temperature T (K) of each thermal node
 * into T (may be NULL; other nodes get T_w). */
void fl_thermal_rates(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], double *dth, double *T);
/* The thermal rows of the Jacobian (after fl_network_jacobian, which zeroed dr_ddefl): adds
 * d(d(T*)/dt)/d(T*, inventory) into J and the rows' derivatives by the deflections into dr_ddefl. */
void fl_thermal_jacobian(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], const fl_jac_map *m,
                         double *J, double dr_ddefl[][IH_MAX_STATION]);

#endif
