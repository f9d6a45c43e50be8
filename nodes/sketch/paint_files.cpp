// scaffold — sketch library. SPDX-License-Identifier: MIT
// Krita and OpenRaster documents (paint_files.h), through minizip.
#include "nodes/sketch/paint_files.h"

#include <unzip.h>

#include <memory>
#include <stdexcept>

#include "graph/atomic_file.h"

namespace scaffold::sketch {
namespace {

using Archive = std::unique_ptr<void, int (*)(unzFile)>;

// A member's bytes; false where the archive has no such member. Throws for a damaged one.
bool member(const Archive& zip, const std::string& path, const char* name, std::string& bytes) {
  if (unzLocateFile(zip.get(), name, 1) != UNZ_OK) return false;
  unz_file_info64 info{};
  if (unzGetCurrentFileInfo64(zip.get(), &info, nullptr, 0, nullptr, 0, nullptr, 0) != UNZ_OK || unzOpenCurrentFile(zip.get()) != UNZ_OK)
    throw std::runtime_error(path + ": the archive is damaged (its " + name + " cannot be read); export a PNG");
  // The size the archive gives is checked before room is made for it: a damaged one (or a zip
  // bomb's) of gigabytes would be allocated, and filled, first. A document's picture is a PNG.
  constexpr uint64_t kMostBytes = uint64_t(1) << 30;
  if (info.uncompressed_size > kMostBytes)
    throw std::runtime_error(path + ": the archive is damaged (its " + name + " says it holds " + std::to_string(info.uncompressed_size) +
                             " bytes, more than the 1 GiB a picture of a sketch could); export a PNG");
  bytes.resize(info.uncompressed_size);
  size_t got = 0;
  while (got < bytes.size()) {
    const int n = unzReadCurrentFile(zip.get(), bytes.data() + got, static_cast<unsigned>(std::min<size_t>(bytes.size() - got, 1 << 30)));
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  // Closing checks the member's CRC: a picture whose bytes were damaged is refused, not read.
  if (unzCloseCurrentFile(zip.get()) != UNZ_OK || got != bytes.size())
    throw std::runtime_error(path + ": the archive is damaged (its " + name + " fails its checksum); export a PNG");
  return true;
}

}  // namespace

bool is_paint_document(const std::string& e) { return e == ".kra" || e == ".krz" || e == ".ora"; }

render::Image read_paint_document(const std::string& path) {
  const bool krita = graph::lower_extension(path) != ".ora";
  const std::string program = krita ? "Krita" : "OpenRaster";
  Archive zip(unzOpen64(path.c_str()), unzClose);
  if (!zip) throw std::runtime_error(path + ": not a " + program + " document (it is not a zip archive)");
  std::string mimetype;
  const std::string expected = krita ? "application/x-krita" : "image/openraster";
  if (!member(zip, path, "mimetype", mimetype) || mimetype.rfind(expected, 0) != 0)
    throw std::runtime_error(path + ": not a " + program + " document (its mimetype is '" + mimetype + "', not '" + expected + "')");
  std::string png;
  if (!member(zip, path, "mergedimage.png", png))
    throw std::runtime_error(path + ": the " + program + " document holds no picture of its layers together (mergedimage.png): save it "
                                    "again from " + (krita ? "Krita" : "its program") + ", or export a PNG");
  try {
    return render::decode_image(png, ".png");
  } catch (const std::runtime_error& e) {  // its checksum held, but not its PNG
    throw std::runtime_error(path + ": its mergedimage.png: " + e.what() + "; export a PNG");
  }
}

}  // namespace scaffold::sketch
