#include "decant/sim/flow_model.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/model/model_library.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace decant {
namespace {

/// Rotation by theta about the container's +y axis: its +x side goes down.
Eigen::Matrix3d tiltX(double theta) { return Eigen::AngleAxisd(theta, Vec3::UnitY()).toRotationMatrix(); }

const ModelLibrary& library() {
  static const ModelLibrary instance;
  return instance;
}

/// The shaking skills' motions (REFERENCE §2): 2.5 Hz sinusoids; A 0.08 m vertical with the source
/// upside down, B(phi) 0.032 m along [sin phi, 0, -cos phi] in the source frame at a pouring tilt.
struct Shake {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 direction = Vec3::UnitZ();  // world
  double amplitude = 0.0;          // [m]
  double frequency = 2.5;          // [Hz]

  static Shake a() { return {tiltX(kPi), Vec3::UnitZ(), 0.08}; }
  static Shake b(double phi, double tilt) {
    return {tiltX(tilt), tiltX(tilt) * Vec3(std::sin(phi), 0.0, -std::cos(phi)), 0.032};
  }
  FlowInput at(double t) const {
    const double w = 2.0 * kPi * frequency;
    return {rotation, -amplitude * w * w * std::sin(w * t) * direction};
  }
};

constexpr double kDt = 0.02;  // the state machines' control step (REFERENCE §2)

/// Seconds until `target` [kg] has left while shaking; tmax when it never does.
double timeToPour(FlowModel& flow, const Shake& shake, double target, double tmax) {
  for (double t = 0.0; t < tmax; t += kDt) {
    flow.step(shake.at(t), kDt);
    if (flow.totalOutflow() >= target) return t + kDt;
  }
  return tmax;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// The tilt at which shaking B runs in these tests: 0.3 rad past the onset of `fill` [kg].
double shakingTilt(const FlowModel& flow, double fill, const MaterialModel& material) {
  return flow.volume().onsetTilt(fill / material.bulk_density, Eigen::Matrix3d::Identity(), Vec3::UnitY()) + 0.3;
}

TEST(FlowModel, WeirLawForWaterWithAKnownHead) {
  const ContainerModel cup = library().container("cup_wide");
  const MaterialModel water = library().material("water");
  const double fill = 0.25;
  FlowModel flow(cup, water, fill, 1);
  const double onset = flow.volume().onsetTilt(fill / water.bulk_density, Eigen::Matrix3d::Identity(), Vec3::UnitY());
  const Eigen::Matrix3d r = tiltX(onset + 0.15);
  const double head = flow.volume().headAboveLip(fill / water.bulk_density, r);
  ASSERT_GT(head, 0.002);
  const double b = flow.volume().lipWidth(head, r);
  ASSERT_GT(b, 0.01);
  const double dt = 1e-4;  // short, so the excess above the lip does not cap the step
  flow.step({r, Vec3::Zero()}, dt);
  // REFERENCE §5: q = (2/3) C_d b sqrt(2 g) h^1.5, C_d = 0.62; water is the viscous reference.
  const double expected = water.bulk_density * 2.0 / 3.0 * 0.62 * b * std::sqrt(2.0 * kGravity) * std::pow(head, 1.5);
  EXPECT_NEAR(flow.lastOutflow() / dt, expected, 1e-9 * expected);
  EXPECT_TRUE(flow.flowing());
  EXPECT_NEAR(flow.exitSpeed(), std::sqrt(2.0 * kGravity * head), 1e-8);
  EXPECT_NEAR(flow.lipPoint().x(), 0.036, 1e-12);  // the rim point on the downhill side
}

TEST(FlowModel, ViscousSaucePoursSlowerByTheDocumentedFactor) {
  const ContainerModel cup = library().container("cup_wide");
  MaterialModel water = library().material("water");
  MaterialModel sauce = water;
  sauce.viscosity = library().material("sauce").viscosity;  // same density: only the slowing differs
  FlowModel thin(cup, water, 0.25, 1), thick(cup, sauce, 0.25, 1);
  const FlowInput input{tiltX(1.1), Vec3::Zero()};
  thin.step(input, 1e-4);
  thick.step(input, 1e-4);
  ASSERT_GT(thin.lastOutflow(), 0.0);
  EXPECT_GT(thick.lastOutflow(), 0.0);  // it still pours
  EXPECT_NEAR(thick.lastOutflow() / thin.lastOutflow(), std::pow(0.001 / 2.5, 0.25), 1e-9);
}

TEST(FlowModel, BeverlooRateForRiceThroughABottleNeck) {
  // bottle_water: D = 21 mm, rice d = 2 mm: D/d = 10.5, far from clogging.
  const ContainerModel bottle = library().container("bottle_water");
  const MaterialModel rice = library().material("rice");
  FlowModel flow(bottle, rice, 0.2, 3);
  const double expected = 0.58 * rice.bulk_density * std::sqrt(kGravity) * std::pow(0.021 - 1.5 * 0.002, 2.5);
  EXPECT_NEAR(flow.beverlooRate(), expected, 1e-12 * expected);
  flow.step({tiltX(kPi), Vec3::Zero()}, kDt);  // upside down: a deep head, Beverloo limits
  EXPECT_NEAR(flow.lastOutflow() / kDt, expected, 1e-9 * expected);
  EXPECT_DOUBLE_EQ(flow.jamRate(), 0.0);

  // Just past the onset the head over the lip cannot feed Beverloo's rate: the weir caps it.
  FlowModel shallow(bottle, rice, 0.2, 3);
  const double v = 0.2 / rice.bulk_density;
  const double onset = shallow.volume().onsetTilt(v, Eigen::Matrix3d::Identity(), Vec3::UnitY(), 1e-6);
  const Eigen::Matrix3d r = tiltX(onset + 0.004);
  const double head = shallow.volume().headAboveLip(v, r);
  const double weir = rice.bulk_density * 2.0 / 3.0 * 0.62 * shallow.volume().lipWidth(head, r) *
                      std::sqrt(2.0 * kGravity) * std::pow(head, 1.5);
  ASSERT_LT(weir, expected);
  shallow.step({r, Vec3::Zero()}, 1e-4);
  EXPECT_NEAR(shallow.lastOutflow() / 1e-4, weir, 1e-9 * weir);
}

TEST(FlowModel, GrainScaleOpeningsTrickleAndOversizedGrainsDoNotPass) {
  const ContainerModel b3 = library().container("bottle_jam_b3");  // D = 10 mm
  const MaterialModel peas = library().material("peas");            // d = 7 mm: D - k d < d
  const FlowModel flow(b3, peas, 0.1, 1);
  const double at_d = 0.58 * peas.bulk_density * std::sqrt(kGravity) * std::pow(0.007, 2.5);
  EXPECT_NEAR(flow.beverlooRate(), flow.parameters().small_opening_trickle * at_d, 1e-15);
  const FlowModel clips(b3, library().material("paper_clips"), 0.05, 1);  // 15 mm clips, 10 mm hole
  EXPECT_EQ(clips.beverlooRate(), 0.0);
  FlowModel stuck(b3, library().material("paper_clips"), 0.05, 1);
  for (int i = 0; i < 100; ++i) stuck.step({tiltX(kPi), Vec3::Zero()}, kDt);
  EXPECT_EQ(stuck.totalOutflow(), 0.0);
}

TEST(FlowModel, NoFlowBelowTheOnsetTiltFlowAbove) {
  for (const char* name : {"cup_wide", "bottle_water", "can_soda"}) {
    for (const char* material : {"rice", "water"}) {
      const ContainerModel c = library().container(name);
      const MaterialModel m = library().material(material);
      const double fill = 0.4 * c.inner.radius * c.inner.radius * kPi * c.inner.height * m.bulk_density;
      FlowModel flow(c, m, fill, 2);
      const double onset = flow.volume().onsetTilt(fill / m.bulk_density, Eigen::Matrix3d::Identity(), Vec3::UnitY());
      ASSERT_GT(onset, 0.3) << name;
      ASSERT_LT(onset, kPi) << name;
      for (double tilt = 0.0; tilt < onset - 0.01; tilt += 0.01) flow.advance(tilt, kDt);
      for (int i = 0; i < 100; ++i) flow.advance(onset - 0.01, kDt);
      EXPECT_EQ(flow.totalOutflow(), 0.0) << name << " " << material;
      EXPECT_FALSE(flow.flowing());
      EXPECT_EQ(flow.exitSpeed(), 0.0);
      for (int i = 0; i < 10; ++i) flow.advance(onset + 0.03, kDt);
      EXPECT_GT(flow.totalOutflow(), 1e-4) << name << " " << material;
      EXPECT_TRUE(flow.flowing()) << name << " " << material;
    }
  }
}

TEST(FlowModel, MassIsConserved) {
  for (const char* material : {"water", "rice", "coffee_powder", "peas"}) {
    const MaterialModel m = library().material(material);
    for (const char* name : {"cup_wide", "bottle_jam_b4"}) {
      const ContainerModel c = library().container(name);
      const double fill = 0.5 * c.inner.radius * c.inner.radius * kPi * c.inner.height * m.bulk_density;
      FlowModel flow(c, m, fill, 9);
      double tilt = 0.0;
      for (int i = 0; i < 2000; ++i) {
        tilt = i < 1500 ? i * 0.002 : tilt - 0.004;
        FlowInput input{tiltX(tilt), Vec3(0.0, 0.0, i % 50 == 0 ? 30.0 : 0.0)};  // a tap now and then
        flow.step(input, kDt);
        ASSERT_NEAR(flow.materialMass() + flow.totalOutflow(), fill, 1e-12) << material << " " << name;
        ASSERT_GE(flow.materialMass(), 0.0);
        ASSERT_GE(flow.lastOutflow(), 0.0);
      }
      EXPECT_GT(flow.totalOutflow(), 0.0) << material << " " << name;
    }
  }
}

TEST(FlowModel, OpeningsWiderThanFiveGrainsNeverJam) {
  const struct {
    const char* container;
    const char* material;
  } cases[] = {{"bottle_water", "rice"}, {"cup_wide", "pasta"}, {"jar_coffee", "peas"}};
  for (const auto& c : cases) {
    const ContainerModel container = library().container(c.container);
    const MaterialModel material = library().material(c.material);
    ASSERT_GE(container.inner.mouth_opening / material.grain_diameter, 5.0) << c.container;
    const double fill = 0.5 * container.inner.radius * container.inner.radius * kPi * container.inner.height *
                        material.bulk_density;
    FlowModel flow(container, material, fill, 11);
    EXPECT_EQ(flow.jamRate(), 0.0);
    // A slow tip over 60 s with stops (tilting back and forth) and no shaking.
    for (int i = 0; i < 3000; ++i) {
      const double t = i * kDt;
      flow.advance(0.05 * t + 0.15 * std::sin(t), kDt);
      ASSERT_FALSE(flow.jammed()) << c.container << " " << c.material << " t " << t;
    }
    EXPECT_GT(flow.totalOutflow(), 0.5 * fill) << c.container;
  }
}

TEST(FlowModel, OpeningsNarrowerThanThreeGrainsJamAndStayJammedWithoutShaking) {
  const MaterialModel peas = library().material("peas");
  for (const char* name : {"bottle_jam_b3", "bottle_jam_b4"}) {
    int jammed_early = 0;
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      FlowModel flow(library().container(name), peas, 0.15, seed);
      ASSERT_GT(flow.jamRate(), flow.parameters().jam_rate) << name;  // D/d < 3
      double first_jam = -1.0;
      for (int i = 0; i < 1500; ++i) {  // 30 s upside down, still
        flow.step({tiltX(kPi), Vec3::Zero()}, kDt);
        if (first_jam < 0.0 && flow.jammed()) first_jam = i * kDt;
      }
      if (first_jam >= 0.0 && first_jam < 2.0) ++jammed_early;
      EXPECT_TRUE(flow.jammed()) << name << " seed " << seed;
      EXPECT_LT(flow.totalOutflow(), 0.01) << name << " seed " << seed;  // tipping alone stalls
    }
    EXPECT_GE(jammed_early, 9) << name;
  }
}

TEST(FlowModel, JamRateRisesAsTheOpeningNarrows) {
  ContainerModel cup = library().container("cup_wide");
  const MaterialModel peas = library().material("peas");  // d = 7 mm
  double previous = -1.0;
  for (double ratio : {6.0, 5.01, 4.5, 4.0, 3.5, 3.0, 2.0, 1.2}) {
    cup.inner.mouth_opening = ratio * peas.grain_diameter;
    const FlowModel flow(cup, peas, 0.1, 1);
    const double rate = flow.jamRate();
    if (ratio >= 5.0) {
      EXPECT_EQ(rate, 0.0);
    } else {
      EXPECT_GT(rate, previous) << ratio;
    }
    previous = rate;
    if (ratio == 3.0) {
      EXPECT_DOUBLE_EQ(rate, flow.parameters().jam_rate);
    }
    if (ratio == 4.0) {
      EXPECT_DOUBLE_EQ(rate, 0.25 * flow.parameters().jam_rate);  // ((5 - 4) / 2)^2
    }
  }
}

TEST(FlowModel, SameSeedSameOutflowDifferentSeedDiffers) {
  const ContainerModel b4 = library().container("bottle_jam_b4");
  const MaterialModel peas = library().material("peas");
  auto history = [&](std::uint64_t seed) {
    FlowModel flow(b4, peas, 0.15, seed);
    const Shake shake = Shake::b(kPi / 4, shakingTilt(flow, 0.15, peas));
    std::vector<double> out;
    for (int i = 0; i < 1000; ++i) {
      flow.step(shake.at(i * kDt), kDt);
      out.push_back(flow.lastOutflow());
    }
    return out;
  };
  const auto first = history(5);
  EXPECT_EQ(first, history(5));
  EXPECT_NE(first, history(6));
  EXPECT_GT(std::count_if(first.begin(), first.end(), [](double x) { return x > 0.0; }), 50);
}

TEST(FlowModel, BestShakeAngleFollowsTheGeometry) {
  const MaterialModel peas = library().material("peas");
  const FlowModel b3(library().container("bottle_jam_b3"), peas, 0.1, 1);
  const FlowModel b4(library().container("bottle_jam_b4"), peas, 0.1, 1);
  // The round hole needs more shear (seed 001 §8.1.3: phi converges near 0.6 rad for B3); the slot less.
  EXPECT_NEAR(b3.bestShakeAngle(), 0.6, 0.05);
  EXPECT_LT(b4.bestShakeAngle(), b3.bestShakeAngle() - 0.1);
  EXPECT_GT(b4.bestShakeAngle(), kPi / 8);  // still nearer pi/4 than 0 (seed 001 Table 2)
  // The efficiency peaks on the best line (either sense) and falls away from it.
  const double phi = b3.bestShakeAngle();
  const Vec3 best(std::sin(phi), 0.0, -std::cos(phi));
  EXPECT_NEAR(b3.shakeEfficiency(best), 1.0, 1e-12);
  EXPECT_NEAR(b3.shakeEfficiency(-2.0 * best), 1.0, 1e-12);
  EXPECT_LT(b3.shakeEfficiency(Vec3::UnitZ()), 0.3);
  EXPECT_LT(b3.shakeEfficiency(Vec3::UnitY()), 1e-3);
  EXPECT_EQ(b3.shakeEfficiency(Vec3::Zero()), 0.0);
}

TEST(FlowModel, ShakingAtTheBestAngleBreaksArchesFasterThanAtZero) {
  const ContainerModel b3 = library().container("bottle_jam_b3");
  const MaterialModel peas = library().material("peas");
  auto breaks = [&](double phi) {
    int count = 0;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
      FlowModel flow(b3, peas, 0.15, 100 + seed);
      const Shake shake = Shake::b(phi, shakingTilt(flow, 0.15, peas));
      bool was_jammed = false;
      for (int i = 0; i < 500; ++i) {  // 10 s
        flow.step(shake.at(i * kDt), kDt);
        if (was_jammed && !flow.jammed()) ++count;
        was_jammed = flow.jammed();
      }
    }
    return count;
  };
  const FlowModel probe(b3, peas, 0.15, 1);
  const int best = breaks(probe.bestShakeAngle()), axial = breaks(0.0);
  EXPECT_GT(best, 200);
  EXPECT_GT(best, 5 * axial) << best << " vs " << axial;
}

