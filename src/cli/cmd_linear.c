/* `ihsim linearize` and `ihsim frf`: the linear model at the trim, its frequency responses and
 * its response to an ISO 8608 road, on the public API (ihsim_analysis.h). Invariant: every output
 * is computed from one ih_linear, the tangent one or, with a road class, the equivalent one; files
 * are written atomically. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_analysis.h"

#define MAX_SETS 64
#define MAX_OUT 64

typedef struct lin_args {
    const char *cmd, *out, *format, *in, *outs, *fspec;
    const char *sets[MAX_SETS];
    int nset, road_class, tangent;
} lin_args;

enum { OPT_SET = 1000, OPT_FORMAT, OPT_IN, OPT_OUTS, OPT_F, OPT_CLASS, OPT_TANGENT };

static int parse_class(const char *cmd, const char *s, int *cls) {
    if (strlen(s) == 1 && s[0] >= 'A' && s[0] <= 'H') { *cls = s[0] - 'A' + 1; return 0; }
    if (strlen(s) == 1 && s[0] >= 'a' && s[0] <= 'h') { *cls = s[0] - 'a' + 1; return 0; }
    if (strlen(s) == 1 && s[0] >= '1' && s[0] <= '8') { *cls = s[0] - '0'; return 0; }
    char eb[IH_ECHO_LEN];
    return cli_error(cmd, "--road-class '%s' (valid: A..H, ISO 8608)", ih_echo(s, eb, sizeof eb));
}

static int on_opt(void *user, int c, const char *arg) {
    lin_args *a = user;
    switch (c) {
    case 'o': a->out = arg; return 0;
    case OPT_FORMAT:
        if (strcmp(arg, "json") && strcmp(arg, "octave")) return cli_error(a->cmd, "--format '%s' (valid: json, octave)", cli_echo(arg));
        a->format = arg;
        return 0;
    case OPT_IN: a->in = arg; return 0;
    case OPT_OUTS: a->outs = arg; return 0;
    case OPT_F: a->fspec = arg; return 0;
    case OPT_CLASS: return parse_class(a->cmd, arg, &a->road_class);
    case OPT_TANGENT: a->tangent = 1; return 0;
    case OPT_SET:
        if (a->nset == MAX_SETS) return cli_error(a->cmd, "at most %d --set options", MAX_SETS);
        a->sets[a->nset++] = arg;
        return 0;
    }
    return 0;
}

/* The scenario's model and its linear model at the trim (handling: rolling straight at the
 * scenario speed), through the public API (ihsim_analysis.h). */
typedef struct lin_case { ih_model *m; ih_linear *L; } lin_case;

static void free_case(lin_case *k) {
    ih_linear_free(k->L);
    ih_model_free(k->m);
    k->L = NULL;
    k->m = NULL;
}

static void validity_warnings(const lin_case *k, const double *travel, const double *fz, json_t *w);

/* The scenario with its --set changes. */
static int load_case(const char *scenario, const lin_args *a, lin_case *k) {
    k->m = NULL;
    k->L = NULL;
    return ih_model_load(scenario, a->sets, a->nset, &k->m) == IH_OK ? 0 : -1;
}

/* The tangent model, or with a road class (and not --tangent) the equivalent one for it. The
 * checks come after the trim (ih_linearize trims first), as their messages always have. */
static int build_model(lin_case *k, int cls, int tangent) {
    const ih_scenario_def *scn = ih_model_scenario(k->m);
    int handling = scn->model == IH_MODEL_HANDLING;
    /* the tangent first when a check below may refuse the road class: its trim errors come first */
    int eq = cls > 0 && !tangent && !handling && scn->speed_mps > 0 ? cls : 0;
    if (ih_linearize(k->m, eq, &k->L) != IH_OK) return -1;
    if (cls > 0 && handling) {
        cli_set_error("%s: --road-class needs a ride scenario (model = ride): the handling model is linearised at "
                     "straight running as the tangent only", scn->path);
        return -1;
    }
    if (tangent && cls == 0) { cli_set_error("--tangent goes with --road-class X (the tangent is the default without one)"); return -1; }
    if (cls > 0 && !(scn->speed_mps > 0)) {
        cli_set_error("%s: the response to a road needs a speed above 0 (scenario.speed_kmh)", scn->path);
        return -1;
    }
    return 0;
}

static int fail(int code) {
    fprintf(stderr, "ihsim: %s\n", ih_last_error());
    return code;
}

