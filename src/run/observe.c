/* Observers of a run: each output step becomes one row of named values, written to trace.csv,
 * handed to the caller's callback and folded into the running metrics.
 * Invariants: rows are evaluated from the integrator's interpolated state with sim_eval's sample
 * only (no state rates, no change to the model's diagnostics); the columns, their order and names
 * are fixed before the first row; a callback returning nonzero stops the run after that row. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/core.h"
#include "fluid/n2.h"
#include "fluid/pipe.h"
#include "run/run_internal.h"

#define RAD2DEG (180.0 / M_PI)

static void col(run_ctx *R, const char *fmt, const char *a) {
    if (R->ncol >= RUN_MAX_COLS) return;
    snprintf(R->colname[R->ncol], sizeof R->colname[R->ncol], fmt, a);
    R->colptr[R->ncol] = R->colname[R->ncol];
    R->ncol++;
}

/* Station c's name in column names and messages ("fl" .. "rr" for two axles). */
static const char *station(const sim *S, int c) { return ih_station_name(S->vm.na, c); }

static void corner_cols(run_ctx *R, const char *const *fmts, size_t n) {
    for (size_t k = 0; k < n; k++)
        for (int c = 0; c < R->S.vm.ns; c++) col(R, fmts[k], station(&R->S, c));
}

/* The trace's columns (README, Outputs): ride core, handling, node pressures, pipe flows. */
void run_name_columns(run_ctx *R) {
    static const char *const head[] = { "t_s", "z_m", "roll_deg", "pitch_deg", "az_mps2", "roll_acc_radps2",
                                        "pitch_acc_radps2" };
    static const char *const ride[] = { "defl_%s_m", "ddefl_%s_mps", "fstrut_%s_N", "fz_%s_N", "zu_%s_m", "road_%s_m" };
    static const char *const hand[] = { "x_m", "y_m", "yaw_deg", "u_mps", "v_mps", "ax_mps2", "ay_mps2", "yaw_rate_dps",
                                        "roll_rate_dps", "delta_sw_deg", "ltr" };
    static const char *const wheel[] = { "fx_%s_N", "fy_%s_N", "slip_%s", "alpha_%s_deg", "omega_%s_radps" };
    const sim *S = &R->S;
    R->ncol = 0;
    for (size_t k = 0; k < sizeof head / sizeof *head; k++) col(R, "%s", head[k]);
    corner_cols(R, ride, sizeof ride / sizeof *ride);
    if (S->handling) {
        for (size_t k = 0; k < sizeof hand / sizeof *hand; k++) col(R, "%s", hand[k]);
        corner_cols(R, wheel, sizeof wheel / sizeof *wheel);
        col(R, "%s", "drive_Nm");
        for (int a = 0; a < S->vm.na; a++) {
            char name[32];
            sim_brake_name(S->vm.na, a, name, sizeof name);
            col(R, "%s", name);
        }
    }
    for (int i = 0; i < S->net.nnode; i++) col(R, "p_%s_Pa", S->net.node[i].name);
    for (int k = 0; k < S->net.nedge; k++)
        if (S->net.edge[k].q >= 0) col(R, "q_%s_m3ps", S->net.edge[k].name);
    for (int c = 0; c < S->vm.ns; c++) /* only with the optional laws on, so the paper's traces are unchanged */
        if (S->seal[c]) col(R, "ffric_%s_N", station(S, c));
    for (int i = 0; i < S->net.nnode; i++)
        if (S->net.node[i].thermal) col(R, "T_%s_K", S->net.node[i].name);
    col(R, "%s", "seat_ax_mps2");
    col(R, "%s", "seat_ay_mps2");
    col(R, "%s", "seat_az_mps2");
}

