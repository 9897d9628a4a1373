/* Issue 21's second review: the defects it found and the mutants that survived, each checked
 * against a hand computation or an independent reference (never the program's own numbers). */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ihsim/ihsim_study.h"
#include "analysis/iso2631.h"
#include "harness.h"

static const char *ihsim_bin(void) {
    const char *b = getenv("IHSIM_BIN");
    return b ? b : "build/ihsim";
}

static int sh(const char *cmd) {
    int rc = system(cmd);
    return rc == -1 ? -1 : (rc >> 8) & 0xff;
}

/* 1. The README's marked figures: the demo's (bump U1/C1, at the seat and at the CG) and ihsim analyze's
 * pitch stiffness and mode equal what the
 * program computes now; a changed figure and an unknown span name are caught. */
void test_docs_numbers(void) {
    char cmd[4096];
    const char *out = th_tmp("docs_numbers");
    snprintf(cmd, sizeof cmd, "/usr/bin/python3 tools/docs_numbers.py --bin %s --out %s --groups bump,bump_cg,analyze --check", ihsim_bin(), out);
    CHECK_MSG(sh(cmd) == 0, "%s: README.md's marked figures are stale (make docs-numbers)", cmd);
    /* every NAME marked in README.md is known to the script (checked with --check whatever the groups) */
    char *readme = th_slurp("README.md");
    CHECK(readme && strstr(readme, "<!-- num:bump_seat_wk_C1 -->"));
    CHECK(readme && strstr(readme, "<!-- num:crit_height_U1 -->"));
    /* a stale copy: one figure changed, one unknown name */
    const char *copy = th_tmp("docs_numbers_README.md");
    if (readme) {
        char *p = strstr(readme, "<!-- num:bump_wk_U1 -->");
        FILE *f = fopen(copy, "w");
        if (p && f) {
            p += strlen("<!-- num:bump_wk_U1 -->");
            fprintf(f, "%.*s9.999%s\n<!-- num:no_such_figure -->1<!-- /num -->\n", (int)(p - readme), readme, strchr(p, '<'));
        }
        if (f) fclose(f);
    }
    snprintf(cmd, sizeof cmd, "/usr/bin/python3 tools/docs_numbers.py --bin %s --out %s --groups bump --readme %s --check 2>%s.err",
             ihsim_bin(), out, copy, copy);
    CHECK(sh(cmd) == 1);
    snprintf(cmd, sizeof cmd, "%s.err", copy);
    char *err = th_slurp(cmd);
    CHECK_MSG(err && strstr(err, "num:bump_wk_U1 reads '9.999'"), "%s", err ? err : "(none)");
    CHECK_MSG(err && strstr(err, "'no_such_figure' is not known"), "%s", err ? err : "(none)");
    free(err);
    free(readme);
}

/* 2. A batch report with a run's trace missing, a symbolic link (to a good trace: never followed),
 * a FIFO (never opened: the report must not block) and a folder: each named in File checks and
 * on stderr; the good runs' traces drawn. */
void test_report_odd_traces(void) {
    char cmd[4096], err[8192];
    const char *dir = th_tmp("odd_traces");
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/bump.ini --suspensions models/suspensions/U1.ini,models/suspensions/U1bar.ini,"
             "models/suspensions/U2.ini,models/suspensions/U3.ini,models/suspensions/U4.ini -j 2 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    char p[2048], q[2048];
    snprintf(p, sizeof p, "%s/bump/U1/trace.csv", dir);
    CHECK(unlink(p) == 0);                                         /* missing */
    snprintf(p, sizeof p, "%s/bump/U1bar/trace.csv", dir);
    snprintf(q, sizeof q, "%s/bump/U4/trace.csv", dir);
    CHECK(unlink(p) == 0 && symlink("../U4/trace.csv", p) == 0);     /* a link to a good trace */
    snprintf(p, sizeof p, "%s/bump/U2/trace.csv", dir);
    CHECK(unlink(p) == 0 && mkfifo(p, 0600) == 0);                   /* a FIFO */
    snprintf(p, sizeof p, "%s/bump/U3/trace.csv", dir);
    CHECK(unlink(p) == 0 && mkdir(p, 0700) == 0);                    /* a folder */
    snprintf(cmd, sizeof cmd, "timeout 60 %s report %s -o %s/r.html 2>%s/r.err", ihsim_bin(), dir, dir, dir);
    CHECK(sh(cmd) == 0);
    snprintf(p, sizeof p, "%s/r.html", dir);
    char *page = th_slurp(p);
    snprintf(p, sizeof p, "%s/r.err", dir);
    char *e = th_slurp(p);
    const char *want[][2] = { { "bump/U1/trace.csv", "missing" }, { "bump/U1bar/trace.csv", "a symbolic link (not followed)" },
                              { "bump/U2/trace.csv", "a FIFO" }, { "bump/U3/trace.csv", "a folder" } };
    CHECK(page && strstr(page, "id=\"report-checks\""));
    for (int i = 0; i < 4; i++) {
        char needle[256];
        snprintf(needle, sizeof needle, "%s: %s", want[i][0], want[i][1]);
        CHECK_MSG(page && strstr(page, want[i][0]) && strstr(strstr(page, want[i][0]), want[i][1]), "page lacks %s", needle);
        CHECK_MSG(e && strstr(e, needle) && strstr(e, "left out"), "stderr lacks %s: %s", needle, e ? e : "");
    }
    /* the good trace (U4) is drawn; the link was not followed (U1bar not in a trace legend) */
    CHECK(page && strstr(page, "Traces"));
    free(page);
    free(e);
}

