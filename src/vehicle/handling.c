/* Handling-model tyre kinematics and forces.
 * Invariants: slips are regularised at low speed with the tyre file's VXLOW (the denominators
 * never vanish); right-side tyres are the mirror image of the left (the usual mounting), so the
 * files' ply-steer and conicity offsets cancel on a symmetric vehicle; duals carry the equivalent
 * of two tyres each at half the load; every axle's data are its own (2 to 6 axles), the two-axle
 * case kept in its exact spelling so that its outputs stay byte-identical. */
#include "vehicle/handling.h"

#include <math.h>
#include <string.h>

#include "core/core.h"

/* The tyres of each axle and its per-axle data. */
static int init_axles(hd_model *h, const def_vehicle *v) {
    char err[512], sec[32];
    for (int a = 0; a < h->na; a++) {
        const def_axle *ax = &v->axle[a];
        if (!ax->tyre_file[0]) {
            vh_axle_section(v, a, sec, sizeof sec);
            ih_set_error("%s: [%s] tyre_file is needed for a handling run", v->path, sec);
            return -1;
        }
        if (mf_read_tir(ax->tyre_file, &h->tyre[a], err, sizeof err) != 0) {
            ih_set_error("%s", err);
            return -1;
        }
        h->tyre[a].clamp = ax->tyre_limits == IH_TYRE_LIMITS_CLAMP;
        h->ntyre[a] = (double)ax->tyres_per_wheel;
        h->relax_long[a] = ax->relax_long_m;
        h->relax_lat[a] = ax->relax_lat_m;
        h->track[a] = ax->track_m;
        h->h_rc[a] = ax->roll_centre_m;
        h->mu_axle[a] = ax->unsprung_kg;
        h->steer_ratio[a] = a == 0 ? v->steering_ratio : ax->steering_ratio;
    }
    return 0;
}

/* Drive shares: the file's (summing to 1), or drive_axle's alone (front: the first, rear: the last). */
static void init_drive(hd_model *h, const def_vehicle *v) {
    double sum = 0.0;
    for (int a = 0; a < h->na; a++) sum += h->drive_share[a] = v->axle[a].drive_share;
    if (sum == 0.0) h->drive_share[v->drive_axle == 0 ? 0 : h->na - 1] = 1.0;
    h->drive_ref = 0;
    for (int a = 1; a < h->na; a++)
        if (h->drive_share[a] > h->drive_share[h->drive_ref]) h->drive_ref = a;
}

/* The sprung mass per axle and the longitudinal transfer's shares: statically determinate for two
 * axles (the lever rule, kept in its exact two-axle spelling); for more, the rigid body on the
 * axles' tyre springs (vehicle.c), a first value that sim_start_rolling replaces by the trimmed
 * loads (hd_set_static_loads) before any handling evaluation; the transfer's shares stay the
 * rigid body's. */
static void init_split(hd_model *h, const def_vehicle *v) {
    h->L = v->lf_m + v->lr_m;
    if (h->na == 2) {
        h->ms_axle[0] = v->mass_kg * v->lr_m / h->L;
        h->ms_axle[1] = v->mass_kg * v->lf_m / h->L;
        h->fx_wheel[0] = -0.5;
        h->fx_wheel[1] = 0.5;
        return;
    }
    double share[IH_MAX_AXLE], g[IH_MAX_AXLE];
    vh_static_shares(v, share);
    vh_moment_shares(v, g);
    for (int a = 0; a < h->na; a++) {
        h->ms_axle[a] = v->mass_kg * share[a];
        h->fx_wheel[a] = -0.5 * g[a] * h->L;
    }
}

/* What follows from the sprung mass per axle, once per split (not per evaluation): the roll-axis
 * height at the CG (the roll centres weighted by the axles' sprung masses), the roll moment's gain
 * kmx = sum ms_a (h_cg - h_rc,a) and the wheels' sum mu_a R0,a of the longitudinal transfer. */
static void split_sums(hd_model *h) {
    h->h_ra = h->kmx = h->mur = 0.0;
    for (int a = 0; a < h->na; a++) {
        h->h_ra += h->h_rc[a] * h->ms_axle[a];
        h->kmx += h->ms_axle[a] * (h->h_cg - h->h_rc[a]);
        h->mur += h->mu_axle[a] * h->R0[2 * a];
    }
    h->h_ra /= h->ms;
}

