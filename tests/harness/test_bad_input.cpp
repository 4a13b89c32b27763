// The harness against bad and unusual input: YAML as YAML (flow style, anchors across keys, a
// byte-order mark, a second document, the line of an empty value or an alias), the set-up checks
// of hil-plant and hil-controller run by the loader, numbers, the run folder's writes, and the
// reports of runs that ended early or crashed.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "evaluate.hpp"
#include "report.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "text_file.hpp"

using namespace hil::harness;
namespace fs = std::filesystem;

namespace {

const char* kBlock = R"(name: unit
duration_s: 4
seed: 7
physics:
  dt_us: 1000
walls:
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor:
      rate_hz: 500
controller:
  vm:
    x:
      stiffness: 7.2
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
expect:
  - metric: position_error
    max: 1
)";

std::string error_of(const std::string& text) {
  try {
    (void)parse_scenario(text, "s.yaml", ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.duration_us(), b.duration_us());
  EXPECT_EQ(a.world.seed, b.world.seed);
  ASSERT_EQ(a.world.walls.size(), b.world.walls.size());
  EXPECT_EQ(a.world.walls[0].point_W_m, b.world.walls[0].point_W_m);
  EXPECT_EQ(a.world.walls[0].ft_sensor.has_value(), b.world.walls[0].ft_sensor.has_value());
  EXPECT_EQ(a.param_overrides, b.param_overrides);
  ASSERT_EQ(a.world.ground_station.size(), b.world.ground_station.size());
  EXPECT_EQ(a.world.ground_station[0].p_ref_W_m, b.world.ground_station[0].p_ref_W_m);
  ASSERT_EQ(a.expect.size(), b.expect.size());
  EXPECT_EQ(a.expect[0].max, b.expect[0].max);
}

}  // namespace

TEST(YamlAsYaml, AOneLineFlowStyleScenarioIsTheSameScenario) {
  const Scenario block = parse_scenario(kBlock, "s.yaml", ".");
  const Scenario flow = parse_scenario(
      "{name: unit, duration_s: 4, seed: 7, physics: {dt_us: 1000}, walls: [{name: plate, point_W_m: [0.95, "
      "0.0, "
      "0.0], normal_W: [-1.0, 0.0, 0.0], ft_sensor: {rate_hz: 500}}], controller: {vm: {x: {stiffness: "
      "7.2}}}, "
      "ground_station: [{t_s: 0.5, arm: true, mode: hold, p_ref_W_m: [0, 0, -1]}], expect: [{metric: "
      "position_error, max: 1}]}",
      "s.yaml", ".");
  expect_same(block, flow);
}

TEST(YamlAsYaml, AByteOrderMarkIsFine) {
  expect_same(parse_scenario(kBlock, "s.yaml", "."),
              parse_scenario("\xEF\xBB\xBF" + std::string(kBlock), "s.yaml", "."));
}

TEST(YamlAsYaml, AnAnchorInOneKeyUsedInAnother) {
  // The wall's position anchored in the world part, used by a harness key and a world key.
  const std::string text = R"(name: unit
duration_s: &d 4
seed: 7
physics:
  dt_us: 1000
walls:
  - name: plate
    point_W_m: &p [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor:
      rate_hz: 500
controller:
  vm:
    x:
      stiffness: 7.2
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
  - t_s: 1
    mode: interaction
    f_v_W_N: *p
expect:
  - metric: position_error
    window_s: [0, *d]
    max: 1
)";
  const Scenario sc = parse_scenario(text, "s.yaml", ".");
  ASSERT_EQ(sc.world.ground_station.size(), 2U);
  EXPECT_EQ(*sc.world.ground_station[1].f_v_W_N, sc.world.walls[0].point_W_m);
  EXPECT_EQ(sc.expect[0].t1_us, 4'000'000);
}

TEST(YamlAsYaml, ASecondDocumentIsRefusedAtItsStart) {
  EXPECT_EQ(error_of(std::string(kBlock) + "---\nname: other\nunknown: 1\n")
                .rfind("s.yaml:24:1: a second YAML document", 0),
            0U)
      << error_of(std::string(kBlock) + "---\nname: other\nunknown: 1\n");
}

