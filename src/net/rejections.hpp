#pragma once
// Why the backend refused incoming messages, one counter per reason (summary and status "rejected").
#include <array>
#include <string_view>
#include <utility>

namespace edgescene::net {

struct Rejections {
  long decode = 0;            ///< failed the FlatBuffers verifier or the codec's content checks
  long malformed_frames = 0;  ///< not two frames [topic][payload] (one- or three-frame messages)
  long wrong_topic = 0;       ///< type or id does not match its topic (a MapUpdate on poses/, cam_01 on poses/cam_00)
  long unknown_camera = 0;    ///< camera id not in the rig
  long unauthorised_camera = 0;  ///< CURVE on: the sender's key is not bound to this camera id
  long stamp_ahead = 0;          ///< stamp too far ahead of the backend's clock or of its sensor's own offset
  long stamp_behind = 0;         ///< stamp too far behind the backend's clock
  long total() const {
    return decode + malformed_frames + wrong_topic + unknown_camera + unauthorised_camera + stamp_ahead + stamp_behind;
  }
  /// (JSON key, count) of every reason.
  std::array<std::pair<std::string_view, long>, 7> items() const {
    return {{{"decode", decode},
             {"malformed_frames", malformed_frames},
             {"wrong_topic", wrong_topic},
             {"unknown_camera", unknown_camera},
             {"unauthorised_camera", unauthorised_camera},
             {"stamp_ahead", stamp_ahead},
             {"stamp_behind", stamp_behind}}};
  }
};

}  // namespace edgescene::net
