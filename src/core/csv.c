/* CSV tables of numbers (csv.h). Invariants: a returned table has nrow >= 1 rows of exactly ncol
 * finite numbers; a header is the first non-comment line when it is not all numbers. */
#include "core/csv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "core/text.h"

/* Split line at commas into fields (in place; RFC 4180 quotes: a field in "..." may hold commas,
 * "" stands for "); the number of fields, of which at most max are stored. */
static int split(char *line, char **f, int max) {
    int n = 0;
    char *p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t') p++;
        char *start = p, *w = p;
        if (*p == '"') {
            start = w = ++p;
            for (; *p; p++) {
                if (*p == '"' && p[1] == '"') { *w++ = '"'; p++; }
                else if (*p == '"') { p++; break; }
                else *w++ = *p;
            }
            while (*p && *p != ',') p++;
        } else {
            while (*p && *p != ',') p++;
            w = p;
        }
        int more = *p == ',';
        *w = '\0';
        if (n < max) f[n] = start;
        n++;
        if (!more) break;
        p++;
    }
    return n;
}

/* 1 if every field is a number; with text_nan, a row that has at least one number and NaN for
 * the text fields counts too. */
static int all_numbers(char **f, int n, double *out, int text_nan) {
    int numbers = 0;
    for (int i = 0; i < n; i++) {
        if (core_parse_double(f[i], &out[i]) == 0) numbers++;
        else if (text_nan) out[i] = NAN;
        else return 0;
    }
    return numbers > 0;
}

static int keep_header(core_csv *c, char **f, int n) {
    c->names = calloc((size_t)n, sizeof *c->names);
    if (!c->names) return -1;
    for (int i = 0; i < n; i++) {
        char *s = f[i];
        while (*s == ' ' || *s == '\t') s++;
        char *e = s + strlen(s);
        while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) *--e = '\0';
        if (!(c->names[i] = strdup(s))) return -1;
    }
    return 0;
}

static int push_row(core_csv *c, const double *vals, int line, size_t *cap) {
    if (c->nrow == *cap) {
        size_t nc = *cap ? 2 * *cap : 256;
        double *nv = realloc(c->v, nc * (size_t)c->ncol * sizeof *nv);
        if (!nv) return -1;
        c->v = nv;
        int *nl = realloc(c->line, nc * sizeof *nl);
        if (!nl) return -1;
        c->line = nl;
        *cap = nc;
    }
    memcpy(c->v + c->nrow * (size_t)c->ncol, vals, sizeof(double) * (size_t)c->ncol);
    c->line[c->nrow++] = line;
    return 0;
}

int core_csv_read(const char *path, const char *kind, int ncol_min, int ncol_max, int flags, core_csv *c, char *err,
                  size_t errlen) {
    memset(c, 0, sizeof *c);
    c->size = sizeof *c;
    char *text = NULL;
    size_t len = 0, cap = 0;
    if (core_read_text(path, kind, &text, &len, err, errlen) != 0) return -1;
    if (ncol_max > CORE_CSV_MAX_COL) ncol_max = CORE_CSV_MAX_COL;
    char **f = malloc(sizeof(char *) * (size_t)ncol_max);
    double *vals = malloc(sizeof(double) * (size_t)ncol_max);
    int line = 0, rc = 0, seen = 0;
    if (!f || !vals) { snprintf(err, errlen, "%s: out of memory", path); rc = -1; }
    for (char *s = text, *nl; rc == 0 && s && *s; s = nl ? nl + 1 : NULL) {
        nl = strchr(s, '\n');
        if (nl) *nl = '\0';
        line++;
        char *t = s + strspn(s, " \t\r");
        if (*t == '\0' || *t == '#') continue;
        int n = split(s, f, ncol_max);
        if (n < ncol_min || n > ncol_max || (c->ncol && n != c->ncol)) {
            snprintf(err, errlen, "%s:%d: %d fields (valid: %d%s%d numbers per row, the same in every row)", path, line, n,
                     ncol_min, ncol_min == ncol_max ? "" : " to ", ncol_min == ncol_max ? ncol_min : ncol_max);
            rc = -1;
        } else if (!(seen || c->names) ? !all_numbers(f, n, vals, 0) : !all_numbers(f, n, vals, flags & CORE_CSV_TEXT_NAN)) {
            if (seen || c->names) {
                snprintf(err, errlen, "%s:%d: a field is not a decimal number (no hex, inf or nan)", path, line);
                rc = -1;
            } else if (keep_header(c, f, n) != 0) rc = -1;
            else c->ncol = n;
        } else {
            c->ncol = n;
            seen = 1;
            if (push_row(c, vals, line, &cap) != 0) { snprintf(err, errlen, "%s: out of memory", path); rc = -1; }
        }
    }
    free(text);
    free(f);
    free(vals);
    if (rc == 0 && c->nrow == 0) { snprintf(err, errlen, "%s: no rows of numbers in the %s", path, kind); rc = -1; }
    if (rc != 0) core_csv_free(c);
    return rc;
}

int core_csv_col(const core_csv *c, const char *name) {
    for (int i = 0; c->names && i < c->ncol; i++)
        if (!strcmp(c->names[i], name)) return i;
    return -1;
}

void core_csv_free(core_csv *c) {
    for (int i = 0; c->names && i < c->ncol; i++) free(c->names[i]);
    free(c->names);
    free(c->v);
    free(c->line);
    memset(c, 0, sizeof *c);
}
