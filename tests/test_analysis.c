/* The paper's configurations and analyses: DOF and feasibility, VPI against Table 1, fixed-body
 * stiffness against closed forms derived from Eq. 2 and Eq. 4, and the qualitative results of the
 * paper's section 6 (MODEL.md section 9), each with a stated margin. */
#include <stdio.h>
#include <string.h>

#include "analysis/props.h"
#include "harness.h"
#include "ihsim/ihsim.h"
#include "io/model_files.h"
#include "core/defs.h"

static int load_model(const char *name, pm_model *m, const char *vary) {
    char path[256];
    snprintf(path, sizeof path, "models/suspensions/%s.ini", name);
    def_suspension s;
    if (ih_suspension_load_src(path, NULL, NULL, 0, &s) != IH_OK) { printf("  cannot load %s: %s\n", path, ih_last_error()); return -1; }
    if (vary && pm_apply_vary(&s, vary) != 0) return -1;
    return pm_model_init(m, &s, NULL);
}

static double stiff(const pm_model *m, pm_mode mode, double x, int which) {
    pm_stiffness k;
    if (pm_stiffness_at(m, mode, x, &k) != 0) return NAN;
    return which == 0 ? k.k_front : which == 1 ? k.k_rear : which == 2 ? k.k_total : which == 3 ? k.rsdr : k.k_series;
}
#define EQ8 4 /* stiff(): warp by Eq. 8 taken literally, the per-axle rates in series */

/* MODEL.md section 7: DOF of every shipped configuration; LESIS order = 8 - DOF. */
void test_dof_all_configurations(void) {
    static const struct { const char *name; int dof; } t[] = {
        { "U1", 4 }, { "U2", 8 }, { "U3", 6 }, { "U4", 6 }, { "U1bar", 4 }, { "U2bar", 8 }, { "U3bar", 6 }, { "U4bar", 6 },
        { "C1", 4 }, { "C2", 4 }, { "C3", 4 }, { "C4", 4 }, { "C5", 4 }, { "C6", 4 }, { "C7", 4 }, { "C8", 4 },
        { "C9", 6 }, { "C10", 6 }, { "C11", 4 }, { "C12", 4 }, { "C13", 6 }, { "C14", 6 }, { "C15", 4 }, { "C16", 4 },
        { "C17", 4 }, { "C18", 4 } };
    static pm_model m;
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        CHECK(load_model(t[i].name, &m, NULL) == 0);
        CHECK_MSG(m.net.ngroup == t[i].dof, "%s: DOF %d, expected %d", t[i].name, m.net.ngroup, t[i].dof);
    }
}

