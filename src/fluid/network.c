/* Fluid network assembly and evaluation (MODEL.md sections 2-3).
 * Invariants after fl_network_build: every chamber of every strut maps to exactly one node;
 * chamber 2 and gas 4 of a strut share a node; gas pipes merge the gas spaces they join into one
 * node (ideal pneumatic link), as an open a13 passage merges bore and annulus; oil pipes and the
 * internal valves are edges; every node of a static
 * group has the same design pressure; node and edge counts fit the fixed arrays. */
#include "fluid/network.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fluid/n2.h"
#include "fluid/pipe.h"
#include "fluid/valve.h"

/* Station c's name ("fl" .. "rr" for two axles), for node and edge names and messages. */
#define STATION_NAME(c) ih_station_name(net->nstrut / 2, (c))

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
    n->th = -1;
    return net->nnode++;
}

static void add_term(fl_node *n, int corner, double a) {
    n->term[n->nterm].corner = corner;
    n->term[n->nterm].a_m2 = a;
    n->nterm++;
}

/* A thermal gas space of volume Vg0 and time constant tau. Merged spaces (gas pipes) add their heat
 * capacities m c_v (proportional to Vg0: one charge pressure and temperature) and their wall
 * conductances h A = m c_v / tau, so the merged tau = sum Vg0 / sum (Vg0 / tau). */
static void set_thermal(fl_node *n, double Vg0, double tau) {
    n->thermal = 1;
    n->Vth_m3 = Vg0;
    n->Vth_per_tau = Vg0 / tau;
    n->tau_s = tau;
}

/* Chambers of one strut: 1 (bore, oil), 2+4 (rod oil on the floating piston's gas), 3 (annulus). */
static void add_strut_nodes(fl_network *net, const ih_strut_def *s, int c) {
    char name[48];
    const char *cn = STATION_NAME(c);
    snprintf(name, sizeof name, "%s_1", cn);
    int n1 = add_node(net, name, s->V10_m3, 0.0, s->p0_Pa);
    add_term(&net->node[n1], c, -s->A1_m2); /* V1 = V10 - A1 defl */
    snprintf(name, sizeof name, "%s_2", cn);
    int n2 = add_node(net, name, s->V20_m3 + s->V40_m3, s->V40_m3, s->p0_Pa);
    snprintf(name, sizeof name, "%s_3", cn);
    int gas3 = s->type == IH_STRUT_A;
    /* chamber 3's static pressure: the annulus gas's p3 (A); for B the strut's p0, or p3 where given
     * (port 3 piped into another circuit, charged to its own pressure) */
    int n3 = add_node(net, name, s->V30_m3, gas3 ? s->V30_m3 : 0.0, gas3 || s->p3_Pa > 0 ? s->p3_Pa : s->p0_Pa);
    add_term(&net->node[n3], c, +s->A3_m2); /* V3 = V30 + A3 defl */
    if (s->gas4_model == IH_GAS_THERMAL) set_thermal(&net->node[n2], s->V40_m3, s->gas4_tau_s);
    if (gas3 && s->gas3_model == IH_GAS_THERMAL) set_thermal(&net->node[n3], s->V30_m3, s->gas3_tau_s);
    net->node[n2].eos = s->gas4_eos;
    net->node[n3].eos = gas3 ? s->gas3_eos : IH_EOS_IDEAL;
    net->chamber[c][1] = n1;
    net->chamber[c][2] = net->chamber[c][4] = n2;
    net->chamber[c][3] = n3;
    net->A1[c] = s->A1_m2;
    net->A3[c] = s->A3_m2;
}

static int is_gas_port(const ih_strut_def *s, int port) {
    return port == 4 || (port == 3 && s->type == IH_STRUT_A);
}

/* Merge node j into node i: an ideal pneumatic link or an open passage, so both must hold the same
 * static pressure. what names the link for messages, line its line in the file (0: none). */
