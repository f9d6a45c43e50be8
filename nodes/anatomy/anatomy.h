// scaffold — anatomy library. SPDX-License-Identifier: MIT
// Anatomy files: the parts of a kind of character and how they hang together, as data a TD
// edits (docs/anatomy.md). A creature is a new file, no code change.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace scaffold::anatomy {

enum class Side { Center, Left, Right };
enum class Stand { Any, Above, Below };  // where a part usually stands against its parent

struct Part {
  std::string name;
  int parent = -1;  // index, -1 for the root
  Side side = Side::Center;
  Stand stand = Stand::Any;
  int line = 0;
  std::vector<int> children;
  // The anatomical direction's ends (indices); empty: the default rule.
  std::vector<int> axis_from, axis_to;
};

// A rig's bone names that drive a part: case-insensitive regular expressions matched against
// the whole name, after any namespace prefix ("mixamorig:", "Armature|") is dropped.
struct BonePattern {
  int part;
  std::string regex;
  int line;
};

// A bone of the skeleton template: from joint `from` to joint `to`, driving `part`.
struct TemplateBone {
  std::string from, to;
  int part;
  int line;
};

// A template joint's rest position, for automatic embedding: in units of the character's size
// (the template's longest extent, as the mesh's along the same axis), +Y up, facing +Z, the
// character's left at +X.
struct RestJoint {
  double x, y, z;
  int line;
};

struct Anatomy {
  std::string name, path;
  std::vector<TemplateBone> skeleton;
  std::map<std::string, RestJoint> rest;
  std::vector<Part> parts;
  std::vector<int> fit_top, fit_bottom, fit_center;
  std::vector<BonePattern> bones;
  int find(const std::string& part) const;
  int root() const;
  // The part a rig's bone drives, by the first pattern that matches it; -1 if none does.
  int part_of_bone(const std::string& bone_name) const;
};

// Parses an anatomy file. Throws std::runtime_error "path:line: message" (an unknown part, a
// duplicate name, a part that is its own ancestor, an unknown keyword...).
Anatomy parse_anatomy(const std::string& text, const std::string& path);
Anatomy load_anatomy(const std::string& path);

// Each part's anatomical direction from the parts' centres (any dimension): from the centre of
// the part it hangs from toward the part(s) hanging from it (a leaf: toward itself), or as the
// part's `axis` line says (the root). The same rule on the mesh and on the sketch keeps a
// part's axis meaning the same on both. A zero vector where the centres coincide.
template <class V>
std::vector<V> anatomical_directions(const Anatomy& a, const std::vector<V>& centre) {
  auto mean = [&](const std::vector<int>& list) {
    V m(0);
    for (int q : list) m += centre[q];
    return m / double(list.size());
  };
  std::vector<V> out(a.parts.size(), V(0));
  for (size_t p = 0; p < a.parts.size(); ++p) {
    const Part& part = a.parts[p];
    V from, to;
    if (!part.axis_from.empty()) from = mean(part.axis_from), to = mean(part.axis_to);
    else if (part.parent >= 0) from = centre[part.parent], to = part.children.empty() ? centre[p] : mean(part.children);
    else from = centre[p], to = part.children.empty() ? centre[p] : mean(part.children);
    out[p] = to - from;
  }
  return out;
}

// A label as users write it ("Upper Arm L", "upper-arm_l") in the form part names take
// ("upper_arm_l"): lower case, spaces, '-' and '.' as '_'.
std::string part_name_of(const std::string& label);
// The part named by a label as users write it, or -1.
int match_part(const Anatomy& a, const std::string& label);

}  // namespace scaffold::anatomy
