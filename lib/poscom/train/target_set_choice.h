// Choosing the set of targets that cannot be confused (thesis 4.2: "the
// brightness fields that are characteristic to each target not to intersect
// each other").
//
// Rule (documented for users in tools/poscom-choose --help):
//  - every candidate's samples are pooled over all cameras and conditions;
//  - a sample farther than `outlier_robust_sigmas` robust sigmas
//    (1.4826 * MAD, floored at `mad_floor`) from the candidate's median is an
//    outlier: reported, not used (thesis table 4.1 target 12 row 7 reads
//    0.857 where its neighbours read 0.65..0.69: an OCR slip for 0.657);
//  - a candidate's range is mean +- h with h = max(z * stddev, largest
//    |sample - mean|): the z of the two-sided `confidence`, widened to cover
//    every kept sample, so that neither the Gaussian model nor the data
//    alone can put a reading outside it;
//  - the chosen set is the largest whose ranges are pairwise disjoint; among
//    equally large sets, the one whose worst adjacent separation is largest.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/train/ratio_table.h"

#include <string>
#include <vector>

namespace poscom {

struct TargetSetOptions {
  /// Probability that a reading of a target falls inside its own range
  /// (two-sided Gaussian). 0.999 -> z = 3.29.
  double confidence = 0.999;
  /// Samples beyond this many robust sigmas from the median are outliers.
  /// 5 keeps every plausible reading of the thesis tables (the widest
  /// legitimate one, table 4.2 target 8 row 7, sits at 3.7).
  double outlier_robust_sigmas = 5.0;
  /// Smallest robust sigma used for the outlier test, so that a candidate
  /// measured with nearly identical values does not reject normal noise.
  double mad_floor = 0.002;
  /// Widen each range to cover all kept samples (empirical min..max).
  bool cover_samples = true;
  /// Extra demand on the chosen set: adjacent separation at least this many
  /// sigmas (see PairReport::separation_sigmas). 0 = disjoint ranges only.
  double min_separation_sigmas = 0.0;
};

/// One reading of a candidate.
struct RatioSample {
  std::string camera;
  std::string condition;
  double ratio = 0.0;
};

/// A reading left out, with how far it was from the median.
struct RatioOutlier {
  RatioSample sample;
  double robust_sigmas = 0.0;
};

/// Summary of one candidate for one camera (table 4.3 columns).
struct CameraRatioStats {
  std::string camera;
  int samples = 0;
  double mean = 0, stddev = 0, min = 0, max = 0;
};

struct CandidateStats {
  int id = 0;
  int samples = 0;
  double mean = 0, stddev = 0, min = 0, max = 0;
  /// Half width of the range at the stated confidence (see the rule).
  double half_width = 0;
  std::vector<CameraRatioStats> per_camera;
  /// The samples used (outliers removed) and the ones left out.
  std::vector<RatioSample> kept_samples;
  std::vector<RatioOutlier> outliers;
  double range_min() const { return mean - half_width; }
  double range_max() const { return mean + half_width; }
};

/// Two targets adjacent in ratio order.
struct PairReport {
  int lower_id = 0, upper_id = 0;
  /// (mean_upper - mean_lower) / (stddev_lower + stddev_upper): how many
  /// sigmas each target is from the threshold that balances both errors.
  double separation_sigmas = 0;
  /// range_min(upper) - range_max(lower); negative when they overlap.
  double range_gap = 0;
  bool overlap = false;
  /// Gaussian model: probability that a reading of the lower target falls
  /// in the upper's range, and the reverse.
  double p_lower_read_as_upper = 0;
  double p_upper_read_as_lower = 0;
  /// Samples of either target that fall in the other's range (data).
  int samples_in_other_range = 0;
};

struct SetReport {
  std::vector<int> ids; // in ratio order
  std::vector<PairReport> pairs;
  bool any_overlap = false;
  double worst_separation_sigmas = 0;
  /// Mean over the set's targets of the probability that one reading is
  /// taken for another target of the set (Gaussian model).
  double confusion_rate = 0;
};

struct TargetSetStats {
  int candidates = 0;
  int samples = 0;
  int outliers = 0;
  double z = 0; // of the confidence
};

/// Two-sided z of a confidence in (0, 1): P(|N(0,1)| <= z) = confidence.
double two_sided_z(double confidence);

/// Pool the tables per candidate id. Throws poscom::Error on an empty input
/// or a confidence outside (0, 1).
std::vector<CandidateStats>
candidate_statistics(const std::vector<RatioTable> &tables,
                     const TargetSetOptions &options,
                     TargetSetStats *stats = nullptr);

/// Report a given set (e.g. the thesis's 1, 4, 6, 8, 10, 12, 14). Throws
/// poscom::Error naming an id that is not a candidate.
SetReport evaluate_target_set(const std::vector<CandidateStats> &candidates,
                              const std::vector<int> &ids);

/// The largest set with pairwise disjoint ranges (ties: best worst
/// separation). Empty input gives an empty set.
SetReport choose_target_set(const std::vector<CandidateStats> &candidates,
                            const TargetSetOptions &options);

/// Catalog of a set: ratio = pooled mean, tolerance = half width,
/// ratio_stddev, camera = the cameras joined by '+'. Throws poscom::Error
/// (the catalog's overlap message) when ranges overlap.
Catalog catalog_for_set(const std::vector<CandidateStats> &candidates,
                        const std::vector<int> &ids,
                        const TargetGeometry &geometry = TargetGeometry());

} // namespace poscom
