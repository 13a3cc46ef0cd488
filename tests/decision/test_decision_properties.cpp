// The lane-change decision over the situation space (docs/model.md, "Decision rules", "Safe-gap
// rule"): five properties over dense grids of scenes, for each model, on the fixed-point firmware
// (GameSolver on the situation interpret_scene makes) and on the double reference
// (tests/reference/decision_reference.hpp, its own roles), for changes to the left (the host in
// the right lane) and their mirror image, changes to the right (the host in the left lane):
//   1. free lane: the leader holds the host back and the target lane has room by the safe-gap
//      rule -> a lane change; the leader so close that even the change braking at -4 meets it ->
//      braking in lane;
//   2. monotone in the threat: the NV further back, slower or less aggressive never turns a change
//      into lane keeping; the leader slower or nearer neither, while a change still has room;
//   3. no islands: along every sweep line alpha changes at most once and a_x moves by at most one
//      step of the action set while alpha stays, except at the two documented boundaries: the
//      leader-avoidance boundary (no room only because every change row that the NV allows meets
//      the leader) and leader-bound braking (the chosen a_x is the largest the leader leaves);
//   4. safety: the chosen cell, predicted again in double, overlaps no vehicle (margins less
//      5 cm); where nothing is feasible, nothing is (checked by the oracle);
//   5. the time gap: a lane-keeping choice is never a row the time-gap rule excludes, and inside
//      the time gap while the gap is not opening the host brakes (the bound the rule puts on a_x
//      moves with the scene, so property 3 holds across it with no exception).
// The oracle of properties 1-3 is this file's own evaluation of the documented rules in double
// (reference primitives: the vehicle model and predictor, the field, the safe gap), with a
// tolerance band: a scene whose rule outcome flips within +-2 cm, 0.01 m/s or 1 % of the trigger
// threshold is "on a boundary" and not asserted for the firmware (its Q16 rounding may fall either
// way); the test prints how many such scenes there are.
#include "tests/cmocka_cxx.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "firmware/decision/decision.hpp"
#include "tests/reference/decision_reference.hpp"

namespace d = hlad::decision;
namespace rd = hlad::ref::decision;
using hlad::Meters;
using hlad::MetersPerSecond;
using hlad::Q16;
using hlad::Radians;