static int merge_nodes(fl_network *net, int i, int j, const char *what, int wline, char *err, size_t errlen, int *line) {
    fl_node *a = &net->node[i], *b = &net->node[j];
    if (fabs(a->p_design_Pa - b->p_design_Pa) > 1e-9 * fabs(a->p_design_Pa)) {
        snprintf(err, errlen, "%s joins %s at %g Pa to %s at %g Pa: an ideal link needs the same static pressure on "
                 "both sides (check p0_Pa / p3_Pa)", what, a->name, a->p_design_Pa, b->name, b->p_design_Pa);
        *line = wline;
        return -1;
    }
    if (a->thermal != b->thermal) {
        snprintf(err, errlen, "%s joins %s (gas model %s) to %s (gas model %s): gas spaces joined by an ideal link "
                 "need the same gas*_model", what, a->name, a->thermal ? "thermal" : "polytropic", b->name,
                 b->thermal ? "thermal" : "polytropic");
        *line = wline;
        return -1;
    }
    if (a->Vg0_m3 > 0.0 && b->Vg0_m3 > 0.0 && a->eos != b->eos) {
        snprintf(err, errlen, "%s joins %s (gas eos %s) to %s (gas eos %s): gas spaces joined by an ideal link "
                 "need the same gas*_eos", what, a->name, a->eos ? "nitrogen" : "ideal", b->name, b->eos ? "nitrogen" : "ideal");
        *line = wline;
        return -1;
    }
    if (!(a->Vg0_m3 > 0.0)) a->eos = b->eos; /* an oil node merged with a gas space takes the gas's */
    if (a->nterm + b->nterm > FL_MAX_TERMS) {
        snprintf(err, errlen, "too many chambers merged into node %s", a->name);
        *line = wline;
        return -1;
    }
    char name[96];
    snprintf(name, sizeof name, "%s_%s", a->name, b->name);
    snprintf(a->name, sizeof a->name, "%s", name);
    a->C0_m3 += b->C0_m3;
    a->Vg0_m3 += b->Vg0_m3;
    a->oil0_m3 += b->oil0_m3;
    if (a->thermal) {
        a->Vth_m3 += b->Vth_m3;
        a->Vth_per_tau += b->Vth_per_tau;
        a->tau_s = a->Vth_m3 / a->Vth_per_tau;
    }
    for (int k = 0; k < b->nterm; k++) a->term[a->nterm++] = b->term[k];
    return 0;
}

/* a13 of a strut B whose port 3 is unpiped: an open passage (no a13 areas given; the paper's Eq.
 * 19 neglects its loss) makes bore and annulus one oil space; with areas it is the restriction
 * of Eq. 4, an edge. */
static int a13_open(const ih_strut_def *s) {
    return s->a13.bleed_m2 <= 0.0 && s->a13.comp_m2 <= 0.0 && s->a13.reb_m2 <= 0.0;
}

static int join(fl_network *net, int *parent, int x, int y, const char *what, int wline, char *err, size_t errlen,
                int *line) {
    int ra = uf_find(parent, x), rb = uf_find(parent, y);
    if (ra == rb) return 0;
    if (ra > rb) { int t = ra; ra = rb; rb = t; }
    if (merge_nodes(net, ra, rb, what, wline, err, errlen, line) != 0) return -1;
    parent[rb] = ra;
    return ra;
}

/* Apply the ideal links (gas pipes, open a13 passages): union the nodes, then compact the node
 * array and remap chambers. */
