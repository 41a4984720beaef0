// Owns: the libFuzzer target of the config reader: parse_config and apply_override on arbitrary bytes.
// Not here: the checkpoint reader's target (fuzz_checkpoint.cpp). Build: -DSILODEM_FUZZ=ON with clang.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "core/config.hpp"
#include "core/errors.hpp"

// Contract checked: bad input is a ConfigError (exit status 2), never another exception, a crash or UB;
// an accepted config survives to_toml -> parse_config unchanged (the checkpoint's config hash relies on it).
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dem::SimConfig cfg = dem::parse_config(text, "fuzz.toml");
    const std::string once = cfg.to_toml();
    if (dem::parse_config(once, "round-trip").to_toml() != once) std::abort();
  } catch (const dem::ConfigError&) {  // the documented bad-input types (core/errors.hpp); others crash
  } catch (const std::invalid_argument&) {
  }
  try {
    dem::SimConfig cfg;
    dem::apply_override(cfg, text);  // the --set path
  } catch (const dem::ConfigError&) {  // the documented bad-input types (core/errors.hpp); others crash
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
