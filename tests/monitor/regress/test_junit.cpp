// JUnit XML and the result table of `twin regress`: parsed back with an independent XML parser
// (tinyxml2), including hostile characters in names and messages; scenario file collection.
#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "tests/support/text_checks.h"
#include "monitor/regress/regress.h"

using namespace scantwin::monitor;
namespace fs = std::filesystem;

namespace {

std::vector<ScenarioOutcome> sample_outcomes() {
  ScenarioOutcome a;
  a.name = "paper_x_axis";
  a.file = "scenarios/paper_x_axis.yaml";
  a.passed = true;
  a.checks = {{"x RMS 69.3 -> 10.2 count", true}};
  a.figures = "x 69.32->10.22 (-85 %)";
  a.wall_s = 18.25;
  ScenarioOutcome b;
  b.name = "weird <&> \"'";
  b.file = "s/b.yaml";
  b.passed = false;
  b.checks = {{"ok one", true}, {"x filter at 7.1 Hz, expected 6.54 Hz & <5 %> \x01", false}, {"second", false}};
  b.wall_s = 3.5;
  ScenarioOutcome c;
  c.name = "broken";
  c.file = "s/c.yaml";
  c.error = "the scenario run ended without a result (signal 9)";
  return {a, b, c};
}

}  // namespace

TEST(JUnit, WellFormedAndCountsMatch) {
  const auto outs = sample_outcomes();
  const std::string xml = junit_xml(outs, "scantwin.scenarios", 42.5);
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.Parse(xml.c_str(), xml.size()), tinyxml2::XML_SUCCESS) << doc.ErrorStr() << "\n" << xml;
  const auto* root = doc.FirstChildElement("testsuites");
  ASSERT_NE(root, nullptr);
  EXPECT_EQ(root->IntAttribute("tests"), 3);
  EXPECT_EQ(root->IntAttribute("failures"), 1);
  EXPECT_EQ(root->IntAttribute("errors"), 1);
  EXPECT_DOUBLE_EQ(root->DoubleAttribute("time"), 42.5);
  const auto* suite = root->FirstChildElement("testsuite");
  ASSERT_NE(suite, nullptr);
  EXPECT_EQ(suite->IntAttribute("tests"), 3);
  int cases = 0, failures = 0, errors = 0;
  std::vector<std::string> names;
  for (const auto* tc = suite->FirstChildElement("testcase"); tc != nullptr; tc = tc->NextSiblingElement("testcase")) {
    ++cases;
    names.push_back(tc->Attribute("name"));
    for (const auto* f = tc->FirstChildElement("failure"); f != nullptr; f = f->NextSiblingElement("failure")) ++failures;
    for (const auto* e = tc->FirstChildElement("error"); e != nullptr; e = e->NextSiblingElement("error")) ++errors;
    EXPECT_NE(tc->FirstChildElement("system-out"), nullptr);
  }
  EXPECT_EQ(cases, 3);
  EXPECT_EQ(failures, 2);  // one per failed check of b
  EXPECT_EQ(errors, 1);
  // Escaped text comes back verbatim (the control character becomes a space).
  EXPECT_EQ(names[1], "weird <&> \"'");
  const auto* tc_b = suite->FirstChildElement("testcase")->NextSiblingElement("testcase");
  EXPECT_STREQ(tc_b->FirstChildElement("failure")->Attribute("message"), "x filter at 7.1 Hz, expected 6.54 Hz & <5 %>  ");
  EXPECT_DOUBLE_EQ(tc_b->DoubleAttribute("time"), 3.5);
}

