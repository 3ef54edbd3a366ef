#include "runtime/foxglove_output.hpp"

#include <string_view>

namespace edgescene::runtime {

FoxgloveOutput::FoxgloveOutput(const viewer::FoxgloveOptions& options) : server_(options) { server_.start(); }

FoxgloveOutput::~FoxgloveOutput() { server_.stop(); }

void FoxgloveOutput::write(const std::string& topic, const io::RosSchema& schema, std::uint64_t log_time_ns,
                           const io::Bytes& cdr) {
  server_.publish(topic, schema.name, schema.text, log_time_ns, cdr, is_latched_topic(topic));
}

bool is_latched_topic(const std::string& topic) {
  constexpr std::string_view kInfo = "/camera_info";
  return topic == "/tf" || topic == "/semantic_map" ||
         (topic.size() > kInfo.size() && topic.compare(topic.size() - kInfo.size(), kInfo.size(), kInfo) == 0);
}

nlohmann::json FoxgloveOutput::summary() const { return server_.summary(); }

std::string foxglove_url(const std::string& bind, int port, const std::string& token) {
  const bool any = bind.empty() || bind == "0.0.0.0" || bind == "::";
  const std::string host = any ? "127.0.0.1" : bind.find(':') != std::string::npos ? "[" + bind + "]" : bind;
  std::string url = "ws://" + host + ":" + std::to_string(port);
  if (!token.empty()) url += "/?token=" + token;
  return url;
}

}  // namespace edgescene::runtime
