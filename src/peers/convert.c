/*
** demtrace convert: a card of materials and interactions from one
** convention to another (see include/demtrace/convert.h).
**
** Everything a convention changes is read from the conventions table
** (src/models/conventions.h), so the converter and the engine cannot
** disagree about a damping factor. The normal-force clamp is no convention's
** rule but an interaction's own option: it is carried across unchanged.
*/
#include "demtrace/convert.h"
#include "models/conventions.h"
#include "scene/json_read.h"
#include "scene/scene_internal.h"
#include "scene/text.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

double dt_restitution_of_beta(double beta)
{
    if (beta >= 1.0) return 0.0;
    return exp(-M_PI * beta / sqrt(1.0 - beta * beta));
}

/* "sqrt(5/6)" or "1": how the explanation names a damping factor. */
static const char *factor_text(double c)
{
    return c == 1.0 ? "1" : "sqrt(5/6)";
}

/* One beta of an interaction: read it (default beta(e)), convert it and
** write it into the card, explaining the change. */
static int convert_beta(const dt_jctx *c, json_t *inter, const char *path, const char *key,
                        const char *symbol, double restitution, dt_convention from, dt_convention to,
                        FILE *why)
{
    double beta = dt_damping_ratio(restitution);
    int given = dt_jnumber(c, inter, path, key, DT_OPTIONAL, dt_range_at_least(0), &beta);
    if (given < 0) return -1;
    double c_from = dt_convention_table[from].damping_factor;
    double c_to = dt_convention_table[to].damping_factor;
    const char *from_name = dt_convention_name(from), *to_name = dt_convention_name(to);
    const char *source = given ? "given" : "beta(e)";
    if (c_from == c_to || beta == 0.0) {
        fprintf(why, "  %s: %.6g (%s) kept: %s and %s both use c = %s%s\n", symbol, beta, source, from_name,
                to_name, factor_text(c_from), beta == 0.0 ? " (and beta = 0 has no damping)" : "");
        return 0;
    }
    double converted = beta * c_from / c_to;
    fprintf(why, "  %s: %.6g (%s, %s, c = %s) -> %.6g (%s, c = %s): %s_%s = %s_%s * %s / %s, so the viscous "
            "force 2 c %s sqrt(m* k) v is the same\n", symbol, beta, source, from_name, factor_text(c_from),
            converted, to_name, factor_text(c_to), symbol, to_name, symbol, from_name, factor_text(c_from),
            factor_text(c_to), symbol);
    if (json_object_set_new(inter, key, json_real(converted)) != 0)
        return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

/* What no parameter can carry across, said once per card. */
static void explain_rules(dt_convention from, dt_convention to, bool any_rolling, FILE *why)
{
    const dt_convention_rules *a = &dt_convention_table[from], *b = &dt_convention_table[to];
    const char *fa = dt_convention_name(from), *fb = dt_convention_name(to);
    fputs("not converted (no parameter reproduces these; the forces differ where they act):\n", why);
    int notes = 0;
    if (a->limit_includes_damping != b->limit_includes_damping ||
        a->displacement_history != b->displacement_history) {
        fprintf(why, "  Coulomb limit: %s limits %s, %s limits %s; mu_s is kept, and the sliding force differs "
                "while the damping is not zero\n", fa,
                a->limit_includes_damping ? "the spring to mu_s |F_n| with F_n including damping"
                                          : "the spring to mu_s F_n^elastic, damping on top",
                fb, b->limit_includes_damping ? "the spring to mu_s |F_n| with F_n including damping"
                                              : "the spring to mu_s F_n^elastic, damping on top");
        fprintf(why, "  tangential history: %s keeps a %s, %s a %s; they agree while k_t is constant, and differ "
                "by how k_t changes with the overlap\n", fa, a->displacement_history ? "displacement" : "force",
                fb, b->displacement_history ? "displacement" : "force");
        notes += 2;
    }
    if (any_rolling && (a->limit_includes_damping != b->limit_includes_damping ||
                        a->rotate_rolling != b->rotate_rolling)) {
        fprintf(why, "  rolling: the limit mu_r R* F_n uses %s in %s and %s in %s; mu_r is kept\n",
                a->limit_includes_damping ? "|F_n| with damping" : "F_n^elastic", fa,
                b->limit_includes_damping ? "|F_n| with damping" : "F_n^elastic", fb);
        notes++;
    }
    if (any_rolling && a->scaled_wall_rolling != b->scaled_wall_rolling) {
        fprintf(why, "  rolling on a wall: a wall contact bends at %s in %s and at %s in %s\n",
                a->scaled_wall_rolling ? "w (R - delta/2)/(R - delta)" : "w", fa,
                b->scaled_wall_rolling ? "w (R - delta/2)/(R - delta)" : "w", fb);
        notes++;
    }
    if (notes == 0) fputs("  nothing: the two conventions differ only in the damping factor\n", why);
}

static int convert_interaction(const dt_jctx *c, json_t *inter, const char *path, dt_convention from,
                               dt_convention to, bool *rolling, FILE *why)
{
    static const char *const keys[] = {"materials", "model", "restitution", "friction", "rolling_friction",
                                       "beta_normal", "beta_tangential", "clamp_normal_force", "eepa",
                                       NULL};
    if (dt_jv_type(c, inter, path, JSON_OBJECT, "an interaction object") < 0 ||
        dt_jcheck_keys(c, inter, path, keys) < 0)
        return -1;
    int model = 0;
    double restitution = 1.0, friction = 0.0, mu_r = 0.0;
    if (dt_jchoice(c, inter, path, "model", DT_REQUIRED, "model", dt_model_names, DT_MODEL_COUNT, &model) < 0 ||
        dt_jnumber(c, inter, path, "restitution", DT_REQUIRED, (dt_range){0, 1, true, false}, &restitution) < 0 ||
        dt_jnumber(c, inter, path, "friction", DT_REQUIRED, dt_range_at_least(0), &friction) < 0)
        return -1;
    int has_rolling = dt_jnumber(c, inter, path, "rolling_friction", DT_OPTIONAL, dt_range_at_least(0), &mu_r);
    bool clamp = false;
    if (has_rolling < 0 ||
        dt_jbool(c, inter, path, "clamp_normal_force", DT_OPTIONAL, &clamp) < 0)
        return -1;
    const json_t *pair;
    char child[DT_JPATH_MAX];
    const char *pair_what = "two material names [\"a\", \"b\"]";
    if (dt_jmember(c, inter, path, "materials", DT_REQUIRED, pair_what, &pair, child) < 0) return -1;
    const char *a = json_string_value(json_array_get(pair, 0)), *b = json_string_value(json_array_get(pair, 1));
    if (!json_is_array(pair) || json_array_size(pair) != 2 || !a || !b)
        return dt_jexpected(c, child, pair_what, pair);
    fprintf(why, "%s (%s-%s, %s, e = %.6g):\n", path, a, b, dt_model_names[model], restitution);
    if (convert_beta(c, inter, path, "beta_normal", "beta_n", restitution, from, to, why) < 0 ||
        convert_beta(c, inter, path, "beta_tangential", "beta_t", restitution, from, to, why) < 0)
        return -1;
    if (dt_convention_table[from].damping_factor != dt_convention_table[to].damping_factor && restitution < 1.0) {
        double beta_to;
        json_unpack(json_object_get(inter, "beta_normal"), "F", &beta_to);
        fprintf(why, "  e <-> beta: %s damps with c = %s, %s with c = %s; the beta above is beta(e') of "
                "e' = %.6g in %s's terms; \"restitution\" stays %.6g and, with beta given, sets nothing\n",
                dt_convention_name(from), factor_text(dt_convention_table[from].damping_factor),
                dt_convention_name(to), factor_text(dt_convention_table[to].damping_factor),
                dt_restitution_of_beta(beta_to), dt_convention_name(to), restitution);
    }
    if (clamp)
        fprintf(why, "  clamp_normal_force: true kept: the clamp of the total normal force at >= 0 is the "
                "interaction's own option, the same in %s and %s\n", dt_convention_name(from),
                dt_convention_name(to));
    *rolling |= has_rolling > 0;
    return 0;
}

static int convert_root(const dt_jctx *c, json_t *root, dt_convention from, dt_convention to, FILE *why)
{
    static const char *const keys[] = {"convention", "materials", "interactions", NULL};
    if (dt_jv_type(c, root, "", JSON_OBJECT, "a card: an object with \"materials\" and \"interactions\"") < 0 ||
        dt_jcheck_keys(c, root, "", keys) < 0)
        return -1;
    int stated = (int)from;
    if (dt_jchoice(c, root, "", "convention", DT_OPTIONAL, "convention", dt_convention_names,
                   DT_CONVENTION_COUNT, &stated) < 0)
        return -1;
    if (stated != (int)from)
        return dt_jfail(c, "convention", "the card says %s; expected %s (--from)", dt_convention_name(stated),
                        dt_convention_name(from));
    const json_t *materials = json_object_get(root, "materials");
    if (materials && !json_is_object(materials))
        return dt_jexpected(c, "materials", "an object of named materials", materials);
    const json_t *list;
    char path[DT_JPATH_MAX];
    if (dt_jmember(c, root, "", "interactions", DT_REQUIRED, "an array of interactions", &list, path) < 0)
        return -1;
    if (!json_is_array(list) || json_array_size(list) == 0)
        return dt_jexpected(c, path, "a non-empty array of interactions", list);
    fprintf(why, "%s -> %s\n", dt_convention_name(from), dt_convention_name(to));
    bool rolling = false;
    for (size_t k = 0; k < json_array_size(list); k++) {
        char child[DT_JPATH_MAX];
        dt_jpath_index(child, path, k);
        if (convert_interaction(c, json_array_get(list, k), child, from, to, &rolling, why) < 0)
            return -1;
    }
    explain_rules(from, to, rolling, why);
    if (json_object_set_new(root, "convention", json_string(dt_convention_name(to))) != 0)
        return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

int dt_convert_card(const char *text, const char *name, dt_convention from, dt_convention to, char **card,
                    char **explanation, dt_error *err)
{
    *card = *explanation = NULL;
    json_error_t jerr;
    json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &jerr);
    if (!root)
        return dt_fail(err, DT_ERR_INPUT, "%s:%d:%d: invalid JSON: %s", name, jerr.line, jerr.column, jerr.text);
    size_t size = 0;
    FILE *why = open_memstream(explanation, &size);
    if (!why) {
        json_decref(root);
        return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    dt_jctx c = {.file = name, .err = err};
    int rc = convert_root(&c, root, from, to, why);
    fclose(why);
    if (rc == 0) {
        char *dumped = json_dumps(root, JSON_PRESERVE_ORDER | JSON_INDENT(2) | JSON_REAL_PRECISION(17));
        size_t n = dumped ? strlen(dumped) : 0;
        *card = dumped ? malloc(n + 2) : NULL;
        if (*card) {
            memcpy(*card, dumped, n);
            memcpy(*card + n, "\n", 2);
        }
        free(dumped);
        if (!*card) rc = dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    json_decref(root);
    if (rc != 0) {
        free(*explanation);
        *explanation = NULL;
    }
    return rc;
}
