/* Classification and evaluation of a wiring (evaluate.h).
 * Invariants: the static groups follow MODEL.md section 7 (a12 always open, chamber 2 with gas 4,
 * strut B's a13 open while its port 3 is unpiped); the sizing is ihsim size's on a design built
 * from the wiring; a load case is carried when the operator can recharge the circuits so that the
 * body is level at design height (warp-free corner loads, the tyres' compression accounted for),
 * the recharged charges are expressed as the suspension file's design-height values (gas masses
 * kept, oil moved), and KINSOL's trim of the recharged vehicle confirms the level. */
#include "synth/evaluate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/props.h"
#include "analysis/size.h"
#include "core/core.h"
#include "fluid/network.h"
#include "solver/sim.h"

void dgelsd_(const int *m, const int *n, const int *nrhs, double *a, const int *lda, double *b, const int *ldb,
             double *s, const double *rcond, int *rank, double *work, const int *lwork, int *iwork, int *info);
void dgesv_(const int *n, const int *nrhs, double *a, const int *lda, int *ipiv, double *b, const int *ldb, int *info);

static const char *const cname[SY_NSTRUT] = { "fl", "fr", "rl", "rr" };

static int uf(int *p, int i) { return p[i] == i ? i : (p[i] = uf(p, p[i])); }

int sy_groups(const sy_wiring *w, int group[8]) {
    int parent[8], port3_piped[SY_NSTRUT] = { 0 };
    for (int s = 0; s < 8; s++) parent[s] = s;
    for (int l = 0; l < w->nline; l++)
        for (int i = 0; i < w->line[l].n; i++) {
            int p = w->line[l].port[i];
            if (p % 3 == 1) port3_piped[p / 3] = 1;
            int s = 2 * (p / 3) + (p % 3 == 1), s0 = 2 * (w->line[l].port[0] / 3) + (w->line[l].port[0] % 3 == 1);
            parent[uf(parent, s)] = uf(parent, s0);
        }
    for (int c = 0; c < SY_NSTRUT; c++) /* strut B: a13 joins 1 and 3 while port 3 is unpiped */
        if (w->types[c] == 'B' && !port3_piped[c]) parent[uf(parent, 2 * c + 1)] = uf(parent, 2 * c);
    int id[8], n = 0;
    for (int s = 0; s < 8; s++) id[s] = -1;
    for (int s = 0; s < 8; s++) {
        int r = uf(parent, s);
        if (id[r] < 0) id[r] = n++;
        group[s] = id[r];
    }
    return n;
}

/* Rank of the 4 x ngroup map from group pressures to corner forces (p1 A1 - p3 A3) at the design's
 * areas (every wiring has the same: F0 = p0 (A1 - A3) from the corner loads). */
static int force_rank(const def_suspension *d, const int group[8], int ng) {
    double M[4 * 8] = { 0 }, sv[4], work[8192], rcond = -1, b[8] = { 0 };
    int m = 4, n = ng, one = 1, rank = 0, info = 0, lwork = 8192, iwork[1024], ldb = ng > 4 ? ng : 4;
    for (int c = 0; c < SY_NSTRUT; c++) {
        double F0 = d->design.m_corner_kg[c / 2] * IH_G_MPS2, A1 = F0 / (d->design.p0_Pa * (1 - d->design.area_ratio));
        M[c + 4 * group[2 * c]] += A1;
        M[c + 4 * group[2 * c + 1]] -= d->design.area_ratio * A1;
    }
    dgelsd_(&m, &n, &one, M, &m, b, &ldb, sv, &rcond, &rank, work, &lwork, iwork, &info);
    int r = 0;
    for (int i = 0; i < (ng < 4 ? ng : 4); i++) r += sv[i] > 1e-9 * sv[0];
    return info == 0 ? r : -1;
}

