// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/evaluator.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <sys/stat.h>

#include "graph/atomic_file.h"

namespace scaffold::graph {

namespace {

// Files and their content hashes, as the cache entries below hold them.
using FileHashes = std::vector<std::pair<std::string, std::string>>;  // path, content hash
void write_file_hashes(Writer& w, const FileHashes& files) {
  w.u64(files.size());
  for (const auto& [p, h] : files) w.str(p), w.str(h);
}
FileHashes read_file_hashes(Reader& r) {
  FileHashes files;
  const uint64_t n = r.u64();
  for (uint64_t i = 0; i < n; ++i) {
    std::string p = r.str();
    files.emplace_back(std::move(p), r.str());
  }
  return files;
}

// What a sink's cache entry holds: the files it wrote and their content hashes, so that a rerun
// can tell whether the outputs on disk are still the ones it produced.
struct WrittenFiles : Value {
  static constexpr std::string_view kTypeName = "WrittenFiles";
  FileHashes files;
  std::string_view type_name() const override { return kTypeName; }
  void serialize(Writer& w) const override { write_file_hashes(w, files); }
  static std::shared_ptr<const WrittenFiles> deserialize(Reader& r) {
    auto v = std::make_shared<WrittenFiles>();
    v->files = read_file_hashes(r);
    return v;
  }
};
const bool kWrittenFilesRegistered = register_value_type_of<WrittenFiles>("files a sink wrote (engine-internal)");
constexpr const char* kFilesPort = "_files";

// What a node that reads more files than its parameters name (NodeSchema::reads_more_files) read
// when it last computed, kept in the cache under its key without them: each file's content hash
// then ("absent": looked for, not found), and the preimage its result was stored under. A run
// whose files still hash the same finds that result under the same preimage; one where a file
// changed puts their hashes into the preimage, so the node and all that depends on it compute.
struct ReadFiles : Value {
  static constexpr std::string_view kTypeName = "ReadFiles";
  std::string preimage;
  FileHashes files;  // a hash "absent": looked for, not found
  std::string_view type_name() const override { return kTypeName; }
  void serialize(Writer& w) const override {
    w.str(preimage);
    write_file_hashes(w, files);
  }
  static std::shared_ptr<const ReadFiles> deserialize(Reader& r) {
    auto v = std::make_shared<ReadFiles>();
    v->preimage = r.str();
    v->files = read_file_hashes(r);
    return v;
  }
};
const bool kReadFilesRegistered = register_value_type_of<ReadFiles>("files a node read beyond its parameters (engine-internal)");
constexpr const char* kReadsPort = "_reads";
// The preimage's last line for such a node that has read nothing more yet, as far as the cache knows.
constexpr std::string_view kUnrecorded = "reads unrecorded\n";

std::string hash_or_absent(Cache& cache, const std::string& path) {
  try {
    return cache.file_hash(path);
  } catch (const std::exception&) {
    return "absent";
  }
}

// A file's hash for ReadFiles, taken after the node read it: a file modified since the node began
// (less a tick of the coarse clock file times come from) may have changed after it was read, so
// its hash is one no file has, and the next run computes the node again.
std::string settled_hash(Cache& cache, const std::string& path, std::filesystem::file_time_type started) {
  std::error_code ec;
  const auto modified = std::filesystem::last_write_time(path, ec);
  if (!ec && modified >= started - std::chrono::milliseconds(20)) return "unsettled";
  return hash_or_absent(cache, path);
}

// The key, and its preimage, under which a node's ReadFiles are kept: its own preimage without them.
std::string reads_preimage(const std::string& preimage) { return "scaffold-reads 1\n" + preimage; }

// The files a node read when it last computed, for this preimage (none recorded: nullptr).
std::shared_ptr<const ReadFiles> recorded_reads(Cache& cache, const std::string& preimage) {
  const std::string pre = reads_preimage(preimage), key = hash_hex(pre);
  if (!cache.probe(key, pre).hit) return nullptr;
  std::string problem;
  const auto outs = cache.load(key, pre, &problem);
  if (outs)
    for (const auto& o : *outs)
      if (auto rf = std::dynamic_pointer_cast<const ReadFiles>(o.value)) return rf;
  return nullptr;
}

// The files the sinks of one run write, so that no two nodes write one file: each sink's output
// paths are its own from the start (whether it runs now or is cached), and each file a sink writes
// beside its output (an OBJ's texture, named after its material) is its own once written. Two
// sinks may write one file with the same bytes (an OBJ and an FBX of one name share textures).
class OutputClaims {
 public:
  explicit OutputClaims(const ResolvedGraph& g) : g_(g) {
    for (size_t v = 0; v < g.nodes.size(); ++v)
      if (g.nodes[v].schema)
        for (const auto& p : g.nodes[v].schema->params())
          if (p.kind == ParamKind::OutputFile)
            if (const auto it = g.nodes[v].params.find(p.name); it != g.nodes[v].params.end() && !it->second.text.empty())
              declared_.try_emplace(file_key(it->second.text), Claim{static_cast<int>(v), it->second.text, ""});
  }
  // Throws naming the other node and its line if another node writes one of `files` (path, hash).
  // Files are told apart by the file each path names (file_key), so that a texture written
  // through a linked folder meets the output it would overwrite.
  void claim(int v, const std::vector<std::pair<std::string, std::string>>& files) {
    std::vector<std::string> keys;
    for (const auto& f : files) keys.push_back(file_key(f.first));
    std::lock_guard lock(mu_);
    for (size_t k = 0; k < files.size(); ++k) {
      const auto& [path, hash] = files[k];
      if (const auto d = declared_.find(keys[k]); d != declared_.end() && d->second.node != v) throw clash(path, d->second, "the output of");
      if (const auto c = written_.find(keys[k]); c != written_.end() && c->second.node != v && c->second.hash != hash)
        throw clash(path, c->second, "written, with other bytes, by");
    }
    for (size_t k = 0; k < files.size(); ++k) written_.try_emplace(keys[k], Claim{v, files[k].first, files[k].second});
  }

