// candump logs: round trip, interoperability with can-utils, bad input.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "hil/bus/candump.hpp"

namespace hil::bus {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/" + std::to_string(getpid()) + "-" + name;
}

std::string slurp(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

CanFrame frame(uint32_t id, uint8_t flags, std::initializer_list<uint8_t> bytes, int64_t ts) {
  CanFrame f;
  f.id = id;
  f.flags = flags;
  f.len = static_cast<uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  f.timestamp_us = ts;
  return f;
}

struct Entry {
  CanFrame f;
  std::string iface;
};

std::vector<Entry> sample_frames() {
  CanFrame fd64 = frame(0x1ABCDE, CanFrame::kExtended | CanFrame::kFd | CanFrame::kBrs | CanFrame::kEsi, {},
                        1436509052249716);
  fd64.len = 64;
  for (int i = 0; i < 64; ++i) fd64.data[i] = static_cast<uint8_t>(i);
  CanFrame rtr3 = frame(0x321, CanFrame::kRtr, {}, 1436509052249718);
  rtr3.len = 3;
  return {
      {frame(0x1F334455, CanFrame::kExtended, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88},
             1436509052249713),
       "vcan0"},
      {frame(0x123, 0, {0xDE, 0xAD}, 1436509052249714), "vcan1"},
      {frame(0x7FF, CanFrame::kFd | CanFrame::kBrs, {0xAA, 0xBB}, 1436509052249715), "vcan0"},
      {fd64, "can0"},
      {frame(0x123, CanFrame::kRtr, {}, 1436509052249717), "vcan0"},
      {rtr3, "vcan0"},
      {frame(0x000, 0, {}, 1436509052249719), "vcan1"},
      {frame(0x040 | 0x004, CanFrame::kError, {0, 0x20, 0, 0, 0, 0, 0x80, 0x10}, 1436509052249720), "vcan0"},
      {frame(0x10, CanFrame::kExtended, {1}, 0), "simbus-vehicle"},
  };
}

TEST(Candump, FormatsLikeCandump) {
  char buf[kCandumpLineBuf];
  const auto frames = sample_frames();
  const char* want[] = {
      "(1436509052.249713) vcan0 1F334455#1122334455667788\n",
      "(1436509052.249714) vcan1 123#DEAD\n",
      "(1436509052.249715) vcan0 7FF##1AABB\n",
      nullptr,
      "(1436509052.249717) vcan0 123#R\n",
      "(1436509052.249718) vcan0 321#R3\n",
      "(1436509052.249719) vcan1 000#\n",
      "(1436509052.249720) vcan0 20000044#0020000000008010\n",
      "(0000000000.000000) simbus-vehicle 00000010#01\n",
  };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::size_t n = format_candump_line(frames[i].f, frames[i].iface, buf);
    ASSERT_GT(n, 0U) << i;
    if (want[i] != nullptr) {
      EXPECT_EQ(std::string(buf, n), want[i]);
    }
  }
  const std::size_t n = format_candump_line(frames[3].f, frames[3].iface, buf);
  EXPECT_EQ(std::string(buf, n).substr(0, 40), "(1436509052.249716) can0 001ABCDE##30001");
}

TEST(Candump, WriterReaderRoundTrip) {
  const std::string path = temp_path("roundtrip.log");
  const auto frames = sample_frames();
  {
    CandumpWriter w(path);
    for (const auto& e : frames) ASSERT_EQ(w.write(e.f, e.iface), Status::kOk);
    EXPECT_EQ(w.lines(), frames.size());
  }
  CandumpReader r(path);
  CandumpRecord rec;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_TRUE(r.next(rec)) << i;
    EXPECT_EQ(rec.frame, frames[i].f) << i;
    EXPECT_EQ(rec.frame.timestamp_us, frames[i].f.timestamp_us) << i;
    EXPECT_EQ(rec.iface(), frames[i].iface) << i;
    EXPECT_EQ(rec.line, i + 1);
  }
  EXPECT_FALSE(r.next(rec));
  EXPECT_EQ(r.errors(), 0U);
}

