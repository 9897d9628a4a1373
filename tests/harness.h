/* A small test harness: tests are functions registered in tests/main.c; a test fails when any of
 * its checks fails. The runner prints one line per failure and ends with "N passed, N failed". */
#ifndef IH_TEST_HARNESS_H
#define IH_TEST_HARNESS_H

#include <math.h>
#include <stdio.h>

extern int th_failures; /* failed checks in the running test */

/* The wheel stations and ride coordinates of the two-axle models the engine-level tests build. */
#define T_NS 4
#define T_NPOS (3 + T_NS)

#define CHECK(cond)                                                                         \
    do {                                                                                    \
        if (!(cond)) { th_failures++; printf("  FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond); } \
    } while (0)

#define CHECK_MSG(cond, ...)                                                                \
    do {                                                                                    \
        if (!(cond)) { th_failures++; printf("  FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
                       printf(__VA_ARGS__); printf("\n"); }                                  \
    } while (0)

/* |a - b| <= tol */
#define CHECK_NEAR(a, b, tol)                                                                     \
    do {                                                                                          \
        double a_ = (a), b_ = (b), t_ = (tol);                                                    \
        if (!(fabs(a_ - b_) <= t_)) { th_failures++;                                              \
            printf("  FAIL %s:%d: %s = %.9g, %s = %.9g, |diff| %.3g > %.3g\n", __FILE__, __LINE__, #a, a_, #b, b_, \
                   fabs(a_ - b_), t_); }                                                          \
    } while (0)

/* |a - b| <= rel * |b| */
#define CHECK_REL(a, b, rel)                                                                      \
    do {                                                                                          \
        double a_ = (a), b_ = (b), r_ = (rel);                                                    \
        if (!(fabs(a_ - b_) <= r_ * fabs(b_))) { th_failures++;                                   \
            printf("  FAIL %s:%d: %s = %.9g vs %s = %.9g, rel diff %.3g > %.3g\n", __FILE__, __LINE__, #a, a_, #b, \
                   b_, fabs(a_ - b_) / fabs(b_), r_); }                                           \
    } while (0)

/* Helpers for end-to-end tests (tests/util.c). */
typedef struct th_csv { int ncol; long nrow; char **names; double *v; } th_csv;
/* Run the CLI with arguments (a shell command tail); returns its exit status; stderr into err. */
int th_run(const char *args, char *err, size_t errlen);
/* Directory for test outputs (IHSIM_TMP or build/test_tmp) joined with name. */
const char *th_tmp(const char *name);
/* th_tmp(name) removed first: a test's own empty folder (the runs make it again); a failed check if it cannot be. */
const char *th_fresh_tmp(const char *name);
int th_csv_read(const char *path, th_csv *out);
int th_csv_col(const th_csv *c, const char *name);   /* -1 if absent */
double th_csv_at(const th_csv *c, long row, int col);
void th_csv_free(th_csv *c);
/* Value of a numeric key in a summary.json (first occurrence), NAN if absent. */
double th_json_number(const char *path, const char *key);
/* Copy src to dst replacing the first occurrence of `from` by `to` (from NULL: plain copy). 0 ok. */
int th_copy_edit(const char *src, const char *dst, const char *from, const char *to);
/* Solve the column-major n x n system a x = b with SUNDIALS' KLU (on a's nonzeros and diagonal)
 * and with SUNLinSol_Dense: max |x - x_ref| / max |x_ref| (1 on a failure). */
double th_klu_vs_dense(const double *a, int n, const double *b);
/* FNV-1a hash of a file's bytes (0 if unreadable). */
unsigned long long th_file_hash(const char *path);
/* The whole file at path, NUL-terminated (malloc'd; the caller frees), or NULL when it cannot be opened. */
char *th_slurp(const char *path);

#endif
