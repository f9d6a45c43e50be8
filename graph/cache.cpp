// scaffold — graph engine. SPDX-License-Identifier: MIT
//
// Entry file layout (little-endian):
//   "SCFCACHE"            8 bytes magic
//   u32 version           Cache::kVersion; anything else is dropped
//   u64 total_size        the whole file's length: a truncated entry fails here, cheaply
//   str preimage          u64 length + bytes
//   strings warnings      u64 count + (u64 length + bytes)...
//   u64 raw_size          payload size before compression
//   u64 checksum          XXH3-64 of the compressed payload
//   bytes payload         zstd; decompressed: u32 count, then (str port, str type, str bytes)...
#include "graph/cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "graph/atomic_file.h"
#include "graph/diagnostics.h"

namespace scaffold::graph {
namespace fs = std::filesystem;

namespace {
constexpr char kMagic[8] = {'S', 'C', 'F', 'C', 'A', 'C', 'H', 'E'};
constexpr size_t kFixedHeader = 8 + 4 + 8;

bool read_prefix(const std::string& path, size_t n, std::string& out, uint64_t& file_size) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  out.resize(std::min<uint64_t>(n, file_size));
  in.read(out.data(), static_cast<std::streamsize>(out.size()));
  return static_cast<size_t>(in.gcount()) == out.size();
}

// Parses the header; returns "" when it is sound, else the reason.
std::string parse_header(const std::string& bytes, uint64_t file_size, std::string& preimage,
                         std::vector<std::string>& warnings, size_t& payload_at) {
  if (bytes.size() < kFixedHeader || !std::equal(kMagic, kMagic + 8, bytes.data())) return "not a scaffold cache entry";
  try {
    Reader r(std::string_view(bytes).substr(8));
    const uint32_t version = r.u32();
    if (version != Cache::kVersion)
      return "written by cache version " + std::to_string(version) + ", this scaffold reads " + std::to_string(Cache::kVersion);
    const uint64_t total = r.u64();
    if (total != file_size) return "truncated (" + std::to_string(file_size) + " of " + std::to_string(total) + " bytes)";
    preimage = r.str();
    warnings = r.strings();
    payload_at = bytes.size();  // caller recomputes from a full read
  } catch (const CorruptData&) {
    return "header is corrupt";
  }
  return "";
}

int64_t mtime_ns(const struct stat& st) {
  return static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}
}  // namespace

Cache::Cache(std::string dir, uint64_t limit_bytes) : dir_(std::move(dir)), limit_(limit_bytes) {
  if (!dir_.empty()) {
    dir_ = (fs::path(dir_) / ("v" + std::to_string(kVersion))).string();
    std::error_code ec;
    fs::create_directories(dir_, ec);
  }
}

std::string Cache::default_dir() {
  if (const char* d = std::getenv("SCAFFOLD_CACHE"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "scaffold").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "scaffold").string();
  return (fs::temp_directory_path() / "scaffold-cache").string();
}

std::string Cache::entry_path(const std::string& key) const {
  return (fs::path(dir_) / "entries" / key.substr(0, 2) / key).string();
}

const Cache::MemEntry* Cache::held(const std::string& key, const std::string& preimage) {
  auto it = mem_.find(key);
  if (it == mem_.end() || it->second.preimage != preimage) return nullptr;
  if (keep_) used_.insert(key);
  return &it->second;
}

void Cache::next_run() {
  std::lock_guard lock(mu_);
  file_hashes_.clear();
  if (!keep_) return;
  for (auto it = mem_.begin(); it != mem_.end();) it = used_.count(it->first) ? std::next(it) : mem_.erase(it);
  used_.clear();
}

