// bus_peer: a small process that the transport tests start with fork/exec to put a second (third,
// ...) process on a bus. It talks to the test over its stdin/stdout (one word per line) so that
// the test never sleeps to wait for it.
//
//   bus_peer URI send ID COUNT      ready; wait "go"; send COUNT frames ID#<n as 4 bytes BE>; exit 0
//   bus_peer URI echo               ready; answer every frame ID#DATA with (ID+1)#DATA until a frame
//                                   with ID 0x7FF arrives; exit 0
//   bus_peer URI die-after ID N     ready; wait "go"; send N frames, then SIGKILL itself
//   bus_peer URI sleep              ready; block in receive() forever (the test kills it)
//   bus_peer URI crash-lock         ready; wait "go"; take the simbus lock and SIGKILL itself
//   bus_peer URI recv COUNT         ready; receive COUNT frames and print each as ID#DATA; exit 0
// Frames are extended when ID > 0x7FF. Exit status 3 means a bus call failed (message on stderr).
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

using hil::bus::CanFrame;
using hil::bus::Status;

namespace {

void say(const char* word) {
  std::printf("%s\n", word);
  std::fflush(stdout);
}

bool wait_go() {
  char line[64];
  return std::fgets(line, sizeof line, stdin) != nullptr && std::strncmp(line, "go", 2) == 0;
}

CanFrame numbered(uint32_t id, uint32_t n) {
  CanFrame f;
  f.id = id;
  f.flags = id > CanFrame::kMaxStdId ? CanFrame::kExtended : 0;
  f.len = 4;
  f.data[0] = static_cast<uint8_t>(n >> 24);
  f.data[1] = static_cast<uint8_t>(n >> 16);
  f.data[2] = static_cast<uint8_t>(n >> 8);
  f.data[3] = static_cast<uint8_t>(n);
  return f;
}

int fail(const char* what, Status s) {
  std::fprintf(stderr, "bus_peer: %s: %s\n", what, hil::bus::to_string(s));
  return 3;
}

int send_n(hil::bus::Transport& bus, uint32_t id, uint32_t count) {
  for (uint32_t n = 0; n < count; ++n) {
    Status s;
    while ((s = bus.send(numbered(id, n))) == Status::kTxBufferFull) {
    }
    if (s != Status::kOk) return fail("send", s);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bus_peer URI MODE [ARGS]\n");
    return 2;
  }
  try {
    const std::string mode = argv[2];
    hil::bus::BusOptions opt;
    opt.fd_if_available = true;  // classic-only controllers (mtu 16) too
    auto bus = hil::bus::open_bus(argv[1], opt);
    say("ready");
    CanFrame f;
    if (mode == "send" && argc == 5) {
      if (!wait_go()) return 2;
      return send_n(*bus, static_cast<uint32_t>(std::strtoul(argv[3], nullptr, 0)),
                    static_cast<uint32_t>(std::strtoul(argv[4], nullptr, 0)));
    }
    if (mode == "die-after" && argc == 5) {
      if (!wait_go()) return 2;
      const int rc = send_n(*bus, static_cast<uint32_t>(std::strtoul(argv[3], nullptr, 0)),
                            static_cast<uint32_t>(std::strtoul(argv[4], nullptr, 0)));
      if (rc != 0) return rc;
      raise(SIGKILL);
    }
    if (mode == "echo") {
      for (;;) {
        const Status s = bus->receive(f, -1);
        if (s == Status::kInterrupted) continue;
        if (s != Status::kOk) return fail("receive", s);
        if (f.id == 0x7FF && !f.extended()) return 0;
        f.id += 1;
        const Status t = bus->send(f);
        if (t != Status::kOk) return fail("send", t);
      }
    }
    if (mode == "sleep") {
      for (;;) (void)bus->receive(f, -1);
    }
    if (mode == "crash-lock") {
      if (!wait_go()) return 2;
      hil::bus::testing::crash_while_holding_lock(*bus);
      std::fprintf(stderr, "bus_peer: crash-lock needs a simbus URI\n");
      return 2;
    }
    if (mode == "recv" && argc == 4) {
      const unsigned long count = std::strtoul(argv[3], nullptr, 0);
      for (unsigned long i = 0; i < count;) {
        const Status s = bus->receive(f, -1);
        if (s == Status::kInterrupted) continue;
        if (s != Status::kOk) return fail("receive", s);
        std::printf("%s\n", hil::bus::to_string(f).c_str());
        ++i;
      }
      std::fflush(stdout);
      return 0;
    }
    std::fprintf(stderr, "bus_peer: unknown mode or wrong arguments: %s\n", mode.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bus_peer: %s\n", e.what());
    return 3;
  }
}
