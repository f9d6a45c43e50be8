// scaffold — graph engine. SPDX-License-Identifier: MIT
// Edits to graph files that keep the user's comments and formatting: only the bytes of the
// value being changed are replaced (or one `key = value` argument is added).
#pragma once

#include <string>
#include <vector>

#include "graph/checker.h"

namespace scaffold::graph {

// Applies `overrides` to the text of `ast` and returns the new text. Errors (unknown node) go to
// diags; the caller then writes nothing.
std::string apply_edits(const GraphAst& ast, const std::vector<Override>& overrides, Diagnostics& diags);

// The text a value is written as in a graph file.
std::string value_text(const Expr& e);

}  // namespace scaffold::graph
