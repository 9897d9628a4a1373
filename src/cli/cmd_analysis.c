/* `ihsim size`, `ihsim analyze` and `ihsim props`: the paper's analyses from the command line.
 * Invariant: every command works on a suspension file alone (geometry from its [design]) and
 * takes --vehicle FILE to override the geometry; outputs go to stdout or, with -o, to a file
 * written under a temporary name and renamed; size writes only a suspension the loader accepts
 * (read back and checked before it is committed). */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ihsim/ihsim_analysis.h"
#include "args.h"
#include "commands.h"

#define MAX_VARY 8
#define MAX_SET 64

typedef struct opts {
    const char *cmd;
    const char *file, *vehicle, *out, *mode, *defl, *vel;
    const char *vary[MAX_VARY], *set[MAX_SET];
    int nvary, nset, json, road_class;
} opts;

static const char usage_size[] =
    "usage: ihsim size DESIGN [-o SUSPENSION.ini]\n"
    "  Size a suspension from its design input (models/designs/): areas for the load, gas volumes for\n"
    "  the bounce frequency, valves for the damping ratios, bars to match another file (docs/ANALYSIS.md).\n"
    "  -o, --out FILE   write the suspension file there (atomically), else to stdout\n"
    "  --max-wall-s S   stop (exit 1, no output file) after S seconds of wall-clock time (default 3600)\n"
    "  -h, --help       this text\n"
    "exit: 0 ok, 2 bad input or targets that cannot be met, 3 I/O error\n";
static const char usage_analyze[] =
    "usage: ihsim analyze FILE [--json] [--vehicle V] [--vary SPEC]... [--set K=V]... [-o OUT]\n"
    "  FILE: a suspension or a scenario. Feasibility (DOF, LESIS order), VPI, mode stiffness, bounce\n"
    "  frequencies and damping; for a scenario also the modes and the static compliance at trim.\n"
    "  --json           JSON instead of text\n"
    "  --vehicle V      take the geometry from vehicle file V instead of the suspension's [design]\n"
    "  --vary SPEC      e.g. fl.A3,fr.A3=+20% (A1, A3 or V40; load capacity and static pressure kept)\n"
    "  --set K=V        change a key of a scenario's files, as ihsim run --set (scenarios only)\n"
    "  --road-class X   a scenario's modes with the valves equivalent-linearised for ISO 8608 class X\n"
    "                   (A..H) at the scenario speed; without it, the tangent at rest (laminar valves)\n"
    "  -o, --out FILE   write there (atomically), else to stdout\n"
    "  --max-wall-s S   stop (exit 1, no output file) after S seconds of wall-clock time (default 3600)\n"
    "  -h, --help       this text\n"
    "exit: 0 ok, 2 bad input, 3 I/O error\n";
static const char usage_props[] =
    "usage: ihsim props FILE --mode bounce|roll|pitch|warp [--defl MIN:MAX:N | --vel MIN:MAX:N]\n"
    "                   [--vehicle V] [--vary SPEC]... [-o OUT.csv]\n"
    "  Fixed-body stiffness (default --defl -0.1:0.1:201, m at the struts) or damping (--vel, m/s)\n"
    "  of one mode as CSV (columns in docs/ANALYSIS.md). Three or more axles: --mode bounce, roll,\n"
    "  pitch, twist1 .. twistN-1 or bend2 .. bendN-1 (N axles; no warp).\n"
    "  -o, --out FILE   write there (atomically), else to stdout\n"
    "  --max-wall-s S   stop (exit 1, no output file) after S seconds of wall-clock time (default 3600)\n"
    "  -h, --help       this text\n"
    "exit: 0 ok, 2 bad input, 3 I/O error\n";

enum { OPT_JSON = 1000, OPT_VEHICLE, OPT_MODE, OPT_DEFL, OPT_VEL, OPT_VARY, OPT_CLASS, OPT_SET };

static int on_opt(void *user, int c, const char *arg) {
    opts *o = user;
    switch (c) {
    case 'o': o->out = arg; break;
    case OPT_JSON: o->json = 1; break;
    case OPT_VEHICLE: o->vehicle = arg; break;
    case OPT_MODE: o->mode = arg; break;
    case OPT_DEFL: o->defl = arg; break;
    case OPT_VEL: o->vel = arg; break;
    case OPT_CLASS:
        if (strlen(arg) != 1 || !strchr("ABCDEFGH", arg[0])) { char eb[IH_ECHO_LEN]; return cli_error(o->cmd, "--road-class '%s' (valid: A..H, ISO 8608)", ih_echo(arg, eb, sizeof eb)); }
        o->road_class = arg[0] - 'A' + 1;
        break;
    case OPT_SET:
        if (o->nset == MAX_SET) return cli_error(o->cmd, "at most %d --set options", MAX_SET);
        o->set[o->nset++] = arg;
        break;
    case OPT_VARY:
        if (o->nvary == MAX_VARY) return cli_error(o->cmd, "at most %d --vary options", MAX_VARY);
        o->vary[o->nvary++] = arg;
        break;
    }
    return 0;
}

