/* Compiled kernels for CVODE's serial N_Vector and dense SUNMatrix.
 * Debian's libsundials 6.4.1 is built without optimisation (its N_VLinearSum_Serial keeps every
 * loop variable on the stack): on ihsim's 26-60 state systems the vector and matrix kernels were
 * a third of a run's instructions. ih_nvec_fast() replaces the arithmetic operations of one serial
 * vector, and so of every clone CVODE makes of it (N_VClone copies the operation table), with the
 * loops below; ih_dense_fast() does the same for the copy / scale-add-identity / zero of a dense
 * matrix and of its clones (CVODE's saved Jacobian is a clone).
 * Invariants: every kernel has the semantics of the SUNDIALS 6.4 API (the user guide's tables of
 * NVECTOR and SUNMATRIX operations); reductions sum in index order, as the serial vector does;
 * content, ownership and destruction stay SUNDIALS' own. */
#pragma GCC optimize("O3") /* vectorise the element loops */
#include "solver/fastops.h"

#include <math.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#define LEN(v) NV_LENGTH_S(v)
#define DAT(v) NV_DATA_S(v)

static void v_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
    const double *xd = DAT(x), *yd = DAT(y);
    double *zd = DAT(z);
    sunindextype n = LEN(x);
    for (sunindextype i = 0; i < n; i++) zd[i] = a * xd[i] + b * yd[i];
}

static void v_const(sunrealtype c, N_Vector z) {
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(z); i < n; i++) zd[i] = c;
}

static void v_prod(N_Vector x, N_Vector y, N_Vector z) {
    const double *xd = DAT(x), *yd = DAT(y);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = xd[i] * yd[i];
}

static void v_div(N_Vector x, N_Vector y, N_Vector z) {
    const double *xd = DAT(x), *yd = DAT(y);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = xd[i] / yd[i];
}

static void v_scale(sunrealtype c, N_Vector x, N_Vector z) {
    const double *xd = DAT(x);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = c * xd[i];
}

static void v_abs(N_Vector x, N_Vector z) {
    const double *xd = DAT(x);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = fabs(xd[i]);
}

static void v_inv(N_Vector x, N_Vector z) {
    const double *xd = DAT(x);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = 1.0 / xd[i];
}

static void v_addconst(N_Vector x, sunrealtype b, N_Vector z) {
    const double *xd = DAT(x);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = xd[i] + b;
}

static sunrealtype v_dotprod(N_Vector x, N_Vector y) {
    const double *xd = DAT(x), *yd = DAT(y);
    double s = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++) s += xd[i] * yd[i];
    return s;
}

static sunrealtype v_maxnorm(N_Vector x) {
    const double *xd = DAT(x);
    double m = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++) m = fabs(xd[i]) > m ? fabs(xd[i]) : m;
    return m;
}

static sunrealtype v_wsqrsum(N_Vector x, N_Vector w) {
    const double *xd = DAT(x), *wd = DAT(w);
    double s = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++) { double p = xd[i] * wd[i]; s += p * p; }
    return s;
}

/* sqrt(sum (x_i w_i)^2 / n): CVODE's error norm */
static sunrealtype v_wrmsnorm(N_Vector x, N_Vector w) { return sqrt(v_wsqrsum(x, w) / (double)LEN(x)); }

static sunrealtype v_wrmsnormmask(N_Vector x, N_Vector w, N_Vector id) {
    const double *xd = DAT(x), *wd = DAT(w), *md = DAT(id);
    double s = 0.0;
    for (sunindextype i = 0, n = LEN(x); i < n; i++)
        if (md[i] > 0.0) { double p = xd[i] * wd[i]; s += p * p; }
    return sqrt(s / (double)LEN(x));
}

static sunrealtype v_min(N_Vector x) {
    const double *xd = DAT(x);
    double m = xd[0];
    for (sunindextype i = 1, n = LEN(x); i < n; i++) m = xd[i] < m ? xd[i] : m;
    return m;
}

static void v_compare(sunrealtype c, N_Vector x, N_Vector z) {
    const double *xd = DAT(x);
    double *zd = DAT(z);
    for (sunindextype i = 0, n = LEN(x); i < n; i++) zd[i] = fabs(xd[i]) >= c ? 1.0 : 0.0;
}

static sunbooleantype v_invtest(N_Vector x, N_Vector z) {
    const double *xd = DAT(x);
    double *zd = DAT(z);
    sunbooleantype ok = SUNTRUE;
    for (sunindextype i = 0, n = LEN(x); i < n; i++) {
        if (xd[i] == 0.0) ok = SUNFALSE;
        else zd[i] = 1.0 / xd[i];
    }
    return ok;
}

