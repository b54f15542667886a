/*
** Fuzzing the positions importer (src/scene/positions.c) from memory. Its
** promises: either it refuses with a message naming the file and line, or it
** returns `count` particles of four finite numbers with a radius > 0.
*/
#include "fuzz.h"

#include "demtrace/positions.h"

#include <math.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    double *xyzr;
    int count;
    dt_error err = {0};
    if (dt_positions_parse((const char *)data, size, "fuzz.csv", &xyzr, &count, &err) < 0) {
        fuzz_require(xyzr == NULL && count == 0, "a refusal left %d particles", count);
        fuzz_require(strncmp(err.message, "fuzz.csv", 8) == 0, "the message does not name the file: %s",
                     err.message);
        return 0;
    }
    fuzz_require(count >= 0, "count %d", count);
    for (int k = 0; k < count; k++) {
        for (int c = 0; c < 4; c++) fuzz_require(isfinite(xyzr[4 * k + c]), "particle %d is not finite", k);
        fuzz_require(xyzr[4 * k + 3] > 0, "particle %d has radius %g", k, xyzr[4 * k + 3]);
    }
    free(xyzr);
    return 0;
}
