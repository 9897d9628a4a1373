/* make bench: speed and memory of ihsim on the shipped models (never part of make test).
 * Per case: median real-time factor over REPS repetitions (each run in its own process, so its
 * peak memory is its own; the repetitions go round the cases in turn, so a slow spell of the
 * shared machine falls on every case), steps, RHS and Jacobian evaluations, microseconds per RHS
 * evaluation and the RHS's share of the run; then the median wall time of BATCH_REPS batches of
 * every shipped suspension over every shipped scenario with -j 2. Writes the same to
 * build/bench.json. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "ihsim/ihsim.h"
#include "solver/sim.h"

#define REPS 9          /* per case, interleaved across the cases so a slow spell of the machine hits all */
#define BATCH_REPS 3
#define NCASE 4

typedef struct bcase { const char *name, *scenario, *sets[4]; int nset; } bcase;

static const bcase cases[NCASE] = {
    { "bump C1", "scenarios/bump.ini", { "scenario.suspension=../models/suspensions/C1.ini" }, 1 },
    { "bump U1", "scenarios/bump.ini", { "scenario.suspension=../models/suspensions/U1.ini" }, 1 },
    { "fishhook C1", "scenarios/fishhook.ini",
      { "scenario.suspension=../models/suspensions/C1.ini", "scenario.speed_kmh=40", "steer.amplitude_deg=343" }, 3 },
    { "fishhook U1", "scenarios/fishhook.ini",
      { "scenario.suspension=../models/suspensions/U1.ini", "scenario.speed_kmh=40", "steer.amplitude_deg=343" }, 3 },
};

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One run in a child process: its summary through a pipe, its peak RSS from wait4. */
static int run_child(const bcase *c, ih_summary *m, long *rss_kb) {
    int fd[2];
    if (pipe(fd) != 0) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        ih_summary s;
        memset(&s, 0, sizeof s);
        ih_status st = ih_run_scenario(c->scenario, c->sets, c->nset, "build/bench_out", &s, 0);
        if (st != IH_OK) fprintf(stderr, "bench: %s: %s\n", c->name, ih_last_error());
        if (write(fd[1], &s, sizeof s) != (ssize_t)sizeof s) _exit(3);
        _exit(st == IH_OK ? 0 : 1);
    }
    close(fd[1]);
    ssize_t n = read(fd[0], m, sizeof *m);
    close(fd[0]);
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) < 0) return -1;
    *rss_kb = ru.ru_maxrss;
    return n == (ssize_t)sizeof *m && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* Microseconds per RHS evaluation at the trim state of the case. */
static double us_per_rhs(const bcase *c) {
    ih_scenario_def s;
    ih_vehicle_def v;
    ih_suspension_def p;
    if (ih_scenario_load(c->scenario, c->sets, c->nset, &s) != IH_OK || ih_vehicle_load(s.vehicle_path, c->sets, c->nset, &v) != IH_OK ||
        ih_suspension_load(s.suspension_path, c->sets, c->nset, &p) != IH_OK)
        return -1;
    static sim S;
    if (sim_init(&S, &v, &p, &s) != 0) return -1;
    double *y = calloc((size_t)S.L.n, sizeof *y), *yd = calloc((size_t)S.L.n, sizeof *yd);
    sim_trim(&S, y);
    sim_start_rolling(&S, y, S.speed_mps);
    const int N = 20000;
    double t0 = now_s();
    for (int i = 0; i < N; i++) sim_eval(&S, 1.0 + 1e-6 * i, y, yd, NULL);
    double us = (now_s() - t0) / N * 1e6;
    free(y);
    free(yd);
    sim_free(&S);
    return us;
}

