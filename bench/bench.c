/* make bench: speed and memory of ihsim on the shipped models (never part of make test).
 *
 * Every run is a process of the CLI (`ihsim run`), so a baseline build of another revision can be
 * measured beside the current one in the same session: IHSIM_BENCH_BASELINE=PATH/ihsim adds it
 * (its summary.json may carry the timing at top level, as before 0.1.0's "timing" object), and
 * IHSIM_BENCH_VARIANTS="label:section.key=value[,section.key=value];..." adds the current build
 * with other settings (for example "dense:solver.linear_solver=dense"). The repetitions go round
 * cases x configurations in turn, so a slow spell of the shared machine falls on all of them.
 *
 * Per case and configuration: the median real-time factor (simulated s per wall s of trim and
 * integration, from the run's own clock) over REPS runs, steps, RHS and Jacobian evaluations and
 * the peak memory of the process (wait4); for the current build the microseconds per RHS
 * evaluation, measured in this process. Then the median wall time of BATCH_REPS batches of every
 * shipped suspension over every shipped scenario with -j 2, per configuration. Ratios are against
 * the first configuration (the baseline when given). Each case and configuration also runs once
 * under callgrind (when valgrind is installed): millions of instructions of the whole process and
 * per simulated second, which a busy machine does not change. Writes the same to build/bench.json. */
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <complex.h>
#include <glob.h>

#include "analysis/linear.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "run/run_internal.h"
#include "solver/sim.h"

#define REPS 9       /* per case and configuration, interleaved */
#define BATCH_REPS 3 /* batches per configuration, interleaved */
#define NCASE 6
#define MAX_CFG 6
#define MAX_SET 8

typedef struct bcase { const char *name, *scenario, *sets[4]; int nset; } bcase;

static const bcase cases[NCASE] = {
    { "bump C1", "scenarios/bump.ini", { "scenario.suspension=../models/suspensions/C1.ini" }, 1 },
    { "bump U1", "scenarios/bump.ini", { "scenario.suspension=../models/suspensions/U1.ini" }, 1 },
    { "fishhook C1", "scenarios/fishhook.ini",
      { "scenario.suspension=../models/suspensions/C1.ini", "scenario.speed_kmh=40", "steer.amplitude_deg=343" }, 3 },
    { "fishhook U1", "scenarios/fishhook.ini",
      { "scenario.suspension=../models/suspensions/U1.ini", "scenario.speed_kmh=40", "steer.amplitude_deg=343" }, 3 },
    /* the shipped 6x4 (issue 22): its bogie circuit over the bump, its roll-plane circuits in the fishhook */
    { "bump 6x4", "scenarios/multiaxle/truck_6x4_bump_bogie.ini", { NULL }, 0 },
    { "fishhook 6x4", "scenarios/multiaxle/truck_6x4_fishhook.ini", { "scenario.speed_kmh=40", "steer.amplitude_deg=343" }, 2 },
};

typedef struct bcfg {
    char label[32];
    char bin[1024];     /* absolute */
    char root[1024];    /* the tree it runs in (its own scenarios and models), absolute */
    char sets[MAX_SET][128];
    int nset;
} bcfg;

typedef struct bresult {
    int missing;                /* the case's scenario is not in this configuration's tree (an older revision) */
    double minstr, sim_s;       /* callgrind: millions of instructions of the whole process, simulated s */
    double rtf[REPS], rtft[REPS];
    long steps, rhs, rhs_jac, jacs, rss_kb;
} bresult;

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(const double *v, int n) {
    double s[64];
    memcpy(s, v, sizeof(double) * (size_t)n);
    qsort(s, (size_t)n, sizeof s[0], cmp);
    return s[n / 2];
}

