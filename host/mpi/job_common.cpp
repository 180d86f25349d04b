// The parts of job.h that need no MPI library.
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "mpi/job.h"

namespace swell::mpi {

bool launched_by_mpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

int launcher_rank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    const char* v = std::getenv(name);
    if (v == nullptr) continue;
    char* end = nullptr;
    const long r = std::strtol(v, &end, 10);
    if (end != v && *end == '\0' && r >= 0) return static_cast<int>(r);
  }
  return 0;
}

bool reports_command_line_errors() {
  return launcher_rank() == 0;
}

int exit_quietly(int code) {
  if (code != 0) std::this_thread::sleep_for(std::chrono::seconds(1));
  return code;
}

double sigkill_timeout_s() {
  const char* v = std::getenv("OMPI_MCA_odls_base_sigkill_timeout");
  if (v == nullptr) return 1.0;
  char* end = nullptr;
  double s = std::strtod(v, &end);
  return end != v && s > 0.0 ? s : 1.0;
}

}  // namespace swell::mpi
