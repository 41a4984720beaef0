// Owns: the libFuzzer target of the checkpoint reader: decode_checkpoint, then restore_simulation.
// Not here: the config parser's target (fuzz_config.cpp). Build: -DSILODEM_FUZZ=ON with clang.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "core/errors.hpp"
#include "run/checkpoint.hpp"

// An input whose first byte is odd is a bare payload: the target wraps it in a valid header and checksum,
// so mutations reach the field parser instead of dying at the checksum. Even first byte: the whole file.
// Contract checked: bad input ends in one of the documented exception types of core/errors.hpp (ConfigError
// and CheckpointError; RunError, OutputError; std::invalid_argument, which exit_status_of maps to bad input,
// e.g. a kernel this CPU lacks named in the embedded config), never another exception (libFuzzer reports
// an escaping one as a crash), a crash or UB; an accepted checkpoint re-encodes to bytes that decode to the
// same encoding.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes;
  if (size > 0 && (data[0] & 1)) {
    const uint64_t payload = size - 1;
    bytes.append(dem::kCheckpointMagic);
    const uint32_t version = dem::kCheckpointFormatVersion, reserved = 0;
    bytes.append(reinterpret_cast<const char*>(&version), 4);
    bytes.append(reinterpret_cast<const char*>(&reserved), 4);
    bytes.append(reinterpret_cast<const char*>(&payload), 8);
    bytes.append(reinterpret_cast<const char*>(data + 1), size - 1);
    const uint64_t sum = dem::fnv1a64(bytes);
    bytes.append(reinterpret_cast<const char*>(&sum), 8);
  } else {
    bytes.assign(reinterpret_cast<const char*>(data), size);
  }
  try {
    const dem::CheckpointData c = dem::decode_checkpoint(bytes, "fuzz.bin");
    const std::string again = dem::encode_checkpoint(c);
    if (dem::encode_checkpoint(dem::decode_checkpoint(again, "re-encoded")) != again) std::abort();
    const dem::SimConfig cfg = dem::parse_config(c.config_toml, "fuzz.bin (its embedded config)");
    dem::Simulation sim = dem::restore_simulation(cfg, c, "fuzz.bin");
    (void)sim.pile_top();
  } catch (const dem::ConfigError&) {  // CheckpointError included
  } catch (const dem::RunError&) {
  } catch (const dem::OutputError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
