#include "hil/plant_app/loop.hpp"

#include <time.h>

#include <algorithm>
#include <cstdio>

#include "hil/bus/can_link.hpp"

namespace hil::plant_app {
namespace {

using bus::CanFrame;
using bus::Status;

// Longest single blocking receive: the stop flag is re-checked at least this often.
constexpr int64_t kWaitSliceUs = 100'000;

int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool fatal(Status s) noexcept {
  return s == Status::kNetworkDown || s == Status::kBusBroken || s == Status::kIoError;
}

dronecan::Receiver::Config rx_config(const RunConfig& c) {
  dronecan::Receiver::Config r;
  r.local_node_id = 0;  // monitor mode: the plant answers services for several node IDs
  r.transport = c.fd ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
  return r;
}

NodesConfig nodes_config(const RunConfig& c) {
  NodesConfig n;
  n.ids.controller = c.controller_node;
  n.transport = c.fd ? dronecan::Transport::kFd : dronecan::Transport::kClassic;
  n.gs_repeat_period_us = c.gs_repeat_period_us;
  n.disabled = c.disabled_nodes;
  n.health = c.node_health;
  return n;
}

std::string seconds(int64_t t_us) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6f", static_cast<double>(t_us) * 1e-6);
  return buf;
}

}  // namespace

const char* to_string(ExitReason r) noexcept {
  switch (r) {
    case ExitReason::kCompleted: return "completed";
    case ExitReason::kStalled: return "stalled";
    case ExitReason::kSignal: return "signal";
    case ExitReason::kNonFinite: return "nonfinite_state";
    case ExitReason::kBusError: return "bus_error";
    case ExitReason::kTelemetryError: return "telemetry_error";
  }
  return "?";
}

PlantLoop::PlantLoop(const RunConfig& config, bus::Transport& vehicle, bus::Transport* instrument,
                     TelemetryWriter* telemetry, const volatile std::sig_atomic_t* stop)
    : config_(config),
      plant_(config.world),
      vehicle_port_(vehicle, rx_config(config)),
      shared_instrument_(instrument == &vehicle),
      nodes_(plant_.world(), nodes_config(config), vehicle_port_,
             instrument == nullptr    ? nullptr
             : instrument == &vehicle ? &vehicle_port_
                                      : &instrument_port_.emplace(*instrument, rx_config(config))),
      telemetry_(telemetry),
      stop_(stop) {
  vehicle.set_filters(vehicle_filters(nodes_config(config).ids, nodes_.vehicle_nodes()));
  if (instrument_port_) instrument->set_filters(instrument_filters(nodes_.instrument_nodes()));
  if (config_.faults.has_plant_faults()) {
    faults_.emplace(config_.faults, plant_.world(), nodes_config(config), config_.world.seed,
                    FaultInjector::Ports{&vehicle_port_, instrument_port_ptr()});
    vehicle_port_.set_tx_hook(&*faults_);
    if (instrument_port_) instrument_port_->set_tx_hook(&*faults_);
  }
}

bool PlantLoop::stop_requested(RunResult& r) const noexcept {
  if (stop_ == nullptr || *stop_ == 0) return false;
  r.reason = ExitReason::kSignal;
  r.signal = *stop_;
  return true;
}

bool PlantLoop::fail_bus(Status st, const char* what, RunResult& r) {
  r.reason = ExitReason::kBusError;
  r.bus_status = st;
  r.message = std::string("bus error while ") + what + " at t=" + seconds(plant_.time_us()) +
              " s: " + bus::to_string(st);
  // A real controller that is not ERROR-ACTIVE says why (bus-off refuses every frame).
  for (BusPort* p : {&vehicle_port_, instrument_port_ptr()}) {
    bus::CanLinkInfo li;
    if (p != nullptr && p->transport().link(li) && li.controller() && li.state != bus::CanState::kErrorActive)
      r.message += " (" + bus::describe(li) + ")";
  }
  return false;
}

void PlantLoop::set_bus_time(int64_t t_us) noexcept {
  (void)vehicle_port_.transport().set_bus_time_us(t_us);  // kUnsupported on SocketCAN: fine
  if (instrument_port_) (void)instrument_port_->transport().set_bus_time_us(t_us);
}

void PlantLoop::apply(const dronecan::RawCommand& received, int64_t effective_us) noexcept {
  dronecan::RawCommand cmd = received;
  if (faults_) faults_->on_command(cmd);  // a dead or weak motor
  bool all = true;
  const int n = std::min<int>(cmd.count, plant::kNumRotors);
  for (int i = 0; i < n; ++i)
    all = plant_.set_esc_command(i, cmd.cmd[static_cast<std::size_t>(i)], effective_us) ==
              plant::CommandStatus::kAccepted &&
          all;
  ++(all ? stats_.raw_commands_applied : stats_.raw_commands_rejected);
}

