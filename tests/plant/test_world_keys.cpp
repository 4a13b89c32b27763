// The world key table (world_keys.hpp) against the loader and validate_world: every default the
// table shows is accepted, every interval it shows is the one enforced, and a mistyped key is
// answered with the closest one.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "hil/plant/world_file.hpp"
#include "hil/plant/world_keys.hpp"

using namespace hil::plant;

namespace {

std::string error_of(const std::string& text) {
  try {
    (void)parse_world(text, "w.yaml", ".");
  } catch (const WorldFileError& e) {
    return e.what();
  }
  return "";
}

// A world file that sets `key` (a table path, "walls[].ft_sensor.rate_hz") to `value`.
std::string world_setting(std::string_view key, const std::string& value) {
  std::string text, indent;
  std::string_view rest = key;
  while (true) {
    const std::size_t dot = rest.find('.');
    std::string_view part = rest.substr(0, dot);
    const bool list = part.ends_with("[]");
    if (list) part.remove_suffix(2);
    if (dot == std::string_view::npos) {
      text += indent + std::string(part) + ": " + value + "\n";
      break;
    }
    text += indent + std::string(part) + ":\n";
    indent += "  ";
    if (list) {
      // The first key of the element; a ground-station command needs its time.
      text += indent + "- " + (part == "ground_station" ? "t_s: 0\n" + indent + "  " : std::string());
      indent += "  ";
      const std::size_t d2 = rest.find('.', dot + 1);
      const std::string_view next = rest.substr(dot + 1, d2 == std::string_view::npos ? d2 : d2 - dot - 1);
      if (d2 == std::string_view::npos) {
        text += std::string(next) + ": " + value + "\n";
        break;
      }
      text += std::string(next) + ":\n";
      indent += "  ";
      rest = rest.substr(d2 + 1);
      continue;
    }
    rest = rest.substr(dot + 1);
  }
  return text;
}

std::string repeated(double v, std::string_view type) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  const int n = type == "vec3" ? 3 : type == "vec4" ? 4 : type == "vec6" ? 6 : 1;
  if (n == 1) return b;
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + std::string(b);
  return s + "]";
}

// "walls[].exponent" as the loader names it in a file with one wall: "walls[0].exponent".
std::string field_of(std::string_view key) {
  std::string s(key);
  for (std::size_t p = s.find("[]"); p != std::string::npos; p = s.find("[]")) s.replace(p, 2, "[0]");
  return s;
}

}  // namespace

TEST(WorldKeys, EveryDefaultShownIsAccepted) {
  std::size_t checked = 0;
  for (const WorldKey& k : world_keys()) {
    if (k.value == nullptr) continue;
    const std::string text = world_setting(k.key, world_key_default(k));
    EXPECT_EQ(error_of(text), "") << k.key << " = " << world_key_default(k) << "\n" << text;
    ++checked;
  }
  EXPECT_GE(checked, 60U);
}

TEST(WorldKeys, EveryIntervalShownIsTheOneEnforced) {
  std::size_t checked = 0;
  for (const WorldKey& k : world_keys()) {
    if (std::isnan(k.min)) continue;
    // Just outside each end: below an open minimum means the minimum itself.
    for (const double v :
         {k.min_open ? k.min : k.min - 1.0 - std::abs(k.min), k.max + 1.0 + std::abs(k.max)}) {
      const std::string e = error_of(world_setting(k.key, repeated(v, k.type)));
      EXPECT_NE(e.find(field_of(k.key) + ": must be in " + world_key_range(k).substr(0, 1)),
                std::string::npos)
          << k.key << " = " << v << ": " << e;
    }
    ++checked;
  }
  EXPECT_GE(checked, 40U);
  // The message states the same interval as the table.
  EXPECT_EQ(error_of("physics:\n  dt_us: 5\n"), "w.yaml:2:10: physics.dt_us: must be in [10, 100000], got 5");
  EXPECT_EQ(world_key_range(*find_world_key("physics.dt_us")), "[10, 100000]");
  EXPECT_EQ(world_key_range(*find_world_key("walls[3].stiffness_N_per_m")),
            "(0, 1e+09]; sqrt(k/m_eff) * dt <= 1 (stable at physics.dt_us)");
}

TEST(WorldKeys, TheLoaderAllowsExactlyTheTablesKeys) {
  EXPECT_EQ(world_keys_under("physics"), (std::vector<std::string_view>{"dt_us", "gravity_m_s2"}));
  EXPECT_EQ(world_keys_under("walls[2].ft_sensor").size(), 8U);
  for (const WorldKey& k : world_keys()) EXPECT_EQ(find_world_key(k.key), &k) << k.key;
  EXPECT_EQ(find_world_key("walls.stiffness"), nullptr);
  EXPECT_EQ(error_of("vehicle:\n  mass_gk: 1\n"),
            "w.yaml:2:3: vehicle.mass_gk: unknown key (did you mean 'mass_kg'?)");
  EXPECT_EQ(error_of("vehicle:\n  colour: red\n"), "w.yaml:2:3: vehicle.colour: unknown key");
}

TEST(WorldKeys, ClosestName) {
  const std::vector<std::string_view> c{"contact_force", "contact_time", "position_error"};
  EXPECT_EQ(closest_name("contact_forse", c), "contact_force");
  EXPECT_EQ(closest_name("postion_error", c), "position_error");
  EXPECT_EQ(closest_name("xyz", c), "");
  EXPECT_EQ(closest_name("", c), "");
}
