#include "hil/cli/log.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <memory>

#include "hil/dronecan/build_info.hpp"

namespace hil::cli {
namespace {

std::atomic<Verbosity> g_verbosity{Verbosity::kNormal};

spdlog::level::level_enum level_of(Verbosity v) {
  switch (v) {
    case Verbosity::kQuiet: return spdlog::level::err;
    case Verbosity::kVerbose: return spdlog::level::debug;
    case Verbosity::kNormal: break;
  }
  return spdlog::level::info;
}

// %* of the pattern: "warning: ", "debug: ", "trace: " or nothing (info, error, critical).
class LevelTag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& m, const std::tm&, spdlog::memory_buf_t& dest) override {
    std::string_view t;
    switch (m.level) {
      case spdlog::level::warn: t = "warning: "; break;
      case spdlog::level::debug: t = "debug: "; break;
      case spdlog::level::trace: t = "trace: "; break;
      default: break;
    }
    dest.append(t.data(), t.data() + t.size());
  }
  [[nodiscard]] std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<LevelTag>();
  }
};

}  // namespace

void setup_logging(std::string_view program, std::ostream* out) {
  spdlog::sink_ptr sink;
  if (out != nullptr)
    sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(*out);
  else
    sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>(std::string(program), std::move(sink));
  auto f = std::make_unique<spdlog::pattern_formatter>();
  f->add_flag<LevelTag>('*').set_pattern("%n: %*%v");
  logger->set_formatter(std::move(f));
  logger->set_level(level_of(g_verbosity.load()));
  logger->flush_on(spdlog::level::trace);  // every line at once, in order with the other output
  spdlog::set_default_logger(std::move(logger));
}

void set_verbosity(Verbosity v) {
  g_verbosity.store(v);
  spdlog::default_logger_raw()->set_level(level_of(v));
}

Verbosity verbosity() {
  return g_verbosity.load();
}

std::string version_text(std::string_view program) {
  const dronecan::BuildInfo& b = dronecan::this_build();
  return std::string(program) + " " + std::string(b.version) + " (commit " +
         (b.has_commit ? std::string(b.commit_text) : std::string("unknown")) + ")";
}

}  // namespace hil::cli
