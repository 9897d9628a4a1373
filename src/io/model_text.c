/* Definitions written back as INI texts, from the same key tables the loaders read (io/model_files.c),
 * for ih_model_create and the ih_*_to_ini functions.
 * Invariants: a written text loads back to the same definition bit for bit: doubles to 17
 * significant digits, enums by their names, the bump track mask by its name, the scenario's speed in
 * m/s (and the SIS speed), paths made absolute (they resolve to themselves from any folder). A key equal to its value in
 * a fresh section (the loader's default) is left out, so keys that only make sense with others (a
 * valve's crack pressure without its area) are never written alone; required keys always are. A
 * text field INI cannot carry (a line break, a control byte, blanks at its ends, a ';' after a blank)
 * is refused, never cut or escaped. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/model_files.h"
#include "vehicle/vehicle.h"

typedef struct { FILE *f; const ihini_schema *schema; int bad, design; } tx; /* design: required keys may be absent */

/* A string INI reads back as written (inih strips blanks at the ends and ends a value at " ;"). */
static int carries(const char *s) {
    size_t n = strlen(s);
    if (n && (s[0] == ' ' || s[0] == '\t' || s[n - 1] == ' ' || s[n - 1] == '\t')) return 0;
    for (size_t i = 0; i < n; i++) {
        if ((unsigned char)s[i] < 0x20 && s[i] != '\t') return 0;
        if (s[i] == ';' && i > 0 && (s[i - 1] == ' ' || s[i - 1] == '\t')) return 0;
    }
    return 1;
}

static int fail(tx *t, const char *sec, const char *key, const char *why) {
    if (!t->bad) ih_set_error("a %s definition: [%s] %s %s", t->schema->kind, sec, key, why);
    t->bad = 1;
    return -1;
}

/* Same value in both objects (NaN equals NaN: an unset optional number). */
static int same(const ihini_key *k, const char *a, const char *b) {
    switch (k->kind) {
    case IHINI_DOUBLE: {
        double x = *(const double *)a, y = *(const double *)b;
        return (isnan(x) && isnan(y)) || memcmp(&x, &y, sizeof x) == 0;
    }
    case IHINI_LONG: return *(const long *)a == *(const long *)b;
    case IHINI_STRING: return strncmp(a, b, k->size) == 0;
    default: return *(const int *)a == *(const int *)b;
    }
}

static int count_choices(const char *const *c) {
    int n = 0;
    while (c[n]) n++;
    return n;
}

static void write_key(tx *t, const char *sec, const ihini_key *k, const char *field) {
    switch (k->kind) {
    case IHINI_DOUBLE: {
        double v = *(const double *)field;
        if (!isfinite(v)) { fail(t, sec, k->name, "is not a finite number"); return; }
        fprintf(t->f, "%s = %.17g\n", k->name, v);
        return;
    }
    case IHINI_LONG: fprintf(t->f, "%s = %ld\n", k->name, *(const long *)field); return;
    case IHINI_BOOL: fprintf(t->f, "%s = %s\n", k->name, *(const int *)field ? "true" : "false"); return;
    case IHINI_ENUM: {
        int i = *(const int *)field;
        if (i < 0 || i >= count_choices(k->choices)) { fail(t, sec, k->name, "is not one of the key's choices"); return; }
        fprintf(t->f, "%s = %s\n", k->name, k->choices[i]);
        return;
    }
    case IHINI_STRING:
        if (!memchr(field, '\0', k->size)) { fail(t, sec, k->name, "is not terminated within its buffer"); return; }
        if (!carries(field)) { fail(t, sec, k->name, "holds a line break, a control byte, blanks at an end or ' ;' (an INI value cannot)"); return; }
        fprintf(t->f, "%s = %s\n", k->name, field);
        return;
    }
}

/* [name] and its keys from obj; with dflt, the keys equal to it (and not required) left out. */
static void section(tx *t, const char *name, const void *obj, const void *dflt) {
    const ihini_section *s = ihini_find_section(t->schema, name);
    if (!s) { fail(t, name, "", "(internal: no such section)"); return; }
    fprintf(t->f, "[%s]\n", name);
    for (const ihini_key *k = s->keys; k->name; k++) {
        const char *a = (const char *)obj + k->offset;
        if (k->kind == IHINI_STRING && !memchr(a, '\0', k->size)) { write_key(t, name, k, a); continue; } /* refused there */
        if (dflt && (!(k->flags & IHINI_REQUIRED) || t->design) && same(k, a, (const char *)dflt + k->offset)) continue;
        if (k->kind == IHINI_STRING && !a[0] && !(k->flags & IHINI_REQUIRED)) continue;
        write_key(t, name, k, a);
    }
    fprintf(t->f, "\n");
}

