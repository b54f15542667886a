/*
** The CSV output: the KPI samples as "step,time,<names>" rows. Written to a
** temporary file renamed into place at the end, so an interrupted run never
** leaves a half-written CSV where a good one was.
*/
#include "demtrace/run.h"
#include "engine/world_impl.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct dt_csv_output {
    char path[1024];
    char temporary[1040];
    FILE *file;
    bool header_written;
};

dt_csv_output *dt_csv_output_open(const char *path, dt_error *err)
{
    dt_csv_output *csv = calloc(1, sizeof *csv);
    if (!csv) { dt_fail(err, DT_ERR_INTERNAL, "out of memory"); return NULL; }
    snprintf(csv->path, sizeof csv->path, "%s", path);
    snprintf(csv->temporary, sizeof csv->temporary, "%s.partial", path);
    csv->file = fopen(csv->temporary, "w");
    if (!csv->file) {
        dt_fail(err, DT_ERR_IO, "%s: cannot write: %s", csv->temporary, strerror(errno));
        free(csv);
        return NULL;
    }
    return csv;
}

static int csv_kpi(void *self, const dt_world *w, const char *const *names, const double *values, int count,
                   dt_error *err)
{
    dt_csv_output *csv = self;
    if (!csv->header_written) {
        fputs("step,time", csv->file);
        for (int k = 0; k < count; k++) fprintf(csv->file, ",%s", names[k]);
        fputc('\n', csv->file);
        csv->header_written = true;
    }
    fprintf(csv->file, "%llu,%.9g", (unsigned long long)w->step, (double)w->step * w->dt);
    for (int k = 0; k < count; k++) fprintf(csv->file, ",%.17g", values[k]);
    if (fputc('\n', csv->file) == EOF) return dt_fail(err, DT_ERR_IO, "%s: write failed: %s", csv->temporary, strerror(errno));
    return 0;
}

static int csv_end(void *self, const dt_world *w, const char *status, dt_error *err)
{
    (void)w;
    (void)status;
    dt_csv_output *csv = self;
    int rc = fclose(csv->file);
    csv->file = NULL;
    if (rc != 0) return dt_fail(err, DT_ERR_IO, "%s: write failed: %s", csv->temporary, strerror(errno));
    if (rename(csv->temporary, csv->path) != 0)
        return dt_fail(err, DT_ERR_IO, "%s: cannot rename into place: %s", csv->path, strerror(errno));
    return 0;
}

dt_output dt_csv_output_make(dt_csv_output *csv)
{
    return (dt_output){.self = csv, .kpi = csv_kpi, .end = csv_end};
}

void dt_csv_output_close(dt_csv_output *csv)
{
    if (!csv) return;
    if (csv->file) {
        fclose(csv->file);
        remove(csv->temporary);
    }
    free(csv);
}
