/* Sparse LU with a static, fill-reducing elimination order for the small Newton matrices of
 * ihsim (m <= 64 unknowns; the ride model's 26 x 26 matrix has 157 nonzeros, 23 %).
 * Method: the pattern of the matrix (bit masks, one 64-bit word per row) is ordered by minimum
 * degree on its symmetrised graph and its fill is found by symbolic elimination (George and Liu,
 * Computer Solution of Large Sparse Positive Definite Systems, ch. 5); the numeric factorisation
 * then runs only over the filled pattern, without row interchanges, and accepts a pivot only if
 * it is at least SPLU_TAU times the largest entry below it in its column, all rows scaled to a
 * largest entry of 1 first (threshold pivoting on the row-equilibrated matrix, Duff, Erisman and
 * Reid, Direct Methods for Sparse Matrices, 2nd ed., sections 7.8 and 4.15): every multiplier of
 * the scaled matrix is then at most 1 / SPLU_TAU. Bounded multipliers still let entries grow
 * (Wilkinson's example), so each row of U is also checked against its row of the matrix and the
 * factorisation declines above a growth of SPLU_GROWTH (the backward error of LU is about the
 * growth times n times the rounding unit, Higham, Accuracy and Stability of Numerical
 * Algorithms, 2nd ed., section 9.3; ihsim's Newton matrices show growths of 8-11). The scaling
 * only enters the tests: the factors of the scaled matrix are those of the matrix, rows rescaled.
 * Invariants: the cached order and fill are those of the union of every pattern factored so far,
 * so an entry outside it triggers a new analysis, never a wrong factor; a rejected pivot or row
 * returns 1 and the caller factors with partial pivoting instead; the input matrix is never
 * modified. */
#pragma GCC optimize("O3")
#include "solver/splu.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define SPLU_TAU 0.01
#define SPLU_GROWTH 1.0e3

struct ih_splu {
    int m;
    uint64_t pat[SPLU_MAX];     /* analysed pattern (original indices), row masks */
    int order[SPLU_MAX];        /* elimination position k -> original index */
    int pos[SPLU_MAX];          /* original index -> position */
    int *lrow, *lptr;           /* per column k: rows i > k of L (positions) */
    int *ucol, *uptr;           /* per row k: columns j > k of U */
    int *urow, *uptr_c;         /* per column k: rows i < k of U (for the backward solve) */
    int *src, *dst, *erow, nnz; /* analysed entries: a[src] goes to w[dst], row position erow */
    double *w;                  /* the factors, dense m x m in elimination order, column-major */
    double *lval, *uval;        /* the same factors packed along lrow and urow, for the solves */
    int *fpos, nfill;           /* every position of the filled pattern in w (zeroed per factor) */
    uint64_t *omask;            /* per entry of a (column-major): ~sign bit outside pat, 0 inside */
    double dinv[SPLU_MAX];      /* 1 / U(k, k): the backward solve multiplies */
    int analysed;
};

ih_splu *splu_new(int m) {
    if (m < 1 || m > SPLU_MAX) return NULL;
    ih_splu *f = calloc(1, sizeof *f);
    size_t mm = (size_t)m * (size_t)m;
    if (!f) return NULL;
    f->m = m;
    f->w = malloc(3 * mm * sizeof *f->w);
    f->omask = malloc(mm * sizeof *f->omask);
    f->lrow = malloc((7 * mm + 3 * (size_t)(m + 1)) * sizeof *f->lrow);
    if (!f->w || !f->lrow || !f->omask) { splu_free(f); return NULL; }
    memset(f->w, 0, mm * sizeof *f->w); /* positions outside the filled pattern stay zero */
    f->lval = f->w + mm;
    f->uval = f->lval + mm;
    f->fpos = f->lrow + 6 * mm + 3 * (size_t)(m + 1);
    f->ucol = f->lrow + mm;
    f->urow = f->ucol + mm;
    f->src = f->urow + mm;
    f->dst = f->src + mm;
    f->erow = f->dst + mm;
    f->lptr = f->erow + mm;
    f->uptr = f->lptr + m + 1;
    f->uptr_c = f->uptr + m + 1;
    return f;
}

void splu_free(ih_splu *f) {
    if (!f) return;
    free(f->w);
    free(f->lrow);
    free(f->omask);
    free(f);
}

static int popcount64(uint64_t x) { return __builtin_popcountll(x); }

/* Minimum degree on the graph of pat + pat^T: eliminate the node with the fewest uneliminated
 * neighbours (lowest index on ties), joining its neighbours into a clique. */
