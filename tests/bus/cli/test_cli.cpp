// Units of hil_cli (bus/cli): the nearest-name rule, the version text (against the build facts),
// the usage-error text with "did you mean", the defaults in --help, the verbosity flags and the log
// format (the default logger writing into a string).
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "hil/cli/conventions.hpp"
#include "hil/cli/log.hpp"
#include "hil/dronecan/build_info.hpp"

namespace {

using hil::cli::nearest;

TEST(CliNearest, WithinTwoEditsOrAPrefix) {
  const std::vector<std::string> verbs{"run", "check", "sweep", "report", "bus-load", "bench", "bench1d"};
  EXPECT_EQ(nearest("rnu", verbs), "run");       // two substitutions
  EXPECT_EQ(nearest("chek", verbs), "check");    // one deletion
  EXPECT_EQ(nearest("benchh", verbs), "bench");  // one insertion, nearer than bench1d (two)
  EXPECT_EQ(nearest("bus", verbs), "bus-load");  // a prefix of three characters
  EXPECT_EQ(nearest("xyzzy", verbs), "");        // nothing near
  EXPECT_EQ(nearest("bu", {"bus-load"}), "");    // too short for a prefix, five edits away
  EXPECT_EQ(nearest("--sed", {"--seed", "--out", "--bus"}), "--seed");
}

TEST(CliVersion, NamesTheProgramTheVersionAndTheCommitOfTheBuild) {
  const hil::dronecan::BuildInfo& b = hil::dronecan::this_build();
  const std::string commit = b.has_commit ? std::string(b.commit_text) : "unknown";
  EXPECT_EQ(hil::cli::version_text("hil run"),
            "hil run " + std::string(b.version) + " (commit " + commit + ")");
  if (b.has_commit) {
    ASSERT_EQ(b.commit_text.size(), 8U);
    EXPECT_EQ(std::stoul(std::string(b.commit_text), nullptr, 16), b.commit);
  }
}

// Parses args with the conventions added; returns the exit code and the usage-error text.
struct Parsed {
  int code = -1;
  std::string text;
};
Parsed parse(CLI::App& app, std::vector<std::string> args) {
  hil::cli::add_conventions(app, "prog");
  std::vector<char*> argv{const_cast<char*>("prog")};
  for (auto& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
    return {0, ""};
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return {0, ""};
    return {2, hil::cli::parse_error_text(app, e)};
  }
}

TEST(CliUsage, AnUnknownOptionIsNamedWithTheNearestKnownOne) {
  CLI::App app{"t", "prog"};
  std::string seed, file;
  app.add_option("--seed", seed, "seed");
  app.add_option("FILE", file, "file")->required();
  // The required FILE is missing too: the mistyped option is what gets named.
  const Parsed p = parse(app, {"--sed", "3"});
  EXPECT_EQ(p.code, 2);
  EXPECT_EQ(p.text, "unknown option '--sed'; did you mean '--seed'? (see --help)");
  CLI::App app2{"t", "prog"};
  app2.add_option("--seed", seed, "seed");
  EXPECT_EQ(parse(app2, {"--verbos=1"}).text,
            "unknown option '--verbos'; did you mean '--verbose'? (see --help)");
  CLI::App app3{"t", "prog"};
  app3.add_option("--seed", seed, "seed");
  EXPECT_EQ(parse(app3, {"--zzzzzz"}).text, "unknown option '--zzzzzz' (see --help)");
}

TEST(CliUsage, OtherErrorsKeepCli11sMessage) {
  CLI::App app{"t", "prog"};
  int n = 1;
  app.add_option("--n", n, "n")->check(CLI::Range(1, 5));
  const Parsed p = parse(app, {"--n", "9"});
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.text.find("--n"), std::string::npos) << p.text;
  EXPECT_NE(p.text.find("(see --help)"), std::string::npos) << p.text;
}

TEST(CliHelp, ShowsTheDefaultsButNotEmptyOnes) {
  CLI::App app{"t", "prog"};
  int runs = 5;
  std::string pin = "auto", out;
  std::vector<std::string> extra;
  app.add_option("--runs", runs, "runs");
  app.add_option("--pin", pin, "pin");
  app.add_option("--out", out, "out");
  app.add_option("--extra", extra, "extra");
  hil::cli::add_conventions(app, "prog");
  const std::string help = app.help();
  EXPECT_NE(help.find("--runs INT=5"), std::string::npos) << help;
  EXPECT_NE(help.find("--pin TEXT=auto"), std::string::npos) << help;
  EXPECT_EQ(help.find("--out TEXT="), std::string::npos) << help;
  EXPECT_EQ(help.find("=[]"), std::string::npos) << help;
  EXPECT_NE(help.find("--version"), std::string::npos) << help;
  EXPECT_NE(help.find("-q,--quiet"), std::string::npos) << help;
  EXPECT_NE(help.find("-v,--verbose"), std::string::npos) << help;
}

// The default logger as setup_logging makes it, writing into a string instead of stderr.
class CliLog : public ::testing::Test {
 protected:
  void SetUp() override {
    hil::cli::set_verbosity(hil::cli::Verbosity::kNormal);
    hil::cli::setup_logging("prog", &out_);
  }
  void TearDown() override { hil::cli::set_verbosity(hil::cli::Verbosity::kNormal); }
  std::string lines() {
    spdlog::default_logger()->flush();
    return out_.str();
  }
  std::ostringstream out_;
};

TEST_F(CliLog, OneFormatWithTheLevelNamedForWarningsAndDebug) {
  spdlog::info("node {} up", 10);
  spdlog::error("setup failed: {}", "no bus");
  spdlog::warn("link busy");
  spdlog::debug("hidden at the normal level");
  EXPECT_EQ(lines(), "prog: node 10 up\nprog: setup failed: no bus\nprog: warning: link busy\n");
}

TEST_F(CliLog, QuietKeepsErrorsVerboseAddsDebug) {
  CLI::App app{"t", "prog"};
  ASSERT_EQ(parse(app, {"-q"}).code, 0);
  EXPECT_EQ(hil::cli::verbosity(), hil::cli::Verbosity::kQuiet);
  spdlog::info("info");
  spdlog::warn("warn");
  spdlog::error("error");
  EXPECT_EQ(lines(), "prog: error\n");
  CLI::App app2{"t", "prog"};
  ASSERT_EQ(parse(app2, {"--verbose"}).code, 0);
  EXPECT_EQ(hil::cli::verbosity(), hil::cli::Verbosity::kVerbose);
  spdlog::debug("debug {}", 1);
  EXPECT_EQ(lines(), "prog: error\nprog: debug: prog " + hil::cli::version_text("prog").substr(5) +
                         "\nprog: debug: debug 1\n");
  CLI::App app3{"t", "prog"};
  EXPECT_EQ(parse(app3, {"-q", "-v"}).code, 2);  // both: bad usage
}

TEST_F(CliLog, AVerbsOwnQuietFlagAlsoSetsTheLevel) {
  CLI::App app{"t", "prog"};
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "only the verdict line");
  ASSERT_EQ(parse(app, {"-q"}).code, 0);
  EXPECT_TRUE(quiet);
  EXPECT_EQ(hil::cli::verbosity(), hil::cli::Verbosity::kQuiet);
}

}  // namespace
