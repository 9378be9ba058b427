#include "decant/model/srdf.hpp"

#include "decant/model/model_error.hpp"
#include "decant/model/robot_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace decant {
namespace {

using test::expectModelError;

const char* const kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper"/>
  <link name="lower"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="lower"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
</robot>)";

RobotModel arm() { return parseUrdf(kArm, "arm.urdf", "base", "lower"); }

TEST(Srdf, ReadsDisabledCollisionsWithLinesAndReasons) {
  const std::string srdf = R"(<?xml version="1.0"?>
<robot name="arm">
  <group name="arm"><chain base_link="base" tip_link="lower"/></group>
  <disable_collisions link1="base" link2="upper" reason="Adjacent"/>
  <disable_collisions link1="base" link2="lower"/>
</robot>)";
  const auto pairs = parseSrdfDisabledCollisions(srdf, "arm.srdf", arm());
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].link1, "base");
  EXPECT_EQ(pairs[0].link2, "upper");
  EXPECT_EQ(pairs[0].reason, "Adjacent");
  EXPECT_EQ(pairs[0].line, 4);
  EXPECT_EQ(pairs[1].reason, "");
  EXPECT_EQ(pairs[1].line, 5);
}

TEST(Srdf, ErrorsNameFileLineAndAttribute) {
  const RobotModel robot = arm();
  const auto parse = [&](const std::string& text) { return [&robot, text] { parseSrdfDisabledCollisions(text, "arm.srdf", robot); }; };
  expectModelError(parse("<robot>\n  <disable_collisions link1=\"base\" link2=\"elbow\"/>\n</robot>"),
                   "disable_collisions.link2", "no link named 'elbow'");
  expectModelError(parse("<robot>\n\n  <disable_collisions link2=\"base\"/>\n</robot>"), "disable_collisions.link1",
                   "missing");
  expectModelError(parse("<robot>\n  <disable_collisions link1=\"base\" link2=\"base\"/>\n</robot>"),
                   "disable_collisions.link2", "with itself");
  expectModelError(parse("<robot>\n  <disable_collisions link1=\"base\" link2=\"upper\">\n</robot>"), "", "invalid XML");
  expectModelError(parse("<srdf/>"), "srdf", "must be <robot>");
  try {
    parseSrdfDisabledCollisions("<robot>\n\n\n  <disable_collisions link1=\"nope\" link2=\"base\"/>\n</robot>",
                                "arm.srdf", robot);
    FAIL() << "unknown link accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.file(), "arm.srdf");
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.field(), "disable_collisions.link1");
  }
}

TEST(Srdf, DescriptionAddsItsPairsToAllowedPairs) {
  test::TempDir dir;
  dir.write("arm.urdf", kArm);
  dir.write("srdf/arm.srdf", "<robot name=\"arm\">\n  <disable_collisions link1=\"base\" link2=\"lower\" reason=\"Never\"/>\n</robot>\n");
  const std::string header = "name: arm\nurdf: arm.urdf\nbase_link: base\ntip_link: lower\n";
  const RobotModel robot = loadRobot(dir.write("arm.yaml", header + "srdf: srdf/arm.srdf\n"));
  ASSERT_EQ(robot.allowed_pairs.size(), 1u);
  EXPECT_EQ(robot.allowed_pairs[0], std::make_pair(std::string("base"), std::string("lower")));
  EXPECT_NE(robot.srdf_file.find("arm.srdf"), std::string::npos);
  expectModelError([&] { loadRobot(dir.write("arm.yaml", header + "srdf: missing.srdf\n")); }, "srdf", "does not exist");
  dir.write("bad.srdf", "<robot name=\"arm\">\n  <disable_collisions link1=\"base\" link2=\"hand\"/>\n</robot>\n");
  try {
    loadRobot(dir.write("arm.yaml", header + "srdf: bad.srdf\n"));
    FAIL() << "unknown link accepted";
  } catch (const ModelError& e) {
    EXPECT_NE(e.file().find("bad.srdf"), std::string::npos);
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "disable_collisions.link2");
  }
}

}  // namespace
}  // namespace decant
