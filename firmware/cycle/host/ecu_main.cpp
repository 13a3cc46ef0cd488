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
#include "hal/socketcan/socketcan.hpp"
#include "hlad/can_codec.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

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

void add_ns(timespec* t, long ns) {
  t->tv_nsec += ns;
  while (t->tv_nsec >= 1000000000L) {
    t->tv_nsec -= 1000000000L;
    ++t->tv_sec;
  }
}

bool later(const timespec& a, const timespec& b) {
  return a.tv_sec > b.tv_sec || (a.tv_sec == b.tv_sec && a.tv_nsec > b.tv_nsec);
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
  hlad::hal::CanStatus set_filters(const hlad::hal::CanFilter* f, int n) override {
    return port_.set_filters(f, n);
  }
  hlad::hal::BusState bus_state() const override { return port_.bus_state(); }
  hlad::hal::CanCounters counters() const override { return port_.counters(); }

  void clear() { head_ = count_ = 0; }
  // false when full: the frame is dropped (and counted).
  bool push(const hlad::hal::CanFrame& f) {
    if (count_ == kDepth) {
      ++dropped_;
      return false;
    }
    frames_[count_++] = f;
    return true;
  }
  uint32_t dropped() const { return dropped_; }

 private:
  static constexpr int kDepth = 256;
  hlad::hal::SocketCanPort& port_;
  hlad::hal::CanFrame frames_[kDepth];
  int head_ = 0;
  int count_ = 0;
  uint32_t dropped_ = 0;
};

hlad::ecu::Ecu g_ecu;  // static: the ECU state is large and never on the stack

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
  const long period_ns = static_cast<long>(hlad::ecu::kCycleUs) * 1000L;
  const uint64_t t0 = mono_us();
  timespec deadline{};
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  while (g_stop == 0) {
    timed_step(port, mono_us() - t0, t);
    add_ns(&deadline, period_ns);
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (later(now, deadline)) {
      ++t->overruns;
      while (later(now, deadline)) add_ns(&deadline, period_ns);
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
      if (g_stop != 0) break;
    }
  }
}

// Lock-step: the frames up to each SIM_Sync are that cycle's input. Returns the exit status.
int run_lock_step(hlad::hal::SocketCanPort& port, const char* iface, Tally* t) {
  static CycleBuffer buffer(port);
  pollfd pfd{};
  pfd.fd = port.fd();
  pfd.events = POLLIN;
  while (g_stop == 0) {
    const int r = poll(&pfd, 1, 100);  // wake up regularly to see SIGINT/SIGTERM
    if (r < 0) {
      if (errno == EINTR) continue;
      (void)std::fprintf(stderr, "hlad-ecu: poll: %s\n", std::strerror(errno));
      return 1;
    }
    for (int i = 0; i < 512 && g_stop == 0; ++i) {  // bounded drain of the socket
      hlad::hal::CanFrame f;
      const hlad::hal::CanStatus st = port.receive(&f);
      if (st == hlad::hal::CanStatus::kEmpty) break;
      if (st != hlad::hal::CanStatus::kOk) {
        if (st == hlad::hal::CanStatus::kIoError) {
          (void)std::fprintf(stderr, "hlad-ecu: %s: receive failed (interface down?)\n", iface);
          return 1;
        }
        break;
      }
      buffer.push(f);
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
  static hlad::hal::SocketCanPort port;
  char err[256] = {};
  if (port.open(o.iface, err, sizeof err) != hlad::hal::CanStatus::kOk) {
    (void)std::fprintf(stderr, "hlad-ecu: cannot open %s: %s\n", o.iface, err[0] != 0 ? err : "unknown error");
    return 1;
  }
  if (hlad::ecu::Ecu::install_filters(port) != hlad::hal::CanStatus::kOk) {
    (void)std::fprintf(stderr, "hlad-ecu: %s: cannot set the acceptance filters\n", o.iface);
    return 1;
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  g_ecu.configure(*o.config);
  (void)std::fprintf(stderr, "hlad-ecu: %s, model %s, %s\n", o.iface, o.config->model_name,
                     o.sync ? "lock-step on SIM_Sync" : "real time 10 ms");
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
  (void)std::fprintf(stderr,
                     "hlad-ecu: stopped after %llu cycles, %llu overruns, worst cycle %llu us; "
                     "rx %u tx %u tx_dropped %u rx_overflows %u; mode %u, fault bits 0x%04x\n",
                     static_cast<unsigned long long>(t.cycles), static_cast<unsigned long long>(t.overruns),
                     static_cast<unsigned long long>(t.worst_us), c.rx_frames, c.tx_frames, c.tx_dropped,
                     c.rx_overflows, static_cast<unsigned>(g_ecu.status().mode),
                     static_cast<unsigned>(g_ecu.status().fault_bits));
  return 0;
}
