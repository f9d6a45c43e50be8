// scaffold — tests. SPDX-License-Identifier: MIT
// RenderZones: the picture shows where each zone of the file falls on the mesh, so taking one
// zone out of the file changes the picture there and nowhere else.
#include <gtest/gtest.h>

#include <sstream>

#include "graph/atomic_file.h"
#include "graph/evaluator.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/render/image_plugin.h"
#include "nodes/render/mesh_raster.h"
#include "test_util.h"

namespace scaffold {
namespace {

const std::string kHuman = "/usr/share/assimp/models/Collada/human.zae";

// Runs RenderZones on human.zae with the zones file `zones_path`, to `png` in `dir`.
void render_zones(const test::TempDir& dir, const std::string& zones_path, const std::string& png) {
  const std::string g = dir.write("z.graph", "format = 1\nmesh = LoadMesh(path = \"" + kHuman +
                                                 "\")\n"
                                                 "parts = Segment(mesh = mesh)\n"
                                                 "hulls = Hull(mesh = mesh, parts = parts)\n"
                                                 "source = FitVector(outlines = hulls)\n"
                                                 "zones = ZoneRules(path = \"" + zones_path + "\")\n"
                                                 "RenderZones(mesh = mesh, parts = parts, source = source, zones = zones, view = \"front\", "
                                                 "size = 600, path = \"" + png + "\")\n");
  const auto run = test::scaffold("run " + test::quote(g) + " --cache " + test::quote(dir.file("cache")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
}

TEST(RenderZones, TakingAZoneOutOfTheFileChangesThePictureWhereItWasAndNowhereElse) {
  test::TempDir dir;
  const std::string shipped = graph::read_file(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.zones");
  // The chest's left shoulder zone, inside and extended, taken out.
  std::istringstream lines(shipped);
  std::string without;
  int dropped = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("chest") != std::string::npos && line.find("shoulder_l") != std::string::npos && line.rfind("#", 0) != 0) {
      ++dropped;
      continue;
    }
    without += line + "\n";
  }
  ASSERT_EQ(dropped, 2);
  render_zones(dir, dir.write("all.zones", shipped), "all.png");
  render_zones(dir, dir.write("without.zones", without), "without.png");

  const render::Image a = render::read_image(dir.file("all.png")), b = render::read_image(dir.file("without.png"));
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  // Where each differing pixel is on the mesh: the picture frames the mesh as frame_mesh does.
  const auto mesh = load_mesh(kHuman);
  const render::MeshFrame frame = render::frame_mesh(*mesh, true, false, 600);
  const glm::dvec2 origin = frame.canvas.to_pixel({0, 0});
  const double scale = frame.canvas.to_pixel({1, 0}).x - origin.x;
  size_t differ = 0, elsewhere = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const size_t i = (size_t(y) * a.width + x) * a.channels;
      bool same = true;
      for (int c = 0; c < 3; ++c) same = same && std::abs(a.pixels[i + c] - b.pixels[i + c]) < 1e-3f;
      if (same) continue;
      ++differ;
      const glm::dvec2 world{(x + 0.5 - origin.x) / scale, (origin.y - (y + 0.5)) / scale};
      // The character's left shoulder: its left (+x) half, between the waist and the neck.
      elsewhere += !(world.x > 0.02 && world.y > 1.05 && world.y < 1.5);
    }
  EXPECT_GT(differ, 200u);  // the zone's band, and its label
  EXPECT_EQ(elsewhere, 0u) << differ << " pixels differ";
}

}  // namespace
}  // namespace scaffold
