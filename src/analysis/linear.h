/* The model linearised at its trim, x' = A x + B u, y = C x + D u (deviations from the operating
 * point, SI units, named states, inputs and outputs), and what is computed from it: frequency
 * responses, response spectra and RMS values on an ISO 8608 road, and the equivalent
 * (statistical) linearisation of the valves and pipes for a road class. docs/MODEL.md,
 * "Linearisation", states which law is linearised how. */
#ifndef IH_ANALYSIS_LINEAR_H
#define IH_ANALYSIS_LINEAR_H

#include <stdio.h>

#include "solver/sim.h"

#define LN_NAME 48

typedef struct ln_model {
    int nx, nu, ny;
    double *A, *B, *C, *D;          /* column-major: A[i + j nx], B[i + k nx], C[r + j ny], D[r + k ny] */
    char (*xname)[LN_NAME], (*uname)[LN_NAME], (*yname)[LN_NAME];
    double *x0, *y0;                /* the operating point: the trim state and the outputs there */
    int handling;
    double speed_mps, wheelbase_m;  /* for the road input: the rear wheels meet the road wheelbase / speed later */
    int ns;                         /* wheel stations: the road inputs are SIM_U_ROAD + c, SIM_U_ROAD_RATE(ns) + c */
    double lag_m[IH_MAX_STATION];   /* road distance of station c behind the front axle (0 front, the wheelbase rear) */
    int same_tracks;                /* the scenario's random_tracks: 1 both tracks one profile */
    int equivalent;                 /* 1: valves and pipes equivalent-linearised for a road (ln_equivalent) */
    int road_class;                 /* of the equivalent linearisation (1..8: A..H), 0 for the tangent */
    int iterations;                 /* of the equivalent linearisation */
    char scenario[64], suspension[64];
} ln_model;

/* The tangent linearisation of S at the trim state y0 (sim_trim; handling: at straight running,
 * sim_start_rolling). Ride models: A from the analytic Jacobian; handling: central differences.
 * 0, or -1 with ih_last_error. Free with ln_free. */
int ln_linearize(sim *S, const double *y0, ln_model *M);
void ln_free(ln_model *M);
/* Index of a named output or input, -1 if absent. */
int ln_output(const ln_model *M, const char *name);
int ln_input(const ln_model *M, const char *name);

/* An input of a frequency response: one of the model's inputs, or a combination of road inputs.
 *   road_fl_m .. road_rr_m   one wheel's road height (its rate j w z goes with it)
 *   track_left_m, track_right_m  both wheels of a track at once (a shaker under the track)
 *   both_m                   all four wheels at once (heave shaker)
 *   road_m                   the road as the vehicle meets it: the rear wheels wheelbase / speed
 *                            later; both tracks one profile or, with independent tracks, each track
 *                            its own (then |H| is the power sum and the phase undefined)
 *   force_z_N, moment_roll_Nm, moment_pitch_Nm, steer_rad   the model's other inputs */
typedef struct ln_input_spec {
    char name[LN_NAME];
    char unit[16];                  /* m, N, N m, rad */
    int kind;                       /* LN_IN_* */
    int index;                      /* the model input, for LN_IN_SINGLE */
} ln_input_spec;
enum { LN_IN_SINGLE = 0, LN_IN_WHEELS, LN_IN_ROAD };
/* Parse an input name; 0, or -1 with ih_last_error listing the valid names. */
int ln_input_spec_parse(const ln_model *M, const char *name, ln_input_spec *out);

/* Frequency response of outputs out[0..nout) to the input at f_Hz: H[k]. For the road input with
 * independent tracks, H is the left track's and H2 (may be NULL otherwise) the right one's. 0 or -1. */
int ln_frf(const ln_model *M, const ln_input_spec *in, const int *out, int nout, double f_Hz, double _Complex *H,
           double _Complex *H2);

/* ISO 8608 road (class 1..8 = A..H): displacement PSD Gd(n) = Gd(n0) (n / n0)^-2, n0 = 0.1
 * cycles/m, over the band the random road generator uses (0.011 .. 2.83 cycles/m), met at the
 * model's speed. Response RMS of outputs out[] to it (trapezoid over nf log-spaced frequencies);
 * with wk, the first output also Wk-weighted (ISO 2631-1) into *wk_rms. 0 or -1. */
int ln_road_rms(const ln_model *M, int road_class, const int *out, int nout, int nf, double *rms, double *wk_rms);

/* Equivalent (statistical) linearisation for an ISO 8608 class at the scenario speed: every valve's
 * and pipe's conductance is the Gaussian mean of its tangent over the pressure drop's (or flow's)
 * distribution, whose RMS comes from the linear model itself; iterated to a fixed point
 * (Roberts and Spanos, Random Vibration and Statistical Linearization, 1990, ch. 4). Ride models.
 * M is replaced by the equivalent model. 0, or -1 (no convergence, handling model). */
int ln_equivalent(sim *S, const double *y0, int road_class, ln_model *M);
/* The Gauss-Hermite rule of the equivalent linearisation: nodes x and weights w (room for 64)
 * with E[g(Z)] = sum w_i g(x_i) for Z ~ N(0, 1); the number of points, or -1. */
int ln_gauss_hermite(double *x, double *w);

/* The model as JSON (names, units, matrices, operating point) or an Octave/MATLAB script that
 * defines A, B, C, D and the name lists (ss(A, B, C, D) works there). */
void ln_write_json(const ln_model *M, FILE *f);
void ln_write_octave(const ln_model *M, FILE *f);

#endif
