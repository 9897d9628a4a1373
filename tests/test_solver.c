/* The quotient Jacobian of a handling model ([solver] jacobian = difference; solver/linsol.c): the
 * learned structure and its column groups against central differences of the same f, and KLU's
 * Newton solves against SUNDIALS' dense LU on it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "core/sun_compat.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"
#include "solver/linsol.h"
#include "solver/nls_broyden.h"
#include "solver/sim.h"

/* Largest |Jq - Jc| over the row's scale max_j |Jc_ij| y_j-scale, with Jq read from the CSC J. */
static double scaled_error(const sim *S, SUNMatrix A, const double *Jc, const double *scale) {
    int n = S->L.n;
    double *Jq = calloc((size_t)n * (size_t)n, sizeof(double)), worst = 0.0;
    for (int j = 0; j < n; j++)
        for (sunindextype k = SM_INDEXPTRS_S(A)[j]; k < SM_INDEXPTRS_S(A)[j + 1]; k++)
            Jq[SM_INDEXVALS_S(A)[k] + (size_t)j * n] = SM_DATA_S(A)[k];
    for (int i = 0; i < n; i++) {
        double row = 0.0;
        for (int j = 0; j < n; j++) row = fmax(row, fabs(Jc[i + (size_t)j * n]) * scale[j]);
        for (int j = 0; row > 0.0 && j < n; j++)
            worst = fmax(worst, fabs(Jq[i + (size_t)j * n] - Jc[i + (size_t)j * n]) * scale[j] / row);
    }
    free(Jq);
    return worst;
}

void test_quotient_jacobian(void) {
    def_scenario scn;
    def_vehicle v;
    def_suspension s;
    const char *sets[] = { "scenario.suspension=../models/suspensions/C1.ini" };
    if (ih_scenario_load_src("scenarios/step_steer.ini", NULL, 0, sets, 1, &scn) != IH_OK || ih_vehicle_load_src(scn.vehicle_path, NULL, NULL, 0, &v) != IH_OK ||
        ih_suspension_load_src(scn.suspension_path, NULL, NULL, 0, &s) != IH_OK) {
        CHECK_MSG(0, "%s", ih_last_error());
        return;
    }
    sim *S = calloc(1, sizeof *S);
    CHECK(sim_init(S, &v, &s, &scn) == 0);
    int n = S->L.n;
    double *y = calloc((size_t)n, sizeof(double)), *f = calloc((size_t)n, sizeof(double)),
           *ewt = calloc((size_t)n, sizeof(double)), *scale = calloc((size_t)n, sizeof(double)),
           *Jc = calloc((size_t)n * (size_t)n, sizeof(double)), *yp = calloc((size_t)n, sizeof(double)),
           *fp = calloc((size_t)n, sizeof(double)), *fm = calloc((size_t)n, sizeof(double));
    sim_trim(S, y);
    sim_start_rolling(S, y, S->speed_mps);
    y[S->L.vel + VH_PHI] += 0.05; /* a rolling, yawing body, off its trim */
    y[S->L.vel + S->L.ipsi] += 0.1;
    y[S->L.vel + S->L.iy] += 0.5;
    y[S->L.pi] = 0.2; /* a drive force, away from the controller's anti-windup kink at zero force */
    for (int i = 0; i < S->net.nnode; i++) /* the struts' oil off balance by ~100 kPa: turbulent valves */
        y[S->L.p + i] *= 1.0 + 1e-4 * (double)(i % 3 - 1);
    double t = 2.0; /* steering input on */
    CHECK(sim_eval(S, t, y, f, NULL) == 0);
    for (int j = 0; j < n; j++) {
        scale[j] = fabs(y[j]) + 1e-3;
        ewt[j] = 1.0 / (1e-4 * fabs(y[j]) + 1e-6);
    }
    for (int j = 0; j < n; j++) { /* the reference: central differences */
        double h = (j >= S->L.p && j < S->L.p + S->net.nnode ? 1e-8 : 1e-6) * scale[j];
        memcpy(yp, y, sizeof(double) * (size_t)n);
        yp[j] = y[j] + h;
        sim_eval(S, t, yp, fp, NULL);
        yp[j] = y[j] - h;
        sim_eval(S, t, yp, fm, NULL);
        for (int i = 0; i < n; i++) Jc[i + (size_t)j * n] = (fp[i] - fm[i]) / (2.0 * h);
    }
    SUNContext ctx;
    CHECK(ih_sun_context(&ctx) == 0);
    N_Vector yv = N_VNew_Serial(n, ctx);
    ih_linsol ls;
    CHECK(ih_linsol_create(&ls, S, yv, IH_LINSOL_KLU, IH_JAC_DIFFERENCE, ctx) == 0);
    CHECK(ls.learned == 1 && ls.sparse == 1);
    /* the first Jacobian: column by column, the structure learned from it */
    CHECK(ih_linsol_jacobian(&ls, S, t, y, f, ewt, ls.A) == 0);
    CHECK(ls.rhs_evals == n);
    double e1 = scaled_error(S, ls.A, Jc, scale);
    CHECK_MSG(e1 < 1e-4, "column-by-column quotients: scaled error %.3g", e1);
    /* the second: by column groups, far fewer evaluations of f, the same matrix */
    long before = ls.rhs_evals;
    CHECK(ih_linsol_jacobian(&ls, S, t, y, f, ewt, ls.A) == 0);
    long used = ls.rhs_evals - before;
    CHECK_MSG(used < n && used == ls.ncolor, "grouped quotients used %ld evaluations for %d states (%d groups)", used, n, ls.ncolor);
    double e2 = scaled_error(S, ls.A, Jc, scale);
    CHECK_MSG(e2 < 1e-4, "grouped quotients: scaled error %.3g", e2);
    /* KLU solves the Newton system I - gamma J of the learned structure as the dense LU does */
    double *A = calloc((size_t)n * (size_t)n, sizeof(double)), *b = calloc((size_t)n, sizeof(double));
    for (int j = 0; j < n; j++)
        for (sunindextype k = SM_INDEXPTRS_S(ls.A)[j]; k < SM_INDEXPTRS_S(ls.A)[j + 1]; k++)
            A[SM_INDEXVALS_S(ls.A)[k] + (size_t)j * n] = -0.01 * SM_DATA_S(ls.A)[k];
    for (int i = 0; i < n; i++) { A[i + (size_t)i * n] += 1.0; b[i] = sin(1.0 + i); }
    double d = th_klu_vs_dense(A, n, b);
    CHECK_MSG(d < 1e-10, "KLU vs dense LU on I - 0.01 J: %.3g", d);
    ih_linsol_free(&ls);
    N_VDestroy(yv);
    SUNContext_Free(&ctx);
    free(A), free(b), free(y), free(f), free(ewt), free(scale), free(Jc), free(yp), free(fp), free(fm);
    sim_free(S);
    free(S);
}

