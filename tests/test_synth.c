/* Tests of ihsim synth (issue 14): the enumeration against an independent brute force, the
 * paper's configurations, the mirror, Fig. 2, canonical strings, and the command end to end.
 *
 * The brute force here is written differently from src/synth/wiring.c on purpose: it partitions
 * all 12 ports at once (not oil and gas apart), by choosing the block of the first free port among
 * the compatible ports (not restricted-growth strings), computes DOF on the 16 chambers of the four
 * struts with MODEL.md section 7's joins (not on the 8 chamber sets), and counts the mirror classes
 * by Burnside's lemma (orbits = (wirings + mirror-fixed wirings) / 2), not by picking
 * representatives. */
#define _GNU_SOURCE
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analysis/props.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "synth/evaluate.h"
#include "synth/wiring.h"

/* ---------------------------------------------------------------- brute force */

typedef struct bf {
    char types[5];
    int block[12];     /* port 3c + k (k: ports 1, 3, 4) -> block id (the block's first port) */
    long n, fix;       /* wirings, mirror-fixed wirings */
    long n_dof[9], fix_dof[9];
} bf;

static int bf_gas(const char *t, int p) { return p % 3 == 2 || (p % 3 == 1 && t[p / 3] == 'A'); }

static int bf_root(int *u, int i) { while (u[i] != i) i = u[i] = u[u[i]]; return i; }
static void bf_join(int *u, int a, int b) { u[bf_root(u, a)] = bf_root(u, b); }

/* DOF on 16 chambers (4 c + j, j = 0..3 for chambers 1..4): a12 joins 1-2, chamber 2 joins gas 4,
 * strut B's a13 joins 1-3 while port 3 is alone; a pipe line joins the chambers of its ports. */
static int bf_dof(const bf *b) {
    static const int chamber_of_port[3] = { 0, 2, 3 };
    int u[16];
    for (int i = 0; i < 16; i++) u[i] = i;
    for (int c = 0; c < 4; c++) {
        bf_join(u, 4 * c + 0, 4 * c + 1);
        bf_join(u, 4 * c + 1, 4 * c + 3);
        int alone = 1;
        for (int q = 0; q < 12; q++) alone &= q == 3 * c + 1 || b->block[q] != b->block[3 * c + 1];
        if (b->types[c] == 'B' && alone) bf_join(u, 4 * c + 0, 4 * c + 2);
    }
    for (int p = 0; p < 12; p++) bf_join(u, 4 * (p / 3) + chamber_of_port[p % 3], 4 * (b->block[p] / 3) + chamber_of_port[b->block[p] % 3]);
    int n = 0;
    for (int i = 0; i < 16; i++) n += bf_root(u, i) == i;
    return n;
}

/* Is the wiring its own mirror (fl <-> fr, rl <-> rr)? Types must be symmetric and every pair of
 * ports in one block must map to a pair in one block. */
static int bf_fixed(const bf *b) {
    if (b->types[0] != b->types[1] || b->types[2] != b->types[3]) return 0;
    for (int p = 0; p < 12; p++)
        for (int q = 0; q < 12; q++) {
            int mp = 3 * ((p / 3) ^ 1) + p % 3, mq = 3 * ((q / 3) ^ 1) + q % 3;
            if ((b->block[p] == b->block[q]) != (b->block[mp] == b->block[mq])) return 0;
        }
    return 1;
}

static void bf_walk(bf *b, int *used) {
    int first = -1;
    for (int p = 0; p < 12 && first < 0; p++) if (!used[p]) first = p;
    if (first < 0) {
        int d = bf_dof(b), f = bf_fixed(b);
        b->n++, b->n_dof[d]++;
        b->fix += f, b->fix_dof[d] += f;
        return;
    }
    int cand[12], nc = 0; /* ports that may share first's line: free, same medium, another strut */
    for (int q = first + 1; q < 12; q++)
        if (!used[q] && bf_gas(b->types, q) == bf_gas(b->types, first) && q / 3 != first / 3) cand[nc++] = q;
    for (int mask = 0; mask < (1 << nc); mask++) {
        int corner_used = 1 << (first / 3), ok = 1;
        for (int i = 0; i < nc && ok; i++)
            if (mask >> i & 1) { ok = !(corner_used >> (cand[i] / 3) & 1); corner_used |= 1 << (cand[i] / 3); }
        if (!ok) continue;
        used[first] = 1, b->block[first] = first;
        for (int i = 0; i < nc; i++) if (mask >> i & 1) used[cand[i]] = 1, b->block[cand[i]] = first;
        bf_walk(b, used);
        used[first] = 0;
        for (int i = 0; i < nc; i++) if (mask >> i & 1) used[cand[i]] = 0;
    }
}

static void bf_count(const char *types, bf *b) {
    memset(b, 0, sizeof *b);
    memcpy(b->types, types, 5);
    int used[12] = { 0 };
    bf_walk(b, used);
}

static void tc_types(int tc, char t[5]) {
    for (int c = 0; c < 4; c++) t[c] = (tc >> (3 - c)) & 1 ? 'B' : 'A';
    t[4] = 0;
}

/* ---------------------------------------------------------------- enumeration */

void test_synth_counts_brute_force(void) {
    sy_space *sp = sy_space_new();
    CHECK(sp != NULL);
    if (!sp) return;
    long N = 0, fix = 0, n_dof[9] = { 0 }, fix_dof[9] = { 0 }, n_tc[16] = { 0 }, fix_tc[16] = { 0 };
    for (int tc = 0; tc < 16; tc++) {
        char t[5];
        tc_types(tc, t);
        bf b;
        bf_count(t, &b);
        n_tc[tc] = b.n, fix_tc[tc] = b.fix;
        N += b.n, fix += b.fix;
        for (int d = 0; d <= 8; d++) n_dof[d] += b.n_dof[d], fix_dof[d] += b.fix_dof[d];
        CHECK_MSG(sy_count_types(tc) == b.n, "%s: enumerator %ld, brute force %ld", t, sy_count_types(tc), b.n);
    }
    CHECK(fix % 2 == N % 2);
    CHECK_MSG(sy_space_size(sp) == N && sy_count_all() == N, "space %ld, brute force %ld", sy_space_size(sp), N);
    /* the enumerator's mirror representatives, per DOF and per type string */
    long canon = 0, c_dof[9] = { 0 }, c_tc[16] = { 0 }, n_all_dof[9] = { 0 };
    for (long i = 0; i < sy_space_size(sp); i++) {
        sy_wiring w;
        int g[8];
        CHECK(sy_space_wiring(sp, i, &w) == 0);
        int d = sy_groups(&w, g), tc = 0;
        for (int c = 0; c < 4; c++) tc |= (w.types[c] == 'B') << (3 - c);
        n_all_dof[d]++;
        if (!sy_is_canonical(&w)) continue;
        canon++, c_dof[d]++, c_tc[tc]++;
    }
    printf("  %ld wirings (brute force %ld), %ld mirror-fixed, %ld mirror classes (Burnside %ld)\n", sy_space_size(sp), N, fix, canon,
           (N + fix) / 2);
    CHECK(canon == (N + fix) / 2);
    for (int d = 0; d <= 8; d++) {
        CHECK_MSG(n_all_dof[d] == n_dof[d], "DOF %d: enumerator %ld, brute force %ld", d, n_all_dof[d], n_dof[d]);
        CHECK_MSG(c_dof[d] == (n_dof[d] + fix_dof[d]) / 2, "DOF %d classes: enumerator %ld, Burnside %ld", d, c_dof[d],
                  (n_dof[d] + fix_dof[d]) / 2);
    }
    CHECK(n_dof[0] == 0 && n_dof[8] > 0); /* the paper: at most eight DOF (U2, no pipes) */
    for (int tc = 0; tc < 16; tc++) { /* a pair of mirrored type strings: the smaller one holds the class */
        char t[5], m[5];
        tc_types(tc, t);
        snprintf(m, sizeof m, "%c%c%c%c", t[1], t[0], t[3], t[2]);
        int mtc = 0;
        for (int c = 0; c < 4; c++) mtc |= (m[c] == 'B') << (3 - c);
        long want = mtc == tc ? (n_tc[tc] + fix_tc[tc]) / 2 : strcmp(t, m) < 0 ? n_tc[tc] : 0;
        CHECK_MSG(c_tc[tc] == want, "%s: %ld classes, brute force %ld", t, c_tc[tc], want);
    }
    sy_space_free(sp);
}

