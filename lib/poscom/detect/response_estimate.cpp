#include "poscom/detect/response_estimate.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace poscom {

namespace {

// Black levels are searched on this grid (fraction of white): 0.002 is half
// a DN at 8 bit.
constexpr double kBlackStep = 0.002;

// Median over the edge points of (dark - black) / (bright - black), levels
// as fractions of white; 0 when no point is above the black level.
double ratio_at_black(const TargetLevels &t, double white, double black,
                      std::vector<float> &tmp) {
  tmp.clear();
  for (size_t i = 0; i < t.dark_dn.size(); ++i) {
    const double d = t.dark_dn[i] / white - black,
                 b = t.bright_dn[i] / white - black;
    if (b > 0.01)
      tmp.push_back(static_cast<float>(std::max(d, 1e-4) / b));
  }
  if (tmp.empty())
    return 0;
  const size_t mid = tmp.size() / 2;
  std::nth_element(tmp.begin(), tmp.begin() + mid, tmp.end());
  return tmp[mid];
}

// Ratios of every target at one black level (0 where unusable).
std::vector<double> ratios_at_black(const std::vector<const TargetLevels *> &ts,
                                    double white, double black) {
  std::vector<float> tmp;
  std::vector<double> q(ts.size());
  for (size_t c = 0; c < ts.size(); ++c)
    q[c] = ratio_at_black(*ts[c], white, black, tmp);
  return q;
}

// log(ratio +- tolerance) of every catalog entry: a target of log ratio
// lq fits entry k under gamma g when lo[k] <= lq / g <= hi[k].
struct LogBounds {
  std::vector<double> lo, hi;
  std::vector<int> ids;
  LogBounds(const Catalog &cat, double tol) {
    for (const auto &e : cat.entries()) {
      lo.push_back(std::log(std::max(e.ratio - tol, 1e-6)));
      hi.push_back(e.ratio + tol < 1 ? std::log(e.ratio + tol) : 0.0);
      ids.push_back(e.id);
    }
  }
};

std::vector<double> logs_of(const std::vector<double> &q) {
  std::vector<double> lq(q.size());
  for (size_t c = 0; c < q.size(); ++c)
    lq[c] = q[c] > 0 && q[c] < 1 ? std::log(q[c]) : 1.0; // 1: unusable
  return lq;
}

// The ids the targets fit under gamma g: -1 for none, -2 for more than one.
std::vector<int> assignment_at(const std::vector<double> &lq, double g,
                               const LogBounds &lb) {
  std::vector<int> a(lq.size(), -1);
  for (size_t c = 0; c < lq.size(); ++c) {
    if (lq[c] > 0)
      continue;
    const double x = lq[c] / g;
    for (size_t k = 0; k < lb.ids.size(); ++k)
      if (x >= lb.lo[k] && x <= lb.hi[k])
        a[c] = a[c] == -1 ? lb.ids[k] : -2;
  }
  return a;
}

int distinct_ids(const std::vector<int> &a) {
  std::set<int> s;
  for (int id : a)
    if (id >= 0)
      s.insert(id);
  return static_cast<int>(s.size());
}

int fitted(const std::vector<int> &a) {
  return static_cast<int>(
      std::count_if(a.begin(), a.end(), [](int id) { return id >= 0; }));
}

// The gammas at which some target enters or leaves some id's tolerance:
// the assignment is constant between them, so their midpoints are the only
// gammas worth testing.
std::vector<double> gamma_breaks(const std::vector<double> &lq,
                                 const LogBounds &lb,
                                 const ResponseEstimateOptions &o) {
  std::vector<double> g = {o.gamma_min, o.gamma_max};
  for (double l : lq) {
    if (l > 0)
      continue;
    for (size_t k = 0; k < lb.ids.size(); ++k)
      for (double bound : {lb.lo[k], lb.hi[k]})
        if (bound < 0) {
          const double gi = l / bound;
          if (gi > o.gamma_min && gi < o.gamma_max)
            g.push_back(gi);
        }
  }
  std::sort(g.begin(), g.end());
  std::vector<double> mids;
  for (size_t i = 0; i + 1 < g.size(); ++i)
    mids.push_back(0.5 * (g[i] + g[i + 1]));
  return mids;
}

// Two assignments name some target differently.
bool conflict(const std::vector<int> &a, const std::vector<int> &b) {
  for (size_t c = 0; c < a.size(); ++c)
    if (a[c] >= 0 && b[c] >= 0 && a[c] != b[c])
      return true;
  return false;
}

struct Best {
  int score = 0;
  std::vector<std::vector<int>> assignments; // all reaching the score
};

// The assignments that fit the most targets over the whole (gamma, black)
// search. A black level other than the prior needs three ids to be fixed.
Best best_assignments(const std::vector<const TargetLevels *> &ts, double white,
                      const Catalog &cat, double black_prior,
                      const ResponseEstimateOptions &o) {
  Best best;
  const LogBounds lb(cat, o.match_tolerance);
  const int steps = static_cast<int>(std::floor(o.black_max / kBlackStep));
  for (int k = -1; k <= (o.search_black ? steps : -1); ++k) {
    const double black = k < 0 ? black_prior : k * kBlackStep;
    if (k >= 0 && std::abs(black - black_prior) < 0.5 * kBlackStep)
      continue;
    const int min_ids = k < 0 ? 2 : 3;
    const auto lq = logs_of(ratios_at_black(ts, white, black));
    for (double g : gamma_breaks(lq, lb, o)) {
      auto a = assignment_at(lq, g, lb);
      if (distinct_ids(a) < min_ids)
        continue;
      const int score = fitted(a);
      if (score < best.score)
        continue;
      if (score > best.score) {
        best.score = score;
        best.assignments.clear();
      }
      if (std::find(best.assignments.begin(), best.assignments.end(), a) ==
          best.assignments.end())
        best.assignments.push_back(std::move(a));
    }
  }
  return best;
}

// Least squares of log ratio against log id ratio: log q = gamma log r, so
// 1 / gamma = sum(lq lr) / sum(lq^2) at a given black level.
struct Fit {
  double gamma = 1, black = 0, sse = 1e300, rms_ratio = 0;
};

Fit fit_at_black(const std::vector<const TargetLevels *> &ts, double white,
                 double black, const std::vector<int> &ids,
                 const Catalog &cat) {
  const auto q = ratios_at_black(ts, white, black);
  double s_ll = 0, s_qq = 0;
  for (size_t c = 0; c < ids.size(); ++c)
    if (ids[c] >= 0 && q[c] > 0 && q[c] < 1) {
      const double lq = std::log(q[c]), lr = std::log(cat.find(ids[c])->ratio);
      s_ll += lq * lr;
      s_qq += lq * lq;
    }
  Fit f;
  if (!(s_ll > 0))
    return f;
  f.gamma = s_qq / s_ll;
  f.black = black;
  f.sse = 0;
  int n = 0;
  for (size_t c = 0; c < ids.size(); ++c)
    if (ids[c] >= 0 && q[c] > 0 && q[c] < 1) {
      const double e = std::pow(q[c], 1 / f.gamma) - cat.find(ids[c])->ratio;
      f.sse += e * e;
      ++n;
    }
  f.rms_ratio = n ? std::sqrt(f.sse / n) : 0;
  return f;
}

// Ratio RMS below which a fit is as good as the measurement (the edge
// points' median ratio is good to ~0.001 at noise 1 DN).
constexpr double kNoiseRms = 0.0015;

Fit refine(const std::vector<const TargetLevels *> &ts, double white,
           const std::vector<int> &ids, const Catalog &cat, double black_prior,
           const ResponseEstimateOptions &o) {
  const Fit at_prior = fit_at_black(ts, white, black_prior, ids, cat);
  // The black level moves only when the prior does not explain the
  // targets: fitted freely on a camera of black 0 it wanders by 1-3 DN
  // with the noise, which shifts dim ratios by up to 0.02.
  if (!o.search_black || distinct_ids(ids) < 3 ||
      at_prior.rms_ratio <= kNoiseRms)
    return at_prior;
  // A coarse then a fine pass over the black level (the fit is smooth in it).
  Fit best;
  for (double b = 0; b <= o.black_max + 1e-12; b += kBlackStep) {
    const Fit f = fit_at_black(ts, white, b, ids, cat);
    if (f.sse < best.sse)
      best = f;
  }
  const double centre = best.black;
  for (double b = centre - kBlackStep; b <= centre + kBlackStep;
       b += kBlackStep / 10) {
    if (b < 0 || b > o.black_max)
      continue;
    const Fit f = fit_at_black(ts, white, b, ids, cat);
    if (f.sse < best.sse)
      best = f;
  }
  // A free black level must explain the targets clearly better (half the
  // RMS), not just absorb noise.
  return best.rms_ratio < 0.5 * at_prior.rms_ratio ? best : at_prior;
}

} // namespace

