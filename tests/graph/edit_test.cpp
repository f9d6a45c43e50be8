// scaffold — tests. SPDX-License-Identifier: MIT
// `scaffold set`: edits one value in place and keeps every comment and the layout.
#include <gtest/gtest.h>

#include "graph/edit.h"

namespace scaffold::graph {
namespace {

std::string edit(const std::string& text, const std::vector<std::string>& sets) {
  Diagnostics d;
  std::vector<Override> overrides;
  for (const auto& s : sets)
    if (auto o = parse_override(s, d)) overrides.push_back(*o);
  GraphAst ast = parse_graph(SourceFile{"g.graph", text}, d);
  std::string out = apply_edits(ast, overrides, d);
  if (d.has_errors()) return "ERROR: " + d.format();
  return out;
}

TEST(Edit, ReplacesOnlyTheValueAndKeepsComments) {
  const std::string text =
      "format = 1\n"
      "# the source mesh\n"
      "n = TestNum(value = 1)   # trailing comment\n"
      "s = TestAdd(a = n,\n"
      "            scale = 2)  # keep me\n";
  EXPECT_EQ(edit(text, {"n.value=2.5", "s.scale=4"}),
            "format = 1\n"
            "# the source mesh\n"
            "n = TestNum(value = 2.5)   # trailing comment\n"
            "s = TestAdd(a = n,\n"
            "            scale = 4)  # keep me\n");
}

TEST(Edit, AddsAMissingArgumentAfterTheLast) {
  EXPECT_EQ(edit("format = 1\nn = TestNum()\ns = TestAdd(a = n)  # c\n", {"s.mode=max", "n.value=3"}),
            "format = 1\nn = TestNum(value = 3)\ns = TestAdd(a = n, mode = \"max\")  # c\n");
}

TEST(Edit, StringsAndListsAreWrittenAsLiterals) {
  EXPECT_EQ(edit("format = 1\nm = LoadMesh(path = \"a.obj\")\n", {"m.path=b c.obj"}), "format = 1\nm = LoadMesh(path = \"b c.obj\")\n");
  EXPECT_EQ(edit("format = 1\nl = BuildLattice(divisions = [5, 5, 2])\n", {"l.divisions=[3,3,2]"}),
            "format = 1\nl = BuildLattice(divisions = [3, 3, 2])\n");
}

TEST(Edit, ABareSinkIsEditedByItsTypeAndLine) {
  const std::string text = "format = 1\nn = TestNum()\nTestWrite(x = n, path = \"a.txt\")  # out\n";
  EXPECT_EQ(edit(text, {"TestWrite@3.path=b.txt"}), "format = 1\nn = TestNum()\nTestWrite(x = n, path = \"b.txt\")  # out\n");
  EXPECT_NE(edit(text, {"TestWrite@2.path=b.txt"}).find("did you mean 'TestWrite@3'?"), std::string::npos);
}

TEST(Edit, UnknownNodeIsAnError) {
  EXPECT_NE(edit("format = 1\nn = TestNum()\n", {"m.value=1"}).find("did you mean 'n'?"), std::string::npos);
}

}  // namespace
}  // namespace scaffold::graph
