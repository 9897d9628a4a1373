/* The analyses of ihsim_analysis.h on the engine's definitions (core/defs.h), already checked
 * (loaded from files, or through ih_defs_check): the public *_of_defs, props and size convert
 * their definitions and call these. */
#ifndef IH_ANALYSIS_ANALYSIS_H
#define IH_ANALYSIS_ANALYSIS_H

#include "core/defs.h"
#include "ihsim/ihsim_analysis.h"

ih_status an_compliance_of_defs(const def_scenario *scenario, const def_vehicle *v, const def_suspension *s, double *C);
ih_status an_modes_of_defs(const def_scenario *scenario, const def_vehicle *v, const def_suspension *s, int road_class,
                           double fmax_Hz, ih_mode *out, int max, int *n);
/* v may be NULL (s's [design] geometry). */
ih_status an_props_of(const def_suspension *s, const def_vehicle *v, ih_props *out);
/* A design input (ih_suspension_load_design_src) sized into *out, as ih_size. */
ih_status an_size(const def_suspension *design, def_suspension *out, char *report, size_t len);

#endif
