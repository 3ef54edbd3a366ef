// Renders the viewer page in headless Chromium and saves a PNG once the page shows skeletons and
// voxels (or the wait times out). Driven over the DevTools protocol so that the screenshot is taken
// when the live data is on screen, not at page load. Usage:
//   node screenshot.mjs URL OUT.png [timeout_s]   (Node ≥ 18; uses the built-in WebSocket when there is one)
// Prints one JSON line: {"ok":bool,"persons":n,"voxels":n,"frames":n,"error":s?}. Chromium flags:
// docs/reference/peers.md §4 (SwiftShader WebGL, no background networking on a closed network).
import { spawn } from 'node:child_process';
import { writeFileSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import net from 'node:net';
import { randomBytes } from 'node:crypto';

// Node < 21 without --experimental-websocket (Debian 12 ships Node 18) has no WebSocket client: a
// minimal one for the DevTools socket (text frames, client-masked, no fragmentation — what CDP uses).
class MiniWebSocket {
  constructor(url) {
    const u = new URL(url);
    this.sock = net.connect(Number(u.port), u.hostname, () => {
      this.sock.write(`GET ${u.pathname} HTTP/1.1\r\nHost: ${u.host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
                      `Sec-WebSocket-Key: ${randomBytes(16).toString('base64')}\r\nSec-WebSocket-Version: 13\r\n\r\n`);
    });
    let buf = Buffer.alloc(0), open = false;
    this.sock.on('error', e => this.onerror?.(e));
    this.sock.on('data', d => {
      buf = Buffer.concat([buf, d]);
      if (!open) {
        const end = buf.indexOf('\r\n\r\n');
        if (end < 0) return;
        buf = buf.subarray(end + 4);
        open = true;
        this.onopen?.();
      }
      for (;;) {
        if (buf.length < 2) return;
        let len = buf[1] & 0x7f, off = 2;
        if (len === 126) { if (buf.length < 4) return; len = buf.readUInt16BE(2); off = 4; }
        else if (len === 127) { if (buf.length < 10) return; len = Number(buf.readBigUInt64BE(2)); off = 10; }
        if (buf.length < off + len) return;
        const payload = buf.subarray(off, off + len);
        const op = buf[0] & 0x0f;
        buf = buf.subarray(off + len);
        if (op === 1) this.onmessage?.({ data: payload.toString('utf8') });
      }
    });
  }
  send(text) {
    const data = Buffer.from(text, 'utf8'), mask = randomBytes(4);
    const head = data.length < 126 ? Buffer.from([0x81, 0x80 | data.length])
      : data.length < 65536 ? Buffer.from([0x81, 0x80 | 126, data.length >> 8, data.length & 255])
      : (() => { const h = Buffer.alloc(10); h[0] = 0x81; h[1] = 0x80 | 127; h.writeBigUInt64BE(BigInt(data.length), 2); return h; })();
    const masked = Buffer.alloc(data.length);
    for (let i = 0; i < data.length; ++i) masked[i] = data[i] ^ mask[i & 3];
    this.sock.write(Buffer.concat([head, mask, masked]));
  }
}
const WS = globalThis.WebSocket ?? MiniWebSocket;

const [url, out, timeoutArg] = process.argv.slice(2);
const timeoutS = Number(timeoutArg ?? 30);
const profile = mkdtempSync(join(tmpdir(), 'es-chromium-'));
const port = 9300 + (process.pid % 500);
const chrome = spawn('chromium', [
  '--headless', '--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  '--disable-background-networking', '--disable-component-update', '--disable-default-apps', '--disable-extensions',
  '--disable-sync', '--no-first-run', '--mute-audio', '--hide-scrollbars', '--window-size=1280,800',
  `--user-data-dir=${profile}`, `--remote-debugging-port=${port}`, 'about:blank'], { stdio: 'ignore' });
const sleep = ms => new Promise(r => setTimeout(r, ms));
const deadline = Date.now() + timeoutS * 1000;
let result = { ok: false };
const finish = code => { try { chrome.kill('SIGKILL'); } catch {} try { rmSync(profile, { recursive: true, force: true }); } catch {}
                         console.log(JSON.stringify(result)); process.exit(code); };
setTimeout(() => { result.error = 'timeout'; finish(2); }, timeoutS * 1000 + 5000);
try {
  let target;
  while (!target && Date.now() < deadline) {
    try { target = (await (await fetch(`http://127.0.0.1:${port}/json/list`)).json()).find(t => t.type === 'page'); }
    catch { await sleep(200); }
  }
  if (!target) throw new Error('chromium did not start');
  const ws = new WS(target.webSocketDebuggerUrl);
  await new Promise((res, rej) => { ws.onopen = res; ws.onerror = rej; });
  let id = 0; const pending = new Map();
  ws.onmessage = e => { const m = JSON.parse(e.data); if (m.id && pending.has(m.id)) { pending.get(m.id)(m); pending.delete(m.id); } };
  const call = (method, params = {}) => new Promise(res => { const i = ++id; pending.set(i, res); ws.send(JSON.stringify({ id: i, method, params })); });
  await call('Page.enable');
  await call('Page.navigate', { url });
  while (Date.now() < deadline) {
    const r = await call('Runtime.evaluate', { expression: 'JSON.stringify(window.edgescene ?? null)', returnByValue: true });
    const s = JSON.parse(r.result?.result?.value ?? 'null');
    if (s) Object.assign(result, { persons: s.persons, voxels: s.voxels, frames: s.frames });
    if (s && s.persons > 0 && s.voxels > 0 && s.frames > 3) break;
    await sleep(300);
  }
  await sleep(500);  // a few more animation frames
  const shot = await call('Page.captureScreenshot', { format: 'png' });
  writeFileSync(out, Buffer.from(shot.result.data, 'base64'));
  result.ok = result.persons > 0 && result.voxels > 0;
  finish(0);
} catch (e) {
  result.error = String(e);
  finish(1);
}
