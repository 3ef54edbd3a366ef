#pragma once
// Where the CLI finds the converted networks: --models, else $EDGESCENE_MODELS, else the source tree's
// third_party/models (scripts/fetch_models writes them there).
#include <cstdlib>
#include <string>

namespace edgescene::apps {

inline std::string models_dir(const std::string& option) {
  if (!option.empty()) return option;
  if (const char* env = std::getenv("EDGESCENE_MODELS"); env && *env) return env;
  return EDGESCENE_DEFAULT_MODELS;
}

}  // namespace edgescene::apps