/* An absolute path for a path field ("" stays ""; one that does not exist is kept, and its
 * loader names it); -1 when the field is not terminated within its buffer. */
static int absolute(tx *t, const char *sec, const char *key, char *path, size_t len) {
    char buf[PATH_MAX];
    if (!memchr(path, '\0', len)) return fail(t, sec, key, "is not terminated within its buffer");
    if (path[0] && path[0] != '/' && realpath(path, buf) && strlen(buf) < len) snprintf(path, len, "%s", buf);
    return 0;
}

/* The text of the memory stream (its buffer is set on fclose), or IH_ERR_IO / IH_ERR_INPUT (t->bad, message set). */
static ih_status finish(tx *t, char **buf, char **text) {
    if (fclose(t->f) != 0 || !*buf) { free(*buf); ih_set_error("out of memory writing a definition"); return IH_ERR_IO; }
    if (t->bad) { free(*buf); return IH_ERR_INPUT; }
    *text = *buf;
    return IH_OK;
}

static int open_text(tx *t, const ihini_schema *schema, char **buf, size_t *len, char **text) {
    *text = NULL;
    *buf = NULL;
    t->schema = schema;
    t->bad = 0;
    t->design = 0;
    t->f = open_memstream(buf, len);
    if (!t->f) ih_set_error("out of memory writing a definition");
    return t->f ? 0 : -1;
}

ih_status ih_vehicle_text_of(const def_vehicle *v, char **text) {
    tx t;
    char *buf;
    size_t len;
    if (open_text(&t, &ih_vehicle_schema, &buf, &len, text) != 0) return IH_ERR_IO;
    def_vehicle w = *v, d0 = def_vehicle_default();
    /* two axles: [axle.front], [axle.rear] placed by lf_m, lr_m (x_m unused); more: numbered, each
     * placed by its x_m, lf_m and lr_m following from them */
    for (int a = 0; a < IH_MAX_AXLE; a++) {
        if (w.naxle == 2) w.axle[a].x_m = 0.0;
        else d0.axle[a].x_m = NAN; /* written whatever its value (0: an axle under the CG) */
    }
    if (w.naxle > 2) w.lf_m = d0.lf_m, w.lr_m = d0.lr_m;
    section(&t, "vehicle", &w, &d0);
    section(&t, "body", &w, &d0);
    char sec[24];
    for (int a = 0; a < w.naxle && a < IH_MAX_AXLE; a++) {
        vh_axle_section(&w, a, sec, sizeof sec);
        if (absolute(&t, sec, "tyre_file", w.axle[a].tyre_file, sizeof w.axle[a].tyre_file) == 0)
            section(&t, sec, &w.axle[a], &d0.axle[a]);
    }
    return finish(&t, &buf, text);
}

/* The pipes by their port names, as the loader reads them. */
static void pipes_to_stage(susp_stage *st) {
    for (int k = 0; k < st->def.npipe; k++) {
        const ih_pipe_def *p = &st->def.pipe[k];
        pipe_stage *q = &st->pipe[k];
        int ok = p->corner_a >= 0 && p->corner_a < st->def.nstrut && p->corner_b >= 0 && p->corner_b < st->def.nstrut;
        int na = st->def.nstrut / 2;
        snprintf(q->from, sizeof q->from, "%s.%d", ok ? ih_station_name(na, p->corner_a) : "?", p->port_a);
        snprintf(q->to, sizeof q->to, "%s.%d", ok ? ih_station_name(na, p->corner_b) : "?", p->port_b);
        q->length_m = p->length_m;
        q->diameter_m = p->diameter_m;
        q->inertance = p->inertance;
    }
}

