// scaffold — tests. SPDX-License-Identifier: MIT
// Writing outputs: a file is replaced whole or not at all, and files that belong together (an
// OBJ, its .mtl and textures) are replaced together or not at all.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "graph/atomic_file.h"
#include "tests/test_util.h"

namespace scaffold::test {
namespace {
namespace fs = std::filesystem;
using graph::read_file;
using graph::WriteResult;
using graph::write_files_atomically;

// The names in the folder, so that a test sees any temporary or kept copy left behind.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFiles, ASetIsWrittenAndFilesThatHoldTheirBytesAreLeftAlone) {
  TempDir dir;
  dir.write("hero.mtl", "newmtl Skin\n");
  const auto mtime = fs::last_write_time(dir.file("hero.mtl"));
  const auto r = write_files_atomically({{dir.file("hero.png"), "png"}, {dir.file("hero.mtl"), "newmtl Skin\n"}, {dir.file("hero.obj"), "v 0 0 0\n"}});
  EXPECT_EQ(r, (std::vector<WriteResult>{WriteResult::Written, WriteResult::Unchanged, WriteResult::Written}));
  EXPECT_EQ(read_file(dir.file("hero.png")), "png");
  EXPECT_EQ(read_file(dir.file("hero.obj")), "v 0 0 0\n");
  EXPECT_EQ(fs::last_write_time(dir.file("hero.mtl")), mtime);
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"hero.mtl", "hero.obj", "hero.png"}));
}

TEST(AtomicFiles, AFileThatCannotBeWrittenLeavesEveryFileOfTheSetAsItWas) {
  TempDir dir;
  dir.write("hero.mtl", "old mtl");
  dir.write("hero.obj", "old obj");
  dir.write("blocked", "a file where the last one's folder would go");
  try {
    write_files_atomically({{dir.file("hero.mtl"), "new mtl"}, {dir.file("hero.obj"), "new obj"}, {dir.file("blocked/hero.png"), "png"}});
    FAIL() << "the set was written";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("blocked/hero.png: cannot write"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(dir.file("hero.mtl")), "old mtl");
  EXPECT_EQ(read_file(dir.file("hero.obj")), "old obj");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"blocked", "hero.mtl", "hero.obj"}));
}

TEST(AtomicFiles, ARenameThatFailsPutsBackTheFilesReplacedBeforeIt) {
  TempDir dir;
  dir.write("hero.mtl", "old mtl");
  dir.write("hero.obj/inside", "a folder where the mesh would go");
  try {
    write_files_atomically({{dir.file("hero.png"), "png"}, {dir.file("hero.mtl"), "new mtl"}, {dir.file("hero.obj"), "new obj"}});
    FAIL() << "the set was written";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("hero.obj: cannot replace"), std::string::npos) << e.what();
  }
  // The .mtl holds what it held; the texture, which was not there, is not there.
  EXPECT_EQ(read_file(dir.file("hero.mtl")), "old mtl");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"hero.mtl", "hero.obj"}));
  EXPECT_EQ(names_in(dir.file("hero.obj")), (std::vector<std::string>{"inside"}));
}

TEST(AtomicFiles, ACtrlCDuringAWriteLeavesNoTemporaryFile) {
  // A build system's Ctrl-C while scaffold writes a big .glb: the process ends as Ctrl-C ends it,
  // and neither the file nor a temporary `big.glb.tmp....` is left in the folder.
  TempDir dir;
  const std::string target = dir.file("big.glb");
  const std::string bytes(size_t(96) << 20, 'x');  // long enough a write to be caught in it
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    graph::remove_temporaries_on_signal();
    try {
      graph::write_file_atomically(target, bytes);
    } catch (...) {
    }
    ::_exit(0);
  }
  bool writing = false;
  for (int i = 0; i < 50000 && !writing; ++i) {
    for (const auto& name : names_in(dir.path())) writing |= name.find("big.glb.tmp.") == 0;
    if (!writing) ::usleep(100);
  }
  ::kill(child, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(writing) << "the write was not seen";
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) << "the write ended before the signal: " << status;
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{});
}

}  // namespace
}  // namespace scaffold::test
