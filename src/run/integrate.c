/* CVODE for one run: set-up, the stepping loop between input breaks, root events, restarts at the
 * fishhook's countersteer, and the diagnosis of a failure.
 * Invariants: output rows come from CVodeGetDky on a fixed time grid, so they do not depend on the
 * step sequence's alignment; every SUNDIALS return code goes through check_flag; counters span
 * restarts (CVodeReInit zeroes CVODE's); the step and wall-clock limits are per run. */
#include <cvode/cvode.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/core.h"
#include "run/run_internal.h"
#include "core/sun_compat.h"
#include "solver/nls_broyden.h"

double run_now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One place that checks SUNDIALS return codes (the CVODE examples' check_retval). */
static int check_flag(int flag, const char *call) {
    if (flag >= 0) return 0;
    const char *m = ih_sun_last_message();
    ih_set_error("%s failed with flag %d%s%s", call, flag, m[0] ? ": " : "", m);
    return -1;
}

/* CVODE's user data is the run context; the model is its sim. */
static int rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
    return sim_eval(&((run_ctx *)user)->S, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), NULL);
}

static int jac_fn(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user, N_Vector t1, N_Vector t2,
                  N_Vector t3) {
    (void)t2, (void)t3;
    run_ctx *R = user;
    if (!R->ls.analytic && CVodeGetErrWeights(R->cv, t1) != CV_SUCCESS) return -1;
    return ih_linsol_jacobian(&R->ls, &R->S, t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy), N_VGetArrayPointer(t1), J);
}

