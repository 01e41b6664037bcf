#!/usr/bin/env bash
# demo.sh [--print] [OUT_DIR]: the README's main job. Renders the default
# cell sequence (FRAMES, default 30), runs both views through poscomdetect ->
# poscomstereo -> poscomlocate, records the annotated video
# (OUT_DIR/annotated.webm) and the poses (OUT_DIR/poses.jsonl), then prints
# true against computed target positions (as thesis table 5.1) with the RMS.
set -euo pipefail
source "$(dirname "$0")/common.sh"
OUT=${1:-demo-out}
FRAMES=${FRAMES:-30}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
CALIB=$OUT/calib.yml

if [ "$POSCOM_PRINT" = 0 ]; then
  echo "rendering $FRAMES stereo frames into $OUT ..."
  "$BUILD_DIR/tools/poscom-render" --out "$OUT" --frames "$FRAMES" >/dev/null
fi
LAST=$((FRAMES - 1))
src() {
  echo "multifilesrc location=$OUT/$1_%04d.png stop-index=$LAST caps=image/png,framerate=10/1 ! pngdec"
}
run_pipeline \
  $(src left) ! $(detect_view left "$CALIB") ! s.sink_0 \
  $(src right) ! $(detect_view right "$CALIB") ! s.sink_1 \
  poscomstereo name=s mode=side-by-side ! poscomlocate calibration="$CALIB" ! tee name=t \
  t. ! queue ! videoconvert ! video/x-raw,format=BGRx ! poscomoverlay calibration="$CALIB" ! videoconvert ! \
    vp8enc deadline=1 cpu-used=8 target-bitrate=4000000 ! webmmux ! \
    filesink location="$OUT/annotated.webm" \
  t. ! queue ! poscomjson ! filesink location="$OUT/poses.jsonl"

if [ "$POSCOM_PRINT" = 0 ]; then
  "$BUILD_DIR/tools/poscom-demo" "$OUT/truth.json" "$OUT/poses.jsonl"
  echo "annotated video: $OUT/annotated.webm"
fi
