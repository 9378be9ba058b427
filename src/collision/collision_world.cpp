#include "decant/collision/collision_world.hpp"

#include "decant/collision/collision_limits.hpp"
#include "decant/core/error.hpp"
#include "decant/kinematics/kinematic_data.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

// Design: each body (link, static or attached object) is a set of FCL objects with our own tight
// world AABBs, refreshed on every setState and pose change (REFERENCE §6: never leave a box stale).
// Queries walk two precomputed lists of non-allowed shape pairs (moving vs static, moving vs
// moving), rebuilt when bodies or the allowed matrix change, and run the narrow phase only where
// the AABBs overlap. On the iiwa14 default scene with the source attached this is about 1.5 us per
// setState + inCollision; FCL's DynamicAABBTree managers (robot->collide(static) plus an
// ACM-filtering self-collide) measured about 5x slower: a dozen moving and a handful of static
// shapes are too few for a tree to pay for its update.

namespace decant {

namespace {

// FCL 0.7's two GJK implementations, measured on our primitives (box-box, sphere-* and
// capsule-capsule distance have exact dedicated routines in both; the rest goes through GJK/EPA):
// boolean capsule-capsule/capsule-box tests take ~0.7 us with libccd and ~4.5 us with the
// independent solver, both with no wrong answer beyond 0.5 mm; penetration depths of capsule or
// cylinder against a box err by up to ~5 mm with libccd and ~4 cm with the independent EPA;
// separation distances err by up to ~1.5 mm with libccd and ~2e-5 m with the independent GJK.
/// Solver for collision tests and contacts (fast booleans, the better depths).
constexpr fcl::GJKSolverType kCollisionSolver = fcl::GST_LIBCCD;
/// Solver for distance queries (accurate separation).
constexpr fcl::GJKSolverType kDistanceSolver = fcl::GST_INDEP;
/// GJK/EPA tolerance [m] (FCL's default).
constexpr double kGjkTolerance = 1e-6;
/// Contacts asked of FCL per pair when only the deepest one matters.
constexpr std::size_t kContactsForDepth = 1;

/// What a body is.
enum class BodyKind { Link, Static, Attached };

/// One primitive of a body, with its FCL object and its world bounding box.
struct ShapeInstance {
  std::string name;
  Shape shape;                                   ///< Inflated geometry.
  Pose origin = Pose::Identity();                ///< In the body frame.
  std::unique_ptr<fcl::CollisionObjectd> object; ///< Geometry shared read-only between clones.
  Eigen::AlignedBox3d box;                       ///< Tight world AABB at the current pose.

  ShapeInstance() = default;
  ShapeInstance(ShapeInstance&&) noexcept = default;
  ShapeInstance& operator=(ShapeInstance&&) noexcept = default;
  /// Deep copy: a new FCL object (copying shares the geometry and never touches it).
  ShapeInstance(const ShapeInstance& other)
      : name(other.name), shape(other.shape), origin(other.origin),
        object(std::make_unique<fcl::CollisionObjectd>(*other.object)), box(other.box) {}
  ShapeInstance& operator=(const ShapeInstance& other) {
    if (this != &other) *this = ShapeInstance(other);
    return *this;
  }
};

/// A named rigid set of shapes: a robot link, a static object or an attached object.
struct Body {
  std::string name;
  BodyKind kind = BodyKind::Static;
  int link = -1;                       ///< Link index (Link, Attached).
  Pose pose = Pose::Identity();        ///< Static: world pose; Attached: pose in the link frame.
  Pose world = Pose::Identity();       ///< Current world pose.
  std::vector<CollisionShape> source;  ///< Shapes as given, before padding and scale.
  double padding = 0.0;
  double scale = 1.0;
  std::vector<ShapeInstance> shapes;
  std::vector<std::string> touch_added; ///< Allowed entries added by attachObject, undone on detach.

