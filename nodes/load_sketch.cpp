// scaffold — nodes. SPDX-License-Identifier: MIT
// LoadSketch: a front-view scaffold sketch (SVG or PDF, or a scan or photo) into named part outlines,
// in mesh space when fitted onto a target mesh.
#include <algorithm>
#include <filesystem>

#include "graph/atomic_file.h"
#include "graph/schema.h"
#include "nodes/shape/fit.h"
#include "nodes/sketch/pdf.h"
#include "nodes/sketch/raster.h"
#include "nodes/sketch/sketch.h"
#include "nodes/sketch/svg.h"

namespace scaffold {
namespace {

const graph::NodeSchema& load_sketch_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("LoadSketch", 15,
                        "Load a scaffold sketch (SVG or PDF, or a picture of its strokes, dark on light paper or light on a dark canvas: a "
                        "scan, a photo) as one outline per body part, named by label or identified from the layout")
          .input_file("path", "the .svg (or Inkscape's compressed .svgz), a .pdf or Illustrator .ai (a page: its paths, or a "
                              "scanner's picture), or a picture: .png, .jpg, .tif, .psd, .kra, .ora, .webp, .heic, .bmp, ...")
          .resource_file("anatomy", "humanoid16", ".anatomy", true,
                         "the anatomy whose parts the outlines are (a shipped name or a file); \"none\": outlines as they are")
          .integer("page", 1, graph::Range{1, 100000}, "the page of a PDF or multi-page TIFF to read (another file has one)")
          .choice("fit", "height", {"height", "none"},
                  "height: scale and place onto target_mesh by body height; none: sketch units, y up")
          .optional_input("target_mesh", "Mesh", "the mesh to fit the sketch onto")
          .optional_input("target_parts", "Parts", "the mesh's parts (Segment), for the top, bottom and centre parts")
          .output("outlines", "Outlines", "one closed outline per part, with its anatomical direction")
          .compute([](graph::NodeContext& ctx) {
            const std::string path = ctx.input_file("path");
            std::error_code ec;
            if (std::filesystem::file_size(path, ec) == 0 && !ec) throw graph::NodeError(path + ": the file is empty");
            const std::string anatomy_path = ctx.input_file("anatomy");
            std::optional<anatomy::Anatomy> an;
            if (anatomy_path != "none") an = anatomy::load_anatomy(anatomy_path);
            std::vector<std::string> warnings;
            const std::string ext = graph::lower_extension(path);
            std::vector<sketch::Drawn> drawn;
            sketch::SketchOptions opt;
            const int page = static_cast<int>(ctx.integer("page"));
            if (page > 1 && !sketch::is_pdf_sketch(ext) && !sketch::has_pages(ext))
              throw graph::NodeError(path + ": page = " + std::to_string(page) + " chooses a page of a PDF or TIFF; this file is one page");
            try {
              if (ext == ".svg" || ext == ".svgz") {
                drawn = sketch::drawn_from_svg(path, warnings);
              } else if (sketch::is_pdf_sketch(ext)) {
                sketch::PdfSketch pdf = sketch::read_pdf_sketch(path, page, warnings);
                if (pdf.scan) {
                  drawn = sketch::trace_image(*pdf.scan, path, an ? an->parts.size() : 0);
                  opt.units = "pixels";
                } else {
                  drawn = std::move(pdf.drawn);
                  opt.units = "points";
                }
              } else if (sketch::is_raster_sketch(ext)) {
                // With an anatomy the drawing holds one shape per part, which guides how the
                // crossing strokes are followed.
                drawn = sketch::trace_image(sketch::read_sketch_picture(path, page, warnings), path, an ? an->parts.size() : 0);
                opt.units = "pixels";
              } else {
                throw graph::NodeError(path + ": unsupported sketch format '" + ext + "'; use .svg, .svgz, .pdf, .ai, or a picture: " +
                                       sketch::kRasterSketchFormats);
              }
            } catch (const std::exception&) {
              for (const auto& w : warnings) ctx.warn(w);  // a PDF's other pages, a hidden layer: they may say why it failed
              throw;
            }
            opt.anatomy = an ? &*an : nullptr;
            opt.fit = ctx.string("fit");
            auto mesh = ctx.input<Mesh>("target_mesh");
            auto parts = ctx.input<Parts>("target_parts");
            opt.target_mesh = mesh.get();
            opt.target_parts = parts.get();
            std::shared_ptr<shape::Outlines> outlines;
            try {
              outlines = sketch::build_outlines(std::move(drawn), opt, warnings);
            } catch (const std::exception& e) {
              for (const auto& w : warnings) ctx.warn(w);  // a hidden part, a typo: they may say why it failed
              // Every failure names the sketch: those about one element do by its origin already.
              if (const std::string m = e.what(); m.rfind(path, 0) != 0) throw graph::NodeError(path + ": " + m);
              throw;
            }
            for (const auto& w : warnings) ctx.warn(w);
            ctx.set_output("outlines", outlines);
          });
  return s;
}
const graph::NodeRegistration kRegistration(load_sketch_schema);

}  // namespace
}  // namespace scaffold
