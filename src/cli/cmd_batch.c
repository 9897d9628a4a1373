/* `ihsim batch`: every scenario x suspension x parameter combination, in worker processes.
 * Invariants: each run has its own folder OUTDIR/SCENARIO/SUSPENSION[__param=value...] whose files
 * are written atomically, so an interrupted batch leaves every finished run intact; a failing run
 * (bad input, solver failure, crash) is recorded with its status and message and never stops the
 * others; summary.csv and summary.md are rebuilt from the run folders, so --merge over the folders
 * of several shards gives the same tables as one batch; the run order, and so every output, does
 * not depend on the number of workers. */
#include <errno.h>
#include <glob.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "cli/commands.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "io/output.h"

#define MAX_FILES 256
#define MAX_VARY 8
#define MAX_VALUES 32
#define MAX_SETS 64
#define MAX_RUNS 8192
#define MAX_KEYS 96

typedef struct vary_def { char key[128]; char values[MAX_VALUES][64]; int nvalues; } vary_def;

typedef struct run_item {
    int scen, susp;             /* indices into the file lists (susp -1: the scenario's own) */
    int value[MAX_VARY];        /* index into each vary_def's values */
    char dir[1200];
    char tags[1024];
} run_item;

typedef struct batch {
    const char *self, *outdir, *baseline;
    char *scen[MAX_FILES], *susp[MAX_FILES];
    int nscen, nsusp;
    const char *sets[MAX_SETS];
    int nset;
    vary_def vary[MAX_VARY];
    int nvary;
    int jobs, resume, list, merge, shard_k, shard_n;
    run_item *runs;
    int nruns;
} batch;

static volatile sig_atomic_t interrupted = 0;
static pid_t *volatile g_pids; /* the workers, for the signal handler */
static volatile int g_npids;

/* Stop: no new runs, and every running worker is told to end (kill is async-signal-safe). */
static void on_sigint(int sig) {
    (void)sig;
    interrupted = 1;
    for (int i = 0; i < g_npids; i++)
        if (g_pids && g_pids[i] > 0) kill(g_pids[i], SIGTERM);
}

/* ---------------------------------------------------------------- the plan */

static void stem(const char *path, char *out, size_t len) {
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    snprintf(out, len, "%s", b);
    char *dot = strrchr(out, '.');
    if (dot && !strcmp(dot, ".ini")) *dot = '\0';
}

/* Comma-separated paths or globs, sorted within each glob. */
static int expand(const char *arg, char **out, int *n) {
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", arg);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        glob_t g;
        int rc = glob(tok, 0, NULL, &g);
        if (rc == GLOB_NOMATCH) { fprintf(stderr, "ihsim: batch: '%s' matches no file\n", tok); return -1; }
        if (rc != 0) { fprintf(stderr, "ihsim: batch: cannot expand '%s'\n", tok); return -1; }
        for (size_t i = 0; i < g.gl_pathc; i++) {
            if (*n == MAX_FILES) { globfree(&g); fprintf(stderr, "ihsim: batch: more than %d files\n", MAX_FILES); return -1; }
            out[(*n)++] = strdup(g.gl_pathv[i]);
        }
        globfree(&g);
    }
    return 0;
}

static int parse_vary(batch *b, const char *spec) {
    if (b->nvary == MAX_VARY) { fprintf(stderr, "ihsim: batch: at most %d --vary\n", MAX_VARY); return -1; }
    vary_def *v = &b->vary[b->nvary];
    const char *eq = strchr(spec, '=');
    if (!eq || eq == spec || (size_t)(eq - spec) >= sizeof v->key || !strchr(spec, '.')) {
        fprintf(stderr, "ihsim: batch: --vary '%s' is not section.key=v1,v2,...\n", spec);
        return -1;
    }
    snprintf(v->key, sizeof v->key, "%.*s", (int)(eq - spec), spec);
    char buf[2048];
    snprintf(buf, sizeof buf, "%s", eq + 1);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok && v->nvalues < MAX_VALUES; tok = strtok_r(NULL, ",", &save))
        snprintf(v->values[v->nvalues++], sizeof v->values[0], "%s", tok);
    if (v->nvalues == 0) { fprintf(stderr, "ihsim: batch: --vary '%s' has no values\n", spec); return -1; }
    b->nvary++;
    return 0;
}

