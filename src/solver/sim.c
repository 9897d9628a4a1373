/* Model assembly and evaluation.
 * Invariants: sim_eval is a pure function of (t, y) (the diagnostics are taken at output rows,
 * from accepted states, not from the solver's trial iterates);
 * the same function feeds CVODE, KINSOL and the trace, so what is written is what was solved. */
#include "solver/sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/core.h"
#include "fluid/oil.h"
#include "fluid/seal.h"

static void set_layout(sim *S) {
    sim_layout *L = &S->L;
    int any_relax = 0, ns = S->vm.ns;
    for (int a = 0; S->handling && a < S->veh.naxle; a++)
        any_relax |= S->veh.axle[a].relax_long_m > 0 || S->veh.axle[a].relax_lat_m > 0;
    L->npos = S->handling ? S->vm.npos + VH_NPLANAR : S->vm.npos;
    L->ix = S->handling ? S->vm.npos + VH_DX : -1;
    L->iy = S->handling ? S->vm.npos + VH_DY : -1;
    L->ipsi = S->handling ? S->vm.npos + VH_DPSI : -1;
    L->pos = 0;
    L->vel = L->npos;
    int k = 2 * L->npos;
    L->w = S->handling ? k : -1;
    k += S->handling ? ns : 0;
    L->brk = S->handling ? k : -1;
    k += S->handling ? S->vm.na : 0;
    L->pi = S->handling ? k : -1;
    k += S->handling ? 1 : 0;
    L->rel = any_relax ? k : -1;
    k += any_relax ? 2 * ns : 0;
    L->p = k;
    L->q = L->p + S->net.nnode;
    L->th = L->q + S->net.nq;
    L->n = L->th + S->net.nth;
}

/* Brake torque per wheel of each axle while braking (N m): the demanded deceleration shared by
 * axle as the static loads are (two axles: or as front_share says), or pressure times the brake
 * gain. */
static void brake_torques(sim *S) {
    const ih_brake_def *b = &S->scn.brake;
    const hd_model *h = &S->hd;
    double share_f = b->front_share >= 0 ? b->front_share : (h->ms_axle[0] + 2 * h->mu_axle[0]) / h->M;
    for (int a = 0; a < h->na; a++) {
        /* two axles: the rear as 1 - front (front_share, or the static split in its two-axle spelling) */
        double share = h->na == 2 ? (a == 0 ? share_f : 1.0 - share_f) : (h->ms_axle[a] + 2 * h->mu_axle[a]) / h->M;
        if (b->kind == IH_BRAKE_DECEL) S->brake_T[a] = 0.5 * share * h->M * b->decel_mps2 * h->R0[2 * a];
        else if (b->kind == IH_BRAKE_PRESSURE) S->brake_T[a] = S->veh.axle[a].brake_gain_Nm_per_Pa * b->pressure_Pa;
        else S->brake_T[a] = 0.0;
    }
}

/* "path:line" of `key = ...` in [section] of the file at path, or "path (key given by --set)" when
 * the file does not hold it (an override) or cannot be read: for messages. */
static void key_at(const char *path, const char *section, const char *key, char *out, size_t outlen) {
    FILE *f = fopen(path, "r");
    char buf[4096], sec[128] = "";
    int n = 0, found = 0;
    size_t kl = strlen(key);
    while (f && !found && fgets(buf, sizeof buf, f)) {
        const char *p = buf + strspn(buf, " \t");
        n++;
        if (*p == '[') {
            const char *e = strchr(p, ']');
            size_t l = e ? (size_t)(e - p - 1) : 0;
            if (l >= sizeof sec) l = sizeof sec - 1;
            memcpy(sec, p + 1, l);
            sec[l] = '\0';
        } else if (strcmp(sec, section) == 0 && strncmp(p, key, kl) == 0 && strchr(" \t=", p[kl])) {
            found = 1;
        }
    }
    if (f) fclose(f);
    if (found) snprintf(out, outlen, "%s:%d", path, n);
    else snprintf(out, outlen, "%s (%s given by --set)", path, key);
}

