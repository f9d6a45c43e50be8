// scaffold — tests. SPDX-License-Identifier: MIT
// The `scaffold` binary end to end: exit codes, messages, the example graphs, concurrent runs on
// one cache, `set`, `deps`, and docs/nodes.md kept true to the schemas.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <fstream>
#include <sstream>
#include <thread>
#include <tuple>

#include "nodes/deform/rig.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/props.h"
#include "nodes/render/image_plugin.h"
#include "test_util.h"

extern char** environ;

namespace scaffold::test {
namespace {
namespace fs = std::filesystem;

const std::string kHuman = "/usr/share/assimp/models/Collada/human.zae";
const std::string kFixit = "/usr/share/assimp/models/IQM/mrfixit.iqm";

class Cli : public ::testing::Test {
 protected:
  TempDir dir;
  std::string cache() const { return "--cache " + quote(dir.file("cache")); }
  std::string graph(const std::string& text, const std::string& name = "g.graph") { return dir.write(name, text); }
  // mrfixit.iqm, which faces +x in its file, read so, and the lines after it.
  std::string fixit_graph(const std::string& lines) {
    return graph("format = 1\nmesh = LoadMesh(path = \"" + kFixit + "\", forward = \"+x\")\n" + lines);
  }
  // Runs `g`, which must fail at `line` in `node` with `message`, writing nothing at `unwritten`.
  void expect_node_error(const std::string& g, int line, const std::string& node, const std::string& message, const std::string& unwritten) {
    auto r = scaffold("run " + quote(g) + " " + cache());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(g + ":" + std::to_string(line) + ":1: error: " + node), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file(unwritten)));
  }
  // Runs `g`, which succeeds, and returns what it said; the unnamed SaveMesh at `line` said of
  // `file` (in the test's folder) that it cannot hold `what`.
  std::string expect_save_says(const std::string& g, int line, const std::string& file, const std::string& what) {
    auto r = scaffold("run " + quote(g) + " " + cache());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string at = std::to_string(line);
    EXPECT_NE(r.err.find(g + ":" + at + ":1: warning: SaveMesh 'SaveMesh@" + at + "': " + dir.file(file) + ": " + what), std::string::npos) << r.err;
    return r.err;
  }
  std::string convert_graph(const std::string& out = "out/human.glb") {
    return graph("format = 1\n# convert\nmesh = LoadMesh(path = \"" + kHuman + "\")\nSaveMesh(mesh = mesh, path = \"" + out + "\")\n");
  }
};

// What a `kill -9` left beside an output (a temporary of a process now gone) is removed by the
// next run's write of that output.
TEST_F(Cli, AKilledRunsTemporaryGoesWithTheNextRun) {
  const std::string g = convert_graph();
  const pid_t gone = ::fork();
  ASSERT_GE(gone, 0);
  if (gone == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(gone, nullptr, 0), gone);
  const std::string stale = dir.write("out/human.glb.tmp." + std::to_string(gone) + ".0.17", "half a file");
  fs::last_write_time(stale, fs::file_time_type::clock::now() - std::chrono::minutes(5));
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("out/human.glb")));
  EXPECT_FALSE(fs::exists(stale));
}

TEST_F(Cli, RunsTheConvertGraphAndRerunsFromTheCache) {
  const std::string g = convert_graph();
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string out = dir.file("out/human.glb");
  ASSERT_TRUE(fs::exists(out));
  expect_valid_gltf(out);
  const auto before = mtime_ns(out);
  auto again = scaffold("run " + quote(g) + " " + cache() + " --explain");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("mesh: cached"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("SaveMesh@4: cached"), std::string::npos) << again.err;
  EXPECT_EQ(mtime_ns(out), before);
  // Progress lines are for terminals only: none in a log.
  EXPECT_EQ(again.err.find('\r'), std::string::npos);
}

TEST_F(Cli, GraphErrorsExitTwoAndWriteNothing) {
  const std::string g = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\", upp = \"+y\")\nSaveMesh(mesh = mesh, path = \"x.glb\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(g + ":2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("parameter 'upp' does not exist; did you mean 'up'?"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was run"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("x.glb")));
  EXPECT_EQ(scaffold("check " + quote(g)).exit_code, 2);
}

TEST_F(Cli, NodeFailureExitsOneAndNamesTheNodeAndLine) {
  const std::string g = graph("format = 1\n\nmesh = LoadMesh(path = \"nope.obj\")\nSaveMesh(mesh = mesh, path = \"x.glb\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(g + ":3:1: error: LoadMesh 'mesh' failed: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nope.obj: no such file\n"), std::string::npos) << r.err;
  // A typo, or another case than the disk's (a graph written on Windows): the near name; a folder
  // that is not there, said.
  dir.write("hero_skin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  dir.write("Villain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string typo = graph("format = 1\na = LoadMesh(path = \"hero_skn.obj\")\nb = LoadMesh(path = \"villain.obj\")\n"
                                 "c = LoadMesh(path = \"meshes/x.obj\")\nSaveMesh(mesh = a, path = \"a.glb\")\n"
                                 "SaveMesh(mesh = b, path = \"b.glb\")\nSaveMesh(mesh = c, path = \"c.glb\")\n");
  r = scaffold("run " + quote(typo) + " " + cache());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("hero_skn.obj: no such file; did you mean 'hero_skin.obj'?"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("villain.obj: no such file; did you mean 'Villain.obj'?"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("meshes/x.obj: no such file (its folder " + dir.file("meshes") + " is not there either)"), std::string::npos) << r.err;
}

// A hand-edited vectors file with a part's name misspelt: the deformers name the part that has no
// vector and the file's name for it that is no part ("abdomn"), as a did-you-mean.
TEST_F(Cli, AVectorsFilesMisspeltPartIsNamedWithThePartItLacks) {
  const std::string src = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/";
  std::string vectors = read(src + "vectors/raised_arm.json");
  ASSERT_NE(vectors.find("\"abdomen\""), std::string::npos);
  vectors.replace(vectors.find("\"abdomen\""), 9, "\"abdomn\"");
  dir.write("typo.json", vectors);
  const std::string g = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\")\nparts = Segment(mesh = mesh, anatomy = \"humanoid16\")\n"
                              "hulls = Hull(mesh = mesh, parts = parts)\nsource = FitVector(outlines = hulls)\n"
                              "target = LoadVectors(path = \"typo.json\")\nzones = ZoneRules(path = \"humanoid16\", anatomy = \"humanoid16\")\n"
                              "posed = StWarp(mesh = mesh, parts = parts, source = source, target = target, zones = zones)\n"
                              "base = SkinBaseline(mesh = mesh, parts = parts, source = source, target = target)\n"
                              "SaveMesh(mesh = posed, path = \"out/posed.glb\")\nSaveMesh(mesh = base, path = \"out/base.glb\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  EXPECT_EQ(r.exit_code, 1);
  const std::string said = "part 'abdomen' has no target vector; the target has one for 'abdomn', which is no part of the mesh: did you mean 'abdomen'?";
  EXPECT_NE(r.err.find(g + ":8:1: error: StWarp 'posed' failed: " + said), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(g + ":9:1: error: SkinBaseline 'base' failed: " + said), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("out/posed.glb")));
}

TEST_F(Cli, PartsGoIntoObjGroupsAndAFormatThatCannotHoldThemSaysSo) {
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"/usr/share/assimp/models/X/BCN_Epileptic.X\")\n"
                              "parts = Segment(mesh = mesh, method = \"skin\")\n"
                              "SaveMesh(mesh = mesh, parts = parts, path = \"out/bcn.obj\")\n"
                              "SaveMesh(mesh = mesh, parts = parts, path = \"out/bcn.fbx\")\n"
                              "cube = LoadMesh(path = \"/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf\")\n"
                              "SaveMesh(mesh = cube, path = \"out/cube.fbx\")\n"
                              "SaveMesh(mesh = cube, path = \"out/cube.ascii.fbx\", fbx = \"ascii\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(g + ":5:1: warning: SaveMesh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bcn.fbx: parts are not written to this format"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bcn.fbx: 1 animation"), std::string::npos) << "BCN's animation of its joints goes into the FBX: " << r.err;
  EXPECT_EQ(r.err.find("cube.fbx: 1 animation"), std::string::npos) << "a binary FBX keeps the face's keys: " << r.err;
  EXPECT_EQ(r.err.find("cube.ascii.fbx"), std::string::npos) << "an ASCII FBX keeps them too: " << r.err;
  // The OBJ's groups are the parts, so its three objects (torso, head, legs) are one, and said.
  EXPECT_NE(r.err.find("bcn.obj: the mesh's 3 objects are written as one, its groups the parts (without parts, an OBJ keeps each as an "
                       "object)"),
            std::string::npos) << r.err;
  const std::string obj = read(dir.file("out/bcn.obj"));
  for (const char* part : {"\ng head\n", "\ng forearm_l\n", "\ng foot_r\n"}) EXPECT_NE(obj.find(part), std::string::npos) << part;
  // --strict makes the lost parts fail the run.
  EXPECT_EQ(scaffold("run " + quote(g) + " " + cache() + " --strict").exit_code, 1);
}

TEST_F(Cli, AUnitlessFormatSaysItCannotHoldTheMeshsUnit) {
  // A character in centimetres (an FBX's UnitScaleFactor 1) written to OBJ: OBJ names no unit, and
  // Blender takes an OBJ's in metres, so SaveMesh says so; its .glb and FBX say the unit.
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"/usr/share/assimp/models/FBX/cubes_nonames.fbx\")\n"
                              "SaveMesh(mesh = mesh, path = \"out/cubes.obj\")\n"
                              "SaveMesh(mesh = mesh, path = \"out/cubes.glb\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("cubes.obj: the mesh's unit is 0.01 m (its file's), which this format cannot say; a reader that takes metres "
                       "shows it larger than it is"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("cubes.glb"), std::string::npos) << r.err;
}

