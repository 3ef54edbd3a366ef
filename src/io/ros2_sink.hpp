#pragma once
// Where encoded ROS 2 messages go: the MCAP file (io::McapRecorder) and, when `--foxglove-port` is set,
// the live Foxglove server (runtime/foxglove_output.hpp). One encoder, many sinks: both see the same
// channel, schema, log time and CDR bytes.
#include <cstdint>
#include <string>

#include "io/ros2_messages.hpp"

namespace edgescene::io {

class Ros2Sink {
 public:
  virtual ~Ros2Sink() = default;
  /// One message of `topic`; called on the encoder's thread (McapOutput's writer thread).
  virtual void write(const std::string& topic, const RosSchema& schema, std::uint64_t log_time_ns,
                     const Bytes& cdr) = 0;
};

}  // namespace edgescene::io