namespace {

constexpr double kLen = hlad::params::kVehicle.length;
constexpr double kWid = hlad::params::kVehicle.width;
constexpr double kYRight = hlad::params::kRoad.right_lane_centre;
constexpr double kYLeft = hlad::params::kRoad.left_lane_centre;
// The side under test: the host in the right lane changing left (the paper's scenes), or the
// mirror image, the host in the left lane changing right (the two-lane road is symmetric about
// its lane line, so every scene and rule carries over with Y mirrored).
struct Side {
  double host_y, target_y;
  int alpha;
  double dir() const { return target_y > host_y ? 1.0 : -1.0; }  // towards the target lane
};
constexpr Side kChangeLeft{kYRight, kYLeft, -1};
constexpr Side kChangeRight{kYLeft, kYRight, 1};
Side g_side = kChangeLeft;
constexpr double kEpsD = 0.02;     // m: the oracle's band on distances
constexpr double kEpsV = 0.01;     // m/s: on speeds
constexpr double kEpsF = 0.01;     // relative: on the trigger threshold
constexpr double kCellTol = 0.05;  // m: property 4's margins are the documented ones less this

// ---- the scenes: the host in the right lane at X = 0, its leader ahead, the NV behind on the left
struct Scene {
  double vh = 12, kh = 0.5;
  bool leader = true;
  double lg = 20.5, lv = 5;  // bumper gap ahead, speed
  bool nv = true;
  double ng = 35.5, ndv = -4, nk = 0.5;  // bumper gap behind, v_NV - v_host, kappa
};
enum Var { kLeaderGap, kLeaderSpeed, kNvGap, kNvDv, kNvKappa, kHostSpeed };
const char* const kVarName[] = {"leader gap", "leader speed", "NV gap", "NV dv", "NV kappa", "host speed"};
void set_var(Scene* s, Var v, double x) {
  double* const f[] = {&s->lg, &s->lv, &s->ng, &s->ndv, &s->nk, &s->vh};
  *f[v] = x;
}
struct Axis {
  Var var;
  double lo, step;
  int n;
  double at(int i) const { return lo + step * i; }
};
struct Plane {
  std::string name;
  Scene base;
  Axis x, y;
};

Scene with(Scene s, bool nv, double ng, double ndv, double vh = 12) {
  s.nv = nv;
  s.ng = ng;
  s.ndv = ndv;
  s.vh = vh;
  return s;
}

// The grid: planes of two swept variables; every row and column of a plane is a sweep line.
std::vector<Plane> grid() {
  const Axis lgap{kLeaderGap, 0.0, 1.0, 61}, lspeed{kLeaderSpeed, 0.0, 0.5, 33};
  const Axis ngap{kNvGap, 0.0, 1.0, 61}, ndv{kNvDv, -8.0, 0.25, 51};
  std::vector<Plane> g;
  Scene s;
  g.push_back({"leader, no NV, host 12", with(s, false, 0, 0), lgap, lspeed});
  g.push_back({"leader, NV 35.5 m behind at -4 m/s, host 12", with(s, true, 35.5, -4), lgap, lspeed});
  g.push_back({"leader, NV 5.5 m behind at 0 m/s, host 12", with(s, true, 5.5, 0), lgap, lspeed});
  g.push_back({"leader, NV 15 m behind at +2 m/s, host 16", with(s, true, 15, 2, 16), lgap, lspeed});
  s = Scene{};
  g.push_back({"NV, leader 20.5 m at 5 m/s, host 12", s, ngap, ndv});
  s.lg = 40;
  s.lv = 10;
  s.vh = 14;
  g.push_back({"NV, leader 40 m at 10 m/s, host 14", s, ngap, ndv});
  s = with(Scene{}, true, 0, 0);
  s.lg = 30.5;
  g.push_back({"NV kappa, NV at the host's speed, leader 30.5 m at 5 m/s",
               s,
               {kNvGap, 0.0, 1.0, 41},
               {kNvKappa, 0.0, 0.05, 21}});
  s = with(Scene{}, true, 20, 0);
  g.push_back({"host speed, leader at 5 m/s, NV 20 m behind at 0 m/s", s, lgap, {kHostSpeed, 0.0, 0.5, 34}});
  s.lv = 0;
  g.push_back({"host speed, leader stopped, NV 20 m behind at 0 m/s", s, lgap, {kHostSpeed, 0.0, 0.5, 34}});
  return g;
}

// ---- one scene's decision, firmware and reference ----
struct Outcome {
  int alpha = 0;
  double ax = 0, nv_ax = 0;
  int kind = 0;  // 0 none, 1 Nash, 2 security
};

d::VehicleObs obs(double x, double y, double v, double k) {
  return d::VehicleObs{true,
                       Meters::from_double(x),
                       Meters::from_double(y),
                       MetersPerSecond::from_double(std::max(v, 0.0)),
                       Radians::zero(),
                       Q16::from_double(k),
                       Meters::from_double(kLen),
                       Meters::from_double(kWid),
                       0,
                       MetersPerSecond::zero()};
}
rd::Car rcar(double x, double y, double v, double k) {
  rd::Car c;
  c.valid = true;
  c.x = x;
  c.y = y;
  c.v = std::max(v, 0.0);
  c.kappa = k;
  c.length = kLen;
  c.width = kWid;
  return c;
}
double leader_x(const Scene& s) {
  return s.lg + kLen;
}
double nv_x(const Scene& s) {
  return -(s.ng + kLen);
}

d::GameSolver g_solver;

// The firmware: the object list, interpret_scene's roles in the host's lane, a free choice.
Outcome firmware(const d::Params& p, const Scene& s) {
  d::VehicleObs objects[d::kMaxObjects] = {};
  if (s.leader) objects[0] = obs(leader_x(s), g_side.host_y, s.lv, 0.5);
  if (s.nv) objects[1] = obs(nv_x(s), g_side.target_y, s.vh + s.ndv, s.nk);
  const d::VehicleObs host = obs(0, g_side.host_y, s.vh, s.kh);
  const hlad::vehicle::State ego{host.v_x, host.yaw, host.x, host.y};
  const int lane = d::lane_of(p, host.y);
  const d::Scene sc = d::interpret_scene(p, ego, lane, objects);
  d::Situation sit{};
  sit.host = host;
  sit.y_lane = d::lane_centre(p, lane);
  sit.alpha_side = static_cast<int8_t>(g_side.alpha);
  const auto pick = [&](int i) { return i >= 0 ? objects[i] : d::VehicleObs{}; };
  const d::SideScene& side = g_side.alpha < 0 ? sc.left : sc.right;
  sit.leader = pick(sc.leader_index);
  sit.neighbour = pick(side.nv_index);
  sit.nv_leader = pick(side.nv_leader_index);
  sit.lane_pace = pick(side.pace_index);
  g_solver.configure(p);
  const d::GameResult& r = g_solver.solve(sit);
  return Outcome{r.alpha, r.hv_ax.to_double(), r.nv_ax.to_double(), static_cast<int>(r.kind)};
}

// The reference: its own roles (rd::target_lane_roles; the leader is the car ahead in the lane).
Outcome reference(const rd::P& p, const Scene& s) {
  rd::Car cars[2];
  int n = 0;
  rd::Situation sit;
  sit.host = rcar(0, g_side.host_y, s.vh, s.kh);
  if (s.leader) sit.leader = rcar(leader_x(s), g_side.host_y, s.lv, 0.5);
  if (s.nv) cars[n++] = rcar(nv_x(s), g_side.target_y, s.vh + s.ndv, s.nk);
  const rd::Roles roles = rd::target_lane_roles(p, sit.host, cars, n, g_side.target_y);
  if (roles.nv >= 0) sit.nv = cars[roles.nv];
  if (roles.nv_leader >= 0) sit.nv_leader = cars[roles.nv_leader];
  if (roles.pace >= 0) sit.lane_pace = cars[roles.pace];
  sit.y_lane = g_side.host_y;
  sit.alpha_side = g_side.alpha;
  const rd::Game g = rd::solve(p, sit);
  return Outcome{g.res.alpha, g.res.hv_ax, g.res.nv_ax, g.res.kind};
}

// ---- the oracle: the documented rules in double, evaluated with a tolerance ----
// sign +1: strict (every check tightened by the band: true means certainly true), -1: loose (false
// means certainly false).
struct Rules {
  bool reason = false;
  bool room = false;                    // some change row passes every rule, and the trigger is quiet now
  bool room_without_leader = false;     // the same with the origin-lane leader ignored
  bool change_m4_meets_leader = false;  // even the change braking at -4 meets the leader
  bool meets_leader[2][rd::kAx] = {};   // [alpha 0 / change][a_x]
  bool time_gap_out[rd::kAx] = {};      // the lane-keeping row of a_x is out by the time-gap rule
};

// The leader enters the host's cost (its bumper gap within the reason's range), so a lane-keeping row
// that accelerates may head for its speed (rd::speed_cap).
bool leader_counts(const rd::P& p, const Scene& s) {
  return s.leader && s.lg <= (p.r.v_max - s.lv) * p.d.lc_reason_time + s.lv * p.d.lc_reason_headway;
}

Rules rules(const rd::P& p, const Scene& s, double sign) {
  Rules o;
  const double vmax = p.r.v_max;
  const rd::Car host = rcar(0, g_side.host_y, std::clamp(s.vh, 0.0, vmax), s.kh);
  const rd::Car lead = rcar(leader_x(s), g_side.host_y, s.lv, 0.5);
  const rd::Car nv = rcar(nv_x(s), g_side.target_y, s.vh + s.ndv, s.nk);
  if (s.leader) {  // the reason: v_L <= v_max - dv_min, bumper gap <= (v_max - v_L) T + v_L H
    const double deficit = vmax - lead.v;
    const double range = deficit * p.d.lc_reason_time + lead.v * p.d.lc_reason_headway;
    o.reason = deficit - p.d.lc_reason_dv >= sign * kEpsV && range - s.lg >= sign * kEpsD;
  }
  const bool counts = leader_counts(p, s);
  const auto fires = [&](double dx, double dy, double t) {
    return rd::field(p, nv, dx, dy, t) > p.m.apf_y_sf * (1.0 - sign * kEpsF);
  };
  const bool fires_now = s.nv && fires(host.x - nv.x, host.y - nv.y, rd::ttc(p, host.x, host.v, nv.x, nv.v));
  const rd::Traj lt = rd::constant_speed(p, lead);
  const rd::Traj nt = rd::predict_straight(p, nv, 0.0);  // the NV holding its speed
  const double line = (g_side.host_y + g_side.target_y) / 2;
  const double wx = kLen + p.d.overlap_margin_x, wy = kWid + p.d.overlap_margin_y;
  for (int alpha = 0; alpha < 2; ++alpha) {
    bool met_below = false;
    for (int k = 0; k < rd::kAx; ++k) {
      const rd::Traj h = rd::predict_host(
          p, host, rd::ax_of(k), g_side.host_y + (g_side.target_y - g_side.host_y) * alpha,
          alpha != 0 ? rd::lat_hold(p, 0) : 0, rd::speed_cap(p, host, lead, counts, alpha, rd::ax_of(k)));
      bool road = true, meets = false, nv_ok = true;
      for (int i = 0; i < rd::kN; ++i) {
        const double reach = kWid / 2 + kLen / 2 * std::fabs(h.yaw[i]);
        road = road && h.y[i] - reach >= p.r.right_road_edge + sign * kEpsD &&
               h.y[i] + reach <= p.r.left_road_edge - sign * kEpsD;
        const auto overlaps = [&](const rd::Traj& t) {
          return std::fabs(t.x[i] - h.x[i]) < wx + sign * kEpsD &&
                 std::fabs(t.y[i] - h.y[i]) < wy - kWid / 2 + reach + sign * kEpsD;
        };
        meets = meets || (s.leader && overlaps(lt));
        if (alpha == 0 || !s.nv) continue;
        nv_ok = nv_ok && !overlaps(nt);
        nv_ok =
            nv_ok && !fires(h.x[i] - nt.x[i], h.y[i] - nt.y[i], rd::ttc(p, h.x[i], h.v[i], nt.x[i], nt.v[i]));
        if (g_side.dir() * (h.y[i] - line) + reach > -sign * kEpsD ||
            i == rd::kN - 1) {  // in the target lane, or the end
          const double bumper = h.x[i] - nt.x[i] - kLen;
          nv_ok = nv_ok && bumper - rd::safe_gap(p, nt.v[i], h.v[i]) >= sign * kEpsD;
        }
      }
      o.meets_leader[alpha][k] = meets;
      // The time-gap rule (lane keeping above -follow_decel): at the horizon's end the gap, plus what
      // the closing speed there opens within follow_restore_time, at least gap_min + follow_time_gap v.
      if (alpha == 0 && s.leader && rd::ax_of(k) > -p.d.follow_decel) {
        const int e = rd::kN - 1;
        const double vr = std::max(h.v[e], 0.0);
        const double slack = lt.x[e] - h.x[e] - kLen + (lt.v[e] - vr) * p.d.follow_restore_time -
                             p.d.gap_min - p.d.follow_time_gap * vr;
        o.time_gap_out[k] = lt.x[e] > h.x[e] && slack < -sign * kEpsD;
      }
      if (alpha == 0) continue;
      if (k == 0) o.change_m4_meets_leader = meets;
      const bool row = road && nv_ok && !fires_now;
      o.room = o.room || (row && !meets && !met_below);
      o.room_without_leader = o.room_without_leader || row;
      met_below = met_below || meets;
    }
  }
  return o;
}

struct Counts {
  long scenes = 0;
  long p1_change = 0, p1_brake = 0, p1_band = 0, p1_bad = 0;
  long p2_pairs = 0, p2_bad = 0, p2_band = 0, p2_no_room = 0;
  long p3_lines = 0, p3_alpha_bad = 0, p3_ax_bad = 0, p3_leader_boundary = 0, p3_leader_bound = 0;
  long p3_refined = 0;
  long p4_cells = 0, p4_unavoidable = 0, p4_bad = 0;
  long p5_cells = 0, p5_inside = 0, p5_bad = 0;
  int printed = 0;
};

void report(Counts* c, const char* what, const std::string& detail) {
  if (c->printed++ < 12) std::printf("    VIOLATION %s: %s\n", what, detail.c_str());
}

std::string describe(const Scene& s) {
  char b[200];
  std::snprintf(b, sizeof b, "host %.2f; leader %s gap %.2f at %.2f; NV %s gap %.2f dv %.2f kappa %.2f", s.vh,
                s.leader ? "" : "(none)", s.lg, s.lv, s.nv ? "" : "(none)", s.ng, s.ndv, s.nk);
  return b;
}

// Property 4 for one decision: the chosen cell predicted again in double overlaps nothing (the
// documented margins less kCellTol); no feasible cell (kind none) only where the leader is met by
// every lane-keeping row (so by every strategy the rule allows).
void check_cell(const rd::P& p, const Scene& s, const Outcome& o, const Rules& loose, Counts* c) {
  ++c->p4_cells;
  if (o.kind == 0) {
    bool all = true;
    for (int k = 0; k < rd::kAx; ++k) all = all && loose.meets_leader[0][k];
    ++c->p4_unavoidable;
    if (!all) report(c, "4 (nothing feasible where a lane-keeping row is clear)", describe(s));
    if (!all) ++c->p4_bad;
    return;
  }
  const double vmax = p.r.v_max;
  const rd::Car host = rcar(0, g_side.host_y, std::clamp(s.vh, 0.0, vmax), s.kh);
  const rd::Car lead = rcar(leader_x(s), g_side.host_y, s.lv, 0.5);
  const rd::Traj h = rd::predict_host(p, host, o.ax, o.alpha != 0 ? g_side.target_y : g_side.host_y,
                                      o.alpha != 0 ? rd::lat_hold(p, 0) : 0,
                                      rd::speed_cap(p, host, lead, leader_counts(p, s), o.alpha, o.ax));
  const rd::Traj lt = rd::constant_speed(p, lead);
  const rd::Traj nt = rd::predict_straight(p, rcar(nv_x(s), g_side.target_y, s.vh + s.ndv, s.nk), o.nv_ax);
  bool hit = false;
  for (int i = 0; i < rd::kN; ++i) {
    const double reach = kWid / 2 + kLen / 2 * std::fabs(h.yaw[i]);
    const auto overlaps = [&](const rd::Traj& t) {
      return std::fabs(t.x[i] - h.x[i]) < kLen + p.d.overlap_margin_x - kCellTol &&
             std::fabs(t.y[i] - h.y[i]) < reach + kWid / 2 + p.d.overlap_margin_y - kCellTol;
    };
    hit = hit || (s.leader && overlaps(lt)) || (s.nv && overlaps(nt));
  }
  if (hit) {
    ++c->p4_bad;
    report(c, "4 (the chosen cell overlaps)",
           describe(s) + " -> alpha " + std::to_string(o.alpha) + " a_x " + std::to_string(o.ax));
  }
}

// Between two neighbouring cells whose a_x differ by more than one step, the line is refined by
// bisection down to 1/64 of its step: a steep transition passes through every a_x step on the way
// (true), a jump does not (false), nor does an alpha that changes and changes back in between.
template <typename Decide>
bool steps_through(Decide& decide, Var v, const Scene& sa, const Scene& sb, const Outcome& oa,
                   const Outcome& ob, int depth, Counts* c) {
  if (std::fabs(oa.ax - ob.ax) <= 0.5 + 1e-9) return true;
  if (depth == 6) return false;
  Scene sm = sa;
  const double* const fa[] = {&sa.lg, &sa.lv, &sa.ng, &sa.ndv, &sa.nk, &sa.vh};
  const double* const fb[] = {&sb.lg, &sb.lv, &sb.ng, &sb.ndv, &sb.nk, &sb.vh};
  set_var(&sm, v, 0.5 * (*fa[v] + *fb[v]));
  const Outcome om = decide(sm);
  ++c->p3_refined;
  if (om.alpha != oa.alpha) return false;
  return steps_through(decide, v, sa, sm, oa, om, depth + 1, c) &&
         steps_through(decide, v, sm, sb, om, ob, depth + 1, c);
}

// One model, one implementation: every property over the grid.
template <typename Decide>
Counts check_model(const rd::P& rp, const char* label, Decide& decide) {
  Counts c;
  for (const Plane& pl : grid()) {
    const int nx = pl.x.n, ny = pl.y.n;
    std::vector<Scene> sc(static_cast<size_t>(nx * ny));
    std::vector<Outcome> out(sc.size());
    std::vector<Rules> strict(sc.size()), loose(sc.size());
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const size_t k = static_cast<size_t>(iy * nx + ix);
        Scene s = pl.base;
        set_var(&s, pl.x.var, pl.x.at(ix));
        set_var(&s, pl.y.var, pl.y.at(iy));
        sc[k] = s;
        out[k] = decide(s);
        strict[k] = rules(rp, s, +1.0);
        loose[k] = rules(rp, s, -1.0);
        ++c.scenes;
        // Property 1.
        if (strict[k].reason && strict[k].room) {
          ++c.p1_change;
          if (out[k].alpha != g_side.alpha || out[k].kind == 0) {
            ++c.p1_bad;
            report(&c, "1 (room and a reason, no lane change)", describe(s));
          }
        } else if (strict[k].reason && loose[k].change_m4_meets_leader) {
          ++c.p1_brake;
          if (out[k].alpha != 0 || out[k].ax >= 0.0) {
            ++c.p1_bad;
            report(&c, "1 (the leader too close for any change, no braking in lane)", describe(s));
          }
        } else if (loose[k].reason && loose[k].room) {
          ++c.p1_band;
        }
        check_cell(rp, s, out[k], loose[k], &c);
        // Property 5, the time gap: a lane-keeping choice is never a row the time-gap rule excludes,
        // and inside the time gap now (gap_min + follow_time_gap v_host) while not opening (the host
        // at least as fast as the leader), it brakes.
        if (out[k].alpha == 0 && out[k].kind != 0 && s.leader) {
          ++c.p5_cells;
          const int row = static_cast<int>(std::lround((out[k].ax + 4.0) * 2.0));
          const bool inside = s.lg < rp.d.gap_min + rp.d.follow_time_gap * s.vh - kEpsD && s.vh >= s.lv;
          c.p5_inside += inside;
          if (strict[k].time_gap_out[row] || (inside && out[k].ax >= 0.0)) {
            ++c.p5_bad;
            report(&c, "5 (lane keeping holds a time gap below the floor)",
                   describe(s) + " -> a_x " + std::to_string(out[k].ax));
          }
        }
      }
    }
    // The sweep lines: rows (x varies) and columns (y varies).
    for (int dir = 0; dir < 2; ++dir) {
      const Axis& ax = dir == 0 ? pl.x : pl.y;
      const int lines = dir == 0 ? ny : nx, len = dir == 0 ? nx : ny;
      for (int l = 0; l < lines; ++l) {
        ++c.p3_lines;
        int changes = 0;
        for (int i = 0; i + 1 < len; ++i) {
          const size_t a = dir == 0 ? static_cast<size_t>(l * nx + i) : static_cast<size_t>(i * nx + l);
          const size_t b = dir == 0 ? a + 1 : a + static_cast<size_t>(nx);
          // Property 2, for b the next cell up the line: a change must survive the step "from" ->
          // "to" towards less NV threat (further back, slower, calmer) or towards a stronger reason
          // (the leader nearer or slower) while "to" still has room.
          const bool leader_var = ax.var == kLeaderGap || ax.var == kLeaderSpeed;
          if (ax.var != kHostSpeed) {
            const size_t from = ax.var == kNvGap ? a : b, to = ax.var == kNvGap ? b : a;
            ++c.p2_pairs;
            if (out[from].alpha != 0 && out[to].alpha == 0) {
              const bool exempt = leader_var && !strict[to].room;
              if (exempt && loose[to].room) ++c.p2_band;
              if (exempt) ++c.p2_no_room;
              if (!exempt) {
                ++c.p2_bad;
                report(&c, "2 (less threat or a stronger reason turned a change into keeping)",
                       describe(sc[from]) + "  ->  " + describe(sc[to]));
              }
            }
          }
          // Property 3.
          if (out[a].alpha != out[b].alpha) {
            // the leader-avoidance boundary: the keeping side has no room only because of the leader
            const size_t keep = out[a].alpha == 0 ? a : b;
            if (loose[keep].room_without_leader && !strict[keep].room) {
              ++c.p3_leader_boundary;
            } else {
              ++changes;
            }
          } else if (std::fabs(out[a].ax - out[b].ax) > 0.5 + 1e-9 &&
                     !steps_through(decide, ax.var, sc[a], sc[b], out[a], out[b], 0, &c)) {
            // leader-bound braking: in either cell the next higher a_x of its alpha meets the leader
            const auto bound = [&](size_t k) {
              const int row = static_cast<int>(std::lround((out[k].ax + 4.0) * 2.0));
              return row + 1 < rd::kAx && strict[k].meets_leader[out[k].alpha != 0 ? 1 : 0][row + 1];
            };
            if (bound(a) || bound(b)) {
              ++c.p3_leader_bound;
              if (std::getenv("HLAD_PROP_DEBUG") && c.p3_leader_bound < 40)
                std::printf("   leader-bound: %s | %s -> %.1f / %.1f alpha %d kind %d/%d\n",
                            describe(sc[a]).c_str(), describe(sc[b]).c_str(), out[a].ax, out[b].ax,
                            out[a].alpha, out[a].kind, out[b].kind);
            } else {
              ++c.p3_ax_bad;
              char m[96];
              std::snprintf(m, sizeof m, " -> a_x %.1f / %.1f (alpha %d)", out[a].ax, out[b].ax,
                            out[a].alpha);
              report(&c, "3 (a_x jumps)", describe(sc[a]) + " | " + describe(sc[b]) + m);
            }
          }
        }
        if (changes > 1) {
          ++c.p3_alpha_bad;
          report(&c, "3 (alpha changes more than once)",
                 pl.name + ", line along " + kVarName[ax.var] + " at " + describe(sc[dir == 0 ? l * nx : l]));
        }
      }
    }
  }
  std::printf(
      "%s: %ld scenes (grid: %zu planes, every row and column a sweep line, %ld lines)\n"
      "  property 1: %ld with room and a reason (all changed), %ld with the leader too close (all braked), "
      "%ld on a rule boundary (not asserted), %ld violations\n"
      "  property 2: %ld neighbouring pairs, %ld violations (%ld pairs where the nearer/slower leader leaves "
      "no room, %ld of them on a boundary)\n"
      "  property 3: %ld lines, %ld with alpha changing more than once, %ld a_x jumps; documented "
      "boundaries: %ld alpha changes at the leader-avoidance boundary, %ld a_x jumps of leader-bound "
      "braking; %ld scenes between cells to refine steep a_x transitions\n"
      "  property 4: %ld chosen cells, %ld overlap; %ld with nothing feasible (every lane-keeping row "
      "meets the leader)\n"
      "  property 5: %ld lane-keeping choices behind a leader, %ld of them inside the time gap and not "
      "opening, %ld violations\n",
      label, c.scenes, grid().size(), c.p3_lines, c.p1_change, c.p1_brake, c.p1_band, c.p1_bad, c.p2_pairs,
      c.p2_bad, c.p2_no_room, c.p2_band, c.p3_lines, c.p3_alpha_bad, c.p3_ax_bad, c.p3_leader_boundary,
      c.p3_leader_bound, c.p3_refined, c.p4_cells, c.p4_bad, c.p4_unavoidable, c.p5_cells, c.p5_inside,
      c.p5_bad);
  return c;
}

