// scaffold — fuzzing. SPDX-License-Identifier: MIT
// Graph text, with `--set` edits: parsed, checked against node types with a parameter of every
// kind, and, where the edits check as `scaffold set` checks them, applied: the edited text must
// parse and check again (the file `scaffold set` writes). Leading lines `@name.param=value` are
// the edits; the rest is the graph file. Sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "graph/checker.h"
#include "graph/describe.h"
#include "graph/edit.h"
#include "graph/parser.h"
#include "graph/schema.h"

namespace {
using namespace scaffold::graph;

// Node types of its own, not the unit tests' (tests/graph/test_nodes.cpp): those have no boolean,
// no shipped-resource file and no optional file among their parameters, and bring the test
// helpers, GoogleTest with them, into the fuzzer.

const NodeSchema& source() {
  static const NodeSchema s = NodeSchema("Src", 1, "a source")
                                  .number("value", 1.0, Range{-1e9, 1e9}, "a number")
                                  .resource_file("anatomy", "humanoid16", ".anatomy", true, "a shipped file or a path")
                                  .input_file("path", "a file read")
                                  .output("out", "Number", "its output");
  return s;
}
const NodeSchema& middle() {
  static const NodeSchema s = NodeSchema("Mid", 1, "every kind of parameter")
                                  .input("a", "Number", "an input")
                                  .optional_input("b", "Number", "an optional input")
                                  .number("scale", 1.0, Range{0, 100}, "a number")
                                  .integer("count", 3, Range{1, 10}, "an integer")
                                  .choice("mode", "sum", {"sum", "max"}, "a choice")
                                  .number_list("divisions", {5, 5, 2}, Range{1, 64}, "a list of numbers")
                                  .string_list("tags", {}, "a list of strings")
                                  .boolean("on", true, "a boolean")
                                  .string("name", "x", "a string")
                                  .optional_input_file("extra", "an optional file")
                                  .output("out", "Number", "first")
                                  .output("second", "Number", "second");
  return s;
}
const NodeSchema& sink() {
  static const NodeSchema s = NodeSchema("Sink", 1, "a sink").input("a", "Number", "an input").output_file("path", "a file written", {".png", ".json"});
  return s;
}
const NodeRegistration kSource(source), kMiddle(middle), kSink(sink);
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  while (text.size() > 1 && text[0] == '@') {
    const size_t nl = text.find('\n');
    if (nl == std::string::npos) break;
    sets.push_back(text.substr(1, nl - 1));
    text.erase(0, nl + 1);
  }
  {
    Diagnostics d;
    (void)parse_value(SourceFile{"--set", text}, d);
    (void)d.format();
  }
  Diagnostics d;
  std::vector<Override> overrides;
  for (const auto& s : sets)
    if (auto o = parse_override(s, d)) overrides.push_back(*o);
  const GraphAst ast = parse_graph(SourceFile{"fuzz.graph", text}, d);
  const bool parsed = !d.has_errors();
  const auto g = check_graph(ast, overrides, d, {});
  (void)d.format();
  if (!g) return 0;
  (void)show_graph(*g);
  (void)dot_graph(*g);
  if (!parsed || overrides.empty()) return 0;
  Diagnostics e;
  const std::string edited = apply_edits(ast, overrides, e);
  if (e.has_errors()) return 0;
  Diagnostics again;
  const GraphAst edited_ast = parse_graph(SourceFile{"fuzz.graph", edited}, again);
  if (!again.has_errors()) check_graph(edited_ast, {}, again);
  if (again.has_errors()) {
    std::fprintf(stderr, "an edit that checked broke the graph\n--- before\n%s\n--- after\n%s\n--- errors\n%s\n", text.c_str(), edited.c_str(),
                 again.format().c_str());
    std::abort();
  }
  return 0;
}
