// SocketCAN backend on a real vcan interface. Needs a kernel with CAN: run it through
// tools/vcan/run-in-vcan.sh (`make vcan-test`); without CAN every test fails, none is skipped.
// Interfaces: $HLAD_CAN_IF (default vcan0) and $HLAD_CAN_IF2 (default vcan1), both up.
#include "tests/cmocka_cxx.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "tests/hal/socketcan_util.hpp"

using namespace hlad::hal;
using hlad::test::receive_wait;

namespace {

const char* ifname() {
  const char* s = std::getenv("HLAD_CAN_IF");
  return s != nullptr ? s : "vcan0";
}
const char* ifname2() {
  const char* s = std::getenv("HLAD_CAN_IF2");
  return s != nullptr ? s : "vcan1";
}

#define ASSERT_STATUS(expr, st) assert_int_equal(static_cast<int>(expr), static_cast<int>(CanStatus::st))

void open_or_fail(SocketCanPort& p, const char* name) {
  char err[160];
  const CanStatus st = p.open(name, err, sizeof err);
  if (st != CanStatus::kOk) {
    print_error("open(%s): %s\n", name, err);
    fail();
  }
}

CanFrame frame(uint32_t id, uint8_t dlc, uint8_t fill) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(fill + 17 * i);
  return f;
}

// A plain CAN_RAW socket on ifname for injecting frames the port API cannot send (error frames).
int raw_socket(const char* name) {
  const int s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  assert_true(s >= 0);
  ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  std::strncpy(ifr.ifr_name, name, IFNAMSIZ - 1);
  assert_int_equal(::ioctl(s, SIOCGIFINDEX, &ifr), 0);
  sockaddr_can a;
  std::memset(&a, 0, sizeof a);
  a.can_family = AF_CAN;
  a.can_ifindex = ifr.ifr_ifindex;
  assert_int_equal(::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  return s;
}

uint64_t realtime_us() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000U + static_cast<uint64_t>(ts.tv_nsec) / 1000U;
}
double mono_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void test_socketcan_two_ports_round_trip(void**) {
  SocketCanPort a, b;
  open_or_fail(a, ifname());
  open_or_fail(b, ifname());
  const CanFrame tx = frame(0x123, 8, 0xA5);
  ASSERT_STATUS(a.send(tx), kOk);
  CanFrame rx;
  ASSERT_STATUS(receive_wait(b, &rx, 1000), kOk);
  assert_int_equal(rx.id, 0x123);
  assert_int_equal(rx.dlc, 8);
  assert_memory_equal(rx.data, tx.data, 8);
  // Back the other way, short frame, and the sender does not see its own frame.
  ASSERT_STATUS(b.send(frame(0x7FF, 1, 0x42)), kOk);
  ASSERT_STATUS(receive_wait(a, &rx, 1000), kOk);
  assert_int_equal(rx.id, 0x7FF);
  assert_int_equal(rx.dlc, 1);
  assert_int_equal(rx.data[0], 0x42);
  ASSERT_STATUS(receive_wait(a, &rx, 50), kEmpty);
  ASSERT_STATUS(receive_wait(b, &rx, 50), kEmpty);
  assert_int_equal(a.counters().tx_frames, 1);
  assert_int_equal(a.counters().rx_frames, 1);
  assert_int_equal(b.counters().rx_frames, 1);
  assert_int_equal(static_cast<int>(a.bus_state()), static_cast<int>(BusState::kErrorActive));
  // Ping-pong figure for the record (not asserted).
  const int n = 1000;
  const double t0 = mono_s();
  for (int i = 0; i < n; ++i) {
    ASSERT_STATUS(a.send(frame(0x100, 8, static_cast<uint8_t>(i))), kOk);
    ASSERT_STATUS(receive_wait(b, &rx, 1000), kOk);
    ASSERT_STATUS(b.send(frame(0x101, 8, static_cast<uint8_t>(i))), kOk);
    ASSERT_STATUS(receive_wait(a, &rx, 1000), kOk);
    assert_int_equal(rx.data[0], static_cast<uint8_t>(i));
  }
  printf("socketcan: %d round trips on %s in %.3f s (%.1f us each)\n", n, ifname(), mono_s() - t0,
         (mono_s() - t0) / n * 1e6);
}

