#include "poscom/stereo/correspondences.h"

#include "poscom/core/error.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

namespace poscom {

namespace {

std::vector<std::string> split(const std::string &line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  return out;
}

double number(const std::string &s, const std::string &where) {
  char *end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != 0)
    throw Error(where + ": '" + s + "' is not a number");
  if (!std::isfinite(v))
    throw Error(where + ": not finite");
  // Pixels and mm alike: beyond 1e9 the file is corrupt and the DLT's
  // normal equations would overflow.
  if (std::abs(v) > 1e9)
    throw Error(where + ": out of range (|value| > 1e9)");
  return v;
}

} // namespace

std::vector<Correspondence>
parse_correspondences_csv(const std::string &text, const std::string &source) {
  std::istringstream in(text);
  std::string line;
  std::map<std::string, size_t> col;
  std::vector<Correspondence> out;
  int n = 0;
  static const char *kNeed[] = {"x", "y", "z", "f1", "g1", "f2", "g2"};
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    const auto cells = split(line);
    if (col.empty()) {
      for (size_t i = 0; i < cells.size(); ++i)
        col[cells[i]] = i;
      for (const char *k : kNeed)
        if (!col.count(k))
          throw Error(source + ": line " + std::to_string(n) +
                      ": header: "
                      "column '" +
                      k + "' missing (need x,y,z,f1,g1,f2,g2)");
      continue;
    }
    const std::string where = source + ": line " + std::to_string(n);
    const auto get = [&](const std::string &k) {
      const size_t i = col.at(k);
      if (i >= cells.size())
        throw Error(where + ": " + k + ": missing");
      return number(cells[i], where + ": " + k);
    };
    Correspondence c;
    c.world_mm = {get("x"), get("y"), get("z")};
    c.px[0] = {get("f1"), get("g1")};
    c.px[1] = {get("f2"), get("g2")};
    if (col.count("frame"))
      c.frame = int(get("frame"));
    if (col.count("id"))
      c.id = int(get("id"));
    if (col.count("vertex"))
      c.vertex = int(get("vertex"));
    out.push_back(c);
  }
  if (col.empty())
    throw Error(source + ": header: missing (need x,y,z,f1,g1,f2,g2)");
  return out;
}

std::vector<Correspondence> load_correspondences_csv(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_correspondences_csv(s.str(), path);
}

std::string correspondences_csv(const std::vector<Correspondence> &cs) {
  std::ostringstream o;
  o << "x,y,z,f1,g1,f2,g2,frame,id,vertex\n" << std::setprecision(10);
  for (const auto &c : cs)
    o << c.world_mm.x() << "," << c.world_mm.y() << "," << c.world_mm.z() << ","
      << c.px[0].x() << "," << c.px[0].y() << "," << c.px[1].x() << ","
      << c.px[1].y() << "," << c.frame << "," << c.id << "," << c.vertex
      << "\n";
  return o.str();
}

void save_correspondences_csv(const std::vector<Correspondence> &c,
                              const std::string &path) {
  std::ofstream out(path);
  out << correspondences_csv(c);
  if (!out)
    throw Error(path + ": cannot write file");
}

} // namespace poscom
