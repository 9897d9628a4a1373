/* ihsim_study.h's synthesis files and sweep (ih_synth_files_*, ih_sweep_*): every argument check
 * refused with the field named (nothing written); the chunk arithmetic against its closed form
 * (ceil(space / IH_SYNTH_CHUNK) chunks, chunk k in shard K of N exactly when k mod N = K - 1, each
 * chunk in exactly one shard); a chunk file holding exactly the plan's indices of its range, in
 * order (ih_synth_in_plan counted independently); the catalogue step refusing a missing chunk with
 * its path and plan id; the plan id independent of the order of the types; the sweep's folders
 * told apart at half the resolution, its lock held from create to free. */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "ihsim/ihsim_io.h"
#include "ihsim/ihsim_study.h"

static int has(const char *a, const char *b) { return strstr(ih_last_error(), a) && strstr(ih_last_error(), b); }

/* A synthesis of design C1 without load cases over the given types and pipes. */
static ih_synth *make_synth(ih_suspension_def *d, const char *const *types, int ntypes, int max_pipes) {
    ih_synth_def def = ih_synth_default_def();
    def.design = d;
    def.load_cases = 0;
    def.types = types;
    def.ntypes = ntypes;
    def.max_pipes = max_pipes;
    ih_synth *y = NULL;
    CHECK_MSG(ih_synth_create(&def, &y) == IH_OK, "%s", ih_last_error());
    return y;
}

static void files_def_refusals(const ih_synth *y) {
    ih_synth_files *f = (ih_synth_files *)1;
    ih_synth_files_def d = ih_synth_files_default_def();
    d.design_path = "models/designs/C1.ini";
    CHECK(ih_synth_files_create(y, NULL, &f) == IH_ERR_INPUT && f == NULL);
    CHECK(ih_synth_files_create(NULL, &d, &f) == IH_ERR_INPUT && has("y or def", "NULL"));
    ih_synth_files_def bad = d;
    bad.size = 1;
    CHECK(ih_synth_files_create(y, &bad, &f) == IH_ERR_INPUT && has("def->size", "bytes"));
    bad = d, bad.outdir = "";
    CHECK(ih_synth_files_create(y, &bad, &f) == IH_ERR_INPUT && has("def->outdir", "valid"));
    bad = d, bad.design_path = NULL;
    CHECK(ih_synth_files_create(y, &bad, &f) == IH_ERR_INPUT && has("def->design_path", "valid"));
    static const double w[][4] = { { 0, 0, 0, 0 }, { -1, 1, 1, 1 }, { NAN, 1, 1, 1 }, { 1, 1, 1, 2e6 } };
    for (int i = 0; i < 4; i++) {
        bad = d;
        memcpy(bad.weight, w[i], sizeof bad.weight);
        CHECK_MSG(ih_synth_files_create(y, &bad, &f) == IH_ERR_INPUT && has("def->weight", "valid"), "case %d: %s", i, ih_last_error());
    }
    bad = d, bad.top = 1001;
    CHECK(ih_synth_files_create(y, &bad, &f) == IH_ERR_INPUT && has("def->top", "0 .. 1000"));
    bad = d, bad.design_path = "no/such/design.ini";
    CHECK(ih_synth_files_create(y, &bad, &f) == IH_ERR_INPUT && has("no/such/design.ini", ""));
    CHECK(ih_synth_files_create(y, &d, NULL) == IH_ERR_INPUT);
}

/* Shards: each chunk in exactly one of N, the one of k mod N = K - 1; (0, 0) all; bad K/N none. */
static void shard_closed_form(void) {
    for (long k = 0; k < 40; k++)
        for (int n = 1; n <= 7; n++) {
            int in = 0;
            for (int s = 1; s <= n; s++) {
                int m = ih_synth_chunk_in_shard(k, s, n);
                in += m;
                CHECK(m == (k % n == s - 1));
            }
            CHECK(in == 1 && ih_synth_chunk_in_shard(k, 0, 0) == 1);
            CHECK(ih_synth_chunk_in_shard(k, 0, n) == 0 && ih_synth_chunk_in_shard(k, n + 1, n) == 0);
        }
    CHECK(ih_synth_chunk_in_shard(-1, 1, 1) == 0);
}

/* The lines of a chunk file: each one's first field (its index) into idx, at most max; the count. */
static long chunk_indices(const char *path, long *idx, long max) {
    FILE *f = fopen(path, "r");
    long n = 0;
    char line[8192];
    while (f && fgets(line, sizeof line, f) && n < max) idx[n++] = strtol(line, NULL, 10);
    if (f) fclose(f);
    return n;
}

