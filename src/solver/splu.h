/* Sparse LU of small matrices (up to SPLU_MAX unknowns) with a cached fill-reducing order and
 * threshold pivot acceptance; a matrix it cannot factor stably is left to a pivoting dense LU. */
#ifndef IH_SOLVER_SPLU_H
#define IH_SOLVER_SPLU_H

#define SPLU_MAX 64

typedef struct ih_splu ih_splu;

/* Factoriser for m x m matrices; NULL if m is out of 1..SPLU_MAX or out of memory. */
ih_splu *splu_new(int m);
void splu_free(ih_splu *f);
/* Factor the column-major m x m matrix a (not modified): 0, or 1 if a pivot fails the threshold
 * test (or is zero) or a row of U grows too much, and then the factors are unusable. */
int splu_factor(ih_splu *f, const double *a);
/* x := A^-1 x with the factors of the last successful splu_factor. */
void splu_solve(const ih_splu *f, double *x);

#endif
