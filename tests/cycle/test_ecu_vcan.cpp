// hlad-ecu as a process on real SocketCAN (vcan0, vcan1): lock-step on SIM_Sync, real time on its
// own 10 ms clock, clean exit on SIGTERM/SIGINT, a malformed SIM_Sync, the lock-step buffer's
// bound, a clear error for a missing interface and for one that goes down. Needs a kernel
// with vcan: run through tools/vcan/run-in-vcan.sh (not a CTest test: on a host without CAN it
// must not pass silently). The hlad-ecu binary is the one next to this test's executable.
#include "tests/cmocka_cxx.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/secoc/secoc.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/socketcan/socketcan.hpp"
#include "hlad/can_codec.hpp"
#include "tests/text_file.hpp"

using namespace hlad;

namespace {

std::string g_ecu_path;
// Per-run file for hlad-ecu's stderr (/tmp may be the host's, shared by parallel runs).
std::string err_file(const char* what) {
  return "/tmp/hlad_ecu_vcan_" + std::to_string(getpid()) + "_" + what + ".err";
}
const char* kIface = "vcan0";

uint64_t mono_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000U + static_cast<uint64_t>(ts.tv_nsec) / 1000U;
}

// The hlad-ecu a test started and has not reaped: the teardown kills it, so that a failed assertion
// does not leave it answering the next test's frames.
pid_t g_live_ecu = 0;

// Starts hlad-ecu with args; its stderr goes to err_path.
pid_t spawn(const std::vector<std::string>& args, const std::string& err_path) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(g_ecu_path.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  g_live_ecu = pid;
  return pid;
}

int wait_exit(pid_t pid, int timeout_ms) {
  for (int i = 0; i < timeout_ms / 10; ++i) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      g_live_ecu = 0;
      return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
    usleep(10000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  g_live_ecu = 0;
  return -1;
}

int kill_live_ecu(void**) {
  if (g_live_ecu > 0) (void)wait_exit(g_live_ecu, 0);
  return 0;
}

// Starts hlad-ecu and waits until it says it has opened its socket and set its filters (its first
// line on stderr) or exits: a fixed sleep is too short on a loaded single-vCPU guest.
pid_t start_ecu(const std::vector<std::string>& args, const std::string& err_path) {
  const pid_t pid = spawn(args, err_path);
  const std::string banner = "hlad-ecu: " + args[1] + ", model";
  for (int i = 0; i < 1000; ++i) {  // 10 s
    if (test::read_text(err_path).find(banner) != std::string::npos) break;
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
        info.si_pid == pid) {
      break;  // exited early (not reaped: wait_exit reports how)
    }
    usleep(10000);
  }
  return pid;
}

