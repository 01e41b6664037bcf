#!/usr/bin/env bash
# stream.sh [--print] SEQUENCE_DIR [HOST] [RTP_PORT] [TCP_PORT]
# A rendered (or recorded PNG) sequence through the POSCOM chain, streamed:
# the annotated video as RTP/VP8 over UDP to HOST:RTP_PORT, the poses as
# JSON lines from a TCP server on HOST:TCP_PORT (clients connect to it).
# Defaults: 127.0.0.1, 5000, 5001. Receive the video with
#   gst-launch-1.0 udpsrc port=5000 caps="application/x-rtp,media=video,encoding-name=VP8,payload=96,clock-rate=90000" ! rtpvp8depay ! vp8dec ! autovideosink
# and the poses with: nc 127.0.0.1 5001. tcpserversink sync-method=latest:
# a client that connects late gets the lines from then on, starting at a
# whole line (poscomjson puts whole lines in each buffer).
#   FRAMES     frames of the sequence to send (default: all that exist)
set -euo pipefail
source "$(dirname "$0")/common.sh"
if [ $# -lt 1 ]; then
  echo "usage: $0 [--print] SEQUENCE_DIR [HOST] [RTP_PORT] [TCP_PORT]" >&2
  exit 2
fi
SEQ=$1 HOST=${2:-127.0.0.1} RTP_PORT=${3:-5000} TCP_PORT=${4:-5001}
STOP=""
if [ -n "${FRAMES:-}" ]; then STOP="stop-index=$((FRAMES - 1))"; fi
CALIB=$SEQ/calib.yml
src() {
  echo "multifilesrc location=$SEQ/$1_%04d.png $STOP caps=image/png,framerate=10/1 ! pngdec"
}
run_pipeline \
  $(src left) ! $(detect_view left "$CALIB") ! s.sink_0 \
  $(src right) ! $(detect_view right "$CALIB") ! s.sink_1 \
  poscomstereo name=s mode=side-by-side ! poscomlocate calibration="$CALIB" ! tee name=t \
  t. ! queue ! videoconvert ! video/x-raw,format=BGRx ! poscomoverlay calibration="$CALIB" ! videoconvert ! \
    vp8enc deadline=1 cpu-used=8 ! rtpvp8pay pt=96 ! \
    udpsink host="$HOST" port="$RTP_PORT" sync=false \
  t. ! queue ! poscomjson ! tcpserversink host="$HOST" port="$TCP_PORT" sync=false sync-method=latest
