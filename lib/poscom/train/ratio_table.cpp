#include "poscom/train/ratio_table.h"

#include "poscom/core/error.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace poscom {

namespace {

std::vector<std::string> split_csv(const std::string &line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ','))
    cells.push_back(cell);
  if (!line.empty() && line.back() == ',')
    cells.emplace_back();
  for (auto &c : cells) {
    const auto b = c.find_first_not_of(" \t\r");
    const auto e = c.find_last_not_of(" \t\r");
    c = b == std::string::npos ? "" : c.substr(b, e - b + 1);
  }
  return cells;
}

[[noreturn]] void fail(const std::string &source, int line,
                       const std::string &problem) {
  throw Error(source + ": line " + std::to_string(line) + ": " + problem);
}

int parse_candidate_id(const std::string &cell, const std::string &source,
                       int line) {
  std::string digits = cell;
  if (!digits.empty() && (digits[0] == 't' || digits[0] == 'T'))
    digits = digits.substr(1);
  size_t used = 0;
  int id = -1;
  try {
    id = std::stoi(digits, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used == 0 || used != digits.size() || id < 0)
    fail(source, line, "header cell \"" + cell + "\" is not a target id");
  return id;
}

double parse_value(const std::string &cell, const std::string &source,
                   int line) {
  if (cell.empty())
    return std::numeric_limits<double>::quiet_NaN();
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(cell, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used != cell.size() || !std::isfinite(v))
    fail(source, line, "\"" + cell + "\" is not a number");
  if (!(v > 0 && v < 1))
    fail(source, line, "ratio " + cell + " is outside (0, 1)");
  return v;
}

} // namespace

RatioTable parse_ratio_table(const std::string &text, const std::string &source,
                             const std::string &camera) {
  RatioTable table;
  table.camera = camera;
  std::stringstream in(text);
  std::string line;
  int line_no = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    const auto cells = split_csv(line);
    if (!have_header) {
      if (cells.size() < 2)
        fail(source, line_no, "header needs a condition column and targets");
      for (size_t c = 1; c < cells.size(); ++c)
        table.candidate_ids.push_back(
            parse_candidate_id(cells[c], source, line_no));
      have_header = true;
      continue;
    }
    if (cells.size() != table.candidate_ids.size() + 1)
      fail(source, line_no,
           "has " + std::to_string(cells.size()) + " cells, header has " +
               std::to_string(table.candidate_ids.size() + 1));
    table.conditions.push_back(cells[0]);
    std::vector<double> row;
    for (size_t c = 1; c < cells.size(); ++c)
      row.push_back(parse_value(cells[c], source, line_no));
    table.values.push_back(row);
  }
  if (!have_header)
    throw Error(source + ": no header line (expected condition,t1,t2,...)");
  if (table.values.empty())
    throw Error(source + ": no data rows");
  return table;
}

RatioTable load_ratio_table(const std::string &path,
                            const std::string &camera) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open ratio table");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_ratio_table(buf.str(), path, camera);
}

} // namespace poscom

namespace poscom {

std::vector<ReferenceRange> load_reference_ranges(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open reference table");
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  std::vector<ReferenceRange> out;
  auto column = [&](const std::string &name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name)
        return i;
    throw Error(path + ": header: missing column " + name);
  };
  size_t c_id = 0, c_min = 0, c_max = 0, c_avg = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    const auto cells = split_csv(line);
    if (header.empty()) {
      header = cells;
      c_id = column("target"), c_min = column("overall_min");
      c_max = column("overall_max"), c_avg = column("overall_avg");
      continue;
    }
    if (cells.size() != header.size())
      fail(path, line_no, "cell count differs from the header");
    ReferenceRange r;
    r.id = parse_candidate_id(cells[c_id], path, line_no);
    r.min = parse_value(cells[c_min], path, line_no);
    r.max = parse_value(cells[c_max], path, line_no);
    r.mean = parse_value(cells[c_avg], path, line_no);
    out.push_back(r);
  }
  if (out.empty())
    throw Error(path + ": no data rows");
  return out;
}

} // namespace poscom
