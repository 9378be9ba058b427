// The Bullet validation world (REFERENCE §6, "Bullet as a collision-only world"). One
// btCollisionObject per model shape, so every contact names its body and shape. Bullet's
// broadphase (btDbvtBroadphase) finds candidate pairs; the narrow phase runs here over the pair
// cache, so the allowed-collision matrix and the request's self/environment choice are applied
// at query time and a boolean query stops at the first penetrating pair.
//
// The REFERENCE pitfalls and how they are handled:
// - default filters drop static-kinematic pairs: every object gets an explicit group and mask
//   (robot-side bodies collide with everything, scene bodies only with the robot side) and the
//   narrow phase is dispatched here, not through btCollisionDispatcher::needsCollision;
// - stale AABBs: every moved object is refreshed with updateSingleAabb at once;
// - margins report near misses: only manifold points with getDistance() < 0 count;
// - sleeping objects: every object is set to DISABLE_DEACTIVATION.
// Distances (CollisionRequest::distance) come from btGjkPairDetector with the
// btGjkEpaPenetrationDepthSolver on every non-allowed shape pair, pruned by AABB distance.

#include "decant/validation/validation_world.hpp"

#include "decant/collision/collision_limits.hpp"
#include "decant/core/error.hpp"
#include "decant/kinematics/kinematic_data.hpp"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>

static_assert(sizeof(btScalar) == sizeof(double), "the validation world needs Bullet in double precision");

namespace decant {

namespace {

/// Collision margin of boxes and cylinders [m]. Bullet keeps their margin inside the given
/// dimensions but rounds edges and corners with it, so its default (0.04 m) would cut box corners
/// by up to 0.04 * (sqrt(3) - 1) = 29 mm; 0.01 mm keeps them within 0.008 mm of the exact solid
/// (measured against FCL on the shipped scenes: separation distances agree to 2.3e-5 m; with
/// 1e-4 m they agreed to 1e-4 m). Spheres and capsules are exact: their margin is their radius.
constexpr double kFlatShapeMargin = 1e-5;
/// Largest fraction of a box's or cylinder's smallest half extent the margin may take.
constexpr double kMaxMarginFraction = 0.1;
/// Broadphase group of robot links and attached objects (Bullet reserves bits 0-5).
constexpr int kRobotGroup = 1 << 6;
/// Broadphase group of static scene objects.
constexpr int kSceneGroup = 1 << 7;
/// Robot-side bodies meet everything; scene bodies only the robot side (no static-static pairs).
constexpr int kRobotMask = kRobotGroup | kSceneGroup;
constexpr int kSceneMask = kRobotGroup;  ///< See kRobotMask.

/// Pose to Bullet transform.
btTransform toBullet(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  const Vec3& t = pose.translation();
  return btTransform(btMatrix3x3(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                     btVector3(t.x(), t.y(), t.z()));
}

/// Bullet vector to Eigen.
Vec3 toEigen(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }

/// The Bullet primitive of exactly the model's geometry (shape.hpp conventions: box full extents,
/// capsule length = straight segment, cylinders and capsules along z).
std::unique_ptr<btConvexShape> makeBulletShape(const Shape& shape) {
  const auto flatMargin = [](double smallest_half) {
    return std::min(kFlatShapeMargin, kMaxMarginFraction * smallest_half);
  };
  switch (shape.type) {
    case Shape::Type::Box: {
      const Vec3 half = 0.5 * shape.size;
      auto box = std::make_unique<btBoxShape>(btVector3(half.x(), half.y(), half.z()));
      box->setMargin(flatMargin(half.minCoeff()));  // keeps the outer extents
      return box;
    }
    case Shape::Type::Sphere: return std::make_unique<btSphereShape>(shape.radius());
    case Shape::Type::Capsule: return std::make_unique<btCapsuleShapeZ>(shape.radius(), shape.length());
    case Shape::Type::Cylinder: {
      const double half_length = 0.5 * shape.length();
      auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(shape.radius(), shape.radius(), half_length));
      cylinder->setMargin(flatMargin(std::min(shape.radius(), half_length)));
      return cylinder;
    }
  }
  throw InvalidArgument("shape", "unknown shape type");
}

/// What a body is: a robot link, a static scene object, or an object attached to a link.
enum class BodyKind { Link, Static, Attached };

struct Body;

/// One model shape as one Bullet object.
struct ShapeEntry {
  Body* body = nullptr;
  std::string name;                        ///< Shape name within the body.
  Pose origin = Pose::Identity();          ///< In the body frame.
  std::unique_ptr<btConvexShape> shape;
  std::unique_ptr<btCollisionObject> object;
};

/// A named body: its shapes and how it is placed.
struct Body {
  std::string name;
  BodyKind kind = BodyKind::Static;
  std::size_t index = 0;                   ///< Position in Impl::bodies.
  int link = -1;                           ///< Link (Link) or parent link (Attached).
  Pose pose = Pose::Identity();            ///< Static: world pose. Attached: pose in the link frame.
  Pose world = Pose::Identity();           ///< Current world pose of the body frame.
  std::vector<std::string> touch_links;    ///< Attached: allowed entries its attachment added.
  std::vector<std::unique_ptr<ShapeEntry>> entries;

