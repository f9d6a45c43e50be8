// scaffold — graph engine. SPDX-License-Identifier: MIT
// The graph file's syntax tree and its parser. A graph file is text: a version line
// `format = 1`, then statements `name = Type(key = value, ...)` or bare calls (sinks), with `#`
// comments. Calls may span lines inside their parentheses. Every node of the tree remembers its
// byte span, so that errors can point at it and `scaffold set` can rewrite one value in place.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "graph/diagnostics.h"
#include "graph/literal.h"

namespace scaffold::graph {

struct Expr {
  enum class Kind { Literal, Ref };
  Kind kind = Kind::Literal;
  Literal literal;
  std::string ref_name, ref_port;  // `name` or `name.port`
  Loc loc;                         // the whole expression; loc.offset/length span its text
};

struct Arg {
  std::string key;
  Loc key_loc;
  Expr value;
};

struct Call {
  std::string type;
  Loc type_loc;
  std::vector<Arg> args;
  size_t close_paren = 0;  // byte offset of ')'
};

struct Statement {
  std::string name;  // empty for a bare call (a sink)
  Loc name_loc;
  Call call;
  // What messages, `--explain`, `--set` and `scaffold set` call it: its name, or for a bare call
  // `Type@LINE` (`SaveMesh@5`).
  std::string label() const { return name.empty() ? call.type + "@" + std::to_string(call.type_loc.line) : name; }
};

struct GraphAst {
  SourceFile src;
  std::optional<double> format;
  Loc format_loc;
  std::vector<Statement> statements;
};

// Parses a whole graph file. Syntax errors go to `diags`; parsing resumes at the next line so that
// every error is reported at once.
GraphAst parse_graph(SourceFile src, Diagnostics& diags);

// Parses one value as written after `=` (for `--set name.param=value` and `scaffold set`).
// Bare words that are not true/false are taken as strings, so `--set m.path=a.obj` works.
std::optional<Expr> parse_value(const SourceFile& src, Diagnostics& diags);

}  // namespace scaffold::graph
