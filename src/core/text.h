/* Reading an input file whole, with the checks every file kind needs: a regular file (not a
 * directory, a FIFO or /dev/zero) of bounded size, no NUL bytes; a UTF-8 byte-order mark is
 * dropped. */
#ifndef IH_CORE_TEXT_H
#define IH_CORE_TEXT_H

#include <stddef.h>

#include "ihsim/ihsim_io.h"

#define CORE_TEXT_MAX IH_TEXT_MAX /* the largest input file read (bytes) */

/* Read path into a NUL-terminated heap buffer (*text, free() it; *len without the terminator).
 * kind names the file in messages ("scenario", "tyre"). 0, or -1 with "PATH[:LINE]: ..." in err. */
int core_read_text(const char *path, const char *kind, char **text, size_t *len, char *err, size_t errlen);
/* Check a text held in memory the same way (NUL bytes, reported with their line). 0 or -1. */
int core_check_text(const char *name, const char *text, size_t len, char *err, size_t errlen);

/* FNV-1a (64 bit) of n bytes, continuing from h (start: CORE_FNV_START): the fingerprints of
 * inputs and plans. */
#define CORE_FNV_START IH_FNV_START
unsigned long long core_fnv(unsigned long long h, const void *p, size_t n);
/* The same over a file's text as core_read_text reads it (with its terminator); a missing or
 * unreadable file hashes as "?", no path ("" or NULL) as "-". */
unsigned long long core_fnv_file(unsigned long long h, const char *path);

/* A user's value as messages echo it: s itself when at most CORE_ECHO_MAX characters, else its
 * first CORE_ECHO_MAX characters and "...(N characters)" in buf (len >= CORE_ECHO_LEN). */
#define CORE_ECHO_MAX IH_ECHO_MAX
#define CORE_ECHO_LEN IH_ECHO_LEN
_Static_assert(IH_ECHO_LEN == IH_ECHO_MAX + 40, "IH_ECHO_LEN: the first characters and \"...(N characters)\"");
const char *core_echo(const char *s, char *buf, size_t len);
/* A file name as messages show it: s itself when at most keep characters, else "..." and its last
 * keep characters in buf (len > keep + 3): the line number and the reason after it always fit. */
const char *core_tail(const char *s, size_t keep, char *buf, size_t len);
#define CORE_TAIL_KEEP 200 /* the characters of a long file name that messages keep */
#define CORE_TAIL_LEN (CORE_TAIL_KEEP + 8)

#endif
