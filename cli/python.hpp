#pragma once
// Runs an embedded Python script (plots) with the system's python3.

#include <string>
#include <vector>

namespace dynkern::cli {

/// Writes `script` to a temporary file and runs it with /usr/bin/python3 (or
/// python3 from PATH) and `args`; throws std::runtime_error with a one-line
/// explanation when Python or matplotlib is missing or the script fails.
void run_python(const std::string& script, const std::vector<std::string>& args, const std::string& purpose);

}  // namespace dynkern::cli
