// scaffold — fuzzing. SPDX-License-Identifier: MIT
// The readers fuzzed from files read from a path: each input is written to a folder of this
// process's own (a .gltf's buffers, an OBJ's .mtl, are looked for beside it).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace scaffold::fuzz {

// `bytes` written as `name` in the folder of `target` for this process; returns its path.
inline std::string scratch_file(const std::string& target, const std::string& name, const std::string& bytes) {
  static const std::filesystem::path folder = [&] {
    const auto d = std::filesystem::temp_directory_path() / ("scaffold-" + target + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = (folder / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

}  // namespace scaffold::fuzz
