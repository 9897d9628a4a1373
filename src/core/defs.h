/* The engine's definitions of a suspension, a vehicle and a scenario: fixed-size, copied by value,
 * filled by the loaders (io/model_files.c) and read by every part of the engine. The public
 * ih_*_def of ihsim.h (pointers and counts, allocated) are turned into these at the API's edge and
 * back (io/defs_public.c); only there do the two meet.
 * Invariants: naxle axles (2..IH_MAX_AXLE; the loaders give 2 until issue 22's N-axle files),
 * nstrut = 2 naxle wheel stations, station i on axle i / 2, side i % 2 (0 left, 1 right): for two
 * axles fl fr rl rr; counts (naxle, nstrut, npipe, nbump, ntable) within their arrays; paths
 * NUL-terminated. */
#ifndef IH_CORE_DEFS_H
#define IH_CORE_DEFS_H

#include "ihsim/ihsim.h"

#define IH_MAX_PIPES 16  /* pipes per suspension */
#define IH_MAX_BUMPS 16  /* road bump features per scenario */
#define IH_MAX_TABLE 64  /* rows of a steering table */
#define IH_PATH_MAX 1024 /* bytes of a path, with its NUL */
#define IH_NAME_MAX 64   /* bytes of a definition's name, with its NUL */

#define IH_MAX_AXLE 6                    /* axles of a vehicle */
#define IH_MAX_STATION (2 * IH_MAX_AXLE) /* wheel stations (struts) of a vehicle */

/* Wheel stations of a two-axle vehicle, in the order used in every array and output column. */
enum { IH_FL = 0, IH_FR = 1, IH_RL = 2, IH_RR = 3 };
extern const char *const ih_corner_name[4]; /* "fl" "fr" "rl" "rr": the two-axle station names */

typedef struct def_design {
    int present;
    double p0_Pa;              /* static charge pressure */
    double area_ratio;         /* A3 / A1 */
    double f_bounce_Hz;        /* target bounce frequency, suspension rate alone */
    int naxle;                 /* axles of the design (2 to IH_MAX_AXLE; 2N struts) */
    double m_corner_kg[IH_MAX_AXLE]; /* sprung mass per wheel station, per axle, front first */
    double ts_m[IH_MAX_AXLE];  /* strut half spacing per axle */
    double lf_m, lr_m;         /* CG to the first and the last axle */
    double zeta_crack, zeta_open; /* damping force as a share of critical at v_crack and v_open */
    double v_crack_mps, v_open_mps;
    double dead_length_m;      /* oil column lengths that set V10, V20 and (strut B) V30 */
    double gas3_length_m;      /* strut A: annulus gas column, V30 = A3 * gas3_length_m */
    double oil_pipe_d_m, gas_pipe_d_m;
    char bar_match[IH_PATH_MAX]; /* sized suspension whose static roll stiffness the bars match */
    char note[512];            /* reasoning behind the wiring */
} def_design;

typedef struct def_suspension {
    char name[64];
    char path[IH_PATH_MAX];
    def_design design;
    ih_vpi_def vpi;
    int nstrut;               /* struts, one per wheel station (2 per axle) */
    ih_strut_def strut[IH_MAX_STATION];
    ih_pipe_def pipe[IH_MAX_PIPES];
    int npipe;
    double bar_Nm_per_rad[IH_MAX_AXLE]; /* anti-roll bar torsional rate per axle (0: none) */
    ih_fluid_def fluid;
} def_suspension;

typedef struct def_axle {
    double unsprung_kg;       /* unsprung mass per corner */
    double track_m;           /* tyre contact track (dual centres at the rear) */
    double strut_half_m;      /* half spacing of the struts (paper l_s) */
    double roll_centre_m;     /* roll-centre height above ground */
    double tyre_k_N_per_m;    /* vertical tyre rate per corner (duals: the pair) */
    double tyre_c_Ns_per_m;   /* vertical tyre damping per corner */
    double tyre_radius_m;     /* unloaded tyre radius */
    char tyre_file[IH_PATH_MAX]; /* Magic Formula .tir file (handling), resolved against the vehicle file */
    long tyres_per_wheel;     /* 2: duals as one equivalent tyre carrying twice the forces */
    double wheel_inertia_kg_m2; /* spin inertia of the wheel (of the pair for duals) */
    double relax_long_m, relax_lat_m; /* first-order relaxation lengths (0: none) */
    double brake_gain_Nm_per_Pa; /* wheel brake torque per unit brake pressure */
    int tyre_limits;          /* ih_tyre_limits: inputs outside the .tir validity ranges */
    double x_m;               /* position ahead of the sprung CG (3 or more axles; two: lf_m, -lr_m) */
    double steering_ratio;    /* handwheel / road-wheel angle of a steered axle after the first (< 0: against
                                 the first; 0: not steered); the first axle's is def_vehicle.steering_ratio */
    double drive_share;       /* share of the drive force on this axle (all 0: drive_axle alone) */
} def_axle;