int run_begin_trace(run_ctx *R) {
    run_name_columns(R);
    if (R->have_files) { /* the header into the rows' buffer (the file is unbuffered): at most 160 x 48 bytes */
        char *p = R->trace_buf + R->trace_len;
        for (int i = 0; i < R->ncol; i++) p += sprintf(p, "%s%s", i ? "," : "", R->colname[i]);
        *p++ = '\n';
        R->trace_len = (size_t)(p - R->trace_buf);
    }
    const ih_run_options *o = R->opt;
    if (o && o->on_columns && o->on_columns(o->user, R->ncol, R->colptr) != 0) { /* the run ends before its first step */
        R->user_stop = R->stop_now = 1;
        snprintf(R->end_reason, sizeof R->end_reason, "stopped by the caller");
    }
    return 0;
}

void run_init_metrics(run_ctx *R) {
    R->sum.fz_min_N = HUGE_VAL;
    R->sum.fail_time_s = -1.0;
    R->sum.stopping_distance_m = R->sum.mean_decel_mps2 = R->sum.delta_sw_0p3g_deg = NAN;
    R->brake_v0 = -1.0;
    R->x_at_08 = R->x_at_01 = NAN;
    R->fishhook_amplitude_deg = NAN;
}

/* Time with any tyre input outside its .tir file's validity ranges (summed over output rows), and
 * the first such row for the warning. */
static void tyre_ranges(run_ctx *R, double t, const sim_sample *s) {
    static const char *const what[4] = { "kappa", "alpha", "Fz > FZMAX", "Fz < FZMIN" };
    const sim *S = &R->S;
    for (int c = 0; c < S->vm.ns; c++) {
        int f = s->wheel[c].out_of_range;
        if (!f) continue;
        if (R->nrows > 0) R->sum.tyre_out_of_range_s += t - R->prev_t;
        if (!R->tyre_first[0]) {
            int b = 0;
            while (!(f & (1 << b))) b++;
            snprintf(R->tyre_first, sizeof R->tyre_first, "first at t = %.3f s, %s %s (kappa %.3g, alpha %.3g rad, "
                     "Fz %.0f N)", t, station(S, c), what[b], s->wheel[c].kappa, s->wheel[c].alpha, s->corner[c].fz);
        }
        return;
    }
}

/* The path travelled, as chords between the points the run looks at (output rows, input breaks,
 * events: run_track is called at each in time order), and the state at brake application. The
 * events themselves (0.3 g, rollover, the braking speeds, the stop) are root functions
 * (integrate.c), found where they happen whatever the output grid. */
void run_track(run_ctx *R, double t, const double *y) {
    const sim_layout *L = &R->S.L;
    const double *pos = y + L->pos, *vel = y + L->vel;
    if (!R->S.handling) return;
    if (R->tracked) R->path_m += hypot(pos[L->ix] - R->prev_X, pos[L->iy] - R->prev_Y);
    R->tracked = 1;
    R->prev_X = pos[L->ix];
    R->prev_Y = pos[L->iy];
    if (dr_braking(&R->S.dr, t) && R->brake_v0 < 0) { /* the root functions of the braking speeds go live */
        R->brake_v0 = R->S.brake_v0 = vel[L->ix];
        R->brake_x0 = R->path_m;
        R->S.root_v08 = R->S.root_v01 = 1;
    }
}

