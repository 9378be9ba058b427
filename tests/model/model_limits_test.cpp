// ModelLimits: every length, mass, count and name a model reader takes is bounded, in containers,
// materials, scenes and robot descriptions alike, and the bounds are checked themselves (a hostile
// client's inline container with a 1e100 m cylinder or a 60 KB name was accepted before).
#include "decant/core/error.hpp"
#include "decant/model/container_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/model_limits.hpp"
#include "decant/model/robot_model.hpp"
#include "decant/model/scene_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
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
inner:
  radius: 0.032
  height: 0.095
  mouth_opening: 0.064
)";

const std::string kRice = R"(name: rice
kind: granular
bulk_density: 850
grain_diameter: 0.002
friction: 0.45
restitution: 0.2
cohesion: none
viscosity: 0.0
)";

const std::string kScene = R"(name: s
robot: iiwa14
base: {position: [0, 0, 0.1]}
table: {size: [0.8, 1.2, 0.04], position: [0.65, 0, 0.28]}
receiver: {container: receiver_bowl, position: [0.6, -0.25, 0.30]}
source: {container: cup_wide, position: [0.6, 0.2, 0.30]}
material: rice
fill_mass: 0.15
target_amount: 0.05
obstacles:
  - name: shelf
    position: [0.9, 0, 0.6]
    shapes:
      - {name: board, box: {size: [0.3, 1.0, 0.02]}}
)";

/// text with the first occurrence of `from` replaced by `to`.
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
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

/// Runs f, expecting InvalidArgument naming `argument`.
void expectInvalidArgument(const std::function<void()>& f, const std::string& argument) {
  try {
    f();
    ADD_FAILURE() << "expected InvalidArgument naming '" << argument << "'";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), argument) << e.what();
  }
}

/// A sequence of n entries produced by entry(i), as YAML flow text.
std::string flowSequence(std::size_t n, const std::function<std::string(std::size_t)>& entry) {
  std::string out = "[";
  for (std::size_t i = 0; i < n; ++i) out += (i == 0 ? "" : ", ") + entry(i);
  return out + "]";
}

TEST(ModelLimits, TheLimitsThemselvesAreChecked) {
  EXPECT_NO_THROW(requireValidModelLimits(ModelLimits{}));
  const auto with = [](const std::function<void(ModelLimits&)>& change) {
    ModelLimits limits;
    change(limits);
    return limits;
  };
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_length = std::nan(""); })); },
                        "limits.max_length");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_scene_length = 0.0; })); },
                        "limits.max_scene_length");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_mass = -1.0; })); },
                        "limits.max_mass");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_density = std::numeric_limits<double>::infinity(); })); },
                        "limits.max_density");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_viscosity = 0.0; })); },
                        "limits.max_viscosity");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_friction = 0.0; })); },
                        "limits.max_friction");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_points = 0; })); },
                        "limits.max_points");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_shapes = 0; })); },
                        "limits.max_shapes");
  expectInvalidArgument([&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_objects = 0; })); },
                        "limits.max_objects");
  expectInvalidArgument(
      [&] { requireValidModelLimits(with([](ModelLimits& l) { l.max_name_bytes = 0; }), "config.model_limits"); },
      "config.model_limits.max_name_bytes");
  // The readers check the limits they are given before reading anything.
  expectInvalidArgument([&] { parseContainer(kCup, "cup.yaml", with([](ModelLimits& l) { l.max_mass = 0.0; })); },
                        "limits.max_mass");
}

