// scaffold — benchmarks. SPDX-License-Identifier: MIT
// FitVector's speed: outlines of 200 points fitted per second on one core at step 0.05.
// Target: at least 2,000 per second (issue: shape vectors). And how long a scan takes to read.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "graph/atomic_file.h"
#include "nodes/render/canvas.h"
#include "nodes/shape/fit.h"
#include "nodes/sketch/raster.h"
#include "nodes/sketch/sketch.h"

namespace {
using scaffold::shape::Vec2;

std::vector<std::vector<Vec2>> outlines() {
  // Hand-drawn-like closed strokes: wobbly ellipses, rounded boxes and tapered limbs.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::vector<Vec2>> all;
  for (int s = 0; s < 64; ++s) {
    std::vector<Vec2> p;
    const double w = 0.5 + u(rng), h = 0.5 + 2 * u(rng), taper = u(rng) * 0.6, rot = u(rng) * 6.28, sq = u(rng);
    for (int i = 0; i < 200; ++i) {
      const double a = 2 * M_PI * i / 200;
      double x = std::cos(a), y = std::sin(a);
      const double n = std::pow(std::pow(std::abs(x), 2 + 6 * sq) + std::pow(std::abs(y), 2 + 6 * sq), 1 / (2 + 6 * sq));
      x /= n, y /= n;
      x *= w * (1 - taper * (y + 1) / 2) * (1 + 0.02 * std::sin(7 * a));
      y *= h;
      p.push_back({x * std::cos(rot) - y * std::sin(rot), x * std::sin(rot) + y * std::cos(rot)});
    }
    all.push_back(std::move(p));
  }
  return all;
}

void BM_FitVector_200Points(benchmark::State& state) {
  const auto all = outlines();
  scaffold::shape::FitOptions opt;  // step 0.05, 40 slices
  scaffold::shape::fit_shape_vector(all[0], opt);  // build the template table once, outside the timing
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(scaffold::shape::fit_shape_vector(all[i++ % all.size()], opt));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitVector_200Points);

}  // namespace

// Reading a scan (LoadSketch's raster path): graphs/sketches/heavy.svg drawn as a scan would show
// it, black strokes on white, `range(0)` pixels tall, then traced (thinning, the stroke graph and
// the search for the way through its junctions, potrace), with the anatomy's 16 parts to find.
void BM_TraceScan_Heavy(benchmark::State& state) {
  const int pixels = static_cast<int>(state.range(0));
  std::vector<std::string> warnings;
  auto drawn = scaffold::sketch::drawn_from_svg(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heavy.svg", warnings);
  Vec2 lo(1e300), hi(-1e300);
  for (auto& d : drawn)
    for (auto& q : d.points) q.y = -q.y, lo = glm::min(lo, q), hi = glm::max(hi, q);
  const int width = static_cast<int>(pixels * (hi.x - lo.x) / (hi.y - lo.y)) + 1;
  scaffold::render::Canvas canvas(width, pixels, lo, hi);
  canvas.fill_rect(0, 0, width, pixels, {1, 1, 1});
  for (const auto& d : drawn) canvas.polyline(d.points, true, {0, 0, 0}, std::max(2, pixels / 300));
  const std::string png = (std::filesystem::temp_directory_path() / ("scaffold_bench_scan_" + std::to_string(pixels) + ".png")).string();
  scaffold::graph::write_file_atomically(png, canvas.png());
  for (auto _ : state) benchmark::DoNotOptimize(scaffold::sketch::trace_raster(png, 16));
  std::filesystem::remove(png);
  state.counters["pixels"] = static_cast<double>(width) * pixels;
}
BENCHMARK(BM_TraceScan_Heavy)->Arg(1300)->Arg(3000)->Unit(benchmark::kMillisecond);
