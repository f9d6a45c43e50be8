// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/fbx_curves.h"

#include "nodes/mesh/fbx_records.h"
#include "nodes/mesh/mesh.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>
#include <type_traits>

namespace scaffold {
namespace {

constexpr double kTicksPerSecond = 46186158000.0;
// KeyAttrFlags: the span after a key is held (and then at the next key's value), linear or cubic;
// a cubic key's right and next left tangents weighted (else a third of the span each).
constexpr int32_t kConstant = 0x2, kLinear = 0x4, kCubic = 0x8, kConstantNext = 0x100, kWeightedRight = 0x01000000,
                  kWeightedNextLeft = 0x02000000;
const char* const kArrays[] = {"KeyTime", "KeyValueFloat", "KeyAttrFlags", "KeyAttrDataFloat", "KeyAttrRefCount"};

// ---- binary FBX (its records: fbx_records.h) ---------------------------------------------------

// An array property's elements as bytes (inflated if the file deflated them), or nullopt.
std::optional<std::string> array_bytes(std::string_view p, size_t element) {
  if (p.size() < 13) return std::nullopt;
  uint32_t count = 0, encoding = 0, length = 0;
  std::memcpy(&count, p.data() + 1, 4), std::memcpy(&encoding, p.data() + 5, 4), std::memcpy(&length, p.data() + 9, 4);
  if (13 + size_t(length) > p.size()) return std::nullopt;
  const size_t want = size_t(count) * element;
  if (encoding == 0) return length == want ? std::optional<std::string>(std::string(p.substr(13, length))) : std::nullopt;
  if (encoding != 1 || want > (size_t(1) << 28)) return std::nullopt;  // a curve's keys are far fewer
  std::string out(want, '\0');
  uLongf got = static_cast<uLongf>(want);
  if (uncompress(reinterpret_cast<Bytef*>(out.data()), &got, reinterpret_cast<const Bytef*>(p.data() + 13), length) != Z_OK || got != want)
    return std::nullopt;
  return out;
}

template <class T>
std::vector<T> elements_of(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// A binary FBX copied record by record, each AnimationCurve under Objects through an edit; any
// record that does not parse leaves the file to Assimp, as it was.
class BinaryFbx {
 public:
  BinaryFbx(const std::string& in, const std::function<bool(FbxCurve&)>& edit) : in_(in), edit_(edit), records_(FbxRecords::of(in)) {}
  std::optional<std::string> run() {
    out_ = in_.substr(0, 27);
    size_t at = 27;
    while (ok_ && at + records_.header <= in_.size() && word(at) != 0) at = copy(at, "");
    if (!ok_ || !changed_) return std::nullopt;
    return out_ + in_.substr(at);  // the top level's end and the footer, as they were
  }

 private:
  uint64_t word(size_t at) {
    if (at + records_.word > in_.size()) return ok_ = false, 0;
    return records_.read(in_, at);
  }
  // Copies the node at `at` into `out_`, its offsets moved to where it now lies; a curve under
  // Objects goes through edit_. Returns where the node ended in `in_`.
  size_t copy(size_t at, std::string_view parent) {
    const uint64_t stop = word(at), count = word(at + records_.word), length = word(at + 2 * records_.word);
    if (!ok_ || at + records_.header > in_.size() || length > in_.size()) return ok_ = false, in_.size();
    const size_t name_length = static_cast<unsigned char>(in_[at + 3 * records_.word]), children = at + records_.header + name_length + length;
    if (stop > in_.size() || children > stop || ++depth_ > 64) return ok_ = false, in_.size();
    const std::string_view name = std::string_view(in_).substr(at + records_.header, name_length);
    const std::string_view props = std::string_view(in_).substr(at + records_.header + name_length, length);
    // The children: where each starts, and whether a null record ends them.
    std::vector<size_t> kids;
    bool ended = false;
    for (size_t next = children; ok_ && next < stop;) {
      if (word(next) == 0) {
        ended = true;
        next += records_.header;
        if (next != stop) ok_ = false;
        break;
      }
      kids.push_back(next);
      const uint64_t e = word(next);
      if (e <= next || e > stop) ok_ = false;
      next = e;
    }
    if (!ok_) return in_.size();
    std::optional<FbxCurve> curve;
    if (parent == "Objects" && name == "AnimationCurve") curve = edited(props, count, kids);
    const size_t start = records_.begin(out_, name, count, props);
    for (size_t k : kids) {
      const size_t n = static_cast<unsigned char>(in_[k + 3 * records_.word]);
      const std::string_view kid = std::string_view(in_).substr(k + records_.header, n);
      const auto which = std::find(std::begin(kArrays), std::end(kArrays), kid);
      if (!curve || which == std::end(kArrays)) {
        copy(k, name);
        continue;
      }
      const size_t s = records_.begin(out_, kid, 1, *which == kArrays[0]   ? fbx_array_property('l', curve->times)
                                       : *which == kArrays[1] ? fbx_array_property('f', curve->values)
                                       : *which == kArrays[2] ? fbx_array_property('i', curve->flags)
                                       : *which == kArrays[3] ? fbx_array_property('f', curve->data)
                                                               : fbx_array_property('i', curve->refcount));
      records_.end(out_, s, false);
    }
    records_.end(out_, start, ended);
    --depth_;
    return stop;
  }
  // The curve under `kids`, if edit_ changed it.
  std::optional<FbxCurve> edited(std::string_view props, uint64_t count, const std::vector<size_t>& kids) {
    FbxCurve c;
    if (count >= 1 && props.size() >= 9 && props[0] == 'L') std::memcpy(&c.id, props.data() + 1, 8);
    int found = 0;
    for (size_t k : kids) {
      const size_t n = static_cast<unsigned char>(in_[k + 3 * records_.word]);
      const std::string_view kid = std::string_view(in_).substr(k + records_.header, n);
      const std::string_view p = std::string_view(in_).substr(k + records_.header + n, word(k + 2 * records_.word));
      if (p.empty()) continue;
      const char type = p[0];
      const size_t size = type == 'l' || type == 'd' ? 8 : 4;
      if (std::find(std::begin(kArrays), std::end(kArrays), kid) == std::end(kArrays)) continue;
      const auto bytes = array_bytes(p, size);
      if (!bytes) return std::nullopt;
      ++found;
      if (kid == "KeyTime" && type == 'l') c.times = elements_of<int64_t>(*bytes);
      else if (kid == "KeyValueFloat" && type == 'f') c.values = elements_of<float>(*bytes);
      else if (kid == "KeyValueFloat" && type == 'd')
        for (double d : elements_of<double>(*bytes)) c.values.push_back(static_cast<float>(d));
      else if (kid == "KeyAttrFlags" && type == 'i') c.flags = elements_of<int32_t>(*bytes);
      else if (kid == "KeyAttrDataFloat" && type == 'f') c.data = elements_of<float>(*bytes);
      else if (kid == "KeyAttrRefCount" && type == 'i') c.refcount = elements_of<int32_t>(*bytes);
      else return std::nullopt;
    }
    if (found != 5 || !edit_(c)) return std::nullopt;
    changed_ = true;
    return c;
  }

  const std::string& in_;
  const std::function<bool(FbxCurve&)>& edit_;
  std::string out_;
  FbxRecords records_;
  int depth_ = 0;
  bool ok_ = true, changed_ = false;
};

// ---- ASCII FBX ----------------------------------------------------------------------------------

// The position just past the brace that closes the one at `open`, skipping quoted strings and
// comments; npos if none.
size_t closing(const std::string& text, size_t open) {
  int depth = 0;
  for (size_t i = open; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '"') {
      i = text.find('"', i + 1);
      if (i == std::string::npos) return i;
    } else if (ch == ';') {
      i = text.find('\n', i);
      if (i == std::string::npos) return i;
    } else if (ch == '{') {
      ++depth;
    } else if (ch == '}' && --depth == 0) {
      return i + 1;
    }
  }
  return std::string::npos;
}

// An ASCII array `Name: *N {\n a: v,v,...\n}` within [from, to): where it starts and ends, and its
// values as text.
struct AsciiArray {
  size_t start = std::string::npos, stop = 0;
  std::vector<std::string> values;
};
AsciiArray ascii_array(const std::string& text, size_t from, size_t to, const std::string& name) {
  AsciiArray a;
  for (size_t at = text.find(name + ":", from); at != std::string::npos && at < to; at = text.find(name + ":", at + 1)) {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(text[at - 1]))) continue;
    const size_t open = text.find('{', at);
    if (open == std::string::npos || open > to) return a;
    const size_t close = closing(text, open);
    if (close == std::string::npos || close > to) return a;
    const size_t colon = text.find("a:", open);
    if (colon == std::string::npos || colon > close) return a;
    std::string token;
    for (size_t i = colon + 2; i + 1 < close; ++i) {
      const char ch = text[i];
      if (ch == ',') a.values.push_back(token), token.clear();
      else if (!std::isspace(static_cast<unsigned char>(ch))) token += ch;
    }
    if (!token.empty()) a.values.push_back(token);
    a.start = at, a.stop = close;
    return a;
  }
  return a;
}

