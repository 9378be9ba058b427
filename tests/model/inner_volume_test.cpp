#include "decant/model/inner_volume.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/model_library.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace decant {
namespace {

/// Rotation of the container by theta about its +y axis: its +x side goes down.
Eigen::Matrix3d tiltX(double theta) { return Eigen::AngleAxisd(theta, Vec3::UnitY()).toRotationMatrix(); }

/// An open cylinder of inner radius r and height h whose mouth is the rim circle.
ContainerModel openCylinder(double r, double h, int segments = 16) {
  ContainerModel c;
  c.name = "cylinder";
  c.inner.radius = r;
  c.inner.height = h;
  c.inner.mouth_opening = 2.0 * r;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * kPi * i / segments;
    c.mouth.push_back(Vec3(r * std::cos(a), r * std::sin(a), h));
  }
  return c;
}

/// An open box, footprint [-a/2, a/2] x [-b/2, b/2], height h, the mouth its rim rectangle.
ContainerModel openBox(double a, double b, double h) {
  ContainerModel c;
  c.name = "box";
  c.inner.footprint = {{-a / 2, -b / 2}, {a / 2, -b / 2}, {a / 2, b / 2}, {-a / 2, b / 2}};
  c.inner.height = h;
  c.inner.mouth_opening = std::min(a, b);
  c.mouth = {Vec3(-a / 2, -b / 2, h), Vec3(a / 2, -b / 2, h), Vec3(a / 2, b / 2, h), Vec3(-a / 2, b / 2, h)};
  return c;
}

constexpr double kR = 0.03, kH = 0.15;

TEST(InnerVolume, CapacityAndUprightRetainedVolumeOfACylinder) {
  const InnerVolume v(openCylinder(kR, kH));
  const double capacity = kPi * kR * kR * kH;
  EXPECT_NEAR(v.capacity(), capacity, 1e-12 * capacity);
  EXPECT_NEAR(v.footprintArea(), kPi * kR * kR, 1e-15);
  // Upright the cylinder holds everything up to the mouth.
  EXPECT_NEAR(v.retainedVolume(Eigen::Matrix3d::Identity()), capacity, 1e-9 * capacity);
  EXPECT_NEAR(v.lowestMouthPoint(Eigen::Matrix3d::Identity()).z(), kH, 1e-15);
}

TEST(InnerVolume, RaisedBottomShiftsEveryAnswerByTheBottom) {
  // The same cylinder with its inner bottom raised by b (a stemmed glass): volumes and onsets
  // are those of the flat one; points and levels move up by b.
  const double b = 0.08;
  ContainerModel raised = openCylinder(kR, kH);
  raised.inner.bottom = b;
  for (Vec3& p : raised.mouth) p.z() += b;
  const InnerVolume flat(openCylinder(kR, kH)), high(raised);
  EXPECT_NEAR(high.capacity(), flat.capacity(), 1e-15);
  for (double theta : {0.0, 0.3, 0.8, 1.3, 2.0}) {
    const Eigen::Matrix3d r = tiltX(theta);
    const double up = (r.transpose() * Vec3::UnitZ()).z() * b;  // a level's shift: u.(b e_z)
    EXPECT_NEAR(high.retainedVolume(r), flat.retainedVolume(r), 1e-9 * flat.capacity()) << theta;
    EXPECT_TRUE(high.lowestMouthPoint(r).isApprox(flat.lowestMouthPoint(r) + Vec3(0, 0, b), 1e-12)) << theta;
    const double held = 0.4 * flat.capacity();
    EXPECT_NEAR(high.surfaceLevel(held, r), flat.surfaceLevel(held, r) + up, 1e-9) << theta;
    EXPECT_NEAR(high.headAboveLip(held, r), flat.headAboveLip(held, r), 1e-9) << theta;
    EXPECT_TRUE(high.centroid(held, r).isApprox(flat.centroid(held, r) + Vec3(0, 0, b), 1e-9)) << theta;
    EXPECT_NEAR(high.lipWidth(0.01, r), flat.lipWidth(0.01, r), 1e-12) << theta;
  }
  EXPECT_NEAR(high.onsetTilt(0.5 * flat.capacity(), Eigen::Matrix3d::Identity(), Vec3::UnitY()),
              flat.onsetTilt(0.5 * flat.capacity(), Eigen::Matrix3d::Identity(), Vec3::UnitY()), 1e-9);
  // Mouth points above the raised top count as at the top, not at the flat one's.
  ContainerModel lid = raised;
  for (Vec3& p : lid.mouth) p.z() += 0.02;
  EXPECT_NEAR(InnerVolume(lid).mouth().front().z(), b + kH, 1e-15);
}

