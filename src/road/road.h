/* Road profile per wheel track: analytic bumps plus an optional measured CSV profile or a generated
 * ISO 8608 random profile. */
#ifndef IH_ROAD_ROAD_H
#define IH_ROAD_ROAD_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "core/defs.h"

typedef struct rd_road {
    ih_bump_def bump[IH_MAX_BUMPS];
    int nbump;
    double *s, *z[2];   /* CSV samples: distance, left, right (NULL: none) */
    double *m[2];       /* spline second derivatives d2z/ds2 at the samples (NULL: linear) */
    size_t n;
    double ds;          /* sample spacing when even (m), else 0 */
    double scale;
} rd_road;

enum { RD_LEFT = 0, RD_RIGHT = 1 };

/* Build from the scenario's road; reads the CSV. Returns 0 or -1 with "FILE:LINE: ..." in err. */
int rd_road_init(rd_road *r, const def_road *def, char *err, size_t errlen);
void rd_road_free(rd_road *r);
/* Height (m) of track RD_LEFT/RD_RIGHT at road distance s (m); slope dz/ds into *slope. */
double rd_height(const rd_road *r, int track, double s, double *slope);
/* Road distances where the profile has a kink or a jump (bump edges), written into out (up to
 * max); returns the count. */
int rd_breaks(const rd_road *r, double *out, int max);

#endif
