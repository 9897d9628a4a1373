/* ihsim analyses of a model (ihsim.h): trim, static compliance, the linear model x' = A x + B u,
 * y = C x + D u with named states, inputs and outputs, frequency responses, modes, fixed-body
 * suspension properties and sizing. SI units; docs/MODEL.md ("Linearisation") and
 * docs/ANALYSIS.md state what is computed how.
 *
 * Thread safety: as ihsim.h. Every function here only reads its model (const): many analyses of
 * one model may run at once, but not while ih_model_set changes it. Results are the caller's and
 * independent of the model (they stay valid after ih_model_free).
 * Errors: every function returns IH_OK or an ih_status (IH_ERR_INPUT: bad argument or a model the
 * analysis does not apply to; IH_ERR_SOLVER: no trim, or a singular system) with the message in
 * ih_last_error(); on an error *out is not written (or set to NULL for allocated results). */
#ifndef IHSIM_IHSIM_ANALYSIS_H
#define IHSIM_IHSIM_ANALYSIS_H

#include <stddef.h>
#include <stdio.h>

#include "ihsim/ihsim.h"

/* The ride coordinates of the static compliance and of a mode's kinetic-energy shares for a
 * vehicle of naxle axles: body heave, roll and pitch, then a wheel hop per station (z_m, roll_rad,
 * pitch_rad, zu_fl_m, zu_fr_m, zu_rl_m, zu_rr_m for two axles). Their count, 3 + 2 naxle; 0 for
 * an axle count this library does not model (it models 2 to 6). */
IH_API int ih_ride_coord_count(int naxle);
/* Coordinate i's name (a static string); NULL when i or naxle is out of range. */
IH_API const char *ih_ride_coord(int naxle, int i);

/* ------------------------------------------------------------------ trim and compliance */

/* The static equilibrium (handling models: rolling straight at the scenario speed). */
typedef struct ih_trim_result {
    size_t size;                 /* sizeof(ih_trim_result), set by the library */
    int nx, ny;                  /* states, outputs */
    double *x;                   /* the trim state, nx values (units in the names) */
    double *y;                   /* the outputs there, ny values (defl_fl_m, fz_fl_N, p_NODE_Pa, ...) */
    char **state_names, **output_names; /* nx and ny NUL-terminated names */
} ih_trim_result;

/* Trim the model into *out (allocated; release with ih_trim_free). IH_ERR_SOLVER when KINSOL
 * finds no equilibrium. */
IH_API ih_status ih_trim(const ih_model *m, ih_trim_result **out);
/* Release a trim result (NULL is ignored). */
IH_API void ih_trim_free(ih_trim_result *t);

/* Static compliance of the trimmed ride model (also for a handling scenario):
 * C[i * n + j] = d q_i / d f_j, ride coordinate i (m or rad) per generalised load on j (N or
 * N m), each group's oil held at its charge. n: the model's ride coordinates (ih_ride_coord_count
 * of its vehicle's naxle; another n is IH_ERR_INPUT); C is the caller's, n * n doubles. */
IH_API ih_status ih_compliance(const ih_model *m, double *C, int n);
/* The same from definitions (e.g. a model's, changed in memory; sizes checked). */
IH_API ih_status ih_compliance_of_defs(const ih_scenario_def *scenario, const ih_vehicle_def *v, const ih_suspension_def *s,
                                       double *C, int n);

/* ------------------------------------------------------------------ linear model */

/* x' = A x + B u, y = C x + D u in deviations from x0 (the trim) and y0. Row-major matrices:
 * A[i * nx + j], B[i * nu + k], C[r * nx + j], D[r * nu + k]. */
typedef struct ih_linear {
    size_t size;                 /* sizeof(ih_linear), set by the library */
    int nx, nu, ny;
    double *A, *B, *C, *D;
    char **state_names, **input_names, **output_names; /* nx, nu, ny names (unit suffixes: _m, _N, _Pa ...) */
    double *x0, *y0;             /* the operating point: trim state and outputs there */
    int handling;                /* 1: the handling model, linearised at straight running */
    int road_class;              /* 1..8 (ISO 8608 A..H): valves and pipes equivalent-linearised; 0: tangent */
    int iterations;              /* of the equivalent linearisation (0 for the tangent) */
    double speed_mps;            /* the scenario speed */
    double wheelbase_m;          /* the rear wheels meet the road wheelbase / speed after the front */
    int same_tracks;             /* the scenario's [road] random_tracks: 1 both tracks one profile */
    char scenario[64], suspension[64]; /* their names */
    void *internal;              /* the library's (ih_frf uses it); do not touch */
} ih_linear;

