#include "yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace decant::detail {

namespace {
/// Quaternions farther than this from unit norm are refused (issue 2: "normalize within 1e-6").
constexpr double kQuaternionNormTolerance = 1e-6;

/// Bytes of a value quoted in a message at most: a hostile 60 KB scalar is not echoed whole.
constexpr std::size_t kMaxQuotedBytes = 64;

/// Text as quoted in a message: cut after kMaxQuotedBytes bytes, saying how long it was.
std::string excerpt(const std::string& text) {
  if (text.size() <= kMaxQuotedBytes) return text;
  return text.substr(0, kMaxQuotedBytes) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "'" + excerpt(node.Scalar()) + "'";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a mapping";
    default: return "nothing";
  }
}

/// 1-based line of a mark, or 0 when it has none.
int lineOf(const YAML::Mark& mark) { return mark.is_null() ? 0 : mark.line + 1; }

/// A number as messages print it: 10, 0.25, 1e+100.
std::string format(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// "has 300 shapes; at most 256 allowed", "is 5000 bytes long; at most 4096 allowed".
std::string tooMany(std::size_t count, const std::string& what, std::size_t max) {
  return "has " + std::to_string(count) + " " + what + "; at most " + std::to_string(max) + " allowed";
}
std::string tooLong(std::size_t bytes, std::size_t max) {
  return "is " + std::to_string(bytes) + " bytes long; at most " + std::to_string(max) + " allowed";
}

/// How a mapping key reads in messages and compares with its siblings: the text of a scalar,
/// the flow form of anything else.
std::string keyText(const YAML::Node& key) {
  if (key.IsScalar()) return key.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << key;
  return out.c_str();
}

/// Refuses a mapping anywhere in the document that repeats a key (yaml-cpp keeps both entries and
/// answers a lookup with the first, so the second would be dropped without a word), and any key
/// longer than max_key_bytes. Walks each collection once (an alias shares its anchor's node, so
/// repeated aliases cost nothing more) and without recursion, in document order so that the first
/// duplicate is the one reported.
void requireUniqueKeys(const YAML::Node& root, const std::string& file, std::size_t max_key_bytes) {
  struct Pending {
    YAML::Node node;
    std::string path;
  };
  std::vector<Pending> stack{{root, ""}};
  std::unordered_map<std::size_t, std::vector<YAML::Node>> visited;  // by mark position, then identity
  while (!stack.empty()) {
    Pending item = std::move(stack.back());
    stack.pop_back();
    const YAML::Node& node = item.node;
    if (!node.IsMap() && !node.IsSequence()) continue;
    const YAML::Mark mark = node.Mark();
    if (!mark.is_null()) {
      auto& same_place = visited[static_cast<std::size_t>(mark.pos)];
      bool seen = false;
      for (const YAML::Node& other : same_place) seen = seen || other.is(node);
      if (seen) continue;
      same_place.push_back(node);
    }
    std::vector<Pending> children;
    if (node.IsSequence()) {
      std::size_t index = 0;
      for (const auto& element : node) children.push_back({element, item.path + "[" + std::to_string(index++) + "]"});
    } else {
      std::unordered_map<std::string, int> first_line;
      for (const auto& entry : node) {
        const std::string key = keyText(entry.first);
        const int line = lineOf(entry.first.Mark());
        if (key.size() > max_key_bytes) throw ModelError(file, line, item.path, "a key " + tooLong(key.size(), max_key_bytes));
        const std::string path = item.path.empty() ? key : item.path + "." + key;
        const auto [first, inserted] = first_line.emplace(key, line);
        if (!inserted)
          throw ModelError(file, line, path,
                           "duplicate key '" + key + "' (first at line " + std::to_string(first->second) + ")");
        children.push_back({entry.first, path});  // a complex key may hold a mapping itself
        children.push_back({entry.second, path});
      }
    }
    for (auto child = children.rbegin(); child != children.rend(); ++child) stack.push_back(std::move(*child));
  }
}
}  // namespace

/// What every field of one document shares: its file name and the limits it is read under.
struct YamlField::Document {
  std::string file;
  ModelLimits limits;
  double max_length = 0.0;  ///< limits.max_length or limits.max_scene_length.
};

YamlField::YamlField(YAML::Node node, std::shared_ptr<const Document> document, std::string path)
    : node_(std::move(node)), document_(std::move(document)), path_(std::move(path)),
      read_keys_(std::make_shared<std::set<std::string>>()) {}

YamlField YamlField::parse(const std::string& text, const std::string& file, const ModelLimits& limits,
                           LengthBound lengths) {
  requireValidModelLimits(limits);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ModelError(file, lineOf(e.mark), "", "YAML syntax error: " + e.msg);
  }
  requireUniqueKeys(root, file, limits.max_name_bytes);
  auto document = std::make_shared<Document>();
  document->file = file;
  document->limits = limits;
  document->max_length = lengths == LengthBound::Scene ? limits.max_scene_length : limits.max_length;
  return YamlField(root, std::move(document), "");
}

