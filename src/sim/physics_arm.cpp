// The physics arm (physics_arm.hpp). The multibody mirrors KinematicModel::steps(): multibody link
// i is step i, whose parent is the step of its parent link (or the base). Bullet places each link
// at its centre of mass with principal axes, so every joint frame is re-expressed between those
// frames (offset_in_parent: the joint frame in the parent's centre-of-mass frame; link_in_com: the
// child's link frame in its own). tests/sim/physics_arm_test.cpp checks the result against
// decant's forward kinematics.

#include "decant/sim/physics_arm.hpp"

#include "physics_bullet.hpp"

#include "decant/collision/collision_limits.hpp"
#include "decant/core/error.hpp"
#include "decant/kinematics/kinematic_data.hpp"
#include "decant/kinematics/trajectory_limits.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace decant {

namespace {

/// A link's mass, centre-of-mass frame (principal axes) in its link frame and principal moments.
struct LinkMass {
  double mass = 0.0;
  Pose com = Pose::Identity();
  Vec3 moments = Vec3::Zero();
};

/// From the URDF's <inertial>, else the defaults of the header comment.
LinkMass linkMass(const LinkModel& link, const PhysicsArmOptions& options) {
  LinkMass out;
  if (link.inertial) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(link.inertial->inertia);
    Eigen::Matrix3d axes = eigen.eigenvectors();
    if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
    out.mass = link.inertial->mass;
    out.com = link.inertial->origin;
    out.com.linear() = out.com.linear() * axes;
    out.moments = eigen.eigenvalues().cwiseMax(0.0);
  } else if (!link.collision.empty()) {
    double volume = 0.0;
    for (const CollisionShape& s : link.collision) volume += s.shape.volume();
    const Eigen::AlignedBox3d box = boundingBox(link.collision);
    const Vec3 size = box.sizes();
    out.mass = std::max(options.min_link_mass, options.default_density * volume);
    out.com = Pose(Eigen::Translation3d(box.center()));
    out.moments = out.mass / 12.0 *
                  Vec3(size.y() * size.y() + size.z() * size.z(), size.x() * size.x() + size.z() * size.z(),
                       size.x() * size.x() + size.y() * size.y());
  } else {
    out.mass = options.min_link_mass;
    out.moments = Vec3::Constant(0.4 * out.mass * 1e-4);  // a solid sphere of 1 cm radius
  }
  // Featherstone needs positive moments: a URDF's zero moment (a point mass) is lifted to a
  // millionth of the largest, or of a 1 cm sphere's.
  const double floor = std::max(1e-6 * out.moments.maxCoeff(), 0.4 * out.mass * 1e-4 * 1e-2);
  out.moments = out.moments.cwiseMax(floor);
  return out;
}

btQuaternion toBulletQuaternion(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q(rotation);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

/// One movable multibody link and how its reference is made.
struct Drive {
  int link = -1;                 ///< Multibody link (= kinematic step).
  JointSource source = JointSource::Fixed;
  int index = -1;                ///< Arm variable, or the leader's drive (Mimic).
  double multiplier = 1.0;
  double offset = 0.0;
  double max_effort = 0.0;
  double max_velocity = 0.0;
  bool gripper = false;          ///< Its value derives from the gripper opening.
  std::string joint;             ///< URDF name.
  std::unique_ptr<btMultiBodyJointMotor> motor;
  double reference = 0.0, reference_velocity = 0.0;  ///< Of the last step.
};

}  // namespace

struct PhysicsArm::Impl {
  PhysicsWorld* world = nullptr;
  std::shared_ptr<const KinematicModel> model;
  PhysicsArmOptions options;
  std::unique_ptr<btMultiBody> body;
  std::vector<Drive> drives;
  std::vector<int> arm_drive;      ///< Arm variable -> drive.
  int gripper_drive = -1;          ///< The driving finger joint's drive, or -1.
  std::vector<int> link_body;      ///< RobotModel link -> world body id, or -1.
  std::vector<int> step_of_link;   ///< RobotModel link -> kinematic step (multibody link), -1 for the base.
  std::vector<LinkMass> masses;    ///< Per kinematic step.
  std::vector<std::vector<int>> below;  ///< Per kinematic step: it and the steps below it.
  Eigen::VectorXd q_ref, qd_ref;
  double opening_target = 0.0, opening_ref = 0.0, gripper_speed = 0.05, gripper_force = 0.0;
  mutable KinematicData data;
  btAlignedObjectArray<btQuaternion> scratch_rotation;
  btAlignedObjectArray<btVector3> scratch_origin;

