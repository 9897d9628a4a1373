/* The public definitions (ihsim.h: pointers and counts) and the engine's (core/defs.h: fixed
 * arrays) turned into each other at the API's edge.
 * Invariants: *_in only reads the public definition and either fills the whole engine definition
 * or returns IH_ERR_INPUT naming the function, the field, its value and the valid range; *_out
 * puts every string and array of one definition into one malloc'd block (alloc), so that
 * ih_*_def_release frees exactly what the library allocated. Every field of a def_* struct is
 * named here (python/tests/test_abi.py checks that against core/defs.h). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "io/defs_public.h"

/* ---------------------------------------------------------------- public -> engine */

/* A string of at most cap - 1 bytes into dst (NULL: ""). */
static ih_status str_in(const char *fn, const char *field, const char *s, char *dst, size_t cap) {
    if (!s) s = "";
    size_t n = strlen(s);
    if (n >= cap) {
        ih_set_error("%s: %s is %zu bytes long (valid: at most %zu)", fn, field, n, cap - 1);
        return IH_ERR_INPUT;
    }
    memcpy(dst, s, n + 1);
    return IH_OK;
}

/* A count n (field) of an array p (named arr): in [lo, hi] (or 0 when zero_ok), and p not NULL
 * when n > 0. */
static ih_status count_in(const char *fn, const char *field, int n, const char *arr, const void *p, int lo, int hi,
                          int zero_ok) {
    if ((n < lo || n > hi) && !(zero_ok && n == 0)) {
        if (lo == hi)
            ih_set_error("%s: %s is %d (valid: %s%d, the count this library models)", fn, field, n, zero_ok ? "0 or " : "", lo);
        else
            ih_set_error("%s: %s is %d (valid: %d to %d)", fn, field, n, zero_ok ? 0 : lo, hi);
        return IH_ERR_INPUT;
    }
    if (n > 0 && !p) { ih_set_error("%s: %s is %d but %s is NULL", fn, field, n, arr); return IH_ERR_INPUT; }
    return IH_OK;
}

static ih_status design_in(const char *fn, const ih_design_def *p, def_design *o) {
    o->present = p->present;
    o->p0_Pa = p->p0_Pa;
    o->area_ratio = p->area_ratio;
    o->f_bounce_Hz = p->f_bounce_Hz;
    o->lf_m = p->lf_m;
    o->lr_m = p->lr_m;
    o->zeta_crack = p->zeta_crack;
    o->zeta_open = p->zeta_open;
    o->v_crack_mps = p->v_crack_mps;
    o->v_open_mps = p->v_open_mps;
    o->dead_length_m = p->dead_length_m;
    o->gas3_length_m = p->gas3_length_m;
    o->oil_pipe_d_m = p->oil_pipe_d_m;
    o->gas_pipe_d_m = p->gas_pipe_d_m;
    /* the per-axle targets come with [design] and only with it */
    ih_status st = IH_OK;
    if (p->present)
        st = count_in(fn, "suspension.design.naxle", p->naxle, "suspension.design.m_corner_kg", p->m_corner_kg, 2, IH_MAX_AXLE, 0);
    else if (p->naxle != 0) {
        ih_set_error("%s: suspension.design.naxle is %d (valid: 0 while design.present is 0)", fn, p->naxle);
        st = IH_ERR_INPUT;
    }
    if (st == IH_OK && p->naxle && !p->ts_m) { ih_set_error("%s: suspension.design.naxle is %d but suspension.design.ts_m is NULL", fn, p->naxle); st = IH_ERR_INPUT; }
    o->naxle = st == IH_OK ? p->naxle : 0;
    for (int a = 0; st == IH_OK && a < p->naxle; a++) {
        o->m_corner_kg[a] = p->m_corner_kg[a];
        o->ts_m[a] = p->ts_m[a];
    }
    if (st == IH_OK) st = str_in(fn, "suspension.design.bar_match", p->bar_match, o->bar_match, sizeof o->bar_match);
    if (st == IH_OK) st = str_in(fn, "suspension.design.note", p->note, o->note, sizeof o->note);
    return st;
}