YamlField YamlField::load(const std::string& path, const ModelLimits& limits, LengthBound lengths) {
  std::ifstream in(path);
  if (!in) throw ModelError(path, 0, "", "cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path, limits, lengths);
}

const std::string& YamlField::file() const { return document_->file; }

const ModelLimits& YamlField::limits() const { return document_->limits; }

double YamlField::maxLength() const { return document_->max_length; }

int YamlField::line() const { return lineOf(node_.Mark()); }

void YamlField::fail(const std::string& reason) const { throw ModelError(file(), line(), path_, reason); }

void YamlField::requireMap() const {
  if (!node_.IsMap()) fail("expected a mapping, got " + describe(node_));
}

bool YamlField::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

std::optional<YamlField> YamlField::optional(const std::string& key) const {
  requireMap();
  read_keys_->insert(key);
  const YAML::Node child = node_[key];
  if (!child) return std::nullopt;
  return YamlField(child, document_, path_.empty() ? key : path_ + "." + key);
}

YamlField YamlField::required(const std::string& key) const {
  auto child = optional(key);
  if (!child) throw ModelError(file(), line(), path_.empty() ? key : path_ + "." + key, "missing required field");
  if (child->node_.IsNull()) child->fail("value is empty");
  return *child;
}

std::vector<YamlField> YamlField::elements() const { return elements(limits().max_points, "entries"); }

std::vector<YamlField> YamlField::elements(std::size_t max, const std::string& what) const {
  if (!node_.IsSequence()) fail("expected a sequence, got " + describe(node_));
  if (node_.size() > max) fail(tooMany(node_.size(), what, max));
  std::vector<YamlField> out;
  out.reserve(node_.size());
  for (std::size_t i = 0; i < node_.size(); ++i)
    out.push_back(YamlField(node_[i], document_, path_ + "[" + std::to_string(i) + "]"));
  return out;
}

void YamlField::finish() const {
  requireMap();
  for (const auto& entry : node_) {
    const std::string key = keyText(entry.first);
    if (read_keys_->count(key) == 0) {
      const int key_line = lineOf(entry.first.Mark());
      throw ModelError(file(), key_line > 0 ? key_line : line(), path_.empty() ? key : path_ + "." + key,
                       "unknown field");
    }
  }
}

double YamlField::number() const {
  if (!node_.IsScalar()) fail("expected a number, got " + describe(node_));
  double value = 0.0;
  // yaml-cpp accepts .nan/.inf; refuse them here with a clear reason.
  try {
    value = node_.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, got " + describe(node_));
  }
  if (std::isnan(value)) fail("NaN is not allowed");
  if (!std::isfinite(value)) fail("infinite values are not allowed");
  return value;
}

double YamlField::positive() const {
  const double value = number();
  if (!(value > 0.0)) fail("must be positive, got " + format(value));
  return value;
}

double YamlField::nonNegative() const {
  const double value = number();
  if (value < 0.0) fail("must not be negative, got " + format(value));
  return value;
}

double YamlField::bounded(bool zero_allowed, double max, const std::string& unit) const {
  const double value = zero_allowed ? nonNegative() : positive();
  if (value > max) fail("must be at most " + format(max) + (unit.empty() ? "" : " " + unit) + ", got " + format(value));
  return value;
}

double YamlField::positiveAtMost(double max, const std::string& unit) const { return bounded(false, max, unit); }

double YamlField::nonNegativeAtMost(double max, const std::string& unit) const { return bounded(true, max, unit); }

double YamlField::length() const { return positiveAtMost(maxLength(), "m"); }

double YamlField::nonNegativeLength() const { return nonNegativeAtMost(maxLength(), "m"); }

double YamlField::coordinate() const {
  const double value = number();
  if (std::abs(value) > maxLength())
    fail("must be within [-" + format(maxLength()) + ", " + format(maxLength()) + "] m, got " + format(value));
  return value;
}

double YamlField::mass() const { return positiveAtMost(limits().max_mass, "kg"); }

double YamlField::nonNegativeMass() const { return nonNegativeAtMost(limits().max_mass, "kg"); }

long YamlField::integer(long lo, long hi) const {
  const double value = number();
  if (value != std::floor(value)) fail("expected an integer, got " + format(value));
  if (value < static_cast<double>(lo) || value > static_cast<double>(hi))
    fail("must be within [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + format(value));
  return static_cast<long>(value);
}

std::string YamlField::string() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) fail("expected a non-empty string, got " + describe(node_));
  if (node_.Scalar().size() > limits().max_name_bytes) fail(tooLong(node_.Scalar().size(), limits().max_name_bytes));
  return node_.Scalar();
}

