#include "decant/core/units.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_limits.hpp"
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

/// `text` with the first occurrence of `from` replaced by `to`.
std::string edit_text(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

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

TEST(ContainerModel, RaisedInnerBottom) {
  // A stemmed glass: the bowl's inner bottom 0.05 m above the base.
  const ContainerModel flat = parseContainer(kCup, "cup.yaml");
  EXPECT_DOUBLE_EQ(flat.inner.bottom, 0.0);  // shipped files, without the field, keep z = 0
  const ContainerModel raised = parseContainer(edit("  height: 0.095", "  bottom: 0.05\n  height: 0.045"), "cup.yaml");
  EXPECT_DOUBLE_EQ(raised.inner.bottom, 0.05);
  EXPECT_DOUBLE_EQ(raised.inner.height, 0.045);
  expectModelError([&] { parseContainer(edit("  height: 0.095", "  bottom: -0.01\n  height: 0.095"), "cup.yaml"); },
                   "inner.bottom", "must not be negative");
  expectModelError([&] { parseContainer(edit("  height: 0.095", "  bottom: .nan\n  height: 0.095"), "cup.yaml"); },
                   "inner.bottom", "");
}

const std::string kGlass = R"(name: glass
role: source
empty_mass: 0.15
graspable: {p1: [0, 0, 0.02], p2: [0, 0, 0.08], width: 0.008}
revolved:
  outer: [[0.035, 0], [0.035, 0.005], [0.004, 0.005], [0.004, 0.09], [0.03, 0.09], [0.042, 0.2]]
  inner: [[0.026, 0.095], [0.04, 0.2]]
collision:
  - {name: foot_pad, cylinder: {radius: 0.036, length: 0.002}, position: [0, 0, 0.001]}
)";

TEST(ContainerModel, RevolvedProfilesDeriveTheBodyTheMouthAndTheInnerVolume) {
  // A stemmed glass: a foot, a stem and a flaring bowl raised on it.
  const ContainerModel glass = parseContainer(kGlass, "glass.yaml");
  EXPECT_NEAR(glass.inner.bottom, 0.095, 1e-12);
  EXPECT_NEAR(glass.inner.height, 0.105, 1e-12);
  EXPECT_NEAR(glass.inner.radius, 0.04, 1e-12);
  EXPECT_NEAR(glass.inner.mouth_opening, 0.08, 1e-12);
  ASSERT_EQ(glass.inner.profile.size(), 2u);
  ASSERT_EQ(glass.mouth.size(), 16u);  // the rim circle at the inner profile's top
  for (const Vec3& m : glass.mouth) {
    EXPECT_NEAR(m.head<2>().norm(), 0.04, 1e-12);
    EXPECT_NEAR(m.z(), 0.2, 1e-12);
  }
  // Collision: the profile's cylinders (the bowl cut into 3 mm radius steps) and the extra pad.
  EXPECT_EQ(glass.collision.back().name, "foot_pad");
  EXPECT_GT(glass.collision.size(), 4u);
  EXPECT_NEAR(glass.bounding_box.max().z(), 0.2, 1e-12);
  EXPECT_NEAR(glass.bounding_box.max().x(), 0.042, 1e-12);
  EXPECT_NEAR(glass.bounding_box.min().z(), 0.0, 1e-12);
  // The stem is thin: at 50 mm height nothing is wider than it.
  for (const CollisionShape& s : glass.collision) {
    const double z = s.origin.translation().z();
    if (s.shape.type == Shape::Type::Cylinder && std::abs(z - 0.05) < 0.5 * s.shape.length()) {
      EXPECT_NEAR(s.shape.radius(), 0.004, 1e-12);
    }
  }
  EXPECT_NO_THROW(InnerVolume{glass});
  // A spout given as the mouth replaces the rim circle.
  const ContainerModel spouted = parseContainer(kGlass + "mouth: {circle: {center: [0.035, 0, 0.2], radius: 0.006}}\n", "glass.yaml");
  EXPECT_NEAR(spouted.mouthCentre().x(), 0.035, 1e-12);
}

TEST(ContainerModel, RevolvedAndCartonRefusalsNameTheField) {
  const auto glass = [](const std::string& from, const std::string& to) {
    std::string text = kGlass;
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    return text.replace(pos, from.size(), to);
  };
  expectModelError([&] { parseContainer(glass("[0.04, 0.2]]", "[0.05, 0.2]]"), "glass.yaml"); }, "revolved.inner",
                   "lies outside the outer profile");
  expectModelError([&] { parseContainer(glass("[0.04, 0.2]]", "[0.04, 0.08]]"), "glass.yaml"); }, "revolved.inner",
                   "must not decrease");
  expectModelError([&] { parseContainer(glass("inner: [[0.026, 0.095], [0.04, 0.2]]", "inner: [[0.026, 0.095], [0.01, 0.15], [0.03, 0.2]]"), "glass.yaml"); },
                   "revolved.inner", "widens again");
  expectModelError([&] { parseContainer(glass("inner: [[0.026, 0.095], [0.04, 0.2]]", "inner: [[0.026, 0.095]]"), "glass.yaml"); },
                   "revolved.inner", "at least 2 points");
  expectModelError([&] { parseContainer(glass("[0.035, 0], [0.035", "[-0.035, 0], [0.035"), "glass.yaml"); },
                   "revolved.outer", "must not be negative");
  expectModelError([&] { parseContainer(kGlass + "inner: {radius: 0.03, height: 0.1, mouth_opening: 0.06}\n", "glass.yaml"); },
                   "inner", "is derived from 'revolved'");
  expectModelError([&] { parseContainer(kGlass + "carton: {size: [0.07, 0.07, 0.2], wall: 0.001}\n", "glass.yaml"); },
                   "carton", "not both");
  expectModelError([&] { parseContainer(glass("name: foot_pad", "name: revolved_0"), "glass.yaml"); }, "collision",
                   "taken by the derived body");
}

