/* Vehicle, suspension and scenario files: key tables, defaults and validation.
 * Invariants: a definition returned with IH_OK has passed every check here, so the model code
 * downstream may rely on positive masses, areas and volumes, A3 < A1, valid pipe ports and
 * readable referenced files, whose resolved paths fit whole (one that does not is refused, never
 * cut). Every check failure names FILE:LINE, the key and the valid range. */
#include "io/defs_public.h"
#include "io/model_files.h"
#include "tyre/mf.h"
#include "fluid/n2.h"
#include "vehicle/vehicle.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define INF HUGE_VAL
#define NUM(st, field, lo, hi, fl, unit, doc) \
    { #field, IHINI_DOUBLE, offsetof(st, field), lo, hi, fl, unit, doc, NULL, 0 }
#define NUMK(name, st, field, lo, hi, fl, unit, doc) \
    { name, IHINI_DOUBLE, offsetof(st, field), lo, hi, fl, unit, doc, NULL, 0 }
#define STR(name, st, field, doc) \
    { name, IHINI_STRING, offsetof(st, field), 0, 0, 0, "-", doc, NULL, sizeof(((st *)0)->field) }
#define END { NULL, 0, 0, 0, 0, 0, NULL, NULL, NULL, 0 }
#define POS (IHINI_LO_OPEN)
#define REQ (IHINI_REQUIRED)

const char *const ih_corner_name[4] = { "fl", "fr", "rl", "rr" };


/* ---------------------------------------------------------------- defaults */

ih_strut_def ih_strut_default_def(void) {
    ih_strut_def s;
    memset(&s, 0, sizeof s);
    s.type = IH_STRUT_B;
    s.bump_m = 0.12;
    s.rebound_m = 0.12;
    s.stop_k_N_per_m = 5.0e6;
    s.stop_ramp_m = 0.01;
    s.friction_static_ratio = 1.0;
    s.friction_stribeck_mps = 0.01;
    s.friction_smoothing_mps = 1.0e-3;
    s.gas4_tau_s = s.gas3_tau_s = 3.0;
    return s;
}

def_suspension def_suspension_default(void) {
    def_suspension d;
    memset(&d, 0, sizeof d);
    d.nstrut = 4;
    for (int i = 0; i < IH_MAX_STATION; i++) d.strut[i] = ih_strut_default_def(); /* whichever the file names */
    d.fluid.rho_kg_per_m3 = 870.0;
    d.fluid.mu_Pa_s = 0.03;
    d.fluid.beta_Pa = 1.0e9;
    d.fluid.Cd = 0.7;
    d.fluid.gas_n = 1.4;
    d.fluid.laminar_delta = 0.2;
    d.fluid.p_cav_Pa = -9.5e4;
    d.fluid.gas_T_K = 293.15;
    d.design.zeta_crack = 0.5;
    d.design.zeta_open = 0.15;
    d.design.v_crack_mps = 0.08;
    d.design.v_open_mps = 1.5;
    d.design.dead_length_m = 0.25;
    d.design.gas3_length_m = 0.15;
    d.design.oil_pipe_d_m = 0.025;
    d.design.gas_pipe_d_m = 0.006;
    return d;
}

def_vehicle def_vehicle_default(void) {
    def_vehicle v;
    memset(&v, 0, sizeof v);
    v.naxle = 2;
    for (int a = 0; a < IH_MAX_AXLE; a++) { /* x_m 0: given only in the numbered form ([axle.1] .. [axle.N]) */
        v.axle[a].tyre_radius_m = 0.53;
        v.axle[a].tyres_per_wheel = 1;
        v.axle[a].wheel_inertia_kg_m2 = 12.0;
    }
    v.steering_ratio = 20.0;
    v.brake_lag_s = 0.3;
    v.drive_axle = 1;
    return v;
}

def_scenario def_scenario_default(void) {
    def_scenario s;
    memset(&s, 0, sizeof s);
    s.duration_s = 5.0;
    s.output_step_s = 1.0e-3;
    s.output_trace = 1;
    s.road.csv_scale = 1.0;
    s.road.random_length_m = 1000.0;
    s.road.random_seed = 1;
    /* defaults that agree with a 100x tighter run within 1 % on the peak metrics (make test) */
    s.solver.rtol = 3.0e-4;
    s.solver.atol_pos_m = 3.0e-7;
    s.solver.atol_ang_rad = 1.0e-6;
    s.solver.atol_rate_radps = 1.0e-5;
    /* the bounce mode's velocity at the positions' tolerance: omega_bounce x atol_pos (1.3-1.7 Hz,
     * 8-10 rad/s, on the shipped suspensions; docs/MODEL.md, Trim and integration) */
    s.solver.atol_vel_mps = 3.0e-6;
    s.solver.atol_p_Pa = 30.0;
    s.solver.atol_q_m3ps = 1.0e-8;
    s.solver.max_step_s = 0.05;
    s.solver.max_steps = 10000000;
    s.solver.max_wall_s = 3600.0;
    s.solver.nonlin_conv_coef = 0.03;
    s.solver.newton = IH_NEWTON_BROYDEN;
    s.solver.max_newton_iters = 7;
    s.friction = 1.0;
    s.steer.start_s = 1.0;
    s.steer.dwell_s = 0.25;
    s.steer.roll_rate_dps = 1.5;
    s.steer.hold_s = 3.0;
    s.steer.sis_speed_mps = 50.0 * 0.44704;
    s.brake.start_s = 1.0;
    s.brake.front_share = -1.0;
    s.speed.kp_per_s = 2.0;
    s.speed.ki_per_s2 = 0.5;
    s.rollover_deg = 20.0;
    s.stopped_mps = 0.3;
    s.lift_height_m = 0.0508;
    /* driver's seat of the shipped truck_2axle (a cab-over, left-hand drive): 0.27 m behind the
     * front axle (lf 3.265 m), 0.5 m left of the centre line, 0.6 m above the CG (H-point 2.2 m
     * above the ground, CG 1.6 m); an estimate, on the chassis (cab and seat suspensions not modelled) */
    s.seat_x_m = 3.0;
    s.seat_y_m = 0.5;
    s.seat_z_m = 0.6;
    s.oil_temperature_C = NAN;
    return s;
}

/* ---------------------------------------------------------------- vehicle */

static void *bind_vehicle(ihini_ctx *ctx, void *def, const char *name) { return def; }
static void *bind_axle(ihini_ctx *ctx, void *def, const char *name) {
    def_vehicle *v = def;
    if (!strcmp(name, "axle.front")) return &v->axle[0];
    if (!strcmp(name, "axle.rear")) return &v->axle[1];
    for (int a = 0; a < IH_MAX_AXLE; a++) {
        char sec[32];
        snprintf(sec, sizeof sec, "axle.%d", a + 1);
        if (!strcmp(name, sec)) return &v->axle[a];
    }
    ihini_fail(ctx, ctx->line, "unknown section [%s] (valid: [axle.front], [axle.rear] for two axles, or [axle.1] .. "
               "[axle.%d] numbered from the front)", name, IH_MAX_AXLE);
    return NULL;
}

static const char *const axle_names[] = { "front", "rear", NULL };
static const char *const tyre_limit_names[] = { "clamp", "extrapolate", NULL };
static const ihini_key vehicle_keys[] = {
    STR("name", def_vehicle, name, "vehicle name shown in outputs"),
    NUMK("steering_ratio", def_vehicle, steering_ratio, 1, 100, 0, "-", "handwheel angle / road-wheel angle of the first axle (default 20; further steered axles: [axle.N] steering_ratio)"),
    NUMK("brake_lag_s", def_vehicle, brake_lag_s, 0, 5, POS, "s", "first-order lag of the air brakes (default 0.3)"),
    { "drive_axle", IHINI_ENUM, offsetof(def_vehicle, drive_axle), 0, 0, 0, "-", "driven axle for speed control (default rear; numbered axles: front is [axle.1], rear the last); not with [axle.N] drive_share", axle_names, 0 },
    END };
static const ihini_key body_keys[] = {
    NUMK("mass_kg", def_vehicle, mass_kg, 0, 1e6, POS | REQ, "kg", "sprung mass"),
    NUM(def_vehicle, Ixx_kg_m2, 0, 1e8, POS | REQ, "kg m^2", "roll inertia of the sprung mass about its CG"),
    NUM(def_vehicle, Iyy_kg_m2, 0, 1e8, POS | REQ, "kg m^2", "pitch inertia of the sprung mass about its CG"),
    NUM(def_vehicle, Izz_kg_m2, 0, 1e8, POS | REQ, "kg m^2", "yaw inertia of the sprung mass about its CG"),
    NUM(def_vehicle, cg_height_m, 0, 10, POS | REQ, "m", "sprung-mass CG height above ground"),
    NUM(def_vehicle, cg_lateral_m, -1, 1, 0, "m", "sprung-mass CG left of the centre line: an off-centre payload (default 0)"),
    NUM(def_vehicle, lf_m, 0, 20, POS, "m", "CG to front axle, longitudinal (required with [axle.front] and [axle.rear]; numbered axles are placed by their x_m instead)"),
    NUM(def_vehicle, lr_m, 0, 20, POS, "m", "CG to rear axle, longitudinal (required with [axle.front] and [axle.rear]; numbered axles are placed by their x_m instead)"),
    NUMK("pitch_centre_height_m", def_vehicle, pitch_centre_m, 0, 5, 0, "m", "pitch-centre height: longitudinal tyre forces reach the body there (default 0)"),
    END };
static const ihini_key axle_keys[] = {
    NUMK("unsprung_mass_kg", def_axle, unsprung_kg, 0, 1e5, POS | REQ, "kg", "unsprung mass per corner"),
    NUMK("track_m", def_axle, track_m, 0, 5, POS | REQ, "m", "tyre contact track (centre of duals)"),
    NUMK("strut_half_spacing_m", def_axle, strut_half_m, 0, 2.5, POS | REQ, "m", "half lateral spacing of the struts (paper l_s)"),
    NUMK("roll_centre_height_m", def_axle, roll_centre_m, 0, 5, REQ, "m", "roll-centre height above ground"),
    NUMK("tyre_k_N_per_m", def_axle, tyre_k_N_per_m, 0, 1e9, POS | REQ, "N/m", "vertical tyre rate per corner (duals: the pair)"),
    NUMK("tyre_c_Ns_per_m", def_axle, tyre_c_Ns_per_m, 0, 1e7, 0, "N s/m", "vertical tyre damping per corner (default 0)"),
    NUMK("tyre_radius_m", def_axle, tyre_radius_m, 0, 3, POS, "m", "unloaded tyre radius (default 0.53; a tyre_file's UNLOADED_RADIUS wins)"),
    STR("tyre_file", def_axle, tyre_file, "Magic Formula .tir file for handling runs, relative to this file"),
    { "tyres_per_wheel", IHINI_LONG, offsetof(def_axle, tyres_per_wheel), 1, 2, 0, "-", "2 for duals: one equivalent tyre with twice the forces (default 1)", NULL, 0 },
    NUMK("wheel_inertia_kg_m2", def_axle, wheel_inertia_kg_m2, 0, 1e3, POS, "kg m^2", "spin inertia of the wheel or dual pair (default 12)"),
    NUMK("relax_long_m", def_axle, relax_long_m, 0, 10, 0, "m", "longitudinal relaxation length (0: none, default)"),
    NUMK("relax_lat_m", def_axle, relax_lat_m, 0, 10, 0, "m", "lateral relaxation length (0: none, default)"),
    NUMK("brake_gain_Nm_per_Pa", def_axle, brake_gain_Nm_per_Pa, 0, 1, 0, "N m/Pa", "wheel brake torque per unit brake pressure (pressure demand)"),
    NUMK("x_m", def_axle, x_m, -20, 20, 0, "m", "axle position ahead of the sprung CG (behind it negative): required in [axle.1] .. [axle.N], decreasing front to rear; not in [axle.front], [axle.rear] (placed by lf_m, lr_m)"),
    NUMK("steering_ratio", def_axle, steering_ratio, -100, 100, 0, "-", "handwheel angle / this axle's road-wheel angle, for a steered axle after the first (whose ratio is [vehicle] steering_ratio): a second front axle (e.g. 26), a rear steer (negative: against the first axle); at least 1 in size, or 0: not steered (default)"),
    NUMK("drive_share", def_axle, drive_share, 0, 1, 0, "-", "share of the speed control's drive force on this axle, on its two wheels equally (inter-axle and axle differentials; a 6x4's bogie: 0.5 each); given on any axle, the shares sum to 1 and [vehicle] drive_axle is left out (default: [vehicle] drive_axle takes it all)"),
    { "tyre_limits", IHINI_ENUM, offsetof(def_axle, tyre_limits), 0, 0, 0, "-", "slips and loads outside the tyre file's KPUMIN/KPUMAX, ALPMIN/ALPMAX, FZMAX: clamp (evaluate at the limit, as MF tools do; default) or extrapolate; either way summary.json reports tyre_out_of_range_s", tyre_limit_names, 0 },
    END };
static const ihini_section vehicle_sections[] = {
    { "vehicle", vehicle_keys, bind_vehicle, "identification" },
    { "body", body_keys, bind_vehicle, "sprung mass: mass, inertias, CG position" },
    { "axle.", axle_keys, bind_axle, "per axle ([axle.front] and [axle.rear] for two axles, or [axle.1] .. [axle.N] numbered from the front, N 2 to 6, each with its x_m): unsprung mass, geometry, vertical tyre" },
    { NULL, NULL, NULL, NULL } };
const ihini_schema ih_vehicle_schema = { "vehicle", vehicle_sections, NULL };

/* ---------------------------------------------------------------- suspension */


static void *bind_susp(ihini_ctx *ctx, void *def, const char *name) { return def; }
static void *bind_fluid(ihini_ctx *ctx, void *def, const char *name) { return &((susp_stage *)def)->def.fluid; }
/* Station index of a name: "fl" "fr" "rl" "rr" (two axles), or "Kl", "Kr" (axle K of 1 to 6 from
 * the front, left or right); -1 for neither. *numbered: which form. */
static int corner_index(const char *s, int *numbered) {
    *numbered = 0;
    for (int i = 0; i < 4; i++) /* the two-axle station names */
        if (!strcmp(s, ih_corner_name[i])) return i;
    *numbered = 1;
    if (s[0] >= '1' && s[0] <= '0' + IH_MAX_AXLE && (s[1] == 'l' || s[1] == 'r') && s[2] == '\0')
        return 2 * (s[0] - '1') + (s[1] == 'r');
    return -1;
}
/* Station c's name as the file's form has it: fl .. rr, or 1l .. Nr. */
static const char *station_label(const susp_stage *st, int c) {
    return st->numbered ? ih_station_name(IH_MAX_AXLE, c) : ih_corner_name[c];
}
static int station_of(susp_stage *st, const char *s) {
    int numbered, c = corner_index(s, &numbered);
    if (c < 0) return c;
    if (numbered) st->numbered = 1, st->nstation = c + 1 > st->nstation ? c + 1 : st->nstation;
    else st->named = 1;
    return c;
}
static void *bind_strut(ihini_ctx *ctx, void *def, const char *name) {
    int c = station_of(def, name + strlen("strut."));
    if (c < 0) {
        ihini_fail(ctx, ctx->line, "unknown section [%s] (valid: [strut.fl] [strut.fr] [strut.rl] [strut.rr] for two "
                   "axles, or [strut.1l] [strut.1r] [strut.2l] .. [strut.%dr]: axle from the front, left or right)", name, IH_MAX_AXLE);
        return NULL;
    }
    return &((susp_stage *)def)->def.strut[c];
}
static void *bind_pipe(ihini_ctx *ctx, void *def, const char *name) {
    susp_stage *st = def;
    def_suspension *d = &st->def;
    for (int i = 0; i < d->npipe; i++)
        if (!strcmp(st->pipe_name[i], name)) return &st->pipe[i];
    if (d->npipe == IH_MAX_PIPES) {
        ihini_fail(ctx, ctx->line, "[%s]: too many pipes (at most %d)", name, IH_MAX_PIPES);
        return NULL;
    }
    int i = d->npipe++;
    snprintf(st->pipe_name[i], sizeof st->pipe_name[i], "%s", name);
    st->pipe[i].diameter_m = NAN; /* required: checked after the parse */
    st->pipe[i].length_m = NAN;
    d->pipe[i].line = ctx->line;
    return &st->pipe[i];
}
static void *bind_bar(ihini_ctx *ctx, void *def, const char *name) {
    susp_stage *st = def;
    int a = -1;
    if (!strcmp(name, "bar.front")) a = 0;
    else if (!strcmp(name, "bar.rear")) { st->bar_rear = 1; a = 1; }
    else if (name[4] >= '1' && name[4] <= '0' + IH_MAX_AXLE && name[5] == '\0') a = name[4] - '1';
    if (a < 0) {
        ihini_fail(ctx, ctx->line, "unknown section [%s] (valid: [bar.front], [bar.rear] for two axles, or [bar.1] .. [bar.%d] "
                   "by axle from the front)", name, IH_MAX_AXLE);
        return NULL;
    }
    /* [bar.front] is [bar.1] and [bar.rear] [bar.2]: one axle's bar under two names would be set by the last one read */
    if (st->bar_section[a][0] && strcmp(st->bar_section[a], name)) {
        ihini_fail(ctx, ctx->line, "[%s] and [%s] are both the bar of axle %d (valid: one of them)", name, st->bar_section[a], a + 1);
        return NULL;
    }
    snprintf(st->bar_section[a], sizeof st->bar_section[a], "%s", name);
    return &st->def.bar_Nm_per_rad[a];
}

static void *bind_design(ihini_ctx *ctx, void *def, const char *name) {
    susp_stage *st = def;
    st->design.d.present = 1;
    return &st->design;
}
static void *bind_vpi(ihini_ctx *ctx, void *def, const char *name) {
    susp_stage *st = def;
    st->def.vpi.present = 1;
    return &st->def.vpi;
}
/* The per-axle targets of a design of three or more axles: sprung_mass_N_kg, strut_half_spacing_N_m
 * (axle N from the front; required for every axle of the struts, instead of the front/rear keys). */
#define AXLE_KEYS(n) \
    NUMK("sprung_mass_" #n "_kg", design_stage, m_num_kg[n - 1], 0, 1e5, POS, "kg", "sprung mass per wheel station of axle " #n " (3 or more axles: required for each axle)"), \
    NUMK("strut_half_spacing_" #n "_m", design_stage, ts_num_m[n - 1], 0, 2.5, POS, "m", "strut half spacing of axle " #n " (3 or more axles: required for each axle)")
static const ihini_key design_keys[] = {
    NUM(def_design, p0_Pa, 0, 1e8, POS | REQ, "Pa", "static charge pressure"),
    NUM(def_design, area_ratio, 0, 1, POS | IHINI_HI_OPEN | REQ, "-", "annulus to bore area A3/A1"),
    NUM(def_design, f_bounce_Hz, 0, 10, POS | REQ, "Hz", "target bounce frequency (suspension rate alone)"),
    NUMK("sprung_mass_front_kg", def_design, m_corner_kg[0], 0, 1e5, POS, "kg", "sprung mass per front corner (two axles: required; more: sprung_mass_1_kg ..)"),
    NUMK("sprung_mass_rear_kg", def_design, m_corner_kg[1], 0, 1e5, POS, "kg", "sprung mass per rear corner (two axles: required)"),
    NUMK("strut_half_spacing_front_m", def_design, ts_m[0], 0, 2.5, POS, "m", "front strut half spacing (two axles: required; more: strut_half_spacing_1_m ..)"),
    NUMK("strut_half_spacing_rear_m", def_design, ts_m[1], 0, 2.5, POS, "m", "rear strut half spacing (two axles: required)"),
    AXLE_KEYS(1), AXLE_KEYS(2), AXLE_KEYS(3), AXLE_KEYS(4), AXLE_KEYS(5), AXLE_KEYS(6),
    NUM(def_design, lf_m, 0, 20, POS | REQ, "m", "CG to front (first) axle"),
    NUM(def_design, lr_m, 0, 20, POS | REQ, "m", "CG to rear (last) axle"),
    NUM(def_design, zeta_crack, 0, 5, POS, "-", "bounce damping force at v_crack as a share of critical (default 0.5)"),
    NUM(def_design, zeta_open, 0, 5, POS, "-", "bounce damping force at v_open as a share of critical (default 0.15)"),
    NUM(def_design, v_crack_mps, 0, 10, POS, "m/s", "strut speed where the valves crack (default 0.08)"),
    NUM(def_design, v_open_mps, 0, 20, POS, "m/s", "strut speed where the valves are fully open (default 1.5)"),
    NUM(def_design, dead_length_m, 0, 2, POS, "m", "oil column length giving V10, V20, V30 (default 0.25)"),
    NUM(def_design, gas3_length_m, 0, 2, POS, "m", "strut A annulus gas column: V30 = A3 x this (default 0.15, longer than the rebound stop's 0.12 m + ramp so the gas never vanishes)"),
    NUMK("oil_pipe_diameter_m", def_design, oil_pipe_d_m, 0, 0.5, POS, "m", "diameter of oil pipes (default 0.025)"),
    NUMK("gas_pipe_diameter_m", def_design, gas_pipe_d_m, 0, 0.5, POS, "m", "diameter of gas pipes (default 0.006; their volume adds to the gas)"),
    STR("bar_match", def_design, bar_match, "sized suspension file whose static roll stiffness the bars match"),
    STR("note", def_design, note, "the reasoning behind the wiring"),
    END };
static const ihini_key vpi_keys[] = {
    NUM(ih_vpi_def, bounce, 1, 5, REQ, "-", "qualitative bounce stiffness scale (paper Table 1)"),
    NUM(ih_vpi_def, roll, 1, 5, REQ, "-", "qualitative roll stiffness scale"),
    NUM(ih_vpi_def, pitch, 1, 5, REQ, "-", "qualitative pitch stiffness scale"),
    NUM(ih_vpi_def, warp, 1, 5, REQ, "-", "qualitative warp stiffness scale"),
    END };

static const char *const strut_types[] = { "B", "A", NULL };
static const char *const gas_models[] = { "polytropic", "thermal", NULL };
static const char *const gas_eos[] = { "ideal", "nitrogen", NULL };
static const ihini_key susp_keys[] = {
    STR("name", susp_stage, def.name, "configuration name (U1, C1, ...)"),
    END };
static const ihini_key fluid_keys[] = {
    NUM(ih_fluid_def, rho_kg_per_m3, 100, 3000, 0, "kg/m^3", "oil density (default 870)"),
    NUM(ih_fluid_def, mu_Pa_s, 0, 10, POS, "Pa s", "oil dynamic viscosity (default 0.03)"),
    NUM(ih_fluid_def, beta_Pa, 1e8, 3e9, 0, "Pa", "effective bulk modulus of oil and hose (default 1e9; mineral oil alone is 1.5-2 GPa, with hoses 0.5-1.5 GPa: stiffer oil makes the oil chambers' time constants nanoseconds and the integration needlessly hard)"),
    NUM(ih_fluid_def, Cd, 0, 1, POS, "-", "orifice discharge coefficient (default 0.7)"),
    NUM(ih_fluid_def, gas_n, 1, 1.67, 0, "-", "polytropic index of the gas (default 1.4)"),
    NUM(ih_fluid_def, laminar_delta, 0.01, 1, 0, "-", "laminar orifice coefficient delta: Cd = delta sqrt(Re) at low Reynolds numbers; the laminar-turbulent transition is at Re = (Cd/delta)^2 (default 0.2: sharp-edged orifice, Merritt 1967 sec. 3.3)"),
    NUM(ih_fluid_def, p_cav_Pa, -IH_PATM_PA, 0, IHINI_LO_OPEN, "Pa", "gauge cavitation floor of oil nodes (default -9.5e4)"),
    NUM(ih_fluid_def, gas_T_K, 200, 400, 0, "K", "wall and charge temperature of the gas spaces with gas*_model = thermal, charge temperature of those with gas*_eos = nitrogen (default 293.15). With the ideal gas it has no physical effect: p_abs = P_d (T* / T_w) (Vg0 / Vg)^gamma and the T* equation depend on T* / T_w only and T* starts at T_w, so only the T_<node>_K columns scale with it; the nitrogen law takes Z at it"),
    STR("oil_name", ih_fluid_def, oil_name, "name of the oil whose Walther fit oil_nu40_cSt, oil_nu100_cSt give (a label)"),
    NUM(ih_fluid_def, oil_nu40_cSt, 0, 10000, 0, "mm^2/s", "oil kinematic viscosity at 40 deg C (data sheet), with oil_nu100_cSt: the Walther (ASTM D341) fit used at a scenario's oil_temperature_C (default 0: none)"),
    NUM(ih_fluid_def, oil_nu100_cSt, 0, 1000, 0, "mm^2/s", "oil kinematic viscosity at 100 deg C (data sheet), at least 2 and below oil_nu40_cSt"),
    END };
#define VALVE_KEYS(pre, f)                                                                                  \
    NUMK(pre "_bleed_m2", ih_strut_def, f.bleed_m2, 0, 1, 0, "m^2", "bleed orifice area, always open"),      \
    NUMK(pre "_comp_m2", ih_strut_def, f.comp_m2, 0, 1, 0, "m^2", "extra valve area fully open in compression"), \
    NUMK(pre "_reb_m2", ih_strut_def, f.reb_m2, 0, 1, 0, "m^2", "extra valve area fully open in rebound"),   \
    NUMK(pre "_crack_comp_Pa", ih_strut_def, f.crack_comp_Pa, 0, 1e9, 0, "Pa", "compression cracking pressure difference P_csl"), \
    NUMK(pre "_open_comp_Pa", ih_strut_def, f.open_comp_Pa, 0, 1e9, 0, "Pa", "compression full-open pressure difference P_csh"), \
    NUMK(pre "_crack_reb_Pa", ih_strut_def, f.crack_reb_Pa, 0, 1e9, 0, "Pa", "rebound cracking pressure difference P_esl"), \
    NUMK(pre "_open_reb_Pa", ih_strut_def, f.open_reb_Pa, 0, 1e9, 0, "Pa", "rebound full-open pressure difference P_esh")
static const ihini_key strut_keys[] = {
    { "type", IHINI_ENUM, offsetof(ih_strut_def, type), 0, 0, REQ, "-", "strut type: B single gas chamber, A twin gas chamber", strut_types, 0 },
    NUM(ih_strut_def, A1_m2, 0, 1, POS | REQ, "m^2", "bore (chamber 1) piston area"),
    NUM(ih_strut_def, A3_m2, 0, 1, POS | REQ, "m^2", "annulus (chamber 3) area, less than A1"),
    NUM(ih_strut_def, V10_m3, 0, 1, POS | REQ, "m^3", "chamber 1 oil volume at design height"),
    NUM(ih_strut_def, V20_m3, 0, 1, POS | REQ, "m^3", "chamber 2 (hollow rod) oil volume at design height"),
    NUM(ih_strut_def, V30_m3, 0, 1, POS | REQ, "m^3", "chamber 3 volume at design height (oil in B, gas in A)"),
    NUM(ih_strut_def, V40_m3, 0, 1, POS | REQ, "m^3", "gas 4 volume at design height"),
    NUM(ih_strut_def, p0_Pa, 0, 1e8, POS | REQ, "Pa", "static gauge pressure of chambers 1, 2, 4 (and 3 in B) at design height"),
    NUM(ih_strut_def, p3_Pa, 0, 1e8, POS, "Pa", "static gauge pressure of chamber 3: the annulus gas (type A, required there); for type B, chamber 3's when port 3 is piped into another circuit (default p0_Pa)"),
    VALVE_KEYS("a12", a12),
    VALVE_KEYS("a13", a13), /* none given: an open passage (one oil space, Eq. 19) */
    NUMK("bump_stop_m", ih_strut_def, bump_m, 0, 1, POS, "m", "compression where the bump stop touches (default 0.12)"),
    NUMK("rebound_stop_m", ih_strut_def, rebound_m, 0, 1, POS, "m", "extension where the rebound stop touches (default 0.12)"),
    NUM(ih_strut_def, stop_k_N_per_m, 0, 1e10, POS, "N/m", "stop stiffness when engaged (default 5e6)"),
    NUM(ih_strut_def, stop_ramp_m, 0, 0.1, POS, "m", "length of the smooth stop engagement (default 0.01)"),
    NUM(ih_strut_def, friction_coulomb_N, 0, 1e5, 0, "N", "seal friction: Coulomb force at zero pressure (default 0: no friction)"),
    NUM(ih_strut_def, friction_pressure_m2, 0, 1e-2, 0, "m^2", "seal friction: Coulomb force per Pa of absolute bore pressure (pressure-energised seals; default 0)"),
    NUM(ih_strut_def, friction_static_ratio, 1, 5, 0, "-", "seal friction: breakaway / Coulomb force, the Stribeck peak; other than 1 it needs friction_coulomb_N or friction_pressure_m2 > 0 (default 1: none)"),
    NUM(ih_strut_def, friction_stribeck_mps, 0, 1, POS, "m/s", "seal friction: Stribeck velocity (default 0.01)"),
    NUM(ih_strut_def, friction_viscous_Ns_per_m, 0, 1e5, 0, "N s/m", "seal friction: viscous coefficient c_v, F = c_v v (applies alone too: friction is on when any of friction_coulomb_N, friction_pressure_m2, friction_viscous_Ns_per_m is > 0; default 0)"),
    NUM(ih_strut_def, friction_smoothing_mps, 1e-7, 1e-2, 0, "m/s", "seal friction: regularisation velocity v_e of tanh(v / v_e), at most friction_stribeck_mps / 10; below it the seal acts as the damper r F_C / v_e + c_v (presliding; default 1e-3)"),
    { "gas4_model", IHINI_ENUM, offsetof(ih_strut_def, gas4_model), 0, 0, 0, "-", "gas 4: polytropic (gas_n, the paper's) or thermal (gas temperature a state, wall heat transfer with gas4_tau_s)", gas_models, 0 },
    NUM(ih_strut_def, gas4_tau_s, 0.01, 1e4, 0, "s", "gas 4 thermal time constant m c_v / (h A) (default 3)"),
    { "gas3_model", IHINI_ENUM, offsetof(ih_strut_def, gas3_model), 0, 0, 0, "-", "type A annulus gas: polytropic or thermal (as gas4_model)", gas_models, 0 },
    { "gas4_eos", IHINI_ENUM, offsetof(ih_strut_def, gas4_eos), 0, 0, 0, "-", "gas 4 equation of state: ideal (p V = N R T, the paper's) or nitrogen (real nitrogen p = rho R T Z(rho, T), fitted to the NIST reference equation on 200-450 K, 0-30 MPa; docs/MODEL.md, Real nitrogen)", gas_eos, 0 },
    { "gas3_eos", IHINI_ENUM, offsetof(ih_strut_def, gas3_eos), 0, 0, 0, "-", "type A annulus gas: ideal or nitrogen (as gas4_eos)", gas_eos, 0 },
    NUM(ih_strut_def, gas3_tau_s, 0.01, 1e4, 0, "s", "type A annulus gas thermal time constant (default 3)"),
    END };
static const ihini_key pipe_keys[] = {
    STR("from", pipe_stage, from, "port at one end: corner.port, e.g. fl.1 (ports 1, 3, 4)"),
    STR("to", pipe_stage, to, "port at the other end, e.g. rr.3"),
    NUM(pipe_stage, length_m, 0, 100, POS | REQ, "m", "pipe length"),
    NUM(pipe_stage, diameter_m, 0, 0.5, POS | REQ, "m", "pipe inner diameter"),
    { "inertance", IHINI_BOOL, offsetof(pipe_stage, inertance), 0, 0, 0, "-", "oil pipes: model the fluid inertance rho L / A (flow becomes a state); turn it on when a run warns of pipe_inertia_force_ratio_max above 0.5", NULL, 0 },
    END };
static const ihini_key bar_keys[] = {
    { "k_Nm_per_rad", IHINI_DOUBLE, 0, 0, 1e9, REQ, "N m/rad", "torsional rate of the anti-roll bar on the axle roll angle", NULL, 0 },
    END };
static const ihini_section susp_sections[] = {
    { "suspension", susp_keys, bind_susp, "identification" },
    { "fluid", fluid_keys, bind_fluid, "oil and gas properties, orifice model" },
    { "strut.", strut_keys, bind_strut, "one per wheel station: [strut.fl] [strut.fr] [strut.rl] [strut.rr] for two axles, or [strut.1l] [strut.1r] [strut.2l] .. [strut.Nr] (axle from the front, left or right; N 2 to 6, the vehicle's axle count; fl fr rl rr are 1l 1r 2l 2r)" },
    { "pipe.", pipe_keys, bind_pipe, "any number of pipes ([pipe.NAME]) joining two ports" },
    { "bar.", bar_keys, bind_bar, "optional anti-roll bars: [bar.front], [bar.rear] (two axles), or [bar.1] .. [bar.N] by axle (one name per axle: [bar.front] is [bar.1], [bar.rear] [bar.2])" },
    { "design", design_keys, bind_design, "the design the file was sized for (written by `ihsim size`)" },
    { "vpi", vpi_keys, bind_vpi, "the paper's Table 1 qualitative stiffness scales (two-axle suspensions only)" },
    { NULL, NULL, NULL, NULL } };
static const ihini_removed susp_removed[] = {
    { "fluid", "dp_lam_Pa", "the orifices' laminar-turbulent transition now follows from viscosity, density, Cd and "
                            "the orifice area (see laminar_delta, docs/MODEL.md 3); delete the line" },
    { NULL, NULL, NULL } };
const ihini_schema ih_suspension_schema = { "suspension", susp_sections, susp_removed };

/* ---------------------------------------------------------------- scenario */


static void *bind_scen(ihini_ctx *ctx, void *def, const char *name) { return def; }
static void *bind_road(ihini_ctx *ctx, void *def, const char *name) { return def; }
static void *bind_solver(ihini_ctx *ctx, void *def, const char *name) { return &((scen_stage *)def)->def.solver; }
static void *bind_bump(ihini_ctx *ctx, void *def, const char *name) {
    scen_stage *st = def;
    def_road *r = &st->def.road;
    for (int i = 0; i < r->nbump; i++)
        if (!strcmp(st->bump_name[i], name)) return &r->bump[i];
    if (r->nbump == IH_MAX_BUMPS) {
        ihini_fail(ctx, ctx->line, "[%s]: too many bumps (at most %d)", name, IH_MAX_BUMPS);
        return NULL;
    }
    int i = r->nbump++;
    snprintf(st->bump_name[i], sizeof st->bump_name[i], "%s", name);
    r->bump[i].track = 2; /* index into bump_tracks[]: both; turned into a bit mask after the parse */
    r->bump[i].length_m = NAN;
    r->bump[i].height_m = NAN;
    r->bump[i].start_m = NAN;
    return &r->bump[i];
}

static const char *const model_kinds[] = { "ride", "handling", NULL };
static const char *const interp_kinds[] = { "auto", "linear", "spline", NULL };
static const char *const jacobian_kinds[] = { "analytic", "difference", NULL };
static const char *const linsol_kinds[] = { "klu", "dense", NULL };
static const char *const newton_kinds[] = { "broyden", "chord", NULL };
static const char *const iso8608_classes[] = { "none", "A", "B", "C", "D", "E", "F", "G", "H", NULL };
static const char *const track_modes[] = { "independent", "same", NULL };
static const char *const bump_shapes[] = { "half_sine", "haversine", "ramp_step", "trapezoid", NULL };
static const char *const bump_tracks[] = { "left", "right", "both", NULL };
static const ihini_key scen_keys[] = {
    STR("name", scen_stage, def.name, "scenario name"),
    STR("vehicle", scen_stage, vehicle, "vehicle file, relative to this file"),
    STR("suspension", scen_stage, suspension, "suspension file, relative to this file"),
    NUMK("duration_s", scen_stage, def.duration_s, 0, 3600, POS, "s", "simulated time (default 5)"),
    NUM(scen_stage, speed_mps, 0, 100, 0, "m/s", "constant forward speed (or speed_kmh)"),
    NUM(scen_stage, speed_kmh, 0, 360, 0, "km/h", "constant forward speed (or speed_mps)"),
    { "model", IHINI_ENUM, offsetof(scen_stage, def.model), 0, 0, 0, "-", "ride (7 DOF, constant speed) or handling (14 DOF with tyres)", model_kinds, 0 },
    NUMK("oil_temperature_C", scen_stage, def.oil_temperature_C, -40, 150, 0, "deg C", "oil temperature: the suspension's oil viscosity from its Walther fit (oil_nu40_cSt, oil_nu100_cSt) at it replaces mu_Pa_s (default: none)"),
    END };
static const char *const steer_kinds[] = { "none", "table", "csv", "sis", "fishhook", "step", NULL };
static const char *const brake_kinds[] = { "none", "decel", "pressure", NULL };
static const char *const speed_kinds[] = { "hold", "coast", NULL };
static const char *const directions[] = { "left", "right", NULL };
static const char *const dwell_kinds[] = { "roll_rate", "fixed", NULL };
static const ihini_key steer_keys[] = {
    { "input", IHINI_ENUM, offsetof(scen_stage, def.steer.kind), 0, 0, 0, "-", "handwheel input", steer_kinds, 0 },
    STR("table", scen_stage, steer_table, "input = table: time_s:handwheel_deg pairs, e.g. 0:0, 1:0, 1.5:90 (linear between)"),
    STR("csv_file", scen_stage, steer_csv, "input = csv: CSV t_s,handwheel_deg, relative to this file"),
    NUMK("start_s", scen_stage, def.steer.start_s, 0, 3600, 0, "s", "generated manoeuvres start here (default 1)"),
    NUMK("rate_dps", scen_stage, def.steer.rate_dps, 0, 1e4, POS, "deg/s", "handwheel rate: SIS ramp (13.5), fishhook (720), step (default by input)"),
    NUMK("amplitude_deg", scen_stage, def.steer.amplitude_deg, 0, 1440, 0, "deg", "fishhook (0: 6.5 x the SIS angle at 0.3 g) or step amplitude"),
    { "direction", IHINI_ENUM, offsetof(scen_stage, def.steer.right_first), 0, 0, 0, "-", "first steer to the left or right (default left)", directions, 0 },
    { "dwell", IHINI_ENUM, offsetof(scen_stage, def.steer.dwell_fixed), 0, 0, 0, "-", "fishhook: countersteer when the roll rate falls (roll_rate) or after dwell_s (fixed)", dwell_kinds, 0 },
    NUMK("dwell_s", scen_stage, def.steer.dwell_s, 0, 10, 0, "s", "fishhook fixed dwell (default 0.25)"),
    NUMK("roll_rate_dps", scen_stage, def.steer.roll_rate_dps, 0, 100, POS, "deg/s", "fishhook: countersteer when the roll rate falls to this (default 1.5)"),
    NUMK("hold_s", scen_stage, def.steer.hold_s, 0, 100, 0, "s", "fishhook: hold the countersteer this long (default 3)"),
    NUMK("sis_speed_kmh", scen_stage, sis_speed_kmh, 1, 200, 0, "km/h", "fishhook auto amplitude: speed of the SIS run (default 80.47 = 50 mph; or sis_speed_mps)"),
    NUMK("sis_speed_mps", scen_stage, sis_speed_mps, 1 / 3.6, 200 / 3.6, 0, "m/s", "the same in m/s (or sis_speed_kmh)"),
    END };
static const ihini_key brake_keys[] = {
    { "demand", IHINI_ENUM, offsetof(scen_stage, def.brake.kind), 0, 0, 0, "-", "brake demand", brake_kinds, 0 },
    NUMK("start_s", scen_stage, def.brake.start_s, 0, 3600, 0, "s", "brake application time (default 1)"),
    NUMK("decel_mps2", scen_stage, def.brake.decel_mps2, 0, 30, 0, "m/s^2", "demand = decel: demanded deceleration"),
    NUMK("pressure_Pa", scen_stage, def.brake.pressure_Pa, 0, 2e6, 0, "Pa", "demand = pressure: brake pressure (torque = brake_gain_Nm_per_Pa x p)"),
    NUMK("front_share", scen_stage, def.brake.front_share, -1, 1, 0, "-", "brake force share of the front axle, two-axle vehicles only (default: static axle load share, also for more axles)"),
    END };
static const ihini_key speed_keys[] = {
    { "control", IHINI_ENUM, offsetof(scen_stage, def.speed.kind), 0, 0, 0, "-", "hold the speed with a PI drive torque, or coast (default hold)", speed_kinds, 0 },
    NUMK("kp_per_s", scen_stage, def.speed.kp_per_s, 0, 100, 0, "1/s", "PI gain: drive force / (mass x speed error) (default 2)"),
    NUMK("ki_per_s2", scen_stage, def.speed.ki_per_s2, 0, 100, 0, "1/s^2", "PI integral gain (default 0.5)"),
    END };
static const ihini_key stop_keys[] = {
    NUMK("rollover_deg", scen_stage, def.rollover_deg, 1, 90, 0, "deg", "stop the run (rollover) past this roll angle (default 20)"),
    NUMK("stopped_mps", scen_stage, def.stopped_mps, 0, 10, POS, "m/s", "stop a braking run below this speed (default 0.3)"),
    NUMK("lift_height_m", scen_stage, def.lift_height_m, 0, 1, POS, "m", "two-wheel lift height (default 0.0508 = 2 in, NHTSA)"),
    END };
static const ihini_key comfort_keys[] = {
    NUMK("x_m", scen_stage, def.seat_x_m, -20, 20, 0, "m", "ISO 2631-1 evaluation point (the seat) ahead of the sprung CG (default 3.0: the shipped truck's driver seat)"),
    NUMK("y_m", scen_stage, def.seat_y_m, -3, 3, 0, "m", "evaluation point left of the CG (default 0.5)"),
    NUMK("z_m", scen_stage, def.seat_z_m, -3, 5, 0, "m", "evaluation point above the CG (default 0.6)"),
    END };
static const ihini_key road_keys[] = {
    NUMK("friction", scen_stage, def.friction, 0, 2, POS, "-", "road friction scale on the tyres' peak friction (default 1)"),
    STR("csv_file", scen_stage, csv, "measured profile: CSV distance_m,left_m,right_m, relative to this file"),
    NUMK("csv_scale", scen_stage, def.road.csv_scale, -100, 100, 0, "-", "factor on the CSV heights (default 1)"),
    { "random_class", IHINI_ENUM, offsetof(scen_stage, def.road.random_class), 0, 0, 0, "-",
      "ISO 8608 roughness class of a generated random profile (none: no random road)", iso8608_classes, 0 },
    NUMK("random_length_m", scen_stage, def.road.random_length_m, 10, 1e5, 0, "m", "the random profile covers road distance 0 to this (default 1000); a run that covers more road warns (the road is flat beyond)"),
    NUMK("random_taper_m", scen_stage, def.road.random_taper_m, 0, 1000, 0, "m", "raised-cosine fade-in after road distance 0 and fade-out before the profile's end, flat road outside (default min(10 m, random_length_m / 4), so the road has no step where it starts and the trim is on level ground; 0: none)"),
    { "random_seed", IHINI_LONG, offsetof(scen_stage, def.road.random_seed), 0, 4e9, 0, "-", "seed of the random phases (default 1)", NULL, 0 },
    { "random_tracks", IHINI_ENUM, offsetof(scen_stage, def.road.random_same_tracks), 0, 0, 0, "-",
      "independent or same profile on the two tracks (default independent)", track_modes, 0 },
    { "interpolation", IHINI_ENUM, offsetof(scen_stage, def.road.interpolation), 0, 0, 0, "-",
      "between profile samples: linear, or a natural cubic spline (C2: continuous road acceleration); "
      "default auto: spline for random profiles, linear for CSV profiles", interp_kinds, 0 },
    END };
static const ihini_key bump_keys[] = {
    { "shape", IHINI_ENUM, offsetof(ih_bump_def, shape), 0, 0, REQ, "-", "bump shape", bump_shapes, 0 },
    { "track", IHINI_ENUM, offsetof(ih_bump_def, track), 0, 0, 0, "-", "which wheel track sees it (default both)", bump_tracks, 0 },
    NUM(ih_bump_def, start_m, -1e6, 1e6, REQ, "m", "road distance where it starts (the front axle is at 0 at t = 0)"),
    NUM(ih_bump_def, length_m, 0, 1e4, POS | REQ, "m", "length along the road"),
    NUM(ih_bump_def, height_m, -1, 1, REQ, "m", "height (negative: a pothole)"),
    NUM(ih_bump_def, ramp_m, 0, 1e4, 0, "m", "trapezoid: length of each ramp"),
    END };
static const ihini_key solver_keys[] = {
    NUM(ih_solver_def, rtol, 1e-12, 1e-2, 0, "-", "relative tolerance (default 3e-4; of a pressure, relative to its change from the trim)"),
    NUM(ih_solver_def, atol_pos_m, 0, 1, POS, "m", "absolute tolerance of displacements (default 3e-7)"),
    NUM(ih_solver_def, atol_ang_rad, 0, 1, POS, "rad", "absolute tolerance of angles (default 1e-6)"),
    NUM(ih_solver_def, atol_rate_radps, 0, 10, POS, "rad/s", "absolute tolerance of roll, pitch and yaw rates (default 1e-5)"),
    NUM(ih_solver_def, atol_vel_mps, 0, 10, POS, "m/s", "absolute tolerance of linear velocities and wheel spins (default 3e-6: the bounce frequency, 8-10 rad/s, times atol_pos_m, so the body's vertical velocity is held to its position's accuracy; docs/MODEL.md)"),
    NUM(ih_solver_def, atol_p_Pa, 0, 1e6, POS, "Pa", "absolute tolerance of the node pressures (default 30: the valves' laminar range is a few pascals; tools/tolerance_study compares every shipped peak with a 100x tighter run: docs/MODEL.md gives its result)"),
    NUM(ih_solver_def, atol_q_m3ps, 0, 1, POS, "m^3/s", "absolute tolerance of pipe flows (default 1e-8)"),
    NUM(ih_solver_def, max_step_s, 0, 10, POS, "s", "largest step CVODE may take (default 0.05)"),
    { "max_steps", IHINI_LONG, offsetof(ih_solver_def, max_steps), 1, 1e12, 0, "-", "limit on the number of steps (default 1e7)", NULL, 0 },
    NUM(ih_solver_def, max_wall_s, 0, 1e7, POS, "s", "wall-clock limit of one run: a solver that stalls ends with exit 1 and the trace so far (default 3600)"),
    NUM(ih_solver_def, nonlin_conv_coef, 1e-3, 1, IHINI_HI_OPEN, "-", "Newton convergence coefficient of CVODE (CVodeSetNonlinConvCoef; default 0.03, tighter than CVODE's 0.1 so the valves' turbulent law does not chatter at flow reversal)"),
    { "jacobian", IHINI_ENUM, offsetof(ih_solver_def, jacobian), 0, 0, 0, "-",
      "Newton matrix: analytic (default; handling models add their tyres by per-wheel difference quotients) or difference "
      "(difference quotients: ihsim's with klu, CVODE's with dense)", jacobian_kinds, 0 },
    { "linear_solver", IHINI_ENUM, offsetof(ih_solver_def, linear_solver), 0, 0, 0, "-",
      "Newton systems: klu (default; SuiteSparse KLU through SUNDIALS on the sparse Jacobian: analytic for ride "
      "or handling models, or with jacobian = difference quotients on a learned structure) or dense (SUNDIALS' dense LU)", linsol_kinds, 0 },
    { "newton", IHINI_ENUM, offsetof(ih_solver_def, newton), 0, 0, 0, "-",
      "Newton iteration: broyden (default; CVODE's Newton with Broyden's update of the Newton matrix inside each solve, "
      "so a Jacobian left stale by a valve's flow reversal still converges; docs/MODEL.md) or chord (CVODE's Newton as it is)",
      newton_kinds, 0 },
    { "max_newton_iters", IHINI_LONG, offsetof(ih_solver_def, max_newton_iters), 1, 50, 0, "-",
      "Newton iterations per attempt before CVODE renews the Jacobian or cuts the step (CVodeSetMaxNonlinIters; default 7, "
      "CVODE's own default is 3)", NULL, 0 },
    END };
static const ihini_key output_keys[] = {
    NUMK("step_s", scen_stage, def.output_step_s, 0, 10, POS, "s", "trace output interval (default 0.001)"),
    { "trace", IHINI_BOOL, offsetof(scen_stage, def.output_trace), 0, 0, 0, "-",
      "write the trace's rows (default true; false: trace.csv holds the column names only, summary.json every metric)", NULL, 0 },
    END };
static const ihini_section scen_sections[] = {
    { "scenario", scen_keys, bind_scen, "what runs: vehicle and suspension files, speed, duration" },
    { "road", road_keys, bind_road, "road profile: an optional measured CSV (bumps add to it)" },
    { "bump.", bump_keys, bind_bump, "any number of bump features ([bump.NAME]); none: flat road" },
    { "solver", solver_keys, bind_solver, "CVODE tolerances and limits" },
    { "steer", steer_keys, bind_scen, "handwheel input (handling runs)" },
    { "brake", brake_keys, bind_scen, "brake demand (handling runs)" },
    { "speed", speed_keys, bind_scen, "speed control (handling runs)" },
    { "stop", stop_keys, bind_scen, "when a handling run ends early, and the lift criterion" },
    { "output", output_keys, bind_scen, "trace sampling" },
    { "comfort", comfort_keys, bind_scen, "where on the body ISO 2631-1 whole-body vibration is evaluated (summary seat_*)" },
    { NULL, NULL, NULL, NULL } };
const ihini_schema ih_scenario_schema = { "scenario", scen_sections, NULL };

/* ---------------------------------------------------------------- loading and validation */

static int check_ref(ihini_ctx *ctx, const char *sec, const char *key, const char *rel, char *out, size_t len);

/* Apply the overrides whose section belongs to this schema. */
static int apply_overrides(ihini_ctx *ctx, const char *const *ov, int nov) {
    for (int i = 0; i < nov; i++)
        if (ihini_override(ctx, ov[i]) < 0) return -1;
    return 0;
}

static ih_status finish(ihini_ctx *ctx, int rc) {
    if (rc != 0) ih_set_error("%s", ctx->err);
    ihini_free(ctx);
    return rc == 0 ? IH_OK : IH_ERR_INPUT;
}

static int where(const ihini_ctx *ctx, const char *section, const char *key) {
    int l = ihini_line_of(ctx, section, key);
    if (l == 0) l = ihini_line_of(ctx, section, NULL);
    return l;
}

/* The public loaders' arguments: no NULL where a value is needed, paths that fit. IH_OK or
 * IH_ERR_INPUT with the reason. */
static ih_status check_args(const char *fn, const char *path, const char *const *ov, int nov, const void *out,
                            size_t out_size, size_t mine) {
    if (!out) { ih_set_error("%s: out is NULL", fn); return IH_ERR_INPUT; }
    if (ih_check_size(fn, "the definition (out_size)", out_size, mine) != IH_OK) return IH_ERR_INPUT;
    if (!path) { ih_set_error("%s: path is NULL", fn); return IH_ERR_INPUT; }
    if (strlen(path) >= IH_PATH_MAX) { ih_set_error("%.80s...: path longer than %d characters", path, IH_PATH_MAX - 1); return IH_ERR_INPUT; }
    if (nov < 0 || (nov > 0 && !ov)) { ih_set_error("%s: overrides NULL or a negative count", fn); return IH_ERR_INPUT; }
    for (int i = 0; i < nov; i++)
        if (!ov[i]) { ih_set_error("%s: override %d is NULL", fn, i + 1); return IH_ERR_INPUT; }
    return IH_OK;
}

/* A text's name, kept whole in the definition's path: refused when it does not fit (never cut). */
static int src_name_bad(const char *path) {
    if (path && strlen(path) < IH_PATH_MAX) return 0;
    if (!path) ih_set_error("a loader's path (the text's name) is NULL");
    else ih_set_error("%.80s...: path longer than %d characters", path, IH_PATH_MAX - 1);
    return 1;
}

/* Read a file (text NULL) or a text in memory named `name`. */
static int load_src(ihini_ctx *ctx, const ihini_schema *schema, void *def, const char *name, const char *text) {
    return text ? ihini_load_text(ctx, schema, def, name, text, strlen(text)) : ihini_load(ctx, schema, def, name);
}

/* The public loaders' common part: with their arguments checked (st), the engine's definition d
 * on the heap (kilobytes) filled by call, then its public copy into *out (io/defs_public.c). */
#define PUBLIC_LOAD(kind, st, call)                                                      \
    do {                                                                                 \
        def_##kind *d = (st) == IH_OK ? malloc(sizeof *d) : NULL;                        \
        if ((st) == IH_OK && !d) { ih_set_error("out of memory"); (st) = IH_ERR_IO; }    \
        if ((st) == IH_OK) (st) = (call);                                                \
        if ((st) == IH_OK) (st) = defs_##kind##_out(d, out);                             \
        free(d);                                                                         \
        return (st);                                                                     \
    } while (0)

ih_status ih_vehicle_load_sized(const char *path, const char *const *ov, int nov, ih_vehicle_def *out, size_t out_size) {
    ih_status st = check_args("ih_vehicle_load", path, ov, nov, out, out_size, sizeof *out);
    PUBLIC_LOAD(vehicle, st, ih_vehicle_load_src(path, NULL, ov, nov, d));
}


/* [body] lf_m or lr_m (key) of the two-axle form: required, as ihini_check_required says it. */
static int require_body_key(ihini_ctx *ctx, const char *key) {
    if (ihini_line_of(ctx, "body", key) != 0) return 0;
    const ihini_section *s = ihini_find_section(&ih_vehicle_schema, "body");
    for (const ihini_key *k = s->keys; k->name; k++) {
        if (strcmp(k->name, key)) continue;
        char range[256];
        ihini_range_text(k, range, sizeof range);
        return ihini_fail(ctx, ihini_line_of(ctx, "body", NULL), "[body] missing required key '%s' (%s; valid: %s)", key,
                          k->doc, range);
    }
    return -1;
}

/* The numbered axles [axle.1] .. [axle.n]: no gap, each with its x_m, front to rear, the CG
 * between the first and the last; [body] without lf_m, lr_m (they follow from the x_m). */
static int numbered_axles(ihini_ctx *ctx, def_vehicle *v, int n) {
    char sec[32], prev[32] = "";
    for (int a = 0; a < n; a++) {
        snprintf(sec, sizeof sec, "axle.%d", a + 1);
        if (ihini_line_of(ctx, sec, NULL) == 0)
            return ihini_fail(ctx, ctx->line, "missing section [%s] (the axles are numbered 1 to %d from the front, without gaps)", sec, n);
        double x = v->axle[a].x_m;
        if (ihini_line_of(ctx, sec, "x_m") == 0)
            return ihini_fail(ctx, ihini_line_of(ctx, sec, NULL), "[%s] missing required key 'x_m' (axle position ahead of "
                              "the sprung CG, m; valid: -20 to 20 m, decreasing front to rear)", sec);
        if (a > 0 && !(x < v->axle[a - 1].x_m))
            return ihini_fail(ctx, where(ctx, sec, "x_m"), "[%s] x_m = %g m is not behind [%s] x_m = %g m (valid: the "
                              "axles numbered front to rear, x_m decreasing)", sec, x, prev, v->axle[a - 1].x_m);
        snprintf(prev, sizeof prev, "%s", sec);
    }
    for (int k = 0; k < 2; k++) {
        const char *key = k ? "lr_m" : "lf_m";
        if (ihini_line_of(ctx, "body", key) != 0)
            return ihini_fail(ctx, where(ctx, "body", key), "[body] %s: numbered axles are placed by their x_m (lf_m is "
                              "[axle.1] x_m, lr_m minus [axle.%d] x_m); remove %s", key, n, key);
    }
    v->lf_m = v->axle[0].x_m;
    v->lr_m = -v->axle[n - 1].x_m;
    if (!(v->lf_m > 0 && v->lr_m > 0))
        return ihini_fail(ctx, where(ctx, v->lf_m > 0 ? sec : "axle.1", "x_m"), "[axle.1] x_m = %g m and [%s] x_m = %g m: the "
                          "sprung CG must lie between the first and the last axle (valid: [axle.1] x_m > 0 > [%s] x_m)",
                          v->lf_m, sec, -v->lr_m, sec);
    v->naxle = n;
    return 0;
}

/* The axles of a vehicle file: [axle.front] and [axle.rear] placed by [body] lf_m, lr_m (two
 * axles), or [axle.1] .. [axle.N] (numbered_axles); the two forms do not mix. */
static int vehicle_axles(ihini_ctx *ctx, def_vehicle *v) {
    int n = 0, named = ihini_line_of(ctx, "axle.front", NULL) || ihini_line_of(ctx, "axle.rear", NULL);
    char sec[32];
    for (int a = 0; a < IH_MAX_AXLE; a++) {
        snprintf(sec, sizeof sec, "axle.%d", a + 1);
        if (ihini_line_of(ctx, sec, NULL) != 0) n = a + 1;
    }
    if (n && named)
        return ihini_fail(ctx, ihini_line_of(ctx, ihini_line_of(ctx, "axle.front", NULL) ? "axle.front" : "axle.rear", NULL),
                          "[axle.front]/[axle.rear] and numbered [axle.N] sections in one file (valid: [axle.front] and "
                          "[axle.rear] for two axles, or [axle.1] .. [axle.N], N 2 to %d)", IH_MAX_AXLE);
    if (n == 1) return ihini_fail(ctx, ihini_line_of(ctx, "axle.1", NULL), "[axle.1] is the only axle (valid: 2 to %d numbered axles)", IH_MAX_AXLE);
    if (n) return numbered_axles(ctx, v, n);
    for (int a = 0; a < 2; a++) {
        const char *s = a ? "axle.rear" : "axle.front";
        if (ihini_line_of(ctx, s, NULL) == 0) return ihini_fail(ctx, ctx->line, "missing section [%s]", s);
        if (ihini_line_of(ctx, s, "x_m") != 0)
            return ihini_fail(ctx, where(ctx, s, "x_m"), "[%s] x_m: [axle.front] and [axle.rear] are placed by [body] lf_m "
                              "and lr_m; remove x_m, or number the axles [axle.1] .. [axle.N] each with its x_m", s);
    }
    v->naxle = 2;
    int rc = require_body_key(ctx, "lf_m");
    return rc ? rc : require_body_key(ctx, "lr_m");
}

/* Per-axle steer: the first axle's ratio is [vehicle] steering_ratio; another's is 0 (not
 * steered) or at least 1 in size (negative: against the first). */
static int axle_steer(ihini_ctx *ctx, const def_vehicle *v) {
    char sec[32];
    for (int a = 0; a < v->naxle; a++) {
        double r = v->axle[a].steering_ratio;
        vh_axle_section(v, a, sec, sizeof sec);
        if (a == 0 && ihini_line_of(ctx, sec, "steering_ratio") != 0)
            return ihini_fail(ctx, where(ctx, sec, "steering_ratio"), "[%s] steering_ratio: the first axle's ratio is "
                              "[vehicle] steering_ratio (valid: [axle.2] .. [axle.N] steering_ratio for further steered axles)", sec);
        if (r != 0.0 && !(fabs(r) >= 1.0))
            return ihini_fail(ctx, where(ctx, sec, "steering_ratio"), "[%s] steering_ratio = %g (valid: 0 for an unsteered "
                              "axle, or 1 to 100 in size; negative steers against the first axle)", sec, r);
    }
    return 0;
}

/* Per-axle drive shares: none given ([vehicle] drive_axle drives), or shares summing to 1
 * without [vehicle] drive_axle. */
static int axle_drive(ihini_ctx *ctx, const def_vehicle *v) {
    char sec[32], last[32] = "";
    double sum = 0.0;
    for (int a = 0; a < v->naxle; a++) {
        vh_axle_section(v, a, sec, sizeof sec);
        if (ihini_line_of(ctx, sec, "drive_share") != 0) snprintf(last, sizeof last, "%s", sec);
        sum += v->axle[a].drive_share;
    }
    if (!last[0]) return 0;
    if (ihini_line_of(ctx, "vehicle", "drive_axle") != 0)
        return ihini_fail(ctx, where(ctx, "vehicle", "drive_axle"), "[vehicle] drive_axle and [%s] drive_share both say "
                          "which axles drive (valid: one of them)", last);
    if (!(fabs(sum - 1.0) <= 1e-9))
        return ihini_fail(ctx, where(ctx, last, "drive_share"), "[%s] drive_share: the axles' drive shares sum to %.12g "
                          "(valid: shares 0 to 1 summing to 1)", last, sum);
    return 0;
}

ih_status ih_vehicle_load_src(const char *path, const char *text, const char *const *ov, int nov, def_vehicle *out) {
    if (src_name_bad(path)) return IH_ERR_INPUT;
    ihini_ctx ctx;
    *out = def_vehicle_default();
    int rc = load_src(&ctx, &ih_vehicle_schema, out, path, text);
    if (rc == 0) rc = apply_overrides(&ctx, ov, nov);
    if (rc == 0) rc = ihini_check_required(&ctx);
    if (rc == 0 && ihini_line_of(&ctx, "body", NULL) == 0) rc = ihini_fail(&ctx, ctx.line, "missing section [body]");
    if (rc == 0) rc = vehicle_axles(&ctx, out);
    if (rc == 0) rc = axle_steer(&ctx, out);
    if (rc == 0) rc = axle_drive(&ctx, out);
    char sec[32];
    for (int a = 0; rc == 0 && a < out->naxle; a++) {
        const def_axle *ax = &out->axle[a];
        vh_axle_section(out, a, sec, sizeof sec);
        if (ax->strut_half_m > ax->track_m)
            rc = ihini_fail(&ctx, where(&ctx, sec, "strut_half_spacing_m"),
                          "[%s] strut_half_spacing_m = %g is more than the track %g m (valid: <= track_m)", sec,
                          ax->strut_half_m, ax->track_m);
    }
    double share[IH_MAX_AXLE];
    if (rc == 0) vh_static_shares(out, share);
    for (int a = 0; rc == 0 && a < out->naxle; a++) {
        def_axle *ax = &out->axle[a];
        if (!ax->tyre_file[0]) continue;
        char rel[IH_PATH_MAX];
        snprintf(rel, sizeof rel, "%s", ax->tyre_file);
        vh_axle_section(out, a, sec, sizeof sec);
        rc = check_ref(&ctx, sec, "tyre_file", rel, ax->tyre_file, sizeof ax->tyre_file);
        /* the tyre file is read here too, so that its errors name the line that refers to it */
        mf_tyre tyre;
        char err[600];
        if (rc == 0 && mf_read_tir(ax->tyre_file, &tyre, err, sizeof err) != 0)
            rc = ihini_fail(&ctx, where(&ctx, sec, "tyre_file"), "[%s] tyre_file = '%s': %s", sec, rel, err);
        /* a tyre whose data end below the vehicle's static load does not fit the vehicle */
        double load = (0.5 * out->mass_kg * share[a] + ax->unsprung_kg) * IH_G_MPS2 / ax->tyres_per_wheel;
        if (rc == 0 && isfinite(tyre.FZMAX) && tyre.FZMAX < load)
            rc = ihini_fail(&ctx, where(&ctx, sec, "tyre_file"), "[%s] tyre_file = '%s': FZMAX = %g N is below the static "
                          "load of each tyre on this axle, %.0f N: the file does not cover this vehicle", sec, rel, tyre.FZMAX, load);
    }
    if (rc == 0 && out->name[0] == '\0') snprintf(out->name, sizeof out->name, "vehicle");
    snprintf(out->path, sizeof out->path, "%s", path);
    return finish(&ctx, rc);
}

/* "station.port" of a suspension of nstrut stations: fl .. rr name stations of two axles only. */
static int parse_port(const char *s, int nstrut, int *corner, int *port) {
    char c[8];
    int p, numbered;
    char extra;
    if (sscanf(s, "%2[a-z0-9].%d%c", c, &p, &extra) != 2) return -1;
    *corner = corner_index(c, &numbered);
    *port = p;
    if (!numbered && nstrut != 4) return -1;
    return (*corner >= 0 && *corner < nstrut && (p == 1 || p == 3 || p == 4)) ? 0 : -1;
}

/* The suspension's stations from its strut sections: [strut.fl] .. [strut.rr] (4), or
 * [strut.1l] .. [strut.Nr] (2 N, N 2 to 6); the forms do not mix, and [bar.rear] is a two-axle
 * name. Sets nstrut. */
static int suspension_stations(ihini_ctx *ctx, susp_stage *st) {
    def_suspension *d = &st->def;
    for (int c = 0; c < IH_MAX_STATION; c++) { /* a section without keys (a strut B of defaults) binds nothing */
        char sec[32];
        snprintf(sec, sizeof sec, "strut.%s", ih_station_name(IH_MAX_AXLE, c));
        if (ihini_line_of(ctx, sec, NULL) != 0) station_of(st, sec + strlen("strut."));
    }
    if (st->named && st->numbered)
        return ihini_fail(ctx, ctx->line, "struts named both fl fr rl rr and 1l 1r 2l ... (valid: one form: fl fr rl rr for "
                          "two axles, or 1l .. Nr)");
    d->nstrut = st->numbered ? 2 * ((st->nstation + 1) / 2) : 4;
    if (d->nstrut < 4)
        return ihini_fail(ctx, ctx->line, "[strut.1l] and [strut.1r] are one axle (valid: 2 to %d axles, [strut.1l] .. "
                          "[strut.Nr])", IH_MAX_AXLE);
    for (int c = 0; st->numbered && c < d->nstrut; c++) { /* before [design]'s per-axle keys, which count these axles */
        char sec[32];
        snprintf(sec, sizeof sec, "strut.%s", ih_station_name(IH_MAX_AXLE, c));
        if (ihini_line_of(ctx, sec, NULL) == 0)
            return ihini_fail(ctx, ctx->line, "missing section [%s] (valid: [strut.1l] .. [strut.%dr], numbered from the front "
                              "without gaps)", sec, d->nstrut / 2);
    }
    for (int a = d->nstrut / 2; a < IH_MAX_AXLE; a++)
        if (d->bar_Nm_per_rad[a] != 0.0) {
            char sec[32];
            snprintf(sec, sizeof sec, "bar.%d", a + 1);
            return ihini_fail(ctx, where(ctx, sec, NULL), "[%s]: this suspension has %d axles (valid: [bar.1] .. [bar.%d])",
                              sec, d->nstrut / 2, d->nstrut / 2);
        }
    if (d->vpi.present && d->nstrut != 4)
        return ihini_fail(ctx, where(ctx, "vpi", NULL), "[vpi]: the paper's Table 1 scales are of two axles' four modes (bounce, "
                          "roll, pitch, warp); this suspension has %d axles (valid: no [vpi] section)", d->nstrut / 2);
    if (st->bar_rear && d->nstrut != 4)
        return ihini_fail(ctx, where(ctx, "bar.rear", NULL), "[bar.rear] names the rear axle of two; this suspension has "
                          "%d axles (valid: [bar.1] .. [bar.%d])", d->nstrut / 2, d->nstrut / 2);
    return 0;
}

/* 1 oil, 2 gas. B: 1 oil, 3 oil, 4 gas. A: 1 oil, 3 gas, 4 gas (MODEL.md section 2). */
static int port_medium(const ih_strut_def *s, int port) {
    if (port == 1) return 1;
    if (port == 4) return 2;
    return s->type == IH_STRUT_B ? 1 : 2;
}

#define IH_AREA_MIN_M2 1e-10 /* a hole of 11 um: below it no orifice law of ihsim's applies */

/* Each area is 0 (none) or at least IH_AREA_MIN_M2; a valve's crack and open pressures are given
 * only with its area (a pressure key for an absent valve would be ignored: a silent mistake). */
static int check_valve_keys(ihini_ctx *ctx, const char *sec, const char *pre, const ih_valve_def *v) {
    char key[64];
    const char *part[3] = { "bleed", "comp", "reb" };
    const double area[3] = { v->bleed_m2, v->comp_m2, v->reb_m2 };
    for (int i = 0; i < 3; i++) {
        snprintf(key, sizeof key, "%s_%s_m2", pre, part[i]);
        if (area[i] > 0.0 && area[i] < IH_AREA_MIN_M2)
            return ihini_fail(ctx, where(ctx, sec, key), "[%s] %s = %g m^2 is below the smallest orifice ihsim models "
                            "(valid: 0 or %g..1 m^2)", sec, key, area[i], IH_AREA_MIN_M2);
    }
    const char *pk[4] = { "crack_comp_Pa", "open_comp_Pa", "crack_reb_Pa", "open_reb_Pa" };
    for (int i = 0; i < 4; i++) {
        snprintf(key, sizeof key, "%s_%s", pre, pk[i]);
        int line = ihini_line_of(ctx, sec, key);
        if (line && !(area[1 + i / 2] > 0.0))
            return ihini_fail(ctx, line, "[%s] %s is given but %s_%s_m2 is 0: there is no such valve (set its area or "
                            "remove the key)", sec, key, pre, part[1 + i / 2]);
    }
    return 0;
}

static int check_valve(ihini_ctx *ctx, const char *sec, const char *pre, const ih_valve_def *v) {
    char key[64];
    if (check_valve_keys(ctx, sec, pre, v) != 0) return -1;
    if (v->comp_m2 > 0 && !(v->open_comp_Pa > v->crack_comp_Pa)) {
        snprintf(key, sizeof key, "%s_open_comp_Pa", pre);
        return ihini_fail(ctx, where(ctx, sec, key), "[%s] %s = %g must exceed %s_crack_comp_Pa = %g Pa", sec, key,
                        v->open_comp_Pa, pre, v->crack_comp_Pa);
    }
    if (v->reb_m2 > 0 && !(v->open_reb_Pa > v->crack_reb_Pa)) {
        snprintf(key, sizeof key, "%s_open_reb_Pa", pre);
        return ihini_fail(ctx, where(ctx, sec, key), "[%s] %s = %g must exceed %s_crack_reb_Pa = %g Pa", sec, key,
                        v->open_reb_Pa, pre, v->crack_reb_Pa);
    }
    return 0;
}

static int check_strut(ihini_ctx *ctx, const susp_stage *st, int c, const int port3_piped[]) {
    const def_suspension *d = &st->def;
    const ih_strut_def *s = &d->strut[c];
    char sec[32];
    snprintf(sec, sizeof sec, "strut.%s", station_label(st, c));
    if (ihini_line_of(ctx, sec, NULL) == 0) return ihini_fail(ctx, ctx->line, "missing section [%s]", sec);
    if (!(s->A3_m2 < s->A1_m2))
        return ihini_fail(ctx, where(ctx, sec, "A3_m2"), "[%s] A3_m2 = %g must be less than A1_m2 = %g m^2", sec,
                        s->A3_m2, s->A1_m2);
    if (s->type == IH_STRUT_A && !(s->p3_Pa > 0))
        return ihini_fail(ctx, where(ctx, sec, "p3_Pa"),
                        "[%s] a type A strut needs p3_Pa, the static annulus gas pressure (valid: > 0 Pa)", sec);
    /* the chambers must hold the stroke to the stops: oil volumes stay positive */
    if (!(s->V10_m3 > s->A1_m2 * (s->bump_m + s->stop_ramp_m)))
        return ihini_fail(ctx, where(ctx, sec, "V10_m3"), "[%s] V10_m3 = %g m^3 must exceed A1_m2 x (bump_stop_m + stop_ramp_m) = %g m^3 "
                        "(the bore would run out of oil before the bump stop)", sec, s->V10_m3, s->A1_m2 * (s->bump_m + s->stop_ramp_m));
    if (s->type == IH_STRUT_A && !(s->V30_m3 > s->A3_m2 * (s->rebound_m + s->stop_ramp_m)))
        return ihini_fail(ctx, where(ctx, sec, "V30_m3"), "[%s] V30_m3 = %g m^3 must exceed A3_m2 x (rebound_stop_m + stop_ramp_m) = %g m^3 "
                        "(the annulus gas would vanish before the rebound stop)", sec, s->V30_m3, s->A3_m2 * (s->rebound_m + s->stop_ramp_m));
    if (s->type == IH_STRUT_B && !(s->V30_m3 > s->A3_m2 * (s->rebound_m + s->stop_ramp_m)))
        return ihini_fail(ctx, where(ctx, sec, "V30_m3"), "[%s] V30_m3 = %g m^3 must exceed A3_m2 x (rebound_stop_m + stop_ramp_m) = %g m^3 "
                        "(the annulus would run out of oil before the rebound stop)", sec, s->V30_m3, s->A3_m2 * (s->rebound_m + s->stop_ramp_m));
    if (!(s->a12.bleed_m2 > 0))
        return ihini_fail(ctx, where(ctx, sec, "a12_bleed_m2"), "[%s] a12_bleed_m2 must be > 0 m^2 (the bleed orifice)", sec);
    int a13_set = s->a13.bleed_m2 > 0 || s->a13.comp_m2 > 0 || s->a13.reb_m2 > 0;
    if (a13_set && !(s->a13.bleed_m2 > 0))
        return ihini_fail(ctx, where(ctx, sec, "a13_bleed_m2"), "[%s] an a13 restriction needs a13_bleed_m2 > 0 m^2 "
                        "(leave every a13 area unset for an open passage)", sec);
    if (a13_set && (s->type == IH_STRUT_A || port3_piped[c]))
        return ihini_fail(ctx, where(ctx, sec, "a13_bleed_m2"), "[%s] a13 is only open in a type B strut whose port 3 is "
                        "not piped: remove the a13 keys", sec);
    if (check_valve(ctx, sec, "a12", &s->a12) || check_valve(ctx, sec, "a13", &s->a13)) return -1;
    if (!(s->friction_smoothing_mps * 10.0 <= s->friction_stribeck_mps))
        return ihini_fail(ctx, where(ctx, sec, "friction_smoothing_mps"), "[%s] friction_smoothing_mps = %g must be at most "
                        "friction_stribeck_mps / 10 = %g m/s (the regularisation must not smear the Stribeck curve)", sec,
                        s->friction_smoothing_mps, 0.1 * s->friction_stribeck_mps);
    if (s->friction_static_ratio != 1.0 && !(s->friction_coulomb_N > 0.0 || s->friction_pressure_m2 > 0.0))
        return ihini_fail(ctx, where(ctx, sec, "friction_static_ratio"), "[%s] friction_static_ratio = %g scales the Coulomb "
                        "level, but friction_coulomb_N and friction_pressure_m2 are 0: set one of them (valid: > 0) or remove "
                        "friction_static_ratio (default 1)", sec, s->friction_static_ratio);
    if (c == 0 && (d->fluid.oil_nu40_cSt > 0 || d->fluid.oil_nu100_cSt > 0) &&
        !(d->fluid.oil_nu100_cSt >= 2.0 && d->fluid.oil_nu40_cSt > d->fluid.oil_nu100_cSt))
        return ihini_fail(ctx, where(ctx, "fluid", d->fluid.oil_nu100_cSt > 0 ? "oil_nu100_cSt" : "oil_nu40_cSt"),
                        "[fluid] the Walther fit needs oil_nu100_cSt >= 2 mm^2/s and oil_nu40_cSt above it (got %g and %g)",
                        d->fluid.oil_nu40_cSt, d->fluid.oil_nu100_cSt);
    if (s->type == IH_STRUT_B && s->gas3_model != IH_GAS_POLYTROPIC)
        return ihini_fail(ctx, where(ctx, sec, "gas3_model"), "[%s] gas3_model: chamber 3 of a type B strut holds oil, not "
                        "gas; remove the key", sec);
    if (s->type == IH_STRUT_B && s->gas3_eos != IH_EOS_IDEAL)
        return ihini_fail(ctx, where(ctx, sec, "gas3_eos"), "[%s] gas3_eos: chamber 3 of a type B strut holds oil, not "
                        "gas; remove the key", sec);
    /* the real-nitrogen fit holds on 0-30 MPa absolute (docs/MODEL.md, Real nitrogen): a charge beyond it is refused */
    for (int g = 0; g < 2; g++) {
        double p = g ? s->p3_Pa : s->p0_Pa;
        if ((g ? s->gas3_eos : s->gas4_eos) == IH_EOS_NITROGEN && p + IH_PATM_PA > FL_N2_P_MAX_PA)
            return ihini_fail(ctx, where(ctx, sec, g ? "p3_Pa" : "p0_Pa"), "[%s] %s = %g Pa with gas%d_eos = nitrogen: the "
                            "charge (%.4g MPa absolute) is beyond the nitrogen fit's range of 0-30 MPa (valid: <= %g Pa gauge), "
                            "where its Z is not known to 0.086 %% (docs/MODEL.md, Real nitrogen)", sec, g ? "p3_Pa" : "p0_Pa", p,
                            g ? 3 : 4, 1e-6 * (p + IH_PATM_PA), FL_N2_P_MAX_PA - IH_PATM_PA);
    }
    return 0;
}

/* [design] key `key` absent though this form of the design needs it: the message of
 * ihini_check_required. -1. */
static int design_missing(ihini_ctx *ctx, const char *key) {
    const ihini_section *sec = ihini_find_section(ctx->schema, "design");
    for (const ihini_key *k = sec->keys; k->name; k++)
        if (!strcmp(k->name, key)) {
            char range[256];
            ihini_range_text(k, range, sizeof range);
            return ihini_fail(ctx, where(ctx, "design", NULL), "[design] missing required key '%s' (%s; valid: %s)", key,
                              k->doc, range);
        }
    return ihini_fail(ctx, where(ctx, "design", NULL), "[design] missing required key '%s'", key); /* not reached */
}

/* The per-axle targets of [design]: two axles by sprung_mass_front_kg .. strut_half_spacing_rear_m,
 * three or more by sprung_mass_N_kg and strut_half_spacing_N_m for N = 1 .. the struts' axles (the
 * numbered values copied to m_corner_kg, ts_m); the other form's keys refused. 0 or -1. */
static int design_axles(ihini_ctx *ctx, susp_stage *st) {
    def_design *d = &st->def.design;
    *d = st->design.d; /* the keys as read (defaults where absent) */
    if (!d->present) return 0;
    int na = st->def.nstrut / 2;
    static const char *const two[4] = { "sprung_mass_front_kg", "sprung_mass_rear_kg", "strut_half_spacing_front_m",
                                        "strut_half_spacing_rear_m" };
    for (int i = 0; i < 4; i++) {
        int has = ihini_line_of(ctx, "design", two[i]) != 0;
        if (na == 2 && !has) return design_missing(ctx, two[i]);
        if (na > 2 && has)
            return ihini_fail(ctx, where(ctx, "design", two[i]), "[design] %s: this design has %d axles (valid: "
                              "sprung_mass_N_kg and strut_half_spacing_N_m for N = 1 .. %d; the front/rear keys are for two "
                              "axles)", two[i], na, na);
    }
    for (int a = 0; a < IH_MAX_AXLE; a++)
        for (int j = 0; j < 2; j++) {
            char key[40];
            snprintf(key, sizeof key, j ? "strut_half_spacing_%d_m" : "sprung_mass_%d_kg", a + 1);
            int has = ihini_line_of(ctx, "design", key) != 0;
            if (na > 2 && a < na && !has) return design_missing(ctx, key);
            if (has && (na == 2 || a >= na))
                return ihini_fail(ctx, where(ctx, "design", key), "[design] %s: this design has %d axles (valid: %s)", key,
                                  na, na == 2 ? "sprung_mass_front_kg .. strut_half_spacing_rear_m for two axles"
                                              : "the numbered keys of axles 1 .. N");
        }
    d->naxle = na;
    for (int a = 0; na > 2 && a < na; a++) {
        d->m_corner_kg[a] = st->design.m_num_kg[a];
        d->ts_m[a] = st->design.ts_num_m[a];
    }
    return 0;
}

static int check_pipes(ihini_ctx *ctx, susp_stage *st, int port3_piped[]) {
    def_suspension *d = &st->def;
    for (int i = 0; i < d->npipe; i++) {
        pipe_stage *ps = &st->pipe[i];
        ih_pipe_def *p = &d->pipe[i];
        const char *sec = st->pipe_name[i];
        const char *ends[2] = { ps->from, ps->to };
        const char *keys[2] = { "from", "to" };
        int cs[2], pt[2];
        for (int e = 0; e < 2; e++) {
            if (ends[e][0] == '\0')
                return ihini_fail(ctx, where(ctx, sec, NULL), "[%s] missing required key '%s' (corner.port, e.g. fl.1)", sec, keys[e]);
            if (parse_port(ends[e], d->nstrut, &cs[e], &pt[e]) != 0)
                return ihini_fail(ctx, where(ctx, sec, keys[e]),
                                "[%s] %s = '%s' is not a port (valid: station.port with station %s, port 1 3 4)", sec,
                                keys[e], ends[e], d->nstrut == 4 ? "fl fr rl rr (or 1l 1r 2l 2r)" : "1l 1r .. of this suspension's axles");
        }
        int ma = port_medium(&d->strut[cs[0]], pt[0]), mb = port_medium(&d->strut[cs[1]], pt[1]);
        if (ma != mb)
            return ihini_fail(ctx, where(ctx, sec, "to"),
                            "[%s] joins %s (%s) to %s (%s): a pipe joins oil to oil or gas to gas", sec, ps->from,
                            ma == 1 ? "oil" : "gas", ps->to, mb == 1 ? "oil" : "gas");
        if (cs[0] == cs[1] && pt[0] == pt[1])
            return ihini_fail(ctx, where(ctx, sec, "to"), "[%s] joins port %s to itself", sec, ps->from);
        if (ma == 2) { /* a gas pipe is an ideal link: one gas space, so one gas law */
            int gm[2];
            for (int e = 0; e < 2; e++)
                gm[e] = pt[e] == 4 ? d->strut[cs[e]].gas4_model : d->strut[cs[e]].gas3_model;
            if (gm[0] != gm[1]) {
                int th = gm[0] == IH_GAS_THERMAL ? 0 : 1;
                char ssec[32], gkey[16];
                snprintf(ssec, sizeof ssec, "strut.%s", station_label(st, cs[th]));
                snprintf(gkey, sizeof gkey, "gas%d_model", pt[th]);
                return ihini_fail(ctx, where(ctx, ssec, gkey), "[%s] %s = thermal, but [%s] (line %d) joins %s to %s, whose "
                                "gas%d_model is polytropic: gas spaces joined by a gas pipe are one space and need the same "
                                "model (set gas%d_model = thermal in [strut.%s] too, or remove this one)", ssec, gkey, sec,
                                where(ctx, sec, NULL), ends[th], ends[1 - th], pt[1 - th], pt[1 - th],
                                station_label(st, cs[1 - th]));
            }
        }
        p->corner_a = cs[0]; p->port_a = pt[0]; p->corner_b = cs[1]; p->port_b = pt[1];
        p->length_m = ps->length_m;
        p->diameter_m = ps->diameter_m;
        p->inertance = ps->inertance;
        p->line = where(ctx, sec, NULL);
        for (int e = 0; e < 2; e++)
            if (pt[e] == 3) port3_piped[cs[e]] = 1;
    }
    return 0;
}

ih_status ih_suspension_load_design_sized(const char *path, ih_suspension_def *out, size_t out_size) {
    ih_status st = check_args("ih_suspension_load_design", path, NULL, 0, out, out_size, sizeof *out);
    PUBLIC_LOAD(suspension, st, ih_suspension_load_design_src(path, NULL, d));
}

ih_status ih_suspension_load_design_src(const char *path, const char *text, def_suspension *out) {
    if (src_name_bad(path)) return IH_ERR_INPUT;
    susp_stage *stp = calloc(1, sizeof *stp); /* large: on the heap, one per call (reentrant) */
    if (!stp) { ih_set_error("%s: out of memory", path); return IH_ERR_IO; }
#define st (*stp)
    st.def = def_suspension_default();
    st.design.d = st.def.design;
    ihini_ctx ctx;
    int rc = load_src(&ctx, &ih_suspension_schema, &st, path, text);
    if (rc == 0 && !st.design.d.present) rc = ihini_fail(&ctx, ctx.line, "a design input needs a [design] section");
    int port3_piped[IH_MAX_STATION] = { 0 };
    for (int i = 0; rc == 0 && i < st.def.npipe; i++) {
        if (isnan(st.pipe[i].diameter_m)) st.pipe[i].diameter_m = 0.0; /* chosen by the sizing */
        if (isnan(st.pipe[i].length_m))
            rc = ihini_fail(&ctx, where(&ctx, st.pipe_name[i], NULL), "[%s] missing required key 'length_m'", st.pipe_name[i]);
    }
    if (rc == 0) rc = suspension_stations(&ctx, &st);
    if (rc == 0) rc = design_axles(&ctx, &st); /* [design]'s per-axle targets, one form for the struts' axle count */
    if (rc == 0) rc = check_pipes(&ctx, &st, port3_piped);
    for (int c = 0; rc == 0 && c < st.def.nstrut; c++) {
        char sec[32];
        snprintf(sec, sizeof sec, "strut.%s", station_label(&st, c));
        if (ihini_line_of(&ctx, sec, NULL) == 0) rc = ihini_fail(&ctx, ctx.line, "missing section [%s]", sec);
    }
    *out = st.def;
    snprintf(out->path, sizeof out->path, "%s", path);
#undef st
    free(stp);
    return finish(&ctx, rc);
}

ih_status ih_suspension_load_sized(const char *path, const char *const *ov, int nov, ih_suspension_def *out,
                                   size_t out_size) {
    ih_status st = check_args("ih_suspension_load", path, ov, nov, out, out_size, sizeof *out);
    PUBLIC_LOAD(suspension, st, ih_suspension_load_src(path, NULL, ov, nov, d));
}

ih_status ih_suspension_load_text_sized(const char *name, const char *text, ih_suspension_def *out, size_t out_size) {
    ih_status st = check_args("ih_suspension_load_text", name, NULL, 0, out, out_size, sizeof *out);
    if (st == IH_OK && !text) { ih_set_error("ih_suspension_load_text: text is NULL"); st = IH_ERR_INPUT; }
    PUBLIC_LOAD(suspension, st, ih_suspension_load_src(name, text, NULL, 0, d));
}

ih_status ih_suspension_load_src(const char *path, const char *text, const char *const *ov, int nov,
                                 def_suspension *out) {
    if (src_name_bad(path)) return IH_ERR_INPUT;
    susp_stage *stp = calloc(1, sizeof *stp); /* large: on the heap, one per call (reentrant) */
    if (!stp) { ih_set_error("%s: out of memory", path); return IH_ERR_IO; }
#define st (*stp)
    st.def = def_suspension_default();
    st.design.d = st.def.design;
    ihini_ctx ctx;
    int rc = load_src(&ctx, &ih_suspension_schema, &st, path, text);
    if (rc == 0) rc = apply_overrides(&ctx, ov, nov);
    if (rc == 0) rc = ihini_check_required(&ctx);
    int port3_piped[IH_MAX_STATION] = { 0 };
    if (rc == 0) rc = suspension_stations(&ctx, &st);
    if (rc == 0) rc = design_axles(&ctx, &st);
    if (rc == 0) rc = check_pipes(&ctx, &st, port3_piped);
    for (int c = 0; rc == 0 && c < st.def.nstrut; c++) rc = check_strut(&ctx, &st, c, port3_piped);
    *out = st.def;
    if (rc == 0 && out->name[0] == '\0') snprintf(out->name, sizeof out->name, "suspension");
    snprintf(out->path, sizeof out->path, "%s", path);
#undef st
    free(stp);
    return finish(&ctx, rc);
}

/* dir of `base` + rel, unless rel is absolute: its length, which does not fit when >= len (out
 * then holds no path: never a cut one). */
static size_t resolve_path(const char *base, const char *rel, char *out, size_t len) {
    const char *slash = strrchr(base, '/');
    int n = rel[0] == '/' || !slash ? snprintf(out, len, "%s", rel) : snprintf(out, len, "%.*s/%s", (int)(slash - base), base, rel);
    if (n < 0 || (size_t)n >= len) out[0] = '\0';
    return n < 0 ? len : (size_t)n;
}

static int check_ref(ihini_ctx *ctx, const char *sec, const char *key, const char *rel, char *out, size_t len) {
    if (rel[0] == '\0') return ihini_fail(ctx, where(ctx, sec, NULL), "[%s] missing required key '%s' (a file path)", sec, key);
    size_t n = resolve_path(ctx->file, rel, out, len);
    if (n >= len)
        return ihini_fail(ctx, where(ctx, sec, key), "[%s] %s = '%.60s%s': the path it names is %zu characters long (valid: at most %zu)",
                        sec, key, rel, strlen(rel) > 60 ? "..." : "", n, len - 1);
    struct stat sb; /* stat, not open: opening a FIFO would block */
    if (stat(out, &sb) != 0 || access(out, R_OK) != 0)
        return ihini_fail(ctx, where(ctx, sec, key), "[%s] %s = '%s': cannot open %s: %s", sec, key, rel, out,
                        strerror(errno));
    if (!S_ISREG(sb.st_mode))
        return ihini_fail(ctx, where(ctx, sec, key), "[%s] %s = '%s': %s is not a regular file", sec, key, rel, out);
    return 0;
}

#define IH_TABLE_MAX_DEG 3600.0 /* ten turns of the handwheel */

static int parse_table(ihini_ctx *ctx, scen_stage *st) {
    def_steer *sd = &st->def.steer;
    char buf[sizeof st->steer_table];
    snprintf(buf, sizeof buf, "%s", st->steer_table);
    char *save = NULL;
    sd->ntable = 0;
    for (char *tok = strtok_r(buf, ", ", &save); tok; tok = strtok_r(NULL, ", ", &save)) {
        double t, a;
        char *colon = strchr(tok, ':');
        if (colon) *colon = '\0';
        int ok = colon && core_parse_double(tok, &t) == 0 && core_parse_double(colon + 1, &a) == 0;
        if (colon) *colon = ':';
        if (!ok || sd->ntable == IH_MAX_TABLE || t < 0 || t > 1e6 || (sd->ntable > 0 && !(t > sd->table_t[sd->ntable - 1])))
            return ihini_fail(ctx, where(ctx, "steer", "table"),
                            "[steer] table: '%s' is not time_s:handwheel_deg with increasing times from 0 (at most %d "
                            "pairs)", tok, IH_MAX_TABLE);
        if (!(fabs(a) <= IH_TABLE_MAX_DEG))
            return ihini_fail(ctx, where(ctx, "steer", "table"),
                            "[steer] table: handwheel angle %s deg is out of range (valid: -3600 .. 3600 deg)", colon + 1);
        sd->table_t[sd->ntable] = t;
        sd->table_deg[sd->ntable++] = a;
    }
    if (sd->ntable < 1) return ihini_fail(ctx, where(ctx, "steer", "table"), "[steer] input = table needs table = t:deg, ...");
    return 0;
}

/* Defaults that depend on the manoeuvre, the table and the CSV path. */
static int check_steer(ihini_ctx *ctx, scen_stage *st) {
    def_steer *sd = &st->def.steer;
    int lk = ihini_line_of(ctx, "steer", "sis_speed_kmh"), lm = ihini_line_of(ctx, "steer", "sis_speed_mps");
    if (lk && lm && (lk < 0) == (lm < 0)) /* a --set of one unit replaces the file's other one */
        return ihini_fail(ctx, where(ctx, "steer", "sis_speed_mps"), "[steer] give one of sis_speed_kmh and sis_speed_mps");
    if (lm && (!lk || lm < 0)) sd->sis_speed_mps = st->sis_speed_mps;
    else if (lk) sd->sis_speed_mps = st->sis_speed_kmh / 3.6;
    if (!(sd->rate_dps > 0)) sd->rate_dps = sd->kind == IH_STEER_SIS ? 13.5 : (sd->kind == IH_STEER_FISHHOOK ? 720.0 : 500.0);
    if (sd->kind == IH_STEER_TABLE) return parse_table(ctx, st);
    if (sd->kind == IH_STEER_CSV) return check_ref(ctx, "steer", "csv_file", st->steer_csv, sd->csv_path, sizeof sd->csv_path);
    if (sd->kind == IH_STEER_STEP && !(sd->amplitude_deg > 0))
        return ihini_fail(ctx, where(ctx, "steer", "amplitude_deg"), "[steer] input = step needs amplitude_deg > 0");
    if (st->def.brake.kind == IH_BRAKE_DECEL && !(st->def.brake.decel_mps2 > 0))
        return ihini_fail(ctx, where(ctx, "brake", "decel_mps2"), "[brake] demand = decel needs decel_mps2 > 0");
    if (st->def.brake.kind == IH_BRAKE_PRESSURE && !(st->def.brake.pressure_Pa > 0))
        return ihini_fail(ctx, where(ctx, "brake", "pressure_Pa"), "[brake] demand = pressure needs pressure_Pa > 0");
    return 0;
}

static int check_scenario(ihini_ctx *ctx, scen_stage *st) {
    def_scenario *d = &st->def;
    if (ihini_line_of(ctx, "scenario", NULL) == 0) return ihini_fail(ctx, ctx->line, "missing section [scenario]");
    if (!st->models_given) { /* with the vehicle and suspension given in memory, the scenario need not name them */
        if (check_ref(ctx, "scenario", "vehicle", st->vehicle, d->vehicle_path, sizeof d->vehicle_path)) return -1;
        if (check_ref(ctx, "scenario", "suspension", st->suspension, d->suspension_path, sizeof d->suspension_path)) return -1;
    }
    if (st->csv[0] && check_ref(ctx, "road", "csv_file", st->csv, d->road.csv_path, sizeof d->road.csv_path)) return -1;
    if (st->csv[0] && d->road.random_class > 0)
        return ihini_fail(ctx, where(ctx, "road", "random_class"), "[road] give csv_file or random_class, not both");
    if (d->road.random_class == 0 && ihini_line_of(ctx, "road", "random_taper_m") != 0)
        return ihini_fail(ctx, where(ctx, "road", "random_taper_m"), "[road] random_taper_m applies to a generated random "
                        "profile only (give random_class, or remove the key)");
    if (d->road.random_class > 0 && ihini_line_of(ctx, "road", "random_taper_m") == 0)
        d->road.random_taper_m = fmin(10.0, 0.25 * d->road.random_length_m);
    if (d->road.random_taper_m > 0.5 * d->road.random_length_m)
        return ihini_fail(ctx, where(ctx, "road", "random_taper_m"), "[road] random_taper_m = %g m: the fade-in and fade-out "
                        "would overlap (valid: 0..random_length_m / 2 = %g m)", d->road.random_taper_m,
                        0.5 * d->road.random_length_m);
    int lm = ihini_line_of(ctx, "scenario", "speed_mps"), lk = ihini_line_of(ctx, "scenario", "speed_kmh");
    int has_mps = lm != 0, has_kmh = lk != 0;
    if (has_mps && has_kmh && (lm < 0) != (lk < 0)) { /* a --set of one unit replaces the file's other one */
        has_mps = lm < 0;
        has_kmh = lk < 0;
    }
    if (has_mps == has_kmh)
        return ihini_fail(ctx, where(ctx, "scenario", has_mps ? "speed_kmh" : NULL),
                        "[scenario] give exactly one of speed_mps (0..100 m/s) and speed_kmh (0..360 km/h)");
    d->speed_mps = has_mps ? st->speed_mps : st->speed_kmh / 3.6;
    if (check_steer(ctx, st) != 0) return -1;
    if (d->duration_s / d->output_step_s > 1e7)
        return ihini_fail(ctx, where(ctx, "output", "step_s"),
                        "[output] step_s = %g gives %.3g trace rows over duration_s = %g s (valid: at most 1e7 rows)",
                        d->output_step_s, d->duration_s / d->output_step_s, d->duration_s);
    if (d->output_step_s > d->duration_s)
        return ihini_fail(ctx, where(ctx, "output", "step_s"), "[output] step_s = %g is longer than duration_s = %g s",
                        d->output_step_s, d->duration_s);
    for (int i = 0; i < d->road.nbump; i++) {
        ih_bump_def *b = &d->road.bump[i];
        b->track += 1; /* enum index -> IH_TRACK_* mask */
        if (b->shape == IH_BUMP_TRAPEZOID && !(b->ramp_m > 0 && 2 * b->ramp_m <= b->length_m))
            return ihini_fail(ctx, where(ctx, st->bump_name[i], "ramp_m"),
                            "[%s] a trapezoid needs ramp_m > 0 and 2*ramp_m <= length_m = %g m", st->bump_name[i], b->length_m);
    }
    return 0;
}

ih_status ih_scenario_load_sized(const char *path, const char *const *ov, int nov, ih_scenario_def *out, size_t out_size) {
    ih_status st = check_args("ih_scenario_load", path, ov, nov, out, out_size, sizeof *out);
    PUBLIC_LOAD(scenario, st, ih_scenario_load_src(path, NULL, 0, ov, nov, d));
}

ih_status ih_scenario_load_src(const char *path, const char *text, int models_given, const char *const *ov, int nov,
                               def_scenario *out) {
    if (src_name_bad(path)) return IH_ERR_INPUT;
    scen_stage *stp = calloc(1, sizeof *stp); /* on the heap, one per call (reentrant) */
    if (!stp) { ih_set_error("%s: out of memory", path); return IH_ERR_IO; }
#define st (*stp)
    st.def = def_scenario_default();
    st.models_given = models_given;
    ihini_ctx ctx;
    int rc = load_src(&ctx, &ih_scenario_schema, &st, path, text);
    if (rc == 0) rc = apply_overrides(&ctx, ov, nov);
    if (rc == 0) rc = ihini_check_required(&ctx);
    if (rc == 0) rc = check_scenario(&ctx, &st);
    *out = st.def;
    if (rc == 0 && out->name[0] == '\0') {
        const char *b = strrchr(path, '/');
        snprintf(out->name, sizeof out->name, "%s", b ? b + 1 : path);
        char *dot = strrchr(out->name, '.');
        if (dot && !strcmp(dot, ".ini")) *dot = '\0';
    }
    snprintf(out->path, sizeof out->path, "%s", path);
#undef st
    free(stp);
    return finish(&ctx, rc);
}

/* ---------------------------------------------------------------- reference */

static void write_schema(FILE *out, const ihini_schema *sch) {
    fprintf(out, "## %s files\n\n", sch->kind);
    for (const ihini_section *s = sch->sections; s->name; s++) {
        size_t n = strlen(s->name);
        fprintf(out, "### [%s%s]\n\n%s.\n\n| key | unit | valid | meaning |\n|---|---|---|---|\n", s->name,
                s->name[n - 1] == '.' ? "NAME" : "", s->doc);
        for (const ihini_key *k = s->keys; k->name; k++) {
            char range[256];
            ihini_range_text(k, range, sizeof range);
            fprintf(out, "| `%s`%s | %s | %s | %s |\n", k->name, (k->flags & IHINI_REQUIRED) ? " (required)" : "",
                    k->unit, range, k->doc);
        }
        fprintf(out, "\n");
    }
}

void ih_write_key_reference(FILE *out) {
    if (!out) { ih_set_error("ih_write_key_reference: out is NULL"); return; }
    fprintf(out, "# ihsim file keys\n\nGenerated by `build/ihsim keys` from the tables the parser uses, so it "
                 "cannot drift from the code. Keys with a physical dimension carry their unit in the name (_m, _kg, _Pa, ...); pressures are gauge.\n\n"
                 "Physical floors: a nonzero length (m) below 1e-9 m, area (m^2) below 1e-18 m^2 or volume (m^3) below "
                 "1e-27 m^3 is refused (it describes nothing physical, and such numbers stall the solvers; the solver's atol_* "
                 "tolerances excepted), and so is a "
                 "subnormal number (nonzero, below 2.2e-308) of any key. Lines holding a control byte (other than a tab) are "
                 "refused.\n\n");
    write_schema(out, &ih_vehicle_schema);
    write_schema(out, &ih_suspension_schema);
    write_schema(out, &ih_scenario_schema);
    mf_write_key_reference(out);
}
