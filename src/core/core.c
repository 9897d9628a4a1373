/* Error text and strict number parsing.
 * Invariants: the error text is per thread (several runs may live at once); a parsed number is
 * exactly what its text says in decimal (strtod alone also takes hex, inf and nan). */
#include "core/core.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static _Thread_local char last_error[8192]; /* room for a PATH_MAX path and the valid range after it */
const char *ih_last_error(void) { return last_error; }
const char *ih_version(void) { return IH_VERSION; }
void ih_free(void *p) { free(p); }
void ih_set_error(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(last_error, sizeof last_error, fmt, ap);
    va_end(ap);
    for (char *c = last_error; *c; c++) /* one line, whatever a file name or a value holds */
        if ((unsigned char)*c < 0x20 || *c == 0x7f) *c = '?';
}

void ih_set_error_text(const char *text) { ih_set_error("%s", text ? text : ""); }

/* [+-] digits [. digits] [(e|E) [+-] digits], at least one mantissa digit. */
static int decimal_shape(const char *s, const char *e) {
    int digits = 0;
    if (s < e && (*s == '+' || *s == '-')) s++;
    while (s < e && isdigit((unsigned char)*s)) { s++; digits++; }
    if (s < e && *s == '.') {
        s++;
        while (s < e && isdigit((unsigned char)*s)) { s++; digits++; }
    }
    if (!digits) return 0;
    if (s < e && (*s == 'e' || *s == 'E')) {
        s++;
        if (s < e && (*s == '+' || *s == '-')) s++;
        if (!(s < e && isdigit((unsigned char)*s))) return 0;
        while (s < e && isdigit((unsigned char)*s)) s++;
    }
    return s == e;
}

static const char *span(const char *s, const char **end) {
    while (isspace((unsigned char)*s)) s++;
    const char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) e--;
    *end = e;
    return s;
}

int core_parse_double(const char *s, double *out) {
    const char *e, *b = span(s, &e);
    if (!decimal_shape(b, e)) return -1;
    char *stop;
    errno = 0;
    double v = strtod(b, &stop);
    if (stop != e || !isfinite(v) || (errno == ERANGE && fabs(v) > 1.0)) return -1;
    *out = v;
    return 0;
}

int core_parse_long(const char *s, long lo, long hi, long *out) {
    const char *e, *b = span(s, &e);
    const char *d = b + (b < e && (*b == '+' || *b == '-'));
    if (d == e) return -1;
    for (const char *c = d; c < e; c++)
        if (!isdigit((unsigned char)*c)) return -1;
    char *stop;
    errno = 0;
    long v = strtol(b, &stop, 10);
    if (stop != e || errno == ERANGE || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

/* A caller's struct of another size (built against another header): refused before it is written. */
ih_status ih_check_size(const char *fn, const char *what, size_t given, size_t mine) {
    if (given == mine) return IH_OK;
    ih_set_error("%s: %s is %zu bytes, this library's (ihsim %s, soversion %d) is %zu: the program was built "
                 "against another ihsim/ihsim.h (rebuild it)", fn, what, given, IH_VERSION, IH_SOVERSION, mine);
    return IH_ERR_INPUT;
}
