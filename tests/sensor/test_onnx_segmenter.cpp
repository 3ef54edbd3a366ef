#include "sensor/onnx_segmenter.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "test_data.hpp"

namespace edgescene::sensor {
namespace {

namespace fs = std::filesystem;

// A 1 × 1 convolution 3 → 16 classes (weight[c][k] = (c + 1) · (k − 1) / 100, bias c / 10) on a fixed
// 8 × 6 NCHW input, written by Debian's python3-onnx. Returns the path, or empty when python fails.
fs::path tiny_segmentation_model() {
  // Per process: ctest -j runs these tests in parallel processes.
  const fs::path dir = fs::temp_directory_path() / ("edgescene_onnx_segmenter_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path model = dir / "conv1x1_16.onnx", script = dir / "make_model.py";
  std::ofstream(script) << R"(import sys, numpy as np, onnx
from onnx import helper, TensorProto, numpy_helper
C = 16
w = np.array([[(c + 1) * (k - 1) / 100.0 for k in range(3)] for c in range(C)], np.float32).reshape(C, 3, 1, 1)
b = np.array([c / 10.0 for c in range(C)], np.float32)
g = helper.make_graph([helper.make_node('Conv', ['image', 'w', 'b'], ['logits'], kernel_shape=[1, 1])], 'seg',
    [helper.make_tensor_value_info('image', TensorProto.FLOAT, [1, 3, 6, 8])],
    [helper.make_tensor_value_info('logits', TensorProto.FLOAT, [1, C, 6, 8])],
    [numpy_helper.from_array(w, 'w'), numpy_helper.from_array(b, 'b')])
m = helper.make_model(g, opset_imports=[helper.make_opsetid('', 11)])
m.ir_version = 7
onnx.checker.check_model(m)
onnx.save(m, sys.argv[1])
)";
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + model.string() + " 2>&1";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(model)) return {};
  return model;
}

std::vector<EngineBackend> backends() {
  std::vector<EngineBackend> b{EngineBackend::kOpenCv};
  if (onnxruntime_available()) b.push_back(EngineBackend::kOnnxRuntime);
  return b;
}

SensorFrame frame_of(int w, int h) {
  SensorFrame f;
  f.rgb = ImageU8(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      f.rgb.at(x, y, 0) = static_cast<std::uint8_t>(10 * x);
      f.rgb.at(x, y, 1) = static_cast<std::uint8_t>(20 * y);
      f.rgb.at(x, y, 2) = static_cast<std::uint8_t>(7 + x + y);
    }
  return f;
}

TEST(OnnxSegmenter, TinyConvModelGivesTheExpectedLogits) {
  const fs::path model = tiny_segmentation_model();
  if (model.empty()) {
    if (test::in_ci()) FAIL() << "python3-onnx could not write the test model";
    GTEST_SKIP() << "python3 with onnx not available";
  }
  const SensorFrame f = frame_of(8, 6);
  for (const EngineBackend backend : backends()) {
    OnnxSegmenterOptions o;
    o.model = model.string();
    o.engine.backend = backend;
    o.input_width = 8;
    o.input_height = 6;
    o.mean = {100, 50, 0};
    o.scale = {0.5f, 1, 2};
    OnnxSegmenter seg(o);
    const ClassLogits L = seg.segment(f, {});
    ASSERT_TRUE(L.consistent());
    EXPECT_EQ(L.num_classes, 16);
    EXPECT_EQ(L.width, 8);
    EXPECT_EQ(L.height, 6);
    EXPECT_EQ(L.image_width, 8);
    EXPECT_EQ(L.image_height, 6);
    double max_err = 0;
    for (int c = 0; c < 16; ++c)
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 8; ++x) {
          double expected = c / 10.0;
          for (int k = 0; k < 3; ++k)
            expected += (c + 1) * (k - 1) / 100.0 * (f.rgb.at(x, y, k) - o.mean[k]) * o.scale[k];
          max_err = std::max(max_err, std::abs(L.plane(c)[y * 8 + x] - expected));
        }
    EXPECT_LT(max_err, 1e-4) << backend_name(backend);
  }
}

TEST(OnnxSegmenter, ResizesTheFrameAndKeepsTheImageMapping) {
  const fs::path model = tiny_segmentation_model();
  if (model.empty()) GTEST_SKIP() << "python3 with onnx not available";
  OnnxSegmenterOptions o;
  o.model = model.string();
  o.input_width = 8;
  o.input_height = 6;
  OnnxSegmenter seg(o);
  // A uniform 64 × 48 frame: resizing keeps it uniform, so every cell has the same logits.
  SensorFrame f;
  f.rgb = ImageU8(64, 48, 3, 100);
  const ClassLogits L = seg.segment(f, {});
  EXPECT_EQ(L.image_width, 64);
  EXPECT_EQ(L.image_height, 48);
  EXPECT_EQ(L.width, 8);
  const double expected = 15 / 10.0 + 16 * (-1 + 0 + 1) / 100.0 * 100;  // class 15: bias 1.5, weights −.16 0 .16
  EXPECT_NEAR(L.plane(15)[3 * 8 + 5], expected, 1e-4);
}

TEST(OnnxSegmenter, BadInputAndMissingModelAreErrors) {
  OnnxSegmenterOptions o;
  o.model = "/nonexistent/segmentation.onnx";
  EXPECT_THROW(OnnxSegmenter{o}, std::runtime_error);
  o.input_width = 0;
  EXPECT_THROW(OnnxSegmenter{o}, std::invalid_argument);
  const fs::path model = tiny_segmentation_model();
  if (model.empty()) GTEST_SKIP() << "python3 with onnx not available";
  o.model = model.string();
  o.input_width = 8;
  o.input_height = 6;
  OnnxSegmenter seg(o);
  EXPECT_THROW(seg.segment(SensorFrame{}, {}), std::invalid_argument);
  o.output_index = 3;
  OnnxSegmenter bad(o);
  EXPECT_THROW(bad.segment(frame_of(8, 6), {}), std::runtime_error);
}

}  // namespace
}  // namespace edgescene::sensor
