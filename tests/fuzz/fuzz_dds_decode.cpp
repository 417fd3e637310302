// libFuzzer harness: every DDS message's decode from raw bytes, as a DataReader does it, without a
// participant: the guarded fastcdr deserialize of the generated type (idl/fastdds GuardedType), the
// conversion to the plain message (from_idl) and its validate() (idl/messages.h). The first byte picks
// the type; the rest is the serialized payload (encapsulation header + CDR). A bad payload must end in
// deserialize() returning false or validate() throwing std::exception; a crash, a sanitizer report or
// any other escape is a bug.
//
// The translation unit of the Fast DDS bus is included (not linked) so that its internal decode path
// is the one fuzzed, unchanged.
#include "idl/fastdds/fastdds_bus.cpp"  // NOLINT: the code under test, as it is

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace scantwin::net {
namespace {

template <class Msg>
void decode(const std::uint8_t* data, std::size_t size) {
  using Types = IdlOf<Msg>;
  GuardedType<typename Types::PubSub> type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  typename Types::Idl idl;
  if (!type.deserialize(&payload, &idl)) return;
  Msg m;
  try {
    from_idl(std::move(idl), m);
    validate(m);
  } catch (const std::exception&) {
  }
}

// Seeds: one valid sample of each type, serialized by the generated type (SCANTWIN_FUZZ_WRITE_SEEDS=DIR).
template <class Msg>
void write_seed(const std::string& dir, const char* name, std::uint8_t selector, const Msg& m) {
  using Types = IdlOf<Msg>;
  typename Types::Idl idl;
  to_idl(m, idl);
  typename Types::PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&idl)());
  if (!type.serialize(&idl, &payload)) std::abort();
  const std::string path = dir + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  std::fwrite(&selector, 1, 1, f);
  std::fwrite(payload.data, 1, payload.length, f);
  std::fclose(f);
}

void write_seeds(const std::string& dir) {
  ErrorChunkMsg e;
  e.scan_id = 1;
  e.region = 1;
  e.regions_in_scan = 4;
  e.region_samples = 2;
  e.sample_period_s = 5e-4;
  e.samples.assign(12, 1.5);
  write_seed(dir, "error_chunk", 0, e);
  FrequencyResponseMsg fr;
  fr.frf_id = 1;
  fr.source = "seed";
  fr.freq_hz = {1.0, 2.0, 3.0};
  fr.plant_re.assign(3 * 36, 1.0);
  fr.plant_im.assign(3 * 36, 0.5);
  fr.controller_re.assign(3 * 6, 2.0);
  fr.controller_im.assign(3 * 6, -1.0);
  write_seed(dir, "frequency_response", 1, fr);
  FilterSetMsg fs;
  fs.design_id = 1;
  fs.designer = "seed";
  fs.frf_id = 1;
  fs.based_on_scan = 1;
  fs.axes[0].filters.push_back(PeakFilter{40.0, 0.3, 0.01});
  fs.axes[0].compensator = LeadLag::of(100.0, 200.0);  // issue 20: a cascade's lead/lag
  fs.axes[0].alpha = 0.1;
  fs.axes[0].alpha_stages = {{"single filter (paper)", 1, 0.1}};  // issue 20: alpha per cascade stage
  write_seed(dir, "filter_set", 2, fs);
  RmsReportMsg r;
  r.scan_id = 1;
  r.samples = 100;
  r.rms = {1, 2, 3, 4, 5, 6};
  write_seed(dir, "rms_report", 3, r);
  StatusMsg st;
  st.process = "designer";
  st.pid = 42;
  st.text = "seed";
  write_seed(dir, "status", 4, st);
  DesignRequestMsg dr;
  dr.request_id = 1;
  dr.requester = "seed";
  dr.axis = 0;
  dr.reason = "seed";
  write_seed(dir, "design_request", 5, dr);
}

}  // namespace
}  // namespace scantwin::net

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("SCANTWIN_FUZZ_WRITE_SEEDS")) {
    scantwin::net::write_seeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using namespace scantwin::net;
  using namespace scantwin;
  const std::uint8_t* p = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 6) {
    case 0: decode<ErrorChunkMsg>(p, n); break;
    case 1: decode<FrequencyResponseMsg>(p, n); break;
    case 2: decode<FilterSetMsg>(p, n); break;
    case 3: decode<RmsReportMsg>(p, n); break;
    case 4: decode<StatusMsg>(p, n); break;
    default: decode<DesignRequestMsg>(p, n); break;
  }
  return 0;
}