void PlantLoop::handle_frame(BusPort& port, const CanFrame& f) noexcept {
  if (!faults_) {
    handle_frame(port, f, 0);
    return;
  }
  const FaultInjector::RxVerdict v = faults_->on_rx(port, f);
  for (std::size_t i = 0; i < v.count; ++i) handle_frame(port, v.out[i], v.delay_us);
  // A reply the fault layer took away never reaches the ESCs: the sample is answered (lost), or
  // lockstep would wait for it. Only the controller's RawCommand frames count as replies.
  if (v.damaged && !config_.realtime && outstanding_ > 0 && f.extended() &&
      dronecan::parse_can_id(f.id).kind == dronecan::TransferKind::kMessage &&
      dronecan::parse_can_id(f.id).data_type_id == dronecan::RawCommand::kDefaultDtid &&
      dronecan::parse_can_id(f.id).source_node_id == config_.controller_node) {
    --outstanding_;
    ++stats_.replies_lost_to_faults;
  }
}

void PlantLoop::handle_frame(BusPort& port, const CanFrame& f, int64_t extra_delay_us) noexcept {
  const PlantNodes::RxEvent ev = nodes_.on_frame(port, f, plant_.time_us());
  if (ev.controller_status) {
    ++stats_.controller_status_seen;
    controller_seen_ = true;
  }
  if (!ev.raw_command) return;
  if (ev.source_node != config_.controller_node) {
    ++stats_.raw_commands_other_node;
    return;
  }
  ++stats_.raw_commands_received;
  if (!config_.realtime) {
    if (outstanding_ == 0) {
      ++stats_.raw_commands_unsolicited;
      return;
    }
    --outstanding_;
    int64_t effective = outstanding_t_us_ + config_.latency_us;
    if (config_.latency_from_stamps) {
      stats_.stamp_latency_us.record(f.timestamp_us - outstanding_t_us_);
      effective = std::max(effective, f.timestamp_us);
    }
    apply(ev.command, effective + extra_delay_us);
    return;
  }
  if (outstanding_ > 0) {
    stats_.command_latency_us.record((mono_ns() - outstanding_sent_ns_) / 1000);
    outstanding_ = 0;
  } else {
    ++stats_.raw_commands_unsolicited;
  }
  apply(ev.command, plant_.time_us() + extra_delay_us);
}

bool PlantLoop::handle_status(BusPort& port, Status st, const CanFrame& f, RunResult& r) {
  switch (st) {
    case Status::kOk: handle_frame(port, f); return true;
    case Status::kErrorFrame: ++port.counters.rx_error_frames; return true;
    case Status::kTimeout:
    case Status::kInterrupted: return true;
    default: return fail_bus(st, "receiving", r);
  }
}

bool PlantLoop::drain(BusPort& port, RunResult& r) {
  CanFrame f;
  for (;;) {
    const Status st = port.transport().receive(f, 0);
    if (st == Status::kTimeout || st == Status::kInterrupted) return true;
    if (!handle_status(port, st, f, r)) return false;
  }
}

uint32_t PlantLoop::emit_due(Status& worst) noexcept {
  if (!faults_) {
    const PlantNodes::EmitResult e = nodes_.emit_due(plant_.samples(), plant_.time_us());
    worst = e.worst;
    return e.imu_count;
  }
  faults_->begin_boundary(plant_.time_us());
  faults_->before_emit();
  const PlantNodes::EmitResult e = nodes_.emit_due(faults_->sensors(plant_.samples()), plant_.time_us());
  worst = e.worst;
  const uint32_t lost = faults_->take_unanswerable_imu();  // corrupted or repeated: no reply comes
  const uint32_t out = e.imu_count + faults_->take_silently_lost_imu();  // lost unknown to the loop
  return out > lost ? out - lost : 0;
}

bool PlantLoop::record_telemetry() noexcept {
  if (telemetry_ == nullptr || plant_.time_us() % config_.telemetry_every_us != 0) return true;
  ++stats_.telemetry_rows;
  return telemetry_->add(plant_.truth());
}

plant::StepStatus PlantLoop::step_physics() noexcept {
  const plant::StepStatus s = plant_.step();
  if (s == plant::StepStatus::kOk) ++stats_.physics_steps;
  return s;
}

