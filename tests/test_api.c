/* The library as others embed it: models in memory, callbacks, two runs at once in two threads
 * giving what one after the other gives (run under ThreadSanitizer by make tsan), the embedding
 * example and the Python package (each checks its own answers). */
#include <glob.h>
#include <pthread.h>
#include <sys/wait.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"

typedef struct rows {
    int ncol;
    long nrow, cap;
    double *v;
    int nevent;
    int temps_open, temps_closed; /* on_temp calls: a temporary created, renamed or removed */
} rows;

static void on_temp(void *user, const char *path, int open) {
    rows *r = user;
    if (path && path[0]) open ? r->temps_open++ : r->temps_closed++;
}

static int stop_at_columns(void *user, int ncol, const char *const *names) {
    (void)user, (void)ncol, (void)names;
    return 1;
}

static int on_columns(void *user, int ncol, const char *const *names) {
    ((rows *)user)->ncol = ncol;
    return names[0] == NULL;
}

static int on_row(void *user, int ncol, const double *v) {
    rows *r = user;
    if (r->nrow == r->cap) {
        r->cap = r->cap ? 2 * r->cap : 1024;
        r->v = realloc(r->v, sizeof(double) * (size_t)r->cap * (size_t)ncol);
    }
    memcpy(r->v + r->nrow * ncol, v, sizeof(double) * (size_t)ncol);
    r->nrow++;
    return 0;
}

static int on_event(void *user, const ih_event *e) {
    ((rows *)user)->nevent += e->t_s >= 0.0;
    return 0;
}

typedef struct job {
    const char *susp;
    char dir[1024];     /* the run's folder (trace.csv, summary.json) */
    int fsync;          /* ih_run_options.fsync of the run */
    rows out;
    ih_status st;
    char *json;
    int errors_ok;      /* the thread's own error texts, and loads of the definitions, as expected */
    unsigned long long fingerprint;
} job;

/* Everything a thread does with the API on its own model: the definitions loaded on their own, a
 * refused change whose message is this thread's, a fingerprint, a run with callbacks and files. */
static void *run_job(void *arg) {
    job *j = arg;
    char set[200];
    snprintf(set, sizeof set, "scenario.suspension=%s", j->susp);
    const char *sets[] = { set, "road.random_class=C", "road.random_length_m=60", "scenario.duration_s=3" };
    def_scenario scn;
    def_suspension susp;
    def_vehicle veh;
    j->errors_ok = ih_scenario_load_src("scenarios/random_road.ini", NULL, 0, sets, 4, &scn) == IH_OK &&
                   ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &susp) == IH_OK &&
                   ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &veh) == IH_OK && strstr(susp.path, j->susp + 3) != NULL;
    ih_model *m = NULL;
    j->st = ih_model_load("scenarios/random_road.ini", sets, 4, &m);
    if (j->st != IH_OK) return NULL;
    char bad[64]; /* each thread its own refused value, read back from its own ih_last_error */
    snprintf(bad, sizeof bad, "body.mass_kg=-%d", j->fsync + 5);
    j->errors_ok = j->errors_ok && ih_model_set(m, bad) == IH_ERR_INPUT && strstr(ih_last_error(), bad + 13) != NULL;
    j->fingerprint = ih_model_fingerprint(m);
    ih_run_options o = ih_run_default_options();
    o.user = &j->out;
    o.on_columns = on_columns;
    o.on_row = on_row;
    o.on_event = on_event;
    o.on_temp = on_temp;
    o.fsync = j->fsync;
    o.outdir = j->dir;
    o.summary_json = &j->json;
    j->st = ih_model_run(m, &o, NULL);
    ih_model_free(m);
    return NULL;
}

/* The bytes of dir/name (malloc'd, NUL-terminated), or NULL. */
static char *slurp(const char *dir, const char *name, size_t *len) {
    char p[1200];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    char *b = n >= 0 ? calloc((size_t)n + 1, 1) : NULL;
    *len = b ? fread(b, 1, (size_t)n, f) : 0;
    fclose(f);
    return b;
}

/* 1 if both folders hold the same trace.csv bytes and the same summary.json up to its "timing"
 * (wall-clock times, the one part that differs between runs). */
static int same_files(const char *a, const char *b) {
    size_t na, nb, ma, mb;
    char *ta = slurp(a, "trace.csv", &na), *tb = slurp(b, "trace.csv", &nb);
    char *sa = slurp(a, "summary.json", &ma), *sb = slurp(b, "summary.json", &mb);
    char *ea = sa ? strstr(sa, "\"timing\"") : NULL, *eb = sb ? strstr(sb, "\"timing\"") : NULL;
    int ok = ta && tb && na == nb && na > 1000 && !memcmp(ta, tb, na) && ea && eb && ea - sa == eb - sb &&
             !memcmp(sa, sb, (size_t)(ea - sa));
    free(ta), free(tb), free(sa), free(sb);
    return ok;
}

static int same_rows(const rows *a, const rows *b) {
    return a->ncol == b->ncol && a->nrow == b->nrow && a->nrow > 0 &&
           memcmp(a->v, b->v, sizeof(double) * (size_t)a->nrow * (size_t)a->ncol) == 0;
}

