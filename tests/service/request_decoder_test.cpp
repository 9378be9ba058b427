// RequestDecoder (issue 7 §1): valid requests become the planners' own structs; each class of bad
// input is refused with InvalidArgument naming the field's path and a reason.

#include "service_test_util.hpp"
#include "decant/service/request_decoder.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/planners/spreading_planner.hpp"
#include "decant/service/model_catalog.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

namespace decant {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const ModelCatalog& catalog() { return *test::sharedCatalog(); }
const RequestDecoder& decoder() { return test::defaultDecoder(); }

/// The InvalidArgument `decode` throws ("" and a failure when it throws none or another type).
InvalidArgument refusal(const std::function<void()>& decode) {
  try {
    decode();
  } catch (const InvalidArgument& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw another exception: " << e.what();
    return InvalidArgument("", "");
  }
  ADD_FAILURE() << "decoded without error";
  return InvalidArgument("", "");
}

/// Expects decode to be refused naming exactly `field`, with a message containing `reason`.
void expectRefused(const std::function<void()>& decode, const std::string& field, const std::string& reason) {
  const InvalidArgument e = refusal(decode);
  EXPECT_EQ(e.argument(), field) << e.what();
  EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << "reason '" << reason << "' not in: " << e.what();
}

void setPose(v1::Pose* out, const Vec3& p, const Eigen::Quaterniond& q) {
  out->mutable_position()->set_x(p.x());
  out->mutable_position()->set_y(p.y());
  out->mutable_position()->set_z(p.z());
  out->mutable_orientation()->set_x(q.x());
  out->mutable_orientation()->set_y(q.y());
  out->mutable_orientation()->set_z(q.z());
  out->mutable_orientation()->set_w(q.w());
}

const char* const kInlineCup = R"(name: inline_cup
role: source
empty_mass: 0.1
graspable: {p1: [0, 0, 0.02], p2: [0, 0, 0.08], width: 0.07}
mouth:
  circle: {center: [0, 0, 0.09], radius: 0.033, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.035, length: 0.09}, position: [0, 0, 0.045]}
inner: {radius: 0.032, height: 0.085, mouth_opening: 0.066}
)";

v1::PlanGraspRequest sceneGrasp(const std::string& scene = "iiwa14_default") {
  v1::PlanGraspRequest r;
  r.mutable_situation()->set_scene(scene);
  return r;
}

/// An explicit situation of the iiwa14 scene, every field given.
v1::Situation explicitSituation() {
  v1::Situation s;
  s.set_robot("iiwa14");
  for (const double q : {0.1, 0.4, 0.0, -1.1, 0.0, 0.9, 0.2}) s.mutable_robot_state()->add_joint_positions(q);
  s.mutable_robot_state()->set_gripper_opening(0.08);
  s.mutable_source()->set_model("cup_wide");
  setPose(s.mutable_source_pose(), Vec3(0.6, 0.2, 0.3), Eigen::Quaterniond::Identity());
  s.mutable_receiver()->set_model("receiver_bowl");
  setPose(s.mutable_receiver_pose(), Vec3(0.6, -0.25, 0.3), Eigen::Quaterniond::Identity());
  v1::SceneObject* table = s.mutable_table();
  setPose(table->mutable_pose(), Vec3(0.65, 0, 0.28), Eigen::Quaterniond::Identity());
  v1::Vector3* size = table->add_shapes()->mutable_shape()->mutable_box()->mutable_size();
  size->set_x(0.8);
  size->set_y(1.2);
  size->set_z(0.04);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Valid requests.

TEST(RequestDecoder, SceneAloneGivesTheScenesSituation) {
  const GraspQuery q = decoder().grasp(sceneGrasp());
  const SceneModel& scene = catalog().scene("iiwa14_default", "scene");
  const Situation expected = situationFromScene(scene, catalog().library(), *q.model);
  const Situation& s = q.request.situation;
  ASSERT_EQ(q.scene, &scene);
  EXPECT_EQ(q.model->robot().name, "iiwa14");
  EXPECT_EQ(s.robot, "iiwa14");
  EXPECT_TRUE(s.joints.isApprox(expected.joints, 1e-15));
  EXPECT_DOUBLE_EQ(s.gripper_opening, expected.gripper_opening);
  EXPECT_EQ(s.source.name, "cup_wide");
  EXPECT_EQ(s.receiver.name, "receiver_bowl");
  EXPECT_TRUE(s.source_pose.isApprox(expected.source_pose, 1e-15));
  EXPECT_TRUE(s.receiver_pose.isApprox(expected.receiver_pose, 1e-15));
  EXPECT_TRUE(s.base_pose.isApprox(expected.base_pose, 1e-15));
  EXPECT_EQ(s.table.name, "table");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].name, "cereal_box");
  EXPECT_FALSE(s.source_in_tool.has_value());
  // Options: defaults.
  EXPECT_EQ(q.options.seed, 0u);
  EXPECT_TRUE(q.options.use_store);
  EXPECT_FALSE(q.options.polish);
  EXPECT_FALSE(q.options.max_evaluations.has_value());
  EXPECT_FALSE(q.options.deadline_seconds.has_value());
  EXPECT_DOUBLE_EQ(q.request.parameters.pregrasp_factor, GraspParameters{}.pregrasp_factor);
}

