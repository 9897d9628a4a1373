/* Fluid network assembly and evaluation (MODEL.md sections 2-3).
 * Invariants after fl_network_build: every chamber of every strut maps to exactly one node;
 * chamber 2 and gas 4 of a strut share a node; gas pipes merge the gas spaces they join into one
 * node (ideal pneumatic link), oil pipes and internal valves are edges; every node of a static
 * group has the same design pressure; node and edge counts fit the fixed arrays. */
#include "fluid/network.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fluid/valve.h"

static int uf_find(int *parent, int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

static int add_node(fl_network *net, const char *name, double C0, double Vg0, double p) {
    fl_node *n = &net->node[net->nnode];
    memset(n, 0, sizeof *n);
    snprintf(n->name, sizeof n->name, "%s", name);
    n->C0_m3 = C0;
    n->Vg0_m3 = Vg0;
    n->oil0_m3 = C0 - Vg0;
    n->p_design_Pa = p;
    return net->nnode++;
}

static void add_term(fl_node *n, int corner, double a) {
    n->term[n->nterm].corner = corner;
    n->term[n->nterm].a_m2 = a;
    n->nterm++;
}

/* Chambers of one strut: 1 (bore, oil), 2+4 (rod oil on the floating piston's gas), 3 (annulus). */
static void add_strut_nodes(fl_network *net, const ih_strut_def *s, int c) {
    char name[48];
    const char *cn = ih_corner_name[c];
    snprintf(name, sizeof name, "%s_1", cn);
    int n1 = add_node(net, name, s->V10_m3, 0.0, s->p0_Pa);
    add_term(&net->node[n1], c, -s->A1_m2); /* V1 = V10 - A1 defl */
    snprintf(name, sizeof name, "%s_2", cn);
    int n2 = add_node(net, name, s->V20_m3 + s->V40_m3, s->V40_m3, s->p0_Pa);
    snprintf(name, sizeof name, "%s_3", cn);
    int gas3 = s->type == IH_STRUT_A;
    int n3 = add_node(net, name, s->V30_m3, gas3 ? s->V30_m3 : 0.0, gas3 ? s->p3_Pa : s->p0_Pa);
    add_term(&net->node[n3], c, +s->A3_m2); /* V3 = V30 + A3 defl */
    net->chamber[c][1] = n1;
    net->chamber[c][2] = net->chamber[c][4] = n2;
    net->chamber[c][3] = n3;
    net->A1[c] = s->A1_m2;
    net->A3[c] = s->A3_m2;
}

static int is_gas_port(const ih_strut_def *s, int port) {
    return port == 4 || (port == 3 && s->type == IH_STRUT_A);
}

/* Merge node j into node i (ideal pneumatic link). */
static int merge_nodes(fl_network *net, int i, int j, const ih_pipe_def *p, char *err, size_t errlen, int *line) {
    fl_node *a = &net->node[i], *b = &net->node[j];
    if (fabs(a->p_design_Pa - b->p_design_Pa) > 1e-9 * fabs(a->p_design_Pa)) {
        snprintf(err, errlen, "pipe %s.%d-%s.%d joins gas at %g Pa (%s) to gas at %g Pa (%s): an ideal gas link "
                 "needs the same static pressure on both sides (check p0_Pa / p3_Pa)",
                 ih_corner_name[p->corner_a], p->port_a, ih_corner_name[p->corner_b], p->port_b, a->p_design_Pa,
                 a->name, b->p_design_Pa, b->name);
        *line = p->line;
        return -1;
    }
    if (a->nterm + b->nterm > FL_MAX_TERMS) {
        snprintf(err, errlen, "too many chambers merged into node %s", a->name);
        *line = p->line;
        return -1;
    }
    char name[48];
    snprintf(name, sizeof name, "%s_%s", a->name, b->name);
    snprintf(a->name, sizeof a->name, "%s", name);
    a->C0_m3 += b->C0_m3;
    a->Vg0_m3 += b->Vg0_m3;
    a->oil0_m3 += b->oil0_m3;
    for (int k = 0; k < b->nterm; k++) a->term[a->nterm++] = b->term[k];
    return 0;
}

/* Apply the gas pipes: union the nodes, then compact the node array and remap chambers. */
static int apply_gas_merges(fl_network *net, const ih_suspension_def *def, char *err, size_t errlen, int *line) {
    int parent[FL_MAX_NODES];
    for (int i = 0; i < net->nnode; i++) parent[i] = i;
    for (int k = 0; k < def->npipe; k++) {
        const ih_pipe_def *p = &def->pipe[k];
        if (!is_gas_port(&def->strut[p->corner_a], p->port_a)) continue;
        int ra = uf_find(parent, net->chamber[p->corner_a][p->port_a]);
        int rb = uf_find(parent, net->chamber[p->corner_b][p->port_b]);
        if (ra == rb) continue;
        if (ra > rb) { int t = ra; ra = rb; rb = t; }
        if (merge_nodes(net, ra, rb, p, err, errlen, line) != 0) return -1;
        double vol = M_PI * 0.25 * p->diameter_m * p->diameter_m * p->length_m; /* pipe gas volume */
        net->node[ra].C0_m3 += vol;
        net->node[ra].Vg0_m3 += vol;
        parent[rb] = ra;
    }
    int remap[FL_MAX_NODES], m = 0;
    for (int i = 0; i < net->nnode; i++)
        if (uf_find(parent, i) == i) { net->node[m] = net->node[i]; remap[i] = m++; }
    for (int i = 0; i < net->nnode; i++) remap[i] = remap[uf_find(parent, i)];
    for (int c = 0; c < IH_NCORNER; c++)
        for (int k = 1; k <= 4; k++) net->chamber[c][k] = remap[net->chamber[c][k]];
    net->nnode = m;
    return 0;
}

static fl_edge *add_edge(fl_network *net, fl_edge_kind kind, int a, int b, const char *name) {
    fl_edge *e = &net->edge[net->nedge++];
    memset(e, 0, sizeof *e);
    e->kind = kind;
    e->a = a;
    e->b = b;
    e->q = -1;
    snprintf(e->name, sizeof e->name, "%s", name);
    return e;
}

static void add_oil_pipe(fl_network *net, const ih_pipe_def *p) {
    char name[48];
    snprintf(name, sizeof name, "%s_%d_%s_%d", ih_corner_name[p->corner_a], p->port_a, ih_corner_name[p->corner_b],
             p->port_b);
    fl_edge *e = add_edge(net, FL_EDGE_PIPE, net->chamber[p->corner_a][p->port_a],
                          net->chamber[p->corner_b][p->port_b], name);
    const ih_fluid_def *f = &net->fluid;
    double D = p->diameter_m, L = p->length_m;
    e->diameter_m = D;
    e->line = p->line;
    e->area_m2 = M_PI * 0.25 * D * D;
    e->R_Pa_s_per_m3 = 128.0 * f->mu_Pa_s * L / (M_PI * pow(D, 4)); /* Hagen-Poiseuille */
    if (p->inertance) {
        e->I_kg_per_m4 = f->rho_kg_per_m3 * L / e->area_m2;
        e->q = net->nq++;
    }
    /* the pipe's oil volume is lumped half into each end node */
    double half = 0.5 * e->area_m2 * L;
    net->node[e->a].C0_m3 += half;
    net->node[e->a].oil0_m3 += half;
    net->node[e->b].C0_m3 += half;
    net->node[e->b].oil0_m3 += half;
}

static void add_edges(fl_network *net, const ih_suspension_def *def) {
    char name[48];
    for (int c = 0; c < IH_NCORNER; c++) {
        const ih_strut_def *s = &def->strut[c];
        snprintf(name, sizeof name, "%s_a12", ih_corner_name[c]);
        add_edge(net, FL_EDGE_VALVE, net->chamber[c][1], net->chamber[c][2], name)->valve = s->a12;
        if (s->type == IH_STRUT_B && !net->port3_piped[c]) {
            snprintf(name, sizeof name, "%s_a13", ih_corner_name[c]);
            add_edge(net, FL_EDGE_VALVE, net->chamber[c][1], net->chamber[c][3], name)->valve = s->a13;
        }
    }
    for (int k = 0; k < def->npipe; k++)
        if (!is_gas_port(&def->strut[def->pipe[k].corner_a], def->pipe[k].port_a)) add_oil_pipe(net, &def->pipe[k]);
}

/* Static groups: nodes joined by any open edge share one pressure at rest (MODEL.md 7). */
static int find_groups(fl_network *net, char *err, size_t errlen, int *line) {
    int parent[FL_MAX_NODES];
    for (int i = 0; i < net->nnode; i++) parent[i] = i;
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        double pa = net->node[e->a].p_design_Pa, pb = net->node[e->b].p_design_Pa;
        if (fabs(pa - pb) > 1e-9 * fabs(pa)) {
            snprintf(err, errlen, "%s joins %s (%g Pa) and %s (%g Pa): chambers that share a static pressure need "
                     "the same design pressure (check p0_Pa / p3_Pa of the struts)", e->name, net->node[e->a].name, pa,
                     net->node[e->b].name, pb);
            *line = e->line;
            return -1;
        }
        int ra = uf_find(parent, e->a), rb = uf_find(parent, e->b);
        if (ra != rb) parent[rb > ra ? rb : ra] = rb > ra ? ra : rb;
    }
    int id[FL_MAX_NODES];
    net->ngroup = 0;
    for (int i = 0; i < net->nnode; i++) id[i] = -1;
    for (int i = 0; i < net->nnode; i++) {
        int r = uf_find(parent, i);
        if (id[r] < 0) id[r] = net->ngroup++;
        net->node[i].group = id[r];
    }
    return 0;
}