void test_threads_reentrant(void) {
    const char *susp[2] = { "../models/suspensions/U1.ini", "../models/suspensions/C7.ini" };
    job seq[2], par[2];
    memset(seq, 0, sizeof seq);
    memset(par, 0, sizeof par);
    for (int i = 0; i < 2; i++) {
        seq[i].susp = par[i].susp = susp[i];
        seq[i].fsync = par[i].fsync = i; /* one of the two synced: a run option, not a process switch */
        snprintf(seq[i].dir, sizeof seq[i].dir, "%s", th_tmp(i ? "threads_seq_b" : "threads_seq_a"));
        snprintf(par[i].dir, sizeof par[i].dir, "%s", th_tmp(i ? "threads_par_b" : "threads_par_a"));
        run_job(&seq[i]);
    }
    pthread_t th[2];
    for (int i = 0; i < 2; i++) CHECK(pthread_create(&th[i], NULL, run_job, &par[i]) == 0);
    for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; i++) {
        CHECK_MSG(seq[i].st == IH_OK && par[i].st == IH_OK, "%s: %d %d", susp[i], seq[i].st, par[i].st);
        CHECK_MSG(same_rows(&seq[i].out, &par[i].out), "%s: the run in a thread differs from the run alone", susp[i]);
        CHECK(seq[i].json && par[i].json && strstr(par[i].json, "\"status\": \"ok\""));
        CHECK(seq[i].out.nevent == par[i].out.nevent);
        CHECK_MSG(seq[i].errors_ok && par[i].errors_ok, "%s: loads or the thread's own error text not as alone", susp[i]);
        CHECK(seq[i].fingerprint == par[i].fingerprint && seq[i].fingerprint != seq[1 - i].fingerprint);
        CHECK_MSG(same_files(seq[i].dir, par[i].dir), "%s: the files of the run in a thread differ from the run alone", susp[i]);
        /* every temporary reported created was reported gone (trace, summary, marker, MANIFEST) */
        CHECK_MSG(par[i].out.temps_open >= 4 && par[i].out.temps_open == par[i].out.temps_closed &&
                  par[i].out.temps_open == seq[i].out.temps_open, "%s: on_temp %d created, %d gone", susp[i],
                  par[i].out.temps_open, par[i].out.temps_closed);
        free(seq[i].out.v), free(par[i].out.v);
        ih_free(seq[i].json), ih_free(par[i].json);
    }
}

/* A model from texts in memory, changed key by key; a bad change leaves it as it was. */
void test_model_in_memory(void) {
    char *veh = NULL, *susp = NULL;
    size_t n;
    FILE *f = fopen("models/vehicles/truck_2axle.ini", "rb");
    if (f) { fseek(f, 0, SEEK_END); n = (size_t)ftell(f); rewind(f); veh = calloc(n + 1, 1); n = fread(veh, 1, n, f); fclose(f); }
    f = fopen("models/suspensions/U1.ini", "rb");
    if (f) { fseek(f, 0, SEEK_END); n = (size_t)ftell(f); rewind(f); susp = calloc(n + 1, 1); n = fread(susp, 1, n, f); fclose(f); }
    const char *scn = "[scenario]\nname = mem\nspeed_kmh = 40\nduration_s = 1\n[output]\nstep_s = 0.01\n";
    ih_model *m = NULL;
    CHECK_MSG(veh && susp && ih_model_load_strings(scn, veh, susp, "models/vehicles", &m) == IH_OK, "%s", ih_last_error());
    if (m) {
        CHECK(ih_model_scenario(m)->duration_s == 1.0);
        CHECK(ih_model_set(m, "scenario.duration_s=2") == IH_OK && ih_model_scenario(m)->duration_s == 2.0);
        CHECK(ih_model_set(m, "body.mass_kg=-5") != IH_OK);
        CHECK_MSG(strstr(ih_last_error(), "mass_kg") != NULL, "%s", ih_last_error());
        CHECK(ih_model_vehicle(m)->mass_kg == 13000.0); /* unchanged by the refused change */
        unsigned long long fp = ih_model_fingerprint(m);
        CHECK(ih_model_set(m, "body.mass_kg=14000") == IH_OK && ih_model_fingerprint(m) != fp);
        rows r = { 0 };
        ih_run_options o = ih_run_default_options();
        o.user = &r;
        o.on_columns = on_columns;
        o.on_row = on_row;
        ih_summary s;
        CHECK(ih_model_run(m, &o, &s) == IH_OK);
        CHECK(r.nrow == 201 && s.steps > 0);
        free(r.v);
        memset(&r, 0, sizeof r);
        /* the same key set 300 times: the last one counts, the list does not fill */
        int ok = 1;
        for (int i = 0; i < 300 && ok; i++) {
            char a[64];
            snprintf(a, sizeof a, "body.mass_kg=%d", 12000 + i);
            ok = ih_model_set(m, a) == IH_OK;
        }
        CHECK_MSG(ok && ih_model_vehicle(m)->mass_kg == 12299.0, "%s", ih_last_error());
        /* a model of texts has no files to switch to */
        CHECK(ih_model_set(m, "scenario.suspension=../suspensions/C1.ini") == IH_ERR_INPUT);
        CHECK_MSG(strstr(ih_last_error(), "texts") != NULL, "%s", ih_last_error());
        /* on_columns returning nonzero: only the trim's row at t = 0, no step */
        o.on_columns = stop_at_columns;
        memset(&r, 0, sizeof r);
        CHECK(ih_model_run(m, &o, &s) == IH_OK);
        CHECK_MSG(r.nrow == 1 && s.steps == 0 && !strcmp(s.end_reason, "stopped by the caller"), "%ld rows, %ld steps, %s",
                  (long)r.nrow, (long)s.steps, s.end_reason);
        free(r.v);
        ih_model_free(m);
    }
    /* an error in the vehicle text names the vehicle text */
    ih_model *bad = NULL;
    CHECK(ih_model_load_strings(scn, "[body]\nmass_kg = -1\n", susp ? susp : "", "models/vehicles", &bad) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "(vehicle text)") != NULL, "%s", ih_last_error());
    free(veh);
    free(susp);
}