TEST(YamlAsYaml, AnEmptyValueIsReportedAtItsKey) {
  EXPECT_EQ(error_of("name: x\nduration_s: 4\nphysics:\n  dt_us:\n\n\n  gravity_m_s2: 9.8\n"),
            "s.yaml:4:3: physics.dt_us: expected an integer, got nothing");
  EXPECT_EQ(error_of("name:\nduration_s: 4\n\n"), "s.yaml:1:1: name: expected a string, got null");
}

TEST(YamlAsYaml, AnAliasIsReportedWhereItIsUsed) {
  // The anchored value is fine where it is defined; its use under the wall is out of range.
  const std::string e = error_of("name: x\nduration_s: &d 4\nwalls:\n  - name: w\n    exponent: *d\n");
  EXPECT_EQ(e, "s.yaml:5:5: walls[0].exponent: must be in [1, 3], got 4") << e;
  // In the harness's own keys too.
  const std::string h =
      error_of("name: x\nduration_s: &d 4\nharness:\n  stall_timeout_s: 0.5\n  telemetry_period_us: *d\n");
  EXPECT_EQ(h, "s.yaml:5:3: harness.telemetry_period_us: must be a multiple of the physics step (1000 us)")
      << h;
}

TEST(OneValidation, WhatTheProcessesRefuseAtSetUpIsRefusedByTheLoader) {
  // The controller's attitude integral rule (AttitudeControl), named by its parameters, at the key.
  EXPECT_EQ(
      error_of("name: x\nduration_s: 4\ncontroller:\n  att:\n    zeta: 0.5\n    integral_gain: 10\n")
          .rfind("s.yaml:6:5: controller.att.integral_gain: parameter 'att.integral_gain' must be below", 0),
      0U);
  // Node IDs: a flood from an ESC's ID (FaultInjector's rule), a controller that would not hear the IMU.
  EXPECT_NE(error_of("name: x\nduration_s: 4\nfaults:\n  - {at_s: 1, until_s: 2, flood: {node: 31, rate_hz: "
                     "100, priority: 0}}\n")
                .find("faults[0]: node 31 is already a node of the run"),
            std::string::npos);
  EXPECT_EQ(error_of("name: x\nduration_s: 4\ncontroller:\n  nodes: {esc_base: 8}\n")
                .rfind("s.yaml:4:11: controller.nodes.esc_base: parameter 'nodes.esc_base' is 8", 0),
            0U);
  EXPECT_NE(
      error_of("name: x\nduration_s: 4\ncontroller:\n  nodes: {imu: 31}\n").find("controller.nodes.imu"),
      std::string::npos);
  // A quaternion far from unit (it would normalise to zero: Simbody's "Inertia matrix contains a NaN").
  EXPECT_EQ(error_of("name: x\nduration_s: 4\ninitial:\n  q_WB_wxyz: [1e200, 1e200, 0, 0]\n")
                .rfind("s.yaml:4:14: initial.q_WB_wxyz: must be a unit quaternion", 0),
            0U);
  EXPECT_EQ(
      error_of("name: x\nduration_s: 4\ninitial:\n  q_WB_wxyz: [2, 0, 0, 0]\n")
          .rfind("s.yaml:4:14: initial.q_WB_wxyz: must be a unit quaternion (norm 1 +- 0.01), got norm 2", 0),
      0U);
  // A physics step that the plant's own periods (telemetry, ground-station repeats) do not fit.
  EXPECT_EQ(error_of("name: x\nduration_s: 4\nphysics:\n  dt_us: 5000\nimu:\n  rate_hz: 200\n")
                .rfind("s.yaml:4:3: physics.dt_us: hil-plant would refuse the run: --telemetry-every-us", 0),
            0U);
  // An initial speed beyond what a step represents.
  EXPECT_NE(error_of("name: x\nduration_s: 4\ninitial:\n  v_WB_W_m_s: [1e8, 0, 0]\n")
                .find("initial.v_WB_W_m_s: must be in [-1000, 1000]"),
            std::string::npos);
  // What the run adds: --plant-arg is checked the same way.
  const Scenario sc = parse_scenario(kBlock, "s.yaml", ".");
  try {
    check_plant_setup(sc, {"--disable-node", "99"});
    ADD_FAILURE() << "--disable-node 99 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--disable-node: node 99 is not played here"), std::string::npos)
        << e.what();
  }
}

