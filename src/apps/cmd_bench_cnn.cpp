// `edgescene bench cnn`: the paper's Tables 2 and 3 on this CPU. Per network and backend the median
// time of one inference (input packed, outputs copied out); and the top-down pose step (warp crops +
// MoveNet + copy the heads) for 1..6 person crops, batched in one run vs one run per crop.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/command.hpp"
#include "apps/models_dir.hpp"
#include "apps/output.hpp"
#include "sensor/inference_engine.hpp"
#include "sensor/movenet_pose.hpp"

namespace edgescene::apps {
namespace {

using clock_type = std::chrono::steady_clock;

struct BenchCnnArgs {
  std::string models;
  int runs = 15;
  int threads = 2;
  std::string backend = "auto";
  bool json_out = false;
};

template <class F>
double median_ms(int runs, F&& f) {
  f();  // warm-up (allocations, ORT's first-run graph work)
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = clock_type::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(clock_type::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + long(t.size() / 2), t.end());
  return t[t.size() / 2];
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

/// A textured test image (the timing does not depend on content; no file needed).
ImageU8 test_image(int w, int h) {
  ImageU8 img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = std::uint8_t((x * 3 + y * 7 + c * 50 + (x ^ y)) & 0xff);
  return img;
}

void run(const BenchCnnArgs& a) {
  using namespace sensor;
  const std::string dir = models_dir(a.models);
  std::vector<EngineBackend> backends;
  if (a.backend == "auto" || a.backend == "onnxruntime") {
    if (onnxruntime_available()) backends.push_back(EngineBackend::kOnnxRuntime);
    else if (a.backend == "onnxruntime") throw std::runtime_error("ONNX Runtime backend not built in");
  }
  if (a.backend == "auto" || a.backend == "opencv") backends.push_back(EngineBackend::kOpenCv);

  nlohmann::json out;
  out["cpu"] = cpu_model();
  out["threads"] = a.threads;
  out["runs"] = a.runs;
  out["models"] = nlohmann::json::array();
  struct Net { std::string name, file; int size; };
  const std::vector<Net> nets{{"centernet", "centernet.onnx", 512}, {"movenet-lightning", "movenet-lightning.onnx", 192}};
  for (EngineBackend b : backends)
    for (const Net& n : nets) {
      auto engine = make_inference_engine(dir + "/" + n.file, {b, a.threads});
      Tensor input{{1, n.size, n.size, 3}, std::vector<float>(std::size_t(n.size) * n.size * 3)};
      for (std::size_t i = 0; i < input.size(); ++i) input.data[i] = float((i * 2654435761u >> 9) & 0xff);
      progress("bench cnn " + n.name + " " + engine->backend_name(), 0, 1);
      const double ms = median_ms(a.runs, [&] { engine->run(input); });
      out["models"].push_back({{"name", n.name}, {"backend", engine->backend_name()},
                               {"input", std::to_string(n.size) + "x" + std::to_string(n.size)}, {"ms", ms}});
    }

  // Pose step for 1..6 crops on the first backend (ONNX Runtime when built in).
  MoveNetOptions po;
  po.model = dir + "/movenet-lightning.onnx";
  po.engine = {backends.front(), a.threads};
  MoveNetPose pose(po);
  const ImageU8 img = test_image(848, 480);
  std::vector<Eigen::Vector4d> boxes;
  for (int i = 0; i < 6; ++i) boxes.emplace_back(40 + 130 * i, 60 + 10 * i, 140 + 130 * i, 380 + 10 * i);
  nlohmann::json batch, single;
  for (int n = 1; n <= 6; ++n) {
    progress("bench cnn pose crops", n, 6);
    const std::vector<Eigen::Vector4d> b(boxes.begin(), boxes.begin() + n);
    batch[std::to_string(n)] = median_ms(a.runs, [&] { pose.estimate(img, b); });
    single[std::to_string(n)] = median_ms(a.runs, [&] { pose.estimate_one_by_one(img, b); });
  }
  out["pose_backend"] = backend_name(backends.front());
  out["pose_batch_ms"] = batch;
  out["pose_single_ms"] = single;
  const double ratio = batch["6"].get<double>() / batch["1"].get<double>();
  out["pose_batch_ratio_6_1"] = ratio;
  out["pose_single_ratio_6_1"] = single["6"].get<double>() / single["1"].get<double>();
  out["acceptance"] = {{"target_ratio", 3.0}, {"met", ratio <= 3.0}};
  if (a.json_out) {
    print_json(out);
    return;
  }
  std::printf("CPU: %s, %d intra-op threads, median of %d runs\n", out["cpu"].get<std::string>().c_str(), a.threads, a.runs);
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : out["models"])
    rows.push_back({m["name"], m["backend"], m["input"], fmt(m["ms"].get<double>())});
  print_table({"model", "backend", "input", "ms"}, rows);
  rows.clear();
  for (int n = 1; n <= 6; ++n)
    rows.push_back({std::to_string(n), fmt(batch[std::to_string(n)].get<double>()), fmt(single[std::to_string(n)].get<double>())});
  print_table({"crops", "batched ms", "one by one ms"}, rows);
  std::printf("6 crops batched / 1 crop: %.2f (target <= 3.0, paper's Jetson 3.2): %s\n", ratio, ratio <= 3.0 ? "met" : "NOT met");
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& bench = group(root, "bench", "Benchmarks, side by side with published peers");
  auto a = std::make_shared<BenchCnnArgs>();
  CLI::App* c = bench.add_subcommand("cnn", "Time the sensor's networks per backend and the batched pose step for 1..6 crops");
  c->add_option("--models", a->models, "Directory of the converted networks (default: third_party/models)");
  c->add_option("--runs", a->runs, "Timed runs per figure (median; default 15, after one warm-up)");
  c->add_option("--threads", a->threads, "Intra-op threads (default 2: this machine's cores)");
  c->add_option("--backend", a->backend, "auto (all built in), onnxruntime or opencv")
      ->check(CLI::IsMember({"auto", "onnxruntime", "opencv"}));
  c->add_flag("--json", a->json_out, "Print one JSON object with the results on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
