/* The space of wirings (wiring.h). Invariants: the enumeration order is fixed (type combination,
 * then oil partition, then gas partition, partitions in restricted-growth order), so index i is
 * the same wiring on every machine and shard; a line never holds two ports of one strut nor ports
 * of two media; strings are canonical (sorted) and parse back to the same wiring. */
#include "synth/wiring.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"

static const char *const cname[SY_NSTRUT] = { "fl", "fr", "rl", "rr" };
static const int pnum[3] = { 1, 3, 4 };

int sy_port_corner(int p) { return p / 3; }
int sy_port_number(int p) { return pnum[p % 3]; }
int sy_port_gas(const char *types, int p) {
    int k = p % 3;
    return k == 2 || (k == 1 && types[p / 3] == 'A');
}

static void types_of(int tc, char types[5]) {
    for (int c = 0; c < SY_NSTRUT; c++) types[c] = (tc >> (3 - c)) & 1 ? 'B' : 'A';
    types[4] = '\0';
}

/* The ports of one medium for the types, ascending. */
static int medium_ports(const char *types, int gas, int *ports) {
    int n = 0;
    for (int p = 0; p < SY_NPORT; p++)
        if (sy_port_gas(types, p) == gas) ports[n++] = p;
    return n;
}

/* Partitions of ports[0..n) into blocks without two ports of one corner, in restricted-growth
 * order: block[i] is port i's block. Counts them, or with want >= 0 stops at that one. */
typedef struct partition_walk { const int *ports; int n; long count, want; int block[SY_NPORT], found[SY_NPORT]; } partition_walk;

static void walk(partition_walk *pw, int i, int nblocks) {
    if (pw->want >= 0 && pw->count > pw->want) return;
    if (i == pw->n) {
        if (pw->count == pw->want) memcpy(pw->found, pw->block, sizeof pw->block);
        pw->count++;
        return;
    }
    for (int b = 0; b <= nblocks; b++) {
        int clash = 0;
        for (int j = 0; j < i && !clash; j++)
            clash = pw->block[j] == b && sy_port_corner(pw->ports[j]) == sy_port_corner(pw->ports[i]);
        if (clash) continue;
        pw->block[i] = b;
        walk(pw, i + 1, b == nblocks ? nblocks + 1 : nblocks);
    }
}

static long count_partitions(const int *ports, int n) {
    partition_walk pw = { ports, n, 0, -1, { 0 }, { 0 } };
    walk(&pw, 0, 0);
    return pw.count;
}

long sy_count_types(int tc) {
    char t[5];
    int o[SY_NPORT], g[SY_NPORT];
    types_of(tc, t);
    int no = medium_ports(t, 0, o), ng = medium_ports(t, 1, g);
    return count_partitions(o, no) * count_partitions(g, ng);
}

long sy_count_all(void) {
    long n = 0;
    for (int tc = 0; tc < 16; tc++) n += sy_count_types(tc);
    return n;
}

/* The blocks of a partition (block[i]: port i's) as lines of w. */
static void add_blocks(sy_wiring *w, const int *ports, int n, const unsigned char *block) {
    for (int b = 0; b < n; b++) {
        sy_line l = { 0, { 0 } };
        for (int i = 0; i < n; i++)
            if (block[i] == b) l.port[l.n++] = ports[i];
        if (l.n >= 2) w->line[w->nline++] = l;
    }
}

/* Every partition of one medium's ports, as block rows of n bytes. */
typedef struct part_list { int ports[SY_NPORT], n; long count; unsigned char *rows; } part_list;

typedef struct list_walk { part_list *L; int block[SY_NPORT]; long k; } list_walk;

static void fill(list_walk *lw, int i, int nblocks) {
    part_list *L = lw->L;
    if (i == L->n) {
        for (int j = 0; j < L->n; j++) L->rows[lw->k * L->n + j] = (unsigned char)lw->block[j];
        lw->k++;
        return;
    }
    for (int b = 0; b <= nblocks; b++) {
        int clash = 0;
        for (int j = 0; j < i && !clash; j++) clash = lw->block[j] == b && sy_port_corner(L->ports[j]) == sy_port_corner(L->ports[i]);
        if (clash) continue;
        lw->block[i] = b;
        fill(lw, i + 1, b == nblocks ? nblocks + 1 : nblocks);
    }
}

