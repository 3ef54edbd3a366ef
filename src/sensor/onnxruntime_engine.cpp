// ONNX Runtime backend (1.29 C++ API from third_party/onnxruntime). Compiled only when the build has it.
#include "sensor/inference_engine.hpp"

#ifdef EDGESCENE_HAVE_ONNXRUNTIME
#include <onnxruntime_cxx_api.h>

#include <stdexcept>

namespace edgescene::sensor::detail {

namespace {

Ort::Env& environment() {
  static Ort::Env env(ORT_LOGGING_LEVEL_WARNING, "edgescene");
  return env;
}

class OnnxRuntimeEngine final : public InferenceEngine {
 public:
  OnnxRuntimeEngine(const std::string& path, const EngineOptions& options) : path_(path) {
    Ort::SessionOptions so;
    so.SetIntraOpNumThreads(std::max(1, options.threads));
    so.SetInterOpNumThreads(1);
    so.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
    try {
      session_ = std::make_unique<Ort::Session>(environment(), path.c_str(), so);
    } catch (const Ort::Exception& e) {
      throw std::runtime_error("not a valid ONNX model: " + path + " (onnxruntime: " + e.what() + ")");
    }
    Ort::AllocatorWithDefaultOptions alloc;
    if (session_->GetInputCount() != 1) throw std::runtime_error("model must have exactly one input: " + path);
    input_name_ = session_->GetInputNameAllocated(0, alloc).get();
    for (std::size_t i = 0; i < session_->GetOutputCount(); ++i)
      output_names_.push_back(session_->GetOutputNameAllocated(i, alloc).get());
  }

  std::vector<Tensor> run(const Tensor& input) override {
    std::size_t expected = 1;
    for (auto d : input.shape) expected *= std::size_t(std::max<std::int64_t>(d, 0));
    if (input.shape.empty() || expected != input.data.size())
      throw std::invalid_argument("inference input: data size does not match its shape (" + path_ + ")");
    const Ort::MemoryInfo mem = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);
    Ort::Value in = Ort::Value::CreateTensor<float>(mem, const_cast<float*>(input.data.data()), input.data.size(),
                                                    input.shape.data(), input.shape.size());
    const char* in_name = input_name_.c_str();
    std::vector<const char*> out_names;
    for (const auto& n : output_names_) out_names.push_back(n.c_str());
    std::vector<Ort::Value> outs;
    try {
      outs = session_->Run(Ort::RunOptions{nullptr}, &in_name, &in, 1, out_names.data(), out_names.size());
    } catch (const Ort::Exception& e) {
      throw std::runtime_error("inference failed on " + path_ + ": " + e.what());
    }
    std::vector<Tensor> result(outs.size());
    for (std::size_t i = 0; i < outs.size(); ++i) {
      auto info = outs[i].GetTensorTypeAndShapeInfo();
      result[i].shape = info.GetShape();
      const float* p = outs[i].GetTensorData<float>();
      result[i].data.assign(p, p + info.GetElementCount());
    }
    return result;
  }

  std::string backend_name() const override { return "onnxruntime"; }
  std::vector<std::string> output_names() const override { return output_names_; }

 private:
  std::string path_, input_name_;
  std::vector<std::string> output_names_;
  std::unique_ptr<Ort::Session> session_;
};

}  // namespace

std::unique_ptr<InferenceEngine> make_onnxruntime_engine(const std::string& model_path, const EngineOptions& options) {
  return std::make_unique<OnnxRuntimeEngine>(model_path, options);
}

}  // namespace edgescene::sensor::detail
#endif
