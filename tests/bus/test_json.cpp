// hil/json/json.hpp: the layout, the numbers, the non-finite values and the parse errors of the
// project's JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "hil/json/json.hpp"

namespace {

using hil::json::Json;

TEST(Json, TextKeepsKeyOrderEscapesAndEndsWithANewline) {
  Json j = Json::object();
  j["z"] = "x\ny\"\x01";
  j["a"] = Json::array({1, 2});
  j["e"] = Json::object();
  EXPECT_EQ(hil::json::text(j),
            "{\n  \"z\": \"x\\ny\\\"\\u0001\",\n  \"a\": [\n    1,\n    2\n  ],\n  \"e\": {}\n}\n");
  EXPECT_EQ(hil::json::text_line(j), "{\"z\":\"x\\ny\\\"\\u0001\",\"a\":[1,2],\"e\":{}}");
}

TEST(Json, IntegersStayIntegersAndDoublesReadBackExactly) {
  Json j = Json::object();
  j["i"] = int64_t{-7};
  j["u"] = std::numeric_limits<uint64_t>::max();
  j["two"] = 2.0;
  EXPECT_EQ(hil::json::text_line(j), "{\"i\":-7,\"u\":18446744073709551615,\"two\":2.0}");
  // integral_numbers(): a whole double as an integer, as printf's "%g" writes it (1e+06 stays a double).
  Json d = Json::array({2.0, -3.0, 0.0, 1234567.0, 100000.0, 1e6, 2.5e7, 0.5, 1e300});
  hil::json::integral_numbers(d);
  EXPECT_EQ(
      hil::json::text(d),
      "[\n  2,\n  -3,\n  0,\n  1234567,\n  100000,\n  1000000.0,\n  25000000.0,\n  0.5,\n  1e+300\n]\n");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int k = 0; k < 10000; ++k) {
    const double v = std::ldexp(mantissa(rng), exponent(rng));
    const Json back = hil::json::parse(hil::json::text(Json(v)), "x.json");
    ASSERT_EQ(back.get<double>(), v) << hil::json::text(Json(v));
  }
}

TEST(Json, NonFiniteNumbersAreNull) {
  Json j = Json::array({std::nan(""), std::numeric_limits<double>::infinity(), -HUGE_VAL});
  EXPECT_EQ(hil::json::text_line(j), "[null,null,null]");
}

TEST(Json, BytesThatAreNotUtf8AreReplacedNotThrown) {
  const Json j = std::string(
      "a\xff"
      "b");
  EXPECT_EQ(hil::json::text_line(j),
            "\"a\xef\xbf\xbd"
            "b\"");
  EXPECT_EQ(hil::json::text_line(Json("\xc3\xa9"), true), "\"\\u00e9\"");
}

TEST(Json, RoundedIsWhatPrintfPrints) {
  EXPECT_EQ(hil::json::rounded(0.123456, "%.4f"), 0.1235);
  EXPECT_EQ(hil::json::rounded(1.0 / 3.0, "%.6g"), 0.333333);
  EXPECT_TRUE(std::isnan(hil::json::rounded(std::nan(""), "%.6g")));
}

TEST(Json, ParseErrorsNameFileLineAndColumn) {
  try {
    (void)hil::json::parse("{\n  \"a\": 1,\n  \"b\": tru, \"c\": 2\n}\n", "result.json");
    FAIL() << "no error";
  } catch (const hil::json::JsonError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("result.json:3:", 0), 0u) << m;
    EXPECT_NE(m.find("not JSON: "), std::string::npos) << m;
    EXPECT_EQ(m.find("json.exception"), std::string::npos) << m;
  }
  EXPECT_THROW((void)hil::json::parse("", "empty.json"), hil::json::JsonError);
  EXPECT_THROW((void)hil::json::parse("{} {}", "two.json"), hil::json::JsonError);
  EXPECT_EQ(hil::json::parse(" {\"k\": [1, 2.5]} ", "ok.json")["k"][1], 2.5);
}

}  // namespace
