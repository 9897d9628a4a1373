/* `ihsim batch --critical-speed LO:HI`: its options and their bounds. The bisections, the rounds'
 * bookkeeping and the tables are the library's (ih_critical_study, src/study/crit_study.c);
 * cmd_batch.c runs each round on its worker pool.
 * Invariants: the bounds are checked before any run starts (a range 0 <= LO < HI <= 360, a
 * resolution below the range and at least IH_BRACKET_MIN_REL of it, at most max_runs runs), each
 * refusal one line naming the option and its valid range, from the library's bounds (ihsim_study.h);
 * a ride scenario is the library's refusal (ih_critical_study_create), before any run. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "critical.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_study.h"

static const char *const crit_names[] = { "lift", "height", "rollover" };

/* ---------------------------------------------------------------- options */

int crit_parse_range(crit_opts *o, const char *arg) {
    char buf[128];
    const char *colon = strchr(arg, ':');
    if (strlen(arg) >= sizeof buf || !colon) goto bad;
    snprintf(buf, sizeof buf, "%.*s", (int)(colon - arg), arg);
    if (ih_parse_double(buf, &o->lo_kmh) || ih_parse_double(colon + 1, &o->hi_kmh)) goto bad;
    if (!(o->lo_kmh >= 0) || !(o->hi_kmh > o->lo_kmh) || !(o->hi_kmh <= 360)) goto bad;
    o->on = 1;
    return 0;
bad:
    return cli_error("batch", "--critical-speed '%.40s': LO:HI in km/h (valid: 0 <= LO < HI <= 360)", arg);
}

int crit_parse_criterion(crit_opts *o, const char *arg) {
    for (int c = 0; c < 3; c++)
        if (!strcmp(arg, crit_names[c])) { o->criterion = (ih_criterion)c; o->criterion_set = 1; return 0; }
    if (!strcmp(arg, "load")) { o->criterion = IH_CRITERION_LIFT; o->criterion_set = 1; return 0; } /* sweep's name */
    return cli_error("batch", "--criterion '%.40s' (valid: lift, height, rollover)", arg);
}

int crit_parse_resolution(crit_opts *o, const char *arg) {
    if (ih_parse_double(arg, &o->res_kmh) || !(o->res_kmh >= IH_CRITICAL_STUDY_MIN_RES_KMH) || !isfinite(o->res_kmh))
        return cli_error("batch", "--resolution '%.40s': a speed in km/h (valid: a finite number >= %g; the runs' speeds "
                         "are named to 4 decimals)", arg, IH_CRITICAL_STUDY_MIN_RES_KMH);
    o->res_set = 1;
    return 0;
}

/* LO, HI, and the halvings from HI - LO down to the resolution (ih_bracket's bound; 2 for bounds it
 * refuses, which crit_check refuses before it counts). */
int crit_runs_per_item(const crit_opts *o) {
    ih_bracket b;
    return ih_bracket_init(&b, o->lo_kmh, o->hi_kmh, 0, o->res_kmh) == IH_OK ? ih_bracket_max_runs(&b) : 2;
}

int crit_check(const crit_opts *o, long long items, long long max_runs) {
    if (!o->on) {
        if (o->criterion_set || o->res_set) return cli_error("batch", "--criterion and --resolution need --critical-speed LO:HI");
        return 0;
    }
    double range = o->hi_kmh - o->lo_kmh;
    if (!(o->res_kmh < range)) /* one bracket, LO and HI only: no bisection at all */
        return cli_error("batch", "--resolution %g km/h (valid: %g <= resolution < HI - LO = %g km/h of --critical-speed %g:%g)", o->res_kmh,
                         fmax(IH_CRITICAL_STUDY_MIN_RES_KMH, IH_BRACKET_MIN_REL * range), range, o->lo_kmh, o->hi_kmh);
    if (o->res_kmh < IH_BRACKET_MIN_REL * range)
        return cli_error("batch", "--resolution %g km/h (valid: at least %g of the --critical-speed range, %g km/h)", o->res_kmh,
                         IH_BRACKET_MIN_REL, IH_BRACKET_MIN_REL * range);
    long long runs = items * crit_runs_per_item(o);
    if (runs > max_runs)
        return cli_error("batch", "--critical-speed: %lld bisections of up to %d runs are %lld runs (valid: at most %lld): "
                         "fewer files or values, or a coarser --resolution", items, crit_runs_per_item(o), runs, max_runs);
    return 0;
}
