#!/usr/bin/env bash
# test_doc_examples.sh: the example files shown in the reference pages load
# with the tools: the catalog of docs/catalog.md, the calibration files of
# docs/calibration-files.md (POSCOM's and those of other tools, which must
# all locate the rendered cell they describe: all 7 targets, positions
# within 0.1 mm of the truth), and the board route of
# docs/board-calibration.md (rendered pairs, RMS < 0.03 px).
#   POSCOM_SOURCE_DIR, POSCOM_BUILD_DIR   set by meson (tests/docs/meson.build)
set -euo pipefail
src=${POSCOM_SOURCE_DIR:?set by meson test}
build=${POSCOM_BUILD_DIR:?set by meson test}
work=$build/tests/docs/examples-run
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export PATH=$build/tools:$PATH

# block FILE LANG N: the N-th fenced block whose info string is LANG.
block() {
  awk -v lang="$2" -v want="$3" '
    $0 == "```" lang { n++; if (n == want) { inside = 1; next } }
    /^```/ { inside = 0 }
    inside' "$1"
}

block "$src/docs/catalog.md" json 1 > catalog.json
[ -s catalog.json ] || { echo "test_doc_examples: no json block in catalog.md" >&2; exit 1; }
poscom-target --catalog catalog.json --svg catalog.svg > catalog.out
grep -q 'target 20 ratio 0.300' catalog.out

# locates CALIBRATION NAME: the rendered cell located with the calibration
# of the page: all 7 targets, within 0.1 mm RMS of the truth.
locates() {
  poscom-locate --calibration "$1" cell/left_0000.png cell/right_0000.png > poses.jsonl
  line=$(poscom-demo cell/truth.json poses.jsonl | grep '^all:')
  echo "test_doc_examples: calibration-files.md $2: $line" >&2
  echo "$line" | awk '{ for (i = 1; i <= NF; i++) if ($i == "error") rms = $(i + 1) }
    END { exit !($2 == 7 && rms + 0 <= 0.1) }' || {
    echo "test_doc_examples: $2: expected 7 located within 0.1 mm RMS" >&2
    exit 1
  }
}

md=$src/docs/calibration-files.md
block "$md" yaml 1 > calib.yml
[ -s calib.yml ] || { echo "test_doc_examples: no yaml block in calibration-files.md" >&2; exit 1; }
poscom-render --out cell --frames 1 > /dev/null
locates calib.yml "example"
# The same rig as other tools write it (blocks 2-6, in the page's order).
block "$md" yaml 2 > intrinsics.yml
block "$md" yaml 3 > extrinsics.yml
block "$md" yaml 4 > left.yaml
block "$md" yaml 5 > right.yaml
block "$md" yaml 6 > camchain.yaml
for f in intrinsics.yml extrinsics.yml left.yaml right.yaml camchain.yaml; do
  [ -s "$f" ] || { echo "test_doc_examples: no yaml block for $f" >&2; exit 1; }
done
locates intrinsics.yml,extrinsics.yml "stereo_calib example"
locates left.yaml,right.yaml "ROS camera_info example"
locates camchain.yaml "Kalibr example"
block "$src/docs/board-calibration.md" sh 1 > board.sh
[ -s board.sh ] || { echo "test_doc_examples: no sh block in board-calibration.md" >&2; exit 1; }
bash -e board.sh > board.out 2> board.err
for cam in 1 2; do
  rms=$(awk -v c="camera $cam:" 'index($0, c) == 1 { print $4 }' board.out)
  echo "test_doc_examples: board-calibration.md example: camera $cam rms $rms px" >&2
  awk -v r="$rms" 'BEGIN { exit !(r != "" && r + 0 < 0.03) }' || {
    echo "test_doc_examples: expected a board calibration rms < 0.03 px" >&2
    exit 1
  }
done
[ -s board.yml ] && [ -s residuals.png ]
echo "test_doc_examples: ok" >&2
