// Data-format version implemented by scantwin_io (shared/spec/data-formats.md v1).
namespace scantwin::io {
const char* data_format_version() { return "v1"; }
}  // namespace scantwin::io
