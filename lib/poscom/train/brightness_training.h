// Target brightness calibration (thesis 4.2, appendix A): probe readings of
// known targets in many images -> per target and camera the mean, spread,
// range of the ratio and the gradient -> a catalog whose tolerance comes
// from the spread, and the tables of appendix A / table 4.3.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/train/brightness_probe.h"

#include <optional>
#include <string>
#include <vector>

namespace poscom {

/// One target in one image (one "case" of appendix A).
struct TargetMeasurement {
  int id = 0;
  std::string camera;
  /// What the image was (file name, lighting): a row label of table 4.1.
  std::string condition;
  std::vector<BrightnessProbe> probes;
  ProbeStats stats;
};

/// Per target and camera (or pooled over cameras: camera "A+B").
struct TrainedTarget {
  int id = 0;
  std::string camera;
  int measurements = 0;
  int probes = 0;
  double ratio_mean = 0, ratio_stddev = 0, ratio_min = 0, ratio_max = 0;
  double gradient_mean = 0, gradient_min = 0, gradient_max = 0;
  /// Half width of the accepted range (see TrainingOptions).
  double tolerance = 0;
};

struct TrainingOptions {
  /// Range = mean +- max(z(confidence) * stddev, largest deviation of a
  /// probe, min_tolerance): the thesis chose the tolerance from the spread.
  double confidence = 0.999;
  bool cover_samples = true;
  /// Floor of the tolerance: a handful of noise-free probes would otherwise
  /// give a range no real image stays in.
  double min_tolerance = 0.01;
  /// A black offset above this (DN) is reported as non-linear.
  double black_warning_dn = 2.0;
};

/// Per (id, camera) summaries, ordered by id then camera.
std::vector<TrainedTarget>
summarize_by_camera(const std::vector<TargetMeasurement> &m,
                    const TrainingOptions &options);
/// Per id, pooled over cameras.
std::vector<TrainedTarget>
summarize_pooled(const std::vector<TargetMeasurement> &m,
                 const TrainingOptions &options);

/// Catalog of the pooled summaries (ratio, tolerance, ratio_stddev,
/// min_gradient = smallest probe gradient, camera). Throws poscom::Error
/// "trained catalog: ... overlaps ..." when two ranges overlap, or when a
/// target has no valid probe.
Catalog trained_catalog(const std::vector<TrainedTarget> &pooled,
                        const TargetGeometry &geometry = TargetGeometry());

/// Camera linearity from the probes: with a black offset b the measured
/// ratio is r + b (1 - r) / M (M = bright side), so it drifts with the
/// lighting. Fitted per camera over all targets whose M varies.
struct LinearityCheck {
  std::string camera;
  /// Estimated black offset (DN); nullopt without lighting variation.
  std::optional<double> black_offset_dn;
  /// Spread of the bright side over the measurements (max / min of M).
  double lighting_span = 1;
  /// Gamma from the ratios expected for the targets, when given.
  std::optional<double> gamma;
  std::vector<std::string> warnings;
};

/// `expected`: catalog the targets were printed for (ratios in linear
/// intensity) or null; gives the gamma estimate log R / log r.
std::vector<LinearityCheck>
check_linearity(const std::vector<TargetMeasurement> &m,
                const Catalog *expected, const TrainingOptions &options);

/// Appendix A layout: one block per measurement (probe rows: min, max,
/// ratio, gradient; then min / max / avg rows). CSV with a header.
std::string measurements_csv(const std::vector<TargetMeasurement> &m);
/// The same blocks in Markdown, then the summary in table 4.3 layout
/// (per camera min / max / avg, overall, min gradient).
std::string measurements_markdown(const std::vector<TargetMeasurement> &m,
                                  const TrainingOptions &options);

} // namespace poscom