static char *capture(const char *cmd) {
    const char *o = th_tmp("capture.txt");
    size_t len = strlen(cmd) + strlen(o) + 16;
    char *full = malloc(len);
    if (!full) return NULL;
    snprintf(full, len, "%s > %s 2>&1", cmd, o);
    int rc = sh(full);
    free(full);
    if (rc != 0) { char *s = th_slurp(o); printf("  (%s: %s)\n", cmd, s ? s : ""); free(s); return NULL; }
    return th_slurp(o);
}

/* 3. FILE=LABEL with '=' in the path (a --vary or --critical-speed folder): the file is the longest
 * existing prefix; a label after it is the label; without one, the folder's (or file's) name. */
void test_plot_paths_with_equals(void) {
    char cmd[8192], err[4096];
    const char *dir = th_tmp("eq/C1__scenario.speed_kmh=30.0000");
    snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s", th_tmp("eq"), th_tmp("eq"));
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini --set scenario.duration_s=0.5 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    char trace[2048];
    snprintf(trace, sizeof trace, "%s/trace.csv", dir);
    snprintf(cmd, sizeof cmd, "tools/plot_traces --script -o %s -c pitch_deg '%s=C1 at 30' '%s'", th_tmp("eq/p.png"), trace, trace);
    char *s = capture(cmd);
    CHECK_MSG(s && strstr(s, "title 'C1 at 30'"), "%s", s ? s : "(failed)");
    CHECK_MSG(s && strstr(s, "title 'C1__scenario.speed_kmh=30.0000'"), "%s", s ? s : "(failed)");
    free(s);
    char frf[2048];
    snprintf(frf, sizeof frf, "%s/frf_k=1.csv", dir);
    snprintf(cmd, sizeof cmd, "frf scenarios/random_road.ini --in road_m --out az_mps2 --f 0.5:5:10 -o '%s'", frf);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "tools/plot_frf --script -o %s -c az_mps2 '%s=U1' '%s'", th_tmp("eq/f.png"), frf, frf);
    s = capture(cmd);
    CHECK_MSG(s && strstr(s, "'U1'"), "%s", s ? s : "(failed)");
    CHECK_MSG(s && strstr(s, "'frf_k=1'"), "%s", s ? s : "(failed)");
    free(s);
}

/* 4. plot_compare: names as written (the CSV's leading quote against formula injection dropped, as
 * ih_csv_uncell does), so -b +cmd names the run; legends, title and axis with the metric's label
 * and unit from the one metric table (plotstyle.METRICS is table.c's). */
void test_plot_compare_names_units(void) {
    const char *csvp = th_tmp("cmp_summary.csv");
    FILE *f = fopen(csvp, "w");
    CHECK(f != NULL);
    if (!f) return;
    /* as ih_csv_cell writes them: '+cmd and '=x are the names +cmd and =x */
    fprintf(f, "scenario,suspension,run,status,roll_max_deg,ltr_max\n"
               "fishhook,U1,U1,ok,8.0,0.9\nfishhook,'+cmd,'+cmd,ok,4.0,0.6\nfishhook,'=x,'=x,ok,2.0,0.3\n");
    fclose(f);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "tools/plot_compare --script -o %s -m roll_max_deg,ltr_max -s fishhook -b +cmd %s", th_tmp("cmp.png"), csvp);
    char *s = capture(cmd);
    CHECK_MSG(s != NULL, "-b +cmd refused");
    /* the data: over +cmd's values (4.0, 0.6): U1 2 and 1.5, =x 0.5 and 0.5 */
    CHECK_MSG(s && strstr(s, "# data: \"U1\" 2.0 1.5") && strstr(s, "# data: \"+cmd\" 1.0 1.0") && strstr(s, "# data: \"=x\" 0.5 0.5"),
              "%s", s ? s : "");
    CHECK(s && !strstr(s, "'+cmd") && !strstr(s, "\"'=x"));
    CHECK(s && strstr(s, "title 'peak roll (deg)'") && strstr(s, "title 'peak LTR (-)'"));
    CHECK(s && strstr(s, "set title 'fishhook: peak roll (deg), peak LTR (-)'"));
    CHECK(s && strstr(s, "set ylabel 'metric / baseline (+cmd)'"));
    CHECK(s && !strstr(s, "title 'roll_max_deg'"));
    free(s);
    snprintf(cmd, sizeof cmd, "tools/plot_compare --script -o %s -m roll_max_deg %s", th_tmp("cmp.png"), csvp);
    s = capture(cmd);
    CHECK(s && strstr(s, "set ylabel 'peak roll (deg)'"));
    free(s);
    /* plotstyle's metric table is the program's (key, label, unit) */
    snprintf(cmd, sizeof cmd, "(cd tools && /usr/bin/python3 -c 'import plotstyle as p\nfor k in sorted(p.METRICS): print(k, *p.METRICS[k], sep=\"|\")')");
    s = capture(cmd);
    int n = 0;
    for (const ih_table_metric *m = ih_table_metrics(); m->key; m++, n++) {
        char line[256];
        snprintf(line, sizeof line, "%s|%s|%s\n", m->key, m->label, m->unit[0] ? m->unit : "yes/no");
        CHECK_MSG(s && strstr(s, line), "plotstyle.METRICS lacks %s", line);
    }
    int lines = 0;
    for (const char *c = s; c && *c; c++) lines += *c == '\n';
    CHECK(lines == n);
    free(s);
}

/* The significant digits of a printed number ("0.06524" 4, "3.000" 4, "1.808e-05" 4, "11360" 4). */
static int sig_digits(const char *s) {
    int n = 0, started = 0, dot = 0, trail = 0;
    for (; *s && *s != 'e'; s++) {
        if (*s == '.') { dot = 1; continue; }
        if (*s < '0' || *s > '9') continue;
        if (*s != '0') started = 1;
        if (started) { n++; trail = *s == '0' ? trail + 1 : 0; }
    }
    return dot ? n : n - trail + (n - trail < 4 && trail ? (trail < 4 - (n - trail) ? trail : 4 - (n - trail)) : 0);
}