/// A revolved container: inner profile (r, z), its mouth the rim circle of the last point.
ContainerModel revolvedBody(const std::vector<Eigen::Vector2d>& profile) {
  ContainerModel c;
  c.name = "revolved";
  c.inner.profile = profile;
  for (const auto& p : profile) c.inner.radius = std::max(c.inner.radius, p.x());
  c.inner.bottom = profile.front().y();
  c.inner.height = profile.back().y() - profile.front().y();
  c.inner.mouth_opening = 2.0 * profile.back().x();
  for (int i = 0; i < 16; ++i) {
    const double a = 2.0 * kPi * i / 16;
    c.mouth.push_back(Vec3(profile.back().x() * std::cos(a), profile.back().x() * std::sin(a), profile.back().y()));
  }
  return c;
}

TEST(InnerVolume, AStraightProfileIsThePrism) {
  // A profile of constant radius is the open cylinder: the same answers to the grid's accuracy.
  ContainerModel straight = revolvedBody({{kR, 0.0}, {kR, kH}});
  const InnerVolume profile(straight), prism(openCylinder(kR, kH));
  EXPECT_NEAR(profile.capacity(), prism.capacity(), 0.01 * prism.capacity());
  for (double theta : {0.0, 0.4, 1.0, 1.4}) {
    const Eigen::Matrix3d r = tiltX(theta);
    EXPECT_NEAR(profile.retainedVolume(r), prism.retainedVolume(r), 0.015 * prism.capacity()) << theta;
    EXPECT_LT((profile.centroid(0.3 * prism.capacity(), r) - prism.centroid(0.3 * prism.capacity(), r)).norm(), 1e-3)
        << theta;
  }
}

TEST(InnerVolume, RevolvedProfilesHoldTheirSolidsVolume) {
  // A bowl (a frustum widening from r = 20 mm at its raised bottom to 50 mm at the rim) and a
  // bottle (body, shoulder, neck): capacities within 2 % of the solids' volumes.
  const double r = 0.02, big = 0.05, h = 0.06, b = 0.01;
  const InnerVolume bowl(revolvedBody({{r, b}, {big, b + h}}));
  const double frustum = kPi * h / 3.0 * (big * big + big * r + r * r);
  EXPECT_NEAR(bowl.capacity(), frustum, 0.02 * frustum);
  EXPECT_NEAR(bowl.retainedVolume(Eigen::Matrix3d::Identity()), bowl.capacity(), 1e-9 * frustum);
  // Nothing lies below the raised bottom; an almost empty bowl's centroid sits on it.
  EXPECT_NEAR(bowl.centroid(0.0, Eigen::Matrix3d::Identity()).z(), b, 1e-9);

  const InnerVolume bottle(revolvedBody({{0.03, 0.003}, {0.03, 0.15}, {0.01, 0.18}, {0.01, 0.20}}));
  const double body = kPi * 0.03 * 0.03 * 0.147, shoulder = kPi * 0.03 / 3.0 * (0.03 * 0.03 + 0.03 * 0.01 + 0.01 * 0.01),
               neck = kPi * 0.01 * 0.01 * 0.02;
  EXPECT_NEAR(bottle.capacity(), body + shoulder + neck, 0.02 * (body + shoulder + neck));
  // Laid on its side the bottle keeps what lies beyond its neck's lowest line, 10 mm off the axis:
  // the circular segment of its body beyond that line (29 % of the body), and less of the shoulder.
  const double lying = bottle.retainedVolume(tiltX(0.5 * kPi));
  const double d = 0.01, big_r = 0.03;
  const double segment = (big_r * big_r * std::acos(d / big_r) - d * std::sqrt(big_r * big_r - d * d)) / (kPi * big_r * big_r);
  EXPECT_GT(lying, 0.97 * segment * body);
  EXPECT_LT(lying, segment * (body + shoulder));
  // It starts to flow later than the open cylinder of its body holding the same volume.
  const double held = 0.5 * (body + shoulder);
  EXPECT_GT(bottle.onsetTilt(held, Eigen::Matrix3d::Identity(), Vec3::UnitY()),
            InnerVolume(openCylinder(0.03, 0.2)).onsetTilt(held, Eigen::Matrix3d::Identity(), Vec3::UnitY()));
}