TEST(RequestDecoder, OverridesReplaceTheScenesFields) {
  v1::PlanPourLocationRequest r;
  v1::Situation* s = r.mutable_situation();
  s->set_scene("iiwa14_default");
  s->set_robot("iiwa14");
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.3, Vec3::UnitZ()));
  setPose(s->mutable_base_pose(), Vec3(0.1, -0.2, 0.05), turn);
  // Joint values by name, in another order than the arm's.
  const KinematicModel& model = *catalog().robot("iiwa14", "robot");
  const std::vector<int> order = {6, 0, 5, 1, 4, 2, 3};
  for (const int v : order) {
    s->mutable_robot_state()->add_joint_names(model.jointNames()[static_cast<std::size_t>(v)]);
    s->mutable_robot_state()->add_joint_positions(0.1 * (v + 1));
  }
  s->mutable_robot_state()->set_gripper_opening(0.06);
  s->mutable_receiver()->set_model("receiver_plate");
  setPose(s->mutable_receiver_pose(), Vec3(0.5, -0.3, 0.3), Eigen::Quaterniond::Identity());
  v1::SceneObject* crate = s->add_obstacles();
  crate->set_name("crate");
  setPose(crate->mutable_pose(), Vec3(0.9, 0.3, 0.4), Eigen::Quaterniond::Identity());
  crate->add_shapes()->mutable_shape()->mutable_sphere()->set_radius(0.05);
  crate->add_shapes()->mutable_shape()->mutable_capsule()->set_radius(0.02);
  crate->mutable_shapes(1)->mutable_shape()->mutable_capsule()->set_length(0.1);
  setPose(s->mutable_source_in_tool(), Vec3(0, 0, 0.04), Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 2, Vec3::UnitY())));

  const PourQuery q = decoder().pour(r);
  const Situation& d = q.request.situation;
  EXPECT_TRUE(d.base_pose.translation().isApprox(Vec3(0.1, -0.2, 0.05), 1e-15));
  EXPECT_TRUE(d.base_pose.linear().isApprox(turn.toRotationMatrix(), 1e-12));
  for (int v = 0; v < 7; ++v) EXPECT_DOUBLE_EQ(d.joints[v], 0.1 * (v + 1)) << v;
  EXPECT_DOUBLE_EQ(d.gripper_opening, 0.06);
  EXPECT_EQ(d.source.name, "cup_wide");  // the scene's
  EXPECT_EQ(d.receiver.name, "receiver_plate");
  EXPECT_TRUE(d.receiver_pose.translation().isApprox(Vec3(0.5, -0.3, 0.3), 1e-15));
  ASSERT_EQ(d.obstacles.size(), 2u);  // appended to the scene's
  EXPECT_EQ(d.obstacles[0].name, "cereal_box");
  EXPECT_EQ(d.obstacles[1].name, "crate");
  ASSERT_EQ(d.obstacles[1].shapes.size(), 2u);
  EXPECT_EQ(d.obstacles[1].shapes[0].name, "shape0");  // empty names are numbered
  EXPECT_EQ(d.obstacles[1].shapes[1].shape.type, Shape::Type::Capsule);
  EXPECT_DOUBLE_EQ(d.obstacles[1].shapes[1].shape.length(), 0.1);
  ASSERT_TRUE(d.source_in_tool.has_value());
  EXPECT_TRUE(d.source_in_tool->linear().isApprox(Eigen::AngleAxisd(kPi / 2, Vec3::UnitY()).toRotationMatrix(), 1e-12));
}

TEST(RequestDecoder, ExplicitSituationWithoutScene) {
  v1::PlanGraspRequest r;
  *r.mutable_situation() = explicitSituation();
  const GraspQuery q = decoder().grasp(r);
  EXPECT_EQ(q.scene, nullptr);
  EXPECT_EQ(q.request.situation.robot, "iiwa14");
  EXPECT_DOUBLE_EQ(q.request.situation.joints[3], -1.1);
  EXPECT_EQ(q.request.situation.table.name, "table");
  ASSERT_EQ(q.request.situation.table.shapes.size(), 1u);
  EXPECT_TRUE(q.request.situation.table.shapes[0].shape.size.isApprox(Vec3(0.8, 1.2, 0.04)));
  EXPECT_TRUE(q.request.situation.obstacles.empty());

  // Without joint values: the middle of the limits, the gripper open.
  r.mutable_situation()->clear_robot_state();
  const GraspQuery mid = decoder().grasp(r);
  EXPECT_TRUE(mid.request.situation.joints.isApprox(mid.model->midConfiguration()));
  EXPECT_DOUBLE_EQ(mid.request.situation.gripper_opening, 0.10);
}

TEST(RequestDecoder, InlineYamlContainers) {
  // Regression: the inline text was named "situation.source.yaml", and the model reader's check
  // that a file's name matches its model refused every inline container.
  v1::PlanGraspRequest r = sceneGrasp();
  r.mutable_situation()->mutable_source()->set_yaml(kInlineCup);
  const GraspQuery q = decoder().grasp(r);
  const ContainerModel& c = q.request.situation.source;
  EXPECT_EQ(c.name, "inline_cup");
  ASSERT_TRUE(c.graspable.has_value());
  EXPECT_DOUBLE_EQ(c.graspable->width, 0.07);
  EXPECT_EQ(c.mouth.size(), 12u);
  EXPECT_DOUBLE_EQ(c.empty_mass, 0.1);

  // Errors carry the line and the field of the text, under the request's field.
  r.mutable_situation()->mutable_source()->set_yaml(std::string(kInlineCup) + "colour: red\n");
  expectRefused([&] { decoder().grasp(r); }, "situation.source.yaml", "line 10, field 'colour': unknown field");
  r.mutable_situation()->mutable_source()->set_yaml("name: [x");
  expectRefused([&] { decoder().grasp(r); }, "situation.source.yaml", "YAML syntax error");
  r.mutable_situation()->mutable_source()->set_yaml(std::string(100, '[') + std::string(100, ']'));
  expectRefused([&] { decoder().grasp(r); }, "situation.source.yaml", "nests deeper than 64 levels");
}

