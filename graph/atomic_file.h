// scaffold — graph engine. SPDX-License-Identifier: MIT
// Atomic file output: write to a temporary file beside the target, then rename over it, so a
// reader (or a crash) never sees half a file. An unchanged file is left alone so that its mtime
// stays and build systems do not rebuild what depends on it.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace scaffold::graph {

enum class WriteResult { Written, Unchanged };

// Whether a read-only file at a path written is refused (a user's output, a graph file: below)
// or replaced (the cache's own files, whoever of a team sharing the cache wrote them).
enum class ReadOnly { Refuse, Replace };

// Writes `bytes` to `path` by temp file + rename, creating parent folders. If `path` already
// holds exactly these bytes it is not touched; a read-only file that does not is not replaced
// (an error, as below). A file replaced keeps its permissions, and a
// symbolic link at `path` stays: the file it points to is written (written_path), as an editor
// writes through a link, so that an output linked into a game's asset folder lands there. Throws
// std::runtime_error naming the path.
WriteResult write_file_atomically(const std::string& path, const std::string& bytes, ReadOnly read_only = ReadOnly::Refuse);

// Where a write to `path` lands: the file a symbolic link there points to, through any chain of
// links (that of a link to nothing is made); `path` itself if it is no link. Throws
// std::runtime_error naming `path` for a loop of links.
std::string written_path(const std::string& path);

// The file `path` names, to tell two paths of one file apart (an output and an input, or two
// sinks' files): through any symbolic link at it, as writes go (written_path), and any in its
// folders; the path itself where that cannot be found (a loop of links, which its read or write
// reports).
std::string file_key(const std::string& path);

// Removes the temporaries and kept copies beside `paths` (`hero.glb.tmp.<pid>...`) that a write
// killed where no handler runs left (kill -9, a crash, a power cut): those of a process gone for a
// minute (a process of that number on another machine sharing the folder would have renamed its
// own long since), and any a day old, whoever made it. Sinks call it before they write; the cache
// does not, since its folders hold thousands of entries: it removes its own as it trims.
void remove_stale_temporaries(const std::vector<std::string>& paths);
// Whether `path` is such a temporary or kept copy, stale by that rule.
bool stale_temporary(const std::string& path);

// Writes files that belong together (an .obj, its .mtl and its textures; an FBX and its textures)
// as one: each to a temporary file beside its target first, then each renamed over its target in the
// order given. A file that cannot be written leaves every target as it was; a rename that fails
// puts back what the renames before it replaced. So the set is never half old, half new, and a
// reader never finds a file naming another not yet there (give the named files first). Files that
// already hold their bytes are not touched. Throws std::runtime_error naming the path that failed.
std::vector<WriteResult> write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files,
                                               ReadOnly read_only = ReadOnly::Refuse);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporary files writes in
// progress have made (a build system's Ctrl-C would leave `hero.glb.tmp.<pid>...` beside the
// outputs), then end the process as the signal would have. For commands that do not catch these
// signals themselves.
void remove_temporaries_on_signal();
// Removes the temporary files of writes in progress; safe to call from a signal handler.
void remove_temporaries() noexcept;

// Reads a whole file; throws std::runtime_error naming the path if it cannot.
std::string read_file(const std::string& path);

// A path's extension in lower case, with its dot (".glb"); "" if it has none.
std::string lower_extension(const std::string& path);

}  // namespace scaffold::graph