  bool moving() const { return kind != BodyKind::Static; }
};

/// A shape pair whose bodies may not touch.
struct ShapePair {
  const ShapeInstance* a;
  const ShapeInstance* b;
  int body_a;
  int body_b;
};

/// The FCL geometry of a primitive, with its local AABB computed once (clones share it read-only).
std::shared_ptr<fcl::CollisionGeometryd> makeGeometry(const Shape& shape) {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  switch (shape.type) {
    case Shape::Type::Box:
      geometry = std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
      break;
    case Shape::Type::Sphere:
      geometry = std::make_shared<fcl::Sphered>(shape.radius());
      break;
    case Shape::Type::Cylinder:
      geometry = std::make_shared<fcl::Cylinderd>(shape.radius(), shape.length());
      break;
    case Shape::Type::Capsule:
      geometry = std::make_shared<fcl::Capsuled>(shape.radius(), shape.length());
      break;
  }
  geometry->computeLocalAABB();
  return geometry;
}

/// Builds a body's shape instances from its source shapes, padding and scale.
void buildShapes(Body& body, const char* shapes_argument) {
  body.shapes.clear();
  body.shapes.reserve(body.source.size());
  const std::string owner = (body.kind == BodyKind::Link ? "link '" : "object '") + body.name + "'";
  for (const CollisionShape& source : body.source) {
    requireCollidableShape(source, owner, shapes_argument);
    ShapeInstance instance;
    instance.name = source.name;
    instance.shape = source.shape.inflated(body.padding, body.scale);
    instance.origin = source.origin;
    instance.origin.translation() = scaledPlacement(source.origin.translation(), body.scale);
    if (body.padding != 0.0 || body.scale != 1.0)  // what FCL is given must meet the bound too
      requireCollidableShape(CollisionShape{source.name, instance.shape, instance.origin},
                             owner + " (padded and scaled)", shapes_argument);
    instance.object = std::make_unique<fcl::CollisionObjectd>(makeGeometry(instance.shape));
    body.shapes.push_back(std::move(instance));
  }
}

/// Moves a body's shapes to its world pose and refreshes their bounding boxes (REFERENCE §6:
/// FCL's own AABB too, so no cached box is ever stale).
void placeShapes(Body& body) {
  for (ShapeInstance& instance : body.shapes) {
    const Pose pose = body.world * instance.origin;
    instance.object->setTransform(pose);
    instance.object->computeAABB();
    instance.box = instance.shape.boundingBox(pose);  // tight: swept sphere, rim circles, |R| h
  }
}

/// Fills a Contact from an FCL contact of pair (a, b).
Contact makeContact(const std::vector<Body>& bodies, const ShapePair& pair, const fcl::Contactd& contact) {
  Contact out;
  out.body_a = bodies[static_cast<std::size_t>(pair.body_a)].name;
  out.body_b = bodies[static_cast<std::size_t>(pair.body_b)].name;
  out.shape_a = pair.a->name;
  out.shape_b = pair.b->name;
  out.position = contact.pos;
  out.normal = contact.normal;
  out.depth = std::max(0.0, contact.penetration_depth);
  return out;
}

void requirePadding(double padding, double scale) {
  require(std::isfinite(padding) && padding >= 0.0, "padding", "must be finite and >= 0");
  require(std::isfinite(scale) && scale > 0.0, "scale", "must be finite and positive");
}

}  // namespace

struct CollisionWorld::Impl {
  std::shared_ptr<const KinematicModel> model;
  double link_padding = 0.0;
  KinematicData data;
  Pose base = Pose::Identity();
  AllowedCollisionMatrix acm;
  std::vector<Body> bodies;  ///< Robot links first, then objects in insertion order.

  // Pair lists, rebuilt when bodies or the allowed matrix change (pointers into `bodies`).
  mutable bool index_dirty = true;
  mutable std::uint64_t index_acm_version = 0;  ///< acm.version() the pair lists were built for.
  mutable std::vector<ShapePair> environment_pairs;  ///< Moving shape vs static shape.
  mutable std::vector<ShapePair> self_pairs;         ///< Moving shape vs moving shape of another body.

