// scaffold — tests. SPDX-License-Identifier: MIT
// Shape vectors: the blend has no tears or folds anywhere on the simplex, exact primitives come
// back from the fit, the fit moves with its outline, {s,t} round-trips, and named parts keep
// their axis along the body.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nodes/shape/fit.h"
#include "nodes/shape/st_space.h"
#include "nodes/shape/values.h"
#include "test_util.h"

namespace scaffold::shape {
namespace {

constexpr double kDeg = M_PI / 180;

// A dense, evenly spaced polygon along the ideal primitive's boundary (not our Bezier template),
// w x h, axis along +Y before rotation; `apex_down` turns a triangle over.
std::vector<Vec2> ideal(Primitive p, double w, double h, int n = 200) {
  std::vector<Vec2> corners;
  if (p == Primitive::Circle) {
    std::vector<Vec2> out;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      out.push_back({0.5 * w * std::cos(a), 0.5 * h * std::sin(a)});
    }
    return out;
  }
  if (p == Primitive::Square) corners = {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
  else corners = {{-w / 2, -h / 2}, {w / 2, -h / 2}, {0, h / 2}};
  double perim = 0;
  for (size_t i = 0; i < corners.size(); ++i) perim += glm::length(corners[(i + 1) % corners.size()] - corners[i]);
  std::vector<Vec2> out;
  for (size_t i = 0; i < corners.size(); ++i) {
    const Vec2 a = corners[i], b = corners[(i + 1) % corners.size()];
    const int k = std::max(1, static_cast<int>(std::round(n * glm::length(b - a) / perim)));
    for (int j = 0; j < k; ++j) out.push_back(a + (b - a) * (double(j) / k));
  }
  return out;
}

std::vector<Vec2> place(std::vector<Vec2> pts, double rot, Vec2 at, double scale = 1) {
  const double c = std::cos(rot), s = std::sin(rot);
  for (auto& p : pts) p = at + scale * Vec2{c * p.x - s * p.y, s * p.x + c * p.y};
  return pts;
}

// Angle difference modulo a symmetry period.
double angle_diff(double a, double b, double period) {
  double d = std::fmod(std::abs(a - b), period);
  return std::min(d, period - d);
}

double weight_of(const Weights& w, Primitive p) {
  return p == Primitive::Square ? w.square : p == Primitive::Triangle ? w.triangle : w.circle;
}

TEST(ShapeVector, PrimitivesFillTheUnitBoxAndCorrespond) {
  for (Primitive p : {Primitive::Square, Primitive::Triangle, Primitive::Circle}) {
    const Outline8& o = primitive(p);
    EXPECT_NEAR(o[0].p0.y, 0.5, 1e-12);  // t = 0 is the top of the axis
    EXPECT_NEAR(o[0].p0.x, 0.0, 1e-12);
    EXPECT_NEAR(o[4].p0.y, -0.5, 1e-12);  // t = 4 the bottom
    for (int j = 0; j < 8; ++j) {
      EXPECT_EQ(o[j].p1, o[(j + 1) % 8].p0);  // closed, segment to segment
      // Mirror symmetry about the axis: segment j mirrors segment 7 - j.
      EXPECT_NEAR(o[j].m.x, -o[7 - j].m.x, 1e-12);
      EXPECT_NEAR(o[j].m.y, o[7 - j].m.y, 1e-12);
    }
  }
  // The triangle's apex: segments 7 and 0 are null.
  const Outline8& t = primitive(Primitive::Triangle);
  EXPECT_EQ(t[0].p0, t[0].p1);
  EXPECT_EQ(t[7].p0, t[7].p1);
}

TEST(ShapeVector, BlendHasNoTearsOrFoldsAnywhereOnTheSimplex) {
  const int n = 40;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const Weights w{double(i) / n, double(j) / n, double(n - i - j) / n};
      const Outline8 o = blend(w);
      std::vector<Vec2> poly;
      for (const auto& b : o)
        for (int k = 0; k < 24; ++k) poly.push_back(b.at(k / 24.0));
      ASSERT_FALSE(self_intersects(poly)) << w.square << " " << w.triangle << " " << w.circle;
      // Clockwise, enclosing area, and star-shaped about the centre: the angle never goes back.
      ASSERT_LT(polygon_area(poly), -0.3);
      double prev = -1, turned = 0;
      for (const auto& q : poly) {
        if (glm::length(q) < 1e-12) continue;
        double a = std::atan2(q.x, q.y);  // clockwise from +Y
        if (a < 0) a += 2 * M_PI;
        if (prev >= 0) {
          double d = a - prev;
          if (d < -M_PI) d += 2 * M_PI;
          ASSERT_GE(d, -1e-9) << "fold at weights " << w.square << " " << w.triangle << " " << w.circle;
          turned += d;
        }
        prev = a;
      }
      ASSERT_NEAR(turned, 2 * M_PI, 0.2);
      // Continuity: a small step in the weights moves the outline a little.
      if (i + j < n) {
        const Outline8 o2 = blend(Weights{double(i + 1) / n, double(j) / n, double(n - i - j - 1) / n});
        for (int s = 0; s < 8; ++s)
          for (double u : {0.0, 0.5}) ASSERT_LT(glm::length(o[s].at(u) - o2[s].at(u)), 3.0 / n);
      }
    }
}

TEST(Fit, SelfIntersectsFindsTheCrossingsEveryPairwiseTestFinds) {
  // It looks only at edges whose boxes meet (an outline of 200,000 points took 78 s tested pair by
  // pair): the same answer on random polygons, crossed or not, with edges that touch end to end,
  // run along one another or pass through a vertex, none of which counts.
  auto pairwise = [](const std::vector<Vec2>& p) {
    const size_t n = p.size();
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 2; j < n; ++j)
        if (!(i == 0 && j == n - 1) && segment_crossing(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return true;
    return false;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int crossed = 0, simple = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 3 + trial % 60;
    std::vector<Vec2> p;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n, r = trial % 3 == 0 ? 1 + 0.3 * unit(rng) : 0.2 + unit(rng);  // star-shaped, or wild
      p.emplace_back(trial % 5 == 0 ? std::round(4 * r * std::cos(a)) : r * std::cos(a), trial % 5 == 0 ? std::round(4 * r * std::sin(a)) : r * std::sin(a));
    }
    if (trial % 7 == 0) std::shuffle(p.begin(), p.end(), rng);
    const bool expected = pairwise(p);
    ASSERT_EQ(self_intersects(p), expected) << "trial " << trial;
    (expected ? crossed : simple) += 1;
  }
  EXPECT_GT(crossed, 50);
  EXPECT_GT(simple, 50);
  // A figure eight crosses; a square with a vertex on another's edge, touching, does not.
  EXPECT_TRUE(self_intersects(std::vector<Vec2>{{0, 0}, {1, 1}, {1, 0}, {0, 1}}));
  EXPECT_FALSE(self_intersects(std::vector<Vec2>{{0, 0}, {2, 0}, {2, 2}, {1, 0}, {0, 2}}));
}

struct RecoveryCase {
  Primitive primitive;
  bool apex_down;
  double w, h;
};

TEST(Fit, RecoversExactPrimitivesPlacedAnywhere) {
  const std::vector<RecoveryCase> cases = {{Primitive::Circle, false, 2, 2},   {Primitive::Square, false, 3, 3},
                                           {Primitive::Triangle, false, 2, 3}, {Primitive::Triangle, true, 2, 3},
                                           {Primitive::Square, false, 1, 2.5}, {Primitive::Circle, false, 1, 1.8}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), pos(-500, 500);
  for (const auto& c : cases)
    for (int trial = 0; trial < 8; ++trial) {
      const double rot = angle(rng);
      const Vec2 at{pos(rng), pos(rng)};
      auto pts = ideal(c.primitive, c.w, c.h);
      const double true_rot = c.apex_down ? rot + M_PI : rot;
      pts = place(pts, true_rot, at);
      const ShapeVector v = fit_shape_vector(pts);
      const double size = std::max(c.w, c.h);
      SCOPED_TRACE(testing::Message() << "primitive " << int(c.primitive) << " apex_down " << c.apex_down << " rot " << rot / kDeg);
      EXPECT_GE(weight_of(v.weights, c.primitive), 0.9);
      // The box middle: for a triangle it lies halfway up, not at the centroid.
      EXPECT_LT(glm::length(v.center - at), 0.01 * size);
      const bool round = c.primitive == Primitive::Circle && c.w == c.h;
      const bool square = c.primitive == Primitive::Square && c.w == c.h;
      if (!round) {
        const double period = square ? M_PI / 2 : c.primitive == Primitive::Triangle ? 2 * M_PI : M_PI;
        EXPECT_LT(angle_diff(v.rotation, true_rot, period), 2 * kDeg) << v.rotation / kDeg << " vs " << true_rot / kDeg;
      }
      const double ew = square || round ? std::min(v.width, v.height) : v.width;
      const double eh = square || round ? std::max(v.width, v.height) : v.height;
      EXPECT_NEAR(ew, std::min(c.w, round || square ? c.h : c.w), 0.03 * size);
      EXPECT_NEAR(eh, round || square ? std::max(c.w, c.h) : c.h, 0.03 * size);
    }
}

TEST(Fit, MovesWithItsOutlineAndKeepsItsWeights) {
  // A lopsided blend-like outline: a rounded trapezoid.
  std::vector<Vec2> base;
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * M_PI * i / 200;
    const double r = 1 + 0.25 * std::sin(a) + 0.05 * std::cos(3 * a);
    base.push_back({1.2 * r * std::cos(a), 2.0 * r * std::sin(a)});
  }
  const ShapeVector ref = fit_shape_vector(base);
  for (double scale : {1e-3, 0.1, 1.0, 10.0, 1e3})
    for (double rot : {0.0, 0.7, -2.1}) {
      const Vec2 shift{3e2 * scale, -7e1 * scale};
      const ShapeVector v = fit_shape_vector(place(base, rot, shift, scale));
      SCOPED_TRACE(testing::Message() << "scale " << scale << " rot " << rot);
      EXPECT_NEAR(v.weights.square, ref.weights.square, 1e-9);
      EXPECT_NEAR(v.weights.triangle, ref.weights.triangle, 1e-9);
      EXPECT_NEAR(v.weights.circle, ref.weights.circle, 1e-9);
      const Vec2 expect = place({ref.center}, rot, shift, scale)[0];
      EXPECT_LT(glm::length(v.center - expect), 1e-6 * scale);
      EXPECT_NEAR(v.width, ref.width * scale, 1e-6 * scale);
      EXPECT_NEAR(v.height, ref.height * scale, 1e-6 * scale);
      // The angular resampling is not rotation-invariant to the last bit: 1e-4 rad is 0.006 degree.
      EXPECT_LT(angle_diff(v.rotation, ref.rotation + rot, 2 * M_PI), 1e-4);
    }
}

