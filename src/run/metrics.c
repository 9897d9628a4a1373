/* The one metric table and the public lookup over it (ih_metric_*, ih_result_get). Invariants:
 * every number or yes/no at the top level of summary.json is one row here, in the order written
 * (tests/test_metrics.c parses summary.json against it); a name carries its unit's suffix; a row
 * with a floor above 0 is a column of the comparison tables (study/table.c) with that noise floor
 * and direction, and its ride/handling column positions are batch summary.md's deciding columns;
 * the table is constant (no state: any thread may read it). The meanings and sources of the
 * figures are in README.md (Outputs) and docs/MODEL.md; the floors in docs/TABLES.md. */
#include <math.h>
#include <string.h>

#include "core/core.h"
#include "run/metrics.h"

#define F(field) offsetof(ih_summary, field)

/* null in summary.json unless the solver failed (the struct keeps -1) */
static double fail_time(const ih_summary *s) { return s->fail_time_s >= 0 ? s->fail_time_s : NAN; }
/* null in summary.json unless the vehicle rolled over */
static double rollover_time(const ih_summary *s) { return s->rollover ? s->rollover_time_s : NAN; }

/* name, unit, label, description, better, floor, ride column, handling column, handling only, study */
static const run_metric table[] = {
    { { "dof_fluid", "1", "fluid DOF", "fluid degrees of freedom: static groups of the network", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_INT, F(dof_fluid), NULL },
    { { "nodes", "1", "network nodes", "nodes of the fluid network (chambers and merged gas spaces)", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_INT, F(nodes), NULL },
    { { "states", "1", "states", "states CVODE integrates", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_INT, F(states), NULL },
    { { "az_wk_rms_mps2", "m/s^2", "Wk RMS az", "ISO 2631-1 Wk-weighted r.m.s. of the body's vertical acceleration at the CG, on the comfort grid", -1, 0.01, 1, 0, 0, 0 }, RM_RIDE, RM_REAL, F(az_wk_rms_mps2), NULL },
    { { "az_rms_mps2", "m/s^2", "RMS az", "r.m.s. of the body's vertical acceleration at the CG over the output rows", -1, 0.01, 0, 0, 0, 0 }, RM_RIDE, RM_REAL, F(az_rms_mps2), NULL },
    { { "az_max_mps2", "m/s^2", "peak az", "largest absolute vertical acceleration of the body at the CG", -1, 0.01, 4, 0, 0, 0 }, RM_RIDE, RM_REAL, F(az_max_mps2), NULL },
    { { "roll_max_deg", "deg", "peak roll", "largest absolute roll of the body from the trim, either side", -1, 0.01, 5, 5, 0, 0 }, RM_RIDE, RM_REAL, F(roll_max_deg), NULL },
    { { "pitch_max_deg", "deg", "peak pitch", "largest absolute pitch of the body from the trim, nose up or down", -1, 0.01, 6, 12, 0, 0 }, RM_RIDE, RM_REAL, F(pitch_max_deg), NULL },
    { { "defl_max_m", "m", "peak bump travel", "largest strut compression of any corner (0: design height)", -1, 1e-4, 7, 0, 0, 0 }, RM_RIDE, RM_REAL, F(defl_max_m), NULL },
    { { "defl_min_m", "m", "peak rebound travel", "smallest (most extended) strut deflection of any corner", +1, 1e-4, 8, 0, 0, 0 }, RM_RIDE, RM_REAL, F(defl_min_m), NULL },
    { { "fz_min_N", "N", "lowest tyre load", "lowest vertical tyre load of any wheel (0: lifted)", +1, 1.0, 9, 0, 0, 0 }, RM_RIDE, RM_REAL, F(fz_min_N), NULL },
    { { "wheel_lift", "", "wheel lift", "a wheel left the road", -1, 0.5, 10, 0, 0, 0 }, RM_RIDE, RM_FLAG, F(wheel_lift), NULL },
    { { "cavitation", "", "cavitation", "an oil node reached the vapour floor", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_FLAG, F(cavitation), NULL },
    { { "pipe_reynolds_max", "-", "peak pipe Reynolds", "largest Reynolds number of the flow in any pipe", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_REAL, F(pipe_reynolds_max), NULL },
    { { "pipe_inertia_ratio_max", "-", "pipe inertia / friction", "largest over the pipes of peak inertial over peak friction pressure (null: no pipe)", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_REAL, F(pipe_inertia_ratio_max), NULL },
    { { "pipe_inertia_force_ratio_max", "-", "pipe inertia / swing", "largest over the pipes of peak inertial pressure over the pressure swing of the chambers it joins (above 0.5 the run warns)", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_REAL, F(pipe_inertia_force_ratio_max), NULL },
    { { "oil_mass_error_rel_max", "-", "oil drift", "largest relative drift of a static group's oil from the trim", 0, 0, 0, 0, 0, 0 }, RM_RIDE, RM_REAL, F(oil_mass_error_rel_max), NULL },
    { { "seat_x_m", "m", "seat x", "the [comfort] point, forward of the sprung CG", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_x_m), NULL },
    { { "seat_y_m", "m", "seat y", "the [comfort] point, left of the sprung CG", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_y_m), NULL },
    { { "seat_z_m", "m", "seat z", "the [comfort] point, above the sprung CG", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_z_m), NULL },
    { { "seat_weighting_step_s", "s", "comfort grid step", "step of the comfort grid the ISO 2631-1 weightings see (null: no axes)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_weighting_step_s), NULL },
    { { "seat_ax_wd_rms_mps2", "m/s^2", "seat Wd RMS ax", "Wd-weighted r.m.s. of the seat's longitudinal acceleration (ISO 2631-1 6.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ax_wd_rms_mps2), NULL },
    { { "seat_ax_crest", "-", "seat crest ax", "crest factor of the seat's weighted ax, peak / r.m.s. (6.2.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ax_crest), NULL },
    { { "seat_ax_mtvv_mps2", "m/s^2", "seat MTVV ax", "maximum transient vibration value of ax: largest 1 s running r.m.s. (6.3.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ax_mtvv_mps2), NULL },
    { { "seat_ax_vdv_mps1p75", "m/s^1.75", "seat VDV ax", "vibration dose value of ax, (integral of a_w^4 dt)^(1/4) (6.3.2)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ax_vdv_mps1p75), NULL },
    { { "seat_ay_wd_rms_mps2", "m/s^2", "seat Wd RMS ay", "Wd-weighted r.m.s. of the seat's lateral acceleration (6.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ay_wd_rms_mps2), NULL },
    { { "seat_ay_crest", "-", "seat crest ay", "crest factor of the seat's weighted ay (6.2.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ay_crest), NULL },
    { { "seat_ay_mtvv_mps2", "m/s^2", "seat MTVV ay", "maximum transient vibration value of ay (6.3.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ay_mtvv_mps2), NULL },
    { { "seat_ay_vdv_mps1p75", "m/s^1.75", "seat VDV ay", "vibration dose value of ay (6.3.2)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_ay_vdv_mps1p75), NULL },
    { { "seat_az_wk_rms_mps2", "m/s^2", "seat Wk RMS az", "Wk-weighted r.m.s. of the seat's vertical acceleration (6.1)", -1, 0.01, 2, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_az_wk_rms_mps2), NULL },
    { { "seat_az_crest", "-", "seat crest az", "crest factor of the seat's weighted az (6.2.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_az_crest), NULL },
    { { "seat_az_mtvv_mps2", "m/s^2", "seat MTVV az", "maximum transient vibration value of az (6.3.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_az_mtvv_mps2), NULL },
    { { "seat_az_vdv_mps1p75", "m/s^1.75", "seat VDV az", "vibration dose value of az (6.3.2)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_az_vdv_mps1p75), NULL },
    { { "seat_roll_we_rms_radps2", "rad/s^2", "seat We RMS roll", "We-weighted r.m.s. of the roll acceleration (6.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_roll_we_rms_radps2), NULL },
    { { "seat_pitch_we_rms_radps2", "rad/s^2", "seat We RMS pitch", "We-weighted r.m.s. of the pitch acceleration (6.1)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_pitch_we_rms_radps2), NULL },
    { { "seat_yaw_we_rms_radps2", "rad/s^2", "seat We RMS yaw", "We-weighted r.m.s. of the yaw acceleration (6.1)", 0, 0, 0, 0, 1, 0 }, RM_SEAT, RM_REAL, F(seat_yaw_we_rms_radps2), NULL },
    { { "seat_av_health_mps2", "m/s^2", "seat health av", "vibration total value (6.5) with the health factors of 7.2.3: kx = ky = 1.4, kz = 1", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_av_health_mps2), NULL },
    { { "seat_av_comfort_mps2", "m/s^2", "seat comfort av", "vibration total value (6.5) with the seat-surface comfort factors of 8.2.3, rotations included", -1, 0.01, 3, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_av_comfort_mps2), NULL },
    { { "seat_crest_max", "-", "seat crest max", "largest crest factor of the six axes", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_REAL, F(seat_crest_max), NULL },
    { { "seat_crest_over_9", "", "seat crest over 9", "a crest factor exceeds 9 (6.2.1: read MTVV and VDV; null: no axes)", 0, 0, 0, 0, 0, 0 }, RM_SEAT, RM_FLAG_REAL, F(seat_crest_over_9), NULL },
    { { "ltr_max", "-", "peak LTR", "largest absolute load transfer ratio, (Fz_right - Fz_left) / (Fz_right + Fz_left) of the four tyres", -1, 1e-3, 0, 4, 1, 0 }, RM_HANDLING, RM_REAL, F(ltr_max), NULL },
    { { "ay_max_mps2", "m/s^2", "peak ay", "largest absolute lateral acceleration at the CG", 0, 0.01, 0, 8, 1, 0 }, RM_HANDLING, RM_REAL, F(ay_max_mps2), NULL },
    { { "yaw_rate_max_dps", "deg/s", "peak yaw rate", "largest absolute yaw rate", 0, 0.01, 0, 9, 1, 0 }, RM_HANDLING, RM_REAL, F(yaw_rate_max_dps), NULL },
    { { "two_wheel_lift", "", "two-wheel lift", "both wheels of one side lifted at once", -1, 0.5, 0, 3, 1, 0 }, RM_HANDLING, RM_FLAG, F(two_wheel_lift), NULL },
    { { "two_wheel_lift_height", "", "two wheels lifted 50.8 mm", "both wheels of one side at least lift_height_m up at once", -1, 0.5, 0, 0, 1, 0 }, RM_HANDLING, RM_FLAG, F(two_wheel_lift_height), NULL },
    { { "lift_time_s", "s", "lift time", "time with both wheels of one side lifted", -1, 0.01, 0, 0, 1, 0 }, RM_HANDLING, RM_REAL, F(lift_time_s), NULL },
    { { "stopping_distance_m", "m", "stopping distance", "path length from the brake application to the stop", -1, 0.01, 0, 10, 1, 0 }, RM_HANDLING, RM_REAL, F(stopping_distance_m), NULL },
    { { "mean_decel_mps2", "m/s^2", "mean deceleration", "mean fully developed deceleration between 0.8 and 0.1 of the braking speed (ECE R13 Annex 4)", +1, 0.01, 0, 11, 1, 0 }, RM_HANDLING, RM_REAL, F(mean_decel_mps2), NULL },
    { { "delta_sw_0p3g_deg", "deg", "steer at 0.3 g", "absolute handwheel angle where the lateral acceleration first reached 0.3 g (SIS)", 0, 0.01, 0, 6, 1, 0 }, RM_HANDLING, RM_REAL, F(delta_sw_0p3g_deg), NULL },
    { { "fishhook_amplitude_deg", "deg", "fishhook amplitude", "handwheel amplitude of the fishhook", 0, 0.01, 0, 7, 1, 0 }, RM_HANDLING, RM_REAL, F(fishhook_amplitude_deg), NULL },
    { { "fishhook_sis_delta_sw_0p3g_deg", "deg", "SIS steer at 0.3 g", "fishhook: the SIS pre-run's 0.3 g handwheel angle (null: none)", 0, 0, 0, 0, 1, 0 }, RM_HANDLING, RM_REAL, F(fishhook_sis_delta_sw_0p3g_deg), NULL },
    { { "tyre_out_of_range_s", "s", "tyre out of range", "time with a tyre input outside its .tir file's validity ranges", 0, 0.01, 0, 13, 1, 0 }, RM_HANDLING, RM_REAL, F(tyre_out_of_range_s), NULL },
    { { "wheel_slip_max", "-", "peak wheel slip", "largest absolute longitudinal slip of any wheel (above 1: a wheel spinning)", 0, 1e-3, 0, 14, 1, 0 }, RM_HANDLING, RM_REAL, F(wheel_slip_max), NULL },
    { { "rollover", "", "rollover", "the vehicle rolled over", -1, 0.5, 0, 1, 1, 0 }, RM_ROLLOVER, RM_FLAG, F(rollover), NULL },
    { { "rollover_time_s", "s", "rollover time", "time of the rollover (null: none)", +1, 0.01, 0, 2, 1, 0 }, RM_ROLLOVER, RM_REAL, 0, rollover_time },
    { { "events_total", "1", "events", "events found by the root functions (stops, lift-off, touch-down), also beyond the listed ones", 0, 0, 0, 0, 0, 0 }, RM_EVENTS, RM_INT, F(nevents), NULL },
    { { "steps", "1", "steps", "CVODE's internal steps", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(steps), NULL },
    { { "rhs_evals", "1", "RHS evaluations", "right-hand side evaluations", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(rhs_evals), NULL },
    { { "jac_evals", "1", "Jacobian evaluations", "Jacobian evaluations", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(jac_evals), NULL },
    { { "rhs_evals_jac", "1", "RHS for Jacobians", "right-hand sides spent on difference-quotient Jacobians", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(rhs_evals_jac), NULL },
    { { "err_test_fails", "1", "error test failures", "CVODE's local error test failures", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(err_test_fails), NULL },
    { { "nonlin_conv_fails", "1", "nonlinear failures", "CVODE's nonlinear solver convergence failures", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(nonlin_fails), NULL },
    { { "rows", "1", "rows", "output rows", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_LONG, F(rows), NULL },
    { { "sim_s", "s", "simulated time", "simulated time reached", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_REAL, F(sim_s), NULL },
    { { "fail_time_s", "s", "failure time", "time of a solver failure (null: none)", 0, 0, 0, 0, 0, 0 }, RM_SOLVER, RM_REAL, 0, fail_time },
    { { "critical_speed_kmh", "km/h", "critical speed", "lowest entrance speed that meets the criterion (batch --critical-speed's critical.csv)", +1, 0.01, 0, 0, 0, 1 }, RM_STUDY, RM_NONE, 0, NULL },
};

#define NMETRIC ((int)(sizeof table / sizeof table[0]))

const run_metric *run_metrics(int *n) {
    *n = NMETRIC;
    return table;
}

const run_metric *run_metric_find(const char *name) {
    for (int i = 0; name && i < NMETRIC; i++)
        if (!strcmp(table[i].pub.name, name)) return &table[i];
    return NULL;
}

double run_metric_value(const run_metric *r, const ih_summary *s) {
    if (r->get) return r->get(s);
    const char *p = (const char *)s + r->off;
    switch (r->type) {
    case RM_INT:
    case RM_FLAG: { int v; memcpy(&v, p, sizeof v); return v; }
    case RM_LONG: { long v; memcpy(&v, p, sizeof v); return (double)v; }
    case RM_REAL:
    case RM_FLAG_REAL: { double v; memcpy(&v, p, sizeof v); return v; }
    default: return NAN;
    }
}

int ih_metric_count(void) { return NMETRIC; }

const ih_metric *ih_metric_info(int i) { return i >= 0 && i < NMETRIC ? &table[i].pub : NULL; }

size_t ih_summary_size(void) { return sizeof(ih_summary); }

ih_status ih_result_get(const ih_summary *s, const char *name, double *v) {
    if (!s || !name || !v) { ih_set_error("ih_result_get: a NULL argument"); return IH_ERR_INPUT; }
    if (s->size != sizeof *s) {
        ih_set_error("ih_result_get: summary size %zu, this library's is %zu (built against another ihsim.h?)", s->size, sizeof *s);
        return IH_ERR_INPUT;
    }
    const run_metric *r = run_metric_find(name);
    if (!r) {
        ih_set_error("ih_result_get: no metric '%.60s' (valid: the %d names of ih_metric_info(0 .. ih_metric_count() - 1), "
                     "listed in docs/FILES.md, summary.json)", name, NMETRIC);
        return IH_ERR_INPUT;
    }
    if (r->pub.study) {
        ih_set_error("ih_result_get: '%s' is a study's result (batch --critical-speed, critical.csv), not a run's", name);
        return IH_ERR_INPUT;
    }
    *v = r->pub.handling_only && s->model != IH_MODEL_HANDLING ? NAN : run_metric_value(r, s);
    return IH_OK;
}
