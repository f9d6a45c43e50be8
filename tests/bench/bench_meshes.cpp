// scaffold — benchmarks. SPDX-License-Identifier: MIT
#include "tests/bench/bench_meshes.h"

#include <algorithm>
#include <map>
#include <vector>

#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/segment.h"
#include "nodes/shape/fit.h"
#include "nodes/sketch/sketch.h"

namespace scaffold::bench {
namespace {

// Midpoint subdivision: every triangle (or those `only` marks) into four, shared edge midpoints
// shared. With `only`, a triangle left whole whose edges a neighbour split is split to match (in
// two or three), so the mesh stays conforming: no vertex in the middle of another triangle's edge.
Mesh subdivide(const Mesh& m, const std::vector<bool>* only = nullptr) {
  Mesh out;
  out.source = m.source;
  out.positions = m.positions;
  out.components = m.components;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
  if (m.skin) out.skin = m.skin;
  // A midpoint's skin: the two ends' weights averaged, the four largest kept (and each vertex's
  // four strongest alone, of a rig of eight influences).
  if (out.skin) out.skin->more_joints.clear(), out.skin->more_weights.clear();
  auto blend = [&](uint32_t a, uint32_t b) {
    std::map<uint16_t, float> sum;
    for (uint32_t e : {a, b})
      for (int k = 0; k < 4; ++k)
        if (m.skin->weights[e][k] > 0) sum[m.skin->joints[e][k]] += 0.5f * m.skin->weights[e][k];
    std::vector<std::pair<float, uint16_t>> top;
    for (auto [j, w] : sum) top.emplace_back(w, j);
    std::sort(top.rbegin(), top.rend());
    glm::u16vec4 joints(0);
    glm::vec4 weights(0);
    float total = 0;
    for (size_t k = 0; k < top.size() && k < 4; ++k) joints[k] = top[k].second, weights[k] = top[k].first, total += top[k].first;
    out.skin->joints.push_back(joints);
    out.skin->weights.push_back(total > 0 ? weights / total : weights);
  };
  auto midpoint = [&](uint32_t a, uint32_t b) {
    auto key = std::minmax(a, b);
    auto [it, fresh] = mid.emplace(key, static_cast<uint32_t>(out.positions.size()));
    if (fresh) {
      out.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
      out.components.push_back(m.components.empty() ? 0 : m.components[a]);
      if (m.skin) blend(a, b);
    }
    return it->second;
  };
  auto split = [&](const glm::uvec3& t) { return !only || (*only)[&t - m.triangles.data()]; };
  for (const auto& t : m.triangles)
    if (split(t)) midpoint(t.x, t.y), midpoint(t.y, t.z), midpoint(t.z, t.x);
  for (const auto& t : m.triangles) {
    const uint32_t v[3] = {t.x, t.y, t.z};
    int at[3];  // the midpoint on edge (v[i], v[i+1]), or -1
    int n = 0;
    for (int i = 0; i < 3; ++i) {
      auto it = mid.find(std::minmax(v[i], v[(i + 1) % 3]));
      at[i] = it == mid.end() ? -1 : static_cast<int>(it->second);
      n += at[i] >= 0;
    }
    if (n == 0) {
      out.triangles.push_back(t);
    } else if (n == 3) {
      const uint32_t ab = at[0], bc = at[1], ca = at[2];
      out.triangles.insert(out.triangles.end(), {{t.x, ab, ca}, {ab, t.y, bc}, {ca, bc, t.z}, {ab, bc, ca}});
    } else {
      // Turned so that edge 0 is split (and, with two, edge 1 too).
      int r = 0;
      while (!(at[r] >= 0 && (n == 1 || at[(r + 1) % 3] >= 0))) ++r;
      const uint32_t a = v[r], b = v[(r + 1) % 3], c = v[(r + 2) % 3], m0 = at[r];
      if (n == 1) {
        out.triangles.insert(out.triangles.end(), {{a, m0, c}, {m0, b, c}});
      } else {
        const uint32_t m1 = at[(r + 1) % 3];
        out.triangles.insert(out.triangles.end(), {{m0, b, m1}, {a, m0, m1}, {a, m1, c}});
      }
    }
  }
  compute_normals(out);
  return out;
}

}  // namespace

const Mesh& human(int level) {
  static std::map<int, Mesh> cache;
  if (!cache.count(level)) cache[level] = level == 0 ? *load_mesh("/usr/share/assimp/models/Collada/human.zae") : subdivide(human(level - 1));
  return cache.at(level);
}

const Mesh& bcn(int level) {
  static std::map<int, Mesh> cache;
  if (!cache.count(level)) cache[level] = level == 0 ? *load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X") : subdivide(bcn(level - 1));
  return cache.at(level);
}

const Mesh& human_100k() {
  static const Mesh m = [] {
    const Mesh& base = human(1);
    std::vector<float> xs;
    for (const auto& t : base.triangles) xs.push_back(base.positions[t.x].x + base.positions[t.y].x + base.positions[t.z].x);
    std::vector<float> sorted = xs;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() * 3 / 4, sorted.end());
    const float cut = sorted[sorted.size() * 3 / 4];
    std::vector<bool> only(xs.size());
    for (size_t i = 0; i < xs.size(); ++i) only[i] = xs[i] > cut;
    return subdivide(base, &only);
  }();
  return m;
}

shape::ShapeVectors part_vectors(const Mesh& mesh, const Parts& parts) {
  shape::ShapeVectors out;
  for (const auto& o : part_hulls(mesh, parts, 64).items) {
    shape::FitOptions opt;
    opt.direction = o.direction;
    out.items.push_back({o.name, shape::fit_shape_vector(o.points, opt)});
  }
  return out;
}

Sketch sketch_on(const std::string& name, const Mesh& mesh, const Parts& parts, const anatomy::Anatomy& anatomy) {
  std::vector<std::string> warnings;
  sketch::SketchOptions options;
  options.anatomy = &anatomy, options.target_mesh = &mesh, options.target_parts = &parts;
  const std::string path = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/" + name + ".svg";
  Sketch out;
  out.outlines = sketch::build_outlines(sketch::drawn_from_svg(path, warnings), options, warnings);
  for (const auto& o : out.outlines->items) {
    shape::FitOptions opt;
    opt.direction = o.direction;
    out.vectors.items.push_back({o.name, shape::fit_shape_vector(o.points, opt)});
  }
  return out;
}

}  // namespace scaffold::bench
