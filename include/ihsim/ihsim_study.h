/* ihsim studies over models (ihsim.h): the threshold search behind the critical speed (a scan and
 * bisection of one parameter for the lowest value that meets a yes/no criterion), the critical
 * entrance speed of a handling scenario, the ranking and Pareto front of a set of candidates, and
 * the synthesis of interconnections (the space of wirings, the evaluation of one, the chunk files
 * and catalogue of a plan), the sweep's search in rounds and batch plans. `ihsim sweep`, `ihsim
 * batch --critical-speed`, `ihsim synth` and Python's ihsim.sweep / ihsim.synth are clients of these
 * functions; none of them forks or touches signals: the caller runs the tasks (chunks, points).
 * SI units (speeds in m/s); the generic search ih_bracket works in the caller's unit.
 *
 * Thread safety: as ihsim.h. Nothing here keeps state between calls: an ih_bracket is the
 * caller's object (one thread at a time), ih_critical_speed only reads its model (it runs a copy),
 * the ranking functions only read their inputs, an ih_synth is read only once made.
 * Errors: every function returning ih_status gives IH_OK or IH_ERR_INPUT (a bad argument: the
 * message in ih_last_error() names the function, the field and its valid range) or, from
 * ih_critical_speed, a run's IH_ERR_IO / IH_ERR_INPUT; on an error *out is not written. */
#ifndef IHSIM_IHSIM_STUDY_H
#define IHSIM_IHSIM_STUDY_H

#include <stddef.h>

#include "ihsim/ihsim.h"
#include "ihsim/ihsim_io.h"

/* ------------------------------------------------------------------ threshold search */

#define IH_BRACKET_MAX_GRID 10000 /* scan points at most */
#define IH_BRACKET_MIN_REL 1e-9   /* step and resolution at least this fraction of hi - lo: at most 30 halvings */

typedef enum {
    IH_BRACKET_RUNNING = 0,  /* ih_bracket_next gives the next point to try */
    IH_BRACKET_FOUND = 1,    /* below and above bracket the crossing within the resolution */
    IH_BRACKET_MET_AT_LO = 2,/* met at the first point: no bracket (above = lo) */
    IH_BRACKET_NOT_MET = 3   /* not met at any scan point up to hi (below = the last) */
} ih_bracket_state;

/* A search for the lowest x in [lo, hi] whose criterion is met, assuming it stays met above:
 * the scan lo, lo + step, ... (at most hi; step 0: lo then hi) up to the first point that meets it,
 * then bisection of (below, above] until above - below <= resolution. The caller runs each point
 * (ih_bracket_next) and reports it (ih_bracket_report); the fields are read-only to the caller. */
typedef struct ih_bracket {
    size_t size;                 /* sizeof(ih_bracket), set by ih_bracket_init */
    double lo, hi, step, resolution; /* the caller's unit (ih_critical_speed: m/s) */
    long grid;                   /* points of the scan (2 for step 0) */
    long index;                  /* the next scan point, grid once the scan ended */
    int runs;                    /* points reported */
    double below, above;         /* the highest point not met, the lowest met (NAN: none yet) */
    ih_bracket_state state;
} ih_bracket;

/* Start a search into *b (the caller's; b_size = sizeof *b: ih_bracket_init passes it). Valid:
 * lo, hi finite with lo < hi; step 0 or finite with step >= IH_BRACKET_MIN_REL (hi - lo) and at
 * most IH_BRACKET_MAX_GRID scan points; resolution finite, > 0 and >= IH_BRACKET_MIN_REL (hi - lo). */
IH_API ih_status ih_bracket_init_sized(ih_bracket *b, size_t b_size, double lo, double hi, double step, double resolution);
#define ih_bracket_init(b, lo, hi, step, res) ih_bracket_init_sized((b), sizeof *(b), (lo), (hi), (step), (res))
/* The next point to try into *x: 1, or 0 when the search has ended (b->state says how). */
IH_API int ih_bracket_next(const ih_bracket *b, double *x);
/* Report the point ih_bracket_next gave (x, bit-equal) as met (1) or not (0). IH_ERR_INPUT for
 * another x, an ended search or a size that is not this library's (b unchanged). */
IH_API ih_status ih_bracket_report(ih_bracket *b, double x, int met);
/* The points a search of these bounds takes at most: the scan and the halvings after it. */
IH_API int ih_bracket_max_runs(const ih_bracket *b);

/* ------------------------------------------------------------------ critical speed */

#define IH_CRITICAL_MAX_MPS 100.0          /* the scenario's speed range: 0 .. 100 m/s (360 km/h) */
#define IH_CRITICAL_MIN_RES_MPS (1e-6 / 3.6) /* step and resolution at least 1e-6 km/h (ihsim sweep's floor) */
#define IH_CRITICAL_STUDY_MIN_RES_KMH 1e-3 /* a study's resolution at least this: its runs' speeds are named "%.4f" */

typedef enum {
    IH_CRITERION_LIFT = 0,       /* both tyres of one side unloaded (summary two_wheel_lift) */
    IH_CRITERION_LIFT_HEIGHT = 1,/* both wheels of one side lifted by [stop] lift_height_m (two_wheel_lift_height) */
    IH_CRITERION_ROLLOVER = 2    /* roll beyond [stop] rollover_deg (rollover) */
} ih_criterion;

/* One run of the search, handed to ih_critical_def.on_run (valid during the call). */
typedef struct ih_critical_run {
    double speed_mps;            /* the entrance speed run */
    int met;                     /* the criterion held */
    ih_status status;            /* IH_OK or IH_ERR_SOLVER (the run up to the failure counts, as in ihsim sweep) */
    const ih_summary *summary;
    const char *outdir;          /* the run's folder, or NULL without def->outdir */
} ih_critical_run;

