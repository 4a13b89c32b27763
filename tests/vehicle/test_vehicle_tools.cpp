// Units of hil gcs and hil preflight: the command words, the content and sequence rules of the
// station, and the preflight judgement on hand-made observations (the shared node rule, ESC Status,
// bus load, error frames).
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "vehicle/gcs.hpp"
#include "vehicle/preflight.hpp"

using namespace hil::harness;
namespace dc = hil::dronecan;

namespace {

std::vector<GcsCommand> parse(std::vector<std::string> w) {
  return parse_gcs_commands(w);
}

TEST(GcsCommands, WordsJoinedByThen) {
  const auto c =
      parse({"arm", "then",   "hover", "0",    "0.5",   "-1",  "--yaw", "0.25", "then", "ramp", "2",  "0",
             "0",   "--over", "3",     "then", "limit", "1.5", "then",  "land", "then", "wait", "2.5"});
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[5].kind, GcsCommand::Kind::kWait);
  EXPECT_DOUBLE_EQ(c[5].over_s, 2.5);
  EXPECT_EQ(c[0].kind, GcsCommand::Kind::kArm);
  EXPECT_EQ(c[1].kind, GcsCommand::Kind::kHover);
  EXPECT_FLOAT_EQ(c[1].v[1], 0.5f);
  EXPECT_FLOAT_EQ(c[1].v[2], -1.0f);
  ASSERT_TRUE(c[1].yaw.has_value());
  EXPECT_FLOAT_EQ(*c[1].yaw, 0.25f);
  EXPECT_EQ(c[2].kind, GcsCommand::Kind::kRamp);
  EXPECT_DOUBLE_EQ(c[2].over_s, 3.0);
  EXPECT_FLOAT_EQ(c[3].limit_N, 1.5f);
  EXPECT_EQ(c[4].kind, GcsCommand::Kind::kLand);
}

