/* libFuzzer target: the public API end to end. The first byte picks the input's use (mod 3): 0,
 * the rest is a scenario text (with the shipped truck and C1 as vehicle and suspension); 1, it is
 * up to 8 assignments (one per line) applied with ih_model_set to scenarios/flat.ini's model; 2,
 * bytes written over one of flat.ini's three definitions (the second byte picks which, the next
 * two the offset), then ih_model_create (unterminated strings, wild counts and NaNs included).
 * Then a run of at most 0.2 s simulated and 2 s of wall clock, without files. Every input must end
 * in a status with a message when not IH_OK, finite summary numbers when the run started, and
 * *summary_json NULL when it did not; never a crash, a hang or a sanitizer report. Run by make
 * fuzz (fuzz/README.md). */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

static char *vehicle_ini, *suspension_ini, root[4096];

static char *slurp(const char *rel) {
    char p[4200];
    snprintf(p, sizeof p, "%s/%s", root, rel);
    FILE *f = fopen(p, "rb");
    if (!f) { perror(p); abort(); }
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    char *t = calloc((size_t)n + 1, 1);
    if (!t || fread(t, 1, (size_t)n, f) != (size_t)n) abort();
    fclose(f);
    return t;
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    const char *r = getenv("IHSIM_FUZZ_ROOT");
    snprintf(root, sizeof root, "%s", r ? r : "../..");
    vehicle_ini = slurp("models/vehicles/truck_2axle.ini");
    suspension_ini = slurp("models/suspensions/C1.ini");
    return 0;
}

/* The pointers and counts of the definitions put back after bytes were written over them: what
 * they point at is the caller's promise (the library cannot check a pointer), their contents and
 * every scalar are what the library must check. */
static void keep_parts(char *const tyre_file[2], ih_scenario_def *sc, const ih_scenario_def *o, ih_vehicle_def *v, const ih_vehicle_def *ov,
                       ih_suspension_def *s, const ih_suspension_def *os) {
    sc->size = o->size, sc->alloc = o->alloc;
    sc->name = o->name, sc->path = o->path, sc->vehicle_path = o->vehicle_path, sc->suspension_path = o->suspension_path;
    sc->road.nbump = o->road.nbump, sc->road.bump = o->road.bump, sc->road.csv_path = o->road.csv_path;
    sc->steer.ntable = o->steer.ntable, sc->steer.table_t = o->steer.table_t, sc->steer.table_deg = o->steer.table_deg;
    sc->steer.csv_path = o->steer.csv_path;
    v->size = ov->size, v->alloc = ov->alloc, v->name = ov->name, v->path = ov->path, v->naxle = ov->naxle, v->axle = ov->axle;
    for (int a = 0; a < v->naxle; a++) v->axle[a].tyre_file = tyre_file[a];
    s->size = os->size, s->alloc = os->alloc, s->name = os->name, s->path = os->path;
    s->design.naxle = os->design.naxle, s->design.m_corner_kg = os->design.m_corner_kg, s->design.ts_m = os->design.ts_m;
    s->design.bar_match = os->design.bar_match, s->design.note = os->design.note;
    s->nstrut = os->nstrut, s->strut = os->strut, s->npipe = os->npipe, s->pipe = os->pipe;
    s->naxle = os->naxle, s->bar_Nm_per_rad = os->bar_Nm_per_rad;
}

/* flat.ini's definitions (deep copies) with data[3..] written at offset data[1..2] of the part
 * data[0] picks (a top-level struct, the axles, the struts or the pipes), then ih_model_create. */
static ih_model *model_of_defs(const uint8_t *data, size_t size, const char *flat) {
    ih_model *base = NULL, *m = NULL;
    if (size < 3 || ih_model_load(flat, NULL, 0, &base) != IH_OK) return NULL;
    ih_scenario_def sc, sc0;
    ih_vehicle_def v, v0;
    ih_suspension_def s, s0;
    if (ih_scenario_def_copy(ih_model_scenario(base), &sc) != IH_OK || ih_vehicle_def_copy(ih_model_vehicle(base), &v) != IH_OK ||
        ih_suspension_def_copy(ih_model_suspension(base), &s) != IH_OK)
        abort();
    ih_model_free(base);
    sc0 = sc, v0 = v, s0 = s;
    char *tyre_file[2] = { v.axle[0].tyre_file, v.axle[1].tyre_file };
    void *obj[6] = { &sc, &v, &s, v.axle, s.strut, s.pipe };
    size_t len[6] = { sizeof sc, sizeof v, sizeof s, sizeof *v.axle * (size_t)v.naxle, sizeof *s.strut * (size_t)s.nstrut,
                      sizeof *s.pipe * (size_t)s.npipe };
    int k = data[0] % 6;
    if (len[k] > 0) {
        size_t off = ((size_t)data[1] << 8 | data[2]) % len[k];
        size_t n = size - 3 < len[k] - off ? size - 3 : len[k] - off;
        memcpy((char *)obj[k] + off, data + 3, n);
    }
    keep_parts(tyre_file, &sc, &sc0, &v, &v0, &s, &s0);
    if (ih_model_create(&sc, &v, &s, &m) != IH_OK && !ih_last_error()[0]) abort(); /* an error without a message */
    ih_scenario_def_release(&sc);
    ih_vehicle_def_release(&v);
    ih_suspension_def_release(&s);
    return m;
}

static ih_model *model_of(const uint8_t *data, size_t size) {
    char *t = malloc(size + 1);
    if (!t) abort();
    memcpy(t, data, size);
    t[size] = '\0';
    ih_model *m = NULL;
    char flat[4200];
    snprintf(flat, sizeof flat, "%s/scenarios/flat.ini", root);
    if (size > 0 && data[0] % 3 == 2) {
        free(t);
        return model_of_defs(data + 1, size - 1, flat);
    }
    if (size > 0 && data[0] % 3 == 0) {
        if (ih_model_load_strings(t + 1, vehicle_ini, suspension_ini, root, &m) != IH_OK && !ih_last_error()[0]) abort();
    } else if (ih_model_load(flat, NULL, 0, &m) == IH_OK) {
        int nset = 0;
        for (char *p = t + (size > 0), *nl; p && *p && nset < 8; p = nl ? nl + 1 : NULL, nset++) {
            nl = strchr(p, '\n');
            if (nl) *nl = '\0';
            if (ih_model_set(m, p) != IH_OK && !ih_last_error()[0]) abort(); /* an error without a message */
        }
    }
    free(t);
    return m;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size > 65536) return 0;
    ih_model *m = model_of(data, size);
    if (!m) return 0;
    /* bounded: 0.2 s simulated, 2 s of wall clock, no pre-run of a fishhook longer than that */
    if (ih_model_set(m, "scenario.duration_s=0.2") != IH_OK || ih_model_set(m, "solver.max_wall_s=2") != IH_OK) {
        ih_model_free(m);
        return 0;
    }
    ih_run_options o = ih_run_default_options();
    char *js = (char *)"unset";
    o.summary_json = &js;
    ih_summary s;
    ih_status st = ih_model_run(m, &o, &s);
    if (st != IH_OK && !ih_last_error()[0]) abort();
    if (st == IH_OK && (!js || !isfinite(s.az_rms_mps2) || !isfinite(s.roll_max_deg))) abort();
    if (js && !strcmp(js, "unset")) abort(); /* the header: NULL if the run did not start */
    ih_free(js);
    ih_model_free(m);
    return 0;
}
