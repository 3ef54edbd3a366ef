// `edgescene record --listen tcp://*:5555 --out FILE [--duration S] [--json]`: stands where the backend
// would, records every sensor message (exact bytes, arrival time) to one file, processes nothing.
// (`edgescene backend --record FILE` records while it runs.) `edgescene replay FILE --rig R [--speed
// recorded|max] [--out FILE] [--json]`: runs the backend over a recording, at the recorded pace or as
// fast as it goes; with --out, the fused persons per frame set as `backend --out` writes them.
// `replay FILE --to tcp://HOST:PORT [--speed …]` republishes the recording to a running backend instead
// (each message's topic and exact bytes, in order, from one publisher), as if its sensors were there.
// A damaged record (bad CRC) is skipped and counted (damaged_records), the rest replays (net/recorder.hpp).
// `replay FILE --rig R --mcap OUT` also writes the run as MCAP (runtime/mcap_output.hpp); `edgescene
// export --from FILE --rig R --mcap OUT [--deferred-occlusion]` is that, as fast as it goes, without the rest.
#include <chrono>
#include <fstream>
#include <iostream>
#include <thread>

#include "apps/command.hpp"
#include "runtime/live_backend.hpp"
#include "apps/output.hpp"
#include "runtime/run_results.hpp"
#include "net/recorder.hpp"
#include "backend/map/snapshot.hpp"
#include "runtime/mcap_output.hpp"

