// libFuzzer target: pose lines as poscom-fuse reads them from the broker,
// one per input line, each "arriving" 1 ms after the previous, then the
// fusion of whatever was accepted. A fused line must hold finite numbers and
// a rotation, and must read back as a pose line itself.
#include "poscom/cell/fused_lines.h"
#include "poscom/cell/pose_fuser.h"
#include "poscom/core/error.h"
#include "poscom/core/pose_line_reader.h"

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

namespace {

void check(const std::vector<poscom::FusedFrame> &frames) {
  for (const poscom::FusedFrame &f : frames) {
    for (const poscom::FusedTarget &t : f.targets) {
      const Eigen::Matrix3d R = t.pose.rotation();
      if (!t.pose.position_mm().allFinite() || !R.allFinite() ||
          (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6)
        __builtin_trap(); // a fused pose must be a pose
    }
    // Throws (and so fails the run) when a fused line is not a pose line.
    poscom::parse_pose_line(poscom::fused_json_line(f, "fused"), "fused");
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  std::istringstream in(
      std::string(reinterpret_cast<const char *>(data), size));
  poscom::PoseFuser fuser;
  int64_t now_ns = 1797433445000000000; // the corpus's lines are of that day
  std::string text;
  while (std::getline(in, text)) {
    now_ns += 1000000;
    poscom::PoseLine line;
    try {
      line = poscom::parse_pose_line(text, "fuzz");
    } catch (const poscom::Error &) {
      continue;
    }
    check(fuser.add(line, now_ns));
    fuser.take_rig_changes();
  }
  check(fuser.poll(now_ns + 100000000));
  check(fuser.flush());
  return 0;
}
