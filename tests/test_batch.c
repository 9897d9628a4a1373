/* Batch runs, the trace number format, and the default tolerances. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

#include "harness.h"
#include "io/output.h"

/* The trace's number format: printf's %.9g byte for byte (glibc's is correctly rounded), but -0
 * as 0 and every NaN as nan: random bit patterns over every exponent, random values of the decades a trace holds,
 * values at and around rounding ties of the ninth digit (k + 1/2 units, one ulp either side),
 * around powers of ten, and the special values. The text reads back within half a unit in the
 * ninth digit. */
static unsigned long long xs(unsigned long long *st) {
    *st ^= *st << 13; *st ^= *st >> 7; *st ^= *st << 17;
    return *st;
}

static int same_as_printf(double x) {
    char buf[64], ref[64];
    size_t len = io_fmt_num(x, buf);
    buf[len] = '\0';
    snprintf(ref, sizeof ref, "%.9g", x);
    if (x == 0.0) snprintf(ref, sizeof ref, "0");
    if (isnan(x)) snprintf(ref, sizeof ref, "nan"); /* the sign of a NaN is not printed */
    if (strcmp(buf, ref) != 0) { printf("  %.17g: %s, printf %s\n", x, buf, ref); return 0; }
    if (isfinite(x) && fabs(strtod(buf, NULL) - x) > 5.0000001e-9 * fabs(x)) { printf("  %.17g reads back as %s\n", x, buf); return 0; }
    return 1;
}

void test_number_format(void) {
    unsigned long long st = 88172645463325252ULL;
    long bad = 0, n = 0;
    for (int i = 0; i < 400000; i++, n++) { /* any bit pattern: every exponent, subnormals, nan, inf */
        unsigned long long b = xs(&st);
        double x;
        memcpy(&x, &b, sizeof x);
        bad += !same_as_printf(x);
    }
    for (int i = 0; i < 400000; i++, n++) { /* the decades of a trace */
        double mant = 1.0 + 9.0 * (double)(xs(&st) >> 11) / 9007199254740992.0;
        int e = (int)(xs(&st) % 61) - 30;
        bad += !same_as_printf((xs(&st) & 1 ? -1 : 1) * mant * pow(10.0, e));
    }
    for (int i = 0; i < 200000; i++) { /* ties of the ninth digit: (m + 1/2) 10^(e-8), and one ulp either side */
        double m = 100000000.0 + (double)(xs(&st) % 900000000ULL), e = (double)((int)(xs(&st) % 41) - 20);
        double x = (m + 0.5) * pow(10.0, e - 8);
        bad += !same_as_printf(x) + !same_as_printf(nextafter(x, 0)) + !same_as_printf(nextafter(x, INFINITY));
        n += 3;
    }
    for (int e = -300; e <= 300; e++) { /* powers of ten and their neighbours */
        double x = pow(10.0, e);
        bad += !same_as_printf(x) + !same_as_printf(nextafter(x, 0)) + !same_as_printf(nextafter(x, INFINITY));
        bad += !same_as_printf(x * 0.9999999995) + !same_as_printf(x * 0.99999999949);
        n += 5;
    }
    static const double special[] = { 0.0, 123456789.0, 1e-7, 0.5, 1e9, 999999999.5, 9999999995.0, 1e-5, 1e-4,
                                      DBL_MAX, DBL_MIN, 5e-324, 1e280, 1e-280, 2.5e-320 };
    for (size_t i = 0; i < sizeof special / sizeof *special; i++, n += 2)
        bad += !same_as_printf(special[i]) + !same_as_printf(-special[i]);
    CHECK_MSG(bad == 0, "%ld of %ld numbers differ from printf's %%.9g", bad, n);
    char buf[64];
    size_t l = io_fmt_num(-0.0, buf);
    CHECK(l == 1 && buf[0] == '0');
    l = io_fmt_num(NAN, buf);
    CHECK(l == 3 && !memcmp(buf, "nan", 3));
    l = io_fmt_num(-INFINITY, buf);
    CHECK(l == 4 && !memcmp(buf, "-inf", 4));
    io_row r;
    double row[3] = { 1.5, -2e-7, 0.0 };
    l = io_row_nums(&r, row, 3);
    CHECK_MSG(l == 13 && !memcmp(r.buf, "1.5,-2e-07,0\n", 13), "row: %.*s", (int)l, r.buf);
}

