#include "sensor/centernet_detector.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "core/semantic_classes.hpp"
#include "sensor/image_tensor.hpp"

namespace edgescene::sensor {

Detections non_max_suppression(Detections dets, double iou_threshold) {
  std::stable_sort(dets.begin(), dets.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  Detections kept;
  for (const Detection& d : dets) {
    const bool suppressed = std::any_of(kept.begin(), kept.end(), [&](const Detection& k) {
      return k.cls == d.cls && iou(k.box, d.box) > iou_threshold;
    });
    if (!suppressed) kept.push_back(d);
  }
  return kept;
}

CenterNetDetector::CenterNetDetector(CenterNetOptions options) : options_(std::move(options)) {
  engine_ = make_inference_engine(options_.model, options_.engine);
  heat_index_ = output_index(engine_->output_names(), "heat", options_.model);
  wh_index_ = output_index(engine_->output_names(), "wh", options_.model);
}

CenterNetDetector::~CenterNetDetector() = default;

Detections CenterNetDetector::detect(const ImageU8& image) {
  if (image.empty() || !image.consistent() || image.channels != 3)
    throw std::invalid_argument("CenterNetDetector: empty or malformed RGB image");
  const int S = options_.input_size;
  // Letterbox (aspect kept, centred, zero padding), like the original's detector pre-processing.
  const double scale = double(S) / std::max(image.width, image.height);
  const int rw = std::max(1, int(std::lround(image.width * scale))),
            rh = std::max(1, int(std::lround(image.height * scale)));
  const int ox = (S - rw) / 2, oy = (S - rh) / 2;
  const cv::Mat src = as_mat(image);
  cv::Mat canvas(S, S, CV_8UC3, cv::Scalar::all(0));
  cv::resize(src, canvas(cv::Rect(ox, oy, rw, rh)), cv::Size(rw, rh), 0, 0, cv::INTER_LINEAR);
  Tensor input = nhwc_tensor({canvas});  // 0..255 RGB floats (docs/reference/peers.md §2: CenterNet wants 0..255)

  const std::vector<Tensor> out = engine_->run(input);
  const Tensor& heat = out[std::size_t(heat_index_)];
  const Tensor& wh = out[std::size_t(wh_index_)];
  if (heat.shape.size() != 4 || wh.shape.size() != 4 || wh.shape[1] != 4)
    throw std::runtime_error("CenterNetDetector: unexpected output shapes from " + options_.model);
  const int C = int(heat.shape[1]), H = int(heat.shape[2]), W = int(heat.shape[3]);
  const std::size_t plane = std::size_t(H) * W;

  // 3 × 3 peaks above the threshold (the graph's MaxPool == value test), best max_peaks of them.
  struct Peak {
    float score;
    int c, y, x;
  };
  std::vector<Peak> peaks;
  for (int c = 0; c < C; ++c) {
    const float* p = heat.data.data() + c * plane;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const float v = p[y * W + x];
        if (v < options_.score_threshold) continue;
        bool is_max = true;
        for (int dy = -1; dy <= 1 && is_max; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if ((dy || dx) && yy >= 0 && yy < H && xx >= 0 && xx < W && p[yy * W + xx] > v) {
              is_max = false;
              break;
            }
          }
        if (is_max) peaks.push_back({v, c, y, x});
      }
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.score > b.score; });
  if (int(peaks.size()) > options_.max_peaks) peaks.resize(std::size_t(options_.max_peaks));

  Detections dets;
  for (const Peak& pk : peaks) {
    const std::size_t at = std::size_t(pk.y) * W + pk.x;
    const double cx = pk.x * options_.stride, cy = pk.y * options_.stride;
    Eigen::Vector4d box(cx - wh.data[0 * plane + at], cy - wh.data[1 * plane + at], cx + wh.data[2 * plane + at],
                        cy + wh.data[3 * plane + at]);
    for (int i = 0; i < 4; ++i) {  // back through the letterbox, clipped to the image
      const double v = (box[i] - (i % 2 ? oy : ox)) / scale;
      box[i] = std::clamp(v, 0.0, double(i % 2 ? image.height : image.width));
    }
    if (box[2] - box[0] < 1 || box[3] - box[1] < 1) continue;
    Detection d;
    d.box = box;
    d.score = pk.score;
    d.coco_class = pk.c;
    d.cls = semantic::from_coco(pk.c);
    d.source = DetectionSource::kRgb;
    if (d.cls < 0) continue;
    dets.push_back(d);
  }
  dets = non_max_suppression(std::move(dets), options_.nms_iou);
  Detections result;
  int persons = 0, objects = 0;
  for (const Detection& d : dets) {
    int& n = d.cls == semantic::kPerson ? persons : objects;
    if (n < (d.cls == semantic::kPerson ? options_.top_k_persons : options_.top_k_objects)) {
      result.push_back(d);
      ++n;
    }
  }
  return result;
}

}  // namespace edgescene::sensor
