// scaffold — tests. SPDX-License-Identifier: MIT
// Sketch input: each SVG construct as editors write it, labels, the identification of
// unlabelled parts on a standing and a posed figure, the anatomical axis of parts drawn wider than
// tall, the raster path, fitting onto a mesh, and a clear error for each bad input.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <cmath>
#include <random>
#include <tuple>
#include <regex>
#include <sstream>

#include "graph/atomic_file.h"
#include "graph/evaluator.h"
#include "nodes/deform/metrics.h"
#include "nodes/render/canvas.h"
#include "nodes/render/image_plugin.h"
#include "nodes/sketch/pdf.h"
#include "nodes/sketch/photoshop.h"
#include "nodes/sketch/sketch.h"
#include "nodes/shape/fit.h"
#include "nodes/shape/values.h"
#include "nodes/sketch/svg.h"
#include "test_util.h"

#include <zlib.h>

namespace scaffold::sketch {
namespace {
using shape::Outlines;
using shape::ShapeVector;
using shape::ShapeVectors;
using test::TempDir;

const std::string kData = std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/";

Vec2 centroid(const std::vector<Vec2>& p) {
  Vec2 c{0, 0};
  for (const auto& q : p) c += q;
  return c / double(p.size());
}

// Runs LoadSketch (and FitVector) through the engine, as a graph would.
struct SketchRun {
  std::shared_ptr<const Outlines> outlines;
  std::shared_ptr<const ShapeVectors> vectors;
  std::string log;
  bool ok = false;
};
SketchRun load(const std::string& sketch, const std::string& args = "fit = \"none\"", const std::string& extra = "") {
  TempDir dir;
  const std::string g = dir.write("g.graph", "format = 1\n" + extra + "o = LoadSketch(path = \"" + sketch + "\", " + args +
                                                 ")\nv = FitVector(outlines = o)\n");
  graph::Diagnostics d;
  auto graph = graph::load_graph(g, {}, d);
  SketchRun r;
  if (!graph) {
    r.log = d.format();
    return r;
  }
  graph::Cache cache("", 1 << 20);
  std::ostringstream log;
  graph::RunOptions opt;
  opt.targets = {"v"};
  opt.log = &log;
  auto res = graph::run_graph(*graph, cache, opt);
  r.ok = res.ok;
  r.log = log.str();
  r.outlines = std::dynamic_pointer_cast<const Outlines>(res.value("o"));
  r.vectors = std::dynamic_pointer_cast<const ShapeVectors>(res.value("v"));
  return r;
}

// The shape vectors of a file's outlines as drawn (no anatomy, no fitting), left to right, and the
// run's log; `args` go before those two. A failed run fails the test and gives none.
std::pair<std::vector<ShapeVector>, std::string> vectors_left_to_right(const std::string& file, const std::string& args = "") {
  const SketchRun r = load(file, args + "anatomy = \"none\", fit = \"none\"");
  std::vector<ShapeVector> v;
  EXPECT_TRUE(r.ok) << file << ": " << r.log;
  if (r.ok)
    for (const auto& item : r.vectors->items) v.push_back(item.vector);
  std::sort(v.begin(), v.end(), [](const ShapeVector& a, const ShapeVector& b) { return a.center.x < b.center.x; });
  return {v, r.log};
}

// Expects each of `v` to be the same shape vector as `expected`'s at its place: its centre within
// `centre`, its size within `size` of the expected height, its circle and square weights within
// `weights`.
void expect_same_shapes(const std::vector<ShapeVector>& v, const std::vector<ShapeVector>& expected, double centre, double size, double weights,
                        const std::string& what) {
  ASSERT_EQ(v.size(), expected.size()) << what;
  for (size_t i = 0; i < v.size(); ++i) {
    EXPECT_LT(glm::length(v[i].center - expected[i].center), centre) << what << " shape " << i;
    EXPECT_NEAR(v[i].width, expected[i].width, size * expected[i].height) << what << " shape " << i;
    EXPECT_NEAR(v[i].height, expected[i].height, size * expected[i].height) << what << " shape " << i;
    EXPECT_NEAR(v[i].weights.circle, expected[i].weights.circle, weights) << what << " shape " << i;
    EXPECT_NEAR(v[i].weights.square, expected[i].weights.square, weights) << what << " shape " << i;
  }
}

// That `sketch` (read with `args`) does not load, and the log says `message`.
void expect_refused(const std::string& sketch, const std::string& message, const std::string& args = "anatomy = \"none\", fit = \"none\"") {
  const SketchRun r = load(sketch, args);
  EXPECT_FALSE(r.ok) << sketch;
  EXPECT_NE(r.log.find(message), std::string::npos) << r.log;
}

// A drawn canvas as a scan: written to a PNG and loaded with no anatomy and no fitting.
SketchRun load_scan(const render::Canvas& canvas) {
  TempDir dir;
  const std::string png = dir.file("scan.png");
  graph::write_file_atomically(png, canvas.png());
  return load(png, "anatomy = \"none\", fit = \"none\"");
}

std::map<std::string, Vec2> centres(const Outlines& o) {
  std::map<std::string, Vec2> m;
  for (const auto& item : o.items) m[item.name] = centroid(item.points);
  return m;
}

TEST(PathData, EveryCommandAbsoluteAndRelative) {
  // Lines, H/V, cubic and smooth cubic, quadratic and smooth quadratic, arcs, Z, implicit
  // repetition, and arc flags written without separators, as Illustrator writes them.
  auto p = parse_path_data("M10,10 L20,10 l0,10 H10 v-10 Z m30,0 h10 10 v10 z");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_TRUE(p[0].closed);
  EXPECT_EQ(p[0].points.size(), 4u);
  EXPECT_EQ(p[0].points[2], Vec2(20, 20));
  EXPECT_EQ(p[1].points[0], Vec2(40, 10));  // m is relative to the closed subpath's start
  EXPECT_EQ(p[1].points[2], Vec2(60, 10));
  auto c = parse_path_data("M0 0C0 10 10 10 10 0S20-10 20 0Q25 5 30 0T40 0");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_LT(glm::length(c[0].points.back() - Vec2(40, 0)), 1e-12);
  EXPECT_FALSE(c[0].closed);
  // A half circle of radius 5 by an arc: its middle point lies 5 below the chord.
  auto a = parse_path_data("M0,0 a5,5 0 01 10,0");
  double lowest = 0;
  for (const auto& q : a[0].points) lowest = std::min(lowest, q.y);
  EXPECT_NEAR(lowest, -5, 1e-6);
  EXPECT_LT(glm::length(a[0].points.back() - Vec2(10, 0)), 1e-9);
  EXPECT_THROW(parse_path_data("M 0 0 L 5"), std::invalid_argument);
  EXPECT_THROW(parse_path_data("10 10"), std::invalid_argument);
  EXPECT_THROW(parse_path_data("M0 0 X 3 3"), std::invalid_argument);
}

TEST(Svg, TransformsOnElementsAndGroupsAndEveryShape) {
  const std::string svg = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" width="20cm" height="10cm" viewBox="0 0 200 100">
  <defs><rect id="not-drawn" width="5" height="5"/></defs>
  <g transform="translate(10,20)">
    <g transform="scale(2)">
      <rect id="r" x="1" y="1" width="4" height="3"/>
    </g>
    <circle id="c" cx="50" cy="0" r="5" transform="rotate(90 50 0)"/>
  </g>
  <ellipse id="e" cx="100" cy="50" rx="10" ry="5" transform="matrix(1 0 0 1 5 0)"/>
  <polygon id="pg" points="0,0 10,0 5,8"/>
  <polyline id="pl" points="0,0 10,0 10,10"/>
  <path id="sk" d="M0,0 H10 V10 H0 Z" transform="skewX(45)"/>
  <rect id="hidden" style="display:none" width="3" height="3"/>
</svg>)SVG";
  const SvgDocument doc = parse_svg(svg, "t.svg");
  EXPECT_DOUBLE_EQ(doc.width, 200);
  ASSERT_EQ(doc.shapes.size(), 6u);
  const auto& r = doc.shapes[0];
  EXPECT_EQ(r.id, "r");
  EXPECT_EQ(r.line, 5);
  EXPECT_EQ(r.subpaths[0].points[0], Vec2(12, 22));  // translate(10,20) scale(2) of (1,1)
  EXPECT_EQ(r.subpaths[0].points[2], Vec2(20, 28));
  const Vec2 cc = centroid(doc.shapes[1].subpaths[0].points);
  EXPECT_LT(glm::length(cc - Vec2(60, 20)), 1e-9);  // rotated about its own centre: stays
  EXPECT_LT(glm::length(centroid(doc.shapes[2].subpaths[0].points) - Vec2(105, 50)), 1e-9);
  EXPECT_TRUE(doc.shapes[3].subpaths[0].closed);
  EXPECT_FALSE(doc.shapes[4].subpaths[0].closed);
  EXPECT_LT(glm::length(doc.shapes[5].subpaths[0].points[2] - Vec2(20, 10)), 1e-9);  // skewX(45): x += y
  EXPECT_THROW(parse_svg("<svg><path d='M 0 0 Q'/></svg>", "bad.svg"), std::runtime_error);
  try {
    parse_svg("<svg>\n<g transform='translate(1,2'>\n<rect width='1' height='1'/></g></svg>", "bad.svg");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.svg:2: <g>: malformed transform"), std::string::npos) << e.what();
  }
}

TEST(Svg, WhatTheStyleSheetHidesIsNotDrawn) {
  // Illustrator's "Save As SVG" hides a layer by a class in a <style>; a TD's reference drawing
  // kept in a hidden layer must not be read as outlines.
  const std::string svg = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 100">
<style type="text/css"><![CDATA[
  .st0{fill:none;stroke:#000000;stroke-miterlimit:10;}
  @import url(more.css); .st1{display:none;}
  .st2{display:inline;}
  /* .st0{display:none} is a comment */
  #Ref2 { visibility : hidden }
  g.off, .gone { DISPLAY: none }
  .st3{display:none !important}
  g > .st4 {display:none}
  @media print { .st0 { display: none } }
]]></style>
<g id="Reference" class="st1"><ellipse class="st2" cx="10" cy="10" rx="5" ry="5"/></g>
<g id="Ref2"><circle id="shown" visibility="visible" cx="10" cy="10" r="3"/><circle id="unseen" r="3"/></g>
<rect id="a" class="st0" width="3" height="3"/>
<g class="off"><rect width="3" height="3"/></g>
<rect id="inline" class="st1 st0" style="display:inline" width="3" height="3"/>
<rect id="important" class="st3" style="display:inline" width="3" height="3"/>
<g><rect id="child" class="st4" width="3" height="3"/></g>
</svg>)SVG";
  const SvgDocument doc = parse_svg(svg, "t.svg");
  std::vector<std::string> drawn;
  for (const auto& shape : doc.shapes) drawn.push_back(shape.id);
  // The style attribute beats a rule, an !important rule beats it; a rule it cannot match is
  // left alone and reported.
  EXPECT_EQ(drawn, (std::vector<std::string>{"shown", "a", "inline", "child"}));
  ASSERT_EQ(doc.hidden.size(), 4u);
  EXPECT_EQ(doc.hidden[0].element, "<g id=\"Reference\" class=\"st1\"> on line 13");
  EXPECT_EQ(doc.hidden[0].why, "display:none by the <style> rule `.st1` on line 4");
  EXPECT_EQ(doc.hidden[1].element, "<g id=\"Ref2\"> on line 14");
  EXPECT_EQ(doc.hidden[1].why, "visibility:hidden by the <style> rule `#Ref2` on line 7");
  EXPECT_EQ(doc.hidden[2].why, "display:none by the <style> rule `g.off` on line 8");
  EXPECT_EQ(doc.hidden[3].element, "<rect id=\"important\" class=\"st3\"> on line 18");
  ASSERT_EQ(doc.unread_rules.size(), 2u);
  EXPECT_EQ(doc.unread_rules[0].line, 10);
  EXPECT_EQ(doc.unread_rules[0].selector, "g > .st4");
  EXPECT_EQ(doc.unread_rules[1].line, 11);
  EXPECT_EQ(doc.unread_rules[1].selector, "@media print");
}

TEST(Svg, ASwitchDrawsOnlyItsFirstChildThatApplies) {
  // Illustrator's "Preserve Illustrator Editing Capabilities": a foreignObject of its own
  // extension, then the drawing. And a switch of two alternatives: the first is drawn, not both.
  const SvgDocument doc = parse_svg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">
<switch>
  <foreignObject requiredExtensions="http://ns.adobe.com/AdobeIllustrator/10.0/" width="1" height="1"><rect id="ai" width="1" height="1"/></foreignObject>
  <g><circle id="head" r="5"/><rect id="chest" width="3" height="3"/></g>
</switch>
<switch><title>alternatives</title><g systemLanguage="en"><circle id="first" r="5"/></g><g><circle id="second" r="5"/></g></switch>
</svg>)SVG", "t.svg");
  std::vector<std::string> drawn;
  for (const auto& shape : doc.shapes) drawn.push_back(shape.id);
  EXPECT_EQ(drawn, (std::vector<std::string>{"head", "chest", "first"}));
}

