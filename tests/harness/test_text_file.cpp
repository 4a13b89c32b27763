// Unit tests of harness/src/text_file: the atomic writer every run and sweep file goes through, and
// the XML escaping of junit.xml.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "text_file.hpp"

namespace fs = std::filesystem;
using hil::harness::write_file_atomically;
using hil::harness::xml_escape;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path fresh_dir(const char* tag) {
  const fs::path d =
      fs::temp_directory_path() / (std::string("hil-textfile-") + tag + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(TextFile, WritesReplacesAndLeavesNoTemporary) {
  const fs::path d = fresh_dir("w");
  const std::string p = (d / "a.txt").string();
  write_file_atomically(p, std::string("first\0binary\n", 13));
  EXPECT_EQ(slurp(p), std::string("first\0binary\n", 13));
  write_file_atomically(p, "second");
  EXPECT_EQ(slurp(p), "second");
  EXPECT_FALSE(fs::exists(p + ".tmp"));
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 1);
  fs::remove_all(d);
}

TEST(TextFile, AnUnwritablePlaceThrowsNamingTheFileAndKeepsTheOldOne) {
  const fs::path d = fresh_dir("u");
  const std::string missing = (d / "no-such-dir" / "x.json").string();
  try {
    write_file_atomically(missing, "x");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-dir/x.json"), std::string::npos) << e.what();
  }
  // A directory in the way of the rename: the old content (here: the directory) stays, no temporary.
  const fs::path blocker = d / "taken";
  fs::create_directories(blocker / "inside");
  EXPECT_THROW(write_file_atomically(blocker.string(), "y"), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(blocker / "inside"));
  EXPECT_FALSE(fs::exists(blocker.string() + ".tmp"));
  fs::remove_all(d);
}

TEST(TextFile, XmlEscapeEscapesMarkupAndDropsControlCharacters) {
  EXPECT_EQ(xml_escape(R"(a<b>&"c"'d')"), "a&lt;b&gt;&amp;&quot;c&quot;&apos;d&apos;");
  EXPECT_EQ(xml_escape("line1\nline2\tend"), "line1\nline2\tend");
  EXPECT_EQ(xml_escape(std::string("x\x01y\x1fz\0w", 7)), "xyzw");
  EXPECT_EQ(xml_escape("µ 0.5 N ≤ 1"), "µ 0.5 N ≤ 1");  // UTF-8 passes through
  EXPECT_EQ(xml_escape(""), "");
}

}  // namespace
