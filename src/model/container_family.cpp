#include "decant/model/container_family.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "decant/model/container_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

namespace decant {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// The families' ranges (docs/model_formats.md, "Generated families", gives each one's source).
// Lengths in metres, masses in kilograms, densities in kg/m^3, angles in degrees.

/// Generated lengths and the ends of shapes are rounded to 1 / this [m] (0.02 mm), so files read
/// like hand-written ones and a shape's centre, half-way between two ends, is on kCentreSteps.
constexpr double kLengthSteps = 5e4;
/// Centres of shapes are rounded to 1 / this [m] (0.01 mm): exactly half-way between their ends.
constexpr double kCentreSteps = 1e5;
/// Generated masses are rounded to 1 / this [kg] (1 g).
constexpr double kMassSteps = 1e3;
/// Points on a round mouth.
constexpr int kRoundMouthSegments = 24;
/// Points on a small (neck, spout) mouth.
constexpr int kSmallMouthSegments = 12;
/// Points on a plate's wide mouth.
constexpr int kPlateMouthSegments = 32;
/// Points on a jug's rim-and-lip mouth.
constexpr int kLipMouthSegments = 32;

/// A wall material: density and the wall and base thicknesses drawn for it.
struct Material {
  const char* name;  ///< For descriptions.
  double density;    ///< [kg/m^3].
  ClosedRange wall;        ///< Side wall thickness [m].
  ClosedRange base;        ///< Bottom thickness [m].
};

/// Densities: soda-lime glass 2500, borosilicate 2230, stoneware 2300, porcelain 2400, PET 1380,
/// polypropylene 905, HDPE 950, stainless steel 7900, aluminium 2700 (handbook values).
constexpr double kGlassDensity = 2500.0;
constexpr double kBorosilicateDensity = 2230.0;
constexpr double kStonewareDensity = 2300.0;
constexpr double kPorcelainDensity = 2400.0;
constexpr double kPetDensity = 1380.0;
constexpr double kPolypropyleneDensity = 905.0;
constexpr double kHdpeDensity = 950.0;
constexpr double kSteelDensity = 7900.0;
constexpr double kAluminiumDensity = 2700.0;
/// Liquid packaging board with its PE layers, per area [kg/m^2] (a 1 l gable-top weighs ~28 g).
constexpr double kCartonBoardAreal = 0.42;
/// Thickness of carton board [m].
constexpr double kCartonBoardThickness = 0.5e-3;

// Cup: tumblers and plastic cups, 65-90 mm wide, 80-140 mm tall (IKEA POKAL 35 cl 83 x 120 mm,
// Duralex Picardie 25 cl 80 x 94 mm, 12 oz plastic cups 90 x 115 mm).
constexpr ClosedRange kCupDiameter{0.065, 0.090};
constexpr ClosedRange kCupHeight{0.080, 0.140};
constexpr Material kCupMaterials[] = {{"glass", kGlassDensity, {2.0e-3, 3.5e-3}, {4e-3, 10e-3}},
                                      {"plastic", kPolypropyleneDensity, {1.2e-3, 2.0e-3}, {1.5e-3, 3e-3}}};
constexpr ClosedRange kCupPourDeg{40, 50};

// Mug: standard mugs 76-92 mm wide, 85-110 mm tall, 250-450 g (catalogue 11 oz mug 82 x 95 mm);
// handle 22-32 mm out from the body, 10-16 mm thick, over 55-75 % of the height.
constexpr ClosedRange kMugDiameter{0.076, 0.092};
constexpr ClosedRange kMugHeight{0.085, 0.110};
constexpr Material kMugMaterial{"ceramic", kStonewareDensity, {3.5e-3, 6e-3}, {5e-3, 8e-3}};
constexpr ClosedRange kMugHandleReach{0.022, 0.032};
constexpr ClosedRange kMugHandleThickness{0.010, 0.016};
constexpr ClosedRange kMugHandleSpan{0.55, 0.75};  // share of the height
constexpr ClosedRange kMugHandleTopGap{0.005, 0.015};
/// Cross-section depth of a handle's loop [m] (its mass: loop length x thickness x this).
constexpr double kHandleLoopDepth = 8e-3;
constexpr ClosedRange kMugPourDeg{40, 50};

// Stemmed glass: wine glasses and flutes 150-250 mm tall (Riedel Vinum Bordeaux 225 mm, Schott
// Zwiesel flute 230 mm), bowl 55-100 mm wide, foot and stem 35-50 % of the height, stem 7-12 mm
// thick, foot 60-90 mm wide.
constexpr ClosedRange kGlassHeight{0.150, 0.250};
constexpr ClosedRange kGlassBowlDiameter{0.055, 0.100};
constexpr ClosedRange kGlassStemShare{0.35, 0.50};
constexpr ClosedRange kGlassStemRadius{0.0035, 0.006};
constexpr ClosedRange kGlassFootRadius{0.030, 0.045};
constexpr ClosedRange kGlassFootThickness{0.003, 0.006};
constexpr Material kGlassMaterial{"glass", kGlassDensity, {1.2e-3, 2.0e-3}, {4e-3, 8e-3}};
constexpr ClosedRange kGlassPourDeg{40, 50};

// Bottle: 0.33-1.5 l, 55-95 mm wide, 180-330 mm tall (0.5 l PET water 65 x 205 mm, 0.75 l
// Bordeaux wine 76 x 300 mm, 0.33 l beer 60 x 230 mm, 1.5 l PET 90 x 320 mm); body 55-70 % of the
// height, shoulder 12-20 %, the neck the rest; neck 25-38 mm wide (28 mm PCO, 29 mm wine, 38 mm
// juice finishes) with a 2.5-4.5 mm thick finish.
constexpr ClosedRange kBottleDiameter{0.055, 0.095};
constexpr ClosedRange kBottleHeight{0.180, 0.330};
constexpr ClosedRange kBottleBodyShare{0.55, 0.70};
constexpr ClosedRange kBottleShoulderShare{0.12, 0.20};
constexpr ClosedRange kBottleNeckRadius{0.0125, 0.019};
constexpr ClosedRange kBottleFinishWall{0.0025, 0.0045};
constexpr Material kBottleMaterials[] = {{"PET", kPetDensity, {0.30e-3, 0.45e-3}, {0.8e-3, 1.5e-3}},
                                         {"glass", kGlassDensity, {2.5e-3, 4.0e-3}, {5e-3, 8e-3}}};
constexpr ClosedRange kBottlePourDeg{55, 70};

// Pourer: oil and vinegar cruets, syrup and sauce dispensers with a spout off the axis: body
// 60-95 mm wide, 100-200 mm tall, a lid 12-25 mm tall, a spout 10-18 mm wide and 12-40 mm tall
// whose axis is 13-40 mm off the body's.
constexpr ClosedRange kPourerDiameter{0.060, 0.095};
constexpr ClosedRange kPourerBodyHeight{0.100, 0.200};
constexpr ClosedRange kPourerLidHeight{0.012, 0.025};
constexpr ClosedRange kPourerSpoutRadius{0.005, 0.009};
constexpr ClosedRange kPourerSpoutLength{0.012, 0.040};
constexpr ClosedRange kPourerSpoutOffset{0.013, 0.040};
constexpr double kPourerSpoutWall = 1.5e-3;
constexpr double kPourerLidWall = 2e-3;
constexpr Material kPourerMaterials[] = {{"glass", kGlassDensity, {2.5e-3, 3.5e-3}, {4e-3, 7e-3}},
                                         {"plastic", kHdpeDensity, {0.6e-3, 1.0e-3}, {1.0e-3, 1.5e-3}}};
constexpr ClosedRange kPourerPourDeg{50, 65};

// Carton: gable-top cartons 0.25-2 l (Tetra Rex 1 l: 70 x 70 x 195 mm body under a 35 mm gable;
// 2 l: 95 x 95 mm), square side 55-95 mm, body 1.8-2.8 sides tall (at most 250 mm), a 6-10 mm
// sealing fin on the ridge, a screw cap 24-32 mm wide on the +x slope, a quarter side off the axis.
constexpr ClosedRange kCartonSide{0.055, 0.095};
constexpr ClosedRange kCartonBodyRatio{1.8, 2.8};
constexpr double kCartonMaxBodyHeight = 0.250;
constexpr ClosedRange kCartonFinHeight{0.006, 0.010};
constexpr double kCartonFinThickness = 0.004;
constexpr ClosedRange kCartonCapRadius{0.012, 0.016};
constexpr ClosedRange kCartonCapRise{0.006, 0.012};  // above the slope's highest point under the cap
constexpr double kCartonCapWall = 3.5e-3;
constexpr ClosedRange kCartonCapMass{0.002, 0.004};
constexpr ClosedRange kCartonPourDeg{50, 60};

// Jug: measuring jugs and pitchers 0.5-2 l, 80-140 mm wide, 110-230 mm tall, a pouring lip
// reaching 8-30 mm beyond the body over a 35-50 degree half-angle, the handle opposite.
constexpr ClosedRange kJugDiameter{0.080, 0.140};
constexpr ClosedRange kJugHeight{0.110, 0.230};
constexpr ClosedRange kJugLipReach{0.008, 0.030};
constexpr ClosedRange kJugLipHalfAngleDeg{35, 50};
constexpr double kJugLipThickness = 0.010;
constexpr ClosedRange kJugHandleReach{0.025, 0.045};
constexpr ClosedRange kJugHandleThickness{0.015, 0.025};
constexpr ClosedRange kJugHandleSpan{0.55, 0.75};
constexpr double kJugHandleTop = 0.92;  // share of the height
constexpr Material kJugMaterials[] = {{"plastic", kPolypropyleneDensity, {1.5e-3, 2.5e-3}, {2e-3, 3e-3}},
                                      {"glass", kBorosilicateDensity, {2.5e-3, 4.0e-3}, {4e-3, 7e-3}}};
constexpr ClosedRange kJugPourDeg{35, 45};

// Kettle: stovetop and gooseneck kettles 0.6-2 l, 100-180 mm wide, body 110-190 mm tall, a lid
// knob 20-36 mm wide and 15-25 mm tall, a spout 10-24 mm thick rising from 12-30 % of the height
// to a tip at 80-95 % that reaches 40-140 mm beyond the body (Hario Buono: ~110 mm), the handle
// opposite reaching 30-55 mm out.
constexpr ClosedRange kKettleDiameter{0.100, 0.180};
constexpr ClosedRange kKettleBodyHeight{0.110, 0.190};
constexpr ClosedRange kKettleKnobRadius{0.010, 0.018};
constexpr ClosedRange kKettleKnobHeight{0.015, 0.025};
constexpr ClosedRange kKettleSpoutRadius{0.005, 0.012};
constexpr ClosedRange kKettleSpoutBase{0.12, 0.30};  // share of the body height
constexpr ClosedRange kKettleSpoutTip{0.80, 0.95};
constexpr ClosedRange kKettleSpoutReach{0.040, 0.140};
constexpr double kKettleSpoutWall = 1.2e-3;
constexpr double kKettleMinMouthRadius = 3e-3;
constexpr ClosedRange kKettleHandleReach{0.030, 0.055};
constexpr ClosedRange kKettleHandleThickness{0.018, 0.025};
constexpr ClosedRange kKettleHandleSpan{0.55, 0.70};
constexpr double kKettleHandleDensity = 1300.0;  // phenolic resin
constexpr double kKettleHandleLoopDepth = 12e-3;
constexpr Material kKettleMaterial{"stainless steel", kSteelDensity, {0.5e-3, 0.8e-3}, {1.0e-3, 2.5e-3}};
constexpr ClosedRange kKettlePourDeg{25, 40};

// Jar: jam, mason and coffee jars, 60-110 mm wide, 70-180 mm tall (370 ml jam jar 72 x 110 mm,
// Ball pint 87 x 132 mm, 200 g coffee jar 90 x 160 mm), a threaded finish 10-20 mm tall and
// 78-92 % of the body wide.
constexpr ClosedRange kJarDiameter{0.060, 0.110};
constexpr ClosedRange kJarHeight{0.070, 0.180};
constexpr ClosedRange kJarNeckHeight{0.010, 0.020};
constexpr ClosedRange kJarNeckShare{0.78, 0.92};
constexpr ClosedRange kJarFinishWall{0.0025, 0.004};
constexpr Material kJarMaterials[] = {{"glass", kGlassDensity, {3.0e-3, 5.0e-3}, {5e-3, 8e-3}},
                                      {"PET", kPetDensity, {0.5e-3, 0.8e-3}, {1.0e-3, 1.5e-3}}};
constexpr ClosedRange kJarPourDeg{40, 55};

// Bowl: dessert to serving bowls 120-240 mm across the rim, 32-48 % as tall as wide (cereal
// bowl 150 x 65 mm), a foot 45-60 % of the rim wide and 6-12 mm tall.
constexpr ClosedRange kBowlDiameter{0.120, 0.240};
constexpr ClosedRange kBowlHeightRatio{0.32, 0.48};
constexpr ClosedRange kBowlFootShare{0.45, 0.60};
constexpr ClosedRange kBowlFootHeight{0.006, 0.012};
constexpr double kBowlFootWall = 5e-3;
constexpr Material kBowlMaterials[] = {{"ceramic", kStonewareDensity, {4e-3, 6e-3}, {4e-3, 6e-3}},
                                       {"glass", kGlassDensity, {3.5e-3, 5e-3}, {3.5e-3, 5e-3}}};

// Tray: baking trays and sheet pans 220-420 mm long (eighth sheet 250 x 170, quarter sheet
// 330 x 230 x 25 mm, baking tray 300 x 200 x 35 mm), 60-80 % as wide (at least 150 mm), 20-50 mm
// tall; collision walls at least 2 mm thick.
constexpr ClosedRange kTrayLength{0.220, 0.420};
constexpr ClosedRange kTrayWidthRatio{0.60, 0.80};
constexpr double kTrayMinWidth = 0.150;
constexpr ClosedRange kTrayHeight{0.020, 0.050};
constexpr double kTrayMinCollisionWall = 2e-3;
constexpr Material kTrayMaterials[] = {{"aluminium", kAluminiumDensity, {0.8e-3, 1.5e-3}, {0.8e-3, 1.5e-3}},
                                       {"steel", kSteelDensity, {0.5e-3, 0.8e-3}, {0.5e-3, 0.8e-3}}};

// Plate: side to charger plates 170-300 mm wide, 15-32 mm tall (dinner plate 270 x 25 mm), a flat
// well 62-80 % of the width; porcelain 4-7 mm thick, rim and foot adding 15 % to the disc's mass.
constexpr ClosedRange kPlateDiameter{0.170, 0.300};
constexpr ClosedRange kPlateHeight{0.015, 0.032};
constexpr ClosedRange kPlateWellShare{0.62, 0.80};
constexpr Material kPlateMaterial{"porcelain", kPorcelainDensity, {4e-3, 7e-3}, {4e-3, 7e-3}};
constexpr double kPlateShapeFactor = 1.15;

// The documented bounds the tests hold every container to (width of "body", overall height, mass).
constexpr FamilyRanges kCupRanges{kCupDiameter, kCupHeight, {0.015, 0.55}, 0.75};
constexpr FamilyRanges kMugRanges{kMugDiameter, kMugHeight, {0.20, 0.70}, 1.0};
constexpr FamilyRanges kGlassRanges{kGlassBowlDiameter, kGlassHeight, {0.08, 0.45}, 0.75};
constexpr FamilyRanges kBottleRanges{kBottleDiameter, kBottleHeight, {0.008, 0.90}, 1.0};
constexpr FamilyRanges kPourerRanges{kPourerDiameter,
                                     {kPourerBodyHeight.lo + kPourerLidHeight.lo + kPourerSpoutLength.lo,
                                      kPourerBodyHeight.hi + kPourerLidHeight.hi + kPourerSpoutLength.hi},
                                     {0.02, 0.60}, 1.0};
constexpr FamilyRanges kCartonRanges{kCartonSide, {0.130, 0.310}, {0.012, 0.080}, 1.0};
constexpr FamilyRanges kJugRanges{kJugDiameter, kJugHeight, {0.05, 1.20}, 1.0};
constexpr FamilyRanges kKettleRanges{kKettleDiameter,
                                     {kKettleBodyHeight.lo + kKettleKnobHeight.lo,
                                      kKettleBodyHeight.hi + kKettleKnobHeight.hi},
                                     {0.30, 1.50}, 1.0};
constexpr FamilyRanges kJarRanges{kJarDiameter, kJarHeight, {0.010, 0.85}, 0.7};
constexpr FamilyRanges kBowlRanges{kBowlDiameter,
                                   {kBowlDiameter.lo * kBowlHeightRatio.lo, kBowlDiameter.hi * kBowlHeightRatio.hi},
                                   {0.10, 1.50}, 0.0};
constexpr FamilyRanges kTrayRanges{kTrayLength, kTrayHeight, {0.10, 1.20}, 0.0};
constexpr FamilyRanges kPlateRanges{kPlateDiameter, kPlateHeight, {0.10, 1.50}, 0.0};

// ---------------------------------------------------------------------------------------------
// Drawing and building.

/// `value` rounded to 1 / kLengthSteps (dividing an integer by a power of ten gives the double
/// nearest to the decimal, which prints short).
double ql(double value) { return std::round(value * kLengthSteps) / kLengthSteps; }
/// A centre rounded to 1 / kCentreSteps.
double qc(double value) { return std::round(value * kCentreSteps) / kCentreSteps; }

/// The draws of one container, in the order it makes them.
class Draw {
public:
  explicit Draw(RandomStream& stream) : stream_(stream) {}
  /// Uniform in [range.lo, range.hi].
  double operator()(const ClosedRange& range) { return range.lo + (range.hi - range.lo) * stream_.uniform(); }
  /// A length uniform in `range`, rounded to 1 / kLengthSteps (and kept inside it).
  double length(const ClosedRange& range) { return std::clamp(ql((*this)(range)), range.lo, range.hi); }
  /// Half of a length uniform in `range`, rounded to 1 / kLengthSteps (the length, twice it, stays inside).
  double half(const ClosedRange& range) {
    return std::clamp(ql(0.5 * (*this)(range)), std::ceil(0.5 * range.lo * kLengthSteps) / kLengthSteps,
                      std::floor(0.5 * range.hi * kLengthSteps) / kLengthSteps);
  }
  /// True with probability p.
  bool chance(double p) { return stream_.uniform() < p; }
  /// An integer number of degrees uniform in `range` (inclusive).
  double degrees(const ClosedRange& range) {
    const auto lo = static_cast<long long>(std::ceil(range.lo)), hi = static_cast<long long>(std::floor(range.hi));
    const auto pick = stream_.uniformIndex(static_cast<std::uint64_t>(hi - lo + 1));
    return static_cast<double>(lo + static_cast<long long>(pick));
  }
  /// One of the N materials, uniformly.
  template <std::size_t N>
  const Material& material(const Material (&materials)[N]) {
    return materials[stream_.uniformIndex(N)];
  }

private:
  RandomStream& stream_;
};

/// Collects a container's fields, every length rounded to 1 / kLengthSteps.
class Builder {
public:
  ContainerModel model;