/* Parse the options of size (which has only -o), analyze or props. 0, 1 (help shown) or -1. */
static int parse_opts(const char *cmd, int argc, char **argv, opts *o) {
    static const struct option all[] = { { "out", required_argument, NULL, 'o' }, { "json", no_argument, NULL, OPT_JSON },
                                          { "vehicle", required_argument, NULL, OPT_VEHICLE },
                                          { "vary", required_argument, NULL, OPT_VARY }, { "mode", required_argument, NULL, OPT_MODE },
                                          { "defl", required_argument, NULL, OPT_DEFL }, { "vel", required_argument, NULL, OPT_VEL },
                                          { NULL, 0, NULL, 0 } };
    static const struct option out_only[] = { { "out", required_argument, NULL, 'o' }, { NULL, 0, NULL, 0 } };
    static const struct option no_props[] = { { "out", required_argument, NULL, 'o' }, { "json", no_argument, NULL, OPT_JSON },
                                               { "road-class", required_argument, NULL, OPT_CLASS },
                                               { "set", required_argument, NULL, OPT_SET },
                                               { "vehicle", required_argument, NULL, OPT_VEHICLE },
                                               { "vary", required_argument, NULL, OPT_VARY }, { NULL, 0, NULL, 0 } };
    memset(o, 0, sizeof *o);
    o->cmd = cmd;
    int size = !strcmp(cmd, "size"), props = !strcmp(cmd, "props");
    const cli_parse p = { cmd, size ? usage_size : props ? usage_props : usage_analyze, "o:",
                          size ? out_only : props ? all : no_props, 1, 1, NULL, 1 };
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, o, pos, &npos);
    if (rc == 0) o->file = pos[0];
    return rc;
}

/* Output to -o FILE (atomic) or stdout. */
typedef struct sink { ih_file *f; FILE *fp; int file; } sink;
static int sink_open(sink *s, const char *path) {
    s->file = path != NULL;
    if (!path) { s->fp = stdout; return 0; }
    if (ih_file_open_path(path, &cli_io, &s->f) != IH_OK) return -1;
    s->fp = ih_file_stream(s->f);
    return 0;
}
static int sink_close(sink *s) {
    if (s->file) return ih_file_commit(s->f) == IH_OK ? 0 : -1;
    if (fflush(stdout) != 0 || ferror(stdout)) { cli_set_error("stdout: cannot write: %s", strerror(errno)); return -1; }
    return 0;
}

/* A file with a [scenario] section (at the start of a line, blanks before it allowed). An
 * unreadable file is not one: the suspension loader then reports it (FIFOs are refused unopened). */
static int file_is_scenario(const char *path) {
    char *text = NULL;
    if (ih_read_text(path, "input", &text, NULL) != IH_OK) return 0;
    int yes = 0;
    for (const char *p = text; p && *p && !yes; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        p += strspn(p, " \t");
        yes = !strncmp(p, "[scenario]", 10);
    }
    ih_free(text);
    return yes;
}

/* What analyze and props work on: the suspension (after --vary), the vehicle if one is known. */
typedef struct loaded {
    ih_fixed_body *m;          /* the suspension (after --vary) on its geometry */
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_scenario_def scn;
    int have_v, is_scn;
} loaded;

/* Release what load_model holds (the definitions' blocks, the fixed body). */
static void loaded_release(loaded *L) {
    ih_suspension_def_release(&L->s);
    ih_vehicle_def_release(&L->v);
    ih_scenario_def_release(&L->scn);
    ih_fixed_body_free(L->m);
    L->m = NULL;
}

static int load_model(const opts *o, loaded *L) {
    loaded_release(L);
    L->have_v = 0;
    L->is_scn = file_is_scenario(o->file);
    const char *spath = o->file;
    if (!L->is_scn && o->nset > 0) { cli_set_error("%s: --set needs a scenario file (its keys are a scenario's files')", o->file); return -1; }
    if (L->is_scn) { /* the scenario with its --set changes, as ihsim run loads it */
        ih_model *mdl = NULL;
        if (ih_model_load(o->file, o->set, o->nset, &mdl) != IH_OK) return -1;
        /* copies of their own: the model's definitions go with it */
        ih_status st = ih_scenario_def_copy(ih_model_scenario(mdl), &L->scn);
        if (st == IH_OK) st = ih_vehicle_def_copy(ih_model_vehicle(mdl), &L->v);
        if (st == IH_OK) st = ih_suspension_def_copy(ih_model_suspension(mdl), &L->s);
        ih_model_free(mdl);
        if (st != IH_OK) return -1;
        L->have_v = 1;
    }
    if (o->vehicle) {
        ih_vehicle_def_release(&L->v);
        if (ih_vehicle_load(o->vehicle, NULL, 0, &L->v) != IH_OK) return -1;
        L->have_v = 1;
    }
    if (!L->is_scn && ih_suspension_load(spath, NULL, 0, &L->s) != IH_OK) return -1;
    for (int i = 0; i < o->nvary; i++)
        if (ih_suspension_vary(&L->s, o->vary[i]) != IH_OK) return -1;
    return ih_fixed_body_create(&L->s, L->have_v ? &L->v : NULL, &L->m) == IH_OK ? 0 : -1;
}

static int fail(void) {
    fprintf(stderr, "ihsim: %s\n", ih_last_error());
    return 2;
}

/* An output that cannot be written: exit 3. */
static int fail_io(void) {
    fprintf(stderr, "ihsim: %s\n", ih_last_error());
    return 3;
}

/* ---------------------------------------------------------------- size */

/* The line of `key = ...` in the file at path (the design's), or 0. */
static int key_line(const char *path, const char *key) {
    FILE *f = fopen(path, "r");
    char line[4096];
    int n = 0, found = 0;
    size_t kl = strlen(key);
    while (f && !found && fgets(line, sizeof line, f)) {
        const char *p = line + strspn(line, " \t");
        n++;
        found = !strncmp(p, key, kl) && strchr(" \t=", p[kl]);
    }
    if (f) fclose(f);
    return found ? n : 0;
}

/* The sized suspension checked by the loader itself (its text read back): a design whose sizing
 * falls below the loader's floors or outside its ranges is refused, naming the design key that sets
 * the value (area_ratio for the annulus areas, p0_Pa the bore areas, f_bounce_Hz the gas). 0 or -1. */
