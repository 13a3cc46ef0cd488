// Independent double-precision reference of the lane-change decision (Eq. 23-39): APF, TTC,
// trigger, cost, host/NV prediction and the bimatrix game. It follows the paper and docs/model.md in
// plain double arithmetic (std::exp, std::atan, full cost re-evaluation per cell), sharing no code
// with firmware/decision. The host predictor law is the one documented in firmware/decision/game.cpp
// (it is a modelling choice, so both must implement it; here it is re-derived in double).
#pragma once

#include <algorithm>
#include <cmath>

#include "hlad/params.hpp"

namespace hlad::ref::decision {

struct Car {
  bool valid = false;
  double x = 0, y = 0, v = 0, yaw = 0, kappa = 0, length = 4.5, width = 1.8;
  double vy = 0;  // lateral speed (+Y left)
};

struct Situation {
  Car host, leader, nv, nv_leader;
  Car lane_pace;  // the target lane's slowest car ahead of nv_leader within the reason's range (the offer
                  // only)
  double y_lane = -3.0;
  int alpha_side = 0;
  bool return_right = false;  // a keep-right return is the reason (alpha_side = +1)
  bool alpha_fixed = false;
  int fixed_alpha = 0;
  double lc_elapsed = 0;           // how long the change in progress has run (s)
  bool leader_may_change = false;  // the leader is held back by its own leader (the pass bound)
  int leader_side = 0;             // the side lane the leader changes from or to (leader_leaves, held)
  bool patient = false;            // the same leader has held the host back by lc_patience_dv that long
};

struct P {
  params::Model m;
  params::Road r = params::kRoad;
  params::Vehicle veh = params::kVehicle;
  params::Decision d = params::kDecision;
};

inline double ax_of(int k) {
  return -4.0 + 0.5 * k;
}
constexpr int kAx = 13, kN = 6;

// ---- APF (Eq. 23-24), TTC ----
inline double ttc(const P& p, double xh, double vh, double xn, double vn) {
  const double closing = xn <= xh ? vn - vh : vh - vn;
  if (closing <= 0) return p.d.ttc_max;
  return std::min(std::fabs(xn - xh) / closing, p.d.ttc_max);
}
inline double field(const P& p, const Car& nv, double dx, double dy, double t) {
  const double k = std::clamp(nv.kappa, 0.0, 1.0);
  const double sx = p.m.apf_b_x * std::exp(k) * nv.length;
  const double sy = p.m.apf_b_y * nv.width;
  const double q = dx * dx / (2 * sx * sx) + dy * dy / (2 * sy * sy);
  const double lambda = p.m.apf_lambda0 * std::exp(k) / ((t + p.m.apf_eps) * (t + p.m.apf_eps));
  return lambda * std::exp(-std::pow(q, p.m.apf_a));
}
inline bool fires(const P& p, const Car& nv, double dx, double dy, double t) {
  return field(p, nv, dx, dy, t) > p.m.apf_y_sf;
}

// ---- vehicle model (Eq. 1-4), Heun with the speed clamped to [0, v_max] ----
struct St {
  double v, yaw, x, y;
};
inline St deriv(const P& p, const St& s, double a, double delta, double* dv) {
  const double beta = std::atan(p.veh.b_r / (p.veh.b_f + p.veh.b_r) * std::tan(delta));
  *dv = a;
  return St{0.0, s.v * std::tan(beta) / p.veh.b_r, s.v * std::cos(s.yaw + beta) / std::cos(beta),
            s.v * std::sin(s.yaw + beta) / std::cos(beta)};
}
// v_hi: the speed the step may reach (v_max; a capped row's cap, speed_cap).
inline St heun(const P& p, const St& s, double a, double delta, double dt, double v_hi) {
  double dv = 0;
  const St k1 = deriv(p, s, a, delta, &dv);
  St pr{std::clamp(s.v + dv * dt, 0.0, std::min(v_hi, p.r.v_max)), s.yaw + k1.yaw * dt, s.x + k1.x * dt,
        s.y + k1.y * dt};
  const St k2 = deriv(p, pr, a, delta, &dv);
  return St{pr.v, s.yaw + 0.5 * dt * (k1.yaw + k2.yaw), s.x + 0.5 * dt * (k1.x + k2.x),
            s.y + 0.5 * dt * (k1.y + k2.y)};
}

inline St heun(const P& p, const St& s, double a, double delta, double dt) {
  return heun(p, s, a, delta, dt, p.r.v_max);
}

struct Traj {
  double x[kN], y[kN], v[kN];
  double yaw[kN] = {};
};
// The lateral start delay of a change row still to come after `elapsed` s of the change, in whole
// samples (nearest): the model's pred_lat_delay.
inline int lat_hold(const P& p, double elapsed) {
  return static_cast<int>(std::floor(std::max(p.m.pred_lat_delay - elapsed, 0.0) / 0.5 + 0.5));
}
// Host: one 0.5 s step per sample, steered to y_target by the documented cascade (steer held); for
// the first `hold` samples towards its own starting Y (the lateral start delay); the speed up to
// v_cap (speed_cap).
inline Traj predict_host(const P& p, const Car& h, double a, double y_target, int hold = 0,
                         double v_cap = 1e9) {
  Traj t{};
  St s{std::clamp(h.v, 0.0, p.r.v_max), h.yaw, h.x, h.y};
  const double L = p.veh.b_f + p.veh.b_r;
  for (int i = 0; i < kN; ++i) {
    const double y_goal = i < hold ? h.y : y_target;
    for (int k = 0; k < 1; ++k) {
      const double ve = std::max(s.v, p.d.pred_v_min);
      // lateral speed bound pred_v_lat_max: e_y limited to pred_v_lat_max * pred_t_lat
      const double e_lat = p.d.pred_v_lat_max * p.d.pred_t_lat;
      const double yd = std::clamp(std::clamp(y_goal - s.y, -e_lat, e_lat) / (ve * p.d.pred_t_lat),
                                   -p.d.pred_yaw_max, p.d.pred_yaw_max);
      const double delta = std::clamp(L * (yd - s.yaw) / (ve * p.d.pred_t_yaw),
                                      -params::kSupervisor.delta_max, params::kSupervisor.delta_max);
      s = heun(p, s, a, delta, 0.5, v_cap);
    }
    t.x[i] = s.x;
    t.y[i] = s.y;
    t.v[i] = s.v;
    t.yaw[i] = s.yaw;
  }
  return t;
}
// ---- the other vehicles' lateral motion (docs/model.md, "Lateral speed of the tracks") ----
// A car moves sideways at vy until it reaches the nearest lane centre beyond its Y in that
// direction (where a lane change ends); with none on the road, or off the lanes, it keeps its Y.
inline int lane_count(const P& p) {
  return static_cast<int>(std::floor((p.r.left_road_edge - p.r.right_road_edge) / p.r.lane_width + 1e-6));
}
inline bool on_lanes(const P& p, double y) {
  const double lo = p.r.right_lane_centre - p.r.lane_width / 2;
  return y >= lo && y < lo + lane_count(p) * p.r.lane_width;
}
inline double pred_y(const P& p, const Car& c, double t) {
  if (c.vy == 0 || !on_lanes(p, c.y)) return c.y;
  double end = c.y;
  bool found = false;
  for (int k = 0; k < lane_count(p); ++k) {
    const double ck = p.r.right_lane_centre + k * p.r.lane_width;
    const bool beyond = c.vy > 0 ? ck > c.y : ck < c.y;
    if (beyond && (!found || std::fabs(ck - c.y) < std::fabs(end - c.y))) {
      end = ck;
      found = true;
    }
  }
  const double moved = c.y + c.vy * t;
  return c.vy > 0 ? std::min(moved, end) : std::max(moved, end);
}
// Whether a car counts in the lane of centre lane_y: its centre is in the lane, or somewhere
// between now and the 3 s horizon it would overlap (with the overlap margin) a car of the
// vehicle's size at the lane's centre.
inline bool counts_in_lane(const P& p, const Car& c, double lane_y) {
  if (!c.valid || !on_lanes(p, c.y)) return false;
  const double half = p.r.lane_width / 2;
  if (c.y >= lane_y - half && c.y < lane_y + half) return true;
  const double y_end = pred_y(p, c, 3.0);
  const double window = (c.width + p.veh.width) / 2 + p.d.overlap_margin_y;
  return std::min(c.y, y_end) - window < lane_y && std::max(c.y, y_end) + window > lane_y;
}

inline Traj predict_straight(const P& p, const Car& c, double a) {
  Traj t{};
  St s{std::clamp(c.v, 0.0, p.r.v_max), c.yaw, c.x, c.y};
  for (int i = 0; i < kN; ++i) {
    s = heun(p, s, a, 0.0, 0.5);
    t.x[i] = s.x;
    t.y[i] = s.y + pred_y(p, c, 0.5 * (i + 1)) - c.y;
    t.v[i] = s.v;
  }
  return t;
}
inline Traj constant_speed(const P& p, const Car& c) {
  Traj t{};
  for (int i = 0; i < kN; ++i) {
    t.x[i] = c.x + c.v * 0.5 * (i + 1);
    t.y[i] = pred_y(p, c, 0.5 * (i + 1));
    t.v[i] = c.v;
  }
  return t;
}

// ---- cost of one player over the horizon (Eq. 26-36 + the optional comfort term) ----
// alpha: the player's lane-change decision; lv: its leader's trajectory (nullptr: none);
// nv: the merging conflict's trajectory (Gamma_slat, nullptr: none).
inline double cost(const P& p, double kappa, int alpha, double a, const Traj& self, const Traj* lv,
                   const Traj* nv) {
  const double k = std::clamp(kappa, 0.0, 1.0);
  double sum = 0;
  for (int i = 0; i < kN; ++i) {
    double g_slog = 0, g_slat = 0;
    if (lv) {
      const double dv = lv->v[i] - self.v[i];                                    // Eq. 29
      const double ds = std::hypot(lv->x[i] - self.x[i], lv->y[i] - self.y[i]);  // Eq. 30
      g_slog = p.m.omega_vlog * (dv < 0 ? 1.0 : 0.0) * dv * dv + p.m.omega_slog / (ds * ds + p.d.eps_gap);
    }
    if (nv) {
      const double dv = self.v[i] - nv->v[i];                                    // Eq. 33
      const double ds = std::hypot(nv->x[i] - self.x[i], nv->y[i] - self.y[i]);  // Eq. 34
      g_slat = p.m.omega_vlat * (dv < 0 ? 1.0 : 0.0) * dv * dv + p.m.omega_slat / (ds * ds + p.d.eps_gap);
    }
    const double a2 = alpha * alpha;
    const double gs = p.m.k_slog * (1 - a2) * g_slog + p.m.k_slat * a2 * g_slat;    // Eq. 27
    const double ge = p.m.k_e * (self.v[i] - p.r.v_max) * (self.v[i] - p.r.v_max);  // Eq. 36
    sum += (1 - k) * gs + k * p.m.vartheta * ge + p.m.k_c * a * a;                  // Eq. 26
  }
  return sum;
}

// The abort rule's stop check: the bumper gap to the origin-lane leader exceeds
// v_c * t_react + v_c^2 / (2 b) + margin (v_c the closing speed; not closing: any positive gap).
inline bool stop_check(const P& p, double gap, double vc) {
  if (vc <= 0) return gap > 0;
  return gap > vc * p.d.abort_t_react + vc * vc / (2 * p.d.abort_decel) + p.d.abort_margin;
}
inline bool can_stop_behind(const P& p, const Car& host, const Car& leader) {
  if (!leader.valid) return true;
  return stop_check(p, leader.x - host.x - (host.length + leader.length) / 2, host.v - leader.v);
}

// ---- the safe-gap rule (docs/model.md, "Safe-gap rule") ----
// RSS-style: the vehicle behind reacts after gap_t_react and brakes at gap_rear_decel, the one ahead
// brakes at gap_front_decel; the bumper gap must cover the difference of their stopping distances
// and never fall below gap_min.
inline double safe_gap(const P& p, double v_rear, double v_front) {
  const double vr = std::max(v_rear, 0.0), vf = std::max(v_front, 0.0);
  const double need =
      vr * p.d.gap_t_react + vr * vr / (2 * p.d.gap_rear_decel) - vf * vf / (2 * p.d.gap_front_decel);
  return std::max(need, p.d.gap_min);
}
// Two cars of one lane, centres xa, xb: the one behind keeps its safe gap to the one ahead.
inline bool gap_safe(const P& p, double xa, double va, double la, double xb, double vb, double lb) {
  const double bumper = std::fabs(xb - xa) - (la + lb) / 2;
  return xa <= xb ? bumper >= safe_gap(p, va, vb) : bumper >= safe_gap(p, vb, va);
}

// The fastest rear car at bumper gap `gap` behind one at v_front that still stops gap_min behind it
// after its reaction time (both braking): the positive root of v t + v^2/(2 b_r) = gap - gap_min +
// v_f^2/(2 b_f); 0 when there is none.
inline double safe_speed(const P& p, double gap, double v_front) {
  const double vf = std::max(v_front, 0.0), t = p.d.gap_t_react, a = 1.0 / (2 * p.d.gap_rear_decel);
  const double c = gap - p.d.gap_min + vf * vf / (2 * p.d.gap_front_decel);
  if (c <= 0) return 0.0;
  return (-t + std::sqrt(t * t + 4 * a * c)) / (2 * a);
}
// The time-gap rule (docs/model.md, "Decision rules"): a follower at bumper gap `gap` keeps its time
// gap when the gap, plus what its closing speed opens within follow_restore_time, is at least
// gap_min + follow_time_gap v_rear.
inline bool keeps_time_gap(const P& p, double gap, double v_rear, double v_front) {
  const double vr = std::max(v_rear, 0.0), vf = std::max(v_front, 0.0);
  return gap + (vf - vr) * p.d.follow_restore_time >= p.d.gap_min + p.d.follow_time_gap * vr;
}
// The speed a host row heads for (docs/model.md, "Game"): a lane-keeping row that accelerates while
// the leader is in its cost (leader_counts) stops at the leader's speed, at most the speed that keeps
// the safe gap behind the leader now and at least the host's own; every other row at v_max.
inline double speed_cap(const P& p, const Car& host, const Car& leader, bool leader_counts, int alpha,
                        double a) {
  if (alpha != 0 || !leader_counts || a <= 0) return p.r.v_max;
  const double bumper = leader.x - host.x - (host.length + leader.length) / 2;
  return std::min(std::max(host.v, std::min(leader.v, safe_speed(p, bumper, leader.v))), p.r.v_max);
}

// ---- the lane-change reason (docs/model.md, "Decision rules") ----
// A leader at v_max - lc_reason_dv or slower whose bumper gap the host at v_max would close within
// lc_reason_time, or that the host follows within lc_reason_headway at the leader's speed.
inline bool leader_in_range(const P& p, const Car& host, const Car& leader) {
  if (!leader.valid) return false;
  const double v = std::max(leader.v, 0.0);
  const double range = (p.r.v_max - v) * p.d.lc_reason_time + v * p.d.lc_reason_headway;
  return leader.x - host.x - (host.length + leader.length) / 2 <= range;
}
inline bool leader_holds_back(const P& p, const Car& host, const Car& leader) {
  return leader_in_range(p, host, leader) && p.r.v_max - std::max(leader.v, 0.0) >= p.d.lc_reason_dv;
}
// Patience: a leader within the range at v_max - lc_patience_dv or slower is a reason once it has
// done so for lc_patience_time (the flag, an input); the lane must then gain lc_patience_dv on it.
inline bool reason_of(const P& p, const Car& host, const Car& leader, bool patient) {
  if (leader_holds_back(p, host, leader)) return true;
  return patient && leader_in_range(p, host, leader) &&
         p.r.v_max - std::max(leader.v, 0.0) >= p.d.lc_patience_dv;
}
inline double gain_asked(const P& p, bool patient) {
  return patient ? p.d.lc_patience_dv : p.d.lc_reason_dv;
}
// The speed a lane offers: its first car's (at most v_max) when that car is within the reason's
// range, whatever its speed, else v_max.
inline double lane_offer(const P& p, const Car& host, const Car& first) {
  return leader_in_range(p, host, first) ? std::clamp(first.v, 0.0, p.r.v_max) : p.r.v_max;
}
// With the lane's pace: the slowest of its cars within the reason's range, v_max when none is.
inline double lane_offer(const P& p, const Car& host, const Car& first, const Car& pace) {
  return std::min(lane_offer(p, host, first), lane_offer(p, host, pace));
}

// The lane a leader leaves: a leader whose centre lies lc_leave_offset or more towards a side
// (-1: left, +Y; +1: right) from the host's lane centre y_ref, or on that side and moving towards
// y_ref at lc_leave_v_y or faster, is changing lanes between that lane and the host's (the side it
// returns; 0: none), which then offers at most the leader's speed (the decider holds the side for
// lc_leave_hold after, a state the situation carries).
inline int leader_leaves(const P& p, const Car& leader, double y_ref) {
  if (!leader.valid) return 0;
  const double off = leader.y - y_ref;
  const double towards = off > 0 ? -leader.vy : leader.vy;
  if (off != 0 && (std::fabs(off) >= p.d.lc_leave_offset || towards >= p.d.lc_leave_v_y))
    return off > 0 ? -1 : 1;
  return 0;
}

// ---- roles in the target lane (paper Sec. II) ----
// Of the cars that count in the target lane (centre lane_y, counts_in_lane): a car whose rear
// bumper (x - L/2) is at or ahead of the host's front bumper (x_h + L_h/2) is entirely ahead: it is
// the host's leader after the change (LV), not the conflict vehicle. The NV is the car nearest to
// the host along X (|x - x_h|) among the others (behind or alongside). nv_leader: the NV's own
// leader (the nearest car of the lane ahead of the NV), or the LV (the nearest car entirely ahead)
// when there is no NV. Indices into cars, -1: none.
struct Roles {
  int nv = -1, nv_leader = -1;
  int pace = -1;  // the slowest car of the lane ahead of nv_leader within the reason's range
};
inline Roles target_lane_roles(const P& p, const Car& host, const Car* cars, int n, double lane_y) {
  Roles r;
  const double front = host.x + host.length / 2;
  int lv = -1;
  for (int i = 0; i < n; ++i) {
    if (!counts_in_lane(p, cars[i], lane_y)) continue;
    if (cars[i].x - cars[i].length / 2 >= front) {
      if (lv < 0 || cars[i].x < cars[lv].x) lv = i;
    } else if (r.nv < 0 || std::fabs(cars[i].x - host.x) < std::fabs(cars[r.nv].x - host.x)) {
      r.nv = i;
    }
  }
  if (r.nv < 0) {
    r.nv_leader = lv;
  } else {
    for (int i = 0; i < n; ++i) {
      if (i == r.nv || !counts_in_lane(p, cars[i], lane_y)) continue;
      if (cars[i].x > cars[r.nv].x && (r.nv_leader < 0 || cars[i].x < cars[r.nv_leader].x)) r.nv_leader = i;
    }
  }
  // the pace: beyond the first car, within range, in the lane at the horizon's end (where it goes)
  const auto bound_for = [&](const Car& c) {
    const double y_end = pred_y(p, c, 3.0);
    const double half = p.r.lane_width / 2;
    return c.valid && on_lanes(p, y_end) && y_end >= lane_y - half && y_end < lane_y + half;
  };
  for (int i = 0; i < n && r.nv_leader >= 0; ++i) {
    if (i == r.nv_leader || !bound_for(cars[i]) || cars[i].x <= cars[r.nv_leader].x) continue;
    if (leader_in_range(p, host, cars[i]) && (r.pace < 0 || cars[i].v < cars[r.pace].v)) r.pace = i;
  }
  return r;
}

// ---- the lane-change side on N lanes (docs/model.md, "Decision rules") ----
// lanes: the road's lane count; lane: the host's (0 = rightmost); left_first / right_first: the
// first car ahead in that lane as the roles name it (the NV's leader, or the LV without an NV),
// nullptr: none; no_room_side: the side whose last solve had a reason but no room (0: none).
// Returns the side (-1 left, +1 right, 0 none) and whether the keep-right return is the reason.
// keep_right: pass on the left only, and return to the right lane when its first car ahead would
// not hold the host back; without it: pass on either side where the lane gains, the left first.
struct Side {
  int side = 0;
  bool return_right = false;
};
inline Side choose_side(const P& p, int lanes, int lane, const Car& host, const Car& leader,
                        const Car* left_first, const Car* right_first, int no_room_side,
                        const Car* left_pace = nullptr, const Car* right_pace = nullptr, int leader_side = 0,
                        bool patient = false) {
  const bool has_left = lane >= 0 && lane + 1 < lanes, has_right = lane >= 1 && lane < lanes;
  if (!has_left && !has_right) return Side{};
  // the speed a lane offers: its first car's within the reason's range, else v_max
  const auto offer1 = [&](const Car* c) {
    return c && leader_in_range(p, host, *c) ? std::clamp(c->v, 0.0, p.r.v_max) : p.r.v_max;
  };
  const auto offer = [&](const Car* first, const Car* pace) {  // with the lane's pace
    return std::min(offer1(first), offer1(pace));
  };
  const int first_side = has_left ? -1 : 1;
  if (reason_of(p, host, leader, patient)) {
    const double v_lead = std::max(leader.v, 0.0);
    const double dv = gain_asked(p, patient);
    // a lane the leader changes from or to offers no more than the leader's speed
    const auto side_offer = [&](const Car* first, const Car* pace, int side) {
      const double o = offer(first, pace);
      return leader_side == side ? std::min(o, std::min(v_lead, p.r.v_max)) : o;
    };
    const bool gain_l = has_left && side_offer(left_first, left_pace, -1) - v_lead >= dv;
    const bool gain_r =
        p.d.keep_right == 0.0 && has_right && side_offer(right_first, right_pace, 1) - v_lead >= dv;
    if (gain_l && gain_r) return Side{no_room_side == -1 ? 1 : -1, false};
    if (gain_l) return Side{-1, false};
    if (gain_r) return Side{1, false};
    return Side{first_side, false};
  }
  const bool right_free = !(right_first && leader_holds_back(p, host, *right_first));
  if (p.d.keep_right != 0.0 && has_right && right_free) return Side{1, true};
  return Side{first_side, false};
}

struct Result {
  int alpha = 0;
  double hv_ax = 0, nv_ax = 0;
  int kind = 0;  // 1 nash, 2 security, 0 none
  double hv_cost = 0, nv_cost = 0;
  int row = -1, col = -1;
  bool reason = false, room = false;  // the lane-change rule's two conditions (free choice)
};

struct Game {
  int rows_alpha[2] = {0, 0};
  int cols = 1;
  bool row_ok[2 * kAx] = {};
  bool room[2 * kAx] = {};          // lane-change rows with room by the safe-gap rule (free choice)
  bool meets_leader[2 * kAx] = {};  // the row's prediction meets the origin-lane leader (overlap)
  bool fires_now = false;
  bool feas[2 * kAx][kAx] = {};
  double H[2 * kAx][kAx] = {}, N[2 * kAx][kAx] = {};
  Result res;
};

// Within a tie: alpha = 0, then smaller |a_x| (host), then lower cost.
inline bool better(int a1, double ax1, double c1, int a2, double ax2, double c2) {
  if ((a1 == 0) != (a2 == 0)) return a1 == 0;
  if (std::fabs(ax1) != std::fabs(ax2)) return std::fabs(ax1) < std::fabs(ax2);
  return c1 < c2;
}

inline Game solve(const P& p, const Situation& s) {
  Game g{};
  const bool nvp = s.nv.valid && s.alpha_side != 0;
  g.cols = nvp ? kAx : 1;
  const double hw = s.host.width / 2;
  Traj lead = constant_speed(p, s.leader), nlead = constant_speed(p, s.nv_leader);
  Traj nvt[kAx];
  Car hnow = s.host;
  hnow.v = std::clamp(hnow.v, 0.0, p.r.v_max);
  const bool free = !s.alpha_fixed;
  // The reason: the leader holds the host back and the target lane (its first car ahead, the NV's
  // leader, its pace; not a lane the leader is leaving) gains lc_reason_dv on it; or the keep-right
  // return.
  const double offer =
      s.leader.valid && s.alpha_side != 0 && s.leader_side == s.alpha_side
          ? std::min(lane_offer(p, hnow, s.nv_leader, s.lane_pace), std::clamp(s.leader.v, 0.0, p.r.v_max))
          : lane_offer(p, hnow, s.nv_leader, s.lane_pace);
  // With patience the leader's smaller deficit is a reason and the lane must gain that much.
  const bool gains = offer - std::max(s.leader.v, 0.0) >= gain_asked(p, s.patient);
  const bool reason =
      free && s.alpha_side != 0 && (s.return_right || (reason_of(p, hnow, s.leader, s.patient) && gains));
  // The leader enters the host's cost within its range only.
  const bool leader_counts = leader_in_range(p, hnow, s.leader);
  g.fires_now =
      nvp && fires(p, s.nv, s.host.x - s.nv.x, s.host.y - s.nv.y, ttc(p, s.host.x, hnow.v, s.nv.x, s.nv.v));
  // The safe-gap rule's NV holds its speed.
  const Traj nv_steady = nvp ? predict_straight(p, s.nv, 0.0) : Traj{};
  for (int c = 0; c < g.cols && nvp; ++c) nvt[c] = predict_straight(p, s.nv, ax_of(c));
  bool leader_met_below = false;  // a lane-change row of smaller a_x met the origin-lane leader
  for (int r = 0; r < 2 * kAx; ++r) {
    const int alpha = r < kAx ? 0 : s.alpha_side;
    const double a = ax_of(r % kAx);
    bool ok = (r < kAx || s.alpha_side != 0) && (!s.alpha_fixed || s.fixed_alpha == alpha);
    Traj ht{};
    // The host's yawed rectangle reaches (L/2)|psi| beyond its half width sideways (upper bound).
    auto reach = [&](int i) { return hw + s.host.length / 2 * std::fabs(ht.yaw[i]); };
    if (ok) {
      ht = predict_host(p, s.host, a, s.y_lane - p.r.lane_width * alpha,
                        alpha != 0 ? lat_hold(p, s.lc_elapsed) : 0,
                        speed_cap(p, hnow, s.leader, leader_counts, alpha, a));
      for (int i = 0; i < kN; ++i)
        if (ht.y[i] - reach(i) < p.r.right_road_edge || ht.y[i] + reach(i) > p.r.left_road_edge) ok = false;
    }
    // Overlap of the host's rectangle (at sample i, with its yaw) with another's, each enlarged by
    // the documented margins (the overlap exclusion extended to the leaders: origin-lane leader
    // always, the target-lane leader = the NV's leader in lane-change rows).
    // ox_before: the other's X at the previous sample (its X now before the first): a sign change
    // of the X distance between two samples both outside the window is an overlap too.
    auto overlap = [&](const Car& o, double ox_before, double ox, double oy, int i) {
      const double wx = (s.host.length + o.length) / 2 + p.d.overlap_margin_x;
      const double before = ox_before - (i > 0 ? ht.x[i - 1] : s.host.x), now = ox - ht.x[i];
      const bool passed = (before < 0) != (now < 0) && std::fabs(before) >= wx && std::fabs(now) >= wx;
      return (std::fabs(now) < wx || passed) &&
             std::fabs(oy - ht.y[i]) < reach(i) + o.width / 2 + p.d.overlap_margin_y;
    };
    // The safe-gap rule's samples: where the host's rectangle reaches past the lane line into the
    // target lane, and the last one (free-choice lane-change rows).
    const bool gap_rule = alpha != 0 && free;
    const double line = s.y_lane - p.r.lane_width / 2 * alpha;
    bool checked[kN] = {};
    bool meets_leader = false;
    // The pass bound (the rows above -pass_decel of a change in progress past a leader held back by
    // its own): behind that leader and within pass_clearance of its rectangle sideways, the host must
    // still be able to stop behind it.
    const bool pass_bound =
        alpha != 0 && s.alpha_fixed && s.leader_may_change && s.leader.valid && a > -p.d.pass_decel;
    if (ok)
      for (int i = 0; i < kN; ++i) {
        if (s.leader.valid && overlap(s.leader, i > 0 ? lead.x[i - 1] : s.leader.x, lead.x[i], lead.y[i], i))
          meets_leader = true;
        const double bumper = lead.x[i] - ht.x[i] - (s.host.length + s.leader.length) / 2;
        if (pass_bound && bumper >= 0 &&
            std::fabs(lead.y[i] - ht.y[i]) < reach(i) + s.leader.width / 2 + p.d.pass_clearance &&
            !stop_check(p, bumper, ht.v[i] - lead.v[i]))
          ok = false;
        if (alpha != 0 && s.nv_leader.valid &&
            overlap(s.nv_leader, i > 0 ? nlead.x[i - 1] : s.nv_leader.x, nlead.x[i], nlead.y[i], i))
          ok = false;
        const bool reaches = alpha < 0 ? ht.y[i] + reach(i) > line : ht.y[i] - reach(i) < line;
        checked[i] = gap_rule && (reaches || i == kN - 1);
        if (checked[i] && s.nv_leader.valid &&
            !gap_safe(p, ht.x[i], ht.v[i], s.host.length, nlead.x[i], nlead.v[i], s.nv_leader.length))
          ok = false;
      }
    g.meets_leader[r] = meets_leader;
    if (meets_leader) ok = false;
    // The time-gap rule: a lane-keeping row above -follow_decel, at the horizon's end with the leader
    // still ahead in the host's lane, keeps its time gap or opens towards it fast enough.
    if (ok && alpha == 0 && s.leader.valid && a > -p.d.follow_decel) {
      const int e = kN - 1;
      const double bumper = lead.x[e] - ht.x[e] - (s.host.length + s.leader.length) / 2;
      if (lead.x[e] > ht.x[e] &&
          std::fabs(lead.y[e] - ht.y[e]) < reach(e) + s.leader.width / 2 + p.d.overlap_margin_y &&
          !keeps_time_gap(p, bumper, ht.v[e], lead.v[e]))
        ok = false;
    }
    // No swerve past the leader: in a free choice, a lane-change row faster than one that meets the
    // origin-lane leader is out as well.
    if (gap_rule) {
      if (leader_met_below) ok = false;
      leader_met_below = leader_met_below || meets_leader;
    }
    g.row_ok[r] = ok;
    // A started change (alpha fixed != 0) is not re-decided by the trigger (the state machine aborts).
    const bool trigger_rule = !(s.alpha_fixed && s.fixed_alpha != 0);
    for (int c = 0; c < g.cols; ++c) {
      bool f = ok;
      if (ok && nvp) {
        for (int i = 0; i < kN; ++i) {
          const double dx = nvt[c].x[i] - ht.x[i], dy = nvt[c].y[i] - ht.y[i];
          if (overlap(s.nv, i > 0 ? nvt[c].x[i - 1] : s.nv.x, nvt[c].x[i], nvt[c].y[i], i)) f = false;
          if (alpha != 0 && trigger_rule &&
              fires(p, s.nv, -dx, -dy, ttc(p, ht.x[i], ht.v[i], nvt[c].x[i], nvt[c].v[i])))
            f = false;
        }
      }
      g.feas[r][c] = f;
      if (!ok) continue;
      if (gap_rule && nvp && ax_of(c) == 0.0) {  // the NV holding its speed: the safe-gap rule's column
        bool gap_ok = true;
        for (int i = 0; i < kN; ++i)
          if (checked[i] &&
              !gap_safe(p, ht.x[i], ht.v[i], s.host.length, nv_steady.x[i], nv_steady.v[i], s.nv.length))
            gap_ok = false;
        g.room[r] = f && gap_ok;
      }
      P ph = p;
      g.H[r][c] = cost(ph, s.host.kappa, alpha, a, ht, leader_counts ? &lead : nullptr,
                       (nvp && alpha != 0) ? &nvt[c] : nullptr);
      if (nvp) {
        const bool follows = alpha != 0 && s.host.x >= s.nv.x;
        const Traj* lv = follows ? &ht : (s.nv_leader.valid ? &nlead : nullptr);
        g.N[r][c] = cost(p, s.nv.kappa, 0, ax_of(c), nvt[c], lv, nullptr);
      }
    }
    if (gap_rule) {  // a lane-change row without room is out of the set
      if (!nvp) g.room[r] = ok;
      if (!g.room[r])
        for (int c = 0; c < g.cols; ++c) g.feas[r][c] = false;
    }
  }
  // The lane-change rule of a free choice: change exactly when the leader holds the host back and
  // some lane-change row has room with the trigger quiet now; the search then plays that alpha's
  // rows only.
  int r_lo = 0, r_hi = 2 * kAx;
  bool any_room = false;
  if (free && s.alpha_side != 0) {
    for (int r = kAx; r < 2 * kAx; ++r) any_room = any_room || g.room[r];
    any_room = any_room && !g.fires_now;
    const bool change = reason && any_room;
    r_lo = change ? kAx : 0;
    r_hi = change ? 2 * kAx : kAx;
  }
  // Nash search
  double colmin[kAx], rowmin[2 * kAx];
  for (int c = 0; c < g.cols; ++c) colmin[c] = 1e300;
  for (int r = r_lo; r < r_hi; ++r) {
    rowmin[r] = 1e300;
    for (int c = 0; c < g.cols; ++c)
      if (g.feas[r][c]) {
        colmin[c] = std::min(colmin[c], g.H[r][c]);
        rowmin[r] = std::min(rowmin[r], g.N[r][c]);
      }
  }
  auto alpha_of = [&](int r) { return r < kAx ? 0 : s.alpha_side; };
  const double tol = p.d.tie_tolerance;
  auto in_play = [&](int r) { return r >= r_lo && r < r_hi; };
  auto nash = [&](int r, int c) {
    return in_play(r) && g.feas[r][c] && g.H[r][c] <= colmin[c] + tol && g.N[r][c] <= rowmin[r] + tol;
  };
  double lowest = 1e300;
  for (int r = 0; r < 2 * kAx; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (nash(r, c)) lowest = std::min(lowest, g.H[r][c]);
  int br = -1, bc = -1;
  for (int r = 0; r < 2 * kAx; ++r)
    for (int c = 0; c < g.cols; ++c) {
      if (!nash(r, c) || g.H[r][c] > lowest + tol) continue;
      if (br < 0 ||
          better(alpha_of(r), ax_of(r % kAx), g.H[r][c], alpha_of(br), ax_of(br % kAx), g.H[br][bc]) ||
          (r == br && std::fabs(ax_of(c)) < std::fabs(ax_of(bc)))) {
        br = r;
        bc = c;
      }
    }
  int kind = 1;
  if (br < 0) {
    kind = 2;
    double worst[2 * kAx];
    bool usable[2 * kAx];
    double lw = 1e300;
    for (int pass = 0; pass < 2 && lw == 1e300; ++pass)
      for (int r = 0; r < 2 * kAx; ++r) {
        double w = -1e300;
        bool any = false, all = true;
        for (int c = 0; c < g.cols; ++c) {
          if (g.feas[r][c]) {
            w = std::max(w, g.H[r][c]);
            any = true;
          } else
            all = false;
        }
        usable[r] = in_play(r) && g.row_ok[r] && any && (pass == 1 || all);
        worst[r] = w;
        if (usable[r]) lw = std::min(lw, w);
      }
    for (int r = 0; r < 2 * kAx; ++r)
      if (usable[r] && worst[r] <= lw + tol &&
          (br < 0 || better(alpha_of(r), ax_of(r % kAx), worst[r], alpha_of(br), ax_of(br % kAx), worst[br])))
        br = r;
    if (br >= 0)
      for (int c = 0; c < g.cols; ++c)
        if (g.feas[br][c] && (bc < 0 || g.N[br][c] < g.N[br][bc] ||
                              (g.N[br][c] == g.N[br][bc] && std::fabs(ax_of(c)) < std::fabs(ax_of(bc)))))
          bc = c;
  }
  if (br < 0 || bc < 0) {
    g.res = Result{0, -4.0, 0.0, 0, 0, 0, -1, -1, reason, any_room};
    return g;
  }
  g.res = Result{alpha_of(br), ax_of(br % kAx), nvp ? ax_of(bc) : 0.0, kind, g.H[br][bc], g.N[br][bc], br, bc,
                 reason,       any_room};
  return g;
}

}  // namespace hlad::ref::decision
