/* `ihsim batch --critical-speed LO:HI`: each run of a batch plan becomes a bisection of the
 * scenario's entrance speed for the lowest speed that meets a criterion (two-wheel lift, lift by
 * lift_height_m, rollover). critical.c decides the runs, round by round; cmd_batch.c runs each
 * round on its worker pool (crit_round_fn) and critical.c reads the run folders and writes
 * OUTDIR/critical.csv and critical.md. */
#ifndef IH_CLI_CRITICAL_H
#define IH_CLI_CRITICAL_H

/* --resolution at least this (km/h): the runs' speeds are named "%.4f" (the folder, --set), so the
 * last midpoints (res/2 from the bracket's ends) stay more than the rounding (5e-5) apart */
#define CRIT_MIN_RES_KMH 1e-3
#define CRIT_MIN_REL 1e-9 /* --resolution at least this fraction of HI - LO: at most 30 halvings */

typedef enum { CRIT_LIFT, CRIT_HEIGHT, CRIT_ROLLOVER } crit_criterion;

typedef struct crit_opts {
    int on;                    /* --critical-speed given */
    double lo_kmh, hi_kmh, res_kmh;
    crit_criterion criterion;
    int criterion_set, res_set;
    const char *baseline;      /* batch's --baseline: the run differences refer to (NULL: the first) */
} crit_opts;

/* One run of a round: the plan's run (item) at a speed, with the amplitude found by that run's
 * first (SIS) run. cmd_batch.c fills dir (allocated) and fingerprint. */
typedef struct crit_run {
    int item;
    char speed_set[64], amp_set[64]; /* --set scenario.speed_kmh=..., steer.amplitude_deg=... ("" none) */
    char suffix[64];                 /* the run folder's name after the item's: __scenario.speed_kmh=V */
    char *dir;
    char fingerprint[20];
    int exit_status;
} crit_run;

/* Run (execute 1) or only name (0: --merge) the n runs; 0, -1 when interrupted or out of memory, -3
 * when fork failed (its message printed). */
typedef int (*crit_round_fn)(void *ctx, crit_run *runs, int n, int execute);

typedef struct crit_plan {
    void *ctx;
    crit_round_fn round;
    int nitems;
    const char *const *item_scenario;  /* the scenario name (its folder) of each item */
    const char *const *item_run;       /* the run name of each item (as summary.md prints it) */
    const char *const *item_scenario_file;
    const char *outdir;
    int execute;                       /* 0: --merge (read the folders only) */
    int write_tables;                  /* 0: a shard (the tables are --merge's) */
} crit_plan;

/* Option handlers (0, or -1 after a one-line message). */
int crit_parse_range(crit_opts *o, const char *arg);
int crit_parse_criterion(crit_opts *o, const char *arg);
int crit_parse_resolution(crit_opts *o, const char *arg);
/* The bounds: --criterion/--resolution need --critical-speed; resolution >= CRIT_MIN_REL of the
 * range; the plan (items x runs per bisection) at most max_runs. 0, or -1 after a message. */
int crit_check(const crit_opts *o, long long items, long long max_runs);
/* The runs one bisection takes at most: LO, HI and the halvings down to the resolution. */
int crit_runs_per_item(const crit_opts *o);
/* A scenario that has no entrance speed to find (a ride scenario) is refused: 0, or -1. */
int crit_check_scenario(const char *path, const char *const *sets, int nset);
/* The columns of critical.md (keys of critical.csv; ihsim report shows the same), the speeds'
 * noise floor the resolution; their number (at most max). */
struct tab_metric;
int crit_columns(struct tab_metric *out, int max, double res_kmh);
/* The critical speed's cell of a bisection that ended with status: "below LO" (met at LO), "above
 * HI" (not met up to HI), else NULL (the number, or "-" without one). */
const char *crit_note(const char *status);
/* Every bisection to its end; the exit status (0 all found, 1 some not, 3 I/O, 130 interrupted). */
int crit_execute(const crit_opts *o, const crit_plan *p);

#endif