TEST(RequestDecoder, PosesAreNormalizedAndChecked) {
  const double tolerance = 1e-6;
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.5, 0.6, 0.2).normalized();
  v1::Pose m;
  setPose(&m, Vec3(1, 2, 3), q);
  // Scaled within the tolerance: accepted and normalized.
  m.mutable_orientation()->set_w(m.orientation().w() * (1 + 0.5 * tolerance));
  const Pose p = decodePose(m, "target", 100.0);
  EXPECT_TRUE(p.translation().isApprox(Vec3(1, 2, 3)));
  EXPECT_TRUE(p.linear().isApprox(q.toRotationMatrix(), 1e-6));
  EXPECT_NEAR((p.linear() * p.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  // Unset: the identity.
  EXPECT_TRUE(decodePose(v1::Pose{}, "target", 100.0).isApprox(Pose::Identity()));

  m.mutable_orientation()->set_w(q.w() * 1.01);
  expectRefused([&] { decodePose(m, "target", 100.0); }, "target.orientation", "must be a unit quaternion");
  setPose(&m, Vec3(1, 2, 3), Eigen::Quaterniond(0, 0, 0, 0));
  expectRefused([&] { decodePose(m, "target", 100.0); }, "target.orientation", "is all zero");
  setPose(&m, Vec3(1, kNaN, 3), q);
  expectRefused([&] { decodePose(m, "target", 100.0); }, "target.position", "must be finite");
  setPose(&m, Vec3(1, 2, 101), q);
  expectRefused([&] { decodePose(m, "target", 100.0); }, "target.position", "beyond the limit of 100 m");
}

TEST(RequestDecoder, NamedParametersSetThePlannersFields) {
  v1::PlanGraspRequest g = sceneGrasp();
  (*g.mutable_options()->mutable_parameters())["pregrasp_factor"] = 1.7;
  (*g.mutable_options()->mutable_parameters())["stack.max_evaluations"] = 321;
  (*g.mutable_options()->mutable_parameters())["stack.sigma0"] = 0.25;
  const GraspQuery gq = decoder().grasp(g);
  EXPECT_DOUBLE_EQ(gq.request.parameters.pregrasp_factor, 1.7);
  EXPECT_EQ(gq.request.parameters.stack.max_evaluations, 321);
  EXPECT_DOUBLE_EQ(gq.request.parameters.stack.sigma0, 0.25);
  EXPECT_DOUBLE_EQ(gq.request.parameters.close_factor, GraspParameters{}.close_factor);  // untouched

  v1::PlanPathRequest p;
  p.mutable_situation()->set_scene("iiwa14_default");
  setPose(p.mutable_target(), Vec3(0.5, 0, 0.6), Eigen::Quaterniond::Identity());
  auto& map = *p.mutable_options()->mutable_parameters();
  map["samples"] = 30;
  map["ompl.time_limit"] = 2.5;
  map["stack.patience"] = 17;
  map["straight_line_first"] = 0;
  const PathQuery pq = decoder().path(p);
  EXPECT_EQ(pq.request.parameters.samples, 30);
  EXPECT_DOUBLE_EQ(pq.request.ompl.time_limit, 2.5);
  EXPECT_EQ(pq.request.parameters.stack.patience, 17);
  EXPECT_FALSE(pq.request.parameters.straight_line_first);

  // The error lists the names the planner knows.
  map["sampels"] = 3;
  expectRefused([&] { decoder().path(p); }, "options.parameters[\"sampels\"]", "known: samples, margin_factor");
}

TEST(RequestDecoder, BudgetsAndStoreUse) {
  v1::PlanRegraspRequest r;
  r.mutable_situation()->set_scene("iiwa14_default");
  setPose(r.mutable_situation()->mutable_source_in_tool(), Vec3(0, 0, 0.05), Eigen::Quaterniond::Identity());
  r.mutable_options()->set_seed(42);
  r.mutable_options()->set_use_store(false);
  r.mutable_options()->set_polish(true);
  r.mutable_options()->mutable_budget()->set_max_evaluations(20000);  // the limit itself
  r.mutable_options()->mutable_budget()->set_deadline_seconds(120.0);
  const RegraspQuery q = decoder().regrasp(r);
  EXPECT_EQ(q.options.seed, 42u);
  EXPECT_FALSE(q.options.use_store);
  EXPECT_TRUE(q.options.polish);
  EXPECT_EQ(q.options.max_evaluations, 20000);
  EXPECT_EQ(q.options.deadline_seconds, 120.0);

  // Zero keeps the defaults (planning.proto, Budget).
  r.mutable_options()->mutable_budget()->set_max_evaluations(0);
  r.mutable_options()->mutable_budget()->set_deadline_seconds(0.0);
  const RegraspQuery zero = decoder().regrasp(r);
  EXPECT_FALSE(zero.options.max_evaluations.has_value());
  EXPECT_FALSE(zero.options.deadline_seconds.has_value());

  r.mutable_options()->mutable_budget()->set_max_evaluations(20001);
  expectRefused([&] { decoder().regrasp(r); }, "options.budget.max_evaluations", "must be within [0, 20000]");
  r.mutable_options()->mutable_budget()->set_max_evaluations(-1);
  expectRefused([&] { decoder().regrasp(r); }, "options.budget.max_evaluations", "got -1");
  r.mutable_options()->mutable_budget()->set_max_evaluations(10);
  r.mutable_options()->mutable_budget()->set_deadline_seconds(-0.1);
  expectRefused([&] { decoder().regrasp(r); }, "options.budget.deadline_seconds", "must be within [0, 120] s");
  r.mutable_options()->mutable_budget()->set_deadline_seconds(120.5);
  expectRefused([&] { decoder().regrasp(r); }, "options.budget.deadline_seconds", "got 120.5");
}

TEST(RequestDecoder, PathRequest) {
  v1::PlanPathRequest r;
  r.mutable_situation()->set_scene("pr2_left_default");
  const Eigen::Quaterniond down(Eigen::AngleAxisd(kPi, Vec3::UnitX()));
  setPose(r.mutable_target(), Vec3(0.5, 0.3, -0.1), down);
  for (const double q : {0.5, 0.2, 1.0, -1.0, 0.3, -0.5, 0.1}) r.add_target_joints(q);
  r.set_gripper_opening(0.05);
  r.set_method(v1::PATH_METHOD_OMPL);
  r.set_max_source_tilt(0.4);
  v1::AllowedContact* c = r.add_allowed_contacts();
  c->set_body_a("l_gripper_palm_link");
  c->set_body_b("table");
  const PathQuery q = decoder().path(r);
  EXPECT_TRUE(q.request.target.linear().isApprox(down.toRotationMatrix(), 1e-12));
  ASSERT_EQ(q.request.target_joints.size(), 7);
  EXPECT_DOUBLE_EQ(q.request.target_joints[2], 1.0);
  EXPECT_DOUBLE_EQ(q.request.gripper_opening, 0.05);
  EXPECT_EQ(q.request.method, PathMethod::Ompl);
  EXPECT_EQ(q.request.max_source_tilt, 0.4);
  ASSERT_EQ(q.request.allowed_contacts.size(), 1u);
  EXPECT_EQ(q.request.allowed_contacts[0], std::make_pair(std::string("l_gripper_palm_link"), std::string("table")));

  r.set_method(static_cast<v1::PathMethod>(9));
  expectRefused([&] { decoder().path(r); }, "method", "unknown path method 9");
  r.set_method(v1::PATH_METHOD_HERMITE);
  r.clear_target();
  expectRefused([&] { decoder().path(r); }, "target", "is required");
}

TEST(RequestDecoder, AllowedContactsNameKnownBodies) {
  // Regression: an unknown body passed the decoder and was refused by the path planner as
  // "request.allowed_contacts", not a field of the request.
  v1::PlanPathRequest r;
  r.mutable_situation()->set_scene("iiwa14_default");
  setPose(r.mutable_target(), Vec3(0.5, 0, 0.6), Eigen::Quaterniond::Identity());
  for (const char* body : {"source", "receiver", "table", "cereal_box", "iiwa_link_7", "finger_left"}) {
    v1::AllowedContact* c = r.add_allowed_contacts();
    c->set_body_a(body);
    c->set_body_b("source");
  }
  EXPECT_EQ(decoder().path(r).request.allowed_contacts.size(), 6u);
  r.mutable_allowed_contacts(3)->set_body_b("teapot");
  expectRefused([&] { decoder().path(r); }, "allowed_contacts[3].body_b", "names 'teapot', neither a robot link");
}

TEST(RequestDecoder, SpreadingOverAPolygonOrTheReceiver) {
  v1::PlanSpreadingRequest r;
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {0.2, 0}, {0.2, 0}, {0.2, 0.1}, {0, 0.1}, {0, 0}}) {
    v1::Vector2* p = r.add_polygon();
    p->set_x(x);
    p->set_y(y);
  }
  (*r.mutable_options()->mutable_parameters())["cycle_length"] = 0.04;
  (*r.mutable_options()->mutable_parameters())["samples_per_cycle"] = 12;
  const SpreadingQuery q = decoder().spreading(r);
  EXPECT_FALSE(q.request.situation.has_value());
  EXPECT_EQ(q.model, nullptr);
  // The repeated point and the closing point are dropped.
  ASSERT_EQ(q.request.polygon.size(), 4u);
  EXPECT_TRUE(q.request.polygon[2].isApprox(Eigen::Vector2d(0.2, 0.1)));
  EXPECT_DOUBLE_EQ(q.request.parameters.cycle_length, 0.04);
  EXPECT_EQ(q.request.parameters.samples_per_cycle, 12);

  v1::PlanSpreadingRequest over_receiver;
  over_receiver.mutable_situation()->set_scene("iiwa14_default");
  const SpreadingQuery s = decoder().spreading(over_receiver);
  ASSERT_TRUE(s.request.situation.has_value());
  EXPECT_EQ(s.request.situation->receiver.name, "receiver_bowl");
  EXPECT_TRUE(s.request.polygon.empty());

  // A bow-tie, and too few points.
  r.clear_polygon();
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{0, 0}, {0.2, 0.25}, {0.2, 0}, {0, 0.2}}) {
    v1::Vector2* p = r.add_polygon();
    p->set_x(x);
    p->set_y(y);
  }
  expectRefused([&] { decoder().spreading(r); }, "polygon", "is self-intersecting");
  r.mutable_polygon()->RemoveLast();
  r.mutable_polygon()->RemoveLast();
  expectRefused([&] { decoder().spreading(r); }, "polygon", "needs at least 3 distinct points, got 2");
  r.clear_polygon();
  expectRefused([&] { decoder().spreading(r); }, "polygon", "give a polygon");
}