int fl_network_build(const ih_suspension_def *def, fl_network *net, char *err, size_t errlen, int *line) {
    memset(net, 0, sizeof *net);
    net->fluid = def->fluid;
    *line = 0;
    for (int k = 0; k < def->npipe; k++) {
        const ih_pipe_def *p = &def->pipe[k];
        if (p->port_a == 3) net->port3_piped[p->corner_a] = 1;
        if (p->port_b == 3) net->port3_piped[p->corner_b] = 1;
    }
    for (int c = 0; c < IH_NCORNER; c++) add_strut_nodes(net, &def->strut[c], c);
    if (apply_gas_merges(net, def, err, errlen, line) != 0) return -1;
    add_edges(net, def);
    return find_groups(net, err, errlen, line);
}

double fl_node_volume(const fl_node *n, const double defl[IH_NCORNER]) {
    double v = n->C0_m3;
    for (int k = 0; k < n->nterm; k++) v += n->term[k].a_m2 * defl[n->term[k].corner];
    return v;
}

/* Polytropic gas: p_abs V^n = const, referenced to the design state (MODEL.md 3). */
double fl_gas_volume(const fl_network *net, const fl_node *n, double p) {
    double pabs = p + IH_PATM_PA;
    if (!(pabs > 1.0)) return -1.0;
    return n->Vg0_m3 * pow((n->p_design_Pa + IH_PATM_PA) / pabs, 1.0 / net->fluid.gas_n);
}