/* The reference text of x with nd significant digits: glibc's %.*e digits (correctly rounded),
 * trailing zeros off, laid out as the trace lays numbers out (exponent form below 1e-4 and from
 * 1e9; e+XX with at least two exponent digits). */
static void ref_text(double x, int nd, char *out) {
    char e[64], dig[40];
    snprintf(e, sizeof e, "%.*e", nd - 1, x);
    const char *p = e;
    char *o = out;
    if (*p == '-') *o++ = *p++;
    int n = 0;
    for (; *p && *p != 'e'; p++)
        if (*p >= '0' && *p <= '9') dig[n++] = *p;
    int ex = atoi(p + 1);
    while (n > 1 && dig[n - 1] == '0') n--;
    if (ex < -4 || ex >= 9) {
        *o++ = dig[0];
        if (n > 1) { *o++ = '.'; memcpy(o, dig + 1, (size_t)n - 1); o += n - 1; }
        o += sprintf(o, "e%c%02d", ex < 0 ? '-' : '+', ex < 0 ? -ex : ex);
    } else if (ex >= 0) {
        for (int i = 0; i <= ex || i < n; i++) {
            if (i == ex + 1) *o++ = '.';
            *o++ = i < n ? dig[i] : '0';
        }
    } else {
        *o++ = '0';
        *o++ = '.';
        for (int i = 0; i < -ex - 1; i++) *o++ = '0';
        memcpy(o, dig, (size_t)n);
        o += n;
    }
    *o = '\0';
}

static int reads_back(const char *s, double x) {
    double y = strtod(s, NULL);
    return memcmp(&x, &y, sizeof x) == 0;
}

/* One finite x against the reference: reads back to x's bits; no correctly rounded %.Ne with
 * fewer digits does (all N when all is set, else the one digit fewer, which fails whenever any
 * shorter one does except at a power of two's lopsided interval); the text is the reference's at
 * its digit count, or, when that one does not read back (possible only at a power of two), x is a
 * power of two; nine digits or fewer (and x normal): io_fmt_num's text. */
static long lopsided;
static int shortest_ok(double x, int all) {
    char buf[64], ref[64], e[64];
    size_t len = io_fmt_shortest(x, buf);
    buf[len] = '\0';
    if (!reads_back(buf, x)) { printf("  %.17g: %s does not read back\n", x, buf); return 0; }
    if (x == 0.0) return !strcmp(buf, signbit(x) ? "-0" : "0");
    int nd = 0;
    for (const char *p = buf; *p && *p != 'e'; p++) nd += *p >= '0' && *p <= '9';
    const char *dot = strchr(buf, '.');
    if (!dot && !strchr(buf, 'e')) /* an integer: its trailing zeros are not significant */
        for (const char *p = buf + len - 1; p > buf && *p == '0'; p--) nd--;
    else if (dot && !strchr(buf, 'e') && fabs(x) < 1) /* 0.000ddd: the leading zeros are not either */
        for (const char *p = buf + (buf[0] == '-'); *p == '0' || *p == '.'; p++) nd -= *p == '0';
    for (int m = nd - 1; m >= 1; m--) {
        snprintf(e, sizeof e, "%.*e", m - 1, x);
        if (reads_back(e, x)) { printf("  %.17g: %s, but %s (%d digits) reads back\n", x, buf, e, m); return 0; }
        if (!all) break;
    }
    ref_text(x, nd, ref);
    if (strcmp(buf, ref) != 0) {
        uint64_t b;
        memcpy(&b, &x, sizeof b);
        snprintf(e, sizeof e, "%.*e", nd - 1, x);
        if (reads_back(e, x) || (b & ((1ull << 52) - 1)) != 0) { printf("  %.17g: %s, correctly rounded %s\n", x, buf, ref); return 0; }
        lopsided++;
    }
    if (nd <= 9 && fabs(x) >= DBL_MIN) { /* a normal number (a subnormal's nine digits need not read back nearest) */
        char n9[64];
        size_t l9 = io_fmt_num(x, n9);
        n9[l9] = '\0';
        if (strcmp(n9, buf) != 0) { printf("  %.17g: %s, io_fmt_num %s\n", x, buf, n9); return 0; }
    }
    return 1;
}

