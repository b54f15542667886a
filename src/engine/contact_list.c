/*
** Contact list storage (see contacts.h). Arrays grow geometrically and are
** never shrunk during a run, so rebuilds stop allocating after the bed has
** settled.
*/
#include "engine/contacts.h"

#include <stdlib.h>
#include <string.h>

static int grow(void **array, size_t element, int old_capacity, int capacity)
{
    void *bigger = realloc(*array, element * (size_t)capacity);
    if (!bigger) return -1;
    memset((char *)bigger + element * (size_t)old_capacity, 0,
           element * (size_t)(capacity - old_capacity));
    *array = bigger;
    return 0;
}

int dt_contact_list_reserve(dt_contact_list *list, int capacity, bool rolling,
                            bool eepa, bool two_sided)
{
    if (capacity <= list->capacity) return 0;
    int old = list->capacity;
    int rc = 0;
    rc |= grow((void **)&list->i, sizeof(int32_t), old, capacity);
    rc |= grow((void **)&list->j, sizeof(int32_t), old, capacity);
    rc |= grow((void **)&list->touching, sizeof(uint8_t), old, capacity);
    if (!two_sided) {
        rc |= grow((void **)&list->force, 3 * sizeof(double), old, capacity);
        rc |= grow((void **)&list->torque_i, 3 * sizeof(double), old, capacity);
    }
    rc |= grow((void **)&list->overlap, sizeof(double), old, capacity);
    rc |= grow((void **)&list->fn_elastic, sizeof(double), old, capacity);
    rc |= grow((void **)&list->fn_total, sizeof(double), old, capacity);
    rc |= grow((void **)&list->spring, 3 * sizeof(double), old, capacity);
    if (rolling) rc |= grow((void **)&list->rolling, 3 * sizeof(double), old, capacity);
    if (eepa) rc |= grow((void **)&list->eepa, sizeof(dt_eepa_state), old, capacity);
    if (rc) return -1;
    list->capacity = capacity;
    return 0;
}

void dt_contact_list_free(dt_contact_list *list)
{
    free(list->i); free(list->j); free(list->start); free(list->touching);
    free(list->force); free(list->torque_i);
    free(list->overlap); free(list->fn_elastic); free(list->fn_total);
    free(list->spring); free(list->rolling); free(list->eepa);
    memset(list, 0, sizeof *list);
}

void dt_contact_clear(dt_contact_list *list, int k)
{
    list->touching[k] = 0;
    if (list->force) {
        memset(&list->force[3 * k], 0, 3 * sizeof(double));
        memset(&list->torque_i[3 * k], 0, 3 * sizeof(double));
    }
    list->overlap[k] = 0;
    list->fn_elastic[k] = 0;
    list->fn_total[k] = 0;
    memset(&list->spring[3 * k], 0, 3 * sizeof(double));
    if (list->rolling) memset(&list->rolling[3 * k], 0, 3 * sizeof(double));
    if (list->eepa) memset(&list->eepa[k], 0, sizeof(dt_eepa_state));
}

void dt_contact_copy(dt_contact_list *dst, int to, const dt_contact_list *src,
                     int from)
{
    dst->touching[to] = src->touching[from];
    if (dst->force) {
        memcpy(&dst->force[3 * to], &src->force[3 * from], 3 * sizeof(double));
        memcpy(&dst->torque_i[3 * to], &src->torque_i[3 * from], 3 * sizeof(double));
    }
    dst->overlap[to] = src->overlap[from];
    dst->fn_elastic[to] = src->fn_elastic[from];
    dst->fn_total[to] = src->fn_total[from];
    memcpy(&dst->spring[3 * to], &src->spring[3 * from], 3 * sizeof(double));
    if (dst->rolling)
        memcpy(&dst->rolling[3 * to], &src->rolling[3 * from], 3 * sizeof(double));
    if (dst->eepa) dst->eepa[to] = src->eepa[from];
}
