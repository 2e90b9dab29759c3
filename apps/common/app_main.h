#pragma once
/// @file
/// What every cdi process's main() shares: the LCM options and the
/// top-level error report (a config or start-up error names itself and
/// exits 1).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

namespace cdi {

/// --lcm-url and --prefix.
inline void AddLcmOptions(CLI::App& app, std::string* url, std::string* prefix) {
  app.add_option("--lcm-url", *url, "LCM URL")->capture_default_str();
  app.add_option("--prefix", *prefix, "channel prefix")->capture_default_str();
}

/// Runs body() and turns an exception into "<name>: <what>" and exit code 1.
template <typename Body>
int RunMain(const char* name, Body&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
}

}  // namespace cdi