TEST(InnerVolume, TiltedCylinderRetainsPiR2TimesHMinusRTanTheta) {
  const InnerVolume v(openCylinder(kR, kH));
  // While the surface stays above the bottom: tan(theta) <= H / (2 r) = 2.5.
  for (double theta : {0.05, 0.2, 0.5, 0.9, 1.1, std::atan(kH / (2 * kR))}) {
    const double expected = kPi * kR * kR * (kH - kR * std::tan(theta));
    EXPECT_NEAR(v.retainedVolume(tiltX(theta)), expected, 1e-3 * expected) << theta;
    const Vec3 lip = v.lowestMouthPoint(tiltX(theta));
    EXPECT_NEAR(lip.x(), kR, 1e-12);
  }
  // Lying on its side with the mouth at the rim: nothing stays.
  EXPECT_LT(v.retainedVolume(tiltX(kPi / 2)), 1e-3 * v.capacity());
  EXPECT_LT(v.retainedVolume(tiltX(kPi)), 1e-9 * v.capacity());
  // Retained volume falls monotonically with tilt.
  double previous = v.capacity() * 1.0001;
  for (double theta = 0.0; theta <= kPi / 2; theta += 0.05) {
    const double vs = v.retainedVolume(tiltX(theta));
    EXPECT_LE(vs, previous + 1e-12) << theta;
    previous = vs;
  }
}

TEST(InnerVolume, HeadAboveLipMatchesTheClosedForm) {
  const InnerVolume v(openCylinder(kR, kH));
  const double area = kPi * kR * kR;
  // Upright: the surface sits at V / A, measured from the rim.
  for (double fill : {0.2, 0.5, 0.9}) {
    const double volume = fill * v.capacity();
    EXPECT_NEAR(v.headAboveLip(volume, Eigen::Matrix3d::Identity()), volume / area - kH, 1e-9);
  }
  // Tilted, the plane touching neither bottom nor top: level = (V / A) cos(theta), so
  // head = (V / A) cos(theta) + r sin(theta) - H cos(theta).
  for (double theta : {0.3, 0.7}) {
    const double vs = v.retainedVolume(tiltX(theta));
    for (double volume : {0.6 * vs, 0.8 * vs, vs}) {
      const double expected = volume / area * std::cos(theta) + kR * std::sin(theta) - kH * std::cos(theta);
      EXPECT_NEAR(v.headAboveLip(volume, tiltX(theta)), expected, 1e-7) << theta << " " << volume;
    }
    EXPECT_NEAR(v.headAboveLip(vs, tiltX(theta)), 0.0, 1e-9);
    // Above V_s the lip side of the prism is full to the rim, so the head rises faster than the
    // unclamped plane would.
    const double over = 1.05 * vs;
    const double unclamped = over / area * std::cos(theta) + kR * std::sin(theta) - kH * std::cos(theta);
    EXPECT_GT(v.headAboveLip(over, tiltX(theta)), unclamped);
  }
  // The level solve and the volume below a plane are inverses, for any rotation.
  const Eigen::Matrix3d r = Eigen::AngleAxisd(2.3, Vec3(0.3, -0.8, 0.2).normalized()).toRotationMatrix();
  for (double fill : {0.01, 0.3, 0.77, 0.999}) {
    const double level = v.surfaceLevel(fill * v.capacity(), r);
    EXPECT_NEAR(v.volumeBelow(level, r), fill * v.capacity(), 1e-8 * v.capacity());
  }
  // Volumes outside [0, capacity] are clamped.
  EXPECT_NEAR(v.headAboveLip(2.0 * v.capacity(), Eigen::Matrix3d::Identity()), 0.0, 1e-9);
}

