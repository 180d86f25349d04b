// build/swell: the command line (app/cli.h) and the dispatch to a subcommand, whose work lives in
// host/app/.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <new>

#include "app/cli.h"
#include "app/commands.h"
#include "cl/device.h"
#include "core/error.h"

int main(int argc, char** argv) {
  swell::CommandLine cli;
  try {
    cli.app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help (and CLI11's other successes) print and exit 0. Every other parse error is bad
    // input, exit 1 as the README says, not CLI11's own codes (104 to 114).
    if (e.get_exit_code() == 0) return cli.app.exit(e);
    // CLI11 says only that a subcommand is required when the first word is not one.
    if (argc > 1 && argv[1][0] != '-' && !cli.devices->check_name(argv[1]) &&
        !cli.render->check_name(argv[1]) && !cli.compare->check_name(argv[1])) {
      std::fprintf(stderr,
                   "swell: error: unknown command '%s' (expected devices, render or "
                   "compare)\n",
                   argv[1]);
      return 1;
    }
    std::fprintf(stderr, "swell: error: %s (see swell --help, or swell render --help)\n", e.what());
    return 1;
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
    std::fprintf(stderr, "swell: error: %s\n", e.what());
    return 1;
  } catch (const cl::Error& e) {
    std::fprintf(stderr, "swell: OpenCL error: %s in %s\n", swell::cl_error_name(e.err()).c_str(),
                 e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    // What needed the memory is named where it is allocated (the films, the images); this is
    // the rest, which must not end the process as an uncaught exception.
    std::fputs("swell: error: out of host memory (try a smaller image, --paths or scene)\n",
               stderr);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swell: error: %s\n", e.what());
    return 1;
  }
}
