/* Jacobian of the model: analytic for the ride core; a handling model adds its tyre and planar
 * terms (handling_jacobian below: per-wheel difference quotients of the tyre, the rest by hand).
 * Invariants: every entry is the chain rule through the same laws sim_eval evaluates (corner
 * kinematics, tyre, stops, bars, strut force, the fluid network), each taken from the module that
 * owns the law, so the two cannot drift apart unnoticed (tests/test_jacobian.c compares this matrix
 * with central differences of sim_eval); the kinematic rows x' = v are exact unit entries, as the
 * condensed LU (lu.c) requires; J is dense column-major, J[row + col n]. */
#include <math.h>
#include <string.h>

#include "fluid/seal.h"
#include "solver/sim.h"

/* d defl_c / d pos_j (and d ddefl_c / d vel_j): z_b = z + y phi - x theta, defl = the strut
 * point's height on the axle beam (vh_corner_kinematics) - z_b. */
static void kinematic_gain(const vh_model *vm, double D[IH_MAX_STATION][VH_NPOS_MAX]) {
    memset(D, 0, sizeof(double) * IH_MAX_STATION * VH_NPOS_MAX);
    for (int c = 0; c < vm->ns; c++) {
        D[c][VH_Z] = -1.0;
        D[c][VH_PHI] = -vm->y[c];
        D[c][VH_THETA] = vm->x[c];
        D[c][VH_ZU + c] = vm->lever_self[c / 2];
        D[c][VH_ZU + (c ^ 1)] = vm->lever_other[c / 2];
    }
}

/* Rows of the accelerations: through the strut forces fs (stops, bars, chamber pressures by the
 * inventories and the container volumes) and the tyre loads fz (tyre compression and its rate). */
static void mechanical_rows(const sim *S, const fl_slopes *sl, const double *p, const double defl[IH_MAX_STATION],
                            const double ddefl[IH_MAX_STATION], const double kt[IH_MAX_STATION], const double ct[IH_MAX_STATION],
                            const double D[IH_MAX_STATION][VH_NPOS_MAX], double *J) {
    const vh_model *vm = &S->vm;
    const sim_layout *L = &S->L;
    int n = L->n, nn = S->net.nnode;
    double gs[VH_NPOS_MAX][IH_MAX_STATION], gz[VH_NPOS_MAX][IH_MAX_STATION], K[IH_MAX_STATION][IH_MAX_STATION];
    double dfs[IH_MAX_STATION][VH_NPOS_MAX]; /* d fs_c / d pos_j */
    double dF_dv[IH_MAX_STATION][FL_MAX_NODES], dF_dd[IH_MAX_STATION][IH_MAX_STATION];
    double cf[IH_MAX_STATION] = { 0 }; /* d (seal friction of c) / d ddefl_c (N s/m) */
    vh_ride_accel_gain(vm, gs, gz);
    vh_bar_gain(vm, K);
    for (int c = 0; c < S->vm.ns; c++) {
        double ks = vh_stop_stiffness(vm, c, defl[c]);
        fl_strut_force_slopes(&S->net, sl, c, dF_dv[c], dF_dd[c]);
        if (S->seal[c]) { /* friction F(ddefl, p1_abs): its load through the bore pressure's slopes */
            int n1 = S->net.chamber[c][1];
            double fp;
            fl_seal_force(&S->susp.strut[c], ddefl[c], p[n1] + IH_PATM_PA, &cf[c], &fp);
            dF_dv[c][n1] += fp * sl->dv[n1];
            for (int k = 0; k < S->vm.ns; k++) dF_dd[c][k] += fp * sl->dC[n1] * fl_node_dC(&S->net.node[n1], k);
        }
        for (int j = 0; j < S->vm.npos; j++) {
            dfs[c][j] = ks * D[c][j];
            for (int k = 0; k < S->vm.ns; k++) dfs[c][j] += (K[c][k] + dF_dd[c][k]) * D[k][j];
        }
    }
    for (int i = 0; i < S->vm.npos; i++) {
        int row = L->vel + i;
        for (int j = 0; j < S->vm.npos; j++) {
            double s = 0.0;
            for (int c = 0; c < S->vm.ns; c++) s += gs[i][c] * dfs[c][j];
            J[row + (L->pos + j) * n] = s;
            double sv = 0.0; /* the seals' friction by the velocities, through the deflection rates */
            for (int c = 0; c < S->vm.ns; c++) sv += gs[i][c] * cf[c] * D[c][j];
            J[row + (L->vel + j) * n] = sv;
        }
        for (int c = 0; c < S->vm.ns; c++) { /* fz_c(zr - zu_c, rate - vzu_c) */
            J[row + (L->pos + VH_ZU + c) * n] -= gz[i][c] * kt[c];
            J[row + (L->vel + VH_ZU + c) * n] -= gz[i][c] * ct[c];
            for (int k = 0; k < nn; k++) J[row + (L->p + k) * n] += gs[i][c] * dF_dv[c][k]; /* fs_c = p1 A1 - p3 A3 */
            const fl_node *n3 = &S->net.node[S->net.chamber[c][3]]; /* a thermal annulus gas (p1 is oil's) */
            if (n3->thermal) J[row + (L->th + n3->th) * n] -= gs[i][c] * S->net.A3[c] * sl->dT[S->net.chamber[c][3]];
        }
    }
}

