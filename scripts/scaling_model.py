"""The scaling model of docs/scaling.md: the time of one deterministic,
traced step of a pellet bed of N particles on P nodes, from the rates and
volumes measured on this machine (docs/scaling.md, "Measured") and a
stated network. Prints the strong- and weak-scaling tables the page holds.

    /usr/bin/python3 scripts/scaling_model.py

Every constant below is either measured (and the page says where) or an
assumption the page states; change them here and re-run."""
import math

# measured on this machine (docs/scaling.md, "Measured")
T_PARTICLE_STEP = 1 / 5.0e6   # s per particle-step, one core, deterministic, untraced (settled bench bed)
DENSITY = 8.6e5               # pellets per m^3 of bed (14,080 in 0.5 x 0.2 x 0.164 m)
HALO = 0.0138                 # m: 1.0625 (2 R + skin), R = 5.5 mm, skin 2 mm
CONTACTS = 4.5                # live contacts per pellet (settled bed)
REBUILD_EVERY = 22            # steps between exchanges: the flowing bench bed, measured (the settled bed: 400)
ROW_BYTES = 176               # a particle in transit (domain.c)
RECORD_BYTES = 128            # a contact in transit: the canonical record with rolling (56) + its slots (72);
                              # a particle travels with the contacts it is particle i of, CONTACTS / 2
REFRESH_BYTES = 72            # a ghost's refresh: position, velocity, angular velocity
HASH_BLOCK = 1024             # DT_HASH_BLOCK
HASH_FRACTION = 0.12          # a hashed step's extra cost over an untraced one, one core (docs/performance.md)
STATE_BYTES = 72 + CONTACTS / 2 * 56   # canonical bytes hashed per particle: p, v, w and half its contacts
GATHER_EVERY = 20             # steps between gathers of the whole state to rank 0: the validity checks' default
                              # (validity.every), which KPI samples and snapshots at multiples of it add nothing to

# assumed (stated in docs/scaling.md)
CORES = 32                    # per node, one rank per node with 32 threads
THREAD_EFFICIENCY = 0.85      # of 32 threads on one node's share
NETWORKS = {"HDR InfiniBand": (2e-6, 12.5e9), "25 GbE": (15e-6, 3.0e9)}   # latency s, bandwidth B/s


def ghosts(n_local):
    """Ghosts of a cubic sub-domain of n_local particles (3-D bricks)."""
    side = (n_local / DENSITY) ** (1 / 3)
    return DENSITY * ((side + 2 * HALO) ** 3 - side ** 3)


def step_time(n, nodes, latency, bandwidth, stride=1, hash_block=HASH_BLOCK, gather_every=None):
    """Seconds per step, and its parts; the hash every `stride` steps, the
    whole state gathered to rank 0 every `gather_every` (None: never)."""
    local = n / nodes
    g = ghosts(local) if nodes > 1 else 0.0
    compute = (local + 0.5 * g) * T_PARTICLE_STEP / (CORES * THREAD_EFFICIENCY)
    neighbours = 26 if nodes > 2 else (1 if nodes == 2 else 0)
    refresh = neighbours * latency + g * REFRESH_BYTES / bandwidth
    exchange = (neighbours * latency + g * (ROW_BYTES + CONTACTS / 2 * RECORD_BYTES) / bandwidth) / REBUILD_EVERY
    collectives = 3 * latency * math.ceil(math.log2(nodes)) if nodes > 1 else 0.0
    if nodes == 1:
        hashing = HASH_FRACTION * local * T_PARTICLE_STEP / (CORES * THREAD_EFFICIENCY)
    else:
        # ids numbered in space (a Morton order at generation), so a node holds
        # whole blocks but those its boundary cuts; those blocks move to one of
        # their holders (half of their bytes), the digests go to rank 0
        side = (local / DENSITY) ** (1 / 3)
        block = (hash_block / DENSITY) ** (1 / 3)
        split = 1.0 - max(0.0, (side - 2 * block) / side) ** 3
        hashing = (HASH_FRACTION * local * T_PARTICLE_STEP / (CORES * THREAD_EFFICIENCY)
                   + 0.5 * split * local * STATE_BYTES / bandwidth + neighbours * latency
                   + latency * math.ceil(math.log2(nodes)) + 4 * 8 * (n / hash_block) / bandwidth)
    hashing /= stride
    # the whole state to rank 0 for the outputs that read it (validity
    # checks, KPI samples, snapshots): every particle's row and contacts
    gather = 0.0
    if gather_every and nodes > 1:
        gather = (latency * math.ceil(math.log2(nodes))
                  + n * (ROW_BYTES + CONTACTS / 2 * RECORD_BYTES) / bandwidth) / gather_every
    total = compute + refresh + exchange + collectives + hashing + gather
    return total, dict(compute=compute, refresh=refresh, exchange=exchange, collectives=collectives,
                       hashing=hashing, gather=gather, ghosts=g)


def table(title, cases, network, stride=1, hash_block=HASH_BLOCK, gather_every=None):
    latency, bandwidth = NETWORKS[network]
    gathers = f"the whole state to rank 0 every {gather_every} steps" if gather_every else "no gather"
    print(f"\n{title} ({network}: {latency * 1e6:g} us, {bandwidth / 1e9:g} GB/s; "
          f"distributed hash, blocks of {hash_block}, a hash every {stride} steps; {gathers})")
    print(f"  {'N':>8} {'nodes':>6} {'ghosts/node':>12} {'step ms':>9} {'compute':>8} {'comm':>8} "
          f"{'hash':>8} {'gather':>8} {'efficiency':>10}")
    for n, nodes in cases:
        t, parts = step_time(n, nodes, latency, bandwidth, stride, hash_block, gather_every)
        ideal = n * T_PARTICLE_STEP / (CORES * THREAD_EFFICIENCY) / nodes
        comm = parts["refresh"] + parts["exchange"] + parts["collectives"]
        print(f"  {n:8.0e} {nodes:6d} {parts['ghosts']:12.0f} {t * 1e3:9.3f} {parts['compute'] * 1e3:8.3f} "
              f"{comm * 1e3:8.3f} {parts['hashing'] * 1e3:8.3f} {parts['gather'] * 1e3:8.3f} {ideal / t:10.2f}")


def main():
    nodes = (1, 10, 100, 1000)
    for network in NETWORKS:
        for n in (1e6, 1e7, 1e8):
            table(f"strong scaling, N = {n:.0e}", [(n, p) for p in nodes], network)
        table("weak scaling, 10^5 particles per node", [(1e5 * p, p) for p in nodes], network)
        table("weak scaling, 10^6 particles per node", [(1e6 * p, p) for p in nodes if 1e6 * p <= 1e8], network)
    table("strong scaling, N = 1e+07, hash every 10 steps", [(1e7, p) for p in nodes], "HDR InfiniBand", stride=10)
    table("strong scaling, N = 1e+07, blocks of 64", [(1e7, p) for p in nodes], "HDR InfiniBand", hash_block=64)
    table("weak scaling, 10^6 particles per node, hash every 10 steps", [(1e6 * p, p) for p in nodes if p <= 100],
          "HDR InfiniBand", stride=10)
    table("strong scaling, N = 1e+07, as implemented (the validity checks read the whole state every 20 steps)",
          [(1e7, p) for p in nodes], "HDR InfiniBand", gather_every=GATHER_EVERY)
    table("strong scaling, N = 1e+07, as implemented, validity.every = 1000",
          [(1e7, p) for p in nodes], "HDR InfiniBand", gather_every=1000)


if __name__ == "__main__":
    main()
