// scaffold — benchmarks. SPDX-License-Identifier: MIT
// The cost of rerunning a graph whose nodes are all cached, against bare process start: the
// difference is what the engine adds (parse, check, key hashing, cache probes, sink checks).
// Target: under 50 ms beyond process start (issue: foundation).
#include <benchmark/benchmark.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "nodes/mesh/mesh_io.h"
#include "tests/bench/bench_meshes.h"

extern char** environ;

namespace {
namespace fs = std::filesystem;

// Starts a process, its output to /dev/null and its errors to `errors`; returns its pid, or -1.
pid_t start(std::vector<std::string> args, const std::string& errors = "/dev/null") {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, errors.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid;
  const bool ok = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) == 0;
  posix_spawn_file_actions_destroy(&fa);
  return ok ? pid : -1;
}

// Runs a process to its end; returns its exit status, or -1.
int spawn(std::vector<std::string> args) {
  const pid_t pid = start(std::move(args));
  if (pid < 0) return -1;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Workspace {
  fs::path dir = fs::temp_directory_path() / "scaffold-bench-rerun";
  std::string graph = (dir / "convert.graph").string();
  std::string cache = (dir / "cache").string();
  Workspace() {
    fs::create_directories(dir);
    std::ofstream(graph) << "format = 1\nmesh = LoadMesh(path = \"/usr/share/assimp/models/Collada/human.zae\")\n"
                            "SaveMesh(mesh = mesh, path = \"out/human.glb\")\n";
    spawn({SCAFFOLD_BIN, "run", graph, "--cache", cache});  // warm the cache
  }
};
Workspace& workspace() {
  static Workspace w;
  return w;
}

void BM_ProcessStart(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(spawn({SCAFFOLD_BIN, "--version"}));
}
BENCHMARK(BM_ProcessStart)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CachedRerun_HumanZae(benchmark::State& state) {
  Workspace& w = workspace();
  for (auto _ : state)
    if (spawn({SCAFFOLD_BIN, "run", w.graph, "--cache", w.cache}) != 0) state.SkipWithError("run failed");
}
BENCHMARK(BM_CachedRerun_HumanZae)->Unit(benchmark::kMillisecond)->UseRealTime();

// One sketch edit on the shape-based pipeline (graphs/stwarp.graph on a subdivided human.zae):
// the head drawn a little wider at every run, never twice the same (an edit back to a drawing
// the cache has seen would load the warp instead of computing it); everything else, the
// segmentation and the warp's binding among it, comes from the cache. Measured per
// `scaffold run`, process start included.
// Target: under 300 ms for a 100K-vertex mesh (issue: deformation).
// Level 3 stands for the 100K-vertex mesh (bench_meshes.h).
const scaffold::Mesh& of(int level) { return level == 3 ? scaffold::bench::human_100k() : scaffold::bench::human(level); }

struct SketchEdit {
  fs::path dir;
  std::string graph, cache, svg_path, svg;
  int edits = 0;
  explicit SketchEdit(int level) : dir(fs::temp_directory_path() / ("scaffold-bench-edit-" + std::to_string(level))) {
    fs::remove_all(dir);  // a cache left by an earlier run may hold the edits this one makes
    fs::create_directories(dir / "sketches");
    const std::string mesh = (dir / "human.glb").string();
    std::ofstream(mesh, std::ios::binary) << scaffold::encode_mesh(of(level), nullptr, mesh).bytes;
    std::ifstream in(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/stwarp.graph");
    std::stringstream text;
    text << in.rdbuf();
    std::string g = text.str();
    g.replace(g.find("/usr/share/assimp/models/Collada/human.zae"), std::string("/usr/share/assimp/models/Collada/human.zae").size(), mesh);
    graph = (dir / "stwarp.graph").string();
    std::ofstream(graph) << g;
    std::ifstream sin(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heavy.svg");
    std::stringstream st;
    st << sin.rdbuf();
    svg = st.str();
    svg_path = (dir / "sketches/heavy.svg").string();
    std::ofstream(svg_path) << svg;
    cache = (dir / "cache").string();
    spawn({SCAFFOLD_BIN, "run", graph, "--cache", cache});  // everything computed once
  }
  // The head's ellipse 22 wide in the sketch: 22.01, 22.02, ...
  void edit() {
    std::string s = svg;
    char rx[32];
    std::snprintf(rx, sizeof rx, "rx=\"%.2f\"", 22.0 + 0.01 * ++edits);
    s.replace(s.find("rx=\"22.00\""), 10, rx);
    std::ofstream(svg_path) << s;
  }
};

SketchEdit& sketch_edit(int level) {
  static std::map<int, std::unique_ptr<SketchEdit>> spaces;
  if (!spaces.count(level)) spaces[level] = std::make_unique<SketchEdit>(level);
  return *spaces[level];
}

void BM_SketchEditRerun_StWarp(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  SketchEdit& w = sketch_edit(level);
  for (auto _ : state) {
    state.PauseTiming();
    w.edit();
    state.ResumeTiming();
    if (spawn({SCAFFOLD_BIN, "run", w.graph, "--cache", w.cache}) != 0) state.SkipWithError("run failed");
  }
  state.counters["vertices"] = static_cast<double>(of(level).vertex_count());
}
BENCHMARK(BM_SketchEditRerun_StWarp)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);

// The lines of `log` that end a watched run ("scaffold: ran ..."), and the time each says it took.
std::vector<double> watched_runs(const std::string& log) {
  std::ifstream in(log);
  std::vector<double> ms;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("scaffold: ran ", 0) == 0 || line.rfind("scaffold: failed ", 0) == 0) {
      const size_t at = line.find(" in ");
      ms.push_back(at == std::string::npos ? -1 : std::atof(line.c_str() + at + 4));
    }
  return ms;
}

// The same edits with `scaffold run --watch` left running, as a user iterating on a sketch would:
// timed from the sketch's save to the end of the run it starts (the watch's "ran" line), so the
// poll that sees the save and the wait for the file to settle are in it. The counter run_ms is
// the runs' own time, as the watch reports it. One edit before the timing: the watch's first run
// finds every sink cached and loads nothing, so the first edit reads from the disk cache what
// the later ones take from memory.
void BM_SketchEditWatch_StWarp(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  SketchEdit& w = sketch_edit(level);
  const std::string log = (w.dir / "watch.log").string();
  const pid_t pid = start({SCAFFOLD_BIN, "run", "--watch", w.graph, "--cache", w.cache}, log);
  if (pid < 0) return state.SkipWithError("cannot start scaffold");
  size_t runs = 0;
  auto wait_for_run = [&] {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (watched_runs(log).size() <= runs && std::chrono::steady_clock::now() < give_up) usleep(500);
    return watched_runs(log).size() > runs++;
  };
  bool ok = wait_for_run();
  w.edit();
  ok = ok && wait_for_run();
  for (auto _ : state) {
    w.edit();
    if (!wait_for_run()) {
      state.SkipWithError("the watch did not run again");
      break;
    }
  }
  if (!ok) state.SkipWithError("the watch did not start");
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  std::vector<double> ms = watched_runs(log);
  ms.erase(ms.begin(), ms.begin() + std::min<size_t>(2, ms.size()));
  std::sort(ms.begin(), ms.end());
  if (!ms.empty()) state.counters["run_ms"] = ms[ms.size() / 2];
  state.counters["vertices"] = static_cast<double>(of(level).vertex_count());
}
BENCHMARK(BM_SketchEditWatch_StWarp)->Arg(0)->Arg(1)->Arg(3)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(4);

}  // namespace