void test_socketcan_kernel_filters_drop_non_matching_ids(void**) {
  SocketCanPort a, b;
  open_or_fail(a, ifname());
  open_or_fail(b, ifname());
  const CanFilter f[] = {{0x100, 0x7F0}, {0x321, 0x7FF}};
  ASSERT_STATUS(b.set_filters(f, 2), kOk);
  const uint32_t ids[] = {0x0FF, 0x100, 0x10F, 0x110, 0x320, 0x321, 0x521};
  for (uint32_t id : ids) ASSERT_STATUS(a.send(frame(id, 2, 0)), kOk);
  const uint32_t expected[] = {0x100, 0x10F, 0x321};
  CanFrame rx;
  for (uint32_t id : expected) {
    ASSERT_STATUS(receive_wait(b, &rx, 1000), kOk);
    assert_int_equal(rx.id, id);
  }
  ASSERT_STATUS(receive_wait(b, &rx, 100), kEmpty);
  // Extended frames never reach a port (classic 11-bit ids only), even with no filters.
  SocketCanPort c;
  open_or_fail(c, ifname());
  const int raw = raw_socket(ifname());
  can_frame ext;
  std::memset(&ext, 0, sizeof ext);
  ext.can_id = 0x123 | CAN_EFF_FLAG;
  ext.can_dlc = 1;
  assert_int_equal(::write(raw, &ext, sizeof ext), static_cast<int>(sizeof ext));
  ASSERT_STATUS(receive_wait(c, &rx, 100), kEmpty);
  ::close(raw);
  // Bad filters are refused before they reach the kernel.
  const CanFilter bad[] = {{0x800, 0x7FF}};
  ASSERT_STATUS(b.set_filters(bad, 1), kInvalid);
  ASSERT_STATUS(b.set_filters(f, kCanMaxFilters + 1), kInvalid);
}

void test_socketcan_receive_is_non_blocking_when_empty(void**) {
  SocketCanPort b;
  open_or_fail(b, ifname());
  CanFrame rx;
  const double t0 = mono_s();
  for (int i = 0; i < 100; ++i) ASSERT_STATUS(b.receive(&rx), kEmpty);
  printf("socketcan: 100 empty receives in %.1f us\n", (mono_s() - t0) * 1e6);
  ASSERT_STATUS(b.receive(nullptr), kInvalid);
  CanFrame bad = frame(0x800, 1, 0);
  ASSERT_STATUS(b.send(bad), kInvalid);
  bad = frame(0x10, 0, 0);
  bad.dlc = 9;
  ASSERT_STATUS(b.send(bad), kInvalid);
}

void test_socketcan_receive_timestamps_increase(void**) {
  SocketCanPort a, b;
  open_or_fail(a, ifname());
  open_or_fail(b, ifname());
  const uint64_t before = realtime_us();
  uint64_t stamps[5] = {};
  for (int i = 0; i < 5; ++i) {
    ASSERT_STATUS(a.send(frame(0x200, 1, static_cast<uint8_t>(i))), kOk);
    timespec d{0, 2000000};  // 2 ms apart
    nanosleep(&d, nullptr);
  }
  CanFrame rx;
  for (int i = 0; i < 5; ++i) {
    ASSERT_STATUS(receive_wait(b, &rx, 1000), kOk);
    stamps[i] = rx.timestamp_us;
  }
  const uint64_t after = realtime_us();
  for (int i = 0; i < 5; ++i) {
    assert_true(stamps[i] >= before && stamps[i] <= after);
    if (i > 0) assert_true(stamps[i] >= stamps[i - 1] + 1000);  // at least 1 ms of the 2 ms
  }
  printf("socketcan: kernel time stamps, gaps %llu %llu %llu %llu us (frames sent 2 ms apart)\n",
         static_cast<unsigned long long>(stamps[1] - stamps[0]),
         static_cast<unsigned long long>(stamps[2] - stamps[1]),
         static_cast<unsigned long long>(stamps[3] - stamps[2]),
         static_cast<unsigned long long>(stamps[4] - stamps[3]));
}

void test_socketcan_missing_interface_names_it(void**) {
  SocketCanPort p;
  char err[160] = "unchanged";
  ASSERT_STATUS(p.open("hladnone0", err, sizeof err), kIoError);
  assert_string_equal(err, "hladnone0: no such CAN interface (ip link add dev hladnone0 type vcan)");
  assert_false(p.is_open());
  ASSERT_STATUS(p.open("a-name-far-too-long-for-linux", err, sizeof err), kInvalid);
  ASSERT_STATUS(p.open("lo", err, sizeof err), kIoError);
  assert_string_equal(err, "lo: not a CAN interface");
  CanFrame rx;
  ASSERT_STATUS(p.receive(&rx), kIoError);  // not open
  ASSERT_STATUS(p.send(rx), kIoError);
}

// Sets IFF_UP on or off; false when not permitted (not root).
bool set_up(const char* name, bool up) {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) return false;
  ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  std::strncpy(ifr.ifr_name, name, IFNAMSIZ - 1);
  bool ok = ::ioctl(s, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    ifr.ifr_flags = static_cast<short>(up ? (ifr.ifr_flags | IFF_UP) : (ifr.ifr_flags & ~IFF_UP));
    ok = ::ioctl(s, SIOCSIFFLAGS, &ifr) == 0;
  }
  ::close(s);
  return ok;
}

