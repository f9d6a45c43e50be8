// scaffold — command line. SPDX-License-Identifier: MIT
// The `scaffold` executable: a thin main over graph/ (the engine) and nodes/ (the node types).
// Exit status: 0 success, 1 a node failed, 2 a usage or graph error.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "graph/atomic_file.h"
#include "graph/cache.h"
#include "graph/checker.h"
#include "graph/describe.h"
#include "graph/edit.h"
#include "graph/evaluator.h"
#include "graph/heap.h"
#include "graph/watch.h"

namespace g = scaffold::graph;

namespace {

constexpr int kOk = 0, kNodeFailed = 1, kUsage = 2;

// Parses --set arguments; returns false (diagnostics printed) on a malformed one.
bool parse_sets(const std::vector<std::string>& sets, std::vector<g::Override>& out) {
  g::Diagnostics diags;
  for (const auto& s : sets)
    if (auto o = g::parse_override(s, diags)) out.push_back(*o);
  if (diags.has_errors()) {
    std::cerr << diags.format();
    return false;
  }
  return true;
}

// `targets`: the nodes asked for by name, which the checker then does not call unused.
std::optional<g::ResolvedGraph> load(const std::string& path, const std::vector<std::string>& sets,
                                     const std::vector<std::string>& targets = {}) {
  std::vector<g::Override> overrides;
  if (!parse_sets(sets, overrides)) return std::nullopt;
  g::Diagnostics diags;
  auto graph = g::load_graph(path, overrides, diags, targets);
  std::cerr << diags.format();  // warnings too
  if (!graph) {
    size_t errors = 0;
    for (const auto& d : diags.items()) errors += d.severity == g::Diagnostic::Severity::Error;
    std::cerr << path << ": " << errors << (errors == 1 ? " error" : " errors") << "; nothing was run\n";
  }
  return graph;
}

uint64_t cache_limit_bytes(double mib) { return static_cast<uint64_t>(mib * 1024 * 1024); }

struct RunArgs {
  const std::string& graph_path;
  const std::vector<std::string>& sets;
  const std::vector<std::string>& targets;
  int jobs;
  bool explain, strict, quiet;
};

// A loaded graph evaluated, as `scaffold run` does it; says what failed.
int run_loaded(const RunArgs& a, const g::ResolvedGraph& graph, g::Cache& c, g::RunResult* result = nullptr) {
  for (const auto& t : a.targets)
    if (graph.find(t) < 0) {
      std::vector<std::string> names;
      for (const auto& n : graph.nodes) names.push_back(n.name);
      const std::string near = g::nearest(t, names);
      std::cerr << "scaffold: no node named '" << t << "' in " << a.graph_path << (near.empty() ? "" : "; did you mean '" + near + "'?") << "\n";
      return kUsage;
    }
  g::RunOptions opt;
  opt.jobs = a.jobs;
  opt.explain = a.explain;
  opt.strict = a.strict;
  opt.targets = a.targets;
  opt.log = &std::cerr;
  opt.progress = !a.quiet && ::isatty(2) && !std::getenv("CI");
  g::RunResult r = g::run_graph(graph, c, opt);
  if (!r.ok) {
    size_t failed = 0, skipped = 0;
    for (const auto& rep : r.reports) {
      failed += rep.status == g::NodeReport::Status::Failed;
      skipped += rep.status == g::NodeReport::Status::Skipped;
    }
    if (failed || skipped)
      std::cerr << a.graph_path << ": " << failed << " node" << (failed == 1 ? "" : "s") << " failed, " << skipped << " skipped\n";
    else
      std::cerr << a.graph_path << ": warnings with --strict\n";
  }
  const int status = r.ok ? kOk : kNodeFailed;
  if (result) *result = std::move(r);
  return status;
}

// One `scaffold run`.
int run_once(const RunArgs& a, g::Cache& c) {
  auto graph = load(a.graph_path, a.sets, a.targets);
  return graph ? run_loaded(a, *graph, c) : kUsage;
}

volatile std::sig_atomic_t g_stop = 0, g_running = 0;

// `scaffold run --watch`: runs the graph, then again whenever the graph file or a file it reads
// changes, until Ctrl-C (or SIGTERM). One process throughout, so a rerun pays no process start
// and takes the values the last run used from memory rather than from the disk cache; a run that
// fails (a node, or a graph that no longer parses) is reported and the watch goes on, so that the
// user fixes the file and saves again. A first Ctrl-C during a run lets it finish, since a
// half-run graph has nothing to show; a second one stops at once (every output is written
// atomically, so that leaves no half-written file).
int watch_graph(const RunArgs& a, g::Cache& c) {
  namespace fs = std::filesystem;
  c.keep_values_between_runs();
  struct sigaction sa {};
  sa.sa_handler = [](int sig) {
    static const char say[] = "\nscaffold: stopping when this run ends (Ctrl-C again stops now)\n";
    if (g_stop) {  // the second: stop now, with no write's temporary file left behind
      g::remove_temporaries();
      ::signal(sig, SIG_DFL);
      ::raise(sig);
      return;
    }
    g_stop = 1;
    if (g_running) (void)!::write(2, say, sizeof say - 1);  // write(2) is safe in a signal handler; iostreams are not
  };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  using clock = std::chrono::steady_clock;
  const auto pause = [](int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); };
  const std::string graph_file = fs::absolute(a.graph_path).lexically_normal().string();
  std::vector<std::string> reads;  // what the graph read when it last loaded
  std::vector<std::string> found;  // what its nodes read beyond their parameters, as runs found it (a mesh's textures)
  for (;;) {
    c.next_run();
    const auto t0 = clock::now();
    // Every stamp is taken before the run, so that a file saved during it runs the graph again;
    // the graph's first, before it is read.
    g::FileStamps before({graph_file});
    auto graph = load(a.graph_path, a.sets, a.targets);
    if (graph) {
      reads.clear();
      for (const auto& p : g::graph_files(*graph, a.targets).reads)
        if (p != graph_file && std::find(reads.begin(), reads.end(), p) == reads.end()) reads.push_back(p);
    }  // else the files it read before are watched, with it, until it loads again
    for (const auto& p : reads) before.add(p);
    for (const auto& p : found)
      if (std::find(reads.begin(), reads.end(), p) == reads.end()) before.add(p);
    g::RunResult r;
    // (Less 20 ms: a file's modification time comes from the kernel's coarse clock, a tick behind.)
    const long long started_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count() - 20'000'000;
    g_running = 1;
    const int status = graph ? run_loaded(a, *graph, c, &r) : kUsage;
    g_running = 0;
    for (const auto& p : r.discovered)
      if (std::find(found.begin(), found.end(), p) == found.end() && std::find(reads.begin(), reads.end(), p) == reads.end())
        found.push_back(p), before.add_read_since(p, started_ns);
    const double s = std::chrono::duration<double>(clock::now() - t0).count();
    size_t computed = 0, cached = 0;
    for (const auto& rep : r.reports) {
      computed += rep.status == g::NodeReport::Status::Computed;
      cached += rep.status == g::NodeReport::Status::Cached;
    }
    std::fprintf(stderr, "scaffold: %s %s in %.0f ms (%zu computed, %zu cached); watching %zu files, Ctrl-C stops\n",
                 status == kOk ? "ran" : "failed", a.graph_path.c_str(), 1000 * s, computed, cached, before.paths().size());
    std::vector<std::string> changed;
    while (!g_stop && changed.empty()) {
      changed = before.changed();
      if (changed.empty()) pause(5);  // a few stat calls 200 times a second: some 1 ms of CPU a second
    }
    if (g_stop) break;
    // An editor may write a file in more than one step: wait until it has been still for 5 ms
    // (two seconds at most), rather than run on half a file. (A save still going on after that
    // changes the stamps taken before the run, so the graph runs once more when it ends.)
    for (int i = 0; i < 400; ++i) {
      const g::FileStamps now(before.paths());
      pause(5);
      if (now.changed().empty() || g_stop) break;
    }
    if (g_stop) break;
    std::fprintf(stderr, "scaffold: %s changed; running %s again\n", fs::path(changed.front()).filename().c_str(), a.graph_path.c_str());
  }
  std::fprintf(stderr, "scaffold: stopped watching %s\n", a.graph_path.c_str());
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  g::keep_heap_in_huge_pages();  // meshes and bindings paged in once (graph/heap.h)
  g::remove_temporaries_on_signal();  // a Ctrl-C (make's, say) leaves no write's temporary file (`run --watch` has its own)
  CLI::App app{"scaffold: reshape a 3D character mesh to follow a 2D scaffold sketch, through text graph files"};
  app.set_version_flag("--version", std::string("scaffold ") + SCAFFOLD_VERSION);
  app.require_subcommand(1);
  app.fallthrough();

