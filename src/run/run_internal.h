/* One scenario run as a pipeline over an explicit context (no function statics: two runs may live
 * at once, in two threads): load -> trim -> integrate -> finish. integrate.c drives CVODE,
 * observe.c turns each output step into a trace row, callbacks and running metrics, summary.c
 * writes summary.json, run.c holds the public entry points and the SIS pre-run. */
#ifndef IH_RUN_RUN_INTERNAL_H
#define IH_RUN_RUN_INTERNAL_H

#include <nvector/nvector_serial.h>
#include <stdio.h>

#include "analysis/iso2631.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "io/output.h"
#include <sundials/sundials_nonlinearsolver.h>

#include "solver/linsol.h"
#include "solver/sim.h"

#define RUN_MAX_BREAKS 256
#define RUN_MAX_COLS 160
#define RUN_PIPE_INERTIA_WARN 0.5 /* pipe_inertia_force_ratio_max above this warns (docs/MODEL.md, Pipes) */
#define RUN_MAX_ORDER 5 /* CVODE's BDF: orders 1-5 */
#define RUN_COMFORT_DT 5e-4 /* the comfort grid's largest interval (s): Wk, Wd, We within 1.1 % of Table 3 up to 80 Hz */

typedef struct run_ctx {
    sim S;
    const ih_run_options *opt;
    /* SUNDIALS */
    SUNContext sun;
    void *cv;
    SUNNonlinearSolver nls;     /* [solver] newton = broyden: CVODE's Newton with Broyden's update (solver/nls_broyden.h) */
    N_Vector y, yout, ydout, atol;
    ih_linsol ls;
    double *y0;                 /* trim state */
    double breaks[RUN_MAX_BREAKS]; /* input discontinuity times, sorted */
    int nbreak;
    long banked[6];             /* CVODE's counters of the segments before the last CVodeReInit */
    int restarts;
    /* trace */
    io_run_files files;         /* trace.csv + summary.json of OUTDIR, committed together */
    io_hooks io;                /* the options' temp-file callback and fsync, for files */
    int have_files;
    int ncol;
    char colname[RUN_MAX_COLS][48];
    const char *colptr[RUN_MAX_COLS];
    double row[RUN_MAX_COLS];
    /* the rows' text not yet handed to the trace file: one fwrite per 64 kB, not per row
     * (run_flush_trace writes it; finish() does before the commit) */
    char trace_buf[1 << 16];
    size_t trace_len;
    long nrows;
    int user_stop;              /* a callback asked to stop */
    /* metrics */
    ih_summary sum;
    double az2_sum, wk2_sum;
    wk_filter wk;
    /* ISO 2631-1 at the [comfort] point: x, y, z (Wd, Wd, Wk), roll, pitch, yaw (We) */
    iso_axis seat[6];
    int seat_on;                /* the axes are allocated */
    /* the comfort grid: the ISO 2631-1 weightings (seat axes, CG Wk) see the dense output sampled
     * every comfort_dt (at most RUN_COMFORT_DT, a whole fraction of the output step), whatever the
     * output step */
    double comfort_dt;
    long comfort_k, comfort_n;  /* the next sample's index, the samples taken */
    /* the samples' interpolant: the Taylor coefficients about the last step's end cp_tn of the
     * velocities they read, cp[j][i] = d^j y / dt^j (cp_tn) / j!, j = 0..cp_q (integrate.c,
     * comfort_poly); cp_ok: 0 not yet looked at in this step, 1 these are the step's, 2 the step's
     * samples call CVodeGetDky */
    double cp[RUN_MAX_ORDER + 1][6], cp_tn, cp_t0;
    int cp_q, cp_ok;
    /* oil pipes: flow at the last row, peak inertial pressure rho L / A |dQ/dt| and peak friction loss */
    double pipe_q_prev[FL_MAX_EDGES], pipe_in_max[FL_MAX_EDGES], pipe_loss_max[FL_MAX_EDGES];
    double pipe_inertia_ratio_max; /* largest over the pipes of peak inertial / peak friction (NaN: no pipe) */
    double node_dp_max[FL_MAX_NODES]; /* peak |p - p_trim| of each oil/gas node: the pressure swing behind the strut forces */
    double pipe_inertia_force_ratio_max; /* largest over the pipes of peak inertial pressure / the larger peak
                                            swing of its two end nodes (NaN: no pipe): what warns */
    double phase_s[4];
    double output_s;            /* wall time spent interpolating and writing trace rows */
    char fail_msg[512];
    double p_trim[FL_MAX_NODES]; /* chamber pressures at the trim (Pa) */
    double oil0[FL_MAX_NODES];  /* oil of each static group at the trim (m^3 at the reference density) */
    char tyre_first[160];
    /* real nitrogen (gas*_eos = nitrogen): the row farthest outside the fit's range (FL_N2_T_MIN_K..
     * FL_N2_P_MAX_PA), as the largest relative excursion n2_out (0: none), its node, p_abs, T, t */
    double n2_out, n2_p, n2_T, n2_t;
    int n2_node;
    char warn[4][400];          /* warnings of the run (console and summary.json "warnings") */
    int nwarn;
    double slip_max_t, slip_max_signed; /* time, corner and sign of wheel_slip_max */
    int slip_max_corner;       /* the first row with a tyre input outside its file's ranges */
    /* handling metrics */
    int stop_now, stop_on_0p3g;
    int rows_off;               /* the fishhook's SIS pre-run without a kept trace: no output rows and no
                                   comfort samples (nothing reads them: its one figure, the 0.3 g angle,
                                   is a root function's, and rows do not change the integration) */
    char end_reason[64];
    double prev_t, prev_X, prev_Y, path_m;
    int tracked;                /* run_track has seen a point (prev_X, prev_Y) */
    double brake_x0, brake_v0, x_at_08, x_at_01;
    double fishhook_amplitude_deg;
    double sis_delta_deg;       /* fishhook: the SIS pre-run's 0.3 g handwheel angle (NaN: none) */
    double sis_s;               /* its wall time in this run (0: taken from the process's cache; NaN: none) */
    unsigned long long fingerprint; /* of the inputs (run.c) */
} run_ctx;

