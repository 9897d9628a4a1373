/* INI reading with a declared schema (see ini.h).
 * Invariants: a key is stored only after it parsed and passed its range check; the first error
 * stops the parse and is the one reported; every stored key has a ihini_seen entry with its line;
 * a message shows at most the last 200 characters of the file name, so LINE and the reason fit. */
#include "io/ini.h"

#include "core/core.h"
#include "core/text.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>


/* dst := the first n characters of src (at most size - 1), terminated (snprintf's "%s" is ~50x slower). */
static void put_str(char *dst, size_t size, const char *src, size_t n) {
    if (n >= size) n = size - 1;
    memcpy(dst, src, n);
    dst[n] = '\0';
}

/* inih's line buffer := the first n characters of src and a newline. */
static void put_line(char *str, int num, const char *src, size_t n) {
    if (n > (size_t)num - 2) n = (size_t)num - 2;
    memcpy(str, src, n);
    str[n] = '\n';
    str[n + 1] = '\0';
}

#define IHINI_FILE_SHOWN 200 /* characters of a file name in messages: 200 + 800 of msg < sizeof err */

int ihini_fail(ihini_ctx *ctx, int line, const char *fmt, ...) {
    if (ctx->failed) return -1; /* keep the first message */
    char msg[800];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    char fb[IHINI_FILE_SHOWN + 8];
    const char *file = core_tail(ctx->file, IHINI_FILE_SHOWN, fb, sizeof fb); /* LINE and msg always fit in err */
    if (line < 0) snprintf(ctx->err, sizeof ctx->err, "--set: %s (applied to %s)", msg, file);
    else if (line > 0) snprintf(ctx->err, sizeof ctx->err, "%s:%d: %s", file, line, msg);
    else snprintf(ctx->err, sizeof ctx->err, "%s: %s", file, msg);
    ctx->failed = 1;
    return -1;
}

/* The physical floor of a dimension (docs/FILES.md): a nonzero length, area or volume below 1 nm,
 * 1 nm^2, 1 nm^3 describes nothing physical and (as a subnormal number) stalls the solvers. */
double ihini_floor(const char *unit) {
    if (!strcmp(unit, "m")) return 1e-9;
    if (!strcmp(unit, "m^2")) return 1e-18;
    if (!strcmp(unit, "m^3")) return 1e-27;
    return DBL_MIN; /* every other unit: no subnormal number */
}

/* The floor of a key: its unit's, except for the solver's absolute tolerances (atol_*), which are
 * error sizes, not physical ones (they keep only the subnormal floor). */
static double key_floor(const ihini_key *k) { return strncmp(k->name, "atol", 4) ? ihini_floor(k->unit ? k->unit : "") : DBL_MIN; }

void ihini_range_text(const ihini_key *k, char *buf, size_t len) {
    const char *unit = k->unit && strcmp(k->unit, "-") ? k->unit : ""; /* "-": dimensionless, no unit to print */
    if (k->kind == IHINI_ENUM) {
        size_t used = (size_t)snprintf(buf, len, "one of:");
        for (const char *const *c = k->choices; *c && used < len; c++)
            used += (size_t)snprintf(buf + used, len - used, " %s", *c);
        return;
    }
    if (k->kind == IHINI_BOOL) { snprintf(buf, len, "true or false"); return; }
    if (k->kind == IHINI_STRING) { snprintf(buf, len, "text of at most %zu characters", k->size - 1); return; }
    int has_lo = isfinite(k->lo), has_hi = isfinite(k->hi);
    const char *lo_op = (k->flags & IHINI_LO_OPEN) ? ">" : ">=";
    const char *hi_op = (k->flags & IHINI_HI_OPEN) ? "<" : "<=";
    int n;
    const char *sp = *unit ? " " : "";
    if (has_lo && has_hi) n = snprintf(buf, len, "%s %g and %s %g%s%s", lo_op, k->lo, hi_op, k->hi, sp, unit);
    else if (has_lo) n = snprintf(buf, len, "%s %g%s%s", lo_op, k->lo, sp, unit);
    else if (has_hi) n = snprintf(buf, len, "%s %g%s%s", hi_op, k->hi, sp, unit);
    else n = snprintf(buf, len, *unit ? "any number, %s" : "any number%s", unit);
    double fl = key_floor(k);
    int zero_ok = !(has_lo && k->lo == 0.0 && (k->flags & IHINI_LO_OPEN)); /* "> 0" already refuses 0 */
    int signed_ok = !has_lo || k->lo < 0.0; /* in_range's floor is on |v|: -2 m passes a 1e-9 m floor */
    if (fl > DBL_MIN && n > 0 && (size_t)n < len && (!has_lo || k->lo < fl))
        snprintf(buf + n, len - (size_t)n, "%s%g%s", zero_ok ? ", 0 or at least " : ", at least ", fl, signed_ok ? " in size" : "");
}

