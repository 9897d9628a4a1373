/* Symbol hygiene (issue 20 item 5): libihsim.so exports exactly what the headers of include/ihsim/ declare
 * with IH_API, every file-scope declaration of the headers carries IH_API, and no global symbol
 * of the library (libihsim.a, which the CLI, the tests and static embedders link) is one that a
 * library it links defines or whose namespace it owns (libinih's ini_*, jansson's json_*, ...). */
#include <ctype.h>
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"

#define MAX_SYMS 4096

typedef struct syms { char *name[MAX_SYMS]; int n; } syms;

static void add(syms *s, const char *name) {
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->name[i], name)) return;
    if (s->n < MAX_SYMS) s->name[s->n++] = strdup(name);
}

static int has(const syms *s, const char *name) {
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->name[i], name)) return 1;
    return 0;
}

static void clear(syms *s) {
    for (int i = 0; i < s->n; i++) free(s->name[i]);
    s->n = 0;
}

/* The names nm prints in its last column for cmd (one symbol a line). -1 if the command failed. */
static int nm_names(const char *cmd, syms *out) {
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    char line[1024];
    while (fgets(line, sizeof line, p)) {
        char *last = NULL, *tok = strtok(line, " \t\n");
        for (; tok; tok = strtok(NULL, " \t\n")) last = tok;
        if (last && strchr(last, ':') == NULL) add(out, last); /* not an archive member's "file.o:" */
    }
    return pclose(p) == 0 ? 0 : -1;
}

/* The IH_API names of one header: the identifier before the first '(' or '[' or ';' after IH_API.
 * Every column-0 line that starts a declaration (not a comment, preprocessor line, typedef,
 * brace or struct member) must carry IH_API: a public function without it would be missed
 * by the comparison and silently not exported. */
static void header_names(const char *path, syms *out, int *unmarked) {
    FILE *f = fopen(path, "r");
    CHECK_MSG(f != NULL, "%s: cannot read", path);
    if (!f) return;
    char line[4096];
    int lineno = 0, in_comment = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char *c = line;
        if (in_comment) { if (strstr(c, "*/")) in_comment = 0; continue; }
        if (!strncmp(c, "/*", 2)) { in_comment = strstr(c + 2, "*/") == NULL; continue; }
        if (!isalpha((unsigned char)c[0]) && c[0] != '_') continue; /* indented, '#', '}', blank */
        if (!strncmp(c, "typedef", 7) || !strncmp(c, "enum", 4) || !strncmp(c, "struct", 6)) continue;
        if (strncmp(c, "IH_API ", 7) != 0) {
            CHECK_MSG(0, "%s:%d: a public declaration without IH_API: %.80s", path, lineno, c);
            ++*unmarked;
            continue;
        }
        char *end = c + strcspn(c, "([;=");
        char *q = end;
        while (q > c && isspace((unsigned char)q[-1])) q--;
        char *b = q;
        while (b > c && (isalnum((unsigned char)b[-1]) || b[-1] == '_')) b--;
        char name[256];
        snprintf(name, sizeof name, "%.*s", (int)(q - b), b);
        CHECK_MSG(name[0] != '\0', "%s:%d: no name found after IH_API", path, lineno);
        if (name[0]) add(out, name);
    }
    fclose(f);
}

/* Symbols a sanitizer adds to an instrumented library (AddressSanitizer's ODR indicator of each
 * exported global: __odr_asan.ih_corner_name), not ihsim's own. */
static int sanitizer_made(const char *s) {
    return !strncmp(s, "__odr_asan", 10) || !strncmp(s, "__asan_", 7) || !strncmp(s, "__tsan_", 7) ||
           !strncmp(s, "__ubsan_", 8) || !strncmp(s, "__sanitizer_", 12);
}

void test_exports_match_headers(void) {
    static syms hdr, dyn;
    int unmarked = 0;
    DIR *d = opendir("include/ihsim");
    CHECK(d != NULL);
    if (!d) return;
    struct dirent *e;
    int nheader = 0;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        if (n < 3 || strcmp(e->d_name + n - 2, ".h") != 0) continue;
        char p[512];
        snprintf(p, sizeof p, "include/ihsim/%s", e->d_name);
        header_names(p, &hdr, &unmarked);
        nheader++;
    }
    closedir(d);
    const char *lib = getenv("IHSIM_LIB") ? getenv("IHSIM_LIB") : "build/libihsim.so";
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "nm -D --defined-only '%s'", lib);
    CHECK_MSG(nm_names(cmd, &dyn) == 0, "%s failed", cmd);
    CHECK(nheader >= 1 && hdr.n >= 20);
    for (int i = 0; i < dyn.n; i++)
        CHECK_MSG(has(&hdr, dyn.name[i]) || sanitizer_made(dyn.name[i]),
                  "%s exports %s, which no public header declares with IH_API", lib, dyn.name[i]);
    for (int i = 0; i < hdr.n; i++)
        CHECK_MSG(has(&dyn, hdr.name[i]), "include/ihsim declares %s (IH_API), which %s does not export", hdr.name[i], lib);
    printf("  %d public names in %d header(s), %d exported by %s\n", hdr.n, nheader, dyn.n, lib);
    clear(&hdr);
    clear(&dyn);
}