TEST(OneValidation, PushCsvResolvesAgainstTheScenarioFolderEverywhere) {
  const fs::path dir = fs::temp_directory_path() / ("hil-badinput-" + std::to_string(::getpid()));
  fs::create_directories(dir / "data");
  std::ofstream(dir / "data" / "push.csv") << "t_s,f_N\n0,0\n1,2\n2,0\n";
  const std::string text =
      "name: x\nduration_s: 4\npushes:\n  - {profile: csv, csv: data/push.csv, direction: [1, 0, 0]}\n";
  std::ofstream(dir / "s.yaml") << text;
  const Scenario sc = load_scenario((dir / "s.yaml").string());
  ASSERT_EQ(sc.world.pushes.size(), 1U);
  EXPECT_EQ(sc.world.pushes[0].samples.size(), 3U);
  // hil-plant is told the scenario's folder (--world-dir), absolute: the same file from any folder.
  const auto args = plant_setup_args(sc, false);
  const auto it = std::find(args.begin(), args.end(), "--world-dir");
  ASSERT_NE(it, args.end());
  EXPECT_EQ(fs::path(*(it + 1)), fs::absolute(dir).lexically_normal());
  // A FIFO named as the CSV is refused at once, naming the key.
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  const std::string e =
      error_of("name: x\nduration_s: 4\npushes:\n  - {profile: csv, csv: " + (dir / "fifo.csv").string() +
               ", direction: [1, 0, 0]}\n");
  EXPECT_NE(e.find("pushes[0].csv: " + (dir / "fifo.csv").string() + ": not a regular file (a FIFO)"),
            std::string::npos)
      << e;
  EXPECT_NE(
      error_of("name: x\nduration_s: 4\npushes:\n  - {profile: csv, csv: /dev/zero, direction: [1, 0, 0]}\n")
          .find("/dev/zero: not a regular file (a character device)"),
      std::string::npos);
  fs::remove_all(dir);
}

