// OpenCV 4.6 DNN backend: the same converted ONNX files (ReLU6 written as Relu − Relu, no Clip inputs).
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <string_view>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "sensor/inference_engine.hpp"

namespace edgescene::sensor::detail {

namespace {

/// The graph's output names in the file's order (OpenCV lists its unconnected outputs sorted by name).
/// A minimal protobuf wire-format walk: ModelProto.graph (field 7) → GraphProto.output (field 12) →
/// ValueInfoProto.name (field 1). Empty when the file does not parse that far.
std::vector<std::string> onnx_output_names(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  struct Field {
    int number = 0, wire = 0;
    std::uint64_t value = 0;
    std::string_view payload;
  };
  auto varint = [](std::string_view& s, std::uint64_t& v) {
    v = 0;
    for (int shift = 0; !s.empty() && shift < 64; shift += 7) {
      const auto b = std::uint8_t(s.front());
      s.remove_prefix(1);
      v |= std::uint64_t(b & 0x7f) << shift;
      if (!(b & 0x80)) return true;
    }
    return false;
  };
  auto fields = [&](std::string_view s) {
    std::vector<Field> out;
    while (!s.empty()) {
      std::uint64_t key = 0;
      if (!varint(s, key)) break;
      Field fl{int(key >> 3), int(key & 7), 0, {}};
      if (fl.wire == 0) {
        if (!varint(s, fl.value)) break;
      } else if (fl.wire == 2) {
        std::uint64_t len = 0;
        if (!varint(s, len) || len > s.size()) break;
        fl.payload = s.substr(0, len);
        s.remove_prefix(len);
      } else if (fl.wire == 1 || fl.wire == 5) {
        const std::size_t n = fl.wire == 1 ? 8 : 4;
        if (s.size() < n) break;
        s.remove_prefix(n);
      } else {
        break;
      }
      out.push_back(fl);
    }
    return out;
  };
  std::vector<std::string> names;
  for (const Field& g : fields(bytes))
    if (g.number == 7 && g.wire == 2)
      for (const Field& o : fields(g.payload))
        if (o.number == 12 && o.wire == 2)
          for (const Field& n : fields(o.payload))
            if (n.number == 1 && n.wire == 2) names.emplace_back(n.payload);
  return names;
}

class OpenCvEngine final : public InferenceEngine {
 public:
  OpenCvEngine(const std::string& path, const EngineOptions& options)
      : path_(path), threads_(std::max(1, options.threads)) {
    try {
      net_ = cv::dnn::readNetFromONNX(path);
    } catch (const cv::Exception& e) {
      throw std::runtime_error("not a valid ONNX model: " + path + " (opencv: " + e.what() + ")");
    }
    if (net_.empty()) throw std::runtime_error("not a valid ONNX model: " + path + " (opencv loaded an empty net)");
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    output_names_ = onnx_output_names(path);
    std::vector<std::string> listed = net_.getUnconnectedOutLayersNames(), sorted = output_names_;
    std::sort(listed.begin(), listed.end());
    std::sort(sorted.begin(), sorted.end());
    if (sorted != listed) output_names_ = net_.getUnconnectedOutLayersNames();  // names differ: OpenCV's own
  }

  std::vector<Tensor> run(const Tensor& input) override {
    std::size_t expected = 1;
    for (auto d : input.shape) expected *= std::size_t(std::max<std::int64_t>(d, 0));
    if (input.shape.empty() || expected != input.data.size())
      throw std::invalid_argument("inference input: data size does not match its shape (" + path_ + ")");
    std::vector<int> dims(input.shape.begin(), input.shape.end());
    const cv::Mat blob(int(dims.size()), dims.data(), CV_32F, const_cast<float*>(input.data.data()));
    std::vector<cv::Mat> outs;
    const int saved = cv::getNumThreads();
    cv::setNumThreads(threads_);
    try {
      net_.setInput(blob);
      net_.forward(outs, output_names_);
    } catch (const cv::Exception& e) {
      cv::setNumThreads(saved);
      throw std::runtime_error("inference failed on " + path_ + ": " + e.what());
    }
    cv::setNumThreads(saved);
    std::vector<Tensor> result(outs.size());
    for (std::size_t i = 0; i < outs.size(); ++i) {
      const cv::Mat m = outs[i].isContinuous() ? outs[i] : outs[i].clone();
      for (int d = 0; d < m.dims; ++d) result[i].shape.push_back(m.size[d]);
      const float* p = m.ptr<float>();
      result[i].data.assign(p, p + m.total());
    }
    return result;
  }

  std::string backend_name() const override { return "opencv"; }
  std::vector<std::string> output_names() const override { return output_names_; }

 private:
  std::string path_;
  int threads_;
  cv::dnn::Net net_;
  std::vector<std::string> output_names_;
};

}  // namespace

std::unique_ptr<InferenceEngine> make_opencv_engine(const std::string& model_path, const EngineOptions& options) {
  return std::make_unique<OpenCvEngine>(model_path, options);
}

}  // namespace edgescene::sensor::detail
