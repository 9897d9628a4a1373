/* `ihsim batch --critical-speed LO:HI`: each run of a batch plan becomes a bisection of the
 * scenario's entrance speed for the lowest speed that meets a criterion (two-wheel lift, lift by
 * lift_height_m, rollover). critical.c parses and bounds the options; the library's
 * ih_critical_study decides the runs, round by round, reads the run folders and writes
 * OUTDIR/critical.csv and critical.md; cmd_batch.c runs each round on its worker pool. */
#ifndef IH_CLI_CRITICAL_H
#define IH_CLI_CRITICAL_H

#include "ihsim/ihsim_study.h"

typedef struct crit_opts {
    int on;                    /* --critical-speed given */
    double lo_kmh, hi_kmh, res_kmh;
    ih_criterion criterion;
    int criterion_set, res_set;
    const char *baseline;      /* batch's --baseline: the run differences refer to (NULL: the first) */
} crit_opts;

/* Option handlers (0, or -1 after a one-line message). */
int crit_parse_range(crit_opts *o, const char *arg);
int crit_parse_criterion(crit_opts *o, const char *arg);
int crit_parse_resolution(crit_opts *o, const char *arg);
/* The bounds: --criterion/--resolution need --critical-speed; resolution >= IH_BRACKET_MIN_REL of the
 * range; the plan (items x runs per bisection) at most max_runs. 0, or -1 after a message. */
int crit_check(const crit_opts *o, long long items, long long max_runs);
/* The runs one bisection takes at most: LO, HI and the halvings down to the resolution. */
int crit_runs_per_item(const crit_opts *o);

#endif
