/* A dense direct linear solver for CVODE (the SUNLinearSolver interface): LU with partial
 * pivoting on SUNDIALS' dense matrix, written for the small systems of ihsim (n below ~60), with
 * the kinematic rows x' = v eliminated first. */
#ifndef IH_SOLVER_LU_H
#define IH_SOLVER_LU_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/* New solver for n x n systems; rows px[k] with x' = v_k (state pv[k]) are eliminated when the
 * matrix has them in that form (npair 0: plain LU). NULL when out of memory or the pairs are
 * inconsistent. Free with SUNLinSolFree. */
SUNLinearSolver ih_lu_solver(sunindextype n, int npair, const int *px, const int *pv, SUNContext ctx);

#endif
