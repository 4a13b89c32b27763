// Helpers for the DroneCAN tests: frames written as "CAN_ID  data bytes" in hex ("1801550A  39 30 00 C0").
#pragma once

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "hil/bus/can_frame.hpp"

namespace hil::dronecan::test {

inline std::vector<uint8_t> hex_bytes(const std::string& s) {
  std::vector<uint8_t> out;
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) out.push_back(static_cast<uint8_t>(std::stoul(tok, nullptr, 16)));
  return out;
}

/// "ID  b0 b1 ..." -> an extended classic frame.
inline bus::CanFrame frame(const std::string& line) {
  std::istringstream in(line);
  std::string id;
  in >> id;
  std::string rest;
  std::getline(in, rest);
  const auto bytes = hex_bytes(rest);
  return bus::CanFrame::make_ext(static_cast<uint32_t>(std::stoul(id, nullptr, 16)), bytes);
}

inline std::vector<bus::CanFrame> frames(const std::vector<std::string>& lines) {
  std::vector<bus::CanFrame> out;
  for (const auto& l : lines) out.push_back(frame(l));
  return out;
}

}  // namespace hil::dronecan::test
