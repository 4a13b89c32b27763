#include "vehicle/gcs.hpp"

#include <signal.h>
#include <spdlog/spdlog.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <variant>

#include "hil/bus/transport.hpp"
#include "hil/control/node_check.hpp"
#include "hil/dronecan/catalog.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/plant/world_file.hpp"
#include "hil/plant_app/ground_station.hpp"
#include "scenario.hpp"

namespace hil::harness {
namespace {

namespace dc = hil::dronecan;
using Kind = GcsCommand::Kind;

std::atomic<int> g_stop{0};
extern "C" void on_stop(int sig) {
  g_stop.store(sig);
}

int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

float number(std::span<const std::string> w, std::size_t i, const std::string& cmd) {
  if (i >= w.size()) throw std::invalid_argument(cmd + ": missing a number");
  try {
    std::size_t used = 0;
    const float v = std::stof(w[i], &used);
    if (used != w[i].size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument(cmd + ": '" + w[i] + "' is not a number");
  }
}

const char* mode_text(dc::InteractionMode m) {
  return dc::to_string(m);
}

}  // namespace

std::vector<GcsCommand> parse_gcs_commands(std::span<const std::string> w) {
  std::vector<GcsCommand> out;
  std::size_t i = 0;
  while (i < w.size()) {
    const std::string name = w[i++];
    GcsCommand c;
    auto vec3 = [&] {
      for (int k = 0; k < 3; ++k) c.v[static_cast<std::size_t>(k)] = number(w, i++, name);
    };
    if (name == "arm") {
      c.kind = Kind::kArm;
    } else if (name == "disarm") {
      c.kind = Kind::kDisarm;
    } else if (name == "hover") {
      c.kind = Kind::kHover;
      vec3();
      if (i < w.size() && w[i] == "--yaw") {
        c.yaw = number(w, i + 1, "hover --yaw");
        i += 2;
      }
    } else if (name == "hold") {
      c.kind = Kind::kHold;
    } else if (name == "force") {
      c.kind = Kind::kForce;
      vec3();
    } else if (name == "ramp") {
      c.kind = Kind::kRamp;
      vec3();
      if (i >= w.size() || w[i] != "--over") throw std::invalid_argument("ramp: needs --over SECONDS");
      c.over_s = number(w, i + 1, "ramp --over");
      if (c.over_s <= 0) throw std::invalid_argument("ramp --over: must be > 0 s");
      i += 2;
    } else if (name == "limit") {
      c.kind = Kind::kLimit;
      c.limit_N = number(w, i++, name);
      if (c.limit_N < 0) throw std::invalid_argument("limit: must be >= 0 N (0 = none)");
    } else if (name == "land") {
      c.kind = Kind::kLand;
    } else if (name == "watch") {
      c.kind = Kind::kWatch;
    } else if (name == "wait") {
      c.kind = Kind::kWait;
      c.over_s = number(w, i++, name);
      if (c.over_s < 0) throw std::invalid_argument("wait: must be >= 0 s");
    } else {
      throw std::invalid_argument("unknown command '" + name +
                                  "' (arm, disarm, hover, hold, force, ramp, limit, land, watch, wait)");
    }
    out.push_back(c);
    if (i < w.size()) {
      if (w[i] != "then")
        throw std::invalid_argument(name + ": unexpected '" + w[i] + "' (commands are joined by 'then')");
      if (++i == w.size()) throw std::invalid_argument("'then' needs a command after it");
    }
  }
  return out;
}

const dc::InteractionCommand& GcsContent::bump() {
  cmd_.sequence = next_seq_++;
  any_ = true;
  return cmd_;
}

const dc::InteractionCommand& GcsContent::apply(const GcsCommand& c,
                                                const std::optional<std::array<float, 3>>& p) {
  switch (c.kind) {
    case Kind::kArm:
      cmd_.action = dc::InteractionCommand::Action::kArm;
      if (cmd_.mode == dc::InteractionMode::kIdle) {
        cmd_.mode = dc::InteractionMode::kHold;
        if (p) cmd_.p_ref_W = *p;
      }
      break;
    case Kind::kDisarm:
      cmd_.action = dc::InteractionCommand::Action::kDisarm;
      cmd_.mode = dc::InteractionMode::kIdle;
      break;
    case Kind::kHover:
      cmd_.mode = dc::InteractionMode::kHold;
      cmd_.p_ref_W = c.v;
      if (c.yaw) cmd_.yaw_ref = *c.yaw;
      break;
    case Kind::kHold:
      cmd_.mode = dc::InteractionMode::kHold;
      if (p) cmd_.p_ref_W = *p;
      break;
    case Kind::kForce:
      cmd_.mode = dc::InteractionMode::kInteraction;
      cmd_.f_v_W = c.v;
      break;
    case Kind::kLimit: cmd_.contact_force_limit = c.limit_N; break;
    case Kind::kLand: cmd_.mode = dc::InteractionMode::kLand; break;
    case Kind::kRamp:
    case Kind::kWait:
    case Kind::kWatch: return cmd_;
  }
  return bump();
}

const dc::InteractionCommand& GcsContent::set_force(const std::array<float, 3>& f) {
  cmd_.mode = dc::InteractionMode::kInteraction;
  cmd_.f_v_W = f;
  return bump();
}

namespace {

// The world whose ground_station list --script plays: a world file, or a scenario file.
plant::World load_script_world(const std::string& path, const std::string& dir) {
  try {
    plant::WorldFileOptions wo;
    wo.base_dir = dir;
    return plant::load_world_file(path, wo);
  } catch (const std::exception& world_error) {
    try {
      ScenarioOverrides ov;
      if (!dir.empty()) ov.base_dir = dir;
      return load_scenario(path, ov).world;
    } catch (const std::exception& scenario_error) {
      throw std::runtime_error(std::string("--script: not a world file (") + world_error.what() +
                               ") nor a scenario file (" + scenario_error.what() + ")");
    }
  }
}

class Station {
 public:
  Station(const GcsOptions& o, std::unique_ptr<bus::Transport> bus)
      : o_(o),
        bus_(std::move(bus)),
        tr_(o.fd ? dc::Transport::kFd : dc::Transport::kClassic),
        rx_({.local_node_id = o.node_id, .transport = tr_, .ids = {}}),
        cmd_pub_(o.node_id, dc::dtid_of<dc::InteractionCommand>(ids_), dc::kPriorityMedium, tr_),
        status_pub_(o.node_id, dc::NodeStatus::kDefaultDtid, dc::kPriorityLow, tr_),
        info_(o.node_id, tr_, make_info()),
        tty_(isatty(STDOUT_FILENO) != 0) {}

