#include "decant/model/inner_volume.hpp"

#include "decant/core/error.hpp"
#include "decant/core/pose.hpp"
#include "decant/core/units.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace decant {

namespace {

/// Sub-samples per cell side when measuring the part of a cell inside the footprint.
constexpr int kSubsamples = 8;
/// Below this spread of u.p over a cell [m] the column is evaluated at its centre (upright).
constexpr double kPointSpread = 1e-9;
/// Smallest |u_z| used in the column formulas (a horizontal container).
constexpr double kMinSlope = 1e-12;
/// Quadrature points of the weir-width integral.
constexpr int kWeirSamples = 32;
/// Coarse tilt samples of onsetTilt before its bisection.
constexpr int kOnsetScan = 64;
/// Mouths with at most this many points are handled without heap allocation.
constexpr std::size_t kMouthBuffer = 128;

bool insidePolygon(const std::vector<Eigen::Vector2d>& polygon, double x, double y) {
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > y) != (b.y() > y) && x < (b.x() - a.x()) * (y - a.y()) / (b.y() - a.y()) + a.x()) inside = !inside;
  }
  return inside;
}

double polygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
    twice += polygon[j].x() * polygon[i].y() - polygon[i].x() * polygon[j].y();
  return 0.5 * std::abs(twice);
}

// A column z in [0, H] below the plane u.p = level has the length g(t) = clamp(t / a, 0, H),
// a = |u_z|, t = level - u_x x - u_y y + max(0, -u_z) H (u_z > 0: the bottom part [0, g];
// u_z < 0: the top part [H - g, H]). Averaging over a cell, t spreads uniformly over
// [t - half, t + half]; G and K are the antiderivatives of g and g^2 / 2, so the averages are
// exact differences and stay smooth even for a horizontal container (a -> 0, g a step).
inline double columnLength(double t, double a, double h) { return std::clamp(t / a, 0.0, h); }
inline double columnLengthIntegral(double t, double a, double h) {
  if (t <= 0.0) return 0.0;
  if (t <= a * h) return t * t / (2.0 * a);
  return h * t - 0.5 * a * h * h;
}
inline double columnMomentIntegral(double t, double a, double h) {
  if (t <= 0.0) return 0.0;
  if (t <= a * h) return t * t * t / (6.0 * a * a);
  return a * h * h * h / 6.0 + 0.5 * h * h * (t - a * h);
}

/// The column of a revolved inner profile ((r, z) points, z not decreasing) at distance rho from
/// the axis: the heights where the profile is at least rho wide, as [z0, z0 + h]. A profile that
/// widens and then narrows (a bottle's shoulder) gives one interval; one that bulges twice gives
/// the span from the first to the last height (the loader refuses such profiles). False when the
/// profile is nowhere that wide.
bool profileColumn(const std::vector<Eigen::Vector2d>& profile, double rho, double& z0, double& h) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    const Eigen::Vector2d& a = profile[i];
    const Eigen::Vector2d& b = profile[i + 1];
    const bool in_a = a.x() >= rho, in_b = b.x() >= rho;
    if (!in_a && !in_b) continue;
    double za = a.y(), zb = b.y();
    if (in_a != in_b) {  // the crossing of r = rho
      const double z = a.y() + (rho - a.x()) / (b.x() - a.x()) * (b.y() - a.y());
      (in_a ? zb : za) = z;
    }
    lo = std::min(lo, za);
    hi = std::max(hi, zb);
  }
  if (!(hi > lo)) return false;
  z0 = lo;
  h = hi - lo;
  return true;
}

}  // namespace

/// The per-rotation quantities of the column formulas.
struct InnerVolume::Frame {
  Vec3 u;             // up in the container frame
  double a = 1.0;     // max(|u_z|, kMinSlope)
  double uz = 0.0;     // u_z, signed
  double half = 0.0;  // half the spread of u.p over one cell
  bool down = false;  // u_z < 0: the held part of a column is its top
};

/// t of the column formulas for a cell's column at `level`: level - u.(x, y, z0), plus |u_z| h
/// when the container is upside down (the held part of the column is then its top).
double InnerVolume::columnOffset(double level, const Frame& f, const Cell& c) {
  return level - f.u.x() * c.x - f.u.y() * c.y - f.uz * c.z0 + (f.down ? f.a * c.h : 0.0);
}