TEST(RunFolder, WritesStayInsideAndNeverThroughALink) {
  const fs::path dir = fs::temp_directory_path() / ("hil-runfolder-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "run");
  fs::create_directories(dir / "run2");
  // Resolved paths, not string prefixes: run2/x is not inside run.
  EXPECT_TRUE(path_is_inside((dir / "run").string(), (dir / "run" / "a.csv").string()));
  EXPECT_FALSE(path_is_inside((dir / "run").string(), (dir / "run2" / "a.csv").string()));
  EXPECT_FALSE(path_is_inside((dir / "run").string(), (dir / "run" / ".." / "run2" / "a.csv").string()));
  fs::create_directory_symlink(dir / "run2", dir / "run" / "escape");
  EXPECT_FALSE(path_is_inside((dir / "run").string(), (dir / "run" / "escape" / "a.csv").string()));
  // A leftover .tmp that is a link to a file outside: the write replaces the link, never the target.
  std::ofstream(dir / "victim.txt") << "keep me";
  fs::create_symlink(dir / "victim.txt", dir / "run" / "result.json.tmp");
  write_file_atomically((dir / "run" / "result.json").string(), "{}\n");
  std::ifstream victim(dir / "victim.txt");
  std::string kept((std::istreambuf_iterator<char>(victim)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept, "keep me");
  // A folder with a file a run would write, but no run's, is not taken over; a folder with other
  // files only (a caller's log), a new one and a run's are.
  std::ofstream(dir / "run2" / "notes.txt") << "mine";
  EXPECT_NO_THROW(prepare_run_folder((dir / "run2").string()));
  fs::remove(dir / "run2" / kRunFolderMarker);
  std::ofstream(dir / "run2" / "result.json") << "mine too";
  EXPECT_THROW(prepare_run_folder((dir / "run2").string()), std::runtime_error);
  EXPECT_NO_THROW(prepare_run_folder((dir / "new").string()));
  EXPECT_TRUE(fs::exists(dir / "new" / kRunFolderMarker));
  EXPECT_NO_THROW(prepare_run_folder((dir / "new").string()));
  EXPECT_TRUE(is_run_file_name("pushes-3.csv"));
  EXPECT_TRUE(is_run_file_name("bus-vehicle.rec"));
  EXPECT_TRUE(is_run_file_name("result.json.tmp"));
  EXPECT_FALSE(is_run_file_name("hil-run.log"));
  EXPECT_FALSE(is_run_file_name("sweep_run.json"));
  fs::remove_all(dir);
}

namespace {

struct Fixture {
  Scenario sc;
  RunOutcome run;
  BusLogSummary bus;
  Judgement judgement;
  Report rep;
  Fixture() {
    sc = parse_scenario(kBlock, "s.yaml", ".");
    rep.scenario = &sc;
    rep.run = &run;
    rep.bus = &bus;
    rep.judgement = &judgement;
  }
  std::string junit() {
    const std::string path = fs::temp_directory_path() / ("hil-junit-" + std::to_string(::getpid()) + ".xml");
    write_junit_xml(rep, path);
    std::ifstream in(path);
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    fs::remove(path);
    return s;
  }
};

}  // namespace

TEST(Reports, RecordCompleteNeedsFrames) {
  Fixture f;
  f.run.end = RunEnd::kCompleted;
  f.bus.frames = 0;
  auto checks = run_checks(f.run, f.bus);
  ASSERT_EQ(checks.size(), 2U);
  EXPECT_FALSE(checks[1].pass);
  EXPECT_EQ(checks[1].detail, "no frame recorded (bus.log is empty)");
  f.bus.frames = 10;
  EXPECT_TRUE(run_checks(f.run, f.bus)[1].pass);
}

TEST(Reports, RealTimeFactorOfARunThatEndedEarlyUsesTheTimeReached) {
  Fixture f;
  f.run.end = RunEnd::kPlantFailed;
  f.run.sim_time_reached_us = 1'000'000;  // 1 s of the 4 s
  f.run.wall_s = 0.5;
  f.rep.checks = run_checks(f.run, f.bus);
  const std::string path = fs::temp_directory_path() / ("hil-result-" + std::to_string(::getpid()) + ".json");
  write_result_json(f.rep, path);
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(path);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s, m, std::regex("\"real_time_factor\": ([0-9.e+-]+)"))) << s;
  EXPECT_DOUBLE_EQ(std::stod(m[1]), 2.0);  // 1 s / 0.5 s, not 4 s / 0.5 s
  // A completed run: its whole duration.
  f.run.end = RunEnd::kCompleted;
  f.run.sim_time_reached_us = 3'999'000;
  f.run.wall_s = 2.0;
  write_result_json(f.rep, path);
  std::ifstream in2(path);
  std::string s2((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  fs::remove(path);
  ASSERT_TRUE(std::regex_search(s2, m, std::regex("\"real_time_factor\": ([0-9.e+-]+)")));
  EXPECT_DOUBLE_EQ(std::stod(m[1]), 2.0);
}

TEST(Reports, JunitTestcasesHaveTimesAndACrashIsAnError) {
  Fixture f;
  f.run.end = RunEnd::kPlantFailed;
  f.run.message = "hil-plant failed (signal SIGSEGV)";
  f.run.phases.ended_s = 1.25;
  f.run.phases.merged_s = 1.5;
  f.run.wall_s = 1.5;
  f.bus.frames = 100;
  f.rep.checks = run_checks(f.run, f.bus);
  const std::string x = f.junit();
  EXPECT_NE(x.find("name=\"run completed\" time=\"1.250\""), std::string::npos) << x;
  EXPECT_NE(x.find("<error message=\"plant failed: hil-plant failed (signal SIGSEGV)\""), std::string::npos)
      << x;
  EXPECT_EQ(x.find("<failure"), std::string::npos) << x;
  EXPECT_NE(x.find("errors=\"1\""), std::string::npos);
  EXPECT_NE(x.find("name=\"record complete\" time=\"0.250\""), std::string::npos) << x;
  // Every testcase has a time.
  std::size_t cases = 0, timed = 0;
  for (std::size_t at = 0; (at = x.find("<testcase ", at)) != std::string::npos; ++at) {
    ++cases;
    if (x.substr(at, x.find('>', at) - at).find(" time=\"") != std::string::npos) ++timed;
  }
  EXPECT_EQ(cases, timed);
  // A verdict is a failure, not an error.
  Fixture g;
  g.run.end = RunEnd::kCompleted;
  g.bus.frames = 0;
  g.rep.checks = run_checks(g.run, g.bus);
  const std::string y = g.junit();
  EXPECT_NE(y.find("<failure message=\"no frame recorded"), std::string::npos) << y;
  EXPECT_EQ(y.find("<error"), std::string::npos);
}