void test_socketcan_interface_down_names_it_and_send_fails(void**) {
  const char* name = ifname2();
  SocketCanPort p;
  open_or_fail(p, name);
  if (!set_up(name, false)) {
    printf("socketcan: cannot set %s down (not root?): skipped\n", name);
    skip();
  }
  char err[160];
  SocketCanPort q;
  const CanStatus st = q.open(name, err, sizeof err);
  const CanStatus sent = p.send(frame(0x10, 1, 0));
  assert_true(set_up(name, true));
  assert_int_equal(static_cast<int>(st), static_cast<int>(CanStatus::kIoError));
  char expected[160];
  std::snprintf(expected, sizeof expected, "%s: CAN interface is down (ip link set up %s)", name, name);
  assert_string_equal(err, expected);
  assert_int_equal(static_cast<int>(sent), static_cast<int>(CanStatus::kIoError));  // ENETDOWN
  assert_int_equal(p.counters().tx_dropped, 1);
}

void test_socketcan_error_frames_drive_bus_state_and_are_counted(void**) {
  SocketCanPort p;
  open_or_fail(p, ifname());
  const int raw = raw_socket(ifname());
  auto inject = [raw](canid_t id, uint8_t d1) {
    can_frame e;
    std::memset(&e, 0, sizeof e);
    e.can_id = CAN_ERR_FLAG | id;
    e.can_dlc = CAN_ERR_DLC;
    e.data[1] = d1;
    assert_int_equal(::write(raw, &e, sizeof e), static_cast<int>(sizeof e));
  };
  CanFrame rx;
  inject(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  ASSERT_STATUS(receive_wait(p, &rx, 200), kEmpty);  // error frames are consumed, not returned
  assert_int_equal(static_cast<int>(p.bus_state()), static_cast<int>(BusState::kErrorPassive));
  inject(CAN_ERR_BUSOFF, 0);
  ASSERT_STATUS(receive_wait(p, &rx, 200), kEmpty);
  assert_int_equal(static_cast<int>(p.bus_state()), static_cast<int>(BusState::kBusOff));
  inject(CAN_ERR_RESTARTED, 0);
  ASSERT_STATUS(receive_wait(p, &rx, 200), kEmpty);
  assert_int_equal(static_cast<int>(p.bus_state()), static_cast<int>(BusState::kErrorActive));
  assert_int_equal(p.counters().bus_errors, 3);
  assert_int_equal(p.counters().rx_frames, 0);
  // A data frame behind error frames still comes through.
  inject(CAN_ERR_PROT, 0);
  can_frame d;
  std::memset(&d, 0, sizeof d);
  d.can_id = 0x55;
  d.can_dlc = 1;
  d.data[0] = 9;
  assert_int_equal(::write(raw, &d, sizeof d), static_cast<int>(sizeof d));
  ASSERT_STATUS(receive_wait(p, &rx, 1000), kOk);
  assert_int_equal(rx.id, 0x55);
  assert_int_equal(p.counters().bus_errors, 4);
  ::close(raw);
}

void test_socketcan_kernel_drops_are_counted_as_overflows(void**) {
  SocketCanPort a, b;
  open_or_fail(a, ifname());
  open_or_fail(b, ifname());
  // b does not read while a sends far more than its socket buffer holds (~200 KB, ~1 KB each).
  int sent = 0;
  for (int i = 0; i < 5000 && sent < 2000; ++i) {
    const CanStatus st = a.send(frame(0x300, 8, static_cast<uint8_t>(i)));
    if (st == CanStatus::kOk) {
      ++sent;
    } else {
      assert_int_equal(static_cast<int>(st), static_cast<int>(CanStatus::kFull));
      timespec d{0, 100000};
      nanosleep(&d, nullptr);
    }
  }
  timespec settle{0, 50000000};
  nanosleep(&settle, nullptr);
  CanFrame rx;
  int got = 0;
  for (int i = 0; i < 5000; ++i) {
    if (b.receive(&rx) != CanStatus::kOk) break;
    ++got;
  }
  // The kernel reports its drop count with the next frame queued after the drops (SO_RXQ_OVFL).
  ASSERT_STATUS(a.send(frame(0x301, 1, 0)), kOk);
  ASSERT_STATUS(receive_wait(b, &rx, 1000), kOk);
  assert_int_equal(rx.id, 0x301);
  const uint32_t lost = b.counters().rx_overflows;
  printf("socketcan: %d sent (%u kFull retries), %d received, %u dropped by the kernel (SO_RXQ_OVFL)\n", sent,
         static_cast<unsigned>(a.counters().tx_dropped), got, static_cast<unsigned>(lost));
  assert_int_equal(sent, 2000);
  assert_true(got > 0);
  assert_true(lost > 0);
  assert_int_equal(static_cast<uint32_t>(got) + lost, 2000U);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_socketcan_two_ports_round_trip),
      cmocka_unit_test(test_socketcan_kernel_filters_drop_non_matching_ids),
      cmocka_unit_test(test_socketcan_receive_is_non_blocking_when_empty),
      cmocka_unit_test(test_socketcan_receive_timestamps_increase),
      cmocka_unit_test(test_socketcan_missing_interface_names_it),
      cmocka_unit_test(test_socketcan_interface_down_names_it_and_send_fails),
      cmocka_unit_test(test_socketcan_error_frames_drive_bus_state_and_are_counted),
      cmocka_unit_test(test_socketcan_kernel_drops_are_counted_as_overflows),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
