/* Direct linear solver for CVODE's Newton systems (I - gamma J) x = b.
 * First choice, the sparse LU of splu.c on the full matrix: the Jacobians of ihsim's models are
 * 20-30 % nonzero, and its fill-reducing order eliminates the kinematic rows x' = v where that
 * pays. If it declines (a pivot fails its threshold test, a row of U grows past its bound, or
 * n > SPLU_MAX), dense LU with partial
 * pivoting, with the kinematic rows eliminated first: a mechanical model has x' = v for its
 * positions, so I - gamma J has rows e_x - gamma e_v: each gives x = b_x + gamma v, and
 * substituting it leaves a system without the positions (26 -> 19 unknowns for the ride model,
 * 43 -> 35 for handling), about 2.5x cheaper to factor.
 * Invariants: the reduction is used only when every declared row is exactly of that form in the
 * matrix CVODE built (checked at each setup), otherwise the full matrix is factored, so the
 * solution is that of the full system on every path; the dense setup factors in place (CVODE
 * rebuilds I - gamma J before every setup), keeping the row permutation; a zero pivot is a
 * recoverable failure (CVODE retries with a smaller step). Column-major storage as SUNDIALS'
 * dense matrix has it, inner loops contiguous so the compiler vectorises them. */
#pragma GCC optimize("O3") /* vectorise the inner loops of the factorisation and the solves */
#include "solver/lu.h"

#include "solver/splu.h"

#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <sunmatrix/sunmatrix_dense.h>

typedef struct lu_content {
    sunindextype n, m;    /* full size; size of the reduced system (n - npair) */
    int npair;            /* eliminated rows: x_k' = v_k (positions whose rate is a velocity state) */
    int *px, *pv;         /* per pair: the position row and its velocity column */
    int *keep;            /* the m indices that stay, in order */
    int *pair_of_v;       /* full index -> pair whose velocity it is, or -1 */
    double *g;            /* per pair: -A[x_k, v_k], that is gamma */
    double *ar, *bx, *w;  /* reduced matrix (m x m), A[keep, x_k] (m x npair), work (m) */
    sunindextype *piv;
    int condensed;        /* the last setup factored the reduced system */
    ih_splu *sp;          /* sparse factoriser of the full system (NULL above SPLU_MAX unknowns) */
    int sparse;           /* the last setup's factors are the sparse ones */
    int last;
} lu_content;

static SUNLinearSolver_Type lu_type(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_DIRECT; }
static SUNLinearSolver_ID lu_id(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_CUSTOM; }
static int lu_init(SUNLinearSolver S) { ((lu_content *)S->content)->last = 0; return SUNLS_SUCCESS; }
static sunindextype lu_lastflag(SUNLinearSolver S) { return ((lu_content *)S->content)->last; }

/* In-place LU with partial pivoting of the n x n column-major a; 0, or k + 1 at a zero pivot. */
static int factor(double *a, sunindextype n, sunindextype *piv) {
    for (sunindextype k = 0; k < n; k++) {
        double *ck = a + k * n, big = fabs(ck[k]);
        sunindextype p = k;
        for (sunindextype i = k + 1; i < n; i++)
            if (fabs(ck[i]) > big) { big = fabs(ck[i]); p = i; }
        piv[k] = p;
        if (big == 0.0) return (int)k + 1;
        if (p != k)
            for (sunindextype j = 0; j < n; j++) { double t = a[k + j * n]; a[k + j * n] = a[p + j * n]; a[p + j * n] = t; }
        double inv = 1.0 / ck[k];
        for (sunindextype i = k + 1; i < n; i++) ck[i] *= inv;
        for (sunindextype j = k + 1; j < n; j++) {
            double *cj = a + j * n, f = cj[k];
            if (f == 0.0) continue;
            for (sunindextype i = k + 1; i < n; i++) cj[i] -= f * ck[i];
        }
    }
    return 0;
}