static int size_check(const char *design, const ih_suspension_def *s) {
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    if (!m) { cli_set_error("size: out of memory"); return -1; }
    ih_status st = ih_suspension_write(m, s, "");
    fclose(m);
    if (st != IH_OK) { free(text); return -1; }
    ih_suspension_def chk;
    st = ih_suspension_load_text("sized", text, &chk);
    free(text);
    if (st == IH_OK) { ih_suspension_def_release(&chk); return 0; }
    static const char *const map[][2] = { { "A3_m2", "area_ratio" }, { "V30", "area_ratio" }, { "A1_m2", "p0_Pa" }, { "gas", "f_bounce_Hz" } };
    char err[1024]; /* a copy: ih_set_error below writes the same buffer */
    snprintf(err, sizeof err, "%s", ih_last_error());
    const char *key = "f_bounce_Hz";
    for (size_t i = 0; i < sizeof map / sizeof *map; i++)
        if (strstr(err, map[i][0])) { key = map[i][1]; break; }
    char eb[IH_ECHO_LEN];
    const char *why = strstr(err, ": [") ? strstr(err, ": [") + 2 : err;
    cli_set_error("%s:%d: [design] %s: the suspension it sizes is outside the loader's ranges: %s", ih_echo(design, eb, sizeof eb),
                 key_line(design, key), key, why);
    return -1;
}

int cmd_size(int argc, char **argv) {
    opts o;
    int rc = parse_opts("size", argc, argv, &o);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    ih_suspension_def d = ih_suspension_default_def(), s = ih_suspension_default_def();
    char report[512];
    int rc2 = 0;
    if (ih_suspension_load_design(o.file, &d) != IH_OK || ih_size(&d, &s, report, sizeof report) != 0 || size_check(o.file, &s) != 0)
        rc2 = fail();
    else {
        char comment[2048];
        snprintf(comment, sizeof comment,
                 "; %s: generated by `ihsim size %s`; edit the design input, not this file.\n"
                 "; %s\n; Sizing: %s.\n",
                 s.name, o.file, s.design.note && s.design.note[0] ? s.design.note : "(no note)", report);
        sink k;
        if (sink_open(&k, o.out) != 0) rc2 = fail_io();
        else {
            if (ih_suspension_write(k.fp, &s, comment) != IH_OK) { /* nothing half-written left behind */
                if (k.file) ih_file_abort(k.f);
                rc2 = fail_io();
            } else if (sink_close(&k) != 0) rc2 = fail_io();
            else fprintf(stderr, "size %s: %s\n", s.name, report);
        }
    }
    ih_suspension_def_release(&d);
    ih_suspension_def_release(&s);
    return rc2;
}

/* ---------------------------------------------------------------- analyze */

#define MAX_MODES 32

#define MAX_RIDE (3 + CLI_MAX_STATIONS) /* ride coordinates: body heave, roll, pitch and a hop per station */

typedef struct report {
    ih_props p;                /* fixed-body properties at design height (ih_suspension_props_of) */
    ih_mode modes[MAX_MODES];
    double share[MAX_MODES * MAX_RIDE]; /* the modes' energy shares (modes[i].share points here) */
    int has_compliance;
    int road_class;            /* modes equivalent-linearised for this ISO 8608 class, 0: the tangent at rest */
    int naxle, nride;          /* the vehicle's axles and ride coordinates (scenario only) */
    double C[MAX_RIDE * MAX_RIDE]; /* static compliance of the trimmed vehicle (scenario only), row-major, nride^2 */
} report;

static int build_report(const loaded *L, report *r) {
    memset(r, 0, sizeof *r);
    return ih_suspension_props_of(&L->s, L->have_v ? &L->v : NULL, &r->p) == IH_OK ? 0 : -1;
}

/* A number, or null where it is not finite (JSON has no NaN). */
static json_t *jnum(double v) { return isfinite(v) ? json_real(v) : json_null(); }

static json_t *json_groups(const ih_fixed_body *b) {
    json_t *a = json_array();
    for (int g = 0; g < ih_fixed_body_groups(b); g++) {
        json_t *grp = json_array();
        for (int i = 0, gi; i < ih_fixed_body_nodes(b); i++)
            if (ih_fixed_body_node(b, i, &gi) && gi == g) json_array_append_new(grp, json_string(ih_fixed_body_node(b, i, NULL)));
        json_array_append_new(a, grp);
    }
    return a;
}

/* Wheel station c's name ("fl" ...) of a suspension: one strut per station, two per axle. */
static const char *station(const ih_suspension_def *s, int c) { return ih_station_name(s->nstrut / 2, c); }

static json_t *json_struts(const ih_suspension_def *s) {
    json_t *o = json_object();
    for (int c = 0; c < s->nstrut; c++) {
        const ih_strut_def *t = &s->strut[c];
        double F0 = t->p0_Pa * t->A1_m2 - (t->type == IH_STRUT_A ? t->p3_Pa : t->p0_Pa) * t->A3_m2;
        json_t *u = json_pack("{s:s, s:f, s:f, s:f}", "type", t->type == IH_STRUT_A ? "A" : "B", "A1_m2", t->A1_m2, "A3_m2",
                              t->A3_m2, "V40_m3", t->V40_m3);
        if (t->type == IH_STRUT_A) { json_object_set_new(u, "V30_m3", jnum(t->V30_m3)); json_object_set_new(u, "p3_Pa", jnum(t->p3_Pa)); }
        json_object_set_new(u, "p0_Pa", jnum(t->p0_Pa));
        json_object_set_new(u, "n", jnum(s->fluid.gas_n));
        json_object_set_new(u, "F0_N", jnum(F0));
        json_object_set_new(o, station(s, c), u);
    }
    return o;
}

