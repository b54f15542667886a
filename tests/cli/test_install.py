"""meson install: everything lands under the prefix, and the installed
command works from there alone. The build is installed with --destdir into
a temporary folder; then the installed command runs scene C and its report
with the source and build trees hidden (a mount namespace over them, as
root) and its bytes must name neither tree. The man pages, the completion,
the pkg-config file, the headers and both libraries are checked by using
them: man renders, bash completes, a program compiles and links, the
Python package reads a trace."""
import glob
import json
import os
import shutil
import subprocess

import clitest
from clitest import report

BUILD = os.path.abspath(os.environ.get("DEMTRACE_BUILD", "build"))


def install(tmp):
    """Installs the build under tmp/root; returns {option: installed path}."""
    root = os.path.join(tmp, "root")
    subprocess.run(["meson", "install", "-C", BUILD, "--destdir", root, "--no-rebuild", "--quiet"],
                   check=True, capture_output=True, text=True)
    options = {o["name"]: o["value"] for o in json.load(open(os.path.join(BUILD, "meson-info",
                                                                           "intro-buildoptions.json")))}
    prefix = root + options["prefix"]
    paths = {name: os.path.join(prefix, options[name])
             for name in ("bindir", "libdir", "datadir", "mandir", "includedir")}
    paths["prefix"] = prefix
    return paths


def hidden(*command):
    """`command` with the source and build trees replaced by empty folders
    (a private mount namespace); None where that is not allowed here."""
    trees = [t for t in {clitest.SOURCE, BUILD}
             if not any(t != o and t.startswith(o + os.sep) for o in (clitest.SOURCE, BUILD))]
    if os.geteuid() != 0 or not shutil.which("unshare"):
        return None
    mounts = " && ".join(f"mount -t tmpfs none '{t}'" for t in trees)
    return ["unshare", "--mount", "sh", "-c", f'{mounts} && exec "$@"', "sh", *command]


def commands():
    _, out, _ = clitest.run("--help")
    block = out.split("commands:\n", 1)[1].split("\n\n", 1)[0]
    return [line.split()[0] for line in block.splitlines()]


def test_installed_command_runs_a_scene_and_its_report(tmp):
    paths = install(tmp)
    demtrace = os.path.join(paths["bindir"], "demtrace")
    binary = open(demtrace, "rb").read()
    for tree in {clitest.SOURCE, BUILD}:
        assert tree.encode() not in binary, f"the installed command names {tree}"
    assert os.path.isfile(os.path.join(paths["datadir"], "demtrace", "figures", "report.py"))
    scene = os.path.join(tmp, "C.json")
    shutil.copy(clitest.scene("C-rolling-slope.json"), scene)
    trace, page = os.path.join(tmp, "c.db"), os.path.join(tmp, "c.html")
    env = {k: v for k, v in os.environ.items() if not k.startswith("DEMTRACE")}

    def installed(*args):
        command = [demtrace, *args]
        wrapped = hidden(*command)
        proc = subprocess.run(wrapped or command, cwd=tmp, env=env, capture_output=True, text=True, timeout=300)
        return wrapped is not None, proc

    was_hidden, proc = installed("run", scene, "--case", "mu_r0.1", "--set", "duration=0.05", "--trace", trace,
                                 "--quiet")
    assert proc.returncode == 0, proc.stderr
    _, proc = installed("report", trace, "--output", page)
    assert proc.returncode == 0, proc.stderr
    html = open(page).read()
    assert 'id="identity"' in html and 'id="fig-rolling"' in html, html[:500]
    report("scene C and its report ran from the install"
           + (" with the source and build trees hidden" if was_hidden else
              " (not root: the trees could not be hidden; the command's bytes name neither)"))
    # the installed Python package reads the installed command's trace
    (package,) = glob.glob(os.path.join(paths["prefix"], "lib", "python3*", "*-packages", "demtrace", "__init__.py"))
    code = ("import sys, demtrace; t = demtrace.Trace(sys.argv[1]); s = t.snapshot(); "
            "print(demtrace.__file__, t.run()['case_name'], s.step, s.positions.shape)")
    command = ["/usr/bin/python3", "-c", code, trace]
    proc = subprocess.run(hidden(*command) or command, cwd=tmp, capture_output=True, text=True,
                          env=dict(env, PYTHONPATH=os.path.dirname(os.path.dirname(package))))
    assert proc.returncode == 0 and proc.stdout.split() == [package, "mu_r0.1", "5000", "(1,", "3)"], \
        proc.stdout + proc.stderr
    # without its installed scripts the command says where it looked; it
    # does not fall back to the source tree
    shutil.rmtree(os.path.join(paths["datadir"], "demtrace"))
    _, proc = installed("report", trace, "--output", page)
    assert proc.returncode == 2 and "the figures package is not in " in proc.stderr, proc.stderr
    assert os.path.join("share", "demtrace") in proc.stderr and clitest.SOURCE not in proc.stderr, proc.stderr


