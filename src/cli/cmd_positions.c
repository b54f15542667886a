/*
** demtrace positions: write a scene's initial positions (after its
** generator ran) as a positions file, so that another code, or another run
** ("particles": {"file": ...}), starts from exactly the same packing.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/positions.h"
#include "demtrace/scene.h"

#include <stdio.h>

const char dt_cmd_positions_usage[] =
    "usage: demtrace positions SCENE.json --output FILE [--set PATH=VALUE]...\n"
    "\n"
    "Writes the scene's initial particle positions and radii (its generator's\n"
    "packing, seeded) as a positions file: '# demtrace positions v1', then\n"
    "x,y,z,radius per line, exact doubles. A scene reads it back with\n"
    "\"particles\": {\"file\": FILE, \"material\": NAME}, and `demtrace kpi\n"
    "--positions` measures such a file.\n"
    "\n"
    "example:\n"
    "  demtrace positions scenes/D-drawdown-pellets.json --output pellets-start.csv\n";

int dt_cmd_positions(int argc, char **argv)
{
    const char *output = NULL;
    dt_arg_list sets = {.count = 0};
    const dt_arg table[] = {
        {"--output", DT_ARG_STRING, &output, 0},
        {"--set", DT_ARG_LIST, &sets, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("positions", dt_cmd_positions_usage, argc, argv, table, 2, positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("positions", &err);
    if (positional_count != 1 || !output)
        return dt_args_expected("positions", "a scene file and --output FILE");
    dt_override_set overrides;
    if (dt_parse_overrides(&sets, &overrides, &err)) return dt_cli_report("positions", &err);
    dt_scene scene;
    dt_scene_init(&scene);
    int rc = dt_scene_load(positional[0], overrides.items, overrides.count, NULL, &scene, &err);
    if (rc == 0) rc = dt_positions_write(output, &scene, &err);
    if (rc == 0) printf("%s: %d particles of %s\n", output, scene.particle_count, scene.name);
    dt_scene_free(&scene);
    return rc ? dt_cli_report("positions", &err) : 0;
}