  int run();

 private:
  static dc::GetNodeInfoResponse make_info() {
    dc::GetNodeInfoResponse r;
    r.software_version.major = 0;
    r.software_version.minor = 1;
    r.set_name("org.hil.gcs");
    return r;
  }
  int64_t now() const { return o_.bus_clock ? bus_t_us_ : monotonic_us() - t0_; }
  void send(std::span<const bus::CanFrame> frames) {
    for (const bus::CanFrame& f : frames)
      if (bus_->send(f) != bus::Status::kOk) ++tx_failed_;
  }
  void send_command(const dc::InteractionCommand& c, bool is_new) {
    std::array<bus::CanFrame, dc::Publisher<dc::InteractionCommand>::kMaxFrames> fr{};
    const dc::EncodeResult r = cmd_pub_.publish(c, fr);
    if (r.ok()) send(std::span<const bus::CanFrame>(fr.data(), r.frames));
    (is_new ? new_sent_ : repeats_sent_)++;
    shown_ = c;
    shown_any_ = true;
  }
  void send_status() {
    std::array<bus::CanFrame, 1> fr{};
    dc::NodeStatus s;
    s.uptime_sec = static_cast<uint32_t>(std::max<int64_t>(0, now()) / 1'000'000);
    const dc::EncodeResult r = status_pub_.publish(s, fr);
    if (r.ok()) send(std::span<const bus::CanFrame>(fr.data(), r.frames));
  }
  void on_frame(const bus::CanFrame& f);
  void draw(bool force_line);
  // Station::run's parts: the start, the NodeStatus and a restarted controller at time t, the
  // script's commands (false: the script has ended), the command list's (false: still waiting for
  // the controller's first State), one command of the list (false: it is not done yet).
  void start();
  void keep_up(int64_t t);
  bool play_script(int64_t t);
  bool play_commands(int64_t t);
  bool play_command(const GcsCommand& c, int64_t t, bool& sent_new);
  std::optional<std::array<float, 3>> vehicle_p() const {
    if (!have_state_) return std::nullopt;
    return state_.p_v_W;
  }

