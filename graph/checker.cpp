// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/checker.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>

#include "graph/atomic_file.h"

namespace scaffold::graph {
namespace fs = std::filesystem;

namespace {

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string n = nearest(word, candidates);
  return n.empty() ? "" : "did you mean '" + n + "'?";
}

std::string node_label(const ResolvedNode& n) {
  return n.schema ? n.schema->name() + " '" + n.name + "'" : "'" + n.name + "'";
}

// Checks one literal against a parameter declaration; returns the error message, or "".
std::string check_literal(const ParamDecl& p, const Literal& v) {
  auto in_range = [&](double x) -> std::string {
    if (p.range && (x < p.range->lo || x > p.range->hi)) {
      Literal lo = Literal::of_number(p.range->lo, p.kind == ParamKind::Integer || std::floor(p.range->lo) == p.range->lo);
      Literal hi = Literal::of_number(p.range->hi, p.kind == ParamKind::Integer || std::floor(p.range->hi) == p.range->hi);
      return "value " + Literal::of_number(x, std::floor(x) == x).canonical() + " is out of range [" + lo.canonical() + ", " +
             hi.canonical() + "]";
    }
    return "";
  };
  switch (p.kind) {
    case ParamKind::Number:
      if (v.kind != Literal::Kind::Number) return "type mismatch: expected number, found " + v.describe();
      return in_range(v.number);
    case ParamKind::Integer:
      if (v.kind != Literal::Kind::Number || std::floor(v.number) != v.number)
        return "type mismatch: expected integer, found " + v.describe();
      return in_range(v.number);
    case ParamKind::Bool:
      if (v.kind != Literal::Kind::Bool) return "type mismatch: expected boolean, found " + v.describe();
      return "";
    case ParamKind::String:
    case ParamKind::InputFile:
    case ParamKind::OutputFile:
      if (v.kind != Literal::Kind::String) return "type mismatch: expected " + describe(p.kind) + ", found " + v.describe();
      if (!p.choices.empty() && std::find(p.choices.begin(), p.choices.end(), v.text) == p.choices.end()) {
        std::string all;
        for (const auto& c : p.choices) all += (all.empty() ? "" : ", ") + c;
        std::string msg = "value \"" + v.text + "\" is not one of " + all;
        const std::string hint = nearest(v.text, p.choices);
        return hint.empty() ? msg : msg + "; did you mean '" + hint + "'?";
      }
      if (p.kind == ParamKind::OutputFile && v.text.empty()) return "an output path cannot be empty";
      if (p.kind == ParamKind::OutputFile && !p.extensions.empty()) {
        const std::string ext = lower_extension(v.text);
        if (std::find(p.extensions.begin(), p.extensions.end(), ext) == p.extensions.end()) {
          std::string all;
          for (size_t k = 0; k < p.extensions.size(); ++k)
            all += (k == 0 ? "" : k + 1 == p.extensions.size() ? " or " : ", ") + p.extensions[k];
          return (ext.empty() ? std::string("the path has no extension") : "'" + ext + "' is not a format it writes") + "; use " + all;
        }
      }
      if (p.kind == ParamKind::InputFile && !p.optional_file && v.text.empty()) return "a file path cannot be empty";
      return "";
    case ParamKind::NumberList:
      if (v.kind != Literal::Kind::List)
        return "type mismatch: expected list of numbers, found " + v.describe() +
               // As a shell passes `--set to.divisions=5,5,2`: a list is written in brackets.
               (v.kind == Literal::Kind::String && v.text.find(',') != std::string::npos ? "; write a list in brackets: [" + v.text + "]" : "");
      for (const auto& item : v.items) {
        if (item.kind != Literal::Kind::Number) return "type mismatch: expected list of numbers, found " + item.describe() + " in the list";
        if (std::string r = in_range(item.number); !r.empty()) return r;
      }
      return "";
    case ParamKind::StringList:
      if (v.kind != Literal::Kind::List) return "type mismatch: expected list of strings, found " + v.describe();
      for (const auto& item : v.items)
        if (item.kind != Literal::Kind::String) return "type mismatch: expected list of strings, found " + item.describe() + " in the list";
      return "";
  }
  return "";
}

// Replaces each $NAME and ${NAME} in `text` by the environment variable's value, as a shell
// would (a studio's project roots: `$PROJECT/assets/hero.fbx`); $$ is a $, and a $ followed by
// anything else stays as it is. Returns the name of the first variable that is not set (or is
// empty), or "". By hand: POSIX wordexp() also splits words at spaces (a path with a space
// becomes two), globs and reads ~user, and only its flags keep it from running commands.
std::string expand_variables(std::string& text) {
  if (text.find('$') == std::string::npos) return "";
  auto name_char = [](char c, bool first) {
    const auto u = static_cast<unsigned char>(c);
    return c == '_' || std::isalpha(u) || (!first && std::isdigit(u));
  };
  std::string out;
  for (size_t i = 0; i < text.size();) {
    if (text[i] != '$' || i + 1 == text.size()) {
      out += text[i++];
      continue;
    }
    if (text[i + 1] == '$') {  // $$: a $ itself
      out += '$';
      i += 2;
      continue;
    }
    const bool braced = text[i + 1] == '{';
    const size_t from = i + (braced ? 2 : 1);
    size_t end = from;
    while (end < text.size() && name_char(text[end], end == from)) ++end;
    if (end == from || (braced && (end == text.size() || text[end] != '}'))) {
      out += text[i++];
      continue;
    }
    const std::string name = text.substr(from, end - from);
    const char* value = std::getenv(name.c_str());
    if (!value || !*value) return name;
    out += value;
    i = end + (braced ? 1 : 0);
  }
  text = out;
  return "";
}

// A relative path given with --set is taken from the graph's folder, as in the graph file; one
// typed at a shell (a loop over `sketches/*.svg`) may mean the current folder. Where the file is
// not where it is taken from but is in the current folder, says so (the run would fail at the
// node, with "no such file" alone); "" otherwise.
std::string only_in_current_folder(const std::string& typed, const std::string& resolved) {
  if (typed.empty() || typed.find('$') != std::string::npos || typed[0] == '~' || !fs::path(typed).is_relative()) return "";
  std::error_code ec;
  if (fs::exists(resolved, ec)) return "";
  const fs::path here = fs::absolute(typed, ec).lexically_normal();
  if (ec || !fs::exists(here, ec) || here == fs::path(resolved)) return "";
  return "'" + typed + "' is taken from the graph's folder, as a path in the graph is, and there is no " + resolved +
         "; the file is in the current folder: give its whole path, " + here.string();
}

// Makes a file parameter absolute: relative paths against the graph's folder, bare names of
// shipped data files against the data folder. Returns an error message, or "".
std::string resolve_path(const ParamDecl& p, Literal& v, const std::string& graph_dir, Variables variables) {
  if ((p.kind != ParamKind::InputFile && p.kind != ParamKind::OutputFile) || v.text.empty()) return "";
  if (std::string unset = expand_variables(v.text); !unset.empty() && variables == Variables::MustBeSet)
    return "'" + v.text + "' names the environment variable $" + unset + ", which is not set: set it, or give the whole path";
  if (!p.resource_ext.empty()) {
    if (p.allow_none && v.text == "none") return "";
    const bool bare = v.text.find('/') == std::string::npos && v.text.find('.') == std::string::npos;
    if (bare) {
      const fs::path shipped = fs::path(data_dir()) / (v.text + p.resource_ext);
      std::error_code ec;
      if (!fs::exists(shipped, ec)) {
        std::vector<std::string> names;
        for (auto it = fs::directory_iterator(data_dir(), ec); !ec && it != fs::directory_iterator(); it.increment(ec))
          if (it->path().extension() == p.resource_ext) names.push_back(it->path().stem().string());
        std::sort(names.begin(), names.end());
        std::string list;
        for (const auto& nm : names) list += (list.empty() ? "" : ", ") + nm;
        const std::string near = nearest(v.text, names);
        return "no shipped " + p.resource_ext.substr(1) + " named '" + v.text + "' (shipped: " + list + ")" +
               (near.empty() ? "" : "; did you mean '" + near + "'?");
      }
      v.text = shipped.lexically_normal().string();
      return "";
    }
  }
  // A leading ~ is the home folder, as a shell reads it where the path is typed: a path copied
  // from a terminal means that, not a folder named "~" beside the graph.
  if (v.text == "~" || v.text.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    if (!home || !*home) return "'" + v.text + "' begins with ~, the home folder, but $HOME is not set: give the whole path";
    v.text = std::string(home) + v.text.substr(1);
  } else if (v.text[0] == '~') {
    return "'" + v.text + "': a path may begin with ~/ (your home folder), but not with ~name; give the whole path";
  }
  fs::path path(v.text);
  if (path.is_relative()) path = fs::path(graph_dir) / path;
  v.text = path.lexically_normal().string();
  return "";
}

}  // namespace