/* Linearise the model at its trim into *out (allocated; release with ih_linear_free). road_class
 * 0: the tangent at rest (laminar valves); 1..8 (A..H): the valves and pipes equivalent-linearised
 * for that ISO 8608 road at the scenario speed (ride models with a speed above 0, else IH_ERR_INPUT),
 * as `ihsim linearize [--road-class X]`. */
IH_API ih_status ih_linearize(const ih_model *m, int road_class, ih_linear **out);
/* Release a linear model (NULL is ignored). */
IH_API void ih_linear_free(ih_linear *L);

/* Frequency response of L to one input at nf frequencies f_Hz[] (> 0, Hz): magnitude (output units
 * per input unit) and phase (deg, in (-180, 180]) of each output, mag[i * nout + o], phase likewise
 * (caller's arrays, nf * nout doubles; phase may be NULL). input: one of L's inputs (road_fl_m ..
 * road_rr_m, force_z_N, moment_roll_Nm, moment_pitch_Nm, steer_rad) or track_left_m, track_right_m,
 * both_m, road_m (as `ihsim frf --in`: with independent tracks road_m's magnitude is the power sum
 * of the two tracks' and its phase NAN). outputs: names of L's outputs. IH_ERR_INPUT names the
 * valid ones; IH_ERR_SOLVER for a singular system. nf = nout = 0 checks the input name only.
 * Read only: many threads may use one L. */
IH_API ih_status ih_frf(const ih_linear *L, const char *input, const char *const *outputs, int nout, const double *f_Hz,
                        int nf, double *mag, double *phase_deg);

/* Response RMS of outputs (names of L's outputs) to the ISO 8608 road of road_class (1..8, A..H) met
 * at L's speed (> 0): Gd(n) = Gd(n0) (n / n0)^-2 over 0.011 .. 2.83 cycles/m, integrated over nf
 * (>= 2, e.g. 2000) log-spaced frequencies, as `ihsim frf --road-class X`; rms[o] in output units
 * (the caller's, nout doubles); wk_rms (may be NULL): the first output ISO 2631-1 Wk-weighted. */
IH_API ih_status ih_road_rms(const ih_linear *L, int road_class, const char *const *outputs, int nout, int nf, double *rms,
                             double *wk_rms);
/* Where L stops describing m, the model it was made of (as `ihsim linearize` and `frf` warn): the
 * trim on a strut's stop; with travel_rms_m / fz_rms_N (NULL, or one per wheel station, e.g. from
 * ih_road_rms of defl_STATION_m and fz_STATION_N) a 3 x RMS stroke that reaches a stop, or a 3 x RMS
 * dynamic tyre load above the static one (a negative r.m.s. is IH_ERR_INPUT; NAN skips that station).
 * *text: one line per warning ("" none), malloc'd (ih_free). */
IH_API ih_status ih_linear_validity(const ih_linear *L, const ih_model *m, const double *travel_rms_m, const double *fz_rms_N,
                                    char **text);
/* Write L as `ihsim linearize` does: format "json" (names, units, matrices, operating point) or
 * "octave" (a script defining A, B, C, D and the name lists). IH_ERR_IO when f cannot be written. */
IH_API ih_status ih_linear_write(const ih_linear *L, const char *format, FILE *f);

/* ------------------------------------------------------------------ modes */

typedef struct ih_mode {
    double f_Hz;                 /* undamped natural frequency |lambda| / (2 pi) */
    double zeta;                 /* damping ratio -Re(lambda) / |lambda| */
    double re, im;               /* the eigenvalue of A (1/s), im > 0 */
    const double *share;         /* share of the mode's kinetic energy per ride coordinate (nride values
                                    in ih_ride_coord's order, summing to 1; in the caller's share array) */
    double fluid;                /* the oil's compression energy over the mode's whole energy */
    char name[24];               /* from the shape: bounce, roll, pitch, hop_front_bounce, hop_warp, fluid ... */
} ih_mode;

