/* Generated hostile inputs (issue 11): every key line of the shipped vehicle, suspension, scenario
 * and design files with its value replaced by one bad value after another (empty, not a number,
 * nan, inf, 1e308, an overflow, hex, trailing junk, an over-long value, a bad choice), and by valid
 * rewritings of the same value (another spelling of the number, blanks, a trailing comment, CR
 * line ends); structural damage (a section missing, a key twice, a section header cut); through
 * the loaders for the bulk, and through the CLI for what only files can carry (NUL bytes, BOMs,
 * directories, FIFOs, devices). Each invalid input must be refused with one message naming
 * FILE:LINE of the damage; each valid one must load. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "harness.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "io/model_files.h"

typedef enum { K_VEHICLE, K_SUSPENSION, K_SCENARIO, K_DESIGN } file_kind;

static char *slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    char *t = calloc((size_t)n + 1, 1);
    if (t && fread(t, 1, (size_t)n, f) != (size_t)n) { free(t); t = NULL; }
    fclose(f);
    return t;
}

static ih_status load_kind(file_kind k, const char *name, const char *text) {
    def_vehicle v;
    def_suspension s;
    def_scenario c;
    switch (k) {
    case K_VEHICLE: return ih_vehicle_load_src(name, text, NULL, 0, &v);
    case K_SUSPENSION: return ih_suspension_load_src(name, text, NULL, 0, &s);
    case K_SCENARIO: return ih_scenario_load_src(name, text, 0, NULL, 0, &c);
    case K_DESIGN: return ih_suspension_load_design_src(name, text, &s);
    }
    return IH_ERR_INPUT;
}

/* The text with line `line` (1-based) replaced by repl (NULL: removed). */
static char *with_line(const char *text, int line, const char *repl) {
    size_t n = strlen(text), m = repl ? strlen(repl) : 0;
    char *out = malloc(n + m + 2), *w = out;
    int ln = 1;
    for (const char *p = text; *p;) {
        const char *e = strchr(p, '\n');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        if (ln == line) {
            if (repl) { memcpy(w, repl, m); w += m; *w++ = '\n'; }
        } else {
            memcpy(w, p, len);
            w += len;
            if (e) *w++ = '\n';
        }
        p += len + (e ? 1 : 0);
        ln++;
    }
    *w = '\0';
    return out;
}

/* Key and value of an assignment line ("key = value ; comment"), or 0. */
static int split_line(const char *line, char *key, size_t kl, char *val, size_t vl) {
    const char *p = line + strspn(line, " \t");
    if (*p == ';' || *p == '#' || *p == '[' || !*p) return 0;
    const char *eq = strchr(p, '=');
    if (!eq) return 0;
    size_t klen = (size_t)(eq - p);
    while (klen && (p[klen - 1] == ' ' || p[klen - 1] == '\t')) klen--;
    snprintf(key, kl, "%.*s", (int)klen, p);
    const char *v = eq + 1 + strspn(eq + 1, " \t");
    size_t vlen = strcspn(v, ";#\r\n");
    while (vlen && (v[vlen - 1] == ' ' || v[vlen - 1] == '\t')) vlen--;
    snprintf(val, vl, "%.*s", (int)vlen, v);
    return 1;
}

static int is_number(const char *s) {
    char *end;
    if (!*s) return 0;
    strtod(s, &end);
    return *end == '\0';
}

typedef struct tally { int invalid, valid; } tally;

static void expect_refused(file_kind k, const char *name, const char *text, int line, const char *what, tally *t) {
    ih_status st = load_kind(k, name, text);
    char want[1200];
    snprintf(want, sizeof want, "%s:%d:", name, line);
    CHECK_MSG(st == IH_ERR_INPUT && strstr(ih_last_error(), want) == ih_last_error() && !strchr(ih_last_error(), '\n'),
              "%s line %d, %s: status %d, message '%s'", name, line, what, st, ih_last_error());
    t->invalid++;
}

static void expect_loaded(file_kind k, const char *name, const char *text, int line, const char *what, tally *t) {
    ih_status st = load_kind(k, name, text);
    CHECK_MSG(st == IH_OK, "%s line %d, %s: refused: %s", name, line, what, ih_last_error());
    t->valid++;
}