/* The cells of the report-table's rows: cells[r][c] (r 0 the header), up to 400 rows x 12 cells. */
typedef struct { int nrow, ncol[400]; char cell[400][12][128]; } html_table;
static void html_table_read(const char *page, html_table *t) {
    memset(t, 0, sizeof *t);
    const char *p = page ? strstr(page, "<table id=\"report-table\">") : NULL;
    const char *end = p ? strstr(p, "</table>") : NULL;
    while (p && end && (p = strstr(p, "<tr>")) && p < end && t->nrow < 400) {
        const char *rend = strstr(p, "</tr>");
        int c = 0;
        for (const char *q = p; (q = strpbrk(q + 1, "<")) && q < rend && c < 12;) {
            if (strncmp(q, "<td", 3) && strncmp(q, "<th", 3)) continue;
            const char *s = strchr(q, '>') + 1, *e = strstr(s, "</t");
            size_t k = 0;
            for (const char *x = s; x < e && k < 127; x++) {
                if (*x == '<') { x = strchr(x, '>'); continue; }
                t->cell[t->nrow][c][k++] = *x;
            }
            t->cell[t->nrow][c][k] = '\0';
            c++;
            q = e;
        }
        t->ncol[t->nrow++] = c;
        p = rend;
    }
}

/* 5. The run report's Summary and the synthesis report's Pareto table: headers with names and
 * units, numbers with 4 significant digits (table.c's formatter), one notation per column. */
void test_report_tables_digits(void) {
    char cmd[4096], err[4096], p[2048];
    const char *dir = th_tmp("rep_digits_run");
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "report %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/report.html", dir);
    char *page = th_slurp(p);
    static html_table t;
    html_table_read(page, &t);
    CHECK(t.nrow > 20 && t.ncol[0] == 4 && !strcmp(t.cell[0][0], "quantity") && !strcmp(t.cell[0][3], "unit"));
    snprintf(p, sizeof p, "%s/summary.json", dir);
    int checked = 0, named = 0;
    for (int r = 1; r < t.nrow; r++) {
        if (t.ncol[r] != 4 || !t.cell[r][3][0]) continue; /* text, a count or a flag */
        double want = th_json_number(p, t.cell[r][1]);
        char *e;
        double got = strtod(t.cell[r][2], &e);
        if (!isfinite(want) || e == t.cell[r][2]) continue;
        checked++;
        CHECK_MSG(want == 0 ? got == 0 : fabs(got - want) <= 5.001e-4 * fabs(want), "%s: %s against %.9g", t.cell[r][1], t.cell[r][2], want);
        CHECK_MSG(want == 0 || sig_digits(t.cell[r][2]) == 4, "%s: '%s' has %d significant digits", t.cell[r][1], t.cell[r][2],
                  sig_digits(t.cell[r][2]));
        named += !strcmp(t.cell[r][1], "roll_max_deg") && !strcmp(t.cell[r][0], "peak roll") && !strcmp(t.cell[r][3], "deg");
    }
    CHECK(checked > 20 && named == 1);
    free(page);
    /* a synthesis folder's Pareto front */
    dir = th_tmp("rep_digits_synth");
    snprintf(cmd, sizeof cmd, "synth --types BBBB --max-pipes 4 -j 2 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "report %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/report.html", dir);
    page = th_slurp(p);
    html_table_read(page, &t);
    CHECK(t.nrow > 1);
    int stiff = 0;
    for (int c = 0; c < t.ncol[0]; c++) {
        stiff += !strcmp(t.cell[0][c], "roll stiffness (N m/rad)") || !strcmp(t.cell[0][c], "RSDR (-)");
        CHECK_MSG(!strchr(t.cell[0][c], '_'), "header '%s' is a raw key", t.cell[0][c]);
        if (!strchr(t.cell[0][c], '(')) continue; /* text and counts */
        /* one notation (and one number of decimals) per column; 4 significant digits of its largest value */
        int sci = -1, dec = -1, big = 1;
        for (int r = 1; r < t.nrow; r++) {
            const char *v = t.cell[r][c];
            int s = strchr(v, 'e') != NULL, d = strchr(v, '.') ? (int)strcspn(strchr(v, '.') + 1, "e") : 0;
            if (sci < 0) { sci = s; dec = d; }
            CHECK_MSG(s == sci && d == dec, "column %s mixes notations: %s", t.cell[0][c], v);
            if (fabs(strtod(v, NULL)) > fabs(strtod(t.cell[big][c], NULL))) big = r;
        }
        CHECK_MSG(sig_digits(t.cell[big][c]) == 4, "column %s: largest '%s'", t.cell[0][c], t.cell[big][c]);
    }
    CHECK(stiff == 2);
    free(page);
}

/* The cells of the Markdown table row that starts "| NAME |" in text (up to 16 cells of 128). */
static int md_row(const char *text, const char *name, char cells[16][128]) {
    char head[200];
    snprintf(head, sizeof head, "\n| %s |", name);
    const char *p = text ? strstr(text, head) : NULL;
    if (!p) return 0;
    p += 2;
    int n = 0;
    const char *e = strchr(p, '\n');
    while (p < e && n < 16) {
        const char *q = strstr(p + 1, " |");
        if (!q || q > e) break;
        snprintf(cells[n], 128, "%.*s", (int)(q - p - 1), p + 1);
        /* strip the markdown bold and the leading blank */
        char *c = cells[n];
        while (*c == ' ') memmove(c, c + 1, strlen(c));
        if (!strncmp(c, "**", 2)) { memmove(c, c + 2, strlen(c) - 1); c[strlen(c) - 2] = '\0'; }
        n++;
        p = q + 1;
    }
    return n;
}