/* The search; fill with ih_critical_default_def(). */
typedef struct ih_critical_def {
    size_t size;                 /* sizeof(ih_critical_def), set by ih_critical_default_def(); checked */
    ih_criterion criterion;      /* default IH_CRITERION_LIFT */
    double lo_mps, hi_mps;       /* entrance speeds, 0 <= lo < hi <= IH_CRITICAL_MAX_MPS (default 30 .. 100 km/h) */
    double step_mps;             /* 0 (default): lo, hi, then bisection (batch --critical-speed); > 0: the scan of sweep --speed */
    double resolution_mps;       /* the bracket's width at the end (within 1e-9 of it: km/h round in m/s),
                                    >= IH_CRITICAL_MIN_RES_MPS (default 0.5 km/h) */
    double wall_limit_s;         /* 0 (default): none; else no run starts after this much wall time (s) */
    const char *outdir;          /* NULL (default): no files; else each run's trace.csv and summary.json in
                                    OUTDIR/v<speed in km/h> (the names of ihsim sweep) */
    const ih_run_options *run_options; /* each run's options (NULL: the defaults); outdir replaced as above,
                                    summary_json ignored (each run's summary goes to on_run) */
    int (*on_run)(void *user, const ih_critical_run *run); /* after each run (may be NULL); nonzero stops */
    void *user;
} ih_critical_def;
/* The defaults, size set. */
IH_API ih_critical_def ih_critical_default_def(void);

/* The outcome: state FOUND gives critical_mps (the bracket's upper end). */
typedef struct ih_critical_result {
    size_t size;                 /* sizeof(ih_critical_result), set by the library */
    ih_bracket_state state;      /* FOUND, MET_AT_LO, NOT_MET, or RUNNING when stopped (on_run or the wall limit) */
    int stopped;                 /* 1: on_run asked to stop, 2: the wall limit, 0: neither */
    double critical_mps;         /* above_mps when FOUND, else NAN */
    double below_mps, above_mps; /* the bracket (NAN: none) */
    double amplitude_deg;        /* the fishhook amplitude found by the first run and kept (NAN: none) */
    int runs;
} ih_critical_result;

/* The lowest entrance speed of handling model m that meets def's criterion, as `ihsim sweep`: the
 * first run finds a fishhook's amplitude by its SIS pre-run, every later run keeps it. m is only
 * read (the runs use a copy). IH_ERR_INPUT for a ride scenario or a bad def (field and range named);
 * a run's IH_ERR_INPUT / IH_ERR_IO ends the search with it. out: the caller's, out_size = sizeof *out. */
IH_API ih_status ih_critical_speed_sized(const ih_model *m, const ih_critical_def *def, ih_critical_result *out,
                                         size_t out_size);
#define ih_critical_speed(m, def, out) ih_critical_speed_sized((m), (def), (out), sizeof *(out))

/* ------------------------------------------------------------------ ranking and Pareto front */

/* The non-dominated set of n candidates with nobj objectives each (objectives[i * nobj + k];
 * minimise[k] 1: lower is better, 0: higher). a dominates b when it is no worse in every objective
 * and better in one; a NaN objective makes a comparison false (such a row dominates none and none
 * dominates it). eligible (NULL: all) limits both sides to the rows with eligible[i] != 0;
 * on_front[i] (the caller's, n ints) 1 for an eligible row no eligible row dominates, else 0.
 * O(n^2 nobj). IH_ERR_INPUT: NULL arrays, n < 0, nobj < 1. */
IH_API ih_status ih_pareto_front(const double *objectives, int n, int nobj, const int *minimise, const int *eligible,
                                 int *on_front);

/* The order of n candidates by their nkey keys (keys[i * nkey + k], lower is better), compared
 * key by key (a NaN after every number), then by index: order[r] (the caller's, n ints) is the
 * candidate of rank r + 1. IH_ERR_INPUT: NULL arrays, n < 0, nkey < 1; IH_ERR_IO: out of memory. */
IH_API ih_status ih_rank_order(const double *keys, int n, int nkey, int *order);

/* Competition ranks of n keys, lower is better: rank[i] = 1 + the keys ahead of key i by more
 * than the larger of their noise floors (floor_abs[i] >= 0, the key's unit; NULL: 0) and 1e-9 of
 * the larger magnitude, so keys within a floor tie; a NaN key gets rank 0 and is ahead of none. */
IH_API ih_status ih_competition_rank(const double *key, const double *floor_abs, int n, int *rank);

/* ------------------------------------------------------------------ synthesis of interconnections */

/* The space of interconnections (docs/SYNTHESIS.md): a strut type per corner (A twin gas, B single
 * gas) and a partition of the 12 ports (1, 3 and 4 of each strut) into lines of one medium. Every
 * wiring has an index (type combination, then the oil partition, then the gas partition) and a
 * string that reads back: "TYPES:" (fl fr rl rr) and the lines, e.g.
 * "BBBB:fl1-rr3,fr1-rl3,fl3-rr1,fr3-rl1"; the canonical one of a mirror pair (left <-> right) is
 * the one whose string is not above its mirror's. A synthesis (`ihsim synth`) evaluates the
 * canonical wirings of a plan against a design template: classification, sizing as ih_size,
 * fixed-body properties, load cases. Strings are at most IH_WIRING_LEN bytes with the terminator. */
#define IH_WIRING_LEN 160

/* A synthesis: the space, the plan and the templates (opaque; read only once made, so many
 * threads may evaluate with one). */
typedef struct ih_synth ih_synth;

/* Fill with ih_synth_default_def(). */
typedef struct ih_synth_def {
    size_t size;                       /* sizeof(ih_synth_def), set by ih_synth_default_def(); checked */
    const ih_suspension_def *design;   /* the design template (ih_suspension_load_design); required */
    const ih_vehicle_def *vehicle;     /* the vehicle of the load cases (tyres, unsprung masses): two axles;
                                          required when load_cases is 1. Both are copied by ih_synth_create */
    int load_cases;                    /* 1 (default): each feasible wiring's four load cases; 0: none */
    const char *const *types;          /* the plan's type strings ("ABBA", four of A or B), ntypes of them;
                                          NULL / 0 (default): all. A canonical wiring's types are the smaller
                                          of its string's and its mirror's: give that one */
    int ntypes;
    int max_pipes;                     /* the plan's most pipes per wiring; -1 (default): any */
} ih_synth_def;
/* The defaults, size set. */
IH_API ih_synth_def ih_synth_default_def(void);
/* Make the synthesis of def into *out (release with ih_synth_free). IH_ERR_INPUT for a bad def (the
 * field named), IH_ERR_IO out of memory. */
