#include "apps/models_dir.hpp"

#include <cstdlib>

namespace edgescene::apps {

std::string models_dir(const std::string& option) {
  if (!option.empty()) return option;
  if (const char* env = std::getenv("EDGESCENE_MODELS"); env && *env) return env;
  return EDGESCENE_DEFAULT_MODELS;
}

}  // namespace edgescene::apps
