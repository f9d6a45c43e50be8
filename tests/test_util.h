// scaffold — tests. SPDX-License-Identifier: MIT
// Shared helpers: temporary folders, running the scaffold binary, and test-only value types.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <glm/glm.hpp>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "graph/value.h"

namespace scaffold::test {

// A fresh folder under the system temp dir, removed when the object goes.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Writes a file (creating folders) and returns its path.
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs a shell command; captures stdout and stderr.
CommandResult run_command(const std::string& command);
// Runs the scaffold binary with these arguments (a shell-quoted string).
CommandResult scaffold(const std::string& args);

std::string read(const std::string& path);
// What `f` throws (a std::runtime_error's message), or "no error": for tests of error texts.
std::string error_of(const std::function<void()>& f);
// Runs the Khronos glTF validator on a .glb; fails the test (with its messages) on any error or
// warning. Every .glb the tests write goes through it.
void expect_valid_gltf(const std::string& path);
int64_t mtime_ns(const std::string& path);
std::string quote(const std::string& s);
// How far the bounding box of `b` is from that of `a` (the distance between their lows plus
// that between their highs), as a share of `a`'s diagonal: 0 for the same box.
double box_mismatch(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b);

// `value` written as the disk cache writes it and read back, as a cached rerun reads it.
template <class T>
std::shared_ptr<const T> through_cache(const T& value) {
  graph::Writer w;
  value.serialize(w);
  graph::Reader r(w.bytes());
  return T::deserialize(r);
}

// A number, the value type of the test nodes.
struct Number : graph::Value {
  static constexpr std::string_view kTypeName = "Number";
  double v = 0;
  explicit Number(double x = 0) : v(x) {}
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& w) const override { w.f64(v); }
  static std::shared_ptr<const Number> deserialize(graph::Reader& r) { return std::make_shared<Number>(r.f64()); }
};

// How often each test node type computed, to tell cache hits from misses.
int computed(const std::string& type);
void reset_computed();
void count_computed(const std::string& type);

}  // namespace scaffold::test
