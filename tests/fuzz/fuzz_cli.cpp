// libFuzzer target hlad-fuzz-cli: `hlad-sim run`'s and `hlad-sim traffic`'s argument parsers
// (host_sim/cli/run_args.cpp, traffic_args.cpp) and the fault SPEC parser (host_sim/loop/faults.cpp)
// on arbitrary text. The input is split at '\n' into argv tokens (at most 32). Invariants (abort on
// a break):
//   P1 no crash, no sanitizer report, whatever the text;
//   P2 a parse either succeeds or names what is wrong (non-empty message);
//   P3 an accepted run has the required fields in range (case, competitor, duration, model), and
//      every accepted fault window is inside [0, 3600] s with its kind's options in range;
//   P4 a --fault argument that parses is re-parsed from its own text to the same fault;
//   P5 an accepted traffic command line has --out, and either shards to merge or one driver, one
//      of density and demand, ordered seeds, a duration inside the road and its faults before its end.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "host_sim/cli/run_args.hpp"
#include "host_sim/cli/traffic_args.hpp"
#include "host_sim/loop/faults.hpp"

using namespace hlad::sim;

namespace {
[[noreturn]] void broken(const char* what) {
  std::fprintf(stderr, "hlad-fuzz-cli: INVARIANT BROKEN: %s\n", what);
  std::abort();
}

void check_fault(const FaultSpec& f) {
  if (!(f.start_s >= 0.0 && f.start_s <= 3600.0)) broken("P3 fault start out of range");
  if (!(f.duration_s > 0.0 && f.duration_s <= 3600.0)) broken("P3 fault duration out of range");
  if (!(f.share > 0.0 && f.share <= 1.0)) broken("P3 share");
  if (!(f.rate >= 1.0 && f.rate <= 4000.0)) broken("P3 rate");
  if (f.flood_id > 0x7FFU) broken("P3 flood id");
  if (!std::isfinite(f.value)) broken("P3 value");
  (void)expected_mode(f);
  (void)fault_timeout_s(f);
  FaultSpec again;
  std::string err;
  if (!parse_fault_spec(f.text, &again, &err)) broken("P4 accepted fault does not re-parse");
  if (again.kind != f.kind || again.msg_id != f.msg_id || again.start_s != f.start_s ||
      again.duration_s != f.duration_s || again.signal != f.signal) {
    broken("P4 re-parse differs");
  }
}

constexpr double kRoadDuration = 150.0;  // s, the traffic road's longest episode (any bound will do)

void check_traffic(std::vector<const char*> argv) {
  argv[0] = "traffic";
  TrafficArgs t;
  std::string err;
  if (parse_traffic_args(static_cast<int>(argv.size()), argv.data(), kRoadDuration, &t, &err) != 0) {
    if (err.empty()) broken("P2 traffic arguments refused without a message");
    return;
  }
  if (t.help) return;
  if (t.out_dir.empty()) broken("P5 traffic without --out");
  if (!t.merge.empty()) return;
  if (t.driver != "hlad" && t.driver != "lc2013" && t.driver != "sl2015") broken("P5 driver");
  if (t.driver == "hlad" && t.model != "HLM-A" && t.model != "HLM-B") broken("P5 model");
  if (t.density.empty() == t.demand.empty()) broken("P5 density and demand");
  if (t.seed_from < 0 || t.seed_to < t.seed_from) broken("P5 seeds");
  if (!(t.duration_s > 0.0 && t.duration_s <= kRoadDuration)) broken("P5 duration");
  if (t.jobs < 1 || t.jobs > 64 || (t.jobs > 1 && t.traci_port > 0)) broken("P5 jobs");
  for (const auto& s : t.faults) {
    check_fault(s);
    if (s.start_s >= t.duration_s) broken("P5 fault after the episode");
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The fault parser alone on the whole text.
  FaultSpec f;
  std::string err;
  if (parse_fault_spec(text, &f, &err)) {
    check_fault(f);
  } else if (err.empty()) {
    broken("P2 fault refused without a message");
  }
  // The run command line.
  std::vector<std::string> tokens{"run"};
  size_t pos = 0;
  while (pos <= text.size() && tokens.size() < 33) {
    const size_t nl = text.find('\n', pos);
    tokens.push_back(text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos));
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  std::vector<const char*> argv;
  for (const auto& t : tokens) argv.push_back(t.c_str());
  check_traffic(argv);
  RunArgs a;
  err.clear();
  const int rc = parse_run_args(static_cast<int>(argv.size()), argv.data(), &a, &err);
  if (rc != 0) {
    if (err.empty()) broken("P2 run arguments refused without a message");
    return 0;
  }
  if (a.help) return 0;
  if (validate(a.id) != "") broken("P3 accepted an invalid scenario");
  if (!(a.duration_s > 0.0 && a.duration_s <= 3600.0)) broken("P3 duration");
  if (a.out_dir.empty()) broken("P3 no --out");
  for (const auto& s : a.faults) {
    check_fault(s);
    if (s.start_s >= a.duration_s) broken("P3 fault after the run");
  }
  return 0;
}