void test_study_synth_files(void) {
    ih_suspension_def d;
    CHECK(ih_suspension_load_design("models/designs/C1.ini", &d) == IH_OK);
    const char *ab[] = { "AABB", "BBBB" }, *ba[] = { "BBBB", "AABB" };
    ih_synth *y = make_synth(&d, ab, 2, 2), *y2 = make_synth(&d, ba, 2, 2), *y3 = make_synth(&d, ab, 2, 3);
    if (!y || !y2 || !y3) return;
    files_def_refusals(y);
    shard_closed_form();
    ih_synth_files_def fd = ih_synth_files_default_def();
    fd.design_path = "models/designs/C1.ini";
    fd.vehicle_path = "models/vehicles/truck_2axle.ini";
    fd.outdir = th_tmp("study_synth_files");
    ih_synth_files *f = NULL, *f2 = NULL, *f3 = NULL;
    CHECK(ih_synth_files_create(y, &fd, &f) == IH_OK && ih_synth_files_create(y2, &fd, &f2) == IH_OK &&
          ih_synth_files_create(y3, &fd, &f3) == IH_OK);
    if (!f || !f2 || !f3) return;
    const char *id = ih_synth_files_plan_id(f);
    CHECK(strlen(id) == 16 && strspn(id, "0123456789abcdef") == 16);
    CHECK(!strcmp(id, ih_synth_files_plan_id(f2)) && strcmp(id, ih_synth_files_plan_id(f3))); /* order no, pipes yes */
    char parts[PATH_MAX];
    snprintf(parts, sizeof parts, "%s/parts/%s", fd.outdir, id);
    CHECK(!strcmp(ih_synth_files_parts_dir(f), parts));
    long nc = ih_synth_chunk_count(f), space = ih_synth_space_size(y);
    CHECK(nc == (space + IH_SYNTH_CHUNK - 1) / IH_SYNTH_CHUNK && nc > 0);
    CHECK(ih_synth_chunk_in_plan(f, -1) == 0 && ih_synth_chunk_in_plan(f, nc) == 0);
    CHECK(ih_synth_chunk_write(f, nc) == IH_ERR_INPUT && has("chunk", "valid"));
    CHECK(ih_synth_chunk_write(f, -1) == IH_ERR_INPUT);
    /* the first chunk of the plan written: exactly its in-plan indices, in order */
    long k = 0;
    while (k < nc && !ih_synth_chunk_in_plan(f, k)) k++;
    char cmd[PATH_MAX + 16];
    snprintf(cmd, sizeof cmd, "rm -rf %s", fd.outdir);
    CHECK(system(cmd) == 0);
    CHECK(ih_synth_chunk_done(f, k) == 0);
    ih_synth_catalogue_info info;
    CHECK(ih_synth_catalogue(f, &info) == IH_ERR_INPUT && has("is missing", id));
    CHECK(ih_synth_catalogue_sized(f, &info, sizeof info - 8) == IH_ERR_INPUT && has("out_size", "bytes"));
    CHECK(k < nc && ih_synth_chunk_write(f, k) == IH_OK && ih_synth_chunk_done(f, k) == 1);
    static long idx[IH_SYNTH_CHUNK + 1];
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/chunk_%06ld.csv", parts, k);
    long n = chunk_indices(path, idx, IH_SYNTH_CHUNK + 1), want = 0, bad = 0;
    for (long i = k * IH_SYNTH_CHUNK; i < (k + 1) * IH_SYNTH_CHUNK && i < space; i++)
        if (ih_synth_in_plan(y, i)) bad += want >= n || idx[want] != i, want++;
    CHECK_MSG(n == want && bad == 0, "chunk %ld: %ld lines, %ld of the plan, %ld out of place", k, n, want, bad);
    CHECK(ih_synth_row_write(NULL, NULL) == IH_ERR_INPUT);
    CHECK(!strncmp(ih_synth_row_columns(), "index,wiring,", 13) && !strchr(ih_synth_row_columns(), '\n'));
    ih_synth_files_free(f), ih_synth_files_free(f2), ih_synth_files_free(f3), ih_synth_files_free(NULL);
    ih_synth_free(y), ih_synth_free(y2), ih_synth_free(y3);
    ih_suspension_def_release(&d);
}

/* ------------------------------------------------------------------ sweep */

static ih_sweep_def sweep_def(const char *outdir) {
    ih_sweep_def d = ih_sweep_default_def();
    d.scenario = "scenarios/fishhook.ini";
    d.outdir = outdir;
    return d;
}