  explicit Impl(const KinematicModel& m) : data(m) {}

  double jointValue(int link) const { return body->getJointPos(link); }

  /// The reference of drive d for this step (arm references set; leaders come first).
  void reference(Drive& d, double dt) {
    switch (d.source) {
      case JointSource::Arm:
        d.reference = q_ref[d.index];
        d.reference_velocity = qd_ref[d.index];
        break;
      case JointSource::Gripper:
        d.reference = d.multiplier * opening_ref;
        d.reference_velocity = 0.0;
        break;
      case JointSource::Mimic: {
        const Drive& leader = drives[static_cast<std::size_t>(d.index)];
        d.reference = d.multiplier * leader.reference + d.offset;
        d.reference_velocity = d.multiplier * leader.reference_velocity;
        break;
      }
      default:
        d.reference = d.offset;
        d.reference_velocity = 0.0;
    }
    const double q = jointValue(d.link);
    const double v = std::clamp(d.reference_velocity + options.position_gain * (d.reference - q), -d.max_velocity,
                                d.max_velocity);
    d.motor->setPositionTarget(d.reference, 0.0);
    d.motor->setVelocityTarget(v, 1.0);
    const double effort = d.gripper ? std::min(d.max_effort, gripper_force) : d.max_effort;
    d.motor->setMaxAppliedImpulse(effort * dt);
  }

  /// RobotModel::counterbalanced: each movable joint gets the torque that carries the links below
  /// it against gravity, outside its motor (computed from the simulated joints by decant's FK).
  void counterbalance() {
    const std::vector<KinematicStep>& steps = model->steps();
    forwardKinematics(*model, data, armPositions(), openingNow());
    const Pose base = fromBulletTransform(body->getBaseWorldTransform());
    const Vec3 gravity(0.0, 0.0, -world->options().gravity);
    for (const Drive& d : drives) {
      const KinematicStep& s = steps[static_cast<std::size_t>(d.link)];
      const Pose joint = base * data.link_poses[static_cast<std::size_t>(s.link)];
      const Vec3 axis = joint.linear() * s.axis;
      double load = 0.0;
      for (int k : below[static_cast<std::size_t>(d.link)]) {
        const LinkMass& lm = masses[static_cast<std::size_t>(k)];
        const Vec3 com = base * data.link_poses[static_cast<std::size_t>(steps[static_cast<std::size_t>(k)].link)] *
                         lm.com.translation();
        const Vec3 force = lm.mass * gravity;
        load += s.type == JointType::Prismatic ? axis.dot(force) : axis.dot((com - joint.translation()).cross(force));
      }
      body->addJointTorque(d.link, -load);
    }
  }

  void step() {
    const double dt = world->options().time_step;
    if (model->robot().counterbalanced) counterbalance();
    if (gripper_drive >= 0) {  // the finger reference ramps at the gripper's speed
      const double max_move = gripper_speed * dt;
      opening_ref += std::clamp(opening_target - opening_ref, -max_move, max_move);
    }
    for (Drive& d : drives)  // leaders first: a mimic joint reads its leader's reference
      if (d.source != JointSource::Mimic) reference(d, dt);
    for (Drive& d : drives)
      if (d.source == JointSource::Mimic) reference(d, dt);
    world->step();
  }

  double effort(const Drive& d) const {
    return d.motor->getAppliedImpulse(0) / world->options().time_step;
  }

  double openingNow() const {
    if (gripper_drive < 0) return 0.0;
    const Drive& d = drives[static_cast<std::size_t>(gripper_drive)];
    return jointValue(d.link) / d.multiplier;
  }