 private:
  struct Claim {
    int node;
    std::string path, hash;  // as the node names the file; what it writes there (declared: "")
  };
  std::runtime_error clash(const std::string& path, const Claim& other, const std::string& how) const {
    const ResolvedNode& o = g_.nodes[other.node];
    const std::string as = other.path == path ? "" : " as " + other.path;
    return std::runtime_error(path + " is also " + how + " " + o.schema->name() + " '" + o.name + "' (" + g_.path + ":" +
                              std::to_string(o.loc.line) + ")" + as + ": give one of them another name");
  }
  const ResolvedGraph& g_;
  std::map<std::string, Claim> declared_, written_;  // by file_key
  std::mutex mu_;
};

class EvalContext : public NodeContext {
 public:
  EvalContext(const ResolvedNode& node, int index, std::map<std::string, ValuePtr> inputs, std::map<std::string, std::string> input_keys,
              Cache& cache, OutputClaims& claims)
      : node_(node), index_(index), inputs_(std::move(inputs)), input_keys_(std::move(input_keys)), cache_(cache), claims_(claims) {}
  void claim_files(const std::vector<std::pair<std::string, std::string>>& files) override { claims_.claim(index_, files); }
  void warn(const std::string& message) override { warnings.push_back(message); }
  std::map<std::string, ValuePtr> outputs;
  std::vector<std::pair<std::string, std::string>> written;
  std::vector<std::string> reads;  // note_read's, in order, each once
  std::vector<std::string> warnings;
  void note_read(const std::string& path) override {
    if (!node_.schema->discovers_reads()) throw std::logic_error(node_.schema->name() + " notes a read but is not declared reads_more_files()");
    if (std::find(reads.begin(), reads.end(), path) == reads.end()) reads.push_back(path);
  }
  std::vector<std::string> memo_notes;  // "binding cached" / "binding computed", for --explain

