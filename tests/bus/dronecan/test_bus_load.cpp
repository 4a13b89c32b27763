// The bus-load model against hand computations.
#include <gtest/gtest.h>

#include "hil/dronecan/bus_load.hpp"

namespace hil::dronecan {
namespace {

TEST(BusLoad, ClassicWorstCaseFrameBits) {
  // Extended frame: 54 stuffable header/CRC bits + 8s data bits, floor((54 + 8s - 1) / 4) stuff bits,
  // 13 fixed-form bits (CRC delimiter, ACK, ACK delimiter, EOF, interframe space).
  EXPECT_EQ(classic_frame_bits(8), 54U + 64 + 29 + 13);         // 160
  EXPECT_EQ(classic_frame_bits(1), 54U + 8 + 15 + 13);          // 90
  EXPECT_EQ(classic_frame_bits(0), 54U + 0 + 13 + 13);          // 80
  EXPECT_EQ(classic_frame_bits(3), 54U + 24 + 19 + 13);         // 110
  EXPECT_EQ(classic_frame_bits(8, false), 34U + 64 + 24 + 13);  // 135, the textbook 11-bit figure
}

TEST(BusLoad, FdWorstCaseFrameBits) {
  // 8 bytes: data phase = ESI+DLC 5 + 64 + stuff (floor(104/4) - 8 = 18) + SBC 4 + CRC17 + 6 fixed stuff
  // bits.
  EXPECT_EQ(fd_frame_bits(8).nominal, 36U + 8 + 13);
  EXPECT_EQ(fd_frame_bits(8).data, 5U + 64 + 18 + 4 + 17 + 6);
  // 64 bytes: stuff floor(552/4) - 8 = 130, CRC21 with 7 fixed stuff bits.
  EXPECT_EQ(fd_frame_bits(64).data, 5U + 512 + 130 + 4 + 21 + 7);
  const BusTiming t{1'000'000, 5'000'000};
  EXPECT_NEAR(frame_time_us(64, true, true, t), 57 + 679 / 5.0, 1e-9);
  EXPECT_NEAR(frame_time_us(64, true, false, t), 57 + 679, 1e-9);  // no BRS: everything at 1 Mbit/s
  EXPECT_NEAR(frame_time_us(13, true, true, t), frame_time_us(16, true, true, t), 1e-12);  // padded to 16
}

TEST(BusLoad, FrameTimeOfAFrame) {
  bus::CanFrame f = bus::CanFrame::make_ext(0x10040601, std::array<uint8_t, 8>{});
  EXPECT_DOUBLE_EQ(frame_time_us(f, BusTiming{1'000'000, 0}), 160.0);
  EXPECT_DOUBLE_EQ(frame_time_us(f, BusTiming{500'000, 0}), 320.0);
}

TEST(BusLoad, TransferFrameLengths) {
  EXPECT_EQ(transfer_frame_lengths(7, Transport::kClassic), (std::vector<std::size_t>{8}));
  EXPECT_EQ(transfer_frame_lengths(25, Transport::kClassic), (std::vector<std::size_t>{8, 8, 8, 7}));
  EXPECT_EQ(transfer_frame_lengths(14, Transport::kClassic), (std::vector<std::size_t>{8, 8, 3}));
  EXPECT_EQ(transfer_frame_lengths(0, Transport::kClassic), (std::vector<std::size_t>{1}));
  EXPECT_EQ(transfer_frame_lengths(19, Transport::kFd), (std::vector<std::size_t>{20}));
  EXPECT_EQ(transfer_frame_lengths(100, Transport::kFd),
            (std::vector<std::size_t>{64, 48}));  // 63 + 39+1 -> 48
}

TEST(BusLoad, DefaultScheduleByHand) {
  const auto sched = default_vehicle_schedule(Transport::kClassic);
  const LoadReport r = compute_load(sched, Transport::kClassic, BusTiming{});
  // Per transfer, from the frame lengths (classic_frame_bits: 8 B -> 160, 7 B -> 150, 6 B -> 140, 3 B ->
  // 110):
  const double raw_command = 500 * 160.0;                // 7 B payload, 1 frame
  const double imu = 500 * 3 * 160.0;                    // 19 B + CRC = 21 = 3 full frames
  const double mocap = 100 * (3 * 160.0 + 150);          // 25 + 2 = 27 = 7+7+7+6
  const double state = 50 * 5 * 160.0;                   // 33 + 2 = 35 = 5 full frames
  const double command = 10 * (3 * 160.0 + 140);         // 24 + 2 = 26 = 7+7+7+5
  const double esc_status = 4 * 20 * (2 * 160.0 + 110);  // 14 + 2 = 16 = 7+7+2
  const double node_status = 8 * 1 * 160.0;              // 8 vehicle nodes
  const double total = raw_command + imu + mocap + state + command + esc_status + node_status;
  EXPECT_DOUBLE_EQ(total, 464880.0);
  EXPECT_NEAR(r.bits_per_second, total, 1e-6);
  EXPECT_NEAR(r.utilisation, total / 1e6, 1e-12);
  EXPECT_LT(r.utilisation, kVehicleBusBudget);
  EXPECT_EQ(sched.size(), 5U + 4 + 8);
  double sum = 0;
  for (const auto& l : r.lines) sum += l.bits_per_second;
  EXPECT_NEAR(sum, r.bits_per_second, 1e-6);
}

TEST(BusLoad, FdWithBitRateSwitchIsLighter) {
  const auto classic =
      compute_load(default_vehicle_schedule(Transport::kClassic), Transport::kClassic, BusTiming{});
  const auto fd =
      compute_load(default_vehicle_schedule(Transport::kFd), Transport::kFd, BusTiming{1'000'000, 4'000'000});
  EXPECT_LT(fd.utilisation, classic.utilisation / 2);
  // Every FD transfer of the default schedule fits one frame.
  for (const auto& l : fd.lines) EXPECT_EQ(l.frames, 1U) << l.entry.type_name;
}

}  // namespace
}  // namespace hil::dronecan