int sim_init(sim *S, const def_vehicle *v, const def_suspension *s, const def_scenario *scn) {
    memset(S, 0, sizeof *S);
    S->veh = *v;
    S->susp = *s;
    S->scn = *scn;
    S->speed_mps = scn->speed_mps;
    S->handling = scn->model == IH_MODEL_HANDLING;
    S->brake_v0 = -1.0;
    char err[512];
    int line = 0;
    if (s->nstrut != 2 * v->naxle) {
        ih_set_error("%s has %d struts (%s) and %s %d axles: a suspension has a strut per wheel station (valid: %d struts, "
                     "[strut.%s] .. [strut.%s])", s->path, s->nstrut, s->nstrut == 4 ? "two axles" : "numbered stations",
                     v->path, v->naxle, 2 * v->naxle, ih_station_name(v->naxle, 0), ih_station_name(v->naxle, 2 * v->naxle - 1));
        return -1;
    }
    if (!isnan(scn->oil_temperature_C)) { /* the oil's viscosity at the scenario's temperature (fluid/oil.c) */
        const ih_fluid_def *f = &s->fluid;
        char at[IH_PATH_MAX + 64], a40[IH_PATH_MAX + 64], a100[IH_PATH_MAX + 64];
        key_at(scn->path, "scenario", "oil_temperature_C", at, sizeof at);
        if (!(f->oil_nu40_cSt > 0 && f->oil_nu100_cSt > 0)) {
            ih_set_error("%s: [scenario] oil_temperature_C = %g needs the suspension's Walther fit: set [fluid] "
                         "oil_nu40_cSt and oil_nu100_cSt (data-sheet viscosities at 40 and 100 deg C, mm^2/s) in %s, or "
                         "remove oil_temperature_C", at, scn->oil_temperature_C, s->path);
            return -1;
        }
        double nu = fl_walther_nu_cSt(f->oil_nu40_cSt, f->oil_nu100_cSt, scn->oil_temperature_C + 273.15);
        if (!(nu >= FL_OIL_NU_MIN_CST && nu <= FL_OIL_NU_MAX_CST)) { /* an extreme fit far from its two points */
            key_at(s->path, "fluid", "oil_nu40_cSt", a40, sizeof a40);
            key_at(s->path, "fluid", "oil_nu100_cSt", a100, sizeof a100);
            ih_set_error("%s: [scenario] oil_temperature_C = %g with the Walther fit of [fluid] oil_nu40_cSt = %g (%s) and "
                         "oil_nu100_cSt = %g (%s) gives a viscosity of %.4g mm^2/s, outside the physical range %g to %g "
                         "mm^2/s: check the data-sheet viscosities or the temperature", at, scn->oil_temperature_C,
                         f->oil_nu40_cSt, a40, f->oil_nu100_cSt, a100, nu, FL_OIL_NU_MIN_CST, FL_OIL_NU_MAX_CST);
            return -1;
        }
        S->susp.fluid.mu_Pa_s = f->rho_kg_per_m3 * 1e-6 * nu;
    }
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
    S->hroot = 3 * S->vm.ns;
    S->nroot = S->hroot + (S->handling ? SIM_NROOT_HANDLING : 0);
    for (int c = 0; c < S->vm.ns; c++) S->seal[c] = fl_seal_on(&s->strut[c]);
    if (S->handling) {
        if (hd_model_init(&S->hd, v) != 0 || dr_init(&S->dr, scn) != 0) return -1;
        if (v->naxle != 2 && scn->brake.front_share >= 0) {
            char at[IH_PATH_MAX + 64];
            key_at(scn->path, "brake", "front_share", at, sizeof at);
            ih_set_error("%s: [brake] front_share = %g is a two-axle share and %s has %d axles (valid: leave it out: "
                         "the brake force is shared by the static axle loads)", at, scn->brake.front_share, v->path, v->naxle);
            return -1;
        }
        brake_torques(S);
    }
    set_layout(S);
    return 0;
}

