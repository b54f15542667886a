/* The library's version (include/demtrace/version.h). */
#include "demtrace/version.h"

const char *dt_version(void)
{
    return DEMTRACE_VERSION_STRING;
}
