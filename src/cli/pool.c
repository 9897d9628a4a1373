/* The CLI's worker pool (pool.h). Invariants: at most p->jobs workers run; a worker's pid is
 * recorded before any signal can be handled (SIGINT/SIGTERM blocked across the fork), so the
 * handler forwards to every live worker; a worker starts with the default dispositions plus the
 * temp registry's removal (temps.c) and forgets the parent's temporaries, so it removes only its
 * own; every worker is reaped before cli_pool_run returns; results come back through one shared
 * anonymous mapping, a slot per task, read by the parent only after that worker was reaped. */
#include "pool.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include "args.h"

static volatile sig_atomic_t interrupted = 0;
static pid_t *volatile g_pids; /* the running workers (0: a free slot), for the handler */
static volatile int g_npids;

/* Every running worker told to end (kill is async-signal-safe). */
static void forward(pid_t *pids, int n) {
    for (int i = 0; pids && i < n; i++)
        if (pids[i] > 0) kill(pids[i], SIGTERM);
}

/* Stop: no new tasks, and the workers told. */
static void on_signal(int sig) {
    (void)sig;
    interrupted = 1;
    forward(g_pids, g_npids);
}

static void worker(const cli_pool *p, long i, void *slot, const sigset_t *old) {
    signal(SIGALRM, SIG_DFL);
    cli_forget_temps();          /* the parent's open outputs are the parent's to remove */
    cli_remove_temps_on_signal(); /* SIGINT/SIGTERM: this worker's temporaries removed, then it dies of it */
    sigprocmask(SIG_SETMASK, old, NULL);
    int rc = p->work(p->ctx, i, slot);
    fflush(NULL);
    _exit(rc);
}

/* jobs 1 and inline_single: the tasks in this process (no fork, no handler of the pool's). */
static int run_inline(const cli_pool *p) {
    void *res = p->result_size ? malloc(p->result_size) : NULL;
    if (p->result_size && !res) { fprintf(stderr, "ihsim: out of memory\n"); return CLI_POOL_FORK; }
    cli_progress prog;
    if (p->what) cli_progress_start(&prog, p->what, p->unit, p->total);
    long done = 0;
    for (long i = 0; i < p->ntasks; i++) {
        int pre = p->prepare ? p->prepare(p->ctx, i) : 0;
        if (pre == 0) {
            if (res) memset(res, 0, p->result_size);
            int rc = p->work(p->ctx, i, res);
            if (p->done) p->done(p->ctx, i, (rc & 0xff) << 8, res, 0); /* as waitpid reports an exit(rc) */
        }
        if (pre >= 0 && p->what) cli_progress_step(&prog, ++done);
    }
    if (p->what) cli_progress_end(&prog);
    free(res);
    return CLI_POOL_OK;
}

int cli_pool_exit(const char *cmd, int rc) {
    fflush(stdout); /* a signal while this blocks (a full pipe) counts as well */
    if (!interrupted || (rc != 0 && rc != 1)) return rc;
    fprintf(stderr, "ihsim %s: interrupted after its runs: what it wrote is complete and kept\n", cmd);
    return 130;
}

int cli_pool_run(const cli_pool *p) {
    int jobs = p->jobs > 0 ? p->jobs : 1;
    if (jobs == 1 && p->inline_single) return run_inline(p);
    pid_t *pids = calloc((size_t)jobs, sizeof *pids);
    long *task = calloc((size_t)jobs, sizeof *task);
    void *shared = NULL;
    size_t bytes = p->result_size * (size_t)(p->ntasks > 0 ? p->ntasks : 1);
    if (p->result_size && (shared = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0)) == MAP_FAILED)
        shared = NULL;
    if (!pids || !task || (p->result_size && !shared)) {
        fprintf(stderr, "ihsim: out of memory for %d workers\n", jobs);
        free(pids);
        free(task);
        if (shared) munmap(shared, bytes);
        return CLI_POOL_FORK;
    }
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    g_pids = pids;
    g_npids = jobs;
    fflush(NULL);
    cli_progress prog;
    if (p->what) cli_progress_start(&prog, p->what, p->unit, p->total);
    long next = 0, done = 0;
    int running = 0, told = 0, fork_failed = 0;
    while ((next < p->ntasks && !interrupted && !cli_wall_expired) || running > 0) {
        if (cli_wall_expired && !told) { told = 1; forward(pids, jobs); } /* the soft limit: the workers end */
        while (next < p->ntasks && running < jobs && !interrupted && !cli_wall_expired) {
            int pre = p->prepare ? p->prepare(p->ctx, next) : 0;
            if (pre != 0) {
                next++;
                if (pre > 0 && p->what) cli_progress_step(&prog, ++done);
                continue;
            }
            int slot = 0;
            while (pids[slot]) slot++;
            void *res = shared ? (char *)shared + p->result_size * (size_t)next : NULL;
            if (res) memset(res, 0, p->result_size);
            sigprocmask(SIG_BLOCK, &block, &old); /* a signal now waits until the pid is recorded */
            pid_t pid = fork();
            if (pid == 0) worker(p, next, res, &old);
            if (pid > 0) { pids[slot] = pid; task[slot] = next++; running++; }
            sigprocmask(SIG_SETMASK, &old, NULL);
            if (pid < 0) { fprintf(stderr, "ihsim: fork failed: %s\n", strerror(errno)); break; } /* retried when a worker ends */
        }
        if (running == 0) { fork_failed = next < p->ntasks && !interrupted && !cli_wall_expired; break; }
        int status;
        pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0 && errno == EINTR) continue; /* a handler: the loop's conditions say what to do */
        if (pid < 0) break;
        int slot = 0;
        while (slot < jobs && pids[slot] != pid) slot++;
        if (slot == jobs) continue; /* not one of ours */
        pids[slot] = 0;
        running--;
        long i = task[slot];
        /* stopping: the pool itself told its workers to end (a signal forwarded or the wall-clock
         * limit), so a worker dead of SIGTERM is no crash */
        if (p->done) p->done(p->ctx, i, status, shared ? (char *)shared + p->result_size * (size_t)i : NULL, interrupted || told);
        if (p->what) cli_progress_step(&prog, ++done);
    }
    if (p->what) cli_progress_end(&prog);
    g_npids = 0;
    g_pids = NULL;
    free(pids);
    free(task);
    if (shared) munmap(shared, bytes);
    return interrupted ? CLI_POOL_INTERRUPTED : cli_wall_expired ? CLI_POOL_WALL : fork_failed ? CLI_POOL_FORK : CLI_POOL_OK;
}
