// scaffold — benchmarks. SPDX-License-Identifier: MIT
// The cost of rerunning a graph whose nodes are all cached, against bare process start: the
// difference is what the engine adds (parse, check, key hashing, cache probes, sink checks).
// Target: under 50 ms beyond process start (issue: foundation).
#include <benchmark/benchmark.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

extern char** environ;

namespace {
namespace fs = std::filesystem;

int spawn(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) return -1;
  posix_spawn_file_actions_destroy(&fa);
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

}  // namespace
