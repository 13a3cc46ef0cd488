// The metrics can fail (docs/traffic.md, "Tests"): in SUMO (in this process, one simulation per
// child process) hlad's ECU drives the host on the empty default road while one scripted SUMO
// vehicle, moved from outside, either cuts in hard just ahead of it or is put on top of it. The
// cut-in must show as a drop of the TTC and the gap; the overlap as a collision in SUMO's own
// check and in the oriented rectangles. Short episodes: 3 s of warm-up, 12 s of driving.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "host_sim/experiments/traffic_episode.hpp"
#include "host_sim/experiments/traffic_metrics.hpp"
#include "host_sim/loop/ecu_link.hpp"
#include "host_sim/loop/run_files.hpp"
#include "host_sim/loop/simulation.hpp"
#include "host_sim/sumo/road.hpp"
#include "host_sim/sumo/sumo_library.hpp"
#include "host_sim/sumo/sumo_traffic.hpp"
#include "host_sim/sumo/sumo_world.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

constexpr double kDuration = 12.0;  // s
constexpr const char* kOther = "scripted";

// What the script does to the other vehicle at each SUMO step (episode time t, the host's pose).
using Script = std::function<void(SumoApi&, double t, const VehicleState& host)>;

// SumoWorld with the script run before each SUMO step.
class ScriptedWorld final : public World {
 public:
  ScriptedWorld(SumoWorld& world, SumoApi& api, Script script)
      : w_(world), api_(api), script_(std::move(script)) {}
  VehicleState host_start() const override { return w_.host_start(); }
  void advance(double t, double dt, const HostPose& host) override {
    const long i = std::lround(t / kPlant.dt);
    if (i % 100 == 0) script_(api_, t, host.state);
    w_.advance(t, dt, host);
  }
  const std::vector<WorldObject>& objects() const override { return w_.objects(); }
  bool take_over(uint8_t, const DriverCommand&) override { return false; }

 private:
  SumoWorld& w_;
  SumoApi& api_;
  Script script_;
};

// In a child process: hlad drives the host for kDuration with the script; metrics or an error.
bool run_scripted(const Script& script, TrafficMetrics* m, std::string* err) {
  std::unique_ptr<SumoApi> api = open_sumo(SumoLink::kInProcess, err);
  if (api == nullptr) return false;
  const std::string tmp = HLAD_TEST_TMP;
  make_dirs(tmp);
  const std::string routes = tmp + "/empty.rou.xml";
  write_text(routes, "<routes/>\n");
  EpisodeOptions o;
  o.net = std::string(HLAD_TRAFFIC_DATA) + "/road.net.xml";
  o.host_add = std::string(HLAD_TRAFFIC_DEMAND) + "/host.add.xml";
  o.routes = routes;
  o.warmup_s = 3.0;
  o.duration_s = kDuration;
  TrafficSetup setup;
  setup.sumo_args = sumo_args(o);
  setup.warmup_s = o.warmup_s;
  SumoTraffic traffic(*api);
  if (!traffic.start(setup, err)) return false;
  // The other vehicle enters 60 m ahead in the left lane and is moved by the script only.
  api->add_vehicle(kOther, road::kRoute, road::kHostType, "1", "360", "max");
  SumoWorld world(traffic, static_cast<size_t>(kDuration * 100));
  bool released = false;
  ScriptedWorld scripted(world, *api, [&](SumoApi& a, double t, const VehicleState& h) {
    if (!released && a.present(kOther)) a.release_control(kOther), released = true;
    if (released) script(a, t, h);
  });
  RunOptions ro;
  ro.id.model = "HLM-A";
  ro.duration_s = kDuration;
  ro.world = &scripted;
  std::unique_ptr<EcuLink> link = make_embedded_link();
  const RunResult r = run_scenario(ro, *link);
  if (!r.error.empty() || !world.error().empty()) {
    *err = r.error + world.error();
    return false;
  }
  *m = traffic_metrics(traffic.trace());
  api->close();
  return true;
}