/* The paper's configurations (MODEL.md section 7, paper section 3.1): each found exactly once
 * among the mirror classes, with the paper's DOF. */
void test_synth_paper_configurations(void) {
    static const struct { const char *name; int dof; } paper[] = {
        { "U1", 4 }, { "U2", 8 }, { "U3", 6 }, { "U4", 6 }, { "C1", 4 }, { "C2", 4 }, { "C3", 4 }, { "C4", 4 },
        { "C5", 4 }, { "C6", 4 }, { "C7", 4 }, { "C8", 4 }, { "C9", 6 }, { "C10", 6 }, { "C11", 4 }, { "C12", 4 },
        { "C13", 6 }, { "C14", 6 }, { "C15", 4 }, { "C16", 4 }, { "C17", 4 }, { "C18", 4 } };
    enum { NP = sizeof paper / sizeof *paper };
    char want[NP][160];
    int found[NP] = { 0 };
    for (int i = 0; i < NP; i++) {
        char path[256];
        snprintf(path, sizeof path, "models/designs/%s.ini", paper[i].name);
        def_suspension d;
        sy_wiring w, m;
        want[i][0] = 0;
        CHECK_MSG(ih_suspension_load_design_src(path, NULL, &d) == IH_OK, "%s: %s", path, ih_last_error());
        CHECK_MSG(sy_from_suspension(&d, &w) == 0, "%s", paper[i].name);
        int g[8];
        CHECK_MSG(sy_groups(&w, g) == paper[i].dof, "%s: DOF %d, the paper's %d", paper[i].name, sy_groups(&w, g), paper[i].dof);
        sy_row r;
        sy_classify(&w, &d, &r);
        CHECK_MSG(r.dof == paper[i].dof && r.lesis_order == 8 - paper[i].dof, "%s", paper[i].name);
        sy_mirror(&w, &m);
        sy_string(sy_is_canonical(&w) ? &w : &m, want[i], sizeof want[i]);
        /* the sized suspension file has the same wiring as its design input */
        snprintf(path, sizeof path, "models/suspensions/%s.ini", paper[i].name);
        def_suspension s;
        sy_wiring ws;
        char a[160], b[160];
        CHECK(ih_suspension_load_src(path, NULL, NULL, 0, &s) == IH_OK && sy_from_suspension(&s, &ws) == 0);
        sy_string(&w, a, sizeof a), sy_string(&ws, b, sizeof b);
        CHECK_MSG(!strcmp(a, b), "%s: design %s, suspension %s", paper[i].name, a, b);
    }
    sy_space *sp = sy_space_new();
    CHECK(sp != NULL);
    for (long k = 0; sp && k < sy_space_size(sp); k++) {
        sy_wiring w;
        sy_space_wiring(sp, k, &w);
        if (!sy_is_canonical(&w)) continue;
        char s[160];
        sy_string(&w, s, sizeof s);
        for (int i = 0; i < NP; i++) found[i] += !strcmp(s, want[i]);
    }
    for (int i = 0; i < NP; i++) CHECK_MSG(found[i] == 1, "%s (%s) found %d times", paper[i].name, want[i], found[i]);
    /* C3 (BAAB) and C4 (ABBA) are each other's mirror image, so one configuration; every other pair differs */
    for (int i = 0; i < NP; i++)
        for (int j = i + 1; j < NP; j++) {
            int c34 = !strcmp(paper[i].name, "C3") && !strcmp(paper[j].name, "C4");
            CHECK_MSG((strcmp(want[i], want[j]) == 0) == c34, "%s and %s: %s, %s", paper[i].name, paper[j].name, want[i], want[j]);
        }
    sy_space_free(sp);
}

/* Fig. 2 of the paper: eight pipes (roll and pitch planes, struts B), two independent pressures,
 * infeasible; the eight pipes form two lines of four ports (six pipes suffice). */
void test_synth_fig2_infeasible(void) {
    def_suspension s;
    sy_wiring w;
    CHECK_MSG(ih_suspension_load_src("tests/fixtures/fig2_eight_pipes.ini", NULL, NULL, 0, &s) == IH_OK, "%s", ih_last_error());
    CHECK(s.npipe == 8);
    CHECK(sy_from_suspension(&s, &w) == 0);
    sy_row r;
    def_suspension d;
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &d) == IH_OK);
    sy_classify(&w, &d, &r);
    printf("  %s: DOF %d, %s\n", r.wiring, r.dof, r.reason);
    CHECK(r.dof == 2 && r.lesis_order == 6 && !r.feasible);
    CHECK(strstr(r.reason, "DOF 2") != NULL);
    CHECK(w.nline == 2 && sy_pipes(&w) == 6);
}

/* The default design and vehicle as an evaluation context (load cases on or off). */
static void default_ctx(sy_ctx *ctx, int load_cases) {
    memset(ctx, 0, sizeof *ctx);
    ctx->load_cases = load_cases;
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &ctx->design) == IH_OK);
    CHECK(ih_vehicle_load_src("models/vehicles/truck_2axle.ini", NULL, NULL, 0, &ctx->vehicle) == IH_OK);
}

/* ---------------------------------------------------------------- strings, mirror */

