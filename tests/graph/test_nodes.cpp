// scaffold — tests. SPDX-License-Identifier: MIT
// Node types that exist only in the test binary, to exercise the engine without geometry.
#include <chrono>
#include <filesystem>
#include <sstream>
#include <condition_variable>
#include <mutex>

#include "graph/atomic_file.h"
#include "graph/schema.h"
#include "test_util.h"

namespace scaffold::test {
namespace {
using graph::NodeContext;
using graph::NodeSchema;
using graph::Range;

const NodeSchema& num_schema() {
  static const NodeSchema s = NodeSchema("TestNum", 1, "a constant")
                                  .number("value", 1.0, Range{-1e9, 1e9}, "the number")
                                  .output("out", "Number", "the number")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestNum");
                                    ctx.set_output("out", std::make_shared<Number>(ctx.number("value")));
                                  });
  return s;
}
const NodeSchema& add_schema() {
  static const NodeSchema s = NodeSchema("TestAdd", 1, "a + b, scaled")
                                  .input("a", "Number", "first")
                                  .optional_input("b", "Number", "second")
                                  .number("scale", 1.0, Range{0, 100}, "factor")
                                  .integer("count", 3, Range{1, 10}, "an integer")
                                  .choice("mode", "sum", {"sum", "max"}, "how")
                                  .number_list("divisions", {5, 5, 2}, Range{1, 64}, "a list")
                                  .string_list("tags", {}, "a list of strings")
                                  .output("out", "Number", "the result")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestAdd");
                                    double a = ctx.input<Number>("a")->v;
                                    double b = ctx.has_input("b") ? ctx.input<Number>("b")->v : 0;
                                    double r = ctx.string("mode") == "sum" ? a + b : std::max(a, b);
                                    ctx.set_output("out", std::make_shared<Number>(r * ctx.number("scale")));
                                  });
  return s;
}
const NodeSchema& split_schema() {
  static const NodeSchema s = NodeSchema("TestSplit", 1, "two outputs")
                                  .input("x", "Number", "in")
                                  .output("half", "Number", "x / 2")
                                  .output("twice", "Number", "x * 2")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestSplit");
                                    const double x = ctx.input<Number>("x")->v;
                                    ctx.set_output("half", std::make_shared<Number>(x / 2));
                                    ctx.set_output("twice", std::make_shared<Number>(x * 2));
                                  });
  return s;
}
const NodeSchema& read_schema() {
  static const NodeSchema s = NodeSchema("TestRead", 1, "a file's length")
                                  .input_file("path", "a file")
                                  .output("out", "Number", "its size in bytes")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestRead");
                                    ctx.set_output("out", std::make_shared<Number>(graph::read_file(ctx.input_file("path")).size()));
                                  });
  return s;
}
const NodeSchema& write_schema() {
  static const NodeSchema s = NodeSchema("TestWrite", 1, "writes a number as text")
                                  .input("x", "Number", "the number")
                                  .output_file("path", "where", {".txt"})
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestWrite");
                                    ctx.write_output("path", std::to_string(ctx.input<Number>("x")->v) + "\n");
                                  });
  return s;
}
const NodeSchema& fail_schema() {
  static const NodeSchema s = NodeSchema("TestFail", 1, "always fails")
                                  .input("x", "Number", "ignored")
                                  .string("message", "boom", "the error")
                                  .output("out", "Number", "never")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestFail");
                                    throw graph::NodeError(ctx.string("message"));
                                  });
  return s;
}
const NodeSchema& warn_schema() {
  static const NodeSchema s = NodeSchema("TestWarn", 1, "passes x through with a warning")
                                  .input("x", "Number", "in")
                                  .integer("count", 1, Range{1, 1000}, "how many warnings")
                                  .output("out", "Number", "x")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestWarn");
                                    ctx.warn("a degenerate thing");
                                    for (long long k = 2; k <= ctx.integer("count"); ++k) ctx.warn("degenerate thing " + std::to_string(k));
                                    ctx.set_output("out", ctx.input<Number>("x"));
                                  });
  return s;
}

// Two of these meet at a rendezvous: they can only both finish if they run at the same time.
std::mutex rv_mu;
std::condition_variable rv_cv;
int rv_arrived = 0;
const NodeSchema& rendezvous_schema() {
  static const NodeSchema s = NodeSchema("TestRendezvous", 1, "waits for a partner node running in parallel")
                                  .input("x", "Number", "in")
                                  .output("out", "Number", "1 if the partner came, 0 if not")
                                  .compute([](NodeContext& ctx) {
                                    std::unique_lock lock(rv_mu);
                                    ++rv_arrived;
                                    rv_cv.notify_all();
                                    const bool met = rv_cv.wait_for(lock, std::chrono::seconds(10), [] { return rv_arrived >= 2; });
                                    (void)ctx;
                                    ctx.set_output("out", std::make_shared<Number>(met ? 1 : 0));
                                  });
  return s;
}

// a * scale + offset, where "a * scale" is a memo that reads only `a` and `scale`: changing
// `offset` reruns the node but finds the memo cached.
const NodeSchema& memo_schema() {
  static const NodeSchema s = NodeSchema("TestMemo", 1, "a * scale + offset, the product memoised")
                                  .input("a", "Number", "the number")
                                  .number("scale", 2.0, Range{-1e9, 1e9}, "factor")
                                  .number("offset", 0.0, Range{-1e9, 1e9}, "added after")
                                  .output("out", "Number", "the result")
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestMemo");
                                    const auto product = ctx.memo<Number>("product", {"a"}, {"scale"}, [&] {
                                      count_computed("TestMemo.product");
                                      return std::make_shared<Number>(ctx.input<Number>("a")->v * ctx.number("scale"));
                                    });
                                    ctx.set_output("out", std::make_shared<Number>(product->v + ctx.number("offset")));
                                  });
  return s;
}

// Like a mesh naming its textures: a file listing other files (one name a line, beside it), whose
// lengths it adds up (0 for one that is missing), each noted as read.
const NodeSchema& list_schema() {
  static const NodeSchema s = NodeSchema("TestList", 1, "the total length of the files a list names")
                                  .input_file("path", "the list")
                                  .output("out", "Number", "their total size in bytes")
                                  .reads_more_files()
                                  .compute([](NodeContext& ctx) {
                                    count_computed("TestList");
                                    const std::filesystem::path list = ctx.input_file("path");
                                    std::istringstream names(graph::read_file(list.string()));
                                    double total = 0;
                                    for (std::string name; std::getline(names, name);) {
                                      const std::string file = (list.parent_path() / name).string();
                                      ctx.note_read(file);
                                      std::error_code ec;
                                      if (std::filesystem::exists(file, ec)) total += static_cast<double>(graph::read_file(file).size());
                                    }
                                    ctx.set_output("out", std::make_shared<Number>(total));
                                  });
  return s;
}

const graph::NodeRegistration r1(num_schema), r2(add_schema), r3(split_schema), r4(read_schema), r5(write_schema),
    r6(fail_schema), r7(warn_schema), r8(rendezvous_schema), r9(memo_schema), r10(list_schema);
}  // namespace

void reset_rendezvous() {
  std::lock_guard lock(rv_mu);
  rv_arrived = 0;
}

}  // namespace scaffold::test
