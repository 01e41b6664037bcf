#include "image_io.h"
#include "poscom/core/error.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

using namespace poscom;

namespace {
std::string error_of(const std::string &path) {
  try {
    load_gray_image(path);
  } catch (const Error &e) {
    return e.what();
  }
  return "";
}
} // namespace

TEST(ImageIo, MissingAndBadFilesNameTheFile) {
  EXPECT_EQ(error_of("/nonexistent.png"),
            "/nonexistent.png: cannot open image file");
  const std::string junk = testing::TempDir() + "/poscom_junk.png";
  FILE *f = fopen(junk.c_str(), "w");
  fputs("not a png", f);
  fclose(f);
  EXPECT_EQ(error_of(junk), junk + ": not a readable image");
}

TEST(ImageIo, ColourBecomesGrayAnd16BitStays) {
  const std::string p8 = testing::TempDir() + "/poscom_c.png";
  cv::imwrite(p8, cv::Mat(4, 5, CV_8UC3, cv::Scalar(10, 20, 30)));
  const cv::Mat g = load_gray_image(p8);
  EXPECT_EQ(g.type(), CV_8UC1);
  EXPECT_EQ(g.cols, 5);
  const std::string p16 = testing::TempDir() + "/poscom_16.png";
  cv::imwrite(p16, cv::Mat(3, 3, CV_16UC1, cv::Scalar(40000)));
  const cv::Mat g16 = load_gray_image(p16);
  EXPECT_EQ(g16.type(), CV_16UC1);
  EXPECT_EQ(g16.at<uint16_t>(1, 1), 40000);
}

TEST(ImageIo, CheckRejectsWhatTheDetectorCannotTake) {
  EXPECT_THROW(check_gray_image(cv::Mat(), "x"), Error);
  EXPECT_THROW(check_gray_image(cv::Mat(2, 2, CV_32FC1), "x"), Error);
  EXPECT_THROW(check_gray_image(cv::Mat(2, 2, CV_8UC3), "x"), Error);
  EXPECT_NO_THROW(check_gray_image(cv::Mat(1, 1, CV_8UC1), "x"));
}