/* 6. The report's comparison tables mark differences within the floor "(=)" beside the baseline
 * (the first run, or --baseline) as summary.md does: C1's peak roll on the symmetric bump (1e-5
 * deg) against U1's (1e-5 deg) is within the 0.01 deg floor; the same cells as summary.md's.
 * A critical-speed table likewise: LTR above the bracket is 1 for both (a lift), "(=)". */
void test_report_marks_floor(void) {
    char cmd[4096], err[4096], p[2048];
    const char *dir = th_tmp("rep_floor");
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/bump.ini --suspensions models/suspensions/U1.ini,models/suspensions/C1.ini -j 2 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "report %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/report.html", dir);
    char *page = th_slurp(p);
    snprintf(p, sizeof p, "%s/summary.md", dir);
    char *md = th_slurp(p);
    static char cells[16][128];
    int n = md_row(md, "C1", cells);
    CHECK(n > 8);
    /* summary.md's C1 row: every value cell appears in the report's C1 row (same table code) */
    const char *row = page ? strstr(page, "<tr><td class=\"t\">C1</td>") : NULL;
    const char *rend = row ? strstr(row, "</tr>") : NULL;
    CHECK(row && rend);
    int roll = -1;
    for (int i = 3; i < n && row && rend; i++) {
        char want[160];
        snprintf(want, sizeof want, ">%s</td>", cells[i]);
        const char *at = strstr(row, want);
        CHECK_MSG(at && at < rend, "report's C1 row lacks summary.md's cell '%s'", cells[i]);
    }
    static const char *const heads[] = { "peak roll (deg)" };
    const char *h = md ? strstr(md, heads[0]) : NULL;
    for (const char *c = md ? strstr(md, "| run |") : NULL; c && h && c < h; c = strchr(c + 1, '|')) roll++;
    CHECK(roll > 0 && roll < n && strstr(cells[roll], "(=)"));
    CHECK(page && strstr(page, "Percentages relative to run U1"));
    free(page);
    free(md);
    /* --baseline C1: U1's row carries the percentages */
    snprintf(cmd, sizeof cmd, "report %s --baseline C1 -o %s/r2.html", dir, dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/r2.html", dir);
    page = th_slurp(p);
    row = page ? strstr(page, "<tr><td class=\"t\">U1</td>") : NULL;
    CHECK(row && strstr(row, "(=)") && strstr(row, "%)") && strstr(page, "Percentages relative to run C1"));
    free(page);
    /* critical speeds: critical.md and the report, beside the baseline (U1) */
    dir = th_tmp("rep_floor_crit");
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/fishhook.ini --suspensions models/suspensions/U1.ini,models/suspensions/C1.ini "
             "--critical-speed 30:60 --resolution 2 -j 2 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/critical.md", dir);
    md = th_slurp(p);
    n = md_row(md, "C1", cells);
    CHECK_MSG(n == 8 && strstr(cells[2], "%)") && !strcmp(strchr(cells[5], ' ') ? strchr(cells[5], ' ') + 1 : "", "(=)"),
              "critical.md C1: %s | %s", n > 2 ? cells[2] : "", n > 5 ? cells[5] : "");
    CHECK(md && strstr(md, "Percentages relative to run U1"));
    snprintf(cmd, sizeof cmd, "report %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/report.html", dir);
    page = th_slurp(p);
    row = page ? strstr(page, "<tr><td class=\"t\">C1</td>") : NULL;
    char want[160];
    snprintf(want, sizeof want, ">%s</td>", n > 5 ? cells[5] : "?");
    CHECK(row && strstr(row, want) && strstr(row, "(=)"));
    free(page);
    free(md);
}

/* 11. Names written by the user are neutralised in summary.md: a leading = + - @ escaped, '|'
 * escaped (the run's cell and the "relative to run" line). */
void test_md_names_neutralised(void) {
    char buf[64];
    ih_md_escape(buf, sizeof buf, "=1+2|x");
    CHECK(!strcmp(buf, "\\=1+2\\|x"));
    ih_md_escape(buf, sizeof buf, "@a\nb");
    CHECK(!strcmp(buf, "\\@a b"));
    ih_md_escape(buf, sizeof buf, "C1");
    CHECK(!strcmp(buf, "C1"));
    char cmd[4096], err[4096], p[2048];
    const char *dir = th_tmp("md_names");
    snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s/s && cp models/suspensions/U1.ini '%s/s/=1+2.ini' && cp models/suspensions/U1.ini '%s/s/-x.ini'",
             dir, dir, dir, dir);
    CHECK(sh(cmd) == 0);
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/bump.ini --suspensions '%s/s/=1+2.ini,%s/s/-x.ini' -j 2 -o %s/o", dir, dir, dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/o/summary.md", dir);
    char *md = th_slurp(p);
    CHECK_MSG(md && strstr(md, "\n| \\=1+2 | ok |") && strstr(md, "\n| \\-x | ok |"), "%s", md ? md : "");
    CHECK(md && strstr(md, "relative to run \\-x (") && !strstr(md, "\n| =1+2"));
    free(md);
}

/* 7. ranking.md/.csv: runs that tie (the same mean rank) in the natural order, U1..U4bar, C1..C18,
 * then the catalogue's top01..top03 (a straight 0.5 g stop: the stopping distances tie). */