TEST(Svg, LengthsTakeTheirUnitsAndWhatIsNoNumberNamesItsElement) {
  // An attribute in mm, pt or in is that many user units at 96 to the inch, as a browser and
  // Inkscape draw it; px and a bare number are user units.
  const SvgDocument doc = parse_svg(R"SVG(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 400 400">
  <circle id="mm" cx="10mm" cy="0" r="1in"/>
  <rect id="pt" x="0" y="0" width="72pt" height="30px"/>
</svg>)SVG",
                                    "u.svg");
  ASSERT_EQ(doc.shapes.size(), 2u);
  EXPECT_LT(glm::length(centroid(doc.shapes[0].subpaths[0].points) - Vec2(10 * 96 / 25.4, 0)), 1e-9);
  EXPECT_NEAR(doc.shapes[0].subpaths[0].points[0].x - 10 * 96 / 25.4, 96, 1e-9);
  EXPECT_EQ(doc.shapes[1].subpaths[0].points[2], Vec2(96, 30));
  // What a drawing tool never writes is an error naming the file, the line and the element, not an
  // outline with no area somewhere later: strtod's "nan", "inf" and hexadecimal, a number too
  // large for a double, a length that is no number, a negative radius or width.
  for (const auto& [element, says] : std::vector<std::pair<std::string, std::string>>{
           {"<path id='p' d='M nan 0 L 10 10 L 0 10 Z'/>", "<path id=\"p\">: expected a number at character"},
           {"<path id='p' d='M 0 0 L inf 10 L 0 10 Z'/>", "<path id=\"p\">: expected a number"},
           {"<path id='p' d='M 0x10 0 L 10 10 L 0 10 Z'/>", "<path id=\"p\">: expected a number at character 4"},
           {"<path id='p' d='M 0 0 L 1e999 10 L 0 10 Z'/>", "<path id=\"p\">: the number 1e999 is too large"},
           {"<polygon id='q' points='0,0 nan,1 1,1'/>", "<polygon id=\"q\">: malformed points list"},
           {"<ellipse id='head' cx='1' cy='1' rx='abc' ry='2'/>", "<ellipse id=\"head\">: attribute rx=\"abc\" is not a length"},
           {"<ellipse id='head' cx='1' cy='1' rx='-22' ry='2'/>", "<ellipse id=\"head\">: attribute rx=\"-22\" is negative"},
           {"<circle id='c' cx='1' cy='1' r='5%'/>", "<circle id=\"c\">: attribute r=\"5%\" is not a length"},
           {"<rect id='r' width='-4' height='2'/>", "<rect id=\"r\">: attribute width=\"-4\" is negative"},
           {"<rect id='r' width='4' height='2' transform='scale(inf)'/>", "bad.svg:2: <rect>: malformed transform"}}) {
    try {
      parse_svg("<svg xmlns='http://www.w3.org/2000/svg'>\n" + element + "\n</svg>", "bad.svg");
      ADD_FAILURE() << element;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.svg:2"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
}

TEST(Svg, AViewBoxThatIsNotFourNumbersNamesItsElement) {
  // A viewBox had been read as a points list: its error, "malformed points list", named neither
  // the file nor the element nor the viewBox (found by fuzzing LoadSketch), and three numbers or
  // a zero width were let through.
  for (const auto& [svg, says] : std::vector<std::pair<std::string, std::string>>{
           {"<svg xmlns='http://www.w3.org/2000/svg'\n viewBox='0 0 x 420'>\n<circle r='1'/></svg>",
            "bad.svg:1: <svg>: viewBox=\"0 0 x 420\" is not four numbers (its x, y, width and height)"},
           {"<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 200'>\n<circle r='1'/></svg>", "bad.svg:1: <svg>: viewBox=\"0 0 200\" is not four"},
           {"<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 0 420'>\n<circle r='1'/></svg>",
            "bad.svg:1: <svg>: viewBox=\"0 0 0 420\" has a width or height that is not above 0"},
           {"<svg xmlns='http://www.w3.org/2000/svg'>\n<defs><symbol id='s' viewBox='0 0 1'><circle r='1'/></symbol></defs>\n<use id='u' href='#s'/></svg>",
            "bad.svg:3: <use id=\"u\">: its <symbol> on line 2: viewBox=\"0 0 1\" is not four numbers"},
           {"<svg xmlns='http://www.w3.org/2000/svg'>\n<svg viewBox='1 2 3 -4'><circle r='1'/></svg></svg>",
            "bad.svg:2: <svg>: viewBox=\"1 2 3 -4\" has a width or height"}}) {
    try {
      parse_svg(svg, "bad.svg");
      ADD_FAILURE() << svg;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
  // An empty one is none (the page is then its width and height).
  EXPECT_EQ(parse_svg("<svg xmlns='http://www.w3.org/2000/svg' viewBox=' ' width='10' height='20'><circle r='1'/></svg>", "ok.svg").height, 20);
}

TEST(Svg, ElementsNestedTooDeepAreAnErrorNotACrash) {
  // 200,000 nested <g> overflowed the stack (and counting each group's shapes took time in the
  // square of the depth). Refused at the 257th, naming the file, the line and the element; as
  // deep as that, within a hidden group, is left unread. 256 deep still reads.
  auto nested = [](int depth, const std::string& outer) {
    std::string svg = "<svg xmlns='http://www.w3.org/2000/svg'>\n" + outer;
    for (int i = 0; i < depth; ++i) svg += "<g>";
    svg += "\n<circle id='head' r='1'/>";
    for (int i = 0; i < depth; ++i) svg += "</g>";
    return svg + (outer.empty() ? "" : "</g>") + "<circle id='neck' cx='3' r='1'/></svg>";
  };
  try {
    parse_svg(nested(200000, ""), "deep.svg");
    ADD_FAILURE() << "200,000 nested groups read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "deep.svg:2: <g>: elements nested more than 256 deep; a sketch needs a few groups at most");
  }
  EXPECT_EQ(parse_svg(nested(255, ""), "ok.svg").shapes.size(), 2u);
  const SvgDocument hidden = parse_svg(nested(200000, "<g style='display:none'>"), "hidden.svg");
  ASSERT_EQ(hidden.shapes.size(), 1u);
  EXPECT_EQ(hidden.shapes[0].id, "neck");
}

TEST(Svg, ClonesDrawWhatTheyReferToNamedByTheirOwnLabels) {
  // <use>: the element it refers to (in <defs> or drawn), moved by x, y and the clone's transform,
  // with its own transform but not its ancestors'; named by the clone's labels.
  const std::string svg = R"SVG(<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" viewBox="0 0 200 100">
  <defs><circle id="proto" cx="10" cy="10" r="2" transform="translate(1,0)"/></defs>
  <g transform="translate(100,0)"><rect id="orig" x="0" y="0" width="4" height="2" transform="scale(2)"/></g>
  <use id="u1" href="#orig" x="5" y="7"/>
  <use id="u2" xlink:href="#proto" transform="matrix(-1,0,0,1,50,0)" data-part="hand_r"/>
</svg>)SVG";
  const SvgDocument doc = parse_svg(svg, "t.svg");
  ASSERT_EQ(doc.shapes.size(), 3u);
  EXPECT_EQ(doc.shapes[0].id, "orig");
  EXPECT_EQ(doc.shapes[0].subpaths[0].points[0], Vec2(100, 0));
  EXPECT_EQ(doc.shapes[1].id, "u1");
  EXPECT_EQ(doc.shapes[1].tag, "rect");
  EXPECT_EQ(doc.shapes[1].line, 4);
  EXPECT_EQ(doc.shapes[1].subpaths[0].points[0], Vec2(5, 7));
  EXPECT_EQ(doc.shapes[1].subpaths[0].points[2], Vec2(13, 11));
  EXPECT_EQ(doc.shapes[2].data_part, "hand_r");
  EXPECT_LT(glm::length(centroid(doc.shapes[2].subpaths[0].points) - Vec2(39, 10)), 1e-9);  // mirrored about x = 25
  try {
    parse_svg("<svg>\n<use id='u' href='#nothing'/></svg>", "bad.svg");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.svg:2: <use id=\"u\">: refers to #nothing, which is not in the file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_svg("<svg><use id='a' href='#b'/><use id='b' href='#a'/></svg>", "loop.svg"), std::runtime_error);
}

// A symbol with a viewBox, as Illustrator exports its symbols (`<symbol viewBox>` drawn by `<use
// width height>`) and Inkscape's symbol libraries hold them: drawn into the clone's box as the
// symbol's preserveAspectRatio fits it. It had been drawn at the viewBox's own size, here a head
// more than twice as wide as the one drawn, which took the whole sketch's fit with it.
TEST(Svg, ASymbolAndANestedSvgAreDrawnIntoTheirBoxes) {
  auto box_of = [](const std::string& aspect, const std::string& size) {
    const std::string svg = R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 100">
  <defs><symbol id="s" viewBox="-50 -50 100 100")" + aspect + R"(><circle cx="0" cy="0" r="50"/></symbol></defs>
  <use id="head" href="#s" x="10" y="20")" + size + R"(/>
</svg>)";
    const SvgDocument doc = parse_svg(svg, "t.svg");
    EXPECT_EQ(doc.shapes.size(), 1u);
    glm::dvec2 lo(1e9), hi(-1e9);
    for (const Vec2& p : doc.shapes.at(0).subpaths.at(0).points) lo = glm::min(lo, glm::dvec2(p)), hi = glm::max(hi, glm::dvec2(p));
    return std::pair(lo, hi);
  };
  auto near = [](std::pair<glm::dvec2, glm::dvec2> got, glm::dvec2 lo, glm::dvec2 hi) {
    return glm::length(got.first - lo) < 1e-6 && glm::length(got.second - hi) < 1e-6;
  };
  // Its whole, centred, its aspect kept (SVG's default, xMidYMid meet): a circle 40 across.
  EXPECT_TRUE(near(box_of("", " width='40' height='60'"), {10, 30}, {50, 70}));
  // Stretched to the box.
  EXPECT_TRUE(near(box_of(" preserveAspectRatio='none'", " width='40' height='60'"), {10, 20}, {50, 80}));
  // Covering the box from its top left: a circle 60 across.
  EXPECT_TRUE(near(box_of(" preserveAspectRatio='xMinYMin slice'", " width='40' height='60'"), {10, 20}, {70, 80}));
  // No box on the clone: the page's (200 by 100), the symbol's whole within it.
  EXPECT_TRUE(near(box_of("", ""), {60, 20}, {160, 120}));
  // A nested <svg>, a viewport of its own at its x and y: its viewBox fitted the same way, its
  // size a length or a share of the page's. (Its shapes had not been read at all.)
  for (const char* size : {"width='40' height='60'", "width='20%' height='60%'"}) {
    const SvgDocument doc = parse_svg(std::string(R"(<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 100">
  <svg x="10" y="20" )") + size + R"( viewBox="-50 -50 100 100"><circle id="head" cx="0" cy="0" r="50"/></svg>
</svg>)", "t.svg");
    ASSERT_EQ(doc.shapes.size(), 1u) << size;
    glm::dvec2 lo(1e9), hi(-1e9);
    for (const Vec2& p : doc.shapes[0].subpaths.at(0).points) lo = glm::min(lo, glm::dvec2(p)), hi = glm::max(hi, glm::dvec2(p));
    EXPECT_TRUE(near({lo, hi}, {10, 30}, {50, 70})) << size << ": " << lo.x << " " << lo.y << " " << hi.x << " " << hi.y;
  }
}

TEST(LoadSketch, AHandClonedAndMirroredIsTheOtherHand) {
  // Inkscape: Edit > Clone, then flip: the right hand a mirrored clone of the left.
  std::string text = test::read(kData + "standing_labelled.svg");
  const size_t at = text.find("<ellipse id=\"hand_r\"");
  text.replace(at, text.find("/>", at) + 2 - at, "<use id=\"hand_r\" href=\"#hand_l\" transform=\"matrix(-1,0,0,1,225,0)\"/>");
  TempDir dir;
  auto cloned = load(dir.write("cloned.svg", text));
  auto drawn = load(kData + "standing_labelled.svg");
  ASSERT_TRUE(cloned.ok) << cloned.log;
  EXPECT_LT(glm::length(centres(*cloned.outlines).at("hand_r") - centres(*drawn.outlines).at("hand_r")), 1e-6);
}

TEST(LoadSketch, LabelsFromIdInkscapeLabelAndDataPartThroughAnInkscapeLayer) {
  auto r = load(kData + "standing_labelled.svg");
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.outlines->items.size(), 16u);
  const auto c = centres(*r.outlines);
  // The layer's translate is undone: the head stands where it was drawn, y flipped.
  EXPECT_LT(glm::length(c.at("head") - Vec2(100, -42)), 0.5);
  EXPECT_GT(c.at("hand_l").x, c.at("hand_r").x);  // `_l` on the viewer's right
  EXPECT_EQ(r.outlines->space, "user units");
}

TEST(LoadSketch, AShapeAloneInANamedGroupTakesTheGroupsName) {
  // As Figma and Affinity Designer export named layers, and as a TD groups an outline with
  // nothing else: each outline of the labelled sketch wrapped in a group carrying its names, the
  // shape itself named only by a drawing tool's id. The hands' groups swap names, so that the
  // names, not the layout, must be what names them; the feet share one group, "feet", which
  // names neither: they are told apart by the layout.
  TempDir dir;
  std::istringstream in(test::read(kData + "standing_labelled.svg"));
  const std::regex names(R"re(\s(id|inkscape:label|data-part)="[^"]*")re");
  std::string grouped;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find("stroke-width:1.5") == std::string::npos) {
      grouped += line + "\n";
      continue;
    }
    std::string own;
    for (std::sregex_iterator it(line.begin(), line.end(), names), end; it != end; ++it) own += it->str();
    std::string bare = std::regex_replace(line.substr(line.find('<')), names, "");
    bare.insert(bare.find(' '), " id=\"path90" + std::to_string(++n) + "\"");
    if (own.find("foot_") != std::string::npos)
      grouped += (own.find("foot_l") != std::string::npos ? "<g id=\"feet\">" : "") + bare + (own.find("foot_r") != std::string::npos ? "</g>" : "") + "\n";
    else if (own.find("hand_") != std::string::npos)
      grouped += "<g id=\"" + std::string(own.find("hand_l") != std::string::npos ? "hand_r" : "hand_l") + "\">" + bare + "</g>\n";
    else
      grouped += "<g" + own + ">" + bare + "</g>\n";
  }
  ASSERT_EQ(n, 16);
  auto original = load(kData + "standing_labelled.svg");
  auto regrouped = load(dir.write("grouped.svg", grouped));
  ASSERT_TRUE(original.ok && regrouped.ok) << regrouped.log;
  EXPECT_EQ(regrouped.log.find("warning"), std::string::npos) << regrouped.log;
  ASSERT_EQ(regrouped.outlines->items.size(), 16u);
  const auto a = centres(*original.outlines), b = centres(*regrouped.outlines);
  for (const auto& [name, c] : a) {
    const std::string swapped = name == "hand_l" ? "hand_r" : name == "hand_r" ? "hand_l" : name;
    EXPECT_LT(glm::length(b.at(swapped) - c), 1e-9) << name;
  }
  // Affinity Designer: a group made unique as id="neck1" keeps the layer's name in serif:id.
  std::string affinity = test::read(kData + "standing_labelled.svg");
  affinity.replace(affinity.find("inkscape:label=\"Neck\""), 21, "serif:id=\"Neck\"");
  affinity.replace(affinity.find("id=\"path1001\""), 13, "id=\"neck1\"");
  const auto serif = load(dir.write("affinity.svg", affinity));
  ASSERT_TRUE(serif.ok) << serif.log;
  EXPECT_EQ(serif.log.find("warning"), std::string::npos) << serif.log;
  EXPECT_LT(glm::length(centres(*serif.outlines).at("neck") - a.at("neck")), 1e-9);
  // With no anatomy, a shape without an id of its own is named by its lone group's.
  auto none = load(dir.write("named.svg", "<svg><g id=\"blob\"><circle r=\"3\"/></g><g id=\"pair\"><circle cx=\"9\" r=\"3\"/>"
                                          "<circle cx=\"19\" r=\"3\"/></g></svg>"),
                   "anatomy = \"none\", fit = \"none\"");
  ASSERT_TRUE(none.ok) << none.log;
  ASSERT_EQ(none.outlines->items.size(), 3u);
  EXPECT_EQ(none.outlines->items[0].name, "blob");
  EXPECT_EQ(none.outlines->items[1].name, "outline_2");
}

TEST(LoadSketch, ReadsInkscapesCompressedSvg) {
  // Inkscape's "Compressed Inkscape SVG" is the same file through gzip.
  TempDir dir;
  const std::string svgz = dir.file("standing.svgz");
  const std::string svg = dir.write("standing.svg", test::read(kData + "standing_labelled.svg"));
  ASSERT_EQ(test::run_command("gzip -S z " + test::quote(svg)).exit_code, 0);  // standing.svg -> standing.svgz
  auto plain = load(kData + "standing_labelled.svg"), compressed = load(svgz);
  ASSERT_TRUE(plain.ok && compressed.ok) << compressed.log;
  ASSERT_EQ(compressed.outlines->items.size(), 16u);
  const auto a = centres(*plain.outlines), b = centres(*compressed.outlines);
  for (const auto& [name, c] : a) EXPECT_EQ(b.at(name), c) << name;
  // Cut short, it says so.
  const std::string whole = test::read(svgz);
  const auto cut = load(dir.write("cut.svgz", whole.substr(0, whole.size() / 2)));
  EXPECT_FALSE(cut.ok);
  EXPECT_NE(cut.log.find("cut.svgz: not a readable compressed SVG (gzip: "), std::string::npos) << cut.log;
}

TEST(LoadSketch, ReadsThePartNamesInIllustratorsIds) {
  // Illustrator writes a layer's name as its id, each character other than a letter, digit or
  // space as _xHH_ and a name given twice with _N_ after it: the labelled figure's names so, the
  // hands' swapped so that the names, not the layout, must be what names them.
  TempDir dir;
  std::istringstream in(test::read(kData + "standing_labelled.svg"));
  const std::regex names(R"re(\s(id|inkscape:label|data-part)="([^"]*)")re");
  std::string illustrated;
  for (std::string line; std::getline(in, line);) {
    if (line.find("stroke-width:1.5") == std::string::npos) {
      illustrated += line + "\n";
      continue;
    }
    std::string part;  // the first of its names that is a part's (Inkscape's ids are not)
    for (std::sregex_iterator it(line.begin(), line.end(), names), end; it != end && part.empty(); ++it) {
      std::string name = (*it)[2];
      std::replace(name.begin(), name.end(), ' ', '_');
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
      if (name.rfind("path", 0) != 0 && name.rfind("shape", 0) != 0) part = name;
    }
    if (part == "hand_l" || part == "hand_r") part = part == "hand_l" ? "hand_r" : "hand_l";
    std::string id = std::regex_replace(part, std::regex("_"), "_x5F_") + (part == "foot_r" ? "_1_" : "");
    std::string bare = std::regex_replace(line, names, "");
    bare.insert(bare.find('<') + bare.substr(bare.find('<')).find(' '), " id=\"" + id + "\"");
    illustrated += bare + "\n";
  }
  ASSERT_NE(illustrated.find("id=\"upper_x5F_arm_x5F_l\""), std::string::npos) << illustrated;
  ASSERT_NE(illustrated.find("id=\"foot_x5F_r_1_\""), std::string::npos) << illustrated;
  auto original = load(kData + "standing_labelled.svg");
  auto ai = load(dir.write("illustrator.svg", illustrated));
  ASSERT_TRUE(original.ok && ai.ok) << ai.log;
  EXPECT_EQ(ai.log.find("warning"), std::string::npos) << ai.log;
  const auto a = centres(*original.outlines), b = centres(*ai.outlines);
  for (const auto& [name, c] : a) {
    const std::string swapped = name == "hand_l" ? "hand_r" : name == "hand_r" ? "hand_l" : name;
    EXPECT_LT(glm::length(b.at(swapped) - c), 1e-9) << name;
  }
}

TEST(LoadSketch, ARectangleThatIsThePageIsItsBackground) {
  // Figma exports a frame's fill as a rectangle the size of the page, before the drawing.
  TempDir dir;
  std::string page = test::read(kData + "standing_labelled.svg");
  page.insert(page.find("<sodipodi:namedview"), "<rect width=\"200\" height=\"420\" fill=\"#ffffff\"/>\n  ");
  auto r = load(dir.write("page.svg", page));
  ASSERT_TRUE(r.ok) << r.log;
  EXPECT_EQ(r.outlines->items.size(), 16u);
  EXPECT_NE(r.log.find("page.svg:6 <rect>: covers the whole page; taken for its background, not an outline"), std::string::npos) << r.log;
  // One a little smaller is drawn, and is one outline too many.
  std::string inset = page;
  inset.replace(inset.find("width=\"200\""), 11, "width=\"199\"");
  const auto more = load(dir.write("inset.svg", inset));
  EXPECT_FALSE(more.ok);
  EXPECT_NE(more.log.find("more outlines than the anatomy"), std::string::npos) << more.log;
}

TEST(LoadSketch, IdentifiesUnlabelledPartsOnAStandingFigure) {
  auto labelled = load(kData + "standing_labelled.svg");
  auto unlabelled = load(kData + "standing_unlabelled.svg");
  ASSERT_TRUE(unlabelled.ok) << unlabelled.log;
  const auto a = centres(*labelled.outlines), b = centres(*unlabelled.outlines);
  ASSERT_EQ(b.size(), 16u);
  for (const auto& [name, at] : a) EXPECT_LT(glm::length(b.at(name) - at), 1.0) << name;
}

TEST(LoadSketch, LabelledAndUnlabelledOutlinesMix) {
  // Strip the labels from every other element: the labelled ones keep their names, the rest are
  // identified around them.
  std::string text = test::read(kData + "standing_labelled.svg");
  int stripped = 0;
  for (const char* part : {"chest", "forearm_l", "Thigh R", "hand_r", "foot_l"}) {
    for (const char* attr : {"data-part=\"", "inkscape:label=\"", "id=\""}) {
      const std::string needle = std::string(attr) + part + "\"";
      if (const size_t at = text.find(needle); at != std::string::npos)
        text.replace(at, needle.size(), std::string(attr) + "x" + std::to_string(at) + "\""), ++stripped;
    }
  }
  ASSERT_EQ(stripped, 5);
  TempDir dir;
  auto mixed = load(dir.write("mixed.svg", text));
  auto labelled = load(kData + "standing_labelled.svg");
  ASSERT_TRUE(mixed.ok) << mixed.log;
  const auto a = centres(*labelled.outlines), b = centres(*mixed.outlines);
  for (const auto& [name, at] : a) EXPECT_LT(glm::length(b.at(name) - at), 1.0) << name;
}

// standing_labelled.svg with the labels of the given limbs (an arm: "Upper Arm", "forearm",
// "hand"; a leg: "Thigh", "shin", "foot") swapped between the sides.
std::string with_sides_swapped(const std::vector<std::string>& limbs) {
  std::string text = test::read(kData + "standing_labelled.svg");
  auto swap = [&](const std::string& l, const std::string& r) {
    const size_t a = text.find(l), b = text.find(r);
    if (a == std::string::npos || b == std::string::npos) ADD_FAILURE() << l << " / " << r;
    else text.replace(a, l.size(), "@@"), text.replace(text.find(r), r.size(), l), text.replace(text.find("@@"), 2, r);
  };
  for (const std::string& limb : limbs) {
    const bool titled = std::isupper(static_cast<unsigned char>(limb[0]));
    swap("\"" + limb + (titled ? " L\"" : "_l\""), "\"" + limb + (titled ? " R\"" : "_r\""));
  }
  return text;
}

TEST(LoadSketch, LimbsLabelledForTheViewersSidesAreSaidToBe) {
  // Every limb labelled left on the viewer's left: the warp had pulled each arm and leg through
  // the body to the other side (heavy.svg so labelled: 87 folds on human.zae, and no word why).
  TempDir dir;
  auto mirrored = load(dir.write("mirrored.svg", with_sides_swapped({"Upper Arm", "forearm", "hand", "Thigh", "shin", "foot"})));
  EXPECT_FALSE(mirrored.ok);
  // Named in the anatomy's order, whatever the document's.
  EXPECT_NE(mirrored.log.find("mirrored.svg: the parts labelled upper_arm_l, forearm_l, hand_l, upper_arm_r, forearm_r, hand_r, thigh_l, "
                              "shin_l, foot_l, thigh_r, shin_r and foot_r are each on the other side of the body"),
            std::string::npos)
      << mirrored.log;
  EXPECT_NE(mirrored.log.find("which a front view shows on the viewer's right"), std::string::npos) << mirrored.log;
  // One limb across, as a pose may put it (here both arms, each drawn on the other's side), is
  // taken as labelled.
  auto crossed = load(dir.write("crossed.svg", with_sides_swapped({"Upper Arm", "forearm", "hand"})));
  EXPECT_TRUE(crossed.ok) << crossed.log;
}

TEST(LoadSketch, ALabelATypoAwayFromAPartIsSaidAndTheLayoutDecides) {
  std::string text = test::read(kData + "standing_labelled.svg");
  text.replace(text.find("id=\"head\""), 9, "id=\"haed\"");
  TempDir dir;
  auto typo = load(dir.write("typo.svg", text));
  auto labelled = load(kData + "standing_labelled.svg");
  ASSERT_TRUE(typo.ok) << typo.log;
  EXPECT_NE(typo.log.find("<ellipse id=\"haed\">: 'haed' names no part of"), std::string::npos) << typo.log;
  EXPECT_NE(typo.log.find("did you mean 'head'? It is identified from the layout instead"), std::string::npos) << typo.log;
  EXPECT_LT(glm::length(centres(*typo.outlines).at("head") - centres(*labelled.outlines).at("head")), 1.0);
  // A data-part far from every part's name is said too, as a sentence of its own.
  std::string wing = test::read(kData + "standing_labelled.svg");
  wing.replace(wing.find("data-part=\"chest\""), 17, "data-part=\"wing\"");
  auto winged = load(dir.write("wing.svg", wing));
  ASSERT_TRUE(winged.ok) << winged.log;
  EXPECT_NE(winged.log.find("<path id=\"shape2\">: 'wing' names no part of "), std::string::npos) << winged.log;
  EXPECT_NE(winged.log.find("humanoid16.anatomy. It is identified from the layout instead"), std::string::npos) << winged.log;
  // Labels for another anatomy (heavy's, read with spider8's) are said once, not one by one.
  auto spider = load(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heavy.svg", "anatomy = \"spider8\", fit = \"none\"");
  EXPECT_NE(spider.log.find("5 labels name no part of "), std::string::npos) << spider.log;
  EXPECT_NE(spider.log.find("spider8.anatomy ('chest', 'forearm_l', 'shin_l', 'forearm_r', 'shin_r'): is the sketch labelled for another "
                            "anatomy?"),
            std::string::npos)
      << spider.log;
  EXPECT_EQ(spider.log.find("'chest' names no part"), std::string::npos) << spider.log;
  // Ids far from every part's name (Inkscape's "path2000") are not labels, and say nothing.
  auto unlabelled = load(kData + "standing_unlabelled.svg");
  ASSERT_TRUE(unlabelled.ok) << unlabelled.log;
  EXPECT_EQ(unlabelled.log.find("names no part"), std::string::npos) << unlabelled.log;
}

TEST(LoadSketch, FitsOntoTheMeshPartsWhenGiven) {
  // With target parts, body height runs from the head's top to the feet's bottom on the mesh too:
  // a raised arm on the mesh (here, a vertex high above the head) changes nothing.
  Mesh mesh;
  Parts parts;
  parts.names = {"head", "foot_l", "chest", "abdomen", "hand_l"};
  auto add = [&](glm::vec3 p, uint16_t label) {
    mesh.positions.push_back(p);
    parts.labels.push_back(label);
  };
  add({0, 1.7f, 0}, 0);      // top of the head
  add({0.1f, 0.05f, 0}, 1);  // bottom of a foot
  add({-0.2f, 1.2f, 0}, 2);  // chest left
  add({0.3f, 1.0f, 0}, 3);   // abdomen right: the centre is x = 0.05
  add({0.5f, 2.4f, 0}, 4);   // a hand raised above the head
  std::vector<Drawn> drawn;
  const SvgDocument doc = parse_svg(test::read(kData + "standing_labelled.svg"), "s.svg");
  for (const auto& s : doc.shapes) {
    Drawn d;
    d.points = s.subpaths[0].points;
    d.closed = s.subpaths[0].closed;
    d.labels = {s.data_part, s.label, s.id};
    d.origin = s.describe();
    drawn.push_back(d);
  }
  const anatomy::Anatomy an = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
  SketchOptions opt;
  opt.anatomy = &an;
  opt.target_mesh = &mesh;
  opt.target_parts = &parts;
  std::vector<std::string> warnings;
  auto out = build_outlines(drawn, opt, warnings);
  EXPECT_TRUE(warnings.empty());
  double top = -1e9, bottom = 1e9, lo = 1e9, hi = -1e9;
  for (const auto& o : out->items)
    for (const auto& p : o.points) {
      if (o.name == "head") top = std::max(top, p.y);
      if (o.name.rfind("foot", 0) == 0) bottom = std::min(bottom, p.y);
      if (o.name == "chest" || o.name == "abdomen") lo = std::min(lo, p.x), hi = std::max(hi, p.x);
    }
  EXPECT_NEAR(top, 1.7, 1e-6);
  EXPECT_NEAR(bottom, 0.05, 1e-6);
  EXPECT_NEAR((lo + hi) / 2, 0.05, 1e-6);
}

TEST(LoadSketch, IdentifiesUnlabelledPartsOnAPosedFigure) {
  // The left arm raised above the head, the upper body leaning.
  auto r = load(kData + "posed_unlabelled.svg");
  ASSERT_TRUE(r.ok) << r.log;
  const auto c = centres(*r.outlines);
  ASSERT_EQ(c.size(), 16u);
  EXPECT_GT(c.at("hand_l").y, c.at("head").y);       // the hand is top-most, and still a hand
  EXPECT_GT(c.at("forearm_l").y, c.at("upper_arm_l").y);
  EXPECT_GT(c.at("head").y, c.at("neck").y);
  EXPECT_GT(c.at("neck").y, c.at("chest").y);
  EXPECT_GT(c.at("chest").y, c.at("abdomen").y);
  EXPECT_LT(c.at("hand_r").y, c.at("chest").y);      // the other arm hangs
  for (const char* side : {"upper_arm", "forearm", "hand", "thigh", "shin", "foot"})
    EXPECT_GT(c.at(std::string(side) + "_l").x, c.at(std::string(side) + "_r").x) << side;
  EXPECT_LT(c.at("foot_l").y, c.at("shin_l").y);
}

TEST(LoadSketch, PartsDrawnWiderThanTallKeepTheirAxisAlongTheBody) {
  auto r = load(kData + "wide_parts.svg");
  ASSERT_TRUE(r.ok) << r.log;
  for (const char* part : {"abdomen", "chest", "foot_l", "foot_r"}) {
    const auto* v = r.vectors->find(part);
    ASSERT_TRUE(v) << part;
    // Along the body: up or down, not across; width is the breadth across the chain.
    EXPECT_GT(std::abs(std::cos(v->rotation)), 0.95) << part << " rotation " << v->rotation;
    EXPECT_GT(v->width, v->height) << part;
  }
  // Symmetric parts point the way the chain runs: the feet down it. (A tapered torso may point
  // either way along the body: its apex decides, and the warp pairs its ends.)
  EXPECT_LT(std::cos(r.vectors->find("foot_l")->rotation), -0.95);
  for (const auto& o : r.outlines->items) ASSERT_TRUE(o.direction) << o.name;
}

TEST(LoadSketch, FitsOntoTheTargetMeshByBodyHeight) {
  TempDir dir;
  // A target "mesh": a tall box from y = 0 to y = 1.8, centred at x = 0.3.
  const std::string obj = dir.write("box.obj",
                                    "v 0.1 0 -0.1\nv 0.5 0 -0.1\nv 0.5 1.8 -0.1\nv 0.1 1.8 -0.1\nv 0.1 0 0.1\nv 0.5 0 0.1\nv 0.5 1.8 0.1\nv 0.1 1.8 0.1\n"
                                    "f 1 2 3\nf 1 3 4\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 3 7\nf 4 7 8\n");
  auto r = load(kData + "posed_unlabelled.svg", "target_mesh = m", "m = LoadMesh(path = \"" + obj + "\")\n");
  ASSERT_TRUE(r.ok) << r.log;
  EXPECT_EQ(r.outlines->space, "mesh");
  double top = -1e9, bottom = 1e9, lo = 1e9, hi = -1e9;
  for (const auto& o : r.outlines->items)
    for (const auto& p : o.points) {
      if (o.name == "head") top = std::max(top, p.y);
      if (o.name.rfind("foot", 0) == 0) bottom = std::min(bottom, p.y);
      if (o.name == "chest" || o.name == "abdomen") lo = std::min(lo, p.x), hi = std::max(hi, p.x);
    }
  // Head top to lowest foot is the mesh's height, whatever the raised hand does.
  EXPECT_NEAR(top, 1.8, 1e-6);  // mesh positions are floats
  EXPECT_NEAR(bottom, 0.0, 1e-6);
  EXPECT_NEAR((lo + hi) / 2, 0.3, 1e-6);
}

TEST(LoadSketch, AnatomyNoneKeepsOutlinesAsTheyAre) {
  TempDir dir;
  const std::string svg = dir.write("s.svg", R"SVG(<svg xmlns="http://www.w3.org/2000/svg">
  <rect id="box" x="0" y="0" width="10" height="20"/>
  <circle cx="40" cy="5" r="5"/>
</svg>)SVG");
  auto r = load(svg, "anatomy = \"none\", fit = \"none\"");
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.outlines->items.size(), 2u);
  EXPECT_EQ(r.outlines->items[0].name, "box");
  EXPECT_EQ(r.outlines->items[1].name, "outline_2");
  EXPECT_FALSE(r.outlines->items[0].direction);
  EXPECT_NEAR(r.outlines->items[0].points[2].y, -20, 1e-12);  // y flips, units stay
}

TEST(LoadSketch, HandDrawnStrokesWithGapsAndOvershootsAreClosed) {
  TempDir dir;
  // A circle-ish stroke that stops short of its start, and one that runs past it.
  std::string gap = "M 100 50", over = "M 300 50";
  for (int i = 1; i <= 34; ++i) {
    const double a = 2 * M_PI * i / 36;
    gap += " L " + std::to_string(50 + 50 * std::cos(a)) + " " + std::to_string(50 + 50 * std::sin(a));
  }
  for (int i = 1; i <= 40; ++i) {
    const double a = 2 * M_PI * i / 36;
    over += " L " + std::to_string(250 + 50 * std::cos(a)) + " " + std::to_string(50 + 50 * std::sin(a));
  }
  // And one closed, where the pen's tremor doubled back for a moment: two points a step apart
  // drawn in the wrong order, a loop the size of a step (before, "the outline crosses itself").
  std::string tremor = "M 550 50";
  for (int i = 1; i < 36; ++i) {
    const int k = i == 10 ? 11 : i == 11 ? 10 : i;
    const double a = 2 * M_PI * k / 36;
    tremor += " L " + std::to_string(500 + 50 * std::cos(a)) + " " + std::to_string(50 + 50 * std::sin(a));
  }
  tremor += " Z";
  const std::string svg = dir.write("s.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"><path id=\"gap\" d=\"" + gap + "\"/><path id=\"over\" d=\"" + over +
                                                 "\"/><path id=\"tremor\" d=\"" + tremor + "\"/></svg>");
  auto r = load(svg, "anatomy = \"none\", fit = \"none\"");
  ASSERT_TRUE(r.ok) << r.log;
  for (const auto* v : {r.vectors->find("gap"), r.vectors->find("over"), r.vectors->find("tremor")}) {
    ASSERT_TRUE(v);
    EXPECT_GE(v->weights.circle, 0.9);
    EXPECT_NEAR(v->width, 100, 3);
    EXPECT_NEAR(v->height, 100, 3);
  }
}

// A hand-drawn SVG of heavy.svg's parts (`redrawn`, unnamed) read: all 16 parts identified from
// the layout, each fitted vector where the SVG's is, within 1% of the figure's height and a
// tenth of its size (as a scan must, sketch-input.md).
void expect_reads_as(const SketchRun& svg, const std::string& redrawn) {
  TempDir dir;
  const auto r = load(dir.write("redrawn.svg", redrawn), "fit = \"none\"");
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.vectors->items.size(), 16u);
  for (const auto& [name, drawn] : svg.vectors->items) {
    const ShapeVector* v = r.vectors->find(name);
    ASSERT_TRUE(v) << name;
    EXPECT_LT(glm::length(v->center - drawn.center), 0.01 * 420) << name;
    EXPECT_NEAR(v->width, drawn.width, 0.1 * drawn.width) << name;
    EXPECT_NEAR(v->height, drawn.height, 0.1 * drawn.height) << name;
  }
}

TEST(LoadSketch, AGreasePencilSketchClosedByHandReadsAsTheSketchItWasDrawnFrom) {
  // heavy.svg redrawn as Blender's Grease Pencil draws and exports strokes (File > Export >
  // Grease Pencil as SVG, "Normalize" thickness: each stroke an unnamed polyline of its sampled
  // points): each part one stroke of 90 points, wobbling by a sixth of their spacing, closed by
  // hand, its end running on 1 to 4 points past its start and so weaving across it. (Before, such
  // a stroke was closed at its ends' nearest points, and a part or two "crosses itself".) Every
  // part is identified from the layout, and each fitted vector is where heavy.svg's is.
  const auto svg = load(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heavy.svg", "fit = \"none\"");
  ASSERT_TRUE(svg.ok) << svg.log;
  std::mt19937 random(1);
  std::string doc = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- Generator: Blender, SVG Export for Grease Pencil - v1.0 -->\n"
                    "<svg version=\"1.0\" x=\"0px\" y=\"0px\" xmlns=\"http://www.w3.org/2000/svg\" width=\"200px\" height=\"420px\" viewBox=\"0 0 200 420\">\n"
                    "<g id=\"blender_frame_1\"><g id=\"blender_object_GPencil\"><!--Layer: Sketch--><g id=\"Sketch\">\n";
  for (const auto& item : svg.outlines->items) {
    std::vector<Vec2> ring = item.points;  // y up: back to the SVG's y down
    for (auto& q : ring) q.y = -q.y;
    ring.push_back(ring.front());
    std::vector<double> along{0};
    for (size_t i = 1; i < ring.size(); ++i) along.push_back(along.back() + glm::length(ring[i] - ring[i - 1]));
    std::vector<Vec2> pen;
    for (int k = 0; k < 90; ++k) {
      const double d = along.back() * k / 90;
      const size_t j = std::upper_bound(along.begin(), along.end(), d) - along.begin() - 1;
      pen.push_back(ring[j] + (ring[j + 1] - ring[j]) * ((d - along[j]) / std::max(along[j + 1] - along[j], 1e-12)));
    }
    const int past = std::uniform_int_distribution<int>(1, 4)(random);
    for (int k = 0; k < past; ++k) pen.push_back(pen[static_cast<size_t>(k)]);
    std::normal_distribution<double> wobble(0, along.back() / 90 / 6);
    doc += "<polyline stroke=\"#000000\" stroke-opacity=\"1\" fill=\"none\" stroke-linecap=\"round\" stroke-width=\"30\" points=\"";
    for (const auto& q : pen) doc += std::to_string(q.x + wobble(random)) + "," + std::to_string(q.y + wobble(random)) + " ";
    doc += "\" />\n";
  }
  doc += "</g></g></g>\n</svg>\n";
  expect_reads_as(svg, doc);
}

TEST(LoadSketch, ShapesCombinedIntoOnePathAreEachAnOutline) {
  // Inkscape's Path > Combine (Ctrl+K) joins every selected shape into one path, which takes the
  // last one's id: heavy.svg so combined had read as its largest part alone, and failed for the
  // fifteen others. Each subpath apart from the others is now an outline, named by the layout.
  const auto svg = load(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heavy.svg", "fit = \"none\"");
  ASSERT_TRUE(svg.ok) << svg.log;
  std::string d;
  for (const auto& item : svg.outlines->items) {
    for (size_t k = 0; k < item.points.size(); ++k)
      d += (k ? " L " : " M ") + std::to_string(item.points[k].x) + "," + std::to_string(-item.points[k].y);
    d += " Z";
  }
  TempDir dir;
  const auto combined = load(dir.write("combined.svg", "<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 200 420'>\n<path id='foot_r' d='" + d +
                                                          "' fill='none' stroke='#000'/>\n</svg>\n"));
  ASSERT_TRUE(combined.ok) << combined.log;
  EXPECT_NE(combined.log.find("<path id=\"foot_r\">: has 16 subpaths, as Inkscape's Path > Combine joins shapes: each of the 16 apart from "
                              "the others is read as an outline of its own"),
            std::string::npos)
      << combined.log;
  const auto a = centres(*svg.outlines), b = centres(*combined.outlines);
  ASSERT_EQ(b.size(), 16u);
  for (const auto& [name, at] : a) EXPECT_LT(glm::length(b.at(name) - at), 1e-3) << name;
  // The same exported as a PDF by Inkscape: one path of sixteen subpaths there too.
  ASSERT_EQ(test::run_command("inkscape " + test::quote(dir.file("combined.svg")) + " --export-type=pdf --export-filename=" +
                              test::quote(dir.file("combined.pdf")) + " 2>&1")
                .exit_code,
            0);
  const auto pdf = load(dir.file("combined.pdf"), "fit = \"height\"");
  ASSERT_TRUE(pdf.ok) << pdf.log;
  EXPECT_NE(pdf.log.find("has 16 subpaths, shapes joined into one path"), std::string::npos) << pdf.log;
  EXPECT_EQ(pdf.outlines->items.size(), 16u);
  // A shape with a hole, or with a stray loop far smaller than itself, is the one shape still.
  const auto ring = load(dir.write("ring.svg", "<svg xmlns='http://www.w3.org/2000/svg'><path id='o' d='M 0,0 H 10 V 10 H 0 Z M 3,3 H 7 V 7 H 3 Z "
                                               "M 20,20 h 0.5 v 0.5 h -0.5 Z'/></svg>"),
                         "anatomy = \"none\", fit = \"none\"");
  ASSERT_TRUE(ring.ok) << ring.log;
  EXPECT_EQ(ring.outlines->items.size(), 1u);
  EXPECT_NE(ring.log.find("has 3 subpaths; only the largest is used"), std::string::npos) << ring.log;
}

TEST(LoadSketch, StraightGuideLinesAreLeftOutAndSaid) {
  // A ground line, a dashed centre line and a mark at a head's height, as a figure drawing is
  // measured: each had stopped the sketch ("the stroke has fewer than three points", or a gap
  // too wide to close). The chest drawn as four straight strokes end to end is still an outline.
  TempDir dir;
  std::string text = test::read(kData + "standing_labelled.svg");
  const auto plain = load(dir.write("plain.svg", text));
  ASSERT_TRUE(plain.ok) << plain.log;
  const size_t end = text.rfind("</svg>");
  text.insert(end, "<line id='ground' x1='0' y1='500' x2='300' y2='500' stroke='#888'/>\n"
                   "<path id='centre' d='M 112,0 V 520' stroke='#f00' stroke-dasharray='4'/>\n"
                   "<polyline id='head_height' points='0,60 40,60.5 80,60' stroke='#888'/>\n");
  const auto guided = load(dir.write("guided.svg", text));
  ASSERT_TRUE(guided.ok) << guided.log;
  for (const char* guide : {"<line id=\"ground\">", "<path id=\"centre\">", "<polyline id=\"head_height\">"})
    EXPECT_NE(guided.log.find(std::string(guide) + ": a straight line, not an outline (a guide?), is left out"), std::string::npos)
        << guide << "\n" << guided.log;
  const auto a = centres(*plain.outlines), b = centres(*guided.outlines);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, at] : a) EXPECT_LT(glm::length(b.at(name) - at), 1e-9) << name;
  // Many of them (a Grease Pencil sketch's stray strokes): one warning, naming the first three.
  std::string strays;
  for (int k = 0; k < 500; ++k) {  // short upright strokes in rows below the figure, none near another's ends
    const std::string x = std::to_string(8 * (k % 50)), y = std::to_string(600 + 40 * (k / 50));
    strays += "<line id='stray" + std::to_string(k) + "' x1='" + x + "' y1='" + y + "' x2='" + x + "' y2='" + std::to_string(603 + 40 * (k / 50)) +
              "' stroke='#888'/>\n";
  }
  text.insert(text.rfind("</svg>"), strays);
  const auto stray = load(dir.write("stray.svg", text));
  ASSERT_TRUE(stray.ok) << stray.log.substr(0, 600);
  EXPECT_NE(stray.log.find("503 straight lines, not outlines (guides? stray strokes?), are left out: "), std::string::npos)
      << stray.log.substr(0, 600);
  EXPECT_NE(stray.log.find(" and 500 more"), std::string::npos) << stray.log.substr(0, 600);
  EXPECT_EQ(stray.log.find("a straight line, not an outline"), std::string::npos) << stray.log.substr(0, 600);
  // Only straight lines: said so.
  const auto only = load(dir.write("only.svg", "<svg xmlns='http://www.w3.org/2000/svg'><line x1='0' y1='0' x2='9' y2='0'/></svg>"));
  EXPECT_FALSE(only.ok);
  EXPECT_NE(only.log.find("the sketch has only straight lines, no outline of a part"), std::string::npos) << only.log;
  // A box drawn as four straight strokes end to end is one outline, not four guides.
  const auto box = load(dir.write("box.svg", "<svg xmlns='http://www.w3.org/2000/svg'><path d='M 0,0 H 10'/><path d='M 10,0 V 20'/>"
                                             "<path d='M 10,20 H 0'/><path d='M 0,20 V 0'/></svg>"),
                        "anatomy = \"none\", fit = \"none\"");
  ASSERT_TRUE(box.ok) << box.log;
  ASSERT_EQ(box.outlines->items.size(), 1u);
  EXPECT_EQ(box.log.find("straight line"), std::string::npos) << box.log;
}

