/* Linearised vehicle at trim: natural frequencies, damping ratios and shapes of its modes. */
#ifndef IH_ANALYSIS_MODES_H
#define IH_ANALYSIS_MODES_H

#include "analysis/linear.h"
#include "solver/sim.h"

#define MD_MAX 32

typedef struct md_mode {
    double f_Hz;      /* undamped natural frequency |lambda| / (2 pi) */
    double zeta;      /* damping ratio -Re(lambda) / |lambda| */
    double re, im;    /* the eigenvalue (1/s) */
    /* participation: the share of the mode's kinetic energy in bounce, roll, pitch and each
     * wheel's hop (sums to 1), and the fluid's: the oil's compression energy over the mode's whole
     * energy (kinetic, gas and oil) */
    double share[VH_NPOS_MAX];
    double fluid;
    char dof[24];     /* the label from the shape: bounce, roll, pitch, hop_front_bounce, hop_rear_roll,
                         hop_warp, fluid ... */
} md_mode;

/* Modes of the linear model M (ln_linearize) of S at y0: the oscillatory ones below fmax_Hz,
 * sorted by frequency. Returns the count or -1. */
int md_modes_of(const sim *S, const ln_model *M, const double *y0, double fmax_Hz, md_mode *out, int max);
/* The same, linearising S at y0 first. */
int md_modes(sim *S, const double *y0, double fmax_Hz, md_mode *out, int max);

#endif
