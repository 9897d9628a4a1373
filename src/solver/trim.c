/* Static trim with KINSOL (MODEL.md 4): the equilibrium of the whole vehicle on the road at t = 0.
 * Unknowns: the npos = 3 + ns ride positions (7 for two axles) and one pressure per static group.
 * Equations: the npos force and moment balances and, per group, conservation of the fluid charged at design height (oil volume
 * at design density plus the polytropic gas). Invariant: the result is an exact equilibrium of
 * sim_eval (zero flows because each group shares one pressure, zero velocities); the network
 * states are the inventories at those pressures. */
#include <kinsol/kinsol.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "core/core.h"
#include "solver/sim.h"
#include "core/sun_compat.h"

typedef struct { sim *S; double *y; double *ydot; const double *fext; } trim_data;

/* The state at trim unknowns u: positions, zero rates, and each node's oil inventory at its
 * group's pressure (the inventory that fl_pressures maps back to that pressure). */
static void fill_state(const sim *S, const double *u, double *y) {
    int np = S->vm.npos;
    double defl[IH_MAX_STATION], ddefl, rest[VH_NPOS_MAX] = { 0 };
    memset(y, 0, (size_t)S->L.n * sizeof *y);
    for (int i = 0; i < np; i++) y[S->L.pos + i] = u[i];
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, u, rest, c, &defl[c], &ddefl);
    for (int k = 0; k < S->net.nnode; k++) {
        const fl_node *n = &S->net.node[k];
        y[S->L.p + k] = fl_node_inventory(&S->net, n, u[np + n->group], defl);
        if (n->thermal) y[S->L.th + n->th] = fl_node_thermal_rest(&S->net, n, u[np + n->group], defl);
    }
}

static int trim_residual(N_Vector uv, N_Vector fv, void *user) {
    trim_data *d = user;
    sim *S = d->S;
    const double *u = N_VGetArrayPointer(uv);
    double *f = N_VGetArrayPointer(fv);
    fill_state(S, u, d->y);
    if (sim_eval(S, 0.0, d->y, d->ydot, NULL) != 0) return 1;
    const double *acc = d->ydot + S->L.vel;
    int np = S->vm.npos;
    f[VH_Z] = S->vm.m * acc[VH_Z];
    f[VH_PHI] = S->vm.Ixx * acc[VH_PHI];
    f[VH_THETA] = S->vm.Iyy * acc[VH_THETA];
    for (int c = 0; c < S->vm.ns; c++) f[VH_ZU + c] = S->vm.mu[c] * acc[VH_ZU + c];
    if (d->fext)
        for (int i = 0; i < np; i++) f[i] += d->fext[i]; /* a generalised load on coordinate i */
    double defl[IH_MAX_STATION], ddefl, rest[VH_NPOS_MAX] = { 0 }, zero[IH_MAX_STATION] = { 0 };
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, u, rest, c, &defl[c], &ddefl);
    for (int g = 0; g < S->net.ngroup; g++) f[np + g] = 0.0;
    for (int k = 0; k < S->net.nnode; k++) {
        const fl_node *n = &S->net.node[k];
        f[np + n->group] += fl_node_inventory(&S->net, n, u[np + n->group], defl) -
                                 fl_node_inventory(&S->net, n, n->p_design_Pa, zero);
    }
    return 0;
}

/* Start from the design height with the tyres carrying the static axle loads (vh_static_shares),
 * the body on the line through the first and last axles' wheels. */
static void initial_guess(const sim *S, double *u) {
    const def_vehicle *v = &S->veh;
    double L = v->lf_m + v->lr_m, zu[IH_MAX_STATION], share[IH_MAX_AXLE];
    vh_static_shares(v, share);
    for (int c = 0; c < S->vm.ns; c++) {
        double W = 0.5 * v->mass_kg * IH_G_MPS2 * share[c / 2] + S->vm.mu[c] * IH_G_MPS2;
        zu[c] = -W / S->vm.kt[c];
        u[VH_ZU + c] = zu[c];
    }
    int r = S->vm.ns - 2; /* the last axle's left wheel */
    double zf = 0.5 * (zu[0] + zu[1]), zr = 0.5 * (zu[r] + zu[r + 1]);
    u[VH_THETA] = (zr - zf) / L;
    u[VH_Z] = zf + v->lf_m * u[VH_THETA];
    u[VH_PHI] = 0.0;
    for (int k = 0; k < S->net.nnode; k++) u[S->vm.npos + S->net.node[k].group] = S->net.node[k].p_design_Pa;
}

