/*
** demtrace convert: a material/interaction card from one convention to
** another, with the explanation of each change on stderr and the card on
** stdout or in a file (include/demtrace/convert.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/convert.h"
#include "demtrace/scene.h"
#include "common/out_file.h"
#include "scene/text.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_convert_usage[] =
    "usage: demtrace convert CARD.json --from CONVENTION --to CONVENTION [--output FILE]\n"
    "\n"
    "Converts a card of materials and interactions (the scene format's \"materials\"\n"
    "and \"interactions\", optionally \"convention\") from one convention (edem, pfc,\n"
    "liggghts) to another so that the forces agree: the damping ratios are scaled\n"
    "by c_from / c_to and written explicitly. Prints what changed and why, and\n"
    "what no parameter can carry across (the Coulomb and rolling limits) on\n"
    "stderr; an interaction's clamp_normal_force is kept as it is. Writes the\n"
    "card to FILE, or alone to stdout. CARD.json may be - for standard input.\n"
    "\n"
    "example:\n"
    "  demtrace convert card.json --from edem --to pfc --output card-pfc.json\n"
    "  demtrace convert card.json --from edem --to pfc > card-pfc.json\n";

static int convention_arg(const char *option, const char *value, dt_convention *out)
{
    int k = value ? dt_convention_from_name(value) : -1;
    if (k < 0) {
        fprintf(stderr, "demtrace convert: %s: expected one of edem, pfc, liggghts, got \"%s\"\n", option,
                value ? value : "");
        return -1;
    }
    *out = (dt_convention)k;
    return 0;
}

int dt_cmd_convert(int argc, char **argv)
{
    const char *from_name = NULL, *to_name = NULL, *output = NULL;
    const dt_arg table[] = {
        {"--from", DT_ARG_STRING, &from_name, 0},
        {"--to", DT_ARG_STRING, &to_name, 0},
        {"--output", DT_ARG_STRING, &output, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("convert", dt_cmd_convert_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("convert", &err);
    if (positional_count != 1 || !from_name || !to_name)
        return dt_args_expected("convert", "a card file, --from and --to");
    dt_convention from, to;
    if (convention_arg("--from", from_name, &from) < 0 || convention_arg("--to", to_name, &to) < 0) return 2;
    char *text = NULL, *card = NULL, *why = NULL;
    size_t length = 0;
    int rc = dt_read_file(positional[0], &text, &length, &err);
    if (rc == 0) {
        char *terminated = realloc(text, length + 1);
        if (!terminated) {
            rc = dt_fail(&err, DT_ERR_INTERNAL, "out of memory");
        } else {
            text = terminated;
            text[length] = '\0';
            rc = dt_convert_card(text, positional[0], from, to, &card, &why, &err);
        }
    }
    if (rc == 0) {
        /* stdout is the card alone, so that `> card.json` is JSON */
        fputs(why, stderr);
        if (!output) {
            fputs(card, stdout);
        } else {
            dt_out_file out;
            rc = dt_out_file_open(&out, output, "the card", &err);
            if (rc == 0) {
                fputs(card, out.f);
                rc = dt_out_file_commit(&out, &err);
            }
            if (rc == 0 && strcmp(output, "-") != 0) printf("wrote %s\n", output);
        }
    }
    free(text);
    free(card);
    free(why);
    return rc ? dt_cli_report("convert", &err) : 0;
}
