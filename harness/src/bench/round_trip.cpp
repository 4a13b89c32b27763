#include "bench/round_trip.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <vector>

#include "hil/bus/transport.hpp"

namespace hil::harness::bench {
namespace {

using bus::CanFrame;
using bus::Status;

// 11-bit IDs that no DroneCAN node uses (DroneCAN uses 29-bit identifiers only).
constexpr uint32_t kPing = 0x101, kPong = 0x102, kHello = 0x103, kQuit = 0x104;

CanFrame frame(uint32_t id, uint64_t n) {
  CanFrame f;
  f.id = id;
  f.len = 8;
  std::memcpy(f.data.data(), &n, sizeof n);
  return f;
}

bus::BusOptions options(int spin_us) {
  bus::BusOptions o;
  o.spin_us = spin_us;
  return o;
}

[[noreturn]] void peer(const std::string& uri, int spin_us) {
  int code = 0;
  try {
    auto b = bus::open_bus(uri, options(spin_us));
    (void)b->send(frame(kHello, 0));
    CanFrame f;
    for (;;) {
      const Status s = b->receive(f, 5'000'000);
      if (s == Status::kTimeout) break;  // the parent is gone
      if (s != Status::kOk) continue;
      if (f.id == kQuit) break;
      if (f.id == kPing) {
        f.id = kPong;
        (void)b->send(f);
      }
    }
  } catch (...) {
    code = 1;
  }
  _exit(code);
}

bool wait_for(bus::Transport& b, uint32_t id, CanFrame& f) {
  for (;;) {
    if (b.receive(f, 2'000'000) != Status::kOk) return false;
    if (f.id == id) return true;
  }
}

}  // namespace

RoundTripStats bus_round_trip(const std::string& uri, uint64_t count, int spin_us) {
  RoundTripStats st;
  std::unique_ptr<bus::Transport> b;
  try {
    b = bus::open_bus(uri, options(spin_us));
  } catch (const std::exception& e) {
    st.error = e.what();
    return st;
  }
  const pid_t pid = fork();
  if (pid < 0) {
    st.error = "fork failed";
    return st;
  }
  if (pid == 0) peer(uri, spin_us);
  CanFrame f;
  std::vector<double> us;
  us.reserve(count);
  if (!wait_for(*b, kHello, f)) {
    st.error = "the echo process did not come up";
  } else {
    for (uint64_t i = 0; i < count; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      if (b->send(frame(kPing, i)) != Status::kOk || !wait_for(*b, kPong, f)) {
        st.error = "round trip " + std::to_string(i) + " failed";
        break;
      }
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  (void)b->send(frame(kQuit, 0));
  int status = 0;
  waitpid(pid, &status, 0);
  if (us.empty()) return st;
  std::sort(us.begin(), us.end());
  st.count = us.size();
  st.p50_us = us[us.size() / 2];
  st.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  st.max_us = us.back();
  double sum = 0;
  for (double v : us) sum += v;
  st.mean_us = sum / static_cast<double>(us.size());
  return st;
}

}  // namespace hil::harness::bench