static int list_partitions(part_list *L, const char *types, int gas) {
    L->n = medium_ports(types, gas, L->ports);
    L->count = count_partitions(L->ports, L->n);
    L->rows = malloc((size_t)L->count * (size_t)(L->n ? L->n : 1));
    if (!L->rows) return -1;
    list_walk lw = { L, { 0 }, 0 };
    fill(&lw, 0, 0);
    return 0;
}

struct sy_space { char types[16][5]; part_list oil[16], gas[16]; long offset[17]; };

sy_space *sy_space_new(void) {
    sy_space *sp = calloc(1, sizeof *sp);
    if (!sp) return NULL;
    for (int tc = 0; tc < 16; tc++) {
        types_of(tc, sp->types[tc]);
        if (list_partitions(&sp->oil[tc], sp->types[tc], 0) != 0 || list_partitions(&sp->gas[tc], sp->types[tc], 1) != 0) {
            sy_space_free(sp);
            return NULL;
        }
        sp->offset[tc + 1] = sp->offset[tc] + sp->oil[tc].count * sp->gas[tc].count;
    }
    return sp;
}

void sy_space_free(sy_space *sp) {
    if (!sp) return;
    for (int tc = 0; tc < 16; tc++) free(sp->oil[tc].rows), free(sp->gas[tc].rows);
    free(sp);
}

long sy_space_size(const sy_space *sp) { return sp->offset[16]; }

int sy_space_types_range(const sy_space *sp, const char *types, long *lo, long *hi) {
    for (int tc = 0; tc < 16; tc++)
        if (!strcmp(sp->types[tc], types)) { *lo = sp->offset[tc]; *hi = sp->offset[tc + 1]; return 0; }
    return -1;
}

static int cmp_line(const void *a, const void *b) {
    const sy_line *x = a, *y = b;
    for (int i = 0; i < 4; i++) {
        int u = i < x->n ? x->port[i] : -1, v = i < y->n ? y->port[i] : -1;
        if (u != v) return u - v;
    }
    return 0;
}

static void normalise(sy_wiring *w) {
    for (int l = 0; l < w->nline; l++) { /* ports ascending */
        sy_line *x = &w->line[l];
        for (int i = 1; i < x->n; i++)
            for (int j = i; j > 0 && x->port[j - 1] > x->port[j]; j--) {
                int t = x->port[j];
                x->port[j] = x->port[j - 1];
                x->port[j - 1] = t;
            }
    }
    qsort(w->line, (size_t)w->nline, sizeof w->line[0], cmp_line);
}

int sy_space_wiring(const sy_space *sp, long i, sy_wiring *w) {
    memset(w, 0, sizeof *w);
    if (i < 0 || i >= sp->offset[16]) return -1;
    int tc = 0;
    while (i >= sp->offset[tc + 1]) tc++;
    long j = i - sp->offset[tc];
    const part_list *o = &sp->oil[tc], *g = &sp->gas[tc];
    memcpy(w->types, sp->types[tc], 5);
    add_blocks(w, o->ports, o->n, o->rows + (j / g->count) * o->n);
    add_blocks(w, g->ports, g->n, g->rows + (j % g->count) * g->n);
    normalise(w);
    return 0;
}

static int mirror_port(int p) { return 3 * (sy_port_corner(p) ^ 1) + p % 3; }

void sy_mirror(const sy_wiring *w, sy_wiring *m) {
    *m = *w;
    for (int c = 0; c < SY_NSTRUT; c++) m->types[c] = w->types[c ^ 1];
    for (int l = 0; l < w->nline; l++)
        for (int i = 0; i < w->line[l].n; i++) m->line[l].port[i] = mirror_port(w->line[l].port[i]);
    normalise(m);
}

void sy_string(const sy_wiring *w, char *out, size_t len) {
    size_t k = (size_t)snprintf(out, len, "%s:", w->types);
    for (int l = 0; l < w->nline && k < len; l++)
        for (int i = 0; i < w->line[l].n && k < len; i++) {
            int p = w->line[l].port[i];
            k += (size_t)snprintf(out + k, len - k, "%s%s%d", i ? "-" : (l ? "," : ""), cname[sy_port_corner(p)], sy_port_number(p));
        }
}

