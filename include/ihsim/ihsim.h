/* ihsim: full-vehicle ride simulator for interconnected hydro-pneumatic suspensions.
 * Public API. SI units everywhere: m, kg, s, N, Pa (gauge unless a name says _abs), rad.
 * Conventions (ISO 8855): x forward, y left, z up; roll positive left side up, pitch positive
 * nose down; strut deflection positive in compression. See docs/MODEL.md. */
#ifndef IHSIM_IHSIM_H
#define IHSIM_IHSIM_H

#include <stddef.h>

/* Every function and object of the public API carries IH_API: libihsim.so is built with
 * -fvisibility=hidden and exports exactly these (a test compares `nm -D` with the headers). */
#ifndef IH_API
#define IH_API __attribute__((visibility("default")))
#endif

/* Thread safety, for every function below unless it says otherwise: any function may be called
 * from any thread at once on different objects (models, definitions, options); one object is
 * read by many threads at once only through const pointers. The library installs no signal
 * handler, reads no environment variable and keeps no registry of files; its shared state is two
 * mutex-guarded caches: parsed .tir files keyed by path and exact content (an edited file is read
 * afresh), and the fishhook's SIS pre-run results keyed by the exact text of its inputs and the
 * content of the files they name (a hit gives the bytes the run would). */

#define IH_VERSION "0.1.0"
#define IH_SOVERSION 5   /* libihsim.so.5: bumped whenever a public struct or signature changes */
#define IH_PATM_PA 101325.0 /* atmospheric pressure used to turn gauge into absolute, Pa */
#define IH_G_MPS2 9.80665   /* standard gravity, m/s^2 */

/* Status codes: the CLI exit status is the code itself. */
typedef enum { IH_OK = 0, IH_ERR_SOLVER = 1, IH_ERR_INPUT = 2, IH_ERR_IO = 3 } ih_status;

/* Wheel stations: two per axle, left then right, axles front to rear (two axles: fl fr rl rr).
 * Every per-station array and output column is in this order. */
/* The name of wheel station i of a vehicle with naxle axles: "fl" "fr" "rl" "rr" for two axles,
 * "1l" "1r" "2l" ... (axle number from the front, side) for 3 to 6; a static string, NULL when i
 * or naxle is out of range (naxle: 2 to 6, the axle counts this library models). */
IH_API const char *ih_station_name(int naxle, int i);

typedef enum { IH_STRUT_B = 0, IH_STRUT_A = 1 } ih_strut_type; /* B single gas, A twin gas */

/* A damper valve (paper Eq. 3): bleed area always open, plus a valve area that opens smoothly
 * between the cracking and full-open pressure differences, separately in compression and rebound. */
typedef struct ih_valve_def {
    double bleed_m2;      /* constant bleed orifice area a_c, m^2 */
    double comp_m2;       /* extra valve area when fully open in compression a_vc, m^2 */
    double reb_m2;        /* extra valve area when fully open in rebound a_ve, m^2 */
    double crack_comp_Pa; /* P_csl: pressure difference where the compression valve starts to open */
    double open_comp_Pa;  /* P_csh: pressure difference where it is fully open */
    double crack_reb_Pa;  /* P_esl */
    double open_reb_Pa;   /* P_esh */
} ih_valve_def;

/* One strut (paper Fig. 1). Volumes are at the design ride height (deflection 0). */
typedef struct ih_strut_def {
    ih_strut_type type;
    double A1_m2;       /* bore (chamber 1) piston area */
    double A3_m2;       /* annulus (chamber 3) area, < A1 */
    double V10_m3;      /* oil volume of chamber 1 at design height */
    double V20_m3;      /* oil volume of chamber 2 (hollow rod) at design height */
    double V30_m3;      /* chamber 3 volume at design height (oil for B, gas for A) */
    double V40_m3;      /* gas 4 volume behind the floating piston at design height */
    double p0_Pa;       /* static (design-height) pressure of chambers 1, 2, 4 (and 3 for B) */
    double p3_Pa;       /* static pressure of the annulus gas, type A only */
    ih_valve_def a12;   /* valve between chambers 1 and 2 */
    ih_valve_def a13;   /* passage between chambers 1 and 3 (type B, only while port 3 is unpiped) */
    double bump_m;      /* compression at which the bump stop touches, m (> 0) */
    double rebound_m;   /* extension at which the rebound stop touches, m (> 0) */
    double stop_k_N_per_m; /* stop stiffness once fully engaged */
    double stop_ramp_m; /* length of the smooth (quadratic) engagement of a stop */
    /* seal friction (docs/MODEL.md, Seal friction): off while friction_coulomb_N and friction_pressure_m2 are 0 */
    double friction_coulomb_N;        /* Coulomb (sliding) friction force of the seals at zero pressure */
    double friction_pressure_m2;      /* seal load growing with the bore pressure: + this x p1_abs (N/Pa = m^2) */
    double friction_static_ratio;     /* breakaway / Coulomb force (Stribeck peak; 1: none) */
    double friction_stribeck_mps;     /* Stribeck velocity: the breakaway excess decays as exp(-(v/vs)^2) */
    double friction_viscous_Ns_per_m; /* viscous seal friction */
    double friction_smoothing_mps;    /* regularisation velocity of the sign function: tanh(v / this) */
    /* gas spaces (docs/MODEL.md, Gas thermal model): IH_GAS_POLYTROPIC (the fluid's gas_n) or IH_GAS_THERMAL */
    int gas4_model, gas3_model;       /* gas 4, and the annulus gas of a type A strut */
    double gas4_tau_s, gas3_tau_s;    /* thermal time constant m c_v / (h A) of the gas (Pourmovahed and Otis) */
    /* equation of state of each gas space (docs/MODEL.md, Real nitrogen): IH_EOS_IDEAL (p V = m R T,
     * the paper's) or IH_EOS_NITROGEN (real nitrogen, Z(rho, T)) */
    int gas4_eos, gas3_eos;
} ih_strut_def;
typedef enum { IH_GAS_POLYTROPIC = 0, IH_GAS_THERMAL = 1 } ih_gas_model;
typedef enum { IH_EOS_IDEAL = 0, IH_EOS_NITROGEN = 1 } ih_gas_eos;

