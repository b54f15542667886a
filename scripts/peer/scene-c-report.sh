#!/usr/bin/env bash
# Scene C in demtrace and in LIGGGHTS, one report with both, rendered by
# headless Chromium (docs/peers.md, "Scene C's report"):
#   bash scripts/peer/scene-c-report.sh [OUT_DIR] [CASE]
# writes OUT_DIR/c.html (the report, self-contained) and OUT_DIR/c.png (a
# 1200 x 3000 screenshot of it). CASE defaults to mu_r0.1. Needs a build
# (DEMTRACE= another binary), Debian's liggghts and chromium (bash
# scripts/setup.sh --all installs both). About 15 s.
set -euo pipefail
cd "$(dirname "$0")/../.."
demtrace=$(realpath "${DEMTRACE:-build/src/cli/demtrace}")
out=$(realpath -m "${1:-out/scene-c-report}")
case=${2:-mu_r0.1}
for tool in liggghts /usr/bin/chromium; do
    command -v "$tool" >/dev/null || { echo "scene-c-report: $tool is not installed (bash scripts/setup.sh --all)" >&2; exit 2; }
done
mkdir -p "$out"
rm -rf "$out/liggghts" "$out/c.db"
"$demtrace" deck scenes/C-rolling-slope.json --code liggghts --case "$case" --output "$out/liggghts"
(cd "$out/liggghts" && liggghts -in in.deck -log none -echo none >liggghts.log)
"$demtrace" import "$out/liggghts/out.dump" --code liggghts --csv "$out/c-liggghts.csv"
"$demtrace" run scenes/C-rolling-slope.json --case "$case" --set convention=liggghts --trace "$out/c.db" --quiet
"$demtrace" report "$out/c.db" --peer LIGGGHTS="$out/c-liggghts.csv" --output "$out/c.html"
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --disable-dev-shm-usage \
    --user-data-dir="$profile" --screenshot="$out/c.png" --window-size=1200,3000 "file://$out/c.html" 2>/dev/null
echo "$out/c.html, $out/c.png"
