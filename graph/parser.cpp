// scaffold — graph engine. SPDX-License-Identifier: MIT
// A hand-written lexer and recursive-descent parser: the grammar is a dozen lines, and a
// generator would cost more than it saves while making error positions harder to control.
//
//   file  := { stmt? comment? NEWLINE }
//   stmt  := IDENT '=' (call | NUMBER)     # NUMBER only for `format = 1`
//          | call
//   call  := IDENT '(' [ arg { ',' arg } [','] ] ')'
//   arg   := IDENT '=' expr
//   expr  := NUMBER | STRING | 'true' | 'false' | list | IDENT [ '.' IDENT ]
//   list  := '[' [ expr { ',' expr } [','] ] ']'
#include "graph/parser.h"

#include <cctype>
#include <charconv>
#include <cstdlib>

namespace scaffold::graph {
namespace {

enum class Tok { Ident, Number, String, LParen, RParen, LBracket, RBracket, Comma, Equals, Dot, Newline, End, Bad };

struct Token {
  Tok kind;
  std::string text;   // identifier name, decoded string, or number text
  Loc loc;
  bool integer = false;
};

class Lexer {
 public:
  // A UTF-8 byte order mark (Windows Notepad writes one) is not part of the graph: it is skipped,
  // columns count after it, and offsets stay the file's, so `scaffold set` keeps it.
  explicit Lexer(const SourceFile& src) : src_(src) {
    if (src_.text.compare(0, 3, kUtf8Bom) == 0) pos_ = line_start_ = 3;
  }

  Token next() {
    for (;;) {
      skip_blanks();
      if (pos_ >= src_.text.size()) return make(Tok::End, pos_, 1);
      const char c = src_.text[pos_];
      if (c == '#') {  // comment to end of line
        while (pos_ < src_.text.size() && src_.text[pos_] != '\n') ++pos_;
        continue;
      }
      if (c == '\n') {
        Token t = make(Tok::Newline, pos_, 1);
        advance();
        if (depth_ > 0) continue;  // newlines inside () and [] only separate arguments
        return t;
      }
      const size_t start = pos_;
      switch (c) {
        case '(': ++depth_; advance(); return make(Tok::LParen, start, 1);
        case ')': if (depth_) --depth_; advance(); return make(Tok::RParen, start, 1);
        case '[': ++depth_; advance(); return make(Tok::LBracket, start, 1);
        case ']': if (depth_) --depth_; advance(); return make(Tok::RBracket, start, 1);
        case ',': advance(); return make(Tok::Comma, start, 1);
        case '=': advance(); return make(Tok::Equals, start, 1);
        case '.': advance(); return make(Tok::Dot, start, 1);
        case '"': return string_token();
        default: break;
      }
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        while (pos_ < src_.text.size() &&
               (std::isalnum(static_cast<unsigned char>(src_.text[pos_])) || src_.text[pos_] == '_'))
          advance();
        Token t = make(Tok::Ident, start, pos_ - start);
        t.text = src_.text.substr(start, pos_ - start);
        return t;
      }
      if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+') return number_token();
      advance();
      Token t = make(Tok::Bad, start, 1);
      t.text = std::string(1, c);
      return t;
    }
  }
  // After an error: drop depth so that the next line parses afresh.
  void reset_depth() { depth_ = 0; }

