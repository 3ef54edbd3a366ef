#pragma once
// Where the CLI finds the converted networks: --models, else $EDGESCENE_MODELS, else the source tree's
// third_party/models (scripts/fetch_models writes them there).
#include <string>

namespace edgescene::apps {

std::string models_dir(const std::string& option);

}  // namespace edgescene::apps