TEST(ModelLimits, ContainerLengthsAndMassesAreBounded) {
  // The issue's cases, with the message the reader gives for a NaN: file, line, field, reason.
  EXPECT_EQ(modelErrorOf([] { parseContainer(edit(kCup, "radius: 0.035, length", "radius: 1e100, length"), "cup.yaml"); }),
            "cup.yaml:12: field 'collision[0].cylinder.radius': must be at most 10 m, got 1e+100");
  EXPECT_EQ(modelErrorOf([] { parseContainer(edit(kCup, "empty_mass: 0.1", "empty_mass: 1e308"), "cup.yaml"); }),
            "cup.yaml:4: field 'empty_mass': must be at most 100 kg, got 1e+308");
  expectModelError([] { parseContainer(edit(kCup, "radius: 0.035, segments", "radius: 1e308, segments"), "cup.yaml"); },
                   "mouth.circle.radius", "must be at most 10 m, got 1e+308");
  expectModelError([] { parseContainer(edit(kCup, "center: [0, 0, 0.1]", "center: [0, -1e308, 0.1]"), "cup.yaml"); },
                   "mouth.circle.center[1]", "must be within [-10, 10] m, got -1e+308");
  expectModelError([] { parseContainer(edit(kCup, "height: 0.095", "height: 1e308"), "cup.yaml"); }, "inner.height",
                   "must be at most 10 m");
  expectModelError([] { parseContainer(edit(kCup, "  radius: 0.032", "  radius: 11"), "cup.yaml"); }, "inner.radius",
                   "must be at most 10 m, got 11");
  expectModelError([] { parseContainer(edit(kCup, "mouth_opening: 0.064", "mouth_opening: 20"), "cup.yaml"); },
                   "inner.mouth_opening", "must be at most 10 m");
  expectModelError([] { parseContainer(edit(kCup, "width: 0.07", "width: 1e12"), "cup.yaml"); }, "graspable.width",
                   "must be at most 10 m");
  expectModelError([] { parseContainer(edit(kCup, "p2: [0, 0, 0.09]", "p2: [0, 0, 1e9]"), "cup.yaml"); },
                   "graspable.p2[2]", "must be within [-10, 10] m");
  expectModelError([] { parseContainer(edit(kCup, "position: [0, 0, 0.05]", "position: [1e100, 0, 0.05]"), "cup.yaml"); },
                   "collision[0].position[0]", "must be within [-10, 10] m");
  const std::string box = edit(kCup, "cylinder: {radius: 0.035, length: 0.1}", "box: {size: [0.05, 0.05, 1e50]}");
  expectModelError([&] { parseContainer(box, "cup.yaml"); }, "collision[0].box.size[2]", "must be at most 10 m");
  const std::string points = edit(kCup, "circle: {center: [0, 0, 0.1], radius: 0.035, segments: 12}",
                                  "points: [[0, 0, 0.1], [0.02, 0, 0.1], [0, 1e200, 0.1]]");
  expectModelError([&] { parseContainer(points, "cup.yaml"); }, "mouth.points[2][1]", "must be within [-10, 10] m");
  const std::string footprint = edit(kCup, "  radius: 0.032", "  footprint: [[0, 0], [0.05, 0], [0, -1e300]]");
  expectModelError([&] { parseContainer(footprint, "cup.yaml"); }, "inner.footprint[2][1]", "must be within [-10, 10] m");
  // At the bound a value is accepted.
  EXPECT_NO_THROW(parseContainer(edit(kCup, "radius: 0.035, length: 0.1", "radius: 10, length: 10"), "cup.yaml"));
}