static int root_fn(sunrealtype t, N_Vector y, sunrealtype *g, void *user) {
    sim_roots(&((run_ctx *)user)->S, t, N_VGetArrayPointer(y), g);
    return 0;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Times at which a wheel meets a kink of the road, or the driver's input has one: CVODE stops
 * there instead of stepping over. */
void run_find_breaks(run_ctx *R) {
    if (R->S.handling) {
        R->nbreak = dr_breaks(&R->S.dr, R->S.scn.duration_s, R->breaks, RUN_MAX_BREAKS);
        qsort(R->breaks, (size_t)R->nbreak, sizeof(double), cmp_double);
        return;
    }
    double s[RUN_MAX_BREAKS / 2];
    int ns = rd_breaks(&R->S.road, s, RUN_MAX_BREAKS / 2);
    double T = R->S.scn.duration_s, u = R->S.speed_mps;
    R->nbreak = 0;
    if (u <= 0.0) return;
    for (int i = 0; i < ns; i++)
        for (int a = 0; a < R->S.vm.na; a++) {
            double t = (s[i] - R->S.vm.s0[2 * a]) / u;
            if (t > 0.0 && t < T && R->nbreak < RUN_MAX_BREAKS) R->breaks[R->nbreak++] = t;
        }
    qsort(R->breaks, (size_t)R->nbreak, sizeof(double), cmp_double);
}

/* A thermal node's T* tolerance (K): the temperature change that moves its design pressure by
 * atol_p (p_abs is proportional to T* at a fixed gas volume). */
double run_thermal_atol(double atol_p_Pa, double p_design_Pa, double T_w_K) {
    return atol_p_Pa / (p_design_Pa + IH_PATM_PA) * T_w_K;
}

/* A T* state's error weight: relative to its change from the trim y0, as the pressures'. */
double run_thermal_weight(double rtol, double y, double y0, double atol) { return 1.0 / (rtol * fabs(y - y0) + atol); }

static void set_tolerances(run_ctx *R) {
    const ih_solver_def *sv = &R->S.scn.solver;
    const sim_layout *L = &R->S.L;
    double *a = N_VGetArrayPointer(R->atol);
    for (int i = 0; i < L->npos; i++) {
        int ang = i == VH_PHI || i == VH_THETA || i == L->ipsi;
        a[L->pos + i] = ang ? sv->atol_ang_rad : sv->atol_pos_m;
        a[L->vel + i] = ang ? sv->atol_rate_radps : sv->atol_vel_mps;
    }
    if (R->S.handling) {
        for (int c = 0; c < R->S.vm.ns; c++) a[L->w + c] = sv->atol_vel_mps; /* rad/s */
        for (int b = 0; b < R->S.vm.na; b++) a[L->brk + b] = 1e-3;          /* N m */
        a[L->pi] = sv->atol_pos_m;                                           /* m */
        if (L->rel >= 0)
            for (int i = 0; i < 2 * R->S.vm.ns; i++) a[L->rel + i] = 1e-7;
    }
    for (int i = L->p; i < L->q; i++) a[i] = sv->atol_p_Pa; /* Pa: applied through each node's capacitance */
    /* the trim's chamber pressures: the reference of the pressures' relative tolerance (ewt_fn) */
    double defl[IH_MAX_STATION], dd;
    for (int c = 0; c < R->S.vm.ns; c++) vh_corner_kinematics(&R->S.vm, R->y0 + L->pos, R->y0 + L->vel, c, &defl[c], &dd);
    if (fl_pressures(&R->S.net, R->y0 + L->p, defl, R->p_trim, NULL) != 0)
        for (int i = 0; i < R->S.net.nnode; i++) R->p_trim[i] = R->S.net.node[i].p_design_Pa;
    for (int i = L->q; i < L->th; i++) a[i] = sv->atol_q_m3ps;
    for (int i = 0; i < R->S.net.nnode; i++) { /* T* (K): the temperature change that moves the pressure by atol_p */
        const fl_node *n = &R->S.net.node[i];
        if (n->thermal) a[L->th + n->th] = run_thermal_atol(sv->atol_p_Pa, n->p_design_Pa, R->S.net.fluid.gas_T_K);
    }
}

/* CVODE's error weights (CVodeWFtolerances): 1 / (rtol |y_i| + atol_i), except for the oil
 * inventories, whose error is measured in pressure: a change dv of node i is a pressure change
 * dv / c_i (c_i its capacitance), so w_i = 1 / ((rtol |p_i - p_trim,i| + atol_p) c_i). The
 * pressure accuracy is thus that of a pressure-state formulation, while the states keep the oil
 * exactly; the relative part is of the pressure's change from the trim, not of its level (the
 * flows follow pressure differences: rtol |p| let a 5 MPa node err by 500 Pa at rtol 1e-4, a
 * hundred laminar ranges of the valves, which fed energy into a free decay; docs/MODEL.md). */
static int ewt_fn(N_Vector yv, N_Vector wv, void *user) {
    run_ctx *R = user;
    const sim *S = &R->S;
    const sim_layout *L = &S->L;
    const double *y = N_VGetArrayPointer(yv), *a = N_VGetArrayPointer(R->atol);
    double *w = N_VGetArrayPointer(wv), rtol = S->scn.solver.rtol;
    for (int i = 0; i < L->n; i++) w[i] = 1.0 / (rtol * fabs(y[i]) + a[i]);
    double defl[IH_MAX_STATION], dd, p[FL_MAX_NODES], cap[FL_MAX_NODES];
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, y + L->pos, y + L->vel, c, &defl[c], &dd);
    int bad = fl_pressures_caps(&S->net, y + L->p, defl, p, cap);
    for (int i = 0; i < S->net.nnode; i++) {
        double dp = bad ? 0.0 : p[i] - R->p_trim[i];
        double ci = bad ? fl_node_capacitance(&S->net, i, y + L->p, defl) : cap[i];
        w[L->p + i] = 1.0 / ((rtol * fabs(dp) + a[L->p + i]) * ci);
    }
    for (int i = L->th; i < L->n; i++) /* thermal temperatures: relative to their change from the trim, as pressures */
        w[i] = run_thermal_weight(rtol, y[i], R->y0[i], a[i]);
    return 0;
}