static void sweep_refusals(const char *outdir) {
    ih_sweep *s = (ih_sweep *)1;
    ih_sweep_def d = sweep_def(outdir), b;
    CHECK(ih_sweep_create(NULL, &s) == IH_ERR_INPUT);
    CHECK(ih_sweep_create(&d, NULL) == IH_ERR_INPUT);
    b = d, b.size = 3;
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && s == NULL && has("def->size", "bytes"));
    static const double bounds[][4] = { { 60, 30, 5, 0.5 }, { -1, 30, 5, 0.5 }, { 30, 400, 5, 0.5 }, { 30, 60, 0, 0.5 },
                                        { 30, 60, 5, 0 }, { 30, 60, 1e-7, 0.5 }, { 30, 60, 5, NAN }, { 30, 60, 5, 1e-7 } };
    for (int i = 0; i < 8; i++) {
        b = d, b.lo_kmh = bounds[i][0], b.hi_kmh = bounds[i][1], b.step_kmh = bounds[i][2], b.resolution_kmh = bounds[i][3];
        CHECK_MSG(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("_kmh", "valid"), "case %d: %s", i, ih_last_error());
    }
    b = d, b.criterion = IH_CRITERION_ROLLOVER;
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("def->criterion", "valid"));
    b = d, b.jobs = 0;
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("def->jobs", "valid"));
    b = d, b.jobs = IH_SWEEP_MAX_JOBS + 1;
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("def->jobs", "valid"));
    b = d, b.nsets = 65, b.sets = NULL;
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("nsets", "valid"));
    b = d, b.scenario = "scenarios/bump.ini";
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("is a ride scenario", "scenarios/bump.ini"));
    b = d, b.scenario = "no/such.ini";
    CHECK(ih_sweep_create(&b, &s) == IH_ERR_INPUT && has("no/such.ini", ""));
    CHECK(access(outdir, F_OK) != 0); /* refused: nothing written */
}

void test_study_sweep_args(void) {
    const char *outdir = th_tmp("study_sweep_args");
    char cmd[PATH_MAX + 16], a[PATH_MAX], b[PATH_MAX];
    snprintf(cmd, sizeof cmd, "rm -rf %s", outdir);
    CHECK(system(cmd) == 0);
    sweep_refusals(outdir);
    ih_sweep_def d = sweep_def(outdir);
    d.resolution_kmh = 0.001; /* two speeds 0.0005 km/h apart must have two folders */
    ih_sweep *s = NULL, *s2 = NULL;
    CHECK_MSG(ih_sweep_create(&d, &s) == IH_OK, "%s", ih_last_error());
    if (!s) return;
    CHECK(ih_sweep_point_dir(s, 30.0, a, sizeof a) == IH_OK && ih_sweep_point_dir(s, 30.0005, b, sizeof b) == IH_OK && strcmp(a, b));
    CHECK(ih_sweep_point_dir(s, 30.0, a, 8) == IH_ERR_INPUT);
    CHECK(ih_sweep_create(&d, &s2) == IH_ERR_IO && s2 == NULL && has("in use", "")); /* the lock is the first's */
    ih_sweep_point p;
    memset(&p, 0, sizeof p);
    CHECK(ih_sweep_run(s, 0, &p) == IH_ERR_INPUT && has("point 0", "valid")); /* no round yet */
    CHECK(ih_sweep_report(s, 0, &p) == IH_ERR_INPUT);
    CHECK(ih_sweep_finish(s) == IH_ERR_INPUT && has("not ended", ""));
    CHECK(ih_sweep_finish(NULL) == IH_ERR_INPUT && has("sweep is NULL", "") && ih_sweep_run(s, 0, NULL) == IH_ERR_INPUT && has("out is NULL", ""));
    ih_sweep_result r;
    CHECK(ih_sweep_result_sized(s, &r, sizeof r - 4) == IH_ERR_INPUT);
    CHECK(ih_sweep_result_get(s, &r) == IH_OK && r.state == IH_BRACKET_RUNNING && r.runs == 0 && isnan(r.below_kmh) && r.decimals >= 4);
    CHECK(isnan(ih_sweep_speed(s, 0)));
    ih_sweep_free(s);
    snprintf(a, sizeof a, "%s/sweep.csv", outdir);
    CHECK(access(a, F_OK) != 0); /* not committed */
    CHECK(ih_sweep_create(&d, &s2) == IH_OK); /* the lock released by the free */
    ih_sweep_free(s2);
    ih_sweep_free(NULL);
    /* the bisection's last points can be just over half the resolution apart: with 0.015 km/h,
     * 30.0051 and 30.0149 (0.0098 apart, both "30.01" at two decimals) need three */
    d.resolution_kmh = 0.015;
    CHECK_MSG(ih_sweep_create(&d, &s) == IH_OK, "%s", ih_last_error());
    if (!s) return;
    CHECK(ih_sweep_result_get(s, &r) == IH_OK && r.decimals == 3);
    CHECK(ih_sweep_point_dir(s, 30.0051, a, sizeof a) == IH_OK && ih_sweep_point_dir(s, 30.0149, b, sizeof b) == IH_OK);
    CHECK_MSG(strcmp(a, b) != 0, "%s and %s", a, b);
    ih_sweep_free(s);
}