TEST(ContainerModel, ARevolvedProfileDerivesNoMoreShapesThanTheLimitsAllow) {
  // A hostile profile (a 10 m flare in one segment, or more segments than shapes allowed) neither
  // derives millions of cylinders nor passes the shape limit: the step coarsens, or it is refused.
  ModelLimits limits;
  limits.max_shapes = 16;
  const std::string flare = R"(name: glass
role: receiver
empty_mass: 0.15
revolved:
  outer: [[0.01, 0], [9.0, 0.5]]
  inner: [[0.005, 0.01], [8.0, 0.5]]
)";
  const ContainerModel c = parseContainer(flare, "glass.yaml", limits);
  EXPECT_LE(c.collision.size(), 8u);
  EXPECT_NEAR(c.bounding_box.max().x(), 9.0, 1e-9);  // still covers the whole flare
  std::string many = "name: glass\nrole: receiver\nempty_mass: 0.15\nrevolved:\n  outer: [";
  for (int i = 0; i <= 9; ++i) many += std::string(i ? ", " : "") + "[0.05, " + std::to_string(0.01 * i) + "]";
  many += "]\n  inner: [[0.04, 0.01], [0.04, 0.09]]\n";
  expectModelError([&] { parseContainer(many, "glass.yaml", limits); }, "revolved.outer", "more than the 8 collision shapes");
}

TEST(ContainerModel, CartonsDeriveAChamferedFootprint) {
  const std::string carton = R"(name: carton
role: source
empty_mass: 0.03
graspable: {p1: [0, 0, 0.03], p2: [0, 0, 0.15], width: 0.07}
carton: {size: [0.07, 0.07, 0.195], wall: 0.001, chamfer: 0.006}
mouth: {circle: {center: [0.02, 0, 0.195], radius: 0.01}}
)";
  const ContainerModel c = parseContainer(carton, "carton.yaml");
  ASSERT_EQ(c.collision.size(), 1u);
  EXPECT_NEAR(c.bounding_box.max().z(), 0.195, 1e-12);
  ASSERT_EQ(c.inner.footprint.size(), 8u);  // the chamfered rectangle
  EXPECT_NEAR(c.inner.bottom, 0.001, 1e-12);
  EXPECT_NEAR(c.inner.height, 0.194, 1e-12);
  EXPECT_NEAR(c.mouthCentre().x(), 0.02, 1e-12);  // the spout given, off the axis
  const InnerVolume v(c);
  const double side = 0.068, cut = 0.006 - 0.001 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(v.footprintArea(), side * side - 2.0 * cut * cut, 1e-9);
  expectModelError([&] { parseContainer(edit_text(carton, "wall: 0.001", "wall: 0.04"), "carton.yaml"); }, "carton.wall",
                   "leave no inside");
  expectModelError([&] { parseContainer(edit_text(carton, "chamfer: 0.006", "chamfer: 0.05"), "carton.yaml"); },
                   "carton.chamfer", "cuts the whole side away");
}

TEST(ContainerModel, AHandleIsASecondGraspablePart) {
  const ContainerModel mug = parseContainer(
      kCup + "handle: {p1: [0.045, 0, 0.03], p2: [0.045, 0, 0.08], width: 0.01, approach: [-1, 0, 0.2], window_deg: 30}\n",
      "cup.yaml");
  ASSERT_TRUE(mug.handle);
  EXPECT_DOUBLE_EQ(mug.handle->bar.width, 0.01);
  EXPECT_TRUE(mug.handle->approach.isApprox(-Vec3::UnitX(), 1e-12));  // horizontal, unit
  EXPECT_NEAR(mug.handle->window, deg2rad(30.0), 1e-12);
  expectModelError([&] { parseContainer(kCup + "handle: {p1: [0.045, 0, 0.03], p2: [0.045, 0, 0.08], width: 0.01, approach: [0, 0, 1]}\n", "cup.yaml"); },
                   "handle.approach", "horizontal part");
  expectModelError([&] { parseContainer(kCup + "handle: {p1: [0.045, 0, 0.03], p2: [0.045, 0, 0.08], width: 0.01, approach: [1, 0, 0], window_deg: 120}\n", "cup.yaml"); },
                   "handle.window_deg", "at most 90");
  expectModelError([&] { parseContainer(kCup + "handle: {p1: [0.045, 0, 0.03], p2: [0.045, 0, 0.03], width: 0.01, approach: [1, 0, 0]}\n", "cup.yaml"); },
                   "handle.p2", "coincide");
  expectModelError([&] { parseContainer(kCup + "handle: {p1: [0.045, 0, 0.03], p2: [0.045, 0, 0.08], width: 0.01}\n", "cup.yaml"); },
                   "handle.approach", "missing");
  // A direction with a component of 1e308 would overflow the norm it is divided by.
  expectModelError([&] { parseContainer(kCup + "handle: {p1: [0.045, 0, 0.03], p2: [0.045, 0, 0.08], width: 0.01, approach: [1e308, 0, 0]}\n", "cup.yaml"); },
                   "handle.approach", "at most 1000 in magnitude");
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