/* Ports that pipes join: 1 and 3 are chambers 1 and 3, 4 is the gas behind the floating piston. */
typedef struct ih_pipe_def {
    int corner_a, port_a, corner_b, port_b;
    double length_m, diameter_m;
    int inertance;      /* 1: the oil flow is a state with fluid inertance rho L / A */
    int line;           /* line of the definition in the suspension file (for messages) */
} ih_pipe_def;

typedef struct ih_fluid_def {
    double rho_kg_per_m3; /* oil density */
    double mu_Pa_s;       /* oil dynamic viscosity */
    double beta_Pa;       /* effective bulk modulus of oil plus hose */
    double Cd;            /* orifice discharge coefficient */
    double gas_n;         /* polytropic index of the gas (1 isothermal .. 1.4 adiabatic) */
    double laminar_delta; /* laminar orifice coefficient: Cd = delta sqrt(Re) at low Reynolds numbers
                             (0.2 for a sharp-edged orifice, Merritt 1967 sec. 3.3) */
    double p_cav_Pa;      /* gauge pressure of the cavitation floor of oil nodes */
    double gas_T_K;       /* wall temperature of the gas spaces = their charge temperature (thermal gas model) */
    char oil_name[64];    /* the oil of the Walther fit (a label) */
    double oil_nu40_cSt, oil_nu100_cSt; /* its data-sheet kinematic viscosities at 40 and 100 deg C (0: none) */
} ih_fluid_def;

/* The design a suspension file was sized for (its [design] section; written by `ihsim size`). */
typedef struct ih_design_def {
    int present;
    double p0_Pa;              /* static charge pressure */
    double area_ratio;         /* A3 / A1 */
    double f_bounce_Hz;        /* target bounce frequency, suspension rate alone */
    int naxle;                 /* entries of the two per-axle arrays: the struts' axles (2 to 6) with [design], 0 without */
    double *m_corner_kg;       /* sprung mass per wheel station, per axle, front first */
    double *ts_m;              /* strut half spacing per axle */
    double lf_m, lr_m;         /* CG to front and rear axle */
    double zeta_crack, zeta_open; /* damping force as a share of critical at v_crack and v_open */
    double v_crack_mps, v_open_mps;
    double dead_length_m;      /* oil column lengths that set V10, V20 and (strut B) V30 */
    double gas3_length_m;      /* strut A: annulus gas column, V30 = A3 * gas3_length_m */
    double oil_pipe_d_m, gas_pipe_d_m;
    char *bar_match;           /* sized suspension whose static roll stiffness the bars match (NULL: none) */
    char *note;                /* reasoning behind the wiring (NULL: none) */
} ih_design_def;

/* The paper's Table 1 qualitative stiffness scales (1 lowest .. 5 highest). */
typedef struct ih_vpi_def {
    int present;
    double bounce, roll, pitch, warp;
} ih_vpi_def;

/* The top-level definitions, the summary and the option structs begin with `size`: the library
 * sets it to sizeof the struct it was built with in every one it fills, and checks it in every one
 * it is handed (a program built against another header gets IH_ERR_INPUT and a message, never a
 * write past its struct). Fill option structs with their ..._default_...() function.
 *
 * Definitions hold their variable parts (names, paths, struts, pipes, axles, bumps, tables) as
 * pointers with counts. The library only reads the definitions it is handed: point the fields at
 * your own arrays and strings (NULL with a count of 0: none; a NULL string: ""). A definition the
 * library fills (a loader, ih_*_def_copy, ih_size) keeps all of them in one block of its own,
 * `alloc`: release it with ih_*_def_release, which frees that block only, so fields you pointed
 * elsewhere stay yours. Copying such a definition by value shares its block: release one copy
 * only. A definition the library fills is overwritten: release the block it held first (the
 * library cannot tell a held block from uninitialised memory). The `size` fields cover the
 * top-level structs; the layouts of the parts (struts, pipes, axles, bumps) are covered by the
 * soname, which changes with any public struct. */
