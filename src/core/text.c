/* Whole-file reading with the input checks (text.h).
 * Invariants: a returned text is NUL-terminated, holds no other NUL byte and no leading BOM; the
 * file was a regular file no larger than CORE_TEXT_MAX. */
#include "core/text.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

int core_check_text(const char *name, const char *text, size_t len, char *err, size_t errlen) {
    const char *nul = memchr(text, '\0', len);
    if (!nul) return 0;
    int line = 1;
    for (const char *p = text; p < nul; p++) line += *p == '\n';
    char tb[CORE_TAIL_LEN];
    snprintf(err, errlen, "%s:%d: NUL byte in the file (a binary or corrupted file?)", core_tail(name, CORE_TAIL_KEEP, tb, sizeof tb), line);
    return -1;
}

int core_read_text(const char *path, const char *kind, char **text, size_t *len, char *err, size_t errlen) {
    *text = NULL;
    *len = 0;
    /* non-blocking open: a FIFO or device is refused by fstat below instead of blocking here */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    char tb[CORE_TAIL_LEN];
    const char *shown = core_tail(path, CORE_TAIL_KEEP, tb, sizeof tb);
    if (fd < 0) { snprintf(err, errlen, "%s: cannot open %s file: %s", shown, kind, strerror(errno)); return -1; }
    struct stat st;
    FILE *f = NULL;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || !(f = fdopen(fd, "rb"))) {
        if (f) fclose(f);
        else close(fd);
        snprintf(err, errlen, "%s: not a regular file (a %s file is a text file)", shown, kind);
        return -1;
    }
    if ((unsigned long long)st.st_size > CORE_TEXT_MAX) {
        fclose(f);
        snprintf(err, errlen, "%s: %lld bytes: larger than any %s file (limit %u)", shown, (long long)st.st_size, kind,
                 CORE_TEXT_MAX);
        return -1;
    }
    size_t n = (size_t)st.st_size;
    char *buf = malloc(n + 1);
    if (!buf) { fclose(f); snprintf(err, errlen, "%s: out of memory", shown); return -1; }
    size_t got = fread(buf, 1, n, f);
    int bad = ferror(f);
    fclose(f);
    if (bad || got != n) { free(buf); snprintf(err, errlen, "%s: read error", shown); return -1; }
    buf[n] = '\0';
    if (core_check_text(path, buf, n, err, errlen) != 0) { free(buf); return -1; }
    if (n >= 3 && (unsigned char)buf[0] == 0xEF && (unsigned char)buf[1] == 0xBB && (unsigned char)buf[2] == 0xBF) {
        memmove(buf, buf + 3, n - 2); /* the UTF-8 byte-order mark, with the terminator */
        n -= 3;
    }
    *text = buf;
    *len = n;
    return 0;
}

unsigned long long core_fnv(unsigned long long h, const void *p, size_t n) {
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) { h ^= c[i]; h *= 1099511628211ULL; }
    return h;
}

unsigned long long core_fnv_file(unsigned long long h, const char *path) {
    if (!path || !path[0]) return core_fnv(h, "-", 1);
    char *text = NULL, err[256];
    size_t len = 0;
    if (core_read_text(path, "input", &text, &len, err, sizeof err) != 0) return core_fnv(h, "?", 1);
    h = core_fnv(h, text, len + 1);
    free(text);
    return h;
}

const char *core_echo(const char *s, char *buf, size_t len) {
    size_t n = strlen(s);
    if (n <= CORE_ECHO_MAX) return s;
    snprintf(buf, len, "%.*s...(%zu characters)", CORE_ECHO_MAX, s, n);
    return buf;
}

const char *core_tail(const char *s, size_t keep, char *buf, size_t len) {
    size_t n = strlen(s);
    if (n <= keep) return s;
    snprintf(buf, len, "...%s", s + n - keep);
    return buf;
}