template <class T>
bool parse_number(const std::string& s, T& v) {
  std::istringstream is(s);
  return static_cast<bool>(is >> v) && is.peek() == std::char_traits<char>::eof();
}

template <class T>
bool parse_all(const std::vector<std::string>& in, std::vector<T>& out) {
  for (const std::string& s : in) {
    T v{};
    if (!parse_number(s, v)) return false;
    out.push_back(v);
  }
  return true;
}

// KeyAttrDataFloat in ASCII: a slope as a number; a packed weight or velocity (the third and
// fourth of each four) as the integer its float's bits make, as the FBX SDK prints it, unless it
// is written as a decimal.
bool parse_data(const std::vector<std::string>& in, std::vector<float>& out) {
  for (size_t i = 0; i < in.size(); ++i) {
    const std::string& s = in[i];
    long long bits = 0;
    float v = 0;
    if (i % 4 >= 2 && parse_number(s, bits) && bits >= std::numeric_limits<int32_t>::min() && bits <= std::numeric_limits<uint32_t>::max()) {
      v = std::bit_cast<float>(static_cast<uint32_t>(bits));
    } else if (!parse_number(s, v)) {
      return false;
    }
    out.push_back(v);
  }
  return true;
}

template <class T>
std::string joined(const std::vector<T>& v, bool bits_from = false) {
  std::ostringstream o;
  o.precision(std::numeric_limits<float>::max_digits10);
  for (size_t i = 0; i < v.size(); ++i) {
    if (i) o << ',';
    if constexpr (std::is_same_v<T, float>) {
      if (bits_from && i % 4 >= 2) {
        o << std::bit_cast<uint32_t>(v[i]);
        continue;
      }
    }
    o << v[i];
  }
  return o.str();
}