static json_t *json_ports(const ih_suspension_def *s, const ih_fixed_body *b) {
    json_t *o = json_object();
    for (int c = 0; c < s->nstrut; c++)
        json_object_set_new(o, station(s, c), json_pack("{s:s, s:s, s:s, s:b}", "1", "oil", "3",
                                                            s->strut[c].type == IH_STRUT_A ? "gas" : "oil", "4", "gas",
                                                            "port3_piped", ih_fixed_body_port3_piped(b, c) == 1));
    return o;
}

static void json_compliance(json_t *o, const report *r) {
    json_t *names = json_array(), *rows = json_array();
    for (int i = 0; i < r->nride; i++) {
        json_array_append_new(names, json_string(ih_ride_coord(r->naxle, i)));
        json_t *row = json_array();
        for (int j = 0; j < r->nride; j++) json_array_append_new(row, jnum(r->C[i * r->nride + j]));
        json_array_append_new(rows, row);
    }
    json_object_set_new(o, "compliance_coords", names);
    json_object_set_new(o, "compliance_matrix", rows);
}

/* A mode's share key of ride coordinate k: bounce, roll, pitch, then hop_STATION. */
static void share_key(int naxle, int k, char *key, size_t len) {
    static const char *const body[3] = { "bounce", "roll", "pitch" };
    if (k < 3) snprintf(key, len, "%s", body[k]);
    else snprintf(key, len, "hop_%s", ih_station_name(naxle, k - 3));
}

static json_t *json_modes(const report *r, const ih_mode *modes, int nmodes) {
    json_t *a = json_array();
    for (int i = 0; i < nmodes; i++) {
        const ih_mode *d = &modes[i];
        json_t *share = json_object();
        for (int k = 0; k < r->nride; k++) {
            char key[32];
            share_key(r->naxle, k, key, sizeof key);
            json_object_set_new(share, key, jnum(d->share[k]));
        }
        json_t *m = json_pack("{s:s}", "dof", d->name);
        json_object_set_new(m, "f_Hz", jnum(d->f_Hz));
        json_object_set_new(m, "zeta", jnum(d->zeta));
        json_object_set_new(m, "eigenvalue_re", jnum(d->re));
        json_object_set_new(m, "eigenvalue_im", jnum(d->im));
        json_object_set_new(m, "share", share);
        json_object_set_new(m, "fluid", jnum(d->fluid));
        json_array_append_new(a, m);
    }
    return a;
}

/* A fixed-body mode's unit of stiffness: bounce N/m, roll and pitch N m/rad, articulations of
 * three or more axles N/m of modal amplitude (two axles' warp: N m/rad). */
static const char *mode_unit(const ih_props *p, int i) {
    return i == 0 || (i > 2 && p->naxle > 2) ? "N/m" : "N m/rad";
}

/* Three or more axles: the per-axle rates and every fixed-body mode with its shape. */
static void json_axles(json_t *o, const ih_suspension_def *s, const ih_fixed_body *b, const ih_props *p) {
    json_t *ax = json_array(), *md = json_array();
    for (int a = 0; a < p->naxle; a++)
        json_array_append_new(ax, json_pack("{s:o, s:o, s:o, s:o, s:o, s:o}", "k_bounce_N_per_m", jnum(p->k_bounce_axle_N_per_m[a]),
                                            "k_roll_Nm_per_rad", jnum(p->k_roll_axle_Nm_per_rad[a]), "f_bounce_Hz",
                                            jnum(p->f_bounce_axle_Hz[a]), "bar_Nm_per_rad", jnum(a < s->naxle ? s->bar_Nm_per_rad[a] : 0.0),
                                            "damping_bounce_at_crack_N", jnum(p->damping_bounce_crack_axle_N[a]),
                                            "damping_bounce_at_open_N", jnum(p->damping_bounce_open_axle_N[a])));
    for (int i = 0; i < p->nmode; i++) {
        double defl[CLI_MAX_STATIONS];
        json_t *sh = json_array();
        if (ih_fixed_body_mode_shape(b, i, defl) == IH_OK)
            for (int c = 0; c < 2 * p->naxle; c++) json_array_append_new(sh, jnum(defl[c]));
        json_array_append_new(md, json_pack("{s:s, s:o, s:s, s:o}", "name", p->mode_name[i], "k", jnum(p->k_mode[i]), "unit",
                                            mode_unit(p, i), "shape", sh));
    }
    json_object_set_new(o, "naxle", json_integer(p->naxle));
    json_object_set_new(o, "axles", ax);
    json_object_set_new(o, "fixed_body_modes", md);
    json_object_set_new(o, "articulations_free", json_integer(p->nfree));
}

