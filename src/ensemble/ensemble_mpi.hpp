// Owns: the MPI seam of the ensemble: whether this process is one rank of an mpirun job, its rank and size,
// and the few collectives the ensemble needs: "one rank refuses, every rank agrees" is written here once. Not here: what the ranks do (ensemble.cpp).
#pragma once
#include <exception>
#include <string>

namespace dem {

struct MpiWorld {
  int rank = 0;
  int size = 1;
  bool active = false;  // true only when built with MPI and started by mpirun (or another PMI launcher)
};

// Initializes MPI on the first call when this process was started by a launcher (environment of Open MPI,
// PMIx or PMI); MPI_Finalize runs at exit. Without MPI in the build, or outside mpirun: {0, 1, false}.
const MpiWorld& mpi_world();
// True on every rank iff `ok` is true on every rank (a logical AND over ranks); `ok` itself without MPI.
bool mpi_all_ok(bool ok);
// True iff built with MPI support (SILODEM_HAVE_MPI).
bool mpi_built();

// The failure of `body` run on this rank when `here` (an exception's what()), or "" when it returned or did not run.
template <class Body>
std::string failure_of(bool here, Body&& body) {
  if (!here) return "";
  try {
    body();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Every rank learns whether every rank's `failure` is empty (mpi_all_ok); if one is not, every rank throws E:
// the failing rank its own message, the others `elsewhere` (which sends the reader to that rank's message).
template <class E>
void all_ranks_agree(const std::string& failure, const std::string& elsewhere) {
  if (!mpi_all_ok(failure.empty())) throw E(failure.empty() ? elsewhere : failure);
}

}  // namespace dem
