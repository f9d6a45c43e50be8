// scaffold — render library. SPDX-License-Identifier: MIT
// Finds and opens scaffold's plugins, the image plugin on first use (see image_plugin.h), and
// reads pictures through the picture reader (image_reader.h).
#include <dlfcn.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "graph/child.h"
#include "nodes/render/image_reader.h"

namespace scaffold::render {

std::vector<std::string> plugin_places() {
  namespace fs = std::filesystem;
  std::vector<std::string> places;
  if (const char* d = std::getenv("SCAFFOLD_PLUGIN_DIR"); d && *d) places.emplace_back(d);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    places.push_back(exe.parent_path().string());
    places.push_back(exe.parent_path().parent_path().string());
    places.push_back((exe.parent_path() / SCAFFOLD_INSTALLED_PLUGINS).lexically_normal().string());  // cmake --install's
  }
  places.emplace_back(SCAFFOLD_PLUGIN_DIR);
  return places;
}

void* open_plugin(const std::string& file, std::string& failure, std::string* where) {
  namespace fs = std::filesystem;
  const std::vector<std::string> places = plugin_places();
  std::string tried;
  for (const auto& dir : places) {
    const fs::path lib = fs::path(dir) / file;
    tried += (tried.empty() ? "" : ", ") + lib.string();
    if (void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      if (where) *where = lib.string();
      return h;
    }
  }
  failure = "cannot load the plugin " + file + " (tried " + tried + ")";
  return nullptr;
}

namespace {

struct Plugin {
  decltype(&scaffold_image_read) read = nullptr;
  decltype(&scaffold_image_read_subimage) read_subimage = nullptr;
  decltype(&scaffold_image_count) count = nullptr;
  decltype(&scaffold_image_decode) decode = nullptr;
  decltype(&scaffold_image_free) free = nullptr;
};

const Plugin& plugin() {
  static std::once_flag once;
  static Plugin p;
  static std::string failure;
  std::call_once(once, [] {
    std::string where;
    void* h = open_plugin("libscaffold_image.so", failure, &where);
    if (!h) return;
    // Built from another image_plugin.h, its entry points may take other arguments.
    auto layout = reinterpret_cast<decltype(&scaffold_image_layout)>(dlsym(h, "scaffold_image_layout"));
    if (!layout || std::string(layout()) != SCAFFOLD_IMAGE_PLUGIN_HASH) {
      failure = "the image plugin " + where + " is from another build of scaffold: rebuild it, or remove that stale copy";
      return;
    }
    p.read = reinterpret_cast<decltype(p.read)>(dlsym(h, "scaffold_image_read"));
    p.read_subimage = reinterpret_cast<decltype(p.read_subimage)>(dlsym(h, "scaffold_image_read_subimage"));
    p.count = reinterpret_cast<decltype(p.count)>(dlsym(h, "scaffold_image_count"));
    p.decode = reinterpret_cast<decltype(p.decode)>(dlsym(h, "scaffold_image_decode"));
    p.free = reinterpret_cast<decltype(p.free)>(dlsym(h, "scaffold_image_free"));
    if (!p.read || !p.read_subimage || !p.count || !p.decode || !p.free) failure = "the image plugin lacks its entry points", p = Plugin{};
  });
  if (!p.read) throw std::runtime_error(failure);
  return p;
}

void check(char* err, const std::string& what) {
  if (!err) return;
  const std::string msg = what + err;
  plugin().free(err);
  throw std::runtime_error(msg);
}

}  // namespace

