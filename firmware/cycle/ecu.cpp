#include "firmware/cycle/ecu.hpp"

#include "hlad/can_codec.hpp"

namespace hlad::ecu {

namespace sv = hlad::supervisor;

namespace {

// The check table and the DBC must agree (the table is written by hand, the codec generated).
template <typename M>
constexpr bool row_matches(sv::Msg m) {
  return sv::kChecks[m].id == M::kId && sv::kChecks[m].length == M::kLength &&
         sv::kChecks[m].period_ms == M::kPeriodMs && sv::kChecks[m].timeout_ms == M::kTimeoutMs &&
         sv::kChecks[m].e2e == M::kHasE2E;
}
static_assert(row_matches<can::VehEgoMotion>(sv::kEgoMotion), "check row vs DBC: VEH_EgoMotion");
static_assert(row_matches<can::VehEgoPose>(sv::kEgoPose), "check row vs DBC: VEH_EgoPose");
static_assert(row_matches<can::VehLaneInfo>(sv::kLaneInfo), "check row vs DBC: VEH_LaneInfo");
static_assert(row_matches<can::VehSteerStatus>(sv::kSteerStatus), "check row vs DBC: VEH_SteerStatus");
static_assert(row_matches<can::VehPowertrainStatus>(sv::kPowertrainStatus),
              "check row vs DBC: VEH_PowertrainStatus");
static_assert(row_matches<can::VehObjMotion0>(sv::kObjMotion0) &&
                  row_matches<can::VehObjMotion1>(sv::kObjMotion1) &&
                  row_matches<can::VehObjMotion2>(sv::kObjMotion2) &&
                  row_matches<can::VehObjMotion3>(sv::kObjMotion3),
              "check rows vs DBC: VEH_ObjMotion_k");
static_assert(row_matches<can::VehObjInfo0>(sv::kObjInfo0) &&
                  row_matches<can::VehObjInfo1>(sv::kObjInfo1) &&
                  row_matches<can::VehObjInfo2>(sv::kObjInfo2) &&
                  row_matches<can::VehObjInfo3>(sv::kObjInfo3),
              "check rows vs DBC: VEH_ObjInfo_k");
static_assert(can::EcuSteeringCmd::kHasE2E && can::EcuAccelCmd::kHasE2E && can::EcuStatus::kHasE2E,
              "the ECU's frames carry COUNTER/CHECKSUM");
static_assert(kMaxRxPerCycle >= 4 * (6 + 8 + 1 + 1), "RX bound: 4x the worst cycle's frames");
static_assert(sv::kObjectSlots <= decision::kMaxObjects, "every object slot fits the decision's list");

// Length, E2E and counter facts of one frame (the message's signals are added by the caller).
template <typename M>
bool decode(const hal::CanFrame& f, M* out, sv::FrameFacts* facts) {
  facts->dlc = f.dlc;
  if (f.dlc != M::kLength) {
    return false;
  }
  const can::DecodeStatus st = can::unpack(f.data, f.dlc, out);
  facts->checksum_ok = can::e2e_checksum_ok(M::kId, f.data, f.dlc);
  facts->codec_in_range = st == can::DecodeStatus::kOk;
  facts->counter = out->counter;
  return st != can::DecodeStatus::kBadLength;
}

template <typename M>
void decode_obj_motion(const hal::CanFrame& f, Ecu::ObjectSlot* slot, sv::FrameFacts* facts,
                       bool* use) {
  M m{};
  *use = decode(f, &m, facts);
  facts->occupied = m.valid;
  facts->signal[0] = m.dx;
  facts->signal[1] = m.dy;
  facts->signal[2] = m.vx;
  slot->dx = m.dx;  // staged: the caller keeps it only when the frame is accepted
  slot->dy = m.dy;
  slot->v_x = m.vx;
  slot->motion_track = m.track_id;
  slot->valid = m.valid;
}

template <typename M>
void decode_obj_info(const hal::CanFrame& f, Ecu::ObjectSlot* slot, sv::FrameFacts* facts,
                     bool* use) {
  M m{};
  *use = decode(f, &m, facts);
  facts->occupied = m.track_id != 0U;
  facts->signal[0] = m.yaw_rate;
  facts->signal[1] = m.length;
  facts->signal[2] = m.width;
  slot->yaw_rate = fixed_cast<RadiansPerSecond>(m.yaw_rate);
  slot->length = m.length;
  slot->width = m.width;
  slot->info_track = m.track_id;
}

constexpr uint8_t mode_code(sv::Mode m) { return static_cast<uint8_t>(m); }

}  // namespace

hal::CanStatus Ecu::install_filters(hal::CanPort& port) {
  // SIM_Sync; ego motion + pose (0x110-0x111); lane info; actuator status (0x130-0x131); objects
  // (0x200-0x207).
  static const hal::CanFilter kFilters[] = {
      {can::SimSync::kId, hal::kCanStdIdMask},
      {can::VehEgoMotion::kId, 0x7FEU},
      {can::VehLaneInfo::kId, hal::kCanStdIdMask},
      {can::VehSteerStatus::kId, 0x7FEU},
      {can::VehObjMotion0::kId, 0x7F8U},
  };
  static_assert(can::VehEgoPose::kId == (can::VehEgoMotion::kId | 1U), "0x110/0x111 share a filter");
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
  decider_.configure(c.decision);
  // A parameter set the steering refuses keeps the ECU in init (no request ever active).
  config_valid_ = steering_.configure(c.steering) == steering::Status::kOk;
  near_path_.configure(c.lane_path);
  reset();
}

void Ecu::reset() {
  monitor_.reset();
  modes_.reset();
  limiter_.reset();
  ego_kappa_.reset();
  tracks_.reset();
  decider_.reset();
  steering_.reset();
  near_path_.reset();
  in_ = Latest{};
  status_ = Status{};
  decision_in_ = decision::Inputs{};  // every object entry invalid
  // The TX alive counters run on through a reset: the frame streams did not restart, and a
  // receiver checking +1 mod 16 must not see a jump when the simulator restarts a scenario.
  backlog_ = false;
  tx_failed_last_ = false;
}

bool Ecu::accept(sv::Msg m, const sv::FrameFacts& facts, bool decoded, uint64_t now_us) {
  if (monitor_.on_frame(m, facts, now_us) != sv::Verdict::kAccepted) {
    ++status_.rx_rejected;
    return false;
  }
  return decoded;
}

// Decodes into locals; the held data (in_) changes only when the supervisor accepts the frame.
void Ecu::on_frame(const hal::CanFrame& f, uint64_t now_us) {
  sv::FrameFacts facts;
  switch (f.id) {
    case can::SimSync::kId: {
      can::SimSync s{};
      if (can::unpack(f.data, f.dlc, &s) == can::DecodeStatus::kOk &&
          s.mode_req == can::SimSync::kModeReqReset) {
        const uint32_t rejected = status_.rx_rejected;
        reset();  // the simulator restarts the scenario: start again from init
        status_.rx_rejected = rejected;
        status_.reset_requested = true;
      }
      return;
    }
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
      return;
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
      return;
    }
    case can::VehLaneInfo::kId: {
      can::VehLaneInfo d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.lane_centre_y;
      facts.signal[1] = d.lane_width;
      facts.signal[2] = Q16::from_int(d.lane_index);
      facts.signal[3] = Q16::from_int(d.lane_count);
      if (accept(sv::kLaneInfo, facts, ok, now_us)) {
        in_.lane_centre_y = d.lane_centre_y;
        in_.lane_seen = true;
      }
      return;
    }
    case can::VehSteerStatus::kId: {
      can::VehSteerStatus d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.steer_angle;
      if (accept(sv::kSteerStatus, facts, ok, now_us)) {
        in_.steer_angle = fixed_cast<Radians>(d.steer_angle);
        in_.steer_available = d.steer_available;
        in_.steer_fault = d.steer_fault;
      }
      return;
    }
    case can::VehPowertrainStatus::kId: {
      can::VehPowertrainStatus d{};
      const bool ok = decode(f, &d, &facts);
      facts.signal[0] = d.ax_meas;
      if (accept(sv::kPowertrainStatus, facts, ok, now_us)) {
        in_.a_meas = d.ax_meas;
        in_.pt_available = d.pt_available;
        in_.pt_fault = d.pt_fault;
      }
      return;
    }
    default:
      break;
  }
  // Object slots: motion k at 0x200 + 2k, info k at 0x201 + 2k.
  ObjectSlot slot;
  bool ok = false;
  int k = -1;
  bool motion = true;
  switch (f.id) {
    case can::VehObjMotion0::kId:
      k = 0;
      slot = in_.obj[0];
      decode_obj_motion<can::VehObjMotion0>(f, &slot, &facts, &ok);
      break;
    case can::VehObjMotion1::kId:
      k = 1;
      slot = in_.obj[1];
      decode_obj_motion<can::VehObjMotion1>(f, &slot, &facts, &ok);
      break;
    case can::VehObjMotion2::kId:
      k = 2;
      slot = in_.obj[2];
      decode_obj_motion<can::VehObjMotion2>(f, &slot, &facts, &ok);
      break;
    case can::VehObjMotion3::kId:
      k = 3;
      slot = in_.obj[3];
      decode_obj_motion<can::VehObjMotion3>(f, &slot, &facts, &ok);
      break;
    case can::VehObjInfo0::kId:
      k = 0;
      motion = false;
      slot = in_.obj[0];
      decode_obj_info<can::VehObjInfo0>(f, &slot, &facts, &ok);
      break;
    case can::VehObjInfo1::kId:
      k = 1;
      motion = false;
      slot = in_.obj[1];
      decode_obj_info<can::VehObjInfo1>(f, &slot, &facts, &ok);
      break;
    case can::VehObjInfo2::kId:
      k = 2;
      motion = false;
      slot = in_.obj[2];
      decode_obj_info<can::VehObjInfo2>(f, &slot, &facts, &ok);
      break;
    case can::VehObjInfo3::kId:
      k = 3;
      motion = false;
      slot = in_.obj[3];
      decode_obj_info<can::VehObjInfo3>(f, &slot, &facts, &ok);
      break;
    default:
      ++status_.rx_unknown;  // not ours (the filters normally keep these out)
      return;
  }
  const sv::Msg m = static_cast<sv::Msg>((motion ? sv::kObjMotion0 : sv::kObjInfo0) + k);
  if (accept(m, facts, ok, now_us)) {
    in_.obj[k] = slot;
  }
}

