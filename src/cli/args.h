/* Command-line parsing for the subcommands: getopt_long with ihsim's messages (every error names
 * the subcommand and points to its --help), -h/--help answered with the usage on stdout, strict
 * numbers, and a hint when extra arguments look like an unquoted glob the shell expanded. */
#ifndef IH_CLI_ARGS_H
#define IH_CLI_ARGS_H

#include <getopt.h>
#include <limits.h> /* PATH_MAX: the room of the CLI's path buffers, as the library's */
#include <signal.h>

#include "ihsim/ihsim.h"
#include "ihsim/ihsim_io.h"

#define CLI_MAX_POS 8
#define CLI_MAX_STATIONS 12 /* wheel stations a table or report of the CLI holds (six axles) */

typedef struct cli_parse {
    const char *cmd;          /* "run", "batch", ... */
    const char *usage;        /* the subcommand's --help text */
    const char *shortopts;    /* getopt's, without ':' prefix or 'h' (added here) */
    const struct option *longopts; /* without --help (added here) */
    int npos_min, npos_max;   /* positional arguments allowed */
    const char *glob_option;  /* the option whose value is a glob, for the hint (may be NULL) */
    int wall_limit;           /* 1: --max-wall-s S is taken here and the limit started (default 3600 s);
                               * 2: the same, but the limit only sets cli_wall_expired (the command stops its workers) */
} cli_parse;

/* Set by the options fuzzer (fuzz/fuzz_cli.c): every subcommand returns 0 once its options and
 * plan are validated, before it writes or computes anything; no wall-clock timer is started. */
extern int cli_dry_run;
/* Set when a soft wall-clock limit (wall_limit 2) has passed. */
extern volatile sig_atomic_t cli_wall_expired;

/* Called for each option (code: the short letter or the long option's val) with its argument
 * (NULL if none); 0, or nonzero after printing an error (with cli_error). */
typedef int (*cli_option_fn)(void *user, int code, const char *arg);

/* Parse argv (argv[0] the subcommand's name). Returns 0 with the positional arguments in pos and
 * their number in *npos; 1 when --help was answered (exit 0); -1 after an error message (exit 2). */
int cli_args(const cli_parse *p, int argc, char **argv, cli_option_fn fn, void *user, char **pos, int *npos);
/* "ihsim CMD: MESSAGE" on stderr; returns -1. */
int cli_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The CLI's own failure as the thread's ih_last_error() (ih_set_error_text of the formatted text),
 * printed where the library's are. */
void cli_set_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* A user's value for a message: ih_echo into one of 4 rotating buffers (the CLI's messages are
 * written by one thread; up to 4 values per message). */
const char *cli_echo(const char *s);
/* Strict integer in lo..hi for option opt; 0, or -1 after a message. */
int cli_int(const char *cmd, const char *opt, const char *arg, long lo, long hi, long *out);
/* Strict decimal number for option opt; 0, or -1 after a message. */
int cli_double(const char *cmd, const char *opt, const char *arg, double *out);

/* Progress of a study on stderr (batch runs, synthesis chunks): on a terminal one line rewritten
 * in place; otherwise (a log, a pipe) a plain line with done/total, elapsed time and ETA at each
 * tenth and at least every CLI_PROGRESS_S seconds. */
#define CLI_PROGRESS_S 60.0
typedef struct cli_progress { const char *what, *unit; long total, done; double t0, last; int tenth, tty; } cli_progress;
void cli_progress_start(cli_progress *p, const char *what, const char *unit, long total);
void cli_progress_step(cli_progress *p, long done);
/* Ends a terminal's line when the study stopped short (interrupted, a wall-clock limit). */
void cli_progress_end(cli_progress *p);

/* Write s as one POSIX sh word that `sh -c` reads back as exactly s. */
#include <stdio.h>
void cli_sh_word(FILE *f, const char *s);
/* 1 if s can be printed on a command line of its own (no newline or carriage return). */
int cli_sh_printable(const char *s);

/* ---- temps.c: the CLI's outputs. cli_io: the hooks every CLI output is opened with (its
 * temporaries registered for removal on SIGINT/SIGTERM; fsync from IHSIM_FSYNC=1, read by
 * cli_io_init at start). cli_run_options/cli_run_def: the library's defaults with those hooks. */
extern ih_io_hooks cli_io;
void cli_io_init(void);
void cli_temp_hook(void *user, const char *tmp, int open);
/* Install SIGINT/SIGTERM handlers that remove the registered temporaries, then die of the signal
 * as before: an interrupted command leaves no half-written file behind. */
void cli_remove_temps_on_signal(void);
/* Remove the registered temporaries (async-signal-safe). */
void cli_remove_open_temps(void);
/* Forget every registered temporary without removing it (a worker, of its parent's outputs). */
void cli_forget_temps(void);
ih_run_options cli_run_options(void);
ih_run_def cli_run_def(void);

/* "K/N" exactly (digits, 1 <= K <= N <= 100000, nothing before, between or after): 0, or -1. */
int cli_shard(const char *arg, int *k, int *n);

#endif
