// `radreg calibrate --html` and `radreg render REPORT.json --plots P
// --sensors S --html R.html` (report/html_report.h): the reference run's
// page opened in Debian's headless chromium (renders, every section, no
// script error, no network request), a hand-written SPEC §5.4 report, bad
// inputs, and the script found from an installed radreg.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::Exit;
using ::radreg::testing::ReadBytes;
using ::radreg::testing::RunRadreg;
using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr const char* kChromium = "/usr/bin/chromium";
const char* const kSections[] = {"summary", "estimates", "residuals", "geometry", "observability", "fit",
                                 "stability"};

std::string Run0(const std::string& file) { return SourcePath("data/chen2012_run0/" + file); }

struct Browser {
  int code = -1;
  std::string dom, log;
};

// The page loaded by headless chromium: its DOM after loading and
// chromium's log (console messages, every URL request it makes).
Browser OpenInChromium(const std::string& page, const TempDir& tmp) {
  const std::string profile = tmp.Sub("chromium-profile");
  std::filesystem::remove_all(profile);
  std::filesystem::create_directories(profile);
  const std::string dom = tmp.Sub("dom.html"), log = tmp.Sub("chromium.log");
  const std::string command = std::string("timeout 120 ") + kChromium +
                              " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                              " --disable-background-networking --disable-component-update --disable-sync"
                              " --user-data-dir=" + profile + " --enable-logging=stderr --v=1 --dump-dom file://" +
                              std::filesystem::absolute(page).string() + " >" + dom + " 2>" + log + " </dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadBytes(dom), ReadBytes(log)};
}

// What the page did that it must not: console messages (script errors, CSP
// violations) and URL requests. Chromium itself asks Google's services
// (time, updates, accounts) whatever the flags; those hosts are not the page's.
std::vector<std::string> PageMisdeeds(const Browser& b) {
  std::vector<std::string> out;
  std::istringstream in(b.log);
  const std::regex request(R"(NotifyBeforeURLRequest: (\S+))");
  const std::regex chromium_own(R"(^https?://[a-z0-9.-]*(google\.com|googleapis\.com|gstatic\.com)/)");
  for (std::string line; std::getline(in, line);) {
    if (line.find(":CONSOLE") != std::string::npos) out.push_back(line);
    std::smatch m;
    if (std::regex_search(line, m, request) && !std::regex_search(m[1].str(), chromium_own))
      out.push_back(line);
  }
  return out;
}