  Impl(std::shared_ptr<const KinematicModel> kinematic_model, double padding)
      : model(std::move(kinematic_model)), link_padding(padding), data(*model) {}

  Impl(const Impl& other)
      : model(other.model), link_padding(other.link_padding), data(other.data), base(other.base),
        acm(other.acm), bodies(other.bodies) {}

  int findBody(const std::string& name) const {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (bodies[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }

  /// Index of the object called name; throws InvalidArgument naming `argument` otherwise.
  int objectIndex(const std::string& name, const char* argument) const {
    const int index = findBody(name);
    require(index >= 0 && bodies[static_cast<std::size_t>(index)].kind != BodyKind::Link, argument,
            "no object named '" + name + "'");
    return index;
  }

  void requireNewObjectName(const std::string& name) const {
    require(!name.empty(), "name", "object name is empty");
    require(model->robot().findLink(name) < 0, "name", "'" + name + "' is a robot link name");
    require(findBody(name) < 0, "name", "an object named '" + name + "' already exists");
  }

  /// A static body, checked and placed, not yet added.
  Body makeStatic(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                  double padding, double scale) {
    requireNewObjectName(name);
    requireCollidablePose(pose, "pose");
    requirePadding(padding, scale);
    Body body;
    body.name = name;
    body.kind = BodyKind::Static;
    body.pose = pose;
    body.source = shapes;
    body.padding = padding;
    body.scale = scale;
    buildShapes(body, "shapes");
    place(body);
    return body;
  }

  Pose linkWorld(int link) const { return base * data.link_poses[static_cast<std::size_t>(link)]; }

  void place(Body& body) {
    if (body.kind == BodyKind::Link) body.world = linkWorld(body.link);
    if (body.kind == BodyKind::Attached) body.world = linkWorld(body.link) * body.pose;
    if (body.kind == BodyKind::Static) body.world = body.pose;
    placeShapes(body);
  }

  void placeMoving() {
    for (Body& body : bodies) {
      if (body.moving()) place(body);
    }
  }

  void rebuildIndex() const {
    environment_pairs.clear();
    self_pairs.clear();
    const int count = static_cast<int>(bodies.size());
    for (int i = 0; i < count; ++i) {
      const Body& a = bodies[static_cast<std::size_t>(i)];
      if (!a.moving() || a.shapes.empty()) continue;
      for (int j = 0; j < count; ++j) {
        const Body& b = bodies[static_cast<std::size_t>(j)];
        if (b.shapes.empty() || (b.moving() && j <= i) || acm.allowed(a.name, b.name)) continue;
        auto& pairs = b.moving() ? self_pairs : environment_pairs;
        for (const ShapeInstance& sa : a.shapes) {
          for (const ShapeInstance& sb : b.shapes) pairs.push_back({&sa, &sb, i, j});
        }
      }
    }
    index_dirty = false;
    index_acm_version = acm.version();
  }

  void ensureIndex() const {
    if (index_dirty || index_acm_version != acm.version()) rebuildIndex();
  }

  /// The distance part of a query over the enabled pair lists, pruned by AABB distance.
  void computeDistance(const CollisionRequest& request, CollisionResult& result) const {
    std::vector<std::pair<double, const ShapePair*>> candidates;
    const auto gather = [&](const std::vector<ShapePair>& pairs) {
      for (const ShapePair& pair : pairs) {
        candidates.emplace_back(pair.a->box.squaredExteriorDistance(pair.b->box), &pair);
      }
    };
    if (request.environment) gather(environment_pairs);
    if (request.self) gather(self_pairs);
    std::sort(candidates.begin(), candidates.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });

    const fcl::DistanceRequestd fcl_request(true, false, 0.0, 0.0, kGjkTolerance, kDistanceSolver);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [bound_squared, pair] : candidates) {
      if (bound_squared >= best * best) break;
      fcl::DistanceResultd fcl_result;
      fcl::distance(pair->a->object.get(), pair->b->object.get(), fcl_request, fcl_result);
      ++result.pairs_tested;
      const double distance = std::max(0.0, fcl_result.min_distance);
      if (distance < best) {
        best = distance;
        result.closest_a = bodies[static_cast<std::size_t>(pair->body_a)].name;
        result.closest_b = bodies[static_cast<std::size_t>(pair->body_b)].name;
        result.nearest_a = fcl_result.nearest_points[0];
        result.nearest_b = fcl_result.nearest_points[1];
      }
    }
    result.min_distance = best;
  }

