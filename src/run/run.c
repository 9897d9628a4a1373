/* The public run API: models (definitions loaded from files or texts, changed key by key) and runs
 * (load -> trim -> integrate -> finish), the fishhook's SIS pre-run, and the one-call ih_run.
 * Invariants: no function-static state, so models and runs are independent objects (two runs in
 * two threads give what one after the other gives); a model is always valid (a failed change is
 * undone); outputs are committed as a pair (io_run_*) or not at all; nothing here calls exit. */
#include <cvode/cvode.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "io/defs_public.h"
#include "io/model_files.h"
#include "core/text.h"
#include "core/xxh64.h"
#include "run/run_internal.h"
#include "core/sun_compat.h"

#define MODEL_MAX_SETS 256

struct ih_model {
    char scn_name[IH_PATH_MAX];          /* the scenario's path, or its name beside base_dir */
    char *scn_text, *veh_text, *susp_text; /* NULL: read the files */
    char *sets[MODEL_MAX_SETS];
    int nset;
    def_scenario scn;
    def_vehicle veh;
    def_suspension susp;
    /* the same three as public definitions (ih_model_scenario ...), rebuilt from them on every
     * (re)load: views, never read by the engine. Their blocks are kept in views_blk and their own
     * alloc is NULL, so that a caller's ih_*_def_release of a view (or of a copy by value) frees
     * nothing of the model's. */
    ih_scenario_def pub_scn;
    ih_vehicle_def pub_veh;
    ih_suspension_def pub_susp;
    void *views_blk[3];
    unsigned long long fingerprint;
};

static void views_release(ih_model *m) {
    for (int i = 0; i < 3; i++) free(m->views_blk[i]);
    memset(m->views_blk, 0, sizeof m->views_blk);
}

/* The public views of the model's definitions, replacing the old ones only when all three are
 * built (a failed rebuild leaves the model as it was). */
static ih_status views_build(ih_model *m) {
    ih_scenario_def c;
    ih_vehicle_def v;
    ih_suspension_def s;
    ih_status st = defs_scenario_out(&m->scn, &c);
    if (st != IH_OK) return st;
    if ((st = defs_vehicle_out(&m->veh, &v)) != IH_OK) { ih_scenario_def_release(&c); return st; }
    if ((st = defs_suspension_out(&m->susp, &s)) != IH_OK) { ih_scenario_def_release(&c); ih_vehicle_def_release(&v); return st; }
    views_release(m);
    m->views_blk[0] = c.alloc, m->views_blk[1] = v.alloc, m->views_blk[2] = s.alloc;
    c.alloc = v.alloc = s.alloc = NULL;
    m->pub_scn = c, m->pub_veh = v, m->pub_susp = s;
    return IH_OK;
}

/* ---------------------------------------------------------------- fingerprint */

static unsigned long long fingerprint(const ih_model *m) {
    unsigned long long h = core_fnv(CORE_FNV_START, IH_VERSION, sizeof IH_VERSION);
    for (int i = 0; i < m->nset; i++) h = core_fnv(h, m->sets[i], strlen(m->sets[i]) + 1);
    h = m->scn_text ? core_fnv(h, m->scn_text, strlen(m->scn_text) + 1) : core_fnv_file(h, m->scn_name);
    h = m->veh_text ? core_fnv(h, m->veh_text, strlen(m->veh_text) + 1) : core_fnv_file(h, m->scn.vehicle_path);
    h = m->susp_text ? core_fnv(h, m->susp_text, strlen(m->susp_text) + 1) : core_fnv_file(h, m->scn.suspension_path);
    h = core_fnv_file(core_fnv_file(h, m->scn.road.csv_path), m->scn.steer.csv_path);
    for (int a = 0; a < m->veh.naxle; a++) h = core_fnv_file(h, m->veh.axle[a].tyre_file);
    return h;
}

/* ---------------------------------------------------------------- models */

/* Every --set names section.key of one of the three file kinds. */
static ih_status check_sets(const char *const *ov, int nov) {
    for (int i = 0; i < nov; i++) {
        const char *eq = strchr(ov[i], '='), *dot = NULL;
        for (const char *c = ov[i]; eq && c < eq; c++)
            if (*c == '.') dot = c;
        char sec[64] = "";
        if (eq && dot && dot < eq && dot - ov[i] < 64) snprintf(sec, sizeof sec, "%.*s", (int)(dot - ov[i]), ov[i]);
        if (!eq || !sec[0] || !(ihini_find_section(&ih_scenario_schema, sec) || ihini_find_section(&ih_vehicle_schema, sec) ||
                                ihini_find_section(&ih_suspension_schema, sec))) {
            char eb[CORE_ECHO_LEN];
            ih_set_error("--set: '%s' does not name section.key=value of a scenario, vehicle or suspension file", core_echo(ov[i], eb, sizeof eb));
            return IH_ERR_INPUT;
        }
    }
    return IH_OK;
}