/* ---- handling terms (sim.c handling_terms), by the chain rule through the tyres ----
 * Each wheel's tyre (hd_wheel_eval: slips, Magic Formula, rolling radius, the frame rotation by
 * the steer angle) is a function of eight inputs z = (u, v, r, omega_c, Fz_c, d_c, kappa_c,
 * alpha_c); its slopes by z are forward difference quotients of hd_wheel_eval alone (at most 8
 * tyre evaluations per wheel, against a full right-hand side per group of columns), and
 * everything around the tyres (the sums of forces and moments, Newton-Euler, the load transfer,
 * wheel spin, relaxation, brakes) is differentiated by hand from the same equations. */

#define HJ_NZ 8   /* wheel inputs */
#define HJ_NO 8   /* wheel outputs used: fxv, fyv, fx, Re, vcx, kappa_ss, alpha_ss, (spare) */
#define HJ_NC 10  /* state columns a wheel depends on */
enum { Z_U, Z_V, Z_R, Z_OM, Z_FZ, Z_D, Z_KR, Z_AR };
enum { O_FXV, O_FYV, O_FX, O_RE, O_VCX, O_KSS, O_ASS };

static void wheel_outputs(const hd_wheel *w, double o[HJ_NO]) {
    o[O_FXV] = w->fxv;
    o[O_FYV] = w->fyv;
    o[O_FX] = w->fx;
    o[O_RE] = w->Re;
    o[O_VCX] = w->vcx;
    o[O_KSS] = w->kappa_ss;
    o[O_ASS] = w->alpha_ss;
    o[7] = 0.0;
}

/* The forward difference step of input z: sqrt(unit roundoff) max(|z|, typical size), as
 * represented in floating point; the typical sizes are 1 m/s, 1 rad/s, 1 kN, 1 mm and 0.01. */
static double wheel_step(double z, int k) {
    static const double typ[HJ_NZ] = { 1.0, 1.0, 1.0, 1.0, 1e3, 1e-3, 1e-2, 1e-2 };
    double h = 1.4901161193847656e-08 * fmax(fabs(z), typ[k]);
    return (z + h) - z;
}

static void eval_wheel(const sim *S, int c, const double z[HJ_NZ], double delta, int relax, hd_wheel *w) {
    hd_wheel_eval(&S->hd, c, z[Z_U], z[Z_V], z[Z_R], z[Z_OM], delta, z[Z_FZ], z[Z_D], S->scn.friction,
                  relax ? &z[Z_KR] : NULL, relax ? &z[Z_AR] : NULL, w);
}

/* Tyre load and compression of wheel c at y (as sim_eval computes them) */
static void tyre_load(const sim *S, double t, const double *y, int c, double *fz, double *d) {
    const double *pos = y + S->L.pos, *vel = y + S->L.vel;
    double rate, zr = sim_road_under(S, t, y, c, &rate);
    if (S->lin_u) { zr += S->lin_u[SIM_U_ROAD + c]; rate += S->lin_u[SIM_U_ROAD_RATE(S->vm.ns) + c]; }
    *d = zr - pos[VH_ZU + c];
    *fz = vh_tyre_force(&S->vm, c, *d, rate - vel[VH_ZU + c]);
}