  /// Robot links and attached objects move with the robot; static objects do not.
  bool robotSide() const { return kind != BodyKind::Static; }
};

/// The entry behind a Bullet object.
const ShapeEntry& entryOf(const btCollisionObject* object) {
  return *static_cast<const ShapeEntry*>(object->getUserPointer());
}

/// Broadphase filter: groups and masks both ways, and never two shapes of one body.
struct BodyPairFilter final : btOverlapFilterCallback {
  bool needBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
    if ((a->m_collisionFilterGroup & b->m_collisionFilterMask) == 0) return false;
    if ((b->m_collisionFilterGroup & a->m_collisionFilterMask) == 0) return false;
    const auto* oa = static_cast<const btCollisionObject*>(a->m_clientObject);
    const auto* ob = static_cast<const btCollisionObject*>(b->m_clientObject);
    return entryOf(oa).body != entryOf(ob).body;
  }
};

/// Distance between two axis-aligned boxes (0 when they overlap): a lower bound on shape distance.
double aabbDistance(const btVector3& min_a, const btVector3& max_a, const btVector3& min_b, const btVector3& max_b) {
  double squared = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double gap = std::max({0.0, min_b[i] - max_a[i], min_a[i] - max_b[i]});
    squared += gap * gap;
  }
  return std::sqrt(squared);
}

}  // namespace

struct ValidationWorld::Impl {
  std::shared_ptr<const KinematicModel> model;
  double link_padding = 0.0;
  KinematicData data;       ///< Link poses of the current state.
  KinematicData tip_data;   ///< Scratch for tool-frame poses during trajectory checks.
  Pose base_pose = Pose::Identity();
  AllowedCollisionMatrix acm;

  // Declaration order is destruction order reversed: the world goes first (it unlinks the
  // objects' proxies through the dispatcher and broadphase), then the objects, then the rest.
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  BodyPairFilter filter;
  std::vector<std::unique_ptr<Body>> bodies;
  std::map<std::string, Body*> by_name;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  bool pairs_dirty = true;

  // Narrow-phase scratch (checks are const on the outside and reuse these).
  btManifoldArray manifolds;
  std::vector<signed char> allowed_memo;  ///< Body pair -> -1 unknown, 0 checked, 1 allowed/skipped.
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;

  Impl(std::shared_ptr<const KinematicModel> m, double padding)
      : model(std::move(m)), link_padding(padding), data(*model), tip_data(*model) {
    world.getPairCache()->setOverlapFilterCallback(&filter);
  }

  ~Impl() {
    for (auto& body : bodies)
      for (auto& entry : body->entries) world.removeCollisionObject(entry->object.get());
  }

  const RobotModel& robot() const { return model->robot(); }

  /// World pose of a robot link at the current state.
  Pose linkWorld(int link) const { return base_pose * data.link_poses[static_cast<std::size_t>(link)]; }

  /// Creates the Bullet objects of a body's shapes (each shape padded and scaled); `argument`
  /// names the shapes in errors.
  void buildEntries(Body& body, const std::vector<CollisionShape>& shapes, double padding, double scale,
                    const char* argument) {
    const std::string owner = (body.kind == BodyKind::Link ? "link '" : "object '") + body.name + "'";
    for (const CollisionShape& s : shapes) {
      requireCollidableShape(s, owner, argument);
      auto entry = std::make_unique<ShapeEntry>();
      entry->body = &body;
      entry->name = s.name;
      entry->origin = s.origin;
      entry->origin.translation() = scaledPlacement(s.origin.translation(), scale);
      const Shape inflated = s.shape.inflated(padding, scale);
      if (padding != 0.0 || scale != 1.0)  // what Bullet is given must meet the bound too
        requireCollidableShape(CollisionShape{s.name, inflated, entry->origin}, owner + " (padded and scaled)", argument);
      entry->shape = makeBulletShape(inflated);
      entry->object = std::make_unique<btCollisionObject>();
      entry->object->setCollisionShape(entry->shape.get());
      entry->object->setUserPointer(entry.get());
      entry->object->setActivationState(DISABLE_DEACTIVATION);
      body.entries.push_back(std::move(entry));
    }
  }

