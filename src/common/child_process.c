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

#include <errno.h>
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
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

/* Everything the child writes until every writer has closed the pipe: the
** first DT_CHILD_OUTPUT_MAX bytes kept, the rest dropped. */
static int read_output(int fd, dt_bytes *kept, bool *cut)
{
    unsigned char chunk[4096];
    for (;;) {
        ssize_t n = read(fd, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return n == 0 ? 0 : -1;
        size_t room = DT_CHILD_OUTPUT_MAX - kept->size;
        size_t take = (size_t)n < room ? (size_t)n : room;
        if (take < (size_t)n) *cut = true;
        if (take && dt_bytes_append(kept, chunk, take)) return -1;
    }
}

int dt_child_run(char *const argv[], dt_child_result *out, dt_error *err)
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
    int read_rc = read_output(pipe_fds[0], &kept, &out->output_cut);
    close(pipe_fds[0]);
    int status;
    while (waitpid(child, &status, 0) < 0)
        if (errno != EINTR) {
            dt_bytes_free(&kept);
            return dt_fail(err, DT_ERR_INTERNAL, "%s: cannot wait for it: %s", argv[0], strerror(errno));
        }
    if (read_rc || dt_bytes_append(&kept, "", 1)) {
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
