// bench_simbus: what a bus costs between two processes.
//
//   bench_simbus [--bus=URI] [--pin] [benchmark flags]
//
// Default: a private simbus created for the run. --bus=vcan0 measures SocketCAN instead (in the VM
// tier that is an emulated kernel: label such figures "emulated"). For each benchmark a peer
// process is forked that opens its own endpoint on the bus:
// - RoundTrip: send a frame, the peer echoes it, receive the echo; time per round trip, with
//   p50_us and p99_us over all iterations as counters. For simbus, one run per spin bound (the peer
//   spins as long as the sender).
// - OneWay: bursts of 64 frames, the peer acknowledges each burst with one frame; frames/s.
// - SendNoReader / PollEmpty (simbus): the cost of a send nobody sleeps on (no syscall) and of a
//   receive poll on an empty bus: the per-frame floor of the lockstep path.
#include <benchmark/benchmark.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hil/bus/simbus.hpp"
#include "hil/bus/transport.hpp"

namespace {

using hil::bus::BusOptions;
using hil::bus::CanFrame;
using hil::bus::Status;

std::string g_uri;
bool g_simbus = true;
bool g_pin = false;  // --pin: this process on CPU 0, the peer on CPU 1

void pin_to(int cpu) {
  if (!g_pin) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  sched_setaffinity(0, sizeof set, &set);
}

constexpr uint32_t kPing = 0x100, kPong = 0x101, kBurst = 0x200, kAck = 0x201, kHello = 0x300, kQuit = 0x7FF;
constexpr int kBurstLen = 64;

CanFrame frame(uint32_t id, uint32_t n) {
  CanFrame f;
  f.id = id;
  f.len = 8;
  std::memcpy(f.data.data(), &n, sizeof n);
  return f;
}

// The peer: echoes pings, acknowledges bursts, quits on kQuit.
[[noreturn]] void peer_main(int spin_us) {
  pin_to(1);
  BusOptions o;
  o.spin_us = spin_us;
  auto bus = hil::bus::open_bus(g_uri, o);
  (void)bus->send(frame(kHello, 0));
  CanFrame f;
  int in_burst = 0;
  for (;;) {
    if (bus->receive(f, -1) != Status::kOk) continue;
    if (f.id == kQuit) _exit(0);
    if (f.id == kPing) {
      f.id = kPong;
      while (bus->send(f) == Status::kTxBufferFull) {
      }
    } else if (f.id == kBurst && ++in_burst == kBurstLen) {
      in_burst = 0;
      while (bus->send(frame(kAck, 0)) == Status::kTxBufferFull) {
      }
    }
  }
}

struct Peer {
  pid_t pid = -1;
  std::unique_ptr<hil::bus::Transport> bus;
  bool start(benchmark::State& state, int spin_us) {
    BusOptions o;
    o.spin_us = spin_us;
    bus = hil::bus::open_bus(g_uri, o);
    pid = fork();
    if (pid == 0) peer_main(spin_us);
    CanFrame f;
    if (bus->receive(f, 5'000'000) != Status::kOk || f.id != kHello) {
      state.SkipWithError("peer did not come up");
      return false;
    }
    return true;
  }
  ~Peer() {
    if (pid > 0) {
      (void)bus->send(frame(kQuit, 0));
      int st = 0;
      waitpid(pid, &st, 0);
    }
  }
  bool wait_for(uint32_t id, CanFrame& f) {
    for (;;) {
      const Status s = bus->receive(f, 1'000'000);
      if (s != Status::kOk) return false;
      if (f.id == id) return true;
    }
  }
};

void BM_RoundTrip(benchmark::State& state) {
  const int spin = static_cast<int>(state.range(0));
  Peer peer;
  if (!peer.start(state, spin)) return;
  std::vector<double> us;
  us.reserve(1 << 20);
  CanFrame f;
  uint32_t n = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (peer.bus->send(frame(kPing, n++)) != Status::kOk || !peer.wait_for(kPong, f)) {
      state.SkipWithError("round trip failed");
      return;
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["p50_us"] = us[us.size() / 2];
    state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  }
  state.SetLabel(g_uri + (g_simbus ? " spin_us=" + std::to_string(spin) : ""));
}

void BM_OneWay(benchmark::State& state) {
  const int spin = static_cast<int>(state.range(0));
  Peer peer;
  if (!peer.start(state, spin)) return;
  CanFrame f;
  uint32_t n = 0;
  for (auto _ : state) {
    for (int i = 0; i < kBurstLen; ++i) {
      Status s;
      while ((s = peer.bus->send(frame(kBurst, n++))) == Status::kTxBufferFull) {
      }
      if (s != Status::kOk) {
        state.SkipWithError("send failed");
        return;
      }
    }
    if (!peer.wait_for(kAck, f)) {
      state.SkipWithError("no ack");
      return;
    }
  }
  state.SetItemsProcessed(state.iterations() * kBurstLen);
  state.SetLabel(g_uri + (g_simbus ? " spin_us=" + std::to_string(spin) : ""));
}

void BM_SendNoReader(benchmark::State& state) {
  auto tx = hil::bus::open_bus(g_uri);
  auto rx = hil::bus::open_bus(g_uri);  // an endpoint that never sleeps on the bus
  uint32_t n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(tx->send(frame(kPing, n++)));
  state.SetItemsProcessed(state.iterations());
}

void BM_PollEmpty(benchmark::State& state) {
  auto rx = hil::bus::open_bus(g_uri);
  CanFrame f;
  for (auto _ : state) benchmark::DoNotOptimize(rx->receive(f, 0));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--pin") == 0) {
      g_pin = true;
    } else if (std::strncmp(argv[i], "--bus=", 6) == 0) {
      g_uri = argv[i] + 6;
    } else {
      args.push_back(argv[i]);
    }
  }
  pin_to(0);
  std::unique_ptr<hil::bus::SimbusOwner> owner;
  if (g_uri.empty() || g_uri.starts_with("simbus:")) {
    if (g_uri.empty()) {
      setenv("HIL_SIMBUS_SCOPE", ("bench" + std::to_string(getpid())).c_str(), 1);
      g_uri = "simbus:bench";
    }
    owner = std::make_unique<hil::bus::SimbusOwner>(g_uri.substr(7));
  } else {
    g_simbus = false;
  }
  if (g_simbus) {
    benchmark::RegisterBenchmark("RoundTrip", BM_RoundTrip)
        ->ArgName("spin_us")
        ->Arg(0)
        ->Arg(10)
        ->Arg(50)
        ->Arg(200)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("OneWay", BM_OneWay)->ArgName("spin_us")->Arg(0)->Arg(50)->UseRealTime();
    benchmark::RegisterBenchmark("SendNoReader", BM_SendNoReader);
    benchmark::RegisterBenchmark("PollEmpty", BM_PollEmpty);
  } else {
    benchmark::RegisterBenchmark("RoundTrip", BM_RoundTrip)
        ->ArgName("spin_us")
        ->Arg(0)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("OneWay", BM_OneWay)->ArgName("spin_us")->Arg(0)->UseRealTime();
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