static void min_degree(ih_splu *f) {
    int m = f->m;
    uint64_t g[SPLU_MAX], done = 0;
    for (int i = 0; i < m; i++) g[i] = f->pat[i];
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++)
            if (f->pat[i] >> j & 1) g[j] |= (uint64_t)1 << i;
    for (int i = 0; i < m; i++) g[i] &= ~((uint64_t)1 << i);
    for (int k = 0; k < m; k++) {
        int best = -1, bd = 1 << 30;
        for (int i = 0; i < m; i++)
            if (!(done >> i & 1) && popcount64(g[i] & ~done) < bd) { bd = popcount64(g[i] & ~done); best = i; }
        f->order[k] = best;
        f->pos[best] = k;
        done |= (uint64_t)1 << best;
        uint64_t nb = g[best] & ~done;
        for (int j = 0; j < m; j++)
            if (nb >> j & 1) g[j] |= nb & ~((uint64_t)1 << j);
    }
}

/* The pattern in elimination positions, filled by symbolic elimination: row i takes row k's
 * columns beyond k wherever L(i, k) is nonzero (k ascending, so row k is final when used). */
static void symbolic_fill(const ih_splu *f, uint64_t *q) {
    int m = f->m;
    for (int r = 0; r < m; r++) {
        uint64_t row = f->pat[f->order[r]], mask = (uint64_t)1 << r;
        for (int c = 0; c < m; c++)
            if (row >> f->order[c] & 1) mask |= (uint64_t)1 << c;
        q[r] = mask;
    }
    for (int k = 0; k < m; k++) {
        uint64_t beyond = k + 1 < 64 ? ~(((uint64_t)2 << k) - 1) : 0;
        for (int i = k + 1; i < m; i++)
            if (q[i] >> k & 1) q[i] |= q[k] & beyond;
    }
}

/* Index lists of the filled pattern q: L by columns, U by rows and by columns, every position. */
static void fill_lists(ih_splu *f, const uint64_t *q) {
    int m = f->m, nl = 0, nu = 0, nc = 0;
    for (int k = 0; k < m; k++) {
        f->lptr[k] = nl;
        f->uptr[k] = nu;
        f->uptr_c[k] = nc;
        for (int i = k + 1; i < m; i++)
            if (q[i] >> k & 1) f->lrow[nl++] = i;
        for (int j = k + 1; j < m; j++)
            if (q[k] >> j & 1) f->ucol[nu++] = j;
        for (int i = 0; i < k; i++)
            if (q[i] >> k & 1) f->urow[nc++] = i;
    }
    f->lptr[m] = nl;
    f->uptr[m] = nu;
    f->uptr_c[m] = nc;
    f->nfill = 0;
    for (int j = 0; j < m; j++)
        for (int i = 0; i < m; i++)
            if (q[i] >> j & 1) f->fpos[f->nfill++] = i + j * m;
}

/* Order, fill and lists for the current pattern, the scatter map from the matrix and the mask of
 * positions outside the pattern. */
static void analyse(ih_splu *f) {
    int m = f->m;
    uint64_t q[SPLU_MAX];
    min_degree(f);
    symbolic_fill(f, q);
    fill_lists(f, q);
    memset(f->w, 0, (size_t)m * (size_t)m * sizeof *f->w); /* the new pattern's complement is zero */
    f->nnz = 0;
    for (int j = 0; j < m; j++)
        for (int i = 0; i < m; i++) {
            int in = f->pat[i] >> j & 1;
            f->omask[i + j * m] = in ? 0 : ~((uint64_t)1 << 63);
            if (!in) continue;
            f->src[f->nnz] = i + j * m;
            f->erow[f->nnz] = f->pos[i];
            f->dst[f->nnz++] = f->pos[i] + f->pos[j] * m;
        }
    f->analysed = 1;
}

/* Any nonzero of a outside the analysed pattern? Branch-free over the bit patterns: omask keeps
 * all but the sign bit outside the pattern, so -0.0 counts as zero (as 0.0 != 0.0 is false). */
static int outside_pattern(const ih_splu *f, const double *a) {
    size_t mm = (size_t)f->m * (size_t)f->m;
    uint64_t any = 0;
    for (size_t k = 0; k < mm; k++) {
        uint64_t b;
        memcpy(&b, &a[k], sizeof b);
        any |= b & f->omask[k];
    }
    return any != 0;
}

