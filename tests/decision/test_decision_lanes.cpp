// The decision on a road of N lanes (docs/model.md, "Decision rules", "Road geometry"): the side
// chosen before the game (left to pass, right where the left gains nothing or has no room, the
// keep-right return), the road's edges from the lane camera's count (no change off the road), a
// count that shrinks under a change in progress, and choose_side against the double reference's
// own evaluation of the rule. The lanes are [road]'s: lane k's centre at -3 + 4 k.
#include "tests/cmocka_cxx.hpp"

#include <cmath>
#include <cstdio>
#include <initializer_list>

#include "firmware/decision/decision.hpp"
#include "tests/decision/scene_builders.hpp"
#include "tests/reference/decision_reference.hpp"

namespace d = hlad::decision;
namespace rd = hlad::ref::decision;
using hlad::Meters;
using hlad::MetersPerSecond;
using hlad::Q16;
using hlad::Radians;

namespace {

using hlad::decision::test::car;

const d::Params kA = d::make_params(hlad::params::kHlmA);
const d::Params kB = d::make_params(hlad::params::kHlmB);

double centre(int lane) {
  return hlad::params::kRoad.right_lane_centre + lane * hlad::params::kRoad.lane_width;
}

d::Params keep_right(d::Params p) {
  p.keep_right = true;
  return p;
}

// A Decider on `lanes` lanes, the host at (x, y) and speed v, the cars given; n cycles.
struct Drive {
  d::Decider dec;
  d::Inputs in{};
  explicit Drive(const d::Params& p, int lanes) {
    dec.configure(p);
    in.ego_kappa = Q16::from_double(0.5);
    in.lanes = hlad::road::with_count(p.lanes, lanes);
  }
  void host(double x, double y, double v) {
    in.ego = hlad::vehicle::State{MetersPerSecond::from_double(v), Radians::zero(), Meters::from_double(x),
                                  Meters::from_double(y)};
  }
  void cars(std::initializer_list<d::VehicleObs> list) {
    for (auto& o : in.objects) o = d::VehicleObs{};
    int i = 0;
    for (const auto& c : list) in.objects[i++] = c;
  }
  d::Outputs run(int n) {
    d::Outputs o{};
    for (int i = 0; i < n; ++i) o = dec.step(in);
    return o;
  }
};

// ---- the side, both models ----

// The middle lane of three, a slow leader 20.5 m ahead (bumper gap): both neighbour lanes free,
// the pass is on the left (lane 2); the left lane's own slow leader (no gain): on the right.
static void test_middle_lane_passes_left_else_right(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    Drive dr(*p, 3);
    dr.host(-100, centre(1), 12);
    dr.cars({car(-75, centre(1), 5)});
    d::Outputs o = dr.run(10);
    assert_int_equal(o.lc_state, 1);
    assert_int_equal(o.alpha, -1);
    HLAD_ASSERT_NEAR(o.y_target.to_double(), centre(2), 1e-9);

    Drive dr2(*p, 3);
    dr2.host(-100, centre(1), 12);
    dr2.cars({car(-75, centre(1), 5), car(-70, centre(2), 5)});
    o = dr2.run(10);
    assert_int_equal(o.lc_state, 1);
    assert_int_equal(o.alpha, 1);
    HLAD_ASSERT_NEAR(o.y_target.to_double(), centre(0), 1e-9);

    // keep_right: no pass on the right, whatever the right lane offers.
    Drive dr3(keep_right(*p), 3);
    dr3.host(-100, centre(1), 12);
    dr3.cars({car(-75, centre(1), 5), car(-70, centre(2), 5)});
    for (int i = 0; i < 30; ++i) {
      o = dr3.run(1);
      assert_true(o.alpha != 1);
    }
  }
}

// The left lane gains but has no room (a neighbour alongside: the trigger fires there): the right
// lane, which gains too, is played next and the host changes right.
static void test_no_room_on_the_left_tries_the_right(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    Drive dr(*p, 3);
    dr.host(-100, centre(1), 12);
    dr.cars({car(-75, centre(1), 5), car(-101, centre(2), 12, 0.8)});
    const d::Outputs o = dr.run(3 * d::kCyclesPerSolve);
    assert_int_equal(o.lc_state, 1);
    assert_int_equal(o.alpha, 1);
    HLAD_ASSERT_NEAR(o.y_target.to_double(), centre(0), 1e-9);
  }
}

