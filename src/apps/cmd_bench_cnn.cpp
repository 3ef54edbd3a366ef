// `edgescene bench cnn`: the paper's Tables 2 and 3 on this CPU. Per network (CenterNet and every
// selectable pose model) and backend the median time of one inference (input packed, outputs copied
// out; ONNX Runtime on both its own and the portable file); and the top-down pose step (warp crops +
// MoveNet `--pose-model` + copy the heads) for 1..6 person crops,
// batched in one run vs one run per crop, alternating, with the machine's load average recorded.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/bench_util.hpp"
#include "apps/command.hpp"
#include "apps/models_dir.hpp"
#include "apps/output.hpp"
#include "sensor/inference_engine.hpp"
#include "sensor/movenet_pose.hpp"
#include "sensor/pose_model.hpp"

namespace edgescene::apps {
namespace {

struct BenchCnnArgs {
  std::string models;
  int runs = 15;
  int threads = 2;
  bool spin = false;
  bool intra_op = false;  // the pose step on one session with intra-op threads instead of split crops
  std::string backend = "auto";
  std::string pose_model = sensor::kLivePoseModel;  // the batched pose step's network
  bool json_out = false;
};

double quantile(std::vector<double> t, double q) {
  std::sort(t.begin(), t.end());
  return t[std::size_t(q * double(t.size() - 1) + 0.5)];
}

template <class F>
double median_ms(int runs, F&& f) {
  f();  // warm-up (allocations, ORT's first-run graph work)
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = clock_type::now();
    f();
    t.push_back(ms_since(t0));
  }
  return quantile(t, 0.5);
}

/// 1-minute load average (the machine is shared: the figures depend on it), −1 when unknown.
double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

/// A textured test image (the timing does not depend on content; no file needed).
ImageU8 test_image(int w, int h) {
  ImageU8 img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = std::uint8_t((x * 3 + y * 7 + c * 50 + (x ^ y)) & 0xff);
  return img;
}

/// The backends to time: all built in (auto) or the one asked for.
std::vector<sensor::EngineBackend> select_backends(const std::string& name) {
  using sensor::EngineBackend;
  std::vector<EngineBackend> backends;
  if (name == "auto" || name == "onnxruntime") {
    if (sensor::onnxruntime_available())
      backends.push_back(EngineBackend::kOnnxRuntime);
    else if (name == "onnxruntime")
      throw std::runtime_error("ONNX Runtime backend not built in");
  }
  if (name == "auto" || name == "opencv") backends.push_back(EngineBackend::kOpenCv);
  return backends;
}

/// One inference of every network (CenterNet and every selectable pose model) on every backend;
/// ONNX Runtime on both its own file (ReLU6 as Clip) and the portable one, side by side.
nlohmann::json time_networks(const BenchCnnArgs& a, const std::string& dir,
                             const std::vector<sensor::EngineBackend>& backends) {
  using namespace sensor;
  namespace fs = std::filesystem;
  struct Net {
    std::string name;
    int size;
  };
  std::vector<Net> nets{{"centernet", 512}};
  for (const PoseModelInfo& m : pose_models()) nets.push_back({m.file, m.input_size});
  nlohmann::json models = nlohmann::json::array();
  for (EngineBackend b : backends)
    for (const Net& n : nets) {
      std::vector<std::string> files{model_file(dir, n.name, b)};
      if (files[0] != dir + "/" + n.name + ".onnx") files.push_back(dir + "/" + n.name + ".onnx");
      for (const std::string& file : files) {
        auto engine = make_inference_engine(file, {b, a.threads, a.spin});
        Tensor input{{1, n.size, n.size, 3}, std::vector<float>(std::size_t(n.size) * n.size * 3)};
        for (std::size_t i = 0; i < input.size(); ++i) input.data[i] = float((i * 2654435761u >> 9) & 0xff);
        progress("bench cnn " + n.name + " " + engine->backend_name(), 0, 1);
        const double ms = median_ms(a.runs, [&] { engine->run(input); });
        models.push_back({{"name", n.name},
                          {"backend", engine->backend_name()},
                          {"file", fs::path(file).filename().string()},
                          {"input", std::to_string(n.size) + "x" + std::to_string(n.size)},
                          {"ms", ms}});
      }
    }
  return models;
}

/// The pose step (warp + network + copy) for 1..6 crops, batched and one by one alternating within
/// each run, so that a change of the machine's load hits both alike. Writes the pose_* keys into out.
void time_pose_step(const BenchCnnArgs& a, const std::string& dir, sensor::EngineBackend backend, nlohmann::json& out) {
  using namespace sensor;
  MoveNetOptions po = movenet_options(dir, a.pose_model, {backend, a.threads, a.spin});
  po.split_batch = !a.intra_op;
  MoveNetPose pose(po);
  const ImageU8 img = test_image(848, 480);
  std::vector<Eigen::Vector4d> boxes;
  for (int i = 0; i < 6; ++i) boxes.emplace_back(40 + 130 * i, 60 + 10 * i, 140 + 130 * i, 380 + 10 * i);
  const auto first = [&](int n) { return std::vector<Eigen::Vector4d>(boxes.begin(), boxes.begin() + n); };
  for (int n = 1; n <= 6; ++n) pose.estimate(img, first(n));  // warm-up of every batch size
  std::vector<std::vector<double>> tb(7), ts(7);
  for (int r = 0; r < a.runs; ++r) {
    progress("bench cnn pose crops", r + 1, a.runs);
    for (int n = 1; n <= 6; ++n) {
      auto t0 = clock_type::now();
      pose.estimate(img, first(n));
      tb[n].push_back(ms_since(t0));
      t0 = clock_type::now();
      pose.estimate_one_by_one(img, first(n));
      ts[n].push_back(ms_since(t0));
    }
  }
  nlohmann::json batch, single, batch_min;
  for (int n = 1; n <= 6; ++n) {
    batch[std::to_string(n)] = quantile(tb[n], 0.5);
    single[std::to_string(n)] = quantile(ts[n], 0.5);
    batch_min[std::to_string(n)] = quantile(tb[n], 0.0);  // the least contended run of each
  }
  out["pose_model"] = a.pose_model;
  out["pose_backend"] = backend_name(backend);
  out["pose_file"] = std::filesystem::path(po.model).filename().string();
  out["pose_batch_ms"] = batch;
  out["pose_single_ms"] = single;
  out["pose_batch_min_ms"] = batch_min;
  out["pose_batch_ratio_6_1"] = batch["6"].get<double>() / batch["1"].get<double>();
  out["pose_batch_ratio_6_1_min"] = batch_min["6"].get<double>() / batch_min["1"].get<double>();
  out["pose_single_ratio_6_1"] = single["6"].get<double>() / single["1"].get<double>();
}

void print_text(const BenchCnnArgs& a, const nlohmann::json& out) {
  std::printf("CPU: %s, %d intra-op threads%s, median of %d runs, load average %.1f -> %.1f\n",
              out["cpu"].get<std::string>().c_str(), a.threads, a.spin ? " (spinning)" : "", a.runs,
              out["load_avg_start"].get<double>(), out["load_avg_end"].get<double>());
  std::vector<std::vector<std::string>> rows;
  for (const auto& m : out["models"])
    rows.push_back({m["name"], m["backend"], m["file"], m["input"], fmt(m["ms"].get<double>())});
  print_table({"model", "backend", "file", "input", "ms"}, rows);
  rows.clear();
  for (int n = 1; n <= 6; ++n) {
    const std::string k = std::to_string(n);
    rows.push_back({k, fmt(out["pose_batch_ms"][k].get<double>()), fmt(out["pose_batch_min_ms"][k].get<double>()),
                    fmt(out["pose_single_ms"][k].get<double>())});
  }
  std::printf("pose step: %s (%s)\n", out["pose_model"].get<std::string>().c_str(),
              out["pose_file"].get<std::string>().c_str());
  print_table({"crops", "batched ms", "batched min ms", "one by one ms"}, rows);
  const double ratio = out["pose_batch_ratio_6_1"].get<double>();
  std::printf("6 crops batched / 1 crop: %.2f (min: %.2f; target <= 3.0, paper's Jetson 3.2): %s\n", ratio,
              out["pose_batch_ratio_6_1_min"].get<double>(), ratio <= 3.0 ? "met" : "NOT met");
}

void run(const BenchCnnArgs& a) {
  const std::string dir = models_dir(a.models);
  const std::vector<sensor::EngineBackend> backends = select_backends(a.backend);
  nlohmann::json out;
  out["cpu"] = cpu_model();
  out["threads"] = a.threads;
  out["spin"] = a.spin;
  out["pose_parallelism"] = a.intra_op ? "intra_op" : "split_batch";  // MoveNetOptions::split_batch
  out["runs"] = a.runs;
  out["load_avg_start"] = load_average();
  out["models"] = time_networks(a, dir, backends);
  time_pose_step(a, dir, backends.front(), out);  // ONNX Runtime when built in
  out["load_avg_end"] = load_average();
  const double ratio = out["pose_batch_ratio_6_1"].get<double>();
  out["acceptance"] = {{"target_ratio", 3.0}, {"met", ratio <= 3.0}};
  if (a.json_out) return print_json(out);
  print_text(a, out);
}

const CommandRegistrar reg([](CLI::App& root) {
  auto& bench = group(root, "bench", "Benchmarks, side by side with published peers");
  auto a = std::make_shared<BenchCnnArgs>();
  CLI::App* c =
      bench.add_subcommand("cnn", "Time the sensor's networks per backend and the batched pose step for 1..6 crops");
  c->add_option("--models", a->models, "Directory of the converted networks (default: third_party/models)");
  c->add_option("--runs", a->runs, "Timed runs per figure (median; default 15, after one warm-up)")
      ->check(CLI::PositiveNumber);
  c->add_option("--threads", a->threads, "Threads per network run (default 2: this machine's cores)")
      ->check(CLI::PositiveNumber);
  c->add_flag(
      "--intra-op", a->intra_op,
      "Pose step: one session using all threads inside each layer (default: the crops split over one-thread sessions)");
  c->add_flag("--spin", a->spin, "Let ONNX Runtime's pool threads spin while waiting (default off)");
  c->add_option("--pose-model", a->pose_model, "The batched pose step's network: lightning (default) or thunder")
      ->check(CLI::IsMember(sensor::pose_model_names()));
  c->add_option("--backend", a->backend, "auto (all built in), onnxruntime or opencv")
      ->check(CLI::IsMember({"auto", "onnxruntime", "opencv"}));
  c->add_flag("--json", a->json_out, "Print one JSON object with the results on stdout");
  c->callback([a] { run(*a); });
});

}  // namespace
}  // namespace edgescene::apps
