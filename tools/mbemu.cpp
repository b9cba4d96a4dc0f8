// mbemu: the command-line tool. Subcommands register themselves (see cli.hpp).
// Exit status: 0 success, 1 failure at run time (bad file, bad data), 2 bad usage.

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "tools/cli.hpp"

namespace {

void print_help(std::ostream& os) {
  os << "mbemu — multibeam echo sounder emulator tools\n\nusage: mbemu COMMAND [options]\n\n"
        "commands:\n";
  for (const auto& c : mbemu::tools::commands()) {
    std::string name(c.name);
    os << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ') << c.summary
       << '\n';
  }
  os << "\n`mbemu COMMAND --help` describes a command's options.\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mbemu::tools;
  if (argc < 2) {
    print_help(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_help(std::cout);
    return 0;
  }
  const Command* command = nullptr;
  for (const Command& c : commands())
    if (c.name == name) command = &c;
  if (command == nullptr) {
    std::cerr << "mbemu: unknown command '" << name << "'\n\n";
    print_help(std::cerr);
    return 2;
  }
  std::vector<std::string> rest(argv + 2, argv + argc);
  for (const std::string& a : rest) {
    if (a == "--help" || a == "-h") {
      std::cout << usage_of(*command);
      return 0;
    }
  }
  try {
    const Args args(command->name, command->options, rest);
    return command->run(args);
  } catch (const UsageError& e) {
    std::cerr << "mbemu " << name << ": " << e.what() << "\n\n" << usage_of(*command);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mbemu " << name << ": error: " << e.what() << '\n';
    return 1;
  }
}
