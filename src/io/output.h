/* Output files written safely: to a temporary name in the same folder, renamed on completion,
 * so a reader never sees a half-written file and an older complete file is never corrupted. */
#ifndef IH_IO_OUTPUT_H
#define IH_IO_OUTPUT_H

#include <limits.h>
#include <stddef.h>
#include <stdio.h>

#include "ihsim/ihsim_io.h"

/* Room for any path the system accepts (PATH_MAX with its terminator); longer ones are refused
 * with a message, never cut. */
#define IO_PATH PATH_MAX

/* What a writer's files report and whether they are synced: the caller's (a run's options, the
 * CLI's), never a global; the public ih_io_hooks (ihsim_io.h, whose functions check its size; the
 * library's own callers need not set it). A NULL io_hooks pointer: no callback, no sync. */
typedef ih_io_hooks io_hooks;

typedef struct io_file {
    FILE *f;
    const io_hooks *hooks; /* io_open's (may be NULL); must outlive the file */
    char *buf; /* the stream's buffer (glibc ignores a size without one), freed on commit or abort */
    char path[IO_PATH], tmp[IO_PATH];
    int lock; /* io_open_path's lock on the file (-1: none), released on commit or abort */
} io_file;

/* Create dir and its parents (like mkdir -p). 0 or -1 with ih_last_error. */
int io_mkdirs(const char *dir);
/* dir/name into out (len bytes); -1 with ih_last_error (and errno ENAMETOOLONG) when it does not fit. */
int io_path(char *out, size_t len, const char *dir, const char *name);
/* Open dir/name for writing under a temporary name (.NAME.tmp.PID beside it; name may contain a
 * subfolder), reported to hooks (may be NULL). 0 or -1 with ih_last_error. */
int io_open(io_file *o, const char *dir, const char *name, const io_hooks *hooks);
/* One output file named by a path (-o FILE): its folder created, a lock on the file taken
 * (DIR/.NAME.lock: a second writer of the same file exits 3 naming the holder), opened as io_open
 * does. 0 or -1 with ih_last_error. */
int io_open_path(io_file *o, const char *path, const io_hooks *hooks);
/* Make o's stream unbuffered, before anything is written to it: for a writer that hands it large
 * blocks of its own (no copy through the stream's buffer). */
void io_unbuffered(io_file *o);
/* Flush, close and rename into place. 0 or -1 with ih_last_error (the OS's reason). */
int io_commit(io_file *o);
/* The two halves of io_commit: flush and close the temporary (-1 with the OS's reason, the
 * temporary removed), then rename it into place. */
int io_finish(io_file *o);
int io_rename_in(io_file *o);
/* Close and remove the temporary file (the final name is untouched). */
void io_abort(io_file *o);
/* A number with 9 significant digits, correctly rounded, as printf's %.9g prints it (shortest of
 * fixed and exponent form; -0 as 0), about ten times faster. At most 40 bytes are written
 * (whole blocks are copied beyond the digits that count). Returns the length; no terminator. */
size_t io_fmt_num(double x, char *out);
/* The shortest decimal that reads back (strtod) as exactly x, correctly rounded: the fewest
 * significant digits (1-17) whose nearest double is x and, of those, the nearest to x; laid out
 * as io_fmt_num lays out its nine (exponent form when the decimal exponent is below -4 or above
 * 8, no trailing zeros), so that it prints io_fmt_num's text whenever nine digits or fewer
 * suffice. -0 prints as -0, infinities as inf and -inf, NaN as nan. At most 32 bytes are written.
 * Returns the length; no terminator. */
size_t io_fmt_shortest(double x, char *out);

/* One CSV row being built: numbers are appended with commas between. */
typedef struct io_row { char buf[16384]; size_t len; } io_row;
void io_row_num(io_row *r, double x);
/* The whole row: n numbers, commas between, a newline after (replaces r's contents; a row of
 * more than 399 numbers is cut there). Returns the length. */
size_t io_row_nums(io_row *r, const double *x, int n);
/* The same row into out, which has room for 41 n + 1 bytes. Returns the length; no terminator. */
size_t io_fmt_row(char *out, const double *x, int n);