TEST(JUnit, EscapeCoversXmlSpecials) {
  EXPECT_EQ(xml_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(xml_escape(std::string("x\x02y\tz\n", 6)), "x y\tz\n");
}

TEST(Table, OneRowPerScenarioAndFailedChecksListed) {
  const std::string t = format_table(sample_outcomes(), 42.5);
  scantwin::test::expect_contains(t, {"paper_x_axis", "PASS", "FAILED: x filter at 7.1 Hz", "FAILED: second", "signal 9",
                                      "1/3 scenarios passed in 42.5 s"});
  scantwin::test::expect_lacks(t, {"FAILED: ok one"});
}

TEST(Outcome, JsonRoundTrip) {
  const auto outs = sample_outcomes();
  const ScenarioOutcome b = outcome_from_json(outcome_to_json(outs[1]));
  EXPECT_EQ(b.name, outs[1].name);
  EXPECT_EQ(b.passed, false);
  ASSERT_EQ(b.checks.size(), 3u);
  EXPECT_EQ(b.checks[1].text, outs[1].checks[1].text);
  EXPECT_FALSE(b.checks[1].passed);
  EXPECT_DOUBLE_EQ(b.wall_s, 3.5);
}

TEST(ScenarioFiles, DirectoryIsSortedYamlOnlyAndDuplicatesRejected) {
  const fs::path d = fs::path(SCANTWIN_BINARY_DIR) / "tests" / "regress" / ("files-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "sub");
  for (const char* n : {"b.yaml", "a.yaml", "notes.txt"}) std::ofstream(d / n) << "seed: 1\n";
  std::ofstream(d / "sub" / "a.yaml") << "seed: 1\n";
  const auto files = collect_scenario_files({d.string()});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(fs::path(files[0]).filename(), "a.yaml");
  EXPECT_EQ(fs::path(files[1]).filename(), "b.yaml");
  EXPECT_THROW(collect_scenario_files({d.string(), (d / "sub" / "a.yaml").string()}), std::invalid_argument);
  EXPECT_THROW(collect_scenario_files({(d / "missing.yaml").string()}), std::invalid_argument);
  fs::remove_all(d);
}

// Every shipped scenario parses (twin part by the twin's loader is covered by the suite itself).
TEST(ScenarioFiles, ShippedScenariosHaveValidExpectations) {
  const auto files = collect_scenario_files({std::string(SCANTWIN_SOURCE_DIR) + "/scenarios"});
  EXPECT_GE(files.size(), 9u);
  for (const auto& f : files) EXPECT_NO_THROW(load_scenario_spec(f)) << f;
}

// `twin regress` on a bad scenario file: one line on stderr naming the file, line and key, exit 2,
// nothing run (no JUnit file written).
namespace {
int run_capture(const std::string& cmd, std::string& err) {
  const std::string f = std::string(SCANTWIN_BINARY_DIR) + "/tests/regress/stderr-" + std::to_string(getpid()) + ".txt";
  const int rc = std::system((cmd + " 2>" + f + " >/dev/null").c_str());
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  err = s.str();
  fs::remove(f);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(RegressCli, BadScenarioFilesAreOneLineErrorsWithExit2) {
  const std::string data = std::string(SCANTWIN_TEST_DATA) + "/regress/";
  const std::string junit = std::string(SCANTWIN_BINARY_DIR) + "/tests/regress/never.xml";
  fs::remove(junit);
  struct Case {
    const char* file;
    const char* must_contain;
  } cases[] = {{"bad_expect_key.yaml", "bad_expect_key.yaml:7: key 'expect.filter_hz.tolerence': unknown key"},
               {"bad_design_key.yaml", "bad_design_key.yaml:7: design: unknown key 'phase_margin'"},
               {"bad_twin_key.yaml", "bad_twin_key.yaml:6: key 'scan.velocity'"}};
  for (const auto& c : cases) {
    std::string err;
    const int rc = run_capture(std::string(SCANTWIN_TWIN_EXE) + " regress " + data + c.file + " --junit " + junit, err);
    EXPECT_EQ(rc, 2) << c.file << ": " << err;
    EXPECT_NE(err.find(c.must_contain), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(junit)) << c.file;
  }
  std::string err;
  EXPECT_EQ(run_capture(std::string(SCANTWIN_TWIN_EXE) + " regress --jobs 0", err), 2) << err;
}
