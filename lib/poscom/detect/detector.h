// The two-stripe target detector (thesis chapter 4.3, docs/detector.md): coarse
// search on scan lines, fine search along each edge, target graph from the
// lines, verification against the target model and identification by the
// brightness ratio.
//
// Vertex labelling rule (the plain target is symmetric under a half turn):
// the printed face is always the one seen, so the model -> image map is
// orientation-reversing (target y points "up" when target x points right);
// of the two half-turn labellings the detector reports the one whose
// stripe 0 centre has the smaller image x (ties: the smaller image y).
// The stereo code resolves the half turn in 3D.
//
// Marked targets (catalog "mark", beyond the thesis; target_mark.h): when
// the mark is read (TargetDetection::mark == kFound) the labelling is the
// one that puts the mark at its model position, so the vertices name the
// target's own corners whatever its rotation; when it is not (kHidden) the
// rule above applies.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/core/detection.h"
#include "poscom/core/edge_lens.h"
#include "poscom/core/pinhole.h"
#include "poscom/core/worker_pool.h"
#include "poscom/detect/frame_placement.h"

#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace poscom {

/// How pixel values relate to light (CONVENTIONS.md "Brightness"):
/// linear = ((value - black) / (white - black)) ^ (1 / gamma).
struct CameraResponse {
  /// Camera gamma; 0.45 for a camera in "video" mode, 1 for linear.
  double gamma = 1.0;
  /// Black level (DN): the value of no light.
  double black_level_dn = 0.0;
  /// White level (DN); 0 = full scale of the image type (255 or 65535).
  /// Set 1023 / 4095 for 10 / 12-bit data in 16-bit words.
  double white_level_dn = 0.0;
};

struct DetectorOptions {
  CameraResponse response;
  /// Report every verified target unnamed (in `unidentified`) and search
  /// the ratio span of any plausible camera response (gamma 0.3-1.6, black
  /// level to 8 % of full scale) instead of the catalog's: the first pass
  /// of a detector whose response is not known yet (auto_response.h).
  bool defer_identification = false;
  /// Intrinsics of the camera: edge points are undistorted before the line
  /// fit (edges are straight only there) and vertices mapped back to
  /// distorted pixels. Without it lines are fitted in raw pixels.
  std::optional<PinholeCamera> camera;
  /// Any other camera model's lens correction (the thesis DLT's polynomial,
  /// from edge_lens() of lib/poscom/stereo/stereo_model.h); used when
  /// `camera` is not set.
  std::shared_ptr<const EdgeLens> lens;

  // Coarse search.
  /// Every k-th row and column is scanned: smaller finds smaller targets,
  /// larger is faster (an edge needs ~2 scan-line hits).
  int scan_spacing_px = 6;
  /// N of the N x 1 window in which a seed must be the gradient maximum.
  int gradient_window_px = 5;
  /// Minimum central-difference gradient (linear intensity, full scale 1)
  /// of a seed. Lower finds dim, low-contrast targets, costs more traces.
  double min_gradient = 0.012;
  /// Distance (px) from the seed at which the two side brightnesses are
  /// probed.
  int probe_offset_px = 4;
  /// Seed ratio may lie this far outside the catalog's ratio span; one
  /// probe is noisy.
  double seed_ratio_slack = 0.08;
  /// Each side of a seed must be flat: the dark side over 3 px around its
  /// probe, the bright side over those and one pixel farther out; range
  /// <= max(seed_flat_floor, seed_flat_fraction * side step). Rejects
  /// photo texture; the floor keeps dim, noisy targets (read noise).
  double seed_flat_fraction = 0.12;
  double seed_flat_floor = 0.02;

