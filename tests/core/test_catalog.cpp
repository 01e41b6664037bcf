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

TEST(Catalog, MarkIsOptionalPerEntry) {
  const Catalog c = parse_catalog_json(
      R"({"poscom_catalog": 1, "targets": [
        {"id": 1, "ratio": 0.2},
        {"id": 2, "ratio": 0.4, "mark": "square"},
        {"id": 3, "ratio": 0.6, "mark": {"x_mm": 40, "y_mm": -38, "size_mm": 8}}
      ]})",
      "cat.json");
  EXPECT_FALSE(c.find(1)->geometry.mark.present());
  const TargetMark &m2 = c.find(2)->geometry.mark;
  // The recommended place: the margin's corner beyond stripe 0's +y end.
  EXPECT_NEAR(m2.x_mm, -44.45, 1e-9);
  EXPECT_NEAR(m2.y_mm, 44.45, 1e-9);
  EXPECT_NEAR(m2.size_mm, 7.62, 1e-9);
  const TargetMark &m3 = c.find(3)->geometry.mark;
  EXPECT_DOUBLE_EQ(m3.x_mm, 40);
  EXPECT_DOUBLE_EQ(m3.y_mm, -38);
  EXPECT_DOUBLE_EQ(m3.size_mm, 8);
  const Catalog back = parse_catalog_json(catalog_to_json(c), "rt");
  EXPECT_FALSE(back.find(1)->geometry.mark.present());
  EXPECT_NEAR(back.find(2)->geometry.mark.y_mm, 44.45, 1e-9);
  EXPECT_DOUBLE_EQ(back.find(3)->geometry.mark.size_mm, 8);
  EXPECT_EQ(catalog_to_json(Catalog::thesis_default()).find("mark"),
            std::string::npos);
}

TEST(Catalog, MarkMustFitTheMargin) {
  auto one = [](const std::string &mark) {
    return error_of(R"({"poscom_catalog": 1, "targets": [{"id": 1,
      "ratio": 0.2, "mark": )" +
                    mark + "}]}");
  };
  EXPECT_EQ(one(R"("dot")"),
            "cat.json: targets[0].mark: must be \"square\" or an object");
  EXPECT_EQ(one(R"({"x_mm": -25, "y_mm": 0})"),
            "cat.json: targets[0].mark: must lie in the margin, clear of the "
            "stripes");
  EXPECT_EQ(one(R"({"y_mm": 48})"),
            "cat.json: targets[0].mark: must lie on the card, clear of its "
            "edge");
  EXPECT_EQ(one(R"({"size_mm": 0})"),
            "cat.json: targets[0].mark.size_mm: must be > 0");
  EXPECT_EQ(one(R"({"x_mm": "a"})"),
            "cat.json: targets[0].mark.x_mm: must be a number");
  EXPECT_EQ(one(R"("square")"), "");
}
