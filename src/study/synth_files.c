/* The synthesis' files of ihsim_study.h (ih_synth_files): the chunk files of a plan, and the
 * catalogue built from them (`ihsim synth`, Python's ihsim.synth). Invariants: chunk k holds the
 * plan's wirings of indices [k IH_SYNTH_CHUNK, (k + 1) IH_SYNTH_CHUNK) in index order, one CSV line
 * each, and is written under a temporary then renamed, so a chunk on disk is complete; its folder
 * is named by the plan id, which hashes everything a row depends on (ihsim's version, the plan's
 * filters, the bytes of the design and vehicle files), so chunks of two plans never mix; the
 * catalogue is rebuilt from the chunks in index order with the classes, names, front and scores
 * computed over the whole of it, so shards merged give the bytes of one run. An ih_synth_files
 * is not changed after ih_synth_files_create (distinct chunks may be written from many threads). */
#define _GNU_SOURCE
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/core.h"
#include "ihsim/ihsim_study.h"
#include "study/synth_catalogue.h"
#include "study/synth_plan.h"

struct ih_synth_files {
    const ih_synth *y;
    char *outdir, *design_path, *vehicle_path;
    const ih_io_hooks *io;
    double weight[4];
    int top;
    double f_bounce_Hz, m_corner_kg[2]; /* the design's bounce target (the front's constraint) */
    char plan_id[32], parts[PATH_MAX];
};

ih_synth_files_def ih_synth_files_default_def(void) {
    ih_synth_files_def d;
    memset(&d, 0, sizeof d);
    d.size = sizeof d;
    d.outdir = "out/synth";
    d.weight[0] = 0.3, d.weight[1] = 0.5, d.weight[2] = 0.1, d.weight[3] = 0.1;
    d.top = 10;
    return d;
}

/* The def's checks: IH_OK or IH_ERR_INPUT naming the field and its range. */
static ih_status files_def_ok(const ih_synth *y, const ih_synth_files_def *def) {
    static const char fn[] = "ih_synth_files_create";
    if (!y || !def) { ih_set_error("%s: y or def is NULL", fn); return IH_ERR_INPUT; }
    if (ih_check_size(fn, "def->size", def->size, sizeof *def) != IH_OK) return IH_ERR_INPUT;
    if (!def->outdir || !def->outdir[0] || strlen(def->outdir) > PATH_MAX - 200) {
        ih_set_error("%s: def->outdir (valid: a folder name of 1 .. %d characters, the system's PATH_MAX less room "
                     "for synth's own names)", fn, PATH_MAX - 200);
        return IH_ERR_INPUT;
    }
    if (!def->design_path) { ih_set_error("%s: def->design_path is NULL (valid: the design template's file)", fn); return IH_ERR_INPUT; }
    double sum = 0;
    for (int i = 0; i < 4; i++) {
        if (!isfinite(def->weight[i]) || def->weight[i] < 0 || def->weight[i] > 1e6) sum = NAN;
        sum += def->weight[i];
    }
    if (!(sum > 0)) {
        ih_set_error("%s: def->weight %g %g %g %g (valid: each finite and 0 .. 1e6, not all 0)", fn, def->weight[0],
                     def->weight[1], def->weight[2], def->weight[3]);
        return IH_ERR_INPUT;
    }
    if (def->top < 0 || def->top > 1000) { ih_set_error("%s: def->top %d (valid: 0 .. 1000)", fn, def->top); return IH_ERR_INPUT; }
    return IH_OK;
}

/* The plan id: the filters, ihsim's version and the bytes of the design and vehicle templates, so
 * that changing any of them starts a new plan instead of mixing rows. */
static void plan_id(ih_synth_files *f) {
    char buf[512];
    int n = snprintf(buf, sizeof buf, "%s|", IH_VERSION);
    n += synth_plan_key(f->y, buf + n, sizeof buf - (size_t)n);
    unsigned long long h = ih_fnv(IH_FNV_START, buf, (size_t)n);
    h = ih_fnv_file(h, f->design_path);
    if (f->vehicle_path) h = ih_fnv_file(h, f->vehicle_path);
    snprintf(f->plan_id, sizeof f->plan_id, "%016llx", h);
    snprintf(f->parts, sizeof f->parts, "%s/parts/%s", f->outdir, f->plan_id);
}