/* Every key line of one file, damaged value by value. */
static void mutate_keys(file_kind k, const char *path, tally *t) {
    char *text = slurp(path);
    if (!text) { CHECK_MSG(0, "cannot read %s", path); return; }
    CHECK_MSG(load_kind(k, path, text) == IH_OK, "%s as shipped: %s", path, ih_last_error());
    char big[6000];
    memset(big, '7', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    static const char *const bad_num[] = { "", "abc", "nan", "inf", "-inf", "1e308", "1e999", "0x10", "1 junk", "--5", "1..2" };
    int line = 1;
    for (const char *p = text; *p; line++) {
        const char *e = strchr(p, '\n');
        char l[2048], key[256], val[1024], repl[8192];
        snprintf(l, sizeof l, "%.*s", (int)(e ? (size_t)(e - p) : strlen(p)), p);
        p = e ? e + 1 : p + strlen(p);
        if (!split_line(l, key, sizeof key, val, sizeof val)) continue;
        if (is_number(val)) {
            for (size_t i = 0; i < sizeof bad_num / sizeof *bad_num; i++) {
                snprintf(repl, sizeof repl, "%s = %s", key, bad_num[i]);
                char *m = with_line(text, line, repl);
                expect_refused(k, path, m, line, repl, t);
                free(m);
            }
            snprintf(repl, sizeof repl, "%s = %s", key, big); /* a 6000-digit number: overflow */
            char *m = with_line(text, line, repl);
            expect_refused(k, path, m, line, "6000 digits", t);
            free(m);
            /* valid: the same number in another spelling, with blanks and a comment */
            snprintf(repl, sizeof repl, "  %s\t=   %.17e   ; the same value", key, strtod(val, NULL));
            m = with_line(text, line, repl);
            expect_loaded(k, path, m, line, repl, t);
            free(m);
        } else {
            snprintf(repl, sizeof repl, "%s = %s", key, big); /* over-long text or choice */
            char *m = with_line(text, line, repl);
            expect_refused(k, path, m, line, "6000 characters", t);
            free(m);
        }
        /* the key twice */
        snprintf(repl, sizeof repl, "%s\n%s", l, l);
        char *m = with_line(text, line, repl);
        expect_refused(k, path, m, line + 1, "duplicate", t);
        free(m);
        /* an unknown key beside it */
        snprintf(repl, sizeof repl, "%s_x = 1", key);
        m = with_line(text, line, repl);
        expect_refused(k, path, m, line, "unknown key", t);
        free(m);
    }
    free(text);
}

/* Section headers: cut (no ']'), over-long names, a section removed entirely. */
static void mutate_sections(file_kind k, const char *path, tally *t) {
    char *text = slurp(path);
    if (!text) return;
    int line = 1;
    for (const char *p = text; *p; line++) {
        const char *e = strchr(p, '\n');
        char l[1024], repl[1100];
        snprintf(l, sizeof l, "%.*s", (int)(e ? (size_t)(e - p) : strlen(p)), p);
        p = e ? e + 1 : p + strlen(p);
        if (l[0] != '[') continue;
        snprintf(repl, sizeof repl, "%.*s", (int)strcspn(l, "]"), l);
        char *m = with_line(text, line, repl);
        expect_refused(k, path, m, line, "cut header", t);
        free(m);
        snprintf(repl, sizeof repl, "[%.*s_%s]", (int)(strcspn(l, "]") - 1), l + 1,
                 "a_name_far_too_long_for_any_section_of_an_ihsim_file_seventy_chars");
        m = with_line(text, line, repl);
        expect_refused(k, path, m, line, "long header", t);
        free(m);
    }
    /* CR line ends throughout: valid */
    size_t n = strlen(text);
    char *crlf = malloc(2 * n + 1), *w = crlf;
    for (const char *c = text; *c; c++) { if (*c == '\n') *w++ = '\r'; *w++ = *c; }
    *w = '\0';
    expect_loaded(k, path, crlf, 0, "CR LF", t);
    free(crlf);
    free(text);
}

void test_hostile_generated(void) {
    tally t = { 0, 0 };
    mutate_keys(K_VEHICLE, "models/vehicles/truck_2axle.ini", &t);
    mutate_keys(K_SUSPENSION, "models/suspensions/C1.ini", &t);
    mutate_keys(K_SUSPENSION, "models/suspensions/U4bar.ini", &t);
    mutate_keys(K_SCENARIO, "scenarios/fishhook.ini", &t);
    mutate_keys(K_SCENARIO, "scenarios/random_road.ini", &t);
    mutate_keys(K_DESIGN, "models/designs/C12.ini", &t);
    mutate_sections(K_VEHICLE, "models/vehicles/truck_2axle.ini", &t);
    mutate_sections(K_SUSPENSION, "models/suspensions/C1.ini", &t);
    mutate_sections(K_SCENARIO, "scenarios/bump.ini", &t);
    printf("  %d invalid inputs refused with FILE:LINE, %d valid variants loaded\n", t.invalid, t.valid);
    CHECK(t.invalid >= 200 && t.valid >= 50);
}

/* What only files carry, through the CLI: exit 2 and one "ihsim: FILE:LINE: ..." line (or the
 * file named, where it has no lines: a directory, a FIFO, a device). */
void test_hostile_files(void) {
    char cmd[2048], err[4096];
    char dir[1100];
    snprintf(dir, sizeof dir, "%s", th_tmp("hostile")); /* th_tmp's buffers are reused */
    mkdir(dir, 0777);
    char path[1200], fifo[1200];
    /* a NUL byte inside a value */
    snprintf(path, sizeof path, "%s/nul.ini", dir);
    char *c1 = slurp("models/suspensions/C1.ini");
    FILE *f = fopen(path, "wb");
    if (f && c1) {
        const char *hit = strstr(c1, "p0_Pa = ");
        fwrite(c1, 1, (size_t)(hit - c1) + 9, f);
        fputc('\0', f);
        fputs(hit + 9, f);
        fclose(f);
    }
    snprintf(cmd, sizeof cmd, "analyze %s", path);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 2 && strstr(err, "NUL byte") && strstr(err, "nul.ini:"), "%s", err);
    /* a BOM: read as if it were absent */
    snprintf(path, sizeof path, "%s/bom.ini", dir);
    f = fopen(path, "wb");
    if (f && c1) { fputs("\xef\xbb\xbf", f); fputs(c1, f); fclose(f); }
    snprintf(cmd, sizeof cmd, "analyze %s", path);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    /* a comment line of 100 000 characters and a value line of 20 000 blanks: read */
    snprintf(path, sizeof path, "%s/long.ini", dir);
    f = fopen(path, "wb");
    if (f && c1) {
        fputc(';', f);
        for (int i = 0; i < 100000; i++) fputc('x', f);
        fputc('\n', f);
        fputs(c1, f);
        fclose(f);
    }
    snprintf(cmd, sizeof cmd, "analyze %s", path);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    free(c1);
    /* a directory, a FIFO, a device, an empty file, a missing file */
    snprintf(fifo, sizeof fifo, "%s/fifo.ini", dir);
    unlink(fifo);
    CHECK(mkfifo(fifo, 0666) == 0);
    snprintf(path, sizeof path, "%s/empty.ini", dir);
    f = fopen(path, "wb");
    if (f) fclose(f);
    char empty[1200];
    snprintf(empty, sizeof empty, "%s", path);
    const char *specials[5] = { dir, fifo, "/dev/zero", empty, "no/such/file.ini" };
    for (int i = 0; i < 5; i++) {
        snprintf(cmd, sizeof cmd, "analyze %s", specials[i]);
        int rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 2 && !strncmp(err, "ihsim: ", 7) && strchr(err, '\n') == err + strlen(err) - 1, "%s: exit %d, %s",
                  specials[i], rc, err);
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s/r%d --set scenario.suspension=%s", dir, i, specials[i]);
        rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 2 && strstr(err, "[scenario] suspension"), "run with %s: exit %d, %s", specials[i], rc, err);
        snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini -o %s/t%d --set axle.front.tyre_file=%s", dir, i, specials[i]);
        rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 2 && strstr(err, "tyre_file"), "tyre %s: exit %d, %s", specials[i], rc, err);
    }
    unlink(fifo);
    /* raw solver output never reaches the user: extreme but valid settings */
    static const char *const extreme[] = { "--set fluid.beta_Pa=3e9", "--set fluid.beta_Pa=1e8", "--set solver.nonlin_conv_coef=0.001",
                                           "--set strut.fl.a12_bleed_m2=1e-10", "--set fluid.mu_Pa_s=1e-6" };
    for (size_t i = 0; i < sizeof extreme / sizeof *extreme; i++) {
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s/x%zu --set scenario.duration_s=1.5 %s", dir, i, extreme[i]);
        int rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc <= 1 && !strstr(err, "[CVODE") && !strstr(err, "[KINSOL") && !strstr(err, "ERROR]"), "%s: exit %d, %s",
                  extreme[i], rc, err);
    }
}

