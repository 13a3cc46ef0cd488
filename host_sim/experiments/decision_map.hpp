// The decision map: the firmware's lane-change decision (one fixed-point solve of a free choice)
// over a sweep of the scene, as CSV and gnuplot heat maps of the chosen alpha and a_x
// (`hlad-sim decide --sweep`; docs/model.md, "Decision rules"). The scene: the host in the right
// lane, its leader ahead in that lane, the neighbour (NV) behind in the left lane.
#pragma once

#include <string>
#include <vector>

#include "firmware/decision/decision.hpp"
#include "hlad/params.hpp"

namespace hlad::sim {

// The swept variables; gaps are bumper gaps (m), the NV behind the host.
enum class MapVar { kLeaderGap, kLeaderSpeed, kNvGap, kNvDv, kNvKappa, kHostSpeed };
const char* map_var_name(MapVar v);   // the flag spelling, e.g. "leader-gap"
const char* map_var_label(MapVar v);  // the axis label with its unit
bool parse_map_var(const std::string& name, MapVar* out);

struct MapScene {
  double host_speed = 12.0;  // m/s
  double host_kappa = 0.5;
  bool leader = true;
  double leader_gap = 20.5;   // m, bumper gap ahead
  double leader_speed = 5.0;  // m/s
  bool nv = true;
  double nv_gap = 35.5;  // m, bumper gap behind
  double nv_dv = -4.0;   // m/s, v_NV - v_host
  double nv_kappa = 0.5;
};
void set_map_var(MapScene* s, MapVar v, double value);

struct MapAxis {
  MapVar var;
  double lo, hi, step;
  int count() const;  // samples lo, lo + step, ... <= hi (+1e-9)
  double at(int i) const { return lo + step * i; }
};

struct MapSpec {
  std::string name;   // file stem
  std::string title;  // what the map shows
  MapScene base;
  MapAxis x, y;
};

// The maps of the docs (docs/img/decision_<model>_<name>.png): leader gap x speed without and
// with the NV, NV gap x relative speed, NV gap x kappa, leader gap x host speed.
std::vector<MapSpec> standard_maps();

// The situation the Decider builds in lane keeping from the host and an object list: the roles by
// interpret_scene in the host's lane, the first lane change that stays on the road (left first), a
// free choice. False when the host is not on the road.
bool free_choice_situation(const decision::Params& p, const decision::VehicleObs& host,
                           const decision::VehicleObs (&objects)[decision::kMaxObjects],
                           decision::Situation* out);

// One scene's decision by the firmware (GameSolver::solve on the situation that interpret_scene
// makes of the host, the leader and the NV, as the Decider builds it in lane keeping).
struct MapCell {
  int alpha;
  double ax, nv_ax;
  decision::SolutionKind kind;
  bool reason, room;
};
MapCell decide_scene(const decision::Params& p, const MapScene& s);
// The situation of a scene for the firmware game (what decide_scene solves).
decision::Situation situation_of_scene(const decision::Params& p, const MapScene& s);

// Sweeps every spec for every model into DIR/decision_map.csv (one row per cell) and, unless
// png is false, DIR/decision_<model>_<name>.png (gnuplot). Returns the number of cells, -1 with
// *err on failure.
long write_decision_maps(const std::vector<MapSpec>& specs, const std::vector<const params::Model*>& models,
                         const std::string& dir, bool png, std::string* err);

}  // namespace hlad::sim