  // Fine search.
  /// Half width (px, along the normal) of the blurred edge transition;
  /// profile levels are taken beyond it. Covers blur sigma up to ~0.9 px.
  double edge_halfwidth_px = 2.0;
  /// Half width (px, across the edge) of the window whose normalised sum
  /// gives the sub-pixel position (edge_halfwidth_px if that is smaller). It
  /// may cut the transition's faint tails (at sigma 0.7 px, +-1.2 px window
  /// rounds to +-2 px: 99.6 % of the step) and sums fewer noisy samples: vertex
  /// RMS 0.032 px at noise sigma 2 DN, 0.041 px with the full +-2 px window
  /// (both measured without the homography step).
  double integration_halfwidth_px = 1.2;
  /// Minimum step between the side levels (linear intensity).
  double min_contrast = 0.009;
  /// Refine each verified target's six lines from all the pixels across
  /// them (a blurred-step model, edge_fit.h) rather than from the edge
  /// points alone: vertex RMS 0.0086 px on the plain recall class, 0.0157
  /// without (the bound is 0.005), for about 0.25 ms per target.
  bool edge_model_fit = true;
  /// Without a lens correction (no `camera`, no `lens`), measure each
  /// target's own radial lens term from its pixels and refine it where its
  /// edges bend (radial_term.h): vertex RMS 0.036 -> 0.015 px
  /// on the distorted recall class (k1 -0.25..0.25), 0.044 -> 0.011 px on
  /// the thesis camera close up; 0.0085 -> 0.0087 px on the plain class.
  bool target_radial_term = true;
  /// A traced point may be this far (px) from the position predicted by
  /// the edge so far.
  double trace_max_deviation_px = 1.0;
  /// A traced point's ratio may differ this much from the seed's.
  double trace_ratio_tolerance = 0.12;
  /// A traced point's side levels may differ this much (fraction of the
  /// bright level) from the running levels of the edge.
  double trace_level_tolerance = 0.1;
  /// Consecutive failed steps that end a trace (bridges small defects).
  int trace_max_gap = 2;
  /// Segments with fewer points are dropped.
  int min_segment_points = 6;
  /// Side levels are averaged over this many neighbouring points (each
  /// way) before the sub-pixel position is computed: less noise.
  int level_smoothing_points = 20;
  /// Linear level above which a pixel counts as saturated (no ratio).
  double saturation_level = 0.985;
  /// Look for targets whose card is saturated (they give no ratio and are
  /// never named) and report them in ViewDetections::saturated, so that a
  /// user hears "lower exposure or gain" instead of seeing targets vanish.
  /// Costs time only where the coarse search meets edges with a saturated
  /// bright side (the fine search and verification of those).
  bool report_saturated = true;
  /// A found target whose card is darker than this (linear) is counted as
  /// dim: identification and vertices get noisy, more light would help.
  double dim_level = 0.08;

  // Target graph and verification.
  /// Lines of one set may differ this much in direction (perspective).
  double max_parallel_deg = 20.0;
  /// Points farther than this from a model line are not its support.
  double support_distance_px = 0.8;
  /// Each of the 6 model lines needs support over this fraction of its
  /// visible length, else the hypothesis is rejected (hidden edge).
  double min_edge_coverage = 0.25;
  /// RMS distance of the 8 vertices from the best model homography (the
  /// edge points' fit before the edge model fit may reach 1.4 px, or this
  /// when larger; a target's score halves its fit term at 0.35 px whatever
  /// this is).
  double max_homography_rms_px = 0.35;
  /// After the edge model fit a residual above residual_floor_px must also
  /// be explained by the image noise: at most max_residual_sigmas times the
  /// lines' standard error. A shadow boundary along an edge bends the
  /// fitted line, and such targets (0.12-0.3 px, vertices 0.6-4 px off)
  /// are rejected; found targets of every other recall class stay under
  /// the floor (lens curvature with no intrinsics: 0.09 px) or the
  /// multiple (3 DN of noise on the palest id: 1.7).
  double residual_floor_px = 0.1;
  double max_residual_sigmas = 4.0;
  /// Fraction of the photometric samples (stripes dark, gap and surround
  /// bright, through the homography) that must agree.
  double min_photometric_agreement = 0.85;
  /// Largest distance (px) between two sides of one stripe: bounds the
  /// search of the target graph on busy images. 0: 45 % of the image's
  /// larger side (at least 160 px), so a target filling most of the
  /// picture is still found (stripes 256 px wide, 512 long at 1280x1024).
  double max_stripe_span_px = 0.0;
  /// Smallest accepted stripe width in the image (px).
  double min_stripe_width_px = 8.0;

  // Symmetry mark (marked catalog entries only).
  /// The mark is seen at a position when the mean inside its square is
  /// below this fraction of the median around it (the reverse for
  /// light-on-dark cards); printed black it measures ~0.05-0.3.
  double mark_max_ratio = 0.6;
  /// ... and the other position, its half-turn image, must be plain: above
  /// this. Else the mark counts as hidden and the labelling rule applies.
  double mark_min_plain_ratio = 0.85;

  // Work bounds: a frame full of stripe-like texture (blinds, a grille, a
  // printed pattern) makes thousands of plausible stripe sides; without a
  // bound one 640x480 frame took 29 s. Real photographs need at most
  // ~0.6 M graph tests and ~3300 hypotheses (91 opencv-doc images).
  /// Side pairs (and, separately, pairs of pairs) examined per frame.
  long max_graph_tests = 2000000;
  /// Target hypotheses verified per frame.
  int max_hypotheses = 10000;