void sim_free(sim *S) {
    rd_road_free(&S->road);
    dr_free(&S->dr);
}

/* Distance travelled (m) and its rate (m/s): u t at constant speed (ride) or X (handling). The
 * wheels are at s0 + this distance on the road. Computed once per evaluation. */
static double travel(const sim *S, double t, const double *y, double *ds) {
    if (!S->handling) {
        *ds = S->speed_mps;
        return S->speed_mps * t;
    }
    double psi = y[S->L.pos + S->L.ipsi], u = y[S->L.vel + S->L.ix], v = y[S->L.vel + S->L.iy];
    *ds = u * cos(psi) - v * sin(psi);
    return y[S->L.pos + S->L.ix];
}

/* Road height and its time rate under wheel c for the travelled distance x and its rate dx. */
static double road_at(const sim *S, int c, double x, double dx, double *rate) {
    double slope, z = rd_height(&S->road, c % 2 == 0 ? RD_LEFT : RD_RIGHT, S->vm.s0[c] + x, &slope);
    *rate = slope * dx;
    return z;
}

double sim_road_under(const sim *S, double t, const double *y, int c, double *rate) {
    double dx, x = travel(S, t, y, &dx);
    return road_at(S, c, x, dx, rate);
}

/* Drive force of the PI speed control (N; hd_drive_torque shares it out to the wheels), and the
 * integral's rate. */
double sim_drive_force(const sim *S, double t, const double *y, double *dI) {
    const ih_speed_def *sp = &S->scn.speed;
    *dI = 0.0;
    if (sp->kind == IH_SPEED_COAST || dr_braking(&S->dr, t)) return 0.0;
    double e = S->speed_mps - y[S->L.vel + S->L.ix], I = y[S->L.pi];
    double F = S->hd.M * (sp->kp_per_s * e + sp->ki_per_s2 * I);
    /* a drive cannot brake: below zero the torque is zero and the integral holds (anti-windup) */
    if (F <= 0.0) { *dI = e > 0 ? e : 0.0; return 0.0; }
    *dI = e;
    return F;
}

