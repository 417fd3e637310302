#include "twin/io/yaml_text.h"

#include <sstream>
#include <vector>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "twin/io/data_files.h"

namespace scantwin::io {

namespace {
std::size_t line_of(const YAML::Mark& m) { return m.line >= 0 ? static_cast<std::size_t>(m.line + 1) : 0; }

// Where each document starts, and where its first node is (the line a second document is named at,
// as YAML::LoadAll's node marks did); nothing else is kept.
struct DocumentStarts final : YAML::EventHandler {
  std::vector<YAML::Mark> starts, contents;
  void node(const YAML::Mark& m) {
    if (contents.size() < starts.size()) contents.push_back(m);
  }
  void OnDocumentStart(const YAML::Mark& m) override { starts.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { node(m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnMapEnd() override {}
};
}  // namespace

YAML::Node load_single_yaml_document(const std::string& text, const std::string& name, const std::string& what) {
  require_text(text, name);
  // Not YAML::LoadAll: yaml-cpp 0.7 loops forever (and grows memory) on a document that starts with
  // ',' (found by tests/fuzz, an 18-byte design.yaml): its parser then returns an empty document
  // without consuming anything. The documents are counted with at most two HandleNextDocument calls,
  // and a "second" one that starts where the first did is that stuck parser.
  YAML::Node root;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts starts;
    if (parser.HandleNextDocument(starts) && parser.HandleNextDocument(starts) && starts.starts.size() >= 2) {
      const YAML::Mark& first = starts.starts[0];
      const YAML::Mark& second = starts.starts[1];
      if (second.pos == first.pos)
        throw DataError(name, line_of(first), "YAML syntax error: unexpected character at the start of a node");
      const YAML::Mark& at = starts.contents.size() >= 2 ? starts.contents[1] : second;
      throw DataError(name, line_of(at), "a second YAML document (" + what + " is one mapping; remove the '---')");
    }
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw DataError(name, line_of(e.mark),
                    "YAML nesting deeper than " + std::to_string(e.depth()) + " levels (" + what +
                        " is a few levels deep)");
  } catch (const YAML::Exception& e) {
    throw DataError(name, line_of(e.mark), "YAML syntax error: " + e.msg);
  }
  return root;
}

}  // namespace scantwin::io