/* A number at key, or under "timing" (the layout since 0.1.0), NAN if absent. */
static double jnum(json_t *root, const char *key) {
    json_t *v = json_object_get(root, key);
    if (!v) v = json_object_get(json_object_get(root, "timing"), key);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

static char g_here[960]; /* the current tree (absolute): outputs go to its build/ */

/* Run argv in directory root to completion; its exit status, and its peak RSS (kB) in *rss_kb. */
static int spawn(const char *root, char *const argv[], long *rss_kb) {
    char log[1100];
    snprintf(log, sizeof log, "%s/build/bench_stderr.log", g_here);
    pid_t pid = fork();
    if (pid == 0) {
        if (chdir(root) != 0 || !freopen("/dev/null", "w", stdout) || !freopen(log, "a", stderr)) _exit(126);
        execv(argv[0], argv);
        _exit(127);
    }
    int status;
    struct rusage ru;
    if (pid < 0 || wait4(pid, &status, 0, &ru) < 0) return -1;
    if (rss_kb) *rss_kb = ru.ru_maxrss;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/* argv[k..]: `BIN run SCENARIO --set ... -o OUT` for case c with configuration g, NULL-terminated. */
static void run_argv(const bcase *c, const bcfg *g, char *out, char sets[][160], char **argv, int k) {
    int ns = 0;
    argv[k++] = (char *)g->bin;
    argv[k++] = "run";
    argv[k++] = (char *)c->scenario;
    for (int i = 0; i < c->nset; i++) { argv[k++] = "--set"; snprintf(sets[ns], sizeof sets[ns], "%s", c->sets[i]); argv[k++] = sets[ns++]; }
    for (int i = 0; i < g->nset; i++) { argv[k++] = "--set"; argv[k++] = (char *)g->sets[i]; }
    argv[k++] = "-o";
    argv[k++] = out;
    argv[k] = NULL;
}

/* 1 if case c's scenario file is in configuration g's tree (a baseline revision may predate it). */
static int case_in_tree(const bcase *c, const bcfg *g) {
    char path[1300];
    snprintf(path, sizeof path, "%s/%s", g->root, c->scenario);
    return access(path, R_OK) == 0;
}

/* One run of case c with configuration g; 0 and the figures into res (repetition r). */
static int run_case(const bcase *c, const bcfg *g, int r, bresult *res) {
    char out[1200], sets[16][160];
    char *argv[48];
    int k = 0;
    snprintf(out, sizeof out, "%s/build/bench_out/%.31s", g_here, g->label);
    run_argv(c, g, out, sets, argv, k);
    long kb = 0;
    if (spawn(g->root, argv, &kb) != 0) return -1;
    char path[1300];
    snprintf(path, sizeof path, "%s/summary.json", out);
    json_error_t e;
    json_t *j = json_load_file(path, 0, &e);
    if (!j) return -1;
    res->rtf[r] = jnum(j, "realtime_factor");
    res->rtft[r] = jnum(j, "realtime_factor_total");
    res->steps = (long)jnum(j, "steps");
    res->rhs = (long)jnum(j, "rhs_evals");
    res->rhs_jac = (long)jnum(j, "rhs_evals_jac");
    res->jacs = (long)jnum(j, "jac_evals");
    if (kb > res->rss_kb) res->rss_kb = kb;
    json_decref(j);
    return isnan(res->rtf[r]) ? -1 : 0;
}

/* Instructions of one run of case c with configuration g, the whole process as shipped (load,
 * trim, integration, the trace), counted by callgrind: they do not change with the machine's load,
 * as the wall clock does. Millions, and the simulated seconds into *sim_s; NAN without valgrind. */
static double instructions(const bcase *c, const bcfg *g, double *sim_s) {
    char out[1200], cg[1200], cgopt[1300], sets[16][160];
    char *argv[56];
    int k = 0;
    *sim_s = NAN;
    if (system("command -v valgrind >/dev/null 2>&1") != 0) return NAN;
    snprintf(out, sizeof out, "%s/build/bench_out/cg_%.31s", g_here, g->label);
    snprintf(cg, sizeof cg, "%s/build/bench_out/callgrind.out", g_here);
    snprintf(cgopt, sizeof cgopt, "--callgrind-out-file=%s", cg);
    argv[k++] = "/usr/bin/valgrind";
    argv[k++] = "--tool=callgrind";
    argv[k++] = cgopt;
    run_argv(c, g, out, sets, argv, k);
    if (spawn(g->root, argv, NULL) != 0) return NAN;
    FILE *f = fopen(cg, "r");
    double n = NAN;
    char line[512];
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "summary:", 8) || !strncmp(line, "totals:", 7)) { n = atof(strchr(line, ':') + 1) / 1e6; break; }
    if (f) fclose(f);
    char path[1300];
    snprintf(path, sizeof path, "%s/summary.json", out);
    json_error_t e;
    json_t *j = json_load_file(path, 0, &e);
    if (j) { *sim_s = jnum(j, "sim_s"); json_decref(j); }
    return n;
}