ih_status defs_suspension_in(const char *fn, const ih_suspension_def *p, def_suspension *o) {
    if (ih_check_size(fn, "suspension->size", p->size, sizeof *p) != IH_OK) return IH_ERR_INPUT;
    memset(o, 0, sizeof *o);
    ih_status st = str_in(fn, "suspension.name", p->name, o->name, sizeof o->name);
    if (st == IH_OK) st = str_in(fn, "suspension.path", p->path, o->path, sizeof o->path);
    if (st == IH_OK) st = design_in(fn, &p->design, &o->design);
    if (st == IH_OK) st = count_in(fn, "suspension.nstrut", p->nstrut, "suspension.strut", p->strut, 4, IH_MAX_STATION, 0);
    if (st == IH_OK && p->nstrut % 2) {
        ih_set_error("%s: suspension.nstrut is %d (valid: even, two struts per axle: 4 to %d)", fn, p->nstrut, IH_MAX_STATION);
        st = IH_ERR_INPUT;
    }
    if (st == IH_OK) st = count_in(fn, "suspension.npipe", p->npipe, "suspension.pipe", p->pipe, 0, IH_MAX_PIPES, 0);
    if (st == IH_OK) st = count_in(fn, "suspension.naxle", p->naxle, "suspension.bar_Nm_per_rad", p->bar_Nm_per_rad, p->nstrut / 2, p->nstrut / 2, 1);
    if (st != IH_OK) return st;
    o->vpi = p->vpi;
    o->nstrut = p->nstrut;
    for (int c = 0; c < p->nstrut; c++) o->strut[c] = p->strut[c];
    o->npipe = p->npipe;
    for (int k = 0; k < p->npipe; k++) o->pipe[k] = p->pipe[k];
    for (int a = 0; a < p->naxle; a++) o->bar_Nm_per_rad[a] = p->bar_Nm_per_rad[a];
    o->fluid = p->fluid;
    return IH_OK;
}

static ih_status axle_in(const char *fn, int a, const ih_axle_def *p, def_axle *o) {
    o->unsprung_kg = p->unsprung_kg;
    o->track_m = p->track_m;
    o->strut_half_m = p->strut_half_m;
    o->roll_centre_m = p->roll_centre_m;
    o->tyre_k_N_per_m = p->tyre_k_N_per_m;
    o->tyre_c_Ns_per_m = p->tyre_c_Ns_per_m;
    o->tyre_radius_m = p->tyre_radius_m;
    o->tyres_per_wheel = p->tyres_per_wheel;
    o->wheel_inertia_kg_m2 = p->wheel_inertia_kg_m2;
    o->relax_long_m = p->relax_long_m;
    o->relax_lat_m = p->relax_lat_m;
    o->brake_gain_Nm_per_Pa = p->brake_gain_Nm_per_Pa;
    o->tyre_limits = p->tyre_limits;
    o->x_m = p->x_m;
    o->steering_ratio = p->steering_ratio;
    o->drive_share = p->drive_share;
    char field[48];
    snprintf(field, sizeof field, "vehicle.axle[%d].tyre_file", a);
    return str_in(fn, field, p->tyre_file, o->tyre_file, sizeof o->tyre_file);
}

