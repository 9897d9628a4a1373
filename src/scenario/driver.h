/* Driver inputs of a handling run: handwheel angle, brake demand, speed target (MODEL.md 5). */
#ifndef IH_SCENARIO_DRIVER_H
#define IH_SCENARIO_DRIVER_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

#define DR_MAX_BREAKS 32

typedef struct dr_driver {
    def_steer steer;
    ih_brake_def brake;
    ih_speed_def speed;
    double amplitude_deg;   /* fishhook amplitude in use */
    double t_switch;        /* fishhook: countersteer start (<0: not yet) */
    double *csv_t, *csv_deg;
    size_t ncsv;
} dr_driver;

/* 0 or -1 with ih_last_error (CSV read errors name FILE:LINE). */
int dr_init(dr_driver *d, const def_scenario *s);
void dr_free(dr_driver *d);
/* Handwheel angle (deg, positive steers left) at time t. */
double dr_handwheel_deg(const dr_driver *d, double t);
/* 1 if the brake demand is on at time t. */
int dr_braking(const dr_driver *d, double t);
/* Fishhook whose countersteer waits for the roll rate: 1 while waiting after the first ramp. */
int dr_waiting_for_roll_rate(const dr_driver *d, double t);
/* Input kinks and steps in (0, T): times where the integrator should stop. Returns the count. */
int dr_breaks(const dr_driver *d, double T, double *out, int max);

#endif