bool PlantLoop::wait_for_controller(RunResult& r) {
  const int64_t t0 = mono_ns();
  const int64_t deadline = t0 + config_.start_timeout_us * 1000;
  CanFrame f;
  while (!controller_seen_) {
    if (stop_requested(r)) return false;
    BusPort* inst = instrument_port_ptr();
    if (inst != nullptr && inst != &vehicle_port_ && !drain(*inst, r)) return false;
    const int64_t now = mono_ns();
    if (now >= deadline) {
      r.reason = ExitReason::kStalled;
      r.stall = {true, true, 0, -1, (now - t0) / 1000};
      r.message = "controller stalled at t=0.000000 s: no NodeStatus from node " +
                  std::to_string(config_.controller_node) + " within " + seconds(config_.start_timeout_us) +
                  " s";
      return false;
    }
    const Status st =
        vehicle_port_.transport().receive(f, std::min((deadline - now + 999) / 1000, kWaitSliceUs));
    if (!handle_status(vehicle_port_, st, f, r)) return false;
  }
  stats_.start_wait_ns = mono_ns() - t0;
  return true;
}

bool PlantLoop::wait_for_reply(RunResult& r) {
  if (outstanding_ == 0) return true;
  if (!drain(vehicle_port_, r)) return false;  // usually the reply is already in: no clock read
  if (outstanding_ == 0) return true;
  if (controller_gone()) {
    stats_.samples_after_controller_gone += outstanding_;
    outstanding_ = 0;
    return true;
  }
  ++stats_.lockstep_waits;
  const int64_t t0 = mono_ns();
  const int64_t deadline = t0 + config_.stall_timeout_us * 1000;
  const int64_t resend_every = config_.reply_timeout_us * 1000;
  int64_t resend_at = resend_every > 0 ? t0 + resend_every : INT64_MAX;
  CanFrame f;
  while (outstanding_ > 0) {
    if (stop_requested(r)) return false;
    if (controller_gone()) {
      stats_.samples_after_controller_gone += outstanding_;
      outstanding_ = 0;
      break;
    }
    int64_t now = mono_ns();
    if (now >= resend_at && now < deadline) {
      // No answer within the reply timeout: the sample or its answer was lost (loop.hpp).
      ++stats_.imu_resends;
      const Status s = nodes_.resend_imu();
      if (faults_) {  // what the fault layer did to the resend is this loop's to find out again
        (void)faults_->take_silently_lost_imu();
        (void)faults_->take_unanswerable_imu();
      }
      if (fatal(s)) return fail_bus(s, "resending a sample", r);
      resend_at = now + resend_every;
    }
    now = mono_ns();
    if (now >= deadline) {
      r.reason = ExitReason::kStalled;
      r.stall = {true, false, plant_.time_us(), outstanding_t_us_, (now - t0) / 1000};
      r.message = "controller stalled at t=" + seconds(plant_.time_us()) + " s: no RawCommand from node " +
                  std::to_string(config_.controller_node) +
                  " answering the ImuSample of t=" + seconds(outstanding_t_us_) + " s within " +
                  seconds(config_.stall_timeout_us) + " s";
      return false;
    }
    const int64_t until_resend_us = resend_at == INT64_MAX ? kWaitSliceUs : (resend_at - now + 999) / 1000;
    const Status st = vehicle_port_.transport().receive(
        f, std::min({(deadline - now + 999) / 1000, until_resend_us, kWaitSliceUs}));
    if (!handle_status(vehicle_port_, st, f, r)) return false;
  }
  stats_.wait_ns += mono_ns() - t0;
  return true;
}

bool PlantLoop::after_emit(uint32_t imu_count, Status worst, RunResult& r) {
  if (fatal(worst)) return fail_bus(worst, "sending", r);
  if (imu_count > 0) {
    stats_.imu_samples_sent += imu_count;
    if (outstanding_ > 0) stats_.samples_unanswered += outstanding_;  // real time only (lockstep waited)
    outstanding_ = config_.realtime ? 1 : outstanding_ + imu_count;
    outstanding_t_us_ = plant_.time_us();
    if (config_.realtime) outstanding_sent_ns_ = mono_ns();
  }
  return true;
}

RunResult PlantLoop::run() {
  RunResult r;
  const int64_t t0 = mono_ns();
  if (wait_for_controller(r)) r = config_.realtime ? run_realtime() : run_lockstep();
  // The CSV text of the truth rows, after the loop (TelemetryWriter: nothing is formatted in it).
  const int64_t f0 = mono_ns();
  if (telemetry_ != nullptr && !telemetry_->finish() && r.reason == ExitReason::kCompleted) {
    r.reason = ExitReason::kTelemetryError;
    r.message = "telemetry write failed";
  }
  const int64_t f1 = mono_ns();
  stats_.telemetry_finish_ns = f1 - f0;
  stats_.wall_ns = f1 - t0;
  if (r.stall.stalled) r.stall.t_us = plant_.time_us();
  return r;
}

