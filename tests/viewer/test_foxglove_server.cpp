// viewer::FoxgloveServer at the socket level: a client that subscribes and then stops reading loses
// messages (dropped and counted) while publish() keeps returning; the backend never waits for it. A
// late subscription to a latched channel gets its last message first.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "viewer/foxglove_server.hpp"

namespace edgescene::viewer {
namespace {

// A loopback TCP connection with a small receive buffer, upgraded to foxglove.websocket.v1; the response
// headers read, nothing after them. −1 when refused.
int upgraded_socket(int port, std::string& response, const std::string& extra_headers = "") {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  const int small = 4096;
  setsockopt(s, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return close(s), -1;
  const std::string req =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
      "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
      "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n" +
      extra_headers + "\r\n";
  send(s, req.data(), req.size(), MSG_NOSIGNAL);
  char c;
  while (response.find("\r\n\r\n") == std::string::npos && recv(s, &c, 1, 0) == 1) response += c;
  return s;
}

// One masked client text frame (mask key 0: the payload goes as is).
void send_text(int s, const std::string& text) {
  std::string f{static_cast<char>(0x81)};
  if (text.size() < 126) {
    f += static_cast<char>(0x80 | text.size());
  } else {
    f += static_cast<char>(0x80 | 126);
    f += static_cast<char>(text.size() >> 8), f += static_cast<char>(text.size() & 0xff);
  }
  f += std::string(4, '\0') + text;
  send(s, f.data(), f.size(), MSG_NOSIGNAL);
}

TEST(FoxgloveServer, AClientThatStopsReadingLosesMessagesAndNeverBlocksPublish) {
  FoxgloveOptions o;
  o.port = 0;
  o.max_buffered_bytes = 1u << 20;
  FoxgloveServer server(o);
  server.start();
  const std::vector<std::uint8_t> payload(64 * 1024, 0x5a);
  server.publish("/big", "std_msgs/msg/Empty", "", 1, payload);  // channel 1, advertised on connect
  std::string response;
  const int s = upgraded_socket(server.port(), response);
  ASSERT_GE(s, 0);
  ASSERT_NE(response.find(" 101 "), std::string::npos) << response;
  EXPECT_NE(response.find("foxglove.websocket.v1"), std::string::npos) << response;
  send_text(s, R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":1}]})");
  // Until the subscription is live (the first message sent to it); bounded, no timing asserted.
  for (int i = 0; i < 500 && server.summary()["sent"].get<long>() == 0; ++i) {
    server.publish("/big", "std_msgs/msg/Empty", "", 2, payload);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(server.summary()["sent"].get<long>(), 0);
  const int n = 2000;  // 128 MiB: far more than the socket buffers and the 1 MiB bound hold
  for (int i = 0; i < n; ++i) server.publish("/big", "std_msgs/msg/Empty", "", 3 + i, payload);
  server.stop();  // runs every queued delivery first (the I/O thread's queue is FIFO), then closes
  const nlohmann::json j = server.summary();
  const long dropped = j["dropped_slow_client"].get<long>() + j["dropped_backlog"].get<long>();
  EXPECT_GT(j["dropped_slow_client"].get<long>(), 0) << j.dump();
  EXPECT_LT(j["sent"].get<long>(), n / 4) << "the bound held: " << j.dump();
  EXPECT_GE(j["sent"].get<long>() + dropped, n) << j.dump();
  EXPECT_EQ(j["bad_requests"], 0);
  EXPECT_EQ(j["clients"], 0) << "stop() closed it";
  RecordProperty("summary", j.dump());
  close(s);
}

// One server frame (unmasked): its opcode and payload; false on a closed socket or the receive timeout.
bool read_frame(int s, int& opcode, std::string& payload) {
  const auto read_n = [s](void* buf, std::size_t n) {
    for (std::size_t got = 0; got < n;) {
      const ssize_t r = recv(s, static_cast<char*>(buf) + got, n - got, 0);
      if (r <= 0) return false;
      got += static_cast<std::size_t>(r);
    }
    return true;
  };
  unsigned char h[2];
  if (!read_n(h, 2)) return false;
  opcode = h[0] & 0x0f;
  std::uint64_t len = h[1] & 0x7f;
  if (len >= 126) {
    unsigned char e[8];
    const std::size_t n = len == 126 ? 2 : 8;
    if (!read_n(e, n)) return false;
    len = 0;
    for (std::size_t i = 0; i < n; ++i) len = len << 8 | e[i];
  }
  payload.resize(len);
  return read_n(payload.data(), len);
}

struct MessageData {
  std::uint32_t subscription = 0;
  std::uint64_t log_time = 0;
  std::string data;
};

// The next binary frame (text frames before it are skipped), decoded as messageData.
bool next_message(int s, MessageData& m) {
  int opcode = 0;
  std::string p;
  while (read_frame(s, opcode, p))
    if (opcode == 2 && p.size() >= 13 && p[0] == 0x01) {
      m.subscription = m.log_time = 0;
      for (int i = 3; i >= 0; --i) m.subscription = m.subscription << 8 | static_cast<unsigned char>(p[1 + i]);
      for (int i = 7; i >= 0; --i) m.log_time = m.log_time << 8 | static_cast<unsigned char>(p[5 + i]);
      m.data = p.substr(13);
      return true;
    }
  return false;
}

// A latched channel's last message goes to a subscription made after it was published, first and once;
// an unlatched channel's old message is not kept. No sleeps: frames on one connection are in order.
TEST(FoxgloveServer, ALateSubscriptionGetsTheLatchedChannelsLastMessageAtOnce) {
  FoxgloveOptions o;
  o.port = 0;
  FoxgloveServer server(o);
  server.start();
  server.publish("/tf", "tf2_msgs/msg/TFMessage", "", 5, {1, 2, 3}, true);
  server.publish("/skeletons", "visualization_msgs/msg/MarkerArray", "", 6, {9});
  server.publish("/tf", "tf2_msgs/msg/TFMessage", "", 7, {4, 5}, true);  // the one kept
  std::string response;
  const int s = upgraded_socket(server.port(), response);
  ASSERT_GE(s, 0);
  timeval guard{10, 0};  // a hang guard, not a timing assertion
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &guard, sizeof guard);
  std::map<std::string, int> ids;
  int opcode = 0;
  std::string text;
  while (ids.size() < 2 && read_frame(s, opcode, text)) {
    const auto j = nlohmann::json::parse(text);
    if (j["op"] == "advertise")
      for (const auto& c : j["channels"]) ids[c["topic"]] = c["id"];
  }
  ASSERT_EQ(ids.size(), 2u) << "serverInfo, then one advertise of both channels";
  send_text(s, R"({"op":"subscribe","subscriptions":[{"id":3,"channelId":)" + std::to_string(ids["/tf"]) +
                   R"(},{"id":4,"channelId":)" + std::to_string(ids["/skeletons"]) + "}]}");
  MessageData first, second, third;
  ASSERT_TRUE(next_message(s, first));
  EXPECT_EQ(first.subscription, 3u);
  EXPECT_EQ(first.log_time, 7u);
  EXPECT_EQ(first.data, std::string("\x04\x05"));
  server.publish("/skeletons", "visualization_msgs/msg/MarkerArray", "", 8, {7});
  ASSERT_TRUE(next_message(s, second));
  EXPECT_EQ(second.subscription, 4u) << "the old skeleton (log time 6) was not kept";
  EXPECT_EQ(second.log_time, 8u);
  // A new subscription to the same channel gets it again (ROS 2's transient-local durability).
  send_text(s, R"({"op":"unsubscribe","subscriptionIds":[3]})");
  send_text(s, R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":)" + std::to_string(ids["/tf"]) + "}]}");
  ASSERT_TRUE(next_message(s, third));
  EXPECT_EQ(third.subscription, 5u);
  EXPECT_EQ(third.log_time, 7u);
  server.stop();  // joins the I/O thread: its counters are final
  const nlohmann::json j = server.summary();
  EXPECT_EQ(j["sent_latched"], 2) << j.dump();
  EXPECT_EQ(j["sent"], 3) << j.dump();
  EXPECT_EQ(j["bad_requests"], 0);
  close(s);
}

TEST(FoxgloveServer, RefusesANonLoopbackBindWithoutATokenAndABadPort) {
  FoxgloveOptions o;
  o.port = 0;
  o.bind = "0.0.0.0";
  EXPECT_THROW(FoxgloveServer(o).start(), std::runtime_error);
  o.bind = "127.0.0.1";
  o.port = 70000;
  EXPECT_THROW(FoxgloveServer(o).start(), std::runtime_error);
  o.port = 0;
  o.bind = "localhost";  // names are not resolved
  EXPECT_THROW(FoxgloveServer(o).start(), std::runtime_error);
}

TEST(FoxgloveServer, BrowserPagesOnlyFromItsOwnOriginOrFoxglovesApp) {
  FoxgloveOptions o;
  o.port = 0;
  FoxgloveServer server(o);
  server.start();
  const auto status_of = [&](const std::string& headers) {
    std::string response;
    const int s = upgraded_socket(server.port(), response, headers);
    if (s >= 0) close(s);
    return response.substr(0, response.find("\r\n"));
  };
  EXPECT_NE(status_of("").find(" 101 "), std::string::npos) << "no Origin: not a browser";
  EXPECT_NE(status_of("Origin: https://app.foxglove.dev\r\n").find(" 101 "), std::string::npos);
  EXPECT_NE(status_of("Origin: http://127.0.0.1:" + std::to_string(server.port()) + "\r\n").find(" 101 "),
            std::string::npos);
  EXPECT_NE(status_of("Origin: https://evil.example\r\n").find(" 403 "), std::string::npos);
  EXPECT_NE(status_of("Origin: https://app.foxglove.dev.evil.example\r\n").find(" 403 "), std::string::npos);
  server.stop();
}

}  // namespace
}  // namespace edgescene::viewer
