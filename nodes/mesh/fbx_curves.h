// scaffold — mesh library. SPDX-License-Identifier: MIT
// An FBX file's animation curves, as the file keys them: read, edited and written back in place,
// so that Assimp reads a cubic curve as the FBX SDK plays it.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace scaffold {

// One AnimationCurve object: its keys' FBX times (46,186,158,000 a second) and values, and the
// keys' attributes as the file shares them (`flags` and four `data` floats each, for `refcount`
// keys in turn: a right slope, the next key's left slope, their weights packed into the third's
// bits, velocities).
struct FbxCurve {
  int64_t id = 0;
  std::vector<int64_t> times;
  std::vector<float> values;
  std::vector<int32_t> flags;
  std::vector<float> data;
  std::vector<int32_t> refcount;
};

// `bytes`, an FBX file (binary, 6.1 to 7.x, or ASCII), with every AnimationCurve passed through
// `edit`, which says whether it changed it; those it changed are written back, and every other
// byte of the file is as it was (a binary file's nodes moved along where a curve grew). nullopt
// when no curve changed, or when the file is not one this reads (Assimp then reads it, and
// reports what is wrong with it, as before).
std::optional<std::string> edited_fbx_curves(const std::string& bytes, const std::function<bool(FbxCurve&)>& edit);

// A curve's cubic spans (a Maya or Max key's tangents, which Assimp does not read: it plays every
// curve linearly between its keys) as linear keys that follow them, each span cut into as many
// even steps (up to 256) as keep the line within a hundred-thousandth of the values' size of the
// curve; a constant span becomes a key held to just before the next. Returns whether it changed
// anything (a linear curve is left as it is).
bool linear_fbx_curve(FbxCurve& curve);

}  // namespace scaffold