TEST_F(Cli, AnObjOrFbxGoesWithItsTexturesAndARerunPutsBackOneDeleted) {
  const std::string models = "/usr/share/assimp/models/IQM/";
  const std::string g = fixit_graph("SaveMesh(mesh = mesh, path = \"out/fixit.obj\")\n"
                                    "SaveMesh(mesh = mesh, path = \"fbx/fixit.fbx\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read(dir.file("out/fixit.obj")).find("\nmtllib fixit.mtl\n"), std::string::npos);
  const std::string mtl = read(dir.file("out/fixit.mtl"));
  EXPECT_NE(mtl.find("map_Kd fixit_Body.jpg"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("map_Kd fixit_Head.jpg"), std::string::npos) << mtl;
  EXPECT_EQ(read(dir.file("out/fixit_Body.jpg")), read(models + "Body.jpg"));
  EXPECT_EQ(read(dir.file("out/fixit_Head.jpg")), read(models + "Head.jpg"));
  // The OBJ reads back with both textures, each on as many triangles as in the model; so does the
  // FBX, its textures beside it too.
  auto original = load_mesh(kFixit);
  for (const char* file : {"out/fixit.obj", "fbx/fixit.fbx"}) {
    auto back = load_mesh(dir.file(file));
    ASSERT_EQ(back->materials.size(), 2u) << file;
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(back->materials[k].base_texture.bytes, original->materials[k].base_texture.bytes) << file;
      EXPECT_EQ(std::count(back->triangle_materials.begin(), back->triangle_materials.end(), k),
                std::count(original->triangle_materials.begin(), original->triangle_materials.end(), k)) << file;
    }
  }
  EXPECT_EQ(read(dir.file("fbx/fixit_Head.jpg")), read(models + "Head.jpg"));
  // deps knows them from the run, for a build system.
  const std::string deps = scaffold("deps " + quote(g) + " " + cache()).out;
  for (const char* f : {"out/fixit.mtl", "out/fixit_Body.jpg", "fbx/fixit_Head.jpg"})
    EXPECT_NE(deps.find("write " + dir.file(f) + "\n"), std::string::npos) << f << " in\n" << deps;
  // A file beside the OBJ is checked on a rerun like the OBJ itself.
  fs::remove(dir.file("out/fixit_Head.jpg"));
  auto again = scaffold("run " + quote(g) + " " + cache() + " --explain");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("fixit_Head.jpg is missing"), std::string::npos) << again.err;
  EXPECT_EQ(read(dir.file("out/fixit_Head.jpg")), read(models + "Head.jpg"));
  // An OBJ whose path is a link into a game's assets is written there, and the .mtl and the
  // textures it names by file name go beside it there, not beside the link.
  fs::create_directories(dir.file("game/assets"));
  fs::create_directories(dir.file("linked"));
  fs::create_symlink(dir.file("game/assets/fixit.obj"), dir.file("linked/fixit.obj"));
  const std::string lg = fixit_graph("SaveMesh(mesh = mesh, path = \"linked/fixit.obj\")\n");
  auto linked = scaffold("run " + quote(lg) + " " + cache());
  ASSERT_EQ(linked.exit_code, 0) << linked.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir.file("linked/fixit.obj"))));
  EXPECT_EQ(read(dir.file("game/assets/fixit.obj")), read(dir.file("out/fixit.obj")));
  for (const char* f : {"fixit.mtl", "fixit_Body.jpg", "fixit_Head.jpg"}) {
    EXPECT_TRUE(fs::exists(dir.file(std::string("game/assets/") + f))) << f;
    EXPECT_FALSE(fs::exists(dir.file(std::string("linked/") + f))) << f;
  }
}

TEST_F(Cli, AnObjItsMtlAndItsTexturesAreReplacedTogetherOrNotAtAll) {
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8);
  dir.write("skin.png", png + "first");
  dir.write("a.mtl", "newmtl skin\nmap_Kd skin.png\n");
  dir.write("a.obj", "mtllib a.mtl\nv 0 0 0\nv 4 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n");
  const std::string g = graph("format = 1\nmesh = LoadMesh(path = \"a.obj\")\nSaveMesh(mesh = mesh, path = \"out/a.obj\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string mtl = read(dir.file("out/a.mtl"));
  ASSERT_EQ(read(dir.file("out/a_skin.png")), png + "first");
  // The texture and the material's name change, and the OBJ cannot be replaced (a folder stands
  // where it was): the run fails naming it, and the .mtl and the texture beside it are as the last
  // run left them, not new ones beside an old OBJ.
  dir.write("skin.png", png + "second");
  dir.write("a.mtl", "newmtl hide\nmap_Kd skin.png\n");
  dir.write("a.obj", "mtllib a.mtl\nv 0 0 0\nv 4 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl hide\nf 1/1 2/2 3/3\n");
  fs::remove(dir.file("out/a.obj"));
  dir.write("out/a.obj/keep", "a folder");
  auto failed = scaffold("run " + quote(g) + " " + cache());
  EXPECT_EQ(failed.exit_code, 1);
  EXPECT_NE(failed.err.find(dir.file("out/a.obj") + ": cannot replace"), std::string::npos) << failed.err;
  EXPECT_EQ(read(dir.file("out/a.mtl")), mtl);
  EXPECT_EQ(read(dir.file("out/a_skin.png")), png + "first");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.file("out"))) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"a.mtl", "a.obj", "a_skin.png"}));
  // With the folder gone, the three are written, the texture under its material's new name.
  fs::remove_all(dir.file("out/a.obj"));
  auto fixed = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_EQ(read(dir.file("out/a_hide.png")), png + "second");
  EXPECT_NE(read(dir.file("out/a.mtl")).find("newmtl hide\n"), std::string::npos) << read(dir.file("out/a.mtl"));
  EXPECT_NE(read(dir.file("out/a.obj")).find("usemtl hide"), std::string::npos);
}

TEST_F(Cli, NoTwoNodesWriteOneFile) {
  // A texture beside an OBJ is named after the OBJ and its material, which the graph does not
  // show: one that is another sink's picture, or another mesh's texture of that name, is refused
  // with the other node's line, not written over it.
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8);
  dir.write("skin.png", png + "one");
  dir.write("other.png", png + "two");
  dir.write("a.mtl", "newmtl skin\nmap_Kd skin.png\n");
  dir.write("b.mtl", "newmtl skin\nmap_Kd other.png\n");
  const std::string tri = "v 0 0 0\nv 4 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n";
  dir.write("a.obj", "mtllib a.mtl\n" + tri);
  dir.write("b.obj", "mtllib b.mtl\n" + tri);
  const std::string head = "format = 1\na = LoadMesh(path = \"a.obj\")\nb = LoadMesh(path = \"b.obj\")\n";
  // An OBJ and an FBX of one mesh share its texture file: that is allowed.
  auto shared = scaffold("run " + quote(graph(head + "SaveMesh(mesh = a, path = \"s/a.obj\")\nSaveMesh(mesh = a, path = \"s/a.fbx\")\n")) +
                         " " + cache());
  ASSERT_EQ(shared.exit_code, 0) << shared.err;
  EXPECT_EQ(read(dir.file("s/a_skin.png")), png + "one");
  // A picture where the texture would go.
  const std::string pictured = graph(head + "SaveMesh(mesh = a, path = \"p/a.obj\")\nRender(mesh = a, path = \"p/a_skin.png\")\n");
  auto r = scaffold("run " + quote(pictured) + " " + cache());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(pictured + ":4:1: error: SaveMesh 'SaveMesh@4' failed: " + dir.file("p/a_skin.png") +
                       " is also the output of Render 'Render@5' (" + pictured + ":5): give one of them another name"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("p/a.obj")));
  // Two meshes' textures of one name, in either order.
  const std::string two = graph(head + "SaveMesh(mesh = a, path = \"t/a.obj\")\nSaveMesh(mesh = b, path = \"t/a.fbx\")\n");
  auto both = scaffold("run " + quote(two) + " " + cache());
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.err.find(dir.file("t/a_skin.png") + " is also written, with other bytes, by SaveMesh 'SaveMesh@"), std::string::npos)
      << both.err;
  // The same through a linked folder: the picture in `pics`, the OBJ in `assets`, a link to it,
  // so that the texture would land on the picture.
  fs::create_directories(dir.file("pics"));
  fs::create_directory_symlink("pics", dir.file("assets"));
  const std::string linked = graph(head + "SaveMesh(mesh = a, path = \"assets/a.obj\")\nRender(mesh = a, path = \"pics/a_skin.png\")\n");
  auto l = scaffold("run " + quote(linked) + " " + cache());
  EXPECT_EQ(l.exit_code, 1);
  EXPECT_NE(l.err.find(dir.file("assets/a_skin.png") + " is also the output of Render 'Render@5' (" + linked + ":5) as " +
                       dir.file("pics/a_skin.png") + ": give one of them another name"),
            std::string::npos)
      << l.err;
  EXPECT_FALSE(fs::exists(dir.file("pics/a.obj")));
}

