#include "poscom/train/print_layout.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace poscom {

namespace {

Eigen::Vector2d card_size_mm(const TargetGeometry &g, const PrintOptions &o) {
  return {g.total_width_mm() + 2 * g.margin_mm,
          g.stripe_length_mm + 2 * g.margin_mm + o.label_band_mm};
}

// Room a card needs on the page: the card plus its crop marks.
double crop_reach_mm(const PrintOptions &o) {
  return o.crop_mark_offset_mm + o.crop_mark_length_mm;
}

void add_crop_marks(PrintPage &page, const Eigen::Vector4d &c, int id,
                    const PrintOptions &o) {
  const double off = o.crop_mark_offset_mm, len = o.crop_mark_length_mm;
  const double t = o.crop_mark_width_mm;
  for (int cx = 0; cx < 2; ++cx) {
    for (int cy = 0; cy < 2; ++cy) {
      const double x = c[0] + cx * c[2], y = c[1] + cy * c[3];
      const double sx = cx ? 1 : -1, sy = cy ? 1 : -1;
      // Horizontal mark on the card's edge line, outside the card in x.
      const double hx = sx > 0 ? x + off : x - off - len;
      page.rects.push_back({hx, y - t / 2, len, t, 0, "crop-mark", id});
      const double vy = sy > 0 ? y + off : y - off - len;
      page.rects.push_back({x - t / 2, vy, t, len, 0, "crop-mark", id});
    }
  }
}

void add_label(PrintPage &page, const PlacedTarget &pt, const PrintOptions &o) {
  const TargetGeometry &g = pt.entry.geometry;
  const Eigen::Vector4d &c = pt.card_mm;
  const double band_top = c[1] + c[3] - o.label_band_mm;
  double bar = 0;
  for (double len : {100.0, 50.0, 20.0, 10.0})
    if (len <= 0.6 * c[2]) {
      bar = len;
      break;
    }
  const double x0 = c[0] + std::min(g.margin_mm, 0.1 * c[2]);
  const double mid = band_top + o.label_band_mm / 2;
  if (bar > 0)
    page.rects.push_back({x0, mid - o.scale_bar_height_mm / 2, bar,
                          o.scale_bar_height_mm, 0, "scale-bar", pt.entry.id});
  char text[160];
  std::snprintf(text, sizeof text, "POSCOM id %d  ratio %.3f  gray %.0f%s%s",
                pt.entry.id, pt.entry.ratio,
                pt.entry.polarity == Polarity::kDarkOnLight ? pt.stripe_gray
                                                            : pt.surround_gray,
                bar > 0 ? "  bar " : "",
                bar > 0 ? (std::to_string(int(bar)) + " mm").c_str() : "");
  // Text above the bar, inside the band.
  page.texts.push_back(
      {x0, mid - o.scale_bar_height_mm / 2 - 0.8, o.label_size_mm, text});
}

PlacedTarget add_card(PrintPage &page, const CatalogEntry &e,
                      const PrinterResponse &response, double x, double y,
                      const PrintOptions &o) {
  PlacedTarget pt;
  pt.entry = e;
  const TargetGeometry &g = e.geometry;
  double gray;
  try {
    gray = response.gray_for_ratio(e.ratio);
  } catch (const Error &err) {
    throw Error("target " + std::to_string(e.id) + ": " + err.what());
  }
  // Printers take whole 8-bit levels; every output draws the same level.
  gray = std::round(gray);
  pt.printed_ratio = response.ratio_for_gray(gray);
  const bool dark = e.polarity == Polarity::kDarkOnLight;
  pt.stripe_gray = dark ? gray : 255.0;
  pt.surround_gray = dark ? 255.0 : gray;
  const Eigen::Vector2d size = card_size_mm(g, o);
  pt.card_mm = {x, y, size.x(), size.y()};
  pt.origin_mm = {x + g.margin_mm + g.stripe_width_mm + g.gap_mm / 2,
                  y + g.margin_mm + g.stripe_length_mm / 2};
  page.rects.push_back(
      {x, y, size.x(), size.y(), pt.surround_gray, "card", e.id});
  for (int s = 0; s < 2; ++s)
    page.rects.push_back({x + g.margin_mm + s * (g.stripe_width_mm + g.gap_mm),
                          y + g.margin_mm, g.stripe_width_mm,
                          g.stripe_length_mm, pt.stripe_gray, "stripe", e.id});
  if (g.mark.present()) {
    // Full-contrast ink: black on a light card, bare paper on a dark one.
    const double s = g.mark.size_mm;
    page.rects.push_back({pt.origin_mm.x() + g.mark.x_mm - s / 2,
                          pt.origin_mm.y() - g.mark.y_mm - s / 2, s, s,
                          dark ? 0.0 : 255.0, "mark", e.id});
  }
  add_crop_marks(page, pt.card_mm, e.id, o);
  add_label(page, pt, o);
  page.targets.push_back(pt);
  return pt;
}

} // namespace