static int setup_options(run_ctx *R) {
    const ih_solver_def *sv = &R->S.scn.solver;
    if (check_flag(CVodeSetMaxStep(R->cv, sv->max_step_s), "CVodeSetMaxStep")) return -1;
    if (check_flag(CVodeSetMaxNumSteps(R->cv, sv->max_steps), "CVodeSetMaxNumSteps")) return -1;
    /* a Newton tighter than CVODE's default 0.1: the valves' laminar range is a few pascals, so a
     * loosely converged corrector meets the turbulent law's square root near flow reversal and
     * chatters (docs/MODEL.md, solver) */
    if (check_flag(CVodeSetNonlinConvCoef(R->cv, sv->nonlin_conv_coef), "CVodeSetNonlinConvCoef")) return -1;
    /* with Broyden's update the iteration converges superlinearly even on a stale Jacobian, so it
     * is worth more iterations than CVODE's 3 before a new Jacobian (docs/MODEL.md, solver) */
    if (check_flag(CVodeSetMaxNonlinIters(R->cv, (int)sv->max_newton_iters), "CVodeSetMaxNonlinIters")) return -1;
    /* the 0.3 g root costs an evaluation of the model each time it is looked at: live in steered
     * manoeuvres until found */
    R->S.root_0p3g = R->S.handling && R->S.scn.steer.kind != IH_STEER_NONE;
    return check_flag(CVodeRootInit(R->cv, R->S.nroot, root_fn), "CVodeRootInit");
}

int run_setup_cvode(run_ctx *R) {
    sim *S = &R->S;
    int n = S->L.n;
    if (ih_sun_context(&R->sun) != 0) { ih_set_error("cannot create a SUNDIALS context"); return -1; }
    R->y = N_VNew_Serial(n, R->sun);
    R->yout = N_VNew_Serial(n, R->sun);
    R->ydout = N_VNew_Serial(n, R->sun);
    R->atol = N_VNew_Serial(n, R->sun);
    if (!R->y || !R->yout || !R->ydout || !R->atol) { ih_set_error("out of memory"); return -1; }
    memcpy(N_VGetArrayPointer(R->y), R->y0, (size_t)n * sizeof(double));
    set_tolerances(R);
    R->cv = CVodeCreate(CV_BDF, R->sun);
    if (!R->cv) { ih_set_error("CVodeCreate failed"); return -1; }
    ih_cvode_quiet(R->cv);
    if (check_flag(CVodeInit(R->cv, rhs_fn, 0.0, R->y), "CVodeInit")) return -1;
    if (check_flag(CVodeSetUserData(R->cv, R), "CVodeSetUserData")) return -1;
    if (check_flag(CVodeWFtolerances(R->cv, ewt_fn), "CVodeWFtolerances")) return -1;
    if (ih_linsol_create(&R->ls, S, R->y, S->scn.solver.linear_solver, S->scn.solver.jacobian, R->sun) != 0) return -1;
    if (check_flag(CVodeSetLinearSolver(R->cv, R->ls.LS, R->ls.A), "CVodeSetLinearSolver")) return -1;
    if (R->ls.own_jacobian && check_flag(CVodeSetJacFn(R->cv, jac_fn), "CVodeSetJacFn")) return -1;
    if (S->scn.solver.newton == IH_NEWTON_BROYDEN) {
        if (!(R->nls = ih_nls_broyden(R->y, (int)S->scn.solver.max_newton_iters, R->sun))) {
            ih_set_error("out of memory");
            return -1;
        }
        if (check_flag(CVodeSetNonlinearSolver(R->cv, R->nls), "CVodeSetNonlinearSolver")) return -1;
    }
    return setup_options(R);
}

void run_free_cvode(run_ctx *R) {
    CVodeFree(&R->cv);
    SUNNonlinSolFree(R->nls); /* after CVODE, which does not own it */
    R->nls = NULL;
    ih_linsol_free(&R->ls);
    N_VDestroy(R->y);
    N_VDestroy(R->yout);
    N_VDestroy(R->ydout);
    N_VDestroy(R->atol);
    SUNContext_Free(&R->sun);
    R->y = R->yout = R->ydout = R->atol = NULL;
}

