# Sourced by the pipeline scripts: finds the build and the plugin, and runs
# or prints (--print) a gst-launch description.
#   BUILD_DIR   build folder (default: <repo>/build); the plugin is taken
#               from BUILD_DIR/plugins through GST_PLUGIN_PATH_1_0.

POSCOM_REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$POSCOM_REPO/build}
case $BUILD_DIR in /*) ;; *) BUILD_DIR=$PWD/$BUILD_DIR ;; esac

if [ ! -e "$BUILD_DIR/plugins/libgstposcom.so" ]; then
  echo "error: $BUILD_DIR/plugins/libgstposcom.so not found;" \
       "run 'meson setup build && ninja -C build' or set BUILD_DIR" >&2
  exit 2
fi
export GST_PLUGIN_PATH_1_0="$BUILD_DIR/plugins${GST_PLUGIN_PATH_1_0:+:$GST_PLUGIN_PATH_1_0}"

POSCOM_PRINT=0
if [ "${1:-}" = "--print" ]; then
  POSCOM_PRINT=1
  shift
fi

# run_pipeline DESCRIPTION...: print it with --print, else gst-launch it
# (-e: EOS on Ctrl-C so recordings are finalised).
run_pipeline() {
  if [ "$POSCOM_PRINT" = 1 ]; then
    echo "$*"
    return 0
  fi
  gst-launch-1.0 -e ${GST_LAUNCH_FLAGS:-} "$@"
}

# The chain shared by every pipeline: one view, as GRAY8, into poscomdetect.
# detect_view VIEW CALIB -> description fragment (after the source).
detect_view() {
  echo "videoconvert ! video/x-raw,format=GRAY8 ! poscomdetect view=$1 calibration=$2 ! queue"
}
