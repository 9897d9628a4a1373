/* ISO 2631-1 Wk weighting. Invariants: each stage is the bilinear transform of the standard's
 * s-domain stage, so the digital filter matches |Wk| closely well below the Nyquist frequency; the
 * filter state starts at rest. Wk: f1 = 0.4 Hz, f2 = 100 Hz (Q = 1/sqrt 2, band limiting),
 * f3 = f4 = 12.5 Hz, Q4 = 0.63 (a-v transition), f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91
 * (upward step), K = 1. */
#include "analysis/iso2631.h"

#include <complex.h>
#include <math.h>

#define W(f) (2.0 * M_PI * (f))
static const double F1 = 0.4, F2 = 100.0, F3 = 12.5, F4 = 12.5, Q4 = 0.63, F5 = 2.37, Q5 = 0.91, F6 = 3.35, Q6 = 0.91;

/* Analog stage (n2 s^2 + n1 s + n0) / (d2 s^2 + d1 s + d0) to a digital biquad, s = (2/T)(1-z^-1)/(1+z^-1). */
static wk_biquad bilinear(double n2, double n1, double n0, double d2, double d1, double d0, double T) {
    double k = 2.0 / T, k2 = k * k;
    double B0 = n2 * k2 + n1 * k + n0, B1 = 2 * (n0 - n2 * k2), B2 = n2 * k2 - n1 * k + n0;
    double A0 = d2 * k2 + d1 * k + d0, A1 = 2 * (d0 - d2 * k2), A2 = d2 * k2 - d1 * k + d0;
    wk_biquad q = { B0 / A0, B1 / A0, B2 / A0, A1 / A0, A2 / A0, 0, 0 };
    return q;
}

void wk_init(wk_filter *f, double dt) {
    double w1 = W(F1), w2 = W(F2), w3 = W(F3), w4 = W(F4), w5 = W(F5), w6 = W(F6), q = M_SQRT1_2;
    f->s[0] = bilinear(1, 0, 0, 1, w1 / q, w1 * w1, dt);              /* high pass, Eq. A.1 */
    f->s[1] = bilinear(0, 0, w2 * w2, 1, w2 / q, w2 * w2, dt);        /* low pass, Eq. A.2 */
    f->s[2] = bilinear(0, 1 / w3, 1, 1 / (w4 * w4), 1 / (Q4 * w4), 1, dt); /* a-v transition, Eq. A.3 */
    double g = (w5 * w5) / (w6 * w6);                                 /* upward step, Eq. A.4 */
    f->s[3] = bilinear(g / (w5 * w5), g / (Q5 * w5), g, 1 / (w6 * w6), 1 / (Q6 * w6), 1, dt);
}

double wk_step(wk_filter *f, double x) {
    for (int i = 0; i < 4; i++) { /* transposed direct form II */
        wk_biquad *q = &f->s[i];
        double y = q->b0 * x + q->z1;
        q->z1 = q->b1 * x - q->a1 * y + q->z2;
        q->z2 = q->b2 * x - q->a2 * y;
        x = y;
    }
    return x;
}

double wk_gain(double fHz) {
    double complex s = I * W(fHz);
    double w1 = W(F1), w2 = W(F2), w3 = W(F3), w4 = W(F4), w5 = W(F5), w6 = W(F6), q = M_SQRT1_2;
    double complex hh = s * s / (s * s + w1 / q * s + w1 * w1);
    double complex hl = w2 * w2 / (s * s + w2 / q * s + w2 * w2);
    double complex ht = (1 + s / w3) / (1 + s / (Q4 * w4) + s * s / (w4 * w4));
    double complex hs = (1 + s / (Q5 * w5) + s * s / (w5 * w5)) / (1 + s / (Q6 * w6) + s * s / (w6 * w6)) * (w5 * w5) / (w6 * w6);
    return cabs(hh * hl * ht * hs);
}
