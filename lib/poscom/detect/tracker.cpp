#include "poscom/detect/tracker.h"

#include "poscom/core/error.h"
#include "poscom/detect/change_watch.h"
#include "poscom/detect/crop_lens.h"
#include "poscom/detect/tracker_regions.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>

namespace poscom {

const char *to_string(TrackerStats::FullScan f) {
  switch (f) {
  case TrackerStats::FullScan::kNone:
    return "none";
  case TrackerStats::FullScan::kFirst:
    return "first";
  case TrackerStats::FullScan::kPeriod:
    return "period";
  case TrackerStats::FullScan::kLoss:
    return "loss";
  case TrackerStats::FullScan::kChange:
    return "change";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;
using FullScan = TrackerStats::FullScan;

// The three lists of a ViewDetections, in this order.
enum Kind { kNamed, kUnidentified, kSaturated };
constexpr int kKinds = 3;
std::vector<TargetDetection> &list(ViewDetections &d, int kind) {
  return kind == kNamed          ? d.targets
         : kind == kUnidentified ? d.unidentified
                                 : d.saturated;
}
std::vector<TargetLevels> *levels(DetectionEvidence *e, int kind) {
  if (!e || kind == kSaturated)
    return nullptr;
  return kind == kNamed ? &e->targets : &e->unidentified;
}

void check_options(const TrackerOptions &o) {
  auto fail = [](const char *field, const char *problem) {
    throw Error(std::string("tracker options: ") + field + ": " + problem);
  };
  if (o.full_scan_period < 1)
    fail("full_scan_period", "must be >= 1");
  if (!(o.predicted_margin_px >= 0 && o.predicted_margin_px <= 1000))
    fail("predicted_margin_px", "must be in [0, 1000]");
  if (!(o.max_motion_px >= 0 && o.max_motion_px <= 1000))
    fail("max_motion_px", "must be in [0, 1000]");
  if (!(o.max_watch_area_fraction >= 0 && o.max_watch_area_fraction <= 1))
    fail("max_watch_area_fraction", "must be in [0, 1]");
  if (!(o.max_rotation_deg >= 0 && o.max_rotation_deg <= 90))
    fail("max_rotation_deg", "must be in [0, 90]");
}

struct Track {
  int kind = kNamed;
  int id = -1;
  Vertices vertices;
  Vertices velocity; // px per frame, zero for a new track
  const TargetGeometry *geometry = nullptr;

  Vertices predicted() const {
    Vertices p;
    for (int i = 0; i < 8; ++i)
      p[i] = vertices[i] + velocity[i];
    return p;
  }
};

// One detection of the frame, in frame pixels, with where it came from.
struct Found {
  int kind = kNamed;
  TargetDetection det;
  TargetLevels levels;
  cv::Rect region;         // the region searched (the frame on a full scan)
  double clearance = 0;    // of its vertices from the region's inner edges
  int track = -1;          // matched track
  bool reacquired = false; // a lost track's id, found elsewhere
};

} // namespace

struct Tracker::Impl {
  std::shared_ptr<const Detector> owned;
  const Detector *detector = nullptr;
  TrackerOptions options;
  // With lens correction the regions are detected by copies of the
  // detector whose lens corrects at frame positions: one per thread of the
  // detector's pool (a crop lens holds its crop's origin), each taken from
  // `free_crops` for the duration of one region.
  std::vector<std::shared_ptr<CropLens>> crop_lenses;
  std::vector<std::unique_ptr<Detector>> crop_detectors;
  std::mutex crop_mutex;
  std::vector<int> free_crops;
  std::vector<Track> tracks;
  ChangeWatch change_watch;
  long frames_since_full = -1; // -1: no frame yet
  cv::Size last_size;

  void reset() {
    tracks.clear();
    change_watch.reset();
    frames_since_full = -1;
  }

  void init() {
    check_options(options);
    const DetectorOptions &o = detector->options();
    if (corrects_lens(o)) {
      const int w = o.camera ? o.camera->width : o.lens->image_width();
      const int h = o.camera ? o.camera->height : o.lens->image_height();
      for (int t = 0; t < detector->pool().threads(); ++t) {
        crop_lenses.push_back(std::make_shared<CropLens>(o, w, h));
        DetectorOptions co = o;
        co.camera.reset();
        co.lens = crop_lenses.back();
        co.threads = 1; // its regions are the parts of the tracker's job
        crop_detectors.push_back(
            std::make_unique<Detector>(detector->catalog(), co));
        free_crops.push_back(t);
      }
    }
  }

  const TargetGeometry *geometry_of(int id) const {
    const Catalog &c = detector->catalog();
    for (const auto &e : c.entries())
      if (e.id == id)
        return &e.geometry;
    return &c.entries().front().geometry;
  }

  // Where the track's target can be in this frame: its predicted extent
  // grown by `motion_px` and by `rotation_deg` at its size, on the scan
  // grid. Empty when it lies outside the frame.
  cv::Rect region_of(const Track &t, const cv::Size &frame, double motion_px,
                     double rotation_deg) const {
    const RegionExtent e =
        region_extent(detector->options(), t.predicted(), *t.geometry);
    const double grow = motion_px + e.r * rotation_deg * M_PI / 180;
    return grid_aligned(detector->options(), e.x0 - grow, e.y0 - grow,
                        e.x1 + grow, e.y1 + grow, frame);
  }

  // Between full scans: detection where the frame changed and no track
  // explains it (a target entering a still scene), grown by two cells so
  // that the pieces of one card join and its surround is inside (one cell:
  // the entering card of poscom-bench --video found 2 frames later).
  void watch(const cv::Mat &image, const cv::Mat &cells, bool want_evidence,
             std::vector<Found> &found, TrackerStats &st) {
    const cv::Size frame = image.size();
    std::vector<cv::Rect> explained;
    for (const Track &t : tracks) {
      explained.push_back(
          card_box(detector->options(), t.vertices, *t.geometry, frame));
      explained.push_back(
          card_box(detector->options(), t.predicted(), *t.geometry, frame));
    }
    for (const Found &f : found)
      explained.push_back(card_box(detector->options(), f.det.vertices_px,
                                   *geometry_of(f.det.id), frame));
    const int cell = change_watch.options().cell_px;
    std::vector<cv::Rect> rs;
    for (const cv::Rect &c : changed_regions(cells, cell, explained, frame)) {
      const int g = 2 * cell;
      const cv::Rect r =
          grid_aligned(detector->options(), c.x - g, c.y - g, c.x + c.width + g,
                       c.y + c.height + g, frame);
      if (!r.empty())
        rs.push_back(r);
    }
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t i = 0; i < rs.size() && !merged; ++i)
        for (size_t j = i + 1; j < rs.size() && !merged; ++j)
          if (!(rs[i] & rs[j]).empty()) {
            rs[i] |= rs[j];
            rs.erase(rs.begin() + static_cast<long>(j));
            merged = true;
          }
    }
    double area = 0;
    for (const cv::Rect &r : rs)
      area += r.area();
    area /= double(frame.width) * frame.height;
    if (area > options.max_watch_area_fraction) {
      st.watch_skipped = true;
      return;
    }
    const size_t before = found.size();
    detect_regions(image, rs, want_evidence, found, st.detector);
    found.erase(
        std::remove_if(found.begin() + static_cast<long>(before), found.end(),
                       [&](const Found &f) { return !within(f, frame); }),
        found.end());
    drop_duplicates(found);
    st.watch_regions = static_cast<int>(rs.size());
    st.region_area_fraction += area;
  }

