#pragma once
/// @file
/// The authenticated bus's options of every cdi process (messages/auth.h,
/// docs/guides/security.md): --key-file, --permissions and --insecure.
#include <CLI/CLI.hpp>
#include <string>

#include "cdi/messages/auth.h"

namespace cdi::apps {

/// Adds --key-file, --permissions and --insecure to `app`, filling `s`.
inline void AddSecurityOptions(CLI::App& app, messages::BusSecurity* s) {
  app.add_option("--key-file", s->key_file,
                 "the bus key file (mode 0600; cdi-run makes one per run): every datagram is "
                 "signed with it and "
                 "every datagram received is checked against it")
      ->check(CLI::ExistingFile);
  app.add_option("--permissions", s->permissions,
                 "the publishing permission table (YAML; default: "
                 "config/security/permissions.yaml's, built in)")
      ->check(CLI::ExistingFile);
  app.add_option("--run-id", s->run_id,
                 "with an installed key file: this run's id (public; cdi-run makes one per run), from which "
                 "the run's keys are derived, so that no other run's datagrams authenticate");
  app.add_flag("--insecure", s->insecure,
               "accept unsigned datagrams (third-party LCM tools); loud on stderr, stated in "
               "HEALTH and the report");
}

}  // namespace cdi::apps
