/* .tir property file reader (MF-Tyre 5.x / PAC2002 / MF 5.2 layout).
 * Invariants: '!' starts a comment line and '$' an inline comment; values may be quoted strings;
 * lines of any length, CRLF line ends and a UTF-8 byte-order mark are accepted; key-less tables
 * (e.g. [SHAPE], [BOTTOMING_CURVE]) and unknown sections are skipped; anything else that is not
 * KEY = value is reported as FILE:LINE, as is a NUL byte. Every key ihsim uses is a decimal number
 * within a stated range (finite, no hex); the version (FITTYP, PROPERTY_FILE_FORMAT) and the units
 * ([UNITS]) are checked, and a file ihsim does not implement is refused. A returned tyre passed
 * every check. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/core.h"
#include "core/text.h"
#include "tyre/mf.h"


/* Key, field, valid range (|lo, hi| inclusive), and whether zero is forbidden. */
typedef struct { const char *name; size_t off; double lo, hi; int nonzero; } tir_key;
#define K(name, lo, hi) { #name, offsetof(mf_tyre, name), lo, hi, 0 }
#define KNZ(name, lo, hi) { #name, offsetof(mf_tyre, name), lo, hi, 1 }
#define SCALE(name) K(name, 0, 100)
static const tir_key keys[] = {
    { "UNLOADED_RADIUS", offsetof(mf_tyre, R0), 0.05, 3.0, 1 }, K(FNOMIN, 10, 1e6), K(VXLOW, 1e-3, 10),
    { "VERTICAL_STIFFNESS", offsetof(mf_tyre, Kz), 0, 1e9, 0 }, { "VERTICAL_DAMPING", offsetof(mf_tyre, Cz_damp), 0, 1e7, 0 },
    K(KPUMIN, -10, 0), K(KPUMAX, 0, 10), K(ALPMIN, -1.5707963, 0), K(ALPMAX, 0, 1.5707963), K(FZMIN, 0, 1e7),
    K(FZMAX, 0, 1e7),
    KNZ(LFZO, 0, 100), SCALE(LCX), SCALE(LMUX), SCALE(LEX), SCALE(LKX), SCALE(LHX), SCALE(LVX), SCALE(LCY), SCALE(LMUY),
    SCALE(LEY), SCALE(LKY), SCALE(LHY), SCALE(LVY), SCALE(LXAL), SCALE(LYKA), SCALE(LVYKA),
    KNZ(PCX1, 0, 3), KNZ(PDX1, -5, 5), K(PDX2, -10, 10), K(PEX1, -100, 100), K(PEX2, -100, 100), K(PEX3, -100, 100),
    K(PEX4, -100, 100), KNZ(PKX1, -1000, 1000), K(PKX2, -1000, 1000), K(PKX3, -100, 100), K(PHX1, -1, 1), K(PHX2, -1, 1),
    K(PVX1, -1, 1), K(PVX2, -1, 1), K(RBX1, -1000, 1000), K(RBX2, -1000, 1000), K(RCX1, -10, 10), K(REX1, -100, 100),
    K(REX2, -100, 100), K(RHX1, -1, 1),
    KNZ(PCY1, 0, 3), KNZ(PDY1, -5, 5), K(PDY2, -10, 10), K(PDY3, -100, 100), K(PEY1, -100, 100), K(PEY2, -100, 100),
    K(PEY3, -100, 100), K(PEY4, -1000, 1000), KNZ(PKY1, -1000, 1000), KNZ(PKY2, 0, 100), K(PKY3, -100, 100),
    K(PHY1, -1, 1), K(PHY2, -1, 1), K(PHY3, -10, 10), K(PVY1, -1, 1), K(PVY2, -1, 1), K(RBY1, -1000, 1000),
    K(RBY2, -1000, 1000), K(RBY3, -10, 10), K(RCY1, -10, 10), K(REY1, -100, 100), K(REY2, -100, 100), K(RHY1, -1, 1),
    K(RHY2, -1, 1), K(RVY1, -10, 10), K(RVY2, -10, 10), K(RVY3, -100, 100), K(RVY4, -1000, 1000), K(RVY5, -100, 100),
    K(RVY6, -1000, 1000),
};
#define NKEYS (sizeof keys / sizeof keys[0])

