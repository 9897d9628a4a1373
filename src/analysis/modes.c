/* Modal analysis of the linearised model (modes.h). Invariants: the eigenvalues are those of the
 * linear model's A (LAPACK dgeev); a complex pair is one mode; its label follows from its shape
 * (the distribution of its kinetic energy over the mechanical DOF, and the wheels' phases), so the
 * same shape is named alike in every configuration. */
#include "analysis/modes.h"

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"

void dgeev_(const char *jobvl, const char *jobvr, const int *n, double *a, const int *lda, double *wr, double *wi,
            double *vl, const int *ldvl, double *vr, const int *ldvr, double *work, const int *lwork, int *info);

static const char *const body_name[3] = { "bounce", "roll", "pitch" };

static int cmp_mode(const void *a, const void *b) {
    double x = ((const md_mode *)a)->f_Hz, y = ((const md_mode *)b)->f_Hz;
    return (x > y) - (x < y);
}

/* The mass of each mechanical DOF: body mass and inertias, the wheels' masses. */
static void dof_masses(const sim *S, double m[VH_NPOS_MAX]) {
    m[VH_Z] = S->vm.m;
    m[VH_PHI] = S->vm.Ixx;
    m[VH_THETA] = S->vm.Iyy;
    for (int c = 0; c < S->vm.ns; c++) m[VH_ZU + c] = S->vm.mu[c];
}

/* Label of a wheel-hop shape of na > 2 axles: whether the wheels of the axle with the most of
 * their energy move apart (roll) or together (bounce), and that axle when it alone holds the
 * energy (no other above 0.3 of it, as hop_label's two): hop_axle2_roll, else hop_roll. */
static void hop_label_n(int na, const double complex *v, const double *e, char *out, size_t len) {
    int k = 0, shared = 0;
    for (int a = 1; a < na; a++)
        if (e[2 * a] + e[2 * a + 1] > e[2 * k] + e[2 * k + 1]) k = a;
    for (int a = 0; a < na; a++) shared += a != k && e[2 * a] + e[2 * a + 1] > 0.3 * (e[2 * k] + e[2 * k + 1]);
    int roll = cabs(v[2 * k] - v[2 * k + 1]) > cabs(v[2 * k] + v[2 * k + 1]);
    if (shared) snprintf(out, len, "hop_%s", roll ? "roll" : "bounce");
    else snprintf(out, len, "hop_axle%c_%s", (char)('1' + k % 9), roll ? "roll" : "bounce");
}

/* Label of a wheel-hop shape from the wheels' complex velocities v (fl fr rl rr) and their energy. */
static void hop_label(const double complex *v, const double *e, char *out, size_t len) {
    double front = e[0] + e[1], rear = e[2] + e[3];
    double complex rf = v[0] - v[1], rr = v[2] - v[3], bf = v[0] + v[1], br = v[2] + v[3];
    int roll_f = cabs(rf) > cabs(bf), roll_r = cabs(rr) > cabs(br);
    if (fmin(front, rear) > 0.3 * fmax(front, rear)) { /* both axles */
        if (roll_f && roll_r) snprintf(out, len, creal(rf * conj(rr)) < 0 ? "hop_warp" : "hop_roll");
        else if (!roll_f && !roll_r) snprintf(out, len, creal(bf * conj(br)) < 0 ? "hop_pitch" : "hop_bounce"); /* axles opposed */
        else snprintf(out, len, "hop_mixed");
        return;
    }
    int rear_axle = rear > front;
    snprintf(out, len, "hop_%s_%s", rear_axle ? "rear" : "front", (rear_axle ? roll_r : roll_f) ? "roll" : "bounce");
}

