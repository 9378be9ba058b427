// The physics world (physics_world.hpp): a btMultiBodyDynamicsWorld with the sequential-impulse
// multibody solver, a sweep-and-prune broadphase on tight boxes (PaddedDynamicsWorld) and the
// default collision configuration, stepped at a fixed step. Every body's collision object
// carries its id as user index, so contacts map back to names without a search.

#include "physics_bullet.hpp"

#include "decant/collision/collision_limits.hpp"
#include "decant/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace decant {

btTransform toBulletTransform(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  const Vec3& t = pose.translation();
  return btTransform(btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                     btVector3(t.x(), t.y(), t.z()));
}

Pose fromBulletTransform(const btTransform& transform) {
  Pose pose = Pose::Identity();
  const btMatrix3x3& r = transform.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pose.linear()(i, j) = r[i][j];
  pose.translation() = fromBulletVector(transform.getOrigin());
  return pose;
}

std::unique_ptr<btConvexShape> makeDynamicsShape(const Shape& shape, double margin) {
  const auto flat = [margin](double smallest_half) { return std::min(margin, 0.1 * smallest_half); };
  switch (shape.type) {
    case Shape::Type::Box: {
      const Vec3 half = 0.5 * shape.size;
      auto box = std::make_unique<btBoxShape>(btVector3(half.x(), half.y(), half.z()));
      box->setMargin(flat(half.minCoeff()));  // btBoxShape keeps its outer extents
      return box;
    }
    case Shape::Type::Sphere: return std::make_unique<btSphereShape>(shape.radius());
    case Shape::Type::Capsule: return std::make_unique<btCapsuleShapeZ>(shape.radius(), shape.length());
    case Shape::Type::Cylinder: {
      const double half_length = 0.5 * shape.length();
      auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(shape.radius(), shape.radius(), half_length));
      cylinder->setMargin(flat(std::min(shape.radius(), half_length)));
      return cylinder;
    }
  }
  throw InvalidArgument("shape", "unknown shape type");
}

void applySurface(btCollisionObject& object, const SurfaceProperties& surface) {
  object.setFriction(surface.friction);
  object.setRollingFriction(surface.rolling_friction);
  object.setSpinningFriction(surface.spinning_friction);
  object.setRestitution(surface.restitution);
}

void requireFreeBodyName(const PhysicsWorld::Impl& impl, const std::string& name) {
  require(!name.empty(), "name", "must not be empty");
  require(!impl.by_name.count(name), "name", "'" + name + "' is already a body of the physics world");
  require(impl.bodies.size() < kMaxPhysicsBodies, "name",
          "the physics world is full (" + std::to_string(kMaxPhysicsBodies) + " bodies)");
}

namespace {

/// Half the side of the broadphase's world box [m] (a robot cell is a few metres; objects beyond
/// still collide, their boxes clamped).
constexpr double kBroadphaseHalfExtent = 1000.0;
/// Broadphase handles (bodies and robot links) a world holds.
constexpr unsigned kMaxBroadphaseHandles = 1u << 16;

/// The dynamics world with tight broadphase boxes. Bullet pads every object's box by its global
/// gContactBreakingThreshold (2 cm) and the dynamic-AABB tree fattens moving boxes by a further
/// 5 cm (gDbvtMargin), which pairs every 3 mm particle in a cup with every other one (180 000
/// pairs and manifolds for 600 particles). Here boxes are padded by options.pair_padding only and
/// the sweep-and-prune broadphase pairs exactly the overlapping boxes.
class PaddedDynamicsWorld final : public btMultiBodyDynamicsWorld {
public:
  PaddedDynamicsWorld(btDispatcher* dispatcher, btBroadphaseInterface* broadphase, btMultiBodyConstraintSolver* solver,
                      btCollisionConfiguration* configuration, double padding)
      : btMultiBodyDynamicsWorld(dispatcher, broadphase, solver, configuration), padding_(padding) {}

  void updateAabbs() override {
    const btVector3 pad(padding_, padding_, padding_);
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* object = m_collisionObjects[i];
      if (!m_forceUpdateAllAabbs && !object->isActive()) continue;
      btVector3 lo, hi;
      object->getCollisionShape()->getAabb(object->getWorldTransform(), lo, hi);
      if (getDispatchInfo().m_useContinuous && object->getInternalType() == btCollisionObject::CO_RIGID_BODY &&
          !object->isStaticOrKinematicObject()) {
        btVector3 lo2, hi2;  // the swept box of this step, as Bullet's own update
        object->getCollisionShape()->getAabb(object->getInterpolationWorldTransform(), lo2, hi2);
        lo.setMin(lo2);
        hi.setMax(hi2);
      }
      m_broadphasePairCache->setAabb(object->getBroadphaseHandle(), lo - pad, hi + pad, m_dispatcher1);
    }
  }

private:
  double padding_;
};