/* Handling columns and metrics of one row, appended to the row values v[*k]. */
static void handling_row(run_ctx *R, double t, const double *y, const sim_sample *s, double *v, int *k) {
    const sim *S = &R->S;
    const sim_layout *L = &S->L;
    const double *pos = y + L->pos, *vel = y + L->vel;
    int ns = S->vm.ns;
    double fzl = 0.0, fzr = 0.0; /* the tyre loads of the left (even stations) and right side */
    for (int c = 0; c < ns; c++) *(c % 2 ? &fzr : &fzl) += s->corner[c].fz;
    double ltr = (fzl + fzr) > 0 ? (fzr - fzl) / (fzl + fzr) : 0.0;
    double head[11] = { pos[L->ix], pos[L->iy], pos[L->ipsi] * RAD2DEG, vel[L->ix], vel[L->iy], s->ax, s->ay,
                        vel[L->ipsi] * RAD2DEG, vel[VH_PHI] * RAD2DEG, s->delta_sw_deg, ltr };
    for (int i = 0; i < 11; i++) v[(*k)++] = head[i];
    for (int c = 0; c < ns; c++) v[(*k)++] = s->wheel[c].fx;
    for (int c = 0; c < ns; c++) v[(*k)++] = s->wheel[c].fy;
    for (int c = 0; c < ns; c++) v[(*k)++] = s->wheel[c].kappa;
    for (int c = 0; c < ns; c++) v[(*k)++] = s->wheel[c].alpha * RAD2DEG;
    for (int c = 0; c < ns; c++) v[(*k)++] = y[L->w + c];
    v[(*k)++] = s->drive_Nm;
    for (int a = 0; a < S->vm.na; a++) v[(*k)++] = s->brake_Nm[a];
    ih_summary *m = &R->sum;
    if (fabs(ltr) > m->ltr_max) m->ltr_max = fabs(ltr);
    if (fabs(s->ay) > m->ay_max_mps2) m->ay_max_mps2 = fabs(s->ay);
    if (fabs(vel[L->ipsi] * RAD2DEG) > m->yaw_rate_max_dps) m->yaw_rate_max_dps = fabs(vel[L->ipsi] * RAD2DEG);
    /* two-wheel lift: every tyre of one side unloaded (the numerical criterion), or every one lifted
     * by at least the stop's lift height (for two axles: both tyres of a side) */
    double hmin = S->scn.lift_height_m;
    int off[2] = { 1, 1 }, up[2] = { 1, 1 };
    for (int c = 0; c < ns; c++) {
        off[c % 2] &= s->corner[c].fz <= 0;
        up[c % 2] &= s->corner[c].tyre_defl <= -hmin;
    }
    int side_off = off[0] || off[1], side_up = up[0] || up[1];
    if (side_off) { m->two_wheel_lift = 1; if (R->nrows > 0) m->lift_time_s += t - R->prev_t; }
    if (side_up) m->two_wheel_lift_height = 1;
    tyre_ranges(R, t, s);
    for (int c = 0; c < ns; c++)
        if (fabs(s->wheel[c].kappa) > m->wheel_slip_max) {
            m->wheel_slip_max = fabs(s->wheel[c].kappa);
            R->slip_max_t = t;
            R->slip_max_corner = c;
            R->slip_max_signed = s->wheel[c].kappa;
        }
    run_track(R, t, y);
}

/* Oil of each static group (m^3 at the reference density): the sum of its nodes' inventories. */
void run_group_oil(const sim *S, const double *y, double *oil) {
    for (int g = 0; g < S->net.ngroup; g++) oil[g] = 0.0;
    for (int i = 0; i < S->net.nnode; i++) oil[S->net.node[i].group] += y[S->L.p + i];
}

/* Largest relative drift of any group's oil from the trim (a conservation check of the run). */
double run_oil_drift(const sim *S, const double *oil0, const double *y) {
    double oil[FL_MAX_NODES], worst = 0.0;
    run_group_oil(S, y, oil);
    for (int g = 0; g < S->net.ngroup; g++) {
        if (!(oil0[g] > 0.0)) continue; /* a gas space without oil */
        worst = fmax(worst, fabs(oil[g] - oil0[g]) / oil0[g]);
    }
    return worst;
}

static void oil_drift(run_ctx *R, const double *y) {
    if (R->nrows == 0) run_group_oil(&R->S, y, R->oil0);
    double e = run_oil_drift(&R->S, R->oil0, y);
    if (e > R->sum.oil_mass_error_rel_max) R->sum.oil_mass_error_rel_max = e;
}

static void ride_metrics(run_ctx *R, const sim_sample *s, double az, double roll, double pitch) {
    ih_summary *m = &R->sum;
    R->az2_sum += az * az;
    if (fabs(az) > m->az_max_mps2) m->az_max_mps2 = fabs(az);
    if (fabs(roll) > m->roll_max_deg) m->roll_max_deg = fabs(roll);
    if (fabs(pitch) > m->pitch_max_deg) m->pitch_max_deg = fabs(pitch);
    for (int c = 0; c < R->S.vm.ns; c++) {
        if (s->corner[c].defl > m->defl_max_m) m->defl_max_m = s->corner[c].defl;
        if (s->corner[c].defl < m->defl_min_m) m->defl_min_m = s->corner[c].defl;
        if (s->corner[c].fz < m->fz_min_N) m->fz_min_N = s->corner[c].fz;
        if (s->corner[c].tyre_defl <= 0.0) m->wheel_lift = 1;
    }
}

