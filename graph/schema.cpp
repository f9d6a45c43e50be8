// scaffold — graph engine. SPDX-License-Identifier: MIT
// Schema builders, the node registry, the value-type registry and NodeContext's typed accessors.
#include "graph/schema.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "graph/atomic_file.h"

namespace scaffold::graph {

// ---- Literal ---------------------------------------------------------------------------------

static std::string number_text(double v, bool integer) {
  if (integer && std::abs(v) < 9e15) return std::to_string(static_cast<long long>(v));
  char buf[64];
  // Shortest round-trip form: "0.05", not "0.050000000000000003".
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a number, not an integer
  return s;
}

static std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default: out += c;
    }
  }
  return out + "\"";
}

std::string Literal::canonical() const {
  switch (kind) {
    case Kind::Number: return number_text(number, is_integer);
    case Kind::String: return quote(text);
    case Kind::Bool: return boolean ? "true" : "false";
    case Kind::List: {
      std::string s = "[";
      for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i].canonical();
      return s + "]";
    }
  }
  return "";
}

std::string Literal::describe() const {
  switch (kind) {
    case Kind::Number: return is_integer ? "integer " + canonical() : "number " + canonical();
    case Kind::String: return "string " + canonical();
    case Kind::Bool: return "boolean " + canonical();
    case Kind::List: return "list " + canonical();
  }
  return "";
}

std::string describe(ParamKind kind) {
  switch (kind) {
    case ParamKind::Number: return "number";
    case ParamKind::Integer: return "integer";
    case ParamKind::String: return "string";
    case ParamKind::Bool: return "boolean";
    case ParamKind::NumberList: return "list of numbers";
    case ParamKind::StringList: return "list of strings";
    case ParamKind::InputFile: return "input file path (string)";
    case ParamKind::OutputFile: return "output file path (string)";
  }
  return "";
}

// ---- NodeSchema ------------------------------------------------------------------------------

NodeSchema& NodeSchema::input(std::string name, std::string type, std::string doc) {
  inputs_.push_back({std::move(name), std::move(type), std::move(doc), false});
  return *this;
}
NodeSchema& NodeSchema::optional_input(std::string name, std::string type, std::string doc) {
  inputs_.push_back({std::move(name), std::move(type), std::move(doc), true});
  return *this;
}
NodeSchema& NodeSchema::output(std::string name, std::string type, std::string doc) {
  outputs_.push_back({std::move(name), std::move(type), std::move(doc), false});
  return *this;
}
static ParamDecl make_param(std::string name, ParamKind kind, std::optional<Literal> def, std::optional<Range> range,
                            std::vector<std::string> choices, std::string doc) {
  ParamDecl p;
  p.name = std::move(name);
  p.kind = kind;
  p.default_value = std::move(def);
  p.range = range;
  p.choices = std::move(choices);
  p.doc = std::move(doc);
  return p;
}

NodeSchema& NodeSchema::add_param(ParamDecl p) {
  params_.push_back(std::move(p));
  return *this;
}
NodeSchema& NodeSchema::number(std::string name, double def, Range range, std::string doc) {
  return add_param(make_param(std::move(name), ParamKind::Number, Literal::of_number(def, false), range, {}, std::move(doc)));
}
NodeSchema& NodeSchema::integer(std::string name, long long def, Range range, std::string doc) {
  return add_param(make_param(std::move(name), ParamKind::Integer, Literal::of_number(static_cast<double>(def), true), range, {},
                    std::move(doc)));
}
NodeSchema& NodeSchema::string(std::string name, std::string def, std::string doc) {
  return add_param(make_param(std::move(name), ParamKind::String, Literal::of_string(std::move(def)), std::nullopt, {},
                    std::move(doc)));
}
NodeSchema& NodeSchema::choice(std::string name, std::string def, std::vector<std::string> choices, std::string doc) {
  return add_param(make_param(std::move(name), ParamKind::String, Literal::of_string(std::move(def)), std::nullopt,
                    std::move(choices), std::move(doc)));
}
NodeSchema& NodeSchema::boolean(std::string name, bool def, std::string doc) {
  return add_param(make_param(std::move(name), ParamKind::Bool, Literal::of_bool(def), std::nullopt, {}, std::move(doc)));
}
NodeSchema& NodeSchema::number_list(std::string name, std::vector<double> def, Range item_range, std::string doc) {
  std::vector<Literal> items;
  for (double d : def) items.push_back(Literal::of_number(d, std::floor(d) == d));
  return add_param(make_param(std::move(name), ParamKind::NumberList, Literal::of_list(std::move(items)), item_range, {},
                    std::move(doc)));
}
NodeSchema& NodeSchema::string_list(std::string name, std::vector<std::string> def, std::string doc) {
  std::vector<Literal> items;
  for (auto& d : def) items.push_back(Literal::of_string(std::move(d)));
  return add_param(make_param(std::move(name), ParamKind::StringList, Literal::of_list(std::move(items)), std::nullopt, {}, std::move(doc)));
}
NodeSchema& NodeSchema::input_file(std::string name, std::string doc) {
  return add_param(make_param(std::move(name), ParamKind::InputFile, std::nullopt, std::nullopt, {}, std::move(doc)));
}
NodeSchema& NodeSchema::optional_input_file(std::string name, std::string doc) {
  ParamDecl p = make_param(std::move(name), ParamKind::InputFile, Literal::of_string(""), std::nullopt, {}, std::move(doc));
  p.optional_file = true;
  return add_param(std::move(p));
}
NodeSchema& NodeSchema::output_file(std::string name, std::string doc, std::vector<std::string> extensions) {
  ParamDecl p = make_param(std::move(name), ParamKind::OutputFile, std::nullopt, std::nullopt, {}, std::move(doc));
  p.extensions = std::move(extensions);
  return add_param(std::move(p));
}
NodeSchema& NodeSchema::resource_file(std::string name, std::string def, std::string ext, bool allow_none, std::string doc) {
  ParamDecl p = make_param(std::move(name), ParamKind::InputFile, Literal::of_string(std::move(def)), std::nullopt, {}, std::move(doc));
  p.resource_ext = std::move(ext);
  p.allow_none = allow_none;
  return add_param(std::move(p));
}

