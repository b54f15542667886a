/*
** Compressed, base64 DataArrays (format: vtk_binary.h).
*/
#include "export/vtk_binary.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#define BLOCK_SIZE 32768u

/* `size` bytes as base64 on `f`, padded: one run. */
static void base64(FILE *f, const unsigned char *in, size_t size)
{
    static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t k = 0; k < size; k += 3) {
        uint32_t word = (uint32_t)in[k] << 16 | (k + 1 < size ? (uint32_t)in[k + 1] << 8 : 0) |
                        (k + 2 < size ? in[k + 2] : 0);
        char quad[4] = {digits[word >> 18 & 63], digits[word >> 12 & 63],
                        k + 1 < size ? digits[word >> 6 & 63] : '=', k + 2 < size ? digits[word & 63] : '='};
        fwrite(quad, 1, 4, f);
    }
}

int dt_vtk_binary_array(FILE *f, const char *path, const char *type, const char *name, int components,
                        const void *values, size_t size, dt_error *err)
{
    const unsigned char *in = values;
    size_t blocks = (size + BLOCK_SIZE - 1) / BLOCK_SIZE;
    uint64_t *header = malloc(sizeof(uint64_t) * (3 + blocks));
    unsigned char *packed = malloc(blocks ? blocks * compressBound(BLOCK_SIZE) : 1);
    if (!header || !packed) {
        free(header);
        free(packed);
        return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for the VTK array %s", path, name);
    }
    header[0] = blocks;
    header[1] = BLOCK_SIZE;
    header[2] = size % BLOCK_SIZE;
    size_t used = 0;
    for (size_t b = 0; b < blocks; b++) {
        size_t length = b + 1 < blocks || size % BLOCK_SIZE == 0 ? BLOCK_SIZE : size % BLOCK_SIZE;
        uLongf packed_size = compressBound(BLOCK_SIZE);
        int rc = compress2(packed + used, &packed_size, in + b * BLOCK_SIZE, length, Z_DEFAULT_COMPRESSION);
        if (rc != Z_OK) {
            free(header);
            free(packed);
            return dt_fail(err, DT_ERR_INTERNAL, "%s: zlib cannot compress the VTK array %s (error %d)", path,
                           name, rc);
        }
        header[3 + b] = packed_size;
        used += packed_size;
    }
    fprintf(f, "        <DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"binary\">\n          ",
            type, name, components);
    base64(f, (const unsigned char *)header, sizeof(uint64_t) * (3 + blocks));
    base64(f, packed, used);
    fputs("\n        </DataArray>\n", f);
    free(header);
    free(packed);
    return 0;
}
