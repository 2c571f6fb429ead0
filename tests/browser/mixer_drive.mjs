// Drives light mixer viewers as a user would and writes what they showed:
// the mixer's own pages and the LSC's report, which embeds the same viewer.
//   node mixer_drive.mjs --runs RUNS.json
// RUNS.json: [{"page": "P.html", "out": "DIR", "renderer": "cpu" | "webgl2" (?renderer=;
//              optional: the page's own choice otherwise, "auto"),
//              "actions": [...], "save": true, "screenshot": "shot.png",
//              "settle": false (keep the frames' incremental composite: no exact
//              recomposite when the controls rest)}, ...]
// actions, in order, through the page's own controls:
//   {"group": NAME, "off": true}     the on/off switch
//   {"group": NAME, "solo": true}    the solo button
//   {"group": NAME, "gain": 2.5}     the typed gain
//   {"group": NAME, "kelvin": 3200}  colour: blackbody, typed temperature
//   {"group": NAME, "rgb": "#ffaa66"} colour: RGB tint from the colour input
//   {"preset": NAME}                 the preset menu ("" = original lighting)
//   {"exposure": EV}                 the typed exposure
//   {"search": TEXT}                 the search box (result.json: shownRows)
//   {"ab": true}                     the A/B button (flips between the mix and the original)
//   {"renderer": "webgl2"}           the renderer menu ("auto", "webgl2", "cpu")
// "classify": [GL renderer names]: the page's software-rasteriser test on
// each (result.json: classified, the software name or null).
// Per run, DIR gets result.json (renderer, load time and phases, the page's
// metrics; the renderer and its reason when the page was ready (atReady)
// and at the end, the GL renderer's name, the text the page shows; the page's title, its h1/h2 headings, the preset menu's value and
// the A/B button's text), canvas.rgba (the canvas's pixels, 2W x H RGBA: the image, then
// the heat map), composite.f32 and original.f32 (the page's float
// recomposite and original, W x H x 3), choice.json ("Save", with save) and
// a screenshot; with "probe": true also probe.f32, a candidate image made
// from the original with clipped, negative, black and tiny values, and the
// page's metrics of it (result.json: probeMetrics). Exit code 1 on any failure.
import fs from 'node:fs';
import path from 'node:path';
import { launch, args, canvasBytes } from './chromium.mjs';

const runs = JSON.parse(fs.readFileSync(args(process.argv.slice(2)).runs, 'utf8'));
const { context, close } = await launch();

async function floats(page, which) {
  const b64 = await page.evaluate((w) => {
    const f = window.lscMixer[w]();
    const u = new Uint8Array(f.buffer, f.byteOffset, f.byteLength);
    let s = '';
    for (let i = 0; i < u.length; i += 0x8000) s += String.fromCharCode.apply(null, u.subarray(i, i + 0x8000));
    return btoa(s);
  }, which);
  return Buffer.from(b64, 'base64');
}

