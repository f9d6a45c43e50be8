// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/diagnostics.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace scaffold::graph {

std::string SourceFile::line(int n) const {
  int cur = 1;
  size_t start = text.compare(0, 3, kUtf8Bom) == 0 ? 3 : 0;  // as the lexer counts columns
  while (cur < n) {
    size_t nl = text.find('\n', start);
    if (nl == std::string::npos) return "";
    start = nl + 1;
    ++cur;
  }
  size_t end = text.find('\n', start);
  return text.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

std::string Diagnostic::format() const {
  std::string s = file;
  if (loc.line > 0) s += ":" + std::to_string(loc.line) + ":" + std::to_string(loc.col);
  s += severity == Severity::Error ? ": error: " : ": warning: ";
  s += message;
  if (!hint.empty()) s += "; " + hint;
  s += "\n";
  if (loc.line > 0 && !quoted.empty()) {
    // A long line (a graph written on one line by a script, a file that is no graph) is quoted
    // around the culprit only, marked where it is cut.
    constexpr int kWidth = 160, kBefore = 60;
    std::string line = quoted;
    int col = loc.col, length = loc.length;
    if (static_cast<int>(line.size()) > kWidth) {
      const int from = std::clamp(col - 1 - kBefore, 0, static_cast<int>(line.size()) - kWidth);
      const bool cut_after = from + kWidth < static_cast<int>(line.size());
      line = (from > 0 ? "..." : "") + line.substr(static_cast<size_t>(from), kWidth) + (cut_after ? "..." : "");
      col += (from > 0 ? 3 : 0) - from;
      length = std::min(length, kWidth + (from > 0 ? 3 : 0) - (col - 1));
    }
    s += "    " + line + "\n    ";
    // Keep tabs so the caret lines up under tab-indented text.
    for (int i = 1; i < col && i - 1 < static_cast<int>(line.size()); ++i)
      s += line[i - 1] == '\t' ? '\t' : ' ';
    s += "^";
    for (int i = 1; i < length; ++i) s += "~";
    s += "\n";
  }
  return s;
}

void Diagnostics::error(const SourceFile& src, Loc loc, std::string message, std::string hint) {
  items_.push_back({Diagnostic::Severity::Error, src.path, loc, std::move(message),
                    loc.line > 0 ? src.line(loc.line) : "", std::move(hint)});
}
void Diagnostics::warning(const SourceFile& src, Loc loc, std::string message, std::string hint) {
  items_.push_back({Diagnostic::Severity::Warning, src.path, loc, std::move(message),
                    loc.line > 0 ? src.line(loc.line) : "", std::move(hint)});
}
bool Diagnostics::has_errors() const {
  return std::any_of(items_.begin(), items_.end(),
                     [](const Diagnostic& d) { return d.severity == Diagnostic::Severity::Error; });
}
std::string Diagnostics::format() const {
  std::string s;
  for (const auto& d : items_) s += d.format();
  return s;
}

bool finite_number(std::string_view w, double& out) {
  if (!w.empty() && w[0] == '+') w.remove_prefix(1);
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), out);
  return ec == std::errc() && end == w.data() + w.size() && std::isfinite(out);
}

std::string brief_number(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, std::abs(v) >= 100 && std::abs(v) < 1e15 ? "%.0f" : "%.3g", v);
  return buf;
}

bool same_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](unsigned char x, unsigned char y) { return std::tolower(x) == std::tolower(y); });
}

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int sub = std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1;
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_d = 1 << 30;
  for (const auto& c : candidates) {
    const int d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  // A typo changes a few characters: allow up to a third of the word, at least 2.
  const int limit = std::max(2, static_cast<int>(word.size()) / 3);
  return best_d <= limit ? best : "";
}

}  // namespace scaffold::graph