InnerVolume::InnerVolume(const ContainerModel& container, InnerVolumeOptions options) {
  const InnerGeometry& inner = container.inner;
  require(options.cells >= 4, "options.cells", "must be at least 4");
  require(std::isfinite(inner.height) && inner.height > 0.0, "container.inner", "height must be positive");
  const bool polygon = inner.footprint.size() >= 3;
  const bool revolved = !inner.profile.empty();
  if (revolved) {
    require(inner.profile.size() >= 2 && inner.footprint.empty(), "container.inner",
            "a profile needs at least 2 points and no footprint");
    for (std::size_t i = 0; i < inner.profile.size(); ++i) {
      require(inner.profile[i].allFinite() && inner.profile[i].x() >= 0.0, "container.inner",
              "profile radii must be finite and >= 0");
      require(i == 0 || inner.profile[i].y() >= inner.profile[i - 1].y(), "container.inner",
              "profile heights must not decrease");
    }
    double widest = 0.0;
    for (const auto& p : inner.profile) widest = std::max(widest, p.x());
    require(widest > 0.0, "container.inner", "profile has no width");
    radius_ = widest;
    area_ = kPi * radius_ * radius_;
  } else if (polygon) {
    for (const auto& p : inner.footprint) require(p.allFinite(), "container.inner", "footprint is not finite");
    footprint_ = inner.footprint;
    area_ = polygonArea(footprint_);
    require(area_ > 1e-12, "container.inner", "footprint has no area");
  } else {
    require(inner.footprint.empty(), "container.inner", "footprint needs at least 3 points");
    require(std::isfinite(inner.radius) && inner.radius > 0.0, "container.inner",
            "needs a positive radius or a footprint polygon");
    radius_ = inner.radius;
    area_ = kPi * radius_ * radius_;
  }
  require(!container.mouth.empty(), "container.mouth", "is empty");
  require(std::isfinite(inner.bottom), "container.inner", "bottom is not finite");
  height_ = inner.height;
  bottom_ = inner.bottom;
  mouth_opening_ = std::isfinite(inner.mouth_opening) ? std::max(0.0, inner.mouth_opening) : 0.0;

  // The footprint grid: cells of the bounding square, each measured by sub-samples; the areas are
  // then scaled so that they sum to the exact footprint area.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double side = 2.0 * radius_;
  if (polygon) {
    Eigen::Vector2d lo = footprint_.front(), hi = footprint_.front();
    for (const auto& p : footprint_) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    centre = 0.5 * (lo + hi);
    side = (hi - lo).maxCoeff();
  }
  const int n = options.cells;
  cell_size_ = side / n;
  const double sub = cell_size_ / kSubsamples;
  double measured = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x0 = centre.x() - 0.5 * side + i * cell_size_;
      const double y0 = centre.y() - 0.5 * side + j * cell_size_;
      int count = 0;
      double sx = 0.0, sy = 0.0;
      for (int k = 0; k < kSubsamples; ++k) {
        for (int l = 0; l < kSubsamples; ++l) {
          const double x = x0 + (k + 0.5) * sub, y = y0 + (l + 0.5) * sub;
          const bool in = polygon ? insidePolygon(footprint_, x, y) : x * x + y * y <= radius_ * radius_;
          if (!in) continue;
          ++count;
          sx += x;
          sy += y;
        }
      }
      if (count == 0) continue;
      const double a = cell_size_ * cell_size_ * count / (kSubsamples * kSubsamples);
      Cell cell{sx / count, sy / count, a, bottom_, height_};
      if (revolved && !profileColumn(inner.profile, std::hypot(cell.x, cell.y), cell.z0, cell.h)) continue;
      cells_.push_back(cell);
      measured += a;
    }
  }
  require(!cells_.empty() && measured > 0.0, "container.inner", "footprint is smaller than the grid");
  if (!revolved) {  // a prism: every cell a full column, the areas scaled to the exact footprint
    for (Cell& c : cells_) c.area *= area_ / measured;
  }
  capacity_ = 0.0;
  double top = -std::numeric_limits<double>::infinity();
  bottom_ = std::numeric_limits<double>::infinity();
  Vec3 body = Vec3::Zero();  // the inner volume's centroid
  for (const Cell& c : cells_) {
    capacity_ += c.area * c.h;
    body += c.area * c.h * Vec3(c.x, c.y, c.z0 + 0.5 * c.h);
    bottom_ = std::min(bottom_, c.z0);
    top = std::max(top, c.z0 + c.h);
  }
  require(capacity_ > 0.0, "container.inner", "has no volume");
  body /= capacity_;
  height_ = top - bottom_;

  // The mouth, holes in a lid above the inner height counted at the inner height.
  mouth_ = container.mouth;
  for (Vec3& p : mouth_) {
    require(p.allFinite(), "container.mouth", "is not finite");
    p.z() = std::min(p.z(), bottom_ + height_);
  }
  Vec3 normal = Vec3::Zero();  // Newell's method
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < mouth_.size(); ++i) {
    const Vec3& p = mouth_[i];
    const Vec3& q = mouth_[(i + 1) % mouth_.size()];
    normal += Vec3((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()),
                   (p.x() - q.x()) * (p.y() + q.y()));
    mean += p;
  }
  mean /= static_cast<double>(mouth_.size());
  mouth_area_ = 0.5 * normal.norm();
  if (mouth_area_ > 1e-12) {
    mouth_normal_ = normal.normalized();
    if (mouth_normal_.dot(mean - body) < 0.0) mouth_normal_ = -mouth_normal_;
  } else {
    mouth_area_ = 0.0;
    mouth_normal_ = Vec3::UnitZ();
  }
}