// Runs `body` in a child process (a fresh SUMO) and expects it to exit 0.
void in_child(const std::function<bool()>& body) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    const bool ok = body();
    std::fflush(nullptr);
    _exit(ok ? 0 : 1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  assert_true(WIFEXITED(status));
  assert_int_equal(WEXITSTATUS(status), 0);
}

// A front bumper at (x, y) heading east, in SUMO's terms.
void place(SumoApi& a, double front_x, double y, double speed) {
  a.move(kOther, front_x, y, 90.0, speed);
}

// The other vehicle enters 40 m (bumper) ahead in the left lane at 12 m/s, slower than the host;
// at t = 4 s, about 20 m ahead, it slides into the host's lane within 1 s braking at 4 m/s^2 to
// 6 m/s: the host closes fast.
void test_hard_cut_in_drops_ttc_and_gap(void** /*state*/) {
  in_child([] {
    double x = -1.0, v = 12.0;
    const Script cut_in = [&](SumoApi& a, double t, const VehicleState& h) {
      if (x < 0.0) x = h.x + 2.25 + 40.0 + 4.5;  // its front bumper: its length ahead of its rear
      double y = 1.0;
      if (t >= 4.0) {
        y = 1.0 - 4.0 * std::min(1.0, (t - 4.0) / 1.0);
        v = std::max(6.0, v - 0.4);
      }
      x += v * 0.1;
      place(a, x, y, v);
    };
    TrafficMetrics m;
    std::string err;
    if (!run_scripted(cut_in, &m, &err)) {
      std::printf("FAIL: %s\n", err.c_str());
      return false;
    }
    std::printf(
        "hard cut-in: min TTC %.2f s at %.1f s (%s), TTC < 1.5 s for %.1f s, min gap %.2f m, collisions %d\n",
        m.min_ttc_s.value_or(-1.0), m.min_ttc_t, m.min_ttc_with.c_str(), m.ttc_below_s, m.min_gap_m,
        m.collisions);
    return m.min_ttc_s && *m.min_ttc_s < kTtcLow && m.min_ttc_t >= 4.0 && m.min_ttc_with == kOther &&
           m.ttc_below_s > 0.0 && m.min_gap_m < 8.0;
  });
}

// From t = 4 s the other vehicle is put exactly where the host is: a collision for both checks.
void test_forced_overlap_is_a_collision(void** /*state*/) {
  in_child([] {
    const Script overlap = [](SumoApi& a, double t, const VehicleState& h) {
      if (t < 4.0) {
        place(a, h.x + 40.0, 1.0, h.vx);
      } else {
        place(a, h.x + 2.25, h.y, h.vx);
      }
    };
    TrafficMetrics m;
    std::string err;
    if (!run_scripted(overlap, &m, &err)) {
      std::printf("FAIL: %s\n", err.c_str());
      return false;
    }
    std::printf("forced overlap: collisions %d (SUMO %d, rectangles %d), min gap %.2f m\n", m.collisions,
                m.sumo_collisions, m.rect_collisions, m.min_gap_m);
    return m.collisions >= 1 && m.sumo_collisions >= 1 && m.rect_collisions >= 1 && m.min_gap_m == 0.0;
  });
}

// The same script without the cut-in: the metrics stay quiet (the test above can fail).
void test_no_cut_in_stays_quiet(void** /*state*/) {
  in_child([] {
    const Script follow = [](SumoApi& a, double /*t*/, const VehicleState& h) {
      place(a, h.x + 2.25 + 29.5, 1.0, h.vx);
    };
    TrafficMetrics m;
    std::string err;
    if (!run_scripted(follow, &m, &err)) {
      std::printf("FAIL: %s\n", err.c_str());
      return false;
    }
    std::printf("no cut-in: min TTC %s, min gap %.2f m, collisions %d\n",
                m.min_ttc_s ? std::to_string(*m.min_ttc_s).c_str() : "none", m.min_gap_m, m.collisions);
    return (!m.min_ttc_s || *m.min_ttc_s > 5.0) && m.collisions == 0 && m.min_gap_m > 2.0;
  });
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_hard_cut_in_drops_ttc_and_gap),
      cmocka_unit_test(test_forced_overlap_is_a_collision),
      cmocka_unit_test(test_no_cut_in_stays_quiet),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
