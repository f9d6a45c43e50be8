// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/rig.h"

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <cmath>
#include <limits>

namespace scaffold::deform {
namespace {

// The affine map fitted around one joint: where it takes the joint, and its rotation.
struct LocalMap {
  glm::dvec3 place{0};
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
};

// The vertices a joint's fit looks at, each with a weight of its own.
using Among = std::vector<std::pair<uint32_t, float>>;

// Fits the map around `joint` over the vertices `among`, each weighted by its own weight times
// exp(-d^2 / (2 width^2)), out to three widths. False when fewer than a dozen are that near, or
// they lie nearly in a plane or on a line, so that the map across them is not determined.
bool fit_around(const std::vector<glm::vec3>& rest, const std::vector<glm::vec3>& moved, const Among& among, const glm::dvec3& joint,
                double width, LocalMap& out) {
  const double reach2 = 9 * width * width, k = 1 / (2 * width * width);
  // Each vertex within reach, as its rest and moved places about the joint and its weight.
  auto each_near = [&](auto&& use) {
    for (const auto& [v, own] : among) {
      const glm::dvec3 x = glm::dvec3(rest[v]) - joint;
      const double d2 = glm::dot(x, x);
      if (d2 > reach2) continue;
      const glm::dvec3 y = glm::dvec3(moved[v]) - joint;
      use(Eigen::Vector3d(x.x, x.y, x.z), Eigen::Vector3d(y.x, y.y, y.z), std::exp(-k * d2) * own);
    }
  };
  double total = 0;
  size_t count = 0;
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  // Two passes: the weighted means, then the covariances about them (one pass of raw moments
  // loses the digits a small neighbourhood far from the origin needs).
  each_near([&](const Eigen::Vector3d& x, const Eigen::Vector3d& y, double w) { mx += w * x, my += w * y, total += w, ++count; });
  if (count < 12 || total <= 0) return false;
  mx /= total, my /= total;
  Eigen::Matrix3d cxx = Eigen::Matrix3d::Zero(), cyx = Eigen::Matrix3d::Zero();
  each_near([&](const Eigen::Vector3d& x, const Eigen::Vector3d& y, double w) {
    cxx += w * (x - mx) * (x - mx).transpose(), cyx += w * (y - my) * (x - mx).transpose();
  });
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(cxx);
  const Eigen::Vector3d e = spread.eigenvalues();  // ascending
  if (!(e(0) > 1e-6 * e(2))) return false;
  const Eigen::Matrix3d a = cyx * cxx.inverse();
  // The joint sits at the origin of x: the map takes it to my - a mx.
  const Eigen::Vector3d p = my - a * mx;
  out.place = joint + glm::dvec3(p(0), p(1), p(2));
  // The rotation nearest the map (polar decomposition), never a reflection.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  out.turn = svd.matrixU() * fix * svd.matrixV().transpose();
  return true;
}

// A frame's rotation: its axes made unit (a rest frame may carry a scale).
glm::quat rotation_of(const glm::mat4& frame) {
  glm::mat3 r(frame);
  for (int c = 0; c < 3; ++c) r[c] = glm::normalize(r[c]);
  return glm::normalize(glm::quat_cast(r));
}
glm::quat from_xyzw(const glm::vec4& v) { return glm::quat(v.w, v.x, v.y, v.z); }

// Each animation of `deformed` (a copy of `original`'s, whose rig `before` has moved to `after`)
// made to play on the moved rig as it was authored: each joint's rotation keys, relative to its parent, are kept, so that at
// every moment each joint's frame is turned as the artist keyed it (the pose the sketch gave the
// rest frames is the bind pose, which the animation overrides, as an engine plays it); each bone
// keeps its new length, and points as its parent's frame now holds it (on the posed sketch,
// BCN_Epileptic's bones within 18 degrees of the original's at every moment). A vertex's place in
// its joints' frames is much as it was, since the frames turned with the surface around them, so
// the skin follows.
//  - A translation key of a joint with a parent moves it from its new rest place by the original's
//    offset from its rest place, scaled as the bone was.
//  - A root joint's translation keys (a walk's travel) move it from its new rest place by the
//    original's offset, scaled as the root's height above the mesh's lowest point was.
void retarget(const Skin& before, const Mesh& original, Mesh& deformed, const Skin& after) {
  if (deformed.animations.empty()) return;
  float low0 = std::numeric_limits<float>::max(), low1 = std::numeric_limits<float>::max();
  for (const auto& p : original.positions) low0 = std::min(low0, p.y);
  for (const auto& p : deformed.positions) low1 = std::min(low1, p.y);
  auto local = [](const Skin& s, size_t j) { return s.parents[j] >= 0 ? glm::inverse(s.rest_world[s.parents[j]]) * s.rest_world[j] : s.rest_world[j]; };
  for (Animation& anim : deformed.animations)
    for (JointTrack& t : anim.tracks) {
      const size_t j = t.joint;
      const glm::vec3 rest0(local(before, j)[3]), rest1(local(after, j)[3]);
      float scale = 1;
      if (before.parents[j] >= 0) {
        const float length0 = glm::length(rest0);
        if (length0 > 1e-9f) scale = glm::length(rest1) / length0;
      } else {
        const float height0 = rest0.y - low0;
        if (height0 > 1e-9f) scale = (rest1.y - low1) / height0;
      }
      for (auto& x : t.translations) x = rest1 + scale * (x - rest0);
    }
}

}  // namespace

void follow_with_skin(const Mesh& original, Mesh& deformed) {
  if (!deformed.skin || !original.skin || original.positions.empty() || deformed.positions.size() != original.positions.size()) return;
  Skin& skin = *deformed.skin;
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto& p : original.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const double size = glm::length(hi - lo);
  const size_t V = original.positions.size();
  const Skin& rig = *original.skin;
  const size_t J = rig.joint_count();
  // Per joint, the vertices its own bones move, by their skin weights for it, the joint it hangs
  // from and the joints hanging from it: a spine joint deep in the chest then follows the chest,
  // not an arm raised beside it. Found in one pass over the weights, so that each joint looks
  // only at its own (a joint looking at every vertex cost 70 ms at 168K vertices and 54 joints).
  std::vector<std::vector<int>> children(J);
  for (size_t j = 0; j < J; ++j)
    if (rig.parents[j] >= 0) children[rig.parents[j]].push_back(static_cast<int>(j));
  std::vector<Among> kin(J);
  auto each = [&](auto&& add) {
    for (uint32_t v = 0; v < V && v < rig.joints.size(); ++v)
      for (int q = 0; q < 4; ++q) {
        const int b = rig.joints[v][q];
        const float w = rig.weights[v][q];
        if (!(w > 0) || b >= static_cast<int>(J)) continue;
        add(b, v, w);
        if (rig.parents[b] >= 0) add(rig.parents[b], v, w);
        for (int c : children[b]) add(c, v, w);
      }
  };
  // Counted first, so that each list is allocated once (growing them was a third of the time).
  std::vector<size_t> count(J, 0);
  each([&](int j, uint32_t, float) { ++count[j]; });
  for (size_t j = 0; j < J; ++j) kin[j].reserve(count[j]);
  each([&](int j, uint32_t v, float w) {
    if (!kin[j].empty() && kin[j].back().first == v) kin[j].back().second += w;
    else kin[j].emplace_back(v, w);
  });
  Among all;  // every vertex, by distance alone: for a joint too few of whose own are near
  for (size_t j = 0; j < J; ++j) {
    const glm::dvec3 joint(rig.rest_world[j][3]);
    double nearest2 = std::numeric_limits<double>::max();
    for (const auto& [v, w] : kin[j]) nearest2 = std::min(nearest2, glm::dot(glm::dvec3(original.positions[v]) - joint, glm::dvec3(original.positions[v]) - joint));
    if (kin[j].empty())
      for (const auto& p : original.positions) nearest2 = std::min(nearest2, glm::dot(glm::dvec3(p) - joint, glm::dvec3(p) - joint));
    const double least = std::max(1.5 * std::sqrt(nearest2), 0.01 * size);
    LocalMap map;
    bool fitted = false;
    // Among those vertices first; where they are too few (a joint no vertex is weighted to), among
    // all, by distance alone.
    for (int pass = 0; pass < 2 && !fitted; ++pass) {
      if (pass == 1 && all.empty())
        for (uint32_t v = 0; v < V; ++v) all.emplace_back(v, 1.0f);
      const Among& among = pass == 0 ? kin[j] : all;
      double width = least;
      for (int tries = 0; tries < 8 && !fitted; ++tries, width *= 2) fitted = fit_around(original.positions, deformed.positions, among, joint, width, map);
    }
    if (!fitted) continue;  // too few vertices anywhere near (a mesh of a handful): the joint stays
    glm::mat4& frame = skin.rest_world[j];
    Eigen::Matrix3d basis;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) basis(r, c) = rig.rest_world[j][c][r];
    const Eigen::Matrix3d turned = map.turn * basis;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) frame[c][r] = static_cast<float>(turned(r, c));
    frame[3] = glm::vec4(glm::vec3(map.place), 1.0f);
  }
  retarget(rig, original, deformed, skin);  // after the loop: `skin` is the moved rig
}

