// hlad-ecu: the ECU cycle (firmware/cycle) as a Linux process on SocketCAN.
//   hlad-ecu --can IFACE [--sync] [--model HLM-A|HLM-B]
// Real time (default): one cycle every 10 ms on absolute CLOCK_MONOTONIC deadlines
// (clock_nanosleep TIMER_ABSTIME); a cycle that ends after its deadline is an overrun: counted, and
// the missed deadlines are skipped (no burst of catch-up cycles).
// --sync: one cycle per SIM_Sync frame, now_us = CYCLE * 10000; the frames received before the
// SIM_Sync are that cycle's input (lock-step with hlad-sim).
// SIGINT/SIGTERM end the loop cleanly (exit 0). Exit 1: the interface cannot be opened (the HAL's
// message names it). Exit 2: wrong command line.
// Host-only code (not firmware): it owns the clock, the signals and the socket.
#include <poll.h>
#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "firmware/cycle/ecu.hpp"
#include "firmware/secoc/test_key.hpp"
#include "hal/socketcan/socketcan.hpp"
#include "hlad/can_codec.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

void usage(FILE* to) {
  (void)std::fprintf(to,
                     "usage: hlad-ecu --can IFACE [--sync] [--model HLM-A|HLM-B]\n"
                     "  --can IFACE   SocketCAN interface (e.g. vcan0)\n"
                     "  --sync        one cycle per SIM_Sync frame (lock-step with hlad-sim)\n"
                     "  --model NAME  parameter set (default HLM-A)\n");
}

uint64_t mono_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000U + static_cast<uint64_t>(ts.tv_nsec) / 1000U;
}

int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// --sync: the frames of one cycle, read from the socket until SIM_Sync, served to Ecu::step; sends
// go straight to the socket.
class CycleBuffer final : public hlad::hal::CanPort {
 public:
  explicit CycleBuffer(hlad::hal::SocketCanPort& port) : port_(port) {}
  hlad::hal::CanStatus send(const hlad::hal::CanFrame& f) override { return port_.send(f); }
  hlad::hal::CanStatus receive(hlad::hal::CanFrame* f) override {
    if (head_ == count_) return hlad::hal::CanStatus::kEmpty;
    *f = frames_[head_++];
    return hlad::hal::CanStatus::kOk;
  }
  // The ECU's filters are set on the socket itself; the buffer only forwards for completeness.
  hlad::hal::CanStatus set_filters(const hlad::hal::CanFilter* f, int n) override {  // GCOVR_EXCL_LINE
    return port_.set_filters(f, n);                                                  // GCOVR_EXCL_LINE
  }
  hlad::hal::BusState bus_state() const override { return port_.bus_state(); }
  // Ecu::step never asks for counters (the summary reads the socket's).
  hlad::hal::CanCounters counters() const override { return port_.counters(); }  // GCOVR_EXCL_LINE

  void clear() { head_ = count_ = 0; }
  // false when full: the frame is dropped.
  bool push(const hlad::hal::CanFrame& f) {
    if (count_ == kDepth) {
      return false;
    }
    frames_[count_++] = f;
    return true;
  }

 private:
  static constexpr int kDepth = 256;
  hlad::hal::SocketCanPort& port_;
  hlad::hal::CanFrame frames_[kDepth];
  int head_ = 0;
  int count_ = 0;
};

hlad::ecu::Ecu g_ecu;  // static: the ECU state is large and never on the stack
hlad::hal::SocketCanPort g_port;

uint8_t load_percent(uint64_t used_us) {
  const uint64_t pct = used_us * 100U / hlad::ecu::kCycleUs;
  return static_cast<uint8_t>(pct > 255U ? 255U : pct);
}

struct Options {
  const char* iface = nullptr;
  const hlad::ecu::Config* config = nullptr;
  bool sync = false;
};

struct Tally {
  uint64_t cycles = 0;
  uint64_t overruns = 0;
  uint64_t worst_us = 0;
  uint32_t buffer_dropped = 0;  // lock-step: frames beyond the cycle buffer before a SIM_Sync
};

// -1: run with *o; otherwise the exit status (0 after --help, 2 for a wrong command line).
int parse_args(int argc, char** argv, Options* o) {
  const char* model = "HLM-A";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--can") == 0 && i + 1 < argc) {
      o->iface = argv[++i];
    } else if (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc) {
      model = argv[++i];
    } else if (std::strcmp(argv[i], "--sync") == 0) {
      o->sync = true;
    } else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      usage(stdout);
      return 0;
    } else {
      (void)std::fprintf(stderr, "hlad-ecu: unknown or incomplete option '%s'\n", argv[i]);
      usage(stderr);
      return 2;
    }
  }
  if (o->iface == nullptr) {
    (void)std::fprintf(stderr, "hlad-ecu: --can IFACE is required\n");
    usage(stderr);
    return 2;
  }
  for (int i = 0; i < hlad::params::kModelCount; ++i) {
    if (std::strcmp(model, hlad::params::kModels[i]->name) == 0) o->config = hlad::ecu::kConfigs[i];
  }
  if (o->config == nullptr) {
    (void)std::fprintf(stderr, "hlad-ecu: unknown model '%s'\n", model);
    usage(stderr);
    return 2;
  }
  return -1;
}

// One cycle on port at now_us, measured for the load report.
void timed_step(hlad::hal::CanPort& port, uint64_t now_us, Tally* t) {
  const uint64_t start = mono_us();
  g_ecu.step(port, now_us);
  const uint64_t used = mono_us() - start;
  t->worst_us = used > t->worst_us ? used : t->worst_us;
  g_ecu.set_cycle_load(load_percent(used));
  ++t->cycles;
}

