/* `ihsim run`: one scenario, trace and summary into a run folder (default out/SCENARIO_STEM/).
 * Invariant: a run that started prints its console summary with the end reason, also when the
 * solver failed; a run that did not start (bad input, a failed SIS pre-run) prints only the error;
 * every --tag is KEY=VALUE without ';' (the separator), kept whole however long. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "ihsim/ihsim.h"

#define MAX_SETS 64

static const char usage_run[] =
    "usage: ihsim run SCENARIO [-o OUTDIR] [--set section.key=value]... [--tag key=value]... [--keep-sis] [-v]\n"
    "  Trim, integrate, and write OUTDIR/trace.csv and OUTDIR/summary.json (replaced together, or not at all).\n"
    "  -o, --out OUTDIR     run folder (default out/SCENARIO_STEM)\n"
    "  --set K=V            change any key of the scenario, vehicle or suspension file (repeatable)\n"
    "  --tag K=V            copied into summary.json \"tags\" (repeatable)\n"
    "  --keep-sis           fishhook without amplitude_deg: keep the SIS pre-run's files in OUTDIR/sis/\n"
    "  -v, --verbose        phase timings and CVODE's statistics on stderr\n"
    "  -h, --help           this text\n"
    "exit: 0 ok, 1 solver failure (trace kept up to it), 2 bad input, 3 I/O error\n";

typedef struct run_args {
    const char *outdir;
    const char *sets[MAX_SETS];
    int nset, verbose, keep_sis;
    char *tags; /* "k=v;k=v", allocated: as long as the tags a batch gives */
} run_args;

enum { OPT_SET = 1000, OPT_TAG, OPT_KEEP_SIS };

/* --tag K=V appended to the tags: K not empty, no ';' (it separates the tags). 0 or -1. */
static int add_tag(run_args *a, const char *arg) {
    char eb[IH_ECHO_LEN];
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg || strchr(arg, ';'))
        return cli_error("run", "--tag '%s' (valid: KEY=VALUE, KEY not empty, no ';' in either)", ih_echo(arg, eb, sizeof eb));
    size_t n = a->tags ? strlen(a->tags) : 0;
    char *t = realloc(a->tags, n + strlen(arg) + 2);
    if (!t) return cli_error("run", "out of memory");
    snprintf(t + n, strlen(arg) + 2, "%s%s", n ? ";" : "", arg);
    a->tags = t;
    return 0;
}

static int on_opt(void *user, int c, const char *arg) {
    run_args *a = user;
    if (c == 'o') a->outdir = arg;
    else if (c == 'v') a->verbose = 1;
    else if (c == OPT_KEEP_SIS) a->keep_sis = 1;
    else if (c == OPT_SET) {
        if (a->nset == MAX_SETS) return cli_error("run", "at most %d --set options", MAX_SETS);
        a->sets[a->nset++] = arg;
    } else if (c == OPT_TAG) return add_tag(a, arg);
    return 0;
}

/* out/SCENARIO_STEM for a scenario path. */
static void default_outdir(const char *scenario, char *out, size_t len) {
    const char *b = strrchr(scenario, '/');
    b = b ? b + 1 : scenario;
    char stem[256];
    snprintf(stem, sizeof stem, "%s", b);
    char *dot = strrchr(stem, '.');
    if (dot && !strcmp(dot, ".ini")) *dot = '\0';
    snprintf(out, len, "out/%s", stem[0] ? stem : "run");
}

static void print_summary(const char *scenario, const char *outdir, const ih_summary *m, int handling) {
    printf("%s -> %s/ (ended: %s)\n", scenario, outdir, m->end_reason);
    printf("  az rms %.4f m/s^2, az max %.4f m/s^2, roll max %.4f deg, pitch max %.4f deg\n", m->az_rms_mps2,
           m->az_max_mps2, m->roll_max_deg, m->pitch_max_deg);
    printf("  strut deflection %.4f .. %.4f m, min tyre load %.0f N, wheel lift %s, events %d\n", m->defl_min_m,
           m->defl_max_m, m->fz_min_N, m->wheel_lift ? "yes" : "no", m->nevents);
    if (handling) {
        printf("  LTR max %.3f, ay max %.3f m/s^2, yaw rate max %.2f deg/s, two-wheel lift %s", m->ltr_max,
               m->ay_max_mps2, m->yaw_rate_max_dps, m->two_wheel_lift ? "yes" : "no");
        if (m->rollover) printf(", ROLLOVER at %.3f s", m->rollover_time_s);
        printf("\n");
    }
    printf("  %ld steps, %ld RHS evals, %ld Jacobians, %.3f s wall, real-time factor %.0f\n", m->steps, m->rhs_evals,
           m->jac_evals, m->wall_s, m->realtime_factor);
}

int cmd_run(int argc, char **argv) {
    static const struct option lo[] = { { "out", required_argument, NULL, 'o' }, { "set", required_argument, NULL, OPT_SET },
                                         { "tag", required_argument, NULL, OPT_TAG }, { "verbose", no_argument, NULL, 'v' },
                                         { "keep-sis", no_argument, NULL, OPT_KEEP_SIS }, { NULL, 0, NULL, 0 } };
    const cli_parse p = { "run", usage_run, "o:v", lo, 1, 1, NULL, 0 };
    run_args a;
    memset(&a, 0, sizeof a);
    char *pos[CLI_MAX_POS];
    int npos, rc = cli_args(&p, argc, argv, on_opt, &a, pos, &npos);
    if (rc != 0 || cli_dry_run) { free(a.tags); return rc < 0 ? 2 : 0; } /* help shown, an error, or the options fuzzer's dry run */
    char defdir[300];
    const char *outdir = a.outdir;
    if (!outdir) { default_outdir(pos[0], defdir, sizeof defdir); outdir = defdir; }
    ih_summary m;
    ih_run_def d = cli_run_def();
    d.scenario_path = pos[0];
    d.overrides = a.sets;
    d.noverride = a.nset;
    d.outdir = outdir;
    d.tags = a.tags;
    d.verbose = a.verbose;
    d.keep_sis_trace = a.keep_sis;
    ih_status st = ih_run(&d, &m);
    if (st != IH_OK) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    if (m.end_reason[0]) print_summary(pos[0], outdir, &m, m.model == IH_MODEL_HANDLING);
    free(a.tags);
    return (int)st;
}
