// libFuzzer target: the controller's parameter loader (hil::control::load_params_text) on arbitrary
// text. Errors must be ParamsError (FILE:LINE:COLUMN: key 'a.b': reason) and nothing else; values
// that load must lie within their table's [min, max] and make a valid configuration.
#include <cstddef>
#include <cstdint>

#include "fuzz_loaders.hpp"
#include "hil/control/params_yaml.hpp"
#include "yaml_mutator.hpp"

HIL_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string text = hil::fuzz::as_text(data, size);
  try {
    const hil::control::ParamValues v = hil::control::load_params_text(text, "fuzz.yaml");
    for (const hil::control::ParamSpec& s : hil::control::param_table()) {
      const double x = v.get(s.id);
      if (!(x >= s.min && x <= s.max)) __builtin_trap();
    }
    (void)hil::control::make_config(v);  // load_params_text ran it: must not throw now
  } catch (const hil::control::ParamsError&) {
  }
  return 0;
}
