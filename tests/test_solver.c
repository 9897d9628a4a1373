/* The solver's own kernels against SUNDIALS' reference implementations: the compiled vector and
 * dense-matrix operations against the library's serial vector and dense matrix, and the LU with
 * the kinematic rows eliminated against SUNDIALS' dense LU solver (SUNLinSol_Dense). */
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "harness.h"
#include "solver/fastops.h"
#include "solver/lu.h"
#include "solver/splu.h"

static unsigned long long rng = 88172645463325252ULL;
static double urand(void) { /* xorshift64, uniform in [-1, 1) */
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 4503599627370496.0 - 1.0;
}

static void fill(N_Vector v) {
    double *d = N_VGetArrayPointer(v);
    for (sunindextype i = 0; i < N_VGetLength(v); i++) d[i] = urand() + (urand() > 0.9 ? 0.0 : 0.5);
}

/* max |a - b| relative to max |b| */
static double vdiff(N_Vector a, N_Vector b) {
    double m = 0, s = 0, *x = N_VGetArrayPointer(a), *y = N_VGetArrayPointer(b);
    for (sunindextype i = 0; i < N_VGetLength(a); i++) {
        m = fmax(m, fabs(x[i] - y[i]));
        s = fmax(s, fabs(y[i]));
    }
    return s > 0 ? m / s : m;
}

/* Every replaced vector operation gives what the library's serial vector gives (n = 29). */
void test_fast_vector_ops(void) {
    SUNContext ctx;
    CHECK(SUNContext_Create(NULL, &ctx) == 0);
    const sunindextype n = 29;
    N_Vector r[4], f[4];
    for (int k = 0; k < 4; k++) {
        r[k] = N_VNew_Serial(n, ctx);
        fill(r[k]);
        f[k] = N_VClone(r[k]);
        N_VScale(1.0, r[k], f[k]); /* same contents */
        ih_nvec_fast(f[k]);
    }
    N_Vector fc = N_VClone(f[0]); /* a clone carries the fast operations */
    CHECK(fc->ops->nvlinearsum == f[0]->ops->nvlinearsum && fc->ops->nvlinearsum != r[0]->ops->nvlinearsum);
    N_VLinearSum(0.7, r[0], -1.3, r[1], r[2]);
    N_VLinearSum(0.7, f[0], -1.3, f[1], f[2]);
    CHECK(vdiff(f[2], r[2]) < 1e-15);
    N_VProd(r[0], r[1], r[3]);
    N_VProd(f[0], f[1], f[3]);
    CHECK(vdiff(f[3], r[3]) < 1e-15);
    N_VDiv(r[0], r[1], r[3]);
    N_VDiv(f[0], f[1], f[3]);
    CHECK(vdiff(f[3], r[3]) < 1e-15);
    N_VAbs(r[1], r[3]);
    N_VAbs(f[1], f[3]);
    CHECK(vdiff(f[3], r[3]) == 0.0);
    CHECK_NEAR(N_VWrmsNorm(f[0], f[1]), N_VWrmsNorm(r[0], r[1]), 1e-15);
    CHECK_NEAR(N_VMaxNorm(f[0]), N_VMaxNorm(r[0]), 0.0);
    CHECK_NEAR(N_VMin(f[0]), N_VMin(r[0]), 0.0);
    CHECK_NEAR(N_VDotProd(f[0], f[1]), N_VDotProd(r[0], r[1]), 1e-14);
    N_VCompare(0.5, r[0], r[3]);
    N_VCompare(0.5, f[0], f[3]);
    CHECK(vdiff(f[3], r[3]) == 0.0);
    CHECK(N_VInvTest(f[0], f[3]) == N_VInvTest(r[0], r[3]) && vdiff(f[3], r[3]) < 1e-15);
    double c[3] = { 0.3, -2.0, 1.5 };
    N_VLinearCombination(3, c, r, r[3]);
    N_VLinearCombination(3, c, f, f[3]);
    CHECK(vdiff(f[3], r[3]) < 1e-14);
    N_Vector ry[2] = { r[1], r[2] }, rz[2] = { r[3], r[3] }, fy[2] = { f[1], f[2] }, fz[2] = { f[3], f[3] };
    N_VScaleAddMulti(1, c, r[0], ry, rz);
    N_VScaleAddMulti(1, c, f[0], fy, fz);
    CHECK(vdiff(f[3], r[3]) < 1e-15);
    N_VDestroy(fc);
    for (int k = 0; k < 4; k++) {
        N_VDestroy(r[k]);
        N_VDestroy(f[k]);
    }
    SUNContext_Free(&ctx);
}

/* Newton-matrix shape of the ride model: I - gamma J with rows x_k' = v_k for the first npair states. */
static void newton_matrix(SUNMatrix A, sunindextype n, int npair, double gamma) {
    double *a = SM_DATA_D(A);
    for (sunindextype j = 0; j < n; j++)
        for (sunindextype i = 0; i < n; i++) a[i + j * n] = (i == j ? 1.0 : 0.0) - gamma * (i < npair ? 0.0 : urand());
    for (int k = 0; k < npair; k++) a[k + (sunindextype)(npair + k) * n] = -gamma; /* J[x_k, v_k] = 1 */
}