/* The analysis as JSON (jansson: names and reasons escaped). 0, or -1 on a write error. */
static int write_json(FILE *f, const ih_suspension_def *s, const ih_fixed_body *b, const report *r, const ih_mode *modes, int nmodes) {
    int dof = ih_fixed_body_groups(b);
    json_t *o = json_object();
    json_object_set_new(o, "name", json_string(s->name));
    json_object_set_new(o, "ports", json_ports(s, b));
    json_object_set_new(o, "static_groups", json_groups(b));
    json_object_set_new(o, "dof", json_integer(dof));
    json_object_set_new(o, "lesis_order", json_integer(r->p.lesis_order));
    json_object_set_new(o, "feasible", json_boolean(r->p.feasible));
    json_object_set_new(o, r->p.feasible ? "feasible_reason" : "infeasible_reason", json_string(r->p.reason));
    json_object_set_new(o, "vpi_qualitative", jnum(s->vpi.present ? ih_vpi(s->vpi.bounce, s->vpi.roll, s->vpi.pitch, s->vpi.warp) : NAN));
    if (s->vpi.present)
        json_object_set_new(o, "vpi_scales", json_pack("{s:f, s:f, s:f, s:f}", "bounce", s->vpi.bounce, "roll", s->vpi.roll, "pitch",
                                                       s->vpi.pitch, "warp", s->vpi.warp));
    json_object_set_new(o, "vpi_quantitative", jnum(r->p.vpi_quantitative));
    json_t *q = json_object();
    static const char *const mode[4] = { "bounce", "roll", "pitch", "warp" };
    for (int k = 0; k < 4; k++) json_object_set_new(q, mode[k], jnum(r->p.vpi_scale[k]));
    json_object_set_new(o, "vpi_quantitative_scales", q);
    json_object_set_new(o, "struts", json_struts(s));
    const struct { const char *key; double v; } num[] = {
        { "k_bounce_front_N_per_m", r->p.k_bounce_front_N_per_m }, { "k_bounce_rear_N_per_m", r->p.k_bounce_rear_N_per_m },
        { "k_roll_front_Nm_per_rad", r->p.k_roll_front_Nm_per_rad }, { "k_roll_rear_Nm_per_rad", r->p.k_roll_rear_Nm_per_rad },
        { "k_pitch_Nm_per_rad", r->p.k_pitch_Nm_per_rad }, { "k_warp_front_Nm_per_rad", r->p.k_warp_front_Nm_per_rad },
        { "k_warp_rear_Nm_per_rad", r->p.k_warp_rear_Nm_per_rad }, { "k_warp_Nm_per_rad", r->p.k_warp_Nm_per_rad },
        { "k_warp_series_Nm_per_rad", r->p.k_warp_series_Nm_per_rad }, { "rsdr", r->p.rsdr },
        { "bar_front_Nm_per_rad", s->bar_Nm_per_rad[0] }, { "bar_rear_Nm_per_rad", s->bar_Nm_per_rad[1] },
        { "damping_bounce_front_at_crack_N", r->p.damping_bounce_crack_N[0] }, { "damping_bounce_rear_at_crack_N", r->p.damping_bounce_crack_N[1] },
        { "damping_bounce_front_at_open_N", r->p.damping_bounce_open_N[0] }, { "damping_bounce_rear_at_open_N", r->p.damping_bounce_open_N[1] },
        { "f_bounce_front_Hz", r->p.f_bounce_front_Hz }, { "f_bounce_rear_Hz", r->p.f_bounce_rear_Hz } };
    for (size_t i = 0; i < sizeof num / sizeof *num; i++) json_object_set_new(o, num[i].key, jnum(num[i].v));
    if (r->p.naxle > 2) json_axles(o, s, b, &r->p);
    if (r->has_compliance) json_compliance(o, r);
    if (nmodes >= 0) json_object_set_new(o, "modes", json_modes(r, modes, nmodes));
    int rc = json_dumpf(o, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(12));
    json_decref(o);
    if (rc == 0 && fputc('\n', f) == EOF) rc = -1;
    return rc;
}

static void text_axles(FILE *f, const ih_fixed_body *b, const ih_props *p);
static void text_two_axle(FILE *f, const ih_props *p);
static void text_struts(FILE *f, const ih_suspension_def *s);
static void text_modes(FILE *f, const report *r, const ih_mode *modes, int nmodes);

static void write_text(FILE *f, const ih_suspension_def *s, const ih_fixed_body *b, const report *r, const ih_mode *modes, int nmodes) {
    const ih_props *p = &r->p;
    int ngroup = ih_fixed_body_groups(b);
    fprintf(f, "%s: %d nodes, %d edges, DOF %d, LESIS order %d, %s (%s)\n", s->name, ih_fixed_body_nodes(b), ih_fixed_body_edges(b),
            ngroup, p->lesis_order, p->feasible ? "feasible" : "INFEASIBLE", p->reason);
    for (int g = 0; g < ngroup; g++) {
        fprintf(f, "  static group %d:", g + 1);
        for (int i = 0, gi; i < ih_fixed_body_nodes(b); i++)
            if (ih_fixed_body_node(b, i, &gi) && gi == g) fprintf(f, " %s", ih_fixed_body_node(b, i, NULL));
        fprintf(f, "\n");
    }
    if (s->vpi.present)
        fprintf(f, "  VPI (Table 1 scales %g/%g/%g/%g): %.3g\n", s->vpi.bounce, s->vpi.roll, s->vpi.pitch, s->vpi.warp,
                ih_vpi(s->vpi.bounce, s->vpi.roll, s->vpi.pitch, s->vpi.warp));
    if (p->naxle > 2) text_axles(f, b, p);
    else text_two_axle(f, p);
    text_struts(f, s);
    text_modes(f, r, modes, nmodes);
}