  // Whether all the detector read of a target found in `region` lies in
  // it (or beyond the frame's own edges): then the frame gives the same
  // answer. One that reaches past the region was found on a cut view and
  // is looked for again.
  bool within(const Found &f, const cv::Size &frame) const {
    const RegionExtent e = region_extent(detector->options(), f.det.vertices_px,
                                         *geometry_of(f.det.id));
    const cv::Rect &r = f.region;
    return (r.x == 0 || e.x0 >= r.x) && (r.y == 0 || e.y0 >= r.y) &&
           (r.x + r.width == frame.width || e.x1 <= r.x + r.width - 1) &&
           (r.y + r.height == frame.height || e.y1 <= r.y + r.height - 1);
  }

  // Gate for matching a detection to a track: the motion bounds at the
  // card's size.
  double gate_of(const Track &t) const {
    const Vertices p = t.predicted();
    const Eigen::Vector2d c = mean_of(p);
    double r = 0;
    for (const auto &v : p)
      r = std::max(r, (v - c).norm());
    return options.max_motion_px + r * options.max_rotation_deg * M_PI / 180 +
           0.5 * r;
  }

  // The detections in `region` of the image, in frame coordinates.
  void detect_into(const cv::Mat &image, const cv::Rect &region,
                   bool want_evidence, std::vector<Found> &out,
                   DetectorStats &sum) {
    const bool whole = region == cv::Rect(0, 0, image.cols, image.rows);
    const Detector *d = detector;
    int crop = -1;
    if (!whole && !crop_detectors.empty()) {
      {
        std::lock_guard<std::mutex> l(crop_mutex);
        if (free_crops.empty()) // more regions at once than pool threads
          throw Error("tracker: no crop detector free (internal)");
        crop = free_crops.back();
        free_crops.pop_back();
      }
      crop_lenses[crop]->set_origin(region.tl());
      d = crop_detectors[crop].get();
    }
    DetectorStats st;
    DetectionEvidence ev;
    ViewDetections v;
    try {
      const FramePlacement placed{region.x, region.y, image.cols, image.rows};
      v = d->detect(whole ? image : image(region), &st,
                    want_evidence ? &ev : nullptr, &placed);
    } catch (...) {
      release_crop(crop);
      throw;
    }
    release_crop(crop);
    sum.add(st);
    const Eigen::Vector2d shift(region.x, region.y);
    for (int k = 0; k < kKinds; ++k) {
      auto &l = list(v, k);
      const auto *lv = levels(want_evidence ? &ev : nullptr, k);
      for (size_t i = 0; i < l.size(); ++i) {
        Found f;
        f.kind = k;
        f.det = l[i];
        for (auto &p : f.det.vertices_px)
          p += shift;
        f.det.center_px += shift;
        if (lv)
          f.levels = (*lv)[i];
        f.region = region;
        f.clearance = clearance(f.det.vertices_px, region, image.size());
        out.push_back(std::move(f));
      }
    }
  }

