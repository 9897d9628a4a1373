/* The synthesis of ihsim_study.h over synth/wiring.c (the space) and synth/evaluate.c (one
 * wiring): the plan's filters (types, pipes, one of each mirror pair) and the evaluation by index
 * or by string. Invariant: an ih_synth is not changed after ih_synth_create, so evaluations in
 * many threads (or forked workers) of one give the rows one after the other would. */
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "io/defs_public.h"
#include "ihsim/ihsim_study.h"
#include "synth/evaluate.h"
#include "synth/wiring.h"
#include "study/synth_plan.h"

#define SYN_MAX_TYPES 16 /* the type strings of a plan: at most the 16 combinations */

struct ih_synth {
    sy_ctx ctx;
    sy_space *space;
    char types[SYN_MAX_TYPES][5];
    int ntypes, max_pipes;
};

ih_synth_def ih_synth_default_def(void) {
    ih_synth_def d;
    memset(&d, 0, sizeof d);
    d.size = sizeof d;
    d.load_cases = 1;
    d.max_pipes = -1;
    return d;
}

static int types_ok(const char *t) { return t && strlen(t) == 4 && strspn(t, "AB") == 4; }

ih_status ih_synth_create(const ih_synth_def *def, ih_synth **out) {
    if (!out) { ih_set_error("ih_synth_create: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (!def) { ih_set_error("ih_synth_create: def is NULL"); return IH_ERR_INPUT; }
    if (ih_check_size("ih_synth_create", "def->size", def->size, sizeof *def) != IH_OK) return IH_ERR_INPUT;
    if (!def->design) {
        ih_set_error("ih_synth_create: def->design is NULL (valid: a design of ih_suspension_load_design)");
        return IH_ERR_INPUT;
    }
    if (def->load_cases != 0 && def->load_cases != 1) {
        ih_set_error("ih_synth_create: def->load_cases %d (valid: 0 or 1)", def->load_cases);
        return IH_ERR_INPUT;
    }
    if (def->load_cases && !def->vehicle) {
        ih_set_error("ih_synth_create: def->vehicle is NULL (valid: a vehicle, needed by the load cases)");
        return IH_ERR_INPUT;
    }
    if (def->ntypes < 0 || def->ntypes > SYN_MAX_TYPES || (def->ntypes > 0 && !def->types)) {
        ih_set_error("ih_synth_create: def->ntypes %d (valid: 0 .. %d with def->types)", def->ntypes, SYN_MAX_TYPES);
        return IH_ERR_INPUT;
    }
    for (int i = 0; i < def->ntypes; i++)
        if (!types_ok(def->types[i])) {
            ih_set_error("ih_synth_create: def->types[%d] '%.8s' (valid: four letters A or B, fl fr rl rr)", i,
                         def->types[i] ? def->types[i] : "(NULL)");
            return IH_ERR_INPUT;
        }
    if (def->max_pipes < -1) { ih_set_error("ih_synth_create: def->max_pipes %d (valid: -1 or >= 0)", def->max_pipes); return IH_ERR_INPUT; }
    ih_synth *y = calloc(1, sizeof *y);
    if (!y || !(y->space = sy_space_new())) {
        free(y);
        ih_set_error("ih_synth_create: out of memory");
        return IH_ERR_IO;
    }
    /* the engine's copies of the design and vehicle: sizes, counts and lengths checked */
    ih_status st = defs_suspension_in("ih_synth_create", def->design, &y->ctx.design);
    if (st == IH_OK && def->vehicle) st = defs_vehicle_in("ih_synth_create", def->vehicle, &y->ctx.vehicle);
    if (st != IH_OK) { ih_synth_free(y); return st; }
    if (y->ctx.design.design.naxle != 2) { /* the wirings and their mode shapes are four-strut */
        ih_set_error("ih_synth_create: %s is a design of %d axles: the synthesis wires four struts on two axles (valid: a "
                     "two-axle design; `ihsim size` sizes any)", y->ctx.design.path, y->ctx.design.design.naxle);
        ih_synth_free(y);
        return IH_ERR_INPUT;
    }
    if (def->load_cases && y->ctx.vehicle.naxle != 2) { /* the load cases stand a four-strut design on it */
        ih_set_error("ih_synth_create: %s has %d axles: the synthesis wires four struts on two axles (valid: a two-axle "
                     "vehicle)", y->ctx.vehicle.path, y->ctx.vehicle.naxle);
        ih_synth_free(y);
        return IH_ERR_INPUT;
    }
    y->ctx.load_cases = def->load_cases;
    for (int i = 0; i < def->ntypes; i++) memcpy(y->types[i], def->types[i], 5);
    y->ntypes = def->ntypes;
    y->max_pipes = def->max_pipes;
    *out = y;
    return IH_OK;
}

void ih_synth_free(ih_synth *y) {
    if (!y) return;
    sy_space_free(y->space);
    free(y);
}

long ih_synth_space_size(const ih_synth *y) { return y ? sy_space_size(y->space) : 0; }

/* The cheap filters first (types, pipes), the mirror test last. */
static int in_plan(const ih_synth *y, const sy_wiring *w) {
    int typed = y->ntypes == 0;
    for (int i = 0; i < y->ntypes && !typed; i++) typed = !strcmp(y->types[i], w->types);
    if (!typed) return 0;
    if (y->max_pipes >= 0 && sy_pipes(w) > y->max_pipes) return 0;
    return sy_is_canonical(w);
}

int ih_synth_in_plan(const ih_synth *y, long index) {
    sy_wiring w;
    return y && sy_space_wiring(y->space, index, &w) == 0 && in_plan(y, &w);
}

/* The space is ordered by type combination: a range outside every chosen type's indices holds
 * nothing of the plan. */
int ih_synth_range_in_plan(const ih_synth *y, long lo, long hi) {
    if (!y) return 0;
    if (y->ntypes == 0) return 1;
    for (int i = 0; i < y->ntypes; i++) {
        long a, b;
        if (sy_space_types_range(y->space, y->types[i], &a, &b) == 0 && a < hi && lo < b) return 1;
    }
    return 0;
}

/* One wiring evaluated; sized (may be NULL): the sized suspension of a feasible wiring, a public
 * definition with a block of its own (written only then). */
static ih_status evaluate(const ih_synth *y, const sy_wiring *w, long index, ih_synth_row *row, ih_suspension_def *sized) {
    def_suspension *s = sized ? calloc(1, sizeof *s) : NULL;
    if (sized && !s) { ih_set_error("ih_synth_evaluate: out of memory"); return IH_ERR_IO; }
    int rc = sy_evaluate(&y->ctx, w, row, s);
    row->size = sizeof *row;
    row->index = index;
    ih_status st = IH_OK;
    if (rc != 0) { ih_set_error("%s: internal error", row->wiring); st = IH_ERR_SOLVER; }
    else if (sized && row->feasible) st = defs_suspension_out(s, sized);
    free(s);
    return st;
}

static ih_status row_args(const char *fn, const ih_synth *y, const void *row, size_t row_size) {
    if (!y || !row) { ih_set_error("%s: y or row is NULL", fn); return IH_ERR_INPUT; }
    return ih_check_size(fn, "row_size", row_size, sizeof(ih_synth_row));
}

ih_status ih_synth_evaluate_sized(const ih_synth *y, long index, ih_synth_row *row, size_t row_size) {
    if (row_args("ih_synth_evaluate", y, row, row_size) != IH_OK) return IH_ERR_INPUT;
    sy_wiring w;
    if (sy_space_wiring(y->space, index, &w) != 0) {
        ih_set_error("ih_synth_evaluate: index %ld (valid: 0 .. %ld)", index, sy_space_size(y->space) - 1);
        return IH_ERR_INPUT;
    }
    return evaluate(y, &w, index, row, NULL);
}

ih_status ih_synth_evaluate_wiring_sized(const ih_synth *y, const char *wiring, ih_synth_row *row, size_t row_size,
                                         ih_suspension_def *sized) {
    if (row_args("ih_synth_evaluate_wiring", y, row, row_size) != IH_OK) return IH_ERR_INPUT;
    sy_wiring w;
    if (!wiring) { ih_set_error("ih_synth_evaluate_wiring: wiring is NULL"); return IH_ERR_INPUT; }
    if (sy_parse(wiring, &w) != 0) return IH_ERR_INPUT;
    return evaluate(y, &w, -1, row, sized);
}

static ih_status canonical_out(const char *fn, const sy_wiring *w, char *out, size_t len, int *is_canonical) {
    if (len < IH_WIRING_LEN) { ih_set_error("%s: len %zu (valid: at least IH_WIRING_LEN, %d)", fn, len, IH_WIRING_LEN); return IH_ERR_INPUT; }
    int canon = sy_is_canonical(w);
    sy_wiring m;
    if (!canon) sy_mirror(w, &m);
    sy_string(canon ? w : &m, out, len);
    if (is_canonical) *is_canonical = canon;
    return IH_OK;
}

ih_status ih_wiring_canonical(const char *wiring, char *out, size_t len, int *is_canonical) {
    if (!wiring || !out) { ih_set_error("ih_wiring_canonical: wiring or out is NULL"); return IH_ERR_INPUT; }
    sy_wiring w;
    if (sy_parse(wiring, &w) != 0) return IH_ERR_INPUT;
    return canonical_out("ih_wiring_canonical", &w, out, len, is_canonical);
}

ih_status ih_wiring_of_suspension(const ih_suspension_def *s, char *out, size_t len) {
    if (!s || !out) { ih_set_error("ih_wiring_of_suspension: s or out is NULL"); return IH_ERR_INPUT; }
    def_suspension *e = malloc(sizeof *e);
    if (!e) { ih_set_error("ih_wiring_of_suspension: out of memory"); return IH_ERR_IO; }
    ih_status st = defs_suspension_in("ih_wiring_of_suspension", s, e);
    sy_wiring w;
    if (st == IH_OK && sy_from_suspension(e, &w) != 0) {
        ih_set_error("%s: a pipe joins two ports of one strut (not a wiring of the space)", e->name);
        st = IH_ERR_INPUT;
    }
    free(e);
    return st == IH_OK ? canonical_out("ih_wiring_of_suspension", &w, out, len, NULL) : st;
}

static int cmp_type(const void *a, const void *b) { return strcmp(a, b); }

int synth_plan_key(const ih_synth *y, char *out, size_t len) {
    char t[SYN_MAX_TYPES][5];
    int n = snprintf(out, len, "%d|%d|", y->max_pipes, y->ctx.load_cases);
    memcpy(t, y->types, sizeof t);
    qsort(t, (size_t)y->ntypes, sizeof t[0], cmp_type);
    for (int i = 0; i < y->ntypes; i++) {
        if (i > 0 && !strcmp(t[i], t[i - 1])) continue;
        n += snprintf(out + n, len > (size_t)n ? len - (size_t)n : 0, "%s,", t[i]);
    }
    return n;
}