  GcsOptions o_;
  // Where run() is in its commands.
  int64_t repeat_us_ = 0, next_status_ = 1'000'000, next_repeat_ = 0, cmd_started_ = 0;
  std::size_t next_cmd_ = 0;
  std::array<float, 3> ramp_from_{};
  bool waiting_state_ = false;
  int64_t wait_state_until_ = 0;
  std::unique_ptr<bus::Transport> bus_;
  dc::Transport tr_;
  dc::DataTypeIds ids_{};
  dc::Receiver rx_;
  dc::Publisher<dc::InteractionCommand> cmd_pub_;
  dc::Publisher<dc::NodeStatus> status_pub_;
  dc::GetNodeInfoServer info_;
  bool tty_;
  int64_t t0_ = monotonic_us();
  int64_t bus_t_us_ = 0;
  bool have_bus_t_ = false;
  bool have_state_ = false;
  dc::InteractionState state_{};
  int64_t state_rx_us_ = 0;
  uint64_t states_ = 0;
  bool have_ctl_status_ = false;
  dc::NodeStatus ctl_status_{};
  bool ctl_restarted_ = false;
  uint64_t new_sent_ = 0, repeats_sent_ = 0, tx_failed_ = 0, id_conflicts_ = 0;
  int64_t last_line_us_ = -10'000'000;
  dc::InteractionMode last_mode_ = dc::InteractionMode::kIdle;
  bool last_armed_ = false;
  dc::InteractionState::FailsafeReason last_reason_ = dc::InteractionState::FailsafeReason::kNone;
  bool printed_any_ = false;
  GcsContent content_{1};
  dc::InteractionCommand shown_{};  // the command last sent (what the view shows)
  bool shown_any_ = false;
  std::unique_ptr<plant_app::GroundStationScript> script_;
  int64_t script_dt_us_ = 1000;
  int64_t script_next_us_ = 0;
  int64_t script_end_us_ = 0;
};

void Station::on_frame(const bus::CanFrame& f) {
  const dc::Receiver::Event& ev = rx_.on_frame(f, monotonic_us());
  if (!ev.has_message()) return;
  const uint8_t src = ev.transfer.can_id.source_node_id;
  if (const auto* imu = std::get_if<dc::ImuSample>(&ev.message)) {
    if (imu->timestamp_us > bus_t_us_ || !have_bus_t_) bus_t_us_ = imu->timestamp_us;
    have_bus_t_ = true;
  } else if (const auto* st = std::get_if<dc::InteractionState>(&ev.message)) {
    if (src != o_.controller) return;
    state_ = *st;
    have_state_ = true;
    state_rx_us_ = monotonic_us();
    ++states_;
  } else if (const auto* ns = std::get_if<dc::NodeStatus>(&ev.message)) {
    if (src == o_.node_id) ++id_conflicts_;
    if (src != o_.controller) return;
    if (have_ctl_status_ && ns->uptime_sec + 1 < ctl_status_.uptime_sec) ctl_restarted_ = true;
    ctl_status_ = *ns;
    have_ctl_status_ = true;
  } else if (std::holds_alternative<dc::GetNodeInfoRequest>(ev.message)) {
    std::array<bus::CanFrame, dc::GetNodeInfoServer::kMaxFrames> fr{};
    dc::NodeStatus cur;
    cur.uptime_sec = static_cast<uint32_t>(std::max<int64_t>(0, now()) / 1'000'000);
    const dc::EncodeResult r = info_.respond(ev, cur, fr);
    if (r.ok() && r.frames > 0) send(std::span<const bus::CanFrame>(fr.data(), r.frames));
  }
}

void Station::draw(bool force_line) {
  const int64_t wall = monotonic_us();
  const dc::InteractionCommand& c = shown_;
  const bool changed = have_state_ && (state_.mode != last_mode_ || state_.armed != last_armed_ ||
                                       state_.failsafe_reason != last_reason_ || !printed_any_);
  char buf[2048];
  if (tty_) {
    if (!force_line && wall - last_line_us_ < 100'000) return;
    last_line_us_ = wall;
    int n = std::snprintf(buf, sizeof buf,
                          "\x1b[H\x1b[2J"
                          "hil gcs   bus %s   node %d -> controller %d   t = %.3f s (%s clock)\n\n",
                          o_.bus.c_str(), o_.node_id, o_.controller, static_cast<double>(now()) * 1e-6,
                          o_.bus_clock ? "bus" : "wall");
    if (have_ctl_status_)
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                         "controller   NodeStatus health %s, mode %s, uptime %u s%s\n",
                         std::string(control::health_name(ctl_status_.health)).c_str(),
                         std::string(control::node_mode_name(ctl_status_.mode)).c_str(),
                         ctl_status_.uptime_sec, ctl_restarted_ ? "   RESTARTED: disarm sent" : "");
    else
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                         "controller   no NodeStatus heard yet\n");
    if (have_state_)
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                         "state        %-11s %s   failsafe %s (action %s)   age %.2f s\n"
                         "p_v   [m]    %+8.3f %+8.3f %+8.3f\n"
                         "v_v   [m/s]  %+8.3f %+8.3f %+8.3f\n"
                         "f_ext [N]    %+8.3f %+8.3f %+8.3f\n",
                         mode_text(state_.mode), state_.armed ? "ARMED   " : "disarmed",
                         dc::to_string(state_.failsafe_reason), dc::to_string(state_.failsafe_action),
                         static_cast<double>(wall - state_rx_us_) * 1e-6, state_.p_v_W[0], state_.p_v_W[1],
                         state_.p_v_W[2], state_.v_v_W[0], state_.v_v_W[1], state_.v_v_W[2],
                         state_.f_ext_W[0], state_.f_ext_W[1], state_.f_ext_W[2]);
    else
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                         "state        no hil.interaction.State yet\n");
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                       "\ncommand      %s   seq %d   action %s   mode %s   limit %.2f N\n"
                       "             f_v %+.2f %+.2f %+.2f N   p_ref %+.3f %+.3f %+.3f m   yaw %+.2f rad\n"
                       "sent         %llu new, %llu repeats%s\n\nCtrl-C to quit (the last command stays "
                       "with the controller; the heartbeat stops)\n",
                       shown_any_ ? "" : "(none yet)", c.sequence, dc::to_string(c.action), mode_text(c.mode),
                       c.contact_force_limit, c.f_v_W[0], c.f_v_W[1], c.f_v_W[2], c.p_ref_W[0], c.p_ref_W[1],
                       c.p_ref_W[2], c.yaw_ref, static_cast<unsigned long long>(new_sent_),
                       static_cast<unsigned long long>(repeats_sent_),
                       id_conflicts_ ? "   WARNING: another node uses this node ID" : "");
    std::fwrite(buf, 1, static_cast<std::size_t>(std::min<int>(n, sizeof buf - 1)), stdout);
    std::fflush(stdout);
  } else {
    if (!changed && !force_line && wall - last_line_us_ < 1'000'000) return;
    if (!have_state_ && !force_line) return;
    last_line_us_ = wall;
    if (have_state_)
      std::printf(
          "t=%.3f state %s %s failsafe %s/%s p_v %.3f %.3f %.3f v_v %.3f %.3f %.3f f_ext %.2f %.2f %.2f | "
          "cmd "
          "seq %d %s %s\n",
          static_cast<double>(now()) * 1e-6, mode_text(state_.mode), state_.armed ? "armed" : "disarmed",
          dc::to_string(state_.failsafe_reason), dc::to_string(state_.failsafe_action), state_.p_v_W[0],
          state_.p_v_W[1], state_.p_v_W[2], state_.v_v_W[0], state_.v_v_W[1], state_.v_v_W[2],
          state_.f_ext_W[0], state_.f_ext_W[1], state_.f_ext_W[2], c.sequence, dc::to_string(c.action),
          mode_text(c.mode));
    std::fflush(stdout);
    printed_any_ = true;
  }
  if (have_state_) {
    last_mode_ = state_.mode;
    last_armed_ = state_.armed;
    last_reason_ = state_.failsafe_reason;
  }
}

