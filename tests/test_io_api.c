/* The public ihsim_io.h, ih_fixed_body and ih_synth against what they promise, on files and numbers
 * worked out here: an output exists only after its commit and never as a half, a set commits
 * under a MANIFEST that a changed file then fails, every temporary is reported created and gone,
 * a caller's struct of another size is refused, and a fixed body's numbers are those of
 * ih_mode_stiffness and ih_props for the same files. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "harness.h"
#include "ihsim/ihsim_analysis.h"
#include "ihsim/ihsim_io.h"
#include "ihsim/ihsim_study.h"

static int opened, closed;
static void on_temp(void *user, const char *tmp, int open) { (void)user; (void)tmp; if (open) opened++; else closed++; }

static int exists(const char *dir, const char *name) {
    char p[2048];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return access(p, F_OK) == 0;
}

void test_io_api_files(void) {
    const char *dir = th_tmp("io_api");
    CHECK(ih_mkdirs(dir) == IH_OK);
    remove(th_tmp("io_api/a.txt"));
    ih_io_hooks h = { sizeof h, on_temp, NULL, 0 }, bad = h;
    bad.size = sizeof h - 1;
    ih_file *f = NULL;
    CHECK(ih_file_open(dir, "a.txt", &bad, &f) == IH_ERR_INPUT && f == NULL && strstr(ih_last_error(), "hooks->size"));
    opened = closed = 0;
    CHECK(ih_file_open(dir, "a.txt", &h, &f) == IH_OK && f);
    fputs("one\n", ih_file_stream(f));
    CHECK(!exists(dir, "a.txt"));                 /* not there before the commit */
    CHECK(ih_file_commit(f) == IH_OK && exists(dir, "a.txt"));
    CHECK(ih_file_open(dir, "a.txt", &h, &f) == IH_OK);
    fputs("two, never committed\n", ih_file_stream(f));
    ih_file_abort(f);                              /* the earlier complete file stays */
    char *text = NULL;
    size_t len = 0;
    CHECK(ih_read_text(th_tmp("io_api/a.txt"), "test", &text, &len) == IH_OK && text && !strcmp(text, "one\n") && len == 4);
    ih_free(text);
    CHECK(opened == 2 && closed == 2);
    CHECK(ih_read_text(th_tmp("io_api/none.txt"), "test", &text, &len) == IH_ERR_INPUT && text == NULL && strstr(ih_last_error(), "none.txt"));

    /* a set: both files and the MANIFEST, or nothing */
    ih_file_set *s = NULL;
    CHECK(ih_file_set_new(dir, &h, &s) == IH_OK);
    FILE *x = ih_file_set_open(s, "x.csv"), *y = ih_file_set_open(s, "y.csv");
    CHECK(x && y);
    if (x) fputs("a,b\n1,2\n3,4\n", x);
    if (y) fputs("c\n5\n", y);
    CHECK(ih_file_set_commit(s, NULL) == IH_OK);
    CHECK(ih_manifest_ok(dir, "x.csv") == 1 && ih_manifest_ok(dir, "y.csv") == 1 && ih_manifest_ok(dir, "z.csv") == 0);
    char why[200];
    CHECK(ih_manifest_verify(dir, "x.csv", why, sizeof why) == IH_MANIFEST_OK);
    CHECK(ih_manifest_verify(dir, "a.txt", why, sizeof why) == IH_MANIFEST_UNLISTED);
    ih_csv c;
    CHECK(ih_csv_read(th_tmp("io_api/x.csv"), "test", 2, 2, 0, &c) == IH_OK);
    CHECK(c.size == sizeof c && c.ncol == 2 && c.nrow == 2 && c.v[3] == 4 && ih_csv_col(&c, "b") == 1 && ih_csv_col(&c, "q") == -1);
    ih_csv_free(&c);
    CHECK(ih_csv_read_sized(th_tmp("io_api/x.csv"), "test", 2, 2, 0, &c, sizeof c - 8) == IH_ERR_INPUT);
    FILE *g = fopen(th_tmp("io_api/y.csv"), "a");
    if (g) { fputs("6\n", g); fclose(g); }
    CHECK(ih_manifest_verify(dir, "y.csv", why, sizeof why) == IH_MANIFEST_BAD && why[0]);
    CHECK(ih_manifest_ok(dir, NULL) == 0);
    CHECK(ih_file_set_new(dir, &bad, &s) == IH_ERR_INPUT && s == NULL);
    CHECK(opened == closed);

    int fd = ih_dir_lock(dir);
    CHECK(fd >= 0);
    ih_dir_unlock(fd);
    char p[16];
    CHECK(ih_path_join(p, sizeof p, "abc", "def") == IH_OK && !strcmp(p, "abc/def"));
    CHECK(ih_path_join(p, sizeof p, "abcdefgh", "ijklmnop") == IH_ERR_INPUT);
    double v;
    long n;
    CHECK(ih_parse_double(" 1.5e3 ", &v) == 0 && v == 1500 && ih_parse_double("0x10", &v) == -1 && ih_parse_double("nan", &v) == -1);
    CHECK(ih_parse_long("42", 0, 100, &n) == 0 && n == 42 && ih_parse_long("420", 0, 100, &n) == -1);
    /* the FNV-1a step: from FNV's published offset basis, "a" gives the published test vector; from
     * IH_FNV_START (one digit short of that basis, kept: every fingerprint written depends on it) the
     * value worked out by hand (Python: h ^= 97; h = h * 1099511628211 mod 2^64) */
    CHECK(ih_fnv(14695981039346656037ULL, "a", 1) == 0xaf63dc4c8601ec8cULL);
    CHECK(ih_fnv(IH_FNV_START, "a", 1) == 0x44bd8ad473cd9906ULL);
}

