/*
** A growable byte buffer reused from step to step: the force kernels'
** contact records and outgoing-pair lists, the trace's snapshot bytes.
** Capacity only grows (doubling), so a run stops allocating once its
** buffers have reached their size.
*/
#ifndef DT_COMMON_BYTES_H
#define DT_COMMON_BYTES_H

#include <stddef.h>

typedef struct dt_bytes {
    unsigned char *data;
    size_t size, capacity;
} dt_bytes;

/* Room for `capacity` bytes in all; -1 when out of memory (b unchanged). */
int dt_bytes_reserve(dt_bytes *b, size_t capacity);
int dt_bytes_append(dt_bytes *b, const void *data, size_t size);
void dt_bytes_free(dt_bytes *b);

#endif
