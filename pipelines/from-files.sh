#!/usr/bin/env bash
# from-files.sh [--print] LEFT_VIDEO RIGHT_VIDEO CALIBRATION [OUT_DIR]
# Recorded views (any container/codec decodebin reads) through the POSCOM
# chain: annotated video to OUT_DIR/annotated.webm, poses to
# OUT_DIR/poses.jsonl.
set -euo pipefail
source "$(dirname "$0")/common.sh"
if [ $# -lt 3 ]; then
  echo "usage: $0 [--print] LEFT_VIDEO RIGHT_VIDEO CALIBRATION [OUT_DIR]" >&2
  exit 2
fi
LEFT=$1 RIGHT=$2 CALIB=$3 OUT=${4:-.}
mkdir -p "$OUT"
run_pipeline \
  filesrc location="$LEFT" ! decodebin ! $(detect_view left "$CALIB") ! s.sink_0 \
  filesrc location="$RIGHT" ! decodebin ! $(detect_view right "$CALIB") ! s.sink_1 \
  poscomstereo name=s mode=side-by-side ! poscomlocate calibration="$CALIB" ! tee name=t \
  t. ! queue ! videoconvert ! video/x-raw,format=BGRx ! poscomoverlay calibration="$CALIB" ! videoconvert ! \
    vp8enc deadline=1 cpu-used=8 ! webmmux ! filesink location="$OUT/annotated.webm" \
  t. ! queue ! poscomjson ! filesink location="$OUT/poses.jsonl"