void test_synth_strings(void) {
    static const char *const same[][2] = {
        { "BBBB:rr3-fl1,fl3-rr1,fr1-rl3,rl1-fr3", "BBBB:fl1-rr3,fl3-rr1,fr1-rl3,fr3-rl1" },
        { "bbbb:", "BBBB:" },
        { "ABBA: fl3-fr4 , rl3-FR1-rr1", "ABBA:fl3-fr4,fr1-rl3-rr1" } };
    for (size_t i = 0; i < sizeof same / sizeof *same; i++) {
        sy_wiring w;
        char s[160];
        CHECK_MSG(sy_parse(same[i][0], &w) == 0, "'%s': %s", same[i][0], ih_last_error());
        sy_string(&w, s, sizeof s);
        CHECK_MSG(!strcmp(s, same[i][1]), "'%s' -> '%s', expected '%s'", same[i][0], s, same[i][1]);
    }
    static const char *const bad[] = { "", "BBB:", "BBBX:", "BBBB", "BBBB:fl1-fl3", "BBBB:fl1-fr4", "BBBB:fl1-rr3,fl1-fr3",
                                       "BBBB:fl2-rr3", "BBBB:xx1-rr3", "BBBB:fl1", "BBBB:fl1-", "BBBB:fl1-rr3-", "AAAA:fl1-rr3",
                                       "BBBB:fl1-fr3,,rl1-rr3", "BBBB:fl1-fr3-rl3-rr3-fl3" };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        sy_wiring w;
        int rc = sy_parse(bad[i], &w);
        CHECK_MSG(rc != 0, "'%s' accepted", bad[i]);
        if (rc != 0) CHECK_MSG(strlen(ih_last_error()) > 10, "'%s': no message", bad[i]);
    }
    char big[4096];
    memset(big, 'B', sizeof big - 1);
    big[sizeof big - 1] = 0;
    sy_wiring w;
    CHECK(sy_parse(big, &w) != 0);
}

/* sy_is_canonical (tokens, no printing) against its definition, the two strings compared, on every
 * wiring of the space; the mirror classes count 125 714 as the brute force does. */
void test_synth_canonical_by_strings(void) {
    sy_space *sp = sy_space_new();
    CHECK(sp != NULL);
    if (!sp) return;
    long bad = 0, classes = 0;
    for (long i = 0; i < sy_space_size(sp); i++) {
        sy_wiring w, m;
        char a[256], b[256];
        sy_space_wiring(sp, i, &w);
        sy_mirror(&w, &m);
        sy_string(&w, a, sizeof a);
        sy_string(&m, b, sizeof b);
        int want = strcmp(a, b) <= 0, got = sy_is_canonical(&w);
        bad += want != got;
        classes += got;
    }
    CHECK_MSG(bad == 0, "%ld of %ld wirings differ", bad, sy_space_size(sp));
    CHECK(classes == 125714);
    sy_space_free(sp);
}

/* Mirrored deflections: fl <-> fr, rl <-> rr. */
static void mirror4(const double *a, double *b) { b[0] = a[1], b[1] = a[0], b[2] = a[3], b[3] = a[2]; }

/* A deterministic sample of the feasible classes (every 23rd representative classified feasible). */
static int sample(sy_space *sp, const def_suspension *d, sy_wiring *out, int max) {
    int n = 0;
    for (long k = 0, seen = 0; k < sy_space_size(sp) && n < max; k++) {
        sy_wiring w;
        sy_row r;
        sy_space_wiring(sp, k, &w);
        if (!sy_is_canonical(&w)) continue;
        sy_classify(&w, d, &r);
        if (r.feasible && seen++ % 23 == 0) out[n++] = w;
    }
    return n;
}

/* The mirror image has the mirrored suspension: equal bounce, roll, pitch and warp properties,
 * corner forces mirrored under mirrored deflections (a roll of one sign on one is the other sign
 * on the other), and each fixed-body stiffness matrix is symmetric (Maxwell-Betti: a
 * conservative gas spring network). */
void test_synth_mirror(void) {
    sy_ctx ctx;
    default_ctx(&ctx, 0);
    sy_space *sp = sy_space_new();
    static sy_wiring ws[400];
    int n = sp ? sample(sp, &ctx.design, ws, 400) : 0, tested = 0;
    double worst_f = 0, worst_k = 0, worst_sym = 0;
    for (int i = 0; i < n; i++) {
        sy_wiring m;
        sy_row r, rm;
        def_suspension s, sm;
        sy_mirror(&ws[i], &m);
        if (sy_evaluate(&ctx, &ws[i], &r, &s) != 0 || sy_evaluate(&ctx, &m, &rm, &sm) != 0) { CHECK(0); continue; }
        if (!(r.k_roll[0] > 0)) continue; /* not sized */
        tested++;
        CHECK_MSG(r.feasible == rm.feasible && r.dof == rm.dof, "%s", r.wiring);
        const double a[] = { r.k_bounce_front[0], r.k_bounce_rear[0], r.k_roll[0], r.k_pitch[0], r.k_warp[0], r.rsdr[0], r.k_roll[1],
                             r.k_roll[2], r.k_warp[1], r.k_warp[2], r.c_bounce_front, r.c_roll_rear, r.vpi, r.k_pitch[1], r.k_pitch[2],
                             r.rsdr[1], r.rsdr[2], r.p_load_min_Pa, r.p_load_max_Pa };
        /* the roll and warp displacements change sign in the mirror: its -0.04 m is the original's +0.04 m */
        const double b[] = { rm.k_bounce_front[0], rm.k_bounce_rear[0], rm.k_roll[0], rm.k_pitch[0], rm.k_warp[0], rm.rsdr[0],
                             rm.k_roll[2], rm.k_roll[1], rm.k_warp[2], rm.k_warp[1], rm.c_bounce_front, rm.c_roll_rear, rm.vpi,
                             rm.k_pitch[1], rm.k_pitch[2], rm.rsdr[2], rm.rsdr[1], rm.p_load_min_Pa, rm.p_load_max_Pa };
        for (size_t k = 0; k < sizeof a / sizeof *a; k++) {
            double e = fabs(a[k] - b[k]) / fmax(fabs(b[k]), 1e-30);
            if (e > 1e-6) printf("    %s: property %zu: %.9g, mirror %.9g\n", r.wiring, k, a[k], b[k]);
            worst_k = fmax(worst_k, e);
        }
        pm_model pw, pmm;
        if (pm_model_init(&pw, &s, NULL) != 0 || pm_model_init(&pmm, &sm, NULL) != 0) { CHECK(0); continue; }
        const double defl[IH_MAX_STATION] = { 0.031, -0.012, 0.018, -0.027 }; /* roll, pitch and warp at once */
        double dm[IH_MAX_STATION], F[IH_MAX_STATION], Fm[IH_MAX_STATION], Fmm[IH_MAX_STATION];
        mirror4(defl, dm);
        CHECK(pm_forces(&pw, defl, F) == 0 && pm_forces(&pmm, dm, Fm) == 0);
        mirror4(Fm, Fmm);
        for (int c = 0; c < 4; c++) worst_f = fmax(worst_f, fabs(F[c] - Fmm[c]) / fabs(F[c]));
        double K[IH_MAX_STATION][IH_MAX_STATION], zero[IH_MAX_STATION] = { 0 };
        CHECK(pm_stiffness_matrix(&pw, zero, K) == 0);
        double kmax = 0;
        for (int p = 0; p < 4; p++) for (int q = 0; q < 4; q++) kmax = fmax(kmax, fabs(K[p][q]));
        for (int p = 0; p < 4; p++) for (int q = 0; q < 4; q++) worst_sym = fmax(worst_sym, fabs(K[p][q] - K[q][p]) / kmax);
    }
    printf("  %d feasible classes and their mirrors: properties within %.2g, corner forces %.2g, |K - K^T| / max|K| %.2g\n",
           tested, worst_k, worst_f, worst_sym);
    CHECK(tested >= 100);
    CHECK(worst_k <= 1e-6); /* central differences of forces: a mirror fault is O(1) */
    CHECK(worst_f <= 1e-8);
    CHECK(worst_sym <= 1e-6);
    sy_space_free(sp);
}

