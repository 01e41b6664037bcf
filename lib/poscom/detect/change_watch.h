// Where a frame changed since the previous one: the places a target may
// have entered the view (through an edge, from behind an occluder), for a
// tracker that does not detect the whole frame every frame. A fixed camera
// in a cell sees a still background, so a change no tracked target
// explains is worth a detection there; a moving camera changes everything,
// and the tracker then leaves it to its periodic full scan.
//
// Cheap by sampling: every 8th pixel of every 8th row, compared in cells
// of 32 x 32 px (16 samples each).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace poscom {

struct ChangeWatchOptions {
  /// Side (px) of the cells compared; a multiple of sample_step_px.
  int cell_px = 32;
  int sample_step_px = 8;
  /// A cell has changed when the mean absolute difference of its samples
  /// exceeds this fraction of full scale. Read noise of 2 DN gives a mean
  /// of 2.3 DN (0.009 of 255); a card edge moving across a cell tens of DN.
  double threshold = 0.03;
};

class ChangeWatch {
public:
  explicit ChangeWatch(ChangeWatchOptions options = {});

  /// Compares `image` (CV_8UC1, CV_16UC1, or CV_8UC2 read in channel 0)
  /// with the previous frame given and keeps it for the next call. The
  /// cells (CV_8UC1, 1 = changed, ceil(rows / cell) x ceil(cols / cell));
  /// empty on the first frame and when the size or type changes.
  cv::Mat update(const cv::Mat &image);
  void reset();
  const ChangeWatchOptions &options() const { return options_; }

private:
  ChangeWatchOptions options_;
  cv::Mat previous_, current_; // the samples, CV_32FC1, full scale 1
  int type_ = -1;
  cv::Size size_;
};

/// Bounding boxes (px, clipped to `frame`) of the 8-connected groups of
/// changed cells, after clearing every cell that touches one of
/// `explained` (the tracked targets' old and new places).
std::vector<cv::Rect> changed_regions(cv::Mat cells, int cell_px,
                                      const std::vector<cv::Rect> &explained,
                                      const cv::Size &frame);

} // namespace poscom