  Eigen::VectorXd armPositions() const {
    Eigen::VectorXd q(model->dof());
    for (int j = 0; j < model->dof(); ++j) q[j] = jointValue(drives[static_cast<std::size_t>(arm_drive[static_cast<std::size_t>(j)])].link);
    return q;
  }
};

PhysicsArm::PhysicsArm(PhysicsWorld& world, std::shared_ptr<const KinematicModel> model, const Pose& base_pose,
                       const Eigen::VectorXd& joints, double gripper_opening, PhysicsArmOptions options) {
  require(model != nullptr, "model", "must not be null");
  model->requireConfiguration(joints, "joints");
  requireCollidablePose(base_pose, "base_pose");
  requireFinite(gripper_opening, "gripper_opening");
  requirePositive(options.position_gain, "options.position_gain");
  requirePositive(options.default_density, "options.default_density");
  requirePositive(options.min_link_mass, "options.min_link_mass");
  requirePositive(options.default_effort, "options.default_effort");
  requirePositive(options.default_velocity, "options.default_velocity");
  requirePositive(options.max_tracking_error, "options.max_tracking_error");
  const RobotModel& robot = model->robot();
  for (const LinkModel& link : robot.links)
    require(world.findBody(link.name) < 0, "model", "link '" + link.name + "' is already a body of the physics world");

  impl_ = std::make_unique<Impl>(*model);
  Impl& m = *impl_;
  m.world = &world;
  m.model = model;
  m.options = options;
  const std::vector<KinematicStep>& steps = model->steps();
  const int n = static_cast<int>(steps.size());
  m.step_of_link.assign(robot.links.size(), -1);
  for (int i = 0; i < n; ++i) m.step_of_link[static_cast<std::size_t>(steps[static_cast<std::size_t>(i)].link)] = i;

  // Masses; the base's frame is its link frame (a fixed base's inertia plays no part).
  std::vector<LinkMass>& masses = m.masses;
  for (const KinematicStep& s : steps) masses.push_back(linkMass(robot.links[static_cast<std::size_t>(s.link)], options));
  m.below.assign(static_cast<std::size_t>(n), {});
  for (int i = n - 1; i >= 0; --i) {  // children come after parents: gather bottom-up
    m.below[static_cast<std::size_t>(i)].push_back(i);
    const int parent = steps[static_cast<std::size_t>(i)].parent;
    const int parent_step = parent < 0 ? -1 : m.step_of_link[static_cast<std::size_t>(parent)];
    if (parent_step >= 0)
      m.below[static_cast<std::size_t>(parent_step)].insert(m.below[static_cast<std::size_t>(parent_step)].end(),
                                                           m.below[static_cast<std::size_t>(i)].begin(),
                                                           m.below[static_cast<std::size_t>(i)].end());
  }
  const LinkMass base_mass = linkMass(robot.links[static_cast<std::size_t>(model->baseLink())], options);
  m.body = std::make_unique<btMultiBody>(n, base_mass.mass, toBulletVector(base_mass.moments), /*fixedBase=*/true,
                                         /*canSleep=*/false);
  m.body->setBaseWorldTransform(toBulletTransform(base_pose));
  m.body->setHasSelfCollision(false);
  m.body->setLinearDamping(0.0);
  m.body->setAngularDamping(0.0);
  m.body->setUseGyroTerm(true);

  const double opening = model->clampOpening(gripper_opening);
  m.opening_target = m.opening_ref = opening;
  std::vector<int> drive_of_step(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const KinematicStep& s = steps[static_cast<std::size_t>(i)];
    const int parent_step = s.parent < 0 ? -1 : m.step_of_link[static_cast<std::size_t>(s.parent)];
    const Pose parent_com = parent_step < 0 ? Pose::Identity() : masses[static_cast<std::size_t>(parent_step)].com;
    const LinkMass& lm = masses[static_cast<std::size_t>(i)];
    const Pose offset_in_parent = parent_com.inverse() * s.origin;  // joint frame in the parent's COM frame
    const Pose link_in_com = lm.com.inverse();                       // this link's frame in its COM frame
    const btQuaternion parent_to_this =
        toBulletQuaternion(link_in_com.linear() * offset_in_parent.linear().transpose());
    const btVector3 pivot_in_parent = toBulletVector(offset_in_parent.translation());
    const btVector3 pivot_to_com = toBulletVector(-link_in_com.translation());
    const btVector3 axis = toBulletVector(link_in_com.linear() * s.axis);
    switch (s.type) {
      case JointType::Revolute:
      case JointType::Continuous:
        m.body->setupRevolute(i, lm.mass, toBulletVector(lm.moments), parent_step, parent_to_this, axis,
                              pivot_in_parent, pivot_to_com, true);
        break;
      case JointType::Prismatic:
        m.body->setupPrismatic(i, lm.mass, toBulletVector(lm.moments), parent_step, parent_to_this, axis,
                               pivot_in_parent, pivot_to_com, true);
        break;
      case JointType::Fixed:
        m.body->setupFixed(i, lm.mass, toBulletVector(lm.moments), parent_step, parent_to_this, pivot_in_parent,
                           pivot_to_com, true);
        break;
    }
    if (s.type == JointType::Fixed) continue;
    const LinkModel& link = robot.links[static_cast<std::size_t>(s.link)];
    const JointModel& joint = robot.joints[static_cast<std::size_t>(link.parent_joint)];
    Drive d;
    d.link = i;
    d.source = s.source;
    d.index = s.index;  // a step index for Mimic, resolved to its drive below
    d.multiplier = s.multiplier;
    d.offset = s.offset;
    d.max_effort = joint.max_effort > 0.0 ? joint.max_effort : options.default_effort;
    d.max_velocity = joint.max_velocity > 0.0 ? joint.max_velocity : options.default_velocity;
    d.joint = joint.name;
    drive_of_step[static_cast<std::size_t>(i)] = static_cast<int>(m.drives.size());
    m.drives.push_back(std::move(d));
  }
  m.arm_drive.assign(static_cast<std::size_t>(model->dof()), -1);
  for (std::size_t k = 0; k < m.drives.size(); ++k) {
    Drive& d = m.drives[k];
    if (d.source == JointSource::Arm) m.arm_drive[static_cast<std::size_t>(d.index)] = static_cast<int>(k);
    if (d.source == JointSource::Gripper) {
      d.gripper = true;
      m.gripper_drive = static_cast<int>(k);
    }
    if (d.source == JointSource::Mimic) {
      d.index = drive_of_step[static_cast<std::size_t>(d.index)];
      require(d.index >= 0, "model", "joint '" + d.joint + "' mimics a joint that is not driven");
    }
  }
  for (Drive& d : m.drives)
    if (d.source == JointSource::Mimic) d.gripper = m.drives[static_cast<std::size_t>(d.index)].gripper;
  m.body->finalizeMultiDof();

  // Initial joint values, at rest.
  m.q_ref = joints;
  m.qd_ref = Eigen::VectorXd::Zero(model->dof());
  const auto initialValue = [&](const Drive& d) {
    if (d.source == JointSource::Arm) return joints[d.index];
    if (d.source == JointSource::Gripper) return d.multiplier * opening;
    return d.offset;
  };
  for (Drive& d : m.drives) {
    const double value = d.source == JointSource::Mimic
                             ? d.multiplier * initialValue(m.drives[static_cast<std::size_t>(d.index)]) + d.offset
                             : initialValue(d);
    m.body->setJointPos(d.link, value);
    m.body->setJointVel(d.link, 0.0);
  }

  PhysicsWorld::Impl& w = world.impl();
  w.world->addMultiBody(m.body.get());
  m.link_body.assign(robot.links.size(), -1);
  const auto addCollider = [&](int robot_link, int mb_link, const Pose& com) {
    const LinkModel& link = robot.links[static_cast<std::size_t>(robot_link)];
    if (link.collision.empty()) return;
    std::vector<CollisionShape> in_com = link.collision;
    for (CollisionShape& s : in_com) s.origin = com.inverse() * s.origin;
    PhysicsBody pb;
    pb.name = link.name;
    pb.kind = PhysicsBodyKind::Link;
    pb.shape = w.makeCompound(in_com, pb);
    auto collider = std::make_unique<btMultiBodyLinkCollider>(m.body.get(), mb_link);
    collider->setCollisionShape(pb.shape.get());
    applySurface(*collider, options.surface);
    pb.frame_in_object = com.inverse();
    pb.object = collider.get();
    w.world->addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
    if (mb_link < 0) m.body->setBaseCollider(collider.get());
    else m.body->getLink(mb_link).m_collider = collider.get();
    pb.owned_object = std::move(collider);
    m.link_body[static_cast<std::size_t>(robot_link)] = w.registerBody(std::move(pb));
  };
  addCollider(model->baseLink(), -1, Pose::Identity());
  for (int i = 0; i < n; ++i)
    addCollider(steps[static_cast<std::size_t>(i)].link, i, masses[static_cast<std::size_t>(i)].com);
  m.body->forwardKinematics(m.scratch_rotation, m.scratch_origin);
  m.body->updateCollisionObjectWorldTransforms(m.scratch_rotation, m.scratch_origin);

  for (Drive& d : m.drives) {
    d.motor = std::make_unique<btMultiBodyJointMotor>(m.body.get(), d.link, 0.0, d.max_effort * world.options().time_step);
    w.world->addMultiBodyConstraint(d.motor.get());
  }
  m.gripper_force = m.gripper_drive >= 0 ? m.drives[static_cast<std::size_t>(m.gripper_drive)].max_effort : 0.0;
}

