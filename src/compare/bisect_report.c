/*
** The readable reports of bisect (bitwise and tolerance); diff prints its
** bitwise part with the same functions. Key lines start with a fixed word
** in capitals (IDENTICAL, FIRST DIFFERING STEP, WITHIN TOLERANCE, BEYOND
** TOLERANCE) so that scripts and tests can find them.
*/
#include "compare/bisect_internal.h"

#include <inttypes.h>
#include <string.h>

static void print_run(FILE *to, const char *label, const dt_run_summary *s)
{
    fprintf(to, "%s: %s run %" PRId64 ": %s, %s, %s, %d thread%s, %s, dt %.6g s, %d particle%s, "
            "last step %" PRIu64 ", hash stride %u, snapshots every %" PRIu64 " (%s)\n", label, s->path,
            s->run, s->scene, s->integrator, s->convention, s->threads, s->threads == 1 ? "" : "s",
            s->nondeterministic ? "non-deterministic" : "deterministic", s->time_step, s->particles,
            s->particles == 1 ? "" : "s", s->last_step, s->hash_stride, s->snapshot_every, s->status);
}

void dt_bisect_print_runs(FILE *to, const dt_run_summary *a, const dt_run_summary *b,
                          unsigned build_differences, const char *scene_note)
{
    print_run(to, "A", a);
    print_run(to, "B", b);
    char axes[128];
    dt_build_differences_list(build_differences, axes, sizeof axes);
    if (!build_differences) fprintf(to, "builds: the same (%s, cpu %s)\n", a->build, a->cpu);
    else fprintf(to, "builds: DIFFER in %s (%s)\n  A %s, cpu %s\n  B %s, cpu %s\n", axes,
                 dt_bits_promised(build_differences) ? "the bits are promised to hold across it"
                                                     : "the bits are not promised to hold",
                 a->build, a->cpu, b->build, b->cpu);
    if (!scene_note[0]) fputs("scenes: the same canonical text\n", to);
    else fprintf(to, "scenes: %s\n", scene_note);
}

static void contact_name(const dt_contact_key *k, char *out, size_t size)
{
    if (k->wall) snprintf(out, size, "(%d, wall %d)", k->i, k->j);
    else snprintf(out, size, "(%d, %d)", k->i, k->j);
}

static void print_value(FILE *to, const char *indent, const dt_value_diff *d)
{
    char item[64];
    if (d->kind == DT_ITEM_PARTICLE) snprintf(item, sizeof item, "particle %d", d->index);
    else if (d->kind == DT_ITEM_WALL) snprintf(item, sizeof item, "wall %d", d->index);
    else {
        char key[48];
        contact_name(&d->contact, key, sizeof key);
        snprintf(item, sizeof item, "contact %s", key);
    }
    char ulps[32];
    if (d->ulps == UINT64_MAX) snprintf(ulps, sizeof ulps, "NaN");
    else snprintf(ulps, sizeof ulps, "%" PRIu64 " ULP%s", d->ulps, d->ulps == 1 ? "" : "s");
    fprintf(to, "%s%s %s: A %.17g, B %.17g; diff %.3g, rel %.3g, %s\n", indent, item, d->field, d->a,
            d->b, d->abs_diff, d->rel_diff, ulps);
}

static void print_group(FILE *to, int g, const dt_diff_group *group)
{
    if (group->values == 0) return;
    const char *what = g == DT_HASH_WALLS ? "wall" : g == DT_HASH_CONTACTS ? "contact" : "particle";
    fprintf(to, "  %s: %ld value%s of %ld %s%s differ%s\n", dt_hash_group_name(g), group->values,
            group->values == 1 ? "" : "s", group->items, what, group->items == 1 ? "" : "s",
            group->values == 1 ? "s" : "");
    for (int k = 0; k < group->listed; k++) print_value(to, "    ", &group->first[k]);
    bool listed = false;
    for (int k = 0; k < group->listed; k++)
        listed |= memcmp(&group->first[k], &group->largest, sizeof group->largest) == 0;
    if (!listed) print_value(to, "    largest: ", &group->largest);
}

static void print_only(FILE *to, const char *label, long count, const dt_contact_key *keys, int listed)
{
    if (count == 0) return;
    fprintf(to, "    live only in %s:", label);
    for (int k = 0; k < listed; k++) {
        char key[48];
        contact_name(&keys[k], key, sizeof key);
        fprintf(to, " %s", key);
    }
    fprintf(to, "%s\n", count > listed ? " ..." : "");
}