// A straight-driving vehicle at 12 m/s in the right lane, a neighbour in the left lane behind.
class Vehicle {
 public:
  // The actuators authenticate their status with the test key hlad-ecu is provisioned with.
  explicit Vehicle(hal::SocketCanPort& p) : port_(p) {
    cmac_.configure(secoc::testing::kTestKey);
    tx_.configure(secoc::TxParams{&cmac_, 0U, 10});
  }
  void send(uint32_t id, uint8_t (&d)[8], bool e2e) {
    hal::CanFrame f;
    f.id = id;
    f.dlc = 8;
    std::memcpy(f.data, d, 8);
    if (e2e) can::e2e_seal(id, f.data, 8);
    send(f);
  }
  void send(const hal::CanFrame& f) {
    for (int i = 0; i < 100 && port_.send(f) == hal::CanStatus::kFull; ++i) usleep(100);
  }
  // The two status frames of one cycle: FRESHNESS and MAC, then the CHECKSUM over them.
  void send_status(uint8_t (&steer)[8], uint8_t (&pt)[8]) {
    hal::CanFrame a, b;
    a.id = can::VehSteerStatus::kId;
    b.id = can::VehPowertrainStatus::kId;
    a.dlc = b.dlc = 8;
    std::memcpy(a.data, steer, 8);
    std::memcpy(b.data, pt, 8);
    tx_.protect2(&a, can::VehSteerStatus::kDataId, &b, can::VehPowertrainStatus::kDataId);
    can::e2e_seal(a.id, a.data, 8);
    can::e2e_seal(b.id, b.data, 8);
    send(a);
    send(b);
    tx_.end_cycle();
  }
  uint8_t next(int i) {
    const uint8_t c = c_[i];
    c_[i] = static_cast<uint8_t>((c + 1) & 0x0F);
    return c;
  }
  void publish(uint32_t k) {
    uint8_t d[8];
    const double x = -100.0 + 0.12 * k;
    can::VehEgoMotion em{};
    em.vx = Q16::from_double(12.0);
    em.counter = next(0);
    can::pack(em, d);
    send(em.kId, d, true);
    can::VehEgoPose ep{};
    ep.pos_x = Q16::from_double(x);
    ep.pos_y = Q16::from_double(-3.0);
    ep.counter = next(1);
    can::pack(ep, d);
    send(ep.kId, d, true);
    can::VehSteerStatus ss{};
    ss.steer_available = true;
    ss.counter = next(2);
    uint8_t ds[8];
    can::pack(ss, ds);
    can::VehPowertrainStatus ps{};
    ps.pt_available = true;
    ps.counter = next(3);
    can::pack(ps, d);
    send_status(ds, d);
    if (k % 10 == 0) {
      can::VehLaneInfo li{};
      li.lane_centre_y = Q16::from_double(-3.0);
      li.lane_width = Q16::from_double(4.0);
      li.lane_count = 2;
      li.speed_limit = Q16::from_double(16.67);
      li.counter = next(4);
      can::pack(li, d);
      send(li.kId, d, true);
    }
    if (k % 2 == 0) {
      can::VehLaneModel lm{};  // in the right lane's centre, straight
      lm.counter = next(14);
      can::pack(lm, d);
      send(lm.kId, d, true);
    }
    if (k % 2 == 0) {
      can::VehObjMotion0 m0{};
      m0.dx = Q16::from_double(-30.0);
      m0.dy = Q16::from_double(4.0);
      m0.vx = Q16::from_double(8.0);
      m0.track_id = 2;
      m0.valid = true;
      m0.counter = next(5);
      can::pack(m0, d);
      send(m0.kId, d, true);
      can::VehObjInfo0 i0{};
      i0.length = Q16::from_double(4.5);
      i0.width = Q16::from_double(1.8);
      i0.track_id = 2;
      i0.counter = next(6);
      can::pack(i0, d);
      send(i0.kId, d, true);
      empty<can::VehObjMotion1, can::VehObjInfo1>(7);
      empty<can::VehObjMotion2, can::VehObjInfo2>(9);
      empty<can::VehObjMotion3, can::VehObjInfo3>(11);
    }
  }
  template <typename M, typename I>
  void empty(int slot) {
    uint8_t d[8];
    M m{};
    m.counter = next(slot);
    can::pack(m, d);
    send(m.kId, d, true);
    I i{};
    i.counter = next(slot + 1);
    can::pack(i, d);
    send(i.kId, d, true);
  }
  void sync(uint32_t k) {
    uint8_t d[8];
    can::SimSync s{};
    s.cycle = k;
    can::pack(s, d);
    send(s.kId, d, false);
  }

 private:
  hal::SocketCanPort& port_;
  uint8_t c_[16] = {};
  secoc::Cmac cmac_;
  secoc::Transmitter tx_;
};

