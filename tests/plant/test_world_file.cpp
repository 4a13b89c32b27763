// The YAML world loader: the example file, and errors naming file:line:column and the key path.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "hil/plant/plant.hpp"
#include "hil/plant/world_file.hpp"

namespace hil::plant {
namespace {

std::string error_of_in(const std::string& text, const std::string& dir) {
  try {
    parse_world(text, "w.yaml", dir);
  } catch (const WorldFileError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string error_of(const std::string& text) {
  return error_of_in(text, ".");
}

TEST(PlantWorldFile, ExampleWorldLoadsAndRuns) {
  const World w = load_world_file(std::string(HIL_PLANT_WORLDS_DIR) + "/wall_contact.yaml");
  EXPECT_EQ(w.seed, 7u);
  EXPECT_EQ(w.duration_us, 20000000);
  ASSERT_EQ(w.walls.size(), 2u);
  EXPECT_EQ(w.walls[0].name, "plate");
  EXPECT_EQ(w.walls[1].name, "floor");
  EXPECT_DOUBLE_EQ(w.walls[1].normal_W.z(), -1.0);
  EXPECT_EQ(w.vehicle.extra_contact_points_B_m.size(), 4u);  // the feet it stands on
  EXPECT_DOUBLE_EQ(w.walls[0].point_W_m.x(), 0.55);
  ASSERT_TRUE(w.walls[0].ft_sensor.has_value());
  EXPECT_DOUBLE_EQ(w.walls[0].ft_sensor->range[2], 240.0);  // default kept
  ASSERT_TRUE(w.hand_ft.has_value());
  EXPECT_EQ(w.mocap.latency_us, 10000);
  EXPECT_EQ(w.esc.timeout_us, 200000);
  EXPECT_EQ(w.initial.rotor_speed_rad_s[2], 0.0);  // on the floor, motors stopped
  ASSERT_EQ(w.pushes.size(), 2u);
  EXPECT_EQ(w.pushes[0].profile, PushProfile::kHalfSine);
  EXPECT_EQ(w.pushes[0].start_us, 16000000);
  EXPECT_EQ(w.pushes[1].profile, PushProfile::kSamples);
  ASSERT_EQ(w.pushes[1].samples.size(), 5u);  // the header line is skipped
  EXPECT_EQ(w.pushes[1].samples[2].t_us, 500000);
  EXPECT_DOUBLE_EQ(w.pushes[1].samples[2].force_N.x(), 3.0);
  ASSERT_EQ(w.ground_station.size(), 3u);
  EXPECT_EQ(w.ground_station[0].t_us, 500000);
  EXPECT_EQ(w.ground_station[0].arm, true);
  EXPECT_EQ(w.ground_station[0].mode, GsMode::kHold);
  EXPECT_FALSE(w.ground_station[1].arm.has_value());
  EXPECT_EQ(w.ground_station[1].mode, GsMode::kInteraction);
  EXPECT_DOUBLE_EQ(w.ground_station[1].f_v_W_N->x(), 0.5);
  EXPECT_DOUBLE_EQ(*w.ground_station[1].force_limit_N, 10.0);
  Plant p(w);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(p.step(), StepStatus::kOk);
}

TEST(PlantWorldFile, EmptyFileGivesTheDefaults) {
  const World w = parse_world("", "empty.yaml", ".");
  EXPECT_EQ(w.dt_us, 1000);
  EXPECT_DOUBLE_EQ(w.vehicle.mass_kg, 1.6);
}

TEST(PlantWorldFile, UnknownKeysNameFileLineColumnAndPath) {
  EXPECT_EQ(error_of("walls:\n  - stiffnes_N_per_m: 5\n"),
            "w.yaml:2:5: walls[0].stiffnes_N_per_m: unknown key (did you mean 'stiffness_N_per_m'?)");
  EXPECT_EQ(error_of("seed: 1\nimus: {}\n"), "w.yaml:2:1: imus: unknown key (did you mean 'imu'?)");
  EXPECT_EQ(error_of("esc:\n  battery:\n    volts: 3\n"), "w.yaml:3:5: esc.battery.volts: unknown key");
  EXPECT_EQ(error_of("seed: 1\nseed: 2\n"), "w.yaml:2:1: seed: duplicate key");
}

TEST(PlantWorldFile, WrongTypesNameTheKey) {
  EXPECT_EQ(error_of("physics:\n  dt_us: abc\n"),
            "w.yaml:2:10: physics.dt_us: expected an integer, got 'abc'");
  EXPECT_EQ(error_of("physics:\n  dt_us: 0.5\n"),
            "w.yaml:2:10: physics.dt_us: expected an integer, got '0.5'");
  EXPECT_EQ(error_of("vehicle:\n  mass_kg: [1, 2]\n"),
            "w.yaml:2:12: vehicle.mass_kg: expected a number, got a list");
  EXPECT_EQ(error_of("vehicle:\n  probe_B_m: [1, 2]\n"),
            "w.yaml:2:14: vehicle.probe_B_m: expected a list of 3 numbers");
  EXPECT_EQ(error_of("vehicle:\n  probe_B_m: [1, x, 2]\n"),
            "w.yaml:2:18: vehicle.probe_B_m[1]: expected a number, got 'x'");
  EXPECT_EQ(error_of("ground_station:\n  - t_s: 1\n    arm: maybe\n"),
            "w.yaml:3:10: ground_station[0].arm: expected true or false, got 'maybe'");
  EXPECT_EQ(error_of("pushes:\n  - profile: wiggle\n"),
            "w.yaml:2:14: pushes[0].profile: unknown profile 'wiggle' (have: step, ramp, half_sine, csv)");
  EXPECT_EQ(error_of("walls: {}\n"), "w.yaml:1:8: walls: expected a list");
  EXPECT_EQ(error_of("imu: 3\n"), "w.yaml:1:6: imu: expected a mapping");
}

TEST(PlantWorldFile, OutOfRangeValuesNameTheKey) {
  EXPECT_EQ(error_of("vehicle:\n  mass_kg: -1\n"),
            "w.yaml:2:12: vehicle.mass_kg: must be in (0, 10000], got -1");
  EXPECT_EQ(error_of("walls:\n  - exponent: 4\n"),
            "w.yaml:2:15: walls[0].exponent: must be in [1, 3], got 4");
  EXPECT_EQ(error_of("imu:\n  rate_hz: 333\n"),
            "w.yaml:2:12: imu.rate_hz: the period 1e6/rate = 3003.003003 us must be a whole multiple of "
            "physics.dt_us = 1000");
  EXPECT_EQ(error_of("esc:\n  timeout_s: -1\n"),
            "w.yaml:2:14: esc.timeout_s: must be in [0, 10 s] (0 disables)");  // the key as written
  EXPECT_EQ(error_of("seed: -3\n"), "w.yaml:1:7: seed: '-3' is out of range (0 .. 18446744073709551615)");
  EXPECT_EQ(error_of("ground_station:\n  - t_s: 2\n  - t_s: 1\n"),
            "w.yaml:3:10: ground_station[1].t_s: times must be non-decreasing");
  const std::string stiff = error_of("walls:\n  - stiffness_N_per_m: 1.0e6\n");
  EXPECT_EQ(stiff.rfind("w.yaml:2:24: walls[0].stiffness_N_per_m: too stiff for physics.dt_us", 0), 0u)
      << stiff;
}

TEST(PlantWorldFile, ConflictingAndMissingKeys) {
  EXPECT_EQ(error_of("mocap:\n  latency_s: 0.01\n  latency_us: 5\n"),
            "w.yaml:2:14: mocap.latency_s: give either latency_us or latency_s, not both");
  EXPECT_EQ(error_of("initial:\n  q_WB_wxyz: [1, 0, 0, 0]\n  rpy_deg: [0, 0, 0]\n"),
            "w.yaml:3:12: initial.rpy_deg: give either q_WB_wxyz or rpy_deg, not both");
  EXPECT_EQ(error_of("ground_station:\n  - arm: true\n"),
            "w.yaml:2:5: ground_station[0].t_s: every command needs t_s or t_us");
  EXPECT_EQ(error_of("pushes:\n  - profile: csv\n"),
            "w.yaml:2:5: pushes[0].csv: csv is required by, and only allowed with, profile: csv");
  EXPECT_EQ(error_of("pushes:\n  - profile: csv\n    csv: nowhere.csv\n"),
            "w.yaml:3:10: pushes[0].csv: ./nowhere.csv: cannot open the push CSV: No such file or directory");
}

TEST(PlantWorldFile, SyntaxErrorsNameLineAndColumn) {
  const std::string e = error_of("physics:\n  dt_us: [1, 2\n");
  EXPECT_EQ(e.rfind("w.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(PlantWorldFile, CsvPushesInBothLayouts) {
  const auto dir = std::filesystem::temp_directory_path() / "hil_plant_world_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "two.csv") << "t_s,f_N\n0,0\n0.5,4\n1,0\n";
    std::ofstream(dir / "four.csv") << "# comment\n0,0,0,0\n0.25,1,2,3\n";
    std::ofstream(dir / "bad.csv") << "0,0\n0.5,x\n";
  }
  const World w = parse_world(
      "pushes:\n  - profile: csv\n    csv: two.csv\n    direction: [0, 0, -2]\n"
      "  - profile: csv\n    csv: four.csv\n",
      "w.yaml", dir.string());
  ASSERT_EQ(w.pushes[0].samples.size(), 3u);
  EXPECT_EQ(w.pushes[0].samples[1].force_N, Vec3(0.0, 0.0, -4.0));  // along the normalised direction
  ASSERT_EQ(w.pushes[1].samples.size(), 2u);
  EXPECT_EQ(w.pushes[1].samples[1].t_us, 250000);
  EXPECT_EQ(w.pushes[1].samples[1].force_N, Vec3(1.0, 2.0, 3.0));
  try {
    parse_world("pushes:\n  - profile: csv\n    csv: bad.csv\n", "w.yaml", dir.string());
    FAIL();
  } catch (const WorldFileError& e) {
    EXPECT_EQ(std::string(e.what()),
              "w.yaml:3:10: pushes[0].csv (bad.csv:2): not a row of decimal numbers: '0.5,x'");
  }
  // Decimal numbers only, as in the YAML files (std::stod would read these).
  for (const char* cell : {"0x1p1", "inf", "nan", "1e999"}) {
    std::ofstream(dir / "odd.csv") << "0,0\n" << cell << ",1\n";
    EXPECT_NE(error_of_in("pushes:\n  - profile: csv\n    csv: odd.csv\n", dir.string())
                  .find("not a row of decimal numbers"),
              std::string::npos)
        << cell;
  }
  // Only a regular file: a FIFO is refused at once (a blocking read would wait for a writer).
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  EXPECT_EQ(error_of_in("pushes:\n  - profile: csv\n    csv: fifo.csv\n", dir.string()),
            "w.yaml:3:10: pushes[0].csv: " + (dir / "fifo.csv").string() +
                ": not a regular file (a FIFO): the push CSV must be a regular file");
  EXPECT_NE(error_of_in("pushes:\n  - profile: csv\n    csv: /dev/zero\n", dir.string())
                .find("not a regular file (a character device)"),
            std::string::npos);
  // At most 4 MiB, and kMaxPushSamples rows.
  {
    std::ofstream big(dir / "big.csv");
    for (int i = 0; i <= kMaxPushSamples; ++i) big << i << ",1\n";
  }
  EXPECT_NE(error_of_in("pushes:\n  - profile: csv\n    csv: big.csv\n", dir.string())
                .find("more than 200000 samples in one push"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(PlantWorldFile, YamlAsYaml) {
  // Flow style, a byte-order mark, anchors used under other keys: the same world.
  const World block =
      parse_world("seed: 4\nphysics:\n  dt_us: 500\nwalls:\n  - point_W_m: [1, 0, 0]\n", "w.yaml", ".");
  const World flow =
      parse_world("{seed: 4, physics: {dt_us: 500}, walls: [{point_W_m: [1, 0, 0]}]}", "w.yaml", ".");
  const World bom = parse_world(
      "\xEF\xBB\xBFseed: 4\nphysics:\n  dt_us: 500\nwalls:\n  - point_W_m: [1, 0, 0]\n", "w.yaml", ".");
  const World alias = parse_world(
      "seed: &s 4\nphysics:\n  dt_us: 500\nwalls:\n  - point_W_m: &p [1, 0, 0]\ninitial:\n  v_WB_W_m_s: *p\n",
      "w.yaml", ".");
  for (const World* w : {&flow, &bom, &alias}) {
    EXPECT_EQ(w->seed, block.seed);
    EXPECT_EQ(w->dt_us, block.dt_us);
    ASSERT_EQ(w->walls.size(), 1u);
    EXPECT_EQ(w->walls[0].point_W_m, block.walls[0].point_W_m);
  }
  EXPECT_EQ(alias.initial.v_WB_W_m_s, Vec3(1, 0, 0));
  // A second document is refused where it starts; an empty value at its key; an alias where used.
  EXPECT_EQ(error_of("seed: 1\n---\nbogus: 2\n").rfind("w.yaml:2:1: a second YAML document", 0), 0u);
  EXPECT_EQ(error_of("physics:\n  dt_us:\n\n\nseed: 1\n"),
            "w.yaml:2:3: physics.dt_us: expected an integer, got nothing");
  EXPECT_EQ(error_of("physics:\n  gravity_m_s2: &x 1.5\n  dt_us: *x\n"),
            "w.yaml:3:3: physics.dt_us: expected an integer, got '1.5'");
  // Keys of another reader of the same file are skipped when named, refused otherwise.
  const std::string_view skip[] = {"name", "expect"};
  EXPECT_NO_THROW(parse_world("name: x\nexpect: [1]\nseed: 1\n", "w.yaml", ".", skip));
  EXPECT_EQ(error_of("name: x\nseed: 1\n"), "w.yaml:1:1: name: unknown key");
}

TEST(PlantWorldFile, NumbersAreDecimalAndInRange) {
  // yaml-cpp would read 0x10 as 16 and .inf as infinity.
  EXPECT_EQ(error_of("physics:\n  dt_us: 0x10\n"),
            "w.yaml:2:10: physics.dt_us: expected an integer, got '0x10'");
  EXPECT_EQ(error_of("physics:\n  gravity_m_s2: .inf\n"),
            "w.yaml:2:17: physics.gravity_m_s2: expected a number, got '.inf'");
  EXPECT_EQ(error_of("physics:\n  gravity_m_s2: 0x1p1\n"),
            "w.yaml:2:17: physics.gravity_m_s2: expected a number, got '0x1p1'");
  EXPECT_EQ(error_of("physics:\n  gravity_m_s2: 1e999\n"),
            "w.yaml:2:17: physics.gravity_m_s2: must be finite, got '1e999'");
  // Seeds are unsigned 64-bit: the largest one is fine, one more and -1 are refused (never wrapped).
  EXPECT_EQ(parse_world("seed: 18446744073709551615\n", "w.yaml", ".").seed, UINT64_MAX);
  EXPECT_EQ(error_of("seed: 18446744073709551616\n"),
            "w.yaml:1:7: seed: '18446744073709551616' is out of range (0 .. 18446744073709551615)");
  EXPECT_EQ(error_of("seed: -1\n"), "w.yaml:1:7: seed: '-1' is out of range (0 .. 18446744073709551615)");
}

TEST(PlantWorldFile, MissingFileIsAnError) {
  EXPECT_THROW(load_world_file("/nonexistent/world.yaml"), WorldFileError);
}

}  // namespace
}  // namespace hil::plant