static int apply_merges(fl_network *net, const def_suspension *def, char *err, size_t errlen, int *line) {
    int parent[FL_MAX_NODES];
    char what[64];
    for (int i = 0; i < net->nnode; i++) parent[i] = i;
    for (int c = 0; c < net->nstrut; c++) {
        if (def->strut[c].type != IH_STRUT_B || net->port3_piped[c] || !a13_open(&def->strut[c])) continue;
        snprintf(what, sizeof what, "the open a13 passage of strut %s", STATION_NAME(c));
        if (join(net, parent, net->chamber[c][1], net->chamber[c][3], what, 0, err, errlen, line) < 0) return -1;
    }
    for (int k = 0; k < def->npipe; k++) {
        const ih_pipe_def *p = &def->pipe[k];
        if (!is_gas_port(&def->strut[p->corner_a], p->port_a)) continue;
        snprintf(what, sizeof what, "pipe %s.%d-%s.%d", STATION_NAME(p->corner_a), p->port_a,
                 STATION_NAME(p->corner_b), p->port_b);
        int r = join(net, parent, net->chamber[p->corner_a][p->port_a], net->chamber[p->corner_b][p->port_b], what,
                     p->line, err, errlen, line);
        if (r < 0) return -1;
        if (r == 0) continue;
        double vol = M_PI * 0.25 * p->diameter_m * p->diameter_m * p->length_m; /* pipe gas volume */
        net->node[r].C0_m3 += vol;
        net->node[r].Vg0_m3 += vol;
    }
    int remap[FL_MAX_NODES], m = 0;
    for (int i = 0; i < net->nnode; i++)
        if (uf_find(parent, i) == i) { net->node[m] = net->node[i]; remap[i] = m++; }
    for (int i = 0; i < net->nnode; i++) remap[i] = remap[uf_find(parent, i)];
    for (int c = 0; c < net->nstrut; c++)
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
    snprintf(name, sizeof name, "%s_%d_%s_%d", STATION_NAME(p->corner_a), p->port_a, STATION_NAME(p->corner_b),
             p->port_b);
    fl_edge *e = add_edge(net, FL_EDGE_PIPE, net->chamber[p->corner_a][p->port_a],
                          net->chamber[p->corner_b][p->port_b], name);
    const ih_fluid_def *f = &net->fluid;
    double D = p->diameter_m, L = p->length_m;
    e->diameter_m = D;
    e->line = p->line;
    e->area_m2 = M_PI * 0.25 * D * D;
    e->length_m = L;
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

static void add_edges(fl_network *net, const def_suspension *def) {
    char name[48];
    for (int c = 0; c < net->nstrut; c++) {
        const ih_strut_def *s = &def->strut[c];
        snprintf(name, sizeof name, "%s_a12", STATION_NAME(c));
        add_edge(net, FL_EDGE_VALVE, net->chamber[c][1], net->chamber[c][2], name)->valve = s->a12;
        if (s->type == IH_STRUT_B && !net->port3_piped[c] && !a13_open(s)) {
            snprintf(name, sizeof name, "%s_a13", STATION_NAME(c));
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

int fl_network_build(const def_suspension *def, fl_network *net, char *err, size_t errlen, int *line) {
    memset(net, 0, sizeof *net);
    net->fluid = def->fluid;
    net->nstrut = def->nstrut;
    *line = 0;
    for (int k = 0; k < def->npipe; k++) {
        const ih_pipe_def *p = &def->pipe[k];
        if (p->port_a == 3) net->port3_piped[p->corner_a] = 1;
        if (p->port_b == 3) net->port3_piped[p->corner_b] = 1;
    }
    for (int c = 0; c < net->nstrut; c++) add_strut_nodes(net, &def->strut[c], c);
    if (apply_merges(net, def, err, errlen, line) != 0) return -1;
    add_edges(net, def);
    for (int i = 0; i < net->nnode; i++) { /* real gas: the amount from the design state */
        fl_node *n = &net->node[i];
        if (!(n->Vg0_m3 > 0.0) || n->eos != IH_EOS_NITROGEN) continue;
        net->n2++;
        n->rho_d = fl_n2_density(n->p_design_Pa + IH_PATM_PA, net->fluid.gas_T_K);
        if (!(n->rho_d > 0.0)) {
            snprintf(err, errlen, "gas space %s: no nitrogen density at %g Pa, %g K (gas*_eos = nitrogen)", n->name,
                     n->p_design_Pa + IH_PATM_PA, net->fluid.gas_T_K);
            return -1;
        }
    }
    for (int i = 0; i < net->nnode; i++) /* thermal states after the flow states */
        if (net->node[i].thermal) net->node[i].th = net->nth++;
    return find_groups(net, err, errlen, line);
}

double fl_node_volume(const fl_node *n, const double defl[IH_MAX_STATION]) {
    double v = n->C0_m3;
    for (int k = 0; k < n->nterm; k++) v += n->term[k].a_m2 * defl[n->term[k].corner];
    return v;
}

double fl_node_dC(const fl_node *n, int c) {
    double a = 0.0;
    for (int k = 0; k < n->nterm; k++)
        if (n->term[k].corner == c) a += n->term[k].a_m2;
    return a;
}

/* Real nitrogen gas law of node n (docs/MODEL.md, Real nitrogen) at gas volume Vg along the
 * temperature path T = T0 (Vg0 / Vg)^(g - 1): g = gas_n, T0 = T_w for the polytropic law (g = 1:
 * isothermal), g = gamma, T0 = T* for the thermal law. Amount N = rho_d Vg0, rho = N / Vg;
 * p_abs = p(rho, T) (fluid/n2.h). By the chain rule, d p_abs / d Vg = -(rho dp/drho + (g - 1) T
 * dp/dT) / Vg, and d p_abs / d T0 = (T dp/dT) / T0. Returns p_abs; *dVg = -d p_abs / d Vg (the
 * slope by the inventory), *dT0 = d p_abs / d T0 (either may be NULL). */
static double real_gas_pressure(const fl_node *n, double Vg, double g, double T0, double *dVg, double *dT0) {
    double r = n->Vg0_m3 / Vg, T = g == 1.0 ? T0 : T0 * pow(r, g - 1.0), rdp, Tdp;
    double P = fl_n2_pressure(n->rho_d * r, T, &rdp, &Tdp);
    if (dVg) *dVg = (rdp + (g - 1.0) * Tdp) / Vg;
    if (dT0) *dT0 = Tdp / T0;
    return P;
}

/* Gas volume of real-gas node n at absolute pressure pabs on the path (g, T0) of real_gas_pressure:
 * Newton on p_abs(Vg) = pabs from the ideal gas's volume; -1 if none. */
static double real_gas_volume(const fl_node *n, double pabs, double g, double T0) {
    double Vg = n->Vg0_m3 * pow((n->p_design_Pa + IH_PATM_PA) / pabs, 1.0 / g);
    for (int it = 0; it < 60; it++) {
        double sl, f = real_gas_pressure(n, Vg, g, T0, &sl, NULL) - pabs;
        if (!(sl > 0.0)) return -1.0;
        double step = f / sl; /* d Vg = (p_abs(Vg) - pabs) / (-d p_abs / d Vg) */
        if (step < -0.5 * Vg) step = -0.5 * Vg;
        Vg += step;
        if (fabs(step) <= 1e-14 * Vg) return Vg;
    }
    return -1.0;
}

/* Polytropic gas: p_abs V^n = const, referenced to the design state (MODEL.md 3); a real-gas node
 * along its polytropic temperature path from the design state (real_gas_pressure). */
double fl_gas_volume(const fl_network *net, const fl_node *n, double p) {
    double pabs = p + IH_PATM_PA;
    if (!(pabs > 1.0)) return -1.0;
    if (n->eos == IH_EOS_NITROGEN) return real_gas_volume(n, pabs, net->fluid.gas_n, net->fluid.gas_T_K);
    return n->Vg0_m3 * pow((n->p_design_Pa + IH_PATM_PA) / pabs, 1.0 / net->fluid.gas_n);
}

double fl_gas_volume_slope(const fl_network *net, const fl_node *n, double p, double *dV_dp) {
    double V = fl_gas_volume(net, n, p);
    if (!(V > 0.0)) return V;
    if (n->eos == IH_EOS_NITROGEN) {
        double sl;
        real_gas_pressure(n, V, net->fluid.gas_n, net->fluid.gas_T_K, &sl, NULL);
        *dV_dp = -1.0 / sl;
    } else *dV_dp = -V / (net->fluid.gas_n * (p + IH_PATM_PA));
    return V;
}

double fl_strut_force(const fl_network *net, const double *p, int c) {
    return p[net->chamber[c][1]] * net->A1[c] - p[net->chamber[c][3]] * net->A3[c];
}

/* Cavitation floor of oil nodes (MODEL.md 3, "Floors"). An oil-only node's liquid pressure p_s is
 * linear in the oil's volume strain; the chamber's pressure is p = p_cav + w ln(1 + exp((p_s -
 * p_cav) / w)), a smooth maximum of p_s and the vapour pressure. Below the floor the chamber holds
 * a vapour void (its container exceeds the oil's volume at p_cav); inflow refills it before the
 * pressure builds again. */
#define FL_CAV_BLEND_PA 5.0e3

static double floor_pressure(double ps, double pcav) {
    double x = (ps - pcav) / FL_CAV_BLEND_PA;
    if (x > 40.0) return ps; /* exp(-40) w is 2e-14 Pa */
    return pcav + FL_CAV_BLEND_PA * (x > 0.0 ? x + log1p(exp(-x)) : log1p(exp(x)));
}

/* d p / d p_s of floor_pressure: the logistic function of the same argument. */
static double floor_slope(double ps, double pcav) {
    double x = (ps - pcav) / FL_CAV_BLEND_PA;
    if (x > 40.0) return 1.0;
    return x > 0.0 ? 1.0 / (1.0 + exp(-x)) : exp(x) / (1.0 + exp(x));
}

/* Node i's pressure law. Gas-holding node (oil incompressible beside the gas, MODEL.md 3): gas
 * volume Vg = C - v, p_abs = P_d (Vg0 / Vg)^n, so dp/dv = n p_abs / Vg = -dp/dC. A thermal gas node
 * (ideal gas p Vg = m R T with m R = P_d Vg0 / T_w, its temperature T = T* (Vg0 / Vg)^(gamma - 1)
 * from the state T*): p_abs = P_d (T* / T_w) (Vg0 / Vg)^gamma, dp/dv = gamma p_abs / Vg = -dp/dC,
 * dp/dT* = p_abs / T*. Oil-only node
 * (linearised density rho = rho_d (1 + (p - p_d) / beta)): p_s = p_d + beta (v / C - 1), so
 * dp_s/dv = beta / C and dp_s/dC = -beta v / C^2, through the floor's slope. v is the state array
 * (fl_pressures); Ts is a thermal node's T*. */
typedef struct node_law { double p, dv, dC, dT, cap; } node_law; /* a node's pressure and slopes */

/* node_pressure of a real-gas node (real_gas_pressure), kept out of line so that the ideal gas's
 * path is compiled as before (`make bench`: no cost with the EOS off). */
#if defined(__GNUC__)
__attribute__((noinline, cold))
#endif
static int real_node_pressure(const fl_network *net, const fl_node *n, double Vg, double Ts, node_law *o) {
    const ih_fluid_def *f = &net->fluid;
    if (n->thermal && !(Ts > 0.0)) return 1;
    o->dT = 0.0;
    double P = real_gas_pressure(n, Vg, n->thermal ? FL_GAMMA_N2 : f->gas_n, n->thermal ? Ts : f->gas_T_K, &o->dv,
                                 n->thermal ? &o->dT : NULL);
    o->p = P - IH_PATM_PA;
    o->dC = -o->dv;
    o->cap = 1.0 / o->dv;
    return 0;
}

static int node_pressure(const fl_network *net, const fl_node *n, double v, double Ts, double C, node_law *o) {
    const ih_fluid_def *f = &net->fluid;
    if (n->Vg0_m3 > 0.0) {
        double Vg = C - v;
        if (!(Vg > 0.0)) return 1;
        double g = f->gas_n, P;
        o->dT = 0.0;
        if (n->eos != IH_EOS_IDEAL) return real_node_pressure(net, n, Vg, Ts, o); /* out of line: the paper's path first */
        if (n->thermal) { /* Ts: the node's T* (fl_pressures) */
            if (!(Ts > 0.0)) return 1;
            g = FL_GAMMA_N2;
            P = (n->p_design_Pa + IH_PATM_PA) * (Ts / f->gas_T_K) * pow(n->Vg0_m3 / Vg, g);
            o->dT = P / Ts;
        } else P = (n->p_design_Pa + IH_PATM_PA) * pow(n->Vg0_m3 / Vg, g);
        o->p = P - IH_PATM_PA;
        o->dv = g * P / Vg;
        o->dC = -o->dv;
        o->cap = Vg / (g * P); /* fl_node_capacitance's */
        return 0;
    }
    if (!(C > 0.0)) return 1;
    o->dT = 0.0;
    o->cap = C / f->beta_Pa;
    double ps = n->p_design_Pa + f->beta_Pa * (v / C - 1.0), fs = floor_slope(ps, f->p_cav_Pa);
    o->p = floor_pressure(ps, f->p_cav_Pa);
    o->dv = fs * f->beta_Pa / C;
    o->dC = -fs * f->beta_Pa * v / (C * C);
    return 0;
}

/* T* of node n from the state array v (fl_pressures), 0 for a polytropic node. */
static double node_Ts(const fl_network *net, const fl_node *n, const double *v) {
    return n->thermal ? v[net->nnode + net->nq + n->th] : 0.0;
}

int fl_pressures(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], double *p, fl_slopes *s) {
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        node_law o;
        if (node_pressure(net, n, v[i], node_Ts(net, n, v), fl_node_volume(n, defl), &o) != 0) return 1;
        p[i] = o.p;
        if (s) { s->dv[i] = o.dv; s->dC[i] = o.dC; s->dT[i] = o.dT; }
    }
    return 0;
}

/* fl_pressures and fl_node_capacitance in one pass (one power law per gas node instead of two). */
int fl_pressures_caps(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], double *p, double *cap) {
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        node_law o;
        if (node_pressure(net, n, v[i], node_Ts(net, n, v), fl_node_volume(n, defl), &o) != 0) return 1;
        p[i] = o.p;
        cap[i] = o.cap;
    }
    return 0;
}