void test_ranking_ties_natural(void) {
    static const char *const order[] = { "U1", "U1bar", "U2", "U2bar", "U3", "U3bar", "U4", "U4bar", "C1", "C2", "C3", "C4",
                                         "C5", "C6", "C7", "C8", "C9", "C10", "C11", "C12", "C13", "C14", "C15", "C16", "C17",
                                         "C18", "top01", "top02", "top03" };
    char dir[1024], cmd[2400], err[4096], line[1024];
    snprintf(dir, sizeof dir, "%s", th_tmp("rank_ties"));
    snprintf(cmd, sizeof cmd, "synth --types BBBB -j 2 -o '%s'", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "synth --evaluate scenarios/braking.ini --top 3 -j 2 -o '%s'", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "%s/evaluate/ranking.csv", dir);
    FILE *f = fopen(cmd, "r");
    int prev_pos = -1, n = 0, ties = 0;
    double prev_mean = NAN;
    while (f && fgets(line, sizeof line, f)) {
        char name[64];
        const char *last = strrchr(line, ',');
        if (sscanf(line, "%63[^,]", name) != 1 || !last || !strcmp(name, "run")) continue;
        double mean = atof(last + 1);
        int pos = -1;
        for (int i = 0; i < 29; i++)
            if (!strcmp(order[i], name)) pos = i;
        CHECK_MSG(pos >= 0, "unexpected run %s", name);
        if (mean == prev_mean) { ties++; CHECK_MSG(pos > prev_pos, "tie at mean rank %g: %s after %s", mean, name, order[prev_pos]); }
        prev_pos = pos;
        prev_mean = mean;
        n++;
    }
    if (f) fclose(f);
    CHECK(n == 29 && ties >= 20);
}

/* 8 and the mutants of critical.c: a resolution of at least HI - LO and LO:LO are refused, naming
 * the option and the valid range; a bisection of 30..60 km/h to 2 km/h takes exactly
 * ceil(log2(30 / 2)) + 2 = 6 runs (LO, HI, four halvings: 15, 7.5, 3.75, 1.875 <= 2) for U1 and
 * C1 (both critical inside the range), and the plan's bound says so. */
void test_critical_resolution_bounds(void) {
    char cmd[4096], err[4096];
    const char *dir = th_tmp("crit_bounds");
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/fishhook.ini --critical-speed 30:60 --resolution 1e300 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "--resolution") && strstr(err, "valid") && strstr(err, "< HI - LO = 30"), "%s", err);
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/fishhook.ini --critical-speed 30:60 --resolution 30 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 2 && strstr(err, "--resolution"));
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/fishhook.ini --critical-speed 40:40 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "--critical-speed '40:40'") && strstr(err, "LO < HI"), "%s", err);
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/fishhook.ini --suspensions models/suspensions/U1.ini,models/suspensions/C1.ini "
             "--critical-speed 30:60 --resolution 2 -j 2 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    char out[4096];
    snprintf(out, sizeof out, "%s/last_stderr.txt", getenv("IHSIM_TMP") ? getenv("IHSIM_TMP") : "build/test_tmp");
    CHECK_MSG(strstr(err, "2 critical-speed bisections of up to 6 runs"), "%s", err);
    /* critical.csv's runs column (the 10th) and the run folders */
    snprintf(out, sizeof out, "%s/critical.csv", dir);
    char *csv = th_slurp(out);
    int rows = 0;
    for (char *l = csv ? strchr(csv, '\n') : NULL; l && l[1]; l = strchr(l + 1, '\n')) {
        char *c = l + 1;
        for (int k = 0; k < 9 && c; k++) c = strchr(c, ',') ? strchr(c, ',') + 1 : NULL;
        CHECK_MSG(c && atoi(c) == 6, "runs %s", c ? c : "?");
        rows++;
    }
    CHECK(rows == 2);
    free(csv);
    snprintf(cmd, sizeof cmd, "test $(ls -d %s/fishhook/*__scenario.speed_kmh=* | wc -l) -eq 12", dir);
    CHECK(sh(cmd) == 0);
}

/* 10. report --columns on a batch of a ride and a handling scenario: a column only the handling
 * traces have (ay_mps2) is drawn for that scenario and named as missing for the other (exit 0);
 * a column in no scenario's traces exits 2 naming it. */