ProbeResult Cache::probe(const std::string& key, const std::string& preimage) {
  ProbeResult res;
  if (!on_disk() || keep_) {
    std::lock_guard lock(mu_);
    if (const MemEntry* e = held(key, preimage)) {
      res.hit = true, res.warnings = e->warnings;
      return res;
    }
    if (!on_disk()) return res;
  }
  const std::string path = entry_path(key);
  std::string head;
  uint64_t size = 0;
  // The header is small: the preimage is a few hundred bytes. Read generously, then parse.
  if (!read_prefix(path, 64 * 1024, head, size)) return res;
  std::string stored;
  size_t at = 0;
  std::string problem = parse_header(head, size, stored, res.warnings, at);
  if (!problem.empty() && head.size() < size) {  // a long preimage or many warnings: read it all
    if (!read_prefix(path, size, head, size)) return res;
    problem = parse_header(head, size, stored, res.warnings, at);
  }
  if (problem.empty() && stored != preimage) problem = "its stored key preimage differs (hash collision or foreign entry)";
  if (!problem.empty()) {
    std::error_code ec;
    fs::remove(path, ec);
    res.problem = "cache entry dropped: " + problem;
    res.warnings.clear();
    return res;
  }
  ::utimensat(AT_FDCWD, path.c_str(), nullptr, 0);  // mark recently used, for LRU eviction
  res.hit = true;
  return res;
}

std::optional<std::vector<CachedOutput>> Cache::load(const std::string& key, const std::string& preimage,
                                                     std::string* problem) {
  if (!on_disk() || keep_) {
    std::lock_guard lock(mu_);
    if (const MemEntry* e = held(key, preimage)) return e->outputs;
    if (!on_disk()) {
      if (problem) *problem = "no cached result";
      return std::nullopt;
    }
  }
  const std::string path = entry_path(key);
  auto fail = [&](const std::string& why) -> std::optional<std::vector<CachedOutput>> {
    std::error_code ec;
    fs::remove(path, ec);
    if (problem) *problem = "cache entry dropped: " + why;
    return std::nullopt;
  };
  std::string bytes;
  try {
    bytes = read_file(path);
  } catch (const std::exception&) {
    if (problem) *problem = "cache entry vanished (evicted by another run)";
    return std::nullopt;
  }
  std::string stored;
  std::vector<std::string> warnings;
  size_t at = 0;
  if (std::string p = parse_header(bytes, bytes.size(), stored, warnings, at); !p.empty()) return fail(p);
  if (stored != preimage) return fail("its stored key preimage differs");
  try {
    Reader r(bytes);
    r.pod<std::array<char, 8>>();
    r.u32();
    r.u64();
    r.str();
    r.strings();
    const uint64_t raw_size = r.u64();
    const uint64_t checksum = r.u64();
    const std::string_view compressed = r.view();
    if (hash64(compressed) != checksum) return fail("checksum mismatch");
    if (raw_size > (uint64_t(1) << 36)) return fail("impossible payload size");
    // Uninitialised: the decompression writes every byte (a big mesh's payload is tens of MB).
    const std::unique_ptr<char[]> raw(new char[raw_size ? raw_size : 1]);
    const size_t got = ZSTD_decompress(raw.get(), raw_size, compressed.data(), compressed.size());
    if (ZSTD_isError(got) || got != raw_size) return fail("payload does not decompress");
    Reader pr(std::string_view(raw.get(), raw_size));
    const uint32_t count = pr.u32();
    std::vector<CachedOutput> outs;
    for (uint32_t i = 0; i < count; ++i) {
      CachedOutput o;
      o.port = pr.str();
      const std::string type = pr.str();
      const std::string_view data = pr.view();
      const ValueType* vt = find_value_type(type);
      if (!vt) return fail("holds a value of unknown type '" + type + "'");
      Reader vr(data);
      o.value = vt->deserialize(vr);
      if (!vr.done()) return fail("value '" + o.port + "' has trailing bytes");
      outs.push_back(std::move(o));
    }
    if (keep_) {
      std::lock_guard lock(mu_);
      mem_[key] = MemEntry{preimage, outs, warnings};
      used_.insert(key);
    }
    return outs;
  } catch (const std::exception& e) {
    return fail(std::string("payload is corrupt: ") + e.what());
  }
}

