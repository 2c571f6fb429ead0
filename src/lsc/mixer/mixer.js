// The light mixer (src/lsc/mixer_page.cpp embeds this file in every viewer
// it writes: the mixer page, the LSC's report). Relights a render from its light-group buffers:
//   image = sum_g scale_g * group_g,  scale_g = gain_g * tint_g (RGB)
// recomposited with WebGL2 (half-float group textures, float accumulation)
// or on the CPU (the default when the WebGL2 is a software rasteriser, and
// the fallback without WebGL2; see "renderer choice"), tone mapped and compared with the original
// exactly as the Light Source Cleaner does (src/lsc/metrics.cpp: exposure,
// clamp, sRGB primaries to CIELAB, deltaE76, mean / p99 / relL1), with every
// float32 operation of the C++ code reproduced (Math.fround), so that the
// page's metrics are the LSC's.
//
// Speed: a control moves one group, so a frame recomposites only that group
// on top of a cached "base" (the sum of all others): one pass over two
// images whatever the group count; an exact full recomposite runs when the
// controls rest (or on presets, solo, ...).
'use strict';
(() => {
  const $ = (id) => document.getElementById(id);
  const meta = JSON.parse($('lsc-mixer-meta').textContent);
  const W = meta.width, H = meta.height, N = W * H, G = meta.groups.length;
  const query = new URLSearchParams(location.search);
  const f = Math.fround;
  const t0 = performance.now();

  // ---------------------------------------------------------------- colour
  // src/lsc/metrics.cpp, operation by operation in float32.
  const M = [0.4124564, 0.3575761, 0.1804375, 0.2126729, 0.7151522, 0.0721750, 0.0193339, 0.1191920, 0.9503041].map(f);
  const Xn = f(f(M[0] + M[1]) + M[2]), Yn = f(f(M[3] + M[4]) + M[5]), Zn = f(f(M[6] + M[7]) + M[8]);
  const cbF = new Float32Array(1), cbU = new Uint32Array(cbF.buffer);
  const THIRD = f(1 / 3);
  function fastCbrt(x) {  // FastCbrt: exponent trick + 2 Newton steps
    if (x <= 0) return 0;
    cbF[0] = x;
    cbU[0] = ((cbU[0] / 3) >>> 0) + 709921077;
    let y = cbF[0];
    y = f(f(f(2 * y) + f(x / f(y * y))) * THIRD);
    y = f(f(f(2 * y) + f(x / f(y * y))) * THIRD);
    return y;
  }
  const LD = f(6 / 29), LD3 = f(f(LD * LD) * LD), LLIN = f(1 / f(f(3 * LD) * LD)), L4 = f(4 / 29);
  function labF(t) { return t > LD3 ? fastCbrt(t) : f(f(t * LLIN) + L4); }
  const clamp01 = (v) => (v < 0 ? 0 : v > 1 ? 1 : v);
  // Lab of a linear pixel at exposure e (PixelLab), into out[o..o+2].
  function pixelLab(r, g, b, e, out, o) {
    r = clamp01(f(r * e)); g = clamp01(f(g * e)); b = clamp01(f(b * e));
    if (r !== r) r = 0;
    if (g !== g) g = 0;
    if (b !== b) b = 0;
    const X = f(f(f(M[0] * r) + f(M[1] * g)) + f(M[2] * b));
    const Y = f(f(f(M[3] * r) + f(M[4] * g)) + f(M[5] * b));
    const Z = f(f(f(M[6] * r) + f(M[7] * g)) + f(M[8] * b));
    const fx = labF(f(X / Xn)), fy = labF(f(Y / Yn)), fz = labF(f(Z / Zn));
    out[o] = f(f(116 * fy) - 16);
    out[o + 1] = f(500 * f(fx - fy));
    out[o + 2] = f(200 * f(fy - fz));
  }
  const srgbEncode = (v) => (v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);
  const srgbDecode = (v) => (v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4));
  // Display bytes: round(255 * sRGB(clamp(v))) (report.cpp's ToDisplayBytes)
  // by a table of the 8-bit code at each of 16384 bins plus one comparison
  // with the next code's threshold (a bin never spans two thresholds).
  const SRGB_BINS = 16384, srgbCode = new Uint8Array(SRGB_BINS + 1), srgbThr = new Float64Array(256);
  for (let k = 0; k < 255; ++k) srgbThr[k] = srgbDecode((k + 0.5) / 255);
  srgbThr[255] = Infinity;
  for (let i = 0, k = 0; i <= SRGB_BINS; ++i) {
    const v = i / SRGB_BINS;
    while (v >= srgbThr[k]) ++k;
    srgbCode[i] = k;
  }
  function displayByte(v) {
    if (!(v > 0)) return 0;  // also NaN
    if (v >= 1) return 255;
    let k = srgbCode[(v * SRGB_BINS) | 0];
    if (v >= srgbThr[k]) ++k;
    return k;
  }

  // half -> float
  const HALF = new Float32Array(65536);
  for (let h = 0; h < 65536; ++h) {
    const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 31, m = h & 1023;
    HALF[h] = e === 0 ? s * m * 2 ** -24 : e === 31 ? (m ? NaN : s * Infinity) : s * (1 + m / 1024) * 2 ** (e - 15);
  }

  // Normalised blackbody RGB (pbrt-v3's "blackbody" [T 1] through the
  // renderer's own conversion), tabulated by the C++ side.
  const BB = meta.blackbody;
  function blackbodyRgb(T) {
    const i = Math.round((Math.min(BB.max, Math.max(BB.min, T)) - BB.min) / BB.step);
    return [BB.rgb[3 * i], BB.rgb[3 * i + 1], BB.rgb[3 * i + 2]];
  }
  const snapKelvin = (T) => BB.min + BB.step * Math.round((Math.min(BB.max, Math.max(BB.min, T)) - BB.min) / BB.step);

  // ---------------------------------------------------------------- state
  const groups = meta.groups.map((g, i) => ({
    index: i, name: g.name, on: true, solo: false, gain: 1, mode: 'none', kelvin: 6500, rgb: [1, 1, 1],
    editable: g.editable !== false, row: null,
  }));
  const ui = { exposure: meta.exposure, showOriginal: false, sort: 'share', filter: '', onlyChanged: false };
  const stats = { decodeMs: { base64: 0, inflate: 0, unpack: 0 }, loadMs: 0, frames: [], renderer: 'none', fullMs: [], settledAt: 0 };

  function tintOf(g) {
    if (g.mode === 'kelvin') return blackbodyRgb(g.kelvin);
    if (g.mode === 'rgb') return g.rgb;
    return [1, 1, 1];
  }
  // Effective RGB scale of every group (on/solo resolved).
  function scales() {
    const anySolo = groups.some((g) => g.solo);
    const s = new Float32Array(3 * G);
    for (const g of groups) {
      const live = g.on && (!anySolo || g.solo);
      const t = tintOf(g);
      for (let c = 0; c < 3; ++c) s[3 * g.index + c] = live ? f(f(g.gain) * f(t[c])) : 0;
    }
    return s;
  }

  // ---------------------------------------------------------------- data
  // Each group is sparse: runs of pixels that hold light (start, length in
  // row-major pixel order; zero pixels outside them) and, for the pixels of
  // the runs, RGB half floats. Work at load and in every recomposite is
  // proportional to those pixels, not to the image.
  class Group {
    constructor(runs, vals) {
      this.runs = runs;  // Uint32Array [start, length, ...]
      this.vals = vals;  // Uint16Array, 3 per pixel of the runs
      this.pixels = vals.length / 3;
    }
    // Dense half-float RGB image (for a texture).
    dense(out) {
      out.fill(0);
      const r = this.runs, v = this.vals;
      for (let k = 0, j = 0; k < r.length; k += 2) {
        out.set(v.subarray(j, j + 3 * r[k + 1]), 3 * r[k]);
        j += 3 * r[k + 1];
      }
      return out;
    }
  }
  let data = [];  // Group per group index

  async function bytesOfBase64(b64) {
    if (Uint8Array.fromBase64) return Uint8Array.fromBase64(b64);
    const r = await fetch('data:application/octet-stream;base64,' + b64);
    return new Uint8Array(await r.arrayBuffer());
  }
  async function inflate(bytes) {
    const s = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
    return new Uint8Array(await new Response(s).arrayBuffer());
  }
  // One group's block (mixer_page.h): u32 runs, u32 pixels, u32 bytes of
  // runs, the runs as LEB128 (gap from the previous run's end, length)
  // pairs, then the run pixels' half floats, RGB interleaved; all
  // little-endian, the values read in place.
  function unpackGroup(raw) {
    const dv = new DataView(raw.buffer, raw.byteOffset, raw.byteLength);
    const nRuns = dv.getUint32(0, true), n = dv.getUint32(4, true), rb = dv.getUint32(8, true);
    if (raw.length !== 12 + rb + 6 * n) throw new Error('a group block has ' + raw.length + ' bytes, expected ' + (12 + rb + 6 * n));
    const runs = new Uint32Array(2 * nRuns);
    let at = 12, end = 0, total = 0;
    const leb = () => {
      let v = 0, shift = 0, b;
      do { b = raw[at++]; v += (b & 0x7f) * 2 ** shift; shift += 7; } while (b & 0x80);
      return v;
    };
    for (let k = 0; k < nRuns; ++k) {
      const start = end + leb(), len = leb();
      runs[2 * k] = start;
      runs[2 * k + 1] = len;
      end = start + len;
      total += len;
    }
    if (end > N || total !== n || at > 12 + rb) throw new Error('bad runs in a group block');
    const v0 = raw.byteOffset + 12 + rb;
    const vals = v0 % 2 === 0 && LITTLE_ENDIAN ? new Uint16Array(raw.buffer, v0, 3 * n)
                                               : new Uint16Array(3 * n).map((_, i) => dv.getUint16(12 + rb + 2 * i, true));
    return new Group(runs, vals);
  }
  const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
  async function loadData(progress) {
    const items = meta.data.groups;
    data = new Array(G);
    let next = 0, done = 0;
    async function worker() {
      while (next < items.length) {
        const gi = next++;
        const el = $(items[gi].id);
        let t = performance.now();
        const z = await bytesOfBase64(el.textContent);
        stats.decodeMs.base64 += performance.now() - t;
        t = performance.now();
        const raw = items[gi].deflated ? await inflate(z) : z;
        stats.decodeMs.inflate += performance.now() - t;
        el.textContent = '';  // free the text
        t = performance.now();
        data[gi] = unpackGroup(raw);
        stats.decodeMs.unpack += performance.now() - t;
        progress(++done, items.length);
      }
    }
    await Promise.all([worker(), worker(), worker()]);
  }

  // ---------------------------------------------------------------- CPU composite
  // total = sum_g s_g * group_g in float32, groups in index order (as the
  // C++ recomposite, RecompositeRgb). With one group "active" (being
  // dragged), base holds the sum of the others and a frame is
  // total = base + s * group on that group's pixels only.
  class CpuComposite {
    constructor() {
      this.total = new Float32Array(3 * N);
      this.base = new Float32Array(3 * N);
      this.cur = new Float32Array(3 * G);
      this.active = -1;
      this.exact = false;
      this.stale = false;
      this.baseVersion = 0;
      this.dirty = 'all';  // what changed in total since takeDirty: 'all' or a list of group indices
    }
    takeDirty() {
      const d = this.dirty;
      this.dirty = [];
      return d === 'all' ? null : d.map((g) => data[g]);
    }
    markDirty(g) { if (this.dirty !== 'all' && !this.dirty.includes(g)) this.dirty.push(g); }
    markAllDirty() { this.dirty = 'all'; }
    full(s) {
      const t = this.total;
      t.fill(0);
      for (let g = 0; g < G; ++g) {
        const s0 = s[3 * g], s1 = s[3 * g + 1], s2 = s[3 * g + 2];
        if (s0 === 0 && s1 === 0 && s2 === 0) continue;
        const { runs, vals } = data[g];
        for (let k = 0, j = 0; k < runs.length; k += 2) {
          for (let i = 3 * runs[k], e = 3 * (runs[k] + runs[k + 1]); i < e; i += 3, j += 3) {
            t[i] = f(t[i] + f(s0 * HALF[vals[j]]));
            t[i + 1] = f(t[i + 1] + f(s1 * HALF[vals[j + 1]]));
            t[i + 2] = f(t[i + 2] + f(s2 * HALF[vals[j + 2]]));
          }
        }
      }
      this.cur.set(s);
      this.active = -1;
      this.stale = false;
      this.exact = true;
      this.dirty = 'all';
    }
    // dst = src + (d0, d1, d2) * group on the group's pixels.
    static addGroup(dst, src, grp, d0, d1, d2) {
      const { runs, vals } = grp;
      for (let k = 0, j = 0; k < runs.length; k += 2) {
        for (let i = 3 * runs[k], e = 3 * (runs[k] + runs[k + 1]); i < e; i += 3, j += 3) {
          dst[i] = src[i] + d0 * HALF[vals[j]];
          dst[i + 1] = src[i + 1] + d1 * HALF[vals[j + 1]];
          dst[i + 2] = src[i + 2] + d2 * HALF[vals[j + 2]];
        }
      }
    }
    changed(s) {
      const c = [];
      for (let g = 0; g < G; ++g)
        if (s[3 * g] !== this.cur[3 * g] || s[3 * g + 1] !== this.cur[3 * g + 1] || s[3 * g + 2] !== this.cur[3 * g + 2])
          c.push(g);
      return c;
    }
    // Brings the composite to scales s; returns 'none', 'one' (one group,
    // this.active, moved: total is brought up to date lazily, by
    // ensureTotal, so that a GPU frame costs no CPU pass), 'some' or 'full'.
    update(s) {
      const changed = this.changed(s);
      if (changed.length === 0) return 'none';
      if (changed.length > 8) { this.full(s); return 'full'; }
      if (changed.length === 1) {
        const g = changed[0];
        if (this.active !== g) {  // base = total - cur_g * group_g
          this.ensureTotal();
          this.base.set(this.total);
          CpuComposite.addGroup(this.base, this.total, data[g], -this.cur[3 * g], -this.cur[3 * g + 1], -this.cur[3 * g + 2]);
          this.active = g;
          this.baseVersion++;
        }
        this.cur.set(s.subarray(3 * g, 3 * g + 3), 3 * g);
        this.stale = true;
        this.exact = false;
        return 'one';
      }
      this.ensureTotal();
      const t = this.total;
      for (const g of changed) {
        CpuComposite.addGroup(t, t, data[g], s[3 * g] - this.cur[3 * g], s[3 * g + 1] - this.cur[3 * g + 1],
                              s[3 * g + 2] - this.cur[3 * g + 2]);
        this.cur.set(s.subarray(3 * g, 3 * g + 3), 3 * g);
        this.markDirty(g);
      }
      this.active = -1;
      this.exact = false;
      return 'some';
    }
    ensureTotal() {
      if (!this.stale) return;
      const g = this.active;
      CpuComposite.addGroup(this.total, this.base, data[g], this.cur[3 * g], this.cur[3 * g + 1], this.cur[3 * g + 2]);
      this.stale = false;
      this.markDirty(g);
    }
  }

  // ---------------------------------------------------------------- metrics
  // PerceptualMetrics::Evaluate against the original: mean and p99 deltaE76
  // (nearest rank, 1/64 histogram bins, linear inside the bin, at most the
  // max) and relL1 = sum|T - C| / sum|T|. Per-pixel deltaE and |T - C| are
  // kept, so that a frame recomputes them only where the composite changed
  // (the moved group's pixels) and then sums all of them in pixel order:
  // the same values as a full evaluation. The heat map (report.cpp's
  // DeltaEHeatMap: black -> red -> yellow -> white) is written on the way.
  const HIST_BINS = 16384, HIST_SCALE = 64;
  class Metrics {
    constructor(target, exposure) {
      this.target = target;
      this.exposure = f(exposure);
      this.lab = new Float32Array(3 * N);
      let sum = 0;
      for (let p = 0; p < N; ++p) {
        pixelLab(target[3 * p], target[3 * p + 1], target[3 * p + 2], this.exposure, this.lab, 3 * p);
        sum += Math.abs(target[3 * p]) + Math.abs(target[3 * p + 1]) + Math.abs(target[3 * p + 2]);
      }
      this.targetSumAbs = sum;
      this.hist = new Uint32Array(HIST_BINS);
      this.tmp = new Float32Array(3);
      this.de = new Float32Array(N);  // per pixel deltaE76
      this.ab = new Float32Array(N);  // per pixel |dR| + |dG| + |dB|
    }
    // Pixels [p0, p1) of candidate c; heat: RGBA bytes (row stride bytes) or null.
    pixels(c, p0, p1, heat, stride, inv) {
      const T = this.target, lab = this.lab, e = this.exposure, tmp = this.tmp, de = this.de, ab = this.ab;
      for (let p = p0; p < p1; ++p) {
        const i = 3 * p;
        pixelLab(c[i], c[i + 1], c[i + 2], e, tmp, 0);
        const dL = f(lab[i] - tmp[0]), da = f(lab[i + 1] - tmp[1]), db = f(lab[i + 2] - tmp[2]);
        let d = f(Math.sqrt(f(f(f(dL * dL) + f(da * da)) + f(db * db))));
        if (!(d === d)) d = 1e30;
        de[p] = d;
        ab[p] = f(f(Math.abs(f(T[i] - c[i])) + Math.abs(f(T[i + 1] - c[i + 1]))) + Math.abs(f(T[i + 2] - c[i + 2])));
        if (heat) {
          const x = Math.min(1, d * inv), o = (p % W) * 4 + ((p / W) | 0) * stride;
          heat[o] = Math.round(255 * Math.min(1, 3 * x));
          heat[o + 1] = Math.round(255 * Math.min(1, Math.max(0, 3 * x - 1)));
          heat[o + 2] = Math.round(255 * Math.max(0, 3 * x - 2));
          heat[o + 3] = 255;
        }
      }
    }
    // Every pixel, or (groups: a list of Group) only theirs.
    track(c, groups, heat, stride, heatMax) {
      const inv = 1 / Math.max(1e-6, heatMax);
      if (!groups) this.pixels(c, 0, N, heat, stride, inv);
      else
        for (const g of groups)
          for (let k = 0; k < g.runs.length; k += 2) this.pixels(c, g.runs[k], g.runs[k] + g.runs[k + 1], heat, stride, inv);
      return this.reduce();
    }
    reduce() {
      const de = this.de, ab = this.ab, hist = this.hist;
      hist.fill(0);
      let sumDE = 0, maxDE = 0, sumAbs = 0;
      for (let p = 0; p < N; ++p) {
        const d = de[p];
        sumDE += d;
        if (d > maxDE) maxDE = d;
        hist[d < 256 ? (f(d * HIST_SCALE) | 0) : HIST_BINS - 1]++;
        sumAbs += ab[p];
      }
      const out = { meanDeltaE: sumDE / N, maxDeltaE: maxDE, p99DeltaE: 0, relL1: 0 };
      const rank = Math.ceil(0.99 * N);
      let cum = 0;
      for (let b = 0; b < HIST_BINS; ++b) {
        const n = hist[b];
        if (cum + n >= rank) {
          const frac = n ? (rank - cum) / n : 0;
          out.p99DeltaE = Math.min(maxDE, (b + frac) / HIST_SCALE);
          break;
        }
        cum += n;
      }
      out.relL1 = this.targetSumAbs > 0 ? sumAbs / this.targetSumAbs : sumAbs > 0 ? 1e30 : 0;
      return out;
    }
    // Metrics of any candidate, leaving the tracked state alone (tests).
    evaluate(c) {
      const de = this.de, ab = this.ab;
      this.de = new Float32Array(N);
      this.ab = new Float32Array(N);
      const out = this.track(c, null, null, 0, 1);
      this.de = de;
      this.ab = ab;
      return out;
    }
  }

  // ---------------------------------------------------------------- CPU display
  // One ImageData of 2W x H: the image, then the heat map (written by
  // Metrics.track); a moved group redraws only its pixels and rows.
  class CpuView {
    constructor(canvas) {
      this.canvas = canvas;
      this.ctx = canvas.getContext('2d');
      this.img = this.ctx.createImageData(2 * W, H);
    }
    pixels(image, exposure, p0, p1) {
      const d = this.img.data, stride = 8 * W;
      for (let p = p0; p < p1; ++p) {
        const o = (p % W) * 4 + ((p / W) | 0) * stride, i = 3 * p;
        d[o] = displayByte(image[i] * exposure);
        d[o + 1] = displayByte(image[i + 1] * exposure);
        d[o + 2] = displayByte(image[i + 2] * exposure);
        d[o + 3] = 255;
      }
    }
    draw(image, exposure, groups) {
      if (!groups) {
        this.pixels(image, exposure, 0, N);
        this.ctx.putImageData(this.img, 0, 0);
        return;
      }
      let y0 = H, y1 = -1;
      for (const g of groups) {
        const r = g.runs;
        for (let k = 0; k < r.length; k += 2) this.pixels(image, exposure, r[k], r[k] + r[k + 1]);
        if (r.length) {
          y0 = Math.min(y0, Math.floor(r[0] / W));
          y1 = Math.max(y1, Math.floor((r[r.length - 2] + r[r.length - 1] - 1) / W));
        }
      }
      if (y1 >= y0) this.ctx.putImageData(this.img, 0, 0, 0, y0, 2 * W, y1 - y0 + 1);
    }
    heatTarget() { return { bytes: this.img.data.subarray(4 * W), stride: 8 * W }; }
  }

  // ---------------------------------------------------------------- WebGL2
  // The frame's recomposite on the GPU: mix = base + s * group, from a float
  // texture (the CPU's sum of every other group), a half-float texture (the
  // group being moved) and its RGB scale, tone mapped; the heat map is the
  // metrics' by-product (exactly report.cpp's colours), uploaded where it
  // changed. SwiftShader spends most of a frame on per-pixel math, so the
  // shader does as little as it can.
  const VS = `#version 300 es
    void main() { vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
                  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }`;
  const FS = `#version 300 es
    precision highp float; precision highp int;
    uniform sampler2D baseTex, groupTex, origTex;
    uniform lowp sampler2D heatTex;
    uniform vec3 s;
    uniform float exposure; uniform int showOriginal, W, H;
    out vec4 o;
    float srgb(float v) { v = clamp(v, 0.0, 1.0); return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055; }
    void main() {
      int x = int(gl_FragCoord.x), y = H - 1 - int(gl_FragCoord.y);
      if (x >= W) { o = texelFetch(heatTex, ivec2(x - W, y), 0); return; }
      ivec2 p = ivec2(x, y);
      vec3 c = (showOriginal == 1 ? texelFetch(origTex, p, 0).rgb
                                  : texelFetch(baseTex, p, 0).rgb + s * texelFetch(groupTex, p, 0).rgb) * exposure;
      o = vec4(srgb(c.r), srgb(c.g), srgb(c.b), 1.0);
    }`;
  class GlView {
    static context(canvas) {
      return canvas.getContext('webgl2', { antialias: false, depth: false, preserveDrawingBuffer: true,
                                           premultipliedAlpha: false });
    }
    // What draws the context's pixels (the driver's name when the browser
    // tells it, e.g. "ANGLE (..., SwiftShader driver)").
    static rendererName(gl) {
      const dbg = gl.getExtension('WEBGL_debug_renderer_info');
      return String(gl.getParameter(dbg ? dbg.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
    }
    constructor(gl, rendererName) {
      this.gl = gl;
      this.name = 'WebGL2 (' + rendererName + ')';
      const p = gl.createProgram();
      for (const [type, src] of [[gl.VERTEX_SHADER, VS], [gl.FRAGMENT_SHADER, FS]]) {
        const sh = gl.createShader(type);
        gl.shaderSource(sh, src);
        gl.compileShader(sh);
        if (!gl.getShaderParameter(sh, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(sh));
        gl.attachShader(p, sh);
      }
      gl.linkProgram(p);
      if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
      this.prog = p;
      this.u = {};
      for (const name of ['baseTex', 'groupTex', 'origTex', 'heatTex', 's', 'exposure', 'showOriginal', 'W', 'H'])
        this.u[name] = gl.getUniformLocation(p, name);
      this.vao = gl.createVertexArray();
      gl.bindVertexArray(this.vao);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      const tex = (unit, internal) => {
        const t = gl.createTexture();
        gl.activeTexture(gl.TEXTURE0 + unit);
        gl.bindTexture(gl.TEXTURE_2D, t);
        gl.texStorage2D(gl.TEXTURE_2D, 1, internal, W, H);
        for (const [k, v] of [[gl.TEXTURE_MIN_FILTER, gl.NEAREST], [gl.TEXTURE_MAG_FILTER, gl.NEAREST],
                              [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]])
          gl.texParameteri(gl.TEXTURE_2D, k, v);
        return t;
      };
      this.baseTex = tex(0, gl.RGB32F);
      this.groupTex = tex(1, gl.RGB16F);
      this.origTex = tex(2, gl.RGB32F);
      this.heatTex = tex(3, gl.RGBA8);
      this.heat = new Uint8Array(4 * N);
      this.dense = new Uint16Array(3 * N);
      this.group = -2;
      this.s = [0, 0, 0];
      const err = gl.getError();
      if (err) throw new Error('WebGL error ' + err + ' creating float textures');
    }
    upload(unit, tex, type, pixels) {
      const gl = this.gl;
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, tex);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, W, H, gl.RGB, type, pixels);
    }
    setOriginal(img) { this.upload(2, this.origTex, this.gl.FLOAT, img); }
    heatTarget() { return { bytes: this.heat, stride: 4 * W }; }
    // Rows of the heat map that changed (groups: null for all).
    uploadHeat(groups) {
      let y0 = 0, y1 = H - 1;
      if (groups) {
        y0 = H; y1 = -1;
        for (const g of groups)
          if (g.runs.length) {
            y0 = Math.min(y0, Math.floor(g.runs[0] / W));
            y1 = Math.max(y1, Math.floor((g.runs[g.runs.length - 2] + g.runs[g.runs.length - 1] - 1) / W));
          }
        if (y1 < y0) return;
      }
      const gl = this.gl;
      gl.activeTexture(gl.TEXTURE3);
      gl.bindTexture(gl.TEXTURE_2D, this.heatTex);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, y0, W, y1 - y0 + 1, gl.RGBA, gl.UNSIGNED_BYTE, this.heat.subarray(4 * W * y0, 4 * W * (y1 + 1)));
    }
    // The frame shows base + s * group (group -1: base alone).
    setBase(img) { this.upload(0, this.baseTex, this.gl.FLOAT, img); }
    setGroup(g) {
      if (g === this.group) return;
      this.group = g;
      if (g >= 0) this.upload(1, this.groupTex, this.gl.HALF_FLOAT, data[g].dense(this.dense));
    }
    draw(s, exposure, showOriginal) {
      const gl = this.gl, u = this.u;
      gl.viewport(0, 0, 2 * W, H);
      gl.useProgram(this.prog);
      gl.uniform1i(u.baseTex, 0);
      gl.uniform1i(u.groupTex, 1);
      gl.uniform1i(u.origTex, 2);
      gl.uniform1i(u.heatTex, 3);
      gl.uniform3f(u.s, s[0], s[1], s[2]);
      gl.uniform1f(u.exposure, exposure);
      gl.uniform1i(u.showOriginal, showOriginal ? 1 : 0);
      gl.uniform1i(u.W, W);
      gl.uniform1i(u.H, H);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
    }
    sync() {  // wait for the GPU (benchmarks): a 1-pixel read back
      const px = new Uint8Array(4);
      this.gl.readPixels(0, 0, 1, 1, this.gl.RGBA, this.gl.UNSIGNED_BYTE, px);
    }
    release() { GlView.lose(this.gl); }
    // Gives a context's memory back at once, not when the collector runs.
    static lose(gl) {
      const ext = gl.getExtension('WEBGL_lose_context');
      if (ext) ext.loseContext();
    }
  }

  // ---------------------------------------------------------------- renderer choice
  // WebGL2 on a software rasteriser runs the shader on the same CPU cores
  // as the page's script, and costs more there than the CPU renderer's
  // own pass (bench_mixer on SwiftShader: 28 fps against 50): the default
  // ('auto') then is the CPU canvas. ?renderer=webgl2 / ?renderer=cpu and
  // the renderer menu choose either one whatever the GL is.
  const SOFTWARE_GL = /swiftshader|llvmpipe|softpipe|microsoft basic render|software/i;
  // The software rasteriser a GL renderer name names (as it is spelt
  // there), or null for a GPU.
  function softwareGlName(renderer) {
    const m = SOFTWARE_GL.exec(renderer || '');
    return m ? m[0] : null;
  }
  const RENDERER_REQUESTS = ['auto', 'webgl2', 'cpu'];
  // A canvas that had a WebGL context cannot give a 2D one (nor the
  // reverse): every renderer but the first gets a new canvas.
  let canvasUsed = false;
  function unusedCanvas() {
    if (canvasUsed) {
      const fresh = canvas.cloneNode(false);
      canvas.replaceWith(fresh);
      canvas = fresh;
    }
    canvasUsed = true;
    return canvas;
  }
  // The renderer for a request: { gl: a GlView, or null for the CPU
  // canvas, why: the reason, as the page shows it }. by: who asked
  // ('?renderer=...' or 'the menu').
  function pickRenderer(want, by) {
    if (want === 'cpu') return { gl: null, why: 'asked for: ' + by };
    const ctx = GlView.context(unusedCanvas());
    if (!ctx) return { gl: null, why: 'no WebGL2 in this browser' };
    const name = GlView.rendererName(ctx);
    const soft = softwareGlName(name);
    stats.glRenderer = name;
    if (want === 'auto' && soft) {
      GlView.lose(ctx);
      return { gl: null, why: 'WebGL2 is software: ' + soft };
    }
    let gl;
    try {
      gl = new GlView(ctx, name);
    } catch (e) {
      console.warn('WebGL2 unavailable: ' + e.message);
      GlView.lose(ctx);
      return { gl: null, why: 'WebGL2 failed: ' + e.message };
    }
    if (want === 'auto') return { gl, why: 'hardware GL' };
    return { gl, why: 'asked for: ' + by + (soft ? '; software GL: ' + soft : '') };
  }
  // Switches to the renderer for a request and redraws everything with it
  // (image, heat map: the new canvas starts blank).
  function setRenderer(want, by) {
    if (!RENDERER_REQUESTS.includes(want)) want = 'auto';
    if (gpu) gpu.release();
    const pick = pickRenderer(want, by);
    gpu = pick.gl;
    view = gpu ? null : new CpuView(unusedCanvas());
    if (gpu) gpu.setOriginal(original);
    stats.renderer = gpu ? gpu.name : 'CPU (canvas 2D)';
    stats.rendererRequest = want;
    stats.rendererWhy = pick.why;
    stats.glError = gpu ? null : pick.why;
    const shown = $('renderer-why');
    shown.textContent = (gpu ? 'WebGL2' : 'CPU') + ' (' + pick.why + ')';
    shown.title = stats.renderer + (stats.glRenderer ? '\nGL: ' + stats.glRenderer : '');
    $('renderer-pick').value = want;
    cpu.markAllDirty();
    render('full');
  }

  // ---------------------------------------------------------------- engine
  let cpu = null, gpu = null, view = null, metrics = null, original = null, lastMetrics = null;
  let framePending = false, idleTimer = 0, settledWaiters = [];
  const AUTO_SETTLE = query.get('settle') !== '0';  // ?settle=0: keep the incremental composite (tests)
  let canvas = $('lsc-canvas');

  function requestFrame() {
    if (!cpu || framePending) return;
    framePending = true;
    requestAnimationFrame(frame);
  }
  function frame() {
    framePending = false;
    const tStart = performance.now();
    const how = cpu.update(scales());
    render(how);
    const ms = performance.now() - tStart;
    if (how !== 'none') stats.frames.push({ ms, how });
    if (stats.frames.length > 1000) stats.frames.splice(0, 500);
    clearTimeout(idleTimer);
    if (!cpu.exact && AUTO_SETTLE) idleTimer = setTimeout(settle, 350);
    else resolveSettled();
  }
  // The live metrics and the CPU path's display, where the composite changed.
  function updateMetrics() {
    cpu.ensureTotal();
    const dirty = cpu.takeDirty();
    if (dirty && dirty.length === 0) return dirty;  // nothing changed
    const heat = gpu ? gpu.heatTarget() : view.heatTarget();
    lastMetrics = metrics.track(cpu.total, dirty, heat.bytes, heat.stride, meta.heatMax);
    if (gpu) gpu.uploadHeat(dirty);
    stats.metricsUpdates = (stats.metricsUpdates || 0) + 1;
    showMetrics(lastMetrics);
    return dirty;
  }
  function render(how) {
    if (!gpu) {
      const dirty = updateMetrics();
      if (dirty === null || ui.showOriginal) view.draw(ui.showOriginal ? original : cpu.total, ui.exposure, null);
      else if (dirty.length) view.draw(cpu.total, ui.exposure, dirty);
      return;
    }
    // The GPU shows base + s * group while one group moves (no CPU pass per
    // frame), else the CPU's total.
    let s = [0, 0, 0];
    if (how === 'one' || (how === 'none' && cpu.stale)) {
      const g = cpu.active;
      if (gpu.baseVersion !== cpu.baseVersion) { gpu.setBase(cpu.base); gpu.baseVersion = cpu.baseVersion; }
      gpu.setGroup(g);
      s = [cpu.cur[3 * g], cpu.cur[3 * g + 1], cpu.cur[3 * g + 2]];
    } else if (how !== 'none' || gpu.baseVersion !== 'total') {
      cpu.ensureTotal();
      gpu.setBase(cpu.total);
      gpu.baseVersion = 'total';
    }
    updateMetrics();
    gpu.draw(s, ui.exposure, ui.showOriginal);
  }
  // Exact recomposite (every group, in order) once the controls rest.
  function settle() {
    const t = performance.now();
    cpu.full(scales());
    if (gpu) gpu.baseVersion = -1;
    render('full');
    stats.fullMs.push(performance.now() - t);
    resolveSettled();
  }
  function resolveSettled() {
    stats.settledAt = performance.now();
    const w = settledWaiters;
    settledWaiters = [];
    for (const r of w) r();
  }

  // ---------------------------------------------------------------- UI
  const fmt = (v, d) => (v >= 1e29 ? '∞' : v.toFixed(d));
  function showMetrics(m) {
    const b = meta.bounds || {};
    const set = (id, v, bound, d) => {
      const el = $(id);
      el.textContent = fmt(v, d);
      el.className = 'v' + (bound == null ? '' : v <= bound ? ' ok' : ' bad');
    };
    set('m-mean', m.meanDeltaE, b.maxMeanDeltaE, 3);
    set('m-p99', m.p99DeltaE, b.maxP99DeltaE, 3);
    set('m-rel', m.relL1, b.maxRelL1, 4);
    const anySolo = groups.some((g) => g.solo);
    $('m-on').textContent = groups.filter((g) => g.on && g.gain > 0 && (!anySolo || g.solo)).length + ' / ' + G;
  }
  function isChanged(g) { return !g.on || g.solo || g.gain !== 1 || g.mode !== 'none'; }
  const GAIN_STEPS = 100, GAIN_MIN_EV = -8, GAIN_MAX_EV = 3;  // slider: 0, then 2^-8 .. 8
  const gainToSlider = (v) => (v <= 0 ? 0 : Math.max(1, Math.min((GAIN_MAX_EV - GAIN_MIN_EV) * GAIN_STEPS,
                                   Math.round((Math.log2(v) - GAIN_MIN_EV) * GAIN_STEPS))));
  const sliderToGain = (p) => (p <= 0 ? 0 : Number((2 ** (p / GAIN_STEPS + GAIN_MIN_EV)).toPrecision(4)));
  const hex = (rgb) => '#' + rgb.map((v) => Math.round(255 * srgbEncode(clamp01(v))).toString(16).padStart(2, '0')).join('');

  function buildRow(g) {
    const m = meta.groups[g.index];
    const row = document.createElement('div');
    row.className = 'row';
    row.dataset.name = g.name;
    const dis = g.editable ? '' : ' disabled';
    const title = (m.editable === false ? 'locked: ' + m.note + '\n' : '') + 'lights: ' + m.lights.join(' ');
    row.innerHTML =
      `<button class="expand" title="colour">▸</button>` +
      `<input type="checkbox" class="on" checked title="on / off"${dis}>` +
      `<button class="solo" title="solo"${dis}>S</button>` +
      `<div class="name" title="${esc(title)}">${esc(g.name)}<small>${esc(m.location)}</small></div>` +
      `<div class="type" title="${esc(m.type)}">${esc(m.type)}</div>` +
      `<div class="share">${(100 * m.share).toFixed(m.share < 0.01 ? 2 : 1)}%<i style="width:${Math.min(100, 100 * m.share / maxShare)}%"></i></div>` +
      `<div class="gain"><input type="range" min="0" max="${(GAIN_MAX_EV - GAIN_MIN_EV) * GAIN_STEPS}" value="${gainToSlider(1)}" class="gslider" title="gain (log, 0 .. 8)"${dis}>` +
      `<input type="number" class="gnum" min="0" max="8" step="0.01" value="1"${dis}></div>` +
      `<button class="swatch" title="colour"></button>` +
      `<div class="colour"><select class="mode"${dis}><option value="none">no tint</option>` +
      `<option value="kelvin">blackbody</option><option value="rgb">RGB tint</option></select>` +
      `<span class="kel"><input type="range" class="kslider" min="${BB.min}" max="${BB.max}" step="${BB.step}" value="6500"${dis}>` +
      `<input type="number" class="knum" min="${BB.min}" max="${BB.max}" step="${BB.step}" value="6500"${dis}> K</span>` +
      `<span class="rgbt"><input type="color" class="cpick" value="#ffffff"${dis}> ` +
      `<input type="number" class="rn" step="0.01" min="0" value="1"${dis}><input type="number" class="gn" step="0.01" min="0" value="1"${dis}>` +
      `<input type="number" class="bn" step="0.01" min="0" value="1"${dis}></span>` +
      `<span class="lin"></span></div>`;
    if (!g.editable) row.classList.add('locked');
    const q = (c) => row.querySelector(c);
    const changed = () => { syncRow(g); requestFrame(); };
    q('.expand').onclick = q('.swatch').onclick = () => { row.classList.toggle('expanded'); syncRow(g); };
    q('.on').onchange = (e) => { g.on = e.target.checked; changed(); };
    q('.solo').onclick = () => { g.solo = !g.solo; syncAll(); requestFrame(); };
    q('.gslider').oninput = (e) => { g.gain = sliderToGain(+e.target.value); changed(); };
    q('.gnum').onchange = (e) => { g.gain = Math.min(8, Math.max(0, +e.target.value || 0)); changed(); };
    q('.mode').onchange = (e) => { g.mode = e.target.value; changed(); };
    q('.kslider').oninput = (e) => { g.kelvin = snapKelvin(+e.target.value); changed(); };
    q('.knum').onchange = (e) => { g.kelvin = snapKelvin(+e.target.value || 6500); changed(); };
    q('.cpick').oninput = (e) => {
      const h = e.target.value;
      g.rgb = [1, 3, 5].map((k) => f(srgbDecode(parseInt(h.substr(k, 2), 16) / 255)));
      changed();
    };
    for (const [cls, c] of [['.rn', 0], ['.gn', 1], ['.bn', 2]])
      q(cls).onchange = (e) => { g.rgb = g.rgb.slice(); g.rgb[c] = f(Math.max(0, +e.target.value || 0)); changed(); };
    g.row = row;
    return row;
  }
  function syncRow(g) {
    const row = g.row, q = (c) => row.querySelector(c);
    const anySolo = groups.some((x) => x.solo);
    q('.on').checked = g.on;
    q('.solo').classList.toggle('on', g.solo);
    if (document.activeElement !== q('.gnum')) q('.gnum').value = g.gain;
    q('.gslider').value = gainToSlider(g.gain);
    q('.mode').value = g.mode;
    q('.kslider').value = g.kelvin;
    if (document.activeElement !== q('.knum')) q('.knum').value = g.kelvin;
    q('.kel').classList.toggle('hidden', g.mode !== 'kelvin');
    q('.rgbt').classList.toggle('hidden', g.mode !== 'rgb');
    const t = tintOf(g);
    q('.swatch').style.background = hex(t);
    if (g.mode === 'rgb') {
      q('.cpick').value = hex(g.rgb);
      for (const [cls, c] of [['.rn', 0], ['.gn', 1], ['.bn', 2]])
        if (document.activeElement !== q(cls)) q(cls).value = +g.rgb[c].toFixed(4);
    }
    q('.lin').textContent = g.mode === 'none' ? '' : 'linear RGB ' + t.map((v) => v.toFixed(3)).join(' ');
    row.classList.toggle('off', !(g.on && (!anySolo || g.solo)) || g.gain === 0);
    row.classList.toggle('changed', isChanged(g));
  }
  function syncAll() { for (const g of groups) syncRow(g); }
  function esc(s) { return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c])); }
  const maxShare = Math.max(1e-12, ...meta.groups.map((g) => g.share));

  function layoutRows() {
    const list = $('rows');
    const order = groups.slice();
    if (ui.sort === 'share') order.sort((a, b) => meta.groups[b.index].share - meta.groups[a.index].share || a.index - b.index);
    else if (ui.sort === 'name') order.sort((a, b) => a.name.localeCompare(b.name));
    const words = ui.filter.toLowerCase().split(/\s+/).filter(Boolean);
    let shown = 0;
    for (const g of order) {
      const m = meta.groups[g.index];
      const hay = (g.name + ' ' + m.type + ' ' + m.location).toLowerCase();
      const vis = words.every((w) => hay.includes(w)) && (!ui.onlyChanged || isChanged(g));
      g.row.classList.toggle('hidden', !vis);
      shown += vis;
      list.appendChild(g.row);
    }
    $('shown').textContent = shown + ' of ' + G + ' groups';
  }

  function applyPreset(name) {
    const p = (meta.presets || []).find((x) => x.name === name);
    for (const g of groups) {
      g.on = true; g.solo = false; g.mode = 'none'; g.rgb = [1, 1, 1];
      g.gain = p ? p.scales[g.index] : 1;
      if (p && p.tints) { g.mode = 'rgb'; g.rgb = p.tints.slice(3 * g.index, 3 * g.index + 3); }
    }
    syncAll();
    layoutRows();
    requestFrame();
  }

  function choice() {
    const anySolo = groups.some((g) => g.solo);
    return {
      format: 'lsc-mixer-choice-1',
      scene: meta.scene,
      width: W, height: H,
      groups: groups.map((g) => {
        const live = g.on && (!anySolo || g.solo);
        const o = { name: g.name, gain: live ? g.gain : 0 };
        if (g.mode === 'kelvin') { o.kelvin = g.kelvin; o.tint = blackbodyRgb(g.kelvin); }
        else if (g.mode === 'rgb') o.tint = g.rgb.slice();
        if (!g.on) o.on = false;
        if (g.solo) o.solo = true;
        return o;
      }),
    };
  }
  function save() {
    const text = JSON.stringify(choice(), null, 1) + '\n';
    const a = document.createElement('a');
    a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
    a.download = (meta.sceneStem || 'scene') + '.mixer.json';
    document.body.appendChild(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }

  function initUi() {
    const rows = $('rows');
    for (const g of groups) rows.appendChild(buildRow(g));
    syncAll();
    layoutRows();
    $('search').oninput = (e) => { ui.filter = e.target.value; layoutRows(); };
    $('sort').onchange = (e) => { ui.sort = e.target.value; layoutRows(); };
    $('only-changed').onchange = (e) => { ui.onlyChanged = e.target.checked; layoutRows(); };
    $('collapse').onclick = () => {
      const c = $('panel').classList.toggle('collapsed');
      $('collapse').textContent = c ? 'expand list' : 'collapse list';
    };
    $('collapse-rows').onclick = () => { for (const g of groups) g.row.classList.remove('expanded'); };
    const ev = $('exposure'), evn = $('exposure-num');
    const setEv = (v) => { ui.exposure = meta.exposure * 2 ** v; ev.value = v; evn.value = v; drawOnly(); };
    ev.oninput = (e) => setEv(+e.target.value);
    evn.onchange = (e) => setEv(Math.max(-10, Math.min(10, +e.target.value || 0)));
    const ab = $('ab');
    const setAb = (v) => { ui.showOriginal = v; ab.classList.toggle('on', v); ab.textContent = v ? 'B: original' : 'A: mix'; drawOnly(); };
    ab.onclick = () => setAb(!ui.showOriginal);
    document.addEventListener('keydown', (e) => {
      if (e.target.tagName === 'INPUT' && e.target.type !== 'range' && e.target.type !== 'checkbox') return;
      if (e.key === 'b' || e.key === 'B') setAb(!ui.showOriginal);
    });
    const ps = $('preset');
    for (const p of meta.presets || []) ps.add(new Option(p.name, p.name));
    ps.onchange = (e) => applyPreset(e.target.value);
    // The LSC's report opens on its answer (A), the original a click away (B).
    if (meta.initialPreset) { ps.value = meta.initialPreset; applyPreset(meta.initialPreset); }
    $('reset').onclick = () => { ps.value = ''; applyPreset(''); };
    $('renderer-pick').onchange = (e) => { if (cpu) setRenderer(e.target.value, 'the menu'); };
    $('save').onclick = save;
  }
  function drawOnly() {  // exposure or A/B: the same mix, shown again
    if (!cpu) return;
    if (gpu) render('none');
    else view.draw(ui.showOriginal ? original : cpu.total, ui.exposure, null);
  }

  // ---------------------------------------------------------------- boot
  let readyResolve, readyReject;
  const ready = new Promise((res, rej) => { readyResolve = res; readyReject = rej; });
  async function boot() {
    const status = $('status');
    const phases = stats.phases = {};
    let tp = performance.now();
    const phase = (name) => { const t = performance.now(); phases[name] = Math.round(t - tp); tp = t; };
    phase('script');
    initUi();
    phase('ui');
    canvas.width = 2 * W;
    canvas.height = H;
    await loadData((done, n) => { status.textContent = 'decoding ' + done + ' / ' + n + ' groups'; });
    phase('decode');
    cpu = new CpuComposite();
    const ones = new Float32Array(3 * G).fill(1);
    cpu.full(ones);
    original = cpu.total.slice();
    phase('cpuOriginal');
    metrics = new Metrics(original, meta.exposure);
    phase('metricsInit');
    const s = scales();
    if (s.some((v) => v !== 1)) cpu.full(s);
    const asked = query.get('renderer') || 'auto';
    setRenderer(asked, '?renderer=' + asked);  // and the first frame
    phase('rendererAndFirstFrame');
    if (gpu) gpu.sync();
    phase('gpuSync');
    stats.loadMs = performance.now() - t0;
    stats.navigationMs = performance.now();
    status.textContent = `${G} groups, ${W}x${H}, ${stats.renderer}; ready in ${(stats.navigationMs / 1000).toFixed(2)} s`;
    readyResolve();
  }

  // For tests and benchmarks (tests/browser/): drive the controls as a user would.
  function byName(name) {
    const g = groups.find((x) => x.name === name);
    if (!g) throw new Error('no group ' + name);
    return g;
  }
  window.lscMixer = {
    ready, meta, stats, groups,
    get renderer() { return stats.renderer; },
    setRenderer: (want) => setRenderer(want, 'the menu'),
    softwareGlName,
    metrics: () => lastMetrics,
    settled: () => new Promise((res) => {
      if (cpu && (cpu.exact || !AUTO_SETTLE) && !framePending) res(); else settledWaiters.push(res);
    }),
    set(name, change) { Object.assign(byName(name), change); syncAll(); requestFrame(); },
    preset: applyPreset,
    choice,
    setExposureEv(v) { $('exposure-num').value = v; $('exposure-num').onchange({ target: { value: v } }); },
    showOriginal(v) { if (ui.showOriginal !== v) $('ab').click(); },
    // JS metrics of an arbitrary candidate (tests compare them with the C++ ones).
    evaluate: (candidate) => metrics.evaluate(candidate),
    composite: () => { cpu.ensureTotal(); return cpu.total; },
    original: () => original,
    // n frames of one group's gain moving as a drag would, each frame
    // waited for (sync: and the GPU's work finished, by a 1-pixel read back).
    async benchmark(name, n, sync) {
      const g = byName(name), times = [], t = performance.now(), m0 = stats.metricsUpdates || 0;
      for (let k = 0; k < n; ++k) {
        g.gain = 0.25 + 2 * (k % 20) / 20;
        syncRow(g);
        const a = performance.now();
        await new Promise((res) => { requestFrame(); requestAnimationFrame(() => res()); });
        if (sync && gpu) gpu.sync();
        times.push(performance.now() - a);
      }
      return { frames: times, wallMs: performance.now() - t, work: stats.frames.slice(-n).map((x) => x.ms),
               metricsUpdates: (stats.metricsUpdates || 0) - m0 };
    },
    // n full recomposites (every group: the solo switch of one group, on and off).
    async benchmarkFull(name, n) {
      const g = byName(name), times = [];
      for (let k = 0; k < n; ++k) {
        g.solo = !g.solo;
        syncAll();
        await new Promise((res) => { requestFrame(); requestAnimationFrame(() => res()); });
        if (gpu) gpu.sync();
        times.push(stats.frames[stats.frames.length - 1].ms);
      }
      return times;
    },
  };
  boot().catch((e) => {
    $('status').textContent = 'error: ' + e.message;
    $('status').classList.add('err');
    console.error(e);
    readyReject(e);
  });
})();
