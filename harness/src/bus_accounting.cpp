#include "bus_accounting.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>

#include "bus_schedule.hpp"
#include "hil/bus/can_link.hpp"
#include "hil/dronecan/bus_load.hpp"
#include "hil/dronecan/can_id.hpp"
#include "hil/json/json.hpp"

namespace hil::harness {
namespace {

using json::Json;
using json::rounded;

// A process's JSON report: null when there is none or it is not one JSON object (a process that
// crashed writes no report, or half of one).
Json load_report(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    Json j = json::parse(text, path);
    return j.is_object() ? j : Json();
  } catch (const json::JsonError&) {
    return nullptr;
  }
}

// n[k0][k1]...: null where a key is missing (a report without that part).
const Json* at(const Json* n, std::initializer_list<const char*> path) {
  for (const char* k : path) {
    if (n == nullptr || !n->is_object()) return nullptr;
    const auto it = n->find(k);
    n = it == n->end() ? nullptr : &*it;
  }
  return n;
}

std::optional<uint64_t> opt_u64(const Json* n) {
  if (n == nullptr || !n->is_number_unsigned()) return std::nullopt;
  return n->get<uint64_t>();
}

uint64_t u64(const Json* n) {
  return opt_u64(n).value_or(0);
}

// The DroneCAN source node of a frame (0: anonymous, or not an extended frame).
int source_node(const bus::CanFrame& f) {
  if (!f.extended()) return -1;
  return dronecan::parse_can_id(f.id).source_node_id;
}

}  // namespace

std::vector<std::string> read_links_at_start(
    RunOutcome& out, const std::vector<std::pair<std::string, std::string>>& role_uris,
    uint32_t expected_bitrate, bus::CanLinkReader& reader) {
  std::vector<std::string> refusals;
  for (const auto& [role, uri] : role_uris) {
    const std::string ifname = bus::socketcan_interface(uri);
    if (ifname.empty()) continue;
    bool seen = false;
    for (const LinkRecord& l : out.links) seen = seen || l.ifname == ifname;
    if (seen) continue;
    LinkRecord rec;
    rec.role = role;
    rec.ifname = ifname;
    rec.have_start = reader.read(ifname, rec.start, rec.error);
    if (rec.have_start)
      for (const bus::LinkFinding& f : bus::check_can_link(rec.start, expected_bitrate))
        (f.refuse ? refusals : out.link_warnings).push_back(role + " bus: " + f.what);
    out.links.push_back(rec);
  }
  return refusals;
}

void read_links_at_end(RunOutcome& out, bus::CanLinkReader& reader) {
  for (LinkRecord& l : out.links) {
    std::string err;
    if (l.have_start) l.have_end = reader.read(l.ifname, l.end, err);
  }
}

uint64_t BusAccount::missing() const {
  uint64_t m = 0;
  if (plant_sent && *plant_sent > from_plant) m += *plant_sent - from_plant;
  if (controller_sent && *controller_sent > from_controller) m += *controller_sent - from_controller;
  return m;
}

uint64_t BusAccount::lost_at_receivers() const {
  return recorder_overrun + plant_rx_overrun + controller_rx_overrun + plant_rx_overflow +
         controller_rx_overflow + driver_rx_over_errors;
}

uint64_t RunAccounting::missing() const {
  uint64_t m = 0;
  for (const auto& b : buses) m += b.missing();
  return m;
}

uint64_t RunAccounting::lost() const {
  uint64_t m = 0;
  for (const auto& b : buses) m += b.lost_at_receivers();
  return m;
}