/* d (wheel output) / d (state column) of wheel c: dW[o][k] along cols[k]; also the load and
 * compression at y. The road under the wheel moves with X and its rate with X, psi, u, v: those
 * entries of Fz and d are difference quotients of the road too (zero on a flat road). */
static void wheel_slopes(sim *S, double t, const double *y, int c, double delta, int cols[HJ_NC],
                         double dW[HJ_NO][HJ_NC], hd_wheel *w0, double *fz0, double *d0) {
    const sim_layout *L = &S->L;
    int relax = L->rel >= 0, nz = relax ? HJ_NZ : Z_KR;
    double z[HJ_NZ], o0[HJ_NO], o[HJ_NO], dWz[HJ_NO][HJ_NZ], dz[HJ_NZ][HJ_NC];
    double fz, d;
    tyre_load(S, t, y, c, &fz, &d);
    *fz0 = fz;
    *d0 = d;
    z[Z_U] = y[L->vel + L->ix];
    z[Z_V] = y[L->vel + L->iy];
    z[Z_R] = y[L->vel + L->ipsi];
    z[Z_OM] = y[L->w + c];
    z[Z_FZ] = fz;
    z[Z_D] = d;
    z[Z_KR] = relax ? y[L->rel + c] : 0.0;
    z[Z_AR] = relax ? y[L->rel + S->vm.ns + c] : 0.0;
    eval_wheel(S, c, z, delta, relax, w0);
    wheel_outputs(w0, o0);
    memset(dWz, 0, sizeof dWz);
    for (int k = 0; k < nz; k++) {
        double zk = z[k], h = wheel_step(zk, k);
        hd_wheel w;
        z[k] = zk + h;
        eval_wheel(S, c, z, delta, relax, &w);
        z[k] = zk;
        wheel_outputs(&w, o);
        for (int i = 0; i < HJ_NO; i++) dWz[i][k] = (o[i] - o0[i]) / h;
    }
    /* the state columns and d z / d column */
    enum { C_U, C_V, C_R, C_OM, C_ZU, C_VZU, C_X, C_PSI, C_KR, C_AR };
    cols[C_U] = L->vel + L->ix;
    cols[C_V] = L->vel + L->iy;
    cols[C_R] = L->vel + L->ipsi;
    cols[C_OM] = L->w + c;
    cols[C_ZU] = L->pos + VH_ZU + c;
    cols[C_VZU] = L->vel + VH_ZU + c;
    cols[C_X] = L->pos + L->ix;
    cols[C_PSI] = L->pos + L->ipsi;
    cols[C_KR] = relax ? L->rel + c : -1;
    cols[C_AR] = relax ? L->rel + S->vm.ns + c : -1;
    memset(dz, 0, sizeof dz);
    dz[Z_U][C_U] = dz[Z_V][C_V] = dz[Z_R][C_R] = dz[Z_OM][C_OM] = 1.0;
    dz[Z_KR][C_KR] = dz[Z_AR][C_AR] = 1.0;
    double kt, ct, rate;
    sim_road_under(S, t, y, c, &rate); /* the compression d came from tyre_load */
    if (S->lin_u) rate += S->lin_u[SIM_U_ROAD_RATE(S->vm.ns) + c];
    vh_tyre_force_slope(&S->vm, c, d, rate - y[L->vel + VH_ZU + c], &kt, &ct); /* Fz(d, d' - vzu) */
    dz[Z_FZ][C_ZU] = -kt;
    dz[Z_FZ][C_VZU] = -ct;
    dz[Z_D][C_ZU] = -1.0;
    double yt[SIM_JAC_MAXN];
    memcpy(yt, y, sizeof(double) * (size_t)L->n);
    const int road_cols[4] = { C_X, C_PSI, C_U, C_V };
    for (int k = 0; k < 4; k++) {
        int j = cols[road_cols[k]];
        double yj = y[j], h = wheel_step(yj, Z_U), fzp, dp;
        yt[j] = yj + h;
        tyre_load(S, t, yt, c, &fzp, &dp);
        yt[j] = yj;
        dz[Z_FZ][road_cols[k]] += (fzp - fz) / h;
        dz[Z_D][road_cols[k]] += (dp - d) / h;
    }
    for (int i = 0; i < HJ_NO; i++)
        for (int m = 0; m < HJ_NC; m++) {
            double a = 0.0;
            for (int k = 0; k < nz; k++) a += dWz[i][k] * dz[k][m];
            dW[i][m] = a;
        }
}