typedef struct {
    mf_tyre *t;
    const char *path;
    char *err;
    size_t errlen;
    int line;
    int seen[NKEYS];              /* line of each key, 0 if absent */
    int fittyp_line, fe_line, format_line;
    char fe[32], format[64];
} tir_ctx;

__attribute__((format(printf, 3, 4))) static int fail(tir_ctx *c, int line, const char *fmt, ...) {
    char msg[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (line > 0) snprintf(c->err, c->errlen, "%s:%d: %s", c->path, line, msg);
    else snprintf(c->err, c->errlen, "%s: %s", c->path, msg);
    return -1;
}

static void defaults(mf_tyre *t) {
    memset(t, 0, sizeof *t);
    double *scale[] = { &t->LFZO, &t->LCX, &t->LMUX, &t->LEX, &t->LKX, &t->LHX, &t->LVX, &t->LCY, &t->LMUY,
                        &t->LEY, &t->LKY, &t->LHY, &t->LVY, &t->LXAL, &t->LYKA, &t->LVYKA };
    for (size_t i = 0; i < sizeof scale / sizeof scale[0]; i++) *scale[i] = 1.0;
    t->VXLOW = 1.0;
    t->RCX1 = t->RCY1 = 1.0;
    t->KPUMIN = t->ALPMIN = -HUGE_VAL;
    t->KPUMAX = t->ALPMAX = t->FZMAX = HUGE_VAL;
    t->clamp = 1;
}

static char *trim(char *s) {
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
    return s;
}

/* A quoted or bare string value, unquoted, upper case, into out. */
static void string_value(const char *val, char *out, size_t len) {
    size_t n = 0;
    for (const char *s = val; *s && n + 1 < len; s++)
        if (*s != '\'' && *s != '"') out[n++] = (char)toupper((unsigned char)*s);
    out[n] = '\0';
    char *b = trim(out);
    memmove(out, b, strlen(b) + 1);
}

/* [UNITS]: ihsim reads SI files only (a millimetre file would be read 1000x too large). The
 * value must be one of the SI spellings exactly (case aside): 'METERX' is not a unit. */
static int check_unit(tir_ctx *c, const char *key, const char *val) {
    static const char *const want[][7] = { { "LENGTH", "meter", "meters", "metre", "metres", "m", NULL },
                                           { "FORCE", "newton", "newtons", "n", NULL, NULL, NULL },
                                           { "ANGLE", "radian", "radians", "rad", NULL, NULL, NULL },
                                           { "MASS", "kg", "kilogram", "kilograms", NULL, NULL, NULL },
                                           { "TIME", "second", "seconds", "s", "sec", NULL, NULL } };
    char v[64];
    string_value(val, v, sizeof v);
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        if (strcasecmp(key, want[i][0]) != 0) continue;
        char valid[128] = "";
        size_t n = 0;
        for (int k = 1; k < 7 && want[i][k]; k++) {
            if (!strcasecmp(v, want[i][k])) return 0;
            n += (size_t)snprintf(valid + n, sizeof valid - n, "%s'%s'", k > 1 ? ", " : "", want[i][k]);
        }
        return fail(c, c->line, "[UNITS] %s = '%s': ihsim reads .tir files in SI units only (valid: %s); convert "
                                "the file", key, v, valid);
    }
    return 0;
}