TEST(Candump, WriterRejectsWhatCannotBeWritten) {
  const std::string path = temp_path("reject.log");
  CandumpWriter w(path);
  CanFrame f = frame(0x800, 0, {}, 1);
  EXPECT_EQ(w.write(f, "vcan0"), Status::kInvalidFrame);
  f.id = 0x1;
  EXPECT_EQ(w.write(f, "a name with spaces"), Status::kInvalidFrame);
  EXPECT_EQ(w.write(f, "sixteen-chars-xx"), Status::kInvalidFrame);
  f.timestamp_us = -1;
  EXPECT_EQ(w.write(f, "vcan0"), Status::kInvalidFrame);
  EXPECT_EQ(w.rejected(), 4U);
  EXPECT_EQ(w.lines(), 0U);
  EXPECT_EQ(slurp(path), "");
}

// A writer killed at any point leaves every line it wrote complete: write(2) per line.
TEST(Candump, KilledWriterLosesNothingWritten) {
  const std::string path = temp_path("killed.log");
  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(pipefd[0]);
    CandumpWriter w(path);
    for (uint32_t i = 0; i < 1000; ++i) (void)w.write(frame(i & 0x7FF, 0, {uint8_t(i)}, i), "vcan0");
    (void)!write(pipefd[1], "x", 1);
    raise(SIGKILL);  // no destructors, no exit handlers
  }
  close(pipefd[1]);
  char c;
  ASSERT_EQ(read(pipefd[0], &c, 1), 1);
  close(pipefd[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st));
  const auto recs = read_candump_file(path);
  ASSERT_EQ(recs.size(), 1000U);
  EXPECT_EQ(recs.back().frame.timestamp_us, 999);
}

struct BadLine {
  const char* line;
  CandumpError want;
};

TEST(Candump, BadLinesHaveNamedReasons) {
  const BadLine cases[] = {
      {"1436509052.249713) vcan0 123#11", CandumpError::kBadTimestamp},
      {"(1436509052.24971) vcan0 123#11", CandumpError::kBadTimestamp},
      {"(1436509052.2497130) vcan0 123#11", CandumpError::kBadTimestamp},
      {"(14365x9052.249713) vcan0 123#11", CandumpError::kBadTimestamp},
      {"(1436509052.249713)vcan0 123#11", CandumpError::kBadTimestamp},
      {"(1436509052.249713) vcan0123456789ab 123#11", CandumpError::kBadInterface},
      {"(1436509052.249713) vcan0", CandumpError::kBadInterface},
      {"(1436509052.249713) vcan0 1234#11", CandumpError::kBadId},
      {"(1436509052.249713) vcan0 12#11", CandumpError::kBadId},
      {"(1436509052.249713) vcan0 800#11", CandumpError::kBadId},
      {"(1436509052.249713) vcan0 4FFFFFFF#11", CandumpError::kBadId},
      {"(1436509052.249713) vcan0 123#112", CandumpError::kOddHex},
      {"(1436509052.249713) vcan0 123#11.2", CandumpError::kOddHex},
      {"(1436509052.249713) vcan0 123#11G2", CandumpError::kBadHex},
      {"(1436509052.249713) vcan0 123#112233445566778899", CandumpError::kClassicTooLong},
      {"(1436509052.249713) vcan0 123#R9", CandumpError::kClassicTooLong},
      {"(1436509052.249713) vcan0 20000004#000000000000000000", CandumpError::kClassicTooLong},
      {"(1436509052.249713) vcan0 123##0112233445566778899", CandumpError::kBadFdLength},
      {"(1436509052.249713) vcan0 123##8AA", CandumpError::kBadFdFlags},
      {"(1436509052.249713) vcan0 123##", CandumpError::kBadFdFlags},
      {"(1436509052.249713) vcan0 20000004##0AA", CandumpError::kBadFdFlags},
      {"(1436509052.249713) vcan0 20000004#R", CandumpError::kBadRtr},
      {"(1436509052.249713) vcan0 123#11 X", CandumpError::kGarbage},
      {"(1436509052.249713) vcan0 123#11 R extra", CandumpError::kGarbage},
      {"(1436509052.249713) vcan0 hello world", CandumpError::kGarbage},
      {"(1436509052.249713) vcan0 123#R garbage", CandumpError::kGarbage},
  };
  CandumpRecord rec;
  for (const auto& c : cases) EXPECT_EQ(parse_candump_line(c.line, rec), c.want) << c.line;
  const std::string nul("(1436509052.249713) vcan0 123#11\0", 34);
  EXPECT_EQ(parse_candump_line(nul, rec), CandumpError::kGarbage);
  EXPECT_EQ(parse_candump_line(std::string(300, 'A'), rec), CandumpError::kLineTooLong);
  // FD with 65 bytes
  std::string fd65 = "(1.000000) vcan0 123##0";
  for (int i = 0; i < 65; ++i) fd65 += "AB";
  EXPECT_EQ(parse_candump_line(fd65, rec), CandumpError::kBadFdLength);
  // Accepted variants: lowercase, '.' separators, CRLF, direction token, FD length 64.
  EXPECT_EQ(parse_candump_line("(1436509052.249713) vcan0 1f334455#11.22.aa\r", rec), CandumpError::kNone);
  EXPECT_EQ(rec.frame, frame(0x1F334455, CanFrame::kExtended, {0x11, 0x22, 0xAA}, 0));
  EXPECT_EQ(parse_candump_line("(1.000000) can0 123#11 T", rec), CandumpError::kNone);
  EXPECT_EQ(rec.direction, 'T');
}

