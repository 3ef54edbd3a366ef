// Opens URL (a page embedding Rerun's web viewer on an MCAP file) in headless Chromium over the DevTools
// protocol, waits until the page's title says "ready" (recording loaded, time set) and then `settle_s`
// more (the viewer lays out and renders with SwiftShader), saves a PNG and prints one JSON line: {"ok", "opened", "console": [the viewer's
// warnings and errors]}. Used by scripts/screenshot-rerun; needs `ws` (scripts/fetch_test_js).
//   node scripts/screenshot-rerun.mjs URL OUT.png [timeout_s] [settle_s]
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import { writeFileSync, mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "../third_party/npm-test/node_modules/index.js"));
const WebSocket = require("ws");
const [url, out, timeoutArg, settleArg] = process.argv.slice(2);
const timeoutS = Number(timeoutArg ?? 240), settleS = Number(settleArg ?? 20);
const profile = mkdtempSync(path.join(tmpdir(), "es-rerun-"));
const port = 9800 + (process.pid % 500);
const chrome = spawn("chromium", [
  "--headless", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
  "--disable-background-networking", "--disable-component-update", "--disable-default-apps", "--disable-extensions",
  "--disable-sync", "--no-first-run", "--mute-audio", "--hide-scrollbars", "--window-size=1280,720",
  `--user-data-dir=${profile}`, `--remote-debugging-port=${port}`, "about:blank"], { stdio: "ignore" });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const deadline = Date.now() + timeoutS * 1000;
const result = { ok: false, opened: false, console: [] };
const finish = (code) => {
  try { chrome.kill("SIGKILL"); } catch {}
  try { rmSync(profile, { recursive: true, force: true }); } catch {}
  console.log(JSON.stringify(result));
  process.exit(code);
};
setTimeout(() => { result.error = "timeout"; finish(2); }, timeoutS * 1000 + 10000);
try {
  let target;
  while (!target && Date.now() < deadline) {
    try { target = (await (await fetch(`http://127.0.0.1:${port}/json/list`)).json()).find((t) => t.type === "page"); }
    catch { await sleep(300); }
  }
  if (!target) throw new Error("chromium did not start");
  const ws = new WebSocket(target.webSocketDebuggerUrl, { maxPayload: 1 << 30 });
  await new Promise((res, rej) => { ws.on("open", res); ws.on("error", rej); });
  let id = 0;
  const pending = new Map();
  ws.on("message", (raw) => {
    const m = JSON.parse(raw.toString());
    if (m.id && pending.has(m.id)) { pending.get(m.id)(m); pending.delete(m.id); }
    if (m.method === "Runtime.consoleAPICalled") {
      const text = m.params.args.map((a) => a.value ?? a.description ?? "").join(" ");
      if (/WARN|ERROR|fail|mcap/i.test(text) && !/Naga|Software rasterizer/.test(text) && result.console.length < 60) result.console.push(text.slice(0, 400));
    }
    if (m.method === "Runtime.exceptionThrown") result.console.push("exception: " + m.params.exceptionDetails.text);
  });
  const call = (method, params = {}) => new Promise((res) => { const i = ++id; pending.set(i, res); ws.send(JSON.stringify({ id: i, method, params })); });
  await call("Runtime.enable");
  await call("Page.enable");
  await call("Emulation.setDeviceMetricsOverride", { width: 1280, height: 720, deviceScaleFactor: 1, mobile: false });
  await call("Page.navigate", { url });
  while (Date.now() < deadline) {
    const r = await call("Runtime.evaluate", { expression: "document.title", returnByValue: true });
    const title = r.result?.result?.value ?? "";
    result.title = title;
    if (title.startsWith("ready")) { result.opened = true; break; }
    if (title.startsWith("start failed") || title.startsWith("no time range")) break;
    await sleep(500);
  }
  if (result.opened) await sleep(settleS * 1000);
  const t = await call("Runtime.evaluate", { expression: "document.title", returnByValue: true });
  result.title = t.result?.result?.value ?? result.title;
  const shot = await call("Page.captureScreenshot", { format: "png" });
  writeFileSync(out, Buffer.from(shot.result.data, "base64"));
  result.ok = result.opened;
  finish(result.ok ? 0 : 1);
} catch (e) {
  result.error = String(e);
  finish(1);
}
