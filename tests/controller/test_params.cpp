// The parameter table and its YAML loader: the table is consistent, the Pelican file loads, and
// every kind of error names file:line:column and the key.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "hil/control/params_yaml.hpp"

using namespace hil::control;

namespace {

std::string error_of(const std::string& text) {
  try {
    (void)load_params_text(text, "test.yaml");
  } catch (const ParamsError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Params, TableIsConsistent) {
  std::set<std::string_view> keys;
  for (const ParamSpec& s : param_table()) {
    EXPECT_TRUE(keys.insert(s.key).second) << "duplicate key " << s.key;
    EXPECT_LE(s.min, s.default_value) << s.key;
    EXPECT_LE(s.default_value, s.max) << s.key;
    EXPECT_FALSE(s.meaning.empty()) << s.key;
    EXPECT_FALSE(s.unit.empty()) << s.key;
    EXPECT_EQ(&spec(s.id), &s);
  }
  EXPECT_EQ(keys.size(), kParamCount);
  EXPECT_NO_THROW((void)make_config(ParamValues{}));
  const std::string text = params_table_text();
  for (const ParamSpec& s : param_table())
    EXPECT_NE(text.find(std::string(s.key)), std::string::npos) << s.key;
}

TEST(Params, PelicanFileLoadsWithThePresetNumbers) {
  const ParamValues v = load_params_file(std::string(HIL_SOURCE_DIR) + "/controller/params/pelican.yaml");
  // The file spells out the table's defaults, every one of them ...
  const ParamValues defaults;
  for (const ParamSpec& s : param_table()) EXPECT_EQ(v.get(s.id), defaults.get(s.id)) << s.key;
  // ... and the vehicle's are the shared preset's (the plant's numbers: tests/plant/test_world_file).
  namespace pr = hil::preset;
  EXPECT_EQ(v.get(ParamId::vehicle_mass), pr::kMass_kg);
  EXPECT_EQ(v.get(ParamId::vehicle_gravity), pr::kGravity_m_s2);
  EXPECT_EQ(v.get(ParamId::vehicle_ixx), pr::kInertia_kg_m2[0]);
  EXPECT_EQ(v.get(ParamId::vehicle_iyy), pr::kInertia_kg_m2[1]);
  EXPECT_EQ(v.get(ParamId::vehicle_izz), pr::kInertia_kg_m2[2]);
  EXPECT_EQ(v.get(ParamId::rotor_k_f), pr::kThrustConstant);
  EXPECT_DOUBLE_EQ(v.get(ParamId::rotor_k_m), pr::kDragTorqueConstant);
  EXPECT_EQ(v.get(ParamId::rotor_omega_max), pr::kOmegaMax_rad_s);
  EXPECT_EQ(v.get(ParamId::rotor0_x), pr::kArmLength_m);
  EXPECT_EQ(v.get(ParamId::rotor1_y), pr::kArmLength_m);
  EXPECT_EQ(v.get(ParamId::rotor2_x), -pr::kArmLength_m);
  EXPECT_EQ(v.get(ParamId::rotor3_y), -pr::kArmLength_m);
  EXPECT_EQ(v.get(ParamId::rotor0_spin), pr::kRotorSpin[0]);
  EXPECT_EQ(v.get(ParamId::rotor1_spin), pr::kRotorSpin[1]);
  EXPECT_EQ(v.get(ParamId::rotor2_spin), pr::kRotorSpin[2]);
  EXPECT_EQ(v.get(ParamId::rotor3_spin), pr::kRotorSpin[3]);
  EXPECT_EQ(v.get(ParamId::vehicle_contact_x), pr::kProbe_B_m[0]);
  EXPECT_EQ(v.get(ParamId::vehicle_contact_y), pr::kProbe_B_m[1]);
  EXPECT_EQ(v.get(ParamId::vehicle_contact_z), pr::kProbe_B_m[2]);
  EXPECT_DOUBLE_EQ(v.get(ParamId::vehicle_gravity), 9.80665);  // standard gravity, written here
  EXPECT_DOUBLE_EQ(v.get(ParamId::nodes_esc_base), 20.0);
  const ControllerConfig c = make_config(v);
  EXPECT_EQ(c.coupling, Coupling::kQuadrotor);
  EXPECT_EQ(c.fs.mocap_timeout_us, 100000);
}

TEST(Params, NestedAndFlowMapsAndChoices) {
  const ParamValues v =
      load_params_text("vehicle:\n  mass: 2.0\nvm:\n  coupling: generic\n  x: {anchor: 3}\n", "t.yaml");
  EXPECT_DOUBLE_EQ(v.get(ParamId::vehicle_mass), 2.0);
  EXPECT_DOUBLE_EQ(v.get(ParamId::vm_coupling), 1.0);
  EXPECT_DOUBLE_EQ(v.get(ParamId::vm_x_anchor), 3.0);
  EXPECT_DOUBLE_EQ(v.get(ParamId::vehicle_ixx), 0.016);  // untouched: default
  EXPECT_NO_THROW((void)load_params_text("", "empty.yaml"));
}

TEST(Params, ErrorsNameFileLineColumnAndKey) {
  EXPECT_EQ(error_of("vehicle:\n  mass: 1.6\n  mas: 2\n"), "test.yaml:3:3: key 'vehicle.mas': unknown key");
  EXPECT_EQ(error_of("vehicl:\n  mass: 1.6\n"), "test.yaml:1:1: key 'vehicl': unknown key");
  EXPECT_EQ(error_of("vehicle:\n  mass: 1000\n"),
            "test.yaml:2:9: key 'vehicle.mass': = 1000 is out of range [0.05, 100] kg");
  EXPECT_EQ(error_of("vehicle:\n  mass: heavy\n"),
            "test.yaml:2:9: key 'vehicle.mass': 'heavy' is not a number (decimal numbers only)");
  EXPECT_EQ(error_of("vehicle:\n  mass: [1, 2]\n"),
            "test.yaml:2:9: key 'vehicle.mass': expected a scalar value");
  EXPECT_EQ(error_of("vehicle:\n  mass: 1.6\n  mass: 1.7\n"),
            "test.yaml:3:3: key 'vehicle.mass': duplicate key");
  EXPECT_EQ(error_of("nodes:\n  imu: 30.5\n"), "test.yaml:2:8: key 'nodes.imu': must be an integer");
  EXPECT_EQ(error_of("vm:\n  coupling: springy\n"),
            "test.yaml:2:13: key 'vm.coupling': 'springy' is not one of quadrotor|generic");
  EXPECT_EQ(error_of("vehicle: 3\n"), "test.yaml:1:1: key 'vehicle': unknown key");
  EXPECT_NE(error_of("vehicle:\n  mass: [1\n").find("test.yaml:"), std::string::npos);
  EXPECT_NE(error_of("vehicle:\n  mass: [1\n").find("YAML syntax"), std::string::npos);
  // Cross-parameter rules are checked at load time too.
  EXPECT_EQ(error_of("est:\n  mocap_period: 0.05\n  pos_bandwidth: 20\n")
                .rfind("test.yaml:3:3: key 'est.pos_bandwidth': ", 0),
            0u);
  EXPECT_EQ(error_of("vehicle:\n  mass: 90\n").rfind("test.yaml:2:3: key 'vehicle.mass': ", 0), 0u);
  try {
    (void)load_params_file("/nonexistent/params.yaml");
    FAIL();
  } catch (const ParamsError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Params, NumbersAreDecimalAndFinite) {
  // strtod would read all of these; a parameter file takes decimal numbers only.
  for (const char* bad : {"0x1p1", "0x10", "inf", "nan", ".inf", "1e", "1_000"})
    EXPECT_EQ(error_of(std::string("vehicle:\n  mass: ") + bad + "\n"),
              std::string("test.yaml:2:9: key 'vehicle.mass': '") + bad +
                  "' is not a number (decimal numbers only)")
        << bad;
  EXPECT_EQ(error_of("vehicle:\n  mass: 1e999\n"),
            "test.yaml:2:9: key 'vehicle.mass': '1e999' is out of range (not a finite number)");
  EXPECT_DOUBLE_EQ(load_params_text("vehicle:\n  mass: +1.5e0\n", "t.yaml").get(ParamId::vehicle_mass), 1.5);
}

TEST(Params, YamlAsYaml) {
  // An empty value is reported at its key; an alias where it is used; a second document is refused.
  EXPECT_EQ(error_of("vehicle:\n  mass:\n\n\n  ixx: 0.02\n"),
            "test.yaml:2:3: key 'vehicle.mass': expected a scalar value");
  EXPECT_EQ(error_of("att:\n  zeta: &z 250\nvehicle:\n  mass: *z\n"),
            "test.yaml:2:9: key 'att.zeta': = 250 is out of range [0.1, 3] -");
  EXPECT_EQ(error_of("vehicle:\n  mass: &m 5\natt:\n  zeta: *m\n"),
            "test.yaml:4:3: key 'att.zeta': = 5 is out of range [0.1, 3] -");
  EXPECT_EQ(error_of("vehicle:\n  mass: 1.6\n---\nvehicle:\n  mass: 2\n")
                .rfind("test.yaml:3:1: a second YAML document", 0),
            0u)
      << error_of("vehicle:\n  mass: 1.6\n---\nvehicle:\n  mass: 2\n");
  EXPECT_DOUBLE_EQ(
      load_params_text("\xEF\xBB\xBF{vehicle: {mass: 1.7}}", "t.yaml").get(ParamId::vehicle_mass), 1.7);
}

TEST(Params, TheComponentsRulesAreTheLoadersRules) {
  // The attitude loop's integral rule (AttitudeControl's constructor), named by its parameters.
  EXPECT_EQ(error_of("att:\n  zeta: 0.5\n  integral_gain: 10\n")
                .rfind("test.yaml:3:3: key 'att.integral_gain': parameter 'att.integral_gain' must be below "
                       "2 'att.zeta'",
                       0),
            0u)
      << error_of("att:\n  zeta: 0.5\n  integral_gain: 10\n");
  // The nodes the controller listens to are distinct.
  EXPECT_NE(error_of("nodes:\n  imu: 22\n")
                .find("parameters 'nodes.imu' and 'nodes.esc_base' give the same node ID"),
            std::string::npos)
      << error_of("nodes:\n  imu: 22\n");
  // make_config builds the controller once: whatever a component refuses, make_config refuses.
  ParamValues v;
  v.set(ParamId::att_ki, 10);
  v.set(ParamId::att_zeta, 0.5);
  EXPECT_THROW((void)make_config(v), std::invalid_argument);
}

TEST(Params, ProgrammaticSetIsCheckedToo) {
  ParamValues v;
  EXPECT_THROW(v.set(ParamId::vehicle_mass, -1.0), std::invalid_argument);
  EXPECT_THROW(v.set(ParamId::rotor0_spin, 0.5), std::invalid_argument);
  try {
    v.set(ParamId::fs_mocap_timeout, 100.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fs.mocap_timeout"), std::string::npos);
  }
}

TEST(Params, BooleansReadAsNumbersOrWordsAndFilesRoundTrip) {
  EXPECT_EQ(
      load_params_text("nodes: {require_node_status: false}\n", "t.yaml").get(ParamId::nodes_require_status),
      0.0);
  EXPECT_EQ(
      load_params_text("nodes: {require_node_status: 1}\n", "t.yaml").get(ParamId::nodes_require_status),
      1.0);
  EXPECT_NE(
      error_of("nodes: {require_node_status: 2}\n").find("test.yaml:1:30: key 'nodes.require_node_status'"),
      std::string::npos);
  // params_yaml_text writes every parameter so that the file reads back to the same values.
  ParamValues v;
  v.set(ParamId::vm_x_stiffness, 7.2);
  v.set(ParamId::rotor_k_m, 1.3677728e-7 * 3);
  v.set(ParamId::vm_coupling, 1);
  v.set(ParamId::nodes_require_status, 0);
  const std::string text = params_yaml_text(v, "a comment");
  EXPECT_EQ(text.rfind("# a comment\n", 0), 0U);
  EXPECT_TRUE(load_params_text(text, "back.yaml") == v);
  EXPECT_NE(text.find("coupling: generic"), std::string::npos);
}
