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

struct Anatomy {
  std::string name, path;
  std::vector<Part> parts;
  std::vector<int> fit_top, fit_bottom, fit_center;
  int find(const std::string& part) const;
  int root() const;
};

// Parses an anatomy file. Throws std::runtime_error "path:line: message" (an unknown part, a
// duplicate name, a part that is its own ancestor, an unknown keyword...).
Anatomy parse_anatomy(const std::string& text, const std::string& path);
Anatomy load_anatomy(const std::string& path);

// The part named by a label as users write it ("Upper Arm L", "upper-arm_l"), or -1.
int match_part(const Anatomy& a, const std::string& label);

}  // namespace scaffold::anatomy
