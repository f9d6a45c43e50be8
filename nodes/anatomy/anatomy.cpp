// scaffold — anatomy library. SPDX-License-Identifier: MIT
// A line-oriented format with `#` comments: simple enough to diff and to get exact line numbers
// into every error.
#include "nodes/anatomy/anatomy.h"

#include <algorithm>
#include <cmath>
#include <regex>
#include <cctype>
#include <set>
#include <sstream>
#include <stdexcept>

#include "graph/atomic_file.h"
#include "graph/diagnostics.h"

namespace scaffold::anatomy {

int Anatomy::find(const std::string& part) const {
  for (size_t i = 0; i < parts.size(); ++i)
    if (parts[i].name == part) return static_cast<int>(i);
  return -1;
}

int Anatomy::root() const {
  for (size_t i = 0; i < parts.size(); ++i)
    if (parts[i].parent < 0) return static_cast<int>(i);
  return -1;
}

int Anatomy::spine_of(int part) const {
  int q = parts[part].parent;
  while (q >= 0 && parts[q].side != Side::Center) q = parts[q].parent;
  return q;
}

std::vector<std::string> limbs_across(const Anatomy& a, const std::vector<double>& x, const std::vector<bool>& counted) {
  std::vector<std::string> across;
  size_t sided = 0;
  for (size_t p = 0; p < a.parts.size() && p < x.size(); ++p) {
    if (a.parts[p].side == Side::Center || std::isnan(x[p]) || (!counted.empty() && !counted[p])) continue;
    const int spine = a.spine_of(static_cast<int>(p));
    if (spine < 0 || std::isnan(x[spine])) continue;
    ++sided;
    const double dx = x[p] - x[spine];
    if ((a.parts[p].side == Side::Left && dx < 0) || (a.parts[p].side == Side::Right && dx > 0)) across.push_back(a.parts[p].name);
  }
  if (across.size() < 4 || 4 * across.size() < 3 * sided) return {};
  return across;
}

std::string listed(const std::vector<std::string>& names) {
  std::string out;
  for (size_t k = 0; k < names.size(); ++k) out += (k ? (k + 1 == names.size() ? " and " : ", ") : "") + names[k];
  return out;
}

std::vector<Axis> anatomical_axes(const Anatomy& a) {
  auto list = [](const std::vector<int>& parts) { return std::vector<uint16_t>(parts.begin(), parts.end()); };
  std::vector<Axis> out;
  out.reserve(a.parts.size());
  for (size_t p = 0; p < a.parts.size(); ++p) {
    const Part& part = a.parts[p];
    const std::vector<uint16_t> self{static_cast<uint16_t>(p)};
    if (!part.axis_from.empty()) out.push_back({list(part.axis_from), list(part.axis_to)});
    else out.push_back({part.parent >= 0 ? std::vector<uint16_t>{static_cast<uint16_t>(part.parent)} : self,
                        part.children.empty() ? self : list(part.children)});
  }
  return out;
}

Anatomy parse_anatomy(const std::string& text, const std::string& path) {
  Anatomy a;
  a.path = path;
  std::istringstream in(graph::without_bom(text));
  std::string raw;
  int line = 0;
  bool saw_format = false;
  struct Pending {
    int part, line;
    std::string parent;
  };
  std::vector<Pending> parents;
  struct PendingList {
    int line;
    std::string keyword;
    std::vector<std::string> words;
  };
  std::vector<PendingList> later;
  auto fail = [&](int at, const std::string& msg) -> void { throw std::runtime_error(path + ":" + std::to_string(at) + ": " + msg); };
  static const std::vector<std::string> keywords = {"format", "name", "part", "axis", "fit", "bones", "bone", "rest"};

  while (std::getline(in, raw)) {
    ++line;
    const std::string text_line = raw.substr(0, raw.find('#'));
    std::istringstream ls(text_line);
    std::vector<std::string> w;
    for (std::string t; ls >> t;) w.push_back(t);
    if (w.empty()) continue;
    const std::string& kw = w[0];
    if (kw == "format") {
      if (w.size() != 2 || w[1] != "1") fail(line, "unsupported anatomy format; this scaffold reads 'format 1'");
      saw_format = true;
    } else if (!saw_format) {
      fail(line, "an anatomy file starts with 'format 1'");
    } else if (kw == "name") {
      if (w.size() != 2) fail(line, "expected: name NAME");
      a.name = w[1];
    } else if (kw == "part") {
      if (w.size() < 2) fail(line, "expected: part NAME [parent PART] [side left|right|center] [above|below]");
      if (a.find(w[1]) >= 0) fail(line, "duplicate part '" + w[1] + "' (first on line " + std::to_string(a.parts[a.find(w[1])].line) + ")");
      Part p;
      p.name = w[1];
      p.line = line;
      for (size_t i = 2; i < w.size(); ++i) {
        if (w[i] == "parent" && i + 1 < w.size()) parents.push_back({static_cast<int>(a.parts.size()), line, w[++i]});
        else if (w[i] == "side" && i + 1 < w.size()) {
          const std::string& s = w[++i];
          if (s == "left") p.side = Side::Left;
          else if (s == "right") p.side = Side::Right;
          else if (s == "center") p.side = Side::Center;
          else fail(line, "side must be left, right or center, not '" + s + "'");
        } else if (w[i] == "above") p.stand = Stand::Above;
        else if (w[i] == "below") p.stand = Stand::Below;
        else fail(line, "unexpected '" + w[i] + "' in a part line");
      }
      a.parts.push_back(p);
    } else if (kw == "axis" || kw == "fit" || kw == "bones" || kw == "bone" || kw == "rest") {
      later.push_back({line, kw, std::vector<std::string>(w.begin() + 1, w.end())});
    } else {
      const std::string near = graph::nearest(kw, keywords);
      fail(line, "unknown keyword '" + kw + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
  }
  if (!saw_format) fail(1, "an anatomy file starts with 'format 1'");
  if (a.parts.empty()) fail(line, "the file names no parts");

  std::vector<std::string> names;
  for (const auto& p : a.parts) names.push_back(p.name);
  auto part_index = [&](const std::string& n, int at) {
    const int i = a.find(n);
    if (i < 0) {
      const std::string near = graph::nearest(n, names);
      fail(at, "unknown part '" + n + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
    return i;
  };
  for (const auto& pp : parents) {
    a.parts[pp.part].parent = part_index(pp.parent, pp.line);
    if (a.parts[pp.part].parent == pp.part) fail(pp.line, "part '" + a.parts[pp.part].name + "' cannot hang from itself");
  }
  for (size_t i = 0; i < a.parts.size(); ++i) {  // no cycles: every chain reaches a root
    std::set<int> seen;
    for (int p = static_cast<int>(i); p >= 0; p = a.parts[p].parent)
      if (!seen.insert(p).second) fail(a.parts[i].line, "part '" + a.parts[i].name + "' is its own ancestor");
    if (a.parts[i].parent >= 0) a.parts[a.parts[i].parent].children.push_back(static_cast<int>(i));
  }
  int roots = 0;
  for (const auto& p : a.parts) roots += p.parent < 0;
  if (roots != 1) fail(line, "the parts must form one tree (one part without a parent); found " + std::to_string(roots));

  for (const auto& l : later) {
    if (l.keyword == "axis") {
      // axis PART from PART... to PART...
      if (l.words.size() < 5 || l.words[1] != "from") fail(l.line, "expected: axis PART from PART... to PART...");
      Part& p = a.parts[part_index(l.words[0], l.line)];
      bool to = false;
      for (size_t i = 2; i < l.words.size(); ++i) {
        if (l.words[i] == "to") {
          to = true;
          continue;
        }
        (to ? p.axis_to : p.axis_from).push_back(part_index(l.words[i], l.line));
      }
      if (p.axis_from.empty() || p.axis_to.empty()) fail(l.line, "expected: axis PART from PART... to PART...");
    } else if (l.keyword == "bone") {
      // bone JOINT JOINT part PART
      if (l.words.size() != 4 || l.words[2] != "part") fail(l.line, "expected: bone JOINT JOINT part PART (a bone without a part drives nothing)");
      a.skeleton.push_back({l.words[0], l.words[1], part_index(l.words[3], l.line), l.line});
    } else if (l.keyword == "rest") {
      // rest JOINT X Y Z
      if (l.words.size() != 4) fail(l.line, "expected: rest JOINT X Y Z");
      double v[3];
      for (int k = 0; k < 3; ++k)
        if (!graph::finite_number(l.words[k + 1], v[k])) fail(l.line, "'" + l.words[k + 1] + "' is not a number (expected: rest JOINT X Y Z)");
      if (const auto it = a.rest.find(l.words[0]); it != a.rest.end())
        fail(l.line, "duplicate rest position for joint '" + l.words[0] + "' (first on line " + std::to_string(it->second.line) + ")");
      a.rest[l.words[0]] = {v[0], v[1], v[2], l.line};
    } else if (l.keyword == "bones") {
      if (l.words.size() < 2) fail(l.line, "expected: bones PART REGEX...");
      const int part = part_index(l.words[0], l.line);
      for (size_t i = 1; i < l.words.size(); ++i) {
        try {
          std::regex test(l.words[i], std::regex::icase);
        } catch (const std::regex_error& e) {
          fail(l.line, "bad bone-name pattern '" + l.words[i] + "': " + e.what());
        }
        a.bones.push_back({part, l.words[i], l.line});
      }
    } else {
      if (l.words.size() < 2) fail(l.line, "expected: fit top|bottom|center PART...");
      std::vector<int>* list = l.words[0] == "top" ? &a.fit_top : l.words[0] == "bottom" ? &a.fit_bottom : l.words[0] == "center" ? &a.fit_center : nullptr;
      if (!list) fail(l.line, "fit takes top, bottom or center, not '" + l.words[0] + "'");
      for (size_t i = 1; i < l.words.size(); ++i) list->push_back(part_index(l.words[i], l.line));
    }
  }
  // Every rest position names a joint of the template.
  std::set<std::string> joints;
  for (const auto& b : a.skeleton) joints.insert(b.from), joints.insert(b.to);
  for (const auto& [name, r] : a.rest)
    if (!joints.count(name)) {
      const std::string near = graph::nearest(name, std::vector<std::string>(joints.begin(), joints.end()));
      fail(r.line, "rest position for '" + name + "', which no bone line names" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
    }
  return a;
}

int Anatomy::part_of_bone(const std::string& bone) const {
  std::string name = bone;
  if (const size_t cut = name.find_last_of(":|"); cut != std::string::npos) name = name.substr(cut + 1);
  for (const auto& b : bones)
    if (std::regex_match(name, std::regex(b.regex, std::regex::icase))) return b.part;
  return -1;
}

Anatomy load_anatomy(const std::string& path) { return parse_anatomy(graph::read_file(path), path); }

std::string part_name_of(const std::string& label) {
  std::string norm;
  for (char c : label) {
    if (c == ' ' || c == '-' || c == '.') c = '_';
    norm += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return norm;
}

int match_part(const Anatomy& a, const std::string& label) { return a.find(part_name_of(label)); }

}  // namespace scaffold::anatomy