/* The interpolant of the step just taken, in the velocities a comfort sample reads, as its Taylor
 * polynomial about the step's end tn: cp[j] = y^(j)(tn) / j! from CVodeGetDky at tn, j = 0..q (q
 * the order the step used, which the Nordsieck array keeps until the next step). This is the
 * polynomial CVodeGetDky sums, to rounding, so a sample costs a few multiplications per velocity
 * instead of sums over the whole state of the Nordsieck array (y' and, for handling, y). Worth it
 * when the step holds more samples than the q + 2 sums it costs (a handling sample is two sums);
 * otherwise (cp_ok = 2) the samples call CVodeGetDky. 0, or -1 when CVODE refuses. */
/* observe.c's comfort_add reads these velocities: z, roll, pitch, and for handling u, v, r */
static int comfort_vel(const sim_layout *L, int i) {
    const int k[6] = { VH_Z, VH_PHI, VH_THETA, L->ix, L->iy, L->ipsi };
    return k[i];
}
static int comfort_poly_off; /* the tests' reference: every sample from CVodeGetDky (run_comfort_poly_enable) */

void run_comfort_poly_enable(int on) { comfort_poly_off = !on; }

static int comfort_poly(run_ctx *R, double t) {
    if (R->cp_ok) return 0;
    int q = 0;
    double tn = 0.0, hu = 0.0;
    if (CVodeGetLastOrder(R->cv, &q) < 0 || CVodeGetCurrentTime(R->cv, &tn) < 0 || CVodeGetLastStep(R->cv, &hu) < 0 ||
        q < 1 || q > RUN_MAX_ORDER)
        return -1;
    double m = floor((tn - t) / R->comfort_dt + 1e-9) + 1.0; /* the step's samples from t on */
    R->cp_ok = 2;
    if (comfort_poly_off || m * (R->S.handling ? 2.0 : 1.0) <= q + 2) return 0;
    int nv = R->S.handling ? 6 : 3, vel = R->S.L.vel;
    double fact = 1.0;
    for (int j = 0; j <= q; j++) {
        fact *= j > 0 ? j : 1;
        if (CVodeGetDky(R->cv, tn, j, R->ydout) < 0) return -1;
        const double *d = N_VGetArrayPointer(R->ydout);
        for (int i = 0; i < 6; i++) R->cp[j][i] = i < nv ? d[vel + comfort_vel(&R->S.L, i)] / fact : 0.0;
    }
    R->cp_q = q;
    R->cp_tn = tn;
    R->cp_t0 = tn - hu - 100.0 * DBL_EPSILON * (fabs(tn) + fabs(hu)); /* CVodeGetDky's own slack */
    R->cp_ok = 1;
    return 0;
}

/* The velocities a comfort sample reads (into v) and their rates (into a) at t, at their places of
 * full state vectors. 0, or -1 when CVODE refuses t (outside the step). */
static int comfort_at(run_ctx *R, double t, N_Vector v, N_Vector a) {
    if (comfort_poly(R, t) != 0) return -1;
    if (R->cp_ok == 2)
        return CVodeGetDky(R->cv, t, 1, a) < 0 || (R->S.handling && CVodeGetDky(R->cv, t, 0, v) < 0) ? -1 : 0;
    if (t < R->cp_t0 || t > R->cp_tn + 100.0 * DBL_EPSILON * (fabs(R->cp_tn) + 1.0)) return -1;
    int nv = R->S.handling ? 6 : 3, vel = R->S.L.vel, q = R->cp_q;
    double x = t - R->cp_tn, *pv = N_VGetArrayPointer(v), *pa = N_VGetArrayPointer(a), y[6], d[6];
    for (int i = 0; i < 6; i++) y[i] = R->cp[q][i], d[i] = 0.0;
    for (int j = q - 1; j >= 0; j--) /* Horner, the derivative alongside */
        for (int i = 0; i < 6; i++) {
            d[i] = d[i] * x + y[i];
            y[i] = y[i] * x + R->cp[j][i];
        }
    for (int i = 0; i < nv; i++) {
        pv[vel + comfort_vel(&R->S.L, i)] = y[i];
        pa[vel + comfort_vel(&R->S.L, i)] = d[i];
    }
    return 0;
}

