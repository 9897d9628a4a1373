/* A dense direct linear solver for CVODE (the SUNLinearSolver interface): LU with partial
 * pivoting on SUNDIALS' dense matrix, written for the small systems of ihsim (n below ~60). */
#ifndef IH_SOLVER_LU_H
#define IH_SOLVER_LU_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/* New solver for n x n systems; NULL when out of memory. Free with SUNLinSolFree. */
SUNLinearSolver ih_lu_solver(sunindextype n, SUNContext ctx);

#endif