TEST(Candump, StrictReaderThrowsFileLineReason) {
  const std::string path = temp_path("strict.log");
  spit(path, "(1436509052.249713) vcan0 123#11\n\n(1436509052.249714) vcan0 123#112\n");
  CandumpReader r(path, CandumpReader::Mode::kStrict);
  CandumpRecord rec;
  ASSERT_TRUE(r.next(rec));
  try {
    r.next(rec);
    FAIL() << "no error";
  } catch (const CandumpParseError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3: odd number of hex digits in the data");
    EXPECT_EQ(e.line(), 3U);
  }
}

TEST(Candump, LenientReaderCountsAndSkips) {
  const std::string path = temp_path("lenient.log");
  std::string text = "(1436509052.249713) vcan0 123#11\n";
  text += std::string(5000, 'x') + "\n";                         // over-long line
  text += "(1436509052.249714) vcan0 123#112233445566778899\n";  // DLC > 8 on classic
  text += std::string("\x01\x02\0\xFF garbage\n", 13);           // binary garbage
  text += "(1436509052.249715) vcan0 124#22\n";
  text += "(1436509052.249716) vcan0 125#3";  // truncated last line
  spit(path, text);
  CandumpReader r(path, CandumpReader::Mode::kLenient);
  CandumpRecord rec;
  ASSERT_TRUE(r.next(rec));
  EXPECT_EQ(rec.frame.id, 0x123U);
  ASSERT_TRUE(r.next(rec));
  EXPECT_EQ(rec.frame.id, 0x124U);
  EXPECT_EQ(rec.line, 5U);
  EXPECT_FALSE(r.next(rec));
  EXPECT_EQ(r.errors(), 4U);
  EXPECT_EQ(r.errors(CandumpError::kLineTooLong), 1U);
  EXPECT_EQ(r.errors(CandumpError::kClassicTooLong), 1U);
  EXPECT_EQ(r.errors(CandumpError::kOddHex), 1U);
  ASSERT_EQ(r.messages().size(), 4U);
  EXPECT_EQ(r.messages()[0], path + ":2: line too long");
  EXPECT_EQ(r.messages()[3], path + ":6: odd number of hex digits in the data");
}

// The reader works through its file in blocks: lines that straddle blocks, a line longer than a
// block (skipped as too long, the next line read), and a last line without a newline.
TEST(Candump, ReaderAcrossBlocksAndAVeryLongLine) {
  const std::string path = temp_path("blocks.log");
  std::string text;
  std::vector<uint32_t> ids;
  for (uint32_t i = 0; i < 30000; ++i) {  // about 1 MB: many 64 KiB blocks
    char line[96];
    std::snprintf(line, sizeof line, "(%u.%06u) vcan0 %08X#%02X%02X%s\n", 1000 + i / 1000, (i % 1000) * 1000,
                  i & 0x1FFFFFFF, i & 0xFF, (i >> 8) & 0xFF, i % 7 == 0 ? "1122334455" : "");
    text += line;
    ids.push_back(i);
    if (i == 12345) text += std::string(200 * 1024, 'y') + "\n";  // longer than a block
  }
  text += "(2000.000000) vcan0 7FF#AB";  // no newline at the end
  spit(path, text);
  CandumpReader r(path, CandumpReader::Mode::kLenient);
  CandumpRecord rec;
  std::size_t k = 0;
  while (r.next(rec)) {
    if (k < ids.size()) {
      ASSERT_EQ(rec.frame.id, ids[k]) << "record " << k;
      ASSERT_EQ(rec.line, k + 1 + (k > 12345 ? 1 : 0));
    }
    ++k;
  }
  EXPECT_EQ(k, ids.size() + 1);
  EXPECT_EQ(rec.frame.id, 0x7FFU);
  EXPECT_EQ(rec.frame.len, 1U);
  EXPECT_EQ(r.errors(), 1U);
  EXPECT_EQ(r.errors(CandumpError::kLineTooLong), 1U);
  ASSERT_EQ(r.messages().size(), 1U);
  EXPECT_EQ(r.messages()[0], path + ":12347: line too long");
  EXPECT_EQ(r.line(), ids.size() + 2);
}