IH_API ih_status ih_synth_create(const ih_synth_def *def, ih_synth **out);
/* Release (NULL is ignored). */
IH_API void ih_synth_free(ih_synth *y);
/* The number of wirings of the whole space (indices 0 .. size - 1). */
IH_API long ih_synth_space_size(const ih_synth *y);
/* 1 if wiring index is in the plan (its types, its pipes, canonical), else 0 (also out of range). */
IH_API int ih_synth_in_plan(const ih_synth *y, long index);
/* 1 if the indices [lo, hi) may hold a wiring of the plan's types (always with all types), else 0:
 * a range outside every type's indices has nothing to evaluate. */
IH_API int ih_synth_range_in_plan(const ih_synth *y, long lo, long hi);

/* One evaluated wiring (docs/SYNTHESIS.md, the columns of synth's catalogue). Properties that were
 * not reached (an infeasible wiring) are 0. */
typedef struct ih_synth_row {
    size_t size;                       /* sizeof(ih_synth_row), set by the library */
    long index;                        /* in the space, or -1 for a wiring given by its string */
    char wiring[IH_WIRING_LEN];        /* its string */
    int pipes, lines, dof, lesis_order;
    char esis[IH_WIRING_LEN];          /* the static groups with the types: the ESIS class key */
    int feasible;
    char reason[200];                  /* why not, or "" */
    /* at design height and at -0.04 / +0.04 m (index 0, 1, 2) */
    double k_bounce_front[3], k_bounce_rear[3], k_roll[3], k_pitch[3], k_warp[3], rsdr[3];
    double f_bounce_front_Hz, f_bounce_rear_Hz;
    double c_bounce_front, c_bounce_rear, c_roll_front, c_roll_rear; /* damping force (N) / moment (N m) at v_open */
    double vpi_scale[4], vpi;          /* bounce, roll, pitch, warp on the 1..5 scales; paper Eq. 1 */
    double p_load_min_Pa, p_load_max_Pa, level_deg_max; /* over the load cases */
} ih_synth_row;

/* Evaluate wiring index into *row (the caller's, row_size = sizeof *row: the macro passes it):
 * IH_OK with row filled, feasible or not; IH_ERR_INPUT for an index out of range; IH_ERR_SOLVER
 * for an internal error (row holds the classification). */
IH_API ih_status ih_synth_evaluate_sized(const ih_synth *y, long index, ih_synth_row *row, size_t row_size);
#define ih_synth_evaluate(y, index, row) ih_synth_evaluate_sized((y), (index), (row), sizeof *(row))
/* The same for a wiring given by its string (any well-formed one, canonical or not; row->index
 * -1); the sized suspension of a feasible wiring into *sized when not NULL (a block of its own:
 * release with ih_suspension_def_release; not written for an infeasible one). IH_ERR_INPUT for a
 * string that does not read (the message says why). */
IH_API ih_status ih_synth_evaluate_wiring_sized(const ih_synth *y, const char *wiring, ih_synth_row *row, size_t row_size,
                                                ih_suspension_def *sized);
#define ih_synth_evaluate_wiring(y, wiring, row, sized) ih_synth_evaluate_wiring_sized((y), (wiring), (row), sizeof *(row), (sized))
/* synth --evaluate's ranking: OUTDIR/evaluate/ranking.md and ranking.csv from the runs batch wrote
 * to OUTDIR/evaluate/SCENARIO/RUN/summary.json (scenarios[nscen], runs[nrun]: folder names, 1..63
 * bytes without '/'; at most IH_SYNTH_EVAL_MAX_SCENARIOS and IH_SYNTH_EVAL_MAX_RUNS), per scenario
 * the deciding value (ride: Wk RMS az; braking: stopping distance; handling: no rollover, a later
 * one, the lowest peak LTR) and its competition rank beyond the metric's noise floor, the mean rank,
 * and each run's static score and rank from OUTDIR/catalogue.csv (a run "topNN" found by the wiring
 * in OUTDIR/top/topNN.ini, another by its paper name); a missing or failed run is listed unranked.
 * Outputs through hooks (NULL: none). IH_OK, IH_ERR_INPUT (an argument, named), IH_ERR_IO. */
#define IH_SYNTH_EVAL_MAX_SCENARIOS 16
#define IH_SYNTH_EVAL_MAX_RUNS 1100
IH_API ih_status ih_synth_evaluate_rank(const char *outdir, const char *const *scenarios, int nscen, const char *const *runs, int nrun,
                                        const ih_io_hooks *hooks);

/* The canonical string of wiring's mirror pair into out (len bytes, at least IH_WIRING_LEN); *is_canonical
 * (may be NULL) 1 if wiring itself is it. IH_ERR_INPUT for a string that does not read. */
IH_API ih_status ih_wiring_canonical(const char *wiring, char *out, size_t len, int *is_canonical);
/* The canonical string of the wiring of a suspension or design definition (the paper's names of
 * the catalogue). IH_ERR_INPUT if a pipe joins what the space does not (two ports of one strut). */
IH_API ih_status ih_wiring_of_suspension(const ih_suspension_def *s, char *out, size_t len);

/* ---- Synthesis files: the chunks, shards and catalogue of `ihsim synth` over an ih_synth ----
 * The plan's indices are cut into chunks of IH_SYNTH_CHUNK; chunk k is evaluated into
 * OUTDIR/parts/PLAN/chunk_%06ld.csv (a temporary, then renamed), PLAN the plan id (16 hex digits
 * hashing ihsim's version, the plan's filters and the bytes of the design and vehicle files), so
 * an interrupted synthesis keeps every finished chunk and a rerun or another shard (every N-th
 * chunk from the K-th) does only what is missing. The catalogue step reads the chunks in index
 * order and writes OUTDIR/catalogue.csv, pareto.csv, summary.md and top/ with a MANIFEST: shards
 * merged give the bytes of one run. The library runs nothing in parallel: the caller gives each
 * chunk to a worker (the CLI's fork pool, Python's threads) and takes the folder's lock itself. */
