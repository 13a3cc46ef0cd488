// Figures (gnuplot, pngcairo): a page of panels per set and quantity, like the paper's figures.
//   fig11_constant_speed_xy.png      X-Y of the host (HLM-A, HLM-B) and V2, cases 1..9 (Fig. 11)
//   fig12_constant_speed_vx.png      host v_x over time, cases 1..9 (Fig. 12)
//   fig12k_constant_speed_kappa.png  host kappa over time, cases 1..9
//   fig13_interaction_HLM-A_xy.png   rows Competitor-1..3, columns case 1..3 (Fig. 13; 16 for B)
//   fig14_interaction_HLM-A_vx.png   (Fig. 14; 17 for B)
//   fig15_interaction_HLM-A_kappa.png (Fig. 15; 18 for B)
//   curve_xy.png, curve_vx.png, curve_kappa.png  the curve scene's cases 1, 2 in the road frame
//                                                (DIR/curve/curve_case<c>_<model>/, when run)
//   lanes_xy.png, lanes_vx.png, lanes_kappa.png  the three-lane and highway scenes
//                                                (DIR/lanes/<scene>_case1_<model>/, when run)
//   curve_out_{xy,vx,kappa}.png                  the curve's cases 3, 4 (changes outwards)
//   nlanes_{xy,vx,kappa}.png                     the N-lane scene's cases 1, 2
//                                                (DIR/lanes/lanes_case<c>_<model>/, when run)
#include "host_sim/experiments/plot.hpp"

#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "host_sim/experiments/tables.hpp"
#include "host_sim/loop/run_files.hpp"
#include "host_sim/loop/scenario.hpp"

