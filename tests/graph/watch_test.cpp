// scaffold — tests. SPDX-License-Identifier: MIT
// What `scaffold run --watch` sees as a change to a file: a save in place, a save by rename, a
// file deleted or come back; not a file left alone.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "graph/watch.h"
#include "test_util.h"

namespace scaffold::test {
namespace {
namespace fs = std::filesystem;

TEST(FileStamps, SeeEverySaveAndNothingElse) {
  TempDir dir;
  const std::string a = dir.write("a.svg", "<svg/>"), b = dir.write("b.obj", "v 0 0 0\n"), gone = dir.file("later.txt");
  const graph::FileStamps stamps({a, b, gone});
  EXPECT_TRUE(stamps.changed().empty());
  // Read, not written: unchanged.
  (void)read(a);
  EXPECT_TRUE(stamps.changed().empty());
  // Written in place, longer.
  dir.write("a.svg", "<svg></svg>");
  EXPECT_EQ(stamps.changed(), std::vector<std::string>{a});
  // Written in place with as many bytes: its modification time tells (set here rather than slept for).
  const graph::FileStamps same_size({b});
  dir.write("b.obj", "v 1 0 0\n");
  const struct timespec times[2] = {{0, UTIME_OMIT}, {1'700'000'000, 123}};
  ASSERT_EQ(::utimensat(AT_FDCWD, b.c_str(), times, 0), 0);
  EXPECT_EQ(same_size.changed(), std::vector<std::string>{b});
  // Saved the way editors save: a new file renamed over the old one.
  const graph::FileStamps renamed({b});
  const std::string tmp = dir.write("b.obj.tmp", "v 1 0 0\n");
  ASSERT_EQ(::utimensat(AT_FDCWD, tmp.c_str(), times, 0), 0);  // even with the same size and time
  fs::rename(tmp, b);
  EXPECT_EQ(renamed.changed(), std::vector<std::string>{b});
  // A file that was missing and is now there, and one deleted.
  const graph::FileStamps later({gone, a});
  dir.write("later.txt", "x");
  fs::remove(a);
  EXPECT_EQ(later.changed(), (std::vector<std::string>{gone, a}));
}

}  // namespace
}  // namespace scaffold::test