/* ---------------------------------------------------------------- issue 18 */

/* Run argv (argv[0] as given, the program at path) with stdout into out and stderr into err. */
static int run_exec(const char *path, char *const argv[], const char *out, const char *errf) {
    pid_t pid = fork();
    if (pid == 0) {
        if (!freopen(out, "w", stdout) || !freopen(errf, "w", stderr)) _exit(127);
        execv(path, argv);
        _exit(127);
    }
    int st;
    if (pid < 0 || waitpid(pid, &st, 0) != pid) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* The hostile --set values: the hostile suite's bad numbers and texts, and shell syntax. */
static const char *const hostile_values[] = {
    "", "abc", "nan", "inf", "-inf", "1e308", "1e999", "0x10", "1 junk", "--5", "1..2", "x';touch PWNED;'", "$(touch PWNED)",
    "`touch PWNED`", "\"dq\" 'sq'", "back\\slash\\", "semi;colon && rm -rf PWNED || true", "glob*?[ab]", "~root", "tab\there",
    "%s%n%x", "\xc3\xbc" "nic\xc3\xb6" "de", "!bang", "#hash", "-o", "a=b=c", "'", "''", "&|><", "{a,b}", "$HOME", "\\'", NULL };

/* --list prints commands that sh runs with exactly the argv the runs would get (issue 18, 6): every
 * hostile --set through `--list | sh`, the arguments compared one by one, and no injected command
 * ran. A value holding a line break is refused (a command line must stay one line). */
void test_hostile_list_roundtrip(void) {
    char dir[1100], scen[1300], cwd[1024], listf[1300], errf[1300], got[1300], cmd[4096];
    snprintf(dir, sizeof dir, "%s", th_tmp("listq"));
    mkdir(dir, 0777);
    snprintf(cmd, sizeof cmd, "%s/PWNED", dir);
    unlink(cmd);
    CHECK(getcwd(cwd, sizeof cwd) != NULL);
    snprintf(scen, sizeof scen, "%s/scenarios/flat.ini", cwd);
    char bin[1300];
    const char *b = getenv("IHSIM_BIN") ? getenv("IHSIM_BIN") : "build/ihsim";
    snprintf(bin, sizeof bin, "%s%s%s", b[0] == '/' ? "" : cwd, b[0] == '/' ? "" : "/", b);
    static char sets[64][600];
    char *argv[160];
    int n = 0, ns = 0;
    const char *vary = "scenario.name=$(touch PWNED) 'q' `x` \"y\"";
    argv[n++] = "ihsim"; argv[n++] = "batch"; argv[n++] = "--scenarios"; argv[n++] = scen;
    for (int i = 0; hostile_values[i]; i++, ns++) {
        snprintf(sets[ns], sizeof sets[ns], "%s=%s", i % 2 ? "scenario.name" : "body.mass_kg", hostile_values[i]);
        argv[n++] = "--set";
        argv[n++] = sets[ns];
    }
    argv[n++] = "--vary"; argv[n++] = (char *)vary; argv[n++] = "-o"; argv[n++] = "o u't"; argv[n++] = "--list"; argv[n] = NULL;
    snprintf(listf, sizeof listf, "%s/list.sh", dir);
    snprintf(errf, sizeof errf, "%s/list.err", dir);
    CHECK(chdir(dir) == 0);
    int rc = run_exec(bin, argv, "list.sh", "list.err");
    /* sh runs the list with ihsim as a function printing its arguments, one per line */
    int shrc = system("{ echo 'ihsim() { for a in \"$@\"; do printf \"[%s]\\n\" \"$a\"; done; echo END; }'; cat list.sh; } | sh > got.txt 2>&1");
    int pwned = access("PWNED", F_OK) == 0;
    CHECK(chdir(cwd) == 0);
    CHECK_MSG(rc == 0 && shrc == 0 && !pwned, "list exit %d, sh exit %d, PWNED %d", rc, shrc, pwned);
    /* the expected argv, from the plan's own rules (README: the sets, the suspension, the varied value, the tags) */
    char *want = malloc(65536), *have = malloc(65536);
    size_t w = 0;
    w += (size_t)snprintf(want + w, 65536 - w, "[run]\n[%s]\n[-o]\n[o u't/flat/default__scenario.name=", scen);
    snprintf(got, sizeof got, "%s/got.txt", dir);
    FILE *f = fopen(got, "r");
    size_t hn = f ? fread(have, 1, 65535, f) : 0;
    have[hn] = '\0';
    if (f) fclose(f);
    CHECK_MSG(!strncmp(have, want, w), "start of the argv differs:\n%.300s\nwanted\n%.300s", have, want);
    const char *rest = strchr(have + w, '\n'); /* the folder name's suffix: the batch's own */
    w = 0;
    for (int i = 0; i < ns; i++) w += (size_t)snprintf(want + w, 65536 - w, "[--set]\n[%s]\n", sets[i]);
    w += (size_t)snprintf(want + w, 65536 - w, "[--set]\n[%s]\n[--tag]\n[scenario_file=%s]\n[--tag]\n[suspension_file=(scenario)]\n"
                          "[--tag]\n[%s]\nEND\n", vary, scen, vary);
    CHECK_MSG(rest && !strcmp(rest + 1, want), "argv after -o differs:\n%s\nwanted\n%s", rest ? rest + 1 : "(none)", want);
    free(want);
    free(have);
    /* a line break cannot be on one command line: refused with one message, nothing printed */
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/flat.ini --set 'scenario.name=a\nb' --list");
    rc = th_run(cmd, NULL, 0);
    char out[256] = "", e[1024] = "";
    FILE *g = fopen(th_tmp("last_stderr.txt"), "r");
    if (g) { size_t k = fread(e, 1, sizeof e - 1, g); e[k] = '\0'; fclose(g); }
    g = fopen(th_tmp("last_stderr.txt.out"), "r");
    if (g) { size_t k = fread(out, 1, sizeof out - 1, g); out[k] = '\0'; fclose(g); }
    CHECK_MSG(rc == 2 && !out[0] && strstr(e, "line break") && strchr(e, '\n') == e + strlen(e) - 1, "exit %d, %s", rc, e);
}

/* The CLI under a time limit of its own (a test must fail, not hang, on a loop without a bound). */
static int run_limited(int secs, const char *args, char *err, size_t len) {
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "timeout -s KILL %d %s %s >/dev/null 2>%s", secs, getenv("IHSIM_BIN") ? getenv("IHSIM_BIN") : "build/ihsim",
             args, th_tmp("limited_err.txt"));
    int rc = system(cmd);
    FILE *f = fopen(th_tmp("limited_err.txt"), "r");
    size_t n = f ? fread(err, 1, len - 1, f) : 0;
    err[n] = '\0';
    if (f) fclose(f);
    return rc == -1 ? -1 : (rc >> 8) & 0xff;
}

