#pragma once
// A rigid-body physics world on Bullet dynamics (issue 20): a btMultiBodyDynamicsWorld stepped at
// a fixed time step on one thread, holding static bodies (the table, obstacles), dynamic rigid
// bodies (containers, particles) and the robot's multibody links (PhysicsArm). Bodies are named,
// as in the collision worlds, so a contact names both sides. Bullet stays private to the sim
// layer: this header speaks decant's types only.
//
// Determinism: the same bodies added in the same order and stepped the same number of times give
// the same states (Bullet's solver is deterministic on one thread; nothing here draws randomness).
//
// Approximations (ours):
// - Every convex shape gets the collision margin `contact_margin` (Bullet rounds boxes' and
//   cylinders' edges by it, inside their extents; spheres and capsules are exact).
// - A rigid body's mass is spread over its shapes in proportion to their volumes (overlaps count
//   twice); its centre of mass and inertia follow from that (btCompoundShape's principal axes).
//   A body of a single sphere centred at its frame (a particle) is the bare btSphereShape, no
//   compound: the same dynamics, a cheaper sphere-sphere contact.
// - Broadphase boxes are each body's box over the step's predicted motion, padded by
//   `pair_padding` (not Bullet's global 2 cm), in a sweep-and-prune broadphase over +-1 km.

#include "decant/core/pose.hpp"
#include "decant/model/shape.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace decant {

/// Named settings of a physics world (ours).
struct PhysicsWorldOptions {
  double time_step = 1.0 / 500.0;  ///< Fixed simulation step [s]; 2 ms keeps 3 mm particles stable in contact.
  int solver_iterations = 40;      ///< Sequential-impulse iterations per step.
  double gravity = 9.80665;        ///< Magnitude of gravity along -z [m/s^2] (kGravity).
  double contact_margin = 0.0005;  ///< Collision margin of boxes and cylinders [m] (header comment).
  double pair_padding = 0.002;     ///< Ours: broadphase boxes grow by this [m] (Bullet's 2 cm pairs a 3 mm particle with hundreds); 2 mm is a step's travel at 1 m/s.
};

/// Surface properties of a body (Bullet's combined per pair as the product of both sides').
struct SurfaceProperties {
  double friction = 0.6;          ///< Coulomb friction coefficient.
  double rolling_friction = 0.0;  ///< Rolling friction (resists rolling; Bullet's units: a length ratio).
  double spinning_friction = 0.0; ///< Torsional friction about the contact normal.
  double restitution = 0.0;       ///< Coefficient of restitution.
};

/// What a body is.
enum class PhysicsBodyKind {
  Static,     ///< Immovable.
  Rigid,      ///< Dynamic, moved by forces and contacts.
  Link,       ///< A link of a PhysicsArm's multibody.
  Kinematic   ///< Moved along a prescribed path (moveKinematicBody); pushes the others, is never pushed.
};

/// One contact between two bodies after a step.
struct PhysicsContact {
  int body_a = -1, body_b = -1; ///< Body ids (PhysicsWorld::bodyName).
  Vec3 point = Vec3::Zero();    ///< On body b [m], world frame.
  Vec3 normal = Vec3::Zero();   ///< From b towards a, unit.
  double depth = 0.0;           ///< Penetration [m] (> 0 when overlapping).
  double normal_force = 0.0;    ///< Normal force of the last step [N] (impulse / time step).
};

