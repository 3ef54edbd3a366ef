#pragma once
// Running the CLI as a child process in process tests: start it, wait for it with a bound, read what it
// wrote.
#include <sys/types.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace edgescene::test {

/// Starts `edgescene args…` with stdout to `out` (stderr discarded); returns its pid.
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& out);

/// Waits at most timeout_s for the process; kills it when it overstays. Exit code, or −1.
int wait_for(pid_t pid, double timeout_s);

/// Whether `f` exists within `seconds`.
bool wait_for_file(const std::filesystem::path& f, int seconds);

/// The JSON object in file `p` (a discarded value when it does not parse).
nlohmann::json read_json(const std::filesystem::path& p);

}  // namespace edgescene::test