#define IH_SYNTH_CHUNK 512 /* wiring indices per chunk file */

/* Fill with ih_synth_files_default_def(). */
typedef struct ih_synth_files_def {
    size_t size;                 /* sizeof(ih_synth_files_def), set by ih_synth_files_default_def(); checked */
    const char *outdir;          /* the synthesis' folder (default "out/synth"), at most PATH_MAX - 200 bytes */
    const char *design_path;     /* the design template's file (required): its bytes in the plan id; the paper's
                                    configurations are the [UC]N.ini designs of its folder */
    const char *vehicle_path;    /* the vehicle's file: its bytes in the plan id (NULL: none) */
    const ih_io_hooks *io;       /* every output's hooks (NULL: none); must outlive the object */
    double weight[4];            /* the score's weights on bounce, roll, pitch, warp (default the paper's
                                    0.3 0.5 0.1 0.1): finite, 0 .. 1e6, not all 0 */
    int top;                     /* sized suspension files top/topNN.ini of the best (0 .. 1000, default 10) */
} ih_synth_files_def;

/* A synthesis' folder (opaque; read only once made: many threads may write distinct chunks). */
typedef struct ih_synth_files ih_synth_files;

/* What the catalogue step wrote. */
typedef struct ih_synth_catalogue_info {
    size_t size;                 /* sizeof(ih_synth_catalogue_info), set by the library */
    long configurations, feasible, pareto, top; /* rows of catalogue.csv, feasible ones, on the front, top files */
} ih_synth_catalogue_info;

/* The defaults, size set. */
IH_API ih_synth_files_def ih_synth_files_default_def(void);
/* The folder of synthesis y (only read; it must outlive *out) by def into *out (release with
 * ih_synth_files_free): the plan id computed, nothing written. IH_ERR_INPUT for a bad def (the field
 * named) or a design file that does not load (its message), IH_ERR_IO out of memory. */
IH_API ih_status ih_synth_files_create(const ih_synth *y, const ih_synth_files_def *def, ih_synth_files **out);
/* Release (NULL is ignored). */
IH_API void ih_synth_files_free(ih_synth_files *f);
/* The plan id (16 hex digits) and the chunks' folder OUTDIR/parts/PLAN: the object's strings. */
IH_API const char *ih_synth_files_plan_id(const ih_synth_files *f);
IH_API const char *ih_synth_files_parts_dir(const ih_synth_files *f);
/* The chunks of the whole space (0 .. count - 1). */
IH_API long ih_synth_chunk_count(const ih_synth_files *f);
/* 1 if chunk k may hold a wiring of the plan (ih_synth_range_in_plan: a chunk outside every chosen
 * type's indices is neither written nor read back), else 0 (also out of range). */
IH_API int ih_synth_chunk_in_plan(const ih_synth_files *f, long k);
/* 1 if chunk k's file is on disk (a committed chunk of this plan), else 0. */
IH_API int ih_synth_chunk_done(const ih_synth_files *f, long k);
/* 1 if chunk k is shard shard_k's of shard_n (1 <= shard_k <= shard_n; both 0: every chunk), else 0. */
IH_API int ih_synth_chunk_in_shard(long k, int shard_k, int shard_n);
/* Evaluate the plan's wirings of chunk k into its file (parts folder created; an internal error of a
 * wiring is its row "internal error"): IH_OK, IH_ERR_INPUT for k out of range, IH_ERR_IO (the OS's
 * reason). Thread safe for distinct k (each worker its own chunk). */
IH_API ih_status ih_synth_chunk_write(const ih_synth_files *f, long k);
/* The catalogue step: every chunk of the plan read back in index order, the ESIS classes, the paper's
 * names, the Pareto front and the scores, then catalogue.csv, pareto.csv, summary.md and top/ written
 * as one set (MANIFEST last; top files of an earlier plan removed). IH_ERR_INPUT when a chunk is
 * missing (the message names it and the plan id) or damaged (not the rows ih_synth_chunk_write
 * commits: the message names it, to delete and compute again), IH_ERR_IO when a file cannot be written or out of
 * memory (the folder's previous set kept). *out (may be NULL; out_size = sizeof *out) says what was written. */
IH_API ih_status ih_synth_catalogue_sized(const ih_synth_files *f, ih_synth_catalogue_info *out, size_t out_size);
#define ih_synth_catalogue(f, out) ih_synth_catalogue_sized((f), (out), sizeof *(out))
/* The header line of the chunk files' columns (units in the names), without a line break. */
IH_API const char *ih_synth_row_columns(void);
/* One row as a CSV line of those columns (the chunk files' bytes, a line break after it) to out.
 * IH_ERR_INPUT for NULL arguments, IH_ERR_IO when the stream reports an error. */
IH_API ih_status ih_synth_row_write(FILE *out, const ih_synth_row *row);

/* ---- Sweep: the critical entrance speed search of `ihsim sweep`, driven by the caller ----
 * The search of ih_bracket over entrance speeds (km/h) of a handling scenario, in rounds: each round
 * gives the search's next point and, for several workers, the points it would ask for after each
 * outcome (run ahead); the caller runs each point (ih_sweep_run, in any worker) and reports it; the
 * round is then taken in the search's order. The first run finds the fishhook's amplitude (its SIS
 * pre-run) and every later run keeps it. Each run has its folder OUTDIR/vNNN.NN (enough decimals
 * that two speeds never share one); the folders run ahead that the search did not take are removed,
 * so any number of workers leaves the folders and sweep.csv of one; sweep.csv is committed with
 * OUTDIR/MANIFEST at the end. The object holds OUTDIR's lock from ih_sweep_create to ih_sweep_free. */
#define IH_SWEEP_MAX_JOBS 256    /* points of a round at most */
#define IH_SWEEP_MIN_KMH 1e-6    /* the finest step and resolution (km/h) */

