#!/usr/bin/python3
"""The dependency rule of docs/architecture.md, checked: every folder of src/
uses only itself and the folders below it.

    /usr/bin/python3 scripts/check_layers.py [BUILD_DIR]

Two views of "uses", because either alone can be fooled:
  - includes: every #include "folder/x.h" of a source file, and every
    public header "demtrace/x.h" by the folder that implements it;
  - symbols: every function or object a compiled file takes from another
    (`nm` on the library's objects in BUILD_DIR), by the folder that
    defines it. A call through a public header counts here too.
It also counts what the architecture step measures: the files outside the
engine that see the world's layout (engine/world_impl.h, directly or
through another header). Exits 1 on any violation; prints
"layers: N files, M includes, K symbol uses checked, V violations".
"""
import os
import re
import subprocess
import sys

# Lowest first: a folder may use the folders before it in this list.
LAYERS = ["common", "kpi", "models", "scene", "state", "integrators", "engine",
          "trace", "run", "parallel", "compare", "studies", "peers", "export", "cli"]
RANK = {name: k for k, name in enumerate(LAYERS)}

# The folder that implements each public header.
PUBLIC = {
    "errors.h": "common", "physics.h": "models", "scene.h": "scene", "positions.h": "scene",
    "world.h": "engine", "version.h": "common", "engine.h": "engine",
    "kpi.h": "kpi", "probes.h": "kpi", "output.h": "kpi",
    "trace.h": "trace", "run.h": "run",
    "perturb.h": "compare", "bisect.h": "compare", "diff.h": "compare",
    "audit.h": "studies", "tradeoff.h": "studies", "calibrate.h": "studies",
    "convert.h": "peers", "deck.h": "peers", "dump.h": "peers",
    "vtk.h": "export", "toolkit.h": "cli",
}

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def sources(root):
    for folder in sorted(os.listdir(os.path.join(root, "src"))):
        path = os.path.join(root, "src", folder)
        if not os.path.isdir(path):
            continue
        for name in sorted(os.listdir(path)):
            if name.endswith((".c", ".h")):
                yield folder, os.path.join("src", folder, name)


def included_folder(include, own):
    if include.startswith("demtrace/"):
        return PUBLIC.get(include[len("demtrace/"):])
    if "/" in include:
        return include.split("/", 1)[0]
    return own  # a header beside the file, or a generated one


def check_includes(root, violations):
    checked = 0
    for folder, path in sources(root):
        if folder not in RANK:
            violations.append(f"{path}: folder '{folder}' is not in the layer list")
            continue
        text = open(os.path.join(root, path)).read()
        for m in INCLUDE.finditer(text):
            target = included_folder(m.group(1), folder)
            checked += 1
            line = text.count("\n", 0, m.start()) + 1
            if target is None:
                violations.append(f"{path}:{line}: includes {m.group(1)}, a public header "
                                  "with no layer (add it to PUBLIC)")
            elif target not in RANK:
                violations.append(f"{path}:{line}: includes {m.group(1)} from '{target}', not a layer")
            elif RANK[target] > RANK[folder]:
                violations.append(f"{path}:{line}: {folder} includes {m.group(1)} "
                                  f"({target} is above {folder})")
    return checked


OBJECT = re.compile(r"src_([a-z_]+?)_([A-Za-z0-9_]+)\.c\.o$")


def objects(build):
    """(layer, object) of the build's library, not of the build trees nested
    in it (the portable tests' cross builds, build/portable/*): those may be
    older than the tree checked, and their objects have the same names."""
    for sub, dirs, names in os.walk(build):
        dirs[:] = [d for d in dirs if not os.path.exists(os.path.join(sub, d, "build.ninja"))]
        if not sub.endswith((".p",)):
            continue
        for name in names:
            m = OBJECT.search(name)
            if m and m.group(1) in RANK:
                yield m.group(1), os.path.join(sub, name)


def nm(paths, flags):
    """{object path: [symbol, ...]} for one nm call over every object."""
    out = subprocess.run(["nm", "-A", *flags, *paths], capture_output=True, text=True, check=True).stdout
    symbols = {path: [] for path in paths}
    for line in out.splitlines():
        # "path.o:[address] type symbol"
        path, _, rest = line.partition(".o:")
        if rest.strip():
            symbols.setdefault(path + ".o", []).append(rest.split()[-1])
    return symbols


def check_symbols(build, violations):
    folders = {}
    for folder, path in objects(build):
        if os.path.basename(path) not in {os.path.basename(p) for p in folders}:  # one copy of each object
            folders[path] = folder
    paths = sorted(folders)
    defined = {}
    for path, symbols in nm(paths, ["--defined-only", "--extern-only"]).items():
        for symbol in symbols:
            defined[symbol] = folders[path]
    checked = 0
    for path, symbols in nm(paths, ["--undefined-only"]).items():
        folder = folders[path]
        for symbol in symbols:
            owner = defined.get(symbol)
            if owner is None:
                continue  # the C library, SQLite, zstd ...
            checked += 1
            if RANK[owner] > RANK[folder]:
                source = OBJECT.search(path)
                violations.append(f"src/{folder}/{source.group(2)}.c uses {symbol} "
                                  f"from {owner} (above {folder})")
    return checked


def world_layout_readers(root):
    """Files outside src/engine that see engine/world_impl.h, directly or not."""
    includes = {}
    for folder, path in sources(root):
        text = open(os.path.join(root, path)).read()
        includes[path] = [m.group(1) for m in INCLUDE.finditer(text)]
    def resolve(include, path):
        if "/" in include and not include.startswith("demtrace/"):
            return os.path.join("src", include)
        if include.startswith("demtrace/"):
            return None
        return os.path.join(os.path.dirname(path), include)
    memo = {}
    def sees(path, stack=()):
        if path in memo:
            return memo[path]
        if path.endswith("engine/world_impl.h"):
            return True
        result = False
        for inc in includes.get(path, []):
            target = resolve(inc, path)
            if target and target in includes and target not in stack and sees(target, stack + (path,)):
                result = True
                break
        memo[path] = result
        return result
    return sorted(p for p in includes if p.endswith(".c") and not p.startswith("src/engine/") and sees(p))


def self_test():
    """The include check must see a violation planted in a scratch tree."""
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        for folder, name, text in [("common", "bytes.c", '#include "engine/step.h"\n'),
                                   ("engine", "step.h", '#include "common/bytes.h"\n')]:
            os.makedirs(os.path.join(root, "src", folder), exist_ok=True)
            with open(os.path.join(root, "src", folder, name), "w") as f:
                f.write(text)
        found = []
        check_includes(root, found)
    expected = ["src/common/bytes.c:1: common includes engine/step.h (engine is above common)"]
    if found != expected:
        print(f"self-test: expected {expected}, got {found}")
        return False
    return True


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build")
    if not self_test():
        return 1
    violations = []
    includes = check_includes(root, violations)
    symbols = check_symbols(build, violations) if os.path.isdir(build) else 0
    files = sum(1 for _ in sources(root))
    readers = world_layout_readers(root)
    for v in violations:
        print(v)
    print(f"world layout seen outside src/engine by {len(readers)} .c files: "
          + ", ".join(r[len("src/"):] for r in readers))
    print(f"layers: {files} files, {includes} includes, {symbols} symbol uses checked, "
          f"{len(violations)} violations")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
