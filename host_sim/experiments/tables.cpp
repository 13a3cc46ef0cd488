// Table runs and the paper-layout printing.
#include "host_sim/experiments/tables.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>

#include <unistd.h>

namespace hlad::sim {

std::vector<ScenarioId> all_cases() {
  std::vector<ScenarioId> ids;
  for (int c = 1; c <= 9; ++c) {
    for (const auto* m : params::kModels) ids.push_back({ScenarioSet::kConstantSpeed, c, 0, m->name});
  }
  for (int comp = 1; comp <= 3; ++comp) {
    for (int c = 1; c <= 3; ++c) {
      for (const auto* m : params::kModels) {
        ids.push_back({ScenarioSet::kInteraction, c, comp, m->name});
      }
    }
  }
  return ids;
}

std::string run_dir(const std::string& dir, const std::string& run_name) {
  return dir + "/runs/" + run_name;
}

std::vector<CaseResult> run_cases(const std::vector<ScenarioId>& ids, int jobs,
                                  const std::function<std::unique_ptr<EcuLink>()>& make_link,
                                  const std::string& out_dir, bool progress) {
  std::vector<CaseResult> out(ids.size());
  std::atomic<size_t> next{0};
  std::atomic<size_t> done{0};
  std::mutex print_mutex;
  const bool tty = ::isatty(2) != 0;
  auto worker = [&]() {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= ids.size()) return;
      RunOptions opt;
      opt.id = ids[i];
      opt.write_can_log = false;
      if (!out_dir.empty()) opt.out_dir = run_dir(out_dir, run_name(ids[i]));
      std::unique_ptr<EcuLink> link = make_link();
      RunResult r = run_scenario(opt, *link);
      CaseResult& c = out[i];
      c.id = ids[i];
      c.metrics = r.metrics;
      c.facts = r.facts;
      c.error = r.error;
      std::string err;
      if (c.error.empty() && !write_run_files(opt, r, &err)) c.error = err;
      const size_t d = done.fetch_add(1) + 1;
      if (progress) {
        std::lock_guard<std::mutex> lock(print_mutex);
        // One line rewritten in place on a terminal; a line per 6 runs into a log.
        if (tty) {
          std::fprintf(stderr, "\rtables: %zu/%zu runs done (%s)            ", d, ids.size(),
                       run_name(ids[i]).c_str());
          if (d == ids.size()) std::fprintf(stderr, "\n");
        } else if (d % 6 == 0 || d == ids.size()) {
          std::fprintf(stderr, "tables: %zu/%zu runs done\n", d, ids.size());
        }
      }
    }
  };
  if (jobs < 1) jobs = 1;
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return out;
}

namespace {

std::string cell(const std::optional<double>& v, int prec) {
  if (!v) return "--";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, *v);
  return b;
}
std::string cell(double v, int prec) {
  return cell(std::optional<double>(v), prec);
}

struct Row {
  const char* name;
  std::string (*get)(const Metrics&);
};
const Row kRows[] = {
    {"TTL / (s)", [](const Metrics& m) { return cell(m.ttl_s, 2); }},
    {"LCT / (s)", [](const Metrics& m) { return cell(m.lct_s, 2); }},
    {"SY / (m)", [](const Metrics& m) { return cell(m.sy_m, 2); }},
    {"vx Max / (m/s)", [](const Metrics& m) { return cell(m.vx_max_mps, 2); }},
    {"vx Avg / (m/s)", [](const Metrics& m) { return cell(m.vx_avg_mps, 2); }},
    {"kappa Avg", [](const Metrics& m) { return cell(m.kappa_avg, 2); }},
    {"min gap / (m)", [](const Metrics& m) { return cell(m.min_gap_m, 2); }},
    {"yielded", [](const Metrics& m) { return std::string(m.yielded ? "yes" : "no"); }},
};

const CaseResult* find(const std::vector<CaseResult>& r, ScenarioSet s, int c, int comp,
                       const std::string& model) {
  for (const auto& x : r) {
    if (x.id.set == s && x.id.case_no == c && x.id.competitor == comp && x.id.model == model) return &x;
  }
  return nullptr;
}

}  // namespace

std::string format_table_iii(const std::vector<CaseResult>& r) {
  std::ostringstream o;
  o << "Table III (constant-speed set, Table II cases): host V1 driven by HLM-A / HLM-B\n";
  char b[64];
  std::snprintf(b, sizeof b, "%-16s", "");
  o << b;
  for (int c = 1; c <= 9; ++c) {
    std::snprintf(b, sizeof b, "| %-13s", ("Case " + std::to_string(c)).c_str());
    o << b;
  }
  o << "\n";
  std::snprintf(b, sizeof b, "%-16s", "");
  o << b;
  for (int c = 1; c <= 9; ++c) o << "| HLM-A  HLM-B ";
  o << "\n";
  for (const Row& row : kRows) {
    std::snprintf(b, sizeof b, "%-16s", row.name);
    o << b;
    for (int c = 1; c <= 9; ++c) {
      o << "|";
      for (const char* m : {"HLM-A", "HLM-B"}) {
        const CaseResult* x = find(r, ScenarioSet::kConstantSpeed, c, 0, m);
        std::snprintf(b, sizeof b, " %6s", x && x->error.empty() ? row.get(x->metrics).c_str() : "err");
        o << b;
      }
      o << " ";
    }
    o << "\n";
  }
  return o.str();
}

std::string format_table_v(const std::vector<CaseResult>& r) {
  std::ostringstream o;
  o << "Table V (interaction set): host V1 driven by HLM-A / HLM-B vs Competitor-1/2/3 (IDM)\n";
  char b[64];
  std::snprintf(b, sizeof b, "%-14s %-16s", "", "");
  o << b;
  for (int c = 1; c <= 3; ++c) {
    std::snprintf(b, sizeof b, "| %-13s", ("Case " + std::to_string(c)).c_str());
    o << b;
  }
  o << "\n";
  std::snprintf(b, sizeof b, "%-14s %-16s", "vs", "");
  o << b;
  for (int c = 1; c <= 3; ++c) o << "| HLM-A  HLM-B ";
  o << "\n";
  for (int comp = 1; comp <= 3; ++comp) {
    bool first = true;
    for (const Row& row : kRows) {
      std::snprintf(b, sizeof b, "%-14s %-16s", first ? ("Competitor-" + std::to_string(comp)).c_str() : "",
                    row.name);
      first = false;
      o << b;
      for (int c = 1; c <= 3; ++c) {
        o << "|";
        for (const char* m : {"HLM-A", "HLM-B"}) {
          const CaseResult* x = find(r, ScenarioSet::kInteraction, c, comp, m);
          std::snprintf(b, sizeof b, " %6s", x && x->error.empty() ? row.get(x->metrics).c_str() : "err");
          o << b;
        }
        o << " ";
      }
      o << "\n";
    }
  }
  return o.str();
}

std::string metrics_csv(const std::vector<CaseResult>& r) {
  std::string s = std::string(kMetricsCsvHeader) + "\n";
  for (const auto& x : r) {
    if (x.error.empty()) s += metrics_csv_row(x.id, x.metrics) + "\n";
  }
  return s;
}

}  // namespace hlad::sim