static void suspension_sections(tx *t, susp_stage *st, const susp_stage *s0) {
    int na = st->def.nstrut / 2;
    section(t, "suspension", st, s0);
    section(t, "fluid", &st->def.fluid, &s0->def.fluid);
    if (st->def.design.present) {
        /* the per-axle keys of its form: front/rear for two axles, numbered (the stage's) for more */
        design_stage d = { .d = st->def.design }, d0 = { .d = s0->def.design };
        for (int a = 0; d.d.naxle > 2 && a < d.d.naxle; a++) d.m_num_kg[a] = d.d.m_corner_kg[a], d.ts_num_m[a] = d.d.ts_m[a];
        for (int a = 0; d.d.naxle > 2 && a < 2; a++) d.d.m_corner_kg[a] = d0.d.m_corner_kg[a], d.d.ts_m[a] = d0.d.ts_m[a];
        section(t, "design", &d, &d0);
    }
    if (st->def.vpi.present) section(t, "vpi", &st->def.vpi, &s0->def.vpi);
    for (int c = 0; c < st->def.nstrut; c++) {
        char name[32];
        snprintf(name, sizeof name, "strut.%s", ih_station_name(na, c));
        section(t, name, &st->def.strut[c], &s0->def.strut[c]);
    }
    static const pipe_stage none; /* a design's pipes may leave their sizes to `ihsim size` */
    for (int k = 0; k < st->def.npipe; k++) {
        char name[32];
        snprintf(name, sizeof name, "pipe.%d", k + 1);
        section(t, name, &st->pipe[k], t->design ? &none : NULL);
    }
    for (int a = 0; a < st->def.nstrut / 2; a++) { /* +0 is no bar; anything else (NaN, negative, -0) goes to the loader's check */
        double k = st->def.bar_Nm_per_rad[a], zero = 0.0;
        char bar[16];
        if (na == 2) snprintf(bar, sizeof bar, "bar.%s", a ? "rear" : "front");
        else snprintf(bar, sizeof bar, "bar.%d", a + 1);
        if (memcmp(&k, &zero, sizeof k) != 0) section(t, bar, &st->def.bar_Nm_per_rad[a], NULL);
    }
}

static ih_status suspension_text(const def_suspension *s, int design, char **text);

ih_status ih_suspension_text_of(const def_suspension *s, char **text) { return suspension_text(s, 0, text); }

/* A design input (`ihsim size`): the sizes it leaves at 0 are left out, as its file would. */
static ih_status design_text_of(const def_suspension *s, char **text) { return suspension_text(s, 1, text); }

static ih_status suspension_text(const def_suspension *s, int design, char **text) {
    tx t;
    char *buf;
    size_t len;
    if (s->npipe < 0 || s->npipe > IH_MAX_PIPES) { ih_set_error("a suspension definition: npipe = %d (valid: 0..%d)", s->npipe, IH_MAX_PIPES); return IH_ERR_INPUT; }
    susp_stage *st = calloc(2, sizeof *st);
    if (!st || open_text(&t, &ih_suspension_schema, &buf, &len, text) != 0) { free(st); ih_set_error("out of memory writing a definition"); return IH_ERR_IO; }
    t.design = design;
    st[0].def = *s;
    st[1].def = def_suspension_default();
    pipes_to_stage(&st[0]);
    suspension_sections(&t, &st[0], &st[1]);
    free(st);
    return finish(&t, &buf, text);
}

/* The scenario's fields that the keys hold in another form (table text, paths, units, masks);
 * -1 with the message set. */
static int scenario_to_stage(tx *t, scen_stage *st, scen_stage *s0) {
    def_scenario *d = &st->def;
    st->speed_mps = d->speed_mps;
    s0->speed_mps = NAN;                       /* always written: exactly one speed key is needed */
    if (d->road.random_class > 0) s0->def.road.random_taper_m = NAN; /* else the loader's default taper */
    if (memcmp(&d->steer.sis_speed_mps, &s0->def.steer.sis_speed_mps, sizeof(double)) != 0) {
        st->sis_speed_mps = d->steer.sis_speed_mps; /* in m/s, exactly; written whatever its value */
        s0->sis_speed_mps = NAN;
    }
    if (absolute(t, "road", "csv_file", d->road.csv_path, sizeof d->road.csv_path) != 0 ||
        absolute(t, "steer", "csv_file", d->steer.csv_path, sizeof d->steer.csv_path) != 0)
        return -1;
    snprintf(st->csv, sizeof st->csv, "%s", d->road.csv_path);
    snprintf(st->steer_csv, sizeof st->steer_csv, "%s", d->steer.csv_path);
    if (d->steer.ntable < 0 || d->steer.ntable > IH_MAX_TABLE) return fail(t, "steer", "table", "has a row count outside 0..64");
    size_t n = 0;
    for (int i = 0; i < d->steer.ntable && n < sizeof st->steer_table; i++)
        n += (size_t)snprintf(st->steer_table + n, sizeof st->steer_table - n, "%s%.17g:%.17g", i ? ", " : "",
                              d->steer.table_t[i], d->steer.table_deg[i]);
    return n < sizeof st->steer_table ? 0 : fail(t, "steer", "table", "is longer than a table key holds");
}

