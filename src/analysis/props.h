/* Fixed-body suspension properties (paper section 5, Fig. 14): mode stiffness and damping of a
 * suspension, its feasibility (DOF, LESIS order) and its vehicle property index (Eq. 1). Two axles:
 * the paper's four modes (pm_stiffness_at, pm_damping_at, pm_vpi_*, pm_feasible); any axle count:
 * 2 naxle modes, bounce, roll, pitch and the 2 naxle - 3 articulations of the wheel set
 * (pm_mode_stiffness, pm_mode_damping, pm_feasible_n; docs/ANALYSIS.md "Any number of axles"). */
#ifndef IH_ANALYSIS_PROPS_H
#define IH_ANALYSIS_PROPS_H

#include <stddef.h>

#include "fluid/network.h"
#include "ihsim/ihsim.h"
#include "core/defs.h"

typedef enum { PM_BOUNCE = 0, PM_ROLL = 1, PM_PITCH = 2, PM_WARP = 3 } pm_mode;
/* The struts of the paper's four-strut analyses (sizing, synthesis, VPI): two axles. */
#define PM_NSTRUT 4
/* Fixed-body modes of a vehicle: 2 per axle (bounce, roll, pitch, 2 naxle - 3 articulations). */
#define PM_MAX_MODE IH_MAX_STATION
extern const char *const pm_mode_name[4];

/* A suspension on its design geometry: the network plus masses, lever arms and mode shapes. */
typedef struct pm_model {
    def_suspension susp;
    fl_network net;
    int naxle, ns;                 /* axles and wheel stations (ns = 2 naxle = the struts) */
    double m_corner[IH_MAX_AXLE];  /* sprung mass per corner of each axle (kg) */
    double ts[IH_MAX_AXLE];        /* strut half spacing (m) */
    double x[IH_MAX_AXLE];         /* axle position ahead of the CG (m; two axles lf, -lr) */
    double lf, lr;                 /* CG to the first and the last axle (m) */
    int has_geometry;              /* masses and levers known (from [design] or a vehicle) */
    double shape[PM_MAX_MODE][IH_MAX_STATION]; /* strut deflection per unit amplitude of each mode */
} pm_model;

/* A mode's stiffness at one amplitude, any axle count (pm_mode_stiffness). */
typedef struct pm_modek {
    double k_total;                /* bounce N/m, roll and pitch N m/rad, articulation N/m body free
                                      (two axles: warp N m/rad, pm_stiffness_at's k_total) */
    double k_fixed;                /* articulation of 3+ axles: s'Ks with the body held (N/m); else NAN */
    double k_axle[IH_MAX_AXLE];    /* bounce N/m, roll N m/rad, pitch N m/rad per axle; else NAN */
} pm_modek;

/* Mode stiffness at one amplitude (paper Eq. 5-8). */
typedef struct pm_stiffness {
    double k_front, k_rear;  /* bounce N/m, roll N m/rad, warp N m/rad (per axle) */
    double k_total;          /* bounce: sum; roll: sum; pitch: Eq. 7; warp: body-free condensation (props.c) */
    double k_series;         /* warp: Eq. 8 taken literally, k_front k_rear / (k_front + k_rear); equal to
                                k_total for independent axles, not a stiffness where they are coupled */
    double rsdr;             /* roll: (k_Rf/m_sf)/(k_Rr/m_sr), NAN without geometry */
} pm_stiffness;

/* Build from a suspension of 2 .. IH_MAX_AXLE axles; geometry from veh (may be NULL; its axles must
 * be the suspension's) or else the file's [design] (two axles). Returns 0 or -1 with ih_last_error set. */
int pm_model_init(pm_model *m, const def_suspension *s, const def_vehicle *veh);
/* Quasi-static strut forces incl. anti-roll bars at deflections defl. 0 or -1 (gas vanished). */
int pm_forces(const pm_model *m, const double defl[IH_MAX_STATION], double F[IH_MAX_STATION]);
/* Two axles: stiffness of a mode at amplitude x (m at the struts, compression positive at fl).
 * 0 or -1 (also, with ih_last_error, for more axles: pm_mode_stiffness). */
int pm_stiffness_at(const pm_model *m, pm_mode mode, double x, pm_stiffness *out);
/* dF_c/dx of each strut force along the mode shape at amplitude x (N/m). 0 or -1. */
int pm_corner_rates(const pm_model *m, pm_mode mode, double x, double d[IH_MAX_STATION]);
/* Fixed-body strut stiffness matrix K[i][j] = dF_i / d defl_j at deflections defl (N/m), bars
 * included (central differences of pm_forces). 0 or -1. */
int pm_stiffness_matrix(const pm_model *m, const double defl[IH_MAX_STATION], double K[IH_MAX_STATION][IH_MAX_STATION]);
/* Dissipative force/moment of a mode at strut speed v (m/s): out[0] front (or the pitch moment),
 * out[1] rear. Bounce in N per axle, roll/warp in N m per axle, pitch in N m. 0 or -1. */
int pm_damping_at(const pm_model *m, pm_mode mode, double v, double out[2]);
/* Strut deflections of a paper mode (two axles) at amplitude x. */
void pm_mode_shape(pm_mode mode, double x, double defl[IH_MAX_STATION]);

/* Any axle count: the model's modes (2 naxle), mode i's name ("bounce", "roll", "pitch", two axles
 * "warp", more "twist1", "bend2", "twist2", ...; a static string, NULL out of range) and the index
 * of a name (-1 if it is not one of the model's). */
int pm_mode_count(const pm_model *m);
const char *pm_mode_label(const pm_model *m, int mode);
int pm_mode_index(const pm_model *m, const char *name);
/* The stiffness of mode (0 .. pm_mode_count - 1) at amplitude x (m at the struts). 0 or -1. */
int pm_mode_stiffness(const pm_model *m, int mode, double x, pm_modek *out);
/* Dissipative forces of mode at strut speed v (m/s): per axle out_axle (bounce N, roll N m; else
 * NAN) and the total (bounce N, roll and pitch N m, articulation the generalised force s'F in N). */
int pm_mode_damping(const pm_model *m, int mode, double v, double out_axle[IH_MAX_AXLE], double *total);
/* The wheel-set articulations at design height (body free): how many independent combinations
 * have no stiffness (equalised: *nfree) and whether one has a negative one (*negative). 0 or -1. */
int pm_articulation_rank(const pm_model *m, int *nfree, int *negative);
/* Feasibility for any axle count (docs/ANALYSIS.md): DOF >= 4, positive bounce, roll, pitch and
 * first-twist stiffness, no articulation of negative stiffness. 1 feasible, 0 not; the reason. */
int pm_feasible_n(const pm_model *m, const pm_modek *k, int nfree, int negative, char *reason, size_t len);
/* LESIS order generalised: 2 ns - DOF (the paper's 8 - DOF for four struts). */
int pm_lesis_order(const pm_model *m);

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