void sy_classify(const sy_wiring *w, const def_suspension *design, sy_row *row) {
    memset(row, 0, sizeof *row);
    sy_string(w, row->wiring, sizeof row->wiring);
    row->pipes = sy_pipes(w);
    row->lines = w->nline;
    int group[8];
    row->dof = sy_groups(w, group);
    row->lesis_order = 8 - row->dof;
    size_t k = (size_t)snprintf(row->esis, sizeof row->esis, "%s", w->types);
    int gas[8] = { 0 };
    for (int g = 0; g < row->dof; g++) {
        k += (size_t)snprintf(row->esis + k, k < sizeof row->esis ? sizeof row->esis - k : 0, "|");
        int first = 1;
        for (int s = 0; s < 8; s++) {
            if (group[s] != g) continue;
            gas[g] |= s % 2 == 0 || w->types[s / 2] == 'A'; /* gas 4 always; chamber 3 of A */
            k += (size_t)snprintf(row->esis + k, k < sizeof row->esis ? sizeof row->esis - k : 0, "%s%s%s", first ? "" : "+",
                                  cname[s / 2], s % 2 ? "3" : "");
            first = 0;
        }
    }
    row->feasible = 1;
    for (int g = 0; g < row->dof; g++)
        if (!gas[g]) {
            row->feasible = 0;
            snprintf(row->reason, sizeof row->reason, "a circuit holds no gas: it is hydraulically locked (%.140s)", row->esis);
            return;
        }
    if (row->dof < 4) {
        row->feasible = 0;
        snprintf(row->reason, sizeof row->reason, "DOF %d < 4: fewer circuits than corner loads", row->dof);
        return;
    }
    int rank = force_rank(design, group, row->dof);
    if (rank < 4) {
        row->feasible = 0;
        snprintf(row->reason, sizeof row->reason, "the circuits' pressures reach only %d of the 4 corner-force "
                 "combinations (rank %d): some corner loads cannot be carried at design height", rank, rank);
    }
}

/* ---------------------------------------------------------------- properties */

static void properties(const pm_model *pm, const def_suspension *s, sy_row *r) {
    static const double xs[3] = { 0.0, -0.04, 0.04 };
    for (int i = 0; i < 3; i++) {
        pm_stiffness k[4];
        int ok = 1;
        for (int m = 0; m < 4; m++) ok &= pm_stiffness_at(pm, (pm_mode)m, xs[i], &k[m]) == 0;
        r->k_bounce_front[i] = ok ? k[PM_BOUNCE].k_front : NAN;
        r->k_bounce_rear[i] = ok ? k[PM_BOUNCE].k_rear : NAN;
        r->k_roll[i] = ok ? k[PM_ROLL].k_total : NAN;
        r->k_pitch[i] = ok ? k[PM_PITCH].k_total : NAN;
        r->k_warp[i] = ok ? k[PM_WARP].k_total : NAN;
        r->rsdr[i] = ok ? k[PM_ROLL].rsdr : NAN;
        if (i == 0 && ok) {
            pm_vpi_scales(pm, k, s->design.f_bounce_Hz, r->vpi_scale);
            r->vpi = pm_vpi(r->vpi_scale[0], r->vpi_scale[1], r->vpi_scale[2], r->vpi_scale[3]);
            char why[256];
            if (!pm_feasible(pm, k, why, sizeof why)) { r->feasible = 0; snprintf(r->reason, sizeof r->reason, "%.190s", why); }
        }
    }
    for (int i = 1; i < 3 && r->feasible; i++)
        if (!isfinite(r->k_roll[i]) || !isfinite(r->k_warp[i])) { /* the properties promised at +-0.04 m */
            r->feasible = 0;
            snprintf(r->reason, sizeof r->reason, "no static state at a mode displacement of %+.2f m: a gas volume empties "
                     "before the stroke (stiffness there cannot be computed)", xs[i]);
        }
    r->f_bounce_front_Hz = sqrt(r->k_bounce_front[0] / (2 * s->design.m_corner_kg[0])) / (2 * M_PI);
    r->f_bounce_rear_Hz = sqrt(r->k_bounce_rear[0] / (2 * s->design.m_corner_kg[1])) / (2 * M_PI);
    double d[2];
    r->c_bounce_front = r->c_bounce_rear = r->c_roll_front = r->c_roll_rear = NAN;
    if (pm_damping_at(pm, PM_BOUNCE, s->design.v_open_mps, d) == 0) r->c_bounce_front = d[0], r->c_bounce_rear = d[1];
    if (pm_damping_at(pm, PM_ROLL, s->design.v_open_mps, d) == 0) r->c_roll_front = d[0], r->c_roll_rear = d[1];
}