void test_io_api_fixed_body(void) {
    ih_suspension_def s;
    ih_vehicle_def veh;
    CHECK(ih_suspension_load("models/suspensions/C1.ini", NULL, 0, &s) == IH_OK);
    CHECK(ih_vehicle_load("models/vehicles/truck_2axle.ini", NULL, 0, &veh) == IH_OK);
    ih_fixed_body *b = NULL;
    CHECK(ih_fixed_body_create(&s, &veh, &b) == IH_OK && b);
    if (!b) return;
    ih_props p;
    CHECK(ih_suspension_props_of(&s, &veh, &p) == IH_OK);
    CHECK(ih_fixed_body_groups(b) == p.dof && ih_fixed_body_has_geometry(b) == 1);
    int members = 0;
    for (int i = 0, g; i < ih_fixed_body_nodes(b); i++) {
        CHECK(ih_fixed_body_node(b, i, &g) != NULL && g >= 0 && g < p.dof);
        members++;
    }
    CHECK(members > 0 && ih_fixed_body_node(b, members, NULL) == NULL && ih_fixed_body_port3_piped(b, 4) == -1);
    ih_body_stiffness k;
    double k3[3];
    CHECK(ih_fixed_body_stiffness(b, IH_BODY_ROLL, 0.02, &k) == IH_OK && ih_mode_stiffness(&s, &veh, "roll", 0.02, k3) == IH_OK);
    CHECK(k.size == sizeof k && k.k_front == k3[0] && k.k_rear == k3[1] && k.k_total == k3[2]);
    CHECK(ih_fixed_body_stiffness(b, IH_BODY_BOUNCE, 0.0, &k) == IH_OK);
    CHECK_REL(k.k_front, p.k_bounce_front_N_per_m, 1e-12);
    CHECK(ih_fixed_body_stiffness(b, (ih_body_mode)7, 0.0, &k) == IH_ERR_INPUT);
    CHECK(ih_fixed_body_stiffness(b, IH_BODY_ROLL, NAN, &k) == IH_ERR_INPUT);
    double d[2];
    CHECK(ih_fixed_body_damping(b, IH_BODY_PITCH, 0.1, d) == IH_OK && isfinite(d[0]) && isnan(d[1]));
    ih_fixed_body_free(b);
    ih_suspension_def v;
    CHECK(ih_suspension_def_copy(&s, &v) == IH_OK); /* a copy of its own: s's struts stay */
    CHECK(ih_suspension_vary(&v, "fl.A3=+10%") == IH_OK && fabs(v.strut[0].A3_m2 / s.strut[0].A3_m2 - 1.1) < 1e-12);
    CHECK(ih_suspension_vary(&v, "fl.A3") == IH_ERR_INPUT);
    ih_suspension_def_release(&v);
    ih_suspension_def_release(&s);
    ih_vehicle_def_release(&veh);
    CHECK(ih_vpi(3, 5, 5, 1) == 0 && fabs(ih_vpi(1, 1, 1, 1) - (0.6 + 2.0 + 0.4)) < 1e-12);
}