  void release_crop(int crop) {
    if (crop < 0)
      return;
    std::lock_guard<std::mutex> l(crop_mutex);
    free_crops.push_back(crop);
  }

  // detect_into for each region, one region per part on the detector's
  // threads; the detections are appended in region order, as one thread
  // would.
  void detect_regions(const cv::Mat &image, const std::vector<cv::Rect> &rs,
                      bool want_evidence, std::vector<Found> &out,
                      DetectorStats &sum) {
    std::vector<std::vector<Found>> found(rs.size());
    std::vector<DetectorStats> stats(rs.size());
    detector->pool().run(static_cast<int>(rs.size()), [&](int i) {
      detect_into(image, rs[i], want_evidence, found[i], stats[i]);
    });
    for (size_t i = 0; i < rs.size(); ++i) {
      sum.add(stats[i]);
      for (Found &f : found[i])
        out.push_back(std::move(f));
    }
  }

  // Greedy nearest matching of the frame's detections to the tracks
  // (predicted centres), within each track's gate.
  void associate(std::vector<Found> &found, std::vector<int> &track_found) {
    struct Pair {
      double d;
      int t, f;
    };
    std::vector<Pair> pairs;
    for (int t = 0; t < static_cast<int>(tracks.size()); ++t) {
      const Eigen::Vector2d c = mean_of(tracks[t].predicted());
      const double gate = gate_of(tracks[t]);
      for (int f = 0; f < static_cast<int>(found.size()); ++f) {
        const double d = (mean_of(found[f].det.vertices_px) - c).norm();
        if (d <= gate)
          pairs.push_back({d, t, f});
      }
    }
    std::sort(pairs.begin(), pairs.end(),
              [](const Pair &a, const Pair &b) { return a.d < b.d; });
    track_found.assign(tracks.size(), -1);
    for (auto &f : found)
      f.track = -1;
    for (const Pair &p : pairs)
      if (track_found[p.t] < 0 && found[p.f].track < 0) {
        track_found[p.t] = p.f;
        found[p.f].track = p.t;
      }
  }