TEST(ModelLimits, ContainerCountsAndNamesAreBounded) {
  const std::string long_name(60 * 1024, 'n');
  const std::string named = edit(kCup, "name: cup", "name: " + long_name);
  const std::string message = modelErrorOf([&] { parseContainer(named, "inline"); });
  EXPECT_EQ(message, "inline:1: field 'name': is 61440 bytes long; at most 4096 allowed");
  // A shape's name, a description and a key are held to the same bound, and never echoed whole.
  expectModelError([&] { parseContainer(edit(kCup, "{name: body,", "{name: " + long_name + ","), "inline"); },
                   "collision[0].name", "is 61440 bytes long; at most 4096 allowed");
  expectModelError([&] { parseContainer(edit(kCup, "description: test cup", "description: " + long_name), "inline"); },
                   "description", "at most 4096 allowed");
  // (yaml-cpp refuses an implicit key beyond 1024 characters itself; an explicit one it takes.)
  const std::string long_key = modelErrorOf([&] { parseContainer(kCup + "? " + long_name + "\n: 1\n", "inline"); });
  EXPECT_NE(long_key.find("a key is 61440 bytes long; at most 4096 allowed"), std::string::npos) << long_key;
  const std::string junk = modelErrorOf([&] { parseContainer(edit(kCup, "empty_mass: 0.1", "empty_mass: " + long_name), "inline"); });
  EXPECT_NE(junk.find("expected a number"), std::string::npos) << junk.substr(0, 200);
  EXPECT_LT(junk.size(), 200u) << "the value was echoed whole";
  // A name of exactly max_name_bytes is fine.
  EXPECT_NO_THROW(parseContainer(edit(kCup, "name: cup", "name: " + std::string(4096, 'n')), "inline"));

  // Shapes per container, points per polygon, segments of a circle.
  const std::string shapes = flowSequence(300, [](std::size_t i) {
    return "{name: s" + std::to_string(i) + ", sphere: {radius: 0.01}}";
  });
  expectModelError([&] { parseContainer(edit(kCup, "collision:\n  - {name: body, cylinder: {radius: 0.035, length: 0.1}, "
                                                   "position: [0, 0, 0.05]}",
                                             "collision: " + shapes),
                                        "cup.yaml"); },
                   "collision", "has 300 shapes; at most 256 allowed");
  const std::string many_points = flowSequence(2000, [](std::size_t i) {
    return "[" + std::to_string(0.001 * static_cast<double>(i)) + ", 0, 0.1]";
  });
  expectModelError([&] { parseContainer(edit(kCup, "circle: {center: [0, 0, 0.1], radius: 0.035, segments: 12}",
                                             "points: " + many_points),
                                        "cup.yaml"); },
                   "mouth.points", "has 2000 points; at most 1024 allowed");
  expectModelError([] { parseContainer(edit(kCup, "segments: 12", "segments: 2000"), "cup.yaml"); },
                   "mouth.circle.segments", "within [3, 1024]");
}

TEST(ModelLimits, CallersChooseTheirOwnLimits) {
  ModelLimits tight;
  tight.max_length = 0.05;
  expectModelError([&] { parseContainer(kCup, "cup.yaml", tight); }, "graspable.p2[2]",
                   "must be within [-0.05, 0.05] m, got 0.09");
  ModelLimits roomy;
  roomy.max_length = 1000.0;
  roomy.max_name_bytes = 100000;
  const std::string big = edit(kCup, "radius: 0.035, length", "radius: 500, length");
  EXPECT_NO_THROW(parseContainer(big, "cup.yaml", roomy));
  EXPECT_THROW(parseContainer(big, "cup.yaml"), ModelError);
  ModelLimits few;
  few.max_shapes = 1;
  few.max_points = 12;
  EXPECT_NO_THROW(parseContainer(kCup, "cup.yaml", few));  // one shape, a circle of 12 segments
  few.max_points = 11;
  expectModelError([&] { parseContainer(kCup, "cup.yaml", few); }, "mouth.circle.segments", "within [3, 11]");
}

TEST(ModelLimits, MaterialMagnitudesAreBounded) {
  EXPECT_EQ(modelErrorOf([] { parseMaterial(edit(kRice, "bulk_density: 850", "bulk_density: 1e6"), "rice.yaml"); }),
            "rice.yaml:3: field 'bulk_density': must be at most 25000 kg/m^3, got 1e+06");
  expectModelError([] { parseMaterial(edit(kRice, "grain_diameter: 0.002", "grain_diameter: 1e100"), "rice.yaml"); },
                   "grain_diameter", "must be at most 10 m");
  expectModelError([] { parseMaterial(edit(kRice, "friction: 0.45", "friction: 1e300"), "rice.yaml"); }, "friction",
                   "must be at most 10, got 1e+300");
  const std::string liquid = edit(edit(kRice, "kind: granular", "kind: liquid"), "viscosity: 0.0", "viscosity: 1e9");
  expectModelError([&] { parseMaterial(liquid, "rice.yaml"); }, "viscosity", "must be at most 10000 Pa s, got 1e+09");
  expectModelError([] { parseMaterial(edit(kRice, "name: rice", "name: " + std::string(5000, 'r')), "inline"); },
                   "name", "is 5000 bytes long; at most 4096 allowed");
}