 protected:
  ValuePtr input_value(const std::string& name) const override {
    if (!node_.schema->find_input(name)) throw std::logic_error(node_.schema->name() + " reads undeclared input '" + name + "'");
    auto it = inputs_.find(name);
    return it == inputs_.end() ? nullptr : it->second;
  }
  const Literal& param_value(const std::string& name) const override {
    auto it = node_.params.find(name);
    if (it == node_.params.end()) throw std::logic_error(node_.schema->name() + " reads undeclared parameter '" + name + "'");
    return it->second;
  }
  void put_output(const std::string& name, ValuePtr value) override {
    const PortDecl* port = node_.schema->find_output(name);
    if (!port) throw std::logic_error(node_.schema->name() + " sets undeclared output '" + name + "'");
    if (!value || value->type_name() != port->type)
      throw std::logic_error(node_.schema->name() + " output '" + name + "' is not a " + port->type);
    outputs[name] = std::move(value);
  }
  void record_written(const std::string& path, const std::string& hash) override { written.emplace_back(path, hash); }
  ValuePtr memo_value(const std::string& name, const std::vector<std::string>& inputs, const std::vector<std::string>& params,
                      const std::function<ValuePtr()>& make) override {
    // Keyed like a node's output, by what the value reads: the named inputs' keys and parameters.
    std::ostringstream p;
    p << "scaffold-memo 1\ntool " << tool_version() << "\nnode " << node_.schema->name() << " v" << node_.schema->version() << "\nmemo "
      << name << "\n";
    for (const auto& param : params) p << "param " << param << " = " << param_value(param).canonical() << "\n";
    for (const auto& in : inputs) {
      if (!node_.schema->find_input(in)) throw std::logic_error(node_.schema->name() + " memo reads undeclared input '" + in + "'");
      const auto it = input_keys_.find(in);
      p << "input " << in << " " << (it == input_keys_.end() ? "none" : it->second) << "\n";
    }
    const std::string preimage = p.str(), key = hash_hex(preimage);
    std::string problem;
    if (cache_.probe(key, preimage).hit)
      if (auto got = cache_.load(key, preimage, &problem); got && got->size() == 1) {
        memo_notes.push_back(name + " cached");
        return got->front().value;
      }
    memo_notes.push_back(name + " computed");
    ValuePtr v = make();
    cache_.store(key, preimage, {{"memo", v}}, {});
    return v;
  }