void Cache::store(const std::string& key, const std::string& preimage, const std::vector<CachedOutput>& outputs,
                  const std::vector<std::string>& warnings, std::string* problem) {
  if (!on_disk() || keep_) {
    std::lock_guard lock(mu_);
    mem_[key] = MemEntry{preimage, outputs, warnings};
    if (keep_) used_.insert(key);
    if (!on_disk()) return;
  }
  Writer payload;
  payload.u32(static_cast<uint32_t>(outputs.size()));
  for (const auto& o : outputs) {
    payload.str(o.port);
    payload.str(o.value->type_name());
    Writer vw;
    o.value->serialize(vw);
    payload.str(vw.bytes());
  }
  const std::string& raw = payload.bytes();
  std::string compressed(ZSTD_compressBound(raw.size()), '\0');
  // Level 1: the payloads are meshes and tables; higher levels cost time and gain little.
  const size_t n = ZSTD_compress(compressed.data(), compressed.size(), raw.data(), raw.size(), 1);
  if (ZSTD_isError(n)) {
    if (problem) *problem = "zstd failed";
    return;
  }
  compressed.resize(n);

  Writer body;
  body.str(preimage);
  body.strings(warnings);
  body.u64(raw.size());
  body.u64(hash64(compressed));
  body.str(compressed);
  Writer file;
  file.pod(kMagic);
  file.u32(kVersion);
  file.u64(kFixedHeader + body.bytes().size());
  std::string bytes = file.take() + body.bytes();
  try {
    write_file_atomically(entry_path(key), bytes, ReadOnly::Replace);  // another user's entry, in a cache a team shares
    stored_since_walk_ += bytes.size();
  } catch (const std::exception& e) {
    if (problem) *problem = e.what();
  }
}