void Station::start() {
  repeat_us_ = o_.repeat_hz > 0 ? std::llround(1e6 / o_.repeat_hz) : 0;
  if (!o_.script.empty()) {
    const plant::World w = load_script_world(o_.script, o_.script_dir);
    script_dt_us_ = w.dt_us;
    const int64_t rep = repeat_us_ > 0 ? (repeat_us_ + w.dt_us - 1) / w.dt_us * w.dt_us : 0;
    script_ = std::make_unique<plant_app::GroundStationScript>(w, rep);
    script_end_us_ = w.duration_us;
  } else {
    std::random_device rd;
    content_ = GcsContent(static_cast<uint8_t>(rd()));
  }
  if (o_.ready_fd >= 0) {
    (void)!::write(o_.ready_fd, "ready\n", 6);
    ::close(o_.ready_fd);
  }
  send_status();  // at once, like every node at start-up
  waiting_state_ = !o_.commands.empty();
  wait_state_until_ = monotonic_us() + 1'000'000;
}

void Station::keep_up(int64_t t) {
  if (t >= next_status_) {
    send_status();
    next_status_ = (t / 1'000'000 + 1) * 1'000'000;
  }
  if (ctl_restarted_ && content_.current().action != dc::InteractionCommand::Action::kDisarm) {
    spdlog::warn("the controller restarted (its uptime went back): sending DISARM");
    send_command(content_.apply(GcsCommand{GcsCommand::Kind::kDisarm, {}, {}, 0, 0}, vehicle_p()), true);
    next_cmd_ = o_.commands.size();
    next_repeat_ = t + repeat_us_;
  }
}

