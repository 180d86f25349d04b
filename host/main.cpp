// build/swell: the command line (app/cli.h) and the dispatch to a subcommand, whose work lives in
// host/app/.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/cli.h"
#include "app/commands.h"
#include "cl/device.h"
#include "core/error.h"

int main(int argc, char** argv) {
  swell::CommandLine cli;
  try {
    cli.app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.app.exit(e);
  }

  try {
    cli.finish();
    if (cli.devices->parsed()) return swell::run_devices();
    if (cli.compare->parsed()) return swell::run_compare(cli.compare_options);
    return swell::run_render(cli.render_options);
  } catch (const swell::Error& e) {
    std::fprintf(stderr, "swell: error: %s\n", e.what());
    return 1;
  } catch (const cl::Error& e) {
    std::fprintf(stderr, "swell: OpenCL error: %s in %s\n", swell::cl_error_name(e.err()).c_str(),
                 e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swell: error: %s\n", e.what());
    return 1;
  }
}
