#include "decant/core/error.hpp"
#include "decant/model/model_library.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace decant {
namespace {

const ModelLibrary& shipped() {
  static const ModelLibrary library(DECANT_TEST_MODEL_DIR);
  return library;
}

/// Horizontal distance of the mouth centre from the graspable axis.
double mouthOffset(const ContainerModel& c) {
  const Vec3 axis = (c.graspable->p2 - c.graspable->p1).normalized();
  const Vec3 d = c.mouthCentre() - c.graspable->p1;
  return (d - d.dot(axis) * axis).norm();
}

TEST(ModelLibrary, EveryShippedModelLoads) {
  const auto& lib = shipped();
  for (const auto& name : lib.robotNames()) EXPECT_NO_THROW(lib.robot(name)) << name;
  for (const auto& name : lib.materialNames()) EXPECT_NO_THROW(lib.material(name)) << name;
  for (const auto& name : lib.sceneNames()) EXPECT_NO_THROW(lib.scene(name)) << name;
  EXPECT_NO_THROW(lib.allContainers());
}

TEST(ModelLibrary, ShipsTheRobotsScenesAndMaterialsTheIssueNames) {
  const auto& lib = shipped();
  const auto robots = lib.robotNames();
  for (const std::string name : {"iiwa14", "pr2_left", "ur5e", "panda"}) {
    EXPECT_NE(std::find(robots.begin(), robots.end(), name), robots.end()) << name;
    EXPECT_NO_THROW(lib.scene(name + "_default")) << name;
  }
  // Every shipped arm carries the mass properties and effort limits the physics simulator drives.
  for (const std::string& name : robots) {
    const RobotModel robot = lib.robot(name);
    for (int j : robot.armJoints())
      EXPECT_GT(robot.joints[static_cast<std::size_t>(j)].max_effort, 0.0) << name << " " << robot.joints[static_cast<std::size_t>(j)].name;
    for (int j : robot.chainJoints()) {
      if (!robot.joints[static_cast<std::size_t>(j)].movable()) continue;
      EXPECT_TRUE(robot.links[static_cast<std::size_t>(robot.joints[static_cast<std::size_t>(j)].child_link)].inertial)
          << name << " " << robot.joints[static_cast<std::size_t>(j)].name;
    }
  }
  EXPECT_TRUE(lib.robot("pr2_left").counterbalanced);  // springs carry the PR2's arms
  EXPECT_FALSE(lib.robot("iiwa14").counterbalanced);
  const auto materials = lib.materialNames();
  for (const std::string name : {"peas", "rice", "bbs", "pasta", "paper_clips", "coffee_powder", "water", "sauce"})
    EXPECT_NE(std::find(materials.begin(), materials.end(), name), materials.end()) << name;
}

TEST(ModelLibrary, ContainersCoverThePapersVariety) {
  std::vector<ContainerModel> sources, receivers;
  for (auto& c : shipped().allContainers()) (c.role == ContainerRole::Source ? sources : receivers).push_back(c);
  EXPECT_GE(sources.size(), 12u);
  EXPECT_GE(receivers.size(), 3u);
  int off_centre = 0, small_hole = 0;
  double tallest_source = 0.0, tallest_receiver = 0.0;
  for (const auto& c : sources) {
    ASSERT_TRUE(c.graspable) << c.name;
    EXPECT_LT(c.graspable->width, 0.10) << c.name << " is wider than the gripper opens";
    if (mouthOffset(c) > 0.01) ++off_centre;        // forces a re-grasp (like B54, B56, B58)
    if (c.inner.mouth_opening < 0.015) ++small_hole; // jam-prone (like B3, B4)
    tallest_source = std::max(tallest_source, c.bounding_box.max().z());
  }
  for (const auto& c : receivers) tallest_receiver = std::max(tallest_receiver, c.bounding_box.max().z());
  EXPECT_GE(off_centre, 3);
  EXPECT_GE(small_hole, 2);
  EXPECT_GT(tallest_source, tallest_receiver);
  for (const std::string name : {"receiver_cup", "receiver_bowl", "receiver_plate", "receiver_bread"}) {
    EXPECT_TRUE(std::any_of(receivers.begin(), receivers.end(), [&](const auto& c) { return c.name == name; })) << name;
  }
}

TEST(ModelLibrary, ContainerFoldersLoadFlatOrAsAModelsDirectory) {
  // A models directory (its containers/ folder) gives what allContainers() gives.
  const std::vector<ContainerModel> nested = loadContainerFolder(DECANT_TEST_MODEL_DIR);
  const std::vector<ContainerModel> all = shipped().allContainers();
  ASSERT_EQ(nested.size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(nested[i].name, all[i].name);

  // A flat folder of YAMLs, sorted by file name; other files are ignored.
  test::TempDir dir;
  const std::string cup = shipped().container("cup_wide").source_file;
  const std::string bowl = shipped().container("receiver_bowl").source_file;
  const auto copy = [&](const std::string& from, const std::string& to) {
    std::ifstream in(from);
    std::stringstream text;
    text << in.rdbuf();
    return dir.write(to, text.str());
  };
  copy(bowl, "receiver_bowl.yaml");
  copy(cup, "cup_wide.yaml");
  dir.write("README.txt", "not a model");
  const std::vector<ContainerModel> flat = loadContainerFolder(dir.path());
  ASSERT_EQ(flat.size(), 2u);
  EXPECT_EQ(flat[0].name, "cup_wide");
  EXPECT_EQ(flat[1].name, "receiver_bowl");

  test::TempDir none;
  none.write("notes.txt", "nothing here");
  try {
    loadContainerFolder(none.path());
    ADD_FAILURE() << "an empty folder loaded";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "models");
    EXPECT_NE(std::string(e.what()).find("no container YAML"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadContainerFolder(none.path() + "/missing"), InvalidArgument);
  // A bad file is refused naming it.
  none.write("broken.yaml", "name: broken\nrole: source\n");
  test::expectModelError([&] { loadContainerFolder(none.path()); }, "", "broken.yaml", false);
}

TEST(ModelLibrary, UnknownNamesListTheKnownOnes) {
  try {
    shipped().container("no_such_cup");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "containers");
    EXPECT_NE(std::string(e.what()).find("unknown name 'no_such_cup'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("receiver_bowl"), std::string::npos) << e.what();
  }
  EXPECT_THROW(shipped().robot("../robots/iiwa14"), InvalidArgument);
  EXPECT_THROW(ModelLibrary("/no/such/dir"), InvalidArgument);
}

TEST(ModelLibrary, SceneCrossReferencesAreChecked) {
  test::TempDir dir;
  namespace fs = std::filesystem;
  fs::copy(fs::path(DECANT_TEST_MODEL_DIR), dir.path(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ifstream in(fs::path(dir.path()) / "scenes" / "iiwa14_default.yaml");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string original = buffer.str();
  auto writeWith = [&](const std::string& from, const std::string& to) {
    std::string text = original;
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
    const std::string name = "name: iiwa14_default";
    text.replace(text.find(name), name.size(), "name: bad");
    dir.write("scenes/bad.yaml", text);
  };
  const ModelLibrary lib(dir.path());
  writeWith("material: rice", "material: gravel");
  test::expectModelError([&] { lib.scene("bad"); }, "material", "unknown name 'gravel'", false);
  writeWith("initial_joints: [", "initial_joints: [0.1, ");
  test::expectModelError([&] { lib.scene("bad"); }, "initial_joints", "has 7 arm joints, got 8 values", false);
  writeWith("initial_joints: [0", "initial_joints: [3.1");
  test::expectModelError([&] { lib.scene("bad"); }, "initial_joints[0]", "outside the limits", false);
  const auto receiver = lib.scene("iiwa14_default").receiver.container;
  const auto source = lib.scene("iiwa14_default").source.container;
  writeWith("container: " + source, "container: " + receiver);
  test::expectModelError([&] { lib.scene("bad"); }, "source.container", "is not a source container", false);
}

}  // namespace
}  // namespace decant

namespace decant {
namespace {

TEST(ModelLibrary, SceneObjectsNameTheBodiesBothWorldsUse) {
  const auto& lib = shipped();
  const SceneModel scene = lib.scene("iiwa14_default");
  const auto objects = lib.sceneObjects(scene);
  ASSERT_EQ(objects.size(), 3 + scene.obstacles.size());
  EXPECT_EQ(objects[0].name, "table");
  EXPECT_EQ(objects[1].name, "receiver");
  EXPECT_EQ(objects[2].name, "source");
  EXPECT_EQ(objects[2].shapes.size(), lib.container(scene.source.container).collision.size());
  EXPECT_TRUE(objects[2].pose.isApprox(scene.source.pose));
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) EXPECT_EQ(objects[3 + i].name, scene.obstacles[i].name);
}

}  // namespace
}  // namespace decant