TEST_F(Cli, SaveMeshWritesAnObjInTheAxesLoadMeshReadItIn) {
  // mrfixit faces +x in its file: read so, reshaped, and written back so, it stands where it stood.
  const std::string g = fixit_graph("SaveMesh(mesh = mesh, path = \"out/fixit.obj\", forward = \"+x\")\n"
                                    "SaveMesh(mesh = mesh, path = \"out/fixit.glb\", forward = \"+x\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  EXPECT_EQ(r.exit_code, 1);
  // A glTF file's axes are the specification's: refused at its line, and not written.
  EXPECT_NE(r.err.find(g + ":4:1: error: SaveMesh 'SaveMesh@4' failed: " + dir.file("out/fixit.glb") + ": a glTF file is +Y up"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("out/fixit.glb")));
  EXPECT_LT(box_mismatch(load_mesh(kFixit)->positions, load_mesh(dir.file("out/fixit.obj"))->positions), 1e-5);
}

TEST_F(Cli, ATextureEditedBesideTheMeshIsSeenByTheNextRunAndByDeps) {
  // mrfixit.iqm names its JPEGs, which lie beside it: editing one must reach the .glb.
  const std::string models = "/usr/share/assimp/models/IQM/";
  fs::create_directories(dir.file("model"));
  for (const char* f : {"mrfixit.iqm", "Body.jpg", "Head.jpg"}) fs::copy(models + f, dir.file(std::string("model/") + f));
  // (A texture saved in the instant before LoadMesh first reads it is trusted from the run after.)
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  const std::string g = graph("format = 1\n"
                              "m = LoadMesh(path = \"model/mrfixit.iqm\", forward = \"+x\")\n"
                              "SaveMesh(mesh = m, path = \"out/fixit.glb\")\n");
  ASSERT_EQ(scaffold("run " + quote(g) + " " + cache()).exit_code, 0);
  EXPECT_NE(scaffold("run " + quote(g) + " " + cache() + " --explain").err.find("m: cached"), std::string::npos);
  fs::copy(models + "Body.jpg", dir.file("model/Head.jpg"), fs::copy_options::overwrite_existing);
  auto r = scaffold("run " + quote(g) + " " + cache() + " --explain");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("m: file " + dir.file("model/Head.jpg") + " content changed"), std::string::npos) << r.err;
  auto out = load_mesh(dir.file("out/fixit.glb"));
  ASSERT_EQ(out->materials.size(), 2u);
  EXPECT_EQ(out->materials[1].base_texture.bytes, read(models + "Body.jpg"));
  // deps lists the textures the last run read, for make and for --watch.
  const std::string deps = scaffold("deps " + quote(g) + " " + cache()).out;
  EXPECT_NE(deps.find("read  " + dir.file("model/Head.jpg") + "\n"), std::string::npos) << deps;
}

TEST_F(Cli, AJointMisspeltInTheJointsFileIsNamedWithTheFileAndTheNearestName) {
  std::string joints = read(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/human.joints.json");
  joints.replace(joints.find("\"neck\":"), 7, "\"nekc\":");
  const std::string j = dir.write("mine.joints.json", joints);
  const std::string g = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\")\n"
                              "parts = Segment(mesh = mesh, method = \"heat\", joints = \"mine.joints.json\")\n"
                              "SaveMesh(mesh = mesh, parts = parts, path = \"out/h.glb\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(g + ":3:1: error: Segment 'parts' failed: " + j + ": no joint 'neck', which the bone on line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("humanoid16.anatomy needs; did you mean 'nekc'?"), std::string::npos) << r.err;
}

TEST_F(Cli, APaintedCharacterKeepsItsVertexColoursAndBlendShapesThroughTheWarp) {
  // A game character whose shaders read a painted mask from its vertex colours, and whose face
  // has blend shapes: reshaped by the shape-based pipeline, the .glb and .fbx it comes out as carry
  // the same colours on the same vertices, and the blend shape on the vertices it moved, moved
  // with the head; Render's material colours show the paint. human.zae painted at test time: its
  // left side (+x) red, its right white, and a shape lifting its face.
  auto human = load_mesh(kHuman);
  Mesh painted = *human;
  for (const auto& p : painted.positions) painted.colors.push_back(p.x > 0 ? glm::vec4(1, 0, 0, 1) : glm::vec4(1));
  MorphTarget lift{"face_lift", std::vector<glm::vec3>(painted.vertex_count(), glm::vec3(0)), {}, 0.0f};
  for (size_t v = 0; v < painted.vertex_count(); ++v)
    if (painted.positions[v].y > 1.6f && painted.positions[v].z > 0.05f) lift.positions[v] = glm::vec3(0, 0.01f, 0);
  painted.morphs.push_back(lift);
  dir.write("painted.glb", encode_mesh(painted, nullptr, dir.file("painted.glb")).bytes);
  const std::string src = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/";
  const std::string g = graph("format = 1\n"
                              "mesh   = LoadMesh(path = \"painted.glb\")\n"
                              "parts  = Segment(mesh = mesh)\n"
                              "hulls  = Hull(mesh = mesh, parts = parts)\n"
                              "source = FitVector(outlines = hulls)\n"
                              "sketch = LoadSketch(path = \"" + src + "sketches/heavy.svg\", target_mesh = mesh, target_parts = parts)\n"
                              "target = FitVector(outlines = sketch)\n"
                              "zones  = ZoneRules()\n"
                              "warped = StWarp(mesh = mesh, parts = parts, source = source, target = target, zones = zones, outlines = sketch)\n"
                              "SaveMesh(mesh = warped, path = \"out/painted.glb\")\n"
                              "SaveMesh(mesh = warped, path = \"out/painted.fbx\")\n"
                              "Render(mesh = warped, colour = \"material\", view = \"front\", path = \"out/painted.png\", size = 400)\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_valid_gltf(dir.file("out/painted.glb"));
  auto glb = load_mesh(dir.file("out/painted.glb"));
  ASSERT_EQ(glb->vertex_count(), painted.vertex_count());
  EXPECT_EQ(glb->colors, painted.colors);
  EXPECT_GT(test::box_mismatch(glb->positions, painted.positions), 0.01) << "the warp moved the mesh";
  ASSERT_EQ(glb->morphs.size(), 1u);
  EXPECT_EQ(glb->morphs[0].name, "face_lift");
  // The lift is still on the face alone, still mostly up, and as large as the face around it was
  // scaled: about a centimetre still (0.9 to 1.34 cm on the heavy sketch's head).
  for (size_t v = 0; v < painted.vertex_count(); ++v) {
    const glm::vec3 d = glb->morphs[0].positions[v];
    if (lift.positions[v] == glm::vec3(0)) {
      ASSERT_EQ(d, glm::vec3(0)) << "vertex " << v;
      continue;
    }
    ASSERT_GT(d.y, 0.005f) << "vertex " << v;
    ASSERT_LT(glm::length(d), 0.02f) << "vertex " << v;
    ASSERT_GT(d.y, 0.9f * glm::length(d)) << "vertex " << v;
  }
  auto fbx = load_mesh(dir.file("out/painted.fbx"));
  ASSERT_EQ(fbx->colors.size(), fbx->vertex_count());
  ASSERT_EQ(fbx->morphs.size(), 1u);
  EXPECT_EQ(fbx->morphs[0].name, "face_lift");
  size_t red = 0;
  for (const auto& c : fbx->colors) red += c == glm::vec4(1, 0, 0, 1);
  const size_t painted_red = std::count(painted.colors.begin(), painted.colors.end(), glm::vec4(1, 0, 0, 1));
  EXPECT_GT(red, 0u);
  EXPECT_NEAR(double(red) / fbx->vertex_count(), double(painted_red) / painted.vertex_count(), 0.05);
  // The picture: the character's left (the viewer's right) red, its right in the skin's colour.
  const render::Image picture = render::read_image(dir.file("out/painted.png"));
  auto redness = [&](bool right_half) {
    double sum = 0;
    size_t n = 0;
    for (int y = 0; y < picture.height; ++y)
      for (int x = right_half ? picture.width / 2 : 0; x < (right_half ? picture.width : picture.width / 2); ++x) {
        const float* q = &picture.pixels[(static_cast<size_t>(y) * picture.width + x) * picture.channels];
        if (q[0] + q[1] + q[2] > 2.99f) continue;  // the background
        sum += q[0] - 0.5 * (q[1] + q[2]), ++n;
      }
    return n ? sum / n : 0;
  };
  EXPECT_GT(redness(true), redness(false) + 0.2);
}

TEST_F(Cli, AWhiteMaterialShowsItsShapeOnThePicture) {
  // A clay model's white material, drawn unlit as a viewer shows it, is as white as the paper:
  // Debian's OBJ/cube_usemtl.obj (Kd 1 1 1) came out as a blank picture. It is outlined.
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"/usr/share/assimp/models/OBJ/cube_usemtl.obj\")\n"
                              "Render(mesh = mesh, colour = \"material\", view = \"front\", path = \"white.png\", size = 200)\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const render::Image picture = render::read_image(dir.file("white.png"));
  size_t ink = 0, white = 0;
  for (int i = 0; i < picture.width * picture.height; ++i) {
    const float* q = &picture.pixels[static_cast<size_t>(i) * picture.channels];
    const float sum = q[0] + q[1] + q[2];
    ink += sum < 2.4f, white += sum > 2.99f;
  }
  // The cube's front face is a square about 180 pixels across (the picture less its margins):
  // its outline some 4 x 180 pixels, the rest white.
  EXPECT_GT(ink, 400u);
  EXPECT_LT(ink, 2000u);
  EXPECT_GT(white, static_cast<size_t>(picture.width * picture.height) / 2);
}

TEST_F(Cli, AFlatMeshIsDrawnOnAPictureOfSensibleSize) {
  // A mesh with no height (a floor tile lying flat, a card) was framed by its height alone, and
  // drawn on a picture 8,192 pixels wide; tilted a little, it shows.
  dir.write("tile.obj", "v 0 0 0\nv 2 0 0\nv 2 0.05 1\nv 0 0.05 1\nf 1 2 3\nf 1 3 4\n");
  dir.write("floor.obj", "v 0 0 0\nv 2 0 0\nv 2 0 1\nv 0 0 1\nf 1 2 3\nf 1 3 4\n");
  const std::string g = graph("format = 1\n"
                              "tile = LoadMesh(path = \"tile.obj\")\n"
                              "floor = LoadMesh(path = \"floor.obj\")\n"
                              "Render(mesh = tile, path = \"tile.png\", size = 200)\n"
                              "Render(mesh = floor, path = \"floor.png\", size = 200)\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* file : {"tile.png", "floor.png"}) {
    const render::Image picture = render::read_image(dir.file(file));
    EXPECT_EQ(picture.height, 200) << file;
    EXPECT_LE(picture.width, 800) << file;
  }
  const render::Image tile = render::read_image(dir.file("tile.png"));
  size_t drawn = 0;
  for (int i = 0; i < tile.width * tile.height; ++i) drawn += tile.pixels[static_cast<size_t>(i) * tile.channels] < 0.95f;
  EXPECT_GT(drawn, 1000u) << "the tilted tile's views";
}

TEST_F(Cli, RenderPosesASkinnedMeshAtAMomentOfItsAnimation) {
  // A TD checks an animation on the reshaped character by its picture at a moment of it; a name
  // the mesh has no animation of is an error that lists the ones it has, and nothing is written.
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"/usr/share/assimp/models/X/BCN_Epileptic.X\")\n"
                              "Render(mesh = mesh, path = \"rest.png\", size = 200)\n"
                              "Render(mesh = mesh, animation = \"Epileptisch\", time = 1.2, path = \"posed.png\", size = 200)\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read(dir.file("rest.png")), read(dir.file("posed.png")));
  const std::string bad = graph("format = 1\n"
                                "mesh = LoadMesh(path = \"/usr/share/assimp/models/X/BCN_Epileptic.X\")\n"
                                "Render(mesh = mesh, animation = \"Walk\", path = \"walk.png\")\n",
                                "bad.graph");
  expect_node_error(bad, 3, "Render", "no animation 'Walk'; it has 'Epileptisch'", "walk.png");
}

TEST_F(Cli, LoadMeshSaysWhatOfTheFileItDoesNotKeep) {
  // A TD whose file animates nodes but has no skin to carry them, or whose glTF has a material
  // scaffold does not keep whole, learns it at the line that loads it, and again on a rerun from
  // the cache.
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"/usr/share/assimp/models/Collada/anims_with_full_rotations_between_keys.DAE\")\n"
                              "coat = LoadMesh(path = \"/usr/share/assimp/models/glTF2/ClearCoat-glTF/ClearCoatTest.gltf\")\n"
                              "SaveMesh(mesh = mesh, path = \"walk.glb\")\n"
                              "SaveMesh(mesh = coat, path = \"coat.glb\")\n"
                              "SaveMesh(mesh = coat, path = \"coat.fbx\")\n");
  for (int run = 0; run < 2; ++run) {
    auto r = scaffold("run " + quote(g) + " " + cache());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(g + ":2:1: warning: LoadMesh 'mesh': /usr/share/assimp/models/Collada/anims_with_full_rotations_between_keys.DAE: "
                             "not kept: animation 'animation' of nodes (the mesh has no skin)"),
              std::string::npos)
        << "run " << run << ": " << r.err;
    // A clear coat's textures are kept, but for a coat's normal map on a material with none of its
    // own (MeshIO.WhatAFileHoldsThatScaffoldDoesNotKeepIsSaid).
    EXPECT_NE(r.err.find(g + ":3:1: warning: LoadMesh 'coat': /usr/share/assimp/models/glTF2/ClearCoat-glTF/ClearCoatTest.gltf: not kept: "
                             "the clear coat's normal map of material 'CoatNorm_Coated'"),
              std::string::npos)
        << "run " << run << ": " << r.err;
  }
  // The clear coats, which the .glb keeps, an FBX cannot hold: said at its line.
  auto r = scaffold("run " + quote(g) + " " + cache() + " --no-cache");
  EXPECT_NE(r.err.find(g + ":6:1: warning: SaveMesh 'SaveMesh@6': " + dir.file("coat.fbx") +
                       ": glTF material extensions are not written to this format (KHR_materials_clearcoat); .glb and .gltf keep them"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find(g + ":5:1: warning: SaveMesh"), std::string::npos) << r.err;
}