/* One batch of every shipped suspension over every shipped scenario, -j 2; wall seconds. */
static double run_batch(const bcfg *g) {
    char out[1200];
    char *argv[48];
    int k = 0;
    snprintf(out, sizeof out, "%s/build/bench_batch/%.31s", g_here, g->label);
    argv[k++] = (char *)g->bin;
    argv[k++] = "batch";
    argv[k++] = "--scenarios";
    argv[k++] = "scenarios/*.ini";
    argv[k++] = "--suspensions";
    argv[k++] = "models/suspensions/*.ini";
    argv[k++] = "-j";
    argv[k++] = "2";
    for (int i = 0; i < g->nset; i++) { argv[k++] = "--set"; argv[k++] = (char *)g->sets[i]; }
    argv[k++] = "-o";
    argv[k++] = out;
    argv[k] = NULL;
    double t0 = now_s();
    int rc = spawn(g->root, argv, NULL);
    return rc == 0 ? now_s() - t0 : NAN;
}

/* The whole space of ihsim synth from scratch, -j 2 (the current build): wall time, and the counts
 * of configurations and feasible ones read back from its catalogue. */
static double bench_synth(const bcfg *g, long *n, long *nf) {
    char out[1200], cmd[1400];
    snprintf(out, sizeof out, "%s/build/bench_synth", g_here);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", out);
    if (system(cmd) != 0) return NAN;
    char *argv[] = { (char *)g->bin, "synth", "-j", "2", "-o", out, NULL };
    double t0 = now_s();
    int rc = spawn(g->root, argv, NULL);
    double t = now_s() - t0;
    *n = *nf = 0;
    snprintf(cmd, sizeof cmd, "%s/catalogue.csv", out);
    FILE *f = fopen(cmd, "r");
    char line[4096];
    int col = -1;
    while (f && fgets(line, sizeof line, f)) {
        if (col < 0) { /* the header: the feasible column's index */
            int k = 0;
            for (char *p = line, *q; (q = strchr(p, ',')); p = q + 1, k++)
                if (!strncmp(p, "feasible,", 9)) { col = k; break; }
            continue;
        }
        (*n)++;
        int k = 0;
        for (char *p = line; *p; p++) { /* fields; the wiring and the reason are quoted */
            if (*p == '"') { p = strchr(p + 1, '"'); if (!p) break; continue; }
            if (*p == ',' && ++k == col) { *nf += p[1] == '1'; break; }
        }
    }
    if (f) fclose(f);
    return rc == 0 ? t : NAN;
}

/* Microseconds per RHS evaluation at the trim state of the case (the current build, in process). */
static double us_per_rhs(const bcase *c) {
    def_scenario s;
    def_vehicle v;
    def_suspension p;
    if (ih_scenario_load_src(c->scenario, NULL, 0, c->sets, c->nset, &s) != IH_OK || ih_vehicle_load_src(s.vehicle_path, NULL, c->sets, c->nset, &v) != IH_OK ||
        ih_suspension_load_src(s.suspension_path, NULL, c->sets, c->nset, &p) != IH_OK)
        return -1;
    sim *S = calloc(1, sizeof *S);
    if (!S || sim_init(S, &v, &p, &s) != 0) { free(S); return -1; }
    double *y = calloc((size_t)S->L.n, sizeof *y), *yd = calloc((size_t)S->L.n, sizeof *yd);
    sim_trim(S, y);
    sim_start_rolling(S, y, S->speed_mps);
    const int N = 20000;
    double t0 = now_s();
    for (int i = 0; i < N; i++) sim_eval(S, 1.0 + 1e-6 * i, y, yd, NULL);
    double us = (now_s() - t0) / N * 1e6;
    free(y);
    free(yd);
    sim_free(S);
    free(S);
    return us;
}

/* The frequency domain in this process: for every shipped suspension on random_road.ini (class C,
 * 60 km/h), the tangent linearisation with the FRF of the body acceleration over 200
 * frequencies, then the equivalent linearisation for class C and its spectral RMS. Seconds in
 * all (the median of three passes), and the count. */