def test_man_pages_and_completion(tmp):
    paths = install(tmp)
    names = commands()
    for name in ["demtrace"] + [f"demtrace-{c}" for c in names]:
        page = os.path.join(paths["mandir"], "man1", f"{name}.1")
        text = subprocess.run(["man", "-l", page], capture_output=True, text=True, check=True,
                              env=dict(os.environ, MANWIDTH="100")).stdout
        assert "SYNOPSIS" in text and "DESCRIPTION" in text, (page, text[:400])
    text = subprocess.run(["man", "-l", os.path.join(paths["mandir"], "man1", "demtrace-export.1")],
                          capture_output=True, text=True, env=dict(os.environ, MANWIDTH="100")).stdout
    assert "demtrace export TRACE.db --vtk-series DIR [--every K] [--no-contacts] [--run N]" in text, text

    script = os.path.join(paths["datadir"], "bash-completion", "completions", "demtrace.bash")

    def complete(*words):
        line = " ".join(f"'{w}'" for w in words)
        out = subprocess.run(["bash", "-c", f'source "$0"; COMP_WORDS=({line}); COMP_CWORD={len(words) - 1}; '
                              '_demtrace; printf "%s\\n" "${COMPREPLY[@]}"', script],
                             capture_output=True, text=True, check=True).stdout
        return out.split()

    assert complete("demtrace", "") == names + ["--help", "--version"]
    assert complete("demtrace", "ex") == ["export"]
    assert complete("demtrace", "export", "--vtk") == ["--vtk", "--vtk-series"]
    assert complete("demtrace", "export", "--no") == ["--no-contacts"]
    assert "--snapshot-every" in complete("demtrace", "run", "--")


def test_library_headers_and_pkg_config(tmp):
    paths = install(tmp)
    program = os.path.join(tmp, "version.c")
    with open(program, "w") as f:
        f.write('#include <demtrace.h>\n#include <stdio.h>\n#include <string.h>\n'
                'int main(void) { printf("%s\\n", dt_version());\n'
                '  return strcmp(dt_version(), DEMTRACE_VERSION_STRING) != 0; }\n')
    pkg = ["pkg-config", f"--define-variable=prefix={paths['prefix']}"]
    env = dict(os.environ, PKG_CONFIG_PATH=os.path.join(paths["libdir"], "pkgconfig"))
    flags = subprocess.run(pkg + ["--cflags", "--libs", "demtrace"], env=env, capture_output=True, text=True,
                           check=True).stdout.split()
    static = subprocess.run(pkg + ["--static", "--cflags", "--libs", "demtrace"], env=env, capture_output=True,
                            text=True, check=True).stdout.split()
    archive = os.path.join(paths["libdir"], "libdemtrace.a")
    version = subprocess.run([os.path.join(BUILD, "src", "cli", "demtrace"), "--version"], capture_output=True,
                             text=True, check=True).stdout.split()[1].split("+")[0]
    for name, link in (("shared", flags), ("static", [archive if f == "-ldemtrace" else f for f in static])):
        exe = os.path.join(tmp, f"version-{name}")
        subprocess.run(["cc", "-std=c17", program, "-o", exe, *link], check=True, capture_output=True, text=True)
        out = subprocess.run([exe], env=dict(os.environ, LD_LIBRARY_PATH=paths["libdir"]), capture_output=True,
                             text=True, check=True).stdout
        assert out.strip() == version, (name, out)
    assert subprocess.run(["ldd", os.path.join(tmp, "version-shared")], capture_output=True, text=True,
                          env=dict(os.environ, LD_LIBRARY_PATH=paths["libdir"])).stdout.count("libdemtrace.so")


if __name__ == "__main__":
    raise SystemExit(clitest.main(globals()))