void print_grid() {
  for (const Plane& pl : grid()) {
    std::printf("  plane '%s': %s %.2f..%.2f step %.2f x %s %.2f..%.2f step %.2f (%d scenes)\n",
                pl.name.c_str(), kVarName[pl.x.var], pl.x.lo, pl.x.at(pl.x.n - 1), pl.x.step,
                kVarName[pl.y.var], pl.y.lo, pl.y.at(pl.y.n - 1), pl.y.step, pl.x.n * pl.y.n);
  }
}

void check_all(const hlad::params::Model& m, bool on_firmware, const Side& side = kChangeLeft) {
  g_side = side;
  const rd::P rp{m};
  const d::Params fp = d::make_params(m);
  std::printf("%s, %s, %s; the grid:\n", m.name, on_firmware ? "fixed-point firmware" : "double reference",
              side.alpha < 0 ? "host in the right lane, changes left"
                             : "mirrored: host in the left lane, changes right");
  print_grid();
  auto fw = [&](const Scene& s) { return firmware(fp, s); };
  auto ref = [&](const Scene& s) { return reference(rp, s); };
  const Counts c = on_firmware ? check_model(rp, m.name, fw) : check_model(rp, m.name, ref);
  assert_true(c.scenes >= 10000);
  assert_true(c.p1_change > 1000);  // the properties are exercised, not vacuous
  assert_true(c.p1_brake > 100);
  assert_int_equal(c.p1_bad, 0);
  assert_int_equal(c.p2_bad, 0);
  assert_int_equal(c.p3_alpha_bad, 0);
  assert_int_equal(c.p3_ax_bad, 0);
  assert_int_equal(c.p4_bad, 0);
  assert_true(c.p5_inside > 100);
  assert_int_equal(c.p5_bad, 0);
}

}  // namespace