  /// A cylinder along z from z0 to z1 with its axis at (x, y).
  void cylinder(const std::string& name, double radius, double z0, double z1, double x = 0.0, double y = 0.0) {
    z0 = ql(z0), z1 = ql(z1);
    add(name, Shape::cylinder(ql(radius), ql(z1 - z0)), Vec3(ql(x), ql(y), 0.5 * (z0 + z1)),
        Eigen::Matrix3d::Identity());
  }
  /// A box with the given corner ranges.
  void box(const std::string& name, const Vec3& lo, const Vec3& hi) {
    const Vec3 a = lo.unaryExpr([](double v) { return ql(v); }), b = hi.unaryExpr([](double v) { return ql(v); });
    add(name, Shape::box(ql(b.x() - a.x()), ql(b.y() - a.y()), ql(b.z() - a.z())), 0.5 * (a + b),
        Eigen::Matrix3d::Identity());
  }
  /// A box of full extents `size` centred at `centre`, rotated by `rotation`.
  void rotatedBox(const std::string& name, const Vec3& size, const Vec3& centre, const Eigen::Matrix3d& rotation) {
    add(name, Shape::box(ql(size.x()), ql(size.y()), ql(size.z())), centre, rotation);
  }
  /// A capsule whose straight segment runs from a to b, in the xz plane.
  void capsule(const std::string& name, double radius, const Vec3& a, const Vec3& b) {
    const Vec3 d = b - a;
    const double pitch = std::atan2(d.x(), d.z());  // Ry(pitch) turns z into d's direction
    add(name, Shape::capsule(ql(radius), ql(d.norm())), 0.5 * (a + b), rpyToMatrix(Vec3(0.0, pitch, 0.0)));
  }
  /// A horizontal round mouth.
  void circleMouth(double x, double y, double z, double radius, int segments) {
    for (int i = 0; i < segments; ++i) {
      const double angle = 2.0 * kPi * i / segments;
      model.mouth.emplace_back(qc(x + radius * std::cos(angle)), qc(y + radius * std::sin(angle)), ql(z));
    }
  }
  /// The graspable cylinder on the z axis from z0 to z1, `width` across.
  void grasp(double z0, double z1, double width) {
    model.graspable = GraspCylinder{Vec3(0, 0, ql(z0)), Vec3(0, 0, ql(z1)), width};
  }
  /// A handle on -x reaching `reach` out from a body of radius `r`, `thickness` across, from z0 to
  /// z1: its bar is the vertical line through the handle's middle, grasped across its thickness by
  /// a hand coming in along +x (towards the body).
  void handle(double r, double reach, double thickness, double z0, double z1) {
    const double x = ql(-(r + 0.5 * reach));
    model.handle = GraspHandle{GraspCylinder{Vec3(x, 0, ql(z0)), Vec3(x, 0, ql(z1)), ql(thickness)}, Vec3::UnitX(),
                               deg2rad(45.0)};
  }
  /// A round inner prism from `bottom` (the inside of the base) to `top` (the mouth), container
  /// frame z, and the mouth's opening.
  void innerRound(double radius, double bottom, double top, double opening) {
    model.inner.radius = ql(radius);
    setInnerSpan(bottom, top, opening);
  }
  /// A polygonal inner prism from `bottom` to `top` and the mouth's opening.
  void innerFootprint(std::vector<Eigen::Vector2d> footprint, double bottom, double top, double opening) {
    for (auto& p : footprint) p = Eigen::Vector2d(ql(p.x()), ql(p.y()));
    model.inner.footprint = std::move(footprint);
    setInnerSpan(bottom, top, opening);
  }
  /// The empty mass, rounded to 1 / kMassSteps.
  void mass(double kilograms) { model.empty_mass = std::round(kilograms * kMassSteps) / kMassSteps; }

private:
  void add(const std::string& name, const Shape& shape, const Vec3& centre, const Eigen::Matrix3d& rotation) {
    CollisionShape c;
    c.name = name;
    c.shape = shape;
    c.origin = Pose::Identity();
    c.origin.linear() = rotation;
    c.origin.translation() = Vec3(qc(centre.x()), qc(centre.y()), qc(centre.z()));
    model.collision.push_back(c);
  }
  void setInnerSpan(double bottom, double top, double opening) {
    model.inner.bottom = ql(bottom);
    model.inner.height = ql(ql(top) - model.inner.bottom);
    model.inner.mouth_opening = ql(opening);
  }
};

/// Volume of a round open shell: a side wall of `wall` on a cylinder of outer `radius` and
/// `height`, and a bottom `base` thick [m^3].
double cupShellVolume(double radius, double height, double wall, double base) {
  const double inner = radius - wall;
  return kPi * (radius * radius - inner * inner) * std::max(0.0, height - base) + kPi * radius * radius * base;
}

/// "84" for 0.084 m: whole millimetres, for descriptions.
std::string mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f", metres * 1e3);
  return text;
}

