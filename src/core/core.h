/* The core room: status and error reporting, strict number parsing; used by every other folder
 * and using none of them. */
#ifndef IH_CORE_CORE_H
#define IH_CORE_CORE_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

/* Set the thread's error text (ih_last_error). */
void ih_set_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* IH_OK when a caller's struct has this library's size (given == mine), else IH_ERR_INPUT naming fn and what. */
ih_status ih_check_size(const char *fn, const char *what, size_t given, size_t mine);
/* Parse a decimal floating-point number (optional sign, digits, point, exponent) spanning all of
 * s except surrounding blanks. No hexadecimal, inf or nan, and the value must be finite. 0, or -1. */
int core_parse_double(const char *s, double *out);
/* The same for a decimal integer within [lo, hi]. 0, or -1. */
int core_parse_long(const char *s, long lo, long hi, long *out);

#endif
