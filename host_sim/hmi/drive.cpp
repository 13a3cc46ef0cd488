// hlad-sim drive / replay: the person-in-the-loop session around run_scenario.
#include "host_sim/hmi/drive.hpp"

#include <SDL2/SDL.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include "firmware/cycle/ecu.hpp"
#include "hal/loopback/loopback.hpp"
#include "host_sim/hmi/viewer.hpp"
#include "host_sim/loop/ecu_link_embedded.hpp"
#include "host_sim/loop/parse.hpp"
#include "host_sim/loop/scripted_world.hpp"
#include "host_sim/loop/vehicle_bus.hpp"

namespace hlad::sim {
namespace {

// The dashboard's neighbour kappa and APF risk are not on the CAN bus: read them from the
// embedded ECU's status after each cycle.
EcuDiag diag_of(const EmbeddedLink& link) {
  const ecu::Status& st = link.ecu_status();
  EcuDiag d;
  for (int i = 0; i < supervisor::kObjectSlots; ++i) {
    if (st.track_id[i] == kTrackIdV2) d.v2_kappa = st.kappa_track[i].to_double();
  }
  d.apf_risk = st.apf_risk.to_double();
  return d;
}

constexpr double kStep = kCycleUs * 1e-6;  // s, one control cycle

ViewFrame frame_of(const Sample& s, const EcuDiag& d) {
  ViewFrame f;
  f.t = s.t;
  const VehicleState* st[3] = {&s.host, &s.v2, &s.v3};
  for (int i = 0; i < 3; ++i) {
    f.vehicles[i].present = true;
    f.vehicles[i].x = st[i]->x;
    f.vehicles[i].y = st[i]->y;
    f.vehicles[i].yaw = st[i]->yaw;
    f.vehicles[i].length = params::kVehicle.length;
    f.vehicles[i].width = params::kVehicle.width;
  }
  f.host_vx = s.host.vx;
  f.v2_vx = s.v2.vx;
  f.mode = s.host_mode;
  f.decision = s.host_decision;
  f.lc_state = s.host_lc_state;
  f.kappa_host = s.host_kappa;
  f.kappa_neighbour = d.v2_kappa;
  f.apf_risk = d.apf_risk;
  return f;
}

// The driver of a drive: live SDL inputs or a script, the window, the real-time pacing.
class Session final : public Driver {
 public:
  Session(const DriveOptions& opt, EmbeddedLink* link, Viewer* viewer, LiveInput* live,
          const std::vector<InputRow>* script, DriveResult* out)
      : opt_(opt), link_(link), viewer_(viewer), live_(live), script_(script), out_(out) {
    t0_ = std::chrono::steady_clock::now();
  }

  DriverCommand command(const Sample& s) override {
    DriverCommand cmd;
    const size_t k = out_->inputs.size();
    out_->diag.push_back(diag_of(*link_));
    if (viewer_ != nullptr && poll_quit()) {
      cmd.stop = true;
      return cmd;
    }
    InputRow row;
    if (script_ != nullptr) {
      const InputRow* pick = nullptr;
      if (opt_.exact_inputs) {
        if (k >= script_->size()) {
          cmd.stop = true;
          return cmd;
        }
        pick = &(*script_)[k];
      } else {
        while (next_ + 1 < script_->size() && (*script_)[next_ + 1].t <= s.t + 1e-6) ++next_;
        pick = &(*script_)[next_];
      }
      row = *pick;
      if (!opt_.exact_inputs) row.source = InputSource::kScript;
    } else {
      row = live_->sample(s.t, kStep);
    }
    row.t = s.t;
    out_->inputs.push_back(row);
    if (opt_.on_input) opt_.on_input(row);
    if (viewer_ != nullptr) show(s, row);
    cmd.delta_cmd = row.delta_cmd;
    cmd.ax_cmd = row.ax_cmd;
    return cmd;
  }

