// scaffold — graph engine. SPDX-License-Identifier: MIT
// Pull evaluation of a resolved graph. Cache keys are computed first, for the requested nodes and
// everything upstream of them: a key hashes the format version, the node type and its schema
// version, the canonical parameters, each input's port and upstream key, the content of every
// file a parameter names, and the tool's version. A requested node whose key is cached is done
// without loading anything; a node that must compute pulls its inputs' values (from memory, the
// disk cache, or by computing them). Independent nodes run in parallel. A failed node stops its
// downstream; unrelated branches finish.
#pragma once

#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "graph/cache.h"
#include "graph/checker.h"

namespace scaffold::graph {

struct RunOptions {
  int jobs = 1;
  bool explain = false;                 // one line per node: cached, or why it recomputed
  bool strict = false;                  // warnings fail the run
  bool progress = false;                // a status line on a terminal
  std::vector<std::string> targets;     // node names; empty: every sink
  std::ostream* log = nullptr;          // errors, warnings, --explain; nullptr: silent
};

struct NodeReport {
  enum class Status { Cached, Computed, Failed, Skipped };
  std::string name;
  Status status = Status::Cached;
  std::string reason;  // why it recomputed, or the error, or the failed upstream
  double ms = 0;
  std::vector<std::string> warnings;
};

struct RunResult {
  bool ok = true;
  bool warned = false;
  std::string cache_problem;               // why results could not be stored, if any could not
  std::vector<NodeReport> reports;         // requested nodes and their upstream, in topological order
  std::map<std::string, std::map<std::string, ValuePtr>> values;  // the values this run held
  std::map<std::string, std::string> keys;                         // node name -> cache key
  std::vector<std::string> discovered;  // files nodes read beyond their parameters (NodeContext::note_read)
  const NodeReport* report(const std::string& name) const;
  ValuePtr value(const std::string& node, const std::string& port = "") const;
};

// What the cache knows of the files of the nodes `targets` need (none: the sinks'), beyond those
// their parameters name: `reads`, the files nodes read when they last computed
// (NodeContext::note_read); `writes`, the files sinks wrote when they last ran with the keys they
// have now (an OBJ's .mtl and textures among them). Both empty before a first run.
struct CachedFiles {
  std::vector<std::string> reads, writes;
};
CachedFiles files_known_from_cache(const ResolvedGraph& g, Cache& cache, const std::vector<std::string>& targets = {});

// The tool version that goes into every key; tests may override it.
std::string tool_version();

// Returns the nodes that the targets need (targets included), in topological order.
// Throws std::invalid_argument naming an unknown target.
std::vector<int> needed_nodes(const ResolvedGraph& g, const std::vector<std::string>& targets);

RunResult run_graph(const ResolvedGraph& g, Cache& cache, const RunOptions& options);

}  // namespace scaffold::graph