void requireSurface(const SurfaceProperties& s) {
  requireNonNegative(s.friction, "surface.friction");
  requireNonNegative(s.rolling_friction, "surface.rolling_friction");
  requireNonNegative(s.spinning_friction, "surface.spinning_friction");
  require(std::isfinite(s.restitution) && s.restitution >= 0.0 && s.restitution <= 1.0, "surface.restitution",
          "must lie in [0, 1]");
}

void requireShapes(const std::vector<CollisionShape>& shapes, const std::string& name) {
  require(!shapes.empty(), "shapes", "body '" + name + "' has no shapes");
  for (const CollisionShape& s : shapes) requireCollidableShape(s, "body '" + name + "'", "shapes");
}

/// A body of `kind` with the compound of `shapes`, its arguments checked (addStaticBody's errors).
PhysicsBody checkedCompoundBody(const PhysicsWorld::Impl& impl, const std::string& name,
                                const std::vector<CollisionShape>& shapes, const Pose& pose,
                                const SurfaceProperties& surface, PhysicsBodyKind kind) {
  requireFreeBodyName(impl, name);
  requireShapes(shapes, name);
  requireCollidablePose(pose, "pose");
  requireSurface(surface);
  PhysicsBody body;
  body.name = name;
  body.kind = kind;
  body.shape = impl.makeCompound(shapes, body);
  return body;
}

}  // namespace

std::unique_ptr<btCompoundShape> PhysicsWorld::Impl::makeCompound(const std::vector<CollisionShape>& shapes,
                                                                  PhysicsBody& body) const {
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/shapes.size() > 8);
  for (const CollisionShape& s : shapes) {
    body.children.push_back(makeDynamicsShape(s.shape, options.contact_margin));
    compound->addChildShape(toBulletTransform(s.origin), body.children.back().get());
  }
  return compound;
}

int PhysicsWorld::Impl::registerBody(PhysicsBody body) {
  requireFreeBodyName(*this, body.name);
  const int id = static_cast<int>(bodies.size());
  body.object->setUserIndex(id);
  by_name.emplace(body.name, id);
  bodies.push_back(std::move(body));
  return id;
}

PhysicsBody& PhysicsWorld::Impl::body(int id) {
  require(id >= 0 && id < static_cast<int>(bodies.size()), "body",
          "id " + std::to_string(id) + " is not a body of the physics world (" + std::to_string(bodies.size()) +
              " bodies)");
  return bodies[static_cast<std::size_t>(id)];
}

const PhysicsBody& PhysicsWorld::Impl::body(int id) const { return const_cast<Impl*>(this)->body(id); }

int PhysicsWorld::Impl::bodyOf(const btCollisionObject* object) { return object ? object->getUserIndex() : -1; }

PhysicsWorld::PhysicsWorld(const PhysicsWorldOptions& options) : impl_(std::make_unique<Impl>()) {
  require(std::isfinite(options.time_step) && options.time_step > 0.0 && options.time_step <= 0.05,
          "options.time_step", "must lie in (0, 0.05] s");
  require(options.solver_iterations >= 1, "options.solver_iterations", "must be at least 1");
  requireNonNegative(options.gravity, "options.gravity");
  require(std::isfinite(options.contact_margin) && options.contact_margin >= 0.0 && options.contact_margin <= 0.01,
          "options.contact_margin", "must lie in [0, 0.01] m");
  require(std::isfinite(options.pair_padding) && options.pair_padding >= 0.0 && options.pair_padding <= 0.1,
          "options.pair_padding", "must lie in [0, 0.1] m");
  Impl& m = *impl_;
  m.options = options;
  m.configuration = std::make_unique<btDefaultCollisionConfiguration>();
  m.dispatcher = std::make_unique<btCollisionDispatcher>(m.configuration.get());
  const btVector3 extent(kBroadphaseHalfExtent, kBroadphaseHalfExtent, kBroadphaseHalfExtent);
  m.broadphase = std::make_unique<bt32BitAxisSweep3>(-extent, extent, kMaxBroadphaseHandles, nullptr,
                                                     /*disableRaycastAccelerator=*/true);
  m.solver = std::make_unique<btMultiBodyConstraintSolver>();
  m.world = std::make_unique<PaddedDynamicsWorld>(m.dispatcher.get(), m.broadphase.get(), m.solver.get(),
                                                  m.configuration.get(), options.pair_padding);
  m.world->setGravity(btVector3(0, 0, -options.gravity));
  btContactSolverInfo& info = m.world->getSolverInfo();
  info.m_numIterations = options.solver_iterations;
  info.m_splitImpulse = 1;  // penetration recovery without adding energy (the solver order stays fixed)
}

