/*
** demtrace report: one self-contained HTML page of a trace, drawn by the
** Python figures package (scripts/figures, docs/figures.md) so that the
** docs' figures and the report's are one code base.
**
** The command checks the trace itself (the library's messages name the
** file), finds the package and the interpreter, and runs
**   PYTHON -m figures report TRACE --output OUT --demtrace THIS-BINARY [--peer LABEL=SERIES.csv]...
** with PYTHONPATH set to the scripts folder: $DEMTRACE_SCRIPTS, else the
** installed data folder found from the command's own path
** (DT_SCRIPTS_FROM_BINDIR, "../share/demtrace" by default), else, for a
** command run where it was built, the source's scripts/ named in the file
** uninstalled-scripts-dir beside it (src/cli/meson.build). So the installed
** command holds no path of the source or build tree, and keeps working when
** the prefix is moved whole. The interpreter is /usr/bin/python3 (Debian's,
** with python3-matplotlib), or $DEMTRACE_PYTHON.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/trace.h"

#include <errno.h>
#include <limits.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

const char dt_cmd_report_usage[] =
    "usage: demtrace report TRACE.db [--output REPORT.html] [--peer LABEL=SERIES.csv ...]\n"
    "\n"
    "Writes one self-contained HTML page (figures embedded as PNG) with the\n"
    "runs' identity, their final KPIs side by side, the figures that apply\n"
    "(collisions, rolling, draw-down side view, audit spread, KPI series) and\n"
    "any report a tool stored in the trace. Needs /usr/bin/python3 with\n"
    "python3-matplotlib (bash scripts/setup.sh) and the figures package, found\n"
    "in the installed data folder (PREFIX/share/demtrace); $DEMTRACE_PYTHON and\n"
    "$DEMTRACE_SCRIPTS override the interpreter and the scripts folder.\n"
    "Default output: report.html.\n"
    "  --peer LABEL=SERIES.csv  a peer code's run of the same scene (a LIGGGHTS or\n"
    "                      LAMMPS dump through demtrace import --csv): its series\n"
    "                      in a table and drawn beside the runs in the collision\n"
    "                      and rolling figures; repeatable\n"
    "\n"
    "examples:\n"
    "  demtrace report out/audit-reduced.db --output audit.html\n"
    "  demtrace import out.dump --code liggghts --csv a-liggghts.csv\n"
    "  demtrace report a.db --peer LIGGGHTS=a-liggghts.csv\n";

/* Whether `folder` holds the figures package. */
static bool has_package(const char *folder)
{
    char package[PATH_MAX + 32];
    snprintf(package, sizeof package, "%s/figures/report.py", folder);
    return folder[0] && access(package, R_OK) == 0;
}

/* The folder holding the figures package into out[PATH_MAX] (see the
** header). Returns 0, or -1 after saying where it looked. */
static int scripts_folder(const char *self, char *out)
{
    const char *given = getenv("DEMTRACE_SCRIPTS");
    if (given && given[0]) {
        snprintf(out, PATH_MAX, "%s", given);
        if (has_package(out)) return 0;
        fprintf(stderr, "demtrace report: %s/figures/report.py: not found; set DEMTRACE_SCRIPTS to the scripts "
                "folder of the demtrace source\n", out);
        return -1;
    }
    const char *slash = strrchr(self, '/');
    int folder = slash ? (int)(slash - self) : 0;
    snprintf(out, PATH_MAX, "%.*s/%s", folder, self, DT_SCRIPTS_FROM_BINDIR);
    if (has_package(out)) return 0;
    char installed[PATH_MAX], marker[PATH_MAX + 32];
    memcpy(installed, out, PATH_MAX);
    snprintf(marker, sizeof marker, "%.*s/uninstalled-scripts-dir", folder, self);
    FILE *f = fopen(marker, "r");
    out[0] = '\0';
    if (f) {
        if (!fgets(out, PATH_MAX, f)) out[0] = '\0';
        out[strcspn(out, "\n")] = '\0';
        fclose(f);
        if (has_package(out)) return 0;
    }
    fprintf(stderr, "demtrace report: the figures package is not in %s%s%s; reinstall demtrace or set "
            "DEMTRACE_SCRIPTS to the scripts folder of the demtrace source\n", installed,
            out[0] ? " nor in " : "", out);
    return -1;
}

static const char *env_or(const char *name, const char *fallback)
{
    const char *value = getenv(name);
    return value && value[0] ? value : fallback;
}

/* Run the interpreter; returns its exit status, or 2 when it could not run. */
static int run_python(const char *python, const char *scripts, char *const argv[])
{
    fflush(stdout);
    pid_t child = fork();
    if (child < 0) {
        fprintf(stderr, "demtrace report: cannot start %s: %s\n", python, strerror(errno));
        return 2;
    }
    if (child == 0) {
        setenv("PYTHONPATH", scripts, 1);
        setenv("MPLBACKEND", "Agg", 1);
        execv(python, argv);
        fprintf(stderr, "demtrace report: %s: cannot run it: %s; install python3 (bash scripts/setup.sh) or set "
                "DEMTRACE_PYTHON\n", python, strerror(errno));
        _exit(2);
    }
    int status;
    while (waitpid(child, &status, 0) < 0)
        if (errno != EINTR) return 2;
    if (WIFEXITED(status)) return WEXITSTATUS(status) ? 2 : 0;
    fprintf(stderr, "demtrace report: %s was killed by signal %d\n", python, WTERMSIG(status));
    return 2;
}

int dt_cmd_report(int argc, char **argv)
{
    const char *output = "report.html";
    dt_arg_list peers = {0};
    const dt_arg table[] = {{"--output", DT_ARG_STRING, &output, 0}, {"--peer", DT_ARG_LIST, &peers, 0}};
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("report", dt_cmd_report_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("report", &err);
    if (positional_count != 1)
        return dt_args_expected("report", "a trace file");
    dt_trace *trace = dt_trace_open(positional[0], &err);
    if (!trace) return dt_cli_report("report", &err);
    dt_trace_close(trace);

    const char *python = env_or("DEMTRACE_PYTHON", "/usr/bin/python3");
    char scripts[PATH_MAX], self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    self[n > 0 ? n : 0] = '\0';
    if (scripts_folder(self, scripts)) return 2;
    if (access(python, X_OK) != 0) {
        fprintf(stderr, "demtrace report: %s: not found; install python3 and python3-matplotlib "
                "(bash scripts/setup.sh) or set DEMTRACE_PYTHON\n", python);
        return 2;
    }
    /* PYTHON -m figures report TRACE --output OUT [--demtrace SELF] [--peer SPEC]... */
    char *args[10 + 2 * DT_ARG_LIST_MAX] = {(char *)python, "-m", "figures", "report", (char *)positional[0],
                                            "--output", (char *)output};
    int count = 7;
    if (n > 0) {
        args[count++] = "--demtrace";
        args[count++] = self;
    }
    for (int k = 0; k < peers.count; k++) {
        args[count++] = "--peer";
        args[count++] = (char *)peers.items[k];
    }
    args[count] = NULL;
    return run_python(python, scripts, args);
}
