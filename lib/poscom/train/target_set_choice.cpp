#include "poscom/train/target_set_choice.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace poscom {

namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Moments {
  double mean = 0, stddev = 0, min = 0, max = 0;
};

Moments moments(const std::vector<double> &v) {
  Moments m;
  m.min = *std::min_element(v.begin(), v.end());
  m.max = *std::max_element(v.begin(), v.end());
  for (double x : v)
    m.mean += x;
  m.mean /= v.size();
  double ss = 0;
  for (double x : v)
    ss += (x - m.mean) * (x - m.mean);
  m.stddev = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
  return m;
}

// Gaussian probability that a reading of `a` falls in b's range.
double p_read_as(const CandidateStats &a, const CandidateStats &b) {
  if (a.stddev <= 0)
    return (a.mean >= b.range_min() && a.mean <= b.range_max()) ? 1.0 : 0.0;
  return normal_cdf((b.range_max() - a.mean) / a.stddev) -
         normal_cdf((b.range_min() - a.mean) / a.stddev);
}

int samples_in_range(const std::vector<RatioSample> &s,
                     const CandidateStats &b) {
  int n = 0;
  for (const auto &x : s)
    n += x.ratio >= b.range_min() && x.ratio <= b.range_max();
  return n;
}

// Split samples into kept and outliers by the robust-sigma rule.
CandidateStats pool_candidate(int id, const std::vector<RatioSample> &all,
                              const TargetSetOptions &o, double z) {
  CandidateStats c;
  c.id = id;
  std::vector<double> values;
  for (const auto &s : all)
    values.push_back(s.ratio);
  const double med = median(values);
  std::vector<double> dev;
  for (double v : values)
    dev.push_back(std::abs(v - med));
  const double robust_sigma = std::max(1.4826 * median(dev), o.mad_floor);
  std::vector<double> kept;
  std::map<std::string, std::vector<double>> by_camera;
  std::vector<std::string> camera_order;
  for (const auto &s : all) {
    const double r = std::abs(s.ratio - med) / robust_sigma;
    if (r > o.outlier_robust_sigmas) {
      c.outliers.push_back({s, r});
      continue;
    }
    kept.push_back(s.ratio);
    c.kept_samples.push_back(s);
    if (!by_camera.count(s.camera))
      camera_order.push_back(s.camera);
    by_camera[s.camera].push_back(s.ratio);
  }
  const Moments m = moments(kept);
  c.samples = static_cast<int>(kept.size());
  c.mean = m.mean, c.stddev = m.stddev, c.min = m.min, c.max = m.max;
  c.half_width = z * m.stddev;
  if (o.cover_samples)
    c.half_width = std::max({c.half_width, m.max - m.mean, m.mean - m.min});
  for (const auto &cam : camera_order) {
    const Moments mc = moments(by_camera[cam]);
    c.per_camera.push_back({cam, static_cast<int>(by_camera[cam].size()),
                            mc.mean, mc.stddev, mc.min, mc.max});
  }
  return c;
}

PairReport pair_report(const CandidateStats &lo, const CandidateStats &hi) {
  PairReport p;
  p.lower_id = lo.id;
  p.upper_id = hi.id;
  const double s = lo.stddev + hi.stddev;
  p.separation_sigmas =
      s > 0 ? (hi.mean - lo.mean) / s : std::numeric_limits<double>::infinity();
  p.range_gap = hi.range_min() - lo.range_max();
  p.overlap = p.range_gap <= 0;
  p.p_lower_read_as_upper = p_read_as(lo, hi);
  p.p_upper_read_as_lower = p_read_as(hi, lo);
  p.samples_in_other_range = samples_in_range(lo.kept_samples, hi) +
                             samples_in_range(hi.kept_samples, lo);
  return p;
}

} // namespace

