/*
** A VTK XML DataArray's values in the compressed binary form that ParaView
** and VTK's readers take natively (docs/figures.md, "VTK export"): inline
** (format="binary"), base64, in a file that declares
** compressor="vtkZLibDataCompressor" and header_type="UInt64".
**
** The values, little-endian as the file's byte_order says, are cut into
** blocks of 32 KiB before compression (VTK's own block size), each
** compressed by zlib on its own. The header, UInt64 words
**   [blocks] [block size] [size of the last block, 0 when it is full]
**   [compressed size of block 1] ... [of block n]
** is base64-encoded as a run of its own, then the compressed blocks as
** another: VTK's writer does so, and its reader decodes the header first to
** learn where each block starts. Inline base64 rather than appended raw
** data keeps every file well-formed XML for any XML tool, at 4/3 the bytes
** of the compressed data.
*/
#ifndef DT_EXPORT_VTK_BINARY_H
#define DT_EXPORT_VTK_BINARY_H

#include <stddef.h>
#include <stdio.h>

#include "demtrace/errors.h"

/* The attributes every compressed file's <VTKFile> carries. */
#define DT_VTK_FILE_ATTRIBUTES \
    "version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\""

/* One <DataArray> element: type ("Float64", "Int32", ...), name, components
** per tuple, and `size` bytes of values. -1 with err (naming `path`) when
** memory or zlib fails. */
int dt_vtk_binary_array(FILE *f, const char *path, const char *type, const char *name, int components,
                        const void *values, size_t size, dt_error *err);

#endif
