/* The comparison table (src/study/table.c): differences within a metric's noise floor are "=" and
 * never bold; every column in one notation with 4 significant digits; headers with units. The
 * expected cells are written out by hand from the floors of docs/TABLES.md. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ihsim/ihsim_study.h"
#include "harness.h"

/* The table written to a string. */
static char *table_text(const ih_table_spec *t) {
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return NULL;
    ih_table_write(f, t);
    fclose(f);
    return buf;
}

/* The braking case of issue 21: LTR and ay of a straight stop (noise, 1e-5..1e-4), mean
 * deceleration 4.911 against 4.909 m/s^2 (within 0.01), lowest tyre load 9664 and 11364 N. */
void test_table_noise_floor(void) {
    ih_table_metric cols[4] = { *ih_table_metric_find("ltr_max"), *ih_table_metric_find("ay_max_mps2"), *ih_table_metric_find("mean_decel_mps2"),
                           *ih_table_metric_find("fz_min_N") };
    double v[2 * 4] = { 1.2e-5, 1.2e-5, 4.909, 9664.0,
                        4.9e-4, 8.5e-4, 4.911, 11364.0 };
    const char *labels[2] = { "U1", "C1" }, *heads[1] = { "run" };
    ih_table_spec t = { cols, 4, 2, v, labels, 1, heads, 1, 0, NULL, NULL };
    char *md = table_text(&t);
    CHECK(md != NULL);
    if (!md) return;
    printf("%s", md);
    /* headers: labels with units */
    CHECK(strstr(md, "| run | peak LTR (-) | peak ay (m/s^2) | mean deceleration (m/s^2) | lowest tyre load (N) |") != NULL);
    /* within the floors: "=", no percentage of noise, no bold in those columns */
    CHECK(strstr(md, "| C1 | 4.900e-04 (=) | 8.500e-04 (=) | 4.911 (=) |") != NULL);
    CHECK(!strstr(md, "**4.9") && !strstr(md, "**1.2") && !strstr(md, "**8.5") && !strstr(md, "**4.9"));
    /* out of the floor: the difference, and the best (higher tyre load) in bold; one notation */
    CHECK(strstr(md, "| U1 | 1.200e-05 | 1.200e-05 | 4.909 | 9660 |") != NULL);
    CHECK(strstr(md, "**11360 (+17.6 %)**") != NULL);
    CHECK(!strstr(md, "e+04"));
    free(md);
}

/* One notation per column and 4 significant digits of its largest value. */
void test_table_notation(void) {
    static const struct { double v[3]; const char *want[3]; } cases[] = {
        { { 9664, 11364, 850 }, { "9660", "11360", "850" } },
        { { 4.911, 4.909, 0.5 }, { "4.911", "4.909", "0.500" } },
        { { 1e-5, 2e-4, 3e-4 }, { "1.000e-05", "2.000e-04", "3.000e-04" } },
        { { 123456, 1, 2 }, { "1.235e+05", "1.000e+00", "2.000e+00" } },
        { { 0.01234, 0.5, 0.9999 }, { "0.0123", "0.5000", "0.9999" } } };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ih_table_fmt f = ih_table_column_format(cases[i].v, 3, 1);
        for (int k = 0; k < 3; k++) {
            char b[32];
            ih_table_number(b, sizeof b, f, cases[i].v[k]);
            CHECK_MSG(!strcmp(b, cases[i].want[k]), "case %zu: %.9g shown %s, want %s", i, cases[i].v[k], b, cases[i].want[k]);
        }
    }
    /* every metric of the deciding lists is in the table, with a unit and a floor */
    for (int h = 0; h < 2; h++)
        for (const char *const *k = ih_table_deciding(h); *k; k++) {
            const ih_table_metric *m = ih_table_metric_find(*k);
            CHECK_MSG(m && m->label && m->unit && m->floor_abs > 0, "%s", *k);
        }
}

/* Significant digits of a number as printed ("0.06523": 4, "1.237e-05": 4, "11360": 4, "0": 1):
 * from the first nonzero digit to the end of the mantissa, an integer's trailing zeros not counted. */
