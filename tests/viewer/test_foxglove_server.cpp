// viewer::FoxgloveServer at the socket level: a client that subscribes and then stops reading loses
// messages (dropped and counted) while publish() keeps returning; the backend never waits for it.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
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
  const std::string req = "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                          "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                          "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n" + extra_headers + "\r\n";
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
  EXPECT_NE(status_of("Origin: http://127.0.0.1:" + std::to_string(server.port()) + "\r\n").find(" 101 "), std::string::npos);
  EXPECT_NE(status_of("Origin: https://evil.example\r\n").find(" 403 "), std::string::npos);
  EXPECT_NE(status_of("Origin: https://app.foxglove.dev.evil.example\r\n").find(" 403 "), std::string::npos);
  server.stop();
}

}  // namespace
}  // namespace edgescene::viewer