/* integrate.c */
/* The thermal T* states' tolerance (K) and error weight (integrate.c, set_tolerances and ewt_fn). */
double run_thermal_atol(double atol_p_Pa, double p_design_Pa, double T_w_K);
double run_thermal_weight(double rtol, double y, double y0, double atol);
int run_setup_cvode(run_ctx *R);
void run_free_cvode(run_ctx *R);
void run_find_breaks(run_ctx *R);
/* Integrate to the end (or a stop): 0 done, 1 solver failure (R->fail_msg), -1 set-up error. */
int run_integrate(run_ctx *R);
void run_collect_stats(run_ctx *R);
/* For the tests: 0 takes every comfort sample from CVodeGetDky instead of the step's polynomial
 * (integrate.c, comfort_poly), 1 (the default) restores it; not to be changed while runs are going. */
void run_comfort_poly_enable(int on);

/* observe.c */
void run_init_metrics(run_ctx *R);
/* The comfort grid (comfort_dt from the output step), the CG's Wk filter and the ISO 2631-1 axes
 * of the [comfort] point on it. */
void run_seat_init(run_ctx *R);
/* One sample of the comfort grid at time t from state y: the CG's Wk and the seat's axes. */
void run_comfort_sample(run_ctx *R, double t, const double *y);
void run_comfort_rates(run_ctx *R, const double *y, const double *ydot);
/* Name the columns and give them to the file and the callback. 0, or -1 (I/O). */
int run_begin_trace(run_ctx *R);
/* The trace's column names into R->colname (run_begin_trace does it too). */
void run_name_columns(run_ctx *R);
/* One output row at time t from state y: the trace, the callback, the running metrics. */
void run_observe(run_ctx *R, double t, const double *y);
/* The staged rows into the trace file. */
void run_flush_trace(run_ctx *R);
/* The events recorded by the root functions, to the callback. */
void run_report_event(run_ctx *R, const sim_event *e);
/* Handling: fold the point (t, y) into the path length and note the brake application. */
void run_track(run_ctx *R, double t, const double *y);
void run_finish_metrics(run_ctx *R, int integ);

/* summary.c */
/* The figures of summary.json that the observers do not keep in R->sum (network sizes, rows, pipe
 * ratios, the ISO 2631-1 seat values): into R->sum, before the summary is written or handed out. */
void run_fill_summary(run_ctx *R);
/* Write summary.json into the run's files (status "ok" or "solver_failure"). 0 or -1. */
int run_write_summary(run_ctx *R, const char *status);
/* Oil of each static group (m^3 at the reference density): the sum of its nodes' inventories. */
void run_group_oil(const sim *S, const double *y, double *oil);
/* Largest relative change of a static group's oil in state y from oil0 (groups without oil skipped). */
double run_oil_drift(const sim *S, const double *oil0, const double *y);
/* The same summary as a JSON text (malloc'd; NULL when out of memory). */
char *run_summary_text(run_ctx *R, const char *status);

double run_now_s(void);

/* sis_cache.c: the fishhook's SIS pre-run results by exact inputs (see there). */
char *run_sis_key(const def_scenario *c, const def_vehicle *v, const def_suspension *s);
int run_sis_cache_get(const char *key, double *delta_deg);
void run_sis_cache_put(const char *key, double delta_deg);
long run_sis_cache_hits(void);
/* For the tests: SIS pre-runs integrated by this process (counted by run.c, each one run). */
void run_sis_count_run(void);
long run_sis_cache_runs(void);

/* run.c, for the studies (src/study/): an independent copy of m into *out (release with
 * ih_model_free); the model's entrance speed set to speed_kmh (any earlier speed set, in either
 * unit, replaced; on an error the model is to be discarded). IH_OK or IH_ERR_IO / IH_ERR_INPUT. */
ih_status run_model_copy(const ih_model *m, ih_model **out);
/* The model's engine definitions (the public ih_model_scenario ... give views of them). */
const def_scenario *run_model_scn(const ih_model *m);
const def_vehicle *run_model_veh(const ih_model *m);
const def_suspension *run_model_susp(const ih_model *m);
ih_status run_model_set_speed(ih_model *m, double speed_kmh);

#endif