/* x := A^-1 x with the factors of factor(). */
static void backsolve(const double *a, sunindextype n, const sunindextype *piv, double *x) {
    for (sunindextype k = 0; k < n; k++) { /* P b: the interchanges moved whole rows, L included */
        sunindextype p = piv[k];
        if (p != k) { double t = x[k]; x[k] = x[p]; x[p] = t; }
    }
    for (sunindextype k = 0; k < n; k++) { /* L y = P b */
        double f = x[k];
        const double *ck = a + k * n;
        for (sunindextype i = k + 1; i < n; i++) x[i] -= f * ck[i];
    }
    for (sunindextype k = n - 1; k >= 0; k--) { /* U x = y, column-oriented */
        const double *ck = a + k * n;
        x[k] /= ck[k];
        double f = x[k];
        for (sunindextype i = 0; i < k; i++) x[i] -= f * ck[i];
    }
}

/* Row x_k of A = I - gamma J must be e_x - gamma e_v exactly (J's row is the unit row of v_k):
 * then the reduction is exact. Any other row content and the full system is factored instead. */
static int rows_are_kinematic(lu_content *c, const double *a) {
    sunindextype n = c->n;
    for (int k = 0; k < c->npair; k++) {
        int x = c->px[k], v = c->pv[k];
        for (sunindextype j = 0; j < n; j++) {
            double e = a[x + j * n];
            if (j == v) continue;
            if (e != (j == x ? 1.0 : 0.0)) return 0;
        }
        c->g[k] = -a[x + (sunindextype)v * n];
        if (!(c->g[k] > 0.0)) return 0;
    }
    return 1;
}

/* Eliminate x_k = b_x + g_k v_k: the kept rows see A[keep, keep] plus g_k A[keep, x_k] on the
 * column of v_k; A[keep, x_k] is kept for the right-hand side. */
static void reduce(lu_content *c, const double *a) {
    sunindextype n = c->n, m = c->m;
    for (sunindextype j = 0; j < m; j++) {
        const double *col = a + (sunindextype)c->keep[j] * n;
        double *r = c->ar + j * m;
        for (sunindextype i = 0; i < m; i++) r[i] = col[c->keep[i]];
        int k = c->pair_of_v[c->keep[j]];
        if (k < 0) continue;
        const double *cx = a + (sunindextype)c->px[k] * n;
        for (sunindextype i = 0; i < m; i++) r[i] += c->g[k] * cx[c->keep[i]];
    }
    for (int k = 0; k < c->npair; k++) {
        const double *cx = a + (sunindextype)c->px[k] * n;
        for (sunindextype i = 0; i < m; i++) c->bx[i + k * m] = cx[c->keep[i]];
    }
}

/* Sparse LU of the full matrix first (solver/splu.c); if it declines, partial pivoting on the
 * condensed or the full matrix. */
static int lu_setup(SUNLinearSolver S, SUNMatrix A) {
    lu_content *c = S->content;
    double *a = SM_DATA_D(A); /* a[i + j n] */
    c->sparse = c->sp && splu_factor(c->sp, a) == 0;
    if (c->sparse) { /* its ordering eliminates the kinematic rows as reduce() would, where that pays */
        c->last = 0;
        return SUNLS_SUCCESS;
    }
    /* a pivot failed the sparse factoriser's test, or n is above SPLU_MAX */
    c->condensed = c->npair > 0 && rows_are_kinematic(c, a);
    if (c->condensed) reduce(c, a);
    c->last = c->condensed ? factor(c->ar, c->m, c->piv) : factor(a, c->n, c->piv);
    return c->last ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

static int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double tol) {
    (void)tol;
    lu_content *c = S->content;
    sunindextype n = c->n, m = c->m;
    double *xv = N_VGetArrayPointer(x);
    const double *bv = N_VGetArrayPointer(b);
    c->last = 0;
    if (c->sparse || !c->condensed) {
        if (xv != bv)
            for (sunindextype i = 0; i < n; i++) xv[i] = bv[i];
        if (c->sparse) splu_solve(c->sp, xv);
        else backsolve(SM_DATA_D(A), n, c->piv, xv);
        return SUNLS_SUCCESS;
    }
    for (sunindextype i = 0; i < m; i++) c->w[i] = bv[c->keep[i]];
    for (int k = 0; k < c->npair; k++) {
        double bxk = bv[c->px[k]];
        const double *col = c->bx + k * m;
        for (sunindextype i = 0; i < m; i++) c->w[i] -= col[i] * bxk;
    }
    backsolve(c->ar, m, c->piv, c->w);
    for (sunindextype i = 0; i < m; i++) xv[c->keep[i]] = c->w[i]; /* b's kept entries are no longer needed */
    for (int k = 0; k < c->npair; k++) xv[c->px[k]] = bv[c->px[k]] + c->g[k] * xv[c->pv[k]];
    return SUNLS_SUCCESS;
}

