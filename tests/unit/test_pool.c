/*
** The worker pool when the system refuses threads: the world reports it as
** an error, with no thread left running, instead of aborting the process.
** The refusal is real: the child process caps its address space below the
** stacks that DT_MAX_THREADS threads need.
*/
#include "common/pool.h"
#include "fixtures.h"
#include "harness.h"

#include <dirent.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

static long threads_running(void)
{
    DIR *tasks = opendir("/proc/self/task");
    if (!tasks) return -1;
    long count = 0;
    for (struct dirent *e; (e = readdir(tasks));)
        if (e->d_name[0] != '.') count++;
    closedir(tasks);
    return count;
}

/* The address space in use now plus `extra` bytes as the process's cap. */
static int cap_address_space(size_t extra)
{
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long pages = 0;
    if (!f || fscanf(f, "%lu", &pages) != 1) return -1;
    fclose(f);
    struct rlimit cap = {.rlim_cur = pages * (size_t)sysconf(_SC_PAGESIZE) + extra, .rlim_max = RLIM_INFINITY};
    return setrlimit(RLIMIT_AS, &cap);
}

/* In the child: what it saw, as one line into `out`. */
static void refuse_in_child(int out)
{
    dt_scene scene;
    collision_setup setup = collision_defaults();
    collision_scene(&scene, &setup);
    char line[1200];
    if (cap_address_space(64u << 20)) {
        snprintf(line, sizeof line, "cannot cap the address space");
    } else {
        dt_pool *pool = dt_pool_create(DT_MAX_THREADS);
        long after_pool = threads_running();
        dt_run_options options = {.threads = DT_MAX_THREADS};
        dt_error err = {0};
        dt_world *w = dt_world_create(&scene, &options, &err);
        snprintf(line, sizeof line, "pool %s, %ld threads after it; world %s, code %d: %s", pool ? "made" : "NULL",
                 after_pool, w ? "made" : "NULL", (int)err.code, err.message);
        dt_world_destroy(w);
        dt_pool_destroy(pool);
    }
    if (write(out, line, strlen(line)) < 0) _exit(3);
    _exit(0);
}

static void refused_threads_are_an_error(void)
{
#if defined(__SANITIZE_ADDRESS__)
    /* ASan's allocator and thread bookkeeping cannot run under the cap */
    dt_test_report("skipped under AddressSanitizer");
    return;
#endif
    int link[2];
    CHECK(pipe(link) == 0);
    pid_t child = fork();
    CHECK(child >= 0);
    if (child == 0) {
        close(link[0]);
        refuse_in_child(link[1]);
    }
    close(link[1]);
    char seen[1200] = "";
    ssize_t got = read(link[0], seen, sizeof seen - 1);
    close(link[0]);
    if (got > 0) seen[got] = '\0';
    int status = 0;
    CHECK(waitpid(child, &status, 0) == child);
    CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0, "the child ended with status %d (signal %d)", status,
              WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    CHECK_STR(seen, "pool NULL, 1 threads after it; world NULL, code 7: cannot start 1024 worker threads: the "
                    "system refused a thread or the memory for them");
}

/* Parts are claimed by whichever thread comes first (common/pool.c): over
** many short tasks, with more threads than this machine's cores so that
** workers are preempted and wake late, every part must run exactly once
** per task and never after its task returned. */
typedef struct claim_count {
    int parts;
    unsigned task;
    unsigned ran[8];     /* per part: the tasks it ran in */
    unsigned wrong;      /* a part that ran for another task than the current */
    unsigned by_worker_thread;
    int (*caller_is)(pthread_t);
} claim_count;

static pthread_t the_caller;
static int is_the_caller(pthread_t t) { return pthread_equal(t, the_caller); }

static void count_part(void *context, int part, int parts)
{
    claim_count *c = context;
    if (parts != c->parts) __atomic_fetch_add(&c->wrong, 1, __ATOMIC_RELAXED);
    if (__atomic_load_n(&c->ran[part], __ATOMIC_RELAXED) != c->task) __atomic_fetch_add(&c->wrong, 1, __ATOMIC_RELAXED);
    __atomic_store_n(&c->ran[part], c->task + 1, __ATOMIC_RELAXED);
    __atomic_fetch_add(&c->by_worker_thread, !c->caller_is(pthread_self()), __ATOMIC_RELAXED);
    for (volatile int spin = 0; spin < 3000; spin++) {  /* a part long enough for workers to take some */
    }
}

static void every_part_runs_once_per_task(void)
{
    const int sizes[] = {2, 3, 8};
    for (int s = 0; s < 3; s++) {
        dt_pool *pool = dt_pool_create(sizes[s]);
        CHECK(pool != NULL);
        the_caller = pthread_self();
        claim_count c = {.parts = sizes[s], .caller_is = is_the_caller};
        for (c.task = 0; c.task < 20000; c.task++) dt_pool_run(pool, count_part, &c);
        for (int p = 0; p < sizes[s]; p++) CHECK_MSG(c.ran[p] == 20000, "part %d of %d ran %u times", p, sizes[s], c.ran[p]);
        CHECK_MSG(c.wrong == 0, "%u parts ran out of their task (pool of %d)", c.wrong, sizes[s]);
        dt_test_report("pool of %d: %u of %u parts run by a worker thread", sizes[s], c.by_worker_thread,
                       20000u * (unsigned)sizes[s]);
        dt_pool_destroy(pool);
    }
}

DT_TESTS(DT_TEST(refused_threads_are_an_error), DT_TEST(every_part_runs_once_per_task))