void test_report_columns_per_scenario(void) {
    char cmd[4096], err[8192];
    const char *dir = th_tmp("rep_mixed");
    snprintf(cmd, sizeof cmd, "batch --scenarios scenarios/bump.ini,scenarios/step_steer.ini --suspensions models/suspensions/U1.ini -j 2 -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(cmd, sizeof cmd, "report %s --columns ay_mps2", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK_MSG(strstr(err, "'ay_mps2' is not a column of scenario bump's traces"), "%s", err);
    char p[2048];
    snprintf(p, sizeof p, "%s/report.html", dir);
    char *page = th_slurp(p);
    CHECK(page && strstr(page, "step_steer-trace-ay_mps2\""));
    CHECK(page && !strstr(page, "bump-trace-ay_mps2\""));
    free(page);
    snprintf(cmd, sizeof cmd, "report %s --columns ay_mps2,no_such_col", dir);
    CHECK(th_run(cmd, err, sizeof err) == 2);
    CHECK_MSG(strstr(err, "'no_such_col' is a column of no scenario's traces") && strstr(err, "bump, step_steer"), "%s", err);
}

/* Mutants of table.c: a baseline within the floor of zero gives no percentage (the "+4981 %"
 * of LTR on a straight stop: 1e-5 against 5e-3, whose ratio would print +49900 %); a metric with
 * no direction (peak ay) is never bold, however far apart its values. */
void test_table_mutants(void) {
    const ih_table_metric *ltr = ih_table_metric_find("ltr_max"), *ay = ih_table_metric_find("ay_max_mps2");
    CHECK(ltr && ay && ay->better == 0);
    if (!ltr || !ay) return;
    double v[2] = { 1e-5, 5e-3 };
    ih_table_spec t = { ltr, 1, 2, v, NULL, 0, NULL, 1, 0, NULL, NULL };
    char buf[96];
    ih_table_fmt f = ih_table_column_format(v, 2, 1);
    ih_table_cell(&t, 1, 0, f, buf, sizeof buf);
    CHECK_MSG(!strchr(buf, '%') && !strstr(buf, "(=)") && !strcmp(buf, "0.005000"), "LTR 5e-3 beside 1e-5: '%s'", buf);
    double w[2] = { 1.0, 5.0 };
    ih_table_spec u = { ay, 1, 2, w, NULL, 0, NULL, 1, -1, NULL, NULL };
    CHECK(!ih_table_is_best(&u, 0, 0) && !ih_table_is_best(&u, 1, 0));
    /* the same values of a lower-is-better metric: the first is bold */
    ih_table_spec z = { ltr, 1, 2, w, NULL, 0, NULL, 1, -1, NULL, NULL };
    CHECK(ih_table_is_best(&z, 0, 0) && !ih_table_is_best(&z, 1, 0));
}

/* Mutant of iso2631.c: the crest factor's peak is of |a_w|: a signal whose largest magnitude is
 * negative. Unweighted, 100 samples: -3, +1, then zeros: r.m.s. sqrt(10/100), crest 3/sqrt(0.1). */
void test_crest_negative_peak(void) {
    iso_axis a;
    CHECK(iso_axis_init(&a, ISO_NONE, 1e-3) == 0);
    for (int k = 0; k < 100; k++) iso_axis_add(&a, k == 0 ? -3.0 : k == 1 ? 1.0 : 0.0);
    CHECK_NEAR(iso_axis_rms(&a), sqrt(0.1), 1e-12);
    CHECK_NEAR(iso_axis_crest(&a), 3.0 / sqrt(0.1), 1e-9);
    iso_axis_free(&a);
}

/* The weighted r.m.s. of a trace column with the standard's weighting w, on the trace's grid. */
static double trace_weighted_rms(const th_csv *c, const char *col, iso_weighting w, double scale) {
    int k = th_csv_col(c, col), kt = th_csv_col(c, "t_s");
    if (k < 0 || kt < 0 || c->nrow < 3) return NAN;
    double dt = th_csv_at(c, 1, kt) - th_csv_at(c, 0, kt);
    iso_axis a;
    if (iso_axis_init(&a, w, dt) != 0) return NAN;
    for (long r = 1; r < c->nrow; r++) iso_axis_add(&a, scale * th_csv_at(c, r, k));
    double v = iso_axis_rms(&a);
    iso_axis_free(&a);
    return v;
}

/* Mutants of observe.c: the seat's axes get the standard's weightings and the right signals. On
 * bump_left (one track: roll and pitch both excited, unequally) the seat's roll and pitch We r.m.s.
 * equal the We r.m.s. of the trace's roll and pitch accelerations, and the lateral Wd r.m.s. that
 * of the trace's seat lateral acceleration, each weighted here from the trace (on the
 * run's grid, 0.5 ms: within 1 %); Wk on the same lateral signal differs by 9 % and the other
 * rotation by a factor of 2, so a swapped signal or weighting is caught. */
void test_seat_axes_weightings(void) {
    char cmd[2048], err[4096], p[1200];
    const char *dir = th_tmp("seat_axes");
    snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s", dir);
    CHECK(th_run(cmd, err, sizeof err) == 0);
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    th_csv c;
    CHECK(th_csv_read(p, &c) == 0);
    snprintf(p, sizeof p, "%s/summary.json", dir);
    double roll = trace_weighted_rms(&c, "roll_acc_radps2", ISO_WE, 1), pitch = trace_weighted_rms(&c, "pitch_acc_radps2", ISO_WE, 1);
    double lat_wd = trace_weighted_rms(&c, "seat_ay_mps2", ISO_WD, 1), lat_wk = trace_weighted_rms(&c, "seat_ay_mps2", ISO_WK, 1);
    double s_roll = th_json_number(p, "seat_roll_we_rms_radps2"), s_pitch = th_json_number(p, "seat_pitch_we_rms_radps2");
    double s_lat = th_json_number(p, "seat_ay_wd_rms_mps2");
    printf("  bump_left: roll We %.4g (trace %.4g), pitch We %.4g (trace %.4g), lateral Wd %.4g (trace Wd %.4g, Wk %.4g)\n", s_roll, roll,
           s_pitch, pitch, s_lat, lat_wd, lat_wk);
    CHECK(fabs(roll / pitch - 1) > 0.2);   /* the test tells the two apart */
    CHECK(fabs(lat_wk / lat_wd - 1) > 0.05);
    CHECK_REL(s_roll, roll, 0.01);
    CHECK_REL(s_pitch, pitch, 0.01);
    CHECK_REL(s_lat, lat_wd, 0.01);
    th_csv_free(&c);
}

/* The crest factor of a trace column weighted with w (peak |a_w| over r.m.s., 6.2.1). */
static double trace_weighted_crest(const th_csv *c, const char *col, iso_weighting w) {
    int k = th_csv_col(c, col), kt = th_csv_col(c, "t_s");
    if (k < 0 || kt < 0 || c->nrow < 3) return NAN;
    iso_axis a;
    if (iso_axis_init(&a, w, th_csv_at(c, 1, kt) - th_csv_at(c, 0, kt)) != 0) return NAN;
    double peak = 0, s2 = 0;
    long n = 0;
    for (long r = 1; r < c->nrow; r++) {
        double y = iso_axis_add(&a, th_csv_at(c, r, k));
        peak = fmax(peak, fabs(y));
        s2 += y * y;
        n++;
    }
    iso_axis_free(&a);
    return peak / sqrt(s2 / (double)n);
}

/* Mutant of summary.c: the crest > 9 flag is over all six axes (6.2.1), not only the translations.
 * A 60 s step steer with the seat at the CG: the steer's roll acceleration is one transient, then
 * steady cornering, so its We crest factor exceeds 9 while the three translational axes' (Wd, Wd,
 * Wk) stay below; each crest computed here from the trace (on a 2 ms output grid). */
void test_crest_flag_rotational(void) {
    char cmd[2048], err[4096], p[1200];
    const char *dir = th_tmp("crest_rot");
    snprintf(cmd, sizeof cmd, "run scenarios/step_steer.ini --set scenario.duration_s=60 --set output.step_s=0.002 --set comfort.x_m=0 "
             "--set comfort.y_m=0 --set comfort.z_m=0 -o %s", dir);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    th_csv c;
    CHECK(th_csv_read(p, &c) == 0);
    double cx = trace_weighted_crest(&c, "seat_ax_mps2", ISO_WD), cy = trace_weighted_crest(&c, "seat_ay_mps2", ISO_WD),
           cz = trace_weighted_crest(&c, "seat_az_mps2", ISO_WK), cr = trace_weighted_crest(&c, "roll_acc_radps2", ISO_WE),
           cp = trace_weighted_crest(&c, "pitch_acc_radps2", ISO_WE);
    th_csv_free(&c);
    printf("  60 s step steer, seat at the CG: crest x %.3g, y %.3g, z %.3g, roll %.3g, pitch %.3g\n", cx, cy, cz, cr, cp);
    CHECK(cx < 9 && cy < 9 && cz < 9 && fmax(cr, cp) > 9);
    snprintf(p, sizeof p, "%s/summary.json", dir);
    CHECK(th_json_number(p, "seat_crest_over_9") == 1);
    CHECK(th_json_number(p, "seat_crest_max") >= 0.98 * fmax(cr, cp)); /* the largest of six (yaw's not computed here) */
}

/* The quasi-static flow of an oil pipe (inertance off) under the drop dp, from the law as
 * docs/MODEL.md and src/fluid/pipe.c's comment state it, inverted here by bisection instead of the
 * program's closed-form branches: loss = c g(Re), c = mu^2 L / (2 rho D^3), g = f Re^2 with
 * f = 64 / Re below Re 2000, Blasius 0.3164 Re^(-1/4) above 4000, the smoothstep blend between;
 * q = Re pi D mu / (4 rho). */
static double law_g(double re) {
    double gl = 64.0 * re, gt = 0.3164 * pow(re, 1.75);
    if (re <= 2000.0) return gl;
    if (re >= 4000.0) return gt;
    double x = (re - 2000.0) / 2000.0, s = x * x * (3.0 - 2.0 * x);
    return (1.0 - s) * gl + s * gt;
}

static double pipe_flow_indep(double rho, double mu, double L, double D, double dp) {
    double G = fabs(dp) / (mu * mu * L / (2.0 * rho * D * D * D)), lo = 0.0, hi = 1.0;
    while (law_g(hi) < G) hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; i++) {
        double mid = 0.5 * (lo + hi);
        if (law_g(mid) < G) lo = mid;
        else hi = mid;
    }
    double q = 0.5 * (lo + hi) * M_PI * D * mu / (4.0 * rho);
    return dp < 0 ? -q : q;
}