static int assign_number(tir_ctx *c, size_t i, const char *key, const char *val) {
    double v;
    const tir_key *k = &keys[i];
    int bad = core_parse_double(val, &v) != 0;
    if (bad || !(v >= k->lo && v <= k->hi) || (k->nonzero && v == 0.0)) { /* the range is formatted for messages only */
        char range[96];
        snprintf(range, sizeof range, "a decimal number in [%g, %g]%s", k->lo, k->hi, k->nonzero ? ", not 0" : "");
        if (bad) return fail(c, c->line, "%s = '%s' is not a number (valid: %s)", key, val, range);
        return fail(c, c->line, "%s = %s is out of range (valid: %s)", key, val, range);
    }
    if (c->seen[i]) return fail(c, c->line, "%s is set twice (first at line %d)", key, c->seen[i]);
    *(double *)((char *)c->t + k->off) = v;
    c->seen[i] = c->line;
    return 0;
}

/* One "KEY = value" line. */
static int parse_assignment(tir_ctx *c, char *line, const char *section) {
    char *eq = strchr(line, '=');
    *eq = '\0';
    char *key = trim(line), *val = trim(eq + 1);
    if (!*key) return fail(c, c->line, "'=' without a key");
    if (!strcasecmp(section, "UNITS")) return check_unit(c, key, val);
    if (!strcasecmp(key, "FE_METHOD")) { string_value(val, c->fe, sizeof c->fe); c->fe_line = c->line; return 0; }
    if (!strcasecmp(key, "PROPERTY_FILE_FORMAT")) {
        string_value(val, c->format, sizeof c->format);
        c->format_line = c->line;
        return 0;
    }
    if (!strcasecmp(key, "FITTYP")) {
        long v;
        char raw[64];
        string_value(val, raw, sizeof raw);
        if (core_parse_long(raw, 0, 1000, &v) != 0) return fail(c, c->line, "FITTYP = %s is not a whole number", val);
        c->t->fittyp = (int)v;
        c->fittyp_line = c->line;
        return 0;
    }
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcasecmp(key, keys[i].name)) return assign_number(c, i, key, val);
    return 0; /* a key ihsim does not use */
}

/* One line of the text (core_read_text has refused NUL bytes and removed a byte-order mark). */
static int parse_line(tir_ctx *c, char *raw, char *section, size_t seclen) {
    raw[strcspn(raw, "\r")] = '\0';
    char *line = trim(raw);
    if (*line == '!' || *line == '\0') return 0;
    char *dollar = strchr(line, '$');
    if (dollar) *dollar = '\0';
    line = trim(line);
    if (*line == '\0') return 0;
    if (*line == '[') {
        char *close = strchr(line, ']');
        if (!close) return fail(c, c->line, "section header without ']'");
        *close = '\0';
        snprintf(section, seclen, "%s", trim(line + 1));
        return 0;
    }
    if (strchr(line, '=')) return parse_assignment(c, line, section);
    /* key-less table rows: numbers, or a {header} line */
    char *end;
    if (*line == '{' || (strtod(line, &end), end != line)) return 0;
    return fail(c, c->line, "expected KEY = value, a [SECTION], a table row or a comment: '%.40s'", line);
}

/* The versions ihsim implements (docs/HANDLING.md): FITTYP 5 (MF-Tyre 5.0/5.1, read with the
 * PAC2002 equations, which MSC documents as backward compatible with MF-Tyre 5.x files), 6 (MF 5.2)
 * and 21 (MF-Swift 1.x, whose steady state is MF 5.2); without FITTYP, PROPERTY_FILE_FORMAT
 * 'PAC2002' or 'MF_05'. MF 6.x (60-62, 70) and motorcycle (51, 52) files are refused. */