TEST(Fit, UnevenPointSpacingDoesNotBiasTheFit) {
  // An ellipse sampled densely on one side and sparsely on the other, as a stylus slows down.
  std::vector<Vec2> even, uneven;
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * M_PI * i / 200;
    even.push_back({std::cos(a), 2 * std::sin(a)});
    const double b = 2 * M_PI * std::pow(i / 200.0, 2.0);
    uneven.push_back({std::cos(b), 2 * std::sin(b)});
  }
  const ShapeVector e = fit_shape_vector(even), u = fit_shape_vector(uneven);
  EXPECT_LT(angle_diff(e.rotation, u.rotation, M_PI), 1 * kDeg);
  EXPECT_NEAR(e.width, u.width, 0.02);
  EXPECT_NEAR(e.height, u.height, 0.02);
  EXPECT_LT(glm::length(e.center - u.center), 0.02);
}

TEST(Fit, AnatomicalDirectionKeepsTheAxisAlongTheBody) {
  // A foot drawn wider than tall, hanging below the shin: its chain runs downward.
  auto foot = place(ideal(Primitive::Circle, 3, 1), 0, {10, -5});
  FitOptions opt;
  opt.direction = Vec2{0, -1};
  const ShapeVector v = fit_shape_vector(foot, opt);
  EXPECT_LT(angle_diff(v.rotation, M_PI, 2 * M_PI), 1 * kDeg);  // the axis points down, along the chain
  EXPECT_NEAR(v.width, 3, 0.05);   // breadth across the chain
  EXPECT_NEAR(v.height, 1, 0.05);  // length along it
  // With no direction the paper's rule stands: the long side is the axis.
  const ShapeVector free = fit_shape_vector(foot);
  EXPECT_NEAR(free.height, 3, 0.05);
  // A round shape takes the direction itself.
  opt.direction = glm::normalize(Vec2{1, -3});
  const ShapeVector round = fit_shape_vector(place(ideal(Primitive::Circle, 1, 1), 0.3, {0, 0}), opt);
  EXPECT_LT(angle_diff(round.rotation, std::atan2(-opt.direction->x, opt.direction->y), 2 * M_PI), 1e-6);
  // A square leaned 8 degrees off its chain keeps its own sides, still along the body.
  opt.direction = Vec2{0, 1};
  const ShapeVector leaned = fit_shape_vector(place(ideal(Primitive::Square, 2, 2.1), 8 * kDeg, {0, 0}), opt);
  EXPECT_GE(leaned.weights.square, 0.9);
  EXPECT_LT(angle_diff(leaned.rotation, 8 * kDeg, 2 * M_PI), 1 * kDeg);
  // A triangle drawn tapering against the direction still fits as a triangle, axis flipped.
  opt.direction = Vec2{0, 1};
  const ShapeVector tri = fit_shape_vector(place(ideal(Primitive::Triangle, 1, 3), M_PI, {0, 0}), opt);
  EXPECT_GE(tri.weights.triangle, 0.9);
  EXPECT_LT(angle_diff(tri.rotation, M_PI, 2 * M_PI), 2 * kDeg);
}