double InnerVolume::capacity() const { return capacity_; }
double InnerVolume::footprintArea() const { return area_; }
const std::vector<Vec3>& InnerVolume::mouth() const { return mouth_; }

InnerVolume::Frame InnerVolume::frame(const Eigen::Matrix3d& rotation) const {
  Frame f;
  f.u = rotation.transpose() * Vec3::UnitZ();
  f.a = std::max(std::abs(f.u.z()), kMinSlope);
  f.down = f.u.z() < 0.0;
  f.uz = f.u.z();
  f.half = 0.5 * cell_size_ * (std::abs(f.u.x()) + std::abs(f.u.y()));
  return f;
}

void InnerVolume::levelBounds(const Frame& f, double& lo, double& hi) const {
  // The range of u.p over the prism that encloses every column (the footprint, or the circle of
  // the widest radius, from the lowest column's bottom up by the height), padded by the cell
  // spread: exact for a prism, a bracket for a revolved profile. Cheap: no pass over the cells.
  double smin, smax;
  if (footprint_.empty()) {
    smax = radius_ * std::hypot(f.u.x(), f.u.y());
    smin = -smax;
  } else {
    smin = smax = f.u.x() * footprint_.front().x() + f.u.y() * footprint_.front().y();
    for (const auto& p : footprint_) {
      const double s = f.u.x() * p.x() + f.u.y() * p.y();
      smin = std::min(smin, s);
      smax = std::max(smax, s);
    }
  }
  const double base = f.uz * bottom_, rise = f.uz * height_;
  lo = smin + base + std::min(0.0, rise) - f.half;
  hi = smax + base + std::max(0.0, rise) + f.half;
}

void InnerVolume::volumeAndArea(double level, const Frame& f, double& volume, double& area) const {
  const double a = f.a;
  double v = 0.0, dv = 0.0;
  if (f.half > kPointSpread) {
    const double half = f.half, inv = 1.0 / (2.0 * half);
    for (const Cell& c : cells_) {
      const double t = columnOffset(level, f, c);
      v += c.area * (columnLengthIntegral(t + half, a, c.h) - columnLengthIntegral(t - half, a, c.h));
      dv += c.area * (columnLength(t + half, a, c.h) - columnLength(t - half, a, c.h));
    }
    v *= inv;
    dv *= inv;
  } else {
    for (const Cell& c : cells_) {
      const double t = columnOffset(level, f, c);
      v += c.area * columnLength(t, a, c.h);
      if (t > 0.0 && t < a * c.h) dv += c.area / a;
    }
  }
  volume = v;
  area = dv;
}

double InnerVolume::volumeBelow(double level, const Eigen::Matrix3d& rotation) const {
  require(std::isfinite(level), "level", "is not finite");
  requireRotation(rotation, "rotation");
  double v, dv;
  volumeAndArea(level, frame(rotation), v, dv);
  return v;
}