namespace in_process {

Picture::Picture() : pixels(nullptr, [](float*) {}) {}

Image Picture::image() const {
  Image img;
  img.width = width, img.height = height, img.channels = channels, img.alpha = alpha;
  if (pixels) img.pixels.assign(pixels.get(), pixels.get() + count());
  return img;
}

namespace {
// Takes the plugin's pixels, to be freed by it.
void hold(Picture& p, float* px) { p.pixels = std::unique_ptr<float, void (*)(float*)>(px, [](float* q) { plugin().free(q); }); }
}  // namespace

Picture read(const std::string& path) {
  Picture p;
  float* px = nullptr;
  char* failed = plugin().read(path.c_str(), &px, &p.width, &p.height, &p.channels, &p.alpha);
  hold(p, px);
  check(failed, path + ": cannot read the image: ");
  return p;
}

Picture read_subimage(const std::string& path, int index, bool upright) {
  Picture p;
  float* px = nullptr;
  char* failed = plugin().read_subimage(path.c_str(), index, upright ? 1 : 0, &px, &p.width, &p.height, &p.channels, &p.alpha, &p.x, &p.y);
  hold(p, px);
  check(failed, path + ": cannot read its subimage " + std::to_string(index) + ": ");
  return p;
}

int count_subimages(const std::string& path) {
  int n = 0;
  check(plugin().count(path.c_str(), &n), path + ": cannot read the image: ");
  return n;
}

Picture decode(const std::string& bytes, const std::string& extension) {
  Picture p;
  float* px = nullptr;
  char* failed = plugin().decode(bytes.data(), bytes.size(), extension.c_str(), &px, &p.width, &p.height, &p.channels, &p.alpha);
  hold(p, px);
  if (failed) {
    // Some of OpenImageIO 2.4's readers read only from a file (its DDS reader hits the end of
    // the bytes it is given in memory): through a temporary file, then.
    std::error_code ec;
    std::string where = (std::filesystem::temp_directory_path(ec) / ("scaffold-image-XXXXXX" + extension)).string();
    const int fd = ::mkstemps(where.data(), static_cast<int>(extension.size()));
    bool read = false;
    if (fd >= 0) {
      const bool written = ::write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size());
      ::close(fd);
      if (written) {
        px = nullptr;
        char* again = plugin().read(where.c_str(), &px, &p.width, &p.height, &p.channels, &p.alpha);
        hold(p, px);
        read = !again;
        plugin().free(again);
      }
      std::filesystem::remove(where, ec);
    }
    if (!read) check(failed, "cannot decode the " + extension + " image: ");
    plugin().free(failed);
  }
  return p;
}

}  // namespace in_process

