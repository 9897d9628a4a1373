/* Test utilities: run the CLI, read traces and summaries, make edited copies of model files,
 * compare ihsim's linear solver with SUNDIALS' dense one. */
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "harness.h"
#include "solver/lu.h"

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

int th_run(const char *args, char *err, size_t errlen) {
    const char *errfile = th_tmp("last_stderr.txt");
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s %s >%s.out 2>%s", bin(), args, errfile, errfile);
    int rc = system(cmd);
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

int th_csv_read(const char *path, th_csv *out) {
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    static char line[1 << 16];
    if (!fgets(line, sizeof line, f)) { fclose(f); return -1; }
    line[strcspn(line, "\r\n")] = '\0';
    int n = 1;
    for (char *p = line; *p; p++) n += *p == ',';
    out->names = calloc((size_t)n, sizeof *out->names);
    char *save = NULL;
    int i = 0;
    for (char *tok = strtok_r(line, ",", &save); tok && i < n; tok = strtok_r(NULL, ",", &save)) out->names[i++] = strdup(tok);
    out->ncol = n;
    long cap = 1024;
    out->v = malloc((size_t)cap * (size_t)n * sizeof(double));
    while (fgets(line, sizeof line, f)) {
        if (out->nrow == cap) { cap *= 2; out->v = realloc(out->v, (size_t)cap * (size_t)n * sizeof(double)); }
        char *p = line;
        for (int c = 0; c < n; c++) {
            out->v[out->nrow * n + c] = strtod(p, &p);
            if (*p == ',') p++;
        }
        out->nrow++;
    }
    fclose(f);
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

double th_json_number(const char *path, const char *key) {
    FILE *f = fopen(path, "r");
    if (!f) return NAN;
    char pat[128], line[4096];
    snprintf(pat, sizeof pat, "\"%s\":", key);
    double v = NAN;
    while (fgets(line, sizeof line, f)) {
        char *p = strstr(line, pat);
        if (!p) continue;
        p += strlen(pat);
        while (*p == ' ') p++;
        if (!strncmp(p, "true", 4)) v = 1;
        else if (!strncmp(p, "false", 5)) v = 0;
        else v = strtod(p, NULL);
        break;
    }
    fclose(f);
    return v;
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

double th_lu_vs_dense(const double *a, int n, const double *b, int *used_sparse) {
    SUNContext ctx;
    *used_sparse = -1;
    if (SUNContext_Create(NULL, &ctx) != 0) return 1.0;
    SUNMatrix A = SUNDenseMatrix(n, n, ctx), B = SUNDenseMatrix(n, n, ctx);
    memcpy(SM_DATA_D(A), a, sizeof(double) * (size_t)n * (size_t)n);
    SUNMatCopy(A, B);
    N_Vector vb = N_VNew_Serial(n, ctx), x = N_VClone(vb), xr = N_VClone(vb);
    memcpy(N_VGetArrayPointer(vb), b, sizeof(double) * (size_t)n);
    SUNLinearSolver ours = ih_lu_solver(n, 0, NULL, NULL, 1, ctx), ref = SUNLinSol_Dense(vb, B, ctx);
    double d = 1.0;
    if (ours && ref && SUNLinSolSetup(ours, A) == 0 && SUNLinSolSetup(ref, B) == 0 &&
        SUNLinSolSolve(ours, A, x, vb, 0.0) == 0 && SUNLinSolSolve(ref, B, xr, vb, 0.0) == 0) {
        double m = 0.0, e = 0.0;
        for (int i = 0; i < n; i++) {
            m = fmax(m, fabs(NV_Ith_S(xr, i)));
            e = fmax(e, fabs(NV_Ith_S(x, i) - NV_Ith_S(xr, i)));
        }
        d = m > 0.0 ? e / m : e;
        *used_sparse = ih_lu_last_sparse(ours);
    }
    SUNLinSolFree(ours);
    SUNLinSolFree(ref);
    N_VDestroy(vb);
    N_VDestroy(x);
    N_VDestroy(xr);
    SUNMatDestroy(A);
    SUNMatDestroy(B);
    SUNContext_Free(&ctx);
    return d;
}