TEST(RequestDecoder, SpreadingOptionsAreCheckedEvenThoughOnlyParametersApply) {
  // Regression: PlanSpreading never looked at its options' budget, so a NaN deadline passed.
  v1::PlanSpreadingRequest r;
  r.mutable_situation()->set_scene("iiwa14_default");
  r.mutable_options()->mutable_budget()->set_deadline_seconds(kNaN);
  expectRefused([&] { decoder().spreading(r); }, "options.budget.deadline_seconds", "must be finite");
}

/// A regular n-gon of `radius` about the origin.
void setPolygon(v1::PlanSpreadingRequest& r, int n, double radius) {
  r.clear_polygon();
  for (int i = 0; i < n; ++i) {
    v1::Vector2* p = r.add_polygon();
    p->set_x(radius * std::cos(2 * kPi * i / n));
    p->set_y(radius * std::sin(2 * kPi * i / n));
  }
}

TEST(RequestDecoder, SpreadingWorkIsBounded) {
  // Regression: a polygon within the coordinate limit with fine parameters passed the extent
  // checks and kept the spreading planner (which has no deadline) busy for hours:
  // 7e4 cycles x 1000 samples x 202 bisection steps x 2048 edge tests.
  v1::PlanSpreadingRequest r;
  setPolygon(r, 1024, 50.0);
  auto& map = *r.mutable_options()->mutable_parameters();
  map["cycle_length"] = 0.002;
  map["coverage_cell"] = 0.1;
  map["samples_per_cycle"] = 1000;
  map["amplitude_iterations"] = 200;
  expectRefused([&] { decoder().spreading(r); }, "polygon", "points with cycle_length");
  map["cycle_length"] = 0.2;  // 500 cycles: few points, but the bisection still costs 1e11 steps
  expectRefused([&] { decoder().spreading(r); }, "polygon", "would take the spreading planner about");
  // A large but sensible one passes, and the planner answers it.
  setPolygon(r, 64, 0.5);
  map.clear();
  map["coverage_cell"] = 0.005;
  const SpreadingQuery q = decoder().spreading(r);
  const SpreadingPlan plan = SpreadingPlanner().solve(q.request);
  EXPECT_EQ(plan.status, PlanStatus::Success);
  EXPECT_GT(plan.covered_fraction, 0.1);
}

