// Unit tests of the harness core: the strict YAML reader, the scenario loader, window statistics,
// the judge (against closed forms written here), the JSON writer and the log merge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "evaluate.hpp"
#include "hil/bus/candump.hpp"
#include "hil/control/params_yaml.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/dronecan/standard_types.hpp"
#include "hil/plant/world_file.hpp"
#include "recorder.hpp"
#include "report.hpp"
#include "scenario.hpp"
#include "series.hpp"

using namespace hil::harness;

namespace {

const char* kBase = R"(name: unit
duration_s: 10
walls:
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor: {rate_hz: 500}
controller:
  vm:
    x: {stiffness: 7.2}
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
  - t_s: 2.0
    mode: interaction
    f_v_W_N: [1.5, 0, 0]
)";

std::string error_of(const std::string& text) {
  try {
    (void)parse_scenario(text, "s.yaml", ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Scenario, LoadsWorldAndHarnessKeys) {
  const Scenario sc = parse_scenario(kBase, "s.yaml", ".");
  EXPECT_EQ(sc.name, "unit");
  EXPECT_EQ(sc.duration_us(), 10'000'000);
  ASSERT_EQ(sc.world.walls.size(), 1U);
  EXPECT_DOUBLE_EQ(sc.world.walls[0].point_W_m.x(), 0.95);
  EXPECT_EQ(sc.world.ground_station.size(), 2U);
  // The override, and a default untouched.
  EXPECT_DOUBLE_EQ(sc.params.get(*hil::control::find_param("vm.x.stiffness")), 7.2);
  EXPECT_DOUBLE_EQ(sc.params.get(*hil::control::find_param("imp.x.kp")), 14.4);
  ASSERT_EQ(sc.param_overrides.size(), 1U);
  EXPECT_EQ(sc.param_overrides[0].first, "vm.x.stiffness");
}

TEST(Scenario, WorldTextIsTheScenarioTextHilPlantReads) {
  const Scenario sc = parse_scenario(kBase, "s.yaml", ".");
  // hil-plant reads the very text, skipping the harness's keys (--world-skip-key): the same world.
  EXPECT_EQ(sc.world_text, std::string(kBase));
  const hil::plant::World w = hil::plant::parse_world(sc.world_text, "s.yaml", ".", scenario_harness_keys());
  ASSERT_EQ(w.walls.size(), 1U);
  EXPECT_EQ(w.walls[0].point_W_m, sc.world.walls[0].point_W_m);
  EXPECT_EQ(w.ground_station.size(), sc.world.ground_station.size());
}

TEST(Scenario, ErrorsNameFileLineColumnAndKey) {
  std::string t = kBase;
  t.replace(t.find("stiffness: 7.2"), 14, "stiffnes: 7.2");
  EXPECT_EQ(error_of(t).rfind("s.yaml:10:9: controller.vm.x.stiffnes: unknown controller parameter", 0), 0U)
      << error_of(t);
  t = kBase;
  t.replace(t.find("normal_W"), 8, "normal");
  EXPECT_EQ(error_of(t).rfind("s.yaml:6:5: walls[0].normal: unknown key", 0), 0U) << error_of(t);
  EXPECT_NE(error_of(std::string(kBase) + "expect:\n  - metric: p_x_m\n    window_s: [1, 11]\n    max: 1\n")
                .find("s.yaml:21:19: expect[0].window_s[1]: must be in [0, 10]"),
            std::string::npos);
}

TEST(Scenario, ParamsFileRoundTripsThroughTheControllerLoader) {
  const Scenario sc = parse_scenario(kBase, "s.yaml", ".");
  const std::string text = params_yaml(sc.params);
  const auto path = std::filesystem::temp_directory_path() / "hil_params_roundtrip.yaml";
  std::ofstream(path) << text;
  const hil::control::ParamValues back = hil::control::load_params_file(path.string());
  for (const auto& s : hil::control::param_table())
    EXPECT_DOUBLE_EQ(back.get(s.id), sc.params.get(s.id)) << s.key;
  std::filesystem::remove(path);
}

TEST(Series, WindowStatisticsMatchClosedForms) {
  Series s;
  for (int i = 0; i <= 100; ++i) s.push(i * 1000, static_cast<double>(i));  // v = i at t = i ms
  // Samples 10..20 inclusive.
  EXPECT_DOUBLE_EQ(*window_stat(s, Stat::kMean, 10000, 20000), 15.0);
  EXPECT_DOUBLE_EQ(*window_stat(s, Stat::kMax, 10000, 20000), 20.0);
  EXPECT_DOUBLE_EQ(*window_stat(s, Stat::kMin, 10000, 20000), 10.0);
  EXPECT_DOUBLE_EQ(*window_stat(s, Stat::kFinal, 10000, 20000), 20.0);
  // Population std of 11 consecutive integers: sqrt((n^2 - 1)/12) with n = 11.
  EXPECT_NEAR(*window_stat(s, Stat::kStd, 10000, 20000), std::sqrt(120.0 / 12.0), 1e-12);
  double sq = 0;
  for (int i = 10; i <= 20; ++i) sq += i * i;
  EXPECT_NEAR(*window_stat(s, Stat::kRms, 10000, 20000), std::sqrt(sq / 11.0), 1e-12);
  EXPECT_FALSE(window_stat(s, Stat::kMean, 200000, 300000).has_value());
  EXPECT_DOUBLE_EQ(*value_at(s, 10500), 10.0);
  EXPECT_FALSE(value_at(s, -1).has_value());
}

TEST(Judge, PredictedContactForceIsTheSteadyStateOfEq20) {
  const Scenario sc = parse_scenario(kBase, "s.yaml", ".");
  // K_p^r / K_p^v = 14.4 / 7.2 = 2 on x; f_v = 1.5 N toward the wall (normal -x): 3 N.
  EXPECT_NEAR(*predicted_contact_force(sc, 5'000'000), 3.0, 1e-12);
  EXPECT_FALSE(predicted_contact_force(sc, 1'000'000).has_value());  // still in hold
}

TEST(Judge, ContactForceErrorAndBounds) {
  std::string t =
      std::string(kBase) +
      "expect:\n  - metric: contact_force_error\n    window_s: [5, 10]\n    max: 0.05\n"
      "  - metric: ft0_fz_N\n    stat: mean\n    window_s: [5, 10]\n    near: 3.0\n    tol: 0.01\n"
      "    relative: true\n";
  const Scenario sc = parse_scenario(t, "s.yaml", ".");
  SeriesTable s;
  for (int64_t k = 0; k <= 10000; ++k) s["ft0_fz_N"].push(k * 1000, k >= 5000 ? 3.09 : 0.0);
  Judgement j = judge(sc, s);
  ASSERT_EQ(j.verdicts.size(), 2U);
  EXPECT_NEAR(*j.verdicts[0].value, 0.03, 1e-12);  // |3.09 - 3| / 3
  EXPECT_TRUE(j.verdicts[0].pass);
  EXPECT_FALSE(j.verdicts[1].pass);  // 3.09 is 3% off, the bound is 1%
  for (auto& [t_, v] : s) std::fill(v.v.begin(), v.v.end(), 3.2);
  j = judge(sc, s);
  EXPECT_FALSE(j.verdicts[0].pass);  // 6.7% > 5%
}

TEST(Judge, RestDisplacementClosedForm) {
  // Integrating eq. 20 (with linear drag c) over a push of impulse I from rest to rest:
  // K_p^v (K_d^r + c) Δ + K_p^r K_d^v Δ = K_p^v I  ⇒  Δ = I / (K_d^r + c + (K_p^r/K_p^v) K_d^v).
  const std::string t = R"(name: push
duration_s: 10
pushes:
  - profile: half_sine
    start_s: 2.0
    duration_s: 1.0
    magnitude_N: 4.0
    direction: [1, 0, 0]
)";
  const Scenario sc = parse_scenario(t, "s.yaml", ".");
  SeriesTable s;
  for (int64_t k = 0; k <= 10000; ++k) {
    const double tau = (static_cast<double>(k) / 1000.0) - 2.0;
    const double f = (tau >= 0 && tau <= 1.0) ? 4.0 * std::sin(std::numbers::pi * tau) : 0.0;
    s["push_x_N"].push(k * 1000, f);
    s["push_y_N"].push(k * 1000, 0.0);
    s["push_z_N"].push(k * 1000, 0.0);
  }
  const double impulse = 4.0 * 2.0 / std::numbers::pi;  // ∫ A sin(π τ / T) dτ over [0, T] = 2 A T / π
  const double expected = impulse / (9.6 + 0.2 + (14.4 / 14.4) * 9.6);
  EXPECT_NEAR(*predicted_rest_displacement(sc, s), expected, 1e-5 * expected);
}

namespace {
// A lane (the recorder's binary capture) holding `frames`.
void write_lane(const std::filesystem::path& p, const std::vector<hil::bus::CanFrame>& frames) {
  std::string bytes;
  char rec[kLaneRecordMax];
  for (const auto& f : frames) bytes.append(rec, append_lane_record(rec, f));
  std::ofstream(p, std::ios::binary) << bytes;
}
hil::bus::CanFrame frame(int64_t t, uint32_t id, std::vector<uint8_t> data, uint8_t flags = 0) {
  hil::bus::CanFrame f;
  f.timestamp_us = t;
  f.id = id;
  f.flags = flags;
  f.len = static_cast<uint8_t>(data.size());
  std::copy(data.begin(), data.end(), f.data.begin());
  return f;
}
}  // namespace

TEST(Recorder, MergeIsOrderedByTimeAndStableOnTies) {
  const auto dir = std::filesystem::temp_directory_path() / "hil_merge_test";
  std::filesystem::create_directories(dir);
  write_lane(dir / "a.rec", {frame(1, 0x123, {0x01}), frame(3, 0x123, {0x02}), frame(3, 0x123, {0x03})});
  write_lane(dir / "b.rec", {frame(2, 0x456, {0x01}), frame(3, 0x456, {0x02})});
  EXPECT_EQ(merge_lanes({{(dir / "a.rec").string(), "vehicle"}, {(dir / "b.rec").string(), "instrument"}},
                        (dir / "out.log").string()),
            5U);
  std::ifstream in(dir / "out.log");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The writer pads seconds to 10 digits as candump -L does.
  EXPECT_EQ(all,
            "(0000000000.000001) vehicle 123#01\n(0000000000.000002) instrument 456#01\n"
            "(0000000000.000003) vehicle 123#02\n(0000000000.000003) vehicle 123#03\n"
            "(0000000000.000003) instrument 456#02\n");
  std::filesystem::remove_all(dir);
}

TEST(Recorder, LaneRecordsKeepEveryFrameExactly) {
  const auto dir = std::filesystem::temp_directory_path() / "hil_lane_test";
  std::filesystem::create_directories(dir);
  using hil::bus::CanFrame;
  std::vector<CanFrame> frames;
  frames.push_back(frame(5, 0x1F334455, {1, 2, 3, 4, 5, 6, 7, 8}, CanFrame::kExtended));
  frames.push_back(frame(6, 0x7FF, {}));
  std::vector<uint8_t> fd(64);
  for (std::size_t i = 0; i < fd.size(); ++i) fd[i] = static_cast<uint8_t>(i * 7);
  frames.push_back(frame(7, 0x10, fd, CanFrame::kFd | CanFrame::kBrs));
  frames.push_back(frame(8, 0x4, std::vector<uint8_t>(8, 0), CanFrame::kError));
  write_lane(dir / "x.rec", frames);
  EXPECT_EQ(std::filesystem::file_size(dir / "x.rec"), (16 + 8) + 16 + (16 + 64) + (16 + 8));
  EXPECT_EQ(merge_lanes({{(dir / "x.rec").string(), "can0"}}, (dir / "x.log").string()), 4U);
  const auto back = hil::bus::read_candump_file((dir / "x.log").string());
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(back[i].frame, frames[i]) << i;
    EXPECT_EQ(back[i].frame.timestamp_us, frames[i].timestamp_us) << i;
    EXPECT_EQ(back[i].iface(), "can0");
  }
  // A cut-off capture is an error naming the file and the record, not a silent end.
  const auto full = std::filesystem::file_size(dir / "x.rec");
  std::filesystem::resize_file(dir / "x.rec", full - 5);
  try {
    (void)merge_lanes({{(dir / "x.rec").string(), "can0"}}, (dir / "y.log").string());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.rec: record 4 is cut off"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// The plots take their data from telemetry_records; it must be the table telemetry.csv holds.
TEST(Telemetry, RecordsAreTheCsvTable) {
  SeriesTable truth, decoded;
  for (int k = 0; k < 4; ++k) {
    truth["p_x_m"].push(4000 * k, 0.25 + 0.1 * k);
    truth["wall0_fn_N"].push(4000 * k, k == 2 ? 1.0 / 3.0 : -2.5e-7 * k);
  }
  decoded["ctl_vm_x_m"].push(1000, 0.75);
  decoded["ctl_vm_x_m"].push(8000, -1.125);  // exactly at row 2's time: held from row 2 on
  const std::filesystem::path csv = std::filesystem::temp_directory_path() / "hil_records_test.csv";
  write_telemetry_csv(truth, decoded, csv.string());
  const std::vector<std::string> cols{"t_s", "p_x_m", "ctl_vm_x_m", "wall0_fn_N", "no_such_column"};
  const std::vector<double> rec = telemetry_records(truth, decoded, cols);
  ASSERT_EQ(rec.size(), 4 * cols.size());
  // Closed form: the time in seconds, truth as is, the decoded value held from its time on.
  const double nan_free[4][4] = {{0.0, 0.25, NAN, 0.0},
                                 {0.004, 0.35, 0.75, -2.5e-7},
                                 {0.008, 0.45, -1.125, 1.0 / 3.0},
                                 {0.012, 0.25 + 0.3, -1.125, -7.5e-7}};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double got = rec[static_cast<std::size_t>(r * 5 + c)];
      if (std::isnan(nan_free[r][c]))
        EXPECT_TRUE(std::isnan(got)) << "row " << r << " col " << cols[static_cast<std::size_t>(c)];
      else
        EXPECT_DOUBLE_EQ(got, nan_free[r][c]) << "row " << r << " col " << cols[static_cast<std::size_t>(c)];
    }
    EXPECT_TRUE(std::isnan(rec[static_cast<std::size_t>(r * 5 + 4)])) << "a missing column is NaN";
  }
  // And the same as what telemetry.csv says (it prints 9 significant digits; empty = no value).
  std::ifstream in(csv);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    for (std::size_t a = 0;;) {
      const std::size_t b = l.find(',', a);
      out.push_back(l.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) return out;
      a = b + 1;
    }
  };
  std::getline(in, line);
  const std::vector<std::string> header = split(line);
  for (int r = 0; r < 4; ++r) {
    ASSERT_TRUE(std::getline(in, line));
    const std::vector<std::string> cells = split(line);
    ASSERT_EQ(cells.size(), header.size());
    for (int c = 0; c < 4; ++c) {
      const auto it = std::find(header.begin(), header.end(), cols[static_cast<std::size_t>(c)]);
      ASSERT_NE(it, header.end()) << cols[static_cast<std::size_t>(c)];
      const std::string& cell = cells[static_cast<std::size_t>(it - header.begin())];
      const double got = rec[static_cast<std::size_t>(r * 5 + c)];
      if (cell.empty()) {
        EXPECT_TRUE(std::isnan(got)) << "row " << r << " " << *it;
      } else {
        const double v = std::stod(cell);
        EXPECT_NEAR(got, v, 1e-8 * std::max(1.0, std::fabs(v))) << "row " << r << " " << *it;
      }
    }
  }
  std::filesystem::remove(csv);
}

