#include "decant/model/container_writer.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace decant {

namespace {

/// Magnitudes written in fixed notation ("40", "0.0345"); others get an exponent ("1e-05").
constexpr double kFixedFrom = 1e-4;
constexpr double kFixedBelow = 1e15;
/// Significant digits that always read back to the same double.
constexpr int kMaxDigits = 17;

/// Lines of the mouth's points are wrapped before this column.
constexpr std::size_t kLineWidth = 100;

/// Largest |R(2,0)| below which roll and yaw are recovered separately (away from pitch = +-pi/2).
constexpr double kGimbalLimit = 1.0 - 1e-12;

/// URDF roll, pitch, yaw of a rotation (R = Rz(yaw) Ry(pitch) Rx(roll)), the inverse of rpyToMatrix.
Vec3 matrixToRpy(const Eigen::Matrix3d& r) {
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  if (std::abs(sp) < kGimbalLimit) return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
  // Gimbal lock: only roll -+ yaw is defined; put it all in yaw.
  return {0.0, pitch, std::atan2(-r(0, 1), r(1, 1))};
}

std::string number(double value, const char* field) {
  if (!std::isfinite(value)) throw InvalidArgument("model", std::string(field) + " is not finite");
  return shortestDecimal(value);
}

std::string vec3(const Vec3& v, const char* field) {
  std::string out(1, '[');  // appended piecewise: GCC 12 warns (-Wrestrict) on "[" + std::string
  out.append(number(v.x(), field)).append(", ").append(number(v.y(), field)).append(", ");
  return out.append(number(v.z(), field)).append("]");
}

/// `text` as a YAML scalar: plain when it is a simple word, else double-quoted with escapes.
std::string scalar(const std::string& text) {
  bool plain = !text.empty();
  for (const char c : text)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) plain = false;
  if (plain && !std::isdigit(static_cast<unsigned char>(text[0])) && text[0] != '-' && text[0] != '.') return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string shapeGeometry(const Shape& shape) {
  switch (shape.type) {
    case Shape::Type::Box:
      return "box: {size: " + vec3(shape.size, "collision box size") + "}";
    case Shape::Type::Sphere:
      return "sphere: {radius: " + number(shape.radius(), "collision sphere radius") + "}";
    case Shape::Type::Cylinder:
    case Shape::Type::Capsule:
      return std::string(toString(shape.type)) + ": {radius: " + number(shape.radius(), "collision radius") +
             ", length: " + number(shape.length(), "collision length") + "}";
  }
  return {};
}

/// `value` with `digits` significant digits: fixed notation between kFixedFrom and kFixedBelow.
std::string withDigits(double value, int digits) {
  const double magnitude = std::abs(value);
  char text[400];
  if (magnitude >= kFixedFrom && magnitude < kFixedBelow) {
    const int exponent = static_cast<int>(std::floor(std::log10(magnitude)));
    std::snprintf(text, sizeof text, "%.*f", std::max(0, digits - 1 - exponent), value);
  } else {
    std::snprintf(text, sizeof text, "%.*g", digits, value);
  }
  return text;
}

/// The shortest decimal text of `radians` in degrees that the reader's deg2rad turns back into `radians`.
std::string degrees(double radians) {
  if (!std::isfinite(radians)) throw InvalidArgument("model", "initial_pouring_angle is not finite");
  const double value = rad2deg(radians);
  if (value == 0.0) return "0";
  for (int digits = 1; digits <= kMaxDigits; ++digits) {
    const std::string text = withDigits(value, digits);
    if (deg2rad(std::strtod(text.c_str(), nullptr)) == radians) return text;
  }
  return shortestDecimal(value);  // no decimal maps back exactly: the nearest
}

}  // namespace

std::string shortestDecimal(double value) {
  if (value == 0.0) return "0";  // also -0
  for (int digits = 1; digits < kMaxDigits; ++digits) {
    const std::string text = withDigits(value, digits);
    if (std::strtod(text.c_str(), nullptr) == value) return text;
  }
  return withDigits(value, kMaxDigits);
}

