// Independent check of edgescene's live Foxglove server with the reference client (test-only;
// scripts/fetch_test_js): starts `edgescene demo … --foxglove-port 0 --json`, reads the ws:// URL from
// its stderr, connects with @foxglove/ws-protocol's FoxgloveClient over `ws`, subscribes to the topics
// given, decodes the first messages of each with @foxglove/rosmsg2-serialization using the advertised
// ros2msg schemas, waits for the demo to end and prints one JSON object (the demo's own JSON under "demo").
//   node foxglove_client.mjs EDGESCENE_BINARY TOPICS(comma-separated) DEMO_ARGS…
// TOPICS = "probe": the protocol's edges instead: an upgrade without the subprotocol (refused), a subscribe
// to a channel never advertised (a status), and an unsubscribe (no message of the old subscription after
// the first one of a subscription made after it: the server handles requests in order).
// TOPICS = "late": a client that subscribes late. It subscribes to /skeletons, and after kLateAfter of its
// messages to every latched channel advertised by then (/tf, each camera_info, /semantic_map) and then once
// more to /skeletons: each latched channel's message must come before the first message of that second
// /skeletons subscription (the server sends it on subscribe, and handles requests in order), whereas
// without latching /tf would come only with the next second of data.
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = process.env.ES_TEST_JS ?? path.join(here, "../../third_party/npm-test/node_modules");
const require = createRequire(path.join(modules, "index.js"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

const [binary, topicList, ...demoArgs] = process.argv.slice(2);
const topics = topicList.split(",");
const kFirst = 3;  // messages decoded per topic
const out = { server_info: null, advertised: {}, topics: {}, errors: [] };
const demo = spawn(binary, ["demo", ...demoArgs], { stdio: ["ignore", "pipe", "pipe"] });
let stdout = "", stderr = "", client = null;
const guard = setTimeout(() => { out.errors.push("no exit within 90 s"); demo.kill("SIGKILL"); }, 90000);
// The probe and late modes end the demo themselves (SIGINT: it stops and prints its JSON) once they have
// seen what they check, after a grace for stray messages: their demo's --duration is only an upper bound,
// so a slow machine cannot end the run before the checks had their messages.
let finishing = false;
function finish() {
  if (finishing) return;
  finishing = true;
  setTimeout(() => demo.kill("SIGINT"), 500);
}

function summarise(topic, msg) {
  if (Array.isArray(msg.markers)) {
    const types = {};
    for (const m of msg.markers) types[m.type] = (types[m.type] ?? 0) + 1;
    const ids = msg.markers.filter((m) => m.type === 9).map((m) => m.text);
    return { markers: msg.markers.length, types, ids, frame_id: msg.markers[0]?.header.frame_id ?? null };
  }
  if (msg.fields) {
    return { width: msg.width, height: msg.height, point_step: msg.point_step, frame_id: msg.header.frame_id,
             fields: msg.fields.map((f) => f.name), data_bytes: msg.data.length };
  }
  return { keys: Object.keys(msg) };
}

function probe(url) {
  const bare = new WebSocket(url);  // no subprotocol
  bare.on("open", () => { out.bare = "open"; bare.close(); });
  bare.on("unexpected-response", (_req, res) => { out.bare = res.statusCode; });
  bare.on("error", () => { out.bare ??= "error"; });
  client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const p = (out.probe = { statuses: [], old_received: 0, old_after_new: 0, new_received: 0 });
  let oldId = null, newId = null;
  client.on("error", (e) => out.errors.push(String(e?.message ?? e)));
  client.on("status", (s) => p.statuses.push({ level: s.level, message: s.message }));
  client.on("advertise", (channels) => {
    for (const c of channels) if (c.topic === "/skeletons" && oldId === null) { p.channel = c.id; oldId = client.subscribe(c.id); }
  });
  client.on("message", ({ subscriptionId }) => {
    if (subscriptionId === oldId) {
      if (p.new_received > 0) p.old_after_new++;
      if (++p.old_received === 5) {
        client.subscribe(999999);  // never advertised
        client.unsubscribe(oldId);
        newId = client.subscribe(p.channel);
      }
    } else if (subscriptionId === newId) {
      if (++p.new_received === 10) finish();
    }
    else out.errors.push(`message for unknown subscription ${subscriptionId}`);
  });
}

const kLateAfter = 5;  // the first /tf and camera_info were sent before the first skeletons
const kLatched = (topic) => topic === "/tf" || topic === "/semantic_map" || topic.endsWith("/camera_info");

function late(url) {
  client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const channels = new Map();  // topic → advertised channel
  const subs = new Map();  // subscription id → { topic, reader }
  const l = (out.late = { early_received: 0, subscribed: [], before_new_skeletons: {}, skeletons_new: 0, first: {} });
  let early = null, fresh = null;
  client.on("error", (e) => out.errors.push(String(e?.message ?? e)));
  client.on("advertise", (cs) => {
    for (const c of cs) {
      channels.set(c.topic, c);
      if (c.topic === "/skeletons" && early === null) early = client.subscribe(c.id);
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    if (subscriptionId === early) {
      if (++l.early_received !== kLateAfter) return;
      for (const [topic, c] of channels) {
        if (!kLatched(topic)) continue;
        subs.set(client.subscribe(c.id), { topic, reader: new MessageReader(parse(c.schema, { ros2: true })) });
        l.subscribed.push(topic);
      }
      fresh = client.subscribe(channels.get("/skeletons").id);
      return;
    }
    if (subscriptionId === fresh) {
      l.skeletons_new++;
      if (l.subscribed.every((t) => t in l.first)) finish();
      return;
    }
    const s = subs.get(subscriptionId);
    if (!s) return out.errors.push(`message for unknown subscription ${subscriptionId}`);
    l.before_new_skeletons[s.topic] ??= l.skeletons_new === 0;
    if (l.first[s.topic]) return;
    try {
      const msg = s.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      l.first[s.topic] = msg.transforms ? { log_time: timestamp.toString(), frames: msg.transforms.map((t) => t.child_frame_id) }
                       : msg.fields ? { log_time: timestamp.toString(), width: msg.width }
                       : { log_time: timestamp.toString(), frame_id: msg.header.frame_id, width: msg.width, height: msg.height };
    } catch (e) {
      out.errors.push(`${s.topic}: decode: ${e.message}`);
    }
  });
}

function connect(url) {
  client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const readers = new Map();  // subscription id → { topic, reader }
  client.on("error", (e) => out.errors.push(String(e?.message ?? e)));
  client.on("serverInfo", (info) => { out.server_info = info; });
  client.on("advertise", (channels) => {
    for (const c of channels) {
      if (out.advertised[c.topic]) out.errors.push(`advertised twice: ${c.topic}`);
      out.advertised[c.topic] = { id: c.id, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding };
      if (!topics.includes(c.topic)) continue;
      try {
        const reader = new MessageReader(parse(c.schema, { ros2: true }));
        readers.set(client.subscribe(c.id), { topic: c.topic, reader });
      } catch (e) {
        out.errors.push(`${c.topic}: schema: ${e.message}`);
      }
    }
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const s = readers.get(subscriptionId);
    if (!s) return out.errors.push(`message for unknown subscription ${subscriptionId}`);
    const t = (out.topics[s.topic] ??= { received: 0, decoded: [] });
    t.received++;
    if (t.decoded.length >= kFirst) return;
    try {
      const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
      t.decoded.push({ log_time: timestamp.toString(), ...summarise(s.topic, s.reader.readMessage(bytes)) });
    } catch (e) {
      out.errors.push(`${s.topic}: decode: ${e.message}`);
    }
  });
}

demo.stdout.on("data", (d) => { stdout += d; });
demo.stderr.on("data", (d) => {
  stderr += d;
  const m = !client && stderr.match(/Foxglove at (ws:\/\/\S+)/);
  if (m) { out.url = m[1]; ({ probe, late }[topics[0]] ?? connect)(m[1]); }
});
demo.on("exit", (code) => {
  clearTimeout(guard);
  out.demo_rc = code;
  try { out.demo = JSON.parse(stdout); } catch { out.errors.push("demo stdout is not JSON"); out.demo_stderr = stderr.slice(-2000); }
  if (!client) out.errors.push("the demo printed no Foxglove URL");
  else client.close();
  process.stdout.write(JSON.stringify(out) + "\n");
  process.exit(0);
});