int main(void) {
    FILE *js = fopen("build/bench.json", "w");
    if (!js) { perror("build/bench.json"); return 1; }
    fprintf(js, "[\n");
    printf("%-13s %9s %11s %9s %7s %8s %8s %6s %8s %6s %8s\n", "case", "RTF", "(min-max)", "RTF+out", "steps", "RHS",
           "RHS(J)", "Jacs", "us/RHS", "RHS%", "peak MB");
    double rtf_of[NCASE] = { 0 }, rtf[NCASE][REPS], rtft[NCASE][REPS];
    ih_summary sum[NCASE];
    long rss_max = 0, rss[NCASE] = { 0 };
    for (int r = 0; r < REPS; r++)
        for (int i = 0; i < NCASE; i++) {
            long kb;
            if (run_child(&cases[i], &sum[i], &kb) != 0) { fprintf(stderr, "bench: %s failed\n", cases[i].name); return 1; }
            rtf[i][r] = sum[i].realtime_factor;
            rtft[i][r] = sum[i].realtime_factor_total;
            if (kb > rss[i]) rss[i] = kb;
        }
    for (int i = 0; i < NCASE; i++) {
        const bcase *c = &cases[i];
        const ih_summary *m = &sum[i];
        qsort(rtf[i], REPS, sizeof rtf[i][0], cmp);
        qsort(rtft[i], REPS, sizeof rtft[i][0], cmp);
        double us = us_per_rhs(c), nrhs = (double)(m->rhs_evals + m->rhs_evals_jac);
        double share = us * 1e-6 * nrhs / (m->sim_s / rtf[i][REPS / 2]);
        rtf_of[i] = rtf[i][REPS / 2];
        if (rss[i] > rss_max) rss_max = rss[i];
        char range[32];
        snprintf(range, sizeof range, "(%.0f-%.0f)", rtf[i][0], rtf[i][REPS - 1]);
        printf("%-13s %9.0f %11s %9.0f %7ld %8ld %8ld %6ld %8.2f %5.0f%% %8.1f\n", c->name, rtf[i][REPS / 2], range,
               rtft[i][REPS / 2], m->steps, m->rhs_evals, m->rhs_evals_jac, m->jac_evals, us, 100 * share,
               rss[i] / 1024.0);
        fprintf(js, "  {\"case\": \"%s\", \"realtime_factor\": %.6g, \"realtime_factor_min\": %.6g, "
                    "\"realtime_factor_max\": %.6g, \"realtime_factor_total\": %.6g, \"sim_s\": %g, "
                    "\"steps\": %ld, \"rhs_evals\": %ld, \"rhs_evals_jac\": %ld, \"jac_evals\": %ld, \"us_per_rhs\": %.4g, "
                    "\"rhs_share\": %.4g, \"peak_rss_MB\": %.2f, \"repetitions\": %d},\n",
                c->name, rtf[i][REPS / 2], rtf[i][0], rtf[i][REPS - 1], rtft[i][REPS / 2], m->sim_s, m->steps,
                m->rhs_evals, m->rhs_evals_jac, m->jac_evals, us, share, rss[i] / 1024.0, REPS);
    }
    const char *cmd = "build/ihsim batch --scenarios 'scenarios/*.ini' --suspensions 'models/suspensions/*.ini' -j 2 "
                      "-o build/bench_batch > build/bench_batch.log 2>&1";
    double bt[BATCH_REPS];
    int rc = 0;
    for (int r = 0; r < BATCH_REPS; r++) {
        double t0 = now_s();
        rc |= system(cmd);
        bt[r] = now_s() - t0;
    }
    qsort(bt, BATCH_REPS, sizeof bt[0], cmp);
    double batch_s = bt[BATCH_REPS / 2];
    int runs = 0;
    FILE *f = fopen("build/bench_batch/summary.csv", "r");
    char line[65536];
    while (f && fgets(line, sizeof line, f)) runs++;
    if (f) fclose(f);
    runs = runs > 0 ? runs - 1 : 0;
    printf("batch of %d runs (all shipped suspensions x scenarios, -j 2), median of %d: %.2f s wall (%.2f-%.2f, exit %d)\n",
           runs, BATCH_REPS, batch_s, bt[0], bt[BATCH_REPS - 1], rc >> 8);
    fprintf(js, "  {\"case\": \"batch all suspensions x scenarios -j 2\", \"runs\": %d, \"wall_s\": %.4g, "
                "\"wall_s_min\": %.4g, \"wall_s_max\": %.4g, \"repetitions\": %d}\n]\n",
            runs, batch_s, bt[0], bt[BATCH_REPS - 1], BATCH_REPS);
    fclose(js);
    /* the targets: the 10 s fishhook with C1, and the bump scenario as shipped (C1); U1's
     * figures are printed beside them, without a target of their own */
    printf("\ntargets: fishhook C1 RTF >= 1000: %s (%.0f); bump (shipped, C1) RTF >= 2000: %s (%.0f; U1 %.0f);\n",
           rtf_of[2] >= 1000 ? "met" : "NOT met", rtf_of[2], rtf_of[0] >= 2000 ? "met" : "NOT met", rtf_of[0],
           rtf_of[1]);
    printf("         batch < 2 s: %s (%.2f s); memory < 20 MB per run: %s (%.1f MB)\n", batch_s < 2 ? "met" : "NOT met",
           batch_s, rss_max < 20 * 1024 ? "met" : "NOT met", rss_max / 1024.0);
    printf("written: build/bench.json\n");
    return 0;
}
