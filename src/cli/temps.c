/* The CLI's temporary-file registry and signal handling (the library keeps neither): every output
 * the CLI writes, directly (ih_file_open, ih_file_set_open, ...) or through a run (ih_run_options.on_temp), is
 * registered here while its temporary exists, and SIGINT/SIGTERM (and the hard wall-clock limit)
 * remove the ones still open before the process dies of the signal as before. IHSIM_FSYNC=1 asks
 * for every file to be synced before its rename (ih_run_options.fsync). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "args.h"

/* Temporary names of the open outputs, for the signal handler (plain arrays: async-signal-safe). */
#define CLI_MAX_OPEN 64
static char open_tmp[CLI_MAX_OPEN][PATH_MAX];
static volatile sig_atomic_t open_used[CLI_MAX_OPEN];

/* A slot is claimed atomically (runs in several threads may register their files at once); the
 * signal handler only reads slots marked 2 (name written). */
void cli_temp_hook(void *user, const char *tmp, int on) {
    (void)user;
    for (int i = 0; i < CLI_MAX_OPEN; i++) {
        if (on) {
            sig_atomic_t free_slot = 0;
            if (__atomic_compare_exchange_n(&open_used[i], &free_slot, 1, 0, __ATOMIC_ACQ_REL, __ATOMIC_ACQUIRE)) {
                snprintf(open_tmp[i], sizeof open_tmp[i], "%s", tmp);
                __atomic_store_n(&open_used[i], 2, __ATOMIC_RELEASE);
                return;
            }
        } else if (__atomic_load_n(&open_used[i], __ATOMIC_ACQUIRE) == 2 && !strcmp(open_tmp[i], tmp)) {
            __atomic_store_n(&open_used[i], 0, __ATOMIC_RELEASE);
            return;
        }
    }
}

ih_io_hooks cli_io = { sizeof(ih_io_hooks), cli_temp_hook, NULL, 0 };

void cli_io_init(void) {
    const char *e = getenv("IHSIM_FSYNC");
    cli_io.fsync = e && e[0] == '1';
}

void cli_remove_open_temps(void) {
    for (int i = 0; i < CLI_MAX_OPEN; i++)
        if (open_used[i] == 2) unlink(open_tmp[i]);
}

void cli_forget_temps(void) {
    for (int i = 0; i < CLI_MAX_OPEN; i++) open_used[i] = 0;
}

static void on_signal(int sig) {
    cli_remove_open_temps();
    signal(sig, SIG_DFL);
    raise(sig);
}

void cli_remove_temps_on_signal(void) {
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
}

ih_run_options cli_run_options(void) {
    ih_run_options o = ih_run_default_options();
    o.on_temp = cli_io.on_temp;
    o.fsync = cli_io.fsync;
    return o;
}

ih_run_def cli_run_def(void) {
    ih_run_def d = ih_run_default_def();
    d.on_temp = cli_io.on_temp;
    d.fsync = cli_io.fsync;
    return d;
}