/* The LU with the kinematic rows eliminated solves what SUNDIALS' dense LU solves (to rounding), also
 * in place, falls back to the full factorisation when a declared row is not kinematic, and refuses
 * inconsistent pairs. */
void test_condensed_lu(void) {
    SUNContext ctx;
    CHECK(SUNContext_Create(NULL, &ctx) == 0);
    const sunindextype n = 26;
    const int npair = 7;
    int px[7], pv[7];
    for (int k = 0; k < npair; k++) { px[k] = k; pv[k] = npair + k; }
    for (int variant = 0; variant < 2; variant++) {
        SUNMatrix A = SUNDenseMatrix(n, n, ctx), B = SUNDenseMatrix(n, n, ctx);
        newton_matrix(A, n, npair, 0.05);
        if (variant == 1) SM_ELEMENT_D(A, 2, 20) = 0.25; /* row 2 is no longer kinematic */
        SUNMatCopy(A, B);
        N_Vector b = N_VNew_Serial(n, ctx), x = N_VClone(b), xr = N_VClone(b), xi = N_VClone(b);
        fill(b);
        SUNLinearSolver ours = ih_lu_solver(n, npair, px, pv, 0, ctx), ref = SUNLinSol_Dense(b, B, ctx);
        CHECK(ours != NULL && ref != NULL);
        CHECK(SUNLinSolSetup(ours, A) == 0 && SUNLinSolSetup(ref, B) == 0);
        CHECK(SUNLinSolSolve(ours, A, x, b, 0.0) == 0 && SUNLinSolSolve(ref, B, xr, b, 0.0) == 0);
        CHECK_MSG(vdiff(x, xr) < 1e-12, "variant %d: %g", variant, vdiff(x, xr));
        N_VScale(1.0, b, xi);
        CHECK(SUNLinSolSolve(ours, A, xi, xi, 0.0) == 0); /* x and b the same vector (allowed by the API) */
        CHECK(vdiff(xi, xr) < 1e-12);
        SUNLinSolFree(ours);
        SUNLinSolFree(ref);
        N_VDestroy(b);
        N_VDestroy(x);
        N_VDestroy(xr);
        N_VDestroy(xi);
        SUNMatDestroy(A);
        SUNMatDestroy(B);
    }
    int bad_px[2] = { 3, 3 }, bad_pv[2] = { 10, 11 }; /* a position row declared twice */
    CHECK(ih_lu_solver(n, 2, bad_px, bad_pv, 0, ctx) == NULL);
    int two_px[2] = { 3, 4 }, two_pv[2] = { 10, 10 }; /* one velocity for two positions */
    CHECK(ih_lu_solver(n, 2, two_px, two_pv, 0, ctx) == NULL);
    SUNContext_Free(&ctx);
}

/* The compiled dense copy / scale-add-identity match the library's, and a clone keeps them. */
void test_fast_dense_ops(void) {
    SUNContext ctx;
    CHECK(SUNContext_Create(NULL, &ctx) == 0);
    SUNMatrix A = SUNDenseMatrix(9, 9, ctx), R = SUNDenseMatrix(9, 9, ctx);
    for (sunindextype i = 0; i < 81; i++) SM_DATA_D(A)[i] = SM_DATA_D(R)[i] = urand();
    ih_dense_fast(A);
    SUNMatrix C = SUNMatClone(A);
    CHECK(C->ops->scaleaddi == A->ops->scaleaddi && C->ops->scaleaddi != R->ops->scaleaddi);
    SUNMatScaleAddI(-0.3, A);
    SUNMatScaleAddI(-0.3, R);
    double d = 0;
    for (sunindextype i = 0; i < 81; i++) d = fmax(d, fabs(SM_DATA_D(A)[i] - SM_DATA_D(R)[i]));
    CHECK(d == 0.0);
    SUNMatCopy(A, C);
    for (sunindextype i = 0; i < 81; i++) d = fmax(d, fabs(SM_DATA_D(C)[i] - SM_DATA_D(R)[i]));
    CHECK(d == 0.0);
    SUNMatDestroy(A);
    SUNMatDestroy(R);
    SUNMatDestroy(C);
    SUNContext_Free(&ctx);
}

/* ih_lu_solver (sparse first) against SUNLinSol_Dense on a with a random right-hand side. */
static double solve_both(const double *a, int n, int *used_sparse) {
    double b[64];
    for (int i = 0; i < n; i++) b[i] = urand() + 0.5;
    return th_lu_vs_dense(a, n, b, used_sparse);
}

/* A sparse matrix of ihsim's shape: kinematic rows x - gamma v, mass rows and a banded pressure
 * block, its entries spread over 13 decades as the Newton matrices' are. */
