#pragma once
// The Bullet side of the physics world, private to the sim layer (never installed): the dynamics
// world, the bodies' Bullet objects and the conversions between decant's and Bullet's types.

#include "decant/sim/physics_world.hpp"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

static_assert(sizeof(btScalar) == sizeof(double), "the physics world needs Bullet in double precision");

namespace decant {

/// Pose to Bullet transform.
btTransform toBulletTransform(const Pose& pose);
/// Bullet transform to pose.
Pose fromBulletTransform(const btTransform& transform);
/// Eigen vector to Bullet.
inline btVector3 toBulletVector(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
/// Bullet vector to Eigen.
inline Vec3 fromBulletVector(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

/// One body of the world and the Bullet objects it owns.
struct PhysicsBody {
  std::string name;
  PhysicsBodyKind kind = PhysicsBodyKind::Static;
  btCollisionObject* object = nullptr;              ///< The collision object (a rigid body or a link collider).
  std::unique_ptr<btCollisionShape> shape;          ///< The compound (owned unless a link's, which PhysicsArm owns).
  std::vector<std::unique_ptr<btCollisionShape>> children;  ///< The compound's children.
  std::unique_ptr<btCollisionObject> owned_object;  ///< Static and rigid bodies: the object itself.
  std::unique_ptr<btDefaultMotionState> motion;     ///< Rigid bodies.
  Pose frame_in_object = Pose::Identity();          ///< The body frame in the Bullet object's frame (centre of mass for rigid bodies).
  double mass = 0.0;
  bool active = true;
};

/// Bullet's objects of a PhysicsWorld.
struct PhysicsWorld::Impl {
  PhysicsWorldOptions options;
  std::unique_ptr<btDefaultCollisionConfiguration> configuration;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;  ///< Sweep and prune (physics_world.cpp).
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<PhysicsBody> bodies;
  std::map<std::string, int> by_name;
  long steps = 0;
  std::function<void()> before_step;  ///< PhysicsWorld::setBeforeStep.

  /// The compound shape of `shapes` with the world's margin; children go to `body.children`.
  std::unique_ptr<btCompoundShape> makeCompound(const std::vector<CollisionShape>& shapes, PhysicsBody& body) const;
  /// Registers a body (name checked) whose collision object is already in the world; returns its id.
  int registerBody(PhysicsBody body);
  /// The body with this id; throws InvalidArgument("body").
  PhysicsBody& body(int id);
  /// See body().
  const PhysicsBody& body(int id) const;
  /// Id of a collision object's body (its user index), or -1.
  static int bodyOf(const btCollisionObject* object);
};

/// The convex Bullet primitive of exactly the model's geometry, with `margin` for boxes and
/// cylinders (capped at a tenth of their smallest half extent).
std::unique_ptr<btConvexShape> makeDynamicsShape(const Shape& shape, double margin);
/// Applies a body's surface properties to its collision object.
void applySurface(btCollisionObject& object, const SurfaceProperties& surface);
/// Bodies a physics world holds (below the broadphase's handles, leaving room for robot links).
inline constexpr std::size_t kMaxPhysicsBodies = 60000;
/// Throws InvalidArgument("name") unless the name is non-empty and free in the world and the world is not full.
void requireFreeBodyName(const PhysicsWorld::Impl& impl, const std::string& name);

}  // namespace decant