ih_status defs_vehicle_in(const char *fn, const ih_vehicle_def *p, def_vehicle *o) {
    if (ih_check_size(fn, "vehicle->size", p->size, sizeof *p) != IH_OK) return IH_ERR_INPUT;
    memset(o, 0, sizeof *o);
    ih_status st = str_in(fn, "vehicle.name", p->name, o->name, sizeof o->name);
    if (st == IH_OK) st = str_in(fn, "vehicle.path", p->path, o->path, sizeof o->path);
    if (st == IH_OK) st = count_in(fn, "vehicle.naxle", p->naxle, "vehicle.axle", p->axle, 2, IH_MAX_AXLE, 0);
    for (int a = 0; st == IH_OK && a < p->naxle; a++) st = axle_in(fn, a, &p->axle[a], &o->axle[a]);
    if (st != IH_OK) return st;
    o->naxle = p->naxle;
    o->mass_kg = p->mass_kg;
    o->Ixx_kg_m2 = p->Ixx_kg_m2;
    o->Iyy_kg_m2 = p->Iyy_kg_m2;
    o->Izz_kg_m2 = p->Izz_kg_m2;
    o->cg_height_m = p->cg_height_m;
    o->cg_lateral_m = p->cg_lateral_m;
    o->lf_m = p->lf_m;
    o->lr_m = p->lr_m;
    o->pitch_centre_m = p->pitch_centre_m;
    o->steering_ratio = p->steering_ratio;
    o->brake_lag_s = p->brake_lag_s;
    o->drive_axle = p->drive_axle;
    if (o->naxle > 2) { /* the numbered form: lf_m and lr_m follow from the outer axles' positions */
        o->lf_m = o->axle[0].x_m;
        o->lr_m = -o->axle[o->naxle - 1].x_m;
    }
    return IH_OK;
}

static ih_status road_in(const char *fn, const ih_road_def *p, def_road *o) {
    ih_status st = count_in(fn, "scenario.road.nbump", p->nbump, "scenario.road.bump", p->bump, 0, IH_MAX_BUMPS, 0);
    if (st == IH_OK) st = str_in(fn, "scenario.road.csv_path", p->csv_path, o->csv_path, sizeof o->csv_path);
    if (st != IH_OK) return st;
    o->nbump = p->nbump;
    for (int k = 0; k < p->nbump; k++) o->bump[k] = p->bump[k];
    o->csv_scale = p->csv_scale;
    o->random_class = p->random_class;
    o->random_length_m = p->random_length_m;
    o->random_seed = p->random_seed;
    o->random_same_tracks = p->random_same_tracks;
    o->random_taper_m = p->random_taper_m;
    o->interpolation = p->interpolation;
    return IH_OK;
}

static ih_status steer_in(const char *fn, const ih_steer_def *p, def_steer *o) {
    ih_status st = count_in(fn, "scenario.steer.ntable", p->ntable, "scenario.steer.table_t", p->table_t, 0, IH_MAX_TABLE, 0);
    if (st == IH_OK && p->ntable && !p->table_deg) { ih_set_error("%s: scenario.steer.ntable is %d but scenario.steer.table_deg is NULL", fn, p->ntable); st = IH_ERR_INPUT; }
    if (st == IH_OK) st = str_in(fn, "scenario.steer.csv_path", p->csv_path, o->csv_path, sizeof o->csv_path);
    if (st != IH_OK) return st;
    o->kind = p->kind;
    o->start_s = p->start_s;
    o->rate_dps = p->rate_dps;
    o->amplitude_deg = p->amplitude_deg;
    o->right_first = p->right_first;
    o->dwell_fixed = p->dwell_fixed;
    o->dwell_s = p->dwell_s;
    o->roll_rate_dps = p->roll_rate_dps;
    o->hold_s = p->hold_s;
    o->sis_speed_mps = p->sis_speed_mps;
    o->ntable = p->ntable;
    for (int k = 0; k < p->ntable; k++) { o->table_t[k] = p->table_t[k]; o->table_deg[k] = p->table_deg[k]; }
    return IH_OK;
}