void Ecu::receive_all(hal::CanPort& port, uint64_t now_us) {
  status_.rx_frames = 0;
  backlog_ = false;
  for (int i = 0; i < kMaxRxPerCycle; ++i) {  // bounded: the rest waits for the next cycle
    hal::CanFrame f;
    if (port.receive(&f) != hal::CanStatus::kOk) {
      return;
    }
    ++status_.rx_frames;
    on_frame(f, now_us);
  }
  backlog_ = true;  // the bound was reached: frames may still be pending (counted as a condition)
}

void Ecu::on_mode_change(sv::Mode from, sv::Mode to) {
  (void)from;
  if (to == sv::Mode::kFault || to == sv::Mode::kInit) {
    decider_.reset();
    steering_.reset();
  }
}

void Ecu::step(hal::CanPort& port, uint64_t now_us) {
  status_.reset_requested = false;
  receive_all(port, now_us);
  monitor_.update(now_us);

  // ---- modes ----
  const bool actuators_ok = in_.steer_available && !in_.steer_fault && in_.pt_available &&
                            !in_.pt_fault;
  const bool ego_ok = monitor_.valid(sv::kEgoMotion) && monitor_.valid(sv::kEgoPose);
  sv::ModeInputs mi{};
  mi.fault_class_ok = monitor_.class_ok(sv::Loss::kFault) && config_valid_;
  mi.degraded_class_ok = monitor_.class_ok(sv::Loss::kDegraded) && actuators_ok && config_valid_;
  const sv::Mode before = modes_.mode();
  const sv::Mode mode = modes_.step(mi);
  if (modes_.changed()) {
    on_mode_change(before, mode);
  }

  // ---- aggressiveness: the ego and every occupied, consistent object slot ----
  if (monitor_.valid(sv::kEgoMotion)) {
    status_.kappa_ego = ego_kappa_.step(in_.v_x, in_.yaw_rate);
  }
  tracks_.begin_cycle();
  for (int k = 0; k < sv::kObjectSlots; ++k) {
    const ObjectSlot& o = in_.obj[k];
    const bool usable = monitor_.valid(static_cast<sv::Msg>(sv::kObjMotion0 + k)) &&
                        monitor_.valid(static_cast<sv::Msg>(sv::kObjInfo0 + k)) && o.valid &&
                        o.motion_track != 0U && o.motion_track == o.info_track;
    status_.track_id[k] = usable ? o.motion_track : 0U;
    status_.kappa_track[k] = usable ? tracks_.update(o.motion_track, o.v_x, o.yaw_rate) : Q16::zero();
  }
  tracks_.end_cycle();

  // ---- decision and lateral control (active and degraded) ----
  sv::Requests nominal{Radians::zero(), MetersPerSecond2::zero(), true, false};
  Meters y_target = status_.y_target;
  const bool driving = mode == sv::Mode::kActive || mode == sv::Mode::kDegraded;
  if (mode != sv::Mode::kActive && mode != sv::Mode::kDegraded) {
    y_target = road::nearest_lane_centre(config_.road.lanes, in_.y);
    near_path_.reset();  // re-engaging starts settled on the lane it finds (no stale transition)
  }
  if (driving) {
    decision::Inputs& di = decision_in_;
    di.ego = vehicle::State{in_.v_x, in_.yaw, in_.x, in_.y};
    di.ego_kappa = status_.kappa_ego;
    for (int i = 0; i < sv::kObjectSlots; ++i) {  // entries beyond the slots stay invalid (reset)
      const ObjectSlot& o = in_.obj[i];
      decision::VehicleObs& ob = di.objects[i];
      ob = decision::VehicleObs{};
      ob.valid = status_.track_id[i] != 0U;
      if (ob.valid) {
        ob.x = in_.x + o.dx;  // relative ground-frame offsets (CAN contract)
        ob.y = in_.y + o.dy;
        ob.v_x = o.v_x;
        ob.yaw = Radians::zero();  // the object list carries no heading: along the road
        ob.kappa = status_.kappa_track[i];
        ob.length = o.length;
        ob.width = o.width;
        ob.track_id = o.motion_track;
      }
    }
    di.lane_change_inhibited = mode != sv::Mode::kActive;
    const decision::Outputs dout = decider_.step(di);
    y_target = dout.y_target;
    // Longitudinal control: the game's a_x, capped by the speed governor so v_x settles at v_max.
    nominal.a_x = min(dout.a_x, (config_.road.v_max - in_.v_x) * config_.road.governor_gain);
    status_.decision = dout.alpha;
    status_.lc_state = dout.lc_state;
    status_.apf_risk = dout.apf_risk;
    status_.trigger = dout.trigger;
  } else {
    status_.decision = 0;
    status_.lc_state = 0;
    status_.apf_risk = Q16::zero();
    status_.trigger = false;
  }
  if (driving && ego_ok) {
    steering::Inputs si{};
    si.y = in_.y;
    si.yaw = in_.yaw;
    si.v_x = in_.v_x;
    // The decision's lane centre, reached along the path; an abort goes straight back (SPEC 4).
    si.y_target = near_path_.step(y_target, status_.lc_state == static_cast<uint8_t>(decision::LcState::kAbort));
    nominal.delta_f = steering_.step(si).delta_f;
  }
  status_.y_target = y_target;
  status_.delta_req = nominal.delta_f;
  status_.a_req = nominal.a_x;

  // ---- arbitration, then the output limits (last) ----
  const sv::Requests req = sv::arbitrate(config_.supervisor, mode, nominal);
  if (!req.active) {
    limiter_.track(in_.steer_angle, in_.a_meas);  // init: bumpless engagement
  }
  sv::LimiterInputs li{};
  li.req = req;
  li.v_x = in_.v_x;  // last valid speed (fault: the speed at the loss)
  const sv::LimiterOutputs lo = limiter_.step(li);
  status_.delta_cmd = req.active ? lo.delta_f : Radians::zero();
  status_.a_cmd = req.active ? lo.a_x : MetersPerSecond2::zero();
  status_.cmd_active = req.active;
  status_.delta_bound = lo.delta_bound;
  status_.delta_limited = req.active && lo.delta_limited;
  status_.a_limited = req.active && lo.a_limited;
  status_.delta_limited_cycles += status_.delta_limited ? 1U : 0U;
  status_.a_limited_cycles += status_.a_limited ? 1U : 0U;

  // ---- status ----
  uint16_t bits = monitor_.invalid_bits();
  if (!actuators_ok) {
    bits = static_cast<uint16_t>(bits | sv::kFaultActuator);
  }
  if (tx_failed_last_ || port.bus_state() == hal::BusState::kBusOff) {
    bits = static_cast<uint16_t>(bits | sv::kFaultCanBus);
  }
  if (backlog_) {
    bits = static_cast<uint16_t>(bits | sv::kFaultRxBacklog);
  }
  status_.fault_bits = bits;
  status_.mode = mode;
  status_.previous_mode = modes_.previous();
  status_.mode_transitions = modes_.transitions();
  status_.mode_changed = modes_.changed();
  status_.cycle_load = cycle_load_;
  status_.config_valid = config_valid_;
  status_.now_us = now_us;
  ++status_.cycle;

  send_all(port);
}