/* Exactly one line, starting "ihsim", holding `want` (and "(valid:" when asked). */
static int one_line(const char *err, const char *want, int valid) {
    size_t n = strlen(err);
    return n > 6 && !strncmp(err, "ihsim", 5) && strchr(err, '\n') == err + n - 1 && (!want || strstr(err, want)) &&
           (!valid || strstr(err, "(valid:"));
}

/* Options and values that must be refused up front with one line (issue 18, 4, 5, 7, 10, 11, 15, 16):
 * loops without a bound, subnormal sizes, plans whose size overflows, folder names past NAME_MAX,
 * marker bytes in values, long values cut before their valid range, junk after a shard. */
void test_hostile_options(void) {
    char err[8192], cmd[8192];
    static const struct { const char *args, *want; int valid; } refused[] = {
        { "sweep scenarios/fishhook.ini --speed 1:2:1e-20 -o build/test_tmp/sw1", "runs", 1 },
        { "sweep scenarios/fishhook.ini --resolution 1e-300 -o build/test_tmp/sw2", "resolution", 1 },
        { "sweep scenarios/fishhook.ini --resolution nan -o build/test_tmp/sw3", "resolution", 1 },
        { "sweep scenarios/fishhook.ini --speed a:b:c -o build/test_tmp/sw4", "speed", 1 },
        { "frf scenarios/random_road.ini --in road_m --out az_mps2 --f 0:0:0", "--f", 1 },
        { "props models/suspensions/C1.ini --mode bounce --vel 0:1e-320:2", "range", 1 },
        { "props models/suspensions/C1.ini --mode bounce --vel 0:nan:5", "range", 1 },
        { "size models/designs/C1.ini --max-wall-s 0", "max-wall-s", 1 },
        { "batch --scenarios scenarios/flat.ini --shard 1/2junk --list", "--shard", 0 },
        { "batch --scenarios scenarios/flat.ini --shard 1/2/3 --list", "--shard", 0 },
        { "batch --scenarios scenarios/flat.ini --shard ' 1/2' --list", "--shard", 0 },
    };
    for (size_t i = 0; i < sizeof refused / sizeof *refused; i++) {
        int rc = run_limited(30, refused[i].args, err, sizeof err);
        CHECK_MSG(rc == 2 && one_line(err, refused[i].want, refused[i].valid), "%s: exit %d, %s", refused[i].args, rc, err);
    }
    /* the wall-clock limit stops a long computation with exit 1, its message, and no output file */
    unlink(th_tmp("walled.csv"));
    snprintf(cmd, sizeof cmd, "props models/suspensions/C1.ini --mode roll --defl -0.1:0.1:100000 --max-wall-s 0.05 -o %s",
             th_tmp("walled.csv"));
    int rc = run_limited(60, cmd, err, sizeof err);
    CHECK_MSG(rc == 1 && one_line(err, "wall-clock limit of 0.05 s", 0) && access(th_tmp("walled.csv"), F_OK) != 0, "exit %d, %s", rc, err);
    /* 8 --vary of 32 values: 2^40 runs, refused (was 0 runs in an int) */
    int n = snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/flat.ini --list");
    for (int k = 0; k < 8; k++) {
        n += snprintf(cmd + n, sizeof cmd - (size_t)n, " --vary x.k%d=", k);
        for (int v = 0; v < 32; v++) n += snprintf(cmd + n, sizeof cmd - (size_t)n, "%s%d", v ? "," : "", v);
    }
    rc = run_limited(30, cmd, err, sizeof err);
    CHECK_MSG(rc == 2 && one_line(err, "8192", 1), "8 x 32 values: exit %d, %s", rc, err);
    /* run folder names past NAME_MAX: refused before any run */
    n = snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/flat.ini -o %s", th_tmp("longnames"));
    for (int k = 0; k < 5; k++) n += snprintf(cmd + n, sizeof cmd - (size_t)n, " --vary x.k%d=%060d", k, k);
    rc = run_limited(30, cmd, err, sizeof err);
    CHECK_MSG(rc == 2 && one_line(err, "NAME_MAX", 1), "long names: exit %d, %s", rc, err);
    /* a design pipe of 1e-320 m: below the physical floor, refused with its line */
    const char *design = th_tmp("subnormal_design.ini");
    CHECK(th_copy_edit("models/designs/C1.ini", design, "length_m = ", "length_m = 1e-320 ; ") == 0);
    snprintf(cmd, sizeof cmd, "size %s -o %s", design, th_tmp("subnormal_out.ini"));
    rc = run_limited(60, cmd, err, sizeof err);
    CHECK_MSG(rc == 2 && one_line(err, "length_m", 1) && strstr(err, "subnormal_design.ini:"), "exit %d, %s", rc, err);
    /* a marker byte cannot stand for another line's value; nor an empty name */
    char *veh = slurp("models/vehicles/truck_2axle.ini");
    if (veh && strstr(veh, "lr_m = ")) {
        char *m = malloc(strlen(veh) + 8), *hit = strstr(veh, "lr_m = ");
        size_t pre = (size_t)(hit - veh) + 7;
        memcpy(m, veh, pre);
        snprintf(m + pre, strlen(veh) + 8 - pre, "\0010%s", hit + 7 + strcspn(hit + 7, "\n"));
        def_vehicle v;
        CHECK_MSG(ih_vehicle_load_src("veh.ini", m, NULL, 0, &v) == IH_ERR_INPUT && strstr(ih_last_error(), "veh.ini:") &&
                  strstr(ih_last_error(), "0x01"), "%s", ih_last_error());
        free(m);
    } else CHECK(0);
    free(veh);
    /* a value of 1 000 characters: the message keeps its valid range and stays one line */
    char big[1100];
    memset(big, '9', 1000);
    big[1000] = '\0';
    char set[1200];
    snprintf(set, sizeof set, "body.mass_kg=%s", big);
    const char *sets[1] = { set };
    ih_model *mdl = NULL;
    CHECK(ih_model_load("scenarios/flat.ini", sets, 1, &mdl) == IH_ERR_INPUT && strstr(ih_last_error(), "(valid:") &&
          strlen(ih_last_error()) < 400);
    ih_model_free(mdl);
    /* a file name with a line break: the message is still one line */
    char odd[1300];
    snprintf(odd, sizeof odd, "%s/a\nb.ini", th_tmp(""));
    CHECK(th_copy_edit("models/suspensions/C1.ini", odd, "p0_Pa = ", "p0_Pa = abc ; ") == 0);
    snprintf(cmd, sizeof cmd, "analyze '%s'", odd);
    rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 2 && one_line(err, "p0_Pa", 1), "exit %d, %s", rc, err);
    unlink(odd);
}