/* ---------------------------------------------------------------- load cases */

/* The vehicle of a load case: the template with the design's masses and geometry, then the case. */
static void case_vehicle(const sy_ctx *ctx, const def_suspension *s, int which, def_vehicle *v) {
    *v = ctx->vehicle;
    v->mass_kg = 2 * (s->design.m_corner_kg[0] + s->design.m_corner_kg[1]);
    v->lf_m = s->design.lf_m;
    v->lr_m = s->design.lr_m;
    for (int a = 0; a < 2; a++) v->axle[a].strut_half_m = s->design.ts_m[a];
    /* the payload is the SY_PAYLOAD_SHARE of the sprung mass that the unladen case removes; moving
     * its CG by d moves the sprung CG by SY_PAYLOAD_SHARE d */
    if (which == 0) v->cg_lateral_m += SY_PAYLOAD_SHARE * 0.15;                          /* payload 0.15 m left */
    if (which == 1) v->cg_lateral_m -= SY_PAYLOAD_SHARE * 0.15;                          /* and right (mirror) */
    if (which == 2) { v->lf_m -= SY_PAYLOAD_SHARE * 0.3; v->lr_m += SY_PAYLOAD_SHARE * 0.3; } /* 0.3 m forward */
    if (which == 3) { /* unladen: the payload (centred) taken off */
        double k = 1.0 - SY_PAYLOAD_SHARE;
        v->mass_kg *= k, v->Ixx_kg_m2 *= k, v->Iyy_kg_m2 *= k, v->Izz_kg_m2 *= k;
    }
}

/* Strut forces that hold the body level: sum F = W, moments about the CG zero, no warp. */
static int warp_free_loads(const vh_model *vm, double F[IH_MAX_STATION]) {
    double A[16], b[4] = { vm->m * IH_G_MPS2, 0, 0, 0 };
    int n = 4, one = 1, piv[4], info;
    for (int c = 0; c < SY_NSTRUT; c++) {
        A[0 + 4 * c] = 1.0;
        A[1 + 4 * c] = vm->y[c];
        A[2 + 4 * c] = vm->x[c];
        A[3 + 4 * c] = (c == IH_FL || c == IH_RR) ? 1.0 : -1.0;
    }
    dgesv_(&n, &one, A, &n, piv, b, &n, &info);
    for (int c = 0; c < SY_NSTRUT; c++) F[c] = b[c];
    return info;
}

/* Least-norm solution of M dp = b over the free groups (fixed ones keep dp as given). 0, or -1. */
static int least_norm(const double *M, int ng, const int *fixed, const double *b0, double *dp) {
    int m = 4, one = 1, rank, info, lwork = 8192, iwork[1024], ldb = ng > 4 ? ng : 4;
    double Mf[4 * FL_MAX_NODES] = { 0 }, b[FL_MAX_NODES] = { 0 }, sv[8], work[8192], rcond = 1e-12;
    for (int c = 0; c < 4; c++) {
        b[c] = b0[c];
        for (int g = 0; g < ng; g++) {
            if (fixed[g]) b[c] -= M[c + 4 * g] * dp[g];
            else Mf[c + 4 * g] = M[c + 4 * g];
        }
    }
    dgelsd_(&m, &ng, &one, Mf, &m, b, &ldb, sv, &rcond, &rank, work, &lwork, iwork, &info);
    if (info != 0) return -1;
    for (int g = 0; g < ng; g++)
        if (!fixed[g]) dp[g] = b[g];
    return 0;
}

/* The operator's recharge: the group pressures p[] that carry the strut forces F with the body
 * level, as little changed from the design as the wiring allows (least norm) and inside the
 * working range: a group the least-norm charge takes out of it is set at the range's edge (2 %
 * inside) and the rest re-solved (an active set, at most one pass per group). 0; 1 if no charge
 * carries F; 2 if none does inside the range (p[] then holds the least-norm charge). */