double fl_node_capacitance(const fl_network *net, int i, const double *v, const double defl[IH_MAX_STATION]) {
    const fl_node *n = &net->node[i];
    const ih_fluid_def *f = &net->fluid;
    double C = fl_node_volume(n, defl);
    if (n->Vg0_m3 > 0.0) {
        double Vg = C - v[i];
        if (!(Vg > 0.0)) Vg = n->Vg0_m3; /* a step too large: the design state's scale */
        if (n->eos == IH_EOS_NITROGEN) {
            double Ts = n->thermal ? v[net->nnode + net->nq + n->th] : f->gas_T_K, sl;
            if (!(Ts > 0.0)) Ts = f->gas_T_K;
            real_gas_pressure(n, Vg, n->thermal ? FL_GAMMA_N2 : f->gas_n, Ts, &sl, NULL);
            return 1.0 / sl;
        }
        if (n->thermal) { /* adiabatic at the state's T* (the design temperature if it is not positive) */
            double Ts = v[net->nnode + net->nq + n->th];
            if (!(Ts > 0.0)) Ts = f->gas_T_K;
            double P = (n->p_design_Pa + IH_PATM_PA) * (Ts / f->gas_T_K) * pow(n->Vg0_m3 / Vg, FL_GAMMA_N2);
            return Vg / (FL_GAMMA_N2 * P);
        }
        double P = (n->p_design_Pa + IH_PATM_PA) * pow(n->Vg0_m3 / Vg, f->gas_n);
        return Vg / (f->gas_n * P);
    }
    return (C > 0.0 ? C : n->C0_m3) / f->beta_Pa;
}