/* NULL and over-long arguments are refused with a message, never a crash. */
void test_api_bad_arguments(void) {
    ih_model *m = NULL;
    ih_suspension_def s;
    ih_vehicle_def v;
    ih_scenario_def c;
    const char *nul_list[1] = { NULL };
    CHECK(ih_model_load(NULL, NULL, 0, &m) == IH_ERR_INPUT && m == NULL);
    CHECK(ih_model_load("scenarios/bump.ini", NULL, 0, NULL) == IH_ERR_INPUT);
    CHECK(ih_model_load("scenarios/bump.ini", NULL, 2, &m) == IH_ERR_INPUT && m == NULL);
    CHECK(ih_model_load("scenarios/bump.ini", nul_list, 1, &m) == IH_ERR_INPUT && m == NULL);
    CHECK(ih_model_load_strings("", "", "", ".", NULL) == IH_ERR_INPUT);
    CHECK(ih_suspension_load(NULL, NULL, 0, &s) == IH_ERR_INPUT);
    CHECK(ih_suspension_load_sized("models/suspensions/C1.ini", NULL, 0, NULL, sizeof s) == IH_ERR_INPUT);
    CHECK(ih_vehicle_load("models/vehicles/truck_2axle.ini", nul_list, 1, &v) == IH_ERR_INPUT);
    CHECK(ih_scenario_load("scenarios/bump.ini", NULL, -1, &c) == IH_ERR_INPUT);
    CHECK(ih_suspension_load_design(NULL, &s) == IH_ERR_INPUT);
    /* definitions handed in with NULL parts or NULL pointers: refused by name, never read */
    CHECK(ih_suspension_def_copy(NULL, &s) == IH_ERR_INPUT && ih_vehicle_def_copy(&v, NULL) == IH_ERR_INPUT);
    ih_suspension_def_release(NULL);
    ih_vehicle_def_release(NULL);
    ih_scenario_def_release(NULL);
    CHECK(ih_station_name(2, 4) == NULL && ih_station_name(7, 0) == NULL && ih_station_name(2, -1) == NULL &&
          !strcmp(ih_station_name(2, 3), "rr"));
    CHECK(ih_model_set(NULL, "body.mass_kg=1") == IH_ERR_INPUT);
    CHECK(ih_model_run(NULL, NULL, NULL) == IH_ERR_INPUT);
    CHECK(ih_run(NULL, NULL) == IH_ERR_INPUT);
    CHECK(ih_model_scenario(NULL) == NULL && ih_model_vehicle(NULL) == NULL && ih_model_fingerprint(NULL) == 0);
    char longp[3000];
    memset(longp, 'a', sizeof longp - 1);
    longp[sizeof longp - 1] = 0;
    CHECK(ih_model_load(longp, NULL, 0, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "path longer") != NULL, "%s", ih_last_error());
    CHECK(ih_suspension_load(longp, NULL, 0, &s) == IH_ERR_INPUT);
    if (ih_model_load("scenarios/bump.ini", NULL, 0, &m) == IH_OK) {
        CHECK(ih_model_set(m, NULL) == IH_ERR_INPUT);
        ih_model_free(m);
    }
}

/* Run a program; its exit status, its output printed (indented) and kept in out. */
static int run_tool(const char *cmd, char *out, size_t len) {
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t k = 0;
    char line[1024];
    while (fgets(line, sizeof line, p)) {
        printf("    | %s", line);
        size_t l = strlen(line);
        if (k + l < len) { memcpy(out + k, line, l); k += l; }
    }
    out[k] = '\0';
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

void test_embed_example(void) {
    const char *bin = getenv("IHSIM_EMBED") ? getenv("IHSIM_EMBED") : "build/embed";
    char cmd[1200], out[8192];
    snprintf(cmd, sizeof cmd, "%s 2>&1", bin);
    CHECK(run_tool(cmd, out, sizeof out) == 0);
    CHECK(strstr(out, "U1.ini") && strstr(out, "C1.ini") && strstr(out, "embed: ok"));
}

void test_python_package(void) {
    const char *lib = getenv("IHSIM_LIB") ? getenv("IHSIM_LIB") : "build/libihsim.so";
    /* Under a sanitizer the runtime must come first in Python's library list (IHSIM_PY_ENV). */
    const char *env = getenv("IHSIM_PY_ENV") ? getenv("IHSIM_PY_ENV") : "";
    char cmd[1600], out[16384];
    snprintf(cmd, sizeof cmd, "%s IHSIM_LIB=%s /usr/bin/python3 -m unittest discover -s python/tests -v 2>&1", env, lib);
    CHECK(run_tool(cmd, out, sizeof out) == 0);
    CHECK_MSG(strstr(out, "\nOK") != NULL, "the Python suite did not end with OK");
}

/* make install into a temporary prefix from a copy of the checkout, the copy deleted, then the
 * installed CLI, embed example (pkg-config only, no LD_LIBRARY_PATH), Python package (installed and
 * pip-installed), man page and uninstall, all from the prefix alone (tools/install_test.sh). */
void test_install_standalone(void) {
    char cmd[1400], out[16384];
    snprintf(cmd, sizeof cmd, "tools/install_test.sh %s 2>&1", th_tmp("install_test"));
    int rc = run_tool(cmd, out, sizeof out);
    CHECK_MSG(rc == 0, "tools/install_test.sh exit %d:\n%s", rc, out);
    CHECK(strstr(out, "install-test: ok") != NULL);
}

/* Soversion 1: the public structs carry their size; the library checks it on every struct it is
 * handed (a program built against another header gets IH_ERR_INPUT and a message, never a write
 * past its struct) and sets it in every one it fills. */
void test_api_struct_sizes(void) {
    ih_run_options o = ih_run_default_options();
    ih_run_def d = ih_run_default_def();
    CHECK(o.size == sizeof o && d.size == sizeof d);
    CHECK(ih_scenario_default_def().size == sizeof(ih_scenario_def) && ih_vehicle_default_def().size == sizeof(ih_vehicle_def) &&
          ih_suspension_default_def().size == sizeof(ih_suspension_def));
    ih_model *m = NULL;
    const char *sets[] = { "scenario.duration_s=0.2" };
    CHECK(ih_model_load("scenarios/flat.ini", sets, 1, &m) == IH_OK);
    if (!m) return;
    CHECK(ih_model_scenario(m)->size == sizeof(ih_scenario_def) && ih_model_vehicle(m)->size == sizeof(ih_vehicle_def) &&
          ih_model_suspension(m)->size == sizeof(ih_suspension_def));
    ih_summary s;
    memset(&s, 0, sizeof s);
    CHECK(ih_model_run(m, &o, &s) == IH_OK && s.size == sizeof s);
    o.size = sizeof o - 8; /* an older header's struct */
    CHECK(ih_model_run(m, &o, &s) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "options->size is") && strstr(ih_last_error(), "another ihsim/ihsim.h"), "%s", ih_last_error());
    ih_model_free(m);
    d.scenario_path = "scenarios/flat.ini";
    d.outdir = NULL;
    d.size = 0;
    CHECK(ih_run(&d, NULL) == IH_ERR_INPUT && strstr(ih_last_error(), "def->size is 0 bytes"));
    /* a definition of another size is not written at all */
    ih_vehicle_def v;
    memset(&v, 0x5a, sizeof v);
    CHECK(ih_vehicle_load_sized("models/vehicles/truck_2axle.ini", NULL, 0, &v, sizeof v - 16) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "out_size") != NULL, "%s", ih_last_error());
    CHECK(((unsigned char *)&v)[0] == 0x5a && ((unsigned char *)&v)[sizeof v - 1] == 0x5a);
    CHECK(ih_vehicle_load("models/vehicles/truck_2axle.ini", NULL, 0, &v) == IH_OK && v.size == sizeof v);
    ih_vehicle_def_release(&v);
}

