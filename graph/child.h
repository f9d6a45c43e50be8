// scaffold — graph engine. SPDX-License-Identifier: MIT
// Reading a damaged file in a child process, so that a library that crashes or loops on it ends in
// an error naming the file, not in the end of the run: what LoadMesh's Assimp readers and the
// picture reader (OpenImageIO) share.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace scaffold::graph {

// How long a reader may take on a file of `bytes`: a minute and two seconds a megabyte, or the
// environment's SCAFFOLD_READ_TIMEOUT (seconds), a build system's own limit.
double read_timeout_seconds(size_t bytes);

// Writes all of `size` bytes to `fd` (to a socket, without SIGPIPE where its reader has gone);
// false if it could not.
bool write_all(int fd, const void* data, size_t size);

enum class ChildRead { Done, Closed, Late };
using Deadline = std::chrono::steady_clock::time_point;

// Reads `need` bytes into `into` from a child's `from`, meanwhile keeping the last 64 KiB of what
// it says on `err_fd` in `said`. Closed: `from` reached its end first (the child ended); Late:
// `deadline` passed first.
ChildRead read_exactly(int from, int err_fd, char* into, size_t need, std::string& said, Deadline deadline);
// Appends what a child writes to `from` to `out` until it closes it (Done), or until `deadline`
// (Late); `said` as above.
ChildRead read_to_end(int from, int err_fd, std::string& out, std::string& said, Deadline deadline);

// How a child that did not end well ended: " (Segmentation fault)" for a signal, "" for an exit;
// then the last line of what it said, as ": <line>", where it said anything (an assertion names
// its file and line there).
std::string how_it_ended(int status, const std::string& said);

}  // namespace scaffold::graph
