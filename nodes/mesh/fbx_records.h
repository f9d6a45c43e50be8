// scaffold — mesh library. SPDX-License-Identifier: MIT
// A binary FBX file's node records, as both of scaffold's FBX rewriters read and write them: the
// curve editor (fbx_curves.cpp) and the mending of what Assimp's writer writes (assimp_io.cpp).
// Written by hand: no Debian library reads and writes FBX's records (Assimp reads them into its
// own scene, and the FBX SDK is not free software).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace scaffold {

// A record is its end offset, property count and properties' byte length (a word each), its
// name's length (a byte), the name, the properties, its children and, after children, a null
// record (a head of zeros) ending them. A word is 8 bytes from version 7.5 on, 4 before.
struct FbxRecords {
  size_t word = 8, header = 25;

  // The layout of `file`, at least 27 bytes long: its magic, then its version at byte 23.
  static FbxRecords of(std::string_view file) {
    uint32_t version = 0;
    std::memcpy(&version, file.data() + 23, 4);
    const size_t word = version >= 7500 ? 8 : 4;
    return {word, 3 * word + 1};
  }
  // The word at `at`, which the caller has checked lies within `bytes` (little-endian, as the
  // format and this machine are).
  uint64_t read(std::string_view bytes, size_t at) const {
    uint64_t v = 0;
    std::memcpy(&v, bytes.data() + at, word);
    return v;
  }
  void write(std::string& out, size_t at, uint64_t v) const { std::memcpy(out.data() + at, &v, word); }
  // Appends a record's head, name and properties to `out`; returns where it starts, for end().
  size_t begin(std::string& out, std::string_view name, uint64_t count, std::string_view props) const {
    const size_t start = out.size();
    out.append(header, '\0').append(name).append(props);
    write(out, start + word, count), write(out, start + 2 * word, props.size());
    out[start + 3 * word] = static_cast<char>(name.size());
    return start;
  }
  // Closes the record begun at `start`, its children appended: the null record if `ended`, then
  // its end offset.
  void end(std::string& out, size_t start, bool ended) const {
    if (ended) out.append(header, '\0');
    write(out, start, out.size());
  }
};

// A record's property: an array of `type` ('l', 'i', 'f', 'd') holding `v`, as its element
// count, encoding 0 (not deflated), byte length and bytes.
template <class T>
std::string fbx_array_property(char type, const std::vector<T>& v) {
  std::string p(1, type);
  const uint32_t head[3] = {static_cast<uint32_t>(v.size()), 0, static_cast<uint32_t>(v.size() * sizeof(T))};
  p.append(reinterpret_cast<const char*>(head), 12).append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  return p;
}

}  // namespace scaffold