/* The rows of a short run of m (0.4 s; every value kept) into r; IH_OK or the run's status. */
static ih_status short_run(ih_model *m, rows *r) {
    memset(r, 0, sizeof *r);
    ih_run_options o = ih_run_default_options();
    o.user = r;
    o.on_columns = on_columns;
    o.on_row = on_row;
    ih_status st = ih_model_set(m, "scenario.duration_s=0.4");
    return st == IH_OK ? ih_model_run(m, &o, NULL) : st;
}

/* A model built from a loaded model's definitions (ih_model_create) runs row for row, bit for bit,
 * as the model loaded from the files, for every shipped scenario and every shipped suspension on
 * the bump: the definitions went through INI texts and the loader without losing a bit. */
static void create_equals_load(const char *scenario, const char *suspension) {
    char set[256];
    snprintf(set, sizeof set, "scenario.suspension=../%s", suspension ? suspension : "");
    const char *ov[1] = { set };
    ih_model *a = NULL, *b = NULL;
    CHECK_MSG(ih_model_load(scenario, ov, suspension ? 1 : 0, &a) == IH_OK, "%s: %s", scenario, ih_last_error());
    if (!a) return;
    CHECK_MSG(ih_model_create(ih_model_scenario(a), ih_model_vehicle(a), ih_model_suspension(a), &b) == IH_OK, "%s %s: %s",
              scenario, suspension ? suspension : "", ih_last_error());
    rows ra, rb;
    if (b && short_run(a, &ra) == IH_OK && short_run(b, &rb) == IH_OK) {
        CHECK_MSG(ra.nrow > 10 && ra.nrow == rb.nrow && ra.ncol == rb.ncol &&
                  !memcmp(ra.v, rb.v, sizeof(double) * (size_t)ra.nrow * (size_t)ra.ncol),
                  "%s %s: the created model runs otherwise (%ld/%ld rows)", scenario, suspension ? suspension : "", ra.nrow, rb.nrow);
        free(ra.v);
        free(rb.v);
    } else CHECK_MSG(0, "%s: %s", scenario, ih_last_error());
    ih_model_free(a);
    ih_model_free(b);
}