// hil run judges from the frames merge_lanes kept; that must be what decoding bus.log gives.
TEST(Recorder, DecodingTheKeptFramesEqualsDecodingBusLog) {
  namespace dc = hil::dronecan;
  const auto dir = std::filesystem::temp_directory_path() / "hil_keep_test";
  std::filesystem::create_directories(dir);
  dc::Publisher<dc::Wrench> wrench(50, dc::Wrench::kDefaultDtid, 8, dc::Transport::kClassic);
  dc::Publisher<dc::RawCommand> raw(10, dc::RawCommand::kDefaultDtid, 8, dc::Transport::kClassic);
  std::vector<hil::bus::CanFrame> inst, veh;
  std::array<hil::bus::CanFrame, 8> out{};
  for (int k = 0; k < 50; ++k) {
    dc::Wrench w;
    w.timestamp_us = 2000 * k;
    w.force_S = {0.5f * static_cast<float>(k), -1.0f, 0.25f};
    const auto e = wrench.publish(w, out);
    ASSERT_TRUE(e.ok());
    for (std::size_t i = 0; i < e.frames; ++i) {
      out[i].timestamp_us = 2000 * k + 10 * static_cast<int64_t>(i);
      inst.push_back(out[i]);
    }
    dc::RawCommand c;
    c.count = 4;
    c.cmd = {};
    for (std::size_t i = 0; i < 4; ++i) c.cmd[i] = 100 * k + static_cast<int32_t>(i);
    const auto r = raw.publish(c, out);
    ASSERT_TRUE(r.ok());
    for (std::size_t i = 0; i < r.frames; ++i) {
      out[i].timestamp_us = 2000 * k + 15;  // ties with nothing; interleaves with the wrench frames
      veh.push_back(out[i]);
    }
  }
  // A stray frame (the middle of a transfer already complete): rejected, and counted under its bus.
  hil::bus::CanFrame stray = inst[1];
  stray.timestamp_us = 5001;
  inst.push_back(stray);
  std::sort(inst.begin(), inst.end(),
            [](const auto& a, const auto& b) { return a.timestamp_us < b.timestamp_us; });
  write_lane(dir / "v.rec", veh);
  write_lane(dir / "i.rec", inst);
  std::vector<MergedFrame> kept;
  const std::vector<LaneFile> lanes{{(dir / "v.rec").string(), "vehicle"},
                                    {(dir / "i.rec").string(), "instrument"}};
  const uint64_t lines = merge_lanes(lanes, (dir / "bus.log").string(), &kept);
  ASSERT_EQ(kept.size(), lines);
  BusLogSummary from_file, from_memory;
  const SeriesTable a = decode_bus_series((dir / "bus.log").string(), from_file);
  const SeriesTable b = decode_bus_series(kept, {"vehicle", "instrument"}, from_memory);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, s] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_EQ(s.t_us, b.at(name).t_us) << name;
    EXPECT_EQ(s.v, b.at(name).v) << name;
  }
  EXPECT_EQ(a.at("ft0_fx_N").v.size(), 50u);
  EXPECT_EQ(a.at("ft0_fx_N").v.back(), 0.5 * 49);
  EXPECT_EQ(a.at("esc_cmd3_bus").v.back(), 100.0 * 49 + 3);
  EXPECT_EQ(from_file.frames, from_memory.frames);
  EXPECT_EQ(from_file.transfers, from_memory.transfers);
  EXPECT_EQ(from_file.messages, from_memory.messages);
  EXPECT_EQ(from_file.rejected, from_memory.rejected);
  ASSERT_FALSE(from_file.rejected.empty());
  EXPECT_EQ(from_file.rejected.begin()->first.rfind("instrument: ", 0), 0u)
      << from_file.rejected.begin()->first;
  EXPECT_EQ(from_memory.frames, lines);
  std::filesystem::remove_all(dir);
}
