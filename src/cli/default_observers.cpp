// Owns: the list of observers every run gets: the analysis stage (analysis/cg_observer.hpp).
// Not here: the observers themselves.
#include "cli/default_observers.hpp"

#include "analysis/cg_observer.hpp"
#include "run/snapshot.hpp"

namespace dem {

std::vector<std::unique_ptr<RunObserver>> default_observers(const SimConfig& cfg) {
  std::vector<std::unique_ptr<RunObserver>> out;
  out.push_back(std::make_unique<analysis::CoarseGrainObserver>(cfg));
  if (auto snap = make_snapshot_observer(cfg)) out.push_back(std::move(snap));  // VTK + Fig. 1 (snapshot.hpp)
  return out;
}

}  // namespace dem
