/* .tir property file reader (MF-Tyre 5.x / PAC2002 / MF 5.2 layout).
 * Invariants: '!' starts a comment line and '$' an inline comment; values may be quoted strings;
 * CRLF line ends are accepted; key-less tables (e.g. [SHAPE], [BOTTOMING_CURVE]) and unknown
 * sections are skipped; a line that is neither is reported as FILE:LINE. Only the keys of
 * mf_tyre are read; a known key with a non-numeric value is an error. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "tyre/mf.h"

#define K(name) { #name, offsetof(mf_tyre, name) }
static const struct { const char *name; size_t off; } keys[] = {
    { "UNLOADED_RADIUS", offsetof(mf_tyre, R0) }, K(FNOMIN), K(VXLOW), { "VERTICAL_STIFFNESS", offsetof(mf_tyre, Kz) },
    { "VERTICAL_DAMPING", offsetof(mf_tyre, Cz_damp) },
    K(LFZO), K(LCX), K(LMUX), K(LEX), K(LKX), K(LHX), K(LVX), K(LCY), K(LMUY), K(LEY), K(LKY), K(LHY), K(LVY),
    K(LXAL), K(LYKA), K(LVYKA),
    K(PCX1), K(PDX1), K(PDX2), K(PEX1), K(PEX2), K(PEX3), K(PEX4), K(PKX1), K(PKX2), K(PKX3), K(PHX1), K(PHX2),
    K(PVX1), K(PVX2), K(RBX1), K(RBX2), K(RCX1), K(REX1), K(REX2), K(RHX1),
    K(PCY1), K(PDY1), K(PDY2), K(PDY3), K(PEY1), K(PEY2), K(PEY3), K(PEY4), K(PKY1), K(PKY2), K(PKY3), K(PHY1),
    K(PHY2), K(PHY3), K(PVY1), K(PVY2), K(RBY1), K(RBY2), K(RBY3), K(RCY1), K(REY1), K(REY2), K(RHY1), K(RHY2),
    K(RVY1), K(RVY2), K(RVY3), K(RVY4), K(RVY5), K(RVY6),
};

static void defaults(mf_tyre *t) {
    memset(t, 0, sizeof *t);
    double *scale[] = { &t->LFZO, &t->LCX, &t->LMUX, &t->LEX, &t->LKX, &t->LHX, &t->LVX, &t->LCY, &t->LMUY,
                        &t->LEY, &t->LKY, &t->LHY, &t->LVY, &t->LXAL, &t->LYKA, &t->LVYKA };
    for (size_t i = 0; i < sizeof scale / sizeof scale[0]; i++) *scale[i] = 1.0;
    t->VXLOW = 1.0;
    t->RCX1 = t->RCY1 = 1.0;
}

static char *trim(char *s) {
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
    return s;
}

/* One "KEY = value" line in a section whose keys matter. 0 ok, -1 malformed. */
static int parse_assignment(mf_tyre *t, char *line, const char *path, int lineno, char *err, size_t errlen) {
    char *eq = strchr(line, '=');
    *eq = '\0';
    char *key = trim(line), *val = trim(eq + 1);
    if (!*key) { snprintf(err, errlen, "%s:%d: '=' without a key", path, lineno); return -1; }
    if (!strcasecmp(key, "FE_METHOD")) {
        t->fe_method = strstr(val, "YES") != NULL || strstr(val, "yes") != NULL;
        return 0;
    }
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        if (strcasecmp(key, keys[i].name) != 0) continue;
        char *end;
        errno = 0;
        double v = strtod(val, &end);
        if (end == val || *trim(end) != '\0' || !isfinite(v)) {
            snprintf(err, errlen, "%s:%d: %s = '%s' is not a number", path, lineno, key, val);
            return -1;
        }
        *(double *)((char *)t + keys[i].off) = v;
        return 0;
    }
    return 0; /* a key ihsim does not use */
}

static int parse_line(mf_tyre *t, char *raw, int *in_table, const char *path, int lineno, char *err, size_t errlen) {
    raw[strcspn(raw, "\r\n")] = '\0';
    char *line = trim(raw);
    if (*line == '!' || *line == '\0') return 0;
    char *dollar = strchr(line, '$');
    if (dollar) *dollar = '\0';
    line = trim(line);
    if (*line == '\0') return 0;
    if (*line == '[') {
        if (!strchr(line, ']')) { snprintf(err, errlen, "%s:%d: section header without ']'", path, lineno); return -1; }
        *in_table = 0;
        return 0;
    }
    if (strchr(line, '=')) return parse_assignment(t, line, path, lineno, err, errlen);
    /* key-less table rows: numbers, or a {header} line */
    char *end;
    if (*line == '{' || (strtod(line, &end), end != line)) { *in_table = 1; return 0; }
    snprintf(err, errlen, "%s:%d: expected KEY = value, a [SECTION], a table row or a comment: '%.40s'", path, lineno, line);
    return -1;
}

int mf_read_tir(const char *path, mf_tyre *t, char *err, size_t errlen) {
    defaults(t);
    snprintf(t->path, sizeof t->path, "%s", path);
    FILE *f = fopen(path, "r");
    if (!f) { snprintf(err, errlen, "%s: cannot open tyre file: %s", path, strerror(errno)); return -1; }
    char buf[1024];
    int lineno = 0, in_table = 0, rc = 0;
    while (rc == 0 && fgets(buf, sizeof buf, f)) {
        lineno++;
        rc = parse_line(t, buf, &in_table, path, lineno, err, errlen);
    }
    fclose(f);
    if (rc != 0) return -1;
    if (!(t->FNOMIN > 0) || !(t->R0 > 0)) {
        snprintf(err, errlen, "%s: FNOMIN and UNLOADED_RADIUS must be given and > 0", path);
        return -1;
    }
    if (t->PDX1 == 0 || t->PDY1 == 0 || t->PKY1 == 0) {
        snprintf(err, errlen, "%s: PDX1, PDY1 and PKY1 must be given (no longitudinal or lateral coefficients?)", path);
        return -1;
    }
    return 0;
}
