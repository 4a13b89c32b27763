// Unit tests of the sweep library: key paths into YAML trees, the sweep file's schema and its
// errors (file:line:col), the expansion (grid, zip, ranges, seeded random draws, seeds, repeats, ids),
// the validation of every run through the scenario loader, shards, the sweep checks, and the merged
// report's independence of the order its runs come in.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>

#include "scenario.hpp"
#include "sweep/checks.hpp"
#include "sweep/expand.hpp"
#include "sweep/shard.hpp"
#include "sweep/summary.hpp"
#include "sweep/sweep_file.hpp"
#include "sweep/yaml_tree.hpp"
#include "yaml_reader.hpp"

using namespace hil::harness;
using namespace hil::harness::sweep;
namespace fs = std::filesystem;

namespace {

// The base scenario of these tests; line numbers below refer to it (line 9 holds the stiffness).
const char* kBase = R"(name: unit
duration_s: 10
walls:
  - name: plate
    point_W_m: [0.95, 0.0, 0.0]
    normal_W: [-1.0, 0.0, 0.0]
    ft_sensor: {rate_hz: 500}
controller:
  vm: {x: {stiffness: 7.2}}
ground_station:
  - t_s: 0.5
    arm: true
    mode: hold
    p_ref_W_m: [0, 0, -1]
  - t_s: 2.0
    mode: interaction
    f_v_W_N: [1.5, 0, 0]
expect:
  - metric: contact_force_error
    window_s: [8, 10]
    max: 0.05
)";