ih_status defs_scenario_in(const char *fn, const ih_scenario_def *p, def_scenario *o) {
    if (ih_check_size(fn, "scenario->size", p->size, sizeof *p) != IH_OK) return IH_ERR_INPUT;
    memset(o, 0, sizeof *o);
    ih_status st = str_in(fn, "scenario.name", p->name, o->name, sizeof o->name);
    if (st == IH_OK) st = str_in(fn, "scenario.path", p->path, o->path, sizeof o->path);
    if (st == IH_OK) st = str_in(fn, "scenario.vehicle_path", p->vehicle_path, o->vehicle_path, sizeof o->vehicle_path);
    if (st == IH_OK) st = str_in(fn, "scenario.suspension_path", p->suspension_path, o->suspension_path, sizeof o->suspension_path);
    if (st == IH_OK) st = road_in(fn, &p->road, &o->road);
    if (st == IH_OK) st = steer_in(fn, &p->steer, &o->steer);
    if (st != IH_OK) return st;
    o->duration_s = p->duration_s;
    o->speed_mps = p->speed_mps;
    o->output_step_s = p->output_step_s;
    o->output_trace = p->output_trace;
    o->solver = p->solver;
    o->model = p->model;
    o->friction = p->friction;
    o->brake = p->brake;
    o->speed = p->speed;
    o->rollover_deg = p->rollover_deg;
    o->stopped_mps = p->stopped_mps;
    o->lift_height_m = p->lift_height_m;
    o->seat_x_m = p->seat_x_m;
    o->seat_y_m = p->seat_y_m;
    o->seat_z_m = p->seat_z_m;
    o->oil_temperature_C = p->oil_temperature_C;
    return IH_OK;
}

/* ---------------------------------------------------------------- engine -> public */

/* One block for a definition's parts, filled in two passes over the same code: the first (base
 * NULL) measures, the second hands out aligned pieces of the allocation. The block begins with
 * its length (BLK_HEAD bytes), so that a release knows which pointers lie in it. */
typedef struct { char *base; size_t used; } blk;
#define BLK_HEAD 16

static void *take(blk *b, size_t n) {
    size_t at = (b->used + 15) & ~(size_t)15;
    b->used = at + n;
    return b->base ? b->base + at : NULL;
}

static char *str_out(blk *b, const char *s) {
    size_t n = strlen(s) + 1;
    char *d = take(b, n);
    if (d) memcpy(d, s, n);
    return d;
}

static void *arr_out(blk *b, const void *src, size_t n) {
    void *d = take(b, n ? n : 1);
    if (d && n) memcpy(d, src, n);
    return d;
}

/* Run fill twice (measure, then write) and leave the block in *alloc; IH_ERR_IO out of memory. */
static ih_status two_pass(void (*fill)(const void *, void *, blk *), const void *in, void *out, void **alloc) {
    blk b = { NULL, BLK_HEAD };
    fill(in, out, &b);
    size_t total = b.used;
    b.base = malloc(total);
    if (!b.base) { ih_set_error("out of memory"); return IH_ERR_IO; }
    memcpy(b.base, &total, sizeof total);
    b.used = BLK_HEAD;
    fill(in, out, &b);
    *alloc = b.base;
    return IH_OK;
}

static void design_out(const def_design *d, ih_design_def *o, blk *b) {
    o->present = d->present;
    o->p0_Pa = d->p0_Pa;
    o->area_ratio = d->area_ratio;
    o->f_bounce_Hz = d->f_bounce_Hz;
    o->naxle = d->present ? d->naxle : 0;
    o->m_corner_kg = d->present ? arr_out(b, d->m_corner_kg, d->naxle * sizeof *d->m_corner_kg) : NULL;
    o->ts_m = d->present ? arr_out(b, d->ts_m, d->naxle * sizeof *d->ts_m) : NULL;
    o->lf_m = d->lf_m;
    o->lr_m = d->lr_m;
    o->zeta_crack = d->zeta_crack;
    o->zeta_open = d->zeta_open;
    o->v_crack_mps = d->v_crack_mps;
    o->v_open_mps = d->v_open_mps;
    o->dead_length_m = d->dead_length_m;
    o->gas3_length_m = d->gas3_length_m;
    o->oil_pipe_d_m = d->oil_pipe_d_m;
    o->gas_pipe_d_m = d->gas_pipe_d_m;
    o->bar_match = str_out(b, d->bar_match);
    o->note = str_out(b, d->note);
}