TEST(LoadSketch, APartDrawnInSeveralStrokesEndToEndIsOneOutline) {
  // heavy.svg with every part drawn as a tablet draws, the pen lifted partway round: two or three
  // strokes each, some drawn the other way round, their ends a little apart or overlapping by a
  // point, none named. Parts touch and overlap, so strokes of neighbouring parts end near each
  // other too. Each part is one outline again, where heavy.svg draws it. (Before: "the stroke is
  // open and its ends are ... apart".)
  const auto svg = load(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heavy.svg", "fit = \"none\"");
  ASSERT_TRUE(svg.ok) << svg.log;
  std::mt19937 random(3);
  std::string doc = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 200 420\">\n";
  for (const auto& item : svg.outlines->items) {
    std::vector<Vec2> ring;
    for (int k = 0; k < 120; ++k) {  // 120 points evenly round, from a point anywhere on it
      const double at = (k + 0.37) / 120.0 * static_cast<double>(item.points.size());
      const size_t j = static_cast<size_t>(at);
      const Vec2 a = item.points[j % item.points.size()], b = item.points[(j + 1) % item.points.size()];
      ring.push_back(a + (b - a) * (at - static_cast<double>(j)));
    }
    std::rotate(ring.begin(), ring.begin() + std::uniform_int_distribution<int>(0, 119)(random), ring.end());
    const int strokes = std::uniform_int_distribution<int>(2, 3)(random);
    for (int s = 0; s < strokes; ++s) {
      const int from = s * 120 / strokes, to = std::min(120, (s + 1) * 120 / strokes + std::uniform_int_distribution<int>(-1, 1)(random));
      std::vector<Vec2> stroke(ring.begin() + from, ring.begin() + std::max(from + 3, to));
      if (std::uniform_int_distribution<int>(0, 1)(random)) std::reverse(stroke.begin(), stroke.end());
      doc += "<polyline fill=\"none\" stroke=\"#000\" points=\"";
      for (const auto& q : stroke) doc += std::to_string(q.x) + "," + std::to_string(-q.y) + " ";
      doc += "\"/>\n";
    }
  }
  doc += "</svg>\n";
  expect_reads_as(svg, doc);
}