/* Fill with ih_sweep_default_def(). */
typedef struct ih_sweep_def {
    size_t size;                 /* sizeof(ih_sweep_def), set by ih_sweep_default_def(); checked */
    const char *scenario;        /* a handling scenario's path (required) */
    const char *const *sets;     /* section.key=value overrides of every run, nsets of them (at most 64) */
    int nsets;
    const char *outdir;          /* default "out/sweep" */
    double lo_kmh, hi_kmh, step_kmh; /* the scan (default 30, 100, 5): 0 <= lo < hi <= 360, step > 0 */
    double resolution_kmh;       /* the bracket's width at the end (default 0.5); step and resolution at least
                                    IH_BRACKET_MIN_REL of hi - lo and IH_SWEEP_MIN_KMH, at most IH_BRACKET_MAX_GRID scan points */
    ih_criterion criterion;      /* IH_CRITERION_LIFT (default) or IH_CRITERION_LIFT_HEIGHT */
    int jobs;                    /* points of a round, 1 .. IH_SWEEP_MAX_JOBS (default 1) */
    const ih_io_hooks *io;       /* every output's hooks (NULL: none); must outlive the object */
} ih_sweep_def;

/* A sweep (opaque; one thread drives it; ih_sweep_run may be called from many at once). */
typedef struct ih_sweep ih_sweep;

/* One point's run, as ih_sweep_run gives it and ih_sweep_report takes it. */
typedef struct ih_sweep_point {
    size_t size;                 /* sizeof(ih_sweep_point), set by ih_sweep_run */
    double speed_kmh;
    ih_status status;            /* the run's: IH_OK, IH_ERR_SOLVER (the run up to the failure counts), others fail the sweep */
    ih_summary summary;
    char error[1024];            /* the run's message when status is not IH_OK */
} ih_sweep_point;

/* The search's state. */
typedef struct ih_sweep_result {
    size_t size;                 /* sizeof(ih_sweep_result), set by the library */
    ih_bracket_state state;      /* RUNNING until the search ends */
    double below_kmh, above_kmh; /* the highest speed without the criterion, the lowest with it (NAN: none) */
    int runs;                    /* points taken (the lines of sweep.csv) */
    int decimals;                /* the folder names' decimals (2 .. 8) */
} ih_sweep_result;

/* The defaults, size set. */
IH_API ih_sweep_def ih_sweep_default_def(void);
/* A sweep of def into *out (release with ih_sweep_free): the bounds checked, the scenario loaded
 * (IH_ERR_INPUT for a ride scenario, a bad def: the field and range named), OUTDIR locked and
 * sweep.csv opened (IH_ERR_IO: "OUTDIR: in use by another ihsim ..." or the OS's reason). */
IH_API ih_status ih_sweep_create(const ih_sweep_def *def, ih_sweep **out);
/* The next round's points (the search's next first; the first round one point, its amplitude
 * being every later run's): their count n (0: the search has ended); ih_sweep_speed gives point i. */
IH_API int ih_sweep_round(ih_sweep *s);
/* The speed (km/h) of the round's point i, NAN out of range. */
IH_API double ih_sweep_speed(const ih_sweep *s, int i);
/* The folder of the run at speed_kmh into out (len bytes): IH_ERR_INPUT when it does not fit. */
IH_API ih_status ih_sweep_point_dir(const ih_sweep *s, double speed_kmh, char *out, size_t len);
/* Run the round's point i into its folder (*out: the caller's, out_size = sizeof *out); only reads s,
 * so the round's points may run in many threads at once. IH_OK when the run was made (out->status
 * says how it ended), IH_ERR_INPUT for i out of range. */
IH_API ih_status ih_sweep_run_sized(const ih_sweep *s, int i, ih_sweep_point *out, size_t out_size);
#define ih_sweep_run(s, i, out) ih_sweep_run_sized((s), (i), (out), sizeof *(out))
/* Hand point i's run to the sweep (p NULL: its worker ended without one). IH_ERR_INPUT for i out of
 * range, a size or speed not the point's. */
IH_API ih_status ih_sweep_report(ih_sweep *s, int i, const ih_sweep_point *p);
/* Take the round's points in the search's order, each a line of sweep.csv and, when on_take is not
 * NULL, a call (its lift 1 or 0) before the next; IH_OK, or IH_ERR_INPUT for a point without a run
 * or whose run failed (the message: its speed, or the run's own). */
IH_API ih_status ih_sweep_take(ih_sweep *s, void (*on_take)(void *user, const ih_sweep_point *p, int lift), void *user);
/* The search's state into *out (out_size = sizeof *out). */
IH_API ih_status ih_sweep_result_sized(const ih_sweep *s, ih_sweep_result *out, size_t out_size);
#define ih_sweep_result_get(s, out) ih_sweep_result_sized((s), (out), sizeof *(out))
/* The sweep's end: the folders run ahead and not taken removed, then (the search ended) sweep.csv and
 * OUTDIR/MANIFEST committed. IH_ERR_INPUT for a search still running (nothing committed), IH_ERR_IO. */
IH_API ih_status ih_sweep_finish(ih_sweep *s);
/* Release: the folders run ahead and not taken removed, an uncommitted sweep.csv aborted, the lock
 * released (NULL is ignored). */
IH_API void ih_sweep_free(ih_sweep *s);

/* ---- Batch plans: scenarios x suspensions x varied values, as `ihsim batch` expands them ----
 * A plan names every run's folder, tags, --set list and inputs fingerprint (loading its model)
 * and says which folders already hold its result; it runs nothing (Batch execution, below, runs
 * and tabulates it: the CLI on its pool, Python's ihsim.batch on threads). Folders: OUTDIR/SCENARIO/SUSPENSION[__key=value
 * ...], SCENARIO and SUSPENSION the files' stems (a stable ~suffix where two collide); runs in the
 * order scenario, suspension, then each vary, the last fastest. */
#define IH_PLAN_MAX_RUNS 8192

typedef struct ih_plan_vary {
    size_t size;                     /* sizeof(ih_plan_vary), checked */
    const char *key;                 /* section.key */
    const char *const *values;       /* nvalues >= 1 values, as --set takes them */
    int nvalues;
} ih_plan_vary;