  std::string graph_path, cache_dir, depfile_out;
  std::vector<std::string> sets, targets, edits;
  bool explain = false, no_cache = false, strict = false, markdown = false, quiet = false, watch = false;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double cache_mib = 4096;
  if (const char* l = std::getenv("SCAFFOLD_CACHE_LIMIT_MB")) cache_mib = std::atof(l);

  auto add_cache_opts = [&](CLI::App* sub) {
    sub->add_option("--cache", cache_dir, "cache folder (default: $SCAFFOLD_CACHE, else ~/.cache/scaffold)");
    sub->add_option("--cache-limit", cache_mib, "cache size limit in MiB; least recently used entries go first")->capture_default_str();
  };

  auto* run = app.add_subcommand("run", "evaluate a graph: its sinks, or the named nodes, and what they need");
  run->add_option("graph", graph_path, "the graph file")->required();
  run->add_option("targets", targets, "nodes to evaluate (default: every sink)");
  run->add_option("-j,--jobs", jobs, "nodes to run in parallel")->capture_default_str()->check(CLI::Range(1, 256));
  run->add_option("--set", sets, "override a parameter for this run: name.param=value (repeatable)");
  run->add_flag("--explain", explain, "print one line per node: cached, or why it recomputed");
  run->add_flag("--no-cache", no_cache, "neither read nor write the disk cache");
  run->add_flag("--strict", strict, "warnings fail the run");
  run->add_flag("-q,--quiet", quiet, "no progress line on a terminal");
  run->add_flag("-w,--watch", watch, "run again whenever the graph or a file it reads changes, until Ctrl-C");
  add_cache_opts(run);

