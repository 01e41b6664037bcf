#include "poscom/core/catalog.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace poscom {

using nlohmann::json;

namespace {

std::string field_name(size_t index, const char *field) {
  return "targets[" + std::to_string(index) + "]." + field;
}

[[noreturn]] void fail(const std::string &source, const std::string &field,
                       const std::string &problem) {
  throw Error(source + ": " + field + ": " + problem);
}

double number_field(const json &t, size_t index, const char *field,
                    const std::string &source,
                    std::optional<double> fallback = std::nullopt) {
  if (!t.contains(field)) {
    if (fallback)
      return *fallback;
    fail(source, field_name(index, field), "missing");
  }
  const json &v = t.at(field);
  if (!v.is_number())
    fail(source, field_name(index, field), "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d))
    fail(source, field_name(index, field), "must be finite");
  return d;
}

// "mark": "square" (the recommended placement) or an object whose
// x_mm, y_mm, size_mm default to it.
TargetMark parse_mark(const json &t, size_t index, const std::string &source,
                      const TargetGeometry &g) {
  const json &m = t.at("mark");
  const TargetMark def = g.default_mark();
  if (m.is_string()) {
    if (m != "square")
      fail(source, field_name(index, "mark"),
           "must be \"square\" or an object");
    return def;
  }
  if (!m.is_object())
    fail(source, field_name(index, "mark"), "must be \"square\" or an object");
  auto number = [&](const char *key, double fallback) {
    if (!m.contains(key))
      return fallback;
    const json &v = m.at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      fail(source, field_name(index, "mark.") + key, "must be a number");
    return v.get<double>();
  };
  TargetMark out;
  out.x_mm = number("x_mm", def.x_mm);
  out.y_mm = number("y_mm", def.y_mm);
  out.size_mm = number("size_mm", def.size_mm);
  if (!(out.size_mm > 0))
    fail(source, field_name(index, "mark.size_mm"), "must be > 0");
  return out;
}

CatalogEntry parse_entry(const json &t, size_t index,
                         const std::string &source) {
  if (!t.is_object())
    fail(source, "targets[" + std::to_string(index) + "]", "must be an object");
  CatalogEntry e;
  if (!t.contains("id"))
    fail(source, field_name(index, "id"), "missing");
  if (!t.at("id").is_number_integer())
    fail(source, field_name(index, "id"), "must be an integer");
  e.id = t.at("id").get<int>();
  e.ratio = number_field(t, index, "ratio", source);
  e.tolerance = number_field(t, index, "tolerance", source, 0.03);
  const TargetGeometry def;
  e.geometry.stripe_width_mm =
      number_field(t, index, "stripe_width_mm", source, def.stripe_width_mm);
  e.geometry.stripe_length_mm =
      number_field(t, index, "stripe_length_mm", source, def.stripe_length_mm);
  e.geometry.gap_mm = number_field(t, index, "gap_mm", source, def.gap_mm);
  e.geometry.margin_mm =
      number_field(t, index, "margin_mm", source, def.margin_mm);
  if (t.contains("mark"))
    e.geometry.mark = parse_mark(t, index, source, e.geometry);
  if (t.contains("polarity")) {
    const json &p = t.at("polarity");
    if (p == "light-on-dark")
      e.polarity = Polarity::kLightOnDark;
    else if (p == "dark-on-light")
      e.polarity = Polarity::kDarkOnLight;
    else
      fail(source, field_name(index, "polarity"),
           "must be \"dark-on-light\" or \"light-on-dark\"");
  }
  if (t.contains("ratio_stddev"))
    e.ratio_stddev = number_field(t, index, "ratio_stddev", source);
  if (t.contains("min_gradient"))
    e.min_gradient = number_field(t, index, "min_gradient", source);
  if (t.contains("camera") && t.at("camera").is_string())
    e.camera = t.at("camera").get<std::string>();
  return e;
}

} // namespace

Catalog::Catalog(std::vector<CatalogEntry> entries, const std::string &source) {
  validate(entries, source);
  std::sort(entries.begin(), entries.end(),
            [](const auto &a, const auto &b) { return a.ratio < b.ratio; });
  entries_ = std::move(entries);
}

void Catalog::validate(const std::vector<CatalogEntry> &entries,
                       const std::string &source) {
  std::set<int> ids;
  for (size_t i = 0; i < entries.size(); ++i) {
    const CatalogEntry &e = entries[i];
    if (e.id < 0)
      fail(source, field_name(i, "id"), "must be >= 0");
    if (!ids.insert(e.id).second)
      fail(source, field_name(i, "id"), "duplicate id " + std::to_string(e.id));
    if (!(e.ratio > 0 && e.ratio < 1))
      fail(source, field_name(i, "ratio"), "must be in (0, 1)");
    if (!(e.tolerance > 0 && e.tolerance < 0.5))
      fail(source, field_name(i, "tolerance"), "must be in (0, 0.5)");
    const TargetGeometry &g = e.geometry;
    if (!(g.stripe_width_mm > 0))
      fail(source, field_name(i, "stripe_width_mm"), "must be > 0");
    if (!(g.stripe_length_mm > 0))
      fail(source, field_name(i, "stripe_length_mm"), "must be > 0");
    if (!(g.gap_mm > 0))
      fail(source, field_name(i, "gap_mm"), "must be > 0");
    if (!(g.margin_mm >= 0))
      fail(source, field_name(i, "margin_mm"), "must be >= 0");
    if (g.mark.present()) {
      const std::string problem = g.mark_problem();
      if (!problem.empty())
        fail(source, field_name(i, "mark"), problem);
    }
  }
  // Overlap check in ratio order; report both ids so the user can fix one.
  std::vector<size_t> order(entries.size());
  for (size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return entries[a].ratio < entries[b].ratio;
  });
  for (size_t k = 1; k < order.size(); ++k) {
    const CatalogEntry &lo = entries[order[k - 1]], &hi = entries[order[k]];
    if (lo.ratio_max() >= hi.ratio_min()) {
      std::ostringstream msg;
      msg << "ratio range of id " << hi.id << " [" << hi.ratio_min() << ", "
          << hi.ratio_max() << "] overlaps id " << lo.id << " ["
          << lo.ratio_min() << ", " << lo.ratio_max() << "]";
      fail(source, field_name(order[k], "tolerance"), msg.str());
    }
  }
}

