/* Classification and evaluation of one wiring (docs/SYNTHESIS.md): static groups, DOF, LESIS
 * order, its ESIS class, static feasibility (rank 4 of the map from the groups' pressures to the
 * corner forces, every circuit with gas), then the sizing of ihsim size, the fixed-body properties
 * at design height and at +-0.04 m, and the four load cases (payload 0.15 m left and right, 0.3 m forward,
 * unladen) recharged per circuit and trimmed by KINSOL. */
#ifndef IH_SYNTH_EVALUATE_H
#define IH_SYNTH_EVALUATE_H

#include "ihsim/ihsim.h"
#include "core/defs.h"
#include "ihsim/ihsim_study.h"
#include "synth/wiring.h"

#define SY_P_MIN_PA 1e6   /* the working range of a strut's gauge pressure (docs/SYNTHESIS.md) */
#define SY_P_MAX_PA 15e6
#define SY_LEVEL_DEG 0.1  /* body level after recharging, roll and pitch */
#define SY_NCASE 4        /* load cases: payload left, right (the mirror of left), forward; unladen */
#define SY_PAYLOAD_SHARE 0.4 /* the payload's share of the sprung mass (the unladen case: -40 %) */

/* A row is the public ih_synth_row (ihsim_study.h); sy_classify clears it (its size too: the public
 * functions set that). */
typedef ih_synth_row sy_row;

/* What every evaluation shares: the design template (loads, geometry, targets, fluid) and the
 * vehicle template (tyres, unsprung masses) for the load cases. */
typedef struct sy_ctx {
    def_suspension design;
    def_vehicle vehicle;
    int load_cases;           /* 1: run the four load cases */
} sy_ctx;

/* Static groups of the wiring: the 8 chamber sets (set 2c: chambers 1, 2 and gas 4 of corner c,
 * joined by a12; set 2c + 1: chamber 3, joined to set 2c by strut B's a13 while its port 3 is
 * unpiped) under the pipes. group[s] for each set; returns the number of groups (DOF). */
int sy_groups(const sy_wiring *w, int group[8]);

/* Classify (no sizing): DOF, LESIS order, ESIS key, pipes, lines, and static feasibility into row
 * (feasible 1 so far, or 0 with the reason). */
void sy_classify(const sy_wiring *w, const def_suspension *design, sy_row *row);
/* Classify, and for a statically feasible wiring size it and compute its properties and load
 * cases. 0 (row filled; feasible or not), -1 on an internal error. The sized suspension goes to
 * *sized when not NULL. */
int sy_evaluate(const sy_ctx *ctx, const sy_wiring *w, sy_row *row, def_suspension *sized);

#endif