/* A configuration read back from its canonical string gives identical properties (every field of
 * the row, load cases included); the mirror's string names the same class. */
void test_synth_roundtrip(void) {
    sy_ctx ctx;
    default_ctx(&ctx, 1);
    sy_space *sp = sy_space_new();
    static sy_wiring ws[60];
    int n = sp ? sample(sp, &ctx.design, ws, 60) : 0, same = 0, feasible = 0;
    for (int i = 0; i < n; i++) {
        sy_wiring w2, m, m2;
        sy_row a, b;
        char s[160], sm[160];
        sy_string(&ws[i], s, sizeof s);
        CHECK(sy_parse(s, &w2) == 0);
        CHECK(sy_evaluate(&ctx, &ws[i], &a, NULL) == 0 && sy_evaluate(&ctx, &w2, &b, NULL) == 0);
        same += memcmp(&a, &b, sizeof a) == 0;
        feasible += a.feasible;
        sy_mirror(&ws[i], &m);
        sy_string(&m, sm, sizeof sm);
        CHECK(sy_parse(sm, &m2) == 0 && !sy_is_canonical(&m2) == (strcmp(sm, s) != 0));
    }
    printf("  %d classes read back, %d identical rows (%d feasible with the load cases)\n", n, same, feasible);
    CHECK(n == 60 && same == n && feasible > 0 && feasible < n);
    sy_space_free(sp);
}

/* ---------------------------------------------------------------- the command */

static int same_file(const char *a, const char *b) {
    unsigned long long ha = th_file_hash(a), hb = th_file_hash(b);
    return ha != 0 && ha == hb;
}