static void suspension_fill(const void *in, void *out, blk *b) {
    const def_suspension *d = in;
    ih_suspension_def *o = out;
    o->name = str_out(b, d->name);
    o->path = str_out(b, d->path);
    design_out(&d->design, &o->design, b);
    o->vpi = d->vpi;
    o->nstrut = d->nstrut;
    o->strut = arr_out(b, d->strut, sizeof *d->strut * (size_t)d->nstrut);
    o->npipe = d->npipe;
    o->pipe = arr_out(b, d->pipe, sizeof *d->pipe * (size_t)d->npipe);
    o->naxle = d->nstrut / 2;
    o->bar_Nm_per_rad = arr_out(b, d->bar_Nm_per_rad, sizeof *d->bar_Nm_per_rad * (size_t)(d->nstrut / 2));
    o->fluid = d->fluid;
}

ih_status defs_suspension_out(const def_suspension *d, ih_suspension_def *o) {
    memset(o, 0, sizeof *o);
    o->size = sizeof *o;
    return two_pass(suspension_fill, d, o, &o->alloc);
}

static void axle_out(const def_axle *d, ih_axle_def *o, blk *b) {
    o->unsprung_kg = d->unsprung_kg;
    o->track_m = d->track_m;
    o->strut_half_m = d->strut_half_m;
    o->roll_centre_m = d->roll_centre_m;
    o->tyre_k_N_per_m = d->tyre_k_N_per_m;
    o->tyre_c_Ns_per_m = d->tyre_c_Ns_per_m;
    o->tyre_radius_m = d->tyre_radius_m;
    o->tyre_file = str_out(b, d->tyre_file);
    o->tyres_per_wheel = d->tyres_per_wheel;
    o->wheel_inertia_kg_m2 = d->wheel_inertia_kg_m2;
    o->relax_long_m = d->relax_long_m;
    o->x_m = d->x_m;
    o->steering_ratio = d->steering_ratio;
    o->drive_share = d->drive_share;
    o->relax_lat_m = d->relax_lat_m;
    o->brake_gain_Nm_per_Pa = d->brake_gain_Nm_per_Pa;
    o->tyre_limits = d->tyre_limits;
}

static void vehicle_fill(const void *in, void *out, blk *b) {
    const def_vehicle *d = in;
    ih_vehicle_def *o = out;
    o->name = str_out(b, d->name);
    o->path = str_out(b, d->path);
    o->mass_kg = d->mass_kg;
    o->Ixx_kg_m2 = d->Ixx_kg_m2;
    o->Iyy_kg_m2 = d->Iyy_kg_m2;
    o->Izz_kg_m2 = d->Izz_kg_m2;
    o->cg_height_m = d->cg_height_m;
    o->cg_lateral_m = d->cg_lateral_m;
    o->lf_m = d->lf_m;
    o->lr_m = d->lr_m;
    o->pitch_centre_m = d->pitch_centre_m;
    o->steering_ratio = d->steering_ratio;
    o->brake_lag_s = d->brake_lag_s;
    o->drive_axle = d->drive_axle;
    o->naxle = d->naxle;
    ih_axle_def *ax = take(b, (size_t)d->naxle * sizeof *ax);
    o->axle = ax;
    ih_axle_def scratch;
    for (int a = 0; a < d->naxle; a++) axle_out(&d->axle[a], ax ? &ax[a] : &scratch, b);
}

ih_status defs_vehicle_out(const def_vehicle *d, ih_vehicle_def *o) {
    memset(o, 0, sizeof *o);
    o->size = sizeof *o;
    return two_pass(vehicle_fill, d, o, &o->alloc);
}

static void road_out(const def_road *d, ih_road_def *o, blk *b) {
    o->nbump = d->nbump;
    o->bump = arr_out(b, d->bump, sizeof *d->bump * (size_t)d->nbump);
    o->csv_path = str_out(b, d->csv_path);
    o->csv_scale = d->csv_scale;
    o->random_class = d->random_class;
    o->random_length_m = d->random_length_m;
    o->random_seed = d->random_seed;
    o->random_same_tracks = d->random_same_tracks;
    o->random_taper_m = d->random_taper_m;
    o->interpolation = d->interpolation;
}

