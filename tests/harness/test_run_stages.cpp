// The stages of `hil run` that start no process (run_stages.hpp), each alone: validate (the
// command line against the scenario), prepare (the run folder, its files, the buses' plan), merge
// (lanes into bus.log), judge (a record into verdicts and checks), report (the files and the exit
// code). The record is made here: DroneCAN frames of a known signal, written as the recorder's lanes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hil/bus/candump.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/node.hpp"
#include "run_stages.hpp"

using namespace hil::harness;
namespace fs = std::filesystem;

namespace {

// A scenario with a sensed wall (its F/T sensor, node 50, gives the ft0_* series) and two
// expectations on the sensor's x force over [0, 0.1] s: one that the record below passes, one
// that it fails.
const char* kScenario = R"(name: stages
duration_s: 1
seed: 7
walls:
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor:
      rate_hz: 500
expect:
  - name: force peak below 30 N
    metric: ft0_fx_N
    stat: max
    window_s: [0, 0.1]
    max: 30
  - name: force peak above 30 N
    metric: ft0_fx_N
    stat: max
    window_s: [0, 0.1]
    min: 30
)";

// A fresh folder for one test, removed at its end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() / ("hil-stages-" + tag + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string write_scenario(const TempDir& d, const std::string& text = kScenario) {
  const fs::path p = d.path / "stages.yaml";
  std::ofstream(p) << text;
  return p.string();
}

std::string refusal_of(const RunRequest& req) {
  try {
    (void)validate_run(req);
  } catch (const RunRefused& e) {
    return e.what();
  }
  return "(accepted)";
}

// A lane (the recorder's capture) holding `frames`.
void write_lane(const std::string& path, const std::vector<hil::bus::CanFrame>& frames) {
  std::string bytes;
  char rec[kLaneRecordMax];
  for (const auto& f : frames) bytes.append(rec, append_lane_record(rec, f));
  std::ofstream(path, std::ios::binary) << bytes;
}

// 50 Wrench readings of the wall's sensor (node 50), one every 2 ms, force_S.x = 0.5 k N.
std::vector<hil::bus::CanFrame> wrench_frames() {
  namespace dc = hil::dronecan;
  dc::Publisher<dc::Wrench> wrench(50, dc::Wrench::kDefaultDtid, 8, dc::Transport::kClassic);
  std::vector<hil::bus::CanFrame> frames;
  std::array<hil::bus::CanFrame, 8> out{};
  for (int k = 0; k < 50; ++k) {
    dc::Wrench w;
    w.timestamp_us = 2000 * k;
    w.force_S = {0.5f * static_cast<float>(k), -1.0f, 0.25f};
    const auto e = wrench.publish(w, out);
    EXPECT_TRUE(e.ok());
    for (std::size_t i = 0; i < e.frames; ++i) {
      out[i].timestamp_us = 2000 * k + 10 * static_cast<int64_t>(i);
      frames.push_back(out[i]);
    }
  }
  return frames;
}

// The outcome of a run that completed, with the instrument lane in `dir` holding wrench_frames()
// and an empty vehicle lane, as prepare and the recorder leave them.
RunOutcome recorded_outcome(const Scenario& sc, const fs::path& dir, std::size_t& frames) {
  RunPlan plan;
  RunOutcome out;
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.plant_exe = opt.controller_exe = "/bin/true";
  EXPECT_TRUE(prepare_run(sc, opt, plan, out));
  const auto w = wrench_frames();
  frames = w.size();
  write_lane(out.buses.at(0).log_path, {});
  write_lane(out.buses.at(1).log_path, w);
  out.end = RunEnd::kCompleted;
  out.truth_csv = (dir / "truth.csv").string();  // none: the plant wrote none
  return out;
}

}  // namespace