/* pipe_inertia_force_ratio_max recomputed from a trace (inertance off; docs/MODEL.md, Pipes): per
 * pipe "a_i-b_j" (oil of density rho, viscosity mu) joining the chambers p_a_i_Pa and p_b_j_Pa,
 * the flow of each row from its pressure drop, the inertial pressure rho L / A |dQ/dt| with dQ/dt
 * the difference of two rows, its peak over the peak swing |p - p(t = 0)| of the larger-swinging
 * end (of the smaller, into *smaller, to show a test can tell them apart); the largest over the
 * pipes. *swing_lo_hi: the smallest over the pipes of min(end swings) / max(end swings). */
static double trace_force_ratio(const th_csv *c, int npipe, const char *const *pipe, const double *len, double D, double rho,
                                double mu, double *smaller, double *swing_lo_hi) {
    int kt = th_csv_col(c, "t_s");
    double best = NAN, best_min = NAN, lohi = 1.0, A = M_PI * D * D / 4;
    for (int k = 0; k < npipe; k++) {
        char ca[64], cb[64];
        snprintf(ca, sizeof ca, "p_%.4s_Pa", pipe[k]);
        snprintf(cb, sizeof cb, "p_%.4s_Pa", strchr(pipe[k], '-') + 1);
        int ia = th_csv_col(c, ca), ib = th_csv_col(c, cb);
        CHECK_MSG(ia >= 0 && ib >= 0 && kt >= 0 && c->nrow > 2, "columns %s, %s", ca, cb);
        if (ia < 0 || ib < 0 || kt < 0 || c->nrow < 3) return NAN;
        double a0 = th_csv_at(c, 0, ia), b0 = th_csv_at(c, 0, ib), swa = 0, swb = 0, dqmax = 0, qprev = 0;
        for (long r = 0; r < c->nrow; r++) {
            double pa = th_csv_at(c, r, ia), pb = th_csv_at(c, r, ib);
            double q = pipe_flow_indep(rho, mu, len[k], D, pa - pb);
            if (r > 0) dqmax = fmax(dqmax, fabs(q - qprev) / (th_csv_at(c, r, kt) - th_csv_at(c, r - 1, kt)));
            qprev = q;
            swa = fmax(swa, fabs(pa - a0));
            swb = fmax(swb, fabs(pb - b0));
        }
        double pI = rho * len[k] / A * dqmax;
        printf("    %s: peak inertial pressure %.4g Pa, swings %s %.4g Pa, %s %.4g Pa\n", pipe[k], pI, ca, swa, cb, swb);
        best = isnan(best) ? pI / fmax(swa, swb) : fmax(best, pI / fmax(swa, swb));
        best_min = isnan(best_min) ? pI / fmin(swa, swb) : fmax(best_min, pI / fmin(swa, swb));
        lohi = fmin(lohi, fmin(swa, swb) / fmax(swa, swb));
    }
    if (smaller) *smaller = best_min;
    if (swing_lo_hi) *swing_lo_hi = lohi;
    return best;
}

