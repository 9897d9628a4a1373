/* Batch plans of ihsim_study.h (ih_plan): scenarios x suspensions x --vary, as `ihsim batch`
 * expands them, with no run inside. Invariants: the runs are in the one order (scenario outer,
 * suspension, then each vary in order, the last fastest), a shard keeps every shard_n-th of it;
 * each run's folder is OUTDIR/SCENARIO/SUSPENSION[__key=value...][suffix], unique per input file
 * (colliding or cut stems get a stable suffix from the absolute path) and inside OUTDIR whatever
 * the values say (a component's characters outside [A-Za-z0-9._+-=,%] become '_' with a stable
 * suffix); the plan copies every string it is given (the caller's may go); a run's --set list
 * is the plan's --sets, the suspension by its absolute path, the varied values, then a variant's
 * own; its fingerprint is the library's of its loaded model (so a folder holds this plan's result
 * exactly when its committed summary.json carries it); limits are refused before anything is
 * returned (a plan of more than IH_PLAN_MAX_RUNS, a name past NAME_MAX, a folder past PATH_MAX -
 * 32, a ';' in a tag). */
#define _GNU_SOURCE
#include <jansson.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "ihsim/ihsim_io.h"
#include "ihsim/ihsim_study.h"

#include "study/plan.h"

/* ---------------------------------------------------------------- names */

static unsigned long long fnv(unsigned long long h, const char *s) { return ih_fnv(h, s, strlen(s)); }

static void stem(const char *path, char *out, size_t len) {
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    snprintf(out, len, "%s", b);
    char *dot = strrchr(out, '.');
    if (dot && !strcmp(dot, ".ini")) *dot = '\0';
}

/* A folder-name component: letters, digits and . _ + - = , % kept, anything else (a '/', a
 * blank) as '_'; when that changed the text, a stable suffix from the original keeps it unique. */
static void safe_component(const char *in, char *out, size_t len) {
    size_t k = 0;
    int changed = 0;
    for (const char *c = in; *c && k + 1 < len; c++) {
        int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') || strchr("._+-=,%", *c);
        out[k++] = ok ? *c : '_';
        changed |= !ok;
    }
    out[k] = '\0';
    if (k > 0 && out[0] == '.') { out[0] = '_'; changed = 1; } /* never "." or ".." or hidden */
    if (changed) snprintf(out + k, len > k ? len - k : 0, "~%06llx", fnv(IH_FNV_START, in) & 0xffffff);
}

/* Names for the files' folders: their stems, with a suffix from the full path where two stems
 * of the list collide (models/a/C1.ini and models/b/C1.ini become C1~xxxxxx and C1~yyyyyy) or a
 * stem is cut to fit (two long stems may share what is kept). */
static void name_files(char **files, int n, char names[][NAME_LEN]) {
    for (int i = 0; i < n; i++) {
        char st[NAME_LEN - 8], safe[NAME_LEN - 8], full[PATH_MAX];
        stem(files[i], st, sizeof st);
        stem(files[i], full, sizeof full);
        safe_component(st, safe, sizeof safe);
        int clash = strlen(full) >= sizeof st; /* a cut stem: another file may share what is kept */
        for (int j = 0; j < n; j++) {
            char o[NAME_LEN - 8]; /* cut as st is: stems equal in what is kept clash */
            stem(files[j], o, sizeof o);
            clash |= j != i && !strcmp(o, st);
        }
        char abs[PATH_MAX];
        if (!realpath(files[i], abs)) snprintf(abs, sizeof abs, "%s", files[i]);
        if (clash) snprintf(names[i], NAME_LEN, "%s~%06llx", safe, fnv(IH_FNV_START, abs) & 0xffffff);
        else snprintf(names[i], NAME_LEN, "%s", safe);
    }
}

/* ---------------------------------------------------------------- copies */

static char *dup_or(const char *s, int *bad) {
    char *d = strdup(s ? s : "");
    *bad |= !d;
    return d;
}

static char **dup_list(const char *const *v, int n, int *bad) {
    char **d = calloc((size_t)(n > 0 ? n : 1), sizeof *d);
    if (!d) { *bad = 1; return NULL; }
    for (int i = 0; i < n; i++) d[i] = dup_or(v[i], bad);
    return d;
}

