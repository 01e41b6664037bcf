// Locator on projected vertices (no renderer): pairing, half-turn
// labelling, several instances of one id, rejection reasons, world map and
// reference frames.
#include "poscom/core/error.h"
#include "poscom/core/facing_pose.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pose_continuity.h"
#include "poscom/stereo/pose_fit.h"
#include "poscom/stereo/relative_poses.h"
#include "poscom/stereo/world_map.h"
#include "stereo_fixtures.h"

#include <gtest/gtest.h>

using namespace poscom;

namespace {

// Facing the rig (target z toward -z of the left camera), tilted about y.
Eigen::Isometry3d pose(Eigen::Vector3d p, double inplane_deg, double tilt_deg) {
  return facing_pose(p, inplane_deg, 0, tilt_deg);
}

struct Fixture {
  std::shared_ptr<const StereoModel> model =
      std::make_shared<PinholeStereoModel>(
          test::make_rig(300, 1500, 1280, 1024, -0.05));
  Catalog catalog = Catalog::thesis_default();
};

double angle_deg(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

} // namespace

TEST(Locator, ExactVerticesGiveExactPoses) {
  Fixture f;
  const Eigen::Isometry3d T = pose({40, -30, 1000}, 25, 15);
  ViewDetections l, r;
  l.targets = {test::projected_detection(*f.model, 0, 4, T)};
  r.targets = {
      test::projected_detection(*f.model, 1, 4, T, /*half_turn=*/true)};
  LocateStats st;
  const Locator loc(f.model, f.catalog);
  const FramePoses out = loc.locate(l, r, &st);
  ASSERT_EQ(out.targets.size(), 1u);
  EXPECT_EQ(st.match.half_turns, 1);
  EXPECT_EQ(out.reference, "left-camera");
  const TargetPose &p = out.targets[0];
  EXPECT_LT((p.position_mm() - T.translation()).norm(), 1e-6);
  // Convention x-toward-reference-+x: T's x axis points along +x already.
  EXPECT_EQ(p.symmetry, "x-toward-reference-+x");
  EXPECT_GE(p.rotation()(0, 0), 0);
  EXPECT_LT(angle_deg(p.rotation(), T.linear()), 1e-6);
  EXPECT_LT(p.rms_mm, 1e-6);
  EXPECT_LT(p.reprojection_px, 1e-6);
  // The thesis angle: v0 -> v5 in the x-y plane.
  const auto v = TargetGeometry{}.vertices_mm();
  EXPECT_NEAR(p.angle_deg, in_plane_angle_deg(T * v[0], T * v[5]), 1e-6);
  for (int i = 0; i < 8; ++i)
    EXPECT_LT((p.vertices_mm[i] - T * v[i]).norm(), 1e-6);
}

TEST(Locator, SeveralInstancesOfOneIdPairedByEpipolarConstraint) {
  Fixture f;
  const Eigen::Isometry3d A = pose({-150, -60, 950}, 10, 5);
  const Eigen::Isometry3d B = pose({120, 80, 1100}, -40, -10);
  const Eigen::Isometry3d C = pose({0, 200, 1000}, 70, 0);
  ViewDetections l, r;
  l.targets = {test::projected_detection(*f.model, 0, 6, A),
               test::projected_detection(*f.model, 0, 6, B),
               test::projected_detection(*f.model, 0, 8, C)};
  r.targets = {test::projected_detection(*f.model, 1, 8, C),
               test::projected_detection(*f.model, 1, 6, B),
               test::projected_detection(*f.model, 1, 6, A)};
  const auto pairs = match_stereo(*f.model, l, r);
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].right_index, 2);
  EXPECT_EQ(pairs[1].right_index, 1);
  EXPECT_EQ(pairs[2].right_index, 0);
  for (const auto &p : pairs) {
    EXPECT_FALSE(p.half_turn);
    EXPECT_LT(p.epipolar_rms_px, 1e-6);
  }
  // A right-view instance with no partner stays unmatched.
  r.targets.push_back(
      test::projected_detection(*f.model, 1, 6, pose({300, -250, 1300}, 0, 0)));
  MatchStats ms;
  EXPECT_EQ(match_stereo(*f.model, l, r, {}, &ms).size(), 3u);
  EXPECT_EQ(ms.unmatched_right, 1);
}

