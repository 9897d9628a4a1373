/* The CLI's one execution engine (src/cli/pool.c) through the commands that use it: an interrupted
 * batch stops its running workers at once (the signal forwarded), leaves no temporary and no
 * process behind, and --resume completes it to the bytes of an uninterrupted batch; sweep -j N
 * runs ahead of its search but leaves the folders, traces and sweep.csv of -j 1 (and never touches
 * a folder the search does not take); synth --evaluate, now a C call of batch, writes the tables the
 * batch command it logs writes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"

static const char *bin(void) { return getenv("IHSIM_BIN") ? getenv("IHSIM_BIN") : "build/ihsim"; }

/* 1 if the two files hold the same bytes (both readable). */
static int same_file(const char *a, const char *b) {
    char *x = th_slurp(a), *y = th_slurp(b);
    int same = x && y && !strcmp(x, y);
    free(x);
    free(y);
    return same;
}

/* The list of files under dir (relative, sorted; locks left out) as one string (malloc'd). */
static char *listing(const char *dir) {
    char cmd[4096], out[1400];
    snprintf(out, sizeof out, "%s.list", dir);
    snprintf(cmd, sizeof cmd, "(cd '%s' && find . ! -name .ihsim.lock | LC_ALL=C sort) > '%s'", dir, out);
    if (system(cmd) != 0) return NULL;
    return th_slurp(out);
}

/* Every trace.csv under a has the bytes of the one at the same place under b; their number. */
static int same_traces(const char *a, const char *b, int *differ) {
    char cmd[4096], path[1200];
    snprintf(cmd, sizeof cmd, "cd '%s' && find . -name trace.csv | LC_ALL=C sort", a);
    FILE *f = popen(cmd, "r");
    int n = 0;
    *differ = 0;
    while (f && fgets(path, sizeof path, f)) {
        path[strcspn(path, "\n")] = '\0';
        char pa[2400], pb[2400];
        snprintf(pa, sizeof pa, "%s/%s", a, path);
        snprintf(pb, sizeof pb, "%s/%s", b, path);
        n++;
        if (!same_file(pa, pb)) { (*differ)++; printf("  %s differs\n", path); }
    }
    if (f) pclose(f);
    return n;
}

/* A batch's summary.csv and summary.md in folder a hold the bytes of those in b. */
static void same_tables(const char *a, const char *b) {
    static const char *const tables[] = { "summary.csv", "summary.md" };
    for (int i = 0; i < 2; i++) {
        char pa[700], pb[700];
        snprintf(pa, sizeof pa, "%s/%s", a, tables[i]);
        snprintf(pb, sizeof pb, "%s/%s", b, tables[i]);
        CHECK_MSG(same_file(pa, pb), "%s of %s differs from %s's", tables[i], a, b);
    }
}

/* SIGINT to a batch whose first run is long: exit 130 within a moment (its worker was told, not
 * waited for), no temporary, no worker left; --resume runs what is missing, and the tables and
 * traces are those of the same plan run without interruption. */
void test_pool_batch_interrupt_resume(void) {
    char d[600], ref[600], cmd[4096], err[8192], p[700];
    snprintf(d, sizeof d, "%s", th_tmp("pool_int"));
    snprintf(ref, sizeof ref, "%s", th_tmp("pool_int_ref"));
    const char *plan = "batch --scenarios scenarios/random_road.ini --vary scenario.duration_s=900,1,2,3 "
                       "--set output.step_s=0.1 -j 2";
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s' '%s'; %s %s -o '%s' >/dev/null 2>'%s.err' & pid=$!; i=0; "
             "while [ ! -d '%s/random_road/default__scenario.duration_s=900' ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; "
             "sleep 1; t0=$(date +%%s%%N); kill -INT $pid; wait $pid; rc=$?; t1=$(date +%%s%%N); "
             "echo $rc $(( (t1 - t0) / 1000000 )) > '%s.rc'",
             d, ref, bin(), plan, d, d, d, d);
    CHECK(system(cmd) == 0);
    snprintf(p, sizeof p, "%s.rc", d);
    FILE *f = fopen(p, "r");
    int rc = -1, ms = -1;
    if (f) { CHECK(fscanf(f, "%d %d", &rc, &ms) == 2); fclose(f); }
    printf("  interrupted batch: exit %d, %d ms after SIGINT\n", rc, ms);
    CHECK_MSG(rc == 130, "exit %d", rc);
    CHECK_MSG(ms >= 0 && ms < 1500, "the batch ended %d ms after SIGINT (its 900 s run was waited for: no forwarding?)", ms);
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -name '*.tmp*')\"", d);
    CHECK_MSG(system(cmd) == 0, "temporaries left in %s", d);
    snprintf(cmd, sizeof cmd, "! pgrep -f -- '[-]o %s$' >/dev/null", d); /* [-]: not this shell's own line */
    CHECK_MSG(system(cmd) == 0, "a worker of %s still runs", d);
    snprintf(p, sizeof p, "%s/random_road/default__scenario.duration_s=900/summary.json", d);
    CHECK_MSG(access(p, F_OK) != 0, "the stopped run has a summary");
    snprintf(cmd, sizeof cmd, "%s -o '%s' --resume", plan, d);
    rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0 && strstr(err, "3 runs reused (same inputs), 1 run"), "resume: exit %d, %s", rc, err);
    snprintf(cmd, sizeof cmd, "%s -o '%s'", plan, ref);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    same_tables(d, ref);
    int differ, n = same_traces(ref, d, &differ);
    CHECK_MSG(n == 4 && differ == 0, "%d traces, %d differ", n, differ);
}

