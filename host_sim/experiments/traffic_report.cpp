// The traffic study's table and plots (host_sim/experiments/traffic_report.hpp).
#include "host_sim/experiments/traffic_report.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "host_sim/experiments/traffic_episode.hpp"
#include "host_sim/loop/parse.hpp"
#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSpeedShare = 0.95;      // the acceptance: mean speed >= 95 % of the LC2013 driver's
constexpr double kImposedDecelMax = 2.0;  // m/s^2: the acceptance's 95th percentile bound
constexpr double kTtcPercentile = 5.0;    // the acceptance's 5th percentile of min TTC
constexpr double kDecelPercentile = 95.0;
// A plot without data (gnuplot refuses a plot of nothing).
constexpr const char* kEmptyPlot = "[0:1][0:1] -1 title 'no data'";

using Row = std::map<std::string, std::string>;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool read_rows(const std::string& path, std::vector<Row>* rows, std::string* err) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) {
    *err = path + ": cannot read";
    return false;
  }
  const std::vector<std::string> names = split(line);
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != names.size()) {
      *err = path + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
             " fields, the header has " + std::to_string(names.size());
      return false;
    }
    Row r;
    for (size_t i = 0; i < names.size(); ++i) r[names[i]] = cells[i];
    rows->push_back(r);
  }
  return true;
}

double number(const Row& r, const char* col, double empty = kInf) {
  auto it = r.find(col);
  double v = 0.0;
  if (it == r.end() || it->second.empty() || !parse_double(it->second, &v)) return empty;
  return v;
}

TrafficCell cell_of(const Row& r) {
  TrafficCell c;
  parse_driver(r.at("driver"), &c.driver);
  c.model = r.at("model");
  c.density = r.at("density");
  parse_lc_model(r.at("lc_model"), &c.lc_model);
  return c;
}

int density_rank(const std::string& d) {
  if (d == "light") return 0;
  if (d == "medium") return 1;
  if (d == "dense") return 2;
  return 3;
}

// The table's order: traffic model, density, then hlad's models before SUMO's drivers.
bool cell_before(const TrafficCell& a, const TrafficCell& b) {
  return std::make_tuple(static_cast<int>(a.lc_model), density_rank(a.density), a.density,
                         static_cast<int>(a.driver),
                         a.model) < std::make_tuple(static_cast<int>(b.lc_model), density_rank(b.density),
                                                    b.density, static_cast<int>(b.driver), b.model);
}

std::string driver_label(const TrafficCell& c) {
  return c.driver == TrafficDriver::kHlad ? "hlad " + c.model : std::string("SUMO ") + driver_name(c.driver);
}