std::vector<std::string> RunAccounting::problems() const {
  std::vector<std::string> p;
  if (!computed) return p;
  for (const auto& b : buses) {
    auto add = [&](uint64_t n, const std::string& what) {
      if (n > 0) p.push_back(b.label + ": " + std::to_string(n) + " " + what);
    };
    if (b.plant_sent && *b.plant_sent > b.from_plant)
      add(*b.plant_sent - b.from_plant, "frames sent by hil-plant are missing from bus.log (sent " +
                                            std::to_string(*b.plant_sent) + ", recorded " +
                                            std::to_string(b.from_plant) + ")");
    if (b.controller_sent && *b.controller_sent > b.from_controller)
      add(*b.controller_sent - b.from_controller,
          "frames sent by hil-controller are missing from bus.log (sent " +
              std::to_string(*b.controller_sent) + ", recorded " + std::to_string(b.from_controller) + ")");
    add(b.plant_rx_overrun, "frames lost by hil-plant's socket (rx_overrun)");
    add(b.controller_rx_overrun, "frames lost by hil-controller's socket (rx_overrun)");
    add(b.plant_rx_overflow, "controller RX FIFO overruns reported to hil-plant (err_rx_overflow)");
    add(b.controller_rx_overflow, "controller RX FIFO overruns reported to hil-controller (err_rx_overflow)");
    add(b.driver_rx_over_errors, "RX overruns counted by the drivers (rx_over_errors)");
  }
  if (imu_resends > imu_resends_late)
    p.push_back("lockstep: " + std::to_string(imu_resends - imu_resends_late) +
                " IMU samples resent after hil-plant's reply timeout (a sample or its RawCommand was lost; " +
                std::to_string(imu_resends_answered) + " answered again by hil-controller" +
                (imu_resends_late > 0 ? ", " + std::to_string(imu_resends_late) + " more only late" : "") +
                ")");
  return p;
}

