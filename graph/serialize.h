// scaffold — graph engine. SPDX-License-Identifier: MIT
// Byte-level writer and reader for the disk cache's value payloads. Little-endian, explicit
// sizes, bounds-checked on read so that a truncated or corrupt payload throws instead of crashing.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace scaffold::graph {

// Thrown when a payload ends early or holds an impossible size: the cache drops such an entry.
struct CorruptData : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Writer {
 public:
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void pod(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  void u32(uint32_t v) { pod(v); }
  void u64(uint64_t v) { pod(v); }
  void f64(double v) { pod(v); }
  void str(std::string_view s) {
    u64(s.size());
    bytes_.append(s.data(), s.size());
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void vec(const std::vector<T>& v) {
    u64(v.size());
    if (!v.empty()) bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void strings(const std::vector<std::string>& v) {
    u64(v.size());
    for (const auto& s : v) str(s);
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : data_(bytes) {}
  template <class T>
    requires std::is_trivially_copyable_v<T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  uint32_t u32() { return pod<uint32_t>(); }
  uint64_t u64() { return pod<uint64_t>(); }
  double f64() { return pod<double>(); }
  std::string str() { return std::string(view()); }
  // A string's bytes in place, without copying: valid as long as the reader's bytes are.
  std::string_view view() {
    const uint64_t n = u64();
    need(n);
    const std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  std::vector<T> vec() {
    const uint64_t n = u64();
    if (n > (data_.size() - pos_) / sizeof(T)) throw CorruptData("payload too short for its array");
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::vector<std::string> strings() {
    const uint64_t n = u64();
    if (n > data_.size() - pos_) throw CorruptData("payload too short for its strings");
    std::vector<std::string> v;
    v.reserve(n);
    for (uint64_t i = 0; i < n; ++i) v.push_back(str());
    return v;
  }
  bool done() const { return pos_ == data_.size(); }

 private:
  void need(uint64_t n) const {
    if (n > data_.size() - pos_) throw CorruptData("payload ends early");
  }
  std::string_view data_;
  size_t pos_ = 0;
};

// 128-bit content hash (XXH3), as 32 lowercase hex digits.
std::string hash_hex(std::string_view bytes);
// 64-bit XXH3 of bytes, for checksums.
uint64_t hash64(std::string_view bytes);

}  // namespace scaffold::graph