static void free_list(char **v, int n) {
    for (int i = 0; v && i < n; i++) free(v[i]);
    free(v);
}

/* The plan's inputs (not its runs) copied from def, or from base when def is NULL. 0, or -1 (memory). */
static int copy_inputs(ih_plan *p, const ih_plan_def *def, const ih_plan *base) {
    int bad = 0;
    p->nscen = def ? def->nscenarios : base->nscen;
    p->nsusp = def ? def->nsuspensions : base->nsusp;
    p->nsets = def ? def->nsets : base->nsets;
    p->nvary = def ? def->nvary : base->nvary;
    p->outdir = dup_or(def ? (def->outdir ? def->outdir : "out/batch") : base->outdir, &bad);
    p->scen = dup_list(def ? def->scenarios : (const char *const *)base->scen, p->nscen, &bad);
    p->susp = dup_list(def ? def->suspensions : (const char *const *)base->susp, p->nsusp, &bad);
    p->sets = dup_list(def ? def->sets : (const char *const *)base->sets, p->nsets, &bad);
    p->vary_key = calloc((size_t)p->nvary + 1, sizeof *p->vary_key);
    p->vary_val = calloc((size_t)p->nvary + 1, sizeof *p->vary_val);
    p->nval = calloc((size_t)p->nvary + 1, sizeof *p->nval);
    p->scen_name = calloc((size_t)p->nscen + 1, sizeof *p->scen_name);
    p->susp_name = calloc((size_t)p->nsusp + 1, sizeof *p->susp_name);
    if (bad || !p->vary_key || !p->vary_val || !p->nval || !p->scen_name || !p->susp_name) return -1;
    for (int k = 0; k < p->nvary; k++) {
        p->nval[k] = def ? def->vary[k].nvalues : base->nval[k];
        p->vary_key[k] = dup_or(def ? def->vary[k].key : base->vary_key[k], &bad);
        p->vary_val[k] = dup_list(def ? def->vary[k].values : (const char *const *)base->vary_val[k], p->nval[k], &bad);
    }
    if (bad) return -1;
    if (base) {
        memcpy(p->scen_name, base->scen_name, sizeof *p->scen_name * (size_t)p->nscen);
        memcpy(p->susp_name, base->susp_name, sizeof *p->susp_name * (size_t)p->nsusp);
    } else {
        name_files(p->scen, p->nscen, p->scen_name);
        name_files(p->susp, p->nsusp, p->susp_name);
    }
    return 0;
}

void ih_plan_free(ih_plan *p) {
    if (!p) return;
    for (int i = 0; p->runs && i < p->nruns; i++) {
        plan_run *r = &p->runs[i];
        free(r->value);
        free(r->name);
        free(r->dir);
        free(r->tags);
        free_list(r->sets, r->nsets);
        ih_model_free(r->model);
    }
    free(p->runs);
    for (int k = 0; p->vary_key && k < p->nvary; k++) {
        free(p->vary_key[k]);
        if (p->vary_val) free_list(p->vary_val[k], p->nval ? p->nval[k] : 0);
    }
    free(p->vary_key);
    free(p->vary_val);
    free(p->nval);
    free_list(p->scen, p->nscen);
    free_list(p->susp, p->nsusp);
    free_list(p->sets, p->nsets);
    free(p->scen_name);
    free(p->susp_name);
    free(p->outdir);
    free(p);
}

/* ---------------------------------------------------------------- runs */

/* A value a run's tags carry: ';' separates the tags (run --tag refuses it too), so it is refused,
 * never cut. 0, or -1 with the message. */
static int tag_bad(const char *v, const char *what) {
    char eb[IH_ECHO_LEN];
    if (!strchr(v, ';')) return 0;
    ih_set_error("%s '%s': a ';' cannot be recorded in the run's tags (valid: paths and values without ';')", what,
                 ih_echo(v, eb, sizeof eb));
    return -1;
}

/* Run r's --set list (allocated): the plan's, the suspension (absolute: paths in a scenario are
 * relative to it), the varied values, then extra. 0, or -1 (memory). */