void test_synth_command(void) {
    char err[4096], cmd[2048], a[1100], b[1100];
    const char *plan = "--types BBBB"; /* U1, C1, C5, C15, C17 among them */
    const char *d1 = th_tmp("synth_j2"), *d2 = th_tmp("synth_j1"), *d3 = th_tmp("synth_shards");
    char p1[400], p2[400], p3[400];
    snprintf(p1, sizeof p1, "%s", d1), snprintf(p2, sizeof p2, "%s", d2), snprintf(p3, sizeof p3, "%s", d3);
    snprintf(cmd, sizeof cmd, "rm -rf '%s' '%s' '%s'", p1, p2, p3);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth %s -j 2 -o '%s'", plan, p1);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "synth %s -j 1 -o '%s'", plan, p2);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    for (int k = 1; k <= 3; k++) {
        snprintf(cmd, sizeof cmd, "synth %s --shard %d/3 -o '%s'", plan, k, p3);
        CHECK(th_run(cmd, err, sizeof err) == 0);
    }
    snprintf(cmd, sizeof cmd, "synth %s --merge -o '%s'", plan, p3);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    static const char *const outs[] = { "catalogue.csv", "pareto.csv", "summary.md", "top/top01.ini", "top/top10.ini" };
    for (size_t i = 0; i < sizeof outs / sizeof *outs; i++) {
        snprintf(a, sizeof a, "%s/%s", p1, outs[i]);
        snprintf(b, sizeof b, "%s/%s", p2, outs[i]);
        CHECK_MSG(same_file(a, b), "-j 2 and -j 1 differ in %s", outs[i]);
        snprintf(b, sizeof b, "%s/%s", p3, outs[i]);
        CHECK_MSG(same_file(a, b), "one run and three merged shards differ in %s", outs[i]);
    }
    /* the catalogue: every class of the plan once, the paper's names, a canonical string per row */
    snprintf(a, sizeof a, "%s/catalogue.csv", p1);
    FILE *f = fopen(a, "r");
    CHECK(f != NULL);
    long rows = 0, c1 = 0, u1 = 0, c15 = 0, c5 = 0, bad = 0;
    char line[4096];
    while (f && fgets(line, sizeof line, f)) {
        if (rows++ == 0) { CHECK(strstr(line, "k_roll_Nm_per_rad") && strstr(line, "paper_name") && strstr(line, "esis_class")); continue; }
        size_t l = strlen(line);
        while (l && (line[l - 1] == '\n')) line[--l] = 0;
        const char *last = strrchr(line, ',');
        c1 += last && !strcmp(last, ",C1");
        u1 += last && !strcmp(last, ",U1");
        c15 += last && !strcmp(last, ",C15");
        c5 += last && !strcmp(last, ",C5");
        char *q1 = strchr(line, '"'), *q2 = q1 ? strchr(q1 + 1, '"') : NULL;
        sy_wiring w;
        char s[160];
        if (!q1 || !q2) { bad++; continue; }
        *q2 = 0;
        if (sy_parse(q1 + 1, &w) != 0 || (sy_string(&w, s, sizeof s), strcmp(s, q1 + 1)) || !sy_is_canonical(&w) || strncmp(q1 + 1, "BBBB:", 5)) bad++;
    }
    if (f) fclose(f);
    sy_space *sp = sy_space_new();
    long want = 0;
    for (long k = 0; sp && k < sy_space_size(sp); k++) {
        sy_wiring w;
        sy_space_wiring(sp, k, &w);
        want += sy_is_canonical(&w) && !strcmp(w.types, "BBBB");
    }
    sy_space_free(sp);
    printf("  catalogue: %ld rows (plan %ld), C1 %ld, U1 %ld, C15 %ld, C5 %ld, bad %ld\n", rows - 1, want, c1, u1, c15, c5, bad);
    CHECK(rows - 1 == want && c1 == 1 && u1 == 1 && c15 == 1 && c5 == 1 && bad == 0);
    /* the top file is a working suspension: analyze reads it and agrees with the catalogue */
    snprintf(cmd, sizeof cmd, "analyze '%s/top/top01.ini' --json -o '%s/top01.json'", p1, p1);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(a, sizeof a, "%s/top01.json", p1);
    snprintf(b, sizeof b, "%s/top/top01.ini", p1);
    f = fopen(b, "r");
    char wiring[200] = "";
    if (f) { CHECK(fgets(line, sizeof line, f) && fgets(line, sizeof line, f)); sscanf(line, "; wiring %199s", wiring); fclose(f); }
    sy_wiring tw;
    sy_row tr;
    sy_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &ctx.design) == IH_OK);
    CHECK(sy_parse(wiring, &tw) == 0 && sy_evaluate(&ctx, &tw, &tr, NULL) == 0);
    printf("  top01 %s: analyze warp %.6g, vpi %.6g; synth %.6g, %.6g N m/rad\n", wiring, th_json_number(a, "k_warp_Nm_per_rad"),
           th_json_number(a, "vpi_quantitative"), tr.k_warp[0], tr.vpi);
    CHECK_REL(th_json_number(a, "k_warp_Nm_per_rad"), tr.k_warp[0], 1e-6);
    CHECK_REL(th_json_number(a, "k_pitch_Nm_per_rad"), tr.k_pitch[0], 1e-6);
    CHECK_REL(th_json_number(a, "vpi_quantitative"), tr.vpi, 1e-6);
    /* --evaluate: the top 3 and the paper's 26 through batch on the bump; the synth-sized C1 wiring
     * rides as the shipped C1 (sized by ihsim size) */
    snprintf(cmd, sizeof cmd, "synth --evaluate scenarios/bump.ini --top 3 -j 2 -o '%s'", p1);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(a, sizeof a, "%s/evaluate/ranking.csv", p1);
    f = fopen(a, "r");
    int nrank = 0;
    double wk_c1 = NAN, wk_top_c1 = NAN;
    char top_c1[64] = "";
    while (f && fgets(line, sizeof line, f)) {
        char name[64], w2[200];
        double sc, wk;
        nrank++;
        if (sscanf(line, "%63[^,],\"%199[^\"]\",%lf,%*d,az_wk_rms_mps2,%lf", name, w2, &sc, &wk) == 4 &&
            !strcmp(w2, "BBBB:fl1-rr3,fl3-rr1,fr1-rl3,fr3-rl1"))
            snprintf(top_c1, sizeof top_c1, "%s", name);
        if (sscanf(line, "C1,\"\",%lf,%*d,az_wk_rms_mps2,%lf", &sc, &wk) == 2) wk_c1 = wk;
    }
    if (f) fclose(f);
    snprintf(a, sizeof a, "%s/evaluate/bump/C1/summary.json", p1);
    snprintf(b, sizeof b, "%s/evaluate/bump/%s/summary.json", p1, top_c1);
    wk_c1 = th_json_number(a, "az_wk_rms_mps2"), wk_top_c1 = th_json_number(b, "az_wk_rms_mps2");
    printf("  evaluate: %d ranking rows, bump Wk RMS: shipped C1 %.6g, synth's C1 wiring (%s) %.9g m/s^2\n", nrank - 1, wk_c1, top_c1, wk_top_c1);
    CHECK(nrank - 1 == 3 + 26);
    CHECK(top_c1[0] != 0 && isfinite(wk_c1));
    CHECK_REL(wk_top_c1, wk_c1, 1e-6);
    /* tools/plot_synth draws the catalogue, and refuses what is not one */
    snprintf(cmd, sizeof cmd, "tools/plot_synth -o '%s/rw.png' '%s/catalogue.csv' >/dev/null 2>&1 && test -s '%s/rw.png' && "
             "test ! -e '%s/rw.png.tmp'", p1, p1, p1, p1);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "tools/plot_synth -o '%s/x.png' models/designs/C1.ini 2>/dev/null; test $? -eq 2 && test ! -e '%s/x.png'", p1, p1);
    CHECK(system(cmd) == 0);
    CHECK(system("tools/plot_synth -h >/dev/null && { tools/plot_synth 2>/dev/null; test $? -eq 2; }") == 0);
    /* only the chunks holding BBBB wirings were evaluated and written */
    {
        sy_space *spb = sy_space_new();
        long lo = 0, hi = 0;
        CHECK(spb && sy_space_types_range(spb, "BBBB", &lo, &hi) == 0 && hi > lo);
        snprintf(cmd, sizeof cmd, "test \"$(ls '%s'/parts/*/ | grep -c '^chunk_.*csv$')\" = %ld", p1, (hi - 1) / 512 - lo / 512 + 1);
        CHECK_MSG(system(cmd) == 0, "%s", cmd);
        sy_space_free(spb);
    }
    /* a rerun resumes: a lost chunk is recomputed, the outputs come out the same (chunks outside the
     * plan's types are never written: the first one written is removed) */
    snprintf(cmd, sizeof cmd, "cp '%s/catalogue.csv' '%s/catalogue.before' && rm \"$(ls -d '%s'/parts/*/chunk_*.csv | head -n 1)\"", p1, p1, p1);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth %s -j 2 -o '%s'", plan, p1);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    CHECK_MSG(strstr(err, "1 chunks of 512 wirings to evaluate") != NULL, "%s", err);
    snprintf(a, sizeof a, "%s/catalogue.csv", p1);
    snprintf(b, sizeof b, "%s/catalogue.before", p1);
    CHECK(same_file(a, b));
    /* a merge with a shard missing refuses and names the missing chunk */
    snprintf(cmd, sizeof cmd, "synth --types BBBB --shard 1/2 -o '%s/half'", p1);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "synth --types BBBB --merge -o '%s/half'", p1);
    CHECK(th_run(cmd, err, sizeof err) == 2 && strstr(err, "missing"));
}

void test_synth_show_and_errors(void) {
    char err[4096], cmd[2048];
    const char *out = th_tmp("synth_show.ini");
    char o[512];
    snprintf(o, sizeof o, "%s", out);
    snprintf(cmd, sizeof cmd, "synth --show 'BBBB:fr3-rl1,fl1-rr3,fl3-rr1,fr1-rl3' -o '%s' > '%s.csv'", o, o);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    def_suspension s, c1;
    CHECK(ih_suspension_load_src(o, NULL, NULL, 0, &s) == IH_OK && ih_suspension_load_src("models/suspensions/C1.ini", NULL, NULL, 0, &c1) == IH_OK);
    /* sized by the same rules as ihsim size: the shipped C1 */
    for (int c = 0; c < 4; c++) {
        CHECK_REL(s.strut[c].A1_m2, c1.strut[c].A1_m2, 1e-6);
        CHECK_REL(s.strut[c].V40_m3, c1.strut[c].V40_m3, 1e-6);
    }
    static const char *const bad[][2] = {
        { "synth --types BBBC", "four letters" }, { "synth --shard 5/4", "K/N" }, { "synth --show 'BBBB:fl1-fl3'", "fl" },
        { "synth --max-pipes -1", "max-pipes" }, { "synth --weights 1,2", "four numbers" }, { "synth --design /nonexistent.ini", "nonexistent" } };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        int rc = th_run(bad[i][0], err, sizeof err);
        CHECK_MSG(rc == 2 && strstr(err, bad[i][1]), "'%s': exit %d, %s", bad[i][0], rc, err);
    }
    CHECK(th_run("synth --types BBBB --max-pipes 0 -o /proc/ihsim_synth", err, sizeof err) == 3);
}