static void make_item(batch *b, run_item *r) {
    char s[128], p[128];
    stem(b->scen[r->scen], s, sizeof s);
    if (r->susp >= 0) stem(b->susp[r->susp], p, sizeof p);
    else snprintf(p, sizeof p, "default");
    size_t n = (size_t)snprintf(r->dir, sizeof r->dir, "%s/%s/%s", b->outdir, s, p);
    n = n < sizeof r->dir ? n : sizeof r->dir - 1;
    size_t t = (size_t)snprintf(r->tags, sizeof r->tags, "scenario_file=%s;suspension_file=%s", b->scen[r->scen],
                                r->susp >= 0 ? b->susp[r->susp] : "(scenario)");
    for (int k = 0; k < b->nvary; k++) {
        const char *val = b->vary[k].values[r->value[k]];
        n += (size_t)snprintf(r->dir + n, sizeof r->dir - n, "__%s=%s", b->vary[k].key, val);
        n = n < sizeof r->dir ? n : sizeof r->dir - 1;
        t += (size_t)snprintf(r->tags + t, sizeof r->tags - t, ";%s=%s", b->vary[k].key, val);
        t = t < sizeof r->tags ? t : sizeof r->tags - 1;
    }
}

/* Cartesian product: scenario (outer), suspension, then each --vary in order. */
static int plan(batch *b) {
    int ns = b->nsusp ? b->nsusp : 1, combos = 1;
    for (int k = 0; k < b->nvary; k++) combos *= b->vary[k].nvalues;
    long total = (long)b->nscen * ns * combos;
    if (total > MAX_RUNS) { fprintf(stderr, "ihsim: batch: %ld runs (at most %d)\n", total, MAX_RUNS); return -1; }
    b->runs = calloc((size_t)total, sizeof *b->runs);
    if (!b->runs) return -1;
    for (long i = 0; i < total; i++) {
        run_item *r = &b->runs[b->nruns];
        long rest = i;
        for (int k = b->nvary - 1; k >= 0; k--) {
            r->value[k] = (int)(rest % b->vary[k].nvalues);
            rest /= b->vary[k].nvalues;
        }
        r->susp = b->nsusp ? (int)(rest % ns) : -1;
        r->scen = (int)(rest / ns);
        if (b->shard_n > 0 && i % b->shard_n != b->shard_k - 1) continue;
        make_item(b, r);
        b->nruns++;
    }
    return 0;
}

/* The --set list of one run: the user's, the suspension (absolute: paths in a scenario are
 * relative to it), the varied values. */
static int run_sets(const batch *b, const run_item *r, const char **sets, char store[][1200]) {
    int n = 0;
    for (int i = 0; i < b->nset; i++) sets[n++] = b->sets[i];
    if (r->susp >= 0) {
        char abs[PATH_MAX];
        if (!realpath(b->susp[r->susp], abs)) snprintf(abs, sizeof abs, "%s", b->susp[r->susp]);
        snprintf(store[0], 1200, "scenario.suspension=%.1150s", abs);
        sets[n++] = store[0];
    }
    for (int k = 0; k < b->nvary; k++) {
        snprintf(store[1 + k], 1200, "%s=%s", b->vary[k].key, b->vary[k].values[r->value[k]]);
        sets[n++] = store[1 + k];
    }
    return n;
}

/* ---------------------------------------------------------------- resume */

static unsigned long long fnv(unsigned long long h, const void *p, size_t n) {
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) { h ^= c[i]; h *= 1099511628211ULL; }
    return h;
}

/* File fingerprint: FNV-1a style over 8-byte little-endian words, each multiply followed by an
 * xor-shift that folds the high bytes of a word back into the low bits; bytes are carried across
 * reads, so the result does not depend on how the file arrives in chunks. */
typedef struct fp_hash { unsigned long long h; unsigned char tail[8]; size_t nt; } fp_hash;

static void fp_word(fp_hash *f, const unsigned char *c) {
    unsigned long long w = 0;
    for (int k = 7; k >= 0; k--) w = (w << 8) | c[k];
    f->h ^= w;
    f->h *= 1099511628211ULL;
    f->h ^= f->h >> 32;
}

