// SocketCAN open() errors on whatever kernel runs the tests (a CTest test, unlike test_socketcan):
// without CAN support the message must say so; with it, a missing interface must be named.
#include "tests/cmocka_cxx.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hal/socketcan/socketcan.hpp"

using namespace hlad::hal;

namespace {

void test_socketcan_open_explains_missing_can_support_or_interface(void**) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  const int probe_errno = errno;
  if (probe >= 0) ::close(probe);
  SocketCanPort p;
  char err[200] = "";
  assert_int_equal(static_cast<int>(p.open("hladnone1", err, sizeof err)),
                   static_cast<int>(CanStatus::kIoError));
  if (probe < 0 && probe_errno == EAFNOSUPPORT) {
    char expected[200];
    std::snprintf(expected, sizeof expected, "this kernel has no CAN support (socket(AF_CAN) failed: %s)",
                  std::strerror(EAFNOSUPPORT));
    assert_string_equal(err, expected);
    printf("socketcan: no CAN in this kernel; open() says: %s\n", err);
  } else {
    assert_string_equal(err, "hladnone1: no such CAN interface (ip link add dev hladnone1 type vcan)");
    printf("socketcan: CAN in this kernel; open() says: %s\n", err);
  }
  assert_false(p.is_open());
  CanFrame f;
  assert_int_equal(static_cast<int>(p.receive(&f)), static_cast<int>(CanStatus::kIoError));
  char small[8];
  assert_int_equal(static_cast<int>(p.open("", small, sizeof small)), static_cast<int>(CanStatus::kInvalid));
  assert_int_equal(std::strlen(small), sizeof small - 1);  // truncated, terminated
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_socketcan_open_explains_missing_can_support_or_interface),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