typedef struct ih_suspension_def {
    size_t size;          /* sizeof(ih_suspension_def), set by the library */
    char *name;
    char *path;
    ih_design_def design;
    ih_vpi_def vpi;
    int nstrut;           /* one strut per wheel station (4: fl fr rl rr) */
    ih_strut_def *strut;
    int npipe;            /* pipes between the struts' ports */
    ih_pipe_def *pipe;
    int naxle;            /* entries of bar_Nm_per_rad (0: no bars; read back as two rates of 0) */
    double *bar_Nm_per_rad; /* anti-roll bar torsional rate per axle, front first (0: none) */
    ih_fluid_def fluid;
    void *alloc;          /* the library's block behind a definition it filled; NULL in yours */
} ih_suspension_def;

/* One axle of the vehicle: the tyre model is a vertical spring-damper that cannot pull. */
typedef struct ih_axle_def {
    double unsprung_kg;       /* unsprung mass per corner */
    double track_m;           /* tyre contact track (dual centres at the rear) */
    double strut_half_m;      /* half spacing of the struts (paper l_s) */
    double roll_centre_m;     /* roll-centre height above ground */
    double tyre_k_N_per_m;    /* vertical tyre rate per corner (duals: the pair) */
    double tyre_c_Ns_per_m;   /* vertical tyre damping per corner */
    double tyre_radius_m;     /* unloaded tyre radius */
    char *tyre_file;          /* Magic Formula .tir file (handling), resolved against the vehicle file (NULL: none) */
    long tyres_per_wheel;     /* 2: duals as one equivalent tyre carrying twice the forces */
    double wheel_inertia_kg_m2; /* spin inertia of the wheel (of the pair for duals) */
    double relax_long_m, relax_lat_m; /* first-order relaxation lengths (0: none) */
    double brake_gain_Nm_per_Pa; /* wheel brake torque per unit brake pressure */
    int tyre_limits;          /* ih_tyre_limits: inputs outside the .tir validity ranges */
    double x_m;               /* axle position ahead of the sprung CG (m; behind it negative): vehicles of
                                 3 or more axles; two-axle ones are placed by lf_m, lr_m (x_m unused) */
    double steering_ratio;    /* handwheel / road-wheel angle of a steered axle after the first (< 0: steers
                                 against the first; 0: not steered; else |ratio| >= 1); axle[0]: 0 (its ratio is
                                 ih_vehicle_def.steering_ratio) */
    double drive_share;       /* share of the drive force on this axle, 0 to 1 (every axle 0: drive_axle alone;
                                 else the shares sum to 1) */
} ih_axle_def;
/* Slips and loads outside a .tir file's ranges: evaluated at the limit (as MF tools do) or by the
 * formula as it is. Either way the time spent there is reported (summary tyre_out_of_range_s). */
typedef enum { IH_TYRE_LIMITS_CLAMP = 0, IH_TYRE_LIMITS_EXTRAPOLATE = 1 } ih_tyre_limits;

typedef struct ih_vehicle_def {
    size_t size;             /* sizeof(ih_vehicle_def), set by the library */
    char *name;
    char *path;
    double mass_kg;          /* sprung mass */
    double Ixx_kg_m2, Iyy_kg_m2, Izz_kg_m2;
    double cg_height_m;      /* sprung-mass CG above ground */
    double cg_lateral_m;     /* sprung-mass CG left of the centre line (an off-centre payload; default 0) */
    double lf_m, lr_m;       /* CG to front and rear axle (more than two axles: the first's x_m and minus the last's) */
    double pitch_centre_m;   /* pitch-centre height: longitudinal forces reach the body there */
    double steering_ratio;   /* handwheel angle / road-wheel angle */
    double brake_lag_s;      /* first-order lag of the (air) brake torque */
    int drive_axle;          /* 0 front, 1 rear (the last axle): the driven axle while every axle's drive_share is 0 */
    int naxle;               /* axles (2 to 6), front to rear */
    ih_axle_def *axle;
    void *alloc;             /* the library's block behind a definition it filled; NULL in yours */
} ih_vehicle_def;

typedef enum { IH_BUMP_HALF_SINE, IH_BUMP_HAVERSINE, IH_BUMP_RAMP_STEP, IH_BUMP_TRAPEZOID } ih_bump_shape;
enum { IH_TRACK_LEFT = 1, IH_TRACK_RIGHT = 2, IH_TRACK_BOTH = 3 };

typedef struct ih_bump_def {
    ih_bump_shape shape;
    int track;          /* IH_TRACK_* bit mask */
    double start_m;     /* road distance where the feature starts */
    double length_m;    /* length along the road */
    double height_m;    /* height (negative: a pothole) */
    double ramp_m;      /* trapezoid ramp length */
} ih_bump_def;