/* Adds the handling terms to J, which holds the ride model's (the ride rows with the external
 * loads at zero, the road under the wheels frozen in X). */
static void handling_jacobian(sim *S, double t, const double *y, double *J) {
    const sim_layout *L = &S->L;
    const hd_model *h = &S->hd;
    const vh_model *vm = &S->vm;
    int n = L->n;
    const double *pos = y + L->pos, *vel = y + L->vel;
    double u = vel[L->ix], v = vel[L->iy], r = vel[L->ipsi], psi = pos[L->ipsi];
    double dsw = dr_handwheel_deg(&S->dr, t) + (S->lin_u ? S->lin_u[SIM_U_STEER(S->vm.ns)] * 180.0 / M_PI : 0.0);
    double dFx[SIM_JAC_MAXN] = { 0 }, dFy[SIM_JAC_MAXN] = { 0 }, dMz[SIM_JAC_MAXN] = { 0 };
    int cols[IH_MAX_STATION][HJ_NC];
    double dW[IH_MAX_STATION][HJ_NO][HJ_NC], fz[IH_MAX_STATION], d[IH_MAX_STATION];
    hd_wheel w[IH_MAX_STATION];
    double delta[IH_MAX_AXLE]; /* each axle's road-wheel steer */
    for (int a = 0; a < h->na; a++) delta[a] = hd_road_steer(h, a, dsw);
    for (int c = 0; c < S->vm.ns; c++) {
        wheel_slopes(S, t, y, c, delta[c / 2], cols[c], dW[c], &w[c], &fz[c], &d[c]);
        for (int m = 0; m < HJ_NC; m++) {
            int j = cols[c][m];
            if (j < 0) continue;
            /* Fx = sum fxv, Fy = sum fyv, Mz = sum (xw fyv - yw fxv) */
            dFx[j] += dW[c][O_FXV][m];
            dFy[j] += dW[c][O_FYV][m];
            dMz[j] += h->xw[c] * dW[c][O_FYV][m] - h->yw[c] * dW[c][O_FXV][m];
        }
    }
    /* Newton-Euler (sim.c): ay = (Izz Fy - M xc Mz) / det, dr/dt = (M Mz - M xc Fy) / det,
     * ax = Fx / M + xc r^2 */
    double det = h->M * h->Izz - h->M * h->M * h->xc * h->xc;
    double dax[SIM_JAC_MAXN], day[SIM_JAC_MAXN], drd[SIM_JAC_MAXN];
    for (int j = 0; j < n; j++) {
        dax[j] = dFx[j] / h->M;
        day[j] = (h->Izz * dFy[j] - h->M * h->xc * dMz[j]) / det;
        drd[j] = (h->M * dMz[j] - h->M * h->xc * dFy[j]) / det;
    }
    dax[L->vel + L->ipsi] += 2.0 * h->xc * r;
    int pX = L->pos + L->ix, pY = L->pos + L->iy, pP = L->pos + L->ipsi;
    int vX = L->vel + L->ix, vY = L->vel + L->iy, vP = L->vel + L->ipsi;
#define JA(i, j) J[(i) + (size_t)(j) * n]
    /* X' = u cos psi - v sin psi, Y' = u sin psi + v cos psi, psi' = r */
    JA(pX, vX) += cos(psi);
    JA(pX, vY) -= sin(psi);
    JA(pX, pP) += -u * sin(psi) - v * cos(psi);
    JA(pY, vX) += sin(psi);
    JA(pY, vY) += cos(psi);
    JA(pY, pP) += u * cos(psi) - v * sin(psi);
    JA(pP, vP) += 1.0;
    /* u' = ax + v r, v' = ay - u r, r' = dr/dt */
    for (int j = 0; j < n; j++) {
        JA(vX, j) += dax[j];
        JA(vY, j) += day[j];
        JA(vP, j) += drd[j];
    }
    JA(vX, vY) += r;
    JA(vX, vP) += v;
    JA(vY, vX) -= r;
    JA(vY, vP) -= u;
    /* the loads on the ride core (sim.c handling_terms; vh_ride_accel adds Mx / Ixx, My / Iyy
     * and fw_c / m_u,c): Mx = kmx ay + ms g (h_cg - h_ra)(phi - phi0),
     * My = -ms (h_cg - h_pc) ax + ms g (h_cg - h_pc)(theta - theta0), fw from ay and ax */
    double kmx = h->kmx, kmy = -h->ms * (h->h_cg - h->h_pc);
    double kfx = -(h->ms * h->h_pc + 2 * h->mur) / h->L;
    double kfy[IH_MAX_AXLE]; /* each axle's geometric lateral transfer per unit a_y (sim.c's dfy) */
    for (int a = 0; a < h->na; a++) kfy[a] = (h->ms_axle[a] * h->h_rc[a] + 2 * h->mu_axle[a] * h->R0[2 * a]) / h->track[a];
    int rPhi = L->vel + VH_PHI, rTh = L->vel + VH_THETA;
    for (int j = 0; j < n; j++) {
        JA(rPhi, j) += kmx * day[j] / vm->Ixx;
        JA(rTh, j) += kmy * dax[j] / vm->Iyy;
        for (int a = 0; a < h->na; a++) {
            double sx = h->fx_wheel[a];
            JA(L->vel + VH_ZU + 2 * a, j) += (kfy[a] * day[j] + sx * kfx * dax[j]) / vm->mu[2 * a];
            JA(L->vel + VH_ZU + 2 * a + 1, j) += (-kfy[a] * day[j] + sx * kfx * dax[j]) / vm->mu[2 * a + 1];
        }
    }
    JA(rPhi, L->pos + VH_PHI) += h->ms * IH_G_MPS2 * (h->h_cg - h->h_ra) / vm->Ixx;
    JA(rTh, L->pos + VH_THETA) += h->ms * IH_G_MPS2 * (h->h_cg - h->h_pc) / vm->Iyy;
    /* the tyre load's dependence on the road under the wheel as it moves (X, psi, u, v): the ride
     * rows hold only its zu and vzu entries */
    for (int c = 0; c < S->vm.ns; c++) {
        double yt[SIM_JAC_MAXN];
        memcpy(yt, y, sizeof(double) * (size_t)n);
        const int rc[4] = { pX, pP, vX, vY };
        for (int k = 0; k < 4; k++) {
            int j = rc[k];
            double yj = y[j], hh = wheel_step(yj, Z_U), fzp, dp;
            yt[j] = yj + hh;
            tyre_load(S, t, yt, c, &fzp, &dp);
            yt[j] = yj;
            JA(L->vel + VH_ZU + c, j) += (fzp - fz[c]) / hh / vm->mu[c];
        }
    }
    /* wheel spin: Iw omega' = Td_a - Tb - fx Re, Tb = T_brake tanh(omega / 0.5); the drive torque
     * Td_a = hd_drive_torque(F) (the PI speed control, piecewise) by difference quotients of it in
     * u and I, axle by axle */
    double dTd_du[IH_MAX_AXLE], dTd_dI[IH_MAX_AXLE], ddI_du, ddI_dI;
    {
        double yt[SIM_JAC_MAXN], dI0, dIu, dII;
        double F0 = sim_drive_force(S, t, y, &dI0);
        memcpy(yt, y, sizeof(double) * (size_t)n);
        double hu = wheel_step(u, Z_U);
        yt[vX] = u + hu;
        double Fu = sim_drive_force(S, t, yt, &dIu);
        yt[vX] = u;
        double I0 = y[L->pi], hI = wheel_step(I0, Z_U);
        yt[L->pi] = I0 + hI;
        double FI = sim_drive_force(S, t, yt, &dII);
        ddI_du = (dIu - dI0) / hu;
        ddI_dI = (dII - dI0) / hI;
        for (int a = 0; a < h->na; a++) {
            double T0 = hd_drive_torque(h, a, F0);
            dTd_du[a] = (hd_drive_torque(h, a, Fu) - T0) / hu;
            dTd_dI[a] = (hd_drive_torque(h, a, FI) - T0) / hI;
        }
    }
    for (int c = 0; c < S->vm.ns; c++) {
        int a = c / 2, row = L->w + c;
        double Iw = h->Iw[c], om = y[L->w + c], th = tanh(om / 0.5), Tbk = y[L->brk + a];
        for (int m = 0; m < HJ_NC; m++) {
            int j = cols[c][m];
            if (j < 0) continue;
            JA(row, j) -= (dW[c][O_FX][m] * w[c].Re + w[c].fx * dW[c][O_RE][m]) / Iw;
        }
        JA(row, L->brk + a) -= th / Iw;
        JA(row, L->w + c) -= Tbk * (1.0 - th * th) / 0.5 / Iw;
        if (h->drive_share[a] != 0.0) {
            JA(row, vX) += dTd_du[a] / Iw;
            JA(row, L->pi) += dTd_dI[a] / Iw;
        }
        if (L->rel < 0) continue;
        /* relaxation (Pacejka 7.2): kappa' = vt / sigma (kappa_ss - kappa), vt = sqrt(vcx^2 + VXLOW^2) */
        double vx2 = h->tyre[a].VXLOW * h->tyre[a].VXLOW, vt = sqrt(w[c].vcx * w[c].vcx + vx2);
        for (int s = 0; s < 2; s++) {
            double sigma = s == 0 ? h->relax_long[a] : h->relax_lat[a];
            if (!(sigma > 0)) continue;
            int rrow = L->rel + s * S->vm.ns + c, oss = s == 0 ? O_KSS : O_ASS;
            double gap = s == 0 ? w[c].kappa_ss - w[c].kappa : w[c].alpha_ss - w[c].alpha;
            for (int m = 0; m < HJ_NC; m++) {
                int j = cols[c][m];
                if (j < 0) continue;
                double dvt = w[c].vcx / vt * dW[c][O_VCX][m];
                JA(rrow, j) += (dvt * gap + vt * dW[c][oss][m]) / sigma;
            }
            JA(rrow, rrow) -= vt / sigma;
        }
    }
    /* brake lag: T' = (T_demand(t) - T) / lag; the PI integral */
    for (int a = 0; a < h->na; a++) JA(L->brk + a, L->brk + a) -= 1.0 / S->veh.brake_lag_s;
    JA(L->pi, vX) += ddI_du;
    JA(L->pi, L->pi) += ddI_dI;
#undef JA
}