 private:
  const ResolvedNode& node_;
  int index_;
  std::map<std::string, ValuePtr> inputs_;
  std::map<std::string, std::string> input_keys_;
  Cache& cache_;
  OutputClaims& claims_;
};

// One preimage line per fact, sorted within each kind so that argument order does not matter.
std::string make_preimage(const ResolvedGraph& g, int n, const std::vector<std::string>& keys, Cache& cache,
                          std::string& file_problem) {
  const ResolvedNode& node = g.nodes[n];
  std::ostringstream p;
  p << "scaffold-key 1\n";
  p << "tool " << tool_version() << "\n";
  p << "format 1\n";
  p << "node " << node.schema->name() << " v" << node.schema->version() << "\n";
  for (const auto& [name, value] : node.params) p << "param " << name << " = " << value.canonical() << "\n";
  for (const auto& decl : node.schema->params()) {
    if (decl.kind != ParamKind::InputFile) continue;
    const std::string& path = node.params.at(decl.name).text;
    if (path.empty() || (decl.allow_none && path == "none")) continue;
    std::string hash;
    try {
      hash = cache.file_hash(path);
    } catch (const std::exception& e) {
      hash = "unreadable";
      file_problem = e.what();
    }
    p << "file " << decl.name << " " << hash << "\n";
  }
  for (const auto& [name, b] : node.inputs) p << "input " << name << " <- " << b.port << " " << keys[b.node] << "\n";
  return p.str();
}

// Every node's key and preimage, upstream first (make_preimage), and for a node that reads more
// files than its parameters name, the files it read when it last computed (ReadFiles): if they
// are as they were then, it is keyed as then; if one changed, appeared or went, their hashes now
// go into its preimage; never computed, it says so.
struct NodeKeys {
  std::vector<std::string> keys, preimages, file_problems, base_preimages, read_reasons;
  std::vector<std::map<std::string, std::string>> read_hashes;  // per node, those files' hashes now
  std::set<std::string> discovered;  // the files those nodes read last time
};
NodeKeys node_keys(const ResolvedGraph& g, const std::vector<int>& order, Cache& cache) {
  const size_t N = g.nodes.size();
  NodeKeys k{std::vector<std::string>(N), std::vector<std::string>(N), std::vector<std::string>(N), std::vector<std::string>(N),
             std::vector<std::string>(N), std::vector<std::map<std::string, std::string>>(N), {}};
  for (int v : order) {
    std::string& pre = k.preimages[v];
    pre = make_preimage(g, v, k.keys, cache, k.file_problems[v]);
    if (g.nodes[v].schema->discovers_reads()) {
      k.base_preimages[v] = pre;
      std::string& why = k.read_reasons[v];
      if (const auto rec = recorded_reads(cache, pre)) {
        std::string lines;
        for (const auto& [path, then] : rec->files) {
          k.discovered.insert(path);
          const std::string now = hash_or_absent(cache, path);
          k.read_hashes[v][path] = now;
          lines += "read " + path + " = " + now + "\n";
          if (now != then)
            why += std::string(why.empty() ? "" : ", ") + "file " + path +
                   (now == "absent" ? " is gone" : then == "absent" ? " appeared" : " content changed");
        }
        pre = why.empty() ? rec->preimage : pre + lines;
      } else {
        pre += kUnrecorded;
      }
    }
    k.keys[v] = hash_hex(pre);
  }
  return k;
}

// Says what differs between the last run's preimage and this one, as --explain prints it.
std::string explain_change(const std::optional<std::string>& before, const std::string& now) {
  if (!before) return "first run: nothing cached yet";
  auto split = [](const std::string& s) {
    std::map<std::string, std::string> m;
    std::istringstream in(s);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string kind, name;
      ls >> kind;
      if (kind == "param" || kind == "file" || kind == "input") ls >> name;
      std::string rest;
      std::getline(ls, rest);
      if (kind == "read" || kind == "reads") continue;  // told from the recorded reads (run_graph)
      m[kind + " " + name] = rest;
    }
    return m;
  };
  const auto a = split(*before), b = split(now);
  std::vector<std::string> reasons;
  auto trim = [](std::string s) {
    s.erase(0, s.find_first_not_of(" ="));
    return s;
  };
  for (const auto& [k, v] : b) {
    auto it = a.find(k);
    const std::string kind = k.substr(0, k.find(' '));
    const std::string name = k.substr(k.find(' ') + 1);
    if (it == a.end()) {
      if (kind == "param" || kind == "file" || kind == "input") reasons.push_back(kind + " " + name + " added");
      continue;
    }
    if (it->second == v) continue;
    if (kind == "node") reasons.push_back(trim(it->second) + " -> " + trim(v));
    else if (kind == "tool") reasons.push_back("tool version" + it->second + " ->" + v);
    else if (kind == "param") reasons.push_back("param " + name + " changed (" + trim(it->second) + " -> " + trim(v) + ")");
    else if (kind == "file") reasons.push_back("file " + name + " content changed");
    else if (kind == "input") reasons.push_back("input " + name + " changed");
    else reasons.push_back(kind + " changed");
  }
  for (const auto& [k, v] : a)
    if (!b.count(k)) reasons.push_back(k + " removed");
  if (reasons.empty()) return "no cached result";
  std::string s;
  for (const auto& r : reasons) s += (s.empty() ? "" : ", ") + r;
  return s;
}

std::string where(const ResolvedGraph& g, const ResolvedNode& n) {
  return g.path + ":" + std::to_string(n.loc.line) + ":" + std::to_string(n.loc.col);
}

}  // namespace

// The version, and the identity of the running executable: a rebuilt scaffold whose nodes compute
// differently must never be served results cached by the old one, whether or not someone
// remembered to bump a schema version. A rebuild always changes the file's size, mtime or inode,
// so those identify the build at the cost of one stat (hashing the whole binary cost milliseconds
// on every run).
std::string tool_version() {
  static const std::string v = [] {
    std::string build = "unknown";
    struct stat st {};
    if (::stat("/proc/self/exe", &st) == 0)
      build = hash_hex(std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec) +
                       " " + std::to_string(st.st_ino))
                  .substr(0, 16);
    return std::string(SCAFFOLD_VERSION) + "+" + build;
  }();
  return v;
}

