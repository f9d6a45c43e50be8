// scaffold — anatomy library. SPDX-License-Identifier: MIT
// Anatomy files: the parts of a kind of character and how they hang together, as data a TD
// edits (docs/anatomy.md). A creature is a new file, no code change.
#pragma once

#include <cstdint>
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
  // The nearest centre part `part` hangs from (the spine part a limb's side is judged against);
  // -1 if none.
  int spine_of(int part) const;
  // The part a rig's bone drives, by the first pattern that matches it; -1 if none does.
  int part_of_bone(const std::string& bone_name) const;
};

// Parses an anatomy file. Throws std::runtime_error "path:line: message" (an unknown part, a
// duplicate name, a part that is its own ancestor, an unknown keyword...).
Anatomy parse_anatomy(const std::string& text, const std::string& path);
Anatomy load_anatomy(const std::string& path);

// A part's anatomical direction runs from the mean centre of the parts `from` to that of the
// parts `to`: from the part it hangs from toward the part(s) hanging from it (a leaf: toward
// itself), or as the part's `axis` line says (the root).
struct Axis {
  std::vector<uint16_t> from, to;
};
std::vector<Axis> anatomical_axes(const Anatomy& a);

// The sided parts that lie across the body, when most do: by each part's x in a front view
// (`x[p]`, NaN where a part is not there; the character's left is at larger x), those whose x is
// on the other side of their spine part's from their side, if they are four or more and three
// quarters of the sided parts counted (`counted[p]`; every sided part there, if empty). Else
// none: a pose takes a limb or two across, and most of them across is the file's sides, not the
// pose (labels for the viewer's sides; a mesh that faces away).
std::vector<std::string> limbs_across(const Anatomy& a, const std::vector<double>& x, const std::vector<bool>& counted = {});

// "a, b and c".
std::string listed(const std::vector<std::string>& names);

// Each part's direction along its axis from the parts' centres (any dimension); a zero vector
// where the centres coincide. The same rule on the mesh and on the sketch keeps a part's axis
// meaning the same on both.
template <class V>
std::vector<V> directions_along(const std::vector<Axis>& axes, const std::vector<V>& centre) {
  auto mean = [&](const std::vector<uint16_t>& list) {
    V m(0);
    for (uint16_t q : list) m += centre[q];
    return m / double(list.size());
  };
  std::vector<V> out;
  out.reserve(axes.size());
  for (const Axis& x : axes) out.push_back(mean(x.to) - mean(x.from));
  return out;
}
template <class V>
std::vector<V> anatomical_directions(const Anatomy& a, const std::vector<V>& centre) {
  return directions_along(anatomical_axes(a), centre);
}

// A label as users write it ("Upper Arm L", "upper-arm_l") in the form part names take
// ("upper_arm_l"): lower case, spaces, '-' and '.' as '_'.
std::string part_name_of(const std::string& label);
// The part named by a label as users write it, or -1.
int match_part(const Anatomy& a, const std::string& label);

}  // namespace scaffold::anatomy
