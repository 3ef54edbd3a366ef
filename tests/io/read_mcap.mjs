// Independent check of edgescene's MCAP files with the reference readers (test-only; scripts/fetch_test_js):
// @mcap/core reads the file, @foxglove/rosmsg parses each channel's own ros2msg schema and
// @foxglove/rosmsg2-serialization decodes every message with it. Prints one JSON object.
//   node read_mcap.mjs indexed FILE [--skeletons] [--full]  the indexed reader (summary + chunk indexes required)
//   node read_mcap.mjs stream FILE                          the stream reader, up to the last complete record
// Log times are decimal strings (ns beyond 2^53). --skeletons: every /skeletons message's joints per track id; --full: every channel's last message, decoded.
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = process.env.ES_TEST_JS ?? path.join(here, "../../third_party/npm-test/node_modules");
const require = createRequire(path.join(modules, "index.js"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const fzstd = require("fzstd");

const [mode, file, ...flags] = process.argv.slice(2);
const decompressHandlers = { zstd: (data, size) => fzstd.decompress(data, new Uint8Array(Number(size))) };
const plain = (v) => JSON.parse(JSON.stringify(v, (_, x) => (typeof x === "bigint" ? Number(x) : ArrayBuffer.isView(x) && !(x instanceof DataView) ? Array.from(x) : x)));

const readers = new Map();
function decoder(channel, schema) {
  if (!readers.has(channel.id)) {
    if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr") throw new Error(`channel ${channel.topic}: ${schema.encoding}/${channel.messageEncoding}`);
    readers.set(channel.id, new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true })));
  }
  return readers.get(channel.id);
}

const out = { mode, channels: {}, tf_children: [], errors: [] };
const skeletons = [];
function onMessage(channel, schema, m) {
  const c = (out.channels[channel.topic] ??= { schema: schema.name, count: 0, first_log_time: m.logTime.toString() });
  c.count++;
  let msg;
  try {
    msg = decoder(channel, schema).readMessage(m.data);
  } catch (e) {
    out.errors.push(`${channel.topic}: ${e.message}`);
    return;
  }
  c.last_log_time = m.logTime.toString();
  if (flags.includes("--full")) c.last = plain(msg);
  if (channel.topic === "/tf") for (const t of msg.transforms) if (!out.tf_children.includes(t.child_frame_id)) out.tf_children.push(t.child_frame_id);
  if (channel.topic === "/skeletons") {
    const ids = msg.markers.filter((k) => k.ns === "ids").map((k) => Number(k.text));
    const joints = {};
    let orange = 0;
    for (const k of msg.markers.filter((k) => k.ns === "joints")) {
      joints[k.id] = k.points.map((p) => [p.x, p.y, p.z]);
      orange += k.colors.filter((col) => col.r === 1 && col.b === 0).length;
    }
    out.last_skeletons = { log_time: m.logTime.toString(), frame: msg.markers[0]?.header.frame_id, first_action: msg.markers[0]?.action, ids, orange_joints: orange };
    if (flags.includes("--skeletons")) skeletons.push({ log_time: m.logTime.toString(), joints });
  }
  if (channel.topic === "/semantic_map" || channel.topic.endsWith("/semantic_cloud")) {
    const label = msg.fields.find((f) => f.name === "label");
    const view = new DataView(msg.data.buffer, msg.data.byteOffset, msg.data.byteLength);
    const labels = {};
    for (let i = 0; i < msg.width; i++) {
      const l = view.getUint32(i * msg.point_step + label.offset, true);
      labels[l] = (labels[l] ?? 0) + 1;
    }
    const summary = { log_time: m.logTime.toString(), frame: msg.header.frame_id, width: msg.width, fields: msg.fields.map((f) => f.name), labels };
    if (channel.topic === "/semantic_map") out.last_map = summary;
    else c.last_cloud = summary;
  }
}

const bytes = readFileSync(file);
if (mode === "indexed") {
  const readable = { size: async () => BigInt(bytes.byteLength), read: async (o, n) => bytes.subarray(Number(o), Number(o + n)) };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  out.profile = reader.header.profile;
  out.library = reader.header.library;
  out.chunk_indexes = reader.chunkIndexes.length;
  out.statistics = reader.statistics ? plain({ message_count: reader.statistics.messageCount, channel_count: reader.statistics.channelCount, chunk_count: reader.statistics.chunkCount }) : null;
  for await (const m of reader.readMessages()) {
    const channel = reader.channelsById.get(m.channelId);
    onMessage(channel, reader.schemasById.get(channel.schemaId), m);
  }
  if (flags.includes("--skeletons")) out.skeletons = skeletons;
} else if (mode === "stream") {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  const schemas = new Map(), channels = new Map();
  out.records = 0;
  for (let r; (r = reader.nextRecord()); ) {
    out.records++;
    if (r.type === "Schema") schemas.set(r.id, r);
    else if (r.type === "Channel") channels.set(r.id, r);
    else if (r.type === "Message") onMessage(channels.get(r.channelId), schemas.get(channels.get(r.channelId).schemaId), r);
  }
  out.done = reader.done();
  out.bytes_remaining = reader.bytesRemaining();
} else {
  throw new Error("usage: read_mcap.mjs indexed|stream FILE");
}
out.messages = Object.values(out.channels).reduce((s, c) => s + c.count, 0);
console.log(JSON.stringify(out));
