/* Internal to src/study: what synth_files.c needs of an ih_synth (synth.c). */
#ifndef IH_STUDY_SYNTH_PLAN_H
#define IH_STUDY_SYNTH_PLAN_H

#include <stddef.h>

#include "ihsim/ihsim_study.h"

/* The plan's filters as the plan id hashes them: "MAXPIPES|LOADCASES|" then each type string and a
 * comma, in strcmp order without repeats (the order the plan was given in does not matter). */
int synth_plan_key(const ih_synth *y, char *out, size_t len);

#endif
