#include "decant/model/scene_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

const std::string kScene = R"(name: s
robot: iiwa14
base: {position: [0, 0, 0.1], rpy: [0, 0, 0]}
initial_joints: [0, 0.5, 0, -1.2, 0, 1.0, 0]
table: {size: [0.8, 1.2, 0.04], position: [0.65, 0, 0.28]}
receiver: {container: receiver_bowl, position: [0.6, -0.25, 0.30]}
source: {container: cup_wide, position: [0.6, 0.2, 0.30], quat_xyzw: [0, 0, 0, 1]}
material: rice
fill_mass: 0.15
target_amount: 0.05
obstacles:
  - name: shelf
    position: [0.9, 0, 0.6]
    shapes:
      - {name: board, box: {size: [0.3, 1.0, 0.02]}}
)";

std::string edit(const std::string& from, const std::string& to) {
  std::string text = kScene;
  return text.replace(text.find(from), from.size(), to);
}

TEST(SceneModel, Parses) {
  const SceneModel s = parseScene(kScene, "s.yaml");
  EXPECT_EQ(s.robot, "iiwa14");
  EXPECT_NEAR(s.base_pose.translation().z(), 0.1, 1e-15);
  EXPECT_EQ(s.initial_joints.size(), 7);
  EXPECT_EQ(s.table.name, "table");
  ASSERT_EQ(s.table.shapes.size(), 1u);
  EXPECT_TRUE(s.table.shapes[0].shape.size.isApprox(Vec3(0.8, 1.2, 0.04)));
  EXPECT_EQ(s.source.container, "cup_wide");
  EXPECT_NEAR(s.source.pose.translation().y(), 0.2, 1e-15);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].shapes[0].name, "board");
  EXPECT_DOUBLE_EQ(s.target_amount, 0.05);
}

TEST(SceneModel, RefusesBadInput) {
  test::expectModelError([] { parseScene(edit("name: shelf", "name: table"), "s.yaml"); }, "obstacles[0].name",
                         "duplicate object name 'table'");
  test::expectModelError([] { parseScene(edit("target_amount: 0.05", "target_amount: 0.5"), "s.yaml"); },
                         "target_amount", "exceeds fill_mass");
  test::expectModelError([] { parseScene(edit("quat_xyzw: [0, 0, 0, 1]", "quat_xyzw: [0, 0, 0, 2]"), "s.yaml"); },
                         "source.quat_xyzw", "not unit length");
  test::expectModelError([] { parseScene(edit("size: [0.8, 1.2, 0.04]", "size: [0.8, -1.2, 0.04]"), "s.yaml"); },
                         "table.size", "must be positive");
  test::expectModelError([] { parseScene(edit("material: rice\n", ""), "s.yaml"); }, "material",
                         "missing required field");
  test::expectModelError([] { parseScene(edit("{name: board, box", "{name: board, name: plank, box"), "s.yaml"); },
                         "obstacles[0].shapes[0].name", "duplicate key 'name' (first at line 15)");
  test::expectModelError([] { parseScene(edit("[0, 0, 0.1]", "[0, .nan, 0.1]"), "s.yaml"); }, "base.position[1]",
                         "NaN is not allowed");
}

TEST(SceneObject, TopHeightIsTheHighestCornerOfItsShapes) {
  SceneObject table;
  table.pose = makePose(Vec3(0.6, 0.0, 0.28), Vec3(0.0, 0.0, 0.3));
  table.shapes = {{"top", Shape::box(0.8, 1.2, 0.04)}};
  EXPECT_NEAR(topHeight(table), 0.30, 1e-12);
  // Tilted by 90 degrees about x, the 1.2 m side stands up.
  table.pose = makePose(Vec3(0.0, 0.0, 1.0), Vec3(0.5 * M_PI, 0.0, 0.0));
  EXPECT_NEAR(topHeight(table), 1.6, 1e-9);
  SceneObject empty;
  empty.pose.translation() = Vec3(0, 0, 0.7);
  EXPECT_DOUBLE_EQ(topHeight(empty), 0.7);
}

}  // namespace
}  // namespace decant