void test_model_create(void) {
    static const char *const scen[] = { "scenarios/bump.ini", "scenarios/bump_left.ini", "scenarios/flat.ini",
                                        "scenarios/random_road.ini", "scenarios/braking.ini", "scenarios/brake_in_turn.ini",
                                        "scenarios/step_steer.ini", "scenarios/sis.ini" };
    for (size_t i = 0; i < sizeof scen / sizeof *scen; i++) create_equals_load(scen[i], NULL);
    static const char *const susp[] = { "models/suspensions/U1bar.ini", "models/suspensions/U4.ini", "models/suspensions/C9.ini",
                                        "models/suspensions/C17.ini", "models/suspensions/realistic/C1.ini" };
    for (size_t i = 0; i < sizeof susp / sizeof *susp; i++) create_equals_load("scenarios/bump.ini", susp[i]);
    /* from the defaults (two default axles, four default struts): the same checks as a file */
    ih_scenario_def sc = ih_scenario_default_def();
    ih_vehicle_def v = ih_vehicle_default_def();
    ih_suspension_def s = ih_suspension_default_def();
    ih_axle_def ax[2] = { ih_axle_default_def(), ih_axle_default_def() };
    ih_strut_def st[4] = { ih_strut_default_def(), ih_strut_default_def(), ih_strut_default_def(), ih_strut_default_def() };
    v.naxle = 2, v.axle = ax;
    s.nstrut = 4, s.strut = st;
    ih_model *m = NULL;
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT && m == NULL);
    CHECK_MSG(strstr(ih_last_error(), "[body] mass_kg = 0") && strstr(ih_last_error(), "valid"), "%s", ih_last_error()); /* a required key */
    v.naxle = 0; /* counts the engine does not model are refused by name */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "vehicle.naxle is 0 (valid: 2"), "%s", ih_last_error());
    s.nstrut = 3;
    v.naxle = 2;
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "suspension.nstrut is 3 (valid: 4"), "%s", ih_last_error());
    s.nstrut = 4, s.npipe = 2, s.pipe = NULL; /* a count without its array */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "suspension.npipe is 2 but suspension.pipe is NULL"), "%s", ih_last_error());
    ih_model *a = NULL;
    CHECK(ih_model_load("scenarios/bump.ini", NULL, 0, &a) == IH_OK);
    if (!a) return;
    /* the model's definitions are its own: deep copies to change */
    CHECK(ih_scenario_def_copy(ih_model_scenario(a), &sc) == IH_OK && ih_vehicle_def_copy(ih_model_vehicle(a), &v) == IH_OK &&
          ih_suspension_def_copy(ih_model_suspension(a), &s) == IH_OK);
    double a3 = s.strut[IH_RL].A3_m2;
    s.strut[IH_RL].A3_m2 = s.strut[IH_RL].A1_m2;
    CHECK(ih_model_suspension(a)->strut[IH_RL].A3_m2 == a3); /* the copy's arrays are not the model's */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[strut.rl] A3_m2") && strstr(ih_last_error(), "(suspension text)"), "%s", ih_last_error());
    s.strut[IH_RL].A3_m2 = a3;
    v.mass_kg = -1.0;
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[body] mass_kg") && strstr(ih_last_error(), "valid"), "%s", ih_last_error());
    v.mass_kg = ih_model_vehicle(a)->mass_kg;
    char *name = sc.name; /* strings are the caller's pointers: the copy's block keeps the original */
    sc.name = "two\nlines";
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[scenario] name"), "%s", ih_last_error());
    char longname[100];
    memset(longname, 'x', sizeof longname - 1);
    longname[sizeof longname - 1] = 0;
    sc.name = longname; /* longer than the engine keeps: refused with the limit, never cut */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "scenario.name is 99 bytes long (valid: at most 63)"), "%s", ih_last_error());
    sc.name = "sc ;comment"; /* INI would end the value at " ;" */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[scenario] name"), "%s", ih_last_error());
    sc.name = name;
    double sis = sc.steer.sis_speed_mps;
    sc.steer.sis_speed_mps = 0.0; /* refused by the key's range, not replaced by the default */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[steer] sis_speed_mps = 0 is out of range"), "%s", ih_last_error());
    sc.steer.sis_speed_mps = 0.1 + 0.2 + 22.0; /* no km/h double gives it back: written in m/s, bit for bit */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_OK && m && ih_model_scenario(m)->steer.sis_speed_mps == sc.steer.sis_speed_mps);
    ih_model_free(m);
    m = NULL;
    sc.steer.sis_speed_mps = sis;
    s.bar_Nm_per_rad[1] = -1.0; /* a negative bar is refused, not taken for none */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[bar.rear] k_Nm_per_rad"), "%s", ih_last_error());
    s.bar_Nm_per_rad[1] = ih_model_suspension(a)->bar_Nm_per_rad[1];
    char *tyre = v.axle[1].tyre_file, longpath[2000];
    memset(longpath, 'y', sizeof longpath - 1);
    longpath[sizeof longpath - 1] = 0;
    v.axle[1].tyre_file = longpath;
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "vehicle.axle[1].tyre_file is 1999 bytes long (valid: at most 1023)"), "%s", ih_last_error());
    v.axle[1].tyre_file = tyre;
    s.pipe[0].corner_a = 9; /* no such corner: the loader names the pipe's port */
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT);
    CHECK_MSG(strstr(ih_last_error(), "[pipe.1]"), "%s", ih_last_error());
    s.pipe[0].corner_a = ih_model_suspension(a)->pipe[0].corner_a;
    sc.size = 8;
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_ERR_INPUT && strstr(ih_last_error(), "size"));
    CHECK(ih_model_create(NULL, &v, &s, &m) == IH_ERR_INPUT && ih_model_create(&sc, &v, &s, NULL) == IH_ERR_INPUT);
    sc.size = sizeof sc;
    /* changed in memory, then created: the change counts, and ih_model_set works on the result */
    v.mass_kg = 7000.0;
    CHECK(ih_model_create(&sc, &v, &s, &m) == IH_OK && m);
    if (m) {
        CHECK(ih_model_vehicle(m)->mass_kg == 7000.0);
        CHECK(ih_model_set(m, "body.mass_kg=7100") == IH_OK && ih_model_vehicle(m)->mass_kg == 7100.0);
        ih_model_free(m);
    }
    /* the texts: what ih_vehicle_to_ini writes loads back (the mass as written, 17 digits) */
    char *text = NULL;
    v.mass_kg = 0.1 + 0.2; /* 0.30000000000000004: survives only with 17 digits */
    CHECK(ih_vehicle_to_ini(&v, &text) == IH_OK && text && strstr(text, "mass_kg = 0.30000000000000004\n"));
    ih_free(text);
    /* release frees the library's block only: a field pointed at the caller's array stays */
    ih_axle_def mine[2] = { v.axle[0], v.axle[1] };
    v.axle = mine;
    ih_vehicle_def_release(&v);
    CHECK(v.alloc == NULL && v.name == NULL && v.axle == mine && v.naxle == 2 && mine[1].tyre_file == NULL);
    ih_scenario_def_release(&sc);
    ih_suspension_def_release(&s);
    CHECK(s.strut == NULL && s.nstrut == 0 && s.pipe == NULL && s.npipe == 0 && sc.road.bump == NULL);
    ih_suspension_def_release(&s); /* twice: nothing left to free */
    CHECK(ih_suspension_to_ini(NULL, &text) == IH_ERR_INPUT);
    ih_model_free(a);
}