  /// Threads one detection uses (1..64; the calling thread is one of
  /// them): the coarse search's bands of scan lines, the fine search's
  /// bands of rows (traced ahead), each stripe's verification and edge
  /// model fit, and a Tracker's regions are shared out. The results and
  /// the stats' counts are the same for any number. A `lens` is then called
  /// from several threads at once: it must be thread-safe (the project's
  /// are; they are const).
  int threads = 1;
};

/// Why a hypothesis was not reported.
enum class DetectorRejection {
  kMissingEdge,        ///< a model line has too little support
  kBadGeometry,        ///< degenerate or mirrored vertex layout
  kHomographyResidual, ///< vertices do not fit the model
  kPhotometric,        ///< stripes/gap/surround not dark/bright as modelled
  kRatioUnmatched,     ///< measured ratio fits no catalog entry
  kSaturated,          ///< bright side saturated: ratio unusable
  kDuplicate,          ///< same target found from another stripe
  kOutsideImage,       ///< vertices outside the image
};
constexpr int kDetectorRejectionCount = 8;
const char *to_string(DetectorRejection r);

struct DetectorStats {
  int scan_lines = 0;
  int seeds = 0;
  /// Seeds on an edge already traced from another seed.
  int seeds_already_traced = 0;
  int edge_points = 0;
  int segments = 0;
  int stripe_candidates = 0;
  int hypotheses = 0;
  /// Hypotheses dropped by the cheap photometric test before the refit.
  int quick_rejected = 0;
  /// A work bound was reached (max_graph_tests, max_hypotheses): the
  /// frame's result may be incomplete, never wrong.
  bool graph_truncated = false;
  bool hypotheses_truncated = false;
  std::array<int, kDetectorRejectionCount> rejections{};
  int targets = 0;
  /// Targets whose card is saturated (ViewDetections::saturated).
  int saturated_targets = 0;
  /// Targets found (named or not) whose card is below dim_level.
  int dim_targets = 0;
  /// Targets found whose edges a lens bends, refined with their own radial
  /// term (DetectorOptions::target_radial_term): a calibration would
  /// correct them exactly.
  int curved_targets = 0;
  /// Estimated sensor noise sigma (DN of the image type; noise_estimate.h).
  double noise_dn = 0;
  double coarse_ms = 0, fine_ms = 0, graph_ms = 0, verify_ms = 0, total_ms = 0;

  /// Adds the counts and times of another detection (the tracker's
  /// regions of one frame).
  void add(const DetectorStats &other);

  int rejected(DetectorRejection r) const {
    return rejections[static_cast<int>(r)];
  }
  void reject(DetectorRejection r) { ++rejections[static_cast<int>(r)]; }
};

/// The side levels of one target's edge points in raw values (DN of the
/// image type, before the camera response): what the response estimate
/// needs to re-read the target under another response.
struct TargetLevels {
  std::vector<float> dark_dn, bright_dn;
};

/// Per target of a ViewDetections, in the same order.
struct DetectionEvidence {
  std::vector<TargetLevels> targets, unidentified;
  /// The white level the values are relative to (255, 65535 or set).
  double white_dn = 255;
};

class Detector {
public:
  /// Throws poscom::Error for an empty catalog, a light-on-dark entry (the
  /// detector finds dark stripes only) or bad options.
  explicit Detector(Catalog catalog, DetectorOptions options = {});

  /// image: CV_8UC1 or CV_16UC1, or CV_8UC2 whose channel 0 is read (the
  /// luma of packed 4:2:2: YUY2 as is, UYVY from its second byte); any
  /// stride; never modified or copied.
  /// Throws poscom::Error for an empty image or an unsupported type.
  /// Thread-safe: const. With options.threads > 1, concurrent calls share
  /// the detector's threads: the one that comes second runs on its own
  /// thread alone.
  /// `placement`: where `image` lies in its camera's frame when it is a
  /// region of it (the tracker's); by default the image is the frame.
  ViewDetections detect(const cv::Mat &image, DetectorStats *stats = nullptr,
                        DetectionEvidence *evidence = nullptr,
                        const FramePlacement *placement = nullptr) const;

  const Catalog &catalog() const { return catalog_; }
  const DetectorOptions &options() const { return options_; }
  /// The threads of options.threads (shared by the copies of a detector).
  const WorkerPool &pool() const { return *pool_; }

private:
  Catalog catalog_;
  DetectorOptions options_;
  std::shared_ptr<const WorkerPool> pool_;
  /// Linearisation tables for 8-bit and 16-bit values (camera response).
  std::vector<float> lut8_, lut16_;
};

} // namespace poscom
