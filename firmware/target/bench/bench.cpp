// Fixed point (the product modules) against the single-precision float build of the same
// equations (bench/float_kernels), on one situation of constant-speed case 5 (t = 0): host at (-100, -3)
// 12 m/s behind V3 (-65, -3, 5 m/s), V2 in the left lane at (-120, 1) 10 m/s.
#include "firmware/target/bench/bench.hpp"

#include "firmware/aggressiveness/aggressiveness.hpp"
#include "firmware/decision/decision.hpp"
#include "firmware/secoc/secoc.hpp"
#include "firmware/secoc/test_key.hpp"
#include "firmware/steering/steering.hpp"
#include "firmware/target/common/markers.hpp"
#include "firmware/target/qemu/semihost.hpp"
#include "tests/bench/arm/float_kernels.hpp"

// Around the fixed-point BELCM steps only (both gates), for `tools/insn_profile.py --region belcm`:
// the bench image's own markers, like markers.cpp's (the product images do not carry them).
extern "C" __attribute__((noinline, noipa, used)) void hlad_belcm_begin(void) {
  __asm volatile("@ hlad_belcm_begin" ::: "memory");
}
extern "C" __attribute__((noinline, noipa, used)) void hlad_belcm_end(void) {
  __asm volatile("@ hlad_belcm_end" ::: "memory");
}