TEST_F(Cli, ATexturesSamplingIsSaidWhereAFormatCannotHoldIt) {
  // Khronos's textured box mirrors and clamps its texture: a .glb keeps that without a word; an OBJ
  // cannot, and the line that writes it says so.
  const std::string g = graph("format = 1\n"
                              "box = LoadMesh(path = \"/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf\")\n"
                              "SaveMesh(mesh = box, path = \"box.glb\")\n"
                              "SaveMesh(mesh = box, path = \"box.obj\")\n");
  const std::string said = expect_save_says(
      g, 4, "box.obj", "textures' sampling (nearest filtering, clamped or mirrored wrapping) is not written to this format; .glb and .gltf keep it");
  EXPECT_EQ(said.find(":3:1: warning"), std::string::npos) << said;
}

TEST_F(Cli, ACopyrightNoticeIsSaidWhereAFormatCannotHoldIt) {
  // The Collada duck's licence notice goes into a .glb and an OBJ without a word; an FBX cannot
  // hold it, and the line that writes one says so.
  const std::string g = graph("format = 1\n"
                              "duck = LoadMesh(path = \"/usr/share/assimp/models/Collada/duck.dae\")\n"
                              "SaveMesh(mesh = duck, path = \"duck.glb\")\n"
                              "SaveMesh(mesh = duck, path = \"duck.obj\")\n"
                              "SaveMesh(mesh = duck, path = \"duck.fbx\")\n");
  const std::string said =
      expect_save_says(g, 5, "duck.fbx", "the file's copyright notice is not written to this format; .glb, .gltf and .obj keep it");
  EXPECT_EQ(said.find("copyright"), said.rfind("copyright")) << "said once: " << said;
}

TEST_F(Cli, AKtx2TextureIsKeptForGltfAndSaidOfWhereItCannotGo) {
  // A character shipped with KTX2 textures (KHR_texture_basisu) loads without a word, goes into a
  // .glb as it came, and where it cannot go, an OBJ, or a picture (no Basis transcoder here), the
  // line that writes it says so.
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"" SCAFFOLD_SOURCE_DIR "/tests/data/ktx2_quad.glb\")\n"
                              "SaveMesh(mesh = mesh, path = \"quad.glb\")\n"
                              "SaveMesh(mesh = mesh, path = \"quad.obj\")\n"
                              "Render(mesh = mesh, colour = \"material\", path = \"quad.png\", size = 100)\n");
  auto r = scaffold("run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find(g + ":2:1: warning"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(g + ":3:1: warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(g + ":4:1: warning: SaveMesh 'SaveMesh@4': " + dir.file("quad.obj") +
                       ": material 'skin' has a KTX2 texture, which is not written (no OBJ or FBX reader reads KTX2); .glb and .gltf keep it"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find(g + ":5:1: warning: Render 'Render@5': material 'skin': its colour texture is KTX2 (Basis Universal), which Render "
                           "does not decode; drawn without it"),
            std::string::npos)
      << r.err;
  EXPECT_NE(read(dir.file("quad.glb")).find(read(std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/checker.ktx2")), std::string::npos);
  EXPECT_TRUE(fs::exists(dir.file("quad.png")));
}

TEST_F(Cli, RenderRefusesAnOriginalThatIsAnotherMesh) {
  // The fold outlines compare a mesh with the one it was deformed from; given another, the picture
  // is not written and the error says which node and input.
  const std::string g = graph("format = 1\n"
                              "mesh = LoadMesh(path = \"" + kHuman + "\")\n"
                              "other = LoadMesh(path = \"/usr/share/assimp/models/X/BCN_Epileptic.X\")\n"
                              "parts = Segment(mesh = mesh)\n"
                              "Render(mesh = mesh, original = other, parts = parts, path = \"r.png\")\n");
  expect_node_error(g, 5, "Render", "original: not the mesh this one was deformed from", "r.png");
}

TEST_F(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(scaffold("frobnicate").exit_code, 2);
  EXPECT_EQ(scaffold("run").exit_code, 2);
  EXPECT_EQ(scaffold("run " + quote(convert_graph()) + " --bogus").exit_code, 2);
  EXPECT_EQ(scaffold("run " + quote(convert_graph()) + " nosuchnode").exit_code, 2);
  const auto misspelt = scaffold("run " + quote(convert_graph()) + " mesj");
  EXPECT_EQ(misspelt.exit_code, 2);
  EXPECT_NE(misspelt.err.find("no node named 'mesj' in " + convert_graph() + "; did you mean 'mesh'?"), std::string::npos) << misspelt.err;
  EXPECT_EQ(scaffold("run " + quote(convert_graph()) + " --set mesh.up").exit_code, 2);
  EXPECT_EQ(scaffold("nodes LoadMsh").exit_code, 2);
}

TEST_F(Cli, TwoConcurrentRunsShareOneCacheSafely) {
  const std::string g = convert_graph("a.glb");
  // Two processes compute and store the same entries at the same moment.
  const std::string g2 = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\")\nout = SaveMesh(mesh = mesh, path = \"b.glb\")\n", "g2.graph");
  auto p = run_command("cd " + quote(dir.path().string()) + " && (env -u CI " + SCAFFOLD_BIN + " run g.graph " + cache() +
                       " > r1.txt 2>&1 & env -u CI " + SCAFFOLD_BIN + " run g2.graph " + cache() + " > r2.txt 2>&1 & wait)");
  EXPECT_EQ(p.exit_code, 0);
  EXPECT_TRUE(fs::exists(dir.file("a.glb")));
  EXPECT_TRUE(fs::exists(dir.file("b.glb")));
  // No temporary files left behind, and every entry is sound: a third run that must load the
  // mesh from the cache finds it intact.
  for (auto& e : fs::recursive_directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  // (Of the same name, in another folder: the object in a .glb is named after the file.)
  const std::string g3 = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\")\nSaveMesh(mesh = mesh, path = \"again/a.glb\")\n", "g3.graph");
  auto third = scaffold("run " + quote(g3) + " " + cache() + " --explain");
  ASSERT_EQ(third.exit_code, 0) << third.err;
  EXPECT_NE(third.err.find("mesh: cached (loaded)"), std::string::npos) << third.err;
  EXPECT_EQ(test::read(dir.file("again/a.glb")), test::read(dir.file("a.glb")));
  for (const char* f : {"a.glb", "b.glb", "again/a.glb"}) expect_valid_gltf(dir.file(f));
}

// Counts the lines of a file that start with `prefix`.
size_t lines_starting(const std::string& path, const std::string& prefix) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0;
  return n;
}

// Waits for `done` to hold, for at most a minute (the process under test works meanwhile).
bool eventually(const std::function<bool()>& done) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!done())
    if (std::chrono::steady_clock::now() > give_up) return false;
    else std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return true;
}

