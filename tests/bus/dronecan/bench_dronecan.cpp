// Throughput of the DroneCAN codec: encode + transfer encoding (Publisher) and reassembly + decode
// (Receiver) per message type, in transfers per second; reassembly cost per frame.
// Run: ./hil bench dronecan   (or build/release/tests/bus/dronecan/bench_dronecan)
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "hil/dronecan/node.hpp"

namespace {

using namespace hil::dronecan;

template <class T>
T sample();
template <>
NodeStatus sample() {
  return {12345, 0, 0, 0, 0};
}
template <>
RawCommand sample() {
  RawCommand m;
  m.count = 4;
  m.cmd = {1000, 2000, 3000, 4000};
  return m;
}
template <>
EscStatus sample() {
  return {7, 16, 2.5F, 300, -1234, 50, 2};
}
template <>
GetNodeInfoResponse sample() {
  GetNodeInfoResponse m;
  m.set_name("org.hil.controller");
  return m;
}
template <>
ImuSample sample() {
  return {1'000'000, {0.1F, -0.2F, 0.3F}, {0.05F, -0.1F, -9.81F}};
}
template <>
MocapPose sample() {
  return {1'000'000, {1.5F, -2.0F, -1.0F}, {0.9F, 0.1F, -0.3F, 0.2F}};
}
template <>
Wrench sample() {
  return {1'000'000, {1, 2, 3}, {0.1F, 0.2F, 0.3F}};
}
template <>
InteractionCommand sample() {
  return {1, InteractionCommand::Action::kArm, InteractionMode::kInteraction, {1, 0, 0}, {0, 0, -1}, 0, 20};
}
template <>
InteractionState sample() {
  InteractionState s;
  s.timestamp_us = 1'000'000;
  s.p_v_W = {1, 2, 3};
  return s;
}

// Publisher: typed message -> payload -> frames.
template <class T>
void BM_Encode(benchmark::State& state) {
  Publisher<T> pub(30, dtid_of<T>(DataTypeIds{}), kPriorityMedium, Transport::kClassic);
  std::array<hil::bus::CanFrame, Publisher<T>::kMaxFrames> frames;
  const T m = sample<T>();
  for (auto _ : state) {
    const EncodeResult r = pub.publish(m, frames);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));  // transfers
}

// Receiver: frames -> reassembly (CRC) -> typed message. Transfer IDs advance as on a real bus.
template <class T>
void BM_Decode(benchmark::State& state) {
  Publisher<T> pub(30, dtid_of<T>(DataTypeIds{}), kPriorityMedium, Transport::kClassic);
  std::vector<std::vector<hil::bus::CanFrame>> transfers(32);
  for (auto& tr : transfers) {
    std::array<hil::bus::CanFrame, Publisher<T>::kMaxFrames> frames;
    const EncodeResult r = pub.publish(sample<T>(), frames);
    tr.assign(frames.begin(), frames.begin() + static_cast<long>(r.frames));
  }
  Receiver rx({10, Transport::kClassic, DataTypeIds{}, 16});
  int64_t t = 0;
  std::size_t k = 0, delivered = 0, frames_fed = 0;
  for (auto _ : state) {
    for (const auto& f : transfers[k]) {
      const Receiver::Event& ev = rx.on_frame(f, t);
      delivered += ev.has_message() ? 1 : 0;
      ++frames_fed;
    }
    t += 100;
    k = (k + 1) % transfers.size();
  }
  if (static_cast<int64_t>(delivered) != static_cast<int64_t>(state.iterations()))
    state.SkipWithError("a transfer was not delivered");
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));  // transfers
  state.counters["frames_per_transfer"] =
      static_cast<double>(frames_fed) / static_cast<double>(state.iterations());
}

// Reassembly alone, per frame: the 3-frame ImuSample stream through a bare Reassembler.
void BM_ReassemblyPerFrame(benchmark::State& state) {
  Publisher<ImuSample> pub(30, ImuSample::kDefaultDtid, kPriorityHigh, Transport::kClassic);
  std::vector<hil::bus::CanFrame> frames;
  for (int i = 0; i < 32; ++i) {
    std::array<hil::bus::CanFrame, 3> f;
    const EncodeResult r = pub.publish(sample<ImuSample>(), f);
    frames.insert(frames.end(), f.begin(), f.begin() + static_cast<long>(r.frames));
  }
  Reassembler rx({10, Transport::kClassic, 16, 400});
  register_catalog(rx, DataTypeIds{});
  RxTransfer out;
  std::size_t i = 0;
  int64_t t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(rx.accept(frames[i], t++, out));
    i = (i + 1) % frames.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));  // frames
}

BENCHMARK_TEMPLATE(BM_Encode, NodeStatus);
BENCHMARK_TEMPLATE(BM_Encode, RawCommand);
BENCHMARK_TEMPLATE(BM_Encode, EscStatus);
BENCHMARK_TEMPLATE(BM_Encode, GetNodeInfoResponse);
BENCHMARK_TEMPLATE(BM_Encode, ImuSample);
BENCHMARK_TEMPLATE(BM_Encode, MocapPose);
BENCHMARK_TEMPLATE(BM_Encode, Wrench);
BENCHMARK_TEMPLATE(BM_Encode, InteractionCommand);
BENCHMARK_TEMPLATE(BM_Encode, InteractionState);
BENCHMARK_TEMPLATE(BM_Decode, NodeStatus);
BENCHMARK_TEMPLATE(BM_Decode, RawCommand);
BENCHMARK_TEMPLATE(BM_Decode, EscStatus);
BENCHMARK_TEMPLATE(BM_Decode, ImuSample);
BENCHMARK_TEMPLATE(BM_Decode, MocapPose);
BENCHMARK_TEMPLATE(BM_Decode, Wrench);
BENCHMARK_TEMPLATE(BM_Decode, InteractionCommand);
BENCHMARK_TEMPLATE(BM_Decode, InteractionState);
BENCHMARK(BM_ReassemblyPerFrame);

}  // namespace

BENCHMARK_MAIN();