SheetSize parse_sheet_size(const std::string &name) {
  if (name == "a4")
    return SheetSize::kA4;
  if (name == "letter")
    return SheetSize::kLetter;
  if (name == "fit")
    return SheetSize::kFit;
  throw Error("--sheet: \"" + name + "\": expected a4, letter or fit");
}

Eigen::Vector2d sheet_size_mm(SheetSize sheet) {
  switch (sheet) {
  case SheetSize::kA4:
    return {210.0, 297.0};
  case SheetSize::kLetter:
    return {215.9, 279.4};
  case SheetSize::kFit:
    break;
  }
  throw Error("sheet: fit has no fixed size");
}

PrintDocument layout_targets(const std::vector<CatalogEntry> &entries,
                             const PrinterResponse &response,
                             const PrintOptions &o) {
  if (entries.empty())
    throw Error("layout: no targets to print");
  const double reach = crop_reach_mm(o);
  PrintDocument doc;
  if (o.sheet == SheetSize::kFit) {
    // One page just large enough: cards stacked top to bottom.
    PrintPage page;
    double y = reach;
    for (const auto &e : entries) {
      const Eigen::Vector2d s = card_size_mm(e.geometry, o);
      add_card(page, e, response, reach, y, o);
      page.width_mm = std::max(page.width_mm, s.x() + 2 * reach);
      y += s.y() + 2 * reach + o.spacing_mm;
    }
    page.height_mm = y - o.spacing_mm - reach;
    doc.pages.push_back(page);
    return doc;
  }
  const Eigen::Vector2d sheet = sheet_size_mm(o.sheet);
  const double left = o.page_margin_mm + reach;
  const double right = sheet.x() - o.page_margin_mm - reach;
  const double bottom = sheet.y() - o.page_margin_mm - reach;
  double x = left, y = left, row_h = 0;
  doc.pages.push_back({sheet.x(), sheet.y(), {}, {}, {}});
  for (const auto &e : entries) {
    const Eigen::Vector2d s = card_size_mm(e.geometry, o);
    if (left + s.x() > right || left + s.y() > bottom)
      throw Error("target " + std::to_string(e.id) + ": card " +
                  std::to_string(s.x()) + " x " + std::to_string(s.y()) +
                  " mm does not fit on the sheet");
    if (x + s.x() > right) { // next row
      x = left;
      y += row_h + 2 * reach + o.spacing_mm;
      row_h = 0;
    }
    if (y + s.y() > bottom) { // next page
      doc.pages.push_back({sheet.x(), sheet.y(), {}, {}, {}});
      x = y = left;
      row_h = 0;
    }
    add_card(doc.pages.back(), e, response, x, y, o);
    x += s.x() + 2 * reach + o.spacing_mm;
    row_h = std::max(row_h, s.y());
  }
  return doc;
}

PrintDocument layout_gray_steps(const std::vector<double> &grays,
                                const PrintOptions &o, double patch_mm) {
  if (grays.size() < 3)
    throw Error("gray steps: need at least 3 levels");
  for (double g : grays)
    if (!(g >= 0 && g <= 255))
      throw Error("gray steps: levels must be in 0..255");
  if (!(patch_mm > 0))
    throw Error("gray steps: patch size must be > 0");
  const double margin = 10.0, reach = crop_reach_mm(o);
  const double w = grays.size() * patch_mm + 2 * margin;
  const double h = patch_mm + 2 * margin + o.label_band_mm;
  PrintPage page;
  if (o.sheet == SheetSize::kFit) {
    page.width_mm = w + 2 * reach, page.height_mm = h + 2 * reach;
  } else {
    const Eigen::Vector2d s = sheet_size_mm(o.sheet);
    page.width_mm = s.x(), page.height_mm = s.y();
  }
  const double x0 =
      o.sheet == SheetSize::kFit ? reach : o.page_margin_mm + reach;
  if (x0 + w + reach > page.width_mm)
    throw Error("gray steps: chart of " + std::to_string(w) +
                " mm does not fit on the sheet");
  const Eigen::Vector4d card(x0, x0, w, h);
  page.rects.push_back({x0, x0, w, h, 255, "card", -1});
  for (size_t k = 0; k < grays.size(); ++k)
    page.rects.push_back({x0 + margin + k * patch_mm, x0 + margin, patch_mm,
                          patch_mm, std::round(grays[k]), "step", -1});
  add_crop_marks(page, card, -1, o);
  std::string text = "POSCOM gray steps:";
  for (double g : grays)
    text += " " + std::to_string(static_cast<int>(std::round(g)));
  page.texts.push_back(
      {x0 + margin, x0 + h - o.label_band_mm / 2, o.label_size_mm, text});
  PrintDocument doc;
  doc.pages.push_back(page);
  return doc;
}

} // namespace poscom
