// Owns: the declaration of the observers every run gets by default (the analysis stage and snapshots).
// Not here: the observers themselves (analysis/cg_observer.hpp, run/snapshot.hpp).
#pragma once
#include <memory>
#include <vector>

#include "core/config.hpp"
#include "run/run_observer.hpp"

namespace dem {

std::vector<std::unique_ptr<RunObserver>> default_observers(const SimConfig& cfg);

}  // namespace dem