double two_sided_z(double confidence) {
  if (!(confidence > 0 && confidence < 1))
    throw Error("confidence: must be in (0, 1)");
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (2 * normal_cdf(mid) - 1 < confidence ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// All readings of each candidate id over all tables.
static std::map<int, std::vector<RatioSample>>
gather_samples(const std::vector<RatioTable> &tables) {
  std::map<int, std::vector<RatioSample>> by_id;
  for (const auto &t : tables)
    for (size_t r = 0; r < t.values.size(); ++r)
      for (size_t c = 0; c < t.candidate_ids.size(); ++c)
        if (std::isfinite(t.values[r][c]))
          by_id[t.candidate_ids[c]].push_back(
              {t.camera, t.conditions[r], t.values[r][c]});
  return by_id;
}

std::vector<CandidateStats>
candidate_statistics(const std::vector<RatioTable> &tables,
                     const TargetSetOptions &options, TargetSetStats *stats) {
  const double z = two_sided_z(options.confidence);
  const auto by_id = gather_samples(tables);
  if (by_id.empty())
    throw Error("ratio tables: no samples");
  std::vector<CandidateStats> out;
  TargetSetStats st;
  st.z = z;
  for (const auto &[id, samples] : by_id) {
    out.push_back(pool_candidate(id, samples, options, z));
    st.samples += static_cast<int>(samples.size());
    st.outliers += static_cast<int>(out.back().outliers.size());
  }
  st.candidates = static_cast<int>(out.size());
  std::sort(out.begin(), out.end(),
            [](const auto &a, const auto &b) { return a.mean < b.mean; });
  if (stats)
    *stats = st;
  return out;
}

SetReport evaluate_target_set(const std::vector<CandidateStats> &candidates,
                              const std::vector<int> &ids) {
  std::vector<const CandidateStats *> set;
  std::set<int> seen;
  for (int id : ids) {
    auto it = std::find_if(candidates.begin(), candidates.end(),
                           [&](const auto &c) { return c.id == id; });
    if (it == candidates.end())
      throw Error("set: id " + std::to_string(id) + " is not a candidate");
    if (seen.insert(id).second)
      set.push_back(&*it);
  }
  std::sort(set.begin(), set.end(),
            [](auto *a, auto *b) { return a->mean < b->mean; });
  SetReport rep;
  rep.worst_separation_sigmas = std::numeric_limits<double>::infinity();
  for (auto *c : set)
    rep.ids.push_back(c->id);
  for (size_t k = 1; k < set.size(); ++k) {
    PairReport p = pair_report(*set[k - 1], *set[k]);
    rep.any_overlap |= p.overlap;
    rep.worst_separation_sigmas =
        std::min(rep.worst_separation_sigmas, p.separation_sigmas);
    rep.pairs.push_back(p);
  }
  double total = 0;
  for (auto *a : set)
    for (auto *b : set)
      if (a != b)
        total += p_read_as(*a, *b);
  rep.confusion_rate = set.empty() ? 0.0 : total / set.size();
  return rep;
}

SetReport choose_target_set(const std::vector<CandidateStats> &candidates,
                            const TargetSetOptions &options) {
  // Longest chain of pairwise disjoint ranges, sorted by range start (for
  // intervals, disjoint consecutive ones in that order are disjoint
  // pairwise). best[j][k]: best worst-separation of a k-chain ending at j.
  std::vector<const CandidateStats *> c;
  for (const auto &x : candidates)
    c.push_back(&x);
  std::sort(c.begin(), c.end(),
            [](auto *a, auto *b) { return a->range_min() < b->range_min(); });
  const size_t n = c.size();
  const double none = -1.0, inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> best(n, std::vector<double>(n + 1, none));
  std::vector<std::vector<int>> prev(n, std::vector<int>(n + 1, -1));
  for (size_t j = 0; j < n; ++j) {
    best[j][1] = inf;
    for (size_t i = 0; i < j; ++i) {
      if (!(c[i]->range_max() < c[j]->range_min()))
        continue;
      const double sep = pair_report(*c[i], *c[j]).separation_sigmas;
      if (sep < options.min_separation_sigmas)
        continue;
      for (size_t k = 2; k <= j + 1; ++k) {
        if (best[i][k - 1] == none)
          continue;
        const double v = std::min(best[i][k - 1], sep);
        if (v > best[j][k])
          best[j][k] = v, prev[j][k] = static_cast<int>(i);
      }
    }
  }
  int end = -1;
  size_t len = 0;
  for (size_t k = n; k >= 1 && end < 0; --k) {
    for (size_t j = 0; j < n; ++j)
      if (best[j][k] != none && (end < 0 || best[j][k] > best[end][k]))
        end = static_cast<int>(j);
    len = k;
  }
  std::vector<int> ids;
  for (int j = end, k = static_cast<int>(len); j >= 0 && k >= 1; --k) {
    ids.push_back(c[j]->id);
    j = prev[j][k];
  }
  return evaluate_target_set(candidates, ids);
}

Catalog catalog_for_set(const std::vector<CandidateStats> &candidates,
                        const std::vector<int> &ids,
                        const TargetGeometry &geometry) {
  std::vector<CatalogEntry> entries;
  for (int id : ids) {
    auto it = std::find_if(candidates.begin(), candidates.end(),
                           [&](const auto &c) { return c.id == id; });
    if (it == candidates.end())
      throw Error("set: id " + std::to_string(id) + " is not a candidate");
    CatalogEntry e;
    e.id = id;
    e.ratio = it->mean;
    e.tolerance = it->half_width;
    e.ratio_stddev = it->stddev;
    e.geometry = geometry;
    std::string cams;
    for (const auto &pc : it->per_camera)
      cams += (cams.empty() ? "" : "+") + pc.camera;
    e.camera = cams;
    entries.push_back(e);
  }
  return Catalog(std::move(entries), "chosen target set");
}

} // namespace poscom
