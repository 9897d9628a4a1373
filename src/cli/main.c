/* ihsim command line. Exit status: 0 success, 1 solver failure, 2 bad input, 3 I/O error.
 * Invariant: every failure prints exactly one "ihsim: ..." line naming where it went wrong. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "commands.h"
#include "pool.h"
#include "ihsim/ihsim_study.h"
#include "ihsim/ihsim.h"

static int usage(FILE *f, int code) {
    fprintf(f,
            "ihsim %s - ride simulator for interconnected hydro-pneumatic suspensions\n"
            "usage:\n"
            "  ihsim run SCENARIO [-o OUTDIR] [--set section.key=value]... [--tag key=value]... [-v]\n"
            "      trim, integrate and write OUTDIR/trace.csv and OUTDIR/summary.json (default out/SCENARIO_STEM)\n"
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
            "  ihsim linearize SCENARIO [-o FILE.json|FILE.m] [--road-class X]\n"
            "      the model linearised at its trim: A, B, C, D with named states, inputs and outputs\n"
            "  ihsim frf SCENARIO --in INPUT --out OUTPUT[,...] [--f MIN:MAX:N] [--road-class X] [-o FILE.csv]\n"
            "      frequency response; without --in, the RMS response to an ISO 8608 road\n"
            "  ihsim synth [--types LIST] [--max-pipes N] [-j N] [--shard K/N] [--merge] [-o DIR]\n"
            "      every interconnection of four struts: classified, sized, ranked (catalogue, Pareto front, top files)\n"
            "  ihsim report DIR [-o FILE] [--columns COL,...]\n"
            "      one self-contained HTML page (inline SVG) for a run, batch or synthesis folder\n"
            "  ihsim keys          print the reference of every file key and metric (Markdown)\n"
            "  SPEC for --vary: fl.A3,fr.A3=+20%% (A1, A3 or V40; load capacity and static pressure kept)\n"
            "  ihsim --version\n"
            "  ihsim SUBCOMMAND --help   the options of one subcommand\n",
            IH_VERSION);
    return code;
}

int main(int argc, char **argv) {
    if (argc < 2) return usage(stderr, 2);
    signal(SIGXFSZ, SIG_IGN); /* past a file size limit (ulimit -f) a write fails with EFBIG: exit 3 with the reason */
    cli_io_init();
    if (strcmp(argv[1], "batch") != 0) cli_remove_temps_on_signal(); /* batch handles its own signals */
    /* each subcommand sees its own name as argv[0] */
    if (!strcmp(argv[1], "run")) return cmd_run(argc - 1, argv + 1);
    if (!strcmp(argv[1], "analyze")) return cmd_analyze(argc - 1, argv + 1);
    if (!strcmp(argv[1], "props")) return cmd_props(argc - 1, argv + 1);
    /* the commands on the worker pool: a signal after their pools still gives 130 (cli_pool_exit) */
    if (!strcmp(argv[1], "batch")) return cli_pool_exit("batch", cmd_batch(argc - 1, argv + 1, argv[0]));
    if (!strcmp(argv[1], "sweep")) return cli_pool_exit("sweep", cmd_sweep(argc - 1, argv + 1));
    if (!strcmp(argv[1], "size")) return cmd_size(argc - 1, argv + 1);
    if (!strcmp(argv[1], "linearize")) return cmd_linearize(argc - 1, argv + 1);
    if (!strcmp(argv[1], "frf")) return cmd_frf(argc - 1, argv + 1);
    if (!strcmp(argv[1], "synth")) return cli_pool_exit("synth", cmd_synth(argc - 1, argv + 1, argv[0]));
    if (!strcmp(argv[1], "report")) return cmd_report(argc - 1, argv + 1);
    if (!strcmp(argv[1], "keys")) {
        if (argc > 2 && (!strcmp(argv[2], "-h") || !strcmp(argv[2], "--help"))) {
            printf("usage: ihsim keys\n  print the reference of every file key and summary.json metric (Markdown; docs/FILES.md\n"
                   "  is its output)\n");
            return 0;
        }
        ih_write_key_reference(stdout);
        ih_table_write_metric_reference(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "version") || !strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
        printf("ihsim %s (library %s)\n", IH_VERSION, ih_version());
        return 0;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "help")) return usage(stdout, 0);
    char eb[IH_ECHO_LEN];
    fprintf(stderr, "ihsim: unknown command '%s' (see ihsim --help)\n", ih_echo(argv[1], eb, sizeof eb));
    return 2;
}
