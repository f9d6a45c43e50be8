// scaffold — shape library. SPDX-License-Identifier: MIT
#include "nodes/shape/json_file.h"

#include <algorithm>
#include <stdexcept>

namespace scaffold::shape {

nlohmann::ordered_json parse_json_file(const std::string& text, const std::string& path) {
  try {
    return nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann reports a byte offset: made a line and column, in the form editors jump to. Its
    // message repeats them after an id ("[json.exception.parse_error.101] parse error at line 2,
    // column 14: syntax error ..."): only what follows is kept.
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') ++line, col = 1;
      else ++col;
    }
    std::string what = e.what();
    const size_t column = what.find("column ");
    const size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw std::runtime_error(path + ":" + std::to_string(line) + ":" + std::to_string(col) + ": not valid JSON: " + what);
  }
}

int json_key_line(const std::string& text, const std::string& key, size_t& from) {
  const size_t at = text.find("\"" + key + "\"", from);
  if (at == std::string::npos) return 0;
  from = at;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

}  // namespace scaffold::shape