typedef struct ih_plan_def {
    size_t size;                     /* sizeof(ih_plan_def): ih_plan_default_def sets it */
    const char *outdir;              /* the folders' root (NULL: out/batch) */
    const char *const *scenarios;    /* scenario paths (no globs), nscenarios >= 1 */
    int nscenarios;
    const char *const *suspensions;  /* suspension paths; nsuspensions 0: each scenario's own ("default") */
    int nsuspensions;
    const char *const *sets;         /* section.key=value for every run */
    int nsets;
    const ih_plan_vary *vary;
    int nvary;
    int shard_k, shard_n;            /* every shard_n-th run from the shard_k-th (both 0: all) */
} ih_plan_def;

/* An opaque plan; its strings and models are its own (the def's may go after ih_plan_create). */
typedef struct ih_plan ih_plan;

/* One run of a plan, as ih_plan_get gives it: every pointer is the plan's, valid until ih_plan_free. */
typedef struct ih_plan_run {
    size_t size;                     /* sizeof(ih_plan_run), set by ih_plan_get */
    int scenario, suspension;        /* indices into the def's lists (suspension -1: the scenario's own) */
    const int *value;                /* per vary, the index of its value */
    const char *scenario_name;       /* the scenario's folder name */
    const char *suspension_name;     /* the suspension's ("default": the scenario's own) */
    const char *name;                /* the run's folder name under OUTDIR/SCENARIO */
    const char *dir;                 /* OUTDIR/SCENARIO/NAME */
    const char *tags;                /* scenario_file=...;suspension_file=...;key=value... (ih_run_options.tags) */
    const char *const *sets;         /* its --set list: the def's sets, scenario.suspension=ABSPATH, the varied values */
    int nsets;
    const char *fingerprint;         /* the loaded model's, 16 hex digits ("" when the inputs do not load) */
    const ih_model *model;           /* the loaded inputs (NULL when they do not load), to run without loading again */
} ih_plan_run;

/* A run of a base plan with more --sets and a name suffix (a critical-speed round's speed). */
typedef struct ih_plan_variant {
    size_t size;                     /* sizeof(ih_plan_variant), checked */
    int run;                         /* the base plan's run */
    const char *const *sets;         /* appended to its --set list ("" entries skipped) */
    int nsets;
    const char *suffix;              /* appended to its folder name (NULL: none) */
} ih_plan_variant;

/* The defaults: no lists, OUTDIR out/batch, size set. */
IH_API ih_plan_def ih_plan_default_def(void);
/* The number of runs of def before sharding (at least IH_PLAN_MAX_RUNS + 1 once past it, never
 * overflowing); -1 for a NULL def or a size mismatch. */
IH_API long ih_plan_size_sized(const ih_plan_def *def, size_t def_size);
#define ih_plan_size(def) ih_plan_size_sized((def), sizeof *(def))
/* The plan of def into *out (free with ih_plan_free). IH_ERR_INPUT (message in ih_last_error)
 * for bad lists, a plan over IH_PLAN_MAX_RUNS, a folder name past NAME_MAX or a folder past
 * PATH_MAX - 32, a ';' in a path or value (tags); IH_ERR_IO out of memory. Inputs that do not load
 * are no error: that run's fingerprint is "" (running it says why). */
IH_API ih_status ih_plan_create_sized(const ih_plan_def *def, size_t def_size, ih_plan **out);
#define ih_plan_create(def, out) ih_plan_create_sized((def), sizeof *(def), (out))
/* The plan of n variants of base's runs (n runs, in that order; base only read) into *out (free
 * with ih_plan_free); errors as ih_plan_create, and IH_ERR_INPUT for a run out of base's range. */
IH_API ih_status ih_plan_variants(const ih_plan *base, const ih_plan_variant *variants, int n, ih_plan **out);
/* The runs of a plan (0 for NULL). */
IH_API int ih_plan_count(const ih_plan *p);
/* Run i into *out (out_size = sizeof *out: the macro passes it); IH_ERR_INPUT for i out of range. */
IH_API ih_status ih_plan_get_sized(const ih_plan *p, int i, ih_plan_run *out, size_t out_size);
#define ih_plan_get(p, i, out) ih_plan_get_sized((p), (i), (out), sizeof *(out))
/* The folder names of the def's scenario i and suspension i (-1: "default"); the plan's strings, NULL out of range. */
IH_API const char *ih_plan_scenario_name(const ih_plan *p, int i);
IH_API const char *ih_plan_suspension_name(const ih_plan *p, int i);
/* 1 when run i's folder holds this plan's result (a committed summary.json with its fingerprint
 * beside a committed trace.csv: --resume reuses it), else 0; reads the folder, writes nothing. */
IH_API int ih_plan_run_done(const ih_plan *p, int i);
/* Release a plan and its models (NULL: nothing). */
IH_API void ih_plan_free(ih_plan *p);

/* ---- Batch execution: a plan's runs into their folders, its tables, its critical speeds ----
 * What `ihsim batch` does with a plan, as functions: the client executes (the CLI on its fork
 * pool, Python on threads), the library runs each run into its folder, reads the folders back and
 * writes OUTDIR's tables (the same bytes whoever ran the runs, in whatever order). The library
 * neither forks nor touches signals; its outputs go through the caller's ih_io_hooks (NULL: none). */

/* Run i of plan p into its folder (made if missing) with options (NULL: defaults; outdir, tags
 * the run's); one ending without a summary of its own gets a failure summary.json (status, message).
 * sis_deg: a shared SIS pre-run's angle for its model (deg; NAN: none). The run's status, its
 * message in ih_last_error. Thread-safe for distinct i of one plan. */
IH_API ih_status ih_batch_run(const ih_plan *p, int i, const ih_run_options *options, double sis_deg);
/* The SIS pre-runs (fishhook amplitudes) that two or more runs of p make with the same inputs
 * (ih_model_sis_key), to run once before them: group[i] (the caller's, one int per run) the pre-run
 * run i shares (0 .. *ngroups - 1), or -1 (it makes its own, needs none or, with resume, is reused);
 * lead[g] (NULL, or one int per run) the run whose model pre-run g is for. IH_ERR_INPUT for NULLs. */
