// Debian's Chromium, headless, driven over the DevTools protocol by
// playwright-core (tests/browser/package.json; installed by
// scripts/install-deps.sh, which never downloads a browser of its own).
// The flags keep Chromium off the network (this machine has none) and give
// WebGL2 through SwiftShader, Chromium's software GL, where there is no GPU.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync', '--hide-scrollbars',
  // WebGL through SwiftShader without a GPU (Chromium deprecates the silent fallback).
  '--enable-unsafe-swiftshader'];

export function findChromium() {
  for (const p of [process.env.LSC_CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser', '/usr/bin/google-chrome'])
    if (p && fs.existsSync(p)) return p;
  return null;
}

// A browser with a fresh, empty profile (removed by close()).
export async function launch() {
  const exe = findChromium();
  if (!exe) throw new Error('no Chromium (apt-get install chromium)');
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'lsc-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: exe, headless: true, args: CHROMIUM_FLAGS, acceptDownloads: true,
    viewport: { width: 1600, height: 1000 },
  });
  const close = async () => { await context.close(); fs.rmSync(profile, { recursive: true, force: true }); };
  return { context, close, profile };
}

// CPU time (ms, user + system) of the browser started with this profile and
// its child processes (/proc): all of them, the renderers' main threads
// (where the page's script runs) and the GPU process (where
// SwiftShader draws). On a loaded machine the wall time of a page is what
// the scheduler gave; these are what the page cost.
// Processes that exited between two samples (a closed page's renderer)
// would take their time out of a difference of totals: cpuBetween counts
// per process instead.
export function chromiumCpu(profile) {
  const tick = 1000 / 100;  // USER_HZ
  const procs = new Map();
  for (const d of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try {
      const st = fs.readFileSync(`/proc/${d}/stat`, 'utf8'), close = st.lastIndexOf(')');
      const f = st.slice(close + 2).split(' ');
      procs.set(+d, { ppid: +f[1], ms: (+f[11] + +f[12]) * tick, cmd: fs.readFileSync(`/proc/${d}/cmdline`, 'utf8') });
    } catch { /* gone */ }
  }
  const root = [...procs.entries()].find(([, p]) => p.cmd.includes('--user-data-dir=' + profile) && !p.cmd.includes('--type='));
  const out = { total: 0, main: 0, gpu: 0, byPid: new Map() };
  if (!root) return out;
  const ours = new Set([root[0]]);
  for (let grew = true; grew;) {
    grew = false;
    for (const [pid, p] of procs) if (!ours.has(pid) && ours.has(p.ppid)) { ours.add(pid); grew = true; }
  }
  for (const pid of ours) {
    const p = procs.get(pid), one = { total: p.ms, main: 0, gpu: 0 };
    if (p.cmd.includes('--type=gpu-process')) one.gpu = p.ms;
    if (p.cmd.includes('--type=renderer')) {
      try {  // the main thread (CrRendererMain) is the process's first thread
        const st = fs.readFileSync(`/proc/${pid}/task/${pid}/stat`, 'utf8'), close = st.lastIndexOf(')');
        const f = st.slice(close + 2).split(' ');
        one.main = (+f[11] + +f[12]) * tick;
      } catch { /* gone */ }
    }
    out.byPid.set(pid, one);
    for (const k of ['total', 'main', 'gpu']) out[k] += one[k];
  }
  return out;
}

// CPU time (ms) from sample a to sample b of chromiumCpu: per process alive
// at b (from 0 when it started after a), so that processes that exited in
// between do not count negative.
export function cpuBetween(a, b) {
  const out = { total: 0, main: 0, gpu: 0 };
  for (const [pid, one] of b.byPid) {
    const was = a.byPid.get(pid) || { total: 0, main: 0, gpu: 0 };
    for (const k of ['total', 'main', 'gpu']) out[k] += Math.max(0, one[k] - was[k]);
  }
  return out;
}

// Parses "--name value" pairs.
export function args(argv) {
  const o = {};
  for (let i = 0; i < argv.length; ++i)
    if (argv[i].startsWith('--')) o[argv[i].slice(2)] = i + 1 < argv.length && !argv[i + 1].startsWith('--') ? argv[++i] : true;
  return o;
}

// The page's canvas as raw RGBA bytes (what it shows, not a screenshot).
export async function canvasBytes(page) {
  const b64 = await page.evaluate(() => {
    const c = document.getElementById('lsc-canvas');
    const o = document.createElement('canvas');
    o.width = c.width; o.height = c.height;
    const ctx = o.getContext('2d');
    ctx.drawImage(c, 0, 0);
    const d = ctx.getImageData(0, 0, o.width, o.height).data;
    let s = '';
    for (let i = 0; i < d.length; i += 0x8000) s += String.fromCharCode.apply(null, d.subarray(i, i + 0x8000));
    return { b64: btoa(s), w: o.width, h: o.height };
  });
  return { bytes: Buffer.from(b64.b64, 'base64'), width: b64.w, height: b64.h };
}
