// Uses the installed package end to end: models from the installed share folder, kinematics,
// and both collision worlds. Exits non-zero on any disagreement.
#include <decant/collision/collision_world.hpp>
#include <decant/kinematics/inverse_kinematics.hpp>
#include <decant/model/model_library.hpp>
#include <decant/service/planning_engine.hpp>
#include <decant/validation/validation_world.hpp>

#include <iostream>
#include <memory>

int main() {
  const decant::ModelLibrary library(CONSUMER_MODEL_DIR);
  const decant::SceneModel scene = library.scene("iiwa14_default");
  auto model = std::make_shared<const decant::KinematicModel>(library.robot(scene.robot));
  decant::KinematicData data(*model);
  const Eigen::VectorXd q = scene.initial_joints.size() ? scene.initial_joints : model->midConfiguration();
  const decant::Pose tip = decant::tipPose(*model, data, q);

  decant::IkSolver solver(*model);
  decant::IkRequest request;
  request.target = tip;
  const decant::IkResult ik = solver.solve(request);

  decant::CollisionWorld planning(model);
  planning.addScene(scene, library);
  decant::ValidationWorld validation(model);
  validation.addScene(scene, library);
  const bool fcl = planning.inCollision(q);
  const bool bullet = validation.inCollision(q);

  // The service layer and its generated messages, from the installed headers and libraries.
  decant::PlanningEngine engine(std::make_shared<const decant::ModelCatalog>(CONSUMER_MODEL_DIR), nullptr, {}, 1);
  decant::v1::HealthResponse health;
  const bool serving = engine.health(decant::v1::HealthRequest{}, &health).ok();

  std::cout << "consumer: " << model->dof() << " dof, tool at " << decant::toString(tip) << ", ik "
            << decant::toString(ik.status) << ", fcl " << fcl << ", bullet " << bullet
            << ", service " << (serving ? "healthy" : "unhealthy") << '\n';
  return ik.ok() && !fcl && !bullet && serving ? 0 : 1;
}
