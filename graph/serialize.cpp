// scaffold — graph engine. SPDX-License-Identifier: MIT
// Hashing helpers over xxHash (XXH3): fast, stable across machines, and well kept.
#include "graph/serialize.h"

#include <xxhash.h>

#include <cstdio>

namespace scaffold::graph {

std::string hash_hex(std::string_view bytes) {
  const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return buf;
}

uint64_t hash64(std::string_view bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

}  // namespace scaffold::graph
