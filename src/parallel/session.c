/*
** The ranks of an MPI run and their protocol (parallel.h).
**
** Rank 0 runs the command as a serial run would: it loads the scene,
** builds or restores the whole world, writes the trace. At its first step
** it broadcasts the scene's canonical text and the whole state (the bytes
** of an uncompressed snapshot), so that every rank starts from the same
** bits whether the run starts at step 0 or resumes from a snapshot taken
** on any number of ranks; each rank then takes its part (domain.c). Every
** step is one broadcast command ("step", with what the run loop needs of
** it: DT_STEP_NEEDS_*), the step on every rank, a status reduction (a rank
** that failed stops the run on all of them, and rank 0 names it), the
** statistics summed, and then what the step needs: the whole state
** gathered into rank 0's world, whose outputs then read it as they read a
** serial world; or only the state hash, computed where the state is
** (block_hash.h); or nothing. Rank 0's world carries its step, walls and
** statistics at every step, and says when its particles are an earlier
** step's (world_impl.h, state_elsewhere).
*/
#include "parallel/parallel.h"

#include "engine/world_impl.h"
#include "integrators/integrator.h"
#include "parallel/block_hash.h"
#include "parallel/domain.h"
#include "trace/snapshot.h"

#include <mpi.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum command { COMMAND_QUIT, COMMAND_RUN, COMMAND_STEP, COMMAND_LAST_STEP, COMMAND_END };

static bool active;
static int rank, size;

bool dt_parallel_built(void) { return true; }
bool dt_parallel_active(void) { return active; }
int dt_parallel_rank(void) { return rank; }
int dt_parallel_size(void) { return size; }

/* mpirun ends the job with SIGTERM when a rank dies: rank 0 says what that
** leaves (async-signal-safe: write and _exit only). The trace's last
** transaction is lost; its last committed snapshot is there to resume. */
static void terminated(int number)
{
    static const char message[] =
        "demtrace: rank 0: the run was ended by SIGTERM (mpirun ends the job when a rank dies or is killed); "
        "the trace keeps every committed row and its last snapshot: continue it with "
        "mpirun -np N demtrace resume TRACE (any N)\n";
    ssize_t ignored = write(2, message, sizeof message - 1);
    (void)ignored;
    _exit(128 + number);
}

int dt_parallel_init(int *argc, char ***argv, dt_error *err)
{
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_RANK")) return 0;
    int provided;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: MPI_Init failed");
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    /* errors end the job with MPI's message rather than hang a rank */
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_ARE_FATAL);
    if (rank == 0) signal(SIGTERM, terminated);
    active = true;
    return 0;
}

/* A command and, for a step, what the run loop needs of it. */
static void broadcast_command(int command, unsigned needs)
{
    int words[2] = {command, (int)needs};
    MPI_Bcast(words, 2, MPI_INT, 0, MPI_COMM_WORLD);
}

void dt_parallel_finish(void)
{
    if (!active) return;
    if (rank == 0) broadcast_command(COMMAND_QUIT, 0);
    MPI_Finalize();
    active = false;
}

/* One rank's part of a run. */
typedef struct part {
    dt_scene scene;          /* a follower's copy of rank 0's */
    bool own_scene;
    dt_world *local;
    dt_domain domain;
    dt_hash_plan hash;
    bool started;
} part;

/* What rank 0 sends when a run starts. */
typedef struct run_header {
    int64_t text_size, source_size, snapshot_size;
    int32_t threads, nondeterministic;
    uint64_t eval_step;
} run_header;

static void free_part(part *p)
{
    if (p->started) dt_domain_free(&p->domain);
    dt_hash_plan_free(&p->hash);
    dt_world_destroy(p->local);
    if (p->own_scene) dt_scene_free(&p->scene);
    memset(p, 0, sizeof *p);
}

/* Every rank: a world of the scene at the broadcast state, then its part. */
static int start_part(part *p, const dt_scene *scene, const dt_run_options *options, const void *snapshot,
                      size_t snapshot_size, uint64_t eval_step, dt_error *err)
{
    p->local = dt_world_create(scene, options, err);
    if (!p->local) return -1;
    if (dt_world_restore_raw_snapshot(p->local, snapshot, snapshot_size, err)) return -1;
    dt_world_stats restored = p->local->stats;
    if (dt_domain_start(&p->domain, MPI_COMM_WORLD, p->local, eval_step, err)) return -1;
    /* the partition's lists are no build of the run, and the counts so
    ** far (the snapshot's) are rank 0's alone: the others count from 0,
    ** so that the sums add what the run adds (sum_statistics) */
    p->local->stats = rank == 0 ? restored : (dt_world_stats){0};
    p->started = true;
    return 0;
}