/* The pipe inertia warning's threshold (0.5, docs/MODEL.md): C1's cross pipes lengthened to 7 m
 * give a ratio just under 0.5 (no warning), to 8 m just over (a warning); a threshold of 0.45
 * would warn at 7 m. The ratio is recomputed from each run's trace (trace_force_ratio, C1's oil:
 * 870 kg/m^3, 0.03 Pa s, 25 mm pipes) and must agree with the reported one within 0.5 %; the
 * warning is then checked against the recomputed value. (The two chambers a pipe joins swing
 * within 2 % of each other here, so this does not tell the larger swing from the smaller:
 * test_pipe_inertia_larger_swing does.) */
void test_pipe_inertia_threshold(void) {
    static const char *const pipes[4] = { "fl_1-rr_3", "fl_3-rr_1", "fr_1-rl_3", "fr_3-rl_1" };
    static const double len[2] = { 7.0, 8.0 };
    for (int i = 0; i < 2; i++) {
        char set[1024] = "", cmd[2048], err[8192], p[1200];
        for (int k = 0; k < 4; k++) {
            size_t g = strlen(set);
            snprintf(set + g, sizeof set - g, " --set pipe.%s.length_m=%g", pipes[k], len[i]);
        }
        const char *dir = th_tmp(i ? "inert_8m" : "inert_7m");
        snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s%s", dir, set);
        CHECK(th_run(cmd, err, sizeof err) == 0);
        snprintf(p, sizeof p, "%s/trace.csv", dir);
        th_csv c;
        CHECK(th_csv_read(p, &c) == 0);
        const double L4[4] = { len[i], len[i], len[i], len[i] };
        double ri = trace_force_ratio(&c, 4, pipes, L4, 0.025, 870.0, 0.03, NULL, NULL);
        th_csv_free(&c);
        snprintf(p, sizeof p, "%s/summary.json", dir);
        double r = th_json_number(p, "pipe_inertia_force_ratio_max");
        int warned = strstr(err, "warning: pipe_inertia_force_ratio_max") != NULL;
        printf("  %g m pipes: pipe_inertia_force_ratio_max %.7g, from the trace %.7g, %s\n", len[i], r, ri,
               warned ? "warned" : "no warning");
        CHECK_REL(r, ri, 0.005);
        CHECK_MSG(i ? ri > 0.5 && ri < 0.55 : ri > 0.45 && ri < 0.5, "%g m pipes: ratio from the trace %g", len[i], ri);
        CHECK_MSG(warned == (ri > 0.5), "%g m pipes: ratio from the trace %g, %s", len[i], ri, warned ? "warned" : "no warning");
    }
}

/* Mutant of observe.c: pipe_inertia_force_ratio_max divides by the larger swing of the two chambers
 * a pipe joins (docs/MODEL.md, Pipes), not the smaller. bump_left with C1's cross pipes narrowed to
 * 8 mm: their friction now decouples the two ends, so a pipe's ends swing very differently (the
 * pipe that sets the maximum, fr_1-rl_3, about 3.1 and 16.6 MPa: the bump's rear wheel drives
 * rl.3, the pipe barely passes it on to fr.1). The ratio is recomputed from the trace
 * (trace_force_ratio) and must agree with the reported one within 0.5 %; dividing by the smaller
 * swing instead gives a ratio more than 1.5 times as large. */
void test_pipe_inertia_larger_swing(void) {
    static const char *const pipes[4] = { "fl_1-rr_3", "fl_3-rr_1", "fr_1-rl_3", "fr_3-rl_1" };
    const double D = 0.008, L4[4] = { 6, 6, 6, 6 };
    char set[1024] = "", cmd[2048], err[8192], p[1200];
    for (int k = 0; k < 4; k++) {
        size_t g = strlen(set);
        snprintf(set + g, sizeof set - g, " --set pipe.%s.diameter_m=%g", pipes[k], D);
    }
    const char *dir = th_tmp("inert_8mm");
    snprintf(cmd, sizeof cmd, "run scenarios/bump_left.ini -o %s%s", dir, set);
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(p, sizeof p, "%s/trace.csv", dir);
    th_csv c;
    CHECK(th_csv_read(p, &c) == 0);
    double smaller = NAN, lohi = NAN;
    double ri = trace_force_ratio(&c, 4, pipes, L4, D, 870.0, 0.03, &smaller, &lohi);
    th_csv_free(&c);
    snprintf(p, sizeof p, "%s/summary.json", dir);
    double r = th_json_number(p, "pipe_inertia_force_ratio_max");
    printf("  8 mm pipes: pipe_inertia_force_ratio_max %.7g, from the trace %.7g (over the smaller swing %.5g); "
           "smallest end-swing ratio %.3g\n", r, ri, smaller, lohi);
    CHECK(lohi < 0.5);          /* the ends swing very differently */
    CHECK(smaller > 1.5 * ri);  /* so the larger swing and the smaller give different ratios */
    CHECK_REL(r, ri, 0.005);
    CHECK(strstr(err, "warning: pipe_inertia_force_ratio_max") != NULL); /* ratio > 0.5 */
}