static double edge_flow(const fl_network *net, const fl_edge *e, const double *p, const double *q, fl_diag *diag) {
    const ih_fluid_def *f = &net->fluid;
    double dp = p[e->a] - p[e->b];
    if (e->kind == FL_EDGE_VALVE) return fl_valve_flow(&e->valve, f, dp);
    double Q = e->q >= 0 ? q[e->q] : fl_pipe_flow(f, e->length_m, e->diameter_m, dp, NULL);
    double re = fl_pipe_reynolds(f, e->diameter_m, Q);
    if (diag && re > diag->pipe_re_max) diag->pipe_re_max = re;
    return Q;
}

double fl_edge_flow(const fl_network *net, int k, const double *p, const double *q) {
    return edge_flow(net, &net->edge[k], p, q, NULL);
}

/* Chamber balance in oil mass: dm_i/dt = rho (sum of the volume flows in), each edge's flow
 * leaving one node and entering the other at the same reference density, so the oil of every
 * static group is conserved exactly, by the equations and by any linear multistep method. */
void fl_network_rates(const fl_network *net, const double *p, const double *q, double *dv, double *dq, fl_diag *diag) {
    for (int i = 0; i < net->nnode; i++) dv[i] = 0.0;
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        double Q = edge_flow(net, e, p, q, diag);
        dv[e->a] -= Q;
        dv[e->b] += Q;
        if (e->q >= 0) /* I dq/dt = dp - loss(q) */
            dq[e->q] = (p[e->a] - p[e->b] - fl_pipe_loss(&net->fluid, e->length_m, e->diameter_m, q[e->q], NULL)) / e->I_kg_per_m4;
    }
    if (diag)
        for (int i = 0; i < net->nnode; i++)
            if (!(net->node[i].Vg0_m3 > 0.0) && p[i] < net->fluid.p_cav_Pa + 4.0 * FL_CAV_BLEND_PA) diag->cavitation = 1;
}

