/* A scenario run: load, trim, integrate with CVODE (BDF, Newton, dense direct solver), write the
 * trace and the summary. The run is a pipeline of named phases (load, trim, integrate, write);
 * each phase's wall time is reported in the summary.
 * Invariants: output rows are interpolated from the integrator (CVodeGetDky) on a fixed time grid,
 * so they do not depend on the step sequence's alignment; the trace up to a solver failure is
 * kept; every SUNDIALS return code goes through one check. */
#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <time.h>

#include "io/model_files.h"
#include "io/output.h"
#include "solver/sim.h"

#define RAD2DEG (180.0 / M_PI)
#define MAX_BREAKS 256

typedef struct run_ctx {
    sim S;
    SUNContext sun;
    void *cv;
    N_Vector y, yout, ydot, atol;
    SUNMatrix A;
    SUNLinearSolver LS;
    double *y0;                 /* trim state */
    double breaks[MAX_BREAKS];  /* input discontinuity times, sorted */
    int nbreak;
    io_file trace;
    /* running metrics */
    double az2_sum;
    long nrows;
    ih_summary sum;
    double phase_s[4];
    char fail_msg[512];
} run_ctx;

static const char *const phase_name[4] = { "load", "trim", "integrate", "write" };

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One place that checks SUNDIALS return codes (the CVODE examples' check_retval). */
static int check_flag(int flag, const char *call) {
    if (flag >= 0) return 0;
    ih_set_error("%s failed with flag %d", call, flag);
    return -1;
}

static int rhs_fn(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
    sim *S = user;
    S->rhs_calls++;
    return sim_eval(S, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), NULL);
}

