/*
** Two worlds compared field by field (internal to src/compare; the result
** type is dt_state_diff in include/demtrace/bisect.h).
**
** Values are compared by their bits, as the state hash sees them: +0 and
** -0 differ, a NaN equals the same NaN. Particles are compared by id,
** walls by index, live contacts by (i, j) with particle pairs before wall
** contacts, which is the canonical order of the hash (trace/canonical.h),
** so "the first difference" here is the first byte where the hashed
** states part.
*/
#ifndef DT_COMPARE_STATE_DIFF_H
#define DT_COMPARE_STATE_DIFF_H

#include "demtrace/bisect.h"
#include "engine/world_impl.h"
#include "trace/canonical.h"

/* Everything: lists, counts, contacts, norms. The worlds must have the same
** particle count. */
void dt_state_diff_compute(const dt_world *a, const dt_world *b, dt_state_diff *out);

/* Some value or contact differs. */
bool dt_state_diff_any(const dt_state_diff *d);

/* Only the norms (position, velocity, rotation), for a per-step series. */
void dt_state_norms(const dt_world *a, const dt_world *b, dt_state_diff *out);

#endif
