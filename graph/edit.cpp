// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/edit.h"

#include <algorithm>

namespace scaffold::graph {

std::string value_text(const Expr& e) {
  if (e.kind == Expr::Kind::Ref) return e.ref_port.empty() ? e.ref_name : e.ref_name + "." + e.ref_port;
  return e.literal.canonical();
}

std::string apply_edits(const GraphAst& ast, const std::vector<Override>& overrides, Diagnostics& diags) {
  struct Splice {
    size_t at, len;
    std::string text;
  };
  std::vector<Splice> splices;
  for (const auto& o : overrides) {
    const Statement* st = nullptr;
    for (const auto& s : ast.statements)
      if (s.label() == o.node) st = &s;
    if (!st) {
      std::vector<std::string> labels;
      for (const auto& s : ast.statements) labels.push_back(s.label());
      const std::string n = nearest(o.node, labels);
      diags.error(o.src, Loc{1, 1, static_cast<int>(o.node.size()), 0}, "no node named '" + o.node + "' in " + ast.src.path,
                  n.empty() ? "" : "did you mean '" + n + "'?");
      continue;
    }
    const std::string text = value_text(o.value);
    const Arg* arg = nullptr;
    for (const auto& a : st->call.args)
      if (a.key == o.param) arg = &a;
    if (arg) {
      splices.push_back({arg->value.loc.offset, static_cast<size_t>(arg->value.loc.length), text});
    } else {
      const std::string sep = st->call.args.empty() ? "" : ", ";
      // After the last argument (not before ')', which may stand on its own line).
      size_t at = st->call.close_paren;
      if (!st->call.args.empty()) {
        const Expr& last = st->call.args.back().value;
        at = last.loc.offset + last.loc.length;
      }
      splices.push_back({at, 0, sep + o.param + " = " + text});
    }
  }
  std::string out = ast.src.text;
  std::sort(splices.begin(), splices.end(), [](const Splice& a, const Splice& b) { return a.at > b.at; });
  for (const auto& s : splices) out.replace(s.at, s.len, s.text);
  return out;
}

}  // namespace scaffold::graph