 private:
  void skip_blanks() {
    while (pos_ < src_.text.size() && (src_.text[pos_] == ' ' || src_.text[pos_] == '\t' || src_.text[pos_] == '\r'))
      advance();
  }
  void advance() {
    if (src_.text[pos_] == '\n') {
      ++line_;
      line_start_ = pos_ + 1;
    }
    ++pos_;
  }
  Token make(Tok kind, size_t start, size_t len) {
    Token t;
    t.kind = kind;
    t.loc.offset = start;
    t.loc.length = static_cast<int>(std::max<size_t>(1, len));
    // A token never spans lines (strings stop at one), so the line being read is the token's.
    t.loc.line = line_;
    t.loc.col = static_cast<int>(start - line_start_) + 1;
    return t;
  }
  Token string_token() {
    const size_t start = pos_;
    advance();
    std::string out;
    while (pos_ < src_.text.size() && src_.text[pos_] != '"' && src_.text[pos_] != '\n') {
      char c = src_.text[pos_];
      if (c == '\\' && pos_ + 1 < src_.text.size()) {
        advance();
        const char e = src_.text[pos_];
        c = e == 'n' ? '\n' : e == 't' ? '\t' : e;
      }
      out += c;
      advance();
    }
    if (pos_ >= src_.text.size() || src_.text[pos_] != '"') {
      Token t = make(Tok::Bad, start, pos_ - start);
      t.text = "unterminated string";
      return t;
    }
    advance();
    Token t = make(Tok::String, start, pos_ - start);
    t.text = std::move(out);
    return t;
  }
  Token number_token() {
    const size_t start = pos_;
    if (src_.text[pos_] == '-' || src_.text[pos_] == '+') advance();
    bool integer = true;
    auto digits = [&] {
      while (pos_ < src_.text.size() && std::isdigit(static_cast<unsigned char>(src_.text[pos_]))) advance();
    };
    digits();
    if (pos_ < src_.text.size() && src_.text[pos_] == '.') {
      integer = false;
      advance();
      digits();
    }
    if (pos_ < src_.text.size() && (src_.text[pos_] == 'e' || src_.text[pos_] == 'E')) {
      integer = false;
      advance();
      if (pos_ < src_.text.size() && (src_.text[pos_] == '-' || src_.text[pos_] == '+')) advance();
      digits();
    }
    Token t = make(Tok::Number, start, pos_ - start);
    t.text = src_.text.substr(start, pos_ - start);
    t.integer = integer;
    char* end = nullptr;
    std::strtod(t.text.c_str(), &end);
    if (t.text == "-" || t.text == "+" || end != t.text.c_str() + t.text.size()) {
      t.kind = Tok::Bad;
      t.text = "malformed number '" + t.text + "'";
    }
    return t;
  }

  const SourceFile& src_;
  size_t pos_ = 0;
  int line_ = 1;
  size_t line_start_ = 0;
  int depth_ = 0;
};

struct SyntaxError {
  Loc loc;
  std::string message;
  bool resume_here = false;  // the current token begins the next statement: parse on from it
};

class Parser {
 public:
  Parser(const SourceFile& src, Diagnostics& diags) : src_(src), diags_(diags), lex_(src) { tok_ = lex_.next(); }

  GraphAst file() {
    GraphAst ast;
    ast.src = src_;
    while (tok_.kind != Tok::End) {
      if (tok_.kind == Tok::Newline) {
        take();
        continue;
      }
      try {
        statement(ast);
        if (tok_.kind != Tok::Newline && tok_.kind != Tok::End)
          throw SyntaxError{tok_.loc, "expected the end of the line, found " + what(tok_)};
      } catch (const SyntaxError& e) {
        diags_.error(src_, e.loc, e.message);
        if (e.resume_here)
          lex_.reset_depth();
        else
          recover();
      }
    }
    return ast;
  }

  std::optional<Expr> single_value() {
    // Quoted strings and lists parse strictly. Anything else that is not a number or a boolean
    // is taken as a bare string, so `--set m.path=a.obj` and `--set m.up=+z` need no quotes.
    const std::string& t = src_.text;
    const size_t first = t.find_first_not_of(' ');
    if (first != std::string::npos && t[first] != '"' && t[first] != '[') {
      const bool plain = tok_.kind == Tok::Number || (tok_.kind == Tok::Ident && (tok_.text == "true" || tok_.text == "false"));
      if (plain) {
        try {
          Expr e = expr();
          if (tok_.kind == Tok::End || tok_.kind == Tok::Newline) return e;
        } catch (const SyntaxError&) {
        }
      }
      Expr e;
      e.loc = Loc{1, static_cast<int>(first) + 1, static_cast<int>(t.size() - first), first};
      e.literal = Literal::of_string(t.substr(first));
      return e;
    }
    try {
      Expr e = expr();
      if (tok_.kind != Tok::End && tok_.kind != Tok::Newline)
        throw SyntaxError{tok_.loc, "unexpected " + what(tok_) + " after the value"};
      return e;
    } catch (const SyntaxError& e) {
      diags_.error(src_, e.loc, e.message);
      return std::nullopt;
    }
  }

