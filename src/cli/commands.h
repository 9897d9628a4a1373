/* CLI subcommands: each takes its name and the arguments after it (argv[0] is the name) and
 * returns the exit status. */
#ifndef IH_CLI_COMMANDS_H
#define IH_CLI_COMMANDS_H

int cmd_run(int argc, char **argv);
int cmd_linearize(int argc, char **argv);
int cmd_frf(int argc, char **argv);
int cmd_synth(int argc, char **argv, const char *self);
int cmd_size(int argc, char **argv);
int cmd_analyze(int argc, char **argv);
int cmd_props(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_batch(int argc, char **argv, const char *self);
int cmd_report(int argc, char **argv);

/* ihsim batch as a C call (synth --evaluate runs its configurations so): the plan of
 * `ihsim batch --scenarios S --suspensions L -j N -o OUTDIR`, run and tabulated in this process
 * (the runs on the pool, pool.h); the exit status batch would give. */
typedef struct cli_batch_plan {
    const char *scenarios;   /* comma-separated paths or globs, as --scenarios */
    const char *suspensions; /* as --suspensions (NULL: each scenario's own) */
    int jobs;                /* workers (0: the number of processors) */
    const char *outdir;      /* NULL: out/batch */
    const char *self;        /* the program's path, for --list's lines */
} cli_batch_plan;
int cli_batch(const cli_batch_plan *plan);

#endif