TEST(InnerVolume, CentroidUprightAtHalfFillAndTiltedByTheClosedForm) {
  const InnerVolume v(openCylinder(kR, kH));
  const double area = kPi * kR * kR;
  const double volume = 0.4 * v.capacity();
  const Vec3 upright = v.centroid(volume, Eigen::Matrix3d::Identity());
  EXPECT_NEAR(upright.z(), 0.5 * volume / area, 1e-9);
  EXPECT_NEAR(upright.x(), 0.0, 1e-9);
  EXPECT_NEAR(upright.y(), 0.0, 1e-9);
  // Tilted with the plane clear of bottom and top the column length is L(x) = (c + x sin) / cos:
  // x_bar = tan(theta) (pi r^4 / 4) / V, z_bar = int L^2 / 2 dA / V.
  const double theta = 0.4, s = std::sin(theta), c = std::cos(theta);
  const double level = v.surfaceLevel(volume, tiltX(theta));
  const double x_bar = std::tan(theta) * kPi * std::pow(kR, 4) / 4.0 / volume;
  const double z_bar = (level * level * area + s * s * kPi * std::pow(kR, 4) / 4.0) / (2.0 * c * c) / volume;
  const Vec3 tilted = v.centroid(volume, tiltX(theta));
  EXPECT_NEAR(tilted.x(), x_bar, 0.01 * x_bar);
  EXPECT_NEAR(tilted.z(), z_bar, 0.002 * z_bar);
  EXPECT_NEAR(tilted.y(), 0.0, 1e-9);
  // Upside down the material lies against the (closed) top: centroid near H - fill / 2.
  const Vec3 inverted = v.centroid(volume, tiltX(kPi));
  EXPECT_NEAR(inverted.z(), kH - 0.5 * volume / area, 1e-6);
}

TEST(InnerVolume, OnsetTiltOfAnOpenCylinderIsAtanOfTheFreeboardOverTheRadius) {
  const InnerVolume v(openCylinder(kR, kH));
  const double area = kPi * kR * kR;
  // tan(theta) = (H - h_fill) / r while the surface stays above the bottom (h_fill >= H / 2).
  for (double fill : {0.5, 0.7, 0.95}) {
    const double h_fill = fill * kH;
    const double onset = v.onsetTilt(area * h_fill, Eigen::Matrix3d::Identity(), Vec3::UnitY(), 1e-5);
    EXPECT_NEAR(onset, std::atan((kH - h_fill) / kR), 2e-3) << fill;
  }
  // Less material starts later; an empty container never flows.
  EXPECT_GT(v.onsetTilt(0.2 * v.capacity(), Eigen::Matrix3d::Identity(), Vec3::UnitY()),
            v.onsetTilt(0.5 * v.capacity(), Eigen::Matrix3d::Identity(), Vec3::UnitY()));
  EXPECT_DOUBLE_EQ(v.onsetTilt(0.0, Eigen::Matrix3d::Identity(), Vec3::UnitY()), kPi);
}