const NodeReport* RunResult::report(const std::string& name) const {
  for (const auto& r : reports)
    if (r.name == name) return &r;
  return nullptr;
}

ValuePtr RunResult::value(const std::string& node, const std::string& port) const {
  auto it = values.find(node);
  if (it == values.end() || it->second.empty()) return nullptr;
  if (port.empty()) return it->second.begin()->second;
  auto p = it->second.find(port);
  return p == it->second.end() ? nullptr : p->second;
}

std::vector<int> needed_nodes(const ResolvedGraph& g, const std::vector<std::string>& targets) {
  std::vector<int> roots;
  if (targets.empty()) {
    roots = g.sinks;
  } else {
    for (const auto& t : targets) {
      const int i = g.find(t);
      if (i < 0) throw std::invalid_argument("no node named '" + t + "' in " + g.path);
      roots.push_back(i);
    }
  }
  std::vector<bool> need(g.nodes.size(), false);
  std::vector<int> stack = roots;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (need[v]) continue;
    need[v] = true;
    for (const auto& [_, b] : g.nodes[v].inputs) stack.push_back(b.node);
  }
  std::vector<int> order;
  for (int v : topological_order(g))
    if (need[v]) order.push_back(v);
  return order;
}

CachedFiles files_known_from_cache(const ResolvedGraph& g, Cache& cache, const std::vector<std::string>& targets) {
  const std::vector<int> order = needed_nodes(g, targets);
  const NodeKeys k = node_keys(g, order, cache);
  CachedFiles files;
  files.reads.assign(k.discovered.begin(), k.discovered.end());
  std::vector<std::string>& out = files.writes;
  for (int v : order) {
    if (!g.nodes[v].schema->is_sink() || !cache.probe(k.keys[v], k.preimages[v]).hit) continue;
    std::string problem;
    if (const auto outs = cache.load(k.keys[v], k.preimages[v], &problem))
      for (const auto& o : *outs)
        if (auto wf = std::dynamic_pointer_cast<const WrittenFiles>(o.value))
          for (const auto& [path, hash] : wf->files)
            if (std::find(out.begin(), out.end(), path) == out.end()) out.push_back(path);
  }
  return files;
}