static int recharge_pressures(const fl_network *net, const double F[IH_MAX_STATION], double *p) {
    int ng = net->ngroup, fixed[FL_MAX_NODES] = { 0 };
    double M[4 * FL_MAX_NODES] = { 0 }, b[4], p0[FL_MAX_NODES], dp[FL_MAX_NODES] = { 0 };
    const double lo = SY_P_MIN_PA * 1.02, hi = SY_P_MAX_PA * 0.98;
    for (int i = 0; i < net->nnode; i++) p0[net->node[i].group] = net->node[i].p_design_Pa;
    for (int c = 0; c < SY_NSTRUT; c++) { /* F = p1 A1 - p3 A3 (MODEL.md section 2) */
        M[c + 4 * net->node[net->chamber[c][1]].group] += net->A1[c];
        M[c + 4 * net->node[net->chamber[c][3]].group] -= net->A3[c];
    }
    for (int c = 0; c < SY_NSTRUT; c++) {
        b[c] = F[c];
        for (int g = 0; g < ng; g++) b[c] -= M[c + 4 * g] * p0[g];
    }
    for (int pass = 0; pass <= ng; pass++) {
        if (least_norm(M, ng, fixed, b, dp) != 0) return 1;
        for (int c = 0; c < SY_NSTRUT; c++) { /* met exactly, or not at all */
            double f = 0;
            for (int g = 0; g < ng; g++) f += M[c + 4 * g] * (p0[g] + dp[g]);
            if (fabs(f - F[c]) > 1e-6 * fabs(F[c])) return pass == 0 ? 1 : 2;
        }
        int out = 0;
        for (int g = 0; g < ng; g++) {
            p[g] = p0[g] + dp[g];
            if (!fixed[g] && (p[g] < lo || p[g] > hi)) { fixed[g] = 1; dp[g] = (p[g] < lo ? lo : hi) - p0[g]; out = 1; }
        }
        if (!out) return 0;
    }
    return 2;
}

/* The recharged suspension: each circuit's charge as the file's design-height values. A circuit
 * with oil keeps its gas masses and takes the oil that holds pressure p_g at deflections defl;
 * a circuit of gas only is recharged with gas to p_g at defl. */
static int recharged_suspension(const fl_network *net, const def_suspension *s, const double defl[IH_MAX_STATION],
                                const double *p, def_suspension *out) {
    *out = *s;
    double n = net->fluid.gas_n, zero[IH_MAX_STATION] = { 0 };
    for (int g = 0; g < net->ngroup; g++) {
        double C0_oil = 0, C0_gas = 0, Vg0 = 0, Pd = 0;
        int has_oil = 0;
        for (int i = 0; i < net->nnode; i++) {
            const fl_node *nd = &net->node[i];
            if (nd->group != g) continue;
            if (nd->Vg0_m3 > 0.0) { C0_gas += fl_node_volume(nd, zero); Vg0 += nd->Vg0_m3; }
            else C0_oil += fl_node_volume(nd, zero);
            has_oil |= nd->oil0_m3 > 0.0;
            Pd = nd->p_design_Pa + IH_PATM_PA;
        }
        double pnew = p[g];
        if (has_oil) {
            /* the gas law at design height, Vg' = C0_gas + C0_oil - oil, with the oil counted as the
             * recharged file counts it: each oil node's inventory relative to the new design pressure
             * (a fixed point, as that pressure is what is sought; beta makes it converge at once) */
            for (int it = 0; it < 8; it++) {
                double oil = 0.0;
                for (int i = 0; i < net->nnode; i++) {
                    const fl_node *nd = &net->node[i];
                    if (nd->group != g) continue;
                    if (nd->Vg0_m3 > 0.0) oil += fl_node_volume(nd, defl) - fl_gas_volume(net, nd, p[g]);
                    else oil += fl_node_volume(nd, defl) * (1.0 + (p[g] - pnew) / net->fluid.beta_Pa);
                }
                double Vg_new = C0_gas + C0_oil - oil;
                if (!(Vg_new > 0)) return -1;
                pnew = Pd * pow(Vg0 / Vg_new, n) - IH_PATM_PA;
            }
        } else { /* gas only: the pressure at defl is p_g, so at design height (container Vg0) */
            double Vd = 0;
            for (int i = 0; i < net->nnode; i++)
                if (net->node[i].group == g) Vd += fl_node_volume(&net->node[i], defl);
            pnew = (p[g] + IH_PATM_PA) * pow(Vd / Vg0, n) - IH_PATM_PA;
        }
        /* the struts' design-height values: pressure, and the gas 4 volume its gas mass has there */
        for (int c = 0; c < SY_NSTRUT; c++) {
            ih_strut_def *t = &out->strut[c];
            const ih_strut_def *t0 = &s->strut[c];
            if (net->node[net->chamber[c][1]].group == g) {
                double V40 = has_oil ? t0->V40_m3 * pow((t0->p0_Pa + IH_PATM_PA) / (pnew + IH_PATM_PA), 1.0 / n) : t0->V40_m3;
                t->V20_m3 = t0->V20_m3 + t0->V40_m3 - V40;
                t->V40_m3 = V40;
                t->p0_Pa = pnew;
                if (!(t->V20_m3 > 0) || !(t->V40_m3 > 0)) return -1;
            }
            if (net->node[net->chamber[c][3]].group == g) t->p3_Pa = pnew;
        }
    }
    return 0;
}