TEST(LoadSketch, AnOutlineThatIsABrushStrokesEdgesIsSaid) {
  // Inkscape's calligraphy tool saves a stroke as a filled shape of its edges: a head drawn so,
  // left a little open, is a thin crescent, out along one side of the stroke and back along the
  // other. It is read as drawn, with a warning saying what it is; a plain ellipse says nothing.
  std::string ribbon = "M";
  for (int i = 0; i <= 40; ++i) {
    const double a = 0.2 + (2 * M_PI - 0.4) * i / 40;
    ribbon += " " + std::to_string(100 + 50 * std::cos(a)) + "," + std::to_string(100 + 60 * std::sin(a));
  }
  for (int i = 40; i >= 0; --i) {
    const double a = 0.2 + (2 * M_PI - 0.4) * i / 40;
    ribbon += " " + std::to_string(100 + 47 * std::cos(a)) + "," + std::to_string(100 + 57 * std::sin(a));
  }
  TempDir dir;
  const auto r = load(dir.write("brush.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"><path id=\"head\" style=\"fill:#000;stroke:none\" d=\"" +
                                                 ribbon + " Z\"/><ellipse id=\"other\" cx=\"300\" cy=\"100\" rx=\"20\" ry=\"40\"/></svg>"),
                      "anatomy = \"none\", fit = \"none\"");
  ASSERT_TRUE(r.ok) << r.log;
  EXPECT_NE(r.log.find("brush.svg:1 <path id=\"head\">: the outline is a thin ribbon"), std::string::npos) << r.log;
  EXPECT_EQ(r.log.find("<ellipse id=\"other\">"), std::string::npos) << r.log;
  // Drawn on past its start, the ribbon crosses itself where its ends overlap: refused, saying so.
  std::string round = "M";
  for (int side : {0, 1})
    for (int k = 0; k <= 40; ++k) {
      const int i = side ? 40 - k : k;
      const double a = (2 * M_PI + 0.6) * i / 40, rx = side ? 47 : 50, ry = side ? 57 : 60;
      round += " " + std::to_string(100 + rx * std::cos(a)) + "," + std::to_string(100 + ry * std::sin(a));
    }
  const auto over = load(dir.write("round.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"><path id=\"head\" d=\"" + round + " Z\"/></svg>"),
                         "anatomy = \"none\", fit = \"none\"");
  ASSERT_FALSE(over.ok);
  EXPECT_NE(over.log.find("crosses itself; draw each part as one simple closed shape (it is a thin ribbon"), std::string::npos) << over.log;
}