void test_number_shortest(void) {
    unsigned long long st = 0x9E3779B97F4A7C15ULL;
    long bad = 0, n = 0;
    for (int i = 0; i < 1000000; i++) { /* any finite bit pattern: every exponent, subnormals */
        unsigned long long b = xs(&st);
        double x;
        memcpy(&x, &b, sizeof x);
        if (!isfinite(x)) continue;
        bad += !shortest_ok(x, (i & 15) == 0);
        n++;
    }
    for (int i = 0; i < 200000; i++, n++) { /* the decades of a trace */
        double mant = 1.0 + 9.0 * (double)(xs(&st) >> 11) / 9007199254740992.0;
        int e = (int)(xs(&st) % 61) - 30;
        bad += !shortest_ok((xs(&st) & 1 ? -1 : 1) * mant * pow(10.0, e), 0);
    }
    for (int i = 0; i < 100000; i++) { /* ties: 17 and 18 significant digits ending in 5, and one ulp either side */
        char s[64];
        int e = (int)(xs(&st) % 617) - 308; /* one draw a statement: the same values whatever the compiler's argument order */
        int lead = 1 + (int)(xs(&st) % 9);
        unsigned long long rest = xs(&st) % ((i & 1) ? 10000000000000000ULL : 1000000000000000ULL);
        snprintf(s, sizeof s, "%d.%0*llu5e%d", lead, 15 + (i & 1), rest, e);
        double x = strtod(s, NULL);
        if (!isfinite(x) || x == 0.0) continue;
        bad += !shortest_ok(x, 0) + !shortest_ok(nextafter(x, 0), 0) + !shortest_ok(nextafter(x, INFINITY), 0);
        n += 3;
    }
    for (int c = 1; c <= 20000; c++, n++) { /* the smallest subnormals, one by one */
        double x;
        unsigned long long b = (unsigned long long)c;
        memcpy(&x, &b, sizeof x);
        bad += !shortest_ok(x, 1);
    }
    for (int k = -1074; k <= 1023; k++) { /* powers of two (the lopsided intervals) and their neighbours */
        double x = ldexp(1.0, k);
        bad += !shortest_ok(x, 1) + !shortest_ok(nextafter(x, 0), 1);
        n += 2;
        if (k < 1023) { bad += !shortest_ok(nextafter(x, INFINITY), 1); n++; }
    }
    for (int e = -323; e <= 308; e++) { /* powers of ten and their neighbours */
        char s[16];
        snprintf(s, sizeof s, "1e%d", e);
        double x = strtod(s, NULL);
        bad += !shortest_ok(x, 1) + !shortest_ok(nextafter(x, 0), 1) + !shortest_ok(nextafter(x, INFINITY), 1);
        n += 3;
    }
    for (int k = 0; k <= 20000; k++, n++) bad += !shortest_ok((double)k * 0.002, 0); /* a trace's times */
    static const double special[] = { 0.0, 1.0, 0.1, 0.2, 0.3, 1.0 / 3.0, 2.0 / 3.0, 123456789.0, 1e9, 999999999.5,
                                      9007199254740992.0, 9007199254740993.0, 18014398509481984.0, 1e16, 1e17, 1e22,
                                      1e23, 5e-324, 1e-323, DBL_MIN, 2.225073858507201e-308, DBL_MAX,
                                      1.7976931348623155e308, 9.9999999999999999e-5, 1e-4, 1e-5, 5000000.0 };
    for (size_t i = 0; i < sizeof special / sizeof *special; i++, n += 2)
        bad += !shortest_ok(special[i], 1) + !shortest_ok(-special[i], 1);
    CHECK_MSG(bad == 0, "%ld of %ld numbers not the shortest correctly rounded text", bad, n);
    printf("  %ld numbers; %ld at powers of two where the nearest digits fall outside the interval\n", n, lopsided);
    char buf[64];
    size_t l = io_fmt_shortest(-0.0, buf);
    CHECK(l == 2 && !memcmp(buf, "-0", 2));
    l = io_fmt_shortest(NAN, buf);
    CHECK(l == 3 && !memcmp(buf, "nan", 3));
    l = io_fmt_shortest(-INFINITY, buf);
    CHECK(l == 4 && !memcmp(buf, "-inf", 4));
    l = io_fmt_shortest(INFINITY, buf);
    CHECK(l == 3 && !memcmp(buf, "inf", 3));
    l = io_fmt_shortest(0.1, buf);
    CHECK_MSG(l == 3 && !memcmp(buf, "0.1", 3), "%.*s", (int)l, buf);
    l = io_fmt_shortest(1.0 / 3.0, buf);
    CHECK_MSG(l == 18 && !memcmp(buf, "0.3333333333333333", 18), "%.*s", (int)l, buf);
    l = io_fmt_shortest(-1234567890123.5, buf);
    CHECK_MSG(l == 20 && !memcmp(buf, "-1.2345678901235e+12", 20), "%.*s", (int)l, buf);
}

