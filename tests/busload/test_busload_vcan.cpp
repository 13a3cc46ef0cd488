// Bus load on real SocketCAN (vcan0; run through tools/vcan/run-in-vcan.sh, `make vcan-test`):
//  1. the kernel's receive-queue drops of a socket that cannot keep up are counted (SO_RXQ_OVFL ->
//     CanCounters::rx_overflows): received + overflows = sent, exactly;
//  2. the ECU's acceptance filters under a full-rate flood (4,000 frames/s of unrelated traffic):
//     every relevant frame arrives, no unrelated one;
//  3. hlad-ecu (real time, its own 10 ms clock) under that flood keeps commanding every cycle and
//     stays active; its cycle period (status frame gaps), overruns and rx_overflows are printed
//     (timing figures are not asserted: under qemu/tcg one vCPU runs everything).
#include "tests/cmocka_cxx.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "firmware/cycle/ecu.hpp"
#include "hal/socketcan/socketcan.hpp"
#include "hlad/can_codec.hpp"
#include "tests/busload/vehicle_frames.hpp"
#include "tests/text_file.hpp"

using namespace hlad;

namespace {

const char* kIface = "vcan0";
std::string g_ecu_path;

uint64_t mono_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000U + static_cast<uint64_t>(ts.tv_nsec) / 1000U;
}

bool open_port(hal::SocketCanPort* p) {
  char err[200] = {};
  if (p->open(kIface, err, sizeof err) != hal::CanStatus::kOk) {
    print_error("%s\n", err);
    return false;
  }
  return true;
}

void send_retry(hal::SocketCanPort& p, const hal::CanFrame& f) {
  for (int i = 0; i < 1000 && p.send(f) == hal::CanStatus::kFull; ++i) usleep(50);
}

void next_tick(timespec* t) {
  t->tv_nsec += 10000000L;
  if (t->tv_nsec >= 1000000000L) {
    t->tv_nsec -= 1000000000L;
    ++t->tv_sec;
  }
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, t, nullptr);
}

void test_socketcan_queue_drops_are_counted_exactly(void**) {
  hal::SocketCanPort rx, tx;
  assert_true(open_port(&rx));
  assert_true(open_port(&tx));
  const int small = 4096;  // the kernel doubles it; a few dozen frames fit
  assert_int_equal(setsockopt(rx.fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small), 0);
  const int kBurst = 4000;
  for (int i = 0; i < kBurst; ++i) send_retry(tx, test::flood_frame(static_cast<uint32_t>(i)));
  int received = 0;
  hal::CanFrame f;
  while (rx.receive(&f) == hal::CanStatus::kOk) ++received;
  // The kernel reports the drop count with the next frame queued after the drops.
  send_retry(tx, test::flood_frame(0));
  usleep(20000);
  while (rx.receive(&f) == hal::CanStatus::kOk) ++received;
  const hal::CanCounters c = rx.counters();
  printf(
      "socketcan: %d frames sent in a burst to a socket with SO_RCVBUF %d: %d received, %u "
      "dropped (rx_overflows)\n",
      kBurst + 1, small, received, c.rx_overflows);
  assert_true(c.rx_overflows > 0);
  assert_int_equal(static_cast<int>(c.rx_overflows) + received, kBurst + 1);
}

void test_socketcan_filters_pass_every_relevant_frame_under_a_flood(void**) {
  hal::SocketCanPort ecu, veh, flood;
  assert_true(open_port(&ecu));
  assert_true(open_port(&veh));
  assert_true(open_port(&flood));
  assert_true(ecu::Ecu::install_filters(ecu) == hal::CanStatus::kOk);  // the ECU's own filter set
  const hal::CanFilter none[] = {{0x7FFU, 0x7FFU}};                    // the senders read nothing
  assert_true(veh.set_filters(none, 1) == hal::CanStatus::kOk);
  assert_true(flood.set_filters(none, 1) == hal::CanStatus::kOk);
  test::VehicleFrames vehicle;
  int relevant_sent = 0, relevant_got = 0, unrelated_got = 0;
  uint32_t flood_sent = 0;
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  const uint64_t t0 = mono_us();
  const int kCycles = 200;
  for (int k = 0; k < kCycles; ++k) {
    hal::CanFrame vf[test::kMaxVehicleFrames];
    const int nv = vehicle.make(static_cast<uint32_t>(k), vf);
    for (int j = 0; j < test::kBusFramesPerCycle; ++j) {
      send_retry(flood, test::flood_frame(flood_sent++));
      if (j < nv) {
        send_retry(veh, vf[j]);
        ++relevant_sent;
      }
    }
    hal::CanFrame f;
    while (ecu.receive(&f) == hal::CanStatus::kOk) {
      if (test::ecu_consumes(f.id))
        ++relevant_got;
      else
        ++unrelated_got;
    }
    next_tick(&t);
  }
  usleep(50000);
  hal::CanFrame f;
  while (ecu.receive(&f) == hal::CanStatus::kOk) {
    if (test::ecu_consumes(f.id))
      ++relevant_got;
    else
      ++unrelated_got;
  }
  const double secs = static_cast<double>(mono_us() - t0) * 1e-6;
  printf(
      "socketcan flood: %u unrelated frames in %.2f s (%.0f frames/s) + %d relevant; the ECU's "
      "filters passed %d relevant, %d unrelated; rx_overflows %u\n",
      flood_sent, secs, flood_sent / secs, relevant_sent, relevant_got, unrelated_got,
      ecu.counters().rx_overflows);
  assert_int_equal(relevant_got, relevant_sent);
  assert_int_equal(unrelated_got, 0);
  assert_int_equal(ecu.counters().rx_overflows, 0);
}