/* One load case: recharge, trim, check against the design attitude att (z, roll, pitch of the
 * design vehicle's trim). 0 carried, 1 not (reason set), -1 internal. */
static int load_case(const sy_ctx *ctx, const def_suspension *s, int which, const double att[3], sy_row *r) {
    static const char *const what[SY_NCASE] = { "payload 0.15 m left", "payload 0.15 m right", "payload 0.3 m forward",
                                                "unladen (sprung mass -40 %)" };
    def_vehicle v;
    case_vehicle(ctx, s, which, &v);
    def_scenario scn = def_scenario_default();
    sim *S = calloc(1, sizeof *S);
    if (!S) return -1;
    int rc = 1;
    double F[IH_MAX_STATION], pos[VH_NPOS_MAX] = { 0 }, vel[VH_NPOS_MAX] = { 0 }, defl[IH_MAX_STATION], dd, fbar[IH_MAX_STATION], ffl[IH_MAX_STATION];
    double p[FL_MAX_NODES];
    def_suspension rs;
    if (sim_init(S, &v, s, &scn) != 0 || warp_free_loads(&S->vm, F) != 0) { free(S); return -1; }
    pos[VH_Z] = att[0];
    pos[VH_PHI] = att[1];
    pos[VH_THETA] = att[2];
    for (int c = 0; c < SY_NSTRUT; c++) { /* the wheels under the body at its design attitude */
        int a = c / 2, o = c ^ 1;
        double fz = S->vm.lever_self[a] * F[c] + S->vm.lever_other[a] * F[o] + S->vm.mu[c] * IH_G_MPS2;
        pos[VH_ZU + c] = -fz / S->vm.kt[c];
    }
    for (int c = 0; c < SY_NSTRUT; c++) vh_corner_kinematics(&S->vm, pos, vel, c, &defl[c], &dd);
    vh_bar_forces(&S->vm, defl, fbar);
    for (int c = 0; c < SY_NSTRUT; c++) ffl[c] = F[c] - fbar[c] - vh_stop_force(&S->vm, c, defl[c]);
    int charge = recharge_pressures(&S->net, ffl, p);
    if (charge == 1)
        snprintf(r->reason, sizeof r->reason, "%s: no charge of the circuits carries it level", what[which]);
    else if (charge == 2) {
        double plo = 1e30, phi = -1e30;
        for (int g = 0; g < S->net.ngroup; g++) plo = fmin(plo, p[g]), phi = fmax(phi, p[g]);
        snprintf(r->reason, sizeof r->reason, "%s: no charge inside the working range %g..%g MPa carries it level "
                 "(least change: %.3g..%.3g MPa)", what[which], SY_P_MIN_PA / 1e6, SY_P_MAX_PA / 1e6, plo / 1e6, phi / 1e6);
    } else if (recharged_suspension(&S->net, s, defl, p, &rs) != 0)
        snprintf(r->reason, sizeof r->reason, "%s: the recharge empties a gas or oil space", what[which]);
    else {
        sim_free(S);
        double *y = NULL;
        if (sim_init(S, &v, &rs, &scn) == 0 && (y = calloc((size_t)S->L.n, sizeof *y)) && sim_trim(S, y) == 0) {
            double q[FL_MAX_NODES], lvl = fmax(fabs(y[VH_PHI] - att[1]), fabs(y[VH_THETA] - att[2])) * 180 / M_PI;
            for (int c = 0; c < SY_NSTRUT; c++) vh_corner_kinematics(&S->vm, y, y + S->L.vel, c, &defl[c], &dd);
            fl_pressures(&S->net, y + S->L.p, defl, q, NULL);
            double lo = 1e30, hi = -1e30;
            for (int i = 0; i < S->net.nnode; i++) lo = fmin(lo, q[i]), hi = fmax(hi, q[i]);
            r->p_load_min_Pa = fmin(r->p_load_min_Pa, lo);
            r->p_load_max_Pa = fmax(r->p_load_max_Pa, hi);
            r->level_deg_max = fmax(r->level_deg_max, lvl);
            if (lo < SY_P_MIN_PA || hi > SY_P_MAX_PA)
                snprintf(r->reason, sizeof r->reason, "%s: gauge pressures %.3g..%.3g MPa leave the working range %g..%g MPa",
                         what[which], lo / 1e6, hi / 1e6, SY_P_MIN_PA / 1e6, SY_P_MAX_PA / 1e6);
            else if (lvl > SY_LEVEL_DEG)
                snprintf(r->reason, sizeof r->reason, "%s: the body is %.3g deg off level after recharging", what[which], lvl);
            else rc = 0;
        } else snprintf(r->reason, sizeof r->reason, "%s: the recharged vehicle has no trim (%s)", what[which], ih_last_error());
        free(y);
    }
    sim_free(S);
    free(S);
    return rc;
}

