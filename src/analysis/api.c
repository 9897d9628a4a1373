/* The public analysis API (include/ihsim/ihsim_analysis.h): thin wrappers over linear.c, modes.c,
 * props.c and size.c on a model's definitions. Invariant: every call builds its own sim from the
 * model (read only), so analyses of one model may run in many threads at once, and no result
 * points into the model. */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis.h"
#include "analysis/linear.h"
#include "analysis/modes.h"
#include "analysis/props.h"
#include "analysis/size.h"
#include "core/core.h"
#include "core/text.h"
#include "io/defs_public.h"
#include "io/model_files.h"
#include "run/run_internal.h"
#include "ihsim/ihsim_analysis.h"
#include "solver/sim.h"

/* The ride coordinates: body heave, roll, pitch and a hop per wheel station (ih_station_name). */
static const char *const ride_body[3] = { "z_m", "roll_rad", "pitch_rad" };
static const char *const ride_hop2[4] = { "zu_fl_m", "zu_fr_m", "zu_rl_m", "zu_rr_m" };
static const char *const ride_hop[IH_MAX_STATION] = { "zu_1l_m", "zu_1r_m", "zu_2l_m", "zu_2r_m", "zu_3l_m", "zu_3r_m",
                                                      "zu_4l_m", "zu_4r_m", "zu_5l_m", "zu_5r_m", "zu_6l_m", "zu_6r_m" };

int ih_ride_coord_count(int naxle) { return naxle >= 2 && naxle <= IH_MAX_AXLE ? 3 + 2 * naxle : 0; }

const char *ih_ride_coord(int naxle, int i) {
    if (i < 0 || i >= ih_ride_coord_count(naxle)) return NULL;
    return i < 3 ? ride_body[i] : naxle == 2 ? ride_hop2[i - 3] : ride_hop[i - 3];
}

/* The axles of a model (2 without one: the caller's error is found later). */
static int model_naxle(const ih_model *m) {
    const ih_vehicle_def *v = m ? ih_model_vehicle(m) : NULL;
    return v ? v->naxle : 2;
}

/* n, the caller's count of ride coordinates, is the model's (naxle axles): IH_OK or IH_ERR_INPUT. */
static ih_status nride_ok(const char *fn, const char *what, int n, int naxle) {
    if (n == ih_ride_coord_count(naxle)) return IH_OK;
    ih_set_error("%s: %s %d (valid: %d, ih_ride_coord_count of the model's %d axles)", fn, what, n,
                 ih_ride_coord_count(naxle), naxle);
    return IH_ERR_INPUT;
}

/* A model's sim at its trim; ride: the ride model whatever the scenario's (modes, compliance).
 * Handling models start rolling straight at the scenario speed, as `ihsim linearize`. */
typedef struct trimmed { sim *S; double *y0; } trimmed;

static void trimmed_free(trimmed *k) {
    if (k->S) sim_free(k->S);
    free(k->S);
    free(k->y0);
    k->S = NULL;
    k->y0 = NULL;
}

/* Definitions handed in memory, as the engine's (heap: a scenario is kilobytes). */
typedef struct defs3 { def_scenario scn; def_vehicle v; def_suspension s; } defs3;

/* The public definitions (scenario and vehicle may be NULL where need_* is 0) into a new *out
 * (release with free), with their sizes and counts checked (defs_*_in) and then their values as a
 * file's (ih_defs_check; design: as a design input of `ihsim size`). */
static ih_status defs_in(const char *fn, const ih_scenario_def *c, const ih_vehicle_def *v, const ih_suspension_def *s,
                         int design, defs3 **out) {
    *out = NULL;
    if (!s) { ih_set_error("%s: NULL suspension definition", fn); return IH_ERR_INPUT; }
    defs3 *d = malloc(sizeof *d);
    if (!d) { ih_set_error("%s: out of memory", fn); return IH_ERR_IO; }
    ih_status st = defs_suspension_in(fn, s, &d->s);
    if (st == IH_OK && v) st = defs_vehicle_in(fn, v, &d->v);
    if (st == IH_OK && c) st = defs_scenario_in(fn, c, &d->scn);
    if (st == IH_OK) st = ih_defs_check(c ? &d->scn : NULL, v ? &d->v : NULL, &d->s, design);
    if (st != IH_OK) { free(d); return st; }
    *out = d;
    return IH_OK;
}

static ih_status trimmed_defs(const def_scenario *scenario, const def_vehicle *v, const def_suspension *s, int ride,
                              trimmed *k) {
    k->S = NULL;
    k->y0 = NULL;
    def_scenario scn = *scenario;
    if (ride) scn.model = IH_MODEL_RIDE;
    if (!(k->S = calloc(1, sizeof *k->S))) { ih_set_error("analysis: out of memory"); return IH_ERR_INPUT; }
    if (sim_init(k->S, v, s, &scn) != 0) { free(k->S); k->S = NULL; return IH_ERR_INPUT; }
    if (!(k->y0 = calloc((size_t)k->S->L.n, sizeof *k->y0))) { trimmed_free(k); ih_set_error("analysis: out of memory"); return IH_ERR_INPUT; }
    if (sim_trim(k->S, k->y0) != 0) { trimmed_free(k); return IH_ERR_SOLVER; }
    if (!ride) sim_start_rolling(k->S, k->y0, k->S->speed_mps);
    return IH_OK;
}

static ih_status trimmed_init(const ih_model *m, int ride, trimmed *k) {
    k->S = NULL;
    k->y0 = NULL;
    if (!m) { ih_set_error("analysis: no model (NULL)"); return IH_ERR_INPUT; }
    return trimmed_defs(run_model_scn(m), run_model_veh(m), run_model_susp(m), ride, k);
}

