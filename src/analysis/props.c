/* Fixed-body properties. Invariants: the body is held fixed and the struts are driven with the
 * paper's mode shapes (Fig. 14); stiffness is the central-difference derivative of the quasi-static
 * forces (incompressible oil, polytropic gas, no flow), damping the steady-flow dissipative force. */
#include "analysis/props.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fluid/statics.h"
#include "core/core.h"

const char *const pm_mode_name[4] = { "bounce", "roll", "pitch", "warp" };

/* Paper section 5.1: bounce all equal; roll fl, rl one way; pitch front one way; warp fl, rr. */
static const double shape[4][PM_NSTRUT] = { { 1, 1, 1, 1 }, { 1, -1, 1, -1 }, { 1, 1, -1, -1 }, { 1, -1, -1, 1 } };

void pm_mode_shape(pm_mode mode, double x, double defl[IH_MAX_STATION]) {
    for (int c = 0; c < PM_NSTRUT; c++) defl[c] = shape[mode][c] * x;
}

int pm_model_init(pm_model *m, const def_suspension *s, const def_vehicle *veh) {
    memset(m, 0, sizeof *m);
    m->susp = *s;
    char err[512];
    int line;
    if (s->nstrut != PM_NSTRUT) {
        ih_set_error("%s: the fixed-body properties have the paper's four-strut mode shapes; this suspension has %d "
                     "struts (valid: 4)", s->path, s->nstrut);
        return -1;
    }
    if (veh && veh->naxle != PM_NSTRUT / 2) {
        ih_set_error("%s: the fixed-body properties have the paper's four-strut mode shapes; this vehicle has %d axles "
                     "(valid: 2)", veh->path, veh->naxle);
        return -1;
    }
    if (fl_network_build(s, &m->net, err, sizeof err, &line) != 0) {
        ih_set_error("%s:%d: %s", s->path, line, err);
        return -1;
    }
    if (veh) {
        double L = veh->lf_m + veh->lr_m;
        m->m_corner[0] = 0.5 * veh->mass_kg * veh->lr_m / L;
        m->m_corner[1] = 0.5 * veh->mass_kg * veh->lf_m / L;
        for (int a = 0; a < 2; a++) m->ts[a] = veh->axle[a].strut_half_m;
        m->lf = veh->lf_m;
        m->lr = veh->lr_m;
        m->has_geometry = 1;
    } else if (s->design.present) {
        for (int a = 0; a < 2; a++) {
            m->m_corner[a] = s->design.m_corner_kg[a];
            m->ts[a] = s->design.ts_m[a];
        }
        m->lf = s->design.lf_m;
        m->lr = s->design.lr_m;
        m->has_geometry = 1;
    } else {
        m->ts[0] = m->ts[1] = 1.0; /* moments per unit lever until the geometry is known */
        m->lf = m->lr = 1.0;
    }
    return 0;
}

/* Anti-roll bar forces as in the vehicle model (src/vehicle/vehicle.c). */
int pm_forces(const pm_model *m, const double defl[IH_MAX_STATION], double F[IH_MAX_STATION]) {
    if (fl_static_forces(&m->net, defl, F) != 0) return -1;
    for (int a = 0; a < 2; a++) {
        double ts = m->ts[a], f = m->susp.bar_Nm_per_rad[a] * (defl[2 * a] - defl[2 * a + 1]) / (4.0 * ts * ts);
        F[2 * a] += f;
        F[2 * a + 1] -= f;
    }
    return 0;
}

int pm_corner_rates(const pm_model *m, pm_mode mode, double x, double d[IH_MAX_STATION]) {
    const double h = 1e-6;
    double dp[IH_MAX_STATION], dm[IH_MAX_STATION], Fp[IH_MAX_STATION], Fm[IH_MAX_STATION];
    pm_mode_shape(mode, x + h, dp);
    pm_mode_shape(mode, x - h, dm);
    if (pm_forces(m, dp, Fp) != 0 || pm_forces(m, dm, Fm) != 0) return -1;
    for (int c = 0; c < PM_NSTRUT; c++) d[c] = (Fp[c] - Fm[c]) / (2 * h);
    return 0;
}