/// "84 x 97 mm".
std::string millimetres(double a, double b) { return mm(a) + " x " + mm(b) + " mm"; }

/// Everything one family function fills in.
struct Made {
  Builder b;
  std::string description;
};

// ---------------------------------------------------------------------------------------------
// The families. Each draws in a fixed order; the frame's origin is the bottom centre, z up.

void makeCup(Draw& draw, Made& out) {
  const Material& m = draw.material(kCupMaterials);
  const double r = draw.half(kCupDiameter), h = draw.length(kCupHeight);
  const double wall = draw(m.wall), base = draw(m.base);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kCupPourDeg));
  out.b.cylinder("body", r, 0.0, h);
  const double ri = ql(r - wall);
  out.b.circleMouth(0, 0, h, ri, kRoundMouthSegments);
  out.b.innerRound(ri, base, h, 2.0 * ri);
  out.b.grasp(0.2 * h, 0.8 * h, 2.0 * r);
  out.b.mass(m.density * cupShellVolume(r, h, wall, base));
  out.description = std::string(m.name) + " cup, " + millimetres(2 * r, h);
}

void makeMug(Draw& draw, Made& out) {
  const Material& m = kMugMaterial;
  const double r = draw.half(kMugDiameter), h = draw.length(kMugHeight);
  const double wall = draw(m.wall), base = draw(m.base);
  const double reach = draw.length(kMugHandleReach), thickness = draw.length(kMugHandleThickness);
  const double span = ql(draw(kMugHandleSpan) * h), top = ql(h - draw(kMugHandleTopGap));
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kMugPourDeg));
  out.b.cylinder("body", r, 0.0, h);
  out.b.box("handle", Vec3(-(r + reach), -0.5 * thickness, top - span), Vec3(-r, 0.5 * thickness, top));
  out.b.handle(r, reach, thickness, top - span, top);
  const double ri = ql(r - wall);
  out.b.circleMouth(0, 0, h, ri, kRoundMouthSegments);
  out.b.innerRound(ri, base, h, 2.0 * ri);
  out.b.grasp(0.2 * h, 0.8 * h, 2.0 * r);
  const double handle = 2.0 * (span + reach) * thickness * kHandleLoopDepth;
  out.b.mass(m.density * (cupShellVolume(r, h, wall, base) + handle));
  out.description = "ceramic mug, " + millimetres(2 * r, h) + ", handle on -x";
}

