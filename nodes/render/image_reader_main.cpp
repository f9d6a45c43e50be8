// scaffold — render library. SPDX-License-Identifier: MIT
// scaffold-image-reader: reads pictures for scaffold, which starts it (image_reader.h). Its
// requests come on its standard input, a socket, and its answers go back on the same socket.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>

#include "graph/child.h"
#include "graph/heap.h"
#include "nodes/render/image_reader.h"

namespace {
using namespace scaffold::render;

bool read_all(int fd, void* into, size_t size) {
  char* p = static_cast<char*>(into);
  for (size_t at = 0; at < size;) {
    const ssize_t n = ::read(fd, p + at, size - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return true;
}

bool answer(int fd, const ImageReply& a, const void* rest, size_t size) {
  return scaffold::graph::write_all(fd, &a, sizeof a) && scaffold::graph::write_all(fd, rest, size);
}

}  // namespace

int main(int argc, char** argv) {
  scaffold::graph::keep_heap_in_huge_pages();  // a picture's floats paged in at 2 MiB a fault
  // Ended with scaffold, so that a run stopped while a reader loops leaves nothing behind: between
  // requests the socket's end says so; during one, a look every second at whose child it is.
  // (Not PR_SET_PDEATHSIG, which fires when the thread that started it ends: one of the graph's.)
  const pid_t parent = argc < 2 ? 0 : static_cast<pid_t>(std::atol(argv[1]));
  if (::getppid() != parent) return 4;
  std::thread([parent] {
    for (;;) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      if (::getppid() != parent) ::_exit(4);
    }
  }).detach();
  // The socket moves off the standard streams, which get what libraries print there: on 1, it
  // would be taken for an answer.
  const int fd = ::dup(0);
  if (fd < 0 || ::dup2(2, 1) < 0) return 5;
  ::close(0);
  const std::string hash = SCAFFOLD_IMAGE_READER_HASH;
  const uint64_t hash_size = hash.size();
  if (!scaffold::graph::write_all(fd, &hash_size, sizeof hash_size) || !scaffold::graph::write_all(fd, hash.data(), hash.size())) return 3;
  for (ImageRequest q; read_all(fd, &q, sizeof q);) {
    // A name or image of more than 4 GiB is no request of scaffold's.
    if (q.name_size > (uint64_t(1) << 32) || q.extension_size > 4096) return 6;
    std::string name(q.name_size, '\0'), extension(q.extension_size, '\0');
    if (!read_all(fd, name.data(), name.size()) || !read_all(fd, extension.data(), extension.size())) return 0;
    ImageReply a;
    in_process::Picture img;
    std::string error;
    try {
      switch (q.op) {
        case ImageRequest::Read: img = in_process::read(name); break;
        case ImageRequest::ReadSubimage: img = in_process::read_subimage(name, q.index, q.upright != 0); break;
        case ImageRequest::Count: a.count = in_process::count_subimages(name); break;
        case ImageRequest::Decode: img = in_process::decode(name, extension); break;
        default: error = "the picture reader was asked for what it does not do (" + std::to_string(q.op) + ")";
      }
    } catch (const std::exception& e) {
      error = *e.what() ? e.what() : "the picture cannot be read";  // never empty: empty is no error
    }
    bool sent;
    if (!error.empty()) {
      a.error_size = error.size();
      sent = answer(fd, a, error.data(), error.size());
    } else {
      a.ok = 1, a.width = img.width, a.height = img.height, a.channels = img.channels, a.alpha = img.alpha, a.x = img.x, a.y = img.y;
      a.pixel_count = img.count();
      sent = answer(fd, a, img.pixels.get(), img.count() * sizeof(float));
    }
    if (!sent) return 3;
  }
  return 0;
}
