/* The three file kinds (vehicle, suspension, scenario): their schemas and validation. */
#ifndef IH_IO_MODEL_FILES_H
#define IH_IO_MODEL_FILES_H

#include <stdio.h>

#include "core/core.h"
#include "ihsim/ihsim.h"
#include "ihsim/ihsim_io.h"
#include "io/ini.h"

extern const ihini_schema ih_vehicle_schema, ih_suspension_schema, ih_scenario_schema;

/* What the suspension and scenario keys are read into before the checks turn them into the
 * definition (pipes by port names, paths as written, speed in either unit, the steer table as text);
 * model_text.c fills them from a definition to write it back. */
typedef struct { char from[16], to[16]; double length_m, diameter_m; int inertance; } pipe_stage;
/* [design] as read: the definition's design (first: its keys' offsets are def_design's) and the
 * numbered per-axle targets of three or more axles, which the loader moves into m_corner_kg, ts_m. */
typedef struct {
    def_design d;
    double m_num_kg[IH_MAX_AXLE], ts_num_m[IH_MAX_AXLE];
} design_stage;
typedef struct {
    def_suspension def;
    design_stage design;   /* [design]'s keys, copied to def.design by the loaders */
    pipe_stage pipe[IH_MAX_PIPES];
    char pipe_name[IH_MAX_PIPES][64];
    int named, numbered;   /* strut or port names seen: fl fr rl rr, and 1l 1r 2l ... */
    int nstation;          /* one past the highest station named (numbered form), before the checks */
    int bar_rear;          /* [bar.rear] given (two axles only) */
    char bar_section[IH_MAX_AXLE][12]; /* the section that set each axle's bar ([bar.front] and [bar.1] name one) */
} susp_stage;
typedef struct {
    def_scenario def;
    char vehicle[IH_PATH_MAX], suspension[IH_PATH_MAX], csv[IH_PATH_MAX];
    char steer_table[4096], steer_csv[IH_PATH_MAX];
    double sis_speed_kmh, sis_speed_mps;
    double speed_mps, speed_kmh;
    char bump_name[IH_MAX_BUMPS][64];
    int models_given;   /* the vehicle and suspension come from memory: their keys are optional */
} scen_stage;

/* A definition as an INI text the loaders read back to the same definition, every double to 17
 * significant digits (model_text.c): malloc'd into *text; IH_OK, IH_ERR_INPUT (a text field that
 * INI cannot carry: a line break, a ';' comment start) or IH_ERR_IO (memory). */
ih_status ih_vehicle_text_of(const def_vehicle *v, char **text);
ih_status ih_suspension_text_of(const def_suspension *s, char **text);
ih_status ih_scenario_text_of(const def_scenario *c, char **text);
/* The checks a file gets, for definitions handed to the API in memory (the analyses' *_of_defs,
 * props, mode stiffness, size): each non-NULL one written as its text and read by its loader
 * (design: the suspension as a design input of `ihsim size`). IH_OK or the loader's status and
 * message ("(suspension definition):LINE: [strut.rl] A3_m2 ..."). Sizes are the caller's to check. */
ih_status ih_defs_check(const def_scenario *c, const def_vehicle *v, const def_suspension *s, int design);

/* The loaders of ihsim.h on a file (text NULL) or on a text in memory named `path` in messages
 * (relative paths in it resolve against path's directory). models_given: the scenario's vehicle
 * and suspension keys are optional (the caller gives both definitions). */
ih_status ih_vehicle_load_src(const char *path, const char *text, const char *const *ov, int nov, def_vehicle *out);
ih_status ih_suspension_load_src(const char *path, const char *text, const char *const *ov, int nov,
                                 def_suspension *out);
ih_status ih_suspension_load_design_src(const char *path, const char *text, def_suspension *out);
ih_status ih_scenario_load_src(const char *path, const char *text, int models_given, const char *const *ov, int nov,
                               def_scenario *out);

/* ih_write_key_reference and ih_suspension_write are public: ihsim_io.h. */
/* ih_suspension_write on the engine's definition (the public one converts and calls this). */
void io_suspension_write(FILE *f, const def_suspension *s, const char *comment);

#endif