// Checks one ECU frame (checksum, counter +1 mod 16 per id); returns the slot 0..3 or -1: steering,
// acceleration, status, and the freshness sync frame that takes the status's place every 100 ms.
struct EcuFrames {
  int count[4] = {};
  int counter_errors = 0;
  int checksum_errors = 0;
  int last[4] = {-1, -1, -1, -1};
  can::EcuStatus status{};
  can::EcuAccelCmd accel{};
  int take(const hal::CanFrame& f) {
    int slot = -1;
    if (f.id == can::EcuSteeringCmd::kId) slot = 0;
    if (f.id == can::EcuAccelCmd::kId) slot = 1;
    if (f.id == can::EcuStatus::kId) slot = 2;
    if (f.id == can::EcuFreshnessSync::kId) slot = 3;
    if (slot < 0) return -1;
    if (!can::e2e_checksum_ok(f.id, f.data, f.dlc)) ++checksum_errors;
    const int c = f.data[6] >> 4;
    if (last[slot] >= 0 && c != ((last[slot] + 1) & 0x0F)) ++counter_errors;
    last[slot] = c;
    ++count[slot];
    if (slot == 2) can::unpack(f.data, f.dlc, &status);
    if (slot == 1) can::unpack(f.data, f.dlc, &accel);
    return slot;
  }
};

bool open_port(hal::SocketCanPort* p) {
  char err[200] = {};
  if (p->open(kIface, err, sizeof err) != hal::CanStatus::kOk) {
    print_error("%s\n", err);
    return false;
  }
  return true;
}

void test_ecu_vcan_lock_step_on_sim_sync(void**) {
  hal::SocketCanPort port;
  assert_true(open_port(&port));
  const pid_t pid = start_ecu({"--can", kIface, "--sync"}, err_file("sync"));
  Vehicle veh(port);
  EcuFrames ecu;
  std::vector<double> latency_us;
  const int kCycles = 300;
  for (int k = 0; k < kCycles; ++k) {
    veh.publish(static_cast<uint32_t>(k));
    veh.sync(static_cast<uint32_t>(k));
    const uint64_t t0 = mono_us();
    int got = 0;
    while (got < 3 && mono_us() - t0 < 2000000U) {  // the 3 frames of this cycle
      hal::CanFrame f;
      if (port.receive(&f) == hal::CanStatus::kOk) {
        if (ecu.take(f) >= 0) ++got;
        continue;
      }
      pollfd p{port.fd(), POLLIN, 0};
      poll(&p, 1, 50);
    }
    latency_us.push_back(static_cast<double>(mono_us() - t0));
    if (got != 3) printf("lock-step: cycle %d: %d of the 3 ECU frames within 2 s\n", k, got);
    assert_int_equal(got, 3);
  }
  kill(pid, SIGTERM);
  const int rc = wait_exit(pid, 3000);
  std::sort(latency_us.begin(), latency_us.end());
  printf(
      "lock-step: %d cycles, frames %d/%d/%d/%d, counter errors %d, checksum errors %d, mode %d, "
      "SIM_Sync -> 3rd ECU frame latency median %.0f us, max %.0f us; exit %d\n",
      kCycles, ecu.count[0], ecu.count[1], ecu.count[2], ecu.count[3], ecu.counter_errors,
      ecu.checksum_errors, ecu.status.mode, latency_us[latency_us.size() / 2], latency_us.back(), rc);
  printf("hlad-ecu stderr: %s", test::take_text(err_file("sync")).c_str());
  assert_int_equal(ecu.counter_errors, 0);
  assert_int_equal(ecu.checksum_errors, 0);
  assert_int_equal(ecu.status.mode, can::EcuStatus::kModeActive);
  assert_int_equal(rc, 0);  // clean exit on SIGTERM
}