static void check_chunks_whole(const char *d);

/* Ctrl-C keeps the finished chunks and leaves no temporaries; exit 130. */
void test_synth_interrupt(void) {
    char cmd[2048], d[512];
    snprintf(d, sizeof d, "%s", th_tmp("synth_int"));
    const char *bin = getenv("IHSIM_BIN") ? getenv("IHSIM_BIN") : "build/ihsim";
    snprintf(cmd, sizeof cmd, "rm -rf '%s'; %s synth -j 1 -o '%s' 2>/dev/null & pid=$!; sleep 2; kill -INT $pid; wait $pid; echo $? > '%s.rc'", d,
             bin, d, d);
    CHECK(system(cmd) == 0);
    char p[600];
    snprintf(p, sizeof p, "%s.rc", d);
    FILE *f = fopen(p, "r");
    int rc = -1;
    if (f) { CHECK(fscanf(f, "%d", &rc) == 1); fclose(f); }
    CHECK_MSG(rc == 130, "exit %d", rc);
    snprintf(cmd, sizeof cmd, "test $(ls '%s'/parts/*/chunk_*.csv | wc -l) -ge 1 && test -z \"$(find '%s' -name '*.tmp*')\" && "
             "test ! -e '%s/catalogue.csv'", d, d, d);
    CHECK(system(cmd) == 0);
    check_chunks_whole(d);
}

/* ---------------------------------------------------------------- load cases, front, score */

/* U1 has four independent struts, so its recharged pressures have closed forms: unladen, each
 * strut carries 60 % of its load at the same area (3.0 MPa from 5.0); with the payload (40 % of the
 * sprung mass) 0.15 m left, the warp-free corner loads put W y / (4 ts) more on each left strut,
 * y = 0.4 x 0.15 m: p = p0 (1 + y L / (2 ts lr)) at the front (MODEL.md section 8 geometry). */
void test_synth_load_cases_closed_form(void) {
    sy_ctx ctx;
    default_ctx(&ctx, 1);
    const def_design *d = &ctx.design.design;
    sy_wiring w;
    sy_row r;
    CHECK(sy_parse("BBBB:", &w) == 0 && sy_evaluate(&ctx, &w, &r, NULL) == 0);
    double y = SY_PAYLOAD_SHARE * 0.15, L = d->lf_m + d->lr_m;
    double p_left = d->p0_Pa * (1 + y * L / (2 * d->ts_m[0] * d->lr_m));
    printf("  U1: recharged %.6g .. %.6g Pa (closed form %.6g .. %.6g), level %.2g deg\n", r.p_load_min_Pa, r.p_load_max_Pa,
           (1 - SY_PAYLOAD_SHARE) * d->p0_Pa, p_left, r.level_deg_max);
    CHECK(r.feasible);
    CHECK_REL(r.p_load_min_Pa, (1 - SY_PAYLOAD_SHARE) * d->p0_Pa, 1e-6);
    CHECK_REL(r.p_load_max_Pa, p_left, 1e-6);
    CHECK(r.level_deg_max < 1e-6);
    /* the sized suspension's bounce is the design's 1.5 Hz on both axles */
    CHECK_NEAR(r.f_bounce_front_Hz, d->f_bounce_Hz, 1e-6);
    CHECK_NEAR(r.f_bounce_rear_Hz, d->f_bounce_Hz, 1e-6);
    /* C13 (gas X of A struts): its least-change recharge leaves the working range; the range-bound
     * one carries every case */
    CHECK(sy_parse("AAAA:fl4-rr4,fr4-rl4", &w) == 0 && sy_evaluate(&ctx, &w, &r, NULL) == 0);
    printf("  C13: feasible %d, %.4g .. %.4g MPa\n", r.feasible, r.p_load_min_Pa / 1e6, r.p_load_max_Pa / 1e6);
    CHECK(r.feasible && r.p_load_min_Pa >= SY_P_MIN_PA && r.p_load_max_Pa <= SY_P_MAX_PA);
    /* a wiring and its mirror image get the same load-case verdict and pressures (left and right) */
    sy_space *sp = sy_space_new();
    static sy_wiring ws[40];
    int n = sp ? sample(sp, &ctx.design, ws, 40) : 0, same = 0, feas = 0;
    for (int i = 0; i < n; i++) {
        sy_wiring m;
        sy_row a, b;
        sy_mirror(&ws[i], &m);
        if (sy_evaluate(&ctx, &ws[i], &a, NULL) != 0 || sy_evaluate(&ctx, &m, &b, NULL) != 0) { CHECK(0); continue; }
        int eq = a.feasible == b.feasible && (!a.feasible || (fabs(a.p_load_max_Pa / b.p_load_max_Pa - 1) < 1e-6 &&
                                                              fabs(a.p_load_min_Pa / b.p_load_min_Pa - 1) < 1e-6));
        same += eq;
        feas += a.feasible;
        CHECK_MSG(eq, "%s: feasible %d (%s) / mirror %d (%s)", a.wiring, a.feasible, a.reason, b.feasible, b.reason);
    }
    printf("  %d classes with their mirrors through the load cases: %d agree (%d feasible)\n", n, same, feas);
    CHECK(n == 40 && feas > 5 && feas < n);
    sy_space_free(sp);
}

/* The pipes that lay the paper's wirings out have the lengths of the shipped design inputs. */
void test_synth_pipe_layout(void) {
    static const char *const names[] = { "C1", "C5", "C17", "C9", "C2" };
    for (size_t i = 0; i < sizeof names / sizeof *names; i++) {
        char path[128];
        snprintf(path, sizeof path, "models/designs/%s.ini", names[i]);
        def_suspension d, out;
        sy_wiring w;
        CHECK(ih_suspension_load_design_src(path, NULL, &d) == IH_OK && sy_from_suspension(&d, &w) == 0 && sy_design(&w, &d, &out) == 0);
        double len_d = 0, len_s = 0;
        for (int k = 0; k < d.npipe; k++) len_d += d.pipe[k].length_m;
        for (int k = 0; k < out.npipe; k++) len_s += out.pipe[k].length_m;
        CHECK_MSG(d.npipe == out.npipe && fabs(len_d - len_s) < 1e-9, "%s: %d pipes %.2f m, synth %d pipes %.2f m", names[i], d.npipe,
                  len_d, out.npipe, len_s);
    }
    /* a four-port line is laid on the shortest tree (three sides of the rectangle: 2.5 + 5.5 + 2.5 m) */
    sy_wiring w;
    def_suspension d, out;
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &d) == IH_OK);
    CHECK(sy_parse("BBBB:fl1-fr3-rl3-rr3", &w) == 0 && sy_design(&w, &d, &out) == 0);
    double len = 0;
    for (int k = 0; k < out.npipe; k++) len += out.pipe[k].length_m;
    CHECK(out.npipe == 3);
    CHECK_NEAR(len, 10.5, 1e-9);
}

