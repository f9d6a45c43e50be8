// scaffold — tests. SPDX-License-Identifier: MIT
// Writing outputs: a file is replaced whole or not at all, and files that belong together (an
// OBJ, its .mtl and textures) are replaced together or not at all.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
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
    EXPECT_NE(std::string(e.what()).find("blocked/hero.png: cannot write: " + dir.file("blocked") + " is a file, not a folder"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read_file(dir.file("hero.mtl")), "old mtl");
  EXPECT_EQ(read_file(dir.file("hero.obj")), "old obj");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"blocked", "hero.mtl", "hero.obj"}));
}

TEST(AtomicFiles, AFolderThatCannotBeMadeIsSaidToBe) {
  // The open of the temporary had said only "No such file or directory" (a graph run from a
  // read-only folder, whose out/ could not be made, said so of every output).
  TempDir dir;
  dir.write("blocked", "a file where a folder on the way would go");
  try {
    write_files_atomically({{dir.file("blocked/out/hero.png"), "png"}});
    FAIL() << "the file was written";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("hero.png: cannot write: its folder " + dir.file("blocked/out") + " cannot be made: "), std::string::npos) << what;
    EXPECT_EQ(what.find("No such file"), std::string::npos) << what;
  }
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"blocked"}));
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

// An output linked elsewhere (out/hero.glb a link into a game's asset folder, a graph in a
// project linked from a shared repository) is written where the link points, and stays a link:
// a write that replaced the link left the asset as it was and the link gone. Relative links,
// chains of links and a link to nothing yet are followed; a loop of links is an error naming
// the path.
TEST(AtomicFiles, AWriteThroughASymbolicLinkWritesItsTargetAndKeepsTheLink) {
  TempDir dir;
  dir.write("assets/hero.glb", "old");
  fs::create_directories(dir.file("out"));
  fs::create_symlink("../assets/hero.glb", dir.file("out/hero.glb"));
  fs::create_symlink("hero.glb", dir.file("out/alias.glb"));  // a link to the link
  fs::create_symlink(dir.file("assets/new.glb"), dir.file("out/new.glb"));  // to nothing yet
  graph::write_file_atomically(dir.file("out/alias.glb"), "new");
  graph::write_files_atomically({{dir.file("out/new.glb"), "made"}, {dir.file("out/hero.glb"), "newer"}});
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir.file("out/hero.glb"))));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir.file("out/alias.glb"))));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir.file("out/new.glb"))));
  EXPECT_EQ(read_file(dir.file("assets/hero.glb")), "newer");
  EXPECT_EQ(read_file(dir.file("assets/new.glb")), "made");
  EXPECT_EQ(names_in(dir.file("assets")), (std::vector<std::string>{"hero.glb", "new.glb"}));
  EXPECT_EQ(names_in(dir.file("out")), (std::vector<std::string>{"alias.glb", "hero.glb", "new.glb"}));
  fs::create_symlink("loop_b.glb", dir.file("out/loop_a.glb"));
  fs::create_symlink("loop_a.glb", dir.file("out/loop_b.glb"));
  try {
    graph::write_file_atomically(dir.file("out/loop_a.glb"), "x");
    FAIL() << "a loop of links was written";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), dir.file("out/loop_a.glb") + ": cannot write: too many levels of symbolic links");
  }
}