const ihini_section *ihini_find_section(const ihini_schema *schema, const char *name) {
    for (const ihini_section *s = schema->sections; s->name; s++) {
        size_t n = strlen(s->name);
        if (n > 0 && s->name[n - 1] == '.') {
            if (strncmp(name, s->name, n) == 0 && name[n] != '\0') return s;
        } else if (strcmp(name, s->name) == 0) {
            return s;
        }
    }
    return NULL;
}

static unsigned long long seen_hash(const char *section, const char *key) {
    return core_fnv(core_fnv(CORE_FNV_START, section, strlen(section) + 1), key, strlen(key));
}

static void seen_add(ihini_ctx *ctx, const char *section, const char *key, int line) {
    if (ctx->nseen == ctx->capseen) {
        int cap = ctx->capseen ? 2 * ctx->capseen : 64;
        ihini_seen *p = realloc(ctx->seen, (size_t)cap * sizeof *p);
        if (!p) { ihini_fail(ctx, line, "out of memory"); return; }
        ctx->seen = p;
        ctx->capseen = cap;
    }
    ihini_seen *s = &ctx->seen[ctx->nseen++];
    put_str(s->section, sizeof s->section, section, strlen(section));
    put_str(s->key, sizeof s->key, key, strlen(key));
    s->hash = seen_hash(s->section, s->key);
    s->line = line;
}

int ihini_line_of(const ihini_ctx *ctx, const char *section, const char *key) {
    const char *ky = key ? key : "";
    if (strlen(section) >= sizeof ctx->seen[0].section || strlen(ky) >= sizeof ctx->seen[0].key) return 0; /* never stored whole */
    unsigned long long h = seen_hash(section, ky);
    for (int i = ctx->nseen - 1; i >= 0; i--)
        if (ctx->seen[i].hash == h && strcmp(ctx->seen[i].section, section) == 0 && strcmp(ctx->seen[i].key, ky) == 0)
            return ctx->seen[i].line;
    return 0;
}

/* Decimal numbers only (no hex, inf, nan): core_parse_double. */
static int parse_number(const char *value, double *out) { return core_parse_double(value, out); }

static int in_range(const ihini_key *k, double v) {
    if (v != 0.0 && fabs(v) < key_floor(k)) return 0;
    if (isfinite(k->lo) && ((k->flags & IHINI_LO_OPEN) ? !(v > k->lo) : !(v >= k->lo))) return 0;
    if (isfinite(k->hi) && ((k->flags & IHINI_HI_OPEN) ? !(v < k->hi) : !(v <= k->hi))) return 0;
    return 1;
}

static int store_value(ihini_ctx *ctx, const char *section, const ihini_key *k, void *obj, const char *value) {
    char range[256]; /* the valid range, printed only for a message (RANGE) */
#define RANGE (ihini_range_text(k, range, sizeof range), range)
    char *field = (char *)obj + k->offset;
    double v = 0.0;
    char cut[96]; /* a long value is shown by its start and length: the valid range stays on the line */
    const char *shown = value;
    if (strlen(value) > 60) { snprintf(cut, sizeof cut, "%.40s...(%zu characters)", value, strlen(value)); shown = cut; }
    switch (k->kind) {
    case IHINI_DOUBLE:
    case IHINI_LONG:
        if (parse_number(value, &v) != 0)
            return ihini_fail(ctx, ctx->line, "[%s] %s = '%s' is not a number (valid: %s)", section, k->name, shown, RANGE);
        if (k->kind == IHINI_LONG && v != floor(v))
            return ihini_fail(ctx, ctx->line, "[%s] %s = '%s' is not a whole number (valid: %s)", section, k->name, shown, RANGE);
        if (!in_range(k, v))
            return ihini_fail(ctx, ctx->line, "[%s] %s = %s is out of range (valid: %s)", section, k->name, shown, RANGE);
        if (k->kind == IHINI_DOUBLE) *(double *)field = v;
        else *(long *)field = (long)v;
        return 0;
    case IHINI_BOOL:
        if (!strcasecmp(value, "true") || !strcmp(value, "1") || !strcasecmp(value, "yes")) *(int *)field = 1;
        else if (!strcasecmp(value, "false") || !strcmp(value, "0") || !strcasecmp(value, "no")) *(int *)field = 0;
        else return ihini_fail(ctx, ctx->line, "[%s] %s = '%s' is not a boolean (valid: %s)", section, k->name, shown, RANGE);
        return 0;
    case IHINI_ENUM:
        for (int i = 0; k->choices[i]; i++)
            if (strcasecmp(value, k->choices[i]) == 0) { *(int *)field = i; return 0; }
        return ihini_fail(ctx, ctx->line, "[%s] %s = '%s' is not valid (valid: %s)", section, k->name, shown, RANGE);
    case IHINI_STRING:
        if (strlen(value) + 1 > k->size)
            return ihini_fail(ctx, ctx->line, "[%s] %s is too long (valid: %s)", section, k->name, RANGE);
        memcpy(field, value, strlen(value) + 1);
        return 0;
    }
    return ihini_fail(ctx, ctx->line, "internal: bad key kind");
#undef RANGE
}