TEST(LoadSketch, AGreasePencilExportOfStrokesAsFilledShapesSaysHowToExportTheirLines) {
  // Without "Normalize", Blender's exporter writes a stroke as a filled shape of its edges (two
  // sides and two ends, crossing where the stroke's ends overlap): no outline, however read.
  TempDir dir;
  const std::string svg = dir.write(
      "gp.svg",
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- Generator: Blender, SVG Export for Grease Pencil - v1.0 -->\n"
      "<svg version=\"1.0\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 23 40\">\n<g id=\"blender_frame_1\"><g id=\"Sketch\">\n"
      "<path fill-opacity=\"1\" fill=\"#000000\" stroke=\"none\" d=\"M10,10L14,10L14,14L10,14L10.2,10.2L13.8,10.2L13.8,13.8L10.2,13.8z\"/>\n"
      "</g></g>\n</svg>\n");
  const auto r = load(svg, "anatomy = \"none\", fit = \"none\"");
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.log.find("gp.svg:5 <path>: Blender's Grease Pencil exported this stroke as a filled shape"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("\"Normalize\" thickness on"), std::string::npos) << r.log;
}

std::vector<glm::dvec2> ellipse(double cx, double cy, double rx, double ry, double rot) {
  std::vector<glm::dvec2> p;
  for (int i = 0; i < 72; ++i) {
    const double a = 2 * M_PI * i / 72, x = rx * std::cos(a), y = ry * std::sin(a);
    p.push_back({cx + x * std::cos(rot) - y * std::sin(rot), cy + x * std::sin(rot) + y * std::cos(rot)});
  }
  return p;
}

// What tracing a raster gave for a shape drawn on `canvas`: the traced vector centred within a
// tenth of the shape's height of where it was drawn (pixels, y flipped), or nullptr; and the
// shape's own vector in pixels, to compare with.
struct Traced {
  const ShapeVector* found = nullptr;
  ShapeVector drawn;
  Vec2 at;
};
Traced traced(const ShapeVectors& vectors, const render::Canvas& canvas, const std::vector<Vec2>& shape) {
  Traced t;
  t.drawn = shape::fit_shape_vector(shape);
  const double scale = canvas.to_pixel({1, 0}).x - canvas.to_pixel({0, 0}).x;
  t.drawn.width *= scale, t.drawn.height *= scale;
  const glm::dvec2 px = canvas.to_pixel(t.drawn.center);
  t.at = {px.x, -px.y};
  for (const auto& v : vectors.items)
    if (glm::length(v.vector.center - t.at) < 0.1 * t.drawn.height) t.found = &v.vector;
  return t;
}

TEST(LoadSketch, ReadsARasterScanWithCrossingStrokesAndAGap) {
  // A scan: dark strokes on grey paper. A chest, an arm drawn across it (the strokes cross
  // twice), a head apart, and a hand whose stroke was not quite closed.
  render::Canvas canvas(500, 500, {0, 0}, {100, 100});
  canvas.fill_rect(0, 0, 500, 500, {0.86f, 0.85f, 0.8f});
  const render::Color pen{0.12f, 0.1f, 0.1f};
  const auto chest = ellipse(40, 45, 22, 30, 0), arm = ellipse(66, 52, 8, 28, 0.5), head = ellipse(40, 88, 9, 9, 0);
  auto hand = ellipse(88, 14, 7, 9, 0);
  hand.resize(hand.size() - 3);  // a gap of about a twentieth of its outline
  canvas.polyline(chest, true, pen, 3);
  canvas.polyline(arm, true, pen, 3);
  canvas.polyline(head, true, pen, 3);
  canvas.polyline(hand, false, pen, 3);
  auto r = load_scan(canvas);
  ASSERT_TRUE(r.ok) << r.log;
  EXPECT_EQ(r.outlines->space, "pixels");
  ASSERT_EQ(r.vectors->items.size(), 4u);
  // Each drawn shape comes back whole, where it was drawn (pixels, y flipped), its own size.
  struct Want {
    std::vector<glm::dvec2> pts;
    const char* what;
  };
  for (const Want& want : {Want{chest, "chest"}, Want{arm, "arm"}, Want{head, "head"}, Want{hand, "hand"}}) {
    const Traced t = traced(*r.vectors, canvas, want.pts);
    ASSERT_TRUE(t.found) << want.what << " not found near " << t.at.x << ", " << t.at.y;
    EXPECT_NEAR(t.found->height, t.drawn.height, 0.06 * t.drawn.height) << want.what;
    EXPECT_NEAR(t.found->width, t.drawn.width, 0.08 * t.drawn.height) << want.what;
    EXPECT_GE(t.found->weights.circle, 0.8) << want.what;
  }
}

// How well a shape drawn on `canvas` (world units) was read from it: the best IoU of any outline
// read (pixels, y up) with it.
double best_iou(const Outlines& read, const render::Canvas& canvas, const std::vector<Vec2>& shape) {
  std::vector<Vec2> drawn;
  for (const auto& q : shape) drawn.push_back({canvas.to_pixel(q).x, -canvas.to_pixel(q).y});
  double best = 0;
  for (const auto& item : read.items) best = std::max(best, deform::polygon_iou(item.points, drawn));
  return best;
}

TEST(LoadSketch, AGapLeftWhereTwoShapesOverlapIsBridged) {
  // An arm drawn across the chest in two strokes that do not quite meet, once inside the chest and
  // once outside it, each gap a few strokes' widths wide: the pieces' ends face each other across
  // each gap, so the arm is one shape.
  render::Canvas canvas(500, 500, {0, 0}, {100, 100});
  canvas.fill_rect(0, 0, 500, 500, {1, 1, 1});
  const render::Color pen{0.1f, 0.1f, 0.1f};
  const auto chest = ellipse(40, 45, 22, 30, 0), arm = ellipse(60, 52, 8, 28, 0.5), head = ellipse(40, 88, 9, 9, 0);
  canvas.polyline(chest, true, pen, 3);
  canvas.polyline(head, true, pen, 3);
  std::vector<Vec2> one(arm.begin() + 1, arm.begin() + 34), two(arm.begin() + 37, arm.end());
  canvas.polyline(one, false, pen, 3);
  canvas.polyline(two, false, pen, 3);
  auto r = load_scan(canvas);
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.outlines->items.size(), 3u);
  // Each shape drawn is one outline read, not a piece of the chest joined to a piece of the arm,
  // as build_outlines closed them across the gaps before.
  for (const auto* shape : {&chest, &arm, &head}) EXPECT_GT(best_iou(*r.outlines, canvas, *shape), 0.9);
}

TEST(LoadSketch, AShapeStoppingShortOfItsNeighboursLineIsCarriedOnToIt) {
  // A neck drawn as three sides on the chest's top line, as one draws a part that sits on
  // another, but its two sides stopping a little short of that line: the neck is still the three
  // sides and the stretch of the chest's line between them.
  render::Canvas canvas(400, 600, {0, 0}, {60, 90});
  canvas.fill_rect(0, 0, 400, 600, {1, 1, 1});
  const render::Color pen{0, 0, 0};
  const std::vector<Vec2> chest{{10, 10}, {50, 10}, {50, 50}, {10, 50}};
  canvas.polyline(chest, true, pen, 3);
  canvas.polyline({{24, 51.5}, {24, 64}, {36, 64}, {36, 51.5}}, false, pen, 3);
  const std::vector<Vec2> neck{{24, 50}, {24, 64}, {36, 64}, {36, 50}};
  auto r = load_scan(canvas);
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.outlines->items.size(), 2u);
  for (const auto* shape : {&chest, &neck}) EXPECT_GT(best_iou(*r.outlines, canvas, *shape), 0.9);
}

// The picture reader (nodes/render/image_reader.h) serves every picture a process reads; one that
// has ended between two pictures (killed, say) is started again for the next, which reads, rather
// than the next being reported as the picture that crashed it.
TEST(PictureReader, AReaderEndedBetweenPicturesIsStartedAgain) {
  const std::string scan = std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/scans/three.png";
  const render::Image first = render::read_image(scan);
  ASSERT_GT(first.width, 0);
  // This process's reader: its child whose name is the reader's (as /proc gives it, cut to 15).
  auto readers = [] {
    std::vector<pid_t> out;
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      std::ifstream stat(e.path() / "stat");
      std::string line;
      if (!std::getline(stat, line)) continue;
      const size_t open = line.find('('), close = line.rfind(')');
      if (open == std::string::npos || close == std::string::npos) continue;
      std::istringstream rest(line.substr(close + 2));
      char state = 0;
      pid_t parent = 0;
      rest >> state >> parent;
      if (parent == ::getpid() && state != 'Z' && line.substr(open + 1, close - open - 1) == "scaffold-image-")
        out.push_back(static_cast<pid_t>(std::stol(line)));
    }
    return out;
  };
  const std::vector<pid_t> running = readers();
  ASSERT_EQ(running.size(), 1u);
  ASSERT_EQ(::kill(running[0], SIGKILL), 0);
  // Waited for until all its threads have ended, but left for the reader's owner to reap.
  siginfo_t ended{};
  ASSERT_EQ(::waitid(P_PID, static_cast<id_t>(running[0]), &ended, WEXITED | WNOWAIT), 0);
  const render::Image again = render::read_image(scan);
  EXPECT_EQ(again.width, first.width);
  EXPECT_EQ(again.pixels, first.pixels);
  EXPECT_EQ(readers().size(), 1u);  // a new one
  EXPECT_NE(readers(), running);
}