RunResult PlantLoop::run_lockstep() {
  RunResult r;
  const int64_t duration = config_.duration_us;
  // Three clock reads per step: the end of one step's physics starts the next step's node work
  // unless the reply had to be waited for (wait_for_reply times that itself).
  int64_t d = mono_ns();
  for (;;) {
    const uint64_t waits = stats_.lockstep_waits;
    if (!wait_for_reply(r)) return r;
    const int64_t a = stats_.lockstep_waits == waits ? d : mono_ns();
    if (!drain(vehicle_port_, r)) return r;
    if (BusPort* inst = instrument_port_ptr(); inst != nullptr && inst != &vehicle_port_ && !drain(*inst, r))
      return r;
    if (stop_requested(r)) return r;
    const int64_t t = plant_.time_us();
    if (duration > 0 && t >= duration) {
      if (!record_telemetry())
        r = {ExitReason::kTelemetryError, 0, "telemetry write failed", {}, Status::kOk};
      return r;
    }
    set_bus_time(t);
    Status worst = Status::kOk;
    const uint32_t imu = emit_due(worst);
    if (!after_emit(imu, worst, r)) return r;
    const int64_t b = mono_ns();
    if (!record_telemetry())
      return {ExitReason::kTelemetryError, 0, "telemetry write failed", {}, Status::kOk};
    const int64_t c = mono_ns();
    int64_t c2 = c;
    if (config_.latency_steps == 0) {
      if (!wait_for_reply(r)) return r;
      c2 = mono_ns();
    }
    if (step_physics() != plant::StepStatus::kOk) {
      r.reason = ExitReason::kNonFinite;
      r.message = "plant state became non-finite at t=" + seconds(plant_.time_us()) +
                  " s: " + plant_.failure_reason();
      return r;
    }
    d = mono_ns();
    stats_.nodes_ns += b - a;
    stats_.telemetry_ns += c - b;
    stats_.physics_ns += d - c2;
  }
}

bool PlantLoop::wait_until(int64_t deadline_ns, RunResult& r) {
  CanFrame f;
  if (BusPort* inst = instrument_port_ptr(); inst != nullptr && inst != &vehicle_port_ && !drain(*inst, r))
    return false;
  for (;;) {
    if (stop_requested(r)) return false;
    const int64_t now = mono_ns();
    if (now >= deadline_ns) {
      stats_.wakeup_late_us.record((now - deadline_ns) / 1000);
      return true;
    }
    const int64_t left_us = (deadline_ns - now) / 1000;
    if (left_us == 0) {
      // Less than a microsecond to go: sleep to the deadline itself.
      timespec ts{static_cast<time_t>(deadline_ns / 1'000'000'000),
                  static_cast<long>(deadline_ns % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      continue;
    }
    const Status st = vehicle_port_.transport().receive(f, std::min(left_us, kWaitSliceUs));
    if (!handle_status(vehicle_port_, st, f, r)) return false;
  }
}

RunResult PlantLoop::run_realtime() {
  RunResult r;
  (void)vehicle_port_.transport().clear_bus_time();
  if (instrument_port_) (void)instrument_port_->transport().clear_bus_time();
  const int64_t duration = config_.duration_us;
  const int64_t h = plant_.dt_us();
  const int64_t start = mono_ns();
  for (;;) {
    const int64_t t = plant_.time_us();
    const int64_t w0 = mono_ns();
    if (!wait_until(start + t * 1000, r)) return r;
    const int64_t a = mono_ns();
    stats_.wait_ns += a - w0;
    if (duration > 0 && t >= duration) {
      if (!record_telemetry())
        r = {ExitReason::kTelemetryError, 0, "telemetry write failed", {}, Status::kOk};
      return r;
    }
    Status worst = Status::kOk;
    const uint32_t imu = emit_due(worst);
    if (!after_emit(imu, worst, r)) return r;
    const int64_t b = mono_ns();
    if (!record_telemetry())
      return {ExitReason::kTelemetryError, 0, "telemetry write failed", {}, Status::kOk};
    const int64_t c = mono_ns();
    if (step_physics() != plant::StepStatus::kOk) {
      r.reason = ExitReason::kNonFinite;
      r.message = "plant state became non-finite at t=" + seconds(plant_.time_us()) +
                  " s: " + plant_.failure_reason();
      return r;
    }
    const int64_t d = mono_ns();
    stats_.nodes_ns += b - a;
    stats_.telemetry_ns += c - b;
    stats_.physics_ns += d - c;
    const int64_t next_deadline = start + (t + h) * 1000;
    if (d > next_deadline) {
      ++stats_.deadline_misses;
      stats_.miss_lateness_us.record((d - next_deadline) / 1000);
    }
  }
}

}  // namespace hil::plant_app