/* The oscillating modes below fmax_Hz of the ride model linearised at its trim (also for a
 * handling scenario, whose planar motion is not linearised here), sorted by frequency, as `ihsim
 * analyze SCENARIO`: road_class as ih_linearize. Up to max into out (the caller's); *n the count;
 * the energy shares into share (the caller's, max * nride doubles; nride: the model's ride
 * coordinates, ih_ride_coord_count, else IH_ERR_INPUT), out[i].share pointing at mode i's. */
IH_API ih_status ih_modes(const ih_model *m, int road_class, double fmax_Hz, ih_mode *out, int max, int *n, double *share,
                          int nride);
/* The same from definitions (e.g. a model's with another vehicle or a --vary change; sizes checked). */
IH_API ih_status ih_modes_of_defs(const ih_scenario_def *scenario, const ih_vehicle_def *v, const ih_suspension_def *s,
                                  int road_class, double fmax_Hz, ih_mode *out, int max, int *n, double *share, int nride);

/* ------------------------------------------------------------------ fixed-body properties */

#define IH_PROPS_MAX_AXLE 6               /* axles of ih_props's per-axle arrays */
#define IH_PROPS_MAX_MODE 12              /* fixed-body modes: 2 per axle */

/* A suspension's fixed-body properties at design height (docs/ANALYSIS.md, `ihsim analyze`).
 * Fields that need the geometry (masses, levers) are NAN without it. The paper's fields (front,
 * rear, warp, RSDR, VPI) are of two axles: NAN for more, whose modes and axles the arrays after
 * nmode hold (for two axles too: mode 3 is the warp). */
typedef struct ih_props {
    size_t size;                         /* sizeof(ih_props), set by the library */
    int dof;                             /* static groups of the fluid network */
    int lesis_order;                     /* 2 nstrut - dof (the paper's 8 - dof for four struts) */
    int feasible;                        /* 1: DOF >= 4 and positive mode stiffnesses */
    char reason[256];                    /* why (not) feasible, in words */
    double k_bounce_front_N_per_m, k_bounce_rear_N_per_m;      /* per axle */
    double k_roll_front_Nm_per_rad, k_roll_rear_Nm_per_rad;
    double k_pitch_Nm_per_rad;
    double k_warp_front_Nm_per_rad, k_warp_rear_Nm_per_rad;    /* the axles under the warp shape */
    double k_warp_Nm_per_rad;                                  /* body free */
    double k_warp_series_Nm_per_rad;                           /* paper Eq. 8 taken literally */
    double rsdr;                                               /* roll stiffness distribution ratio */
    double f_bounce_front_Hz, f_bounce_rear_Hz;
    double damping_bounce_crack_N[2], damping_bounce_open_N[2]; /* front, rear: at crack and full-open speed */
    double vpi_quantitative;                                   /* paper Eq. 1 on the quantitative scales */
    double vpi_scale[4];                                       /* bounce, roll, pitch, warp (1..5) */
    int naxle, nmode;                    /* axles; fixed-body modes (2 naxle, ih_fixed_body_mode_name's order) */
    int nfree;                           /* articulation combinations of no stiffness (equalised, body free) */
    char mode_name[IH_PROPS_MAX_MODE][12];   /* bounce, roll, pitch, then warp (two axles) or twist1, bend2, twist2, ... */
    double k_mode[IH_PROPS_MAX_MODE];    /* at design height: bounce N/m, roll and pitch N m/rad; warp N m/rad,
                                            body free; articulations of 3+ axles N/m of modal amplitude, body free */
    double k_bounce_axle_N_per_m[IH_PROPS_MAX_AXLE], k_roll_axle_Nm_per_rad[IH_PROPS_MAX_AXLE];
    double f_bounce_axle_Hz[IH_PROPS_MAX_AXLE];                /* sqrt(k_axle / (2 m_corner)) / 2 pi */
    double damping_bounce_crack_axle_N[IH_PROPS_MAX_AXLE], damping_bounce_open_axle_N[IH_PROPS_MAX_AXLE];
} ih_props;

/* Fixed-body properties of s with the geometry of v (NULL: s's [design]) into *out (the caller's,
 * out_size = sizeof *out: ih_suspension_props_of passes it). IH_ERR_SOLVER when the quasi-static
 * network has no solution at design height (hydraulic lock, vanishing gas). */