/* The same diagnostics as fl_network_rates gathers, without the flows: the pipes' Reynolds
 * numbers (from the pressure drop directly, or the flow state) and the cavitation margin. */
void fl_network_diagnose(const fl_network *net, const double *p, const double *q, const double *qe, fl_diag *diag) {
    const ih_fluid_def *f = &net->fluid;
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        if (e->kind != FL_EDGE_PIPE) continue;
        double re = e->q >= 0 ? fl_pipe_reynolds(f, e->diameter_m, q[e->q])
                    : qe      ? fl_pipe_reynolds(f, e->diameter_m, qe[k])
                              : fl_pipe_reynolds_at(f, e->length_m, e->diameter_m, p[e->a] - p[e->b]);
        if (re > diag->pipe_re_max) diag->pipe_re_max = re;
    }
    for (int i = 0; i < net->nnode; i++)
        if (!(net->node[i].Vg0_m3 > 0.0) && p[i] < f->p_cav_Pa + 4.0 * FL_CAV_BLEND_PA) diag->cavitation = 1;
}

/* Small-signal conductance dQ/d(pa - pb) of an edge without a flow state (m^3/(s Pa)). */
double fl_edge_conductance_at(const fl_network *net, int k, double dp) {
    const fl_edge *e = &net->edge[k];
    if (e->kind == FL_EDGE_VALVE) return fl_valve_conductance(&e->valve, &net->fluid, dp);
    double G;
    fl_pipe_flow(&net->fluid, e->length_m, e->diameter_m, dp, &G);
    return G;
}