static int check_version(tir_ctx *c) {
    int f = c->t->fittyp;
    if (c->fittyp_line) {
        if (f == 5 || f == 6 || f == 21) return 0;
        return fail(c, c->fittyp_line, "FITTYP = %d: ihsim implements MF-Tyre 5.0/5.1 (FITTYP 5) and MF 5.2 (6, 21); "
                                       "MF 6.x and other versions are not read", f);
    }
    if (!strcmp(c->format, "PAC2002") || !strcmp(c->format, "MF_05")) {
        c->t->fittyp = !strcmp(c->format, "MF_05") ? 5 : 6;
        return 0;
    }
    return fail(c, c->format_line, "no FITTYP and PROPERTY_FILE_FORMAT = '%s': ihsim needs a MF 5.x file (FITTYP 5, 6 or "
                                   "21, or PROPERTY_FILE_FORMAT 'PAC2002' / 'MF_05')", c->format);
}

/* FE_METHOD 'YES' friction ellipse, 'NO' weighting functions; absent: the weighting functions
 * when the file has their coefficients (RBX1, RBY1), else the ellipse (MSC's PAC2002 rule). */
static int combined_method(tir_ctx *c) {
    if (c->fe_line) {
        if (!strcmp(c->fe, "YES")) c->t->combined = MF_COMBINED_ELLIPSE;
        else if (!strcmp(c->fe, "NO")) c->t->combined = MF_COMBINED_WEIGHTING;
        else return fail(c, c->fe_line, "FE_METHOD = '%s' (valid: 'YES', 'NO')", c->fe);
        return 0;
    }
    c->t->combined = c->t->RBX1 != 0.0 && c->t->RBY1 != 0.0 ? MF_COMBINED_WEIGHTING : MF_COMBINED_ELLIPSE;
    return 0;
}

static int line_of(const tir_ctx *c, const char *name) {
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(keys[i].name, name)) return c->seen[i];
    return 0;
}

/* A file without FZMAX is valid up to 10 x FNOMIN (a truck tyre's loads stay within 3 x); above
 * it the load is clamped like any range limit. Over that range and the slip ranges the Magic
 * Formula must give finite forces: a file whose load terms overflow (PKX3 = 6 with FNOMIN = 80 N
 * makes exp(PKX3 dfz) infinite at 30 kN) is refused here, not met as NaN forces in a run. */
static int finite_forces(tir_ctx *c) {
    mf_tyre *t = c->t;
    if (!line_of(c, "FZMAX")) t->FZMAX = 10.0 * t->FNOMIN;
    if (!(t->FZMIN < t->FZMAX)) return fail(c, line_of(c, "FNOMIN"), "FZMIN must be below 10 x FNOMIN when FZMAX is not given");
    double klo = isfinite(t->KPUMIN) ? t->KPUMIN : -1.0, khi = isfinite(t->KPUMAX) ? t->KPUMAX : 1.0;
    double alo = isfinite(t->ALPMIN) ? t->ALPMIN : -0.5, ahi = isfinite(t->ALPMAX) ? t->ALPMAX : 0.5;
    for (int i = 1; i <= 10; i++) {
        double fz = fmax(t->FZMIN, 0.0) + (t->FZMAX - fmax(t->FZMIN, 0.0)) * i / 10.0;
        for (int j = 0; j <= 4; j++)
            for (int l = 0; l <= 2; l++) {
                double k = klo + (khi - klo) * j / 4.0, a = alo + (ahi - alo) * l / 2.0, fx, fy;
                mf_forces(t, fz, k, a, 1.0, &fx, &fy);
                if (!isfinite(fx) || !isfinite(fy))
                    return fail(c, line_of(c, "FNOMIN"), "the Magic Formula gives no finite force at Fz = %.4g N, kappa = %.3g, "
                                "alpha = %.3g rad (within the file's ranges; FNOMIN = %g N): check its load terms", fz, k, a, t->FNOMIN);
            }
    }
    return 0;
}

static int check_required(tir_ctx *c) {
    static const char *const need[] = { "FNOMIN", "UNLOADED_RADIUS", "PCX1", "PDX1", "PKX1", "PCY1", "PDY1", "PKY1", "PKY2" };
    for (size_t i = 0; i < sizeof need / sizeof need[0]; i++)
        if (!line_of(c, need[i])) return fail(c, 0, "%s must be given (docs/FILES.md lists the .tir keys ihsim reads)", need[i]);
    const mf_tyre *t = c->t;
    if (!(t->FZMIN < t->FZMAX)) return fail(c, line_of(c, "FZMAX"), "FZMIN must be below FZMAX");
    return 0;
}

