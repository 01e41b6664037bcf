// Reference-frame names: every name the Locator, the elements and the JSON
// lines use parses to its frame and formats back to the same name.
#include "poscom/core/reference_frame.h"

#include "poscom/core/error.h"

#include <gtest/gtest.h>

using namespace poscom;

TEST(ReferenceFrame, NamesRoundTrip) {
  for (const char *name : {"", "left-camera", "world", "model", "target:0",
                           "target:4", "target:1000000"})
    EXPECT_EQ(to_string(parse_reference_frame(name)), name);
  EXPECT_EQ(parse_reference_frame("left-camera").kind, FrameKind::kLeftCamera);
  EXPECT_EQ(parse_reference_frame("").kind, FrameKind::kAutomatic);
  const ReferenceFrame t = parse_reference_frame("target:17");
  EXPECT_EQ(t.kind, FrameKind::kTarget);
  EXPECT_EQ(t.target_id, 17);
}

TEST(ReferenceFrame, BareIdIsATarget) {
  EXPECT_EQ(parse_reference_frame("4"), ReferenceFrame::target(4));
  EXPECT_EQ(to_string(parse_reference_frame("007")), "target:7");
}

TEST(ReferenceFrame, BadNamesThrowNamingTheText) {
  for (const char *bad :
       {"elsewhere", "target:", "target:x", "target:-1", "target:1000001",
        "99999999999999999999", "4x", "Left-Camera"}) {
    try {
      parse_reference_frame(bad);
      ADD_FAILURE() << bad << " parsed";
    } catch (const Error &e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(ReferenceFrame, PublishedNamesOfAWorldMapAreWorldFrames) {
  const auto cell = published_reference_frame("cell");
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->kind, FrameKind::kWorld);
  EXPECT_EQ(to_string(*cell), "cell");
  EXPECT_EQ(published_reference_frame("world")->kind, FrameKind::kWorld);
  EXPECT_EQ(*published_reference_frame("target:3"), ReferenceFrame::target(3));
  EXPECT_EQ(published_reference_frame("left-camera")->kind,
            FrameKind::kLeftCamera);
  // Not a frame poses can be in: the automatic choice, the model's own
  // name for "whatever it is", a malformed target.
  EXPECT_FALSE(published_reference_frame(""));
  EXPECT_FALSE(published_reference_frame("model"));
  EXPECT_FALSE(published_reference_frame("target:x"));
  EXPECT_NE(ReferenceFrame::world("cell"), ReferenceFrame::world());
}
