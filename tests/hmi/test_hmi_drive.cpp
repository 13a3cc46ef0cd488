// Scripted drives (host_sim/hmi/drive.hpp) without a window: the person's commands reach the car they
// drive (hand-worked speed through the powertrain lag), a drive's recording equals its replay byte
// for byte (trajectory.csv, can.log, metrics.json, inputs.csv), replays are deterministic, a drive
// ended early replays to the same end, and the command line (drive, replay, ts) works on them.
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "host_sim/hmi/drive.hpp"
#include "tests/cmocka_cxx.hpp"

using namespace hlad::sim;

namespace {

const std::string kTmp = HLAD_TEST_TMP;

std::string write_script(const std::string& name, const std::string& body) {
  const std::string p = kTmp + "/" + name;
  std::ofstream f(p);
  f << body;
  return p;
}

// V2: 0.6 throttle for 3 s, a small swerve left and back, then brakes.
const char* kV2Script =
    "# scripted V2 for tests/hmi\n"
    "t,steer,throttle,brake\n"
    "0,0,0.6,0\n"
    "3,0.2,0,0\n"
    "3.5,-0.2,0,0\n"
    "4,0,0,0.3\n"
    "6,0,0.3,0\n";

DriveOptions v2_options(const std::string& out) {
  DriveOptions o;
  o.id.set = ScenarioSet::kInteraction;
  o.id.case_no = 2;
  o.id.model = "HLM-A";
  o.driven = kDrivenNeighbour;
  o.duration_s = 8.0;
  o.out_dir = out;
  o.inputs_path = write_script("v2_script.csv", kV2Script);
  o.window = false;
  o.realtime = false;
  return o;
}

DriveResult drive_and_write(const DriveOptions& o) {
  DriveResult r = run_drive(o);
  if (!r.error.empty()) fail_msg("drive: %s", r.error.c_str());
  std::string err;
  if (!write_drive_files(o, r, &err)) fail_msg("write: %s", err.c_str());
  return r;
}

DriveResult replay(const std::string& dir, const std::string& out) {
  DriveOptions o;
  std::string err;
  if (!read_drive_json(dir + "/drive.json", &o, &err)) fail_msg("%s", err.c_str());
  o.inputs_path = dir + "/inputs.csv";
  o.exact_inputs = true;
  o.window = false;
  o.realtime = false;
  o.out_dir = out;
  return drive_and_write(o);
}

void assert_same_files(const std::string& a, const std::string& b) {
  for (const char* f : {"trajectory.csv", "can.log", "metrics.json", "inputs.csv", "drive.json"}) {
    const std::string d = compare_files(a + "/" + f, b + "/" + f);
    if (!d.empty()) fail_msg("%s", d.c_str());
  }
}

void test_scripted_v2_drive_reaches_v2_through_its_powertrain(void** /*state*/) {
  const DriveResult r = drive_and_write(v2_options(kTmp + "/v2_a"));
  assert_int_equal(r.run.samples.size(), 801);
  assert_int_equal(r.inputs.size(), 800);
  assert_false(r.stopped_early);
  // Case 2: V2 starts at 10.5 m/s (docs/model.md, "Scenarios"). a_cmd = 0.6 * 2.5 m/s^2 through the lag tau =
  // 0.25 s: v(3) = 10.5 + 1.5 (3 - 0.25 (1 - e^-12)) = 14.6250.
  const Sample& s3 = r.run.samples[300];
  HLAD_ASSERT_NEAR(s3.t, 3.0, 1e-12);
  std::printf("V2 v_x at 3 s: %.5f m/s (hand: 14.62500)\n", s3.v2.vx);
  HLAD_ASSERT_NEAR(s3.v2.vx, 14.625, 0.002);
  HLAD_ASSERT_NEAR(s3.v2.y, 1.0, 1e-12);  // no steering yet
  // The swerve moved V2 left; the IDM competitor never steers.
  double y_max = 0.0;
  for (const Sample& s : r.run.samples) y_max = std::max(y_max, s.v2.y);
  std::printf("V2 swerve: max Y %.3f m\n", y_max);
  assert_true(y_max > 1.05);
  // Braking at 0.3 * 8 m/s^2 from 4 s: V2 slower at 6 s than at 4 s.
  assert_true(r.run.samples[600].v2.vx < r.run.samples[400].v2.vx - 3.0);
  // The dashboard's ECU internals were recorded for every sample.
  assert_int_equal(r.diag.size(), r.run.samples.size());
  assert_true(r.diag[500].v2_kappa >= 0.0 && r.diag[500].v2_kappa <= 1.0);
  // inputs.csv: one row per step, source script, the commands of the script's rows.
  HLAD_ASSERT_NEAR(r.inputs[310].delta_cmd, 0.2 * kKeyboardGains.steer_max_rad, 1e-15);
  HLAD_ASSERT_NEAR(r.inputs[450].ax_cmd, -0.3 * kKeyboardGains.brake_max, 1e-15);
  assert_int_equal(static_cast<int>(r.inputs[0].source), static_cast<int>(InputSource::kScript));
}

void test_v2_drive_recording_matches_its_replay_byte_for_byte(void** /*state*/) {
  const DriveResult a = drive_and_write(v2_options(kTmp + "/v2_rec"));
  const DriveResult b = replay(kTmp + "/v2_rec", kTmp + "/v2_rep1");
  assert_int_equal(a.run.samples.size(), b.run.samples.size());
  assert_same_files(kTmp + "/v2_rec", kTmp + "/v2_rep1");
}

void test_replay_is_deterministic(void** /*state*/) {
  drive_and_write(v2_options(kTmp + "/v2_det"));
  replay(kTmp + "/v2_det", kTmp + "/v2_det_r1");
  replay(kTmp + "/v2_det", kTmp + "/v2_det_r2");
  assert_same_files(kTmp + "/v2_det_r1", kTmp + "/v2_det_r2");
  // A second drive from the same script is the same drive.
  drive_and_write(v2_options(kTmp + "/v2_det2"));
  assert_same_files(kTmp + "/v2_det", kTmp + "/v2_det2");
}

void test_v1_drive_gives_the_host_to_the_person(void** /*state*/) {
  DriveOptions o = v2_options(kTmp + "/v1_rec");
  o.driven = kDrivenHost;
  o.id.competitor = 1;
  o.duration_s = 4.0;
  o.inputs_path = write_script("v1_coast.csv", "t,steer,throttle,brake\n0,0,0,0\n");
  const DriveResult r = drive_and_write(o);
  // No pedal, no steering: the host coasts at 12 m/s in its lane, whatever the ECU asks for.
  const Sample& s = r.run.samples.back();
  HLAD_ASSERT_NEAR(s.t, 4.0, 1e-12);
  HLAD_ASSERT_NEAR(s.host.vx, 12.0, 1e-12);
  HLAD_ASSERT_NEAR(s.host.x, -100.0 + 48.0, 1e-9);
  HLAD_ASSERT_NEAR(s.host.y, -3.0, 1e-12);
  assert_true(s.host_mode == 1);  // the ECU kept running (its decision is on the dashboard)
  replay(kTmp + "/v1_rec", kTmp + "/v1_rep");
  assert_same_files(kTmp + "/v1_rec", kTmp + "/v1_rep");
}

void test_a_drive_ended_early_replays_to_the_same_end(void** /*state*/) {
  // Exact inputs (as replay reads them): the drive ends after the last row, like a person's q.
  std::string rows = "t,steer,throttle,brake\n";
  for (int k = 0; k < 250; ++k) rows += std::to_string(k * 0.01) + ",0.1,0.2,0\n";
  DriveOptions o = v2_options(kTmp + "/early_rec");
  o.inputs_path = write_script("early.csv", rows);
  o.exact_inputs = true;
  const DriveResult r = drive_and_write(o);
  assert_true(r.stopped_early);
  assert_int_equal(r.inputs.size(), 250);
  assert_int_equal(r.run.samples.size(), 251);
  replay(kTmp + "/early_rec", kTmp + "/early_rep");
  assert_same_files(kTmp + "/early_rec", kTmp + "/early_rep");
}

void test_command_line_drive_replay_and_ts(void** /*state*/) {
  const std::string bin = HLAD_SIM_BIN;
  const std::string script =
      write_script("cli_v1.csv", "t,steer,throttle,brake\n0,0,0.2,0\n2,0.3,0,0\n2.6,-0.3,0,0\n3.2,0,0,0\n");
  const std::string d = kTmp + "/cli_drive";
  std::string cmd = bin +
                    " drive --scenario interaction --case 1 --model HLM-A --as V1 --competitor 3 --inputs " +
                    script + " --no-window --out " + d + " > " + kTmp + "/cli_drive.txt";
  assert_int_equal(std::system(cmd.c_str()), 0);
  assert_int_equal(std::system((bin + " replay " + d + " > " + kTmp + "/cli_replay.txt").c_str()), 0);
  std::ifstream in(kTmp + "/cli_replay.txt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  assert_non_null(std::strstr(text.c_str(), "replay: trajectory.csv  identical"));
  // Table VI: TS of the human drive against the model in the same case (host_sim/README.md).
  const std::string run = kTmp + "/cli_run";
  assert_int_equal(
      std::system((bin + " run --scenario interaction --case 1 --competitor 3 --model HLM-A --out " + run +
                   " > /dev/null")
                      .c_str()),
      0);
  assert_int_equal(std::system((bin + " ts " + d + "/trajectory.csv " + run + "/trajectory.csv").c_str()), 0);
  // Usage errors name the flag.
  assert_int_equal(
      WEXITSTATUS(std::system(
          (bin + " drive --scenario interaction --case 1 --model HLM-A --as V3 2> " + kTmp + "/cli_err.txt")
              .c_str())),
      2);
  assert_int_equal(
      WEXITSTATUS(std::system((bin + " drive --scenario interaction --case 1 --model HLM-A --no-window 2>> " +
                               kTmp + "/cli_err.txt")
                                  .c_str())),
      2);
  assert_int_equal(WEXITSTATUS(std::system(
                       (bin + " replay " + kTmp + "/no_such_dir 2>> " + kTmp + "/cli_err.txt").c_str())),
                   1);
  std::ifstream ein(kTmp + "/cli_err.txt");
  std::string errs((std::istreambuf_iterator<char>(ein)), std::istreambuf_iterator<char>());
  std::printf("%s", errs.c_str());
  assert_non_null(std::strstr(errs.c_str(), "--as must be V2 or V1 (got 'V3')"));
  assert_non_null(std::strstr(errs.c_str(), "--no-window needs --inputs"));
  assert_non_null(std::strstr(errs.c_str(), "no_such_dir/drive.json: cannot open"));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_scripted_v2_drive_reaches_v2_through_its_powertrain),
      cmocka_unit_test(test_v2_drive_recording_matches_its_replay_byte_for_byte),
      cmocka_unit_test(test_replay_is_deterministic),
      cmocka_unit_test(test_v1_drive_gives_the_host_to_the_person),
      cmocka_unit_test(test_a_drive_ended_early_replays_to_the_same_end),
      cmocka_unit_test(test_command_line_drive_replay_and_ts),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