TEST(InnerVolume, BoxFootprintMatchesItsAnalyticVolumes) {
  const double a = 0.06, b = 0.04, h = 0.1;
  const InnerVolume v(openBox(a, b, h));
  EXPECT_NEAR(v.capacity(), a * b * h, 1e-15);
  // Tilting either way: V_s = a b (H - (side / 2) tan(theta)) while the surface stays above the bottom.
  for (double theta : {0.1, 0.5, 1.0}) {
    const double about_y = a * b * (h - a / 2 * std::tan(theta));
    EXPECT_NEAR(v.retainedVolume(tiltX(theta)), about_y, 1e-6 * about_y) << theta;
    const Eigen::Matrix3d rx = Eigen::AngleAxisd(theta, Vec3::UnitX()).toRotationMatrix();
    const double about_x = a * b * (h - b / 2 * std::tan(theta));
    EXPECT_NEAR(v.retainedVolume(rx), about_x, 1e-4 * about_x) << theta;  // cells straddle the y sides
  }
  // Lying on its +x side the mouth is a vertical rectangle b wide: a notch of width b.
  for (double head : {0.005, 0.02, 0.05})
    EXPECT_NEAR(v.lipWidth(head, tiltX(kPi / 2)), b, 1e-3 * b) << head;
  // Upside down the whole mouth is an orifice of area a b: b = (3 / 2) A / head (Torricelli).
  for (double head : {0.01, 0.05}) EXPECT_NEAR(v.lipWidth(head, tiltX(kPi)), 1.5 * a * b / head, 1e-3 * a * b / head);
  EXPECT_EQ(v.lipWidth(0.0, tiltX(1.0)), 0.0);
  EXPECT_EQ(v.lipWidth(-0.01, tiltX(1.0)), 0.0);
}

TEST(InnerVolume, LipWidthOfATiltedRoundRimFollowsTheNotchIntegral) {
  // A circular rim tilted by theta: the notch at height y above the lip is the chord of the
  // circle at xi = y / sin(theta), w = 2 sqrt(xi (2 r - xi)). b = (3/2) h^-1.5 int w sqrt(h - y) dy.
  const InnerVolume v(openCylinder(kR, kH, 64));
  const double theta = 0.8, head = 0.004;
  double integral = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double y = (k + 0.5) * head / n;
    const double xi = y / std::sin(theta);
    integral += 2.0 * std::sqrt(xi * (2 * kR - xi)) * std::sqrt(head - y) * head / n;
  }
  const double expected = 1.5 * integral / std::pow(head, 1.5);
  EXPECT_NEAR(v.lipWidth(head, tiltX(theta)), expected, 0.01 * expected);
  EXPECT_GT(v.lipWidth(2 * head, tiltX(theta)), v.lipWidth(head, tiltX(theta)));  // a wider wetted rim
}