/* Output to -o FILE (atomic) or stdout. */
static int open_out(const char *path, ih_file **f, FILE **fp) {
    *f = NULL;
    if (!path) { *fp = stdout; return 0; }
    if (ih_file_open_path(path, &cli_io, f) != IH_OK) return -1;
    *fp = ih_file_stream(*f);
    return 0;
}

static int close_out(const char *path, ih_file *f) {
    if (path) return ih_file_commit(f) == IH_OK ? 0 : -1;
    if (fflush(stdout) != 0 || ferror(stdout)) { cli_set_error("stdout: cannot write: %s", strerror(errno)); return -1; }
    return 0;
}

static const char usage_linearize[] =
    "usage: ihsim linearize SCENARIO [-o FILE] [--format json|octave] [--road-class X [--tangent]] [--set K=V]...\n"
    "  The model linearised at its trim (handling: straight running at the scenario speed):\n"
    "  x' = A x + B u, y = C x + D u in deviations from x0, y0, SI units, named states, inputs, outputs.\n"
    "  -o, --out FILE     write there (atomically), else stdout; FILE.m means --format octave\n"
    "  --format F         json (default: names, units, matrices, operating point) or octave (a script\n"
    "                     defining A, B, C, D and the name lists: ss(A, B, C, D) works in Octave and MATLAB)\n"
    "  --road-class X     the valves and pipes equivalent-linearised for ISO 8608 class X (A..H) at the\n"
    "                     scenario speed (ride models); without it the tangent at rest (laminar valves)\n"
    "  --max-wall-s S     stop (exit 1, no output file) after S seconds of wall-clock time (default 3600)\n"
    "  -h, --help         this text\n"
    "exit: 0 ok, 2 bad input, 3 I/O error\n";

int cmd_linearize(int argc, char **argv) {
    static const struct option lo[] = { { "out", required_argument, NULL, 'o' }, { "format", required_argument, NULL, OPT_FORMAT },
                                         { "road-class", required_argument, NULL, OPT_CLASS },
                                         { "tangent", no_argument, NULL, OPT_TANGENT }, { "set", required_argument, NULL, OPT_SET },
                                         { NULL, 0, NULL, 0 } };
    lin_args a;
    memset(&a, 0, sizeof a);
    a.cmd = "linearize";
    const cli_parse p = { "linearize", usage_linearize, "o:", lo, 1, 1, NULL, 1 };
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, &a, pos, &npos);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) return 0; /* the options fuzzer: parsing and validation only */
    int octave = a.format ? !strcmp(a.format, "octave") : (a.out && strlen(a.out) > 2 && !strcmp(a.out + strlen(a.out) - 2, ".m"));
    lin_case k;
    if (load_case(pos[0], &a, &k) != 0 || build_model(&k, a.road_class, a.tangent) != 0) { free_case(&k); return fail(2); }
    validity_warnings(&k, NULL, NULL, NULL);
    ih_file *f;
    FILE *fp;
    if (open_out(a.out, &f, &fp) != 0) { free_case(&k); return fail(3); }
    (void)ih_linear_write(k.L, octave ? "octave" : "json", fp); /* a write error shows at the commit */
    rc = close_out(a.out, f) != 0 ? fail(3) : 0;
    if (rc == 0 && a.out)
        fprintf(stderr, "linearize: %d states, %d inputs, %d outputs (%s) -> %s\n", k.L->nx, k.L->nu, k.L->ny,
                k.L->road_class ? "equivalent linearisation" : "tangent at rest", a.out);
    free_case(&k);
    return rc;
}

/* ---------------------------------------------------------------- frf */

