/*
** The contacts of a force evaluation (engine/contact_forces.c, the VTK
** contact network's forces) against the step that evaluated them: on a
** squeezed falling bed (every sphere starts with contacts, the floor and
** side walls too), for Hertz-Mindlin and EEPA, with and without rolling
** resistance, the edem and liggghts conventions, velocity Verlet and
** symplectic Euler, one and several threads:
**   - each particle's force array is, to the bit, m g plus the kept
**     contacts' forces added in list order (pairs, then walls): the
**     canonical order, so the kept forces are the ones the kernels added;
**   - the kept contacts are exactly the contacts live after the step;
**   - a world stepped with the contacts kept has the state hash of one
**     stepped without, at every step: the pass changes nothing, EEPA's
**     history included;
**   - at step 0 velocity Verlet's initial evaluation is reproduced (its
**     contacts all new), and the Euler integrators have none.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "trace/canonical.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Particles whose force array differs from m g plus their contacts in list
** order; *live: the contacts the lists hold as touching. */
static int wrong_sums(const dt_world *w, const dt_contact_forces *c, int *live)
{
    const dt_particles *p = &w->particles;
    int n = p->count;
    double *s = malloc(sizeof(double) * 3 * (size_t)n);
    for (int k = 0; k < n; k++)
        for (int d = 0; d < 3; d++) s[3 * k + d] = p->mass[k] * w->gravity[d];
    for (int k = 0; k < c->count; k++) {
        const dt_contact_force *f = &c->contact[k];
        for (int d = 0; d < 3; d++) {
            s[3 * f->i + d] += f->force[d];
            if (!f->wall) s[3 * f->j + d] += -f->force[d];
        }
    }
    int wrong = 0;
    for (int k = 0; k < n; k++)
        wrong += memcmp(&s[3 * k], (double[3]){p->fx[k], p->fy[k], p->fz[k]}, sizeof(double) * 3) != 0;
    free(s);
    *live = 0;
    for (int k = 0; k < w->pp.count; k++) *live += w->pp.touching[k];
    for (int k = 0; k < w->pw.count; k++) *live += w->pw.touching[k];
    return wrong;
}

typedef struct bed_case {
    const char *label;
    dt_model_kind model;
    bool rolling;
    dt_convention convention;
    dt_integrator_kind integrator;
    int threads;
} bed_case;

static void check_case(const bed_case *t)
{
    dt_scene scene;
    falling_bed(&scene, 600, t->model, t->rolling, 5);
    for (int k = 0; k < scene.particle_count; k++)
        for (int c = 0; c < 3; c++) scene.particles[k].position[c] *= 0.9;
    scene.convention = t->convention;
    scene.integrator = t->integrator;
    dt_run_options options = {.threads = t->threads};
    dt_error err;
    dt_world *plain = dt_world_create(&scene, &options, &err), *kept = dt_world_create(&scene, &options, &err);
    CHECK_MSG(plain && kept, "%s", err.message);
    dt_contact_forces c = {0};
    CHECK_MSG(dt_world_initial_contacts(kept, &c, &err) == 0, "%s", err.message);
    int live, wrong = wrong_sums(kept, &c, &live);
    if (t->integrator == DT_INTEGRATOR_VELOCITY_VERLET) {
        CHECK_MSG(c.count > 0 && c.count == live && wrong == 0,
                  "%s, step 0: %d contacts kept, %d live, %d particles' sums differ", t->label, c.count, live, wrong);
    } else {
        CHECK_MSG(c.count == 0, "%s: %d contacts at step 0, before any force evaluation", t->label, c.count);
    }
    int initial = c.count, most = 0, walls = 0;
    const int steps = 150;
    for (int s = 1; s <= steps; s++) {
        CHECK_MSG(dt_world_step(plain, &err) == 0, "%s", err.message);
        CHECK_MSG(dt_world_step_with_contacts(kept, &c, &err) == 0, "%s", err.message);
        wrong = wrong_sums(kept, &c, &live);
        CHECK_MSG(wrong == 0 && c.count == live, "%s, step %d: %d particles' sums differ from their force arrays; "
                  "%d contacts kept, %d live", t->label, s, wrong, c.count, live);
        dt_state_hash a, b;
        CHECK(dt_state_hash_compute(plain, &a) == 0 && dt_state_hash_compute(kept, &b) == 0);
        CHECK_MSG(a.state == b.state, "%s, step %d: keeping the contacts changed the state", t->label, s);
        if (c.count > most) most = c.count, walls = c.count - c.pair_count;
    }
    dt_test_report("%s: %d contacts at step 0, up to %d (%d on walls) over %d steps, every force array their "
                   "sum, states unchanged", t->label, initial, most, walls, steps);
    dt_contact_forces_free(&c);
    dt_world_destroy(plain);
    dt_world_destroy(kept);
    dt_scene_free(&scene);
}

static void hertz_verlet(void)
{
    check_case(&(bed_case){"Hertz-Mindlin, edem, velocity Verlet, 1 thread", DT_MODEL_HERTZ_MINDLIN, false,
                           DT_CONVENTION_EDEM, DT_INTEGRATOR_VELOCITY_VERLET, 1});
}

static void hertz_rolling_liggghts_threads(void)
{
    check_case(&(bed_case){"Hertz-Mindlin + rolling, liggghts, velocity Verlet, 3 threads", DT_MODEL_HERTZ_MINDLIN,
                           true, DT_CONVENTION_LIGGGHTS, DT_INTEGRATOR_VELOCITY_VERLET, 3});
}

static void eepa_symplectic_euler(void)
{
    check_case(&(bed_case){"EEPA, edem, symplectic Euler, 2 threads", DT_MODEL_EEPA, false, DT_CONVENTION_EDEM,
                           DT_INTEGRATOR_SYMPLECTIC_EULER, 2});
}

static void eepa_rolling_verlet(void)
{
    check_case(&(bed_case){"EEPA + rolling, pfc, velocity Verlet, 1 thread", DT_MODEL_EEPA, true,
                           DT_CONVENTION_PFC, DT_INTEGRATOR_VELOCITY_VERLET, 1});
}

static void initial_contacts_need_step_zero(void)
{
    dt_scene scene;
    collision_setup s = collision_defaults();
    collision_scene(&scene, &s);
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w != NULL, "%s", err.message);
    CHECK(dt_world_step(w, &err) == 0);
    dt_contact_forces c = {0};
    CHECK(dt_world_initial_contacts(w, &c, &err) == -1 && err.code == DT_ERR_INPUT);
    CHECK_MSG(strcmp(err.message, "the contacts of the initial force evaluation: the world is at step 1; expected "
                     "step 0") == 0, "%s", err.message);
    dt_contact_forces_free(&c);
    dt_world_destroy(w);
    dt_scene_free(&scene);
}

DT_TESTS(DT_TEST(hertz_verlet), DT_TEST(hertz_rolling_liggghts_threads), DT_TEST(eepa_symplectic_euler),
         DT_TEST(eepa_rolling_verlet), DT_TEST(initial_contacts_need_step_zero))
