#include "poscom/train/brightness_training.h"

#include "poscom/core/error.h"
#include "poscom/train/target_set_choice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace poscom {

namespace {

TrainedTarget summarize(int id, const std::string &camera,
                        const std::vector<const TargetMeasurement *> &ms,
                        const TrainingOptions &o) {
  TrainedTarget t;
  t.id = id;
  t.camera = camera;
  t.measurements = static_cast<int>(ms.size());
  std::vector<double> r, g;
  for (const auto *m : ms)
    for (const auto &p : m->probes)
      r.push_back(p.ratio), g.push_back(p.gradient);
  t.probes = static_cast<int>(r.size());
  if (r.empty())
    return t;
  double sum = 0, gsum = 0;
  for (size_t i = 0; i < r.size(); ++i)
    sum += r[i], gsum += g[i];
  t.ratio_mean = sum / r.size();
  t.gradient_mean = gsum / g.size();
  double ss = 0, dev = 0;
  for (double x : r)
    ss += (x - t.ratio_mean) * (x - t.ratio_mean),
        dev = std::max(dev, std::abs(x - t.ratio_mean));
  t.ratio_stddev = r.size() > 1 ? std::sqrt(ss / (r.size() - 1)) : 0.0;
  t.ratio_min = *std::min_element(r.begin(), r.end());
  t.ratio_max = *std::max_element(r.begin(), r.end());
  t.gradient_min = *std::min_element(g.begin(), g.end());
  t.gradient_max = *std::max_element(g.begin(), g.end());
  t.tolerance =
      std::max(two_sided_z(o.confidence) * t.ratio_stddev, o.min_tolerance);
  if (o.cover_samples)
    t.tolerance = std::max(t.tolerance, dev);
  return t;
}

std::string join_cameras(const std::vector<const TargetMeasurement *> &ms) {
  std::vector<std::string> cams;
  for (const auto *m : ms)
    if (std::find(cams.begin(), cams.end(), m->camera) == cams.end())
      cams.push_back(m->camera);
  std::string out;
  for (const auto &c : cams)
    out += (out.empty() ? "" : "+") + c;
  return out;
}

std::string fmt(const char *f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Least-squares slope and intercept of y on x.
bool line_fit(const std::vector<double> &x, const std::vector<double> &y,
              double *slope, double *intercept) {
  const size_t n = x.size();
  if (n < 3)
    return false;
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i)
    mx += x[i] / n, my += y[i] / n;
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i)
    sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  if (!(sxx > 0))
    return false;
  *slope = sxy / sxx;
  *intercept = my - *slope * mx;
  return true;
}

} // namespace

std::vector<TrainedTarget>
summarize_by_camera(const std::vector<TargetMeasurement> &m,
                    const TrainingOptions &o) {
  std::map<std::pair<int, std::string>, std::vector<const TargetMeasurement *>>
      groups;
  for (const auto &x : m)
    groups[{x.id, x.camera}].push_back(&x);
  std::vector<TrainedTarget> out;
  for (const auto &[key, ms] : groups)
    out.push_back(summarize(key.first, key.second, ms, o));
  return out;
}

std::vector<TrainedTarget>
summarize_pooled(const std::vector<TargetMeasurement> &m,
                 const TrainingOptions &o) {
  std::map<int, std::vector<const TargetMeasurement *>> groups;
  for (const auto &x : m)
    groups[x.id].push_back(&x);
  std::vector<TrainedTarget> out;
  for (const auto &[id, ms] : groups)
    out.push_back(summarize(id, join_cameras(ms), ms, o));
  return out;
}

