#include "firmware/cycle/ecu.hpp"
#include "firmware/cycle/secured_links.hpp"

#include "hlad/can_codec.hpp"

namespace hlad::ecu {

namespace sv = hlad::supervisor;

namespace {

static_assert(can::EcuSteeringCmd::kHasE2E && can::EcuAccelCmd::kHasE2E && can::EcuStatus::kHasE2E,
              "the ECU's frames carry COUNTER/CHECKSUM");
static_assert(kMaxRxPerCycle >= 4 * (5 + 9 + 2), "RX bound: 4x the worst cycle's frames");
static_assert(can::EcuSteeringCmd::kSecured && can::EcuAccelCmd::kSecured && can::VehSteerStatus::kSecured &&
                  can::VehPowertrainStatus::kSecured,
              "the commands and the actuator status are authenticated (firmware/secoc)");
static_assert(kMaxSecuredRxPerCycle <= secoc::kMaxBatch, "one verification batch per cycle");
constexpr uint16_t kSyncPeriodCycles =
    static_cast<uint16_t>(ct::round_nonneg(params::kSecoc.sync_period / params::kControl.cycle_time));
static_assert(kSyncPeriodCycles >= 1U && kSyncPeriodCycles * 10U == can::EcuFreshnessSync::kPeriodMs,
              "the sync frame's period is the DBC's");
static_assert(sv::kObjectSlots <= decision::kMaxObjects, "every object slot fits the decision's list");
// A heading across the road above which a car off its lane centre is changing lanes: half the
// 0.04-0.09 rad of the scenarios' lane changes at the line, four times lane keeping's largest.
const Radians kResumeYaw = Radians::from_double(0.02);
// The lateral control runs in active and degraded only, which the mode machine enters only with
// valid fault-class inputs: the ego motion and pose the steering needs are valid there.
static_assert(sv::kChecks[sv::kEgoMotion].loss == sv::Loss::kFault &&
                  sv::kChecks[sv::kEgoPose].loss == sv::Loss::kFault,
              "driving modes imply a valid ego motion and pose");

// Length, E2E and counter facts of one frame (the message's signals are added by the caller).
template <typename M>
bool decode(const hal::CanFrame& f, M* out, sv::FrameFacts* facts, uint32_t id = M::kId) {
  facts->dlc = f.dlc;
  if (f.dlc != M::kLength) {
    return false;
  }
  const can::DecodeStatus st = can::unpack(f.data, f.dlc, out);
  facts->checksum_ok = can::e2e_checksum_ok(id, f.data, f.dlc);
  facts->codec_in_range = st == can::DecodeStatus::kOk;
  facts->counter = out->counter;
  return st != can::DecodeStatus::kBadLength;
}

// The object slots' frames: VEH_ObjMotion_k and VEH_ObjInfo_k have one signal layout for every
// slot k and differ only in their ids (the DBC; test_can_codec decodes every slot's frames alike),
// so slot 0's decoders serve all four slots, with the frame's own id in the E2E check.
using ObjMotion = can::VehObjMotion0;
using ObjInfo = can::VehObjInfo0;
constexpr uint32_t kObjMotionIds[] = {can::VehObjMotion0::kId, can::VehObjMotion1::kId,
                                      can::VehObjMotion2::kId, can::VehObjMotion3::kId};
constexpr uint32_t kObjInfoIds[] = {can::VehObjInfo0::kId, can::VehObjInfo1::kId, can::VehObjInfo2::kId,
                                    can::VehObjInfo3::kId};
static_assert(sizeof kObjMotionIds / sizeof kObjMotionIds[0] == sv::kObjectSlots &&
                  sizeof kObjInfoIds / sizeof kObjInfoIds[0] == sv::kObjectSlots,
              "one motion and one info frame per object slot");
// Slot k's motion frame is 0x200 + 2k, its info frame the next id: the slot and the frame by
// arithmetic on the id (on_object_frame).
constexpr bool object_ids_interleaved() {
  for (int k = 0; k < sv::kObjectSlots; ++k) {
    if (kObjMotionIds[k] != kObjMotionIds[0] + 2U * static_cast<uint32_t>(k) ||
        kObjInfoIds[k] != kObjMotionIds[k] + 1U) {
      return false;
    }
  }
  return true;
}
static_assert(object_ids_interleaved(), "the object slots' ids: motion 0x200 + 2k, info 0x201 + 2k");
template <typename A, typename B>
constexpr bool same_frame_shape() {
  return sizeof(A) == sizeof(B) && A::kLength == B::kLength && A::kHasE2E == B::kHasE2E &&
         A::kSecured == B::kSecured && A::kTimeoutMs == B::kTimeoutMs;
}
static_assert(same_frame_shape<ObjMotion, can::VehObjMotion1>() &&
                  same_frame_shape<ObjMotion, can::VehObjMotion2>() &&
                  same_frame_shape<ObjMotion, can::VehObjMotion3>() &&
                  same_frame_shape<ObjInfo, can::VehObjInfo1>() &&
                  same_frame_shape<ObjInfo, can::VehObjInfo2>() &&
                  same_frame_shape<ObjInfo, can::VehObjInfo3>(),
              "the object slots' frames share slot 0's shape");

// An object slot's motion or info frame into a staged copy of the slot: the caller keeps it only
// when the frame is accepted.
bool decode_obj_motion(const hal::CanFrame& f, Ecu::ObjectSlot* slot, sv::FrameFacts* facts) {
  ObjMotion m{};
  const bool ok = decode(f, &m, facts, f.id);
  facts->occupied = m.valid;
  facts->signal[0] = m.dx;
  facts->signal[1] = m.dy;
  facts->signal[2] = m.vx;
  slot->dx = m.dx;
  slot->dy = m.dy;
  slot->v_x = m.vx;
  slot->motion_track = m.track_id;
  slot->valid = m.valid;
  return ok;
}

bool decode_obj_info(const hal::CanFrame& f, Ecu::ObjectSlot* slot, sv::FrameFacts* facts) {
  ObjInfo m{};
  const bool ok = decode(f, &m, facts, f.id);
  facts->occupied = m.track_id != 0U;
  facts->signal[0] = m.yaw_rate;
  facts->signal[1] = m.length;
  facts->signal[2] = m.width;
  slot->yaw_rate = fixed_cast<RadiansPerSecond>(m.yaw_rate);
  slot->length = m.length;
  slot->width = m.width;
  slot->info_track = m.track_id;
  return ok;
}

// M packed with the next alive counter (the CHECKSUM is written by send_e2e).
template <typename M>
hal::CanFrame packed(M msg, uint8_t* counter) {
  msg.counter = *counter;
  *counter = static_cast<uint8_t>((*counter + 1U) & 0x0FU);
  hal::CanFrame f;
  f.id = M::kId;
  f.dlc = M::kLength;
  can::pack(msg, f.data);
  return f;
}

// Seals the CHECKSUM (E2E, over the MAC too) and sends; true when the port took the frame.
bool send_e2e(hal::CanPort& port, hal::CanFrame* f) {
  can::e2e_seal(f->id, f->data, f->dlc);
  return port.send(*f) == hal::CanStatus::kOk;
}

bool driving(sv::Mode mode) {
  return mode == sv::Mode::kActive || mode == sv::Mode::kDegraded;
}

}  // namespace

hal::CanStatus Ecu::install_filters(hal::CanPort& port) {
  // SIM_Sync; ego motion + pose (0x110-0x111); lane info + model (0x120-0x121); actuator status and its
  // freshness sync (0x130-0x132); objects (0x200-0x207).
  static const hal::CanFilter kFilters[] = {
      {can::SimSync::kId, hal::kCanStdIdMask},
      {can::VehEgoMotion::kId, 0x7FEU},
      {can::VehLaneInfo::kId, 0x7FEU},
      {can::VehSteerStatus::kId, 0x7FEU},
      {can::VehFreshnessSync::kId, hal::kCanStdIdMask},
      {can::VehObjMotion0::kId, 0x7F8U},
  };
  static_assert(can::VehEgoPose::kId == (can::VehEgoMotion::kId | 1U), "0x110/0x111 share a filter");
  static_assert(can::VehLaneModel::kId == (can::VehLaneInfo::kId | 1U), "0x120/0x121 share a filter");
  static_assert(can::VehPowertrainStatus::kId == (can::VehSteerStatus::kId | 1U),
                "0x130/0x131 share a filter");
  static_assert(can::VehObjInfo3::kId == can::VehObjMotion0::kId + 7U, "objects share a filter");
  return port.set_filters(kFilters, static_cast<int>(sizeof(kFilters) / sizeof(kFilters[0])));
}

void Ecu::configure(const Config& c) {
  config_ = c;
  monitor_.configure(c.supervisor);
  modes_.configure(c.supervisor);
  limiter_.configure(c.supervisor);
  ego_kappa_.configure(c.aggressiveness);
  tracks_.configure(c.aggressiveness);
  lateral_.configure(LateralSpeedParams{});
  decider_.configure(c.decision);
  // A parameter set the steering refuses keeps the ECU in init (no request ever active).
  config_valid_ = steering_.configure(c.steering) == steering::Status::kOk;
  near_path_.configure(c.lane_path);
  ego_est_.configure(vehicle::make_params(params::kVehicle), c.supervisor.cycle_time);
  coast_.configure(c.supervisor.track_coast_cycles, c.supervisor.cycle_time);
  mrm_.configure(c.supervisor.degraded_stop_cycles);
  reset();
}

secoc::SlotCheck Ecu::provision(const secoc::KeySlot& slot) {
  const secoc::SlotCheck check = secoc::check_slot(slot);
  key_valid_ = check == secoc::SlotCheck::kOk;
  if (key_valid_) {
    cmac_.configure(secoc::slot_key(slot));
  } else {
    cmac_.reset();
  }
  const secoc::Cmac* key = key_valid_ ? &cmac_ : nullptr;
  secoc_tx_.configure(secoc::TxParams{key, key_valid_ ? uint64_t{slot.epoch} << 32 : 0U, kSyncPeriodCycles});
  secoc_rx_.configure(status_receiver(key));
  status_.key_valid = key_valid_;
  return check;
}

void Ecu::reset() {
  monitor_.reset();
  modes_.reset();
  limiter_.reset();
  ego_kappa_.reset();
  tracks_.reset();
  lateral_.reset();
  decider_.reset();
  steering_.reset();
  near_path_.reset();
  ego_est_.reset();
  coast_.reset();
  mrm_.reset();
  v_hold_ = MetersPerSecond::zero();
  engaged_cycles_ = UINT16_MAX;  // power-up: the first engagement starts on a lane centre
  in_ = Latest{};
  in_.lanes = config_.road.lanes;
  status_ = Status{};
  status_.key_valid = key_valid_;
  decision_in_ = decision::Inputs{};  // every object entry invalid
  // The TX alive counters run on through a reset: the frame streams did not restart, and a
  // receiver checking +1 mod 16 must not see a jump when the simulator restarts a scenario.
  backlog_ = false;
  tx_failed_last_ = false;
}

// ---- receiving --------------------------------------------------------------------------------

void Ecu::receive_all(hal::CanPort& port, uint64_t now_us) {
  status_.rx_frames = 0;
  staged_count_ = 0;
  backlog_ = true;  // unless the port runs dry before the bound: frames may still be pending
  for (int i = 0; i < kMaxRxPerCycle; ++i) {  // bounded: the rest waits for the next cycle
    hal::CanFrame f;
    if (port.receive(&f) != hal::CanStatus::kOk) {
      backlog_ = false;
      break;
    }
    ++status_.rx_frames;
    on_frame(f, now_us);
  }
  verify_staged(now_us);
}

void Ecu::stage_secured(const hal::CanFrame& f, uint64_t now_us) {
  if (staged_count_ < kMaxSecuredRxPerCycle) {
    staged_[staged_count_++] = f;
  } else {
    on_secured_frame(f, false, now_us);  // beyond the cycle's capacity: rejected unverified
  }
}

// One batch: the MACs of the cycle's actuator status frames, two per AES call; then each frame,
// in arrival order, goes to its check row with the verdict.
void Ecu::verify_staged(uint64_t now_us) {
  const hal::CanFrame* frames[kMaxSecuredRxPerCycle];
  secoc::Verdict verdicts[kMaxSecuredRxPerCycle];
  for (int i = 0; i < staged_count_; ++i) frames[i] = &staged_[i];
  secoc_rx_.verify(frames, staged_count_, verdicts, kRxMacCallsPerCycle);
  for (int i = 0; i < staged_count_; ++i) {
    on_secured_frame(staged_[i], verdicts[i] == secoc::Verdict::kAuthentic, now_us);
  }
  staged_count_ = 0;
}

bool Ecu::lane_info_consistent(const can::VehLaneInfo& d, const road::Lanes& lanes) const {
  if (d.lane_index >= d.lane_count) {
    return false;  // a lane that does not exist
  }
  // The camera's lane is the one the decision's lanes put its centre in: the decision never
  // targets a lane by an index the camera does not share.
  if (road::lane_of(lanes, d.lane_centre_y) != d.lane_index) {
    return false;
  }
  if (!in_.lane_seen || !monitor_.valid(sv::kLaneInfo) || d.lane_index == in_.lane_index) {
    return true;  // nothing to compare with (start-up, after a loss): this frame is the reference
  }
  // A new lane: one lane over, its centre one lane width over in the same direction, and the CG
  // near the line between the two lanes.
  const int step = static_cast<int>(d.lane_index) - static_cast<int>(in_.lane_index);
  const Meters moved = d.lane_centre_y - in_.lane_centre_y;
  const Meters expected = step > 0 ? in_.lane_width : -in_.lane_width;
  const Meters line = (d.lane_centre_y + in_.lane_centre_y).div_int(2);
  const Meters band = Meters::from_double(sv::kLaneJumpBand);
  return (step == 1 || step == -1) && abs(moved - expected) <= band && abs(in_.y - line) <= band;
}

bool Ecu::accept(sv::Msg m, const sv::FrameFacts& facts, bool decoded, uint64_t now_us) {
  if (monitor_.on_frame(m, facts, now_us) != sv::Verdict::kAccepted) {
    ++status_.rx_rejected;
    return false;
  }
  return decoded;
}

void Ecu::on_frame(const hal::CanFrame& f, uint64_t now_us) {
  if (f.id == can::SimSync::kId) {
    on_sync(f);
    return;
  }
  // The object list (VEH_ObjMotion_k and VEH_ObjInfo_k for each slot k) by its id range.
  const bool object = f.id - kObjMotionIds[0] < 2U * sv::kObjectSlots;
  const bool known = object ? on_object_frame(f, now_us) : on_vehicle_frame(f, now_us);
  if (!known) {
    ++status_.rx_unknown;  // not ours (the filters normally keep these out)
  }
}

// SIM_Sync with MODE_REQ = 1: the simulator restarts the scenario, the ECU starts again from init.
void Ecu::on_sync(const hal::CanFrame& f) {
  can::SimSync s{};
  if (can::unpack(f.data, f.dlc, &s) == can::DecodeStatus::kOk && s.mode_req == can::SimSync::kModeReqReset) {
    const uint32_t rejected = status_.rx_rejected;
    reset();
    status_.rx_rejected = rejected;
    status_.reset_requested = true;
  }
}

// The ego vehicle's frames; false when f is none of them.
bool Ecu::on_vehicle_frame(const hal::CanFrame& f, uint64_t now_us) {
  sv::FrameFacts facts;
  switch (f.id) {
    case can::VehEgoMotion::kId: {
      can::VehEgoMotion d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.vx;
      facts.signal[1] = d.yaw_rate;
      facts.signal[2] = d.yaw;
      if (accept(sv::kEgoMotion, facts, ok, now_us)) {
        in_.v_x = d.vx;
        in_.yaw_rate = fixed_cast<RadiansPerSecond>(d.yaw_rate);
        in_.yaw = fixed_cast<Radians>(d.yaw);
      }
      return true;
    }
    case can::VehEgoPose::kId: {
      can::VehEgoPose d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.pos_x;
      facts.signal[1] = d.pos_y;
      if (accept(sv::kEgoPose, facts, ok, now_us)) {
        in_.x = d.pos_x;
        in_.y = d.pos_y;
      }
      return true;
    }
    case can::VehLaneInfo::kId: {
      can::VehLaneInfo d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.lane_centre_y;
      facts.signal[1] = d.lane_width;
      facts.signal[2] = Q16::from_int(d.lane_index);
      facts.signal[3] = Q16::from_int(d.lane_count);
      facts.signal[4] = d.speed_limit;
      const road::Lanes bus_lanes = road::from_camera(config_.road.lanes, d.lane_count, d.lane_width);
      facts.consistent = lane_info_consistent(d, bus_lanes);
      if (accept(sv::kLaneInfo, facts, ok, now_us)) {
        in_.lane_centre_y = d.lane_centre_y;
        in_.lane_width = d.lane_width;
        in_.lane_index = d.lane_index;
        in_.lanes = bus_lanes;
        in_.speed_limit = d.speed_limit;
        in_.lane_seen = true;
      }
      return true;
    }
    case can::VehLaneModel::kId: {
      can::VehLaneModel d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.lane_offset;
      facts.signal[1] = d.lane_heading;
      facts.signal[2] = d.lane_curvature;
      facts.signal[3] = Q16::from_int(d.lane_curv_rate);
      if (accept(sv::kLaneModel, facts, ok, now_us)) {
        in_.lane_offset = d.lane_offset;
        in_.lane_heading = fixed_cast<Radians>(d.lane_heading);
        in_.lane_curvature_per_km = d.lane_curvature;
        in_.lane_curv_rate_per_km2 = d.lane_curv_rate;
        in_.lane_model_seen = true;
      }
      return true;
    }
    case can::VehSteerStatus::kId:
    case can::VehPowertrainStatus::kId:
      stage_secured(f, now_us);
      return true;
    case can::VehFreshnessSync::kId: {
      can::VehFreshnessSync d{};
      // unpack checks the length; every field spans its raw range, so that is all it refuses
      if (can::unpack(f.data, f.dlc, &d) == can::DecodeStatus::kOk &&
          can::e2e_checksum_ok(f.id, f.data, f.dlc)) {
        secoc_rx_.on_sync(uint64_t{d.freshness_lo} | (uint64_t{d.freshness_hi} << 24));
      }
      return true;
    }
    default:
      return false;
  }
}

// The actuator status after its SecOC verdict (authentic false: rejected by the check row).
void Ecu::on_secured_frame(const hal::CanFrame& f, bool authentic, uint64_t now_us) {
  sv::FrameFacts facts;
  facts.authentic = authentic;
  if (f.id == can::VehSteerStatus::kId) {
    can::VehSteerStatus d{};
    const bool ok = decode(f, &d, &facts);
    facts.signal[0] = d.steer_angle;
    if (accept(sv::kSteerStatus, facts, ok, now_us)) {
      in_.steer_angle = fixed_cast<Radians>(d.steer_angle);
      in_.steer_available = d.steer_available;
      in_.steer_fault = d.steer_fault;
    }
  } else {
    can::VehPowertrainStatus d{};
    const bool ok = decode(f, &d, &facts);
    facts.signal[0] = d.ax_meas;
    if (accept(sv::kPowertrainStatus, facts, ok, now_us)) {
      in_.a_meas = d.ax_meas;
      in_.pt_available = d.pt_available;
      in_.pt_fault = d.pt_fault;
    }
  }
}

// Object slot k's frames (VEH_ObjMotion_k, VEH_ObjInfo_k); false when f is none of them.
bool Ecu::on_object_frame(const hal::CanFrame& f, uint64_t now_us) {
  const uint32_t i = f.id - kObjMotionIds[0];
  if (i >= 2U * sv::kObjectSlots) {
    return false;
  }
  const int k = static_cast<int>(i >> 1U);
  const bool motion = (i & 1U) == 0U;
  sv::FrameFacts facts;
  ObjectSlot slot = in_.obj[k];
  const bool ok = motion ? decode_obj_motion(f, &slot, &facts) : decode_obj_info(f, &slot, &facts);
  const sv::Msg m = static_cast<sv::Msg>((motion ? sv::kObjMotion0 : sv::kObjInfo0) + k);
  if (accept(m, facts, ok, now_us)) {
    slot.motion_seq = static_cast<uint8_t>(slot.motion_seq + (motion ? 1U : 0U));
    in_.obj[k] = slot;
  }
  return true;
}

// ---- the cycle --------------------------------------------------------------------------------

void Ecu::step(hal::CanPort& port, uint64_t now_us) {
  status_.reset_requested = false;
  receive_all(port, now_us);
  monitor_.update(now_us);
  const sv::Mode mode = update_mode();
  estimate_ego();
  estimate_kappa(now_us);
  const sv::Requests nominal = drive(mode);
  limit_outputs(mode, nominal);
  report(port, mode, now_us);
  send_all(port);
}

bool Ecu::actuators_ok() const {
  return steering_applied() && in_.pt_available && !in_.pt_fault;
}

// The mode machine on this cycle's validity (only reset() enters init); the time outside active
// for the controlled stop.
sv::Mode Ecu::update_mode() {
  sv::ModeInputs mi{};
  const bool configured = config_valid_ && key_valid_;  // without both nothing may move the car
  mi.fault_class_ok = monitor_.class_ok(sv::Loss::kFault) && configured;
  mi.degraded_class_ok = monitor_.class_ok(sv::Loss::kDegraded) && actuators_ok() && configured;
  const sv::Mode mode = modes_.step(mi);
  // A steering actuator that reports it does not apply the requests leaves the lateral path out of
  // the ECU's hands: the stop starts at once (docs/model.md, "Minimal-risk manoeuvres").
  const bool steering_lost = monitor_.valid(sv::kSteerStatus) && !steering_applied();
  status_.controlled_stop = mrm_.step(mode) || (mode != sv::Mode::kInit && steering_lost);
  return mode;
}

// The host's best estimate: the measurements where valid, the rest predicted (minimal_risk.hpp).
void Ecu::estimate_ego() {
  sv::EgoMeasurement m{};
  m.motion_valid = monitor_.valid(sv::kEgoMotion);
  m.pose_valid = monitor_.valid(sv::kEgoPose);
  m.steer_valid = monitor_.valid(sv::kSteerStatus);
  m.powertrain_valid = monitor_.valid(sv::kPowertrainStatus);
  m.measured = vehicle::State{in_.v_x, in_.yaw, in_.x, in_.y};
  m.delta_meas = in_.steer_angle;
  m.a_meas = in_.a_meas;
  m.delta_cmd = status_.delta_cmd;
  m.a_cmd = status_.a_cmd;
  (void)ego_est_.step(m);
  status_.ego_estimated = !(m.motion_valid && m.pose_valid);
}

// kappa of the ego and of every occupied, consistent object slot; the object list the decision
// sees: the measured slots, and the lost ones coasted for track_coast.
void Ecu::estimate_kappa(uint64_t now_us) {
  if (monitor_.valid(sv::kEgoMotion)) {
    status_.kappa_ego = ego_kappa_.step(in_.v_x, in_.yaw_rate);
  }
  const vehicle::State& ego = ego_est_.state();
  tracks_.begin_cycle();
  for (int k = 0; k < sv::kObjectSlots; ++k) {
    const ObjectSlot& o = in_.obj[k];
    const bool sound = monitor_.valid(static_cast<sv::Msg>(sv::kObjMotion0 + k)) &&
                       monitor_.valid(static_cast<sv::Msg>(sv::kObjInfo0 + k));
    const bool usable = sound && o.valid && o.motion_track != 0U && o.motion_track == o.info_track;
    status_.track_id[k] = usable ? o.motion_track : 0U;
    status_.kappa_track[k] = usable ? tracks_.update(o.motion_track, o.v_x, o.yaw_rate) : Q16::zero();
    if (usable) {
      sv::CoastedTrack t{};
      t.x = ego.x + o.dx;  // relative ground-frame offsets (CAN contract)
      t.y = ego.y + o.dy;
      t.v_x = o.v_x;
      t.length = o.length;
      t.width = o.width;
      t.kappa = status_.kappa_track[k];
      t.track_id = o.motion_track;
      t.v_y = lateral_.step(k, LateralSpeedInput{o.motion_track, o.motion_seq, t.y}, now_us);
      coast_.live(k, t);
    } else if (sound) {
      lateral_.clear(k);
      coast_.clear(k);  // an empty slot by sound frames: the object has left
    } else {
      lateral_.clear(k);
      coast_.lost(k);  // coasted at its last Y: its lateral speed is not known any more
    }
  }
  tracks_.end_cycle();
  status_.coasting = 0;
  for (int k = 0; k < sv::kObjectSlots; ++k) {
    const sv::CoastedTrack& t = coast_.track(k);
    bool seen_elsewhere = false;  // the sensor re-reported the same track in another slot
    for (int j = 0; j < sv::kObjectSlots; ++j) {
      seen_elsewhere =
          seen_elsewhere || (j != k && coast_.track(j).live && coast_.track(j).track_id == t.track_id);
    }
    if (t.valid && !t.live && seen_elsewhere) {
      coast_.clear(k);
    } else if (t.valid && !t.live) {
      ++status_.coasting;
    }
  }
}

// Outside active a change in progress completes, or aborts to the origin lane when the safe-gap
// rule fails in the target lane and holds in the origin lane, against every known vehicle there
// (docs/model.md, "Minimal-risk manoeuvres"). The decision's own abort rule then checks that the
// host can still stop behind the origin-lane leader.
bool Ecu::abort_by_gap_rule() const {
  // GCOVR_EXCL_BR_START: in a lane change the decision is its direction, never 0 (Decider::step)
  if (status_.lc_state != static_cast<uint8_t>(decision::LcState::kLaneChange) || status_.decision == 0) {
    // GCOVR_EXCL_BR_STOP
    return false;
  }
  const vehicle::State& ego = ego_est_.state();
  const Meters width = in_.lanes.lane_width;
  const Meters half_lane = width.div_int(2);
  const Meters origin_y = status_.decision < 0 ? status_.y_target - width : status_.y_target + width;
  bool target_ok = true;
  bool origin_ok = true;
  for (int k = 0; k < sv::kObjectSlots; ++k) {
    const sv::CoastedTrack& t = coast_.track(k);
    if (!t.valid) {
      continue;
    }
    const Meters half_l = (config_.decision.default_length + t.length).div_int(2);
    const bool ok = decision::gap_safe(config_.decision, ego.x, ego.v_x, t.x, t.v_x, half_l);
    if (!ok && abs(t.y - status_.y_target) < half_lane) {
      target_ok = false;
    } else if (!ok && abs(t.y - origin_y) < half_lane) {
      origin_ok = false;
    }
  }
  return !target_ok && origin_ok;
}

// On the first driving cycle after an engagement off the lane centre (the ECU restarted during a
// lane change): a car heading away from its nearest lane centre, towards the neighbour lane, is
// making a lane change; the decision takes it over and completes or aborts it by its rules
// instead of starting from lane keeping next to the leader it was leaving.
void Ecu::resume_manoeuvre(const vehicle::State& ego) {
  if (engaged_cycles_ != 0U) {
    return;
  }
  const road::Lanes& lanes_now = in_.lanes;
  const Meters centre = road::nearest_lane_centre(lanes_now, ego.y);
  const bool leaving = (ego.y > centre && ego.yaw > kResumeYaw) || (ego.y < centre && ego.yaw < -kResumeYaw);
  if (leaving) {
    decider_.resume_change(ego.yaw > Radians::zero() ? int8_t{-1} : int8_t{1},
                           road::lane_of(lanes_now, centre));
  }
}

// The nominal requests: in active, degraded and fault (on the best estimate) the decision (one
// slice) and the lateral control; otherwise none, and Y_N settles on the lane the car is in.
sv::Requests Ecu::drive(sv::Mode mode) {
  sv::Requests nominal{Radians::zero(), MetersPerSecond2::zero(), true, false};
  Meters y_target = status_.y_target;
  const vehicle::State& ego = ego_est_.state();
  if (mode == sv::Mode::kActive) {
    v_hold_ = ego.v_x;
  }
  // GCOVR_EXCL_BR_START: fault follows active or degraded, which need a seeded estimate
  if (driving(mode) || (mode == sv::Mode::kFault && ego_est_.seeded())) {
    // GCOVR_EXCL_BR_STOP
    resume_manoeuvre(ego);
    const decision::Outputs dout = decider_.step(decision_inputs(mode));
    y_target = dout.y_target;
    // Longitudinal control: the game's a_x, capped by the speed governor so v_x settles at v_max;
    // outside active, once no change is in progress, at the speed the ECU had when it left active
    // (held, not raised). A change in progress keeps the game's a_x: completing it in front of
    // the neighbour may need the speed.
    const bool hold = mode != sv::Mode::kActive && dout.lc_state == 0U;
    const MetersPerSecond v_cap = hold ? min(speed_limit(), v_hold_) : speed_limit();
    nominal.a_x = min(dout.a_x, (v_cap - ego.v_x) * config_.road.governor_gain);
    status_.decision = dout.alpha;
    status_.lc_state = dout.lc_state;
    status_.apf_risk = dout.apf_risk;
    status_.trigger = dout.trigger;
    nominal.delta_f = steer(y_target, mode == sv::Mode::kFault || status_.controlled_stop);
  } else {
    y_target = road::nearest_lane_centre(in_.lanes, in_.y);
    near_path_.settle_at(in_.y);  // re-engaging starts from where the car is (no stale transition)
    // Off its lane centre the car is in the middle of a manoeuvre (a reset during a lane change).
    const bool off_centre = abs(in_.y - y_target) > config_.decision.lc_done_tol;
    engaged_cycles_ = off_centre ? uint16_t{0} : uint16_t{UINT16_MAX};
    status_.decision = 0;
    status_.lc_state = 0;
    status_.apf_risk = Q16::zero();
    status_.trigger = false;
  }
  status_.y_target = y_target;
  status_.delta_req = nominal.delta_f;
  status_.a_req = nominal.a_x;
  return nominal;
}

// The decision's view of the held data: the ego state and the usable object slots (entries
// beyond the slots stay invalid from reset()).
const decision::Inputs& Ecu::decision_inputs(sv::Mode mode) {
  decision::Inputs& di = decision_in_;
  di.ego = ego_est_.state();
  di.ego_kappa = status_.kappa_ego;
  for (int i = 0; i < sv::kObjectSlots; ++i) {
    const sv::CoastedTrack& t = coast_.track(i);
    decision::VehicleObs& ob = di.objects[i];
    ob = decision::VehicleObs{};
    ob.valid = t.valid;
    if (ob.valid) {
      ob.x = t.x;
      ob.y = t.y;
      ob.v_x = t.v_x;
      ob.yaw = Radians::zero();  // the object list carries no heading: along the road
      ob.v_y = t.v_y;
      ob.kappa = t.kappa;
      ob.length = t.length;
      ob.width = t.width;
      ob.track_id = t.track_id;
    }
  }
  di.lanes = in_.lanes;
  // GCOVR_EXCL_BR_START: the decision runs only after driving, which needs the lane info (init -> active)
  di.speed_limit = in_.lane_seen ? in_.speed_limit : MetersPerSecond::zero();
  // GCOVR_EXCL_BR_STOP
  di.lane_change_inhibited = mode != sv::Mode::kActive;
  status_.abort_requested = mode != sv::Mode::kActive && abort_by_gap_rule();
  di.abort_change = status_.abort_requested;
  return di;
}

// The lateral control towards the decision's lane centre, reached along the near point's path
// with its feedforward; an abort goes straight back, a change continued while the car brakes to
// a stop goes straight on, and so does a change decided right after an engagement: the car
// may already be on its way across (a reset during a lane change), and a slow path from where it
// is would first take its lateral speed away (docs/model.md, "Minimal-risk manoeuvres").
Radians Ecu::steer(Meters y_target, bool stopping) {
  const vehicle::State& ego = ego_est_.state();
  steering::Inputs si{};
  si.y = ego.y;
  si.yaw = ego.yaw;
  si.v_x = ego.v_x;
  const bool fresh = engaged_cycles_ < config_.lane_path.full_cycles;
  if (engaged_cycles_ < UINT16_MAX) {
    ++engaged_cycles_;
  }
  // A change continued while braking to a stop (fault, controlled stop) goes straight to its centre
  // too: the path is timed for a car at speed, and the stop can end the motion before the path
  // ends, across the line, while its feedforward grows as 1/v_x^2.
  si.y_target = near_path_.step(
      y_target, status_.lc_state == static_cast<uint8_t>(decision::LcState::kAbort) ||
                    (fresh && status_.lc_state != 0U) || (stopping && status_.lc_state != 0U));
  // The lane's curve from the lane camera while its model is valid (else the straight-road law):
  // the curvature and the CG's distance to the inner edge of the lane the near point follows, its
  // path's (docs/model.md, "Road geometry"): the camera's own lane steps a lane width at the line
  // in a change, and so would the tangent point.
  if (monitor_.valid(sv::kLaneModel) && monitor_.valid(sv::kLaneInfo)) {
    si.kappa_per_km = in_.lane_curvature_per_km;
    si.kappa_rate_per_km2 = in_.lane_curv_rate_per_km2;
    const Meters half = in_.lane_width.div_int(2);
    si.inner_edge =
        in_.lane_curvature_per_km > Q16::zero() ? si.y_target + half - ego.y : ego.y - si.y_target + half;
  }
  // The lane path's feedforward on top of the preview law (docs/model.md, "Lane-change path").
  return steering_.step(si).delta_f + near_path_.feedforward(ego.v_x);
}

// Mode arbitration, then the output limits (last).
void Ecu::limit_outputs(sv::Mode mode, const sv::Requests& nominal) {
  const sv::Requests req = sv::arbitrate(config_.supervisor, mode, nominal, status_.controlled_stop);
  if (!req.active) {
    limiter_.track(in_.steer_angle, in_.a_meas);  // init: bumpless engagement
  }
  sv::LimiterInputs li{};
  li.req = req;
  li.v_x = ego_est_.state().v_x;  // the best speed estimate
  const sv::LimiterOutputs lo = limiter_.step(li);
  status_.delta_cmd = req.active ? lo.delta_f : Radians::zero();
  status_.a_cmd = req.active ? lo.a_x : MetersPerSecond2::zero();
  status_.cmd_active = req.active;
  status_.delta_bound = lo.delta_bound;
  status_.delta_limited = req.active && lo.delta_limited;
  status_.a_limited = req.active && lo.a_limited;
  status_.delta_limited_cycles += status_.delta_limited ? 1U : 0U;
  status_.a_limited_cycles += status_.a_limited ? 1U : 0U;
}

// The cycle's status: FAULT_BITS (invalid messages, then conditions) and the mode.
void Ecu::report(const hal::CanPort& port, sv::Mode mode, uint64_t now_us) {
  uint16_t bits = monitor_.invalid_bits();
  if (!actuators_ok()) {
    bits = static_cast<uint16_t>(bits | sv::kFaultActuator);
  }
  if (tx_failed_last_ || port.bus_state() == hal::BusState::kBusOff) {
    bits = static_cast<uint16_t>(bits | sv::kFaultCanBus);
  }
  if (backlog_) {
    bits = static_cast<uint16_t>(bits | sv::kFaultRxBacklog);
  }
  status_.fault_bits = bits;
  // The hazard lights while a minimal-risk manoeuvre runs: fault, the controlled stop, or an
  // actuator that does not apply the commands (docs/model.md, "Minimal-risk manoeuvres").
  status_.hazard_req =
      mode == sv::Mode::kFault || status_.controlled_stop || (mode == sv::Mode::kDegraded && !actuators_ok());
  status_.mode = mode;
  status_.previous_mode = modes_.previous();
  status_.mode_transitions = modes_.transitions();
  status_.mode_changed = modes_.changed();
  status_.cycle_load = cycle_load_;
  status_.config_valid = config_valid_;
  status_.key_valid = key_valid_;
  const secoc::RxStats& a = secoc_rx_.stats();
  status_.rx_not_authentic = a.stale + a.mac_mismatch + a.over_budget;
  status_.now_us = now_us;
  ++status_.cycle;
}

void Ecu::send_all(hal::CanPort& port) {
  can::EcuSteeringCmd steer{};
  steer.steer_angle_req = fixed_cast<Q16>(status_.delta_cmd);
  steer.steer_req_active = status_.cmd_active;
  can::EcuAccelCmd accel{};
  accel.accel_req = status_.a_cmd;
  accel.accel_req_active = status_.cmd_active;
  can::EcuStatus st{};
  st.mode = static_cast<uint8_t>(status_.mode);
  st.decision = status_.decision;
  st.lc_state = status_.lc_state;
  st.kappa_ego = status_.kappa_ego;
  st.fault_bits = status_.fault_bits;
  st.cycle_load = status_.cycle_load;
  st.target_y = status_.y_target;  // ground-frame Y of the target lane centre
  st.hazard_req = status_.hazard_req;

  // Both commands authenticated in one AES call. Three frames per cycle, as many as bxCAN has
  // transmit mailboxes: when the freshness sync is due and the status is the one last sent (the
  // vehicle holds it), ECU_FreshnessSync takes the status's place, before the commands.
  hal::CanFrame steer_f = packed(steer, &tx_counter_steer_);
  hal::CanFrame accel_f = packed(accel, &tx_counter_accel_);
  secoc_tx_.protect2(&steer_f, can::EcuSteeringCmd::kDataId, &accel_f, can::EcuAccelCmd::kDataId);
  uint8_t status_bytes[8];
  can::pack(st, status_bytes);  // COUNTER 0: the content only
  bool same = status_sent_once_;
  for (int i = 0; i < 8; ++i) same = same && status_bytes[i] == last_status_[i];
  sync_pending_ = sync_pending_ || secoc_tx_.sync_due();
  const bool sync_now = sync_pending_ && same;
  const bool sync_sent = !sync_now || send_freshness_sync(port);
  const bool steer_sent = send_e2e(port, &steer_f);
  const bool accel_sent = send_e2e(port, &accel_f);
  bool status_sent = true;
  if (sync_now) {
    sync_pending_ = false;
  } else {
    hal::CanFrame status_f = packed(st, &tx_counter_status_);
    status_sent = send_e2e(port, &status_f);
    for (int i = 0; i < 8; ++i) last_status_[i] = status_bytes[i];
    status_sent_once_ = true;
  }
  secoc_tx_.end_cycle();
  const bool sent = sync_sent && steer_sent && accel_sent && status_sent;
  if (!sent) {
    ++status_.tx_failed;
  }
  tx_failed_last_ = !sent;
}

// ECU_FreshnessSync: the full freshness value of this cycle's secured frames.
bool Ecu::send_freshness_sync(hal::CanPort& port) {
  can::EcuFreshnessSync m{};
  const uint64_t fv = secoc_tx_.freshness();
  m.freshness_lo = static_cast<uint32_t>(fv & 0xFFFFFFU);
  m.freshness_hi = static_cast<uint32_t>((fv >> 24) & 0xFFFFFFU);
  hal::CanFrame f = packed(m, &tx_counter_sync_);
  return send_e2e(port, &f);
}

}  // namespace hlad::ecu
