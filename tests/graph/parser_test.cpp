// scaffold — tests. SPDX-License-Identifier: MIT
// The graph file's syntax: what parses, and where syntax errors point.
#include <gtest/gtest.h>

#include "graph/diagnostics.h"
#include "graph/parser.h"

namespace scaffold::graph {
namespace {

GraphAst parse(const std::string& text, Diagnostics& d) { return parse_graph(SourceFile{"g.graph", text}, d); }

TEST(Parser, StatementsValuesAndComments) {
  Diagnostics d;
  GraphAst ast = parse(
      "format = 1  # version\n"
      "# a comment line\n"
      "m = LoadMesh(path = \"a b.obj\", up = \"+z\")\n"
      "f = Fit(outlines = h.vectors, step = 0.05, n = -3, ok = true, div = [5, 5, 2],\n"
      "        # a comment inside a call\n"
      "        name = \"q\\\"uote\")\n"
      "SaveMesh(mesh = m, path = \"out.glb\",)\n",
      d);
  ASSERT_FALSE(d.has_errors()) << d.format();
  ASSERT_TRUE(ast.format);
  EXPECT_EQ(*ast.format, 1);
  ASSERT_EQ(ast.statements.size(), 3u);
  EXPECT_EQ(ast.statements[0].name, "m");
  EXPECT_EQ(ast.statements[0].call.type, "LoadMesh");
  EXPECT_EQ(ast.statements[0].call.args[0].value.literal.text, "a b.obj");
  const auto& f = ast.statements[1].call.args;
  EXPECT_EQ(f[0].value.kind, Expr::Kind::Ref);
  EXPECT_EQ(f[0].value.ref_name, "h");
  EXPECT_EQ(f[0].value.ref_port, "vectors");
  EXPECT_DOUBLE_EQ(f[1].value.literal.number, 0.05);
  EXPECT_FALSE(f[1].value.literal.is_integer);
  EXPECT_TRUE(f[2].value.literal.is_integer);
  EXPECT_EQ(f[2].value.literal.number, -3);
  EXPECT_TRUE(f[3].value.literal.boolean);
  EXPECT_EQ(f[4].value.literal.canonical(), "[5, 5, 2]");
  EXPECT_EQ(f[5].value.literal.text, "q\"uote");
  EXPECT_TRUE(ast.statements[2].name.empty());  // a sink
  // Spans cover the value's text, so `set` can replace it.
  const Expr& step = f[1].value;
  EXPECT_EQ(ast.src.text.substr(step.loc.offset, step.loc.length), "0.05");
  EXPECT_EQ(step.loc.line, 4);
  EXPECT_EQ(step.loc.col, 38);
}

TEST(Parser, SyntaxErrorsPointAtTheCulpritAndAllAreReported) {
  Diagnostics d;
  parse(
      "format = 1\n"
      "a = Foo(x = )\n"
      "b = Bar(y 3)\n"
      "c = Baz(s = \"open)\n",
      d);
  ASSERT_EQ(d.items().size(), 3u) << d.format();
  EXPECT_EQ(d.items()[0].loc.line, 2);
  EXPECT_EQ(d.items()[0].loc.col, 13);
  EXPECT_NE(d.items()[0].message.find("expected a value"), std::string::npos);
  EXPECT_EQ(d.items()[1].loc.line, 3);
  EXPECT_EQ(d.items()[1].loc.col, 11);
  EXPECT_NE(d.items()[1].message.find("expected '=' after 'y'"), std::string::npos);
  EXPECT_EQ(d.items()[2].loc.line, 4);
  EXPECT_NE(d.items()[2].message.find("unterminated string"), std::string::npos);
  // The formatted message quotes the line and puts a caret under the column.
  const std::string text = d.items()[1].format();
  EXPECT_NE(text.find("g.graph:3:11: error: "), std::string::npos) << text;
  EXPECT_NE(text.find("    b = Bar(y 3)\n              ^"), std::string::npos) << text;
}

// A ')' left out shows only where the next statement begins, since a call's lines run on: the
// error points after the last argument of the call left open, and the next statement still parses.
TEST(Parser, ACallLeftOpenIsNamedAndTheNextStatementStillParses) {
  Diagnostics d;
  GraphAst ast = parse(
      "format = 1\n"
      "a = Foo(x = 1,\n"
      "        y = \"p.png\"\n"
      "b = Bar(z = a)\n"
      "c = Baz(w = 2",
      d);
  ASSERT_EQ(d.items().size(), 2u) << d.format();
  EXPECT_EQ(d.items()[0].loc.line, 3);
  EXPECT_EQ(d.items()[0].loc.col, 20);  // just after "p.png"
  EXPECT_NE(d.items()[0].message.find("Foo( on line 2 is not closed"), std::string::npos) << d.items()[0].message;
  EXPECT_NE(d.items()[0].message.find("line 4 begins with"), std::string::npos) << d.items()[0].message;
  EXPECT_EQ(d.items()[1].loc.line, 5);
  EXPECT_NE(d.items()[1].message.find("Baz( on line 5 is not closed"), std::string::npos) << d.items()[1].message;
  EXPECT_NE(d.items()[1].message.find("the file ends"), std::string::npos) << d.items()[1].message;
  ASSERT_EQ(ast.statements.size(), 1u);
  EXPECT_EQ(ast.statements[0].name, "b");
  // An indented line is more of the call: a ',' left out, said once.
  Diagnostics comma;
  parse("format = 1\na = Foo(x = 1\n        y = 2)\nb = Bar(z = a)\n", comma);
  ASSERT_EQ(comma.items().size(), 1u) << comma.format();
  EXPECT_EQ(comma.items()[0].loc.line, 2);
  EXPECT_NE(comma.items()[0].message.find("expected ',' after this argument (or ')' to close Foo( from line 2), but line 3 goes on with 'y'"),
            std::string::npos) << comma.items()[0].message;
}

TEST(Parser, VersionLineMustComeFirstAndOnce) {
  Diagnostics d;
  parse("a = Foo()\nformat = 1\n", d);
  ASSERT_TRUE(d.has_errors());
  EXPECT_NE(d.format().find("must come first"), std::string::npos);
}

TEST(Parser, AByteOrderMarkIsNotPartOfTheGraph) {
  // Windows Notepad starts a UTF-8 file with one.
  Diagnostics d;
  GraphAst ast = parse("\xEF\xBB\xBF" "format = 1\nm = LoadMesh(path = \"a.obj\")\n", d);
  EXPECT_FALSE(d.has_errors()) << d.format();
  ASSERT_EQ(ast.statements.size(), 1u);
  // Columns on the first line count after it, and the line quoted leaves it out.
  Diagnostics e;
  parse("\xEF\xBB\xBF" "format = 1 )\n", e);
  ASSERT_TRUE(e.has_errors());
  EXPECT_NE(e.format().find("g.graph:1:12: error"), std::string::npos) << e.format();
  EXPECT_NE(e.format().find("\n    format = 1 )\n               ^"), std::string::npos) << e.format();
}

TEST(TextFiles, ANumberIsAFiniteDecimalAndReadsBackBriefly) {
  // What the anatomy, zone and mesh files call a number: not what strtod also takes.
  double v = 0;
  EXPECT_TRUE(finite_number("+2.5e1", v));
  EXPECT_EQ(v, 25);
  for (const char* w : {"nan", "inf", "-infinity", "0x10", "1e999", "1.5m", "", "+"}) EXPECT_FALSE(finite_number(w, v)) << w;
  // A measured number in a message: no exponent from 0.001 up.
  EXPECT_EQ(brief_number(1234.4), "1234");
  EXPECT_EQ(brief_number(28.28), "28.3");
  EXPECT_EQ(brief_number(20), "20");
  EXPECT_EQ(brief_number(0.0125), "0.0125");
}

TEST(Parser, ReferencesCannotGoInLists) {
  Diagnostics d;
  parse("format = 1\na = Foo(x = [1, m])\n", d);
  ASSERT_TRUE(d.has_errors());
  EXPECT_NE(d.format().find("not a reference to 'm'"), std::string::npos) << d.format();
}

TEST(Parser, ListsNestedTooDeepAreAnErrorNotACrash) {
  // A file of 200,000 '[' overflowed the stack (found by fuzzing the graph engine). No parameter
  // takes a list of lists; 16 deep still parses (the check then says what the parameter takes).
  Diagnostics d;
  parse("format = 1\na = Foo(x = " + std::string(200000, '[') + ")\nb = Foo(y = 2)\n", d);
  ASSERT_TRUE(d.has_errors());
  EXPECT_NE(d.format().find("g.graph:2:29: error: lists nested 17 deep: a list holds numbers, strings and booleans"), std::string::npos)
      << d.format().substr(0, 400);
  // The line of 200,000 characters is quoted around the culprit, cut where it goes on, the caret
  // still under it.
  EXPECT_NE(d.format().find("\n    a = Foo(x = " + std::string(148, '[') + "...\n    " + std::string(28, ' ') + "^\n"), std::string::npos)
      << d.format().substr(0, 400);
  EXPECT_LT(d.format().size(), 600u);
  Diagnostics set;
  EXPECT_FALSE(parse_value(SourceFile{"--set", std::string(100000, '[')}, set));
  EXPECT_TRUE(set.has_errors());
  Diagnostics ok;
  parse("format = 1\na = Foo(x = " + std::string(16, '[') + "1" + std::string(16, ']') + ")\n", ok);
  EXPECT_FALSE(ok.has_errors()) << ok.format();
}

TEST(Parser, ParseValueTakesBareWordsAsStrings) {
  Diagnostics d;
  auto v = parse_value(SourceFile{"--set", "out/a.glb"}, d);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->literal.text, "out/a.glb");
  auto n = parse_value(SourceFile{"--set", "0.25"}, d);
  ASSERT_TRUE(n);
  EXPECT_DOUBLE_EQ(n->literal.number, 0.25);
}

}  // namespace
}  // namespace scaffold::graph