  /// Adds a body's objects to the Bullet world with the group of its kind.
  void insert(Body& body) {
    const int group = body.robotSide() ? kRobotGroup : kSceneGroup;
    const int mask = body.robotSide() ? kRobotMask : kSceneMask;
    for (auto& entry : body.entries) {
      entry->object->setWorldTransform(toBullet(body.world * entry->origin));
      world.addCollisionObject(entry->object.get(), group, mask);
      world.updateSingleAabb(entry->object.get());
    }
    pairs_dirty = true;
  }

  /// Takes a body's objects out of the Bullet world (their cached pairs go with them).
  void extract(Body& body) {
    for (auto& entry : body.entries) world.removeCollisionObject(entry->object.get());
    pairs_dirty = true;
  }

  /// Moves a body's objects to its current world pose and refreshes their AABBs.
  void place(Body& body) {
    for (auto& entry : body.entries) {
      entry->object->setWorldTransform(toBullet(body.world * entry->origin));
      world.updateSingleAabb(entry->object.get());
    }
    pairs_dirty = true;
  }

  /// Registers a new body and returns it.
  Body& addBody(std::unique_ptr<Body> body) {
    body->index = bodies.size();
    Body& ref = *body;
    by_name[ref.name] = &ref;
    bodies.push_back(std::move(body));
    return ref;
  }

  /// Places every robot-side body at the current state and base pose.
  void placeRobot() {
    for (auto& body : bodies) {
      if (body->kind == BodyKind::Link) {
        body->world = linkWorld(body->link);
      } else if (body->kind == BodyKind::Attached) {
        body->world = linkWorld(body->link) * body->pose;
      } else {
        continue;
      }
      place(*body);
    }
  }

  /// The object of this name (not a link); throws InvalidArgument("name") if there is none.
  Body& object(const std::string& name) {
    const auto it = by_name.find(name);
    if (it == by_name.end() || it->second->kind == BodyKind::Link)
      throw InvalidArgument("name", "no object named '" + name + "' in the validation world");
    return *it->second;
  }

  /// Throws unless `name` is free for a new object.
  void requireNewName(const std::string& name) const {
    require(!name.empty(), "name", "is empty");
    if (robot().findLink(name) >= 0) throw InvalidArgument("name", "'" + name + "' is a robot link");
    if (by_name.count(name) != 0) throw InvalidArgument("name", "an object named '" + name + "' already exists");
  }

  /// Throws unless every touch link is a robot link.
  void requireLinks(const std::vector<std::string>& links, const char* argument) const {
    for (const auto& link : links)
      if (robot().findLink(link) < 0) throw InvalidArgument(argument, "no robot link named '" + link + "'");
  }

  /// Allows the attached object against its touch links and its parent link (which holds it
  /// rigidly); remembers the entries it added so that detaching undoes exactly those.
  void allowTouch(Body& body, std::vector<std::string> touch_links) {
    touch_links.push_back(robot().links[static_cast<std::size_t>(body.link)].name);
    body.touch_links.clear();
    for (const auto& link : touch_links) {
      if (acm.allowed(body.name, link)) continue;
      acm.setAllowed(body.name, link);
      body.touch_links.push_back(link);
    }
  }

  /// Whether the pair (a, b) is to be tested under this request (memoised per query).
  bool wanted(const Body& a, const Body& b, const CollisionRequest& request) {
    const std::size_t n = bodies.size();
    signed char& memo = allowed_memo[a.index * n + b.index];
    if (memo < 0) {
      bool skip = !a.robotSide() && !b.robotSide();
      if (!skip) skip = (a.robotSide() && b.robotSide()) ? !request.self : !request.environment;
      if (!skip) skip = acm.allowed(a.name, b.name);
      memo = skip ? 1 : 0;
      allowed_memo[b.index * n + a.index] = memo;
    }
    return memo == 0;
  }

