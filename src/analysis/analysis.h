/* The analyses of ihsim_analysis.h on the engine's definitions (core/defs.h), already checked
 * (loaded from files, or through ih_defs_check): the public props and size convert their
 * definitions and call these. */
#ifndef IH_ANALYSIS_ANALYSIS_H
#define IH_ANALYSIS_ANALYSIS_H

#include "core/defs.h"
#include "ihsim/ihsim_analysis.h"

/* v may be NULL (s's [design] geometry). */
ih_status an_props_of(const def_suspension *s, const def_vehicle *v, ih_props *out);
/* A design input (ih_suspension_load_design_src) sized into *out, as ih_size. */
ih_status an_size(const def_suspension *design, def_suspension *out, char *report, size_t len);

#endif
