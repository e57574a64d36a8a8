#pragma once
// Command-line parsing shared by the subcommands: Boost.Program_options with positional
// arguments, usage errors that point at --help, and --help itself.

#include <boost/program_options.hpp>

#include <algorithm>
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

/// The option of `visible` closest to the unknown `given` ("--widht" -> "width"), or empty
/// (penumbra::nearest_name).
inline std::string nearest_option(const boost::program_options::options_description& visible,
                                  std::string given) {
  while (!given.empty() && given[0] == '-') given.erase(0, 1);
  given = given.substr(0, given.find('='));
  std::vector<std::string> names;
  for (const auto& option : visible.options()) names.push_back(option->long_name());
  return nearest_name(given, names);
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
  } catch (const po::unknown_option& e) {
    std::string what = e.what();
    if (const std::string near = nearest_option(visible, e.get_option_name()); !near.empty())
      what += " (did you mean --" + near + "?)";
    return usage_error(command, what);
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