  /// Forgets the pair decisions of the previous query (the matrix or the request may differ).
  void resetMemo() { allowed_memo.assign(bodies.size() * bodies.size(), -1); }

  /// Updates the broadphase pair cache if anything moved.
  void refreshPairs() {
    if (!pairs_dirty) return;
    world.computeOverlappingPairs();
    pairs_dirty = false;
  }

  /// The narrow phase over the broadphase pairs: true when a wanted pair penetrates. Stores up to
  /// `cap` contacts; visits every pair when `all` (keeping the deepest contact in `deepest`), else
  /// stops once `cap` contacts (at least one) are found.
  bool contactPass(const CollisionRequest& request, std::size_t cap, bool all, CollisionResult& result,
                   Contact& deepest) {
    refreshPairs();
    bool found = false;
    btBroadphasePairArray& pairs = world.getPairCache()->getOverlappingPairArray();
    const btDispatcherInfo& info = world.getDispatchInfo();
    for (int i = 0; i < pairs.size(); ++i) {
      btBroadphasePair& pair = pairs[i];
      const auto* o0 = static_cast<btCollisionObject*>(pair.m_pProxy0->m_clientObject);
      const auto* o1 = static_cast<btCollisionObject*>(pair.m_pProxy1->m_clientObject);
      if (!wanted(*entryOf(o0).body, *entryOf(o1).body, request)) continue;
      // The Dbvt broadphase drops pairs that stopped overlapping only incrementally.
      if (!TestAabbAgainstAabb2(pair.m_pProxy0->m_aabbMin, pair.m_pProxy0->m_aabbMax, pair.m_pProxy1->m_aabbMin,
                                pair.m_pProxy1->m_aabbMax))
        continue;
      btCollisionObjectWrapper w0(nullptr, o0->getCollisionShape(), o0, o0->getWorldTransform(), -1, -1);
      btCollisionObjectWrapper w1(nullptr, o1->getCollisionShape(), o1, o1->getWorldTransform(), -1, -1);
      if (pair.m_algorithm == nullptr)
        pair.m_algorithm = dispatcher.findAlgorithm(&w0, &w1, nullptr, BT_CONTACT_POINT_ALGORITHMS);
      if (pair.m_algorithm == nullptr) continue;
      // Manifolds persist between calls and would carry points from an earlier state: clear them.
      manifolds.resize(0);
      pair.m_algorithm->getAllContactManifolds(manifolds);
      for (int m = 0; m < manifolds.size(); ++m) manifolds[m]->clearManifold();
      btManifoldResult output(&w0, &w1);
      pair.m_algorithm->processCollision(&w0, &w1, info, &output);
      ++result.pairs_tested;

      manifolds.resize(0);
      pair.m_algorithm->getAllContactManifolds(manifolds);
      for (int m = 0; m < manifolds.size(); ++m) {
        const btPersistentManifold& manifold = *manifolds[m];
        const ShapeEntry& a = entryOf(manifold.getBody0());
        const ShapeEntry& b = entryOf(manifold.getBody1());
        // The deepest point of this shape pair below zero distance (margins report near misses).
        int best = -1;
        for (int p = 0; p < manifold.getNumContacts(); ++p) {
          const double distance = manifold.getContactPoint(p).getDistance();
          if (distance < 0.0 && (best < 0 || distance < manifold.getContactPoint(best).getDistance())) best = p;
        }
        if (best < 0) continue;
        const btManifoldPoint& point = manifold.getContactPoint(best);
        Contact contact;
        contact.body_a = a.body->name;
        contact.body_b = b.body->name;
        contact.shape_a = a.name;
        contact.shape_b = b.name;
        contact.position = 0.5 * (toEigen(point.getPositionWorldOnA()) + toEigen(point.getPositionWorldOnB()));
        contact.normal = -toEigen(point.m_normalWorldOnB);  // Bullet's normal points from b to a
        contact.depth = -point.getDistance();
        if (!found || contact.depth > deepest.depth) deepest = contact;
        if (result.contacts.size() < cap) result.contacts.push_back(contact);
        found = true;
      }
      if (found && !all && result.contacts.size() >= cap) break;
    }
    return found;
  }

