// hil_input: bounded reads of regular files only, decimal numbers in range, YAML as one document
// with the marks errors are reported at.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <vector>

#include "hil/input/input_file.hpp"
#include "hil/input/numbers.hpp"
#include "hil/input/yaml_document.hpp"

namespace fs = std::filesystem;
using namespace hil::input;

namespace {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/hil-input-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name, const std::string& text) const {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

 private:
  std::string dir_;
};

std::string error_of(const std::string& path, std::size_t limit = 1024) {
  try {
    (void)read_input_file(path, limit, "test file");
  } catch (const InputFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(InputFile, ReadsARegularFileWhole) {
  TempDir d;
  const std::string p = d.file("a.yaml", "name: x\n");
  EXPECT_EQ(read_input_file(p, 1024, "test file"), "name: x\n");
  // Through a symbolic link: what it names is a regular file.
  ASSERT_EQ(::symlink(p.c_str(), d.path("link").c_str()), 0);
  EXPECT_EQ(read_input_file(d.path("link"), 1024, "test file"), "name: x\n");
}

TEST(InputFile, RefusesAFifoAtOnceWithoutWaitingForAWriter) {
  TempDir d;
  ASSERT_EQ(::mkfifo(d.path("fifo").c_str(), 0600), 0);
  // A blocking open of a FIFO would wait for a writer forever: the read must come back at once.
  auto f = std::async(std::launch::async, [&] { return error_of(d.path("fifo")); });
  ASSERT_EQ(f.wait_for(std::chrono::seconds(5)), std::future_status::ready) << "the read blocked on the FIFO";
  EXPECT_EQ(f.get(), d.path("fifo") + ": not a regular file (a FIFO): the test file must be a regular file");
  // Nor through a link to it.
  ASSERT_EQ(::symlink(d.path("fifo").c_str(), d.path("link").c_str()), 0);
  EXPECT_NE(error_of(d.path("link")).find("not a regular file (a FIFO)"), std::string::npos);
}

TEST(InputFile, RefusesDevicesAndFolders) {
  EXPECT_EQ(error_of("/dev/zero"),
            "/dev/zero: not a regular file (a character device): the test file must be a regular file");
  EXPECT_EQ(error_of("/dev/null"),
            "/dev/null: not a regular file (a character device): the test file must be a regular file");
  TempDir d;
  EXPECT_EQ(error_of(d.path("")).find("not a regular file (a folder)") != std::string::npos, true);
  EXPECT_NE(error_of(d.path("missing")).find("cannot open the test file: No such file or directory"),
            std::string::npos);
  EXPECT_EQ(error_of(""), "test file: empty file name");
}

TEST(InputFile, RefusesAFileOverItsLimitBeforeReadingIt) {
  TempDir d;
  const std::string p = d.file("big", std::string(1025, 'x'));
  EXPECT_EQ(error_of(p, 1024),
            p + ": 1025 bytes, more than the 1 KiB a test file may have (docs/bad-input.md)");
  EXPECT_EQ(read_input_file(p, 1025, "test file").size(), 1025U);
  // The documented limits.
  EXPECT_EQ(kYamlFileMaxBytes, 1024U * 1024U);
  EXPECT_EQ(kCsvFileMaxBytes, 4U * 1024U * 1024U);
}

TEST(InputFile, AFileWhoseSizeIsUnknownIsStillCutAtTheLimit) {
  // /proc files report size 0 and have content: the read must stop at the limit.
  EXPECT_NE(error_of("/proc/self/maps", 16).find("more than the 16 bytes"), std::string::npos);
  EXPECT_FALSE(read_input_file("/proc/self/status", 1 << 20, "test file").empty());
}

TEST(Numbers, RealsAreDecimalAndFinite) {
  double v = 0;
  for (const auto& [text, want] : std::initializer_list<std::pair<const char*, double>>{{"1", 1.0},
                                                                                        {"-0.5", -0.5},
                                                                                        {".5", 0.5},
                                                                                        {"2e-3", 2e-3},
                                                                                        {"+3", 3.0},
                                                                                        {"1.", 1.0},
                                                                                        {"1E2", 100.0}}) {
    ASSERT_EQ(parse_real(text, v), NumberError::kNone) << text;
    EXPECT_EQ(v, want) << text;
  }
  for (const char* bad : {"0x1p1", "0x10", "inf", "-inf", "nan", ".inf", ".nan", "", "-", "1e", "0o17",
                          "1_000", " 1", "1 ", "--1", "1,5", "e5", "0b1"})
    EXPECT_EQ(parse_real(bad, v), NumberError::kSyntax) << bad;
  EXPECT_EQ(parse_real("1e999", v), NumberError::kRange);
  EXPECT_EQ(parse_real("-1e999", v), NumberError::kRange);
}

TEST(Numbers, IntegersAndSeedsNeverWrap) {
  int64_t i = 0;
  uint64_t u = 0;
  EXPECT_EQ(parse_int64("-9223372036854775808", i), NumberError::kNone);
  EXPECT_EQ(i, INT64_MIN);
  EXPECT_EQ(parse_int64("9223372036854775808", i), NumberError::kRange);
  EXPECT_EQ(parse_int64("1e3", i), NumberError::kSyntax);
  EXPECT_EQ(parse_int64("0x10", i), NumberError::kSyntax);
  EXPECT_EQ(parse_uint64("18446744073709551615", u), NumberError::kNone);
  EXPECT_EQ(u, UINT64_MAX);
  EXPECT_EQ(parse_uint64("18446744073709551616", u), NumberError::kRange);
  EXPECT_EQ(parse_uint64("-1", u), NumberError::kRange);
  EXPECT_EQ(parse_uint64("-0", u), NumberError::kNone);
  EXPECT_EQ(u, 0U);
  EXPECT_EQ(parse_seed("42", "--seed"), 42U);
  try {
    (void)parse_seed("-1", "--seed");
    ADD_FAILURE() << "-1 was taken as a seed";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--seed: '-1' is out of range (a seed is 0 .. 18446744073709551615)");
  }
  EXPECT_THROW((void)parse_seed("18446744073709551616", "--seed"), std::invalid_argument);
  EXPECT_THROW((void)parse_seed("1.5", "--seed"), std::invalid_argument);
}

namespace {
std::string yaml_error(const std::string& text) {
  try {
    (void)load_yaml_document(text, "f.yaml");
  } catch (const YamlDocumentError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(YamlDocument, AcceptsWhatYamlAllowsInOneDocument) {
  EXPECT_EQ(load_yaml_document("{name: x, duration_s: 2, walls: [{k: 3}]}", "f")["walls"][0]["k"].Scalar(),
            "3");
  EXPECT_EQ(load_yaml_document("\xEF\xBB\xBFname: x\n", "f")["name"].Scalar(), "x");
  const YAML::Node a = load_yaml_document("a: &v [1, 2]\nb: *v\n", "f");
  EXPECT_EQ(a["b"][1].Scalar(), "2");
  EXPECT_EQ(load_yaml_document("---\na: 1\n...\n", "f")["a"].Scalar(), "1");
  EXPECT_TRUE(load_yaml_document("", "f").IsNull());
  EXPECT_TRUE(load_yaml_document("# only a comment\n", "f").IsNull());
}

TEST(YamlDocument, RefusesASecondDocumentAtItsStart) {
  const std::string msg =
      ": a second YAML document: this file holds one document (remove the '---' and what follows, or put it "
      "in "
      "a file of its own)";
  EXPECT_EQ(yaml_error("a: 1\n---\nb: 2\n"), "f.yaml:2:1" + msg);
  EXPECT_EQ(yaml_error("a: 1\n---\n"), "f.yaml:2:1" + msg);
  EXPECT_EQ(yaml_error("a: 1\n...\n---\nb: 1\n"), "f.yaml:3:1" + msg);
  EXPECT_EQ(yaml_error("{a: 1}\n--- {b: 1}\n"), "f.yaml:2:1" + msg);
  EXPECT_EQ(yaml_error("a: [1\n").rfind("f.yaml:2:1: YAML syntax error: ", 0), 0U);
  // After "..." a document may start bare (no "---"): still a second document, at its first line.
  EXPECT_EQ(yaml_error("a: 1\n...\nb: 1\n"), "f.yaml:3:1" + msg);
  EXPECT_EQ(yaml_error("a: 1\n...\n\n# c\n  b: 1\n"), "f.yaml:5:3" + msg);
}

TEST(YamlDocument, AStrayTokenIsASyntaxErrorNotAHang) {
  // yaml-cpp's LoadAll loops forever on these (a null document per turn, allocating); the loader
  // asks its parser for two documents at most. Each must come back at once, as an error.
  auto f = std::async(std::launch::async, [] {
    return std::vector<std::string>{yaml_error(","), yaml_error(", {s\n  :\n"),
                                    yaml_error("name: x\n, 0]\n")};
  });
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready) << "the loader hung";
  const auto e = f.get();
  EXPECT_EQ(e[0], "f.yaml:1:1: YAML syntax error: unexpected ',' (it starts no value here)");
  EXPECT_EQ(e[1], "f.yaml:1:1: YAML syntax error: unexpected ',' (it starts no value here)");
  EXPECT_EQ(e[2].rfind("f.yaml:2:1: YAML syntax error", 0), 0U) << e[2];
}

TEST(YamlDocument, TooDeepANestingIsASyntaxErrorNotACrash) {
  const std::string deep = std::string(5000, '[') + std::string(5000, ']');
  EXPECT_NE(yaml_error(deep).find("YAML syntax error"), std::string::npos);
}

TEST(YamlDocument, ErrorsAboutAValueAreReportedAtItsKeyWhenEmptyOrAnAlias) {
  const YAML::Node n = load_yaml_document("a: &x 1\nb:\n\nc: *x\nd: 2\n", "f");
  std::vector<std::pair<YAML::Node, YAML::Node>> kv;
  for (const auto& e : n) kv.emplace_back(e.first, e.second);
  ASSERT_EQ(kv.size(), 4U);
  // An empty value: yaml-cpp marks it at the next token (line 4); reported at its key, line 2.
  EXPECT_EQ(kv[1].second.Mark().line, 3);
  EXPECT_EQ(value_mark(kv[1].first, kv[1].second).line, 1);
  // An alias: its node is the anchored one (line 1); reported where it is used, line 4.
  EXPECT_EQ(kv[2].second.Mark().line, 0);
  EXPECT_EQ(value_mark(kv[2].first, kv[2].second).line, 3);
  // A plain value: at the value.
  EXPECT_EQ(value_mark(kv[3].first, kv[3].second).line, 4);
  EXPECT_EQ(value_mark(kv[3].first, kv[3].second).column, 3);
}
