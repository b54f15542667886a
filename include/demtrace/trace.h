/*
** demtrace traces: what a run did, step by step, in one SQLite database
** (docs/trace-schema.md).
**
** Writing: dt_trace_output_open() creates the database and
** dt_trace_output_make() turns it into a dt_output for the run loop, which
** records the run's identity, a state hash every hash_stride steps,
** zstd-compressed snapshots every snapshot_every steps (step 0 and the final
** step always), the KPI series and events. Writes are batched in
** transactions; a snapshot is committed when the step after it begins,
** with every row of its step and the steps before it, so a run killed at
** any moment leaves a valid database that can be resumed from its last
** snapshot.
**
** Reading: dt_trace_open() opens a trace read-only after checking that it is
** a demtrace trace of this schema version and intact (PRAGMA quick_check);
** every refusal is one line naming the file.
**
** Replay and resume re-create the world from the run's recorded scene
** (canonical text) and options, restore a snapshot and step forward.
*/
#ifndef DEMTRACE_TRACE_H
#define DEMTRACE_TRACE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/run.h"
#include "demtrace/scene.h"
#include "demtrace/world.h"

#define DT_TRACE_SCHEMA_VERSION 1
/* The parts of a build identity (the runs row's build_version, which
** carries the source revision, build_compiler, which carries the compiler
** and the architecture, build_type, build_flags, whose flags are
** floating-point or value-neutral, and cpu_model) in which two runs can
** differ. */
enum {
    DT_DIFFERS_SOURCE = 1u << 0,    /* version or source revision */
    DT_DIFFERS_COMPILER = 1u << 1,  /* build_compiler's compiler: "gcc 12.2.0" */
    DT_DIFFERS_BUILD_TYPE = 1u << 2,
    DT_DIFFERS_FLAGS = 1u << 3,     /* build_flags' value-neutral flags: -O, -march, -mavx2, -g, -W */
    DT_DIFFERS_CPU = 1u << 4,
    DT_DIFFERS_FP_FLAGS = 1u << 5,  /* build_flags' other flags: -ffp-contract, fast math, ... */
    DT_DIFFERS_ARCH = 1u << 6,      /* build_compiler's architecture: "for aarch64" (x86_64 before it was) */
};

/* The differences across which a state's bits are promised to hold
** (docs/determinism.md, "What the bits hold across"), each held by a test:
** the source revision (a commit that moves the bits re-records the golden
** traces in the same commit), the compiler, the architecture, the build
** type, the value-neutral flags and the CPU. Not the floating-point flags:
** a build with -ffp-contract=fast or -ffast-math computes other values,
** and a golden judges it by its tolerances. */
#define DT_BITS_HOLD_ACROSS                                                                           \
    (DT_DIFFERS_SOURCE | DT_DIFFERS_COMPILER | DT_DIFFERS_ARCH | DT_DIFFERS_BUILD_TYPE | DT_DIFFERS_FLAGS | \
     DT_DIFFERS_CPU)

/* The field groups of a step's state hash, in the order of the steps
** table's columns (docs/trace-schema.md, "steps"). */
typedef enum dt_hash_group {
    DT_HASH_POSITIONS = 0,
    DT_HASH_VELOCITIES,
    DT_HASH_ROTATIONS,
    DT_HASH_WALLS,
    DT_HASH_CONTACTS,
    DT_HASH_GROUPS
} dt_hash_group;

/* ---- writing ------------------------------------------------------------ */

typedef struct dt_trace_options {
    bool hashes;                /* record state hashes (default true) */
    uint32_t hash_stride;       /* every N steps, >= 1 (default 1); the final step always */
    bool snapshots;             /* record snapshots (default true) */
    uint64_t snapshot_every;    /* steps between snapshots, >= 1 (default 1000) ... */
    double snapshot_every_time; /* ... or, when > 0, simulated seconds (rounded to steps) */
    int zstd_level;             /* default 3 */
    uint32_t commit_every;      /* steps per transaction at most (default 1000) ... */
    double commit_seconds;      /* ... or wall-clock seconds at most (default 0.5) */
} dt_trace_options;

dt_trace_options dt_default_trace_options(void);