PhysicsWorld::~PhysicsWorld() {
  if (!impl_) return;
  // Objects leave the world before they are destroyed; multibodies (PhysicsArm) remove theirs.
  for (PhysicsBody& b : impl_->bodies) {
    if (!b.owned_object || !b.active) continue;
    if (auto* rigid = btRigidBody::upcast(b.owned_object.get())) impl_->world->removeRigidBody(rigid);
    else impl_->world->removeCollisionObject(b.owned_object.get());
  }
}

int PhysicsWorld::addStaticBody(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                                const SurfaceProperties& surface) {
  PhysicsBody body = checkedCompoundBody(*impl_, name, shapes, pose, surface, PhysicsBodyKind::Static);
  body.owned_object = std::make_unique<btCollisionObject>();
  body.owned_object->setCollisionShape(body.shape.get());
  body.owned_object->setWorldTransform(toBulletTransform(pose));
  applySurface(*body.owned_object, surface);
  body.object = body.owned_object.get();
  impl_->world->addCollisionObject(body.object, btBroadphaseProxy::StaticFilter,
                                   btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  return impl_->registerBody(std::move(body));
}

int PhysicsWorld::addRigidBody(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                               double mass, const SurfaceProperties& surface) {
  requireFreeBodyName(*impl_, name);
  requireShapes(shapes, name);
  requireCollidablePose(pose, "pose");
  requirePositive(mass, "mass");
  requireSurface(surface);
  PhysicsBody body;
  body.name = name;
  body.kind = PhysicsBodyKind::Rigid;
  body.mass = mass;

  // A single sphere centred at the frame (a particle): the bare sphere, its centre the centre of mass.
  if (shapes.size() == 1 && shapes.front().shape.type == Shape::Type::Sphere &&
      shapes.front().origin.matrix() == Pose::Identity().matrix()) {
    auto sphere = std::make_unique<btSphereShape>(shapes.front().shape.radius());
    btVector3 inertia;
    sphere->calculateLocalInertia(mass, inertia);
    body.motion = std::make_unique<btDefaultMotionState>(toBulletTransform(pose));
    btRigidBody::btRigidBodyConstructionInfo info(mass, body.motion.get(), sphere.get(), inertia);
    info.m_friction = surface.friction;
    info.m_rollingFriction = surface.rolling_friction;
    info.m_spinningFriction = surface.spinning_friction;
    info.m_restitution = surface.restitution;
    auto rigid = std::make_unique<btRigidBody>(info);
    rigid->setActivationState(DISABLE_DEACTIVATION);
    body.shape = std::move(sphere);
    body.object = rigid.get();
    body.owned_object = std::move(rigid);
    impl_->world->addRigidBody(btRigidBody::upcast(body.object));
    return impl_->registerBody(std::move(body));
  }

  // Centre of mass and principal axes from the shapes' volumes; the compound is rebuilt about them.
  std::vector<double> volumes;
  double total = 0.0;
  for (const CollisionShape& s : shapes) total += volumes.emplace_back(s.shape.volume());
  std::vector<btScalar> masses;
  for (double v : volumes) masses.push_back(total > 0.0 ? mass * v / total : mass / static_cast<double>(shapes.size()));
  std::unique_ptr<btCompoundShape> draft = impl_->makeCompound(shapes, body);
  btTransform principal;
  btVector3 inertia;
  draft->calculatePrincipalAxisTransform(masses.data(), principal, inertia);
  auto compound = std::make_unique<btCompoundShape>(shapes.size() > 8);
  for (int i = 0; i < draft->getNumChildShapes(); ++i)
    compound->addChildShape(principal.inverse() * draft->getChildTransform(i), draft->getChildShape(i));
  draft.reset();
  body.frame_in_object = fromBulletTransform(principal.inverse());
  // A thin shell's principal inertia can come out tiny about one axis; keep it at least that of a
  // solid sphere of the body's mass and its smallest bounding radius / 10, so the solver stays stable.
  const btScalar floor_inertia = 0.4 * mass * std::pow(0.1 * boundingBox(shapes).sizes().minCoeff() / 2.0, 2.0);
  inertia.setMax(btVector3(floor_inertia, floor_inertia, floor_inertia));

  body.motion = std::make_unique<btDefaultMotionState>(toBulletTransform(pose) * principal);
  btRigidBody::btRigidBodyConstructionInfo info(mass, body.motion.get(), compound.get(), inertia);
  info.m_friction = surface.friction;
  info.m_rollingFriction = surface.rolling_friction;
  info.m_spinningFriction = surface.spinning_friction;
  info.m_restitution = surface.restitution;
  auto rigid = std::make_unique<btRigidBody>(info);
  rigid->setActivationState(DISABLE_DEACTIVATION);  // a sleeping body would miss a gripper's push
  body.shape = std::move(compound);
  body.object = rigid.get();
  body.owned_object = std::move(rigid);
  impl_->world->addRigidBody(btRigidBody::upcast(body.object));
  return impl_->registerBody(std::move(body));
}

int PhysicsWorld::addKinematicBody(const std::string& name, const std::vector<CollisionShape>& shapes,
                                   const Pose& pose, const SurfaceProperties& surface) {
  PhysicsBody body = checkedCompoundBody(*impl_, name, shapes, pose, surface, PhysicsBodyKind::Kinematic);
  // Mass 0 and no motion state: Bullet takes the velocity of each step from the transform
  // moveKinematicBody set against the last one (btRigidBody::saveKinematicState).
  btRigidBody::btRigidBodyConstructionInfo info(0.0, nullptr, body.shape.get(), btVector3(0, 0, 0));
  info.m_startWorldTransform = toBulletTransform(pose);
  info.m_friction = surface.friction;
  info.m_rollingFriction = surface.rolling_friction;
  info.m_spinningFriction = surface.spinning_friction;
  info.m_restitution = surface.restitution;
  auto rigid = std::make_unique<btRigidBody>(info);
  rigid->setCollisionFlags(rigid->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  rigid->setActivationState(DISABLE_DEACTIVATION);
  body.object = rigid.get();
  body.owned_object = std::move(rigid);
  impl_->world->addRigidBody(btRigidBody::upcast(body.object));
  return impl_->registerBody(std::move(body));
}

void PhysicsWorld::moveKinematicBody(int body, const Pose& pose) {
  PhysicsBody& b = impl_->body(body);
  auto* rigid = btRigidBody::upcast(b.object);
  require(b.kind == PhysicsBodyKind::Kinematic && rigid, "body", "'" + b.name + "' is not a kinematic body");
  requireCollidablePose(pose, "pose");
  rigid->setWorldTransform(toBulletTransform(pose));
}

int PhysicsWorld::bodyCount() const { return static_cast<int>(impl_->bodies.size()); }

int PhysicsWorld::findBody(const std::string& name) const {
  const auto it = impl_->by_name.find(name);
  return it == impl_->by_name.end() ? -1 : it->second;
}

const std::string& PhysicsWorld::bodyName(int body) const { return impl_->body(body).name; }

PhysicsBodyKind PhysicsWorld::bodyKind(int body) const { return impl_->body(body).kind; }

Pose PhysicsWorld::bodyPose(int body) const {
  const PhysicsBody& b = impl_->body(body);
  return fromBulletTransform(b.object->getWorldTransform()) * b.frame_in_object;
}

Vec3 PhysicsWorld::linearVelocity(int body) const {
  const PhysicsBody& b = impl_->body(body);
  if (const auto* rigid = btRigidBody::upcast(b.object)) {
    const btVector3 offset = b.object->getWorldTransform().getBasis() * toBulletVector(b.frame_in_object.translation());
    return fromBulletVector(rigid->getVelocityInLocalPoint(offset));
  }
  if (const auto* link = btMultiBodyLinkCollider::upcast(b.object)) {
    const btMultiBody* mb = link->m_multiBody;
    if (link->m_link < 0) return fromBulletVector(mb->getBaseVel());
    return Vec3::Zero();  // link velocities: PhysicsArm reports joint rates
  }
  return Vec3::Zero();
}

Vec3 PhysicsWorld::angularVelocity(int body) const {
  const PhysicsBody& b = impl_->body(body);
  if (const auto* rigid = btRigidBody::upcast(b.object)) return fromBulletVector(rigid->getAngularVelocity());
  return Vec3::Zero();
}

double PhysicsWorld::mass(int body) const { return impl_->body(body).mass; }

void PhysicsWorld::setBodyPose(int body, const Pose& pose) {
  PhysicsBody& b = impl_->body(body);
  auto* rigid = btRigidBody::upcast(b.object);
  require(b.kind == PhysicsBodyKind::Rigid && rigid, "body", "'" + b.name + "' is not a rigid body");
  requireCollidablePose(pose, "pose");
  const btTransform t = toBulletTransform(pose * b.frame_in_object.inverse());
  rigid->setWorldTransform(t);
  rigid->setCenterOfMassTransform(t);
  if (b.motion) b.motion->setWorldTransform(t);
  rigid->setLinearVelocity(btVector3(0, 0, 0));
  rigid->setAngularVelocity(btVector3(0, 0, 0));
  rigid->clearForces();
  if (b.active) impl_->world->updateSingleAabb(rigid);
}

void PhysicsWorld::applyForce(int body, const Vec3& force) {
  PhysicsBody& b = impl_->body(body);
  auto* rigid = btRigidBody::upcast(b.object);
  require(b.kind == PhysicsBodyKind::Rigid && rigid, "body", "'" + b.name + "' is not a rigid body");
  require(force.allFinite(), "force", "must be finite");
  rigid->applyCentralForce(toBulletVector(force));
}

void PhysicsWorld::setDamping(int body, double linear, double angular) {
  PhysicsBody& b = impl_->body(body);
  auto* rigid = btRigidBody::upcast(b.object);
  require(b.kind == PhysicsBodyKind::Rigid && rigid, "body", "'" + b.name + "' is not a rigid body");
  require(std::isfinite(linear) && linear >= 0.0 && linear <= 1.0, "linear", "must lie in [0, 1]");
  require(std::isfinite(angular) && angular >= 0.0 && angular <= 1.0, "angular", "must lie in [0, 1]");
  rigid->setDamping(linear, angular);
}

void PhysicsWorld::removeRigidBody(int body) {
  PhysicsBody& b = impl_->body(body);
  auto* rigid = btRigidBody::upcast(b.object);
  require(b.kind == PhysicsBodyKind::Rigid && rigid, "body", "'" + b.name + "' is not a rigid body");
  if (!b.active) return;
  impl_->world->removeRigidBody(rigid);
  b.active = false;
}

bool PhysicsWorld::active(int body) const { return impl_->body(body).active; }

void PhysicsWorld::setBeforeStep(std::function<void()> hook) { impl_->before_step = std::move(hook); }

void PhysicsWorld::step() {
  if (impl_->before_step) impl_->before_step();
  const double dt = impl_->options.time_step;
  impl_->world->stepSimulation(dt, 1, dt);
  ++impl_->steps;
}

void PhysicsWorld::run(double seconds) {
  if (!(seconds > 0.0)) return;
  const long n = static_cast<long>(std::ceil(seconds / impl_->options.time_step - 1e-9));
  for (long k = 0; k < n; ++k) step();
}

double PhysicsWorld::time() const { return static_cast<double>(impl_->steps) * impl_->options.time_step; }

long PhysicsWorld::steps() const { return impl_->steps; }

std::vector<PhysicsContact> PhysicsWorld::contacts(double tolerance) const {
  std::vector<PhysicsContact> out;
  const double dt = impl_->options.time_step;
  btCollisionDispatcher& dispatcher = *impl_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const int a = Impl::bodyOf(manifold->getBody0()), b = Impl::bodyOf(manifold->getBody1());
    if (a < 0 || b < 0) continue;
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& p = manifold->getContactPoint(k);
      if (!(p.getDistance() < tolerance)) continue;
      PhysicsContact c;
      c.body_a = a;
      c.body_b = b;
      c.point = fromBulletVector(p.getPositionWorldOnB());
      c.normal = fromBulletVector(p.m_normalWorldOnB);
      c.depth = -p.getDistance();
      c.normal_force = p.getAppliedImpulse() / dt;
      out.push_back(c);
    }
  }
  return out;
}

double PhysicsWorld::contactForce(int body_a, int body_b) const {
  impl_->body(body_a);
  impl_->body(body_b);
  double sum = 0.0;
  for (const PhysicsContact& c : contacts())
    if ((c.body_a == body_a && c.body_b == body_b) || (c.body_a == body_b && c.body_b == body_a)) sum += c.normal_force;
  return sum;
}

const PhysicsWorldOptions& PhysicsWorld::options() const { return impl_->options; }

PhysicsWorld::Impl& PhysicsWorld::impl() { return *impl_; }

const PhysicsWorld::Impl& PhysicsWorld::impl() const { return *impl_; }

}  // namespace decant
