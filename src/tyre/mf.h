/* Magic Formula tyre (Pacejka, Tyre and Vehicle Dynamics, 2nd ed., ch. 4: MF 5.2 / PAC2002 pure
 * and combined slip, camber zero) and the reader of its .tir property files. */
#ifndef IH_TYRE_MF_H
#define IH_TYRE_MF_H

#include <stddef.h>

/* Coefficients read from a .tir file; absent keys keep the documented defaults (scaling 1, others 0). */
typedef struct mf_tyre {
    char path[1024];
    double R0, FNOMIN, VXLOW, Kz, Cz_damp;
    int fe_method;  /* FE_METHOD = 'YES': friction ellipse for combined slip */
    /* scaling */
    double LFZO, LCX, LMUX, LEX, LKX, LHX, LVX, LCY, LMUY, LEY, LKY, LHY, LVY, LXAL, LYKA, LVYKA;
    /* longitudinal */
    double PCX1, PDX1, PDX2, PEX1, PEX2, PEX3, PEX4, PKX1, PKX2, PKX3, PHX1, PHX2, PVX1, PVX2;
    double RBX1, RBX2, RCX1, REX1, REX2, RHX1;
    /* lateral */
    double PCY1, PDY1, PDY2, PDY3, PEY1, PEY2, PEY3, PEY4, PKY1, PKY2, PKY3, PHY1, PHY2, PHY3, PVY1, PVY2;
    double RBY1, RBY2, RBY3, RCY1, REY1, REY2, RHY1, RHY2, RVY1, RVY2, RVY3, RVY4, RVY5, RVY6;
} mf_tyre;

/* Read a .tir file. 0, or -1 with "FILE:LINE: ..." in err. */
int mf_read_tir(const char *path, mf_tyre *t, char *err, size_t errlen);

/* Steady-state forces at load Fz (N), practical longitudinal slip kappa and slip angle alpha (rad,
 * ISO: alpha = atan(Vcy/|Vcx|)), road friction scale mu. Fx, Fy in the wheel's ISO axes. */
void mf_forces(const mf_tyre *t, double Fz, double kappa, double alpha, double mu, double *Fx, double *Fy);
/* Pure-slip parts, exposed for checks: Fx0(kappa), Fy0(alpha). */
double mf_fx0(const mf_tyre *t, double Fz, double kappa, double mu);
double mf_fy0(const mf_tyre *t, double Fz, double alpha, double mu);
/* Cornering stiffness -dFy/dalpha at alpha = 0 (N/rad, positive) and slip stiffness dFx/dkappa. */
double mf_cornering_stiffness(const mf_tyre *t, double Fz);
double mf_slip_stiffness(const mf_tyre *t, double Fz);

#endif
