/* ihsim's files, as the library writes and reads them, for its clients (the CLI, a study driver):
 * outputs written safely (a temporary beside the final name, renamed into place when complete, so
 * a reader never sees a half-written file and an older complete one is never corrupted), output
 * folders under a lock with a MANIFEST per committed set, and the readers of inputs (a text file
 * with its checks, a CSV table of numbers, strict numbers, fingerprints). Text is UTF-8.
 *
 * Thread safety: as ihsim.h; an ih_file or ih_file_set is one thread's at a time. The library
 * keeps no registry of temporaries: each is reported to the caller's hooks (ih_io_hooks.on_temp).
 * Errors: functions returning ih_status give IH_OK, IH_ERR_IO (the OS's reason) or IH_ERR_INPUT
 * (a bad argument), with the message in ih_last_error(); the others say what they return. */
#ifndef IHSIM_IHSIM_IO_H
#define IHSIM_IHSIM_IO_H

#include <stddef.h>
#include <stdio.h>

#include "ihsim/ihsim.h"

/* Paths: any the system accepts (PATH_MAX with its terminator); longer ones are refused with a
 * message, never cut. */

/* ------------------------------------------------------------------ output files */

/* What a writer's files report and whether they are synced (the caller's; a NULL pointer: no
 * callback, no sync). size = sizeof(ih_io_hooks), checked by every function here that takes it. */
typedef struct ih_io_hooks {
    size_t size;
    void (*on_temp)(void *user, const char *tmp, int open); /* each temporary created (1), gone (0); may be NULL */
    void *user;
    int fsync; /* 1: every file is synced before its rename */
} ih_io_hooks;

/* One output file being written under a temporary name (opaque). */
typedef struct ih_file ih_file;
/* Open dir/name (name may hold a subfolder, which must exist) for writing as .NAME.tmp.PID beside
 * it, reported to hooks (may be NULL; it must outlive the file); a target that exists and is not a
 * regular file is refused. *out: release with ih_file_commit or ih_file_abort. */
IH_API ih_status ih_file_open(const char *dir, const char *name, const ih_io_hooks *hooks, ih_file **out);
/* One output named by a path (-o FILE): its folder created and a lock on the file taken
 * (DIR/.NAME.lock; a second writer gets IH_ERR_IO naming the holder), then opened as ih_file_open. */
IH_API ih_status ih_file_open_path(const char *path, const ih_io_hooks *hooks, ih_file **out);
/* The file's stream, to write to (do not close it). */
IH_API FILE *ih_file_stream(const ih_file *f);
/* Flush, close and rename into place; f is released either way (IH_ERR_IO: the temporary removed). */
IH_API ih_status ih_file_commit(ih_file *f);
/* Close and remove the temporary (the final name is untouched); f is released. NULL is ignored. */
IH_API void ih_file_abort(ih_file *f);

/* Create dir and its parents (mkdir -p). */
IH_API ih_status ih_mkdirs(const char *dir);
/* dir/name into out (len bytes); IH_ERR_INPUT (errno ENAMETOOLONG) when it does not fit. */
IH_API ih_status ih_path_join(char *out, size_t len, const char *dir, const char *name);

/* ------------------------------------------------------------------ output folders */

/* A writer of a folder holds its lock (flock on DIR/.ihsim.lock, its pid inside) for the whole
 * write; a set of outputs is written under temporary names and committed together: DIR/MANIFEST
 * (names, sizes and FNV-1a hashes, ended by a line "end") is removed before the renames and written
 * last, so a folder holds a complete set exactly when its MANIFEST is complete and every file it
 * lists has its size. */

/* Take dir's lock (creating dir): the descriptor (>= 0, keep it while writing), or -1 with
 * ih_last_error ("DIR: in use by another ihsim (pid N) ..." or the OS's reason). */
IH_API int ih_dir_lock(const char *dir);
/* The same with another lock file of dir (name: e.g. ".ihsim.shard1-4.lock"). */
IH_API int ih_dir_lock_named(const char *dir, const char *name);
/* Release a lock of ih_dir_lock (fd < 0 is ignored). */
IH_API void ih_dir_unlock(int fd);

/* 1 if DIR/MANIFEST is complete and every file it lists has its size (and, name != NULL, lists
 * name), else 0. */
IH_API int ih_manifest_ok(const char *dir, const char *name);
/* 1 if dir's MANIFEST is of an older format, which this version does not trust, else 0. */
IH_API int ih_manifest_older(const char *dir);
enum { IH_MANIFEST_OK = 0, IH_MANIFEST_UNLISTED = 1, IH_MANIFEST_BAD = 2 };
/* Verify DIR/name against DIR/MANIFEST by size and hash: IH_MANIFEST_OK, IH_MANIFEST_UNLISTED (no
 * complete MANIFEST, or name not in it) or IH_MANIFEST_BAD (truncated or changed; why, len bytes,
 * says how, e.g. "1234 bytes, MANIFEST lists 5678"). */
IH_API int ih_manifest_verify(const char *dir, const char *name, char *why, size_t len);

/* A set of outputs of one folder, committed together (opaque; at most 1100 files). */
typedef struct ih_file_set ih_file_set;
/* A new set for dir (which must exist when a file is opened); hooks (may be NULL) for every file and the MANIFEST. */
IH_API ih_status ih_file_set_new(const char *dir, const ih_io_hooks *hooks, ih_file_set **out);
/* Open dir/name as the set's next file: its stream (the set's; do not close it), or NULL. */
IH_API FILE *ih_file_set_open(ih_file_set *s, const char *name);
/* Finish every file, remove MANIFEST, rename all into place, remove the files matching the glob
 * stale (relative to dir; NULL: none) that are not in the set, write MANIFEST. On IH_ERR_IO the
 * folder keeps its previous set when a write failed. s is released either way. */
