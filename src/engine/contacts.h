/*
** Contact lists: the neighbour pairs within the skin, their slots (what
** the last evaluation found) and their history.
**
** A list is sorted by (i, j) and indexed by i (CSR): pairs of particle i are
** start[i] .. start[i+1]-1 with increasing j. For particle-particle pairs
** i < j; for particle-wall pairs j is the wall index. Each contact's slots
** and history are written only by the thread that evaluates it, so no two
** threads ever write the same memory; each particle's total is summed in a
** fixed order (see forces.c). A wall contact keeps its force and torque in
** slots (the validity checks read the walls' power from them); a particle
** pair's force and torques go from the kernel's lanes straight into the
** sums and have no slot. History arrays exist only for what the scene
** uses: rolling is NULL without rolling resistance, eepa NULL without EEPA.
*/
#ifndef DT_ENGINE_CONTACTS_H
#define DT_ENGINE_CONTACTS_H

#include <stdbool.h>
#include <stdint.h>

#include "models/pair_params.h"

typedef struct dt_contact_list {
    int count, capacity;
    int32_t *i, *j;
    int32_t *start;            /* [particle_count + 1] */
    /* slots: results of the last force evaluation */
    uint8_t *touching;         /* 1 while the contact is live */
    double *force;             /* [3 count] force on i, N; NULL for pairs */
    double *torque_i;          /* [3 count] torque on i, N m; NULL for pairs */
    double *overlap;           /* delta, m (<= 0 when not touching) */
    double *fn_elastic;        /* elastic normal force, N */
    double *fn_total;          /* total normal force, N */
    /* history, carried across rebuilds for pairs that stay live */
    double *spring;            /* [3 count] tangential spring S (liggghts: displacement) */
    double *rolling;           /* [3 count] rolling moment M, or NULL */
    dt_eepa_state *eepa;       /* or NULL */
} dt_contact_list;

/* two_sided: a list of particle pairs (no force slots), else of walls. */
int dt_contact_list_reserve(dt_contact_list *list, int capacity,
                            bool rolling, bool eepa, bool two_sided);
void dt_contact_list_free(dt_contact_list *list);
/* Reset pair k's slots and history to a fresh, non-touching contact. */
void dt_contact_clear(dt_contact_list *list, int k);
/* Copy pair `from` of `src` into pair `to` of `dst` (history and slots). */
void dt_contact_copy(dt_contact_list *dst, int to, const dt_contact_list *src,
                     int from);

#endif