/* z = sum_i c_i X_i (the fused operation CVODE's predictor and interpolation use) */
static int v_linearcombination(int nv, sunrealtype *c, N_Vector *X, N_Vector z) {
    double *zd = DAT(z);
    sunindextype n = LEN(z);
    const double *x0 = DAT(X[0]);
    for (sunindextype i = 0; i < n; i++) zd[i] = c[0] * x0[i];
    for (int k = 1; k < nv; k++) {
        const double *xk = DAT(X[k]);
        for (sunindextype i = 0; i < n; i++) zd[i] += c[k] * xk[i];
    }
    return 0;
}

/* Z_k = a_k x + Y_k */
static int v_scaleaddmulti(int nv, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z) {
    const double *xd = DAT(x);
    sunindextype n = LEN(x);
    for (int k = 0; k < nv; k++) {
        const double *yd = DAT(Y[k]);
        double *zd = DAT(Z[k]);
        for (sunindextype i = 0; i < n; i++) zd[i] = a[k] * xd[i] + yd[i];
    }
    return 0;
}

static int v_dotprodmulti(int nv, N_Vector x, N_Vector *Y, sunrealtype *d) {
    for (int k = 0; k < nv; k++) d[k] = v_dotprod(x, Y[k]);
    return 0;
}

static int v_linearsumarray(int nv, sunrealtype a, N_Vector *X, sunrealtype b, N_Vector *Y, N_Vector *Z) {
    for (int k = 0; k < nv; k++) v_linearsum(a, X[k], b, Y[k], Z[k]);
    return 0;
}

static int v_scalearray(int nv, sunrealtype *c, N_Vector *X, N_Vector *Z) {
    for (int k = 0; k < nv; k++) v_scale(c[k], X[k], Z[k]);
    return 0;
}

static int v_constarray(int nv, sunrealtype c, N_Vector *Z) {
    for (int k = 0; k < nv; k++) v_const(c, Z[k]);
    return 0;
}

static int v_wrmsnormarray(int nv, N_Vector *X, N_Vector *W, sunrealtype *m) {
    for (int k = 0; k < nv; k++) m[k] = v_wrmsnorm(X[k], W[k]);
    return 0;
}

void ih_nvec_fast(N_Vector v) {
    struct _generic_N_Vector_Ops *o = v->ops;
    o->nvlinearsum = v_linearsum;
    o->nvconst = v_const;
    o->nvprod = v_prod;
    o->nvdiv = v_div;
    o->nvscale = v_scale;
    o->nvabs = v_abs;
    o->nvinv = v_inv;
    o->nvaddconst = v_addconst;
    o->nvdotprod = o->nvdotprodlocal = v_dotprod;
    o->nvmaxnorm = o->nvmaxnormlocal = v_maxnorm;
    o->nvwrmsnorm = v_wrmsnorm;
    o->nvwrmsnormmask = v_wrmsnormmask;
    o->nvmin = o->nvminlocal = v_min;
    o->nvwsqrsumlocal = v_wsqrsum;
    o->nvcompare = v_compare;
    o->nvinvtest = o->nvinvtestlocal = v_invtest;
    o->nvlinearcombination = v_linearcombination;
    o->nvscaleaddmulti = v_scaleaddmulti;
    o->nvdotprodmulti = v_dotprodmulti;
    o->nvlinearsumvectorarray = v_linearsumarray;
    o->nvscalevectorarray = v_scalearray;
    o->nvconstvectorarray = v_constarray;
    o->nvwrmsnormvectorarray = v_wrmsnormarray;
}

/* ---------------------------------------------------------------- dense matrix */

static int m_copy(SUNMatrix A, SUNMatrix B) {
    const double *a = SM_DATA_D(A);
    double *b = SM_DATA_D(B);
    for (sunindextype i = 0, n = SM_LDATA_D(A); i < n; i++) b[i] = a[i];
    return SUNMAT_SUCCESS;
}

static int m_zero(SUNMatrix A) {
    double *a = SM_DATA_D(A);
    for (sunindextype i = 0, n = SM_LDATA_D(A); i < n; i++) a[i] = 0.0;
    return SUNMAT_SUCCESS;
}

/* A = c A + I (CVODE's Newton matrix I - gamma J from J) */
static int m_scaleaddi(sunrealtype c, SUNMatrix A) {
    double *a = SM_DATA_D(A);
    sunindextype m = SM_ROWS_D(A), n = SM_COLUMNS_D(A);
    for (sunindextype i = 0, len = SM_LDATA_D(A); i < len; i++) a[i] *= c;
    for (sunindextype j = 0; j < n && j < m; j++) a[j * m + j] += 1.0;
    return SUNMAT_SUCCESS;
}

static SUNMatrix m_clone(SUNMatrix A) {
    SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
    if (B) ih_dense_fast(B);
    return B;
}

void ih_dense_fast(SUNMatrix A) {
    A->ops->copy = m_copy;
    A->ops->zero = m_zero;
    A->ops->scaleaddi = m_scaleaddi;
    A->ops->clone = m_clone;
}
