// The symmetry mark (docs/target.md "Mark"): on the same seeded renders with
// and without the mark, the mark fixes the labelling over rotation 0-360 deg
// and tilt 0-60 deg, costs no recognition or vertex accuracy, and never
// names a plain card's labelling or makes a target on photographs.
#include "detect_scenes.h"
#include "image_io.h"
#include "poscom/core/error.h"
#include "poscom/detect/tracker.h"
#include "test_env.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

Catalog marked(const Catalog &plain) {
  std::vector<CatalogEntry> entries = plain.entries();
  for (auto &e : entries)
    e.geometry.mark = e.geometry.default_mark();
  return Catalog(entries, "marked thesis catalog");
}

// A small camera: one card fills most of it, so each frame is cheap.
PinholeCamera small_camera() {
  PinholeCamera c;
  c.width = 400;
  c.height = 320;
  c.K << 600, 0, 199.6, 0, 600.3, 159.4, 0, 0, 1;
  return c;
}

// Whether the detection's labelling is the truth's (not its half turn).
bool labelled_as_truth(const TargetDetection &d, const TargetTruth &t) {
  double same = 0, turned = 0;
  for (int i = 0; i < 8; ++i) {
    same += (d.vertices_px[i] - t.vertices_px[i]).squaredNorm();
    turned += (d.vertices_px[TargetGeometry::kHalfTurn[i]] - t.vertices_px[i])
                  .squaredNorm();
  }
  return same < turned;
}

const TargetDetection *nearest(const ViewDetections &v, const TargetTruth &t) {
  for (const auto &d : v.targets)
    if ((d.center_px - t.center_px).norm() <= 10)
      return &d;
  return nullptr;
}

struct Tally {
  int frames = 0, recognised = 0, vertices = 0, found = 0, hidden = 0,
      truth_labelled = 0, wrong_id = 0, false_targets = 0;
  double ss = 0, ms = 0;

  void add(const ViewDetections &v, const TargetTruth &t, int id,
           const DetectorStats &st) {
    ++frames;
    ms += st.total_ms;
    false_targets += unmatched_detections({t}, v);
    const TruthMatch m = match_truth(t, v);
    if (!m.found)
      return;
    if (m.id != id) {
      ++wrong_id;
      return;
    }
    ++recognised;
    for (const auto &e : m.error_px) {
      ss += e.squaredNorm();
      ++vertices;
    }
    const TargetDetection *d = nearest(v, t);
    found += d->mark == MarkState::kFound;
    hidden += d->mark == MarkState::kHidden;
    truth_labelled += labelled_as_truth(*d, t);
  }
  double recognition() const { return double(recognised) / frames; }
  double rms() const { return std::sqrt(ss / std::max(1, vertices)); }
  double labelling() const { return double(truth_labelled) / recognised; }
};

TEST(TargetMark, FixesTheLabellingAndCostsNothing) {
  const Catalog plain = Catalog::thesis_default(), mark = marked(plain);
  const Detector plain_det(plain), mark_det(mark);
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> u(0, 1);
  const int frames = 1500 / kInstrumentedDivisor;
  Tally with, without, plain_card;
  for (int f = 0; f < frames; ++f) {
    const int k = f % int(plain.size());
    // Stripes 15-34 px wide; the mark's square 4.6-10 px before the tilt.
    const double z = 450 + 550 * u(rng);
    const double inplane = 360 * u(rng), tilt = 60 * u(rng),
                 axis = 360 * u(rng);
    const Eigen::Vector3d at(0.03 * z * (u(rng) - 0.5),
                             0.03 * z * (u(rng) - 0.5), z);
    Scene s = one_camera_scene(small_camera());
    s.conditions.blur_sigma_px = 0.7;
    s.conditions.read_noise_dn = 2.0;
    s.conditions.seed = 9000 + f;
    s.targets = {
        make_target(mark.entries()[k], card_pose(at, inplane, tilt, axis))};
    const RenderedView vm = render_view(s, 0);
    s.targets[0].geometry.mark = TargetMark{};
    const RenderedView vp = render_view(s, 0);
    const int id = plain.entries()[k].id;
    DetectorStats st;
    const ViewDetections dm = mark_det.detect(vm.image, &st);
    with.add(dm, vm.truth[0], id, st);
    const ViewDetections dp = plain_det.detect(vp.image, &st);
    without.add(dp, vp.truth[0], id, st);
    // A plain card under the marked catalog: no mark may be read.
    plain_card.add(mark_det.detect(vp.image, &st), vp.truth[0], id, st);
  }
  printf("%d frames, rotation 0-360 deg, tilt 0-60 deg, stripes 15-34 px\n",
         frames);
  printf("marked: recognised %d (%.2f %%), vertex RMS %.4f px, mark found %d "
         "hidden %d, labelled as the truth %d (%.3f %% of located), "
         "detection %.2f ms/frame\n",
         with.recognised, 100 * with.recognition(), with.rms(), with.found,
         with.hidden, with.truth_labelled, 100 * with.labelling(),
         with.ms / frames);
  printf("plain:  recognised %d (%.2f %%), vertex RMS %.4f px, labelled as "
         "the truth %d (%.1f %%, the rule), detection %.2f ms/frame\n",
         without.recognised, 100 * without.recognition(), without.rms(),
         without.truth_labelled, 100 * without.labelling(),
         without.ms / frames);
  printf("plain cards, marked catalog: recognised %d, mark found %d, "
         "hidden %d\n",
         plain_card.recognised, plain_card.found, plain_card.hidden);
  EXPECT_GE(with.labelling(), 0.999);
  EXPECT_GE(with.recognition(), 0.95 * without.recognition());
  EXPECT_LE(with.rms(), 1.05 * without.rms());
  EXPECT_EQ(with.wrong_id, 0);
  EXPECT_EQ(with.false_targets, 0);
  EXPECT_EQ(plain_card.found, 0);
  EXPECT_EQ(without.found + without.hidden, 0); // plain catalog: kNone
}