// The road's edges from the lane count: in lane 1 of two lanes (the leftmost) a free lane to the
// left is not on the road, the pass goes right; the camera counting three lanes opens the left.
static void test_the_lane_count_sets_the_road_edges(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    for (int lanes = 2; lanes <= 3; ++lanes) {
      Drive dr(*p, lanes);
      dr.host(-100, centre(1), 12);
      dr.cars({car(-75, centre(1), 5)});
      const d::Outputs o = dr.run(10);
      assert_int_equal(o.lc_state, 1);
      assert_int_equal(o.alpha, lanes == 2 ? 1 : -1);
    }
  }
}

// The game itself never takes a row off the road: the host in the leftmost lane asked to play the
// left side keeps its lane behind the slow leader; one lane more and it changes.
static void test_game_never_chooses_an_off_road_change(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    for (int lanes = 3; lanes <= 4; ++lanes) {
      d::GameSolver g;
      g.configure(*p);
      g.set_lanes(hlad::road::with_count(p->lanes, lanes));
      d::Situation s{};
      s.host = car(0, centre(2), 12);
      s.leader = car(25, centre(2), 5);
      s.y_lane = Meters::from_double(centre(2));
      s.alpha_side = -1;
      const d::GameResult& r = g.solve(s);
      assert_true(r.reason);
      assert_int_equal(r.alpha, lanes == 3 ? 0 : -1);
    }
  }
}

// The lanes of the bus's width (road::from_camera; lane 0's centre stays at -3): with 3.0 and 3.75 m
// lanes the pass from the middle of three targets -3 + 2 w, and from the leftmost lane (-3 + 2 w)
// it goes right to -3 + w: the left lane of [road]'s 4 m geometry would still be on the road there
// (its left edge at 7 m), the bus's left edge (-3 + 2.5 w) is not. The game's rows in the leftmost
// lane asked to play the left side equal the double reference's on the same lanes: all off the road.
static void test_the_lanes_follow_the_bus_width(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    for (const double w : {3.0, 3.75}) {
      const hlad::road::Lanes lanes = hlad::road::from_camera(p->lanes, 3, Meters::from_double(w));
      const auto at = [&](int lane) { return -3.0 + lane * w; };
      Drive dr(*p, 3);
      dr.in.lanes = lanes;
      dr.host(-100, at(1), 12);
      dr.cars({car(-75, at(1), 5)});
      d::Outputs o = dr.run(10);
      assert_int_equal(o.lc_state, 1);
      assert_int_equal(o.alpha, -1);
      HLAD_ASSERT_NEAR(o.y_target.to_double(), at(2), 1e-9);

      Drive left(*p, 3);
      left.in.lanes = lanes;
      left.host(-100, at(2), 12);
      left.cars({car(-75, at(2), 5)});
      o = left.run(10);
      assert_int_equal(o.lc_state, 1);
      assert_int_equal(o.alpha, 1);
      HLAD_ASSERT_NEAR(o.y_target.to_double(), at(1), 1e-9);

      d::GameSolver g;
      g.configure(*p);
      g.set_lanes(lanes);
      d::Situation s{};
      s.host = car(0, at(2), 12);
      s.leader = car(25, at(2), 5);
      s.y_lane = Meters::from_double(at(2));
      s.alpha_side = -1;
      const d::GameResult& r = g.solve(s);
      assert_int_equal(r.alpha, 0);
      rd::P rp{p == &kA ? hlad::params::kHlmA : hlad::params::kHlmB};
      rp.r.lane_width = w;
      rp.r.right_road_edge = -3.0 - w / 2;
      rp.r.left_road_edge = rp.r.right_road_edge + 3 * w;
      rd::Situation rs{};
      rs.host = rd::Car{true, 0, at(2), 12, 0, 0.5, 4.5, 1.8};
      rs.leader = rd::Car{true, 25, at(2), 5, 0, 0.5, 4.5, 1.8};
      rs.y_lane = at(2);
      rs.alpha_side = -1;
      const rd::Game rg = rd::solve(rp, rs);
      for (int k = 0; k < 2 * d::kRowsPerAlpha; ++k) assert_int_equal(g.row_in_set(k), rg.row_ok[k]);
      for (int k = d::kRowsPerAlpha; k < 2 * d::kRowsPerAlpha; ++k) assert_false(rg.row_ok[k]);
    }
  }
}

