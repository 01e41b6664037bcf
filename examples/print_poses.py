#!/usr/bin/env python3
"""print_poses.py: the poses of a running POSCOM chain, read in Python.

Plays a rendered stereo sequence (poscom-render's left_%04d.png,
right_%04d.png and calib.yml in DIR) through poscomdetect (per view) ->
poscomstereo -> poscomlocate, and prints, from a pad probe on poscomlocate's
source pad, the poses of every frame as the GstPoscomPoseMeta carries them
(read through the GstPoscom-1.0 typelib, python3-gi):

    frame 0: 7 poses (reference world)
      id 1 position_mm -250.022 -199.991 959.987 quaternion_wxyz 0.18273 ...

Run it from a build (examples/README.md):

    build/tools/poscom-render --out cell --frames 10 --size 800x640
    meson devenv -C build -w . python3 examples/print_poses.py cell

or with the three variables set by hand (B=build):

    GST_PLUGIN_PATH_1_0=$B/plugins GI_TYPELIB_PATH=$B/gst \\
      LD_LIBRARY_PATH=$B/gst python3 examples/print_poses.py cell

Exit codes: 0 done; 1 the pipeline failed; 2 usage (DIR has no sequence);
3 GStreamer, python3-gi or the GstPoscom typelib is missing.
"""

import argparse
import glob
import os
import signal
import sys
import traceback

try:
    import gi

    gi.require_version("Gst", "1.0")
    gi.require_version("GstPoscom", "1.0")
    from gi.repository import GLib, Gst, GstPoscom
except (ImportError, ValueError) as e:
    # ValueError: a typelib not found on GI_TYPELIB_PATH.
    print(f"print_poses: {e} (python3-gi and a build with introspection; "
          "see examples/README.md)", file=sys.stderr)
    sys.exit(3)


def chain(folder, frames):
    """The gst-launch description: both views of the rendered sequence."""
    calib = os.path.join(folder, "calib.yml")

    def view(name):
        src = os.path.join(folder, name + "_%04d.png")
        return (f'multifilesrc location="{src}" stop-index={frames - 1} '
                "caps=image/png,framerate=10/1 ! pngdec ! videoconvert ! "
                "video/x-raw,format=GRAY8 ! "
                f'poscomdetect view={name} calibration="{calib}" ! queue')

    return (f"{view('left')} ! s.sink_0 {view('right')} ! s.sink_1 "
            "poscomstereo name=s ! "
            f'poscomlocate name=locate calibration="{calib}" ! '
            "fakesink sync=false")


def print_poses(buffer):
    """One frame's poses from the buffer's GstPoscomPoseMeta."""
    meta = GstPoscom.buffer_get_poscom_pose_meta(buffer)
    if meta is None:
        return
    print(f"frame {meta.frame}: {meta.n_poses} poses "
          f"(reference {meta.reference})")
    for i in range(meta.n_poses):
        # Accessors rather than the struct's array fields: the C arrays
        # (poses[], position_mm[3], ...) are not indexable through GI.
        pose = meta.get_pose(i)
        x, y, z = pose.get_position_mm()
        q = " ".join(f"{v:.5f}" for v in pose.get_quaternion_wxyz())
        print(f"  id {pose.id} position_mm {x:.3f} {y:.3f} {z:.3f} "
              f"quaternion_wxyz {q}")
    for i in range(meta.n_reasons):
        reason, count = meta.get_reason_at(i)
        print(f"  no pose: {reason} x{count}")
    sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="folder with poscom-render's output")
    ap.add_argument("--frames", type=int, default=0,
                    help="frames to play (default: all in DIR)")
    args = ap.parse_args()
    # Quiet end when the output is piped into `head` and friends.
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    found = len(glob.glob(os.path.join(args.dir, "left_[0-9][0-9][0-9][0-9].png")))
    frames = args.frames or found
    if frames < 1 or frames > found or not os.path.exists(
            os.path.join(args.dir, "calib.yml")):
        print(f"print_poses: {args.dir}: no rendered sequence of {frames} "
              "frames (left_0000.png ..., calib.yml)", file=sys.stderr)
        return 2

    Gst.init(None)
    try:
        pipeline = Gst.parse_launch(chain(args.dir, frames))
    except GLib.Error as e:
        print(f"print_poses: {e.message} (GST_PLUGIN_PATH_1_0 set to the "
              "build's plugins folder?)", file=sys.stderr)
        return 3

    failures = []

    def probe(pad, info):
        # An exception escaping a probe would drop the buffer (PyGObject
        # returns 0, GST_PAD_PROBE_DROP): keep the buffer, fail at the end.
        try:
            print_poses(info.get_buffer())
        except Exception:
            failures.append(traceback.format_exc())
        return Gst.PadProbeReturn.OK

    src = pipeline.get_by_name("locate").get_static_pad("src")
    src.add_probe(Gst.PadProbeType.BUFFER, probe)

    pipeline.set_state(Gst.State.PLAYING)
    msg = pipeline.get_bus().timed_pop_filtered(
        Gst.CLOCK_TIME_NONE, Gst.MessageType.EOS | Gst.MessageType.ERROR)
    pipeline.set_state(Gst.State.NULL)
    if msg.type == Gst.MessageType.ERROR:
        err, debug = msg.parse_error()
        print(f"print_poses: {err.message} ({debug})", file=sys.stderr)
        return 1
    if failures:
        print(f"print_poses: {len(failures)} frames failed; the first:\n"
              f"{failures[0]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