ih_status ih_synth_files_create(const ih_synth *y, const ih_synth_files_def *def, ih_synth_files **out) {
    if (!out) { ih_set_error("ih_synth_files_create: out is NULL"); return IH_ERR_INPUT; }
    *out = NULL;
    if (files_def_ok(y, def) != IH_OK) return IH_ERR_INPUT;
    ih_suspension_def d;
    if (ih_suspension_load_design(def->design_path, &d) != IH_OK) return IH_ERR_INPUT;
    ih_synth_files *f = calloc(1, sizeof *f);
    if (f) {
        f->outdir = strdup(def->outdir);
        f->design_path = strdup(def->design_path);
        f->vehicle_path = def->vehicle_path ? strdup(def->vehicle_path) : NULL;
    }
    if (!f || !f->outdir || !f->design_path || (def->vehicle_path && !f->vehicle_path)) {
        ih_suspension_def_release(&d);
        ih_synth_files_free(f);
        ih_set_error("ih_synth_files_create: out of memory");
        return IH_ERR_IO;
    }
    f->y = y;
    f->io = def->io;
    memcpy(f->weight, def->weight, sizeof f->weight);
    f->top = def->top;
    f->f_bounce_Hz = d.design.f_bounce_Hz;
    f->m_corner_kg[0] = d.design.m_corner_kg[0], f->m_corner_kg[1] = d.design.m_corner_kg[1];
    ih_suspension_def_release(&d);
    plan_id(f);
    *out = f;
    return IH_OK;
}

void ih_synth_files_free(ih_synth_files *f) {
    if (!f) return;
    free(f->outdir);
    free(f->design_path);
    free(f->vehicle_path);
    free(f);
}

const char *ih_synth_files_plan_id(const ih_synth_files *f) { return f ? f->plan_id : ""; }
const char *ih_synth_files_parts_dir(const ih_synth_files *f) { return f ? f->parts : ""; }

long ih_synth_chunk_count(const ih_synth_files *f) {
    return f ? (ih_synth_space_size(f->y) + IH_SYNTH_CHUNK - 1) / IH_SYNTH_CHUNK : 0;
}

int ih_synth_chunk_in_plan(const ih_synth_files *f, long k) {
    return f && k >= 0 && k < ih_synth_chunk_count(f) && ih_synth_range_in_plan(f->y, k * IH_SYNTH_CHUNK, (k + 1) * IH_SYNTH_CHUNK);
}

/* chunk k's file name in the parts folder */
static void chunk_name(long k, char *out, size_t len) { snprintf(out, len, "chunk_%06ld.csv", k); }

int ih_synth_chunk_done(const ih_synth_files *f, long k) {
    char name[64], p[PATH_MAX + 64];
    if (!f) return 0;
    chunk_name(k, name, sizeof name);
    snprintf(p, sizeof p, "%s/%s", f->parts, name);
    return access(p, R_OK) == 0;
}

int ih_synth_chunk_in_shard(long k, int shard_k, int shard_n) {
    if (shard_n == 0) return shard_k == 0;
    return shard_k >= 1 && shard_k <= shard_n && k >= 0 && k % shard_n == shard_k - 1;
}

ih_status ih_synth_chunk_write(const ih_synth_files *f, long k) {
    if (!f || k < 0 || k >= ih_synth_chunk_count(f)) {
        ih_set_error("ih_synth_chunk_write: chunk %ld (valid: 0 .. %ld)", k, f ? ih_synth_chunk_count(f) - 1 : -1L);
        return IH_ERR_INPUT;
    }
    char name[64];
    chunk_name(k, name, sizeof name);
    ih_file *out;
    if (ih_mkdirs(f->parts) != IH_OK || ih_file_open(f->parts, name, f->io, &out) != IH_OK) return IH_ERR_IO;
    long size = ih_synth_space_size(f->y), lo = k * IH_SYNTH_CHUNK, hi = lo + IH_SYNTH_CHUNK < size ? lo + IH_SYNTH_CHUNK : size;
    for (long i = lo; i < hi; i++) {
        if (!ih_synth_in_plan(f->y, i)) continue;
        ih_synth_row r;
        if (ih_synth_evaluate(f->y, i, &r) == IH_ERR_SOLVER) { r.feasible = 0; snprintf(r.reason, sizeof r.reason, "internal error"); }
        ih_synth_row_write(ih_file_stream(out), &r);
    }
    return ih_file_commit(out);
}