TEST(Fit, ACircleTakesItsDirectionAndARoundShapeTurnsSmoothlyAsItLengthens) {
  // A circle drawn with a drawing tool's circle (LoadSketch flattens it to a polygon of 96
  // points, as `ideal` does here): its own box is at whatever angle its points fall, and said nothing.
  // It used to win over the direction at some angles, so that a head drawn as a circle was fitted
  // turned by up to 36 degrees and warped the face over onto a shoulder.
  FitOptions opt;
  for (int deg = -180; deg < 180; deg += 10) {
    opt.direction = Vec2{std::cos(deg * kDeg), std::sin(deg * kDeg)};
    const ShapeVector v = fit_shape_vector(ideal(Primitive::Circle, 2, 2, 96), opt);
    EXPECT_LT(angle_diff(v.rotation, std::atan2(-opt.direction->x, opt.direction->y), 2 * M_PI), 0.5 * kDeg) << deg;
  }
  // An ellipse lengthening across its chain (40 degrees off its long axis): its axis turns from
  // the direction toward its own long axis by small steps, never at once (it jumped 37 degrees
  // where the shape stopped counting as round).
  opt.direction = Vec2{std::cos(-50 * kDeg), std::sin(-50 * kDeg)};
  double last = 0;
  for (int k = 0; k <= 40; ++k) {
    const double ry = 1 + 0.01 * k;
    const ShapeVector v = fit_shape_vector(ideal(Primitive::Circle, 2, 2 * ry, 96), opt);
    if (k == 0) {
      EXPECT_LT(angle_diff(v.rotation, -140 * kDeg, 2 * M_PI), 0.5 * kDeg);
    } else {
      EXPECT_LT(angle_diff(v.rotation, last, 2 * M_PI), 3 * kDeg) << "ry " << ry;
    }
    if (k == 40) {
      EXPECT_LT(angle_diff(v.rotation, M_PI, 2 * M_PI), 1 * kDeg);  // its own long axis, down the chain
    }
    last = v.rotation;
  }
}

