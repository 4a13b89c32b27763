// hil decode LOG [--json] [--fd]: a candump log -> named DroneCAN transfers.
//
// Every line of the log produces output, or becomes part of a transfer that does: decoded transfers
// (time, bus, source, destination, type, fields), rejected frames with their reason, transfers that
// completed but do not decode, transfers abandoned incomplete, non-DroneCAN frames (11-bit, RTR,
// error frames) as raw frames, and lines that are not candump lines. Nothing is dropped silently.
// Reassembly is per interface, in monitor mode (services to every node are accepted).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hil/bus/candump.hpp"
#include "hil/cli/conventions.hpp"
#include "hil/dronecan/format.hpp"
#include "hil/dronecan/node.hpp"
#include "hil/input/cli_numbers.hpp"
#include "hil/json/json.hpp"
#include "verbs.hpp"

namespace hil::harness {

namespace {

using namespace hil::dronecan;

/// Interfaces one log may name: each has its own reassembler (256 pending transfers).
constexpr std::size_t kMaxInterfaces = 64;

std::string time_text(int64_t us) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%lld.%06lld", static_cast<long long>(us / 1'000'000),
                static_cast<long long>(us % 1'000'000));
  return buf;
}

// The time of time_text as a JSON number: us / 1e6 is the double nearest to that decimal.
double seconds(int64_t us) {
  return static_cast<double>(us) / 1e6;
}

std::string hex(std::span<const uint8_t> b) {
  std::string s;
  char buf[4];
  for (uint8_t x : b) {
    std::snprintf(buf, sizeof buf, "%02X", x);
    s += buf;
  }
  return s;
}

class Printer {
 public:
  explicit Printer(bool json) : json_(json) {}

  void transfer(const bus::CandumpRecord& rec, const Receiver::Event& ev, const DataTypeIds& ids) {
    const RxTransfer& t = ev.transfer;
    const std::string_view name = type_name(t.can_id.kind, t.can_id.data_type_id, ids);
    if (json_) {
      json::Json j = head(rec, t.timestamp_us, "transfer");
      j["src"] = t.can_id.source_node_id;
      j["dst"] = t.can_id.service() ? json::Json(t.can_id.destination_node_id) : json::Json();
      j["kind"] = json_bytes(to_string(t.can_id.kind));
      j["dtid"] = t.can_id.data_type_id;
      j["type"] = json_bytes(name);
      j["tid"] = t.transfer_id;
      j["prio"] = t.can_id.priority;
      if (ev.decode == DecodeStatus::kOk) {
        j["fields"] = fields_json_value(ev.message);
      } else {
        j["error"] = json_bytes(to_string(ev.decode));
        j["payload"] = hex(t.payload);
      }
      line(j);
      return;
    }
    std::string s = time_text(t.timestamp_us) + " " + std::string(rec.iface()) + " " +
                    std::to_string(t.can_id.source_node_id) + " -> " +
                    (t.can_id.service() ? std::to_string(t.can_id.destination_node_id) : std::string("*")) +
                    " ";
    s += name.empty() ? "dtid " + std::to_string(t.can_id.data_type_id) : std::string(name);
    if (t.can_id.kind != TransferKind::kMessage) s += std::string(" ") + to_string(t.can_id.kind);
    s += " tid " + std::to_string(t.transfer_id) + " prio " + std::to_string(t.can_id.priority) + ": ";
    if (ev.decode == DecodeStatus::kOk) {
      const std::string fields = fields_text(ev.message);
      s += fields.empty() ? "(empty)" : fields;
    } else
      s += "UNDECODABLE (" + std::string(to_string(ev.decode)) + ") payload " + hex(t.payload);
    line(s);
  }

