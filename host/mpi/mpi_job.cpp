#include <mpi.h>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <new>
#include <vector>

#include "cl/device.h"
#include "core/error.h"
#include "mpi/job.h"

namespace swell::mpi {

Job::Job() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  char name[MPI_MAX_PROCESSOR_NAME] = {};
  int length = 0;
  MPI_Get_processor_name(name, &length);
  host_.assign(name, static_cast<size_t>(length));
  if (provided < MPI_THREAD_MULTIPLE) {
    if (rank_ == 0) {
      std::fprintf(stderr,
                   "swell: error: this MPI library does not support MPI_THREAD_MULTIPLE, which "
                   "rank 0 needs to serve chunks while it renders\n");
    }
    MPI_Finalize();
    std::exit(1);
  }
}

Job::~Job() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

void Job::agree_setup(const std::string& error) {
  agreed_ = true;
  int ok = error.empty() ? 1 : 0;
  std::vector<int> oks(static_cast<size_t>(size_));
  MPI_Allgather(&ok, 1, MPI_INT, oks.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int> failed;
  for (int r = 0; r < size_; ++r) {
    if (!oks[static_cast<size_t>(r)]) failed.push_back(r);
  }
  if (failed.empty()) return;
  if (!ok && (rank_ == 0 || oks[0])) {
    if (rank_ == 0) {
      std::fprintf(stderr, "swell: error: %s\n", error.c_str());
    } else {
      std::fprintf(stderr, "swell: error: rank %d (%s): %s\n", rank_, host_.c_str(), error.c_str());
    }
  }
  if (rank_ == 0 && oks[0]) {
    std::string list;
    for (int r : failed) list += (list.empty() ? "" : ", ") + std::to_string(r);
    std::fprintf(stderr, "swell: error: rank %s could not start the render (see its message)\n",
                 list.c_str());
  }
  throw SetupFailedElsewhere{};
}

int Job::run(const std::function<int()>& body) {
  std::string message;
  try {
    return body();
  } catch (const SetupFailedElsewhere&) {
    return 1;
  } catch (const cl::Error& e) {
    message = "OpenCL error: " + cl_error_name(e.err()) + " in " + e.what();
  } catch (const std::bad_alloc&) {
    // As main says it: the big allocations name themselves (swell::Error); this is the rest.
    message = "out of host memory (try a smaller image, --paths or scene)";
  } catch (const std::exception& e) {
    message = e.what();
  }
  if (!agreed_) {
    try {
      agree_setup(message);
    } catch (const SetupFailedElsewhere&) {
    }
    return 1;
  }
  std::fprintf(stderr, "swell: error: rank %d (%s): %s; ending the job\n", rank_, host_.c_str(),
               message.c_str());
  std::fflush(stderr);
  abort(1);
}

void Job::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);  // MPI_Abort does not return; this is for the compiler
}

}  // namespace swell::mpi
