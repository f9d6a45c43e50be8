// scaffold — graph engine. SPDX-License-Identifier: MIT
// The result cache. In memory for one run (or, for `scaffold run --watch`, from one run to the
// next), and on disk across runs: one file per entry, holding
// a magic and cache version, the key's preimage (compared on every hit, so a hash collision or a
// foreign entry is never trusted), the node's warnings, and the zstd-compressed payload with its
// checksum. Entries are written by temp file + rename, so processes sharing one cache (make -j2)
// never see half an entry; a corrupt, truncated or foreign-version entry is dropped and its
// node recomputed. Least-recently-used entries are evicted past a size limit.
#pragma once

#include <cstdint>
#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "graph/value.h"

namespace scaffold::graph {

struct CachedOutput {
  std::string port;
  ValuePtr value;
};

struct ProbeResult {
  bool hit = false;
  std::vector<std::string> warnings;  // the warnings the node gave when it computed
  std::string problem;                // why an entry present on disk was dropped, if it was
};

struct CacheStats {
  std::string dir;
  uint64_t entries = 0, bytes = 0, limit = 0;
};

class Cache {
 public:
  static constexpr uint32_t kVersion = 1;

  // `dir` empty: memory only (--no-cache). `limit_bytes`: the on-disk size past which the least
  // recently used entries are evicted at the end of a run.
  Cache(std::string dir, uint64_t limit_bytes);

  // The default folder: $SCAFFOLD_CACHE, else $XDG_CACHE_HOME/scaffold, else ~/.cache/scaffold.
  static std::string default_dir();

  bool on_disk() const { return !dir_.empty(); }
  const std::string& dir() const { return dir_; }

  // Cheap check: an entry with this key exists, is of this cache version, is as long as its
  // header says, and holds exactly this preimage. Marks it recently used.
  ProbeResult probe(const std::string& key, const std::string& preimage);
  // Full read: verifies the checksum and deserialises. On any problem the entry is deleted and
  // nullopt returned with the reason in `problem`.
  std::optional<std::vector<CachedOutput>> load(const std::string& key, const std::string& preimage,
                                                std::string* problem);
  // Stores a successful result. Failures to write are reported, never fatal.
  void store(const std::string& key, const std::string& preimage, const std::vector<CachedOutput>& outputs,
             const std::vector<std::string>& warnings, std::string* problem = nullptr);

  // The preimage a node (named by `slot`: graph file + node name) had on its last run, so that
  // --explain can say what changed.
  std::optional<std::string> previous_preimage(const std::string& slot);
  void remember_preimage(const std::string& slot, const std::string& preimage);

  // Content hash of a file, with a size+mtime fast path over a small on-disk index so that an
  // unchanged file is not reread on every run. Throws std::runtime_error if it cannot be read.
  std::string file_hash(const std::string& path);

  // For a process that runs graphs again and again (`scaffold run --watch`): values loaded or
  // stored are also held in memory, so that the next run takes them from there rather than
  // reading and decompressing them again. next_run() starts a run: it forgets this run's file
  // hashes (a file may have changed since) and lets go of the values the last run did not use,
  // so that what is held stays about one run's working set.
  void keep_values_between_runs() { keep_ = true; }
  void next_run();

  // Evicts least-recently-used entries until the cache is under its limit.
  void trim();
  // trim(), unless a process sharing the cache walked it in the last minute and this one has
  // stored under a twentieth of the limit since its own last walk (cache.cpp): what a run calls.
  void trim_if_due();
  CacheStats stats();
  void clean();

 private:
  std::string entry_path(const std::string& key) const;
  std::string dir_;
  uint64_t limit_;
  std::mutex mu_;
  // Memory-only mode keeps entries here, and so does keep_values_between_runs() on disk.
  struct MemEntry {
    std::string preimage;
    std::vector<CachedOutput> outputs;
    std::vector<std::string> warnings;
  };
  std::map<std::string, MemEntry> mem_;
  bool keep_ = false;
  std::set<std::string> used_;  // with keep_: the keys this run loaded or stored
  // With keep_: the entry held for `key` under this preimage, marked used; nullptr if none.
  // Called with mu_ held.
  const MemEntry* held(const std::string& key, const std::string& preimage);
  std::map<std::string, std::string> file_hashes_;  // this run's
  std::atomic<uint64_t> stored_since_walk_{0};      // bytes this process stored since its last trim()
};

}  // namespace scaffold::graph