static void scenario_sections(tx *t, scen_stage *st, const scen_stage *s0) {
    static const char *const plain[] = { "scenario", "road", "steer", "brake", "speed", "stop", "output", "comfort" };
    for (size_t i = 0; i < sizeof plain / sizeof *plain; i++) section(t, plain[i], st, s0);
    section(t, "solver", &st->def.solver, &s0->def.solver);
    ih_bump_def fresh = { .shape = 0, .track = 2, .start_m = NAN, .length_m = NAN, .height_m = NAN }; /* bind_bump's */
    for (int i = 0; i < st->def.road.nbump; i++) {
        char name[32];
        ih_bump_def b = st->def.road.bump[i];
        b.track -= 1; /* IH_TRACK_* mask -> index of its name */
        snprintf(name, sizeof name, "bump.%d", i + 1);
        section(t, name, &b, &fresh);
    }
}

ih_status ih_scenario_text_of(const def_scenario *c, char **text) {
    tx t;
    char *buf;
    size_t len;
    if (c->road.nbump < 0 || c->road.nbump > IH_MAX_BUMPS) { ih_set_error("a scenario definition: road.nbump = %d (valid: 0..%d)", c->road.nbump, IH_MAX_BUMPS); return IH_ERR_INPUT; }
    scen_stage *st = calloc(2, sizeof *st);
    if (!st || open_text(&t, &ih_scenario_schema, &buf, &len, text) != 0) { free(st); ih_set_error("out of memory writing a definition"); return IH_ERR_IO; }
    st[0].def = *c;
    st[1].def = def_scenario_default();
    if (scenario_to_stage(&t, &st[0], &st[1]) == 0) scenario_sections(&t, &st[0], &st[1]);
    free(st);
    return finish(&t, &buf, text);
}

/* ---------------------------------------------------------------- checks of definitions */

/* One definition through its text and its loader (every check a file gets), into a scratch copy. */
static ih_status check_one(int kind, const void *def) {
    static const char *const name[4] = { "(scenario definition)", "(vehicle definition)", "(suspension definition)",
                                         "(design definition)" };
    char *text = NULL;
    ih_status st = kind == 0 ? ih_scenario_text_of(def, &text) : kind == 1 ? ih_vehicle_text_of(def, &text)
                 : kind == 2 ? ih_suspension_text_of(def, &text) : design_text_of(def, &text);
    if (st != IH_OK) return st;
    union { def_scenario c; def_vehicle v; def_suspension s; } *out = calloc(1, sizeof *out); /* whichever kind */
    if (!out) { free(text); ih_set_error("out of memory checking a definition"); return IH_ERR_IO; }
    if (kind == 0) st = ih_scenario_load_src(name[0], text, 1, NULL, 0, &out->c);
    else if (kind == 1) st = ih_vehicle_load_src(name[1], text, NULL, 0, &out->v);
    else if (kind == 2) st = ih_suspension_load_src(name[2], text, NULL, 0, &out->s);
    else st = ih_suspension_load_design_src(name[3], text, &out->s);
    free(out);
    free(text);
    return st;
}

ih_status ih_defs_check(const def_scenario *c, const def_vehicle *v, const def_suspension *s, int design) {
    ih_status st = IH_OK;
    if (c) st = check_one(0, c);
    if (st == IH_OK && v) st = check_one(1, v);
    if (st == IH_OK && s) st = check_one(design ? 3 : 2, s);
    return st;
}
