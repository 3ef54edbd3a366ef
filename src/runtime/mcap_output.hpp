#pragma once
// `--mcap FILE` of the running system: an io::McapRecorder on its own writer thread, so encoding,
// compression and the disk stay off the backend's loop. The hooks copy what they get (raw sensor
// messages are decoded on the writer thread) and queue it; a full queue drops (counted) or, for
// offline runs (block = true), waits. The same thread feeds the live Foxglove server when one is given
// (runtime/foxglove_output.hpp): one encoding for the file and the socket; without a file, only that.
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "io/mcap_recorder.hpp"
#include "net/transport.hpp"

namespace edgescene::runtime {

struct McapOutputOptions {
  io::McapRecorderOptions recorder;
  /// Queued items at most: ≈ 3 s of a 20-sensor run (600 pose lists/s + 30 frame sets/s) of slack.
  std::size_t max_queue = 2048;
  bool block = false;  ///< true: wait when full (replay, export); false: drop and count (live)
};

class McapOutput {
 public:
  /// Throws std::runtime_error when the file cannot be created. An empty path: no file. `live` (not
  /// owned, outlives this object) gets every encoded message as well.
  McapOutput(const std::filesystem::path& path, Rig rig, const McapOutputOptions& options = {},
             io::Ros2Sink* live = nullptr);
  ~McapOutput();  ///< close()
  /// A sensor message as it arrived (BackendService's tap): pose lists and clouds are recorded.
  void on_raw(const net::Received& message);
  /// A pose list produced in this process (mocap: no network message to decode).
  void on_view(const PoseView& view);
  void on_result(const pose3d::PoseFrameResult& result);
  void on_map(const map::MapUpdate& update);
  /// Writes what is queued and completes the file. Idempotent.
  void close();
  /// {file, bytes, dropped, undecodable, messages per topic, last skeletons / map} (after close()).
  nlohmann::json summary() const;

 private:
  void post(std::function<void(io::McapRecorder&)> job);
  void run();
  std::filesystem::path path_;
  McapOutputOptions options_;
  io::McapRecorder recorder_;
  std::deque<std::function<void(io::McapRecorder&)>> queue_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, space_;
  bool closing_ = false, closed_ = false;
  long dropped_ = 0, undecodable_ = 0;
  std::string error_;
  std::thread worker_;
};

}  // namespace edgescene::runtime