std::string data_dir() {
  if (const char* d = std::getenv("SCAFFOLD_DATA"); d && *d) return d;
  // An installed scaffold finds its data from where it is (bin/../share/scaffold/anatomy), so
  // that it needs no source tree; a built one, in the source tree it was built from.
  static const std::string found = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const fs::path installed = (exe.parent_path() / SCAFFOLD_INSTALLED_DATA).lexically_normal();
      if (fs::is_directory(installed, ec)) return installed.string();
    }
    return std::string(SCAFFOLD_DATA_DIR);
  }();
  return found;
}

NodeSchema& NodeSchema::compute(ComputeFn fn) {
  fn_ = std::move(fn);
  return *this;
}

template <class T>
static const T* find_named(const std::vector<T>& v, const std::string& n) {
  for (const auto& x : v)
    if (x.name == n) return &x;
  return nullptr;
}
const PortDecl* NodeSchema::find_input(const std::string& n) const { return find_named(inputs_, n); }
const PortDecl* NodeSchema::find_output(const std::string& n) const { return find_named(outputs_, n); }
const ParamDecl* NodeSchema::find_param(const std::string& n) const { return find_named(params_, n); }

// ---- Registries ------------------------------------------------------------------------------

Registry& Registry::global() {
  static Registry r;
  return r;
}
void Registry::add(const NodeSchema* schema) { schemas_[schema->name()] = schema; }
const NodeSchema* Registry::find(const std::string& name) const {
  auto it = schemas_.find(name);
  return it == schemas_.end() ? nullptr : it->second;
}
std::vector<const NodeSchema*> Registry::all() const {
  std::vector<const NodeSchema*> v;
  for (auto& [_, s] : schemas_) v.push_back(s);
  return v;
}

static std::map<std::string, ValueType, std::less<>>& value_types() {
  static std::map<std::string, ValueType, std::less<>> m;
  return m;
}
bool register_value_type(ValueType type) {
  auto name = type.name;
  value_types()[name] = std::move(type);
  return true;
}
const ValueType* find_value_type(std::string_view name) {
  auto it = value_types().find(name);
  return it == value_types().end() ? nullptr : &it->second;
}

// ---- NodeContext -----------------------------------------------------------------------------

double NodeContext::number(const std::string& name) const { return param_value(name).number; }
long long NodeContext::integer(const std::string& name) const {
  return static_cast<long long>(std::llround(param_value(name).number));
}
std::string NodeContext::string(const std::string& name) const { return param_value(name).text; }
bool NodeContext::boolean(const std::string& name) const { return param_value(name).boolean; }
std::vector<double> NodeContext::number_list(const std::string& name) const {
  std::vector<double> v;
  for (const auto& l : param_value(name).items) v.push_back(l.number);
  return v;
}
std::vector<std::string> NodeContext::string_list(const std::string& name) const {
  std::vector<std::string> v;
  for (const auto& l : param_value(name).items) v.push_back(l.text);
  return v;
}
// The checker has already resolved file parameters to absolute paths.
std::string NodeContext::input_file(const std::string& name) const { return param_value(name).text; }
std::string NodeContext::output_file(const std::string& name) const { return param_value(name).text; }

void NodeContext::set_output(const std::string& name, ValuePtr value) { put_output(name, std::move(value)); }

void NodeContext::write_output(const std::string& param, const std::string& bytes,
                               const std::vector<std::pair<std::string, std::string>>& beside) {
  const std::string path = output_file(param);
  // Beside the file the output is: where a link at its path points (out/hero.obj linked into a
  // game's assets), so that the .mtl and textures it names by file name are found beside it there.
  const std::filesystem::path folder = beside.empty() ? std::filesystem::path() : std::filesystem::path(written_path(path)).parent_path();
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& [name, content] : beside) {
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos)
      throw std::logic_error("write_output: '" + name + "' is not a file name");
    files.emplace_back((folder / name).string(), content);
  }
  files.emplace_back(path, bytes);
  std::vector<std::pair<std::string, std::string>> hashed;
  for (const auto& [file, content] : files) hashed.emplace_back(file, hash_hex(content));
  claim_files(hashed);
  std::vector<std::string> targets;
  for (const auto& [file, content] : files) targets.push_back(file);
  remove_stale_temporaries(targets);
  write_files_atomically(files);
  for (const auto& [file, hash] : hashed) record_written(file, hash);
}

}  // namespace scaffold::graph
