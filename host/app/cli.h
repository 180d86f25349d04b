// The command line of build/swell (CLI11): the render settings' options come from their rows
// (render/settings_table.h), the command-line-only options from the registration functions in
// app/cli.cpp, next to the option structs they fill (app/commands.h). main.cpp only dispatches.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

#include "app/commands.h"

namespace swell {

class CommandLine {
 public:
  CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  // After app.parse: converts what the options were given into render_options (a name into its
  // enum, "x,y,z" into a vector, ...). Throws swell::Error naming the option when a value is
  // refused, e.g. "--sampling: unknown sampling 'x' (expected uniform, cosine or bsdf)".
  void finish();

  CLI::App app{"swell: an OpenCL wavefront path tracer"};
  CLI::App* devices = nullptr;
  CLI::App* render = nullptr;
  CLI::App* compare = nullptr;
  RenderOptions render_options;
  CompareOptions compare_options;

 private:
  std::vector<std::function<void()>> finish_;  // one per option that needs converting
};

}  // namespace swell