TEST(Fit, APartWhoseDirectionRunsDiagonallyAcrossItKeepsItsLength) {
  // A limb 2.8 times as long as it is wide, its direction 44 and then 46 degrees off its length
  // (sydney's folded upper arm, on her mesh and on the sketch SaveSketch makes of it): both fits
  // run along its length. Before, the axis nearer the direction won, and the sketch read back
  // unedited had the arm fitted turned a right angle. A foot wider than tall whose direction runs
  // within 30 degrees of its short side still takes that side (the test above holds it at 0).
  const auto limb = place(ideal(Primitive::Circle, 1, 2.8), 0, {0, 0});
  FitOptions opt;
  for (double deg : {44.0, 46.0}) {
    opt.direction = Vec2{std::sin(deg * kDeg), -std::cos(deg * kDeg)};  // off the limb's length, downward
    const ShapeVector v = fit_shape_vector(limb, opt);
    EXPECT_NEAR(v.height, 2.8, 0.05) << deg;  // along its length
    EXPECT_LT(angle_diff(v.rotation, M_PI, 2 * M_PI), 1 * kDeg) << deg;
  }
  const auto foot = place(ideal(Primitive::Circle, 2.8, 1), 0, {0, 0});
  opt.direction = Vec2{std::sin(30 * kDeg), -std::cos(30 * kDeg)};
  EXPECT_NEAR(fit_shape_vector(foot, opt).height, 1, 0.05);
}

