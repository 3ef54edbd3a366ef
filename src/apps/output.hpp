#pragma once
// Output conventions of every subcommand: progress and tables on stderr/stdout, and with --json
// exactly one JSON object on stdout.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace edgescene::apps {

/// A one-line progress report on stderr ("label  k/n"), rewritten in place on a terminal.
void progress(const std::string& label, long done, long total);

/// A plain text table: header row, then rows; printed to stdout with aligned columns.
void print_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

/// Number formatting for tables ("—" for NaN).
std::string fmt(double value, int decimals = 2);

/// A figure for JSON output: null when it is not finite (no value, e.g. no frames to average).
nlohmann::json number_or_null(double value);

/// Writes `j` to stdout as one JSON object (followed by a newline).
void print_json(const nlohmann::json& j);

}  // namespace edgescene::apps