namespace edgescene::apps {
using namespace edgescene::runtime;
namespace {

struct RecordArgs {
  std::string listen = "tcp://*:5555", out;
  double duration = 0;
  bool json_out = false;
};

void record(const RecordArgs& a) {
  net::endpoint_port(a.listen);  // a clear error, not a port modulo 65536
  install_stop_signals();
  net::Context ctx;
  net::Subscriber sub(ctx, a.listen, true);
  for (const char* t : {"poses/", "cloud/"}) sub.subscribe(t);
  net::Recorder rec(a.out);
  const std::int64_t t0 = net::steady_ns();
  std::cerr << "record: listening on " << a.listen << ", writing " << a.out << '\n';
  while (!stop_requested() && (a.duration <= 0 || to_seconds(net::steady_ns() - t0) < a.duration))
    if (auto m = sub.receive(50)) rec.write(net::steady_ns() - t0, *m);
  rec.flush();
  const nlohmann::json j{{"records", rec.records()}, {"file", a.out}, {"run_s", to_seconds(net::steady_ns() - t0)}};
  if (a.json_out)
    print_json(j);
  else
    std::cout << j.dump(2) << '\n';
}

struct ReplayArgs {
  std::string file, rig, out, speed = "max", to, snapshot, mcap;
  double connect_wait = 1.0;
  bool json_out = false;
  bool deferred_occlusion = false;  // as the recorded backend ran (backend --deferred-occlusion)
};

void republish(const ReplayArgs& a) {
  net::Context ctx;
  net::SocketOptions so;
  so.linger_ms = 5000;  // close only once the queued messages went out (the default drops them)
  net::Publisher pub(ctx, a.to, false, so);
  // A PUB socket drops what it sends before the backend's subscription has arrived.
  std::this_thread::sleep_for(std::chrono::duration<double>(a.connect_wait));
  net::RecordReader reader(a.file);
  const auto t0 = std::chrono::steady_clock::now();
  long records = 0, dropped = 0;
  while (auto r = reader.next()) {
    if (a.speed == "recorded") std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(r->t));
    // At the queue limit, wait for the backend rather than drop (up to 5 s per message, then counted).
    bool sent = pub.send(r->message.topic, r->message.payload);
    for (int i = 0; !sent && i < 5000; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      sent = pub.send(r->message.topic, r->message.payload);
    }
    dropped += !sent;
    ++records;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json j{{"records", records},
                         {"sent", records - dropped},
                         {"dropped", dropped},
                         {"to", a.to},
                         {"torn_tail", reader.torn()},
                         {"damaged_records", reader.damaged()},
                         {"skipped_bytes", reader.skipped_bytes()},
                         {"replay_s", s}};
  if (a.json_out)
    print_json(j);
  else
    std::cout << j.dump(2) << '\n';
}

void replay(const ReplayArgs& a) {
  if (a.speed != "max" && a.speed != "recorded") throw std::runtime_error("replay: --speed must be max or recorded");
  if (!a.to.empty()) {
    net::next_port(a.to);  // the backend's port and its outputs' (clear error before connecting)
    if (!a.mcap.empty()) throw std::runtime_error("replay: --mcap needs the in-process backend (--rig), not --to");
    return republish(a);
  }
  if (a.rig.empty()) throw std::runtime_error("replay: --rig is needed (or --to tcp://HOST:PORT to republish)");
  BackendNodeOptions no;
  no.pose.deferred_occlusion = a.deferred_occlusion;
  const Rig rig = load_rig_arg(a.rig);
  BackendNode node(rig, no);
  net::BackendServiceOptions so;
  so.stamps.enabled = false;  // recorded stamps are from another time; the backend that recorded them bounded them
  net::BackendService service(node, nullptr, so);
  std::unique_ptr<McapOutput> mcap;
  if (!a.mcap.empty()) {
    McapOutputOptions mo;
    mo.block = true;  // offline: wait for the writer rather than drop
    mcap = std::make_unique<McapOutput>(a.mcap, rig, mo);
    service.set_tap([&](const net::Received& m) { mcap->on_raw(m); });
    service.on_map = [&](const map::MapUpdate& u) { mcap->on_map(u); };
  }
  std::ofstream out;
  if (!a.out.empty()) {
    out.open(a.out);
    if (!out) throw std::runtime_error("replay: cannot write " + a.out);
  }
  long results = 0;
  service.on_result = [&](const pose3d::PoseFrameResult& r) {
    ++results;
    if (out) out << result_line(r).dump() << '\n';
    if (mcap) mcap->on_result(r);
  };
  net::RecordReader reader(a.file);
  const auto t0 = std::chrono::steady_clock::now();
  long records = 0;
  while (auto r = reader.next()) {
    if (a.speed == "recorded") std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(r->t));
    service.handle(std::move(r->message));
    ++records;
  }
  service.flush_clouds();
  if (!a.snapshot.empty()) map::save_snapshot(node.map(), a.snapshot);
  if (mcap) mcap->close();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json j{{"records", records},
                   {"fused_frames", results},
                   {"bad", service.receiver_stats().bad},
                   {"lost", service.receiver_stats().lost},
                   {"torn_tail", reader.torn()},
                   {"damaged_records", reader.damaged()},
                   {"skipped_bytes", reader.skipped_bytes()},
                   {"map_voxels", node.map().size()},
                   {"replay_s", s}};
  if (mcap) j["mcap"] = mcap->summary();
  if (a.json_out)
    print_json(j);
  else
    std::cout << j.dump(2) << '\n';
}

const CommandRegistrar reg([](CLI::App& root) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* cmd = root.add_subcommand("record", "Record every sensor message of a run to one file");
  cmd->add_option("--listen", a->listen, "Endpoint the sensors connect to");
  cmd->add_option("--out", a->out, "Recording file")->required();
  cmd->add_option("--duration", a->duration, "Seconds (0: until SIGINT/SIGTERM)");
  cmd->add_flag("--json", a->json_out, "Print one JSON object on stdout");
  cmd->callback([a] { record(*a); });

  auto b = std::make_shared<ReplayArgs>();
  CLI::App* rep = root.add_subcommand("replay", "Run the backend over a recording, or republish it to a running one");
  rep->add_option("file", b->file, "Recording (record / backend --record)")->required();
  rep->add_option("--rig", b->rig, "Rig file, or sim[:C] (the in-process backend)");
  rep->add_option("--to", b->to,
                  "Republish to the backend listening at tcp://HOST:PORT instead (run it with --stale-at-start 0: a "
                  "recording's stamps predate its start)");
  rep->add_option("--connect-wait", b->connect_wait,
                  "--to: seconds to wait for the backend's subscription before sending")
      ->check(CLI::NonNegativeNumber);
  rep->add_option("--speed", b->speed, "max or recorded");
  rep->add_option("--out", b->out, "Write the fused 3D persons, one JSON line per frame set");
  rep->add_option("--snapshot", b->snapshot, "Write the replayed map's snapshot (backend/map/snapshot) to this file");
  rep->add_flag("--deferred-occlusion", b->deferred_occlusion,
                "As a backend run with --deferred-occlusion (to reproduce its results)");
  rep->add_option("--mcap", b->mcap, "Also write the run as MCAP (ROS 2 messages; docs/interop.md)");
  rep->add_flag("--json", b->json_out, "Print one JSON object on stdout");
  rep->callback([b] { replay(*b); });

  auto e = std::make_shared<ReplayArgs>();
  CLI::App* exp = root.add_subcommand("export", "Convert a recording to MCAP (ROS 2 messages; docs/interop.md)");
  exp->add_option("--from", e->file, "Recording (record / backend --record)")->required();
  exp->add_option("--rig", e->rig, "Rig file, or sim[:C], as the recorded backend ran")->required();
  exp->add_option("--mcap", e->mcap, "MCAP file to write")->required();
  exp->add_flag("--deferred-occlusion", e->deferred_occlusion, "As a backend run with --deferred-occlusion");
  exp->add_flag("--json", e->json_out, "Print one JSON object on stdout");
  exp->callback([e] { replay(*e); });
});

}  // namespace
}  // namespace edgescene::apps
