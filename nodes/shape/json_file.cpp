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
  } catch (const nlohmann::json::out_of_range& e) {
    // A number too large for a double ("number overflow parsing '1e400'"), which carries no
    // offset: placed where the number first stands in the text.
    std::string what = e.what();
    if (const size_t id = what.find("] "); id != std::string::npos) what = what.substr(id + 2);
    const size_t q = what.find('\''), r = q == std::string::npos ? q : what.find('\'', q + 1);
    const size_t at = r == std::string::npos ? std::string::npos : text.find(what.substr(q + 1, r - q - 1));
    std::string where = path;
    if (at != std::string::npos) {
      const size_t start = text.rfind('\n', at);
      where += ":" + std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n')) + ":" +
               std::to_string(start == std::string::npos ? at + 1 : at - start);
    }
    throw std::runtime_error(where + ": not valid JSON: " + what);
  }
}

int json_key_line(const std::string& text, const std::string& key, size_t& from) {
  const size_t at = text.find("\"" + key + "\"", from);
  if (at == std::string::npos) return 0;
  from = at;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

}  // namespace scaffold::shape