 private:
  // Quit keys and window close; everything else goes to the live inputs. Space pauses.
  bool poll_quit() {
    for (;;) {
      SDL_Event e;
      while (SDL_PollEvent(&e)) {
        if (e.type == SDL_QUIT) return true;
        if (e.type == SDL_KEYDOWN && (e.key.keysym.sym == SDLK_q || e.key.keysym.sym == SDLK_ESCAPE))
          return true;
        if (e.type == SDL_KEYDOWN && e.key.keysym.sym == SDLK_SPACE && script_ == nullptr) {
          paused_ = !paused_;
          if (paused_ && have_frame_) {  // show it: the last frame with a notice
            ViewFrame f = last_frame_;
            f.notice = "paused: space resumes, q quits";
            viewer_->draw(f, opt_.driven == kDrivenHost ? 0 : 1);
            viewer_->present();
          }
          continue;
        }
        if (live_ != nullptr) live_->handle_event(e);
      }
      if (!paused_) return false;
      SDL_Delay(20);
      t0_ += std::chrono::milliseconds(20);  // the paused time does not count
    }
  }

  void show(const Sample& s, const InputRow& row) {
    ViewFrame f = frame_of(s, out_->diag.back());
    char line[200];
    std::snprintf(line, sizeof line,
                  "you drive %s | %s | steer %+.2f  throttle %.2f  brake %.2f | q quit, space pause",
                  opt_.driven == kDrivenHost ? "V1 (host)" : "V2", input_source_name(row.source),
                  row.mapped.steer, row.mapped.throttle, row.mapped.brake);
    f.status = line;
    if (live_ != nullptr) f.notice = live_->message();
    last_frame_ = f;
    have_frame_ = true;
    // The simulation runs at 100 Hz; the window shows every kFrameEvery-th step (50 Hz), fewer when
    // the wall clock is behind (a slow X server must not slow the drive down), and the screenshot's.
    const size_t k = out_->inputs.size() - 1;
    const bool paced = opt_.realtime || live_ != nullptr;
    const auto due = t0_ + std::chrono::microseconds(static_cast<int64_t>(k + 1) * kCycleUs);
    const bool shot = !opt_.screenshot.empty() && !shot_taken_ && s.t >= opt_.screenshot_at - 1e-9;
    const bool behind = paced && std::chrono::steady_clock::now() > due;
    if (shot || (k % (paced ? kFrameEvery : kFrameEveryFast) == 0 && !behind)) {
      viewer_->draw(f, opt_.driven == kDrivenHost ? 0 : 1);
      if (shot) {
        std::string err;
        if (!viewer_->save_bmp(opt_.screenshot, &err)) out_->error = err;
        shot_taken_ = true;
      }
      viewer_->present();
    }
    if (paced) std::this_thread::sleep_until(due);
  }

  static constexpr size_t kFrameEvery = 2;       // steps per frame in real time (50 Hz)
  static constexpr size_t kFrameEveryFast = 10;  // steps per frame with --fast

