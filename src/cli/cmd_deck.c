/*
** demtrace deck: a scene (its case, its overrides) as a LIGGGHTS or LAMMPS
** input deck with the exact initial positions (include/demtrace/deck.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/deck.h"
#include "demtrace/scene.h"

#include <stdio.h>

const char dt_cmd_deck_usage[] =
    "usage: demtrace deck SCENE.json --code liggghts|lammps --output DIR [--case NAME] [--set PATH=VALUE]...\n"
    "\n"
    "Writes DIR/in.deck and DIR/data.txt (the scene's initial positions and\n"
    "velocities as exact doubles; for LIGGGHTS also one STL per rectangle wall):\n"
    "the same scene, from identical initial conditions, in the peer code. The\n"
    "deck dumps DIR/out.dump, which `demtrace import` reads. Hertz-Mindlin with\n"
    "rolling resistance only: EEPA has no counterpart in either code and is\n"
    "refused, as is anything else the peer cannot represent (docs/peers.md).\n"
    "Run the deck in DIR: `liggghts -in in.deck` or `lmp -in in.deck`.\n"
    "\n"
    "example:\n"
    "  demtrace deck scenes/A-normal-collision.json --case hertz-e0.1 --code liggghts --output a-liggghts\n";

int dt_cmd_deck(int argc, char **argv)
{
    const char *code_name = NULL, *output = NULL, *case_name = NULL;
    dt_arg_list sets = {.count = 0};
    const dt_arg table[] = {
        {"--code", DT_ARG_STRING, &code_name, 0},
        {"--output", DT_ARG_STRING, &output, 0},
        {"--case", DT_ARG_STRING, &case_name, 0},
        {"--set", DT_ARG_LIST, &sets, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("deck", dt_cmd_deck_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("deck", &err);
    if (positional_count != 1 || !code_name || !output)
        return dt_args_expected("deck", "a scene file, --code and --output DIR");
    int code = dt_peer_from_name(code_name);
    if (code < 0) {
        fprintf(stderr, "demtrace deck: --code: expected liggghts or lammps, got \"%s\"\n", code_name);
        return 2;
    }
    dt_override_set overrides;
    if (dt_parse_overrides(&sets, &overrides, &err)) return dt_cli_report("deck", &err);
    dt_scene scene;
    dt_scene_init(&scene);
    int rc = dt_scene_load(positional[0], overrides.items, overrides.count, case_name, &scene, &err);
    if (rc == 0) rc = dt_deck_write(&scene, (dt_peer_code)code, output, &err);
    if (rc == 0)
        printf("%s/in.deck: %s%s%s for %s, %d particles\n", output, scene.name, scene.case_name[0] ? ", case " : "",
               scene.case_name, dt_peer_name((dt_peer_code)code), scene.particle_count);
    dt_scene_free(&scene);
    return rc ? dt_cli_report("deck", &err) : 0;
}