TEST(RunStagesValidate, AcceptsAndAppliesTheOverrides) {
  const TempDir d("validate");
  RunRequest req;
  req.file = write_scenario(d);
  req.seed = "42";
  req.pin = "0,0";
  req.bus_override = "vcan0,vcan1";
  req.plant_args = {"--spin-us", "5"};
  const ValidatedRun v = validate_run(req);
  EXPECT_EQ(v.scenario.name, "stages");
  EXPECT_EQ(v.scenario.world.seed, 42U);
  EXPECT_EQ(v.scenario.buses.vehicle, "vcan0");
  EXPECT_EQ(v.scenario.buses.instrument, "vcan1");
  EXPECT_EQ(v.options.pin, RunOptions::Pin::kExplicit);
  EXPECT_EQ(v.options.pin_plant, 0);
  EXPECT_EQ(v.options.plant_args, req.plant_args);
  // No --out: runs/<scenario>-<time>.
  EXPECT_EQ(v.options.out_dir.rfind("runs/stages-", 0), 0U) << v.options.out_dir;
  EXPECT_FALSE(fs::exists(v.options.out_dir));  // validation creates nothing
  req.out = (d.path / "run").string();
  EXPECT_EQ(validate_run(req).options.out_dir, req.out);
}

TEST(RunStagesValidate, RefusesWithTheMessageOfTheOption) {
  const TempDir d("refuse");
  RunRequest ok;
  ok.file = write_scenario(d);
  RunRequest r = ok;
  r.realtime = r.lockstep = true;
  EXPECT_EQ(refusal_of(r), "--realtime and --lockstep exclude each other");
  r = ok;
  r.recorder_poll_us = 10;
  EXPECT_EQ(refusal_of(r), "--recorder-poll-us: 10 is not -1 or in [50, 100000]");
  r = ok;
  r.seed = "seven";
  EXPECT_NE(refusal_of(r).find("--seed"), std::string::npos) << refusal_of(r);
  r = ok;
  r.bus_override = "simbus:bench";
  r.controller_bus = "can1";
  EXPECT_EQ(refusal_of(r),
            "--controller-bus can1: the vehicle bus (simbus:bench) is not a SocketCAN interface");
  r = ok;
  r.pin = "1;0";
  EXPECT_NE(refusal_of(r).find("--pin: '1;0'"), std::string::npos) << refusal_of(r);
  r = ok;
  r.file = (d.path / "missing.yaml").string();
  EXPECT_NE(refusal_of(r).find(r.file), std::string::npos) << refusal_of(r);
  r = ok;
  r.plant_args = {"--disable-node", "99"};  // hil-plant's set-up would refuse it
  EXPECT_NE(refusal_of(r).find("--disable-node"), std::string::npos) << refusal_of(r);
}

TEST(RunStagesPrepare, WritesTheFolderAndPlansTheBuses) {
  const TempDir d("prepare");
  const Scenario sc = load_scenario(write_scenario(d));
  RunOptions opt;
  opt.out_dir = (d.path / "run").string();
  opt.plant_exe = opt.controller_exe = "/bin/true";
  RunPlan plan;
  RunOutcome out;
  ASSERT_TRUE(prepare_run(sc, opt, plan, out));
  EXPECT_TRUE(fs::exists(d.path / "run" / kRunFolderMarker));
  EXPECT_EQ(read_text(d.path / "run" / "world.yaml"), sc.world_text);
  EXPECT_EQ(read_text(d.path / "run" / "params.yaml"), params_yaml(sc.params));
  EXPECT_FALSE(fs::exists(d.path / "run" / "faults.yaml"));  // no plant-side faults
  EXPECT_EQ(plan.plant_exe, "/bin/true");
  EXPECT_FALSE(plan.external);
  EXPECT_EQ(plan.vehicle_uri, "simbus:vehicle");
  EXPECT_EQ(plan.instrument_uri, "simbus:instrument");
  EXPECT_EQ(out.controller_uri, "simbus:vehicle");
  ASSERT_EQ(out.buses.size(), 2U);
  EXPECT_EQ(out.buses[0].label, "vehicle");
  EXPECT_EQ(out.buses[1].label, "instrument");
  EXPECT_EQ(out.buses[1].log_path, opt.out_dir + "/bus-instrument.rec");
  EXPECT_TRUE(out.buses[0].stamps_are_sim_time);  // lockstep on simbus: the plant's bus time
  EXPECT_EQ(out.plant.name, "hil-plant");
}