static double bench_frequency_domain(int *count) {
    glob_t g;
    if (glob("models/suspensions/*.ini", 0, NULL, &g) != 0) return -1;
    double best[3];
    for (int pass = 0; pass < 3; pass++) {
        double t0 = now_s();
        *count = 0;
        for (size_t i = 0; i < g.gl_pathc; i++) {
            char set[1200];
            snprintf(set, sizeof set, "scenario.suspension=../%s", g.gl_pathv[i]);
            const char *sets[] = { set };
            ih_model *m = NULL;
            if (ih_model_load("scenarios/random_road.ini", sets, 1, &m) != IH_OK) continue;
            sim *S = calloc(1, sizeof *S);
            double *y0 = NULL;
            if (S && sim_init(S, run_model_veh(m), run_model_susp(m), run_model_scn(m)) == 0 &&
                (y0 = calloc((size_t)S->L.n, sizeof *y0)) && sim_trim(S, y0) == 0) {
                ln_model M;
                if (ln_linearize(S, y0, &M) == 0) {
                    ln_input_spec in;
                    int out[1] = { ln_output(&M, "az_mps2") };
                    double complex H[1], H2[1];
                    ln_input_spec_parse(&M, "road_m", &in);
                    for (int k = 0; k < 200; k++) ln_frf(&M, &in, out, 1, 0.3 * pow(100.0, k / 199.0), H, H2);
                    double rms, wk;
                    if (ln_equivalent(S, y0, 3, &M) == 0 && ln_road_rms(&M, 3, out, 1, 2000, &rms, &wk) == 0) (*count)++;
                    ln_free(&M);
                }
            }
            free(y0);
            if (S) sim_free(S);
            free(S);
            ih_model_free(m);
        }
        best[pass] = now_s() - t0;
    }
    globfree(&g);
    return median(best, 3);
}

/* The configurations: the baseline (if any), the current build, its variants. */
static int configs(bcfg *g) {
    int n = 0;
    const char *base = getenv("IHSIM_BENCH_BASELINE");
    if (!getcwd(g_here, sizeof g_here)) return -1;
    if (base && base[0]) { /* PATH/build/ihsim runs in PATH */
        snprintf(g[n].label, sizeof g[n].label, "baseline");
        if (!realpath(base, g[n].bin)) { fprintf(stderr, "bench: IHSIM_BENCH_BASELINE=%s: no such file\n", base); return -1; }
        snprintf(g[n].root, sizeof g[n].root, "%s", g[n].bin);
        for (int up = 0; up < 2; up++) *strrchr(g[n].root, '/') = '\0';
        n++;
    }
    snprintf(g[n].label, sizeof g[n].label, "current");
    snprintf(g[n].bin, sizeof g[0].bin, "%s/build/ihsim", g_here);
    snprintf(g[n++].root, sizeof g[0].root, "%s", g_here);
    const char *var = getenv("IHSIM_BENCH_VARIANTS");
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", var ? var : "");
    char *save = NULL;
    for (char *tok = strtok_r(buf, ";", &save); tok && n < MAX_CFG; tok = strtok_r(NULL, ";", &save)) {
        char *colon = strchr(tok, ':');
        if (!colon) { fprintf(stderr, "bench: IHSIM_BENCH_VARIANTS item '%s' is not label:key=value[,...]\n", tok); return -1; }
        *colon = '\0';
        snprintf(g[n].label, sizeof g[n].label, "%s", tok);
        snprintf(g[n].bin, sizeof g[n].bin, "%s/build/ihsim", g_here);
        snprintf(g[n].root, sizeof g[n].root, "%s", g_here);
        char *s2 = NULL;
        for (char *kv = strtok_r(colon + 1, ",", &s2); kv && g[n].nset < MAX_SET; kv = strtok_r(NULL, ",", &s2))
            snprintf(g[n].sets[g[n].nset++], sizeof g[n].sets[0], "%s", kv);
        n++;
    }
    return n;
}

