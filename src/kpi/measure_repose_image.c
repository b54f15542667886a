/*
** The angle of repose's binary image and the heap's isolation (steps 1 and 2
** of the grid-image method, docs/measurements.md).
**
** Occupancy is by intersection: a bin is occupied when any sphere's volume
** intersects it, not only when a centre lies in it. With bins (5 mm) about a
** particle radius wide, centre-in-bin would leave holes inside the heap and a
** ragged edge about one radius inside the true free surface.
**
** Both sides are imaged in the same frame: the right side is the mirror image
** x' = W - x, so one function serves both, and column 0 is always at the side
** wall.
*/
#include "measure_internal.h"

#include <stdlib.h>

dt_box dt_kpi_repose_bin(const dt_repose_params *p, int col, int row)
{
    const dt_box *r = &p->left_region;
    dt_box b = {{dt_kpi_face(r->min[0], r->max[0], col, p->bins_x), r->min[1],
                 dt_kpi_face(r->min[2], r->max[2], row, p->bins_z)},
                {dt_kpi_face(r->min[0], r->max[0], col + 1, p->bins_x), r->max[1],
                 dt_kpi_face(r->min[2], r->max[2], row + 1, p->bins_z)}};
    return b;
}

void dt_kpi_repose_image(const dt_state_view *s, const dt_repose_params *p,
                         dt_heap_side side, unsigned char *image)
{
    const dt_box *region = &p->left_region;
    for (int k = 0; k < s->count; k++) {
        const double x = side == DT_SIDE_LEFT ? s->px[k] : p->width - s->px[k];
        const double c[3] = {x, s->py[k], s->pz[k]}, r = s->radius[k];
        if (c[1] + r <= region->min[1] || c[1] - r >= region->max[1]) continue;
        int col0, col1, row0, row1;
        if (!dt_kpi_bin_span(region->min[0], region->max[0], p->bins_x, c[0] - r, c[0] + r,
                             &col0, &col1) ||
            !dt_kpi_bin_span(region->min[2], region->max[2], p->bins_z, c[2] - r, c[2] + r,
                             &row0, &row1))
            continue;
        for (int row = row0; row <= row1; row++)
            for (int col = col0; col <= col1; col++) {
                unsigned char *cell = &image[row * p->bins_x + col];
                if (*cell != DT_CELL_EMPTY) continue;
                dt_box b = dt_kpi_repose_bin(p, col, row);
                if (dt_sphere_box_overlap(c, r, &b)) *cell = DT_CELL_DETACHED;
            }
    }
}

/* Push a cell that is occupied and not yet in the heap. */
static void visit(unsigned char *image, int index, int *stack, int *top)
{
    if (image[index] != DT_CELL_DETACHED) return;
    image[index] = DT_CELL_HEAP;
    stack[(*top)++] = index;
}

int dt_kpi_isolate_heap(unsigned char *image, int cols, int rows, dt_heap_shape shape)
{
    /* each cell is pushed at most once: the stack never exceeds the image */
    int *stack = malloc((size_t)cols * (size_t)rows * sizeof *stack);
    if (!stack) return -1;
    int top = 0, heap = 0;
    /* supports: the floor row, and the wall column when the heap leans on it;
    ** material not connected to them (particles in flight, a stream) is left
    ** out as detached */
    for (int col = 0; col < cols; col++) visit(image, col, stack, &top);
    if (shape == DT_HEAP_AGAINST_WALL)
        for (int row = 0; row < rows; row++) visit(image, row * cols, stack, &top);
    while (top > 0) {
        int index = stack[--top];
        int col = index % cols, row = index / cols;
        heap++;
        if (col > 0) visit(image, index - 1, stack, &top);
        if (col + 1 < cols) visit(image, index + 1, stack, &top);
        if (row > 0) visit(image, index - cols, stack, &top);
        if (row + 1 < rows) visit(image, index + cols, stack, &top);
    }
    free(stack);
    return heap;
}
