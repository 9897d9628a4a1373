/* ihsim command line. Exit status: 0 success, 1 solver failure, 2 bad input, 3 I/O error.
 * Invariant: every failure prints exactly one "ihsim: ..." line naming where it went wrong. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "io/output.h"

#define MAX_SETS 64

static int usage(FILE *f, int code) {
    fprintf(f,
            "ihsim %s - ride simulator for interconnected hydro-pneumatic suspensions\n"
            "usage:\n"
            "  ihsim run SCENARIO [-o OUTDIR] [--set section.key=value]... [--tag key=value]... [-v]\n"
            "      trim, integrate and write OUTDIR/trace.csv and OUTDIR/summary.json (default OUTDIR: out)\n"
            "  ihsim analyze FILE [--json] [--vehicle V] [--vary SPEC]... [-o OUT]\n"
            "      feasibility (DOF, LESIS order), VPI, mode stiffness, bounce frequencies of a suspension;\n"
            "      for a scenario also the natural frequencies and damping ratios at trim\n"
            "  ihsim props FILE --mode bounce|roll|pitch|warp [--defl MIN:MAX:N | --vel MIN:MAX:N]\n"
            "        [--vehicle V] [--vary SPEC]... [-o OUT.csv]\n"
            "      fixed-body stiffness (default --defl -0.1:0.1:201) or damping sweep as CSV\n"
            "  ihsim size DESIGN [-o SUSPENSION.ini]   size a suspension from its design input\n"
            "  ihsim sweep SCENARIO [--speed MIN:MAX:STEP] [--criterion load|height] [--resolution KMH]\n"
            "        [--set section.key=value]... [-o OUTDIR]\n"
            "      lowest entrance speed (km/h) giving two-wheel lift, e.g. on the fishhook\n"
            "  ihsim batch --scenarios LIST [--suspensions LIST] [--set k=v]... [--vary k=v1,v2]... [-j N]\n"
            "        [-o OUTDIR] [--baseline NAME] [--resume] [--list] [--shard K/N] [--merge]\n"
            "      every scenario x suspension x value; LIST: comma-separated paths or quoted globs;\n"
            "      writes OUTDIR/summary.csv and OUTDIR/summary.md\n"
            "  ihsim keys          print the reference of every file key (Markdown)\n"
            "  SPEC for --vary: fl.A3,fr.A3=+20%% (A1, A3 or V40; load capacity and static pressure kept)\n"
            "  ihsim version\n",
            IH_VERSION);
    return code;
}

static void print_summary(const char *scenario, const char *outdir, const ih_summary *m) {
    printf("%s -> %s/\n", scenario, outdir);
    printf("  az rms %.4f m/s^2, az max %.4f m/s^2, roll max %.4f deg, pitch max %.4f deg\n", m->az_rms_mps2,
           m->az_max_mps2, m->roll_max_deg, m->pitch_max_deg);
    printf("  strut deflection %.4f .. %.4f m, min tyre load %.0f N, wheel lift %s, events %d\n", m->defl_min_m,
           m->defl_max_m, m->fz_min_N, m->wheel_lift ? "yes" : "no", m->nevents);
    printf("  %ld steps, %ld RHS evals, %ld Jacobians, %.3f s wall, real-time factor %.0f\n", m->steps, m->rhs_evals,
           m->jac_evals, m->wall_s, m->realtime_factor);
}

static int cmd_run(int argc, char **argv) {
    const char *scenario = NULL, *outdir = "out";
    const char *sets[MAX_SETS];
    int nset = 0, verbose = 0;
    char tags[1024] = "";
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-o") && i + 1 < argc) outdir = argv[++i];
        else if (!strcmp(argv[i], "--tag") && i + 1 < argc) {
            size_t n = strlen(tags);
            snprintf(tags + n, sizeof tags - n, "%s%s", n ? ";" : "", argv[++i]);
        }
        else if (!strcmp(argv[i], "--set") && i + 1 < argc) {
            if (nset == MAX_SETS) { fprintf(stderr, "ihsim: at most %d --set options\n", MAX_SETS); return 2; }
            sets[nset++] = argv[++i];
        } else if (!strcmp(argv[i], "-v")) verbose = 1;
        else if (!strcmp(argv[i], "-o") || !strcmp(argv[i], "--set") || !strcmp(argv[i], "--tag")) {
            fprintf(stderr, "ihsim: option %s needs a value\n", argv[i]);
            return 2;
        } else if (argv[i][0] == '-') { fprintf(stderr, "ihsim: unknown option '%s'\n", argv[i]); return usage(stderr, 2); }
        else if (!scenario) scenario = argv[i];
        else { fprintf(stderr, "ihsim: more than one scenario given ('%s')\n", argv[i]); return 2; }
    }
    if (!scenario) { fprintf(stderr, "ihsim: run needs a scenario file\n"); return usage(stderr, 2); }
    ih_summary m;
    ih_run_def d = ih_run_default_def();
    d.scenario_path = scenario;
    d.overrides = sets;
    d.noverride = nset;
    d.outdir = outdir;
    d.tags = tags;
    d.verbose = verbose;
    ih_status st = ih_run(&d, &m);
    if (st != IH_OK) fprintf(stderr, "ihsim: %s\n", ih_last_error());
    if (st == IH_OK || st == IH_ERR_SOLVER) print_summary(scenario, outdir, &m);
    return (int)st;
}

int main(int argc, char **argv) {
    if (argc < 2) return usage(stderr, 2);
    if (strcmp(argv[1], "batch") != 0) io_remove_temps_on_signal(); /* batch handles its own signals */
    if (!strcmp(argv[1], "run")) return cmd_run(argc - 2, argv + 2);
    if (!strcmp(argv[1], "analyze")) return cmd_analyze(argc - 2, argv + 2);
    if (!strcmp(argv[1], "props")) return cmd_props(argc - 2, argv + 2);
    if (!strcmp(argv[1], "batch")) return cmd_batch(argc - 2, argv + 2, argv[0]);
    if (!strcmp(argv[1], "sweep")) return cmd_sweep(argc - 2, argv + 2);
    if (!strcmp(argv[1], "size")) return cmd_size(argc - 2, argv + 2);
    if (!strcmp(argv[1], "keys")) { ih_write_key_reference(stdout); return 0; }
    if (!strcmp(argv[1], "version")) { printf("ihsim %s\n", IH_VERSION); return 0; }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "help")) return usage(stdout, 0);
    fprintf(stderr, "ihsim: unknown command '%s'\n", argv[1]);
    return usage(stderr, 2);
}