static void steer_out(const def_steer *d, ih_steer_def *o, blk *b) {
    o->kind = d->kind;
    o->start_s = d->start_s;
    o->rate_dps = d->rate_dps;
    o->amplitude_deg = d->amplitude_deg;
    o->right_first = d->right_first;
    o->dwell_fixed = d->dwell_fixed;
    o->dwell_s = d->dwell_s;
    o->roll_rate_dps = d->roll_rate_dps;
    o->hold_s = d->hold_s;
    o->sis_speed_mps = d->sis_speed_mps;
    o->ntable = d->ntable;
    o->table_t = arr_out(b, d->table_t, sizeof *d->table_t * (size_t)d->ntable);
    o->table_deg = arr_out(b, d->table_deg, sizeof *d->table_deg * (size_t)d->ntable);
    o->csv_path = str_out(b, d->csv_path);
}

static void scenario_fill(const void *in, void *out, blk *b) {
    const def_scenario *d = in;
    ih_scenario_def *o = out;
    o->name = str_out(b, d->name);
    o->path = str_out(b, d->path);
    o->vehicle_path = str_out(b, d->vehicle_path);
    o->suspension_path = str_out(b, d->suspension_path);
    o->duration_s = d->duration_s;
    o->speed_mps = d->speed_mps;
    o->output_step_s = d->output_step_s;
    o->output_trace = d->output_trace;
    road_out(&d->road, &o->road, b);
    o->solver = d->solver;
    o->model = d->model;
    o->friction = d->friction;
    steer_out(&d->steer, &o->steer, b);
    o->brake = d->brake;
    o->speed = d->speed;
    o->rollover_deg = d->rollover_deg;
    o->stopped_mps = d->stopped_mps;
    o->lift_height_m = d->lift_height_m;
    o->seat_x_m = d->seat_x_m;
    o->seat_y_m = d->seat_y_m;
    o->seat_z_m = d->seat_z_m;
    o->oil_temperature_C = d->oil_temperature_C;
}

ih_status defs_scenario_out(const def_scenario *d, ih_scenario_def *o) {
    memset(o, 0, sizeof *o);
    o->size = sizeof *o;
    return two_pass(scenario_fill, d, o, &o->alloc);
}

/* ---------------------------------------------------------------- defaults */

const char *ih_station_name(int naxle, int i) {
    static const char *const numbered[IH_MAX_STATION] = { "1l", "1r", "2l", "2r", "3l", "3r", "4l", "4r", "5l", "5r", "6l", "6r" };
    if (naxle < 2 || naxle > IH_MAX_AXLE || i < 0 || i >= 2 * naxle) return NULL;
    return naxle == 2 ? ih_corner_name[i] : numbered[i];
}

/* The public defaults are the engine's scalars with no parts: the fills' measuring pass writes
 * every scalar and leaves every pointer NULL; the counts are then 0. */
ih_axle_def ih_axle_default_def(void) {
    def_vehicle d = def_vehicle_default();
    ih_axle_def o;
    memset(&o, 0, sizeof o);
    blk b = { NULL, BLK_HEAD };
    axle_out(&d.axle[0], &o, &b);
    return o;
}

ih_suspension_def ih_suspension_default_def(void) {
    def_suspension d = def_suspension_default();
    ih_suspension_def o;
    memset(&o, 0, sizeof o);
    blk b = { NULL, BLK_HEAD };
    suspension_fill(&d, &o, &b);
    o.size = sizeof o;
    o.nstrut = o.npipe = o.naxle = o.design.naxle = 0;
    return o;
}

ih_vehicle_def ih_vehicle_default_def(void) {
    def_vehicle d = def_vehicle_default();
    ih_vehicle_def o;
    memset(&o, 0, sizeof o);
    blk b = { NULL, BLK_HEAD };
    vehicle_fill(&d, &o, &b);
    o.size = sizeof o;
    o.naxle = 0;
    return o;
}

ih_scenario_def ih_scenario_default_def(void) {
    def_scenario d = def_scenario_default();
    ih_scenario_def o;
    memset(&o, 0, sizeof o);
    blk b = { NULL, BLK_HEAD };
    scenario_fill(&d, &o, &b);
    o.size = sizeof o;
    o.road.nbump = o.steer.ntable = 0;
    return o;
}