TEST(InnerVolume, HoleInALidAboveTheInnerHeightCountsAtTheInnerHeight) {
  const ModelLibrary library;
  const ContainerModel b3 = library.container("bottle_jam_b3");  // 5 mm hole at z 0.160 > H 0.155
  const InnerVolume v(b3);
  EXPECT_NEAR(v.retainedVolume(Eigen::Matrix3d::Identity()), v.capacity(), 1e-9 * v.capacity());
  EXPECT_NEAR(v.lowestMouthPoint(tiltX(0.3)).z(), b3.inner.height, 1e-15);
  // On its side the hole's lowest point is 5 mm off the axis: V_s = H (segment of the circle beyond it).
  const double r = b3.inner.radius, d = 0.005;
  const double segment = r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d);
  EXPECT_NEAR(v.retainedVolume(tiltX(kPi / 2)), b3.inner.height * segment, 0.01 * b3.inner.height * segment);
  // Upside down nothing stays.
  EXPECT_LT(v.retainedVolume(tiltX(kPi)), 1e-9 * v.capacity());
  // Half full it starts to flow a little before horizontal (the hole's edge is 5 mm off the
  // axis); a quarter full well past horizontal.
  const double half = v.onsetTilt(0.5 * v.capacity(), Eigen::Matrix3d::Identity(), Vec3::UnitY());
  EXPECT_GT(half, kPi / 2 - 0.15);
  EXPECT_LT(half, kPi / 2);
  const double quarter = v.onsetTilt(0.25 * v.capacity(), Eigen::Matrix3d::Identity(), Vec3::UnitY());
  EXPECT_GT(quarter, kPi / 2 + 0.05);
  // Against a brute-force count of lattice points below the plane through the hole's lowest point.
  for (double theta : {1.2, quarter, 2.2}) {
    const Eigen::Matrix3d rotation = tiltX(theta);
    const Vec3 u = rotation.transpose() * Vec3::UnitZ();
    const double level = u.dot(v.lowestMouthPoint(rotation));
    const int n = 120;
    long inside = 0, below = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Vec3 p(r * (2.0 * (i + 0.5) / n - 1.0), r * (2.0 * (j + 0.5) / n - 1.0), b3.inner.height * (k + 0.5) / n);
          if (p.x() * p.x() + p.y() * p.y() > r * r) continue;
          ++inside;
          if (u.dot(p) < level) ++below;
        }
    const double expected = v.capacity() * static_cast<double>(below) / static_cast<double>(inside);
    EXPECT_NEAR(v.retainedVolume(rotation), expected, 0.005 * v.capacity()) << theta;
  }
  EXPECT_NEAR(v.retainedVolume(tiltX(quarter)), 0.25 * v.capacity(), 0.01 * v.capacity());
}

TEST(InnerVolume, OffCentreMouthPoursEarlierTowardsItsSide) {
  const ModelLibrary library;
  const InnerVolume v(library.container("can_soda"));  // opening along +x
  const double volume = 0.6 * v.capacity();
  const double towards = v.onsetTilt(volume, Eigen::Matrix3d::Identity(), Vec3::UnitY());
  const double away = v.onsetTilt(volume, Eigen::Matrix3d::Identity(), -Vec3::UnitY());
  EXPECT_LT(towards + 0.3, away);
  EXPECT_GT(v.lowestMouthPoint(tiltX(0.5)).x(), 0.02);
  EXPECT_GT(v.lipWidth(0.003, tiltX(towards + 0.3)), 0.0);
}

TEST(InnerVolume, CoarseGridStaysCloseToTheFineOne) {
  const ModelLibrary library;
  const ContainerModel cup = library.container("cup_wide");
  const InnerVolume fine(cup, {64}), coarse(cup, {12});
  for (double theta : {0.4, 0.9, 1.4, 2.0}) {
    EXPECT_NEAR(coarse.retainedVolume(tiltX(theta)), fine.retainedVolume(tiltX(theta)), 0.01 * fine.capacity()) << theta;
    EXPECT_NEAR(coarse.headAboveLip(0.3 * fine.capacity(), tiltX(theta)),
                fine.headAboveLip(0.3 * fine.capacity(), tiltX(theta)), 5e-4) << theta;
  }
}

TEST(InnerVolume, MisuseNamesTheArgument) {
  ContainerModel none = openCylinder(kR, kH);
  none.inner.radius = 0.0;
  try {
    InnerVolume v(none);
    FAIL() << "no inner geometry accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "container.inner");
    EXPECT_NE(std::string(e.what()).find("container.inner"), std::string::npos);
  }
  ContainerModel flat = openCylinder(kR, 0.0);
  EXPECT_THROW(InnerVolume{flat}, InvalidArgument);
  try {
    InnerVolume v(openCylinder(kR, kH), {2});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "options.cells");
  }
  const InnerVolume v(openCylinder(kR, kH));
  try {
    v.headAboveLip(std::nan(""), Eigen::Matrix3d::Identity());
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "volume");
  }
  try {
    v.retainedVolume(2.0 * Eigen::Matrix3d::Identity());
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "rotation");
  }
  try {
    v.onsetTilt(1e-4, Eigen::Matrix3d::Identity(), Vec3::Zero());
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), "axis");
  }
}

}  // namespace
}  // namespace decant