// Random bytes and mutated lines never crash the parser; what it accepts, it writes back the same.
TEST(Candump, MutatedLinesNeverCrashAndRoundTrip) {
  std::mt19937 rng(12345);
  const std::string seeds[] = {"(1436509052.249713) vcan0 1F334455#1122334455667788",
                               "(1436509052.249715) vcan0 7FF##1AABB", "(0000000001.000000) can1 123#R3",
                               "(1436509052.249720) vcan0 20000044#0020000000008010"};
  const char alphabet[] = "0123456789ABCDEFabcdef#R.() \r\n\t\x01xyz";
  CandumpRecord rec, again;
  char buf[kCandumpLineBuf];
  int accepted = 0;
  for (int it = 0; it < 20000; ++it) {
    std::string s = seeds[rng() % 4];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t pos = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[pos] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: s.erase(pos, 1); break;
        default: s.insert(pos, 1, alphabet[rng() % (sizeof alphabet - 1)]);
      }
    }
    if (parse_candump_line(s, rec) != CandumpError::kNone) continue;
    ++accepted;
    const std::size_t n = format_candump_line(rec.frame, rec.iface(), buf);
    ASSERT_GT(n, 0U) << s;
    ASSERT_EQ(parse_candump_line(std::string_view(buf, n - 1), again), CandumpError::kNone) << s;
    EXPECT_EQ(again.frame, rec.frame) << s;
    EXPECT_EQ(again.frame.timestamp_us, rec.frame.timestamp_us) << s;
    EXPECT_EQ(again.iface(), rec.iface()) << s;
  }
  EXPECT_GT(accepted, 100);
}

// ---- interoperability with can-utils ---------------------------------------------------------

std::string find_tool(const char* name) {
  for (const char* dir : {"/usr/bin", "/usr/local/bin", "/bin"}) {
    const std::string p = std::string(dir) + "/" + name;
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  pclose(p);
  return out;
}

TEST(CandumpInterop, Log2longReadsOurLogs) {
  const std::string tool = find_tool("log2long");
  ASSERT_FALSE(tool.empty()) << "can-utils' log2long is not installed: install the Debian package can-utils "
                                "(./hil test installs it)";
  const std::string path = temp_path("ours.log");
  {
    CandumpWriter w(path);
    for (const auto& e : sample_frames()) ASSERT_EQ(w.write(e.f, e.iface), Status::kOk);
  }
  const std::string out = run(tool + " < " + path + " 2>/dev/null");
  std::vector<std::string> lines;
  std::stringstream ss(out);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), sample_frames().size()) << out;
  auto has = [&](std::size_t i, const char* what) {
    EXPECT_NE(lines[i].find(what), std::string::npos)
        << "line " << i << ": '" << lines[i] << "' lacks '" << what << "'";
  };
  has(0, "(1436509052.249713)");
  has(0, "vcan0");
  has(0, "1F334455");
  has(0, "[8]  11 22 33 44 55 66 77 88");
  has(1, "vcan1");
  has(1, "123");
  has(1, "DE AD");
  has(2, "7FF");
  has(2, "[02]  AA BB");
  has(3, "001ABCDE");
  has(3, "[64]  00 01 02 03");
  has(4, "remote request");
  has(7, "20000044");
  has(7, "ERRORFRAME");
  has(8, "simbus-vehicle");
}