TEST(LoadSketch, AScanReadsInTheFormatsScannersAndPhonesSave) {
  // One drawing (tests/data/scans/make_scans.sh): a circle, a square and a triangle, saved as an
  // office scanner saves (1-bit Group 4 TIFF, 1 for ink; CMYK TIFF), as a phone does (HEIC), and
  // as WebP and GIF, and as a phone's JPEG, stored a quarter turn off with the EXIF orientation
  // that turns it upright; as a drawing program in its dark theme saves it, light strokes on a
  // dark canvas, or white strokes alone on a clear layer; and as Photoshop saves it (.psd, and
  // .psb for large documents: its layers' picture together, PackBits-compressed; and its layers
  // alone, the test below); as a scanner's PDF page; and as Krita and OpenRaster documents, by
  // their picture of the layers together. Each reads as the PNG does. (Only .png and .jpg were
  // accepted; the GIF reader's alpha channel, one past the last, read each pixel's alpha from the
  // next pixel; the phone's photo was read on its side; and the dark canvas read as ink filling
  // the picture, the clear layer as blank paper.)
  auto read = [](const std::string& file) { return vectors_left_to_right(kData + "scans/" + file).first; };
  auto read_copy = [](TempDir& dir, const std::string& file, const std::string& as) {
    return vectors_left_to_right(dir.write(as, test::read(kData + "scans/" + file))).first;
  };
  // The PNG, against the drawing (pixels, y up): the circle of 64 across its stroke's middle about
  // (50, 80), the square of 60 about (130, 80), the triangle beside them.
  const std::vector<ShapeVector> png = read("three.png");
  ASSERT_EQ(png.size(), 3u);
  EXPECT_LT(glm::length(png[0].center - Vec2(50, -80)), 1.5);
  EXPECT_NEAR(png[0].width, 64, 1.5);
  EXPECT_GE(png[0].weights.circle, 0.9);
  EXPECT_LT(glm::length(png[1].center - Vec2(130, -80)), 1.5);
  EXPECT_NEAR(png[1].width, 60, 1.5);
  EXPECT_GE(png[1].weights.square, 0.9);
  EXPECT_GE(png[2].weights.triangle, 0.85);
  for (const char* file :
       {"three_g4.tif", "three_cmyk.tif", "three.heic", "three.webp", "three.gif", "three_exif6.jpg", "three_dark.png", "three_clear.png",
        "three.psd", "three.psb", "three_layers.psd", "three_scan.pdf", "three_g4.pdf", "three_flate.pdf", "three_strips.pdf",
        "three_indexed.pdf", "three_cmyk.pdf", "three_mask.pdf", "three_16.pdf", "three.kra", "three.ora"}) {
    expect_same_shapes(read(file), png, 1.0, 0.03, 0.1, file);
  }
  // A format no reader takes names what is.
  TempDir dir;
  const SketchRun djvu = load(dir.write("scan.djvu", "AT&TFORM"), "anatomy = \"none\", fit = \"none\"");
  EXPECT_FALSE(djvu.ok);
  EXPECT_NE(djvu.log.find("scan.djvu: unsupported sketch format '.djvu'; use .svg, .svgz, .pdf, .ai, or a picture: .png, .jpg, .tif"),
            std::string::npos)
      << djvu.log;
  // A Photoshop file that is blank (8 x 8, RGB, uncompressed, white, no layers) says so.
  std::string psd = "8BPS";
  auto be = [&](uint32_t v, int bytes) {
    for (int k = bytes - 1; k >= 0; --k) psd += static_cast<char>((v >> (8 * k)) & 0xff);
  };
  be(1, 2), psd += std::string(6, '\0'), be(3, 2), be(8, 4), be(8, 4), be(8, 2), be(3, 2), be(0, 4), be(0, 4), be(0, 4), be(0, 2);
  psd += std::string(3 * 64, '\xff');
  expect_refused(dir.write("sketch.psd", psd), "sketch.psd: the image has no strokes (it is one flat tone)");
  // A picture saved under another format's extension (a PNG as .jpg) reads by its bytes.
  expect_same_shapes(read_copy(dir, "three.png", "mislabelled.jpg"), png, 1e-9, 1e-9, 1e-9, "mislabelled.jpg");
  // A damaged Photoshop file that its reader refuses is an error naming it: OpenImageIO then tried
  // every reader it has on it, and its RLA reader aborted the process (found by fuzzing).
  expect_refused(kData + "scans/three_probed.psd", "three_probed.psd: cannot read the image: Read error: hit end of file; failed to open");
  // One whose reader says the same line a hundred thousand times says it once, with how many
  // (found by fuzzing: the message was 3.6 MB).
  const SketchRun repeated = load(kData + "scans/three_repeated.psd", "anatomy = \"none\", fit = \"none\"");
  EXPECT_FALSE(repeated.ok);
  EXPECT_NE(repeated.log.find("three_repeated.psd: cannot read its subimage 1: Read error: hit end of file (113928 times); failed to open"),
            std::string::npos)
      << repeated.log.substr(0, 2000);
  EXPECT_LT(repeated.log.size(), 2000u);
}

TEST(LoadSketch, ReadsAPdfsPathsAsAnSvgsShapes) {
  // The drawing of the scan fixtures as an SVG (in points), and as two PDFs of it
  // (tests/data/scans/make_scans.sh): one written as Illustrator writes a page (an artboard's
  // white rectangle, the circle filled and then stroked, the square under a scaling matrix, the
  // triangle in a form XObject, a box's outline in a hidden layer), Inkscape's export, and the
  // drawing made with a viewer's tools over a picture (an ellipse and a rectangle annotation, the
  // triangle drawn with the pen, a hidden rectangle). Each reads as the SVG does, the same three
  // outlines in the same place, in points from the page's top left. (A PDF was an unsupported
  // format.)
  TempDir dir;
  const std::string svg = dir.write("three.svg",
                                    "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"240pt\" height=\"160pt\" viewBox=\"0 0 240 160\">"
                                    "<circle cx=\"50\" cy=\"80\" r=\"32\"/><rect x=\"100\" y=\"50\" width=\"60\" height=\"60\"/>"
                                    "<polygon points=\"180,112 230,112 205,48\"/></svg>");
  const auto [drawn, svg_log] = vectors_left_to_right(svg);
  ASSERT_EQ(drawn.size(), 3u);
  for (const std::string file : {"three_vector.pdf", "three_inkscape.pdf", "three_marked.pdf"}) {
    const auto [v, log] = vectors_left_to_right(kData + "scans/" + file);
    ASSERT_EQ(v.size(), 3u) << file << ": " << log;
    expect_same_shapes(v, drawn, 0.1, 0.01, 0.05, file);
    if (file == std::string("three_vector.pdf")) {
      EXPECT_NE(log.find("three_vector.pdf: page 1, path 1 near (120, 80) pt: covers the whole page; taken for its background, not an "
                         "outline"),
                std::string::npos)
          << log;
      EXPECT_NE(log.find("three_vector.pdf: page 1's hidden layers (\"Reference\") are not read"), std::string::npos) << log;
    }
    if (file != std::string("three_inkscape.pdf")) {
      // A path alone in its layer is labelled by the layer's name (three_vector.pdf's triangle, in
      // "triangle"; the two sharing "Sketch" are not), an annotation by its comment
      // (three_marked.pdf's pen-drawn triangle).
      std::vector<std::string> warnings;
      const PdfSketch page = read_pdf_sketch(kData + "scans/" + file, 1, warnings);
      ASSERT_EQ(page.drawn.size(), 3u);
      for (const Drawn& d : page.drawn) {
        const bool triangle = d.points.front().x > 175;  // the rightmost shape
        EXPECT_EQ(d.labels, triangle ? std::vector<std::string>{"triangle"} : std::vector<std::string>{}) << d.origin;
      }
    }
  }
  // A scanner's page is its picture as a viewer shows it: white paper and black strokes, whether
  // stored inverted with /Decode [1 0] (three_flate.pdf) or as fax data (three_g4.pdf), and
  // upright where the page's /Rotate turns what is stored a quarter turn (three_scan.pdf), and whole
  // where the page is four strips, a picture each (three_strips.pdf: only the largest was read);
  // and in each other layout of samples: indexed, CMYK, a stencil mask, 16-bit.
  for (const std::string file : {"three_flate.pdf", "three_g4.pdf", "three_scan.pdf", "three_strips.pdf", "three_indexed.pdf",
                                 "three_cmyk.pdf", "three_mask.pdf", "three_16.pdf"}) {
    std::vector<std::string> warnings;
    const PdfSketch page = read_pdf_sketch(kData + "scans/" + file, 1, warnings);
    ASSERT_TRUE(page.scan) << file;
    const render::Image& im = *page.scan;
    ASSERT_EQ(im.width, 240) << file;
    ASSERT_EQ(im.height, 160) << file;
    EXPECT_GT(im.pixels[(20 * 240 + 120) * im.channels], 0.9) << file << ": the paper";
    EXPECT_LT(im.pixels[(80 * 240 + 18) * im.channels], 0.25) << file << ": the circle's stroke";
  }
  // What is not read says so, naming the file.
  const std::vector<std::pair<std::string, std::string>> refused{
      {kData + "scans/three_jbig2.pdf",
       "three_jbig2.pdf: page 1 holds a JBIG2-compressed picture, which is not read: scan or export the page as PNG or TIFF"},
      {dir.write("old.ai", "%!PS-Adobe-3.0\n%%Creator: Adobe Illustrator(R) 8.0\n"),
       "old.ai: an Illustrator file saved without \"Create PDF Compatible File\", which is not read: save it with that option on, or as SVG"},
      {dir.write("broken.pdf", "%PDF-1.4\nnot a PDF at all\n"), "broken.pdf: not a readable PDF ("}};
  for (const auto& [file, error] : refused) {
    const SketchRun r = load(file, "anatomy = \"none\", fit = \"none\"");
    EXPECT_FALSE(r.ok) << file;
    EXPECT_NE(r.log.find(error), std::string::npos) << r.log;
  }
}

TEST(LoadSketch, PageChoosesAPageOfAPdfOrATiff) {
  // A scanner's document holds several sketches, one a page: three_pages.pdf and three_pages.tif
  // (tests/data/scans/make_scans.sh) are a blank page, then the scan drawing. Page 1 is read unless
  // `page` says otherwise, with a warning that there are more; page 2 is the drawing, as the
  // drawing alone reads; a page the file does not have, and `page` on a file of one page, are
  // errors. (Only a PDF's or TIFF's first page was read.)
  for (const auto& [file, alone, kind, blank] :
       {std::tuple{"three_pages.pdf", "three_vector.pdf", "PDF", "page 1 has no paths and no picture"},
        std::tuple{"three_pages.tif", "three_g4.tif", "TIFF", "the image has no strokes (it is one flat tone)"}}) {
    const SketchRun first = load(kData + "scans/" + file, "anatomy = \"none\", fit = \"none\"");
    EXPECT_FALSE(first.ok) << file;
    EXPECT_NE(first.log.find(std::string(file) + ": the " + kind + " has 2 pages; page 1 is read (LoadSketch's `page` reads another)"),
              std::string::npos)
        << first.log;
    EXPECT_NE(first.log.find(std::string(file) + ": " + blank), std::string::npos) << first.log;
    const auto [second, log] = vectors_left_to_right(kData + "scans/" + file, "page = 2, ");
    const auto [expected, alone_log] = vectors_left_to_right(kData + "scans/" + alone);
    ASSERT_EQ(second.size(), 3u) << log;
    ASSERT_EQ(expected.size(), 3u) << alone_log;
    for (int i = 0; i < 3; ++i) EXPECT_LT(glm::length(second[i].center - expected[i].center), 0.1) << file << " page 2, shape " << i;
    EXPECT_EQ(log.find("pages; page 1 is read"), std::string::npos) << log;
    const SketchRun third = load(kData + "scans/" + file, "page = 3, anatomy = \"none\", fit = \"none\"");
    EXPECT_FALSE(third.ok);
    EXPECT_NE(third.log.find(std::string(file) + ": the " + kind + " has 2 pages; there is no page 3"), std::string::npos) << third.log;
  }
  const SketchRun png = load(kData + "scans/three.png", "page = 2, anatomy = \"none\", fit = \"none\"");
  EXPECT_FALSE(png.ok);
  EXPECT_NE(png.log.find("three.png: page = 2 chooses a page of a PDF or TIFF; this file is one page"), std::string::npos) << png.log;
}

TEST(LoadSketch, AKritaDocumentWithoutItsMergedPictureOrDamagedSaysSo) {
  // A Krita document is read by its mergedimage.png (the format test above); one without it, and
  // one whose picture's bytes are damaged (a byte of three.kra's stored picture changed: its
  // checksum fails), are errors naming the file, not blank paper or a picture read in part.
  expect_refused(kData + "scans/three_unmerged.kra",
                 "three_unmerged.kra: the Krita document holds no picture of its layers together (mergedimage.png): save it again from "
                 "Krita, or export a PNG");
  std::string kra = test::read(kData + "scans/three.kra");
  const size_t idat = kra.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  kra[idat + 40] = static_cast<char>(kra[idat + 40] ^ 0x5a);
  TempDir dir;
  expect_refused(dir.write("damaged.kra", kra),
                 "damaged.kra: the archive is damaged (its mergedimage.png fails its checksum); export a PNG");
  // Damaged so, with the archive's checksums made to match (the member is stored, not deflated):
  // the PNG itself fails, and the error still names the document.
  {
    auto member_at = [&](const std::string& signature, size_t name_at) {
      size_t at = kra.find(signature);
      while (at != std::string::npos && kra.compare(at + name_at, 15, "mergedimage.png") != 0) at = kra.find(signature, at + 4);
      return at;
    };
    const size_t local = member_at(std::string("PK\x03\x04", 4), 30), central = member_at(std::string("PK\x01\x02", 4), 46);
    ASSERT_NE(local, std::string::npos);
    ASSERT_NE(central, std::string::npos);
    auto u16 = [&](size_t i) { return size_t(uint8_t(kra[i])) | size_t(uint8_t(kra[i + 1])) << 8; };
    const size_t data = local + 30 + u16(local + 26) + u16(local + 28), size = u16(local + 18) | u16(local + 20) << 16;
    const uLong crc = ::crc32(0, reinterpret_cast<const Bytef*>(kra.data() + data), static_cast<uInt>(size));
    for (size_t k = 0; k < 4; ++k) kra[local + 14 + k] = kra[central + 16 + k] = static_cast<char>((crc >> (8 * k)) & 0xff);
    expect_refused(dir.write("undecodable.kra", kra), "undecodable.kra: its mergedimage.png: cannot decode the .png image: ");
  }
  // One whose picture says it holds 4 GB (in its local header and the central directory, as a zip
  // bomb's would): refused before room is made for it.
  std::string bomb = test::read(kData + "scans/three.kra");
  for (const auto& [signature, name_at, size_at] : {std::tuple{std::string("PK\x03\x04", 4), 30, 22}, std::tuple{std::string("PK\x01\x02", 4), 46, 24}}) {
    size_t at = bomb.find(signature);
    while (at != std::string::npos && bomb.compare(at + name_at, 15, "mergedimage.png") != 0) at = bomb.find(signature, at + 4);
    ASSERT_NE(at, std::string::npos);
    bomb.replace(at + size_at, 4, std::string("\xf0\xff\xff\xff", 4));
  }
  expect_refused(dir.write("huge.kra", bomb),
                 "huge.kra: the archive is damaged (its mergedimage.png says it holds 4294967280 bytes, more than the 1 GiB a picture of a "
                 "sketch could); export a PNG");
  expect_refused(dir.write("other.kra", test::read(kData + "scans/three.ora")),
                 "other.kra: not a Krita document (its mimetype is 'image/openraster', not 'application/x-krita')");
}

