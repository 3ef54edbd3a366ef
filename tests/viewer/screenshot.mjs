// Renders the viewer page in headless Chromium and saves a PNG once the page shows skeletons and
// voxels (or the wait times out). Driven over the DevTools protocol so that the screenshot is taken
// when the live data is on screen, not at page load. Usage:
//   node --experimental-websocket screenshot.mjs URL OUT.png [timeout_s]
// Prints one JSON line: {"ok":bool,"persons":n,"voxels":n,"frames":n,"error":s?}. Chromium flags:
// shared/reference/ecosystem.md §4 (SwiftShader WebGL, no background networking on a closed network).
import { spawn } from 'node:child_process';
import { writeFileSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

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
  const ws = new WebSocket(target.webSocketDebuggerUrl);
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
