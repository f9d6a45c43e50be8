// scaffold — fuzzing. SPDX-License-Identifier: MIT
// A scanned or painted sketch, read and traced as LoadSketch traces it (trace_raster): scaffold's
// own readers of Photoshop layer records and of Krita and OpenRaster archives, the pictures
// OpenImageIO reads through the image plugin (not instrumented: it is found blind), and the
// tracing of whatever picture comes out; and a PDF sketch, its paths read through the PDF plugin
// (scaffold's reading of the page's content, over qpdf, which is not instrumented), or its scan
// traced. The first byte picks the format (its remainder by 10: .png, .jpg, .tif, .psd, .psb,
// .kra, .ora, .bmp, .gif, .pdf); the rest is the file, written to a folder of this process's own.
// What must hold: the sketch is read, or the error is a std::runtime_error beginning with its
// path, and not one saying that the picture reader crashed or hung. Sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/sketch/pdf.h"
#include "nodes/sketch/raster.h"
#include "tests/fuzz/scratch_file.h"

// OpenImageIO 2.4 keeps an error's text for each reader that failed (ImageInput::geterror) and
// does not free it with the reader: a few bytes a damaged picture, in its own library.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOpenImageIO.so\n"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".png", ".jpg", ".tif", ".psd", ".psb", ".kra", ".ora", ".bmp", ".gif", ".pdf"};
  const int format = data[0] % 10;
  const std::string path = scaffold::fuzz::scratch_file("fuzz-picture", std::string("s") + kExtensions[format],
                                                        std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  try {
    if (format == 9) {
      std::vector<std::string> warnings;
      const scaffold::sketch::PdfSketch pdf = scaffold::sketch::read_pdf_sketch(path, 1, warnings);
      if (pdf.scan) (void)scaffold::sketch::trace_image(*pdf.scan, path);
    } else {
      (void)scaffold::sketch::trace_raster(path);
    }
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind(path, 0) != 0) {
      std::fprintf(stderr, "an error that does not name the file: %s\n", what.c_str());
      std::abort();
    }
    // Where the picture reader is built beside the target, OpenImageIO runs in it, and a crash
    // or a loop there comes back as an error: still a finding.
    if (what.find(": OpenImageIO crashed reading it") != std::string::npos || what.find(": OpenImageIO did not finish") != std::string::npos) {
      std::fprintf(stderr, "%s\n", what.c_str());
      std::abort();
    }
  }
  return 0;
}
