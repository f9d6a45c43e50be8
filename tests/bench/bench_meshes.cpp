// scaffold — benchmarks. SPDX-License-Identifier: MIT
#include "tests/bench/bench_meshes.h"

#include <algorithm>
#include <map>
#include <vector>

#include "nodes/mesh/mesh_io.h"

namespace scaffold::bench {
namespace {

// Midpoint subdivision: every triangle into four, shared edge midpoints shared.
Mesh subdivide(const Mesh& m, const std::vector<bool>* only = nullptr) {
  Mesh out;
  out.source = m.source;
  out.positions = m.positions;
  out.components = m.components;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
  auto midpoint = [&](uint32_t a, uint32_t b) {
    auto key = std::minmax(a, b);
    auto [it, fresh] = mid.emplace(key, static_cast<uint32_t>(out.positions.size()));
    if (fresh) {
      out.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
      out.components.push_back(m.components.empty() ? 0 : m.components[a]);
    }
    return it->second;
  };
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    if (only && !(*only)[i]) {
      out.triangles.push_back(t);
      continue;
    }
    const uint32_t ab = midpoint(t.x, t.y), bc = midpoint(t.y, t.z), ca = midpoint(t.z, t.x);
    out.triangles.insert(out.triangles.end(), {{t.x, ab, ca}, {ab, t.y, bc}, {ca, bc, t.z}, {ab, bc, ca}});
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

}  // namespace scaffold::bench