Catalog trained_catalog(const std::vector<TrainedTarget> &pooled,
                        const TargetGeometry &geometry) {
  std::vector<CatalogEntry> entries;
  for (const auto &t : pooled) {
    if (t.probes == 0)
      throw Error("trained catalog: target " + std::to_string(t.id) +
                  ": no valid probe (target not found or saturated)");
    CatalogEntry e;
    e.id = t.id;
    e.ratio = t.ratio_mean;
    e.tolerance = t.tolerance;
    e.ratio_stddev = t.ratio_stddev;
    e.min_gradient = t.gradient_min;
    e.camera = t.camera;
    e.geometry = geometry;
    entries.push_back(e);
  }
  if (entries.empty())
    throw Error("trained catalog: no targets measured");
  return Catalog(std::move(entries), "trained catalog");
}

std::vector<LinearityCheck>
check_linearity(const std::vector<TargetMeasurement> &m,
                const Catalog *expected, const TrainingOptions &o) {
  std::map<std::string, std::vector<const TargetMeasurement *>> by_cam;
  for (const auto &x : m)
    by_cam[x.camera].push_back(&x);
  std::vector<LinearityCheck> out;
  for (const auto &[cam, ms] : by_cam) {
    LinearityCheck c;
    c.camera = cam;
    std::map<int, std::pair<std::vector<double>, std::vector<double>>> per_id;
    std::vector<double> gammas;
    double mlo = 1e30, mhi = 0;
    for (const auto *x : ms)
      for (const auto &p : x->probes) {
        per_id[x->id].first.push_back(1.0 / p.max_brightness);
        per_id[x->id].second.push_back(p.ratio);
        mlo = std::min(mlo, p.max_brightness),
        mhi = std::max(mhi, p.max_brightness);
        const CatalogEntry *e = expected ? expected->find(x->id) : nullptr;
        if (e && p.ratio > 0)
          gammas.push_back(std::log(p.ratio) / std::log(e->ratio));
      }
    c.lighting_span = mhi > 0 ? mhi / mlo : 1;
    std::vector<double> blacks;
    for (const auto &[id, xy] : per_id) {
      double s = 0, r0 = 0;
      if (c.lighting_span > 1.3 && line_fit(xy.first, xy.second, &s, &r0) &&
          r0 < 0.98)
        blacks.push_back(s / (1 - r0));
    }
    if (!blacks.empty()) {
      std::nth_element(blacks.begin(), blacks.begin() + blacks.size() / 2,
                       blacks.end());
      c.black_offset_dn = blacks[blacks.size() / 2];
      if (std::abs(*c.black_offset_dn) > o.black_warning_dn)
        c.warnings.push_back(
            "camera " + cam +
            ": ratios drift with the lighting as a black "
            "offset of " +
            fmt("%.1f", *c.black_offset_dn) +
            " DN would make them: linearise (black level) before training");
    }
    if (!gammas.empty()) {
      std::nth_element(gammas.begin(), gammas.begin() + gammas.size() / 2,
                       gammas.end());
      c.gamma = gammas[gammas.size() / 2];
      if (std::abs(*c.gamma - 1) > 0.1)
        c.warnings.push_back("camera " + cam +
                             ": ratios are those of a "
                             "camera with gamma " +
                             fmt("%.2f", *c.gamma) +
                             " (0.45 = video mode): set the camera to gamma "
                             "1 or linearise with --gamma");
    }
    out.push_back(c);
  }
  return out;
}

std::string measurements_csv(const std::vector<TargetMeasurement> &m) {
  std::ostringstream o;
  o << "camera,condition,target,probe,min_brightness,max_brightness,ratio,"
       "gradient\n";
  for (const auto &x : m) {
    int k = 0;
    double rmin = 1e30, rmax = -1, rsum = 0, gmin = 1e30, gmax = -1, gsum = 0;
    for (const auto &p : x.probes) {
      o << x.camera << "," << x.condition << "," << x.id << "," << ++k << ","
        << fmt("%.2f", p.min_brightness) << "," << fmt("%.2f", p.max_brightness)
        << "," << fmt("%.4f", p.ratio) << "," << fmt("%.3f", p.gradient)
        << "\n";
      rmin = std::min(rmin, p.ratio), rmax = std::max(rmax, p.ratio);
      gmin = std::min(gmin, p.gradient), gmax = std::max(gmax, p.gradient);
      rsum += p.ratio, gsum += p.gradient;
    }
    if (k == 0)
      continue;
    const std::string pre =
        x.camera + "," + x.condition + "," + std::to_string(x.id) + ",";
    o << pre << "min,,," << fmt("%.4f", rmin) << "," << fmt("%.3f", gmin)
      << "\n"
      << pre << "max,,," << fmt("%.4f", rmax) << "," << fmt("%.3f", gmax)
      << "\n"
      << pre << "avg,,," << fmt("%.4f", rsum / k) << ","
      << fmt("%.3f", gsum / k) << "\n";
  }
  return o.str();
}