IH_API ih_status ih_file_set_commit(ih_file_set *s, const char *stale);
/* Remove every temporary of the set and release it (NULL is ignored). */
IH_API void ih_file_set_abort(ih_file_set *s);

/* Recovery of a run folder (trace.csv and summary.json committed as a pair) or a folder of sets,
 * for a reader when no writer holds it: a listed commit rolled forward, temporaries of processes
 * that are gone removed. */
IH_API ih_status ih_dir_recover(const char *dir);

/* ------------------------------------------------------------------ definitions as files */

/* The Markdown reference of every section and key of the three file kinds (docs/FILES.md) into
 * out; a write error shows in ferror(out). */
IH_API void ih_write_key_reference(FILE *out);
/* A suspension definition as an INI file the loader reads back, after the comment lines (may be
 * NULL or ""). IH_OK, IH_ERR_INPUT (s refused: its size, counts or string lengths; nothing
 * written) or IH_ERR_IO (a write error, also in ferror(f)). */
IH_API ih_status ih_suspension_write(FILE *f, const ih_suspension_def *s, const char *comment);
/* A suspension file held in memory (text, NUL-terminated), named name in messages (relative paths
 * resolve against name's folder), loaded and checked as ih_suspension_load does a file. */
IH_API ih_status ih_suspension_load_text_sized(const char *name, const char *text, ih_suspension_def *out, size_t out_size);
#define ih_suspension_load_text(name, text, out) ih_suspension_load_text_sized((name), (text), (out), sizeof *(out))

/* ------------------------------------------------------------------ reading inputs */

#define IH_TEXT_MAX 67108864u /* the largest input file read (bytes, 64 MiB) */
/* Read path whole into a NUL-terminated buffer (*text, release with ih_free; *len without the
 * terminator, may be NULL) with the checks of every input: a regular file of at most IH_TEXT_MAX
 * bytes, no NUL bytes (a UTF-8 byte-order mark dropped). kind names the file in messages
 * ("scenario"). IH_ERR_INPUT with "PATH[:LINE]: ..." (also for an unreadable file); *text NULL then. */
IH_API ih_status ih_read_text(const char *path, const char *kind, char **text, size_t *len);

#define IH_CSV_MAX_COL 4096
enum { IH_CSV_TEXT_NAN = 1 }; /* flags: a field that is not a number reads as NaN (tables with text) */
/* A table of numbers with an optional header row, '#' comment lines and blank lines. */
typedef struct ih_csv {
    size_t size;                 /* sizeof(ih_csv), set by the library */
    int ncol;
    size_t nrow;
    double *v;                   /* row-major: v[row * ncol + col] */
    char **names;                /* the header's ncol names, or NULL without a header */
    int *line;                   /* the file line of each row, for messages */
} ih_csv;
/* Read path (kind names it in messages) into *out (the caller's, out_size = sizeof *out: the macro
 * passes it; release with ih_csv_free): ncol_min..ncol_max (<= IH_CSV_MAX_COL) fields per row,
 * every field a decimal number (flags 0) or NaN where it is not (IH_CSV_TEXT_NAN). IH_ERR_INPUT
 * with "PATH:LINE: ..." (also for an unreadable file); *out empty then. */
IH_API ih_status ih_csv_read_sized(const char *path, const char *kind, int ncol_min, int ncol_max, int flags, ih_csv *out,
                                   size_t out_size);
#define ih_csv_read(path, kind, ncol_min, ncol_max, flags, out) \
    ih_csv_read_sized((path), (kind), (ncol_min), (ncol_max), (flags), (out), sizeof *(out))
/* The column named name, or -1 (absent, or no header). */
IH_API int ih_csv_col(const ih_csv *c, const char *name);
/* Release what ih_csv_read allocated (the struct itself is the caller's). */
IH_API void ih_csv_free(ih_csv *c);

/* A decimal floating-point number (sign, digits, point, exponent; no hex, inf or nan) spanning s
 * but for surrounding blanks, finite: 0 with *out, or -1. */
IH_API int ih_parse_double(const char *s, double *out);
/* A decimal integer in [lo, hi], the same way: 0 with *out, or -1. */
IH_API int ih_parse_long(const char *s, long lo, long hi, long *out);

/* A user's value as messages echo it: s itself when at most IH_ECHO_MAX characters, else its first
 * IH_ECHO_MAX characters and "...(N characters)" in buf (len >= IH_ECHO_LEN; a smaller buf: s). */
#define IH_ECHO_MAX 60
#define IH_ECHO_LEN 100 /* IH_ECHO_MAX + 40 */
IH_API const char *ih_echo(const char *s, char *buf, size_t len);

/* The FNV-1a step (64 bit: h ^= byte, h *= 1099511628211) over n bytes, continuing from h: the
 * fingerprints of inputs and plans start at IH_FNV_START, which is one digit short of FNV's
 * published offset basis 14695981039346656037 (kept: every fingerprint written depends on it). */
#define IH_FNV_START 1469598103934665603ULL
IH_API unsigned long long ih_fnv(unsigned long long h, const void *p, size_t n);
/* The same over a file's text as ih_read_text reads it (with its terminator); a missing or
 * unreadable file hashes as "?", no path ("" or NULL) as "-". */
IH_API unsigned long long ih_fnv_file(unsigned long long h, const char *path);

#endif