RunAccounting account_run(const RunOutcome& run, const Scenario& sc, int controller_node,
                          int external_gcs_node) {
  RunAccounting a;
  if (run.frames.empty() && !run.buses.empty()) {
    a.note = "no frames in memory (bus.log could not be merged): not accounted";
    return a;
  }
  a.computed = true;
  // The simulated time the frames span: the scenario's length when the run reached its end.
  const int64_t reached = std::max<int64_t>(run.sim_time_reached_us, 0);
  a.sim_seconds = static_cast<double>(run.ran_to_end() ? sc.duration_us() : reached) * 1e-6;
  const Json plant_report = load_report(run.plant.report_path);
  const Json ctl_report = load_report(run.controller.report_path);
  const Json* plant = plant_report.is_null() ? nullptr : &plant_report;
  const Json* ctl = ctl_report.is_null() ? nullptr : &ctl_report;
  if (!plant) a.note += "no hil-plant report: its frames are not compared; ";
  if (!ctl) a.note += "no hil-controller report: its frames are not compared; ";
  for (std::size_t i = 0; i < run.buses.size(); ++i) {
    BusAccount b;
    b.label = run.buses[i].label;
    b.uri = run.buses[i].uri;
    const bool vehicle = i == 0;
    const Json* port = at(plant, {"buses", vehicle ? "vehicle" : "instrument"});
    if (port != nullptr && port->is_object()) {
      b.plant_sent = opt_u64(at(port, {"transport", "tx_frames"}));
      b.plant_rx_overrun = u64(at(port, {"transport", "rx_overrun"}));
      b.plant_rx_overflow = u64(at(port, {"transport", "err_rx_overflow"}));
    }
    if (vehicle && ctl) {
      b.controller_sent = opt_u64(at(ctl, {"transport", "tx_frames"}));
      b.controller_rx_overrun = u64(at(ctl, {"transport", "rx_overrun"}));
      b.controller_rx_overflow = u64(at(ctl, {"transport", "err_rx_overflow"}));
    }
    if (i < run.recorder.size()) b.recorder_overrun = run.recorder[i].overrun;
    a.buses.push_back(b);
  }
  // The frames: attribution and bits.
  std::vector<dronecan::BusTiming> timing(a.buses.size());
  for (std::size_t i = 0; i < a.buses.size(); ++i) {
    BusAccount& b = a.buses[i];
    const std::string ifname = bus::socketcan_interface(b.uri);
    for (const LinkRecord& l : run.links)
      if (l.ifname == ifname && l.have_start && l.start.controller() && l.start.bitrate > 0 &&
          b.bitrate == 0) {
        b.bitrate = l.start.bitrate;
        b.bitrate_source = "driver";
      }
    if (b.bitrate == 0 && sc.buses.bitrate > 0) {
      b.bitrate = sc.buses.bitrate;
      b.bitrate_source = "scenario";
    }
    if (b.bitrate == 0) {
      b.bitrate = 1'000'000;
      b.bitrate_source = "assumed (the vehicle bus's 1 Mbit/s)";
    }
    timing[i].bitrate = b.bitrate;
    b.seconds = a.sim_seconds;
  }
  for (const MergedFrame& m : run.frames) {
    if (m.lane >= a.buses.size()) continue;
    BusAccount& b = a.buses[m.lane];
    if (m.frame.error()) {
      ++b.error_frames;
      continue;
    }
    ++b.frames;
    b.bits += dronecan::frame_time_us(m.frame, timing[m.lane]) * 1e-6 * b.bitrate;
    const int src = source_node(m.frame);
    if (m.lane == 0 && src == controller_node)
      ++b.from_controller;
    else if (m.lane == 0 && external_gcs_node >= 0 && src == external_gcs_node)
      ++b.from_others;
    else
      ++b.from_plant;
  }
  // The drivers' counters during the run, on every interface of each bus.
  for (BusAccount& b : a.buses) {
    const std::string ifname = bus::socketcan_interface(b.uri);
    for (const LinkRecord& l : run.links) {
      const bool on_bus = l.ifname == ifname || (&b == &a.buses.front() && l.role == "controller");
      if (!on_bus || !l.have_start || !l.have_end) continue;
      b.driver_rx_over_errors += l.end.counters.rx_over_errors -
                                 std::min(l.end.counters.rx_over_errors, l.start.counters.rx_over_errors);
      b.driver_rx_errors +=
          l.end.counters.rx_errors - std::min(l.end.counters.rx_errors, l.start.counters.rx_errors);
    }
  }
  if (!a.buses.empty()) {
    dronecan::BusTiming t;
    t.bitrate = a.buses[0].bitrate;
    a.buses[0].model_utilisation =
        dronecan::compute_load(dronecan::vehicle_schedule(vehicle_rates(sc), dronecan::Transport::kClassic),
                               dronecan::Transport::kClassic, t)
            .utilisation;
  }
  if (plant) {
    a.imu_resends = u64(at(plant, {"imu_resends"}));
    for (const char* port : {"vehicle", "instrument"}) {
      const Json* t = at(plant, {"buses", port, "transport"});
      if (t == nullptr || !t->is_object()) continue;
      a.plant_tx_queue_waits += u64(at(t, {"tx_queue_waits"}));
      a.plant_tx_queue_wait_us += u64(at(t, {"tx_queue_wait_us"}));
      a.plant_tx_buffer_full += u64(at(t, {"tx_buffer_full"}));
    }
  }
  if (ctl) {
    a.imu_resends_answered = u64(at(ctl, {"node", "imu_resends_answered"}));
    // Late, not lost: both answers reached the plant. Only the controller sends the plant duplicate
    // transfers on the vehicle bus (its answers to resent samples), unless a fault duplicates frames.
    bool duplicating_fault = false;
    for (const plant_app::FaultEntry& f : sc.faults.entries)
      duplicating_fault = duplicating_fault || (f.kind == plant_app::FaultKind::kFrames &&
                                                f.frames.action == plant_app::FrameAction::kDuplicate);
    if (plant && !duplicating_fault)
      a.imu_resends_late = std::min({a.imu_resends, a.imu_resends_answered,
                                     u64(at(plant, {"buses", "vehicle", "dronecan_rx", "duplicate"}))});
    a.controller_tx_queue_waits = u64(at(ctl, {"transport", "tx_queue_waits"}));
    a.controller_tx_queue_wait_us = u64(at(ctl, {"transport", "tx_queue_wait_us"}));
    a.controller_tx_buffer_full = u64(at(ctl, {"transport", "tx_buffer_full"}));
  }
  return a;
}