void dt_state_diff_print(FILE *to, const dt_state_diff *d)
{
    char equal[128] = "";
    for (int g = 0; g < DT_HASH_GROUPS; g++) {
        if (d->group[g].values > 0) continue;
        size_t used = strlen(equal);
        snprintf(equal + used, sizeof equal - used, "%s%s", used ? ", " : "", dt_hash_group_name(g));
    }
    if (equal[0]) fprintf(to, "  equal: %s\n", equal);
    for (int g = 0; g < DT_HASH_GROUPS; g++) print_group(to, g, &d->group[g]);
    fprintf(to, "  live contacts: %ld in A, %ld in B; %ld only in A, %ld only in B\n", d->contacts_a,
            d->contacts_b, d->only_a, d->only_b);
    print_only(to, "A", d->only_a, d->first_only_a, d->listed_only_a);
    print_only(to, "B", d->only_b, d->first_only_b, d->listed_only_b);
    fprintf(to, "  norms over %d particle%s: position max %.3g m, rms %.3g m; velocity max %.3g m/s, "
            "rms %.3g m/s; angular velocity max %.3g rad/s, rms %.3g rad/s\n", d->particles,
            d->particles == 1 ? "" : "s", d->position_max, d->position_rms, d->velocity_max, d->velocity_rms, d->rotation_max,
            d->rotation_rms);
}

static void print_recorded(FILE *to, const dt_bisect_result *r)
{
    fprintf(to, "recorded hashes: %" PRIu64 " step%s in common (%" PRIu64 " to %" PRIu64 ")",
            r->common_steps, r->common_steps == 1 ? "" : "s", r->first_common, r->last_common);
    if (!r->same_steps) fputs("; the runs recorded different steps", to);
    fputc('\n', to);
}

static const char *why_not(const dt_run_summary *s, unsigned build_differences)
{
    if (s->nondeterministic) return "a non-deterministic run does not repeat its bits";
    if (!dt_bits_promised(build_differences)) return "it was written by another build";
    return "the trace does not describe its run (a changed scene file or build?)";
}

void dt_bisect_print(FILE *to, const dt_bisect_result *r)
{
    dt_bisect_print_runs(to, &r->a, &r->b, r->build_differences, r->scene_note);
    print_recorded(to, r);
    if (!r->differ) {
        fprintf(to, "IDENTICAL: every common recorded step has the same state hash%s\n",
                r->same_steps ? "" : " (only the steps both recorded were compared)");
        const dt_run_summary *flipped[2] = {&r->a, &r->b};
        for (int k = 0; k < 2; k++)
            if (flipped[k]->perturbed)
                fprintf(to, "but run %c records a perturbation after step %" PRIu64 " (event \"%s\"): "
                        "no recorded hash shows the flipped bit (it healed between two recorded steps, "
                        "or came after the last), so the states differed where none was recorded\n",
                        "AB"[k], flipped[k]->perturbed_step, DT_PERTURBATION_EVENT);
        return;
    }
    char groups[128];
    dt_hash_group_list(r->recorded_groups, groups, sizeof groups);
    if (r->has_equal)
        fprintf(to, "recorded hashes agree up to step %" PRIu64 " and differ at step %" PRIu64 " (%s)\n",
                r->last_equal, r->recorded_diff, groups);
    else
        fprintf(to, "recorded hashes differ from the first common step %" PRIu64 " (%s)\n",
                r->recorded_diff, groups);
    if (r->reexecuted)
        fprintf(to, "re-executed both runs from their common snapshot at step %" PRIu64 "\n", r->rerun_from);
    const dt_run_summary *bad[2] = {r->reproduced_a ? NULL : &r->a, r->reproduced_b ? NULL : &r->b};
    const uint64_t at[2] = {r->unreproduced_a, r->unreproduced_b};
    for (int k = 0; k < 2; k++)
        if (bad[k])
            fprintf(to, "note: re-executing %s run %" PRId64 " does not repeat its recorded hash at step %"
                    PRIu64 ": %s\n", bad[k]->path, bad[k]->run, at[k], why_not(bad[k], r->build_differences));
    if (r->note[0]) fprintf(to, "note: %s\n", r->note);
    if (r->pinned) {
        dt_hash_group_list(r->first_groups, groups, sizeof groups);
        fprintf(to, "FIRST DIFFERING STEP: %" PRIu64 " (t = %.9g s); differ: %s\n", r->first_step,
                (double)r->first_step * r->a.time_step, groups);
    } else {
        fprintf(to, "FIRST DIFFERING STEP: in (%" PRIu64 ", %" PRIu64 "] (not pinned further)\n",
                r->has_equal ? r->last_equal : 0, r->recorded_diff);
    }
    if (!r->state_valid) {
        fputs("fields: no state of both runs to compare\n", to);
        return;
    }
    const dt_run_summary *fresh[2] = {r->unconfirmed_a ? &r->a : NULL, r->unconfirmed_b ? &r->b : NULL};
    for (int k = 0; k < 2; k++)
        if (fresh[k])
            fprintf(to, "warning: the fields of %s run %" PRId64 " at step %" PRIu64 " come from a fresh "
                    "re-execution, not from its record: %s, and it recorded no hash at that step to confirm "
                    "them\n", fresh[k]->path, fresh[k]->run, r->first_step,
                    fresh[k]->nondeterministic ? "a non-deterministic run does not repeat its bits"
                                               : "it was written by another build than this one");
    if (r->state_from_snapshots)
        fprintf(to, "fields at step %" PRIu64 ", the first common snapshot from there whose recorded states "
                "differ:\n", r->state.step_a);
    else
        fprintf(to, "fields at step %" PRIu64 " (t = %.9g s):\n", r->state.step_a, r->state.time_a);
    dt_state_diff_print(to, &r->state);
}

