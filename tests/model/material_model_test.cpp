#include "decant/model/material_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace decant {
namespace {

const std::string kRice = R"(name: rice
kind: granular
bulk_density: 850
grain_diameter: 0.002
friction: 0.45
restitution: 0.2
cohesion: none
viscosity: 0
)";

std::string edit(const std::string& from, const std::string& to) {
  std::string text = kRice;
  return text.replace(text.find(from), from.size(), to);
}

TEST(MaterialModel, Parses) {
  const MaterialModel m = parseMaterial(kRice, "rice.yaml");
  EXPECT_EQ(m.kind, MaterialKind::Granular);
  EXPECT_DOUBLE_EQ(m.bulk_density, 850);
  EXPECT_DOUBLE_EQ(m.grain_diameter, 0.002);
  EXPECT_EQ(m.cohesion, 0);
}

TEST(MaterialModel, RefusesBadValues) {
  test::expectModelError([] { parseMaterial(edit("restitution: 0.2", "restitution: 1.5"), "rice.yaml"); },
                         "restitution", "within [0, 1]");
  test::expectModelError([] { parseMaterial(edit("grain_diameter: 0.002", "grain_diameter: 0"), "rice.yaml"); },
                         "grain_diameter", "positive grain diameter");
  test::expectModelError([] { parseMaterial(edit("kind: granular", "kind: gas"), "rice.yaml"); }, "kind",
                         "must be one of granular, powder, liquid");
  test::expectModelError([] { parseMaterial(edit("kind: granular", "kind: liquid"), "rice.yaml"); }, "viscosity",
                         "liquids need a positive viscosity");
  test::expectModelError([] { parseMaterial(edit("bulk_density: 850", "bulk_density: -850"), "rice.yaml"); },
                         "bulk_density", "must be positive");
  test::expectModelError([] { parseMaterial(kRice + "grain: 1\n", "rice.yaml"); }, "grain", "unknown field");
  test::expectModelError([] { parseMaterial(kRice + "bulk_density: 1\n", "rice.yaml"); }, "bulk_density",
                         "duplicate key 'bulk_density'");
}

TEST(MaterialModel, ParsesAFlowCalibrationAndDerivesTheReposeAngle) {
  const MaterialModel plain = parseMaterial(kRice, "rice.yaml");
  EXPECT_TRUE(plain.flow_calibration.empty());
  EXPECT_DOUBLE_EQ(staticReposeAngle(plain), std::atan(0.45));
  const MaterialModel fitted = parseMaterial(
      kRice + "flow_calibration:\n  static_repose_deg: 35\n  repose_drop_deg: 6\n  discharge_scale: 0.8\n"
              "  source: \"a fit\"\n",
      "rice.yaml");
  EXPECT_NEAR(*fitted.flow_calibration.static_repose, 35.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(*fitted.flow_calibration.repose_drop, 6.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(*fitted.flow_calibration.discharge_scale, 0.8);
  EXPECT_NEAR(staticReposeAngle(fitted), 35.0 * M_PI / 180.0, 1e-12);
  // A partial block keeps the rest at the model's own values.
  const MaterialModel partial = parseMaterial(kRice + "flow_calibration:\n  discharge_scale: 2\n", "rice.yaml");
  EXPECT_FALSE(partial.flow_calibration.static_repose);
  EXPECT_DOUBLE_EQ(staticReposeAngle(partial), std::atan(0.45));
}

TEST(MaterialModel, RefusesABadFlowCalibrationNamingTheField) {
  const auto with = [](const std::string& block) { return kRice + "flow_calibration:\n" + block; };
  test::expectModelError([&] { parseMaterial(with("  static_repose_deg: 85\n"), "rice.yaml"); },
                         "flow_calibration.static_repose_deg", "at most 80 degrees");
  test::expectModelError([&] { parseMaterial(with("  discharge_scale: 0\n"), "rice.yaml"); },
                         "flow_calibration.discharge_scale", "must be positive");
  test::expectModelError([&] { parseMaterial(with("  static_repose_deg: 20\n  repose_drop_deg: 25\n"), "rice.yaml"); },
                         "flow_calibration.repose_drop_deg", "must not exceed static_repose_deg");
  test::expectModelError([&] { parseMaterial(with("  repose: 20\n"), "rice.yaml"); }, "flow_calibration.repose",
                         "unknown field");
  const std::string water = "name: water\nkind: liquid\nbulk_density: 1000\ngrain_diameter: 0\nfriction: 0\n"
                            "restitution: 0\ncohesion: none\nviscosity: 0.001\n";
  test::expectModelError([&] { parseMaterial(water + "flow_calibration:\n  static_repose_deg: 5\n", "water.yaml"); },
                         "flow_calibration.static_repose_deg", "a liquid's surface has no angle of repose");
  EXPECT_NO_THROW(parseMaterial(water + "flow_calibration:\n  discharge_scale: 1.1\n", "water.yaml"));
}

TEST(MaterialModel, WritingACalibrationKeepsEveryOtherLineAndReplacesAnOldBlock) {
  const std::string original = "# Rice, with a comment that must survive.\n" + kRice;
  FlowCalibration fit;
  fit.static_repose = 0.6;
  fit.repose_drop = 0.1;
  fit.discharge_scale = 1.23456;
  const std::string once = withFlowCalibration(original, fit, "test fit: \"quoted\"", "rice.yaml");
  EXPECT_EQ(once.rfind(original, 0), 0u) << once;  // the file's lines come first, unchanged
  const MaterialModel m = parseMaterial(once, "rice.yaml");
  EXPECT_NEAR(*m.flow_calibration.static_repose, 0.6, 1e-4);  // written to 0.01 deg
  EXPECT_NEAR(*m.flow_calibration.discharge_scale, 1.235, 1e-12);
  // A second write replaces the block (one block, the new values), and an empty one removes it.
  fit.discharge_scale = 0.5;
  const std::string twice = withFlowCalibration(once, fit, "second", "rice.yaml");
  EXPECT_EQ(twice.find("flow_calibration:"), twice.rfind("flow_calibration:"));
  EXPECT_DOUBLE_EQ(*parseMaterial(twice, "rice.yaml").flow_calibration.discharge_scale, 0.5);
  EXPECT_EQ(withFlowCalibration(twice, {}, "", "rice.yaml"), original);
  // Text that is no material is refused before anything is written.
  test::expectModelError([&] { withFlowCalibration("name: rice\n", fit, "", "rice.yaml"); }, "kind", "");
  // Through a file: written in place, loadable, nothing else left behind.
  test::TempDir dir;
  const std::string path = dir.write("materials/rice.yaml", original);
  writeFlowCalibration(path, fit, "file");
  EXPECT_DOUBLE_EQ(*loadMaterial(path).flow_calibration.discharge_scale, 0.5);
  EXPECT_FALSE(std::filesystem::exists(path + ".calibrating"));
}

}  // namespace
}  // namespace decant
