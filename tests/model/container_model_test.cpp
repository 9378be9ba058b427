#include "decant/core/units.hpp"
#include "decant/model/container_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace decant {
namespace {

using test::expectModelError;

const std::string kCup = R"(name: cup
role: source
description: test cup
empty_mass: 0.1
graspable:
  p1: [0, 0, 0.02]
  p2: [0, 0, 0.09]
  width: 0.07
mouth:
  circle: {center: [0, 0, 0.1], radius: 0.035, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.035, length: 0.1}, position: [0, 0, 0.05]}
  - {name: handle, box: {size: [0.02, 0.01, 0.06]}, position: [0.045, 0, 0.05]}
inner:
  radius: 0.032
  height: 0.095
  mouth_opening: 0.064
)";

/// kCup with the first occurrence of `from` replaced by `to`.
std::string edit(const std::string& from, const std::string& to) {
  std::string text = kCup;
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(ContainerModel, ParsesAndComputesBoundingBox) {
  const ContainerModel c = parseContainer(kCup, "cup.yaml");
  EXPECT_EQ(c.name, "cup");
  EXPECT_EQ(c.role, ContainerRole::Source);
  ASSERT_TRUE(c.graspable);
  EXPECT_DOUBLE_EQ(c.graspable->width, 0.07);
  ASSERT_EQ(c.mouth.size(), 12u);
  EXPECT_TRUE(c.mouthCentre().isApprox(Vec3(0, 0, 0.1), 1e-12));
  EXPECT_NEAR(c.bounding_box.max().x(), 0.055, 1e-12);  // handle reaches 0.045 + 0.01
  EXPECT_NEAR(c.bounding_box.min().z(), 0.0, 1e-12);
  EXPECT_NEAR(c.bounding_box.max().z(), 0.1, 1e-12);
  EXPECT_NEAR(c.initial_pouring_angle, deg2rad(45), 1e-15);
}

TEST(ContainerModel, EllipseAndPointsMouths) {
  const auto ellipse = parseContainer(
      edit("circle: {center: [0, 0, 0.1], radius: 0.035, segments: 12}",
           "ellipse: {center: [0.02, 0, 0.1], radius_x: 0.01, radius_y: 0.005, segments: 8}"),
      "cup.yaml");
  EXPECT_EQ(ellipse.mouth.size(), 8u);
  EXPECT_NEAR(ellipse.mouthCentre().x(), 0.02, 1e-12);
  const auto square = parseContainer(
      edit("circle: {center: [0, 0, 0.1], radius: 0.035, segments: 12}",
           "points: [[0.01, 0.01, 0.1], [-0.01, 0.01, 0.1], [-0.01, -0.01, 0.1], [0.01, -0.01, 0.1]]"),
      "cup.yaml");
  EXPECT_EQ(square.mouth.size(), 4u);
}

TEST(ContainerModel, RefusesBadPolygons) {
  const std::string circle = "circle: {center: [0, 0, 0.1], radius: 0.035, segments: 12}";
  expectModelError([&] { parseContainer(edit(circle, "points: [[0, 0, 0.1], [0.01, 0, 0.1]]"), "cup.yaml"); },
                   "mouth.points", "at least 3 points");
  // A bow tie: edges 0 and 2 cross.
  expectModelError(
      [&] {
        parseContainer(edit(circle, "points: [[0, 0, 0.1], [0.02, 0.02, 0.1], [0.02, 0, 0.1], [0, 0.02, 0.1]]"),
                       "cup.yaml");
      },
      "mouth.points", "intersects itself");
  expectModelError(
      [&] { parseContainer(edit(circle, "points: [[0, 0, 0.1], [0.01, 0, 0.1], [0.02, 0, 0.1]]"), "cup.yaml"); },
      "mouth.points", "no area");
  expectModelError([&] { parseContainer(edit("segments: 12", "segments: 2"), "cup.yaml"); }, "mouth.circle.segments",
                   "within [3, 1024]");
}

TEST(ContainerModel, RefusesMissingUnknownNaNInfiniteAndNegative) {
  expectModelError([&] { parseContainer(edit("empty_mass: 0.1\n", ""), "cup.yaml"); }, "empty_mass",
                   "missing required field");
  expectModelError([&] { parseContainer(kCup + "colour: blue\n", "cup.yaml"); }, "colour", "unknown field");
  expectModelError([&] { parseContainer(edit("width: 0.07", "width: .nan"), "cup.yaml"); }, "graspable.width",
                   "NaN is not allowed");
  expectModelError([&] { parseContainer(edit("height: 0.095", "height: .inf"), "cup.yaml"); }, "inner.height",
                   "infinite values are not allowed");
  expectModelError([&] { parseContainer(edit("radius: 0.035, length: 0.1", "radius: -0.035, length: 0.1"), "cup.yaml"); },
                   "collision[0].cylinder.radius", "must be positive");
  expectModelError([&] { parseContainer(edit("size: [0.02, 0.01, 0.06]", "size: [0.02, 0, 0.06]"), "cup.yaml"); },
                   "collision[1].box.size", "must be positive");
  expectModelError([&] { parseContainer(edit("role: source", "role: sink"), "cup.yaml"); }, "role",
                   "must be one of source, receiver");
  expectModelError([&] { parseContainer(edit("width: 0.07", "width: wide"), "cup.yaml"); }, "graspable.width",
                   "expected a number");
}

TEST(ContainerModel, QuaternionsNormalisedWithinToleranceRefusedBeyond) {
  const std::string pose = "position: [0, 0, 0.05]}";
  const auto near_unit =
      parseContainer(edit(pose, "position: [0, 0, 0.05], quat_xyzw: [0, 0, 0.7071068, 0.7071068]}"), "cup.yaml");
  EXPECT_NEAR(Eigen::Quaterniond(near_unit.collision[0].origin.linear()).norm(), 1.0, 1e-15);
  expectModelError(
      [&] { parseContainer(edit(pose, "position: [0, 0, 0.05], quat_xyzw: [0, 0, 0.7, 0.7]}"), "cup.yaml"); },
      "collision[0].quat_xyzw", "not unit length");
  expectModelError(
      [&] { parseContainer(edit(pose, "position: [0, 0, 0.05], rpy: [0, 0, 1], quat_xyzw: [0, 0, 0, 1]}"), "cup.yaml"); },
      "collision[0].quat_xyzw", "either rpy or quat_xyzw");
}

TEST(ContainerModel, RefusesDuplicateShapeNamesAndSourcesWithoutGrasp) {
  expectModelError([&] { parseContainer(edit("name: handle", "name: body"), "cup.yaml"); }, "collision[1].name",
                   "duplicate shape name 'body'");
  std::string no_grasp = kCup;
  no_grasp.erase(no_grasp.find("graspable:"), no_grasp.find("mouth:") - no_grasp.find("graspable:"));
  expectModelError([&] { parseContainer(no_grasp, "cup.yaml"); }, "graspable", "missing required field");
  std::string receiver = no_grasp;
  receiver.replace(receiver.find("role: source"), 12, "role: receiver");
  EXPECT_NO_THROW(parseContainer(receiver, "cup.yaml"));
}

TEST(ContainerModel, SyntaxErrorsCarryTheLine) {
  try {
    parseContainer("name: cup\nrole: [source\n", "broken.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.file(), "broken.yaml");
    EXPECT_GT(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos);
  }
}

/// The full message of the ModelError f throws ("" when it throws none).
std::string modelErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ModelError";
  return "";
}

TEST(ContainerModel, DuplicateKeysAreRefusedAtTheSecondOccurrence) {
  // yaml-cpp keeps both entries and answers lookups with the first: the second role would be dropped.
  EXPECT_EQ(modelErrorOf([] { parseContainer(kCup + "role: receiver\n", "cup.yaml"); }),
            "cup.yaml:18: field 'role': duplicate key 'role' (first at line 2)");
  // Quoting does not make a key different.
  EXPECT_EQ(modelErrorOf([] { parseContainer(kCup + "\"role\": receiver\n", "cup.yaml"); }),
            "cup.yaml:18: field 'role': duplicate key 'role' (first at line 2)");
  // A nested block mapping.
  EXPECT_EQ(modelErrorOf([] { parseContainer(edit("  width: 0.07", "  width: 0.07\n  p1: [0, 0, 0.03]"), "cup.yaml"); }),
            "cup.yaml:9: field 'graspable.p1': duplicate key 'p1' (first at line 6)");
  // Flow mappings, in a sequence and nested in another flow mapping.
  EXPECT_EQ(modelErrorOf([] { parseContainer(edit("{name: body, cylinder", "{name: body, name: rim, cylinder"), "cup.yaml"); }),
            "cup.yaml:12: field 'collision[0].name': duplicate key 'name' (first at line 12)");
  EXPECT_EQ(modelErrorOf([] { parseContainer(edit("radius: 0.035, segments", "radius: 0.035, radius: 1, segments"), "cup.yaml"); }),
            "cup.yaml:10: field 'mouth.circle.radius': duplicate key 'radius' (first at line 10)");
  // Even where no reader looks (the first key no reader knows is refused later, the duplicate first).
  EXPECT_EQ(modelErrorOf([] { parseContainer(kCup + "notes: {a: 1, a: 2}\n", "cup.yaml"); }),
            "cup.yaml:18: field 'notes.a': duplicate key 'a' (first at line 18)");
  // Keys that differ are fine in different mappings.
  EXPECT_NO_THROW(parseContainer(kCup, "cup.yaml"));
}

TEST(ContainerModel, AliasesAreWalkedOnceWhenLookingForDuplicates) {
  // Nine levels of ten aliases each would be 10^9 nodes expanded; every collection is walked once.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 10; ++level) {
    const std::string previous = "*a" + std::to_string(level - 1);
    bomb += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [" + previous;
    for (int i = 1; i < 10; ++i) bomb += ", " + previous;
    bomb += "]\n";
  }
  expectModelError([&] { parseContainer(bomb, "bomb.yaml"); }, "name", "missing required field");
  // A duplicate inside an aliased mapping is reported once, at its own line.
  EXPECT_EQ(modelErrorOf([] { parseContainer("m: &m {k: 1, k: 2}\nn: *m\n", "alias.yaml"); }),
            "alias.yaml:1: field 'm.k': duplicate key 'k' (first at line 1)");
}

TEST(ContainerModel, ErrorLinePointsAtTheField) {
  try {
    parseContainer(edit("height: 0.095", "height: -1"), "cup.yaml");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(e.line(), 16) << e.what();  // "  height: -1" is line 16 of kCup
    EXPECT_EQ(std::string(e.what()).rfind("cup.yaml:16: field 'inner.height'", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace decant
