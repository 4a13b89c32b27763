#include "hil/input/yaml_document.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <sstream>
#include <string_view>

namespace hil::input {
namespace {

// Finds where each document starts (the parser's events, no nodes built).
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
  }
  void OnMapEnd() override {}
  YAML::Mark start;
};

}  // namespace

YamlDocumentError::YamlDocumentError(const std::string& file, int line, int column,
                                     const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      line_(line),
      column_(column),
      message_(message) {}

YAML::Node load_yaml_document(const std::string& text, const std::string& file) {
  // Never YAML::LoadAll: yaml-cpp 0.7 loops forever (allocating a null document per turn) on a
  // token it cannot start a node with, such as a stray ',' at the top level. The parser is asked
  // for at most two documents instead: the first, and whether anything follows it.
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts h;
    if (!parser.HandleNextDocument(h)) return YAML::Node(YAML::NodeType::Null);  // empty, or comments only
    const YAML::Mark first = h.start;
    if (parser.HandleNextDocument(h)) {
      const YAML::Mark m = h.start;
      const int line = m.line < 0 ? 1 : m.line + 1;
      const int column = m.column < 0 ? 1 : m.column + 1;
      // The text of the line the parser stopped on (marks count lines and characters, not bytes).
      std::size_t at = 0;
      for (int l = 0; l < m.line && at != std::string::npos; ++l) {
        at = text.find('\n', at);
        if (at != std::string::npos) ++at;
      }
      const std::string_view rest = at == std::string::npos
                                        ? std::string_view()
                                        : std::string_view(text).substr(at, text.find('\n', at) - at);
      // After a "..." (the end of a document) a bare document may start without "---".
      bool after_end = false;
      if (at != std::string::npos && at > 0) {
        std::size_t e = at - 1;  // the '\n' ending the previous line
        while (e > 0) {
          const std::size_t b = text.rfind('\n', e - 1);
          const std::size_t from = b == std::string::npos ? 0 : b + 1;
          const std::string_view l = std::string_view(text).substr(from, e - from);
          const std::size_t nb = l.find_first_not_of(" \t\r");
          if (nb != std::string_view::npos && l[nb] != '#') {
            after_end = l.substr(0, 3) == "...";
            break;
          }
          if (b == std::string::npos) break;
          e = b;
        }
      }
      const bool marker =
          after_end || (m.column == 0 && (rest.substr(0, 3) == "---" || rest.substr(0, 3) == "..." ||
                                          (!rest.empty() && rest.front() == '%')));
      // The parser did not move (a token no node can start with), or stopped at one after the
      // document: a syntax error there. A "---" (or "...", a directive) starts a second document.
      if (!mark_before(first, m) || !marker) {
        const std::size_t c = static_cast<std::size_t>(std::max(m.column, 0));
        std::string what = "text";
        if (c < rest.size() && static_cast<unsigned char>(rest[c]) >= 0x20) {
          what = "'";
          what += rest[c];
          what += '\'';
        }
        throw YamlDocumentError(file, line, column,
                                "YAML syntax error: unexpected " + what + " (it starts no value here)");
      }
      throw YamlDocumentError(
          file, line, column,
          "a second YAML document: this file holds one document (remove the '---' and what "
          "follows, or put it in a file of its own)");
    }
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // ParserException, and DeepRecursion (nesting beyond yaml-cpp's limit), carry a mark.
    throw YamlDocumentError(file, e.mark.line + 1, e.mark.column + 1, "YAML syntax error: " + e.msg);
  }
}

bool mark_before(const YAML::Mark& a, const YAML::Mark& b) noexcept {
  return a.line < b.line || (a.line == b.line && a.column < b.column);
}

YAML::Mark value_mark(const YAML::Node& key, const YAML::Node& value) {
  const YAML::Mark k = key.Mark();
  if (!value.IsDefined() || value.IsNull()) return k;
  const YAML::Mark v = value.Mark();
  if (v.line < 0 || mark_before(v, k)) return k;
  return v;
}

YAML::Mark element_mark(const YAML::Mark& context, const YAML::Node& element) {
  if (!element.IsDefined()) return context;
  const YAML::Mark v = element.Mark();
  if (v.line < 0 || (context.line >= 0 && mark_before(v, context))) return context;
  return v;
}

}  // namespace hil::input