TEST(RequestDecoder, ParameterRangesAgreeWithThePlanners) {
  // Regression: these values passed the decoder and were then refused by the planners' own checks
  // with an argument that is no field of the request.
  v1::PlanSpreadingRequest s;
  setPolygon(s, 8, 0.1);
  (*s.mutable_options()->mutable_parameters())["samples_per_cycle"] = 3;
  expectRefused([&] { decoder().spreading(s); }, "options.parameters[\"samples_per_cycle\"]", "must be within [4, 1000]");
  (*s.mutable_options()->mutable_parameters())["samples_per_cycle"] = 4;
  const SpreadingQuery sq = decoder().spreading(s);
  EXPECT_EQ(SpreadingPlanner().solve(sq.request).status, PlanStatus::Success);

  v1::PlanPathRequest p;
  p.mutable_situation()->set_scene("iiwa14_default");
  setPose(p.mutable_target(), Vec3(0.5, 0, 0.6), Eigen::Quaterniond::Identity());
  for (const auto& [name, value] : std::vector<std::pair<std::string, double>>{
           {"min_distance", 0.0}, {"near_vertical_cosine", 1.0}, {"near_vertical_cosine", 0.0}, {"stack.db_search_num", 0}}) {
    p.mutable_options()->mutable_parameters()->clear();
    (*p.mutable_options()->mutable_parameters())[name] = value;
    expectRefused([&] { decoder().path(p); }, "options.parameters[\"" + name + "\"]", "must be within");
  }
  v1::PlanRegraspRequest g;
  g.mutable_situation()->set_scene("iiwa14_default");
  setPose(g.mutable_situation()->mutable_source_in_tool(), Vec3(0, 0, 0.05), Eigen::Quaterniond::Identity());
  (*g.mutable_options()->mutable_parameters())["max_shift"] = 0.0;
  expectRefused([&] { decoder().regrasp(g); }, "options.parameters[\"max_shift\"]", "must be within (0, 0.5]");

  v1::PlanPourLocationRequest pour;
  pour.mutable_situation()->set_scene("iiwa14_default");
  setPose(pour.mutable_situation()->mutable_source_in_tool(), Vec3(0, 0, 0.05), Eigen::Quaterniond::Identity());
  (*pour.mutable_options()->mutable_parameters())["min_ratio"] = 0.3;
  (*pour.mutable_options()->mutable_parameters())["max_ratio"] = 0.3;
  expectRefused([&] { decoder().pour(pour); }, "options.parameters[\"max_ratio\"]", "must be above min_ratio");
  (*pour.mutable_options()->mutable_parameters())["max_ratio"] = 0.31;
  EXPECT_DOUBLE_EQ(decoder().pour(pour).request.parameters.max_ratio, 0.31);
}

