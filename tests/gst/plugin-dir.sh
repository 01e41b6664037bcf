#!/bin/sh
# plugin-dir.sh SYSTEM_PLUGINS_DIR OUT_DIR STAMP NAME...
# Fills OUT_DIR with links to exactly the named GStreamer plugins
# (libgstNAME.so) of the system folder, so the tests load those and ours,
# whatever else the machine has installed (plugins-bad, opencv, libav load
# libraries whose leaks and side effects are not ours). A named plugin that
# is missing is an error: the package that ships it belongs in .ci/setup.
set -eu
sys=$1 out=$2 stamp=$3
shift 3
rm -rf "$out"
mkdir -p "$out"
for name in "$@"; do
  so="$sys/libgst$name.so"
  if [ ! -f "$so" ]; then
    echo "plugin-dir.sh: $so: missing (install the package that ships it)" >&2
    exit 1
  fi
  ln -s "$so" "$out/"
done
echo "$*" >"$stamp"