#include <limits.h>
#include "run/run_internal.h"

/* A fishhook of model m into r (every row), its summary into s. */
static ih_status fishhook_rows(const ih_model *m, rows *r, ih_summary *s, const char *outdir) {
    memset(r, 0, sizeof *r);
    ih_run_options o = ih_run_default_options();
    o.user = r;
    o.on_columns = on_columns;
    o.on_row = on_row;
    o.outdir = outdir;
    o.keep_sis_trace = outdir != NULL; /* a kept SIS trace is always run, never taken from the cache */
    return ih_model_run(m, &o, s);
}

/* The SIS pre-run of a fishhook is kept per process by its exact inputs: a second fishhook of the
 * same vehicle and suspension at another speed takes it (the same bytes as running it), and any
 * change of what the SIS depends on (a suspension key, the tyre file's content) runs it again. */
void test_sis_cache(void) {
    ih_model *m = NULL;
    const char *ov[] = { "scenario.speed_kmh=45", "scenario.duration_s=6" };
    CHECK_MSG(ih_model_load("scenarios/fishhook.ini", ov, 2, &m) == IH_OK, "%s", ih_last_error());
    if (!m) return;
    rows a, b;
    ih_summary s1, s2, s3;
    long h0 = run_sis_cache_hits();
    CHECK(fishhook_rows(m, &a, &s1, NULL) == IH_OK);
    free(a.v);
    CHECK(ih_model_set(m, "scenario.speed_kmh=50") == IH_OK);
    CHECK(fishhook_rows(m, &a, &s2, NULL) == IH_OK);                 /* from the cache */
    CHECK_MSG(run_sis_cache_hits() == h0 + 1, "%ld hits", run_sis_cache_hits() - h0);
    CHECK(fishhook_rows(m, &b, &s3, th_tmp("sis_cache_run")) == IH_OK); /* run afresh */
    CHECK(run_sis_cache_hits() == h0 + 1);
    CHECK(s2.fishhook_amplitude_deg == s3.fishhook_amplitude_deg && s2.delta_sw_0p3g_deg == s3.delta_sw_0p3g_deg);
    CHECK(a.nrow > 100 && a.nrow == b.nrow && !memcmp(a.v, b.v, sizeof(double) * (size_t)a.nrow * (size_t)a.ncol));
    free(a.v);
    free(b.v);
    /* a stiffer rear (gas volume -30 %): another SIS, another amplitude */
    CHECK(ih_model_set(m, "strut.rl.V40_m3=0.001") == IH_OK && ih_model_set(m, "strut.rr.V40_m3=0.001") == IH_OK);
    CHECK(fishhook_rows(m, &a, &s3, NULL) == IH_OK);
    free(a.v);
    CHECK(run_sis_cache_hits() == h0 + 1);
    CHECK_MSG(s3.fishhook_amplitude_deg != s2.fishhook_amplitude_deg, "%.9g", s3.fishhook_amplitude_deg);
    ih_model_free(m);
    /* the same vehicle text naming a tyre file whose content changed: run again */
    char dir[1100], tir[1200], cmd[4200];
    snprintf(dir, sizeof dir, "%s", th_tmp("sis_cache_tyre"));
    snprintf(tir, sizeof tir, "%s/front.tir", dir);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s' && cp models/tyres/ihsim_steer_315_80R22_5.tir '%s'", dir, dir, tir);
    CHECK(system(cmd) == 0);
    char set[PATH_MAX + 32];
    char abs_tir[PATH_MAX];
    snprintf(set, sizeof set, "axle.front.tyre_file=%s", realpath(tir, abs_tir) ? abs_tir : tir); /* relative to the vehicle file */
    const char *ov2[] = { "scenario.speed_kmh=45", "scenario.duration_s=6", set };
    CHECK_MSG(ih_model_load("scenarios/fishhook.ini", ov2, 3, &m) == IH_OK, "%s", ih_last_error());
    if (!m) return;
    CHECK(fishhook_rows(m, &a, &s1, NULL) == IH_OK);
    free(a.v);
    snprintf(cmd, sizeof cmd, "sed -i 's/^PKY1 = -7.0/PKY1 = -9.0/' '%s'", tir); /* cornering stiffness up */
    CHECK(system(cmd) == 0);
    long h1 = run_sis_cache_hits();
    CHECK(fishhook_rows(m, &a, &s2, NULL) == IH_OK);
    free(a.v);
    CHECK(run_sis_cache_hits() == h1);
    CHECK_MSG(s2.fishhook_amplitude_deg != s1.fishhook_amplitude_deg, "%.9g %.9g", s1.fishhook_amplitude_deg, s2.fishhook_amplitude_deg);
    ih_model_free(m);
    /* the rear tyre's file and the road profile's are part of the key too */
    char rear[1200], csv[1200], set_r[PATH_MAX + 32], set_c[PATH_MAX + 32];
    snprintf(rear, sizeof rear, "%s/rear.tir", dir);
    snprintf(csv, sizeof csv, "%s/road.csv", dir);
    snprintf(cmd, sizeof cmd, "cp models/tyres/ihsim_drive_315_80R22_5.tir '%s' && printf 'distance_m,left_m,right_m\n-100,0,0\n2000,0,0\n' > '%s'",
             rear, csv);
    CHECK(system(cmd) == 0);
    snprintf(set_r, sizeof set_r, "axle.rear.tyre_file=%s", realpath(rear, abs_tir) ? abs_tir : rear);
    snprintf(set_c, sizeof set_c, "road.csv_file=%s", realpath(csv, abs_tir) ? abs_tir : csv);
    const char *ov3[] = { "scenario.speed_kmh=45", "scenario.duration_s=6", set_r, set_c };
    CHECK_MSG(ih_model_load("scenarios/fishhook.ini", ov3, 4, &m) == IH_OK, "%s", ih_last_error());
    if (!m) return;
    CHECK(fishhook_rows(m, &a, &s1, NULL) == IH_OK);
    free(a.v);
    long h2 = run_sis_cache_hits();
    CHECK(fishhook_rows(m, &a, &s1, NULL) == IH_OK && run_sis_cache_hits() == h2 + 1); /* unchanged: a hit */
    free(a.v);
    snprintf(cmd, sizeof cmd, "sed -i 's/^PKY1 = -8.0/PKY1 = -10.0/' '%s'", rear);
    CHECK(system(cmd) == 0);
    CHECK(fishhook_rows(m, &a, &s1, NULL) == IH_OK && run_sis_cache_hits() == h2 + 1); /* the rear tyre edited: a miss */
    free(a.v);
    snprintf(cmd, sizeof cmd, "printf 'distance_m,left_m,right_m\n-100,0,0\n100,0,0\n100.5,0.05,0.05\n2000,0.05,0.05\n' > '%s'", csv);
    CHECK(system(cmd) == 0);
    CHECK(fishhook_rows(m, &a, &s1, NULL) == IH_OK && run_sis_cache_hits() == h2 + 1); /* the road edited: a miss */
    free(a.v);
    ih_model_free(m);
}