TEST(Locator, RejectionsAreCounted) {
  Fixture f;
  const Eigen::Isometry3d T = pose({0, 0, 1000}, 0, 0);
  ViewDetections l, r;
  l.targets = {test::projected_detection(*f.model, 0, 99, T),
               test::projected_detection(*f.model, 0, 4, T)};
  r.targets = {test::projected_detection(*f.model, 1, 99, T),
               test::projected_detection(*f.model, 1, 4, T)};
  // Vertex 2 of target 4 moved along the epipolar line in the right view:
  // it passes matching but triangulates off the model.
  r.targets[1].vertices_px[2].x() += 2.5;
  LocateStats st;
  LocatorOptions o;
  o.max_rms_mm = 0.5;
  const FramePoses out = Locator(f.model, f.catalog, o).locate(l, r, &st);
  EXPECT_EQ(out.targets.size(), 0u);
  EXPECT_EQ(st.rejected(LocateRejection::kUnknownId), 1);
  EXPECT_EQ(st.rejected(LocateRejection::kRms) +
                st.rejected(LocateRejection::kReprojection),
            1);
}

TEST(Locator, WorldMapPlacesRigAndTargets) {
  Fixture f;
  // Cell frame: the rig sits at T_world_left.
  Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
  W.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized())
                   .toRotationMatrix();
  W.translation() = Eigen::Vector3d(500, -200, 1500);
  const Eigen::Isometry3d A = pose({-200, -150, 1000}, 30, 10);
  const Eigen::Isometry3d B = pose({200, -120, 1050}, -20, -15);
  const Eigen::Isometry3d C = pose({-50, 180, 950}, 100, 5);
  const Eigen::Isometry3d E = pose({60, 20, 900}, 45, 20); // end-effector
  WorldMap map;
  map.frame = "cell";
  for (auto [id, T] : {std::pair{1, A}, {4, B}, {6, C}}) {
    MappedTarget m;
    m.id = id;
    m.T_world_target = W * T;
    // The map's labelling is half a turn from the detector's for id 4.
    if (id == 4)
      m.T_world_target =
          m.T_world_target * Eigen::Isometry3d(Eigen::Matrix3d(
                                 Eigen::Vector3d(-1, -1, 1).asDiagonal()));
    const auto v = TargetGeometry{}.vertices_mm();
    for (int i = 0; i < 8; ++i)
      m.vertices_mm[i] = m.T_world_target * v[i];
    map.targets.push_back(m);
  }
  // Round trip through the JSON form.
  map = parse_world_map_json(world_map_to_json(map), "map.json");
  ViewDetections l, r;
  for (auto [id, T] : {std::pair{1, A}, {4, B}, {6, C}, {10, E}}) {
    l.targets.push_back(test::projected_detection(*f.model, 0, id, T));
    r.targets.push_back(test::projected_detection(*f.model, 1, id, T));
  }
  LocatorOptions o;
  o.world_map = map;
  LocateStats st;
  const FramePoses out = Locator(f.model, f.catalog, o).locate(l, r, &st);
  EXPECT_EQ(out.reference, "cell");
  ASSERT_TRUE(out.T_world_left);
  EXPECT_LT((out.T_world_left->matrix() - W.matrix()).norm(), 1e-6);
  EXPECT_EQ(st.world_targets_used, 3);
  EXPECT_LT(st.world_fit_rms_mm, 1e-6);
  for (const auto &p : out.targets)
    if (p.id == 10) {
      EXPECT_LT((p.position_mm() - W * E.translation()).norm(), 1e-6);
    }
  // The cameras relative to a target, and one target relative to another
  // (modulo the half turns the symmetry convention chose).
  const auto cam_in_10 = left_camera_in_target(out, *f.model, 10);
  ASSERT_TRUE(cam_in_10);
  EXPECT_NEAR(cam_in_10->translation().norm(), E.translation().norm(), 1e-6);
  EXPECT_NEAR(std::abs(cam_in_10->translation().z()),
              std::abs((E.inverse().translation()).z()), 1e-6);
  const auto e_in_1 = relative_pose(out, 1, 10);
  ASSERT_TRUE(e_in_1);
  EXPECT_NEAR(e_in_1->translation().norm(),
              (A.inverse() * E).translation().norm(), 1e-6);
  EXPECT_FALSE(relative_pose(out, 1, 77));
  // Points of the cell frame back into the model's, to project them.
  const auto T_model_cell = model_from_reference(out, *f.model);
  ASSERT_TRUE(T_model_cell);
  EXPECT_LT((T_model_cell->matrix() - W.inverse().matrix()).norm(), 1e-6);

  // A mapped target that moved 20 mm is dropped, the rest still place the rig.
  l.targets[2] = test::projected_detection(*f.model, 0, 6,
                                           Eigen::Translation3d(20, 0, 0) * C);
  r.targets[2] = test::projected_detection(*f.model, 1, 6,
                                           Eigen::Translation3d(20, 0, 0) * C);
  const FramePoses moved = Locator(f.model, f.catalog, o).locate(l, r, &st);
  EXPECT_EQ(st.world_targets_dropped, 1);
  EXPECT_EQ(st.world_targets_used, 2);
  EXPECT_LT((moved.T_world_left->matrix() - W.matrix()).norm(), 1e-6);

  // Relative to a target: the effector in the frame of target 1.
  o.world_map.reset();
  o.reference = "target:1";
  const FramePoses rel = Locator(f.model, f.catalog, o).locate(l, r, &st);
  EXPECT_EQ(rel.reference, "target:1");
  EXPECT_FALSE(model_from_reference(rel, *f.model)); // no camera frame
  for (const auto &p : rel.targets) {
    if (p.id == 1) {
      EXPECT_LT((p.T_ref_target.matrix() - Eigen::Matrix4d::Identity()).norm(),
                1e-9);
    }
    if (p.id == 10) {
      const Eigen::Vector3d want = A.inverse() * E.translation();
      // Target 1's own half turn is resolved by the convention, so compare
      // distances (independent of it) and the z coordinate.
      EXPECT_NEAR(p.position_mm().norm(), want.norm(), 1e-6);
      EXPECT_NEAR(std::abs(p.position_mm().z()), std::abs(want.z()), 1e-6);
    }
  }
}