void makeStemmedGlass(Draw& draw, Made& out) {
  const Material& m = kGlassMaterial;
  const double h = draw.length(kGlassHeight), r = draw.half(kGlassBowlDiameter);
  const double stem_top = ql(draw(kGlassStemShare) * h);
  const double stem_r = draw.length(kGlassStemRadius), foot_r = draw.length(kGlassFootRadius);
  const double foot_t = draw.length(kGlassFootThickness);
  const double wall = draw(m.wall), base = ql(draw(m.base));
  const bool hold_stem = draw.chance(0.5);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kGlassPourDeg));
  out.b.cylinder("foot", foot_r, 0.0, foot_t);
  out.b.cylinder("stem", stem_r, foot_t, stem_top);
  out.b.cylinder("body", r, stem_top, h);  // the bowl
  const double ri = ql(r - wall);
  out.b.circleMouth(0, 0, h, ri, kRoundMouthSegments);
  out.b.innerRound(ri, stem_top + base, h, 2.0 * ri);
  const double stem_len = stem_top - foot_t, bowl_len = h - stem_top;
  if (hold_stem)
    out.b.grasp(foot_t + 0.2 * stem_len, foot_t + 0.8 * stem_len, 2.0 * stem_r);
  else
    out.b.grasp(stem_top + 0.25 * bowl_len, stem_top + 0.7 * bowl_len, 2.0 * r);
  const double volume = cupShellVolume(r, bowl_len, wall, base) + kPi * stem_r * stem_r * stem_len +
                        kPi * foot_r * foot_r * foot_t;
  out.b.mass(m.density * volume);
  out.description = "stemmed glass, " + millimetres(2 * r, h) + ", held at the " + (hold_stem ? "stem" : "bowl");
}