static void print_row(FILE *to, const char *label, const dt_growth_row *row, bool two_steps)
{
    char steps[48];
    if (two_steps) snprintf(steps, sizeof steps, "%" PRIu64 "/%" PRIu64, row->step_a, row->step_b);
    else snprintf(steps, sizeof steps, "%" PRIu64, row->step_a);
    fprintf(to, "  %-10s %12s %12.6g %16.4g %16.4g\n", label, steps, row->time, row->position,
            row->velocity);
}

void dt_tolerance_print(FILE *to, const dt_tolerance_result *r)
{
    dt_bisect_print_runs(to, &r->a, &r->b, r->build_differences, r->scene_note);
    const char *norm = dt_norm_name(r->norm);
    if (r->same_time_step)
        fprintf(to, "compared: both runs re-executed side by side, every step from 0 to %" PRIu64
                " (%" PRIu64 " states)\n", r->last.step_a, r->samples);
    else
        fprintf(to, "compared: time steps differ (%.6g s, %.6g s): at the %" PRIu64 " simulated times "
                "where both runs have a snapshot\n", r->a.time_step, r->b.time_step, r->samples);
    fprintf(to, "norm: %s over particles of |r_A - r_B| (and of |v_A - v_B|); tolerance %.6g m\n", norm,
            r->tolerance);
    if (r->exceeded) {
        fprintf(to, "BEYOND TOLERANCE from step %" PRIu64 " (t = %.9g s): position %s %.6g m > %.6g m; "
                "velocity %s %.6g m/s\n", r->first.step_a, r->first.time, norm, r->first.position,
                r->tolerance, norm, r->first.velocity);
        const dt_diff_group *g = &r->at_first.group[DT_HASH_POSITIONS];
        if (g->values) {
            fputs("  largest position difference there: ", to);
            fprintf(to, "particle %d %s: A %.17g, B %.17g; diff %.3g\n", g->largest.index,
                    g->largest.field, g->largest.a, g->largest.b, g->largest.abs_diff);
        }
    } else {
        fprintf(to, "WITHIN TOLERANCE: the position %s stays <= %.6g m (largest %.6g m at step %" PRIu64 ")\n",
                norm, r->tolerance, r->largest.position, r->largest.step_a);
    }
    bool two = !r->same_time_step;
    fprintf(to, "growth (first sample reaching each level):\n  %-10s %12s %12s %16s %16s\n", "level",
            two ? "steps A/B" : "step", "time (s)", "position (m)", "velocity (m/s)");
    /* One row per sample: the highest level it was the first to reach. */
    for (int l = 0; l < r->levels; l++) {
        if (r->reached[l].step_a == UINT64_MAX) continue;
        if (l + 1 < r->levels && r->reached[l + 1].step_a == r->reached[l].step_a) continue;
        char label[32];
        snprintf(label, sizeof label, "%.0e m", r->level[l]);
        print_row(to, label, &r->reached[l], two);
    }
    print_row(to, "largest", &r->largest, two);
    print_row(to, "last", &r->last, two);
    if (r->series_path[0]) {
        if (r->series_every)
            fprintf(to, "series: %" PRIu64 " rows in %s (every %" PRIu64 " steps, the first step beyond the "
                    "tolerance and the last)\n", r->series_rows, r->series_path, r->series_every);
        else
            fprintf(to, "series: %" PRIu64 " rows in %s (every common snapshot time)\n", r->series_rows,
                    r->series_path);
    }
}