/* Prefixes owned by the libraries ihsim links (their public namespaces). */
static const char *const foreign_prefix[] = { "ini_", "json_", "jansson_", "klu_", "SUN", "CV", "KIN", "N_V", "sun",
                                              "dgeev", "dgesv", "lapack", "LAPACK", NULL };

void test_internal_prefixes(void) {
    static syms own, sys;
    const char *lib = getenv("IHSIM_LIB") ? getenv("IHSIM_LIB") : "build/libihsim.so";
    char cmd[1400];
    /* the archive beside the shared library: every global it defines */
    snprintf(cmd, sizeof cmd, "a='%s'; nm -g --defined-only \"${a%%.so}.a\" 2>/dev/null | awk 'NF == 3 {print $3}'", lib);
    CHECK_MSG(nm_names(cmd, &own) == 0 && own.n > 100, "%s failed", cmd);
    /* the dynamic symbols of the system libraries linked (those ldd finds) */
    snprintf(cmd, sizeof cmd, "for l in $(ldd '%s' | awk '/=> \\// {print $3}' | grep -E 'inih|jansson|klu|lapack|sundials'); do "
                              "nm -D --defined-only \"$l\"; done", lib);
    CHECK_MSG(nm_names(cmd, &sys) == 0, "%s failed", cmd);
    int bad = 0;
    for (int i = 0; i < own.n; i++) {
        const char *s = own.name[i];
        int clash = has(&sys, s);
        for (int k = 0; !clash && foreign_prefix[k]; k++) clash = !strncmp(s, foreign_prefix[k], strlen(foreign_prefix[k]));
        if (clash && bad++ < 20) CHECK_MSG(0, "libihsim.a defines %s, in the namespace of a library it links", s);
    }
    CHECK_MSG(bad == 0, "%d global symbols of libihsim.a in a linked library's namespace", bad);
    clear(&own);
    clear(&sys);
}

/* The CLI is a client of the public API (issue 20 item 1): every header a file of src/cli/ includes
 * is one of include/ihsim/ ("ihsim/NAME.h") or one of the CLI's own, by its plain name beside it
 * ("args.h"), or a system header that is not a private one of src/ (<io/output.h> would be). The
 * Makefile compiles src/cli/ with -Iinclude only, so such an include does not build either. */
static int exists(const char *path) {
    FILE *f = fopen(path, "r");
    if (f) fclose(f);
    return f != NULL;
}

void test_cli_public_includes(void) {
    DIR *d = opendir("src/cli");
    CHECK_MSG(d != NULL, "src/cli: cannot list (run from the repository root)");
    if (!d) return;
    int files = 0;
    for (struct dirent *e; (e = readdir(d));) {
        size_t n = strlen(e->d_name);
        if (n < 3 || (strcmp(e->d_name + n - 2, ".c") && strcmp(e->d_name + n - 2, ".h"))) continue;
        char p[600], line[1024], q[1200];
        snprintf(p, sizeof p, "src/cli/%s", e->d_name);
        FILE *f = fopen(p, "r");
        CHECK_MSG(f != NULL, "%s: cannot read", p);
        if (!f) continue;
        files++;
        for (int ln = 1; fgets(line, sizeof line, f); ln++) {
            const char *s = line + strspn(line, " \t");
            if (*s != '#') continue;
            s += 1 + strspn(s + 1, " \t");
            if (strncmp(s, "include", 7)) continue;
            s += 7 + strspn(s + 7, " \t");
            char open = *s, close = open == '<' ? '>' : '"', name[512];
            const char *end = strchr(s + 1, close);
            CHECK_MSG((open == '<' || open == '"') && end && end - s - 1 < (long)sizeof name, "%s:%d: an #include this test does not read", p, ln);
            if (!((open == '<' || open == '"') && end && end - s - 1 < (long)sizeof name)) continue;
            snprintf(name, sizeof name, "%.*s", (int)(end - s - 1), s + 1);
            if (open == '<') {
                snprintf(q, sizeof q, "src/%s", name);
                CHECK_MSG(!exists(q), "%s:%d: <%s> is a private header of the library (%s)", p, ln, name, q);
                continue;
            }
            int cli_own = !strchr(name, '/') && (snprintf(q, sizeof q, "src/cli/%s", name), exists(q));
            int pub = !strncmp(name, "ihsim/", 6) && (snprintf(q, sizeof q, "include/%s", name), exists(q));
            CHECK_MSG(cli_own || pub, "%s:%d: \"%s\" is neither a public header (include/ihsim/) nor one of the CLI's own "
                      "(src/cli/, by its plain name)", p, ln, name);
        }
        fclose(f);
    }
    closedir(d);
    CHECK_MSG(files >= 10, "src/cli: %d files read (the CLI's sources?)", files);
}