/* Every shipped definition, as the public definition a model gives (ih_model_* views) or a
 * loader fills, writes the same INI text as the engine's definition it came from: nothing of it
 * is lost, swapped or changed in either direction of io/defs_public.c (the texts hold every key
 * that is not at its default; the overrides give the scenario a steering table, bumps past the
 * runs' first second and relaxation lengths, which no shipped file sets). */
static void text_round_trip(const char *scenario, const char *const *ov, int nov) {
    ih_model *m = NULL;
    CHECK_MSG(ih_model_load(scenario, ov, nov, &m) == IH_OK, "%s: %s", scenario, ih_last_error());
    if (!m) return;
    char *a = NULL, *b = NULL;
    CHECK(ih_scenario_text_of(run_model_scn(m), &a) == IH_OK && ih_scenario_to_ini(ih_model_scenario(m), &b) == IH_OK);
    CHECK_MSG(a && b && !strcmp(a, b), "%s: the scenario's public definition writes another text", scenario);
    free(a), ih_free(b), a = b = NULL;
    CHECK(ih_vehicle_text_of(run_model_veh(m), &a) == IH_OK && ih_vehicle_to_ini(ih_model_vehicle(m), &b) == IH_OK);
    CHECK_MSG(a && b && !strcmp(a, b), "%s: the vehicle's public definition writes another text", scenario);
    free(a), ih_free(b), a = b = NULL;
    CHECK(ih_suspension_text_of(run_model_susp(m), &a) == IH_OK && ih_suspension_to_ini(ih_model_suspension(m), &b) == IH_OK);
    CHECK_MSG(a && b && !strcmp(a, b), "%s: the suspension's public definition writes another text", scenario);
    free(a), ih_free(b);
    ih_model_free(m);
}

void test_defs_text_round_trip(void) {
    static const char *const scen[] = { "scenarios/bump.ini", "scenarios/bump_left.ini", "scenarios/flat.ini",
                                        "scenarios/random_road.ini", "scenarios/braking.ini", "scenarios/brake_in_turn.ini",
                                        "scenarios/step_steer.ini", "scenarios/sis.ini", "scenarios/fishhook.ini" };
    for (size_t i = 0; i < sizeof scen / sizeof *scen; i++) text_round_trip(scen[i], NULL, 0);
    const char *ov[] = { "steer.input=table", "steer.table=0:0, 1:0, 1.5:90, 4:-30", "axle.front.relax_long_m=0.31",
                         "axle.rear.relax_lat_m=0.77", "axle.rear.tyre_limits=extrapolate", "scenario.oil_temperature_C=60" };
    text_round_trip("scenarios/brake_in_turn.ini", ov, 6);
    glob_t g;
    int n = 0;
    if (glob("models/suspensions/*.ini", 0, NULL, &g) == 0) {
        for (size_t i = 0; i < g.gl_pathc; i++, n++) {
            char set[300];
            snprintf(set, sizeof set, "scenario.suspension=../%s", g.gl_pathv[i]);
            const char *o1[1] = { set };
            text_round_trip("scenarios/bump.ini", o1, 1);
        }
        globfree(&g);
    }
    CHECK(n >= 26);
    /* design inputs (sizes absent, [design] targets): the loader's public definition against its own */
    n = 0;
    if (glob("models/designs/*.ini", 0, NULL, &g) == 0) {
        for (size_t i = 0; i < g.gl_pathc; i++, n++) {
            def_suspension *e = malloc(sizeof *e);
            ih_suspension_def d;
            char *a = NULL, *b = NULL;
            CHECK(e && ih_suspension_load_design_src(g.gl_pathv[i], NULL, e) == IH_OK && ih_suspension_load_design(g.gl_pathv[i], &d) == IH_OK);
            CHECK(d.design.present == 1 && d.design.naxle == 2 && d.design.m_corner_kg[1] == e->design.m_corner_kg[1] &&
                  d.design.ts_m[0] == e->design.ts_m[0] && d.design.zeta_crack == e->design.zeta_crack &&
                  d.design.zeta_open == e->design.zeta_open && !strcmp(d.design.note, e->design.note));
            CHECK(ih_suspension_text_of(e, &a) == IH_OK && ih_suspension_to_ini(&d, &b) == IH_OK);
            CHECK_MSG(a && b && !strcmp(a, b), "%s: the design's public definition writes another text", g.gl_pathv[i]);
            free(a), ih_free(b), free(e);
            ih_suspension_def_release(&d);
        }
        globfree(&g);
    }
    CHECK(n >= 26);
}

