/*
** Another program run to its end, its output captured (child_process.h).
**
** posix_spawn rather than fork: the audit's process may hold worker
** threads and a large world, which a fork would copy-on-write for no use.
** The pipe is made close-on-exec, so the child holds only the copies
** posix_spawn puts on its descriptors 1 and 2; reading stops when every
** process that inherited them (mpirun and its ranks) has closed them.
*/
#include "common/child_process.h"

#include "common/bytes.h"
#include "common/clock.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

int dt_find_program(const char *name, char *out, size_t size)
{
    if (strchr(name, '/')) {
        snprintf(out, size, "%s", name);
        return access(out, X_OK) == 0 ? 0 : -1;
    }
    const char *path = getenv("PATH");
    for (const char *folder = path ? path : ""; *folder;) {
        size_t length = strcspn(folder, ":");
        /* an empty entry of PATH is the current folder */
        snprintf(out, size, "%.*s/%s", length ? (int)length : 1, length ? folder : ".", name);
        if (access(out, X_OK) == 0) return 0;
        folder += length + (folder[length] == ':');
    }
    return -1;
}

/* Everything the child writes until every writer has closed the pipe, or
** until `deadline` (monotonic seconds; 0: none) passes: the first
** DT_CHILD_OUTPUT_MAX bytes kept, the rest dropped. 1 at the deadline. */
static int read_output(int fd, double deadline, dt_bytes *kept, bool *cut)
{
    unsigned char chunk[4096];
    for (;;) {
        if (deadline > 0) {
            double left = deadline - dt_monotonic_seconds();
            if (left <= 0) return 1;
            struct pollfd p = {.fd = fd, .events = POLLIN};
            int ready = poll(&p, 1, (int)ceil(left * 1000.0));
            if (ready < 0 && errno == EINTR) continue;
            if (ready < 0) return -1;
            if (ready == 0) return 1;
        }
        ssize_t n = read(fd, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return n == 0 ? 0 : -1;
        size_t room = DT_CHILD_OUTPUT_MAX - kept->size;
        size_t take = (size_t)n < room ? (size_t)n : room;
        if (take < (size_t)n) *cut = true;
        if (take && dt_bytes_append(kept, chunk, take)) return -1;
    }
}

/* Whether the child ended by `deadline` (monotonic seconds): 1 ended (its
** status in *status), 0 not yet, -1 error. */
static int ended_by(pid_t child, double deadline, int *status)
{
    for (;;) {
        pid_t ended = waitpid(child, status, WNOHANG);
        if (ended == child) return 1;
        if (ended < 0 && errno != EINTR) return -1;
        if (dt_monotonic_seconds() >= deadline) return 0;
        nanosleep(&(struct timespec){.tv_nsec = 20 * 1000 * 1000}, NULL);
    }
}

/* The child's end: waited for, or at the deadline (0: none) told to end
** and, DT_CHILD_GRACE seconds later, made to. A child stopped so may leave
** a grandchild holding the pipe; the pipe is no longer read by then, so it
** cannot hold the caller. */
static int wait_for(pid_t child, double deadline, bool *timed_out, int *status)
{
    if (deadline > 0) {
        int ended = ended_by(child, deadline, status);
        if (ended != 0) return ended < 0 ? -1 : 0;
        *timed_out = true;
        kill(child, SIGTERM);
        ended = ended_by(child, dt_monotonic_seconds() + DT_CHILD_GRACE, status);
        if (ended != 0) return ended < 0 ? -1 : 0;
        kill(child, SIGKILL);
    }
    while (waitpid(child, status, 0) < 0)
        if (errno != EINTR) return -1;
    return 0;
}

int dt_child_run(char *const argv[], double time_limit, dt_child_result *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    int pipe_fds[2];
    if (pipe2(pipe_fds, O_CLOEXEC))
        return dt_fail(err, DT_ERR_IO, "%s: cannot make a pipe for its output: %s", argv[0], strerror(errno));
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
    fflush(NULL);  /* nothing buffered here is written twice or out of order */
    pid_t child;
    int spawned = posix_spawn(&child, argv[0], &actions, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    close(pipe_fds[1]);
    if (spawned) {
        close(pipe_fds[0]);
        return dt_fail(err, DT_ERR_IO, "%s: cannot start it: %s", argv[0], strerror(spawned));
    }
    dt_bytes kept = {0};
    double deadline = time_limit > 0 ? dt_monotonic_seconds() + time_limit : 0;
    int read_rc = read_output(pipe_fds[0], deadline, &kept, &out->output_cut);
    close(pipe_fds[0]);
    int status;
    if (wait_for(child, deadline, &out->timed_out, &status)) {
        dt_bytes_free(&kept);
        return dt_fail(err, DT_ERR_INTERNAL, "%s: cannot wait for it: %s", argv[0], strerror(errno));
    }
    if (read_rc < 0 || dt_bytes_append(&kept, "", 1)) {
        dt_bytes_free(&kept);
        return dt_fail(err, DT_ERR_INTERNAL, "%s: cannot read its output", argv[0]);
    }
    out->output = (char *)kept.data;
    out->signalled = WIFSIGNALED(status);
    out->signal = out->signalled ? WTERMSIG(status) : 0;
    out->exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 0;
    return 0;
}

void dt_child_result_free(dt_child_result *result)
{
    free(result->output);
    result->output = NULL;
}
