// Render checks of the report page (see render_check.h).
#include "tests/support/render_check.h"

#ifdef SCANTWIN_REPORT_HAVE_PNG
#include <png.h>
#endif
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace scantwin::report {

namespace {

int count(const std::string& text, const std::regex& re) {
  return static_cast<int>(std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator()));
}

}  // namespace

std::vector<FigureCensus> figure_census(const std::string& html) {
  std::vector<FigureCensus> out;
  static const std::regex open_re(R"re(<figure\b[^>]*\bid="([^"]*)"[^>]*>)re");
  static const std::regex svg_re(R"(<svg\b)");
  static const std::regex path_re(R"re(<path\b[^>]*?\sd="([^"]*)")re");
  static const std::regex path_any_re(R"(<path\b)");
  static const std::regex ellipse_re(R"(<ellipse\b)");
  static const std::regex bar_re(R"(<rect\b[^>]*class="bar")");
  static const std::regex text_re(R"(<text\b)");
  static const std::regex caption_re(R"(<figcaption\b)");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), open_re); it != std::sregex_iterator(); ++it) {
    const std::size_t begin = static_cast<std::size_t>(it->position(0) + it->length(0));
    const std::size_t end = html.find("</figure>", begin);
    const std::string body = html.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    FigureCensus c;
    c.id = (*it)[1];
    c.svgs = count(body, svg_re);
    int total = count(body, path_any_re);
    for (auto p = std::sregex_iterator(body.begin(), body.end(), path_re); p != std::sregex_iterator(); ++p)
      if ((*p)[1].length() > 0) ++c.paths;
    c.empty_paths = total - c.paths;
    c.ellipses = count(body, ellipse_re);
    c.bars = count(body, bar_re);
    c.texts = count(body, text_re);
    c.caption = count(body, caption_re) > 0;
    out.push_back(c);
  }
  return out;
}

std::string inject_layout_probe(const std::string& html) {
  static const char* probe = R"(<pre id="layout-probe"></pre>
<script>
(function () {
  var lines = [];
  document.querySelectorAll('figure[id]').forEach(function (f) {
    var svg = f.querySelector('svg');
    var r = svg ? svg.getBoundingClientRect() : {width: 0, height: 0};
    var paths = f.querySelectorAll('path'), visible = 0;
    paths.forEach(function (p) { var b = p.getBBox(); if (b.width > 0 || b.height > 0) visible++; });
    lines.push('FIG ' + f.id + ' ' + r.width.toFixed(1) + ' ' + r.height.toFixed(1) + ' ' + paths.length + ' ' + visible);
  });
  document.getElementById('layout-probe').textContent = lines.join('\n') + '\nEND';
})();
</script>
)";
  const std::size_t pos = html.rfind("</body>");
  if (pos == std::string::npos) throw std::invalid_argument("inject_layout_probe: no </body> in the page");
  return html.substr(0, pos) + probe + html.substr(pos);
}

std::vector<LayoutProbe> parse_layout_probe(const std::string& dom) {
  std::vector<LayoutProbe> out;
  const std::size_t a = dom.find("<pre id=\"layout-probe\">");
  if (a == std::string::npos || dom.find("END", a) == std::string::npos) return out;
  std::istringstream in(dom.substr(a));
  std::string line;
  static const std::regex re(R"(FIG (\S+) ([0-9.]+) ([0-9.]+) ([0-9]+) ([0-9]+))");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, re))
      out.push_back({m[1], std::stod(m[2]), std::stod(m[3]), std::stoi(m[4]), std::stoi(m[5])});
    if (line.find("END") != std::string::npos) break;
  }
  return out;
}

PngStats png_stats(const std::string& path, int bands) {
  PngStats s;
#ifndef SCANTWIN_REPORT_HAVE_PNG
  (void)bands;
  s.error = path + ": scantwin_report was built without libpng (apt-get install -y libpng-dev, reconfigure)";
  return s;
#else
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str())) {
    s.error = path + ": cannot read PNG (" + img.message + ")";
    return s;
  }
  img.format = PNG_FORMAT_RGB;
  std::vector<unsigned char> buf(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, buf.data(), 0, nullptr)) {
    s.error = path + ": cannot decode PNG (" + img.message + ")";
    png_image_free(&img);
    return s;
  }
  s.width = static_cast<int>(img.width);
  s.height = static_cast<int>(img.height);
  bands = std::max(bands, 1);
  std::vector<long> band_nw(bands, 0), band_n(bands, 0);
  std::set<int> colors;
  long nonwhite = 0;
  for (int y = 0; y < s.height; ++y) {
    const int b = std::min(bands - 1, y * bands / std::max(s.height, 1));
    for (int x = 0; x < s.width; ++x) {
      const unsigned char* p = &buf[(static_cast<std::size_t>(y) * s.width + x) * 3];
      const bool nw = p[0] < 245 || p[1] < 245 || p[2] < 245;
      nonwhite += nw;
      band_nw[b] += nw;
      ++band_n[b];
      colors.insert(((p[0] >> 3) << 10) | ((p[1] >> 3) << 5) | (p[2] >> 3));
    }
  }
  const double n = static_cast<double>(s.width) * s.height;
  s.nonwhite_fraction = n > 0 ? nonwhite / n : 0.0;
  s.distinct_colors = static_cast<int>(colors.size());
  for (int b = 0; b < bands; ++b) s.band_nonwhite.push_back(band_n[b] ? static_cast<double>(band_nw[b]) / band_n[b] : 0.0);
  s.ok = true;
  return s;
#endif
}

std::optional<std::string> find_chromium() {
  auto executable = [](const std::string& p) { return access(p.c_str(), X_OK) == 0; };
  if (const char* env = std::getenv("CHROMIUM"); env && *env && executable(env)) return std::string(env);
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    std::istringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
      if (dir.empty()) continue;
      const std::string p = dir + "/" + name;
      struct stat st {};
      if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && executable(p)) return p;
    }
  }
  return std::nullopt;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CommandResult run_command(const std::string& command, int timeout_s, const std::string& stderr_file) {
  CommandResult r;
  const std::string full = "timeout " + std::to_string(timeout_s) + " " + command + " 2>" +
                           (stderr_file.empty() ? std::string("/dev/null") : shell_quote(stderr_file));
  FILE* p = popen(full.c_str(), "r");
  if (!p) throw std::runtime_error("run_command: popen failed for: " + command);
  std::array<char, 65536> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace scantwin::report