typedef struct def_vehicle {
    char name[64];
    char path[IH_PATH_MAX];
    double mass_kg;          /* sprung mass */
    double Ixx_kg_m2, Iyy_kg_m2, Izz_kg_m2;
    double cg_height_m;      /* sprung-mass CG above ground */
    double cg_lateral_m;     /* sprung-mass CG left of the centre line (an off-centre payload; default 0) */
    double lf_m, lr_m;       /* CG to front and rear axle (3 or more axles: axle[0].x_m, -axle[naxle-1].x_m) */
    double pitch_centre_m;   /* pitch-centre height: longitudinal forces reach the body there */
    double steering_ratio;   /* handwheel angle / road-wheel angle */
    double brake_lag_s;      /* first-order lag of the (air) brake torque */
    int drive_axle;          /* 0 front, 1 rear (the last axle); used while every axle's drive_share is 0 */
    int naxle;               /* axles, front to rear */
    def_axle axle[IH_MAX_AXLE]; /* 0 front, 1 rear for two axles */
} def_vehicle;

typedef struct def_road {
    ih_bump_def bump[IH_MAX_BUMPS];
    int nbump;
    char csv_path[IH_PATH_MAX]; /* "" or a CSV profile: distance_m,left_m,right_m */
    double csv_scale;            /* multiplies the CSV heights */
    int random_class;            /* ISO 8608 class 1..8 (A..H) of a generated random profile, 0: none */
    double random_length_m;      /* length of the generated profile (from road distance -10 m) */
    long random_seed;            /* seed of the phases: the same seed, the same road */
    int random_same_tracks;      /* 1: both tracks identical; 0: independent phases */
    double random_taper_m;       /* > 0: the profile is flat before road distance 0 and after its end,
                                    faded in and out by raised cosines of this length */
    int interpolation;           /* between profile samples: IH_INTERP_AUTO (spline for random, linear
                                    for CSV profiles), IH_INTERP_LINEAR or IH_INTERP_SPLINE */
} def_road;

typedef struct def_steer {
    ih_steer_kind kind;
    double start_s;          /* generated manoeuvres start here */
    double rate_dps;         /* SIS ramp rate, fishhook rate, step ramp rate */
    double amplitude_deg;    /* fishhook (0: 6.5 x the SIS angle at 0.3 g, found by an SIS run), step */
    int right_first;         /* fishhook/step: 1 steers right first */
    int dwell_fixed;         /* fishhook: 1 = fixed dwell_s, 0 = until the roll rate falls to roll_rate_dps */
    double dwell_s, roll_rate_dps, hold_s;
    double sis_speed_mps;    /* fishhook auto amplitude: the SIS speed (50 mph) */
    int ntable;
    double table_t[IH_MAX_TABLE], table_deg[IH_MAX_TABLE];
    char csv_path[IH_PATH_MAX];
} def_steer;

typedef struct def_scenario {
    char name[64];
    char path[IH_PATH_MAX];
    char vehicle_path[IH_PATH_MAX];    /* resolved relative to the scenario file */
    char suspension_path[IH_PATH_MAX];
    double duration_s;
    double speed_mps;
    double output_step_s;
    int output_trace;        /* 1: write trace.csv's rows (default); 0: its header only (every metric is kept) */
    def_road road;
    ih_solver_def solver;
    ih_model_kind model;
    double friction;         /* road friction scale on the tyres' peak friction */
    def_steer steer;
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
} def_scenario;

/* The engine's defaults (io/model_files.c): every field at its documented default, two axles, four
 * default struts. */
def_suspension def_suspension_default(void);
def_vehicle def_vehicle_default(void);
def_scenario def_scenario_default(void);

#endif
