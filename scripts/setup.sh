#!/usr/bin/env bash
# Installs what demtrace needs on a Debian machine (as root), when missing.
#   bash scripts/setup.sh          the build and the core tests
#   bash scripts/setup.sh --all    also what the optional tests use: the peer
#                                  codes and the browser (scripts/test.sh, CI)
# Without the optional tools their tests skip, saying which tool is missing.
set -euo pipefail
core=(build-essential meson ninja-build pkg-config
      libsqlite3-dev libxxhash-dev libzstd-dev libjansson-dev zlib1g-dev
      openmpi-bin libopenmpi-dev  # MPI runs (src/parallel/; meson option mpi) and their tests
      python3 python3-matplotlib
      python3-numpy python3-zstandard python3-xxhash  # python/demtrace: snapshots into arrays
      python3-vtk9  # tests/cli/test_vtk.py reads the VTK files with VTK's own readers
      man-db)       # tests/cli/test_install.py renders the installed man pages
optional=(liggghts lammps  # the peers of scripts/peer/run-peer.py and tests/cli/test_peer.py
          chromium chromium-driver  # the report's browser test (tests/cli/test_report.py)
          # the other builds of tests/cli/test_portable.py: clang, the aarch64
          # cross compiler with the arm64 libraries (dpkg multiarch), and
          # qemu-user to run it (qemu-x86_64 also emulates a CPU without AVX
          # for tests/cli/test_vector_clones.py)
          clang-14 gcc-aarch64-linux-gnu qemu-user
          libsqlite3-dev:arm64 libxxhash-dev:arm64 libzstd-dev:arm64 libjansson-dev:arm64 zlib1g-dev:arm64)
case "${1:-}" in
    "") packages=("${core[@]}") ;;
    --all)
        packages=("${core[@]}" "${optional[@]}")
        if ! dpkg --print-foreign-architectures | grep -qx arm64; then
            echo "setup: adding the arm64 architecture (dpkg multiarch) for the aarch64 build's libraries" >&2
            dpkg --add-architecture arm64
        fi
        ;;
    *) echo "usage: bash scripts/setup.sh [--all]" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${missing[@]}" >/dev/null
fi