/* Paper section 3: Fig. 2's eight-pipe layout has two independent pressures and is infeasible. */
void test_fig2_infeasible(void) {
    char cmd[512], err[1024];
    snprintf(cmd, sizeof cmd, "analyze tests/fixtures/fig2_eight_pipes.ini --json -o %s", th_tmp("fig2.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(th_json_number(th_tmp("fig2.json"), "dof") == 2);
    CHECK(th_json_number(th_tmp("fig2.json"), "feasible") == 0);
    CHECK(th_json_number(th_tmp("fig2.json"), "lesis_order") == 6);
    snprintf(cmd, sizeof cmd, "analyze models/suspensions/C1.ini --json -o %s", th_tmp("c1.json"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(th_json_number(th_tmp("c1.json"), "dof") == 4);
    CHECK(th_json_number(th_tmp("c1.json"), "feasible") == 1);
}

/* Table 1: the VPI column from the paper, against Eq. 1 on each file's shipped scales. */
void test_vpi_table1(void) {
    static const struct { const char *name; double vpi; } t[] = {
        { "U1", 1.4 }, { "U2", 1.4 }, { "U3", 1.4 }, { "U4", 1.4 }, { "U1bar", 0.5 }, { "U2bar", 0.5 },
        { "U3bar", 0.5 }, { "U4bar", 0.5 }, { "C1", 0.2 }, { "C2", 0.2 }, { "C3", 0.2 }, { "C4", 0.2 },
        { "C5", 0.5 }, { "C6", 0.5 }, { "C7", 0.5 }, { "C8", 0.5 }, { "C9", 1.5 }, { "C10", 1.5 }, { "C11", 1.5 },
        { "C12", 1.5 }, { "C13", 2.4 }, { "C14", 2.4 }, { "C15", 0.45 }, { "C16", 0.45 }, { "C17", 1.3 }, { "C18", 1.3 } };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        char path[256];
        snprintf(path, sizeof path, "models/suspensions/%s.ini", t[i].name);
        def_suspension s;
        CHECK(ih_suspension_load_src(path, NULL, NULL, 0, &s) == IH_OK);
        CHECK(s.vpi.present);
        CHECK_NEAR(pm_vpi(s.vpi.bounce, s.vpi.roll, s.vpi.pitch, s.vpi.warp), t[i].vpi, 1e-9);
    }
}

/* Closed forms. A gas space of design volume V0 at p0_abs, compressed by the volume dV, holds
 * p_abs = p0_abs (V0 / (V0 - dV))^n; its pressure rate per unit volume is n p_abs / (V0 - dV). */
static double rate(double pabs0, double V0, double dV, double n) {
    return n * pabs0 * pow(V0, n) / pow(V0 - dV, n + 1);
}

/* U1 (Eq. 4): strut force P0 A2 [(V40/(V40 - A2 defl))^n - 1] so k = A2^2 rate(A2 defl). */
static double u1_k(const ih_strut_def *t, double n, double defl) {
    double A2 = t->A1_m2 - t->A3_m2;
    return A2 * A2 * rate(t->p0_Pa + IH_PATM_PA, t->V40_m3, A2 * defl, n);
}

/* C1 (Eq. 2): the bore of i shares its gas with the annulus of the diagonal strut j, so gas i is
 * compressed by A1_i d_i - A3_j d_j. dF_i/dx along the mode shape s: A1_i dp_i/dx - A3_i dp_j/dx. */
static double c1_dF(const def_suspension *s, int i, const double sh[4], double x) {
    static const int diag[4] = { IH_RR, IH_RL, IH_FR, IH_FL };
    int j = diag[i];
    const ih_strut_def *a = &s->strut[i], *b = &s->strut[j];
    double n = s->fluid.gas_n, pa = a->p0_Pa + IH_PATM_PA;
    double dVi = a->A1_m2 * sh[i] * x - b->A3_m2 * sh[j] * x, dVj = b->A1_m2 * sh[j] * x - a->A3_m2 * sh[i] * x;
    double dpi = rate(pa, a->V40_m3, dVi, n) * (a->A1_m2 * sh[i] - b->A3_m2 * sh[j]);
    double dpj = rate(pa, b->V40_m3, dVj, n) * (b->A1_m2 * sh[j] - a->A3_m2 * sh[i]);
    return a->A1_m2 * dpi - a->A3_m2 * dpj;
}

/* C1's strut stiffness matrix from Eq. 2 at deflections d: gas i (bore i, annulus of diagonal j)
 * is compressed by A1_i d_i - A3_j d_j, so dp_i/dd_k = rate_i (A1_i [k = i] - A3_j [k = j]) and
 * K_ik = A1_i dp_i/dd_k - A3_i dp_j/dd_k. */
static void c1_K(const def_suspension *s, const double d[4], double K[4][4]) {
    static const int diag[4] = { IH_RR, IH_RL, IH_FR, IH_FL };
    double n = s->fluid.gas_n, dp[4][4];
    for (int i = 0; i < 4; i++) {
        const ih_strut_def *a = &s->strut[i], *b = &s->strut[diag[i]];
        double r = rate(a->p0_Pa + IH_PATM_PA, a->V40_m3, a->A1_m2 * d[i] - b->A3_m2 * d[diag[i]], n);
        for (int k = 0; k < 4; k++) dp[i][k] = r * ((k == i ? a->A1_m2 : 0.0) - (k == diag[i] ? b->A3_m2 : 0.0));
    }
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 4; k++) K[i][k] = s->strut[i].A1_m2 * dp[i][k] - s->strut[i].A3_m2 * dp[diag[i]][k];
}

/* Warp with the body free to roll: s'Ks - (s'Ky)^2 / y'Ky for the twist s and the body roll y. */
static double warp_schur(const double K[4][4], double tf, double tr) {
    double sw[4] = { 0.5 * tf, -0.5 * tf, -0.5 * tr, 0.5 * tr }, y[4] = { tf, -tf, tr, -tr }, a = 0, b = 0, c = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            a += sw[i] * K[i][j] * sw[j];
            b += sw[i] * K[i][j] * y[j];
            c += y[i] * K[i][j] * y[j];
        }
    return a - b * b / c;
}

void test_c1_u1_closed_forms(void) {
    static pm_model u1, c1;
    CHECK(load_model("U1", &u1, NULL) == 0 && load_model("C1", &c1, NULL) == 0);
    const def_suspension *su = &u1.susp, *sc = &c1.susp;
    double n = su->fluid.gas_n, tf2 = 0.81, tr2 = 0.81, lf = 3.265, lr = 1.735;
    static const double shape[4][4] = { { 1, 1, 1, 1 }, { 1, -1, 1, -1 }, { 1, 1, -1, -1 }, { 1, -1, -1, 1 } };
    for (double x = -0.06; x <= 0.0601; x += 0.02) {
        const ih_strut_def *f = &su->strut[IH_FL], *r = &su->strut[IH_RL];
        /* U1, Eq. 13-16 re-derived with compression positive */
        CHECK_REL(stiff(&u1, PM_BOUNCE, x, 0), 2 * u1_k(f, n, x), 0.01);
        CHECK_REL(stiff(&u1, PM_BOUNCE, x, 1), 2 * u1_k(r, n, x), 0.01);
        CHECK_REL(stiff(&u1, PM_ROLL, x, 0), tf2 * (u1_k(f, n, x) + u1_k(f, n, -x)), 0.01);
        CHECK_REL(stiff(&u1, PM_ROLL, x, 1), tr2 * (u1_k(r, n, x) + u1_k(r, n, -x)), 0.01);
        CHECK_REL(stiff(&u1, PM_PITCH, x, 2), (2 * u1_k(f, n, x) * lf + 2 * u1_k(r, n, -x) * lr) * 0.5 * (lf + lr), 0.01);
        /* warp: independent axles, so the body-free warp is Eq. 8's series at every amplitude */
        double wf = tf2 * (u1_k(f, n, x) + u1_k(f, n, -x)), wr = tr2 * (u1_k(r, n, x) + u1_k(r, n, -x));
        CHECK_REL(stiff(&u1, PM_WARP, x, 2), wf * wr / (wf + wr), 0.01);
        CHECK_REL(stiff(&u1, PM_WARP, x, EQ8), wf * wr / (wf + wr), 0.01);
        /* C1 from Eq. 2 */
        double d[4][4];
        for (int mo = 0; mo < 4; mo++)
            for (int c = 0; c < 4; c++) d[mo][c] = c1_dF(sc, c, shape[mo], x);
        CHECK_REL(stiff(&c1, PM_BOUNCE, x, 0), d[0][IH_FL] + d[0][IH_FR], 0.01);
        CHECK_REL(stiff(&c1, PM_BOUNCE, x, 1), d[0][IH_RL] + d[0][IH_RR], 0.01);
        CHECK_REL(stiff(&c1, PM_ROLL, x, 0), tf2 * (d[1][IH_FL] - d[1][IH_FR]), 0.01);
        CHECK_REL(stiff(&c1, PM_ROLL, x, 1), tr2 * (d[1][IH_RL] - d[1][IH_RR]), 0.01);
        CHECK_REL(stiff(&c1, PM_PITCH, x, 2),
                  ((d[2][IH_FL] + d[2][IH_FR]) * lf - (d[2][IH_RL] + d[2][IH_RR]) * lr) * 0.5 * (lf + lr), 0.01);
        wf = tf2 * (d[3][IH_FL] - d[3][IH_FR]);
        wr = tr2 * (d[3][IH_RR] - d[3][IH_RL]);
        CHECK_REL(stiff(&c1, PM_WARP, x, EQ8), wf * wr / (wf + wr), 0.01);
        double K[4][4], dw[4] = { x, -x, -x, x };
        c1_K(sc, dw, K);
        CHECK_REL(stiff(&c1, PM_WARP, x, 2), warp_schur(K, 0.9, 0.9), 0.01);
    }
}

/* MODEL.md section 9 / paper section 6: the qualitative results, each with its margin. */
void test_paper_section6(void) {
    static pm_model m[5];
    static const char *const names[5] = { "C1", "C2", "C3", "U1", "U1bar" };
    for (int i = 0; i < 5; i++) CHECK(load_model(names[i], &m[i], NULL) == 0);
    pm_model *U1 = &m[3], *U1bar = &m[4];
    /* 6.1 bounce: identical front and rear rates over the range (0.5 %), front below rear,
     * hardening in compression and softening in rebound */
    for (double x = -0.08; x <= 0.0801; x += 0.04)
        for (int i = 0; i < 5; i++) {
            CHECK_REL(stiff(&m[i], PM_BOUNCE, x, 0), stiff(U1, PM_BOUNCE, x, 0), 0.005);
            CHECK_REL(stiff(&m[i], PM_BOUNCE, x, 1), stiff(U1, PM_BOUNCE, x, 1), 0.005);
            CHECK(stiff(&m[i], PM_BOUNCE, x, 0) < stiff(&m[i], PM_BOUNCE, x, 1));
        }
    for (int i = 0; i < 5; i++) {
        CHECK(stiff(&m[i], PM_BOUNCE, 0.05, 0) > 1.5 * stiff(&m[i], PM_BOUNCE, 0, 0));
        CHECK(stiff(&m[i], PM_BOUNCE, -0.05, 0) < 0.7 * stiff(&m[i], PM_BOUNCE, 0, 0));
    }
    /* 6.1 damping: identical bounce damping per axle (1 %) */
    for (int i = 0; i < 5; i++) {
        double a[2], b[2];
        CHECK(pm_damping_at(&m[i], PM_BOUNCE, 0.5, a) == 0 && pm_damping_at(U1, PM_BOUNCE, 0.5, b) == 0);
        CHECK_REL(a[0], b[0], 0.01);
        CHECK_REL(a[1], b[1], 0.01);
    }
    /* 6.2-6.3: X-coupled roll and pitch stiffness well above U1 (at least 1.5x); U1bar equal to C1-C3 in
     * static roll stiffness (0.5 %) but at least 10 % below them at 0.04 m of roll deflection */
    for (int i = 0; i < 3; i++) {
        for (int ax = 0; ax < 2; ax++) {
            CHECK(stiff(&m[i], PM_ROLL, 0, ax) > 1.5 * stiff(U1, PM_ROLL, 0, ax));
            CHECK_REL(stiff(U1bar, PM_ROLL, 0, ax), stiff(&m[i], PM_ROLL, 0, ax), 0.005);
            CHECK(stiff(U1bar, PM_ROLL, 0.04, ax) < 0.9 * stiff(&m[i], PM_ROLL, 0.04, ax));
        }
        CHECK(stiff(&m[i], PM_PITCH, 0, 2) > 1.5 * stiff(U1, PM_PITCH, 0, 2));
    }
    /* 6.2 roll damping: C1 and C3 above U1bar and C2 (at least 10 % at 1 m/s, both axles) */
    double d[5][2];
    for (int i = 0; i < 5; i++) CHECK(pm_damping_at(&m[i], PM_ROLL, 1.0, d[i]) == 0);
    for (int ax = 0; ax < 2; ax++) {
        CHECK(d[0][ax] > 1.1 * d[4][ax] && d[0][ax] > 1.1 * d[1][ax]);
        CHECK(d[2][ax] > 1.1 * d[4][ax] && d[2][ax] > 1.1 * d[1][ax]);
    }
    /* 6.2 RSDR: constant for U1 (0.1 %), rising with roll deflection for C1-C3, U1bar above U1 but
     * below the X-coupled ones at larger roll deflection */
    for (double x = -0.06; x <= 0.0601; x += 0.02) CHECK_REL(stiff(U1, PM_ROLL, x, 3), stiff(U1, PM_ROLL, 0, 3), 0.001);
    for (int i = 0; i < 3; i++)
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            CHECK(stiff(&m[i], PM_ROLL, sgn * 0.02, 3) > stiff(&m[i], PM_ROLL, 0, 3));
            CHECK(stiff(&m[i], PM_ROLL, sgn * 0.04, 3) > stiff(&m[i], PM_ROLL, sgn * 0.02, 3));
            CHECK(stiff(U1bar, PM_ROLL, sgn * 0.04, 3) < stiff(&m[i], PM_ROLL, sgn * 0.04, 3));
        }
    CHECK(stiff(U1bar, PM_ROLL, 0, 3) > 1.05 * stiff(U1, PM_ROLL, 0, 3));
    /* 6.4 warp: by Eq. 8 (the paper's per-axle rates in series) C1-C3 equal U1 over the range
     * (0.5 %); with the body free to roll the X-coupling adds less than 10 % (its axles are not
     * independent: the body's roll meets the stiff roll mode); U1bar at least 10 % higher either way */
    for (double x = -0.06; x <= 0.0601; x += 0.03) {
        for (int i = 0; i < 3; i++) {
            CHECK_REL(stiff(&m[i], PM_WARP, x, EQ8), stiff(U1, PM_WARP, x, EQ8), 0.005);
            CHECK(stiff(&m[i], PM_WARP, x, 2) >= stiff(U1, PM_WARP, x, 2));
            CHECK(stiff(&m[i], PM_WARP, x, 2) < 1.1 * stiff(U1, PM_WARP, x, 2));
        }
        CHECK(stiff(U1bar, PM_WARP, x, EQ8) > 1.1 * stiff(U1, PM_WARP, x, EQ8));
        CHECK(stiff(U1bar, PM_WARP, x, 2) > 1.1 * stiff(U1, PM_WARP, x, 2));
    }
}