TEST(FlowModel, ShakingOrdersAsInSeed001TableTwo) {
  // Median time to pour 50 g of peas over 10 seeds (seed 001 Table 2: B4 shaking A 19 s beats
  // B(0), which mostly fails; B3 B(pi/4) 39 s beats shaking A 94 s, B(0) always fails).
  const MaterialModel peas = library().material("peas");
  const double fill = 0.15, target = 0.05, tmax = 120.0;
  auto medianTime = [&](const char* name, char skill, double phi) {
    std::vector<double> times;
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      FlowModel flow(library().container(name), peas, fill, 1000 + seed);
      const Shake shake = skill == 'A' ? Shake::a() : Shake::b(phi, shakingTilt(flow, fill, peas));
      times.push_back(timeToPour(flow, shake, target, tmax));
    }
    return median(times);
  };
  const double b4_a = medianTime("bottle_jam_b4", 'A', 0.0), b4_b0 = medianTime("bottle_jam_b4", 'B', 0.0),
               b4_b45 = medianTime("bottle_jam_b4", 'B', kPi / 4);
  const double b3_a = medianTime("bottle_jam_b3", 'A', 0.0), b3_b0 = medianTime("bottle_jam_b3", 'B', 0.0),
               b3_b45 = medianTime("bottle_jam_b3", 'B', kPi / 4);
  EXPECT_LT(b4_a, b4_b45);
  EXPECT_LT(b4_b45, b4_b0);
  EXPECT_LT(b4_a, 30.0);
  EXPECT_GT(b4_b0, 35.0);  // near seed 001 t_max for B4 (40 s)
  EXPECT_LT(b3_b45, b3_a);
  EXPECT_LT(b3_a, b3_b0);
  EXPECT_LT(b3_b45, 45.0);
  EXPECT_GT(b3_a, 60.0);
  EXPECT_EQ(b3_b0, tmax);  // never
}