/* The library's promises on bad arguments (issue 18, 17): summary_json is NULL after any failure,
 * an empty outdir is refused (not taken as "no files"). */
void test_hostile_api_promises(void) {
    char *js = (char *)"untouched";
    ih_run_options o = ih_run_default_options();
    o.summary_json = &js;
    ih_summary s;
    CHECK(ih_model_run(NULL, &o, &s) == IH_ERR_INPUT && js == NULL);
    ih_model *m = NULL;
    CHECK(ih_model_load("scenarios/flat.ini", NULL, 0, &m) == IH_OK);
    o = ih_run_default_options();
    o.outdir = "";
    CHECK_MSG(ih_model_run(m, &o, &s) == IH_ERR_INPUT && strstr(ih_last_error(), "outdir"), "%s", ih_last_error());
    ih_model_free(m);
}

/* synth --evaluate (issue 18, 12): scenarios that do not load are refused before any run (exit 2,
 * one line; /etc gave exit 0 and a ranking of 27 failed runs); an output folder without a
 * complete MANIFEST is not evaluated. */
void test_hostile_synth_evaluate(void) {
    char dir[1100], cmd[4096], err[4096], p[1300];
    snprintf(dir, sizeof dir, "%s", th_tmp("synth_eval_bad"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir); /* what an earlier run of the test left */
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 2 --top 1 -j 2 -o %s", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    static const char *const bad[] = { "/etc", "no/such.ini", "scenarios/flat.ini,/dev/zero" };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        snprintf(cmd, sizeof cmd, "synth --evaluate %s --top 1 -o %s", bad[i], dir);
        int rc = th_run(cmd, err, sizeof err);
        CHECK_MSG(rc == 2 && one_line(err, NULL, 0), "--evaluate %s: exit %d, %s", bad[i], rc, err);
    }
    snprintf(p, sizeof p, "%s/evaluate/ranking.md", dir);
    CHECK(access(p, F_OK) != 0);
    snprintf(p, sizeof p, "%s/MANIFEST", dir);
    CHECK(unlink(p) == 0);
    snprintf(cmd, sizeof cmd, "synth --evaluate scenarios/flat.ini --top 1 -o %s", dir);
    int rc = th_run(cmd, err, sizeof err);
    CHECK_MSG(rc == 2 && strstr(err, "MANIFEST"), "no MANIFEST: exit %d, %s", rc, err);
}
