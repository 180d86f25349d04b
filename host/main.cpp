// build/swell: the command line (app/cli.h) and the dispatch to a subcommand, whose work lives in
// host/app/.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <sstream>

#include "app/cli.h"
#include "app/commands.h"
#include "cl/device.h"
#include "core/error.h"
#include "mpi/job.h"

int main(int argc, char** argv) {
  swell::CommandLine cli;
  try {
    cli.app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (swell::mpi::reports_command_line_errors()) return cli.app.exit(e);
    std::ostringstream quiet;
    return swell::mpi::exit_quietly(cli.app.exit(e, quiet, quiet));
  }
  // Under mpirun an error caught here happened before the ranks could agree, on every rank alike:
  // rank 0 says it (mpi/job.h).
  auto fail = [](const std::string& message) {
    if (!swell::mpi::reports_command_line_errors()) return swell::mpi::exit_quietly(1);
    std::fprintf(stderr, "swell: %s\n", message.c_str());
    return 1;
  };

  try {
    cli.finish();
    if (cli.devices->parsed()) return swell::run_devices();
    if (cli.compare->parsed()) return swell::run_compare(cli.compare_options);
    return swell::run_render(cli.render_options);
  } catch (const swell::Error& e) {
    return fail(std::string("error: ") + e.what());
  } catch (const cl::Error& e) {
    return fail("OpenCL error: " + swell::cl_error_name(e.err()) + " in " + e.what());
  } catch (const std::exception& e) {
    return fail(std::string("error: ") + e.what());
  }
}
