// scaffold — deformation library. SPDX-License-Identifier: MIT
// Zone rules (paper 6.2): for each part, named zones bounded in s and t, each naming the other
// part that also pulls on a vertex there; and extended zones (t only) for vertices outside their
// part's cage. A text file a TD edits (docs/zones.md).
#pragma once

#include <string>
#include <vector>

#include "graph/value.h"

namespace scaffold::deform {

struct TRange {
  double lo, hi;  // lo > hi wraps through 8 = 0, as in t in [7.5, 8] u [0, 0.5]
  bool contains(double t) const { return lo <= hi ? (t >= lo && t <= hi) : (t >= lo || t <= hi); }
  // How far inside the range t is (in t units), negative outside.
  double depth(double t) const;
};

struct Zone {
  std::string part, name, other;
  double s_lo = 0, s_hi = 1e30;  // extended zones: s >= 1, no upper bound
  std::vector<TRange> t;
  bool extended = false;
  int line = 0;
  bool contains(double s, double t) const;
};

struct Zones : graph::Value {
  static constexpr std::string_view kTypeName = "Zones";
  std::string path;
  std::vector<Zone> zones;
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& w) const override;
  static std::shared_ptr<const Zones> deserialize(graph::Reader& r);
};

// Parses a zones file. `parts` are the names zones may use (empty: any). Throws
// std::runtime_error "path:line: message" for an unknown part, ranges outside s in [0, inf),
// t in [0, 8], or two zones of one cage that overlap.
Zones parse_zones(const std::string& text, const std::string& path, const std::vector<std::string>& parts);

}  // namespace scaffold::deform