/* The comfort grid's samples up to tc, from the dense output (within the last step). Should the
 * interpolant refuse a time (it cannot: each is within the step just taken), the comfort figures
 * are withdrawn (NaN, null in summary.json) rather than computed from the samples before it. */
static void emit_comfort(run_ctx *R, double tc) {
    for (;;) {
        double t = (double)R->comfort_k * R->comfort_dt;
        if (t > tc + 1e-12 || R->stop_now || R->comfort_n < 0) return;
        if (R->comfort_k == 0) run_comfort_sample(R, 0.0, R->y0);
        else if (comfort_at(R, t, R->yout, R->ydout) < 0) { /* u, v, r for ax, ay */
            R->comfort_n = -1;
            R->seat_on = 0;
            return;
        } else run_comfort_rates(R, N_VGetArrayPointer(R->yout), N_VGetArrayPointer(R->ydout));
        R->comfort_k++;
    }
}

/* Emit every output time up to the integrator's current time tn. */
static void emit_outputs(run_ctx *R, double tn, double dt, long *k, long kmax) {
    double t0 = -1.0;
    if (R->rows_off) return;
    while (*k <= kmax && (double)(*k) * dt <= tn + 1e-12 && !R->stop_now) {
        if (t0 < 0) t0 = run_now_s();
        double tout = (double)(*k) * dt;
        emit_comfort(R, tout); /* the comfort samples up to the row, in time order */
        if (CVodeGetDky(R->cv, tout, 0, R->yout) < 0) break;
        run_observe(R, tout, N_VGetArrayPointer(R->yout));
        (*k)++;
    }
    if (!R->stop_now && *k <= kmax) emit_comfort(R, fmin(tn, (double)kmax * dt));
    if (t0 >= 0) R->output_s += run_now_s() - t0; /* the trace's share of the integrate phase */
}

/* What a root return asks of the loop. */
enum { ROOT_GO_ON = 0, ROOT_RESTART = 1, ROOT_STOP = 2 };

/* The contact events of a root return (stops and tyres), to the events list and the callback. */
static void record_contacts(run_ctx *R, double t, const int *info) {
    sim *S = &R->S;
    for (int i = 0; i < S->hroot; i++) {
        if (!info[i]) continue;
        S->nevents_total++;
        sim_event e = { t, i / 3, (sim_event_kind)(i % 3), 0 };
        /* stops: g rising = contact; tyre: g falling = lift-off */
        e.on = e.kind == EV_TYRE ? info[i] < 0 : info[i] > 0;
        if (e.kind == EV_TYRE && e.on) R->sum.wheel_lift = 1;
        if (S->nevents < SIM_MAX_EVENTS) S->events[S->nevents++] = e;
        run_report_event(R, &e);
    }
}

static int stop_run(run_ctx *R, const char *why) {
    R->stop_now = 1;
    snprintf(R->end_reason, sizeof R->end_reason, "%s", why);
    return ROOT_STOP;
}

/* The handling events at the root time t (state y): each root function falls through zero at
 * its event (sim.c, handling_roots); the metric is taken at the root, not at an output row. */
static int handling_events(run_ctx *R, double t, const double *y, const int *info) {
    sim *S = &R->S;
    ih_summary *m = &R->sum;
    int act = ROOT_GO_ON;
    run_track(R, t, y);
    info += S->hroot; /* the handling roots follow the contact roots */
    if (info[SIM_ROOT_0P3G] < 0 && S->root_0p3g) {
        S->root_0p3g = 0;
        m->delta_sw_0p3g_deg = fabs(dr_handwheel_deg(&S->dr, t));
        if (R->stop_on_0p3g) act = stop_run(R, "0.3 g reached");
    }
    if (info[SIM_ROOT_V08] < 0 && S->root_v08) { S->root_v08 = 0; R->x_at_08 = R->path_m; }
    if (info[SIM_ROOT_V01] < 0 && S->root_v01) { S->root_v01 = 0; R->x_at_01 = R->path_m; }
    if (info[SIM_ROOT_STOPPED] < 0 && dr_braking(&S->dr, t) && R->brake_v0 > 0) {
        m->stopping_distance_m = R->path_m - R->brake_x0;
        act = stop_run(R, "stopped");
    }
    if (info[SIM_ROOT_ROLLOVER] < 0 && !m->rollover) {
        m->rollover = 1;
        m->rollover_time_s = t;
        act = stop_run(R, "rollover");
    }
    if (act == ROOT_GO_ON && info[SIM_ROOT_FISHHOOK] && dr_waiting_for_roll_rate(&S->dr, t)) {
        S->dr.t_switch = t;
        act = ROOT_RESTART;
    }
    return act;
}

