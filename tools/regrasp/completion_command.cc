// regrasp completion bash: prints a bash completion script made from the command line itself
// (the CLI11 app's subcommands and their options), so it never lists a command or an option that
// is gone, nor misses a new one (docs/formats.md §6).
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"

namespace regrasp::cli {
namespace {

// The options of `command` as typed: --long names, then -s short names, in registration order.
std::string OptionWords(const CLI::App& command) {
  std::string words;
  for (const CLI::Option* option : command.get_options()) {
    for (const std::string& name : option->get_lnames())
      words += (words.empty() ? "--" : " --") + name;
    for (const std::string& name : option->get_snames())
      words += (words.empty() ? "-" : " -") + name;
  }
  return words;
}

// The subcommands people use: those shown by --help (a hidden one has an empty group).
std::vector<const CLI::App*> VisibleCommands(const CLI::App& app) {
  std::vector<const CLI::App*> out;
  for (const CLI::App* command : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (!command->get_group().empty()) out.push_back(command);
  }
  return out;
}

}  // namespace

std::string BashCompletion(const CLI::App& app) {
  // The command's name, not the path it was run by (CLI11 names the app after argv[0]).
  const std::string program = "regrasp";
  std::string commands;
  for (const CLI::App* command : VisibleCommands(app))
    commands += (commands.empty() ? "" : " ") + command->get_name();
  std::string script = "# bash completion for " + program + ", made by `" + program +
                       " completion bash` from its own command line.\n"
                       "# Load it with: source <(" +
                       program +
                       " completion bash)\n"
                       "_regrasp() {\n"
                       "  local cur=\"${COMP_WORDS[COMP_CWORD]}\" command=\"\" i words\n"
                       "  for ((i = 1; i < COMP_CWORD; i++)); do\n"
                       "    case \"${COMP_WORDS[i]}\" in\n"
                       "      -*) ;;\n"
                       "      *) command=\"${COMP_WORDS[i]}\"; break ;;\n"
                       "    esac\n"
                       "  done\n"
                       "  case \"$command\" in\n"
                       "    \"\") words=\"" +
                       commands + " " + OptionWords(app) + "\" ;;\n";
  for (const CLI::App* command : VisibleCommands(app))
    script += "    " + command->get_name() + ") words=\"" + OptionWords(*command) + "\" ;;\n";
  script +=
      "    *) words=\"\" ;;\n"
      "  esac\n"
      "  # A command first, an option when the word begins with '-', else files (-o default).\n"
      "  if [[ -z \"$command\" || \"$cur\" == -* ]]; then\n"
      "    COMPREPLY=($(compgen -W \"$words\" -- \"$cur\"))\n"
      "  else\n"
      "    COMPREPLY=()\n"
      "  fi\n"
      "}\n"
      "complete -o default -F _regrasp " +
      program + "\n";
  return script;
}

void AddCompletionCommand(CLI::App& app, Commands& out) {
  auto shell = std::make_shared<std::string>();
  CLI::App* completion = app.add_subcommand(
      "completion", "Print a shell completion script: source <(regrasp completion bash)");
  completion->add_option("SHELL", *shell, "The shell: bash")
      ->required()
      ->check(CLI::IsMember({"bash"}));
  out.push_back({completion, [&app, shell] {
                   std::cout << BashCompletion(app);
                   return kExitOk;
                 }});
}

}  // namespace regrasp::cli
