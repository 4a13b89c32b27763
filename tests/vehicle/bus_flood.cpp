// bus_flood URI FRAMES_PER_S SECONDS: a babbling node for the preflight tests. Sends 8-byte DroneCAN
// frames (a made-up message type 20999 from node 99, single-frame transfers) at the given rate, paced
// on CLOCK_MONOTONIC in 1 ms batches, then exits 0. Says "ready" on stdout once the bus is open.
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

#include "hil/bus/transport.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: bus_flood URI FRAMES_PER_S SECONDS\n");
    return 2;
  }
  try {
    auto bus = hil::bus::open_bus(argv[1]);
    const double rate = std::atof(argv[2]);
    const double seconds = std::atof(argv[3]);
    std::printf("ready\n");
    std::fflush(stdout);
    hil::bus::CanFrame f;
    f.flags = hil::bus::CanFrame::kExtended;
    f.id = (16u << 24) | (20999u << 8) | 99u;  // priority 16, message 20999, source node 99
    f.len = 8;
    timespec t0{};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    double sent = 0;
    uint8_t tid = 0;
    for (long ms = 0; ms < static_cast<long>(seconds * 1000); ++ms) {
      for (; sent < rate * (ms + 1) / 1000.0; sent += 1) {
        f.data[7] = static_cast<uint8_t>(0xC0 | (tid++ & 31));  // tail byte: start, end, transfer ID
        (void)bus->send(f);
      }
      timespec next = t0;
      const long ns = t0.tv_nsec + (ms + 1) * 1'000'000L;
      next.tv_sec += ns / 1'000'000'000L;
      next.tv_nsec = ns % 1'000'000'000L;
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bus_flood: %s\n", e.what());
    return 3;
  }
}
