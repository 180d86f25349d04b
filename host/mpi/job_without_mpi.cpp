// Job when swell is built without MPI (no Open MPI found): mpirun gets a clear error rather than
// N copies of the same render writing the same files.
#include <cstdlib>

#include "core/error.h"
#include "mpi/job.h"

namespace swell::mpi {

Job::Job() {
  throw Error(
      "started by mpirun, but this swell was built without MPI: install Open MPI "
      "(libopenmpi-dev) and rebuild, or run swell without mpirun");
}
Job::~Job() = default;
void Job::agree_setup(const std::string&) {}
int Job::run(const std::function<int()>& body) {
  return body();
}
void Job::abort(int code) {
  std::exit(code);
}

}  // namespace swell::mpi
