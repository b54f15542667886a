/*
** The CSV output: the KPI samples as "step,time,<names>" rows. Written
** through dt_out_file (a temporary renamed into place at the end), so an
** interrupted or failed run never leaves a half-written CSV where a good one
** was, nor the temporary.
*/
#include "demtrace/probes.h"
#include "demtrace/run.h"
#include "common/out_file.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

struct dt_csv_output {
    dt_out_file out;
    bool header_written;
};

dt_csv_output *dt_csv_output_open(const char *path, dt_error *err)
{
    dt_csv_output *csv = calloc(1, sizeof *csv);
    if (!csv) { dt_fail(err, DT_ERR_INTERNAL, "out of memory"); return NULL; }
    if (dt_out_file_open(&csv->out, path, "the CSV", err)) {
        free(csv);
        return NULL;
    }
    return csv;
}

static int csv_kpi(void *self, const dt_world *w, const char *const *names, const double *values, int count,
                   dt_error *err)
{
    dt_csv_output *csv = self;
    FILE *f = csv->out.f;
    if (!csv->header_written) {
        /* every column but the step index names its unit (docs/cli.md) */
        fputs("step,time [s]", f);
        for (int k = 0; k < count; k++) fprintf(f, ",%s [%s]", names[k], dt_kpi_unit(names[k]));
        fputc('\n', f);
        csv->header_written = true;
    }
    fprintf(f, "%llu,%.9g", (unsigned long long)dt_world_step_index(w), (double)dt_world_step_index(w) * dt_world_time_step(w));
    for (int k = 0; k < count; k++) fprintf(f, ",%.17g", values[k]);
    if (fputc('\n', f) == EOF) return dt_fail_file(err, csv->out.path, csv->out.doing, errno);
    return 0;
}

static int csv_end(void *self, const dt_world *w, const char *status, dt_error *err)
{
    (void)w;
    (void)status;
    dt_csv_output *csv = self;
    return dt_out_file_commit(&csv->out, err);
}

dt_output dt_csv_output_make(dt_csv_output *csv)
{
    return (dt_output){.self = csv, .kpi = csv_kpi, .end = csv_end};
}

void dt_csv_output_close(dt_csv_output *csv)
{
    if (!csv) return;
    dt_out_file_abandon(&csv->out);
    free(csv);
}