/* 6.5 sensitivity of C1 to A3f (+-20 %, load capacity and static pressure kept). */
void test_a3f_sensitivity(void) {
    static pm_model c1, up, dn;
    CHECK(load_model("C1", &c1, NULL) == 0);
    CHECK(load_model("C1", &up, "fl.A3,fr.A3=+20%") == 0);
    CHECK(load_model("C1", &dn, "fl.A3,fr.A3=-20%") == 0);
    for (int c = 0; c < 2; c++) { /* load capacity and pressure unchanged */
        const ih_strut_def *a = &c1.susp.strut[c], *b = &up.susp.strut[c];
        CHECK_REL(b->A1_m2 - b->A3_m2, a->A1_m2 - a->A3_m2, 1e-12);
        CHECK_REL(b->A3_m2, 1.2 * a->A3_m2, 1e-12);
        CHECK(b->p0_Pa == a->p0_Pa);
    }
    /* compression: front rate up, rear down (at least 3 %); rebound changes by less than 5 % */
    CHECK(stiff(&up, PM_BOUNCE, 0.05, 0) > 1.03 * stiff(&c1, PM_BOUNCE, 0.05, 0));
    CHECK(stiff(&up, PM_BOUNCE, 0.05, 1) < 0.97 * stiff(&c1, PM_BOUNCE, 0.05, 1));
    CHECK_REL(stiff(&up, PM_BOUNCE, -0.05, 0), stiff(&c1, PM_BOUNCE, -0.05, 0), 0.05);
    CHECK_REL(stiff(&up, PM_BOUNCE, -0.05, 1), stiff(&c1, PM_BOUNCE, -0.05, 1), 0.05);
    /* roll stiffness front and rear, RSDR and pitch stiffness higher (at least 1 %) */
    for (double x = 0; x <= 0.0401; x += 0.02) {
        CHECK(stiff(&up, PM_ROLL, x, 0) > 1.01 * stiff(&c1, PM_ROLL, x, 0));
        CHECK(stiff(&up, PM_ROLL, x, 1) > 1.01 * stiff(&c1, PM_ROLL, x, 1));
        CHECK(stiff(&up, PM_ROLL, x, 3) > 1.01 * stiff(&c1, PM_ROLL, x, 3));
        CHECK(stiff(&up, PM_PITCH, x, 2) > 1.01 * stiff(&c1, PM_PITCH, x, 2));
    }
    /* A3f -20 %: lower warp stiffness (at least 1 %) */
    CHECK(stiff(&dn, PM_WARP, 0, EQ8) < 0.99 * stiff(&c1, PM_WARP, 0, EQ8));
    CHECK(stiff(&dn, PM_WARP, 0.05, EQ8) < 0.99 * stiff(&c1, PM_WARP, 0.05, EQ8));
    CHECK(stiff(&dn, PM_WARP, 0, 2) < 0.99 * stiff(&c1, PM_WARP, 0, 2));
    CHECK(stiff(&dn, PM_WARP, 0.05, 2) < 0.99 * stiff(&c1, PM_WARP, 0.05, 2));
}

