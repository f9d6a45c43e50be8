// scaffold — render library. SPDX-License-Identifier: MIT
// Finds and opens scaffold's plugins, the image plugin on first use (see image_plugin.h).
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "nodes/render/image_plugin.h"

namespace scaffold::render {

void* open_plugin(const std::string& file, std::string& failure, std::string* where) {
  namespace fs = std::filesystem;
  std::vector<fs::path> places;
  if (const char* d = std::getenv("SCAFFOLD_PLUGIN_DIR"); d && *d) places.emplace_back(d);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    places.push_back(exe.parent_path());
    places.push_back(exe.parent_path().parent_path());
    places.push_back((exe.parent_path() / SCAFFOLD_INSTALLED_PLUGINS).lexically_normal());  // cmake --install's
  }
  places.emplace_back(SCAFFOLD_PLUGIN_DIR);
  std::string tried;
  for (const auto& dir : places) {
    const fs::path lib = dir / file;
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

Image read_image(const std::string& path) {
  Image img;
  float* px = nullptr;
  check(plugin().read(path.c_str(), &px, &img.width, &img.height, &img.channels, &img.alpha), path + ": cannot read the image: ");
  img.pixels.assign(px, px + static_cast<size_t>(img.width) * img.height * img.channels);
  plugin().free(px);
  return img;
}

Image read_subimage(const std::string& path, int index, int* x, int* y, bool upright) {
  Image img;
  float* px = nullptr;
  check(plugin().read_subimage(path.c_str(), index, upright ? 1 : 0, &px, &img.width, &img.height, &img.channels, &img.alpha, x, y),
        path + ": cannot read its subimage " + std::to_string(index) + ": ");
  if (px) img.pixels.assign(px, px + static_cast<size_t>(img.width) * img.height * img.channels);
  plugin().free(px);
  return img;
}

int count_subimages(const std::string& path) {
  int n = 0;
  check(plugin().count(path.c_str(), &n), path + ": cannot read the image: ");
  return n;
}

Image decode_image(const std::string& bytes, const std::string& extension) {
  Image img;
  float* px = nullptr;
  char* failed = plugin().decode(bytes.data(), bytes.size(), extension.c_str(), &px, &img.width, &img.height, &img.channels, &img.alpha);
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
        char* again = plugin().read(where.c_str(), &px, &img.width, &img.height, &img.channels, &img.alpha);
        read = !again;
        plugin().free(again);
      }
      std::filesystem::remove(where, ec);
    }
    if (!read) check(failed, "cannot decode the " + extension + " image: ");
    plugin().free(failed);
  }
  img.pixels.assign(px, px + static_cast<size_t>(img.width) * img.height * img.channels);
  plugin().free(px);
  return img;
}

}  // namespace scaffold::render
