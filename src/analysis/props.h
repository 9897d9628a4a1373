/* Fixed-body suspension properties (paper section 5, Fig. 14): mode stiffness and damping of a
 * suspension, its feasibility (DOF, LESIS order) and its vehicle property index (Eq. 1). */
#ifndef IH_ANALYSIS_PROPS_H
#define IH_ANALYSIS_PROPS_H

#include <stddef.h>

#include "fluid/network.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"

typedef enum { PM_BOUNCE = 0, PM_ROLL = 1, PM_PITCH = 2, PM_WARP = 3 } pm_mode;
/* The paper's mode shapes are those of four struts (two axles): the fixed-body properties of more
 * are issue 22's analyses stage, and pm_model_init refuses them. */
#define PM_NSTRUT 4
extern const char *const pm_mode_name[4];

/* A suspension on its design geometry: the network plus masses and lever arms. */
typedef struct pm_model {
    def_suspension susp;
    fl_network net;
    double m_corner[2];  /* sprung mass per corner, front and rear (kg) */
    double ts[2];        /* strut half spacing (m) */
    double lf, lr;       /* CG to axles (m) */
    int has_geometry;    /* masses and levers known (from [design] or a vehicle) */
} pm_model;

/* Mode stiffness at one amplitude (paper Eq. 5-8). */
typedef struct pm_stiffness {
    double k_front, k_rear;  /* bounce N/m, roll N m/rad, warp N m/rad (per axle) */
    double k_total;          /* bounce: sum; roll: sum; pitch: Eq. 7; warp: body-free condensation (props.c) */
    double k_series;         /* warp: Eq. 8 taken literally, k_front k_rear / (k_front + k_rear); equal to
                                k_total for independent axles, not a stiffness where they are coupled */
    double rsdr;             /* roll: (k_Rf/m_sf)/(k_Rr/m_sr), NAN without geometry */
} pm_stiffness;

/* Build from a suspension; geometry from veh (may be NULL) or else the file's [design].
 * Returns 0 or -1 with ih_last_error set. */
int pm_model_init(pm_model *m, const def_suspension *s, const def_vehicle *veh);
/* Quasi-static strut forces incl. anti-roll bars at deflections defl. 0 or -1 (gas vanished). */
int pm_forces(const pm_model *m, const double defl[IH_MAX_STATION], double F[IH_MAX_STATION]);
/* Stiffness of a mode at amplitude x (m at the struts, compression positive at fl). 0 or -1. */
int pm_stiffness_at(const pm_model *m, pm_mode mode, double x, pm_stiffness *out);
/* dF_c/dx of each strut force along the mode shape at amplitude x (N/m). 0 or -1. */
int pm_corner_rates(const pm_model *m, pm_mode mode, double x, double d[IH_MAX_STATION]);
/* Fixed-body strut stiffness matrix K[i][j] = dF_i / d defl_j at deflections defl (N/m), bars
 * included (central differences of pm_forces). 0 or -1. */
int pm_stiffness_matrix(const pm_model *m, const double defl[IH_MAX_STATION], double K[IH_MAX_STATION][IH_MAX_STATION]);
/* Dissipative force/moment of a mode at strut speed v (m/s): out[0] front (or the pitch moment),
 * out[1] rear. Bounce in N per axle, roll/warp in N m per axle, pitch in N m. 0 or -1. */
int pm_damping_at(const pm_model *m, pm_mode mode, double v, double out[2]);
/* Strut deflections of a mode at amplitude x. */
void pm_mode_shape(pm_mode mode, double x, double defl[IH_MAX_STATION]);

/* Vehicle property index, paper Eq. 1: weights bounce 0.3, roll 0.5, pitch 0.1, warp 0.1 and
 * targets 3, 5, 5, 1 on the 1-5 stiffness scale. */
double pm_vpi(double bounce, double roll, double pitch, double warp);
/* Quantitative scale 3 + 2 tanh(log2(k / kref)) on the paper's 1-5 scale (1 when k <= 0). */
double pm_vpi_scale(double k, double kref);
/* The four quantitative scales from mode stiffnesses at design height (needs the geometry). */
void pm_vpi_scales(const pm_model *m, const pm_stiffness k[4], double target_bounce_Hz, double scale[4]);
/* Feasibility (MODEL.md 7, docs/ANALYSIS.md): DOF >= 4 and positive mode stiffnesses at design
 * height. 1 feasible, 0 not; the reason in words either way. */
int pm_feasible(const pm_model *m, const pm_stiffness k[4], char *reason, size_t len);

/* Apply a sensitivity variation "fl.A3,fr.A3=+20%" keeping load capacity and static pressures:
 * a change dA3 is matched by dA1 = dA3 (p3/p0 for type A) so F0 = p0 A1 - p3 A3 holds.
 * Returns 0 or -1 with ih_last_error. */
int pm_apply_vary(def_suspension *s, const char *spec);

#endif