  /// Minimum signed distance over the wanted, non-allowed shape pairs (btGjkPairDetector + EPA),
  /// skipping pairs whose AABBs are already farther apart than the best distance so far.
  void distancePass(const CollisionRequest& request, CollisionResult& result) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      for (std::size_t j = i + 1; j < bodies.size(); ++j) {
        const Body& a = *bodies[i];
        const Body& b = *bodies[j];
        if (!wanted(a, b, request)) continue;
        for (const auto& ea : a.entries) {
          const btBroadphaseProxy* pa = ea->object->getBroadphaseHandle();
          for (const auto& eb : b.entries) {
            const btBroadphaseProxy* pb = eb->object->getBroadphaseHandle();
            if (aabbDistance(pa->m_aabbMin, pa->m_aabbMax, pb->m_aabbMin, pb->m_aabbMax) >= best) continue;
            simplex.reset();
            btGjkPairDetector detector(ea->shape.get(), eb->shape.get(), &simplex, &epa);
            btGjkPairDetector::ClosestPointInput input;
            input.m_transformA = ea->object->getWorldTransform();
            input.m_transformB = eb->object->getWorldTransform();
            btPointCollector output;
            detector.getClosestPoints(input, output, nullptr);
            ++result.pairs_tested;
            if (!output.m_hasResult || !(output.m_distance < best)) continue;
            best = output.m_distance;
            result.closest_a = a.name;
            result.closest_b = b.name;
            result.nearest_b = toEigen(output.m_pointInWorld);
            result.nearest_a = toEigen(output.m_pointInWorld + output.m_normalOnBInWorld * output.m_distance);
          }
        }
      }
    }
    result.min_distance = best;
  }

  /// The full query (see ValidationWorld::check).
  CollisionResult check(const CollisionRequest& request) {
    CollisionResult result;
    resetMemo();
    Contact deepest;
    // The first contact only, unless contacts were requested (CollisionResult::contacts).
    const std::size_t cap = request.contacts ? request.max_contacts : 1;
    result.in_collision = contactPass(request, cap, request.distance, result, deepest);
    if (!request.distance) return result;
    if (result.in_collision) {
      // Minus the largest depth, realised by the deepest contact.
      result.min_distance = -deepest.depth;
      result.closest_a = deepest.body_a;
      result.closest_b = deepest.body_b;
      result.nearest_a = deepest.position + 0.5 * deepest.depth * deepest.normal;
      result.nearest_b = deepest.position - 0.5 * deepest.depth * deepest.normal;
    } else {
      distancePass(request, result);
      // GJK and the contact algorithms can differ in sign within round-off of touching.
      if (result.min_distance < 0.0) result.min_distance = 0.0;
    }
    return result;
  }
};

ValidationWorld::ValidationWorld(std::shared_ptr<const KinematicModel> model, double link_padding) {
  require(model != nullptr, "model", "is null");
  require(std::isfinite(link_padding) && link_padding >= 0.0, "link_padding", "must be finite and >= 0");
  impl_ = std::make_unique<Impl>(std::move(model), link_padding);
  Impl& w = *impl_;
  w.acm = AllowedCollisionMatrix::robotDefaults(w.robot());
  forwardKinematics(*w.model, w.data, w.model->midConfiguration(), 0.0);
  const auto& links = w.robot().links;
  for (std::size_t l = 0; l < links.size(); ++l) {
    if (links[l].collision.empty()) continue;
    auto body = std::make_unique<Body>();
    body->name = links[l].name;
    body->kind = BodyKind::Link;
    body->link = static_cast<int>(l);
    body->world = w.linkWorld(body->link);
    w.buildEntries(*body, links[l].collision, link_padding, 1.0, "model");
    w.insert(w.addBody(std::move(body)));
  }
}

ValidationWorld::~ValidationWorld() = default;

const KinematicModel& ValidationWorld::model() const { return *impl_->model; }

void ValidationWorld::setBasePose(const Pose& base_pose) {
  requireCollidablePose(base_pose, "base_pose");
  impl_->base_pose = base_pose;
  impl_->placeRobot();
}

void ValidationWorld::addObject(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                                double padding, double scale) {
  Impl& w = *impl_;
  w.requireNewName(name);
  requireCollidablePose(pose, "pose");
  require(std::isfinite(padding) && padding >= 0.0, "padding", "must be finite and >= 0");
  require(std::isfinite(scale) && scale > 0.0, "scale", "must be finite and > 0");
  auto body = std::make_unique<Body>();
  body->name = name;
  body->kind = BodyKind::Static;
  body->pose = pose;
  body->world = pose;
  w.buildEntries(*body, shapes, padding, scale, "shapes");
  w.insert(w.addBody(std::move(body)));
}

