// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

namespace scaffold::graph {
namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  // One read of the whole file into a buffer of its size (a stream copy grows and copies it
  // several times, which for a cache entry of a big mesh cost more than decompressing it).
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error(path + ": read failed");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) throw std::runtime_error(path + ": read failed");
  // A file that grew meanwhile: take the rest too.
  for (char buf[65536]; in.read(buf, sizeof buf) || in.gcount() > 0;) bytes.append(buf, static_cast<size_t>(in.gcount()));
  return bytes;
}

static bool same_content(const std::string& path, const std::string& bytes) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec || size != bytes.size()) return false;
  try {
    return read_file(path) == bytes;
  } catch (const std::exception&) {
    return false;
  }
}

namespace {
// The temporary files of writes in progress, for remove_temporaries(), which may run in a signal
// handler: fixed slots of pointers a handler can read without a lock (more writes at once than
// slots only go unregistered).
constexpr int kSlots = 64;
std::atomic<const char*> in_flight[kSlots];

// A temporary file, registered for remove_temporaries() as long as this lives (held by pointer,
// so that its name stays where the slot points).
class InFlight {
 public:
  explicit InFlight(std::string path) : path_(std::move(path)) {
    for (int k = 0; k < kSlots; ++k) {
      const char* none = nullptr;
      if (in_flight[k].compare_exchange_strong(none, path_.c_str())) {
        slot_ = k;
        return;
      }
    }
  }
  ~InFlight() {
    if (slot_ >= 0) in_flight[slot_].store(nullptr);
  }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int slot_ = -1;
};

extern "C" void remove_temporaries_and_reraise(int sig) {
  remove_temporaries();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

// A unique name beside `path`, in its folder, so that rename() is atomic (same file system).
std::string beside_name(const std::string& path, const char* what) {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  return path + what + std::to_string(::getpid()) + "." + std::to_string(counter++) + "." + std::to_string(rd() % 100000);
}

// Writes `bytes` to a new temporary file beside `target` (its folder made if missing), with the
// permissions of the file there if there is one (a file made private stays private, a script
// stays executable), and returns it; throws naming `path`, the name the user gave, leaving no
// temporary file.
std::unique_ptr<InFlight> write_temporary(const std::string& path, const std::string& target_path, const std::string& bytes, ReadOnly read_only) {
  const fs::path target(target_path);
  std::error_code ec;
  if (target.has_parent_path() && !fs::is_directory(target.parent_path(), ec)) {
    // Said as what it is: the open below would say only "No such file or directory".
    const fs::path folder = target.parent_path();
    if (fs::exists(folder, ec)) throw std::runtime_error(path + ": cannot write: " + folder.string() + " is a file, not a folder");
    fs::create_directories(folder, ec);
    if (ec) throw std::runtime_error(path + ": cannot write: its folder " + folder.string() + " cannot be made: " + ec.message());
  }
  // A read-only file is not replaced, though the rename could (it needs only the folder to be
  // writable): a studio's version control (Perforce) keeps files read-only until they are opened
  // for edit, and an output replaced behind its back would be lost at the next sync, unsaid. As
  // DCC tools do, the write fails instead; as root too, so judged by the file's mode as well.
  struct stat was {};
  const bool exists = ::stat(target_path.c_str(), &was) == 0 && S_ISREG(was.st_mode);
  if (exists && read_only == ReadOnly::Refuse && ((was.st_mode & 0222) == 0 || ::access(target_path.c_str(), W_OK) != 0))
    throw std::runtime_error(path + ": cannot write: the file is read-only (open it for edit in version control, or make it writable)");
  auto flight = std::make_unique<InFlight>(beside_name(target_path, ".tmp."));
  const std::string& tmp = flight->path();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  if (exists) (void)::fchmod(fd, was.st_mode & 07777);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path + ": write failed: " + err);
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": write failed: " + err);
  }
  return flight;
}
}  // namespace

// By hand, a link at a time: fs::canonical fails on a link to nothing yet (an output's first
// write), and fs::weakly_canonical leaves such a link unresolved; the folders above need no
// resolving, since the kernel follows their links when the temporary is made and renamed.
std::string written_path(const std::string& path) {
  std::string at = path;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(at, ec)) || ec) return at;
    const fs::path to = fs::read_symlink(at, ec);
    if (ec) return at;
    at = to.is_absolute() ? to.string() : (fs::path(at).parent_path() / to).string();
  }
  throw std::runtime_error(path + ": cannot write: too many levels of symbolic links");
}

std::string file_key(const std::string& path) {
  try {
    std::error_code ec;
    const fs::path file = fs::weakly_canonical(written_path(path), ec);
    return ec ? path : file.string();
  } catch (const std::runtime_error&) {
    return path;
  }
}

