// Owns: ClogRecord and ClogState, the clog detector's whole state (it travels in the checkpoint through walk).
// Not here: deciding a clog or breaking it (clog_detector.hpp), avalanches and outputs (avalanches.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dem {

// One clog. Steps are the Simulation's step counter; exits_at splits the exit list into avalanches.
struct ClogRecord {
  int64_t start_step = 0;     // the last exit before it (the opening's step if none)
  int64_t declared_step = 0;  // when the detector declared it and kicked first
  int64_t end_step = -1;      // the first exit after it; -1 while it lasts
  int64_t last_kick_step = 0; // the latest kick or removal (another follows after clog.window at rest)
  int64_t kicks = 0;          // kicks it took
  int64_t arch_grains = 0;    // grains in the region (at rest) when it was declared
  int64_t removals = 0;       // times the region's grains were moved to the top (after clog.max_kicks kicks)
  int64_t removed = 0;        // grains so moved, in all (not exits; at least one a removal)
  uint64_t exits_at = 0;      // Simulation::exits().size() when declared (no exit between start and declaration)
};

struct ClogState {
  std::vector<ClogRecord> clogs;  // in order; only the last may be open (end_step = -1)

  bool clogged() const { return !clogs.empty() && clogs.back().end_step < 0; }

  // The checkpoint's description of this state, in the style of CheckpointData::walk (checkpoint.cpp): V has
  // value(name, T&) and list(name, std::vector<E>&, min bytes per entry, each).
  template <class V>
  void walk(V& v) {
    v.list("clog", clogs, 8 * sizeof(int64_t) + sizeof(uint64_t), [&v](auto& c) {
      v.value("clog start step", c.start_step);
      v.value("clog declared step", c.declared_step);
      v.value("clog end step", c.end_step);
      v.value("clog last kick step", c.last_kick_step);
      v.value("clog kicks", c.kicks);
      v.value("clog arch grains", c.arch_grains);
      v.value("clog removals", c.removals);
      v.value("clog removed grains", c.removed);
      v.value("clog exits at", c.exits_at);
    });
  }
  // The writer reads only; one description serves both directions.
  template <class V>
  void walk(V& v) const { const_cast<ClogState&>(*this).walk(v); }

  // nullptr when consistent with a state of `step` steps and `exits` exits; else what is wrong (checkpoint decode).
  const char* inconsistency(int64_t step, uint64_t exits) const {
    uint64_t prev_exits = 0;
    for (std::size_t k = 0; k < clogs.size(); ++k) {
      const ClogRecord& c = clogs[k];
      if (c.start_step < 0 || c.declared_step < c.start_step || c.declared_step > step ||
          c.last_kick_step < c.declared_step || c.last_kick_step > step || c.kicks < 1 || c.arch_grains < 0 ||
          c.removals < 0 || c.removed < c.removals)
        return "a clog's steps or counts are out of range";
      if (c.exits_at < prev_exits || c.exits_at > exits) return "a clog's exit index is out of range";
      if (c.end_step >= 0 ? c.end_step < c.declared_step || c.end_step > step : k + 1 != clogs.size())
        return "a clog other than the last is still open, or ends out of range";
      prev_exits = c.exits_at;
    }
    return nullptr;
  }
};

}  // namespace dem
