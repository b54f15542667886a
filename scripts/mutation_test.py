"""Mutation testing: does the unit suite fail when the physics is wrong?

Each mutation below is a small, plausible bug: one exact piece of the
source replaced by another. The harness copies the tracked tree once
(git archive of HEAD, plus the working tree's edits to tracked files), sets
up one build there, and for each mutation applies it, rebuilds (only what
changed), runs the unit suite (meson's suite "unit": the C tests and the
fuzz corpora, no golden trace), and restores the file. A mutation is killed
when the build or a unit test fails, and survives when every unit test
passes. Golden traces do not count: a golden compared bit for bit catches
anything, and by tolerances (another build) almost nothing of this size,
so the unit suite alone must catch each of these.

Run: bash scripts/mutation-test.sh [NAME ...]   (names: the first column)
Prints one line per mutation and closes with "N killed, M survived"; exits 1
if any survived or a mutation no longer applies to the source (it is
stale: the code it plants a bug in has changed). Run it before each physics
change; docs/testing.md lists what it found."""
import json
import os
import subprocess
import sys
import tempfile
import time

# name, file, the exact text (its first occurrence is replaced), its
# replacement, what the bug is.
MUTATIONS = [
    ("hertz-stiffness", "src/models/hertz_mindlin.h",
     "*k_n = 2.0 * pp->e_star * root;", "*k_n = 1.5 * pp->e_star * root;",
     "the tangent stiffness the damping uses is 3/2 E* sqrt(R* d), not 2 E* sqrt(R* d)"),
    ("hertz-force", "src/models/hertz_mindlin.h",
     "return (4.0 / 3.0) * pp->e_star * root * overlap;", "return (4.0 / 3.0) * pp->e_star * overlap * overlap;",
     "the Hertz force grows with d^2 instead of sqrt(R*) d^(3/2)"),
    ("mindlin-stiffness", "src/models/contact_law.h",
     "return (is_eepa ? pp->eepa_ksf : 1.0) * 8.0 * pp->g_star * root;",
     "return (is_eepa ? pp->eepa_ksf : 1.0) * 4.0 * pp->g_star * root;",
     "k_t = 4 G* sqrt(R* d) instead of 8 G* sqrt(R* d)"),
    ("sqrt-5-6-digit", "src/models/conventions.h",
     "#define SQRT_5_6 0.9128709291752769", "#define SQRT_5_6 0.9128709291752760",
     "sqrt(5/6) off in its 15th digit"),
    ("damping-ratio", "src/models/material.c",
     "return -log_e / sqrt(log_e * log_e + M_PI * M_PI);", "return -log_e / sqrt(log_e * log_e + M_PI);",
     "beta(e) with pi instead of pi^2"),
    ("approach-rate-sign", "src/models/contact_law.h",
     "double rate = dt_dot3(g->v_rel, g->n);", "double rate = -dt_dot3(g->v_rel, g->n);",
     "the viscous force pushes along the motion (the overlap rate's sign)"),
    ("clamp-always", "src/models/contact_law.h",
     "bool clamp = pp->clamp_normal && fn_total < 0.0;", "bool clamp = fn_total < 0.0;",
     "every pair clamps the total normal force, the option ignored"),
    ("eepa-f0-in-fmin", "src/models/eepa.h",
     "double f_surface = f0 - 1.5 * M_PI * pp->eepa_gamma * contact_radius;",
     "double f_surface = -1.5 * M_PI * pp->eepa_gamma * contact_radius;",
     "F_0 dropped from the EEPA F_min of the surface energy"),
    ("eepa-k2", "src/models/eepa.h",
     "double k2 = k1 / (1.0 - pp->eepa_lambda);", "double k2 = k1 / (1.0 + pp->eepa_lambda);",
     "the unloading stiffness k_2 = k_1 / (1 + lambda_p)"),
    ("eepa-reload", "src/models/eepa.h",
     "if (s->branch == DT_EEPA_ADHESION && overlap > s->delta_prev)",
     "if (s->branch == DT_EEPA_ADHESION && overlap < s->delta_prev)",
     "a new k_2 branch while unloading on the adhesion branch instead of on reloading"),
    ("eepa-ksf", "src/models/contact_law.h",
     "return (is_eepa ? pp->eepa_ksf : 1.0) * 8.0 * pp->g_star * root;",
     "return (is_eepa ? 1.0 : 1.0) * 8.0 * pp->g_star * root;",
     "EEPA's tangential stiffness factor ignored"),
    ("spring-sign", "src/models/tangential.h",
     "for (int c = 0; c < 3; c++) history[c] -= k_t * v_t[c] * dt;",
     "for (int c = 0; c < 3; c++) history[c] += k_t * v_t[c] * dt;",
     "the tangential spring grows along the slip"),
    ("spring-not-rotated", "src/models/tangential.h",
     "        dt_rotate_into_plane(history, n);\n", "",
     "the stored spring is not carried into the new tangent plane"),
    ("coulomb-without-fmin", "src/models/contact_law.h",
     "double coulomb = pp->friction * (out->fn_elastic - f_min);",
     "double coulomb = pp->friction * out->fn_elastic;",
     "the Coulomb limit without F_min (mu_s F_n^elastic for EEPA too)"),
    ("liggghts-slide-damped", "src/models/tangential.h",
     "f_t[c] = slides ? spring[c] * ratio : spring[c] + viscous[c];",
     "f_t[c] = slides ? spring[c] * ratio + viscous[c] : spring[c] + viscous[c];",
     "a sliding liggghts contact keeps its tangential damping"),
    ("rolling-not-rotated", "src/models/rolling_c.h",
     "moment[c] = rules->rotate_rolling ? rotated[c] : moment[c];",
     "moment[c] = rules->rotate_rolling ? moment[c] : rotated[c];",
     "the stored rolling moment is not rotated where it should be (and is where it should not)"),
    ("rolling-stiffness", "src/models/rolling_c.h",
     "double k_r = k_t * r_eff * r_eff;", "double k_r = k_t * r_eff;",
     "k_r = k_t R* instead of k_t R*^2"),
    ("rolling-limit-radius", "src/models/contact_law.h",
     "double limit = pp->rolling_friction * g->r_eff * basis;",
     "double limit = pp->rolling_friction * 2.0 * g->r_eff * basis;",
     "the rolling limit with R_i (2 R* for equal spheres) instead of R*"),
    ("rolling-limit-basis", "src/models/contact_law.h",
     "double basis = rules->limit_includes_damping ? fabs(out->fn_total)",
     "double basis = !rules->limit_includes_damping ? fabs(out->fn_total)",
     "the conventions' rolling limit bases swapped"),
    ("lever-arm", "src/engine/contact_batch.c",
     "double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;",
     "double arm_i = ri, arm_j = rj - 0.5 * overlap;",
     "particle i's lever arm R_i instead of R_i - d/2"),
    ("effective-radius", "src/engine/contact_batch.c",
     "b->r_eff[l] = ri * rj / sum;", "b->r_eff[l] = ri * rj / (ri + ri);",
     "R* = R_i R_j / (2 R_i): right for equal spheres only"),
    ("wall-velocity-sign", "src/engine/forces.c",
     "b->vx[l] = a->v[0] + arm * wi_n[0] - wall->velocity[0];",
     "b->vx[l] = a->v[0] + arm * wi_n[0] + wall->velocity[0];",
     "a moving wall's velocity enters the contact with the wrong sign (x)"),
    ("inertia", "src/models/material.c",
     "return 0.4 * mass * radius * radius;", "return 0.5 * mass * radius * radius;",
     "the moment of inertia of a cylinder, not of a sphere"),
    ("verlet-half-kick", "src/integrators/velocity_verlet.c",
     "dt_kick(p, begin, end, 0.5 * dt);\n    return dt_drift",
     "dt_kick(p, begin, end, dt);\n    return dt_drift",
     "velocity Verlet's first kick a whole step"),
    ("symplectic-kick", "src/integrators/symplectic_euler.c",
     "dt_kick(p, begin, end, dt);\n    return dt_drift",
     "dt_kick(p, begin, end, 0.5 * dt);\n    return dt_drift",
     "symplectic Euler kicks half a step"),
    ("hash-drops-contacts", "src/trace/canonical.c",
     "XXH3_64bits_update(&total, out->group, sizeof out->group);",
     "XXH3_64bits_update(&total, out->group, sizeof out->group - sizeof out->group[0]);",
     "the contacts group left out of the state hash"),
    ("hash-drops-step", "src/trace/canonical.c",
     "uint64_t step = world->step;", "uint64_t step = 0;",
     "the hashed header's step always 0"),
    ("snapshot-loses-spring", "src/trace/snapshot.c",
     "memcpy(&list->spring[3 * k], r, 3 * sizeof(double));",
     "memset(&list->spring[3 * k], 0, 3 * sizeof(double));",
     "a restored contact starts with no tangential spring"),
    ("snapshot-step", "src/trace/snapshot.c",
     "    world->step = h.step;\n", "    world->step = h.step + 1;\n",
     "a restored world one step ahead of its state"),
    ("slides-not-counted", "src/engine/forces.c",
     "world->stats.coulomb_slides += world->worker[w].slides;",
     "world->stats.coulomb_slides += 0 * world->worker[w].slides;",
     "the Coulomb slides not added to the run's statistics"),
    ("pow-drops-log-tail", "src/common/portable_math.c",
     "return exp_parts(product, product_err + y * l_lo);", "return exp_parts(product, product_err);",
     "x^y from ln x's leading double alone, its low part dropped"),
    ("log-square-rounded", "src/common/portable_math.c",
     "(u_lo - u_hi * u_lo - 0.5 * u_sq_err);", "(u_lo - u_hi * u_lo);",
     "ln x with u^2 / 2 rounded to a double: ln x near 1 loses its relative accuracy"),
    ("exp-table-tail-dropped", "src/common/portable_math.c",
     "double v = t->hi + (t->hi * q + (t->lo + t->lo * q));", "double v = t->hi + t->hi * q;",
     "2^(j/128) from its leading double alone"),
]


