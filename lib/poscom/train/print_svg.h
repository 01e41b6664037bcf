// SVG of a print page at true size: width/height in mm, viewBox in mm.
#pragma once

#include "poscom/train/print_layout.h"

#include <string>

namespace poscom {

/// SVG text of one page. Rects carry class="<role>" and data-id="<id>".
std::string page_to_svg(const PrintPage &page);

/// Write the document: `path` for a single page, otherwise
/// "<stem>-p<N>.svg" per page. Returns the files written; throws
/// poscom::Error naming a file that cannot be written.
std::vector<std::string> write_svg(const PrintDocument &doc,
                                   const std::string &path);

} // namespace poscom