/* A file fitted on one sign of slip only (measured braking: KPUMAX = 0) would clamp the other
 * sign at zero slip: no drive force at all, and a driven wheel spins up without bound. Such a
 * one-sided range, or one whose short side is less than a quarter of its long one (KPUMAX = 0.001
 * behaves as 0), is mirrored: the short side is taken as long as the other (the pure-slip forces
 * are odd in kappa and alpha to first order, Pacejka sec. 4.3.2), and the tyre keeps a note that
 * every run reports. An empty range (min = max) is an error. */
static int mirror_one_sided(tir_ctx *c) {
    mf_tyre *t = c->t;
    size_t k = 0;
    struct { const char *lo_name, *hi_name; double *lo, *hi; } r[2] = {
        { "KPUMIN", "KPUMAX", &t->KPUMIN, &t->KPUMAX }, { "ALPMIN", "ALPMAX", &t->ALPMIN, &t->ALPMAX } };
    for (int i = 0; i < 2; i++) {
        double lo = *r[i].lo, hi = *r[i].hi;
        if (!(lo < hi))
            return fail(c, line_of(c, r[i].hi_name), "%s = %g is not above %s = %g: an empty validity range", r[i].hi_name, hi,
                        r[i].lo_name, lo);
        if (!isfinite(lo) || !isfinite(hi) || (hi >= 0.25 * -lo && -lo >= 0.25 * hi)) continue;
        int short_hi = hi < 0.25 * -lo;
        const char *which = short_hi ? r[i].hi_name : r[i].lo_name;
        if (short_hi) *r[i].hi = -lo;
        else *r[i].lo = -hi;
        k += (size_t)snprintf(t->note + k, k < sizeof t->note ? sizeof t->note - k : 0,
                              "%s%s:%d: %s = %g covers one sign only; range mirrored to %g..%g", k ? "; " : "", c->path,
                              line_of(c, which), which, short_hi ? hi : lo, *r[i].lo, *r[i].hi);
    }
    return 0;
}

void mf_write_key_reference(FILE *out) {
    fprintf(out, "## Tyre property files (.tir)\n\nMagic Formula 5.2 / PAC2002 files (FITTYP 5, 6 or 21, or PROPERTY_FILE_FORMAT "
                 "'PAC2002' / 'MF_05'; MF 6.x is refused), in SI units ([UNITS] LENGTH 'meter', FORCE 'newton', ANGLE "
                 "'radian(s)', MASS 'kg', TIME 'second'). FNOMIN, UNLOADED_RADIUS, PCX1, PDX1, PKX1, PCY1, PDY1, PKY1 and PKY2 "
                 "are required; every other key ihsim reads defaults to 1 (scaling factors LFZO..LVYKA, RCX1, RCY1, VXLOW) or "
                 "0, except FZMAX: without it the file is valid up to 10 x FNOMIN. The file must give finite forces over its "
                 "load and slip ranges (checked when it is read). A key not listed is read over (moments, camber and turn "
                 "slip are not modelled). Each value must be a decimal number within:\n\n| key | valid range | zero allowed |\n|---|---|---|\n");
    for (size_t i = 0; i < NKEYS; i++)
        fprintf(out, "| `%s` | %g .. %g | %s |\n", keys[i].name, keys[i].lo, keys[i].hi, keys[i].nonzero ? "no" : "yes");
    fprintf(out, "\nA validity range that covers one sign only (KPUMAX = 0, say) is mirrored, with a note "
                 "(docs/HANDLING.md).\n\n");
}

