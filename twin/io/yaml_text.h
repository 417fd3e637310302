// One YAML document from a file's text, strictly: shared by design.yaml (designer/io) and the
// scenario loader (stage_sim/scenario).
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

namespace scantwin::io {

// The one document of `text` (a null node when it is empty). Throws io::DataError(name, LINE, ...) for
// a NUL byte, a syntax error, nesting deeper than yaml-cpp's limit (its "bad file" message says
// nothing) and a second document after `---` (the readers take one mapping, a second one would be
// ignored silently).
YAML::Node load_single_yaml_document(const std::string& text, const std::string& name, const std::string& what);

}  // namespace scantwin::io