TEST(FlowModel, CohesivePowderLeavesInClumpsAndTappingMakesThemSmaller) {
  const ContainerModel jar = library().container("jar_coffee");
  auto starts = [&](const char* material, double tap) {
    const MaterialModel m = library().material(material);
    FlowModel flow(jar, m, 0.1 * m.bulk_density / 350.0, 4);
    int count = 0;
    bool was = false;
    for (int i = 0; i < 3000; ++i) {  // tip at 0.03 rad/s to 1.8 rad, a tap every 0.5 s
      FlowInput input{tiltX(std::min(1.8, i * kDt * 0.03)), Vec3(0.0, 0.0, tap > 0.0 && i % 25 == 0 ? tap : 0.0)};
      flow.step(input, kDt);
      if (flow.flowing() && !was) ++count;
      was = flow.flowing();
    }
    EXPECT_GT(flow.totalOutflow(), 0.8 * (flow.totalOutflow() + flow.materialMass())) << material;  // most poured
    return count;
  };
  const int rice = starts("rice", 0.0), coffee = starts("coffee_powder", 0.0), tapped = starts("coffee_powder", 30.0);
  EXPECT_LE(rice, 2);        // a free-flowing stream
  EXPECT_GE(coffee, 4);      // clumps
  EXPECT_GT(tapped, coffee); // smaller, more frequent clumps
  // A cohesive powder stands above the lip: no flow just past the geometric onset.
  const MaterialModel coffee_powder = library().material("coffee_powder");
  FlowModel flow(jar, coffee_powder, 0.1, 4);
  const double onset =
      flow.volume().onsetTilt(0.1 / coffee_powder.bulk_density, Eigen::Matrix3d::Identity(), Vec3::UnitY());
  for (int i = 0; i < 50; ++i) flow.advance(onset + 0.02, kDt);
  EXPECT_EQ(flow.totalOutflow(), 0.0);
}