TEST(RequestDecoder, ContinuousJointsAreBounded) {
  // Regression: a continuous joint (limits +-inf) took any finite value, 1e300 included.
  v1::PlanGraspRequest r = sceneGrasp("pr2_left_default");
  const KinematicModel& model = *catalog().robot("pr2_left", "robot");
  int continuous = -1;
  for (int v = 0; v < model.dof(); ++v)
    if (model.isContinuous(v)) continuous = v;
  ASSERT_GE(continuous, 0);
  const Eigen::VectorXd mid = model.midConfiguration();
  for (int v = 0; v < model.dof(); ++v) r.mutable_situation()->mutable_robot_state()->add_joint_positions(mid[v]);
  r.mutable_situation()->mutable_robot_state()->set_joint_positions(continuous, 7.5);  // more than a turn: fine
  EXPECT_DOUBLE_EQ(decoder().grasp(r).request.situation.joints[continuous], 7.5);
  r.mutable_situation()->mutable_robot_state()->set_joint_positions(continuous, 1e300);
  expectRefused([&] { decoder().grasp(r); },
                "situation.robot_state.joint_positions[" + std::to_string(continuous) + "]", "must be within +-100 rad");
}

TEST(RequestDecoder, OutcomeReports) {
  v1::ReportOutcomeRequest r;
  r.set_planner("grasp");
  r.mutable_situation()->set_scene("iiwa14_default");
  for (const double p : {0.1, -0.2, 0.5}) r.add_parameters(p);
  r.set_score(-0.4);
  r.set_success(false);
  r.set_stage("after_grasp");
  r.set_reason("slipped");
  const OutcomeQuery q = decoder().outcome(r);
  EXPECT_EQ(q.planner, "grasp");
  EXPECT_EQ(q.stage, ExecutionStage::AfterGrasp);
  EXPECT_EQ(q.parameters, Eigen::Vector3d(0.1, -0.2, 0.5));
  EXPECT_DOUBLE_EQ(q.score, -0.4);
  EXPECT_EQ(q.reason, "slipped");
  EXPECT_EQ(q.robot, "iiwa14");
  // The problem it is filed under: the grasp's, described from the reported situation alone.
  EXPECT_EQ(q.description.planner, "grasp");
  EXPECT_EQ(q.description.container, "cup_wide");
  EXPECT_EQ(q.description.features.size(), 12);
  // Parameters outside the planner's box are refused before anything is stored.
  r.set_parameters(1, 2.0);
  expectRefused([&] { decoder().outcome(r); }, "parameters[1]", "outside the grasp planner's range");
  r.set_parameters(1, -0.2);

  r.set_stage("flow_control");
  expectRefused([&] { decoder().outcome(r); }, "stage", "blames the pour planner, not grasp");
  r.set_stage("after_grasp");

  // The family the grasp was made for: each is filed apart, and one the source lacks is refused.
  r.set_grasp_family("rim");
  EXPECT_EQ(decoder().outcome(r).description.planner, "grasp_rim");
  r.set_grasp_family("body");
  EXPECT_EQ(decoder().outcome(r).description.planner, "grasp");
  r.set_grasp_family("handle");
  expectRefused([&] { decoder().outcome(r); }, "grasp_family", "has no handle");
  r.set_grasp_family("lid");
  expectRefused([&] { decoder().outcome(r); }, "grasp_family", "must be one of body, handle, rim");
  r.set_grasp_family("");

  // The path planner's outcome: its query, planned in the outcome's situation.
  r.set_planner("path");
  r.set_stage("path");
  r.clear_parameters();
  for (int i = 0; i < 5; ++i) r.add_parameters(0.1 * i);
  expectRefused([&] { decoder().outcome(r); }, "path", "is required for planner 'path'");
  setPose(r.mutable_path()->mutable_target(), Vec3(0.5, 0.1, 0.6), Eigen::Quaterniond::Identity());
  const OutcomeQuery p = decoder().outcome(r);
  EXPECT_EQ(p.description.planner, "path");
  EXPECT_EQ(p.description.container, "");  // a path means the same for any container
  // The path's features begin with its target's position.
  EXPECT_TRUE(p.description.features.head<3>().isApprox(Vec3(0.5, 0.1, 0.6)));
  r.set_grasp_family("body");
  expectRefused([&] { decoder().outcome(r); }, "grasp_family", "must not be set for planner 'path'");
  r.set_grasp_family("");
  r.mutable_path()->mutable_target()->mutable_orientation()->set_w(2.0);
  expectRefused([&] { decoder().outcome(r); }, "path.target.orientation", "must be a unit quaternion");
}