TEST(LoadSketch, ReadsAPhotoshopFileFromItsLayersWhereItHasNoPictureOfThemTogether) {
  // Saved without Maximize Compatibility, a Photoshop file's picture of its layers together is
  // white, and the drawing is in its layers alone (three_layers.psd, tests/data/scans/make_scans.sh):
  // it reads from them as Photoshop shows them, as the PNG reads (the format test above), though a
  // hidden group holds a dark photo, a hidden layer dark notes on top, and a paper tint is
  // multiplied over all. (It read as blank paper, "one flat tone".) The picture is Photoshop's:
  // the paper white under the tint at half opacity, the strokes black under it (multiplied), and
  // the hidden boxes' outlines not there.
  const render::Image shown = read_photoshop(kData + "scans/three_layers.psd");
  ASSERT_EQ(shown.width, 240);
  ASSERT_EQ(shown.height, 160);
  auto at = [&](int x, int y, int k) { return shown.pixels[(static_cast<size_t>(y) * shown.width + x) * shown.channels + k]; };
  const float tint[3] = {250, 240, 215};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(at(120, 20, k), (255 + tint[k]) / 2 / 255, 0.01) << "paper, channel " << k;
    EXPECT_LT(at(18, 80, k), 0.02) << "the circle's stroke, channel " << k;
    EXPECT_NEAR(at(9, 20, k), (255 + tint[k]) / 2 / 255, 0.01) << "the hidden group's box, channel " << k;
    EXPECT_NEAR(at(228, 20, k), (255 + tint[k]) / 2 / 255, 0.01) << "the hidden layer's box, channel " << k;
  }
  EXPECT_FLOAT_EQ(at(120, 20, shown.alpha), 1.0f);
  // With the strokes' layer mask on (over the triangle, 0 there), the triangle is hidden as
  // Photoshop hides it: the circle and the square are read, where they were. (A mask was an error.)
  const auto [masked, masked_log] = vectors_left_to_right(kData + "scans/three_masked.psd");
  const auto [unmasked, unmasked_log] = vectors_left_to_right(kData + "scans/three_layers.psd");
  ASSERT_EQ(masked.size(), 2u) << masked_log;
  ASSERT_EQ(unmasked.size(), 3u) << unmasked_log;
  expect_same_shapes(masked, {unmasked[0], unmasked[1]}, 0.5, 0.01, 0.05, "three_masked.psd");
  // The strokes' layer clipped to the one below cannot be composited here; the error names the
  // layer, in its Unicode name.
  const SketchRun clipped = load(kData + "scans/three_clipped.psd", "anatomy = \"none\", fit = \"none\"");
  EXPECT_FALSE(clipped.ok);
  EXPECT_NE(clipped.log.find("three_clipped.psd: layer \"\u00c9bauche\" is clipped to the layer below it (a clipping mask), which is "
                             "not read; the file has no picture of its layers together, which Photoshop saves with Maximize "
                             "Compatibility on: save it so, hide or merge that layer, or export a PNG"),
            std::string::npos)
      << clipped.log;
  // Nor can its paper tint be, in Overlay: named as the Layers panel names it.
  const std::string whole = test::read(kData + "scans/three_layers.psd");
  TempDir dir;
  std::string overlay = whole;
  overlay.replace(overlay.find("8BIMmul "), 8, "8BIMover");
  expect_refused(dir.write("overlay.psd", overlay),
                 "overlay.psd: layer \"paper tint\" blends in the mode Overlay, which is not read (Normal, Multiply, Screen, Darken and "
                 "Lighten are); the file has no picture");
  // Some versions of Photoshop mark a group's bounds as "lsdk", not "lsct": the same file so marked
  // reads the same, its hidden group still hidden.
  std::string lsdk = whole;
  for (size_t at = lsdk.find("8BIMlsct"); at != std::string::npos; at = lsdk.find("8BIMlsct", at)) lsdk.replace(at + 4, 4, "lsdk");
  const auto [nested, nested_log] = vectors_left_to_right(dir.write("lsdk.psd", lsdk));
  EXPECT_EQ(nested.size(), 3u) << nested_log;
  // Cut short among its layer records, it is named as damaged, not read as blank or in part.
  expect_refused(dir.write("cut.psd", whole.substr(0, 400)),
                 "cut.psd: the Photoshop file is cut short or damaged (its layers cannot be read); export a PNG");
  // A layer record whose box is upside down, and one whose pixels are said to reach past the end
  // of the file: refused before any layer is read (found by fuzzing: 6.4 GB and 18 s for a file
  // of 24 KB). The first record is at byte 104, its box (top, left, bottom, right) first.
  for (const auto& [name, at, bytes] : {std::tuple{"upside_down.psd", size_t(104 + 8), std::string("\xff\xff\xff\x00", 4)},
                                        std::tuple{"past_end.psd", size_t(104 + 16 + 2 + 2), std::string("\x7f\x00\x00\x00", 4)}}) {
    std::string damaged = whole;
    damaged.replace(at, 4, bytes);
    expect_refused(dir.write(name, damaged),
                   std::string(name) + ": the Photoshop file is cut short or damaged (its layers cannot be read); export a PNG");
  }
  // Its header saying more rows than a .psd holds: refused before room is made for them (found
  // by fuzzing: 3.3 GB and 11 s for a file of 12 KB).
  std::string tall = whole;
  tall.replace(14, 4, std::string("\x00\x0d\x00\xa0", 4));  // 852,128 rows
  expect_refused(dir.write("tall.psd", tall),
                 "tall.psd: the Photoshop document says it is 240 x 852128 pixels, beyond what a .psd holds (30,000 a side); is the file "
                 "damaged?");
}

TEST(LoadSketch, ReadsAPhotoWithAShadowAcrossThePage) {
  // A phone's photo of a sketch: the page lit from the left, its right edge at 30% of the left's
  // brightness, so that the paper there is darker than the ink is on the left. Every shape comes
  // back whole, where it was drawn (one threshold for the whole image found none: "no closed
  // strokes").
  render::Canvas canvas(500, 500, {0, 0}, {100, 100});
  canvas.fill_rect(0, 0, 500, 500, {0.9f, 0.88f, 0.84f});
  const render::Color pen{0.12f, 0.1f, 0.1f};
  const auto chest = ellipse(40, 45, 22, 30, 0), arm = ellipse(66, 52, 8, 28, 0.5), head = ellipse(40, 88, 9, 9, 0),
             hand = ellipse(88, 14, 7, 9, 0);
  for (const auto* shape : {&chest, &arm, &head, &hand}) canvas.polyline(*shape, true, pen, 3);
  float* px = canvas.pixels();
  for (int y = 0; y < 500; ++y)
    for (int x = 0; x < 500; ++x)
      for (int c = 0; c < 3; ++c) px[(y * 500 + x) * 3 + c] *= float(1.0 - 0.7 * x / 499.0);
  auto r = load_scan(canvas);
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.vectors->items.size(), 4u);
  for (const auto* shape : {&chest, &arm, &head, &hand}) {
    const Traced t = traced(*r.vectors, canvas, *shape);
    ASSERT_TRUE(t.found) << "nothing near " << t.at.x << ", " << t.at.y;
    EXPECT_NEAR(t.found->height, t.drawn.height, 0.06 * t.drawn.height);
  }
}

TEST(LoadSketch, AScanWhereManyStrokesCrossAtOnePointIsAnswered) {
  // Fourteen circles drawn through one point: 27 stroke ends meet in one junction there (one
  // thinned away). Every way of pairing them was tried, some 10^14 (ten circles, 20 ends, took
  // 19 s), and such a scan never answered: a scribble found by fuzzing ran past five minutes.
  // Now it answers at once, with the known limit of tracing (sketch-input.md): circles crossing
  // each other this often leave strokes that cannot be followed apart, and the error names where
  // they are. (For a while one circle was followed into another as a figure of eight through
  // the point, filled into its larger lobe: 13 circles read, and the 14th lost without a word.)
  render::Canvas canvas(800, 800, {0, 0}, {100, 100});
  canvas.fill_rect(0, 0, 800, 800, {1, 1, 1});
  for (int k = 0; k < 14; ++k) {
    const double a = M_PI * k / 14;
    canvas.polyline(ellipse(50 + 25 * std::cos(a), 35 + 25 * std::sin(a), 25, 25, 0), true, {0, 0, 0}, 2);
  }
  auto r = load_scan(canvas);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(std::regex_search(r.log, std::regex(R"(scan\.png: (open stroke near|the strokes around) pixel \(\d+, \d+\))"))) << r.log;
}

TEST(LoadSketch, ReadsARasterScanWithTouchingStrokes) {
  // A head resting on a neck, a neck on a chest: strokes that touch without crossing.
  render::Canvas canvas(400, 600, {0, 0}, {60, 90});
  canvas.fill_rect(0, 0, 400, 600, {1, 1, 1});
  const render::Color pen{0, 0, 0};
  canvas.polyline(ellipse(30, 75, 10, 12, 0), true, pen, 3);
  canvas.polyline({{26, 63}, {34, 63}, {34, 53}, {26, 53}}, true, pen, 3);
  canvas.polyline(ellipse(30, 33, 18, 20, 0), true, pen, 3);
  auto r = load_scan(canvas);
  ASSERT_TRUE(r.ok) << r.log;
  ASSERT_EQ(r.vectors->items.size(), 3u);
  // With no anatomy a near-round part may take either axis: compare its larger extent.
  std::vector<double> heights;
  for (const auto& v : r.vectors->items) heights.push_back(std::max(v.vector.height, v.vector.width));
  std::sort(heights.begin(), heights.end());
  const double scale = canvas.to_pixel({1, 0}).x - canvas.to_pixel({0, 0}).x;
  EXPECT_NEAR(heights[0], 10 * scale, 0.1 * 10 * scale);   // the neck (10 tall, 8 wide)
  EXPECT_NEAR(heights[1], 24 * scale, 0.08 * 24 * scale);  // the head
  EXPECT_NEAR(heights[2], 40 * scale, 0.08 * 40 * scale);  // the chest
}

// The shipped sketches drawn as scans: each part's outline from the SVG, stroked in black on
// white `pixels` tall, each part read back from the picture. With `grain`, as a phone's photo of
// the page: the paper lit from the left (its right edge at 30% of the left's brightness), the
// ink a dark grey, and noise of that standard deviation on every pixel.