namespace {

// The reader of this run (image_reader.h), started on first use; one request at a time.
class Reader {
 public:
  // Asks the reader `q` about `name` (a path, or a Decode's bytes); `what` names it in errors, as
  // the path or "a .png image". Returns false where there is no reader, to read it here.
  bool ask(ImageRequest q, const std::string& name, const std::string& extension, const std::string& what, Image& img, int* x,
           int* y, int* count) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pid_ < 0 && !start()) return false;
    q.name_size = name.size(), q.extension_size = extension.size();
    const double seconds = graph::read_timeout_seconds(q.op == ImageRequest::Decode ? name.size() : file_size(name));
    const graph::Deadline deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(1000 * seconds));
    said_.clear();
    ImageReply a;
    auto send = [&] {
      return graph::write_all(socket_, &q, sizeof q) && graph::write_all(socket_, name.data(), name.size()) &&
             graph::write_all(socket_, extension.data(), extension.size());
    };
    bool sent = send();
    if (!sent) {  // it ended between requests (killed, say): a new one is asked, not blamed on this picture
      stop(true);
      if (!start()) return false;
      sent = send();
    }
    graph::ChildRead got = graph::ChildRead::Closed;
    if (sent) got = graph::read_exactly(socket_, err_, reinterpret_cast<char*>(&a), sizeof a, said_, deadline);
    std::string error;
    // An answer no reader of this build gives (an error of over a MiB; pixels that are not the
    // picture's: a layer with no pixels has none, whatever its size) is taken as a crash.
    const bool whole = a.ok ? a.width >= 0 && a.height >= 0 && a.channels >= 0 &&
                                  (a.pixel_count == 0 || a.pixel_count == static_cast<uint64_t>(a.width) * static_cast<uint64_t>(a.height) *
                                                                             static_cast<uint64_t>(a.channels))
                            : a.error_size <= (1 << 20);
    if (got == graph::ChildRead::Done && !whole) {
      got = graph::ChildRead::Closed;
    } else if (got == graph::ChildRead::Done && !a.ok) {
      error.resize(a.error_size);
      got = graph::read_exactly(socket_, err_, error.data(), error.size(), said_, deadline);
    } else if (got == graph::ChildRead::Done) {
      img.width = a.width, img.height = a.height, img.channels = a.channels, img.alpha = a.alpha;
      img.pixels.resize(a.pixel_count);
      got = graph::read_exactly(socket_, err_, reinterpret_cast<char*>(img.pixels.data()), a.pixel_count * sizeof(float), said_, deadline);
    }
    if (got != graph::ChildRead::Done) {
      const int status = stop(got == graph::ChildRead::Late);
      // "scan.png: OpenImageIO crashed reading it", "OpenImageIO crashed decoding a .tga image".
      const bool decoding = q.op == ImageRequest::Decode;
      const std::string who = decoding ? "OpenImageIO " : what + ": OpenImageIO ", doing = decoding ? "decoding " + what : "reading it";
      if (got == graph::ChildRead::Late)
        throw std::runtime_error(who + "did not finish " + doing + " in " + std::to_string(static_cast<int>(std::ceil(seconds))) +
                                 " s, and was stopped (a damaged file can make its readers loop; SCAFFOLD_READ_TIMEOUT sets the limit)");
      throw std::runtime_error(who + "crashed " + doing + graph::how_it_ended(status, said_) +
                               "; the picture is damaged, or OpenImageIO cannot read this kind of it");
    }
    if (!a.ok) throw std::runtime_error(error);
    if (x) *x = a.x;
    if (y) *y = a.y;
    if (count) *count = a.count;
    return true;
  }

  ~Reader() { stop(true); }

 private:
  static size_t file_size(const std::string& path) {
    std::error_code ec;
    const uintmax_t n = std::filesystem::file_size(path, ec);
    return ec ? 0 : static_cast<size_t>(n);
  }

  // Starts the reader: false where there is none, or it cannot be started. One from another build
  // is refused.
  bool start() {
    namespace fs = std::filesystem;
    std::string exe;
    for (const std::string& dir : plugin_places())
      if (::access((fs::path(dir) / kImageReader).c_str(), X_OK) == 0) {
        exe = (fs::path(dir) / kImageReader).string();
        break;
      }
    if (exe.empty()) return false;
    int sv[2], err[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) return false;
    if (::pipe2(err, O_CLOEXEC) != 0) {
      ::close(sv[0]), ::close(sv[1]);
      return false;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, sv[1], 0);
    posix_spawn_file_actions_adddup2(&actions, err[1], 2);
    const std::string parent = std::to_string(::getpid());
    char* argv[] = {exe.data(), const_cast<char*>(parent.c_str()), nullptr};
    pid_t pid = -1;
    const int failed = ::posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(sv[1]), ::close(err[1]);
    if (failed != 0) {
      ::close(sv[0]), ::close(err[0]);
      return false;
    }
    pid_ = pid, socket_ = sv[0], err_ = err[0];
    // Its first words: the hash of the image_reader.h it was built from.
    const graph::Deadline deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    uint64_t size = 0;
    std::string hash;
    said_.clear();
    if (graph::read_exactly(socket_, err_, reinterpret_cast<char*>(&size), sizeof size, said_, deadline) == graph::ChildRead::Done &&
        size < 256) {
      hash.resize(size);
      if (graph::read_exactly(socket_, err_, hash.data(), size, said_, deadline) != graph::ChildRead::Done) hash.clear();
    }
    if (hash != SCAFFOLD_IMAGE_READER_HASH) {
      const int status = stop(true);
      throw std::runtime_error(hash.empty() ? "the picture reader " + exe + " did not start" + graph::how_it_ended(status, said_)
                                            : "the picture reader " + exe +
                                                  " is from another build of scaffold: rebuild it, or remove that stale copy");
    }
    return true;
  }

  // Ends the reader (`kill`: at once) and returns how it ended.
  int stop(bool kill) {
    if (pid_ < 0) return 0;
    if (kill) ::kill(pid_, SIGKILL);
    ::close(socket_), ::close(err_);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1, socket_ = -1, err_ = -1;
    return status;
  }

  std::mutex mutex_;
  pid_t pid_ = -1;
  int socket_ = -1, err_ = -1;
  std::string said_;  // what the reader said to its standard error during a request
};

Reader& reader() {
  static Reader r;
  return r;
}

}  // namespace

Image read_image(const std::string& path) {
  ImageRequest q;
  q.op = ImageRequest::Read;
  Image img;
  if (!reader().ask(q, path, "", path, img, nullptr, nullptr, nullptr)) return in_process::read(path).image();
  return img;
}

Image read_subimage(const std::string& path, int index, int* x, int* y, bool upright) {
  ImageRequest q;
  q.op = ImageRequest::ReadSubimage, q.index = index, q.upright = upright ? 1 : 0;
  Image img;
  if (!reader().ask(q, path, "", path, img, x, y, nullptr)) {
    const in_process::Picture p = in_process::read_subimage(path, index, upright);
    if (x) *x = p.x;
    if (y) *y = p.y;
    return p.image();
  }
  return img;
}

int count_subimages(const std::string& path) {
  ImageRequest q;
  q.op = ImageRequest::Count;
  Image img;
  int n = 0;
  if (!reader().ask(q, path, "", path, img, nullptr, nullptr, &n)) return in_process::count_subimages(path);
  return n;
}

Image decode_image(const std::string& bytes, const std::string& extension) {
  ImageRequest q;
  q.op = ImageRequest::Decode;
  Image img;
  if (!reader().ask(q, bytes, extension, "a " + extension + " image", img, nullptr, nullptr, nullptr))
    return in_process::decode(bytes, extension).image();
  return img;
}

}  // namespace scaffold::render