std::vector<glm::mat4> pose_at(const Skin& skin, const Animation& animation, float time) {
  const size_t J = skin.joint_count();
  std::vector<const JointTrack*> track(J, nullptr);
  for (const auto& t : animation.tracks)
    if (t.joint < J) track[t.joint] = &t;
  std::vector<glm::mat4> world(J);
  std::vector<bool> done(J, false);
  std::function<const glm::mat4&(size_t)> at = [&](size_t j) -> const glm::mat4& {
    if (done[j]) return world[j];
    const int p = skin.parents[j];
    const glm::mat4 rest = p >= 0 ? glm::inverse(skin.rest_world[p]) * skin.rest_world[j] : skin.rest_world[j];
    glm::mat4 local = rest;
    if (const JointTrack* t = track[j]) {
      glm::vec3 scale(glm::length(glm::vec3(rest[0])), glm::length(glm::vec3(rest[1])), glm::length(glm::vec3(rest[2])));
      glm::quat turn = rotation_of(rest);
      glm::vec3 place(rest[3]);
      if (!t->translations.empty()) {
        const KeySpan k = key_span(t->translation_times, time, t->step);
        place = glm::mix(t->translations[k.a], t->translations[k.b], k.f);
      }
      if (!t->rotations.empty()) {
        const KeySpan k = key_span(t->rotation_times, time, t->step);
        turn = glm::slerp(glm::normalize(from_xyzw(t->rotations[k.a])), glm::normalize(from_xyzw(t->rotations[k.b])), k.f);
      }
      if (!t->scales.empty()) {
        const KeySpan k = key_span(t->scale_times, time, t->step);
        scale = glm::mix(t->scales[k.a], t->scales[k.b], k.f);
      }
      local = glm::translate(glm::mat4(1), place) * glm::mat4_cast(turn) * glm::scale(glm::mat4(1), scale);
    }
    world[j] = p >= 0 ? at(static_cast<size_t>(p)) * local : local;
    done[j] = true;
    return world[j];
  };
  for (size_t j = 0; j < J; ++j) at(j);
  return world;
}

std::vector<glm::vec3> skinned(const Mesh& mesh, const std::vector<glm::mat4>& joint_world) {
  std::vector<glm::vec3> out = mesh.positions;
  if (!mesh.skin) return out;
  const Skin& s = *mesh.skin;
  std::vector<glm::mat4> move(s.joint_count());
  for (size_t j = 0; j < s.joint_count(); ++j) move[j] = joint_world[j] * glm::inverse(s.rest_world[j]);
  for (size_t v = 0; v < out.size(); ++v) {
    glm::mat4 m(0);
    float total = 0;
    const float share = s.four_share(v);  // the four strongest's of all eight
    for (int k = 0; k < 4; ++k)
      if (s.weights[v][k] > 0) m += share * s.weights[v][k] * move[s.joints[v][k]], total += share * s.weights[v][k];
    for (int k = 0; s.eight() && k < 4; ++k)
      if (s.more_weights[v][k] > 0) m += s.more_weights[v][k] * move[s.more_joints[v][k]], total += s.more_weights[v][k];
    if (total > 0) out[v] = glm::vec3((m / total) * glm::vec4(mesh.positions[v], 1));
  }
  return out;
}

}  // namespace scaffold::deform
