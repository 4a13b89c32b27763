#include "external.hpp"

#include <time.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "hil/control/params.hpp"
#include "hil/controller_node/services.hpp"
#include "hil/dronecan/build_info.hpp"

namespace hil::harness {
namespace {

namespace dc = hil::dronecan;

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

// How long a session START refused "in flight" is asked again (the controller's bound is 1 s of
// IMU silence after the previous run).
constexpr int64_t kInFlightWaitUs = 2'000'000;

std::string hex64(uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

std::string value_text(const dc::ParamValue& v) {
  switch (v.tag) {
    case dc::ParamValue::Tag::kEmpty: return "empty";
    case dc::ParamValue::Tag::kInteger: return std::to_string(v.integer_value);
    case dc::ParamValue::Tag::kReal: {
      char b[32];
      const auto r = std::to_chars(b, b + sizeof b, v.real_value);
      return std::string(b, r.ptr);
    }
    case dc::ParamValue::Tag::kBoolean: return v.boolean_value ? "true" : "false";
    case dc::ParamValue::Tag::kString: return std::string(v.string_view());
  }
  return "?";
}

ExternalStep prepare_external(const Scenario& sc, ControllerLink& link, ExternalReport& rep,
                              const std::function<double()>& since_start) {
  rep.node = sc.harness.controller_node;
  rep.bus = link.options().bus;
  rep.this_version = dc::version_text(dc::software_version_of(dc::this_build()));
  const std::string who = "node " + std::to_string(rep.node) + " on " + rep.bus;
  auto unanswered = [&](const std::string& what) {
    return ExternalStep{ExternalEnd::kNotAnswering,
                        who + " does not answer " + what + " (" + std::to_string(link.options().attempts) +
                            " tries of " + std::to_string(link.options().timeout_us / 1000) + " ms)"};
  };
  auto restarted = [&] {
    const ServerLiveness& l = link.liveness();
    return ExternalStep{
        ExternalEnd::kRestarted,
        "hil-controller (" + who + ") restarted during the set-up: its uptime went back from " +
            std::to_string(l.uptime_before) + " s to " + std::to_string(l.uptime_after) + " s"};
  };

  // 1. Discovery: asked at once (GetNodeInfo); without an answer, a NodeStatus within the standard's
  // offline timeout (3 s) tells a node that does not answer from no node at all.
  const double asked_s = since_start();
  const auto info = link.node_info();
  if (!info) {
    const double waited_s = since_start() - asked_s;
    if (link.liveness().seen ||
        link.wait_for_server(std::max<int64_t>(0, std::llround((3.0 - waited_s) * 1e6))))
      return unanswered("GetNodeInfo");
    return {ExternalEnd::kMissing, "no NodeStatus from " + who +
                                       " within 3 s: is hil-controller running there with --node-id " +
                                       std::to_string(rep.node) + "?"};
  }
  rep.found_s = since_start();

  // 2. Identity: program, software version, parameter table.
  rep.name = std::string(info->name_view());
  rep.version = dc::version_text(info->software_version);
  if (rep.name != "org.hil.controller")
    return {ExternalEnd::kMismatch, who + " is '" + rep.name + "', not org.hil.controller"};
  const dc::BuildInfo& mine = dc::this_build();
  if (info->software_version.major != mine.major || info->software_version.minor != mine.minor)
    return {ExternalEnd::kMismatch, who + " runs hil-controller " + rep.version + ", this hil is " +
                                        rep.this_version + ": run the same version on both sides"};
  rep.commit_differs =
      mine.has_commit &&
      (info->software_version.optional_field_flags & dc::SoftwareVersion::kFlagVcsCommit) != 0 &&
      info->software_version.vcs_commit != mine.commit;
  const auto q = link.session(dc::SessionRequest::kOpcodeQuery);
  if (!q) return unanswered("hil.control.Session");
  rep.fingerprint = q->params_fingerprint;
  if (q->params_fingerprint != control::params_fingerprint())
    return {ExternalEnd::kMismatch, who + ": its parameter table (fingerprint " +
                                        hex64(q->params_fingerprint) + ") is not the one this build knows (" +
                                        hex64(control::params_fingerprint()) + ")"};
  rep.identified_s = since_start();
  if (link.liveness().went_back) return restarted();

  // 3. A new session: everything but the parameters reset, disarmed.
  // A controller the previous run left armed counts as in flight until its IMU samples have been
  // silent for 1 s (services.hpp): a START refused for that is asked again for up to 2 s.
  auto st = link.session(dc::SessionRequest::kOpcodeStart);
  for (const int64_t until = monotonic_us() + kInFlightWaitUs;
       st && st->status == dc::SessionResponse::kStatusArmed && monotonic_us() < until;) {
    const timespec pause{0, 100'000'000};
    nanosleep(&pause, nullptr);
    st = link.session(dc::SessionRequest::kOpcodeStart);
  }
  if (!st) return unanswered("hil.control.Session START");
  if (st->status != dc::SessionResponse::kStatusOk)
    return {ExternalEnd::kRefused, who +
                                       " refused to start a session: it is armed with IMU samples arriving "
                                       "(in flight) for more than " +
                                       std::to_string(kInFlightWaitUs / 1'000'000) + " s"};
  rep.session = st->session;
  rep.session_s = since_start();

  // 4. Parameters: read every one, set those that differ, read back each one set.
  const std::size_t rtt0 = link.round_trips_us().size();
  struct Want {
    const control::ParamSpec* spec;
    dc::ParamValue want, had;
  };
  std::vector<Want> todo, done;
  for (const control::ParamSpec& s : control::param_table()) {
    const auto r = link.get(s.key);
    if (!r) return unanswered("GetSet " + std::string(s.key));
    ++rep.params_read;
    if (r->name_view() != s.key)
      return {ExternalEnd::kMismatch, who + " has no parameter " + std::string(s.key)};
    const dc::ParamValue want = controller_node::value_to_wire(s, sc.params.get(s.id));
    if (!(r->value == want)) todo.push_back({&s, want, r->value});
  }
  for (bool progress = true; !todo.empty() && progress;) {
    progress = false;
    std::vector<Want> again;
    for (Want& w : todo) {
      const auto r = link.set(w.spec->key, w.want);
      if (!r) return unanswered("GetSet " + std::string(w.spec->key) + " = " + value_text(w.want));
      if (r->value == w.want) {
        progress = true;
        rep.params_set.push_back(std::string(w.spec->key) + " " + value_text(w.had) + " -> " +
                                 value_text(w.want));
        done.push_back(w);
      } else {
        w.had = r->value;
        again.push_back(w);
      }
    }
    todo = std::move(again);
  }
  if (!todo.empty()) {
    std::string list;
    for (const Want& w : todo)
      list += (list.empty() ? "" : "; ") + std::string(w.spec->key) + " = " + value_text(w.want) +
              " (it kept " + value_text(w.had) + ")";
    return {ExternalEnd::kRefused,
            who + " refused " + std::to_string(todo.size()) + " parameter(s): " + list};
  }
  for (const Want& w : done) {
    const auto r = link.get(w.spec->key);
    if (!r) return unanswered("GetSet " + std::string(w.spec->key));
    if (!(r->value == w.want))
      return {ExternalEnd::kRefused, who + ": " + std::string(w.spec->key) + " reads back as " +
                                         value_text(r->value) + " after it was set to " + value_text(w.want)};
  }
  rep.getset_rtt_us.assign(link.round_trips_us().begin() + static_cast<std::ptrdiff_t>(rtt0),
                           link.round_trips_us().end());
  rep.params_s = since_start();
  if (link.liveness().went_back) return restarted();
  return {};
}

ExternalStep start_external(ControllerLink& link, ExternalReport& rep, int64_t clock_timeout_us,
                            const std::function<double()>& since_start) {
  const auto q = link.session(dc::SessionRequest::kOpcodeQuery);
  if (!q)
    return {ExternalEnd::kNotAnswering,
            "node " + std::to_string(rep.node) + " on " + rep.bus + " does not answer hil.control.Session"};
  rep.announced_s = since_start();
  if (link.wait_for_imu_sample(clock_timeout_us)) rep.clock_s = since_start();
  return {};
}

ExternalStep watch_external(ControllerLink& link, bool realtime) {
  link.poll();
  const ServerLiveness& l = link.liveness();
  const std::string who = "hil-controller (node " + std::to_string(link.options().server) + ")";
  if (l.went_back)
    return {ExternalEnd::kRestarted, who + " restarted: its NodeStatus uptime went back from " +
                                         std::to_string(l.uptime_before) + " s to " +
                                         std::to_string(l.uptime_after) + " s"};
  constexpr int64_t kOfflineUs = dc::NodeStatus::kOfflineTimeoutUs;
  if (realtime && l.seen && monotonic_us() - l.last_wall_us > kOfflineUs)
    return {ExternalEnd::kNotAnswering, who + " stopped answering: no NodeStatus for " +
                                            std::to_string((monotonic_us() - l.last_wall_us) / 1000) + " ms"};
  return {};
}

}  // namespace hil::harness