  auto* check = app.add_subcommand("check", "parse and type-check a graph; run nothing");
  check->add_option("graph", graph_path, "the graph file")->required();
  check->add_option("--set", sets, "check with these overrides: name.param=value");

  auto* nodes = app.add_subcommand("nodes", "list node types, or describe one");
  std::string node_type;
  nodes->add_option("type", node_type, "a node type");
  nodes->add_flag("--markdown", markdown, "the whole reference as Markdown (docs/nodes.md)");

  auto* show = app.add_subcommand("show", "print the graph resolved: defaults filled in, paths absolute");
  show->add_option("graph", graph_path, "the graph file")->required();
  show->add_option("--set", sets, "show with these overrides");

  auto* dot = app.add_subcommand("dot", "print the graph for Graphviz");
  dot->add_option("graph", graph_path, "the graph file")->required();

  auto* set = app.add_subcommand("set", "change parameters in a graph file in place, keeping comments and layout");
  set->add_option("graph", graph_path, "the graph file")->required();
  set->add_option("edits", edits, "name.param=value ...")->required();

  auto* deps = app.add_subcommand("deps", "list the files a graph reads and writes");
  deps->add_option("graph", graph_path, "the graph file")->required();
  deps->add_option("targets", targets, "nodes (default: every sink)");
  deps->add_option("-M", depfile_out, "write a make/ninja depfile here instead");
  deps->add_option("--set", sets, "the files of the run with these overrides: name.param=value (repeatable)");
  deps->add_option("--cache", cache_dir, "the cache whose last runs tell the files nodes read beyond their parameters (textures beside a mesh)");