static int make_sets(const ih_plan *p, plan_run *r, const char *const *extra, int nextra) {
    r->sets = calloc((size_t)(p->nsets + 1 + p->nvary + nextra + 1), sizeof *r->sets);
    if (!r->sets) return -1;
    int bad = 0, n = 0;
    char buf[SET_LEN];
    for (int i = 0; i < p->nsets; i++) r->sets[n++] = dup_or(p->sets[i], &bad);
    if (r->susp >= 0) {
        char abs[PATH_MAX];
        if (!realpath(p->susp[r->susp], abs)) snprintf(abs, sizeof abs, "%s", p->susp[r->susp]);
        snprintf(buf, sizeof buf, "scenario.suspension=%s", abs);
        r->sets[n++] = dup_or(buf, &bad);
    }
    for (int k = 0; k < p->nvary; k++) {
        snprintf(buf, sizeof buf, "%s=%s", p->vary_key[k], p->vary_val[k][r->value[k]]);
        r->sets[n++] = dup_or(buf, &bad);
    }
    for (int k = 0; k < nextra; k++)
        if (extra[k] && extra[k][0]) r->sets[n++] = dup_or(extra[k], &bad);
    r->nsets = n;
    return bad ? -1 : 0;
}

/* Run r's folder name, tags, folder, --set list and fingerprint (its model loaded); -1 with the
 * message when a name would exceed the file system's NAME_MAX or the folder PATH_MAX. */
static int make_run(const ih_plan *p, plan_run *r, const char *const *extra, int nextra, const char *suffix) {
    char name[600];
    if (!p->scen_name[r->scen][0] || (r->susp >= 0 && !p->susp_name[r->susp][0])) { /* e.g. a file named ".ini" */
        ih_set_error("ih_plan: '%s' gives an empty folder name (valid: a file name with a stem before .ini)",
                     !p->scen_name[r->scen][0] ? p->scen[r->scen] : p->susp[r->susp]);
        return -1;
    }
    size_t n = (size_t)snprintf(name, sizeof name, "%s", r->susp >= 0 ? p->susp_name[r->susp] : "default");
    if (tag_bad(p->scen[r->scen], "scenario") || (r->susp >= 0 && tag_bad(p->susp[r->susp], "suspension"))) return -1;
    for (int k = 0; k < p->nvary; k++)
        if (tag_bad(p->vary_key[k], "vary") || tag_bad(p->vary_val[k][r->value[k]], "vary")) return -1;
    if (asprintf(&r->tags, "scenario_file=%s;suspension_file=%s", p->scen[r->scen], r->susp >= 0 ? p->susp[r->susp] : "(scenario)") < 0) {
        r->tags = NULL;
        ih_set_error("ih_plan: out of memory");
        return -1;
    }
    for (int k = 0; k < p->nvary; k++) {
        const char *val = p->vary_val[k][r->value[k]];
        char kv[300], safe[320], *t2 = NULL;
        snprintf(kv, sizeof kv, "%s=%s", p->vary_key[k], val);
        safe_component(kv, safe, sizeof safe);
        n += (size_t)snprintf(name + n, n < sizeof name ? sizeof name - n : 0, "__%s", safe);
        n = n < sizeof name ? n : sizeof name;
        if (asprintf(&t2, "%s;%s=%s", r->tags, p->vary_key[k], val) < 0) { ih_set_error("ih_plan: out of memory"); return -1; }
        free(r->tags);
        r->tags = t2;
    }
    if (suffix && (strchr(suffix, '/') || strstr(suffix, ".."))) { /* the folder stays inside OUTDIR */
        ih_set_error("ih_plan_variants: suffix '%.60s' (valid: no '/' and no '..')", suffix);
        return -1;
    }
    if (suffix) n += (size_t)snprintf(name + n, n < sizeof name ? sizeof name - n : 0, "%s", suffix);
    n = n < sizeof name ? n : sizeof name;
    if (!(r->name = strdup(name))) { ih_set_error("ih_plan: out of memory"); return -1; }
    if (n >= NAME_MAX || strlen(p->scen_name[r->scen]) >= NAME_MAX) {
        ih_set_error("run folder name '%.60s...' has %zu bytes (valid: at most %d, the file system's NAME_MAX): "
                     "use fewer or shorter --vary values", n >= NAME_MAX ? name : p->scen_name[r->scen],
                     n >= NAME_MAX ? n : strlen(p->scen_name[r->scen]), NAME_MAX - 1);
        return -1;
    }
    if (asprintf(&r->dir, "%s/%s/%s", p->outdir, p->scen_name[r->scen], name) < 0) {
        r->dir = NULL;
        ih_set_error("ih_plan: out of memory");
        return -1;
    }
    if (strlen(r->dir) + 32 > PATH_MAX) { /* room for the temporaries' names */
        ih_set_error("-o: run folder %.60s... has %zu characters (valid: at most %d, the system's PATH_MAX "
                     "less room for temporary names)", r->dir, strlen(r->dir), PATH_MAX - 32);
        return -1;
    }
    if (make_sets(p, r, extra, nextra) != 0) { ih_set_error("ih_plan: out of memory"); return -1; }
    if (ih_model_load(p->scen[r->scen], (const char *const *)r->sets, r->nsets, &r->model) == IH_OK)
        snprintf(r->fingerprint, sizeof r->fingerprint, "%016llx", ih_model_fingerprint(r->model));
    else r->model = NULL;
    return 0;
}