/* Tyre forces, planar motion, wheel spin and the loads the handling model puts on the ride core. */
static void handling_terms(sim *S, double t, const double *y, double *ydot, sim_sample *smp, vh_ext *ext) {
    const sim_layout *L = &S->L;
    const hd_model *h = &S->hd;
    const double *pos = y + L->pos, *vel = y + L->vel;
    double u = vel[L->ix], v = vel[L->iy], r = vel[L->ipsi], psi = pos[L->ipsi];
    int ns = h->ns;
    smp->delta_sw_deg = dr_handwheel_deg(&S->dr, t) + (S->lin_u ? S->lin_u[SIM_U_STEER(ns)] * 180.0 / M_PI : 0.0);
    double Fx = 0, Fy = 0, Mz = 0, delta[IH_MAX_AXLE];
    for (int a = 0; a < h->na; a++) delta[a] = hd_road_steer(h, a, smp->delta_sw_deg);
    for (int c = 0; c < ns; c++) {
        const double *kr = L->rel >= 0 ? &y[L->rel + c] : NULL, *ar = L->rel >= 0 ? &y[L->rel + ns + c] : NULL;
        hd_wheel *w = &smp->wheel[c];
        hd_wheel_eval(h, c, u, v, r, y[L->w + c], delta[c / 2], smp->corner[c].fz, smp->corner[c].tyre_defl,
                      S->scn.friction, kr, ar, w);
        Fx += w->fxv;
        Fy += w->fyv;
        Mz += h->xw[c] * w->fyv - h->yw[c] * w->fxv;
    }
    /* Newton-Euler in the body frame at the sprung CG O, the mass centre xc ahead of it:
     * M (ay + xc dr/dt) = sum Fy and M xc ay + I_O dr/dt = Mz, with ay = dv/dt + u r (the lateral
     * acceleration of O); M (ax - xc r^2) = sum Fx with ax = du/dt - v r */
    double det = h->M * h->Izz - h->M * h->M * h->xc * h->xc;
    double ay = (h->Izz * Fy - h->M * h->xc * Mz) / det, rdot = (h->M * Mz - h->M * h->xc * Fy) / det;
    double ax = Fx / h->M + h->xc * r * r;
    smp->ax = ax;
    smp->ay = ay;
    smp->yaw_acc = rdot;
    /* lateral forces reach the body at the roll centres, longitudinal ones at the pitch centre; the
     * struts carry the rest; gravity acts on the displaced CG (Gillespie, ch. 8 and 9); sums over
     * the axles */
    ext->Mx = h->kmx * ay + h->ms * IH_G_MPS2 * (h->h_cg - h->h_ra) * (pos[VH_PHI] - S->phi0);
    ext->My = -h->ms * ax * (h->h_cg - h->h_pc) + h->ms * IH_G_MPS2 * (h->h_cg - h->h_pc) * (pos[VH_THETA] - S->theta0);
    /* the longitudinal transfer (m_s h_pc + sum m_u R) a_x shared as hd_model.fx_wheel says */
    double dfx = -(h->ms * ax * h->h_pc + 2 * h->mur * ax) / h->L;
    for (int a = 0; a < h->na; a++) {
        /* geometric transfer: the roll-centre couple and the wheels' own inertia go straight to the tyres */
        double dfy = (h->ms_axle[a] * ay * h->h_rc[a] + 2 * h->mu_axle[a] * ay * h->R0[2 * a]) / h->track[a];
        ext->fw[2 * a] = dfy + h->fx_wheel[a] * dfx;
        ext->fw[2 * a + 1] = -dfy + h->fx_wheel[a] * dfx;
    }
    double dI, Fd = sim_drive_force(S, t, y, &dI), Td[IH_MAX_AXLE] = { 0 };
    for (int a = 0; a < h->na; a++) Td[a] = hd_drive_torque(h, a, Fd);
    smp->drive_Nm = Td[h->drive_ref];
    for (int a = 0; a < h->na; a++) smp->brake_Nm[a] = y[L->brk + a];
    if (!ydot) return;
    ydot[L->pos + L->ix] = u * cos(psi) - v * sin(psi);
    ydot[L->pos + L->iy] = u * sin(psi) + v * cos(psi);
    ydot[L->pos + L->ipsi] = r;
    ydot[L->vel + L->ix] = ax + v * r;
    ydot[L->vel + L->iy] = ay - u * r;
    ydot[L->vel + L->ipsi] = rdot;
    for (int c = 0; c < ns; c++) {
        const hd_wheel *w = &smp->wheel[c];
        double om = y[L->w + c], Tb = y[L->brk + c / 2] * tanh(om / 0.5); /* smooth Coulomb brake */
        double T = Td[c / 2] - Tb - w->fx * w->Re;
        ydot[L->w + c] = T / h->Iw[c];
        if (L->rel >= 0) { /* first-order relaxation, Pacejka section 7.2 */
            int a = c / 2;
            /* relaxation rate |Vcx| / sigma (time constant sigma / u), kept finite at standstill */
            double vt = sqrt(w->vcx * w->vcx + h->tyre[a].VXLOW * h->tyre[a].VXLOW);
            ydot[L->rel + c] = h->relax_long[a] > 0 ? vt / h->relax_long[a] * (w->kappa_ss - w->kappa) : 0.0;
            ydot[L->rel + ns + c] = h->relax_lat[a] > 0 ? vt / h->relax_lat[a] * (w->alpha_ss - w->alpha) : 0.0;
        }
    }
    for (int a = 0; a < h->na; a++)
        ydot[L->brk + a] = ((dr_braking(&S->dr, t) ? S->brake_T[a] : 0.0) - y[L->brk + a]) / S->veh.brake_lag_s;
    ydot[L->pi] = dI;
}