/* ---------------------------------------------------------------- rows as CSV */

static const char *const row_cols =
    "index,wiring,types,pipes,lines,dof,lesis_order,feasible,reason,k_bounce_front_N_per_m,k_bounce_rear_N_per_m,"
    "f_bounce_front_Hz,f_bounce_rear_Hz,k_roll_Nm_per_rad,k_pitch_Nm_per_rad,k_warp_Nm_per_rad,rsdr,"
    "k_roll_m004_Nm_per_rad,k_roll_p004_Nm_per_rad,k_pitch_m004_Nm_per_rad,k_pitch_p004_Nm_per_rad,"
    "k_warp_m004_Nm_per_rad,k_warp_p004_Nm_per_rad,rsdr_m004,rsdr_p004,c_bounce_front_N,c_bounce_rear_N,"
    "c_roll_front_Nm,c_roll_rear_Nm,vpi_scale_bounce,vpi_scale_roll,vpi_scale_pitch,vpi_scale_warp,vpi,"
    "p_load_min_Pa,p_load_max_Pa,level_deg_max,esis";

const char *ih_synth_row_columns(void) { return row_cols; }

static void num(FILE *f, double x) {
    if (isfinite(x)) fprintf(f, ",%.9g", x);
    else fprintf(f, ",");
}

ih_status ih_synth_row_write(FILE *f, const ih_synth_row *r) {
    if (!f || !r) { ih_set_error("ih_synth_row_write: out or row is NULL"); return IH_ERR_INPUT; }
    fprintf(f, "%ld,\"%s\",%.4s,%d,%d,%d,%d,%d,\"%s\"", r->index, r->wiring, r->wiring, r->pipes, r->lines, r->dof, r->lesis_order,
            r->feasible, r->reason);
    const double v[] = { r->k_bounce_front[0], r->k_bounce_rear[0], r->f_bounce_front_Hz, r->f_bounce_rear_Hz, r->k_roll[0],
                         r->k_pitch[0], r->k_warp[0], r->rsdr[0], r->k_roll[1], r->k_roll[2], r->k_pitch[1], r->k_pitch[2],
                         r->k_warp[1], r->k_warp[2], r->rsdr[1], r->rsdr[2], r->c_bounce_front, r->c_bounce_rear,
                         r->c_roll_front, r->c_roll_rear, r->vpi_scale[0], r->vpi_scale[1], r->vpi_scale[2], r->vpi_scale[3],
                         r->vpi, r->p_load_min_Pa, r->p_load_max_Pa, r->level_deg_max };
    int shown = r->k_bounce_front[0] > 0 || r->feasible;
    for (size_t i = 0; i < sizeof v / sizeof *v; i++) num(f, shown ? v[i] : NAN);
    fprintf(f, ",%s\n", r->esis);
    if (ferror(f)) { ih_set_error("ih_synth_row_write: the stream reports a write error"); return IH_ERR_IO; }
    return IH_OK;
}

/* ---------------------------------------------------------------- the catalogue step */

ih_status ih_synth_catalogue_sized(const ih_synth_files *f, ih_synth_catalogue_info *out, size_t out_size) {
    if (!f) { ih_set_error("ih_synth_catalogue: f is NULL"); return IH_ERR_INPUT; }
    if (out && ih_check_size("ih_synth_catalogue", "out_size", out_size, sizeof *out) != IH_OK) return IH_ERR_INPUT;
    sc_opts o = { f->y, f->outdir, f->design_path, f->parts, f->plan_id, f->io, { 0 }, f->top, f->f_bounce_Hz,
                  { f->m_corner_kg[0], f->m_corner_kg[1] }, ih_synth_chunk_count(f) };
    memcpy(o.weight, f->weight, sizeof o.weight);
    ih_synth_catalogue_info info = { sizeof info, 0, 0, 0, 0 };
    ih_status st = sc_build(&o, &info);
    if (st == IH_OK && out) *out = info;
    return st;
}
