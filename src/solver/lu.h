/* A direct linear solver for CVODE (the SUNLinearSolver interface) on SUNDIALS' dense matrix,
 * written for the small systems of ihsim (n below ~60): sparse LU with a fill-reducing order
 * (splu.h), or dense LU with partial pivoting after eliminating the kinematic rows x' = v. */
#ifndef IH_SOLVER_LU_H
#define IH_SOLVER_LU_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/* New solver for n x n systems. sparse 1: the sparse LU first, the dense LU where it declines;
 * 0: the dense LU only. The dense LU eliminates rows px[k] with x' = v_k (state pv[k]) when the
 * matrix has them in that form (npair 0: plain LU). NULL when out of memory or the pairs are
 * inconsistent. Free with SUNLinSolFree. */
SUNLinearSolver ih_lu_solver(sunindextype n, int npair, const int *px, const int *pv, int sparse, SUNContext ctx);

/* 1 if the last setup's factors are the sparse LU's, 0 if the dense LU's. */
int ih_lu_last_sparse(SUNLinearSolver S);

#endif