namespace hlad::sim {
namespace {

// trajectory.csv columns (1-based for gnuplot): t=1 host_x=2 host_y=3 host_vx=4 host_kappa=8
// v2_x=11 v2_y=12 v2_vx=13.
struct Quantity {
  const char* tag;
  const char* xlabel;
  const char* ylabel;
  const char* host_using;
  const char* v2_using;  // nullptr: host only
};
constexpr Quantity kXY{"xy", "X / m", "Y / m", "2:3", "11:12"};
// X-Y on any number of lanes: Y autoscaled (kXY's range is the paper's two lanes).
constexpr Quantity kXYAnyLanes{"xy-any-lanes", "X / m", "Y / m", "2:3", "11:12"};
constexpr Quantity kVx{"vx", "t / s", "v_x / (m/s)", "1:4", "1:13"};
constexpr Quantity kKappa{"kappa", "t / s", "kappa", "1:8", nullptr};
// The curve scene's trajectories are in the road frame: distance along the road, offset from it.
constexpr Quantity kRoadXY{"xy", "s / m (along the road)", "d / m (from the reference line)", "2:3", "11:12"};

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

struct Panel {
  std::string title;
  std::vector<std::pair<std::string, std::string>> runs;  // (trajectory file, label)
};

std::string page(const std::string& png, const std::string& title, const Quantity& q,
                 const std::vector<Panel>& panels, int rows, int cols) {
  std::ostringstream g;
  g << "set terminal pngcairo size " << cols * 520 << "," << rows * 360 << " font ',9'\n";
  g << "set output '" << png << "'\n";
  g << "set datafile separator ','\n";
  g << "set grid\nset key bottom right font ',8'\n";
  g << "set multiplot layout " << rows << "," << cols << " title '" << title << "'\n";
  for (const Panel& p : panels) {
    g << "set title '" << p.title << "'\nset xlabel '" << q.xlabel << "'\nset ylabel '" << q.ylabel << "'\n";
    if (q.tag == std::string("xy"))
      g << "set yrange [-5:3]\n";
    else if (q.tag == std::string("kappa"))
      g << "set yrange [0:1]\n";
    else
      g << "set yrange [*:*]\n";
    g << "plot ";
    bool first = true;
    for (const auto& [file, label] : p.runs) {
      if (!first) g << ", ";
      first = false;
      g << "'" << file << "' skip 1 every 5 using " << q.host_using << " with lines lw 2 title '" << label
        << "'";
    }
    if (q.v2_using != nullptr && !p.runs.empty()) {
      g << ", '" << p.runs.front().first << "' skip 1 every 5 using " << q.v2_using
        << " with lines dt 2 lc rgb 'gray40' title 'V2'";
      if (q.tag == std::string("xy")) {  // V3, the slow leader in the host's lane
        g << ", '" << p.runs.front().first
          << "' skip 1 every 5 using 15:16 with lines dt 3 lc rgb 'gray60' title 'V3'";
      }
    }
    if (p.runs.empty()) g << "NaN notitle";
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

}  // namespace

namespace {

struct Page {
  std::string name, title;
  Quantity q;
  std::vector<Panel> panels;
  int rows, cols;
};

const char* const kTitles[3] = {"X-Y trajectories (host V1: HLM-A, HLM-B)", "host velocity v_x over time",
                                "host aggressiveness kappa over time"};

// The run's trajectory.csv, counted in *found when it is there.
std::string trajectory(const std::string& dir, const ScenarioId& id, int* found) {
  const std::string f = run_dir(dir, run_name(id)) + "/trajectory.csv";
  if (exists(f)) ++*found;
  return f;
}

// Constant-speed set: one panel per case, both models in each (Figs. 11, 12).
void constant_speed_pages(const std::string& dir, std::vector<Page>* pages, int* found) {
  const Quantity cs_q[3] = {kXY, kVx, kKappa};
  const char* cs_names[3] = {"fig11_constant_speed_xy", "fig12_constant_speed_vx",
                             "fig12k_constant_speed_kappa"};
  for (int qi = 0; qi < 3; ++qi) {
    Page pg{cs_names[qi], std::string("Constant-speed set: ") + kTitles[qi], cs_q[qi], {}, 3, 3};
    for (int c = 1; c <= 9; ++c) {
      Panel p;
      p.title = "(" + std::string(1, static_cast<char>('a' + c - 1)) + ") Case " + std::to_string(c);
      for (const auto* m : params::kModels) {
        const std::string f = trajectory(dir, {ScenarioSet::kConstantSpeed, c, 0, m->name}, found);
        if (exists(f)) p.runs.emplace_back(f, m->name);
      }
      pg.panels.push_back(p);
    }
    pages->push_back(pg);
  }
}

// Interaction set: per model a page per quantity, rows = competitors, columns = cases (Figs. 13-18).
void interaction_pages(const std::string& dir, std::vector<Page>* pages, int* found) {
  const int fig_base[2] = {13, 16};
  int mi = 0;
  for (const auto* m : params::kModels) {
    const Quantity iq[3] = {kXY, kVx, kKappa};
    for (int qi = 0; qi < 3; ++qi) {
      Page pg{"fig" + std::to_string(fig_base[mi % 2] + qi) + "_interaction_" + m->name + "_" + iq[qi].tag,
              std::string("Interaction set, ") + m->name + ": " + kTitles[qi],
              iq[qi],
              {},
              3,
              3};
      int letter = 0;
      for (int comp = 1; comp <= 3; ++comp) {
        for (int c = 1; c <= 3; ++c) {
          Panel p;
          p.title = "(" + std::string(1, static_cast<char>('a' + letter++)) + ") Competitor-" +
                    std::to_string(comp) + " vs " + m->name + ", Case " + std::to_string(c);
          const std::string f = trajectory(dir, {ScenarioSet::kInteraction, c, comp, m->name}, found);
          if (exists(f)) p.runs.emplace_back(f, m->name);
          pg.panels.push_back(p);
        }
      }
      pages->push_back(pg);
    }
    ++mi;
  }
}

// A scene pair that `make run` writes (two panels, both models in each): one page per quantity;
// a case's runs are DIR/<run_prefix><model>/trajectory.csv. No page when no run is there.
struct SceneCase {
  const char* title;
  std::string run_prefix;
};

void scene_pages(const std::string& dir, const std::string& tag, const std::string& heading,
                 const Quantity& xy, const SceneCase (&cases)[2], std::vector<Page>* pages) {
  const Quantity q[3] = {xy, kVx, kKappa};
  const char* tags[3] = {"_xy", "_vx", "_kappa"};
  int runs = 0;
  for (int qi = 0; qi < 3; ++qi) {
    Page pg{tag + tags[qi], heading + kTitles[qi], q[qi], {}, 1, 2};
    for (const SceneCase& c : cases) {
      Panel p;
      p.title = c.title;
      for (const auto* m : params::kModels) {
        const std::string f = dir + "/" + c.run_prefix + m->name + "/trajectory.csv";
        if (exists(f)) {
          p.runs.emplace_back(f, m->name);
          ++runs;
        }
      }
      pg.panels.push_back(p);
    }
    pages->push_back(pg);
  }
  if (runs == 0) pages->resize(pages->size() - 3);
}

// The curve scene (`hlad-sim run --scenario curve`) in the road frame, and the three-lane scenes
// (`--scenario three-lane|highway`, written to DIR/lanes/<scene>_case1_<model>/).
void road_scene_pages(const std::string& dir, std::vector<Page>* pages) {
  const SceneCase curve[2] = {{"(a) Case 1: 16.67 m/s, from inside the 250 m arc", "curve/curve_case1_"},
                              {"(b) Case 2: 25 m/s, from the straight before it", "curve/curve_case2_"}};
  scene_pages(dir, "curve", "Curve scene, road frame: ", kRoadXY, curve, pages);
  const SceneCase lanes[2] = {{"(a) three-lane: 16.67 m/s, a slow leader, keep-right",
                               "lanes/" + std::string(set_name(ScenarioSet::kThreeLane)) + "_case1_"},
                              {"(b) highway: 30 m/s, a truck ahead, a faster car behind on the left",
                               "lanes/" + std::string(set_name(ScenarioSet::kHighway)) + "_case1_"}};
  scene_pages(dir, "lanes", "Three lanes: ", kXY, lanes, pages);
  const SceneCase outward[2] = {{"(a) Case 3: 16.67 m/s, from the inner lane outwards", "curve/curve_case3_"},
                                {"(b) Case 4: 25 m/s, from the inner lane outwards", "curve/curve_case4_"}};
  scene_pages(dir, "curve_out", "Curve scene, changes outwards, road frame: ", kRoadXY, outward, pages);
  const SceneCase n_lanes[2] = {
      {"(a) lanes case 1: from the rightmost lane", "lanes/lanes_case1_"},
      {"(b) lanes case 2: from the leftmost lane, changes right", "lanes/lanes_case2_"}};
  scene_pages(dir, "nlanes", "Five lanes of 3.5 m: ", kXYAnyLanes, n_lanes, pages);
}

}  // namespace

int write_plots(const std::string& dir, std::string* err) {
  const std::string out = dir + "/plots";
  if (!make_dirs(out)) {
    *err = out + ": cannot create";
    return -1;
  }
  std::vector<Page> pages;
  int found = 0;
  constant_speed_pages(dir, &pages, &found);
  interaction_pages(dir, &pages, &found);
  if (found == 0) {
    *err = dir + "/runs: no trajectories (run `hlad-sim tables --out " + dir + "` first)";
    return -1;
  }
  road_scene_pages(dir, &pages);
  int written = 0;
  for (const Page& pg : pages) {
    const std::string gp = out + "/" + pg.name + ".gp", png = out + "/" + pg.name + ".png";
    if (!write_text(gp, page(png, pg.title, pg.q, pg.panels, pg.rows, pg.cols))) {
      *err = gp + ": cannot write";
      return -1;
    }
    const std::string cmd = "gnuplot '" + gp + "' 2>'" + gp + ".log'";
    const int rc = std::system(cmd.c_str());
    if (rc != 0 || !exists(png)) {
      *err = gp + ": gnuplot failed (see " + gp + ".log)";
      return -1;
    }
    ++written;
  }
  return written;
}

}  // namespace hlad::sim