static const char usage_frf[] =
    "usage: ihsim frf SCENARIO --in INPUT --out OUTPUT[,OUTPUT...] [--f MIN:MAX:N] [--road-class X [--tangent]]\n"
    "                 [--set K=V]... [-o FILE.csv]\n"
    "       ihsim frf SCENARIO [--road-class X] [--tangent] [-o FILE.json]\n"
    "  Frequency response of the model linearised at its trim: magnitude (output units per input unit)\n"
    "  and phase (deg) at N log-spaced frequencies (default 0.1:30:300 Hz), as CSV.\n"
    "  INPUT: road_fl_m .. road_rr_m (one wheel), track_left_m, track_right_m, both_m (wheels at once),\n"
    "         road_m (as the vehicle meets the road: rear wheels wheelbase / speed later; tracks per the\n"
    "         scenario's random_tracks: with independent tracks |H| is the power sum of the two tracks'),\n"
    "         force_z_N, moment_roll_Nm, moment_pitch_Nm, steer_rad (handling)\n"
    "  OUTPUT: z_m, roll_rad, pitch_rad, az_mps2, roll_acc_radps2, pitch_acc_radps2, defl_C_m, zu_C_m,\n"
    "          fz_C_N, p_NODE_Pa (ihsim linearize lists them all)\n"
    "  Without --in: the response to the ISO 8608 road of --road-class X (or the scenario's [road]\n"
    "  random_class) at the scenario speed: RMS of the body acceleration, its ISO 2631-1 Wk-weighted\n"
    "  RMS, roll and pitch acceleration, strut travel and dynamic tyre load per corner, as JSON.\n"
    "  --road-class X     valves and pipes equivalent-linearised for that road (ride models)\n"
    "  --tangent          the tangent at rest instead (laminar valves: damping of vanishing motion)\n"
    "  --max-wall-s S     stop (exit 1, no output file) after S seconds of wall-clock time (default 3600)\n"
    "  -h, --help         this text\n"
    "exit: 0 ok, 2 bad input, 3 I/O error\n";

/* --f MIN:MAX:N into *lo, *hi, *n (the frequencies of the table); 0, or cli_error's exit status. */
static int parse_freqs(const char *spec, double *lo, double *hi, long *n) {
    char buf[128];
    if (spec && strlen(spec) >= sizeof buf) return cli_error("frf", "--f: at most %zu characters", sizeof buf - 1);
    snprintf(buf, sizeof buf, "%s", spec ? spec : "0.1:30:300");
    char *a = strtok(buf, ":"), *b = strtok(NULL, ":"), *c = strtok(NULL, ":");
    if (!c || strtok(NULL, ":") || ih_parse_double(a, lo) || ih_parse_double(b, hi) || ih_parse_long(c, 1, 100000, n) ||
        !(*lo >= 1e-4) || !(*hi >= *lo) || !(*hi <= 1e4))
        return cli_error("frf", "--f '%.40s' (valid: MIN:MAX:N with 1e-4 <= MIN <= MAX <= 1e4 Hz and N in 1..100000)", spec);
    return 0;
}

/* The unit of an input from its name's suffix: road_fl_m m, force_z_N N, moment_roll_Nm Nm, steer_rad rad. */
static const char *input_unit(const char *name) {
    const char *u = strrchr(name, '_');
    return u ? u + 1 : "-";
}

static int index_of(char *const *names, int n, const char *name) {
    for (int i = 0; i < n; i++)
        if (!strcmp(names[i], name)) return i;
    return -1;
}