int pm_stiffness_matrix(const pm_model *m, const double defl[IH_MAX_STATION], double K[IH_MAX_STATION][IH_MAX_STATION]) {
    const double h = 1e-6;
    for (int j = 0; j < PM_NSTRUT; j++) {
        double dp[IH_MAX_STATION], dm[IH_MAX_STATION], Fp[IH_MAX_STATION], Fm[IH_MAX_STATION];
        memcpy(dp, defl, sizeof dp);
        memcpy(dm, defl, sizeof dm);
        dp[j] += h;
        dm[j] -= h;
        if (pm_forces(m, dp, Fp) != 0 || pm_forces(m, dm, Fm) != 0) return -1;
        for (int i = 0; i < PM_NSTRUT; i++) K[i][j] = (Fp[i] - Fm[i]) / (2 * h);
    }
    return 0;
}

/* Warp stiffness as Eq. 8 means it, for any wiring: the wheels at the struts are twisted by a warp
 * angle psi (front axle rolled by +psi/2, rear by -psi/2) while the body is free to roll, which is
 * what makes Eq. 8 a series combination; k_w is the second derivative of the strut energy at the
 * body's equilibrium roll, k_w = s'Ks - (s'Ky)^2 / (y'Ky), s the warp input and y the body roll's
 * map (defl = -y_c phi). For independent front and rear axles it is their roll stiffnesses in
 * series at any amplitude (Eq. 8); where a wiring couples the axles (pitch-plane or X pipes) Eq. 8's
 * per-axle rates are not independent and their series formula can even be negative (C12), while
 * k_w stays >= 0 for any positive semi-definite K (a gas-spring network's K is a sum of rank-one
 * terms n p_abs / V a a'). */
static int warp_condensed(const pm_model *m, const double K[IH_MAX_STATION][IH_MAX_STATION], double *kw) {
    double sw[IH_MAX_STATION] = { 0.5 * m->ts[0], -0.5 * m->ts[0], -0.5 * m->ts[1], 0.5 * m->ts[1] };
    double yv[IH_MAX_STATION] = { m->ts[0], -m->ts[0], m->ts[1], -m->ts[1] };
    double sks = 0.0, sky = 0.0, yky = 0.0;
    for (int i = 0; i < PM_NSTRUT; i++)
        for (int j = 0; j < PM_NSTRUT; j++) {
            sks += sw[i] * K[i][j] * sw[j];
            sky += sw[i] * K[i][j] * yv[j];
            yky += yv[i] * K[i][j] * yv[j];
        }
    if (!(yky > 0.0)) return -1; /* the body is not held in roll */
    *kw = sks - sky * sky / yky;
    return 0;
}