 private:
  Token take() {
    Token t = tok_;
    last_ = t.loc;
    tok_ = lex_.next();
    if (tok_.kind == Tok::Bad) throw SyntaxError{tok_.loc, tok_.text.size() > 1 ? tok_.text : "unexpected character '" + tok_.text + "'"};
    return t;
  }
  Token expect(Tok kind, const std::string& wanted) {
    if (tok_.kind != kind) throw SyntaxError{tok_.loc, "expected " + wanted + ", found " + what(tok_)};
    return take();
  }
  static std::string what(const Token& t) {
    switch (t.kind) {
      case Tok::Ident: return "'" + t.text + "'";
      case Tok::Number: return "number " + t.text;
      case Tok::String: return "a string";
      case Tok::LParen: return "'('";
      case Tok::RParen: return "')'";
      case Tok::LBracket: return "'['";
      case Tok::RBracket: return "']'";
      case Tok::Comma: return "','";
      case Tok::Equals: return "'='";
      case Tok::Dot: return "'.'";
      case Tok::Newline: return "the end of the line";
      case Tok::End: return "the end of the file";
      case Tok::Bad: return t.text;
    }
    return "?";
  }
  void recover() {
    lex_.reset_depth();
    while (tok_.kind != Tok::Newline && tok_.kind != Tok::End) {
      tok_ = lex_.next();
      if (tok_.kind == Tok::Bad) continue;
    }
    lex_.reset_depth();
  }

  void statement(GraphAst& ast) {
    if (tok_.kind == Tok::Bad) throw SyntaxError{tok_.loc, tok_.text.size() > 1 ? tok_.text : "unexpected character '" + tok_.text + "'"};
    Token first = expect(Tok::Ident, "a name or a node call");
    if (tok_.kind == Tok::LParen) {
      Statement s;
      s.call = call(first);
      ast.statements.push_back(std::move(s));
      return;
    }
    expect(Tok::Equals, "'=' or '('");
    if (first.text == "format" && tok_.kind == Tok::Number) {
      Token n = take();
      if (ast.format) throw SyntaxError{first.loc, "the version line 'format = ...' appears twice"};
      if (!ast.statements.empty()) throw SyntaxError{first.loc, "the version line 'format = 1' must come first"};
      ast.format = std::strtod(n.text.c_str(), nullptr);
      ast.format_loc = n.loc;
      return;
    }
    Token type = expect(Tok::Ident, "a node type such as LoadMesh(...)");
    if (tok_.kind != Tok::LParen) throw SyntaxError{tok_.loc, "expected '(' after '" + type.text + "', found " + what(tok_)};
    Statement s;
    s.name = first.text;
    s.name_loc = first.loc;
    s.call = call(type);
    ast.statements.push_back(std::move(s));
  }

  Call call(const Token& type) {
    Call c;
    c.type = type.text;
    c.type_loc = type.loc;
    expect(Tok::LParen, "'('");
    while (tok_.kind != Tok::RParen) {
      Token key = expect(Tok::Ident, "a parameter name or ')'");
      if (tok_.kind != Tok::Equals)
        throw SyntaxError{tok_.loc, "expected '=' after '" + key.text + "': arguments are named, as in " + key.text + " = ..."};
      take();
      Arg a;
      a.key = key.text;
      a.key_loc = key.loc;
      a.value = expr();
      c.args.push_back(std::move(a));
      if (tok_.kind == Tok::Comma) {
        take();
        continue;
      }
      if (tok_.kind == Tok::RParen) break;
      // Inside a call the lines run on, so a ')' left out shows only where the next statement
      // begins (a name at the start of a line), or at the file's end: point after the last
      // argument, at the call left open, and parse on from that statement. An indented line is
      // more of the call, after a ',' left out.
      if (tok_.kind == Tok::End || tok_.loc.line > last_.line) {
        Loc after = last_;
        after.offset += static_cast<size_t>(last_.length);
        after.col += last_.length;
        after.length = 1;
        const bool next_statement = tok_.kind == Tok::Ident && tok_.loc.col == 1;
        if (tok_.kind != Tok::End && !next_statement)
          throw SyntaxError{after, "expected ',' after this argument (or ')' to close " + type.text + "( from line " + std::to_string(type.loc.line) +
                                       "), but line " + std::to_string(tok_.loc.line) + " goes on with " + what(tok_)};
        const std::string found = tok_.kind == Tok::End ? "the file ends" : "line " + std::to_string(tok_.loc.line) + " begins with " + what(tok_);
        throw SyntaxError{after, type.text + "( on line " + std::to_string(type.loc.line) + " is not closed: expected ',' or ')' after this argument, but " + found,
                          next_statement};
      }
      throw SyntaxError{tok_.loc, "expected ',' or ')', found " + what(tok_)};
    }
    c.close_paren = tok_.loc.offset;
    take();
    return c;
  }