static int sig_digits(const char *s) {
    char m[64];
    snprintf(m, sizeof m, "%.*s", (int)strcspn(s, "e"), s);
    int point = strchr(m, '.') != NULL;
    size_t end = strlen(m);
    while (!point && end > 1 && m[end - 1] == '0') end--;
    int n = 0, lead = 1;
    for (size_t i = 0; i < end; i++) {
        if (m[i] < '0' || m[i] > '9' || (lead && m[i] == '0')) continue;
        lead = 0;
        n++;
    }
    return n ? n : 1;
}

/* make demo's console table (tools/demo.sh): every number at most 4 significant digits, the
 * column's largest with 4, and the values those of the runs' own summary.json. */
void test_demo_table(void) {
    char cmd[4096], line[4096];
    const char *bin = getenv("IHSIM_BIN") ? getenv("IHSIM_BIN") : "build/ihsim";
    char out[1024];
    snprintf(out, sizeof out, "%s", th_tmp("demo"));
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && IHSIM_DEMO_OUT='%s' tools/demo.sh '%.1000s' 2>/dev/null", out, out, bin);
    FILE *p = popen(cmd, "r");
    CHECK(p != NULL);
    if (!p) return;
    int rows = 0, cells = 0, four = 0;
    double wk[2] = { NAN, NAN };
    while (fgets(line, sizeof line, p)) {
        if (strncmp(line, "| U1 |", 6) && strncmp(line, "| C1 |", 6)) continue;
        int k = 0, run = line[2] == 'C';
        rows++;
        for (char *s = line, *t; (t = strsep(&s, "|"));) {
            while (*t == ' ' || *t == '*') t++;
            if (k++ < 4 || !*t || !strchr("-0123456789", *t) || !strcmp(t, "-")) continue; /* labels, yes/no, empty */
            char num[64];
            sscanf(t, "%63[-+.0-9e]", num);
            int d = sig_digits(num);
            cells++;
            four += d == 4;
            CHECK_MSG(d <= 4, "'%s' has %d significant digits", num, d);
            if (k == 5) wk[run] = atof(num); /* the Wk RMS column */
        }
    }
    CHECK(pclose(p) == 0);
    CHECK_MSG(rows == 2 && cells >= 16 && four >= cells / 2, "%d rows, %d numbers, %d with 4 digits", rows, cells, four);
    /* the values are the runs': bump_U1 and bump_C1/summary.json, to the 3 decimals shown */
    for (int i = 0; i < 2; i++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/bump_%s/summary.json", out, i ? "C1" : "U1");
        CHECK_NEAR(wk[i], th_json_number(path, "az_wk_rms_mps2"), 5e-4);
    }
}

/* synth --evaluate's ranking ranks ahead only beyond the noise floor: on the straight stop every
 * suspension's stopping distance is within millimetres. The expected ranks are recomputed here from
 * the runs' summary.json and the floor of docs/TABLES.md (0.01 m). */