/* ---- output folders (outdir.c): one discipline for every command that writes a folder.
 * A writer holds an exclusive lock (flock on DIR/.ihsim.lock, its pid inside) for the whole
 * write; the outputs are written under temporary names and committed as a set: DIR/MANIFEST (the
 * names, sizes and FNV-1a hashes of the set's files, ended by a line "end") is removed before the
 * renames and written last, so a folder holds a complete set exactly when its MANIFEST is complete
 * and every file it lists has its listed size. Recovery renames only the folder's own
 * temporaries, by name pattern; it never follows a path read from a file. */

/* Take dir's lock (creating dir). The descriptor (>= 0; keep it open while writing), or -1 with
 * ih_last_error: "DIR: in use by another ihsim (pid N) ..." or the OS's reason. */
int io_dir_lock(const char *dir);
/* The same with another lock file (a shard's own: DIR/.ihsim.shardK-N.lock). */
int io_dir_lock_named(const char *dir, const char *name);
void io_dir_unlock(int fd);
/* Write DIR/MANIFEST for the n files names (relative to dir): 0 or -1 with ih_last_error. */
int io_manifest_write(const char *dir, const char *const *names, int n);
/* 1 if DIR/MANIFEST is complete and every file it lists has its size (and, name != NULL, lists name). */
int io_manifest_ok(const char *dir, const char *name);
/* 1 if dir's MANIFEST is of an older format (1: FNV-1a hashes), which this version does not trust. */
int io_manifest_older(const char *dir);
/* Verify one file of DIR against DIR/MANIFEST, by size and FNV-1a hash (a reader's check before it
 * trusts a file, e.g. ihsim report): IO_MF_OK, IO_MF_UNLISTED (no complete MANIFEST, or the file is
 * not in it), or IO_MF_BAD (listed, but its size or hash differs: truncated or changed; why says
 * how, e.g. "1234 bytes, MANIFEST lists 5678"). */
enum { IO_MF_OK = IH_MANIFEST_OK, IO_MF_UNLISTED = IH_MANIFEST_UNLISTED, IO_MF_BAD = IH_MANIFEST_BAD };
int io_manifest_verify(const char *dir, const char *name, char *why, size_t len);

/* A set of outputs of one folder, committed together (at most IO_SET_MAX files). */
#define IO_SET_MAX 1100
typedef struct io_set { char dir[IO_PATH]; io_file *f; char **name; int n; const io_hooks *hooks; } io_set;
/* hooks (may be NULL): every file of the set and its MANIFEST. */
void io_set_init(io_set *s, const char *dir, const io_hooks *hooks);
/* Open dir/name as the set's next file: its stream, or NULL with ih_last_error. */
FILE *io_set_open(io_set *s, const char *name);
/* Finish every file, then (all written) remove MANIFEST, rename all into place, remove the
 * files matching the glob pattern stale (relative to dir, may be NULL) that are not in the set,
 * and write MANIFEST. 0, or -1 with ih_last_error (the folder keeps its previous set when a
 * write failed). The set is freed either way. */
int io_set_commit(io_set *s, const char *stale);
void io_set_abort(io_set *s);

/* A run folder's trace.csv and summary.json, written under temporary names and committed
 * together (outdir.c describes the protocol), under the folder's lock. */
typedef struct io_run_files { io_file trace, summary; char dir[IO_PATH]; int beside, lock; const io_hooks *hooks; } io_run_files;
/* Create dir, take its lock, complete or undo what an interrupted commit or a dead process left
 * there, and open both files under temporary names. 0 or -1 with ih_last_error. */
int io_run_open(io_run_files *r, const char *dir, const io_hooks *hooks);
/* Commit both. failed: a solver failure, which, when the folder holds an earlier complete run
 * (status ok), goes beside it as failed_trace.csv and failed_summary.json (r->beside set). 0 or -1.
 * The lock is released. */
int io_run_commit(io_run_files *r, int failed);
void io_run_abort(io_run_files *r);
/* Recovery alone (for readers of run folders), when no writer holds the folder: roll a listed
 * commit forward, remove temporaries of processes that are gone. 0 or -1. */
int io_run_recover(const char *dir);
/* Remove every .NAME.tmp.PID of dir whose process is gone (the caller holds dir's lock). */
void io_remove_stale_temps(const char *dir);

/* (The registry of open temporaries and the SIGINT/SIGTERM handler that removes them are the
 * CLI's: src/cli/temps.c, fed through io_hooks.on_temp.) */

/* Write a JSON string literal (quoted, escaped). */
void io_json_string(FILE *f, const char *s);

#endif
