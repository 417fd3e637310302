#include "twin/io/yaml_text.h"

#include <vector>

#include <yaml-cpp/depthguard.h>

#include "twin/io/data_files.h"

namespace scantwin::io {

namespace {
std::size_t line_of(const YAML::Mark& m) { return m.line >= 0 ? static_cast<std::size_t>(m.line + 1) : 0; }
}  // namespace

YAML::Node load_single_yaml_document(const std::string& text, const std::string& name, const std::string& what) {
  require_text(text, name);
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::DeepRecursion& e) {
    throw DataError(name, line_of(e.mark),
                    "YAML nesting deeper than " + std::to_string(e.depth()) + " levels (" + what +
                        " is a few levels deep)");
  } catch (const YAML::Exception& e) {
    throw DataError(name, line_of(e.mark), "YAML syntax error: " + e.msg);
  }
  if (docs.size() > 1)
    throw DataError(name, line_of(docs[1].Mark()),
                    "a second YAML document (" + what + " is one mapping; remove the '---')");
  return docs.empty() ? YAML::Node() : docs.front();
}

}  // namespace scantwin::io
