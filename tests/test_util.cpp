// scaffold — tests. SPDX-License-Identifier: MIT
#include "test_util.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <array>
#include <gtest/gtest.h>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace scaffold::test {
namespace fs = std::filesystem;

TempDir::TempDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("scaffold-test-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path_);
}
TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}
std::string TempDir::write(const std::string& name, const std::string& text) const {
  const fs::path p = path_ / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

double box_mismatch(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  glm::dvec3 lo(1e30), hi(-1e30), lo2(1e30), hi2(-1e30);
  for (const auto& p : a) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  for (const auto& p : b) lo2 = glm::min(lo2, glm::dvec3(p)), hi2 = glm::max(hi2, glm::dvec3(p));
  return (glm::length(lo - lo2) + glm::length(hi - hi2)) / glm::length(hi - lo);
}

CommandResult run_command(const std::string& command) {
  TempDir tmp;
  const std::string out = tmp.file("out"), err = tmp.file("err");
  const int status = std::system((command + " >" + quote(out) + " 2>" + quote(err) + " </dev/null").c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read(out);
  r.err = read(err);
  return r;
}

CommandResult scaffold(const std::string& args) { return run_command(std::string("env -u CI ") + SCAFFOLD_BIN + " " + args); }

void expect_valid_gltf(const std::string& path) {
  auto r = run_command("node " + quote(SCAFFOLD_VALIDATOR) + " " + quote(path));
  EXPECT_EQ(r.exit_code, 0) << path << ": " << r.out << r.err;
  EXPECT_NE(r.out.find("\"errors\":0,\"warnings\":0"), std::string::npos) << path << ": " << r.out << r.err;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

int64_t mtime_ns(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1;
  return static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

namespace {
std::mutex mu;
std::map<std::string, int>& counts() {
  static std::map<std::string, int> m;
  return m;
}
const bool kNumberRegistered = graph::register_value_type_of<Number>("a number (tests only)");
}  // namespace

int computed(const std::string& type) {
  std::lock_guard lock(mu);
  return counts()[type];
}
void reset_computed() {
  std::lock_guard lock(mu);
  counts().clear();
}
void count_computed(const std::string& type) {
  std::lock_guard lock(mu);
  ++counts()[type];
}

}  // namespace scaffold::test
