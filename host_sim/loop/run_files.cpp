// Run files: CSV, JSON, candump log.
#include "host_sim/loop/run_files.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "host_sim/loop/parse.hpp"

namespace hlad::sim {

bool make_dirs(const std::string& path) {
  std::string cur;
  std::stringstream ss(path);
  std::string part;
  if (!path.empty() && path[0] == '/') cur = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) return false;
  }
  return true;
}

bool write_trajectory_csv(const std::string& path, const std::vector<Sample>& samples) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  std::fprintf(f, "%s\n", kTrajectoryHeader);
  for (const Sample& s : samples) {
    std::fprintf(f,
                 "%.2f,%.6f,%.6f,%.6f,%.7f,%.7f,%.4f,%.4f,%d,%d,%.6f,%.6f,%.6f,%.7f,%.6f,%.6f,%.6f,"
                 "%.7f,%.5f,%.5f,%.7f,%d,%.3f,%.5f,%d\n",
                 s.t, s.host.x, s.host.y, s.host.vx, s.host.yaw, s.host_delta_f, s.host_ax_cmd, s.host_kappa,
                 s.host_mode, s.host_decision, s.v2.x, s.v2.y, s.v2.vx, s.v2.yaw, s.v3.x, s.v3.y, s.v3.vx,
                 s.v3.yaw, s.host_ax, s.host_delta_cmd, s.host_yaw_rate, s.host_lc_state, s.host_target_y,
                 s.v2_ax, s.v2_triggered);
  }
  return std::fclose(f) == 0;
}

const std::vector<double>* Table::col(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &cols[i];
  }
  return nullptr;
}

std::string read_csv(const std::string& path, Table* out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open (" + std::strerror(errno) + ")";
  std::string line;
  if (!std::getline(in, line)) return path + ": empty file";
  out->names.clear();
  out->cols.clear();
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) out->names.push_back(name);
  }
  out->cols.assign(out->names.size(), {});
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    size_t c = 0;
    while (std::getline(ss, cell, ',')) {
      if (c >= out->names.size()) return path + ":" + std::to_string(lineno) + ": too many fields";
      double v = 0.0;
      if (!parse_double(cell, &v)) {
        return path + ":" + std::to_string(lineno) + ": field " + out->names[c] + " is not a number ('" +
               cell + "')";
      }
      out->cols[c++].push_back(v);
    }
    if (c != out->names.size()) return path + ":" + std::to_string(lineno) + ": too few fields";
  }
  return "";
}

namespace {

std::string num(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
std::string opt_json(const std::optional<double>& v, int prec) {
  return v ? num(*v, prec) : "null";
}
std::string opt_csv(const std::optional<double>& v, int prec) {
  return v ? num(*v, prec) : "";
}
std::string opt_text(const std::optional<double>& v, int prec) {
  return v ? num(*v, prec) : "--";
}

}  // namespace

std::string metrics_json(const ScenarioId& id, const Metrics& m, const RunFacts& f) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"set\": \"" << set_name(id.set) << "\",\n";
  o << "  \"case\": " << id.case_no << ",\n";
  o << "  \"model\": \"" << id.model << "\",\n";
  o << "  \"competitor\": " << (id.competitor > 0 ? std::to_string(id.competitor) : "null") << ",\n";
  o << "  \"ttl_s\": " << opt_json(m.ttl_s, 3) << ",\n";
  o << "  \"lct_s\": " << opt_json(m.lct_s, 3) << ",\n";
  o << "  \"sy_m\": " << opt_json(m.sy_m, 3) << ",\n";
  o << "  \"vx_max_mps\": " << num(m.vx_max_mps, 3) << ",\n";
  o << "  \"vx_avg_mps\": " << num(m.vx_avg_mps, 3) << ",\n";
  o << "  \"kappa_avg\": " << num(m.kappa_avg, 3) << ",\n";
  o << "  \"min_gap_m\": " << num(m.min_gap_m, 3) << ",\n";
  o << "  \"yielded\": " << (m.yielded ? "true" : "false") << ",\n";
  o << "  \"decision_times_s\": [";
  for (size_t i = 0; i < m.decision_times_s.size(); ++i) {
    o << (i ? ", " : "") << num(m.decision_times_s[i], 2);
  }
  o << "],\n";
  o << "  \"duration_s\": " << num(m.duration_s, 2) << ",\n";
  o << "  \"transport\": \"" << f.transport << "\",\n";
  o << "  \"frames_sent\": " << f.frames_sent << ",\n";
  o << "  \"frames_received\": " << f.frames_received << ",\n";
  o << "  \"e2e_checksum_errors\": " << f.e2e_checksum_errors << ",\n";
  o << "  \"e2e_counter_errors\": " << f.e2e_counter_errors << ",\n";
  o << "  \"command_timeouts\": " << f.command_timeouts << ",\n";
  o << "  \"missed_cycles\": " << f.missed_cycles << ",\n";
  o << "  \"mode_max\": " << f.mode_max << ",\n";
  o << "  \"competitor_trigger_s\": "
    << (f.competitor_trigger_s >= 0 ? num(f.competitor_trigger_s, 3) : "null") << "\n";
  o << "}\n";
  return o.str();
}