typedef struct ih_road_def {
    int nbump;
    ih_bump_def *bump;
    char *csv_path;              /* NULL or a CSV profile: distance_m,left_m,right_m */
    double csv_scale;            /* multiplies the CSV heights */
    int random_class;            /* ISO 8608 class 1..8 (A..H) of a generated random profile, 0: none */
    double random_length_m;      /* length of the generated profile (from road distance -10 m) */
    long random_seed;            /* seed of the phases: the same seed, the same road */
    int random_same_tracks;      /* 1: both tracks identical; 0: independent phases */
    double random_taper_m;       /* > 0: the profile is flat before road distance 0 and after its end,
                                    faded in and out by raised cosines of this length */
    int interpolation;           /* between profile samples: IH_INTERP_AUTO (spline for random, linear
                                    for CSV profiles), IH_INTERP_LINEAR or IH_INTERP_SPLINE */
} ih_road_def;
typedef enum { IH_INTERP_AUTO = 0, IH_INTERP_LINEAR = 1, IH_INTERP_SPLINE = 2 } ih_interp_kind;

typedef struct ih_solver_def {
    double rtol;
    double atol_pos_m, atol_vel_mps, atol_p_Pa, atol_q_m3ps, atol_ang_rad, atol_rate_radps;
    double max_step_s;
    long max_steps;
    double max_wall_s;           /* wall-clock limit of one run (s): a stalled solver ends with exit 1 */
    double nonlin_conv_coef;     /* CVODE's Newton convergence coefficient (CVodeSetNonlinConvCoef) */
    int jacobian;                /* Newton matrix: IH_JAC_ANALYTIC (handling models: tyres by per-wheel
                                    difference quotients) or IH_JAC_DIFFERENCE (CVODE's quotients) */
    int linear_solver;           /* IH_LINSOL_KLU (SuiteSparse KLU on the sparse Jacobian) or
                                    IH_LINSOL_DENSE */
    int newton;                  /* IH_NEWTON_BROYDEN (CVODE's Newton with Broyden's update inside each
                                    solve, default) or IH_NEWTON_CHORD (CVODE's Newton as it is) */
    long max_newton_iters;       /* Newton iterations per attempt (CVodeSetMaxNonlinIters; default 7) */
} ih_solver_def;
typedef enum { IH_LINSOL_KLU = 0, IH_LINSOL_DENSE = 1 } ih_linsol_kind;
typedef enum { IH_NEWTON_BROYDEN = 0, IH_NEWTON_CHORD = 1 } ih_newton_kind;
typedef enum { IH_JAC_ANALYTIC = 0, IH_JAC_DIFFERENCE = 1 } ih_jacobian_kind;

typedef enum { IH_MODEL_RIDE = 0, IH_MODEL_HANDLING = 1 } ih_model_kind;
typedef enum { IH_STEER_NONE = 0, IH_STEER_TABLE, IH_STEER_CSV, IH_STEER_SIS, IH_STEER_FISHHOOK, IH_STEER_STEP } ih_steer_kind;
typedef enum { IH_BRAKE_NONE = 0, IH_BRAKE_DECEL, IH_BRAKE_PRESSURE } ih_brake_kind;
typedef enum { IH_SPEED_HOLD = 0, IH_SPEED_COAST = 1 } ih_speed_kind;

/* Handwheel input: a table, a CSV, or a generated manoeuvre (angles at the handwheel). */
typedef struct ih_steer_def {
    ih_steer_kind kind;
    double start_s;          /* generated manoeuvres start here */
    double rate_dps;         /* SIS ramp rate, fishhook rate, step ramp rate */
    double amplitude_deg;    /* fishhook (0: 6.5 x the SIS angle at 0.3 g, found by an SIS run), step */
    int right_first;         /* fishhook/step: 1 steers right first */
    int dwell_fixed;         /* fishhook: 1 = fixed dwell_s, 0 = until the roll rate falls to roll_rate_dps */
    double dwell_s, roll_rate_dps, hold_s;
    double sis_speed_mps;    /* fishhook auto amplitude: the SIS speed (50 mph) */
    int ntable;              /* rows of the table */
    double *table_t, *table_deg; /* IH_STEER_TABLE: time (s) and handwheel angle (deg), ntable each */
    char *csv_path;          /* IH_STEER_CSV: the CSV file (NULL: none) */
} ih_steer_def;

typedef struct ih_brake_def {
    ih_brake_kind kind;
    double start_s;
    double decel_mps2;       /* IH_BRAKE_DECEL: demanded deceleration */
    double pressure_Pa;      /* IH_BRAKE_PRESSURE: demanded brake pressure */
    double front_share;      /* share of the brake force on the front axle (< 0: static axle load share) */
} ih_brake_def;

typedef struct ih_speed_def {
    ih_speed_kind kind;      /* hold: PI drive torque on the driven axle; coast: no drive */
    double kp_per_s, ki_per_s2;
} ih_speed_def;

