// filter.json's "cascade" (docs/data-formats.md, issue 20): the strict reader against HAND-WRITTEN
// files (the documented example, every refusal with its one line), and the designer's writer
// (cascade_sections_json) read back section for section.
#include <gtest/gtest.h>

#include <string>

#include "designer/io/filter_cascade.h"
#include "designer/io/result_json.h"
#include "twin/io/data_files.h"

namespace sd = scantwin::designer;
namespace io = scantwin::io;

namespace {

io::FilterResultFile parse(const std::string& text) {
  return io::filter_result_from_json(io::parse_json_text(text, "f.json"), "f.json", text);
}

// The example of docs/data-formats.md, with y added.
const char* kDocExample = R"json({
  "axis": "x", "omega_rad_s": 40.51, "rho": 0.344, "eta": 0.0421, "alpha": 0.42, "feasible": true,
  "cascade": {"x": [
    {"kind": "peak", "omega_rad_s": 40.51, "rho": 0.344, "eta": 0.0421, "line_omega_rad_s": 41.04},
    {"kind": "peak", "omega_rad_s": 49.61, "rho": 1.0, "eta": 0.0644, "line_omega_rad_s": 47.79},
    {"kind": "lead", "w_z_rad_s": 159.7, "w_p_rad_s": 479.1}],
    "y": [{"kind": "peak", "omega_rad_s": 60.0, "rho": 0.2, "eta": 0.05},
          {"kind": "lead", "w_z_rad_s": 300.0, "w_p_rad_s": 200.0}]},
  "cascade_design": {"x": {"alpha_single": 0.065, "stages": [
    {"what": "single filter (paper)", "alpha": 0.065, "sections": 1},
    {"what": "compensator", "alpha": 0.42, "sections": 3}]}},
  "axes": {"x": {"feasible": true, "alpha": 0.42}, "y": {"feasible": true, "alpha": 0.03}}
})json";

std::string refusal(const std::string& text) {
  try {
    sd::read_filter_cascades(parse(text), "f.json");
  } catch (const io::DataError& e) {
    return e.what();
  }
  return "(accepted)";
}

// kDocExample with `from` replaced by `to` (once).
std::string edited(const std::string& from, const std::string& to) {
  std::string t = kDocExample;
  const auto p = t.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return p == std::string::npos ? t : t.replace(p, from.size(), to);
}

}  // namespace

