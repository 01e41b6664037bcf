#include "poscom/core/catalog.h"
#include "poscom/core/error.h"

#include <cstdio>
#include <fstream>
#include <gtest/gtest.h>

using namespace poscom;

namespace {

std::string error_of(const std::string &json) {
  try {
    parse_catalog_json(json, "cat.json");
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(Catalog, ThesisDefaultIsTable43) {
  const Catalog c = Catalog::thesis_default();
  ASSERT_EQ(c.size(), 7u);
  const int ids[] = {1, 4, 6, 8, 10, 12, 14};
  for (size_t i = 0; i < 7; ++i)
    EXPECT_EQ(c.entries()[i].id, ids[i]);
  EXPECT_DOUBLE_EQ(c.find(8)->ratio, 0.400);
  EXPECT_EQ(c.match(0.40)->id, 8);
  EXPECT_EQ(c.match(0.36)->id, 6);
  EXPECT_EQ(c.match(0.368), nullptr); // between the ranges of 6 and 8
  EXPECT_EQ(c.match(0.95), nullptr);
}

TEST(Catalog, JsonRoundTrip) {
  const Catalog c = Catalog::thesis_default();
  const Catalog back = parse_catalog_json(catalog_to_json(c), "rt");
  ASSERT_EQ(back.size(), c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(back.entries()[i].id, c.entries()[i].id);
    EXPECT_DOUBLE_EQ(back.entries()[i].ratio, c.entries()[i].ratio);
    EXPECT_DOUBLE_EQ(back.entries()[i].tolerance, c.entries()[i].tolerance);
    EXPECT_DOUBLE_EQ(*back.entries()[i].min_gradient,
                     *c.entries()[i].min_gradient);
  }
}

TEST(Catalog, SaveAndLoadFile) {
  const std::string path = testing::TempDir() + "/poscom_catalog_test.json";
  save_catalog(Catalog::thesis_default(), path);
  EXPECT_EQ(load_catalog(path).size(), 7u);
  std::remove(path.c_str());
}

TEST(Catalog, ErrorsNameFileAndField) {
  const std::string head = R"({"poscom_catalog": 1, "targets": [)";
  EXPECT_EQ(error_of(head + R"({"ratio": 0.2}]})"),
            "cat.json: targets[0].id: missing");
  EXPECT_EQ(error_of(head + R"({"id": 1, "ratio": 0.2},
                                {"id": 1, "ratio": 0.6}]})"),
            "cat.json: targets[1].id: duplicate id 1");
  EXPECT_EQ(error_of(head + R"({"id": 1, "ratio": 1.2}]})"),
            "cat.json: targets[0].ratio: must be in (0, 1)");
  EXPECT_EQ(error_of(head + R"({"id": 1, "ratio": 0.2, "gap_mm": -3}]})"),
            "cat.json: targets[0].gap_mm: must be > 0");
  EXPECT_EQ(error_of(head + R"({"id": 1, "ratio": "x"}]})"),
            "cat.json: targets[0].ratio: must be a number");
  EXPECT_NE(error_of(head + R"({"id": 1, "ratio": 0.30, "tolerance": 0.05},
                                {"id": 2, "ratio": 0.36, "tolerance": 0.02}]})")
                .find("targets[1].tolerance: ratio range of id 2"),
            std::string::npos);
  EXPECT_NE(error_of("{not json").find("cat.json: not valid JSON"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"targets": []})"),
            "cat.json: poscom_catalog: missing (expected 1)");
  EXPECT_EQ(error_of(head + "]}"), "cat.json: targets: is empty");
}

TEST(Catalog, MissingFile) {
  try {
    load_catalog("/nonexistent/cat.json");
    FAIL() << "no error";
  } catch (const Error &e) {
    EXPECT_STREQ(e.what(), "/nonexistent/cat.json: cannot open catalog file");
  }
}
