#pragma once
// One function per subcommand of the penumbra program. Each takes the arguments after the
// subcommand name and returns the process exit code.

#include <string>
#include <vector>

namespace penumbra::app {

enum ExitCode { kOk = 0, kFailure = 1, kUsage = 2, kCancelled = 130 };

int render_command(const std::vector<std::string>& args);
int compare_command(const std::vector<std::string>& args);
int color_command(const std::vector<std::string>& args);
int convert_command(const std::vector<std::string>& args);
int info_command(const std::vector<std::string>& args);

}  // namespace penumbra::app
