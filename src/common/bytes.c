/* Growable byte buffers (see bytes.h). */
#include "common/bytes.h"

#include <stdlib.h>
#include <string.h>

int dt_bytes_reserve(dt_bytes *b, size_t capacity)
{
    if (capacity <= b->capacity) return 0;
    size_t bigger = b->capacity ? b->capacity : 4096;
    while (bigger < capacity) bigger *= 2;
    unsigned char *grown = realloc(b->data, bigger);
    if (!grown) return -1;
    b->data = grown;
    b->capacity = bigger;
    return 0;
}

int dt_bytes_append(dt_bytes *b, const void *data, size_t size)
{
    if (dt_bytes_reserve(b, b->size + size)) return -1;
    memcpy(b->data + b->size, data, size);
    b->size += size;
    return 0;
}

void dt_bytes_free(dt_bytes *b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}
