/*
** The canonical record of one live contact: the bytes that the trace hashes
** and stores in snapshots for every touching pair (trace/canonical.h gives
** the group's layout). One function writes them, so the force kernels,
** which keep the records while they evaluate a step the trace will hash,
** and the trace's own walk over the lists produce the same bytes.
**
** Record: u32 i, u32 j (wall contacts: j | DT_CONTACT_WALL_FLAG), the
** spring[3], then rolling[3] when the scene has rolling resistance, then the
** EEPA history when it has EEPA; little-endian, no padding between fields.
*/
#ifndef DT_ENGINE_CONTACT_RECORD_H
#define DT_ENGINE_CONTACT_RECORD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "engine/contacts.h"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "demtrace's canonical bytes are little-endian; a big-endian port must byte-swap here"
#endif

#define DT_CONTACT_WALL_FLAG 0x80000000u

static inline size_t dt_contact_record_bytes(bool rolling, bool eepa)
{
    size_t size = 2 * sizeof(uint32_t) + 3 * sizeof(double);
    if (rolling) size += 3 * sizeof(double);
    if (eepa) size += sizeof(dt_eepa_state);
    return size;
}

/* Write contact k of `list` at `out`; returns the byte after the record. */
__attribute__((always_inline)) static inline unsigned char *dt_contact_record_put(
    const dt_contact_list *list, int k, uint32_t j_tag, const bool rolling, const bool eepa,
    unsigned char *out)
{
    uint32_t ids[2] = {(uint32_t)list->i[k], (uint32_t)list->j[k] | j_tag};
    memcpy(out, ids, sizeof ids);
    out += sizeof ids;
    memcpy(out, &list->spring[3 * k], 3 * sizeof(double));
    out += 3 * sizeof(double);
    if (rolling) {
        memcpy(out, &list->rolling[3 * k], 3 * sizeof(double));
        out += 3 * sizeof(double);
    }
    if (eepa) {
        memcpy(out, &list->eepa[k], sizeof(dt_eepa_state));
        out += sizeof(dt_eepa_state);
    }
    return out;
}

#endif