double fl_strut_force(const fl_network *net, const double *p, int c) {
    return p[net->chamber[c][1]] * net->A1[c] - p[net->chamber[c][3]] * net->A3[c];
}

static double edge_flow(const fl_network *net, const fl_edge *e, const double *p, const double *q, fl_diag *diag) {
    const ih_fluid_def *f = &net->fluid;
    double dp = p[e->a] - p[e->b];
    if (e->kind == FL_EDGE_VALVE) return fl_valve_flow(&e->valve, dp, f->Cd, f->rho_kg_per_m3, f->dp_lam_Pa);
    double Q = e->q >= 0 ? q[e->q] : dp / e->R_Pa_s_per_m3;
    double re = f->rho_kg_per_m3 * fabs(Q) / e->area_m2 * e->diameter_m / f->mu_Pa_s;
    if (diag && re > diag->pipe_re_max) diag->pipe_re_max = re;
    return Q;
}

/* Cavitation floor of oil nodes (MODEL.md 3, "Floors"). The state of an oil-only node is its
 * liquid pressure p_s, linear in the oil's volume strain (C dp_s/dt = beta (Q_in - dV/dt) always);
 * the chamber's pressure is p = p_cav + w ln(1 + exp((p_s - p_cav) / w)), a smooth maximum of p_s
 * and the vapour pressure. Below the floor the chamber holds a vapour void of volume
 * (p - p_s) V / beta at p_cav; inflow refills it before the pressure builds again. Because the
 * state keeps the liquid's compliance, an integration step that overshoots is corrected at the
 * liquid's rate (a compliance raised near the floor would instead hold such an error). */