std::optional<std::string> ascii_fbx(std::string text, const std::function<bool(FbxCurve&)>& edit) {
  bool changed = false;
  for (size_t at = text.find("AnimationCurve: "); at != std::string::npos; at = text.find("AnimationCurve: ", at + 1)) {
    if (at > 0 && !std::isspace(static_cast<unsigned char>(text[at - 1]))) continue;
    const size_t open = text.find('{', at);
    const size_t line_end = text.find('\n', at);
    if (open == std::string::npos || (line_end != std::string::npos && open > line_end)) continue;
    const size_t close = closing(text, open);
    if (close == std::string::npos) return std::nullopt;
    FbxCurve c;
    if (!parse_number(text.substr(at + 16, text.find(',', at) - at - 16), c.id)) continue;
    AsciiArray arrays[5];
    bool whole = true;
    for (int k = 0; k < 5; ++k) whole = whole && (arrays[k] = ascii_array(text, open, close, kArrays[k])).start != std::string::npos;
    if (!whole || !parse_all(arrays[0].values, c.times) || !parse_all(arrays[1].values, c.values) || !parse_all(arrays[2].values, c.flags) ||
        !parse_data(arrays[3].values, c.data) || !parse_all(arrays[4].values, c.refcount) || !edit(c))
      continue;
    changed = true;
    // Each array written again where it was, the last first so that the others stay in place.
    std::vector<std::pair<int, std::string>> with = {{0, joined(c.times)}, {1, joined(c.values)}, {2, joined(c.flags)},
                                                     {3, joined(c.data, true)}, {4, joined(c.refcount)}};
    std::sort(with.begin(), with.end(), [&](const auto& a, const auto& b) { return arrays[a.first].start > arrays[b.first].start; });
    for (const auto& [k, values] : with) {
      const size_t line = text.rfind('\n', arrays[k].start);
      const std::string indent = text.substr(line + 1, arrays[k].start - line - 1);
      const size_t n = std::count(values.begin(), values.end(), ',') + (values.empty() ? 0 : 1);
      text.replace(arrays[k].start, arrays[k].stop - arrays[k].start,
                   std::string(kArrays[k]) + ": *" + std::to_string(n) + " {\n" + indent + "\ta: " + values + "\n" + indent + "}");
    }
  }
  if (!changed) return std::nullopt;
  return text;
}

}  // namespace

std::optional<std::string> edited_fbx_curves(const std::string& bytes, const std::function<bool(FbxCurve&)>& edit) {
  if (bytes.size() >= 27 && bytes.compare(0, 20, "Kaydara FBX Binary  ") == 0) return BinaryFbx(bytes, edit).run();
  if (bytes.find("FBXHeaderExtension") == std::string::npos) return std::nullopt;
  return ascii_fbx(bytes, edit);
}