/* The canonical string after "TYPES:" as tokens that order as its characters do: port names are
 * three characters in port-index order ("fl1" < "fl3" < ... < "rr4"), a ',' sorts before a '-'
 * and both before any letter, the end of the string before all. Returns the count. */
enum { TOK_END = 0, TOK_COMMA = 1, TOK_DASH = 2, TOK_PORT = 16 };
static int string_tokens(const sy_wiring *w, int *t) {
    int n = 0;
    for (int l = 0; l < w->nline; l++)
        for (int i = 0; i < w->line[l].n; i++) {
            if (i || l) t[n++] = i ? TOK_DASH : TOK_COMMA;
            t[n++] = TOK_PORT + w->line[l].port[i];
        }
    t[n++] = TOK_END;
    return n;
}

/* strcmp of the two canonical strings without printing them (tests/test_synth.c checks the
 * equivalence over the whole space). */
int sy_is_canonical(const sy_wiring *w) {
    sy_wiring m;
    sy_mirror(w, &m);
    int c = strcmp(w->types, m.types);
    if (c != 0) return c < 0;
    int a[2 * SY_NPORT + 2], b[2 * SY_NPORT + 2];
    string_tokens(w, a);
    string_tokens(&m, b);
    for (int i = 0;; i++) {
        if (a[i] != b[i]) return a[i] < b[i];
        if (a[i] == TOK_END) return 1;
    }
}

/* A port name of n characters, "fl1" .. "rr4" (either case). 0, or -1. */
static int parse_port(const char *s, size_t n, int *p) {
    if (n != 3) return -1;
    for (int c = 0; c < SY_NSTRUT; c++)
        if (tolower((unsigned char)s[0]) == cname[c][0] && tolower((unsigned char)s[1]) == cname[c][1])
            for (int k = 0; k < 3; k++)
                if (s[2] - '0' == pnum[k]) { *p = 3 * c + k; return 0; }
    return -1;
}

/* The token [*s, end) up to the next sep or the end of the field (a ',' ends a port token too),
 * blanks trimmed; *s moves past it. */
static void token(const char **s, const char *end, char sep, const char **t, size_t *n) {
    const char *a = *s, *b;
    while (a < end && isspace((unsigned char)*a)) a++;
    b = a;
    while (b < end && *b != sep && *b != ',') b++;
    *s = b;
    while (b > a && isspace((unsigned char)b[-1])) b--;
    *t = a, *n = (size_t)(b - a);
}

/* One line "p-p[-p[-p]]" of [s, end) into l, checked against the types and the ports used. */
static int parse_line(const char *whole, const char *s, const char *end, const char *types, int *used, sy_line *l) {
    for (;;) {
        const char *t;
        size_t n;
        int p;
        token(&s, end, '-', &t, &n);
        if (parse_port(t, n, &p) != 0) {
            ih_set_error("wiring '%s': '%.*s' is not a port (fl1, fl3, fl4, fr1 .. rr4)", whole, (int)n, t);
            return -1;
        }
        if (used[p]) { ih_set_error("wiring '%s': port %.*s is used twice", whole, (int)n, t); return -1; }
        if (l->n == 4) { ih_set_error("wiring '%s': a line joins at most 4 ports (one per strut)", whole); return -1; }
        for (int i = 0; i < l->n; i++)
            if (sy_port_corner(l->port[i]) == sy_port_corner(p) || sy_port_gas(types, l->port[i]) != sy_port_gas(types, p)) {
                ih_set_error("wiring '%s': a line joins two ports of one strut or oil to gas (%.*s)", whole, (int)n, t);
                return -1;
            }
        used[p] = 1;
        l->port[l->n++] = p;
        if (s == end) break;
        s++; /* past '-' */
    }
    if (l->n < 2) { ih_set_error("wiring '%s': a line needs two ports or more", whole); return -1; }
    return 0;
}