FrameResponse
estimate_frame_response(const std::vector<const TargetLevels *> &targets,
                        double white_dn, const Catalog &catalog,
                        double black_prior_dn,
                        const ResponseEstimateOptions &options) {
  FrameResponse r;
  r.ids.assign(targets.size(), -1);
  if (targets.empty() || catalog.empty() || !(white_dn > 0))
    return r;
  const double prior = std::clamp(black_prior_dn / white_dn, 0.0, 0.5);
  const Best best =
      best_assignments(targets, white_dn, catalog, prior, options);
  if (best.assignments.empty()) {
    r.reason = "one-id";
    return r;
  }
  // Targets named differently by equally good assignments: no estimate.
  for (size_t i = 1; i < best.assignments.size(); ++i)
    if (conflict(best.assignments[0], best.assignments[i])) {
      r.reason = "ambiguous";
      return r;
    }
  std::vector<int> ids = best.assignments[0];
  for (const auto &a : best.assignments)
    for (size_t c = 0; c < ids.size(); ++c)
      if (ids[c] < 0 && a[c] >= 0)
        ids[c] = a[c];
  for (int &id : ids)
    id = std::max(id, -1);
  const Fit f = refine(targets, white_dn, ids, catalog, prior, options);
  if (!(f.gamma >= options.gamma_min && f.gamma <= options.gamma_max)) {
    r.reason = "ambiguous";
    return r;
  }
  r.found = true;
  r.reason = "";
  r.response.gamma = f.gamma;
  r.response.black_level_dn = f.black * white_dn;
  r.response.white_level_dn = white_dn;
  // The refined response decides which targets fit.
  const auto lq = logs_of(ratios_at_black(targets, white_dn, f.black));
  r.ids =
      assignment_at(lq, f.gamma, LogBounds(catalog, options.match_tolerance));
  for (int &id : r.ids)
    id = std::max(id, -1);
  r.distinct_ids = distinct_ids(r.ids);
  r.rms_ratio = f.rms_ratio;
  return r;
}