int sim_jacobian(sim *S, double t, const double *y, const double *ydot, double *J) {
    (void)ydot;
    if (S->handling && S->trimming) return -1;
    if (S->L.n > SIM_JAC_MAXN) return -1;
    const sim_layout *L = &S->L;
    const vh_model *vm = &S->vm;
    int n = L->n;
    const double *pos = y + L->pos, *vel = y + L->vel;
    double p[FL_MAX_NODES], defl[IH_MAX_STATION], ddefl[IH_MAX_STATION], kt[IH_MAX_STATION], ct[IH_MAX_STATION];
    double D[IH_MAX_STATION][VH_NPOS_MAX], dr[FL_MAX_NODES + FL_MAX_EDGES][IH_MAX_STATION];
    fl_slopes sl;
    memset(J, 0, sizeof(double) * (size_t)n * (size_t)n);
    kinematic_gain(vm, D);
    for (int c = 0; c < S->vm.ns; c++) { /* ride: the road under the wheels depends on t alone */
        vh_corner_kinematics(vm, pos, vel, c, &defl[c], &ddefl[c]);
        double rate, zr = sim_road_under(S, t, y, c, &rate);
        vh_tyre_force_slope(vm, c, zr - pos[VH_ZU + c], rate - vel[VH_ZU + c], &kt[c], &ct[c]);
    }
    if (fl_pressures(&S->net, y + L->p, defl, p, &sl) != 0) return 1;
    for (int i = 0; i < S->vm.npos; i++) J[L->pos + i + (L->vel + i) * n] = 1.0; /* x' = v */
    mechanical_rows(S, &sl, p, defl, ddefl, kt, ct, D, J);
    fl_jac_map m = { n, L->p, L->q, L->th };
    fl_network_jacobian(&S->net, p, y + L->q, &sl, &m, J, dr);
    if (S->net.nth) fl_thermal_jacobian(&S->net, y + L->p, defl, &m, J, dr);
    for (int i = 0; i < S->net.nnode + S->net.nq + S->net.nth; i++) /* network rows by the positions, through the deflections */
        for (int j = 0; j < S->vm.npos; j++) {
            double a = 0.0;
            for (int c = 0; c < S->vm.ns; c++) a += dr[i][c] * D[c][j];
            J[L->p + i + (L->pos + j) * n] += a;
        }
    if (S->handling) handling_jacobian(S, t, y, J);
    return 0;
}

