// libFuzzer target for the case-file loader: any bytes must either load or be refused with an
// InputError (exit 2 in the CLI) — never crash, hang or throw anything else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "granflow/cases/parameter_table.hpp"
#include "granflow/config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const granflow::Config cfg =
        granflow::Config::load_string(text, "fuzz.toml", granflow::all_parameters());
    (void)cfg.to_toml();
  } catch (const granflow::InputError&) {
    // Refused with a message: the expected outcome for malformed input.
  }
  return 0;
}