TEST(FlowModel, CloneContinuesIdenticallyAndResetReplays) {
  const ContainerModel b4 = library().container("bottle_jam_b4");
  const MaterialModel peas = library().material("peas");
  FlowModel flow(b4, peas, 0.15, 21);
  const Shake shake = Shake::b(0.5, shakingTilt(flow, 0.15, peas));
  std::vector<double> first;
  for (int i = 0; i < 250; ++i) {
    flow.step(shake.at(i * kDt), kDt);
    first.push_back(flow.lastOutflow());
  }
  const std::unique_ptr<OutflowModel> copy = flow.clone();
  auto& twin = dynamic_cast<FlowModel&>(*copy);
  for (int i = 250; i < 750; ++i) {
    flow.step(shake.at(i * kDt), kDt);
    twin.step(shake.at(i * kDt), kDt);
    ASSERT_EQ(flow.lastOutflow(), twin.lastOutflow()) << i;
    ASSERT_EQ(flow.jammed(), twin.jammed()) << i;
    ASSERT_TRUE(flow.centreOfMass().isApprox(twin.centreOfMass(), 1e-15));
  }
  EXPECT_GT(flow.totalOutflow(), 0.0);
  flow.reset();
  EXPECT_EQ(flow.totalOutflow(), 0.0);
  EXPECT_EQ(flow.materialMass(), 0.15);
  EXPECT_FALSE(flow.jammed());
  for (int i = 0; i < 250; ++i) {
    flow.step(shake.at(i * kDt), kDt);
    ASSERT_EQ(flow.lastOutflow(), first[i]) << i;
  }
}

