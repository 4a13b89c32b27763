// The metric registry (metrics.hpp): every metric is registered once with what the docs and hil check
// need, every registered metric is computable, and no computation names a metric the registry lacks.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "evaluate.hpp"
#include "hil/dronecan/hil_types.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/dronecan/standard_types.hpp"
#include "metrics.hpp"
#include "scenario.hpp"

using namespace hil::harness;

namespace {

// A wall with an F/T sensor (normal -x), a push along +x at 2 s, a reference and a virtual force.
const char* kWorld = R"(name: metrics
duration_s: 10
walls:
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor: {rate_hz: 500}
pushes:
  - profile: half_sine
    start_s: 2.0
    duration_s: 1.0
    magnitude_N: 4.0
    direction: [1, 0, 0]
faults:
  - at_s: 1.0
    sensor: {device: imu, mode: dropout}
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
  - t_s: 4.0
    mode: interaction
    f_v_W_N: [1.5, 0, 0]
)";

// Every series a metric may read, with a contact from 5 s on.
SeriesTable synthetic_run() {
  SeriesTable s;
  for (int64_t k = 0; k <= 1000; ++k) {
    const int64_t t = k * 10000;
    const bool contact = t >= 5'000'000;
    s["ft0_fz_N"].push(t, contact ? 3.0 : 0.0);
    s["wall0_ft_fz_N"].push(t, contact ? 3.0 : 0.0);
    s["wall0_fn_N"].push(t, contact ? 3.0 : 0.0);
    s["wall0_contact"].push(t, contact ? 1.0 : 0.0);
    s["wall0_penetration_m"].push(t, contact ? 1e-3 : 0.0);
    s["ctl_fext_x_N"].push(t, contact ? -2.9 : 0.0);
    s["ctl_fext_y_N"].push(t, 0.0);
    s["ctl_fext_z_N"].push(t, 0.0);
    s["p_x_m"].push(t, t >= 3'000'000 ? 0.1 : 0.0);
    s["p_y_m"].push(t, 0.0);
    s["p_z_m"].push(t, -1.0);
    s["push_x_N"].push(t, t >= 2'000'000 && t <= 3'000'000 ? 2.0 : 0.0);
    s["push_y_N"].push(t, 0.0);
    s["push_z_N"].push(t, 0.0);
  }
  return s;
}

}  // namespace

TEST(MetricRegistry, EachMetricIsRegisteredOnceWithWhatItNeeds) {
  std::set<std::string_view> names;
  ASSERT_FALSE(metric_registry().empty());
  for (const MetricDef& m : metric_registry()) {
    EXPECT_TRUE(names.insert(m.name).second) << "registered twice: " << m.name;
    EXPECT_FALSE(m.unit.empty()) << m.name;
    EXPECT_FALSE(m.description.empty()) << m.name;
    EXPECT_FALSE(m.signals.empty()) << m.name;
    EXPECT_NE(m.compute, nullptr) << m.name;
    // A metric on bus signals names the messages they come from.
    if (m.needs == MetricNeeds::kBus) {
      EXPECT_FALSE(m.messages.empty()) << m.name;
    }
    // A metric is never also a signal's name (an expectation's `metric` means one or the other).
    EXPECT_FALSE(is_bus_signal(m.name)) << m.name;
    EXPECT_EQ(find_metric(m.name), &m);
    EXPECT_TRUE(is_builtin_metric(m.name));
  }
  EXPECT_EQ(find_metric("contact_forse"), nullptr);
  EXPECT_EQ(find_metric("ft0_fz_N"), nullptr);
}