double ratio_disagreement(const std::vector<const TargetLevels *> &targets,
                          double white_dn, const CameraResponse &a,
                          const CameraResponse &b) {
  std::vector<float> tmp;
  double worst = 0;
  for (const TargetLevels *t : targets) {
    const double qa =
        ratio_at_black(*t, white_dn, a.black_level_dn / white_dn, tmp);
    const double qb =
        ratio_at_black(*t, white_dn, b.black_level_dn / white_dn, tmp);
    if (qa > 0 && qb > 0)
      worst = std::max(worst, std::abs(std::pow(qa, 1 / a.gamma) -
                                       std::pow(qb, 1 / b.gamma)));
  }
  return worst;
}

ResponseTracker::ResponseTracker(CameraResponse start,
                                 ResponseTrackerOptions options)
    : start_(start), current_(start), options_(options) {}

void ResponseTracker::reset() {
  window_.clear();
  current_ = start_;
  disagreeing_ = 0;
  frames_used_ = 0;
}

bool ResponseTracker::agrees(const FrameResponse &f,
                             const std::vector<const TargetLevels *> &targets,
                             double white_dn) const {
  if (!f.found || !established())
    return f.found;
  return ratio_disagreement(targets, white_dn, f.response, current_) <=
         options_.agree_ratio;
}

void ResponseTracker::note_contradiction() {
  if (established() && ++disagreeing_ >= options_.change_frames)
    reset();
}

void ResponseTracker::update(const FrameResponse &f,
                             const std::vector<const TargetLevels *> &targets,
                             double white_dn) {
  if (!f.found)
    return;
  if (established() && !agrees(f, targets, white_dn)) {
    if (++disagreeing_ < options_.change_frames)
      return;
    window_.clear(); // the camera changed: start again from this frame
  }
  disagreeing_ = 0;
  window_.push_back(f.response);
  if (static_cast<int>(window_.size()) > options_.window_frames)
    window_.pop_front();
  ++frames_used_;
  recompute();
}

void ResponseTracker::recompute() {
  std::vector<double> g, b;
  for (const auto &r : window_) {
    g.push_back(r.gamma);
    b.push_back(r.black_level_dn);
  }
  const size_t mid = g.size() / 2;
  std::nth_element(g.begin(), g.begin() + mid, g.end());
  std::nth_element(b.begin(), b.begin() + mid, b.end());
  current_.gamma = g[mid];
  current_.black_level_dn = b[mid];
  // The white level stays the start's (0: full scale of the image type).
}

} // namespace poscom
