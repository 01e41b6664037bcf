#include "poscom-bridge.h"

namespace poscom::gstbridge {

GstPoscomTarget to_c(const TargetDetection &t) {
  GstPoscomTarget c{};
  c.id = t.id;
  c.ratio = t.ratio;
  for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i) {
    c.vertices_px[i][0] = t.vertices_px[i].x();
    c.vertices_px[i][1] = t.vertices_px[i].y();
  }
  c.center_px[0] = t.center_px.x();
  c.center_px[1] = t.center_px.y();
  c.score = t.score;
  c.mark = static_cast<gint>(t.mark);
  return c;
}

static std::vector<GstPoscomTarget>
to_c_list(const std::vector<TargetDetection> &list) {
  std::vector<GstPoscomTarget> out;
  out.reserve(list.size());
  for (const auto &t : list)
    out.push_back(to_c(t));
  return out;
}

std::vector<GstPoscomTarget> to_c_targets(const ViewDetections &dets) {
  return to_c_list(dets.targets);
}

CViewDetections to_c_view(const ViewDetections &dets) {
  return {to_c_list(dets.targets), to_c_list(dets.unidentified),
          to_c_list(dets.saturated)};
}

GstPoscomViewDetections CViewDetections::borrowed(GstPoscomView view, int width,
                                                  int height) const {
  // The C struct does not write through these pointers unless its holder
  // owns them (the metas copy).
  const auto data = [](const std::vector<GstPoscomTarget> &v) {
    return v.empty() ? nullptr : const_cast<GstPoscomTarget *>(v.data());
  };
  GstPoscomViewDetections c{};
  c.view = view;
  c.width = width;
  c.height = height;
  c.n_targets = guint(targets.size());
  c.targets = data(targets);
  c.n_unidentified = guint(unidentified.size());
  c.unidentified = data(unidentified);
  c.n_saturated = guint(saturated.size());
  c.saturated = data(saturated);
  return c;
}

static std::vector<TargetDetection> from_c_list(const GstPoscomTarget *list,
                                                guint n) {
  std::vector<TargetDetection> out;
  out.reserve(n);
  for (guint k = 0; k < n; ++k) {
    const GstPoscomTarget &c = list[k];
    TargetDetection t;
    t.id = c.id;
    t.ratio = c.ratio;
    for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i)
      t.vertices_px[i] = {c.vertices_px[i][0], c.vertices_px[i][1]};
    t.center_px = {c.center_px[0], c.center_px[1]};
    t.score = c.score;
    if (c.mark == static_cast<gint>(MarkState::kFound) ||
        c.mark == static_cast<gint>(MarkState::kHidden))
      t.mark = static_cast<MarkState>(c.mark);
    out.push_back(t);
  }
  return out;
}

ViewDetections from_c(const GstPoscomViewDetections &dets) {
  ViewDetections out;
  out.image_width = dets.width;
  out.image_height = dets.height;
  out.targets = from_c_list(dets.targets, dets.n_targets);
  out.unidentified = from_c_list(dets.unidentified, dets.n_unidentified);
  out.saturated = from_c_list(dets.saturated, dets.n_saturated);
  return out;
}

Eigen::Isometry3d isometry_from_c(const gdouble position_mm[3],
                                  const gdouble rotation[9]) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      T.linear()(r, c) = rotation[3 * r + c];
    T.translation()(r) = position_mm[r];
  }
  return T;
}

void isometry_to_c(const Eigen::Isometry3d &T, gdouble position_mm[3],
                   gdouble rotation[9]) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      rotation[3 * r + c] = T.linear()(r, c);
    position_mm[r] = T.translation()(r);
  }
}

GstPoscomPose to_c(const TargetPose &p) {
  GstPoscomPose c{};
  c.id = p.id;
  isometry_to_c(p.T_ref_target, c.position_mm, c.rotation);
  for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i)
    for (int k = 0; k < 3; ++k)
      c.vertices_mm[i][k] = p.vertices_mm[i](k);
  c.angle_deg = p.angle_deg;
  c.rms_mm = p.rms_mm;
  c.reprojection_px = p.reprojection_px;
  c.symmetry = g_intern_string(p.symmetry.c_str());
  const Eigen::Quaterniond q = p.quaternion();
  c.quaternion_wxyz[0] = q.w();
  c.quaternion_wxyz[1] = q.x();
  c.quaternion_wxyz[2] = q.y();
  c.quaternion_wxyz[3] = q.z();
  c.has_covariance = p.covariance.has_value();
  if (p.covariance)
    for (int r = 0; r < 6; ++r)
      for (int k = 0; k < 6; ++k)
        c.covariance[6 * r + k] = (*p.covariance)(r, k);
  return c;
}

std::vector<GstPoscomPose> to_c_poses(const FramePoses &poses) {
  std::vector<GstPoscomPose> out;
  out.reserve(poses.targets.size());
  for (const auto &p : poses.targets)
    out.push_back(to_c(p));
  return out;
}

FramePoses from_c(const GstPoscomPoseMeta &meta) {
  FramePoses out;
  out.reference = meta.reference ? meta.reference : "left-camera";
  if (meta.rig)
    out.rig = meta.rig;
  for (guint k = 0; k < meta.n_poses; ++k) {
    const GstPoscomPose &c = meta.poses[k];
    TargetPose p;
    p.id = c.id;
    p.T_ref_target = isometry_from_c(c.position_mm, c.rotation);
    for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i)
      p.vertices_mm[i] = {c.vertices_mm[i][0], c.vertices_mm[i][1],
                          c.vertices_mm[i][2]};
    p.angle_deg = c.angle_deg;
    p.rms_mm = c.rms_mm;
    p.reprojection_px = c.reprojection_px;
    if (c.symmetry)
      p.symmetry = c.symmetry;
    if (c.has_covariance) {
      Eigen::Matrix<double, 6, 6> C;
      for (int r = 0; r < 6; ++r)
        for (int k = 0; k < 6; ++k)
          C(r, k) = c.covariance[6 * r + k];
      p.covariance = C;
    }
    out.targets.push_back(p);
  }
  if (meta.has_rig_pose)
    out.T_world_left = isometry_from_c(meta.rig_position_mm, meta.rig_rotation);
  return out;
}

} // namespace poscom::gstbridge
