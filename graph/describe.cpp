// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/describe.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "graph/evaluator.h"

namespace scaffold::graph {

namespace {
std::string default_text(const ParamDecl& p) {
  if (!p.default_value) return "required";
  if (p.optional_file) return "optional";
  return p.default_value->canonical();
}
std::string range_text(const ParamDecl& p) {
  std::string s;
  if (p.range)
    s = "[" + Literal::of_number(p.range->lo, p.kind == ParamKind::Integer).canonical() + ", " +
        Literal::of_number(p.range->hi, p.kind == ParamKind::Integer).canonical() + "]";
  if (!p.choices.empty()) {
    for (const auto& c : p.choices) s += (s.empty() ? "" : " | ") + c;
  }
  for (const auto& e : p.extensions) s += (s.empty() ? "" : " | ") + e;
  return s;
}
// A cell of a GitHub Markdown table: a pipe in it would end the cell, so it is escaped.
std::string cell(const std::string& text) {
  std::string s;
  for (char c : text) {
    if (c == '|') s += '\\';
    s += c;
  }
  return s;
}
std::string escape_make(const std::string& path) {
  std::string s;
  for (char c : path) {
    if (c == ' ' || c == '#' || c == ':') s += '\\';
    if (c == '$') s += '$';
    s += c;
  }
  return s;
}
}  // namespace

std::string show_graph(const ResolvedGraph& g) {
  std::ostringstream out;
  out << "format = 1\n";
  for (int v : topological_order(g)) {
    const ResolvedNode& n = g.nodes[v];
    if (n.bound) out << n.name << " = ";
    out << n.schema->name() << "(";
    bool first = true;
    for (const auto& in : n.schema->inputs()) {
      auto it = n.inputs.find(in.name);
      if (it == n.inputs.end()) continue;
      const ResolvedNode& u = g.nodes[it->second.node];
      out << (first ? "" : ", ") << in.name << " = " << u.name
          << (u.schema->outputs().size() > 1 ? "." + it->second.port : "");
      first = false;
    }
    for (const auto& p : n.schema->params()) {
      const Literal& v = n.params.at(p.name);
      if (p.optional_file && v.text.empty()) continue;
      std::string text = v.canonical();
      if (p.kind == ParamKind::InputFile || p.kind == ParamKind::OutputFile)  // read again, a $ would name a variable
        for (size_t at = text.find('$'); at != std::string::npos; at = text.find('$', at + 2)) text.insert(at, 1, '$');
      out << (first ? "" : ", ") << p.name << " = " << text;
      first = false;
    }
    out << ")\n";
  }
  return out.str();
}

std::string dot_graph(const ResolvedGraph& g) {
  std::ostringstream out;
  out << "digraph scaffold {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n";
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    const ResolvedNode& n = g.nodes[i];
    out << "  n" << i << " [label=\"" << n.name << "\\n" << n.schema->name() << "\"" << (n.sink ? ", style=bold" : "") << "];\n";
  }
  for (size_t i = 0; i < g.nodes.size(); ++i)
    for (const auto& [name, b] : g.nodes[i].inputs)
      out << "  n" << b.node << " -> n" << i << " [label=\"" << b.port << " -> " << name << "\"];\n";
  out << "}\n";
  return out.str();
}

GraphFiles graph_files(const ResolvedGraph& g, const std::vector<std::string>& targets) {
  GraphFiles f;
  std::set<std::string> r, w;
  for (int v : needed_nodes(g, targets)) {
    const ResolvedNode& n = g.nodes[v];
    for (const auto& p : n.schema->params()) {
      const std::string& path = n.params.at(p.name).text;
      if (path.empty() || (p.allow_none && path == "none")) continue;
      if (p.kind == ParamKind::InputFile && r.insert(path).second) f.reads.push_back(path);
      if (p.kind == ParamKind::OutputFile && w.insert(path).second) f.writes.push_back(path);
    }
  }
  return f;
}

std::string depfile(const ResolvedGraph& g, const GraphFiles& files) {
  std::string s;
  for (const auto& w : files.writes) s += (s.empty() ? "" : " ") + escape_make(w);
  s += ":";
  s += " \\\n  " + escape_make(g.path);
  for (const auto& r : files.reads) s += " \\\n  " + escape_make(r);
  return s + "\n";
}

std::string list_nodes() {
  std::ostringstream out;
  size_t width = 0;
  for (const auto* s : Registry::global().all()) width = std::max(width, s->name().size());
  for (const auto* s : Registry::global().all())
    out << s->name() << std::string(width + 2 - s->name().size(), ' ') << s->doc() << "\n";
  return out.str();
}

std::string describe_node(const NodeSchema& s) {
  std::ostringstream out;
  out << s.name() << " (schema v" << s.version() << "): " << s.doc() << "\n";
  if (!s.inputs().empty()) {
    out << "inputs:\n";
    for (const auto& p : s.inputs()) out << "  " << p.name << ": " << p.type << (p.optional ? " (optional)" : "") << "  " << p.doc << "\n";
  }
  if (!s.params().empty()) {
    out << "parameters:\n";
    for (const auto& p : s.params()) {
      out << "  " << p.name << ": " << describe(p.kind) << " = " << default_text(p);
      if (std::string r = range_text(p); !r.empty()) out << "  " << r;
      out << "  " << p.doc << "\n";
    }
  }
  out << "outputs:\n";
  if (s.outputs().empty()) out << "  (none: a sink, it writes files)\n";
  for (const auto& p : s.outputs()) out << "  " << p.name << ": " << p.type << "  " << p.doc << "\n";
  return out.str();
}

std::string nodes_markdown() {
  std::ostringstream out;
  out << "# Node reference\n\n"
      << "Generated by `scaffold nodes --markdown` from the node schemas; do not edit by hand "
         "(a test checks that it matches the code).\n\n";
  for (const auto* s : Registry::global().all()) out << "- [" << s->name() << "](#" << s->name() << ")\n";
  for (const auto* s : Registry::global().all()) {
    out << "\n## " << s->name() << "\n\n" << s->doc() << ". Schema version " << s->version() << ".\n";
    if (!s->inputs().empty()) {
      out << "\n| input | type | doc |\n|---|---|---|\n";
      for (const auto& p : s->inputs())
        out << "| `" << p.name << "` | " << p.type << (p.optional ? " (optional)" : "") << " | " << cell(p.doc) << " |\n";
    }
    if (!s->params().empty()) {
      out << "\n| parameter | kind | default | range | doc |\n|---|---|---|---|---|\n";
      for (const auto& p : s->params())
        out << "| `" << p.name << "` | " << describe(p.kind) << " | `" << cell(default_text(p)) << "` | " << cell(range_text(p)) << " | "
            << cell(p.doc) << " |\n";
    }
    out << "\n| output | type | doc |\n|---|---|---|\n";
    if (s->outputs().empty()) out << "| (none) | | a sink: it writes files |\n";
    for (const auto& p : s->outputs()) out << "| `" << p.name << "` | " << p.type << " | " << cell(p.doc) << " |\n";
  }
  return out.str();
}

}  // namespace scaffold::graph