// Eight lanes (the DBC's LANE_COUNT): in the leftmost lane (index 7) no change to the left is ever
// chosen, in the rightmost (index 0) none to the right, whatever the leader's gap and speed; in
// between both sides are open (lane 3: a slow leader, the left lane free -> left).
static void test_eight_lanes_no_change_beyond_the_outer_lanes(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    int changes[2] = {0, 0};
    for (const int lane : {0, 7}) {
      for (const double gap : {12.0, 20.0, 30.0, 45.0, 70.0}) {
        for (const double v_lead : {0.0, 4.0, 8.0, 11.0}) {
          Drive dr(*p, 8);
          dr.host(-100, centre(lane), 12);
          dr.cars({car(-100 + gap + 4.5, centre(lane), v_lead)});
          for (int i = 0; i < 3 * d::kCyclesPerSolve; ++i) {
            const d::Outputs o = dr.run(1);
            if (lane == 7) assert_true(o.alpha != -1);
            if (lane == 0) assert_true(o.alpha != 1);
            if (o.alpha != 0) ++changes[lane == 7 ? 1 : 0];
            assert_true(o.y_target.to_double() >= centre(0) - 1e-9 &&
                        o.y_target.to_double() <= centre(7) + 1e-9);
          }
        }
      }
    }
    assert_true(changes[0] > 0 && changes[1] > 0);  // both outer lanes do change, inwards
    Drive mid(*p, 8);
    mid.host(-100, centre(3), 12);
    mid.cars({car(-75, centre(3), 5)});
    const d::Outputs o = mid.run(10);
    assert_int_equal(o.alpha, -1);
    HLAD_ASSERT_NEAR(o.y_target.to_double(), centre(4), 1e-9);
  }
}

// A lane count that drops under a change to the lane that disappears: the change goes back.
static void test_a_lane_gone_under_a_change_aborts_it(void**) {
  Drive dr(kA, 3);
  dr.host(-100, centre(1), 12);
  dr.cars({car(-75, centre(1), 5)});
  d::Outputs o = dr.run(10);
  assert_int_equal(o.alpha, -1);
  dr.host(-95, centre(1) + 0.5, 12);
  dr.in.lanes = hlad::road::with_count(kA.lanes, 2);
  o = dr.run(d::kCyclesPerSolve);
  assert_int_equal(o.lc_state, 2);
  HLAD_ASSERT_NEAR(o.y_target.to_double(), centre(1), 1e-9);
}

// At 36 m/s a closing of 18 m per 0.5 s sample steps over the 13 m overlap window: a stopped car
// 25 m ahead (centres) lies between two samples of every lane-keeping row (hand-derived: at +2
// m/s^2 the host is at 18.25 / 37 m after 0.5 / 1 s, dx +6.75 / -12 m; at -4 m/s^2 17.5 / 34 m, dx
// +7.5 / -9 m; the window 6.5 m). Every row meets it: nothing feasible, the strongest braking,
// in the firmware and in the double reference.
static void test_a_stopped_car_is_not_stepped_over_at_36_m_s(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    d::GameSolver g;
    g.configure(*p);
    g.set_speed_limit(MetersPerSecond::from_double(36.0));
    d::Situation s{};
    s.host = car(0, centre(0), 36);
    s.leader = car(25, centre(0), 0);
    s.y_lane = Meters::from_double(centre(0));
    s.alpha_side = 0;
    const d::GameResult& r = g.solve(s);
    assert_int_equal(static_cast<int>(r.kind), static_cast<int>(d::SolutionKind::kNone));
    HLAD_ASSERT_NEAR(r.hv_ax.to_double(), -4.0, 1e-9);

    rd::P rp{p == &kA ? hlad::params::kHlmA : hlad::params::kHlmB};
    rp.r.v_max = 36.0;
    rd::Situation rs;
    rs.host.valid = true;
    rs.host.y = centre(0);
    rs.host.v = 36;
    rs.host.kappa = 0.5;
    rs.leader = rs.host;
    rs.leader.x = 25;
    rs.leader.v = 0;
    rs.y_lane = centre(0);
    const rd::Game rg = rd::solve(rp, rs);
    assert_int_equal(rg.res.kind, 0);
    for (int k = 0; k < rd::kAx; ++k) assert_true(rg.meets_leader[k]);
  }
}

// The bus's speed limit is the decision's from the next solve's start: the host at 25 m/s on a free
// road accelerates under a 30 m/s limit (the efficiency term, Eq. 36, pulls to it) and stops
// accelerating under 20 m/s within two decision periods of the change (the solve in flight, then
// one with the new limit).
static void test_the_speed_limit_on_the_bus_is_the_decisions(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    Drive dr(*p, 2);
    dr.host(0, centre(0), 25);
    dr.cars({});
    dr.in.speed_limit = MetersPerSecond::from_double(30.0);
    d::Outputs o = dr.run(25);
    assert_true(o.a_x > hlad::MetersPerSecond2::zero());
    dr.in.speed_limit = MetersPerSecond::from_double(20.0);
    int cycles = 0;
    for (; cycles < 2 * d::kCyclesPerSolve && o.a_x > hlad::MetersPerSecond2::zero(); ++cycles) o = dr.run(1);
    std::printf("limit 30 -> 20 m/s at 25 m/s: a_x %.1f m/s^2 after %d cycles\n", o.a_x.to_double(), cycles);
    assert_true(o.a_x <= hlad::MetersPerSecond2::zero());
    assert_true(cycles <= 2 * d::kCyclesPerSolve);
  }
}