namespace hlad::target::bench {
namespace {
using semihost::Line;

// Inputs through volatiles so nothing is folded at compile time.
volatile float g_vf = 11.3f, g_rf = 0.071f;
volatile int32_t g_v_raw = 740557, g_r_raw = 1191182;  // 11.3 m/s (Q16), 0.071 rad/s (Q24)
volatile int32_t g_sink = 0;
volatile float g_sinkf = 0.0f;

int g_index = 0;
void name(const char* n) {
  Line line;
  line.str("bench_kernel[").i32(g_index++).str("] ").str(n).flush();
}

constexpr decision::VehicleObs obs(double x, double y, double v, double kappa) {
  return decision::VehicleObs{true,
                              Meters::from_double(x),
                              Meters::from_double(y),
                              MetersPerSecond::from_double(v),
                              Radians::zero(),
                              Q16::from_double(kappa),
                              Meters::from_double(4.5),
                              Meters::from_double(1.8),
                              0,
                              MetersPerSecond::zero()};
}
constexpr decision::Situation make_situation() {
  decision::Situation sit{};
  sit.host = obs(-100.0, -3.0, 12.0, 0.3);
  sit.leader = obs(-65.0, -3.0, 5.0, 0.2);
  sit.neighbour = obs(-120.0, 1.0, 10.0, 0.25);
  sit.nv_leader.valid = false;
  sit.y_lane = Meters::from_double(-3.0);
  sit.alpha_side = -1;
  sit.alpha_fixed = false;
  return sit;
}
constexpr decision::Situation kSituation = make_situation();
constexpr decision::Params kDecisionA = decision::make_params(params::kHlmA);
constexpr decision::Params kDecisionB = decision::make_params(params::kHlmB);
constexpr bench_float::BelcmParams kBelcmA = bench_float::make_belcm_params(steering::kHlmA);
// The same set with the learning gate open from the first step: the step that learns (normalised
// LMS, its division, the projections), the cycle's worst BELCM step.
constexpr steering::Params open_gate(steering::Params p) {
  p.hold_cycles = 0U;
  return p;
}
constexpr steering::Params kHlmALearning = open_gate(steering::kHlmA);
constexpr bench_float::BelcmParams kBelcmALearning = bench_float::make_belcm_params(kHlmALearning);
constexpr steering::Inputs kSteerIn{Meters::from_double(-2.9), Radians::from_double(0.02),
                                    MetersPerSecond::from_double(12.0), Meters::from_double(1.0)};

volatile uint64_t g_div_n = 0, g_div_d = 1;

steering::LateralController g_steer;
bench_float::Belcm g_steer_f;
decision::GameSolver g_game;
bench_float::Game g_game_f;

// What the kernels returned, printed side by side (fixed beside float).
struct Results {
  Q16 kappa;
  float kappa_f = 0.0f;
  Radians delta_f;
  float delta_f_f = 0.0f;
  Radians delta_f_learning;
  float delta_f_learning_f = 0.0f;
  Radians delta_f_arc, delta_f_clothoid;
  float delta_f_arc_f = 0.0f, delta_f_clothoid_f = 0.0f;
  decision::GameResult game{};
  bench_float::Result game_f{};
};

void bench_division() {
  // libgcc's 64-bit division (__aeabi_uldivmod -> __udivmoddi4): 11 % of a cycle by count of
  // calls (fixed-point div<>, the game's 1/(d^2 + eps)); its cost per call, for the note.
  name("64-bit division, libgcc (2^46 + 12345) / 6553600");
  g_div_n = (uint64_t{1} << 46) + 12345U;
  g_div_d = 6553600U;
  const uint64_t dn = g_div_n, dd = g_div_d;
  hlad_bench_begin();
  const uint64_t dq = dn / dd;
  hlad_bench_end();
  g_div_n = dq;
}

void bench_kappa(Results& r) {
  // kappa lookup
  name("kappa lookup, fixed (Q16 bilinear)");
  hlad_bench_begin();
  r.kappa =
      aggressiveness::kappa_lookup(MetersPerSecond::from_raw(g_v_raw), RadiansPerSecond::from_raw(g_r_raw));
  hlad_bench_end();
  g_sink = r.kappa.raw();
  name("kappa lookup, float");
  hlad_bench_begin();
  r.kappa_f = bench_float::kappa_lookup(g_vf, g_rf);
  hlad_bench_end();
  g_sinkf = r.kappa_f;
}

// BELCM step, after 5 warm-up steps (the far-point derivative has its previous sample): with the
// shipped set the gate is still closed (lane keeping has not lasted learn_hold yet), with the open
// gate the step learns.
void bench_belcm_step(const steering::Params& p, const bench_float::BelcmParams& pf, const char* fixed_name,
                      const char* float_name, Radians* out, float* out_f) {
  g_steer.configure(p);
  g_steer_f.configure(pf);
  const steering::Inputs in = kSteerIn;
  const bench_float::BelcmIn in_f{-2.9f, 0.02f, 12.0f, 1.0f};
  for (int i = 0; i < 5; ++i) {
    g_sink = g_steer.step(in).delta_f.raw();
    g_sinkf = g_steer_f.step(in_f);
  }
  name(fixed_name);
  hlad_belcm_begin();
  hlad_bench_begin();
  *out = g_steer.step(in).delta_f;
  hlad_bench_end();
  hlad_belcm_end();
  g_sink = out->raw();
  name(float_name);
  hlad_bench_begin();
  *out_f = g_steer_f.step(in_f);
  hlad_bench_end();
  g_sinkf = *out_f;
}

// The lane model's curve terms (docs/model.md, "Road geometry"): the same step at 16.67 m/s in
// the right lane of a 250 m radius left curve (c2 4 1/km, the inner edge 1.9 m to the left: the
// tangent point, the curve's feed-forward), and on the 60 m clothoid into it (c3 67 1/km^2: the far
// point on the clothoid); beside the straight road's step above, their cost in a cycle; the float
// twin on the same inputs.
void bench_belcm_curve(const char* what, const char* what_f, Q16 kappa_per_km, int16_t rate_per_km2,
                       Radians* out, float* out_f) {
  steering::Inputs in{Meters::from_double(-3.1), Radians::from_double(0.01),
                      MetersPerSecond::from_double(16.67), Meters::from_double(-3.0)};
  in.kappa_per_km = kappa_per_km;
  in.inner_edge = Meters::from_double(1.9);
  in.kappa_rate_per_km2 = rate_per_km2;
  const bench_float::BelcmIn in_f{-3.1f,
                                  0.01f,
                                  16.67f,
                                  -3.0f,
                                  static_cast<float>(kappa_per_km.raw()) * (1.0f / 65536.0f),
                                  1.9f,
                                  static_cast<float>(rate_per_km2)};
  g_steer.configure(steering::kHlmA);
  g_steer_f.configure(kBelcmA);
  for (int i = 0; i < 5; ++i) {
    g_sink = g_steer.step(in).delta_f.raw();
    g_sinkf = g_steer_f.step(in_f);
  }
  name(what);
  hlad_bench_begin();
  *out = g_steer.step(in).delta_f;
  hlad_bench_end();
  g_sink = out->raw();
  name(what_f);
  hlad_bench_begin();
  *out_f = g_steer_f.step(in_f);
  hlad_bench_end();
  g_sinkf = *out_f;
}

void bench_belcm(Results& r) {
  bench_belcm_step(steering::kHlmA, kBelcmA, "BELCM step, fixed (W48 gains)", "BELCM step, float", &r.delta_f,
                   &r.delta_f_f);
  bench_belcm_step(kHlmALearning, kBelcmALearning, "BELCM step, fixed, learning (W48 gains)",
                   "BELCM step, float, learning", &r.delta_f_learning, &r.delta_f_learning_f);
  bench_belcm_curve("BELCM step, fixed, on a 250 m arc (c2 4 1/km)", "BELCM step, float, on the 250 m arc",
                    Q16::from_double(4.0), 0, &r.delta_f_arc, &r.delta_f_arc_f);
  bench_belcm_curve("BELCM step, fixed, on the clothoid into it (c2 2 1/km, c3 67 1/km^2)",
                    "BELCM step, float, on the clothoid", Q16::from_double(2.0), 67, &r.delta_f_clothoid,
                    &r.delta_f_clothoid_f);
}

void bench_game(Results& r) {
  // One full game solve (13 NV columns x 26 host rows).
  const decision::Situation& sit = kSituation;
  g_game.configure(kDecisionA);
  name("game solve, fixed (full, all slices)");
  hlad_solve_begin();
  hlad_bench_begin();
  r.game = g_game.solve(sit);
  hlad_bench_end();
  hlad_solve_end();
  g_sink = r.game.hv_ax.raw() + r.game.alpha;
  // The same solve slice by slice, as the cycle runs it.
  g_game.start(sit);
  for (int s = 0; s < decision::kCyclesPerSolve; ++s) {
    Line line;
    line.str("bench_kernel[")
        .i32(g_index++)
        .str("] game slice ")
        .i32(s + 1)
        .str(" of ")
        .i32(decision::GameSolver::slices_needed())
        .str(", fixed")
        .flush();
    hlad_bench_begin();
    const bool done = g_game.run_slice();
    hlad_bench_end();
    if (done) {
      break;
    }
  }
  bench_float::Situation sf_sit{};
  sf_sit.host = bench_float::Car{true, -100.0f, -3.0f, 12.0f, 0.0f, 0.3f, 4.5f, 1.8f};
  sf_sit.leader = bench_float::Car{true, -65.0f, -3.0f, 5.0f, 0.0f, 0.2f, 4.5f, 1.8f};
  sf_sit.neighbour = bench_float::Car{true, -120.0f, 1.0f, 10.0f, 0.0f, 0.25f, 4.5f, 1.8f};
  sf_sit.nv_leader.valid = false;
  sf_sit.y_lane = -3.0f;
  sf_sit.alpha_side = -1;
  name("game solve, float (full)");
  hlad_bench_begin();
  r.game_f = g_game_f.solve(sf_sit);
  hlad_bench_end();
  g_sinkf = r.game_f.hv_ax;
}

// Every job of one solve on its own (GameSolver::run_job), in situations that load different jobs:
// the bench's (a change), the NV 10 m behind and closing (the trigger's exp band), the NV
// alongside with its own leader and the host off its lane centre (steered lane-keeping rows), a
// started change half-way across (steered rows, alpha fixed), and no leader (lane keeping played,
// the change rows' room still evaluated), with HLM-A's and HLM-B's parameter sets (HLM-B: the
// field's exponent 4), each solved as the ECU does (pruned) and with every row evaluated (the
// pruning skips most change rows' other cells, so the exhaustive solves load every job kind). The
// lines carry the job's weight in this solve; tools/image_test.py checks each count against it.
const char* job_name(const decision::GameSolver& g, int j) {
  using G = decision::GameSolver;
  if (g.job_weight_now(j) == G::kWeightSkipped) {
    return "skipped";
  }
  switch (G::job_kind(j)) {
    case G::Job::kNv:
      return "nv trajectory";
    case G::Job::kChangeHost:
      return "change host";
    case G::Job::kChangeSteady:
      return "change steady cell";
    case G::Job::kKeepHost:
      return "keep host";
    case G::Job::kKeepRow:
      return "keep row";
    case G::Job::kChangeRest:
      return "change row rest";
    case G::Job::kSearch:
      break;
  }
  return "search";
}

void bench_game_jobs(const decision::Situation& base) {
  decision::Situation sits[5] = {base, base, base, base, base};
  sits[1].neighbour = obs(-110.0, 1.0, 13.0, 0.6);
  sits[2].neighbour = obs(-100.5, 1.0, 12.0, 0.6);
  sits[2].nv_leader = obs(-80.0, 1.0, 9.0, 0.4);
  sits[2].host.y = Meters::from_double(-2.6);
  sits[2].host.yaw = Radians::from_double(0.03);
  sits[3].host.y = Meters::from_double(-1.2);
  sits[3].host.yaw = Radians::from_double(0.06);
  sits[3].neighbour = obs(-112.0, 1.0, 11.0, 0.5);
  sits[3].alpha_fixed = true;
  sits[3].fixed_alpha = -1;
  sits[3].lc_elapsed = Seconds::from_double(1.3);
  sits[4].leader.valid = false;
  for (int k = 0; k < 20; ++k) {  // both models' parameter sets, pruned and exhaustive
    const decision::Situation& sit = sits[k % 5];
    g_game.configure(k % 10 < 5 ? kDecisionA : kDecisionB);
    if (k < 10) {
      g_game.start(sit);
    } else {
      g_game.start_exhaustive(sit);
    }
    for (int j = 0; j < decision::GameSolver::kJobCount; ++j) {
      Line line;
      line.str("bench_kernel[")
          .i32(g_index++)
          .str("] game job ")
          .str(job_name(g_game, j))
          .str(" (weight ")
          .i32(g_game.job_weight_now(j) * 100)
          .str(")")
          .flush();
      hlad_bench_begin();
      const bool done = g_game.run_job();
      hlad_bench_end();
      g_sink = done ? 1 : 0;
    }
  }
}

secoc::Cmac g_cmac;
secoc::Transmitter g_tx;
secoc::Receiver g_rx;
volatile uint32_t g_mac_sink = 0;

// SecOC on the ECU's frames: the key set-up once at start, then per cycle the two commands
// authenticated in one AES call and the two actuator status frames verified in one batch.
void bench_secoc() {
  name("SecOC key set-up: AES-128 key schedule + CMAC subkeys (once at start)");
  hlad_bench_begin();
  g_cmac.configure(secoc::testing::kTestKey);
  hlad_bench_end();
  g_tx.configure(secoc::TxParams{&g_cmac, 0x12345678U, 10});
  hal::CanFrame a, b;
  a.id = 0x100;
  b.id = 0x101;
  a.dlc = b.dlc = 8;
  for (uint8_t i = 0; i < 8; ++i) {
    a.data[i] = static_cast<uint8_t>(0x11U * i);
    b.data[i] = static_cast<uint8_t>(0x21U * i);
  }
  name("SecOC: one frame authenticated (CMAC of 13 bytes, one AES call)");
  hlad_bench_begin();
  g_tx.protect(&a, 0x100);
  hlad_bench_end();
  name("SecOC: two frames authenticated in one AES call (the ECU's commands)");
  hlad_bench_begin();
  g_tx.protect2(&a, 0x100, &b, 0x101);
  hlad_bench_end();
  secoc::RxParams rp{};
  rp.cmac = &g_cmac;
  rp.channels[0] = secoc::Channel{0x100, 0x100};
  rp.channels[1] = secoc::Channel{0x101, 0x101};
  rp.channel_count = 2;
  rp.window = 128;
  rp.known_freshness = 0x12345678U;
  g_rx.configure(rp);
  const hal::CanFrame* frames[2] = {&a, &b};
  secoc::Verdict v[2];
  name("SecOC: two frames verified in one batch (the actuator status)");
  hlad_bench_begin();
  g_rx.verify(frames, 2, v, 2);
  hlad_bench_end();
  g_mac_sink = static_cast<uint32_t>(v[0] == secoc::Verdict::kAuthentic) +
               static_cast<uint32_t>(v[1] == secoc::Verdict::kAuthentic);
}

void print_results(const Results& r) {
  Line line;
  line.str("bench: kappa fixed ")
      .fixed(r.kappa.raw(), 16, 5)
      .str(" float ")
      .fixed(static_cast<int32_t>(r.kappa_f * 65536.0f), 16, 5)
      .str("; BELCM delta_f fixed ")
      .fixed(r.delta_f.raw(), 24, 6)
      .str(" float ")
      .fixed(static_cast<int32_t>(r.delta_f_f * 16777216.0f), 24, 6)
      .str(" rad; learning fixed ")
      .fixed(r.delta_f_learning.raw(), 24, 6)
      .str(" float ")
      .fixed(static_cast<int32_t>(r.delta_f_learning_f * 16777216.0f), 24, 6)
      .str(" rad")
      .flush();
  line.str("bench: BELCM delta_f on the arc fixed ")
      .fixed(r.delta_f_arc.raw(), 24, 6)
      .str(" float ")
      .fixed(static_cast<int32_t>(r.delta_f_arc_f * 16777216.0f), 24, 6)
      .str(" rad; on the clothoid fixed ")
      .fixed(r.delta_f_clothoid.raw(), 24, 6)
      .str(" float ")
      .fixed(static_cast<int32_t>(r.delta_f_clothoid_f * 16777216.0f), 24, 6)
      .str(" rad")
      .flush();
  line.str("bench: game fixed alpha ")
      .i32(r.game.alpha)
      .str(" a_x ")
      .fixed(r.game.hv_ax.raw(), 16, 2)
      .str(" nash ")
      .i32(r.game.nash_count)
      .str("; float alpha ")
      .i32(r.game_f.alpha)
      .str(" a_x ")
      .fixed(static_cast<int32_t>(r.game_f.hv_ax * 65536.0f), 16, 2)
      .str(" nash ")
      .i32(r.game_f.nash_count)
      .flush();
}
}  // namespace

bool run() {
  Results r;
  bench_division();
  bench_kappa(r);
  bench_belcm(r);
  bench_game(r);
  bench_game_jobs(kSituation);
  {
    // The bound by construction: a slice runs jobs while their weights fit the budget (one job
    // at least, none above it), and every job's count is checked against its weight.
    using G = decision::GameSolver;
    Line line;
    line.str("bench: game slice bound ")
        .i32(G::slice_bound() * 100)
        .str(" instructions (")
        .i32(G::kJobCount)
        .str(" jobs, at most ")
        .i32(G::slices_needed())
        .str(" slices of ")
        .i32(decision::kCyclesPerSolve)
        .str(")")
        .flush();
  }
  bench_secoc();
  print_results(r);
  Line line;
  line.str("bench: SecOC verified ").u32(g_mac_sink).str(" of 2 frames").flush();
  return true;
}

}  // namespace hlad::target::bench