std::string fmt(double v, int prec) {
  if (std::isinf(v)) return v > 0 ? "none" : "-inf";
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sd(const std::vector<double>& v) {
  if (v.size() < 2) return std::nan("");
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// One study cell's episodes and lane changes.
struct Cell {
  TrafficCell id;
  std::vector<const Row*> episodes;
  std::vector<const Row*> lane_changes;
  std::vector<double> col(const char* name, bool skip_empty) const {
    std::vector<double> v;
    for (const Row* r : episodes) {
      const double x = number(*r, name);
      if (!skip_empty || std::isfinite(x)) v.push_back(x);
    }
    return v;
  }
  std::vector<double> lc_col(const char* name) const {
    std::vector<double> v;
    for (const Row* r : lane_changes) {
      const double x = number(*r, name);
      if (std::isfinite(x)) v.push_back(x);
    }
    return v;
  }
  double sum(const char* name) const {
    double s = 0.0;
    for (double x : col(name, true)) s += x;
    return s;
  }
};

std::vector<Cell> group(const std::vector<Row>& rows, const std::vector<Row>& lcs) {
  std::vector<Cell> cells;
  auto find = [&](const TrafficCell& id) -> Cell& {
    for (Cell& c : cells) {
      if (c.id == id) return c;
    }
    cells.push_back(Cell{id, {}, {}});
    return cells.back();
  };
  for (const Row& r : rows) find(cell_of(r)).episodes.push_back(&r);
  for (const Row& r : lcs) find(cell_of(r)).lane_changes.push_back(&r);
  std::stable_sort(cells.begin(), cells.end(),
                   [](const Cell& a, const Cell& b) { return cell_before(a.id, b.id); });
  return cells;
}

void cell_table(const std::vector<Cell>& cells, std::ostringstream& o) {
  o << "| traffic | density | driver | episodes | collisions | min gap min (m) | min TTC p5 (s) | TTC<1.5 s "
       "(s/ep) "
       "| mean speed (m/s) | stuck (s/ep) | lane changes /ep | aborts /ep | LC duration mean (sd) (s) | peak "
       "a_y p95 "
       "(m/s^2) | imposed decel p95 (m/s^2) | ECU mode changes |\n";
  o << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Cell& c : cells) {
    const double n = static_cast<double>(c.episodes.size());
    const std::vector<double> gaps = c.col("min_gap_m", true);
    const std::vector<double> durations = c.lc_col("duration_s");
    const bool hlad = c.id.driver == TrafficDriver::kHlad;
    o << "| " << lc_model_name(c.id.lc_model) << " | " << c.id.density << " | " << driver_label(c.id) << " | "
      << c.episodes.size() << " | " << fmt(c.sum("collisions"), 0) << " | "
      << fmt(gaps.empty() ? std::nan("") : *std::min_element(gaps.begin(), gaps.end()), 2) << " | "
      << fmt(percentile(c.col("min_ttc_s", false), kTtcPercentile), 2) << " | "
      << fmt(c.sum("ttc_below_1p5_s") / n, 1) << " | " << fmt(mean(c.col("mean_speed_mps", true)), 2) << " | "
      << fmt(c.sum("stuck_s") / n, 1) << " | " << fmt(c.sum("lane_changes") / n, 2) << " | "
      << fmt(c.sum("aborts") / n, 2) << " | " << fmt(mean(durations), 2) << " (" << fmt(sd(durations), 2)
      << ") | " << fmt(percentile(c.col("peak_ay_mps2", true), 95.0), 2) << " | "
      << fmt(percentile(c.lc_col("imposed_decel_mps2"), kDecelPercentile), 2) << " | "
      << (hlad ? fmt(c.sum("mode_changes"), 0) : "-") << " |\n";
  }
}

// The episodes (or lane changes) of every cell matching a predicate, pooled.
template <typename Pred>
std::vector<double> pooled(const std::vector<Cell>& cells, Pred pred, const char* name, bool lane_changes) {
  std::vector<double> v;
  for (const Cell& c : cells) {
    if (!pred(c.id)) continue;
    const std::vector<double> x = lane_changes ? c.lc_col(name) : c.col(name, false);
    v.insert(v.end(), x.begin(), x.end());
  }
  return v;
}

const char* verdict(bool ok) {
  return ok ? "**pass**" : "**FAIL**";
}

// hlad's models against SUMO's driver of the same traffic, per density and over the study.
void acceptance(const std::vector<Cell>& cells, LcModel traffic, std::ostringstream& o) {
  const TrafficDriver peer = traffic == LcModel::kLc2013 ? TrafficDriver::kLc2013 : TrafficDriver::kSl2015;
  std::vector<std::string> densities = {""};
  for (const Cell& c : cells) {
    if (c.id.lc_model == traffic &&
        std::find(densities.begin(), densities.end(), c.id.density) == densities.end()) {
      densities.push_back(c.id.density);
    }
  }
  bool any = false;
  for (const char* model : {"HLM-A", "HLM-B"}) {
    for (const std::string& d : densities) {
      auto mine = [&](const TrafficCell& c) {
        return c.driver == TrafficDriver::kHlad && c.model == model && c.lc_model == traffic &&
               (d.empty() || c.density == d);
      };
      auto theirs = [&](const TrafficCell& c) {
        return c.driver == peer && c.lc_model == traffic && (d.empty() || c.density == d);
      };
      const std::vector<double> ttc = pooled(cells, mine, "min_ttc_s", false);
      const std::vector<double> peer_ttc = pooled(cells, theirs, "min_ttc_s", false);
      if (ttc.empty() || peer_ttc.empty()) continue;
      if (!any) {
        o << "\n| " << lc_model_name(traffic)
          << " traffic | density | collisions | min TTC p5 (s): hlad / SUMO " << driver_name(peer)
          << " | mean speed (m/s): hlad / SUMO " << driver_name(peer)
          << " (share) | imposed decel p95 (m/s^2), bound 2 |\n|---|---|---|---|---|---|\n";
        any = true;
      }
      double collisions = 0.0;
      for (double c : pooled(cells, mine, "collisions", false)) collisions += c;
      const double p5 = percentile(ttc, kTtcPercentile), peer_p5 = percentile(peer_ttc, kTtcPercentile);
      const double v = mean(pooled(cells, mine, "mean_speed_mps", false));
      const double peer_v = mean(pooled(cells, theirs, "mean_speed_mps", false));
      const std::vector<double> decel = pooled(cells, mine, "imposed_decel_mps2", true);
      const double p95 = decel.empty() ? 0.0 : percentile(decel, kDecelPercentile);
      o << "| " << model << " | " << (d.empty() ? "all" : d) << " | " << fmt(collisions, 0) << " "
        << verdict(collisions == 0.0) << " | " << fmt(p5, 2) << " / " << fmt(peer_p5, 2) << " "
        << verdict(p5 >= peer_p5) << " | " << fmt(v, 2) << " / " << fmt(peer_v, 2) << " ("
        << fmt(100.0 * v / peer_v, 1) << " %) " << verdict(v >= kSpeedShare * peer_v) << " | "
        << (decel.empty() ? "no follower" : fmt(p95, 2)) << " " << verdict(p95 <= kImposedDecelMax) << " |\n";
    }
  }
}

void durations(const std::vector<Cell>& cells, std::ostringstream& o) {
  std::map<std::string, std::vector<double>> by_driver;
  std::vector<std::string> order;
  for (const Cell& c : cells) {
    const std::string key = driver_label(c.id) + " in " + lc_model_name(c.id.lc_model) + " traffic";
    if (by_driver.find(key) == by_driver.end()) order.push_back(key);
    const std::vector<double> d = c.lc_col("duration_s");
    by_driver[key].insert(by_driver[key].end(), d.begin(), d.end());
  }
  o << "\n| lane-change duration | lane changes | mean (s) | sd (s) | median (s) | 5-95 % (s) |\n"
       "|---|---:|---:|---:|---:|---|\n";
  for (const std::string& k : order) {
    const std::vector<double>& d = by_driver[k];
    o << "| " << k << " | " << d.size() << " | " << fmt(mean(d), 2) << " | " << fmt(sd(d), 2) << " | "
      << fmt(d.empty() ? std::nan("") : percentile(d, 50.0), 2) << " | "
      << fmt(d.empty() ? std::nan("") : percentile(d, 5.0), 1) << " - "
      << fmt(d.empty() ? std::nan("") : percentile(d, 95.0), 1) << " |\n";
  }
  o << "| naturalistic: Lee, Olsen and Wierwille (2004), 7,192 lane changes | | 6.28 | 2.0 | | |\n"
       "| naturalistic: Toledo and Zohar (2007), NGSIM | | 4.6 | 2.3 | | |\n";
}

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// One data file per series: the values of a column, sorted (for histograms and CDFs).
struct Series {
  std::string label, file;
  size_t n = 0;
};

std::vector<Series> write_series(const std::string& dir, const std::vector<Cell>& cells, const char* name,
                                 bool lane_changes, double cap) {
  std::map<std::string, std::vector<double>> values;
  std::vector<std::string> order;
  for (const Cell& c : cells) {
    const std::string key = driver_label(c.id) + " (" + lc_model_name(c.id.lc_model) + " traffic)";
    if (values.find(key) == values.end()) order.push_back(key);
    const std::vector<double> v = lane_changes ? c.lc_col(name) : c.col(name, false);
    for (double x : v) values[key].push_back(std::min(x, cap));
  }
  std::vector<Series> out;
  for (const std::string& k : order) {
    std::vector<double>& v = values[k];
    std::sort(v.begin(), v.end());
    const std::string file = std::string(name) + "_" + std::to_string(out.size()) + ".dat";
    std::string text;
    for (size_t i = 0; i < v.size(); ++i) {
      text += fmt(v[i], 4) + " " + fmt(static_cast<double>(i + 1) / static_cast<double>(v.size()), 4) + "\n";
    }
    write_text(dir + "/" + file, text);
    out.push_back(Series{k, file, v.size()});
  }
  return out;
}

std::string plot_script(const std::string& png, const std::string& title, const std::string& xlabel,
                        const std::string& ylabel, const std::vector<Series>& s, const std::string& style) {
  std::ostringstream g;
  g << "set terminal pngcairo size 900,560 font ',10'\nset output '" << png
    << "'\nset grid\nset key bottom right\n"
    << "set title '" << title << "'\nset xlabel '" << xlabel << "'\nset ylabel '" << ylabel << "'\n";
  if (style == "histogram")
    g << "binwidth = 0.5\nbin(x) = binwidth * floor(x / binwidth) + binwidth / 2\nset key top right\n";
  g << "plot ";
  bool first = true;
  for (const Series& x : s) {
    if (x.n == 0) continue;
    g << (first ? "" : ", ");
    first = false;
    if (style == "histogram") {
      g << "'" << x.file << "' using (bin($1)):(1.0/" << x.n
        << ") smooth frequency with linespoints lw 2 title '" << x.label << "'";
    } else {
      g << "'" << x.file << "' using 1:2 with steps lw 2 title '" << x.label << "'";
    }
  }
  if (first) g << kEmptyPlot;
  g << "\n";
  return g.str();
}

std::string speed_script(const std::string& dir, const std::vector<Cell>& cells) {
  std::map<std::string, std::string> data;  // series -> "x y" lines
  std::vector<std::string> order, xlabels;
  for (const Cell& c : cells) {
    const std::string x = std::string(lc_model_name(c.id.lc_model)) + " " + c.id.density;
    if (std::find(xlabels.begin(), xlabels.end(), x) == xlabels.end()) xlabels.push_back(x);
    const std::string key = driver_label(c.id);
    if (data.find(key) == data.end()) order.push_back(key);
    const size_t xi = static_cast<size_t>(std::find(xlabels.begin(), xlabels.end(), x) - xlabels.begin());
    data[key] += std::to_string(xi) + " " + fmt(mean(c.col("mean_speed_mps", true)), 3) + "\n";
  }
  std::ostringstream g;
  g << "set terminal pngcairo size 900,560 font ',10'\nset output 'mean_speed.png'\nset grid\n"
    << "set title 'Mean speed per cell'\nset ylabel 'mean speed / (m/s)'\nset key bottom left\nset xtics (";
  for (size_t i = 0; i < xlabels.size(); ++i) g << (i ? ", " : "") << "'" << xlabels[i] << "' " << i;
  g << ")\nset xrange [-0.5:" << xlabels.size() - 0.5 << "]\nplot ";
  for (size_t i = 0; i < order.size(); ++i) {
    const std::string file = "mean_speed_" + std::to_string(i) + ".dat";
    write_text(dir + "/" + file, data[order[i]]);
    g << (i ? ", " : "") << "'" << file << "' using 1:2 with linespoints lw 2 pt 7 title '" << order[i]
      << "'";
  }
  if (order.empty()) g << kEmptyPlot;
  g << "\n";
  return g.str();
}

bool plots(const std::string& dir, const std::vector<Cell>& cells, std::string* err) {
  const std::string out = dir + "/plots";
  if (!make_dirs(out)) {
    *err = out + ": cannot create";
    return false;
  }
  const std::vector<std::pair<std::string, std::string>> scripts = {
      {"lc_duration",
       plot_script("lc_duration.png", "Lane-change duration (start of lateral motion to settling)",
                   "duration / s", "share of lane changes per 0.5 s",
                   write_series(out, cells, "duration_s", true, 20.0), "histogram")},
      {"min_ttc",
       plot_script("min_ttc.png", "Minimum TTC per episode (capped at 20 s; none = 20)", "min TTC / s",
                   "share of episodes", write_series(out, cells, "min_ttc_s", false, 20.0), "cdf")},
      {"imposed_decel",
       plot_script("imposed_decel.png", "Deceleration imposed on the new follower per lane change",
                   "deceleration / (m/s^2)", "share of lane changes",
                   write_series(out, cells, "imposed_decel_mps2", true, 10.0), "cdf")},
      {"mean_speed", speed_script(out, cells)},
  };
  for (const auto& [name, text] : scripts) {
    const std::string gp = out + "/" + name + ".gp";
    if (!write_text(gp, text)) {
      *err = gp + ": cannot write";
      return false;
    }
    // In the plots folder, so that the scripts name their files without the study's path.
    const std::string cmd = "cd '" + out + "' && gnuplot '" + name + ".gp' 2>'" + name + ".gp.log'";
    if (std::system(cmd.c_str()) != 0 || !exists(out + "/" + name + ".png")) {
      *err = gp + ": gnuplot failed (see " + gp + ".log)";
      return false;
    }
  }
  return true;
}

}  // namespace

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * p / 100.0;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  if (std::isinf(v[hi]) || std::isinf(v[lo])) return h - static_cast<double>(lo) > 0.0 ? v[hi] : v[lo];
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

