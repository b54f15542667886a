/* The stdout summary output (see summary.h). */
#include "cli/summary.h"
#include "demtrace/probes.h"

#include <stdio.h>

static int print_final_kpi(void *self, const dt_world *world, const char *name, double value,
                           const char *details, dt_error *err)
{
    (void)self, (void)world, (void)details, (void)err;
    const char *unit = dt_kpi_unit(name);
    printf("  %-44s %.6g%s%s%s\n", name, value, unit ? " [" : "", unit ? unit : "", unit ? "]" : "");
    return 0;
}

static int print_event(void *self, const dt_world *world, const char *kind, const char *message, dt_error *err)
{
    (void)self, (void)err;
    if (world)
        fprintf(stderr, "demtrace: step %llu: %s: %s\n", (unsigned long long)dt_world_step_index(world), kind,
                message);
    else
        fprintf(stderr, "demtrace: %s: %s\n", kind, message);
    return 0;
}

dt_output dt_summary_output(void)
{
    return (dt_output){.final_kpi = print_final_kpi, .event = print_event};
}
