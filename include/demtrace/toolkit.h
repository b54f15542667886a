/*
** The demtrace toolkit around the engine: the run loop and its trace,
** replay, resume, bisect, diff against golden traces, the audit and the
** trade-off study, measurements and probes, the peer codes, exports.
*/
#ifndef DEMTRACE_TOOLKIT_H
#define DEMTRACE_TOOLKIT_H

#include "demtrace/engine.h"

#include "demtrace/audit.h"
#include "demtrace/bisect.h"
#include "demtrace/calibrate.h"
#include "demtrace/convert.h"
#include "demtrace/deck.h"
#include "demtrace/diff.h"
#include "demtrace/dump.h"
#include "demtrace/kpi.h"
#include "demtrace/perturb.h"
#include "demtrace/probes.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/tradeoff.h"
#include "demtrace/vtk.h"

#endif
