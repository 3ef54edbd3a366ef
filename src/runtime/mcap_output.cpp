#include "runtime/mcap_output.hpp"

#include <iostream>

#include "net/codec.hpp"

namespace edgescene::runtime {

McapOutput::McapOutput(const std::filesystem::path& path, Rig rig, const McapOutputOptions& options, io::Ros2Sink* live)
    : path_(path), options_(options), recorder_(path, std::move(rig), options.recorder) {
  if (live) recorder_.add_sink(live);
  worker_ = std::thread([this] { run(); });
}

McapOutput::~McapOutput() {
  try {
    close();
  } catch (const std::exception& e) {
    std::cerr << "mcap: " << e.what() << '\n';
  }
}

void McapOutput::post(std::function<void(io::McapRecorder&)> job) {
  std::unique_lock lock(mutex_);
  if (closing_) return;
  if (queue_.size() >= options_.max_queue) {
    if (!options_.block) {
      ++dropped_;
      return;
    }
    space_.wait(lock, [&] { return queue_.size() < options_.max_queue || closing_; });
  }
  queue_.push_back(std::move(job));
  wake_.notify_one();
}

void McapOutput::run() {
  for (;;) {
    std::function<void(io::McapRecorder&)> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      space_.notify_one();
    }
    try {
      job(recorder_);
    } catch (const std::exception& e) {  // a full disk: stop recording, keep the system running
      std::lock_guard lock(mutex_);
      if (error_.empty()) std::cerr << "mcap: recording stopped: " << e.what() << '\n';
      error_ = e.what();
      closing_ = true;
      queue_.clear();
      space_.notify_all();
      return;
    }
  }
}

void McapOutput::on_raw(const net::Received& message) {
  if (message.topic.rfind("poses/", 0) != 0 && message.topic.rfind("cloud/", 0) != 0) return;
  post([this, m = message](io::McapRecorder& r) {
    const auto decoded = net::decode(m.payload);
    if (!decoded) {
      std::lock_guard lock(mutex_);
      ++undecodable_;
      return;
    }
    if (const auto* v = std::get_if<PoseView>(&decoded->body))
      r.add_pose_view(*v);
    else if (const auto* c = std::get_if<SemanticCloud>(&decoded->body))
      r.add_cloud(*c);
  });
}

void McapOutput::on_view(const PoseView& view) {
  post([v = view](io::McapRecorder& r) { r.add_pose_view(v); });
}

void McapOutput::on_result(const pose3d::PoseFrameResult& result) {
  auto copy = std::make_shared<pose3d::PoseFrameResult>();
  copy->stamp = result.stamp;
  copy->fused = result.fused;
  copy->feedback = result.feedback;
  post([copy](io::McapRecorder& r) { r.add_result(*copy); });
}

void McapOutput::on_map(const map::MapUpdate& update) {
  auto copy = std::make_shared<map::MapUpdate>();
  copy->stamp = update.stamp;
  copy->voxels = update.voxels;
  post([copy](io::McapRecorder& r) { r.add_map(*copy); });
}

void McapOutput::close() {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    closed_ = true;
    closing_ = true;
    wake_.notify_all();
    space_.notify_all();
  }
  if (worker_.joinable()) worker_.join();
  recorder_.close();
}

nlohmann::json McapOutput::summary() const {
  std::lock_guard lock(mutex_);
  const io::McapRecordSummary& s = recorder_.summary();
  nlohmann::json labels = nlohmann::json::object();
  for (const auto& [c, n] : s.last_map_labels) labels[std::to_string(c)] = n;
  return {{"file", path_.string()},
          {"bytes", recorder_.bytes_written()},
          {"dropped", dropped_},
          {"undecodable", undecodable_},
          {"error", error_},
          {"messages", s.messages},
          {"last_skeletons", {{"stamp", s.last_skeletons_stamp}, {"ids", s.last_skeletons_ids}}},
          {"last_map", {{"stamp", s.last_map_stamp}, {"voxels", s.last_map_voxels}, {"labels", labels}}}};
}

}  // namespace edgescene::runtime