std::string YamlField::text() const {
  if (node_.IsNull()) return "";
  if (!node_.IsScalar()) fail("expected text, got " + describe(node_));
  if (node_.Scalar().size() > limits().max_name_bytes) fail(tooLong(node_.Scalar().size(), limits().max_name_bytes));
  return node_.Scalar();
}

std::string YamlField::oneOf(const std::vector<std::string>& words) const {
  const std::string value = string();
  std::string list;
  for (const auto& word : words) {
    if (word == value) return value;
    list += (list.empty() ? "" : ", ") + word;
  }
  fail("must be one of " + list + "; got '" + excerpt(value) + "'");
}

std::vector<double> YamlField::numberList() const {
  std::vector<double> values;
  for (const auto& element : elements()) values.push_back(element.number());
  return values;
}

std::vector<double> YamlField::numbers(std::size_t n) const {
  const auto items = elements();
  if (items.size() != n)
    fail("expected " + std::to_string(n) + " numbers, got " + std::to_string(items.size()));
  std::vector<double> values;
  for (const auto& element : items) values.push_back(element.number());
  return values;
}

Vec3 YamlField::vec3() const {
  const auto v = numbers(3);
  // A direction is normalised where it is read: a huge component would overflow its norm.
  for (const double c : v)
    if (std::abs(c) > kMaxDirectionComponent)
      fail("each component must be at most " + std::to_string(static_cast<int>(kMaxDirectionComponent)) +
           " in magnitude (a direction, normalised when read)");
  return Vec3(v[0], v[1], v[2]);
}

namespace {
/// The three elements of a 3-vector, each read by `read`.
template <typename Read>
Vec3 readThree(const YamlField& field, Read read) {
  const auto items = field.elements();
  if (items.size() != 3) field.fail("expected 3 numbers, got " + std::to_string(items.size()));
  return Vec3(read(items[0]), read(items[1]), read(items[2]));
}
}  // namespace

Vec3 YamlField::position() const {
  return readThree(*this, [](const YamlField& f) { return f.coordinate(); });
}

Vec3 YamlField::lengths() const {
  return readThree(*this, [](const YamlField& f) { return f.length(); });
}

Pose readPose(const YamlField& owner) {
  Vec3 position = Vec3::Zero();
  if (auto p = owner.optional("position")) position = p->position();
  const auto rpy = owner.optional("rpy");
  const auto quat = owner.optional("quat_xyzw");
  if (rpy && quat) quat->fail("give either rpy or quat_xyzw, not both");
  if (quat) {
    const auto q = quat->numbers(4);
    Eigen::Quaterniond orientation(q[3], q[0], q[1], q[2]);
    const double norm = orientation.norm();
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      std::ostringstream reason;
      reason.precision(9);
      reason << "quaternion is not unit length (norm " << norm << ", tolerance " << kQuaternionNormTolerance << ")";
      quat->fail(reason.str());
    }
    return makePose(position, orientation);
  }
  if (rpy) return makePose(position, rpy->vec3());
  return makePose(position, Vec3::Zero().eval());
}

CollisionShape readShape(const YamlField& entry) {
  entry.requireMap();
  CollisionShape out;
  out.name = entry.required("name").string();
  static const char* kTypes[] = {"box", "sphere", "cylinder", "capsule"};
  int found = 0;
  for (const char* type : kTypes) {
    auto geometry = entry.optional(type);
    if (!geometry) continue;
    ++found;
    geometry->requireMap();
    const std::string kind = type;
    if (kind == "box") {
      const Vec3 s = geometry->required("size").lengths();
      out.shape = Shape::box(s.x(), s.y(), s.z());
    } else if (kind == "sphere") {
      out.shape = Shape::sphere(geometry->required("radius").length());
    } else {
      const double radius = geometry->required("radius").length();
      const double length = geometry->required("length").length();
      out.shape = kind == "cylinder" ? Shape::cylinder(radius, length) : Shape::capsule(radius, length);
    }
    geometry->finish();
  }
  if (found != 1) entry.fail("a shape needs exactly one of box, sphere, cylinder, capsule");
  out.origin = readPose(entry);
  entry.finish();
  return out;
}

std::vector<CollisionShape> readShapes(const YamlField& sequence) {
  std::vector<CollisionShape> shapes;
  std::set<std::string> names;
  for (const auto& entry : sequence.elements(sequence.limits().max_shapes, "shapes")) {
    CollisionShape shape = readShape(entry);
    if (!names.insert(shape.name).second) entry.required("name").fail("duplicate shape name '" + shape.name + "'");
    shapes.push_back(std::move(shape));
  }
  return shapes;
}

void requireNameMatchesFile(const YamlField& name_field, const std::string& name) {
  const std::filesystem::path file(name_field.file());
  if (file.extension() == ".yaml" && file.stem().string() != name)
    name_field.fail("name '" + name + "' differs from the file name '" + file.filename().string() + "'");
}

}  // namespace decant::detail