typedef struct ih_scenario_def {
    size_t size;             /* sizeof(ih_scenario_def), set by the library */
    char *name;
    char *path;
    char *vehicle_path;      /* resolved relative to the scenario file */
    char *suspension_path;
    double duration_s;
    double speed_mps;
    double output_step_s;
    int output_trace;        /* 1: write trace.csv's rows (default); 0: its header only (every metric is kept) */
    ih_road_def road;
    ih_solver_def solver;
    ih_model_kind model;
    double friction;         /* road friction scale on the tyres' peak friction */
    ih_steer_def steer;
    ih_brake_def brake;
    ih_speed_def speed;
    double rollover_deg;     /* the run stops when |roll| exceeds this */
    double stopped_mps;      /* the run stops when braking has slowed the vehicle below this */
    double lift_height_m;    /* two-wheel lift: both wheels of one side at least this far up */
    /* [comfort]: the point of the body where ISO 2631-1 whole-body vibration is evaluated, from the
     * sprung CG in body axes (x forward, y left, z up), m; default the shipped truck's driver seat */
    double seat_x_m, seat_y_m, seat_z_m;
    /* oil temperature (deg C; NaN: none): the oil's viscosity from its Walther fit (ih_fluid_def) at
     * this temperature replaces mu_Pa_s */
    double oil_temperature_C;
    void *alloc;             /* the library's block behind a definition it filled; NULL in yours */
} ih_scenario_def;

/* Default definitions: every field at a documented default (see docs/FILES.md), size set, every
 * pointer NULL and every count 0 (give a vehicle its axles, a suspension its struts: one per wheel
 * station, e.g. from ih_axle_default_def and ih_strut_default_def). Returned by value; no
 * allocation, no error. */
IH_API ih_strut_def ih_strut_default_def(void);
IH_API ih_axle_def ih_axle_default_def(void);
IH_API ih_suspension_def ih_suspension_default_def(void);
IH_API ih_vehicle_def ih_vehicle_default_def(void);
IH_API ih_scenario_def ih_scenario_default_def(void);
/* Release the block of a definition the library filled (its alloc; NULL, or a definition without
 * a block, is ignored) and set its pointers that point into it to NULL with their counts 0 (also a
 * tyre_file of your own axles that points into it); fields you pointed elsewhere are left. */
IH_API void ih_suspension_def_release(ih_suspension_def *d);
IH_API void ih_vehicle_def_release(ih_vehicle_def *d);
IH_API void ih_scenario_def_release(ih_scenario_def *d);
/* A deep copy of src into *dst (a block of dst's own, to change freely and release; dst == src
 * replaces src's block): src checked as the library checks any definition it is handed (size,
 * counts, string lengths). IH_OK, IH_ERR_INPUT (nothing allocated, dst unchanged) or IH_ERR_IO. */
IH_API ih_status ih_suspension_def_copy(const ih_suspension_def *src, ih_suspension_def *dst);
IH_API ih_status ih_vehicle_def_copy(const ih_vehicle_def *src, ih_vehicle_def *dst);
IH_API ih_status ih_scenario_def_copy(const ih_scenario_def *src, ih_scenario_def *dst);

/* Error text of the last failing call on this thread ("FILE:LINE: ..."): thread-local, owned by
 * the library, valid until this thread's next call into it; "" when nothing failed yet. */
IH_API const char *ih_last_error(void);
/* Set this thread's ih_last_error() text to a copy of text (cut at 8191 bytes, control characters
 * as '?'): for a client that reports its own failures through the library's channel. */
IH_API void ih_set_error_text(const char *text);
/* Release memory the library handed out (ih_run_options.summary_json, ih_*_to_ini); NULL is ignored. */
IH_API void ih_free(void *p);
/* The library's version ("0.1.0"), which may differ from the IH_VERSION a program was compiled
 * with; a static string. */
IH_API const char *ih_version(void);

/* Load and validate model files (INI) into *out (the caller's; out_size = sizeof *out, which the
 * macros below pass: another size gives IH_ERR_INPUT and *out is not written). Overrides are
 * "section.key=value" strings applied after the file (to whichever file owns the section),
 * reported as "--set" on error. IH_OK, IH_ERR_INPUT (ih_last_error: "FILE:LINE: ...") or IH_ERR_IO;
 * on IH_OK *out's variable parts are in a block of its own (release with ih_*_def_release); on an
 * error nothing is allocated and *out is unspecified. Call them through the macros. */
IH_API ih_status ih_vehicle_load_sized(const char *path, const char *const *overrides, int noverride,
                                       ih_vehicle_def *out, size_t out_size);
IH_API ih_status ih_suspension_load_sized(const char *path, const char *const *overrides, int noverride,
                                          ih_suspension_def *out, size_t out_size);
/* A design input for `ihsim size`: strut types, pipes and [design] targets; sizes may be absent. */
IH_API ih_status ih_suspension_load_design_sized(const char *path, ih_suspension_def *out, size_t out_size);
IH_API ih_status ih_scenario_load_sized(const char *path, const char *const *overrides, int noverride,
                                        ih_scenario_def *out, size_t out_size);
