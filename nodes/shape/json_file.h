// scaffold — shape library. SPDX-License-Identifier: MIT
// Hand-edited JSON files (target vectors, joints): errors that name the file and line.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace scaffold::shape {

// Parses `text`, read from `path`. A syntax error throws std::runtime_error
// "path:line:col: not valid JSON: what nlohmann says is wrong".
nlohmann::ordered_json parse_json_file(const std::string& text, const std::string& path);

// The line of the first `"key"` at or after byte `from` of `text`, which moves `from` there; 0 if
// there is none (nlohmann keeps no positions, so a value's line is found by its key).
int json_key_line(const std::string& text, const std::string& key, size_t& from);

}  // namespace scaffold::shape