TEST(MetricRegistry, EveryRegisteredMetricIsComputable) {
  const Scenario sc = parse_scenario(kWorld, "s.yaml", ".");
  const SeriesTable s = synthetic_run();
  for (const MetricDef& m : metric_registry()) {
    Expectation e;
    e.metric = std::string(m.name);
    e.t0_us = 6'000'000;
    e.t1_us = 10'000'000;
    const MetricValue v = m.compute({sc, s, e, nullptr});
    EXPECT_EQ(v.name, m.name) << "the computation registered for " << m.name << " computes " << v.name;
    EXPECT_EQ(v.note.find("unknown"), std::string::npos) << m.name << ": " << v.note;
    if (m.needs == MetricNeeds::kFaultRecord) continue;  // needs a run's facts
    ASSERT_TRUE(v.value.has_value()) << m.name << ": " << v.note;
    EXPECT_EQ(v.unit, m.unit) << m.name;
  }
  // Closed forms of the synthetic run: a mean contact force of 3 N, RMS estimate error 0.1 N, the
  // first contact at 5 s, never lost, settled at once; 0.1 m along the push.
  auto value = [&](std::string_view name) {
    Expectation e;
    e.metric = std::string(name);
    e.t0_us = 6'000'000;
    e.t1_us = 10'000'000;
    return *find_metric(name)->compute({sc, s, e, nullptr}).value;
  };
  EXPECT_DOUBLE_EQ(value("contact_force"), 3.0);
  EXPECT_DOUBLE_EQ(value("peak_contact_force"), 3.0);
  EXPECT_NEAR(value("force_estimate_error"), 0.1, 1e-12);
  EXPECT_NEAR(value("force_estimate_rel_error"), 0.1 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(value("max_penetration"), 1e-3);
  EXPECT_DOUBLE_EQ(value("contact_losses"), 0.0);
  EXPECT_DOUBLE_EQ(value("settling_time"), 0.0);
  EXPECT_NEAR(value("rest_displacement"), 0.1, 1e-12);
  EXPECT_NEAR(value("position_error"), 0.1, 1e-12);  // |p - p_ref| = 0.1 m in x
}

TEST(MetricRegistry, NoComputationNamesAnUnregisteredMetric) {
  // The metric names the computations compare against or return: each must be registered.
  const std::regex named(R"((?:name|metric|kName)\s*(?:==|=)\s*"([a-z_]+)\")");
  std::size_t seen = 0;
  for (const char* file : {"metrics.cpp", "fault_metrics.cpp", "evaluate.cpp"}) {
    std::ifstream in(std::string(HIL_HARNESS_SRC_DIR) + "/" + file);
    ASSERT_TRUE(in) << file;
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    for (auto it = std::sregex_iterator(text.begin(), text.end(), named); it != std::sregex_iterator();
         ++it) {
      ++seen;
      EXPECT_TRUE(is_builtin_metric((*it)[1].str()))
          << file << " computes '" << (*it)[1] << "', not registered";
    }
  }
  EXPECT_GE(seen, metric_registry().size());  // the scan finds the computations
}

TEST(MetricRegistry, WhatAnExpectationNeedsFollowsTheRegistry) {
  for (const MetricDef& m : metric_registry()) {
    Expectation e;
    e.metric = std::string(m.name);
    const auto needs = needs_beyond_bus(e);
    if (m.needs == MetricNeeds::kBus) {
      EXPECT_FALSE(needs.has_value()) << m.name;
    } else {
      EXPECT_EQ(needs.value_or(""), to_string(m.needs)) << m.name;
    }
  }
}

TEST(RunSignals, TheBusSignalsListedAreTheOnesTheDecoderGives) {
  // Two walls with a sensor (nodes 50 and 52), the hand tool (51), the controller's State and its
  // ESC commands: decoding them gives exactly the names bus_signal_names lists (with
  // ctl_fext_normal_N added by add_derived_series).
  const Scenario sc = parse_scenario(R"(name: signals
duration_s: 5
walls:
  - {point_W_m: [1, 0, 0], normal_W: [-1, 0, 0], ft_sensor: {rate_hz: 500}}
  - {point_W_m: [0, 0, 0], normal_W: [0, 0, -1]}
  - {point_W_m: [0, 1, 0], normal_W: [0, -1, 0], ft_sensor: {rate_hz: 500}}
hand_ft_sensor: {rate_hz: 500}
)",
                                     "s.yaml", ".");
  namespace dc = hil::dronecan;
  std::vector<MergedFrame> frames;
  std::array<hil::bus::CanFrame, 8> out{};
  auto add = [&](auto& pub, const auto& msg) {
    const auto e = pub.publish(msg, out);
    ASSERT_TRUE(e.ok());
    for (std::size_t i = 0; i < e.frames; ++i) frames.push_back(MergedFrame{out[i], 0});
  };
  dc::Publisher<dc::Wrench> w50(50, dc::Wrench::kDefaultDtid, 8, dc::Transport::kClassic);
  dc::Publisher<dc::Wrench> w51(51, dc::Wrench::kDefaultDtid, 8, dc::Transport::kClassic);
  dc::Publisher<dc::Wrench> w52(52, dc::Wrench::kDefaultDtid, 8, dc::Transport::kClassic);
  dc::Publisher<dc::InteractionState> state(10, dc::InteractionState::kDefaultDtid, 8,
                                            dc::Transport::kClassic);
  dc::Publisher<dc::RawCommand> raw(10, dc::RawCommand::kDefaultDtid, 8, dc::Transport::kClassic);
  add(w50, dc::Wrench{});
  add(w51, dc::Wrench{});
  add(w52, dc::Wrench{});
  add(state, dc::InteractionState{});
  dc::RawCommand c;
  c.count = 4;
  add(raw, c);
  BusLogSummary summary;
  SeriesTable decoded = decode_bus_series(frames, {"vehicle"}, summary);
  add_derived_series(sc, decoded);
  std::set<std::string> got, listed;
  for (const auto& [name, series] : decoded) got.insert(name);
  for (const std::string& n : bus_signal_names(sc)) {
    listed.insert(n);
    EXPECT_TRUE(is_bus_signal(n)) << n;
  }
  EXPECT_EQ(got, listed);
  // run_signal_names adds the truth columns: wall 1 has no F/T truth, there is no wall 3.
  const std::vector<std::string> all = run_signal_names(sc);
  auto has = [&](std::string_view n) { return std::find(all.begin(), all.end(), n) != all.end(); };
  EXPECT_TRUE(has("p_z_m") && has("wall2_ft_fz_N") && has("ft1_tz_N_m") && has("hand_fx_N"));
  EXPECT_FALSE(has("wall1_ft_fz_N") || has("wall3_fn_N") || has("ft2_fz_N") || has("t_s"));
}