#define ih_vehicle_load(path, overrides, noverride, out) \
    ih_vehicle_load_sized((path), (overrides), (noverride), (out), sizeof *(out))
#define ih_suspension_load(path, overrides, noverride, out) \
    ih_suspension_load_sized((path), (overrides), (noverride), (out), sizeof *(out))
#define ih_suspension_load_design(path, out) ih_suspension_load_design_sized((path), (out), sizeof *(out))
#define ih_scenario_load(path, overrides, noverride, out) \
    ih_scenario_load_sized((path), (overrides), (noverride), (out), sizeof *(out))

/* Result of a run: every figure of summary.json (the metric table below names them; read any by
 * name with ih_result_get), solver statistics and timings. */
typedef struct ih_summary {
    size_t size;           /* sizeof(ih_summary), set by the library */
    double az_wk_rms_mps2; /* ISO 2631-1 Wk-weighted RMS of az (NaN when the output step exceeds 5 ms) */
    double az_rms_mps2, az_max_mps2, roll_max_deg, pitch_max_deg, defl_max_m, defl_min_m;
    double fz_min_N;
    double oil_mass_error_rel_max; /* largest relative drift of any static group's oil from the trim */
    int wheel_lift;
    int nevents;
    long steps, rhs_evals, rhs_evals_jac, jac_evals, err_test_fails, nonlin_fails;
    double sim_s, wall_s, output_s;
    double realtime_factor;        /* simulated s per wall s of trim and integration, trace writing excluded */
    double realtime_factor_total;  /* the same with the trace writing included */
    double fail_time_s; /* time of a solver failure, or -1 */
    /* handling */
    double ltr_max, ay_max_mps2, yaw_rate_max_dps, lift_time_s, stopping_distance_m, mean_decel_mps2;
    double delta_sw_0p3g_deg, rollover_time_s, fishhook_amplitude_deg;
    double tyre_out_of_range_s; /* time with a tyre input outside its .tir file's validity ranges */
    double wheel_slip_max;      /* largest |longitudinal slip| of any wheel (above 1: a wheel spinning) */
    int model;             /* the run's ih_model_kind: IH_MODEL_RIDE or IH_MODEL_HANDLING */
    char end_reason[64];   /* "duration", "rollover", "stopped", "0.3 g reached", "solver failure", ... */
    char message[512];     /* a solver failure's diagnosis, "" otherwise */
    int two_wheel_lift_height; /* both wheels of one side at least lift_height_m up at once */
    int two_wheel_lift, rollover;
    /* since soversion 2: the rest of summary.json's figures (ih_metric_info describes each) */
    int dof_fluid, nodes, states; /* fluid degrees of freedom (static groups), network nodes, states */
    int cavitation;               /* an oil node reached the vapour floor */
    long rows;                    /* output rows (trace.csv's, with trace = false too) */
    double pipe_reynolds_max, pipe_inertia_ratio_max, pipe_inertia_force_ratio_max; /* NaN: no pipe */
    double fishhook_sis_delta_sw_0p3g_deg; /* fishhook: the SIS pre-run's 0.3 g handwheel angle (NaN: none) */
    /* ISO 2631-1 at the [comfort] point (NaN without the axes; yaw 0 in a ride run) */
    double seat_x_m, seat_y_m, seat_z_m, seat_weighting_step_s;
    double seat_ax_wd_rms_mps2, seat_ax_crest, seat_ax_mtvv_mps2, seat_ax_vdv_mps1p75;
    double seat_ay_wd_rms_mps2, seat_ay_crest, seat_ay_mtvv_mps2, seat_ay_vdv_mps1p75;
    double seat_az_wk_rms_mps2, seat_az_crest, seat_az_mtvv_mps2, seat_az_vdv_mps1p75;
    double seat_roll_we_rms_radps2, seat_pitch_we_rms_radps2, seat_yaw_we_rms_radps2;
    double seat_av_health_mps2, seat_av_comfort_mps2, seat_crest_max;
    double seat_crest_over_9; /* 1 or 0, NaN without the axes */
} ih_summary;

/* ------------------------------------------------------------------ metrics by name
 * One table (src/run/metrics.c) names every figure of summary.json: it writes summary.json, gives
 * the comparison tables their columns, and ih_result_get reads a summary by the same names. */
typedef struct ih_metric {
    const char *name;        /* summary.json's key, with its unit suffix: "pitch_max_deg" */
    const char *unit;        /* "deg", "m/s^2", ...; "-" a ratio, "1" a count, "" yes/no (1 or 0) */
    const char *label;       /* a short heading: "peak pitch" */
    const char *description; /* one line */
    int better;              /* -1 lower is better, +1 higher, 0 neither (comparison tables' best marks) */
    double floor;            /* differences up to this are noise (in unit); 0: not in the comparison tables */
    int ride_column;         /* position (1, 2, ...) among batch summary.md's columns for a ride scenario; 0: none */
    int handling_column;     /* the same for a handling scenario */
    int handling_only;       /* 1: measured by handling runs only (a ride run's summary.json lacks it) */
    int study;               /* 1: a study's result (batch --critical-speed), not in ih_summary */
} ih_metric;
/* The number of metrics in the table. */
IH_API int ih_metric_count(void);
/* Metric i (0 .. ih_metric_count() - 1), in summary.json's order; a static entry owned by the
 * library (fields may be added at its end); NULL when i is out of range. */