RunResult run_graph(const ResolvedGraph& g, Cache& cache, const RunOptions& opt) {
  using Clock = std::chrono::steady_clock;
  RunResult result;
  const std::vector<int> order = needed_nodes(g, opt.targets);
  const size_t N = g.nodes.size();
  std::set<int> targets;
  if (opt.targets.empty()) targets.insert(g.sinks.begin(), g.sinks.end());
  else
    for (const auto& t : opt.targets) targets.insert(g.find(t));

  OutputClaims claims(g);
  // Phase 1: keys, upstream first.
  NodeKeys k = node_keys(g, order, cache);
  std::vector<std::string>&keys = k.keys, &preimages = k.preimages, &file_problems = k.file_problems,
                          &base_preimages = k.base_preimages, &read_reasons = k.read_reasons;
  std::set<std::string>& discovered = k.discovered;
  for (int v : order) result.keys[g.nodes[v].name] = keys[v];

  // Phase 2: what is already cached. A sink is cached only if the files it wrote are still there
  // with the content it wrote.
  enum class State { Waiting, Hit, Loading, Computing, Ready, Failed, Skipped };
  std::vector<State> state(N, State::Waiting);
  std::vector<NodeReport> reports(N);
  std::vector<std::map<std::string, ValuePtr>> values(N);
  std::vector<bool> hit(N, false), wanted(N, false), value_needed(N, false);
  std::vector<std::string> reason(N);
  for (int v : order) {
    const ResolvedNode& node = g.nodes[v];
    reports[v].name = node.name;
    ProbeResult pr = file_problems[v].empty() ? cache.probe(keys[v], preimages[v]) : ProbeResult{};
    if (pr.hit && node.schema->is_sink()) {
      std::string problem;
      auto outs = cache.load(keys[v], preimages[v], &problem);
      bool intact = outs.has_value();
      if (outs)
        for (const auto& o : *outs)
          if (auto wf = std::dynamic_pointer_cast<const WrittenFiles>(o.value))
            for (const auto& [path, h] : wf->files) {
              std::string now;
              try {
                now = cache.file_hash(path);
              } catch (const std::exception&) {
              }
              if (now != h) {
                intact = false;
                // Written over by this node's own last run, with other inputs (a sketch edited and
                // then put back), the inputs are the news; otherwise someone else wrote it.
                const auto last = now.empty() ? std::nullopt : cache.previous_preimage(g.path + "\n" + node.name);
                if (last && *last != preimages[v])
                  reason[v] = explain_change(last, preimages[v]) + " (output " + path + " holds the last run's result)";
                else
                  reason[v] = "output " + path + (now.empty() ? " is missing" : " was changed by someone else");
              }
            }
      if (!outs) reason[v] = problem;
      pr.hit = intact;
    }
    hit[v] = pr.hit;
    reports[v].warnings = pr.warnings;
    if (!pr.hit && reason[v].empty() && !read_reasons[v].empty()) reason[v] = read_reasons[v];
    if (!pr.hit && reason[v].empty())
      reason[v] = !pr.problem.empty() ? pr.problem : explain_change(cache.previous_preimage(g.path + "\n" + node.name), preimages[v]);
  }

  // Phase 3: schedule. The coordinator (this thread) owns all state; workers only run tasks.
  std::mutex mu;
  std::condition_variable cv_task, cv_done;
  std::deque<std::function<void()>> tasks;
  std::deque<std::function<void()>> completions;  // run by the coordinator
  int running = 0;
  bool stop = false;
  std::vector<std::thread> workers;
  const int jobs = std::max(1, opt.jobs);
  for (int i = 0; i < jobs; ++i)
    workers.emplace_back([&] {
      for (;;) {
        std::function<void()> task;
        {
          std::unique_lock lock(mu);
          cv_task.wait(lock, [&] { return stop || !tasks.empty(); });
          if (stop && tasks.empty()) return;
          task = std::move(tasks.front());
          tasks.pop_front();
        }
        task();
      }
    });
  auto post = [&](std::function<void()> work, std::function<void()> done) {
    std::lock_guard lock(mu);
    ++running;
    tasks.push_back([&, work = std::move(work), done = std::move(done)]() mutable {
      work();
      std::lock_guard l(mu);
      completions.push_back(std::move(done));
      cv_done.notify_one();
    });
    cv_task.notify_one();
  };

  size_t total_compute = 0, done_compute = 0;
  // Results the cache could not store (a full disk, a cache folder that is a file): the run
  // goes on, and says so at the end, since every later run would compute them again.
  std::mutex store_mu;
  std::string store_problem;
  size_t unstored = 0;
  auto show_progress = [&](const std::string& what) {
    if (opt.progress && opt.log)
      *opt.log << "\r\033[K[" << done_compute << "/" << total_compute << "] " << what << std::flush;
  };

  std::function<void(int)> need_value, need_compute, try_start;
  std::vector<bool> compute_requested(N, false);
  std::vector<std::vector<int>> consumers(N);  // nodes waiting on this one's value

  auto start_compute = [&](int v) {
    state[v] = State::Computing;
    const ResolvedNode& node = g.nodes[v];
    std::map<std::string, ValuePtr> ins;
    std::map<std::string, std::string> in_keys;
    for (const auto& [name, b] : node.inputs) ins[name] = values[b.node].at(b.port), in_keys[name] = keys[b.node] + " " + b.port;
    show_progress("running " + node.name + " (" + node.schema->name() + ")");
    auto ctx = std::make_shared<EvalContext>(node, v, std::move(ins), std::move(in_keys), cache, claims);
    auto error = std::make_shared<std::string>();
    auto ms = std::make_shared<double>(0);
    post(
        [&, ctx, error, ms, v] {
          const auto t0 = Clock::now();
          const auto started = std::filesystem::file_time_type::clock::now();
          try {
            if (!file_problems[v].empty()) throw std::runtime_error(file_problems[v]);
            g.nodes[v].schema->fn()(*ctx);
            for (const auto& out : g.nodes[v].schema->outputs())
              if (!ctx->outputs.count(out.name)) throw std::logic_error("produced no '" + out.name + "' output");
          } catch (const std::exception& e) {
            *error = e.what();
          }
          *ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
          if (error->empty()) {  // only successful results are cached
            std::vector<CachedOutput> outs;
            for (const auto& [port, val] : ctx->outputs) outs.push_back({port, val});
            if (g.nodes[v].schema->is_sink()) {
              auto wf = std::make_shared<WrittenFiles>();
              wf->files = ctx->written;
              outs.push_back({kFilesPort, wf});
            }
            std::string problem;
            cache.store(keys[v], preimages[v], outs, ctx->warnings, &problem);
            // (A node that read nothing more, and had no record, needs none: it is keyed as unrecorded.)
            const bool was_unrecorded = std::string_view(preimages[v]).ends_with(kUnrecorded);
            if (g.nodes[v].schema->discovers_reads() && !(ctx->reads.empty() && was_unrecorded)) {
              auto rf = std::make_shared<ReadFiles>();
              rf->preimage = preimages[v];
              // Each file's hash from before the node read it where the keys took one (a file
              // it read last time too), else taken now, unless it may have changed since it was read.
              for (const auto& path : ctx->reads) {
                const auto before = k.read_hashes[v].find(path);
                rf->files.emplace_back(path, before != k.read_hashes[v].end() ? before->second : settled_hash(cache, path, started));
              }
              const std::string pre = reads_preimage(base_preimages[v]);
              cache.store(hash_hex(pre), pre, {{kReadsPort, rf}}, {}, problem.empty() ? &problem : nullptr);
            }
            if (!problem.empty()) {
              std::lock_guard lock(store_mu);
              if (store_problem.empty()) store_problem = problem;
              ++unstored;
            }
            cache.remember_preimage(g.path + "\n" + g.nodes[v].name, preimages[v]);
          }
        },
        [&, ctx, error, ms, v] {
          ++done_compute;
          reports[v].ms = *ms;
          reports[v].warnings = ctx->warnings;
          discovered.insert(ctx->reads.begin(), ctx->reads.end());
          if (error->empty()) {
            state[v] = State::Ready;
            values[v] = ctx->outputs;
            reports[v].status = NodeReport::Status::Computed;
            reports[v].reason = reason[v];
            for (const auto& note : ctx->memo_notes) reports[v].reason += "; " + note;
          } else {
            state[v] = State::Failed;
            reports[v].status = NodeReport::Status::Failed;
            reports[v].reason = *error;
          }
          for (int c : consumers[v]) try_start(c);
        });
  };

  try_start = [&](int v) {
    if (state[v] != State::Waiting || !compute_requested[v]) return;
    for (const auto& [_, b] : g.nodes[v].inputs) {
      if (state[b.node] == State::Failed || state[b.node] == State::Skipped) {
        state[v] = State::Skipped;
        reports[v].status = NodeReport::Status::Skipped;
        reports[v].reason = "upstream '" + g.nodes[b.node].name + "' " + (state[b.node] == State::Failed ? "failed" : "was skipped");
        for (int c : consumers[v]) try_start(c);
        return;
      }
      if (state[b.node] != State::Ready) return;
    }
    start_compute(v);
  };

  need_compute = [&](int v) {
    if (compute_requested[v]) return;
    compute_requested[v] = true;
    ++total_compute;
    for (const auto& [_, b] : g.nodes[v].inputs) {
      consumers[b.node].push_back(v);
      need_value(b.node);
    }
    try_start(v);
  };

  need_value = [&](int v) {
    if (value_needed[v]) return;
    value_needed[v] = true;
    if (!hit[v]) return need_compute(v);
    state[v] = State::Loading;
    auto outs = std::make_shared<std::optional<std::vector<CachedOutput>>>();
    auto problem = std::make_shared<std::string>();
    post([&, outs, problem, v] { *outs = cache.load(keys[v], preimages[v], problem.get()); },
         [&, outs, problem, v] {
           if (*outs) {
             for (auto& o : **outs) values[v][o.port] = o.value;
             state[v] = State::Ready;
             for (int c : consumers[v]) try_start(c);
           } else {  // corrupt or vanished: recompute, never trust it
             hit[v] = false;
             state[v] = State::Waiting;
             reason[v] = *problem;
             need_compute(v);
           }
         });
  };

  for (int v : order)
    if (targets.count(v)) {
      wanted[v] = true;
      if (!hit[v]) need_compute(v);
    }

  // Drain: run completions until no task is in flight.
  for (;;) {
    std::function<void()> done;
    {
      std::unique_lock lock(mu);
      if (running == 0 && completions.empty()) break;
      cv_done.wait(lock, [&] { return !completions.empty(); });
      done = std::move(completions.front());
      completions.pop_front();
      --running;
    }
    done();
  }
  {
    std::lock_guard lock(mu);
    stop = true;
  }
  cv_task.notify_all();
  for (auto& w : workers) w.join();
  if (opt.progress && opt.log) *opt.log << "\r\033[K" << std::flush;
  if (total_compute > 0) cache.trim_if_due();  // only a run that stored something can have grown the cache
  if (unstored) {
    result.cache_problem = store_problem;
    if (opt.log)
      *opt.log << "scaffold: warning: " << unstored
               << (unstored == 1 ? " result not cached, so the next run computes it again: " : " results not cached, so the next run computes them again: ")
               << store_problem << "\n";
  }

  // Report, in topological order.
  for (int v : order) {
    NodeReport& r = reports[v];
    const ResolvedNode& node = g.nodes[v];
    if (state[v] == State::Waiting && compute_requested[v]) {  // never started: an input never came
      r.status = NodeReport::Status::Skipped;
      if (r.reason.empty()) r.reason = "an input was not available";
    }
    if (r.status == NodeReport::Status::Failed) result.ok = false;
    if (r.status == NodeReport::Status::Skipped) result.ok = false;
    if (!r.warnings.empty()) result.warned = true;
    if (opt.log) {
      // A node's first kWarningsShown warnings, then how many more: a file with thousands of
      // flaws of one kind is not a screenful for each (the first ones, mended, tell the rest).
      constexpr size_t kWarningsShown = 20;
      for (size_t k = 0; k < r.warnings.size() && k < kWarningsShown; ++k)
        *opt.log << where(g, node) << ": warning: " << node.schema->name() << " '" << node.name << "': " << r.warnings[k] << "\n";
      if (r.warnings.size() > kWarningsShown)
        *opt.log << where(g, node) << ": warning: " << node.schema->name() << " '" << node.name << "': and " << r.warnings.size() - kWarningsShown
                 << " more warnings\n";
      if (r.status == NodeReport::Status::Failed) {
        *opt.log << where(g, node) << ": error: " << node.schema->name() << " '" << node.name << "' failed: " << r.reason << "\n"
                 << "    " << g.src.line(node.loc.line) << "\n";
        // The line is the file's; what the run changed of it is said, so that a batch variant's
        // failure in a build log names the variant (`--set sketch.path=b.svg`), not only the file.
        for (const std::string& set : node.overridden) *opt.log << "    (this run: --set " << set << ")\n";
      }
    }
    if (state[v] == State::Ready) result.values[node.name] = values[v];
  }
  if (opt.strict && result.warned) result.ok = false;
  result.discovered.assign(discovered.begin(), discovered.end());
  if (opt.explain && opt.log) {
    for (int v : order) {
      const NodeReport& r = reports[v];
      char ms[32];
      std::snprintf(ms, sizeof ms, "%.1f ms", r.ms);
      switch (r.status) {
        case NodeReport::Status::Cached:
          *opt.log << r.name << ": cached" << (state[v] == State::Ready ? " (loaded)" : "") << "\n";
          break;
        case NodeReport::Status::Computed: *opt.log << r.name << ": " << r.reason << " (" << ms << ")\n"; break;
        case NodeReport::Status::Failed: *opt.log << r.name << ": failed (" << ms << ")\n"; break;
        case NodeReport::Status::Skipped: *opt.log << r.name << ": skipped: " << r.reason << "\n"; break;
      }
    }
  }
  for (int v : order) result.reports.push_back(reports[v]);
  return result;
}

}  // namespace scaffold::graph