  void rejected(const bus::CandumpRecord& rec, const char* what, const char* reason,
                const DataTypeIds* ids = nullptr) {
    const std::string frame = bus::to_string(rec.frame);
    // For DroneCAN frames, say whose transfer it was.
    std::string who;
    json::Json who_json = json::Json::object();
    if (ids != nullptr && rec.frame.len > 0) {
      const CanId id = parse_can_id(rec.frame.id);
      const std::string_view name = type_name(id.kind, id.data_type_id, *ids);
      const uint8_t tid = parse_tail_byte(rec.frame.data[rec.frame.len - 1]).transfer_id;
      who = " " + std::to_string(id.source_node_id) + " -> " +
            (id.service() ? std::to_string(id.destination_node_id) : std::string("*")) + " " +
            (name.empty() ? "dtid " + std::to_string(id.data_type_id) : std::string(name)) + " tid " +
            std::to_string(tid);
      who_json["src"] = id.source_node_id;
      who_json["dtid"] = id.data_type_id;
      who_json["type"] = json_bytes(name);
      who_json["tid"] = tid;
    }
    if (json_) {
      json::Json j = head(rec, rec.frame.timestamp_us, what);
      j.update(who_json);  // appended in order
      j["frame"] = json_bytes(frame);
      j["reason"] = json_bytes(reason);
      line(j);
    } else {
      line(time_text(rec.frame.timestamp_us) + " " + std::string(rec.iface()) + " " + what + who + " " +
           frame + " (" + reason + ")");
    }
  }

  void abandoned(const bus::CandumpRecord& rec, uint64_t n) {
    if (json_) {
      json::Json j = head(rec, rec.frame.timestamp_us, "abandoned");
      j["count"] = n;
      line(j);
    } else {
      line(time_text(rec.frame.timestamp_us) + " " + std::string(rec.iface()) + " " + std::to_string(n) +
           " incomplete transfer(s) abandoned (missing frames or transfer-ID timeout)");
    }
  }

  void pending(std::string_view iface, const RxPending& p, const DataTypeIds& ids) {
    const std::string_view name = type_name(p.can_id.kind, p.can_id.data_type_id, ids);
    if (json_) {
      json::Json j = json::Json::object();
      j["line"] = nullptr;
      j["t"] = seconds(p.timestamp_us);
      j["bus"] = json_bytes(iface);
      j["what"] = "incomplete";
      j["src"] = p.can_id.source_node_id;
      j["type"] = json_bytes(name);
      j["tid"] = p.transfer_id;
      j["bytes"] = p.bytes;
      line(j);
    } else {
      line(time_text(p.timestamp_us) + " " + std::string(iface) + " " +
           std::to_string(p.can_id.source_node_id) + " " + std::string(name) + " tid " +
           std::to_string(p.transfer_id) + ": INCOMPLETE at end of log (" + std::to_string(p.bytes) +
           " bytes)");
    }
  }

  void bad_line(const std::string& file, uint64_t n, bus::CandumpError e) {
    if (json_) {
      json::Json j = json::Json::object();
      j["line"] = n;
      j["what"] = "bad_line";
      j["reason"] = json_bytes(bus::to_string(e));
      line(j);
    } else {
      line(file + ":" + std::to_string(n) + ": not a candump line (" + bus::to_string(e) + ")");
    }
  }

 private:
  static json::Json head(const bus::CandumpRecord& rec, int64_t t_us, std::string_view what) {
    json::Json j = json::Json::object();
    j["line"] = rec.line;
    j["t"] = seconds(t_us);
    j["t_us"] = t_us;
    j["bus"] = json_bytes(rec.iface());
    j["what"] = json_bytes(what);
    return j;
  }
  // One JSON line: non-ASCII as \u00XX (json_bytes: one character per byte).
  void line(const json::Json& j) { line(json::text_line(j, true)); }
  void line(const std::string& s) {
    std::fwrite(s.data(), 1, s.size(), stdout);
    std::fputc('\n', stdout);
  }
  bool json_;
};

// The receivers of a log's interfaces (each has its own transfer reassembly) and what they saw.
class LogDecoder {
 public:
  LogDecoder(std::string path, bool fd) : path_(std::move(path)), fd_(fd) {}

