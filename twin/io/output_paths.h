// Output paths checked before anything is read: an output that is one of the inputs would overwrite
// it, and an existing special file (a device, a FIFO) would be replaced by a regular file.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace scantwin::io {

// The same file: equal after resolving ".", ".." and symbolic links, or hard links of one existing file.
bool same_file(const std::string& a, const std::string& b);

// Why `path` cannot be written as an output file, or "" when it can: it is not a directory nor an
// existing special file, and its directory exists and is writable.
std::string output_problem(const std::string& path);

// (flag, path) pairs; an empty path is an option not given.
using NamedPaths = std::vector<std::pair<std::string, std::string>>;

// The first problem with the outputs, as one line "PATH:0: FLAG: problem", or "" when there is none:
// an output that cannot be written (output_problem), that is one of the inputs, or that is also an
// earlier output.
std::string check_output_paths(const NamedPaths& inputs, const NamedPaths& outputs);

}  // namespace scantwin::io
