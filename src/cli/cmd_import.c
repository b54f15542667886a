/*
** demtrace import: a LIGGGHTS or LAMMPS text dump (include/demtrace/dump.h)
** as a demtrace positions file, which `demtrace kpi --positions` measures
** exactly as it measures demtrace's own states, or, for the few-particle
** scenes A, B and C, as a CSV time series of every dumped column.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/dump.h"
#include "demtrace/positions.h"
#include "demtrace/scene.h"
#include "common/out_file.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_import_usage[] =
    "usage: demtrace import DUMP --code liggghts|lammps (--output POSITIONS | --csv SERIES) [--step N]\n"
    "\n"
    "Reads a text dump (\"dump ... custom ... id type radius x y z ...\"; both codes\n"
    "write the same format). --output writes the positions and radii of one\n"
    "snapshot (the last, or step N) as a demtrace positions file, the input of\n"
    "`demtrace kpi --positions`. --csv writes every snapshot as one row: step,\n"
    "then particle[K].COLUMN for each atom K (in id order, from 0) and each\n"
    "column but id and type; at most 16 atoms.\n"
    "\n"
    "examples:\n"
    "  demtrace import final.dump --code liggghts --output liggghts-final.csv\n"
    "  demtrace import a.dump --code lammps --csv a-lammps.csv\n";

#define SERIES_MAX_ATOMS 16

static int frame_of(const dt_dump *d, const char *path, int step, dt_error *err)
{
    if (step < 0) return d->frame_count - 1;
    for (int k = 0; k < d->frame_count; k++)
        if (d->frames[k].step == step) return k;
    return dt_fail(err, DT_ERR_INPUT, "%s: no snapshot of step %d; expected a step the dump holds (%d snapshots, steps %lld to %lld)",
                   path, step, d->frame_count, d->frames[0].step, d->frames[d->frame_count - 1].step);
}

static int write_positions(const dt_dump *d, const char *path, int frame, const char *output, dt_error *err)
{
    const char *need[] = {"x", "y", "z", "radius"};
    int col[4];
    for (int k = 0; k < 4; k++)
        if ((col[k] = dt_dump_column(d, need[k])) < 0)
            return dt_fail(err, DT_ERR_INPUT, "%s: the dump has no column \"%s\"; expected id, x, y, z and radius "
                           "(dump custom ... id type radius x y z)", path, need[k]);
    dt_scene scene;
    dt_scene_init(&scene);
    const dt_dump_frame *f = &d->frames[frame];
    int rc = 0;
    for (int a = 0; a < f->atom_count && rc == 0; a++) {
        const double *row = f->values + (size_t)a * (size_t)d->column_count;
        dt_particle_def p = {.position = {row[col[0]], row[col[1]], row[col[2]]}, .radius = row[col[3]]};
        if (!(p.radius > 0))
            rc = dt_fail(err, DT_ERR_INPUT, "%s: step %lld, atom id %.0f: expected a radius > 0, got %.17g", path,
                         f->step, row[0], p.radius);
        else if (dt_scene_add_particle(&scene, &p) < 0)
            rc = dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    if (rc == 0) rc = dt_positions_write(output, &scene, err);
    if (rc == 0) printf("%s: %d particles of step %lld\n", output, scene.particle_count, f->step);
    dt_scene_free(&scene);
    return rc;
}

static int write_series(const dt_dump *d, const char *path, const char *output, dt_error *err)
{
    int atoms = d->frames[0].atom_count;
    for (int k = 0; k < d->frame_count; k++)
        if (d->frames[k].atom_count != atoms)
            return dt_fail(err, DT_ERR_INPUT, "%s: step %lld has %d atoms, step %lld has %d; expected the same atoms "
                           "in every snapshot", path, d->frames[0].step, atoms, d->frames[k].step,
                           d->frames[k].atom_count);
    if (atoms > SERIES_MAX_ATOMS)
        return dt_fail(err, DT_ERR_INPUT, "%s: %d atoms; --csv takes at most %d (use --output for a bulk state)",
                       path, atoms, SERIES_MAX_ATOMS);
    dt_out_file out;
    if (dt_out_file_open(&out, output, "the series", err)) return -1;
    FILE *f = out.f;
    int type = dt_dump_column(d, "type");
    fputs("step", f);
    for (int a = 0; a < atoms; a++)
        for (int k = 1; k < d->column_count; k++)
            if (k != type) fprintf(f, ",particle[%d].%s", a, d->columns[k]);
    fputc('\n', f);
    for (int s = 0; s < d->frame_count; s++) {
        fprintf(f, "%lld", d->frames[s].step);
        for (int a = 0; a < atoms; a++)
            for (int k = 1; k < d->column_count; k++)
                if (k != type) fprintf(f, ",%.17g", d->frames[s].values[(size_t)a * (size_t)d->column_count + (size_t)k]);
        fputc('\n', f);
    }
    if (dt_out_file_commit(&out, err)) return -1;
    /* on standard output the series stands alone */
    if (strcmp(output, "-") != 0) printf("%s: %d snapshots of %d atoms\n", output, d->frame_count, atoms);
    return 0;
}

int dt_cmd_import(int argc, char **argv)
{
    const char *code = NULL, *output = NULL, *csv = NULL;
    int step = -1;
    const dt_arg table[] = {
        {"--code", DT_ARG_STRING, &code, 0},
        {"--output", DT_ARG_STRING, &output, 0},
        {"--csv", DT_ARG_STRING, &csv, 0},
        {"--step", DT_ARG_COUNT, &step, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("import", dt_cmd_import_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("import", &err);
    if (positional_count != 1 || !code || (!output) == (!csv))
        return dt_args_expected("import", "a dump file, --code and one of --output or --csv");
    if (strcmp(code, "liggghts") != 0 && strcmp(code, "lammps") != 0) {
        fprintf(stderr, "demtrace import: --code: expected liggghts or lammps, got \"%s\"\n", code);
        return 2;
    }
    dt_dump dump;
    int rc = dt_dump_read(positional[0], &dump, &err);
    if (rc == 0 && output) {
        int frame = frame_of(&dump, positional[0], step, &err);
        rc = frame < 0 ? -1 : write_positions(&dump, positional[0], frame, output, &err);
    } else if (rc == 0) {
        rc = write_series(&dump, positional[0], csv, &err);
    }
    dt_dump_free(&dump);
    return rc ? dt_cli_report("import", &err) : 0;
}
