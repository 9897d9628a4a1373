/* getopt_long for the subcommands (args.h). Invariants: every error message starts with
 * "ihsim CMD:" and ends by naming `ihsim CMD --help`; nothing here exits. */
#include "args.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


#include <math.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#define CLI_WALL_DEFAULT_S 3600.0 /* as [solver] max_wall_s */
#define CLI_OPT_WALL 999

#define CLI_MAX_LONG 48

void cli_set_error(const char *fmt, ...) {
    char buf[8192]; /* ih_last_error's room */
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    ih_set_error_text(buf);
}

int cli_error(const char *cmd, const char *fmt, ...) {
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    for (char *c = msg; *c; c++) /* one line, whatever an argument holds */
        if ((unsigned char)*c < 0x20 || *c == 0x7f) *c = '?';
    fprintf(stderr, "ihsim %s: %s\n", cmd, msg);
    return -1;
}

const char *cli_echo(const char *s) {
    static char buf[4][IH_ECHO_LEN];
    static int k;
    k = (k + 1) % 4;
    return ih_echo(s, buf[k], sizeof buf[k]);
}

int cli_int(const char *cmd, const char *opt, const char *arg, long lo, long hi, long *out) {
    if (ih_parse_long(arg, lo, hi, out) != 0)
        return cli_error(cmd, "%s '%.40s' (valid: a whole number from %ld to %ld)", opt, arg, lo, hi);
    return 0;
}

int cli_double(const char *cmd, const char *opt, const char *arg, double *out) {
    if (ih_parse_double(arg, out) != 0) return cli_error(cmd, "%s '%.40s' (valid: a decimal number)", opt, arg);
    return 0;
}

/* The option as the user wrote it, for messages. */
static const char *as_written(char **argv, int idx) { return idx > 0 && argv[idx - 1] ? argv[idx - 1] : "?"; }

static int extra_positional(const cli_parse *p, char **pos, int npos) {
    const char *extra = pos[p->npos_max];
    if (p->glob_option)
        return cli_error(p->cmd, "unexpected argument '%s': an unquoted glob expanded by the shell? Quote it, e.g. "
                         "%s '%s' (see ihsim %s --help)", cli_echo(extra), p->glob_option, "scenarios/*.ini", p->cmd);
    return cli_error(p->cmd, "unexpected argument '%s' (%d given, at most %d; see ihsim %s --help)", cli_echo(extra), npos,
                     p->npos_max, p->cmd);
}

volatile sig_atomic_t cli_wall_expired = 0;
int cli_dry_run = 0;
static char wall_msg[256];
static size_t wall_len;

/* The hard limit: the message, the open outputs' temporaries removed, exit 1 (async-signal-safe). */
static void on_wall_hard(int sig) {
    (void)sig;
    if (write(2, wall_msg, wall_len) < 0) { /* nothing more can be said */ }
    cli_remove_open_temps();
    _exit(1);
}

static void on_wall_soft(int sig) {
    (void)sig;
    cli_wall_expired = 1;
    if (write(2, wall_msg, wall_len) < 0) { /* nothing more can be said */ }
}

/* Arm the wall-clock limit of s seconds (a real-time interval timer). */
static void wall_start(const cli_parse *p, double s) {
    wall_len = (size_t)snprintf(wall_msg, sizeof wall_msg, "ihsim %s: the wall-clock limit of %g s (--max-wall-s) was reached: "
                                "stopped, nothing written\n", p->cmd, s);
    if (wall_len >= sizeof wall_msg) wall_len = sizeof wall_msg - 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = p->wall_limit == 2 ? on_wall_soft : on_wall_hard;
    sigaction(SIGALRM, &sa, NULL);
    struct itimerval it;
    memset(&it, 0, sizeof it);
    it.it_value.tv_sec = (time_t)s;
    it.it_value.tv_usec = (suseconds_t)((s - floor(s)) * 1e6);
    if (it.it_value.tv_sec == 0 && it.it_value.tv_usec == 0) it.it_value.tv_usec = 1;
    setitimer(ITIMER_REAL, &it, NULL);
}

static int wall_option(const cli_parse *p, const char *arg, double *s) {
    if (ih_parse_double(arg, s) != 0 || !(*s >= 1e-3 && *s <= 1e7))
        return cli_error(p->cmd, "--max-wall-s '%.40s' (valid: seconds from 0.001 to 1e7; see ihsim %s --help)", arg, p->cmd);
    return 0;
}

