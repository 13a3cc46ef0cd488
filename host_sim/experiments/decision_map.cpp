// The decision map (decision_map.hpp): scenes of a sweep, the firmware's solve per scene, the CSV
// and the gnuplot heat maps.
#include "host_sim/experiments/decision_map.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "host_sim/loop/run_files.hpp"

namespace hlad::sim {
namespace {

namespace dec = hlad::decision;

struct VarInfo {
  MapVar var;
  const char* name;
  const char* label;
};
constexpr VarInfo kVars[] = {
    {MapVar::kLeaderGap, "leader-gap", "leader bumper gap ahead / m"},
    {MapVar::kLeaderSpeed, "leader-speed", "leader speed / (m/s)"},
    {MapVar::kNvGap, "nv-gap", "NV bumper gap behind / m"},
    {MapVar::kNvDv, "nv-dv", "NV speed - host speed / (m/s)"},
    {MapVar::kNvKappa, "nv-kappa", "NV kappa"},
    {MapVar::kHostSpeed, "host-speed", "host speed / (m/s)"},
};

dec::VehicleObs car(double x, double y, double v, double kappa) {
  return dec::VehicleObs{true,
                         Meters::from_double(x),
                         Meters::from_double(y),
                         MetersPerSecond::from_double(std::max(v, 0.0)),
                         Radians::zero(),
                         Q16::from_double(kappa),
                         Meters::from_double(params::kVehicle.length),
                         Meters::from_double(params::kVehicle.width),
                         0,
                         MetersPerSecond::zero()};
}

dec::GameSolver g_solver;  // large: static storage, as in the firmware

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The gnuplot page of one map and model: alpha and a_x side by side.
std::string heat_map_script(const MapSpec& m, const std::string& model, const std::string& csv,
                            const std::string& png) {
  const double hx = m.x.step / 2, hy = m.y.step / 2;
  std::ostringstream g;
  g << "set terminal pngcairo size 1300,520 font ',10'\n";
  g << "set output '" << png << "'\n";
  g << "set datafile separator ','\n";
  g << "set multiplot layout 1,2 title '" << model << ": " << m.title << "'\n";
  g << "set xlabel '" << map_var_label(m.x.var) << "'\nset ylabel '" << map_var_label(m.y.var) << "'\n";
  g << "set xrange [" << fmt(m.x.lo - hx) << ":" << fmt(m.x.at(m.x.count() - 1) + hx) << "]\n";
  g << "set yrange [" << fmt(m.y.lo - hy) << ":" << fmt(m.y.at(m.y.count() - 1) + hy) << "]\n";
  g << "set title 'alpha: lane change (blue), lane keeping (grey), keep and brake at -4, nothing feasible "
       "(red)'\n";
  g << "set cbrange [0:2]\nset palette defined (0 '#b0b0b0', 0.999 '#b0b0b0', 1 '#2060c0', 1.999 '#2060c0', "
       "2 '#d03020')\nunset colorbox\n";
  // column 3 alpha, 4 a_x, 6 kind (0: none): 1 change, 0 keep, 2 the all-excluded braking
  g << "plot '" << csv << "' skip 1 using 1:2:($6 == 0 ? 2 : ($3 != 0 ? 1 : 0)) with image notitle\n";
  g << "set title 'host a_x / (m/s^2) of the decision'\n";
  g << "set cbrange [-4:2]\nset cbtics 0.5\nset colorbox\n";
  g << "set palette defined (-4 '#8b0000', -2 '#f08040', 0 '#f8f8d0', 1 '#80c080', 2 '#006400')\n";
  g << "plot '" << csv << "' skip 1 using 1:2:4 with image notitle\n";
  g << "unset multiplot\n";
  return g.str();
}

bool exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

const char* map_var_name(MapVar v) {
  for (const VarInfo& i : kVars) {
    if (i.var == v) return i.name;
  }
  return "?";
}
const char* map_var_label(MapVar v) {
  for (const VarInfo& i : kVars) {
    if (i.var == v) return i.label;
  }
  return "?";
}
bool parse_map_var(const std::string& name, MapVar* out) {
  for (const VarInfo& i : kVars) {
    if (name == i.name) {
      *out = i.var;
      return true;
    }
  }
  return false;
}

void set_map_var(MapScene* s, MapVar v, double value) {
  switch (v) {
    case MapVar::kLeaderGap:
      s->leader_gap = value;
      break;
    case MapVar::kLeaderSpeed:
      s->leader_speed = value;
      break;
    case MapVar::kNvGap:
      s->nv_gap = value;
      break;
    case MapVar::kNvDv:
      s->nv_dv = value;
      break;
    case MapVar::kNvKappa:
      s->nv_kappa = value;
      break;
    case MapVar::kHostSpeed:
      s->host_speed = value;
      break;
  }
}

int MapAxis::count() const {
  if (!(step > 0.0) || hi < lo) return 0;
  return static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1;
}

std::vector<MapSpec> standard_maps() {
  const MapAxis leader_gap{MapVar::kLeaderGap, 2.0, 60.0, 1.0};
  const MapAxis leader_speed{MapVar::kLeaderSpeed, 0.0, 16.0, 0.5};
  std::vector<MapSpec> maps;
  MapScene s;
  s.nv = false;
  maps.push_back({"leader", "slow leader, no neighbour (host 12 m/s)", s, leader_gap, leader_speed});
  s = MapScene{};
  maps.push_back({"leader_nv_behind", "slow leader, NV 35.5 m behind at 8 m/s (host 12 m/s)", s, leader_gap,
                  leader_speed});
  s.nv_gap = 5.5;
  s.nv_dv = 0.0;
  maps.push_back({"leader_nv_case3", "slow leader, NV 5.5 m behind at 12 m/s, kappa 0.5 (host 12 m/s)", s,
                  leader_gap, leader_speed});
  s = MapScene{};
  maps.push_back({"nv",
                  "NV behind, leader 20.5 m ahead at 5 m/s (host 12 m/s)",
                  s,
                  {MapVar::kNvGap, 0.0, 60.0, 1.0},
                  {MapVar::kNvDv, -8.0, 4.5, 0.25}});
  s.nv_dv = 0.0;
  s.leader_gap = 30.5;
  maps.push_back({"nv_kappa",
                  "NV at the host speed, leader 30.5 m ahead at 5 m/s (host 12 m/s)",
                  s,
                  {MapVar::kNvGap, 0.0, 40.0, 1.0},
                  {MapVar::kNvKappa, 0.0, 1.0, 0.05}});
  s = MapScene{};
  s.nv_gap = 20.0;
  s.nv_dv = 0.0;
  maps.push_back({"host_speed",
                  "leader at 5 m/s, NV 20 m behind at the host speed",
                  s,
                  leader_gap,
                  {MapVar::kHostSpeed, 0.0, 16.5, 0.5}});
  return maps;
}

bool free_choice_situation(const dec::Params& p, const dec::VehicleObs& host,
                           const dec::VehicleObs (&objects)[dec::kMaxObjects], dec::Situation* out) {
  *out = dec::Situation{};
  out->host = host;
  const int lane = dec::lane_of(p, host.y);
  if (lane < 0) return false;
  const vehicle::State ego{host.v_x, host.yaw, host.x, host.y};
  const dec::Scene scene = dec::interpret_scene(p, ego, lane, objects);
  out->y_lane = dec::lane_centre(p, lane);
  out->alpha_side = lane + 1 < p.lanes.count ? int8_t{-1} : (lane > 0 ? int8_t{1} : int8_t{0});
  const dec::SideScene& side = out->alpha_side < 0 ? scene.left : scene.right;
  const auto pick = [&](int index) { return index >= 0 ? objects[index] : dec::VehicleObs{}; };
  out->leader = pick(scene.leader_index);
  out->neighbour = out->alpha_side != 0 ? pick(side.nv_index) : dec::VehicleObs{};
  out->nv_leader = out->alpha_side != 0 ? pick(side.nv_leader_index) : dec::VehicleObs{};
  out->lane_pace = out->alpha_side != 0 ? pick(side.pace_index) : dec::VehicleObs{};
  out->alpha_fixed = false;
  out->fixed_alpha = 0;
  return true;
}

dec::Situation situation_of_scene(const dec::Params& p, const MapScene& s) {
  const double y_right = params::kRoad.right_lane_centre, y_left = params::kRoad.left_lane_centre;
  const double len = params::kVehicle.length;
  dec::VehicleObs objects[dec::kMaxObjects] = {};
  if (s.leader) objects[0] = car(s.leader_gap + len, y_right, s.leader_speed, 0.5);
  if (s.nv) objects[1] = car(-(s.nv_gap + len), y_left, s.host_speed + s.nv_dv, s.nv_kappa);
  dec::Situation sit;
  free_choice_situation(p, car(0.0, y_right, s.host_speed, s.host_kappa), objects, &sit);
  return sit;
}

MapCell decide_scene(const dec::Params& p, const MapScene& s) {
  g_solver.configure(p);
  const dec::GameResult& r = g_solver.solve(situation_of_scene(p, s));
  return MapCell{r.alpha, r.hv_ax.to_double(), r.nv_ax.to_double(), r.kind, r.reason, r.room};
}

long write_decision_maps(const std::vector<MapSpec>& specs, const std::vector<const params::Model*>& models,
                         const std::string& dir, bool png, std::string* err) {
  if (!make_dirs(dir)) {
    *err = dir + ": cannot create";
    return -1;
  }
  long cells = 0;
  std::ostringstream all;
  all << "model,map,"
      << "x_var,x,y_var,y,alpha,a_x,nv_a_x,solution,reason,room\n";
  for (const params::Model* m : models) {
    const dec::Params p = dec::make_params(*m);
    for (const MapSpec& spec : specs) {
      std::ostringstream csv;
      csv << map_var_name(spec.x.var) << "," << map_var_name(spec.y.var)
          << ",alpha,a_x,nv_a_x,solution,reason,room\n";
      for (int iy = 0; iy < spec.y.count(); ++iy) {
        for (int ix = 0; ix < spec.x.count(); ++ix) {
          MapScene s = spec.base;
          set_map_var(&s, spec.x.var, spec.x.at(ix));
          set_map_var(&s, spec.y.var, spec.y.at(iy));
          const MapCell c = decide_scene(p, s);
          std::ostringstream row;
          row << c.alpha << "," << c.ax << "," << c.nv_ax << "," << static_cast<int>(c.kind) << ","
              << (c.reason ? 1 : 0) << "," << (c.room ? 1 : 0) << "\n";
          const std::string xy = fmt(spec.x.at(ix)) + "," + fmt(spec.y.at(iy)) + ",";
          csv << xy << row.str();
          all << m->name << "," << spec.name << "," << map_var_name(spec.x.var) << "," << fmt(spec.x.at(ix))
              << "," << map_var_name(spec.y.var) << "," << fmt(spec.y.at(iy)) << "," << row.str();
          ++cells;
        }
      }
      const std::string stem = dir + "/decision_" + m->name + "_" + spec.name;
      if (!write_text(stem + ".csv", csv.str())) {
        *err = stem + ".csv: cannot write";
        return -1;
      }
      if (!png) continue;
      const std::string gp = stem + ".gp";
      if (!write_text(gp, heat_map_script(spec, m->name, stem + ".csv", stem + ".png"))) {
        *err = gp + ": cannot write";
        return -1;
      }
      const std::string cmd = "gnuplot '" + gp + "' 2>'" + gp + ".log'";
      if (std::system(cmd.c_str()) != 0 || !exists(stem + ".png")) {
        *err = gp + ": gnuplot failed (see " + gp + ".log)";
        return -1;
      }
    }
  }
  if (!write_text(dir + "/decision_map.csv", all.str())) {
    *err = dir + "/decision_map.csv: cannot write";
    return -1;
  }
  return cells;
}

}  // namespace hlad::sim
