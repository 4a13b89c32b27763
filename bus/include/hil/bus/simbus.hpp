// simbus: the embedded userspace CAN bus (no kernel module, no root). One shared-memory ring per
// bus; docs/bus.md ("simbus: design and why") explains the design and why.
//
// Names: `simbus:NAME`, NAME of 1..48 characters from [A-Za-z0-9_.-], not starting with '.'.
// The bus lives in the file /dev/shm/hil-simbus.<uid>.<scope>.<NAME>, so buses of different users
// and different scopes never meet. The scope is the environment variable HIL_SIMBUS_SCOPE (same
// character rules, at most 48), "0" when unset: the harness sets a unique scope for each run, and
// every process it starts inherits it, so `simbus:vehicle` of two parallel runs are two buses.
//
// Lifecycle: no segment outlives every process that uses it.
// - Every endpoint and every SimbusOwner records its process (PID and start time) in the segment
//   while it is open. The last one to close, finding nobody alive recorded, unlinks the segment
//   (a bus nobody uses is gone, also after a normal end of `hil gcs` or of processes on a named bus).
// - A process killed with SIGKILL cannot clean up. The harness therefore unlinks its run's buses as
//   soon as every process of the run has attached (SimbusOwner::attached_pids, unlink): from then
//   on the kernel frees the memory when the last mapping goes, whoever is killed. A segment whose
//   recorded processes are all dead (the only ones who could have used it) is reclaimed by the next
//   SimbusOwner or the next creation of a bus of the same user (simbus_reclaim_stale).
// - open_bus("simbus:NAME") opens the bus, creating it if it does not exist (creation is atomic:
//   a segment is fully initialised before it becomes visible under its name).
// - simbus_create(NAME) always makes a fresh, empty bus: an existing segment of that name (e.g. a
//   stale one left by a crashed run) is unlinked first; processes still attached to the old one
//   keep talking among themselves, never to the new one. The harness creates its buses before it
//   starts the processes and destroys them after (SimbusOwner does both).
// - simbus_destroy(NAME) unlinks the name; attached endpoints keep working until they close, and
//   the memory is freed when the last one unmaps it.
// Rule for stale segments: whoever owns a run creates its buses with simbus_create, which replaces
// whatever was left. A segment of another layout version is refused by open_bus with a message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hil/bus/transport.hpp"

namespace hil::bus {

/// Frames the ring holds; a reader more than this many frames behind has been overrun. 65536 frames
/// (6 MiB of shared memory per bus) are about 0.13 s of a lockstep run at 100x real time: the slack
/// a polling recorder has on a loaded 2-core machine before it would lose frames (4096 was too few
/// at load average 7).
inline constexpr uint32_t kSimbusSlots = 65536;
/// How long a sender waits for a holding reader (BusOptions::hold_senders) before it releases the
/// hold [µs]: a reader that stopped reading (hung, or killed without closing) costs one such wait.
inline constexpr int64_t kSimbusHoldTimeoutUs = 2'000'000;
/// Endpoints and owners one bus can have open at a time (slots of dead processes are reused).
inline constexpr std::size_t kSimbusMaxAttachments = 64;

/// Throws std::invalid_argument naming the rule when `name` is not a valid simbus name.
void validate_simbus_name(std::string_view name);

/// The path of the shared-memory file of bus `name` in the current scope.
[[nodiscard]] std::string simbus_path(std::string_view name);

/// Creates bus `name` fresh (replacing any existing segment of that name). Throws on failure.
void simbus_create(std::string_view name);
/// Removes bus `name`; returns false if it did not exist. Throws on other failures.
bool simbus_destroy(std::string_view name);

/// Creates a bus on construction (fresh, after reclaiming stale segments) and destroys it on
/// destruction; attached to it meanwhile.
class SimbusOwner {
 public:
  explicit SimbusOwner(std::string name);
  ~SimbusOwner();
  SimbusOwner(const SimbusOwner&) = delete;
  SimbusOwner& operator=(const SimbusOwner&) = delete;
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] std::string uri() const { return "simbus:" + name_; }
  /// PIDs of the live processes attached to the bus (this one included, once per endpoint).
  [[nodiscard]] std::vector<int> attached_pids() const;
  /// Removes the bus's name now: the endpoints open on it keep working, nobody new can join, and
  /// the memory goes with the last mapping (a SIGKILL of anyone leaves nothing behind).
  void unlink();

 private:
  std::string name_;
  std::string path_;
  void* header_ = nullptr;
  std::size_t size_ = 0;
  int slot_ = -1;
  bool unlinked_ = false;
};

/// Unlinks this user's simbus segments (of any scope) whose recorded processes are all dead;
/// returns how many. Called by SimbusOwner and when a bus is created; public for tests.
int simbus_reclaim_stale() noexcept;

/// Opens an endpoint on simbus `name` (what open_bus does for "simbus:NAME").
[[nodiscard]] std::unique_ptr<Transport> open_simbus(std::string_view name, const BusOptions& options);

/// Fault injection: puts endpoint `t` (a simbus endpoint) into bus-off (true) or back (false), as
/// a CAN controller whose error counters passed the limit: while bus-off its sends are refused
/// (Status::kNetworkDown, counted tx_network_down) and it receives nothing; entering and leaving
/// append an error frame (bus-off, then restarted) for the endpoints that asked for error frames.
/// Returns kUnsupported for other transports (and for endpoint numbers above 127).
Status simbus_set_bus_off(Transport& t, bool bus_off) noexcept;

/// The medium model of bus `name` (off by default): with bitrate > 0 the bus is a FIFO wire at that
/// bit rate (FD frames with BRS use data_bitrate for their data phase, 0 = nominal). Each frame
/// occupies the worst-case bit time of dronecan::frame_time_us from when it is sent, or from when
/// the frame before it left the wire if that is later, and is stamped with the end of its
/// transmission: a flooding node delays every later frame. A simplification of CAN arbitration:
/// it is exact for a flood at the highest priority, pessimistic for a low-priority one. Call it
/// before the processes start (the harness does, for a scenario's buses.bitrate). Throws on bad
/// rates or when the bus cannot be opened.
void simbus_set_bitrate(std::string_view name, uint32_t bitrate, uint32_t data_bitrate = 0);
/// Frames the model has stamped later than they were sent (queued behind others), on t's bus.
[[nodiscard]] uint64_t simbus_frames_delayed(const Transport& t) noexcept;

namespace testing {
/// For tests of the open/unlink race only: `hook` runs inside open_simbus right after the new
/// endpoint attached, before it checks that the segment still has its name (nullptr: none).
void set_after_attach_hook(void (*hook)()) noexcept;
/// For tests of crash safety only: takes the bus lock of `t` (a simbus endpoint) and kills the
/// calling process with SIGKILL while holding it. Returns only if `t` is not a simbus endpoint.
void crash_while_holding_lock(Transport& t) noexcept;
/// The number of times the bus lock of `t`'s bus was recovered from a dead owner (all endpoints).
[[nodiscard]] uint64_t lock_recoveries(const Transport& t) noexcept;
/// What `t` (a simbus endpoint) has published for SpinPolicy::kAdaptive: phase 0 = nothing (it
/// never waited, or it is not a simbus endpoint), 1 = running, 2 = waiting; cpu = the CPU it
/// published (-1 with phase 0).
struct Activity {
  int phase = 0;
  int cpu = -1;
};
[[nodiscard]] Activity activity(const Transport& t) noexcept;
}  // namespace testing

}  // namespace hil::bus