// ---- the keep-right return ----

// In the leftmost of three lanes with nothing ahead: with keep_right the host returns right when
// the right lane has room; without it, it stays.
static void test_keep_right_returns_when_the_right_lane_has_room(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    Drive on(keep_right(*p), 3);
    on.host(0, centre(2), 16);
    on.cars({});
    d::Outputs o = on.run(10);
    assert_int_equal(o.lc_state, 1);
    assert_int_equal(o.alpha, 1);
    HLAD_ASSERT_NEAR(o.y_target.to_double(), centre(1), 1e-9);

    Drive off(*p, 3);
    off.host(0, centre(2), 16);
    off.cars({});
    o = off.run(30);
    assert_int_equal(o.lc_state, 0);
  }
}

// Hand-derived (safe-gap rule, b = 4 m/s^2, t_r = 1 s, gap_min 2 m): the host at 16 m/s; a truck
// just passed, its centre 12 m behind in the right lane at 10 m/s, needs max(2, 10 + 12.5 - 32) =
// 2 m and has 7.5 m: room, the return. A car there at 20 m/s needs 20 + 50 - 32 = 38 m: no room.
// A truck 40 m ahead in the right lane at 10 m/s would hold the host back (within (16.67 - 10) 8 +
// 10 * 4 = 93 m): no return. On two lanes the same rule returns from the left lane.
static void test_keep_right_waits_for_room_and_a_lane_that_does_not_hold_back(void**) {
  for (const d::Params* p : {&kA, &kB}) {
    const d::Params kr = keep_right(*p);
    struct Case {
      d::VehicleObs right_car;
      int alpha;
    };
    const Case cases[] = {
        {car(-12, centre(1), 10), 1}, {car(-12, centre(1), 20), 0}, {car(40, centre(1), 10), 0}};
    for (const Case& c : cases) {
      Drive dr(kr, 3);
      dr.host(0, centre(2), 16);
      dr.cars({c.right_car});
      const d::Outputs o = dr.run(3 * d::kCyclesPerSolve);
      assert_int_equal(o.alpha, c.alpha);
      assert_int_equal(o.lc_state, c.alpha != 0 ? 1 : 0);
    }
    Drive two(kr, 2);
    two.host(0, centre(1), 16);
    two.cars({car(-12, centre(0), 10)});
    const d::Outputs o = two.run(10);
    assert_int_equal(o.alpha, 1);
  }
}