/* Acceleration of the [comfort] point r = (x, y, z) from the CG in body axes: a_P = a_O + alpha x r
 * + omega x (omega x r), kept to first order in the roll and pitch motion and exact in the plane
 * (yaw rate r_z): a_x = ax + theta'' z - r_z' y - r_z^2 x, a_y = ay + r_z' x - phi'' z - r_z^2 y,
 * a_z = az + phi'' y - theta'' x (roll left up, pitch nose down: z_body = z + y phi - x theta,
 * docs/MODEL.md). The gravity component a seat accelerometer would see when the body tilts is not
 * included. */
static void seat_acc(const run_ctx *R, const double *y, const sim_sample *s, double *a) {
    const sim *S = &R->S;
    double x = S->scn.seat_x_m, yy = S->scn.seat_y_m, z = S->scn.seat_z_m;
    double p2 = s->acc[VH_PHI], q2 = s->acc[VH_THETA], r = 0, r2 = 0, ax = 0, ay = 0;
    if (S->handling) { r = y[S->L.vel + S->L.ipsi]; r2 = s->yaw_acc; ax = s->ax; ay = s->ay; }
    a[0] = ax + q2 * z - r2 * yy - r * r * x;
    a[1] = ay + r2 * x - p2 * z - r * r * yy;
    a[2] = s->acc[VH_Z] + p2 * yy - q2 * x;
}

/* The comfort grid: the output step divided into whole parts of at most RUN_COMFORT_DT, so every
 * output row is on it and the weightings (bilinear transforms of Annex A's stages) keep their gain
 * up to 80 Hz whatever the output step (0.01 s in the shipped handling scenarios); the CG's Wk
 * filter and the seat's six axes on it. */
void run_seat_init(run_ctx *R) {
    static const iso_weighting w[6] = { ISO_WD, ISO_WD, ISO_WK, ISO_WE, ISO_WE, ISO_WE };
    double step = R->S.scn.output_step_s;
    double parts = ceil(step / RUN_COMFORT_DT - 1e-9);
    R->comfort_dt = step / (parts >= 1 ? parts : 1);
    R->comfort_k = 0;
    R->comfort_n = 0;
    wk_init(&R->wk, R->comfort_dt);
    R->seat_on = 1;
    for (int i = 0; R->seat_on && i < 6; i++)
        if (iso_axis_init(&R->seat[i], w[i], R->comfort_dt) != 0) R->seat_on = 0;
}

/* The ISO 2631-1 axes at the seat: translations (Wd, Wd, Wk), roll, pitch and yaw (We). */
static void seat_metrics(run_ctx *R, const sim_sample *s, const double *a) {
    if (!R->seat_on) return;
    double in[6] = { a[0], a[1], a[2], s->acc[VH_PHI], s->acc[VH_THETA], R->S.handling ? s->yaw_acc : 0.0 };
    for (int i = 0; i < 6; i++) iso_axis_add(&R->seat[i], in[i]);
}

/* One comfort sample from s: its body accelerations (acc) and, for a handling run, its planar
 * accelerations and yaw acceleration (y: the state, for the yaw rate). */
static void comfort_add(run_ctx *R, const double *y, const sim_sample *s) {
    double a[3], aw = wk_step(&R->wk, s->acc[VH_Z]);
    R->wk2_sum += aw * aw;
    R->comfort_n++;
    seat_acc(R, y, s, a);
    seat_metrics(R, s, a);
}

void run_comfort_sample(run_ctx *R, double t, const double *y) {
    sim_sample s;
    sim_eval(&R->S, t, y, NULL, &s);
    comfort_add(R, y, &s);
}