  auto* cache = app.add_subcommand("cache", "inspect or empty the cache");
  auto* stats = cache->add_subcommand("stats", "entries and size");
  auto* clean = cache->add_subcommand("clean", "delete every entry");
  cache->require_subcommand(1);
  add_cache_opts(cache);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }

  try {
    if (*run) {
      RunArgs a{graph_path, sets, targets, jobs, explain, strict, quiet};
      const std::string dir = no_cache ? "" : (cache_dir.empty() ? g::Cache::default_dir() : cache_dir);
      g::Cache c(dir, cache_limit_bytes(cache_mib));
      return watch ? watch_graph(a, c) : run_once(a, c);
    }
    if (*check) {
      auto graph = load(graph_path, sets);
      if (!graph) return kUsage;
      std::cout << graph_path << ": ok (" << graph->nodes.size() << " nodes, " << graph->sinks.size() << " sinks)\n";
      return kOk;
    }
    if (*nodes) {
      if (markdown) {
        std::cout << g::nodes_markdown();
        return kOk;
      }
      if (node_type.empty()) {
        std::cout << g::list_nodes();
        return kOk;
      }
      const g::NodeSchema* s = g::Registry::global().find(node_type);
      if (!s) {
        std::vector<std::string> names;
        for (const auto* n : g::Registry::global().all()) names.push_back(n->name());
        const std::string near = g::nearest(node_type, names);
        std::cerr << "scaffold: unknown node type '" << node_type << "'" << (near.empty() ? "" : "; did you mean '" + near + "'?") << "\n";
        return kUsage;
      }
      std::cout << g::describe_node(*s);
      return kOk;
    }
    if (*show || *dot) {
      auto graph = load(graph_path, sets);
      if (!graph) return kUsage;
      std::cout << (*show ? g::show_graph(*graph) : g::dot_graph(*graph));
      return kOk;
    }
    if (*set) {
      std::vector<g::Override> overrides;
      if (!parse_sets(edits, overrides)) return kUsage;
      g::Diagnostics diags;
      g::SourceFile src{graph_path, ""};
      try {
        src.text = g::read_file(graph_path);
      } catch (const std::exception& e) {
        std::cerr << "scaffold: " << e.what() << "\n";
        return kUsage;
      }
      g::GraphAst ast = g::parse_graph(src, diags);
      if (diags.has_errors()) {
        std::cerr << diags.format() << graph_path << ": not edited, it does not parse\n";
        return kUsage;
      }
      // The edits are checked first as `run --set` checks them, so that an error points at what
      // the user typed (`mesh.pa th=3`: no such parameter), not at an edited text they never saw.
      {
        g::Diagnostics first;
        g::check_graph(ast, overrides, first, {}, g::Variables::MayBeUnset);
        if (first.has_errors()) {
          std::cerr << first.format() << graph_path << ": not edited\n";
          return kUsage;
        }
      }
      const std::string text = g::apply_edits(ast, overrides, diags);
      // The edited file must still check before it replaces the old one.
      g::SourceFile edited{graph_path, text};
      if (!diags.has_errors()) g::check_graph(g::parse_graph(edited, diags), {}, diags, {}, g::Variables::MayBeUnset);
      if (diags.has_errors()) {
        std::cerr << diags.format() << graph_path << ": not edited\n";
        return kUsage;
      }
      g::write_file_atomically(graph_path, text);
      return kOk;
    }
    if (*deps) {
      auto graph = load(graph_path, sets, targets);
      if (!graph) return kUsage;
      g::GraphFiles files = g::graph_files(*graph, targets);
      // And what the last runs found: files nodes read beyond their parameters (a mesh's
      // textures), and files sinks wrote beside their outputs (an OBJ's .mtl and textures).
      g::Cache c(cache_dir.empty() ? g::Cache::default_dir() : cache_dir, cache_limit_bytes(cache_mib));
      const g::CachedFiles known = g::files_known_from_cache(*graph, c, targets);
      for (const auto& p : known.reads)
        if (std::find(files.reads.begin(), files.reads.end(), p) == files.reads.end()) files.reads.push_back(p);
      for (const auto& p : known.writes)
        if (std::find(files.writes.begin(), files.writes.end(), p) == files.writes.end()) files.writes.push_back(p);
      if (!depfile_out.empty()) {
        g::write_file_atomically(depfile_out, g::depfile(*graph, files));
        return kOk;
      }
      for (const auto& r : files.reads) std::cout << "read  " << r << "\n";
      for (const auto& w : files.writes) std::cout << "write " << w << "\n";
      return kOk;
    }
    if (*cache) {
      g::Cache c(cache_dir.empty() ? g::Cache::default_dir() : cache_dir, cache_limit_bytes(cache_mib));
      if (*stats) {
        const g::CacheStats s = c.stats();
        std::cout << "cache: " << s.dir << "\nentries: " << s.entries << "\nsize: " << s.bytes / (1024.0 * 1024.0)
                  << " MiB of " << s.limit / (1024.0 * 1024.0) << " MiB\n";
      } else if (*clean) {
        c.clean();
        std::cout << "cache: " << c.dir() << " emptied\n";
      }
      return kOk;
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "scaffold: " << e.what() << "\n";
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << "scaffold: " << e.what() << "\n";
    return kNodeFailed;
  }
  return kUsage;
}
