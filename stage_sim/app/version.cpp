// Version string of the twin process, written into every export.
namespace scantwin::stage_sim {
const char* version() { return "0.1.0"; }
}  // namespace scantwin::stage_sim