/* A comfort sample from the velocity states' rates at t (ydot: CVODE's interpolant's first
 * derivative, CVodeGetDky k = 1) and, for a handling run, the state y there: the accelerations
 * without evaluating the model. The ride core's are the rates of its velocities; the planar ones
 * follow from the body-frame equations of sim.c (du/dt = ax + v r, dv/dt = ay - u r, dr/dt the yaw
 * acceleration), so ax = du/dt - v r and ay = dv/dt + u r. */
void run_comfort_rates(run_ctx *R, const double *y, const double *ydot) {
    const sim_layout *L = &R->S.L;
    sim_sample s;
    /* the body's heave, roll and pitch rates, and u, v, r's: all comfort_add reads, and all that
     * integrate.c's comfort_at fills */
    for (int i = 0; i < 3; i++) s.acc[VH_Z + i] = ydot[L->vel + VH_Z + i];
    if (R->S.handling) {
        double u = y[L->vel + L->ix], v = y[L->vel + L->iy], r = y[L->vel + L->ipsi];
        s.ax = ydot[L->vel + L->ix] - v * r;
        s.ay = ydot[L->vel + L->iy] + u * r;
        s.yaw_acc = ydot[L->vel + L->ipsi];
    }
    comfort_add(R, y, &s);
}

/* How much a pipe's fluid inertia matters: per oil pipe the peak inertial pressure rho L / A |dQ/dt|
 * and the peak friction loss (src/fluid/pipe.c's law) over the run, whether the pipe's inertance is
 * modelled or not. With inertance dQ/dt is the state equation's (dp - loss) / I; without, the
 * difference of the quasi-static flows of two rows (the output grid must resolve the motion). */
static void pipe_inertia(run_ctx *R, double t, const double *y, const sim_sample *s) {
    const fl_network *N = &R->S.net;
    const double *q = y + R->S.L.q;
    for (int k = 0; k < N->nedge; k++) {
        const fl_edge *e = &N->edge[k];
        if (e->kind != FL_EDGE_PIPE) continue;
        double dp = s->p[e->a] - s->p[e->b];
        double Q = e->q >= 0 ? q[e->q] : fl_pipe_flow(&N->fluid, e->length_m, e->diameter_m, dp, NULL);
        double loss = fl_pipe_loss(&N->fluid, e->length_m, e->diameter_m, Q, NULL);
        double I = N->fluid.rho_kg_per_m3 * e->length_m / e->area_m2, dQ = NAN;
        if (e->q >= 0 && e->I_kg_per_m4 > 0) dQ = (dp - loss) / e->I_kg_per_m4;
        else if (R->nrows > 0 && t > R->prev_t) dQ = (Q - R->pipe_q_prev[k]) / (t - R->prev_t);
        if (isfinite(dQ)) R->pipe_in_max[k] = fmax(R->pipe_in_max[k], I * fabs(dQ));
        R->pipe_loss_max[k] = fmax(R->pipe_loss_max[k], fabs(loss));
        R->pipe_q_prev[k] = Q;
    }
    for (int i = 0; i < N->nnode; i++) R->node_dp_max[i] = fmax(R->node_dp_max[i], fabs(s->p[i] - R->p_trim[i]));
}

/* Real nitrogen outside its fit's range (docs/MODEL.md, Real nitrogen): per nitrogen gas space its
 * p_abs and gas temperature (thermal: the node's T; polytropic: T_w (Vg0 / Vg)^(gas_n - 1) on its
 * path), and the row farthest outside 200-450 K, 0-30 MPa by the larger relative excursion. */