/* A free decay at the default tolerances: after two 5 mm bumps the body bounces for 55 s with the
 * valves in and out of their laminar range (a few pascals wide); physically the motion only
 * loses energy, so no peak of the body's height may exceed the same-sign peak one period before
 * by more than 5 %. (With the pressures' relative tolerance taken on their level, rtol |p| of a
 * 5 MPa node was 500 Pa: the envelope grew 1.75x to 8.6x on C1, C5, U1 and U3bar.) */
void test_free_decay(void) {
    static const char *const susp[] = { "C1", "U1", "U3bar" };
    for (size_t s = 0; s < sizeof susp / sizeof *susp; s++) {
        char cmd[1400], err[2048];
        snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set scenario.suspension=../models/suspensions/%s.ini "
                 "--set bump.1.height_m=0.005 --set bump.2.shape=half_sine --set bump.2.track=both --set bump.2.start_m=30 "
                 "--set bump.2.length_m=2 --set bump.2.height_m=0.005 --set scenario.duration_s=60 --set output.step_s=0.01",
                 th_tmp("free_decay"), susp[s]);
        CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
        th_csv c;
        char path[1200];
        snprintf(path, sizeof path, "%s/trace.csv", th_tmp("free_decay"));
        if (th_csv_read(path, &c) != 0) { CHECK(0); continue; }
        int it = th_csv_col(&c, "t_s"), iz = th_csv_col(&c, "z_m");
        double zmean = 0;
        long n = 0;
        for (long r = 0; r < c.nrow; r++)
            if (th_csv_at(&c, r, it) >= 50) { zmean += th_csv_at(&c, r, iz); n++; }
        zmean /= (double)n;
        double pk[4096], tp[4096], worst = 0, tw = 0;
        int np = 0;
        for (long r = 1; r + 1 < c.nrow && np < 4096; r++) { /* extrema of z - zmean after the second bump */
            double t = th_csv_at(&c, r, it), a = th_csv_at(&c, r - 1, iz) - zmean, b = th_csv_at(&c, r, iz) - zmean,
                   d = th_csv_at(&c, r + 1, iz) - zmean;
            if (t > 4 && (b - a) * (d - b) < 0) { pk[np] = fabs(b); tp[np++] = t; }
        }
        for (int i = 2; i < np; i++)
            if (pk[i] / pk[i - 2] > worst) { worst = pk[i] / pk[i - 2]; tw = tp[i]; }
        printf("  %s: %d extrema, largest growth over a period %.3f at %.2f s, last amplitude %.2g m\n", susp[s], np, worst, tw,
               pk[np - 1]);
        CHECK(np > 100);         /* the bounce rings through the 55 s */
        CHECK_MSG(worst <= 1.05, "%s: the envelope grows by %.1f %% at %.2f s", susp[s], 100 * (worst - 1), tw);
        th_csv_free(&c);
    }
}

