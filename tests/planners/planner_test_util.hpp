#pragma once
// Shared set-up of the planner tests: a shipped scene, its robot and a planning context.

#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/learners/termination.hpp"
#include "decant/model/model_library.hpp"
#include "decant/planners/plan_report.hpp"
#include "decant/planners/planner_context.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <utility>

namespace decant::testing {

/// A shipped scene loaded with its robot, ready for planning.
struct SceneSetup {
  ModelLibrary library;
  SceneModel scene;
  std::shared_ptr<const KinematicModel> model;
  Situation situation;

  /// Loads the scene by name (e.g. "iiwa14_default").
  explicit SceneSetup(const std::string& scene_name)
      : library(), scene(library.scene(scene_name)),
        model(std::make_shared<KinematicModel>(library.robot(scene.robot))),
        situation(situationFromScene(scene, library, *model)) {}

  /// A new context set to the situation.
  std::unique_ptr<PlannerContext> context() const {
    auto c = std::make_unique<PlannerContext>(model);
    c->setSituation(situation);
    return c;
  }
};

/// A short wide cup (issue 18 §4's case): 96 mm across, 56 mm tall, a 3 mm wall; too wide for the
/// body grasp and shorter than a side grasp's fingers.
inline ContainerModel shortWideCup(const ContainerModel& base) {
  ContainerModel cup = base;
  cup.name = "cup_short_wide";
  cup.graspable = GraspCylinder{Vec3(0, 0, 0.01), Vec3(0, 0, 0.05), 0.096};
  cup.handle.reset();
  cup.collision = {{"body", Shape::cylinder(0.048, 0.056), Pose(Eigen::Translation3d(0, 0, 0.028))}};
  cup.bounding_box = boundingBox(cup.collision);
  cup.mouth.clear();
  for (int i = 0; i < 64; ++i) cup.mouth.emplace_back(0.045 * std::cos(kPi * i / 32), 0.045 * std::sin(kPi * i / 32), 0.056);
  cup.inner = InnerGeometry{};
  cup.inner.radius = 0.045;
  cup.inner.bottom = 0.004;
  cup.inner.height = 0.052;
  cup.inner.mouth_opening = 0.09;
  return cup;
}

/// Every invalid reason of a plan's search with its count ("ik pregrasp: 12; tilt: 40; "): what a
/// failed expectation prints beside the report's message, which names only the most common.
inline std::string invalidReasons(const PlanReport& report) {
  std::string out;
  for (const auto& [reason, count] : report.statistics.invalid_reasons) out += reason + ": " + std::to_string(count) + "; ";
  return out;
}

/// `request` (default: the planner's defaults) with the context's current situation: what the tests,
/// which set a context up and then plan in it, hand a planner or a problem.
template <class Request>
Request inContext(const PlannerContext& context, Request request = {}) {
  request.situation = context.situation();
  return request;
}

/// Plans `request` with planner P in the context's current situation.
template <class P, class Request>
typename P::ResultType planInContext(PlannerContext& context, Request request, const Termination& termination = {}) {
  return P(context).solve(inContext(context, std::move(request)), termination);
}

/// Plans P's default request in the context's current situation.
template <class P>
typename P::ResultType planInContext(PlannerContext& context) {
  return planInContext<P>(context, typename P::RequestType{});
}

}  // namespace decant::testing