TEST(RequestDecoder, PourSimulations) {
  v1::SimulatePourRequest r;
  r.mutable_situation()->set_scene("iiwa14_default");
  const PourSimulationQuery defaults = decoder().simulation(r);
  EXPECT_EQ(defaults.material.name, "rice");  // the scene's
  EXPECT_DOUBLE_EQ(defaults.fill_mass, 0.15);
  EXPECT_DOUBLE_EQ(defaults.target_amount, 0.05);
  EXPECT_DOUBLE_EQ(defaults.max_flow_duration, 60.0);
  EXPECT_DOUBLE_EQ(defaults.max_robot_seconds, 600.0);
  EXPECT_TRUE(defaults.use_store);
  EXPECT_FALSE(defaults.grip_force.has_value());  // by position

  r.set_material("water");
  r.set_fill_mass(0.3);
  r.set_target_amount(0.3);  // all of it
  r.set_max_flow_duration(20);
  r.set_max_robot_seconds(100);
  r.set_use_store(false);
  r.set_seed(5);
  r.set_grip_force(20.0);
  const PourSimulationQuery q = decoder().simulation(r);
  ASSERT_TRUE(q.grip_force.has_value());
  EXPECT_DOUBLE_EQ(*q.grip_force, 20.0);
  EXPECT_EQ(q.material.name, "water");
  EXPECT_DOUBLE_EQ(q.target_amount, 0.3);
  EXPECT_DOUBLE_EQ(q.max_flow_duration, 20.0);
  EXPECT_DOUBLE_EQ(q.max_robot_seconds, 100.0);
  EXPECT_FALSE(q.use_store);
  EXPECT_EQ(q.seed, 5u);

  r.set_grip_force(-1.0);
  expectRefused([&] { decoder().simulation(r); }, "grip_force", "must be within (0, 100]");
  r.set_grip_force(150.0);
  expectRefused([&] { decoder().simulation(r); }, "grip_force", "must be within (0, 100]");
  r.set_grip_force(std::numeric_limits<double>::quiet_NaN());
  expectRefused([&] { decoder().simulation(r); }, "grip_force", "must be finite");
  r.set_grip_force(0.0);
  r.set_target_amount(0.31);
  expectRefused([&] { decoder().simulation(r); }, "target_amount", "must not exceed fill_mass (0.3 kg)");
  r.set_target_amount(0.1);
  r.set_max_robot_seconds(3601);
  expectRefused([&] { decoder().simulation(r); }, "max_robot_seconds", "must be within (0, 3600]");
  *r.mutable_situation() = explicitSituation();
  r.set_max_robot_seconds(0);
  r.clear_material();
  expectRefused([&] { decoder().simulation(r); }, "material", "is required without a scene");
}

// ---------------------------------------------------------------------------------------------
// Error classes: the field's path and the reason.

TEST(RequestDecoder, ErrorsNameTheFieldAndTheReason) {
  v1::PlanGraspRequest r = sceneGrasp();
  v1::Situation* s = r.mutable_situation();
  setPose(s->mutable_source_pose(), Vec3(0.6, std::numeric_limits<double>::infinity(), 0.3), Eigen::Quaterniond::Identity());
  expectRefused([&] { decoder().grasp(r); }, "situation.source_pose.position.y", "must be finite");

  r = sceneGrasp();
  r.mutable_situation()->mutable_receiver()->set_model("teapot");
  expectRefused([&] { decoder().grasp(r); }, "situation.receiver.model", "unknown container 'teapot'; known: bottle_jam_b3");
  r = sceneGrasp();
  r.mutable_situation()->set_robot("pr2_left");
  expectRefused([&] { decoder().grasp(r); }, "situation.robot", "must be the scene's robot 'iiwa14'");
  r = sceneGrasp();
  r.mutable_situation()->set_scene("kitchen");
  expectRefused([&] { decoder().grasp(r); }, "situation.scene", "unknown scene 'kitchen'; known: iiwa14_default, panda_default, pr2_left_default, ur5e_default");
  r.clear_situation();
  *r.mutable_situation() = explicitSituation();
  r.mutable_situation()->set_robot("ur5");
  expectRefused([&] { decoder().grasp(r); }, "situation.robot", "unknown robot 'ur5'; known: iiwa14, panda, pr2_left, ur5e");
  *r.mutable_situation() = explicitSituation();
  r.mutable_situation()->clear_table();
  expectRefused([&] { decoder().grasp(r); }, "situation.table", "is required without a scene");

  r = sceneGrasp();
  for (int i = 0; i < 65; ++i) {
    v1::SceneObject* o = r.mutable_situation()->add_obstacles();
    o->set_name("box" + std::to_string(i));
    o->add_shapes()->mutable_shape()->mutable_sphere()->set_radius(0.01);
  }
  expectRefused([&] { decoder().grasp(r); }, "situation.obstacles", "has 65 obstacles; at most 64 allowed");
  r.mutable_situation()->mutable_obstacles()->DeleteSubrange(1, 64);
  r.mutable_situation()->mutable_obstacles(0)->set_name("cereal_box");
  expectRefused([&] { decoder().grasp(r); }, "situation.obstacles[0].name", "duplicate obstacle name 'cereal_box'");
  r.mutable_situation()->mutable_obstacles(0)->set_name("source");
  expectRefused([&] { decoder().grasp(r); }, "situation.obstacles[0].name", "'source' is reserved");
  r.mutable_situation()->mutable_obstacles(0)->set_name("ball");
  r.mutable_situation()->mutable_obstacles(0)->mutable_shapes(0)->mutable_shape()->mutable_sphere()->set_radius(-1);
  expectRefused([&] { decoder().grasp(r); }, "situation.obstacles[0].shapes[0].shape.sphere.radius", "must be positive, got -1");

  r = sceneGrasp();
  r.mutable_situation()->mutable_robot_state()->add_joint_positions(0.0);
  expectRefused([&] { decoder().grasp(r); }, "situation.robot_state.joint_positions", "expected 7 values");
  r.mutable_situation()->mutable_robot_state()->clear_joint_positions();
  for (int v = 0; v < 7; ++v) r.mutable_situation()->mutable_robot_state()->add_joint_positions(v == 1 ? 2.5 : 0.0);
  expectRefused([&] { decoder().grasp(r); }, "situation.robot_state.joint_positions[1]", "joint 'iiwa_joint_2' is outside its limits");

  // The held state each planner needs.
  r = sceneGrasp();
  setPose(r.mutable_situation()->mutable_source_in_tool(), Vec3(0, 0, 0.05), Eigen::Quaterniond::Identity());
  expectRefused([&] { decoder().grasp(r); }, "situation.source_in_tool", "must not be set");
  v1::PlanPourLocationRequest pour;
  pour.mutable_situation()->set_scene("iiwa14_default");
  expectRefused([&] { decoder().pour(pour); }, "situation.source_in_tool", "must be set");
}