static int frf_table(const ih_linear *L, const lin_args *a, FILE *f) {
    if (ih_frf(L, a->in, NULL, 0, NULL, 0, NULL, NULL) != IH_OK) return -1; /* the input's name, checked first */
    const char *names[MAX_OUT];
    int idx[MAX_OUT], n = 0;
    char buf[2048];
    const char *outs = a->outs ? a->outs : "az_mps2";
    if (strlen(outs) >= sizeof buf) { /* never cut: a cut list would name other outputs */
        cli_set_error("frf: --out '%s': longer than %zu characters", cli_echo(outs), sizeof buf - 1);
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", outs);
    size_t len = strlen(buf);
    if (len == 0 || buf[0] == ',' || buf[len - 1] == ',' || strstr(buf, ",,")) {
        cli_set_error("frf: --out '%s': a comma-separated list of outputs without empty entries", cli_echo(buf));
        return -1;
    }
    for (char *s = NULL, *t = strtok_r(buf, ",", &s); t; t = strtok_r(NULL, ",", &s)) {
        if (n == MAX_OUT) { cli_set_error("frf: at most %d outputs", MAX_OUT); return -1; }
        names[n] = t;
        if ((idx[n++] = index_of(L->output_names, L->ny, t)) < 0) {
            cli_set_error("frf: output '%s' is not one of the model's (ihsim linearize SCENARIO lists them)", cli_echo(t));
            return -1;
        }
    }
    double lo, hi;
    long nf;
    if (parse_freqs(a->fspec, &lo, &hi, &nf) != 0) { cli_set_error("frf: bad --f"); return -2; }
    const char *iu = input_unit(a->in);
    int power = !strcmp(a->in, "road_m") && !L->same_tracks;
    if (power) /* a power sum has a magnitude only: its phase fields are empty, and the file says why */
        fprintf(f, "# phase columns empty: with independent tracks |H| is the power sum of the two tracks' responses, which has no phase\n");
    fprintf(f, "f_Hz");
    for (int o = 0; o < n; o++) fprintf(f, ",%s_per_%s_mag,%s_phase_deg", L->output_names[idx[o]], iu, L->output_names[idx[o]]);
    fprintf(f, "\n");
    double mag[MAX_OUT], ph[MAX_OUT];
    for (long i = 0; i < nf; i++) {
        double fr = nf == 1 ? lo : lo * pow(hi / lo, (double)i / (double)(nf - 1));
        if (ih_frf(L, a->in, names, n, &fr, 1, mag, ph) != IH_OK) { cli_set_error("frf: singular system at %g Hz", fr); return -1; }
        fprintf(f, "%.9g", fr);
        for (int o = 0; o < n; o++) {
            if (power) fprintf(f, ",%.9g,", mag[o]);
            else fprintf(f, ",%.9g,%.9g", mag[o], ph[o]);
        }
        fprintf(f, "\n");
    }
    return 0;
}

/* The model's wheel stations (one strut each) and station c's name ("fl" ...). */
static int stations(const ih_model *m) { return ih_model_suspension(m)->nstrut; }
static const char *station(const ih_model *m, int c) { return ih_station_name(ih_model_vehicle(m)->naxle, c); }

/* Where the linear model stops describing the vehicle (ih_linear_validity): each warning to
 * stderr and into the JSON array w (when not NULL). */
static void validity_warnings(const lin_case *k, const double *travel, const double *fz, json_t *w) {
    char *text = NULL;
    if (ih_linear_validity(k->L, k->m, travel, fz, &text) != IH_OK) { fprintf(stderr, "warning: %s\n", ih_last_error()); return; }
    for (char *line = text, *end; line && *line; line = end + 1) {
        end = strchr(line, '\n');
        *end = '\0';
        fprintf(stderr, "warning: %s\n", line);
        if (w) json_array_append_new(w, json_string(line));
    }
    ih_free(text);
}

/* The response to the road class: RMS values, printed and as JSON. */
static int road_response(const lin_case *k, int cls, FILE *f, FILE *console) {
    const ih_linear *M = k->L;
    int ns = stations(k->m);
    if (ns > CLI_MAX_STATIONS) { cli_set_error("frf: %d wheel stations (valid: at most %d)", ns, CLI_MAX_STATIONS); return -1; }
    char names[3 + 2 * CLI_MAX_STATIONS][32];
    const char *outs[3 + 2 * CLI_MAX_STATIONS];
    int n = 0;
    snprintf(names[n++], sizeof names[0], "az_mps2");
    snprintf(names[n++], sizeof names[0], "roll_acc_radps2");
    snprintf(names[n++], sizeof names[0], "pitch_acc_radps2");
    for (int c = 0; c < ns; c++) snprintf(names[n++], sizeof names[0], "defl_%s_m", station(k->m, c));
    for (int c = 0; c < ns; c++) snprintf(names[n++], sizeof names[0], "fz_%s_N", station(k->m, c));
    for (int i = 0; i < n; i++) outs[i] = names[i];
    double rms[3 + 2 * CLI_MAX_STATIONS], wk;
    if (ih_road_rms(M, cls, outs, n, 2000, rms, &wk) != IH_OK) { cli_set_error("frf: the road response failed"); return -1; }
    char cl[2] = { (char)('A' + cls - 1), 0 };
    json_t *o = json_object(), *dt = json_object(), *fz = json_object();
    json_object_set_new(o, "scenario", json_string(M->scenario));
    json_object_set_new(o, "suspension", json_string(M->suspension));
    json_object_set_new(o, "road_class", json_string(cl));
    json_object_set_new(o, "speed_mps", json_real(M->speed_mps));
    json_object_set_new(o, "same_tracks", json_boolean(M->same_tracks));
    json_object_set_new(o, "linearisation", json_string(M->road_class ? "equivalent" : "tangent"));
    if (M->road_class) json_object_set_new(o, "iterations", json_integer(M->iterations));
    json_object_set_new(o, "az_rms_mps2", json_real(rms[0]));
    json_object_set_new(o, "az_wk_rms_mps2", json_real(wk));
    json_object_set_new(o, "roll_acc_rms_radps2", json_real(rms[1]));
    json_object_set_new(o, "pitch_acc_rms_radps2", json_real(rms[2]));
    for (int c = 0; c < ns; c++) {
        json_object_set_new(dt, station(k->m, c), json_real(rms[3 + c]));
        json_object_set_new(fz, station(k->m, c), json_real(rms[3 + ns + c]));
    }
    json_object_set_new(o, "travel_rms_m", dt);
    json_object_set_new(o, "tyre_load_dynamic_rms_N", fz);
    json_t *warn = json_array();
    validity_warnings(k, rms + 3, rms + 3 + ns, warn);
    json_object_set_new(o, "warnings", warn);
    json_dumpf(o, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9));
    fputc('\n', f);
    json_decref(o);
    if (console) {
        fprintf(console, "%s with %s, ISO 8608 class %s at %.1f km/h (%s linearisation%s):\n", M->scenario, M->suspension, cl,
                M->speed_mps * 3.6, M->road_class ? "equivalent" : "tangent", M->same_tracks ? ", one profile for both tracks" : "");
        fprintf(console, "  az RMS %.4f m/s^2, Wk-weighted %.4f m/s^2; roll acc %.4f, pitch acc %.4f rad/s^2\n", rms[0], wk,
                rms[1], rms[2]);
        fprintf(console, "  travel RMS (mm)");
        for (int c = 0; c < ns; c++) fprintf(console, " %s %.2f", station(k->m, c), 1e3 * rms[3 + c]);
        fprintf(console, "; dynamic tyre load RMS (N)");
        for (int c = 0; c < ns; c++) fprintf(console, " %s %.0f", station(k->m, c), rms[3 + ns + c]);
        fprintf(console, "\n");
    }
    return 0;
}