TEST(Fit, DegenerateOutlinesAreRejected) {
  EXPECT_THROW(fit_shape_vector(std::vector<Vec2>{{0, 0}, {1, 1}}), std::invalid_argument);
  EXPECT_THROW(fit_shape_vector(std::vector<Vec2>{{0, 0}, {1, 1}, {2, 2}, {3, 3}}), std::invalid_argument);
  EXPECT_THROW(fit_shape_vector(std::vector<Vec2>{{0, 0}, {1, 0}, {NAN, 1}}), std::invalid_argument);
}

TEST(StSpace, RoundTripsToAMillionthOfTheCage) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1), xy(-3, 3);
  for (int c = 0; c < 30; ++c) {
    double a = u(rng), b = u(rng) * (1 - a);
    if (c == 0) a = 0, b = 1;  // a pure triangle, null segments included
    if (c == 1) a = 1, b = 0;  // a pure square
    ShapeVector v;
    v.weights = {a, b, 1 - a - b};
    v.center = {xy(rng) * 100, xy(rng) * 100};
    v.width = 0.5 + 10 * u(rng);
    v.height = 0.5 + 10 * u(rng);
    v.rotation = (u(rng) - 0.5) * 2 * M_PI;
    const Cage cage(v);
    const double size = std::max(v.width, v.height);
    for (int i = 0; i < 300; ++i) {
      const Vec2 p = v.center + size * Vec2{xy(rng), xy(rng)};
      const St st = cage.to_st(p);
      ASSERT_GE(st.t, 0);
      ASSERT_LT(st.t, 8);
      ASSERT_LT(glm::length(cage.from_st(st) - p), 1e-6 * size);
      // And the other way, where t names one point (not on a null segment).
      const St back = cage.to_st(cage.from_st(st));
      if (glm::length(cage.unit_outline()[int(st.t)].p1 - cage.unit_outline()[int(st.t)].p0) > 1e-9) {
        ASSERT_NEAR(back.s, st.s, 1e-9);
        ASSERT_NEAR(std::fmod(back.t - st.t + 12, 8.0) - 4, 0, 1e-9) << c;
      }
    }
    // The boundary is s = 1; the centre s = 0; t = 0 at the top of the axis.
    for (double t = 0; t < 8; t += 0.37) EXPECT_NEAR(cage.to_st(cage.from_st({1, t})).s, 1, 1e-9);
    EXPECT_NEAR(cage.to_st(v.center).s, 0, 1e-12);
    EXPECT_TRUE(cage.inside(v.center + 0.1 * v.height * v.axis()));
    EXPECT_FALSE(cage.inside(v.center + 2 * size * v.axis()));
    EXPECT_LT(glm::length(cage.from_st({1, 0}) - (v.center + 0.5 * v.height * v.axis())), 1e-9 * size);
  }
}