void test_io_api_synth(void) {
    ih_suspension_def d;
    CHECK(ih_suspension_load_design("models/designs/C1.ini", &d) == IH_OK);
    ih_synth_def def = ih_synth_default_def();
    def.design = &d;
    def.load_cases = 0;
    ih_synth *y = NULL;
    CHECK(ih_synth_create(&def, &y) == IH_OK && y);
    if (!y) return;
    /* the whole plan: one of each mirror pair, the canonical string of each in the plan being its own */
    long n = ih_synth_space_size(y), in = 0, self = 0;
    for (long i = 0; i < n; i += 97) { /* a spread sample of the space */
        ih_synth_row r;
        if (!ih_synth_in_plan(y, i)) continue;
        in++;
        char canon[IH_WIRING_LEN];
        int is = 0;
        if (i % (97 * 50) == 0) {
            CHECK(ih_synth_evaluate(y, i, &r) == IH_OK && r.index == i && r.size == sizeof r);
            CHECK(ih_wiring_canonical(r.wiring, canon, sizeof canon, &is) == IH_OK && is == 1 && !strcmp(canon, r.wiring));
            self++;
        }
    }
    CHECK(n > 0 && in > 0 && self > 0 && ih_synth_in_plan(y, -1) == 0 && ih_synth_in_plan(y, n) == 0);
    ih_synth_row r;
    CHECK(ih_synth_evaluate(y, n, &r) == IH_ERR_INPUT);
    CHECK(ih_synth_evaluate_sized(y, 0, &r, sizeof r - 8) == IH_ERR_INPUT);
    char w[IH_WIRING_LEN];
    CHECK(ih_wiring_of_suspension(&d, w, sizeof w) == IH_OK);
    ih_suspension_def sized;
    CHECK(ih_synth_evaluate_wiring(y, w, &r, &sized) == IH_OK && r.index == -1 && !strcmp(r.wiring, w) && r.feasible == 1);
    CHECK(sized.alloc && sized.nstrut == 4 && !strcmp(sized.name, w)); /* sized: a block of its own */
    ih_suspension_def_release(&sized);
    CHECK(ih_synth_evaluate_wiring(y, "XX", &r, NULL) == IH_ERR_INPUT);
    ih_synth_free(y);
    const char *types[] = { "ABC" };
    def.types = types;
    def.ntypes = 1;
    CHECK(ih_synth_create(&def, &y) == IH_ERR_INPUT && y == NULL && strstr(ih_last_error(), "def->types[0]"));
    def.ntypes = 0;
    def.load_cases = 1; /* the load cases need the vehicle */
    CHECK(ih_synth_create(&def, &y) == IH_ERR_INPUT && strstr(ih_last_error(), "def->vehicle"));
    ih_suspension_def_release(&d);
}

/* Names the public I/O functions are handed: an empty folder, a lock or file name that leaves
 * its folder, a path naming a folder, and a NULL stream are refused with a message (an empty
 * folder name once wrote past a 1-byte copy), nothing created outside the folder. */
void test_io_api_names(void) {
    char dir[512], out[600];
    snprintf(dir, sizeof dir, "%s", th_tmp("io_api_names"));
    CHECK(ih_mkdirs(dir) == IH_OK);
    CHECK(ih_mkdirs("") == IH_ERR_INPUT && strstr(ih_last_error(), "empty folder name"));
    CHECK(ih_dir_lock("") < 0 && strstr(ih_last_error(), "empty folder name"));
    CHECK(ih_dir_lock_named(dir, "../x.lock") < 0 && strstr(ih_last_error(), "without '/'"));
    snprintf(out, sizeof out, "%s/../x.lock", dir);
    CHECK(access(out, F_OK) != 0);
    ih_file *f = NULL;
    CHECK(ih_file_open(dir, "../escape.txt", NULL, &f) == IH_ERR_INPUT && f == NULL && strstr(ih_last_error(), "no '..'"));
    CHECK(ih_file_open(dir, "/abs.txt", NULL, &f) == IH_ERR_INPUT && ih_file_open(dir, "", NULL, &f) == IH_ERR_INPUT);
    snprintf(out, sizeof out, "%s/", dir);
    CHECK(ih_file_open_path(out, NULL, &f) == IH_ERR_INPUT && strstr(ih_last_error(), "not a folder's"));
    CHECK(ih_file_open(dir, "a..b.txt", NULL, &f) == IH_OK && f); /* '..' inside a name is a name */
    ih_file_abort(f);
    ih_write_key_reference(NULL);
    CHECK(strstr(ih_last_error(), "ih_write_key_reference: out is NULL") != NULL);
    ih_plan_def d = ih_plan_default_def();
    d.nscenarios = -3;
    CHECK(ih_plan_size(&d) == -1);
}
