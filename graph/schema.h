// scaffold — graph engine. SPDX-License-Identifier: MIT
// Node schemas: each node type declares, in one place, its name, schema version, typed inputs,
// outputs and parameters with defaults, ranges and a one-line doc, plus the function that
// computes it. The checker, `scaffold nodes`, docs/nodes.md and the cache key all read this.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "graph/literal.h"
#include "graph/value.h"

namespace scaffold::graph {

enum class ParamKind {
  Number,      // a double
  Integer,     // a whole number
  String,      // free text, or one of `choices`
  Bool,
  NumberList,  // a list of numbers, e.g. divisions = [5, 5, 2]
  StringList,  // a list of strings, e.g. props = ["Axe", "Shield"]
  InputFile,   // a path the node reads: its content goes into the cache key
  OutputFile,  // a path a sink writes atomically
};
std::string describe(ParamKind kind);

struct Range {
  double lo, hi;
};

struct PortDecl {
  std::string name, type, doc;
  bool optional = false;
};

struct ParamDecl {
  std::string name;
  ParamKind kind = ParamKind::Number;
  std::optional<Literal> default_value;  // none: the parameter is required
  std::optional<Range> range;            // numbers, integers and each list item
  std::vector<std::string> choices;      // strings: the allowed values, if limited
  std::string doc;
  bool optional_file = false;            // InputFile that may be left empty ("")
  // InputFile naming a shipped data file: a bare name ("humanoid16") resolves to
  // <data dir>/<name><resource_ext>; "none" stays "none" when allow_none.
  std::string resource_ext;
  bool allow_none = false;
  // OutputFile: the extensions the node writes (".glb", ...), lower case; empty: any.
  std::vector<std::string> extensions;
};

// Where shipped data files live: $SCAFFOLD_DATA, else the folder compiled in.
std::string data_dir();

class NodeContext;
using ComputeFn = std::function<void(NodeContext&)>;

class NodeSchema {
 public:
  NodeSchema(std::string name, int version, std::string doc)
      : name_(std::move(name)), version_(version), doc_(std::move(doc)) {}

  NodeSchema& input(std::string name, std::string type, std::string doc);
  NodeSchema& optional_input(std::string name, std::string type, std::string doc);
  NodeSchema& output(std::string name, std::string type, std::string doc);
  NodeSchema& number(std::string name, double def, Range range, std::string doc);
  NodeSchema& integer(std::string name, long long def, Range range, std::string doc);
  NodeSchema& string(std::string name, std::string def, std::string doc);
  NodeSchema& choice(std::string name, std::string def, std::vector<std::string> choices, std::string doc);
  NodeSchema& boolean(std::string name, bool def, std::string doc);
  NodeSchema& number_list(std::string name, std::vector<double> def, Range item_range, std::string doc);
  NodeSchema& string_list(std::string name, std::vector<std::string> def, std::string doc);
  NodeSchema& input_file(std::string name, std::string doc);            // required
  NodeSchema& optional_input_file(std::string name, std::string doc);   // may be ""
  // Required. `extensions`: the formats the node writes, by extension (".png"); a path with any
  // other is an error when the graph is checked, before anything runs.
  NodeSchema& output_file(std::string name, std::string doc, std::vector<std::string> extensions = {});
  // A file that may be named by a bare name of a shipped one (see ParamDecl::resource_ext).
  NodeSchema& resource_file(std::string name, std::string def, std::string ext, bool allow_none, std::string doc);
  NodeSchema& compute(ComputeFn fn);
  // The node may read files its parameters do not name, found as it computes (the textures and
  // .mtl beside a mesh), and says so with NodeContext::note_read: their content goes into its key
  // from the next run on, so that editing one recomputes the node.
  NodeSchema& reads_more_files() {
    reads_more_files_ = true;
    return *this;
  }
  bool discovers_reads() const { return reads_more_files_; }

  const std::string& name() const { return name_; }
  int version() const { return version_; }
  const std::string& doc() const { return doc_; }
  const std::vector<PortDecl>& inputs() const { return inputs_; }
  const std::vector<PortDecl>& outputs() const { return outputs_; }
  const std::vector<ParamDecl>& params() const { return params_; }
  const ComputeFn& fn() const { return fn_; }
  const PortDecl* find_input(const std::string& n) const;
  const PortDecl* find_output(const std::string& n) const;
  const ParamDecl* find_param(const std::string& n) const;
  // A node with no outputs only writes files: it is a sink wherever it stands.
  bool is_sink() const { return outputs_.empty(); }