PhysicsArm::~PhysicsArm() {
  if (!impl_) return;
  PhysicsWorld::Impl& w = impl_->world->impl();
  for (Drive& d : impl_->drives) w.world->removeMultiBodyConstraint(d.motor.get());
  for (int id : impl_->link_body) {
    if (id < 0) continue;
    PhysicsBody& b = w.body(id);
    if (b.active) w.world->removeCollisionObject(b.object);
    b.active = false;
  }
  w.world->removeMultiBody(impl_->body.get());
}

int PhysicsArm::dof() const { return impl_->model->dof(); }

Eigen::VectorXd PhysicsArm::jointPositions() const { return impl_->armPositions(); }

Eigen::VectorXd PhysicsArm::jointVelocities() const {
  Eigen::VectorXd v(dof());
  for (int j = 0; j < dof(); ++j)
    v[j] = impl_->body->getJointVel(impl_->drives[static_cast<std::size_t>(impl_->arm_drive[static_cast<std::size_t>(j)])].link);
  return v;
}

Eigen::VectorXd PhysicsArm::jointEfforts() const {
  Eigen::VectorXd e(dof());
  for (int j = 0; j < dof(); ++j) e[j] = impl_->effort(impl_->drives[static_cast<std::size_t>(impl_->arm_drive[static_cast<std::size_t>(j)])]);
  return e;
}

