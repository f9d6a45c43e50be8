// scaffold — graph engine. SPDX-License-Identifier: MIT
// The checker turns a parsed graph into a resolved one: every call's type looked up, every
// argument matched to a declared input or parameter, types and ranges checked, references
// resolved, defaults filled in, relative paths made absolute against the graph file's folder,
// and cycles found. It reports every problem at once; nothing runs unless the graph is clean.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "graph/parser.h"
#include "graph/schema.h"

namespace scaffold::graph {

struct InputBinding {
  int node = -1;     // index into ResolvedGraph::nodes
  std::string port;  // the upstream node's output
};

struct ResolvedNode {
  std::string name;  // the bound name, or "Type@line" for a bare call
  bool bound = false;
  const NodeSchema* schema = nullptr;
  Loc loc;  // the statement's name (or type, for a bare call)
  std::map<std::string, Literal> params;         // all declared parameters
  std::map<std::string, InputBinding> inputs;    // the connected inputs
  std::map<std::string, Loc> arg_locs;           // where each given argument's value stands
  std::vector<std::string> overridden;           // the run's `--set` texts for this node, in order
  bool sink = false;
};

struct ResolvedGraph {
  std::string path;  // the graph file as given
  std::string dir;   // its folder, absolute
  SourceFile src;
  std::vector<ResolvedNode> nodes;
  std::map<std::string, int> by_name;
  std::vector<int> sinks;
  int find(const std::string& name) const {
    auto it = by_name.find(name);
    return it == by_name.end() ? -1 : it->second;
  }
};

// `--set name.param=value`: a parameter override for one run.
struct Override {
  std::string node, param;
  Expr value;
  SourceFile src;  // "--set" and the text, for error positions
};

// Parses "name.param=value" (the form `--set` and `scaffold set` take). Errors go to diags.
std::optional<Override> parse_override(const std::string& text, Diagnostics& diags);

// `targets`: the nodes a run is asked for by name (none: its sinks). A named node that is not a
// sink, that nothing uses and that is not a target is warned about: it will not run.
// `Variables::MayBeUnset`: a path naming an environment variable that is not set is not an error
// (its $NAME is left as it is), for `scaffold set`, which edits a graph to run where it is set.
enum class Variables { MustBeSet, MayBeUnset };
std::optional<ResolvedGraph> check_graph(const GraphAst& ast, const std::vector<Override>& overrides,
                                         Diagnostics& diags, const std::vector<std::string>& targets = {},
                                         Variables variables = Variables::MustBeSet);

// Reads, parses and checks a graph file. An unreadable file is reported as a diagnostic.
std::optional<ResolvedGraph> load_graph(const std::string& path, const std::vector<Override>& overrides,
                                        Diagnostics& diags, const std::vector<std::string>& targets = {});

// Nodes in an order where every node comes after its inputs.
std::vector<int> topological_order(const ResolvedGraph& g);

}  // namespace scaffold::graph