/* sweep -j 1 and -j 3 over the same grid: the same folders, sweep.csv, traces and stdout; a folder
 * the search never takes (42.5 km/h: the midpoint -j 3 runs ahead in its third round, for a lift at 45 that does not come) is not run ahead when it exists. */
void test_pool_sweep_jobs(void) {
    char d1[600], d3[600], cmd[4096], err[8192], p[700];
    snprintf(d1, sizeof d1, "%s", th_tmp("pool_sweep1"));
    snprintf(d3, sizeof d3, "%s", th_tmp("pool_sweep3"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s' '%s' && mkdir -p '%s/v042.50' && echo keep > '%s/v042.50/mine'", d1, d3, d3, d3);
    CHECK(system(cmd) == 0);
    const char *args = "sweep scenarios/fishhook.ini --speed 30:70:5 --resolution 0.5";
    char out1[8192] = "", out3[8192] = "";
    for (int j = 1; j <= 3; j += 2) {
        snprintf(cmd, sizeof cmd, "%s -j %d -o '%s'", args, j, j == 1 ? d1 : d3);
        int rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 0, "-j %d: exit %d, %s", j, rc, err);
        char *o = th_slurp(th_tmp("last_stderr.txt.out"));
        snprintf(j == 1 ? out1 : out3, sizeof out1, "%s", o ? o : "");
        free(o);
    }
    printf("  %s", out1);
    char want[8192]; /* -j 1's line, naming -j 3's folder */
    char *at = strstr(out1, d1);
    if (at) snprintf(want, sizeof want, "%.*s%s%s", (int)(at - out1), out1, d3, at + strlen(d1));
    CHECK_MSG(at && strstr(out1, "critical speed") && !strcmp(want, out3), "-j 3 printed %s", out3);
    snprintf(p, sizeof p, "%s/v042.50/mine", d3);
    char *mine = th_slurp(p);
    CHECK_MSG(mine && !strcmp(mine, "keep\n"), "the existing folder v042.50 was touched");
    free(mine);
    snprintf(cmd, sizeof cmd, "rm -rf '%s/v042.50'", d3);
    CHECK(system(cmd) == 0);
    char *l1 = listing(d1), *l3 = listing(d3);
    CHECK_MSG(l1 && l3 && !strcmp(l1, l3), "the folders differ:\n%s\nvs\n%s", l1 ? l1 : "", l3 ? l3 : "");
    free(l1);
    free(l3);
    char a[700], b[700];
    snprintf(a, sizeof a, "%s/sweep.csv", d1);
    snprintf(b, sizeof b, "%s/sweep.csv", d3);
    CHECK(same_file(a, b));
    int differ, n = same_traces(d1, d3, &differ);
    printf("  %d runs, %d traces differ\n", n, differ);
    CHECK(n >= 5 && differ == 0);
}

/* synth --evaluate runs batch as a C call: its tables are the bytes the batch command it logs
 * writes (run here as a command into another folder). */
void test_pool_evaluate_is_batch(void) {
    char d[600], other[600], cmd[16384], err[16384];
    snprintf(d, sizeof d, "%s", th_tmp("pool_eval"));
    snprintf(other, sizeof other, "%s", th_tmp("pool_eval_batch"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s' '%s'", d, other);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 2 --top 1 -j 2 -o '%s'", d);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "synth --evaluate scenarios/bump.ini --top 1 -j 2 -o '%s'", d);
    int rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0, "exit %d, %s", rc, err);
    char *line = strstr(err, "synth: ihsim batch ");
    CHECK(line != NULL);
    if (!line) return;
    line += strlen("synth: ihsim ");
    line[strcspn(line, "\n")] = '\0';
    char *o = strstr(line, " -o ");
    CHECK(o != NULL);
    if (!o) return;
    *o = '\0';
    snprintf(cmd, sizeof cmd, "%s -o '%s'", line, other);
    rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0, "the logged batch: exit %d, %s", rc, err);
    char ev[700];
    snprintf(ev, sizeof ev, "%s/evaluate", d);
    same_tables(ev, other);
    int differ, n = same_traces(other, ev, &differ);
    printf("  --evaluate: %d runs, %d traces differ from the logged batch's\n", n, differ);
    CHECK(n == 27 && differ == 0);
}

/* The number of summary.json files under dir that record a crash (grep's count of files). */
static int crash_records(const char *dir) {
    char cmd[4096], out[1400];
    snprintf(out, sizeof out, "%s.crashes", dir);
    snprintf(cmd, sizeof cmd, "grep -rl --include=summary.json '\"crash\"' '%s' 2>/dev/null | wc -l > '%s'", dir, out);
    if (system(cmd) != 0) return -1;
    char *s = th_slurp(out);
    int n = s ? atoi(s) : -1;
    free(s);
    return n;
}

/* synth --evaluate under --max-wall-s with -j 2: the limit stops the running workers (SIGTERM
 * forwarded by the pool), and a worker the pool itself stopped is no crash: exit 1, "stopped,
 * nothing written", no summary.json saying "crash", no temporary. */
void test_pool_evaluate_wall_no_crash(void) {
    char d[600], cmd[4096], err[16384], ev[700];
    snprintf(d, sizeof d, "%s", th_fresh_tmp("pool_eval_wall"));
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 2 --top 1 -j 2 -o '%s'", d);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "synth --evaluate scenarios/random_road.ini --top 1 -j 2 --max-wall-s 1.0 -o '%s'", d);
    int rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 1 && strstr(err, "stopped, nothing written"), "exit %d, %s", rc, err);
    snprintf(ev, sizeof ev, "%s/evaluate", d);
    int n = crash_records(ev);
    printf("  --evaluate stopped by --max-wall-s: %d runs recorded as crashes\n", n);
    CHECK_MSG(n == 0, "%d runs the wall-clock limit stopped are recorded as crashes", n);
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -name '*.tmp*')\"", d);
    CHECK_MSG(system(cmd) == 0, "temporaries left in %s", d);
}