typedef struct dt_trace_output dt_trace_output;

/* Create a trace at `path`. An existing file is refused unless `overwrite`
** (the command line's --force), which replaces it. */
dt_trace_output *dt_trace_output_open(const char *path, const dt_trace_options *options,
                                      bool overwrite, dt_error *err);
/* Open an existing trace (a study) to add one more run to it. */
dt_trace_output *dt_trace_output_open_study(const char *path, const dt_trace_options *options,
                                            dt_error *err);
dt_output dt_trace_output_make(dt_trace_output *trace);
/* The run's id once begin has run (0 before). */
int64_t dt_trace_output_run(const dt_trace_output *trace);
/* A final KPI of the run; details is JSON text or NULL. Committed with
** the transaction it joins (by the next step, the run's end or close). */
int dt_trace_output_kpi_final(dt_trace_output *trace, const char *name, double value,
                              const char *details, dt_error *err);
/* Commit what is pending and close; a run that never reached end keeps
** status "running" (a reader sees it as interrupted). */
void dt_trace_output_close(dt_trace_output *trace);

/* ---- reading ------------------------------------------------------------ */

typedef struct dt_trace dt_trace;

dt_trace *dt_trace_open(const char *path, dt_error *err);
void dt_trace_close(dt_trace *trace);
const char *dt_trace_path(const dt_trace *trace);

/* Run ids in increasing order into *ids (malloc'd, caller frees). */
int dt_trace_list_runs(dt_trace *trace, int64_t **ids, int *count, dt_error *err);
/* The last run recorded with this command line (a study's label): 1 with
** *run set, 0 when there is none, -1 on a read error. */
int dt_trace_find_run_by_command(dt_trace *trace, const char *command_line, int64_t *run, dt_error *err);

typedef struct dt_trace_run_info {
    int64_t id;
    char scene_name[DT_NAME_MAX];
    char case_name[DT_NAME_MAX];
    char *scene_source;         /* the scene file's path as given */
    char *scene_text;           /* canonical text; NULL when the scene was built in code */
    uint64_t seed;
    dt_integrator_kind integrator;
    dt_convention convention;
    dt_run_options options;     /* threads, deterministic or not */
    double time_step, duration; /* s */
    int particle_count, wall_count;
    uint32_t hash_stride;
    uint64_t snapshot_every;    /* steps; 0 when snapshots were off */
    char *build_version, *build_compiler, *build_type, *build_flags, *cpu_model;
    char *command_line;
    char *started_utc, *ended_utc;  /* ISO 8601; ended NULL while running */
    char *status;               /* "running", "completed", "failed: ...", "interrupted" */
    int resumed;                /* times the run was resumed */
    int64_t wall_milliseconds;  /* the wall time its processes computed it for, summed up to
                                   the last commit of each; -1 in a trace from before it was
                                   recorded */
    /* what the trace holds for it */
    int64_t hash_rows, snapshot_rows;
    uint64_t last_hash_step, last_snapshot_step;  /* valid when the rows exist */
} dt_trace_run_info;

int dt_trace_run_info_read(dt_trace *trace, int64_t run, dt_trace_run_info *out, dt_error *err);
void dt_trace_run_info_free(dt_trace_run_info *info);
/* The last step the trace recorded of the run (a hash or a snapshot; 0 when
** neither): the run never computed the steps after it. */
uint64_t dt_trace_run_last_step(const dt_trace_run_info *info);

/* Where two runs' builds differ (DT_DIFFERS_* bits; 0: the same build), and a
** run's build from this binary on this machine. */
unsigned dt_build_differences(const dt_trace_run_info *a, const dt_trace_run_info *b);
unsigned dt_build_differences_from_this(const dt_trace_run_info *info);
/* True when the differences are all within DT_BITS_HOLD_ACROSS: the two
** builds must give the same bits. */
bool dt_bits_promised(unsigned differences);
/* "source revision, CPU"; "nothing" for 0. */
void dt_build_differences_list(unsigned differences, char *out, size_t size);

typedef struct dt_step_hash {
    uint64_t step;
    double time;                     /* s */
    uint64_t state;                  /* the step's hash */
    uint64_t group[DT_HASH_GROUPS];  /* per field group */
} dt_step_hash;

