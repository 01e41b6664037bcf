// Thesis table 5.1 reproduced in simulation: calibration from the 4 external
// corners detected in rendered 768x494 frames at CMM-known poses, then the
// six positions of the table.
#include "table51.h"
#include "test_env.h"

#include <cstdio>
#include <gtest/gtest.h>

using namespace poscom;

namespace {

std::vector<Table51Row> cases() {
  return load_table51_csv(test::thesis_data("table_5_1_positions.csv"));
}

} // namespace

TEST(Table51, RenderedAndDetectedCorners) {
  const auto rows = cases();
  ASSERT_EQ(rows.size(), 6u);
  const Table51Result r = simulate_table51(rows);
  std::printf("%s", format_table51(r).c_str());
  for (const auto &row : r.rows)
    EXPECT_TRUE(row.located) << "case " << row.case_number;
  EXPECT_GE(r.calibration_points, 80); // the thesis used about 100
  EXPECT_LE(r.rms_mm, 0.10);
  EXPECT_NEAR(r.thesis_cmm_rms_mm, 1.60, 0.01); // the thesis's own figure
}

TEST(Table51, ProjectedCornersWithNoise) {
  Table51Options o;
  o.render = false;
  const Table51Result r = simulate_table51(cases(), o);
  std::printf("%s", format_table51(r).c_str());
  for (const auto &row : r.rows)
    EXPECT_TRUE(row.located) << "case " << row.case_number;
  EXPECT_LE(r.rms_mm, 0.10);
}