/* fork failing with no worker left (one process allowed: setpriv to an unprivileged user, then
 * ulimit -u 1): sweep, batch and batch --critical-speed exit 3, the I/O-and-resources code synth
 * gives its chunks not started (not 130, which says interrupted, nor 1, which says runs failed);
 * batch's tables list the runs as missing. Needs root and setpriv, else skipped. */
void test_pool_fork_failure_exit_3(void) {
    if (geteuid() != 0 || system("command -v setpriv >/dev/null 2>&1 && command -v bash >/dev/null 2>&1") != 0) {
        printf("  skipped: needs root, setpriv and bash (to run as nobody with ulimit -u 1)\n");
        return;
    }
    char d[] = "/tmp/ihsim_pool_fork_XXXXXX", cmd[4096], p[700];
    if (!mkdtemp(d)) { CHECK(0); return; }
    snprintf(cmd, sizeof cmd, "chmod 777 '%s'", d);
    CHECK(system(cmd) == 0);
    static const char *const what[] = { "sweep", "batch", "critical" };
    static const char *const args[] = {
        "sweep scenarios/fishhook.ini -j 2 -o %s/sweep",
        "batch --scenarios scenarios/bump.ini --suspensions models/suspensions/U1.ini,models/suspensions/U2.ini -j 2 -o %s/batch",
        "batch --scenarios scenarios/fishhook.ini --suspensions models/suspensions/U1.ini --critical-speed 30:70 -j 2 -o %s/critical" };
    for (int k = 0; k < 3; k++) {
        char a[1024];
        snprintf(a, sizeof a, args[k], d);
        /* LeakSanitizer's exit check needs a thread of its own, which ulimit -u 1 refuses (make asan):
         * the leak check is off for this one process, the rest of the sanitizers stay */
        snprintf(cmd, sizeof cmd, "setpriv --reuid=65534 --regid=65534 --clear-groups bash -c 'ulimit -u 1 || exit 99; "
                 "ASAN_OPTIONS=detect_leaks=0 exec %s %s' >'%s/%s.out' 2>'%s/%s.err'",
                 bin(), a, d, what[k], d, what[k]);
        int st = system(cmd), rc = st == -1 ? -1 : (st >> 8) & 0xff;
        snprintf(p, sizeof p, "%s/%s.err", d, what[k]);
        char *err = th_slurp(p);
        printf("  %s with fork failing: exit %d\n", what[k], rc);
        CHECK_MSG(rc == 3 && err && strstr(err, "fork failed"), "%s: exit %d, %s", what[k], rc, err ? err : "");
        free(err);
    }
    snprintf(p, sizeof p, "%s/batch/summary.csv", d);
    char *csv = th_slurp(p);
    CHECK_MSG(csv && strstr(csv, "missing"), "batch's summary.csv: %s", csv ? csv : "(none)");
    free(csv);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", d);
    CHECK(system(cmd) == 0);
}