void test_hlad_ecu_keeps_its_cycle_under_a_full_rate_flood(void**) {
  hal::SocketCanPort veh, flood;
  assert_true(open_port(&veh));
  assert_true(open_port(&flood));
  const hal::CanFilter ecu_out[] = {{can::EcuSteeringCmd::kId, 0x7FEU},
                                    {can::EcuStatus::kId, 0x7FFU},
                                    {can::EcuFreshnessSync::kId, 0x7FFU}};
  assert_true(veh.set_filters(ecu_out, 3) == hal::CanStatus::kOk);
  const hal::CanFilter none[] = {{0x7FFU, 0x7FFU}};
  assert_true(flood.set_filters(none, 1) == hal::CanStatus::kOk);
  const std::string err_path = "/tmp/hlad_busload_vcan_" + std::to_string(getpid()) + ".err";
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, 2);
    execl(g_ecu_path.c_str(), g_ecu_path.c_str(), "--can", kIface, static_cast<char*>(nullptr));
    _exit(127);
  }
  usleep(200000);
  hal::CanFrame f;
  while (veh.receive(&f) == hal::CanStatus::kOk) {
  }
  test::VehicleFrames vehicle;
  uint32_t flood_sent = 0;
  int status_n = 0, sync_n = 0, cmd_n = 0, counter_errors = 0, fault_cycles = 0, last_c = -1, mode = -1;
  uint64_t last_ts = 0, max_gap = 0, gap_sum = 0;
  int gaps = 0;
  can::EcuStatus st{};
  const auto take = [&](const hal::CanFrame& g) {
    if (g.id == can::EcuSteeringCmd::kId) ++cmd_n;
    if (g.id == can::EcuFreshnessSync::kId) ++sync_n;  // in the status's place every 100 ms
    if (g.id != can::EcuStatus::kId) return;
    const int c = g.data[6] >> 4;
    if (last_c >= 0 && c != ((last_c + 1) & 0x0F)) ++counter_errors;
    last_c = c;
    (void)can::unpack(g.data, g.dlc, &st);
    mode = st.mode;
    if ((st.fault_bits & 0x1FFFU) != 0U) ++fault_cycles;
    if (last_ts != 0 && g.timestamp_us > last_ts) {
      const uint64_t gap = g.timestamp_us - last_ts;
      max_gap = std::max(max_gap, gap);
      gap_sum += gap;
      ++gaps;
    }
    last_ts = g.timestamp_us;
    ++status_n;
  };
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  const uint64_t t0 = mono_us();
  const int kCycles = 300;  // 3 s
  for (int k = 0; k < kCycles; ++k) {
    hal::CanFrame vf[test::kMaxVehicleFrames];
    const int nv = vehicle.make(static_cast<uint32_t>(k), vf);
    for (int j = 0; j < test::kBusFramesPerCycle; ++j) {
      send_retry(flood, test::flood_frame(flood_sent++));
      if (j < nv) send_retry(veh, vf[j]);
    }
    while (veh.receive(&f) == hal::CanStatus::kOk) take(f);
    next_tick(&t);
  }
  const double secs = static_cast<double>(mono_us() - t0) * 1e-6;
  while (veh.receive(&f) == hal::CanStatus::kOk) take(f);
  kill(pid, SIGINT);
  int wst = 0, rc = -1;
  for (int i = 0; i < 300; ++i) {
    if (waitpid(pid, &wst, WNOHANG) == pid) {
      rc = WIFEXITED(wst) ? WEXITSTATUS(wst) : 128 + WTERMSIG(wst);
      break;
    }
    usleep(10000);
  }
  if (rc < 0) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  const std::string err = test::take_text(err_path);
  const double rate = (status_n + sync_n) / secs;  // one status or sync frame a cycle
  printf(
      "hlad-ecu under a flood of %u unrelated frames in %.2f s (%.0f frames/s): %d status, %d sync, %d "
      "steering frames (%.1f cycles/s), status period mean %.2f ms, worst %.2f ms, counter errors %d, "
      "status frames with a message fault bit %d, final mode %d; exit %d\n",
      flood_sent, secs, flood_sent / secs, status_n, sync_n, cmd_n, rate,
      gaps > 0 ? gap_sum / 1000.0 / gaps : 0.0, max_gap / 1000.0, counter_errors, fault_cycles, mode, rc);
  printf("hlad-ecu stderr: %s", err.c_str());
  assert_true(rate > 50.0 && rate < 102.0);    // 100 Hz nominal (qemu/tcg overruns lower it)
  assert_int_equal(cmd_n, status_n + sync_n);  // a command with every status or sync: every cycle commands
  assert_int_equal(counter_errors, 0);
  assert_int_equal(mode, can::EcuStatus::kModeActive);
  assert_int_equal(rc, 0);
  assert_true(err.find("rx_overflows") != std::string::npos);  // the ECU reports its ring's drops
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
      cmocka_unit_test(test_socketcan_queue_drops_are_counted_exactly),
      cmocka_unit_test(test_socketcan_filters_pass_every_relevant_frame_under_a_flood),
      cmocka_unit_test(test_hlad_ecu_keeps_its_cycle_under_a_full_rate_flood),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
