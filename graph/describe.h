// scaffold — graph engine. SPDX-License-Identifier: MIT
#pragma once
// Text views of graphs and node types: `scaffold show`, `dot`, `deps`, `nodes` and the generated
// docs/nodes.md. All read the schemas and the resolved graph; none knows any node by name.
#include <string>
#include <vector>

#include "graph/checker.h"

namespace scaffold::graph {

// The graph as text, resolved: every node in dependency order with all its parameters,
// defaults filled in and paths made absolute. It parses back to the same graph.
std::string show_graph(const ResolvedGraph& g);
// Graphviz: one box per node, one edge per connected input, labelled with the ports.
std::string dot_graph(const ResolvedGraph& g);

struct GraphFiles {
  std::vector<std::string> reads, writes;
};
// The files the nodes that `targets` need read and write (every sink when targets is empty).
GraphFiles graph_files(const ResolvedGraph& g, const std::vector<std::string>& targets);
// A make/ninja depfile: "out1 out2: graph in1 in2".
std::string depfile(const ResolvedGraph& g, const GraphFiles& files);

// One line per node type, or the full description of one.
std::string list_nodes();
std::string describe_node(const NodeSchema& s);
// docs/nodes.md, generated from the schemas.
std::string nodes_markdown();

}  // namespace scaffold::graph
