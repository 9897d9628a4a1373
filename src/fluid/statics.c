/* Fixed-body quasi-static and steady-flow evaluation of the network.
 * Invariants: with the paper's assumptions (incompressible oil, polytropic gas, no leakage), the
 * fluid of each static group is conserved, so the group's gas volume equals its container volume
 * minus its design oil volume; in steady flow the gas-holding nodes keep their static pressure and
 * every oil-only node balances its in- and outflow against its volume rate. */
#include "fluid/statics.h"

#include <math.h>
#include <string.h>

#include "fluid/valve.h"

int fl_static_pressures(const fl_network *net, const double defl[IH_NCORNER], double *p) {
    double cont[FL_MAX_NODES] = { 0 }, oil0[FL_MAX_NODES] = { 0 }, gas0[FL_MAX_NODES] = { 0 };
    double pd[FL_MAX_NODES] = { 0 };
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        cont[n->group] += fl_node_volume(n, defl);
        oil0[n->group] += n->oil0_m3;
        gas0[n->group] += n->Vg0_m3;
        pd[n->group] = n->p_design_Pa;
    }
    double pg[FL_MAX_NODES];
    for (int g = 0; g < net->ngroup; g++) {
        double Vg = cont[g] - oil0[g]; /* gas volume now */
        if (!(gas0[g] > 0.0) || !(Vg > 0.0)) return -1;
        /* every gas space of the group shares the pressure: p_abs (sum V)^n = const (polytropic) */
        pg[g] = (pd[g] + IH_PATM_PA) * pow(gas0[g] / Vg, net->fluid.gas_n) - IH_PATM_PA;
    }
    for (int i = 0; i < net->nnode; i++) p[i] = pg[net->node[i].group];
    return 0;
}

int fl_static_forces(const fl_network *net, const double defl[IH_NCORNER], double F[IH_NCORNER]) {
    double p[FL_MAX_NODES];
    if (fl_static_pressures(net, defl, p) != 0) return -1;
    for (int c = 0; c < IH_NCORNER; c++) F[c] = fl_strut_force(net, p, c);
    return 0;
}

/* Net inflow minus volume rate of each oil-only node (the steady-flow residual). */
static void flow_residual(const fl_network *net, const double *p, const double vel[IH_NCORNER], const int *oil,
                          double *r) {
    double Qin[FL_MAX_NODES] = { 0 };
    const ih_fluid_def *f = &net->fluid;
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        double dp = p[e->a] - p[e->b];
        double Q = e->kind == FL_EDGE_VALVE ? fl_valve_flow(&e->valve, dp, f->Cd, f->rho_kg_per_m3, f->dp_lam_Pa)
                                            : dp / e->R_Pa_s_per_m3;
        Qin[e->a] -= Q;
        Qin[e->b] += Q;
    }
    for (int i = 0; i < net->nnode; i++) {
        if (!oil[i]) continue;
        double dC = 0.0;
        for (int k = 0; k < net->node[i].nterm; k++) dC += net->node[i].term[k].a_m2 * vel[net->node[i].term[k].corner];
        r[i] = Qin[i] - dC;
    }
}

/* Solve the oil-only node pressures by Newton with a finite-difference Jacobian and step halving. */
static int solve_steady(const fl_network *net, const double vel[IH_NCORNER], const int *oil, double *p) {
    int idx[FL_MAX_NODES], m = 0;
    for (int i = 0; i < net->nnode; i++)
        if (oil[i]) idx[m++] = i;
    double r[FL_MAX_NODES], rt[FL_MAX_NODES], J[FL_MAX_NODES][FL_MAX_NODES + 1];
    for (int it = 0; it < 100; it++) {
        flow_residual(net, p, vel, oil, r);
        double norm = 0.0;
        for (int a = 0; a < m; a++) norm = fmax(norm, fabs(r[idx[a]]));
        if (norm < 1e-13) return 0;
        for (int b = 0; b < m; b++) {
            double h = 1.0 + 1e-6 * fabs(p[idx[b]]), save = p[idx[b]];
            p[idx[b]] = save + h;
            flow_residual(net, p, vel, oil, rt);
            p[idx[b]] = save;
            for (int a = 0; a < m; a++) J[a][b] = (rt[idx[a]] - r[idx[a]]) / h;
        }
        for (int a = 0; a < m; a++) J[a][m] = -r[idx[a]];
        for (int c = 0; c < m; c++) { /* Gaussian elimination with partial pivoting */
            int piv = c;
            for (int a = c + 1; a < m; a++)
                if (fabs(J[a][c]) > fabs(J[piv][c])) piv = a;
            if (fabs(J[piv][c]) < 1e-300) return -1;
            for (int b = 0; b <= m; b++) { double t = J[c][b]; J[c][b] = J[piv][b]; J[piv][b] = t; }
            for (int a = c + 1; a < m; a++) {
                double fct = J[a][c] / J[c][c];
                for (int b = c; b <= m; b++) J[a][b] -= fct * J[c][b];
            }
        }
        double dx[FL_MAX_NODES];
        for (int a = m - 1; a >= 0; a--) {
            double s = J[a][m];
            for (int b = a + 1; b < m; b++) s -= J[a][b] * dx[b];
            dx[a] = s / J[a][a];
        }
        double base[FL_MAX_NODES];
        memcpy(base, p, sizeof base);
        for (double lam = 1.0; lam > 1e-4; lam *= 0.5) {
            for (int a = 0; a < m; a++) p[idx[a]] = base[idx[a]] + lam * dx[a];
            flow_residual(net, p, vel, oil, rt);
            double nn = 0.0;
            for (int a = 0; a < m; a++) nn = fmax(nn, fabs(rt[idx[a]]));
            if (nn < norm) break;
        }
    }
    return -1;
}

int fl_damping_pressures(const fl_network *net, const double vel[IH_NCORNER], double *p) {
    double zero[IH_NCORNER] = { 0 };
    int oil[FL_MAX_NODES];
    if (fl_static_pressures(net, zero, p) != 0) return -1;
    for (int i = 0; i < net->nnode; i++) oil[i] = !(net->node[i].Vg0_m3 > 0.0);
    return solve_steady(net, vel, oil, p);
}

int fl_damping_forces(const fl_network *net, const double vel[IH_NCORNER], double Fd[IH_NCORNER]) {
    double zero[IH_NCORNER] = { 0 }, p[FL_MAX_NODES], ps[FL_MAX_NODES];
    if (fl_static_pressures(net, zero, ps) != 0 || fl_damping_pressures(net, vel, p) != 0) return -1;
    for (int c = 0; c < IH_NCORNER; c++) Fd[c] = fl_strut_force(net, p, c) - fl_strut_force(net, ps, c);
    return 0;
}