TEST(VectorsJson, RoundTripsAndNamesThePartInErrors) {
  ShapeVectors v;
  ShapeVector a;
  a.center = {1.5, -2};
  a.width = 0.4;
  a.height = 1.25;
  a.rotation = 0.3;
  a.weights = {0.1, 0.6, 0.3};
  a.error = 0.02;
  v.items = {{"head", a}, {"chest", a}};
  const std::string json = vectors_to_json(v);
  EXPECT_NE(json.find("\"format\": 1"), std::string::npos);
  EXPECT_LT(json.find("\"head\""), json.find("\"chest\""));  // order kept
  auto back = vectors_from_json(json, "v.json");
  ASSERT_EQ(back->items.size(), 2u);
  EXPECT_EQ(back->items[0].name, "head");
  EXPECT_DOUBLE_EQ(back->items[0].vector.center.y, -2);
  EXPECT_DOUBLE_EQ(back->items[0].vector.weights.triangle, 0.6);
  auto error = [](const std::string& text) { return test::error_of([&] { vectors_from_json(text, "v.json"); }); };
  EXPECT_EQ(error("{\"format\": 1, \"parts\": {\"arm\": {\"center\": [0], \"width\": 1, \"height\": 1, \"weights\": {}}}}"),
            "v.json:1: part 'arm': 'center' must be [x, y]");
  EXPECT_EQ(error("{\"format\": 1, \"parts\": {\"arm\": {\"center\": [0, 0], \"width\": -1, \"height\": 1}}}"),
            "v.json:1: part 'arm': width and height must be positive");
  // A key misspelt by hand is named with its line, not dropped (a "rotaton" read as no turn).
  const std::string arm = "{\"format\": 1,\n \"parts\": {\n  \"head\": {\"center\": [0, 0], \"width\": 1, \"height\": 1,\n"
                          "   \"weights\": {\"square\": 1, \"triangle\": 0, \"circle\": 0}},\n  \"arm\": {\"center\": [0, 0],\n";
  EXPECT_EQ(error(arm + "   \"width\": 1, \"height\": 1, \"rotaton\": 0.5,\n   \"weights\": {\"square\": 1, \"triangle\": 0, \"circle\": 0}}}}"),
            "v.json:6: part 'arm': unknown key 'rotaton'; did you mean 'rotation'?");
  EXPECT_EQ(error(arm + "   \"width\": 1, \"height\": 1,\n   \"weights\": {\"square\": 1, \"triangel\": 0, \"circle\": 0}}}}"),
            "v.json:7: part 'arm': unknown key 'triangel' in 'weights'; did you mean 'triangle'?");
  EXPECT_EQ(error(arm + "   \"height\": 1,\n   \"weights\": {\"square\": 1, \"triangle\": 0, \"circle\": 0}}}}"),
            "v.json:5: part 'arm': 'width' is missing");
  // "comment", JSON's stand-in for one, is let be.
  EXPECT_EQ(error(arm + "   \"width\": 1, \"height\": 1, \"comment\": \"drawn longer\",\n   \"weights\": {\"square\": 1, \"triangle\": 0, \"circle\": 0}}}}"),
            "no error");
  EXPECT_EQ(error("{\"format\": 2, \"parts\": {}}"), "v.json: expected \"format\": 1");
  EXPECT_EQ(error("{\"format\": 1,\n \"parts\": {,}}"),
            "v.json:2:12: not valid JSON: syntax error while parsing object key - unexpected ','; expected string literal");
  // A number too large for a double is placed too (nlohmann gives it no offset).
  EXPECT_EQ(error("{\"format\": 1,\n \"parts\": {\"a\": {\"center\": [0, 0], \"width\": 1e400, \"height\": 1}}}"),
            "v.json:2:45: not valid JSON: number overflow parsing '1e400'");
  // Hand-edited weights are rescaled to sum to 1.
  auto scaled = vectors_from_json(
      "{\"format\": 1, \"parts\": {\"a\": {\"center\": [0, 0], \"width\": 1, \"height\": 1, \"weights\": {\"square\": 1, \"triangle\": 1, \"circle\": 2}}}}",
      "v.json");
  EXPECT_DOUBLE_EQ(scaled->items[0].vector.weights.circle, 0.5);
  // Rescaled weights, written and read again, are kept as they are: a file read and saved again
  // does not change in its last digits, which a review would see (they had been rescaled again:
  // 0.15789473684210525 became ...528).
  auto odd = vectors_from_json(
      "{\"format\": 1, \"parts\": {\"a\": {\"center\": [0, 0], \"width\": 1, \"height\": 1, \"weights\": {\"square\": 0.3, \"triangle\": 1, \"circle\": 0.6}}}}",
      "v.json");
  const std::string once = vectors_to_json(*odd);
  EXPECT_EQ(vectors_to_json(*vectors_from_json(once, "v.json")), once);
  // A turn typed in degrees: "rotation" is radians, and one of more than a whole turn, which no
  // fit writes, is refused (45 had turned the arm 2.6 times round, to 58 degrees); "rotation_deg"
  // takes degrees.
  EXPECT_EQ(error(arm + "   \"width\": 1, \"height\": 1, \"rotation\": 45,\n   \"weights\": {\"square\": 1, \"triangle\": 0, \"circle\": 0}}}}"),
            "v.json:5: part 'arm': 'rotation' 45 is more than a whole turn: it is in radians (45 degrees would be 0.785); for degrees, "
            "write \"rotation_deg\"");
  auto degrees = vectors_from_json(arm + "   \"width\": 1, \"height\": 1, \"rotation_deg\": 45,\n   \"weights\": {\"square\": 1, \"triangle\": 0, "
                                         "\"circle\": 0}}}}",
                                   "v.json");
  EXPECT_NEAR(degrees->items[1].vector.rotation, M_PI / 4, 1e-12);
  EXPECT_EQ(error(arm + "   \"width\": 1, \"height\": 1, \"rotation\": 1, \"rotation_deg\": 45,\n   \"weights\": {\"square\": 1, \"triangle\": 0, "
                        "\"circle\": 0}}}}"),
            "v.json:5: part 'arm': give 'rotation' (radians) or 'rotation_deg' (degrees), not both");
}

}  // namespace
}  // namespace scaffold::shape