TEST(RunSignals, TheControllersStateIsTheOneOfTheRunsControllerNode) {
  // An external controller at node 12: its State is the controller's; a State from node 10 (another
  // node on the bus) is not. With the default node the other way round.
  namespace dc = hil::dronecan;
  std::vector<MergedFrame> frames;
  std::array<hil::bus::CanFrame, 8> out{};
  auto add = [&](uint8_t node, float pos_x) {
    dc::Publisher<dc::InteractionState> pub(node, dc::InteractionState::kDefaultDtid, 8,
                                            dc::Transport::kClassic);
    dc::InteractionState m{};
    m.p_v_W[0] = pos_x;
    const auto e = pub.publish(m, out);
    ASSERT_TRUE(e.ok());
    for (std::size_t i = 0; i < e.frames; ++i) frames.push_back(MergedFrame{out[i], 0});
  };
  add(10, 1.0F);
  add(12, 2.0F);
  for (const auto& [node, want] : {std::pair<uint8_t, double>{12, 2.0}, {10, 1.0}}) {
    BusLogSummary summary;
    const SeriesTable decoded = decode_bus_series(frames, {"vehicle"}, summary, node);
    const auto it = decoded.find("ctl_vm_x_m");
    ASSERT_NE(it, decoded.end()) << int(node);
    ASSERT_EQ(it->second.v.size(), 1U) << int(node);
    EXPECT_EQ(it->second.v[0], want) << int(node);
  }
}
