#!/usr/bin/env bash
# Installs what demtrace needs on a Debian machine (as root), when missing.
set -euo pipefail
packages=(build-essential meson ninja-build pkg-config
          libsqlite3-dev libxxhash-dev libzstd-dev libjansson-dev
          python3 python3-matplotlib
          liggghts lammps  # the peers of scripts/peer/run-peer.py and tests/cli/test_peer.py
          chromium chromium-driver)  # the report's browser test (tests/cli/test_report.py)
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