/* ------------------------------------------------------------------ damaged chunks */

/* Copy src to dst, keeping its first keep bytes (-1: all) and appending extra. */
static int copy_cut(const char *src, const char *dst, long keep, const char *extra) {
    FILE *in = fopen(src, "rb"), *out = in ? fopen(dst, "wb") : NULL;
    long n = 0;
    int c;
    while (out && (c = fgetc(in)) != EOF && (keep < 0 || n < keep)) fputc(c, out), n++;
    if (out && extra) fputs(extra, out);
    int ok = out && fclose(out) == 0;
    if (in) fclose(in);
    return ok;
}

/* A chunk file that is not what ih_synth_chunk_write committed (a line cut short, one lost at the
 * end or in the middle, a foreign line added) makes the catalogue step refuse it, naming the file,
 * instead of cataloguing what is left (a rerun skips a chunk on disk: the catalogue would silently
 * lose those wirings for good); the intact file gives back the same catalogue. */
void test_study_synth_chunk_damaged(void) {
    ih_suspension_def d;
    CHECK(ih_suspension_load_design("models/designs/C1.ini", &d) == IH_OK);
    const char *bb[] = { "BBBB" };
    ih_synth *y = make_synth(&d, bb, 1, 2);
    ih_synth_files_def fd = ih_synth_files_default_def();
    fd.design_path = "models/designs/C1.ini";
    fd.outdir = th_tmp("study_synth_chunk_damaged");
    fd.top = 0;
    ih_synth_files *f = NULL;
    CHECK(y && ih_synth_files_create(y, &fd, &f) == IH_OK);
    if (!f) { ih_synth_free(y); ih_suspension_def_release(&d); return; }
    long nc = ih_synth_chunk_count(f), big = -1, lines_big = 0;
    char path[PATH_MAX + 32], keep[PATH_MAX + 40];
    for (long k = 0; k < nc; k++) {
        if (!ih_synth_chunk_in_plan(f, k)) continue;
        CHECK(ih_synth_chunk_write(f, k) == IH_OK);
        static long idx[IH_SYNTH_CHUNK + 1];
        snprintf(path, sizeof path, "%s/chunk_%06ld.csv", ih_synth_files_parts_dir(f), k);
        long n = chunk_indices(path, idx, IH_SYNTH_CHUNK + 1);
        if (n > lines_big) lines_big = n, big = k;
    }
    ih_synth_catalogue_info good, info;
    CHECK_MSG(ih_synth_catalogue(f, &good) == IH_OK && good.configurations > 0, "%s", ih_last_error());
    CHECK_MSG(big >= 0 && lines_big >= 3, "the largest chunk has %ld lines", lines_big);
    if (big < 0 || lines_big < 3) { ih_synth_files_free(f); ih_synth_free(y); ih_suspension_def_release(&d); return; }
    snprintf(path, sizeof path, "%s/chunk_%06ld.csv", ih_synth_files_parts_dir(f), big);
    snprintf(keep, sizeof keep, "%s.keep", path);
    CHECK(copy_cut(path, keep, -1, NULL));
    FILE *kf = fopen(keep, "rb");
    char first[8192] = "";
    CHECK(kf && fgets(first, sizeof first, kf));
    if (kf) fclose(kf);
    long len1 = (long)strlen(first);
    struct { long cut; const char *extra; const char *why; } dmg[] = {
        { len1 / 2, NULL, "cut short" },                      /* the first line cut in the middle */
        { len1, NULL, "ends before wiring" },                 /* only the first line */
        { -1, "garbage\n", "not the chunk columns" },         /* a foreign line after the rows */
        { -1, first, "not the next wiring" },                 /* a row twice */
        { 0, NULL, "ends before wiring" },                    /* empty */
    };
    for (size_t i = 0; i < sizeof dmg / sizeof *dmg; i++) {
        CHECK(copy_cut(keep, path, dmg[i].cut, dmg[i].extra));
        ih_status st = ih_synth_catalogue(f, &info);
        CHECK_MSG(st == IH_ERR_INPUT && has("is damaged", dmg[i].why) && strstr(ih_last_error(), path), "case %zu: %d %s", i, (int)st,
                  ih_last_error());
    }
    /* a middle row lost: the rows before and after it are each the plan's, one is missing between */
    FILE *in = fopen(keep, "rb"), *out = fopen(path, "wb");
    char line[8192];
    for (int n = 0; in && out && fgets(line, sizeof line, in); n++)
        if (n != 1) fputs(line, out);
    if (in) fclose(in);
    if (out) fclose(out);
    CHECK(ih_synth_catalogue(f, &info) == IH_ERR_INPUT && has("is damaged", "not the next wiring"));
    CHECK(copy_cut(keep, path, -1, NULL));
    CHECK(ih_synth_catalogue(f, &info) == IH_OK && info.configurations == good.configurations && info.feasible == good.feasible);
    ih_synth_files_free(f);
    ih_synth_free(y);
    ih_suspension_def_release(&d);
}

