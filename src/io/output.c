/* Safe output files. Invariants: the final path only ever holds a complete file; a temporary is
 * always a file this process created (O_EXCL, O_NOFOLLOW), never one reached through a link. */
#include "io/output.h"

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdlib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <dirent.h>
#include <unistd.h>

#include "core/core.h"

int io_mkdirs(const char *dir) {
    if (!dir[0]) { ih_set_error("an empty folder name (valid: a path)"); return -1; }
    char *buf = strdup(dir);
    if (!buf) { ih_set_error("%s: out of memory", dir); return -1; }
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
                ih_set_error("%s: cannot create directory: %s", buf, strerror(errno));
                free(buf);
                return -1;
            }
            *p = c;
            if (c == '\0') break;
        }
    }
    free(buf);
    return 0;
}

int io_path(char *out, size_t len, const char *dir, const char *name) {
    int n = snprintf(out, len, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= len) {
        ih_set_error("%.200s...: path too long (%d characters; valid: at most %zu, the system's PATH_MAX)", dir, n, len - 1);
        errno = ENAMETOOLONG;
        return -1;
    }
    return 0;
}

/* Tell the writer's hooks that o's temporary exists (on 1) or is gone (on 0). */
static void track(const io_file *o, int on) {
    if (o->hooks && o->hooks->on_temp && o->tmp[0]) o->hooks->on_temp(o->hooks->user, o->tmp, on);
}

#define IO_BUF_BYTES (1 << 18)

/* The temporary of path: .BASE.tmp.PID in path's folder (name may hold a subfolder: top/top01.ini). */
static int tmp_name(char *out, size_t len, const char *path) {
    const char *b = strrchr(path, '/');
    int n = b ? snprintf(out, len, "%.*s/.%s.tmp.%ld", (int)(b - path), path, b + 1, (long)getpid())
              : snprintf(out, len, ".%s.tmp.%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= len) {
        ih_set_error("%.200s...: path too long (%d characters; valid: at most %zu, the system's PATH_MAX)", path, n, len - 1);
        return -1;
    }
    return 0;
}

/* The temporary created anew (O_CREAT|O_EXCL|O_NOFOLLOW): never a file reached through a symlink
 * or a name planted there; a stale regular file of the same name (this PID's, from a process
 * that ended) is removed first, anything else refused. The stream, or NULL with ih_last_error. */
static FILE *open_tmp_file(const char *tmp) {
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    struct stat st;
    if (fd < 0 && errno == EEXIST && lstat(tmp, &st) == 0 && S_ISREG(st.st_mode) && unlink(tmp) == 0)
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
        if (errno == EEXIST) ih_set_error("%s: exists and is not a regular file: refusing to write through it (remove it)", tmp);
        else ih_set_error("%s: cannot write: %s", tmp, strerror(errno));
        return NULL;
    }
    FILE *f = fdopen(fd, "w");
    if (!f) { ih_set_error("%s: cannot write: %s", tmp, strerror(errno)); close(fd); unlink(tmp); }
    return f;
}

int io_open(io_file *o, const char *dir, const char *name, const io_hooks *hooks) {
    o->hooks = hooks;
    o->lock = -1;
    o->tmp[0] = '\0';
    o->buf = NULL;
    o->f = NULL;
    if (io_path(o->path, sizeof o->path, dir, name) != 0 || tmp_name(o->tmp, sizeof o->tmp, o->path) != 0) {
        o->tmp[0] = '\0';
        return -1;
    }
    struct stat st; /* the commit renames over the target: never over a device, a FIFO or a directory */
    if (lstat(o->path, &st) == 0 && !S_ISREG(st.st_mode)) {
        ih_set_error("%s: exists and is not a regular file: refusing to replace it (give another output)", o->path);
        return -1;
    }
    if (!(o->f = open_tmp_file(o->tmp))) {
        o->tmp[0] = '\0';
        return -1;
    }
    o->buf = malloc(IO_BUF_BYTES); /* a trace of megabytes in few write calls; unbuffered sizes otherwise */
    if (o->buf) setvbuf(o->f, o->buf, _IOFBF, IO_BUF_BYTES);
    track(o, 1);
    return 0;
}