/* A CSV line's fields (quoted fields kept whole). */
static int split_csv(char *line, char **f, int max) {
    int n = 0;
    char *p = line;
    while (n < max) {
        if (*p == '"') { f[n++] = ++p; p = strchr(p, '"'); if (!p) break; *p++ = 0; }
        else f[n++] = p;
        p += strcspn(p, ",\n");
        if (*p != ',') { *p = 0; break; }
        *p++ = 0;
    }
    return n;
}

/* The catalogue's front, score, LESIS flags and order against a recomputation from its own
 * columns (an independent reading of the rules in docs/SYNTHESIS.md). */
void test_synth_front_and_score(void) {
    char cmd[2400], err[4096], d[500], path[700];
    snprintf(d, sizeof d, "%s", th_tmp("synth_front"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", d);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth --types bbbb --weights 0.2,0.4,0.3,0.1 -o '%s'", d);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/catalogue.csv", d);
    FILE *f = fopen(path, "r");
    if (!f) { CHECK(0); return; }
    enum { MAXR = 13000 };
    static double kr[MAXR], kp[MAXR], kw[MAXR], kbf[MAXR], kbr[MAXR], sc[MAXR], sb[MAXR][4];
    static int feas[MAXR], pipes[MAXR], par[MAXR], les[MAXR];
    static long idx[MAXR];
    static char esis[MAXR][80];
    static char line[8192];
    char *fl[64];
    int col[20], n = 0;
    static const char *const want[] = { "index", "pipes", "feasible", "k_bounce_front_N_per_m", "k_bounce_rear_N_per_m",
                                        "k_roll_Nm_per_rad", "k_pitch_Nm_per_rad", "k_warp_Nm_per_rad", "vpi_scale_bounce",
                                        "vpi_scale_roll", "vpi_scale_pitch", "vpi_scale_warp", "pareto", "score", "lesis", "esis" };
    if (fgets(line, sizeof line, f)) {
        int nf = split_csv(line, fl, 64);
        for (int k = 0; k < 16; k++) {
            col[k] = -1;
            for (int j = 0; j < nf; j++) if (!strcmp(fl[j], want[k])) col[k] = j;
            CHECK_MSG(col[k] >= 0, "no column %s", want[k]);
        }
    }
    while (n < MAXR && fgets(line, sizeof line, f)) {
        int nf = split_csv(line, fl, 64);
        if (nf < 40) { CHECK(0); break; }
        idx[n] = atol(fl[col[0]]), pipes[n] = atoi(fl[col[1]]), feas[n] = atoi(fl[col[2]]);
        kbf[n] = atof(fl[col[3]]), kbr[n] = atof(fl[col[4]]), kr[n] = atof(fl[col[5]]), kp[n] = atof(fl[col[6]]), kw[n] = atof(fl[col[7]]);
        for (int k = 0; k < 4; k++) sb[n][k] = fl[col[8 + k]][0] ? atof(fl[col[8 + k]]) : NAN;
        par[n] = atoi(fl[col[12]]), sc[n] = fl[col[13]][0] ? atof(fl[col[13]]) : INFINITY, les[n] = atoi(fl[col[14]]);
        snprintf(esis[n], sizeof esis[n], "%s", fl[col[15]]);
        n++;
    }
    fclose(f);
    def_suspension des;
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &des) == IH_OK);
    double w = 2 * M_PI * des.design.f_bounce_Hz, kt[2] = { 2 * des.design.m_corner_kg[0] * w * w, 2 * des.design.m_corner_kg[1] * w * w };
    static const double wt[4] = { 0.2, 0.4, 0.3, 0.1 }, target[4] = { 3, 5, 5, 1 };
    int bad_front = 0, bad_score = 0, bad_lesis = 0, bad_order = 0, nfront = 0;
    for (int i = 0; i < n; i++) {
        bad_order += i > 0 && idx[i] <= idx[i - 1];
        int on = feas[i] && fabs(kbf[i] / kt[0] - 1) <= 0.02 && fabs(kbr[i] / kt[1] - 1) <= 0.02;
        for (int j = 0; j < n && on; j++) {
            if (j == i || !feas[j] || !(fabs(kbf[j] / kt[0] - 1) <= 0.02 && fabs(kbr[j] / kt[1] - 1) <= 0.02)) continue;
            int ge = kr[j] >= kr[i] && kp[j] >= kp[i] && kw[j] <= kw[i] && pipes[j] <= pipes[i];
            int gt = kr[j] > kr[i] || kp[j] > kp[i] || kw[j] < kw[i] || pipes[j] < pipes[i];
            if (ge && gt) on = 0;
        }
        nfront += on;
        bad_front += on != par[i];
        double s = 0;
        for (int k = 0; k < 4; k++) s += wt[k] * fabs(sb[i][k] - target[k]);
        if (!feas[i]) bad_score += isfinite(sc[i]);
        else bad_score += !(fabs(s - sc[i]) <= 1e-5 * fmax(1, s));
        int minp = 99;
        for (int j = 0; j < n; j++) if (!strcmp(esis[j], esis[i]) && pipes[j] < minp) minp = pipes[j];
        bad_lesis += les[i] != (pipes[i] == minp);
    }
    printf("  BBBB: %d rows, front %d (recomputed), wrong: front %d, score %d, LESIS %d, order %d\n", n, nfront, bad_front, bad_score,
           bad_lesis, bad_order);
    CHECK(n == 12809 && nfront > 5 && bad_front == 0 && bad_score == 0 && bad_lesis == 0 && bad_order == 0);
    /* the +-0.04 m columns are ihsim props' roll stiffness at those displacements, for a wiring
     * that is not its own mirror (so -0.04 and +0.04 differ) */
    const char *wt_s = "BBBB:fl1-fr3-rr3,fl3-rr1,fr1-rl3";
    snprintf(cmd, sizeof cmd, "synth --show '%s' --no-load-cases -o '%s/tee.ini' > '%s/tee.csv'", wt_s, d, d);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "props '%s/tee.ini' --mode roll --defl -0.04:0.04:3 -o '%s/tee_roll.csv'", d, d);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    sy_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &ctx.design) == IH_OK);
    sy_wiring wc;
    sy_row rt;
    CHECK(sy_parse(wt_s, &wc) == 0 && sy_evaluate(&ctx, &wc, &rt, NULL) == 0);
    snprintf(path, sizeof path, "%s/tee_roll.csv", d);
    th_csv c;
    if (th_csv_read(path, &c) == 0) {
        int fc = th_csv_col(&c, "k_front_Nm_per_rad"), rc = th_csv_col(&c, "k_rear_Nm_per_rad");
        CHECK(fc >= 0 && rc >= 0 && c.nrow == 3);
        double k[3];
        for (int i = 0; i < 3 && c.nrow == 3; i++) k[i] = th_csv_at(&c, i, fc) + th_csv_at(&c, i, rc);
        printf("  %s roll stiffness at -0.04, 0, +0.04 m: props %.6g %.6g %.6g, synth %.6g %.6g %.6g\n", wt_s, k[0], k[1], k[2],
               rt.k_roll[1], rt.k_roll[0], rt.k_roll[2]);
        CHECK(fabs(k[0] / k[2] - 1) > 1e-3);
        CHECK_REL(rt.k_roll[1], k[0], 1e-6);
        CHECK_REL(rt.k_roll[0], k[1], 1e-6);
        CHECK_REL(rt.k_roll[2], k[2], 1e-6);
        th_csv_free(&c);
    }
}

