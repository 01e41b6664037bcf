// A minimal PDF 1.4 of print pages: uncompressed content streams of filled
// rectangles ("re f" in DeviceGray) and Helvetica text (a standard font, not
// embedded), user units in points (1 mm = 72 / 25.4 pt), exact xref offsets.
#pragma once

#include "poscom/train/print_layout.h"

#include <string>

namespace poscom {

/// Points per millimetre.
constexpr double kPointsPerMm = 72.0 / 25.4;

/// The PDF bytes of a document (one PDF page per print page).
std::string document_to_pdf(const PrintDocument &doc);

/// Write the PDF; throws poscom::Error naming the file on failure.
void write_pdf(const PrintDocument &doc, const std::string &path);

} // namespace poscom