/// A physics world.
class PhysicsWorld {
public:
  /// Throws InvalidArgument("options.FIELD") for a time step outside (0, 0.05] s, fewer than one
  /// solver iteration, a negative or non-finite gravity, a margin outside [0, 0.01] m or a pair
  /// padding outside [0, 0.1] m.
  explicit PhysicsWorld(const PhysicsWorldOptions& options = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Adds an immovable body of `shapes` (in its frame) at `pose`; returns its id. Throws
  /// InvalidArgument("name") for an empty or taken name, ("shapes") when there are none or one is
  /// degenerate, ("pose") for a non-finite pose.
  int addStaticBody(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                    const SurfaceProperties& surface = {});
  /// Adds a dynamic body of `shapes` and `mass` [kg] (header comment) whose frame starts at `pose`
  /// at rest; returns its id. Throws as addStaticBody, and InvalidArgument("mass") unless finite and > 0.
  int addRigidBody(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                   double mass, const SurfaceProperties& surface = {});

  /// Adds a body of `shapes` that moves only where it is told (moveKinematicBody): infinite mass,
  /// pushing what it meets with the velocity of its prescribed motion (a container tilted by a
  /// test rig). Throws as addStaticBody.
  int addKinematicBody(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                       const SurfaceProperties& surface = {});
  /// Sets where a kinematic body's frame is at the end of the next step; during that step it moves
  /// there at constant linear and angular velocity (Bullet's kinematic state). Throws
  /// InvalidArgument("body") unless kinematic, ("pose") for a non-finite pose.
  void moveKinematicBody(int body, const Pose& pose);

  /// Number of bodies (ids run from 0).
  int bodyCount() const;
  /// Id of the body with this name or -1.
  int findBody(const std::string& name) const;
  /// The body's name; throws InvalidArgument("body") for an unknown id (as every accessor below).
  const std::string& bodyName(int body) const;
  /// What the body is.
  PhysicsBodyKind bodyKind(int body) const;
  /// World pose of the body's frame (the frame its shapes were given in).
  Pose bodyPose(int body) const;
  /// Linear velocity of the body frame's origin [m/s]; zero for static bodies (a kinematic body's
  /// over its last step).
  Vec3 linearVelocity(int body) const;
  /// Angular velocity [rad/s]; zero for static bodies.
  Vec3 angularVelocity(int body) const;
  /// Mass [kg]; 0 for static bodies.
  double mass(int body) const;
  /// Places a rigid body's frame at `pose`, at rest. Throws InvalidArgument("body") unless rigid.
  void setBodyPose(int body, const Pose& pose);
  /// Applies `force` [N] (world frame) at a rigid body's centre of mass for the next step only
  /// (Bullet clears forces after every step). Throws InvalidArgument("body") unless rigid,
  /// ("force") unless finite.
  void applyForce(int body, const Vec3& force);
  /// Sets a rigid body's velocity damping: each second its linear (angular) velocity keeps the
  /// fraction 1 - linear (1 - angular) (Bullet's (1 - d)^dt per step). Throws InvalidArgument("body")
  /// unless rigid, ("linear") or ("angular") outside [0, 1].
  void setDamping(int body, double linear, double angular);
  /// Removes a rigid body from the simulation; its id stays (pose frozen, no contacts).
  void removeRigidBody(int body);
  /// True while the body takes part in the simulation.
  bool active(int body) const;

  /// Runs `hook` at the start of every step() from now on (forces that act for one step, such as
  /// a particle fill's cohesion); an empty function removes it.
  void setBeforeStep(std::function<void()> hook);
  /// Advances the world by one time step (after the before-step hook).
  void step();
  /// Advances by ceil(seconds / time_step) steps (none for seconds <= 0).
  void run(double seconds);
  /// Simulated time [s] (steps * time_step).
  double time() const;
  /// Steps taken.
  long steps() const;
  /// The contacts of the last step with depth > -tolerance (touching within tolerance) [m].
  std::vector<PhysicsContact> contacts(double tolerance = 1e-4) const;
  /// Sum of the last step's normal contact forces between bodies a and b [N].
  double contactForce(int body_a, int body_b) const;
  /// The options.
  const PhysicsWorldOptions& options() const;

  struct Impl;  ///< Bullet's objects; defined in src/sim/physics_bullet.hpp for the sim layer.
  /// The Bullet side, for the sim layer's own parts (PhysicsArm).
  Impl& impl();
  /// See impl().
  const Impl& impl() const;

private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