TEST(RequestDecoder, ClientTextInErrorsIsPrintable) {
  // Regression (found by the fuzzer): a parameter name with a NUL byte made the error's what() end
  // inside the field's name, so the reason was lost; escape sequences reached logs unchanged.
  v1::PlanSpreadingRequest s;
  s.mutable_situation()->set_scene("iiwa14_default");
  (*s.mutable_options()->mutable_parameters())[std::string("samples_p\0er_cycle", 18)] = 16;
  const InvalidArgument e = refusal([&] { decoder().spreading(s); });
  EXPECT_EQ(e.argument(), "options.parameters[\"samples_p\\x00er_cycle\"]");
  EXPECT_NE(std::string(e.what()).find("unknown parameter; known: cycle_length"), std::string::npos) << e.what();

  v1::PlanGraspRequest r = sceneGrasp();
  r.mutable_situation()->set_robot("\x1b[31mred\xff");
  expectRefused([&] { decoder().grasp(r); }, "situation.robot", "got '\\x1b[31mred\\xff'");
  r = sceneGrasp();
  r.mutable_situation()->mutable_source()->set_model(std::string("cup\0wide", 8));
  expectRefused([&] { decoder().grasp(r); }, "situation.source.model", "unknown container 'cup\\x00wide'; known:");
  v1::ReportOutcomeRequest o;
  o.set_planner("grasp");
  o.mutable_situation()->set_scene("iiwa14_default");
  for (int i = 0; i < 3; ++i) o.add_parameters(0.0);
  o.set_stage(std::string("grasp\0", 6));
  expectRefused([&] { decoder().outcome(o); }, "stage", "unknown execution stage 'grasp\\x00'");
}

TEST(RequestDecoder, LimitsAreTheDecodersOwn) {
  ServiceLimits limits;
  limits.max_obstacles = 1;
  limits.max_text_bytes = 16;
  limits.max_coordinate = 2.0;
  const RequestDecoder tight(catalog(), limits);
  EXPECT_EQ(tight.limits().max_obstacles, 1u);
  v1::PlanGraspRequest r = sceneGrasp();
  r.mutable_situation()->set_robot("iiwa14");  // 6 bytes: fine
  EXPECT_NO_THROW(tight.grasp(r));
  r.mutable_situation()->set_robot("iiwa14_long_name_x");
  expectRefused([&] { tight.grasp(r); }, "situation.robot", "is 18 bytes long; at most 16 allowed");
  r = sceneGrasp();
  setPose(r.mutable_situation()->mutable_receiver_pose(), Vec3(2.5, 0, 0), Eigen::Quaterniond::Identity());
  expectRefused([&] { tight.grasp(r); }, "situation.receiver_pose.position", "beyond the limit of 2 m");
  EXPECT_NO_THROW(decoder().grasp(r));  // the default limits allow it
}

TEST(RequestDecoder, SituationPathPrefixesEveryField) {
  v1::Situation s = explicitSituation();
  s.mutable_source()->set_model("nothing");
  expectRefused([&] { decoder().situation(s, "path.situation"); }, "path.situation.source.model", "unknown container");
}

TEST(ModelCatalog, ListsAndLooksUpTheShippedModels) {
  const ModelCatalog& c = catalog();
  EXPECT_EQ(c.robotNames(), (std::vector<std::string>{"iiwa14", "panda", "pr2_left", "ur5e"}));
  EXPECT_EQ(c.sceneNames(),
            (std::vector<std::string>{"iiwa14_default", "panda_default", "pr2_left_default", "ur5e_default"}));
  EXPECT_EQ(c.containerNames().size(), 20u);
  EXPECT_EQ(c.materialNames().size(), 8u);
  EXPECT_EQ(c.container("mug", "x").name, "mug");
  EXPECT_EQ(c.material("rice", "x").name, "rice");
  EXPECT_EQ(c.robot("iiwa14", "x")->dof(), 7);
  expectRefused([&] { c.material("sand", "request.material"); }, "request.material", "unknown material 'sand'; known: bbs");
  expectRefused([&] { c.robot("", "situation.robot"); }, "situation.robot", "unknown robot ''");
}

}  // namespace
}  // namespace decant
