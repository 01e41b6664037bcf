// poscom-target: printable targets (SVG, PDF, PNG) at true size for one
// catalog entry or a whole catalog, laid out on A4 / Letter sheets.
// Usage, options and exit codes: kInfo / options() below (--help).
#include "cli_args.h"
#include "poscom/core/catalog.h"
#include "poscom/core/error.h"
#include "poscom/train/print_layout.h"
#include "poscom/train/print_pdf.h"
#include "poscom/train/print_raster.h"
#include "poscom/train/print_svg.h"
#include "poscom/train/printer_response.h"

#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

using namespace poscom;

namespace {

const ToolInfo kInfo = {
    "poscom-target", "[options] (--svg FILE | --pdf FILE | --png FILE)...",
    "Writes printable targets at true size (SVG, PDF, PNG) for one catalog "
    "entry or a whole catalog, laid out on A4 or Letter sheets, or a "
    "gray-step chart for poscom-train --steps-rect. Prints per target the "
    "gray level it is printed at and the ratio that gives.\n\n"
    "Print at 100 % (no \"fit to page\"); check the scale bar with a ruler.",
    "poscom-target --sheet a4 --pdf targets.pdf", ""};

std::vector<CatalogEntry> select_entries(const Catalog &catalog,
                                         std::optional<int> id,
                                         std::optional<double> ratio,
                                         std::optional<double> margin,
                                         bool mark) {
  std::vector<CatalogEntry> out;
  if (ratio) {
    if (!id)
      throw Error("--ratio: needs --id for the new target");
    CatalogEntry e;
    e.id = *id;
    e.ratio = *ratio;
    out.push_back(e);
  } else if (id) {
    const CatalogEntry *e = catalog.find(*id);
    if (!e)
      throw Error("--id: target " + std::to_string(*id) +
                  " is not in the catalog");
    out.push_back(*e);
  } else {
    out = catalog.entries();
  }
  for (auto &e : out) {
    if (margin)
      e.geometry.margin_mm = *margin;
    if (mark)
      e.geometry.mark = e.geometry.default_mark();
    const std::string problem = e.geometry.mark_problem();
    if (!problem.empty())
      throw Error("target " + std::to_string(e.id) + ": mark: " + problem);
  }
  return out;
}

struct Args {
  std::string catalog_path, response_path, svg, pdf, png;
  std::optional<int> id;
  std::optional<double> ratio, margin;
  bool mark = false;
  std::vector<double> steps;
  PrintOptions po;
  RasterOptions ro;
};

std::vector<Option> options(Args &a) {
  return {
      {"--catalog", "FILE",
       "catalog JSON (default: the thesis's seven targets)",
       [&](ArgReader &r) { a.catalog_path = r.value(); }},
      {"--id", "N",
       "print only target N; with --ratio a new target N (default: all)",
       [&](ArgReader &r) { a.id = r.integer(0, 1000000); }},
      {"--ratio", "R",
       "wanted brightness ratio of the new target --id N, in (0, 1)",
       [&](ArgReader &r) {
         a.ratio = r.number();
         if (!(*a.ratio > 0 && *a.ratio < 1))
           throw UsageError("--ratio: must be in (0, 1)");
       }},
      {"--sheet", "a4|letter|fit",
       "page size; fit: the page is the cards (default: a4)",
       [&](ArgReader &r) {
         const std::string v = r.value();
         try {
           a.po.sheet = parse_sheet_size(v);
         } catch (const Error &e) { // the library's message names --sheet
           throw UsageError(e.what());
         }
       }},
      {"--response", "FILE",
       "measured printer response, CSV \"gray,ratio\" (default: the "
       "thesis's: target k printed at gray 16(k-1) on white, ratios = means "
       "of tables 4.1/4.2, white 255 -> 1)",
       [&](ArgReader &r) { a.response_path = r.value(); }},
      {"--margin", "MM",
       "white surround around the stripes in mm, >= 0 (default: the "
       "catalog's)",
       [&](ArgReader &r) {
         a.margin = r.number();
         if (*a.margin < 0)
           throw UsageError("--margin: must be >= 0");
       }},
      {"--mark", "",
       "give every target the recommended symmetry mark (a black square in "
       "the margin beyond stripe 0's +y end, docs/target.md \"Mark\"); "
       "catalog entries with \"mark\" are printed with theirs anyway",
       [&](ArgReader &) { a.mark = true; }},
      {"--svg", "FILE", "SVG, one file per page (FILE-pN.svg when several)",
       [&](ArgReader &r) { a.svg = r.value(); }},
      {"--pdf", "FILE", "PDF 1.4, all pages in one file",
       [&](ArgReader &r) { a.pdf = r.value(); }},
      {"--png", "FILE", "PNG per page at --dpi",
       [&](ArgReader &r) { a.png = r.value(); }},
      {"--dpi", "D", "PNG resolution in dots per inch, > 0 (default: 300)",
       [&](ArgReader &r) {
         a.ro.dpi = r.number();
         if (!(a.ro.dpi > 0))
           throw UsageError("--dpi: must be > 0");
       }},
      {"--gray-steps", "G,G,...",
       "print a gray-step chart of these gray levels (0..255) instead of "
       "targets, e.g. 0,32,64,96,128,160,192,224,255",
       [&](ArgReader &r) { a.steps = r.numbers(); }},
  };
}

int run(int argc, char **argv) {
  Args a;
  if (!parse_command_line(argc, argv, kInfo, options(a)))
    return 0;
  const std::string &catalog_path = a.catalog_path,
                    &response_path = a.response_path, &svg = a.svg,
                    &pdf = a.pdf, &png = a.png;
  const std::optional<int> &id = a.id;
  const std::optional<double> &ratio = a.ratio, &margin = a.margin;
  const std::vector<double> &steps = a.steps;
  const PrintOptions &po = a.po;
  const RasterOptions &ro = a.ro;
  if (svg.empty() && pdf.empty() && png.empty())
    throw UsageError("no output: give --svg, --pdf or --png (see --help)");
  if (ratio && !id)
    throw UsageError("--ratio: needs --id for the new target");
  const Catalog catalog = catalog_path.empty() ? Catalog::thesis_default()
                                               : load_catalog(catalog_path);
  const PrinterResponse response = response_path.empty()
                                       ? PrinterResponse::thesis_default()
                                       : load_printer_response(response_path);
  const PrintDocument doc =
      steps.empty()
          ? layout_targets(select_entries(catalog, id, ratio, margin, a.mark),
                           response, po)
          : layout_gray_steps(steps, po);
  for (size_t p = 0; p < doc.pages.size(); ++p)
    for (const auto &t : doc.pages[p].targets) {
      std::printf("page %zu: target %d ratio %.3f -> gray %.0f (prints "
                  "ratio %.4f), card %.1f x %.1f mm at (%.1f, %.1f) mm",
                  p + 1, t.entry.id, t.entry.ratio,
                  t.entry.polarity == Polarity::kDarkOnLight ? t.stripe_gray
                                                             : t.surround_gray,
                  t.printed_ratio, t.card_mm[2], t.card_mm[3], t.card_mm[0],
                  t.card_mm[1]);
      const TargetMark &m = t.entry.geometry.mark;
      if (m.present())
        std::printf(", mark %.1f mm square at (%.1f, %.1f) mm", m.size_mm,
                    m.x_mm, m.y_mm);
      std::printf("\n");
    }
  if (!svg.empty())
    for (const auto &f : write_svg(doc, svg))
      std::printf("wrote %s\n", f.c_str());
  if (!pdf.empty()) {
    write_pdf(doc, pdf);
    std::printf("wrote %s (%zu pages)\n", pdf.c_str(), doc.pages.size());
  }
  if (!png.empty())
    for (const auto &f : write_png(doc, png, ro))
      std::printf("wrote %s\n", f.c_str());
  return 0;
}

} // namespace

int main(int argc, char **argv) {
  return run_tool("poscom-target", [&] { return run(argc, argv); });
}