static void fp_add(fp_hash *f, const unsigned char *c, size_t n) {
    while (n > 0 && f->nt > 0 && f->nt < 8) { f->tail[f->nt++] = *c++; n--; }
    if (f->nt == 8) { fp_word(f, f->tail); f->nt = 0; }
    for (; n >= 8; c += 8, n -= 8) fp_word(f, c);
    while (n > 0) { f->tail[f->nt++] = *c++; n--; }
}

static unsigned long long hash_file(unsigned long long h, const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return fnv(h, "missing", 7);
    unsigned char buf[65536];
    fp_hash fp = { h, { 0 }, 0 };
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0) fp_add(&fp, buf, n);
    fclose(f);
    return fnv(fp.h, fp.tail, fp.nt);
}

/* Hash of everything a run reads: its files (scenario, vehicle, suspension, tyres, road and steering
 * CSVs), its --set list and the program version. */
static unsigned long long inputs_hash(const batch *b, const run_item *r) {
    const char *sets[MAX_SETS + MAX_VARY + 1];
    char store[MAX_VARY + 1][1200];
    int n = run_sets(b, r, sets, store);
    unsigned long long h = fnv(1469598103934665603ULL, IH_VERSION, strlen(IH_VERSION));
    for (int i = 0; i < n; i++) h = fnv(h, sets[i], strlen(sets[i]) + 1);
    h = hash_file(h, b->scen[r->scen]);
    ih_scenario_def s;
    ih_vehicle_def v;
    if (ih_scenario_load(b->scen[r->scen], sets, n, &s) != IH_OK) return h;
    h = hash_file(hash_file(h, s.vehicle_path), s.suspension_path);
    h = hash_file(hash_file(h, s.road.csv_path), s.steer.csv_path);
    if (ih_vehicle_load(s.vehicle_path, sets, n, &v) == IH_OK)
        h = hash_file(hash_file(h, v.axle[0].tyre_file), v.axle[1].tyre_file);
    return h;
}

static unsigned long long outputs_hash(const char *dir) {
    char p[1300];
    snprintf(p, sizeof p, "%s/summary.json", dir);
    unsigned long long h = hash_file(1469598103934665603ULL, p);
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    return hash_file(h, p);
}

static int up_to_date(const batch *b, const run_item *r) {
    char p[1300];
    snprintf(p, sizeof p, "%s/.inputs", r->dir);
    FILE *f = fopen(p, "r");
    if (!f) return 0;
    unsigned long long hi = 0, ho = 0;
    int ok = fscanf(f, "%llx %llx", &hi, &ho) == 2;
    fclose(f);
    return ok && hi == inputs_hash(b, r) && ho == outputs_hash(r->dir);
}

static void record_inputs(const batch *b, const run_item *r) {
    io_file o;
    if (io_open(&o, r->dir, ".inputs") != 0) return;
    fprintf(o.f, "%016llx %016llx\n", inputs_hash(b, r), outputs_hash(r->dir));
    io_commit(&o);
}

/* ---------------------------------------------------------------- running */

/* A run that produced no summary (bad input, crash): record why, in the same JSON layout. */
static void write_failure(const run_item *r, const char *status, const char *msg) {
    if (io_mkdirs(r->dir) != 0) return;
    io_file o;
    if (io_open(&o, r->dir, "summary.json") != 0) return;
    fprintf(o.f, "{\n  \"status\": \"%s\",\n  \"message\": ", status);
    io_json_string(o.f, msg);
    fprintf(o.f, "\n}\n");
    io_commit(&o);
}

static void child(const batch *b, const run_item *r, const sigset_t *old) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    io_remove_temps_on_signal();
    sigprocmask(SIG_SETMASK, old, NULL); /* signals were blocked across the fork */
    const char *sets[MAX_SETS + MAX_VARY + 1];
    char store[MAX_VARY + 1][1200];
    ih_run_def d = ih_run_default_def();
    d.scenario_path = b->scen[r->scen];
    d.overrides = sets;
    d.noverride = run_sets(b, r, sets, store);
    d.outdir = r->dir;
    d.tags = r->tags;
    ih_summary m;
    ih_status st = ih_run(&d, &m);
    if (st == IH_ERR_INPUT || st == IH_ERR_IO) write_failure(r, st == IH_ERR_INPUT ? "bad_input" : "io_error", ih_last_error());
    if (st == IH_OK) record_inputs(b, r);
    fflush(NULL);
    _exit((int)st);
}