void ValidationWorld::setObjectPose(const std::string& name, const Pose& pose) {
  Impl& w = *impl_;
  Body& body = w.object(name);
  requireCollidablePose(pose, "pose");
  if (body.kind != BodyKind::Static)
    throw InvalidArgument("name", "object '" + name + "' is attached to a link; detach it before moving it");
  body.pose = pose;
  body.world = pose;
  w.place(body);
}

void ValidationWorld::removeObject(const std::string& name) {
  Impl& w = *impl_;
  Body& body = w.object(name);
  w.extract(body);
  w.acm.removeBody(name);
  const std::size_t index = body.index;
  w.by_name.erase(name);
  w.bodies.erase(w.bodies.begin() + static_cast<long>(index));
  for (std::size_t i = 0; i < w.bodies.size(); ++i) w.bodies[i]->index = i;
}

bool ValidationWorld::hasObject(const std::string& name) const {
  const auto it = impl_->by_name.find(name);
  return it != impl_->by_name.end() && it->second->kind != BodyKind::Link;
}

void ValidationWorld::attachObject(const std::string& name, const std::string& link,
                                   const std::vector<std::string>& touch_links) {
  Impl& w = *impl_;
  Body& body = w.object(name);
  if (body.kind != BodyKind::Static) throw InvalidArgument("name", "object '" + name + "' is already attached");
  const int link_index = w.robot().findLink(link);
  if (link_index < 0) throw InvalidArgument("link", "no robot link named '" + link + "'");
  w.requireLinks(touch_links, "touch_links");
  w.extract(body);
  body.kind = BodyKind::Attached;
  body.link = link_index;
  body.pose = w.linkWorld(link_index).inverse() * body.world;  // keeps its world pose at this state
  w.allowTouch(body, touch_links);
  w.insert(body);
}

void ValidationWorld::attachObject(const std::string& name, const std::vector<CollisionShape>& shapes,
                                   const std::string& link, const Pose& pose_in_link,
                                   const std::vector<std::string>& touch_links, double padding) {
  Impl& w = *impl_;
  w.requireNewName(name);
  const int link_index = w.robot().findLink(link);
  if (link_index < 0) throw InvalidArgument("link", "no robot link named '" + link + "'");
  requireCollidablePose(pose_in_link, "pose_in_link");
  w.requireLinks(touch_links, "touch_links");
  require(std::isfinite(padding) && padding >= 0.0, "padding", "must be finite and >= 0");
  auto body = std::make_unique<Body>();
  body->name = name;
  body->kind = BodyKind::Attached;
  body->link = link_index;
  body->pose = pose_in_link;
  body->world = w.linkWorld(link_index) * pose_in_link;
  w.buildEntries(*body, shapes, padding, 1.0, "shapes");
  Body& added = w.addBody(std::move(body));
  w.allowTouch(added, touch_links);
  w.insert(added);
}

void ValidationWorld::detachObject(const std::string& name) {
  Impl& w = *impl_;
  Body& body = w.object(name);
  if (body.kind != BodyKind::Attached) throw InvalidArgument("name", "object '" + name + "' is not attached");
  w.extract(body);
  for (const auto& link : body.touch_links) w.acm.setAllowed(body.name, link, false);
  body.touch_links.clear();
  body.kind = BodyKind::Static;
  body.link = -1;
  body.pose = body.world;
  w.insert(body);
}

AllowedCollisionMatrix& ValidationWorld::allowed() { return impl_->acm; }

const AllowedCollisionMatrix& ValidationWorld::allowed() const { return impl_->acm; }

void ValidationWorld::setState(const Eigen::VectorXd& q, double gripper_opening) {
  Impl& w = *impl_;
  w.model->requireConfiguration(q, "q");
  require(std::isfinite(gripper_opening), "gripper_opening", "is not finite");
  forwardKinematics(*w.model, w.data, q, gripper_opening);
  w.placeRobot();
}

CollisionResult ValidationWorld::check(const CollisionRequest& request) const { return impl_->check(request); }

bool ValidationWorld::inCollision() const { return impl_->check(CollisionRequest{}).in_collision; }

TrajectoryCheck ValidationWorld::checkTrajectory(const JointTrajectory& trajectory,
                                                 const TrajectoryCheckOptions& options) {
  return decant::checkTrajectory(*this, impl_->tip_data, trajectory, options);
}

}  // namespace decant