long ih_plan_size_sized(const ih_plan_def *def, size_t def_size) {
    if (!def || def_size != sizeof *def || def->size != sizeof *def || def->nscenarios < 0 || def->nsuspensions < 0 ||
        def->nvary < 0 || (def->nvary > 0 && !def->vary))
        return -1;
    long total = (long)def->nscenarios * (def->nsuspensions ? def->nsuspensions : 1);
    for (int k = 0; k < def->nvary && total <= IH_PLAN_MAX_RUNS; k++) {
        if (def->vary[k].nvalues < 0) return -1;
        total *= def->vary[k].nvalues;
    }
    return total;
}

ih_plan_def ih_plan_default_def(void) {
    ih_plan_def d;
    memset(&d, 0, sizeof d);
    d.size = sizeof d;
    return d;
}

static ih_status check_def(const ih_plan_def *def, size_t def_size) {
    if (!def) { ih_set_error("ih_plan_create: def is NULL"); return IH_ERR_INPUT; }
    if (ih_check_size("ih_plan_create", "sizeof *def", def_size, sizeof *def) != IH_OK ||
        ih_check_size("ih_plan_create", "def->size", def->size, sizeof *def) != IH_OK)
        return IH_ERR_INPUT;
    if (def->nscenarios < 1 || !def->scenarios || def->nsuspensions < 0 || (def->nsuspensions && !def->suspensions) ||
        def->nsets < 0 || (def->nsets && !def->sets) || def->nvary < 0 || (def->nvary && !def->vary) ||
        def->shard_n < 0 || (def->shard_n && (def->shard_k < 1 || def->shard_k > def->shard_n))) {
        ih_set_error("ih_plan_create: scenarios %d, suspensions %d, sets %d, vary %d, shard %d/%d (valid: at least one "
                     "scenario, lists not NULL where counted, 1 <= shard_k <= shard_n or both 0)", def->nscenarios,
                     def->nsuspensions, def->nsets, def->nvary, def->shard_k, def->shard_n);
        return IH_ERR_INPUT;
    }
    for (int i = 0; i < def->nscenarios; i++)
        if (!def->scenarios[i]) { ih_set_error("ih_plan_create: scenarios[%d] is NULL", i); return IH_ERR_INPUT; }
    for (int i = 0; i < def->nsuspensions; i++)
        if (!def->suspensions[i]) { ih_set_error("ih_plan_create: suspensions[%d] is NULL", i); return IH_ERR_INPUT; }
    for (int i = 0; i < def->nsets; i++)
        if (!def->sets[i]) { ih_set_error("ih_plan_create: sets[%d] is NULL", i); return IH_ERR_INPUT; }
    for (int k = 0; k < def->nvary; k++) {
        const ih_plan_vary *v = &def->vary[k];
        if (ih_check_size("ih_plan_create", "vary[k].size", v->size, sizeof *v) != IH_OK) return IH_ERR_INPUT;
        int ok = v->key && v->nvalues >= 1 && v->values;
        for (int j = 0; ok && j < v->nvalues; j++) ok = v->values[j] != NULL;
        if (!ok) { ih_set_error("ih_plan_create: vary[%d] (valid: a key and at least one value, none NULL)", k); return IH_ERR_INPUT; }
    }
    long total = ih_plan_size_sized(def, def_size);
    if (total > IH_PLAN_MAX_RUNS) {
        ih_set_error("the plan has more than %d runs (valid: at most %d): fewer files or --vary values, or split it "
                     "into several batches", IH_PLAN_MAX_RUNS, IH_PLAN_MAX_RUNS);
        return IH_ERR_INPUT;
    }
    return IH_OK;
}