Eigen::VectorXd PhysicsArm::effortLimits() const {
  Eigen::VectorXd e(dof());
  for (int j = 0; j < dof(); ++j) e[j] = impl_->drives[static_cast<std::size_t>(impl_->arm_drive[static_cast<std::size_t>(j)])].max_effort;
  return e;
}

Eigen::VectorXd PhysicsArm::velocityLimits() const {
  Eigen::VectorXd v(dof());
  for (int j = 0; j < dof(); ++j)
    v[j] = impl_->drives[static_cast<std::size_t>(impl_->arm_drive[static_cast<std::size_t>(j)])].max_velocity;
  return v;
}

double PhysicsArm::gripperOpening() const { return impl_->openingNow(); }

double PhysicsArm::gripperForce() const {
  if (impl_->gripper_drive < 0) return 0.0;
  return std::abs(impl_->effort(impl_->drives[static_cast<std::size_t>(impl_->gripper_drive)]));
}

void PhysicsArm::setArmReference(const Eigen::VectorXd& position, const Eigen::VectorXd& velocity) {
  impl_->model->requireConfiguration(position, "position");
  impl_->model->requireConfiguration(velocity, "velocity");
  impl_->q_ref = position;
  impl_->qd_ref = velocity;
}

void PhysicsArm::setGripperReference(double opening, double speed, double max_force) {
  requireFinite(opening, "opening");
  requirePositive(speed, "speed");
  requirePositive(max_force, "max_force");
  impl_->opening_target = impl_->model->clampOpening(opening);
  impl_->gripper_speed = speed;
  impl_->gripper_force = max_force;
}