TEST(RunStagesPrepare, OneSharedBusAndRealTimeStampsAndTheControllerBus) {
  const TempDir d("prepare-can");
  ScenarioOverrides ov;
  ov.vehicle_bus = "vcan0";
  ov.instrument_bus = "vehicle";
  ov.mode = RunMode::kRealtime;
  const Scenario sc = load_scenario(write_scenario(d), ov);
  RunOptions opt;
  opt.out_dir = (d.path / "run").string();
  opt.plant_exe = opt.controller_exe = "/bin/true";
  opt.controller_bus = "vcan1";
  RunPlan plan;
  RunOutcome out;
  ASSERT_TRUE(prepare_run(sc, opt, plan, out));
  ASSERT_EQ(out.buses.size(), 1U);  // the instrument bus is the vehicle bus
  EXPECT_EQ(out.buses[0].label, "vcan0");
  EXPECT_EQ(out.buses[0].uri, "vcan0");
  EXPECT_FALSE(out.buses[0].stamps_are_sim_time);  // the kernel's wall clock
  EXPECT_EQ(out.controller_uri, "vcan1");
}

TEST(RunStagesPrepare, RefusesAFolderThatIsNoRunsAndWritesNothing) {
  const TempDir d("prepare-refuse");
  const Scenario sc = load_scenario(write_scenario(d));
  fs::create_directories(d.path / "run");
  std::ofstream(d.path / "run" / "bus.log") << "mine\n";
  RunOptions opt;
  opt.out_dir = (d.path / "run").string();
  opt.plant_exe = opt.controller_exe = "/bin/true";
  RunPlan plan;
  RunOutcome out;
  EXPECT_THROW((void)prepare_run(sc, opt, plan, out), std::runtime_error);
  EXPECT_FALSE(fs::exists(d.path / "run" / "world.yaml"));
  EXPECT_EQ(read_text(d.path / "run" / "bus.log"), "mine\n");
}

TEST(RunStagesMerge, JoinsTheLanesIntoBusLogAndRemovesThem) {
  const TempDir d("merge");
  const Scenario sc = load_scenario(write_scenario(d));
  std::size_t frames = 0;
  RunOutcome out = recorded_outcome(sc, d.path / "run", frames);
  std::string message = "reached the end";
  merge_run((d.path / "run").string(), out, message);
  EXPECT_EQ(message, "reached the end");
  EXPECT_EQ(out.bus_log, (d.path / "run" / "bus.log").string());
  ASSERT_EQ(out.frames.size(), frames);
  EXPECT_EQ(out.frame_labels, (std::vector<std::string>{"vehicle", "instrument"}));
  for (const auto& f : out.frames) EXPECT_EQ(f.lane, 1U);
  EXPECT_FALSE(fs::exists(out.buses[0].log_path));
  EXPECT_FALSE(fs::exists(out.buses[1].log_path));
  // One line per frame; simulated-time stamps written from the candump epoch.
  std::ifstream in(out.bus_log);
  std::string line;
  std::size_t lines = 0;
  while (std::getline(in, line)) ++lines;
  EXPECT_EQ(lines, frames);
  std::ifstream again(out.bus_log);
  std::getline(again, line);
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "(%lld.%06lld)",
                static_cast<long long>(hil::bus::kSimulatedEpochUs / 1000000),
                static_cast<long long>(hil::bus::kSimulatedEpochUs % 1000000));
  EXPECT_EQ(line.rfind(stamp, 0), 0U) << line;
  EXPECT_NE(line.find(" instrument "), std::string::npos) << line;
}

TEST(RunStagesMerge, ADamagedLaneLeavesNoFramesAndSaysWhy) {
  const TempDir d("merge-damaged");
  const Scenario sc = load_scenario(write_scenario(d));
  std::size_t frames = 0;
  RunOutcome out = recorded_outcome(sc, d.path / "run", frames);
  {
    std::ofstream cut(out.buses[1].log_path, std::ios::binary | std::ios::app);
    cut << "abc";  // a record cut off
  }
  std::string message = "reached the end";
  merge_run((d.path / "run").string(), out, message);
  EXPECT_TRUE(out.frames.empty());
  EXPECT_EQ(message.rfind("reached the end; the bus logs could not be merged: ", 0), 0U) << message;
  EXPECT_TRUE(fs::exists(out.buses[1].log_path));  // kept for a look
}

