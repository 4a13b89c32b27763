#include "hil/input/yaml_document.hpp"

#include <yaml-cpp/eventhandler.h>

#include <sstream>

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

YAML::Mark second_document_start(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts h;
  (void)parser.HandleNextDocument(h);
  if (!parser.HandleNextDocument(h)) return YAML::Mark::null_mark();
  return h.start;
}

}  // namespace

YamlDocumentError::YamlDocumentError(const std::string& file, int line, int column,
                                     const std::string& message)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      line_(line),
      column_(column),
      message_(message) {}

YAML::Node load_yaml_document(const std::string& text, const std::string& file) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    // ParserException, and DeepRecursion (nesting beyond yaml-cpp's limit), carry a mark.
    throw YamlDocumentError(file, e.mark.line + 1, e.mark.column + 1, "YAML syntax error: " + e.msg);
  }
  if (docs.size() > 1) {
    YAML::Mark m;
    try {
      m = second_document_start(text);
    } catch (const YAML::Exception&) {
      m = YAML::Mark::null_mark();
    }
    if (m.line < 0) m = docs[1].Mark();
    const int line = m.line < 0 ? 1 : m.line + 1;
    const int column = m.column < 0 ? 1 : m.column + 1;
    throw YamlDocumentError(file, line, column,
                            "a second YAML document: this file holds one document (remove the '---' and what "
                            "follows, or put it in a file of its own)");
  }
  if (docs.empty()) return YAML::Node(YAML::NodeType::Null);
  return docs.front();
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