static int set_key(ihini_ctx *ctx, const char *section, const char *name, const char *value) {
    char eb[CORE_ECHO_LEN]; /* a user's name or value as messages echo it */
    const ihini_section *s = ihini_find_section(ctx->schema, section);
    if (!s) {
        char list[512] = "";
        for (const ihini_section *t = ctx->schema->sections; t->name; t++) {
            strncat(list, " [", sizeof list - strlen(list) - 1);
            strncat(list, t->name, sizeof list - strlen(list) - 1);
            if (t->name[strlen(t->name) - 1] == '.') strncat(list, "*", sizeof list - strlen(list) - 1);
            strncat(list, "]", sizeof list - strlen(list) - 1);
        }
        return ihini_fail(ctx, ctx->line, "unknown section [%s] in a %s file (valid:%s)", section, ctx->schema->kind, list);
    }
    const ihini_key *k = s->keys;
    while (k->name && strcmp(k->name, name) != 0) k++;
    for (const ihini_removed *r = ctx->schema->removed; !k->name && r && r->key; r++)
        if (!strcmp(r->key, name) && !strcmp(r->section, section))
            return ihini_fail(ctx, ctx->line, "[%s] %s is no longer read: %s", section, name, r->hint);
    if (!k->name) {
        char list[768] = "";
        for (const ihini_key *t = s->keys; t->name; t++) {
            strncat(list, " ", sizeof list - strlen(list) - 1);
            strncat(list, t->name, sizeof list - strlen(list) - 1);
        }
        return ihini_fail(ctx, ctx->line, "[%s] unknown key '%s' (valid keys:%s)", section, core_echo(name, eb, sizeof eb), list);
    }
    int prev = ihini_line_of(ctx, section, name);
    if (prev > 0 && ctx->line > 0)
        return ihini_fail(ctx, ctx->line, "[%s] %s is set twice (first at line %d)", section, name, prev);
    void *obj = s->bind ? s->bind(ctx, ctx->def, section) : ctx->def;
    if (!obj) return -1;
    if (store_value(ctx, section, k, obj, value) != 0) return -1;
    seen_add(ctx, section, name, ctx->line);
    return ctx->failed ? -1 : 0;
}

static int on_key(void *user, const char *section, const char *name, const char *value) {
    char eb[CORE_ECHO_LEN]; /* a user's name or value as messages echo it */
    ihini_ctx *ctx = user;
    if (ctx->failed) return 0;
    if (section[0] == '\0') {
        ihini_fail(ctx, ctx->line, "key '%s' before any [section]", core_echo(name, eb, sizeof eb));
        return 0;
    }
    if (!value) {
        ihini_fail(ctx, ctx->line, "[%s] '%s' has no '=' and value", section, core_echo(name, eb, sizeof eb));
        return 0;
    }
    if (value[0] == '\001') { /* a long line's value (read_line) */
        int k = atoi(value + 1);
        value = k >= 0 && k < ctx->nlong ? ctx->longv[k] : "";
    }
    return set_key(ctx, section, name, value) == 0;
}