/* ---------------------------------------------------------------- release */

/* Does p point into the library's block alloc? */
static int in_block(const void *alloc, const void *p) {
    size_t total;
    memcpy(&total, alloc, sizeof total);
    return p && (uintptr_t)p >= (uintptr_t)alloc && (uintptr_t)p < (uintptr_t)alloc + total;
}

/* The string or array field f of a definition with block a: NULL when it lies in the block. */
#define DROP(a, f) do { if (in_block((a), (f))) (f) = NULL; } while (0)
#define DROP_N(a, f, n) do { if (in_block((a), (f))) { (f) = NULL; (n) = 0; } } while (0)

void ih_suspension_def_release(ih_suspension_def *d) {
    if (!d || !d->alloc) return;
    void *a = d->alloc;
    DROP(a, d->name);
    DROP(a, d->path);
    DROP(a, d->design.bar_match);
    DROP(a, d->design.note);
    if (in_block(a, d->design.m_corner_kg) || in_block(a, d->design.ts_m)) {
        if (in_block(a, d->design.m_corner_kg)) d->design.m_corner_kg = NULL;
        if (in_block(a, d->design.ts_m)) d->design.ts_m = NULL;
        if (!d->design.m_corner_kg || !d->design.ts_m) d->design.naxle = 0;
    }
    DROP_N(a, d->strut, d->nstrut);
    DROP_N(a, d->pipe, d->npipe);
    DROP_N(a, d->bar_Nm_per_rad, d->naxle);
    d->alloc = NULL;
    free(a);
}

void ih_vehicle_def_release(ih_vehicle_def *d) {
    if (!d || !d->alloc) return;
    void *a = d->alloc;
    DROP(a, d->name);
    DROP(a, d->path);
    if (in_block(a, d->axle)) { d->axle = NULL; d->naxle = 0; }
    else /* the caller's axles may still name the library's tyre files */
        for (int i = 0; d->axle && i < d->naxle; i++) DROP(a, d->axle[i].tyre_file);
    d->alloc = NULL;
    free(a);
}

void ih_scenario_def_release(ih_scenario_def *d) {
    if (!d || !d->alloc) return;
    void *a = d->alloc;
    DROP(a, d->name);
    DROP(a, d->path);
    DROP(a, d->vehicle_path);
    DROP(a, d->suspension_path);
    DROP_N(a, d->road.bump, d->road.nbump);
    DROP(a, d->road.csv_path);
    if (in_block(a, d->steer.table_t) || in_block(a, d->steer.table_deg)) {
        if (in_block(a, d->steer.table_t)) d->steer.table_t = NULL;
        if (in_block(a, d->steer.table_deg)) d->steer.table_deg = NULL;
        if (!d->steer.table_t || !d->steer.table_deg) d->steer.ntable = 0;
    }
    DROP(a, d->steer.csv_path);
    d->alloc = NULL;
    free(a);
}

/* ih_*_def_copy: src into the engine's definition (checked) and out again into a new block. */
#define DEF_COPY(kind)                                                                                           \
    ih_status ih_##kind##_def_copy(const ih_##kind##_def *src, ih_##kind##_def *dst) {                           \
        if (!src || !dst) { ih_set_error("ih_" #kind "_def_copy: %s is NULL", src ? "dst" : "src"); return IH_ERR_INPUT; } \
        def_##kind *e = malloc(sizeof *e);                                                                       \
        if (!e) { ih_set_error("out of memory"); return IH_ERR_IO; }                                            \
        void *old = src == dst ? dst->alloc : NULL; /* a copy onto itself replaces its own block */             \
        ih_status st = defs_##kind##_in("ih_" #kind "_def_copy", src, e);                                       \
        if (st == IH_OK) st = defs_##kind##_out(e, dst);                                                        \
        if (st == IH_OK) free(old);                                                                             \
        free(e);                                                                                                \
        return st;                                                                                              \
    }
DEF_COPY(suspension)
DEF_COPY(vehicle)
DEF_COPY(scenario)