// Real time: one cycle per 10 ms deadline; missed deadlines are skipped and counted.
void run_real_time(hlad::hal::SocketCanPort& port, Tally* t) {
  const int64_t period_ns = static_cast<int64_t>(hlad::ecu::kCycleUs) * 1000;
  const uint64_t t0 = mono_us();
  int64_t deadline = mono_ns();
  while (g_stop == 0) {
    timed_step(port, mono_us() - t0, t);
    deadline += period_ns;
    const int64_t now = mono_ns();
    if (now > deadline) {  // the next deadline not yet passed
      ++t->overruns;
      deadline += (now - deadline + period_ns - 1) / period_ns * period_ns;
    }
    const timespec wake{static_cast<time_t>(deadline / 1000000000), static_cast<long>(deadline % 1000000000)};
    // Only SIGINT and SIGTERM have handlers, so an early return (EINTR) means g_stop is set: the
    // loop condition ends the run.
    (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
  }
}

// Lock-step: the frames up to each SIM_Sync are that cycle's input. Returns the exit status.
int run_lock_step(hlad::hal::SocketCanPort& port, const char* iface, Tally* t) {
  CycleBuffer buffer(port);  // 6 KiB: a host process's stack holds it
  pollfd pfd{};
  pfd.fd = port.fd();
  pfd.events = POLLIN;
  while (g_stop == 0) {
    const int r = poll(&pfd, 1, 100);  // wake up regularly to see SIGINT/SIGTERM
    if (r < 0) {
      // GCOVR_EXCL_BR_START: on one open socket poll fails only by EINTR or ENOMEM
      if (errno == EINTR) continue;
      // GCOVR_EXCL_BR_STOP
      // GCOVR_EXCL_START: ENOMEM (kernel out of memory for the poll table) cannot be provoked in a test
      (void)std::fprintf(stderr, "hlad-ecu: poll: %s\n", std::strerror(errno));
      return 1;
      // GCOVR_EXCL_STOP
    }
    // GCOVR_EXCL_BR_START: the socket's buffer (212992 B by default, about 280 frames) never holds
    // 512, and a signal between two frames of one drain cannot be timed by a test
    for (int i = 0; i < 512 && g_stop == 0; ++i) {  // bounded drain of the socket
      // GCOVR_EXCL_BR_STOP
      hlad::hal::CanFrame f;
      const hlad::hal::CanStatus st = port.receive(&f);
      if (st == hlad::hal::CanStatus::kEmpty) break;
      if (st != hlad::hal::CanStatus::kOk) {  // the socket's only error: kIoError
        (void)std::fprintf(stderr, "hlad-ecu: %s: receive failed (interface down?)\n", iface);
        return 1;
      }
      if (!buffer.push(f)) {
        ++t->buffer_dropped;
      }
      if (f.id == hlad::can::SimSync::kId) {
        hlad::can::SimSync s{};
        if (hlad::can::unpack(f.data, f.dlc, &s) != hlad::can::DecodeStatus::kOk) continue;
        timed_step(buffer, static_cast<uint64_t>(s.cycle) * hlad::ecu::kCycleUs, t);
        buffer.clear();
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const int parsed = parse_args(argc, argv, &o);
  if (parsed >= 0) {
    return parsed;
  }
  hlad::hal::SocketCanPort& port = g_port;
  char err[256] = {};
  if (port.open(o.iface, err, sizeof err) != hlad::hal::CanStatus::kOk) {
    (void)std::fprintf(stderr, "hlad-ecu: cannot open %s: %s\n", o.iface, err);  // the HAL says why
    return 1;
  }
  // GCOVR_EXCL_START: setsockopt(CAN_RAW_FILTER) on a socket just opened fails only for lack of memory
  if (hlad::ecu::Ecu::install_filters(port) != hlad::hal::CanStatus::kOk) {
    (void)std::fprintf(stderr, "hlad-ecu: %s: cannot set the acceptance filters\n", o.iface);
    return 1;
  }
  // GCOVR_EXCL_STOP

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  g_ecu.configure(*o.config);
  // The simulator's vehicle and the bench use the test key (firmware/secoc/test_key.hpp).
  (void)g_ecu.provision(hlad::secoc::testing::kTestSlot);
  (void)std::fprintf(stderr, "hlad-ecu: %s, model %s, %s, SecOC with the TEST key\n", o.iface,
                     o.config->model_name, o.sync ? "lock-step on SIM_Sync" : "real time 10 ms");
  Tally t;
  if (o.sync) {
    const int rc = run_lock_step(port, o.iface, &t);
    if (rc != 0) {
      return rc;
    }
  } else {
    run_real_time(port, &t);
  }
  const hlad::hal::CanCounters c = port.counters();
  (void)std::fprintf(
      stderr,
      "hlad-ecu: stopped after %llu cycles, %llu overruns, worst cycle %llu us; "
      "rx %u tx %u tx_dropped %u rx_overflows %u buffer_dropped %u; mode %u, fault bits 0x%04x\n",
      static_cast<unsigned long long>(t.cycles), static_cast<unsigned long long>(t.overruns),
      static_cast<unsigned long long>(t.worst_us), c.rx_frames, c.tx_frames, c.tx_dropped, c.rx_overflows,
      t.buffer_dropped, static_cast<unsigned>(g_ecu.status().mode),
      static_cast<unsigned>(g_ecu.status().fault_bits));
  return 0;
}