/* Plans, top files and type strings: top/ holds only feasible rows and nothing of an earlier plan;
 * a type string and its mirror's name one plan; the plan id follows the filters and the design. */
void test_synth_plans(void) {
    char cmd[2400], err[4096], d[300];
    snprintf(d, sizeof d, "%s", th_tmp("synth_plans"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", d);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 1 -o '%s'", d);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    sy_space *sp = sy_space_new();
    def_suspension des;
    CHECK(ih_suspension_load_design_src("models/designs/C1.ini", NULL, &des) == IH_OK);
    long nplan = 0, nfeas_static = 0;
    for (long k = 0; sp && k < sy_space_size(sp); k++) {
        sy_wiring w;
        sy_row r;
        sy_space_wiring(sp, k, &w);
        if (!sy_is_canonical(&w) || strcmp(w.types, "BBBB") || sy_pipes(&w) > 1) continue;
        nplan++;
        sy_classify(&w, &des, &r);
        nfeas_static += r.feasible;
    }
    sy_space_free(sp);
    snprintf(cmd, sizeof cmd, "test $(ls '%s'/top | wc -l) -le %ld && test $(tail -n +2 '%s/catalogue.csv' | wc -l) -eq %ld", d, nfeas_static, d, nplan);
    CHECK_MSG(system(cmd) == 0, "top/ more than the %ld statically feasible rows, or the catalogue not %ld rows", nfeas_static, nplan);
    /* every top file's wiring is a feasible catalogue row */
    snprintf(cmd, sizeof cmd, "for f in '%s'/top/*.ini; do w=$(sed -n 's/^; wiring //p' \"$f\"); "
             "grep -q \"^[0-9]*,\\\"$w\\\",[A-B]*,[0-9]*,[0-9]*,[0-9]*,[0-9]*,1,\" '%s/catalogue.csv' || exit 1; done", d, d);
    CHECK(system(cmd) == 0);
    /* the next plan into the same folder leaves no top file of the first */
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 0 -o '%s'", d);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "test $(ls '%s'/top | wc -l) -eq 1 && test $(ls -d '%s'/parts/* | wc -l) -eq 2", d, d);
    CHECK_MSG(system(cmd) == 0, "top/ after --max-pipes 0, or the plans' part folders");
    /* BAAA is filed under ABAA (its mirror's smaller string): the same plan, the same rows */
    snprintf(cmd, sizeof cmd, "synth --types BAAA --max-pipes 1 -o '%s/a'", d);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "synth --types abaa --max-pipes 1 -o '%s/b'", d);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "cmp -s '%s/a/catalogue.csv' '%s/b/catalogue.csv' && test $(tail -n +2 '%s/a/catalogue.csv' | wc -l) -gt 10",
             d, d, d);
    CHECK(system(cmd) == 0);
    /* a changed design starts another plan */
    snprintf(cmd, sizeof cmd, "sed 's/^f_bounce_Hz = 1.5/f_bounce_Hz = 1.4/' models/designs/C1.ini > '%s/design.ini' && "
             "cp models/designs/[UC][0-9]*.ini '%s/' 2>/dev/null; true", d, d);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 0 --design '%s/design.ini' -o '%s'", d, d);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "test $(ls -d '%s'/parts/* | wc -l) -eq 3 && grep -q ',U1$' '%s/catalogue.csv'", d, d);
    CHECK_MSG(system(cmd) == 0, "a changed design did not start a plan of its own, or the paper names beside it were not found");
    /* an infeasible --show with -o writes nothing and says so */
    snprintf(cmd, sizeof cmd, "synth --show 'BBBB:fl1-fr1' -o '%s/no.ini'", d);
    CHECK(th_run(cmd, err, sizeof err) == 2 && strstr(err, "not feasible"));
    snprintf(cmd, sizeof cmd, "%s/no.ini", d);
    CHECK(access(cmd, F_OK) != 0);
    /* bad weights, shards and types */
    static const char *const bad[] = { "--weights nan,1,1,1", "--weights 1,1,1", "--weights 1,1,1,1,1", "--weights -1,1,1,1",
                                       "--weights 0,0,0,0", "--shard 1/3x", "--shard 1/3/5", "--shard 0/3", "--types ,", "--types BBBB,",
                                       "--types BBBBB", "--evaluate scenarios/bump.ini --top 0" };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        snprintf(cmd, sizeof cmd, "synth %s -o '%s/bad'", bad[i], d);
        int rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 2, "'%s': exit %d", bad[i], rc);
    }
}

/* After Ctrl-C every chunk on disk is whole: it holds every planned wiring of its index range
 * (called by test_synth_interrupt). */
static void check_chunks_whole(const char *d) {
    char cmd[8];
    sy_space *sp = sy_space_new();
    if (!sp) { CHECK(0); return; }
    char pat[700];
    snprintf(pat, sizeof pat, "ls '%s'/parts/*/chunk_*.csv 2>/dev/null", d);
    FILE *ls = popen(pat, "r");
    char path[1200];
    int chunks = 0, whole = 0;
    while (ls && fgets(path, sizeof path, ls)) {
        path[strcspn(path, "\n")] = 0;
        const char *b = strrchr(path, '_');
        long k = b ? atol(b + 1) : -1, want = 0, have = 0;
        for (long i = k * 512; k >= 0 && i < (k + 1) * 512 && i < sy_space_size(sp); i++) {
            sy_wiring w;
            sy_space_wiring(sp, i, &w);
            want += sy_is_canonical(&w);
        }
        FILE *f = fopen(path, "r");
        char line[4096];
        while (f && fgets(line, sizeof line, f)) have++;
        if (f) fclose(f);
        chunks++;
        whole += have == want;
        CHECK_MSG(have == want, "%s: %ld rows of %ld", path, have, want);
    }
    if (ls) pclose(ls);
    printf("  %d chunks left by the interrupted run, %d whole\n", chunks, whole);
    CHECK(chunks >= 1 && whole == chunks);
    (void)cmd;
    sy_space_free(sp);
}