  // `depth`: the lists this value is inside. No parameter takes a list of lists, and a file of
  // 200,000 '[' overflowed the stack, so nesting stops with an error at kMostNestedLists.
  static constexpr int kMostNestedLists = 16;
  Expr expr(int depth = 0) {
    Expr e;
    e.loc = tok_.loc;
    switch (tok_.kind) {
      case Tok::Number: {
        Token n = take();
        e.literal = Literal::of_number(std::strtod(n.text.c_str(), nullptr), n.integer);
        return e;
      }
      case Tok::String: {
        Token s = take();
        e.literal = Literal::of_string(s.text);
        return e;
      }
      case Tok::LBracket: {
        if (depth == kMostNestedLists)
          throw SyntaxError{tok_.loc, "lists nested " + std::to_string(kMostNestedLists + 1) + " deep: a list holds numbers, strings and booleans"};
        take();
        std::vector<Literal> items;
        while (tok_.kind != Tok::RBracket) {
          Expr item = expr(depth + 1);
          if (item.kind == Expr::Kind::Ref)
            throw SyntaxError{item.loc, "a list holds numbers, strings and booleans, not a reference to '" + item.ref_name + "'"};
          items.push_back(item.literal);
          if (tok_.kind == Tok::Comma) {
            take();
            continue;
          }
          if (tok_.kind != Tok::RBracket) throw SyntaxError{tok_.loc, "expected ',' or ']', found " + what(tok_)};
        }
        const size_t end = tok_.loc.offset + 1;
        take();
        e.literal = Literal::of_list(std::move(items));
        e.loc.length = static_cast<int>(end - e.loc.offset);
        return e;
      }
      case Tok::Ident: {
        Token id = take();
        if (id.text == "true" || id.text == "false") {
          e.literal = Literal::of_bool(id.text == "true");
          return e;
        }
        e.kind = Expr::Kind::Ref;
        e.ref_name = id.text;
        if (tok_.kind == Tok::Dot) {
          take();
          Token port = expect(Tok::Ident, "an output name after '.'");
          e.ref_port = port.text;
          e.loc.length = static_cast<int>(port.loc.offset + port.loc.length - e.loc.offset);
        }
        return e;
      }
      default:
        throw SyntaxError{tok_.loc, "expected a value (number, \"string\", true/false, [list] or a node name), found " + what(tok_)};
    }
  }

  const SourceFile& src_;
  Diagnostics& diags_;
  Lexer lex_;
  Token tok_;
  Loc last_;  // the last token taken
};

}  // namespace

GraphAst parse_graph(SourceFile src, Diagnostics& diags) {
  Parser p(src, diags);
  try {
    return p.file();
  } catch (const SyntaxError& e) {  // from the very first token
    diags.error(src, e.loc, e.message);
    GraphAst ast;
    ast.src = std::move(src);
    return ast;
  }
}

std::optional<Expr> parse_value(const SourceFile& src, Diagnostics& diags) {
  try {
    Parser p(src, diags);
    return p.single_value();
  } catch (const SyntaxError& e) {
    diags.error(src, e.loc, e.message);
    return std::nullopt;
  }
}

}  // namespace scaffold::graph