TEST_F(Cli, WatchRunsAgainOnEverySaveAndGoesOnThroughErrorsUntilCtrlC) {
  const auto save = [&](const std::string& name, const std::string& text) {  // as editors save: a new file renamed over
    const std::string tmp = dir.write(name + ".new", text);
    fs::rename(tmp, dir.file(name));
  };
  save("a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string text = "format = 1\nmesh = LoadMesh(path = \"a.obj\")\nSaveMesh(mesh = mesh, path = \"out/a.obj\")\n";
  const std::string g = graph(text), log = dir.file("watch.log"), out = dir.file("out/a.obj");
  std::vector<std::string> args{SCAFFOLD_BIN, "run", "--watch", g, "--cache", dir.file("cache")};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  const auto runs = [&] { return lines_starting(log, "scaffold: ran "); };
  EXPECT_TRUE(eventually([&] { return runs() == 1; })) << read(log);
  EXPECT_NE(read(out).find("v 1 0 0"), std::string::npos);
  // The mesh saved: the graph runs again and the output follows.
  save("a.obj", "v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(eventually([&] { return runs() == 2; })) << read(log);
  EXPECT_NE(read(out).find("v 2 0 0"), std::string::npos) << read(out);
  EXPECT_NE(read(log).find("a.obj changed"), std::string::npos) << read(log);
  // The graph saved broken: the error points into it, nothing is written, the watch goes on.
  save("g.graph", text + "oops\n");
  EXPECT_TRUE(eventually([&] { return lines_starting(log, "scaffold: failed ") == 1; })) << read(log);
  EXPECT_NE(read(log).find(g + ":4:"), std::string::npos) << read(log);
  int status = 0;
  EXPECT_EQ(waitpid(pid, &status, WNOHANG), 0) << "the watch stopped at an error";
  // Fixed, with a mesh that no longer loads and then one that does.
  save("g.graph", text);
  save("a.obj", "v 0 0 0\nf 1 2 9\n");
  EXPECT_TRUE(eventually([&] { return read(log).find("LoadMesh 'mesh' failed") != std::string::npos; })) << read(log);
  save("a.obj", "v 0 0 0\nv 3 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_TRUE(eventually([&] { return read(out).find("v 3 0 0") != std::string::npos; })) << read(log);
  // A texture beside the mesh, named by its .mtl: saved again, the graph runs again and the
  // texture beside the output follows.
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8);
  save("skin.png", png + "first");
  save("a.mtl", "newmtl skin\nmap_Kd skin.png\n");
  save("a.obj", "mtllib a.mtl\nv 0 0 0\nv 4 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n");
  EXPECT_TRUE(eventually([&] { return fs::exists(dir.file("out/a_skin.png")) && read(dir.file("out/a_skin.png")) == png + "first"; }))
      << read(log);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let any run for the saves above end
  const size_t settled = read(log).size();
  save("skin.png", png + "second");
  EXPECT_TRUE(eventually([&] { return read(dir.file("out/a_skin.png")) == png + "second"; })) << read(log);
  EXPECT_NE(read(log).find("skin.png changed", settled), std::string::npos) << read(log);
  // Ctrl-C ends it, successfully.
  ASSERT_EQ(kill(pid, SIGINT), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << "\n" << read(log);
  EXPECT_NE(read(log).find("stopped watching"), std::string::npos) << read(log);
}

TEST_F(Cli, SetEditsTheFileKeepingComments) {
  const std::string g = graph("format = 1\n# keep this\nmesh = LoadMesh(path = \"a.obj\")  # and this\nout = SaveMesh(mesh = mesh, path = \"x.glb\")\n");
  auto r = scaffold("set " + quote(g) + " mesh.up=+z out.path=y.glb");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read(g), "format = 1\n# keep this\nmesh = LoadMesh(path = \"a.obj\", up = \"+z\")  # and this\nout = SaveMesh(mesh = mesh, path = \"y.glb\")\n");
  // An edit that would break the graph is refused and the file is left as it was.
  const std::string before = read(g);
  auto bad = scaffold("set " + quote(g) + " mesh.up=+w");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("is not one of"), std::string::npos) << bad.err;
  EXPECT_EQ(read(g), before);
  // A mistyped parameter is named as typed, at the --set it came from, and nothing else is
  // blamed: no parse error in an edited text the user never saw, no error on a later line.
  auto typo = scaffold("set " + quote(g) + " " + quote("mesh.pa th=b.obj"));
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("--set:1:6: error: LoadMesh 'mesh': parameter 'pa th' does not exist; did you mean 'path'?"), std::string::npos)
      << typo.err;
  EXPECT_EQ(typo.err.find("expected '='"), std::string::npos) << typo.err;
  EXPECT_EQ(typo.err.find("unknown name"), std::string::npos) << typo.err;
  EXPECT_EQ(read(g), before);
  // A path naming a variable this shell has not set is written as typed, for the farm that sets
  // it; checking or running the graph here says the variable is not set.
  ::unsetenv("SCAFFOLD_TEST_FARM");
  auto farm = scaffold("set " + quote(g) + " " + quote("mesh.path=$SCAFFOLD_TEST_FARM/hero.obj"));
  ASSERT_EQ(farm.exit_code, 0) << farm.err;
  EXPECT_NE(read(g).find("LoadMesh(path = \"$SCAFFOLD_TEST_FARM/hero.obj\", up = \"+z\")"), std::string::npos) << read(g);
  auto here = scaffold("check " + quote(g));
  EXPECT_EQ(here.exit_code, 2);
  EXPECT_NE(here.err.find("names the environment variable $SCAFFOLD_TEST_FARM, which is not set"), std::string::npos) << here.err;
}

TEST_F(Cli, RunSetOverridesOneParameter) {
  const std::string g = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\")\nout = SaveMesh(mesh = mesh, path = \"x.glb\")\n");
  auto r = scaffold("run " + quote(g) + " " + cache() + " --set out.path=variant.glb");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("variant.glb")));
  expect_valid_gltf(dir.file("variant.glb"));
  EXPECT_FALSE(fs::exists(dir.file("x.glb")));
  // A variant that fails shows the file's line, which is not what ran, and the override, which is.
  auto bad = scaffold("run " + quote(g) + " " + cache() + " --set mesh.path=nope.obj --set out.path=variant2.glb");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find(g + ":2:1: error: LoadMesh 'mesh' failed: " + dir.file("nope.obj") + ": no such file\n    mesh = LoadMesh(path = \"" +
                         kHuman + "\")\n    (this run: --set mesh.path=nope.obj)\n"),
            std::string::npos)
      << bad.err;
  EXPECT_EQ(bad.err.find("--set out.path"), std::string::npos) << bad.err;  // that node did not fail
}

