/* `ihsim batch --critical-speed LO:HI`: each run of a batch plan becomes a bisection of the
 * scenario's entrance speed for the lowest speed that meets a criterion (two-wheel lift, lift by
 * lift_height_m, rollover). critical.c parses and bounds the options; the library's
 * ih_critical_study decides the runs, round by round, reads the run folders and writes
 * OUTDIR/critical.csv and critical.md; cmd_batch.c runs each round on its worker pool. */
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

#endif