int sy_parse(const char *s, sy_wiring *w) {
    memset(w, 0, sizeof *w);
    size_t len = strlen(s);
    const char *colon = strchr(s, ':');
    int ok = colon && colon - s == 4 && len < 512;
    for (int c = 0; ok && c < 4; c++) {
        w->types[c] = (char)toupper((unsigned char)s[c]);
        ok = w->types[c] == 'A' || w->types[c] == 'B';
    }
    if (!ok) {
        ih_set_error("wiring '%.80s%s': expected TYPES:LINES, TYPES four of A, B (fl fr rl rr), LINES such as "
                     "fl1-rr3,fl3-rr1 (at most 511 characters)", s, len > 80 ? "..." : "");
        return -1;
    }
    int used[SY_NPORT] = { 0 };
    const char *p = colon + 1, *end = s + len;
    while (p < end && isspace((unsigned char)*p)) p++;
    while (p < end) { /* lines separated by ',' */
        const char *q = memchr(p, ',', (size_t)(end - p));
        if (!q) q = end;
        if (w->nline == SY_MAXLINE) { ih_set_error("wiring '%s': too many lines", s); return -1; }
        if (parse_line(s, p, q, w->types, used, &w->line[w->nline++]) != 0) return -1;
        if (q < end && q + 1 == end) { ih_set_error("wiring '%s': a ',' with no line after it", s); return -1; }
        p = q < end ? q + 1 : end;
    }
    normalise(w);
    return 0;
}

int sy_pipes(const sy_wiring *w) {
    int n = 0;
    for (int l = 0; l < w->nline; l++) n += w->line[l].n - 1;
    return n;
}

/* The layout's pipe length between corners a and b (the shipped designs' rule). */
static double pipe_length(int a, int b) {
    if (a / 2 == b / 2) return 2.5;     /* across an axle */
    if (a % 2 == b % 2) return 5.5;     /* along a side */
    return 6.0;                         /* diagonal */
}

/* Ports of a line, mirrored and sorted (a line as sy_mirror makes it). */
static void mirror_line(const sy_line *l, sy_line *m) {
    *m = *l;
    for (int i = 0; i < l->n; i++) m->port[i] = mirror_port(l->port[i]);
    for (int i = 1; i < m->n; i++) /* insertion sort: n <= 4 */
        for (int j = i; j > 0 && m->port[j - 1] > m->port[j]; j--) { int t = m->port[j]; m->port[j] = m->port[j - 1]; m->port[j - 1] = t; }
}

static int line_cmp(const sy_line *a, const sy_line *b) {
    if (a->n != b->n) return a->n - b->n;
    for (int i = 0; i < a->n; i++)
        if (a->port[i] != b->port[i]) return a->port[i] - b->port[i];
    return 0;
}

/* The shortest tree of pipes (i, j index l's ports) joining a line: every set of n - 1 of its
 * n (n - 1) / 2 possible pipes that connects all n ports; ties go to the first in the order of
 * the pipe list (lexicographic in port order). */
static int shortest_tree(const sy_line *l, int pipe[][2]) {
    int cand[6][2], nc = 0, best = -1;
    double best_len = 1e30;
    for (int i = 0; i < l->n; i++)
        for (int j = i + 1; j < l->n; j++) cand[nc][0] = i, cand[nc][1] = j, nc++;
    for (int mask = 0; mask < (1 << nc); mask++) {
        int k = 0, u[4] = { 0, 1, 2, 3 }, joined = 0;
        double len = 0;
        for (int e = 0; e < nc; e++) {
            if (!(mask >> e & 1)) continue;
            k++;
            len += pipe_length(sy_port_corner(l->port[cand[e][0]]), sy_port_corner(l->port[cand[e][1]]));
            int a = u[cand[e][0]], b = u[cand[e][1]];
            if (a != b) { joined++; for (int q = 0; q < 4; q++) if (u[q] == a) u[q] = b; }
        }
        if (k != l->n - 1 || joined != l->n - 1) continue;
        if (len < best_len - 1e-9) best = mask, best_len = len;
    }
    int k = 0;
    for (int e = 0; e < nc; e++)
        if (best >> e & 1) pipe[k][0] = l->port[cand[e][0]], pipe[k][1] = l->port[cand[e][1]], k++;
    return k;
}