static double edge_conductance(const fl_network *net, const fl_edge *e, const double *p) {
    if (e->kind == FL_EDGE_VALVE) return fl_valve_conductance(&e->valve, &net->fluid, p[e->a] - p[e->b]);
    double G;
    fl_pipe_flow(&net->fluid, e->length_m, e->diameter_m, p[e->a] - p[e->b], &G);
    return G;
}

/* d p_i / d defl_c through the container volume: dp/dC * dC/d defl_c. */
static double dp_ddefl(const fl_network *net, const fl_slopes *s, int i, int c) {
    return s->dC[i] * fl_node_dC(&net->node[i], c);
}

/* Edge k between nodes a and b: the flow Q(p_a - p_b) leaves a and enters b. A flow state adds
 * its own row dq/dt = (p_a - p_b - R q) / I. */
static void edge_terms(const fl_network *net, int k, const double *p, const double *q, const fl_slopes *s,
                       const fl_jac_map *m, double *J, double dr[][IH_MAX_STATION]) {
    const fl_edge *e = &net->edge[k];
    int ra = m->rv + e->a, rb = m->rv + e->b;
    if (e->q >= 0) {
        int cq = m->rq + e->q, lq = net->nnode + e->q;
        double I = e->I_kg_per_m4;
        J[ra + cq * m->ld] -= 1.0;
        J[rb + cq * m->ld] += 1.0;
        J[cq + ra * m->ld] += s->dv[e->a] / I;
        J[cq + rb * m->ld] -= s->dv[e->b] / I;
        if (net->node[e->a].thermal) J[cq + (m->rt + net->node[e->a].th) * m->ld] += s->dT[e->a] / I;
        if (net->node[e->b].thermal) J[cq + (m->rt + net->node[e->b].th) * m->ld] -= s->dT[e->b] / I;
        double sl;
        fl_pipe_loss(&net->fluid, e->length_m, e->diameter_m, q[e->q], &sl);
        if (net->lin_equivalent) sl = net->lin_G[k];
        J[cq + cq * m->ld] -= sl / I;
        for (int c = 0; c < net->nstrut; c++) dr[lq][c] += (dp_ddefl(net, s, e->a, c) - dp_ddefl(net, s, e->b, c)) / I;
        return;
    }
    double G = net->lin_equivalent ? net->lin_G[k] : edge_conductance(net, e, p);
    J[ra + ra * m->ld] -= G * s->dv[e->a];
    J[ra + rb * m->ld] += G * s->dv[e->b];
    J[rb + ra * m->ld] += G * s->dv[e->a];
    J[rb + rb * m->ld] -= G * s->dv[e->b];
    if (net->node[e->a].thermal) { /* the pressure of a thermal gas node by its temperature state */
        int ct = m->rt + net->node[e->a].th;
        J[ra + ct * m->ld] -= G * s->dT[e->a];
        J[rb + ct * m->ld] += G * s->dT[e->a];
    }
    if (net->node[e->b].thermal) {
        int ct = m->rt + net->node[e->b].th;
        J[ra + ct * m->ld] += G * s->dT[e->b];
        J[rb + ct * m->ld] -= G * s->dT[e->b];
    }
    for (int c = 0; c < net->nstrut; c++) {
        double d = G * (dp_ddefl(net, s, e->a, c) - dp_ddefl(net, s, e->b, c));
        dr[e->a][c] -= d;
        dr[e->b][c] += d;
    }
}

void fl_network_jacobian(const fl_network *net, const double *p, const double *q, const fl_slopes *s,
                         const fl_jac_map *m, double *J, double dr_ddefl[][IH_MAX_STATION]) {
    for (int i = 0; i < net->nnode + net->nq + net->nth; i++)
        for (int c = 0; c < net->nstrut; c++) dr_ddefl[i][c] = 0.0;
    for (int k = 0; k < net->nedge; k++) edge_terms(net, k, p, q, s, m, J, dr_ddefl);
}

void fl_strut_force_slopes(const fl_network *net, const fl_slopes *s, int c, double *dF_dv, double dF_ddefl[IH_MAX_STATION]) {
    int n1 = net->chamber[c][1], n3 = net->chamber[c][3];
    for (int i = 0; i < net->nnode; i++) dF_dv[i] = 0.0;
    dF_dv[n1] += net->A1[c] * s->dv[n1];
    dF_dv[n3] -= net->A3[c] * s->dv[n3];
    for (int j = 0; j < net->nstrut; j++)
        dF_ddefl[j] = net->A1[c] * dp_ddefl(net, s, n1, j) - net->A3[c] * dp_ddefl(net, s, n3, j);
}