TEST(ModelLimits, ScenesHaveTheirOwnLengthBound) {
  // A 50 m table is no container but fits in a room: scenes are held to max_scene_length.
  EXPECT_NO_THROW(parseScene(edit(kScene, "size: [0.8, 1.2, 0.04]", "size: [50, 1.2, 0.04]"), "s.yaml"));
  expectModelError([] { parseScene(edit(kScene, "size: [0.8, 1.2, 0.04]", "size: [0.8, 1e100, 0.04]"), "s.yaml"); },
                   "table.size[1]", "must be at most 100 m, got 1e+100");
  expectModelError([] { parseScene(edit(kScene, "position: [0, 0, 0.1]", "position: [0, 0, 1e6]"), "s.yaml"); },
                   "base.position[2]", "must be within [-100, 100] m");
  expectModelError([] { parseScene(edit(kScene, "position: [0.6, 0.2, 0.30]", "position: [0.6, 200, 0.30]"), "s.yaml"); },
                   "source.position[1]", "must be within [-100, 100] m");
  expectModelError([] { parseScene(edit(kScene, "size: [0.3, 1.0, 0.02]", "size: [0.3, 1e30, 0.02]"), "s.yaml"); },
                   "obstacles[0].shapes[0].box.size[1]", "must be at most 100 m");
  expectModelError([] { parseScene(edit(kScene, "fill_mass: 0.15", "fill_mass: 1e308"), "s.yaml"); }, "fill_mass",
                   "must be at most 100 kg, got 1e+308");
  expectModelError([] { parseScene(edit(kScene, "robot: iiwa14", "robot: " + std::string(4097, 'r')), "s.yaml"); },
                   "robot", "is 4097 bytes long; at most 4096 allowed");
  std::string obstacles = "obstacles:\n";
  for (int i = 0; i < 300; ++i)
    obstacles += "  - {name: o" + std::to_string(i) + ", shapes: [{name: b, sphere: {radius: 0.01}}]}\n";
  const std::string crowded = kScene.substr(0, kScene.find("obstacles:")) + obstacles;
  expectModelError([&] { parseScene(crowded, "s.yaml"); }, "obstacles", "has 300 obstacles; at most 256 allowed");
  const std::string joints = "initial_joints: " + flowSequence(2000, [](std::size_t) { return std::string("0"); }) + "\n";
  expectModelError([&] { parseScene(kScene + joints, "s.yaml"); }, "initial_joints",
                   "has 2000 entries; at most 1024 allowed");
}

TEST(ModelLimits, RobotDescriptionsAreBounded) {
  test::TempDir dir;
  dir.write("tiny.urdf", R"(<robot name="tiny">
  <link name="base"/><link name="hand"/><link name="finger"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="hand"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="finger_joint" type="prismatic"><parent link="hand"/><child link="finger"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" effort="1" velocity="1"/></joint>
</robot>)");
  const std::string base = "name: tiny\nurdf: tiny.urdf\nbase_link: base\ntip_link: hand\n";
  EXPECT_NO_THROW(loadRobot(dir.write("tiny.yaml", base + "gripper:\n  joint: finger_joint\n  opening: [0, 0.1]\n")));
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", base + "gripper:\n  joint: finger_joint\n  opening: [0, 1e100]\n")); },
                   "gripper.opening[1]", "must be at most 10 m, got 1e+100");
  expectModelError([&] { loadRobot(dir.write("tiny.yaml", base + "allowed_pairs:\n  - [base, " + std::string(5000, 'l') + "]\n")); },
                   "allowed_pairs[0][1]", "is 5000 bytes long; at most 4096 allowed");
}

}  // namespace
}  // namespace decant
