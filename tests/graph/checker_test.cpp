// scaffold — tests. SPDX-License-Identifier: MIT
// Each class of graph error: its file, line, column, message and hint; all reported at once.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "graph/checker.h"
#include "graph/describe.h"
#include "tests/test_util.h"

namespace scaffold::graph {
namespace {
namespace fs = std::filesystem;

struct Checked {
  std::optional<ResolvedGraph> graph;
  Diagnostics diags;
};

Checked check(const std::string& text, const std::vector<std::string>& sets = {}, const std::vector<std::string>& targets = {}) {
  Checked c;
  std::vector<Override> overrides;
  for (const auto& s : sets)
    if (auto o = parse_override(s, c.diags)) overrides.push_back(*o);
  c.graph = check_graph(parse_graph(SourceFile{"dir/g.graph", text}, c.diags), overrides, c.diags, targets);
  return c;
}

// Finds the one diagnostic containing `text`, and checks where it points.
void expect_error(const Checked& c, const std::string& text, int line, int col, const std::string& hint = "") {
  int found = 0;
  for (const auto& d : c.diags.items()) {
    if (d.message.find(text) == std::string::npos) continue;
    ++found;
    EXPECT_EQ(d.file, "dir/g.graph");
    EXPECT_EQ(d.loc.line, line) << d.format();
    EXPECT_EQ(d.loc.col, col) << d.format();
    if (!hint.empty()) {
      EXPECT_NE(d.hint.find(hint), std::string::npos) << d.format();
    }
    EXPECT_NE(d.format().find("^"), std::string::npos);
  }
  EXPECT_EQ(found, 1) << "looking for '" << text << "' in:\n" << c.diags.format();
}

TEST(Checker, AcceptsAGoodGraphInAnyOrderAndFillsDefaults) {
  auto c = check(
      "format = 1\n"
      "TestWrite(x = sum, path = \"out/x.txt\")\n"
      "sum = TestAdd(a = one, b = two.twice)\n"
      "two = TestSplit(x = one)\n"
      "one = TestNum(value = 2)\n");
  ASSERT_TRUE(c.graph) << c.diags.format();
  const ResolvedGraph& g = *c.graph;
  const ResolvedNode& sum = g.nodes[g.find("sum")];
  EXPECT_EQ(sum.params.at("scale").canonical(), "1.0");
  EXPECT_EQ(sum.params.at("divisions").canonical(), "[5, 5, 2]");
  EXPECT_EQ(sum.params.at("tags").canonical(), "[]");
  EXPECT_EQ(sum.inputs.at("b").port, "twice");
  ASSERT_EQ(g.sinks.size(), 1u);
  // Relative paths resolve against the graph file's folder.
  const std::string out = g.nodes[g.sinks[0]].params.at("path").text;
  EXPECT_EQ(out.substr(out.size() - std::string("dir/out/x.txt").size()), "dir/out/x.txt");
  EXPECT_EQ(out[0], '/');
}

TEST(Checker, UnknownNodeTypeSuggestsTheNearest) {
  auto c = check("format = 1\na = TestNun(value = 1)\n");
  EXPECT_FALSE(c.graph);
  expect_error(c, "unknown node type 'TestNun'", 2, 5, "did you mean 'TestNum'?");
}

TEST(Checker, UnknownParameterSuggestsTheNearest) {
  auto c = check("format = 1\na = TestNum(valeu = 1)\n");
  expect_error(c, "parameter 'valeu' does not exist", 2, 13, "did you mean 'value'?");
}

TEST(Checker, TypeMismatchSaysExpectedAndFound) {
  auto c = check(
      "format = 1\n"
      "a = TestNum(value = \"three\")\n"
      "b = TestAdd(a = a, count = 2.5)\n"
      "c = TestAdd(a = 4)\n"
      "d = TestRead(path = a)\n"
      "e = TestAdd(a = a, divisions = [1, \"x\"])\n"
      "f = TestAdd(a = a, tags = [\"axe\", 2])\n"
      "g = TestAdd(a = a, tags = \"axe\")\n");
  expect_error(c, "expected number, found string \"three\"", 2, 21);
  expect_error(c, "expected integer, found number 2.5", 3, 28);
  expect_error(c, "expected Number (a reference to a node), found integer 4", 4, 17);
  expect_error(c, "expected input file path (string), found a reference to 'a' (TestNum)", 5, 21);
  expect_error(c, "found string \"x\" in the list", 6, 32);
  expect_error(c, "expected list of strings, found integer 2 in the list", 7, 27);
  expect_error(c, "expected list of strings, found string \"axe\"", 8, 27);
}

TEST(Checker, WrongUpstreamTypeAndPorts) {
  auto c = check(
      "format = 1\n"
      "n = TestNum()\n"
      "s = TestSplit(x = n)\n"
      "a = TestAdd(a = s)\n"
      "b = TestAdd(a = s.hafl)\n"
      "c = TestAdd(a = nn)\n");
  expect_error(c, "'s' has several outputs", 4, 17, "s.half, s.twice");
  expect_error(c, "has no output 'hafl'", 5, 17, "did you mean 'half'?");
  expect_error(c, "unknown name 'nn'", 6, 17, "did you mean 'n'?");
}

TEST(Checker, CycleIsReportedWithItsPath) {
  auto c = check(
      "format = 1\n"
      "a = TestAdd(a = c)\n"
      "b = TestAdd(a = a)\n"
      "c = TestAdd(a = b)\n");
  EXPECT_FALSE(c.graph);
  ASSERT_EQ(c.diags.items().size(), 1u) << c.diags.format();
  const auto& d = c.diags.items()[0];
  EXPECT_NE(d.message.find("cycle: "), std::string::npos);
  // Whichever node the walk starts at, the path is closed and follows the data flow.
  const std::string path = d.message.substr(d.message.find("cycle: ") + 7);
  EXPECT_TRUE(path == "a -> b -> c -> a" || path == "b -> c -> a -> b" || path == "c -> a -> b -> c") << path;
}

TEST(Checker, MissingRequiredInputAndParameter) {
  auto c = check("format = 1\na = TestAdd(scale = 2)\nTestWrite(x = a)\n");
  expect_error(c, "missing required input 'a' (Number)", 2, 5);
  expect_error(c, "missing required parameter 'path'", 3, 1);
}

TEST(Checker, ValueOutOfRangeAndBadChoice) {
  auto c = check("format = 1\nn = TestNum()\na = TestAdd(a = n, scale = 1000, count = 0, mode = \"summ\", divisions = [5, 100])\n");
  expect_error(c, "value 1000 is out of range [0, 100]", 3, 28);
  expect_error(c, "value 0 is out of range [1, 10]", 3, 42);
  expect_error(c, "did you mean 'sum'?", 3, 52);
  expect_error(c, "value 100 is out of range [1, 64]", 3, 72);
}

TEST(Checker, AGraphInTheCurrentFolderGetsAbsolutePathsToo) {
  // `scaffold run g.graph` from the graph's own folder: its folder part is empty.
  Diagnostics d;
  auto g = check_graph(parse_graph(SourceFile{"g.graph", "format = 1\nTestWrite(x = n, path = \"out/x.txt\")\nn = TestNum()\n"}, d), {}, d);
  ASSERT_TRUE(g) << d.format();
  EXPECT_EQ(g->nodes[g->sinks[0]].params.at("path").text, (std::filesystem::current_path() / "out/x.txt").string());
}

TEST(Checker, APathBeginningWithATildeIsInTheHomeFolder) {
  // As a shell reads a path typed there: "~/chars/x.txt" had been a folder named "~" beside the
  // graph, and the file "not there".
  const char* home = std::getenv("HOME");
  ASSERT_TRUE(home && *home);
  auto c = check("format = 1\nTestWrite(x = n, path = \"~/out/x.txt\")\nn = TestNum()\n");
  ASSERT_TRUE(c.graph) << c.diags.format();
  EXPECT_EQ(c.graph->nodes[c.graph->sinks[0]].params.at("path").text, (std::filesystem::path(home) / "out/x.txt").lexically_normal().string());
  // --set too: a shell leaves the ~ of `--set w.path=~/x` as it is.
  auto s = check("format = 1\nw = TestWrite(x = n, path = \"out/x.txt\")\nn = TestNum()\n", {"w.path=\"~/y.txt\""});
  ASSERT_TRUE(s.graph) << s.diags.format();
  EXPECT_EQ(s.graph->nodes[s.graph->find("w")].params.at("path").text, (std::filesystem::path(home) / "y.txt").lexically_normal().string());
  // Another user's home (~name) is not looked up: said, not taken for a folder beside the graph.
  auto other = check("format = 1\nTestWrite(x = n, path = \"~alice/x.txt\")\nn = TestNum()\n");
  expect_error(other, "a path may begin with ~/ (your home folder), but not with ~name", 2, 25);
}

TEST(Checker, APathNamesEnvironmentVariablesAsAShellReadsThem) {
  // A studio's project roots: `$PROJECT/assets/hero.fbx` had been a folder named "$PROJECT"
  // beside the graph, and the file "not there". ${NAME} too, and a $ before anything but a name
  // stays a $.
  ::setenv("SCAFFOLD_TEST_ROOT", "/studio/show", 1);
  ::setenv("SCAFFOLD_TEST_EMPTY", "", 1);
  ::unsetenv("SCAFFOLD_TEST_UNSET");
  auto c = check("format = 1\nTestWrite(x = n, path = \"$SCAFFOLD_TEST_ROOT/out/${SCAFFOLD_TEST_ROOT}_x$.txt\")\nn = TestNum()\n");
  ASSERT_TRUE(c.graph) << c.diags.format();
  EXPECT_EQ(c.graph->nodes[c.graph->sinks[0]].params.at("path").text, "/studio/show/out/studio/show_x$.txt");
  // $$ is a $ itself, and `scaffold show` writes a $ of a path so, so that its output reads back
  // as the same graph.
  auto dollar = check("format = 1\nTestWrite(x = n, path = \"/a/$$SCAFFOLD_TEST_ROOT.txt\")\nn = TestNum()\n");
  ASSERT_TRUE(dollar.graph) << dollar.diags.format();
  EXPECT_EQ(dollar.graph->nodes[dollar.graph->sinks[0]].params.at("path").text, "/a/$SCAFFOLD_TEST_ROOT.txt");
  const std::string shown = show_graph(*dollar.graph);
  EXPECT_NE(shown.find("path = \"/a/$$SCAFFOLD_TEST_ROOT.txt\""), std::string::npos) << shown;
  // Relative once expanded: against the graph's folder, as any relative path.
  ::setenv("SCAFFOLD_TEST_ROOT", "shots/010", 1);
  auto relative = check("format = 1\nw = TestWrite(x = n, path = \"x.txt\")\nn = TestNum()\n", {"w.path=${SCAFFOLD_TEST_ROOT}/y.txt"});
  ASSERT_TRUE(relative.graph) << relative.diags.format();
  EXPECT_EQ(relative.graph->nodes[relative.graph->find("w")].params.at("path").text,
            (std::filesystem::current_path() / "dir/shots/010/y.txt").lexically_normal().string());
  // One not set, or set to nothing, is an error at the path, naming it: not a folder "$NAME".
  auto unset = check("format = 1\nTestWrite(x = n, path = \"$SCAFFOLD_TEST_UNSET/x.txt\")\nn = TestNum()\n");
  expect_error(unset, "'$SCAFFOLD_TEST_UNSET/x.txt' names the environment variable $SCAFFOLD_TEST_UNSET, which is not set", 2, 25);
  auto empty = check("format = 1\nTestWrite(x = n, path = \"${SCAFFOLD_TEST_EMPTY}/x.txt\")\nn = TestNum()\n");
  expect_error(empty, "names the environment variable $SCAFFOLD_TEST_EMPTY, which is not set", 2, 25);
  ::unsetenv("SCAFFOLD_TEST_ROOT");
  ::unsetenv("SCAFFOLD_TEST_EMPTY");
}

TEST(Checker, ASetPathOnlyInTheCurrentFolderIsSaidToBe) {
  // A shell loop over sketches/*.svg gives --set paths from the current folder, where the graph
  // takes them from its own: said at the --set, with the whole path to give, not left to fail at
  // the node with "no such file".
  test::TempDir dir;
  dir.write("graphs/g.graph", "");
  dir.write("sketches/heavy.svg", "<svg/>");
  dir.write("graphs/here.txt", "beside the graph");
  const fs::path was = fs::current_path();
  fs::current_path(dir.path());
  Diagnostics d;
  std::vector<Override> overrides;
  for (const char* set : {"r.path=sketches/heavy.svg", "beside.path=here.txt", "gone.path=nowhere.txt"})
    if (auto o = parse_override(set, d)) overrides.push_back(*o);
  const std::string text = "format = 1\nr = TestRead(path = \"x.txt\")\nbeside = TestRead(path = \"y.txt\")\ngone = TestRead(path = \"z.txt\")\n"
                           "TestWrite(x = r, path = \"o1.txt\")\nTestWrite(x = beside, path = \"o2.txt\")\nTestWrite(x = gone, path = \"o3.txt\")\n";
  auto g = check_graph(parse_graph(SourceFile{dir.file("graphs/g.graph"), text}, d), overrides, d);
  fs::current_path(was);
  EXPECT_FALSE(g);
  const std::string all = d.format();
  EXPECT_NE(all.find("--set:1:8: error: TestRead 'r': parameter 'path': 'sketches/heavy.svg' is taken from the graph's folder, as a path "
                     "in the graph is, and there is no " + dir.file("graphs/sketches/heavy.svg") +
                     "; the file is in the current folder: give its whole path, " + dir.file("sketches/heavy.svg")),
            std::string::npos)
      << all;
  // One beside the graph, or nowhere at all, is as it was: no word at the check.
  EXPECT_EQ(d.items().size(), 1u) << all;
}

TEST(Checker, AGraphTooDeepToEvaluateIsRefusedAtTheNodeThatPassesTheDepth) {
  // A chain of 30,000 nodes, each using the one before, overflowed the stack when it ran.
  auto chain = [](int n) {
    std::string text = "format = 1\nn0 = TestNum()\n";
    for (int i = 1; i < n; ++i) text += "n" + std::to_string(i) + " = TestAdd(a = n" + std::to_string(i - 1) + ")\n";
    return text + "TestWrite(x = n" + std::to_string(n - 1) + ", path = \"out/x.txt\")\n";
  };
  auto deep = check(chain(30000));
  EXPECT_FALSE(deep.graph);
  expect_error(deep, "TestAdd 'n4096': the graph is more than 4096 nodes deep here (each using the one before)", 4098, 1,
               "split it into graphs that hand files on");
  EXPECT_EQ(deep.diags.items().size(), 1u);
  auto ok = check(chain(4095));  // and the sink after it: 4096 deep
  EXPECT_TRUE(ok.graph) << ok.diags.format().substr(0, 300);
}

TEST(Checker, TwoNodesWritingOneFileAreRefused) {
  // However the path is spelled; the second writer is pointed at, the first named.
  auto c = check("format = 1\nn = TestNum()\nTestWrite(x = n, path = \"out/x.txt\")\nTestWrite(x = n, path = \"out/../out/./x.txt\")\n");
  EXPECT_FALSE(c.graph);
  expect_error(c, "is also written by 'TestWrite@3' (line 3)", 4, 25, "each output file is written by one node");
  // A --set that makes two paths one is refused the same way, pointing into the --set.
  auto o = check("format = 1\nn = TestNum()\nTestWrite(x = n, path = \"out/x.txt\")\nw = TestWrite(x = n, path = \"out/y.txt\")\n",
                 {"w.path=out/x.txt"});
  EXPECT_FALSE(o.graph);
  EXPECT_NE(o.diags.format().find("--set:1:8: error: TestWrite 'w': "), std::string::npos) << o.diags.format();
}

TEST(Checker, ANodeWritingAFileTheGraphReadsIsRefused) {
  // A SaveMesh given its LoadMesh's path would write over the mesh it reads.
  auto c = check("format = 1\nr = TestRead(path = \"in.txt\")\nTestWrite(x = r, path = \"./in.txt\")\n");
  EXPECT_FALSE(c.graph);
  expect_error(c, "in.txt is read by 'r' (line 2)", 3, 25, "does not write over the files it reads");
  // Nor through a symbolic link, which a write now goes through (out/in.txt linked to the input),
  // nor two writers of one file by a link: each named as written, with the other's path.
  test::TempDir dir;
  dir.write("in.txt", "the only copy");
  std::filesystem::create_directories(dir.file("out"));
  std::filesystem::create_symlink("../in.txt", dir.file("out/in.txt"));
  std::filesystem::create_symlink(dir.file("out/y.txt"), dir.file("out/alias.txt"));
  auto linked = check("format = 1\nr = TestRead(path = \"" + dir.file("in.txt") + "\")\nTestWrite(x = r, path = \"" + dir.file("out/in.txt") +
                      "\")\nTestWrite(x = r, path = \"" + dir.file("out/y.txt") + "\")\nTestWrite(x = r, path = \"" + dir.file("out/alias.txt") + "\")\n");
  EXPECT_FALSE(linked.graph);
  expect_error(linked, dir.file("out/in.txt") + " is read by 'r' (line 2) as " + dir.file("in.txt"), 3, 25);
  expect_error(linked, dir.file("out/alias.txt") + " is also written by 'TestWrite@4' (line 4) as " + dir.file("out/y.txt"), 5, 25);
}

TEST(Checker, ANamedNodeNothingUsesIsWarnedAbout) {
  // It never runs (not a sink, no consumer): a warning, not an error; the graph still checks.
  auto c = check("format = 1\nn = TestNum()\nleft = TestNum(value = 3)\nTestWrite(x = n, path = \"out/x.txt\")\n");
  ASSERT_TRUE(c.graph) << c.diags.format();
  ASSERT_EQ(c.diags.items().size(), 1u) << c.diags.format();
  const Diagnostic& d = c.diags.items()[0];
  EXPECT_EQ(d.severity, Diagnostic::Severity::Warning);
  EXPECT_EQ(d.loc.line, 3);
  EXPECT_NE(d.message.find("TestNum 'left': nothing uses it, so it does not run"), std::string::npos) << d.format();
  EXPECT_NE(d.hint.find("scaffold run dir/g.graph left"), std::string::npos) << d.format();
}

TEST(Checker, ANodeRunByNameIsNotCalledUnused) {
  // `scaffold run g.graph left` runs it: the warning's own advice must silence it.
  const std::string text = "format = 1\nn = TestNum()\nleft = TestNum(value = 3)\nTestWrite(x = n, path = \"out/x.txt\")\n";
  auto c = check(text, {}, {"left"});
  ASSERT_TRUE(c.graph) << c.diags.format();
  EXPECT_TRUE(c.diags.items().empty()) << c.diags.format();
  // Another target leaves it unused.
  EXPECT_EQ(check(text, {}, {"n"}).diags.items().size(), 1u);
}

TEST(Checker, AnOutputPathInAFormatTheNodeDoesNotWriteIsRefusedBeforeAnythingRuns) {
  // Not after an hour of upstream work: the extension is checked with the graph.
  auto c = check("format = 1\nn = TestNum()\nTestWrite(x = n, path = \"out/x.TXT\")\nTestWrite(x = n, path = \"out/x.csv\")\n"
                 "w = TestWrite(x = n, path = \"out/y.txt\")\n",
                 {"w.path=out/noext"});
  EXPECT_FALSE(c.graph);
  expect_error(c, "'.csv' is not a format it writes; use .txt", 4, 25);
  EXPECT_NE(c.diags.format().find("--set:1:8: error: TestWrite 'w': parameter 'path': the path has no extension; use .txt"), std::string::npos)
      << c.diags.format();
  EXPECT_EQ(c.diags.format().find("x.TXT"), std::string::npos) << "the extension's case does not matter";
}

TEST(Checker, DuplicateNameNamesTheFirstDefinition) {
  auto c = check("format = 1\nn = TestNum()\n\nn = TestNum(value = 2)\n");
  expect_error(c, "duplicate name 'n'", 4, 1, "first defined on line 2");
}

TEST(Checker, ArgumentGivenTwice) {
  auto c = check("format = 1\nn = TestNum(value = 1, value = 2)\n");
  expect_error(c, "argument 'value' is given twice", 2, 24);
}

TEST(Checker, VersionLine) {
  auto missing = check("n = TestNum()\n");
  expect_error(missing, "must start with the version line", 1, 1);
  auto future = check("format = 2\nn = TestNum()\n");
  expect_error(future, "unsupported graph format 2", 1, 10, "reads format 1");
}

TEST(Checker, EveryProblemIsReportedAtOnce) {
  auto c = check("format = 1\na = TestNun()\nb = TestNum(valeu = 1)\nc = TestAdd(a = zz)\n");
  EXPECT_EQ(c.diags.items().size(), 3u) << c.diags.format();
}

TEST(Checker, OverridesReplaceParametersAndAreChecked) {
  auto ok = check("format = 1\nn = TestNum(value = 1)\n", {"n.value=7"});
  ASSERT_TRUE(ok.graph) << ok.diags.format();
  EXPECT_EQ(ok.graph->nodes[0].params.at("value").number, 7);
  auto bad = check("format = 1\nn = TestNum(value = 1)\n", {"m.value=7", "n.value=\"x\""});
  EXPECT_FALSE(bad.graph);
  bool named = false, typed = false;
  for (const auto& d : bad.diags.items()) {
    named |= d.file == "--set" && d.message.find("no node 'm'") != std::string::npos && d.hint.find("'n'") != std::string::npos;
    typed |= d.file == "--set" && d.message.find("expected number, found string") != std::string::npos;
  }
  EXPECT_TRUE(named && typed) << bad.diags.format();
  // A list given as a shell passes it (`--set s.divisions=1,2`) is shown how to write it.
  auto bare = check("format = 1\ns = TestAdd(a = n)\nn = TestNum()\n", {"s.divisions=1,2"});
  EXPECT_FALSE(bare.graph);
  EXPECT_NE(bare.diags.format().find("expected list of numbers, found string \"1,2\"; write a list in brackets: [1,2]"), std::string::npos)
      << bare.diags.format();
}

TEST(Checker, AnOverrideNamesABareSinkByTypeAndLine) {
  const std::string text = "format = 1\nn = TestNum(value = 1)\nTestWrite(x = n, path = \"a.txt\")\n";
  auto ok = check(text, {"TestWrite@3.path=b.txt"});
  ASSERT_TRUE(ok.graph) << ok.diags.format();
  const std::string path = ok.graph->nodes[ok.graph->find("TestWrite@3")].params.at("path").text;
  EXPECT_EQ(path.substr(path.size() - 6), "/b.txt");
  // A label with the wrong line is refused, pointing at the right one.
  auto off = check(text, {"TestWrite@4.path=b.txt"});
  EXPECT_FALSE(off.graph);
  ASSERT_EQ(off.diags.items().size(), 1u) << off.diags.format();
  EXPECT_EQ(off.diags.items()[0].hint, "did you mean 'TestWrite@3'?");
}

}  // namespace
}  // namespace scaffold::graph
