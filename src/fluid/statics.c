/* Fixed-body quasi-static and steady-flow evaluation of the network.
 * Invariants: with the paper's assumptions (incompressible oil, polytropic gas, no leakage), the
 * fluid of each static group is conserved, so the group's gas volume equals its container volume
 * minus its design oil volume; in steady flow the gas-holding nodes keep their static pressure and
 * every oil-only node balances its in- and outflow against its volume rate (solved by KINSOL). */
#include "fluid/statics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/pipe.h"
#include "fluid/valve.h"
#include "core/nlsolve.h"

int fl_static_pressures(const fl_network *net, const double defl[IH_MAX_STATION], double *p) {
    double cont[FL_MAX_NODES] = { 0 }, oil0[FL_MAX_NODES] = { 0 }, gas0[FL_MAX_NODES] = { 0 };
    double pd[FL_MAX_NODES] = { 0 };
    int real[FL_MAX_NODES] = { 0 };
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        cont[n->group] += fl_node_volume(n, defl);
        oil0[n->group] += n->oil0_m3;
        gas0[n->group] += n->Vg0_m3;
        pd[n->group] = n->p_design_Pa;
        if (n->Vg0_m3 > 0.0 && n->eos == IH_EOS_NITROGEN) real[n->group] = 1;
    }
    double pg[FL_MAX_NODES];
    for (int g = 0; g < net->ngroup; g++) {
        double Vg = cont[g] - oil0[g]; /* gas volume now */
        if (!(gas0[g] > 0.0) || !(Vg > 0.0)) return -1;
        /* every gas space of the group shares the pressure: p_abs (sum V)^n = const (polytropic) */
        pg[g] = (pd[g] + IH_PATM_PA) * pow(gas0[g] / Vg, net->fluid.gas_n) - IH_PATM_PA;
        if (!real[g]) continue;
        /* a real gas in the group: sum of the gas spaces' volumes at p (fl_gas_volume) = Vg, by
         * Newton from the ideal gas's pressure */
        int ok = 0;
        for (int it = 0; it < 60 && !ok; it++) {
            double S = -Vg, dS = 0.0;
            for (int i = 0; i < net->nnode; i++) {
                const fl_node *n = &net->node[i];
                if (n->group != g || !(n->Vg0_m3 > 0.0)) continue;
                double dV = 0.0, V = fl_gas_volume_slope(net, n, pg[g], &dV);
                if (!(V > 0.0)) return -1;
                S += V;
                dS += dV;
            }
            if (!(dS < 0.0)) return -1;
            double step = S / dS; /* dp = -S / dS */
            double pabs = pg[g] + IH_PATM_PA;
            if (step > 0.5 * pabs) step = 0.5 * pabs;
            pg[g] -= step;
            ok = fabs(step) <= 1e-13 * pabs;
        }
        if (!ok) return -1;
    }
    for (int i = 0; i < net->nnode; i++) p[i] = pg[net->node[i].group];
    return 0;
}

int fl_static_forces(const fl_network *net, const double defl[IH_MAX_STATION], double F[IH_MAX_STATION]) {
    double p[FL_MAX_NODES];
    if (fl_static_pressures(net, defl, p) != 0) return -1;
    for (int c = 0; c < net->nstrut; c++) F[c] = fl_strut_force(net, p, c);
    return 0;
}

/* Net inflow minus volume rate of each oil-only node (the steady-flow residual), and with J
 * (m x m over the oil nodes idx, column-major; may be NULL) its derivatives by their pressures
 * through the edges' conductances. */
