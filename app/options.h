#pragma once
// Command-line parsing shared by the subcommands: Boost.Program_options with positional
// arguments, usage errors that point at --help, and --help itself.

#include <boost/program_options.hpp>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "penumbra/text.h"

namespace penumbra::app {

/// A positional argument, in order.
struct Positional {
  const char* name;
  std::string* value;
};

/// Prints "penumbra COMMAND: WHAT" and the --help hint; returns kUsage.
inline int usage_error(const char* command, const std::string& what) {
  std::fprintf(stderr, "penumbra %s: %s\n(see penumbra %s --help)\n", command, what.c_str(),
               command);
  return kUsage;
}

/// Parses `args` against `visible` options and `positional` arguments into `vm`. Returns the
/// exit code when the command should stop now (a usage error, or --help printed), else nullopt.
/// Positional arguments after `positional` go to `rest` when given (else they are an error).
inline std::optional<int> parse_command_line(
    const char* command, const std::vector<std::string>& args,
    const boost::program_options::options_description& visible,
    const std::vector<Positional>& positional, boost::program_options::variables_map& vm,
    std::vector<std::string>* rest = nullptr) {
  namespace po = boost::program_options;
  po::options_description hidden, all;
  po::positional_options_description order;
  for (const Positional& p : positional) {
    hidden.add_options()(p.name, po::value(p.value));
    order.add(p.name, 1);
  }
  if (rest) {  // every further positional argument
    hidden.add_options()("rest", po::value(rest)->composing());
    order.add("rest", -1);
  }
  all.add(visible).add(hidden);
  try {
    po::store(po::command_line_parser(args).options(all).positional(order).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    return usage_error(command, e.what());
  }
  if (vm.count("help")) {
    std::cout << visible << "\n";
    return kOk;
  }
  return std::nullopt;
}

}  // namespace penumbra::app
