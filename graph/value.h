// scaffold — graph engine. SPDX-License-Identifier: MIT
// Values that flow between nodes. A value is immutable once a node has produced it and is
// shared by pointer between every consumer, never copied. Each value type registers a name and a
// deserialiser so that the disk cache can store and restore it without knowing what it holds.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "graph/serialize.h"

namespace scaffold::graph {

class Value {
 public:
  virtual ~Value() = default;
  // The registered type name, as graph files and `scaffold nodes` show it ("Mesh", "Outlines").
  virtual std::string_view type_name() const = 0;
  // A stable byte form for the disk cache; the registered deserialiser reads it back.
  virtual void serialize(Writer& out) const = 0;
};
using ValuePtr = std::shared_ptr<const Value>;

struct ValueType {
  std::string name;
  std::string doc;
  std::function<ValuePtr(Reader&)> deserialize;
};

// Registers a value type; called from static initialisers, one per type.
bool register_value_type(ValueType type);
const ValueType* find_value_type(std::string_view name);

// Convenience for a value type T with `static constexpr std::string_view kTypeName`,
// `static std::shared_ptr<const T> deserialize(Reader&)` and a doc string.
template <class T>
bool register_value_type_of(std::string doc) {
  return register_value_type(ValueType{std::string(T::kTypeName), std::move(doc),
                                       [](Reader& in) -> ValuePtr { return T::deserialize(in); }});
}

}  // namespace scaffold::graph
