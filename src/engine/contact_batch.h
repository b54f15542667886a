/*
** Contact batches: live contacts gathered into structure-of-arrays lanes so
** that their geometry and the contact law run as vector loops.
**
** forces.c gathers each live contact's inputs into the next lane (the
** particle pairs' raw inputs, or a wall contact's finished geometry), runs
** the loops below over the batch, and puts the lanes' results back: the
** history into the contacts, a particle pair's force and torques into the
** worker's results for the sums, a wall contact's into its slots. The loops are plain C over the lanes; the
** compiler vectorises them (SSE2, AVX2 or AVX-512, chosen at run time).
** Each lane computes exactly the scalar operations, in the written order,
** with no fused multiply-add and with correctly rounded square roots and
** divisions in every instruction set, so the bits do not depend on the
** vector width, on which lanes share a register or on the machine.
*/
#ifndef DT_ENGINE_CONTACT_BATCH_H
#define DT_ENGINE_CONTACT_BATCH_H

#include <stdint.h>

#include "engine/world_impl.h"

/* Lanes per batch. Measured on the settled bench bed (one thread): 64
** lanes are 5 % faster than 32 and 128 are 12 % faster; 256 gain nothing
** more. A worker's two batches of 128 (42 kB each) live in the level-2 cache. */
#define DT_BATCH_LANES 128

typedef struct dt_contact_batch {
    int count;
    int32_t contact[DT_BATCH_LANES];/* the contact's index in its list */
    int32_t params[DT_BATCH_LANES]; /* index into world->params */
    /* geometry (dt_contact_geometry by lane); a particle pair gathers its
    ** raw inputs into some of these and dt_batch_pair_geometry finishes them */
    double nx[DT_BATCH_LANES], ny[DT_BATCH_LANES], nz[DT_BATCH_LANES];  /* pair: x_j - x_i, m */
    double overlap[DT_BATCH_LANES], r_eff[DT_BATCH_LANES], m_eff[DT_BATCH_LANES];
    double arm_i[DT_BATCH_LANES], arm_j[DT_BATCH_LANES];  /* lever arms, m (walls: arm_j 0) */
    double vx[DT_BATCH_LANES], vy[DT_BATCH_LANES], vz[DT_BATCH_LANES];  /* pair: v_i - v_j */
    double wx[DT_BATCH_LANES], wy[DT_BATCH_LANES], wz[DT_BATCH_LANES];  /* pair: omega_i; wall: the bending rate */
    /* raw inputs of a particle pair only */
    double wjx[DT_BATCH_LANES], wjy[DT_BATCH_LANES], wjz[DT_BATCH_LANES];  /* omega_j */
    double ri[DT_BATCH_LANES], rj[DT_BATCH_LANES], mi[DT_BATCH_LANES], mj[DT_BATCH_LANES];
    /* history in, updated history out */
    double sx[DT_BATCH_LANES], sy[DT_BATCH_LANES], sz[DT_BATCH_LANES];  /* spring */
    double rx[DT_BATCH_LANES], ry[DT_BATCH_LANES], rz[DT_BATCH_LANES];  /* rolling moment */
    /* results: force on i, torques on i and j, the normal forces */
    double fx[DT_BATCH_LANES], fy[DT_BATCH_LANES], fz[DT_BATCH_LANES];
    double tix[DT_BATCH_LANES], tiy[DT_BATCH_LANES], tiz[DT_BATCH_LANES];
    double tjx[DT_BATCH_LANES], tjy[DT_BATCH_LANES], tjz[DT_BATCH_LANES];
    double fn_elastic[DT_BATCH_LANES], fn_total[DT_BATCH_LANES];
    /* 1 where the contact slides on its Coulomb limit or its normal force
    ** was clamped at 0, else 0 (doubles: a vector loop can select those) */
    double slides[DT_BATCH_LANES], clamps[DT_BATCH_LANES];
} dt_contact_batch;

/* A particle pair's geometry from its raw inputs, in every lane. */
void dt_batch_pair_geometry(dt_contact_batch *batch);

/* The contact law in every lane of a batch of at least one: results and
** updated history into the lanes; the EEPA history (list->eepa of the
** lane's contact) in place. */
typedef void (*dt_batch_law)(const dt_world *world, dt_contact_list *list, dt_contact_batch *batch);

/* The law for a world's convention rules and (eepa, rolling) combination. */
dt_batch_law dt_batch_law_for(const dt_world *world);

#endif
