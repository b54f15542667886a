/*
** demtrace: the engine (demtrace/engine.h) and its toolkit
** (demtrace/toolkit.h). docs/architecture.md describes the parts.
*/
#ifndef DEMTRACE_H
#define DEMTRACE_H

#include "demtrace/engine.h"
#include "demtrace/toolkit.h"

#endif