static void n2_range(run_ctx *R, double t, const sim_sample *s) {
    const fl_network *N = &R->S.net;
    for (int i = 0; i < N->nnode; i++) {
        const fl_node *n = &N->node[i];
        if (!(n->Vg0_m3 > 0.0) || n->eos != IH_EOS_NITROGEN) continue;
        double P = s->p[i] + IH_PATM_PA, T = N->fluid.gas_T_K;
        if (n->thermal) T = s->Tgas[i];
        else if (N->fluid.gas_n != 1.0) {
            double Vg = fl_gas_volume(N, n, s->p[i]);
            if (Vg > 0.0) T *= pow(n->Vg0_m3 / Vg, N->fluid.gas_n - 1.0);
        }
        double out = fmax(P / FL_N2_P_MAX_PA - 1.0, fmax(T / FL_N2_T_MAX_K - 1.0, 1.0 - T / FL_N2_T_MIN_K));
        if (out > R->n2_out) R->n2_out = out, R->n2_node = i, R->n2_p = P, R->n2_T = T, R->n2_t = t;
    }
}

/* The row's values in column order. */
static int fill_row(run_ctx *R, double t, const double *y, const sim_sample *s) {
    const sim *S = &R->S;
    const double *pos = y + S->L.pos, *p0 = R->y0 + S->L.pos;
    double roll = (pos[VH_PHI] - p0[VH_PHI]) * RAD2DEG, pitch = (pos[VH_THETA] - p0[VH_THETA]) * RAD2DEG;
    double *v = R->row;
    int k = 0;
    double head[7] = { t, pos[VH_Z] - p0[VH_Z], roll, pitch, s->acc[VH_Z], s->acc[VH_PHI], s->acc[VH_THETA] };
    for (int i = 0; i < 7; i++) v[k++] = head[i];
    for (int c = 0; c < S->vm.ns; c++) v[k++] = s->corner[c].defl;
    for (int c = 0; c < S->vm.ns; c++) v[k++] = s->corner[c].ddefl;
    for (int c = 0; c < S->vm.ns; c++) v[k++] = S->seal[c] ? s->ffluid[c] + s->corner[c].fstop + s->ffric[c] : s->ffluid[c] + s->corner[c].fstop;
    for (int c = 0; c < S->vm.ns; c++) v[k++] = s->corner[c].fz;
    for (int c = 0; c < S->vm.ns; c++) v[k++] = pos[VH_ZU + c] - p0[VH_ZU + c];
    for (int c = 0; c < S->vm.ns; c++) v[k++] = s->corner[c].tyre_defl + pos[VH_ZU + c];
    if (S->handling) handling_row(R, t, y, s, v, &k);
    for (int i = 0; i < S->net.nnode; i++) v[k++] = s->p[i]; /* chamber pressures, not the states */
    for (int i = S->L.q; i < S->L.q + S->net.nq; i++) v[k++] = y[i];
    for (int c = 0; c < S->vm.ns; c++)
        if (S->seal[c]) v[k++] = s->ffric[c];
    for (int i = 0; i < S->net.nnode; i++)
        if (S->net.node[i].thermal) v[k++] = s->Tgas[i];
    double a[3];
    seat_acc(R, y, s, a);
    for (int i = 0; i < 3; i++) v[k++] = a[i];
    ride_metrics(R, s, s->acc[VH_Z], roll, pitch);
    return k;
}

void run_observe(run_ctx *R, double t, const double *y) {
    sim_sample s;
    sim_eval(&R->S, t, y, NULL, &s); /* the sample only: no state rates, and no change to S->diag */
    int n = fill_row(R, t, y, &s);
    oil_drift(R, y);
    pipe_inertia(R, t, y, &s);
    if (R->S.net.n2) n2_range(R, t, &s);
    fl_network_diagnose(&R->S.net, s.p, y + R->S.L.q, R->pipe_q_prev, &R->S.diag); /* the pipes' flows of pipe_inertia */
    if (R->have_files && R->S.scn.output_trace) {
        if (R->trace_len + 41 * (size_t)n + 1 > sizeof R->trace_buf) run_flush_trace(R); /* n <= RUN_MAX_COLS */
        R->trace_len += io_fmt_row(R->trace_buf + R->trace_len, R->row, n);
    }
    const ih_run_options *o = R->opt;
    if (o && o->on_row && o->on_row(o->user, n, R->row) != 0) {
        R->user_stop = R->stop_now = 1;
        snprintf(R->end_reason, sizeof R->end_reason, "stopped by the caller");
    }
    R->prev_t = t;
    R->nrows++;
}