void makeBottle(Draw& draw, Made& out) {
  const Material& m = draw.material(kBottleMaterials);
  const double r = draw.half(kBottleDiameter), h = draw.length(kBottleHeight);
  const double body_top = ql(draw(kBottleBodyShare) * h);
  const double shoulder_top = ql(body_top + draw(kBottleShoulderShare) * h);
  const double neck_r = draw.length(kBottleNeckRadius), finish = draw(kBottleFinishWall);
  const double wall = draw(m.wall), base = draw(m.base);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kBottlePourDeg));
  const double shoulder_r = ql(0.5 * (r + neck_r));
  out.b.cylinder("body", r, 0.0, body_top);
  out.b.cylinder("shoulder", shoulder_r, body_top, shoulder_top);
  out.b.cylinder("neck", neck_r, shoulder_top, h);
  const double mouth_r = ql(neck_r - finish);
  out.b.circleMouth(0, 0, h, mouth_r, kSmallMouthSegments);
  out.b.innerRound(r - wall, base, h, 2.0 * mouth_r);  // the body's prism up to the neck's top
  out.b.grasp(0.15 * body_top, 0.85 * body_top, 2.0 * r);
  const double shoulder_h = shoulder_top - body_top, neck_h = h - shoulder_top;
  const double side = 2.0 * kPi * r * body_top + kPi * (r + neck_r) * std::hypot(r - neck_r, shoulder_h);
  const double volume = wall * side + kPi * r * r * base + kPi * (neck_r * neck_r - mouth_r * mouth_r) * neck_h;
  out.b.mass(m.density * volume);
  out.description = std::string(m.name) + " bottle, " + millimetres(2 * r, h) + ", " +
                    mm(2 * mouth_r) + " mm mouth";
}

void makePourer(Draw& draw, Made& out) {
  const Material& m = draw.material(kPourerMaterials);
  const double r = draw.half(kPourerDiameter), body_h = draw.length(kPourerBodyHeight);
  const double lid_h = draw.length(kPourerLidHeight);
  const double spout_r = draw.length(kPourerSpoutRadius), spout_len = draw.length(kPourerSpoutLength);
  const double offset = draw.length(ClosedRange{kPourerSpoutOffset.lo, std::min(kPourerSpoutOffset.hi, r - spout_r)});
  const double wall = draw(m.wall), base = draw(m.base);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kPourerPourDeg));
  const double lid_top = body_h + lid_h, top = lid_top + spout_len;
  out.b.cylinder("body", r, 0.0, body_h);
  out.b.cylinder("lid", r, body_h, lid_top);
  out.b.cylinder("spout", spout_r, lid_top, top, offset, 0.0);
  const double mouth_r = ql(spout_r - kPourerSpoutWall);
  out.b.circleMouth(offset, 0, top, mouth_r, kSmallMouthSegments);
  out.b.innerRound(r - wall, base, top, 2.0 * mouth_r);
  out.b.grasp(0.15 * body_h, 0.85 * body_h, 2.0 * r);
  const double lid = kPi * r * r * kPourerLidWall + 2.0 * kPi * r * lid_h * kPourerLidWall +
                     2.0 * kPi * spout_r * spout_len * kPourerSpoutWall;
  out.b.mass(m.density * cupShellVolume(r, body_h, wall, base) + kPolypropyleneDensity * lid);
  out.description =
      std::string(m.name) + " pourer, " + millimetres(2 * r, top) + ", spout " + mm(offset) + " mm off the axis";
}

