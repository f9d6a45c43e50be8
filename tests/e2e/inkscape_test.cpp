// scaffold — end-to-end tests. SPDX-License-Identifier: MIT
// A sketch started from the character (SaveSketch), edited in Inkscape (Debian's 1.2, which
// .ci/setup installs, run headless with its own actions) and saved there, then read back by
// LoadSketch: the parts edited come back edited, and the others as they were written; saved
// compressed (.svgz), the same. And a shipped sketch exported by Inkscape as a PNG, as a scan of
// it would be, reshapes the character as its SVG does.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "nodes/shape/values.h"
#include "test_util.h"

namespace scaffold {
namespace {
using test::quote;

TEST(Inkscape, ASketchStartedFromTheCharacterAndEditedThereLoadsWithItsEdits) {
  test::TempDir dir;
  const std::string graph = dir.write("start.graph", R"(format = 1
mesh   = LoadMesh(path = "/usr/share/assimp/models/Collada/human.zae")
parts  = Segment(mesh = mesh)
hulls  = Hull(mesh = mesh, parts = parts)
SaveSketch(outlines = hulls, mesh = mesh, parts = parts, path = "start.svg")
)");
  const std::string cache = " --cache " + quote(dir.file("cache"));
  auto r = test::scaffold("run " + quote(graph) + cache);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // As a TD would in Inkscape's window: the abdomen made half as big again, the left arm (its
  // three parts together) raised by 20 degrees, and the drawing saved as Inkscape SVG.
  r = test::run_command("inkscape " + quote(dir.file("start.svg")) +
                        " --actions='select-by-id:abdomen;transform-scale:1.5;unselect-by-id:abdomen;"
                        "select-by-id:upper_arm_l,forearm_l,hand_l;transform-rotate:-20;export-filename:" +
                        dir.file("edited.svg") + ";export-do' 2>&1");
  ASSERT_TRUE(r.exit_code == 0 && std::filesystem::exists(dir.file("edited.svg")))
      << "Inkscape did not run (.ci/setup installs it): " << r.out.substr(0, 2000);
  ASSERT_NE(test::read(dir.file("edited.svg")), test::read(dir.file("start.svg")));

  auto vectors_of = [&](const std::string& svg) {
    const std::string g = dir.write("load.graph", "format = 1\n"
                                                  "mesh = LoadMesh(path = \"/usr/share/assimp/models/Collada/human.zae\")\n"
                                                  "parts = Segment(mesh = mesh)\n"
                                                  "sketch = LoadSketch(path = \"" + svg + "\", target_mesh = mesh, target_parts = parts)\n"
                                                  "target = FitVector(outlines = sketch)\n"
                                                  "SaveVectors(vectors = target, path = \"" + svg + ".json\")\n");
    const auto run = test::scaffold("run " + quote(g) + cache);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;  // every part known by its label
    return shape::vectors_from_json(test::read(dir.file(svg + ".json")), svg + ".json");
  };
  const auto before = vectors_of("start.svg"), after = vectors_of("edited.svg");
  // Saved by Inkscape as "Compressed Inkscape SVG", it reads the same.
  r = test::run_command("inkscape " + quote(dir.file("edited.svg")) + " --export-filename=" + quote(dir.file("edited.svgz")) + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.out.substr(0, 2000);
  const auto compressed = vectors_of("edited.svgz");
  ASSERT_EQ(compressed->items.size(), after->items.size());
  for (const auto& [name, v] : after->items) {
    const auto* c = compressed->find(name);
    ASSERT_TRUE(c) << name;
    EXPECT_LT(glm::length(c->center - v.center), 1e-6) << name;
    EXPECT_NEAR(c->width, v.width, 1e-6) << name;
  }
  ASSERT_EQ(before->items.size(), 16u);
  ASSERT_EQ(after->items.size(), 16u);
  const double height = 1.66;  // human.zae's, about
  for (const auto& [name, v] : before->items) {
    const auto* e = after->find(name);
    ASSERT_TRUE(e) << name;
    const double turned = std::remainder(e->rotation - v.rotation, 2 * M_PI) * 180 / M_PI;
    if (name == "abdomen") {
      EXPECT_NEAR(e->width / v.width, 1.5, 0.02);
      EXPECT_NEAR(e->height / v.height, 1.5, 0.02);
      EXPECT_LT(glm::length(e->center - v.center), 0.002 * height);  // scaled about its middle
    } else if (name == "upper_arm_l" || name == "forearm_l" || name == "hand_l") {
      EXPECT_NEAR(std::abs(turned), 20, 1.0) << name;
      EXPECT_NEAR(e->width / v.width, 1, 0.01) << name;
      EXPECT_NEAR(e->height / v.height, 1, 0.01) << name;
      if (name == "hand_l") {
        EXPECT_GT(e->center.y, v.center.y + 0.03);  // raised, not lowered
      }
    } else if (name == "chest") {  // its axis runs toward the parts it holds, the raised arm among them
      EXPECT_LT(glm::length(e->center - v.center), 0.002 * height);
      EXPECT_NEAR(e->width / v.width, 1, 0.02);
      EXPECT_NEAR(e->height / v.height, 1, 0.02);
      EXPECT_NEAR(turned, 0, 3);
    } else {  // what Inkscape rewrote (relative path data, its own number forms) is the same shape
      EXPECT_LT(glm::length(e->center - v.center), 0.002 * height) << name;
      EXPECT_NEAR(e->width / v.width, 1, 0.005) << name;
      EXPECT_NEAR(e->height / v.height, 1, 0.005) << name;
      EXPECT_NEAR(turned, 0, 0.3) << name;
    }
  }
}

TEST(Inkscape, ASketchExportedAsAPictureReshapesTheCharacterAsItsSvgDoes) {
  // Inkscape draws the strokes antialiased, as a scanner or a paint program would give them: the
  // heavy build 1,890 pixels tall, the posed figure 2,250. Every part is identified from the
  // layout and fitted onto human.zae where the SVG's is, and the warp follows it as closely.
  test::TempDir dir;
  const std::string cache = " --cache " + quote(dir.file("cache"));
  for (const char* name : {"heavy", "posed"}) {
    const std::string svg = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/" + name + ".svg";
    const std::string png = dir.file(std::string(name) + ".png");
    auto r = test::run_command("inkscape " + quote(svg) + " --export-type=png --export-background=white --export-background-opacity=1" +
                               " --export-width=900 --export-filename=" + quote(png) + " 2>&1");
    ASSERT_TRUE(r.exit_code == 0 && std::filesystem::exists(png)) << "Inkscape did not run (.ci/setup installs it): " << r.out.substr(0, 2000);
    auto warp = [&](const std::string& sketch, const std::string& out) {
      const std::string g = dir.write(out + ".graph", "format = 1\n"
                                                      "mesh = LoadMesh(path = \"/usr/share/assimp/models/Collada/human.zae\")\n"
                                                      "parts = Segment(mesh = mesh)\n"
                                                      "hulls = Hull(mesh = mesh, parts = parts, samples = 64)\n"
                                                      "source = FitVector(outlines = hulls)\n"
                                                      "sketch = LoadSketch(path = \"" + sketch + "\", target_mesh = mesh, target_parts = parts)\n"
                                                      "target = FitVector(outlines = sketch)\n"
                                                      "zones = ZoneRules()\n"
                                                      "warped = StWarp(mesh = mesh, parts = parts, source = source, target = target, zones = zones, outlines = sketch)\n"
                                                      "SaveVectors(vectors = target, path = \"" + out + ".json\")\n"
                                                      "Metrics(mesh = warped, original = mesh, parts = parts, outlines = sketch, target = target, path = \"" +
                                                      out + ".metrics.json\")\n");
      const auto run = test::scaffold("run " + quote(g) + cache);
      EXPECT_EQ(run.exit_code, 0) << run.err;
      return std::pair{shape::vectors_from_json(test::read(dir.file(out + ".json")), out + ".json"),
                       test::read(dir.file(out + ".metrics.json"))};
    };
    const auto [drawn, drawn_metrics] = warp(svg, std::string(name) + "_svg");
    const auto [scanned, scanned_metrics] = warp(png, std::string(name) + "_png");
    ASSERT_EQ(scanned->items.size(), 16u) << name;
    const double height = 1.66;  // human.zae's, about
    for (const auto& [part, v] : drawn->items) {
      const auto* s = scanned->find(part);
      ASSERT_TRUE(s) << name << ": " << part;
      EXPECT_LT(glm::length(s->center - v.center), 0.01 * height) << name << ": " << part;
      EXPECT_NEAR(s->width / v.width, 1, 0.1) << name << ": " << part;
      EXPECT_NEAR(s->height / v.height, 1, 0.1) << name << ": " << part;
    }
    auto number = [](const std::string& json, const std::string& key) {
      const size_t at = json.find("\"" + key + "\"");
      return at == std::string::npos ? -1.0 : std::stod(json.substr(json.find(':', at) + 1));
    };
    EXPECT_NEAR(number(scanned_metrics, "mean_iou"), number(drawn_metrics, "mean_iou"), 0.01) << name;
    EXPECT_EQ(number(scanned_metrics, "flipped_triangles"), 0) << name;
  }
}

}  // namespace
}  // namespace scaffold