void test_synth_ranking_floor(void) {
    char dir[1024], cmd[2400], err[4096], line[1024];
    snprintf(dir, sizeof dir, "%s", th_tmp("rank_floor"));
    snprintf(cmd, sizeof cmd, "synth --types BBBB -j 2 -o '%s'", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(cmd, sizeof cmd, "synth --evaluate scenarios/braking.ini --top 3 -j 2 -o '%s'", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    char names[64][64];
    int rank[64], n = 0;
    double d[64];
    snprintf(cmd, sizeof cmd, "%s/evaluate/ranking.csv", dir);
    FILE *f = fopen(cmd, "r");
    while (f && n < 64 && fgets(line, sizeof line, f)) {
        char *q = strrchr(line, '"'); /* after the quoted wiring: score,rank,metric,value,rank,mean */
        if (!q || sscanf(line, "%63[^,]", names[n]) != 1) continue;
        char *fields[8], *s = q + 2, *t;
        int k = 0;
        while (k < 8 && (t = strsep(&s, ","))) fields[k++] = t;
        if (k < 5) continue;
        rank[n] = atoi(fields[4]);
        char path[1400];
        snprintf(path, sizeof path, "%s/evaluate/braking/%.63s/summary.json", dir, names[n]);
        d[n] = th_json_number(path, "stopping_distance_m");
        n++;
    }
    if (f) fclose(f);
    CHECK_MSG(n == 29, "%d rows", n);
    int spread = 0;
    for (int r = 0; r < n; r++) {
        int want = 1;
        for (int q = 0; q < n; q++) want += d[q] < d[r] - 0.01;
        spread |= d[r] != d[0];
        CHECK_MSG(rank[r] == want, "%s: %.6f m ranked %d, want %d", names[r], d[r], rank[r], want);
    }
    CHECK(spread); /* the distances differ (by less than the floor): a ranking by value would not tie */
}

/* docs/TABLES.md lists the program's metric table, row by row. */
void test_table_docs(void) {
    FILE *f = fopen("docs/TABLES.md", "r");
    static char doc[65536];
    size_t n = f ? fread(doc, 1, sizeof doc - 1, f) : 0;
    if (f) fclose(f);
    doc[n] = '\0';
    CHECK(n > 0);
    int rows = 0;
    for (const ih_table_metric *m = ih_table_metrics(); m->key; m++, rows++) {
        char row[256];
        snprintf(row, sizeof row, "| `%s` | %s | %s | %s | %g |\n", m->key, m->label, m->unit[0] ? m->unit : "yes/no",
                 m->better > 0 ? "higher" : m->better < 0 ? "lower" : "neither", m->floor_abs);
        CHECK_MSG(strstr(doc, row) != NULL, "docs/TABLES.md lacks %s", row);
    }
    CHECK(rows >= 20);
}

/* The 4-digit formatter at decade boundaries: a sweep of values near every power of ten from 1e-6
 * to 1e7 (just below, at, just above; the ones that round up to the next decade included). The
 * reference is computed here by hand: the decade E of the value rounded to 4 digits, the mantissa
 * r = round(v / 10^(E-3)); scientific exactly when E >= 5 or E < -3 (docs/TABLES.md). */
void test_table_decades(void) {
    static const double rel[] = { -6e-4, -6e-5, -4e-5, -4e-6, -1e-9, 0, 1e-9, 4e-6, 4e-5, 6e-5, 6e-4 };
    int cases = 0;
    for (int e10 = -6; e10 <= 7; e10++)
        for (size_t k = 0; k < sizeof rel / sizeof rel[0]; k++)
            for (int sign = 1; sign >= -1; sign -= 2) {
                double v = sign * pow(10.0, e10) * (1.0 + rel[k]);
                int E = (int)floor(log10(fabs(v)));
                double r = round(fabs(v) / pow(10.0, E - 3));
                if (r >= 10000) { E++; r = round(fabs(v) / pow(10.0, E - 3)); }
                double want = sign * r * pow(10.0, E - 3);
                int sci = E >= 5 || E < -3;
                ih_table_fmt f = ih_table_column_format(&v, 1, 1);
                char b[48];
                ih_table_number(b, sizeof b, f, v);
                double got = strtod(b, NULL);
                int is_sci = strchr(b, 'e') != NULL;
                /* a fixed integer's trailing zeros are not significant (11360): at least 4 digits up to the point */
                int d = sig_digits(b);
                CHECK_MSG(is_sci == sci && fabs(got - want) <= 1e-9 * fabs(want) && (d == 4 || (!is_sci && !strchr(b, '.') && d < 4 &&
                          strlen(b) - (b[0] == '-') >= 4)), "%.9g shown '%s' (want %.6g, %s)", v, b, want, sci ? "scientific" : "fixed");
                /* in fixed notation the digits after the first nonzero one are 4 at most */
                if (!is_sci && strchr(b, '.')) CHECK_MSG(d == 4, "%.9g shown '%s': %d digits", v, b, d);
                cases++;
            }
    CHECK(cases == 14 * 11 * 2);
    /* the two: 9.99996 is 10.00, 99999.7 is 1.000e+05 */
    double a = 9.99996, c = 99999.7;
    char b[48];
    ih_table_number(b, sizeof b, ih_table_column_format(&a, 1, 1), a);
    CHECK_MSG(!strcmp(b, "10.00"), "%s", b);
    ih_table_number(b, sizeof b, ih_table_column_format(&c, 1, 1), c);
    CHECK_MSG(!strcmp(b, "1.000e+05"), "%s", b);
}

/* The noise floors of the metric table, written out here from issue 21's list (LTR 1e-3, angles
 * 0.01 deg, accelerations 0.01 m/s^2, travel 0.1 mm, load 1 N, times 0.01 s, speeds 0.01 km/h,
 * yes/no half a step): a difference of 0.9 floor is "=" and never bold, 1.1 floor is a difference.
 * Halving (or doubling) any floor in src/study/table.c fails here, whatever docs/TABLES.md says. */
void test_table_floors(void) {
    static const struct { const char *key; double floor; } want[] = {
        { "az_wk_rms_mps2", 0.01 }, { "az_rms_mps2", 0.01 }, { "az_max_mps2", 0.01 }, { "seat_az_wk_rms_mps2", 0.01 },
        { "seat_av_comfort_mps2", 0.01 }, { "roll_max_deg", 0.01 }, { "pitch_max_deg", 0.01 }, { "defl_max_m", 1e-4 },
        { "defl_min_m", 1e-4 }, { "fz_min_N", 1.0 }, { "wheel_lift", 0.5 }, { "rollover", 0.5 }, { "rollover_time_s", 0.01 },
        { "two_wheel_lift", 0.5 }, { "two_wheel_lift_height", 0.5 }, { "ltr_max", 1e-3 }, { "delta_sw_0p3g_deg", 0.01 },
        { "fishhook_amplitude_deg", 0.01 }, { "ay_max_mps2", 0.01 }, { "yaw_rate_max_dps", 0.01 }, { "stopping_distance_m", 0.01 },
        { "mean_decel_mps2", 0.01 }, { "tyre_out_of_range_s", 0.01 }, { "wheel_slip_max", 1e-3 }, { "lift_time_s", 0.01 },
        { "critical_speed_kmh", 0.01 } };
    int n = 0;
    for (const ih_table_metric *m = ih_table_metrics(); m->key; m++) n++;
    CHECK_MSG(n == (int)(sizeof want / sizeof want[0]), "%d metrics in the table, %zu here", n, sizeof want / sizeof want[0]);
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        const ih_table_metric *m = ih_table_metric_find(want[i].key);
        CHECK_MSG(m != NULL, "%s", want[i].key);
        if (!m) continue;
        CHECK_MSG(m->floor_abs == want[i].floor, "%s: floor %g, want %g", m->key, m->floor_abs, want[i].floor);
        if (!m->unit[0]) continue; /* yes/no: no percentage, no "=" */
        double base = 1.0, fl = want[i].floor;
        for (int k = 0; k < 2; k++) {
            double d = k ? 1.1 * fl : 0.9 * fl;
            double v[3] = { base, base + d, base - 5 * fl }; /* the third row: out of the floor, so a column has a best */
            const char *labels[3] = { "A", "B", "C" }, *heads[1] = { "run" };
            ih_table_metric col = *m;
            ih_table_spec t = { &col, 1, 3, v, labels, 1, heads, 1, 0, NULL, NULL };
            char cell[96];
            ih_table_cell(&t, 1, 0, ih_table_column_format(v, 3, 1), cell, sizeof cell);
            CHECK_MSG((strstr(cell, "(=)") != NULL) == !k, "%s: %g apart shown '%s'", m->key, d, cell);
            CHECK_MSG(ih_table_differ(m, base, base + d) == k, "%s: ih_table_differ at %g", m->key, d);
            /* higher better: B is best, A with it only within the floor; lower better: C alone */
            if (m->better > 0)
                CHECK_MSG(ih_table_is_best(&t, 1, 0) && ih_table_is_best(&t, 0, 0) == !k && !ih_table_is_best(&t, 2, 0), "%s: best at %g apart", m->key, d);
            else if (m->better < 0)
                CHECK_MSG(ih_table_is_best(&t, 2, 0) && !ih_table_is_best(&t, 0, 0) && !ih_table_is_best(&t, 1, 0), "%s: best at %g apart", m->key, d);
        }
    }
}

/* One natural order everywhere (issue 21): the 26 shipped suspensions U1, U1bar, ..., U4bar, C1,
 * ..., C18, written out here; ih_natcmp sorts them so from any order, batch plans its runs so
 * (the files of a glob), and tools/plotstyle.py's natural_key agrees. */
void test_natural_order(void) {
    static const char *const want[] = { "U1", "U1bar", "U2", "U2bar", "U3", "U3bar", "U4", "U4bar", "C1", "C2", "C3", "C4", "C5",
                                        "C6", "C7", "C8", "C9", "C10", "C11", "C12", "C13", "C14", "C15", "C16", "C17", "C18" };
    enum { N = sizeof want / sizeof want[0] };
    const char *v[N];
    for (int i = 0; i < N; i++) v[i] = want[(i * 7 + 3) % N]; /* 7 is prime to 26: a permutation */
    qsort(v, N, sizeof v[0], (int (*)(const void *, const void *))strcmp); /* the C-before-U order of strcmp */
    for (int i = 1; i < N; i++) /* insertion sort by ih_natcmp */
        for (int j = i; j > 0 && ih_natcmp(v[j - 1], v[j]) > 0; j--) { const char *t = v[j]; v[j] = v[j - 1]; v[j - 1] = t; }
    for (int i = 0; i < N; i++) CHECK_MSG(!strcmp(v[i], want[i]), "%d: %s, want %s", i, v[i], want[i]);
    CHECK(ih_natcmp("models/suspensions/U4bar.ini", "models/suspensions/C1.ini") < 0);
    CHECK(ih_natcmp("x/C2.ini", "a/C10.ini") < 0 && ih_natcmp("C010", "C9") > 0);
    /* batch's plan: --list prints the runs in the plan's order */
    char cmd[1024];
    const char *bin = getenv("IHSIM_BIN") ? getenv("IHSIM_BIN") : "build/ihsim";
    snprintf(cmd, sizeof cmd, "%s batch --scenarios scenarios/bump.ini --suspensions 'models/suspensions/*.ini' --list -o %s 2>&1",
             bin, th_tmp("natorder"));
    FILE *p = popen(cmd, "r");
    char line[8192];
    int k = 0;
    while (p && fgets(line, sizeof line, p)) {
        const char *s = strstr(line, "suspensions/");
        if (!s) continue;
        char name[64];
        if (sscanf(s + 12, "%63[A-Za-z0-9]", name) != 1) continue;
        CHECK_MSG(k < N && !strcmp(name, want[k]), "batch --list run %d: %s, want %s", k, name, k < N ? want[k] : "none");
        k++;
    }
    if (p) pclose(p);
    CHECK_MSG(k == N, "%d runs listed", k);
    /* an explicit list in another order: planned in the natural order too */
    snprintf(cmd, sizeof cmd, "%s batch --scenarios scenarios/bump.ini --suspensions models/suspensions/C2.ini,models/suspensions/U1.ini,"
             "models/suspensions/C10.ini --list -o %s 2>&1", bin, th_tmp("natorder"));
    p = popen(cmd, "r");
    static const char *const want3[3] = { "U1", "C2", "C10" };
    k = 0;
    while (p && fgets(line, sizeof line, p)) {
        const char *s = strstr(line, "suspensions/");
        char name[64];
        if (!s || sscanf(s + 12, "%63[A-Za-z0-9]", name) != 1) continue;
        CHECK_MSG(k < 3 && !strcmp(name, want3[k]), "explicit list, run %d: %s", k, name);
        k++;
    }
    if (p) pclose(p);
    CHECK(k == 3);
    /* the plot tools' order */
    snprintf(cmd, sizeof cmd, "cd tools && /usr/bin/python3 -c 'import plotstyle; import sys; "
             "print(\",\".join(sorted(sys.argv[1].split(\",\"), key=plotstyle.natural_key)))' C10,U2bar,C1,U1,C2,U1bar,U4");
    p = popen(cmd, "r");
    CHECK(p && fgets(line, sizeof line, p) && !strcmp(line, "U1,U1bar,U2bar,U4,C1,C2,C10\n"));
    if (p) pclose(p);
}

/* The public table functions given hostile arguments (review r3): NULL names and tables, negative
 * sizes and a baseline past the last row do not crash or read beyond v; ih_md_escape fills its
 * buffer to len - 1 bytes. */
void test_table_hostile_arguments(void) {
    CHECK(ih_table_metric_find(NULL) == NULL && ih_table_critical_note(NULL) == NULL);
    CHECK(ih_natcmp(NULL, NULL) == 0 && ih_natcmp(NULL, "C1") > 0 && ih_natcmp("C1", NULL) < 0);
    CHECK(!strcmp(ih_csv_uncell(NULL), "") && ih_table_critical_columns(NULL, 6, 1.0) == 0);
    CHECK(!strcmp(ih_csv_uncell("'"), "'") && !strcmp(ih_csv_uncell("'=x"), "=x") && !strcmp(ih_csv_uncell("'a"), "'a"));
    char buf[16] = "x";
    ih_table_header(buf, sizeof buf, NULL);
    CHECK(buf[0] == '\0');
    ih_md_escape(buf, 3, "ab");
    CHECK_MSG(!strcmp(buf, "ab"), "'ab' in 3 bytes: '%s'", buf);
    ih_md_escape(buf, 3, "a|b");
    CHECK_MSG(!strcmp(buf, "a"), "'a|b' in 3 bytes: '%s' (no half escape)", buf);
    ih_md_escape(buf, 1, "a");
    CHECK(buf[0] == '\0');
    ih_md_escape(buf, sizeof buf, "-a=b+c@d-e");
    CHECK_MSG(!strcmp(buf, "\\-a=b+c@d-e"), "only a leading - = + @ escaped: '%s'", buf);
    const ih_table_metric *m = ih_table_metric_find("az_wk_rms_mps2");
    CHECK(m != NULL);
    if (!m) return;
    /* two rows; v holds two more values past them, which a baseline of row 2 must not reach */
    double v[4] = { 1.0, 2.0, 4.0, 4.0 };
    const char *lab[2] = { "x", "y" }, *heads[1] = { "run" };
    ih_table_spec t = { m, 1, 2, v, lab, 1, heads, 1, 2, NULL, NULL };
    ih_table_cell(&t, 0, 0, (ih_table_fmt){ 0, 3 }, buf, sizeof buf);
    CHECK_MSG(!strcmp(buf, "1.000"), "baseline 2 of 2 rows: '%s'", buf);
    char *s = table_text(&t);
    CHECK_MSG(s && !strstr(s, "%"), "baseline 2 of 2 rows: %s", s ? s : "(null)");
    free(s);
    ih_table_write(stdout, NULL);
    t.nrows = -3;
    s = table_text(&t);
    CHECK_MSG(s && !*s, "nrows -3: '%s'", s ? s : "(null)");
    free(s);
    t.nrows = 2, t.cols = NULL;
    s = table_text(&t);
    CHECK_MSG(s && !*s, "cols NULL: '%s'", s ? s : "(null)");
    free(s);
    t.cols = m, t.nrows = 0, t.v = NULL, t.labels = NULL, t.baseline = -1; /* an empty table: its header */
    s = table_text(&t);
    CHECK_MSG(s && strstr(s, "| run |"), "no rows: '%s'", s ? s : "(null)");
    free(s);
}
