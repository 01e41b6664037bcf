// Printable targets: the SVG, PDF and PNG output read back equal the model.
#include "poscom/core/error.h"
#include "poscom/train/print_layout.h"
#include "poscom/train/print_pdf.h"
#include "poscom/train/print_raster.h"
#include "poscom/train/print_svg.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>

using namespace poscom;

namespace {

constexpr double kTolMm = 0.01;

PrintDocument default_doc(SheetSize sheet = SheetSize::kA4) {
  PrintOptions o;
  o.sheet = sheet;
  return layout_targets(Catalog::thesis_default().entries(),
                        PrinterResponse::thesis_default(), o);
}

struct ParsedRect {
  std::string role;
  int id;
  double x, y, w, h, gray;
};

std::vector<ParsedRect> parse_svg_rects(const std::string &svg) {
  std::vector<ParsedRect> out;
  const std::regex re("<rect class=\"([a-z-]+)\" data-id=\"(-?[0-9]+)\" "
                      "x=\"([-0-9.]+)\" y=\"([-0-9.]+)\" width=\"([0-9.]+)\" "
                      "height=\"([0-9.]+)\" fill=\"rgb\\(([0-9]+),");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), re);
       it != std::sregex_iterator(); ++it) {
    const auto &m = *it;
    out.push_back({m[1], std::stoi(m[2]), std::stod(m[3]), std::stod(m[4]),
                   std::stod(m[5]), std::stod(m[6]), std::stod(m[7])});
  }
  return out;
}

// Rectangles of every page's content stream, back in page mm (y down).
std::vector<std::vector<ParsedRect>> parse_pdf_rects(const std::string &pdf,
                                                     double page_h_mm) {
  std::vector<std::vector<ParsedRect>> pages;
  size_t pos = 0;
  while ((pos = pdf.find(">>\nstream\n", pos)) != std::string::npos) {
    pos += 10;
    const size_t end = pdf.find("endstream", pos);
    std::vector<ParsedRect> rects;
    size_t a = pos;
    while (a < end) {
      const size_t b = std::min(pdf.find('\n', a), end);
      double g, x, y, w, h;
      if (std::sscanf(pdf.substr(a, b - a).c_str(),
                      "%lf g %lf %lf %lf %lf re f", &g, &x, &y, &w, &h) == 5) {
        const double k = kPointsPerMm;
        rects.push_back(
            {"", -1, x / k, page_h_mm - (y + h) / k, w / k, h / k, g * 255});
      }
      a = b + 1;
    }
    pages.push_back(rects);
    pos = end;
  }
  return pages;
}

void expect_rect_eq(const ParsedRect &p, const PrintRect &m) {
  EXPECT_NEAR(p.x, m.x_mm, kTolMm);
  EXPECT_NEAR(p.y, m.y_mm, kTolMm);
  EXPECT_NEAR(p.w, m.w_mm, kTolMm);
  EXPECT_NEAR(p.h, m.h_mm, kTolMm);
  EXPECT_NEAR(p.gray, m.gray, 0.01);
}

// Stripe rectangles of a placed target, as target-frame corner sets, must
// hold the 8 vertices (docs/target.md) to 0.01 mm.
void expect_stripes_match_vertices(const std::vector<ParsedRect> &stripes,
                                   const PlacedTarget &t) {
  ASSERT_EQ(stripes.size(), 2u);
  const auto v = t.entry.geometry.vertices_2d_mm();
  for (int s = 0; s < 2; ++s) {
    const ParsedRect &r = stripes[s];
    // Page -> target frame: x_t = x_p - ox, y_t = oy - y_p.
    const double x0 = r.x - t.origin_mm.x(), x1 = x0 + r.w;
    const double y1 = t.origin_mm.y() - r.y, y0 = y1 - r.h;
    const Eigen::Vector2d corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((corners[k] - v[4 * s + k]).norm(), kTolMm)
          << "target " << t.entry.id << " v" << 4 * s + k;
  }
}

} // namespace

