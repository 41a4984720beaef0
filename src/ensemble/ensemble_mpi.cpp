// Owns: MPI initialization on demand and the ensemble's collectives (one logical AND).
// Not here: member scheduling (ensemble.cpp). Compiles to the single-process answers without SILODEM_HAVE_MPI.
#include "ensemble/ensemble_mpi.hpp"

#include <cstdlib>

#ifdef SILODEM_HAVE_MPI
#include <mpi.h>
#endif

namespace dem {
namespace {

// A launcher sets one of these in every rank's environment; a plain `silodem ensemble` never initializes MPI
// (a singleton MPI_Init can be slow or fail in containers, and gains nothing).
bool started_by_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

#ifdef SILODEM_HAVE_MPI
void finalize_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}
#endif

}  // namespace

bool mpi_built() {
#ifdef SILODEM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

const MpiWorld& mpi_world() {
  static const MpiWorld world = [] {
    MpiWorld w;
#ifdef SILODEM_HAVE_MPI
    if (started_by_launcher()) {
      int initialized = 0;
      MPI_Initialized(&initialized);
      if (!initialized) {
        MPI_Init(nullptr, nullptr);
        std::atexit(finalize_at_exit);
      }
      MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
      MPI_Comm_size(MPI_COMM_WORLD, &w.size);
      w.active = true;
    }
#endif
    return w;
  }();
  return world;
}

bool mpi_all_ok(bool ok) {
#ifdef SILODEM_HAVE_MPI
  if (mpi_world().active) {
    int mine = ok ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return all != 0;
  }
#endif
  return ok;
}

}  // namespace dem