/* Positions a corner's strut deflection depends on: z, roll, pitch and the axle's two wheels. */
static void corner_support(int c, unsigned char sup[VH_NPOS_MAX]) {
    sup[VH_Z] = sup[VH_PHI] = sup[VH_THETA] = 1;
    sup[VH_ZU + c] = sup[VH_ZU + (c ^ 1)] = 1;
}

/* Positions node i's pressure depends on (through its container's deflection terms). */
static void node_support(const fl_network *net, int i, unsigned char sup[VH_NPOS_MAX]) {
    for (int k = 0; k < net->node[i].nterm; k++) corner_support(net->node[i].term[k].corner, sup);
}

/* The handling terms of handling_jacobian: the planar kinematics; the rows the tyres' forces reach
 * (u', v', r', the roll and pitch moments and the wheels' loads through ay and ax; each wheel's
 * spin and relaxed slips) by the columns every wheel's tyre depends on (u, v, r, its spin, wheel
 * height and rate, X and psi through the road, its relaxed slips); gravity on the roll and pitch;
 * brakes, drive and the PI integral. */
static void handling_pattern(const sim *S, unsigned char *mask) {
    const sim_layout *L = &S->L;
    int n = L->n, relax = L->rel >= 0;
#define MARK(r, c) (mask[(r) + (size_t)(c) * n] = 1)
    int pX = L->pos + L->ix, pY = L->pos + L->iy, pP = L->pos + L->ipsi;
    int vX = L->vel + L->ix, vY = L->vel + L->iy, vP = L->vel + L->ipsi;
    MARK(pX, vX); MARK(pX, vY); MARK(pX, pP);
    MARK(pY, vX); MARK(pY, vY); MARK(pY, pP);
    MARK(pP, vP);
    int cols[IH_MAX_STATION][HJ_NC], all[IH_MAX_STATION * HJ_NC], nall = 0;
    for (int c = 0; c < S->vm.ns; c++) {
        int cc[HJ_NC] = { vX, vY, vP, L->w + c, L->pos + VH_ZU + c, L->vel + VH_ZU + c, pX, pP,
                          relax ? L->rel + c : -1, relax ? L->rel + S->vm.ns + c : -1 };
        memcpy(cols[c], cc, sizeof cc);
        for (int m = 0; m < HJ_NC; m++) if (cc[m] >= 0) all[nall++] = cc[m];
    }
    int grows[3 + 2 + IH_MAX_STATION], ng = 0; /* rows reached through Fx, Fy, Mz */
    grows[ng++] = vX; grows[ng++] = vY; grows[ng++] = vP;
    grows[ng++] = L->vel + VH_PHI; grows[ng++] = L->vel + VH_THETA;
    for (int c = 0; c < S->vm.ns; c++) grows[ng++] = L->vel + VH_ZU + c;
    for (int i = 0; i < ng; i++)
        for (int k = 0; k < nall; k++) MARK(grows[i], all[k]);
    MARK(L->vel + VH_PHI, L->pos + VH_PHI);
    MARK(L->vel + VH_THETA, L->pos + VH_THETA);
    for (int c = 0; c < S->vm.ns; c++) {
        for (int m = 0; m < HJ_NC; m++) {
            int j = cols[c][m];
            if (j < 0) continue;
            MARK(L->w + c, j);
            if (relax) { MARK(L->rel + c, j); MARK(L->rel + S->vm.ns + c, j); }
        }
        MARK(L->w + c, L->brk + c / 2);
        MARK(L->w + c, L->pi);
    }
    for (int a = 0; a < S->vm.na; a++) MARK(L->brk + a, L->brk + a);
    MARK(L->pi, vX);
    MARK(L->pi, L->pi);
#undef MARK
}