TEST(PrintLayout, DefaultCatalogOnA4) {
  const PrintDocument doc = default_doc();
  size_t targets = 0;
  for (const auto &p : doc.pages) {
    EXPECT_DOUBLE_EQ(p.width_mm, 210.0);
    EXPECT_DOUBLE_EQ(p.height_mm, 297.0);
    for (const auto &r : p.rects) {
      EXPECT_GE(r.x_mm, 10.0 - 1e-9);
      EXPECT_GE(r.y_mm, 10.0 - 1e-9);
      EXPECT_LE(r.x_mm + r.w_mm, 200.0 + 1e-9);
      EXPECT_LE(r.y_mm + r.h_mm, 287.0 + 1e-9);
    }
    targets += p.targets.size();
  }
  EXPECT_EQ(targets, 7u);
  EXPECT_EQ(doc.pages.size(), 4u); // 127 x 111.6 mm cards, two per A4
  // Target k of the thesis was printed at 16 (k - 1).
  EXPECT_DOUBLE_EQ(doc.pages[0].targets[0].stripe_gray, 0.0);
  EXPECT_DOUBLE_EQ(doc.pages[3].targets[0].stripe_gray, 208.0);
  for (const auto &p : doc.pages)
    for (const auto &t : p.targets)
      EXPECT_NEAR(t.printed_ratio, t.entry.ratio, 0.0025) << t.entry.id;
}

TEST(PrintLayout, LabelAndScaleBarOutsideFunctionalArea) {
  const PrintDocument doc = default_doc();
  for (const auto &p : doc.pages)
    for (const auto &t : p.targets) {
      const TargetGeometry &g = t.entry.geometry;
      // Functional area + surround: the card minus the label band.
      const double top = t.origin_mm.y() - g.stripe_length_mm / 2 - g.margin_mm;
      const double bottom = top + g.stripe_length_mm + 2 * g.margin_mm;
      for (const auto &r : p.rects)
        if (r.target_id == t.entry.id && r.role == "scale-bar") {
          EXPECT_GE(r.y_mm, bottom);
          EXPECT_DOUBLE_EQ(r.w_mm, 100.0 <= 0.6 * t.card_mm[2] ? 100.0 : 50.0);
        }
      for (const auto &x : p.texts)
        if (x.text.find("id " + std::to_string(t.entry.id) + " ") !=
            std::string::npos) {
          EXPECT_GE(x.y_mm - 0.7 * x.size_mm, bottom);
          EXPECT_LE(x.y_mm, t.card_mm[1] + t.card_mm[3]);
        }
    }
}

TEST(PrintSvg, GeometryEqualsModel) {
  const PrintDocument doc = default_doc();
  for (const auto &page : doc.pages) {
    const std::string svg = page_to_svg(page);
    EXPECT_NE(svg.find("width=\"210.0000mm\" height=\"297.0000mm\" viewBox=\"0 "
                       "0 210.0000 297.0000\""),
              std::string::npos);
    const auto rects = parse_svg_rects(svg);
    ASSERT_EQ(rects.size(), page.rects.size());
    for (size_t i = 0; i < rects.size(); ++i) {
      EXPECT_EQ(rects[i].role, page.rects[i].role);
      expect_rect_eq(rects[i], page.rects[i]);
    }
    for (const auto &t : page.targets) {
      std::vector<ParsedRect> stripes;
      for (const auto &r : rects)
        if (r.role == "stripe" && r.id == t.entry.id)
          stripes.push_back(r);
      expect_stripes_match_vertices(stripes, t);
    }
  }
}

