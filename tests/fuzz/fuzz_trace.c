/*
** Fuzzing the trace reader (src/trace): the input is written to a file,
** which dt_trace_open checks (schema, PRAGMA quick_check) and then every
** reader walks: runs and their identity, hashes, snapshots (zstd frame,
** header, shape, contact records) restored into a world of the recorded
** scene, and the KPI series and finals; and dt_trace_verify over the same
** file.
**
** The world is built with one thread whatever the trace records, so that a
** mutated thread count cannot make the harness spawn thousands of threads.
** Its promise: a refusal names the trace file.
*/
#include "fuzz.h"

#include "demtrace/trace.h"
#include "demtrace/world.h"

#include <string.h>
#include <unistd.h>

static char trace_path[64];

/* One file per process, rewritten for every input. */
static const char *write_input(const uint8_t *data, size_t size)
{
    if (!trace_path[0]) {
        snprintf(trace_path, sizeof trace_path, "/tmp/dt-fuzz-trace-XXXXXX");
        int fd = mkstemp(trace_path);
        fuzz_require(fd >= 0, "cannot create %s", trace_path);
        close(fd);
    }
    FILE *f = fopen(trace_path, "wb");
    fuzz_require(f != NULL, "cannot write %s", trace_path);
    fuzz_require(fwrite(data, 1, size, f) == size, "cannot write %s", trace_path);
    fclose(f);
    return trace_path;
}

static void check_refusal(const dt_error *err)
{
    fuzz_require(strstr(err->message, trace_path) != NULL, "the message does not name the trace: %s",
                 err->message);
}

static void read_kpis(dt_trace *trace, int64_t run)
{
    char **names;
    int count;
    dt_error err = {0};
    if (dt_trace_kpi_names(trace, run, &names, &count, &err)) return check_refusal(&err);
    for (int k = 0; k < count; k++) {
        dt_kpi_sample *samples;
        size_t n;
        if (dt_trace_read_kpi_series(trace, run, names[k], &samples, &n, &err) == 0) free(samples);
        double value;
        char *details = NULL;
        if (dt_trace_read_kpi_final(trace, run, names[k], &value, &details, &err) > 0) free(details);
    }
    dt_trace_free_names(names, count);
}

static void restore_last_snapshot(dt_trace *trace, const dt_trace_run_info *info)
{
    dt_error err = {0};
    uint64_t step;
    if (dt_trace_find_snapshot(trace, info->id, UINT64_MAX, &step, &err) != 1) return;
    dt_scene scene;
    if (dt_trace_load_scene(trace, info, &scene, &err)) return check_refusal(&err);
    dt_run_options options = {.threads = 1, .nondeterministic = false};
    dt_world *world = dt_world_create(&scene, &options, &err);
    if (world) {
        if (dt_trace_restore(trace, info->id, step, world, &err)) check_refusal(&err);
        dt_world_destroy(world);
    }
    dt_scene_free(&scene);
}

/* verify reads every row and restores every snapshot of a file that
** dt_trace_open may refuse: it must refuse by name or give verdicts. */
static void verify(const char *path)
{
    dt_verify_report report;
    dt_error err = {0};
    dt_verify_options one_thread = {.threads = 1};
    if (dt_trace_verify(path, &one_thread, &report, &err)) return check_refusal(&err);
    for (int k = 0; k < report.run_count; k++)
        fuzz_require(report.runs[k].verdict[0] != '\0', "run %lld has no verdict", (long long)report.runs[k].id);
    dt_verify_report_free(&report);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dt_error err = {0};
    verify(write_input(data, size));
    dt_trace *trace = dt_trace_open(trace_path, &err);
    if (!trace) {
        check_refusal(&err);
        return 0;
    }
    int64_t *runs;
    int run_count;
    if (dt_trace_list_runs(trace, &runs, &run_count, &err) == 0) {
        for (int r = 0; r < run_count; r++) {
            dt_trace_run_info info;
            if (dt_trace_run_info_read(trace, runs[r], &info, &err)) {
                check_refusal(&err);
                continue;
            }
            dt_step_hash *hashes;
            size_t n;
            if (dt_trace_read_hashes(trace, info.id, 0, UINT64_MAX, &hashes, &n, &err) == 0) free(hashes);
            restore_last_snapshot(trace, &info);
            read_kpis(trace, info.id);
            dt_trace_run_info_free(&info);
        }
        free(runs);
    }
    dt_trace_close(trace);
    return 0;
}