/* Remove what a killed run left under temporary names. */
static void clean_tmp(const char *dir) {
    char pat[1300];
    snprintf(pat, sizeof pat, "%s/.*.tmp.*", dir);
    glob_t g;
    if (glob(pat, 0, NULL, &g) == 0)
        for (size_t i = 0; i < g.gl_pathc; i++) remove(g.gl_pathv[i]);
    globfree(&g);
}

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void progress(int done, int total, double t0) {
    if (!isatty(2)) return;
    double el = now_s() - t0, eta = done ? el / done * (total - done) : 0;
    fprintf(stderr, "\r  batch: %d/%d runs, %.1f s elapsed, ETA %.1f s   ", done, total, el, eta);
    if (done == total) fprintf(stderr, "\n");
}

static void reap(const batch *b, pid_t pid, int status, pid_t *pids, int *running) {
    for (int i = 0; i < b->nruns; i++) {
        if (pids[i] != pid) continue;
        pids[i] = 0;
        (*running)--;
        if (WIFSIGNALED(status) && !interrupted) {
            char msg[128];
            snprintf(msg, sizeof msg, "the run crashed with signal %d", WTERMSIG(status));
            write_failure(&b->runs[i], "crash", msg);
        }
        clean_tmp(b->runs[i].dir);
        return;
    }
}

static int execute(batch *b) {
    pid_t *pids = calloc((size_t)b->nruns, sizeof *pids);
    if (!pids) return -1;
    g_pids = pids;
    g_npids = b->nruns;
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fflush(NULL);
    int next = 0, running = 0, done = 0;
    double t0 = now_s();
    while ((next < b->nruns && !interrupted) || running > 0) {
        while (next < b->nruns && running < b->jobs && !interrupted) {
            run_item *r = &b->runs[next];
            if (b->resume && up_to_date(b, r)) { next++; done++; progress(done, b->nruns, t0); continue; }
            if (io_mkdirs(r->dir) != 0) { fprintf(stderr, "ihsim: %s\n", ih_last_error()); next++; continue; }
            sigprocmask(SIG_BLOCK, &block, &old); /* a signal now waits until the pid is recorded */
            pid_t pid = fork();
            if (pid == 0) child(b, r, &old);
            if (pid > 0) { pids[next++] = pid; running++; }
            sigprocmask(SIG_SETMASK, &old, NULL);
            if (pid < 0) { fprintf(stderr, "ihsim: batch: fork failed: %s\n", strerror(errno)); break; }
        }
        if (running == 0) break;
        int status;
        pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0 && errno == EINTR) continue; /* the handler has told the workers to stop */
        if (pid < 0) break;
        reap(b, pid, status, pids, &running);
        progress(++done, b->nruns, t0);
    }
    g_npids = 0;
    g_pids = NULL;
    free(pids);
    return interrupted ? -1 : 0;
}

/* ---------------------------------------------------------------- tables */

typedef struct row { char status[32], message[512], scenario[64], suspension[64]; double v[MAX_KEYS]; int has[MAX_KEYS]; } row;
typedef struct table { char key[MAX_KEYS][64]; int nkey; row *rows; } table;

static int key_index(table *t, const char *k, int add) {
    for (int i = 0; i < t->nkey; i++)
        if (!strcmp(t->key[i], k)) return i;
    if (!add || t->nkey == MAX_KEYS) return -1;
    snprintf(t->key[t->nkey], sizeof t->key[0], "%.63s", k);
    return t->nkey++;
}