int cmd_frf(int argc, char **argv) {
    static const struct option lo[] = { { "out", required_argument, NULL, 'o' }, { "in", required_argument, NULL, OPT_IN },
                                         { "outputs", required_argument, NULL, OPT_OUTS }, { "f", required_argument, NULL, OPT_F },
                                         { "road-class", required_argument, NULL, OPT_CLASS },
                                         { "tangent", no_argument, NULL, OPT_TANGENT }, { "set", required_argument, NULL, OPT_SET },
                                         { NULL, 0, NULL, 0 } };
    lin_args a;
    memset(&a, 0, sizeof a);
    a.cmd = "frf";
    /* --out is the output list here (the spelling); -o the file */
    struct option lo2[16];
    int nl = 0;
    for (; lo[nl].name; nl++) lo2[nl] = lo[nl];
    lo2[0] = (struct option){ "file", required_argument, NULL, 'o' };
    lo2[nl++] = (struct option){ "out", required_argument, NULL, OPT_OUTS };
    lo2[nl] = (struct option){ NULL, 0, NULL, 0 };
    const cli_parse p = { "frf", usage_frf, "o:", lo2, 1, 1, NULL, 1 };
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, &a, pos, &npos);
    if (rc != 0) return rc > 0 ? 0 : 2;
    if (cli_dry_run) { /* the options fuzzer: parsing and validation only */
        double flo, fhi;
        long fn;
        return parse_freqs(a.fspec, &flo, &fhi, &fn) != 0 ? 2 : 0;
    }
    lin_case k;
    if (load_case(pos[0], &a, &k) != 0) { free_case(&k); return fail(2); }
    int cls = a.road_class ? a.road_class : ih_model_scenario(k.m)->road.random_class;
    if (!a.in && cls == 0) { /* a model that does not trim says so first, as it always has */
        int bad = build_model(&k, 0, 0) != 0;
        free_case(&k);
        if (bad) return fail(2);
        return cli_error("frf", "give --in INPUT (a frequency response) or --road-class X (the response to a road)") ? 2 : 2;
    }
    if (build_model(&k, a.in ? a.road_class : cls, a.tangent) != 0) { free_case(&k); return fail(2); }
    ih_file *f;
    FILE *fp;
    if (open_out(a.out, &f, &fp) != 0) { free_case(&k); return fail(3); }
    if (a.in) validity_warnings(&k, NULL, NULL, NULL);
    rc = a.in ? frf_table(k.L, &a, fp) : road_response(&k, cls, fp, a.out ? stdout : stderr);
    if (rc != 0) {
        if (a.out) ih_file_abort(f);
        free_case(&k);
        return rc == -2 ? 2 : fail(2);
    }
    rc = close_out(a.out, f) != 0 ? fail(3) : 0;
    free_case(&k);
    return rc;
}