  CollisionResult check(const CollisionRequest& request) const {
    require(!request.contacts || request.max_contacts > 0, "request.max_contacts",
            "must be positive when contacts are requested");
    ensureIndex();
    CollisionResult result;
    // Details (depths, positions) are computed only when contacts or a penetration depth are wanted;
    // the plain query stops at the first contact and fills that one contact afterwards.
    const bool detailed = request.contacts || request.distance;
    const bool stop_at_first = !detailed;
    double deepest = -1.0;
    const ShapePair* first = nullptr;

    fcl::CollisionRequestd fcl_request(1, detailed, 1, false, true, kCollisionSolver, kGjkTolerance);
    fcl::CollisionResultd fcl_result;
    const auto run = [&](const std::vector<ShapePair>& pairs) {
      for (const ShapePair& pair : pairs) {
        if (!pair.a->box.intersects(pair.b->box)) continue;
        const std::size_t room = request.contacts ? request.max_contacts - result.contacts.size() : 0;
        if (request.contacts && room == 0 && !request.distance) return true;
        fcl_request.num_max_contacts = std::max(room, kContactsForDepth);
        fcl_result.clear();
        ++result.pairs_tested;
        if (fcl::collide(pair.a->object.get(), pair.b->object.get(), fcl_request, fcl_result) == 0) continue;
        result.in_collision = true;
        if (first == nullptr) first = &pair;
        if (stop_at_first) return true;
        for (std::size_t k = 0; k < fcl_result.numContacts(); ++k) {
          const fcl::Contactd& contact = fcl_result.getContact(k);
          if (request.contacts ? result.contacts.size() < request.max_contacts : result.contacts.empty()) {
            result.contacts.push_back(makeContact(bodies, pair, contact));
          }
          if (contact.penetration_depth > deepest) {
            deepest = contact.penetration_depth;
            result.closest_a = bodies[static_cast<std::size_t>(pair.body_a)].name;
            result.closest_b = bodies[static_cast<std::size_t>(pair.body_b)].name;
            result.nearest_a = result.nearest_b = contact.pos;
          }
        }
      }
      return false;
    };
    bool done = request.environment && run(environment_pairs);
    if (!done && request.self) run(self_pairs);

    if (result.in_collision && result.contacts.empty()) {
      // Boolean mode (or FCL gave no contact point): the first colliding pair again, with details.
      fcl::CollisionRequestd detail_request(kContactsForDepth, true, 1, false, true, kCollisionSolver, kGjkTolerance);
      fcl_result.clear();
      ++result.pairs_tested;
      fcl::collide(first->a->object.get(), first->b->object.get(), detail_request, fcl_result);
      Contact contact;
      if (fcl_result.numContacts() > 0) {
        contact = makeContact(bodies, *first, fcl_result.getContact(0));
      } else {
        contact.body_a = bodies[static_cast<std::size_t>(first->body_a)].name;
        contact.body_b = bodies[static_cast<std::size_t>(first->body_b)].name;
        contact.shape_a = first->a->name;
        contact.shape_b = first->b->name;
      }
      result.contacts.push_back(std::move(contact));
    }
    if (request.distance) {
      if (result.in_collision) {
        result.min_distance = -std::max(0.0, deepest);
      } else {
        computeDistance(request, result);
      }
    }
    return result;
  }