void io_unbuffered(io_file *o) {
    if (!o->f || setvbuf(o->f, NULL, _IONBF, 0) != 0) return; /* buffered as it was: slower, not wrong */
    free(o->buf);
    o->buf = NULL;
}

/* fsync before a rename only when the writer's hooks ask (ih_run_options.fsync; the CLI's
 * IHSIM_FSYNC=1): the renames are atomic against a crash of the process (the page cache survives
 * it) without it; against a crash of the machine (power loss) a renamed file is on disk only when
 * synced. Each sync costs 0.5-2 ms, which is a sixth of a short run's wall time in a batch; so
 * durability against power loss is asked for, not paid by default. */
static int want_sync(const io_file *o) { return o->hooks && o->hooks->fsync; }

/* Flush, (sync) and close the temporary file, keeping the OS's reason of the first failure: after
 * a failed buffered write the stream's error flag is set and errno lost, so the flush is retried
 * once, which fails again with the reason (ENOSPC, EFBIG, EIO). 0 or -1 (and the temporary removed). */
int io_finish(io_file *o) {
    int bad = ferror(o->f), err = 0;
    if (bad) clearerr(o->f);
    errno = 0;
    if (fflush(o->f) != 0 || (want_sync(o) && fsync(fileno(o->f)) != 0)) bad = 1, err = errno;
    if (bad && !err) { errno = 0; if (fputc('\n', o->f) == EOF || fflush(o->f) != 0) err = errno; }
    if (fclose(o->f) != 0) { if (!err) err = errno; bad = 1; }
    o->f = NULL;
    free(o->buf);
    o->buf = NULL;
    if (bad) {
        ih_set_error("%s: write failed: %s", o->tmp, err ? strerror(err) : "an earlier write failed (disk full?)");
        remove(o->tmp);
        track(o, 0);
        o->tmp[0] = '\0';
        return -1;
    }
    return 0;
}

int io_rename_in(io_file *o) {
    if (rename(o->tmp, o->path) != 0) {
        ih_set_error("%s: cannot rename to %s: %s", o->tmp, o->path, strerror(errno));
        remove(o->tmp);
        track(o, 0);
        o->tmp[0] = '\0';
        return -1;
    }
    track(o, 0); /* only now: a signal before the rename still removes the temporary file */
    o->tmp[0] = '\0';
    return 0;
}

static void unlock_file(io_file *o) {
    if (o->lock >= 0) io_dir_unlock(o->lock);
    o->lock = -1;
}

int io_commit(io_file *o) {
    int rc = io_finish(o) != 0 ? -1 : io_rename_in(o);
    unlock_file(o);
    return rc;
}

int io_open_path(io_file *o, const char *path, const io_hooks *hooks) {
    o->hooks = hooks;
    char dir[IO_PATH], lock[IO_PATH];
    const char *slash = strrchr(path, '/'), *name = slash ? slash + 1 : path;
    o->lock = -1;
    o->f = NULL;
    o->tmp[0] = '\0';
    if (slash && (size_t)(slash - path) >= sizeof dir) return io_path(dir, sizeof dir, path, ""); /* the message */
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (slash == path) snprintf(dir, sizeof dir, "/");
    else snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    if ((size_t)snprintf(lock, sizeof lock, ".%s.lock", name) >= sizeof lock) return io_path(lock, sizeof lock, dir, name);
    int fd = io_dir_lock_named(dir, lock);
    if (fd < 0) return -1;
    if (io_open(o, dir, name, hooks) != 0) { io_dir_unlock(fd); return -1; }
    o->lock = fd;
    return 0;
}

