// The game's set-up, once per solve (configure, start: the situation captured, the leaders' and
// the NV's predicted Y, the weights); built for size, apart from the jobs in game.cpp that carry
// the solve's instructions (firmware/target/README.md, "Build for size, hot sources for speed").
#include "firmware/decision/game.hpp"
#include "firmware/decision/gap_rule.hpp"
#include "firmware/decision/scene.hpp"

namespace hlad::decision {
namespace {

constexpr Meters kRelXMax = Meters::from_double(8192.0);  // host-relative X range of the game

Q16 clamp01(Q16 k) {
  return clamp(k, Q16::zero(), Q16::one());
}

}  // namespace

void GameSolver::configure(const Params& p) {
  p_ = p;
  eps_q8_ = static_cast<uint32_t>(p.eps_gap.raw()) >> 8;
  model_.configure(p.vehicle);
  next_job_ = kJobCount;
  started_ = false;
}

void GameSolver::start(const Situation& s) {
  sit_ = s;
  const VehicleObs& h = sit_.host;
  sit_.host.v_x = clamp(h.v_x, MetersPerSecond::zero(), p_.v_max);
  // The game is invariant to a shift along X: positions relative to the host, clamped to +-8192 m,
  // so every difference of two predicted X fits int32 raw (the pair loop runs on raw values).
  const auto rel = [&s](Meters x) { return clamp(x - s.host.x, -kRelXMax, kRelXMax); };
  sit_.leader.x = rel(s.leader.x);
  sit_.neighbour.x = rel(s.neighbour.x);
  sit_.nv_leader.x = rel(s.nv_leader.x);
  sit_.lane_pace.x = rel(s.lane_pace.x);
  sit_.host.x = Meters::zero();
  nv_present_ = s.neighbour.valid && s.alpha_side != 0;
  free_choice_ = !s.alpha_fixed;
  // The reason: the leader holds the host back and the target lane gains lc_reason_dv on it (its
  // first vehicle ahead, the NV's leader, and its pace are not as slow, nor is the leader leaving
  // that lane), or with patience lc_patience_dv on a leader that has held it back that long, or the
  // keep-right return.
  const MetersPerSecond v_lead = max(sit_.leader.v_x, MetersPerSecond::zero());
  const MetersPerSecond offer =
      side_offer(p_, sit_.host, sit_.leader, s.leader_side, s.alpha_side, sit_.nv_leader, sit_.lane_pace);
  const bool gains = offer - v_lead >= reason_gain(p_, s.patient);
  reason_ = free_choice_ && s.alpha_side != 0 &&
            (s.return_right || (leader_reason(p_, sit_.host, sit_.leader, s.patient) && gains));
  leader_counts_ = leader_in_range(p_, sit_.host, sit_.leader);
  // The speed lane keeping heads for behind a leader in the cost: the leader's, no more than keeps the
  // host's safe gap behind it now, no less than the host's own (docs/model.md, "Game").
  leader_half_lengths_ = (length_of(p_, sit_.host) + length_of(p_, sit_.leader)).div_int(2);
  v_follow_ = p_.v_max;
  if (leader_counts_) {
    const Meters bumper = sit_.leader.x - leader_half_lengths_;
    const MetersPerSecond v_safe = min(sit_.leader.v_x, safe_speed(p_, bumper, sit_.leader.v_x));
    v_follow_ = min(max(sit_.host.v_x, v_safe), p_.v_max);
  }
  fires_now_ = nv_present_ && apf_risk(p_, sit_.host, sit_.neighbour) > p_.apf_y_sf;  // Eq. 25 now
  leader_met_below_ = false;
  // The lateral start delay still to come, in whole 0.5 s samples (nearest).
  const Seconds dt = fixed_cast<Seconds>(kSampleDt);
  const Seconds delay_left = max(p_.pred_lat_delay - s.lc_elapsed, Seconds::zero());
  lat_hold_ = static_cast<int>((delay_left + dt.div_int(2)).raw() / dt.raw());
  cols_ = nv_present_ ? kMaxCols : 1;
  col_steady_ = nv_present_ ? kAxSteady : 0;
  nv_follows_host_ = nv_present_ && s.host.x >= s.neighbour.x;  // the NV's leader is the HV if ahead
  const Q16 kh = clamp01(h.kappa);
  const Q16 kn = clamp01(s.neighbour.kappa);
  const auto weights = [this](Q16 k) {  // Eq. 26-27, 36 distributed: (1-kappa) k_s omega, kappa theta k_e
    const Q16 ks = Q16::one() - k;
    return Weights{ks * p_.k_slog * p_.omega_vlog, ks * p_.k_slog * p_.omega_slog,
                   ks * p_.k_slat * p_.omega_vlat, ks * p_.k_slat * p_.omega_slat, k * p_.vartheta * p_.k_e};
  };
  wh_ = weights(kh);
  wn_ = weights(kn);                     // the NV's cost uses the host's parameter set with its own kappa
  host_sc_ = fx::sincos(sit_.host.yaw);  // every row starts from it
  first_ok_[0] = false;
  first_ok_[1] = false;
  if (nv_present_) {
    nv_sc_ = fx::sincos(s.neighbour.yaw);  // every column's straight run keeps it
    shape_ = apf_shape(p_, s.neighbour);
    cut_hi_ = (p_.apf_log_cut + shape_.kappa + kApfLogMargin).raw();
    cut_lo_ = (p_.apf_log_sure + shape_.kappa - kApfLogMargin).raw();
  }
  // Leader and the NV's leader: constant speed along X, their Y at their lateral speed.
  const LateralPath leader_path = lateral_path(p_, s.leader);  // to the next lane centre
  const LateralPath nv_leader_path = lateral_path(p_, s.nv_leader);
  const LateralPath nv_path = lateral_path(p_, s.neighbour);
  for (int i = 0; i < kHorizonSamples; ++i) {
    const Seconds t = fixed_cast<Seconds>(kSampleDt.mul_int(i + 1));
    leader_.x[i] = sit_.leader.x + s.leader.v_x * t;
    leader_.y[i] = lateral_at(leader_path, t);
    leader_.v[i] = s.leader.v_x;
    nv_leader_.x[i] = sit_.nv_leader.x + s.nv_leader.v_x * t;
    nv_leader_.y[i] = lateral_at(nv_leader_path, t);
    nv_leader_.v[i] = s.nv_leader.v_x;
    nv_y_[i] = lateral_at(nv_path, t);
  }
  reset_pruning(free_choice_ && s.alpha_side != 0);
  next_job_ = 0;
  slices_ = 0;
  charged_ = 0;
  started_ = true;
  result_ = GameResult{0,
                       MetersPerSecond2::zero(),
                       MetersPerSecond2::zero(),
                       SolutionKind::kNone,
                       Cost::zero(),
                       Cost::zero(),
                       0,
                       false,
                       false};
}

// The change rows' pruning (a free choice with a side) starts with no bound known.
void GameSolver::reset_pruning(bool prune) {
  exhaustive_ = false;
  prune_ = prune;
  any_room_ = false;
  pruning_ = false;
  rest_count_ = 0;
  for (int c = 0; c < kMaxCols; ++c) {
    col_ub_[c] = Cost::max();
  }
  sec_ub_ = Cost::max();
  prune_above_ = Cost::max();
}

}  // namespace hlad::decision
