// build/swell: the command line (app/cli.h) and the dispatch to a subcommand, whose work lives in
// host/app/.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "app/cli.h"
#include "app/commands.h"
#include "cl/device.h"
#include "core/error.h"
#include "mpi/job.h"

int main(int argc, char** argv) {
  // Bad input exits 1 (the README's exit codes). Under mpirun an error caught here happened
  // before the ranks could agree, on every rank alike: rank 0 says it (mpi/job.h).
  auto fail = [](const std::string& message) {
    if (!swell::mpi::reports_command_line_errors()) return swell::mpi::exit_quietly(1);
    std::fprintf(stderr, "swell: %s\n", message.c_str());
    return 1;
  };
  swell::CommandLine cli;
  try {
    cli.app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help (and CLI11's other successes) print and exit 0; CLI11's own codes (104 to 114) are
    // not the README's.
    if (e.get_exit_code() == 0) return cli.app.exit(e);
    // CLI11 says only that a subcommand is required when the first word is not one.
    if (argc > 1 && argv[1][0] != '-' && !cli.devices->check_name(argv[1]) &&
        !cli.render->check_name(argv[1]) && !cli.compare->check_name(argv[1])) {
      return fail(std::string("error: unknown command '") + argv[1] +
                  "' (expected devices, render or compare)");
    }
    return fail(std::string("error: ") + e.what() + " (see swell --help, or swell render --help)");
  }
  try {
    if (cli.render->parsed()) {
      return swell::run_render([&]() -> const swell::RenderOptions& {
        cli.finish();
        return cli.render_options;
      });
    }
    cli.finish();
    if (cli.devices->parsed()) return swell::run_devices();
    return swell::run_compare(cli.compare_options);
  } catch (const swell::Error& e) {
    return fail(std::string("error: ") + e.what());
  } catch (const cl::Error& e) {
    return fail("OpenCL error: " + swell::cl_error_name(e.err()) + " in " + e.what());
  } catch (const std::bad_alloc&) {
    // What needed the memory is named where it is allocated (the films, the images); this is
    // the rest, which must not end the process as an uncaught exception.
    return fail("error: out of host memory (try a smaller image, --paths or scene)");
  } catch (const std::exception& e) {
    return fail(std::string("error: ") + e.what());
  }
}