int pm_stiffness_at(const pm_model *m, pm_mode mode, double x, pm_stiffness *o) {
    double d[IH_MAX_STATION];
    if (pm_corner_rates(m, mode, x, d) != 0) return -1;
    double tf2 = m->ts[0] * m->ts[0], tr2 = m->ts[1] * m->ts[1];
    o->rsdr = o->k_series = NAN;
    switch (mode) {
    case PM_BOUNCE: /* Eq. 5 */
        o->k_front = d[IH_FL] + d[IH_FR];
        o->k_rear = d[IH_RL] + d[IH_RR];
        o->k_total = o->k_front + o->k_rear;
        break;
    case PM_ROLL: /* Eq. 6 */
        o->k_front = (d[IH_FL] - d[IH_FR]) * tf2;
        o->k_rear = (d[IH_RL] - d[IH_RR]) * tr2;
        o->k_total = o->k_front + o->k_rear;
        if (m->has_geometry) o->rsdr = (o->k_front / m->m_corner[0]) / (o->k_rear / m->m_corner[1]);
        break;
    case PM_PITCH: /* Eq. 7: rear forces enter with the rear deflection -x */
        o->k_front = (d[IH_FL] + d[IH_FR]) * m->lf;
        o->k_rear = -(d[IH_RL] + d[IH_RR]) * m->lr;
        o->k_total = (o->k_front + o->k_rear) * 0.5 * (m->lf + m->lr);
        break;
    case PM_WARP: { /* per axle: the roll moment under the paper's warp shape (the rear taken about
                     * its own warp deflection, rr compressing with fl); total: warp_condensed */
        o->k_front = (d[IH_FL] - d[IH_FR]) * tf2;
        o->k_rear = (d[IH_RR] - d[IH_RL]) * tr2;
        o->k_series = o->k_front * o->k_rear / (o->k_front + o->k_rear);
        double defl[IH_MAX_STATION], K[IH_MAX_STATION][IH_MAX_STATION];
        pm_mode_shape(PM_WARP, x, defl);
        if (pm_stiffness_matrix(m, defl, K) != 0 || warp_condensed(m, K, &o->k_total) != 0) return -1;
        break;
    }
    }
    return 0;
}

/* Quantitative VPI scales (docs/ANALYSIS.md): s = 3 + 2 tanh(log2(k / k_ref)), the paper's 1-5
 * scale with 3 for the independent-corner reference k_ref built from the same suspension's axle
 * bounce rates (2 k_c ts^2 per axle for roll, Eq. 7 with 2 k_c per axle for pitch, the two roll
 * references in series for warp; bounce against the design target rate), monotone in k, each
 * doubling of k taking 76 % (tanh 1) of the way to the end of the scale. */
double pm_vpi_scale(double k, double kref) {
    if (!(k > 0) || !(kref > 0)) return 1.0; /* no stiffness: the bottom of the scale */
    return 3.0 + 2.0 * tanh(log2(k / kref));
}

void pm_vpi_scales(const pm_model *m, const pm_stiffness k[4], double target_bounce_Hz, double scale[4]) {
    double kcf = k[PM_BOUNCE].k_front / 2, kcr = k[PM_BOUNCE].k_rear / 2;
    double tf2 = m->ts[0] * m->ts[0], tr2 = m->ts[1] * m->ts[1];
    double w = 2 * M_PI * target_bounce_Hz;
    double kb_ref = 2 * (m->m_corner[0] + m->m_corner[1]) * w * w;
    double kr_ref = 2 * kcf * tf2 + 2 * kcr * tr2;
    double kp_ref = (2 * kcf * m->lf + 2 * kcr * m->lr) * 0.5 * (m->lf + m->lr);
    double wf = 2 * kcf * tf2, wr = 2 * kcr * tr2, kw_ref = wf * wr / (wf + wr);
    double ref[4] = { kb_ref, kr_ref, kp_ref, kw_ref };
    for (int i = 0; i < 4; i++) scale[i] = pm_vpi_scale(k[i].k_total, ref[i]);
}

int pm_feasible(const pm_model *m, const pm_stiffness k[4], char *reason, size_t len) {
    int dof = m->net.ngroup;
    if (dof < 4) {
        snprintf(reason, len, "DOF %d < 4: fewer independent static pressures than corner loads, so load variations "
                 "cannot be carried at design height", dof);
        return 0;
    }
    static const char *const unit[4] = { "N/m", "N m/rad", "N m/rad", "N m/rad" };
    for (int i = 0; i < 4; i++)
        if (!(k[i].k_total > 0)) {
            snprintf(reason, len, "%s stiffness %.4g %s is not positive at design height: the suspension does not hold "
                     "the body (or the wheels) in that mode", pm_mode_name[i], k[i].k_total, unit[i]);
            return 0;
        }
    snprintf(reason, len, "DOF %d >= 4 and positive bounce, roll, pitch and warp stiffness at design height", dof);
    return 1;
}