static void arrow_matrix(double *a, int n) {
    memset(a, 0, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < n; i++) a[i + i * n] = 1.0 + fabs(urand());
    for (int k = 0; k < 7; k++) a[k + (7 + k) * n] = -1e-3;
    for (int i = 14; i < n; i++) {
        int k = (i - 14) % 7;
        a[i + i * n] = 1e4 * (1.0 + fabs(urand()));
        a[i + (7 + k) * n] = 1e7 * urand();  /* volume rate */
        a[(7 + k) + i * n] = 1e-6 * urand(); /* strut force */
        if (i + 1 < n) a[i + (i + 1) * n] = a[(i + 1) + i * n] = -3e3 * fabs(urand());
    }
}

/* x := A^-1 b by the sparse factors f; max relative difference from SUNLinSol_Dense's solution. */
static double splu_vs_dense(SUNContext ctx, ih_splu *f, const double *a, int n) {
    double x[64], b[64], xr[64];
    for (int i = 0; i < n; i++) x[i] = b[i] = urand();
    splu_solve(f, x);
    SUNMatrix B = SUNDenseMatrix(n, n, ctx);
    memcpy(SM_DATA_D(B), a, sizeof(double) * (size_t)(n * n));
    N_Vector vb = N_VNew_Serial(n, ctx), vx = N_VClone(vb);
    memcpy(N_VGetArrayPointer(vb), b, sizeof(double) * (size_t)n);
    SUNLinearSolver ref = SUNLinSol_Dense(vb, B, ctx);
    SUNLinSolSetup(ref, B);
    SUNLinSolSolve(ref, B, vx, vb, 0.0);
    memcpy(xr, N_VGetArrayPointer(vx), sizeof(double) * (size_t)n);
    double m = 0, e = 0;
    for (int i = 0; i < n; i++) {
        m = fmax(m, fabs(xr[i]));
        e = fmax(e, fabs(x[i] - xr[i]));
    }
    SUNLinSolFree(ref);
    N_VDestroy(vb);
    N_VDestroy(vx);
    SUNMatDestroy(B);
    return e / m;
}

/* The sparse LU against SUNDIALS' dense LU: on ihsim-shaped matrices, on one factoriser through
 * a pattern that grows between factorisations (new entries and fill), and on matrices it must
 * decline: no diagonal pivot at all, a pivot below the threshold, and Wilkinson's growth matrix
 * (its multipliers pass the threshold, its U grows as 100^k). ih_lu_solver then solves them with
 * the dense LU, and it does use the sparse factors when they are accepted. */
void test_sparse_lu(void) {
    SUNContext ctx;
    CHECK(SUNContext_Create(NULL, &ctx) == 0);
    enum { N = 26 };
    double a[N * N];
    int sp = -1;
    arrow_matrix(a, N);
    CHECK_MSG(solve_both(a, N, &sp) < 1e-12 && sp == 1, "arrow: sparse used %d", sp);
    ih_splu *f = splu_new(N);
    CHECK(f && splu_factor(f, a) == 0);
    CHECK(f && splu_vs_dense(ctx, f, a, N) < 1e-12);
    for (int j = 15; j < N; j += 3) a[3 + j * N] = 0.5 * urand(), a[j + 4 * N] = 2e6 * urand(); /* new entries */
    CHECK(f && splu_factor(f, a) == 0); /* the same factoriser: it must see the new pattern */
    double e = f ? splu_vs_dense(ctx, f, a, N) : 1.0;
    CHECK_MSG(e < 1e-12, "grown pattern: %g", e);
    splu_free(f);
    memset(a, 0, sizeof a); /* a permutation matrix: no diagonal pivot at all */
    for (int i = 0; i < N; i++) a[i + ((i + 1) % N) * N] = 1.0 + fabs(urand());
    f = splu_new(N);
    CHECK(f && splu_factor(f, a) == 1);
    splu_free(f);
    CHECK_MSG(solve_both(a, N, &sp) < 1e-14 && sp == 0, "permutation: sparse used %d", sp);
    memset(a, 0, sizeof a); /* a pivot 200x smaller than the entry below it: only the threshold declines */
    for (int i = 0; i < N; i++) a[i + i * N] = 1.0;
    a[0] = 5e-3, a[1] = 1.0, a[N] = 1.0;
    f = splu_new(N);
    CHECK(f && splu_factor(f, a) == 1);
    splu_free(f);
    CHECK_MSG(solve_both(a, N, &sp) < 1e-14 && sp == 0, "small pivot: sparse used %d", sp);
    enum { W = 16 }; /* Wilkinson: diagonal 0.0101, ones below it and in the last column */
    double w[W * W];
    memset(w, 0, sizeof w);
    for (int j = 0; j < W; j++)
        for (int i = 0; i < W; i++) w[i + j * W] = i == j ? (j == W - 1 ? 1.0 : 0.0101) : (i > j || j == W - 1 ? 1.0 : 0.0);
    f = splu_new(W);
    CHECK(f && splu_factor(f, w) == 1);
    splu_free(f);
    CHECK_MSG(solve_both(w, W, &sp) < 1e-12 && sp == 0, "Wilkinson: sparse used %d", sp);
    CHECK(splu_new(SPLU_MAX + 1) == NULL);
    SUNContext_Free(&ctx);
}