std::string measurements_markdown(const std::vector<TargetMeasurement> &m,
                                  const TrainingOptions &opt) {
  std::ostringstream o;
  o << "# Target brightness calibration\n\n";
  for (const auto &x : m) {
    o << "## Camera " << x.camera << ", " << x.condition << ", target " << x.id
      << "\n\n| Min. br. | Max. br. | Ratio | Grad. m "
         "|\n|---:|---:|---:|---:|\n";
    for (const auto &p : x.probes)
      o << "| " << fmt("%.1f", p.min_brightness) << " | "
        << fmt("%.1f", p.max_brightness) << " | " << fmt("%.3f", p.ratio)
        << " | " << fmt("%.3f", p.gradient) << " |\n";
    const auto s = summarize_by_camera({x}, opt);
    if (!s.empty() && s[0].probes > 0)
      o << "| | min | " << fmt("%.3f", s[0].ratio_min) << " | "
        << fmt("%.3f", s[0].gradient_min) << " |\n| | max | "
        << fmt("%.3f", s[0].ratio_max) << " | "
        << fmt("%.3f", s[0].gradient_max) << " |\n| | avg | "
        << fmt("%.4f", s[0].ratio_mean) << " | "
        << fmt("%.4f", s[0].gradient_mean) << " |\n";
    o << "\n";
  }
  // Table 4.3 layout.
  const auto cams = summarize_by_camera(m, opt);
  const auto pooled = summarize_pooled(m, opt);
  o << "## Summary (table 4.3 layout)\n\n| | ";
  for (const auto &t : pooled)
    o << "Target " << t.id << " | ";
  o << "\n|---|";
  for (size_t i = 0; i < pooled.size(); ++i)
    o << "---:|";
  o << "\n";
  std::set<std::string> cam_names;
  for (const auto &t : cams)
    cam_names.insert(t.camera);
  auto row = [&](const std::string &label, auto pick, const std::string &cam) {
    o << "| " << label << " | ";
    for (const auto &p : pooled) {
      const TrainedTarget *t = &p;
      if (!cam.empty()) {
        t = nullptr;
        for (const auto &c : cams)
          if (c.id == p.id && c.camera == cam)
            t = &c;
      }
      o << (t && t->probes ? fmt("%.3f", pick(*t)) : std::string("-")) << " | ";
    }
    o << "\n";
  };
  for (const auto &cam : cam_names) {
    row(
        cam + " min (br. ratio)", [](auto &t) { return t.ratio_min; }, cam);
    row(
        cam + " max (br. ratio)", [](auto &t) { return t.ratio_max; }, cam);
    row(
        cam + " avr. (br. ratio)", [](auto &t) { return t.ratio_mean; }, cam);
  }
  row(
      "overall min.", [](auto &t) { return t.ratio_min; }, "");
  row(
      "overall max.", [](auto &t) { return t.ratio_max; }, "");
  row(
      "overall avr.", [](auto &t) { return t.ratio_mean; }, "");
  row(
      "stddev", [](auto &t) { return t.ratio_stddev; }, "");
  row(
      "tolerance", [](auto &t) { return t.tolerance; }, "");
  row(
      "Min. gradient", [](auto &t) { return t.gradient_min; }, "");
  return o.str();
}

} // namespace poscom