IH_API const ih_metric *ih_metric_info(int i);
/* sizeof(ih_summary) of this library, for bindings that hold a summary as opaque bytes. */
IH_API size_t ih_summary_size(void);
/* The metric name of summary s into *v, in its unit (yes/no as 1 or 0; NaN where summary.json
 * has null or a ride run lacks a handling metric). IH_OK, or IH_ERR_INPUT (*v untouched) for a
 * NULL argument, a summary of another size, a study metric or an unknown name (ih_last_error
 * names it and says where to find the valid ones). */
IH_API ih_status ih_result_get(const ih_summary *s, const char *name, double *v);

/* ------------------------------------------------------------------ models in memory
 * A model is a scenario with its vehicle and suspension, loaded and validated; it can be changed
 * key by key and run any number of times, from any thread (each run has its own state). */
typedef struct ih_model ih_model;

/* Load a scenario file and the vehicle and suspension files it names, with overrides
 * "section.key=value" applied (as --set). *out is the caller's to release with ih_model_free.
 * IH_OK or IH_ERR_INPUT / IH_ERR_IO (ih_last_error; *out NULL). */
IH_API ih_status ih_model_load(const char *scenario_path, const char *const *overrides, int noverride, ih_model **out);
/* The same from INI texts (copied; the caller keeps them); relative paths in them (tyre files, CSV
 * profiles) resolve against base_dir (NULL: the current directory). The scenario text need not
 * name vehicle or suspension. */
IH_API ih_status ih_model_load_strings(const char *scenario_ini, const char *vehicle_ini, const char *suspension_ini,
                                       const char *base_dir, ih_model **out);
/* A model from definitions (filled from ..._default_def() or a loader, then changed in memory;
 * sizes checked): written as INI texts (ih_*_to_ini) and loaded as ih_model_load_strings does, so
 * they pass the same checks (IH_ERR_INPUT: "(scenario text):LINE: [section] key ... (valid: ...)")
 * and ih_model_set works on the model. The scenario's vehicle_path and suspension_path are not
 * used; relative paths in the definitions resolve against the current directory. */
IH_API ih_status ih_model_create(const ih_scenario_def *scenario, const ih_vehicle_def *vehicle,
                                 const ih_suspension_def *suspension, ih_model **out);
/* A definition as an INI text that its loader reads back to the same definition (doubles to 17
 * digits, paths made absolute, keys at their defaults left out): *text malloc'd, release with
 * ih_free. IH_ERR_INPUT when a text field cannot be an INI value (a line break, a control byte,
 * blanks at its ends, " ;") or a count is out of range; IH_ERR_IO out of memory. */
IH_API ih_status ih_scenario_to_ini(const ih_scenario_def *def, char **text);
IH_API ih_status ih_vehicle_to_ini(const ih_vehicle_def *def, char **text);
IH_API ih_status ih_suspension_to_ini(const ih_suspension_def *def, char **text);
/* Change one key of any of the three files, as --set does; on an error (IH_ERR_INPUT) the model is
 * unchanged. Not while another thread uses the same model. */
IH_API ih_status ih_model_set(ih_model *m, const char *assignment);
/* The model's definitions: owned by the model, valid until its next ih_model_set or ih_model_free
 * (their alloc is NULL, so a release of one frees nothing; ih_*_def_copy one to keep or change it). */
IH_API const ih_scenario_def *ih_model_scenario(const ih_model *m);
IH_API const ih_vehicle_def *ih_model_vehicle(const ih_model *m);
IH_API const ih_suspension_def *ih_model_suspension(const ih_model *m);
/* 64-bit fingerprint of everything the model's results depend on (texts, overrides, referenced
 * files, ihsim's version); written to summary.json as inputs_fingerprint. */
IH_API unsigned long long ih_model_fingerprint(const ih_model *m);
/* Release a model (NULL is ignored); no run of it may still be going. */
IH_API void ih_model_free(ih_model *m);

/* An event found by the root functions: bump/rebound stop contact and release, tyre lift-off and
 * touch-down. */
typedef struct ih_event {
    double t_s;
    int corner;         /* the wheel station (ih_station_name) */
    const char *kind;   /* "bump_stop", "rebound_stop", "tyre" */
    const char *what;   /* "contact", "release", "lift_off", "touch_down" */
} ih_event;

/* A temporary output file: called with open = 1 once it exists (before anything is written to
 * it) and open = 0 once it is renamed into place or removed. A program that wants no half-written
 * file left behind when it is killed removes the open ones in its own signal handler (the CLI
 * does); the library installs none. Called on the running thread; path is valid during the call. */
typedef void (*ih_temp_fn)(void *user, const char *path, int open);

