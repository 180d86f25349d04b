// The parts of job.h that need no MPI library.
#include <cstdlib>
#include <string>

#include "mpi/job.h"

namespace swell::mpi {

bool launched_by_mpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

double sigkill_timeout_s() {
  const char* v = std::getenv("OMPI_MCA_odls_base_sigkill_timeout");
  if (v == nullptr) return 1.0;
  char* end = nullptr;
  double s = std::strtod(v, &end);
  return end != v && s > 0.0 ? s : 1.0;
}

}  // namespace swell::mpi
