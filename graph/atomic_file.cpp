// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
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

WriteResult write_file_atomically(const std::string& path, const std::string& bytes) {
  if (same_content(path, bytes)) return WriteResult::Unchanged;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);

  // A unique temporary name in the same folder, so that rename() is atomic (same file system).
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." +
                          std::to_string(counter++) + "." + std::to_string(rd() % 100000);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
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
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot replace: " + err);
  }
  return WriteResult::Written;
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace scaffold::graph
