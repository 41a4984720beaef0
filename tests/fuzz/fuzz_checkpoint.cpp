// Owns: the libFuzzer target of the checkpoint reader: decode_checkpoint, the observers' states, then
// restore_simulation. Not here: the config parser's target (fuzz_config.cpp), the seeds (make_corpus_checkpoint.sh).
// Build: -DSILODEM_FUZZ=ON with clang.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cli/default_observers.hpp"
#include "core/errors.hpp"
#include "run/checkpoint.hpp"

// An input whose first byte is odd is a bare payload: the target wraps it in a valid header and checksum
// (checkpoint_file_bytes, as encode_checkpoint does), so mutations reach the field parsers instead of dying at the
// checksum. Even first byte: the whole file. A checkpoint of the recorded phase then loads the states of the
// observers its embedded config makes (the analysis and snapshot observers' walks).
// Contract checked: bad input ends in one of the documented exception types of core/errors.hpp (ConfigError
// and CheckpointError; RunError, OutputError; std::invalid_argument, which exit_status_of maps to bad input,
// e.g. a kernel this CPU lacks named in the embedded config), never another exception (libFuzzer reports
// an escaping one as a crash), a crash or UB; an accepted checkpoint re-encodes to bytes that decode to the
// same encoding, and accepted observer states save to the same bytes.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::string bytes = size > 0 && (data[0] & 1) ? dem::checkpoint_file_bytes(input.substr(1)) : std::string(input);
  try {
    const dem::CheckpointData c = dem::decode_checkpoint(bytes, "fuzz.bin");
    const std::string again = dem::encode_checkpoint(c);
    if (dem::encode_checkpoint(dem::decode_checkpoint(again, "re-encoded")) != again) std::abort();
    const dem::SimConfig cfg = dem::parse_config(c.config_toml, "fuzz.bin (its embedded config)");
    if (c.progress.phase == dem::RunPhase::kRecorded) {
      const auto observers = dem::default_observers(cfg);
      dem::load_observer_states(c, observers);
      dem::CheckpointData saved;
      dem::save_observer_states(saved, observers);
      if (saved.observer_states != c.observer_states) std::abort();
    }
    dem::Simulation sim = dem::restore_simulation(cfg, c, "fuzz.bin");
    (void)sim.pile_top();
  } catch (const dem::ConfigError&) {  // CheckpointError included
  } catch (const dem::RunError&) {
  } catch (const dem::OutputError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
