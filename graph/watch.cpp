// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/watch.h"

#include <sys/stat.h>

namespace scaffold::graph {

FileStamps::FileStamps(std::vector<std::string> paths) : paths_(std::move(paths)) {
  for (const auto& p : paths_) stamps_.push_back(stamp(p));
}

void FileStamps::add(const std::string& path) {
  paths_.push_back(path);
  stamps_.push_back(stamp(path));
}

void FileStamps::add_read_since(const std::string& path, long long since_ns) {
  Stamp s = stamp(path);
  if (s.exists && s.mtime_ns >= since_ns) s = Stamp{false, -1, -1, 0};  // matches no stamp, missing or not
  paths_.push_back(path);
  stamps_.push_back(s);
}

FileStamps::Stamp FileStamps::stamp(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return {true, static_cast<long long>(st.st_size), static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec,
          static_cast<unsigned long long>(st.st_ino)};
}

std::vector<std::string> FileStamps::changed() const {
  std::vector<std::string> out;
  for (size_t i = 0; i < paths_.size(); ++i)
    if (!(stamp(paths_[i]) == stamps_[i])) out.push_back(paths_[i]);
  return out;
}

}  // namespace scaffold::graph
