/* The CLI's one execution engine (pool.c): the tasks of a study (batch's runs, synth's chunks,
 * sweep's points, --evaluate's runs, --critical-speed's rounds) by index, each in a worker process
 * of its own, at most `jobs` at a time, so a run that crashes or is killed takes only itself down.
 * One signal policy: SIGINT/SIGTERM stop the dispatch, are forwarded (SIGTERM) to the running
 * workers, which remove their registered temporaries (temps.c) and die of it, and every worker is
 * reaped; the soft wall-clock limit (cli_wall_expired) does the same. The handler stays installed
 * once a pool has run, so the command can still write what its finished tasks allow and exit 130.
 * Progress (cli_progress, args.c) is driven from here. */
#ifndef IH_CLI_POOL_H
#define IH_CLI_POOL_H

#include <stddef.h>

enum {
    CLI_POOL_OK = 0,           /* every task dispatched and reaped */
    CLI_POOL_INTERRUPTED = -1, /* SIGINT/SIGTERM (now or in an earlier pool of this process) */
    CLI_POOL_WALL = -2,        /* the soft wall-clock limit (its message is out) */
    CLI_POOL_FORK = -3         /* fork failed with no worker left to wait for (message printed); the rest not run */
};

typedef struct cli_pool {
    int jobs;                  /* workers at a time (>= 1) */
    long ntasks;
    void *ctx;
    /* In the parent, before task i: 0 run it, 1 done already (resume: counted as done), -1 not to
     * run (not counted). NULL: run every task. */
    int (*prepare)(void *ctx, long i);
    /* In the worker: task i; its exit status (0..255). result: its slot of result_size bytes,
     * shared with the parent (NULL when result_size is 0). */
    int (*work)(void *ctx, long i, void *result);
    /* In the parent, after task i's worker ended: status as waitpid gives it, the worker's result
     * slot, stopping 1 when the pool told its workers to end (interrupted, or the wall-clock limit):
     * a worker killed by the forwarded signal is no crash. NULL: nothing to do. */
    void (*done)(void *ctx, long i, int status, const void *result, int stopping);
    size_t result_size;
    const char *what, *unit;   /* progress on stderr (cli_progress): NULL none */
    long total;                /* the progress' total (tasks counted by prepare) */
    int inline_single;         /* 1: with jobs 1, run the tasks in this process, one after the other, under
                                  the process's own signal handling (sweep's default, as it always ran) */
} cli_pool;

/* Run the pool's tasks, dispatched in index order; CLI_POOL_OK or one of the codes above (once
 * interrupted, every later pool of the process returns CLI_POOL_INTERRUPTED at once). */
int cli_pool_run(const cli_pool *p);

/* A command that ran a pool, at its end: stdout flushed, then its exit status, or 130 when
 * SIGINT/SIGTERM came after the pool (the handler stays installed: the signal only set a flag while
 * the command wrote its tables or ranking; what it committed is kept, its temporaries are gone) and
 * the status was 0 or 1. cmd names the command in the message. */
int cli_pool_exit(const char *cmd, int rc);

#endif