int sim_eval(sim *S, double t, const double *y, double *ydot, sim_sample *out) {
    const vh_model *vm = &S->vm;
    const double *pos = y + S->L.pos, *vel = y + S->L.vel, *q = y + S->L.q;
    int ns = vm->ns;
    double defl[IH_MAX_STATION], ddefl[IH_MAX_STATION], fs[IH_MAX_STATION], fz[IH_MAX_STATION], fbar[IH_MAX_STATION];
    sim_sample local;
    sim_sample *smp = out ? out : &local;
    double *p = smp->p;
    for (int c = 0; c < ns; c++) vh_corner_kinematics(vm, pos, vel, c, &defl[c], &ddefl[c]);
    /* chamber pressures from the oil inventories (gas law, cavitation floor) */
    if (fl_pressures(&S->net, y + S->L.p, defl, p, NULL) != 0) return 1;
    vh_bar_forces(vm, defl, fbar);
    double dx, x = travel(S, t, y, &dx);
    const double *u = S->lin_u;
    for (int c = 0; c < ns; c++) {
        double rate, zr = road_at(S, c, x, dx, &rate);
        if (u) { zr += u[SIM_U_ROAD + c]; rate += u[SIM_U_ROAD_RATE(ns) + c]; }
        vh_corner *k = &smp->corner[c];
        k->defl = defl[c];
        k->ddefl = ddefl[c];
        k->tyre_defl = zr - pos[VH_ZU + c];
        k->fz = fz[c] = vh_tyre_force(vm, c, k->tyre_defl, rate - vel[VH_ZU + c]);
        k->fstop = vh_stop_force(vm, c, defl[c]);
        k->fbar = fbar[c];
        smp->ffluid[c] = fl_strut_force(&S->net, p, c);
        /* seal friction (fluid/seal.c) against the deflection rate, its load by the bore pressure */
        smp->ffric[c] = S->seal[c] ? fl_seal_force(&S->susp.strut[c], ddefl[c], p[S->net.chamber[c][1]] + IH_PATM_PA, NULL, NULL) : 0.0;
        smp->fstrut[c] = fs[c] = smp->ffluid[c] + k->fstop + k->fbar + smp->ffric[c];
    }
    vh_ext ext = { 0, 0, 0, { 0 } };
    int hand = S->handling && !S->trimming;
    if (hand) handling_terms(S, t, y, ydot, smp, &ext);
    if (u) { ext.Fz += u[SIM_U_FZ(ns)]; ext.Mx += u[SIM_U_MX(ns)]; ext.My += u[SIM_U_MY(ns)]; }
    vh_ride_accel(vm, fs, fz, hand || u ? &ext : NULL, smp->acc);
    if (!ydot) {
        if (S->net.nth) fl_thermal_rates(&S->net, y + S->L.p, defl, NULL, smp->Tgas);
        return 0;
    }
    if (S->handling && S->trimming)
        for (int i = 0; i < S->L.p; i++) ydot[i] = 0.0;
    for (int i = 0; i < vm->npos; i++) {
        ydot[S->L.pos + i] = vel[i];
        ydot[S->L.vel + i] = smp->acc[i];
    }
    fl_network_rates(&S->net, p, q, ydot + S->L.p, ydot + S->L.q, NULL);
    if (S->net.nth) fl_thermal_rates(&S->net, y + S->L.p, defl, ydot + S->L.th, smp->Tgas);
    return 0;
}

/* Three or more axles: the sprung mass each axle carries from the trimmed tyre loads (the
 * statically indeterminate split through the struts' and tyres' compliances), and the brake
 * shares that follow from it; two axles keep the lever rule. */