static double metric(const char *dir, const char *key) {
    char p[1200];
    snprintf(p, sizeof p, "%s/summary.json", dir);
    return th_json_number(p, key);
}

/* The shipped default tolerances agree with a 100x tighter run within 1 % on the peak metrics. */
void test_default_tolerances(void) {
    static const char *const runs[][3] = {
        { "scenarios/bump.ini", "", "az_max_mps2,pitch_max_deg,defl_max_m,defl_min_m" },
        { "scenarios/bump.ini", "--set scenario.suspension=../models/suspensions/U1.ini",
          "az_max_mps2,pitch_max_deg,defl_max_m,defl_min_m" },
        { "scenarios/bump.ini", "--set scenario.suspension=../models/suspensions/C9.ini", "az_max_mps2,pitch_max_deg" },
        { "scenarios/bump_left.ini", "--set scenario.suspension=../models/suspensions/C17.ini", "az_max_mps2,roll_max_deg" },
        { "scenarios/fishhook.ini", "--set scenario.speed_kmh=40 --set steer.amplitude_deg=343",
          "roll_max_deg,ltr_max,ay_max_mps2,yaw_rate_max_dps" },
        { "scenarios/fishhook.ini", "--set scenario.speed_kmh=40 --set steer.amplitude_deg=343 "
          "--set scenario.suspension=../models/suspensions/U1.ini", "roll_max_deg,ltr_max,ay_max_mps2,yaw_rate_max_dps" },
        { "scenarios/braking.ini", "", "pitch_max_deg,stopping_distance_m,mean_decel_mps2" },
        { "scenarios/random_road.ini", "--set scenario.duration_s=10", "az_wk_rms_mps2,az_max_mps2,pitch_max_deg,defl_max_m" },
        /* the peaks issue 19 found off by more than 1 % at the earlier defaults (1.98 %, 1.44 %),
         * the largest of tools/tolerance_study with CVODE's own Newton (0.59 %) and the largest
         * with the Broyden-updated one (0.79 %, 0.71 %) */
        { "scenarios/step_steer.ini", "--set scenario.suspension=../models/suspensions/U2.ini", "defl_max_m,roll_max_deg,ltr_max" },
        { "scenarios/bump_left.ini", "--set scenario.suspension=../models/suspensions/U3bar.ini", "fz_min_N,roll_max_deg" },
        { "scenarios/step_steer.ini", "--set scenario.suspension=../models/suspensions/U1.ini", "defl_max_m,roll_max_deg" },
        { "scenarios/braking.ini", "--set scenario.suspension=../models/suspensions/C12.ini", "az_max_mps2,pitch_max_deg" },
        { "scenarios/braking.ini", "--set scenario.suspension=../models/suspensions/C11.ini",
          "mean_decel_mps2,stopping_distance_m" },
        /* the peaks that cross 1 % first when atol_vel_mps is doubled from the default (3.16 %,
         * 1.80 % at twice the old 1e-4) and the largest difference at the default (0.27 %) */
        { "scenarios/sis.ini", "--set scenario.suspension=../models/suspensions/C11.ini", "az_max_mps2,pitch_max_deg" },
        { "scenarios/brake_in_turn.ini", "--set scenario.suspension=../models/suspensions/C12.ini", "az_max_mps2" } };
    const int nruns = (int)(sizeof runs / sizeof runs[0]);
    const char *tight = "--set solver.rtol=1e-6 --set solver.atol_pos_m=1e-8 --set solver.atol_ang_rad=1e-8 "
                        "--set solver.atol_rate_radps=1e-7 "
                        "--set solver.atol_vel_mps=3e-8 --set solver.atol_p_Pa=1 --set solver.atol_q_m3ps=1e-10 "
                        "--set solver.max_step_s=0.0005";
    for (int i = 0; i < nruns; i++) {
        char cmd[2048], err[2048], a[64], b[64];
        snprintf(a, sizeof a, "tol_default_%d", i);
        snprintf(b, sizeof b, "tol_tight_%d", i);
        char da[1100], db[1100];
        snprintf(da, sizeof da, "%s", th_tmp(a));
        snprintf(db, sizeof db, "%s", th_tmp(b));
        snprintf(cmd, sizeof cmd, "run %s -o %s %s", runs[i][0], da, runs[i][1]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        snprintf(cmd, sizeof cmd, "run %s -o %s %s %s", runs[i][0], db, runs[i][1], tight);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        char keys[256];
        snprintf(keys, sizeof keys, "%s", runs[i][2]);
        char *save = NULL;
        for (char *k = strtok_r(keys, ",", &save); k; k = strtok_r(NULL, ",", &save)) {
            double x = metric(da, k), y = metric(db, k);
            CHECK_MSG(fabs(x - y) <= 0.01 * fabs(y), "%s %s %s: default %g, tight %g", runs[i][0], runs[i][1], k, x, y);
        }
    }
}

static int count_lines(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    int n = 0, c;
    while ((c = fgetc(f)) != EOF) n += c == '\n';
    fclose(f);
    return n;
}

/* A batch records failures without stopping, exits non-zero, and its tables have one row per run;
 * --resume skips unchanged runs; two shards merged give the same summary as one batch. */
void test_batch(void) {
    char cmd[2048], err[4096];
    const char *plan = "--scenarios scenarios/flat.ini,scenarios/bump_left.ini "
                       "--suspensions 'models/suspensions/U1.ini,models/suspensions/C1.ini' "
                       "--vary body.mass_kg=13000,-5 --baseline U1";
    snprintf(cmd, sizeof cmd, "batch %s -j 2 -o %s", plan, th_tmp("batch"));
    CHECK(th_run(cmd, err, sizeof err) == 1); /* the mass -5 runs fail */
    CHECK(count_lines(th_tmp("batch/summary.csv")) == 1 + 8);
    /* stderr is a file here, as under Slurm or nohup: a plain progress line at each tenth of the
     * 8 runs (1/8 is 12 %, so every run is a tenth of its own), in order, ending at 8/8 */
    const char *p = err;
    for (int k = 1; k <= 8 && p; k++) {
        char want[64];
        snprintf(want, sizeof want, "  batch: %d/8 runs (%d %%), ", k, 100 * k / 8);
        p = strstr(p, want);
        CHECK_MSG(p != NULL, "no progress line '%s' in order in:\n%s", want, err);
    }
    CHECK(!strchr(err, '\r')); /* no terminal rewrite in a log */
    th_csv c;
    CHECK(th_csv_read(th_tmp("batch/summary.csv"), &c) == 0);
    th_csv_free(&c);
    FILE *f = fopen(th_tmp("batch/summary.csv"), "r");
    char line[8192];
    int ok = 0, bad = 0;
    while (f && fgets(line, sizeof line, f)) {
        ok += strstr(line, ",13000,ok,") != NULL;
        /* the message starts with '-': written as text, neutralised against formula injection (docs/TABLES.md) */
        bad += strstr(line, ",-5,bad_input,not started,\"'--set: [body] mass_kg = -5 is out of range") != NULL;
    }
    if (f) fclose(f);
    CHECK(ok == 4 && bad == 4);
    CHECK(count_lines(th_tmp("batch/summary.md")) > 10);
    /* a run folder of an older ihsim (MANIFEST format 1, FNV-1a hashes) is stale for --merge, with
     * the reason, and --resume runs it again */
    {
        char mf[1200], old[64] = "";
        snprintf(mf, sizeof mf, "%s/MANIFEST", th_tmp("batch/flat/U1__body.mass_kg=13000"));
        char *text = th_slurp(mf);
        CHECK(text && !strncmp(text, "ihsim manifest 2\n", 17));
        if (text) {
            text[15] = '1';
            FILE *g = fopen(mf, "w");
            if (g) { fputs(text, g); fclose(g); }
            free(text);
        }
        snprintf(cmd, sizeof cmd, "batch %s -o %s --merge", plan, th_tmp("batch"));
        CHECK(th_run(cmd, err, sizeof err) == 1 && strstr(err, "older ihsim"));
        th_csv m;
        CHECK(th_csv_read(th_tmp("batch/summary.csv"), &m) == 0);
        th_csv_free(&m);
        FILE *g = fopen(th_tmp("batch/summary.csv"), "r");
        while (g && fgets(line, sizeof line, g))
            if (strstr(line, "flat,U1") && strstr(line, ",13000,")) snprintf(old, sizeof old, "%.20s", strstr(line, "stale") ? "stale" : "not stale");
        if (g) fclose(g);
        CHECK_MSG(!strcmp(old, "stale"), "U1 13000 row: %s", old);
        CHECK(count_lines(th_tmp("batch/summary.csv")) == 1 + 8);
    }
    /* resume: the four good runs are skipped (their traces are not rewritten) */
    unsigned long long h = th_file_hash(th_tmp("batch/bump_left/C1__body.mass_kg=13000/trace.csv"));
    snprintf(cmd, sizeof cmd, "batch %s -j 2 -o %s --resume", plan, th_tmp("batch"));
    CHECK(th_run(cmd, err, sizeof err) == 1);
    CHECK(h != 0 && th_file_hash(th_tmp("batch/bump_left/C1__body.mass_kg=13000/trace.csv")) == h);
    /* shards 1/2 and 2/2 into one folder, merged, give the same table */
    for (int k = 1; k <= 2; k++) {
        snprintf(cmd, sizeof cmd, "batch %s -j 1 -o %s --shard %d/2", plan, th_tmp("shards"), k);
        th_run(cmd, err, sizeof err);
    }
    snprintf(cmd, sizeof cmd, "batch %s -o %s --merge", plan, th_tmp("shards"));
    CHECK(th_run(cmd, err, sizeof err) == 1);
    CHECK(count_lines(th_tmp("shards/summary.csv")) == 9);
    /* the tables are the same bytes: merged shards, -j 2, and -j 1 (no wall-clock figure in them) */
    snprintf(cmd, sizeof cmd, "batch %s -j1 -o %s", plan, th_tmp("batch_j1"));
    CHECK(th_run(cmd, err, sizeof err) == 1);
    static const char *const tables[2] = { "summary.csv", "summary.md" };
    for (int i = 0; i < 2; i++) {
        char a[64], b2[64], c2[64];
        snprintf(a, sizeof a, "batch/%s", tables[i]);
        snprintf(b2, sizeof b2, "shards/%s", tables[i]);
        snprintf(c2, sizeof c2, "batch_j1/%s", tables[i]);
        unsigned long long ha = th_file_hash(th_tmp(a));
        CHECK_MSG(ha != 0 && ha == th_file_hash(th_tmp(b2)) && ha == th_file_hash(th_tmp(c2)), "%s differs", tables[i]);
    }
    /* --list prints one self-contained command per run */
    snprintf(cmd, sizeof cmd, "batch %s --list", plan);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    CHECK(count_lines(th_tmp("last_stderr.txt.out")) == 8);
}
