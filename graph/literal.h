// scaffold — graph engine. SPDX-License-Identifier: MIT
// Literal parameter values as written in a graph file: numbers, strings, booleans and lists.
#pragma once

#include <string>
#include <vector>

namespace scaffold::graph {

struct Literal {
  enum class Kind { Number, String, Bool, List };
  Kind kind = Kind::Number;
  double number = 0;
  bool is_integer = false;  // written without '.' or exponent
  std::string text;         // String
  bool boolean = false;     // Bool
  std::vector<Literal> items;

  static Literal of_number(double v, bool integer) {
    Literal l;
    l.kind = Kind::Number;
    l.number = v;
    l.is_integer = integer;
    return l;
  }
  static Literal of_string(std::string s) {
    Literal l;
    l.kind = Kind::String;
    l.text = std::move(s);
    return l;
  }
  static Literal of_bool(bool b) {
    Literal l;
    l.kind = Kind::Bool;
    l.boolean = b;
    return l;
  }
  static Literal of_list(std::vector<Literal> items) {
    Literal l;
    l.kind = Kind::List;
    l.items = std::move(items);
    return l;
  }
  // The canonical text form: what `show` prints and what the cache key hashes. Numbers are
  // printed with the fewest digits that read back to the same double, so 0.05 stays "0.05".
  std::string canonical() const;
  // "number", "integer", "string", "boolean", "list": for type-mismatch messages.
  std::string describe() const;
  bool operator==(const Literal& o) const { return canonical() == o.canonical(); }
};

}  // namespace scaffold::graph
