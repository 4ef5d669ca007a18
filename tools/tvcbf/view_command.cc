#include "tvcbf/view_command.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

// The page (viewer/src with three.js bundled in), before and after the run
// data. Generated at build time by viewer/build.mjs (cmake/viewer.cmake);
// empty when the tool is configured with -DTVCBF_VIEWER=OFF.
namespace tvcbf::tool::viewer_assets {
extern const std::string_view kHead;
extern const std::string_view kTail;
extern const std::string_view kThreeVersion;
}  // namespace tvcbf::tool::viewer_assets

namespace tvcbf::tool {

namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ReplayInputError(file.string() + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw ReplayInputError(file.string() + ": cannot read");
  return s.str();
}

nlohmann::json ReadJson(const fs::path& file) {
  try {
    return nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::parse_error& e) {
    throw ReplayInputError(file.string() + ": not valid JSON: " + e.what());
  }
}

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

double ParseNumber(std::string_view s) {
  double v = std::numeric_limits<double>::quiet_NaN();
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return std::numeric_limits<double>::quiet_NaN();
  return v;
}

bool IsPoseSuffix(std::string_view s) {
  return s == "x" || s == "y" || s == "z" || s == "qw" || s == "qx" || s == "qy" || s == "qz";
}

// "<prefix><digits>_<pose suffix>", and with allow_est also "<prefix><digits>_est_<pose suffix>".
bool IsIndexedPose(std::string_view c, std::string_view prefix, bool allow_est) {
  if (!c.starts_with(prefix)) return false;
  c.remove_prefix(prefix.size());
  size_t k = 0;
  while (k < c.size() && std::isdigit(static_cast<unsigned char>(c[k]))) ++k;
  if (k == 0 || k >= c.size() || c[k] != '_') return false;
  c.remove_prefix(k + 1);
  if (allow_est && c.starts_with("est_")) c.remove_prefix(4);
  return IsPoseSuffix(c);
}

// The log columns the page uses: time, robot (planar origin or arm primitive
// poses), obstacle poses (true and estimated) and the barrier values.
bool PageColumn(std::string_view c) {
  return c == "t" || c == "robot_x" || c == "robot_y" || c == "robot_z" || IsIndexedPose(c, "prim", false) ||
         IsIndexedPose(c, "obs", true) || c.starts_with("h_true_") || c.starts_with("h_ctrl_");
}

void AppendNumber(std::string& out, double v, const char* format) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[40];
  const int len = std::snprintf(buf, sizeof buf, format, v);
  out.append(buf, static_cast<size_t>(len));
}

