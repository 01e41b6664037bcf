// The printable target: what goes on paper, in millimetres, as a list of
// filled rectangles and text lines on pages. The SVG, PDF and PNG writers
// only draw this model, so a test can compare any of them against it.
//
// Page coordinates: origin at the top-left corner of the page, x right,
// y down (mm). A card is the white paper around one target: the surround
// margin the detector measures (TargetGeometry::margin_mm) on every side,
// plus a label band below it that carries the id label and the scale bar,
// outside the functional area. Crop marks sit outside the card.
#pragma once

#include "poscom/core/catalog.h"
#include "poscom/train/printer_response.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace poscom {

enum class SheetSize { kFit, kA4, kLetter };

/// "a4", "letter" or "fit"; throws poscom::Error on anything else.
SheetSize parse_sheet_size(const std::string &name);

struct PrintOptions {
  SheetSize sheet = SheetSize::kA4;
  /// Band of card below the bottom surround for the label and scale bar;
  /// keeps both away from the surround the detector measures.
  double label_band_mm = 10.0;
  /// Crop marks: gap from the card corner, length, line width.
  double crop_mark_offset_mm = 2.0;
  double crop_mark_length_mm = 5.0;
  double crop_mark_width_mm = 0.2;
  /// Scale bar: the longest of 100/50/20/10 mm that fits in 60 % of the card
  /// width; its thickness.
  double scale_bar_height_mm = 1.0;
  /// Height of the label text (cap height about 0.7 of it).
  double label_size_mm = 3.0;
  /// Empty paper kept at the page edges (printers cannot print there) and
  /// between the crop-mark boxes of neighbouring cards.
  double page_margin_mm = 10.0;
  double spacing_mm = 3.0;
};

/// A filled rectangle. `role`: "card", "stripe", "mark" (the symmetry mark),
/// "scale-bar", "crop-mark".
struct PrintRect {
  double x_mm = 0, y_mm = 0, w_mm = 0, h_mm = 0;
  /// Fill, 0 (black) .. 255 (white paper).
  double gray = 0;
  std::string role;
  int target_id = -1;
};

/// One line of text, left-aligned at its baseline.
struct PrintText {
  double x_mm = 0, y_mm = 0, size_mm = 3;
  std::string text;
};

/// Where one target landed: its entry, stripe gray and the page position of
/// its target-frame origin (target x = page x, target y = -page y).
struct PlacedTarget {
  CatalogEntry entry;
  double stripe_gray = 0;
  double surround_gray = 255;
  /// Ratio the response gives for the whole gray level actually printed.
  double printed_ratio = 0;
  Eigen::Vector2d origin_mm = Eigen::Vector2d::Zero();
  /// Card rectangle on the page (x, y, w, h), label band included.
  Eigen::Vector4d card_mm = Eigen::Vector4d::Zero();
};

struct PrintPage {
  double width_mm = 0, height_mm = 0;
  std::vector<PrintRect> rects; // drawn in order
  std::vector<PrintText> texts;
  std::vector<PlacedTarget> targets;
};

struct PrintDocument {
  std::vector<PrintPage> pages;
};

/// Lay out targets on pages. Stripe (or, light-on-dark, surround) gray comes
/// from the entry's ratio through `response`. Throws poscom::Error
/// "target <id>: ..." when a ratio cannot be printed or a card does not fit
/// on the sheet.
PrintDocument layout_targets(const std::vector<CatalogEntry> &entries,
                             const PrinterResponse &response,
                             const PrintOptions &options = PrintOptions());

/// A gray-step chart for measuring the camera response (tools/poscom-train
/// --steps-rect): square patches of the given printed gray levels side by
/// side in one row on a white card, with crop marks and a label. Rects of
/// role "step" in the order of `grays`.
PrintDocument layout_gray_steps(const std::vector<double> &grays,
                                const PrintOptions &options = PrintOptions(),
                                double patch_mm = 15.0);

/// Page size of a sheet (mm); kFit has none (throws).
Eigen::Vector2d sheet_size_mm(SheetSize sheet);

} // namespace poscom