#define FL_CAV_BLEND_PA 5.0e3

static double floor_pressure(double ps, double pcav) {
    double x = (ps - pcav) / FL_CAV_BLEND_PA;
    if (x > 40.0) return ps; /* exp(-40) w is 2e-14 Pa */
    return pcav + FL_CAV_BLEND_PA * (x > 0.0 ? x + log1p(exp(-x)) : log1p(exp(x)));
}

void fl_pressures(const fl_network *net, const double *ps, double *p) {
    for (int i = 0; i < net->nnode; i++)
        p[i] = net->node[i].Vg0_m3 > 0.0 ? ps[i] : floor_pressure(ps[i], net->fluid.p_cav_Pa);
}

/* Capacitance dV/dp of a node (m^3/Pa): oil compressibility plus gas polytropic compliance; for an
 * oil-only node, of its liquid pressure state (see floor_pressure). */
static double node_capacitance(const fl_network *net, const fl_node *n, double p, double C, double Vg, fl_diag *diag) {
    const ih_fluid_def *f = &net->fluid;
    if (n->Vg0_m3 > 0.0) return n->oil0_m3 / f->beta_Pa + Vg / (f->gas_n * (p + IH_PATM_PA));
    if (diag && p < f->p_cav_Pa + 4.0 * FL_CAV_BLEND_PA) diag->cavitation = 1;
    return C / f->beta_Pa;
}

int fl_network_rates(const fl_network *net, const double *p, const double *q, const double defl[IH_NCORNER],
                     const double ddefl[IH_NCORNER], double *dp, double *dq, fl_diag *diag) {
    double Qin[FL_MAX_NODES] = { 0 };
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        double Q = edge_flow(net, e, p, q, diag);
        Qin[e->a] -= Q;
        Qin[e->b] += Q;
        if (e->q >= 0) dq[e->q] = (p[e->a] - p[e->b] - e->R_Pa_s_per_m3 * q[e->q]) / e->I_kg_per_m4;
    }
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        double dC = 0.0;
        for (int k = 0; k < n->nterm; k++) dC += n->term[k].a_m2 * ddefl[n->term[k].corner];
        double Vg = 0.0;
        if (n->Vg0_m3 > 0.0 && (Vg = fl_gas_volume(net, n, p[i])) < 0.0) return 1;
        double cap = node_capacitance(net, n, p[i], fl_node_volume(n, defl), Vg, diag);
        dp[i] = (Qin[i] - dC) / cap; /* chamber balance: C_p dp/dt = Q_in - dV/dt */
    }
    return 0;
}

/* d p / d p_s of floor_pressure: the logistic function of the same argument. */
static double floor_slope(double ps, double pcav) {
    double x = (ps - pcav) / FL_CAV_BLEND_PA;
    if (x > 40.0) return 1.0;
    return x > 0.0 ? 1.0 / (1.0 + exp(-x)) : exp(x) / (1.0 + exp(x));
}

void fl_pressures_slope(const fl_network *net, const double *ps, double *dp) {
    for (int i = 0; i < net->nnode; i++)
        dp[i] = net->node[i].Vg0_m3 > 0.0 ? 1.0 : floor_slope(ps[i], net->fluid.p_cav_Pa);
}

/* Small-signal conductance dQ/d(pa - pb) of an edge without a flow state (m^3/(s Pa)). */
static double edge_conductance(const fl_network *net, const fl_edge *e, const double *p) {
    const ih_fluid_def *f = &net->fluid;
    if (e->kind == FL_EDGE_VALVE)
        return fl_valve_conductance(&e->valve, p[e->a] - p[e->b], f->Cd, f->rho_kg_per_m3, f->dp_lam_Pa);
    return 1.0 / e->R_Pa_s_per_m3; /* laminar pipe */
}

/* dp_i/dt = (Q_in,i - dV_i/dt) / cap_i differentiated term by term (chain rule through the
 * cavitation floor p(p_s)): flows through the edges' conductances, the volume rate through the
 * deflection rates, the capacitance through p (gas: Vg/(n P) ~ P^(-1/n-1)) and the container
 * volume (oil: C/beta). */
