/* Internal to src/study: the catalogue step of ih_synth_catalogue (synth_catalogue.c). */
#ifndef IH_STUDY_SYNTH_CATALOGUE_H
#define IH_STUDY_SYNTH_CATALOGUE_H

#include "ihsim/ihsim_study.h"

/* What the catalogue step reads: the synthesis, its folder and chunks, the score and the front's target. */
typedef struct sc_opts {
    const ih_synth *syn;
    const char *outdir, *design_path, *parts, *plan_id;
    const ih_io_hooks *io;
    double weight[4];
    int top;
    double f_bounce_Hz, m_corner_kg[2];
    long nchunks;
} sc_opts;

/* Field k (0-based) of a catalogue or chunk CSV line into out (len bytes, cut to fit): a quoted
 * field without its quotes. 0, or -1 when the line has fewer fields. */
int sc_field(const char *line, int k, char *out, size_t len);

/* Read the chunks, derive the columns, write the set; info's counts filled (top -1 on a write
 * error). IH_OK, IH_ERR_INPUT (a chunk missing) or IH_ERR_IO, the message set. */
ih_status sc_build(const sc_opts *y, ih_synth_catalogue_info *info);

#endif
