// hil-controller's configuration services, answered by the shell (run.cpp) between two frames:
//
//   uavcan.protocol.param.GetSet (11)         every parameter of the table (params.hpp), by name or
//                                             by index (table order, for listing)
//   uavcan.protocol.param.ExecuteOpcode (10)  SAVE writes the parameter file (--params) atomically;
//                                             ERASE sets every parameter to its default and writes
//                                             that file
//   uavcan.protocol.RestartNode (5)           with the standard's magic number: the process re-executes
//                                             itself (same PID, same arguments; uptime starts at 0)
//   hil.control.Session (230, vendor)         START: a new session (ControllerNode::start_session);
//                                             QUERY: the state and the parameter table fingerprint
//
// Values on the wire (uavcan.protocol.param.Value), by the table's kind:
//   real    real_value (float32); default, min and max as NumericValue real_value. A set may also
//           give integer_value. A float32 that arrives is read as the shortest decimal that rounds
//           to it ("7.2", as a file would write it), so a value set over the bus equals the value
//           the same number in the parameter file gives.
//   int     integer_value; min and max as integers. A real_value with an integral value is accepted.
//   bool    boolean_value; no min/max (the standard: not applicable to booleans). integer_value
//           0 or 1 is accepted.
//   choice  string_value (the name, e.g. "quadrotor"); no min/max. integer_value (the index) is
//           accepted.
//
// The standard's rules, as this controller applies them:
//   - a name (preferred when non-empty) or an index that is not in the table: the answer has an
//     empty name and an empty value ("no such parameter");
//   - a set that cannot be done (a value out of [min, max], not an integer where one is needed, of a
//     kind that does not fit, a cross-parameter rule of make_config() broken, a node ID that clashes
//     with this node's, or a parameter that is not safe in flight while the vehicle is in flight)
//     leaves the parameter as it was, and the answer carries the value in force, so the client sees
//     that it was not updated;
//   - a set is applied at once, between two control cycles (ControllerNode::apply_config): the next
//     cycle uses it; it is not saved until ExecuteOpcode SAVE.
// "In flight" means armed with IMU samples arriving (the last less than 1 s ago): a controller left
// armed by a plant that has gone is not in flight. ERASE and RestartNode are refused in flight too
// (ok = false), as is Session START (status ARMED).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hil/control/params.hpp"
#include "hil/controller_node/node.hpp"
#include "hil/dronecan/param_types.hpp"

namespace hil::controller_node {

/// The parameter values in force, their file, and the rules above (no bus, no clock).
class ParamServer {
 public:
  /// `values`: what the controller started with (they passed make_config); `file`: where SAVE and
  /// ERASE write ("" = nowhere: both answer ok = false); `node_id`: this node (a nodes.* value
  /// equal to it is refused).
  ParamServer(const control::ParamValues& values, std::string file, uint8_t node_id);

  /// The parameter a request names: by name when the name is non-empty, else by index.
  [[nodiscard]] std::optional<control::ParamId> lookup(const dronecan::GetSetRequest& rq) const;
  /// A set of `id` to `value`: the new values and their config, or nullopt with the reason.
  struct Proposal {
    control::ParamValues values;
    control::ControllerConfig config;
    bool state_kept = false;  ///< only a safe-in-flight parameter changed (VehicleController::retune)
  };
  [[nodiscard]] std::optional<Proposal> propose(control::ParamId id, const dronecan::ParamValue& value,
                                                bool in_flight, std::string& why) const;
  void commit(const Proposal& p) { values_ = p.values; }
  /// The GetSet answer for `id` (value in force, default, min, max, name).
  [[nodiscard]] dronecan::GetSetResponse describe(control::ParamId id) const;

  /// SAVE: the values in force to the file (atomically). Returns "" or the reason it failed.
  [[nodiscard]] std::string save() const;
  /// ERASE: the defaults, after writing them to the file; nullopt (and `why`) if that failed.
  [[nodiscard]] std::optional<Proposal> erase(std::string& why) const;

  [[nodiscard]] const control::ParamValues& values() const { return values_; }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  control::ParamValues values_;
  std::string file_;
  uint8_t node_id_;
};

/// The double a parameter of kind `kind` takes from a wire value, or nullopt when the kind does not
/// fit (see above). Reals: the shortest decimal that rounds to the float32.
[[nodiscard]] std::optional<double> value_from_wire(const control::ParamSpec& spec,
                                                    const dronecan::ParamValue& v);
/// The wire value of a parameter value.
[[nodiscard]] dronecan::ParamValue value_to_wire(const control::ParamSpec& spec, double v);
/// The double a float32 stands for: the decimal with the fewest significant digits that rounds to it.
[[nodiscard]] double shortest_decimal(float f);

/// What the shell must do after answering a request.
struct ServiceAction {
  bool restart = false;  ///< RestartNode accepted: re-execute once the answer is out
  std::string log;       ///< one line for the log ("" = nothing worth saying)
};

/// Answers the node's pending request (ControllerNode::pending_request()): applies what it asks
/// (parameters, session), and returns the frames to send in `frames`. `in_flight` as above.
ServiceAction answer_pending(ControllerNode& node, ParamServer& params, bool in_flight,
                             std::span<const bus::CanFrame>& frames);

}  // namespace hil::controller_node