  bool inCollision() const {
    ensureIndex();
    const fcl::CollisionRequestd fcl_request(1, false, 1, false, true, kCollisionSolver, kGjkTolerance);
    fcl::CollisionResultd fcl_result;
    const auto any = [&](const std::vector<ShapePair>& pairs) {
      for (const ShapePair& pair : pairs) {
        if (!pair.a->box.intersects(pair.b->box)) continue;
        fcl_result.clear();
        if (fcl::collide(pair.a->object.get(), pair.b->object.get(), fcl_request, fcl_result) > 0) return true;
      }
      return false;
    };
    return any(environment_pairs) || any(self_pairs);
  }
};

CollisionWorld::CollisionWorld(std::shared_ptr<const KinematicModel> model, double link_padding) {
  require(model != nullptr, "model", "is null");
  require(std::isfinite(link_padding) && link_padding >= 0.0, "link_padding", "must be finite and >= 0");
  impl_ = std::make_unique<Impl>(std::move(model), link_padding);
  Impl& w = *impl_;
  const RobotModel& robot = w.model->robot();
  w.acm = AllowedCollisionMatrix::robotDefaults(robot);
  forwardKinematics(*w.model, w.data, w.model->midConfiguration(), 0.0);
  for (int link = 0; link < static_cast<int>(robot.links.size()); ++link) {
    const LinkModel& link_model = robot.links[static_cast<std::size_t>(link)];
    if (link_model.collision.empty()) continue;
    Body body;
    body.name = link_model.name;
    body.kind = BodyKind::Link;
    body.link = link;
    body.source = link_model.collision;
    body.padding = link_padding;
    buildShapes(body, "model");
    w.place(body);
    w.bodies.push_back(std::move(body));
  }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

CollisionWorld CollisionWorld::clone() const {
  CollisionWorld copy(impl_->model, impl_->link_padding);
  copy.impl_ = std::make_unique<Impl>(*impl_);
  return copy;
}

const KinematicModel& CollisionWorld::model() const { return *impl_->model; }

void CollisionWorld::setBasePose(const Pose& base_pose) {
  requireCollidablePose(base_pose, "base_pose");
  impl_->base = base_pose;
  impl_->placeMoving();
}

void CollisionWorld::addObject(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                               double padding, double scale) {
  impl_->bodies.push_back(impl_->makeStatic(name, shapes, pose, padding, scale));
  impl_->index_dirty = true;
}

void CollisionWorld::setObjectPose(const std::string& name, const Pose& pose) {
  Body& body = impl_->bodies[static_cast<std::size_t>(impl_->objectIndex(name, "name"))];
  require(body.kind == BodyKind::Static, "name", "object '" + name + "' is attached; detach it first");
  requireCollidablePose(pose, "pose");
  body.pose = pose;
  impl_->place(body);
}

void CollisionWorld::removeObject(const std::string& name) {
  const int index = impl_->objectIndex(name, "name");
  impl_->bodies.erase(impl_->bodies.begin() + index);
  impl_->acm.removeBody(name);
  impl_->index_dirty = true;
}

bool CollisionWorld::hasObject(const std::string& name) const {
  const int index = impl_->findBody(name);
  return index >= 0 && impl_->bodies[static_cast<std::size_t>(index)].kind != BodyKind::Link;
}

void CollisionWorld::setObjectPadding(const std::string& name, double padding, double scale) {
  Body& body = impl_->bodies[static_cast<std::size_t>(impl_->objectIndex(name, "name"))];
  requirePadding(padding, scale);
  Body rebuilt = body;  // Rebuild aside so a failure leaves the object as it was.
  rebuilt.padding = padding;
  rebuilt.scale = scale;
  buildShapes(rebuilt, "shapes");
  impl_->place(rebuilt);
  body = std::move(rebuilt);
  impl_->index_dirty = true;
}

void CollisionWorld::attachObject(const std::string& name, const std::string& link,
                                  const std::vector<std::string>& touch_links) {
  Impl& w = *impl_;
  Body& body = w.bodies[static_cast<std::size_t>(w.objectIndex(name, "name"))];
  require(body.kind == BodyKind::Static, "name", "object '" + name + "' is already attached");
  const RobotModel& robot = w.model->robot();
  const int link_index = robot.findLink(link);
  require(link_index >= 0, "link", "no robot link named '" + link + "'");
  for (const std::string& touch : touch_links) {
    require(robot.findLink(touch) >= 0, "touch_links", "no robot link named '" + touch + "'");
  }
  body.kind = BodyKind::Attached;
  body.link = link_index;
  body.pose = w.linkWorld(link_index).inverse(Eigen::Isometry) * body.world;
  // The attach link holds the object rigidly, so it may touch it like the touch links.
  std::vector<std::string> allowed_links = touch_links;
  allowed_links.push_back(link);
  body.touch_added.clear();
  for (const std::string& touch : allowed_links) {
    if (w.acm.allowed(name, touch)) continue;
    w.acm.setAllowed(name, touch);
    body.touch_added.push_back(touch);
  }
  w.place(body);
  w.index_dirty = true;
}

void CollisionWorld::attachObject(const std::string& name, const std::vector<CollisionShape>& shapes,
                                  const std::string& link, const Pose& pose_in_link,
                                  const std::vector<std::string>& touch_links, double padding) {
  const RobotModel& robot = impl_->model->robot();
  require(robot.findLink(link) >= 0, "link", "no robot link named '" + link + "'");
  for (const std::string& touch : touch_links) {
    require(robot.findLink(touch) >= 0, "touch_links", "no robot link named '" + touch + "'");
  }
  requireCollidablePose(pose_in_link, "pose_in_link");
  addObject(name, shapes, impl_->linkWorld(robot.findLink(link)) * pose_in_link, padding);
  attachObject(name, link, touch_links);
}

void CollisionWorld::detachObject(const std::string& name) {
  Impl& w = *impl_;
  Body& body = w.bodies[static_cast<std::size_t>(w.objectIndex(name, "name"))];
  require(body.kind == BodyKind::Attached, "name", "object '" + name + "' is not attached");
  body.kind = BodyKind::Static;
  body.link = -1;
  body.pose = body.world;
  for (const std::string& touch : body.touch_added) w.acm.setAllowed(name, touch, false);
  body.touch_added.clear();
  w.place(body);
  w.index_dirty = true;
}

AllowedCollisionMatrix& CollisionWorld::allowed() {
  return impl_->acm;  // edits bump acm.version(), which ensureIndex() compares
}

const AllowedCollisionMatrix& CollisionWorld::allowed() const { return impl_->acm; }

void CollisionWorld::setState(const Eigen::VectorXd& q, double gripper_opening) {
  Impl& w = *impl_;
  w.model->requireConfiguration(q, "q");
  require(std::isfinite(gripper_opening), "gripper_opening", "must be finite");
  forwardKinematics(*w.model, w.data, q, gripper_opening);
  w.placeMoving();
}

Pose CollisionWorld::linkPose(const std::string& link) const {
  const int index = impl_->model->robot().findLink(link);
  require(index >= 0, "link", "no robot link named '" + link + "'");
  return impl_->linkWorld(index);
}

Pose CollisionWorld::objectPose(const std::string& name) const {
  return impl_->bodies[static_cast<std::size_t>(impl_->objectIndex(name, "name"))].world;
}

CollisionResult CollisionWorld::check(const CollisionRequest& request) const { return impl_->check(request); }

bool CollisionWorld::inCollision() const { return impl_->inCollision(); }

}  // namespace decant
