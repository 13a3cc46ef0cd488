#include "tests/bench/arm/float_kernels.hpp"

#include <math.h>

#include "firmware/decision/decision.hpp"
#include "hlad/kappa_table.hpp"

namespace hlad::bench_float {
namespace {
namespace tbl = aggressiveness::table;
constexpr float F(double v) {
  return static_cast<float>(v);
}
float clampf(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}
float maxf(float a, float b) {
  return a > b ? a : b;
}
constexpr float kPi = 3.14159265f;
float wrap_pi(float a) {
  return a - 2.0f * kPi * floorf((a + kPi) / (2.0f * kPi));
}
}  // namespace

// ---- kappa: the same table, bilinear in float.
float kappa_lookup(float v, float r) {
  const float ra = fabsf(r);
  constexpr float kVMaxT = F(tbl::kVMax), kRMaxT = F(tbl::kRMax);
  constexpr float kVScale = F(tbl::kVIntervals / tbl::kVMax), kRScale = F(tbl::kRIntervals / tbl::kRMax);
  if (v >= kVMaxT || ra >= kRMaxT) return 1.0f;
  const float pv = maxf(v, 0.0f) * kVScale;
  const float pr = ra * kRScale;
  int iv = static_cast<int>(pv);
  int ir = static_cast<int>(pr);
  float wv = pv - static_cast<float>(iv);
  float wr = pr - static_cast<float>(ir);
  if (iv >= tbl::kVIntervals) {
    iv = tbl::kVIntervals - 1;
    wv = 1.0f;
  }
  if (ir >= tbl::kRIntervals) {
    ir = tbl::kRIntervals - 1;
    wr = 1.0f;
  }
  const auto node = [](int i, int j) { return static_cast<float>(tbl::node(i, j)); };
  const float a0 = node(iv, ir) + (node(iv + 1, ir) - node(iv, ir)) * wv;
  const float a1 = node(iv, ir + 1) + (node(iv + 1, ir + 1) - node(iv, ir + 1)) * wv;
  return clampf((a0 + (a1 - a0) * wr) * (1.0f / 16384.0f), 0.0f, 1.0f);
}

// ---- BELCM (docs/model.md, "Steering: two-point preview and BELCM" and "Road geometry"), gain form
// g = eta W as in the fixed-point module.
namespace {
constexpr float kKappaMaxPerKm = 16.384f;  // 1/km, the DBC's curvature range (the fixed step's clamp)
constexpr float kInnerEdgeMax = 10.0f;     // m, two of the widest lanes
constexpr float kKappaRateMax = 1024.0f;   // 1/km^2
constexpr float kThetaNMax = 4.72f;        // rad, > 3pi/2: the course theta_N's range guard
float fast_wrap_pi(float a) {
  return (a >= -kPi && a < kPi) ? a : wrap_pi(a);
}
// The tangent point on the inner edge (Eq. 15): arccos((R - edge) / R) = atan2(sqrt(e (2 - e)), 1 - e),
// e = edge |kappa|, towards the inside of the curve; abeam beyond the centre.
float tangent_angle(float kappa_per_km, float edge) {
  if (kappa_per_km == 0.0f || edge <= 0.0f) return 0.0f;
  const float e = edge * fabsf(kappa_per_km) * 1e-3f;
  const float t = e >= 1.0f ? 0.5f * kPi : atan2f(sqrtf(e * (2.0f - e)), 1.0f - e);
  return kappa_per_km > 0.0f ? t : -t;
}
}  // namespace

void Belcm::reset() {
  for (int i = 0; i < 3; ++i) {
    ga_[i] = p_.ga0[i];
    gp_[i] = p_.gp0[i];
  }
  wth_ = p_.wth0;
  lag_ = dtheta_ = slip_ = out_ = 0.0f;
  have_prev_ = false;
  y_prev_ = phi_prev_ = far_len_prev_ = target_prev_ = 0.0f;
  tangent_prev_ = far_now_prev_ = edge_prev_ = kappa_prev_ = rate_prev_ = 0.0f;
  still_ = 0;
}

// The far point's angle to the lane's tangent: the tangent point when nearer than the centre line's
// point at far_len on the clothoid, seen at atan((kappa + c3 L_F / 3) L_F / 2).
float Belcm::far_curve(float kappa_per_km, float rate_per_km2, float edge, float far_len) const {
  const float tangent_pt = tangent_angle(kappa_per_km, edge);
  const float far_kappa =
      clampf(kappa_per_km + rate_per_km2 * far_len * (1e-3f / 3.0f), -kKappaMaxPerKm, kKappaMaxPerKm);
  const float centre_pt = far_kappa == 0.0f ? 0.0f : atanf(0.5f * far_len * far_kappa * 1e-3f);
  if (kappa_per_km == 0.0f) return centre_pt;
  return fabsf(tangent_pt) < fabsf(centre_pt) ? tangent_pt : centre_pt;
}

float Belcm::step(const BelcmIn& raw) {
  const float kappa = clampf(raw.kappa_per_km, -kKappaMaxPerKm, kKappaMaxPerKm);
  const float edge = clampf(raw.inner_edge, 0.0f, kInnerEdgeMax);
  const float rate = clampf(raw.kappa_rate_per_km2, -kKappaRateMax, kKappaRateMax);
  // The preview in the road frame: phi the velocity's heading (tan beta = b_r kappa on a curve).
  const float phi = fast_wrap_pi(raw.yaw) + (kappa == 0.0f ? 0.0f : atanf(p_.b_r * kappa * 1e-3f));
  const float v = maxf(raw.v_x, p_.v_min);
  const float dy = raw.y_target - raw.y;
  const float near_len = p_.tau_n * v, far_len = p_.tau_f * v;
  const float tangent = far_curve(kappa, rate, edge, far_len);
  const float e_n = clampf(dy - near_len * phi, -p_.e_n_max, p_.e_n_max);  // Eq. 13
  const float theta_n = atan2f(dy, near_len) - phi;                        // Eq. 14
  const float far_now = atan2f(dy, far_len) + tangent;
  if (have_prev_) {
    // On measurement: the previous far angle with today's Y_N and curve, the previous CG against
    // today's inner edge.
    const bool same_curve = kappa == kappa_prev_ && rate == rate_prev_;
    const bool same_target = raw.y_target == target_prev_;
    const float moved = kappa > 0.0f ? raw.y - y_prev_ : y_prev_ - raw.y;
    const float edge_then = same_target ? edge_prev_ : clampf(edge + moved, 0.0f, kInnerEdgeMax);
    const float tangent_then =
        same_curve && same_target ? tangent_prev_ : far_curve(kappa, rate, edge_then, far_len_prev_);
    const float far_prev = same_curve && same_target
                               ? far_now_prev_
                               : atan2f(raw.y_target - y_prev_, far_len_prev_) + tangent_then;
    const float turn = fast_wrap_pi(phi - phi_prev_);
    const float change = (far_now - far_prev) - turn;
    const float raw_rate = clampf(change * p_.inv_dt, -p_.dtheta_f_max, p_.dtheta_f_max);
    dtheta_ += p_.filter_gain * (raw_rate - dtheta_);  // ZOH low-pass
    if (p_.course) {
      // dY/dt - v_x phi at the step's middle, bounded, low-passed.
      const float slip_raw = clampf((raw.y - y_prev_) * p_.inv_dt - v * (phi_prev_ + 0.5f * turn),
                                    -p_.crab_speed_max, p_.crab_speed_max);
      slip_ += p_.crab_gain * (slip_raw - slip_);
    }
  }
  // The near point along the direction of travel (the learned part's stimuli).
  const float slip = p_.course ? clampf(slip_, -p_.crab_max * v, p_.crab_max * v) : 0.0f;
  const float crab = slip / v;
  const float e_n_course = clampf(dy - (near_len * phi + p_.tau_n * slip), -p_.e_n_max, p_.e_n_max);
  const float theta_n_course = clampf(theta_n - crab, -kThetaNMax, kThetaNMax);
  const bool target_moved = !have_prev_ || raw.y_target != target_prev_;
  still_ = target_moved ? 0U : (still_ < p_.hold_cycles ? still_ + 1U : still_);
  have_prev_ = true;
  y_prev_ = raw.y;
  phi_prev_ = phi;
  far_len_prev_ = far_len;
  tangent_prev_ = tangent;
  far_now_prev_ = far_now;
  target_prev_ = raw.y_target;
  edge_prev_ = edge;
  kappa_prev_ = kappa;
  rate_prev_ = rate;

  // The brain (Algorithm 1): s for the initial law, sl for the learned part.
  const float s[3] = {e_n, theta_n, dtheta_};
  const float sl[3] = {p_.course ? e_n_course : e_n, p_.course ? theta_n_course : theta_n, dtheta_};
  const bool learning = still_ >= p_.hold_cycles;
  const bool thalamus = p_.wth_lo != 0.0f || p_.wth_hi != 0.0f;
  float si[3] = {0.0f, 0.0f, 0.0f};
  float a_th = 0.0f;
  if (thalamus || learning) {
    for (int i = 0; i < 3; ++i) si[i] = p_.eta[i] * sl[i];  // Eq. 16
    a_th = maxf(si[0], maxf(si[1], si[2]));                 // Eq. 5
  }
  const float wth_a_th = thalamus ? wth_ * a_th : 0.0f;
  const float es =
      p_.varpi[0] * sl[0] + p_.varpi[1] * sl[1] + p_.varpi[2] * sl[2] + p_.varpi[3] * lag_;  // Eq. 17
  if (learning) {
    float a_sum = 0.0f, pfc = 0.0f;
    for (int i = 0; i < 3; ++i) {
      a_sum += ga_[i] * sl[i];  // Eq. 7-8
      pfc += gp_[i] * sl[i];    // Eq. 10-11
    }
    const float amyg = a_sum + wth_a_th;
    float n = 1.0f;
    if (p_.normalised) {
      float n2 = 1.0f;
      for (int i = 0; i < 3; ++i) {
        const float q = clampf(si[i], -8.0f, 8.0f);
        n2 += q * q;
      }
      n = 1.0f / n2;
    }
    const float reward = maxf(es - amyg, 0.0f) * n;     // Eq. 9
    const float correction = ((a_sum - pfc) - es) * n;  // Eq. 12
    for (int i = 0; i < 3; ++i) {
      ga_[i] = clampf(ga_[i] + p_.rate_a[i] * sl[i] * reward, p_.ga_lo[i], p_.ga_hi[i]);
      gp_[i] = clampf(gp_[i] + p_.rate_p[i] * sl[i] * correction, p_.gp_lo[i], p_.gp_hi[i]);
      gp_[i] = clampf(gp_[i], ga_[i] - p_.xi_hi[i], ga_[i] - p_.xi_lo[i]);  // the law's projection
    }
    wth_ = clampf(wth_ + p_.alpha_a * a_th * reward, p_.wth_lo, p_.wth_hi);
  }
  // delta_f* = the initial law on s plus the learned part on sl, trimmed (Eq. 18).
  float base = 0.0f, learned = thalamus ? wth_ * a_th : 0.0f;
  for (int i = 0; i < 3; ++i) {
    base += p_.g_base[i] * s[i];
    learned += (ga_[i] - gp_[i] - p_.g_base[i]) * sl[i];
  }
  const float star =
      clampf(base + clampf(learned, -p_.trim_max, p_.trim_max), -p_.delta_star_max, p_.delta_star_max);
  lag_ += p_.lag_gain * (star - lag_);  // Eq. 22
  // The curve's kinematic angle atan(L kappa) after the lag, then magnitude and rate limits.
  const float curve = kappa == 0.0f ? 0.0f : atanf(p_.wheelbase * kappa * 1e-3f);
  out_ = clampf(clampf(lag_ + curve, -p_.delta_f_max, p_.delta_f_max), out_ - p_.delta_step_max,
                out_ + p_.delta_step_max);
  return out_;
}

// ---- the game (docs/model.md, "Game"), structure of decision/game.cpp in float.
namespace {
// The constants of the fixed-point decision (decision::make_params of HLM-A), in float.
constexpr decision::Params kP = decision::make_params(params::kHlmA);
template <typename T>
constexpr float Fx(T v) {
  return static_cast<float>(v.to_double());
}
constexpr float kEpsGap = Fx(kP.eps_gap), kTtcMax = Fx(kP.ttc_max), kKc = Fx(kP.k_c);
constexpr float kWvlog = Fx(kP.k_slog) * Fx(kP.omega_vlog), kWslog = Fx(kP.k_slog) * Fx(kP.omega_slog);
constexpr float kWvlat = Fx(kP.k_slat) * Fx(kP.omega_vlat), kWslat = Fx(kP.k_slat) * Fx(kP.omega_slat);
constexpr float kWe = Fx(kP.vartheta) * Fx(kP.k_e);
constexpr float kBx = Fx(kP.apf_b_x), kBy = Fx(kP.apf_b_y), kLambda0 = Fx(kP.apf_lambda0);
constexpr float kApfEps = Fx(kP.apf_eps), kYsf = Fx(kP.apf_y_sf);
constexpr int kApfA = kP.apf_a;
constexpr float kVMinP = Fx(kP.pred_v_min), kTLat = Fx(kP.pred_t_lat), kTYaw = Fx(kP.pred_t_yaw);
constexpr float kYawMax = Fx(kP.pred_yaw_max), kTol = Fx(kP.tie_tolerance);
constexpr float kELatMax = Fx(kP.pred_e_lat_max);
constexpr float kLength = Fx(kP.default_length), kWidth = Fx(kP.default_width);
constexpr float kLaneWidth = Fx(kP.lanes.lane_width);
constexpr float kRightEdge = Fx(kP.lanes.right_edge), kLeftEdge = Fx(kP.lanes.left_edge);
constexpr float kBf = Fx(kP.vehicle.b_f), kBr = Fx(kP.vehicle.b_r);
constexpr float kVMax = Fx(kP.v_max);
// The fixed game's horizon: samples of 0.5 s, kHostSubsteps host model steps per sample.
constexpr float kSampleDt = Fx(decision::kSampleDt), kSubDt = Fx(decision::kHostSubDt);
constexpr float kDeltaMax = 0.5f;
float ax_of(int k) {
  return -4.0f + 0.5f * static_cast<float>(k);
}

struct St {
  float v, yaw, x, y;
};
// Heun step of the kinematic model with the speed clamp, as vehicle::Model::step.
St heun(const St& s, float ax, float delta, float dt) {
  const float tb = kBr / (kBf + kBr) * tanf(delta);
  const auto d = [&](const St& q, float* dyaw, float* dx, float* dy) {
    const float c = cosf(q.yaw), sn = sinf(q.yaw);
    *dyaw = q.v * tb / kBr;
    *dx = q.v * (c - sn * tb);
    *dy = q.v * (sn + c * tb);
  };
  float y1, x1, yy1, y2, x2, yy2;
  d(s, &y1, &x1, &yy1);
  const St p{clampf(s.v + ax * dt, 0.0f, kVMax), s.yaw + y1 * dt, s.x + x1 * dt, s.y + yy1 * dt};
  d(p, &y2, &x2, &yy2);
  return St{p.v, s.yaw + 0.5f * dt * (y1 + y2), s.x + 0.5f * dt * (x1 + x2), s.y + 0.5f * dt * (yy1 + yy2)};
}
float inv_gap(float dx, float dy) {
  return 1.0f / (dx * dx + dy * dy + kEpsGap);
}
struct W {
  float vlog, slog, vlat, slat, e;
};
W weights(float k) {
  const float ks = 1.0f - k;
  return W{ks * kWvlog, ks * kWslog, ks * kWvlat, ks * kWslat, k * kWe};
}
float ttc(float xh, float vh, float xn, float vn) {
  const float closing = xn <= xh ? vn - vh : vh - vn;
  if (closing <= 0.0f) return kTtcMax;
  const float t = fabsf(xn - xh) / closing;
  return t < kTtcMax ? t : kTtcMax;
}
}  // namespace

Result Game::solve(const Situation& s) {
  const Car& h = s.host;
  const Car& n = s.neighbour;
  const bool nv = n.valid && s.alpha_side != 0;
  const int cols = nv ? kAx : 1;
  const bool nv_follows = nv && h.x >= n.x;
  const W wh = weights(clampf(h.kappa, 0.0f, 1.0f)), wn = weights(clampf(n.kappa, 0.0f, 1.0f));
  // APF shape (Eq. 23-24).
  const float ek = expf(clampf(n.kappa, 0.0f, 1.0f));
  const float sx = kBx * ek * (n.length > 0.0f ? n.length : kLength);
  const float sy = kBy * (n.width > 0.0f ? n.width : kWidth);
  const float i2sx2 = 1.0f / (2.0f * sx * sx), i2sy2 = 1.0f / (2.0f * sy * sy);
  const float lam_num = kLambda0 * ek;
  const int apf_a = kApfA;
  for (int i = 0; i < kSamples; ++i) {
    const float t = kSampleDt * static_cast<float>(i + 1);
    leader_.x[i] = s.leader.x + s.leader.v * t;
    leader_.y[i] = s.leader.y;
    leader_.v[i] = s.leader.v;
    nv_leader_.x[i] = s.nv_leader.x + s.nv_leader.v * t;
    nv_leader_.y[i] = s.nv_leader.y;
    nv_leader_.v[i] = s.nv_leader.v;
  }
  for (int c = 0; c < cols && nv; ++c) {  // NV trajectories and column costs
    St st{clampf(n.v, 0.0f, kVMax), n.yaw, n.x, n.y};
    float base = 0.0f, lead = 0.0f;
    for (int i = 0; i < kSamples; ++i) {
      st = heun(st, ax_of(c), 0.0f, kSampleDt);
      nv_[c].x[i] = st.x;
      nv_[c].y[i] = st.y;
      nv_[c].v[i] = st.v;
      base += wn.e * (st.v - kVMax) * (st.v - kVMax) + kKc * ax_of(c) * ax_of(c);
      if (s.nv_leader.valid) {
        const float dv = nv_leader_.v[i] - st.v;
        if (dv < 0.0f) lead += wn.vlog * dv * dv;
        lead += wn.slog * inv_gap(nv_leader_.x[i] - st.x, nv_leader_.y[i] - st.y);
      }
    }
    nv_base_[c] = base;
    nv_lead_[c] = lead;
  }
  const float wheelbase = kBf + kBr;
  const float half_w = 0.5f * (h.width > 0.0f ? h.width : kWidth);
  for (int r = 0; r < kRows; ++r) {  // host trajectories and row costs
    const int8_t alpha = r < kAx ? int8_t{0} : s.alpha_side;
    row_ok_[r] = r < kAx || s.alpha_side != 0;
    if (!row_ok_[r]) continue;
    const float ax = ax_of(r % kAx);
    const float y_target = s.y_lane - kLaneWidth * static_cast<float>(alpha);
    St st{h.v, h.yaw, h.x, h.y};
    float cost = 0.0f;
    bool on_road = true;
    for (int i = 0; i < kSamples; ++i) {
      for (int k = 0; k < decision::kHostSubsteps; ++k) {
        const float v_eff = maxf(st.v, kVMinP);
        const float e_y = clampf(y_target - st.y, -kELatMax, kELatMax);
        const float yaw_d = clampf(e_y / (v_eff * kTLat), -kYawMax, kYawMax);
        const float delta = clampf(wheelbase * (yaw_d - st.yaw) / (v_eff * kTYaw), -kDeltaMax, kDeltaMax);
        st = heun(st, ax, delta, kSubDt);
      }
      host_[r].x[i] = st.x;
      host_[r].y[i] = st.y;
      host_[r].v[i] = st.v;
      on_road = on_road && st.y - half_w >= kRightEdge && st.y + half_w <= kLeftEdge;
      cost += wh.e * (st.v - kVMax) * (st.v - kVMax) + kKc * ax * ax;
      if (alpha == 0 && s.leader.valid) {
        const float dv = leader_.v[i] - st.v;
        if (dv < 0.0f) cost += wh.vlog * dv * dv;
        cost += wh.slog * inv_gap(leader_.x[i] - st.x, leader_.y[i] - st.y);
      }
    }
    row_ok_[r] = on_road;
    host_row_[r] = cost;
  }
  const float half_l2 = 0.5f * (kLength * 2.0f), half_w2 = kWidth;
  for (int r = 0; r < kRows; ++r) {  // bimatrix rows: pair terms, trigger, overlap
    const int8_t alpha = r < kAx ? int8_t{0} : s.alpha_side;
    for (int c = 0; c < cols; ++c) {
      bool ok = row_ok_[r];
      float hc = host_row_[r], nc = 0.0f;
      if (ok && nv) {
        const bool follows = alpha != 0 && nv_follows;
        nc = nv_base_[c] + (follows ? 0.0f : nv_lead_[c]);
        for (int i = 0; i < kSamples; ++i) {
          const float dx = nv_[c].x[i] - host_[r].x[i], dy = nv_[c].y[i] - host_[r].y[i];
          if (fabsf(dx) < half_l2 && fabsf(dy) < half_w2) ok = false;
          if (alpha == 0) continue;
          const float dv = host_[r].v[i] - nv_[c].v[i];
          const float dv2 = dv < 0.0f ? dv * dv : 0.0f;
          const float inv = inv_gap(dx, dy);
          hc += wh.vlat * dv2 + wh.slat * inv;
          if (follows) nc += wn.vlog * dv2 + wn.slog * inv;
          if (ok) {  // Eq. 23-25 along the prediction
            const float q = dx * dx * i2sx2 + dy * dy * i2sy2;
            float qa = q;
            for (int k = 1; k < apf_a && k < 4; ++k) qa *= q;
            const float t = ttc(host_[r].x[i], host_[r].v[i], nv_[c].x[i], nv_[c].v[i]) + kApfEps;
            if (lam_num / (t * t) * expf(-qa) > kYsf) ok = false;
          }
        }
      }
      feasible_[r][c] = ok;
      hcost_[r][c] = hc;
      ncost_[r][c] = nc;
    }
  }
  // Pure Nash equilibria (Eq. 37) with the tolerance, lowest host cost, ties to alpha = 0, |a_x|.
  const float tol = kTol;
  float col_min[kAx], row_min[kRows];
  for (int c = 0; c < cols; ++c) col_min[c] = 3e38f;
  for (int r = 0; r < kRows; ++r) {
    row_min[r] = 3e38f;
    for (int c = 0; c < cols; ++c) {
      if (feasible_[r][c]) {
        col_min[c] = hcost_[r][c] < col_min[c] ? hcost_[r][c] : col_min[c];
        row_min[r] = ncost_[r][c] < row_min[r] ? ncost_[r][c] : row_min[r];
      }
    }
  }
  Result res{0, -4.0f, 0.0f, 0};
  float lowest = 3e38f;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (feasible_[r][c] && hcost_[r][c] <= col_min[c] + tol && ncost_[r][c] <= row_min[r] + tol) {
        ++res.nash_count;
        lowest = hcost_[r][c] < lowest ? hcost_[r][c] : lowest;
      }
    }
  }
  int br = -1, bc = -1;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool nash =
          feasible_[r][c] && hcost_[r][c] <= col_min[c] + tol && ncost_[r][c] <= row_min[r] + tol;
      if (!nash || hcost_[r][c] > lowest + tol) continue;
      const bool a0 = r < kAx, b0 = br >= 0 && br < kAx;
      if (br < 0 || (a0 && !b0) || (a0 == b0 && fabsf(ax_of(r % kAx)) < fabsf(ax_of(br % kAx)))) {
        br = r;
        bc = c;
      }
    }
  }
  if (br >= 0) {
    res.alpha = br < kAx ? int8_t{0} : s.alpha_side;
    res.hv_ax = ax_of(br % kAx);
    res.nv_ax = nv ? ax_of(bc) : 0.0f;
  }
  return res;
}

}  // namespace hlad::bench_float