namespace {

// A count of bits, computed as a double: the nearest integer (printf's "%.0f", ties to even).
uint64_t whole_bits(double v) {
  return v > 0 ? static_cast<uint64_t>(std::nearbyint(v)) : 0;
}

Json bus_account_json(const BusAccount& b) {
  Json j = Json::object();
  j["bus"] = b.label;
  j["uri"] = b.uri;
  j["frames"] = b.frames;
  j["error_frames"] = b.error_frames;
  j["recorded_from_plant"] = b.from_plant;
  j["sent_by_plant"] = b.plant_sent ? Json(*b.plant_sent) : Json();
  j["recorded_from_controller"] = b.from_controller;
  j["sent_by_controller"] = b.controller_sent ? Json(*b.controller_sent) : Json();
  j["recorded_from_others"] = b.from_others;
  j["missing"] = b.missing();
  Json& lost = j["lost"] = Json::object();
  lost["recorder_overrun"] = b.recorder_overrun;
  lost["plant_rx_overrun"] = b.plant_rx_overrun;
  lost["controller_rx_overrun"] = b.controller_rx_overrun;
  lost["plant_err_rx_overflow"] = b.plant_rx_overflow;
  lost["controller_err_rx_overflow"] = b.controller_rx_overflow;
  lost["driver_rx_over_errors"] = b.driver_rx_over_errors;
  lost["driver_rx_errors"] = b.driver_rx_errors;
  Json& load = j["load"] = Json::object();
  load["bits"] = whole_bits(b.bits);
  load["bits_per_sim_s"] = whole_bits(b.bits_per_s());
  load["bitrate"] = b.bitrate;
  load["bitrate_source"] = b.bitrate_source;
  load["utilisation"] = rounded(b.utilisation(), "%.4f");
  load["model_utilisation"] = b.model_utilisation ? Json(rounded(*b.model_utilisation, "%.4f")) : Json();
  load["stuffing"] = "worst case";
  return j;
}

}  // namespace

Json accounting_json(const RunAccounting& a) {
  Json j = Json::object();
  j["computed"] = a.computed;
  j["note"] = a.note;
  if (!a.computed) return j;
  j["sim_seconds"] = json::number(rounded(a.sim_seconds, "%.6g"));
  j["frames_missing"] = a.missing();
  j["frames_lost_at_receivers"] = a.lost();
  Json& ls = j["lockstep"] = Json::object();
  ls["imu_resends"] = a.imu_resends;
  ls["imu_resends_answered"] = a.imu_resends_answered;
  ls["imu_resends_late"] = a.imu_resends_late;
  const double sec = a.sim_seconds > 0 ? a.sim_seconds : 1.0;
  Json& q = j["tx_queue_full"] = Json::object();
  q["plant_waits"] = a.plant_tx_queue_waits;
  q["plant_waits_per_sim_s"] =
      json::number(rounded(static_cast<double>(a.plant_tx_queue_waits) / sec, "%.6g"));
  q["plant_wait_us"] = a.plant_tx_queue_wait_us;
  q["plant_gave_up"] = a.plant_tx_buffer_full;
  q["controller_waits"] = a.controller_tx_queue_waits;
  q["controller_waits_per_sim_s"] =
      json::number(rounded(static_cast<double>(a.controller_tx_queue_waits) / sec, "%.6g"));
  q["controller_wait_us"] = a.controller_tx_queue_wait_us;
  q["controller_gave_up"] = a.controller_tx_buffer_full;
  Json& buses = j["buses"] = Json::array();
  for (const BusAccount& b : a.buses) buses.push_back(bus_account_json(b));
  return j;
}

}  // namespace hil::harness
