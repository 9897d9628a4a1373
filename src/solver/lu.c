/* Dense LU linear solver for CVODE.
 * Invariants: setup factors the matrix in place (CVODE rebuilds I - gamma J before every setup),
 * keeping the row permutation; solve applies it and the two triangular solves; a zero pivot is
 * reported as a recoverable failure (CVODE then retries with a smaller step). Column-major storage
 * as SUNDIALS' dense matrix has it, inner loops contiguous so the compiler vectorises them. */
#pragma GCC optimize("O3") /* vectorise the inner loops of the factorisation and the solves */
#include "solver/lu.h"

#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <sunmatrix/sunmatrix_dense.h>

typedef struct lu_content { sunindextype n; sunindextype *piv; int last; } lu_content;

static SUNLinearSolver_Type lu_type(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_DIRECT; }
static SUNLinearSolver_ID lu_id(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_CUSTOM; }
static int lu_init(SUNLinearSolver S) { ((lu_content *)S->content)->last = 0; return SUNLS_SUCCESS; }
static sunindextype lu_lastflag(SUNLinearSolver S) { return ((lu_content *)S->content)->last; }

static int lu_setup(SUNLinearSolver S, SUNMatrix A) {
    lu_content *c = S->content;
    sunindextype n = c->n;
    double *a = SM_DATA_D(A); /* a[i + j n] */
    for (sunindextype k = 0; k < n; k++) {
        double *ck = a + k * n, big = fabs(ck[k]);
        sunindextype p = k;
        for (sunindextype i = k + 1; i < n; i++)
            if (fabs(ck[i]) > big) { big = fabs(ck[i]); p = i; }
        c->piv[k] = p;
        if (big == 0.0) { c->last = (int)k + 1; return SUNLS_LUFACT_FAIL; }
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
    c->last = 0;
    return SUNLS_SUCCESS;
}

static int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double tol) {
    (void)tol;
    lu_content *c = S->content;
    sunindextype n = c->n;
    const double *a = SM_DATA_D(A);
    double *xv = N_VGetArrayPointer(x);
    const double *bv = N_VGetArrayPointer(b);
    if (xv != bv)
        for (sunindextype i = 0; i < n; i++) xv[i] = bv[i];
    for (sunindextype k = 0; k < n; k++) { /* P b: the interchanges moved whole rows, L included */
        sunindextype p = c->piv[k];
        if (p != k) { double t = xv[k]; xv[k] = xv[p]; xv[p] = t; }
    }
    for (sunindextype k = 0; k < n; k++) { /* L y = P b */
        double f = xv[k];
        const double *ck = a + k * n;
        for (sunindextype i = k + 1; i < n; i++) xv[i] -= f * ck[i];
    }
    for (sunindextype k = n - 1; k >= 0; k--) { /* U x = y, column-oriented */
        const double *ck = a + k * n;
        xv[k] /= ck[k];
        double f = xv[k];
        for (sunindextype i = 0; i < k; i++) xv[i] -= f * ck[i];
    }
    c->last = 0;
    return SUNLS_SUCCESS;
}

static int lu_free(SUNLinearSolver S) {
    if (!S) return SUNLS_SUCCESS;
    lu_content *c = S->content;
    if (c) { free(c->piv); free(c); }
    S->content = NULL;
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

SUNLinearSolver ih_lu_solver(sunindextype n, SUNContext ctx) {
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    lu_content *c = calloc(1, sizeof *c);
    if (!S || !c) { free(c); SUNLinSolFreeEmpty(S); return NULL; }
    c->n = n;
    c->piv = malloc((size_t)n * sizeof *c->piv);
    if (!c->piv) { free(c); SUNLinSolFreeEmpty(S); return NULL; }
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