/* Two runs of the plan would share a folder (a file listed twice, a --vary value given twice):
 * IH_ERR_INPUT naming them (their runs would overwrite each other, or one fail as "in use"). */
static ih_status check_unique(const ih_plan *p) {
    char eb[IH_ECHO_LEN];
    for (int i = 0; i < p->nscen; i++)
        for (int j = i + 1; j < p->nscen; j++)
            if (!strcmp(p->scen_name[i], p->scen_name[j])) {
                ih_set_error("scenarios %d and %d are one file (%s): their runs would share the folders %s/%s/... (valid: each file once)",
                             i + 1, j + 1, ih_echo(p->scen[j], eb, sizeof eb), p->outdir, p->scen_name[i]);
                return IH_ERR_INPUT;
            }
    for (int i = 0; i < p->nsusp; i++)
        for (int j = i + 1; j < p->nsusp; j++)
            if (!strcmp(p->susp_name[i], p->susp_name[j])) {
                ih_set_error("suspensions %d and %d are one file (%s): their runs would share the folders .../%s (valid: each file once)",
                             i + 1, j + 1, ih_echo(p->susp[j], eb, sizeof eb), p->susp_name[i]);
                return IH_ERR_INPUT;
            }
    for (int k = 0; k < p->nvary; k++)
        for (int i = 0; i < p->nval[k]; i++)
            for (int j = i + 1; j < p->nval[k]; j++)
                if (!strcmp(p->vary_val[k][i], p->vary_val[k][j])) {
                    ih_set_error("vary %s: the value '%s' is given twice (values %d and %d): their runs would share a folder "
                                 "(valid: each value once)", p->vary_key[k], ih_echo(p->vary_val[k][j], eb, sizeof eb), i + 1, j + 1);
                    return IH_ERR_INPUT;
                }
    return IH_OK;
}

