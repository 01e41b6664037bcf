// poscom-target: printable targets (SVG, PDF, PNG) at true size for one
// catalog entry or a whole catalog, laid out on A4 / Letter sheets.
#include "poscom/core/catalog.h"
#include "poscom/core/cli_args.h"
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

using namespace poscom;

namespace {

const char *kUsage =
    R"(usage: poscom-target [options] (--svg F | --pdf F | --png F)...

  --catalog FILE     catalog JSON (default: the thesis's seven targets)
  --id N             print only target N (with --ratio: a new target N)
  --ratio R          wanted brightness ratio of the new target --id N
  --sheet S          a4 (default), letter or fit (page = the cards)
  --response FILE    measured printer response, CSV "gray,ratio"; default:
                     the thesis's (target k printed at gray 16(k-1) on white,
                     ratios = means of tables 4.1/4.2, white 255 -> 1)
  --margin MM        white surround around the stripes (default: catalog's)
  --svg FILE         SVG, one file per page (FILE-pN.svg when several)
  --pdf FILE         PDF 1.4, all pages
  --png FILE         PNG per page at --dpi (default 300)
  --gray-steps G,G,..  print a gray-step chart of these levels instead
                     (for poscom-train --steps-rect); e.g. 0,32,...,224,255
Print at 100 % (no "fit to page"); check the scale bar with a ruler.
)";

std::vector<CatalogEntry> select_entries(const Catalog &catalog,
                                         std::optional<int> id,
                                         std::optional<double> ratio,
                                         std::optional<double> margin) {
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
  for (auto &e : out)
    if (margin)
      e.geometry.margin_mm = *margin;
  return out;
}

int run(int argc, char **argv) {
  std::string catalog_path, response_path, svg, pdf, png;
  std::optional<int> id;
  std::optional<double> ratio, margin;
  std::vector<double> steps;
  PrintOptions po;
  RasterOptions ro;
  ArgReader args(argc, argv);
  while (args.next()) {
    if (args.is_help()) {
      std::cout << kUsage;
      return 0;
    } else if (args.is("--catalog")) {
      catalog_path = args.value();
    } else if (args.is("--id")) {
      id = args.integer(0, 1000000);
    } else if (args.is("--ratio")) {
      ratio = args.number();
      if (!(*ratio > 0 && *ratio < 1))
        throw UsageError("--ratio: must be in (0, 1)");
    } else if (args.is("--sheet")) {
      const std::string v = args.value();
      try {
        po.sheet = parse_sheet_size(v);
      } catch (const Error &e) { // the library's message names --sheet
        throw UsageError(e.what());
      }
    } else if (args.is("--response")) {
      response_path = args.value();
    } else if (args.is("--margin")) {
      margin = args.number();
      if (*margin < 0)
        throw UsageError("--margin: must be >= 0");
    } else if (args.is("--svg")) {
      svg = args.value();
    } else if (args.is("--pdf")) {
      pdf = args.value();
    } else if (args.is("--png")) {
      png = args.value();
    } else if (args.is("--gray-steps")) {
      steps = args.numbers();
    } else if (args.is("--dpi")) {
      ro.dpi = args.number();
      if (!(ro.dpi > 0))
        throw UsageError("--dpi: must be > 0");
    } else {
      args.unknown();
    }
  }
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
      steps.empty() ? layout_targets(select_entries(catalog, id, ratio, margin),
                                     response, po)
                    : layout_gray_steps(steps, po);
  for (size_t p = 0; p < doc.pages.size(); ++p)
    for (const auto &t : doc.pages[p].targets)
      std::printf("page %zu: target %d ratio %.3f -> gray %.0f (prints "
                  "ratio %.4f), card %.1f x %.1f mm at (%.1f, %.1f) mm\n",
                  p + 1, t.entry.id, t.entry.ratio,
                  t.entry.polarity == Polarity::kDarkOnLight ? t.stripe_gray
                                                             : t.surround_gray,
                  t.printed_ratio, t.card_mm[2], t.card_mm[3], t.card_mm[0],
                  t.card_mm[1]);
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