double fl_node_inventory(const fl_network *net, const fl_node *n, double p, const double defl[IH_MAX_STATION]) {
    double C = fl_node_volume(n, defl);
    if (n->thermal && n->eos == IH_EOS_NITROGEN) return C - real_gas_volume(n, p + IH_PATM_PA, 1.0, net->fluid.gas_T_K);
    if (n->thermal) return C - n->Vg0_m3 * (n->p_design_Pa + IH_PATM_PA) / (p + IH_PATM_PA); /* isothermal, T = T_w */
    if (n->Vg0_m3 > 0.0) return C - fl_gas_volume(net, n, p);
    return C * (1.0 + (p - n->p_design_Pa) / net->fluid.beta_Pa);
}

double fl_node_thermal_rest(const fl_network *net, const fl_node *n, double p, const double defl[IH_MAX_STATION]) {
    /* isothermal from the design state: Vg = Vg0 P_d / p_abs; T* = T_w (Vg / Vg0)^(gamma - 1) */
    double ratio = (n->p_design_Pa + IH_PATM_PA) / (p + IH_PATM_PA);
    (void)defl;
    if (n->eos == IH_EOS_NITROGEN) /* the real gas's isothermal volume (real_gas_volume, g = 1) */
        ratio = real_gas_volume(n, p + IH_PATM_PA, 1.0, net->fluid.gas_T_K) / n->Vg0_m3;
    return net->fluid.gas_T_K * pow(ratio, FL_GAMMA_N2 - 1.0);
}

/* Gas energy equation of a thermal node (Pourmovahed and Otis, ASME J. Dyn. Syst. Meas. Control
 * 112, 1990, Eq. 1 with the thermal time constant of their Eq. 6, ideal gas): m c_v dT/dt =
 * -p dVg/dt + h A (T_w - T), tau = m c_v / (h A). With T = T* (Vg0 / Vg)^(gamma - 1) and R / c_v =
 * gamma - 1 the compression work cancels: d(T*)/dt = (Vg / Vg0)^(gamma - 1) (T_w - T) / tau
 * = (T_w (Vg / Vg0)^(gamma - 1) - T*) / tau. */
void fl_thermal_rates(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], double *dth, double *T) {
    double Tw = net->fluid.gas_T_K;
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        if (T) T[i] = Tw;
        if (!n->thermal) continue;
        double Vg = fl_node_volume(n, defl) - v[i], Ts = v[net->nnode + net->nq + n->th];
        double lr = (FL_GAMMA_N2 - 1.0) * log(Vg / n->Vg0_m3); /* r = (Vg / Vg0)^(gamma - 1) = exp(lr) */
        /* T_w r - T* as T_w (r - 1) + (T_w - T*): the two terms near their equilibrium without cancellation */
        if (dth) dth[n->th] = (Tw * expm1(lr) + (Tw - Ts)) / n->tau_s;
        if (T) T[i] = Ts * exp(-lr);
    }
}

/* The thermal rows of the Jacobian: d(d(T*)/dt)/dT* = -1/tau; by the gas volume Vg = C - v,
 * (gamma - 1) T_w (Vg / Vg0)^(gamma - 2) / (Vg0 tau): minus that by the inventory, plus it by the
 * container (through the deflections). */
void fl_thermal_jacobian(const fl_network *net, const double *v, const double defl[IH_MAX_STATION], const fl_jac_map *m,
                         double *J, double dr_ddefl[][IH_MAX_STATION]) {
    double Tw = net->fluid.gas_T_K;
    for (int i = 0; i < net->nnode; i++) {
        const fl_node *n = &net->node[i];
        if (!n->thermal) continue;
        int r = m->rt + n->th, lr = net->nnode + net->nq + n->th;
        double Vg = fl_node_volume(n, defl) - v[i];
        double dV = (FL_GAMMA_N2 - 1.0) * Tw * pow(Vg / n->Vg0_m3, FL_GAMMA_N2 - 2.0) / (n->Vg0_m3 * n->tau_s);
        J[r + r * m->ld] -= 1.0 / n->tau_s;
        J[r + (m->rv + i) * m->ld] -= dV;
        for (int c = 0; c < net->nstrut; c++) dr_ddefl[lr][c] += dV * fl_node_dC(n, c);
    }
}