// JSON for an inline <script>: '<' only occurs inside JSON strings, where
// \u003c is the same character, so "</script>" and "<!--" cannot appear.
std::string ScriptSafe(const std::string& json) {
  std::string out;
  out.reserve(json.size() + 64);
  for (char c : json) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

bool ReplayViewerAvailable() { return !viewer_assets::kHead.empty(); }

std::string ReplayThreeVersion() { return std::string(viewer_assets::kThreeVersion); }

ReplayStats WriteReplayPage(const std::string& dir_name, const std::string& out_file, int max_frames) {
  if (!ReplayViewerAvailable()) {
    throw std::runtime_error("this tvcbf was built without the replay viewer (cmake -DTVCBF_VIEWER=OFF)");
  }
  if (max_frames < 2) throw std::invalid_argument("max_frames must be >= 2");
  const fs::path dir(dir_name);
  if (!fs::is_directory(dir)) throw ReplayInputError(dir_name + ": not a directory");
  const fs::path log_file = dir / "log.csv";
  if (!fs::is_regular_file(log_file)) {
    throw ReplayInputError(dir_name + ": no log.csv (write a run there with `tvcbf run FILE --out " + dir_name + "`)");
  }
  if (!fs::is_regular_file(dir / "geometry.json")) throw ReplayInputError(dir_name + ": no geometry.json");
  const nlohmann::json geometry = ReadJson(dir / "geometry.json");
  if (!geometry.is_object()) throw ReplayInputError((dir / "geometry.json").string() + ": not a JSON object");
  nlohmann::json summary = nullptr;
  if (fs::is_regular_file(dir / "summary.json")) summary = ReadJson(dir / "summary.json");

  // log.csv: the header, then the rows, as views into the file's text.
  const std::string text = ReadFile(log_file);
  std::vector<std::string_view> lines;
  {
    std::string_view rest(text);
    while (!rest.empty()) {
      const size_t nl = rest.find('\n');
      std::string_view line = rest.substr(0, nl);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (!line.empty()) lines.push_back(line);
      if (nl == std::string_view::npos) break;
      rest.remove_prefix(nl + 1);
    }
  }
  if (lines.empty()) throw ReplayInputError(log_file.string() + ": empty");
  const std::vector<std::string_view> header = Split(lines[0]);
  const int ticks = static_cast<int>(lines.size()) - 1;
  if (ticks < 1) throw ReplayInputError(log_file.string() + ": no rows");
  std::vector<size_t> keep, dist;
  int status_col = -1;
  bool has_t = false;
  for (size_t c = 0; c < header.size(); ++c) {
    if (PageColumn(header[c])) keep.push_back(c);
    if (header[c] == "t") has_t = true;
    if (header[c].starts_with("dist_")) dist.push_back(c);
    if (header[c] == "status") status_col = static_cast<int>(c);
  }
  if (!has_t) throw ReplayInputError(log_file.string() + ": no column t (not a tvcbf run log)");

  // Uniform downsampling, first and last tick kept.
  const int frames = std::min(ticks, max_frames);
  std::vector<int> rows(frames);
  for (int k = 0; k < frames; ++k) {
    rows[k] = frames == 1 ? 0
                          : static_cast<int>(std::llround(static_cast<double>(k) * (ticks - 1) / (frames - 1)));
  }

  std::vector<std::vector<double>> values(keep.size(), std::vector<double>(frames));
  std::vector<double> min_dist(frames, std::numeric_limits<double>::quiet_NaN());
  std::vector<int> status(frames, -1);
  std::vector<std::string> status_names;
  std::map<std::string, int, std::less<>> status_index;
  for (int k = 0; k < frames; ++k) {
    const std::vector<std::string_view> f = Split(lines[1 + rows[k]]);
    if (f.size() != header.size()) {
      throw ReplayInputError(log_file.string() + ": line " + std::to_string(rows[k] + 2) + " has " +
                             std::to_string(f.size()) + " fields, the header " + std::to_string(header.size()));
    }
    for (size_t j = 0; j < keep.size(); ++j) values[j][k] = ParseNumber(f[keep[j]]);
    double md = std::numeric_limits<double>::infinity();
    for (size_t c : dist) {
      const double v = ParseNumber(f[c]);
      if (!std::isnan(v)) md = std::min(md, v);
    }
    if (!dist.empty()) min_dist[k] = md;
    if (status_col >= 0) {
      const std::string_view s = f[status_col];
      auto it = status_index.find(s);
      if (it == status_index.end()) {
        it = status_index.emplace(std::string(s), static_cast<int>(status_names.size())).first;
        status_names.emplace_back(s);
      }
      status[k] = it->second;
    }
  }

  // The page's data (format: viewer/src/replay.js).
  std::string data;
  data.reserve(static_cast<size_t>(frames) * (keep.size() + 2) * 10 + 65536);
  data += "{\"format\":1,\"generator\":\"tvcbf view\",\"three\":";
  data += nlohmann::json(ReplayThreeVersion()).dump();
  data += ",\"ticks\":" + std::to_string(ticks) + ",\"frames\":" + std::to_string(frames);
  data += ",\"geometry\":" + geometry.dump(-1, ' ', true);
  data += ",\"summary\":" + summary.dump(-1, ' ', true);
  data += ",\"status_names\":" + nlohmann::json(status_names).dump(-1, ' ', true);
  data += ",\"columns\":{";
  auto column = [&](std::string_view name, auto&& append_value) {
    if (data.back() != '{') data += ',';
    data += nlohmann::json(std::string(name)).dump();
    data += ":[";
    for (int k = 0; k < frames; ++k) {
      if (k) data += ',';
      append_value(k);
    }
    data += ']';
  };
  for (size_t j = 0; j < keep.size(); ++j) {
    const char* format = header[keep[j]] == "t" ? "%.9g" : "%.6g";
    column(header[keep[j]], [&](int k) { AppendNumber(data, values[j][k], format); });
  }
  if (!dist.empty()) column("min_dist", [&](int k) { AppendNumber(data, min_dist[k], "%.6g"); });
  if (status_col >= 0) column("status", [&](int k) { data += std::to_string(status[k]); });
  data += "}}";

  const fs::path out = out_file.empty() ? dir / "replay.html" : fs::path(out_file);
  const std::string safe = ScriptSafe(data);
  {
    std::ofstream f(out, std::ios::binary | std::ios::trunc);
    f << viewer_assets::kHead << safe << viewer_assets::kTail;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + out.string());
  }
  ReplayStats stats;
  stats.file = out.string();
  stats.ticks = ticks;
  stats.frames = frames;
  stats.bytes = viewer_assets::kHead.size() + safe.size() + viewer_assets::kTail.size();
  return stats;
}

int RunViewCommand(const ViewOptions& o) {
  try {
    const ReplayStats s = WriteReplayPage(o.dir, o.out_file, o.max_frames);
    if (!o.quiet) {
      std::printf("%s: %d frames of %d ticks, %.0f KiB (three.js %s)\n", s.file.c_str(), s.frames, s.ticks,
                  static_cast<double>(s.bytes) / 1024.0, ReplayThreeVersion().c_str());
    }
    return kExitOk;
  } catch (const ReplayInputError& e) {
    std::cerr << "tvcbf view: " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "tvcbf view: " << e.what() << "\n";
    return kExitFailure;
  }
}

Command AddViewCommand(CLI::App& app) {
  auto opts = std::make_shared<ViewOptions>();
  auto* sub = app.add_subcommand("view", "Write DIR/replay.html: a self-contained 3D replay of the run in DIR");
  sub->add_option("dir", opts->dir, "Run directory written by `tvcbf run --out DIR`")->required();
  sub->add_option("--out", opts->out_file, "Page to write (default DIR/replay.html)");
  sub->add_option("--max-frames", opts->max_frames, "Downsample the log to at most N frames (default 2000)")
      ->check(CLI::Range(2, 1000000));
  sub->add_flag("--quiet", opts->quiet, "Do not print the line naming the page");
  return Command{sub, [opts] { return RunViewCommand(*opts); }};
}

}  // namespace tvcbf::tool