def sh(args, cwd, log):
    return subprocess.run(args, cwd=cwd, stdout=log, stderr=subprocess.STDOUT).returncode


def copy_tree(root, dest):
    """HEAD's tracked files, then the working tree's version of each tracked
    file (so uncommitted edits are mutated too)."""
    files = subprocess.run(["git", "ls-files", "-z"], cwd=root, capture_output=True, check=True).stdout
    for rel in files.decode().split("\0"):
        if not rel:
            continue
        src, dst = os.path.join(root, rel), os.path.join(dest, rel)
        if not os.path.isfile(src):
            continue
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        with open(src, "rb") as f, open(dst, "wb") as g:
            g.write(f.read())


def apply(path, old, new):
    text = open(path).read()
    if old not in text:
        return None
    mutated = text.replace(old, new, 1)
    open(path, "w").write(mutated)
    return text


def main(names):
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
    chosen = [m for m in MUTATIONS if not names or m[0] in names]
    unknown = set(names) - {m[0] for m in MUTATIONS}
    if unknown:
        print(f"mutation-test: unknown mutation {', '.join(sorted(unknown))}", file=sys.stderr)
        return 2
    work = tempfile.mkdtemp(prefix="demtrace-mutation-")
    tree, build = os.path.join(work, "tree"), os.path.join(work, "build")
    copy_tree(root, tree)
    log = open(os.path.join(work, "log.txt"), "w")
    print(f"mutation-test: {len(chosen)} mutations, tree and build in {work}", flush=True)
    if sh(["meson", "setup", build, "-Dwerror=true"], tree, log) or sh(["ninja", "-C", build], tree, log) or \
            sh(["meson", "test", "-C", build, "--suite", "unit", "--num-processes", "2"], tree, log):
        print(f"mutation-test: the unmutated tree does not build or pass its unit suite; see {log.name}")
        return 2
    killed = survived = stale = 0
    for name, rel, old, new, what in chosen:
        path = os.path.join(tree, rel)
        original = apply(path, old, new)
        if original is None:
            print(f"STALE    {name}: {rel} no longer holds the text it mutates", flush=True)
            stale += 1
            continue
        started = time.monotonic()
        print(f"== {name}", file=log, flush=True)
        if sh(["ninja", "-C", build], tree, log):
            verdict, by = "KILLED", "the build"
        else:
            failed = sh(["meson", "test", "-C", build, "--suite", "unit", "--num-processes", "2", "--no-rebuild"],
                        tree, log)
            verdict, by = ("KILLED", failing_tests(build)) if failed else ("SURVIVED", "")
        open(path, "w").write(original)
        took = time.monotonic() - started
        print(f"{verdict:8s} {name}: {what}" + (f" [{by}]" if by else "") + f" ({took:.0f} s)", flush=True)
        killed += verdict == "KILLED"
        survived += verdict == "SURVIVED"
    sh(["ninja", "-C", build], tree, log)  # leave the build of the unmutated tree
    print(f"{killed} killed, {survived} survived" + (f", {stale} stale" if stale else ""))
    return 1 if survived or stale else 0


def failing_tests(build):
    """The unit tests that failed, from meson's log of the last run."""
    names = []
    with open(os.path.join(build, "meson-logs", "testlog.json")) as f:
        for row in f:
            test = json.loads(row)
            if test["result"] not in ("OK", "SKIP", "EXPECTEDFAIL"):
                names.append(test["name"].split("/")[-1].strip())
    return ", ".join(names) or "a test"


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