std::string containerYaml(const ContainerModel& model, const ContainerYamlOptions& options) {
  if (model.name.empty()) throw InvalidArgument("model", "has no name");
  if (model.mouth.empty()) throw InvalidArgument("model", "has no mouth points");
  if (model.collision.empty()) throw InvalidArgument("model", "has no collision shapes");
  if (!model.inner.profile.empty())
    throw InvalidArgument("model", "has a revolved inner profile, which the explicit fields cannot hold");
  std::ostringstream out;
  if (!options.comment.empty()) {
    std::istringstream lines(options.comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  }
  out << "name: " << scalar(model.name) << '\n';
  out << "role: " << (model.role == ContainerRole::Source ? "source" : "receiver") << '\n';
  if (!options.description.empty()) out << "description: " << scalar(options.description) << '\n';
  out << "empty_mass: " << number(model.empty_mass, "empty_mass") << '\n';
  out << "initial_pouring_angle_deg: " << degrees(model.initial_pouring_angle) << '\n';
  if (model.graspable) {
    out << "graspable:\n";
    out << "  p1: " << vec3(model.graspable->p1, "graspable.p1") << '\n';
    out << "  p2: " << vec3(model.graspable->p2, "graspable.p2") << '\n';
    out << "  width: " << number(model.graspable->width, "graspable.width") << '\n';
  }
  if (model.handle) {
    const GraspHandle& h = *model.handle;
    out << "handle:\n";
    out << "  p1: " << vec3(h.bar.p1, "handle.p1") << '\n';
    out << "  p2: " << vec3(h.bar.p2, "handle.p2") << '\n';
    out << "  width: " << number(h.bar.width, "handle.width") << '\n';
    out << "  approach: " << vec3(h.approach, "handle.approach") << '\n';
    out << "  window_deg: " << degrees(h.window) << '\n';
  }
  // The mouth's points in one flow sequence, wrapped before kLineWidth columns like the shipped files.
  out << "mouth:\n";
  std::string line = "  points: [";
  const std::string indent(line.size(), ' ');
  for (std::size_t i = 0; i < model.mouth.size(); ++i) {
    const std::string point = vec3(model.mouth[i], "mouth") + (i + 1 == model.mouth.size() ? "]" : ",");
    if (line.size() + point.size() + 1 > kLineWidth && line != "  points: [") {
      out << line << '\n';
      line = indent;
    } else if (line != "  points: [") {
      line += ' ';
    }
    line += point;
  }
  out << line << '\n';
  out << "collision:\n";
  for (const CollisionShape& c : model.collision) {
    out << "  - {name: " << scalar(c.name) << ", " << shapeGeometry(c.shape)
        << ", position: " << vec3(c.origin.translation(), "collision position");
    if (!c.origin.linear().isIdentity(0.0)) out << ", rpy: " << vec3(matrixToRpy(c.origin.linear()), "collision rpy");
    out << "}\n";
  }
  out << "inner:\n";
  if (model.inner.footprint.empty()) {
    out << "  radius: " << number(model.inner.radius, "inner.radius") << '\n';
  } else {
    out << "  footprint: [";
    for (std::size_t i = 0; i < model.inner.footprint.size(); ++i) {
      const Eigen::Vector2d& p = model.inner.footprint[i];
      out << (i == 0 ? "" : ", ") << "[" << number(p.x(), "inner.footprint") << ", " << number(p.y(), "inner.footprint")
          << "]";
    }
    out << "]\n";
  }
  if (model.inner.bottom != 0.0) out << "  bottom: " << number(model.inner.bottom, "inner.bottom") << '\n';
  out << "  height: " << number(model.inner.height, "inner.height") << '\n';
  out << "  mouth_opening: " << number(model.inner.mouth_opening, "inner.mouth_opening") << '\n';
  return out.str();
}

}  // namespace decant
