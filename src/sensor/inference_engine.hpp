#pragma once
// One interface for running a converted network (ONNX file) on the CPU, with an ONNX Runtime backend
// and an OpenCV DNN backend behind it. No ONNX Runtime or OpenCV header leaks out of here.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace edgescene::sensor {

struct Tensor {
  std::vector<std::int64_t> shape;  ///< e.g. {N, H, W, C}
  std::vector<float> data;          ///< row-major
  std::size_t size() const { return data.size(); }
};

enum class EngineBackend { kAuto, kOnnxRuntime, kOpenCv };

struct EngineOptions {
  EngineBackend backend = EngineBackend::kAuto;  ///< kAuto: ONNX Runtime when built in, else OpenCV
  int threads = 2;                               ///< intra-op threads (this machine: 2 cores)
  /// ONNX Runtime's pool threads spin while waiting for work. Off: measured on this shared 2-core VM
  /// (load 8), MoveNet 6 crops median 57 ms without spinning vs 103 ms with, 1 crop 12 vs 21 ms: a
  /// spinning thread takes the core from the one doing the work. An idle, dedicated sensor may prefer on.
  bool spin = false;
};

class InferenceEngine {
 public:
  virtual ~InferenceEngine() = default;
  /// Runs the network on one input (batch in the first dimension); outputs in the model's order.
  virtual std::vector<Tensor> run(const Tensor& input) = 0;
  virtual std::string backend_name() const = 0;  ///< "onnxruntime" | "opencv"
  virtual std::vector<std::string> output_names() const = 0;
};

/// Opens a model. Throws std::runtime_error naming the file when it is missing, unreadable or not a
/// valid model, or when the requested backend is not built in.
std::unique_ptr<InferenceEngine> make_inference_engine(const std::string& model_path,
                                                       const EngineOptions& options = {});

/// The file of network `name` in `dir` for a backend: ONNX Runtime (also kAuto when built in) takes
/// `<name>.ort.onnx` when it exists (ReLU6 as one Clip, which ORT fuses into the convolution: measured
/// 2× faster, docs/sensor-inference.md), everything else the portable `<name>.onnx` (ReLU6 as
/// Relu(x) − Relu(x − 6), which OpenCV 4.6 reads).
std::string model_file(const std::string& dir, const std::string& name, EngineBackend backend);

/// True when this build has the ONNX Runtime backend (third_party/onnxruntime was present at configure).
bool onnxruntime_available();
/// "onnxruntime" | "opencv" | "auto".
const char* backend_name(EngineBackend backend);

namespace detail {
// The two backends (onnxruntime_engine.cpp, opencv_engine.cpp); the file is known to exist and be readable.
std::unique_ptr<InferenceEngine> make_onnxruntime_engine(const std::string& model_path, const EngineOptions& options);
std::unique_ptr<InferenceEngine> make_opencv_engine(const std::string& model_path, const EngineOptions& options);
}  // namespace detail

}  // namespace edgescene::sensor