void test_ecu_vcan_real_time_10ms(void**) {
  hal::SocketCanPort port;
  assert_true(open_port(&port));
  const pid_t pid = start_ecu({"--can", kIface}, err_file("rt"));
  while (true) {  // drop what the ECU sent before the vehicle talks
    hal::CanFrame f;
    if (port.receive(&f) != hal::CanStatus::kOk) break;
  }
  Vehicle veh(port);
  EcuFrames ecu;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const uint64_t t0 = mono_us();
  const int kCycles = 200;  // 2 s of vehicle frames at 10 ms
  for (int k = 0; k < kCycles; ++k) {
    veh.publish(static_cast<uint32_t>(k));
    next.tv_nsec += 10000000L;
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    hal::CanFrame f;
    while (port.receive(&f) == hal::CanStatus::kOk) ecu.take(f);
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const double secs = static_cast<double>(mono_us() - t0) * 1e-6;
  hal::CanFrame f;
  while (port.receive(&f) == hal::CanStatus::kOk) ecu.take(f);
  kill(pid, SIGINT);
  const int rc = wait_exit(pid, 3000);
  const double rate = (ecu.count[2] + ecu.count[3]) / secs;  // one status or sync frame a cycle
  printf(
      "real time: %.2f s, ECU frames %d/%d/%d/%d (%.1f status or sync frames/s), counter errors %d, "
      "checksum errors %d, mode %d; exit %d\n",
      secs, ecu.count[0], ecu.count[1], ecu.count[2], ecu.count[3], rate, ecu.counter_errors,
      ecu.checksum_errors, ecu.status.mode, rc);
  printf("hlad-ecu stderr: %s", test::take_text(err_file("rt")).c_str());
  // 100 Hz nominal; never faster (absolute deadlines, no catch-up burst). Under qemu/tcg one vCPU
  // runs the vehicle and the ECU, so overruns (counted by hlad-ecu, printed above) lower the rate.
  assert_true(rate > 50.0 && rate < 102.0);
  assert_int_equal(ecu.counter_errors, 0);
  assert_int_equal(ecu.checksum_errors, 0);
  assert_int_equal(ecu.status.mode, can::EcuStatus::kModeActive);
  assert_int_equal(rc, 0);  // clean exit on SIGINT
}

// Receives the ECU's frames for up to timeout_ms; returns how many there were.
int ecu_frames_within(hal::SocketCanPort& port, EcuFrames* ecu, int timeout_ms) {
  int got = 0;
  const uint64_t t0 = mono_us();
  while (mono_us() - t0 < static_cast<uint64_t>(timeout_ms) * 1000U) {
    hal::CanFrame f;
    if (port.receive(&f) == hal::CanStatus::kOk) {
      if (ecu->take(f) >= 0) ++got;
      continue;
    }
    pollfd p{port.fd(), POLLIN, 0};
    poll(&p, 1, 20);
  }
  return got;
}

// Lock-step: a SIM_Sync the codec refuses (DLC 4) runs no cycle; the next sound one runs one.
void test_ecu_vcan_malformed_sim_sync_runs_no_cycle(void**) {
  hal::SocketCanPort port;
  assert_true(open_port(&port));
  const pid_t pid = start_ecu({"--can", kIface, "--sync"}, err_file("badsync"));
  Vehicle veh(port);
  EcuFrames ecu;
  hal::CanFrame bad;
  bad.id = can::SimSync::kId;
  bad.dlc = 4;
  assert_true(port.send(bad) == hal::CanStatus::kOk);
  const int after_bad = ecu_frames_within(port, &ecu, 300);
  veh.sync(0);
  const int after_good = ecu_frames_within(port, &ecu, 1000);
  kill(pid, SIGTERM);
  const int rc = wait_exit(pid, 3000);
  const std::string err = test::take_text(err_file("badsync"));
  printf("malformed SIM_Sync: %d ECU frames, then %d after a sound one; exit %d; %s", after_bad, after_good,
         rc, err.c_str());
  assert_int_equal(after_bad, 0);
  assert_int_equal(after_good, 3);
  assert_true(err.find("stopped after 1 cycles") != std::string::npos);
  assert_int_equal(rc, 0);
}

// Lock-step: the frames before one SIM_Sync are kept up to the cycle buffer's 256; 300 lane-info
// frames and the SIM_Sync (301 frames, paced so the socket never overflows) leave 45 over.
void test_ecu_vcan_cycle_buffer_keeps_256_frames(void**) {
  hal::SocketCanPort port;
  assert_true(open_port(&port));
  const pid_t pid = start_ecu({"--can", kIface, "--sync"}, err_file("flood"));
  Vehicle veh(port);
  uint8_t d[8] = {};
  for (int i = 0; i < 300; ++i) {
    veh.send(can::VehLaneInfo::kId, d, true);  // accepted by the ECU's filters
    if (i % 25 == 24) usleep(20000);
  }
  veh.sync(0);
  EcuFrames ecu;
  const int got = ecu_frames_within(port, &ecu, 1000);
  kill(pid, SIGTERM);
  const int rc = wait_exit(pid, 3000);
  const std::string err = test::take_text(err_file("flood"));
  printf("cycle buffer: %d ECU frames; exit %d; %s", got, rc, err.c_str());
  assert_int_equal(got, 3);
  assert_true(err.find("rx_overflows 0 buffer_dropped 45;") != std::string::npos);
  assert_int_equal(rc, 0);
}

// The interface going down under a running lock-step ECU: receive fails, hlad-ecu says so and
// exits 1 (vcan1, brought up again afterwards).
void test_ecu_vcan_interface_down_exits_1(void**) {
  hal::SocketCanPort port;
  char e[200] = {};
  assert_true(port.open("vcan1", e, sizeof e) == hal::CanStatus::kOk);
  const pid_t pid = start_ecu({"--can", "vcan1", "--sync"}, err_file("down"));
  Vehicle veh(port);
  EcuFrames ecu;
  veh.sync(0);
  const int got = ecu_frames_within(port, &ecu, 1000);
  const int down = system("ip link set vcan1 down");
  const int rc = wait_exit(pid, 3000);
  const int up = system("ip link set vcan1 up");
  const std::string err = test::take_text(err_file("down"));
  printf("interface down: %d ECU frames before, ip link down %d / up %d, exit %d: %s", got, down, up, rc,
         err.c_str());
  assert_int_equal(got, 3);
  assert_int_equal(down, 0);
  assert_int_equal(rc, 1);
  assert_true(err.find("vcan1: receive failed") != std::string::npos);
  assert_int_equal(up, 0);
}

void test_ecu_vcan_missing_interface_exits_1_with_its_name(void**) {
  const pid_t pid = spawn({"--can", "vcan7"}, err_file("missing"));
  const int rc = wait_exit(pid, 3000);
  const std::string err = test::take_text(err_file("missing"));
  printf("missing interface: exit %d: %s", rc, err.c_str());
  assert_int_equal(rc, 1);
  assert_true(err.find("vcan7") != std::string::npos);
  assert_true(err.find("no such CAN interface") != std::string::npos);
}

}  // namespace

int main(int argc, char** argv) {
  char self[512] = {};
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = n > 0 ? std::string(self, static_cast<size_t>(n)) : std::string(argv[0]);
  dir = dir.substr(0, dir.rfind('/'));
  g_ecu_path = argc > 1 ? argv[1] : dir + "/hlad-ecu";
  signal(SIGPIPE, SIG_IGN);
  const struct CMUnitTest tests[] = {
      cmocka_unit_test_teardown(test_ecu_vcan_lock_step_on_sim_sync, kill_live_ecu),
      cmocka_unit_test_teardown(test_ecu_vcan_real_time_10ms, kill_live_ecu),
      cmocka_unit_test_teardown(test_ecu_vcan_malformed_sim_sync_runs_no_cycle, kill_live_ecu),
      cmocka_unit_test_teardown(test_ecu_vcan_cycle_buffer_keeps_256_frames, kill_live_ecu),
      cmocka_unit_test_teardown(test_ecu_vcan_interface_down_exits_1, kill_live_ecu),
      cmocka_unit_test_teardown(test_ecu_vcan_missing_interface_exits_1_with_its_name, kill_live_ecu),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