static int root_fn(sunrealtype t, N_Vector y, sunrealtype *g, void *user) {
    sim_roots(user, t, N_VGetArrayPointer(y), g);
    return 0;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Times at which a wheel meets a kink of the road: CVODE stops there instead of stepping over. */
static void find_breaks(run_ctx *R) {
    double s[MAX_BREAKS / 2];
    int ns = rd_breaks(&R->S.road, s, MAX_BREAKS / 2);
    double T = R->S.scn.duration_s, u = R->S.speed_mps;
    R->nbreak = 0;
    if (u <= 0.0) return;
    for (int i = 0; i < ns; i++)
        for (int a = 0; a < 2; a++) {
            double t = (s[i] - R->S.vm.s0[2 * a]) / u;
            if (t > 0.0 && t < T && R->nbreak < MAX_BREAKS) R->breaks[R->nbreak++] = t;
        }
    qsort(R->breaks, (size_t)R->nbreak, sizeof(double), cmp_double);
}

static void set_tolerances(run_ctx *R) {
    const ih_solver_def *sv = &R->S.scn.solver;
    const sim_layout *L = &R->S.L;
    double *a = N_VGetArrayPointer(R->atol);
    for (int i = 0; i < VH_NPOS; i++) {
        a[L->pos + i] = (i == VH_PHI || i == VH_THETA) ? sv->atol_ang_rad : sv->atol_pos_m;
        a[L->vel + i] = sv->atol_vel_mps;
    }
    for (int i = L->p; i < L->q; i++) a[i] = sv->atol_p_Pa;
    for (int i = L->q; i < L->n; i++) a[i] = sv->atol_q_m3ps;
}

static int setup_cvode(run_ctx *R) {
    sim *S = &R->S;
    int n = S->L.n;
    if (SUNContext_Create(NULL, &R->sun) != 0) { ih_set_error("cannot create a SUNDIALS context"); return -1; }
    R->y = N_VNew_Serial(n, R->sun);
    R->yout = N_VNew_Serial(n, R->sun);
    R->ydot = N_VNew_Serial(n, R->sun);
    R->atol = N_VNew_Serial(n, R->sun);
    if (!R->y || !R->yout || !R->ydot || !R->atol) { ih_set_error("out of memory"); return -1; }
    memcpy(N_VGetArrayPointer(R->y), R->y0, (size_t)n * sizeof(double));
    set_tolerances(R);
    R->cv = CVodeCreate(CV_BDF, R->sun);
    if (!R->cv) { ih_set_error("CVodeCreate failed"); return -1; }
    if (check_flag(CVodeInit(R->cv, rhs_fn, 0.0, R->y), "CVodeInit")) return -1;
    if (check_flag(CVodeSetUserData(R->cv, S), "CVodeSetUserData")) return -1;
    if (check_flag(CVodeSVtolerances(R->cv, S->scn.solver.rtol, R->atol), "CVodeSVtolerances")) return -1;
    R->A = SUNDenseMatrix(n, n, R->sun);
    R->LS = SUNLinSol_Dense(R->y, R->A, R->sun);
    if (!R->A || !R->LS) { ih_set_error("out of memory"); return -1; }
    if (check_flag(CVodeSetLinearSolver(R->cv, R->LS, R->A), "CVodeSetLinearSolver")) return -1;
    if (check_flag(CVodeSetMaxStep(R->cv, S->scn.solver.max_step_s), "CVodeSetMaxStep")) return -1;
    if (check_flag(CVodeSetMaxNumSteps(R->cv, S->scn.solver.max_steps), "CVodeSetMaxNumSteps")) return -1;
    if (check_flag(CVodeRootInit(R->cv, SIM_NROOT, root_fn), "CVodeRootInit")) return -1;
    return 0;
}

static void free_cvode(run_ctx *R) {
    CVodeFree(&R->cv);
    SUNLinSolFree(R->LS);
    SUNMatDestroy(R->A);
    N_VDestroy(R->y);
    N_VDestroy(R->yout);
    N_VDestroy(R->ydot);
    N_VDestroy(R->atol);
    SUNContext_Free(&R->sun);
}

/* ---------------------------------------------------------------- trace */

static void write_header(run_ctx *R) {
    FILE *f = R->trace.f;
    const sim *S = &R->S;
    fprintf(f, "t_s,z_m,roll_deg,pitch_deg,az_mps2,roll_acc_radps2,pitch_acc_radps2");
    static const char *const q[] = { "defl_%s_m", "ddefl_%s_mps", "fstrut_%s_N", "fz_%s_N", "zu_%s_m", "road_%s_m" };
    for (size_t k = 0; k < sizeof q / sizeof q[0]; k++)
        for (int c = 0; c < IH_NCORNER; c++) {
            fputc(',', f);
            fprintf(f, q[k], ih_corner_name[c]);
        }
    for (int i = 0; i < S->net.nnode; i++) fprintf(f, ",p_%s_Pa", S->net.node[i].name);
    for (int k = 0; k < S->net.nedge; k++)
        if (S->net.edge[k].q >= 0) fprintf(f, ",q_%s_m3ps", S->net.edge[k].name);
    fputc('\n', f);
}

/* Write one row at time t from state y, and fold it into the running metrics. */
static void write_row(run_ctx *R, double t, const double *y) {
    sim *S = &R->S;
    sim_sample s;
    double *yd = N_VGetArrayPointer(R->ydot);
    fl_diag keep = S->diag;
    sim_eval(S, t, y, yd, &s);
    S->diag = keep; /* diagnostics count what the solver saw, not the output evaluation */
    const double *pos = y + S->L.pos, *p0 = R->y0 + S->L.pos;
    double roll = (pos[VH_PHI] - p0[VH_PHI]) * RAD2DEG, pitch = (pos[VH_THETA] - p0[VH_THETA]) * RAD2DEG;
    double az = s.acc[VH_Z];
    FILE *f = R->trace.f;
    fprintf(f, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", t, pos[VH_Z] - p0[VH_Z], roll, pitch, az, s.acc[VH_PHI],
            s.acc[VH_THETA]);
    for (int c = 0; c < IH_NCORNER; c++) fprintf(f, ",%.9g", s.corner[c].defl);
    for (int c = 0; c < IH_NCORNER; c++) fprintf(f, ",%.9g", s.corner[c].ddefl);
    for (int c = 0; c < IH_NCORNER; c++) fprintf(f, ",%.9g", s.ffluid[c] + s.corner[c].fstop);
    for (int c = 0; c < IH_NCORNER; c++) fprintf(f, ",%.9g", s.corner[c].fz);
    for (int c = 0; c < IH_NCORNER; c++) fprintf(f, ",%.9g", pos[VH_ZU + c] - p0[VH_ZU + c]);
    for (int c = 0; c < IH_NCORNER; c++) fprintf(f, ",%.9g", s.corner[c].tyre_defl + pos[VH_ZU + c]);
    for (int i = S->L.p; i < S->L.n; i++) fprintf(f, ",%.9g", y[i]);
    fputc('\n', f);
    ih_summary *m = &R->sum;
    R->az2_sum += az * az;
    R->nrows++;
    if (fabs(az) > m->az_max_mps2) m->az_max_mps2 = fabs(az);
    if (fabs(roll) > m->roll_max_deg) m->roll_max_deg = fabs(roll);
    if (fabs(pitch) > m->pitch_max_deg) m->pitch_max_deg = fabs(pitch);
    for (int c = 0; c < IH_NCORNER; c++) {
        if (s.corner[c].defl > m->defl_max_m) m->defl_max_m = s.corner[c].defl;
        if (s.corner[c].defl < m->defl_min_m) m->defl_min_m = s.corner[c].defl;
        if (s.corner[c].fz < m->fz_min_N) m->fz_min_N = s.corner[c].fz;
        if (s.corner[c].tyre_defl <= 0.0) m->wheel_lift = 1;
    }
}

/* ---------------------------------------------------------------- integration */

static void record_roots(run_ctx *R, double t) {
    int info[SIM_NROOT];
    sim *S = &R->S;
    if (CVodeGetRootInfo(R->cv, info) < 0) return;
    for (int i = 0; i < SIM_NROOT; i++) {
        if (!info[i]) continue;
        S->nevents_total++;
        if (S->nevents == SIM_MAX_EVENTS) continue;
        sim_event *e = &S->events[S->nevents++];
        e->t = t;
        e->corner = i / 3;
        e->kind = (sim_event_kind)(i % 3);
        /* stops: g rising = contact; tyre: g falling = lift-off */
        e->on = e->kind == EV_TYRE ? info[i] < 0 : info[i] > 0;
        if (e->kind == EV_TYRE && e->on) R->sum.wheel_lift = 1;
    }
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

/* Emit every output time up to the integrator's current time tn. */
static void emit_outputs(run_ctx *R, double tn, double dt, long *k, long kmax) {
    while (*k <= kmax && (double)(*k) * dt <= tn + 1e-12) {
        double tout = (double)(*k) * dt;
        if (CVodeGetDky(R->cv, tout, 0, R->yout) < 0) break;
        write_row(R, tout, N_VGetArrayPointer(R->yout));
        (*k)++;
    }
}

static int integrate(run_ctx *R) {
    double T = R->S.scn.duration_s, dt = R->S.scn.output_step_s;
    long kmax = (long)floor(T / dt + 1e-9), k = 1;
    int ib = 0;
    double t = 0.0;
    write_row(R, 0.0, R->y0);
    double tstop = ib < R->nbreak ? R->breaks[ib] : T;
    if (check_flag(CVodeSetStopTime(R->cv, tstop), "CVodeSetStopTime")) return -1;
    while (t < T) {
        int flag = CVode(R->cv, T, R->y, &t, CV_ONE_STEP);
        long nst = 0;
        CVodeGetNumSteps(R->cv, &nst);
        int limit = flag >= 0 && nst > R->S.scn.solver.max_steps; /* the limit is per run, not per call */
        if (limit) flag = CV_TOO_MUCH_WORK;
        if (flag < 0) {
            diagnose(R, t, flag);
            if (limit)
                snprintf(R->fail_msg, sizeof R->fail_msg,
                         "solver failure at t = %.6f s: step limit solver.max_steps = %ld reached; trace kept up to "
                         "the failure", t, R->S.scn.solver.max_steps);
            R->sum.fail_time_s = t;
            return 1;
        }
        double tn = t;
        CVodeGetCurrentTime(R->cv, &tn);
        if (flag == CV_ROOT_RETURN) record_roots(R, t);
        emit_outputs(R, tn, dt, &k, kmax);
        if (flag == CV_TSTOP_RETURN && t < T) {
            while (ib < R->nbreak && R->breaks[ib] <= t + 1e-12) ib++;
            tstop = ib < R->nbreak ? R->breaks[ib] : T;
            if (check_flag(CVodeSetStopTime(R->cv, tstop), "CVodeSetStopTime")) return -1;
        }
    }
    return 0;
}

/* ---------------------------------------------------------------- summary */

static void collect_stats(run_ctx *R) {
    long v = 0;
    ih_summary *m = &R->sum;
    if (CVodeGetNumSteps(R->cv, &v) >= 0) m->steps = v;
    if (CVodeGetNumRhsEvals(R->cv, &v) >= 0) m->rhs_evals = v;
    if (CVodeGetNumJacEvals(R->cv, &v) >= 0) m->jac_evals = v;
    if (CVodeGetNumErrTestFails(R->cv, &v) >= 0) m->err_test_fails = v;
    if (CVodeGetNumNonlinSolvConvFails(R->cv, &v) >= 0) m->nonlin_fails = v;
    m->az_rms_mps2 = R->nrows ? sqrt(R->az2_sum / (double)R->nrows) : 0.0;
    m->nevents = R->S.nevents_total;
}

static void write_events(FILE *f, const sim *S) {
    static const char *const kind[] = { "bump_stop", "rebound_stop", "tyre" };
    fprintf(f, "  \"events\": [");
    for (int i = 0; i < S->nevents; i++) {
        const sim_event *e = &S->events[i];
        const char *what = e->kind == EV_TYRE ? (e->on ? "lift_off" : "touch_down") : (e->on ? "contact" : "release");
        fprintf(f, "%s\n    {\"t_s\": %.6f, \"corner\": \"%s\", \"kind\": \"%s\", \"what\": \"%s\"}", i ? "," : "",
                e->t, ih_corner_name[e->corner], kind[e->kind], what);
    }
    fprintf(f, "%s],\n", S->nevents ? "\n  " : "");
}

static void write_trim(FILE *f, const run_ctx *R) {
    const sim *S = &R->S;
    const double *y = R->y0;
    fprintf(f, "  \"trim\": {\"z_m\": %.9g, \"roll_deg\": %.9g, \"pitch_deg\": %.9g", y[VH_Z], y[VH_PHI] * RAD2DEG,
            y[VH_THETA] * RAD2DEG);
    for (int c = 0; c < IH_NCORNER; c++) {
        double defl, dd, zero[VH_NPOS] = { 0 };
        vh_corner_kinematics(&S->vm, y + S->L.pos, zero, c, &defl, &dd);
        fprintf(f, ", \"defl_%s_m\": %.9g", ih_corner_name[c], defl);
    }
    for (int i = 0; i < S->net.nnode; i++) fprintf(f, ", \"p_%s_Pa\": %.9g", S->net.node[i].name, y[S->L.p + i]);
    fprintf(f, "},\n");
}

static int write_summary(run_ctx *R, const char *outdir, const char *status) {
    io_file o;
    if (io_open(&o, outdir, "summary.json") != 0) return -1;
    FILE *f = o.f;
    const ih_summary *m = &R->sum;
    const sim *S = &R->S;
    fprintf(f, "{\n  \"status\": \"%s\",\n  \"message\": ", status);
    io_json_string(f, R->fail_msg);
    fprintf(f, ",\n  \"scenario\": ");
    io_json_string(f, S->scn.name);
    fprintf(f, ",\n  \"vehicle\": ");
    io_json_string(f, S->veh.name);
    fprintf(f, ",\n  \"suspension\": ");
    io_json_string(f, S->susp.name);
    fprintf(f, ",\n  \"dof_fluid\": %d,\n  \"nodes\": %d,\n  \"states\": %d,\n", S->net.ngroup, S->net.nnode, S->L.n);
    fprintf(f, "  \"az_rms_mps2\": %.9g,\n  \"az_max_mps2\": %.9g,\n  \"roll_max_deg\": %.9g,\n  \"pitch_max_deg\": %.9g,\n",
            m->az_rms_mps2, m->az_max_mps2, m->roll_max_deg, m->pitch_max_deg);
    fprintf(f, "  \"defl_max_m\": %.9g,\n  \"defl_min_m\": %.9g,\n  \"fz_min_N\": %.9g,\n  \"wheel_lift\": %s,\n",
            m->defl_max_m, m->defl_min_m, m->fz_min_N, m->wheel_lift ? "true" : "false");
    fprintf(f, "  \"cavitation\": %s,\n  \"pipe_reynolds_max\": %.6g,\n", S->diag.cavitation ? "true" : "false",
            S->diag.pipe_re_max);
    fprintf(f, "  \"events_total\": %d,\n", S->nevents_total);
    write_events(f, S);
    write_trim(f, R);
    fprintf(f, "  \"steps\": %ld,\n  \"rhs_evals\": %ld,\n  \"jac_evals\": %ld,\n  \"err_test_fails\": %ld,\n"
               "  \"nonlin_conv_fails\": %ld,\n  \"rows\": %ld,\n  \"sim_s\": %.9g,\n",
            m->steps, m->rhs_evals, m->jac_evals, m->err_test_fails, m->nonlin_fails, R->nrows, m->sim_s);
    fprintf(f, "  \"fail_time_s\": %.9g,\n", m->fail_time_s);
    fprintf(f, "  \"phase_wall_s\": {\"%s\": %.6f, \"%s\": %.6f, \"%s\": %.6f},\n", phase_name[0], R->phase_s[0],
            phase_name[1], R->phase_s[1], phase_name[2], R->phase_s[2]);
    fprintf(f, "  \"wall_s\": %.6f,\n  \"realtime_factor\": %.6g\n}\n", m->wall_s, m->realtime_factor);
    return io_commit(&o);
}

/* ---------------------------------------------------------------- pipeline */

static ih_status load_all(run_ctx *R, const char *path, const char *const *ov, int nov) {
    ih_scenario_def scn;
    ih_vehicle_def veh;
    ih_suspension_def susp;
    for (int i = 0; i < nov; i++) {
        const char *eq = strchr(ov[i], '='), *dot = NULL;
        for (const char *c = ov[i]; eq && c < eq; c++)
            if (*c == '.') dot = c;
        char sec[64] = "";
        if (eq && dot && dot < eq && dot - ov[i] < 64) snprintf(sec, sizeof sec, "%.*s", (int)(dot - ov[i]), ov[i]);
        if (!eq || !sec[0] || !(ini_find_section(&ih_scenario_schema, sec) || ini_find_section(&ih_vehicle_schema, sec) ||
                                ini_find_section(&ih_suspension_schema, sec))) {
            ih_set_error("--set: '%s' does not name section.key=value of a scenario, vehicle or suspension file", ov[i]);
            return IH_ERR_INPUT;
        }
    }
    ih_status st = ih_scenario_load(path, ov, nov, &scn);
    if (st == IH_OK) st = ih_vehicle_load(scn.vehicle_path, ov, nov, &veh);
    if (st == IH_OK) st = ih_suspension_load(scn.suspension_path, ov, nov, &susp);
    if (st == IH_OK && sim_init(&R->S, &veh, &susp, &scn) != 0) st = IH_ERR_INPUT;
    return st;
}

static ih_status finish_run(run_ctx *R, const char *outdir, int integ, double t_start, int verbose) {
    double t_write = now_s();
    collect_stats(R);
    R->sum.sim_s = integ == 0 ? R->S.scn.duration_s : R->sum.fail_time_s;
    R->sum.wall_s = R->phase_s[1] + R->phase_s[2];
    R->sum.realtime_factor = R->sum.wall_s > 0 ? R->sum.sim_s / R->sum.wall_s : 0.0;
    ih_status st = IH_OK;
    if (io_commit(&R->trace) != 0) st = IH_ERR_IO;
    if (st == IH_OK && write_summary(R, outdir, integ == 0 ? "ok" : "solver_failure") != 0) st = IH_ERR_IO;
    R->phase_s[3] = now_s() - t_write;
    if (verbose) {
        fprintf(stderr, "phases: load %.3f s, trim %.3f s, integrate %.3f s, write %.3f s (total %.3f s)\n",
                R->phase_s[0], R->phase_s[1], R->phase_s[2], R->phase_s[3], now_s() - t_start);
        CVodePrintAllStats(R->cv, stderr, SUN_OUTPUTFORMAT_TABLE);
    }
    if (st == IH_OK && integ != 0) {
        ih_set_error("%s", R->fail_msg);
        st = IH_ERR_SOLVER;
    }
    return st;
}

ih_status ih_run_scenario(const char *path, const char *const *ov, int nov, const char *outdir, ih_summary *out,
                          int verbose) {
    run_ctx *R = calloc(1, sizeof *R);
    if (!R) { ih_set_error("out of memory"); return IH_ERR_IO; }
    R->sum.fz_min_N = HUGE_VAL;
    R->sum.fail_time_s = -1.0;
    double t0 = now_s();
    ih_status st = load_all(R, path, ov, nov);
    R->phase_s[0] = now_s() - t0;
    double t1 = now_s();
    if (st == IH_OK && !(R->y0 = calloc((size_t)R->S.L.n, sizeof(double)))) st = IH_ERR_IO;
    if (st == IH_OK && sim_trim(&R->S, R->y0) != 0) st = IH_ERR_INPUT;
    R->phase_s[1] = now_s() - t1;
    if (st == IH_OK && (io_mkdirs(outdir) != 0 || io_open(&R->trace, outdir, "trace.csv") != 0)) st = IH_ERR_IO;
    if (st == IH_OK) {
        write_header(R);
        find_breaks(R);
        double t2 = now_s();
        int integ = setup_cvode(R) != 0 ? -1 : integrate(R);
        R->phase_s[2] = now_s() - t2;
        if (integ < 0) {
            io_abort(&R->trace);
            st = IH_ERR_SOLVER;
        } else {
            st = finish_run(R, outdir, integ, t0, verbose);
        }
        free_cvode(R);
    }
    if (out) *out = R->sum;
    sim_free(&R->S);
    free(R->y0);
    free(R);
    return st;
}