/* How to run; fill with ih_run_default_options(). Callbacks may be NULL; a callback returning
 * nonzero ends the run after the current row (end_reason "stopped by the caller"; on_columns:
 * after the trim's row at t = 0). Callbacks run on the calling thread. */
typedef struct ih_run_options {
    size_t size;            /* sizeof(ih_run_options), set by ih_run_default_options(); checked */
    const char *outdir;     /* trace.csv and summary.json there; NULL: no files */
    const char *tags;       /* "key=value;key=value" copied into summary.json "tags" (may be NULL) */
    int verbose;            /* phase timings and CVODE's statistics on stderr */
    int keep_sis_trace;     /* fishhook: keep the SIS pre-run's files in OUTDIR/sis/ */
    void *user;             /* handed to the callbacks */
    int (*on_columns)(void *user, int ncol, const char *const *names); /* once, before the rows */
    int (*on_row)(void *user, int ncol, const double *values);         /* each output row, in column order */
    int (*on_event)(void *user, const ih_event *e);
    char **summary_json;    /* if not NULL: receives the summary as JSON text (summary.json's content,
                               malloc'd: release with ih_free), or NULL if the run did not start */
    int fsync;              /* 1: every output file is fsync'd before its rename (durable against
                               power loss, 0.5-2 ms a file); 0 (default): atomic against crashes only */
    ih_temp_fn on_temp;     /* each temporary output file (may be NULL) */
} ih_run_options;
/* Options at their defaults (no files, no callbacks), size set. */
IH_API ih_run_options ih_run_default_options(void);

/* Trim and integrate the model (read only: many runs of one model at once are fine). IH_OK,
 * IH_ERR_SOLVER (summary and trace up to the failure), IH_ERR_INPUT (also: options->size is not
 * this library's) or IH_ERR_IO; summary (the caller's, may be NULL) is filled whenever the run
 * started. options may be NULL (the defaults). */
IH_API ih_status ih_model_run(const ih_model *m, const ih_run_options *options, ih_summary *summary);

/* The fishhook's SIS pre-run: a handling fishhook without [steer] amplitude_deg first runs a steer
 * ramp (13.5 deg/s at steer.sis_speed) whose 0.3 g handwheel angle sets its amplitude (6.5 x). The
 * process keeps the last 8 results by their exact inputs (texts and referenced files' content,
 * under a mutex); a run whose pre-run is there takes it (the same bytes), unless keep_sis_trace. */
/* 1 if a run of m makes an SIS pre-run the cache can hold, *key (may be NULL) a 64-bit hash of its
 * inputs (equal pre-runs give equal keys: a study groups its runs by it); else 0, *key 0. Thread-safe. */
IH_API int ih_model_sis_key(const ih_model *m, unsigned long long *key);
/* m's SIS pre-run (the cache's, else run and kept): its 0.3 g handwheel angle (deg) into *delta_deg.
 * IH_OK, IH_ERR_INPUT (no pre-run, never 0.3 g), IH_ERR_SOLVER; options (may be NULL): on_temp, fsync. Thread-safe. */
IH_API ih_status ih_model_sis(const ih_model *m, const ih_run_options *options, double *delta_deg);
/* Into the process's cache as m's pre-run (keyed by m's own inputs): delta_deg, which must be
 * ih_model_sis's for a model with m's key (e.g. a study's worker's). IH_OK or IH_ERR_INPUT. Thread-safe. */
IH_API ih_status ih_model_sis_put(const ih_model *m, double delta_deg);

/* ------------------------------------------------------------------ one call, from files
 * Run a scenario: load, trim, integrate, write OUTDIR/trace.csv and OUTDIR/summary.json (no fsync,
 * no temp-file callback: see ih_run). Returns IH_OK, IH_ERR_SOLVER (trace kept up to the failure),
 * IH_ERR_INPUT or IH_ERR_IO; summary may be NULL. */
IH_API ih_status ih_run_scenario(const char *scenario_path, const char *const *overrides, int noverride,
                                 const char *outdir, ih_summary *summary, int verbose);

/* A run with every option; fill with ih_run_default_def(). */
typedef struct ih_run_def {
    size_t size;        /* sizeof(ih_run_def), set by ih_run_default_def(); checked */
    const char *scenario_path;
    const char *const *overrides;
    int noverride;
    const char *outdir;
    const char *tags;   /* "key=value;key=value" copied into summary.json "tags" (may be NULL) */
    int verbose;
    int keep_sis_trace; /* fishhook: keep the SIS pre-run's trace in OUTDIR/sis/ */
    int fsync;          /* as ih_run_options.fsync */
    ih_temp_fn on_temp; /* as ih_run_options.on_temp, called with user */
    void *user;
} ih_run_def;
/* The defaults (outdir "out"), size set. */
IH_API ih_run_def ih_run_default_def(void);
/* ih_model_load then ih_model_run with def's options; the same statuses (IH_ERR_INPUT also when
 * def is NULL or def->size is not this library's); summary may be NULL. */
IH_API ih_status ih_run(const ih_run_def *def, ih_summary *summary);

#endif