SummaryKey summary_key(const std::string& row) {
  const std::vector<std::string> c = split(row);
  SummaryKey k;
  if (c.size() < 5) return k;
  parse_int(c[0], &k.seed);
  TrafficCell cell;
  parse_driver(c[1], &cell.driver);
  cell.model = c[2];
  cell.density = c[3];
  parse_lc_model(c[4], &cell.lc_model);
  k.cell = cell_name(cell);
  return k;
}

int traffic_report(const std::string& dir, bool with_plots, std::string* table, std::string* err) {
  std::vector<Row> rows, lcs;
  if (!read_rows(dir + "/summary.csv", &rows, err) || !read_rows(dir + "/lane_changes.csv", &lcs, err))
    return 1;
  const std::vector<Cell> cells = group(rows, lcs);
  std::ostringstream o;
  o << "# Traffic study: hlad beside SUMO's drivers\n\n";
  cell_table(cells, o);
  o << "\nAcceptance (hlad against SUMO's driver of the same traffic; percentiles over episodes, the imposed "
       "deceleration over lane changes):\n";
  acceptance(cells, LcModel::kLc2013, o);
  acceptance(cells, LcModel::kSl2015, o);
  durations(cells, o);
  *table = o.str();
  if (!write_text(dir + "/table.md", *table)) {
    *err = dir + "/table.md: cannot write";
    return 1;
  }
  return !with_plots || plots(dir, cells, err) ? 0 : 1;
}

}  // namespace hlad::sim