void io_abort(io_file *o) {
    track(o, 0);
    if (o->f) fclose(o->f);
    o->f = NULL;
    free(o->buf);
    o->buf = NULL;
    if (o->tmp[0]) remove(o->tmp);
    o->tmp[0] = '\0';
    unlock_file(o);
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

/* "00" "01" ... "99" */
static const char dig2[201] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                              "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                              "8081828384858687888990919293949596979899";

/* io_fmt_num's four-digit groups and scales per binary exponent, io_fmt_shortest's powers of
 * ten: constants (tools/gen_fmt_tables.py), so no process builds them. */
#include "io/fmt_tables.h"

/* printf's own %.9g: the exact answer where the fast path cannot decide. */
static size_t fmt_slow(double x, char *out) {
    char buf[40];
    int n = snprintf(buf, sizeof buf, "%.9g", x);
    memcpy(out, buf, (size_t)n);
    return (size_t)n;
}

/* Nine significant digits, correctly rounded, in printf's %.9g form (the shorter of fixed and
 * exponent notation, no trailing zeros): byte for byte what glibc prints, except that -0 prints
 * as 0 and a NaN as nan whatever its sign. For x > 0, 2^-150 <= x < 2^151 the digits are the
 * integer m (1e8 <= m < 1e9) nearest s = x 10^(8-k), k the decade (from the binary exponent:
 * floor(e2 log10 2) or one more). s carries at most two roundings (the power's and the
 * product's), below 2.3e-7 for s < 1e9 (ulp(s) <= 2^-23), so a fraction of s farther than
 * 2^-20 (9.5e-7) from one half rounds the same as the exact value; s 2^26 is an integer (s >=
 * 2^26), whose low 26 bits are that fraction. The rare values nearer a tie (one in 5 10^5) and
 * those beyond the table's range go to printf. */
static inline __attribute__((always_inline)) size_t fmt9(double x, char *out) {
    char *p = out;
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    *p = '-';
    p += bits >> 63;
    bits &= ~(1ull << 63);
    unsigned be = (unsigned)(bits >> 52);
    double ax; /* |x| */
    memcpy(&ax, &bits, sizeof ax);
    if (be - (1023u - 150u) > 300u) { /* zero, subnormal, inf, nan, beyond the table's decades */
        if (bits == 0) { *out = '0'; return 1; } /* -0 as 0 */
        if (bits > 0x7ffull << 52) { memcpy(out, "nan", 3); return 3; }
        if (bits == 0x7ffull << 52) { memcpy(p, "inf", 3); return (size_t)(p - out) + 3; }
        return (size_t)(p - out) + fmt_slow(ax, p);
    }
    unsigned ti = be - (1023u - 150u);
    int up = ax >= sc9_thr[ti], e = sc9_k0[ti] + up;
    uint64_t u = (uint64_t)(int64_t)(ax * sc9_sc[ti][up]); /* s 2^26, exact */
    uint32_t fr = (uint32_t)u & 0x3ffffffu;
    if (fr - 0x2000000u + 64u < 128u) return (size_t)(p - out) + fmt_slow(ax, p); /* within 2^-20 of a tie */
    uint32_t m = (uint32_t)(u >> 26) + (fr >> 25);
    if (m >= 1000000000u) { m = 100000000u; e++; } /* 999999999.5 and up: the next decade */
    /* the nine digits (the leading one and two four-digit groups from the table) go where the
     * layout wants them; whole blocks are copied beyond the digits that count and p advanced by
     * those: the caller's buffer has 40 bytes of room per number */
    uint32_t hi = m / 100000000u, lo = m - hi * 100000000u;
    uint32_t a = lo / 10000u, b = lo - a * 10000u;
    int nd = b ? 9 - tz4[b] : 5 - tz4[a]; /* significant digits (tz4[0] = 4) */
    const char *da = dig4 + 4 * a, *db = dig4 + 4 * b;
    if ((unsigned)e <= 8u) { /* 1 <= x < 1e9: the integer digits, then the point moved in */
        p[0] = (char)('0' + hi);
        memcpy(p + 1, da, 4);
        memcpy(p + 5, db, 4);
        if (nd <= e + 1) return (size_t)(p + e + 1 - out); /* an integer: its zeros are digits already */
        uint64_t tail; /* the digits after the point, one byte on */
        memcpy(&tail, p + e + 1, 8);
        memcpy(p + e + 2, &tail, 8);
        p[e + 1] = '.';
        return (size_t)(p + nd + 1 - out);
    }
    if ((unsigned)(e + 4) < 4u) { /* -4 <= e < 0, 1e-4 <= x < 1: "0." then -e-1 zeros, the digits */
        memcpy(p, "0.000", 5);
        char *q = p + 1 - e;
        q[0] = (char)('0' + hi);
        memcpy(q + 1, da, 4);
        memcpy(q + 5, db, 4);
        return (size_t)(q + nd - out);
    }
    p[0] = (char)('0' + hi); /* d.ddde+XX like %g */
    p[1] = '.';
    memcpy(p + 2, da, 4);
    memcpy(p + 6, db, 4);
    p += nd > 1 ? nd + 1 : 1;
    memcpy(p, exp4 + 4 * (e - EXP4_MIN), 4); /* e-XX, e+XX: |e| <= 46 on this path */
    return (size_t)(p + 4 - out);
}

size_t io_fmt_num(double x, char *out) {
    return fmt9(x, out);
}

void io_row_num(io_row *r, double x) {
    if (r->len + 40 > sizeof r->buf) return; /* rows are sized for every column ihsim writes */
    if (r->len > 0) r->buf[r->len++] = ',';
    r->len += io_fmt_num(x, r->buf + r->len);
}

size_t io_fmt_row(char *out, const double *x, int n) {
    char *p = out;
    for (int i = 0; i < n; i++) {
        p += fmt9(x[i], p);
        *p++ = ',';
    }
    if (n > 0) p[-1] = '\n';
    else *p++ = '\n';
    return (size_t)(p - out);
}

size_t io_row_nums(io_row *r, const double *x, int n) {
    if ((size_t)n * 41 + 1 > sizeof r->buf) n = (int)((sizeof r->buf - 1) / 41);
    return r->len = io_fmt_row(r->buf, x, n);
}

/* ---------------------------------------------------------------- shortest round trip
 * The method is Schubfach: R. Giulietti, "The Schubfach way to render doubles" (2020, revised
 * 2022; the algorithm of Java 19's Double.toString), implemented here from the paper's
 * description with 128-bit powers of ten (tools/gen_fmt_tables.py writes them, exactly). For x = c 2^q
 * the doubles that read back as x are those of the rounding interval [x - ulp-/2, x + ulp/2]
 * (open when c is odd: strtod's ties go to the even neighbour). With k = floor(log10 2^q) (of 3/4
 * 2^q at the powers of two, whose interval is lopsided) that interval is 1 to 10 units of 10^k
 * wide, so it holds at most one multiple of 10^(k+1), which is then the shortest, and otherwise
 * the shortest are multiples of 10^k, of which floor(x 10^-k) or the next is the nearest. The
 * scaled values are x 10^-k times 4 (the interval's ends are quarter units), computed as the
 * upper 64 bits of a 64 x 128-bit product with the lowest bit set when the rest is not zero: the
 * comparisons with multiples of 4 are then exact (the paper's section 9 bounds how near an
 * integer such a product can fall; 128 bits leave more margin than its 126). */
__extension__ typedef unsigned __int128 u128;

/* floor(g cp / 2^128), its lowest bit set when the remainder (above its lowest 64 bits) is not zero. */
static inline uint64_t rop(const uint64_t g[2], uint64_t cp) {
    u128 a = (u128)g[0] * cp, b = (u128)g[1] * cp;
    u128 mid = (u128)(uint64_t)a + (b >> 64);
    return ((uint64_t)(a >> 64) + (uint64_t)(mid >> 64)) | ((uint64_t)mid != 0);
}

/* x > 0 finite (its bits, sign clear): the shortest decimal f 10^k in its rounding interval,
 * nearest to x (ties to an even f); f < 10^17, with trailing zeros. */
static inline void shortest(uint64_t bits, uint64_t *fout, int *kout) {
    uint64_t frac = bits & ((1ull << 52) - 1);
    int be = (int)(bits >> 52);
    uint64_t c = be ? frac | (1ull << 52) : frac;
    int q = be ? be - 1075 : -1074;
    uint64_t open = c & 1, cb = c << 2, cbr = cb + 2, cbl;
    int k;
    if (frac != 0 || be <= 1) { /* the lower neighbour as far as the upper */
        cbl = cb - 2;
        k = (q * 1262611) >> 22; /* floor(q log10 2) (checked over every q by tools/gen_fmt_tables.py) */
    } else { /* a power of two: the lower neighbour half as far */
        cbl = cb - 1;
        k = (q * 1262611 - 524031) >> 22; /* floor(log10(3/4 2^q)) */
    }
    int h = q + ((-k * 1741647) >> 19) + 1; /* 1..4: 2^q 10^-k = 2^(h-1) g / 2^127 */
    const uint64_t *g = pow10_128[k - POW10_128_KMIN];
    uint64_t vb = rop(g, cb << h), vbl = rop(g, cbl << h), vbr = rop(g, cbr << h);
    uint64_t s = vb >> 2; /* floor(x 10^-k) */
    if (s >= 10) { /* a multiple of 10^(k+1) in the interval: s rounded down or up to one */
        uint64_t sp = s / 10 * 10, tp = sp + 10;
        int upin = vbl + open <= sp << 2, wpin = (tp << 2) + open <= vbr;
        if (upin != wpin) {
            *fout = upin ? sp : tp;
            *kout = k;
            return;
        }
    }
    uint64_t t = s + 1;
    int uin = vbl + open <= s << 2, win = (t << 2) + open <= vbr;
    *kout = k;
    if (uin != win) { *fout = uin ? s : t; return; }
    int64_t cmp = (int64_t)(vb - ((s + t) << 1)); /* 4 x 10^-k against 4 (s + 1/2) */
    *fout = cmp < 0 || (cmp == 0 && !(s & 1)) ? s : t;
}

static const uint64_t p10u[18] = { 1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull,
                                   100000000ull, 1000000000ull, 10000000000ull, 100000000000ull, 1000000000000ull,
                                   10000000000000ull, 100000000000000ull, 1000000000000000ull,
                                   10000000000000000ull, 100000000000000000ull };

size_t io_fmt_shortest(double x, char *out) {
    char *p = out;
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    if (bits >> 63) *p++ = '-';
    bits &= ~(1ull << 63);
    if (bits >= 0x7ffull << 52) {
        if (bits > 0x7ffull << 52) { memcpy(out, "nan", 3); return 3; }
        memcpy(p, "inf", 3);
        return (size_t)(p - out) + 3;
    }
    if (bits == 0) { *p = '0'; return (size_t)(p - out) + 1; }
    uint64_t f;
    int k;
    shortest(bits, &f, &k);
    int nd = ((64 - __builtin_clzll(f)) * 1233) >> 12; /* floor(log10 2^bits), then the digit count */
    nd += f >= p10u[nd];
    /* the 17 digits of f with leading zeros, from the table of four-digit groups; the trailing
     * zeros counted on the groups */
    char buf[40];
    uint64_t hi = f / 100000000u;
    uint32_t lo = (uint32_t)(f - hi * 100000000u), h8 = (uint32_t)(hi % 100000000u);
    uint32_t g[4] = { h8 / 10000u, h8 % 10000u, lo / 10000u, lo % 10000u };
    buf[0] = (char)('0' + hi / 100000000u);
    for (int i = 0; i < 4; i++) memcpy(buf + 1 + 4 * i, dig4 + 4 * g[i], 4);
    memset(buf + 17, '0', sizeof buf - 17);
    int tz = g[3] ? tz4[g[3]] : g[2] ? 4 + tz4[g[2]] : g[1] ? 8 + tz4[g[1]] : 12 + tz4[g[0]]; /* f < 10^17: at most 16 */
    const char *d = buf + 17 - nd; /* the significant digits, then zeros */
    nd -= tz;
    k += tz;
    int e = k + nd - 1;            /* x = d.ddd 10^e */
    if (e < -4 || e >= 9) {
        *p++ = d[0];
        if (nd > 1) {
            *p++ = '.';
            memcpy(p, d + 1, 16);
            p += nd - 1;
        }
        *p++ = 'e';
        *p++ = e < 0 ? '-' : '+';
        int ae = e < 0 ? -e : e;
        if (ae >= 100) *p++ = (char)('0' + ae / 100);
        memcpy(p, dig2 + 2 * (ae % 100), 2);
        p += 2;
    } else if (e >= 0) {
        memcpy(p, d, 17); /* the integer digits, zeros up to the point included when nd <= e */
        p += e + 1;
        if (nd > e + 1) {
            *p++ = '.';
            memcpy(p, d + e + 1, 16);
            p += nd - e - 1;
        }
    } else { /* "0." then -e-1 zeros (-e <= 4) */
        memcpy(p, "0.000", 5);
        p += 1 - e;
        memcpy(p, d, 17);
        p += nd;
    }
    return (size_t)(p - out);
}
