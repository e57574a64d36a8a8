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

/// The option of `visible` closest to the unknown `given` ("--widht" -> "width"): at most two
/// edits away (one for names of up to four letters; a swap of neighbours is one), else empty.
inline std::string nearest_option(const boost::program_options::options_description& visible,
                                  std::string given) {
  while (!given.empty() && given[0] == '-') given.erase(0, 1);
  given = given.substr(0, given.find('='));
  // Edits between two names, a swap of neighbours counting as one ("pgn" -> "png").
  const auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
    for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
    for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
    for (size_t i = 1; i <= a.size(); ++i)
      for (size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min(
            {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1] ? 1 : 0)});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[a.size()][b.size()];
  };
  std::string best;
  size_t best_distance = given.size() <= 4 ? 2 : 3;
  for (const auto& option : visible.options()) {
    const std::string name = option->long_name();
    const size_t d = distance(given, name);
    if (!name.empty() && d < best_distance) best = name, best_distance = d;
  }
  return best;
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