Vec3 InnerVolume::centroidBelow(double level, const Eigen::Matrix3d& rotation) const {
  require(std::isfinite(level), "level", "is not finite");
  requireRotation(rotation, "rotation");
  const Frame f = frame(rotation);
  const double ux = f.u.x(), uy = f.u.y(), a = f.a;
  const bool smooth = f.half > kPointSpread;
  const double inv = smooth ? 1.0 / (2.0 * f.half) : 0.0;
  double v = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
  for (const Cell& c : cells_) {
    const double t = columnOffset(level, f, c), h = c.h;
    double length, half_square;  // the cell's mean column length and mean of length^2 / 2
    if (smooth) {
      length = (columnLengthIntegral(t + f.half, a, h) - columnLengthIntegral(t - f.half, a, h)) * inv;
      half_square = (columnMomentIntegral(t + f.half, a, h) - columnMomentIntegral(t - f.half, a, h)) * inv;
    } else {
      length = columnLength(t, a, h);
      half_square = 0.5 * length * length;
    }
    if (length <= 0.0) continue;
    // z-moment of the held part: [0, L] above the column's bottom when u_z >= 0, [h - L, h] when u_z < 0.
    const double moment = f.down ? h * length - half_square : half_square;
    v += c.area * length;
    mx += c.area * length * c.x;
    my += c.area * length * c.y;
    mz += c.area * (c.z0 * length + moment);
  }
  if (v <= 0.0) {
    // Nothing below the plane: the limit point, the lowest point of the columns along u (a column's
    // bottom, or its top when the container is upside down).
    const Cell* lowest = &cells_.front();
    double lowest_level = std::numeric_limits<double>::infinity();
    for (const Cell& c : cells_) {
      const double s = ux * c.x + uy * c.y + f.uz * (f.down ? c.z0 + c.h : c.z0);
      if (s < lowest_level - 1e-15) lowest_level = s, lowest = &c;
    }
    return Vec3(lowest->x, lowest->y, lowest->z0 + (f.down ? lowest->h : 0.0));
  }
  return Vec3(mx / v, my / v, mz / v);
}

Vec3 InnerVolume::lowestMouthPoint(const Eigen::Matrix3d& rotation) const {
  requireRotation(rotation, "rotation");
  const Vec3 u = rotation.transpose() * Vec3::UnitZ();
  std::size_t best = 0;
  double lowest = u.dot(mouth_[0]);
  for (std::size_t i = 1; i < mouth_.size(); ++i) {
    const double s = u.dot(mouth_[i]);
    if (s < lowest - 1e-12) {
      lowest = s;
      best = i;
    }
  }
  return mouth_[best];
}

double InnerVolume::retainedVolume(const Eigen::Matrix3d& rotation) const {
  const Vec3 lip = lowestMouthPoint(rotation);
  return volumeBelow((rotation.transpose() * Vec3::UnitZ()).dot(lip), rotation);
}

double InnerVolume::surfaceLevel(double volume, const Eigen::Matrix3d& rotation, double guess) const {
  require(std::isfinite(volume), "volume", "is not finite");
  requireRotation(rotation, "rotation");
  const Frame f = frame(rotation);
  double lo, hi;
  levelBounds(f, lo, hi);
  const double cap = capacity();
  volume = std::clamp(volume, 0.0, cap);
  if (volume <= 0.0) return lo;
  if (volume >= cap) return hi;
  // Safeguarded Newton on V(level) - volume: V is monotone with derivative the free-surface area
  // over |u_z| (the column-length sum's slope); a step leaving the bracket falls back to bisection.
  double level = std::isfinite(guess) && guess > lo && guess < hi ? guess : lo + (hi - lo) * volume / cap;
  const double tolerance = 1e-10 * cap;
  for (int iteration = 0; iteration < 100; ++iteration) {
    double v, dv;
    volumeAndArea(level, f, v, dv);
    const double residual = v - volume;
    if (std::abs(residual) <= tolerance) break;
    if (residual < 0.0) lo = level;
    else hi = level;
    if (hi - lo <= 1e-13) break;
    double next = dv > 0.0 ? level - residual / dv : lo;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    level = next;
  }
  return level;
}

double InnerVolume::headAboveLip(double volume, const Eigen::Matrix3d& rotation) const {
  const double level = surfaceLevel(volume, rotation);
  return level - (rotation.transpose() * Vec3::UnitZ()).dot(lowestMouthPoint(rotation));
}

Vec3 InnerVolume::centroid(double volume, const Eigen::Matrix3d& rotation) const {
  require(std::isfinite(volume), "volume", "is not finite");
  // An empty container's centroid is the limit of a vanishing volume.
  const double held = std::max(volume, 1e-9 * capacity());
  return centroidBelow(surfaceLevel(held, rotation), rotation);
}