/* 1 if a has a nonzero outside the analysed pattern (and adds it), else 0. */
static int pattern_grew(ih_splu *f, const double *a) {
    int m = f->m, grew = !f->analysed;
    if (f->analysed && !outside_pattern(f, a)) return 0;
    for (int j = 0; j < m; j++) {
        const double *col = a + (size_t)j * (size_t)m;
        uint64_t bit = (uint64_t)1 << j;
        for (int i = 0; i < m; i++)
            if (col[i] != 0.0 && !(f->pat[i] & bit)) { f->pat[i] |= bit; grew = 1; }
    }
    if (!f->analysed)
        for (int i = 0; i < m; i++) f->pat[i] |= (uint64_t)1 << i; /* the diagonal is always a pivot */
    return grew;
}

/* Copy a into the filled pattern of w (zeros elsewhere in it) and the reciprocal of each row's
 * largest magnitude into rs; 1 for a zero row. */
static int load(ih_splu *f, const double *a, double *rs) {
    double *w = f->w;
    for (int e = 0; e < f->nfill; e++) w[f->fpos[e]] = 0.0;
    for (int r = 0; r < f->m; r++) rs[r] = 0.0;
    for (int e = 0; e < f->nnz; e++) {
        double v = a[f->src[e]], av = fabs(v);
        w[f->dst[e]] = v;
        if (av > rs[f->erow[e]]) rs[f->erow[e]] = av;
    }
    for (int r = 0; r < f->m; r++) { /* the tests run on the row-equilibrated matrix: units cancel */
        if (!(rs[r] > 0.0)) return 1; /* a zero row: singular */
        rs[r] = 1.0 / rs[r];
    }
    return 0;
}

/* Elimination step k over the filled pattern: the threshold test of the pivot, the multipliers,
 * the update of the trailing columns and the growth test of row k of U; 1 to decline. */
static int eliminate(ih_splu *f, int k, const double *rs) {
    size_t m = (size_t)f->m;
    double *ck = f->w + (size_t)k * m, piv = ck[k], big = 0.0, ubig = fabs(piv);
    const int *lr = f->lrow + f->lptr[k], *uc = f->ucol + f->uptr[k];
    int nl = f->lptr[k + 1] - f->lptr[k], nu = f->uptr[k + 1] - f->uptr[k];
    for (int t = 0; t < nl; t++) {
        double v = fabs(ck[lr[t]]) * rs[lr[t]];
        if (v > big) big = v;
    }
    double apiv = fabs(piv) * rs[k];
    if (!(apiv > 0.0) || apiv < SPLU_TAU * big) return 1;
    double inv = f->dinv[k] = 1.0 / piv;
    for (int t = 0; t < nl; t++) ck[lr[t]] *= inv;
    for (int s = 0; s < nu; s++) {
        double *cj = f->w + (size_t)uc[s] * m, g = cj[k];
        if (fabs(g) > ubig) ubig = fabs(g);
        for (int t = 0; t < nl; t++) cj[lr[t]] -= ck[lr[t]] * g;
    }
    return !(ubig * rs[k] <= SPLU_GROWTH); /* row k of U grew past SPLU_GROWTH times its row of A */
}

int splu_factor(ih_splu *f, const double *a) {
    int m = f->m;
    double rs[SPLU_MAX];
    if (pattern_grew(f, a)) analyse(f);
    if (load(f, a, rs) != 0) return 1;
    for (int k = 0; k < m; k++)
        if (eliminate(f, k, rs) != 0) return 1;
    for (int k = 0; k < m; k++) { /* pack L by columns and U by columns for the solves */
        const double *ck = f->w + (size_t)k * (size_t)m;
        for (int t = f->lptr[k]; t < f->lptr[k + 1]; t++) f->lval[t] = ck[f->lrow[t]];
        for (int t = f->uptr_c[k]; t < f->uptr_c[k + 1]; t++) f->uval[t] = ck[f->urow[t]];
    }
    return 0;
}

void splu_solve(const ih_splu *f, double *x) {
    int m = f->m;
    double z[SPLU_MAX];
    for (int k = 0; k < m; k++) z[k] = x[f->order[k]];
    const double *lv = f->lval, *uv = f->uval;
    const int *lr = f->lrow, *ur = f->urow;
    for (int k = 0; k < m; k++) { /* L z = P b, unit diagonal */
        double zk = z[k];
        for (int t = f->lptr[k], e = f->lptr[k + 1]; t < e; t++) z[lr[t]] -= lv[t] * zk;
    }
    for (int k = m - 1; k >= 0; k--) { /* U x = z, by columns */
        double zk = z[k] *= f->dinv[k];
        for (int t = f->uptr_c[k], e = f->uptr_c[k + 1]; t < e; t++) z[ur[t]] -= uv[t] * zk;
    }
    for (int k = 0; k < m; k++) x[f->order[k]] = z[k];
}