TEST(FlowModel, ObservationNoiseIsSeededAndLeavesTheFlowAlone) {
  const ContainerModel b4 = library().container("bottle_jam_b4");
  const MaterialModel peas = library().material("peas");
  FlowModel observed(b4, peas, 0.15, 8), quiet(b4, peas, 0.15, 8), again(b4, peas, 0.15, 8);
  const Shake shake = Shake::a();
  double sum2_amount = 0.0, sum2_flow = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    observed.step(shake.at(i * kDt), kDt);
    quiet.step(shake.at(i * kDt), kDt);
    const double a = observed.amountNoise(), f = observed.flowNoise();
    ASSERT_EQ(a, again.amountNoise());
    ASSERT_EQ(f, again.flowNoise());
    sum2_amount += a * a;
    sum2_flow += f * f;
    ASSERT_EQ(observed.lastOutflow(), quiet.lastOutflow()) << i;
  }
  EXPECT_NEAR(std::sqrt(sum2_amount / n), observed.parameters().amount_noise, 0.1 * observed.parameters().amount_noise);
  EXPECT_NEAR(std::sqrt(sum2_flow / n), observed.parameters().flow_noise, 0.1 * observed.parameters().flow_noise);
}

TEST(FlowModel, AdvanceTiltsTheXSideDownAndMovesTheCentreOfMass) {
  const ContainerModel cup = library().container("cup_wide");
  const MaterialModel rice = library().material("rice");
  FlowModel flow(cup, rice, 0.1, 1);
  const Vec3 upright = flow.centreOfMass();
  EXPECT_NEAR(upright.x(), 0.0, 1e-9);
  EXPECT_NEAR(upright.z(), 0.5 * 0.1 / rice.bulk_density / (kPi * 0.034 * 0.034), 1e-9);  // half the fill height
  flow.advance(0.5, kDt);
  EXPECT_GT(flow.lipPoint().x(), 0.03);
  EXPECT_GT(flow.centreOfMass().x(), 0.002);
  EXPECT_NEAR(flow.centreOfMass().y(), 0.0, 1e-9);
  EXPECT_TRUE(flow.centreOfMass().isApprox(flow.volume().centroid(0.1 / rice.bulk_density, tiltX(0.5)), 1e-9));
}