  /// Decodes the frame of one record (a frame, not a bad line); false when its interface is one more
  /// than a log may name (said on stderr).
  bool on_frame(const bus::CandumpRecord& rec, uint64_t line_no, Printer& out) {
    ++frames_;
    const bus::CanFrame& f = rec.frame;
    if (f.fd() && !fd_) ++fd_frames_refused_;
    if (f.error()) {
      out.rejected(rec, "error_frame", "CAN error frame");
      return true;
    }
    if (!f.extended()) {
      out.rejected(rec, "raw", f.rtr() ? "11-bit RTR frame, not DroneCAN" : "11-bit frame, not DroneCAN");
      return true;
    }
    auto it = receivers_.find(rec.iface());
    if (it == receivers_.end()) {
      if (receivers_.size() >= kMaxInterfaces) {
        std::fflush(stdout);
        spdlog::error(
            "{}:{}: interface '{}' is one more than the {} interfaces a log may name (each has its own "
            "transfer reassembly; docs/bad-input.md)",
            path_.c_str(), static_cast<unsigned long long>(line_no),
            std::string_view(rec.iface().data(), rec.iface().size()), kMaxInterfaces);
        return false;
      }
      const Transport transport = fd_ ? Transport::kFd : Transport::kClassic;
      it = receivers_
               .emplace(std::string(rec.iface()),
                        std::make_unique<Receiver>(Receiver::Config{0, transport, ids_, 256}))
               .first;
      iface_order_.emplace_back(rec.iface());
    }
    Receiver& rx = *it->second;
    const Receiver::Event& ev = rx.on_frame(f, f.timestamp_us);
    uint64_t& seen = abandoned_seen_[it->first];
    if (rx.rx_counters().abandoned != seen) {
      out.abandoned(rec, rx.rx_counters().abandoned - seen);
      seen = rx.rx_counters().abandoned;
    }
    if (ev.rx == RxStatus::kComplete)
      out.transfer(rec, ev, ids_);
    else if (is_rejection(ev.rx))
      out.rejected(rec, "rejected", to_string(ev.rx), &ids_);
    return true;
  }

  /// The transfers still incomplete at the end of the log, interface by interface in log order.
  void print_pending(Printer& out) const {
    for (const auto& iface : iface_order_)
      for (const RxPending& p : receivers_.find(iface)->second->reassembler().pending())
        out.pending(iface, p, ids_);
  }

  /// Exit 2 when the log holds CAN FD frames and --fd was not given (said on stderr), else 0.
  [[nodiscard]] int fd_verdict() const {
    if (fd_frames_refused_ == 0) return 0;
    // Every CAN FD frame was refused as classic CAN: the log is of an FD bus.
    spdlog::error(
        "{}: {} of {} frames are CAN FD frames, which a classic CAN decode rejects: this is a log of a CAN "
        "FD bus; decode it with --fd",
        path_.c_str(), static_cast<unsigned long long>(fd_frames_refused_),
        static_cast<unsigned long long>(frames_));
    return 2;
  }

 private:
  std::string path_;
  bool fd_;
  const DataTypeIds ids_;
  std::map<std::string, std::unique_ptr<Receiver>, std::less<>> receivers_;  // per interface
  std::map<std::string, uint64_t, std::less<>> abandoned_seen_;
  std::vector<std::string> iface_order_;
  uint64_t frames_ = 0, fd_frames_refused_ = 0;
};

}  // namespace

int verb_decode(int argc, char** argv) {
  CLI::App app{"Decode a candump log into named DroneCAN transfers (text, or JSON lines with --json)."};
  app.name("hil decode");
  std::string path;
  bool json = false;
  bool fd = false;
  app.add_option("LOG", path, "candump log file (candump -L format)")->required();
  app.add_flag("--json", json, "one JSON object per line");
  app.add_flag("--fd", fd, "the buses are CAN FD (no tail-array optimisation; FD frames accepted)");
  hil::input::require_decimal_numbers(app);
  cli::add_conventions(app, "hil decode");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli::parse_error_exit(app, e);
  }

  std::unique_ptr<bus::CandumpReader> in;
  try {
    in = std::make_unique<bus::CandumpReader>(path);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  LogDecoder decoder(path, fd);
  Printer out(json);
  bus::CandumpRecord rec;
  bus::CandumpError e = bus::CandumpError::kNone;
  for (;;) {
    try {
      if (!in->next_line_record(rec, e)) break;
    } catch (const std::exception& x) {
      spdlog::error("{}", x.what());
      return 2;
    }
    const uint64_t line_no = in->line();
    if (e != bus::CandumpError::kNone)
      out.bad_line(path, line_no, e);
    else if (!decoder.on_frame(rec, line_no, out))
      return 2;
  }
  decoder.print_pending(out);
  std::fflush(stdout);
  return decoder.fd_verdict();
}

}  // namespace hil::harness