/* The pipes that lay a line out, as ports. The layout commutes with the mirror, so that a wiring
 * and its mirror image are the mirrored suspension: a line that is its own mirror ({fl a, fr a,
 * rl b, rr b}, or two ports across an axle) is laid symmetrically (four ports: across the front
 * axle and along both sides); of a line and its mirror image, the one with the smaller port list
 * takes the shortest tree and the other the mirror of that tree. */
static int line_pipes(const sy_line *l, int pipe[][2]) {
    sy_line m;
    mirror_line(l, &m);
    int c = line_cmp(l, &m);
    if (c == 0 && l->n == 4) { /* ports sorted: fl, fr, rl, rr */
        pipe[0][0] = l->port[0], pipe[0][1] = l->port[1];
        pipe[1][0] = l->port[0], pipe[1][1] = l->port[2];
        pipe[2][0] = l->port[1], pipe[2][1] = l->port[3];
        return 3;
    }
    if (c <= 0) return shortest_tree(l, pipe);
    int k = shortest_tree(&m, pipe);
    for (int i = 0; i < k; i++) pipe[i][0] = mirror_port(pipe[i][0]), pipe[i][1] = mirror_port(pipe[i][1]);
    return k;
}

int sy_design(const sy_wiring *w, const def_suspension *t, def_suspension *d) {
    *d = *t;
    snprintf(d->name, sizeof d->name, "synth");
    d->npipe = 0;
    for (int c = 0; c < SY_NSTRUT; c++) d->strut[c].type = w->types[c] == 'A' ? IH_STRUT_A : IH_STRUT_B;
    for (int l = 0; l < w->nline; l++) {
        int pp[3][2], k = line_pipes(&w->line[l], pp);
        for (int i = 0; i < k; i++) {
            if (d->npipe == IH_MAX_PIPES) { ih_set_error("wiring: more than %d pipes", IH_MAX_PIPES); return -1; }
            ih_pipe_def *p = &d->pipe[d->npipe++];
            memset(p, 0, sizeof *p);
            int a = pp[i][0] < pp[i][1] ? pp[i][0] : pp[i][1], b = pp[i][0] < pp[i][1] ? pp[i][1] : pp[i][0];
            p->corner_a = sy_port_corner(a);
            p->port_a = sy_port_number(a);
            p->corner_b = sy_port_corner(b);
            p->port_b = sy_port_number(b);
            p->length_m = pipe_length(p->corner_a, p->corner_b);
            p->diameter_m = sy_port_gas(w->types, a) ? t->design.gas_pipe_d_m : t->design.oil_pipe_d_m;
        }
    }
    return 0;
}

static int port_index(int corner, int port) { return 3 * corner + (port == 1 ? 0 : port == 3 ? 1 : 2); }

int sy_from_suspension(const def_suspension *s, sy_wiring *w) {
    memset(w, 0, sizeof *w);
    for (int c = 0; c < SY_NSTRUT; c++) w->types[c] = s->strut[c].type == IH_STRUT_A ? 'A' : 'B';
    int parent[SY_NPORT];
    for (int p = 0; p < SY_NPORT; p++) parent[p] = p;
    for (int k = 0; k < s->npipe; k++) { /* pipes that share a port join one line */
        int a = port_index(s->pipe[k].corner_a, s->pipe[k].port_a), b = port_index(s->pipe[k].corner_b, s->pipe[k].port_b);
        while (parent[a] != a) a = parent[a];
        while (parent[b] != b) b = parent[b];
        parent[b] = a;
    }
    for (int r = 0; r < SY_NPORT; r++) {
        sy_line l = { 0, { 0 } };
        for (int p = 0; p < SY_NPORT; p++) {
            int q = p;
            while (parent[q] != q) q = parent[q];
            if (q != r) continue;
            if (l.n == 4) return -1;
            for (int i = 0; i < l.n; i++)
                if (sy_port_corner(l.port[i]) == sy_port_corner(p)) return -1;
            l.port[l.n++] = p;
        }
        if (l.n >= 2) w->line[w->nline++] = l;
    }
    normalise(w);
    return 0;
}
