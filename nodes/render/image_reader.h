// scaffold — render library. SPDX-License-Identifier: MIT
// The picture reader: OpenImageIO's readers, through the image plugin, in a process of their own
// (scaffold-image-reader, built beside the plugin), so that a picture that makes one of them crash
// or loop is an error naming the file, as a mesh that does so to Assimp is (LoadMesh), and not the
// end of the run. One reader serves a whole run, started on first use (it opens the plugin, a
// fifth of a second), and started again after a picture that ended it. Where it is not found or
// cannot be started, pictures are read in scaffold's own process, as before it existed.
//
// image_plugin.h's read_image, read_subimage, count_subimages and decode_image go through it; what
// they do is here as `in_process`, which the reader itself runs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nodes/render/image_plugin.h"

namespace scaffold::render {

// The reader's executable, beside the plugin.
inline constexpr const char* kImageReader = "scaffold-image-reader";

// What scaffold asks the reader, on its standard input (a socket): this, then `name_size` bytes
// (a path, or for Decode the image's bytes), then `extension_size` bytes.
struct ImageRequest {
  enum Op : int32_t { Read = 1, ReadSubimage = 2, Count = 3, Decode = 4 };
  int32_t op = 0, index = 0, upright = 0, unused = 0;
  uint64_t name_size = 0, extension_size = 0;
};
// And its answer, on the same socket: this, then `error_size` bytes (the error read_image and the
// others throw) or `pixel_count` floats.
struct ImageReply {
  int32_t ok = 0, width = 0, height = 0, channels = 0, alpha = -1, x = 0, y = 0, count = 0;
  uint64_t error_size = 0, pixel_count = 0;
};
// The reader's first words: this header's hash (its build's SCAFFOLD_IMAGE_READER_HASH) as a
// uint64_t length and its bytes, so that a reader from another build is refused, not misread.

namespace in_process {
// A picture as the plugin gives it, its pixels in the plugin's own memory (freed with it), so that
// the reader sends them on without a copy: a sketch of 1,400 x 2,940 pixels is 66 MB of floats,
// and every fresh page costs (graph/heap.h).
struct Picture {
  int width = 0, height = 0, channels = 0, alpha = -1, x = 0, y = 0;  // x, y: a subimage's place
  std::unique_ptr<float, void (*)(float*)> pixels;                     // null: none (a layer with no pixels)
  Picture();
  size_t count() const { return pixels ? static_cast<size_t>(width) * height * channels : 0; }
  Image image() const;  // a copy, as read_image gives it
};
Picture read(const std::string& path);
Picture read_subimage(const std::string& path, int index, bool upright);
int count_subimages(const std::string& path);
Picture decode(const std::string& bytes, const std::string& extension);
}  // namespace in_process

// Where scaffold's plugins and the reader are looked for, in turn (open_plugin).
std::vector<std::string> plugin_places();

}  // namespace scaffold::render