// ---- choose_side against the reference's own evaluation of the rule ----
// Grid: the host's lane and the lane count, the leader and the first car ahead in each neighbour
// lane (none, or one of the speeds and gaps), a car beyond the left lane's first one (its pace when
// within the reason's range), keep_right, the side that found no room and the patience flag. The
// values keep off the reason's boundaries (the nearest range edge 0.5 m, the nearest dv 0.23 m/s).
static void test_choose_side_agrees_with_the_reference(void**) {
  const double speeds[] = {-1, 3, 8.5, 13.2, 15.9};  // -1: no car
  const double gaps[] = {10.3, 37.7, 81.1, 160.9};   // bumper gaps ahead
  const double paces[] = {-1, 3, 13.2, 15.9};        // the car beyond the left lane's first one
  constexpr double kPaceBehind = 35.3;               // its distance beyond that first car
  long scenes = 0, left = 0, right = 0, returns = 0, paced = 0;
  for (int kr = 0; kr < 4; ++kr) {
    const bool patient = kr >= 2;
    d::Params p = kA;
    p.keep_right = kr % 2 != 0;
    rd::P rp{hlad::params::kHlmA};
    rp.d.keep_right = kr % 2;
    for (int lanes = 1; lanes <= 4; ++lanes) {
      p.lanes = hlad::road::with_count(kA.lanes, lanes);
      rp.r.left_road_edge = rp.r.right_road_edge + lanes * rp.r.lane_width;  // the same road for both
      for (int lane = 0; lane < lanes; ++lane) {
        for (double vl : speeds) {
          for (double gl : gaps) {
            for (double va : speeds) {
              for (double ga : gaps) {
                for (double vb : speeds) {
                  for (double vp : paces) {
                    for (int nr = -1; nr <= 1; ++nr) {
                      const double gb = ga < 50 ? 81.1 : 10.3;
                      d::VehicleObs objects[d::kMaxObjects] = {};
                      rd::Car cars[4];
                      // the fourth car: beyond the left lane's first car, its pace when within range
                      const double xs[4] = {gl + 4.5, ga + 4.5, gb + 4.5, ga + 4.5 + kPaceBehind};
                      const double ys[4] = {centre(lane), centre(lane + 1), centre(lane - 1),
                                            centre(lane + 1)};
                      const double vs[4] = {vl, va, vb, va < 0 ? -1 : vp};
                      for (int i = 0; i < 4; ++i) {
                        if (vs[i] < 0) continue;
                        objects[i] = car(xs[i], ys[i], vs[i]);
                        cars[i].valid = true;
                        cars[i].x = xs[i];
                        cars[i].y = ys[i];
                        cars[i].v = vs[i];
                      }
                      const d::VehicleObs host = car(0, centre(lane), 12);
                      const hlad::vehicle::State ego{host.v_x, host.yaw, host.x, host.y};
                      const d::Scene sc = d::interpret_scene(p, ego, lane, objects);
                      const d::SideChoice fw =
                          d::choose_side(p, host, lane, sc, objects, static_cast<int8_t>(nr), 0, patient);

                      rd::Car rhost;
                      rhost.valid = true;
                      rhost.y = centre(lane);
                      rhost.v = 12;
                      const rd::Roles rl = rd::target_lane_roles(rp, rhost, cars, 4, centre(lane + 1));
                      const rd::Roles rr = rd::target_lane_roles(rp, rhost, cars, 4, centre(lane - 1));
                      const rd::Car* lf = rl.nv_leader >= 0 ? &cars[rl.nv_leader] : nullptr;
                      const rd::Car* rf = rr.nv_leader >= 0 ? &cars[rr.nv_leader] : nullptr;
                      const rd::Car* lp = rl.pace >= 0 ? &cars[rl.pace] : nullptr;
                      const rd::Car* rpace = rr.pace >= 0 ? &cars[rr.pace] : nullptr;
                      paced += lp != nullptr && lane + 1 < lanes;
                      const rd::Side ref =
                          rd::choose_side(rp, lanes, lane, rhost, cars[0], lane + 1 < lanes ? lf : nullptr,
                                          lane >= 1 ? rf : nullptr, nr, lane + 1 < lanes ? lp : nullptr,
                                          lane >= 1 ? rpace : nullptr, 0, patient);
                      ++scenes;
                      if (fw.side != ref.side || fw.return_right != ref.return_right) {
                        std::printf(
                            "lanes %d lane %d leader %.1f@%.1f left %.1f@%.1f right %.1f@%.1f kr %d nr %d: "
                            "firmware %d/%d reference %d/%d\n",
                            lanes, lane, vl, gl, va, ga, vb, gb, kr % 2, nr, fw.side, fw.return_right,
                            ref.side, ref.return_right);
                        fail();
                      }
                      left += ref.side < 0;
                      right += ref.side > 0;
                      returns += ref.return_right;
                    }
                  }
                }
              }
            }
          }
        }
      }
    }
  }
  std::printf(
      "choose_side: %ld scenes, %ld left, %ld right (%ld keep-right returns, %ld with a left-lane "
      "pace), all agree\n",
      scenes, left, right, returns, paced);
  assert_true(left > 0 && right > returns && returns > 0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_middle_lane_passes_left_else_right),
      cmocka_unit_test(test_no_room_on_the_left_tries_the_right),
      cmocka_unit_test(test_the_lane_count_sets_the_road_edges),
      cmocka_unit_test(test_game_never_chooses_an_off_road_change),
      cmocka_unit_test(test_the_lanes_follow_the_bus_width),
      cmocka_unit_test(test_eight_lanes_no_change_beyond_the_outer_lanes),
      cmocka_unit_test(test_a_lane_gone_under_a_change_aborts_it),
      cmocka_unit_test(test_a_stopped_car_is_not_stepped_over_at_36_m_s),
      cmocka_unit_test(test_the_speed_limit_on_the_bus_is_the_decisions),
      cmocka_unit_test(test_keep_right_returns_when_the_right_lane_has_room),
      cmocka_unit_test(test_keep_right_waits_for_room_and_a_lane_that_does_not_hold_back),
      cmocka_unit_test(test_choose_side_agrees_with_the_reference),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