/* Three or more axles: per-axle rates, pitch and the articulations (no VPI: Eq. 1 is of four modes). */
static void text_axles(FILE *f, const ih_fixed_body *b, const ih_props *p) {
    fprintf(f, "  VPI: not reported (paper Eq. 1 weighs the four modes of two axles; this vehicle has %d)\n", p->naxle);
    if (!ih_fixed_body_has_geometry(b))
        fprintf(f, "  no vehicle: mode shapes on equally spaced axles, unit levers (--vehicle V for the geometry)\n");
    const struct { const char *label, *unit; const double *v; int fixed; } row[] = {
        { "bounce  per axle", "N/m", p->k_bounce_axle_N_per_m, 0 }, { "        per axle", "Hz", p->f_bounce_axle_Hz, 3 },
        { "roll    per axle", "N m/rad", p->k_roll_axle_Nm_per_rad, 0 },
        { "bounce damping per axle at crack speed", "N", p->damping_bounce_crack_axle_N, -1 },
        { "bounce damping per axle full open", "N", p->damping_bounce_open_axle_N, -1 } };
    for (size_t k = 0; k < sizeof row / sizeof *row; k++) { /* fixed: decimals (-1: none), 0: %.4g */
        fprintf(f, "  %s", row[k].label);
        for (int a = 0; a < p->naxle; a++) {
            if (row[k].fixed) fprintf(f, "%s%.*f", a ? " / " : " ", row[k].fixed > 0 ? row[k].fixed : 0, row[k].v[a]);
            else fprintf(f, "%s%.4g", a ? " / " : " ", row[k].v[a]);
        }
        fprintf(f, " %s\n", row[k].unit);
    }
    fprintf(f, "  pitch   %.4g N m/rad\n  articulations, body free (N/m of modal amplitude):", p->k_pitch_Nm_per_rad);
    for (int i = 3; i < p->nmode; i++) fprintf(f, " %s %.4g", p->mode_name[i], p->k_mode[i]);
    fprintf(f, "; %d of %d free (equalised)\n", p->nfree, p->nmode - 3);
}

/* Two axles: the paper's properties, as before issue 22. */
static void text_two_axle(FILE *f, const ih_props *p) {
    fprintf(f, "  VPI quantitative (scales %.2f/%.2f/%.2f/%.2f): %.3g\n", p->vpi_scale[0], p->vpi_scale[1], p->vpi_scale[2],
            p->vpi_scale[3], p->vpi_quantitative);
    fprintf(f, "  bounce  %.4g / %.4g N/m (front/rear), %.3f / %.3f Hz\n", p->k_bounce_front_N_per_m,
            p->k_bounce_rear_N_per_m, p->f_bounce_front_Hz, p->f_bounce_rear_Hz);
    fprintf(f, "  roll    %.4g / %.4g N m/rad, RSDR %.4g\n", p->k_roll_front_Nm_per_rad, p->k_roll_rear_Nm_per_rad, p->rsdr);
    fprintf(f, "  pitch   %.4g N m/rad\n  warp    %.4g N m/rad, body free (axles under the warp shape: front %.4g, "
               "rear %.4g; Eq. 8 in series %.4g)\n", p->k_pitch_Nm_per_rad, p->k_warp_Nm_per_rad,
            p->k_warp_front_Nm_per_rad, p->k_warp_rear_Nm_per_rad, p->k_warp_series_Nm_per_rad);
    fprintf(f, "  bounce damping per axle: %.0f / %.0f N at crack speed, %.0f / %.0f N full open\n", p->damping_bounce_crack_N[0],
            p->damping_bounce_crack_N[1], p->damping_bounce_open_N[0], p->damping_bounce_open_N[1]);
}

static void text_struts(FILE *f, const ih_suspension_def *s) {
    for (int c = 0; c < s->nstrut; c++) {
        const ih_strut_def *t = &s->strut[c];
        double F0 = t->p0_Pa * t->A1_m2 - (t->type == IH_STRUT_A ? t->p3_Pa : t->p0_Pa) * t->A3_m2;
        fprintf(f, "  strut %s: type %s, A1 %.4g m^2, A3 %.4g m^2, V40 %.4g m^3, p0 %.4g Pa, F0 %.5g N\n",
                station(s, c), t->type == IH_STRUT_A ? "A" : "B", t->A1_m2, t->A3_m2, t->V40_m3, t->p0_Pa, F0);
    }
}

static void text_modes(FILE *f, const report *r, const ih_mode *modes, int nmodes) {
    if (nmodes > 0 && r->road_class > 0)
        fprintf(f, "  modes of the ride model at trim, its valves and pipes equivalent-linearised for an ISO 8608 class %c "
                   "road at the scenario speed (docs/MODEL.md, Linearisation)\n", 'A' + r->road_class - 1);
    else if (nmodes > 0)
        fprintf(f, "  modes of the ride model linearised at trim (at rest the valves are in their laminar range, so "
                   "the damping ratios are those of vanishing amplitude; --road-class X gives those on a road)\n");
    if (nmodes > 0) {
        fprintf(f, "  %-22s %9s %7s   kinetic energy shares: bounce roll pitch | hop", "", "", "");
        for (int c = 0; c < r->nride - 3; c++) fprintf(f, " %s", ih_station_name(r->naxle, c));
        fprintf(f, " | fluid\n");
    }
    for (int i = 0; i < nmodes; i++) {
        const double *sh = modes[i].share;
        fprintf(f, "  mode %-17s %7.3f Hz, damping ratio %.3f   %4.2f %4.2f %4.2f |", modes[i].name, modes[i].f_Hz,
                modes[i].zeta, sh[0], sh[1], sh[2]);
        for (int k = 3; k < r->nride; k++) fprintf(f, " %4.2f", sh[k]);
        fprintf(f, " | %4.2f\n", modes[i].fluid);
    }
}

/* Modes and static compliance of the scenario's vehicle at trim: those of the ride model (7
 * vertical DOF and the fluid), also for a handling scenario, whose planar motion (sideslip, yaw,
 * wheel spin, tyre lags) is not linearised here. The number of modes, or -1. */
static int scenario_modes(const ih_scenario_def *scn, const ih_vehicle_def *v, const ih_suspension_def *s, int cls,
                          report *r) {
    /* with a road class: the valves equivalent-linearised for that road at the scenario speed */
    int n = -1;
    r->naxle = v->naxle;
    r->nride = ih_ride_coord_count(v->naxle);
    if (r->nride > MAX_RIDE) { cli_set_error("analyze: %d ride coordinates (valid: at most %d)", r->nride, MAX_RIDE); return -1; }
    if (ih_modes_of_defs(scn, v, s, cls, 30.0, r->modes, MAX_MODES, &n, r->share, r->nride) != IH_OK) return -1;
    r->road_class = cls;
    if (ih_compliance_of_defs(scn, v, s, r->C, r->nride) != IH_OK) return -1;
    r->has_compliance = 1;
    return n;
}


