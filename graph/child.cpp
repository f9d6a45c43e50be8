// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/child.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace scaffold::graph {

double read_timeout_seconds(size_t bytes) {
  if (const char* given = std::getenv("SCAFFOLD_READ_TIMEOUT")) {
    char* end = nullptr;
    const double v = std::strtod(given, &end);
    if (end != given && v > 0 && std::isfinite(v)) return v;
  }
  return 60 + 2 * static_cast<double>(bytes) / (1 << 20);
}

bool write_all(int fd, const void* data, size_t size) {
  struct stat st {};
  const bool socket = ::fstat(fd, &st) == 0 && S_ISSOCK(st.st_mode);
  const char* p = static_cast<const char*>(data);
  for (size_t at = 0; at < size;) {
    const ssize_t n = socket ? ::send(fd, p + at, size - at, MSG_NOSIGNAL) : ::write(fd, p + at, size - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return true;
}

namespace {

// Keeps the last 64 KiB of what a child says.
void keep_said(std::string& said, const char* bytes, size_t n) {
  said.append(bytes, n);
  if (said.size() > (1 << 16)) said.erase(0, said.size() - (1 << 16));
}

// Waits for `from` or `err_fd` until `deadline` and reads what is ready: up to `room` of `from`'s
// bytes into `into` (`got`: how many), `err_fd`'s into `said`. Returns Late at the deadline,
// Closed where `from` ended (after reading what the child said to its end, for a while), else
// Done.
ChildRead step(int from, int& err_fd, std::string& said, Deadline deadline, char* into, size_t room, size_t& got) {
  got = 0;
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
  if (left <= 0) return ChildRead::Late;
  pollfd fds[2] = {{from, POLLIN, 0}, {err_fd, POLLIN, 0}};
  const int ready = ::poll(fds, 2, static_cast<int>(std::min<int64_t>(left, INT_MAX)));
  if (ready < 0) return errno == EINTR ? ChildRead::Done : ChildRead::Closed;
  char buffer[1 << 16];
  if (err_fd >= 0 && (fds[1].revents & (POLLIN | POLLHUP | POLLERR))) {
    const ssize_t n = ::read(err_fd, buffer, sizeof buffer);
    if (n > 0) keep_said(said, buffer, static_cast<size_t>(n));
    else if (n == 0 || errno != EINTR) err_fd = -1;
  }
  if (!(fds[0].revents & (POLLIN | POLLHUP | POLLERR))) return ChildRead::Done;
  const ssize_t n = ::read(from, into, room);
  if (n > 0) {
    got = static_cast<size_t>(n);
    return ChildRead::Done;
  }
  if (n < 0 && errno == EINTR) return ChildRead::Done;
  // The child closed its end, or died: what it said last, to its end (a dying child's last words
  // may still be in the pipe), for at most a second.
  const Deadline last = std::min(deadline, std::chrono::steady_clock::now() + std::chrono::seconds(1));
  while (err_fd >= 0) {
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(last - std::chrono::steady_clock::now()).count();
    pollfd e{err_fd, POLLIN, 0};
    if (wait <= 0 || ::poll(&e, 1, static_cast<int>(wait)) <= 0) break;
    const ssize_t k = ::read(err_fd, buffer, sizeof buffer);
    if (k > 0) keep_said(said, buffer, static_cast<size_t>(k));
    else if (k == 0 || errno != EINTR) break;
  }
  return ChildRead::Closed;
}

}  // namespace

ChildRead read_exactly(int from, int err_fd, char* into, size_t need, std::string& said, Deadline deadline) {
  for (size_t at = 0, got = 0; at < need; at += got)
    if (const ChildRead r = step(from, err_fd, said, deadline, into + at, need - at, got); r != ChildRead::Done) return r;
  return ChildRead::Done;
}

ChildRead read_to_end(int from, int err_fd, std::string& out, std::string& said, Deadline deadline) {
  char buffer[1 << 16];
  for (size_t got = 0;;) {
    const ChildRead r = step(from, err_fd, said, deadline, buffer, sizeof buffer, got);
    out.append(buffer, got);
    if (r != ChildRead::Done) return r == ChildRead::Closed ? ChildRead::Done : r;
  }
}

std::string how_it_ended(int status, const std::string& said) {
  std::string out = WIFSIGNALED(status) ? std::string(" (") + ::strsignal(WTERMSIG(status)) + ")" : std::string();
  std::string last = said.substr(0, said.find_last_not_of('\n') + 1);
  last = last.substr(last.find_last_of('\n') + 1);
  if (last.size() > 300) last = last.substr(0, 300);
  return last.empty() ? out : out + ": " + last;
}

}  // namespace scaffold::graph