  // Of two detections of one target (overlapping regions), keep the one
  // farther inside its region.
  static void drop_duplicates(std::vector<Found> &found) {
    std::vector<char> drop(found.size(), 0);
    for (size_t i = 0; i < found.size(); ++i)
      for (size_t j = i + 1; j < found.size(); ++j) {
        if (drop[i] || drop[j] || found[i].region == found[j].region)
          continue;
        if (inside_hull(found[i].det.vertices_px, found[j].det.center_px) ||
            inside_hull(found[j].det.vertices_px, found[i].det.center_px))
          drop[found[i].clearance >= found[j].clearance ? j : i] = 1;
      }
    size_t k = 0;
    for (size_t i = 0; i < found.size(); ++i)
      if (!drop[i]) {
        if (k != i) // a self-move would empty the levels
          found[k] = std::move(found[i]);
        ++k;
      }
    found.resize(k);
  }

  // Regions of all tracks; two overlapping regions become their union
  // when that is no larger than the two apart.
  std::vector<cv::Rect> regions(const std::vector<int> &which,
                                const cv::Size &frame, double motion_px,
                                double rotation_deg) const {
    std::vector<cv::Rect> rs;
    for (int t : which) {
      const cv::Rect r = region_of(tracks[t], frame, motion_px, rotation_deg);
      if (!r.empty())
        rs.push_back(r);
    }
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t i = 0; i < rs.size() && !merged; ++i)
        for (size_t j = i + 1; j < rs.size() && !merged; ++j) {
          if ((rs[i] & rs[j]).empty())
            continue;
          const cv::Rect u = rs[i] | rs[j];
          if (u.area() <= rs[i].area() + rs[j].area()) {
            rs[i] = u;
            rs.erase(rs.begin() + static_cast<long>(j));
            merged = true;
          }
        }
    }
    return rs;
  }

  // The frame's detections become the tracks of the next frame.
  void update_tracks(const std::vector<Found> &found, TrackerStats &st) {
    std::vector<Track> next;
    for (const Found &f : found) {
      Track n;
      n.kind = f.kind;
      n.id = f.det.id;
      n.geometry = geometry_of(f.det.id);
      n.vertices = f.det.vertices_px;
      n.velocity.fill(Eigen::Vector2d::Zero());
      if (f.track >= 0) {
        const Track &t = tracks[f.track];
        n.vertices = aligned_to(f.det.vertices_px, t.predicted());
        for (int i = 0; i < 8; ++i)
          n.velocity[i] = n.vertices[i] - t.vertices[i];
        st.id_changes += t.id != n.id || t.kind != n.kind;
      } else if (!f.reacquired) {
        ++st.new_targets;
      }
      next.push_back(n);
    }
    tracks = std::move(next);
  }

  ViewDetections track(const cv::Mat &image, TrackerStats *stats,
                       DetectionEvidence *evidence) {
    const auto t0 = Clock::now();
    TrackerStats st;
    st.tracked = static_cast<int>(tracks.size());
    const cv::Size frame = image.size();
    const cv::Rect whole(0, 0, image.cols, image.rows);
    const bool want_evidence = evidence != nullptr;
    std::vector<Found> found;
    std::vector<int> track_found;
    // Every frame, so that the next one is compared with this one.
    const auto tw = Clock::now();
    const cv::Mat cells =
        options.watch_changes ? change_watch.update(image) : cv::Mat();
    st.watch_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - tw).count();
    if (frames_since_full < 0)
      st.full_scan = FullScan::kFirst;
    else if (frames_since_full + 1 >= options.full_scan_period)
      st.full_scan = FullScan::kPeriod;
    if (st.full_scan == FullScan::kNone) {
      // First where the prediction puts each target (a few px spare),
      // then, for those not found there, with the full motion bounds.
      std::vector<int> which(tracks.size());
      std::iota(which.begin(), which.end(), 0);
      double area = 0;
      for (int stage = 0; stage < 2 && !which.empty(); ++stage) {
        const auto rs =
            stage == 0 ? regions(which, frame, options.predicted_margin_px, 0)
                       : regions(which, frame, options.max_motion_px,
                                 options.max_rotation_deg);
        detect_regions(image, rs, want_evidence, found, st.detector);
        for (const cv::Rect &r : rs)
          area += r.area();
        st.regions += static_cast<int>(rs.size());
        found.erase(
            std::remove_if(found.begin(), found.end(),
                           [&](const Found &f) { return !within(f, frame); }),
            found.end());
        drop_duplicates(found);
        associate(found, track_found);
        which.clear();
        for (size_t t = 0; t < tracks.size(); ++t)
          if (track_found[t] < 0)
            which.push_back(static_cast<int>(t));
        if (stage == 1)
          st.wide_regions = static_cast<int>(rs.size());
      }
      st.region_area_fraction = area / (double(frame.width) * frame.height);
      if (!cells.empty()) {
        watch(image, cells, want_evidence, found, st);
        associate(found, track_found);
      }
      for (size_t t = 0; t < tracks.size(); ++t) {
        if (track_found[t] >= 0)
          ++st.found_in_region;
        else if (!all_inside(tracks[t].predicted(), frame))
          ++st.left_view;
        else
          ++st.lost;
      }
      if (st.lost > 0 && options.full_scan_on_loss)
        st.full_scan = FullScan::kLoss;
      // The whole picture changed and nothing known is in it: the soak's
      // covered lens every 10th frame left the cell unseen until the next
      // periodic scan (54 of 1800 frames' targets located).
      else if (st.watch_skipped && st.found_in_region == 0)
        st.full_scan = FullScan::kChange;
    }
    if (st.full_scan != FullScan::kNone) {
      std::vector<int> lost_tracks;
      if (st.full_scan == FullScan::kLoss)
        for (size_t t = 0; t < tracks.size(); ++t)
          if (track_found[t] < 0 && all_inside(tracks[t].predicted(), frame))
            lost_tracks.push_back(static_cast<int>(t));
      found.clear();
      detect_into(image, whole, want_evidence, found, st.detector);
      associate(found, track_found);
      // A lost track is re-acquired where the full scan finds it near its
      // prediction or, having jumped, by its id anywhere (it starts afresh
      // there, without velocity).
      for (int t : lost_tracks) {
        if (track_found[t] >= 0) {
          ++st.reacquired;
          continue;
        }
        for (Found &f : found)
          if (f.track < 0 && !f.reacquired && tracks[t].id >= 0 &&
              f.kind == tracks[t].kind && f.det.id == tracks[t].id) {
            f.reacquired = true;
            ++st.reacquired;
            break;
          }
      }
      frames_since_full = 0;
    } else {
      ++frames_since_full;
    }
    update_tracks(found, st);

    ViewDetections out;
    out.image_width = image.cols;
    out.image_height = image.rows;
    if (evidence) {
      *evidence = DetectionEvidence{};
      const double w = detector->options().response.white_level_dn;
      evidence->white_dn = w > 0 ? w : image.depth() == CV_8U ? 255.0 : 65535.0;
    }
    for (Found &f : found) {
      list(out, f.kind).push_back(f.det);
      if (auto *lv = levels(evidence, f.kind))
        lv->push_back(std::move(f.levels));
    }
    st.total_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (stats)
      *stats = st;
    return out;
  }
};

