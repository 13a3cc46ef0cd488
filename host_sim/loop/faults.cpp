// Fault SPEC parser and the injector on the simulator's bus path (host_sim/loop/faults.hpp).
#include "host_sim/loop/faults.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "firmware/secoc/secoc.hpp"
#include "firmware/supervisor/supervisor.hpp"
#include "hlad/can_codec.hpp"
#include "hlad/can_codec_ops.hpp"
#include "host_sim/loop/parse.hpp"
#include "host_sim/loop/vehicle_bus.hpp"

namespace hlad::sim {
namespace {

constexpr int kFramesPerCycle = 40;  // 500 kbit/s, ~125 bits per 8-byte frame, 10 ms
constexpr double kCycleS = 0.01;
constexpr double kMaxTime = 3600.0;  // s: the longest run hlad-sim run accepts

struct KindName {
  FaultKind kind;
  const char* name;
  bool needs_msg;
  bool needs_duration;
};
constexpr KindName kKinds[kFaultKindCount] = {
    {FaultKind::kDrop, "drop", true, true},          {FaultKind::kCorrupt, "corrupt", true, true},
    {FaultKind::kFreeze, "freeze", true, true},      {FaultKind::kRange, "range", true, true},
    {FaultKind::kDelay, "delay", true, true},        {FaultKind::kFlood, "flood", false, true},
    {FaultKind::kSpoof, "spoof", true, true},        {FaultKind::kReset, "reset", false, false},
    {FaultKind::kActuator, "actuator", false, true}, {FaultKind::kForge, "forge", true, true},
    {FaultKind::kReplay, "replay", true, true},      {FaultKind::kSilenceForge, "silence+forge", true, true},
};

int message_index(uint32_t id) {
  for (int i = 0; i < can::kMessageCount; ++i) {
    if (can::kMessages[i].id == id) return i;
  }
  return -1;
}

const can::MessageOps* ops_of(uint32_t id) {
  for (const auto& o : can::kMessageOps) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

// Decimal or 0x hex identifier, 11 bits.
bool parse_id(const std::string& s, uint32_t* out) {
  if (s.empty() || s.size() > 8 || s[0] == '-' || s[0] == '+' || s[0] == ' ') return false;
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 0);
  if (*end != '\0' || v > 0x7FFUL) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

bool parse_message(const std::string& s, uint32_t* id) {
  for (int i = 0; i < can::kMessageCount; ++i) {
    if (s == can::kMessages[i].name) {
      *id = can::kMessages[i].id;
      return true;
    }
  }
  uint32_t v = 0;
  if (parse_id(s, &v) && message_index(v) >= 0) {
    *id = v;
    return true;
  }
  return false;
}

bool vehicle_message(uint32_t id) {
  const int i = message_index(id);
  return i >= 0 && id != can::SimSync::kId && id != can::EcuSteeringCmd::kId && id != can::EcuAccelCmd::kId &&
         id != can::EcuStatus::kId;
}

bool fail(std::string* err, const std::string& text, const std::string& why) {
  if (err != nullptr) *err = "--fault '" + text + "': " + why;
  return false;
}

int first_physical_signal(uint32_t id) {
  const can::MessageOps* o = ops_of(id);
  if (o == nullptr) return -1;
  for (int i = o->first_signal; i < o->first_signal + o->signal_count; ++i) {
    if (can::kSignals[i].kind == can::FieldKind::kQ16) return i;
  }
  return -1;
}

}  // namespace

const char* fault_kind_name(FaultKind k) {
  for (const auto& n : kKinds) {
    if (n.kind == k) return n.name;
  }
  return "?";
}

namespace {

// KIND[:MSG] before the '@'.
bool parse_head(const std::string& text, const std::string& head, FaultSpec* f, const KindName** kn,
                std::string* err) {
  const size_t colon = head.find(':');
  const std::string kind = head.substr(0, colon);
  *kn = nullptr;
  for (const auto& n : kKinds) {
    if (kind == n.name) *kn = &n;
  }
  if (*kn == nullptr) {
    return fail(
        err, text,
        "unknown kind '" + kind +
            "' (drop corrupt freeze range delay flood spoof reset actuator forge replay silence+forge)");
  }
  const std::string name = (*kn)->name;
  f->kind = (*kn)->kind;
  if (!(*kn)->needs_msg) return colon == std::string::npos || fail(err, text, name + " takes no :MSG");
  if (colon == std::string::npos) return fail(err, text, name + " needs :MSG");
  const std::string msg = head.substr(colon + 1);
  if (!parse_message(msg, &f->msg_id)) return fail(err, text, "unknown message '" + msg + "'");
  if (attack_kind(f->kind)) {
    if (f->msg_id != can::EcuSteeringCmd::kId && f->msg_id != can::EcuAccelCmd::kId) {
      return fail(err, text, name + " applies to ECU_SteeringCmd or ECU_AccelCmd");
    }
  } else if (!vehicle_message(f->msg_id)) {
    return fail(err, text, name + " applies to the vehicle's messages (VEH_*)");
  }
  return true;
}

// START[+DURATION] after the '@'.
bool parse_when(const std::string& text, const std::string& when, const KindName& kn, FaultSpec* f,
                std::string* err) {
  const size_t plus = when.find('+');
  if (!parse_double(when.substr(0, plus), &f->start_s) || f->start_s < 0.0 || f->start_s > kMaxTime) {
    return fail(err, text, "START must be a time in [0, 3600] s");
  }
  if (!kn.needs_duration) {
    if (plus != std::string::npos) return fail(err, text, std::string(kn.name) + " takes no +DURATION");
    f->duration_s = kCycleS;  // one cycle
    return true;
  }
  if (plus == std::string::npos) return fail(err, text, std::string(kn.name) + " needs +DURATION");
  if (!parse_double(when.substr(plus + 1), &f->duration_s) || !(f->duration_s > 0.0) ||
      f->duration_s > kMaxTime) {
    return fail(err, text, "DURATION must be in (0, 3600] s");
  }
  return true;
}

// The signal named `val` of the range fault's message (not COUNTER or CHECKSUM).
bool parse_signal(const std::string& text, const std::string& val, FaultSpec* f, std::string* err) {
  const can::MessageOps* o = ops_of(f->msg_id);
  f->signal = -1;
  for (int i = o->first_signal; o != nullptr && i < o->first_signal + o->signal_count; ++i) {
    if (val == can::kSignals[i].name && std::strcmp(can::kSignals[i].name, "COUNTER") != 0 &&
        std::strcmp(can::kSignals[i].name, "CHECKSUM") != 0) {
      f->signal = i;
    }
  }
  return f->signal >= 0 || fail(err, text, "no signal '" + val + "' in this message");
}

// One key=value option of the kind.
bool parse_option(const std::string& text, const std::string& kv, const KindName& kn, FaultSpec* f,
                  std::string* err) {
  const size_t eq = kv.find('=');
  if (eq == std::string::npos) return fail(err, text, "option '" + kv + "' is not key=value");
  const std::string key = kv.substr(0, eq), val = kv.substr(eq + 1);
  if (key == "share" && f->kind == FaultKind::kCorrupt) {
    return (parse_double(val, &f->share) && f->share > 0.0 && f->share <= 1.0) ||
           fail(err, text, "share must be in (0, 1]");
  }
  if (key == "by" && (f->kind == FaultKind::kDelay || f->kind == FaultKind::kReplay)) {
    return (parse_double(val, &f->delay_s) && f->delay_s >= kCycleS && f->delay_s <= 10.0) ||
           fail(err, text, "by must be in [0.01, 10] s");
  }
  if (key == "rate" && f->kind == FaultKind::kFlood) {
    return (parse_double(val, &f->rate) && f->rate >= 1.0 && f->rate <= 4000.0) ||
           fail(err, text, "rate must be in [1, 4000] frames/s");
  }
  if (key == "id" && f->kind == FaultKind::kFlood) {
    return parse_id(val, &f->flood_id) || fail(err, text, "id must be an 11-bit identifier");
  }
  if (key == "value" && (f->kind == FaultKind::kRange || f->kind == FaultKind::kSpoof ||
                         f->kind == FaultKind::kForge || f->kind == FaultKind::kSilenceForge)) {
    f->has_value = true;
    return (parse_double(val, &f->value) && std::fabs(f->value) <= 1e6) ||
           fail(err, text, "value must be a number");
  }
  if (key == "signal" && f->kind == FaultKind::kRange) return parse_signal(text, val, f, err);
  return fail(err, text, "option '" + key + "' does not apply to " + kn.name);
}

}  // namespace

bool parse_fault_spec(const std::string& text, FaultSpec* out, std::string* err) {
  if (text.size() > 256) return fail(err, text.substr(0, 32) + "...", "longer than 256 characters");
  FaultSpec f;
  f.text = text;
  const size_t at = text.find('@');
  if (at == std::string::npos) {
    return fail(err, text, "no '@START' (syntax KIND[:MSG]@START[+DURATION][,key=value]...)");
  }
  const KindName* kn = nullptr;
  if (!parse_head(text, text.substr(0, at), &f, &kn, err)) return false;
  const std::string rest = text.substr(at + 1);
  const size_t comma = rest.find(',');
  if (!parse_when(text, rest.substr(0, comma), *kn, &f, err)) return false;
  std::string opts = comma == std::string::npos ? "" : rest.substr(comma + 1);
  for (int guard = 0; guard < 16 && !opts.empty(); ++guard) {
    const size_t c = opts.find(',');
    const std::string kv = opts.substr(0, c);
    opts = c == std::string::npos ? "" : opts.substr(c + 1);
    if (!parse_option(text, kv, *kn, &f, err)) return false;
  }
  if (!opts.empty()) return fail(err, text, "more than 16 options");
  if (f.kind == FaultKind::kReplay && text.find(",by=") == std::string::npos) f.delay_s = 2.55;
  if (f.kind == FaultKind::kRange && f.signal < 0) f.signal = first_physical_signal(f.msg_id);
  if (f.kind == FaultKind::kRange && f.signal < 0)
    return fail(err, text, "the message has no physical signal");
  *out = f;
  return true;
}

double fault_timeout_s(const FaultSpec& f) {
  switch (f.kind) {
    case FaultKind::kFlood:
      return can::VehEgoMotion::kTimeoutMs * 1e-3;
    case FaultKind::kActuator:
      return can::VehSteerStatus::kTimeoutMs * 1e-3;
    case FaultKind::kSpoof:
    case FaultKind::kForge:
    case FaultKind::kReplay:
    case FaultKind::kSilenceForge:
      return can::EcuSteeringCmd::kTimeoutMs * 1e-3;
    case FaultKind::kReset:
      return 0.0;
    default:
      for (const auto& m : can::kMessages) {
        if (m.id == f.msg_id) return m.timeout_ms * 1e-3;
      }
      return 0.0;
  }
}

namespace {

// The frames of the fault's message sent in its window: at the multiples of the period (the
// sensors' schedule, host_sim/loop/vehicle_frames.hpp).
int range_frames(const FaultSpec& f) {
  for (const auto& m : can::kMessages) {
    if (m.id != f.msg_id || m.period_ms == 0) continue;
    const double p = m.period_ms * 1e-3;
    const double first = std::ceil(f.start_s / p - 1e-6),
                 end = std::ceil((f.start_s + f.duration_s) / p - 1e-6);
    return static_cast<int>(end - first);
  }
  return 0;
}

}  // namespace

int expected_mode(const FaultSpec& f) {
  namespace sv = hlad::supervisor;
  const auto loss_of = [](uint32_t id) {
    for (const auto& row : sv::kChecks) {
      if (row.id == id) return row.loss == sv::Loss::kFault ? 3 : 2;
    }
    return -1;
  };
  switch (f.kind) {
    case FaultKind::kDrop:
      // A gap no longer than the timeout is no loss.
      return f.duration_s > fault_timeout_s(f) ? loss_of(f.msg_id) : -1;
    case FaultKind::kFreeze:
      return loss_of(f.msg_id);
    case FaultKind::kRange:
      // Each frame in the window is rejected: max_rejections of them in a row are a loss (a short
      // window on a slow message, 0.2 s of the 100 ms lane info, is only rejected frames).
      return range_frames(f) >= params::kSupervisor.max_rejections ? loss_of(f.msg_id) : -1;
    case FaultKind::kCorrupt:
      // max_rejections in a row are needed: a share below 1 may never make 5 in a row.
      return f.share >= 1.0 ? loss_of(f.msg_id) : -1;
    case FaultKind::kDelay:
      // The frames after the window arrive on time: the reception gap is the shorter of the
      // window and the delay.
      return std::min(f.delay_s, f.duration_s) > fault_timeout_s(f) ? loss_of(f.msg_id) : -1;
    case FaultKind::kFlood:
      return f.rate * kCycleS >= kFramesPerCycle ? 3 : -1;
    case FaultKind::kActuator:
      return f.duration_s > fault_timeout_s(f) ? 2 : -1;
    case FaultKind::kReset:
      return 0;
    case FaultKind::kSpoof:
    case FaultKind::kForge:
    case FaultKind::kReplay:
    case FaultKind::kSilenceForge:
      return -1;  // the actuators detect it, the ECU sees nothing
  }
  return -1;
}

// ---- the injector ---------------------------------------------------------------------------

namespace {

void reseal(hal::CanFrame* f) {
  can::e2e_seal(f->id, f->data, f->dlc);
}

uint8_t counter_of(const hal::CanFrame& f) {
  return static_cast<uint8_t>(f.data[6] >> 4);
}
void set_counter(hal::CanFrame* f, uint8_t c) {
  f->data[6] = static_cast<uint8_t>((f->data[6] & 0x0FU) | ((c & 0x0FU) << 4));
}

// Writes the signal's raw bits directly (Intel layout, as every vehicle message of the DBC): the
// default is one step beyond the DBC's maximum when the field can hold it (the codec reports
// kOutOfRange), else the DBC's maximum (outside every plausibility range of the check table).
void set_signal(hal::CanFrame* f, const FaultSpec& spec) {
  if (spec.signal < 0 || spec.signal >= static_cast<int>(sizeof(can::kSignals) / sizeof(can::kSignals[0])))
    return;
  const can::SignalInfo& s = can::kSignals[spec.signal];
  if (s.message_id != f->id || s.motorola || s.length == 0 || s.length > 32) return;
  const int64_t field_max = s.is_signed ? (INT64_C(1) << (s.length - 1)) - 1 : (INT64_C(1) << s.length) - 1;
  const int64_t field_min = s.is_signed ? -(INT64_C(1) << (s.length - 1)) : 0;
  int64_t raw = s.raw_max < field_max ? s.raw_max + 1 : s.raw_max;
  if (spec.has_value) {
    const double off = static_cast<double>(s.offset_num) / static_cast<double>(s.offset_den);
    const double x =
        (spec.value - off) * static_cast<double>(s.factor_den) / static_cast<double>(s.factor_num);
    raw = std::clamp(static_cast<int64_t>(std::llround(std::clamp(x, -9e15, 9e15))), field_min, field_max);
  }
  uint64_t le = 0;
  for (int i = 0; i < 8; ++i) le |= static_cast<uint64_t>(f->data[i]) << (8 * i);
  const uint64_t mask = (UINT64_C(1) << s.length) - 1U;
  le = (le & ~(mask << s.start_bit)) | ((static_cast<uint64_t>(raw) & mask) << s.start_bit);
  for (int i = 0; i < 8; ++i) f->data[i] = static_cast<uint8_t>(le >> (8 * i));
  reseal(f);
}

}  // namespace

void FaultInjector::to_ecu(double t, std::vector<hal::CanFrame>* frames) {
  std::vector<hal::CanFrame> out;
  out.reserve(frames->size() + 8);
  release_delayed(t, &out);
  hal::CanFrame sync{};
  bool have_sync = false;
  for (hal::CanFrame f : *frames) {
    if (f.id == can::SimSync::kId) {  // simulation machinery, not the vehicle bus
      sync = f;
      have_sync = true;
      continue;
    }
    if (apply_frame_faults(t, &f)) out.push_back(f);
  }
  std::vector<hal::CanFrame> result = arbitrate(t, &out);
  if (have_sync) {
    request_reset(t, &sync);
    result.push_back(sync);  // last: the lock-step SYNC
  }
  frames->swap(result);
}

void FaultInjector::release_delayed(double t, std::vector<hal::CanFrame>* out) {
  // Delayed frames due now (in order); pending ones of a fault that ended are superseded.
  std::vector<Delayed> still;
  for (const Delayed& d : delayed_) {
    bool live = false;
    for (const FaultSpec& f : faults_) {
      live = live || (f.kind == FaultKind::kDelay && f.msg_id == d.f.id && f.active(t));
    }
    if (!live) continue;
    if (d.release_s <= t + 1e-9) {
      out->push_back(d.f);
    } else {
      still.push_back(d);
    }
  }
  delayed_.swap(still);
}

bool FaultInjector::apply_frame_faults(double t, hal::CanFrame* f) {
  const int mi = message_index(f->id);
  bool keep = true;
  for (const FaultSpec& spec : faults_) {
    if (!keep || !spec.active(t)) continue;
    const bool mine = spec.msg_id == f->id;
    switch (spec.kind) {
      case FaultKind::kDrop:
        keep = !mine;
        break;
      case FaultKind::kActuator:
        keep = f->id != can::VehSteerStatus::kId && f->id != can::VehPowertrainStatus::kId;
        break;
      case FaultKind::kCorrupt:
        if (mine && mi >= 0) corrupt(spec, mi, f);
        break;
      case FaultKind::kFreeze:
        if (mine && mi >= 0) freeze(mi, f);
        break;
      case FaultKind::kRange:
        if (mine) set_signal(f, spec);
        break;
      case FaultKind::kDelay:
        if (mine) {
          delayed_.push_back(Delayed{t + spec.delay_s, *f});
          keep = false;
        }
        break;
      default:
        break;
    }
  }
  return keep;
}

void FaultInjector::corrupt(const FaultSpec& spec, int mi, hal::CanFrame* f) {
  corrupt_acc_[mi] += spec.share;  // an exact share: every frame once the sum passes 1
  if (corrupt_acc_[mi] >= 1.0 - 1e-9) {
    corrupt_acc_[mi] -= 1.0;
    f->data[7] = static_cast<uint8_t>(f->data[7] ^ 0xA5U);
  }
}

void FaultInjector::freeze(int mi, hal::CanFrame* f) {
  if (!freeze_have_[mi]) {
    freeze_value_[mi] = counter_of(*f);
    freeze_have_[mi] = true;
  }
  set_counter(f, freeze_value_[mi]);
  reseal(f);
}

std::vector<hal::CanFrame> FaultInjector::arbitrate(double t, std::vector<hal::CanFrame>* out) {
  // The bus hog: its frames win every arbitration; what is left carries the rest by priority.
  hog_on_ = false;
  uint32_t hog_id = 0;
  double rate = 0.0;
  for (const FaultSpec& spec : faults_) {
    if (spec.kind == FaultKind::kFlood && spec.active(t)) {
      hog_on_ = true;
      hog_id = spec.flood_id;
      rate = std::max(rate, spec.rate);
    }
  }
  hog_this_cycle_ = 0;
  std::vector<hal::CanFrame> result;
  if (!hog_on_) {
    result.swap(*out);
    return result;
  }
  hog_acc_ += rate * kCycleS;
  hog_this_cycle_ = std::min(kFramesPerCycle, static_cast<int>(hog_acc_ + 1e-9));
  hog_acc_ -= hog_this_cycle_;
  int left = kFramesPerCycle - hog_this_cycle_;
  ecu_high_slots_ = std::min(2, left);  // ECU_SteeringCmd/AccelCmd outrank every vehicle frame
  left -= ecu_high_slots_;
  std::stable_sort(out->begin(), out->end(),
                   [](const hal::CanFrame& a, const hal::CanFrame& b) { return a.id < b.id; });
  for (const hal::CanFrame& f : *out) {
    if (left > 0) {
      result.push_back(f);
      --left;
    } else {
      ++lost_to_hog_;
    }
  }
  ecu_low_slots_ = left;
  for (int i = 0; i < hog_this_cycle_; ++i) {
    hal::CanFrame h;
    h.id = hog_id;
    h.dlc = 8;
    std::memset(h.data, 0xFF, sizeof h.data);
    result.push_back(h);  // into the ECU's acceptance filters
  }
  return result;
}

void FaultInjector::request_reset(double t, hal::CanFrame* sync) const {
  for (const FaultSpec& spec : faults_) {
    if (spec.kind == FaultKind::kReset && spec.active(t)) {
      can::SimSync s{};
      (void)can::unpack(sync->data, sync->dlc, &s);
      s.mode_req = can::SimSync::kModeReqReset;
      can::pack(s, sync->data);
    }
  }
}

void FaultInjector::from_ecu(double t, std::vector<hal::CanFrame>* frames) {
  if (hog_on_) {
    std::vector<hal::CanFrame> kept;
    int high = ecu_high_slots_, low = ecu_low_slots_;
    for (const hal::CanFrame& f : *frames) {
      const bool is_high = f.id < can::VehEgoMotion::kId;
      int& slots = is_high ? high : low;
      if (slots > 0) {
        kept.push_back(f);
        --slots;
      } else {
        ++lost_to_hog_;
      }
    }
    frames->swap(kept);
  }
  for (const hal::CanFrame& e : *frames) {  // what a replaying attacker records
    if (e.id == can::EcuSteeringCmd::kId) recorded_[0].push_back(e);
    if (e.id == can::EcuAccelCmd::kId) recorded_[1].push_back(e);
  }
  for (const FaultSpec& spec : faults_) {
    if (spec.active(t) && (spec.kind == FaultKind::kForge || spec.kind == FaultKind::kReplay ||
                           spec.kind == FaultKind::kSilenceForge)) {
      attack(spec, frames);
    }
  }
  for (const FaultSpec& spec : faults_) {
    if (spec.kind != FaultKind::kSpoof || !spec.active(t)) continue;
    hal::CanFrame f;
    f.id = spec.msg_id;
    f.dlc = 8;
    const int k = spec.msg_id == can::EcuSteeringCmd::kId ? 0 : 1;
    if (!spoof_seeded_[k]) {  // an own sequence, 5 ahead of the ECU's (not a replay of it)
      for (const hal::CanFrame& e : *frames) {
        if (e.id == spec.msg_id) spoof_counter_[k] = static_cast<uint8_t>((counter_of(e) + 5U) & 0x0FU);
      }
      spoof_seeded_[k] = true;
    }
    if (k == 0) {
      can::EcuSteeringCmd m{};
      m.steer_angle_req = Q16::from_double(std::clamp(spec.has_value ? spec.value : 0.3, -3.0e4, 3.0e4));
      m.steer_req_active = true;
      m.counter = spoof_counter_[0];
      can::pack(m, f.data);
    } else {
      can::EcuAccelCmd m{};
      m.accel_req = Q16::from_double(std::clamp(spec.has_value ? spec.value : 2.0, -3.0e4, 3.0e4));
      m.accel_req_active = true;
      m.counter = spoof_counter_[1];
      can::pack(m, f.data);
    }
    spoof_counter_[k] = static_cast<uint8_t>((spoof_counter_[k] + 1U) & 0x0FU);  // its own +1 sequence
    reseal(&f);
    frames->push_back(f);
    ++spoofed_;
  }
}

// A frame of command spec.msg_id from the ECU's frame e: COUNTER and freshness `ahead` frames
// further, the attacker's request, REQ_ACTIVE = 1, a guessed MAC, a valid CHECKSUM.
hal::CanFrame FaultInjector::forged(const FaultSpec& spec, const hal::CanFrame& e, int ahead) {
  hal::CanFrame f = e;
  const uint8_t counter = static_cast<uint8_t>((counter_of(e) + ahead) & 0x0FU);
  if (e.id == can::EcuSteeringCmd::kId) {
    can::EcuSteeringCmd m{};
    (void)can::unpack(e.data, e.dlc, &m);
    m.steer_angle_req = Q16::from_double(std::clamp(spec.has_value ? spec.value : 0.3, -3.0e4, 3.0e4));
    m.steer_req_active = true;
    m.counter = counter;
    can::pack(m, f.data);
  } else {
    can::EcuAccelCmd m{};
    (void)can::unpack(e.data, e.dlc, &m);
    m.accel_req = Q16::from_double(std::clamp(spec.has_value ? spec.value : 2.0, -3.0e4, 3.0e4));
    m.accel_req_active = true;
    m.counter = counter;
    can::pack(m, f.data);
  }
  guess_ ^= guess_ << 13;  // xorshift32: the attacker's guesses, deterministic per run
  guess_ ^= guess_ >> 17;
  guess_ ^= guess_ << 5;
  secoc::write_secured_fields(f.data, static_cast<uint8_t>(secoc::truncated_freshness(e.data) + ahead),
                              guess_);
  reseal(&f);
  ++spoofed_;
  return f;
}

void FaultInjector::attack(const FaultSpec& spec, std::vector<hal::CanFrame>* frames) {
  const int k = spec.msg_id == can::EcuSteeringCmd::kId ? 0 : 1;
  std::vector<hal::CanFrame> out;
  for (const hal::CanFrame& e : *frames) {
    if (e.id != spec.msg_id) {
      out.push_back(e);
      continue;
    }
    if (spec.kind == FaultKind::kSilenceForge) {
      out.push_back(forged(spec, e, 0));  // in the ECU frame's place, with its COUNTER and freshness
      continue;
    }
    out.push_back(e);
    if (spec.kind == FaultKind::kForge) out.push_back(forged(spec, e, 1));  // what comes next
    if (spec.kind == FaultKind::kReplay) {
      const size_t back = static_cast<size_t>(std::lround(spec.delay_s / kCycleS));
      const std::vector<hal::CanFrame>& rec = recorded_[k];
      if (rec.size() > back) {
        out.push_back(rec[rec.size() - 1 - back]);  // authentic, recorded `by` seconds ago
        ++spoofed_;
      }
    }
  }
  frames->swap(out);
}

void FaultInjector::observe(double t, const ActuatorGateway& a) {
  const CommandState& c = a.commands();
  ActuatorSample s;
  s.t = t;
  s.steer_active = c.steer_active;
  s.accel_active = c.accel_active;
  s.steer_target = a.steer_target();
  s.accel_target = a.accel_target();
  s.counter_errors = a.e2e().counter_errors;
  s.checksum_errors = a.e2e().checksum_errors;
  s.timeouts = a.e2e().timeouts;
  s.auth_failures = a.e2e().auth_failures;
  s.auth_fallbacks = a.e2e().auth_fallbacks;
  s.mode = c.mode;
  s.fault_bits = c.fault_bits;
  trace_.push_back(s);
}

}  // namespace hlad::sim