const char *dt_hash_group_name(int group);
/* The groups set in the bit mask as "velocities, contacts" (or "only the
** step header (counts)" when none is). */
void dt_hash_group_list(unsigned groups, char *out, size_t size);

/* The row of `step` among `count` rows in increasing step order, or NULL. */
const dt_step_hash *dt_step_hash_find(const dt_step_hash *rows, size_t count, uint64_t step);

/* Recorded hashes with first <= step <= last, by step (malloc'd). */
int dt_trace_read_hashes(dt_trace *trace, int64_t run, uint64_t first, uint64_t last,
                         dt_step_hash **out, size_t *count, dt_error *err);

/* The step of the last snapshot at or before `step`: 1 found, 0 none, -1 error. */
int dt_trace_find_snapshot(dt_trace *trace, int64_t run, uint64_t step, uint64_t *found,
                           dt_error *err);
/* The zstd blob of the snapshot at `step` (malloc'd) and its uncompressed size. */
int dt_trace_read_snapshot(dt_trace *trace, int64_t run, uint64_t step, void **blob,
                           size_t *size, uint64_t *raw_size, dt_error *err);
/* Restore the world (built from the run's scene) to the snapshot at `step`. */
int dt_trace_restore(dt_trace *trace, int64_t run, uint64_t step, dt_world *world,
                     dt_error *err);

typedef struct dt_kpi_sample {
    uint64_t step;
    double time, value;              /* NaN when the KPI was not finite */
} dt_kpi_sample;

/* Names of the run's KPI series (malloc'd array of malloc'd strings; free with
** dt_trace_free_names). */
int dt_trace_kpi_names(dt_trace *trace, int64_t run, char ***names, int *count, dt_error *err);
void dt_trace_free_names(char **names, int count);
int dt_trace_read_kpi_series(dt_trace *trace, int64_t run, const char *name,
                             dt_kpi_sample **out, size_t *count, dt_error *err);
/* A final KPI: 1 found (details malloc'd or NULL), 0 absent, -1 error. */
int dt_trace_read_kpi_final(dt_trace *trace, int64_t run, const char *name, double *value,
                            char **details, dt_error *err);

/* The message of the run's first event of `kind` (events.kind, e.g.
** "parallel"), malloc'd: 1 found, 0 none (*message NULL), -1 error. */
int dt_trace_read_event(dt_trace *trace, int64_t run, const char *kind, char **message, dt_error *err);

/* The rank count of a run made under mpirun, from its event "parallel"
** ("R MPI ranks x T threads, ...", src/parallel/session.c): 1 found (into
** *ranks), 0 none (a run in one process, or an event of another form),
** -1 error. */
int dt_trace_read_ranks(dt_trace *trace, int64_t run, int *ranks, dt_error *err);

/* Load the run's scene from its canonical text (dt_scene_free it). */
int dt_trace_load_scene(dt_trace *trace, const dt_trace_run_info *info, dt_scene *scene,
                        dt_error *err);

/* The world of a run at exactly `step`: its snapshot at or before `step`
** restored, then stepped forward. A step after the run's last recorded one
** is refused (DT_ERR_INPUT): it would be a state the run never had. The
** scene is `scene`, or (NULL) loaded
** from the trace into *loaded, which the world points at: destroy the world,
** then dt_scene_free(loaded). */
dt_world *dt_trace_world_at(dt_trace *trace, int64_t run, uint64_t step, const dt_scene *scene,
                            dt_scene *loaded, dt_error *err);

/* The same world, and into *contacts the contacts of the force evaluation
** that made its state (dt_world_step_with_contacts): the run's state at
** step - 1 is rebuilt and stepped once, so a snapshot at `step` itself is
** not restored but reached by stepping from the one before it (up to a
** snapshot interval of steps more; the same bits). At step 0, the initial
** evaluation's (dt_world_initial_contacts). */
dt_world *dt_trace_world_with_contacts(dt_trace *trace, int64_t run, uint64_t step, const dt_scene *scene,
                                       dt_scene *loaded, dt_contact_forces *contacts, dt_error *err);

