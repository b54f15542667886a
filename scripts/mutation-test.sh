#!/usr/bin/env bash
# Plants each of the mutations of scripts/mutation_test.py in a copy of the
# tree, one at a time, and runs the unit suite against it; closes with
# "N killed, M survived" (docs/testing.md). Takes about a minute per mutation.
#   bash scripts/mutation-test.sh [NAME ...]
set -uo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 scripts/mutation_test.py "$@"
