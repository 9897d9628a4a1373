/* Model assembly and evaluation.
 * Invariants: sim_eval is a pure function of (t, y) apart from the diagnostics it accumulates;
 * the same function feeds CVODE, KINSOL and the trace, so what is written is what was solved. */
#include "solver/sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/model_files.h"

int sim_init(sim *S, const ih_vehicle_def *v, const ih_suspension_def *s, const ih_scenario_def *scn) {
    memset(S, 0, sizeof *S);
    S->veh = *v;
    S->susp = *s;
    S->scn = *scn;
    S->speed_mps = scn->speed_mps;
    char err[512];
    int line = 0;
    if (fl_network_build(&S->susp, &S->net, err, sizeof err, &line) != 0) {
        if (line > 0) ih_set_error("%s:%d: %s", s->path, line, err);
        else ih_set_error("%s: %s", s->path, err);
        return -1;
    }
    if (rd_road_init(&S->road, &scn->road, err, sizeof err) != 0) {
        ih_set_error("%s", err);
        return -1;
    }
    vh_model_init(&S->vm, v, s);
    S->L.pos = 0;
    S->L.vel = VH_NPOS;
    S->L.p = 2 * VH_NPOS;
    S->L.q = S->L.p + S->net.nnode;
    S->L.n = S->L.q + S->net.nq;
    return 0;
}

void sim_free(sim *S) { rd_road_free(&S->road); }

/* Road height and its time rate under wheel c at time t. */
static double road_at(const sim *S, int c, double t, double *rate) {
    double slope, s = S->vm.s0[c] + S->speed_mps * t;
    double z = rd_height(&S->road, c % 2 == 0 ? RD_LEFT : RD_RIGHT, s, &slope);
    *rate = slope * S->speed_mps;
    return z;
}

int sim_eval(sim *S, double t, const double *y, double *ydot, sim_sample *out) {
    const vh_model *vm = &S->vm;
    const double *pos = y + S->L.pos, *vel = y + S->L.vel, *p = y + S->L.p, *q = y + S->L.q;
    double defl[IH_NCORNER], ddefl[IH_NCORNER], fs[IH_NCORNER], fz[IH_NCORNER], fbar[IH_NCORNER];
    sim_sample local;
    sim_sample *smp = out ? out : &local;
    for (int c = 0; c < IH_NCORNER; c++) vh_corner_kinematics(vm, pos, vel, c, &defl[c], &ddefl[c]);
    vh_bar_forces(vm, defl, fbar);
    for (int c = 0; c < IH_NCORNER; c++) {
        double rate, zr = road_at(S, c, t, &rate);
        vh_corner *k = &smp->corner[c];
        k->defl = defl[c];
        k->ddefl = ddefl[c];
        k->tyre_defl = zr - pos[VH_ZU + c];
        k->fz = fz[c] = vh_tyre_force(vm, c, k->tyre_defl, rate - vel[VH_ZU + c]);
        k->fstop = vh_stop_force(vm, c, defl[c]);
        k->fbar = fbar[c];
        smp->ffluid[c] = fl_strut_force(&S->net, p, c);
        smp->fstrut[c] = fs[c] = smp->ffluid[c] + k->fstop + k->fbar;
    }
    vh_ride_accel(vm, fs, fz, smp->acc);
    if (!ydot) return 0;
    for (int i = 0; i < VH_NPOS; i++) {
        ydot[S->L.pos + i] = vel[i];
        ydot[S->L.vel + i] = smp->acc[i];
    }
    return fl_network_rates(&S->net, p, q, defl, ddefl, ydot + S->L.p, ydot + S->L.q, &S->diag);
}

void sim_roots(sim *S, double t, const double *y, double *g) {
    const double *pos = y + S->L.pos, *vel = y + S->L.vel;
    for (int c = 0; c < IH_NCORNER; c++) {
        double defl, ddefl, rate;
        vh_corner_kinematics(&S->vm, pos, vel, c, &defl, &ddefl);
        g[3 * c + EV_BUMP_STOP] = defl - S->vm.bump[c];
        g[3 * c + EV_REBOUND_STOP] = -defl - S->vm.rebound[c];
        g[3 * c + EV_TYRE] = road_at(S, c, t, &rate) - pos[VH_ZU + c];
    }
}

void sim_state_name(const sim *S, int i, char *buf, size_t len) {
    static const char *const posn[VH_NPOS] = { "z_m", "roll_rad", "pitch_rad", "zu_fl_m", "zu_fr_m", "zu_rl_m", "zu_rr_m" };
    static const char *const veln[VH_NPOS] = { "vz_mps", "roll_rate_radps", "pitch_rate_radps", "vzu_fl_mps",
                                               "vzu_fr_mps", "vzu_rl_mps", "vzu_rr_mps" };
    if (i < S->L.vel) snprintf(buf, len, "%s", posn[i - S->L.pos]);
    else if (i < S->L.p) snprintf(buf, len, "%s", veln[i - S->L.vel]);
    else if (i < S->L.q) snprintf(buf, len, "p_%s_Pa", S->net.node[i - S->L.p].name);
    else {
        for (int k = 0; k < S->net.nedge; k++)
            if (S->net.edge[k].q == i - S->L.q) { snprintf(buf, len, "q_%s_m3ps", S->net.edge[k].name); return; }
        snprintf(buf, len, "state_%d", i);
    }
}