/* The design vehicle's trim attitude (z, roll, pitch): what the load cases are levelled to. */
static int design_attitude(const sy_ctx *ctx, const def_suspension *s, double att[3]) {
    def_vehicle v;
    case_vehicle(ctx, s, -1, &v);
    def_scenario scn = def_scenario_default();
    sim *S = calloc(1, sizeof *S);
    double *y = NULL;
    int rc = S && sim_init(S, &v, s, &scn) == 0 && (y = calloc((size_t)S->L.n, sizeof *y)) && sim_trim(S, y) == 0 ? 0 : -1;
    if (rc == 0) att[0] = y[VH_Z], att[1] = y[VH_PHI], att[2] = y[VH_THETA];
    free(y);
    if (S) sim_free(S);
    free(S);
    return rc;
}

int sy_evaluate(const sy_ctx *ctx, const sy_wiring *w, sy_row *row, def_suspension *sized) {
    sy_classify(w, &ctx->design, row);
    if (!row->feasible) return 0;
    def_suspension d, s;
    char report[512];
    if (sy_design(w, &ctx->design, &d) != 0) return -1;
    if (sz_size(&d, &s, report, sizeof report) != 0) {
        row->feasible = 0;
        snprintf(row->reason, sizeof row->reason, "sizing: %s", ih_last_error());
        return 0;
    }
    snprintf(s.name, sizeof s.name, "%.63s", row->wiring);
    if (sized) *sized = s;
    pm_model pm;
    if (pm_model_init(&pm, &s, NULL) != 0) {
        row->feasible = 0;
        snprintf(row->reason, sizeof row->reason, "%s", ih_last_error());
        return 0;
    }
    properties(&pm, &s, row);
    if (!row->feasible || !ctx->load_cases) return 0;
    row->p_load_min_Pa = 1e30;
    row->p_load_max_Pa = -1e30;
    double att[3] = { 0.0, 0.0, 0.0 };
    if (design_attitude(ctx, &s, att) != 0) {
        row->feasible = 0;
        snprintf(row->reason, sizeof row->reason, "the design vehicle has no trim: %.150s", ih_last_error());
        return 0;
    }
    for (int k = 0; k < SY_NCASE; k++) {
        int rc = load_case(ctx, &s, k, att, row);
        if (rc < 0) return -1;
        if (rc > 0) { row->feasible = 0; break; }
    }
    if (row->p_load_min_Pa > row->p_load_max_Pa) row->p_load_min_Pa = row->p_load_max_Pa = row->level_deg_max = NAN;
    return 0;
}
