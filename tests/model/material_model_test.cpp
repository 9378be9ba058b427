#include "decant/model/material_model.hpp"
#include "model_test_util.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace decant