// The file itself: a strict Content-Security-Policy, no script, no
// reference to anything outside (every src a data: URL, every href an anchor).
void ExpectSelfContained(const std::string& html) {
  EXPECT_THAT(html, HasSubstr("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
                              "img-src data:; style-src 'unsafe-inline'\">"));
  EXPECT_THAT(html, Not(HasSubstr("http:")));
  EXPECT_THAT(html, Not(HasSubstr("https:")));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("<link")));
  EXPECT_THAT(html, Not(HasSubstr("url(")));
  const std::regex src(R"re(src="([^"]{0,16}))re"), href(R"re(href="([^"]{0,16}))re");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[1].str().rfind("data:image/png", 0), 0u) << (*it)[0];
  for (auto it = std::sregex_iterator(html.begin(), html.end(), href); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[1].str().rfind("#", 0), 0u) << (*it)[0];
}

TEST(HtmlCli, ReferenceRunPageRendersInChromiumWithEverySectionAndNoRequest) {
  ASSERT_EQ(access(kChromium, X_OK), 0) << kChromium << " is needed (apt-get install chromium; tools/install_deps.sh)";
  TempDir tmp;
  const std::string page = tmp.Sub("report.html"), report = tmp.Sub("report.json");
  const Exit e = RunRadreg("calibrate --plots " + Run0("plots.csv") + " --sensors " + Run0("sensors.json") +
                               " --truth " + Run0("truth.json") + " --window_s 250 --limits " +
                               SourcePath("data/limits_eurocontrol.json") + " --report " + report +
                               " --html " + page,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("HTML report written to " + page));
  const std::string html = ReadBytes(page);
  ExpectSelfContained(html);
  // The content: estimates with truth and limits, both radars' residuals,
  // the observability's explanations, the stability test.
  for (const char* s : {"R1.azimuth_minus_yaw_deg", "error / σ", "cannot tell", "Radar R1", "Radar R2",
                        "residuals of R1", "geometry map", "singular values", "rank cut", "correlation matrix",
                        "azimuth offset and yaw of R1 move together", "2·cost / degrees of freedom",
                        "stability windows", "Data checks", "Warnings", "Down-weighted groups"})
    EXPECT_THAT(html, HasSubstr(s));
  EXPECT_THAT(html, Not(HasSubstr("could not be drawn")));
  // Every "after" mean of the reference run within 3·spread/√n (the C++
  // test html_report_test checks the numbers; here the page says so).
  EXPECT_THAT(html, Not(HasSubstr(">no</span>")));

  const Browser b = OpenInChromium(page, tmp);
  ASSERT_EQ(b.code, 0) << b.log.substr(0, 2000);
  for (const char* s : kSections) EXPECT_THAT(b.dom, HasSubstr(std::string("<section id=\"") + s + "\"")) << s;
  // Figures: one per radar, the map, the singular values, one per null or
  // weak direction, the correlation, the stability windows.
  const auto r = nlohmann::json::parse(ReadBytes(report));
  const long directions = static_cast<long>(r["observability"]["null_space"].size() +
                                            r["observability"]["weak"].size());
  EXPECT_GE(directions, 2);  // azimuth and yaw of each radar
  const std::regex img(R"(<img alt="[^"]*" src="data:image/png;base64,)");
  const auto images = std::distance(std::sregex_iterator(b.dom.begin(), b.dom.end(), img), std::sregex_iterator());
  EXPECT_EQ(images, 2 + 1 + 1 + directions + 1 + 1);
  EXPECT_THAT(b.log, HasSubstr("FileURLLoader::Start: file://" + std::filesystem::absolute(page).string()));
  const std::vector<std::string> misdeeds = PageMisdeeds(b);
  EXPECT_TRUE(misdeeds.empty()) << misdeeds.front();
}

// The detector above is not blind: a page that fetches and fails a script
// is caught by both checks.
TEST(HtmlCli, ChromiumCheckCatchesAFetchAndAScriptError) {
  ASSERT_EQ(access(kChromium, X_OK), 0) << kChromium << " is needed (apt-get install chromium)";
  TempDir tmp;
  const std::string page = WriteText(tmp, "bad.html",
                                     "<!DOCTYPE html><html><body><img src=\"http://127.0.0.1:9/x.png\">"
                                     "<script>undefined_function();</script></body></html>");
  const Browser b = OpenInChromium(page, tmp);
  ASSERT_EQ(b.code, 0);
  const std::vector<std::string> misdeeds = PageMisdeeds(b);
  bool fetch = false, script = false;
  for (const std::string& m : misdeeds) {
    fetch = fetch || m.find("http://127.0.0.1:9/x.png") != std::string::npos;
    script = script || m.find("undefined_function is not defined") != std::string::npos;
  }
  EXPECT_TRUE(fetch) << b.log.substr(0, 3000);
  EXPECT_TRUE(script);
}

// A report of SPEC §5.4's shape written by hand: the estimates, nothing
// else of what radreg writes (no covariance, observability, fit).
std::string MinimalReport(const TempDir& tmp, const std::vector<std::string>& radars) {
  nlohmann::json est;
  const auto truth = nlohmann::json::parse(ReadBytes(Run0("truth.json")));
  for (const std::string& r : radars)
    for (const char* b : {"range_m", "range_gain", "azimuth_deg", "elevation_deg", "yaw_deg", "pitch_deg",
                          "roll_deg"}) {
      const std::string name = r + "." + b;
      est[name] = {{"value", truth["biases"].contains(name) ? truth["biases"][name] : nlohmann::json(0.0)},
                   {"std", nullptr}};
    }
  return WriteText(tmp, "hand.json", nlohmann::json({{"model", "rotation"}, {"estimates", est}}).dump(1));
}

TEST(HtmlCli, RenderWorksOnAHandWrittenMinimalReport) {
  TempDir tmp;
  const std::string report = MinimalReport(tmp, {"R1", "R2"}), page = tmp.Sub("hand.html");
  const Exit e = RunRadreg("render " + report + " --plots " + Run0("plots.csv") + " --sensors " +
                               Run0("sensors.json") + " --html " + page,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("written to " + page));
  const std::string html = ReadBytes(page);
  ExpectSelfContained(html);
  for (const char* s : kSections) EXPECT_THAT(html, HasSubstr(std::string("<section id=\"") + s + "\"")) << s;
  for (const char* s : {"residuals of R1", "residuals of R2", "geometry map", "not determined",
                        "The report has no singular values", "The report has no covariance matrix",
                        "The report has no goodness of fit", "Not computed"})
    EXPECT_THAT(html, HasSubstr(s));
  EXPECT_THAT(html, Not(HasSubstr("could not be drawn")));
  // At the true biases the reference run's residuals have no pattern left.
  EXPECT_THAT(html, Not(HasSubstr(">no</span>")));
}

TEST(HtmlCli, BadInputsAreClearErrorsAndWriteNothing) {
  TempDir tmp;
  const std::string page = tmp.Sub("out.html");
  const std::string inputs = " --plots " + Run0("plots.csv") + " --sensors " + Run0("sensors.json");
  Exit e = RunRadreg("render " + tmp.Sub("missing.json") + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(tmp.Sub("missing.json") + ": cannot open"));

  const std::string broken = WriteText(tmp, "broken.json", "{\"model\": \"rotation\",\n \"estimates\": {,}}");
  e = RunRadreg("render " + broken + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(broken + ":2: invalid JSON"));

  const std::string observe = WriteText(tmp, "observe.json", "{\"model\": \"rotation\", \"observability\": {}}");
  e = RunRadreg("render " + observe + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("missing required key \"estimates\""));

  const std::string model = WriteText(tmp, "model.json", "{\"model\": \"aam\", \"estimates\": {}}");
  e = RunRadreg("render " + model + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(model + ": model: must be \"abcm\" or \"rotation\", got \"aam\""));

  const std::string bad_value = WriteText(
      tmp, "value.json", "{\"model\": \"rotation\", \"estimates\": {\"R1.range_m\": {\"value\": \"x\", \"std\": 1}}}");
  e = RunRadreg("render " + bad_value + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(bad_value + ": estimates.R1.range_m.value: "));

  // A report of other radars than the sensors file's, and one missing a
  // radar of the plots.
  e = RunRadreg("render " + MinimalReport(tmp, {"R1", "R3"}) + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("estimates: radar R3 is not in " + Run0("sensors.json") +
                               " (its radars: R1, R2): the report is of other radars than the sensors file"));
  e = RunRadreg("render " + MinimalReport(tmp, {"R1"}) + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("estimates: no estimates for radar R2 of " + Run0("plots.csv")));

  // The output may not be an input, nor missing, nor stdout.
  const std::string report = MinimalReport(tmp, {"R1", "R2"});
  e = RunRadreg("render " + report + inputs + " --html " + report, tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--html would replace the input REPORT " + report + ": an output may not be an input"));
  e = RunRadreg("render " + report + inputs + " --html " + Run0("plots.csv"), tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--html would replace the input --plots " + Run0("plots.csv")));
  e = RunRadreg("render " + report + inputs, tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--html is required"));
  e = RunRadreg("render " + report + inputs + " --html -", tmp);
  EXPECT_EQ(e.code, 2);
  e = RunRadreg("render" + inputs + " --html " + page, tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("expected one report file"));
  e = RunRadreg("calibrate" + inputs + " --html " + Run0("sensors.json"), tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--html would replace the input --sensors " + Run0("sensors.json")));
  e = RunRadreg("observe" + inputs + " --report " + tmp.Sub("o.json") + " --html " + page, tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--html is not a flag of 'radreg observe'"));
  EXPECT_FALSE(std::filesystem::exists(page));
}

// The script is found beside the executable: in an installation
// (PREFIX/share/radreg) and nowhere else (a copied binary alone fails
// clearly and writes nothing).
TEST(HtmlCli, InstalledRadregFindsItsScript) {
  TempDir tmp;
  const std::string build = std::filesystem::path(RADREG_BINARY).parent_path().string();
  const std::string prefix = tmp.Sub("prefix");
  const std::string install = "cmake --install " + build + " --prefix " + prefix + " >" + tmp.Sub("install.log") +
                              " 2>&1";
  ASSERT_EQ(std::system(install.c_str()), 0) << ReadBytes(tmp.Sub("install.log"));
  ASSERT_TRUE(std::filesystem::exists(prefix + "/share/radreg/render_report.py"));
  const std::string report = MinimalReport(tmp, {"R1", "R2"}), page = tmp.Sub("installed.html");
  const std::string args = " render " + report + " --plots " + Run0("plots.csv") + " --sensors " +
                           Run0("sensors.json") + " --html " + page + " >" + tmp.Sub("o.txt") + " 2>" +
                           tmp.Sub("e.txt");
  ASSERT_EQ(std::system((prefix + "/bin/radreg" + args).c_str()), 0) << ReadBytes(tmp.Sub("e.txt"));
  EXPECT_THAT(ReadBytes(page), HasSubstr("<section id=\"residuals\""));
  std::filesystem::remove(page);

  // A script that fails: its error is radreg's, exit 1, no page.
  WriteText(prefix + "/share/radreg/render_report.py", "raise RuntimeError('the figure broke')\n");
  EXPECT_EQ(WEXITSTATUS(std::system((prefix + "/bin/radreg" + args).c_str())), 1);
  EXPECT_THAT(ReadBytes(tmp.Sub("e.txt")),
              HasSubstr("the HTML report for " + page + " was not written: /usr/bin/python3 " + prefix +
                        "/share/radreg/render_report.py failed (exit 1): "));
  EXPECT_THAT(ReadBytes(tmp.Sub("e.txt")), HasSubstr("RuntimeError: the figure broke"));
  EXPECT_FALSE(std::filesystem::exists(page));

  const std::string alone = tmp.Sub("alone");
  std::filesystem::create_directories(alone);
  std::filesystem::copy_file(RADREG_BINARY, alone + "/radreg");
  const int status = std::system((alone + "/radreg" + args).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_THAT(ReadBytes(tmp.Sub("e.txt")), HasSubstr("the HTML report's script render_report.py is not installed"));
  EXPECT_FALSE(std::filesystem::exists(page));
}

}  // namespace
}  // namespace radreg
