// Target-set choice on the thesis's measured tables 4.1 / 4.2.
#include "poscom/core/error.h"
#include "poscom/train/printer_response.h"
#include "poscom/train/ratio_table.h"
#include "poscom/train/target_set_choice.h"
#include "test_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

using namespace poscom;

namespace {

std::string data(const char *name) { return test::thesis_data(name); }

std::vector<RatioTable> thesis_tables() {
  return {load_ratio_table(data("table_4_1_ratios_camera_a.csv"), "A"),
          load_ratio_table(data("table_4_2_ratios_camera_b.csv"), "B")};
}

const CandidateStats &by_id(const std::vector<CandidateStats> &c, int id) {
  return *std::find_if(c.begin(), c.end(),
                       [&](const auto &x) { return x.id == id; });
}

} // namespace

TEST(RatioTable, ParsesThesisTables) {
  const auto t = thesis_tables();
  ASSERT_EQ(t[0].candidate_ids.size(), 14u);
  ASSERT_EQ(t[0].values.size(), 16u);
  EXPECT_EQ(t[0].candidate_ids.front(), 1);
  EXPECT_EQ(t[0].candidate_ids.back(), 14);
  EXPECT_DOUBLE_EQ(t[0].values[6][11], 0.857); // the OCR slip, as printed
  EXPECT_DOUBLE_EQ(t[1].values[0][13], 0.831);
}

TEST(RatioTable, BadInputNamesLineAndCell) {
  try {
    parse_ratio_table("condition,t1,t2\n1,0.1,abc\n", "x.csv", "A");
    FAIL();
  } catch (const Error &e) {
    EXPECT_STREQ(e.what(), "x.csv: line 2: \"abc\" is not a number");
  }
  try {
    parse_ratio_table("# c\ncondition,t1,t2\n1,0.1\n", "y.csv", "A");
    FAIL();
  } catch (const Error &e) {
    EXPECT_STREQ(e.what(), "y.csv: line 3: has 2 cells, header has 3");
  }
  EXPECT_THROW(parse_ratio_table("condition,t1\n1,1.7\n", "z", "A"), Error);
  EXPECT_THROW(load_ratio_table("/nonexistent/t.csv", "A"), Error);
}

TEST(TargetSetChoice, FindsTheOcrSlipAsTheOnlyOutlier) {
  TargetSetStats st;
  const auto c = candidate_statistics(thesis_tables(), {}, &st);
  EXPECT_EQ(st.candidates, 14);
  EXPECT_EQ(st.samples, 448);
  ASSERT_EQ(st.outliers, 1);
  const auto &t12 = by_id(c, 12);
  ASSERT_EQ(t12.outliers.size(), 1u);
  EXPECT_EQ(t12.outliers[0].sample.camera, "A");
  EXPECT_EQ(t12.outliers[0].sample.condition, "7");
  EXPECT_DOUBLE_EQ(t12.outliers[0].sample.ratio, 0.857);
  EXPECT_GT(t12.outliers[0].robust_sigmas, 8.0);
  EXPECT_EQ(t12.samples, 31);
  EXPECT_NEAR(st.z, 3.2905, 1e-3);
}

TEST(TargetSetChoice, ChosenSetHasSevenDisjointRangesAt999) {
  const auto tables = thesis_tables();
  TargetSetOptions o; // 99.9 %
  const auto c = candidate_statistics(tables, o);
  const SetReport chosen = choose_target_set(c, o);
  EXPECT_GE(chosen.ids.size(), 7u);
  EXPECT_FALSE(chosen.any_overlap);
  // Recompute each range from the raw readings, independently of the
  // library: mean +- max(z s, max deviation) without the one outlier.
  const double z = two_sided_z(0.999);
  std::map<int, std::pair<double, double>> range;
  for (int id : chosen.ids) {
    std::vector<double> v;
    for (const auto &t : tables)
      for (size_t r = 0; r < t.values.size(); ++r)
        for (size_t k = 0; k < t.candidate_ids.size(); ++k)
          if (t.candidate_ids[k] == id && t.values[r][k] != 0.857)
            v.push_back(t.values[r][k]);
    double m = 0, ss = 0, dev = 0;
    for (double x : v)
      m += x / v.size();
    for (double x : v)
      ss += (x - m) * (x - m), dev = std::max(dev, std::abs(x - m));
    const double h = std::max(z * std::sqrt(ss / (v.size() - 1)), dev);
    range[id] = {m - h, m + h};
  }
  for (size_t k = 1; k < chosen.ids.size(); ++k)
    EXPECT_LT(range[chosen.ids[k - 1]].second, range[chosen.ids[k]].first)
        << chosen.ids[k - 1] << "-" << chosen.ids[k];
  for (const auto &p : chosen.pairs) {
    EXPECT_GT(p.range_gap, 0);
    EXPECT_EQ(p.samples_in_other_range, 0);
    EXPECT_LT(p.p_lower_read_as_upper + p.p_upper_read_as_lower, 1e-4);
  }
  EXPECT_LT(chosen.confusion_rate, 1e-5);
}

