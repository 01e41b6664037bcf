#!/usr/bin/env bash
# live.sh [--print] [--sink auto|display|none] [--mjpeg] [--poses FILE]
#         LEFT_DEVICE RIGHT_DEVICE CALIBRATION [RECORD.mkv]
# Two V4L2 cameras with exposure and gain locked (the brightness ratio
# assumes a fixed camera response), through the POSCOM chain; pose lines to
# stdout (JSON lines only: gst-launch runs with -q; its messages go to
# stderr) or to --poses FILE; the annotated video to RECORD if given.
#   --sink     auto (default): a display when DISPLAY or WAYLAND_DISPLAY is
#              set, none otherwise (a headless cell PC); display; none
#   --mjpeg    the cameras send MJPEG (UVC cameras give 1280x1024 only so):
#              decoded by jpegdec, whose I420 poscomdetect reads directly
#   --poses    write the pose lines to FILE instead of stdout
#   CONTROLS   v4l2 extra-controls (default: manual exposure and fixed gain)
#   WIDTH, HEIGHT  camera frame size (default 1280x1024)
# Crash safety (kill -9 at any moment): every pose buffer is written with
# one unbuffered write (whole lines, none held back); the recording is
# Matroska in streamable mode (no index to finalise), readable up to the
# last written cluster, with about 1 s of video lost at most.
# Poses over TCP: see stream.sh (tcpserversink sync=false: a client that
# connects late gets the lines from then on).
set -euo pipefail
source "$(dirname "$0")/common.sh"
SINK=auto MJPEG=0 POSES=""
while [ $# -gt 0 ]; do
  case $1 in
  --sink) SINK=$2; shift 2 ;;
  --mjpeg) MJPEG=1; shift ;;
  --poses) POSES=$2; shift 2 ;;
  *) break ;;
  esac
done
if [ $# -lt 3 ]; then
  echo "usage: $0 [--print] [--sink auto|display|none] [--mjpeg] [--poses FILE]" \
       "LEFT_DEVICE RIGHT_DEVICE CALIBRATION [RECORD.mkv]" >&2
  exit 2
fi
LEFT=$1 RIGHT=$2 CALIB=$3 RECORD=${4:-}
CONTROLS=${CONTROLS:-"c,auto_exposure=1,exposure_time_absolute=100,gain=0"}
WIDTH=${WIDTH:-1280} HEIGHT=${HEIGHT:-1024}
if [ "$SINK" = auto ]; then
  if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then SINK=display; else SINK=none; fi
fi

# One clear line for a missing camera or a size it does not offer.
check_camera() {
  local dev=$1 view=$2
  if [ ! -e "$dev" ]; then
    echo "error: $view camera $dev: no such device (ls /dev/video*)" >&2
    exit 1
  fi
  if command -v v4l2-ctl >/dev/null &&
     ! v4l2-ctl -d "$dev" --list-formats-ext 2>/dev/null | grep -q "${WIDTH}x${HEIGHT}"; then
    echo "error: $view camera $dev: does not offer ${WIDTH}x${HEIGHT}" \
         "(v4l2-ctl -d $dev --list-formats-ext; set WIDTH/HEIGHT, or --mjpeg)" >&2
    exit 1
  fi
}

# The brightness ratios need a fixed response: warn when the driver kept
# auto exposure (auto_exposure other than 1, manual) or auto gain on.
check_controls() {
  command -v v4l2-ctl >/dev/null || return 0
  local dev=$1 out
  out=$(v4l2-ctl -d "$dev" --get-ctrl=auto_exposure 2>/dev/null || true)
  case $out in
  *": 1"|"") ;;
  *) echo "warning: $dev: auto exposure is still on ($out); ratios will drift" >&2 ;;
  esac
  for c in gain_automatic autogain auto_gain; do
    out=$(v4l2-ctl -d "$dev" --get-ctrl=$c 2>/dev/null || true)
    case $out in
    *": 1") echo "warning: $dev: $c is still on; ratios will drift" >&2 ;;
    esac
  done
}

cam() {
  if [ "$MJPEG" = 1 ]; then
    echo "v4l2src device=$1 extra-controls=\"$CONTROLS\" !" \
         "image/jpeg,width=$WIDTH,height=$HEIGHT ! jpegdec"
  else
    echo "v4l2src device=$1 extra-controls=\"$CONTROLS\" !" \
         "video/x-raw,width=$WIDTH,height=$HEIGHT"
  fi
}
# The luma is read as the camera gives it (GRAY8, YUYV/UYVY, I420, NV12):
# videoconvert only acts for RGB cameras.
view() {
  echo "videoconvert ! poscomdetect view=$1 calibration=$2 ! queue"
}
DISPLAY_BRANCH=""
if [ "$SINK" = display ]; then
  DISPLAY_BRANCH="t. ! queue leaky=downstream ! videoconvert ! autovideosink sync=false"
fi
if [ -n "$POSES" ]; then
  POSE_SINK="filesink location=\"$POSES\" buffer-mode=unbuffered sync=false"
else
  POSE_SINK="fdsink fd=1 sync=false"
fi
REC=""
if [ -n "$RECORD" ]; then
  REC="t. ! queue ! videoconvert ! vp8enc deadline=1 keyframe-max-dist=30 ! \
matroskamux streamable=true ! filesink location=\"$RECORD\" sync=false"
fi

VIDEO=""
if [ -n "$DISPLAY_BRANCH$REC" ]; then
  VIDEO="j. ! queue ! videoconvert ! video/x-raw,format=BGRx ! \
poscomoverlay calibration=\"$CALIB\" ! tee name=t $DISPLAY_BRANCH $REC"
fi

if [ "$POSCOM_PRINT" = 0 ]; then
  check_camera "$LEFT" left
  check_camera "$RIGHT" right
  (sleep 3; check_controls "$LEFT"; check_controls "$RIGHT") &
fi
GST_LAUNCH_FLAGS="-q ${GST_LAUNCH_FLAGS:-}"
# The JSON branch leaves the aggregator through a queue: nothing that waits
# for the clock runs in poscomstereo's thread.
# shellcheck disable=SC2046,SC2086
eval run_pipeline \
  $(cam "$LEFT") ! $(view left "$CALIB") ! s.sink_0 \
  $(cam "$RIGHT") ! $(view right "$CALIB") ! s.sink_1 \
  poscomstereo name=s mode=side-by-side ! queue ! poscomlocate calibration="$CALIB" ! \
  tee name=j j. ! queue ! poscomjson ! $POSE_SINK $VIDEO