IH_API ih_status ih_suspension_props_sized(const ih_suspension_def *s, const ih_vehicle_def *v, ih_props *out, size_t out_size);
#define ih_suspension_props_of(s, v, out) ih_suspension_props_sized((s), (v), (out), sizeof *(out))
/* The same for the model's suspension and vehicle. */
IH_API ih_status ih_props_sized(const ih_model *m, ih_props *out, size_t out_size);
#define ih_props_of(m, out) ih_props_sized((m), (out), sizeof *(out))
/* Two axles: stiffness of one mode ("bounce", "roll", "pitch", "warp") at strut amplitude x_m (m, compression
 * positive at fl) as `ihsim props --defl` (more axles: IH_ERR_INPUT, ih_fixed_body_mode_stiffness): k[0] front, k[1] rear (bounce N/m per axle, roll and warp
 * N m/rad), k[2] total (pitch: the only one; warp body free). IH_ERR_SOLVER where a gas volume vanishes. */
IH_API ih_status ih_mode_stiffness(const ih_suspension_def *s, const ih_vehicle_def *v, const char *mode, double x_m,
                                   double k[3]);

/* ------------------------------------------------------------------ a suspension on its design geometry */

/* The fixed-body modes of ihsim analyze and ihsim props (docs/ANALYSIS.md): strut amplitudes and
 * speeds of shape bounce (+x at every strut), roll (+x left, -x right), pitch (+x front, -x rear),
 * warp (+x fl and rr, -x fr and rl), compression positive at fl. */
typedef enum { IH_BODY_BOUNCE = 0, IH_BODY_ROLL = 1, IH_BODY_PITCH = 2, IH_BODY_WARP = 3 } ih_body_mode;

/* A suspension's quasi-static fluid network on its design geometry (opaque; read only once made:
 * many threads may query one). */
typedef struct ih_fixed_body ih_fixed_body;
/* Build from s with the geometry (masses, strut spacing, levers) of v, or else s's [design], or
 * none (NULL v and no [design]: stiffnesses that need it are NAN). The definitions get the checks
 * of a file (sizes first) and stay valid and unchanged while b lives; *out: release with
 * ih_fixed_body_free. */
IH_API ih_status ih_fixed_body_create(const ih_suspension_def *s, const ih_vehicle_def *v, ih_fixed_body **out);
/* Release (NULL is ignored). */
IH_API void ih_fixed_body_free(ih_fixed_body *b);
/* 1 when masses and levers are known (from v or the [design]), else 0. */
IH_API int ih_fixed_body_has_geometry(const ih_fixed_body *b);
/* The network's static groups (its DOF), nodes and edges (valves, orifices, pipes). */
IH_API int ih_fixed_body_groups(const ih_fixed_body *b);
IH_API int ih_fixed_body_nodes(const ih_fixed_body *b);
IH_API int ih_fixed_body_edges(const ih_fixed_body *b);
/* Node i's name ("fl.1", "line_front", ...; the body's string) and its static group (0 .. groups - 1,
 * into *group, may be NULL); NULL for an i out of range. */
IH_API const char *ih_fixed_body_node(const ih_fixed_body *b, int i, int *group);
/* 1 if port 3 of the strut at corner (IH_FL .. IH_RR, or any station index) is piped, 0 if not, -1 out of range. */
IH_API int ih_fixed_body_port3_piped(const ih_fixed_body *b, int corner);

/* A mode's stiffness at one amplitude (paper Eq. 5-8). */
typedef struct ih_body_stiffness {
    size_t size;                 /* sizeof(ih_body_stiffness), set by the library */
    double k_front, k_rear;      /* per axle: bounce N/m, roll and warp N m/rad (NAN for pitch) */
    double k_total;              /* bounce, roll: the sum; pitch: Eq. 7 (N m/rad); warp: body free */
    double k_series;             /* warp: Eq. 8 taken literally, k_front k_rear / (k_front + k_rear) */
    double rsdr;                 /* roll: (k_front / m_front) / (k_rear / m_rear), NAN without geometry */
} ih_body_stiffness;
/* Two axles: stiffness of mode at strut amplitude x_m (m, |x_m| <= 10) into *out (the caller's, out_size =
 * sizeof *out: the macro passes it). IH_ERR_SOLVER where a gas volume vanishes; IH_ERR_INPUT for
 * more axles (ih_fixed_body_mode_stiffness). */