TEST(CandumpInterop, ReadsLogsMadeByAsc2log) {
  const std::string tool = find_tool("asc2log");
  ASSERT_FALSE(tool.empty()) << "can-utils' asc2log is not installed: install the Debian package can-utils "
                                "(./hil test installs it)";
  const std::string asc = temp_path("in.asc"), log = temp_path("from_asc.log");
  spit(asc,
       "date Sam Sep 30 15:06:13.191 2017\n"
       "base hex  timestamps absolute\n"
       "internal events logged\n"
       "// version 9.0.0\n"
       "Begin Triggerblock Sam Sep 30 15:06:13.191 2017\n"
       "   0.000000 Start of measurement\n"
       "   0.002367 1  123             Rx   d 8 11 22 33 44 55 66 77 88\n"
       "   0.012367 2  1F334455x       Tx   d 2 AB CD\n"
       "   0.022367 1  321             Rx   r\n"
       "End TriggerBlock\n");
  run(tool + " -I " + asc + " -O " + log + " 2>/dev/null");
  const auto recs = read_candump_file(log);
  ASSERT_EQ(recs.size(), 3U) << slurp(log);
  EXPECT_EQ(recs[0].iface(), "can0");
  EXPECT_EQ(recs[0].frame, frame(0x123, 0, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}, 0));
  EXPECT_EQ(recs[1].iface(), "can1");
  EXPECT_EQ(recs[1].frame, frame(0x1F334455, CanFrame::kExtended, {0xAB, 0xCD}, 0));
  EXPECT_EQ(recs[2].frame, frame(0x321, CanFrame::kRtr, {}, 0));
  EXPECT_EQ(recs[1].frame.timestamp_us - recs[0].frame.timestamp_us, 10'000);
  EXPECT_EQ(recs[2].frame.timestamp_us - recs[1].frame.timestamp_us, 10'000);
}

TEST(CandumpInterop, ReadsAHandWrittenCandumpLog) {
  const std::string path = temp_path("hand.log");
  spit(path,
       "(1436509052.249713) vcan0 1F334455#1122334455667788\n"
       "(1436509052.250000) vcan1 123##2DEADBEEF\n"
       "(1436509053.000001) vcan0 5A1#R\n"
       "(1436509053.000002) vcan0 20000080#0000000000000000\n");
  const auto recs = read_candump_file(path);
  ASSERT_EQ(recs.size(), 4U);
  EXPECT_EQ(recs[0].frame,
            frame(0x1F334455, CanFrame::kExtended, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88}, 0));
  EXPECT_EQ(recs[0].frame.timestamp_us, 1436509052249713);
  EXPECT_EQ(recs[1].iface(), "vcan1");
  EXPECT_EQ(recs[1].frame, frame(0x123, CanFrame::kFd | CanFrame::kEsi, {0xDE, 0xAD, 0xBE, 0xEF}, 0));
  EXPECT_EQ(recs[2].frame, frame(0x5A1, CanFrame::kRtr, {}, 0));
  EXPECT_TRUE(recs[3].frame.error());
  EXPECT_EQ(recs[3].frame.id, 0x80U);
  EXPECT_EQ(recs[3].frame.timestamp_us, 1436509053000002);
}

}  // namespace
}  // namespace hil::bus

// A log in simulated time (first record within 10^8 s after the simulated epoch, 10^9 s) is read
// back in simulated time; a log of real captures, or of small times, keeps its timestamps.
TEST(CandumpReader, SimulatedEpochIsSubtracted) {
  auto read_times = [](const std::string& name, const std::string& text) {
    const std::string path = hil::bus::temp_path(name);
    std::ofstream(path) << text;
    hil::bus::CandumpReader r(path);
    hil::bus::CandumpRecord rec;
    std::vector<int64_t> t;
    while (r.next(rec)) t.push_back(rec.frame.timestamp_us);
    t.push_back(r.time_base_us());
    return t;
  };
  EXPECT_EQ(read_times("sim.log", "(1000000000.000000) v 123#\n(1000000012.345678) v 123#01\n"),
            (std::vector<int64_t>{0, 12'345'678, 1'000'000'000'000'000}));
  EXPECT_EQ(read_times("real.log", "(1436509052.249713) vcan0 123#\n(1436509053.000001) vcan0 123#\n"),
            (std::vector<int64_t>{1'436'509'052'249'713, 1'436'509'053'000'001, 0}));
  EXPECT_EQ(read_times("small.log", "(0.000000) v 123#\n(1.500000) v 123#\n"),
            (std::vector<int64_t>{0, 1'500'000, 0}));
  // The span's end is exclusive: 10^9 + 10^8 s is a real time.
  EXPECT_EQ(read_times("edge.log", "(1100000000.000000) v 123#\n"),
            (std::vector<int64_t>{1'100'000'000'000'000, 0}));
  static_assert(hil::bus::in_simulated_epoch(hil::bus::kSimulatedEpochUs));
  static_assert(!hil::bus::in_simulated_epoch(hil::bus::kSimulatedEpochUs - 1));
}