void makeCarton(Draw& draw, Made& out) {
  const double half = draw.half(kCartonSide), s = 2.0 * half;
  const double body_h = ql(std::min(draw(kCartonBodyRatio) * s, kCartonMaxBodyHeight));
  const double fin_h = draw.length(kCartonFinHeight);
  const double cap_r = ql(std::min(draw(kCartonCapRadius), 0.25 * s)), cap_rise = draw.length(kCartonCapRise);
  const double cap_mass = draw(kCartonCapMass);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kCartonPourDeg));
  const double ridge = body_h + half;
  out.b.box("body", Vec3(-half, -half, 0.0), Vec3(half, half, body_h));
  // The gable: a square prism along y turned 45 degrees about y; its upper half is the roof.
  out.b.rotatedBox("gable", Vec3(s / std::sqrt(2.0), s, s / std::sqrt(2.0)), Vec3(0, 0, body_h),
                   rpyToMatrix(Vec3(0.0, 0.25 * kPi, 0.0)));
  out.b.box("fin", Vec3(-0.5 * kCartonFinThickness, -half, ridge - 0.5 * fin_h),
            Vec3(0.5 * kCartonFinThickness, half, ridge + fin_h));
  // The cap on the +x slope (z = ridge - x), a quarter side off the axis.
  const double x = ql(0.25 * s);
  const double cap_bottom = ridge - (x + cap_r), cap_top = ql(ridge - (x - cap_r) + cap_rise);
  out.b.cylinder("spout", cap_r, cap_bottom, cap_top, x, 0.0);
  const double mouth_r = ql(cap_r - kCartonCapWall);
  out.b.circleMouth(x, 0, cap_top, mouth_r, kSmallMouthSegments);
  const double in = half - kCartonBoardThickness;
  out.b.innerFootprint({{-in, -in}, {in, -in}, {in, in}, {-in, in}}, kCartonBoardThickness, cap_top, 2.0 * mouth_r);
  out.b.grasp(0.2 * body_h, 0.8 * body_h, s);
  const double area = 4.0 * s * body_h + s * s + 2.0 * s * half * std::sqrt(2.0) + 2.0 * s * fin_h;
  out.b.mass(kCartonBoardAreal * area + cap_mass);
  out.description = "gable-top carton, " + mm(s) + " x " + mm(s) + " x " + mm(body_h) +
                    " mm under the gable, screw cap on the +x slope";
}

void makeJug(Draw& draw, Made& out) {
  const Material& m = draw.material(kJugMaterials);
  const double r = draw.half(kJugDiameter), h = draw.length(kJugHeight);
  const double reach = draw.length(kJugLipReach), half_angle = deg2rad(draw(kJugLipHalfAngleDeg));
  const double handle_reach = draw.length(kJugHandleReach), handle_t = draw.length(kJugHandleThickness);
  const double span = ql(draw(kJugHandleSpan) * h);
  const double wall = draw(m.wall), base = draw(m.base);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kJugPourDeg));
  const double ri = ql(r - wall), tip = r + reach;
  out.b.cylinder("body", r, 0.0, h);
  const double lip_half_width = ri * std::sin(half_angle);
  out.b.box("spout", Vec3(ri * std::cos(half_angle), -lip_half_width, h - kJugLipThickness),
            Vec3(tip, lip_half_width, h));
  const double handle_top = ql(kJugHandleTop * h);
  out.b.box("handle", Vec3(-(r + handle_reach), -0.5 * handle_t, handle_top - span),
            Vec3(-r, 0.5 * handle_t, handle_top));
  out.b.handle(r, handle_reach, handle_t, handle_top - span, handle_top);
  // The rim circle swelling into the lip: radius ri + (tip - ri) cos^2(pi/2 phi/half_angle) near +x.
  for (int i = 0; i < kLipMouthSegments; ++i) {
    const double phi = 2.0 * kPi * i / kLipMouthSegments, wrapped = phi > kPi ? phi - 2.0 * kPi : phi;
    double rho = ri;
    if (std::abs(wrapped) < half_angle) rho += (tip - ri) * std::pow(std::cos(0.5 * kPi * wrapped / half_angle), 2);
    out.b.model.mouth.emplace_back(ql(rho * std::cos(phi)), ql(rho * std::sin(phi)), ql(h));
  }
  out.b.innerRound(ri, base, h, 2.0 * ri);
  out.b.grasp(0.15 * h, 0.65 * h, 2.0 * r);
  const double handle = 2.0 * (span + handle_reach) * handle_t * kHandleLoopDepth;
  out.b.mass(m.density * (cupShellVolume(r, h, wall, base) + handle));
  out.description = std::string(m.name) + " jug, " + millimetres(2 * r, h) + ", lip on +x, handle on -x";
}