// A file replaced keeps its permissions: one the user made private is not left readable by all,
// and an executable one stays executable. A new file gets the usual ones.
TEST(AtomicFiles, AReplacedFileKeepsItsPermissions) {
  TempDir dir;
  dir.write("private.json", "old");
  dir.write("run.sh", "old");
  fs::permissions(dir.file("private.json"), fs::perms::owner_read | fs::perms::owner_write);
  fs::permissions(dir.file("run.sh"), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  graph::write_files_atomically({{dir.file("private.json"), "new"}, {dir.file("run.sh"), "new"}, {dir.file("fresh.json"), "new"}});
  EXPECT_EQ(fs::status(dir.file("private.json")).permissions(), fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(dir.file("run.sh")).permissions(), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(static_cast<mode_t>(fs::status(dir.file("fresh.json")).permissions()), 0644 & ~mask);
  EXPECT_EQ(read_file(dir.file("private.json")), "new");
}

// A read-only file (Perforce keeps a file so until it is opened for edit) is not replaced: the
// set it belongs to fails before any file is touched, naming it, and leaves no temporary. One
// that already holds the bytes is left alone without a word, so a cached rerun still passes.
TEST(AtomicFiles, AReadOnlyFileIsNotReplaced) {
  TempDir dir;
  dir.write("hero.obj", "old obj");
  dir.write("hero.mtl", "checked in");
  fs::permissions(dir.file("hero.mtl"), fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  try {
    write_files_atomically({{dir.file("hero.obj"), "new obj"}, {dir.file("hero.mtl"), "new mtl"}});
    FAIL() << "a read-only file was replaced";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              dir.file("hero.mtl") + ": cannot write: the file is read-only (open it for edit in version control, or make it writable)");
  }
  EXPECT_EQ(read_file(dir.file("hero.obj")), "old obj");
  EXPECT_EQ(read_file(dir.file("hero.mtl")), "checked in");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"hero.mtl", "hero.obj"}));
  EXPECT_EQ(graph::write_file_atomically(dir.file("hero.mtl"), "checked in"), WriteResult::Unchanged);
  // The cache's own files are replaced, whoever of a team sharing the cache wrote them.
  EXPECT_EQ(graph::write_file_atomically(dir.file("hero.mtl"), "an entry", graph::ReadOnly::Replace), WriteResult::Written);
  EXPECT_EQ(read_file(dir.file("hero.mtl")), "an entry");
}

// A `kill -9` (or a crash, a power cut) leaves a write's temporary where no handler could remove
// it: a sink's next write of that file removes it once its process is gone, and a day-old one
// whoever made it, but not another live process's write in progress, nor a file merely named alike.
TEST(AtomicFiles, AKilledWritesTemporaryIsRemovedByTheNextWrite) {
  TempDir dir;
  const pid_t killed = ::fork();
  ASSERT_GE(killed, 0);
  if (killed == 0) ::kill(::getpid(), SIGKILL);  // a process that is gone, for its number
  int status = 0;
  ASSERT_EQ(::waitpid(killed, &status, 0), killed);
  const std::string gone = std::to_string(killed), live = std::to_string(::getppid());
  auto leave = [&](const std::string& name, std::chrono::minutes age) {
    dir.write(name, "half a file");
    fs::last_write_time(dir.file(name), fs::file_time_type::clock::now() - age);
  };
  leave("hero.glb.tmp." + gone + ".0.42", std::chrono::minutes(2));   // its writer killed: removed
  leave("hero.glb.old." + gone + ".1.7", std::chrono::minutes(2));    // a kept copy of a set's write: removed
  leave("hero.glb.tmp." + gone + ".2.9", std::chrono::minutes(0));    // just written: another machine's, perhaps
  leave("hero.glb.tmp." + live + ".0.1", std::chrono::minutes(30));   // a live process's
  leave("hero.glb.tmp." + live + ".0.2", std::chrono::minutes(25 * 60));  // a day old: removed
  leave("hero.glb.tmp.notes", std::chrono::minutes(120));             // not a temporary's name
  leave("other.glb.tmp." + gone + ".0.3", std::chrono::minutes(2));   // another output's: left to its own writes
  graph::remove_stale_temporaries({dir.file("hero.glb")});
  graph::write_file_atomically(dir.file("hero.glb"), "the whole file");
  std::vector<std::string> expected = {"hero.glb", "hero.glb.tmp." + gone + ".2.9", "hero.glb.tmp." + live + ".0.1", "hero.glb.tmp.notes",
                                       "other.glb.tmp." + gone + ".0.3"};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(names_in(dir.path()), expected);
  // A write through a link leaves its temporaries beside the link's target: they are looked for there.
  dir.write("assets/hero.glb", "old");
  leave("assets/hero.glb.tmp." + gone + ".0.5", std::chrono::minutes(2));
  fs::create_symlink(dir.file("assets/hero.glb"), dir.file("linked.glb"));
  graph::remove_stale_temporaries({dir.file("linked.glb")});
  EXPECT_EQ(names_in(dir.file("assets")), std::vector<std::string>{"hero.glb"});
}

}  // namespace
}  // namespace scaffold::test
