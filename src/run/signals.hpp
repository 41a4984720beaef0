// Owns: catching SIGINT/SIGTERM as a request to checkpoint and stop: the one flag of the process, polled by
// the run driver and the ensemble scheduler (which forwards it to its members); and turning SIGXFSZ into a
// write error. Not here: what a stop writes (run_driver.cpp), forwarding (ensemble.cpp).
#pragma once

namespace dem {

// While alive, SIGINT and SIGTERM set a flag instead of killing the process; a second one of either kills
// it at once (the files on disk are whole either way: every write is atomic). SIGXFSZ is ignored, so a
// write over the file-size limit fails with EFBIG (an OutputError) instead of killing the process.
// The previous dispositions come back on destruction. Scopes nest: only the outermost installs and restores
// (an MPI rank's ensemble scope around its members' runs), and the flag is cleared when it begins.
class StopSignalScope {
 public:
  StopSignalScope();
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;
};

// The signal number received since the scope began (SIGINT or SIGTERM), or 0.
int pending_stop_signal();

}  // namespace dem