/* Top-level scalar entries of a summary.json written by ihsim (one key per line at indent 2). */
static void read_summary(table *t, row *w, const char *dir) {
    char path[1300], line[8192];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    snprintf(w->status, sizeof w->status, "missing");
    FILE *f = fopen(path, "r");
    if (!f) return;
    int skip = 0;
    while (fgets(line, sizeof line, f)) {
        if (skip) { if (!strncmp(line, "  ]", 3)) skip = 0; continue; }
        if (strncmp(line, "  \"", 3) != 0) continue;
        char *k = line + 3, *q = strchr(k, '"');
        if (!q || q[1] != ':') continue;
        *q = '\0';
        char *v = q + 2;
        while (*v == ' ') v++;
        if (*v == '[') { if (!strchr(v, ']')) skip = 1; continue; }
        if (*v == '{') continue;
        v[strcspn(v, "\n")] = '\0';
        size_t n = strlen(v);
        if (n && v[n - 1] == ',') v[--n] = '\0';
        if (*v == '"') {
            v++;
            if (n >= 2) v[n - 2] = '\0';
            if (!strcmp(k, "status")) snprintf(w->status, sizeof w->status, "%s", v);
            else if (!strcmp(k, "message")) snprintf(w->message, sizeof w->message, "%s", v);
            else if (!strcmp(k, "scenario")) snprintf(w->scenario, sizeof w->scenario, "%s", v);
            else if (!strcmp(k, "suspension")) snprintf(w->suspension, sizeof w->suspension, "%s", v);
            continue;
        }
        int i = key_index(t, k, 1);
        if (i < 0) continue;
        w->has[i] = strcmp(v, "null") != 0;
        w->v[i] = !strcmp(v, "true") ? 1.0 : (!strcmp(v, "false") ? 0.0 : strtod(v, NULL));
    }
    fclose(f);
}

static void csv_field(FILE *f, const char *s) {
    if (!strpbrk(s, ",\"\n")) { fputs(s, f); return; }
    fputc('"', f);
    for (; *s; s++) { if (*s == '"') fputc('"', f); fputc(*s, f); }
    fputc('"', f);
}

static int write_csv(const batch *b, const table *t) {
    io_file o;
    if (io_open(&o, b->outdir, "summary.csv") != 0) return -1;
    fprintf(o.f, "scenario,suspension");
    for (int k = 0; k < b->nvary; k++) fprintf(o.f, ",%s", b->vary[k].key);
    fprintf(o.f, ",status,message");
    for (int i = 0; i < t->nkey; i++) fprintf(o.f, ",%s", t->key[i]);
    fprintf(o.f, "\n");
    for (int r = 0; r < b->nruns; r++) {
        const run_item *it = &b->runs[r];
        const row *w = &t->rows[r];
        char s[128], p[128];
        stem(b->scen[it->scen], s, sizeof s);
        if (it->susp >= 0) stem(b->susp[it->susp], p, sizeof p);
        else snprintf(p, sizeof p, "%s", w->suspension);
        fprintf(o.f, "%s,%s", s, p);
        for (int k = 0; k < b->nvary; k++) fprintf(o.f, ",%s", b->vary[k].values[it->value[k]]);
        fprintf(o.f, ",%s,", w->status);
        csv_field(o.f, w->message);
        for (int i = 0; i < t->nkey; i++)
            if (w->has[i]) fprintf(o.f, ",%.9g", w->v[i]);
            else fprintf(o.f, ",");
        fprintf(o.f, "\n");
    }
    return io_commit(&o);
}

/* The headline metrics of the Markdown tables; +1 higher is better, -1 lower is better, 0 neither. */
static const struct { const char *key; int better; } md_metrics[] = {
    { "az_wk_rms_mps2", -1 }, { "az_rms_mps2", -1 }, { "az_max_mps2", -1 }, { "roll_max_deg", -1 }, { "pitch_max_deg", -1 },
    { "defl_max_m", -1 }, { "fz_min_N", +1 }, { "ltr_max", -1 }, { "ay_max_mps2", 0 }, { "yaw_rate_max_dps", 0 },
    { "lift_time_s", -1 }, { "stopping_distance_m", -1 }, { "mean_decel_mps2", +1 }, { "realtime_factor", +1 },
};