/* SIGINT/SIGTERM after the pool (the command writing its tables, or its last line): the pool's
 * handler is still installed and only sets its flag, so the command must look at it: exit 130, its
 * committed outputs complete, no temporary. Deterministic: stdout is a pipe filled beforehand, so
 * the command blocks in its final write (after every table) until the signal comes. */
static void signal_after_pool(const char *name, const char *sig, const char *args, const char *output) {
    char d[600], cmd[8192], p[700];
    snprintf(d, sizeof d, "%s", th_tmp(name));
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s' '%s.fifo' && mkfifo '%s.fifo' && exec 3<>'%s.fifo' && head -c 65536 /dev/zero >&3; "
             "%s %s -o '%s' >&3 2>'%s.err' & pid=$!; i=0; "
             "while [ $i -lt 600 ]; do case \"$(cat /proc/$pid/wchan 2>/dev/null)\" in *pipe_write) break;; esac; sleep 0.05; i=$((i+1)); done; "
             "kill -%s $pid; sleep 0.2; head -c 1000000 <&3 >/dev/null & h=$!; wait $pid; rc=$?; kill $h 2>/dev/null; "
             "echo $rc $i > '%s.rc'",
             d, d, d, d, bin(), args, d, d, sig, d);
    CHECK(system(cmd) == 0);
    snprintf(p, sizeof p, "%s.rc", d);
    FILE *f = fopen(p, "r");
    int rc = -1, waited = -1;
    if (f) { CHECK(fscanf(f, "%d %d", &rc, &waited) == 2); fclose(f); }
    snprintf(p, sizeof p, "%s.err", d);
    char *err = th_slurp(p);
    printf("  %s: SIG%s while it writes its last line: exit %d\n", name, sig, rc);
    CHECK_MSG(waited >= 0, "%s: the script did not run", name);
    if (waited >= 600) /* /proc/PID/wchan unreadable here (hidden by the kernel): after 30 s the command is
                        * long past its tables and blocked on stdout all the same */
        printf("  %s: /proc/PID/wchan never showed pipe_write: signalled after 30 s instead\n", name);
    CHECK_MSG(rc == 130 && err && strstr(err, "interrupted"), "%s: exit %d, %s", name, rc, err ? err : "");
    free(err);
    snprintf(p, sizeof p, "%s/%s", d, output);
    CHECK_MSG(access(p, F_OK) == 0, "%s: %s missing (written before the signal)", name, output);
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -name '*.tmp*')\"", d);
    CHECK_MSG(system(cmd) == 0, "temporaries left in %s", d);
}

void test_pool_signal_after_pool(void) {
    signal_after_pool("pool_late_batch", "INT",
                      "batch --scenarios scenarios/bump.ini --suspensions models/suspensions/U1.ini,models/suspensions/U2.ini -j 2",
                      "summary.md");
    signal_after_pool("pool_late_synth", "TERM", "synth --types BBBB --max-pipes 2 -j 2", "MANIFEST");
}

/* A synth chunk worker killed with SIGKILL (no handler runs: its temporary stays): the parent
 * removes the temporaries of the workers it reaped (as batch's reap does), so none is left under
 * parts/ when synth ends (exit 3: the chunk could not be written; the others are kept). The kill
 * can miss on a loaded machine (the worker picked had just committed its chunk and exited, or
 * ended between pgrep and kill: synth then exits 0, as it did at 5dc1a61 too): such an attempt
 * is made again, at most 5 in all, and the last attempt's exit and messages are checked. */