IH_API ih_status ih_batch_sis_groups(const ih_plan *p, int resume, int *group, int *lead, int *ngroups);
/* Record in run i's folder that it produced no summary: summary.json with status (e.g. "crash")
 * and message, under the folder's lock (while another process holds it nothing is written: IH_ERR_IO). IH_OK,
 * IH_ERR_INPUT for bad arguments, IH_ERR_IO when it cannot be written. */
IH_API ih_status ih_batch_run_failed(const ih_plan *p, int i, const char *status, const char *message,
                                     const ih_io_hooks *hooks);

/* The table of a plan's folders (opaque): one row per run, read back from its summary.json. */
typedef struct ih_batch_table ih_batch_table;
/* Read every run folder of p into *out (free with ih_batch_table_free; p must outlive it): a row
 * takes a run's numbers only when its summary carries the run's fingerprint, else its status is
 * "missing", "stale" or (exit_status[i] == 3: it could not write its folder) "io_error".
 * exit_status: NULL or ih_plan_count(p) ints. IH_ERR_INPUT NULL arguments, IH_ERR_IO out of memory. */
IH_API ih_status ih_batch_table_read(const ih_plan *p, const int *exit_status, ih_batch_table **out);
/* The rows (the plan's runs), and row i's status ("ok", "solver_failure", "missing", ...) and
 * message ("" without): the table's strings, NULL out of range. */
IH_API int ih_batch_table_count(const ih_batch_table *t);
IH_API const char *ih_batch_table_status(const ih_batch_table *t, int i);
IH_API const char *ih_batch_table_message(const ih_batch_table *t, int i);
/* The runs whose status is not "ok" (-1 for NULL). */
IH_API int ih_batch_table_not_ok(const ih_batch_table *t);
/* OUTDIR/summary.csv, summary.md and timing.csv of the table, committed as one set (MANIFEST
 * last): the same bytes for the same folders. baseline: the suspension folder name ("C1",
 * "default") percentages refer to (NULL: each scenario's first run). IH_ERR_INPUT for a baseline
 * that names no run (the names listed), IH_ERR_IO when a file cannot be written. */
IH_API ih_status ih_batch_table_write(const ih_batch_table *t, const char *baseline, const ih_io_hooks *hooks);
/* summary.csv's text into *text (malloc'd: release with ih_free). IH_ERR_IO out of memory. */
IH_API ih_status ih_batch_table_csv(const ih_batch_table *t, char **text);
/* Release (NULL is ignored). */
IH_API void ih_batch_table_free(ih_batch_table *t);

/* A critical-speed study over a plan (`ihsim batch --critical-speed`): per run of the plan, a
 * bisection of scenario.speed_kmh (ih_bracket, step 0) for the lowest speed meeting criterion,
 * all bisections advancing together, one round of runs at a time. The client runs each round's
 * plan (ih_critical_study_next) by ih_batch_run, skipping what ih_plan_run_done says is there,
 * then hands the round back (ih_critical_study_take); the study reads the folders. Opaque; one
 * thread's at a time. */
typedef struct ih_critical_study ih_critical_study;
typedef struct ih_critical_study_def {
    size_t size;                 /* sizeof(ih_critical_study_def): ih_critical_study_default_def sets it */
    double lo_kmh, hi_kmh;       /* the speed range, km/h (0 <= lo < hi <= 360) */
    double resolution_kmh;       /* the bracket's end width, km/h (default 0.5; at least 1e-3 and 1e-9 of the range) */
    ih_criterion criterion;      /* default IH_CRITERION_LIFT */
    const char *baseline;        /* the run critical.md's differences refer to, by its name or (as ih_batch_table_write's) its
                                    suspension's folder name, the first such run (NULL or no match: each scenario's first) */
} ih_critical_study_def;
/* The defaults (no range), size set. */
IH_API ih_critical_study_def ih_critical_study_default_def(void);
/* The study of plan p (p must outlive it; the def's strings are copied) into *out (free with
 * ih_critical_study_free). IH_ERR_INPUT for a bad range or resolution, a ride scenario, more
 * than IH_PLAN_MAX_RUNS runs at most (message names the field and range); IH_ERR_IO out of memory. */
IH_API ih_status ih_critical_study_create(const ih_plan *p, const ih_critical_study_def *def, ih_critical_study **out);
/* The next round's runs into *round (the study's plan, valid until the next call on s; the
 * folders OUTDIR/SCENARIO/RUN__scenario.speed_kmh=V), or NULL once every bisection has ended.
 * IH_ERR_INPUT for NULL arguments, IH_ERR_IO out of memory. */
IH_API ih_status ih_critical_study_next(ih_critical_study *s, const ih_plan **round);
/* The round made (or only its folders read: --merge): each bisection advanced by its run's
 * folder. exit_status: NULL or one int per round run (3: it could not write its folder). */
IH_API ih_status ih_critical_study_take(ih_critical_study *s, const int *exit_status);
/* The bisections that ended without a critical speed (or have not ended), -1 for NULL. */
IH_API int ih_critical_study_not_found(const ih_critical_study *s);
/* OUTDIR/critical.csv and critical.md, committed as one set; IH_ERR_IO when they cannot be written. */
IH_API ih_status ih_critical_study_write(const ih_critical_study *s, const ih_io_hooks *hooks);
/* critical.csv's text (csv 1) or the console's aligned tables (0) into *text (ih_free). */
IH_API ih_status ih_critical_study_text(const ih_critical_study *s, int csv, char **text);
/* Release (NULL is ignored). */
IH_API void ih_critical_study_free(ih_critical_study *s);

