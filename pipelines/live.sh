#!/usr/bin/env bash
# live.sh [--print] LEFT_DEVICE RIGHT_DEVICE CALIBRATION [RECORD.webm]
# Two V4L2 cameras with exposure and gain locked (the brightness ratio
# assumes a fixed camera response), through the POSCOM chain to the display,
# poses to stdout as JSON lines and, if given, the annotated video recorded.
#   CONTROLS   v4l2 extra-controls (default: manual exposure and fixed gain)
#   CAPS       camera caps (default: video/x-raw,width=1280,height=1024)
set -euo pipefail
source "$(dirname "$0")/common.sh"
if [ $# -lt 3 ]; then
  echo "usage: $0 [--print] LEFT_DEVICE RIGHT_DEVICE CALIBRATION [RECORD.webm]" >&2
  exit 2
fi
LEFT=$1 RIGHT=$2 CALIB=$3 RECORD=${4:-}
CONTROLS=${CONTROLS:-"c,auto_exposure=1,exposure_time_absolute=100,gain=0"}
CAPS=${CAPS:-video/x-raw,width=1280,height=1024}
cam() {
  echo "v4l2src device=$1 extra-controls=\"$CONTROLS\" ! $CAPS"
}
REC=""
if [ -n "$RECORD" ]; then
  REC="t. ! queue ! videoconvert ! vp8enc deadline=1 ! webmmux ! filesink location=$RECORD"
fi
# shellcheck disable=SC2046,SC2086
eval run_pipeline \
  $(cam "$LEFT") ! $(detect_view left "$CALIB") ! s.sink_0 \
  $(cam "$RIGHT") ! $(detect_view right "$CALIB") ! s.sink_1 \
  poscomstereo name=s mode=side-by-side ! poscomlocate calibration="$CALIB" ! \
  videoconvert ! video/x-raw,format=BGRx ! poscomoverlay calibration="$CALIB" ! tee name=t \
  t. ! queue leaky=downstream ! videoconvert ! autovideosink sync=false \
  t. ! queue ! poscomjson ! fdsink fd=1 \
  $REC