/* The counts and lengths at their bounds: the engine's arrays hold 16 pipes, 16 bumps, 64 table
 * rows and 63-byte names; one more is refused by name, never written past; a count without its
 * array is refused. */
void test_defs_boundaries(void) {
    ih_model *m = NULL;
    CHECK(ih_model_load("scenarios/bump.ini", NULL, 0, &m) == IH_OK);
    if (!m) return;
    ih_suspension_def s = *ih_model_suspension(m), c;
    ih_scenario_def sc = *ih_model_scenario(m), cc;
    ih_pipe_def pipes[17];
    ih_bump_def bumps[17];
    double t[65], deg[65];
    for (int i = 0; i < 17; i++) pipes[i] = s.npipe ? s.pipe[0] : (ih_pipe_def){ 0 }, bumps[i] = (ih_bump_def){ 0 };
    for (int i = 0; i < 65; i++) t[i] = i, deg[i] = 0;
    s.pipe = pipes, s.npipe = 16;
    CHECK_MSG(ih_suspension_def_copy(&s, &c) == IH_OK && c.npipe == 16, "%s", ih_last_error());
    ih_suspension_def_release(&c);
    s.npipe = 17;
    CHECK(ih_suspension_def_copy(&s, &c) == IH_ERR_INPUT && strstr(ih_last_error(), "suspension.npipe is 17 (valid: 0 to 16)"));
    s.npipe = -1;
    CHECK(ih_suspension_def_copy(&s, &c) == IH_ERR_INPUT && strstr(ih_last_error(), "suspension.npipe is -1"));
    s.npipe = 1, s.pipe = NULL;
    CHECK(ih_suspension_def_copy(&s, &c) == IH_ERR_INPUT && strstr(ih_last_error(), "suspension.npipe is 1 but suspension.pipe is NULL"));
    s = *ih_model_suspension(m);
    sc.road.bump = bumps, sc.road.nbump = 16;
    CHECK(ih_scenario_def_copy(&sc, &cc) == IH_OK && cc.road.nbump == 16);
    ih_scenario_def_release(&cc);
    sc.road.nbump = 17;
    CHECK(ih_scenario_def_copy(&sc, &cc) == IH_ERR_INPUT && strstr(ih_last_error(), "scenario.road.nbump is 17 (valid: 0 to 16)"));
    sc = *ih_model_scenario(m);
    sc.steer.table_t = t, sc.steer.table_deg = deg, sc.steer.ntable = 64;
    CHECK(ih_scenario_def_copy(&sc, &cc) == IH_OK && cc.steer.ntable == 64 && cc.steer.table_t[63] == 63);
    ih_scenario_def_release(&cc);
    sc.steer.ntable = 65;
    CHECK(ih_scenario_def_copy(&sc, &cc) == IH_ERR_INPUT && strstr(ih_last_error(), "scenario.steer.ntable is 65 (valid: 0 to 64)"));
    sc.steer.ntable = 2, sc.steer.table_deg = NULL;
    CHECK(ih_scenario_def_copy(&sc, &cc) == IH_ERR_INPUT && strstr(ih_last_error(), "table_deg is NULL"));
    sc = *ih_model_scenario(m);
    char name[65];
    memset(name, 'n', sizeof name);
    name[63] = 0; /* 63 bytes: the most a name holds */
    sc.name = name;
    CHECK_MSG(ih_scenario_def_copy(&sc, &cc) == IH_OK && strlen(cc.name) == 63, "%s", ih_last_error());
    ih_scenario_def_release(&cc);
    name[63] = 'n', name[64] = 0;
    CHECK(ih_scenario_def_copy(&sc, &cc) == IH_ERR_INPUT && strstr(ih_last_error(), "scenario.name is 64 bytes long (valid: at most 63)"));
    sc = *ih_model_scenario(m);
    /* a design's per-axle targets come with it and only with it */
    s.design.present = 1, s.design.naxle = 0;
    CHECK(ih_suspension_def_copy(&s, &c) == IH_ERR_INPUT && strstr(ih_last_error(), "design.naxle is 0 (valid: 2"));
    s.design.present = 0, s.design.naxle = 2;
    CHECK(ih_suspension_def_copy(&s, &c) == IH_ERR_INPUT && strstr(ih_last_error(), "valid: 0 while design.present is 0"));
    s = *ih_model_suspension(m);
    /* a view has no block of its own: a release of it (or of a copy by value) frees nothing */
    ih_suspension_def v = *ih_model_suspension(m);
    CHECK(v.alloc == NULL);
    ih_suspension_def_release(&v);
    CHECK(v.strut == ih_model_suspension(m)->strut && v.nstrut == 4);
    /* a copy onto itself replaces its block (nothing leaks: make asan) */
    CHECK(ih_suspension_def_copy(ih_model_suspension(m), &c) == IH_OK);
    void *old = c.alloc;
    CHECK(ih_suspension_def_copy(&c, &c) == IH_OK && c.alloc && c.alloc != old && c.nstrut == 4);
    /* release leaves what the caller pointed at its own memory */
    ih_strut_def own[4];
    memcpy(own, c.strut, sizeof own);
    char myname[] = "mine";
    c.strut = own, c.name = myname;
    ih_suspension_def_release(&c);
    CHECK(c.strut == own && c.nstrut == 4 && c.name == myname && c.pipe == NULL && c.alloc == NULL);
    ih_model_free(m);
}