  const DriveOptions& opt_;
  EmbeddedLink* link_;
  Viewer* viewer_;
  LiveInput* live_;
  const std::vector<InputRow>* script_;
  DriveResult* out_;
  size_t next_ = 0;
  bool paused_ = false;
  bool shot_taken_ = false;
  ViewFrame last_frame_;
  bool have_frame_ = false;
  std::chrono::steady_clock::time_point t0_;
};

std::string json_value(const std::string& text, const std::string& key) {
  const std::string k = "\"" + key + "\":";
  const size_t p = text.find(k);
  if (p == std::string::npos) return "";
  size_t a = p + k.size();
  while (a < text.size() && (text[a] == ' ' || text[a] == '"')) ++a;
  size_t b = a;
  while (b < text.size() && text[b] != ',' && text[b] != '"' && text[b] != '\n' && text[b] != '}') ++b;
  return text.substr(a, b - a);
}

bool read_file(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

}  // namespace

DriveResult run_drive(const DriveOptions& opt) {
  DriveResult r;
  std::vector<InputRow> script;
  std::unique_ptr<Mapping> mapping;
  if (!opt.inputs_path.empty()) {
    if (!read_inputs_csv(opt.inputs_path, kKeyboardGains, &script, &r.error)) return r;
  } else {
    if (!opt.window) {
      r.error = "live input needs the window (or pass --inputs FILE.csv)";
      return r;
    }
    if (!opt.mapping_path.empty()) {
      mapping = std::make_unique<Mapping>();
      if (!load_mapping(opt.mapping_path, mapping.get(), &r.error)) return r;
    }
  }
  Viewer viewer;
  std::unique_ptr<LiveInput> live;
  if (opt.window) {
    // A wheel keeps driving when the focus is on another screen (the paper used three).
    SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
    const std::string title = std::string("hlad-sim drive: ") + set_name(opt.id.set) + " case " +
                              std::to_string(opt.id.case_no) + " vs " + opt.id.model;
    if (!viewer.open(title, &r.error)) return r;
    if (script.empty()) {
      live = std::make_unique<LiveInput>(mapping.get());
      live->open_first();
    }
  }
  EmbeddedLink link;
  Session session(opt, &link, opt.window ? &viewer : nullptr, live.get(), script.empty() ? nullptr : &script,
                  &r);
  RunOptions ro;
  ro.id = opt.id;
  if (opt.driven == kDrivenNeighbour && ro.id.set == ScenarioSet::kInteraction)
    ro.id.competitor = 2;  // unused
  ro.duration_s = opt.duration_s;
  ro.out_dir = opt.out_dir;
  ro.driver = &session;
  ro.driven = opt.driven;
  r.run = run_scenario(ro, link);
  if (!r.run.error.empty()) {
    r.error = r.run.error;
    return r;
  }
  while (!r.diag.empty() && r.diag.size() < r.run.samples.size()) r.diag.push_back(diag_of(link));
  const size_t full = static_cast<size_t>(std::lround(opt.duration_s / kStep)) + 1;
  r.stopped_early = r.run.samples.size() < full;
  if (live) {
    r.controller_removals = live->removals();
    r.message = live->message();
  }
  return r;
}

bool write_drive_files(const DriveOptions& opt, const DriveResult& r, std::string* err) {
  if (opt.out_dir.empty()) return true;
  RunOptions ro;
  ro.id = opt.id;
  ro.out_dir = opt.out_dir;
  if (!write_run_files(ro, r.run, err)) return false;
  // trajectory.csv: the run's columns, then the dashboard's ECU internals.
  const std::string traj = opt.out_dir + "/trajectory.csv";
  std::string text;
  if (!read_file(traj, &text)) {
    *err = traj + ": cannot read back";
    return false;
  }
  std::string out;
  out.reserve(text.size() + r.diag.size() * 24);
  size_t row = 0, pos = 0;
  char buf[64];
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    out.append(text, pos, nl - pos);
    if (row == 0) {
      out += ",v2_kappa,apf_risk";
    } else {
      const EcuDiag d = row - 1 < r.diag.size() ? r.diag[row - 1] : EcuDiag{};
      std::snprintf(buf, sizeof buf, ",%.4f,%.6g", d.v2_kappa, d.apf_risk);
      out += buf;
    }
    out += '\n';
    ++row;
    pos = nl + 1;
  }
  if (!write_text(traj, out)) {
    *err = traj + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  // metrics.json: the run's, plus what the drive was.
  int n_src[3] = {0, 0, 0};
  for (const InputRow& i : r.inputs) ++n_src[static_cast<int>(i.source)];
  ScenarioId id = opt.id;
  if (opt.driven == kDrivenNeighbour) id.competitor = 0;  // V2 is the person, not an IDM
  std::string mj = metrics_json(id, r.run.metrics, r.run.facts);
  const size_t close = mj.rfind("\n}");
  std::ostringstream extra;
  extra << ",\n  \"driven\": \"" << (opt.driven == kDrivenHost ? "V1" : "V2") << "\",\n"
        << "  \"input_steps\": {\"keyboard\": " << n_src[0] << ", \"controller\": " << n_src[1]
        << ", \"script\": " << n_src[2] << "},\n"
        << "  \"stopped_early\": " << (r.stopped_early ? "true" : "false");
  mj.insert(close, extra.str());
  const std::string mpath = opt.out_dir + "/metrics.json";
  if (!write_text(mpath, mj)) {
    *err = mpath + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  if (!write_inputs_csv(opt.out_dir + "/inputs.csv", r.inputs, err)) return false;
  std::ostringstream dj;
  dj << "{\n  \"set\": \"" << set_name(opt.id.set) << "\",\n  \"case\": " << opt.id.case_no
     << ",\n  \"model\": \"" << opt.id.model << "\",\n  \"as\": \""
     << (opt.driven == kDrivenHost ? "V1" : "V2") << "\",\n  \"competitor\": "
     << (opt.driven == kDrivenHost && opt.id.set == ScenarioSet::kInteraction
             ? std::to_string(opt.id.competitor)
             : std::string("null"))
     << ",\n  \"duration_s\": " << opt.duration_s << ",\n  \"steps\": " << r.inputs.size()
     << ",\n  \"stopped_early\": " << (r.stopped_early ? "true" : "false") << "\n}\n";
  const std::string dpath = opt.out_dir + "/drive.json";
  if (!write_text(dpath, dj.str())) {
    *err = dpath + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  return true;
}

bool read_drive_json(const std::string& path, DriveOptions* opt, std::string* err) {
  std::string text;
  if (!read_file(path, &text)) {
    *err = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  DriveOptions o;
  if (!parse_set(json_value(text, "set"), &o.id.set)) {
    *err = path + ": no valid \"set\"";
    return false;
  }
  if (!parse_int(json_value(text, "case"), &o.id.case_no)) {
    *err = path + ": no valid \"case\"";
    return false;
  }
  o.id.model = json_value(text, "model");
  const std::string as = json_value(text, "as");
  if (as != "V1" && as != "V2") {
    *err = path + ": \"as\" must be V1 or V2";
    return false;
  }
  o.driven = as == "V1" ? kDrivenHost : kDrivenNeighbour;
  const std::string c = json_value(text, "competitor");
  if (c != "null" && !parse_int(c, &o.id.competitor)) {
    *err = path + ": no valid \"competitor\"";
    return false;
  }
  if (!parse_double(json_value(text, "duration_s"), &o.duration_s) ||
      !(o.duration_s > 0.0 && o.duration_s <= 3600.0)) {
    *err = path + ": no valid \"duration_s\"";
    return false;
  }
  ScenarioId check = o.id;
  if (o.driven == kDrivenNeighbour && check.set == ScenarioSet::kInteraction) check.competitor = 2;
  const std::string bad = validate(check);
  if (!bad.empty()) {
    *err = path + ": " + bad;
    return false;
  }
  *opt = o;
  return true;
}

std::string compare_files(const std::string& a, const std::string& b) {
  std::string ta, tb;
  if (!read_file(a, &ta)) return a + ": cannot read";
  if (!read_file(b, &tb)) return b + ": cannot read";
  if (ta == tb) return "";
  size_t i = 0;
  while (i < ta.size() && i < tb.size() && ta[i] == tb[i]) ++i;
  int line = 1;
  for (size_t k = 0; k < i; ++k) line += ta[k] == '\n' ? 1 : 0;
  return a + " and " + b + " differ from line " + std::to_string(line) + " (" + std::to_string(ta.size()) +
         " vs " + std::to_string(tb.size()) + " bytes)";
}

}  // namespace hlad::sim