static void md_scenario(FILE *f, const batch *b, table *t, int sc) {
    char s[128];
    stem(b->scen[sc], s, sizeof s);
    int cols[32], nc = 0, base = -1;
    for (size_t m = 0; m < sizeof md_metrics / sizeof md_metrics[0]; m++) {
        int i = key_index(t, md_metrics[m].key, 0);
        int any = 0;
        for (int r = 0; r < b->nruns && i >= 0; r++) any |= b->runs[r].scen == sc && t->rows[r].has[i];
        if (any) cols[nc++] = (int)m;
    }
    for (int r = 0; r < b->nruns; r++)
        if (b->runs[r].scen == sc && base < 0 && (!b->baseline || !strcmp(t->rows[r].suspension, b->baseline))) base = r;
    fprintf(f, "## %s\n\nRelative to %s.", s, base >= 0 ? t->rows[base].suspension : "(no baseline)");
    fprintf(f, " Best value per column in **bold**.\n\n| run | status |");
    for (int c = 0; c < nc; c++) fprintf(f, " %s |", md_metrics[cols[c]].key);
    fprintf(f, "\n|---|---|");
    for (int c = 0; c < nc; c++) fprintf(f, "---|");
    fprintf(f, "\n");
    for (int r = 0; r < b->nruns; r++) {
        if (b->runs[r].scen != sc) continue;
        const char *name = strrchr(b->runs[r].dir, '/');
        fprintf(f, "| %s | %s |", name ? name + 1 : b->runs[r].dir, t->rows[r].status);
        for (int c = 0; c < nc; c++) {
            int i = key_index(t, md_metrics[cols[c]].key, 0), better = md_metrics[cols[c]].better;
            if (!t->rows[r].has[i]) { fprintf(f, " - |"); continue; }
            double v = t->rows[r].v[i];
            int best = better != 0;
            for (int q = 0; q < b->nruns && best; q++)
                if (b->runs[q].scen == sc && t->rows[q].has[i] && !strcmp(t->rows[q].status, "ok") &&
                    better * (t->rows[q].v[i] - v) > 1e-12 * fabs(v))
                    best = 0;
            fprintf(f, " %s%.4g", best ? "**" : "", v);
            if (base >= 0 && base != r && t->rows[base].has[i] && t->rows[base].v[i] != 0)
                fprintf(f, " (%+.0f%%)", 100.0 * (v / t->rows[base].v[i] - 1.0));
            fprintf(f, "%s |", best ? "**" : "");
        }
        fprintf(f, "\n");
    }
    fprintf(f, "\n");
}

static int write_md(const batch *b, table *t) {
    io_file o;
    if (io_open(&o, b->outdir, "summary.md") != 0) return -1;
    fprintf(o.f, "# ihsim batch: %d runs\n\n", b->nruns);
    for (int sc = 0; sc < b->nscen; sc++) md_scenario(o.f, b, t, sc);
    return io_commit(&o);
}

/* Rebuild the tables from the run folders; the number of runs that did not end "ok". */
static int summarise(const batch *b) {
    static table t;
    memset(&t, 0, sizeof t);
    t.rows = calloc((size_t)b->nruns, sizeof *t.rows);
    if (!t.rows) return -1;
    for (int r = 0; r < b->nruns; r++) read_summary(&t, &t.rows[r], b->runs[r].dir);
    int bad = 0;
    for (int r = 0; r < b->nruns; r++) bad += strcmp(t.rows[r].status, "ok") != 0;
    if (io_mkdirs(b->outdir) != 0 || write_csv(b, &t) != 0 || write_md(b, &t) != 0) {
        fprintf(stderr, "ihsim: %s\n", ih_last_error());
        free(t.rows);
        return -1;
    }
    int missing = 0;
    for (int r = 0; r < b->nruns; r++) {
        if (!strcmp(t.rows[r].status, "missing")) { missing++; continue; }
        if (strcmp(t.rows[r].status, "ok") != 0)
            fprintf(stderr, "  %s: %s %s\n", b->runs[r].dir, t.rows[r].status, t.rows[r].message);
    }
    if (missing) fprintf(stderr, "  %d runs have no results yet (missing)\n", missing);
    free(t.rows);
    return bad;
}

/* ---------------------------------------------------------------- command */

