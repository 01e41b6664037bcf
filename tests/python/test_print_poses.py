"""test_print_poses: examples/print_poses.py against the renderer's truth.

Renders a seeded stereo sequence (poscom-render), runs the example on it and
checks what it printed, read from GstPoscomPoseMeta through GI: a pose line
for every frame, the ids of every target in both views, positions and
rotations close to the truth (rotations up to the target's half-turn about
its z axis, docs/target.md), unit quaternions with w >= 0.
Exit 77 (meson: skipped) only when introspection is not available.
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys

FRAMES = 10
SIZE = "800x640"  # small, and every target still found in both views
SEED = "3"
MAX_POSITION_MM = 0.5
MAX_ROTATION_DEG = 1.0

missing = os.environ.get("POSCOM_GI_MISSING", "")
if missing:
    print(f"test_print_poses: skipped: {missing}")
    sys.exit(77)

src = os.environ["POSCOM_SOURCE_DIR"]
build = os.environ["POSCOM_BUILD_DIR"]
work = os.path.join(build, "tests", "python", "print-poses-run")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print(f"FAIL: {what}")


subprocess.run([os.path.join(build, "tools", "poscom-render"), "--out", work,
                "--frames", str(FRAMES), "--size", SIZE, "--seed", SEED],
               check=True, stdout=subprocess.DEVNULL)
run = subprocess.run(
    [sys.executable, os.path.join(src, "examples", "print_poses.py"), work],
    capture_output=True, text=True, timeout=100)
sys.stdout.write(run.stdout)
sys.stderr.write(run.stderr)
if run.returncode != 0:
    print(f"FAIL: print_poses.py exited with {run.returncode}")
    sys.exit(1)

# Parse the example's output: a frame header, then one line per pose.
frame_re = re.compile(r"^frame (\d+): (\d+) poses \(reference (\S+)\)$")
pose_re = re.compile(r"^  id (-?\d+) position_mm (\S+) (\S+) (\S+) "
                     r"quaternion_wxyz (\S+) (\S+) (\S+) (\S+)$")
frames = []  # [(frame, n_poses, reference, [(id, position, quaternion)])]
for line in run.stdout.splitlines():
    m = frame_re.match(line)
    if m:
        frames.append((int(m[1]), int(m[2]), m[3], []))
        continue
    m = pose_re.match(line)
    if m:
        check(bool(frames), f"a pose line before any frame line: {line}")
        if frames:
            values = [float(v) for v in m.groups()[1:]]
            frames[-1][3].append((int(m[1]), values[:3], values[3:]))


def quaternion_matrix(q):
    w, x, y, z = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def angle_deg(a, b):
    """Angle of the rotation a^T b."""
    trace = sum(a[i][k] * b[i][k] for i in range(3) for k in range(3))
    return math.degrees(math.acos(max(-1.0, min(1.0, (trace - 1) / 2))))


truth = json.load(open(os.path.join(work, "truth.json")))
check([f[0] for f in frames] == list(range(FRAMES)),
      f"frames printed {[f[0] for f in frames]}, expected 0..{FRAMES - 1}")
sum_sq = 0.0
worst_mm = worst_deg = 0.0
n = 0
ids_seen = set()
for frame, n_poses, reference, poses in frames:
    if frame >= len(truth["frames"]):
        continue
    targets = {t["id"]: t for t in truth["frames"][frame]["targets"]}
    visible = sorted(i for i, t in targets.items()
                     if t["views"]["left"]["in_view"]
                     and t["views"]["right"]["in_view"])
    check(reference == "world", f"frame {frame}: reference {reference}")
    check(n_poses == len(poses),
          f"frame {frame}: header says {n_poses} poses, {len(poses)} printed")
    check(sorted(p[0] for p in poses) == visible,
          f"frame {frame}: ids {[p[0] for p in poses]}, truth {visible}")
    for pid, position, q in poses:
        if pid not in targets:
            continue
        ids_seen.add(pid)
        t = targets[pid]
        e = math.dist(position, t["center_world_mm"])
        rotation = [row[:3] for row in t["T_world_target"][:3]]
        half_turn = [[-r[0], -r[1], r[2]] for r in rotation]  # T * Rz(180)
        qm = quaternion_matrix(q)
        a = min(angle_deg(rotation, qm), angle_deg(half_turn, qm))
        check(e < MAX_POSITION_MM,
              f"frame {frame} id {pid}: position {e:.3f} mm from the truth")
        check(a < MAX_ROTATION_DEG,
              f"frame {frame} id {pid}: rotation {a:.3f} deg from the truth")
        check(abs(math.sqrt(sum(v * v for v in q)) - 1) < 1e-4 and q[0] >= 0,
              f"frame {frame} id {pid}: quaternion {q} not unit with w >= 0")
        sum_sq += e * e
        worst_mm = max(worst_mm, e)
        worst_deg = max(worst_deg, a)
        n += 1

check(n > 0, "no pose compared with the truth")
rms = math.sqrt(sum_sq / n) if n else float("nan")
print(f"[ figures  ] print_poses.py: {len(frames)} frames with poses, {n} "
      f"poses, ids {sorted(ids_seen)}; position error vs truth RMS "
      f"{rms:.4f} mm, largest {worst_mm:.4f} mm; rotation largest "
      f"{worst_deg:.3f} deg")
sys.exit(1 if failures else 0)