TEST_F(Cli, DepsListsReadsAndWritesAndWritesADepfile) {
  const std::string g = convert_graph();
  auto r = scaffold("deps " + quote(g));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("read  " + kHuman), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("write " + dir.file("out/human.glb")), std::string::npos) << r.out;
  ASSERT_EQ(scaffold("deps " + quote(g) + " -M " + quote(dir.file("g.d"))).exit_code, 0);
  const std::string d = read(dir.file("g.d"));
  EXPECT_EQ(d.rfind(dir.file("out/human.glb") + ":", 0), 0u) << d;
  EXPECT_NE(d.find(kHuman), std::string::npos) << d;
  EXPECT_NE(d.find(g), std::string::npos) << d;
  // With the overrides a run is given, the files of that run.
  auto variant = scaffold("deps " + quote(g) + " --set SaveMesh@4.path=out/variant.obj");
  ASSERT_EQ(variant.exit_code, 0) << variant.err;
  EXPECT_NE(variant.out.find("write " + dir.file("out/variant.obj")), std::string::npos) << variant.out;
  EXPECT_EQ(variant.out.find("human.glb"), std::string::npos) << variant.out;
}

// `cmake --install` lays out a scaffold a studio can put on a shared drive and move: the installed
// executable finds its plugins and the shipped anatomy from where it is, not in the source tree
// or build folder it came from, and the example graphs come with their sketches.
TEST_F(Cli, AnInstalledScaffoldFindsItsDataAndPluginsWhereverItIsMoved) {
  const std::string build = fs::path(SCAFFOLD_BIN).parent_path().string();
  auto install = run_command("cmake --install " + quote(build) + " --prefix " + quote(dir.file("staging")));
  ASSERT_EQ(install.exit_code, 0) << install.out << install.err;
  fs::rename(dir.file("staging"), dir.file("tools"));
  const std::string tools = dir.file("tools");
  for (const char* f : {"graphs/stwarp.graph", "graphs/sketches/heavy.svg", "anatomy/humanoid16.zones"})
    EXPECT_TRUE(fs::exists(tools + "/share/scaffold/" + f)) << f;
  EXPECT_FALSE(fs::exists(tools + "/share/scaffold/graphs/out"));
  EXPECT_TRUE(fs::exists(tools + "/share/doc/scaffold/cli.md"));

  const std::string g = graph("format = 1\nmesh = LoadMesh(path = \"" + kHuman + "\")\n"
                              "parts = Segment(mesh = mesh, anatomy = \"humanoid16\")\n"
                              "hulls = Hull(mesh = mesh, parts = parts)\n"
                              "SaveSketch(outlines = hulls, mesh = mesh, parts = parts, path = \"out/start.pdf\")\n");
  const std::string installed = "env -u CI -u SCAFFOLD_DATA -u SCAFFOLD_PLUGIN_DIR " + quote(tools + "/bin/scaffold");
  auto deps = run_command(installed + " deps " + quote(g));
  ASSERT_EQ(deps.exit_code, 0) << deps.err;
  EXPECT_NE(deps.out.find("read  " + tools + "/share/scaffold/anatomy/humanoid16.anatomy"), std::string::npos) << deps.out;
  // A PDF is written by the PDF plugin: the installed one is the one opened (glibc says which).
  auto r = run_command("LD_DEBUG=files " + installed + " run " + quote(g) + " " + cache());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("out/start.pdf")));
  EXPECT_NE(r.err.find("opening file=" + tools + "/lib/scaffold/libscaffold_pdf.so"), std::string::npos)
      << r.err.substr(0, 4000);
  // A picture is read by the installed picture reader, which opens the installed image plugin.
  const std::string scan = graph("format = 1\ns = LoadSketch(path = \"" + std::string(SCAFFOLD_SOURCE_DIR) +
                                     "/tests/data/scans/three.png\", anatomy = \"none\", fit = \"none\")\nv = FitVector(outlines = s)\n"
                                     "SaveVectors(vectors = v, path = \"out/scan.json\")\n",
                                 "scan.graph");
  // (glibc's account of each process goes to a file of its own: the reader's standard error is
  // scaffold's to read.)
  fs::create_directories(dir.file("ld"));
  auto scanned = run_command("LD_DEBUG=files LD_DEBUG_OUTPUT=" + quote(dir.file("ld/process")) + " " + installed + " run " + quote(scan) +
                          " " + cache());
  ASSERT_EQ(scanned.exit_code, 0) << scanned.err;
  EXPECT_TRUE(fs::exists(dir.file("out/scan.json")));
  std::string loaded;
  for (const auto& e : fs::directory_iterator(dir.file("ld"))) loaded += read(e.path().string());
  EXPECT_NE(loaded.find("needed by " + tools + "/lib/scaffold/scaffold-image-reader"), std::string::npos) << loaded.substr(0, 4000);
  EXPECT_NE(loaded.find("opening file=" + tools + "/lib/scaffold/libscaffold_image.so"), std::string::npos) << loaded.substr(0, 4000);
}

TEST_F(Cli, ShowPrintsAGraphThatChecksAgain) {
  const std::string g = convert_graph();
  auto r = scaffold("show " + quote(g));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("up = \"+y\""), std::string::npos) << r.out;  // defaults filled in
  const std::string shown = graph(r.out, "shown.graph");
  EXPECT_EQ(scaffold("check " + quote(shown)).exit_code, 0);
  auto dot = scaffold("dot " + quote(g));
  EXPECT_NE(dot.out.find("digraph scaffold"), std::string::npos);
  EXPECT_NE(dot.out.find("mesh -> mesh"), std::string::npos) << dot.out;
}

TEST_F(Cli, CacheStatsAndClean) {
  ASSERT_EQ(scaffold("run " + quote(convert_graph()) + " " + cache()).exit_code, 0);
  expect_valid_gltf(dir.file("out/human.glb"));
  auto s = scaffold("cache stats " + cache());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NE(s.out.find("entries: 2"), std::string::npos) << s.out;
  ASSERT_EQ(scaffold("cache clean " + cache()).exit_code, 0);
  EXPECT_NE(scaffold("cache stats " + cache()).out.find("entries: 0"), std::string::npos);
}

TEST_F(Cli, TheShippedPipelineMeetsTheDeformationTargetsOnFourSketches) {
  // graphs/stwarp.graph as shipped, on each of the four sketches: StWarp's mean part IoU at least
  // 0.85, no part below 0.7, and no triangle flipped (Metrics' report).
  const std::string src = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/";
  fs::copy(src + "stwarp.graph", dir.file("stwarp.graph"));
  fs::copy(src + "sketches", dir.file("sketches"), fs::copy_options::recursive);
  for (const char* sketch : {"heavy", "heroic", "cartoon", "posed"}) {
    auto r = scaffold("run " + quote(dir.file("stwarp.graph")) + " " + cache() + " --set sketch.path=sketches/" + sketch + ".svg");
    ASSERT_EQ(r.exit_code, 0) << sketch << "\n" << r.err;
    const auto m = nlohmann::json::parse(read(dir.file("out/heavy.stwarp.metrics.json")));
    EXPECT_GE(m["mean_iou"].get<double>(), 0.85) << sketch;
    EXPECT_GE(m["min_iou"].get<double>(), 0.7) << sketch;
    EXPECT_EQ(m["flipped_triangles"].get<int>(), 0) << sketch;
  }
}

