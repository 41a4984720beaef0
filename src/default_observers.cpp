// Owns: the list of observers every run gets (the analysis stage joins here).
// Not here: the observers themselves.
#include "run_driver.hpp"

namespace dem {

std::vector<std::unique_ptr<RunObserver>> default_observers(const SimConfig& /*cfg*/) { return {}; }

}  // namespace dem
