/* Linearised vehicle at trim: natural frequencies and damping ratios of its modes. */
#ifndef IH_ANALYSIS_MODES_H
#define IH_ANALYSIS_MODES_H

#include "solver/sim.h"

#define MD_MAX 32

typedef struct md_mode {
    double f_Hz;      /* undamped natural frequency |lambda| / (2 pi) */
    double zeta;      /* damping ratio -Re(lambda) / |lambda| */
    char dof[24];     /* dominant mechanical DOF: bounce, roll, pitch, hop_front_bounce, hop_rear_roll, ... */
} md_mode;

/* Eigenvalues of the Jacobian of the full model (mechanics + fluid) at the trim state y0;
 * the oscillatory modes below fmax_Hz, sorted by frequency. Returns the count or -1. */
int md_modes(sim *S, const double *y0, double fmax_Hz, md_mode *out, int max);

#endif