/* A root return at t: the contact events, and for handling models its events, after the output
 * rows up to t (the path is tracked in time order). ROOT_GO_ON, ROOT_RESTART (the fishhook's
 * countersteer starts at t) or ROOT_STOP (the run ends at t). */
static int record_roots(run_ctx *R, double t, double dt, long *k, long kmax) {
    int info[SIM_NROOT_MAX] = { 0 };
    sim *S = &R->S;
    if (CVodeGetRootInfo(R->cv, info) < 0) return ROOT_GO_ON;
    record_contacts(R, t, info);
    if (!S->handling) return ROOT_GO_ON;
    emit_outputs(R, t, dt, k, kmax);
    return handling_events(R, t, N_VGetArrayPointer(R->y), info);
}

/* Name the state that dominated the local error estimate: where the solver diverged. */
static void diagnose(run_ctx *R, double t, int flag) {
    sim *S = &R->S;
    N_Vector w = N_VClone(R->y), e = N_VClone(R->y);
    int worst = -1;
    if (w && e && CVodeGetErrWeights(R->cv, w) >= 0 && CVodeGetEstLocalErrors(R->cv, e) >= 0) {
        double big = -1.0, *wv = N_VGetArrayPointer(w), *ev = N_VGetArrayPointer(e);
        for (int i = 0; i < S->L.n; i++)
            if (fabs(wv[i] * ev[i]) > big) { big = fabs(wv[i] * ev[i]); worst = i; }
    }
    char name[96] = "unknown state";
    double val = NAN;
    if (worst >= 0) {
        sim_state_name(S, worst, name, sizeof name);
        val = N_VGetArrayPointer(R->y)[worst];
    }
    char *fname = CVodeGetReturnFlagName(flag);
    snprintf(R->fail_msg, sizeof R->fail_msg,
             "solver failure at t = %.6f s (%s): largest local error in %s (value %.6g); trace kept up to the failure",
             t, fname ? fname : "?", name, val);
    free(fname);
    N_VDestroy(w);
    N_VDestroy(e);
}

/* CVODE's counters of the current segment (zeroed by CVodeReInit), in the order of banked[]. */
static void segment_counters(const run_ctx *R, long c[6]) {
    for (int i = 0; i < 6; i++) c[i] = 0;
    CVodeGetNumSteps(R->cv, &c[0]);
    CVodeGetNumRhsEvals(R->cv, &c[1]);
    CVodeGetNumJacEvals(R->cv, &c[2]);
    CVodeGetNumLinRhsEvals(R->cv, &c[3]);
    CVodeGetNumErrTestFails(R->cv, &c[4]);
    CVodeGetNumNonlinSolvConvFails(R->cv, &c[5]);
}

void run_collect_stats(run_ctx *R) {
    long c[6];
    ih_summary *m = &R->sum;
    segment_counters(R, c);
    m->steps = R->banked[0] + c[0];
    m->rhs_evals = R->banked[1] + c[1];
    m->jac_evals = R->banked[2] + c[2];
    m->rhs_evals_jac = R->banked[3] + c[3] + R->ls.rhs_evals; /* CVODE's quotients, or ihsim's */
    m->err_test_fails = R->banked[4] + c[4];
    m->nonlin_fails = R->banked[5] + c[5];
}