static void print_case(FILE *js, const bcase *c, const bcfg *g, int ncfg, bresult *res, double us, int *first) {
    double rtf0 = res[0].missing ? NAN : median(res[0].rtf, REPS);
    for (int k = 0; k < ncfg; k++) {
        const bresult *b = &res[k];
        if (b->missing) {
            printf("%-13s %-9s not in this tree (%s)\n", k ? "" : c->name, g[k].label, c->scenario);
            continue;
        }
        double rtf = median(b->rtf, REPS), lo = b->rtf[0], hi = b->rtf[0];
        for (int r = 1; r < REPS; r++) { lo = fmin(lo, b->rtf[r]); hi = fmax(hi, b->rtf[r]); }
        char range[32];
        snprintf(range, sizeof range, "(%.0f-%.0f)", lo, hi);
        printf("%-13s %-9s %7.0f %11s %6.2f %8.0f %6ld %7ld %7ld %5ld %7s %7.1f %8.1f %7.2f %6.2f\n", k ? "" : c->name, g[k].label, rtf, range,
               rtf / rtf0, median(b->rtft, REPS), b->steps, b->rhs, b->rhs_jac, b->jacs, "", b->rss_kb / 1024.0, b->minstr,
               b->minstr / b->sim_s, b->minstr / res[0].minstr);
        fprintf(js, "%s  {\"case\": \"%s\", \"config\": \"%s\", \"realtime_factor\": %.6g, \"realtime_factor_min\": %.6g, "
                    "\"realtime_factor_max\": %.6g, \"ratio_to_first\": %.4g, \"realtime_factor_total\": %.6g, \"steps\": %ld, "
                    "\"rhs_evals\": %ld, \"rhs_evals_jac\": %ld, \"jac_evals\": %ld, \"peak_rss_MB\": %.2f, \"repetitions\": %d, "
                    "\"instructions_M\": %.6g, \"instructions_M_per_sim_s\": %.6g}",
                *first ? "" : ",\n", c->name, g[k].label, rtf, lo, hi, rtf / rtf0, median(b->rtft, REPS), b->steps, b->rhs,
                b->rhs_jac, b->jacs, b->rss_kb / 1024.0, REPS, isnan(b->minstr) ? -1.0 : b->minstr,
                isnan(b->minstr) ? -1.0 : b->minstr / b->sim_s);
        *first = 0;
    }
    printf("%-13s %-9s us per RHS evaluation (current build): %.3f\n", "", "", us);
}

