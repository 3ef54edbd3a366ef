// InferenceEngine: both backends against the original TF.js runtime's outputs on a fixed input (the
// converter test), against each other, with a dynamic batch, and on bad model files.
#include "sensor/inference_engine.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model_files.hpp"
#include "test_data.hpp"

namespace edgescene::sensor {
namespace {

using test::model_path;
using test::third_party_dir;

std::vector<float> read_f32(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::vector<float> v(std::filesystem::file_size(p) / sizeof(float));
  f.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
  return v;
}

/// Golden tensors are NHWC (TF.js); the converted networks output NCHW. Max |Δ| over the tensor, and
/// the golden's max |value| for the relative tolerance.
struct Diff {
  double max_abs = 0, scale = 0;
};
Diff compare_nchw_to_nhwc(const Tensor& ours, const std::vector<float>& golden, const std::vector<int>& nhwc) {
  const int n = nhwc[0], h = nhwc[1], w = nhwc[2], c = nhwc[3];
  EXPECT_EQ(ours.shape, (std::vector<std::int64_t>{n, c, h, w}));
  Diff d;
  if (ours.data.size() != golden.size()) {
    ADD_FAILURE() << "size " << ours.data.size() << " vs golden " << golden.size();
    return d;
  }
  for (int b = 0; b < n; ++b)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int k = 0; k < c; ++k) {
          const double g = golden[((std::size_t(b) * h + y) * w + x) * c + k];
          const double o = ours.data[((std::size_t(b) * c + k) * h + y) * w + x];
          d.max_abs = std::max(d.max_abs, std::abs(o - g));
          d.scale = std::max(d.scale, std::abs(g));
        }
  return d;
}

std::vector<EngineBackend> backends() {
  std::vector<EngineBackend> b{EngineBackend::kOpenCv};
  if (onnxruntime_available()) b.insert(b.begin(), EngineBackend::kOnnxRuntime);
  return b;
}

/// `variant` "" = the portable file (both backends), "ort" = the ONNX-Runtime-only file (ReLU6 as Clip).
void check_golden(const std::string& model, const std::string& variant = "") {
  ES_REQUIRE_FILE(
      onnx, variant.empty() ? model_path(model) : third_party_dir() / "models" / (model + "." + variant + ".onnx"));
  ES_REQUIRE_FILE(dir, third_party_dir() / "golden" / model);
  const auto meta = nlohmann::json::parse(std::ifstream(dir / "golden.json"));
  Tensor input;
  for (int d : meta["input"]["shape"]) input.shape.push_back(d);
  input.data = read_f32(dir / meta["input"]["file"].get<std::string>());
  std::vector<EngineBackend> bs = backends();
  if (variant == "ort") bs = {EngineBackend::kOnnxRuntime};
  if (variant == "ort" && !onnxruntime_available()) GTEST_SKIP() << "ONNX Runtime not built in";
  for (EngineBackend backend : bs) {
    auto engine = make_inference_engine(onnx.string(), {backend, 2});
    const std::vector<Tensor> outs = engine->run(input);
    const auto names = engine->output_names();
    ASSERT_EQ(outs.size(), meta["outputs"].size());
    for (const auto& [name, spec] : meta["outputs"].items()) {
      const auto it = std::find(names.begin(), names.end(), name);
      ASSERT_NE(it, names.end()) << name;
      const Diff d =
          compare_nchw_to_nhwc(outs[std::size_t(it - names.begin())], read_f32(dir / spec["file"].get<std::string>()),
                               spec["shape"].get<std::vector<int>>());
      // ~1e-3 relative to the tensor's range (fp32 re-association across runtimes; the weights are fp16).
      EXPECT_LE(d.max_abs, 1e-3 * std::max(1.0, d.scale)) << model << "/" << name << " on " << engine->backend_name();
      std::cerr << model << "/" << name << " " << engine->backend_name() << ": max |d| " << d.max_abs << " (range "
                << d.scale << ")\n";
    }
  }
}

TEST(InferenceEngine, MoveNetMatchesTfjsGolden) { check_golden("movenet-lightning"); }
TEST(InferenceEngine, MoveNetOrtVariantMatchesTfjsGolden) { check_golden("movenet-lightning", "ort"); }
TEST(InferenceEngine, MoveNetThunderMatchesTfjsGolden) { check_golden("movenet-thunder"); }
TEST(InferenceEngine, MoveNetThunderOrtVariantMatchesTfjsGolden) { check_golden("movenet-thunder", "ort"); }
TEST(InferenceEngine, CenterNetOrtVariantMatchesTfjsGolden) { check_golden("centernet", "ort"); }
TEST(InferenceEngine, CenterNetMatchesTfjsGolden) { check_golden("centernet"); }

TEST(InferenceEngine, BackendsAgreeAndBatchIsDynamic) {
  ES_REQUIRE_FILE(onnx, model_path("movenet-lightning"));
  if (!onnxruntime_available()) GTEST_SKIP() << "ONNX Runtime backend not built in";
  auto ort = make_inference_engine(onnx.string(), {EngineBackend::kOnnxRuntime, 2});
  auto ocv = make_inference_engine(onnx.string(), {EngineBackend::kOpenCv, 2});
  EXPECT_EQ(ort->output_names(), ocv->output_names());
  Tensor one{{1, 192, 192, 3}, std::vector<float>(192 * 192 * 3)};
  for (std::size_t i = 0; i < one.data.size(); ++i) one.data[i] = float((i * 2654435761u >> 8) % 256);
  Tensor three{{3, 192, 192, 3}, {}};
  for (int b = 0; b < 3; ++b)
    for (float v : one.data) three.data.push_back(b == 1 ? v : 255.0f - v);  // crop 1 is `one`
  for (auto* engine : {ort.get(), ocv.get()}) {
    const auto single = engine->run(one);
    const auto batch = engine->run(three);
    ASSERT_EQ(single.size(), batch.size());
    for (std::size_t o = 0; o < single.size(); ++o) {
      ASSERT_EQ(batch[o].shape[0], 3);
      const std::size_t per = single[o].size();
      double diff = 0;
      for (std::size_t i = 0; i < per; ++i)
        diff = std::max(diff, double(std::abs(batch[o].data[per + i] - single[o].data[i])));
      EXPECT_LT(diff, 1e-4) << engine->backend_name() << " output " << o;
    }
  }
  const auto a = ort->run(one), b = ocv->run(one);
  for (std::size_t o = 0; o < a.size(); ++o) {
    double diff = 0;
    for (std::size_t i = 0; i < a[o].size(); ++i) diff = std::max(diff, double(std::abs(a[o].data[i] - b[o].data[i])));
    EXPECT_LT(diff, 1e-3) << "output " << o;
  }
}

TEST(InferenceEngine, MissingModelIsAClearError) {
  for (EngineBackend backend : {EngineBackend::kAuto, EngineBackend::kOpenCv, EngineBackend::kOnnxRuntime}) {
    try {
      make_inference_engine("/nonexistent/model.onnx", {backend, 1});
      ADD_FAILURE() << "no error for a missing file";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("/nonexistent/model.onnx"), std::string::npos) << e.what();
    }
  }
}