int hd_model_init(hd_model *h, const def_vehicle *v) {
    memset(h, 0, sizeof *h);
    h->na = v->naxle;
    h->ns = 2 * v->naxle;
    if (init_axles(h, v) != 0) return -1;
    init_drive(h, v);
    init_split(h, v);
    h->ms = v->mass_kg;
    h->M = v->mass_kg;
    h->Izz = v->Izz_kg_m2;
    for (int c = 0; c < h->ns; c++) {
        int a = c / 2;
        h->xw[c] = vh_axle_x(v, a);
        h->yw[c] = (c % 2 == 0 ? 0.5 : -0.5) * v->axle[a].track_m - v->cg_lateral_m;
        h->Iw[c] = v->axle[a].wheel_inertia_kg_m2;
        h->R0[c] = h->tyre[a].R0;
        h->M += v->axle[a].unsprung_kg;
        h->Izz += v->axle[a].unsprung_kg * (h->xw[c] * h->xw[c] + h->yw[c] * h->yw[c]);
        h->xc += v->axle[a].unsprung_kg * h->xw[c];
    }
    h->xc /= h->M;
    h->h_cg = v->cg_height_m;
    split_sums(h);
    h->h_pc = v->pitch_centre_m;
    return 0;
}

void hd_set_static_loads(hd_model *h, const double W[IH_MAX_AXLE]) {
    for (int a = 0; a < h->na; a++) h->ms_axle[a] = W[a] / IH_G_MPS2 - 2 * h->mu_axle[a];
    split_sums(h);
}

/* road wheel = handwheel / ratio (the ratio signed: a rear steer turns against the front) */
double hd_road_steer(const hd_model *h, int a, double sw_deg) {
    return h->steer_ratio[a] != 0.0 ? sw_deg * M_PI / 180.0 / h->steer_ratio[a] : 0.0;
}

/* each axle's share of the drive force, equally on its two wheels (open differentials) */
double hd_drive_torque(const hd_model *h, int a, double F) {
    return 0.5 * h->drive_share[a] * F * h->R0[2 * a];
}

/* Loaded radius R0 - d; the effective rolling radius of a radial tyre is close to R0 - d/3
 * (Pacejka, section 7.2: the rolling radius stays near the free radius). */
double hd_rolling_radius(const hd_model *h, int c, double d) {
    return h->R0[c] - (d > 0 ? d : 0.0) / 3.0;
}

void hd_wheel_eval(const hd_model *h, int c, double u, double v, double r, double omega, double delta, double Fz,
                   double d, double mu, const double *kr, const double *ar, hd_wheel *w) {
    int a = c / 2, right = c % 2 == 1;
    const mf_tyre *t = &h->tyre[a];
    w->delta = delta;
    w->Re = hd_rolling_radius(h, c, d);
    double vx = u - r * h->yw[c], vy = v + r * h->xw[c]; /* contact point velocity, vehicle frame */
    double cd = delta != 0.0 ? cos(delta) : 1.0, sd = delta != 0.0 ? sin(delta) : 0.0; /* the rear, straight running */
    w->vcx = cd * vx + sd * vy;
    w->vcy = -sd * vx + cd * vy;
    double den = sqrt(w->vcx * w->vcx + t->VXLOW * t->VXLOW);
    w->kappa_ss = (omega * w->Re - w->vcx) / den; /* practical slip, Pacejka Eq. 2.11 */
    w->alpha_ss = atan(w->vcy / den);             /* ISO slip angle: tan(alpha) = Vcy / |Vcx| */
    w->kappa = kr ? *kr : w->kappa_ss;
    w->alpha = ar ? *ar : w->alpha_ss;
    double n = h->ntyre[a], fx, fy;
    w->out_of_range = mf_forces(t, Fz / n, w->kappa, right ? -w->alpha : w->alpha, mu, &fx, &fy);
    w->fx = n * fx;
    w->fy = n * (right ? -fy : fy);
    w->fxv = cd * w->fx - sd * w->fy;
    w->fyv = sd * w->fx + cd * w->fy;
}