/* (Re)load the three definitions from the texts or files with the model's overrides. */
static ih_status reload(ih_model *m) {
    const char *const *ov = (const char *const *)m->sets;
    ih_status st = check_sets(ov, m->nset);
    int given = m->veh_text && m->susp_text;
    if (st == IH_OK) st = ih_scenario_load_src(m->scn_name, m->scn_text, given, ov, m->nset, &m->scn);
    if (st != IH_OK) return st;
    if (given) { /* the texts stand beside the scenario (relative paths resolve against its folder),
                  * each named for what it is in messages */
        const char *slash = strrchr(m->scn_name, '/');
        int dl = slash ? (int)(slash - m->scn_name) : 1;
        const char *dir = slash ? m->scn_name : ".";
        snprintf(m->scn.vehicle_path, sizeof m->scn.vehicle_path, "%.*s/(vehicle text)", dl, dir);
        snprintf(m->scn.suspension_path, sizeof m->scn.suspension_path, "%.*s/(suspension text)", dl, dir);
    }
    st = ih_vehicle_load_src(m->scn.vehicle_path, m->veh_text, ov, m->nset, &m->veh);
    if (st == IH_OK) st = ih_suspension_load_src(m->scn.suspension_path, m->susp_text, ov, m->nset, &m->susp);
    if (st == IH_OK) m->fingerprint = fingerprint(m);
    return st;
}

/* reload, then the views; on an error the definitions may be half-loaded (callers undo). */
static ih_status reload_all(ih_model *m) {
    ih_status st = reload(m);
    return st == IH_OK ? views_build(m) : st;
}

static char *dup_or_null(const char *s) { return s ? strdup(s) : NULL; }

void ih_model_free(ih_model *m) {
    if (!m) return;
    free(m->scn_text);
    free(m->veh_text);
    free(m->susp_text);
    for (int i = 0; i < m->nset; i++) free(m->sets[i]);
    views_release(m);
    free(m);
}

/* The key of an assignment "section.key=value": its length up to '=' (0 without one). */
static size_t key_len(const char *a) {
    const char *eq = strchr(a, '=');
    return eq ? (size_t)(eq - a) : 0;
}

/* Keys that name files: a model loaded from texts has no files to switch to. */
static int is_path_key(const char *a) {
    static const char *const keys[] = { "scenario.vehicle=", "scenario.suspension=", "road.csv_file=", "steer.csv_file=",
                                        "axle.front.tyre_file=", "axle.rear.tyre_file=" };
    for (size_t i = 0; i < sizeof keys / sizeof *keys; i++)
        if (!strncmp(a, keys[i], strlen(keys[i]))) return 1;
    return 0;
}

/* Add an assignment; a later one of the same key replaces the earlier (so a loop that sets one
 * key again and again never fills the list). */
static ih_status add_set(ih_model *m, const char *a) {
    if (!a) { ih_set_error("an override is NULL"); return IH_ERR_INPUT; }
    char *d = strdup(a);
    if (!d) { ih_set_error("out of memory"); return IH_ERR_IO; }
    size_t k = key_len(a);
    for (int i = 0; k && i < m->nset; i++)
        if (key_len(m->sets[i]) == k && !strncmp(m->sets[i], a, k)) {
            free(m->sets[i]);
            memmove(&m->sets[i], &m->sets[i + 1], sizeof *m->sets * (size_t)(m->nset - i - 1));
            m->nset--;
            break;
        }
    if (m->nset == MODEL_MAX_SETS) { free(d); ih_set_error("at most %d different keys changed in a model", MODEL_MAX_SETS); return IH_ERR_INPUT; }
    m->sets[m->nset++] = d;
    return IH_OK;
}

static ih_status add_sets(ih_model *m, const char *const *ov, int nov) {
    if (nov < 0 || (nov > 0 && !ov)) { ih_set_error("overrides: NULL list or a negative count"); return IH_ERR_INPUT; }
    for (int i = 0; i < nov; i++) {
        ih_status st = add_set(m, ov[i]);
        if (st != IH_OK) return st;
    }
    return IH_OK;
}

