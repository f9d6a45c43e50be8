// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/zones.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "graph/diagnostics.h"

namespace scaffold::deform {
namespace {
const bool kRegistered = graph::register_value_type_of<Zones>("zone rules: per part, zones in {s,t} and the part that also pulls there");

bool ranges_overlap(const TRange& a, const TRange& b) {
  // Split wrapping ranges into plain pieces and compare those.
  auto pieces = [](const TRange& r) {
    std::vector<std::pair<double, double>> v;
    if (r.lo <= r.hi) v.emplace_back(r.lo, r.hi);
    else v.emplace_back(r.lo, 8.0), v.emplace_back(0.0, r.hi);
    return v;
  };
  for (auto [a0, a1] : pieces(a))
    for (auto [b0, b1] : pieces(b))
      if (a0 < b1 && b0 < a1) return true;
  return false;
}
}  // namespace

double TRange::depth(double t) const {
  // Signed distance to the nearest border, measured around the circle of t (period 8).
  auto wrap = [](double x) {
    x = std::fmod(x, 8.0);
    return x < 0 ? x + 8 : x;
  };
  const double width = lo <= hi ? hi - lo : hi + 8 - lo;
  const double from_lo = wrap(t - lo);
  if (from_lo <= width) return std::min(from_lo, width - from_lo);
  return -std::min(from_lo - width, 8 - from_lo);
}

bool Zone::contains(double s, double t) const {
  if (s < s_lo || s > s_hi) return false;
  for (const auto& r : this->t)
    if (r.contains(t)) return true;
  return false;
}

void Zones::serialize(graph::Writer& w) const {
  w.str(path);
  w.u64(zones.size());
  for (const auto& z : zones) {
    w.str(z.part), w.str(z.name), w.str(z.other);
    w.f64(z.s_lo), w.f64(z.s_hi);
    w.vec(z.t);
    w.u32(z.extended ? 1 : 0);
    w.u32(static_cast<uint32_t>(z.line));
  }
}

std::shared_ptr<const Zones> Zones::deserialize(graph::Reader& r) {
  auto z = std::make_shared<Zones>();
  z->path = r.str();
  const uint64_t n = r.u64();
  for (uint64_t i = 0; i < n; ++i) {
    Zone q;
    q.part = r.str(), q.name = r.str(), q.other = r.str();
    q.s_lo = r.f64(), q.s_hi = r.f64();
    q.t = r.vec<TRange>();
    q.extended = r.u32();
    q.line = static_cast<int>(r.u32());
    z->zones.push_back(std::move(q));
  }
  return z;
}

Zones parse_zones(const std::string& text, const std::string& path, const std::vector<std::string>& parts) {
  Zones out;
  out.path = path;
  std::istringstream in(graph::without_bom(text));
  std::string raw;
  int line = 0;
  bool saw_format = false;
  auto fail = [&](int at, const std::string& msg) -> void { throw std::runtime_error(path + ":" + std::to_string(at) + ": " + msg); };
  auto check_part = [&](const std::string& p, int at) {
    if (parts.empty()) return;
    for (const auto& q : parts)
      if (q == p) return;
    const std::string near = graph::nearest(p, parts);
    fail(at, "unknown part '" + p + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
  };
  auto number = [&](const std::string& w, int at) {
    double v = 0;
    if (!graph::finite_number(w, v)) fail(at, "expected a number, found '" + w + "'");
    return v;
  };
  while (std::getline(in, raw)) {
    ++line;
    std::istringstream ls(raw.substr(0, raw.find('#')));
    std::vector<std::string> w;
    for (std::string t; ls >> t;) w.push_back(t);
    if (w.empty()) continue;
    if (w[0] == "format") {
      if (w.size() != 2 || w[1] != "1") fail(line, "unsupported zones format; this scaffold reads 'format 1'");
      saw_format = true;
      continue;
    }
    if (!saw_format) fail(line, "a zones file starts with 'format 1'");
    if (w[0] != "zone" && w[0] != "extend") {
      const std::string near = graph::nearest(w[0], {"zone", "extend", "format"});
      fail(line, "unknown keyword '" + w[0] + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
    // zone PART NAME s LO HI t LO HI [t LO HI] with OTHER
    // extend PART NAME t LO HI [t LO HI] with OTHER
    Zone z;
    z.extended = w[0] == "extend";
    z.line = line;
    if (w.size() < 3) fail(line, "expected: " + w[0] + " PART NAME ...");
    z.part = w[1];
    z.name = w[2];
    check_part(z.part, line);
    if (z.extended) z.s_lo = 1, z.s_hi = 1e30;
    for (size_t i = 3; i < w.size(); ++i) {
      if (w[i] == "s" && !z.extended && i + 2 < w.size()) {
        z.s_lo = number(w[i + 1], line), z.s_hi = number(w[i + 2], line);
        if (z.s_lo < 0 || z.s_hi < z.s_lo) fail(line, "s range must lie in [0, inf) with lo <= hi");
        i += 2;
      } else if (w[i] == "t" && i + 2 < w.size()) {
        TRange r{number(w[i + 1], line), number(w[i + 2], line)};
        if (r.lo < 0 || r.lo > 8 || r.hi < 0 || r.hi > 8) fail(line, "t range must lie in [0, 8]");
        if (r.hi == 8) r.hi = 8;  // [x, 8] reaches the end of the circle
        z.t.push_back(r);
        i += 2;
      } else if (w[i] == "with" && i + 1 < w.size()) {
        z.other = w[++i];
        check_part(z.other, line);
      } else {
        fail(line, "unexpected '" + w[i] + "'; expected s LO HI, t LO HI or with PART");
      }
    }
    if (z.t.empty()) fail(line, "a zone needs at least one t range");
    if (z.other.empty()) fail(line, "a zone needs 'with PART': the part that also pulls on it");
    if (z.other == z.part) fail(line, "a zone's other part cannot be its own part");
    for (const auto& prev : out.zones) {
      if (prev.part != z.part || prev.extended != z.extended) continue;
      const bool s_overlap = z.s_lo < prev.s_hi && prev.s_lo < z.s_hi;
      bool t_overlap = false;
      for (const auto& a : z.t)
        for (const auto& b : prev.t) t_overlap |= ranges_overlap(a, b);
      if (s_overlap && t_overlap)
        fail(line, "zone '" + z.name + "' of part '" + z.part + "' overlaps zone '" + prev.name + "' (line " + std::to_string(prev.line) + ")");
    }
    out.zones.push_back(std::move(z));
  }
  if (!saw_format) fail(1, "a zones file starts with 'format 1'");
  return out;
}

}  // namespace scaffold::deform