Tracker::Tracker(std::shared_ptr<const Detector> detector,
                 TrackerOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (!detector)
    throw Error("tracker: detector: is null");
  impl_->owned = std::move(detector);
  impl_->detector = impl_->owned.get();
  impl_->options = options;
  impl_->init();
}

Tracker::Tracker(const Detector &detector, TrackerOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->detector = &detector;
  impl_->options = options;
  impl_->init();
}

Tracker::~Tracker() = default;
Tracker::Tracker(Tracker &&) noexcept = default;
Tracker &Tracker::operator=(Tracker &&) noexcept = default;

ViewDetections Tracker::track(const cv::Mat &image, TrackerStats *stats,
                              DetectionEvidence *evidence) {
  if (image.empty())
    throw Error("tracker: image: is empty");
  if (impl_->frames_since_full >= 0 && (image.cols != impl_->last_size.width ||
                                        image.rows != impl_->last_size.height))
    impl_->reset();
  impl_->last_size = image.size();
  return impl_->track(image, stats, evidence);
}

void Tracker::reset() { impl_->reset(); }
const Detector &Tracker::detector() const { return *impl_->detector; }
const TrackerOptions &Tracker::options() const { return impl_->options; }
int Tracker::track_count() const {
  return static_cast<int>(impl_->tracks.size());
}

} // namespace poscom