TEST(FilterCascadeJson, TheDocumentedExampleReadsSectionForSection) {
  const auto c = sd::read_filter_cascades(parse(kDocExample), "f.json");
  ASSERT_EQ(c.size(), 2u);
  const sd::FilterFileCascade& x = c.at(0);
  ASSERT_EQ(x.sections.size(), 3u);
  EXPECT_EQ(x.sections[0].kind, sd::FilterSection::Kind::Peak);
  EXPECT_EQ(x.sections[0].omega_rad_s, 40.51);
  EXPECT_EQ(x.sections[0].rho, 0.344);
  EXPECT_EQ(x.sections[0].eta, 0.0421);
  EXPECT_EQ(x.sections[0].line_omega_rad_s, 41.04);
  EXPECT_EQ(x.sections[1].omega_rad_s, 49.61);
  EXPECT_EQ(x.sections[1].rho, 1.0);
  EXPECT_EQ(x.sections[2].kind, sd::FilterSection::Kind::Lead);
  EXPECT_EQ(x.sections[2].w_z_rad_s, 159.7);
  EXPECT_EQ(x.sections[2].w_p_rad_s, 479.1);
  EXPECT_EQ(x.alpha, 0.42);
  EXPECT_EQ(x.alpha_single, 0.065);
  ASSERT_EQ(x.stages.size(), 2u);
  EXPECT_EQ(x.stages[1].what, "compensator");
  EXPECT_EQ(x.stages[1].alpha, 0.42);
  EXPECT_EQ(x.stages[1].sections, 3);
  const sd::FilterFileCascade& y = c.at(1);
  ASSERT_EQ(y.sections.size(), 2u);
  EXPECT_EQ(y.sections[0].line_omega_rad_s, 0.0);  // optional
  EXPECT_EQ(y.sections[1].w_z_rad_s, 300.0);       // a lag (w_z > w_p) is the same "lead" section
  EXPECT_EQ(y.alpha, 0.03);
  EXPECT_TRUE(y.stages.empty());
  // Without a "cascade" key (the paper's single filter): nothing.
  EXPECT_TRUE(sd::read_filter_cascades(parse(R"({"axis": "x", "omega_rad_s": 41, "rho": 0.5, "eta": 0.05,
                                                 "alpha": 0.06, "feasible": true})"), "f.json").empty());
}

TEST(FilterCascadeJson, EveryBadCascadeIsRefusedWithOneLineNamingIt) {
  struct Bad {
    std::string from, to, says;
  };
  const std::vector<Bad> bad = {
      {"\"kind\": \"lead\", \"w_z_rad_s\": 159.7", "\"kind\": \"lag\", \"w_z_rad_s\": 159.7", "cascade.x[2]: kind 'lag' is written \"lead\""},
      {"\"kind\": \"lead\", \"w_z_rad_s\": 159.7", "\"kind\": \"notch\", \"w_z_rad_s\": 159.7", "cascade.x[2]: unknown kind 'notch'"},
      {"\"w_p_rad_s\": 479.1", "\"w_p_rad_s\": -479.1", "cascade.x[2]: 'w_z_rad_s' and 'w_p_rad_s' must be > 0"},
      {"\"w_p_rad_s\": 479.1", "\"w_p_rad_s\": 479.1, \"gain\": 2", "cascade.x[2]: unknown key 'gain'"},
      {"\"rho\": 1.0", "\"rho\": 1.5", "cascade.x[1]: 'rho' must be in [0, 1]"},
      {"\"rho\": 1.0", "\"rho\": 0.01", "cascade.x[1]: 'eta' must be in [0, rho]"},
      {"\"omega_rad_s\": 49.61", "\"omega_rad_s\": 0", "cascade.x[1]: 'omega_rad_s' must be > 0"},
      {"\"omega_rad_s\": 49.61", "\"omega_rad_s\": \"fast\"", "cascade.x[1]: 'omega_rad_s' is not a number"},
      {"\"omega_rad_s\": 49.61, ", "", "cascade.x[1]: missing key 'omega_rad_s'"},
      {"\"line_omega_rad_s\": 47.79", "\"line_omega_rad_s\": -1", "cascade.x[1]: 'line_omega_rad_s' must be > 0"},
      {"\"y\": [", "\"q\": [", "cascade.q: unknown axis 'q'"},
      {"\"y\": [{\"kind\": \"peak\", \"omega_rad_s\": 60.0, \"rho\": 0.2, \"eta\": 0.05},", "\"y\": [", "(accepted)"},
      {"{\"kind\": \"lead\", \"w_z_rad_s\": 300.0, \"w_p_rad_s\": 200.0}]", "{\"kind\": \"lead\", \"w_z_rad_s\": 300.0, "
       "\"w_p_rad_s\": 200.0}, {\"kind\": \"lead\", \"w_z_rad_s\": 30.0, \"w_p_rad_s\": 20.0}]", "cascade.y: 2 lead/lag sections, at most 1"},
      {"\"x\": [\n", "\"x\": [], \"z\": [\n", "cascade.x: is not a non-empty list"},
      // The first section of the file's own axis is its single filter.
      {"{\"kind\": \"peak\", \"omega_rad_s\": 40.51, \"rho\": 0.344", "{\"kind\": \"peak\", \"omega_rad_s\": 40.6, \"rho\": 0.344",
       "cascade.x[0]: is not the file's single filter (omega_rad_s 40.51"},
      {"\"sections\": 3}", "\"sections\": 2.5}", "cascade_design.x.stages[1]: 'sections' must be an integer >= 0"},
      {"\"what\": \"compensator\", \"alpha\": 0.42", "\"what\": \"compensator\", \"alpha\": -0.42", "cascade_design.x.stages[1]: 'alpha' must be >= 0"},
  };
  for (const Bad& b : bad) {
    const std::string what = refusal(edited(b.from, b.to));
    EXPECT_NE(what.find(b.says), std::string::npos) << "got: " << what << "\nexpected: " << b.says;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    if (b.says != "(accepted)") EXPECT_EQ(what.rfind("f.json:", 0), 0u) << what;
  }
  // 17 peaks: more than the wire carries.
  std::string many = R"({"axis": "y", "omega_rad_s": 40, "rho": 0.5, "eta": 0.05, "alpha": 1, "feasible": true, "cascade": {"x": [)";
  for (int k = 0; k < 17; ++k) many += std::string(k ? "," : "") + R"({"kind": "peak", "omega_rad_s": 40, "rho": 0.5, "eta": 0.05})";
  many += "]}}";
  EXPECT_NE(refusal(many).find("cascade.x: 17 peak sections, at most 16"), std::string::npos) << refusal(many);
}

TEST(FilterCascadeJson, TheDesignersWriterIsReadBackExactly) {
  const sd::Cascade c = {sd::FilterSection::peak({41.04212220959925, 0.593440284241989, 0.03506724854590409}, 41.0),
                         sd::FilterSection::peak({47.3, 0.25, 0.021}, 47.12),
                         sd::FilterSection::lead(161.3, 437.25)};
  nlohmann::json j = {{"axis", "tz"}, {"omega_rad_s", 41.04212220959925}, {"rho", 0.593440284241989},
                      {"eta", 0.03506724854590409}, {"alpha", 0.4}, {"feasible", true}};
  j["cascade"] = {{"tz", sd::cascade_sections_json(c)}};
  const std::string text = j.dump(2);
  const auto back = sd::read_filter_cascades(parse(text), "f.json");
  ASSERT_EQ(back.size(), 1u);
  const sd::Cascade& r = back.at(2).sections;  // tz
  ASSERT_EQ(r.size(), c.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_EQ(r[k].kind, c[k].kind) << k;
    EXPECT_EQ(r[k].omega_rad_s, c[k].omega_rad_s) << k;
    EXPECT_EQ(r[k].rho, c[k].rho) << k;
    EXPECT_EQ(r[k].eta, c[k].eta) << k;
    EXPECT_EQ(r[k].line_omega_rad_s, c[k].line_omega_rad_s) << k;
    EXPECT_EQ(r[k].w_z_rad_s, c[k].w_z_rad_s) << k;
    EXPECT_EQ(r[k].w_p_rad_s, c[k].w_p_rad_s) << k;
  }
  EXPECT_EQ(back.at(2).alpha, 0.4);  // the file's alpha for its own axis
}