TEST(PrintPdf, XrefOffsetsAndGeometryEqualModel) {
  const PrintDocument doc = default_doc(SheetSize::kLetter);
  const std::string pdf = document_to_pdf(doc);
  ASSERT_EQ(pdf.rfind("%PDF-1.4\n", 0), 0u);
  // startxref -> "xref"; every in-use entry -> "<n> 0 obj".
  const size_t sx = pdf.rfind("startxref\n");
  const size_t xref = std::stoul(pdf.substr(sx + 10));
  ASSERT_EQ(pdf.compare(xref, 5, "xref\n"), 0);
  int first = 0, count = 0;
  ASSERT_EQ(std::sscanf(pdf.c_str() + xref + 5, "%d %d", &first, &count), 2);
  EXPECT_EQ(count, 3 + 2 * static_cast<int>(doc.pages.size()) + 1);
  const size_t entries = pdf.find('\n', xref + 5) + 1;
  for (int n = 1; n < count; ++n) {
    const std::string e = pdf.substr(entries + 20 * n, 20);
    ASSERT_EQ(e.substr(10), " 00000 n \n") << n;
    const size_t off = std::stoul(e.substr(0, 10));
    EXPECT_EQ(pdf.compare(off, std::to_string(n).size() + 6,
                          std::to_string(n) + " 0 obj"),
              0)
        << "object " << n;
  }
  // Letter: 612 x 792 pt.
  EXPECT_NE(pdf.find("/MediaBox [0 0 612.0000 792.0000]"), std::string::npos);
  const auto pages = parse_pdf_rects(pdf, doc.pages[0].height_mm);
  ASSERT_EQ(pages.size(), doc.pages.size());
  for (size_t p = 0; p < pages.size(); ++p) {
    ASSERT_EQ(pages[p].size(), doc.pages[p].rects.size());
    for (size_t i = 0; i < pages[p].size(); ++i)
      expect_rect_eq(pages[p][i], doc.pages[p].rects[i]);
    for (const auto &t : doc.pages[p].targets) {
      std::vector<ParsedRect> stripes;
      for (size_t i = 0; i < pages[p].size(); ++i)
        if (doc.pages[p].rects[i].role == "stripe" &&
            doc.pages[p].rects[i].target_id == t.entry.id)
          stripes.push_back(pages[p][i]);
      expect_stripes_match_vertices(stripes, t);
    }
  }
}

TEST(PrintRaster, ExactAreaCoverage) {
  // A stripe at a non-integer pixel position: its darkness mass equals its
  // area and its centroid its centre, which whole-pixel drawing misses.
  PrintOptions o;
  o.sheet = SheetSize::kFit;
  CatalogEntry e;
  e.id = 3;
  e.ratio = 0.146; // gray 0: darkness 255 per covered pixel
  const PrintDocument doc =
      layout_targets({e}, PrinterResponse::thesis_default(), o);
  const PrintPage &page = doc.pages[0];
  RasterOptions ro;
  ro.dpi = 97.0; // 3.819 px/mm: edges fall mid-pixel
  ro.draw_text = false;
  const cv::Mat img = rasterize_page(page, ro);
  const double ppm = ro.dpi / 25.4;
  for (const auto &r : page.rects) {
    if (r.role != "stripe")
      continue;
    double mass = 0, mx = 0, my = 0;
    const int i0 = int(r.x_mm * ppm) - 2, i1 = int((r.x_mm + r.w_mm) * ppm) + 2;
    const int j0 = int(r.y_mm * ppm) - 2, j1 = int((r.y_mm + r.h_mm) * ppm) + 2;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double d = (255.0 - img.at<uchar>(j, i)) / 255.0;
        mass += d, mx += d * (i + 0.5), my += d * (j + 0.5);
      }
    const double area_px = r.w_mm * r.h_mm * ppm * ppm;
    EXPECT_NEAR(mass, area_px, 0.002 * area_px);
    EXPECT_NEAR(mx / mass / ppm, r.x_mm + r.w_mm / 2, kTolMm);
    EXPECT_NEAR(my / mass / ppm, r.y_mm + r.h_mm / 2, kTolMm);
  }
}

TEST(PrintLayout, BadInputMessages) {
  CatalogEntry e;
  e.id = 99;
  e.ratio = 0.05; // darker than black paper toner gives
  try {
    layout_targets({e}, PrinterResponse::thesis_default());
    FAIL();
  } catch (const Error &err) {
    EXPECT_EQ(
        std::string(err.what()).rfind("target 99: ratio 0.05: outside", 0), 0u)
        << err.what();
  }
  e.ratio = 0.5;
  e.geometry.stripe_length_mm = 400;
  try {
    layout_targets({e}, PrinterResponse::thesis_default());
    FAIL();
  } catch (const Error &err) {
    EXPECT_NE(std::string(err.what()).find("does not fit on the sheet"),
              std::string::npos);
  }
  EXPECT_THROW(parse_sheet_size("a3"), Error);
  EXPECT_THROW(write_pdf(default_doc(), "/nonexistent/dir/x.pdf"), Error);
}