void PhysicsArm::step() { impl_->step(); }

void PhysicsArm::hold() {
  impl_->q_ref = impl_->armPositions();
  impl_->qd_ref = Eigen::VectorXd::Zero(dof());
}

TrackingResult PhysicsArm::track(const JointTrajectory& trajectory, double settle,
                                 const std::function<std::string()>& monitor) {
  Impl& m = *impl_;
  trajectory.requireValid(dof(), "trajectory");
  requireNonNegative(settle, "settle");
  TrackingResult result;
  const auto fail = [&](const std::string& joint, const std::string& reason) {
    result.ok = false;
    result.joint = joint;
    result.reason = reason;
    return result;
  };
  if (const auto violation = findVelocityLimitViolation(*m.model, trajectory)) return fail(violation->joint, violation->message());
  if ((trajectory.positions.front() - m.armPositions()).cwiseAbs().maxCoeff() > 1e-3)
    return fail("", "trajectory does not start at the current state");

  const double dt = m.world->options().time_step;
  const double t0 = trajectory.times.front(), t_end = trajectory.times.back();
  const long motion_steps = static_cast<long>(std::ceil((t_end - t0) / dt - 1e-9));
  const long settle_steps = static_cast<long>(std::ceil(settle / dt - 1e-9));
  const double start_time = m.world->time();
  const bool openings = !trajectory.gripper_openings.empty() && m.gripper_drive >= 0;
  for (long k = 0; k < motion_steps + settle_steps; ++k) {
    const double t = std::min(t0 + static_cast<double>(k + 1) * dt, t_end);
    const double t_before = std::min(t0 + static_cast<double>(k) * dt, t_end);
    const Eigen::VectorXd q = trajectory.positionAt(t);
    const Eigen::VectorXd qd = t > t_before ? Eigen::VectorXd((q - trajectory.positionAt(t_before)) / dt)
                                            : Eigen::VectorXd::Zero(dof());
    m.q_ref = q;
    m.qd_ref = qd;
    if (openings) {
      m.opening_target = m.model->clampOpening(trajectory.openingAt(t, m.opening_target));
      m.opening_ref = m.opening_target;
    }
    m.step();
    if (monitor) {
      if (std::string why = monitor(); !why.empty()) {
        hold();
        result.seconds = m.world->time() - start_time;
        return fail("", why);
      }
    }
    const Eigen::VectorXd error = (q - m.armPositions()).cwiseAbs();
    result.max_tracking_error = std::max(result.max_tracking_error, error.maxCoeff());
    result.final_error = error.maxCoeff();
    for (int j = 0; j < dof(); ++j) {
      const Drive& d = m.drives[static_cast<std::size_t>(m.arm_drive[static_cast<std::size_t>(j)])];
      const double effort = m.effort(d);
      if (error[j] > m.options.max_tracking_error && std::abs(effort) >= 0.999 * d.max_effort) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "cannot follow: it lags its reference by %.3g at t = %.3f s with its effort at the limit %.4g",
                      error[j], t - t0, d.max_effort);
        result.seconds = m.world->time() - start_time;
        hold();
        return fail(d.joint, "joint '" + d.joint + "' " + text);
      }
    }
  }
  result.seconds = m.world->time() - start_time;
  return result;
}

int PhysicsArm::linkBody(const std::string& link) const {
  return impl_->link_body[static_cast<std::size_t>(impl_->model->robot().linkIndex(link))];
}

Pose PhysicsArm::linkPose(const std::string& link) const {
  const int index = impl_->model->robot().linkIndex(link);
  forwardKinematics(*impl_->model, impl_->data, impl_->armPositions(), impl_->openingNow());
  return fromBulletTransform(impl_->body->getBaseWorldTransform()) * impl_->data.link_poses[static_cast<std::size_t>(index)];
}

Pose PhysicsArm::toolPose() const { return linkPose(impl_->model->robot().tip_link); }

const KinematicModel& PhysicsArm::model() const { return *impl_->model; }

const PhysicsArmOptions& PhysicsArm::options() const { return impl_->options; }

}  // namespace decant
