/* Static trim with KINSOL (MODEL.md 4): the equilibrium of the whole vehicle on the road at t = 0.
 * Unknowns: the 7 ride positions and one pressure per static group. Equations: the 7 force and
 * moment balances and, per group, conservation of the fluid charged at design height (oil volume
 * at design density plus the polytropic gas). Invariant: the result is an exact equilibrium of
 * sim_eval (zero flows because each group shares one pressure, zero velocities). */
#include <kinsol/kinsol.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <string.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "io/model_files.h"
#include "solver/sim.h"

typedef struct { sim *S; double *y; double *ydot; } trim_data;

static void fill_state(const sim *S, const double *u, double *y) {
    memset(y, 0, (size_t)S->L.n * sizeof *y);
    for (int i = 0; i < VH_NPOS; i++) y[S->L.pos + i] = u[i];
    for (int k = 0; k < S->net.nnode; k++) y[S->L.p + k] = u[VH_NPOS + S->net.node[k].group];
}

static int trim_residual(N_Vector uv, N_Vector fv, void *user) {
    trim_data *d = user;
    sim *S = d->S;
    const double *u = N_VGetArrayPointer(uv);
    double *f = N_VGetArrayPointer(fv);
    fill_state(S, u, d->y);
    if (sim_eval(S, 0.0, d->y, d->ydot, NULL) != 0) return 1;
    const double *acc = d->ydot + S->L.vel;
    f[VH_Z] = S->vm.m * acc[VH_Z];
    f[VH_PHI] = S->vm.Ixx * acc[VH_PHI];
    f[VH_THETA] = S->vm.Iyy * acc[VH_THETA];
    for (int c = 0; c < IH_NCORNER; c++) f[VH_ZU + c] = S->vm.mu[c] * acc[VH_ZU + c];
    double defl[IH_NCORNER], ddefl, rest[VH_NPOS] = { 0 }, zero[IH_NCORNER] = { 0 };
    for (int c = 0; c < IH_NCORNER; c++) vh_corner_kinematics(&S->vm, u, rest, c, &defl[c], &ddefl);
    for (int g = 0; g < S->net.ngroup; g++) f[VH_NPOS + g] = 0.0;
    for (int k = 0; k < S->net.nnode; k++) {
        const fl_node *n = &S->net.node[k];
        f[VH_NPOS + n->group] += fl_node_inventory(&S->net, n, u[VH_NPOS + n->group], defl) -
                                 fl_node_inventory(&S->net, n, n->p_design_Pa, zero);
    }
    return 0;
}

/* Start from the design height with the tyres carrying the static axle loads. */
static void initial_guess(const sim *S, double *u) {
    const ih_vehicle_def *v = &S->veh;
    double L = v->lf_m + v->lr_m, zu[IH_NCORNER];
    for (int c = 0; c < IH_NCORNER; c++) {
        double share = c < 2 ? v->lr_m / L : v->lf_m / L;
        double W = 0.5 * v->mass_kg * IH_G_MPS2 * share + S->vm.mu[c] * IH_G_MPS2;
        zu[c] = -W / S->vm.kt[c];
        u[VH_ZU + c] = zu[c];
    }
    double zf = 0.5 * (zu[0] + zu[1]), zr = 0.5 * (zu[2] + zu[3]);
    u[VH_THETA] = (zr - zf) / L;
    u[VH_Z] = zf + v->lf_m * u[VH_THETA];
    u[VH_PHI] = 0.0;
    for (int k = 0; k < S->net.nnode; k++) u[VH_NPOS + S->net.node[k].group] = S->net.node[k].p_design_Pa;
}

static void set_scales(const sim *S, double *us, double *fs) {
    double W = S->vm.m * IH_G_MPS2;
    for (int i = 0; i < VH_NPOS; i++) { us[i] = 10.0; fs[i] = 1.0 / W; }
    double gvol[FL_MAX_NODES] = { 0 };
    for (int k = 0; k < S->net.nnode; k++) {
        const fl_node *n = &S->net.node[k];
        us[VH_NPOS + n->group] = 1.0 / (n->p_design_Pa + IH_PATM_PA);
        gvol[n->group] += n->C0_m3;
    }
    for (int g = 0; g < S->net.ngroup; g++) fs[VH_NPOS + g] = 1.0 / gvol[g];
}

#define KCHECK(call)                                                                  \
    do {                                                                              \
        int kflag_ = (call);                                                          \
        if (kflag_ < 0) { ih_set_error("trim: %s failed (flag %d)", #call, kflag_); goto done; } \
    } while (0)

int sim_trim(sim *S, double *y) {
    int n = VH_NPOS + S->net.ngroup, rc = -1;
    S->trimming = 1; /* the static equilibrium is the ride core's; handling terms start after it */
    SUNContext ctx = NULL;
    N_Vector u = NULL, us = NULL, fsc = NULL, yw = NULL, ydw = NULL;
    SUNMatrix J = NULL;
    SUNLinearSolver LS = NULL;
    void *kmem = NULL;
    if (SUNContext_Create(NULL, &ctx) != 0) { ih_set_error("trim: cannot create a SUNDIALS context"); return -1; }
    u = N_VNew_Serial(n, ctx);
    us = N_VNew_Serial(n, ctx);
    fsc = N_VNew_Serial(n, ctx);
    yw = N_VNew_Serial(S->L.n, ctx);
    ydw = N_VNew_Serial(S->L.n, ctx);
    if (!u || !us || !fsc || !yw || !ydw) { ih_set_error("trim: out of memory"); goto done; }
    trim_data d = { S, N_VGetArrayPointer(yw), N_VGetArrayPointer(ydw) };
    initial_guess(S, N_VGetArrayPointer(u));
    set_scales(S, N_VGetArrayPointer(us), N_VGetArrayPointer(fsc));
    kmem = KINCreate(ctx);
    if (!kmem) { ih_set_error("trim: KINCreate failed"); goto done; }
    KCHECK(KINInit(kmem, trim_residual, u));
    KCHECK(KINSetUserData(kmem, &d));
    J = SUNDenseMatrix(n, n, ctx);
    LS = SUNLinSol_Dense(u, J, ctx);
    if (!J || !LS) { ih_set_error("trim: out of memory"); goto done; }
    KCHECK(KINSetLinearSolver(kmem, LS, J));
    KCHECK(KINSetMaxSetupCalls(kmem, 1));
    KCHECK(KINSetFuncNormTol(kmem, 1e-13));
    KCHECK(KINSetScaledStepTol(kmem, 1e-15));
    KCHECK(KINSetNumMaxIters(kmem, 200));
    int flag = KINSol(kmem, u, KIN_LINESEARCH, us, fsc);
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