TEST(TargetSetChoice, NoLargerDisjointSetExists) {
  const auto c = candidate_statistics(thesis_tables(), {});
  const SetReport chosen = choose_target_set(c, {});
  size_t best = 0;
  const size_t n = c.size(); // sorted by mean
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    const CandidateStats *prev = nullptr;
    bool ok = true;
    size_t count = 0;
    for (size_t i = 0; i < n && ok; ++i) {
      if (!(mask & (1u << i)))
        continue;
      ok = !prev || prev->range_max() < c[i].range_min();
      prev = &c[i], ++count;
    }
    if (ok)
      best = std::max(best, count);
  }
  EXPECT_EQ(chosen.ids.size(), best);
}

TEST(TargetSetChoice, ThesisSevenAreDisjointButTighterAtSixEight) {
  const auto c = candidate_statistics(thesis_tables(), {});
  const SetReport thesis = evaluate_target_set(c, {1, 4, 6, 8, 10, 12, 14});
  const SetReport chosen = choose_target_set(c, {});
  EXPECT_FALSE(thesis.any_overlap);
  ASSERT_EQ(thesis.pairs.size(), 6u);
  // The thesis's weakest pair is 6-8 (table 4.3 even overlaps there).
  const auto worst = std::min_element(
      thesis.pairs.begin(), thesis.pairs.end(), [](auto &a, auto &b) {
        return a.separation_sigmas < b.separation_sigmas;
      });
  EXPECT_EQ(worst->lower_id, 6);
  EXPECT_EQ(worst->upper_id, 8);
  EXPECT_NEAR(worst->separation_sigmas, 3.73, 0.01);
  EXPECT_GE(chosen.worst_separation_sigmas, thesis.worst_separation_sigmas);
  EXPECT_LT(thesis.confusion_rate, 1e-4);
}

TEST(TargetSetChoice, TableFourThreeRangesOverlap) {
  const auto refs =
      load_reference_ranges(data("table_4_3_selected_targets.csv"));
  ASSERT_EQ(refs.size(), 7u);
  std::vector<std::pair<int, int>> overlaps;
  for (size_t k = 1; k < refs.size(); ++k)
    if (refs[k].min <= refs[k - 1].max)
      overlaps.push_back({refs[k - 1].id, refs[k].id});
  const std::vector<std::pair<int, int>> expected = {{1, 4}, {6, 8}};
  EXPECT_EQ(overlaps, expected);
}

TEST(TargetSetChoice, StricterConfidenceNeverChoosesMore) {
  const auto tables = thesis_tables();
  size_t last = 100;
  for (double conf : {0.9, 0.99, 0.999, 0.99999, 0.9999999}) {
    TargetSetOptions o;
    o.confidence = conf;
    const auto n =
        choose_target_set(candidate_statistics(tables, o), o).ids.size();
    EXPECT_LE(n, last) << conf;
    last = n;
  }
}

TEST(TargetSetChoice, CatalogOfChosenSetAndOverlapMessage) {
  const auto c = candidate_statistics(thesis_tables(), {});
  const SetReport chosen = choose_target_set(c, {});
  const Catalog cat = catalog_for_set(c, chosen.ids);
  ASSERT_EQ(cat.size(), chosen.ids.size());
  for (const auto &e : cat.entries()) {
    EXPECT_NEAR(e.ratio, by_id(c, e.id).mean, 1e-12);
    EXPECT_NEAR(e.tolerance, by_id(c, e.id).half_width, 1e-12);
    EXPECT_EQ(*e.camera, "A+B");
  }
  try {
    catalog_for_set(c, {6, 7});
    FAIL() << "6 and 7 overlap";
  } catch (const Error &e) {
    EXPECT_NE(std::string(e.what()).find("overlaps id"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(evaluate_target_set(c, {1, 99}), Error);
}

TEST(PrinterResponse, ThesisDefaultIsTheTableMeans) {
  // Means over both cameras, the slip 0.857 read as 0.657.
  const auto t = thesis_tables();
  const PrinterResponse r = PrinterResponse::thesis_default();
  for (int k = 0; k < 14; ++k) {
    double sum = 0;
    int n = 0;
    for (const auto &tab : t)
      for (const auto &row : tab.values)
        sum += row[k] == 0.857 ? 0.657 : row[k], ++n;
    EXPECT_NEAR(r.ratio_for_gray(16.0 * k), sum / n, 6e-5)
        << "target " << k + 1;
  }
  EXPECT_DOUBLE_EQ(r.ratio_for_gray(255), 1.0);
  EXPECT_EQ(r.adjusted_points(), 0);
}

TEST(PrinterResponse, InverseAndMonotoneFit) {
  const PrinterResponse r = PrinterResponse::thesis_default();
  for (double ratio = 0.15; ratio < 0.99; ratio += 0.01)
    EXPECT_NEAR(r.ratio_for_gray(r.gray_for_ratio(ratio)), ratio, 1e-9);
  EXPECT_THROW(r.gray_for_ratio(0.05), Error);
  // A measured response that dips is pooled into a monotone one.
  const PrinterResponse m({0, 64, 128, 192, 255}, {0.1, 0.4, 0.35, 0.7, 1.0});
  EXPECT_EQ(m.adjusted_points(), 2);
  EXPECT_NEAR(m.ratio_for_gray(96), 0.375, 1e-12);
  for (int g = 1; g <= 255; ++g)
    EXPECT_GE(m.ratio_for_gray(g), m.ratio_for_gray(g - 1));
  EXPECT_THROW(PrinterResponse({0}, {0.5}), Error);
  EXPECT_THROW(PrinterResponse({0, 300}, {0.1, 0.5}), Error);
}
