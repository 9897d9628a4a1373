/* The inside of an ih_plan (plan.c), for the study's modules that execute and tabulate a plan
 * (batch.c, crit_study.c). Invariants: as plan.c states; nothing here is public. */
#ifndef IH_STUDY_PLAN_H
#define IH_STUDY_PLAN_H

#include <jansson.h>

#include "ihsim/ihsim_study.h"

#define NAME_LEN 160
#define SET_LEN (PATH_MAX + 32)

typedef struct plan_run {
    int scen, susp, *value;
    char *name, *dir, *tags, **sets;
    int nsets;
    char fingerprint[20];
    ih_model *model;
} plan_run;

struct ih_plan {
    char *outdir;
    char **scen, **susp, **sets, **vary_key, ***vary_val;
    char (*scen_name)[NAME_LEN], (*susp_name)[NAME_LEN];
    int nscen, nsusp, nsets, nvary, *nval;
    plan_run *runs;
    int nruns;
};

/* The summary of a run folder whose MANIFEST is complete and lists it (jansson's, decref it), or NULL. */
json_t *st_load_summary(const char *dir);

#endif
