// The light mixer's speed in headless Chromium (bench/mixer.cpp runs it):
// for the page's own renderer choice ("default": no query; the CPU on
// software GL) and for each renderer asked for by the query (WebGL2, the
// CPU canvas), the renderer used and why, the page's load time
// (navigation start to the first recomposited frame with its metrics, and
// its phases), the frame time of a gain drag on one group (each frame
// waited for, the GPU's work included), the time of a full recomposite (a
// solo switch), the CPU time these took (the renderer's main thread, the GPU
// process, all of Chromium: /proc, see chromiumCpu) and a screenshot of the
// page after the drag (mixer_<pass>.png).
//   node mixer_bench.mjs --page P.html --out DIR --group NAME [--frames 120] [--loads 3]
import fs from 'node:fs';
import path from 'node:path';
import { launch, args, chromiumCpu, cpuBetween } from './chromium.mjs';

const a = args(process.argv.slice(2));
const frames = +(a.frames || 120), loads = +(a.loads || 3);
fs.mkdirSync(a.out, { recursive: true });
const median = (v) => { const s = v.slice().sort((x, y) => x - y); return s.length ? s[Math.floor(s.length / 2)] : NaN; };
const pct = (v, q) => { const s = v.slice().sort((x, y) => x - y); return s[Math.min(s.length - 1, Math.floor(q * s.length))]; };
const { context, close, profile } = await launch();
const out = [];
let code = 0;
try {
  for (const renderer of ['default', 'webgl2', 'cpu']) {
    const r = { renderer, loads: [] };
    let page = null;
    for (let k = 0; k < loads; ++k) {  // the first load also pays for the cold disk cache
      if (page) await page.close();
      page = await context.newPage();
      const c0 = chromiumCpu(profile);
      await page.goto('file://' + path.resolve(a.page) + (renderer === 'default' ? '' : '?renderer=' + renderer));
      await page.evaluate(() => window.lscMixer.ready);
      const st = await page.evaluate(() => {
        const m = window.lscMixer;
        return { loadMs: m.stats.navigationMs, phases: m.stats.phases, renderer: m.renderer, why: m.stats.rendererWhy,
                 shown: document.getElementById('renderer-why').textContent, decodeMs: m.stats.decodeMs };
      });
      const c1 = chromiumCpu(profile);
      st.cpuMs = cpuBetween(c0, c1);
      r.loads.push(st);
      r.name = st.renderer;
      r.why = st.why;
      r.shown = st.shown;  // e.g. "CPU (WebGL2 is software: SwiftShader)"
    }
    const c0 = chromiumCpu(profile);
    const drag = await page.evaluate(([g, n]) => window.lscMixer.benchmark(g, n, true), [a.group, frames]);
    const c1 = chromiumCpu(profile);
    r.frameMs = { median: median(drag.frames), p90: pct(drag.frames, 0.9), max: Math.max(...drag.frames) };
    r.workMs = { median: median(drag.work), p90: pct(drag.work, 0.9) };
    r.fps = 1000 * frames / drag.wallMs;
    const dc = cpuBetween(c0, c1);
    r.cpuMsPerFrame = { main: dc.main / frames, gpu: dc.gpu / frames, total: dc.total / frames };
    r.metricsUpdates = drag.metricsUpdates;
    await page.evaluate(() => window.lscMixer.settled());
    await page.screenshot({ path: path.join(a.out, `mixer_${renderer}.png`) });
    const full = await page.evaluate((g) => window.lscMixer.benchmarkFull(g, 6), a.group);
    r.fullMs = { median: median(full), max: Math.max(...full) };
    await page.evaluate(() => window.lscMixer.settled());
    out.push(r);
    console.log(JSON.stringify(r));
    await page.close();
  }
  fs.writeFileSync(path.join(a.out, 'browser.json'), JSON.stringify(out, null, 1));
} catch (e) {
  console.error('mixer_bench: ' + (e.stack || e.message));
  code = 1;
} finally {
  await close();
}
process.exit(code);