/* Lines are handed to libinih from the text in memory. libinih (as Debian builds it) reads at most
 * INI_MAX_LINE (200) bytes per line; longer lines are rewritten so it never has to: a comment line
 * becomes empty, and a long "key = value" line becomes "key = \001N" with the value kept in
 * ctx->longv[N] (inline comment removed), which on_key puts back. So lines of any length are read,
 * with libinih still parsing every line's structure. */
typedef struct { const char *text; size_t len, pos; ihini_ctx *ctx; } line_reader;

static char *trim_ends(char *s) {
    while (*s == ' ' || *s == '\t') s++;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) *--e = '\0';
    return s;
}

/* Note a section header (and check its name) as the line passes. */
static void note_section(ihini_ctx *ctx, const char *p) {
    const char *end = strchr(p, ']');
    if (!end) { ihini_fail(ctx, ctx->line, "section header without ']'"); return; }
    size_t n = (size_t)(end - p - 1);
    if (n >= sizeof ctx->section) {
        ihini_fail(ctx, ctx->line, "section name longer than %d characters", (int)sizeof ctx->section - 1);
        return;
    }
    char name[64];
    memcpy(name, p + 1, n);
    name[n] = '\0';
    char *s = trim_ends(name);
    if (!ihini_find_section(ctx->schema, s)) ihini_fail(ctx, ctx->line, "unknown section [%s] in a %s file", s, ctx->schema->kind);
    else seen_add(ctx, s, "", ctx->line);
}

/* A "key = value" line too long for libinih: the value to the side table, a short line out. */
static void shorten(ihini_ctx *ctx, char *line, char *out, int num) {
    char *eq = strchr(line, '=');
    if (!eq) { /* not key = value: libinih reports the line (as a syntax error) */
        snprintf(out, (size_t)num, "%.*s\n", num - 2, line);
        return;
    }
    *eq = '\0';
    char *key = trim_ends(line), *val = eq + 1;
    for (char *c = val; *c; c++) /* an inline comment: ';' after whitespace, as libinih reads it */
        if (*c == ';' && c > val && (c[-1] == ' ' || c[-1] == '\t')) { *c = '\0'; break; }
    val = trim_ends(val);
    if (strlen(key) >= 64) { ihini_fail(ctx, ctx->line, "key name longer than 63 characters"); snprintf(out, (size_t)num, "\n"); return; }
    char **nv = realloc(ctx->longv, (size_t)(ctx->nlong + 1) * sizeof *nv);
    char *copy = strdup(val);
    if (!nv || !copy) { free(copy); if (nv) ctx->longv = nv; ihini_fail(ctx, ctx->line, "out of memory"); snprintf(out, (size_t)num, "\n"); return; }
    ctx->longv = nv;
    ctx->longv[ctx->nlong] = copy;
    snprintf(out, (size_t)num, "%s = \001%d\n", key, ctx->nlong++);
}

/* Reads one line for libinih, counting lines and noting section headers (with their lines). */
static char *read_line(char *str, int num, void *stream) {
    line_reader *r = stream;
    if (r->pos >= r->len) return NULL;
    const char *b = r->text + r->pos, *nl = memchr(b, '\n', r->len - r->pos);
    size_t n = nl ? (size_t)(nl - b) : r->len - r->pos;
    r->pos += n + (nl ? 1 : 0);
    r->ctx->line++;
    char *line = malloc(n + 1);
    if (!line) { ihini_fail(r->ctx, r->ctx->line, "out of memory"); snprintf(str, (size_t)num, "\n"); return str; }
    memcpy(line, b, n);
    line[n] = '\0';
    char *p = trim_ends(line);
    size_t lp = strlen(p);
    const char *ctl = p;
    while (*ctl && ((unsigned char)*ctl >= 0x20 || *ctl == '\t') && *ctl != 0x7f) ctl++;
    if (*p != ';' && *p != '#' && *ctl) { /* also keeps \001, the marker of shorten(), out of the text */
        ihini_fail(r->ctx, r->ctx->line, "control byte 0x%02x in the line (valid: printable text and tabs)", (unsigned char)*ctl);
        put_line(str, num, "", 0);
    } else if (*p == ';' || *p == '#') put_line(str, num, "", 0); /* a comment line, of any length */
    else if (*p == '[') {
        note_section(r->ctx, p);
        const char *end = strchr(p, ']');
        put_line(str, num, p, end ? (size_t)(end - p + 1) : lp);
    } else if (lp <= (size_t)num - 2) put_line(str, num, p, lp);
    else shorten(r->ctx, p, str, num);
    free(line);
    return str;
}

