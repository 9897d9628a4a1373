/* Safe output files. Invariant: the final path only ever holds a complete file. */
#include "io/output.h"

#include <errno.h>
#include <signal.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/model_files.h"

int io_mkdirs(const char *dir) {
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
                ih_set_error("%s: cannot create directory: %s", buf, strerror(errno));
                return -1;
            }
            *p = c;
            if (c == '\0') break;
        }
    }
    return 0;
}

/* Temporary names of the open outputs, for the signal handler (plain arrays: async-signal-safe). */
#define IO_MAX_OPEN 8
static char open_tmp[IO_MAX_OPEN][1100];
static volatile sig_atomic_t open_used[IO_MAX_OPEN];

static void track(const char *tmp, int on) {
    for (int i = 0; i < IO_MAX_OPEN; i++) {
        if (on && !open_used[i]) { snprintf(open_tmp[i], sizeof open_tmp[i], "%s", tmp); open_used[i] = 1; return; }
        if (!on && open_used[i] && !strcmp(open_tmp[i], tmp)) { open_used[i] = 0; return; }
    }
}

static void on_signal(int sig) {
    for (int i = 0; i < IO_MAX_OPEN; i++)
        if (open_used[i]) unlink(open_tmp[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

void io_remove_temps_on_signal(void) {
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
}

int io_open(io_file *o, const char *dir, const char *name) {
    snprintf(o->path, sizeof o->path, "%s/%s", dir, name);
    snprintf(o->tmp, sizeof o->tmp, "%s/.%s.tmp.%ld", dir, name, (long)getpid());
    o->f = fopen(o->tmp, "w");
    if (!o->f) {
        ih_set_error("%s: cannot write: %s", o->tmp, strerror(errno));
        return -1;
    }
    track(o->tmp, 1);
    return 0;
}

int io_commit(io_file *o) {
    int bad = ferror(o->f);
    if (fclose(o->f) != 0) bad = 1;
    o->f = NULL;
    if (bad) {
        ih_set_error("%s: write failed", o->tmp);
        remove(o->tmp);
        track(o->tmp, 0);
        return -1;
    }
    if (rename(o->tmp, o->path) != 0) {
        ih_set_error("%s: cannot rename to %s: %s", o->tmp, o->path, strerror(errno));
        remove(o->tmp);
        track(o->tmp, 0);
        return -1;
    }
    track(o->tmp, 0); /* only now: a signal before the rename still removes the temporary file */
    return 0;
}

void io_abort(io_file *o) {
    track(o->tmp, 0);
    if (o->f) fclose(o->f);
    o->f = NULL;
    remove(o->tmp);
}

void io_json_string(FILE *f, const char *s) {
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
        else fputc(*s, f);
    }
    fputc('"', f);
}

/* 10^k for |k| <= 22 exactly, beyond by pow (only reached for extreme values). */
static double pow10i(int k) {
    static const double t[23] = { 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                                  1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22 };
    if (k >= 0 && k <= 22) return t[k];
    if (k < 0 && k >= -22) return 1.0 / t[-k];
    return pow(10.0, k);
}

size_t io_fmt_num(double x, char *out) {
    char *p = out;
    if (x == 0.0) { *p++ = '0'; return 1; }
    if (isnan(x)) { memcpy(out, "nan", 3); return 3; }
    if (x < 0) { *p++ = '-'; x = -x; }
    if (isinf(x)) { memcpy(p, "inf", 3); return (size_t)(p - out) + 3; }
    int e;
    if (x >= 1e-22 && x < 1e22) { /* the decade by a search of the exact powers, no log10 */
        static const double p10[45] = { 1e-22, 1e-21, 1e-20, 1e-19, 1e-18, 1e-17, 1e-16, 1e-15, 1e-14, 1e-13, 1e-12,
                                        1e-11, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1e0,
                                        1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14,
                                        1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22 };
        int lo = 0, hi = 44;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (p10[mid] <= x) lo = mid;
            else hi = mid;
        }
        e = lo - 22;
    } else {
        e = (int)floor(log10(x));
    }
    double s = e >= 8 ? x / pow10i(e - 8) : x * pow10i(8 - e);
    unsigned long long m = (unsigned long long)(s + 0.5);
    if (m >= 1000000000ULL) { m = (m + 5) / 10; e++; }
    if (m < 100000000ULL) { m *= 10; e--; }
    char d[9];
    for (int i = 8; i >= 0; i--) { d[i] = (char)('0' + m % 10); m /= 10; }
    int nd = 9;
    while (nd > 1 && d[nd - 1] == '0') nd--;
    if (e < -4 || e >= 9) { /* d.ddde+XX like %g */
        *p++ = d[0];
        if (nd > 1) { *p++ = '.'; memcpy(p, d + 1, (size_t)nd - 1); p += nd - 1; }
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        int ae = e < 0 ? -e : e;
        if (ae >= 100) *p++ = (char)('0' + ae / 100);
        *p++ = (char)('0' + ae / 10 % 10);
        *p++ = (char)('0' + ae % 10);
    } else if (e >= 0) {
        for (int i = 0; i <= e; i++) *p++ = i < nd ? d[i] : '0';
        if (nd > e + 1) { *p++ = '.'; memcpy(p, d + e + 1, (size_t)(nd - e - 1)); p += nd - e - 1; }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (int i = 0; i < -e - 1; i++) *p++ = '0';
        memcpy(p, d, (size_t)nd);
        p += nd;
    }
    return (size_t)(p - out);
}

void io_row_num(io_row *r, double x) {
    if (r->len + 40 > sizeof r->buf) return; /* rows are sized for every column ihsim writes */
    if (r->len > 0) r->buf[r->len++] = ',';
    r->len += io_fmt_num(x, r->buf + r->len);
}