// A mark too small to read, or its square covered, is hidden: the rule.
TEST(TargetMark, UnreadableMarkFallsBackToTheRule) {
  const Catalog mark = marked(Catalog::thesis_default());
  const Detector det(mark);
  Scene s = one_camera_scene(small_camera());
  s.conditions.blur_sigma_px = 0.7;
  const CatalogEntry &e = mark.entries()[3];
  s.targets = {make_target(e, card_pose({0, 0, 500}, 200, 10, 30))};
  {
    const ViewDetections d = det.detect(render_view(s, 0).image);
    ASSERT_EQ(d.targets.size(), 1u);
    EXPECT_EQ(d.targets[0].mark, MarkState::kFound);
  }
  // A dark paper strip over the other position (both look marked), then a
  // white one over the mark (neither does): no labelling is told.
  const RenderTarget &t = s.targets[0];
  auto square_px = [&](double x, double y, double factor) {
    ImagePolygon p;
    p.factor = factor;
    const double h = 0.75 * e.geometry.mark.size_mm;
    for (const auto &c : {Eigen::Vector2d(-h, -h), Eigen::Vector2d(h, -h),
                          Eigen::Vector2d(h, h), Eigen::Vector2d(-h, h)})
      p.vertices_px.push_back(*s.cameras[0].intrinsics.project(
          t.T_world_target * Eigen::Vector3d(x + c.x(), y + c.y(), 0)));
    return p;
  };
  const TargetMark &m = e.geometry.mark;
  for (const ImagePolygon &cover :
       {square_px(-m.x_mm, -m.y_mm, 0.03), square_px(m.x_mm, m.y_mm, 0.85)}) {
    Scene covered = s;
    covered.conditions.occluders = {cover};
    const ViewDetections d = det.detect(render_view(covered, 0).image);
    ASSERT_EQ(d.targets.size(), 1u);
    EXPECT_EQ(d.targets[0].mark, MarkState::kHidden);
  }
  // Far away: the square is ~2 px.
  s.targets[0].T_world_target.translation() = Eigen::Vector3d(0, 0, 2200);
  {
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = det.detect(v.image);
    if (!d.targets.empty())
      EXPECT_NE(d.targets[0].mark, MarkState::kFound);
  }
}

// Tracked frames (the detector on a crop of the card) read the mark as the
// full frames do: a target turning through a whole turn keeps the truth's
// labelling in every frame.
TEST(TargetMark, TrackedFramesReadTheMark) {
  const Catalog mark = marked(Catalog::thesis_default());
  const Detector det(mark);
  Tracker tracker(det);
  int frames = 0, truth_labelled = 0;
  for (int f = 0; f < 90; ++f) {
    Scene s = one_camera_scene(small_camera());
    s.conditions.blur_sigma_px = 0.7;
    s.conditions.read_noise_dn = 2.0;
    s.conditions.seed = 40 + f;
    s.targets = {make_target(mark.entries()[2],
                             card_pose({5, -3, 520}, 4.0 * f, 35, 20 + f))};
    const RenderedView v = render_view(s, 0);
    const ViewDetections d = tracker.track(v.image);
    if (d.targets.empty())
      continue; // the detector's recall, not the mark's (full frames too)
    EXPECT_EQ(d.targets[0].mark, MarkState::kFound) << "frame " << f;
    ++frames;
    truth_labelled += labelled_as_truth(d.targets[0], v.truth[0]);
  }
  printf("tracked: found in %d of 90 frames, labelled as the truth %d\n",
         frames, truth_labelled);
  EXPECT_GE(frames, 45); // full detections of these frames: 55
  EXPECT_EQ(truth_labelled, frames);
}

TEST(TargetMark, NoFalseTargetsOnPhotographs) {
  const Detector det(marked(Catalog::thesis_default()));
  const char *const photos[] = {
      "aero1.jpg",    "aero3.jpg",      "apple.jpg",        "baboon.jpg",
      "blox.jpg",     "board.jpg",      "box_in_scene.png", "building.jpg",
      "cards.png",    "chessboard.png", "fruits.jpg",       "graf1.png",
      "home.jpg",     "leuvenA.jpg",    "left01.jpg",       "messi5.jpg",
      "pic1.png",     "pic3.png",       "smarties.png",     "stuff.jpg",
      "sudoku.png",   "HappyFish.jpg",  "notes.png",        "rubberwhale1.png",
      "butterfly.jpg"};
  int images = 0, targets = 0, saturated = 0;
  for (const char *name : photos) {
    cv::Mat img;
    try {
      img = load_gray_image(photo_dir() + "/" + name);
    } catch (const Error &e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    ++images;
    const ViewDetections d = det.detect(img);
    targets += int(d.targets.size());
    saturated += int(d.saturated.size());
    for (const auto &t : d.targets)
      ADD_FAILURE() << name << ": false target id " << t.id;
  }
  printf("marked catalog: %d false targets, %d saturated on %d photographs\n",
         targets, saturated, images);
  EXPECT_GE(images, 20);
  EXPECT_EQ(targets, 0);
  EXPECT_EQ(saturated, 0);
}

} // namespace
} // namespace poscom
