/* `ihsim size`: a complete suspension from strut types, wiring and design targets. */
#ifndef IH_ANALYSIS_SIZE_H
#define IH_ANALYSIS_SIZE_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

/* Size `design` (loaded with ih_suspension_load_design) into out; a one-line account of what could
 * and could not be matched goes into report. 0 or -1 with ih_last_error. The public ih_size
 * (ihsim_analysis.h) checks its arguments and calls this. */
int sz_size(const def_suspension *design, def_suspension *out, char *report, size_t len);

#endif