/* The world's state as CSV: "id,x,y,z,vx,vy,vz,wx,wy,wz,radius", one row
** per particle, SI units, 17 significant digits (exact doubles). */
int dt_trace_export_csv(const dt_world *world, const char *csv_path, dt_error *err);

/* ---- replay and resume -------------------------------------------------- */

typedef struct dt_replay_options {
    uint64_t from_step;        /* start at the snapshot at or before this step */
    uint64_t to_step;          /* stop after this step; 0: the last recorded hash */
    int threads;               /* 0: as recorded */
    const dt_scene *scene;     /* NULL: the run's recorded scene text */
} dt_replay_options;

typedef struct dt_replay_report {
    int64_t run;
    uint64_t snapshot_step;    /* where the replay started */
    uint64_t last_step;        /* the last step executed */
    uint64_t hashes_checked;
    bool mismatch;             /* a step disagrees with the record, or has no row */
    uint64_t mismatch_step;
    unsigned groups_differ;    /* bit g: group g differs (dt_hash_group_name) */
    bool record_damaged;       /* the row disagrees with itself, or is missing */
    bool missing_row;          /* mismatch_step is on the hash stride and has no row */
    uint64_t expected, actual; /* the step hashes at mismatch_step */
    unsigned build_differences; /* DT_DIFFERS_* bits between the trace's build and this one */
    double seconds;            /* wall-clock */
} dt_replay_report;

/* Re-execute run `run` (0: the trace's only or last run) from its snapshot
** at or before from_step and verify every recorded hash: the step hash and
** each group hash, and that every step on the hash stride has its row.
** Returns 0 when all agree; -1 with DT_ERR_MISMATCH (and the report filled)
** at the first step that differs or has no row; -1 with another code when
** the replay could not run. */
int dt_trace_replay(const char *path, int64_t run, uint64_t from_step, dt_replay_report *out,
                    dt_error *err);
int dt_trace_replay_ex(const char *path, int64_t run, const dt_replay_options *options,
                       dt_replay_report *out, dt_error *err);


/* ---- verify ------------------------------------------------------------- */

typedef struct dt_verify_options {
    int64_t run;               /* 0: every run of the trace */
    bool replay;               /* re-execute every snapshot interval against the record */
    int threads;               /* worker threads of the worlds built (restores, replay); 0: as recorded */
    const dt_scene *scene;     /* NULL: each run's recorded scene text */
} dt_verify_options;

typedef enum dt_verify_outcome {
    DT_VERIFY_OK,              /* every check passed */
    DT_VERIFY_FAIL,            /* the first damage found is in `verdict` */
    DT_VERIFY_UNCHECKED        /* the checks cannot run (a scene built in code) */
} dt_verify_outcome;

typedef struct dt_verify_run {
    int64_t id;
    dt_verify_outcome outcome;
    char verdict[1200];        /* "verified: ...", "FAIL: ...", "NOT VERIFIED: ..." */
} dt_verify_run;

typedef struct dt_verify_report {
    bool integrity_ok;         /* PRAGMA integrity_check said "ok" */
    char integrity[600];       /* its verdict line (without the file name) */
    dt_verify_run *runs;       /* malloc'd; none when the integrity check failed */
    int run_count;
} dt_verify_report;

/* Check a trace without changing it: SQLite's integrity check, each run's
** row, its steps rows (types, times, every hash_stride-th step from 0 to
** the last step, nothing off the stride), its snapshots (every
** snapshot_every-th step and the final one, each decoded and checked as a
** restore checks it, holding its row's step and hashing to the step's
** recorded hash) and, with `replay`, every snapshot interval re-executed
** against the recorded hashes (one after the other). Returns 0 with the
** report filled (the verdicts say pass or fail), or -1 when the file cannot
** be read as a trace or the run does not exist. */
int dt_trace_verify(const char *path, const dt_verify_options *options, dt_verify_report *out,
                    dt_error *err);
void dt_verify_report_free(dt_verify_report *report);

/* ---- reports ------------------------------------------------------------ */

/* Store a study's report (kind: "audit", ...) in the trace's reports table,
** created when the first report is stored. */
int dt_trace_store_report(const char *path, const char *kind, const char *text, dt_error *err);

#endif
