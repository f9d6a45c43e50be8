// scaffold — tests. SPDX-License-Identifier: MIT
// Anatomy files: the shipped humanoid16, and errors that cite file:line.
#include <gtest/gtest.h>

#include "nodes/anatomy/anatomy.h"
#include "test_util.h"

namespace scaffold::anatomy {
namespace {

TEST(Anatomy, ShippedHumanoid16HasTheSixteenParts) {
  const Anatomy a = load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
  const std::vector<std::string> expect = {"head", "neck", "chest", "abdomen", "upper_arm_l", "forearm_l", "hand_l", "upper_arm_r",
                                           "forearm_r", "hand_r", "thigh_l", "shin_l", "foot_l", "thigh_r", "shin_r", "foot_r"};
  ASSERT_EQ(a.parts.size(), 16u);
  for (const auto& n : expect) EXPECT_GE(a.find(n), 0) << n;
  EXPECT_EQ(a.parts[a.root()].name, "abdomen");
  EXPECT_EQ(a.parts[a.parts[a.find("hand_l")].parent].name, "forearm_l");
  EXPECT_EQ(a.parts[a.find("foot_l")].side, Side::Left);
  EXPECT_EQ(match_part(a, "Upper Arm L"), a.find("upper_arm_l"));
  EXPECT_EQ(match_part(a, "upper-arm-l"), a.find("upper_arm_l"));
  EXPECT_EQ(match_part(a, "tail"), -1);
}

std::string error(const std::string& text) { return test::error_of([&] { parse_anatomy(text, "c.anatomy"); }); }

TEST(Anatomy, AByteOrderMarkIsNotText) {
  EXPECT_EQ(error("\xEF\xBB\xBF" "format 1\npart body\npart tail parent body\n"), "no error");
  EXPECT_EQ(error("\xEF\xBB\xBF" "format 1\nprat body\n"), "c.anatomy:2: unknown keyword 'prat'; did you mean 'part'?");
}

TEST(Anatomy, ErrorsCiteFileAndLine) {
  EXPECT_EQ(error("format 1\npart body\npart tail parent bdy\n"), "c.anatomy:3: unknown part 'bdy'; did you mean 'body'?");
  EXPECT_EQ(error("format 1\npart body\n\npart body\n"), "c.anatomy:4: duplicate part 'body' (first on line 2)");
  EXPECT_EQ(error("format 1\npart a parent b\npart b parent a\n"), "c.anatomy:2: part 'a' is its own ancestor");
  EXPECT_EQ(error("format 1\npart a\nprat b\n"), "c.anatomy:3: unknown keyword 'prat'; did you mean 'part'?");
  EXPECT_EQ(error("part a\n"), "c.anatomy:1: an anatomy file starts with 'format 1'");
  EXPECT_EQ(error("format 1\npart a side up\n"), "c.anatomy:2: side must be left, right or center, not 'up'");
  EXPECT_EQ(error("format 1\npart a\nfit top b\n"), "c.anatomy:3: unknown part 'b'; did you mean 'a'?");
  EXPECT_EQ(error("format 1\npart a\npart b\n"), "c.anatomy:3: the parts must form one tree (one part without a parent); found 2");
  // The skeleton template and its rest pose.
  EXPECT_EQ(error("format 1\npart a\nbone hip knee\n"), "c.anatomy:3: expected: bone JOINT JOINT part PART (a bone without a part drives nothing)");
  EXPECT_EQ(error("format 1\npart a\nbone hip knee part a\nrest kne 0 0.5 0\n"),
            "c.anatomy:4: rest position for 'kne', which no bone line names; did you mean 'knee'?");
  EXPECT_EQ(error("format 1\npart a\nbone hip knee part a\nrest knee 0 0.5 0\nrest knee 0 0.4 0\n"),
            "c.anatomy:5: duplicate rest position for joint 'knee' (first on line 4)");
  EXPECT_EQ(error("format 1\npart a\nbone hip knee part a\nrest knee 0 half 0\n"), "c.anatomy:4: 'half' is not a number (expected: rest JOINT X Y Z)");
  // What strtod also reads is no number here (a NaN rest joint left the embedding no vertex to
  // start a limb from, and it wrote outside its arrays).
  for (const char* w : {"nan", "inf", "-inf", "0x1", "1e999", "0.5.5"})
    EXPECT_EQ(error(std::string("format 1\npart a\nbone hip knee part a\nrest knee 0 ") + w + " 0\n"),
              std::string("c.anatomy:4: '") + w + "' is not a number (expected: rest JOINT X Y Z)");
  EXPECT_EQ(error("format 1\npart a\nbone hip knee part a\nrest knee 0 0.5\n"), "c.anatomy:4: expected: rest JOINT X Y Z");
}

TEST(Anatomy, Humanoid16HasARestPoseForEveryJoint) {
  const Anatomy a = load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
  for (const auto& b : a.skeleton)
    for (const std::string* j : {&b.from, &b.to}) EXPECT_TRUE(a.rest.count(*j)) << *j;
  // Left at +X, and the top of the head at the top.
  EXPECT_GT(a.rest.at("hand_tip_l").x, 0);
  EXPECT_LT(a.rest.at("hand_tip_r").x, 0);
  for (const auto& [name, r] : a.rest) EXPECT_LE(r.y, a.rest.at("head_top").y) << name;
}

}  // namespace
}  // namespace scaffold::anatomy