static void static_split(sim *S, const double *y) {
    if (S->hd.na == 2) return;
    double W[IH_MAX_AXLE] = { 0 }, dx, x = travel(S, 0.0, y, &dx);
    for (int c = 0; c < S->vm.ns; c++) {
        double rate, d = road_at(S, c, x, dx, &rate) - y[S->L.pos + VH_ZU + c];
        W[c / 2] += vh_tyre_force(&S->vm, c, d, rate - y[S->L.vel + VH_ZU + c]);
    }
    hd_set_static_loads(&S->hd, W);
    brake_torques(S);
}

void sim_start_rolling(sim *S, double *y, double u) {
    if (!S->handling) return;
    static_split(S, y);
    const sim_layout *L = &S->L;
    S->phi0 = y[L->pos + VH_PHI];
    S->theta0 = y[L->pos + VH_THETA];
    y[L->vel + L->ix] = u;
    double dx, x = travel(S, 0.0, y, &dx);
    for (int c = 0; c < S->vm.ns; c++) {
        double rate, d = road_at(S, c, x, dx, &rate) - y[L->pos + VH_ZU + c];
        y[L->w + c] = u / hd_rolling_radius(&S->hd, c, d); /* free rolling: zero slip */
    }
}

/* The lateral acceleration ay of sim_eval at (t, y) (sim.h) from the part of it that ay depends on: the
 * tyre loads and deflections (road, linearisation inputs, the tyre law) and handling_terms, the
 * same operations in the same order, without the fluid network, struts and ride accelerations. */
double sim_lateral_accel(sim *S, double t, const double *y) {
    const double *pos = y + S->L.pos, *vel = y + S->L.vel, *u = S->lin_u;
    sim_sample smp;
    double dx, x = travel(S, t, y, &dx);
    int ns = S->vm.ns;
    for (int c = 0; c < ns; c++) {
        double rate, zr = road_at(S, c, x, dx, &rate);
        if (u) { zr += u[SIM_U_ROAD + c]; rate += u[SIM_U_ROAD_RATE(ns) + c]; }
        smp.corner[c].tyre_defl = zr - pos[VH_ZU + c];
        smp.corner[c].fz = vh_tyre_force(&S->vm, c, smp.corner[c].tyre_defl, rate - vel[VH_ZU + c]);
    }
    vh_ext ext = { 0, 0, 0, { 0 } };
    handling_terms(S, t, y, NULL, &smp, &ext);
    return smp.ay;
}

/* The handling root functions, each positive until its event and falling through zero there:
 * the fishhook's trigger (the roll rate, in the first steer's direction, falls to the threshold),
 * rollover (|roll| past rollover_deg, the absolute attitude as the summary's rollover), 0.3 g of
 * |ay| (needs the tyre forces: sim_lateral_accel, only while S->root_0p3g and the handwheel is
 * off zero; the constant 1 before, as the function's value is positive there), and while braking the
 * speed's falls to stopped_mps and to 0.8 and 0.1 of the speed at brake application. */
static void handling_roots(sim *S, double t, const double *y, double *g) {
    const double *pos = y + S->L.pos, *vel = y + S->L.vel;
    double sign = S->scn.steer.right_first ? -1.0 : 1.0, u = vel[S->L.ix];
    double thr = S->scn.steer.roll_rate_dps * M_PI / 180.0;
    g += S->hroot;
    g[SIM_ROOT_FISHHOOK] = dr_waiting_for_roll_rate(&S->dr, t) ? sign * vel[VH_PHI] - thr : 1.0;
    g[SIM_ROOT_ROLLOVER] = S->scn.rollover_deg - fabs(pos[VH_PHI]) * 180.0 / M_PI;
    g[SIM_ROOT_0P3G] = 1.0;
    if (S->root_0p3g && dr_handwheel_deg(&S->dr, t) != 0.0 && !S->trimming) /* straight running: |ay| is 0 */
        g[SIM_ROOT_0P3G] = 0.3 * IH_G_MPS2 - fabs(sim_lateral_accel(S, t, y));
    int braking = dr_braking(&S->dr, t) && S->brake_v0 > 0.0;
    g[SIM_ROOT_STOPPED] = braking ? u - S->scn.stopped_mps : 1.0;
    g[SIM_ROOT_V08] = braking && S->root_v08 ? u - 0.8 * S->brake_v0 : 1.0;
    g[SIM_ROOT_V01] = braking && S->root_v01 ? u - 0.1 * S->brake_v0 : 1.0;
}