TEST(RunStagesJudge, JudgesTheRecordedSignal) {
  const TempDir d("judge");
  const Scenario sc = load_scenario(write_scenario(d));
  std::size_t frames = 0;
  RunOutcome run = recorded_outcome(sc, d.path / "run", frames);
  std::string message;
  merge_run((d.path / "run").string(), run, message);
  JudgedRun j;
  judge_run(sc, run, false, j);
  EXPECT_TRUE(run.frames.empty());  // freed
  EXPECT_EQ(j.bus.frames, frames);
  ASSERT_TRUE(j.decoded.count("ft0_fx_N"));
  EXPECT_EQ(j.decoded.at("ft0_fx_N").v.size(), 50U);
  EXPECT_TRUE(j.truth.empty());
  // The peak of 0.5 k N over the samples in [0, 0.1] s (k = 0..49): 24.5 N.
  ASSERT_EQ(j.judgement.verdicts.size(), 2U);
  ASSERT_TRUE(j.judgement.verdicts[0].value.has_value());
  EXPECT_DOUBLE_EQ(*j.judgement.verdicts[0].value, 24.5);
  EXPECT_TRUE(j.judgement.verdicts[0].pass);
  EXPECT_DOUBLE_EQ(*j.judgement.verdicts[1].value, 24.5);
  EXPECT_FALSE(j.judgement.verdicts[1].pass);
  ASSERT_FALSE(j.checks.empty());
  EXPECT_EQ(j.checks[0].name, "run completed");
  EXPECT_TRUE(j.checks[0].pass) << j.checks[0].detail;
  for (const auto& c : j.checks) EXPECT_NE(c.name, "record readable");
  const Report rep = j.report(sc, run);
  EXPECT_EQ(rep.judgement, &j.judgement);
  EXPECT_FALSE(rep.pass());  // the second expectation fails
}

TEST(RunStagesJudge, AnUnreadableTruthIsAFailedCheck) {
  const TempDir d("judge-truth");
  const Scenario sc = load_scenario(write_scenario(d));
  std::size_t frames = 0;
  RunOutcome run = recorded_outcome(sc, d.path / "run", frames);
  std::ofstream(run.truth_csv) << "t_s,p_x_m\n0,0\n0.1,not a number\n";
  std::string message;
  merge_run((d.path / "run").string(), run, message);
  JudgedRun j;
  judge_run(sc, run, false, j);
  const auto it = std::find_if(j.checks.begin(), j.checks.end(),
                               [](const RunCheck& c) { return c.name == "record readable"; });
  ASSERT_NE(it, j.checks.end());
  EXPECT_FALSE(it->pass);
  EXPECT_NE(it->detail.find("truth.csv"), std::string::npos) << it->detail;
}

TEST(RunStagesReport, WritesTheFilesAndTheExitCode) {
  const TempDir d("report");
  const Scenario sc = load_scenario(write_scenario(d));
  std::size_t frames = 0;
  RunOutcome run = recorded_outcome(sc, d.path / "run", frames);
  std::string message;
  merge_run((d.path / "run").string(), run, message);
  JudgedRun j;
  judge_run(sc, run, false, j);
  const Report rep = j.report(sc, run);
  (void)write_run_report(rep, j, (d.path / "run").string());
  const std::string junit = read_text(d.path / "run" / "junit.xml");
  EXPECT_NE(junit.find("force peak below 30 N"), std::string::npos);
  EXPECT_NE(junit.find("<failure"), std::string::npos);  // the second expectation
  const std::string result = read_text(d.path / "run" / "result.json");
  EXPECT_NE(result.find("force peak above 30 N"), std::string::npos);
  EXPECT_TRUE(fs::exists(d.path / "run" / "telemetry.csv"));
  EXPECT_EQ(run_exit_code(run, rep.pass()), 1);
  EXPECT_EQ(run_exit_code(run, true), 0);
  run.before_clock = true;
  EXPECT_EQ(run_exit_code(run, true), 2);
  run.end = RunEnd::kInterrupted;
  EXPECT_EQ(run_exit_code(run, false), 130);
}
