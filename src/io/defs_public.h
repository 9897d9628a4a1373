/* The public definitions of ihsim.h and the engine's of core/defs.h turned into each other. */
#ifndef IH_IO_DEFS_PUBLIC_H
#define IH_IO_DEFS_PUBLIC_H

#include "core/core.h"

/* A public definition into the engine's (*out fully written): size, counts (two axles, four
 * struts, at most IH_MAX_PIPES pipes ...) and string lengths checked; IH_OK or IH_ERR_INPUT with
 * "FN: FIELD is ... (valid: ...)". The values themselves are checked by the loaders (ih_defs_check). */
ih_status defs_suspension_in(const char *fn, const ih_suspension_def *p, def_suspension *out);
ih_status defs_vehicle_in(const char *fn, const ih_vehicle_def *p, def_vehicle *out);
ih_status defs_scenario_in(const char *fn, const ih_scenario_def *p, def_scenario *out);
/* An engine definition as a public one whose parts are in one block (*out's alloc, released by
 * ih_*_def_release); IH_OK or IH_ERR_IO (out of memory: *out holds no block). */
ih_status defs_suspension_out(const def_suspension *d, ih_suspension_def *out);
ih_status defs_vehicle_out(const def_vehicle *d, ih_vehicle_def *out);
ih_status defs_scenario_out(const def_scenario *d, ih_scenario_def *out);

#endif