void test_pool_synth_killed_chunk_temporary(void) {
    char d[600], cmd[4096], p[700];
    snprintf(d, sizeof d, "%s", th_tmp("pool_synth_kill"));
    snprintf(cmd, sizeof cmd,
             "for a in 1 2 3 4 5; do "
             "rm -rf '%s'; %s synth --types AABB --max-pipes 4 -j 2 -o '%s' >/dev/null 2>'%s.err' & pid=$!; i=0; "
             "while [ $i -lt 200 ] && [ -z \"$(find '%s/parts' -name '.chunk_*.tmp*' 2>/dev/null)\" ]; do sleep 0.02; i=$((i+1)); done; "
             "sleep 0.05; w=$(pgrep -P $pid | head -1); [ -n \"$w\" ] && kill -KILL $w 2>/dev/null; wait $pid; r=$?; echo $r > '%s.rc'; "
             "[ $r -ne 0 ] && break; done",
             d, bin(), d, d, d, d);
    CHECK(system(cmd) == 0);
    snprintf(p, sizeof p, "%s.rc", d);
    char *s = th_slurp(p);
    int rc = s ? atoi(s) : -1;
    free(s);
    snprintf(p, sizeof p, "%s.err", d);
    char *err = th_slurp(p);
    printf("  synth with a chunk worker killed: exit %d\n", rc);
    CHECK_MSG(rc == 3 && err && strstr(err, "1 chunks could not be written"), "exit %d, %s", rc, err ? err : "");
    free(err);
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -name '*.tmp*')\"", d);
    CHECK_MSG(system(cmd) == 0, "the killed worker's temporary is left in %s/parts", d);
}

/* A batch worker killed with SIGKILL in the middle of its run: the run is recorded as "crash" (its
 * summary.json says the signal; not "missing"), the batch exits 1 with the other runs ok and no
 * temporary, and --resume runs it again (a crash record holds the plan's fingerprint but no
 * trace.csv in a MANIFEST: not done) to the tables of an uninterrupted batch. */
void test_pool_batch_worker_killed(void) {
    char d[600], cmd[4096], err[8192], p[700];
    snprintf(d, sizeof d, "%s", th_tmp("pool_kill"));
    const char *plan = "batch --scenarios scenarios/random_road.ini --vary scenario.duration_s=900,1,2,3 "
                       "--set output.step_s=0.1 -j 2";
    /* the 900 s run is task 0: its worker is the batch's oldest child */
    snprintf(cmd, sizeof cmd,
             "rm -rf '%s'; %s %s -o '%s' >/dev/null 2>'%s.err' & pid=$!; i=0; "
             "while [ ! -d '%s/random_road/default__scenario.duration_s=900' ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; "
             "sleep 1; w=$(pgrep -o -P $pid); [ -n \"$w\" ] && kill -KILL $w; wait $pid; echo $? > '%s.rc'",
             d, bin(), plan, d, d, d, d);
    CHECK(system(cmd) == 0);
    snprintf(p, sizeof p, "%s.rc", d);
    char *s = th_slurp(p);
    int rc = s ? atoi(s) : -1;
    free(s);
    printf("  batch with its 900 s run's worker killed: exit %d\n", rc);
    CHECK_MSG(rc == 1, "exit %d", rc);
    snprintf(p, sizeof p, "%s/random_road/default__scenario.duration_s=900/summary.json", d);
    char *sum = th_slurp(p);
    CHECK_MSG(sum && strstr(sum, "\"crash\"") && strstr(sum, "signal 9"), "the killed run's summary.json: %s", sum ? sum : "(none)");
    free(sum);
    snprintf(p, sizeof p, "%s/summary.csv", d);
    char *csv = th_slurp(p);
    int crash = 0, ok = 0;
    for (const char *c = csv; c && (c = strstr(c, ",crash,")); c++) crash++;
    for (const char *c = csv; c && (c = strstr(c, ",ok,")); c++) ok++;
    CHECK_MSG(crash == 1 && ok == 3 && !strstr(csv, "missing"), "summary.csv: %d crash, %d ok: %s", crash, ok, csv ? csv : "");
    free(csv);
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -name '*.tmp*')\"", d);
    CHECK_MSG(system(cmd) == 0, "temporaries left in %s", d);
    snprintf(cmd, sizeof cmd, "%s -o '%s' --resume", plan, d);
    rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 0 && strstr(err, "3 runs reused (same inputs), 1 run"), "resume: exit %d, %s", rc, err);
    snprintf(p, sizeof p, "%s/summary.csv", d);
    csv = th_slurp(p);
    ok = 0;
    for (const char *c = csv; c && (c = strstr(c, ",ok,")); c++) ok++;
    CHECK_MSG(ok == 4 && !strstr(csv, ",crash,"), "after --resume, summary.csv: %s", csv ? csv : "");
    free(csv);
}