ih_status ih_plan_create_sized(const ih_plan_def *def, size_t def_size, ih_plan **out) {
    if (!out) { ih_set_error("ih_plan_create: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    ih_status st = check_def(def, def_size);
    if (st != IH_OK) return st;
    ih_plan *p = calloc(1, sizeof *p);
    long total = ih_plan_size_sized(def, def_size);
    if (!p || copy_inputs(p, def, NULL) != 0 || !(p->runs = calloc((size_t)(total > 0 ? total : 1), sizeof *p->runs))) {
        ih_plan_free(p);
        ih_set_error("ih_plan_create: out of memory");
        return IH_ERR_IO;
    }
    if ((st = check_unique(p)) != IH_OK) { ih_plan_free(p); return st; }
    int ns = p->nsusp ? p->nsusp : 1;
    for (long i = 0; i < total; i++) {
        if (def->shard_n > 0 && i % def->shard_n != def->shard_k - 1) continue;
        plan_run *r = &p->runs[p->nruns++]; /* counted at once: ih_plan_free releases what it holds */
        if (!(r->value = calloc((size_t)p->nvary + 1, sizeof *r->value))) { ih_plan_free(p); ih_set_error("ih_plan_create: out of memory"); return IH_ERR_IO; }
        long rest = i;
        for (int k = p->nvary - 1; k >= 0; k--) {
            r->value[k] = (int)(rest % p->nval[k]);
            rest /= p->nval[k];
        }
        r->susp = p->nsusp ? (int)(rest % ns) : -1;
        r->scen = (int)(rest / ns);
        if (make_run(p, r, NULL, 0, NULL) != 0) { ih_plan_free(p); return IH_ERR_INPUT; }
    }
    *out = p;
    return IH_OK;
}

ih_status ih_plan_variants(const ih_plan *base, const ih_plan_variant *v, int n, ih_plan **out) {
    if (!out) { ih_set_error("ih_plan_variants: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (!base || (n > 0 && !v) || n < 0) { ih_set_error("ih_plan_variants: %s", !base ? "base is NULL" : "variants NULL or n < 0"); return IH_ERR_INPUT; }
    for (int i = 0; i < n; i++)
        if (ih_check_size("ih_plan_variants", "variants[i].size", v[i].size, sizeof *v) != IH_OK) return IH_ERR_INPUT;
    for (int i = 0; i < n; i++)
        if (v[i].run < 0 || v[i].run >= base->nruns || v[i].nsets < 0 || (v[i].nsets && !v[i].sets)) {
            ih_set_error("ih_plan_variants: variants[%d]: run %d, nsets %d (valid: a run of the base plan, 0 <= %d)", i, v[i].run,
                         v[i].nsets, base->nruns - 1);
            return IH_ERR_INPUT;
        }
    ih_plan *p = calloc(1, sizeof *p);
    if (!p || copy_inputs(p, NULL, base) != 0 || !(p->runs = calloc((size_t)(n > 0 ? n : 1), sizeof *p->runs))) {
        ih_plan_free(p);
        ih_set_error("ih_plan_variants: out of memory");
        return IH_ERR_IO;
    }
    for (int i = 0; i < n; i++) {
        const plan_run *o = &base->runs[v[i].run];
        plan_run *r = &p->runs[p->nruns++];
        if (!(r->value = calloc((size_t)p->nvary + 1, sizeof *r->value))) { ih_plan_free(p); ih_set_error("ih_plan_variants: out of memory"); return IH_ERR_IO; }
        r->scen = o->scen;
        r->susp = o->susp;
        memcpy(r->value, o->value, sizeof *r->value * (size_t)p->nvary);
        if (make_run(p, r, v[i].sets, v[i].nsets, v[i].suffix) != 0) { ih_plan_free(p); return IH_ERR_INPUT; }
    }
    *out = p;
    return IH_OK;
}

int ih_plan_count(const ih_plan *p) { return p ? p->nruns : 0; }

const char *ih_plan_scenario_name(const ih_plan *p, int i) { return p && i >= 0 && i < p->nscen ? p->scen_name[i] : NULL; }

const char *ih_plan_suspension_name(const ih_plan *p, int i) {
    return p && i >= 0 && i < p->nsusp ? p->susp_name[i] : p && i == -1 ? "default" : NULL;
}

ih_status ih_plan_get_sized(const ih_plan *p, int i, ih_plan_run *out, size_t out_size) {
    if (!p || !out || i < 0 || i >= p->nruns) {
        ih_set_error("ih_plan_get: %s", !p ? "plan is NULL" : !out ? "out is NULL" : "run index out of range");
        return IH_ERR_INPUT;
    }
    if (ih_check_size("ih_plan_get", "sizeof *out", out_size, sizeof *out) != IH_OK) return IH_ERR_INPUT;
    const plan_run *r = &p->runs[i];
    memset(out, 0, sizeof *out);
    out->size = sizeof *out;
    out->scenario = r->scen;
    out->suspension = r->susp;
    out->value = r->value;
    out->scenario_name = p->scen_name[r->scen];
    out->suspension_name = r->susp >= 0 ? p->susp_name[r->susp] : "default";
    out->name = r->name;
    out->dir = r->dir;
    out->tags = r->tags;
    out->sets = (const char *const *)r->sets;
    out->nsets = r->nsets;
    out->fingerprint = r->fingerprint;
    out->model = r->model;
    return IH_OK;
}

json_t *st_load_summary(const char *dir) {
    char path[PATH_MAX];
    if (!ih_manifest_ok(dir, "summary.json") || ih_path_join(path, sizeof path, dir, "summary.json") != 0) return NULL;
    json_error_t e;
    return json_load_file(path, 0, &e);
}

int ih_plan_run_done(const ih_plan *p, int i) {
    if (!p || i < 0 || i >= p->nruns || !p->runs[i].fingerprint[0]) return 0;
    const plan_run *r = &p->runs[i];
    json_t *s = st_load_summary(r->dir), *fp = s ? json_object_get(s, "inputs_fingerprint") : NULL;
    int ok = json_is_string(fp) && !strcmp(json_string_value(fp), r->fingerprint);
    json_decref(s);
    return ok && ih_manifest_ok(r->dir, "trace.csv");
}