 private:
  NodeSchema& add_param(ParamDecl p);
  std::string name_;
  int version_;
  std::string doc_;
  std::vector<PortDecl> inputs_, outputs_;
  std::vector<ParamDecl> params_;
  ComputeFn fn_;
  bool reads_more_files_ = false;
};

// The registry of node types. Node files register themselves with a static NodeRegistration.
class Registry {
 public:
  static Registry& global();
  void add(const NodeSchema* schema);
  const NodeSchema* find(const std::string& name) const;
  std::vector<const NodeSchema*> all() const;  // sorted by name

 private:
  std::map<std::string, const NodeSchema*> schemas_;
};

struct NodeRegistration {
  explicit NodeRegistration(const NodeSchema& (*schema)()) { Registry::global().add(&schema()); }
};

// What a node throws when its input is bad. `subject` names the part, zone, element or file
// the problem is about, so the message can point at it.
struct NodeError : std::runtime_error {
  explicit NodeError(const std::string& message) : std::runtime_error(message) {}
};

// What a node sees while it computes: its declared inputs and parameters, nothing more, so it
// cannot depend on something the cache key forgot.
class NodeContext {
 public:
  virtual ~NodeContext() = default;

  template <class T>
  std::shared_ptr<const T> input(const std::string& name) const {
    ValuePtr v = input_value(name);
    if (!v) return nullptr;
    auto typed = std::dynamic_pointer_cast<const T>(v);
    if (!typed) throw NodeError("input '" + name + "' holds a " + std::string(v->type_name()));
    return typed;
  }
  bool has_input(const std::string& name) const { return input_value(name) != nullptr; }

  double number(const std::string& name) const;
  long long integer(const std::string& name) const;
  std::string string(const std::string& name) const;  // strings and choices
  bool boolean(const std::string& name) const;
  std::vector<double> number_list(const std::string& name) const;
  std::vector<std::string> string_list(const std::string& name) const;
  // Absolute path of an InputFile parameter ("" when an optional file is not given).
  std::string input_file(const std::string& name) const;
  // Absolute path of an OutputFile parameter.
  std::string output_file(const std::string& name) const;

  void set_output(const std::string& name, ValuePtr value);
  // Writes the bytes to an OutputFile parameter's path atomically; leaves the file untouched
  // (same mtime) when it already holds these bytes. `beside`: files that go with it (an OBJ's
  // .mtl and textures, an FBX's textures), each (a file name, no folder; its bytes), into the same
  // folder; the output and these are written as one (write_files_atomically: all or none, these
  // first, so that the output never names a file not yet there), and a cached run checks that
  // each is still there as written, like the output itself.
  void write_output(const std::string& param, const std::string& bytes,
                    const std::vector<std::pair<std::string, std::string>>& beside = {});
  // Called by write_output with every file it is about to write and its bytes' hash, before any is
  // touched: throws if another node of the run writes one of them (the evaluator's check that two
  // sinks do not write one file, a texture beside an OBJ named as another sink's picture).
  virtual void claim_files(const std::vector<std::pair<std::string, std::string>>& files) { (void)files; }
  // A file the node read, or looked for and did not find, beyond those its parameters name (a
  // texture beside a mesh): a later run recomputes the node when it changes, appears or vanishes,
  // and `scaffold deps` and `--watch` list it. For node types declared reads_more_files().
  virtual void note_read(const std::string& path) { (void)path; }
  // A problem the user can live with; `--strict` makes it fail the run.
  virtual void warn(const std::string& message) = 0;
  // Progress in [0, 1] for long nodes; shown on a terminal only.
  virtual void progress(double fraction) { (void)fraction; }

  // A value the node derives from some of its inputs and parameters only, kept in the cache
  // across runs like a node's output: `make` runs only when no value is stored for exactly these
  // inputs' and parameters' values (and this node type and version). A warp's per-vertex binding
  // is one: a sketch edit changes the target, not what the binding reads. T must be a registered
  // value type.
  template <class T>
  std::shared_ptr<const T> memo(const std::string& name, const std::vector<std::string>& inputs, const std::vector<std::string>& params,
                                const std::function<std::shared_ptr<const T>()>& make) {
    ValuePtr v = memo_value(name, inputs, params, [&]() -> ValuePtr { return make(); });
    auto typed = std::dynamic_pointer_cast<const T>(v);
    if (!typed) throw std::logic_error("memo '" + name + "' holds a " + std::string(v ? v->type_name() : "null"));
    return typed;
  }

 protected:
  virtual ValuePtr input_value(const std::string& name) const = 0;
  virtual const Literal& param_value(const std::string& name) const = 0;
  virtual void put_output(const std::string& name, ValuePtr value) = 0;
  virtual void record_written(const std::string& path, const std::string& content_hash) = 0;
  virtual ValuePtr memo_value(const std::string& name, const std::vector<std::string>& inputs, const std::vector<std::string>& params,
                              const std::function<ValuePtr()>& make) = 0;
};

}  // namespace scaffold::graph