async function drive(run) {
  fs.mkdirSync(run.out, { recursive: true });
  const page = await context.newPage();
  const logs = [];
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') logs.push(m.type() + ': ' + m.text()); });
  page.on('pageerror', (e) => logs.push('pageerror: ' + e.message));
  const q = new URLSearchParams();
  if (run.renderer) q.set('renderer', run.renderer);
  if (run.settle === false) q.set('settle', '0');
  const url = 'file://' + path.resolve(run.page) + (q.toString() ? '?' + q : '');
  await page.goto(url);
  await page.evaluate(() => window.lscMixer.ready);
  const rendererNow = () => page.evaluate(() => {
    const m = window.lscMixer;
    return { renderer: m.renderer, why: m.stats.rendererWhy, request: m.stats.rendererRequest,
             glRenderer: m.stats.glRenderer || null, shown: document.getElementById('renderer-why').textContent,
             menu: document.getElementById('renderer-pick').value };
  });
  const atReady = await rendererNow();
  const row = (name) => page.locator(`.row[data-name="${name}"]`);
  for (const x of run.actions || []) {
    if (x.renderer !== undefined) await page.selectOption('#renderer-pick', x.renderer);
    if (x.preset !== undefined) await page.selectOption('#preset', x.preset);
    if (x.exposure !== undefined) { await page.fill('#exposure-num', String(x.exposure)); await page.press('#exposure-num', 'Enter'); }
    if (x.search !== undefined) await page.fill('#search', x.search);
    if (x.ab) await page.click('#ab');
    if (!x.group) continue;
    const r = row(x.group);
    if (x.off) await r.locator('.on').uncheck();
    if (x.solo) await r.locator('.solo').click();
    if (x.gain !== undefined) { await r.locator('.gnum').fill(String(x.gain)); await r.locator('.gnum').press('Enter'); }
    if (x.kelvin !== undefined || x.rgb !== undefined) {
      if (!(await r.evaluate((e) => e.classList.contains('expanded')))) await r.locator('.expand').click();
      if (x.kelvin !== undefined) {
        await r.locator('.mode').selectOption('kelvin');
        await r.locator('.knum').fill(String(x.kelvin));
        await r.locator('.knum').press('Enter');
      } else {
        await r.locator('.mode').selectOption('rgb');
        await r.locator('.cpick').fill(x.rgb);
      }
    }
  }
  await page.evaluate(() => window.lscMixer.settled());
  const result = await page.evaluate(() => {
    const m = window.lscMixer;
    return { renderer: m.renderer, glError: m.stats.glError || null, loadMs: m.stats.navigationMs,
             phases: m.stats.phases, metrics: m.metrics(), width: m.meta.width, height: m.meta.height };
  });
  Object.assign(result, await page.evaluate(() => ({
    title: document.title,
    headings: [...document.querySelectorAll('h1, h2')].map((e) => e.textContent),
    preset: document.getElementById('preset').value,
    ab: document.getElementById('ab').textContent,
    embedded: !!document.querySelector('.lsc-mixer.embedded'),
  })));
  result.atReady = atReady;
  result.rendererAtEnd = await rendererNow();
  if (run.classify) result.classified = await page.evaluate((names) => names.map(window.lscMixer.softwareGlName), run.classify);
  result.logs = logs;
  result.shownRows = await page.locator('.row:not(.hidden)').count();
  if (run.probe) {
    const probe = await page.evaluate(() => {
      const o = window.lscMixer.original(), c = new Float32Array(o.length);
      for (let i = 0; i < o.length; ++i) {
        const k = i % 101;
        c[i] = k === 0 ? -0.25 : k === 1 ? 0 : k === 2 ? 1e-7 : k < 12 ? 4 * o[i] + 1.5 : o[i] * (1 + 0.35 * Math.sin(0.37 * i));
      }
      const u = new Uint8Array(c.buffer);
      let s = '';
      for (let i = 0; i < u.length; i += 0x8000) s += String.fromCharCode.apply(null, u.subarray(i, i + 0x8000));
      return { b64: btoa(s), metrics: window.lscMixer.evaluate(c) };
    });
    fs.writeFileSync(path.join(run.out, 'probe.f32'), Buffer.from(probe.b64, 'base64'));
    result.probeMetrics = probe.metrics;
  }
  const c = await canvasBytes(page);
  fs.writeFileSync(path.join(run.out, 'canvas.rgba'), c.bytes);
  fs.writeFileSync(path.join(run.out, 'composite.f32'), await floats(page, 'composite'));
  fs.writeFileSync(path.join(run.out, 'original.f32'), await floats(page, 'original'));
  if (run.save) {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save')]);
    await download.saveAs(path.join(run.out, 'choice.json'));
  }
  await page.screenshot({ path: path.join(run.out, run.screenshot || 'screenshot.png') });
  fs.writeFileSync(path.join(run.out, 'result.json'), JSON.stringify(result, null, 1));
  console.log(JSON.stringify({ out: run.out, renderer: result.renderer, loadMs: result.loadMs, metrics: result.metrics }));
  await page.close();
}

let code = 0;
try {
  for (const run of runs) await drive(run);
} catch (e) {
  console.error('mixer_drive: ' + (e.stack || e.message));
  code = 1;
} finally {
  await close();
}
process.exit(code);