TEST_F(Cli, ExampleGraphsRunEndToEnd) {
  // Copies of the shipped examples, run where they write nothing into the source tree.
  const std::string src = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/";
  std::vector<std::string> graphs;
  for (auto& e : fs::directory_iterator(src)) {
    if (e.path().filename() == "out") continue;
    fs::copy(e.path(), dir.file(e.path().filename().string()), fs::copy_options::recursive);
    if (e.path().extension() == ".graph") graphs.push_back(e.path().filename().string());
  }
  ASSERT_GE(graphs.size(), 5u);
  for (const auto& g : graphs) {
    auto r = scaffold("run " + quote(dir.file(g)) + " " + cache());
    ASSERT_EQ(r.exit_code, 0) << g << "\n" << r.err;
  }
  expect_valid_gltf(dir.file("out/bcn.parts.glb"));
  expect_valid_gltf(dir.file("out/human.parts.glb"));
  expect_valid_gltf(dir.file("out/human.glb"));
  expect_valid_gltf(dir.file("out/heavy.glb"));
  expect_valid_gltf(dir.file("out/heavy.lattice.glb"));
  expect_valid_gltf(dir.file("out/raised_arm.glb"));
  expect_valid_gltf(dir.file("out/spider.glb"));
  expect_valid_gltf(dir.file("out/rigged.glb"));
  expect_valid_gltf(dir.file("out/textured.glb"));
  expect_valid_gltf(dir.file("out/dwarf.glb"));
  expect_valid_gltf(dir.file("out/dwarf.lattice.glb"));
  {
    // The textured character keeps its two JPEG textures, embedded in the .glb, through the warp.
    auto after = load_mesh(dir.file("out/textured.glb"));
    ASSERT_EQ(after->materials.size(), 2u);
    for (const auto& m : after->materials) EXPECT_EQ(m.base_texture.bytes, read("/usr/share/assimp/models/IQM/" + m.name)) << m.name;
    // And so does its OBJ, with its .mtl and the textures beside it.
    auto obj = load_mesh(dir.file("out/textured.obj"));
    ASSERT_EQ(obj->materials.size(), 2u);
    for (int k = 0; k < 2; ++k) EXPECT_EQ(obj->materials[k].base_texture.bytes, after->materials[k].base_texture.bytes);
  }
  {
    // The rigged character on the posed sketch: its rig went with the raised arm. The left hand's
    // joint, on the artist's rig hanging beside the hips, is now above the head, on the raised hand.
    auto before = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
    auto after = load_mesh(dir.file("out/rigged.glb"));
    ASSERT_TRUE(after->skin);
    auto at = [](const Mesh& m, const std::string& name) {
      for (size_t j = 0; j < m.skin->joint_count(); ++j)
        if (m.skin->joint_names[j] == name) return glm::vec3(m.skin->rest_world[j][3]);
      ADD_FAILURE() << name;
      return glm::vec3(0);
    };
    EXPECT_LT(at(*before, "B_Hand_Left").y, at(*before, "B_Spine1").y);
    EXPECT_GT(at(*after, "B_Hand_Left").y, at(*after, "B_Neck").y + 0.3f);
    float lo = 1e30f, hi = -1e30f, nearest = 1e30f;
    for (const auto& p : after->positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
    for (size_t v = 0; v < after->vertex_count(); ++v) nearest = std::min(nearest, glm::length(after->positions[v] - at(*after, "B_Hand_Left")));
    EXPECT_LT(nearest, 0.03f * (hi - lo));  // inside the hand, as on the artist's rig
    // Its animation plays on it as the artist made it, though the sketch raised its arm at rest: at
    // every moment nine bones in ten point within 15 degrees of where they pointed on the original
    // (the rest differ as the sketch's proportions do: 18 degrees at most).
    ASSERT_EQ(after->animations.size(), 1u);
    for (float time : {0.5f, 1.2f, 2.4f}) {
      const auto a = deform::pose_at(*before->skin, before->animations[0], time);
      const auto b = deform::pose_at(*after->skin, after->animations[0], time);
      size_t bones = 0, along = 0;
      for (size_t j = 0; j < a.size(); ++j) {
        const int p = before->skin->parents[j];
        const glm::vec3 was = glm::vec3(a[j][3] - a[p < 0 ? j : p][3]), now = glm::vec3(b[j][3] - b[p < 0 ? j : p][3]);
        if (p < 0 || glm::length(was) < 0.02f) continue;  // a root, or a bone too short to point
        ++bones;
        along += glm::dot(glm::normalize(was), glm::normalize(now)) > std::cos(glm::radians(15.0f));
      }
      EXPECT_GE(along, bones * 9 / 10) << "at " << time << " s: " << along << " of " << bones << " bones within 15 degrees";
    }
    // The FBX beside it carries the same rig.
    auto fbx = load_mesh(dir.file("out/rigged.fbx"));
    ASSERT_TRUE(fbx->skin);
    EXPECT_EQ(fbx->skin->joint_count(), after->skin->joint_count());
    EXPECT_LT(glm::length(at(*fbx, "B_Hand_Left") - at(*after, "B_Hand_Left")), 1e-4f);
  }
  {
    // The creature: spider8's legs drawn 1.3 times as long reach 1.3 times as far from the body.
    auto before = load_mesh("/usr/share/assimp/models/OBJ/spider.obj", {"+y", "-x"});
    auto after = load_mesh(dir.file("out/spider.glb"));
    auto reach = [](const Mesh& m) {
      float lo = 1e30f, hi = -1e30f;
      for (const auto& p : m.positions) lo = std::min(lo, p.x), hi = std::max(hi, p.x);
      return hi - lo;
    };
    EXPECT_NEAR(reach(*after) / reach(*before), 1.3, 0.08);
    // And every leg stays a leg: no edge stretched far beyond the parts' scaling (a leg whose target
    // vector no longer matched its source once was pulled across the body).
    // The same triangles on the same vertices (the .glb groups them by material, one primitive each).
    auto sorted = [](std::vector<glm::uvec3> t) {
      std::sort(t.begin(), t.end(), [](const glm::uvec3& a, const glm::uvec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
      return t;
    };
    ASSERT_EQ(after->vertex_count(), before->vertex_count());
    ASSERT_EQ(sorted(after->triangles), sorted(before->triangles));
    EXPECT_EQ(after->materials.size(), 4u);  // its four textures came along
    double worst = 0;
    for (const auto& t : before->triangles)
      for (auto [a, b] : {std::pair{t.x, t.y}, std::pair{t.y, t.z}, std::pair{t.z, t.x}}) {
        const double l0 = glm::length(before->positions[a] - before->positions[b]), l1 = glm::length(after->positions[a] - after->positions[b]);
        if (l0 > 1e-6) worst = std::max(worst, l1 / l0);
      }
    EXPECT_LT(worst, 5.0);  // measured 3.2 (depth follows the breadth); 8.9 with the mismatched target
  }
  {
    // The dwarf with his axe (graphs/props.graph): both deformers reshape his body after the sketch
    // and carry the axe in his left hand, its shape kept.
    auto before = load_mesh("/usr/share/assimp/models/COB/dwarf.cob", {"+z", "+y"});
    const std::vector<uint16_t> axe = prop_vertices(*before, {"#mat_1_0"});
    float lo = 1e30f, hi = -1e30f;
    for (const auto& p : before->positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
    const float height = hi - lo;
    // How near the axe comes to the body's vertices.
    auto gap = [&](const Mesh& m) {
      float nearest = 1e30f;
      for (size_t a = 0; a < m.vertex_count(); ++a)
        for (size_t b = 0; b < m.vertex_count() && axe[a]; ++b)
          if (!axe[b]) nearest = std::min(nearest, glm::length(m.positions[a] - m.positions[b]));
      return nearest;
    };
    for (const char* out : {"out/dwarf.glb", "out/dwarf.lattice.glb"}) {
      auto after = load_mesh(dir.file(out));
      ASSERT_EQ(after->vertex_count(), before->vertex_count()) << out;
      EXPECT_EQ(prop_vertices(*after, {"#mat_1_0"}), axe) << out;
      float body_moved = 0, worst = 0;
      size_t first = 0;
      while (!axe[first]) ++first;
      for (size_t v = 0; v < before->vertex_count(); ++v) {
        if (!axe[v]) {
          body_moved = std::max(body_moved, glm::length(after->positions[v] - before->positions[v]));
          continue;
        }
        // Rigid: every axe vertex as far from the first as it was.
        const float was = glm::length(before->positions[v] - before->positions[first]), is = glm::length(after->positions[v] - after->positions[first]);
        worst = std::max(worst, std::abs(is - was));
      }
      EXPECT_GT(body_moved, 0.1f * height) << out;  // the body took the sketch
      EXPECT_LT(worst, 1e-4f * height) << out;
      // Gripped as before: it comes as near the body (1% of the height; after, 1.6% and 0.8%).
      EXPECT_LT(gap(*after), gap(*before) + 0.015f * height) << out << ": the axe left the hand";
    }
    const auto m = nlohmann::json::parse(read(dir.file("out/dwarf.stwarp.metrics.json")));
    EXPECT_GE(m["mean_iou"].get<double>(), 0.8);
    EXPECT_GE(m["min_iou"].get<double>(), 0.65);
    EXPECT_LE(m["flipped_triangles"].get<int>(), 1);
  }
  {
    // The after pictures outline the flipped triangles in their own red, over everything: FFD's
    // folds on the heavy sketch show, and StWarp's picture, with none, has none of that red.
    auto fold_pixels = [&](const std::string& png) {
      const render::Image image = render::read_image(dir.file(png));
      size_t n = 0;
      for (int i = 0; i < image.width * image.height; ++i) {
        const float* p = &image.pixels[static_cast<size_t>(i) * image.channels];
        n += p[0] > 0.87f && p[1] < 0.07f && p[2] < 0.07f;
      }
      return n;
    };
    EXPECT_GT(fold_pixels("out/heavy.lattice.png"), 200u);
    EXPECT_EQ(fold_pixels("out/heavy.after.png"), 0u);
  }
  // The metrics reports are JSON with a number for every part.
  for (const char* report : {"out/heavy.stwarp.metrics.json", "out/heavy.lattice.metrics.json"}) {
    const auto m = nlohmann::json::parse(read(dir.file(report)));
    EXPECT_EQ(m["parts"].size(), 16u) << report;
    EXPECT_GT(m["mean_iou"].get<double>(), 0.5) << report;
  }
  // Feathered zone borders are smoother than the paper's hard rule (graphs/compare.graph): the
  // dihedral angle changes less across part borders.
  {
    const auto feathered = nlohmann::json::parse(read(dir.file("out/compare.stwarp.json")));
    const auto hard = nlohmann::json::parse(read(dir.file("out/compare.stwarp_hard.json")));
    EXPECT_LT(feathered["border_smoothness"]["mean_dihedral_change_deg"].get<double>(),
              hard["border_smoothness"]["mean_dihedral_change_deg"].get<double>());
  }
  for (const char* png : {"out/bcn.segment.png", "out/human.segment.png", "out/posed.fit.png", "out/heavy.after.png"}) {
    const std::string bytes = read(dir.file(png));
    ASSERT_GT(bytes.size(), 1000u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  const auto vectors = nlohmann::json::parse(read(dir.file("out/bcn.vectors.json")));
  EXPECT_EQ(vectors["parts"].size(), 16u);
  // A rerun with everything cached writes nothing.
  const auto before = mtime_ns(dir.file("out/bcn.segment.png"));
  auto again = scaffold("run " + quote(dir.file("segment.graph")) + " " + cache() + " --explain");
  EXPECT_EQ(again.err.find("first run"), std::string::npos) << again.err;
  EXPECT_EQ(mtime_ns(dir.file("out/bcn.segment.png")), before);

  // Editing the sketch reruns its branch and the warp; the segmentation comes from the cache.
  std::string svg = read(dir.file("sketches/heavy.svg"));
  svg.replace(svg.find("rx=\"22.00\""), 10, "rx=\"30.00\"");  // a wider head
  std::ofstream(dir.file("sketches/heavy.svg"), std::ios::binary) << svg;
  auto edited = scaffold("run " + quote(dir.file("stwarp.graph")) + " " + cache() + " --explain");
  ASSERT_EQ(edited.exit_code, 0) << edited.err;
  for (const char* cached : {"parts: cached", "hulls: cached", "source: cached", "zones: cached"})
    EXPECT_NE(edited.err.find(cached), std::string::npos) << cached << "\n" << edited.err;
  EXPECT_NE(edited.err.find("sketch: file path content changed"), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("warped: input outlines changed, input target changed; binding cached"), std::string::npos) << edited.err;

  // Lattices of other divisions for the source and the target: said, naming the part, where FFD
  // had read each vertex's place in the source's net in the target's (274 folds, no word why).
  auto unlike = scaffold("run " + quote(dir.file("lattice.graph")) + " " + cache() + " --set " + quote("to.divisions=[4, 5, 2]"));
  EXPECT_NE(unlike.exit_code, 0);
  EXPECT_NE(unlike.err.find("FFD 'warped' failed: part 'abdomen': its target lattice is 4 x 5 control points across and along, its source "
                            "lattice 5 x 5: build both with the same divisions"),
            std::string::npos)
      << unlike.err;
}

TEST_F(Cli, AStalePluginIsRefusedNotRead) {
  // scaffold and its PDF plugin pass pdf_page.h's types as they are, so a plugin left from another
  // build (here one built from a header with another hash, found first through
  // SCAFFOLD_PLUGIN_DIR) would misread them: it is refused, naming it and what to do, and nothing
  // is written. With the plugin of this build the same graph runs. So for the image plugin, whose
  // entry points another image_plugin.h may give other arguments.
  // A graph reading a fixture as a sketch and writing its vectors to `out`.
  auto sketch_graph = [&](const std::string& fixture, const std::string& out) {
    return graph("format = 1\ns = LoadSketch(path = \"" + std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/scans/" + fixture +
                     "\", anatomy = \"none\", fit = \"none\")\nv = FitVector(outlines = s)\nSaveVectors(vectors = v, path = \"" + out +
                     "\")\n",
                 out + ".graph");
  };
  const std::string stale = SCAFFOLD_STALE_PLUGIN_DIR;
  // Runs `g` with the stale plugins found first: it fails saying `message`, writing nothing at `out`.
  auto refused = [&](const std::string& g, const std::string& message, const std::string& out) {
    auto r = run_command("env -u CI SCAFFOLD_PLUGIN_DIR=" + quote(stale) + " " + SCAFFOLD_BIN + " run " + quote(g) + " " + cache());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file(out)));
  };
  const std::string pdf = sketch_graph("three_vector.pdf", "v.json");
  refused(pdf,
          "three_vector.pdf: the PDF plugin " + stale + "/libscaffold_pdf.so is from another build of scaffold: rebuild it, or remove "
          "that stale copy",
          "v.json");
  auto ok = scaffold("run " + quote(pdf) + " " + cache());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(dir.file("v.json")));
  refused(sketch_graph("three.png", "png.json"),
          "the image plugin " + stale + "/libscaffold_image.so is from another build of scaffold: rebuild it, or remove that stale copy",
          "png.json");
}

// OpenImageIO's readers run in a process of their own (nodes/render/image_reader.h): a picture on
// which one crashes or loops ends its node with an error naming the file, not the run, and the
// run's next picture is read by a reader started again. The readers here are stand-ins, found
// first through SCAFFOLD_PLUGIN_DIR, that greet scaffold as a reader of this build does and then
// fall over, hang, or hand over to the real one.
TEST_F(Cli, APictureThatCrashesOrHangsItsReaderIsAnErrorNamingIt) {
  const std::string scans = std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/scans/";
  const std::string hash = SCAFFOLD_IMAGE_READER_HASH;
  ASSERT_EQ(hash.size(), 64u);  // its length, below, as the eight bytes of a uint64_t (0100 octal)
  const std::string hello = "printf '\\100\\0\\0\\0\\0\\0\\0\\0%s' " + hash + " >&0\n";
  // A stand-in reader in a folder of its own, whose script follows the greeting.
  auto reader = [&](const std::string& name, const std::string& script) {
    fs::create_directories(dir.file(name));
    const std::string exe = dir.write(name + "/scaffold-image-reader", "#!/bin/sh\n" + script);
    fs::permissions(exe, fs::perms::owner_all);
    return dir.file(name);
  };
  const std::string falls = "head -c 32 <&0 >/dev/null\necho 'reader: about to fall over' >&2\nkill -SEGV $$\n";
  // Two sketches read in one run, each written to its own vectors.
  const std::string g = graph("format = 1\n"
                              "a = LoadSketch(path = \"" + scans + "three.png\", anatomy = \"none\", fit = \"none\")\n"
                              "va = FitVector(outlines = a)\nSaveVectors(vectors = va, path = \"a.json\")\n"
                              "b = LoadSketch(path = \"" + scans + "three_dark.png\", anatomy = \"none\", fit = \"none\")\n"
                              "vb = FitVector(outlines = b)\nSaveVectors(vectors = vb, path = \"b.json\")\n");
  auto run = [&](const std::string& plugins, const std::string& env = "") {
    fs::remove(dir.file("a.json")), fs::remove(dir.file("b.json"));
    return run_command("env -u CI SCAFFOLD_PLUGIN_DIR=" + quote(plugins) + " " + env + " " + SCAFFOLD_BIN + " run --no-cache " + quote(g));
  };

  // Each picture crashes its reader: each node fails, naming its file, what the signal was and
  // the reader's last words.
  auto crashed = run(reader("crashing", hello + falls));
  EXPECT_EQ(crashed.exit_code, 1);
  for (const char* f : {"three.png", "three_dark.png"})
    EXPECT_NE(crashed.err.find(scans + f + ": OpenImageIO crashed reading it (Segmentation fault): reader: about to fall over; the picture "
                                           "is damaged, or OpenImageIO cannot read this kind of it"),
              std::string::npos)
        << crashed.err;
  EXPECT_FALSE(fs::exists(dir.file("a.json")) || fs::exists(dir.file("b.json")));

  // The first picture crashes it and the second is read by the real reader, started again.
  const std::string once = reader("once", "if [ ! -e \"$(dirname \"$0\")/fell\" ]; then\n  : > \"$(dirname \"$0\")/fell\"\n  " + hello +
                                              falls + "fi\nexec " + quote(SCAFFOLD_IMAGE_READER) + " \"$@\"\n");
  auto recovered = run(once);
  EXPECT_EQ(recovered.exit_code, 1);
  EXPECT_NE(recovered.err.find("1 node failed"), std::string::npos) << recovered.err;
  EXPECT_NE(fs::exists(dir.file("a.json")), fs::exists(dir.file("b.json"))) << recovered.err;

  // A reader that never answers is stopped after SCAFFOLD_READ_TIMEOUT.
  auto late = run(reader("hanging", hello + "exec sleep 30\n"), "SCAFFOLD_READ_TIMEOUT=1");
  EXPECT_EQ(late.exit_code, 1);
  EXPECT_NE(late.err.find(scans + "three.png: OpenImageIO did not finish reading it in 1 s, and was stopped (a damaged file can make "
                                  "its readers loop; SCAFFOLD_READ_TIMEOUT sets the limit)"),
            std::string::npos)
      << late.err;

  // One from another build is refused, not misread.
  const std::string stale = reader("stale", "printf '\\015\\0\\0\\0\\0\\0\\0\\0another build' >&0\nexec sleep 30\n");
  auto refused = run(stale);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("the picture reader " + stale + "/scaffold-image-reader is from another build of scaffold: rebuild it, or "
                             "remove that stale copy"),
            std::string::npos)
      << refused.err;

  // With this build's reader both read.
  auto ok = scaffold("run --no-cache " + quote(g));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(dir.file("a.json")) && fs::exists(dir.file("b.json")));
}

TEST(Docs, NodesMarkdownIsGeneratedFromTheSchemas) {
  auto r = scaffold("nodes --markdown");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(read(std::string(SCAFFOLD_SOURCE_DIR) + "/docs/nodes.md"), r.out)
      << "docs/nodes.md is stale: run `scaffold nodes --markdown > docs/nodes.md`";
  // Every row of a table has its header's cells: a choice list's or a doc's pipes are escaped, so
  // that no range spills into the doc column when the page is rendered.
  std::istringstream lines(r.out);
  size_t columns = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '|') {
      columns = 0;
      continue;
    }
    size_t cells = 0;
    for (size_t i = 0; i < line.size(); ++i) cells += line[i] == '|' && (i == 0 || line[i - 1] != '\\');
    if (columns == 0) columns = cells;
    EXPECT_EQ(cells, columns) << line;
  }
}

TEST(Examples, EveryGraphInGraphsChecks) {
  for (auto& e : fs::directory_iterator(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs")) {
    if (e.path().extension() != ".graph") continue;
    auto r = scaffold("check " + quote(e.path().string()));
    EXPECT_EQ(r.exit_code, 0) << e.path() << "\n" << r.err;
  }
}

}  // namespace
}  // namespace scaffold::test