int ih_lu_last_sparse(SUNLinearSolver S) { return ((const lu_content *)S->content)->sparse; }

static int lu_free(SUNLinearSolver S) {
    if (!S) return SUNLS_SUCCESS;
    lu_content *c = S->content;
    if (c) {
        splu_free(c->sp);
        free(c->piv);
        free(c->px);
        free(c->ar);
        free(c);
    }
    S->content = NULL;
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

/* Index arrays (px, pv, keep, pair_of_v in one block) and the reduced system's storage. */
static int alloc_pairs(lu_content *c, int npair, const int *px, const int *pv) {
    sunindextype n = c->n, m = n - npair;
    c->px = malloc((size_t)(2 * npair + 2 * n) * sizeof *c->px);
    c->ar = malloc((size_t)(m * m + m * npair + m + npair) * sizeof *c->ar);
    if (!c->px || !c->ar) return -1;
    c->pv = c->px + npair;
    c->keep = c->pv + npair;
    c->pair_of_v = c->keep + n;
    c->bx = c->ar + m * m;
    c->w = c->bx + m * npair;
    c->g = c->w + m;
    for (sunindextype i = 0; i < n; i++) c->pair_of_v[i] = -1;
    int *is_x = c->keep; /* scratch before keep is filled */
    for (sunindextype i = 0; i < n; i++) is_x[i] = 0;
    for (int k = 0; k < npair; k++) {
        if (px[k] < 0 || px[k] >= n || pv[k] < 0 || pv[k] >= n || is_x[px[k]] || c->pair_of_v[pv[k]] >= 0)
            return -1; /* out of range, a position declared twice, or a velocity shared by two pairs */
        c->px[k] = px[k];
        c->pv[k] = pv[k];
        is_x[px[k]] = 1;
        c->pair_of_v[pv[k]] = k;
    }
    for (int k = 0; k < npair; k++)
        if (is_x[pv[k]]) return -1; /* a velocity that is itself eliminated */
    sunindextype j = 0;
    for (sunindextype i = 0; i < n; i++)
        if (!is_x[i]) c->keep[j++] = (int)i; /* j <= i, so keep[j] never overwrites an unread is_x[i] */
    c->m = m;
    c->npair = npair;
    return 0;
}

SUNLinearSolver ih_lu_solver(sunindextype n, int npair, const int *px, const int *pv, int sparse, SUNContext ctx) {
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    lu_content *c = calloc(1, sizeof *c);
    if (!S || !c) { free(c); SUNLinSolFreeEmpty(S); return NULL; }
    c->n = c->m = n;
    c->piv = malloc((size_t)n * sizeof *c->piv);
    if (!c->piv || (npair > 0 && alloc_pairs(c, npair, px, pv) != 0)) {
        free(c->piv);
        free(c->px);
        free(c->ar);
        free(c);
        SUNLinSolFreeEmpty(S);
        return NULL;
    }
    c->sp = sparse ? splu_new((int)n) : NULL; /* NULL above SPLU_MAX unknowns: dense LU only */
    S->content = c;
    S->ops->gettype = lu_type;
    S->ops->getid = lu_id;
    S->ops->initialize = lu_init;
    S->ops->setup = lu_setup;
    S->ops->solve = lu_solve;
    S->ops->lastflag = lu_lastflag;
    S->ops->free = lu_free;
    return S;
}