class Dir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hil-sweep-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.yaml") << kBase;
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A sweep file over base.yaml: "sweep:\n  base: base.yaml\n" + body (indented by the caller).
  SweepSpec parse(const std::string& body) {
    return parse_sweep("sweep:\n  base: base.yaml\n" + body, (dir_ / "s.yaml").string(), dir_.string());
  }
  std::string error_of(const std::string& body, bool expand = false) {
    try {
      const SweepSpec s = parse(body);
      if (expand) (void)expand_sweep(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  [[nodiscard]] std::string sweep_file() const { return (dir_ / "s.yaml").string(); }
  [[nodiscard]] std::string base_file() const { return (dir_ / "base.yaml").string(); }
  fs::path dir_;
};

std::vector<std::string> texts(const ParamSpec& p) {
  std::vector<std::string> v;
  for (const auto& n : p.values) v.push_back(value_text(n));
  return v;
}

std::vector<std::string> ids(const std::vector<SweepRun>& runs) {
  std::vector<std::string> v;
  for (const auto& r : runs) v.push_back(r.id);
  return v;
}

// ---------------------------------------------------------------------------------------------------
// Key paths and YAML trees

TEST(KeyPath, ParsesKeysIndicesAndSelectors) {
  const KeyPath a = parse_key_path("controller.vm.x.stiffness");
  ASSERT_EQ(a.steps.size(), 4u);
  EXPECT_EQ(a.steps[3].key, "stiffness");
  const KeyPath b = parse_key_path("walls[1].stiffness_N_per_m");
  ASSERT_EQ(b.steps.size(), 3u);
  EXPECT_EQ(b.steps[1].kind, PathStep::Kind::kIndex);
  EXPECT_EQ(b.steps[1].index, 1u);
  EXPECT_EQ(b.prefix(2), "walls[1]");
  const KeyPath c = parse_key_path("expect[metric=settling_time].max");
  ASSERT_EQ(c.steps.size(), 3u);
  EXPECT_EQ(c.steps[1].kind, PathStep::Kind::kSelect);
  EXPECT_EQ(c.steps[1].key, "metric");
  EXPECT_EQ(c.steps[1].value, "settling_time");
  EXPECT_EQ(c.prefix(3), "expect[metric=settling_time].max");
}

TEST(KeyPath, RejectsMalformedPaths) {
  for (const char* bad :
       {"", ".a", "a..b", "a.", "a[", "a[]", "a[x]", "a[-1]", "a[=1]", "a[b=]", "a b", "[0]", "a]"})
    EXPECT_THROW(parse_key_path(bad), std::invalid_argument) << bad;
}

TEST(KeyPath, OverlapIsPrefixInEitherDirection) {
  EXPECT_TRUE(overlaps(parse_key_path("walls[1]"), parse_key_path("walls[1].stiffness_N_per_m")));
  EXPECT_TRUE(overlaps(parse_key_path("a.b"), parse_key_path("a.b")));
  EXPECT_FALSE(overlaps(parse_key_path("walls[0].x"), parse_key_path("walls[1].x")));
  EXPECT_FALSE(overlaps(parse_key_path("a.b"), parse_key_path("a.c")));
}

TEST(YamlTree, SetNodeCreatesMissingKeysAndReplacesValues) {
  YAML::Node t = YAML::Load(kBase);
  set_node(t, parse_key_path("controller.vm.x.mass"), YAML::Node("0.16"));
  set_node(t, parse_key_path("controller.vm.x.stiffness"), YAML::Node("28.8"));
  set_node(t, parse_key_path("imu.rate_hz"), YAML::Node("250"));
  set_node(t, parse_key_path("walls[0].stiffness_N_per_m"), YAML::Node("5000"));
  set_node(t, parse_key_path("ground_station[t_s=2].f_v_W_N"), YAML::Load("[2, 0, 0]"));
  set_node(t, parse_key_path("ground_station[1].f_v_W_N[0]"), YAML::Node("3"));
  const YAML::Node r = YAML::Load(emit_yaml(t));
  EXPECT_EQ(r["controller"]["vm"]["x"]["mass"].Scalar(), "0.16");
  EXPECT_EQ(r["controller"]["vm"]["x"]["stiffness"].Scalar(), "28.8");
  EXPECT_EQ(r["imu"]["rate_hz"].Scalar(), "250");
  EXPECT_EQ(r["walls"][0]["stiffness_N_per_m"].Scalar(), "5000");
  EXPECT_EQ(r["walls"][0]["name"].Scalar(), "plate");
  EXPECT_EQ(value_text(r["ground_station"][1]["f_v_W_N"]), "[3, 0, 0]");
  EXPECT_EQ(r["ground_station"].size(), 2u);
}

TEST(YamlTree, SetNodeRefusesWhatTheBaseCannotHold) {
  YAML::Node t = YAML::Load(kBase);
  auto msg = [&](const char* path) {
    try {
      set_node(t, parse_key_path(path), YAML::Node("1"));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg("walls[3].name").find("walls has 1 entry"), std::string::npos) << msg("walls[3].name");
  EXPECT_NE(msg("ground_station[t_s=7].arm").find("0 entries"), std::string::npos);
  EXPECT_NE(msg("expect[name=x].max").find("0 entries"), std::string::npos);  // an entry without the field
  EXPECT_FALSE(find_node(t, parse_key_path("expect[name=x].max")).IsDefined());
  EXPECT_NE(msg("name.x").find("not a mapping"), std::string::npos);
  EXPECT_NE(msg("walls.name").find("select an entry"), std::string::npos);
  EXPECT_NE(msg("pushes[0].magnitude_N").find("no pushes"), std::string::npos)
      << msg("pushes[0].magnitude_N");
}

TEST(YamlTree, EmitKeepsQuotesAndFlowStyle) {
  const YAML::Node t = YAML::Load("a: \"7.2\"\nb: [1, 2]\nc: {x: 1}\nd: plain\ne:\n  - 1\n");
  const std::string text = emit_yaml(t);
  const YAML::Node r = YAML::Load(text);
  EXPECT_EQ(r["a"].Tag(), "!") << text;  // still a quoted string: loaders refuse it as a number
  EXPECT_EQ(r["d"].Tag(), "?");
  EXPECT_NE(text.find("b: [1, 2]"), std::string::npos) << text;
  EXPECT_NE(text.find("c: {x: 1}"), std::string::npos) << text;
  EXPECT_EQ(r["e"][0].Scalar(), "1");
}

// ---------------------------------------------------------------------------------------------------
// The sweep file and its expansion

TEST_F(Dir, GridFirstParameterSlowestSeedsInner) {
  const SweepSpec s = parse(
      "  parameters:\n"
      "    - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, 14.4]}\n"
      "    - {key: 'walls[0].name', values: [a, b, c]}\n"
      "  seeds: [5, 6]\n");
  const auto runs = expand_runs(s, 1);
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(runs[0].id, "0000-kpv7.2-namea-seed5");
  EXPECT_EQ(runs[1].id, "0001-kpv7.2-namea-seed6");
  EXPECT_EQ(runs[2].id, "0002-kpv7.2-nameb-seed5");
  EXPECT_EQ(runs[6].id, "0006-kpv14.4-namea-seed5");
  EXPECT_EQ(runs[11].id, "0011-kpv14.4-namec-seed6");
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].index, i);
  const auto all = ids(runs);
  const std::set<std::string> unique(all.begin(), all.end());
  EXPECT_EQ(unique.size(), runs.size());
}

TEST_F(Dir, ZipTakesValuesTogetherAndGroupsZipInsideAGrid) {
  const SweepSpec z = parse(
      "  combine: zip\n"
      "  parameters:\n"
      "    - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, 14.4, 28.8]}\n"
      "    - {key: controller.vm.x.damping_abs, label: kdv, values: [6.8, 9.6, 13.6]}\n");
  EXPECT_EQ(ids(expand_runs(z, 3)),
            (std::vector<std::string>{"0000-kpv7.2-kdv6.8-seed3", "0001-kpv14.4-kdv9.6-seed3",
                                      "0002-kpv28.8-kdv13.6-seed3"}));
  const SweepSpec g = parse(
      "  parameters:\n"
      "    - zip:\n"
      "        - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, 28.8]}\n"
      "        - {key: controller.vm.x.damping_abs, label: kdv, values: [6.8, 13.6]}\n"
      "    - {key: 'walls[0].name', label: w, values: [a, b]}\n");
  EXPECT_EQ(ids(expand_runs(g, 1)),
            (std::vector<std::string>{"0000-kpv7.2-kdv6.8-wa-seed1", "0001-kpv7.2-kdv6.8-wb-seed1",
                                      "0002-kpv28.8-kdv13.6-wa-seed1", "0003-kpv28.8-kdv13.6-wb-seed1"}));
}

TEST_F(Dir, ZipOfUnequalLengthsNamesFileLineColumn) {
  const std::string e = error_of(
      "  combine: zip\n"
      "  parameters:\n"
      "    - {key: controller.vm.x.stiffness, values: [7.2, 14.4, 28.8]}\n"
      "    - {key: controller.vm.x.damping_abs, values: [6.8, 9.6]}\n");
  EXPECT_EQ(e.rfind(sweep_file() + ":6:7: sweep.parameters[1]: has 2 values", 0), 0u) << e;
  const std::string g = error_of(
      "  parameters:\n"
      "    - zip:\n"
      "        - {key: controller.vm.x.stiffness, values: [7.2, 14.4]}\n"
      "        - {key: controller.vm.x.damping_abs, values: [6.8]}\n");
  EXPECT_EQ(g.rfind(sweep_file() + ":6:11: sweep.parameters[0].zip[1]: has 1 values", 0), 0u) << g;
}

TEST_F(Dir, RangesByStepAndCountLinearAndLog) {
  const SweepSpec s = parse(
      "  parameters:\n"
      "    - {key: a.b, range: {start: 0, stop: 1, step: 0.25}}\n"
      "    - {key: a.c, range: {start: 0, stop: 0.3, step: 0.1}}\n"
      "    - {key: a.d, range: {start: 1, stop: 2, count: 3}}\n"
      "    - {key: a.e, range: {start: 0.16, stop: 16, count: 3, scale: log}}\n"
      "    - {key: a.f, range: {start: 5, stop: 1, step: -2}}\n");
  const auto p = s.parameters();
  EXPECT_EQ(texts(*p[0]), (std::vector<std::string>{"0", "0.25", "0.5", "0.75", "1"}));
  EXPECT_EQ(texts(*p[1]), (std::vector<std::string>{"0", "0.1", "0.2", "0.3"}));  // not 0.30000000000000004
  EXPECT_EQ(texts(*p[2]), (std::vector<std::string>{"1", "1.5", "2"}));
  EXPECT_EQ(texts(*p[3]), (std::vector<std::string>{"0.16", "1.6", "16"}));
  EXPECT_EQ(texts(*p[4]), (std::vector<std::string>{"5", "3", "1"}));
}

TEST_F(Dir, BadRangesNameTheirKey) {
  auto e = [&](const char* range) {
    return error_of(std::string("  parameters:\n    - key: a.b\n      range: ") + range + "\n");
  };
  EXPECT_NE(e("{start: 0, stop: 1, step: 0}").find(":5:40: sweep.parameters[0].range.step: must not be 0"),
            std::string::npos)
      << e("{start: 0, stop: 1, step: 0}");
  EXPECT_NE(e("{start: 0, stop: 1, step: -1}").find("goes away from stop"), std::string::npos);
  EXPECT_NE(e("{start: 0, stop: 1}").find("exactly one of step and count"), std::string::npos);
  EXPECT_NE(e("{start: 0, stop: 1, count: 3, scale: log}").find("start > 0 and stop > 0"), std::string::npos);
  EXPECT_NE(e("{start: 0, stop: 1, count: 1}").find("range.count"), std::string::npos);
  EXPECT_NE(e("{start: 0, stop: 1, step: 1e-9}").find("at most 10000"), std::string::npos);
  EXPECT_NE(e("{start: 0, stop: 1, stepp: 1}").find("range.stepp: unknown key"), std::string::npos);
}

TEST_F(Dir, RandomDrawsAreFixedByTheirSeed) {
  auto draws = [&](const std::string& r) {
    return texts(*parse("  parameters:\n    - key: a.b\n      random: " + r + "\n").parameters()[0]);
  };
  const auto u1 = draws("{distribution: uniform, min: 2, max: 6, count: 50, seed: 42}");
  const auto u2 = draws("{distribution: uniform, min: 2, max: 6, count: 50, seed: 42}");
  const auto u3 = draws("{distribution: uniform, min: 2, max: 6, count: 50, seed: 43}");
  EXPECT_EQ(u1, u2);
  EXPECT_NE(u1, u3);
  double lo = 1e9, hi = -1e9, sum = 0;
  for (const auto& t : u1) {
    const double v = std::stod(t);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
    EXPECT_LE(t.size(), 7u) << t;  // 6 significant digits (digits: 6, the default)
  }
  EXPECT_GE(lo, 2.0);
  EXPECT_LE(hi, 6.0);
  EXPECT_NEAR(sum / 50, 4.0, 0.5);  // mean of U(2, 6): 4; the standard error of 50 draws is 0.16
  const auto n =
      draws("{distribution: normal, mean: 10, std: 2, min: 8, max: 13, count: 200, seed: 7, digits: 4}");
  EXPECT_EQ(
      n, draws("{distribution: normal, mean: 10, std: 2, min: 8, max: 13, count: 200, seed: 7, digits: 4}"));
  double s = 0;
  for (const auto& t : n) {
    const double v = std::stod(t);
    EXPECT_GE(v, 8.0);
    EXPECT_LE(v, 13.0);
    s += v;
  }
  // The mean of N(10, 2) truncated to [8, 13]: 10 + 2 (φ(-1) - φ(1.5)) / (Φ(1.5) - Φ(-1)) = 10.196.
  EXPECT_NEAR(s / 200, 10.196, 0.35);
  EXPECT_NE(
      error_of(
          "  parameters:\n    - key: a.b\n      random: {distribution: uniform, min: 0, max: 1, count: 2}\n")
          .find("need their own seed"),
      std::string::npos);
}

TEST_F(Dir, SeedsListCountAndRepeat) {
  const SweepSpec a = parse("  seeds: {count: 3, start: 10}\n  repeat: 2\n");
  EXPECT_EQ(ids(expand_runs(a, 1)),
            (std::vector<std::string>{"0000-seed10-r0", "0001-seed10-r1", "0002-seed11-r0", "0003-seed11-r1",
                                      "0004-seed12-r0", "0005-seed12-r1"}));
  const SweepSpec b = parse("");
  EXPECT_EQ(ids(expand_runs(b, 77)), (std::vector<std::string>{"0000-seed77"}));  // the base's seed
  EXPECT_NE(error_of("  seeds: [1, 2, 1]\n").find(":3:17: sweep.seeds[2]: seed 1 is given twice"),
            std::string::npos)
      << error_of("  seeds: [1, 2, 1]\n");
  EXPECT_NE(error_of("  seeds: [1, -2]\n").find("sweep.seeds[1]: a seed is an integer"), std::string::npos);
}

TEST_F(Dir, UnknownKeysLabelsAndOverlapsAreErrorsAtTheirLine) {
  EXPECT_EQ(error_of("  parametres: []\n").rfind(sweep_file() + ":3:3: sweep.parametres: unknown key", 0),
            0u);
  EXPECT_EQ(error_of("  parameters:\n    - {key: a.b, values: [1], lable: x}\n")
                .rfind(sweep_file() + ":4:31: sweep.parameters[0].lable: unknown key", 0),
            0u)
      << error_of("  parameters:\n    - {key: a.b, values: [1], lable: x}\n");
  EXPECT_NE(error_of("  parameters:\n    - {key: a.x, values: [1]}\n    - {key: b.x, values: [2]}\n")
                .find("label 'x' is used twice"),
            std::string::npos);
  EXPECT_NE(error_of("  parameters:\n    - {key: a.b, label: seed, values: [1]}\n").find("names a column"),
            std::string::npos);
  EXPECT_NE(error_of("  parameters:\n    - {key: seed, values: [1]}\n").find("sweep.seeds"),
            std::string::npos);
  EXPECT_NE(
      error_of("  set:\n    walls[0]: {name: x}\n  parameters:\n    - {key: 'walls[0].name', values: [a]}\n")
          .find("overlaps walls[0]"),
      std::string::npos);
  EXPECT_NE(error_of("  parameters:\n    - {key: 'a..b', values: [1]}\n")
                .find(":4:13: sweep.parameters[0].key: 'a..b'"),
            std::string::npos)
      << error_of("  parameters:\n    - {key: 'a..b', values: [1]}\n");
  EXPECT_NE(error_of("  parameters:\n    - {key: a.b, values: []}\n").find("non-empty list"),
            std::string::npos);
  // No sweep: key at all, or a missing base.
  try {
    (void)parse_sweep("name: x\n", sweep_file(), dir_.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("top-level key sweep:"), std::string::npos);
  }
  try {
    (void)parse_sweep("sweep:\n  base: nope.yaml\n", sweep_file(), dir_.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(sweep_file() + ":2:9: sweep.base: no scenario file", 0), 0u)
        << e.what();
  }
}

TEST_F(Dir, GridsBeyondTheRunLimitAreRefused) {
  const SweepSpec s = parse(
      "  parameters:\n"
      "    - {key: a.b, range: {start: 1, stop: 1000, step: 1}}\n"
      "    - {key: a.c, range: {start: 1, stop: 1000, step: 1}}\n");
  EXPECT_THROW((void)expand_runs(s, 1), InputError);
}

TEST_F(Dir, ChecksUseTheSweepsLabelsAndNumericValues) {
  EXPECT_NE(error_of("  parameters:\n    - {key: a.b, label: k, values: [1, 2]}\n"
                     "  checks:\n    - {metric: m, scales_as: {kk: 1}, tol: 0.1}\n")
                .find("sweep.checks[0].scales_as.kk: not a parameter label"),
            std::string::npos);
  EXPECT_NE(error_of("  parameters:\n    - {key: a.b, label: k, values: [1, x]}\n"
                     "  checks:\n    - {metric: m, increases_with: k}\n")
                .find("is not a number"),
            std::string::npos);
  EXPECT_NE(error_of("  parameters:\n    - {key: a.b, label: k, values: [1, 2]}\n"
                     "  checks:\n    - {metric: m, scales_as: {k: 1}}\n")
                .find(":6:7: sweep.checks[0]: missing required key 'tol'"),
            std::string::npos);
  EXPECT_NE(error_of("  parameters:\n    - {key: a.b, label: k, values: [1, 2]}\n"
                     "  checks:\n    - {metric: m, scales_as: {k: 1}, increases_with: k, tol: 1}\n")
                .find("exactly one of"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------------
// Every run through the scenario loader

TEST_F(Dir, EachRunsScenarioHoldsItsValuesSeedAndExtraExpectations) {
  const SweepSpec s = parse(
      "  parameters:\n"
      "    - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, 28.8]}\n"
      "  seeds: [3, 4]\n"
      "  set:\n"
      "    duration_s: 12\n"
      "    expect[metric=contact_force_error].window_s: [10, 12]\n"
      "  expect:\n"
      "    - {name: steady, metric: contact_force, window_s: [10, 12], min: 0.1}\n");
  const Expansion ex = expand_sweep(s);
  ASSERT_EQ(ex.runs.size(), 4u);
  const auto kpv = *hil::control::find_param("vm.x.stiffness");
  for (const auto& r : ex.runs) {
    const Scenario sc = parse_scenario(r.scenario_text, "run", dir_.string());
    EXPECT_DOUBLE_EQ(sc.params.get(kpv), r.index < 2 ? 7.2 : 28.8) << r.id;
    EXPECT_EQ(sc.world.seed, r.seed);
    EXPECT_EQ(sc.world.duration_us, 12000000);
    ASSERT_EQ(sc.expect.size(), 2u);
    EXPECT_EQ(sc.expect[0].t0_us, 10000000);
    EXPECT_EQ(sc.expect[1].name, "steady");
  }
  // The fingerprint is a function of the runs: the same again, another with one value changed.
  EXPECT_EQ(expand_sweep(s).fingerprint, ex.fingerprint);
  const SweepSpec t = parse(
      "  parameters:\n"
      "    - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, 28.9]}\n"
      "  seeds: [3, 4]\n"
      "  set:\n"
      "    duration_s: 12\n"
      "    expect[metric=contact_force_error].window_s: [10, 12]\n"
      "  expect:\n"
      "    - {name: steady, metric: contact_force, window_s: [10, 12], min: 0.1}\n");
  EXPECT_NE(expand_sweep(t).fingerprint, ex.fingerprint);
}

TEST_F(Dir, AnInvalidValueNamesTheSweepKeyAndTheBaseKey) {
  // values[1] = -1 at line 4, column 66 of the sweep file; the stiffness is at line 9, column 23 of the base.
  const std::string e = error_of(
      "  parameters:\n    - {key: controller.vm.x.stiffness, label: kpv, values: [7.2, -1]}\n", true);
  EXPECT_EQ(e.rfind(sweep_file() +
                        ":4:66: sweep.parameters[0].values[1]: controller.vm.x.stiffness = -1 makes run "
                        "0001-kpv-1-seed1 invalid: " +
                        base_file() + ":9:23: controller.vm.x.stiffness: must be",
                    0),
            0u)
      << e;
  // A key the base does not have: named, with the nearest key the base has.
  const std::string t =
      error_of("  parameters:\n    - {key: controller.vm.x.stifness, values: [7.2]}\n", true);
  EXPECT_NE(t.find(base_file() + ":9:11 (controller.vm.x; the base has no controller.vm.x.stifness): "
                                 "controller.vm.x.stifness: unknown controller parameter"),
            std::string::npos)
      << t;
  // An entry the base lacks: the structural error names the base's list.
  const std::string w = error_of("  parameters:\n    - {key: 'walls[2].name', values: [a]}\n", true);
  EXPECT_NE(w.find(sweep_file() + ":4:7: sweep.parameters[0].key: walls[2]: walls has 1 entry"),
            std::string::npos)
      << w;
  EXPECT_NE(w.find(base_file() + ":4:3: walls"), std::string::npos) << w;
  // A set value that moves a scripted time outside the run: the base's key is named.
  const std::string d = error_of("  set:\n    duration_s: 1\n", true);
  EXPECT_NE(d.find(sweep_file() + ":4:5: sweep.set.duration_s"), std::string::npos) << d;
  EXPECT_NE(d.find(base_file() + ":15:10: ground_station[1].t_s: at 2"), std::string::npos) << d;
  // An extra expectation that the loader refuses: the sweep's own entry is named.
  const std::string x = error_of("  expect:\n    - {metric: contact_force, max: 1, tol: 2}\n", true);
  EXPECT_NE(x.find(sweep_file() + ":4:7: sweep.expect[0]"), std::string::npos) << x;
  EXPECT_NE(x.find("expect[1].tol: 'tol' belongs with 'near'"), std::string::npos) << x;
}

// ---------------------------------------------------------------------------------------------------
// Shards

TEST_F(Dir, ShardsPartitionTheRunsExactly) {
  const SweepSpec s = parse("  parameters:\n    - {key: a.b, values: [1, 2, 3]}\n  seeds: [1, 2, 3, 4]\n");
  const auto runs = expand_runs(s, 1);
  ASSERT_EQ(runs.size(), 12u);
  for (const std::size_t n : {1u, 2u, 3u, 4u, 5u, 7u, 11u, 12u, 13u, 50u}) {
    std::map<std::size_t, int> seen;
    std::size_t biggest = 0, smallest = runs.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Shard sh = parse_shard(std::to_string(k) + "/" + std::to_string(n));
      std::size_t here = 0;
      for (const auto& r : runs)
        if (sh.contains(r.index)) {
          ++seen[r.index];
          ++here;
        }
      biggest = std::max(biggest, here);
      smallest = std::min(smallest, here);
    }
    EXPECT_EQ(seen.size(), runs.size()) << "N = " << n;  // the union is the whole sweep
    for (const auto& [i, count] : seen) EXPECT_EQ(count, 1) << "run " << i << ", N = " << n;  // none twice
    EXPECT_LE(biggest - smallest, 1u) << "N = " << n;  // balanced; N > runs leaves shards empty
  }
}

TEST(Shard, ParsesKOfNAndRefusesTheRest) {
  const Shard s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 5u);
  EXPECT_TRUE(s.contains(7));
  EXPECT_FALSE(s.contains(8));
  for (const char* bad : {"5/5", "-1/3", "1/0", "a/b", "2", "1/", "/3", "1/3/4", "0x1/3", " 1/3"})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
}

TEST(Shard, FromTheEnvironmentOfBatchSystems) {
  auto from = [](std::map<std::string, std::string> env) {
    return shard_from_environment([env](const char* n) -> const char* {
      const auto it = env.find(n);
      return it == env.end() ? nullptr : it->second.c_str();
    });
  };
  // Slurm: --array=5-8 gives ids 5..8, min 5, count 4.
  Shard s = from({{"SLURM_ARRAY_TASK_ID", "7"},
                  {"SLURM_ARRAY_TASK_MIN", "5"},
                  {"SLURM_ARRAY_TASK_MAX", "8"},
                  {"SLURM_ARRAY_TASK_COUNT", "4"}});
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 4u);
  EXPECT_THROW(
      from({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "4"}, {"SLURM_ARRAY_TASK_STEP", "2"}}),
      std::invalid_argument);
  EXPECT_THROW(from({{"SLURM_ARRAY_TASK_ID", "2"},
                     {"SLURM_ARRAY_TASK_MIN", "0"},
                     {"SLURM_ARRAY_TASK_MAX", "9"},
                     {"SLURM_ARRAY_TASK_COUNT", "4"}}),
               std::invalid_argument);  // --array=0,3,6,9
  // Kubernetes Indexed Job: the index, and the count by hand.
  s = from({{"JOB_COMPLETION_INDEX", "3"}, {"HIL_SHARD_COUNT", "8"}});
  EXPECT_EQ(s.index, 3u);
  EXPECT_EQ(s.count, 8u);
  EXPECT_THROW(from({{"JOB_COMPLETION_INDEX", "3"}}), std::invalid_argument);
  // GitLab parallel: 1-based.
  s = from({{"CI_NODE_INDEX", "1"}, {"CI_NODE_TOTAL", "3"}});
  EXPECT_EQ(s.index, 0u);
  EXPECT_EQ(s.count, 3u);
  EXPECT_THROW(from({{"CI_NODE_INDEX", "0"}, {"CI_NODE_TOTAL", "3"}}), std::invalid_argument);
  EXPECT_THROW(from({{"CI_NODE_INDEX", "4"}, {"CI_NODE_TOTAL", "3"}}), std::invalid_argument);
  // The project's own variables come first.
  s = from(
      {{"HIL_SHARD_INDEX", "1"}, {"HIL_SHARD_COUNT", "2"}, {"CI_NODE_INDEX", "3"}, {"CI_NODE_TOTAL", "3"}});
  EXPECT_EQ(s.index, 1u);
  EXPECT_EQ(s.count, 2u);
  EXPECT_THROW(from({}), std::invalid_argument);
  EXPECT_THROW(from({{"HIL_SHARD_INDEX", "x"}, {"HIL_SHARD_COUNT", "2"}}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------------
// Sweep checks

std::vector<CheckRun> check_runs(const std::vector<double>& p, const std::vector<std::optional<double>>& v) {
  std::vector<CheckRun> r;
  for (std::size_t i = 0; i < p.size(); ++i) {
    CheckRun c;
    c.id = std::string("r").append(std::to_string(i));
    c.params["k"] = p[i];
    c.value = v[i];
    c.note = "no data";
    r.push_back(c);
  }
  return r;
}

CheckSpec check_of(const std::string& yaml) {
  return parse_checks(YAML::Load(yaml), "c.yaml", "checks", {"k"}).at(0);
}

TEST(Checks, ScalesAsJudgesRatiosAgainstTheClosedForm) {
  const CheckSpec inverse = check_of("[{metric: f, scales_as: {k: -1}, tol: 0.05}]");
  // f = 2/k exactly, then one run 20% off the closed form.
  CheckResult r = evaluate_check(inverse, check_runs({0.5, 1, 2}, {4.0, 2.0, 1.0}));
  EXPECT_TRUE(r.pass) << r.detail;
  EXPECT_NEAR(*r.value, 0.0, 1e-15);
  r = evaluate_check(inverse, check_runs({0.5, 1, 2}, {4.0, 2.0, 1.2}));
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(*r.value, 0.2, 1e-12);
  EXPECT_NE(r.detail.find("run r2"), std::string::npos) << r.detail;
  // Within tolerance: 4% off.
  EXPECT_TRUE(evaluate_check(inverse, check_runs({0.5, 1, 2}, {4.0, 2.08, 1.0})).pass);
  // {} = the same in every run; a square root law.
  const CheckSpec same = check_of("[{metric: f, scales_as: {}, tol: 0.01}]");
  EXPECT_TRUE(evaluate_check(same, check_runs({1, 2, 3}, {5.0, 5.02, 4.99})).pass);
  EXPECT_FALSE(evaluate_check(same, check_runs({1, 2, 3}, {5.0, 5.2, 4.99})).pass);
  const CheckSpec root = check_of("[{metric: f, scales_as: {k: 0.5}, tol: 1e-9}]");
  EXPECT_TRUE(evaluate_check(root, check_runs({1, 4, 9}, {3.0, 6.0, 9.0})).pass);
  // A run without a value fails the check and says which.
  r = evaluate_check(inverse, check_runs({0.5, 1, 2}, {4.0, std::nullopt, 1.0}));
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.detail.find("run r1 has no value"), std::string::npos) << r.detail;
  EXPECT_FALSE(evaluate_check(inverse, check_runs({1}, {1.0})).pass);  // one run: nothing to relate
}

TEST(Checks, MonotonicOverTheMeanOfEachValue) {
  const CheckSpec up = check_of("[{metric: t, increases_with: k, min_step: 0.05}]");
  EXPECT_TRUE(evaluate_check(up, check_runs({0.16, 1.6, 16}, {13.44, 13.54, 14.54})).pass);
  CheckResult r = evaluate_check(up, check_runs({0.16, 1.6, 16}, {13.44, 13.47, 14.54}));
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(*r.value, 0.03, 1e-9);
  // Two seeds per value: the means (1, 2, 3) rise although single runs overlap.
  EXPECT_TRUE(evaluate_check(check_of("[{metric: t, increases_with: k}]"),
                             check_runs({1, 1, 2, 2, 3, 3}, {0.5, 1.5, 2.5, 1.5, 2.0, 4.0}))
                  .pass);
  EXPECT_TRUE(
      evaluate_check(check_of("[{metric: t, decreases_with: k}]"), check_runs({3, 1, 2}, {1.0, 3.0, 2.0}))
          .pass);
  EXPECT_FALSE(
      evaluate_check(check_of("[{metric: t, decreases_with: k}]"), check_runs({1, 2}, {1.0, 1.0})).pass);
}

// ---------------------------------------------------------------------------------------------------
// The merged report

RunRecord record(const std::string& sweep, const std::string& id, double value, bool pass) {
  RunRecord r;
  r.sweep = sweep;
  r.fingerprint = "fp";
  r.id = id;
  r.scenario = "unit";
  r.seed = 1;
  if (!sweep.empty()) r.params = {{"k", id.substr(6, 1)}};
  r.has_result = true;
  r.pass = pass;
  r.end = "completed";
  r.hil_run_exit = pass ? 0 : 1;
  r.checks = {{"run completed", std::nullopt, true, "completed"}};
  r.expectations = {{"force, N", value, pass, "mean \"force\" = " + std::to_string(value)}};
  r.metrics = {{"contact_force", value, true, "mean"}};
  r.folder = "/nowhere/" + id;
  r.wall_s = value;  // differs from run to run: must appear in timing.csv only
  return r;
}

TEST_F(Dir, TheReportIsTheSameWhateverOrderItsRunsComeIn) {
  std::vector<RunRecord> runs{record("sw", "0000-k1-seed1", 4.0, true),
                              record("sw", "0001-k2-seed1", 2.0, true),
                              record("sw", "0002-k4-seed1", 1.5, false), record("", "plain/run", 1.0, true)};
  SweepInfo info;
  info.name = "sw";
  info.fingerprint = "fp";
  info.run_ids = {"0000-k1-seed1", "0001-k2-seed1", "0002-k4-seed1"};
  info.parameters = {{"k", "a.b"}};
  info.checks = parse_checks(YAML::Load("[{metric: contact_force, scales_as: {k: -1}, tol: 0.01}]"), "x",
                             "checks", {"k"});
  std::vector<std::string> first;
  std::mt19937 rng(3);
  for (int round = 0; round < 4; ++round) {
    std::shuffle(runs.begin(), runs.end(), rng);
    for (auto& r : runs) r.wall_s += 1.0;
    const Collection c = assemble(runs, {info, info});  // the same sweep.json from two shards
    SummaryOptions so;
    so.out_dir = (dir_ / ("r" + std::to_string(round))).string();
    so.plots = false;
    const Summary s = write_summary(c, so);
    EXPECT_EQ(s.failed_runs, 1u);
    EXPECT_EQ(s.failed_checks, 1u);  // 1.5 N where the closed form says 1 N
    std::vector<std::string> files;
    for (const char* f : {"runs.csv", "junit.xml", "checks.csv"}) {
      std::ifstream in(so.out_dir + "/" + f);
      files.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    if (round == 0) {
      first = files;
      EXPECT_EQ(files[0].substr(0, files[0].find('\n')),
                "run_id,sweep,scenario,seed,k,pass,end,failed,metric:contact_force,\"expect:force, N\"");
      EXPECT_NE(files[0].find("\nplain/run,,unit,1,"), std::string::npos) << files[0];
      EXPECT_NE(files[0].find("\n0002-k4-seed1,sw,unit,1,4,false,completed,\"force, N\",1.5,1.5\n"),
                std::string::npos)
          << files[0];
      EXPECT_NE(files[1].find("<testsuite name=\"sw/0001-k2-seed1\" tests=\"2\" failures=\"0\""),
                std::string::npos);
      EXPECT_NE(files[1].find("<testsuite name=\"sw (sweep)\" tests=\"2\" failures=\"1\""), std::string::npos)
          << files[1];
      EXPECT_NE(files[1].find("&quot;force&quot;"), std::string::npos);
      EXPECT_EQ(files[1].find("/nowhere"), std::string::npos);
    } else {
      EXPECT_EQ(files, first) << "round " << round;
    }
  }
  // The same run twice, or a run of another version of its sweep, is refused.
  EXPECT_THROW((void)assemble({runs[0], runs[0]}, {}), InputError);
  SweepInfo other = info;
  other.fingerprint = "other";
  EXPECT_THROW((void)assemble(runs, {info, other}), InputError);
  EXPECT_THROW((void)assemble(runs, {other}), InputError);
}

TEST_F(Dir, MissingRunsFailTheReportUnlessItIsOneShards) {
  std::vector<RunRecord> runs{record("sw", "0000-k1-seed1", 4.0, true)};
  SweepInfo info;
  info.name = "sw";
  info.fingerprint = "fp";
  info.run_ids = {"0000-k1-seed1", "0001-k2-seed1"};
  info.checks =
      parse_checks(YAML::Load("[{metric: contact_force, scales_as: {}, tol: 0.01}]"), "x", "checks", {"k"});
  const Collection c = assemble(runs, {info});
  SummaryOptions so;
  so.out_dir = (dir_ / "full").string();
  so.plots = false;
  Summary s = write_summary(c, so);
  EXPECT_FALSE(s.pass());
  ASSERT_EQ(s.sweeps.size(), 1u);
  EXPECT_EQ(s.sweeps[0].missing, (std::vector<std::string>{"0001-k2-seed1"}));
  EXPECT_FALSE(s.sweeps[0].judged);
  so.out_dir = (dir_ / "shard").string();
  so.partial = true;
  s = write_summary(c, so);
  EXPECT_TRUE(s.pass());
  std::ifstream in(so.out_dir + "/junit.xml");
  const std::string x((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(x.find("<skipped message=\"1 of 2 runs present; missing: 0001-k2-seed1\"/>"), std::string::npos)
      << x;
}

}  // namespace