ih_status ih_model_load(const char *path, const char *const *ov, int nov, ih_model **out) {
    if (!out) { ih_set_error("ih_model_load: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (!path) { ih_set_error("ih_model_load: path is NULL"); return IH_ERR_INPUT; }
    if (strlen(path) >= IH_PATH_MAX) { ih_set_error("%.80s...: path longer than %d characters", path, IH_PATH_MAX - 1); return IH_ERR_INPUT; }
    ih_model *m = calloc(1, sizeof *m);
    if (!m) { ih_set_error("out of memory"); return IH_ERR_IO; }
    snprintf(m->scn_name, sizeof m->scn_name, "%s", path);
    ih_status st = add_sets(m, ov, nov);
    if (st == IH_OK) st = reload_all(m);
    if (st != IH_OK) { ih_model_free(m); return st; }
    *out = m;
    return IH_OK;
}

ih_status ih_model_load_strings(const char *scn, const char *veh, const char *susp, const char *base_dir, ih_model **out) {
    if (!out) { ih_set_error("ih_model_load_strings: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (base_dir && strlen(base_dir) >= IH_PATH_MAX - 20) { ih_set_error("ih_model_load_strings: base_dir too long"); return IH_ERR_INPUT; }
    if (!scn || !veh || !susp) { ih_set_error("ih_model_load_strings: all three texts are needed"); return IH_ERR_INPUT; }
    ih_model *m = calloc(1, sizeof *m);
    if (!m) { ih_set_error("out of memory"); return IH_ERR_IO; }
    snprintf(m->scn_name, sizeof m->scn_name, "%s/(scenario text)", base_dir && base_dir[0] ? base_dir : ".");
    m->scn_text = dup_or_null(scn);
    m->veh_text = dup_or_null(veh);
    m->susp_text = dup_or_null(susp);
    ih_status st = (!m->scn_text || !m->veh_text || !m->susp_text) ? IH_ERR_IO : reload_all(m);
    if (st != IH_OK) { ih_model_free(m); return st; }
    *out = m;
    return IH_OK;
}

/* The three definitions as INI texts, loaded as texts: the same checks, messages naming the
 * section and key, and ih_model_set working on the result as on any model. */
ih_status ih_model_create(const ih_scenario_def *scenario, const ih_vehicle_def *vehicle,
                          const ih_suspension_def *suspension, ih_model **out) {
    if (!out) { ih_set_error("ih_model_create: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (!scenario || !vehicle || !suspension) { ih_set_error("ih_model_create: all three definitions are needed"); return IH_ERR_INPUT; }
    struct { def_scenario c; def_vehicle v; def_suspension s; } *d = malloc(sizeof *d);
    if (!d) { ih_set_error("out of memory"); return IH_ERR_IO; }
    char *t[3] = { NULL, NULL, NULL };
    ih_status st = defs_scenario_in("ih_model_create", scenario, &d->c);
    if (st == IH_OK) st = defs_vehicle_in("ih_model_create", vehicle, &d->v);
    if (st == IH_OK) st = defs_suspension_in("ih_model_create", suspension, &d->s);
    if (st == IH_OK) st = ih_scenario_text_of(&d->c, &t[0]);
    if (st == IH_OK) st = ih_vehicle_text_of(&d->v, &t[1]);
    if (st == IH_OK) st = ih_suspension_text_of(&d->s, &t[2]);
    if (st == IH_OK) st = ih_model_load_strings(t[0], t[1], t[2], NULL, out);
    for (int i = 0; i < 3; i++) free(t[i]);
    free(d);
    return st;
}

/* st, its message prefixed with the public function's name. */
static ih_status named(ih_status st, const char *fn) {
    if (st != IH_OK && st != IH_ERR_IO) { char msg[1100]; snprintf(msg, sizeof msg, "%s", ih_last_error()); ih_set_error("%s: %s", fn, msg); }
    return st;
}

ih_status ih_scenario_to_ini(const ih_scenario_def *d, char **text) {
    if (!d || !text) { ih_set_error("ih_scenario_to_ini: %s is NULL", d ? "text" : "the definition"); return IH_ERR_INPUT; }
    *text = NULL;
    def_scenario *e = malloc(sizeof *e);
    if (!e) { ih_set_error("out of memory"); return IH_ERR_IO; }
    ih_status st = defs_scenario_in("ih_scenario_to_ini", d, e);
    if (st == IH_OK) st = named(ih_scenario_text_of(e, text), "ih_scenario_to_ini");
    free(e);
    return st;
}

ih_status ih_vehicle_to_ini(const ih_vehicle_def *d, char **text) {
    if (!d || !text) { ih_set_error("ih_vehicle_to_ini: %s is NULL", d ? "text" : "the definition"); return IH_ERR_INPUT; }
    *text = NULL;
    def_vehicle *e = malloc(sizeof *e);
    if (!e) { ih_set_error("out of memory"); return IH_ERR_IO; }
    ih_status st = defs_vehicle_in("ih_vehicle_to_ini", d, e);
    if (st == IH_OK) st = named(ih_vehicle_text_of(e, text), "ih_vehicle_to_ini");
    free(e);
    return st;
}

ih_status ih_suspension_to_ini(const ih_suspension_def *d, char **text) {
    if (!d || !text) { ih_set_error("ih_suspension_to_ini: %s is NULL", d ? "text" : "the definition"); return IH_ERR_INPUT; }
    *text = NULL;
    def_suspension *e = malloc(sizeof *e);
    if (!e) { ih_set_error("out of memory"); return IH_ERR_IO; }
    ih_status st = defs_suspension_in("ih_suspension_to_ini", d, e);
    if (st == IH_OK) st = named(ih_suspension_text_of(e, text), "ih_suspension_to_ini");
    free(e);
    return st;
}

ih_status ih_model_set(ih_model *m, const char *assignment) {
    if (!m || !assignment) { ih_set_error("ih_model_set: %s is NULL", m ? "the assignment" : "the model"); return IH_ERR_INPUT; }
    if (m->scn_text && is_path_key(assignment)) {
        ih_set_error("'%s': a model loaded from texts has no files to switch to (load another text instead)", assignment);
        return IH_ERR_INPUT;
    }
    ih_model *save = malloc(sizeof *save);
    if (!save) { ih_set_error("out of memory"); return IH_ERR_IO; }
    *save = *m;
    for (int i = 0; i < m->nset; i++) /* the list is edited in place: keep a copy to undo */
        if (!(save->sets[i] = strdup(m->sets[i]))) { for (int k = 0; k < i; k++) free(save->sets[k]); free(save); ih_set_error("out of memory"); return IH_ERR_IO; }
    ih_status st = add_set(m, assignment);
    if (st == IH_OK) st = reload_all(m);
    if (st != IH_OK) { /* undone: the model stays valid */
        char msg[1100];
        snprintf(msg, sizeof msg, "%s", ih_last_error());
        for (int i = 0; i < m->nset; i++) free(m->sets[i]);
        *m = *save;
        ih_set_error("%s", msg);
    } else
        for (int i = 0; i < save->nset; i++) free(save->sets[i]);
    free(save);
    return st;
}

const ih_scenario_def *ih_model_scenario(const ih_model *m) { return m ? &m->pub_scn : NULL; }
const ih_vehicle_def *ih_model_vehicle(const ih_model *m) { return m ? &m->pub_veh : NULL; }
const ih_suspension_def *ih_model_suspension(const ih_model *m) { return m ? &m->pub_susp : NULL; }
const def_scenario *run_model_scn(const ih_model *m) { return &m->scn; }
const def_vehicle *run_model_veh(const ih_model *m) { return &m->veh; }
const def_suspension *run_model_susp(const ih_model *m) { return &m->susp; }
unsigned long long ih_model_fingerprint(const ih_model *m) { return m ? m->fingerprint : 0; }

/* ---------------------------------------------------------------- runs */

ih_run_options ih_run_default_options(void) {
    ih_run_options o;
    memset(&o, 0, sizeof o);
    o.size = sizeof o;
    return o;
}

static void verbose_report(run_ctx *R, double t_start) {
    fprintf(stderr, "phases: load %.3f s, trim %.3f s, integrate %.3f s, write %.3f s (total %.3f s)\n", R->phase_s[0],
            R->phase_s[1], R->phase_s[2], R->phase_s[3], run_now_s() - t_start);
    if (R->restarts)
        fprintf(stderr, "CVODE's statistics below are of the last of %d integrator segments (restarted at the "
                        "countersteer); the run's totals are in summary.json\n", R->restarts + 1);
    CVodePrintAllStats(R->cv, stderr, SUN_OUTPUTFORMAT_TABLE);
}

/* Statistics, metrics, summary, commit. integ: 0 done, 1 solver failure. */
/* What a reader of the results must know: a wheel spinning or locked, tyres outside their data. */
static void collect_warnings(run_ctx *R) {
    R->nwarn = 0;
    if (R->sum.wheel_slip_max > 0.5)
        snprintf(R->warn[R->nwarn++], sizeof R->warn[0], "the %s wheel %s (longitudinal slip %.3g at t = %.3f s): its "
                 "tyre force is saturated", ih_station_name(R->S.vm.na, R->slip_max_corner),
                 R->slip_max_signed > 0 ? "spins" : "locks", R->slip_max_signed, R->slip_max_t);
    if (R->tyre_first[0])
        snprintf(R->warn[R->nwarn++], sizeof R->warn[0], "tyre inputs outside the .tir files' validity ranges for %.3g s "
                 "of the run, %s: results there depend on [axle] tyre_limits (clamp or extrapolate), see docs/HANDLING.md",
                 R->sum.tyre_out_of_range_s, R->tyre_first);
    /* a random road shorter than the run: the profile holds its last height beyond random_length_m */
    const def_scenario *sc = &R->S.scn;
    double x_end = R->S.handling ? R->prev_X : R->S.speed_mps * R->prev_t; /* the front axle's road distance at the end */
    if (sc->road.random_class > 0 && !sc->road.csv_path[0] && x_end > sc->road.random_length_m && R->nwarn < 4) {
        char last[64] = "";
        if (!R->S.handling && R->S.speed_mps > 0)
            snprintf(last, sizeof last, " for the last %.3g s of the run", (x_end - sc->road.random_length_m) / R->S.speed_mps);
        snprintf(R->warn[R->nwarn++], sizeof R->warn[0], "the run covers %.1f m of road but [road] random_length_m = %g m: the "
                 "random profile ends there and the road is flat beyond it%s: set random_length_m to at least %.0f", x_end,
                 sc->road.random_length_m, last, ceil(x_end));
    }
    const fl_network *N = &R->S.net;
    int inert = 0;
    for (int k = 0; k < N->nedge; k++) inert |= N->edge[k].kind == FL_EDGE_PIPE && N->edge[k].I_kg_per_m4 > 0;
    /* inertance matters when it would change the strut forces: the inertial pressure against the
     * pressure swing of the chambers the pipe joins (not against the pipe's friction loss, which
     * the valves' drops dwarf: that ratio is 9-130 on the shipped runs, where inertance changes
     * the Wk r.m.s. by 1.4 %) */
    if (!inert && R->pipe_inertia_force_ratio_max > RUN_PIPE_INERTIA_WARN && R->nwarn < 4)
        snprintf(R->warn[R->nwarn++], sizeof R->warn[0], "pipe_inertia_force_ratio_max = %.3g: the oil's inertial pressure "
                 "in a pipe (rho L / A dQ/dt) reaches %.0f %% of the pressure swing of the chambers it joins, so it changes the "
                 "strut forces: set inertance = true on the [pipe] lines (docs/MODEL.md, Pipes)", R->pipe_inertia_force_ratio_max,
                 100 * R->pipe_inertia_force_ratio_max);
    char node[sizeof R->S.net.node[0].name]; /* a copy: snprintf's source may not lie in R, its destination */
    memcpy(node, R->S.net.node[R->n2_node].name, sizeof node);
    if (R->n2_out > 0.0 && R->nwarn < 4)
        snprintf(R->warn[R->nwarn++], sizeof R->warn[0], "gas space %s (gas*_eos = nitrogen) leaves the fit's range of 200-450 K, "
                 "0-30 MPa: farthest at p_abs %.4g MPa, %.1f K (t = %.3f s), where Z is no longer within the fit's 0.086 %% "
                 "(0.14 %% at 300 K, 50 MPa; 0.34 %% at 200 K, 40 MPa; 3.6 %% at 150 K, 7 MPa: docs/MODEL.md, Real nitrogen)",
                 node, 1e-6 * R->n2_p, R->n2_T, R->n2_t);
}

static ih_status finish(run_ctx *R, int integ, double t_start) {
    double t_write = run_now_s();
    run_collect_stats(R);
    run_finish_metrics(R, integ);
    run_fill_summary(R);
    collect_warnings(R);
    snprintf(R->sum.message, sizeof R->sum.message, "%s", R->fail_msg);
    ih_status st = IH_OK;
    if (R->have_files) {
        run_flush_trace(R);
        if (run_write_summary(R, integ == 0 ? "ok" : "solver_failure") != 0 || io_run_commit(&R->files, integ != 0) != 0)
            st = IH_ERR_IO;
        R->have_files = 0;
    }
    R->phase_s[3] = run_now_s() - t_write;
    if (R->opt && R->opt->summary_json) {
        *R->opt->summary_json = run_summary_text(R, integ == 0 ? "ok" : "solver_failure");
        if (!*R->opt->summary_json) { ih_set_error("summary: out of memory"); st = IH_ERR_IO; }
    }
    for (int a = 0; R->S.handling && a < 2; a++)
        if (R->S.hd.tyre[a].note[0] && (a == 0 || strcmp(R->S.hd.tyre[0].note, R->S.hd.tyre[1].note)))
            fprintf(stderr, "note: %s\n", R->S.hd.tyre[a].note);
    for (int i = 0; i < R->nwarn; i++) fprintf(stderr, "warning: %s\n", R->warn[i]);
    if (R->opt && R->opt->verbose) verbose_report(R, t_start);
    if (st == IH_OK && integ != 0) {
        ih_set_error("%s%s", R->fail_msg, R->files.beside ? " (the folder's earlier complete run is kept; this one is "
                                                              "in failed_trace.csv and failed_summary.json)" : "");
        st = IH_ERR_SOLVER;
    }
    return st;
}

#define RUN_TRACE_MAX_BYTES 2e9 /* a trace.csv of more would fill disks, not notebooks */

/* 1 (with the message) if the trace file would exceed RUN_TRACE_MAX_BYTES: about 14 bytes a value. */
static int trace_too_large(run_ctx *R) {
    run_name_columns(R);
    const def_scenario *s = &R->S.scn;
    double rows = floor(s->duration_s / s->output_step_s) + 1.0, bytes = rows * R->ncol * 14.0;
    if (bytes <= RUN_TRACE_MAX_BYTES) return 0;
    ih_set_error("%s: [output] step_s = %g s gives a trace.csv of about %.1f GB (%.0f rows x %d columns; valid: at most "
                 "%.0f GB): raise step_s or shorten duration_s", s->path, s->output_step_s, bytes / 1e9, rows, R->ncol,
                 RUN_TRACE_MAX_BYTES / 1e9);
    return 1;
}

/* Trim, integrate and finish one model's definitions. */
static ih_status run_defs(const ih_model *m, const ih_run_options *opt, ih_summary *out, int stop_on_0p3g,
                          double fishhook_amp, double sis_deg, double sis_s, double t0, double load_s) {
    run_ctx *R = calloc(1, sizeof *R);
    if (!R) { ih_set_error("out of memory"); return IH_ERR_IO; }
    R->opt = opt;
    if (opt) R->io = (io_hooks){ .on_temp = opt->on_temp, .user = opt->user, .fsync = opt->fsync };
    R->fingerprint = m->fingerprint;
    run_init_metrics(R);
    R->sum.size = sizeof R->sum;
    R->stop_on_0p3g = stop_on_0p3g;
    R->rows_off = stop_on_0p3g && !(opt && (opt->outdir || opt->on_columns || opt->on_row || opt->on_event));
    R->sis_delta_deg = sis_deg;
    R->sis_s = sis_s;
    R->phase_s[0] = load_s;
    ih_status st = sim_init(&R->S, &m->veh, &m->susp, &m->scn) == 0 ? IH_OK : IH_ERR_INPUT;
    if (st == IH_OK && !isnan(fishhook_amp)) R->S.dr.amplitude_deg = R->fishhook_amplitude_deg = fishhook_amp;
    else if (st == IH_OK && m->scn.steer.kind == IH_STEER_FISHHOOK) R->fishhook_amplitude_deg = m->scn.steer.amplitude_deg;
    double t1 = run_now_s();
    if (st == IH_OK && !(R->y0 = calloc((size_t)R->S.L.n, sizeof(double)))) { ih_set_error("out of memory"); st = IH_ERR_IO; }
    if (st == IH_OK && sim_trim(&R->S, R->y0) != 0) st = IH_ERR_INPUT;
    if (st == IH_OK) sim_start_rolling(&R->S, R->y0, R->S.speed_mps);
    R->phase_s[1] = run_now_s() - t1;
    if (st == IH_OK && opt && opt->outdir && m->scn.output_trace && trace_too_large(R)) st = IH_ERR_INPUT;
    if (st == IH_OK && opt && opt->outdir) {
        if (io_run_open(&R->files, opt->outdir, &R->io) != 0) st = IH_ERR_IO;
        else R->have_files = 1;
    }
    if (st == IH_OK) {
        run_begin_trace(R);
        run_seat_init(R);
        run_find_breaks(R);
        double t2 = run_now_s();
        int integ = run_setup_cvode(R) != 0 ? -1 : run_integrate(R);
        R->phase_s[2] = run_now_s() - t2;
        if (integ < 0) st = IH_ERR_SOLVER;
        else st = finish(R, integ, t0);
        if (out) *out = R->sum;
    }
    if (R->have_files) io_run_abort(&R->files);
    run_free_cvode(R);
    for (int i = 0; i < 6; i++) iso_axis_free(&R->seat[i]);
    sim_free(&R->S);
    free(R->y0);
    free(R);
    return st;
}

/* 1 if a run of m first runs an SIS pre-run (a handling fishhook without an amplitude). */
static int has_sis(const ih_model *m) {
    return m->scn.model == IH_MODEL_HANDLING && m->scn.steer.kind == IH_STEER_FISHHOOK && !(m->scn.steer.amplitude_deg > 0);
}

/* The SIS pre-run of fishhook m: the same vehicle in a slowly increasing steer at 50 mph (13.5 deg/s). */
static void sis_model(const ih_model *m, ih_model *sis) {
    *sis = *m;
    sis->scn.steer.kind = IH_STEER_SIS;
    sis->scn.steer.rate_dps = 13.5;
    sis->scn.steer.start_s = 1.0;
    sis->scn.speed_mps = m->scn.steer.sis_speed_mps;
    sis->scn.speed.kind = IH_SPEED_HOLD;
    sis->scn.brake.kind = IH_BRAKE_NONE;
    sis->scn.duration_s = 1.0 + 360.0 / 13.5;
}

/* The cache's key of m's SIS pre-run (malloc'd; NULL: none, or not cacheable). */
static char *sis_key_of(const ih_model *m) {
    if (!has_sis(m)) return NULL;
    ih_model sis;
    sis_model(m, &sis);
    return run_sis_key(&sis.scn, &sis.veh, &sis.susp);
}

/* NHTSA fishhook amplitude: 6.5 x the handwheel angle at 0.3 g in a slowly increasing steer at
 * 50 mph (13.5 deg/s), found by an SIS run of the same vehicle (into OUTDIR/sis/ on request), or
 * taken from the process's cache (sis_cache.c: the same inputs' earlier result, or one handed in by
 * ih_model_sis_put). *sis_s: the pre-run's wall time in this call (0: taken from the cache). */
static ih_status fishhook_amplitude(const ih_model *m, const ih_run_options *opt, double *amp, double *sis_deg,
                                    double *sis_s) {
    ih_model sis;
    sis_model(m, &sis);
    ih_run_options so = ih_run_default_options();
    if (opt) so.on_temp = opt->on_temp, so.user = opt->user, so.fsync = opt->fsync;
    char dir[IO_PATH];
    if (opt && opt->outdir && opt->keep_sis_trace) {
        if (io_path(dir, sizeof dir, opt->outdir, "sis") != 0) return IH_ERR_IO;
        so.outdir = dir;
    }
    char *key = so.outdir ? NULL : run_sis_key(&sis.scn, &sis.veh, &sis.susp); /* a kept trace is run */
    double delta;
    *sis_s = 0.0;
    if (run_sis_cache_get(key, &delta)) {
        free(key);
        *sis_deg = delta;
        *amp = 6.5 * delta;
        return IH_OK;
    }
    ih_summary s;
    memset(&s, 0, sizeof s);
    double t0 = run_now_s();
    ih_status st = run_defs(&sis, &so, &s, 1, NAN, NAN, NAN, run_now_s(), 0.0);
    *sis_s = run_now_s() - t0;
    run_sis_count_run();
    if (st == IH_OK && !isnan(s.delta_sw_0p3g_deg)) run_sis_cache_put(key, s.delta_sw_0p3g_deg);
    free(key);
    if (st != IH_OK) {
        char msg[1100];
        snprintf(msg, sizeof msg, "%s", ih_last_error());
        ih_set_error("fishhook: the SIS pre-run at %.1f km/h that sets the amplitude failed: %s (give [steer] "
                     "amplitude_deg to skip it)", sis.scn.speed_mps * 3.6, msg);
        return st;
    }
    if (isnan(s.delta_sw_0p3g_deg)) {
        ih_set_error("fishhook: the SIS pre-run never reached 0.3 g: give [steer] amplitude_deg");
        return IH_ERR_INPUT;
    }
    *sis_deg = s.delta_sw_0p3g_deg;
    *amp = 6.5 * s.delta_sw_0p3g_deg;
    return IH_OK;
}

int ih_model_sis_key(const ih_model *m, unsigned long long *key) {
    if (key) *key = 0;
    char *k = m ? sis_key_of(m) : NULL;
    if (!k) return 0;
    core_xxh64 x;
    core_xxh64_init(&x, 0);
    core_xxh64_add(&x, k, strlen(k));
    if (key) *key = core_xxh64_end(&x);
    free(k);
    return 1;
}

ih_status ih_model_sis(const ih_model *m, const ih_run_options *opt, double *delta_deg) {
    if (delta_deg) *delta_deg = NAN;
    if (opt && ih_check_size("ih_model_sis", "options->size", opt->size, sizeof *opt) != IH_OK) return IH_ERR_INPUT;
    if (!m || !delta_deg) { ih_set_error("ih_model_sis: the %s is NULL", m ? "result" : "model"); return IH_ERR_INPUT; }
    if (!has_sis(m)) {
        ih_set_error("ih_model_sis: the model runs no SIS pre-run (valid: a handling fishhook without [steer] amplitude_deg)");
        return IH_ERR_INPUT;
    }
    ih_run_options o = ih_run_default_options(); /* no files: the result is the cache's */
    if (opt) o.on_temp = opt->on_temp, o.user = opt->user, o.fsync = opt->fsync;
    ih_sun_clear_message();
    double amp, s;
    return fishhook_amplitude(m, &o, &amp, delta_deg, &s);
}

ih_status ih_model_sis_put(const ih_model *m, double delta_deg) {
    if (!m) { ih_set_error("ih_model_sis_put: the model is NULL"); return IH_ERR_INPUT; }
    if (!isfinite(delta_deg)) { ih_set_error("ih_model_sis_put: the angle is %g (valid: a finite number, deg)", delta_deg); return IH_ERR_INPUT; }
    if (!has_sis(m)) {
        ih_set_error("ih_model_sis_put: the model runs no SIS pre-run (valid: a handling fishhook without [steer] amplitude_deg)");
        return IH_ERR_INPUT;
    }
    char *k = sis_key_of(m);
    if (!k) { ih_set_error("ih_model_sis_put: the model's SIS inputs cannot be keyed (out of memory, or a field no INI text holds)"); return IH_ERR_INPUT; }
    run_sis_cache_put(k, delta_deg);
    free(k);
    return IH_OK;
}

/* A model run whose loading took load_s (reported as the load phase). */
static ih_status model_run(const ih_model *m, const ih_run_options *opt, ih_summary *out, double t0, double load_s) {
    if (opt && opt->outdir && !opt->outdir[0]) { /* "" would name the current folder's parent's entry: never meant */
        ih_set_error("run: outdir is empty (valid: NULL for no files, or a folder name)");
        return IH_ERR_INPUT;
    }
    double amp = NAN, sis = NAN, sis_s = NAN;
    ih_sun_clear_message();
    if (out) memset(out, 0, sizeof *out), out->size = sizeof *out;
    if (opt && opt->summary_json) *opt->summary_json = NULL;
    if (has_sis(m)) {
        ih_status st = fishhook_amplitude(m, opt, &amp, &sis, &sis_s);
        if (st != IH_OK) return st;
    }
    return run_defs(m, opt, out, 0, amp, sis, sis_s, t0, load_s);
}

ih_status ih_model_run(const ih_model *m, const ih_run_options *opt, ih_summary *out) {
    if (opt && ih_check_size("ih_model_run", "options->size", opt->size, sizeof *opt) != IH_OK) return IH_ERR_INPUT;
    if (opt && opt->summary_json) *opt->summary_json = NULL; /* the header's promise, on every path */
    if (!m) { ih_set_error("ih_model_run: the model is NULL"); return IH_ERR_INPUT; }
    return model_run(m, opt, out, run_now_s(), 0.0);
}

/* ---------------------------------------------------------------- one call */

ih_run_def ih_run_default_def(void) {
    ih_run_def d;
    memset(&d, 0, sizeof d);
    d.size = sizeof d;
    d.outdir = "out";
    return d;
}

ih_status ih_run(const ih_run_def *def, ih_summary *out) {
    double t0 = run_now_s();
    ih_model *m = NULL;
    if (out) memset(out, 0, sizeof *out), out->size = sizeof *out;
    if (!def) { ih_set_error("ih_run: the definition is NULL"); return IH_ERR_INPUT; }
    if (ih_check_size("ih_run", "def->size", def->size, sizeof *def) != IH_OK) return IH_ERR_INPUT;
    ih_status st = ih_model_load(def->scenario_path, def->overrides, def->noverride, &m);
    if (st != IH_OK) return st;
    double load_s = run_now_s() - t0;
    ih_run_options o = ih_run_default_options();
    o.outdir = def->outdir;
    o.tags = def->tags;
    o.verbose = def->verbose;
    o.keep_sis_trace = def->keep_sis_trace;
    o.fsync = def->fsync;
    o.on_temp = def->on_temp;
    o.user = def->user;
    st = model_run(m, &o, out, t0, load_s);
    ih_model_free(m);
    return st;
}

ih_status ih_run_scenario(const char *path, const char *const *ov, int nov, const char *outdir, ih_summary *out,
                          int verbose) {
    ih_run_def d = ih_run_default_def();
    d.scenario_path = path;
    d.overrides = ov;
    d.noverride = nov;
    d.outdir = outdir;
    d.verbose = verbose;
    return ih_run(&d, out);
}

/* ---------------------------------------------------------------- copies for studies */

ih_status run_model_copy(const ih_model *m, ih_model **out) {
    *out = NULL;
    ih_model *c = malloc(sizeof *c);
    if (!c) { ih_set_error("out of memory"); return IH_ERR_IO; }
    *c = *m;
    memset(c->views_blk, 0, sizeof c->views_blk); /* its own views, built below */
    c->scn_text = dup_or_null(m->scn_text);
    c->veh_text = dup_or_null(m->veh_text);
    c->susp_text = dup_or_null(m->susp_text);
    int ok = !m->scn_text == !c->scn_text && !m->veh_text == !c->veh_text && !m->susp_text == !c->susp_text;
    for (int i = 0; i < m->nset; i++) ok &= (c->sets[i] = strdup(m->sets[i])) != NULL;
    if (!ok) { c->nset = 0; for (int i = 0; i < m->nset; i++) free(c->sets[i]); ih_model_free(c); ih_set_error("out of memory"); return IH_ERR_IO; }
    ih_status st = views_build(c);
    if (st != IH_OK) { ih_model_free(c); return st; }
    *out = c;
    return IH_OK;
}

ih_status run_model_set_speed(ih_model *m, double speed_kmh) {
    for (int i = 0; i < m->nset; i++) /* a speed set in either unit gives way to this one */
        if (!strncmp(m->sets[i], "scenario.speed_mps=", 19) || !strncmp(m->sets[i], "scenario.speed_kmh=", 19)) {
            free(m->sets[i]);
            memmove(&m->sets[i], &m->sets[i + 1], sizeof *m->sets * (size_t)(m->nset - i - 1));
            m->nset--;
            i--;
        }
    char a[64];
    snprintf(a, sizeof a, "scenario.speed_kmh=%.17g", speed_kmh);
    return ih_model_set(m, a);
}