static void flow_residual(const fl_network *net, const double *p, const double vel[IH_MAX_STATION], const int *idx, int m,
                          double *r, double *J) {
    double Qin[FL_MAX_NODES] = { 0 };
    int pos[FL_MAX_NODES];
    const ih_fluid_def *f = &net->fluid;
    for (int i = 0; i < net->nnode; i++) pos[i] = -1;
    for (int a = 0; a < m; a++) pos[idx[a]] = a;
    if (J) memset(J, 0, sizeof(double) * (size_t)m * (size_t)m);
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        double dp = p[e->a] - p[e->b];
        int val = e->kind == FL_EDGE_VALVE;
        double G, Q = val ? fl_valve_flow(&e->valve, f, dp) : fl_pipe_flow(f, e->length_m, e->diameter_m, dp, &G);
        Qin[e->a] -= Q;
        Qin[e->b] += Q;
        if (!J) continue;
        if (val) G = fl_valve_conductance(&e->valve, f, dp);
        int ia = pos[e->a], ib = pos[e->b];
        if (ia >= 0) { J[ia + ia * m] -= G; if (ib >= 0) J[ia + ib * m] += G; }
        if (ib >= 0) { J[ib + ib * m] -= G; if (ia >= 0) J[ib + ia * m] += G; }
    }
    for (int a = 0; a < m; a++) {
        const fl_node *n = &net->node[idx[a]];
        double dC = 0.0;
        for (int k = 0; k < n->nterm; k++) dC += n->term[k].a_m2 * vel[n->term[k].corner];
        r[a] = Qin[idx[a]] - dC;
    }
}

typedef struct { const fl_network *net; const double *vel; const int *idx; int m; double *p; } steady_ctx;

static void load_unknowns(steady_ctx *c, const double *u) {
    for (int a = 0; a < c->m; a++) c->p[c->idx[a]] = u[a];
}

static int steady_res(void *user, const double *u, double *r) {
    steady_ctx *c = user;
    load_unknowns(c, u);
    flow_residual(c->net, c->p, c->vel, c->idx, c->m, r, NULL);
    return 0;
}

static int steady_jac(void *user, const double *u, double *J) {
    steady_ctx *c = user;
    double r[FL_MAX_NODES];
    load_unknowns(c, u);
    flow_residual(c->net, c->p, c->vel, c->idx, c->m, r, J);
    return 0;
}

/* Solve the oil-only node pressures of the steady flow by KINSOL (core_nlsolve: Newton with line
 * search, the conductances as the analytic Jacobian). The residual is scaled by the largest
 * volume rate. */
static int solve_steady(const fl_network *net, const double vel[IH_MAX_STATION], const int *oil, double *p) {
    int idx[FL_MAX_NODES], m = 0;
    for (int i = 0; i < net->nnode; i++)
        if (oil[i]) idx[m++] = i;
    if (m == 0) return 0;
    double qs = 0.0, u[FL_MAX_NODES];
    for (int i = 0; i < net->nnode; i++)
        for (int k = 0; k < net->node[i].nterm; k++) qs = fmax(qs, fabs(net->node[i].term[k].a_m2 * vel[net->node[i].term[k].corner]));
    steady_ctx c = { net, vel, idx, m, p };
    core_nlsolve_def d = core_nlsolve_default_def();
    d.u_scale = 1.0 / (fabs(p[idx[0]]) + IH_PATM_PA);
    d.f_scale = 1.0 / (qs > 0.0 ? qs : 1e-9);
    d.jac = steady_jac;
    for (int a = 0; a < m; a++) u[a] = p[idx[a]];
    if (core_nlsolve(m, steady_res, &c, u, &d) != 0) return -1;
    load_unknowns(&c, u);
    return 0;
}

int fl_damping_pressures(const fl_network *net, const double vel[IH_MAX_STATION], double *p) {
    double zero[IH_MAX_STATION] = { 0 };
    int oil[FL_MAX_NODES];
    if (fl_static_pressures(net, zero, p) != 0) return -1;
    for (int i = 0; i < net->nnode; i++) oil[i] = !(net->node[i].Vg0_m3 > 0.0);
    return solve_steady(net, vel, oil, p);
}

int fl_damping_forces(const fl_network *net, const double vel[IH_MAX_STATION], double Fd[IH_MAX_STATION]) {
    double zero[IH_MAX_STATION] = { 0 }, p[FL_MAX_NODES], ps[FL_MAX_NODES];
    if (fl_static_pressures(net, zero, ps) != 0 || fl_damping_pressures(net, vel, p) != 0) return -1;
    for (int c = 0; c < net->nstrut; c++) Fd[c] = fl_strut_force(net, p, c) - fl_strut_force(net, ps, c);
    return 0;
}