int ihini_load_text(ihini_ctx *ctx, const ihini_schema *schema, void *def, const char *name, const char *text, size_t len) {
    memset(ctx, 0, sizeof *ctx);
    ctx->schema = schema;
    ctx->def = def;
    ctx->file = name;
    char err[512];
    if (core_check_text(name, text, len, err, sizeof err) != 0) {
        snprintf(ctx->err, sizeof ctx->err, "%s", err);
        ctx->failed = 1;
        return -1;
    }
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB && (unsigned char)text[2] == 0xBF) {
        text += 3; /* a UTF-8 byte-order mark */
        len -= 3;
    }
    line_reader r = { text, len, 0, ctx };
    int rc = ini_parse_stream(read_line, &r, on_key, ctx);
    if (ctx->failed) return -1;
    if (rc > 0) return ihini_fail(ctx, rc, "syntax error (expected [section], key = value, or a ; comment)");
    if (rc < 0) return ihini_fail(ctx, 0, "read error");
    return 0;
}

int ihini_load(ihini_ctx *ctx, const ihini_schema *schema, void *def, const char *path) {
    char *text = NULL, err[1024];
    size_t len = 0;
    if (core_read_text(path, schema->kind, &text, &len, err, sizeof err) != 0) {
        memset(ctx, 0, sizeof *ctx);
        ctx->schema = schema;
        ctx->def = def;
        ctx->file = path;
        snprintf(ctx->err, sizeof ctx->err, "%s", err);
        ctx->failed = 1;
        return -1;
    }
    int rc = ihini_load_text(ctx, schema, def, path, text, len);
    free(text);
    return rc;
}

int ihini_override(ihini_ctx *ctx, const char *assignment) {
    char eb[CORE_ECHO_LEN]; /* a user's name or value as messages echo it */
    const char *eq = strchr(assignment, '=');
    const char *dot = eq ? memchr(assignment, '.', (size_t)(eq - assignment)) : NULL;
    /* the key is after the last dot before '=' */
    const char *last = NULL;
    for (const char *p = assignment; eq && p < eq; p++)
        if (*p == '.') last = p;
    if (!eq || !dot || !last) {
        const char *saved = ctx->file;
        ctx->file = "--set";
        ihini_fail(ctx, 0, "'%s' is not section.key=value", core_echo(assignment, eb, sizeof eb));
        ctx->file = saved;
        return -1;
    }
    char section[64], key[64];
    size_t ns = (size_t)(last - assignment), nk = (size_t)(eq - last - 1);
    if (ns >= sizeof section || nk >= sizeof key) return ihini_fail(ctx, 0, "--set '%s': name too long", core_echo(assignment, eb, sizeof eb));
    memcpy(section, assignment, ns);
    section[ns] = '\0';
    memcpy(key, last + 1, nk);
    key[nk] = '\0';
    if (!ihini_find_section(ctx->schema, section)) return 1;
    ctx->line = -1; /* overrides are "seen" at line -1: present, but with no line to point at */
    if (ihini_line_of(ctx, section, NULL) == 0) seen_add(ctx, section, "", -1);
    return set_key(ctx, section, key, eq + 1);
}

int ihini_check_required(ihini_ctx *ctx) {
    for (int i = 0; i < ctx->nseen; i++) {
        if (ctx->seen[i].key[0] != '\0') continue;
        const char *sec = ctx->seen[i].section;
        const ihini_section *s = ihini_find_section(ctx->schema, sec);
        if (!s) continue;
        for (const ihini_key *k = s->keys; k->name; k++) {
            if (!(k->flags & IHINI_REQUIRED) || ihini_line_of(ctx, sec, k->name) != 0) continue;
            char range[256];
            ihini_range_text(k, range, sizeof range);
            return ihini_fail(ctx, ctx->seen[i].line, "[%s] missing required key '%s' (%s; valid: %s)", sec,
                            k->name, k->doc, range);
        }
    }
    return 0;
}

void ihini_free(ihini_ctx *ctx) {
    for (int i = 0; i < ctx->nlong; i++) free(ctx->longv[i]);
    free(ctx->longv);
    ctx->longv = NULL;
    ctx->nlong = 0;
    free(ctx->seen);
    ctx->seen = NULL;
    ctx->nseen = ctx->capseen = 0;
}
