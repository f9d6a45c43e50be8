// scaffold — tests. SPDX-License-Identifier: MIT
// A graph in a temporary folder with its own disk cache, run in-process.
#pragma once

#include <gtest/gtest.h>

#include <sstream>

#include "graph/evaluator.h"
#include "test_util.h"

namespace scaffold::test {

struct GraphRun {
  graph::RunResult result;
  std::string log;
  const graph::NodeReport& report(const std::string& name) const {
    const graph::NodeReport* r = result.report(name);
    if (!r) throw std::runtime_error("no report for " + name);
    return *r;
  }
  double number(const std::string& node, const std::string& port = "") const {
    auto v = std::dynamic_pointer_cast<const Number>(result.value(node, port));
    if (!v) throw std::runtime_error("no number for " + node);
    return v->v;
  }
};

class GraphFixture : public ::testing::Test {
 protected:
  TempDir dir;
  std::string graph_path() const { return dir.file("g.graph"); }
  void write_graph(const std::string& text) { dir.write("g.graph", text); }

  GraphRun run(const std::vector<std::string>& targets = {}, int jobs = 1, bool disk = true,
               const std::vector<std::string>& sets = {}) {
    graph::Diagnostics d;
    std::vector<graph::Override> overrides;
    for (const auto& s : sets)
      if (auto o = graph::parse_override(s, d)) overrides.push_back(*o);
    graph::Cache cache(disk ? dir.file("cache") : "", uint64_t(1) << 30);
    return run_on(cache, overrides, targets, jobs);
  }
  // A run on a cache the test keeps (several runs of one process, as `scaffold run --watch`).
  GraphRun run_on(graph::Cache& cache, const std::vector<graph::Override>& overrides = {}, const std::vector<std::string>& targets = {},
                  int jobs = 1) {
    graph::Diagnostics d;
    auto g = graph::load_graph(graph_path(), overrides, d);
    if (!g) throw std::runtime_error(d.format());
    std::ostringstream log;
    graph::RunOptions opt;
    opt.jobs = jobs;
    opt.targets = targets;
    opt.explain = true;
    opt.log = &log;
    GraphRun r{graph::run_graph(*g, cache, opt), ""};
    r.log = log.str();
    return r;
  }
  void SetUp() override { reset_computed(); }
};

}  // namespace scaffold::test