/* ---------------------------------------------------------------- comparison tables
 * The comparison tables of batch's summary.md, --critical-speed's critical.md and console table,
 * synth --evaluate's ranking.md and ihsim report: one table of metrics with their unit, direction
 * and noise floor (the metric table's rows with a floor, ih_metric_info), and one writer. A
 * difference within a metric's floor is no difference: shown as "=", never bolded or ranked. Every
 * number has 4 significant digits, in one notation per column. Also the text cells every output
 * table uses: CSV cells guarded against formula injection, Markdown escaping, the natural order of
 * names. Thread safety: every function may be called from any thread (the metric table is built
 * once, under pthread_once); FILE * are the caller's. NULL arguments: ih_table_metric_find and
 * ih_table_critical_note give NULL, ih_natcmp orders NULL after every name, ih_csv_uncell gives "",
 * ih_table_header an empty text, ih_table_critical_columns 0; ih_table_write writes nothing for a
 * table it cannot read (no stream, negative sizes, a NULL array it needs); a baseline that is no row
 * (< 0 or >= nrows) is none. */

typedef struct ih_table_metric {
    const char *key;    /* summary.json's */
    const char *label;  /* the header, without the unit */
    const char *unit;   /* "-" for a ratio, "" for yes/no */
    int better;         /* +1 higher, -1 lower, 0 neither */
    double floor_abs;   /* differences up to this are noise (absolute, in the unit) */
} ih_table_metric;

/* The metrics that decide a ride (0) or handling (1) scenario, NULL-terminated: the columns of
 * batch's summary.md and of ihsim report's tables. */
IH_API const char *const *ih_table_deciding(int handling);
/* The compared metrics: the rows of the library's metric table with a noise floor (ih_metric_info),
 * ended by a NULL key (docs/TABLES.md lists them). */
IH_API const ih_table_metric *ih_table_metrics(void);
/* The metric's entry in the one table, or NULL. */
IH_API const ih_table_metric *ih_table_metric_find(const char *key);
/* The floor of a difference between a and b: the metric's absolute floor, at least 1e-9 |a|, |b|. */
IH_API double ih_table_floor(const ih_table_metric *m, double a, double b);
/* 1 if a and b differ by more than the metric's floor. */
IH_API int ih_table_differ(const ih_table_metric *m, double a, double b);

/* The notation of a column: 4 significant digits, fixed (decimals for the largest value) or, when
 * the largest |v| rounded to 4 digits is >= 1e5 or < 1e-3, scientific for every value (the decade
 * is the rounded value's: 9.99996 gives 2 decimals, "10.00"). */
typedef struct ih_table_fmt { int sci, decimals; } ih_table_fmt;
IH_API ih_table_fmt ih_table_column_format(const double *v, size_t n, size_t stride);
IH_API void ih_table_number(char *buf, size_t len, ih_table_fmt f, double v);
/* "label (unit)", or the label alone without a unit. */
IH_API void ih_table_header(char *buf, size_t len, const ih_table_metric *m);

typedef struct ih_table_spec {
    const ih_table_metric *cols;
    int ncols, nrows;
    const double *v;                  /* nrows x ncols, row-major; NAN: an empty cell */
    const char *const *labels;        /* nrows x nlabels text columns before the numbers */
    int nlabels;
    const char *const *label_heads;
    int md;                           /* 1: a markdown table, 0: aligned text for the console */
    int baseline;                     /* the row differences refer to (-1: none) */
    const int *rankable;              /* rows that may be bold (the ok runs; NULL: all) */
    const char *const *notes;         /* nrows x ncols: a text shown instead of the cell's number
                                         (e.g. "below LO"; NULL, or a NULL entry: the number) */
} ih_table_spec;

/* Best of a column: 1 for the rows within the floor of the best value among the rankable rows,
 * when some rankable row is farther than the floor from it (otherwise no row is best). */
IH_API int ih_table_is_best(const ih_table_spec *t, int r, int c);
/* The cell's text (value, and beside the baseline "(=)" or "(+x.x %)"), bold marks excluded. */
IH_API void ih_table_cell(const ih_table_spec *t, int r, int c, ih_table_fmt f, char *buf, size_t len);
IH_API void ih_table_write(FILE *f, const ih_table_spec *t);

/* The columns of critical.md (keys of critical.csv; ihsim report shows the same), the speeds'
 * noise floor the resolution; their number (at most max). */
IH_API int ih_table_critical_columns(ih_table_metric *out, int max, double res_kmh);
/* The critical speed's cell of a bisection that ended with status: "below LO" (met at LO), "above
 * HI" (not met up to HI), else NULL (the number, or "-" without one). */
IH_API const char *ih_table_critical_note(const char *status);

/* The reference of every metric of the library's table (Markdown, `ihsim keys`'s last section,
 * so docs/FILES.md): key, unit, meaning, which runs have it, how the comparison tables treat it. */
IH_API void ih_table_write_metric_reference(FILE *f);

/* ---- text cells and names of the CLI's tables */

/* One text cell of a CSV that ihsim writes (names, tags, messages: user text), into f: quoted per
 * RFC 4180 when it holds a comma, a quote or a line break, and neutralised against formula
 * injection (OWASP, CSV Injection): a cell starting with '=', '+', '-', '@', a tab or a carriage
 * return gets a leading single quote and is quoted, unless the whole cell is a number (-5, +1e3
 * stay numbers); a cell starting with a single quote gets one more, so ih_csv_uncell reverses
 * it exactly. */
IH_API void ih_csv_cell(FILE *f, const char *s);
/* The text ih_csv_cell wrote (after the RFC 4180 unquoting): its leading quote dropped. */
IH_API const char *ih_csv_uncell(const char *s);
/* A name in Markdown (a table cell or a line of summary.md, critical.md, ranking.md): a leading
 * '=', '+', '-' or '@' escaped with a backslash (a cell pasted into a spreadsheet stays text, as
 * ih_csv_cell does), every '|' written "\|" (it would split the table's cell) and line breaks
 * and tabs as spaces. ih_md_escape writes into out (truncated to len), ih_md_text to f. */
IH_API void ih_md_escape(char *out, size_t len, const char *s);
IH_API void ih_md_text(FILE *f, const char *s);

/* The one natural order of names (batch's files and tables, ihsim report, tools/plotstyle.py's
 * natural_key): by the name after the last '/', the unconnected U<digit>... first (U1..U4, as the
 * paper lists them), then the others, runs of digits compared as numbers (C1, C2, ..., C10, C18);
 * equal names by their full text. */
IH_API int ih_natcmp(const char *a, const char *b);

#endif