void sim_roots(sim *S, double t, const double *y, double *g) {
    const double *pos = y + S->L.pos, *vel = y + S->L.vel;
    double dx, x = travel(S, t, y, &dx);
    for (int c = 0; c < S->vm.ns; c++) {
        double defl, ddefl, rate;
        vh_corner_kinematics(&S->vm, pos, vel, c, &defl, &ddefl);
        g[3 * c + EV_BUMP_STOP] = defl - S->vm.bump[c];
        g[3 * c + EV_REBOUND_STOP] = -defl - S->vm.rebound[c];
        g[3 * c + EV_TYRE] = road_at(S, c, x, dx, &rate) - pos[VH_ZU + c];
    }
    if (S->handling) handling_roots(S, t, y, g);
}

void sim_brake_name(int na, int a, char *buf, size_t len) {
    if (na == 2) snprintf(buf, len, "brake_%s_Nm", a == 0 ? "front" : "rear");
    else snprintf(buf, len, "brake_%d_Nm", a + 1);
}

/* Name of position or velocity coordinate i (vel: of the velocity block). */
static void coord_name(const sim *S, int i, int vel, char *buf, size_t len) {
    static const char *const body[2][3] = { { "z_m", "roll_rad", "pitch_rad" }, { "vz_mps", "roll_rate_radps", "pitch_rate_radps" } };
    static const char *const planar[2][VH_NPLANAR] = { { "x_m", "y_m", "yaw_rad" }, { "u_mps", "v_mps", "yaw_rate_radps" } };
    if (i < VH_ZU) snprintf(buf, len, "%s", body[vel][i]);
    else if (i < S->vm.npos) snprintf(buf, len, vel ? "vzu_%s_mps" : "zu_%s_m", ih_station_name(S->vm.na, i - VH_ZU));
    else snprintf(buf, len, "%s", planar[vel][i - S->vm.npos]);
}

void sim_state_name(const sim *S, int i, char *buf, size_t len) {
    const sim_layout *L = &S->L;
    int ns = S->vm.ns;
    if (i < L->vel) coord_name(S, i - L->pos, 0, buf, len);
    else if (i < L->vel + L->npos) coord_name(S, i - L->vel, 1, buf, len);
    else if (L->w >= 0 && i < L->w + ns) snprintf(buf, len, "omega_%s_radps", ih_station_name(S->vm.na, i - L->w));
    else if (L->brk >= 0 && i < L->brk + S->vm.na) sim_brake_name(S->vm.na, i - L->brk, buf, len);
    else if (i == L->pi) snprintf(buf, len, "speed_error_integral_m");
    else if (L->rel >= 0 && i < L->rel + 2 * ns)
        snprintf(buf, len, "%s_%s", i < L->rel + ns ? "kappa_relaxed" : "alpha_relaxed_rad",
                 ih_station_name(S->vm.na, (i - L->rel) % ns));
    else if (i < L->q) snprintf(buf, len, "oil_%s_m3", S->net.node[i - L->p].name);
    else if (i >= L->th) {
        for (int k = 0; k < S->net.nnode; k++)
            if (S->net.node[k].th == i - L->th) { snprintf(buf, len, "Tstar_%s_K", S->net.node[k].name); return; }
        snprintf(buf, len, "state_%d", i);
    } else {
        for (int k = 0; k < S->net.nedge; k++)
            if (S->net.edge[k].q == i - L->q) { snprintf(buf, len, "q_%s_m3ps", S->net.edge[k].name); return; }
        snprintf(buf, len, "state_%d", i);
    }
}