int cmd_analyze(int argc, char **argv) {
    opts o;
    int rc = parse_opts("analyze", argc, argv, &o);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    static loaded L;
    if (load_model(&o, &L) != 0) return fail();
    report r;
    if (build_report(&L, &r) != 0) return fail();
    int nmodes = -1;
    if (L.is_scn && (nmodes = scenario_modes(&L.scn, &L.v, &L.s, o.road_class, &r)) < 0) return fail();
    sink k;
    if (sink_open(&k, o.out) != 0) return fail_io();
    int werr = 0;
    if (o.json) werr = write_json(k.fp, &L.s, L.m, &r, r.modes, nmodes) != 0;
    else write_text(k.fp, &L.s, L.m, &r, r.modes, nmodes);
    if (werr) cli_set_error("%s: cannot write the JSON", o.out ? o.out : "stdout");
    return sink_close(&k) != 0 || werr ? fail_io() : 0;
}

/* ---------------------------------------------------------------- props */

/* MIN:MAX:N, strictly (decimal numbers, a whole N); nonzero ends and the step at least 1e-9 (m or
 * m/s: below any physical motion), |MIN|, |MAX| at most 10. 0, or -1 with the message. */
static int parse_range(const char *s, double *lo, double *hi, int *n) {
    char buf[128], *save = NULL;
    long nn = 0;
    snprintf(buf, sizeof buf, "%s", s);
    char *a = strtok_r(buf, ":", &save), *b = strtok_r(NULL, ":", &save), *c = strtok_r(NULL, ":", &save);
    int ok = strlen(s) < sizeof buf && c && !strtok_r(NULL, ":", &save) && ih_parse_double(a, lo) == 0 &&
             ih_parse_double(b, hi) == 0 && ih_parse_long(c, 2, 100000, &nn) == 0 && *hi > *lo && fabs(*lo) <= 10 &&
             fabs(*hi) <= 10 && (*lo == 0 || fabs(*lo) >= 1e-9) && (*hi == 0 || fabs(*hi) >= 1e-9) && (*hi - *lo) / (double)(nn - 1) >= 1e-9;
    if (!ok) {
        cli_set_error("range '%.40s' (valid: MIN:MAX:N, -10 <= MIN < MAX <= 10, nonzero ends and the step at least 1e-9, "
                     "2 <= N <= 100000)", s);
        return -1;
    }
    *n = (int)nn;
    return 0;
}

/* --mode's names, in the order of ih_body_mode; then those of three or more axles. */
static int mode_index(const char *name) {
    static const char *const names[4] = { "bounce", "roll", "pitch", "warp" };
    for (int i = 0; i < 4; i++)
        if (name && !strcmp(name, names[i])) return i;
    return -1;
}

/* A name of a mode of some axle count: twist1 .. twist(N-1), bend2 .. bend(N-1) for N up to
 * IH_PROPS_MAX_AXLE (the body's own: body_mode). */
static int mode_name_ok(const char *name) {
    int d;
    char extra;
    if (!name) return 0;
    if (mode_index(name) >= 0) return 1;
    if (sscanf(name, "twist%d%c", &d, &extra) == 1) return d >= 1 && d <= IH_PROPS_MAX_AXLE - 1;
    return sscanf(name, "bend%d%c", &d, &extra) == 1 && d >= 2 && d <= IH_PROPS_MAX_AXLE - 1;
}

/* The index of --mode among the body's modes, or -1 with the message naming the valid ones. */
static int body_mode(const ih_fixed_body *b, const char *file, const char *name) {
    int n = ih_fixed_body_mode_count(b);
    for (int i = 0; i < n; i++)
        if (!strcmp(name, ih_fixed_body_mode_name(b, i))) return i;
    char valid[256] = "";
    for (int i = 0; i < n; i++)
        snprintf(valid + strlen(valid), sizeof valid - strlen(valid), "%s%s", i ? ", " : "", ih_fixed_body_mode_name(b, i));
    char eb[IH_ECHO_LEN];
    cli_set_error("%s: --mode %s is not a mode of its %d axles (valid: %s)", file, ih_echo(name, eb, sizeof eb),
                  ih_fixed_body_axles(b), valid);
    return -1;
}

static void stiffness_header(FILE *f, ih_body_mode mode) {
    static const char *const cols[4] = { "k_front_N_per_m,k_rear_N_per_m", "k_front_Nm_per_rad,k_rear_Nm_per_rad,rsdr",
                                         "k_pitch_Nm_per_rad",
                                         "k_warp_front_Nm_per_rad,k_warp_rear_Nm_per_rad,k_warp_Nm_per_rad,k_warp_series_Nm_per_rad" };
    fprintf(f, "defl_m,%s\n", cols[mode]);
}

static int stiffness_sweep(FILE *f, const ih_fixed_body *m, ih_body_mode mode, double lo, double hi, int n) {
    stiffness_header(f, mode);
    int gaps = 0;
    for (int i = 0; i < n; i++) {
        double x = lo + (hi - lo) * i / (n - 1);
        ih_body_stiffness k;
        int ok = ih_fixed_body_stiffness(m, mode, x, &k) == IH_OK;
        gaps += !ok;
        if (!ok) k.k_front = k.k_rear = k.k_total = k.rsdr = k.k_series = NAN; /* a gas volume vanishes here */
        fprintf(f, "%.6g", x);
        if (mode == IH_BODY_BOUNCE) fprintf(f, ",%.9g,%.9g\n", k.k_front, k.k_rear);
        else if (mode == IH_BODY_ROLL) fprintf(f, ",%.9g,%.9g,%.9g\n", k.k_front, k.k_rear, k.rsdr);
        else if (mode == IH_BODY_PITCH) fprintf(f, ",%.9g\n", k.k_total);
        else fprintf(f, ",%.9g,%.9g,%.9g,%.9g\n", k.k_front, k.k_rear, k.k_total, k.k_series);
    }
    return gaps;
}

