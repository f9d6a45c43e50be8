// scaffold — tests. SPDX-License-Identifier: MIT
// The disk cache: hits, misses and invalidation; corrupt, truncated and foreign entries are
// dropped and recomputed, never trusted; eviction of the least recently used.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "eval_fixture.h"
#include "graph/cache.h"

namespace scaffold::test {
namespace {
namespace fs = std::filesystem;

class CacheTest : public GraphFixture {
 protected:
  void SetUp() override {
    GraphFixture::SetUp();
    dir.write("input.txt", "hello");
    write_graph(
        "format = 1\n"
        "n = TestNum(value = 2)\n"
        "r = TestRead(path = \"input.txt\")\n"
        "s = TestAdd(a = n, b = r)\n"
        "TestWrite(x = s, path = \"out.txt\")\n");
  }
  std::vector<fs::path> entries() {
    std::vector<fs::path> v;
    for (auto& e : fs::recursive_directory_iterator(dir.file("cache")))
      if (e.is_regular_file() && e.path().parent_path().parent_path().filename() == "entries") v.push_back(e.path());
    return v;
  }
  // The entry of one node, found by its key.
  fs::path entry_of(const GraphRun& r, const std::string& node) {
    const std::string key = r.result.keys.at(node);
    for (const auto& e : entries())
      if (e.filename() == key) return e;
    throw std::runtime_error("no entry for " + node);
  }
};

TEST_F(CacheTest, SecondRunIsAllHitsAndComputesNothing) {
  auto first = run();
  ASSERT_TRUE(first.result.ok) << first.log;
  EXPECT_EQ(read(dir.file("out.txt")), "7.000000\n");
  reset_computed();
  auto second = run();
  ASSERT_TRUE(second.result.ok) << second.log;
  for (const char* t : {"TestNum", "TestRead", "TestAdd", "TestWrite"}) EXPECT_EQ(computed(t), 0) << t;
  EXPECT_EQ(second.report("s").status, graph::NodeReport::Status::Cached);
  EXPECT_NE(second.log.find("s: cached"), std::string::npos) << second.log;
}

TEST_F(CacheTest, ChangedParameterRecomputesItsNodeAndDownstreamOnly) {
  run();
  reset_computed();
  auto r = run({}, 1, true, {"n.value=3"});
  ASSERT_TRUE(r.result.ok) << r.log;
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_EQ(computed("TestAdd"), 1);
  EXPECT_EQ(computed("TestRead"), 0);  // unrelated branch: loaded from the cache
  EXPECT_EQ(read(dir.file("out.txt")), "8.000000\n");
  EXPECT_NE(r.log.find("n: param value changed (2.0 -> 3.0)"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("s: input a changed"), std::string::npos) << r.log;
}

TEST_F(CacheTest, ChangedFileContentRecomputes) {
  run();
  reset_computed();
  dir.write("input.txt", "hello world");
  auto r = run();
  EXPECT_EQ(computed("TestRead"), 1);
  EXPECT_EQ(read(dir.file("out.txt")), "13.000000\n");
  EXPECT_NE(r.log.find("r: file path content changed"), std::string::npos) << r.log;
}

TEST_F(CacheTest, TouchedButUnchangedFileIsAHit) {
  run();
  reset_computed();
  const auto p = dir.file("input.txt");
  fs::last_write_time(p, fs::last_write_time(p) + std::chrono::hours(1));
  auto r = run();
  EXPECT_EQ(computed("TestRead"), 0) << r.log;
  EXPECT_EQ(r.report("r").status, graph::NodeReport::Status::Cached);
}

TEST_F(CacheTest, SameSizeContentChangeIsSeenThroughTheFastPath) {
  const auto p = dir.file("input.txt");
  fs::last_write_time(p, fs::file_time_type::clock::now() - std::chrono::hours(1));  // old enough to be indexed
  run();
  dir.write("input.txt", "HELLO");  // same size, new mtime
  reset_computed();
  run();
  EXPECT_EQ(computed("TestRead"), 1);
}

// `scaffold run --watch` runs a graph again and again in one process, on one cache.
TEST_F(CacheTest, ValuesKeptBetweenRunsComeFromMemoryAndGoWhenARunDoesNotUseThem) {
  graph::Cache cache(dir.file("cache"), uint64_t(1) << 30);
  cache.keep_values_between_runs();
  graph::Diagnostics d;
  auto set = [&](const std::string& s) { return std::vector<graph::Override>{*graph::parse_override(s, d)}; };
  auto drop_disk_entries = [&] {
    for (const auto& e : entries()) fs::remove(e);
  };
  cache.next_run();
  ASSERT_TRUE(run_on(cache).result.ok);
  // Without its disk entry, the file's value is taken from memory: only what changed computes.
  drop_disk_entries();
  cache.next_run();
  reset_computed();
  auto second = run_on(cache, set("n.value=3"));
  ASSERT_TRUE(second.result.ok) << second.log;
  EXPECT_EQ(computed("TestRead"), 0) << second.log;
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_EQ(read(dir.file("out.txt")), "8.000000\n");
  // The run with value 3 did not use value 2's result: it is let go, and computed again.
  drop_disk_entries();
  cache.next_run();
  reset_computed();
  auto third = run_on(cache, set("n.value=2"));
  ASSERT_TRUE(third.result.ok) << third.log;
  EXPECT_EQ(computed("TestNum"), 1) << third.log;
  EXPECT_EQ(computed("TestRead"), 0) << third.log;
  // A file changed between runs is hashed again: the cache forgets its hashes at each run.
  dir.write("input.txt", "hello world");
  cache.next_run();
  reset_computed();
  auto fourth = run_on(cache, set("n.value=2"));
  EXPECT_EQ(computed("TestRead"), 1) << fourth.log;
  EXPECT_EQ(read(dir.file("out.txt")), "13.000000\n");
}

TEST_F(CacheTest, ACacheThatCannotBeWrittenIsSaidOnceAndTheRunGoesOn) {
  dir.write("cache", "a file where the cache folder should be");
  auto r = run();
  ASSERT_TRUE(r.result.ok) << r.log;
  EXPECT_EQ(read(dir.file("out.txt")), "7.000000\n");
  EXPECT_NE(r.result.cache_problem.find("cannot write"), std::string::npos) << r.result.cache_problem;
  EXPECT_NE(r.log.find("scaffold: warning: 4 results not cached, so the next run computes them again: "), std::string::npos) << r.log;
  reset_computed();
  run();
  EXPECT_EQ(computed("TestAdd"), 1);
}

TEST_F(CacheTest, CorruptEntryIsDroppedAndRecomputed) {
  auto first = run();
  const fs::path e = entry_of(first, "s");
  {  // flip a byte in the payload, past the header
    std::fstream f(e, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-3, std::ios::end);
    f.put('\x7f');
  }
  reset_computed();
  // Ask for `s` through a node that needs its value: it must be loaded, found bad, recomputed.
  write_graph(read(graph_path()) + "t = TestAdd(a = s)\n");
  auto r = run({"t"});
  ASSERT_TRUE(r.result.ok) << r.log;
  EXPECT_EQ(computed("TestAdd"), 2);  // s (recomputed) and t
  EXPECT_NE(r.log.find("s: cache entry dropped: checksum mismatch"), std::string::npos) << r.log;
  EXPECT_DOUBLE_EQ(r.number("t"), 7);
  // And the replacement entry is sound.
  reset_computed();
  run({"t"});
  EXPECT_EQ(computed("TestAdd"), 0);
}

TEST_F(CacheTest, CachedSinkNeedsNothingUpstream) {
  auto first = run();
  // Even with an upstream entry gone, a cached sink whose output is intact is done: pull
  // evaluation loads and computes nothing.
  fs::remove(entry_of(first, "n"));
  reset_computed();
  auto r = run();
  EXPECT_EQ(computed("TestNum"), 0);
  EXPECT_EQ(computed("TestWrite"), 0);
}

TEST_F(CacheTest, TruncatedEntryIsDroppedAtProbe) {
  auto first = run();
  const fs::path e = entry_of(first, "n");
  fs::resize_file(e, fs::file_size(e) - 5);
  reset_computed();
  auto r = run({"n"});
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_NE(r.log.find("n: cache entry dropped: truncated"), std::string::npos) << r.log;
}

TEST_F(CacheTest, ForeignVersionEntryIsDropped) {
  auto first = run();
  const fs::path e = entry_of(first, "n");
  {
    std::fstream f(e, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);
    const uint32_t v = 99;
    f.write(reinterpret_cast<const char*>(&v), 4);
  }
  reset_computed();
  auto r = run({"n"});
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_NE(r.log.find("written by cache version 99"), std::string::npos) << r.log;
}

TEST_F(CacheTest, PreimageMismatchIsNeverTrusted) {
  // An entry whose file name is the key but whose preimage is another node's: a collision.
  auto first = run();
  const fs::path n = entry_of(first, "n"), r = entry_of(first, "r");
  fs::copy_file(r, n, fs::copy_options::overwrite_existing);
  reset_computed();
  auto again = run({"n"});
  EXPECT_EQ(computed("TestNum"), 1);
  EXPECT_NE(again.log.find("preimage differs"), std::string::npos) << again.log;
}

TEST_F(CacheTest, FailedNodesAreNotCached) {
  write_graph("format = 1\nn = TestNum()\nf = TestFail(x = n)\n");
  run({"f"});
  run({"f"});
  EXPECT_EQ(computed("TestFail"), 2);
}

TEST_F(CacheTest, NoCacheMeansMemoryOnly) {
  run({}, 1, false);
  EXPECT_FALSE(fs::exists(dir.file("cache")));
  reset_computed();
  run({}, 1, false);
  EXPECT_EQ(computed("TestNum"), 1);
}

TEST_F(CacheTest, EvictsLeastRecentlyUsedPastTheLimit) {
  graph::Cache cache(dir.file("lru"), 3000);
  auto value = std::make_shared<Number>(1);
  std::vector<graph::CachedOutput> outs{{"out", value}};
  for (int i = 0; i < 10; ++i) {
    const std::string pre = "entry " + std::to_string(i) + std::string(300, 'x');
    cache.store(graph::hash_hex(pre), pre, outs, {});
    // Age each entry by its index so LRU order is well defined without sleeping.
    for (auto& e : fs::recursive_directory_iterator(dir.file("lru") + "/v1/entries"))
      if (e.path().filename() == graph::hash_hex(pre))
        fs::last_write_time(e.path(), fs::file_time_type::clock::now() - std::chrono::hours(100 - i));
  }
  const std::string pre0 = "entry 0" + std::string(300, 'x');
  const std::string pre9 = "entry 9" + std::string(300, 'x');
  cache.trim();
  EXPECT_LE(cache.stats().bytes, 3000u);
  EXPECT_FALSE(cache.probe(graph::hash_hex(pre0), pre0).hit);
  EXPECT_TRUE(cache.probe(graph::hash_hex(pre9), pre9).hit);
}

// A store killed part way (kill -9) leaves its temporary in the cache, which no entry's name
// reaches: the trim's walk removes it once its process is gone, the cache under its limit or not.
TEST_F(CacheTest, ATrimRemovesWhatAKilledStoreLeft) {
  graph::Cache cache(dir.file("killed"), 1 << 20);
  const std::string pre = "an entry";
  cache.store(graph::hash_hex(pre), pre, {{"out", std::make_shared<Number>(1)}}, {});
  const pid_t gone = ::fork();
  ASSERT_GE(gone, 0);
  if (gone == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(gone, nullptr, 0), gone);
  std::vector<std::string> left;
  for (const char* where : {"/v1/entries/00/", "/v1/explain/"}) {
    const std::string file = dir.file("killed") + where + "0123abcd.tmp." + std::to_string(gone) + ".0.5";
    fs::create_directories(fs::path(file).parent_path());
    std::ofstream(file) << "half an entry";
    fs::last_write_time(file, fs::file_time_type::clock::now() - std::chrono::minutes(5));
    left.push_back(file);
  }
  cache.trim();
  for (const auto& file : left) EXPECT_FALSE(fs::exists(file)) << file;
  EXPECT_TRUE(cache.probe(graph::hash_hex(pre), pre).hit);
}

TEST_F(CacheTest, ARunWalksTheCacheToTrimItAtMostOnceAMinuteUnlessItStoredMuch) {
  // The walk over every entry costs a stat each, so a run (trim_if_due) skips it where a process
  // sharing the cache walked it in the last minute, unless it has itself stored a twentieth of the
  // limit since: the cache may exceed its limit by what a minute of small runs stores, no more.
  const std::string folder = dir.file("gated");
  auto value = std::make_shared<Number>(1);
  std::vector<graph::CachedOutput> outs{{"out", value}};
  auto store = [&](graph::Cache& c, const std::string& name) {
    const std::string pre = name + std::string(300, 'x');
    c.store(graph::hash_hex(pre), pre, outs, {});
  };
  {
    graph::Cache big(folder, 1ull << 30);  // another process, with room to spare, which walks
    for (int i = 0; i < 10; ++i) store(big, "entry " + std::to_string(i));
    big.trim_if_due();
  }
  graph::Cache small(folder, 3000);
  const uint64_t all = small.stats().bytes;
  ASSERT_GT(all, 3000u);
  small.trim_if_due();  // walked a moment ago by the other, and nothing stored here: no walk
  EXPECT_EQ(small.stats().bytes, all);
  const fs::path stamp = fs::path(folder) / "v1" / "trimmed";
  ASSERT_TRUE(fs::exists(stamp));
  fs::last_write_time(stamp, fs::file_time_type::clock::now() - std::chrono::minutes(2));
  small.trim_if_due();  // a minute has gone: it walks
  EXPECT_LE(small.stats().bytes, 3000u);
  for (int i = 10; i < 20; ++i) store(small, "entry " + std::to_string(i));  // more than 150 bytes stored here
  EXPECT_GT(small.stats().bytes, 3000u);
  small.trim_if_due();  // just walked, but it stored much since: it walks
  EXPECT_LE(small.stats().bytes, 3000u);
}

}  // namespace
}  // namespace scaffold::test
