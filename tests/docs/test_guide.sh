#!/usr/bin/env bash
# test_guide.sh: run the user guide. Extracts the ```sh blocks of
# docs/guide.md in order into one script, runs it with `set -euo pipefail`
# in a fresh folder under the build dir (build/tools on PATH, the plugin on
# the GStreamer path), then checks the numbers the guide's outputs hold
# against the rendered truth. Blocks with another info string (```sh-camera,
# ```csv) are not run. Any failing command fails the test.
#   POSCOM_SOURCE_DIR, POSCOM_BUILD_DIR   set by meson (tests/docs/meson.build)
set -euo pipefail
src=${POSCOM_SOURCE_DIR:?set by meson test}
build=${POSCOM_BUILD_DIR:?set by meson test}
guide=$src/docs/guide.md
work=$build/tests/docs/guide-run
rm -rf "$work"
mkdir -p "$work"

# Fenced blocks: a line that is exactly ```sh opens one, the next ``` line
# closes it; each block is preceded by a marker so a failure names it.
script=$work/guide.sh
awk '
  /^```sh$/ { inside = 1; n++; printf "echo \"== guide block %d (line %d)\" >&2\n", n, NR; next }
  /^```/    { inside = 0; next }
  inside    { print }
' "$guide" > "$script.body"
blocks=$(grep -c '^echo "== guide block' "$script.body" || true)
# The guide has 21 runnable blocks; far fewer means the extraction broke and
# the test would pass on nothing.
if [ "$blocks" -lt 15 ]; then
  echo "test_guide: only $blocks runnable blocks found in $guide" >&2
  exit 1
fi
{
  echo 'set -euo pipefail'
  cat "$script.body"
} > "$script"

export PATH=$build/tools:$PATH
export GST_PLUGIN_PATH=$build/plugins
export BUILD_DIR=$build
cd "$work"
echo "test_guide: running $blocks blocks of $guide in $work" >&2
bash "$script" > "$work/guide.out"

# The guide's results against the truth of the rendered cell: every target
# located in both views is within a fraction of a millimetre (today: 0.067 mm
# RMS with the dlt calibration, 0.068 mm in the pipeline with the pinhole
# one, 0.08 mm through the world map, 0.09 mm from the recorded videos), and
# the pipelines locate as many (24 of 28: target 4 is too small in the right
# view at 640x512) as poscom-locate.
cell=$work/cell-work
truth=$cell/calib-frames/truth.json
check() { # check POSES MIN_LOCATED MAX_RMS_MM
  local line located rms
  line=$(poscom-demo "$truth" "$cell/$1" | grep '^all:')
  located=$(echo "$line" | sed -n 's/^all: \([0-9]*\) located.*/\1/p')
  rms=$(echo "$line" | sed -n 's/.*RMS position error \([0-9.]*\) mm/\1/p')
  echo "test_guide: $1: $line" >&2
  awk -v n="$located" -v min="$2" -v r="$rms" -v max="$3" \
    'BEGIN { exit !(n >= min && r != "" && r + 0 <= max) }' || {
    echo "test_guide: $1: expected >= $2 located within $3 mm RMS" >&2
    exit 1
  }
}
check poses-calib.jsonl 24 0.3
check poses.jsonl 24 0.3
check poses-map.jsonl 6 0.5
check recorded/poses.jsonl 24 0.3
grep -q '"reference":"target:1"' "$cell/poses-relative.jsonl" || {
  echo "test_guide: poses-relative.jsonl: reference is not target:1" >&2
  exit 1
}
for f in targets.pdf catalog.json corr.csv corr-gst.csv calib-dlt.yml calib.yml residuals.png \
  annotated.webm; do
  [ -s "$cell/$f" ] || { echo "test_guide: $f: missing or empty" >&2; exit 1; }
done
echo "test_guide: ok" >&2