TEST(InferenceEngine, CorruptModelIsAClearError) {
  const auto path = std::filesystem::temp_directory_path() / "edgescene_corrupt_model.onnx";
  std::ofstream(path) << "this is not an onnx protobuf \x01\x02\x03 at all";
  for (EngineBackend backend : backends()) {
    try {
      make_inference_engine(path.string(), {backend, 1});
      ADD_FAILURE() << "no error for a corrupt file on " << backend_name(backend);
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  }
  std::ofstream(path, std::ios::trunc).close();  // empty file
  EXPECT_THROW(make_inference_engine(path.string(), {EngineBackend::kOpenCv, 1}), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(InferenceEngine, UnavailableBackendIsAClearError) {
  if (onnxruntime_available()) GTEST_SKIP() << "ONNX Runtime is built in";
  ES_REQUIRE_FILE(onnx, model_path("movenet-lightning"));
  EXPECT_THROW(make_inference_engine(onnx.string(), {EngineBackend::kOnnxRuntime, 1}), std::runtime_error);
}

TEST(InferenceEngine, InputShapeMismatchThrows) {
  ES_REQUIRE_FILE(onnx, model_path("movenet-lightning"));
  for (EngineBackend backend : backends()) {
    auto engine = make_inference_engine(onnx.string(), {backend, 1});
    EXPECT_THROW(engine->run(Tensor{{1, 192, 192, 3}, std::vector<float>(10)}), std::invalid_argument);
  }
}

TEST(InferenceEngine, ModelFilePicksTheOrtVariantOnlyForOnnxRuntime) {
  namespace fs = std::filesystem;
  const fs::path dir = ::edgescene::test::binary_dir() / "model_file_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "net.onnx") << "x";
  const std::string d = dir.string();
  EXPECT_EQ(model_file(d, "net", EngineBackend::kOnnxRuntime), d + "/net.onnx");  // no variant: portable
  std::ofstream(dir / "net.ort.onnx") << "x";
  EXPECT_EQ(model_file(d, "net", EngineBackend::kOnnxRuntime), d + "/net.ort.onnx");
  EXPECT_EQ(model_file(d, "net", EngineBackend::kOpenCv), d + "/net.onnx");
  EXPECT_EQ(model_file(d, "net", EngineBackend::kAuto),
            onnxruntime_available() ? d + "/net.ort.onnx" : d + "/net.onnx");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace edgescene::sensor
