/* Compiled replacements for the arithmetic of SUNDIALS' serial vector and dense matrix (the
 * Debian library is built without optimisation); same semantics, same storage. */
#ifndef IH_SOLVER_FASTOPS_H
#define IH_SOLVER_FASTOPS_H

#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

/* Replace the arithmetic operations of serial vector v (and of its future clones). */
void ih_nvec_fast(N_Vector v);
/* Replace copy, zero and scale-add-identity of dense matrix A (and of its future clones). */
void ih_dense_fast(SUNMatrix A);

#endif
