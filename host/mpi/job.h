// An MPI job: `mpirun -np N build/swell render ...` starts N processes (ranks) that render one
// image together (distributed_render.h). Without mpirun swell never touches MPI.
#pragma once

#include <functional>
#include <string>

namespace swell::mpi {

// True when this process was started by mpirun (Open MPI sets OMPI_COMM_WORLD_SIZE in every
// rank's environment; PMIx and PMI launchers set PMIX_RANK or PMI_RANK).
bool launched_by_mpirun();

// The rank mpirun gave this process (OMPI_COMM_WORLD_RANK, PMIX_RANK or PMI_RANK), known before
// MPI_Init and without MPI; 0 without mpirun.
int launcher_rank();

// False on the ranks other than 0 under mpirun. Every rank parses the same command line, so an
// error found before the ranks can agree (a bad option, Job's refusal without MPI) is printed by
// rank 0 alone, and the others exit with the same code quietly. (In mpirun's MPMD form, where
// ranks may be given different options, a bad option of another rank's alone goes unsaid but for
// mpirun's report of that rank's exit.)
bool reports_command_line_errors();

// The way out of a rank that leaves such an error to rank 0: returns `code`, after a second when
// it is not 0, because mpirun ends the job (killing the ranks still running) as soon as one rank
// exits non-zero, and rank 0 must have printed the error by then.
int exit_quietly(int code);

// The seconds mpirun waits after a SIGINT or SIGTERM before it sends SIGTERM to the ranks, and
// again before SIGKILL (its odls_base_sigkill_timeout, which it passes to the ranks as
// OMPI_MCA_odls_base_sigkill_timeout when given; 1 by default).
double sigkill_timeout_s();

// Thrown on every rank by Job::agree_setup when some rank failed its setup; that rank (or
// rank 0) has already said why.
struct SetupFailedElsewhere {};

class Job {
 public:
  // MPI_Init_thread with MPI_THREAD_MULTIPLE (rank 0 serves chunks from a thread of its own).
  // Throws swell::Error when swell was built without MPI.
  Job();
  ~Job();  // MPI_Finalize
  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  const std::string& host() const { return host_; }
  bool root() const { return rank_ == 0; }

  // Every rank calls this once: with "" when its setup (options, scene, device, program) is
  // done, or with the error that stopped it. Throws SetupFailedElsewhere on every rank when any
  // rank failed; rank 0's error is printed by rank 0, another rank's by that rank (once, naming
  // it), so a mistake in the command line is printed once, not N times.
  void agree_setup(const std::string& error);

  // Runs a rank's whole render. An error before agree_setup is agreed on as above (exit 1); an
  // error after it is printed naming the rank and ends the job (MPI_Abort), since the other
  // ranks cannot go on without it: mpirun then sends every rank SIGTERM, on which rank 0 writes
  // its checkpoint.
  int run(const std::function<int()>& body);

  [[noreturn]] void abort(int code);

 private:
  int rank_ = 0;
  int size_ = 1;
  std::string host_;
  bool agreed_ = false;
};

}  // namespace swell::mpi
