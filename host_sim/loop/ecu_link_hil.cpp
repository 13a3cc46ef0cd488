// HIL: hlad-ecu as a separate process on a SocketCAN interface. Lock-step (default): one SIM_Sync
// per 10 ms cycle, the ECU runs one cycle per SYNC and the simulator waits for its ECU_Status
// (the last frame of its cycle) before it integrates the plant. Real time (--realtime): hlad-ecu
// runs on its own 10 ms clock and the simulator paces itself to the wall clock.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "hal/socketcan/socketcan.hpp"
#include "hlad/can_codec.hpp"
#include "host_sim/loop/ecu_link.hpp"
#include "host_sim/loop/vehicle_bus.hpp"

namespace hlad::sim {
namespace {

constexpr int kAnswerTimeoutMs = 1000;    // lock-step: an ECU cycle that takes longer is missed
constexpr int kStartupTimeoutMs = 10000;  // hlad-ecu start-up (process, socket) before the run

uint64_t mono_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint64_t>(ts.tv_sec) * 1000000u + static_cast<uint64_t>(ts.tv_nsec) / 1000u;
}

bool from_ecu(uint32_t id) {
  return id == can::EcuSteeringCmd::kId || id == can::EcuAccelCmd::kId || id == can::EcuStatus::kId ||
         id == can::EcuFreshnessSync::kId;
}
// Whether f is the ECU's last frame of a cycle: ECU_Status; or, in a cycle where the freshness
// sync takes the status's place (sent first, then the two commands), ECU_AccelCmd after it.
bool ends_cycle(uint32_t id, bool* sync_seen) {
  if (id == can::EcuFreshnessSync::kId) *sync_seen = true;
  return id == can::EcuStatus::kId || (*sync_seen && id == can::EcuAccelCmd::kId);
}

class HilLink final : public EcuLink {
 public:
  HilLink(std::string iface, std::string ecu, bool realtime)
      : iface_(std::move(iface)), ecu_(std::move(ecu)), realtime_(realtime) {}
  ~HilLink() override { stop(); }

  bool start(const std::string& model, std::string* err) override {
    char msg[160] = {};
    if (port_.open(iface_.c_str(), msg, sizeof msg) != hal::CanStatus::kOk) {
      // Name the interface once: the HAL's message may start with it already.
      const std::string m(msg), lead = iface_ + ": ";
      *err = "--can " + (m.compare(0, lead.size(), lead) == 0 ? m : lead + m);
      return false;
    }
    const hal::CanFilter filters[4] = {{can::EcuSteeringCmd::kId, hal::kCanStdIdMask},
                                       {can::EcuAccelCmd::kId, hal::kCanStdIdMask},
                                       {can::EcuStatus::kId, hal::kCanStdIdMask},
                                       {can::EcuFreshnessSync::kId, hal::kCanStdIdMask}};
    port_.set_filters(filters, 4);
    if (::access(ecu_.c_str(), X_OK) != 0) {
      *err = "--ecu " + ecu_ + ": not an executable (" + std::strerror(errno) + ")";
      return false;
    }
    int pipefd[2];
    if (::pipe(pipefd) != 0) {
      *err = std::string("pipe: ") + std::strerror(errno);
      return false;
    }
    pid_ = ::fork();
    if (pid_ < 0) {
      *err = std::string("fork: ") + std::strerror(errno);
      return false;
    }
    if (pid_ == 0) {
      ::dup2(pipefd[1], 2);  // the ECU's stderr: its ready line, then its summary at the end
      ::close(pipefd[0]);
      ::close(pipefd[1]);
      std::vector<std::string> args = {ecu_, "--can", iface_, "--model", model};
      if (!realtime_) args.push_back("--sync");
      std::vector<char*> av;
      for (auto& a : args) av.push_back(a.data());
      av.push_back(nullptr);
      ::execv(ecu_.c_str(), av.data());
      std::fprintf(stderr, "hlad-sim: exec %s: %s\n", ecu_.c_str(), std::strerror(errno));
      ::_exit(127);
    }
    ::close(pipefd[1]);
    ecu_err_ = pipefd[0];
    // hlad-ecu prints "hlad-ecu: IFACE, model M, ..." once its socket is bound and filtered and
    // the model configured: from then on no frame is lost, and the first SYNC is its first cycle
    // (a fresh ECU, exactly like the embedded default's).
    const uint64_t deadline = mono_us() + kStartupTimeoutMs * 1000u;
    std::string text;
    while (text.find(", model ") == std::string::npos) {
      const uint64_t now = mono_us();
      if (now >= deadline) {
        *err = ecu_ + ": not ready on " + iface_ + " within " + std::to_string(kStartupTimeoutMs) + " ms";
        return false;
      }
      pollfd p{ecu_err_, POLLIN, 0};
      ::poll(&p, 1, static_cast<int>((deadline - now + 999) / 1000));
      char buf[256];
      const ssize_t n = ::read(ecu_err_, buf, sizeof buf);
      if (n <= 0) {
        int status = 0;
        ::waitpid(pid_, &status, 0);
        pid_ = -1;
        *err = ecu_ + " exited at start-up (status " + std::to_string(WEXITSTATUS(status)) + ")" +
               (text.empty() ? "" : ": " + text);
        return false;
      }
      text.append(buf, static_cast<size_t>(n));
    }
    std::fprintf(stderr, "%s", text.c_str());
    drain(5);
    t0_us_ = mono_us();
    return true;
  }

