/* Test utilities: run the CLI, read traces and summaries, make edited copies of model files,
 * compare KLU with SUNDIALS' dense LU. */
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <jansson.h>

#include "core/csv.h"
#include "harness.h"
#include "core/sun_compat.h"

static const char *bin(void) {
    const char *b = getenv("IHSIM_BIN");
    return b ? b : "build/ihsim";
}

const char *th_tmp(const char *name) {
    static char buf[8][1024];
    static int k = 0;
    const char *d = getenv("IHSIM_TMP");
    if (!d) d = "build/test_tmp";
    mkdir(d, 0777);
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", d, name);
    return buf[k];
}

const char *th_fresh_tmp(const char *name) {
    const char *p = th_tmp(name);
    char cmd[1100];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", p);
    CHECK(system(cmd) == 0);
    return p;
}

int th_run(const char *args, char *err, size_t errlen) {
    const char *errfile = th_tmp("last_stderr.txt");
    size_t len = strlen(bin()) + strlen(args) + 2 * strlen(errfile) + 16;
    char *cmd = malloc(len);
    if (!cmd) return -1;
    snprintf(cmd, len, "%s %s >%s.out 2>%s", bin(), args, errfile, errfile);
    int rc = system(cmd);
    free(cmd);
    if (err && errlen) {
        err[0] = '\0';
        FILE *f = fopen(errfile, "r");
        if (f) {
            size_t n = fread(err, 1, errlen - 1, f);
            err[n] = '\0';
            fclose(f);
        }
    }
    if (rc == -1) return -1;
    return (rc >> 8) & 0xff;
}

/* Traces through the program's one CSV reader (core_csv); the header names are required. */
int th_csv_read(const char *path, th_csv *out) {
    memset(out, 0, sizeof *out);
    core_csv c;
    char err[1024];
    if (core_csv_read(path, "trace", 1, CORE_CSV_MAX_COL, CORE_CSV_TEXT_NAN, &c, err, sizeof err) != 0) {
        printf("  (th_csv_read: %s)\n", err);
        return -1;
    }
    if (!c.names) { core_csv_free(&c); return -1; }
    out->ncol = c.ncol;
    out->nrow = (long)c.nrow;
    out->names = c.names;
    out->v = c.v;
    free(c.line);
    return 0;
}

int th_csv_col(const th_csv *c, const char *name) {
    for (int i = 0; i < c->ncol; i++)
        if (c->names[i] && !strcmp(c->names[i], name)) return i;
    return -1;
}

double th_csv_at(const th_csv *c, long row, int col) { return col < 0 ? NAN : c->v[row * c->ncol + col]; }

void th_csv_free(th_csv *c) {
    for (int i = 0; i < c->ncol; i++) free(c->names[i]);
    free(c->names);
    free(c->v);
    memset(c, 0, sizeof *c);
}

/* A number (or boolean as 0/1) at a dotted key path ("timing.wall_s") of a JSON file (jansson). */
double th_json_number(const char *path, const char *key) {
    json_error_t e;
    json_t *root = json_load_file(path, 0, &e), *v = root;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", key);
    for (char *save = NULL, *tok = strtok_r(buf, ".", &save); v && tok; tok = strtok_r(NULL, ".", &save))
        v = json_is_object(v) ? json_object_get(v, tok) : NULL;
    double r = NAN;
    if (json_is_number(v)) r = json_number_value(v);
    else if (json_is_boolean(v)) r = json_is_true(v);
    json_decref(root);
    return r;
}

int th_copy_edit(const char *src, const char *dst, const char *from, const char *to) {
    FILE *f = fopen(src, "rb");
    if (!f) return -1;
    static char buf[1 << 20];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    FILE *g = fopen(dst, "wb");
    if (!g) return -1;
    char *hit = from ? strstr(buf, from) : NULL;
    if (from && !hit) { fclose(g); return -1; }
    if (hit) {
        fwrite(buf, 1, (size_t)(hit - buf), g);
        fputs(to, g);
        fputs(hit + strlen(from), g);
    } else {
        fwrite(buf, 1, n, g);
    }
    fclose(g);
    return 0;
}

unsigned long long th_file_hash(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    unsigned long long h = 1469598103934665603ULL;
    int c;
    while ((c = fgetc(f)) != EOF) { h ^= (unsigned char)c; h *= 1099511628211ULL; }
    fclose(f);
    return h;
}

/* a (column-major n x n) into CSC along its nonzeros and the diagonal. */
static SUNMatrix to_sparse(const double *a, int n, SUNContext ctx) {
    int nnz = 0;
    for (int k = 0; k < n * n; k++) nnz += a[k] != 0.0 || k % (n + 1) == 0;
    SUNMatrix S = SUNSparseMatrix(n, n, nnz, CSC_MAT, ctx);
    if (!S) return NULL;
    sunindextype *cp = SM_INDEXPTRS_S(S), *ri = SM_INDEXVALS_S(S);
    int k = 0;
    for (int j = 0; j < n; j++) {
        cp[j] = k;
        for (int i = 0; i < n; i++)
            if (a[i + j * n] != 0.0 || i == j) { ri[k] = i; SM_DATA_S(S)[k++] = a[i + j * n]; }
    }
    cp[n] = k;
    return S;
}

double th_klu_vs_dense(const double *a, int n, const double *b) {
    SUNContext ctx;
    if (ih_sun_context(&ctx) != 0) return 1.0;
    SUNMatrix D = SUNDenseMatrix(n, n, ctx), S = to_sparse(a, n, ctx);
    memcpy(SM_DATA_D(D), a, sizeof(double) * (size_t)n * (size_t)n);
    N_Vector vb = N_VNew_Serial(n, ctx), x = N_VClone(vb), xr = N_VClone(vb);
    memcpy(N_VGetArrayPointer(vb), b, sizeof(double) * (size_t)n);
    SUNLinearSolver klu = S ? SUNLinSol_KLU(vb, S, ctx) : NULL, ref = SUNLinSol_Dense(vb, D, ctx);
    double d = 1.0;
    if (klu && ref && SUNLinSolSetup(klu, S) == 0 && SUNLinSolSetup(ref, D) == 0 &&
        SUNLinSolSolve(klu, S, x, vb, 0.0) == 0 && SUNLinSolSolve(ref, D, xr, vb, 0.0) == 0) {
        double m = 0.0, e = 0.0;
        for (int i = 0; i < n; i++) {
            m = fmax(m, fabs(NV_Ith_S(xr, i)));
            e = fmax(e, fabs(NV_Ith_S(x, i) - NV_Ith_S(xr, i)));
        }
        d = m > 0.0 ? e / m : e;
    }
    SUNLinSolFree(klu);
    SUNLinSolFree(ref);
    N_VDestroy(vb);
    N_VDestroy(x);
    N_VDestroy(xr);
    SUNMatDestroy(S);
    SUNMatDestroy(D);
    SUNContext_Free(&ctx);
    return d;
}

char *th_slurp(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = n >= 0 ? malloc((size_t)n + 1) : NULL;
    size_t got = b ? fread(b, 1, (size_t)n, f) : 0;
    fclose(f);
    if (b) b[got] = '\0';
    return b;
}
