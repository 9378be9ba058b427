#pragma once
// Strict reading of model YAML (internal to the model layer): every value is checked (finite,
// positive, unit quaternion), every failure throws ModelError with file, line and field path,
// parse() refuses a key given twice in one mapping, and finish() refuses keys that nobody read, so
// a typo never silently drops a value.

#include "decant/model/model_error.hpp"
#include "decant/model/shape.hpp"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace decant::detail {

/// One node of a YAML document with its location, for checked reads.
class YamlField {
public:
  /// Wraps `node` found at dotted `path` in `file`.
  YamlField(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);

  /// Parses text as a document; throws ModelError with the parser's line on syntax errors, and
  /// with the second occurrence's line when any mapping in it repeats a key.
  static YamlField parse(const std::string& text, const std::string& file);
  /// Reads a file and parses it; throws ModelError when the file cannot be read.
  static YamlField load(const std::string& path);

  /// Throws ModelError for this node.
  [[noreturn]] void fail(const std::string& reason) const;
  /// Dotted path of this node.
  const std::string& path() const { return path_; }
  /// File name for messages.
  const std::string& file() const { return *file_; }
  /// 1-based line of this node.
  int line() const;

  /// True when this is a mapping that has key.
  bool has(const std::string& key) const;
  /// The value at key; throws "missing" if absent. Marks key as read.
  YamlField required(const std::string& key) const;
  /// The value at key if present. Marks key as read.
  std::optional<YamlField> optional(const std::string& key) const;
  /// Elements of a sequence; throws unless this is a sequence.
  std::vector<YamlField> elements() const;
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
  /// An integer within [lo, hi].
  long integer(long lo, long hi) const;
  /// A non-empty string.
  std::string string() const;
  /// One of the given words; the error lists them.
  std::string oneOf(const std::vector<std::string>& words) const;
  /// A sequence of exactly n finite numbers.
  std::vector<double> numbers(std::size_t n) const;
  /// A sequence of finite numbers of any length.
  std::vector<double> numberList() const;
  /// A 3-vector [x, y, z].
  Vec3 vec3() const;

private:
  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_keys_;
};

/// Reads `position`, and at most one of `rpy` or `quat_xyzw`, from a mapping (identity when absent).
/// Quaternions within 1e-6 of unit norm are normalised; others are refused.
Pose readPose(const YamlField& owner);
/// Reads one shape entry: `name`, one of box/sphere/cylinder/capsule, optional pose; finishes it.
CollisionShape readShape(const YamlField& entry);
/// Reads a sequence of shape entries; names must be unique within it.
std::vector<CollisionShape> readShapes(const YamlField& sequence);
/// Requires the file's base name (without .yaml) to equal the model's name.
void requireNameMatchesFile(const YamlField& name_field, const std::string& name);

}  // namespace decant::detail