bool Station::play_script(int64_t t) {
  // Every physics step boundary up to now, in order (GroundStationScript's contract).
  while (script_next_us_ <= t) {
    for (const dc::InteractionCommand& c : script_->due(script_next_us_))
      send_command(c, !shown_any_ || c.sequence != shown_.sequence);
    script_next_us_ += script_dt_us_;
  }
  return !(script_end_us_ > 0 && t >= script_end_us_);
}

bool Station::play_command(const GcsCommand& c, int64_t t, bool& sent_new) {
  if (c.kind == GcsCommand::Kind::kWait) {
    if (cmd_started_ == 0) cmd_started_ = t == 0 ? 1 : t;
    if (static_cast<double>(t - cmd_started_) < c.over_s * 1e6) return false;
    cmd_started_ = 0;
    return true;
  }
  if (c.kind == GcsCommand::Kind::kRamp) {
    if (cmd_started_ == 0) {
      cmd_started_ = t == 0 ? 1 : t;
      ramp_from_ = content_.current().f_v_W;
    }
    const double a = std::min(1.0, static_cast<double>(t - cmd_started_) / (c.over_s * 1e6));
    if (t >= next_repeat_ || a >= 1.0) {
      std::array<float, 3> fv{};
      for (std::size_t k = 0; k < 3; ++k)
        fv[k] = static_cast<float>(ramp_from_[k] + a * (c.v[k] - ramp_from_[k]));
      send_command(content_.set_force(fv), true);
      sent_new = true;
      next_repeat_ = t + repeat_us_;
    }
    if (a < 1.0) return false;
    cmd_started_ = 0;
    return true;
  }
  const bool first = !content_.any();
  const uint8_t before = content_.current().sequence;
  const dc::InteractionCommand& now_cmd = content_.apply(c, vehicle_p());
  if (content_.any() && (first || now_cmd.sequence != before)) {
    send_command(now_cmd, true);
    if (first) send_command(content_.renew(), true);  // the same content under the next number
    sent_new = true;
  }
  return true;
}

bool Station::play_commands(int64_t t) {
  if (waiting_state_ && !have_state_ && monotonic_us() < wait_state_until_) return false;
  waiting_state_ = false;
  bool sent_new = false;
  while (next_cmd_ < o_.commands.size() && play_command(o_.commands[next_cmd_], t, sent_new)) ++next_cmd_;
  if (sent_new) next_repeat_ = t + repeat_us_;
  if (content_.any() && repeat_us_ > 0 && t >= next_repeat_) {
    send_command(content_.current(), false);
    next_repeat_ = t + repeat_us_;
  }
  return true;
}

int Station::run() {
  start();
  bus::CanFrame f;
  while (g_stop.load() == 0) {
    const bus::Status s = bus_->receive(f, 20'000);
    if (s == bus::Status::kOk)
      on_frame(f);
    else if (s != bus::Status::kTimeout && s != bus::Status::kInterrupted && s != bus::Status::kErrorFrame) {
      spdlog::error("receive: {}", bus::to_string(s));
      return 1;
    }
    if (o_.bus_clock && !have_bus_t_) continue;  // no time yet
    const int64_t t = now();
    if (o_.duration_s > 0 && t >= std::llround(o_.duration_s * 1e6)) break;
    keep_up(t);
    if (script_) {
      if (!play_script(t)) break;
    } else if (!play_commands(t)) {
      continue;
    }
    draw(false);
  }
  draw(true);
  spdlog::info("{} new commands, {} repeats, {} states received{}",
               static_cast<unsigned long long>(new_sent_), static_cast<unsigned long long>(repeats_sent_),
               static_cast<unsigned long long>(states_),
               tx_failed_ ? " (some frames could not be sent)" : "");
  return 0;
}

}  // namespace

int run_gcs(const GcsOptions& o) {
  struct sigaction sa {};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::unique_ptr<bus::Transport> bus;
  try {
    bus::BusOptions bo;
    bo.fd = o.fd;
    bus = bus::open_bus(o.bus, bo);
  } catch (const std::exception& e) {
    spdlog::error("cannot open bus '{}': {}", o.bus.c_str(), e.what());
    return 2;
  }
  try {
    Station st(o, std::move(bus));
    return st.run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}

}  // namespace hil::harness
