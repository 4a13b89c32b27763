#include <gtest/gtest.h>

#include "hil/bus/can_frame.hpp"

using hil::bus::CanFrame;
using hil::bus::FrameError;

TEST(CanFrame, ValidatesIdentifierRanges) {
  CanFrame f;
  f.id = 0x7FF;
  EXPECT_EQ(validate(f), FrameError::kNone);
  f.id = 0x800;
  EXPECT_EQ(validate(f), FrameError::kStdIdTooLarge);
  f.flags = CanFrame::kExtended;
  EXPECT_EQ(validate(f), FrameError::kNone);
  f.id = 0x20000000;
  EXPECT_EQ(validate(f), FrameError::kExtIdTooLarge);
}

TEST(CanFrame, ValidatesLengthsAndFlags) {
  CanFrame f;
  f.len = 9;
  EXPECT_EQ(validate(f), FrameError::kClassicTooLong);
  f.flags = CanFrame::kFd;
  EXPECT_EQ(validate(f), FrameError::kFdBadLength);
  f.len = 12;
  EXPECT_EQ(validate(f), FrameError::kNone);
  f.flags |= CanFrame::kRtr;
  EXPECT_EQ(validate(f), FrameError::kFdWithRtr);
  f = CanFrame{};
  f.flags = CanFrame::kBrs;
  EXPECT_EQ(validate(f), FrameError::kFdFlagsOnClassic);
  f.flags = 0x80;
  EXPECT_EQ(validate(f), FrameError::kUnknownFlags);
}

TEST(CanFrame, FdLengthTable) {
  // ISO 11898-1:2015 DLC table for CAN FD.
  const std::size_t expected[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (uint8_t dlc = 0; dlc < 16; ++dlc) {
    EXPECT_EQ(hil::bus::fd_dlc_to_len(dlc), expected[dlc]);
    EXPECT_EQ(hil::bus::fd_len_to_dlc(expected[dlc]), dlc);
    EXPECT_TRUE(hil::bus::is_valid_fd_len(expected[dlc]));
  }
  EXPECT_FALSE(hil::bus::is_valid_fd_len(9));
  EXPECT_EQ(hil::bus::fd_round_up_len(9), 12U);
  EXPECT_EQ(hil::bus::fd_round_up_len(33), 48U);
  EXPECT_EQ(hil::bus::fd_round_up_len(64), 64U);
}

TEST(CanFrame, EqualityIgnoresBytesBeyondLengthAndTimestamp) {
  const uint8_t bytes[] = {1, 2, 3};
  CanFrame a = CanFrame::make_ext(0x1801550A, bytes);
  CanFrame b = a;
  b.data[5] = 0xAA;
  b.timestamp_us = 42;
  EXPECT_EQ(a, b);
  b.data[2] = 4;
  EXPECT_FALSE(a == b);
}

TEST(CanFrame, TextForm) {
  const uint8_t bytes[] = {0x39, 0x30, 0x00, 0x00, 0x00, 0x00, 0x00, 0xC0};
  EXPECT_EQ(to_string(CanFrame::make_ext(0x1801550A, bytes)), "1801550A#39300000000000C0");
  CanFrame fd = CanFrame::make_ext(0x123, bytes, true);
  fd.flags = CanFrame::kFd | CanFrame::kBrs;
  fd.len = 2;
  EXPECT_EQ(to_string(fd), "123##13930");
}