/* Restart the integrator at (t, y) keeping the run's totals. */
static int restart(run_ctx *R, double t) {
    long c[6];
    segment_counters(R, c);
    for (int i = 0; i < 6; i++) R->banked[i] += c[i];
    R->restarts++;
    return check_flag(CVodeReInit(R->cv, t, R->y), "CVodeReInit");
}

static int next_stop(run_ctx *R, int *ib, double t) {
    while (*ib < R->nbreak && R->breaks[*ib] <= t + 1e-12) (*ib)++;
    double tstop = *ib < R->nbreak ? R->breaks[*ib] : R->S.scn.duration_s;
    return check_flag(CVodeSetStopTime(R->cv, tstop), "CVodeSetStopTime");
}

/* A limit of the run's own (steps over all segments, wall clock): 1 with the message set. */
static int over_limit(run_ctx *R, double t, double t_wall0) {
    long nst = 0;
    CVodeGetNumSteps(R->cv, &nst);
    const ih_solver_def *sv = &R->S.scn.solver;
    if (nst + R->banked[0] > sv->max_steps) {
        snprintf(R->fail_msg, sizeof R->fail_msg, "solver failure at t = %.6f s: step limit solver.max_steps = %ld "
                 "reached; trace kept up to the failure", t, sv->max_steps);
        return 1;
    }
    if (run_now_s() - t_wall0 > sv->max_wall_s) {
        double h = 0.0;
        CVodeGetLastStep(R->cv, &h);
        snprintf(R->fail_msg, sizeof R->fail_msg, "solver failure at t = %.6f s: wall-clock limit solver.max_wall_s = %g s "
                 "reached (last step %.3g s: the solver stalled); trace kept up to the failure", t, sv->max_wall_s, h);
        return 1;
    }
    return 0;
}

int run_integrate(run_ctx *R) {
    double T = R->S.scn.duration_s, dt = R->S.scn.output_step_s, t = 0.0, t_wall0 = run_now_s();
    long kmax = (long)floor(T / dt + 1e-9), k = 1;
    int ib = 0;
    if (R->rows_off) R->comfort_n = -1, R->seat_on = 0; /* no comfort figures either */
    else {
        emit_comfort(R, 0.0);
        run_observe(R, 0.0, R->y0);
    }
    if (R->stop_now) { R->sum.sim_s = 0.0; return 0; }
    if (next_stop(R, &ib, 0.0)) return -1;
    while (t < T) {
        int flag = CVode(R->cv, T, R->y, &t, CV_ONE_STEP);
        R->cp_ok = 0; /* a new step, a new interpolant */
        if (flag >= 0 && over_limit(R, t, t_wall0)) { R->sum.fail_time_s = t; return 1; }
        if (flag < 0) {
            diagnose(R, t, flag);
            R->sum.fail_time_s = t;
            return 1;
        }
        double tn = t;
        CVodeGetCurrentTime(R->cv, &tn);
        int act = flag == CV_ROOT_RETURN ? record_roots(R, t, dt, &k, kmax) : ROOT_GO_ON;
        if (act == ROOT_RESTART) { /* the countersteer starts now: restart the integrator here */
            emit_outputs(R, t, dt, &k, kmax);
            if (restart(R, t)) return -1;
            run_find_breaks(R);
            ib = 0;
            if (next_stop(R, &ib, t)) return -1;
            continue;
        }
        if (act == ROOT_STOP) { /* the rows up to the event are out; the last row is the event's */
            emit_comfort(R, t);
            if (R->rows_off) R->prev_t = t;
            else if (R->nrows == 0 || t > R->prev_t + 1e-12) run_observe(R, t, N_VGetArrayPointer(R->y));
            return 0;
        }
        emit_outputs(R, tn, dt, &k, kmax);
        if (R->stop_now) return 0;
        if (flag == CV_TSTOP_RETURN) run_track(R, t, N_VGetArrayPointer(R->y)); /* an input break: brake application */
        if (flag == CV_TSTOP_RETURN && t < T && next_stop(R, &ib, t)) return -1;
    }
    return 0;
}
