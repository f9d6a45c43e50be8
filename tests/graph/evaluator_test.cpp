// scaffold — tests. SPDX-License-Identifier: MIT
// Pull evaluation: only what is needed runs, independent nodes run in parallel, a failure stops
// its downstream only, and sinks leave unchanged outputs untouched.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "eval_fixture.h"

namespace scaffold::test {
void reset_rendezvous();
namespace {
namespace fs = std::filesystem;
using Status = graph::NodeReport::Status;

class EvaluatorTest : public GraphFixture {};

TEST_F(EvaluatorTest, EvaluatesOnlyWhatTheTargetNeeds) {
  write_graph(
      "format = 1\n"
      "a = TestNum(value = 1)\n"
      "b = TestNum(value = 2)\n"
      "s = TestSplit(x = b)\n"
      "TestWrite(x = a, path = \"a.txt\")\n");
  auto r = run({"s"});
  ASSERT_TRUE(r.result.ok) << r.log;
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_FALSE(fs::exists(dir.file("a.txt")));
  EXPECT_DOUBLE_EQ(r.number("s", "twice"), 4);
  EXPECT_DOUBLE_EQ(r.number("s", "half"), 1);
}

TEST_F(EvaluatorTest, DefaultTargetsAreTheSinks) {
  write_graph("format = 1\na = TestNum(value = 1)\nunused = TestNum(value = 5)\nTestWrite(x = a, path = \"a.txt\")\n");
  auto r = run();
  ASSERT_TRUE(r.result.ok) << r.log;
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_EQ(read(dir.file("a.txt")), "1.000000\n");
}

TEST_F(EvaluatorTest, IndependentNodesRunInParallel) {
  reset_rendezvous();
  write_graph(
      "format = 1\n"
      "n = TestNum()\n"
      "p = TestRendezvous(x = n)\n"
      "q = TestRendezvous(x = n)\n"
      "s = TestAdd(a = p, b = q)\n");
  auto r = run({"s"}, 2, false);
  ASSERT_TRUE(r.result.ok) << r.log;
  EXPECT_DOUBLE_EQ(r.number("s"), 2);  // both met their partner
}

TEST_F(EvaluatorTest, AFailureStopsItsDownstreamAndUnrelatedBranchesFinish) {
  write_graph(
      "format = 1\n"
      "n = TestNum()\n"
      "bad = TestFail(x = n, message = \"part 'head' has no vertices\")\n"
      "after = TestAdd(a = bad)\n"
      "TestWrite(x = after, path = \"after.txt\")\n"
      "TestWrite(x = n, path = \"ok.txt\")\n");
  auto r = run({}, 2);
  EXPECT_FALSE(r.result.ok);
  EXPECT_EQ(r.report("bad").status, Status::Failed);
  EXPECT_EQ(r.report("after").status, Status::Skipped);
  EXPECT_EQ(computed("TestAdd"), 0);
  EXPECT_TRUE(fs::exists(dir.file("ok.txt")));
  EXPECT_FALSE(fs::exists(dir.file("after.txt")));
  // The message names the node, its type and the graph line that defined it.
  EXPECT_NE(r.log.find("g.graph:3:1: error: TestFail 'bad' failed: part 'head' has no vertices"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("after: skipped: upstream 'bad' failed"), std::string::npos) << r.log;
}

TEST_F(EvaluatorTest, UnchangedSinkOutputKeepsItsMtime) {
  write_graph("format = 1\na = TestNum(value = 1)\nTestWrite(x = a, path = \"a.txt\")\n");
  run();
  const std::string out = dir.file("a.txt");
  fs::last_write_time(out, fs::last_write_time(out) - std::chrono::hours(1));
  const auto before = mtime_ns(out);
  // Another value that writes the same bytes: the sink runs, but the file is not replaced.
  reset_computed();
  run({}, 1, true, {"a.value=1.0000001"});  // prints the same "%f" bytes
  run({}, 1, false);
  EXPECT_GE(computed("TestWrite"), 1);
  EXPECT_EQ(mtime_ns(out), before);
}

TEST_F(EvaluatorTest, SinkRewritesAMissingOrAlteredOutput) {
  write_graph("format = 1\na = TestNum(value = 1)\nTestWrite(x = a, path = \"a.txt\")\n");
  run();
  fs::remove(dir.file("a.txt"));
  reset_computed();
  auto r = run();
  EXPECT_EQ(computed("TestWrite"), 1);
  EXPECT_EQ(read(dir.file("a.txt")), "1.000000\n");
  EXPECT_NE(r.log.find("is missing"), std::string::npos) << r.log;
  dir.write("a.txt", "edited by hand\n");
  r = run();
  EXPECT_EQ(read(dir.file("a.txt")), "1.000000\n");
  EXPECT_NE(r.log.find("was changed by someone else"), std::string::npos) << r.log;
}

// A sketch edited and put back: the sink's cached result is for these inputs, but its file holds
// the edit's. The log says what changed, not that someone else wrote the file.
TEST_F(EvaluatorTest, SinkBackToEarlierInputsSaysWhatChanged) {
  write_graph("format = 1\na = TestNum(value = 1)\nTestWrite(x = a, path = \"a.txt\")\n");
  run();
  write_graph("format = 1\na = TestNum(value = 2)\nTestWrite(x = a, path = \"a.txt\")\n");
  run();
  EXPECT_EQ(read(dir.file("a.txt")), "2.000000\n");
  write_graph("format = 1\na = TestNum(value = 1)\nTestWrite(x = a, path = \"a.txt\")\n");
  auto r = run();
  EXPECT_EQ(read(dir.file("a.txt")), "1.000000\n");
  EXPECT_EQ(r.log.find("someone else"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("input x changed (output "), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("a.txt holds the last run's result)"), std::string::npos) << r.log;
}

TEST_F(EvaluatorTest, ValuesAreSharedNotCopied) {
  write_graph("format = 1\nn = TestNum()\nw = TestWarn(x = n)\n");
  auto r = run({"w"}, 1, false);
  EXPECT_EQ(r.result.value("w").get(), r.result.value("n").get());
}

TEST_F(EvaluatorTest, WarningsAreReportedAndStrictFails) {
  write_graph("format = 1\nn = TestNum()\nw = TestWarn(x = n)\n");
  auto r = run({"w"});
  EXPECT_TRUE(r.result.ok);
  EXPECT_TRUE(r.result.warned);
  EXPECT_NE(r.log.find("g.graph:3:1: warning: TestWarn 'w': a degenerate thing"), std::string::npos) << r.log;
  // A cached node still reports its warnings, so --strict gives the same answer on a rerun.
  auto again = run({"w"});
  EXPECT_TRUE(again.result.warned);
  EXPECT_EQ(computed("TestWarn"), 1);
  // A node with many warnings shows its first 20 and how many more, not a screenful each.
  write_graph("format = 1\nn = TestNum()\nw = TestWarn(x = n, count = 1000)\n");
  auto many = run({"w"});
  EXPECT_TRUE(many.result.warned);
  EXPECT_NE(many.log.find("TestWarn 'w': degenerate thing 20\n"), std::string::npos) << many.log.substr(0, 300);
  EXPECT_EQ(many.log.find("degenerate thing 21"), std::string::npos);
  EXPECT_NE(many.log.find("g.graph:3:1: warning: TestWarn 'w': and 980 more warnings\n"), std::string::npos) << many.log.substr(0, 300);
}

TEST_F(EvaluatorTest, KeyIgnoresArgumentOrderButNotValues) {
  write_graph("format = 1\nn = TestNum()\ns = TestAdd(a = n, scale = 2, mode = \"max\")\n");
  auto a = run({"s"});
  write_graph("format = 1\nn = TestNum()\ns = TestAdd(mode = \"max\", scale = 2, a = n)\n");
  auto b = run({"s"});
  EXPECT_EQ(a.result.keys.at("s"), b.result.keys.at("s"));
  write_graph("format = 1\nn = TestNum()\ns = TestAdd(mode = \"max\", scale = 3, a = n)\n");
  auto c = run({"s"});
  EXPECT_NE(a.result.keys.at("s"), c.result.keys.at("s"));
}

TEST_F(GraphFixture, FilesANodeReadsBeyondItsParametersAreWatchedByTheCache) {
  // A list naming two files, one of them not there yet, and a sink writing the total: like a mesh
  // and the textures beside it. A file saved in the instant before a node reads it may have
  // changed after it was read, so it is trusted from the run after; `settle` waits that instant out.
  const auto settle = [] { std::this_thread::sleep_for(std::chrono::milliseconds(40)); };
  dir.write("list.txt", "a.txt\nb.txt\n");
  dir.write("a.txt", "xx");
  write_graph("format = 1\nn = TestList(path = \"list.txt\")\nout = TestWrite(x = n, path = \"out.txt\")\n");
  settle();
  EXPECT_EQ(run().result.ok, true);
  EXPECT_EQ(test::read(dir.file("out.txt")), "2.000000\n");
  // Nothing changed: all cached.
  GraphRun again = run();
  EXPECT_EQ(again.report("n").status, graph::NodeReport::Status::Cached) << again.log;
  EXPECT_EQ(again.report("out").status, graph::NodeReport::Status::Cached) << again.log;
  EXPECT_EQ(computed("TestList"), 1);
  // A file it read changes, appears, goes: it and what depends on it compute, and say why.
  dir.write("a.txt", "xxxx");
  GraphRun changed = run();
  EXPECT_NE(changed.report("n").reason.find(dir.file("a.txt") + " content changed"), std::string::npos) << changed.report("n").reason;
  EXPECT_EQ(changed.report("out").status, graph::NodeReport::Status::Computed);
  EXPECT_EQ(test::read(dir.file("out.txt")), "4.000000\n");
  EXPECT_EQ(run().report("n").status, graph::NodeReport::Status::Cached);
  dir.write("b.txt", "yyy");
  EXPECT_NE(run().report("n").reason.find(dir.file("b.txt") + " appeared"), std::string::npos);
  EXPECT_EQ(test::read(dir.file("out.txt")), "7.000000\n");
  std::filesystem::remove(dir.file("a.txt"));
  EXPECT_NE(run().report("n").reason.find(dir.file("a.txt") + " is gone"), std::string::npos);
  EXPECT_EQ(test::read(dir.file("out.txt")), "3.000000\n");
  EXPECT_EQ(computed("TestList"), 4);
  // A list never read before, whose file was saved as the run began: read again by the next run,
  // then cached.
  dir.write("list2.txt", "c.txt\n");
  dir.write("c.txt", "z");
  write_graph("format = 1\nn = TestList(path = \"list2.txt\")\nout = TestWrite(x = n, path = \"out.txt\")\n");
  run();
  EXPECT_EQ(run().report("n").status, graph::NodeReport::Status::Computed);
  EXPECT_EQ(run().report("n").status, graph::NodeReport::Status::Cached);
  // What `scaffold deps` and `--watch` are told.
  graph::Diagnostics d;
  auto g = graph::load_graph(graph_path(), {}, d);
  graph::Cache cache(dir.file("cache"), uint64_t(1) << 30);
  const graph::CachedFiles known = graph::files_known_from_cache(*g, cache);
  EXPECT_EQ(known.reads, (std::vector<std::string>{dir.file("c.txt")}));
  EXPECT_EQ(known.writes, (std::vector<std::string>{dir.file("out.txt")}));
}

}  // namespace
}  // namespace scaffold::test

namespace scaffold::test {
namespace {

TEST_F(GraphFixture, AMemoIsKeptAcrossRunsAndRedoneOnlyWhenWhatItReadsChanges) {
  write_graph("format = 1\nn = TestNum(value = 3)\nm = TestMemo(a = n, scale = 2, offset = 1)\n");
  EXPECT_EQ(run({"m"}).number("m"), 7);
  EXPECT_EQ(computed("TestMemo.product"), 1);
  // Another offset: the node reruns, the product comes from the cache, and --explain says so.
  write_graph("format = 1\nn = TestNum(value = 3)\nm = TestMemo(a = n, scale = 2, offset = 5)\n");
  const GraphRun second = run({"m"});
  EXPECT_EQ(second.number("m"), 11);
  EXPECT_EQ(computed("TestMemo"), 2);
  EXPECT_EQ(computed("TestMemo.product"), 1);
  EXPECT_NE(second.report("m").reason.find("product cached"), std::string::npos) << second.report("m").reason;
  // What it reads changes (the scale, then the input): computed again.
  write_graph("format = 1\nn = TestNum(value = 3)\nm = TestMemo(a = n, scale = 4, offset = 5)\n");
  EXPECT_EQ(run({"m"}).number("m"), 17);
  EXPECT_EQ(computed("TestMemo.product"), 2);
  write_graph("format = 1\nn = TestNum(value = 1)\nm = TestMemo(a = n, scale = 4, offset = 5)\n");
  EXPECT_EQ(run({"m"}).number("m"), 9);
  EXPECT_EQ(computed("TestMemo.product"), 3);
}

}  // namespace
}  // namespace scaffold::test