IH_API ih_status ih_fixed_body_stiffness_sized(const ih_fixed_body *b, ih_body_mode mode, double x_m, ih_body_stiffness *out,
                                               size_t out_size);
#define ih_fixed_body_stiffness(b, mode, x_m, out) ih_fixed_body_stiffness_sized((b), (mode), (x_m), (out), sizeof *(out))
/* Two axles (more: ih_fixed_body_mode_damping): dissipative force or moment of mode at strut speed v_mps (m/s, |v| <= 10): out[0] front, out[1]
 * rear (the caller's, 2 doubles); bounce N per axle, roll and warp N m per axle, pitch the moment
 * (N m) in out[0] and NAN in out[1]. IH_ERR_SOLVER where the network has no flow solution. */
IH_API ih_status ih_fixed_body_damping(const ih_fixed_body *b, ih_body_mode mode, double v_mps, double *out);

/* Any axle count (docs/ANALYSIS.md "Any number of axles"): the body's axles and its fixed-body modes,
 * 2 per axle: 0 bounce, 1 roll, 2 pitch, then the wheel set's articulations (two axles: 3 warp;
 * more: twist1, bend2, twist2, ..., the discrete orthogonal polynomials in the axle position). */
IH_API int ih_fixed_body_axles(const ih_fixed_body *b);
IH_API int ih_fixed_body_mode_count(const ih_fixed_body *b);
/* Mode i's name (a static string), NULL out of range. */
IH_API const char *ih_fixed_body_mode_name(const ih_fixed_body *b, int mode);
/* Mode i's shape: the strut deflections (m, compression positive) per unit amplitude, one per
 * station (the caller's, 2 naxle doubles). IH_ERR_INPUT for a mode out of range. */
IH_API ih_status ih_fixed_body_mode_shape(const ih_fixed_body *b, int mode, double *defl);
/* Stiffness of mode at strut amplitude x_m (m, |x_m| <= 10): k_axle (NULL, or naxle doubles: bounce
 * N/m, roll and pitch N m/rad per axle, NAN for articulations), *k_total (as ih_props's k_mode),
 * k_fixed (NULL, or the articulation's with the body held, N/m; NAN otherwise and for two axles).
 * IH_ERR_SOLVER where a gas volume vanishes or the body is not held. */
IH_API ih_status ih_fixed_body_mode_stiffness(const ih_fixed_body *b, int mode, double x_m, double *k_axle, double *k_total,
                                              double *k_fixed);
/* Dissipative force of mode at strut speed v_mps (m/s, |v| <= 10): f_axle (NULL, or naxle doubles:
 * bounce N, roll N m per axle, else NAN), *f_total (bounce N, roll and pitch N m, articulation the
 * generalised force sum s_i F_i in N). IH_ERR_SOLVER where the network has no flow solution. */
IH_API ih_status ih_fixed_body_mode_damping(const ih_fixed_body *b, int mode, double v_mps, double *f_axle, double *f_total);

/* A sensitivity change of s in place, as `ihsim analyze --vary`: "fl.A3,fr.A3=+20%" (A1, A3 or V40
 * of the named corners by a percentage above -100), load capacity and static pressures kept (a
 * change dA3 is matched by dA1 = dA3, times p3/p0 for type A). IH_ERR_INPUT names the valid forms. */
IH_API ih_status ih_suspension_vary(ih_suspension_def *s, const char *spec);
/* The vehicle property index of paper Eq. 1 from the four 1..5 scales (bounce, roll, pitch, warp):
 * 0.3 |b - 3| + 0.5 |r - 5| + 0.1 |p - 5| + 0.1 |w - 1| (lower is better). */
IH_API double ih_vpi(double bounce, double roll, double pitch, double warp);

/* ------------------------------------------------------------------ sizing */

/* Size a design input (ih_suspension_load_design) into a complete suspension *out (on IH_OK its
 * parts in a block of its own: release with ih_suspension_def_release), as `ihsim size`; a
 * one-line account of what was and was not matched into report (len bytes). */
IH_API ih_status ih_size(const ih_suspension_def *design, ih_suspension_def *out, char *report, size_t len);

#endif