/* Parse text (NUL-terminated, modified in place) as the .tir file `path`. */
static int read_text(const char *path, char *text, mf_tyre *t, char *err, size_t errlen) {
    defaults(t);
    snprintf(t->path, sizeof t->path, "%s", path);
    tir_ctx c;
    memset(&c, 0, sizeof c);
    c.t = t;
    c.path = path;
    c.err = err;
    c.errlen = errlen;
    char section[128] = "";
    int rc = 0;
    for (char *s = text, *nl; rc == 0 && s && *s; s = nl ? nl + 1 : NULL) {
        nl = strchr(s, '\n');
        if (nl) *nl = '\0';
        c.line++;
        rc = parse_line(&c, s, section, sizeof section);
    }
    if (rc == 0 && c.line == 0) rc = fail(&c, 0, "empty tyre file");
    if (rc == 0) rc = check_version(&c);
    if (rc == 0) rc = combined_method(&c);
    if (rc == 0) rc = check_required(&c);
    if (rc == 0) rc = mirror_one_sided(&c);
    if (rc == 0) rc = finite_forces(&c);
    return rc;
}

/* Files read before, by path and exact content (so an edited file is read afresh): a batch loads
 * the same tyres for every run, and the vehicle's check and the handling model each read them;
 * each is parsed once per process. Guarded for runs in several threads. */
#define TIR_CACHE 8
static struct { char path[1024]; char *text; size_t len; mf_tyre t; } tir_cache[TIR_CACHE];
static int tir_next;
static pthread_mutex_t tir_lock = PTHREAD_MUTEX_INITIALIZER;

static int cache_get(const char *path, const char *text, size_t len, mf_tyre *t) {
    int hit = 0;
    pthread_mutex_lock(&tir_lock);
    for (int i = 0; i < TIR_CACHE && !hit; i++)
        if (tir_cache[i].text && tir_cache[i].len == len && !strcmp(tir_cache[i].path, path) && !memcmp(tir_cache[i].text, text, len)) {
            *t = tir_cache[i].t;
            hit = 1;
        }
    pthread_mutex_unlock(&tir_lock);
    return hit;
}

/* Keep the parsed tyre t of text (which the cache takes over). */
static void cache_put(const char *path, char *text, size_t len, const mf_tyre *t) {
    pthread_mutex_lock(&tir_lock);
    int i = tir_next;
    tir_next = (tir_next + 1) % TIR_CACHE;
    free(tir_cache[i].text);
    snprintf(tir_cache[i].path, sizeof tir_cache[i].path, "%s", path);
    tir_cache[i].text = text;
    tir_cache[i].len = len;
    tir_cache[i].t = *t;
    pthread_mutex_unlock(&tir_lock);
}

int mf_read_tir(const char *path, mf_tyre *t, char *err, size_t errlen) {
    char *text = NULL;
    size_t len = 0;
    if (core_read_text(path, "tyre", &text, &len, err, errlen) != 0) return -1;
    if (strlen(path) < sizeof tir_cache[0].path && cache_get(path, text, len, t)) { free(text); return 0; }
    char *keep = malloc(len + 1); /* read_text cuts the text into lines: the cache keeps a copy */
    if (keep) memcpy(keep, text, len + 1);
    int rc = read_text(path, text, t, err, errlen);
    free(text);
    if (rc == 0 && keep && strlen(path) < sizeof tir_cache[0].path) cache_put(path, keep, len, t);
    else free(keep);
    return rc;
}

int mf_read_tir_text(const char *name, const char *data, size_t len, mf_tyre *t, char *err, size_t errlen) {
    if (core_check_text(name, data, len, err, errlen) != 0) return -1;
    char *text = malloc(len + 1);
    if (!text) { snprintf(err, errlen, "%s: out of memory", name); return -1; }
    memcpy(text, data, len);
    text[len] = '\0';
    size_t off = len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB && (unsigned char)text[2] == 0xBF ? 3 : 0;
    int rc = read_text(name, text + off, t, err, errlen);
    free(text);
    return rc;
}