const CatalogEntry *Catalog::find(int id) const {
  for (const auto &e : entries_)
    if (e.id == id)
      return &e;
  return nullptr;
}

const CatalogEntry *Catalog::match(double ratio) const {
  for (const auto &e : entries_)
    if (ratio >= e.ratio_min() && ratio <= e.ratio_max())
      return &e;
  return nullptr;
}

double Catalog::ratio_floor() const {
  double v = 1.0;
  for (const auto &e : entries_)
    v = std::min(v, e.ratio_min());
  return v;
}

double Catalog::ratio_ceiling() const {
  double v = 0.0;
  for (const auto &e : entries_)
    v = std::max(v, e.ratio_max());
  return v;
}

Catalog Catalog::thesis_default() {
  // Table 4.3, "overall avr." row.
  const std::pair<int, double> table[] = {{1, 0.146}, {4, 0.218},  {6, 0.336},
                                          {8, 0.400}, {10, 0.558}, {12, 0.686},
                                          {14, 0.816}};
  const double min_gradient[] = {145.829, 147.497, 119.096, 119.574,
                                 64.722,  21.889,  14.283};
  std::vector<CatalogEntry> entries;
  for (size_t i = 0; i < std::size(table); ++i) {
    CatalogEntry e;
    e.id = table[i].first;
    e.ratio = table[i].second;
    e.tolerance = 0.030;
    e.min_gradient = min_gradient[i];
    entries.push_back(e);
  }
  return Catalog(std::move(entries), "built-in thesis catalog");
}

Catalog parse_catalog_json(const std::string &text, const std::string &source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception &e) {
    throw Error(source + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object())
    throw Error(source + ": top level must be an object");
  if (!doc.contains("poscom_catalog"))
    fail(source, "poscom_catalog", "missing (expected 1)");
  if (doc.at("poscom_catalog") != 1)
    fail(source, "poscom_catalog", "unsupported version (expected 1)");
  if (!doc.contains("targets") || !doc.at("targets").is_array())
    fail(source, "targets", "missing or not an array");
  std::vector<CatalogEntry> entries;
  const json &targets = doc.at("targets");
  for (size_t i = 0; i < targets.size(); ++i)
    entries.push_back(parse_entry(targets[i], i, source));
  if (entries.empty())
    fail(source, "targets", "is empty");
  return Catalog(std::move(entries), source);
}

Catalog load_catalog(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open catalog file");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_catalog_json(buf.str(), path);
}

std::string catalog_to_json(const Catalog &catalog) {
  json targets = json::array();
  for (const auto &e : catalog.entries()) {
    json t = {{"id", e.id},
              {"ratio", e.ratio},
              {"tolerance", e.tolerance},
              {"stripe_width_mm", e.geometry.stripe_width_mm},
              {"stripe_length_mm", e.geometry.stripe_length_mm},
              {"gap_mm", e.geometry.gap_mm}};
    if (e.geometry.margin_mm != TargetGeometry().margin_mm)
      t["margin_mm"] = e.geometry.margin_mm;
    if (e.geometry.mark.present())
      t["mark"] = {{"x_mm", e.geometry.mark.x_mm},
                   {"y_mm", e.geometry.mark.y_mm},
                   {"size_mm", e.geometry.mark.size_mm}};
    if (e.polarity == Polarity::kLightOnDark)
      t["polarity"] = "light-on-dark";
    if (e.ratio_stddev)
      t["ratio_stddev"] = *e.ratio_stddev;
    if (e.min_gradient)
      t["min_gradient"] = *e.min_gradient;
    if (e.camera)
      t["camera"] = *e.camera;
    targets.push_back(t);
  }
  json doc = {{"poscom_catalog", 1}, {"targets", targets}};
  return doc.dump(2) + "\n";
}

void save_catalog(const Catalog &catalog, const std::string &path) {
  std::ofstream out(path);
  if (!out)
    throw Error(path + ": cannot write catalog file");
  out << catalog_to_json(catalog);
  if (!out)
    throw Error(path + ": write failed");
}

} // namespace poscom