struct ScannedSketch {
  SketchRun svg, scan;
  std::map<std::string, double> iou;  // per part, the scanned outline against the SVG's
};
ScannedSketch scan_of(const std::string& name, int pixels, int pen, double grain = 0, bool squared_paper = false) {
  ScannedSketch r;
  r.svg = load(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/" + name + ".svg");
  if (!r.svg.ok) return r;
  Vec2 lo(1e300), hi(-1e300);
  for (const auto& item : r.svg.outlines->items)
    for (const auto& q : item.points) lo = glm::min(lo, q), hi = glm::max(hi, q);
  const int width = static_cast<int>(pixels * (hi.x - lo.x) / (hi.y - lo.y)) + 1;
  render::Canvas canvas(width, pixels, lo, hi);
  canvas.fill_rect(0, 0, width, pixels, {1, 1, 1});
  if (squared_paper)  // a pale blue grid every 10 units (2 cm on a figure drawn on A4)
    for (double u = 10 * std::floor(std::min(lo.x, lo.y) / 10); u < std::max(hi.x, hi.y); u += 10) {
      canvas.line({u, lo.y}, {u, hi.y}, {0.66f, 0.78f, 0.91f});
      canvas.line({lo.x, u}, {hi.x, u}, {0.66f, 0.78f, 0.91f});
    }
  for (const auto& item : r.svg.outlines->items) canvas.polyline(item.points, true, {0, 0, 0}, pen);
  if (grain > 0) {
    std::mt19937 random(1);
    std::normal_distribution<double> noise(0, grain);
    float* px = canvas.pixels();
    for (int y = 0; y < pixels; ++y)
      for (int x = 0; x < width; ++x)
        for (int c = 0; c < 3; ++c) {
          float& v = px[(static_cast<size_t>(y) * width + x) * 3 + c];
          const double paper = 0.9 * (1 - 0.7 * x / double(width)), ink = 0.15;
          v = static_cast<float>(std::clamp(ink + (paper - ink) * v + noise(random), 0.0, 1.0));
        }
  }
  TempDir dir;
  const std::string png = dir.file(name + ".png");
  graph::write_file_atomically(png, canvas.png());
  r.scan = load(png);
  if (!r.scan.ok) return r;
  // The scan's outlines are in pixels, y up: back to the SVG's units through the canvas's map.
  const Vec2 o = canvas.to_pixel({0, 0});
  const double scale = canvas.to_pixel({1, 0}).x - o.x;
  std::map<std::string, const std::vector<Vec2>*> drawn;
  for (const auto& item : r.svg.outlines->items) drawn[item.name] = &item.points;
  for (const auto& item : r.scan.outlines->items) {
    std::vector<Vec2> back;
    for (const auto& q : item.points) back.push_back({(q.x - o.x) / scale, (q.y + o.y) / scale});
    if (drawn.count(item.name)) r.iou[item.name] = deform::polygon_iou(back, *drawn[item.name]);
  }
  return r;
}

// Every part of a scan read at IoU more than `least` with its SVG outline, and their mean more
// than `mean`.
void expect_parts_read(const ScannedSketch& s, double least, double mean, const std::string& what) {
  EXPECT_EQ(s.iou.size(), 16u) << what;
  double sum = 0;
  for (const auto& [part, iou] : s.iou) {
    EXPECT_GT(iou, least) << what << ": " << part;
    sum += iou;
  }
  if (!s.iou.empty()) {
    EXPECT_GT(sum / double(s.iou.size()), mean) << what;
  }
}

TEST(LoadSketch, AScanOnSquaredPaperReadsAsOnWhite) {
  // A sketch drawn on graph paper: the pale grid crosses every outline, and is not ink.
  for (const char* name : {"heroic", "posed"}) {
    const ScannedSketch s = scan_of(name, 1300, 4, 0, true);
    ASSERT_TRUE(s.svg.ok) << s.svg.log;
    ASSERT_TRUE(s.scan.ok) << name << ": " << s.scan.log;
    expect_parts_read(s, 0.9, 0, name);
  }
}

TEST(LoadSketch, AScanOfAShippedSketchReadsAsItsSvg) {
  // A figure sketched as an artist blocks one in: an arm's outline across the chest's corners and
  // over the forearm's top, the chest's bottom just above the abdomen's top, a hand over the
  // wrist, the thighs crossing. Each of the 16 parts is identified from the scan's layout, and
  // each outline is where the SVG draws it. (Before, strokes through the corners paired with the
  // wrong strokes there: none of the three sketches read, at any size.)
  for (const char* name : {"heavy", "heroic", "posed"})
    for (const auto& [pixels, pen] : {std::pair{1300, 4}, std::pair{2000, 6}}) {
      const ScannedSketch s = scan_of(name, pixels, pen);
      ASSERT_TRUE(s.svg.ok) << s.svg.log;
      ASSERT_TRUE(s.scan.ok) << name << " at " << pixels << " pixels: " << s.scan.log;
      // Where two parts' sides run on from each other and their lines across lie close, the
      // lines can go to either: the heavy build's chest and abdomen (0.945 and 0.92). Every other
      // part reads at 0.96-0.99.
      expect_parts_read(s, 0.9, 0.96, std::string(name) + " at " + std::to_string(pixels) + " pixels");
    }
}

TEST(LoadSketch, AScanOfFilledShapesSaysSo) {
  // Parts painted as filled shapes, not outlined: their centrelines would be their middles.
  render::Canvas canvas(400, 600, {0, 0}, {60, 90});
  canvas.fill_rect(0, 0, 400, 600, {1, 1, 1});
  canvas.fill_rect(150, 40, 250, 160, {0.3f, 0.3f, 0.3f});
  canvas.fill_rect(100, 180, 300, 420, {0.3f, 0.3f, 0.3f});
  const auto r = load_scan(canvas);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(std::regex_search(r.log, std::regex(R"(scan\.png: the ink is \d+ pixels thick \(\d+% of the picture's shorter side\), as where parts are filled in)"))) << r.log;
}

TEST(LoadSketch, ReadsLightStrokesOnADarkCanvasAndADimPhotosDarkStrokes) {
  // Chalk on a blackboard, or a drawing program's dark theme: light strokes on a dark canvas read
  // as dark strokes on paper do (they read as ink filling the picture). A photo in poor light, its
  // paper darker than mid-grey and its ink darker still, is still dark strokes on paper; and so is
  // a sketch on white paper over a pale fill that covers most of it, where the paper is the
  // lighter side of the picture's median tone (the fill's).
  const auto chest = ellipse(40, 45, 22, 30, 0), arm = ellipse(66, 52, 8, 28, 0.5), head = ellipse(40, 88, 9, 9, 0),
             hand = ellipse(88, 14, 7, 9, 0);
  struct Case {
    float canvas_tone, pen_tone;
    bool pale_fill;
  };
  for (const auto& [canvas_tone, pen_tone, pale_fill] : {Case{0.12f, 0.92f, false}, Case{0.38f, 0.08f, false}, Case{1, 0.1f, true}}) {
    render::Canvas canvas(500, 500, {0, 0}, {100, 100});
    canvas.fill_rect(0, 0, 500, 500, {canvas_tone, canvas_tone, canvas_tone});
    if (pale_fill) canvas.fill_rect(20, 20, 440, 440, {0.85f, 0.85f, 0.85f});
    for (const auto* shape : {&chest, &arm, &head, &hand}) canvas.polyline(*shape, true, {pen_tone, pen_tone, pen_tone}, 3);
    auto r = load_scan(canvas);
    ASSERT_TRUE(r.ok) << "canvas " << canvas_tone << ", pen " << pen_tone << ": " << r.log;
    ASSERT_EQ(r.vectors->items.size(), 4u) << "canvas " << canvas_tone;
    for (const auto* shape : {&chest, &arm, &head, &hand}) {
      const Traced t = traced(*r.vectors, canvas, *shape);
      ASSERT_TRUE(t.found) << "canvas " << canvas_tone << ": nothing near " << t.at.x << ", " << t.at.y;
      EXPECT_NEAR(t.found->height, t.drawn.height, 0.06 * t.drawn.height) << "canvas " << canvas_tone;
    }
  }
}

TEST(LoadSketch, AGrainyPhotoOfAShippedSketchReads) {
  // A phone's photo in poor light: noise of 0.04 on every pixel, the page's far side at 30% of
  // its near side's brightness. Each speck of noise thinned to a stroke of its own that could not
  // be closed, and the scan failed naming one of them; now a grainy picture is blurred first, as
  // much as its grain needs (a clean one not at all), and ink too small to be a part is dropped.
  // With twice the noise, the grain is blurred away before the paper's brightness is found (the
  // brightest of each block, which grain lifts, and by more against the dark side, which then
  // read as ink: heavy.svg's strokes "could not be followed apart" there).
  for (const double grain : {0.04, 0.08})
    for (const char* name : {"heavy", "posed"}) {
      const ScannedSketch s = scan_of(name, 2000, 6, grain);
      ASSERT_TRUE(s.scan.ok) << name << " with noise " << grain << ": " << s.scan.log;
      expect_parts_read(s, 0.85, 0.95, std::string(name) + " with noise " + std::to_string(grain));
    }
}

// The error for a bad sketch: the run fails and the log names the element and the part.
TEST(LoadSketch, AReferenceLayerHiddenAsIllustratorHidesItIsNotRead) {
  // A shipped sketch saved as Illustrator saves it, with the character traced over kept in a
  // layer hidden by a class in the file's <style>: the 16 parts read as from the sketch alone,
  // and a warning says what was left out and why. (It was read as outlines: "more outlines than
  // the anatomy has parts".)
  std::string svg = test::read(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heroic.svg");
  const size_t root_end = svg.find('>', svg.find("<svg")) + 1;
  svg.insert(root_end, "\n<style type=\"text/css\">.st0{fill:none;stroke:#000000;}.st1{display:none;}\n"
                       ".st2{display:inline;}\ng.ref > ellipse { display: none }</style>");
  svg.insert(svg.rfind("</svg>"), "<g id=\"Trace\" class=\"st1\"><g class=\"st2\"><ellipse cx=\"100\" cy=\"200\" rx=\"30\" ry=\"60\"/>"
                                  "<rect x=\"10\" y=\"10\" width=\"20\" height=\"30\"/></g></g>\n");
  TempDir dir;
  const SketchRun hidden = load(dir.write("illustrator.svg", svg));
  const SketchRun plain = load(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/sketches/heroic.svg");
  ASSERT_TRUE(hidden.ok) << hidden.log;
  ASSERT_TRUE(plain.ok) << plain.log;
  ASSERT_EQ(hidden.outlines->items.size(), 16u);
  for (size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(hidden.outlines->items[i].name, plain.outlines->items[i].name);
    EXPECT_EQ(hidden.outlines->items[i].points, plain.outlines->items[i].points) << plain.outlines->items[i].name;
  }
  EXPECT_NE(hidden.log.find("<g id=\"Trace\" class=\"st1\"> on line "), std::string::npos) << hidden.log;
  EXPECT_NE(hidden.log.find("is hidden (display:none by the <style> rule `.st1` on line 6), so its shapes are not read"),
            std::string::npos) << hidden.log;
  // A rule it cannot match is named with its line, not silently taken as hiding nothing.
  EXPECT_NE(hidden.log.find("illustrator.svg:8: the <style> rule `g.ref > ellipse` sets display or visibility"), std::string::npos)
      << hidden.log;
}

std::string failure(const std::string& svg_body, const std::string& args = "fit = \"none\"") {
  TempDir dir;
  const std::string svg = dir.write("bad.svg", svg_body);
  auto r = load(svg, args);
  EXPECT_FALSE(r.ok);
  return r.log;
}

TEST(LoadSketch, BadInputsNameTheElementAndThePart) {
  const std::string full = test::read(kData + "standing_labelled.svg");
  // A missing part: drop the element labelled "Neck".
  std::string missing = full;
  const size_t at = missing.find("inkscape:label=\"Neck\"");
  ASSERT_NE(at, std::string::npos);
  const size_t s = missing.rfind("<path", at), e = missing.find("/>", at) + 2;
  missing.erase(s, e - s);
  EXPECT_NE(failure(missing).find("bad.svg: the sketch has no outline for the part neck: anatomy 'humanoid16' takes one closed outline for each of its parts; draw it"), std::string::npos) << failure(missing);
  // Or hidden (turned off in Inkscape): the failure says so beside the missing part.
  std::string neck_off = full;
  const std::string neck = "inkscape:label=\"Neck\" style=\"";
  ASSERT_NE(neck_off.find(neck), std::string::npos);
  neck_off.replace(neck_off.find(neck), neck.size(), neck + "display:none;");
  const std::string hidden = failure(neck_off);
  EXPECT_NE(hidden.find("inkscape:label=\"Neck\"> on line "), std::string::npos) << hidden;
  EXPECT_NE(hidden.find("is hidden (display:none), so its shapes are not read"), std::string::npos) << hidden;
  EXPECT_NE(hidden.find("no outline for the part neck"), std::string::npos) << hidden;

  // Two outlines claiming one part.
  std::string twice = full;
  twice.replace(twice.find("inkscape:label=\"Neck\""), 21, "inkscape:label=\"Head\"");
  const std::string t = failure(twice);
  EXPECT_NE(t.find("part 'head' is already drawn by"), std::string::npos) << t;
  EXPECT_NE(t.find("bad.svg:"), std::string::npos) << t;

  const std::string zero = failure("<svg><polygon id=\"flat\" points=\"0,0 10,0 20,0\"/></svg>", "anatomy = \"none\", fit = \"none\"");
  EXPECT_NE(zero.find("<polygon id=\"flat\">: the outline encloses no area"), std::string::npos) << zero;
  EXPECT_NE(zero.find("bad.svg:1"), std::string::npos) << zero;

  const std::string bow = failure("<svg>\n<polygon id=\"head\" points=\"0,0 10,10 10,0 0,20\"/></svg>", "fit = \"none\"");
  EXPECT_NE(bow.find("bad.svg:2 <polygon id=\"head\"> (part 'head'): the outline crosses itself"), std::string::npos) << bow;

  const std::string wide = failure("<svg><path id=\"c\" d=\"M 0 0 L 100 0 L 100 100 L 60 100\"/></svg>", "anatomy = \"none\", fit = \"none\"");
  EXPECT_NE(wide.find("<path id=\"c\">: the stroke is open and its ends are"), std::string::npos) << wide;
  EXPECT_NE(wide.find("too wide a gap to close"), std::string::npos) << wide;

  EXPECT_NE(failure("<svg><text>hello</text></svg>").find("the SVG has no shapes"), std::string::npos);
  // A scan placed in an SVG and saved, with nothing drawn over it: said so, with what to do.
  const std::string picture = failure("<svg>\n<image id=\"scan\" href=\"scan.png\" width=\"100\" height=\"200\"/></svg>");
  EXPECT_NE(picture.find("bad.svg: the SVG has no shapes, only a picture (<image id=\"scan\"> on line 2): draw the outlines over it"),
            std::string::npos) << picture;
  // Everything in a layer turned off in Inkscape: said so, not "no shapes".
  const std::string off = failure("<svg>\n<g id=\"layer1\" inkscape:label=\"Sketch\" style=\"display:none\"><circle r=\"3\"/></g></svg>");
  EXPECT_NE(off.find("bad.svg: nothing in the SVG is drawn: <g id=\"layer1\" inkscape:label=\"Sketch\"> on line 2 is hidden"),
            std::string::npos) << off;
  EXPECT_NE(failure("").find("bad.svg: the file is empty"), std::string::npos) << failure("");
  EXPECT_NE(failure("<svg><path d=").find("not valid XML"), std::string::npos);
  // An unreadable file: the run fails naming it.
  auto missing_file = load("/nonexistent/sketch.svg");
  EXPECT_FALSE(missing_file.ok);
  EXPECT_NE(missing_file.log.find("/nonexistent/sketch.svg: no such file"), std::string::npos) << missing_file.log;
  EXPECT_NE(failure("<html/>").find("not an SVG file"), std::string::npos);
  // More outlines than parts, each named.
  std::string extra = full;
  extra.insert(extra.find("</g>"), "<circle id=\"stray\" cx=\"400\" cy=\"10\" r=\"3\"/>");
  const std::string x = failure(extra);
  EXPECT_NE(x.find("more outlines than the anatomy 'humanoid16' has parts"), std::string::npos) << x;
  EXPECT_NE(x.find("<circle id=\"stray\">"), std::string::npos) << x;
  // A page of many shapes names the first few, not every one.
  std::string page = "<svg>";
  for (int k = 0; k < 400; ++k) page += "<circle cx=\"" + std::to_string(k * 10) + "\" cy=\"0\" r=\"3\"/>";
  const std::string many = failure(page + "</svg>");
  EXPECT_NE(many.find("400 unlabelled for 16 unnamed parts ("), std::string::npos) << many;
  EXPECT_NE(many.find("bad.svg:1 <circle>, "), std::string::npos) << many;
  EXPECT_NE(many.find(" and 392 more)"), std::string::npos) << many;
  EXPECT_LT(many.size(), 1500u);
}

TEST(LoadSketch, UnknownAnatomyIsAGraphError) {
  auto r = load(kData + "standing_labelled.svg", "anatomy = \"humanoid61\"");
  EXPECT_NE(r.log.find("no shipped anatomy named 'humanoid61'"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("did you mean 'humanoid16'?"), std::string::npos) << r.log;
}

}  // namespace
}  // namespace scaffold::sketch