namespace {
// Where a temporary's or kept copy's suffix begins in its file name (`name.tmp.<pid>.<n>.<r>`,
// `name.old.<pid>...`, as beside_name makes them), or npos.
size_t suffix_at(const std::string& file_name) {
  size_t mark = std::string::npos;
  for (const char* kind : {".tmp.", ".old."})
    if (const size_t at = file_name.rfind(kind); at != std::string::npos && at > 0 && (mark == std::string::npos || at > mark)) mark = at;
  return mark;
}
}  // namespace

bool stale_temporary(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  const size_t mark = suffix_at(name);
  if (mark == std::string::npos) return false;
  const std::string pid_text = name.substr(mark + 5, name.find('.', mark + 5) - mark - 5);
  if (pid_text.empty() || !std::all_of(pid_text.begin(), pid_text.end(), [](unsigned char c) { return std::isdigit(c); })) return false;
  std::error_code ec;
  const auto written = fs::last_write_time(path, ec);
  if (ec) return false;
  const auto age = fs::file_time_type::clock::now() - written;
  const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
  const bool gone = pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
  return (gone && age > std::chrono::minutes(1)) || age > std::chrono::hours(24);
}

void remove_stale_temporaries(const std::vector<std::string>& paths) {
  // Each folder read once, for the names of the targets in it.
  std::map<fs::path, std::set<std::string>> names_in;
  for (const std::string& path : paths) {
    std::string at;
    try {
      at = written_path(path);
    } catch (const std::runtime_error&) {
      continue;  // a loop of links: its write will say so
    }
    const fs::path target(at);
    names_in[target.has_parent_path() ? target.parent_path() : fs::path(".")].insert(target.filename().string());
  }
  for (const auto& [folder, names] : names_in) {
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string entry = it->path().filename().string();
      const size_t mark = suffix_at(entry);
      if (mark == std::string::npos || !names.count(entry.substr(0, mark)) || !stale_temporary(it->path().string())) continue;
      std::error_code rec;
      fs::remove(it->path(), rec);
    }
  }
}

void remove_temporaries() noexcept {
  for (auto& slot : in_flight)
    if (const char* path = slot.load()) ::unlink(path);
}

void remove_temporaries_on_signal() {
  struct sigaction sa {};
  sa.sa_handler = remove_temporaries_and_reraise;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

WriteResult write_file_atomically(const std::string& path, const std::string& bytes, ReadOnly read_only) {
  return write_files_atomically({{path, bytes}}, read_only).front();
}

std::vector<WriteResult> write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files, ReadOnly read_only) {
  std::vector<WriteResult> result(files.size(), WriteResult::Unchanged);
  // Every changed file to its temporary first: a full disk or a folder that cannot be written
  // stops the set before any target is touched.
  struct Staged {
    size_t index;
    std::unique_ptr<InFlight> tmp, kept;  // kept: a hard link to the target as it was, while the set goes in
    bool existed = false;
  };
  std::vector<Staged> staged;
  // Each target through any symbolic link at its path, so that the link stays (written_path).
  std::vector<std::string> targets;
  for (const auto& [path, bytes] : files) targets.push_back(written_path(path));
  auto discard = [&](size_t from) {
    for (size_t k = from; k < staged.size(); ++k) ::unlink(staged[k].tmp->path().c_str());
  };
  for (size_t i = 0; i < files.size(); ++i) {
    if (same_content(files[i].first, files[i].second)) continue;
    try {
      staged.push_back({i, write_temporary(files[i].first, targets[i], files[i].second, read_only), nullptr, false});
    } catch (...) {
      discard(0);
      throw;
    }
  }
  // Then the renames, each target kept under a second name until the last is in, so that a
  // rename that fails can put back the ones before it (a target that was not there is removed).
  for (size_t k = 0; k < staged.size(); ++k) {
    const std::string& named = files[staged[k].index].first;
    const std::string& path = targets[staged[k].index];
    if (staged.size() > 1 && ::access(path.c_str(), F_OK) == 0) {
      staged[k].existed = true;
      staged[k].kept = std::make_unique<InFlight>(beside_name(path, ".old."));
      if (::link(path.c_str(), staged[k].kept->path().c_str()) != 0) staged[k].kept.reset();  // no hard links here: no undo for it
    }
    if (::rename(staged[k].tmp->path().c_str(), path.c_str()) != 0) {
      const std::string err = std::strerror(errno);
      discard(k);
      if (staged[k].kept) ::unlink(staged[k].kept->path().c_str());
      for (size_t j = 0; j < k; ++j) {
        const std::string& done = targets[staged[j].index];
        if (staged[j].kept) ::rename(staged[j].kept->path().c_str(), done.c_str());
        else if (!staged[j].existed) ::unlink(done.c_str());
      }
      throw std::runtime_error(named + ": cannot replace: " + err);
    }
  }
  for (const Staged& s : staged) {
    if (s.kept) ::unlink(s.kept->path().c_str());
    result[s.index] = WriteResult::Written;
  }
  return result;
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace scaffold::graph
