#include "poscom/train/print_pdf.h"

#include "poscom/core/error.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace poscom {

namespace {

std::string pdf_escape(const std::string &s) {
  std::string out;
  for (char c : s) {
    if (c == '(' || c == ')' || c == '\\')
      out += '\\';
    out += (c >= 32 && c < 127) ? c : '?';
  }
  return out;
}

// Content stream of one page; PDF's y axis points up from the bottom edge.
std::string page_content(const PrintPage &page) {
  const double k = kPointsPerMm, H = page.height_mm;
  std::ostringstream o;
  char buf[256];
  for (const auto &r : page.rects) {
    std::snprintf(buf, sizeof buf, "%.5f g %.4f %.4f %.4f %.4f re f\n",
                  r.gray / 255.0, r.x_mm * k, (H - r.y_mm - r.h_mm) * k,
                  r.w_mm * k, r.h_mm * k);
    o << buf;
  }
  for (const auto &t : page.texts) {
    std::snprintf(buf, sizeof buf, "0 g BT /F1 %.3f Tf %.4f %.4f Td (",
                  t.size_mm * k, t.x_mm * k, (H - t.y_mm) * k);
    o << buf << pdf_escape(t.text) << ") Tj ET\n";
  }
  return o.str();
}

} // namespace

std::string document_to_pdf(const PrintDocument &doc) {
  if (doc.pages.empty())
    throw Error("PDF: document has no pages");
  std::string out = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";
  std::vector<size_t> offsets; // of objects 1..N
  auto object = [&](const std::string &body) {
    offsets.push_back(out.size());
    out += std::to_string(offsets.size()) + " 0 obj\n" + body + "\nendobj\n";
  };
  const size_t n = doc.pages.size();
  object("<< /Type /Catalog /Pages 2 0 R >>");
  std::string kids;
  for (size_t i = 0; i < n; ++i)
    kids += std::to_string(4 + 2 * i) + " 0 R ";
  object("<< /Type /Pages /Kids [ " + kids + "] /Count " + std::to_string(n) +
         " >>");
  object("<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica "
         "/Encoding /WinAnsiEncoding >>");
  for (size_t i = 0; i < n; ++i) {
    const PrintPage &p = doc.pages[i];
    char box[128];
    std::snprintf(box, sizeof box, "[0 0 %.4f %.4f]", p.width_mm * kPointsPerMm,
                  p.height_mm * kPointsPerMm);
    object("<< /Type /Page /Parent 2 0 R /MediaBox " + std::string(box) +
           " /Resources << /Font << /F1 3 0 R >> >> /Contents " +
           std::to_string(5 + 2 * i) + " 0 R >>");
    const std::string content = page_content(p);
    object("<< /Length " + std::to_string(content.size()) + " >>\nstream\n" +
           content + "endstream");
  }
  const size_t xref = out.size();
  out += "xref\n0 " + std::to_string(offsets.size() + 1) + "\n";
  out += "0000000000 65535 f \n";
  char line[32];
  for (size_t off : offsets) {
    std::snprintf(line, sizeof line, "%010zu 00000 n \n", off);
    out += line;
  }
  out += "trailer\n<< /Size " + std::to_string(offsets.size() + 1) +
         " /Root 1 0 R >>\nstartxref\n" + std::to_string(xref) + "\n%%EOF\n";
  return out;
}

void write_pdf(const PrintDocument &doc, const std::string &path) {
  const std::string bytes = document_to_pdf(doc);
  std::ofstream out(path, std::ios::binary);
  if (!out)
    throw Error(path + ": cannot write PDF");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out)
    throw Error(path + ": write failed");
}

} // namespace poscom
