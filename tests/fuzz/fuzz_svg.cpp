// scaffold — fuzzing. SPDX-License-Identifier: MIT
// SVG sketches: the drawn outlines read from the file, then the parts identified against
// humanoid16 as LoadSketch does. Each step either succeeds or throws std::runtime_error: the
// file's read with a message that begins with its path, the identification with one in the
// user's words, not a library's. Sanitizers catch the rest.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

#include "nodes/anatomy/anatomy.h"
#include "nodes/sketch/sketch.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scaffold;
  // The reader takes a path, as LoadSketch gives it: each process its own file.
  static const std::string path = "/tmp/scaffold_fuzz_" + std::to_string(::getpid()) + ".svg";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  static const anatomy::Anatomy humanoid = anatomy::load_anatomy(SCAFFOLD_SOURCE_DIR "/nodes/anatomy/humanoid16.anatomy");
  std::vector<std::string> warnings;
  std::vector<sketch::Drawn> drawn;
  try {
    drawn = sketch::drawn_from_svg(path, warnings);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind(path, 0) != 0) {
      std::fprintf(stderr, "an error that does not name the file: %s\n", e.what());
      std::abort();
    }
    return 0;
  }
  try {
    sketch::SketchOptions options;
    options.anatomy = &humanoid;
    (void)sketch::build_outlines(drawn, options, warnings);
  } catch (const std::runtime_error& e) {
    // What the message says beside what it quotes of the file (an element `<path id="...">`, a
    // label '...'), which may hold anything: a `>` too, inside an attribute's quotes.
    std::string said;
    char closing = 0;
    bool in_value = false;  // inside an element's attribute value
    for (char c : std::string(e.what())) {
      if (closing == '>' && c == '"') {
        in_value = !in_value;
      } else if (closing) {
        if (c == closing && !in_value) closing = 0;
      } else if (c == '<' || c == '\'' || c == '"') {
        closing = c == '<' ? '>' : c;
      } else {
        said += c;
      }
    }
    for (const char* library : {"std::", "::_", "_M_", "__n", "basic_string", "vector::", "map::at", "bad_alloc", "stoi", "stod"})
      if (said.find(library) != std::string::npos) {
        std::fprintf(stderr, "a library's message, not the user's: %s\n", e.what());
        std::abort();
      }
  }
  return 0;
}