int main(void) {
    bcfg g[MAX_CFG];
    memset(g, 0, sizeof g);
    int ncfg = configs(g);
    if (ncfg < 1) return 2;
    static bresult res[NCASE][MAX_CFG];
    for (int i = 0; i < NCASE; i++)
        for (int k = 0; k < ncfg; k++)
            if ((res[i][k].missing = !case_in_tree(&cases[i], &g[k]))) res[i][k].minstr = NAN;
    for (int r = 0; r < REPS; r++)
        for (int i = 0; i < NCASE; i++)
            for (int k = 0; k < ncfg; k++)
                if (!res[i][k].missing && run_case(&cases[i], &g[k], r, &res[i][k]) != 0) {
                    fprintf(stderr, "bench: %s with %s (%s) failed (build/bench_stderr.log)\n", cases[i].name, g[k].label, g[k].bin);
                    return 1;
                }
    for (int i = 0; i < NCASE; i++) /* deterministic: once per case and configuration */
        for (int k = 0; k < ncfg; k++)
            if (!res[i][k].missing) res[i][k].minstr = instructions(&cases[i], &g[k], &res[i][k].sim_s);
    double bt[MAX_CFG][BATCH_REPS];
    for (int r = 0; r < BATCH_REPS; r++)
        for (int k = 0; k < ncfg; k++) bt[k][r] = run_batch(&g[k]);
    FILE *js = fopen("build/bench.json.tmp", "w");
    if (!js) { perror("build/bench.json.tmp"); return 1; }
    fprintf(js, "{\"ihsim_version\": \"%s\", \"runs\": [\n", ih_version());
    printf("%-13s %-9s %7s %11s %6s %8s %6s %7s %7s %5s %7s %7s %8s %7s %6s\n", "case", "config", "RTF", "(min-max)", "ratio",
           "RTF+out", "steps", "RHS", "RHS(J)", "Jacs", "", "peak MB", "M instr", "M/sim s", "ratio");
    int first = 1;
    double rtf_cur[NCASE];
    int cur = g[0].label[0] == 'b' ? 1 : 0;
    for (int i = 0; i < NCASE; i++) {
        print_case(js, &cases[i], g, ncfg, res[i], us_per_rhs(&cases[i]), &first);
        rtf_cur[i] = median(res[i][cur].rtf, REPS);
    }
    fprintf(js, "\n], \"batches\": [\n");
    printf("\nbatch: every shipped suspension x every shipped scenario, -j 2, median of %d\n", BATCH_REPS);
    double b0 = median(bt[0], BATCH_REPS);
    for (int k = 0; k < ncfg; k++) {
        double b = median(bt[k], BATCH_REPS);
        printf("  %-9s %.2f s wall (time ratio to %s %.2f)\n", g[k].label, b, g[0].label, b / b0);
        fprintf(js, "%s  {\"config\": \"%s\", \"wall_s\": %.4g, \"time_ratio_to_first\": %.4g, \"repetitions\": %d}",
                k ? ",\n" : "", g[k].label, b, b / b0, BATCH_REPS);
    }
    fprintf(js, "\n]}\n");
    fclose(js);
    if (rename("build/bench.json.tmp", "build/bench.json") != 0) perror("build/bench.json");
    int nfd = 0;
    double fd_s = bench_frequency_domain(&nfd);
    printf("\nfrequency domain (in process, one core): %d suspensions, each a 200-frequency FRF and the class C\n"
           "  equivalent linearisation with its spectral RMS: %.3f s in all, median of 3 (%.1f ms each)\n", nfd, fd_s,
           nfd ? 1e3 * fd_s / nfd : 0.0);
    FILE *jf = fopen("build/bench.json", "r+");
    if (jf) { /* append the figure before the closing brace */
        fseek(jf, -2, SEEK_END);
        fprintf(jf, ",\n\"frequency_domain\": {\"suspensions\": %d, \"wall_s\": %.4g, \"target_s\": 1}}\n", nfd, fd_s);
        fclose(jf);
    }
    long syn_n = 0, syn_f = 0;
    double syn_s = bench_synth(&g[cur], &syn_n, &syn_f);
    printf("\nsynth (the whole space from scratch, -j 2): %ld configurations classified, %ld feasible sized with their\n"
           "  properties and load cases, in %.1f s (%.2f ms per configuration, %.1f ms per feasible one)\n", syn_n, syn_f, syn_s,
           syn_n ? 1e3 * syn_s / syn_n : 0.0, syn_f ? 1e3 * syn_s / syn_f : 0.0);
    jf = fopen("build/bench.json", "r+");
    if (jf) {
        fseek(jf, -2, SEEK_END);
        fprintf(jf, ",\n\"synth\": {\"configurations\": %ld, \"feasible\": %ld, \"wall_s\": %.4g, \"ms_per_configuration\": %.4g, "
                    "\"jobs\": 2, \"target_s\": 600}}\n", syn_n, syn_f, syn_s, syn_n ? 1e3 * syn_s / syn_n : 0.0);
        fclose(jf);
    }
    long rss_max = 0;
    for (int i = 0; i < NCASE; i++) rss_max = res[i][cur].rss_kb > rss_max ? res[i][cur].rss_kb : rss_max;
    /* the project's standing targets, for the current build */
    printf("\ntargets (current build): fishhook C1 RTF >= 1000: %s (%.0f); bump C1 RTF >= 2000: %s (%.0f);\n",
           rtf_cur[2] >= 1000 ? "met" : "NOT met", rtf_cur[2], rtf_cur[0] >= 2000 ? "met" : "NOT met", rtf_cur[0]);
    printf("         frequency domain of all suspensions < 1 s: %s (%.3f s)\n", fd_s < 1 ? "met" : "NOT met", fd_s);
    printf("         synth of the whole space < 10 min with -j 2: %s (%.1f s)\n", syn_s < 600 ? "met" : "NOT met", syn_s);
    printf("         batch < 2 s: %s (%.2f s); memory < 20 MB per run: %s (%.1f MB)\n",
           median(bt[cur], BATCH_REPS) < 2 ? "met" : "NOT met", median(bt[cur], BATCH_REPS),
           rss_max < 20 * 1024 ? "met" : "NOT met", rss_max / 1024.0);
    printf("written: build/bench.json\n");
    return 0;
}
