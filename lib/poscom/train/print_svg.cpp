#include "poscom/train/print_svg.h"

#include "poscom/core/error.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace poscom {

namespace {

std::string xml_escape(const std::string &s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}

} // namespace

std::string page_to_svg(const PrintPage &page) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\""
    << num(page.width_mm) << "mm\" height=\"" << num(page.height_mm)
    << "mm\" viewBox=\"0 0 " << num(page.width_mm) << " " << num(page.height_mm)
    << "\">\n"
    << "<!-- POSCOM targets; user units are millimetres. Print at 100 %, "
       "no fit-to-page. -->\n";
  for (const auto &r : page.rects) {
    const int g = static_cast<int>(std::lround(r.gray));
    o << "<rect class=\"" << r.role << "\" data-id=\"" << r.target_id
      << "\" x=\"" << num(r.x_mm) << "\" y=\"" << num(r.y_mm) << "\" width=\""
      << num(r.w_mm) << "\" height=\"" << num(r.h_mm) << "\" fill=\"rgb(" << g
      << "," << g << "," << g << ")\" shape-rendering=\"crispEdges\"/>\n";
  }
  for (const auto &t : page.texts)
    o << "<text x=\"" << num(t.x_mm) << "\" y=\"" << num(t.y_mm)
      << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\""
      << num(t.size_mm) << "\" fill=\"rgb(0,0,0)\">" << xml_escape(t.text)
      << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

std::vector<std::string> write_svg(const PrintDocument &doc,
                                   const std::string &path) {
  std::vector<std::string> files;
  std::string stem = path;
  if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".svg")
    stem = stem.substr(0, stem.size() - 4);
  for (size_t i = 0; i < doc.pages.size(); ++i) {
    const std::string f = doc.pages.size() == 1
                              ? path
                              : stem + "-p" + std::to_string(i + 1) + ".svg";
    std::ofstream out(f);
    if (!out)
      throw Error(f + ": cannot write SVG");
    out << page_to_svg(doc.pages[i]);
    if (!out)
      throw Error(f + ": write failed");
    files.push_back(f);
  }
  return files;
}

} // namespace poscom