static void set_scales(const sim *S, double *us, double *fs) {
    double W = S->vm.m * IH_G_MPS2;
    int np = S->vm.npos;
    for (int i = 0; i < np; i++) { us[i] = 10.0; fs[i] = 1.0 / W; }
    double gvol[FL_MAX_NODES] = { 0 };
    for (int k = 0; k < S->net.nnode; k++) {
        const fl_node *n = &S->net.node[k];
        us[np + n->group] = 1.0 / (n->p_design_Pa + IH_PATM_PA);
        gvol[n->group] += n->C0_m3;
    }
    for (int g = 0; g < S->net.ngroup; g++) fs[np + g] = 1.0 / gvol[g];
}

#define KCHECK(call)                                                                  \
    do {                                                                              \
        int kflag_ = (call);                                                          \
        if (kflag_ < 0) { ih_set_error("trim: %s failed (flag %d)", #call, kflag_); goto done; } \
    } while (0)

/* The equilibrium under generalised loads fext (N on z and the wheels, N m on roll and pitch;
 * NULL: none), from the guess u0 (NULL: the design-height guess). */
static int trim_loaded(sim *S, double *y, const double *fext, const double *u0) {
    int n = S->vm.npos + S->net.ngroup, rc = -1;
    S->trimming = 1; /* the static equilibrium is the ride core's; handling terms start after it */
    SUNContext ctx = NULL;
    N_Vector u = NULL, us = NULL, fsc = NULL, yw = NULL, ydw = NULL;
    SUNMatrix J = NULL;
    SUNLinearSolver LS = NULL;
    void *kmem = NULL;
    if (ih_sun_context(&ctx) != 0) { ih_set_error("trim: cannot create a SUNDIALS context"); return -1; }
    u = N_VNew_Serial(n, ctx);
    us = N_VNew_Serial(n, ctx);
    fsc = N_VNew_Serial(n, ctx);
    yw = N_VNew_Serial(S->L.n, ctx);
    ydw = N_VNew_Serial(S->L.n, ctx);
    if (!u || !us || !fsc || !yw || !ydw) { ih_set_error("trim: out of memory"); goto done; }
    trim_data d = { S, N_VGetArrayPointer(yw), N_VGetArrayPointer(ydw), fext };
    if (u0) memcpy(N_VGetArrayPointer(u), u0, (size_t)n * sizeof(double));
    else initial_guess(S, N_VGetArrayPointer(u));
    set_scales(S, N_VGetArrayPointer(us), N_VGetArrayPointer(fsc));
    kmem = KINCreate(ctx);
    if (!kmem) { ih_set_error("trim: KINCreate failed"); goto done; }
    ih_kinsol_quiet(kmem);
    KCHECK(KINInit(kmem, trim_residual, u));
    KCHECK(KINSetUserData(kmem, &d));
    J = SUNDenseMatrix(n, n, ctx);
    LS = SUNLinSol_Dense(u, J, ctx);
    if (!J || !LS) { ih_set_error("trim: out of memory"); goto done; }
    KCHECK(KINSetLinearSolver(kmem, LS, J));
    KCHECK(KINSetMaxSetupCalls(kmem, 1));
    /* scaled residual: forces per vehicle weight, oil per group volume. The inventory-pressure map
     * rounds at beta * 1e-16 Pa (1e-5 Pa at beta 1e11), ~1e-12 of the weight; where KINSOL stalls
     * there (below 1e-10) the point is accepted */
    KCHECK(KINSetFuncNormTol(kmem, 1e-13));
    KCHECK(KINSetScaledStepTol(kmem, 1e-15));
    KCHECK(KINSetNumMaxIters(kmem, 200));
    int flag = KINSol(kmem, u, KIN_LINESEARCH, us, fsc);
    double fnorm = 1.0;
    if (flag == KIN_LINESEARCH_NONCONV && KINGetFuncNorm(kmem, &fnorm) == KIN_SUCCESS && fnorm < 1e-10)
        flag = KIN_SUCCESS; /* stalled at rounding level, next to the solution */
    if (flag < 0) {
        ih_set_error("trim: KINSOL found no static equilibrium (flag %d): check that the struts' p0 and areas "
                     "carry the corner loads of %s", flag, S->veh.path);
        goto done;
    }
    fill_state(S, N_VGetArrayPointer(u), y);
    rc = 0;
done:
    KINFree(&kmem);
    SUNLinSolFree(LS);
    SUNMatDestroy(J);
    N_VDestroy(u);
    N_VDestroy(us);
    N_VDestroy(fsc);
    N_VDestroy(yw);
    N_VDestroy(ydw);
    SUNContext_Free(&ctx);
    S->trimming = 0;
    return rc;
}

/* The trim; then the tyres' Hunt-Crossley reference compression is the trimmed one, so that at
 * rest each tyre is exactly the spring-damper kt, ct of the vehicle file (the design load estimate
 * of vh_model_init ignores the trimmed load distribution, with bars or interconnections). */
int sim_trim(sim *S, double *y) {
    int rc = trim_loaded(S, y, NULL, NULL);
    if (rc != 0) return rc;
    double *yd = malloc((size_t)S->L.n * sizeof *yd);
    sim_sample smp;
    if (!yd || sim_eval(S, 0.0, y, yd, &smp) != 0) { free(yd); return -1; }
    for (int c = 0; c < S->vm.ns; c++)
        if (smp.corner[c].tyre_defl > 0.0) S->vm.tyre_ds[c] = smp.corner[c].tyre_defl;
    free(yd);
    return 0;
}

/* Static compliance by central differences of loaded trims (Maxwell-Betti: a reciprocal model
 * gives a symmetric matrix). Loads of 1e-5 of the coordinate's static load scale keep the
 * displacements within 1e-4 of the springs' nonlinearity lengths. */
int sim_compliance(sim *S, const double *y0, double *C) {
    int np = S->vm.npos;
    double u0[VH_NPOS_MAX + FL_MAX_NODES], *yp = malloc((size_t)S->L.n * sizeof *yp), *ym = malloc((size_t)S->L.n * sizeof *ym);
    if (!yp || !ym) { free(yp); free(ym); ih_set_error("compliance: out of memory"); return -1; }
    for (int i = 0; i < np; i++) u0[i] = y0[S->L.pos + i];
    double p[FL_MAX_NODES], defl[IH_MAX_STATION], dd;
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, y0 + S->L.pos, y0 + S->L.vel, c, &defl[c], &dd);
    fl_pressures(&S->net, y0 + S->L.p, defl, p, NULL);
    for (int k = 0; k < S->net.nnode; k++) u0[np + S->net.node[k].group] = p[k];
    /* load scales: the weight, its moment at the first strut's half spacing and lever, and per
     * station its share of the weight (a quarter for two axles) plus its wheel's */
    double W = S->vm.m * IH_G_MPS2, scale[VH_NPOS_MAX] = { W, W * S->vm.ts[0], W * S->vm.x[0] };
    for (int c = 0; c < S->vm.ns; c++) scale[VH_ZU + c] = W / S->vm.ns + S->vm.mu[c] * IH_G_MPS2;
    int rc = 0;
    for (int j = 0; j < np && rc == 0; j++) {
        double F = 1e-5 * scale[j], f[VH_NPOS_MAX] = { 0 };
        f[j] = F;
        rc |= trim_loaded(S, yp, f, u0);
        f[j] = -F;
        rc |= trim_loaded(S, ym, f, u0);
        for (int i = 0; i < np && rc == 0; i++) C[i * np + j] = (yp[S->L.pos + i] - ym[S->L.pos + i]) / (2 * F);
    }
    free(yp);
    free(ym);
    return rc;
}
