// scaffold — graph engine. SPDX-License-Identifier: MIT
// Diagnostics that point into the user's file: `file:line:col: error: message`, the line quoted
// with a caret under the culprit, and a hint when there is one (ninja's lexer, Bazel's BUILD).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace scaffold::graph {

// The UTF-8 byte order mark some editors put at the start of a text file (Windows Notepad).
inline constexpr const char* kUtf8Bom = "\xEF\xBB\xBF";
// A text file's contents without that mark.
inline std::string without_bom(const std::string& text) { return text.compare(0, 3, kUtf8Bom) == 0 ? text.substr(3) : text; }

struct SourceFile {
  std::string path;  // as shown to the user
  std::string text;
  std::string line(int n) const;  // 1-based, without the newline
};

struct Loc {
  int line = 0, col = 0;  // 1-based; 0 = no position
  int length = 1;         // characters to underline
  size_t offset = 0;      // byte offset into the text
};

struct Diagnostic {
  enum class Severity { Error, Warning };
  Severity severity = Severity::Error;
  std::string file;
  Loc loc;
  std::string message;
  std::string quoted;  // the source line, if known
  std::string hint;    // "did you mean 'depth'?", shown after the message
  std::string format() const;
};

class Diagnostics {
 public:
  void error(const SourceFile& src, Loc loc, std::string message, std::string hint = "");
  void warning(const SourceFile& src, Loc loc, std::string message, std::string hint = "");
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  bool has_errors() const;
  const std::vector<Diagnostic>& items() const { return items_; }
  std::string format() const;

 private:
  std::vector<Diagnostic> items_;
};

// A finite decimal number that is the whole of `word` (a leading '+' allowed): what the text
// files scaffold reads mean by a number. Not "nan", "inf" or hexadecimal, which strtod takes too.
bool finite_number(std::string_view word, double& out);

// A measured number for a message: three significant figures, and no exponent from 0.001 up
// ("1234" for 1234.4, where %.3g writes "1.23e+03").
std::string brief_number(double v);

// Whether two names are one but for (ASCII) case, as Windows reads file names.
bool same_ignoring_case(std::string_view a, std::string_view b);

// Levenshtein distance, for did-you-mean hints.
int edit_distance(const std::string& a, const std::string& b);
// The candidate nearest to `word`, or "" if none is close enough to be a plausible typo.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace scaffold::graph