TEST(WorldMap, BadFilesNameTheField) {
  const auto expect_error = [](const std::string &text,
                               const std::string &what) {
    try {
      parse_world_map_json(text, "cell.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos)
          << e.what();
    }
  };
  expect_error("{", "not valid JSON");
  expect_error("{\"targets\": []}", "poscom_world_map: missing");
  expect_error("{\"poscom_world_map\": 1, \"targets\": [{\"id\": 1}]}",
               "targets[0]: needs vertices_mm or position_mm");
  expect_error(
      "{\"poscom_world_map\": 1, \"targets\": [{\"id\": 1, \"position_mm\": "
      "[0,0,0], \"rotation\": [1,0,0,0,1,0,0,0,2]}]}",
      "targets[0].rotation: not a rotation");
  EXPECT_THROW(load_world_map("/nonexistent/map.json"), Error);
}

namespace {

Catalog marked_catalog() {
  std::vector<CatalogEntry> entries = Catalog::thesis_default().entries();
  for (auto &e : entries)
    e.geometry.mark = e.geometry.default_mark();
  return Catalog(entries, "marked");
}

// The detection a view gives of a marked target: the target's own
// labelling when the mark is read, else the rule (here: either labelling).
TargetDetection marked_detection(const StereoModel &m, int view,
                                 const Eigen::Isometry3d &T, MarkState mark,
                                 bool half_turn) {
  TargetDetection d = test::projected_detection(m, view, 4, T, half_turn);
  d.mark = mark;
  return d;
}

} // namespace

// Over a whole turn, where the rule would flip half of the poses, a mark
// read in either view gives the truth's labelling.
TEST(Locator, MarkGivesTheUniquePose) {
  Fixture f;
  const Locator loc(f.model, marked_catalog());
  const MarkState F = MarkState::kFound, H = MarkState::kHidden;
  int poses = 0;
  for (int a = 0; a < 360; a += 15)
    for (int tilt : {0, 30, 60}) {
      const Eigen::Isometry3d T = pose({40, -30, 1000}, a, tilt);
      // Found in both, in the left only, in the right only (the other view
      // labelled by the rule: here half a turn away).
      const std::pair<TargetDetection, TargetDetection> views[] = {
          {marked_detection(*f.model, 0, T, F, false),
           marked_detection(*f.model, 1, T, F, false)},
          {marked_detection(*f.model, 0, T, F, false),
           marked_detection(*f.model, 1, T, H, true)},
          {marked_detection(*f.model, 0, T, H, true),
           marked_detection(*f.model, 1, T, F, false)}};
      for (const auto &[dl, dr] : views) {
        ViewDetections l, r;
        l.targets = {dl};
        r.targets = {dr};
        const FramePoses out = loc.locate(l, r);
        ASSERT_EQ(out.targets.size(), 1u);
        const TargetPose &p = out.targets[0];
        EXPECT_EQ(p.symmetry, "marked");
        EXPECT_LT(angle_deg(p.rotation(), T.linear()), 1e-6)
            << "in-plane " << a << " tilt " << tilt;
        ++poses;
      }
    }
  EXPECT_EQ(poses, 24 * 3 * 3);
}

TEST(Locator, HiddenOrDisagreeingMarksFallBackToTheRule) {
  Fixture f;
  const Locator loc(f.model, marked_catalog());
  const Eigen::Isometry3d T = pose({40, -30, 1000}, 200, 20); // x toward -x
  auto one = [&](MarkState ml, bool hl, MarkState mr, bool hr) {
    ViewDetections l, r;
    l.targets = {marked_detection(*f.model, 0, T, ml, hl)};
    r.targets = {marked_detection(*f.model, 1, T, mr, hr)};
    const FramePoses out = loc.locate(l, r);
    EXPECT_EQ(out.targets.size(), 1u);
    return out.targets.empty() ? TargetPose{} : out.targets[0];
  };
  const TargetPose hidden =
      one(MarkState::kHidden, false, MarkState::kHidden, true);
  EXPECT_EQ(hidden.symmetry, "x-toward-reference-+x (mark hidden)");
  EXPECT_GE(hidden.rotation()(0, 0), 0); // the rule turned it
  EXPECT_NEAR(angle_deg(hidden.rotation(), T.linear()), 180, 1e-6);
  const TargetPose disagree =
      one(MarkState::kFound, false, MarkState::kFound, true);
  EXPECT_EQ(disagree.symmetry, "x-toward-reference-+x (marks disagree)");
  // A plain target (no mark in the catalog) keeps the plain name.
  Fixture plain;
  const Locator plain_loc(plain.model, plain.catalog);
  ViewDetections l, r;
  l.targets = {test::projected_detection(*f.model, 0, 4, T)};
  r.targets = {test::projected_detection(*f.model, 1, 4, T)};
  EXPECT_EQ(plain_loc.locate(l, r).targets.at(0).symmetry,
            "x-toward-reference-+x");
}

// In a stream the marked labelling carries over frames where the mark is
// hidden.
TEST(Locator, ContinuityKeepsTheMarkedLabelling) {
  Fixture f;
  const Catalog cat = marked_catalog();
  const Locator loc(f.model, cat);
  PoseContinuity follow(cat);
  const MarkState states[] = {MarkState::kFound, MarkState::kHidden,
                              MarkState::kHidden, MarkState::kFound};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Isometry3d T = pose({40, -30, 1000}, 170 + 5 * k, 10);
    ViewDetections l, r;
    l.targets = {marked_detection(*f.model, 0, T, states[k], false)};
    r.targets = {marked_detection(*f.model, 1, T, states[k],
                                  states[k] == MarkState::kHidden)};
    FramePoses out = loc.locate(l, r);
    ContinuityStats st;
    follow.apply(out, &st);
    ASSERT_EQ(out.targets.size(), 1u);
    EXPECT_EQ(out.targets[0].symmetry,
              states[k] == MarkState::kFound ? "marked" : "continued:marked");
    EXPECT_LT(angle_deg(out.targets[0].rotation(), T.linear()), 1e-6) << k;
    EXPECT_EQ(st.marked, states[k] == MarkState::kFound ? 1 : 0);
  }
}