TEST(GcsCommands, BadWordsAreNamed) {
  auto msg = [](std::vector<std::string> w) {
    try {
      (void)parse_gcs_commands(w);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg({"fly"}).find("unknown command 'fly'"), std::string::npos);
  EXPECT_NE(msg({"force", "1", "x", "0"}).find("'x' is not a number"), std::string::npos);
  EXPECT_NE(msg({"force", "1", "0"}).find("missing a number"), std::string::npos);
  EXPECT_NE(msg({"ramp", "1", "0", "0"}).find("--over"), std::string::npos);
  EXPECT_NE(msg({"limit", "-1"}).find(">= 0"), std::string::npos);
  EXPECT_NE(msg({"arm", "disarm"}).find("'then'"), std::string::npos);
  EXPECT_NE(msg({"arm", "then"}).find("needs a command"), std::string::npos);
}

TEST(GcsContent, SequenceAndLevels) {
  GcsContent g(255);
  const std::array<float, 3> here{0.1f, 0.2f, -0.3f};
  EXPECT_FALSE(g.any());
  auto c = g.apply({GcsCommand::Kind::kArm, {}, {}, 0, 0}, here);
  EXPECT_TRUE(g.any());
  EXPECT_EQ(c.sequence, 255);
  EXPECT_EQ(c.action, dc::InteractionCommand::Action::kArm);
  EXPECT_EQ(c.mode, dc::InteractionMode::kHold);  // arming with mode idle would be refused
  EXPECT_EQ(c.p_ref_W, here);                     // hold where the vehicle is
  c = g.apply({GcsCommand::Kind::kForce, {1, 0, 0}, {}, 0, 0}, here);
  EXPECT_EQ(c.sequence, 0);                                   // mod 256
  EXPECT_EQ(c.action, dc::InteractionCommand::Action::kArm);  // the arm level stays
  EXPECT_EQ(c.mode, dc::InteractionMode::kInteraction);
  EXPECT_EQ(c.p_ref_W, here);  // the anchor reference is kept
  c = g.apply({GcsCommand::Kind::kLimit, {}, {}, 0, 2.5f}, here);
  EXPECT_FLOAT_EQ(c.contact_force_limit, 2.5f);
  EXPECT_EQ(c.mode, dc::InteractionMode::kInteraction);
  c = g.set_force({0.5f, 0, 0});
  EXPECT_EQ(c.sequence, 2);
  c = g.renew();
  EXPECT_EQ(c.sequence, 3);
  EXPECT_FLOAT_EQ(c.f_v_W[0], 0.5f);
  const uint8_t before = g.current().sequence;
  (void)g.apply({GcsCommand::Kind::kWatch, {}, {}, 0, 0}, here);
  EXPECT_EQ(g.current().sequence, before);  // watch sends nothing new
  c = g.apply({GcsCommand::Kind::kDisarm, {}, {}, 0, 0}, here);
  EXPECT_EQ(c.action, dc::InteractionCommand::Action::kDisarm);
  EXPECT_EQ(c.mode, dc::InteractionMode::kIdle);
}

BusObservation complete_bus() {
  BusObservation o;
  o.window_us = 3'000'000;
  for (int id : {10, 20, 21, 22, 23, 30, 31, 40}) {
    NodeSeen& n = o.nodes[static_cast<std::size_t>(id)];
    n.id = static_cast<uint8_t>(id);
    n.status_seen = true;
    n.status_age_us = 500'000;
    if (id >= 20 && id <= 23) n.esc_status_age_us = 20'000;
  }
  o.frames = 3000;
  o.bus_time_us = 0.4 * 3e6;  // 40 %
  return o;
}

TEST(Preflight, CompleteBusIsReady) {
  const PreflightResult r = judge_preflight(PreflightOptions{}, complete_bus());
  EXPECT_TRUE(r.ok()) << preflight_report(PreflightOptions{}, r);
  EXPECT_NEAR(r.utilisation, 0.4, 1e-12);
  EXPECT_NEAR(r.frames_per_s, 1000, 1e-9);
}

TEST(Preflight, EachProblemNamed) {
  BusObservation o = complete_bus();
  o.nodes[21] = NodeSeen{};                 // ESC 1 gone
  o.nodes[30].health = 1;                   // IMU warning
  o.nodes[10].mode = 1;                     // controller initialising
  o.nodes[40].status_age_us = 3'500'000;    // ground station silent
  o.nodes[22].esc_status_age_us = 400'000;  // ESC 2 Status stale
  o.bus_time_us = 0.6 * 3e6;                // 60 %
  o.error_frames = 2;
  o.bus_off = true;
  const PreflightResult r = judge_preflight(PreflightOptions{}, o);
  std::string all;
  for (const Problem& p : r.problems) all += p.subject + ": " + p.what + "\n";
  EXPECT_NE(all.find("esc1 (21): missing"), std::string::npos) << all;
  EXPECT_NE(all.find("imu (30): unhealthy: health WARNING"), std::string::npos) << all;
  EXPECT_NE(all.find("controller (10): not operational: mode INITIALIZATION"), std::string::npos) << all;
  EXPECT_NE(all.find("ground_station (40): silent"), std::string::npos) << all;
  EXPECT_NE(all.find("esc2 (22): esc.Status silent"), std::string::npos) << all;
  EXPECT_NE(all.find("bus: load 60.0%"), std::string::npos) << all;
  EXPECT_NE(all.find("bus-off"), std::string::npos) << all;
  EXPECT_EQ(r.problems.size(), 7u) << all;
}

// The driver's report of the interface (read by rtnetlink on a real bus; here a state the emulated
// controller cannot reach): BUS-OFF, ERROR-PASSIVE and another bit rate refuse, ERROR-WARNING and
// restart-ms 0 only warn; the report shows the link line.
hil::bus::CanLinkInfo can0(hil::bus::CanState state, uint32_t bitrate, uint32_t restart_ms = 100) {
  hil::bus::CanLinkInfo l;
  std::strcpy(l.name.data(), "can0");
  std::strcpy(l.kind.data(), "can");
  l.up = l.running = true;
  l.mtu = 16;
  l.txqueuelen = 10;
  l.has_state = l.has_berr = l.has_restart_ms = true;
  l.state = state;
  l.tx_error_count = state == hil::bus::CanState::kBusOff ? 255 : 0;
  l.bitrate = bitrate;
  l.sample_point_permille = 875;
  l.restart_ms = restart_ms;
  return l;
}

TEST(Preflight, TheReportShowsTheConfigurationsScheduleBesideTheMeasuredLoad) {
  PreflightOptions opt;
  const PreflightResult r = judge_preflight(opt, complete_bus());
  const std::string line = "schedule of the configuration (`hil bus-load`): ";
  EXPECT_EQ(preflight_report(opt, r).find(line), std::string::npos) << "none given, none shown";
  opt.schedule_utilisation = 0.46488;  // the default schedule's 464.88 kbit/s
  EXPECT_NE(preflight_report(opt, r).find(line + "46.5% of 1000 kbit/s\n"), std::string::npos)
      << preflight_report(opt, r);
}

TEST(Preflight, TheDriversLinkStateAndBitRateAreJudged) {
  PreflightOptions opt;  // configured: 1 Mbit/s
  BusObservation o = complete_bus();
  o.link = can0(hil::bus::CanState::kErrorActive, 1000000);
  PreflightResult r = judge_preflight(opt, o);
  EXPECT_TRUE(r.ok()) << preflight_report(opt, r);
  EXPECT_NE(preflight_report(opt, r).find("link: can0 (can): ERROR-ACTIVE (berr tx 0 rx 0), bitrate 1000000"),
            std::string::npos)
      << preflight_report(opt, r);

  auto refused = [&](const hil::bus::CanLinkInfo& l, const std::string& what) {
    BusObservation x = complete_bus();
    x.link = l;
    const PreflightResult res = judge_preflight(opt, x);
    std::string all;
    for (const Problem& p : res.problems) all += p.subject + ": " + p.what + "\n";
    EXPECT_FALSE(res.ok()) << what;
    EXPECT_NE(all.find("link: " + what), std::string::npos) << all;
  };
  refused(can0(hil::bus::CanState::kBusOff, 1000000), "can0 is BUS-OFF (berr tx 255 rx 0)");
  refused(can0(hil::bus::CanState::kErrorPassive, 1000000), "can0 is ERROR-PASSIVE");
  refused(can0(hil::bus::CanState::kErrorActive, 500000),
          "can0 runs at 500000 bit/s, the configuration says 1000000");

  o.link = can0(hil::bus::CanState::kErrorWarning, 1000000, 0);
  r = judge_preflight(opt, o);
  EXPECT_TRUE(r.ok()) << preflight_report(opt, r);
  ASSERT_EQ(r.warnings.size(), 2u);
  const std::string report = preflight_report(opt, r);
  EXPECT_NE(report.find("warning: can0 is ERROR-WARNING"), std::string::npos) << report;
  EXPECT_NE(report.find("warning: can0: restart-ms 0"), std::string::npos) << report;
}

}  // namespace