void makeKettle(Draw& draw, Made& out) {
  const Material& m = kKettleMaterial;
  const double r = draw.half(kKettleDiameter), body_h = draw.length(kKettleBodyHeight);
  const double knob_r = draw.length(kKettleKnobRadius), knob_h = draw.length(kKettleKnobHeight);
  const double spout_r = draw.length(kKettleSpoutRadius);
  const double spout_base = ql(draw(kKettleSpoutBase) * body_h), spout_tip = ql(draw(kKettleSpoutTip) * body_h);
  const double reach = draw.length(kKettleSpoutReach);
  const double handle_reach = draw.length(kKettleHandleReach), handle_t = draw.length(kKettleHandleThickness);
  const double span = ql(draw(kKettleHandleSpan) * body_h);
  const double wall = draw(m.wall), base = draw(m.base);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kKettlePourDeg));
  out.b.cylinder("body", r, 0.0, body_h);
  out.b.cylinder("knob", knob_r, body_h, body_h + knob_h);
  out.b.box("handle", Vec3(-(r + handle_reach), -0.5 * handle_t, body_h - span), Vec3(-r, 0.5 * handle_t, body_h));
  out.b.handle(r, handle_reach, handle_t, body_h - span, body_h);
  // The spout: a straight capsule from inside the wall low on +x to the tip, where the mouth is
  // (inside the cap's sphere; the cap is the spout's lip).
  const Vec3 from(r - spout_r, 0.0, spout_base), tip(ql(r + reach), 0.0, spout_tip);
  out.b.capsule("spout", spout_r, from, tip);
  const double mouth_r = ql(std::max(spout_r - kKettleSpoutWall, kKettleMinMouthRadius));
  out.b.circleMouth(tip.x(), 0, tip.z(), mouth_r, kSmallMouthSegments);
  out.b.innerRound(r - wall, base, spout_tip, 2.0 * mouth_r);  // water above the tip would run out
  out.b.grasp(0.15 * body_h, 0.6 * body_h, 2.0 * r);
  const double shell = cupShellVolume(r, body_h, wall, base) + kPi * r * r * wall;  // with the lid
  const double spout = 2.0 * kPi * spout_r * (tip - from).norm() * kKettleSpoutWall;
  const double handle = 2.0 * (span + handle_reach) * handle_t * kKettleHandleLoopDepth;
  out.b.mass(m.density * (shell + spout) + kKettleHandleDensity * handle);
  out.description = "stainless steel kettle, " + millimetres(2 * r, body_h) + ", spout reaching " + mm(reach) +
                    " mm out on +x, handle on -x";
}

void makeJar(Draw& draw, Made& out) {
  const Material& m = draw.material(kJarMaterials);
  const double r = draw.half(kJarDiameter), h = draw.length(kJarHeight);
  const double neck_h = draw.length(kJarNeckHeight), neck_r = ql(draw(kJarNeckShare) * r);
  const double finish = draw(kJarFinishWall);
  const double wall = draw(m.wall), base = draw(m.base);
  out.b.model.initial_pouring_angle = deg2rad(draw.degrees(kJarPourDeg));
  const double body_top = h - neck_h;
  out.b.cylinder("body", r, 0.0, body_top);
  out.b.cylinder("neck", neck_r, body_top, h);
  const double mouth_r = ql(neck_r - finish);
  out.b.circleMouth(0, 0, h, mouth_r, kRoundMouthSegments);
  out.b.innerRound(r - wall, base, h, 2.0 * mouth_r);
  out.b.grasp(0.15 * body_top, 0.85 * body_top, 2.0 * r);
  const double neck = kPi * (neck_r * neck_r - mouth_r * mouth_r) * neck_h;
  out.b.mass(m.density * (cupShellVolume(r, body_top, wall, base) + neck));
  out.description = std::string(m.name) + " jar, " + millimetres(2 * r, h) + ", wide mouth";
}

void makeBowl(Draw& draw, Made& out) {
  const Material& m = draw.material(kBowlMaterials);
  const double r = draw.half(kBowlDiameter), h = ql(draw(kBowlHeightRatio) * 2.0 * r);
  const double foot_r = ql(draw(kBowlFootShare) * r), foot_h = draw.length(kBowlFootHeight);
  const double wall = draw(m.wall);
  out.b.cylinder("foot", foot_r, 0.0, foot_h);
  out.b.cylinder("body", r, foot_h, h);
  const double rim = ql(r - wall), depth = h - foot_h;
  out.b.circleMouth(0, 0, h, rim, kRoundMouthSegments);
  // A spherical cap of rim radius a and depth d holds pi d (3 a^2 + d^2) / 6: the prism of equal volume.
  out.b.innerRound(std::sqrt((3.0 * rim * rim + depth * depth) / 6.0), foot_h, h, 2.0 * rim);
  out.b.mass(m.density * (wall * kPi * (rim * rim + depth * depth) + 2.0 * kPi * foot_r * foot_h * kBowlFootWall));
  out.description = std::string(m.name) + " bowl, " + millimetres(2 * r, h);
}

void makeTray(Draw& draw, Made& out) {
  const Material& m = draw.material(kTrayMaterials);
  const double x = draw.half(kTrayLength), length = 2.0 * x;
  const double y = ql(0.5 * std::max(draw(kTrayWidthRatio) * length, kTrayMinWidth)), width = 2.0 * y;
  const double h = draw.length(kTrayHeight), sheet = draw(m.wall);
  const double c = ql(std::max(sheet, kTrayMinCollisionWall));
  out.b.box("body", Vec3(-x, -y, 0.0), Vec3(x, y, c));
  out.b.box("wall_px", Vec3(x - c, -y, 0.0), Vec3(x, y, h));
  out.b.box("wall_nx", Vec3(-x, -y, 0.0), Vec3(-x + c, y, h));
  out.b.box("wall_py", Vec3(-x + c, y - c, 0.0), Vec3(x - c, y, h));
  out.b.box("wall_ny", Vec3(-x + c, -y, 0.0), Vec3(x - c, -y + c, h));
  const double ix = ql(x - c), iy = ql(y - c);
  out.b.model.mouth = {Vec3(ix, iy, h), Vec3(-ix, iy, h), Vec3(-ix, -iy, h), Vec3(ix, -iy, h)};
  out.b.innerFootprint({{-ix, -iy}, {ix, -iy}, {ix, iy}, {-ix, iy}}, c, h, 2.0 * iy);
  out.b.mass(m.density * sheet * (length * width + 2.0 * (length + width) * h));
  out.description = std::string(m.name) + " tray, " + mm(length) + " x " + mm(width) + " x " + mm(h) + " mm";
}

