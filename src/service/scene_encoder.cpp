#include "decant/service/scene_encoder.hpp"

#include "decant/service/response_encoder.hpp"

namespace decant {
namespace {

void encodeShape(const Shape& shape, v1::Shape* out) {
  switch (shape.type) {
    case Shape::Type::Box: {
      v1::Vector3* size = out->mutable_box()->mutable_size();
      size->set_x(shape.size.x());
      size->set_y(shape.size.y());
      size->set_z(shape.size.z());
      break;
    }
    case Shape::Type::Sphere:
      out->mutable_sphere()->set_radius(shape.radius());
      break;
    case Shape::Type::Cylinder:
      out->mutable_cylinder()->set_radius(shape.radius());
      out->mutable_cylinder()->set_length(shape.length());
      break;
    case Shape::Type::Capsule:
      out->mutable_capsule()->set_radius(shape.radius());
      out->mutable_capsule()->set_length(shape.length());
      break;
  }
}

void encodeJoints(const Eigen::VectorXd& joints, v1::RobotState* out) {
  out->clear_joint_positions();
  for (Eigen::Index i = 0; i < joints.size(); ++i) out->add_joint_positions(joints[i]);
}

}  // namespace

void encodeSceneObject(const SceneObject& object, v1::SceneObject* out) {
  out->Clear();
  out->set_name(object.name);
  encodePose(object.pose, out->mutable_pose());
  for (const CollisionShape& shape : object.shapes) {
    v1::ObjectShape* message = out->add_shapes();
    message->set_name(shape.name);
    encodeShape(shape.shape, message->mutable_shape());
    encodePose(shape.origin, message->mutable_origin());
  }
}

void encodeScene(const SceneModel& scene, v1::Situation* out) {
  // Every field explicit and no base scene name, so that the message stands alone (a scene named
  // as the base would append its obstacles a second time).
  out->Clear();
  out->set_robot(scene.robot);
  encodePose(scene.base_pose, out->mutable_base_pose());
  // Empty initial joints stay empty: the decoder's "middle of the joint limits", as the scene's.
  encodeJoints(scene.initial_joints, out->mutable_robot_state());
  out->mutable_source()->set_model(scene.source.container);
  encodePose(scene.source.pose, out->mutable_source_pose());
  out->mutable_receiver()->set_model(scene.receiver.container);
  encodePose(scene.receiver.pose, out->mutable_receiver_pose());
  encodeSceneObject(scene.table, out->mutable_table());
  for (const SceneObject& obstacle : scene.obstacles) encodeSceneObject(obstacle, out->add_obstacles());
}

void encodeSituation(const Situation& situation, v1::Situation* out) {
  out->Clear();
  out->set_robot(situation.robot);
  encodePose(situation.base_pose, out->mutable_base_pose());
  encodeJoints(situation.joints, out->mutable_robot_state());
  out->mutable_robot_state()->set_gripper_opening(situation.gripper_opening);
  out->mutable_source()->set_model(situation.source.name);
  encodePose(situation.source_pose, out->mutable_source_pose());
  out->mutable_receiver()->set_model(situation.receiver.name);
  encodePose(situation.receiver_pose, out->mutable_receiver_pose());
  encodeSceneObject(situation.table, out->mutable_table());
  for (const SceneObject& obstacle : situation.obstacles) encodeSceneObject(obstacle, out->add_obstacles());
  if (situation.source_in_tool) encodePose(*situation.source_in_tool, out->mutable_source_in_tool());
}

}  // namespace decant
