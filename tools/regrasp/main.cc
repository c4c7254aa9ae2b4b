// regrasp: the command-line front end (docs/formats.md §2-9). The commands live in groups
// (commands.h); main() parses, dispatches, and turns every exception into one stderr line:
// bad input (InputError) exits 1, a bus that refuses a publish (bus::BusError) and a bug
// (InternalError or anything else) exit 2.
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"
#include "regrasp/base/check.h"
#include "regrasp/base/version.h"
#include "regrasp/bus/bus.h"

int main(int argc, char** argv) {
  using namespace regrasp::cli;
  CLI::App app{"regrasp: plans how a planar hand turns a polygonal object over in its grip"};
  app.set_version_flag("--version", "regrasp " + std::string(regrasp::base::EngineVersion()));
  app.require_subcommand(1);

  Commands commands;
  AddPlanCommands(app, commands);
  AddShowCommand(app, commands);
  AddBatchCommands(app, commands);
  AddGenerateCommands(app, commands);
  AddReachCommands(app, commands);
  AddBatchWorkerCommand(app, commands);
  AddCompletionCommand(app, commands);

  // The command being parsed, for the hint of a usage error: argv[1] (regrasp's own options,
  // --help and --version, take no value).
  std::string command_name;
  if (argc > 1 && argv[1][0] != '-') {
    try {
      (void)app.get_subcommand(argv[1]);
      command_name = argv[1];
    } catch (const CLI::OptionNotFound&) {
      std::cerr << "regrasp: error: unknown command '" << argv[1] << "' (see regrasp --help)\n";
      return kExitInputError;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ValidationError& e) {
    // An option's value failed its check ("--jobs: must be 1..256, got 0"): bad input, one line
    // like the commands' own InputErrors.
    std::cerr << "regrasp: error: " << e.what() << "\n";
    return kExitInputError;
  } catch (const CLI::ParseError& e) {
    // One line, pointing to the help of the command whose arguments were wrong.
    const std::string help =
        command_name.empty() ? "regrasp --help" : "regrasp " + command_name + " --help";
    std::cerr << "regrasp: error: " << e.what() << " (run '" << help << "' for usage)\n";
    return kExitInputError;
  }

  try {
    for (const Command& command : commands) {
      if (*command.app) return command.run();
    }
  } catch (const regrasp::base::InputError& e) {
    std::cerr << "regrasp: error: " << e.what() << "\n";
    return kExitInputError;
  } catch (const regrasp::bus::BusError& e) {
    std::cerr << "regrasp: error: " << e.what() << "\n";
    return kExitInternalError;
  } catch (const regrasp::base::InternalError& e) {
    std::cerr << "regrasp: " << e.what() << "\n";
    return kExitInternalError;
  } catch (const std::exception& e) {
    std::cerr << "regrasp: internal error (a bug in regrasp): " << e.what() << "\n";
    return kExitInternalError;
  }
  return kExitInputError;
}