/* n pointers to the rows of names (the rows stay owned by their ln_model or copy). */
static char **name_list(char (*names)[LN_NAME], int n) {
    char **p = calloc((size_t)(n > 0 ? n : 1), sizeof *p);
    for (int i = 0; p && i < n; i++) p[i] = names[i];
    return p;
}

/* Row-major copy of the column-major r x c matrix X. */
static double *row_major(const double *X, int r, int c) {
    double *Y = malloc(sizeof *Y * (size_t)(r > 0 && c > 0 ? r * c : 1));
    for (int i = 0; Y && i < r; i++)
        for (int j = 0; j < c; j++) Y[(size_t)i * c + j] = X[i + (size_t)j * r];
    return Y;
}

static double *copy_vec(const double *v, int n) {
    double *w = malloc(sizeof *w * (size_t)(n > 0 ? n : 1));
    if (w && n > 0) memcpy(w, v, sizeof *w * (size_t)n);
    return w;
}

/* ---------------------------------------------------------------- trim and compliance */

void ih_trim_free(ih_trim_result *t) {
    if (!t) return;
    free(t->x), free(t->y);
    if (t->state_names) free(t->state_names[0]); /* one block holds every name */
    free(t->state_names), free(t->output_names);
    free(t);
}

ih_status ih_trim(const ih_model *m, ih_trim_result **out) {
    if (!out) { ih_set_error("ih_trim: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    trimmed k;
    ih_status st = trimmed_init(m, 0, &k);
    if (st != IH_OK) return st;
    ln_model M; /* the names and the outputs at the trim, as the linear model has them */
    if (ln_linearize(k.S, k.y0, &M) != 0) { trimmed_free(&k); return IH_ERR_SOLVER; }
    ih_trim_result *t = calloc(1, sizeof *t);
    char *block = calloc((size_t)(M.nx + M.ny), LN_NAME);
    if (t) {
        t->size = sizeof *t;
        t->nx = M.nx;
        t->ny = M.ny;
        t->x = copy_vec(M.x0, M.nx);
        t->y = copy_vec(M.y0, M.ny);
        t->state_names = calloc((size_t)M.nx + 1, sizeof *t->state_names);
        t->output_names = calloc((size_t)M.ny + 1, sizeof *t->output_names);
    }
    if (!t || !block || !t->x || !t->y || !t->state_names || !t->output_names) {
        free(block);
        if (t && t->state_names) t->state_names[0] = NULL;
        ih_trim_free(t);
        ln_free(&M);
        trimmed_free(&k);
        ih_set_error("ih_trim: out of memory");
        return IH_ERR_INPUT;
    }
    for (int i = 0; i < M.nx; i++) t->state_names[i] = memcpy(block + (size_t)i * LN_NAME, M.xname[i], LN_NAME);
    for (int i = 0; i < M.ny; i++) t->output_names[i] = memcpy(block + (size_t)(M.nx + i) * LN_NAME, M.yname[i], LN_NAME);
    if (M.nx == 0) t->state_names[0] = block; /* freed through state_names[0] */
    ln_free(&M);
    trimmed_free(&k);
    *out = t;
    return IH_OK;
}

static ih_status compliance(trimmed *k, ih_status st, double *C);

ih_status ih_compliance(const ih_model *m, double *C, int n) {
    if (!C) { ih_set_error("ih_compliance: C is NULL"); return IH_ERR_INPUT; }
    if (nride_ok("ih_compliance", "n", n, model_naxle(m)) != IH_OK) return IH_ERR_INPUT;
    trimmed k;
    return compliance(&k, trimmed_init(m, 1, &k), C);
}

ih_status ih_compliance_of_defs(const ih_scenario_def *scenario, const ih_vehicle_def *v, const ih_suspension_def *s,
                                double *C, int n) {
    if (!C || !scenario || !v) { ih_set_error("ih_compliance_of_defs: NULL %s", C ? "definition" : "C"); return IH_ERR_INPUT; }
    if (nride_ok("ih_compliance_of_defs", "n", n, v->naxle) != IH_OK) return IH_ERR_INPUT;
    defs3 *d;
    ih_status st = defs_in("ih_compliance_of_defs", scenario, v, s, 0, &d);
    if (st != IH_OK) return st;
    trimmed k;
    st = compliance(&k, trimmed_defs(&d->scn, &d->v, &d->s, 1, &k), C);
    free(d);
    return st;
}

static ih_status compliance(trimmed *kp, ih_status st, double *C) {
    trimmed k = *kp;
    if (st != IH_OK) return st;
    int rc = sim_compliance(k.S, k.y0, C); /* n x n: nride_ok checked n against the model's count */
    trimmed_free(&k);
    return rc != 0 ? IH_ERR_SOLVER : IH_OK;
}

/* ---------------------------------------------------------------- linear model */

void ih_linear_free(ih_linear *L) {
    if (!L) return;
    if (L->internal) { ln_free(L->internal); free(L->internal); }
    free(L->A), free(L->B), free(L->C), free(L->D), free(L->x0), free(L->y0);
    free(L->state_names), free(L->input_names), free(L->output_names);
    free(L);
}

/* The tangent (cls 0) or equivalent linear model of k, with the CLI's messages. 0 or an ih_status. */
static ih_status linear_of(trimmed *k, int cls, ln_model *M) {
    if (cls < 0 || cls > 8) { ih_set_error("road_class %d (valid: 0, the tangent, or 1..8 for ISO 8608 A..H)", cls); return IH_ERR_INPUT; }
    if (cls > 0 && k->S->handling) {
        ih_set_error("%s: --road-class needs a ride scenario (model = ride): the handling model is linearised at "
                     "straight running as the tangent only", k->S->scn.path);
        return IH_ERR_INPUT;
    }
    if (cls > 0 && !(k->S->speed_mps > 0)) {
        ih_set_error("%s: the response to a road needs a speed above 0 (scenario.speed_kmh)", k->S->scn.path);
        return IH_ERR_INPUT;
    }
    if (ln_linearize(k->S, k->y0, M) != 0) return IH_ERR_SOLVER;
    if (cls > 0 && ln_equivalent(k->S, k->y0, cls, M) != 0) { ln_free(M); return IH_ERR_SOLVER; }
    return IH_OK;
}

ih_status ih_linearize(const ih_model *m, int road_class, ih_linear **out) {
    if (!out) { ih_set_error("ih_linearize: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    trimmed k;
    ih_status st = trimmed_init(m, 0, &k);
    if (st != IH_OK) return st;
    ln_model *M = calloc(1, sizeof *M);
    if (!M) { trimmed_free(&k); ih_set_error("ih_linearize: out of memory"); return IH_ERR_INPUT; }
    if ((st = linear_of(&k, road_class, M)) != IH_OK) { free(M); trimmed_free(&k); return st; }
    trimmed_free(&k);
    ih_linear *L = calloc(1, sizeof *L);
    if (!L) { ln_free(M); free(M); ih_set_error("ih_linearize: out of memory"); return IH_ERR_INPUT; }
    L->size = sizeof *L;
    L->internal = M;
    L->nx = M->nx, L->nu = M->nu, L->ny = M->ny;
    L->A = row_major(M->A, M->nx, M->nx);
    L->B = row_major(M->B, M->nx, M->nu);
    L->C = row_major(M->C, M->ny, M->nx);
    L->D = row_major(M->D, M->ny, M->nu);
    L->x0 = copy_vec(M->x0, M->nx);
    L->y0 = copy_vec(M->y0, M->ny);
    L->state_names = name_list(M->xname, M->nx);
    L->input_names = name_list(M->uname, M->nu);
    L->output_names = name_list(M->yname, M->ny);
    L->handling = M->handling;
    L->road_class = M->equivalent ? road_class : 0;
    L->iterations = M->equivalent ? M->iterations : 0;
    L->speed_mps = M->speed_mps;
    L->wheelbase_m = M->wheelbase_m;
    L->same_tracks = M->same_tracks;
    snprintf(L->scenario, sizeof L->scenario, "%s", M->scenario);
    snprintf(L->suspension, sizeof L->suspension, "%s", M->suspension);
    if (!L->A || !L->B || !L->C || !L->D || !L->x0 || !L->y0 || !L->state_names || !L->input_names || !L->output_names) {
        ih_linear_free(L);
        ih_set_error("ih_linearize: out of memory");
        return IH_ERR_INPUT;
    }
    *out = L;
    return IH_OK;
}

static const ln_model *linear_model(const ih_linear *L, const char *fn) {
    if (!L || L->size != sizeof *L || !L->internal) { ih_set_error("%s: not a linear model of this library (ih_linearize)", fn); return NULL; }
    return L->internal;
}

/* Indices of named outputs into idx (nout of them); 0, or -1 with the message. */
static int output_indices(const ln_model *M, const char *fn, const char *const *outputs, int nout, int *idx) {
    for (int o = 0; o < nout; o++)
        if (!outputs[o] || (idx[o] = ln_output(M, outputs[o])) < 0) {
            char eb[CORE_ECHO_LEN];
            ih_set_error("%s: output '%s' is not one of the model's (its output_names list them)", fn,
                         outputs[o] ? core_echo(outputs[o], eb, sizeof eb) : "(NULL)");
            return -1;
        }
    return 0;
}

ih_status ih_frf(const ih_linear *L, const char *input, const char *const *outputs, int nout, const double *f_Hz, int nf,
                 double *mag, double *phase_deg) {
    const ln_model *M = linear_model(L, "ih_frf");
    if (!M) return IH_ERR_INPUT;
    if (!input || nout < 0 || nf < 0 || (nout > 0 && !outputs) || (nf > 0 && (!f_Hz || (nout > 0 && !mag)))) {
        ih_set_error("ih_frf: NULL input, outputs, frequencies or magnitudes");
        return IH_ERR_INPUT;
    }
    ln_input_spec in;
    if (ln_input_spec_parse(M, input, &in) != 0) return IH_ERR_INPUT;
    int *idx = malloc(sizeof *idx * (size_t)(nout > 0 ? nout : 1));
    double complex *H = malloc(sizeof *H * (size_t)(nout > 0 ? nout : 1)), *H2 = malloc(sizeof *H2 * (size_t)(nout > 0 ? nout : 1));
    ih_status st = idx && H && H2 ? IH_OK : IH_ERR_INPUT;
    if (st != IH_OK) ih_set_error("ih_frf: out of memory");
    if (st == IH_OK && output_indices(M, "ih_frf", outputs, nout, idx) != 0) st = IH_ERR_INPUT;
    for (int i = 0; i < nf && st == IH_OK; i++)
        if (!(f_Hz[i] > 0) || !isfinite(f_Hz[i])) { ih_set_error("ih_frf: frequency %g Hz (valid: finite, above 0)", f_Hz[i]); st = IH_ERR_INPUT; }
    int power = in.kind == LN_IN_ROAD && !M->same_tracks;
    for (int i = 0; i < nf && st == IH_OK; i++) {
        if (ln_frf(M, &in, idx, nout, f_Hz[i], H, H2) != 0) { ih_set_error("ih_frf: singular system at %g Hz", f_Hz[i]); st = IH_ERR_SOLVER; break; }
        for (int o = 0; o < nout; o++) {
            size_t k = (size_t)i * nout + o;
            mag[k] = power ? sqrt(creal(H[o] * conj(H[o])) + creal(H2[o] * conj(H2[o]))) : cabs(H[o]);
            if (phase_deg) phase_deg[k] = power ? NAN : carg(H[o]) * 180.0 / M_PI;
        }
    }
    free(idx), free(H), free(H2);
    return st;
}

ih_status ih_road_rms(const ih_linear *L, int road_class, const char *const *outputs, int nout, int nf, double *rms,
                      double *wk_rms) {
    const ln_model *M = linear_model(L, "ih_road_rms");
    if (!M) return IH_ERR_INPUT;
    if (road_class < 1 || road_class > 8) { ih_set_error("ih_road_rms: road_class %d (valid: 1..8 for ISO 8608 A..H)", road_class); return IH_ERR_INPUT; }
    if (nout < 1 || !outputs || !rms || nf < 2) { ih_set_error("ih_road_rms: give outputs, rms and nf >= 2"); return IH_ERR_INPUT; }
    if (!(M->speed_mps > 0)) { ih_set_error("ih_road_rms: the response to a road needs a speed above 0 (scenario.speed_kmh)"); return IH_ERR_INPUT; }
    int *idx = malloc(sizeof *idx * (size_t)nout);
    if (!idx) { ih_set_error("ih_road_rms: out of memory"); return IH_ERR_INPUT; }
    ih_status st = output_indices(M, "ih_road_rms", outputs, nout, idx) == 0 ? IH_OK : IH_ERR_INPUT;
    if (st == IH_OK && ln_road_rms(M, road_class, idx, nout, nf, rms, wk_rms) != 0) {
        ih_set_error("ih_road_rms: the road response failed (a singular system)");
        st = IH_ERR_SOLVER;
    }
    free(idx);
    return st;
}

ih_status ih_linear_write(const ih_linear *L, const char *format, FILE *f) {
    const ln_model *M = linear_model(L, "ih_linear_write");
    if (!M) return IH_ERR_INPUT;
    int octave = format && !strcmp(format, "octave");
    if (!f || !format || (!octave && strcmp(format, "json"))) {
        ih_set_error("ih_linear_write: format '%.20s' (valid: json, octave) and a stream", format ? format : "(NULL)");
        return IH_ERR_INPUT;
    }
    if (octave) ln_write_octave(M, f);
    else ln_write_json(M, f);
    if (ferror(f)) { ih_set_error("ih_linear_write: cannot write"); return IH_ERR_IO; }
    return IH_OK;
}

/* ---------------------------------------------------------------- modes */

/* The caller's arrays of ih_modes: out and n, share for max * nride values (IH_OK or IH_ERR_INPUT). */
static ih_status modes_args(const char *fn, ih_mode *out, int max, int *n, const double *share, int nride, int naxle,
                            double fmax_Hz) {
    if (!n || max < 0 || (max > 0 && (!out || !share))) { ih_set_error("%s: NULL out, share or n", fn); return IH_ERR_INPUT; }
    if (!(fmax_Hz > 0)) { ih_set_error("%s: fmax_Hz %g (valid: above 0)", fn, fmax_Hz); return IH_ERR_INPUT; }
    *n = 0;
    return nride_ok(fn, "nride", nride, naxle);
}

static ih_status modes(trimmed *kp, ih_status st, int road_class, double fmax_Hz, ih_mode *out, int max, int *n, double *share);

ih_status ih_modes(const ih_model *m, int road_class, double fmax_Hz, ih_mode *out, int max, int *n, double *share,
                   int nride) {
    if (modes_args("ih_modes", out, max, n, share, nride, model_naxle(m), fmax_Hz) != IH_OK) return IH_ERR_INPUT;
    trimmed k;
    return modes(&k, trimmed_init(m, 1, &k), road_class, fmax_Hz, out, max, n, share);
}

ih_status ih_modes_of_defs(const ih_scenario_def *scenario, const ih_vehicle_def *v, const ih_suspension_def *s,
                           int road_class, double fmax_Hz, ih_mode *out, int max, int *n, double *share, int nride) {
    if (!scenario || !v) { ih_set_error("ih_modes_of_defs: NULL definition"); return IH_ERR_INPUT; }
    if (modes_args("ih_modes_of_defs", out, max, n, share, nride, v->naxle, fmax_Hz) != IH_OK) return IH_ERR_INPUT;
    defs3 *d;
    ih_status st = defs_in("ih_modes_of_defs", scenario, v, s, 0, &d);
    if (st != IH_OK) return st;
    trimmed k;
    st = modes(&k, trimmed_defs(&d->scn, &d->v, &d->s, 1, &k), road_class, fmax_Hz, out, max, n, share);
    free(d);
    return st;
}

static ih_status modes(trimmed *kp, ih_status st, int road_class, double fmax_Hz, ih_mode *out, int max, int *n, double *share) {
    if (st != IH_OK) return st;
    trimmed k = *kp;
    ln_model M;
    if ((st = linear_of(&k, road_class, &M)) != IH_OK) { trimmed_free(&k); return st; }
    md_mode *md = calloc((size_t)(max > 0 ? max : 1), sizeof *md);
    int count = md ? md_modes_of(k.S, &M, k.y0, fmax_Hz, md, max) : -1, nr = k.S->vm.npos;
    if (!md) ih_set_error("ih_modes: out of memory");
    ln_free(&M);
    trimmed_free(&k);
    if (count < 0) { free(md); return md ? IH_ERR_SOLVER : IH_ERR_INPUT; }
    for (int i = 0; i < count; i++) {
        ih_mode *o = &out[i];
        memset(o, 0, sizeof *o);
        o->f_Hz = md[i].f_Hz, o->zeta = md[i].zeta, o->re = md[i].re, o->im = md[i].im, o->fluid = md[i].fluid;
        o->share = share + (size_t)i * nr;
        for (int c = 0; c < nr; c++) share[(size_t)i * nr + c] = md[i].share[c];
        snprintf(o->name, sizeof o->name, "%s", md[i].dof);
    }
    free(md);
    *n = count;
    return IH_OK;
}

/* ---------------------------------------------------------------- fixed-body properties */


ih_status ih_suspension_props_sized(const ih_suspension_def *s, const ih_vehicle_def *v, ih_props *out, size_t out_size) {
    if (!s || !out) { ih_set_error("ih_suspension_props: NULL suspension or out"); return IH_ERR_INPUT; }
    if (out_size != sizeof *out) {
        ih_set_error("ih_suspension_props: out is %zu bytes, this library's ih_props %zu (built against another header?)",
                     out_size, sizeof *out);
        return IH_ERR_INPUT;
    }
    defs3 *d;
    ih_status st = defs_in("ih_suspension_props", NULL, v, s, 0, &d);
    if (st != IH_OK) return st;
    st = an_props_of(&d->s, v ? &d->v : NULL, out);
    free(d);
    return st;
}

_Static_assert(IH_PROPS_MAX_AXLE == IH_MAX_AXLE && IH_PROPS_MAX_MODE == PM_MAX_MODE, "ih_props's arrays hold every axle and mode");

/* The paper's two-axle fields of *p from the four mode stiffnesses k (at design height). */
static void props_two_axle(const pm_model *m, const pm_stiffness k[4], ih_props *p) {
    p->k_bounce_front_N_per_m = k[PM_BOUNCE].k_front, p->k_bounce_rear_N_per_m = k[PM_BOUNCE].k_rear;
    p->k_roll_front_Nm_per_rad = k[PM_ROLL].k_front, p->k_roll_rear_Nm_per_rad = k[PM_ROLL].k_rear;
    p->rsdr = k[PM_ROLL].rsdr;
    p->k_pitch_Nm_per_rad = k[PM_PITCH].k_total;
    p->k_warp_front_Nm_per_rad = k[PM_WARP].k_front, p->k_warp_rear_Nm_per_rad = k[PM_WARP].k_rear;
    p->k_warp_Nm_per_rad = k[PM_WARP].k_total, p->k_warp_series_Nm_per_rad = k[PM_WARP].k_series;
    const def_design *d = &m->susp.design;
    double vc = d->present ? d->v_crack_mps : 0.08, vo = d->present ? d->v_open_mps : 1.5;
    if (pm_damping_at(m, PM_BOUNCE, vc, p->damping_bounce_crack_N) != 0 || pm_damping_at(m, PM_BOUNCE, vo, p->damping_bounce_open_N) != 0)
        p->damping_bounce_crack_N[0] = p->damping_bounce_crack_N[1] = p->damping_bounce_open_N[0] = p->damping_bounce_open_N[1] = NAN;
    p->f_bounce_front_Hz = m->has_geometry ? sqrt(k[PM_BOUNCE].k_front / (2 * m->m_corner[0])) / (2 * M_PI) : NAN;
    p->f_bounce_rear_Hz = m->has_geometry ? sqrt(k[PM_BOUNCE].k_rear / (2 * m->m_corner[1])) / (2 * M_PI) : NAN;
    if (m->has_geometry) {
        pm_vpi_scales(m, k, d->present ? d->f_bounce_Hz : 1.5, p->vpi_scale);
        p->vpi_quantitative = pm_vpi(p->vpi_scale[0], p->vpi_scale[1], p->vpi_scale[2], p->vpi_scale[3]);
    } else {
        p->vpi_quantitative = NAN;
        for (int i = 0; i < 4; i++) p->vpi_scale[i] = NAN;
    }
    p->feasible = pm_feasible(m, k, p->reason, sizeof p->reason);
}

/* The fields of two-axle meaning for 3+ axles: NAN (pitch keeps its meaning: about the CG). */
static void props_not_two_axle(ih_props *p, double k_pitch) {
    double *f[] = { &p->k_bounce_front_N_per_m, &p->k_bounce_rear_N_per_m, &p->k_roll_front_Nm_per_rad, &p->k_roll_rear_Nm_per_rad,
                    &p->k_warp_front_Nm_per_rad, &p->k_warp_rear_Nm_per_rad, &p->k_warp_Nm_per_rad, &p->k_warp_series_Nm_per_rad,
                    &p->rsdr, &p->f_bounce_front_Hz, &p->f_bounce_rear_Hz, &p->vpi_quantitative, &p->damping_bounce_crack_N[0],
                    &p->damping_bounce_crack_N[1], &p->damping_bounce_open_N[0], &p->damping_bounce_open_N[1] };
    for (size_t i = 0; i < sizeof f / sizeof *f; i++) *f[i] = NAN;
    for (int i = 0; i < 4; i++) p->vpi_scale[i] = NAN;
    p->k_pitch_Nm_per_rad = k_pitch;
}

/* The any-axle fields of *p: modes, per-axle rates, frequencies and damping, free articulations. */
static void props_axles(const pm_model *m, const pm_modek *k, ih_props *p) {
    const def_design *d = &m->susp.design;
    double vc = d->present ? d->v_crack_mps : 0.08, vo = d->present ? d->v_open_mps : 1.5, tot, fa[IH_MAX_AXLE];
    p->naxle = m->naxle, p->nmode = pm_mode_count(m);
    for (int i = 0; i < p->nmode; i++) {
        snprintf(p->mode_name[i], sizeof p->mode_name[i], "%s", pm_mode_label(m, i));
        p->k_mode[i] = k[i].k_total;
    }
    for (int a = 0; a < m->naxle; a++) {
        p->k_bounce_axle_N_per_m[a] = k[PM_BOUNCE].k_axle[a];
        p->k_roll_axle_Nm_per_rad[a] = k[PM_ROLL].k_axle[a];
        p->f_bounce_axle_Hz[a] = m->has_geometry && m->m_corner[a] > 0 ? sqrt(k[PM_BOUNCE].k_axle[a] / (2 * m->m_corner[a])) / (2 * M_PI) : NAN;
    }
    int ok = pm_mode_damping(m, PM_BOUNCE, vc, fa, &tot) == 0;
    for (int a = 0; a < m->naxle; a++) p->damping_bounce_crack_axle_N[a] = ok ? fa[a] : NAN;
    ok = pm_mode_damping(m, PM_BOUNCE, vo, fa, &tot) == 0;
    for (int a = 0; a < m->naxle; a++) p->damping_bounce_open_axle_N[a] = ok ? fa[a] : NAN;
}

static ih_status props_no_solution(const pm_model *m) {
    ih_set_error("%s: the quasi-static network has no solution at design height: a static group without gas "
                 "(hydraulic lock) or a gas volume that vanishes", m->susp.path);
    return IH_ERR_SOLVER;
}

/* The fixed-body properties of a model into *p: two axles the paper's (as before issue 22), more
 * the generalised ones (docs/ANALYSIS.md "Any number of axles"). */
static ih_status props_of_model(const pm_model *m, ih_props *p) {
    pm_stiffness k4[4];
    pm_modek k[PM_MAX_MODE];
    if (m->naxle == 2)
        for (int mode = 0; mode < 4; mode++)
            if (pm_stiffness_at(m, (pm_mode)mode, 0.0, &k4[mode]) != 0) return props_no_solution(m);
    /* the body modes solved, an articulation fails only where the body is not held (a singular
     * heave-roll-pitch stiffness): NAN, and the feasibility names the body mode */
    for (int mode = 0; mode < pm_mode_count(m); mode++)
        if (pm_mode_stiffness(m, mode, 0.0, &k[mode]) != 0) {
            if (mode < 3 || m->naxle == 2) return props_no_solution(m);
            k[mode].k_total = k[mode].k_fixed = NAN;
        }
    int nfree = -1, negative = 0, rank_ok = pm_articulation_rank(m, &nfree, &negative) == 0;
    if (!rank_ok) nfree = -1, negative = 0;
    p->size = sizeof *p;
    p->dof = m->net.ngroup;
    p->lesis_order = pm_lesis_order(m);
    p->nfree = rank_ok ? nfree : -1;
    if (m->naxle == 2) props_two_axle(m, k4, p);
    else {
        props_not_two_axle(p, k[PM_PITCH].k_total);
        p->feasible = pm_feasible_n(m, k, nfree, negative, p->reason, sizeof p->reason);
    }
    props_axles(m, k, p);
    return IH_OK;
}

/* The fixed-body properties of checked definitions into *out. */
ih_status an_props_of(const def_suspension *s, const def_vehicle *v, ih_props *out) {
    pm_model *m = calloc(1, sizeof *m);
    ih_props *p = calloc(1, sizeof *p);
    ih_status st = m && p ? IH_OK : IH_ERR_INPUT;
    if (st != IH_OK) ih_set_error("ih_suspension_props: out of memory");
    else if (pm_model_init(m, s, v) != 0) st = IH_ERR_INPUT;
    else if ((st = props_of_model(m, p)) == IH_OK) *out = *p;
    free(m);
    free(p);
    return st;
}

ih_status ih_props_sized(const ih_model *m, ih_props *out, size_t out_size) {
    if (!m || !out) { ih_set_error("ih_props: %s is NULL", m ? "out" : "the model"); return IH_ERR_INPUT; }
    if (out_size != sizeof *out) {
        ih_set_error("ih_props: out is %zu bytes, this library's ih_props %zu (built against another header?)", out_size, sizeof *out);
        return IH_ERR_INPUT;
    }
    return an_props_of(run_model_susp(m), run_model_veh(m), out);
}

ih_status ih_mode_stiffness(const ih_suspension_def *sp, const ih_vehicle_def *vp, const char *mode, double x_m,
                            double k[3]) {
    int md = -1;
    for (int i = 0; i < 4 && mode; i++)
        if (!strcmp(mode, pm_mode_name[i])) md = i;
    if (!sp || !k || md < 0) { ih_set_error("ih_mode_stiffness: mode '%.20s' (valid: bounce, roll, pitch, warp)", mode ? mode : "(NULL)"); return IH_ERR_INPUT; }
    if (!isfinite(x_m) || fabs(x_m) > 10) { ih_set_error("ih_mode_stiffness: amplitude %g m (valid: |x| <= 10)", x_m); return IH_ERR_INPUT; }
    defs3 *d;
    ih_status chk = defs_in("ih_mode_stiffness", NULL, vp, sp, 0, &d);
    if (chk != IH_OK) return chk;
    if (d->s.nstrut != 4) { /* refused before pm_model_init, which trims a vehicle of 3+ axles */
        ih_set_error("ih_mode_stiffness: front/rear mode stiffness is of two axles; this suspension has %d "
                     "(ih_fixed_body_mode_stiffness)", d->s.nstrut / 2);
        free(d);
        return IH_ERR_INPUT;
    }
    pm_model *m = calloc(1, sizeof *m);
    if (!m) { free(d); ih_set_error("ih_mode_stiffness: out of memory"); return IH_ERR_IO; }
    if (pm_model_init(m, &d->s, vp ? &d->v : NULL) != 0) { free(m); free(d); return IH_ERR_INPUT; }
    free(d);
    pm_stiffness st;
    int rc = pm_stiffness_at(m, (pm_mode)md, x_m, &st);
    free(m);
    if (rc != 0) { ih_set_error("ih_mode_stiffness: %s at %g m: a gas volume vanishes there", mode, x_m); return IH_ERR_SOLVER; }
    k[0] = st.k_front, k[1] = st.k_rear, k[2] = st.k_total;
    return IH_OK;
}

/* ---------------------------------------------------------------- a suspension on its design geometry */

struct ih_fixed_body { pm_model m; };

ih_status ih_fixed_body_create(const ih_suspension_def *s, const ih_vehicle_def *v, ih_fixed_body **out) {
    if (!out) { ih_set_error("ih_fixed_body_create: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (!s) { ih_set_error("ih_fixed_body_create: s is NULL"); return IH_ERR_INPUT; }
    defs3 *d;
    ih_status st = defs_in("ih_fixed_body_create", NULL, v, s, 0, &d);
    if (st != IH_OK) return st;
    ih_fixed_body *b = calloc(1, sizeof *b);
    if (!b) { free(d); ih_set_error("ih_fixed_body_create: out of memory"); return IH_ERR_IO; }
    int rc = pm_model_init(&b->m, &d->s, v ? &d->v : NULL);
    free(d);
    if (rc != 0) { free(b); return IH_ERR_INPUT; }
    *out = b;
    return IH_OK;
}

void ih_fixed_body_free(ih_fixed_body *b) { free(b); }
int ih_fixed_body_has_geometry(const ih_fixed_body *b) { return b && b->m.has_geometry; }
int ih_fixed_body_groups(const ih_fixed_body *b) { return b ? b->m.net.ngroup : 0; }
int ih_fixed_body_nodes(const ih_fixed_body *b) { return b ? b->m.net.nnode : 0; }
int ih_fixed_body_edges(const ih_fixed_body *b) { return b ? b->m.net.nedge : 0; }

const char *ih_fixed_body_node(const ih_fixed_body *b, int i, int *group) {
    if (!b || i < 0 || i >= b->m.net.nnode) return NULL;
    if (group) *group = b->m.net.node[i].group;
    return b->m.net.node[i].name;
}

int ih_fixed_body_port3_piped(const ih_fixed_body *b, int corner) {
    return b && corner >= 0 && corner < b->m.net.nstrut ? b->m.net.port3_piped[corner] != 0 : -1;
}

/* b, a mode and an amplitude or speed (|x| <= 10) the calls take: IH_OK or IH_ERR_INPUT. */
static ih_status body_args(const char *fn, const ih_fixed_body *b, ih_body_mode mode, double x, const void *out) {
    if (!b || !out) { ih_set_error("%s: b or out is NULL", fn); return IH_ERR_INPUT; }
    if ((int)mode < 0 || (int)mode > 3) { ih_set_error("%s: mode %d (valid: IH_BODY_BOUNCE .. IH_BODY_WARP)", fn, (int)mode); return IH_ERR_INPUT; }
    if (b->m.naxle != 2) {
        ih_set_error("%s: the front/rear mode properties are of two axles; this suspension has %d (the %d modes: "
                     "ih_fixed_body_mode_*)", fn, b->m.naxle, b->m.ns);
        return IH_ERR_INPUT;
    }
    if (!isfinite(x) || fabs(x) > 10) { ih_set_error("%s: %g (valid: |x| <= 10)", fn, x); return IH_ERR_INPUT; }
    return IH_OK;
}

ih_status ih_fixed_body_stiffness_sized(const ih_fixed_body *b, ih_body_mode mode, double x_m, ih_body_stiffness *out,
                                        size_t out_size) {
    if (body_args("ih_fixed_body_stiffness", b, mode, x_m, out) != IH_OK ||
        ih_check_size("ih_fixed_body_stiffness", "out_size", out_size, sizeof *out) != IH_OK)
        return IH_ERR_INPUT;
    pm_stiffness k;
    if (pm_stiffness_at(&b->m, (pm_mode)mode, x_m, &k) != 0) {
        ih_set_error("ih_fixed_body_stiffness: %s at %g m: a gas volume vanishes there", pm_mode_name[mode], x_m);
        return IH_ERR_SOLVER;
    }
    *out = (ih_body_stiffness){ sizeof *out, k.k_front, k.k_rear, k.k_total, k.k_series, k.rsdr };
    return IH_OK;
}

ih_status ih_fixed_body_damping(const ih_fixed_body *b, ih_body_mode mode, double v_mps, double *out) {
    if (body_args("ih_fixed_body_damping", b, mode, v_mps, out) != IH_OK) return IH_ERR_INPUT;
    double d[2];
    if (pm_damping_at(&b->m, (pm_mode)mode, v_mps, d) != 0) {
        ih_set_error("ih_fixed_body_damping: %s at %g m/s: no flow solution", pm_mode_name[mode], v_mps);
        return IH_ERR_SOLVER;
    }
    out[0] = d[0], out[1] = d[1];
    return IH_OK;
}

int ih_fixed_body_axles(const ih_fixed_body *b) { return b ? b->m.naxle : 0; }
int ih_fixed_body_mode_count(const ih_fixed_body *b) { return b ? pm_mode_count(&b->m) : 0; }
const char *ih_fixed_body_mode_name(const ih_fixed_body *b, int mode) { return b ? pm_mode_label(&b->m, mode) : NULL; }

/* b, a mode of its and an amplitude or speed |x| <= 10: IH_OK or IH_ERR_INPUT. */
static ih_status mode_args(const char *fn, const ih_fixed_body *b, int mode, double x) {
    if (!b) { ih_set_error("%s: b is NULL", fn); return IH_ERR_INPUT; }
    if (mode < 0 || mode >= b->m.ns) { ih_set_error("%s: mode %d (valid: 0 .. %d)", fn, mode, b->m.ns - 1); return IH_ERR_INPUT; }
    if (!isfinite(x) || fabs(x) > 10) { ih_set_error("%s: %g (valid: |x| <= 10)", fn, x); return IH_ERR_INPUT; }
    return IH_OK;
}

ih_status ih_fixed_body_mode_shape(const ih_fixed_body *b, int mode, double *defl) {
    if (mode_args("ih_fixed_body_mode_shape", b, mode, 0.0) != IH_OK) return IH_ERR_INPUT;
    if (!defl) { ih_set_error("ih_fixed_body_mode_shape: defl is NULL"); return IH_ERR_INPUT; }
    for (int c = 0; c < b->m.ns; c++) defl[c] = b->m.shape[mode][c];
    return IH_OK;
}

ih_status ih_fixed_body_mode_stiffness(const ih_fixed_body *b, int mode, double x_m, double *k_axle, double *k_total,
                                       double *k_fixed) {
    if (mode_args("ih_fixed_body_mode_stiffness", b, mode, x_m) != IH_OK) return IH_ERR_INPUT;
    if (!k_total) { ih_set_error("ih_fixed_body_mode_stiffness: k_total is NULL"); return IH_ERR_INPUT; }
    pm_modek k;
    if (pm_mode_stiffness(&b->m, mode, x_m, &k) != 0) {
        ih_set_error("ih_fixed_body_mode_stiffness: %s at %g m: a gas volume vanishes there, or the body is not held",
                     pm_mode_label(&b->m, mode), x_m);
        return IH_ERR_SOLVER;
    }
    for (int a = 0; k_axle && a < b->m.naxle; a++) k_axle[a] = k.k_axle[a];
    *k_total = k.k_total;
    if (k_fixed) *k_fixed = k.k_fixed;
    return IH_OK;
}

ih_status ih_fixed_body_mode_damping(const ih_fixed_body *b, int mode, double v_mps, double *f_axle, double *f_total) {
    if (mode_args("ih_fixed_body_mode_damping", b, mode, v_mps) != IH_OK) return IH_ERR_INPUT;
    if (!f_total) { ih_set_error("ih_fixed_body_mode_damping: f_total is NULL"); return IH_ERR_INPUT; }
    double fa[IH_MAX_AXLE];
    if (pm_mode_damping(&b->m, mode, v_mps, fa, f_total) != 0) {
        ih_set_error("ih_fixed_body_mode_damping: %s at %g m/s: no flow solution", pm_mode_label(&b->m, mode), v_mps);
        return IH_ERR_SOLVER;
    }
    for (int a = 0; f_axle && a < b->m.naxle; a++) f_axle[a] = fa[a];
    return IH_OK;
}

/* --vary changes struts only: applied to the engine's copy, then written back into s's struts. */
ih_status ih_suspension_vary(ih_suspension_def *s, const char *spec) {
    if (!s || !spec) { ih_set_error("ih_suspension_vary: s or spec is NULL"); return IH_ERR_INPUT; }
    def_suspension *e = malloc(sizeof *e);
    if (!e) { ih_set_error("ih_suspension_vary: out of memory"); return IH_ERR_IO; }
    ih_status st = defs_suspension_in("ih_suspension_vary", s, e);
    if (st == IH_OK && pm_apply_vary(e, spec) != 0) st = IH_ERR_INPUT;
    for (int c = 0; st == IH_OK && c < e->nstrut; c++) s->strut[c] = e->strut[c];
    free(e);
    return st;
}

double ih_vpi(double bounce, double roll, double pitch, double warp) { return pm_vpi(bounce, roll, pitch, warp); }

/* ---------------------------------------------------------------- sizing */

ih_status ih_size(const ih_suspension_def *design, ih_suspension_def *out, char *report, size_t len) {
    if (!design || !out || !report || len == 0) { ih_set_error("ih_size: NULL design, out or report"); return IH_ERR_INPUT; }
    defs3 *d;
    ih_status st = defs_in("ih_size", NULL, NULL, design, 1, &d);
    if (st != IH_OK) return st;
    def_suspension *sized = malloc(sizeof *sized);
    if (!sized) st = IH_ERR_IO, ih_set_error("ih_size: out of memory");
    else if ((st = an_size(&d->s, sized, report, len)) == IH_OK) st = defs_suspension_out(sized, out);
    free(sized);
    free(d);
    return st;
}

ih_status an_size(const def_suspension *design, def_suspension *out, char *report, size_t len) {
    return sz_size(design, out, report, len) != 0 ? IH_ERR_INPUT : IH_OK;
}
