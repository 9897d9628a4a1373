/* ISO 2631-1 frequency weighting Wk (vertical whole-body vibration) as a digital filter on a fixed
 * sample interval: band limiting, acceleration-velocity transition and upward step (ISO 2631-1:1997
 * Annex A; parameters as tabulated in ISO 8041). */
#ifndef IH_ANALYSIS_ISO2631_H
#define IH_ANALYSIS_ISO2631_H

typedef struct wk_biquad { double b0, b1, b2, a1, a2, z1, z2; } wk_biquad;
typedef struct wk_filter { wk_biquad s[4]; } wk_filter;

/* Filter for samples dt seconds apart (valid for dt <= 5 ms, i.e. at least 200 Hz). */
void wk_init(wk_filter *f, double dt);
/* Next weighted sample for input x (m/s^2). */
double wk_step(wk_filter *f, double x);
/* |Wk(j 2 pi f)| of the standard's continuous-time definition. */
double wk_gain(double f_Hz);

#endif