std::optional<Override> parse_override(const std::string& text, Diagnostics& diags) {
  SourceFile src{"--set", text};
  const size_t eq = text.find('=');
  const size_t dot = text.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
    diags.error(src, Loc{1, 1, static_cast<int>(text.size()), 0}, "expected name.param=value, found '" + text + "'");
    return std::nullopt;
  }
  // The value is parsed on its own, with positions shifted so errors point into the whole text.
  SourceFile value_src{"--set", std::string(eq + 1, ' ') + text.substr(eq + 1)};
  if (eq + 1 == text.size()) {
    diags.error(src, Loc{1, static_cast<int>(eq) + 1, 1, eq}, "no value after '=' in '" + text + "'");
    return std::nullopt;
  }
  auto value = parse_value(value_src, diags);
  if (!value) return std::nullopt;
  Override o;
  o.node = text.substr(0, dot);
  o.param = text.substr(dot + 1, eq - dot - 1);
  o.value = *value;
  o.src = SourceFile{"--set", text};
  return o;
}

std::optional<ResolvedGraph> check_graph(const GraphAst& ast, const std::vector<Override>& overrides,
                                         Diagnostics& diags, const std::vector<std::string>& targets, Variables variables) {
  const SourceFile& src = ast.src;
  ResolvedGraph g;
  g.path = src.path;
  std::error_code ec;
  // The folder of the graph made absolute (not the folder part made absolute: for a graph in the
  // current folder that is empty, and its paths stayed relative).
  g.dir = fs::absolute(fs::path(src.path), ec).parent_path().lexically_normal().string();
  g.src = src;

  if (!ast.format) {
    diags.error(src, Loc{1, 1, 1, 0}, "the graph file must start with the version line 'format = 1'");
  } else if (*ast.format != 1) {
    diags.error(src, ast.format_loc, "unsupported graph format " + Literal::of_number(*ast.format, true).canonical(),
                "this scaffold reads format 1");
  }

  const auto& registry = Registry::global();
  std::vector<std::string> type_names;
  for (const auto* s : registry.all()) type_names.push_back(s->name());

  // Pass 1: names and types, so that references can be resolved in any statement order.
  std::vector<const Statement*> stmts;
  for (const auto& st : ast.statements) {
    ResolvedNode n;
    n.bound = !st.name.empty();
    n.name = st.label();
    n.loc = n.bound ? st.name_loc : st.call.type_loc;
    n.schema = registry.find(st.call.type);
    if (!n.schema)
      diags.error(src, st.call.type_loc, "unknown node type '" + st.call.type + "'", did_you_mean(st.call.type, type_names));
    if (g.by_name.count(n.name)) {
      const auto& first = g.nodes[g.by_name[n.name]];
      diags.error(src, n.loc, "duplicate name '" + n.name + "'",
                  "it is first defined on line " + std::to_string(first.loc.line));
      continue;
    }
    g.by_name[n.name] = static_cast<int>(g.nodes.size());
    g.nodes.push_back(std::move(n));
    stmts.push_back(&st);
  }
  // What a reference may name (a bound node), and what an override may (any node, a bare sink by
  // its Type@LINE label).
  std::vector<std::string> node_names, labels;
  for (const auto& n : g.nodes) {
    if (n.bound) node_names.push_back(n.name);
    labels.push_back(n.name);
  }

  // Overrides replace (or add) one argument of a node, named or a bare sink.
  struct Given {
    std::string key;
    Loc key_loc;
    Expr value;
    const SourceFile* src;
  };
  std::vector<std::vector<Given>> given(g.nodes.size());
  for (size_t i = 0; i < g.nodes.size(); ++i)
    for (const auto& a : stmts[i]->call.args) {
      bool dup = false;
      for (const auto& prev : given[i])
        if (prev.key == a.key) dup = true;
      if (dup) {
        diags.error(src, a.key_loc, "argument '" + a.key + "' is given twice");
        continue;
      }
      given[i].push_back({a.key, a.key_loc, a.value, &src});
    }
  for (const auto& o : overrides) {
    const int idx = g.find(o.node);
    if (idx < 0) {
      diags.error(o.src, Loc{1, 1, static_cast<int>(o.node.size()), 0}, "--set names no node '" + o.node + "'",
                  did_you_mean(o.node, labels));
      continue;
    }
    g.nodes[idx].overridden.push_back(o.src.text);
    bool replaced = false;
    for (auto& gv : given[idx])
      if (gv.key == o.param) gv.value = o.value, gv.src = &o.src, replaced = true;
    if (!replaced) given[idx].push_back({o.param, Loc{1, static_cast<int>(o.node.size()) + 2, static_cast<int>(o.param.size()), 0}, o.value, &o.src});
  }

  // Pass 2: arguments.
  struct Site {
    int node;
    const SourceFile* src;
    Loc loc;
    std::string path;  // as resolved, for messages
  };
  // By the file a path names (file_key), so that two paths of one file, through a symbolic link,
  // are one.
  std::map<std::string, std::vector<Site>> writers;               // output file -> the nodes that write it
  std::map<std::string, std::pair<int, std::string>> readers;     // input file -> the first node that reads it, and its path
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    ResolvedNode& n = g.nodes[i];
    if (!n.schema) continue;
    const NodeSchema& s = *n.schema;
    n.sink = !n.bound || s.is_sink();
    std::vector<std::string> arg_names;
    for (const auto& p : s.inputs()) arg_names.push_back(p.name);
    for (const auto& p : s.params()) arg_names.push_back(p.name);
    std::set<std::string> seen;

    for (const auto& a : given[i]) {
      const SourceFile& asrc = *a.src;
      seen.insert(a.key);
      if (const PortDecl* in = s.find_input(a.key)) {
        if (a.value.kind != Expr::Kind::Ref) {
          diags.error(asrc, a.value.loc,
                      node_label(n) + ": input '" + a.key + "': type mismatch: expected " + in->type +
                          " (a reference to a node), found " + a.value.literal.describe());
          continue;
        }
        const int up = g.find(a.value.ref_name);
        if (up < 0 || !g.nodes[up].bound) {
          diags.error(asrc, a.value.loc, node_label(n) + ": input '" + a.key + "' refers to unknown name '" + a.value.ref_name + "'",
                      did_you_mean(a.value.ref_name, node_names));
          continue;
        }
        const ResolvedNode& u = g.nodes[up];
        if (!u.schema) continue;  // already reported
        const auto& outs = u.schema->outputs();
        const PortDecl* port = nullptr;
        if (a.value.ref_port.empty()) {
          if (outs.empty()) {
            diags.error(asrc, a.value.loc, node_label(n) + ": input '" + a.key + "': '" + u.name + "' (" + u.schema->name() + ") has no outputs");
            continue;
          }
          if (outs.size() > 1) {
            std::string list;
            for (const auto& o : outs) list += (list.empty() ? "" : ", ") + u.name + "." + o.name;
            diags.error(asrc, a.value.loc, node_label(n) + ": input '" + a.key + "': '" + u.name + "' has several outputs",
                        "name one: " + list);
            continue;
          }
          port = &outs[0];
        } else {
          port = u.schema->find_output(a.value.ref_port);
          if (!port) {
            std::vector<std::string> names;
            for (const auto& o : outs) names.push_back(o.name);
            diags.error(asrc, a.value.loc, node_label(n) + ": '" + u.name + "' (" + u.schema->name() + ") has no output '" + a.value.ref_port + "'",
                        did_you_mean(a.value.ref_port, names));
            continue;
          }
        }
        if (port->type != in->type) {
          diags.error(asrc, a.value.loc,
                      node_label(n) + ": input '" + a.key + "': type mismatch: expected " + in->type + ", found " + port->type +
                          " (from '" + u.name + (a.value.ref_port.empty() ? "" : "." + a.value.ref_port) + "')");
          continue;
        }
        n.inputs[a.key] = InputBinding{up, port->name};
        n.arg_locs[a.key] = a.value.loc;
      } else if (const ParamDecl* p = s.find_param(a.key)) {
        if (a.value.kind == Expr::Kind::Ref) {
          const int up = g.find(a.value.ref_name);
          std::string found = up >= 0 && g.nodes[up].schema ? "a reference to '" + a.value.ref_name + "' (" + g.nodes[up].schema->name() + ")"
                                                            : "the bare word '" + a.value.ref_name + "'";
          std::string hint = p->kind == ParamKind::String || p->kind == ParamKind::InputFile || p->kind == ParamKind::OutputFile
                                 ? "write it in quotes: \"" + a.value.ref_name + "\""
                                 : "";
          diags.error(asrc, a.value.loc, node_label(n) + ": parameter '" + a.key + "': type mismatch: expected " + describe(p->kind) + ", found " + found, hint);
          continue;
        }
        if (std::string err = check_literal(*p, a.value.literal); !err.empty()) {
          diags.error(asrc, a.value.loc, node_label(n) + ": parameter '" + a.key + "': " + err);
          continue;
        }
        Literal v = a.value.literal;
        if (p->kind == ParamKind::Integer) v.is_integer = true;
        if (p->kind == ParamKind::Number) v.is_integer = false;
        if (std::string err = resolve_path(*p, v, g.dir, variables); !err.empty()) {
          diags.error(asrc, a.value.loc, node_label(n) + ": parameter '" + a.key + "': " + err);
          continue;
        }
        if (&asrc != &src && p->kind == ParamKind::InputFile) {
          if (std::string err = only_in_current_folder(a.value.literal.text, v.text); !err.empty()) {
            diags.error(asrc, a.value.loc, node_label(n) + ": parameter '" + a.key + "': " + err);
            continue;
          }
        }
        if (p->kind == ParamKind::OutputFile) writers[file_key(v.text)].push_back({static_cast<int>(i), a.src, a.value.loc, v.text});
        if (p->kind == ParamKind::InputFile && !v.text.empty() && !(p->allow_none && v.text == "none"))
          readers.emplace(file_key(v.text), std::make_pair(static_cast<int>(i), v.text));
        n.params[a.key] = v;
        n.arg_locs[a.key] = a.value.loc;
      } else {
        diags.error(asrc, a.key_loc, node_label(n) + ": parameter '" + a.key + "' does not exist", did_you_mean(a.key, arg_names));
      }
    }
    for (const auto& in : s.inputs())
      if (!in.optional && !seen.count(in.name))
        diags.error(src, stmts[i]->call.type_loc, node_label(n) + ": missing required input '" + in.name + "' (" + in.type + ")");
    for (const auto& p : s.params()) {
      if (seen.count(p.name)) continue;
      if (!p.default_value) {
        diags.error(src, stmts[i]->call.type_loc, node_label(n) + ": missing required parameter '" + p.name + "' (" + describe(p.kind) + ")");
        continue;
      }
      Literal v = *p.default_value;
      if (std::string err = resolve_path(p, v, g.dir, variables); !err.empty())
        diags.error(src, stmts[i]->call.type_loc, node_label(n) + ": parameter '" + p.name + "' (default): " + err);
      if (p.kind == ParamKind::InputFile && !v.text.empty() && !(p.allow_none && v.text == "none"))
        readers.emplace(file_key(v.text), std::make_pair(static_cast<int>(i), v.text));
      n.params[p.name] = v;
    }
  }

  // One writer per file: two sinks writing one path would race under -j, and each rerun would
  // find the other's bytes there and write it again.
  // Nor a file it reads: it would overwrite its own input (a character's only mesh, say), and
  // each run would start from the last one's output.
  // A path that names the file through a link says the other's path too.
  auto as = [](const std::string& path, const std::string& other) { return other == path ? std::string() : " as " + other; };
  for (const auto& [file, sites] : writers)
    if (auto r = readers.find(file); r != readers.end()) {
      const auto& [reader, read_as] = r->second;
      diags.error(*sites[0].src, sites[0].loc,
                  node_label(g.nodes[sites[0].node]) + ": " + sites[0].path + " is read by '" + g.nodes[reader].name + "' (line " +
                      std::to_string(g.nodes[reader].loc.line) + ")" + as(sites[0].path, read_as),
                  "a graph does not write over the files it reads; write another file, or connect the nodes");
    }
  for (const auto& [file, sites] : writers)
    for (size_t k = 1; k < sites.size(); ++k) {
      const Site& first = sites[0];
      diags.error(*sites[k].src, sites[k].loc,
                  node_label(g.nodes[sites[k].node]) + ": " + sites[k].path + " is also written by '" + g.nodes[first.node].name + "' (line " +
                      std::to_string(g.nodes[first.node].loc.line) + ")" + as(sites[k].path, first.path),
                  "each output file is written by one node");
    }

  // How deep the graph is: the longest chain of nodes each using the one before. Evaluation
  // walks it recursively, and a chain of 30,000 overflowed the stack; a graph deeper than
  // kMostDeep is refused at the node where it passes that depth. Found without recursion (the
  // walk for cycles below recurses too), over the nodes that no cycle holds or follows.
  constexpr int kMostDeep = 4096;
  {
    const size_t N = g.nodes.size();
    std::vector<int> waiting(N, 0), depth(N, 1), ready;
    std::vector<std::vector<int>> users(N);
    for (size_t v = 0; v < N; ++v)
      for (const auto& [_, b] : g.nodes[v].inputs) ++waiting[v], users[b.node].push_back(static_cast<int>(v));
    for (size_t v = 0; v < N; ++v)
      if (!waiting[v]) ready.push_back(static_cast<int>(v));
    while (!ready.empty()) {
      const int v = ready.back();
      ready.pop_back();
      if (depth[v] > kMostDeep) {
        diags.error(src, g.nodes[v].loc,
                    node_label(g.nodes[v]) + ": the graph is more than " + std::to_string(kMostDeep) +
                        " nodes deep here (each using the one before), deeper than scaffold evaluates",
                    "split it into graphs that hand files on");
        return std::nullopt;  // the walks below would overflow as evaluation does
      }
      for (int u : users[v]) {
        depth[u] = std::max(depth[u], depth[v] + 1);
        if (--waiting[u] == 0) ready.push_back(u);
      }
    }
  }

  // Cycles: a depth-first walk over input edges; a back edge closes a cycle.
  std::vector<int> color(g.nodes.size(), 0);
  std::vector<int> stack;
  std::set<std::set<int>> reported;
  std::function<void(int)> visit = [&](int v) {
    color[v] = 1;
    stack.push_back(v);
    for (const auto& [_, b] : g.nodes[v].inputs) {
      if (color[b.node] == 1) {
        auto it = std::find(stack.begin(), stack.end(), b.node);
        std::vector<int> cyc(it, stack.end());
        std::set<int> key(cyc.begin(), cyc.end());
        if (reported.insert(key).second) {
          // Printed in data-flow direction: each node feeds the next.
          std::string path = g.nodes[b.node].name;
          for (auto r = cyc.rbegin(); r != cyc.rend(); ++r) path += " -> " + g.nodes[*r].name;
          diags.error(src, g.nodes[b.node].loc, "cycle: " + path, "a node cannot depend on its own output");
        }
      } else if (color[b.node] == 0) {
        visit(b.node);
      }
    }
    stack.pop_back();
    color[v] = 2;
  };
  for (size_t i = 0; i < g.nodes.size(); ++i)
    if (color[i] == 0) visit(static_cast<int>(i));

  for (size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].sink) g.sinks.push_back(static_cast<int>(i));
  // A named node that is not a sink and that nothing uses never runs (unless named as a target):
  // most often a node left over from an edit, or one the user meant to connect.
  if (!diags.has_errors()) {
    std::vector<bool> used(g.nodes.size(), false);
    for (const auto& n : g.nodes)
      for (const auto& [_, b] : n.inputs) used[b.node] = true;
    for (const auto& t : targets)
      if (const int i = g.find(t); i >= 0) used[i] = true;
    for (size_t i = 0; i < g.nodes.size(); ++i)
      if (!g.nodes[i].sink && !used[i] && g.nodes[i].schema)
        diags.warning(src, g.nodes[i].loc, node_label(g.nodes[i]) + ": nothing uses it, so it does not run",
                      "connect it to a node that runs, or run it by name: scaffold run " + src.path + " " + g.nodes[i].name);
  }
  if (diags.has_errors()) return std::nullopt;
  return g;
}

std::optional<ResolvedGraph> load_graph(const std::string& path, const std::vector<Override>& overrides,
                                        Diagnostics& diags, const std::vector<std::string>& targets) {
  SourceFile src{path, ""};
  try {
    src.text = read_file(path);
  } catch (const std::exception& e) {
    diags.error(src, Loc{}, e.what());
    return std::nullopt;
  }
  GraphAst ast = parse_graph(src, diags);
  auto g = check_graph(ast, overrides, diags, targets);
  if (diags.has_errors()) return std::nullopt;
  return g;
}

std::vector<int> topological_order(const ResolvedGraph& g) {
  std::vector<int> order, state(g.nodes.size(), 0);
  std::function<void(int)> visit = [&](int v) {
    if (state[v]) return;
    state[v] = 1;
    for (const auto& [_, b] : g.nodes[v].inputs) visit(b.node);
    order.push_back(v);
  };
  for (size_t i = 0; i < g.nodes.size(); ++i) visit(static_cast<int>(i));
  return order;
}

}  // namespace scaffold::graph
