/* The one CSV reader: a table of numbers with an optional header row, '#' comment lines and blank
 * lines, every field a decimal number (core_parse_double), every row with the same number of
 * fields. Used for road profiles, steering inputs, ih_csv_read and the tests. */
#ifndef IH_CORE_CSV_H
#define IH_CORE_CSV_H

#include <stddef.h>

#include "ihsim/ihsim_io.h"

/* The table is the public ih_csv (ihsim_io.h: ih_csv_read is this reader with its message in
 * ih_last_error); core_csv_read sets its size. */
#define CORE_CSV_MAX_COL IH_CSV_MAX_COL
typedef ih_csv core_csv;
enum { CORE_CSV_TEXT_NAN = IH_CSV_TEXT_NAN };

/* Read path (kind names it in messages, e.g. "road profile"); ncol_min..ncol_max fields per row
 * (ncol_max at most CORE_CSV_MAX_COL); flags CORE_CSV_TEXT_NAN or 0 (every field a number).
 * 0, or -1 with "PATH:LINE: ..." in err. */
int core_csv_read(const char *path, const char *kind, int ncol_min, int ncol_max, int flags, core_csv *out, char *err,
                  size_t errlen);
int core_csv_col(const core_csv *c, const char *name); /* -1 if absent (or no header) */
void core_csv_free(core_csv *c);

#endif
