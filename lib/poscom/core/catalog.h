// Target catalog: which brightness ratio names which target (docs/catalog.md).
#pragma once

#include "poscom/core/target.h"

#include <optional>
#include <string>
#include <vector>

namespace poscom {

/// Whether the stripes are darker than the surround (the thesis's choice)
/// or lighter.
enum class Polarity { kDarkOnLight, kLightOnDark };

/// One target of the catalog.
struct CatalogEntry {
  int id = 0;
  /// Stripe brightness / surround brightness in linear intensity. For
  /// light-on-dark targets this is surround / stripe, so it stays in (0, 1).
  double ratio = 0.0;
  /// Half width of the accepted ratio range: ratio +- tolerance.
  double tolerance = 0.03;
  TargetGeometry geometry;
  Polarity polarity = Polarity::kDarkOnLight;
  /// Optional measured figures (brightness calibration, thesis appendix A).
  std::optional<double> ratio_stddev;
  /// Smallest edge gradient measured, in the thesis's unit: 3x3 Sobel
  /// magnitude in DN of an 8-bit full scale (table 4.3's "Min. GR").
  /// Informational: the detector applies its own gradient threshold.
  std::optional<double> min_gradient;
  std::optional<std::string> camera;

  double ratio_min() const { return ratio - tolerance; }
  double ratio_max() const { return ratio + tolerance; }
};

/// The set of targets a cell uses at once. Entries are kept sorted by ratio.
class Catalog {
public:
  Catalog() = default;
  /// Validates (see validate()); throws poscom::Error naming `source`.
  explicit Catalog(std::vector<CatalogEntry> entries,
                   const std::string &source = "catalog");

  const std::vector<CatalogEntry> &entries() const { return entries_; }
  bool empty() const { return entries_.empty(); }
  size_t size() const { return entries_.size(); }

  /// Entry with this id, or nullptr.
  const CatalogEntry *find(int id) const;

  /// The entry whose range holds `ratio` (ranges never overlap in a valid
  /// catalog), or nullptr.
  const CatalogEntry *match(double ratio) const;

  /// Loosest range over all entries: [min ratio_min, max ratio_max].
  double ratio_floor() const;
  double ratio_ceiling() const;

  /// The thesis's seven selected targets (table 4.3: ids 1, 4, 6, 8, 10, 12,
  /// 14; ratio = overall average, tolerance 0.030 so that no ranges overlap).
  static Catalog thesis_default();

  /// Throws poscom::Error("<source>: targets[i].<field>: <problem>") on a
  /// missing or duplicate id, a ratio outside (0, 1), a negative size or
  /// overlapping ratio ranges.
  static void validate(const std::vector<CatalogEntry> &entries,
                       const std::string &source);

private:
  std::vector<CatalogEntry> entries_;
};

/// Parse catalog JSON text; `source` names it in error messages.
Catalog parse_catalog_json(const std::string &text, const std::string &source);
/// Load a catalog file; errors name the file.
Catalog load_catalog(const std::string &path);
/// Catalog JSON text (docs/catalog.md layout, optional fields when present).
std::string catalog_to_json(const Catalog &catalog);
/// Write catalog JSON; throws poscom::Error when the file cannot be written.
void save_catalog(const Catalog &catalog, const std::string &path);

} // namespace poscom