  bool send(const hal::CanFrame& f) override {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const hal::CanStatus st = port_.send(f);
      if (st == hal::CanStatus::kOk) return true;
      if (st != hal::CanStatus::kFull) return false;
      ::usleep(100);  // TX queue full: let the kernel drain it
    }
    return false;
  }

  bool cycle(uint32_t k, uint64_t /*now_us*/, std::vector<hal::CanFrame>* out) override {
    if (realtime_) {
      // Collect what the ECU sends until the end of this 10 ms slot of wall time.
      const uint64_t end = t0_us_ + (static_cast<uint64_t>(k) + 1) * kCycleUs;
      for (;;) {
        const uint64_t now = mono_us();
        if (now >= end) break;
        wait_frames(static_cast<int>((end - now + 999) / 1000), out, false);
      }
      return true;
    }
    return wait_frames(kAnswerTimeoutMs, out, true);
  }

  void stop() override {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      for (int i = 0; i < 200; ++i) {
        if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
          pid_ = -1;
          break;
        }
        ::usleep(10000);
      }
      if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
        pid_ = -1;
      }
    }
    if (ecu_err_ >= 0) {  // forward the ECU's summary line
      char buf[512];
      ssize_t n;
      while ((n = ::read(ecu_err_, buf, sizeof buf)) > 0) {
        std::fwrite(buf, 1, static_cast<size_t>(n), stderr);
      }
      ::close(ecu_err_);
      ecu_err_ = -1;
    }
    port_.close();
  }

  std::string iface() const override { return iface_; }
  std::string transport() const override {
    return "socketcan:" + iface_ + (realtime_ ? " (real time)" : " (lock-step)");
  }

 private:
  // Receives ECU frames for up to timeout_ms; with until_status, returns true as soon as the ECU's
  // last frame of a cycle arrived (ends_cycle), else true if any frame arrived.
  bool wait_frames(int timeout_ms, std::vector<hal::CanFrame>* out, bool until_status) {
    const uint64_t deadline = mono_us() + static_cast<uint64_t>(timeout_ms) * 1000u;
    bool any = false, sync_seen = false;
    for (;;) {
      hal::CanFrame f;
      while (port_.receive(&f) == hal::CanStatus::kOk) {
        if (!from_ecu(f.id)) continue;
        any = true;
        if (out != nullptr) out->push_back(f);
        if (until_status && ends_cycle(f.id, &sync_seen)) return true;
      }
      if (!until_status && any) return true;
      const uint64_t now = mono_us();
      if (now >= deadline) return !until_status && any;
      pollfd p{port_.fd(), POLLIN, 0};
      ::poll(&p, 1, static_cast<int>((deadline - now + 999) / 1000));
    }
  }

  void drain(int ms) {
    const uint64_t end = mono_us() + static_cast<uint64_t>(ms) * 1000u;
    hal::CanFrame f;
    while (mono_us() < end) {
      while (port_.receive(&f) == hal::CanStatus::kOk) {
      }
      ::usleep(1000);
    }
  }

  std::string iface_, ecu_;
  bool realtime_;
  hal::SocketCanPort port_;
  pid_t pid_ = -1;
  uint64_t t0_us_ = 0;
  int ecu_err_ = -1;
};

}  // namespace

std::unique_ptr<EcuLink> make_hil_link(const std::string& iface, const std::string& ecu_path, bool realtime) {
  return std::make_unique<HilLink>(iface, ecu_path, realtime);
}

}  // namespace hlad::sim
