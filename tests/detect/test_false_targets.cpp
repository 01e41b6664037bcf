// False targets: none on real photographs without targets (Debian's
// opencv-doc examples) and none on the renderer's clutter backgrounds.
#include "detect_scenes.h"
#include "image_io.h"
#include "poscom/core/error.h"
#include "test_env.h"

#include <gtest/gtest.h>

namespace poscom {
namespace {

using namespace poscom::test;

// Photographs and drawings with no two-stripe target in them (checked by
// eye): buildings, faces, fruit, chessboards, text, a sudoku grid.
const char *const kPhotos[] = {"aero1.jpg",        "aero3.jpg",
                               "apple.jpg",        "baboon.jpg",
                               "basketball1.png",  "blox.jpg",
                               "board.jpg",        "box.png",
                               "box_in_scene.png", "building.jpg",
                               "butterfly.jpg",    "cards.png",
                               "chessboard.png",   "fruits.jpg",
                               "graf1.png",        "home.jpg",
                               "leuvenA.jpg",      "left01.jpg",
                               "left05.jpg",       "messi5.jpg",
                               "orange.jpg",       "pic1.png",
                               "pic3.png",         "smarties.png",
                               "starry_night.jpg", "stuff.jpg",
                               "sudoku.png",       "HappyFish.jpg",
                               "notes.png",        "rubberwhale1.png",
                               "squirrel_cls.jpg", "licenseplate_motion.jpg"};

TEST(FalseTargets, RealPhotographs) {
  const Detector det(Catalog::thesis_default());
  int images = 0, false_targets = 0, false_saturated = 0, unidentified = 0;
  for (const char *name : kPhotos) {
    const std::string path = photo_dir() + "/" + name;
    cv::Mat img;
    try {
      img = load_gray_image(path);
    } catch (const Error &e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    ++images;
    const ViewDetections d = det.detect(img);
    false_targets += static_cast<int>(d.targets.size());
    for (const auto &t : d.targets)
      ADD_FAILURE() << name << ": false target id " << t.id << " at "
                    << t.center_px.transpose();
    // A "saturated target" warning on a photograph would send the user to
    // the exposure for nothing.
    false_saturated += static_cast<int>(d.saturated.size());
    for (const auto &t : d.saturated)
      ADD_FAILURE() << name << ": false saturated target at "
                    << t.center_px.transpose();
    unidentified += static_cast<int>(d.unidentified.size());
  }
  printf("false targets: %d, false saturated targets: %d, unidentified "
         "target shapes: %d, on %d photographs\n",
         false_targets, false_saturated, unidentified, images);
  EXPECT_GE(images, 20);
  EXPECT_EQ(false_targets, 0);
  EXPECT_EQ(false_saturated, 0);
}

TEST(FalseTargets, ClutterBackgrounds) {
  const Detector det(Catalog::thesis_default());
  int false_targets = 0;
  const int frames = 20;
  for (int f = 0; f < frames; ++f) {
    Scene s = one_camera_scene(test_camera(false));
    s.conditions.clutter_count = 60;
    s.conditions.blur_sigma_px = 0.7;
    s.conditions.read_noise_dn = 2.0;
    s.conditions.seed = 700 + f;
    if (f % 2) // every other frame also on a real photograph
      s.conditions.background_image = photo_dir() + "/" + kPhotos[f];
    const RenderedView v = render_view(s, 0);
    false_targets += static_cast<int>(det.detect(v.image).targets.size());
  }
  printf("false targets: %d on %d clutter frames\n", false_targets, frames);
  EXPECT_EQ(false_targets, 0);
}

} // namespace
} // namespace poscom