static void test_properties_hlm_a_firmware(void**) {
  check_all(hlad::params::kHlmA, true);
}
static void test_properties_hlm_b_firmware(void**) {
  check_all(hlad::params::kHlmB, true);
}
static void test_properties_hlm_a_reference(void**) {
  check_all(hlad::params::kHlmA, false);
}
static void test_properties_hlm_b_reference(void**) {
  check_all(hlad::params::kHlmB, false);
}
// The mirrored scenes: changes to the right.
static void test_properties_right_hlm_a_firmware(void**) {
  check_all(hlad::params::kHlmA, true, kChangeRight);
}
static void test_properties_right_hlm_b_firmware(void**) {
  check_all(hlad::params::kHlmB, true, kChangeRight);
}
static void test_properties_right_hlm_a_reference(void**) {
  check_all(hlad::params::kHlmA, false, kChangeRight);
}
static void test_properties_right_hlm_b_reference(void**) {
  check_all(hlad::params::kHlmB, false, kChangeRight);
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_properties_hlm_a_firmware),
      cmocka_unit_test(test_properties_hlm_b_firmware),
      cmocka_unit_test(test_properties_hlm_a_reference),
      cmocka_unit_test(test_properties_hlm_b_reference),
      cmocka_unit_test(test_properties_right_hlm_a_firmware),
      cmocka_unit_test(test_properties_right_hlm_b_firmware),
      cmocka_unit_test(test_properties_right_hlm_a_reference),
      cmocka_unit_test(test_properties_right_hlm_b_reference),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