void Ecu::send_all(hal::CanPort& port) {
  bool failed = false;
  hal::CanFrame f;
  f.dlc = 8;

  can::EcuSteeringCmd sc{};
  sc.steer_angle_req = fixed_cast<Q16>(status_.delta_cmd);
  sc.steer_req_active = status_.cmd_active;
  sc.counter = tx_counter_steer_;
  f.id = can::EcuSteeringCmd::kId;
  can::pack(sc, f.data);
  can::e2e_seal(f.id, f.data, f.dlc);
  failed = port.send(f) != hal::CanStatus::kOk || failed;
  tx_counter_steer_ = static_cast<uint8_t>((tx_counter_steer_ + 1U) & 0x0FU);

  can::EcuAccelCmd ac{};
  ac.accel_req = status_.a_cmd;
  ac.accel_req_active = status_.cmd_active;
  ac.counter = tx_counter_accel_;
  f.id = can::EcuAccelCmd::kId;
  can::pack(ac, f.data);
  can::e2e_seal(f.id, f.data, f.dlc);
  failed = port.send(f) != hal::CanStatus::kOk || failed;
  tx_counter_accel_ = static_cast<uint8_t>((tx_counter_accel_ + 1U) & 0x0FU);

  can::EcuStatus st{};
  st.mode = mode_code(status_.mode);
  st.decision = status_.decision;
  st.lc_state = status_.lc_state;
  st.kappa_ego = status_.kappa_ego;
  st.fault_bits = status_.fault_bits;
  st.cycle_load = status_.cycle_load;
  st.target_y = status_.y_target;  // ground-frame Y of the target lane centre
  st.counter = tx_counter_status_;
  f.id = can::EcuStatus::kId;
  can::pack(st, f.data);
  can::e2e_seal(f.id, f.data, f.dlc);
  failed = port.send(f) != hal::CanStatus::kOk || failed;
  tx_counter_status_ = static_cast<uint8_t>((tx_counter_status_ + 1U) & 0x0FU);

  if (failed) {
    ++status_.tx_failed;
  }
  tx_failed_last_ = failed;
}

}  // namespace hlad::ecu