template <class F>
void expectArgument(const char* argument, F&& f) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one naming " << argument;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), argument);
    EXPECT_NE(std::string(e.what()).find(argument), std::string::npos) << e.what();
  }
}

TEST(FlowModel, MisuseNamesTheArgument) {
  const ContainerModel cup = library().container("cup_wide");
  const MaterialModel rice = library().material("rice");
  expectArgument("fill_mass", [&] { FlowModel(cup, rice, -0.1, 1); });
  expectArgument("fill_mass", [&] { FlowModel(cup, rice, std::nan(""), 1); });
  expectArgument("fill_mass", [&] { FlowModel(cup, rice, 1.0, 1); });  // capacity ~0.29 kg
  ContainerModel hollow = cup;
  hollow.inner = InnerGeometry{};
  expectArgument("container", [&] { FlowModel(hollow, rice, 0.1, 1); });
  MaterialModel weightless = rice;
  weightless.bulk_density = 0.0;
  expectArgument("material", [&] { FlowModel(cup, weightless, 0.1, 1); });
  FlowModelParameters bad;
  bad.jam_rate = -1.0;
  expectArgument("parameters.jam_rate", [&] { FlowModel(cup, rice, 0.1, 1, bad); });
  bad = {};
  bad.clog_free_ratio = 2.0;
  expectArgument("parameters.clog_free_ratio", [&] { FlowModel(cup, rice, 0.1, 1, bad); });
  FlowModel flow(cup, rice, 0.1, 1);
  expectArgument("dt", [&] { flow.step({}, 0.0); });
  expectArgument("dt", [&] { flow.advance(0.3, -kDt); });
  expectArgument("tilt", [&] { flow.advance(std::nan(""), kDt); });
  expectArgument("input.rotation", [&] { flow.step({2.0 * Eigen::Matrix3d::Identity(), Vec3::Zero()}, kDt); });
  expectArgument("input.acceleration", [&] { flow.step({Eigen::Matrix3d::Identity(), Vec3(std::nan(""), 0, 0)}, kDt); });
}

}  // namespace
}  // namespace decant