int cli_args(const cli_parse *p, int argc, char **argv, cli_option_fn fn, void *user, char **pos, int *npos) {
    struct option lo[CLI_MAX_LONG + 3];
    int nl = 0;
    for (; p->longopts && p->longopts[nl].name && nl < CLI_MAX_LONG; nl++) lo[nl] = p->longopts[nl];
    lo[nl++] = (struct option){ "help", no_argument, NULL, 'h' };
    if (p->wall_limit) lo[nl++] = (struct option){ "max-wall-s", required_argument, NULL, CLI_OPT_WALL };
    double wall = CLI_WALL_DEFAULT_S;
    lo[nl] = (struct option){ NULL, 0, NULL, 0 };
    char so[128];
    snprintf(so, sizeof so, ":h%s", p->shortopts ? p->shortopts : "");
    *npos = 0;
    opterr = 0;
    optind = 0; /* glibc: a full reinitialisation */
    int c;
    while ((c = getopt_long(argc, argv, so, lo, NULL)) != -1) {
        if (c == 'h') { fputs(p->usage, stdout); return 1; }
        char eb[IH_ECHO_LEN];
        if (c == '?')
            return cli_error(p->cmd, "unknown option '%s' (see ihsim %s --help)", optopt ? (char[3]){ '-', (char)optopt, 0 } :
                             ih_echo(as_written(argv, optind), eb, sizeof eb), p->cmd);
        if (c == ':') return cli_error(p->cmd, "option '%s' needs a value (see ihsim %s --help)", cli_echo(as_written(argv, optind)), p->cmd);
        if (optarg && !optarg[0]) /* an empty value is never meant: -o "" would name the folder itself */
            return cli_error(p->cmd, "option '%s' has an empty value (see ihsim %s --help)",
                             cli_echo(argv[optind - 1][0] ? argv[optind - 1] : as_written(argv, optind - 1)), p->cmd);
        if (c == CLI_OPT_WALL) { if (wall_option(p, optarg, &wall) != 0) return -1; continue; }
        if (fn(user, c, optarg) != 0) return -1;
    }
    for (int i = optind; i < argc; i++) {
        if (*npos < CLI_MAX_POS) pos[*npos] = argv[i];
        (*npos)++;
    }
    if (*npos > p->npos_max) return extra_positional(p, pos, *npos);
    if (*npos < p->npos_min)
        return cli_error(p->cmd, "%s (see ihsim %s --help)", p->npos_min == 1 ? "a file argument is needed" :
                         "arguments are missing", p->cmd);
    if (p->wall_limit && !cli_dry_run) wall_start(p, wall);
    return 0;
}

/* POSIX sh quoting: words of safe characters as they are, anything else in single quotes with
 * each ' written as '\'' (the only character a single-quoted string cannot hold). */
void cli_sh_word(FILE *f, const char *s) {
    if (s[0] && strspn(s, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./:,+%@-") == strlen(s)) {
        fputs(s, f);
        return;
    }
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'') fputs("'\\''", f);
        else fputc(*s, f);
    }
    fputc('\'', f);
}

int cli_sh_printable(const char *s) { return !strpbrk(s, "\n\r"); }

int cli_shard(const char *arg, int *k, int *n) {
    const char *slash = strchr(arg, '/');
    long a, b;
    if (!slash || slash == arg || slash - arg > 6) return -1;
    char ka[8];
    snprintf(ka, sizeof ka, "%.*s", (int)(slash - arg), arg);
    if (strspn(ka, "0123456789") != strlen(ka) || strspn(slash + 1, "0123456789") != strlen(slash + 1)) return -1;
    if (ih_parse_long(ka, 1, 100000, &a) != 0 || ih_parse_long(slash + 1, 1, 100000, &b) != 0 || a > b) return -1;
    *k = (int)a, *n = (int)b;
    return 0;
}

/* ---------------------------------------------------------------- progress */

static double mono_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void cli_progress_start(cli_progress *p, const char *what, const char *unit, long total) {
    p->what = what;
    p->unit = unit;
    p->total = total;
    p->t0 = p->last = mono_s();
    p->tenth = 0;
    p->done = 0;
    p->tty = isatty(2);
}

void cli_progress_end(cli_progress *p) {
    if (p->tty && p->done > 0 && p->done != p->total) fprintf(stderr, "\n");
}

/* done of total: on a terminal the line is rewritten in place; in a log a line at each tenth and
 * at least every CLI_PROGRESS_S seconds, so a Slurm or nohup log shows where a long study is. */
void cli_progress_step(cli_progress *p, long done) {
    double now = mono_s(), el = now - p->t0, eta = done > 0 ? el / (double)done * (double)(p->total - done) : 0.0;
    int tenth = p->total > 0 ? (int)(done * 10 / p->total) : 10;
    p->done = done;
    if (p->tty) {
        fprintf(stderr, "\r  %s: %ld/%ld %s, %.1f s elapsed, ETA %.1f s   ", p->what, done, p->total, p->unit, el, eta);
        if (done == p->total) fprintf(stderr, "\n");
        return;
    }
    if (tenth == p->tenth && now - p->last < CLI_PROGRESS_S && done != p->total) return;
    if (done == p->total && tenth == p->tenth && p->tenth == 10) return; /* said already */
    p->tenth = tenth;
    p->last = now;
    fprintf(stderr, "  %s: %ld/%ld %s (%d %%), %.1f s elapsed, ETA %.1f s\n", p->what, done, p->total, p->unit,
            p->total > 0 ? (int)(100 * done / p->total) : 100, el, eta);
}
