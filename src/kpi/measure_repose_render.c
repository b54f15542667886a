/*
** The angle-of-repose image as text, for debugging and reports: top row
** first, columns in box order (the right side, stored mirrored, is turned
** back), so the picture looks like the heap in the box.
*/
#include "measure_internal.h"

#include <stdlib.h>

static bool is_edge(const dt_repose_side *s, int col, int row)
{
    for (int i = 0; i < s->edge_count; i++)
        if (s->edge_col[i] == col && s->edge_row[i] == row) return true;
    return false;
}

char *dt_repose_render(const dt_repose_side *s)
{
    if (!s->image || s->cols < 1 || s->rows < 1) {
        char *empty = malloc(1);
        if (empty) empty[0] = '\0';
        return empty;
    }
    static const char cell_chars[3] = {'.', 'o', '#'};
    const size_t line = (size_t)s->cols + 1;
    char *text = malloc(line * (size_t)s->rows + 1);
    if (!text) return NULL;
    char *out = text;
    for (int row = s->rows - 1; row >= 0; row--) {
        for (int i = 0; i < s->cols; i++) {
            int col = s->side == DT_SIDE_LEFT ? i : s->cols - 1 - i;
            unsigned char cell = s->image[row * s->cols + col];
            *out++ = is_edge(s, col, row) ? 'E' : cell_chars[cell <= DT_CELL_HEAP ? cell : 0];
        }
        *out++ = '\n';
    }
    *out = '\0';
    return text;
}