/* The structure of sim_jacobian, term by term as it fills the matrix: the kinematic rows; the
 * accelerations by the positions (the strut forces, through every corner a strut's chambers see,
 * the bars and the stops), the wheels' tyres and the chambers' inventories; each edge's rows and
 * columns, and the node rows by the positions of their containers. */
void sim_jacobian_pattern(const sim *S, unsigned char *mask) {
    const sim_layout *L = &S->L;
    const fl_network *net = &S->net;
    int n = L->n;
#define MARK(r, c) (mask[(r) + (size_t)(c) * n] = 1)
    /* the whole diagonal: CVODE forms I - gamma J in the same storage, and SUNMatScaleAddI_Sparse
     * reallocates the matrix whenever a diagonal entry is missing from its pattern */
    for (int i = 0; i < n; i++) MARK(i, i);
    for (int i = 0; i < S->vm.npos; i++) MARK(L->pos + i, L->vel + i);
    for (int c = 0; c < S->vm.ns; c++) {
        unsigned char sup[VH_NPOS_MAX] = { 0 }; /* positions strut force c depends on */
        corner_support(c, sup);
        corner_support(c ^ 1, sup); /* the anti-roll bar */
        int nodes[2] = { net->chamber[c][1], net->chamber[c][3] };
        for (int k = 0; k < 2; k++) node_support(net, nodes[k], sup);
        int rows[VH_NPOS_MAX], nr = 0; /* accelerations strut force c enters */
        rows[nr++] = VH_Z;
        rows[nr++] = VH_PHI;
        rows[nr++] = VH_THETA;
        rows[nr++] = VH_ZU + c;
        rows[nr++] = VH_ZU + (c ^ 1);
        for (int r = 0; r < nr; r++) {
            for (int j = 0; j < S->vm.npos; j++)
                if (sup[j]) MARK(L->vel + rows[r], L->pos + j);
            for (int k = 0; k < 2; k++) {
                MARK(L->vel + rows[r], L->p + nodes[k]);
                if (net->node[nodes[k]].thermal) MARK(L->vel + rows[r], L->th + net->node[nodes[k]].th);
            }
        }
        if (S->seal[c]) { /* seal friction by the deflection rate of c */
            unsigned char sv[VH_NPOS_MAX] = { 0 };
            corner_support(c, sv);
            for (int r = 0; r < nr; r++)
                for (int j = 0; j < S->vm.npos; j++)
                    if (sv[j]) MARK(L->vel + rows[r], L->vel + j);
        }
        MARK(L->vel + VH_ZU + c, L->pos + VH_ZU + c); /* the tyre */
        MARK(L->vel + VH_ZU + c, L->vel + VH_ZU + c);
    }
    for (int k = 0; k < net->nedge; k++) {
        const fl_edge *e = &net->edge[k];
        int ra = L->p + e->a, rb = L->p + e->b;
        unsigned char sup[VH_NPOS_MAX] = { 0 };
        node_support(net, e->a, sup);
        node_support(net, e->b, sup);
        int rows[3] = { ra, rb, e->q >= 0 ? L->q + e->q : -1 };
        if (e->q >= 0) {
            int cq = L->q + e->q;
            MARK(ra, cq);
            MARK(rb, cq);
            MARK(cq, ra);
            MARK(cq, rb);
            MARK(cq, cq);
        } else {
            MARK(ra, ra);
            MARK(ra, rb);
            MARK(rb, ra);
            MARK(rb, rb);
        }
        for (int r = e->q >= 0 ? 2 : 0; r < (e->q >= 0 ? 3 : 2); r++) {
            for (int j = 0; j < S->vm.npos; j++)
                if (sup[j]) MARK(rows[r], L->pos + j);
            for (int end = 0; end < 2; end++) { /* a thermal end's pressure by its temperature */
                const fl_node *nd = &net->node[end ? e->b : e->a];
                if (nd->thermal) MARK(rows[r], L->th + nd->th);
            }
        }
    }
    for (int i = 0; i < net->nnode; i++) { /* thermal rows: T*, the node's inventory and its container */
        const fl_node *nd = &net->node[i];
        if (!nd->thermal) continue;
        int r = L->th + nd->th;
        unsigned char sup[VH_NPOS_MAX] = { 0 };
        node_support(net, i, sup);
        MARK(r, r);
        MARK(r, L->p + i);
        for (int j = 0; j < S->vm.npos; j++)
            if (sup[j]) MARK(r, L->pos + j);
    }
    if (S->handling) handling_pattern(S, mask);
#undef MARK
}