/* Shares and label of the mode whose eigenvector is vr + j vi (states). */
static void shape(const sim *S, const ln_model *M, const double *y0, const double *vr, const double *vi, md_mode *md) {
    double mass[VH_NPOS_MAX], e[VH_NPOS_MAX], ke = 0.0;
    double complex v[VH_NPOS_MAX];
    dof_masses(S, mass);
    for (int i = 0; i < S->vm.npos; i++) {
        v[i] = vr[S->L.vel + i] + I * vi[S->L.vel + i];
        e[i] = 0.5 * mass[i] * creal(v[i] * conj(v[i]));
        ke += e[i];
    }
    for (int i = 0; i < S->vm.npos; i++) md->share[i] = ke > 0 ? e[i] / ke : 0.0;
    /* compression energies of the nodes: c |dp|^2 / 2, dp from the pressure outputs */
    double defl[IH_MAX_STATION], dd, e_oil = 0.0, e_gas = 0.0;
    for (int c = 0; c < S->vm.ns; c++) vh_corner_kinematics(&S->vm, y0 + S->L.pos, y0 + S->L.vel, c, &defl[c], &dd);
    int np = ln_output(M, "z_m") + 6 + 3 * S->vm.ns;
    for (int k = 0; k < S->net.nnode; k++) {
        double complex dp = 0.0;
        for (int j = 0; j < M->nx; j++) dp += M->C[np + k + (size_t)j * M->ny] * (vr[j] + I * vi[j]);
        double en = 0.5 * fl_node_capacitance(&S->net, k, y0 + S->L.p, defl) * creal(dp * conj(dp));
        if (S->net.node[k].Vg0_m3 > 0.0) e_gas += en;
        else e_oil += en;
    }
    md->fluid = e_oil / (e_oil + e_gas + ke);
    if (md->fluid > 0.5) { snprintf(md->dof, sizeof md->dof, "fluid"); return; }
    double body = md->share[VH_Z] + md->share[VH_PHI] + md->share[VH_THETA];
    if (body >= 0.5) {
        int k = 0;
        for (int i = 1; i < 3; i++)
            if (md->share[i] > md->share[k]) k = i;
        snprintf(md->dof, sizeof md->dof, "%s", body_name[k]);
        return;
    }
    if (S->vm.na == 2) hop_label(v + VH_ZU, e + VH_ZU, md->dof, sizeof md->dof);
    else hop_label_n(S->vm.na, v + VH_ZU, e + VH_ZU, md->dof, sizeof md->dof);
}

int md_modes_of(const sim *S, const ln_model *M, const double *y0, double fmax, md_mode *out, int max) {
    int n = M->nx, lwork = 8 * n, info = 0, count = -1, one = 1;
    double *J = malloc((size_t)n * n * sizeof *J), *vr = malloc((size_t)n * n * sizeof *vr);
    double *wr = malloc((size_t)n * sizeof *wr), *wi = malloc((size_t)n * sizeof *wi);
    double *work = malloc((size_t)lwork * sizeof *work), vl[1];
    if (!J || !vr || !wr || !wi || !work) { ih_set_error("modes: out of memory"); goto done; }
    memcpy(J, M->A, (size_t)n * n * sizeof *J);
    dgeev_("N", "V", &n, J, &n, wr, wi, vl, &one, vr, &n, work, &lwork, &info);
    if (info != 0) { ih_set_error("modes: LAPACK dgeev failed (info %d)", info); goto done; }
    count = 0;
    for (int i = 0; i < n && count < max; i++) {
        /* one of each conjugate pair (the next column); real roots, and pairs slower than 0.05 Hz (the
         * creep of the oil between the gas springs), do not oscillate */
        if (!(wi[i] > 2 * M_PI * 0.05)) { if (wi[i] > 0) i++; continue; }
        double w = hypot(wr[i], wi[i]);
        if (w / (2 * M_PI) <= fmax) {
            md_mode *md = &out[count++];
            md->f_Hz = w / (2 * M_PI);
            md->zeta = -wr[i] / w;
            md->re = wr[i];
            md->im = wi[i];
            shape(S, M, y0, vr + (size_t)i * n, vr + (size_t)(i + 1) * n, md);
        }
        i++;
    }
    qsort(out, (size_t)count, sizeof *out, cmp_mode);
done:
    free(J), free(vr), free(wr), free(wi), free(work);
    return count;
}

int md_modes(sim *S, const double *y0, double fmax, md_mode *out, int max) {
    ln_model M;
    if (ln_linearize(S, y0, &M) != 0) return -1;
    int n = md_modes_of(S, &M, y0, fmax, out, max);
    ln_free(&M);
    return n;
}