/* props CLI: the documented columns, and the closed-form bounce rate of U1 at x = 0. */
void test_props_cli(void) {
    char cmd[512], err[1024];
    snprintf(cmd, sizeof cmd, "props models/suspensions/U1.ini --mode roll -o %s", th_tmp("u1_roll.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    th_csv c;
    CHECK(th_csv_read(th_tmp("u1_roll.csv"), &c) == 0);
    CHECK(c.nrow == 201);
    CHECK(th_csv_col(&c, "defl_m") == 0 && th_csv_col(&c, "k_front_Nm_per_rad") == 1 && th_csv_col(&c, "rsdr") == 3);
    th_csv_free(&c);
    snprintf(cmd, sizeof cmd, "props models/suspensions/C1.ini --mode warp --vel 0:1.5:16 -o %s", th_tmp("c1_wd.csv"));
    CHECK_MSG(th_run(cmd, err, sizeof err) == 0, "%s", err);
    CHECK(th_csv_read(th_tmp("c1_wd.csv"), &c) == 0);
    CHECK(c.nrow == 16 && th_csv_col(&c, "vel_mps") == 0 && th_csv_col(&c, "m_rear_Nm") == 2);
    CHECK(th_csv_at(&c, 15, 1) > th_csv_at(&c, 5, 1) && th_csv_at(&c, 5, 1) > 0);
    th_csv_free(&c);
    snprintf(cmd, sizeof cmd, "props models/suspensions/C1.ini --mode twist");
    CHECK(th_run(cmd, err, sizeof err) == 2);
}