void run_flush_trace(run_ctx *R) {
    if (R->trace_len > 0 && R->have_files) fwrite(R->trace_buf, 1, R->trace_len, R->files.trace.f);
    R->trace_len = 0;
}

void run_report_event(run_ctx *R, const sim_event *e) {
    static const char *const kind[] = { "bump_stop", "rebound_stop", "tyre" };
    const ih_run_options *o = R->opt;
    if (!o || !o->on_event) return;
    ih_event ev = { e->t, e->corner, kind[e->kind],
                    e->kind == EV_TYRE ? (e->on ? "lift_off" : "touch_down") : (e->on ? "contact" : "release") };
    if (o->on_event(o->user, &ev) != 0) {
        R->user_stop = R->stop_now = 1;
        snprintf(R->end_reason, sizeof R->end_reason, "stopped by the caller");
    }
}

void run_finish_metrics(run_ctx *R, int integ) {
    ih_summary *m = &R->sum;
    if (integ != 0) m->sim_s = m->fail_time_s;
    else if (!R->stop_now) m->sim_s = R->S.scn.duration_s;
    else m->sim_s = R->prev_t;
    m->az_rms_mps2 = R->nrows ? sqrt(R->az2_sum / (double)R->nrows) : 0.0;
    /* the weighting needs at least 200 samples per second to reach 80 Hz */
    m->az_wk_rms_mps2 = R->comfort_n > 0 ? sqrt(R->wk2_sum / (double)R->comfort_n) : NAN; /* on the comfort grid (< 0: withdrawn) */
    m->nevents = R->S.nevents_total;
    R->pipe_inertia_ratio_max = NAN;
    for (int k = 0; k < R->S.net.nedge; k++)
        if (R->S.net.edge[k].kind == FL_EDGE_PIPE && R->pipe_loss_max[k] > 0) {
            double r = R->pipe_in_max[k] / R->pipe_loss_max[k];
            if (!(r <= R->pipe_inertia_ratio_max)) R->pipe_inertia_ratio_max = r;
        }
    /* whether inertance would change the forces: the inertial pressure against the pressure swing
     * of the chambers the pipe joins (the strut forces are p A; docs/MODEL.md, Pipes) */
    R->pipe_inertia_force_ratio_max = NAN;
    for (int k = 0; k < R->S.net.nedge; k++) {
        const fl_edge *e = &R->S.net.edge[k];
        double sw = fmax(R->node_dp_max[e->a], R->node_dp_max[e->b]);
        if (e->kind != FL_EDGE_PIPE || !(sw > 0)) continue;
        double r = R->pipe_in_max[k] / sw;
        if (!(r <= R->pipe_inertia_force_ratio_max)) R->pipe_inertia_force_ratio_max = r;
    }
    m->wall_s = R->phase_s[1] + R->phase_s[2];
    m->output_s = R->output_s;
    /* the solver's speed: trim and integration, without formatting and writing the trace rows */
    double solve = m->wall_s - R->output_s;
    m->realtime_factor = solve > 0 ? m->sim_s / solve : 0.0;
    m->realtime_factor_total = m->wall_s > 0 ? m->sim_s / m->wall_s : 0.0;
    m->fishhook_amplitude_deg = R->fishhook_amplitude_deg;
    /* mean fully developed deceleration, ECE R13 Annex 4: (vb^2 - ve^2) / (2 (se - sb)) between
     * 0.8 and 0.1 of the speed at brake application */
    if (!isnan(R->x_at_08) && !isnan(R->x_at_01) && R->x_at_01 > R->x_at_08) {
        double vb = 0.8 * R->brake_v0, ve = 0.1 * R->brake_v0;
        m->mean_decel_mps2 = (vb * vb - ve * ve) / (2.0 * (R->x_at_01 - R->x_at_08));
    }
    m->model = R->S.scn.model;
    snprintf(m->end_reason, sizeof m->end_reason, "%s", integ != 0 ? "solver failure" :
             (R->end_reason[0] ? R->end_reason : "duration"));
}