void makePlate(Draw& draw, Made& out) {
  const Material& m = kPlateMaterial;
  const double r = draw.half(kPlateDiameter), h = draw.length(kPlateHeight);
  const double well = ql(draw(kPlateWellShare) * r), t = draw(m.wall);
  out.b.cylinder("body", r, 0.0, h);
  out.b.circleMouth(0, 0, h, well, kPlateMouthSegments);
  out.b.innerRound(well, t, h, 2.0 * well);
  out.b.mass(m.density * kPi * r * r * t * kPlateShapeFactor);
  out.description = "porcelain plate, " + millimetres(2 * r, h);
}

/// A family's name, bounds and maker.
struct FamilyEntry {
  ContainerFamily family;
  const char* name;
  const FamilyRanges* ranges;
  void (*make)(Draw&, Made&);
};

const FamilyEntry kFamilies[] = {
    {ContainerFamily::Cup, "cup", &kCupRanges, makeCup},
    {ContainerFamily::Mug, "mug", &kMugRanges, makeMug},
    {ContainerFamily::StemmedGlass, "stemmed_glass", &kGlassRanges, makeStemmedGlass},
    {ContainerFamily::Bottle, "bottle", &kBottleRanges, makeBottle},
    {ContainerFamily::Pourer, "pourer", &kPourerRanges, makePourer},
    {ContainerFamily::Carton, "carton", &kCartonRanges, makeCarton},
    {ContainerFamily::Jug, "jug", &kJugRanges, makeJug},
    {ContainerFamily::Kettle, "kettle", &kKettleRanges, makeKettle},
    {ContainerFamily::Jar, "jar", &kJarRanges, makeJar},
    {ContainerFamily::Bowl, "bowl", &kBowlRanges, makeBowl},
    {ContainerFamily::Tray, "tray", &kTrayRanges, makeTray},
    {ContainerFamily::Plate, "plate", &kPlateRanges, makePlate},
};

const FamilyEntry& entry(ContainerFamily family) {
  for (const auto& e : kFamilies)
    if (e.family == family) return e;
  throw InvalidArgument("family", "unknown family " + std::to_string(static_cast<int>(family)));
}

/// "cup, mug, ..., plate or all".
std::string familyList() {
  std::string list;
  for (const auto& e : kFamilies) list += std::string(e.name) + ", ";
  return list.substr(0, list.size() - 2) + " or all";
}

}  // namespace

const std::vector<ContainerFamily>& allContainerFamilies() {
  static const std::vector<ContainerFamily> families = [] {
    std::vector<ContainerFamily> out;
    for (const auto& e : kFamilies) out.push_back(e.family);
    return out;
  }();
  return families;
}

const char* toString(ContainerFamily family) { return entry(family).name; }

ContainerFamily containerFamilyFromName(const std::string& name) {
  for (const auto& e : kFamilies)
    if (name == e.name) return e.family;
  throw InvalidArgument("family", "unknown family '" + name + "'; expects " + familyList());
}

const FamilyRanges& familyRanges(ContainerFamily family) { return *entry(family).ranges; }

GeneratedContainer generateContainer(ContainerFamily family, std::uint64_t seed, std::uint64_t index) {
  const FamilyEntry& e = entry(family);
  RandomStream stream = RandomStream(seed).child(index);
  Draw draw(stream);
  Made made;
  made.b.model.name = std::string(e.name) + "_" + std::to_string(seed) + "_" + std::to_string(index);
  made.b.model.role = draw.chance(e.ranges->source_share) ? ContainerRole::Source : ContainerRole::Receiver;
  e.make(draw, made);
  GeneratedContainer out;
  out.family = family;
  // A family that is sometimes either says which this one is.
  const bool mixed = e.ranges->source_share > 0.0 && e.ranges->source_share < 1.0;
  out.description = (mixed && made.b.model.role == ContainerRole::Receiver ? "receiver: " : "") + made.description;
  ContainerYamlOptions options;
  options.comment = "Generated: family " + std::string(e.name) + ", seed " + std::to_string(seed) + ", container " +
                    std::to_string(index) + " (decant models generate; docs/model_formats.md \"Generated families\").";
  options.description = out.description;
  out.yaml = containerYaml(made.b.model, options);
  out.model = parseContainer(out.yaml, made.b.model.name + ".yaml");
  return out;
}

std::vector<GeneratedContainer> generateContainers(const std::string& family, std::uint64_t seed, long long count) {
  const bool all = family == "all";
  const ContainerFamily one = all ? ContainerFamily::Cup : containerFamilyFromName(family);
  if (count < 1 || count > kMaxGeneratedContainers)
    throw InvalidArgument("count", "must be in 1.." + std::to_string(kMaxGeneratedContainers) + ", got " +
                                       std::to_string(count));
  const auto& families = allContainerFamilies();
  std::vector<GeneratedContainer> out;
  out.reserve(static_cast<std::size_t>(count));
  for (long long i = 0; i < count; ++i) {
    const ContainerFamily f = all ? families[static_cast<std::size_t>(i) % families.size()] : one;
    out.push_back(generateContainer(f, seed, static_cast<std::uint64_t>(i)));
  }
  return out;
}

std::vector<std::string> writeGeneratedContainers(const std::vector<GeneratedContainer>& containers,
                                                  const std::string& directory) {
  if (directory.empty()) throw InvalidArgument("directory", "is empty");
  const fs::path root(directory), folder = root / "containers";
  std::error_code error;
  if (fs::exists(root, error) && !fs::is_directory(root, error))
    throw InvalidArgument("directory", "'" + directory + "' exists and is not a directory");
  fs::create_directories(folder, error);
  if (error) throw InvalidArgument("directory", "cannot create '" + folder.string() + "': " + error.message());
  std::vector<std::string> paths;
  std::set<std::string> names;
  for (const auto& c : containers) {
    const fs::path file = folder / (c.model.name + ".yaml");
    if (!names.insert(c.model.name).second)
      throw InvalidArgument("containers", "name '" + c.model.name + "' is given twice");
    if (fs::exists(file, error))
      throw InvalidArgument("directory", "'" + file.string() + "' exists; files are never overwritten " +
                                             "(remove them, or write to a new folder)");
    paths.push_back(file.string());
  }
  for (std::size_t i = 0; i < containers.size(); ++i) {
    std::ofstream out(paths[i], std::ios::binary);
    out << containers[i].yaml;
    out.close();
    if (!out) throw InvalidArgument("directory", "cannot write '" + paths[i] + "'");
  }
  return paths;
}

}  // namespace decant