static void list_commands(const batch *b) {
    for (int r = 0; r < b->nruns; r++) {
        const run_item *it = &b->runs[r];
        const char *sets[MAX_SETS + MAX_VARY + 1];
        char store[MAX_VARY + 1][1200];
        int n = run_sets(b, it, sets, store);
        printf("%s run '%s' -o '%s'", b->self, b->scen[it->scen], it->dir);
        for (int i = 0; i < n; i++) printf(" --set '%s'", sets[i]);
        char tags[1024];
        snprintf(tags, sizeof tags, "%s", it->tags);
        char *save = NULL;
        for (char *kv = strtok_r(tags, ";", &save); kv; kv = strtok_r(NULL, ";", &save)) printf(" --tag '%s'", kv);
        printf("\n");
    }
}

static int parse(batch *b, int argc, char **argv) {
    b->outdir = "out/batch";
    long nc = sysconf(_SC_NPROCESSORS_ONLN);
    b->jobs = nc > 0 ? (int)nc : 1;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        if (!strcmp(a, "--suspensions") && more) { if (expand(argv[++i], b->susp, &b->nsusp)) return -1; }
        else if (!strcmp(a, "--scenarios") && more) { if (expand(argv[++i], b->scen, &b->nscen)) return -1; }
        else if (!strcmp(a, "--set") && more && b->nset < MAX_SETS) b->sets[b->nset++] = argv[++i];
        else if (!strcmp(a, "--vary") && more) { if (parse_vary(b, argv[++i])) return -1; }
        else if (!strcmp(a, "-j") && more) {
            char *end;
            b->jobs = (int)strtol(argv[++i], &end, 10);
            if (*end) b->jobs = 0;
        }
        else if (!strcmp(a, "-o") && more) b->outdir = argv[++i];
        else if (!strcmp(a, "--baseline") && more) b->baseline = argv[++i];
        else if (!strcmp(a, "--resume")) b->resume = 1;
        else if (!strcmp(a, "--list")) b->list = 1;
        else if (!strcmp(a, "--merge")) b->merge = 1;
        else if (!strcmp(a, "--shard") && more) {
            if (sscanf(argv[++i], "%d/%d", &b->shard_k, &b->shard_n) != 2 || b->shard_n < 1 || b->shard_k < 1 ||
                b->shard_k > b->shard_n) {
                fprintf(stderr, "ihsim: batch: --shard K/N with 1 <= K <= N\n");
                return -1;
            }
        } else { fprintf(stderr, "ihsim: batch: unknown option '%s' (or its value is missing)\n", a); return -1; }
    }
    if (b->nscen == 0) { fprintf(stderr, "ihsim: batch needs --scenarios\n"); return -1; }
    if (b->jobs < 1 || b->jobs > 256) { fprintf(stderr, "ihsim: batch: -j takes 1..256 workers\n"); return -1; }
    if (b->baseline) {
        int found = 0;
        for (int i = 0; i < b->nsusp; i++) {
            char st[128];
            stem(b->susp[i], st, sizeof st);
            found |= !strcmp(st, b->baseline);
        }
        if (!found) { fprintf(stderr, "ihsim: batch: --baseline %s is none of the --suspensions\n", b->baseline); return -1; }
    }
    return 0;
}

int cmd_batch(int argc, char **argv, const char *self) {
    static batch b;
    memset(&b, 0, sizeof b);
    b.self = self;
    if (parse(&b, argc, argv) != 0 || plan(&b) != 0) return 2;
    if (b.list) { list_commands(&b); return 0; }
    if (!b.merge) {
        fprintf(stderr, "batch: %d runs (%d scenarios x %d suspensions", b.nruns, b.nscen, b.nsusp ? b.nsusp : 1);
        for (int k = 0; k < b.nvary; k++) fprintf(stderr, " x %d %s", b.vary[k].nvalues, b.vary[k].key);
        fprintf(stderr, "%s), %d workers, into %s/\n", b.shard_n ? ", this shard" : "", b.jobs, b.outdir);
        if (execute(&b) != 0) {
            summarise(&b);
            fprintf(stderr, "ihsim: batch interrupted: finished runs are kept; rerun with --resume to continue\n");
            return 130;
        }
    }
    int bad = summarise(&b);
    if (bad < 0) return 3;
    printf("%s/summary.csv, %s/summary.md: %d runs, %d not ok\n", b.outdir, b.outdir, b.nruns, bad);
    return bad ? 1 : 0;
}
