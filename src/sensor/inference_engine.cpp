// make_inference_engine: file checks shared by both backends, then the backend's own loader.
#include "sensor/inference_engine.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace edgescene::sensor {

bool onnxruntime_available() {
#ifdef EDGESCENE_HAVE_ONNXRUNTIME
  return true;
#else
  return false;
#endif
}

const char* backend_name(EngineBackend backend) {
  switch (backend) {
    case EngineBackend::kOnnxRuntime:
      return "onnxruntime";
    case EngineBackend::kOpenCv:
      return "opencv";
    default:
      return "auto";
  }
}

std::string model_file(const std::string& dir, const std::string& name, EngineBackend backend) {
  if (backend == EngineBackend::kAuto && onnxruntime_available()) backend = EngineBackend::kOnnxRuntime;
  const std::string ort = dir + "/" + name + ".ort.onnx";
  std::error_code ec;
  if (backend == EngineBackend::kOnnxRuntime && std::filesystem::is_regular_file(ort, ec)) return ort;
  return dir + "/" + name + ".onnx";
}

std::unique_ptr<InferenceEngine> make_inference_engine(const std::string& model_path, const EngineOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(model_path, ec))
    throw std::runtime_error("model file not found: " + model_path + " (run scripts/fetch_models)");
  if (fs::file_size(model_path, ec) == 0 || !std::ifstream(model_path, std::ios::binary).good())
    throw std::runtime_error("model file empty or unreadable: " + model_path);
  EngineBackend backend = options.backend;
  if (backend == EngineBackend::kAuto)
    backend = onnxruntime_available() ? EngineBackend::kOnnxRuntime : EngineBackend::kOpenCv;
  if (backend == EngineBackend::kOnnxRuntime) {
    if (!onnxruntime_available())
      throw std::runtime_error("ONNX Runtime backend not built in (run scripts/fetch_models and reconfigure); model " +
                               model_path);
    return detail::make_onnxruntime_engine(model_path, options);
  }
  return detail::make_opencv_engine(model_path, options);
}

}  // namespace edgescene::sensor
