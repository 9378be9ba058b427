#pragma once
// Strict reading of model YAML (internal to the model layer): every value is checked (finite,
// positive, unit quaternion, and within ModelLimits: every length, mass, count and name), every
// failure throws ModelError with file, line and field path, parse() refuses a key given twice in
// one mapping, and finish() refuses keys that nobody read, so a typo never silently drops a value.

#include "decant/model/model_error.hpp"
#include "decant/model/model_limits.hpp"
#include "decant/model/shape.hpp"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace decant::detail {

/// Largest magnitude of a direction's component in a model file (ours): any direction is written
/// with components of order one, and one of 1e308 would overflow the norm it is divided by.
constexpr double kMaxDirectionComponent = 1000.0;

/// Which of ModelLimits' length bounds a document's lengths and coordinates are held to.
enum class LengthBound {
  Model,  ///< ModelLimits::max_length: a container, a material, a robot description.
  Scene,  ///< ModelLimits::max_scene_length: a scene, in the world frame.
};

/// One node of a YAML document with its location and the limits its document is read under.
class YamlField {
public:
  /// Parses text as a document read under `limits` (lengths bounded as `lengths` says); throws
  /// ModelError with the parser's line on syntax errors, with the second occurrence's line when
  /// any mapping in it repeats a key, and for a key longer than limits.max_name_bytes.
  static YamlField parse(const std::string& text, const std::string& file, const ModelLimits& limits = {},
                         LengthBound lengths = LengthBound::Model);
  /// Reads a file and parses it; throws ModelError when the file cannot be read.
  static YamlField load(const std::string& path, const ModelLimits& limits = {},
                        LengthBound lengths = LengthBound::Model);

  /// Throws ModelError for this node.
  [[noreturn]] void fail(const std::string& reason) const;
  /// Dotted path of this node.
  const std::string& path() const { return path_; }
  /// File name for messages.
  const std::string& file() const;
  /// 1-based line of this node.
  int line() const;
  /// The limits the document is read under.
  const ModelLimits& limits() const;
  /// The bound of every length and |coordinate| in this document [m].
  double maxLength() const;

  /// True when this is a mapping that has key.
  bool has(const std::string& key) const;
  /// The value at key; throws "missing" if absent. Marks key as read.
  YamlField required(const std::string& key) const;
  /// The value at key if present. Marks key as read.
  std::optional<YamlField> optional(const std::string& key) const;
  /// Elements of a sequence of at most limits().max_points entries; throws unless this is one.
  std::vector<YamlField> elements() const;
  /// Elements of a sequence of at most `max` entries; `what` names them in the message ("shapes").
  std::vector<YamlField> elements(std::size_t max, const std::string& what) const;
  /// Refuses any mapping key that was not read; call after reading a mapping.
  void finish() const;
  /// Requires this node to be a mapping.
  void requireMap() const;

  /// A finite number.
  double number() const;
  /// A finite number > 0.
  double positive() const;
  /// A finite number >= 0.
  double nonNegative() const;
  /// A finite number in (0, max]; `unit` follows the numbers in messages ("kg/m^3", "" for none).
  double positiveAtMost(double max, const std::string& unit) const;
  /// A finite number in [0, max]; see positiveAtMost.
  double nonNegativeAtMost(double max, const std::string& unit) const;
  /// A length in (0, maxLength()] [m].
  double length() const;
  /// A length in [0, maxLength()] [m].
  double nonNegativeLength() const;
  /// A coordinate with |value| <= maxLength() [m].
  double coordinate() const;
  /// A mass in (0, limits().max_mass] [kg].
  double mass() const;
  /// A mass in [0, limits().max_mass] [kg].
  double nonNegativeMass() const;
  /// An integer within [lo, hi].
  long integer(long lo, long hi) const;
  /// A non-empty string of at most limits().max_name_bytes bytes.
  std::string string() const;
  /// Free text (a description): a scalar of at most limits().max_name_bytes bytes; empty when null.
  std::string text() const;
  /// One of the given words; the error lists them.
  std::string oneOf(const std::vector<std::string>& words) const;
  /// A sequence of exactly n finite numbers.
  std::vector<double> numbers(std::size_t n) const;
  /// A sequence of finite numbers of any length (up to limits().max_points).
  std::vector<double> numberList() const;
  /// A direction [x, y, z]: finite numbers of magnitude at most kMaxDirectionComponent (positions
  /// are position()).
  Vec3 vec3() const;
  /// A position [x, y, z] of coordinates [m].
  Vec3 position() const;
  /// Three lengths [x, y, z], e.g. a box's full extents [m].
  Vec3 lengths() const;

private:
  struct Document;
  YamlField(YAML::Node node, std::shared_ptr<const Document> document, std::string path);
  /// A finite number in [0, max] (zero_allowed) or (0, max]; messages give the bound with its unit.
  double bounded(bool zero_allowed, double max, const std::string& unit) const;

  YAML::Node node_;
  std::shared_ptr<const Document> document_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_keys_;
};

/// Reads `position` (coordinates within the document's length bound), and at most one of `rpy` or
/// `quat_xyzw`, from a mapping (identity when absent).
/// Quaternions within 1e-6 of unit norm are normalised; others are refused.
Pose readPose(const YamlField& owner);
/// Reads one shape entry: `name`, one of box/sphere/cylinder/capsule (lengths within the document's
/// bound), optional pose; finishes it.
CollisionShape readShape(const YamlField& entry);
/// Reads a sequence of at most limits().max_shapes shape entries; names must be unique within it.
std::vector<CollisionShape> readShapes(const YamlField& sequence);
/// Requires the file's base name (without .yaml) to equal the model's name.
void requireNameMatchesFile(const YamlField& name_field, const std::string& name);

}  // namespace decant::detail