bool linear_fbx_curve(FbxCurve& c) {
  const size_t n = c.times.size();
  if (n < 2 || c.values.size() != n || c.data.size() < 4 * c.refcount.size() || c.flags.size() < c.refcount.size()) return false;
  std::vector<size_t> attribute(n);
  size_t k = 0;
  for (size_t a = 0; a < c.refcount.size(); ++a)
    for (int32_t r = 0; r < c.refcount[a] && k < n; ++r) attribute[k++] = a;
  if (k != n) return false;
  bool curved = false;
  for (size_t i = 0; i + 1 < n; ++i) curved = curved || (c.flags[attribute[i]] & (kConstant | kCubic));
  if (!curved) return false;
  double size = 1;
  for (float v : c.values) size = std::max(size, std::abs(double(v)));
  const double tolerance = 1e-5 * size;
  const int most = most_steps(n);
  std::vector<int64_t> times;
  std::vector<float> values;
  auto put = [&](int64_t t, double v) {
    if (times.empty() || t > times.back()) times.push_back(t), values.push_back(static_cast<float>(v));
  };
  for (size_t i = 0; i + 1 < n; ++i) {
    const size_t a = attribute[i];
    const int32_t flags = c.flags[a];
    const int64_t t0 = c.times[i], t1 = c.times[i + 1];
    const double v0 = c.values[i], v1 = c.values[i + 1];
    if (flags & kConstant) {
      const double held = flags & kConstantNext ? v1 : v0;
      put(t0, held);
      if (t1 - t0 > 1) put(t1 - 1, held);
      continue;
    }
    if (!(flags & kCubic) || t1 <= t0) {
      put(t0, v0);
      continue;
    }
    // The span as a Bezier curve in time and value: a tangent's handle reaches a third of the span
    // (or its weight's share, packed as ten-thousandths in the third float's bits), along its slope
    // (value a second).
    const double dt = double(t1 - t0) / kTicksPerSecond;
    const uint32_t packed = std::bit_cast<uint32_t>(c.data[4 * a + 2]);
    const double wr = flags & kWeightedRight ? std::clamp((packed & 0xffff) / 9999.0, 0.0, 1.0) : 1.0 / 3;
    const double wl = flags & kWeightedNextLeft ? std::clamp((packed >> 16) / 9999.0, 0.0, 1.0) : 1.0 / 3;
    const double y1 = v0 + wr * dt * c.data[4 * a], y2 = v1 - wl * dt * c.data[4 * a + 1];
    auto bezier = [](double p0, double p1, double p2, double p3, double u) {
      const double m = 1 - u;
      return m * m * m * p0 + 3 * m * m * u * p1 + 3 * m * u * u * p2 + u * u * u * p3;
    };
    auto value_at = [&](double s) {  // s: 0 to 1 along the span's time
      double u = s;
      if (std::abs(wr - 1.0 / 3) > 1e-6 || std::abs(wl - 1.0 / 3) > 1e-6) {
        // The parameter at which the time's own curve (rising from 0 to 1, for weights in [0, 1])
        // reaches s: Newton's steps, kept within a bracket that halves where a step leaves it.
        double lo = 0, hi = 1;
        for (int it = 0; it < 40; ++it) {
          const double x = bezier(0, wr, 1 - wl, 1, u) - s;
          if (std::abs(x) < 1e-12) break;
          (x < 0 ? lo : hi) = u;
          const double m = 1 - u, slope = 3 * m * m * wr + 6 * m * u * (1 - wl - wr) + 3 * u * u * wl;
          const double next = slope > 1e-12 ? u - x / slope : -1;
          u = next > lo && next < hi ? next : (lo + hi) / 2;
        }
      }
      return bezier(v0, y1, y2, v1, u);
    };
    const int steps = steps_to_follow([&](double s, std::vector<double>& v) { v.assign(1, value_at(s)); }, tolerance, most);
    for (int j = 0; j < steps; ++j) put(t0 + (t1 - t0) * j / steps, value_at(double(j) / steps));
  }
  put(c.times[n - 1], c.values[n - 1]);
  c.times = std::move(times);
  c.values = std::move(values);
  c.flags = {kLinear};
  c.data = {0, 0, 0, 0};
  c.refcount = {static_cast<int32_t>(c.times.size())};
  return true;
}

}  // namespace scaffold