/* Issue 19 item 2, the price of the orifice law's laminar core (a few pascals wide, so a flow
 * reversal is nearly a kink for CVODE's Newton): bump C1 at the default solver settings takes at
 * most 60 Jacobian evaluations and 40 Newton convergence failures, the target (CVODE's
 * chord Newton, 3 iterations, took 140 and 139). Counts, not times: for one build the run is
 * deterministic, so the bound cannot flicker with the machine's load. */
void test_bump_newton_bound(void) {
    char cmd[1200], err[2048], path[1300];
    snprintf(cmd, sizeof cmd, "run scenarios/bump.ini -o %s --set scenario.suspension=../models/suspensions/C1.ini",
             th_tmp("newton_bound"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    snprintf(path, sizeof path, "%s/summary.json", th_tmp("newton_bound"));
    double jac = th_json_number(path, "jac_evals"), fails = th_json_number(path, "nonlin_conv_fails");
    printf("  bump C1: %.0f Jacobians, %.0f Newton convergence failures\n", jac, fails);
    CHECK_MSG(jac <= 60, "bump C1: %.0f Jacobian evaluations (target <= 60)", jac);
    CHECK_MSG(fails <= 40, "bump C1: %.0f Newton convergence failures (target <= 40)", fails);
}

/* CVODE with ihsim's Newton (solver/nls_broyden.h) on a stiff pair with a square-root law, the
 * valves' kind of nonlinearity: y0' = -k sqrt(y0) (closed form sqrt(y0) = sqrt(Y) - k t / 2, its
 * slope -k / (2 sqrt(y0)) unbounded as y0 empties) and y1' = -L (y1 - y0) + y0' with L = 1e6 per
 * second (y1 = y0 exactly). Both against the closed form to 90 % of the emptying time, with the
 * Broyden update taken; and the same with the update limited to one stored step. */
typedef struct sqrt_pair { double k, L; } sqrt_pair;
static int sqrt_rhs(sunrealtype t, N_Vector y, N_Vector yd, void *user) {
    (void)t;
    const sqrt_pair *P = user;
    double *v = N_VGetArrayPointer(y), *d = N_VGetArrayPointer(yd);
    d[0] = -P->k * sqrt(v[0] > 0 ? v[0] : 0.0);
    d[1] = -P->L * (v[1] - v[0]) + d[0];
    return 0;
}

void test_broyden_newton(void) {
    for (int hist = 7; hist >= 1; hist -= 6) {
        SUNContext ctx;
        CHECK(ih_sun_context(&ctx) == 0);
        sqrt_pair P = { 2.0, 1e6 };
        double Y = 1.0, tstar = 2.0 * sqrt(Y) / P.k;
        N_Vector y = N_VNew_Serial(2, ctx);
        N_VGetArrayPointer(y)[0] = N_VGetArrayPointer(y)[1] = Y;
        void *cv = CVodeCreate(CV_BDF, ctx);
        ih_cvode_quiet(cv);
        SUNMatrix A = SUNDenseMatrix(2, 2, ctx);
        SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
        SUNNonlinearSolver NLS = ih_nls_broyden(y, hist, ctx);
        CHECK(NLS != NULL);
        CHECK(CVodeInit(cv, sqrt_rhs, 0.0, y) == CV_SUCCESS && CVodeSetUserData(cv, &P) == CV_SUCCESS &&
              CVodeSStolerances(cv, 1e-8, 1e-12) == CV_SUCCESS && CVodeSetLinearSolver(cv, LS, A) == CV_SUCCESS &&
              CVodeSetNonlinearSolver(cv, NLS) == CV_SUCCESS && CVodeSetMaxNonlinIters(cv, 7) == CV_SUCCESS);
        double worst = 0.0;
        for (int i = 1; i <= 9; i++) {
            double tout = 0.1 * i * tstar, t;
            CHECK(CVode(cv, tout, y, &t, CV_NORMAL) >= 0);
            double r = sqrt(Y) - 0.5 * P.k * t, exact = r * r;
            for (int c = 0; c < 2; c++) worst = fmax(worst, fabs(N_VGetArrayPointer(y)[c] - exact) / exact);
        }
        long upd, plain, nst;
        ih_nls_broyden_counts(NLS, &upd, &plain);
        CVodeGetNumSteps(cv, &nst);
        printf("  history %d: %ld steps, %ld Broyden-corrected Newton steps, %ld plain; largest relative error %.2g\n", hist,
               nst, upd, plain, worst);
        CHECK_MSG(worst < 1e-5, "history %d: relative error %.3g against the closed form", hist, worst);
        CHECK(upd > 0);
        CVodeFree(&cv);
        SUNNonlinSolFree(NLS);
        SUNLinSolFree(LS);
        SUNMatDestroy(A);
        N_VDestroy(y);
        SUNContext_Free(&ctx);
    }
}