static int damping_sweep(FILE *f, const ih_fixed_body *m, ih_body_mode mode, double lo, double hi, int n) {
    static const char *const cols[4] = { "f_front_N,f_rear_N", "m_front_Nm,m_rear_Nm", "m_pitch_Nm", "m_front_Nm,m_rear_Nm" };
    fprintf(f, "vel_mps,%s\n", cols[mode]);
    int gaps = 0;
    for (int i = 0; i < n; i++) {
        double v = lo + (hi - lo) * i / (n - 1), d[2];
        if (ih_fixed_body_damping(m, mode, v, d) != IH_OK) { d[0] = d[1] = NAN; gaps++; }
        if (mode == IH_BODY_PITCH) fprintf(f, "%.6g,%.9g\n", v, d[0]);
        else fprintf(f, "%.6g,%.9g,%.9g\n", v, d[0], d[1]);
    }
    return gaps;
}

/* Three or more axles: the CSV header of a mode's sweep (docs/ANALYSIS.md): per-axle columns for
 * bounce and roll with the total, pitch's total, an articulation's body-free and body-held rates
 * (stiffness) or its generalised force (damping). */
static void axles_header(FILE *f, const ih_fixed_body *b, int mode, int damping) {
    const char *name = ih_fixed_body_mode_name(b, mode);
    fprintf(f, "%s", damping ? "vel_mps" : "defl_m");
    if (mode < 2) {
        const char *q = damping ? (mode ? "m" : "f") : "k", *u = damping ? (mode ? "Nm" : "N") : (mode ? "Nm_per_rad" : "N_per_m");
        for (int a = 0; a < ih_fixed_body_axles(b); a++) fprintf(f, ",%s_axle%d_%s", q, a + 1, u);
        fprintf(f, ",%s_%s_%s\n", q, name, u);
    } else if (mode == 2) fprintf(f, damping ? ",m_pitch_Nm\n" : ",k_pitch_Nm_per_rad\n");
    else if (damping) fprintf(f, ",f_%s_N\n", name);
    else fprintf(f, ",k_%s_N_per_m,k_%s_fixed_N_per_m\n", name, name);
}

/* Three or more axles: a stiffness (or, damping, a damping) sweep of mode; the points without a
 * solution (NAN rows). */
static int axles_sweep(FILE *f, const ih_fixed_body *b, int mode, int damping, double lo, double hi, int n) {
    axles_header(f, b, mode, damping);
    int gaps = 0, na = ih_fixed_body_axles(b);
    for (int i = 0; i < n; i++) {
        double x = lo + (hi - lo) * i / (n - 1), ka[CLI_MAX_STATIONS / 2], kt, kf = NAN;
        int ok = damping ? ih_fixed_body_mode_damping(b, mode, x, ka, &kt) == IH_OK
                         : ih_fixed_body_mode_stiffness(b, mode, x, ka, &kt, &kf) == IH_OK;
        gaps += !ok;
        if (!ok) { kt = kf = NAN; for (int a = 0; a < na; a++) ka[a] = NAN; }
        fprintf(f, "%.6g", x);
        for (int a = 0; mode < 2 && a < na; a++) fprintf(f, ",%.9g", ka[a]);
        fprintf(f, ",%.9g", kt);
        if (mode > 2 && !damping) fprintf(f, ",%.9g", kf);
        fprintf(f, "\n");
    }
    return gaps;
}

int cmd_props(int argc, char **argv) {
    opts o;
    int prc = parse_opts("props", argc, argv, &o);
    if (prc != 0) return prc > 0 ? 0 : 2;
    if (!mode_name_ok(o.mode)) {
        fprintf(stderr, "ihsim: props needs --mode bounce|roll|pitch|warp (three or more axles: twist1.., bend2..)\n");
        return 2;
    }
    if (o.defl && o.vel) { fprintf(stderr, "ihsim: give --defl or --vel, not both\n"); return 2; }
    double lo = -0.1, hi = 0.1;
    int n = 201;
    if ((o.defl && parse_range(o.defl, &lo, &hi, &n) != 0) || (o.vel && parse_range(o.vel, &lo, &hi, &n) != 0)) return fail();
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    static loaded L;
    if (load_model(&o, &L) != 0) return fail();
    int mode = body_mode(L.m, o.file, o.mode);
    if (mode < 0) return fail();
    if (mode == IH_BODY_ROLL && !ih_fixed_body_has_geometry(L.m)) {
        fprintf(stderr, "ihsim: %s has no [design] geometry: give --vehicle FILE for the roll lever and RSDR\n", o.file);
        return 2;
    }
    sink k;
    if (sink_open(&k, o.out) != 0) return fail_io();
    int gaps = ih_fixed_body_axles(L.m) > 2 ? axles_sweep(k.fp, L.m, mode, o.vel != NULL, lo, hi, n)
               : o.vel ? damping_sweep(k.fp, L.m, (ih_body_mode)mode, lo, hi, n)
                       : stiffness_sweep(k.fp, L.m, (ih_body_mode)mode, lo, hi, n);
    if (sink_close(&k) != 0) return fail_io();
    if (gaps)
        fprintf(stderr, "ihsim: %d of %d points are nan: a gas volume reaches zero there (the struts would be on their "
                        "stops)\n", gaps, n);
    return 0;
}
