// scaffold — graph engine. SPDX-License-Identifier: MIT
// What `scaffold run --watch` watches: the files a graph reads, each by its stat stamp (size,
// modification time to the nanosecond, inode), so that an editor's save is seen whether it
// rewrites the file in place or writes a new one and renames it over the old (Inkscape, vim).
// Polled rather than watched through inotify: a graph reads a handful of files, a stat each costs
// microseconds, and polling also sees a file that was missing come back, or a folder replaced.
#pragma once

#include <string>
#include <vector>

namespace scaffold::graph {

class FileStamps {
 public:
  FileStamps() = default;
  // Takes each file's stamp now; a file that is missing has the stamp "missing".
  explicit FileStamps(std::vector<std::string> paths);
  // Takes one more file's stamp now.
  void add(const std::string& path);
  // One more file, found only by the run that read it (a texture beside a mesh): its stamp is taken
  // now, but if it was modified at or after `since_ns` (the run's start, wall clock), it may have
  // been saved after the run read it, so it counts as changed.
  void add_read_since(const std::string& path, long long since_ns);
  const std::vector<std::string>& paths() const { return paths_; }
  // The files whose stamp differs from the one taken, in the order given.
  std::vector<std::string> changed() const;

 private:
  struct Stamp {
    bool exists = false;
    long long size = 0, mtime_ns = 0;
    unsigned long long inode = 0;
    bool operator==(const Stamp&) const = default;
  };
  static Stamp stamp(const std::string& path);
  std::vector<std::string> paths_;
  std::vector<Stamp> stamps_;
};

}  // namespace scaffold::graph