/* Node i's own terms, at its pressure rate dp_i (from fl_network_rates): through the volume
 * rate (deflection rates), the oil capacitance C/beta (deflections) and the gas capacitance (its
 * pressure). Its capacitance out. */
static int node_terms(const fl_network *net, int i, const double *p, double rate, const double defl[IH_NCORNER],
                      const fl_jac_map *m, double *J, double *cap, double dp_ddefl[IH_NCORNER],
                      double dp_dddefl[IH_NCORNER]) {
    const ih_fluid_def *f = &net->fluid;
    const fl_node *n = &net->node[i];
    double Vg = 0.0;
    if (n->Vg0_m3 > 0.0 && (Vg = fl_gas_volume(net, n, p[i])) < 0.0) return 1;
    *cap = node_capacitance(net, n, p[i], fl_node_volume(n, defl), Vg, NULL);
    for (int c = 0; c < IH_NCORNER; c++) dp_ddefl[c] = dp_dddefl[c] = 0.0;
    for (int k = 0; k < n->nterm; k++) {
        int c = n->term[k].corner;
        dp_dddefl[c] -= n->term[k].a_m2 / *cap;
        if (n->Vg0_m3 <= 0.0) dp_ddefl[c] -= rate * (n->term[k].a_m2 / f->beta_Pa) / *cap;
    }
    if (n->Vg0_m3 > 0.0) { /* d cap / d p = -(1/n + 1) Vg / (n P^2) */
        double P = p[i] + IH_PATM_PA, dcap = -(1.0 / f->gas_n + 1.0) * Vg / (f->gas_n * P * P);
        J[m->rp + i + (m->rp + i) * m->ld] -= rate * dcap / *cap;
    }
    return 0;
}

/* Edge k's terms: a flow state's rows and columns (dq/dt = (pa - pb - R q) / I), or the edge's
 * conductance between its two nodes. */
static void edge_terms(const fl_network *net, int k, const double *p, const double *dps, const double *cap,
                       const fl_jac_map *m, double *J) {
    const fl_edge *e = &net->edge[k];
    if (e->q >= 0) {
        int cq = m->rq + e->q;
        J[m->rp + e->a + cq * m->ld] -= 1.0 / cap[e->a];
        J[m->rp + e->b + cq * m->ld] += 1.0 / cap[e->b];
        J[cq + (m->rp + e->a) * m->ld] += dps[e->a] / e->I_kg_per_m4;
        J[cq + (m->rp + e->b) * m->ld] -= dps[e->b] / e->I_kg_per_m4;
        J[cq + cq * m->ld] -= e->R_Pa_s_per_m3 / e->I_kg_per_m4;
        return;
    }
    double G = edge_conductance(net, e, p);
    int ca = m->rp + e->a, cb = m->rp + e->b;
    J[ca + ca * m->ld] -= G * dps[e->a] / cap[e->a];
    J[ca + cb * m->ld] += G * dps[e->b] / cap[e->a];
    J[cb + ca * m->ld] += G * dps[e->a] / cap[e->b];
    J[cb + cb * m->ld] -= G * dps[e->b] / cap[e->b];
}

int fl_network_jacobian(const fl_network *net, const double *ps, const double *p, const double *dp,
                        const double defl[IH_NCORNER], const fl_jac_map *m, double *J, double dp_ddefl[][IH_NCORNER],
                        double dp_dddefl[][IH_NCORNER]) {
    double dps[FL_MAX_NODES], cap[FL_MAX_NODES];
    fl_pressures_slope(net, ps, dps);
    for (int i = 0; i < net->nnode; i++)
        if (node_terms(net, i, p, dp[i], defl, m, J, &cap[i], dp_ddefl[i], dp_dddefl[i]) != 0) return 1;
    for (int k = 0; k < net->nedge; k++) edge_terms(net, k, p, dps, cap, m, J);
    return 0;
}

double fl_node_inventory(const fl_network *net, const fl_node *n, double p, const double defl[IH_NCORNER]) {
    double C = fl_node_volume(n, defl);
    if (n->Vg0_m3 > 0.0) return C - fl_gas_volume(net, n, p);
    return C * (1.0 + (p - n->p_design_Pa) / net->fluid.beta_Pa);
}