std::optional<std::string> Cache::previous_preimage(const std::string& slot) {
  if (!on_disk()) return std::nullopt;
  try {
    return read_file((fs::path(dir_) / "explain" / hash_hex(slot)).string());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void Cache::remember_preimage(const std::string& slot, const std::string& preimage) {
  if (!on_disk()) return;
  try {
    write_file_atomically((fs::path(dir_) / "explain" / hash_hex(slot)).string(), preimage, ReadOnly::Replace);
  } catch (const std::exception&) {
    // --explain loses its memory for this node; the results are unaffected.
  }
}

namespace {
// Why a file a graph names cannot be read, for its message: "no such file" and, where the folder
// holds a file of a name close to it (a typo, another case, another extension), that name.
std::string missing_file(const std::string& path, int err) {
  if (err != ENOENT) return std::string("cannot open: ") + std::strerror(err);
  const fs::path p(path), folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return "no such file (its folder " + p.parent_path().string() + " is not there either)";
  std::vector<std::string> names;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  const std::string want = p.filename().string();
  std::string near;
  for (const std::string& n : names)  // another case first: a file made on Windows
    if (near.empty() && same_ignoring_case(n, want)) near = n;
  if (near.empty()) near = nearest(want, names);
  return near.empty() ? "no such file" : "no such file; did you mean '" + near + "'?";
}
}  // namespace

std::string Cache::file_hash(const std::string& path) {
  {
    std::lock_guard lock(mu_);
    auto it = file_hashes_.find(path);
    if (it != file_hashes_.end()) return it->second;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    throw std::runtime_error(path + ": " + missing_file(path, err));
  }
  const std::string index = on_disk() ? (fs::path(dir_) / "files" / hash_hex(path)).string() : "";
  const std::string stamp = std::to_string(st.st_size) + " " + std::to_string(mtime_ns(st)) + " ";
  std::string hash;
  if (!index.empty()) {
    try {
      const std::string rec = read_file(index);
      if (rec.size() == stamp.size() + 32 && rec.compare(0, stamp.size(), stamp) == 0) hash = rec.substr(stamp.size());
    } catch (const std::exception&) {
    }
  }
  if (hash.empty()) {
    hash = hash_hex(read_file(path));
    // Like git's "racily clean" rule: a file modified within the last two seconds may be changed
    // again within the same mtime tick, so its stamp is not trusted for the fast path.
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
    if (!index.empty() && now_ns - mtime_ns(st) > 2'000'000'000LL) {
      try {
        write_file_atomically(index, stamp + hash, ReadOnly::Replace);
      } catch (const std::exception&) {
      }
    }
  }
  std::lock_guard lock(mu_);
  file_hashes_[path] = hash;
  return hash;
}

void Cache::trim_if_due() {
  if (!on_disk()) return;
  // The walk over every entry costs a stat each: at the 12,000 entries of a few weeks' use, some
  // 40 ms, more than a sketch edit's whole rerun in `--watch`. So it is done at most once a minute
  // by all processes sharing the cache (the `trimmed` stamp's time), unless this process stored a
  // twentieth of the limit since its own last walk: the cache exceeds its limit by at most what a
  // minute of small runs stores.
  const fs::path stamp = fs::path(dir_) / "trimmed";
  std::error_code ec;
  const auto age = fs::file_time_type::clock::now() - fs::last_write_time(stamp, ec);  // (a stamp from the future does not count)
  if (!ec && stored_since_walk_ < limit_ / 20 && age >= age.zero() && age < std::chrono::seconds(60)) return;
  trim();
  std::ofstream(stamp, std::ios::trunc).flush();  // its time is what counts; a failure only means the next run walks
}

void Cache::trim() {
  if (!on_disk()) return;
  stored_since_walk_ = 0;
  struct Item {
    fs::path path;
    uint64_t size;
    int64_t time;  // modified, in ns since the epoch: the last use
  };
  std::vector<Item> items;
  uint64_t total = 0;
  std::error_code ec;
  // What a process killed while it stored left (kill -9: `<key>.tmp.<pid>...`), once stale
  // (stale_temporary), in the entries and beside them.
  auto left_by_a_kill = [](const fs::path& p) {
    if (p.filename().string().find(".tmp.") == std::string::npos || !stale_temporary(p.string())) return false;
    std::error_code rec;
    fs::remove(p, rec);
    return true;
  };
  for (const char* beside : {"explain", "files"})
    for (fs::directory_iterator it(fs::path(dir_) / beside, ec), end; !ec && it != end; it.increment(ec)) left_by_a_kill(it->path());
  ec.clear();
  for (auto it = fs::recursive_directory_iterator(fs::path(dir_) / "entries", ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec) || left_by_a_kill(it->path())) continue;
    struct stat st;  // one stat for both the size and the time (file_size and last_write_time each make one)
    if (::stat(it->path().c_str(), &st) != 0) continue;
    const uint64_t size = static_cast<uint64_t>(st.st_size);
    items.push_back({it->path(), size, int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec});
    total += size;
  }
  if (total <= limit_) return;
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.time < b.time; });
  for (const auto& item : items) {
    if (total <= limit_) break;
    fs::remove(item.path, ec);
    total -= item.size;
  }
}

CacheStats Cache::stats() {
  CacheStats s;
  s.dir = dir_;
  s.limit = limit_;
  if (!on_disk()) {
    s.entries = mem_.size();
    return s;
  }
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(fs::path(dir_) / "entries", ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    ++s.entries;
    s.bytes += it->file_size(ec);
  }
  return s;
}

void Cache::clean() {
  std::lock_guard lock(mu_);
  mem_.clear();
  file_hashes_.clear();
  if (!on_disk()) return;
  std::error_code ec;
  for (const char* sub : {"entries", "explain", "files"}) fs::remove_all(fs::path(dir_) / sub, ec);
}

}  // namespace scaffold::graph