/* After a step on every rank: the lowest rank that failed, or -1; rank 0
** gets its message. */
static int failed_rank(int rc, dt_error *err)
{
    /* a follower that failed sends its message; rank 0 words it */
    int mine[2] = {rc ? 1 : 0, rank}, worst[2];
    MPI_Allreduce(mine, worst, 1, MPI_2INT, MPI_MAXLOC, MPI_COMM_WORLD);
    if (!worst[0]) return -1;
    /* MAXLOC keeps the lowest rank among equal values */
    if (worst[1] != 0) {
        char message[sizeof err->message];
        if (rank == worst[1]) MPI_Send(err->message, (int)sizeof message, MPI_CHAR, 0, 1, MPI_COMM_WORLD);
        if (rank == 0) {
            MPI_Recv(message, (int)sizeof message, MPI_CHAR, worst[1], 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            message[sizeof message - 1] = '\0';
            dt_fail(err, DT_ERR_NUMERIC, "rank %d of %d: %s", worst[1], size, message);
        }
    }
    return worst[1];
}

/* The ranks' volumes, summed, as one line (rank 0). What rank 0 receives
** for the outputs: the whole state after the steps that read it; after
** the others that are hashed, the digests and the pieces of the cut blocks
** it holds. */
static void volume_line(const dt_domain *d, char *line, size_t room)
{
    const dt_domain_volume *v = &d->volume;
    uint64_t mine[8] = {v->ghosts_sent, v->migrated, v->borders, v->exchange_bytes, v->gather_bytes,
                        v->digest_bytes + v->piece_bytes_to_0, v->piece_bytes, v->whole_blocks};
    uint64_t sum[8];
    MPI_Reduce(mine, sum, 8, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    if (rank != 0) return;
    /* rank 0's counts of what every rank does as often */
    double steps = v->steps ? (double)v->steps : 1.0, exchanges = v->exchanges ? (double)v->exchanges : 1.0;
    double gathers = v->gathers ? (double)v->gathers : 1.0, hashes = v->hashes ? (double)v->hashes : 1.0;
    int blocks = dt_hash_block_count(d->capacity);
    snprintf(line, room,
             "%d ranks, slabs along x: per step %.1f ghosts refreshed (%.1f kB); %llu exchanges (one every %.1f "
             "steps) moving %.1f particles to new owners and %.1f into halos each (%.1f kB with their contacts); "
             "%.1f kB a step gathered to rank 0 for the outputs: the whole state after %llu steps (%.1f kB each); "
             "after %llu hashed on the ranks, the digests and the cut blocks' pieces it holds (%.2f kB each); "
             "%.1f of the %d hash blocks cut by a rank boundary, %.1f kB of their pieces a hashed step to their holders",
             size, (double)sum[0] / steps, (double)sum[0] * 9 * 8 / steps / 1e3, (unsigned long long)v->exchanges,
             steps / exchanges, (double)sum[1] / exchanges, (double)sum[2] / exchanges,
             (double)sum[3] / exchanges / 1e3, (double)(sum[4] + sum[5]) / steps / 1e3,
             (unsigned long long)v->gathers, (double)sum[4] / gathers / 1e3, (unsigned long long)v->hashes,
             (double)sum[5] / hashes / 1e3, blocks - (double)sum[7] / hashes, blocks, (double)sum[6] / hashes / 1e3);
}

/* The statistics of the ranks into rank 0's world (NULL elsewhere), at
** every step: three integers, which the trace's end reads whichever step
** the run ends on. Every rank rebuilds its lists at every build (the
** decision is global), so the builds are rank 0's; each contact's clamps
** and slides count on the owner of its particle i alone (world_impl.h,
** counted), so their sums are the serial run's. */
static void sum_statistics(const part *p, dt_world *whole)
{
    const dt_world_stats *s = &p->local->stats;
    uint64_t mine[3] = {rank == 0 ? s->neighbour_builds : 0, s->normal_clamps, s->coulomb_slides};
    uint64_t summed[3] = {0, 0, 0};
    MPI_Reduce(mine, summed, 3, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
    if (whole) whole->stats = (dt_world_stats){summed[0], summed[1], summed[2]};
}

/* Rank 0's world after a step whose needs were met: its step, walls and
** gravity from rank 0's part (every rank has them), and whether its
** particles and contacts are this step's or stayed on the ranks, with
** the hash the ranks computed of them. */
static void follow_part(dt_world *whole, const dt_world *local, unsigned needs, const dt_state_hash *hash)
{
    whole->step = local->step;
    for (int k = 0; k < whole->wall_count; k++) {
        memcpy(whole->walls[k].point, local->walls[k].point, sizeof whole->walls[k].point);
        memcpy(whole->walls[k].velocity, local->walls[k].velocity, sizeof whole->walls[k].velocity);
    }
    memcpy(whole->gravity, local->gravity, sizeof whole->gravity);
    whole->state_elsewhere = !(needs & DT_STEP_NEEDS_STATE);
    whole->has_remote_hash = whole->state_elsewhere && (needs & DT_STEP_NEEDS_HASH);
    if (!whole->has_remote_hash) return;
    whole->remote_hash = (dt_remote_hash){.step = hash->step, .state = hash->state};
    memcpy(whole->remote_hash.group, hash->group, sizeof hash->group);
}

/* One step on every rank, then what it needs (DT_STEP_NEEDS_*) into rank
** 0's world (`whole`, NULL on the other ranks). 0 when all went well; -1
** with err otherwise: on rank 0 naming the rank that failed, on a
** follower (*own set) its own failure. */
static int step_part(part *p, dt_world *whole, unsigned needs, bool last, char *volume, size_t room, bool *own,
                     dt_error *err)
{
    int rc = dt_world_step(p->local, err);
    *own = rc != 0;
    if (failed_rank(rc, err) >= 0) return -1;
    sum_statistics(p, whole);
    dt_state_hash hash = {0};
    if (needs & DT_STEP_NEEDS_STATE) rc = dt_domain_gather(&p->domain, whole, err);
    else if (needs & DT_STEP_NEEDS_HASH) rc = dt_domain_hash(&p->domain, &p->hash, &hash, err);
    *own = rc != 0;
    /* a collective: every rank calls it, whatever the step's outcome */
    if (last) volume_line(&p->domain, volume, room);
    if (rc || !whole) return rc;
    follow_part(whole, p->local, needs, &hash);
    return 0;
}

int dt_parallel_follow(void)
{
    part p = {0};
    for (;;) {
        int words[2];
        MPI_Bcast(words, 2, MPI_INT, 0, MPI_COMM_WORLD);
        int command = words[0];
        unsigned needs = (unsigned)words[1];
        dt_error err = {0};
        char volume[1];
        switch (command) {
        case COMMAND_QUIT:
            free_part(&p);
            return 0;
        case COMMAND_RUN: {
            run_header h;
            MPI_Bcast(&h, (int)sizeof h, MPI_BYTE, 0, MPI_COMM_WORLD);
            char *text = malloc((size_t)h.text_size + 1), *source = malloc((size_t)h.source_size + 1);
            unsigned char *snapshot = malloc((size_t)h.snapshot_size + 1);
            if (!text || !source || !snapshot) {
                fprintf(stderr, "demtrace: rank %d: out of memory for the run's state\n", rank);
                MPI_Abort(MPI_COMM_WORLD, 2);
            }
            MPI_Bcast(text, (int)h.text_size, MPI_CHAR, 0, MPI_COMM_WORLD);
            MPI_Bcast(source, (int)h.source_size, MPI_CHAR, 0, MPI_COMM_WORLD);
            MPI_Bcast(snapshot, (int)h.snapshot_size, MPI_BYTE, 0, MPI_COMM_WORLD);
            text[h.text_size] = source[h.source_size] = '\0';
            dt_scene_init(&p.scene);
            p.own_scene = true;
            dt_run_options options = {.threads = h.threads, .nondeterministic = h.nondeterministic != 0};
            int rc = dt_scene_load_text(text, source[0] ? source : "scene", NULL, 0, NULL, &p.scene, &err);
            if (rc == 0) rc = start_part(&p, &p.scene, &options, snapshot, (size_t)h.snapshot_size, h.eval_step, &err);
            free(text);
            free(source);
            free(snapshot);
            if (rc) {
                /* the others wait in a collective of the domain's start: nothing to resume from here */
                fprintf(stderr, "demtrace: rank %d: %s\n", rank, err.message);
                MPI_Abort(MPI_COMM_WORLD, 2);
            }
            break;
        }
        case COMMAND_STEP:
        case COMMAND_LAST_STEP: {
            bool own = false;
            if (step_part(&p, NULL, needs, command == COMMAND_LAST_STEP, volume, sizeof volume, &own, &err) && own)
                fprintf(stderr, "demtrace: rank %d: %s\n", rank, err.message);
            break;
        }
        case COMMAND_END:
            free_part(&p);
            break;
        default:
            fprintf(stderr, "demtrace: rank %d: unknown command %d from rank 0\n", rank, command);
            MPI_Abort(MPI_COMM_WORLD, 2);
        }
    }
}

struct dt_parallel_run {
    const dt_output *out;
    uint64_t stop_after_step, last_step;
    bool quiet;
    part part;
};

dt_parallel_run *dt_parallel_run_new(const dt_output *out, uint64_t stop_after_step, bool quiet)
{
    dt_parallel_run *run = calloc(1, sizeof *run);
    if (!run) return NULL;
    run->out = out;
    run->stop_after_step = stop_after_step;
    run->quiet = quiet;
    return run;
}

/* Rank 0 at the run's first step: the scene and the whole state to every
** rank, and its own part. */
static int start_run(dt_parallel_run *run, dt_world *whole, dt_error *err)
{
    const dt_scene *scene = dt_world_scene(whole);
    run->last_step = dt_scene_step_count(scene);
    if (run->stop_after_step && run->stop_after_step < run->last_step) run->last_step = run->stop_after_step;
    dt_snapshot_buffers buffers = {0};
    if (dt_snapshot_encode(whole, &buffers, err)) {
        dt_snapshot_buffers_free(&buffers);
        return -1;
    }
    /* the step of the last force evaluation, as a restore computes it */
    uint64_t eval_step = whole->integrator->forces_after_drift ? whole->step
                         : (whole->step > 0 ? whole->step - 1 : 0);
    if (!scene->canonical_text)
        return dt_fail(err, DT_ERR_INPUT, "MPI: the scene was built in code and has no canonical text to "
                       "send to the other ranks; expected a scene file");
    const char *text = scene->canonical_text;
    run_header h = {.text_size = (int64_t)strlen(text), .source_size = (int64_t)strlen(scene->source_path),
                    .snapshot_size = (int64_t)buffers.raw.size, .threads = whole->options.threads,
                    .nondeterministic = whole->options.nondeterministic, .eval_step = eval_step};
    broadcast_command(COMMAND_RUN, 0);
    MPI_Bcast(&h, (int)sizeof h, MPI_BYTE, 0, MPI_COMM_WORLD);
    MPI_Bcast((void *)text, (int)h.text_size, MPI_CHAR, 0, MPI_COMM_WORLD);
    MPI_Bcast((void *)scene->source_path, (int)h.source_size, MPI_CHAR, 0, MPI_COMM_WORLD);
    MPI_Bcast(buffers.raw.data, (int)h.snapshot_size, MPI_BYTE, 0, MPI_COMM_WORLD);
    /* rank 0's part from the same canonical text as the followers': a
    ** scene loaded from its file numbers the materials in the file's
    ** order, from its canonical text in sorted order, and the ranks send
    ** particles with their material index */
    dt_scene_init(&run->part.scene);
    run->part.own_scene = true;
    int rc = dt_scene_load_text(text, scene->source_path[0] ? scene->source_path : "scene", NULL, 0, NULL,
                                &run->part.scene, err);
    if (rc == 0)
        rc = start_part(&run->part, &run->part.scene, &whole->options, buffers.raw.data, buffers.raw.size,
                        eval_step, err);
    dt_snapshot_buffers_free(&buffers);
    if (rc) {
        fprintf(stderr, "demtrace: rank 0: %s\n", err->message);
        MPI_Abort(MPI_COMM_WORLD, 2);
    }
    if (run->out && run->out->event) {
        char message[256];
        snprintf(message, sizeof message, "%d MPI ranks x %d threads, slab decomposition along x; the state "
                 "hashed on the ranks, gathered to rank 0 only after the steps whose outputs read it", size,
                 whole->options.threads);
        if (run->out->event(run->out->self, whole, "parallel", message, err)) return -1;
    }
    return 0;
}

int dt_parallel_step(void *context, dt_world *world, unsigned needs, dt_error *err)
{
    dt_parallel_run *run = context;
    if (!run->part.started && start_run(run, world, err)) return -1;
    bool last = world->step + 1 >= run->last_step;
    broadcast_command(last ? COMMAND_LAST_STEP : COMMAND_STEP, needs);
    char volume[1024] = "";
    bool own;
    if (step_part(&run->part, world, needs, last, volume, sizeof volume, &own, err)) return -1;
    if (last && volume[0]) {
        /* an event (which the summary prints too), or a line of its own */
        if (run->out && run->out->event)
            return run->out->event(run->out->self, world, "parallel_volume", volume, err);
        if (!run->quiet) fprintf(stderr, "demtrace: MPI: %s\n", volume);
    }
    return 0;
}

void dt_parallel_run_end(dt_parallel_run *run)
{
    if (!run) return;
    if (run->part.started) broadcast_command(COMMAND_END, 0);
    free_part(&run->part);
    free(run);
}