double InnerVolume::lipWidth(double head, const Eigen::Matrix3d& rotation) const {
  require(!std::isnan(head), "head", "is NaN");
  requireRotation(rotation, "rotation");
  if (!(head > 0.0)) return 0.0;
  if (mouth_area_ <= 0.0) return mouth_opening_;  // a degenerate mouth: a notch as wide as the opening
  const Vec3 u = rotation.transpose() * Vec3::UnitZ();
  const Vec3 low = lowestMouthPoint(rotation);
  const double facing = u.dot(mouth_normal_);
  const Vec3 in_plane = u - facing * mouth_normal_;
  const double slope = in_plane.norm();  // rise of the world height per metre along the mouth plane
  Vec3 along = slope > 1e-9 ? Vec3(in_plane / slope) : mouth_normal_.unitOrthogonal();
  const Vec3 across = mouth_normal_.cross(along);

  // The mouth in its own plane: xi up the slope from the lowest point, eta across.
  const std::size_t n = mouth_.size();
  std::array<double, kMouthBuffer> xi_buffer, eta_buffer;
  std::vector<double> xi_heap, eta_heap;
  double* xi = xi_buffer.data();
  double* eta = eta_buffer.data();
  if (n > kMouthBuffer) {
    xi_heap.resize(n);
    eta_heap.resize(n);
    xi = xi_heap.data();
    eta = eta_heap.data();
  }
  double start = along.dot(mouth_[0] - low), extent = start;
  for (std::size_t i = 0; i < n; ++i) {
    xi[i] = along.dot(mouth_[i] - low);
    eta[i] = across.dot(mouth_[i]);
    start = std::min(start, xi[i]);
    extent = std::max(extent, xi[i]);
  }
  // xi >= 0 from the lowest point (only a level mouth, whose in-plane direction is arbitrary, moves).
  for (std::size_t i = 0; i < n; ++i) xi[i] -= start;
  extent -= start;
  std::array<double, kMouthBuffer> crossing_buffer;
  std::vector<double> crossing_heap(n > kMouthBuffer ? n : 0);
  double* crossings = n > kMouthBuffer ? crossing_heap.data() : crossing_buffer.data();
  // The chord of the mouth polygon along the line xi = level (sum of inside segments).
  auto chord = [&](double level) {
    std::size_t count = 0;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      if ((xi[i] <= level) == (xi[j] <= level)) continue;
      crossings[count++] = eta[j] + (level - xi[j]) / (xi[i] - xi[j]) * (eta[i] - eta[j]);
    }
    if (count < 2) return 0.0;
    if (count == 2) return std::abs(crossings[1] - crossings[0]);
    std::sort(crossings, crossings + count);
    double width = 0.0;
    for (std::size_t k = 0; k + 1 < count; k += 2) width += crossings[k + 1] - crossings[k];
    return width;
  };

  // I = int w(xi) sqrt(head - slope xi) dxi over the wetted mouth.
  double integral = 0.0;
  if (slope * extent <= head) {
    // The whole mouth is below the surface (an orifice): midpoints in xi.
    const double step = extent / kWeirSamples;
    for (int k = 0; k < kWeirSamples; ++k) {
      const double x = (k + 0.5) * step;
      integral += chord(x) * std::sqrt(head - slope * x) * step;
    }
    if (extent <= 0.0) integral = 0.0;
  } else {
    // The surface crosses the mouth: substitute head - slope xi = s^2, so the integrand is smooth.
    const double top = std::sqrt(head), step = top / kWeirSamples;
    for (int k = 0; k < kWeirSamples; ++k) {
      const double s = (k + 0.5) * step;
      integral += chord((head - s * s) / slope) * s * s * step;
    }
    integral *= 2.0 / slope;
  }
  // Facing up the stream passes a vertical notch whose width at height y is the chord (dy = slope
  // dxi); facing down it leaves through the wetted area itself (Torricelli). Both agree at a
  // vertical mouth (slope 1).
  const double projection = facing >= 0.0 ? slope : 1.0;
  return 1.5 * projection * integral / std::pow(head, 1.5);
}

double InnerVolume::onsetTilt(double volume, const Eigen::Matrix3d& upright, const Vec3& axis,
                              double tolerance) const {
  require(std::isfinite(volume), "volume", "is not finite");
  requireRotation(upright, "upright");
  require(axis.allFinite() && axis.norm() > 1e-9, "axis", "must be a finite non-zero direction");
  require(std::isfinite(tolerance) && tolerance > 0.0, "tolerance", "must be positive");
  if (volume <= 0.0) return kPi;
  const Vec3 unit = axis.normalized();
  auto flows = [&](double theta) {
    const Eigen::Matrix3d rotation = upright * Eigen::AngleAxisd(theta, unit).toRotationMatrix();
    return retainedVolume(rotation) < volume;
  };
  if (flows(0.0)) return 0.0;
  // A coarse scan for the first flowing tilt (V_s need not be monotone), then bisection.
  double lo = 0.0, hi = -1.0;
  for (int k = 1; k <= kOnsetScan; ++k) {
    const double theta = kPi * k / kOnsetScan;
    if (flows(theta)) {
      hi = theta;
      break;
    }
    lo = theta;
  }
  if (hi < 0.0) return kPi;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (flows(mid)) hi = mid;
    else lo = mid;
  }
  return hi;
}

}  // namespace decant