bool write_text(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && ok;
}

std::string metrics_csv_row(const ScenarioId& id, const Metrics& m) {
  std::ostringstream o;
  o << set_name(id.set) << ',' << id.case_no << ',' << id.model << ','
    << (id.competitor > 0 ? std::to_string(id.competitor) : "") << ',' << opt_csv(m.ttl_s, 3) << ','
    << opt_csv(m.lct_s, 3) << ',' << opt_csv(m.sy_m, 3) << ',' << num(m.vx_max_mps, 3) << ','
    << num(m.vx_avg_mps, 3) << ',' << num(m.kappa_avg, 3) << ',' << num(m.min_gap_m, 3);
  return o.str();
}

std::string metrics_text(const ScenarioId& id, const Metrics& m, const RunFacts& f) {
  std::ostringstream o;
  o << run_name(id) << " (" << f.transport << ")\n";
  o << "  TTL        " << opt_text(m.ttl_s, 2) << " s\n";
  o << "  LCT        " << opt_text(m.lct_s, 2) << " s\n";
  o << "  SY         " << opt_text(m.sy_m, 2) << " m\n";
  o << "  vx max     " << num(m.vx_max_mps, 2) << " m/s\n";
  o << "  vx avg     " << num(m.vx_avg_mps, 2) << " m/s\n";
  o << "  kappa avg  " << num(m.kappa_avg, 2) << "\n";
  o << "  min gap    " << num(m.min_gap_m, 2) << " m\n";
  o << "  yielded    " << (m.yielded ? "yes" : "no") << "\n";
  o << "  decisions  ";
  for (double t : m.decision_times_s) o << num(t, 2) << " ";
  o << "s\n";
  o << "  E2E at the actuators: " << f.e2e_checksum_errors << " checksum, " << f.e2e_counter_errors
    << " counter, " << f.command_timeouts << " timeouts\n";
  return o.str();
}

CanLog::~CanLog() {
  close();
}

bool CanLog::open(const std::string& path, const std::string& iface) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  iface_ = iface;
  return file_ != nullptr;
}

void CanLog::log(uint64_t t_us, const hal::CanFrame& f) {
  if (file_ == nullptr) return;
  std::fprintf(file_, "(%" PRIu64 ".%06" PRIu64 ") %s %03" PRIX32 "#", t_us / 1000000, t_us % 1000000,
               iface_.c_str(), f.id);
  // The data bytes in hex, formatted here: a printf per byte was most of a traffic episode's logging.
  static constexpr char kHex[] = "0123456789ABCDEF";
  char hex[2 * 8 + 1];
  int n = 0;
  for (int i = 0; i < f.dlc && i < 8; ++i) {
    hex[n++] = kHex[f.data[i] >> 4];
    hex[n++] = kHex[f.data[i] & 0x0F];
  }
  hex[n++] = '\n';
  std::fwrite(hex, 1, static_cast<size_t>(n), file_);
}

void CanLog::close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace hlad::sim