/* The plan id hashes the bytes of the vehicle file (the load cases' vehicle), not its path: a copy
 * gives the same id (its chunks are reused), an edited copy another (its chunks are not); so do
 * the design file's bytes. (A mutant leaving the vehicle out of the id survived every test.) */
void test_study_synth_plan_id_files(void) {
    ih_suspension_def d;
    CHECK(ih_suspension_load_design("models/designs/C1.ini", &d) == IH_OK);
    const char *bb[] = { "BBBB" };
    ih_synth *y = make_synth(&d, bb, 1, 1);
    if (!y) { ih_suspension_def_release(&d); return; }
    char veh[PATH_MAX], veh2[PATH_MAX], des[PATH_MAX], des2[PATH_MAX];
    snprintf(veh, sizeof veh, "%s.ini", th_tmp("plan_id_vehicle_copy"));
    snprintf(veh2, sizeof veh2, "%s.ini", th_tmp("plan_id_vehicle_edit"));
    snprintf(des, sizeof des, "%s.ini", th_tmp("plan_id_design_copy"));
    snprintf(des2, sizeof des2, "%s.ini", th_tmp("plan_id_design_edit"));
    CHECK(th_copy_edit("models/vehicles/truck_2axle.ini", veh, NULL, NULL) == 0);
    CHECK(th_copy_edit("models/vehicles/truck_2axle.ini", veh2, NULL, NULL) == 0);
    FILE *f = fopen(veh2, "a");
    CHECK(f && fputs("\n; an edit\n", f) >= 0 && fclose(f) == 0);
    CHECK(th_copy_edit("models/designs/C1.ini", des, NULL, NULL) == 0 && th_copy_edit("models/designs/C1.ini", des2, NULL, NULL) == 0);
    f = fopen(des2, "a");
    CHECK(f && fputs("\n; an edit\n", f) >= 0 && fclose(f) == 0);
    const char *vehicles[] = { "models/vehicles/truck_2axle.ini", veh, veh2, NULL, "models/vehicles/truck_2axle.ini", "models/vehicles/truck_2axle.ini" };
    const char *designs[] = { "models/designs/C1.ini", "models/designs/C1.ini", "models/designs/C1.ini", "models/designs/C1.ini", des, des2 };
    char id[6][20];
    for (int i = 0; i < 6; i++) {
        ih_synth_files_def fd = ih_synth_files_default_def();
        fd.design_path = designs[i];
        fd.vehicle_path = vehicles[i];
        fd.outdir = th_tmp("plan_id_files");
        ih_synth_files *sf = NULL;
        CHECK_MSG(ih_synth_files_create(y, &fd, &sf) == IH_OK, "%d: %s", i, ih_last_error());
        snprintf(id[i], sizeof id[i], "%s", sf ? ih_synth_files_plan_id(sf) : "");
        ih_synth_files_free(sf);
    }
    CHECK_MSG(!strcmp(id[0], id[1]) && strcmp(id[0], id[2]) && strcmp(id[0], id[3]), "vehicle: %s %s %s %s", id[0], id[1], id[2], id[3]);
    CHECK_MSG(!strcmp(id[0], id[4]) && strcmp(id[0], id[5]), "design: %s %s %s", id[0], id[4], id[5]);
    ih_synth_free(y);
    ih_suspension_def_release(&d);
}