int pm_damping_at(const pm_model *m, pm_mode mode, double v, double out[2]) {
    double vel[IH_MAX_STATION], Fd[IH_MAX_STATION];
    pm_mode_shape(mode, v, vel);
    if (fl_damping_forces(&m->net, vel, Fd) != 0) return -1;
    switch (mode) {
    case PM_BOUNCE:
        out[0] = Fd[IH_FL] + Fd[IH_FR];
        out[1] = Fd[IH_RL] + Fd[IH_RR];
        break;
    case PM_ROLL:
        out[0] = (Fd[IH_FL] - Fd[IH_FR]) * m->ts[0];
        out[1] = (Fd[IH_RL] - Fd[IH_RR]) * m->ts[1];
        break;
    case PM_WARP: /* rear taken about its own warp deflection, as in pm_stiffness_at */
        out[0] = (Fd[IH_FL] - Fd[IH_FR]) * m->ts[0];
        out[1] = (Fd[IH_RR] - Fd[IH_RL]) * m->ts[1];
        break;
    case PM_PITCH:
        out[0] = (Fd[IH_FL] + Fd[IH_FR]) * m->lf - (Fd[IH_RL] + Fd[IH_RR]) * m->lr;
        out[1] = NAN;
        break;
    }
    return 0;
}

double pm_vpi(double kb, double kr, double kp, double kw) {
    return 0.3 * fabs(kb - 3.0) + 0.5 * fabs(kr - 5.0) + 0.1 * fabs(kp - 5.0) + 0.1 * fabs(kw - 1.0);
}

static int vary_one(def_suspension *s, const char *target, double factor) {
    char cn[8], what[8];
    if (sscanf(target, "%2[a-z].%3s", cn, what) != 2) goto bad;
    int c = -1;
    for (int i = 0; i < PM_NSTRUT; i++)
        if (!strcmp(cn, ih_corner_name[i])) c = i;
    if (c < 0) goto bad;
    ih_strut_def *t = &s->strut[c];
    if (!strcmp(what, "A3")) {
        double dA3 = t->A3_m2 * (factor - 1.0);
        double p3 = t->type == IH_STRUT_A ? t->p3_Pa : t->p0_Pa;
        t->A3_m2 += dA3;
        t->A1_m2 += dA3 * p3 / t->p0_Pa; /* F0 = p0 A1 - p3 A3 unchanged */
    } else if (!strcmp(what, "A1")) {
        double dA1 = t->A1_m2 * (factor - 1.0);
        double p3 = t->type == IH_STRUT_A ? t->p3_Pa : t->p0_Pa;
        t->A1_m2 += dA1;
        t->A3_m2 += dA1 * t->p0_Pa / p3;
    } else if (!strcmp(what, "V40")) {
        t->V40_m3 *= factor;
    } else {
        goto bad;
    }
    if (!(t->A3_m2 > 0 && t->A3_m2 < t->A1_m2)) {
        ih_set_error("--vary: %s leaves A3 = %g outside (0, A1 = %g) m^2", target, t->A3_m2, t->A1_m2);
        return -1;
    }
    return 0;
bad:
    ih_set_error("--vary: '%s' is not corner.PARAM with corner fl fr rl rr and PARAM A1, A3 or V40", target);
    return -1;
}

int pm_apply_vary(def_suspension *s, const char *spec) {
    const char *eq = strchr(spec, '=');
    char *end;
    double pct = eq ? strtod(eq + 1, &end) : NAN;
    if (!eq || end == eq + 1 || strcmp(end, "%") != 0 || !(pct > -100 && pct < 1000)) {
        ih_set_error("--vary: '%s' is not TARGET[,TARGET]=+N%% (e.g. fl.A3,fr.A3=+20%%)", spec);
        return -1;
    }
    char targets[256];
    snprintf(targets, sizeof targets, "%.*s", (int)(eq - spec), spec);
    char *save = NULL;
    for (char *t = strtok_r(targets, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (vary_one(s, t, 1.0 + pct / 100.0) != 0) return -1;
    return 0;
}
