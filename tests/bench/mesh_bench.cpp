// scaffold — benchmarks. SPDX-License-Identifier: MIT
// Segmentation, the {s,t} warp and the lattice FFD on Collada/human.zae, subdivided to 4x and 16x its
// triangles (each triangle split into four at its edge midpoints; the subdivision is not timed).
// Reported: time per call on one core, and the process's peak resident memory after each case.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "graph/atomic_file.h"
#include "graph/serialize.h"
#include "nodes/deform/lattice.h"
#include "nodes/deform/metrics.h"
#include "nodes/deform/morphs.h"
#include "nodes/deform/rig.h"
#include "nodes/deform/st_warp.h"
#include "nodes/shape/fit.h"
#include "nodes/shape/st_space.h"
#include "nodes/mesh/embed.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/segment.h"
#include "tests/bench/bench_meshes.h"

namespace {
using namespace scaffold;
// Levels 0-2 are human.zae and its subdivisions; 3 is the 100K-vertex mesh (bench_meshes.h).
const Mesh& human(int level) { return level == 3 ? bench::human_100k() : bench::human(level); }

const anatomy::Anatomy& humanoid() {
  static const anatomy::Anatomy a = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
  return a;
}
const std::map<std::string, glm::vec3>& joints() {
  static const auto j = load_joints(graph::read_file(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/human.joints.json"), "human.joints.json");
  return j;
}

double peak_mib() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

void BM_SegmentHeat_Human(benchmark::State& state) {
  const Mesh& m = human(static_cast<int>(state.range(0)));
  std::vector<std::string> warnings;
  for (auto _ : state) benchmark::DoNotOptimize(segment_by_heat(m, humanoid(), joints(), warnings));
  state.counters["triangles"] = static_cast<double>(m.triangles.size());
  state.counters["peak_MiB"] = peak_mib();
}
BENCHMARK(BM_SegmentHeat_Human)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

// Segment's embed method: the skeleton placed automatically, then bone heat from it.
void BM_SegmentEmbed_Human(benchmark::State& state) {
  const Mesh& m = human(static_cast<int>(state.range(0)));
  std::vector<std::string> warnings;
  for (auto _ : state) benchmark::DoNotOptimize(segment_by_heat(m, humanoid(), embed_skeleton(m, humanoid(), warnings), warnings));
  state.counters["triangles"] = static_cast<double>(m.triangles.size());
  state.counters["peak_MiB"] = peak_mib();
}
BENCHMARK(BM_SegmentEmbed_Human)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

// The embedding alone.
void BM_Embed_Human(benchmark::State& state) {
  const Mesh& m = human(static_cast<int>(state.range(0)));
  std::vector<std::string> warnings;
  for (auto _ : state) benchmark::DoNotOptimize(embed_skeleton(m, humanoid(), warnings));
  state.counters["triangles"] = static_cast<double>(m.triangles.size());
}
BENCHMARK(BM_Embed_Human)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

struct Warp {
  Parts parts;
  shape::ShapeVectors source, target;
  shape::Outlines drawn;  // the target vectors' own shapes, as a sketch's outlines
  deform::Zones zones;
  deform::Binding binding;
  deform::Lattices from, to;
  deform::FfdBinding ffd;
};
const Warp& warp(int level) {
  static std::map<int, Warp> cache;
  if (cache.count(level)) return cache.at(level);
  const Mesh& m = human(level);
  Warp w;
  std::vector<std::string> warnings;
  w.parts = segment_by_heat(m, humanoid(), embed_skeleton(m, humanoid(), warnings), warnings);
  w.source = bench::part_vectors(m, w.parts);
  w.target = w.source;  // a sketch edit: every part wider, the arms longer
  for (auto& v : w.target.items) v.vector.width *= 1.2, v.vector.height *= (v.name.find("arm") != std::string::npos ? 1.15 : 1.0);
  for (const auto& [name, v] : w.target.items) {
    const shape::Cage cage(v, false);
    std::vector<glm::dvec2> pts;
    for (int i = 0; i < 200; ++i) pts.push_back(cage.from_st({1, 8.0 * i / 200}));
    w.drawn.items.push_back({name, pts, std::nullopt, ""});
  }
  std::vector<std::string> names;
  for (const auto& p : humanoid().parts) names.push_back(p.name);
  const std::string zp = std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.zones";
  w.zones = deform::parse_zones(graph::read_file(zp), zp, names);
  w.binding = deform::bind_st_warp(m, w.parts, w.source, w.zones, {});
  for (const auto& [name, v] : w.source.items) w.from.items.push_back(deform::build_lattice(name, v, 5, 5, 2, 0));
  for (const auto& [name, v] : w.target.items) w.to.items.push_back(deform::build_lattice(name, v, 5, 5, 2, 0));
  w.ffd = deform::bind_ffd(m, w.parts, w.from);
  return cache[level] = std::move(w);
}

// Per sketch edit: only the target changes; the binding (each vertex's {s,t}) is reused.
void BM_StWarpApply_Human(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  for (auto _ : state) benchmark::DoNotOptimize(deform::apply_st_warp(m, w.binding, w.target, w.zones, {}, &w.drawn));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
  state.counters["peak_MiB"] = peak_mib();
}
BENCHMARK(BM_StWarpApply_Human)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond);

// A drawn sketch in place of the mild edit: graphs/sketches/heavy.svg fitted onto the mesh, as
// the shipped stwarp graph runs it. Its warp folds far more of the surface (1,300 triangles at
// 60K vertices, 2,300 at 104K), which the fold repair then undoes.
const bench::Sketch& heavy(int level) {
  static std::map<int, bench::Sketch> cache;
  if (!cache.count(level)) cache[level] = bench::sketch_on("heavy", human(level), warp(level).parts, humanoid());
  return cache.at(level);
}

void BM_StWarpApply_Sketch(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  const bench::Sketch& s = heavy(level);
  for (auto _ : state) benchmark::DoNotOptimize(deform::apply_st_warp(m, w.binding, s.vectors, w.zones, {}, s.outlines.get()));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
  state.counters["peak_MiB"] = peak_mib();
}
BENCHMARK(BM_StWarpApply_Sketch)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond);

// What the figures above buy: each of graphs/sketches' four sketches fitted onto the mesh, StWarp
// as shipped, and Metrics on the result (the folds left and the parts' IoU against their drawings,
// deformation.md's table "On finer meshes"). The time is one edit's, as above. The label ends
// with a hash of the warped positions, so that a change meant to keep the output bit for bit can
// be checked to.
void BM_StWarpSketch_Quality(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const char* const names[] = {"heavy", "heroic", "cartoon", "posed"};
  const std::string name = names[state.range(1)];
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  const bench::Sketch s = name == "heavy" ? heavy(level) : bench::sketch_on(name, m, w.parts, humanoid());
  Mesh out = m;
  for (auto _ : state) out.positions = deform::apply_st_warp(m, w.binding, s.vectors, w.zones, {}, s.outlines.get());
  const deform::Metrics q = deform::measure(m, out, w.parts, s.outlines.get(), &s.vectors);
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx",
                static_cast<unsigned long long>(graph::hash64(std::string_view(reinterpret_cast<const char*>(out.positions.data()),
                                                                                out.positions.size() * sizeof(glm::vec3)))));
  state.SetLabel(name + " positions " + hash);
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
  state.counters["folds_left"] = static_cast<double>(q.flipped_triangles);
  state.counters["mean_iou"] = q.mean_iou;
  state.counters["min_iou"] = q.min_iou;
}
BENCHMARK(BM_StWarpSketch_Quality)->ArgsProduct({{0, 1, 3, 2}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond)->Iterations(5);

// How local an edit of one part is (deformation.md, "On finer meshes"): one of the four sketches
// warped, then warped again with one part's drawn outline a fifth larger about its centre (its
// vector fitted again, as FitVector would), and how far each part's vertices moved between the
// two, in shares of the mesh's diagonal at rest. The label lists every part moved by more than
// 0.01%: the largest move, and how many of its vertices moved by more than 1%. An edit moves its
// own part and those that meet it; a part far from it that moves is the fold repair's doing.
void BM_EditLocality(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const char* const sketches[] = {"heavy", "heroic", "cartoon", "posed"};
  const char* const edited[] = {"thigh_l", "head", "forearm_l"};
  const std::string part = edited[state.range(2)];
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  const bench::Sketch s = bench::sketch_on(sketches[state.range(1)], m, w.parts, humanoid());
  bench::Sketch e{std::make_shared<shape::Outlines>(*s.outlines), s.vectors};
  for (auto& o : e.outlines->items) {
    if (o.name != part) continue;
    glm::dvec2 centre(0);
    for (const auto& p : o.points) centre += p;
    centre /= static_cast<double>(o.points.size());
    for (auto& p : o.points) p = centre + 1.2 * (p - centre);
    shape::FitOptions fit;
    fit.direction = o.direction;
    for (auto& v : e.vectors.items)
      if (v.name == part) v.vector = shape::fit_shape_vector(o.points, fit);
  }
  std::vector<glm::vec3> before, after;
  for (auto _ : state) {
    before = deform::apply_st_warp(m, w.binding, s.vectors, w.zones, {}, s.outlines.get());
    after = deform::apply_st_warp(m, w.binding, e.vectors, w.zones, {}, e.outlines.get());
  }
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double diagonal = glm::length(hi - lo);
  std::map<std::string, std::pair<double, int>> moved;  // per part: the largest move, and how many moved by over 1%
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const double d = glm::length(after[v] - before[v]) / diagonal;
    auto& [most, over] = moved[w.parts.names[w.parts.labels[v]]];
    most = std::max(most, d);
    over += d > 0.01;
  }
  std::string label = std::string(sketches[state.range(1)]) + ", " + part + " a fifth larger:";
  char entry[96];
  for (const auto& [name, by] : moved)
    if (by.first > 1e-4) std::snprintf(entry, sizeof entry, " %s %.2f%% (%d)", name.c_str(), 100 * by.first, by.second), label += entry;
  state.SetLabel(label);
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
}
BENCHMARK(BM_EditLocality)->ArgsProduct({{0, 1, 3}, {0, 1, 2, 3}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->Iterations(1);

// The same edit without the fold repair (unfold = "none"): the mapping alone, drawn outlines'
// reach included.
void BM_StWarpMap_Human(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  deform::WarpOptions opt;
  opt.unfold = deform::Unfold::None;
  for (auto _ : state) benchmark::DoNotOptimize(deform::apply_st_warp(m, w.binding, w.target, w.zones, opt, &w.drawn));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
}
BENCHMARK(BM_StWarpMap_Human)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_StWarpBind_Human(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  for (auto _ : state) benchmark::DoNotOptimize(deform::bind_st_warp(m, w.parts, w.source, w.zones, {}));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
}
BENCHMARK(BM_StWarpBind_Human)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond);

// FFD per sketch edit: the target lattices change; each vertex's coordinates in the source
// lattices (the Newton inversion) are reused.
void BM_FfdApply_Human(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  for (auto _ : state) benchmark::DoNotOptimize(deform::apply_ffd(m, w.parts, w.ffd, w.to));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
  state.counters["peak_MiB"] = peak_mib();
}
BENCHMARK(BM_FfdApply_Human)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_FfdBind_Human(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  const Mesh& m = human(level);
  const Warp& w = warp(level);
  for (auto _ : state) benchmark::DoNotOptimize(deform::bind_ffd(m, w.parts, w.from));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
}
BENCHMARK(BM_FfdBind_Human)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

// Moving a skinned mesh's rig with a deformation, as StWarp, FFD and SkinBaseline do after each
// edit: BCN_Epileptic.X's 54 joints, the mesh at its own 3K vertices and subdivided to 48K and
// 190K, reshaped by a smooth non-affine map.
void BM_FollowWithSkin_Bcn(benchmark::State& state) {
  const Mesh& m = bench::bcn(static_cast<int>(state.range(0)));
  Mesh reshaped = m;
  for (auto& p : reshaped.positions) p = glm::vec3(p.x * (1 + 0.5f * std::max(0.0f, p.y)), p.y * 1.2f, p.z);
  for (auto _ : state) {
    deform::follow_with_skin(m, reshaped);
    benchmark::DoNotOptimize(reshaped.skin->rest_world.data());
  }
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
}
BENCHMARK(BM_FollowWithSkin_Bcn)->Arg(0)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// Carrying blend shapes through a deformation, as the deformers do after each edit: human.zae at
// its own 15.6K vertices and subdivided to 60K, with 1 or 50 face shapes (each lifting the front
// of the head above its own height, normals included), reshaped by a smooth non-affine map. The
// shapes are copied back before each run (not timed), since carrying them changes them.
void BM_FollowWithMorphs_Human(benchmark::State& state) {
  Mesh m = bench::human(static_cast<int>(state.range(0)));
  compute_normals(m);
  for (int k = 0; k < state.range(1); ++k) {
    MorphTarget t{"shape_" + std::to_string(k), std::vector<glm::vec3>(m.vertex_count(), glm::vec3(0)),
                  std::vector<glm::vec3>(m.vertex_count(), glm::vec3(0)), 0};
    for (size_t v = 0; v < m.vertex_count(); ++v)
      if (m.positions[v].y > 1.55f + 0.002f * static_cast<float>(k % 10) && m.positions[v].z > 0) t.positions[v] = glm::vec3(0, 0.001f, 0);
    m.morphs.push_back(std::move(t));
  }
  Mesh reshaped = m;
  for (auto& p : reshaped.positions) p = glm::vec3(p.x * (1 + 0.3f * std::max(0.0f, p.y)), p.y * 1.1f, p.z * 0.9f);
  compute_normals(reshaped);
  for (auto _ : state) {
    state.PauseTiming();
    reshaped.morphs = m.morphs;
    state.ResumeTiming();
    deform::follow_with_morphs(m, reshaped);
    benchmark::DoNotOptimize(reshaped.morphs.data());
  }
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
}
BENCHMARK(BM_FollowWithMorphs_Human)->Args({0, 1})->Args({0, 50})->Args({1, 1})->Args({1, 50})->Unit(benchmark::kMillisecond);

}  // namespace
