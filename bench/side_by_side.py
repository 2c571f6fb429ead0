#!/usr/bin/env python3
"""Live side-by-side benchmark: lsc-pbrt, pbrt-v3 and pbrt-v4 (CPU) on the same scenes.

    LSC_SHARED_DIR=../shared PBRT_V3=/path/to/pbrt-v3 PBRT_V4=/path/to/pbrt-v4 \\
        bench/side_by_side.py [--sets refs,corpus,bundled] [--scenes cornell-box,fish100] [--runs 3]

For every scene the three programs run one after the other, `--runs` rounds
(alternating: lsc, v3, v4, lsc, v3, v4, ...), at equal samples per pixel and
`--nthreads`; the table gives the median of the rounds. Per run: wall seconds
(from the parent), CPU seconds (user + system of the child, from wait4's
rusage), peak RSS (from /usr/bin/time -f %M: wait4's ru_maxrss would include this
script's own high-water mark, which a child inherits across fork + exec), rays traced where the program reports them
(lsc-pbrt's stats line; pbrt-v3's and pbrt-v4's "Regular" + "Shadow ray
intersection tests" counters) divided by the wall time, and the 1-minute load
average just before the run (the machine is shared: read the figures with it).

Scenes:
  refs     the 25 scenes of $LSC_SHARED_DIR/refs at the settings of their pbrt-v3
           timing (results.json "low_a": the Sampler, or for mlt / sppm the
           Integrator, replaced), as bench/render.sh renders them.
  corpus   scenes of $LSC_SHARED_DIR/pbrt-v3-scenes with a crop window, a
           lower resolution or fewer samples (CORPUS below), so that a run
           stays under about 20 s.
  bundled  the many-light scenes under scenes/ (luxballs33, dragon50, fish100
           and the `_extra` study scenes) at their own settings.

Every program reads the same scene text: a variant written into the cache
directory (--cache, default ~/.cache/lsc-side-by-side) next to symlinks to
every entry of the scene's folder, so relative file names resolve as in the
original. The bundled scenes' meshes are gzip-compressed PLY, which pbrt-v3
does not read: the scenes/ tree is mirrored into the cache with every
`.ply.gz` decompressed to `.ply` and every `.pbrt` file naming them rewritten
(both lsc-pbrt and pbrt-v3 then read the same plain PLY files). pbrt-v4 reads
`pbrt --upgrade` of the variant with its Includes inlined (the upgrade keeps
Include statements and leaves the included files in pbrt-v3's syntax); it is
spectral and uses its own light BVH by default, so compare its time at equal
spp, not its noise. Nothing is written into $LSC_SHARED_DIR or the scenes'
folders. Results: bench/results/side_by_side/side_by_side.{md,csv}.

A program whose binary is not given (PBRT_V3, PBRT_V4 unset, or lsc-pbrt not
built) is left out with a message; a set whose folder is absent is skipped.
"""
import argparse
import gzip
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# ---- the corpus rows: scene file, Sampler statement (None = the scene's),
# Film parameters to set, Integrator parameters to set.
CORPUS = [
    dict(id="corpus/cornell-box", file="benedikt/cornell-box/scene.pbrt",
         sampler='Sampler "sobol" "integer pixelsamples" [ 4 ]',
         film={"cropwindow": ("float", "[ 0.25 0.75 0.25 0.75 ]")}),
    dict(id="corpus/coffee", file="benedikt/coffee/scene.pbrt",
         sampler='Sampler "sobol" "integer pixelsamples" [ 8 ]',
         film={"cropwindow": ("float", "[ 0.3 0.7 0.3 0.7 ]")}),
    dict(id="corpus/caustic-glass", file="pbrt-v3/caustic-glass/glass.pbrt",
         sampler='Sampler "sobol" "integer pixelsamples" [ 4 ]',
         film={"cropwindow": ("float", "[ 0.3 0.7 0.5 0.8 ]")}),
    dict(id="corpus/f16-9a-sppm", file="pbrt-v3/caustic-glass/f16-9a.pbrt",
         film={"xresolution": ("integer", "[ 350 ]"), "yresolution": ("integer", "[ 500 ]")},
         integrator={"numiterations": ("integer", "[ 4 ]")}),
    dict(id="corpus/cloud", file="pbrt-v3/cloud/cloud.pbrt",
         sampler='Sampler "02sequence" "integer pixelsamples" [ 16 ]',
         film={"xresolution": ("integer", "[ 300 ]"), "yresolution": ("integer", "[ 300 ]")}),
    dict(id="corpus/smoke", file="pbrt-v3/cloud/smoke.pbrt",
         sampler='Sampler "02sequence" "integer pixelsamples" [ 16 ]',
         film={"xresolution": ("integer", "[ 300 ]"), "yresolution": ("integer", "[ 300 ]")}),
    dict(id="corpus/buddha-fractal", file="pbrt-v3/buddha-fractal/buddha-fractal.pbrt",
         sampler='Sampler "sobol" "integer pixelsamples" [ 8 ]',
         film={"cropwindow": ("float", "[ 0.3 0.7 0.3 0.7 ]")}),
    dict(id="corpus/f3-18", file="pbrt-v3/figures/f3-18.pbrt",
         sampler='Sampler "halton" "integer pixelsamples" [ 16 ]',
         film={"xresolution": ("integer", "[ 400 ]"), "yresolution": ("integer", "[ 300 ]")}),
    dict(id="corpus/f8-22", file="pbrt-v3/figures/f8-22.pbrt",
         sampler='Sampler "halton" "integer pixelsamples" [ 16 ]',
         film={"xresolution": ("integer", "[ 400 ]"), "yresolution": ("integer", "[ 250 ]")}),
    dict(id="corpus/f11-15", file="pbrt-v3/figures/f11-15.pbrt",
         sampler='Sampler "sobol" "integer pixelsamples" [ 16 ]',
         film={"xresolution": ("integer", "[ 300 ]"), "yresolution": ("integer", "[ 225 ]")}),
    dict(id="corpus/f10-1b", file="pbrt-v3/figures/f10-1b.pbrt"),
    dict(id="corpus/f10-1ac", file="pbrt-v3/figures/f10-1ac.pbrt",
         sampler='Sampler "halton" "integer pixelsamples" [ 2 ]',
         film={"xresolution": ("integer", "[ 100 ]"), "yresolution": ("integer", "[ 100 ]")}),
]

BUNDLED = ["luxballs33/luxballs33", "dragon50/dragon50", "fish100/fish100", "balls/balls_extra",
           "dragon/dragon_extra", "corridor/corridor_extra", "cherry/cherry_extra", "watch/watch_extra"]

PROGRAMS = ["lsc", "v3", "v4"]
LABEL = {"lsc": "lsc-pbrt", "v3": "pbrt-v3", "v4": "pbrt-v4"}


def die(msg):
    sys.exit("side_by_side: " + msg)


# ---- a small pbrt tokenizer, enough to replace statements and parameters.
TOKEN = re.compile(r'#[^\n]*|"[^"]*"|\[|\]|[^\s\[\]"#]+')
NUMBER = re.compile(r'^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$')


def tokens(text):
    return [(m.group(0), m.start(), m.end()) for m in TOKEN.finditer(text) if not m.group(0).startswith("#")]


def statements(text):
    """(directive, start, end, token list) of every statement, in order."""
    toks = tokens(text)
    out, i = [], 0
    while i < len(toks):
        t = toks[i]
        if t[0].startswith('"') or t[0] in "[]" or NUMBER.match(t[0]):
            i += 1  # stray value (should not happen in a valid file)
            continue
        j, depth = i + 1, 0
        while j < len(toks):
            w = toks[j][0]
            if w == "[":
                depth += 1
            elif w == "]":
                depth -= 1
            elif depth == 0 and not w.startswith('"') and not NUMBER.match(w):
                break
            j += 1
        out.append((t[0], t[1], toks[j - 1][2], toks[i:j]))
        i = j
    return out


def params(stmt_toks):
    """The statement's leading strings (its type, an Include's file) and its
    parameters as [(name, type, value text)]."""
    head, plist, k = [], [], 1
    toks = stmt_toks
    while k < len(toks) and toks[k][0].startswith('"') and len(toks[k][0][1:-1].split()) < 2:
        head.append(toks[k][0])
        k += 1
    while k < len(toks):
        decl = toks[k][0][1:-1].split()
        k += 1
        if k < len(toks) and toks[k][0] == "[":
            j = k
            while toks[j][0] != "]":
                j += 1
            val = " ".join(t[0] for t in toks[k:j + 1])
            k = j + 1
        else:
            val = "[ " + toks[k][0] + " ]"
            k += 1
        plist.append((decl[1] if len(decl) > 1 else decl[0], decl[0], val))
    return head, plist


def set_params(text, directive, new):
    """Sets parameters (name -> (type, value text)) of the first `directive` statement."""
    for d, s, e, toks in statements(text):
        if d != directive:
            continue
        head, plist = params(toks)
        plist = [p for p in plist if p[0] not in new] + [(n, ty, v) for n, (ty, v) in new.items()]
        stmt = " ".join([d] + head + ['"%s %s" %s' % (ty, n, v) for n, ty, v in plist])
        return text[:s] + stmt + text[e:]
    die("no %s statement to set %s in" % (directive, ", ".join(new)))


def replace_statements(text, directive, replacement):
    """The first `directive` statement becomes `replacement`, later ones go;
    with none, `replacement` goes before WorldBegin."""
    sts = [st for st in statements(text) if st[0] == directive]
    if not sts:
        m = re.search(r'^\s*WorldBegin', text, re.M)
        if not m:
            die("no %s and no WorldBegin to put one before" % directive)
        return text[:m.start()] + "\n" + replacement + "\n" + text[m.start():]
    for k, (d, s, e, _) in enumerate(reversed(sts)):
        text = text[:s] + (replacement if k == len(sts) - 1 else "") + text[e:]
    return text


def inline_includes(text, base, depth=0):
    """The text with every Include replaced by the included file's text
    (file names relative to `base`, the top-level file's folder, as pbrt-v3
    resolves them)."""
    if depth > 20:
        die("Include nesting deeper than 20")
    out, last = [], 0
    for d, s, e, toks in statements(text):
        if d != "Include":
            continue
        name = toks[1][0][1:-1]
        with open(os.path.join(base, name)) as f:
            inc = f.read()
        out += [text[last:s], "\n", inline_includes(inc, base, depth + 1), "\n"]
        last = e
    out.append(text[last:])
    return "".join(out)


# ---- variants
def link_folder(src_dir, dst_dir, skip=()):
    os.makedirs(dst_dir, exist_ok=True)
    for name in os.listdir(src_dir):
        if name in skip:
            continue
        dst = os.path.join(dst_dir, name)
        if not os.path.lexists(dst):
            os.symlink(os.path.join(src_dir, name), dst)


def write_if_changed(path, text):
    if os.path.exists(path):
        with open(path) as f:
            if f.read() == text:
                return
    with open(path, "w") as f:
        f.write(text)


def mirror_bundled(cache):
    """scenes/ mirrored into the cache: .ply.gz -> .ply, .pbrt rewritten, the rest linked."""
    src_root, dst_root = os.path.join(ROOT, "scenes"), os.path.join(cache, "bundled")
    for dirpath, dirnames, filenames in os.walk(src_root):
        rel = os.path.relpath(dirpath, src_root)
        out = os.path.normpath(os.path.join(dst_root, rel))
        os.makedirs(out, exist_ok=True)
        for name in filenames:
            src = os.path.join(dirpath, name)
            if name.endswith(".ply.gz"):
                dst = os.path.join(out, name[:-3])
                if not os.path.exists(dst) or os.path.getmtime(dst) < os.path.getmtime(src):
                    with gzip.open(src, "rb") as fi, open(dst + ".tmp", "wb") as fo:
                        shutil.copyfileobj(fi, fo)
                    os.replace(dst + ".tmp", dst)
            elif name.endswith(".pbrt"):
                with open(src) as f:
                    write_if_changed(os.path.join(out, name), f.read().replace('.ply.gz"', '.ply"'))
            else:
                dst = os.path.join(out, name)
                if not os.path.lexists(dst):
                    os.symlink(src, dst)
    return dst_root


def make_variant(cache, vid, src_file, edit):
    """Writes the variant next to links to the scene folder's entries; returns its path."""
    src_dir = os.path.dirname(src_file)
    vdir = os.path.join(cache, "variants", vid.replace("/", "_"))
    link_folder(src_dir, vdir, skip=(os.path.basename(src_file),))
    with open(src_file) as f:
        text = f.read()
    text = edit(text)
    path = os.path.join(vdir, "sbs_" + os.path.basename(src_file))
    write_if_changed(path, text)
    return path


def upgrade_for_v4(v4, path, log):
    """pbrt-v4's --upgrade of the variant with its Includes inlined, beside it."""
    base = os.path.dirname(path)
    flat = path[:-5] + ".flat.pbrt"
    with open(path) as f:
        write_if_changed(flat, inline_includes(f.read(), base))
    out = path[:-5] + ".v4.pbrt"
    if os.path.exists(out) and os.path.getmtime(out) >= os.path.getmtime(flat):
        return out, None
    r = subprocess.run([v4, "--upgrade", flat], cwd=base, capture_output=True, text=True)
    if r.returncode != 0:
        with open(log, "w") as f:
            f.write(r.stdout + r.stderr)
        return None, "pbrt --upgrade failed (%s)" % log
    with open(out, "w") as f:
        f.write(r.stdout)
    return out, None


def scene_list(args, shared, cache, have_v4):
    rows = []  # (id, set, variant path, settings)
    sets = args.sets.split(",")
    for unknown in set(sets) - {"refs", "corpus", "bundled"}:
        die("unknown set %r (refs, corpus, bundled)" % unknown)
    if "refs" in sets:
        refs = os.path.join(shared, "refs")
        if not os.path.isdir(os.path.join(refs, "scenes")):
            print("side_by_side: %s is absent: the refs set is skipped" % refs)
        else:
            results = json.load(open(os.path.join(refs, "results.json")))
            files = {e["name"]: e["file"] for e in json.load(open(os.path.join(refs, "scenes.json")))["scenes"]}
            for name, r in results.items():
                key, repl = list(r["low_a"].items())[0]
                directive = "Integrator" if key == "integrator" else "Sampler"
                path = make_variant(cache, "refs/" + name, os.path.join(refs, "scenes", files[name]),
                                    lambda t, d=directive, x=repl: replace_statements(t, d, x))
                rows.append(("refs/" + name, "refs", path, repl))
    if "corpus" in sets:
        corpus = os.path.join(shared, "pbrt-v3-scenes")
        if not os.path.isdir(corpus):
            print("side_by_side: %s is absent: the corpus set is skipped" % corpus)
        else:
            for c in CORPUS:
                def edit(t, c=c):
                    if c.get("sampler"):
                        t = replace_statements(t, "Sampler", c["sampler"])
                    if c.get("film"):
                        t = set_params(t, "Film", c["film"])
                    if c.get("integrator"):
                        t = set_params(t, "Integrator", c["integrator"])
                    return t
                path = make_variant(cache, c["id"], os.path.join(corpus, c["file"]), edit)
                settings = "; ".join(filter(None, [c.get("sampler", "own Sampler")] + [
                    "%s %s" % (n, v) for n, (_, v) in list(c.get("film", {}).items()) + list(
                        c.get("integrator", {}).items())]))
                rows.append((c["id"], "corpus", path, settings))
    if "bundled" in sets:
        broot = mirror_bundled(cache)
        for b in BUNDLED:
            rows.append(("bundled/" + os.path.basename(b), "bundled", os.path.join(broot, b + ".pbrt"),
                         "own settings, PLY gunzipped"))
    rows.sort(key=lambda r: sets.index(r[1]))  # the sets in the order given
    if args.scenes:
        want = args.scenes.split(",")
        rows = [r for r in rows if r[0] in want or r[0].split("/", 1)[1] in want]
    return rows


# ---- runs
def parse_rays(prog, out):
    if prog == "lsc":
        m = re.findall(r"lsc-pbrt stats:.* rays (\d+),", out)
        return int(m[-1]) if m else None
    n = 0
    found = False
    for name in ("Regular ray intersection tests", "Shadow ray intersection tests"):
        m = re.search(re.escape(name) + r"\s+(\d+)", out)
        if m:
            n += int(m.group(1))
            found = True
    return n if found else None


def run_one(prog, exe, scene, outdir, sid, threads, timeout):
    img = os.path.join(outdir, sid.replace("/", "_") + "." + prog + ".exr")
    cmd = [exe, "--nthreads", str(threads), "--outfile", img]
    if prog == "v4":
        cmd.append("--stats")
    cmd.append(scene)
    # Peak RSS through /usr/bin/time: a child of this process inherits the
    # parent's RSS high-water mark across fork + exec (Linux keeps it in the
    # signal struct), so wait4's ru_maxrss would be at least Python's own.
    rssfile = os.path.join(outdir, sid.replace("/", "_") + "." + prog + ".rss")
    if os.access("/usr/bin/time", os.X_OK):
        cmd = ["/usr/bin/time", "-f", "%M", "-o", rssfile] + cmd
    load = os.getloadavg()[0]
    logpath = os.path.join(outdir, sid.replace("/", "_") + "." + prog + ".log")
    with open(logpath, "w") as log:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, cwd=os.path.dirname(scene), stdout=log, stderr=subprocess.STDOUT)
        deadline = t0 + timeout
        while True:
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid != 0:
                break
            if time.perf_counter() > deadline:
                p.kill()
                pid, status, ru = os.wait4(p.pid, 0)
                return dict(error="timeout after %d s (%s)" % (timeout, logpath), load=load)
            time.sleep(0.02)
        wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    with open(logpath, errors="replace") as f:
        out = f.read()
    if p.returncode != 0:
        return dict(error="exit %d (%s)" % (p.returncode, logpath), load=load)
    rays = parse_rays(prog, out)
    rss = None
    if cmd[0] == "/usr/bin/time":
        try:
            with open(rssfile) as f:
                rss = int(f.read().split()[-1]) / 1024.0
        except (OSError, ValueError, IndexError):
            rss = None
    return dict(wall=wall, cpu=ru.ru_utime + ru.ru_stime, rss=rss, rays=rays,
                rps=rays / wall if rays else None, load=load)


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sets", default="refs,corpus,bundled")
    ap.add_argument("--scenes", default="", help="comma-separated ids (refs/cornell-box or cornell-box)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--nthreads", type=int, default=2)
    ap.add_argument("--programs", default="lsc,v3,v4")
    ap.add_argument("--timeout", type=int, default=600, help="seconds per run")
    ap.add_argument("--cache", default=os.path.join(os.path.expanduser("~"), ".cache", "lsc-side-by-side"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "side_by_side"))
    ap.add_argument("--list", action="store_true", help="print the scenes and their settings, run nothing")
    ap.add_argument("--summary", default="", help="CSV[,CSV...]: print the table of earlier runs (a scene from the "
                    "last CSV that has it) into --out, run nothing")
    args = ap.parse_args()

    shared = os.environ.get("LSC_SHARED_DIR", os.path.join(ROOT, "..", "shared"))
    exes = {"lsc": os.environ.get("LSC_PBRT", os.path.join(ROOT, "build", "lsc-pbrt")),
            "v3": os.environ.get("PBRT_V3", ""), "v4": os.environ.get("PBRT_V4", "")}
    progs = []
    for p in args.programs.split(","):
        if p not in exes:
            die("unknown program %r (lsc, v3, v4)" % p)
        e = exes[p]
        if not e:
            print("side_by_side: %s is left out (set %s to its binary)" % (LABEL[p], {"v3": "PBRT_V3", "v4": "PBRT_V4"}[p]))
        elif not (os.path.isfile(e) and os.access(e, os.X_OK)):
            print("side_by_side: %s is left out (%s is not an executable)" % (LABEL[p], e))
        else:
            progs.append(p)
    if not progs:
        die("no program to run")
    for d in (args.cache, args.out):
        real = os.path.realpath(d)
        if real.startswith(os.path.realpath(shared) + os.sep):
            die("%s is inside %s: write the cache and results elsewhere" % (d, shared))
    os.makedirs(args.cache, exist_ok=True)
    os.makedirs(args.out, exist_ok=True)
    imgdir = os.path.join(args.cache, "out")
    os.makedirs(imgdir, exist_ok=True)

    rows = scene_list(args, shared, args.cache, "v4" in progs)
    if not rows:
        die("no scenes (sets %s, scenes %r)" % (args.sets, args.scenes))
    if args.summary:
        print("\n".join(summary_from_csv(args.summary.split(","), {r[0]: r[3] for r in rows}, args.out)))
        return
    if args.list:
        for sid, sset, path, settings in rows:
            print("%-28s %s  [%s]" % (sid, path, settings))
        return

    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    print("side_by_side: %s, commit %s, %d threads, %d runs each, programs %s" %
          (stamp, commit, args.nthreads, args.runs, ", ".join(LABEL[p] for p in progs)), flush=True)
    csvpath = os.path.join(args.out, "side_by_side.csv")
    csv = open(csvpath, "w")
    csv.write("scene,set,program,run,wall_s,cpu_s,peak_rss_mb,rays,rays_per_s,load1,error\n")
    header = ("Side by side, %s, commit %s, %d threads, median of %d alternating runs; load = 1-minute load "
              "average before the runs (2 cores, shared machine)." % (stamp, commit, args.nthreads, args.runs))
    summary = []
    for sid, sset, path, settings in rows:
        scene = {p: path for p in progs}
        skip = {}
        if "v4" in progs:
            up, err = upgrade_for_v4(exes["v4"], path, os.path.join(imgdir, sid.replace("/", "_") + ".upgrade.log"))
            if err:
                skip["v4"] = err
            else:
                scene["v4"] = up
        res = {p: [] for p in progs}
        for k in range(args.runs):
            for p in progs:
                if p in skip:
                    continue
                r = run_one(p, exes[p], scene[p], imgdir, sid, args.nthreads, args.timeout)
                res[p].append(r)
                csv.write("%s,%s,%s,%d,%s,%s,%s,%s,%s,%.2f,%s\n" % (
                    sid, sset, LABEL[p], k + 1, fmt(r.get("wall"), ".3f"), fmt(r.get("cpu"), ".3f"),
                    fmt(r.get("rss"), ".1f"), r.get("rays") or "", fmt(r.get("rps"), ".4g"), r["load"],
                    r.get("error", "")))
                csv.flush()
                if "error" in r:
                    skip[p] = r["error"]
                    break
        med = medians(res, progs, skip)
        summary.append((sid, settings, med, skip))
        line = "%-28s" % sid
        for p in progs:
            if p in med:
                line += "  %s %6.2f s wall %6.2f s CPU" % (LABEL[p], med[p]["wall"], med[p]["cpu"])
            else:
                line += "  %s -" % LABEL[p]
        for p in ("v3", "v4"):
            if p in med and "lsc" in med:
                line += "  %s/lsc %.2fx" % (p, med[p]["wall"] / med["lsc"]["wall"])
        loads = [l for p in med for l in med[p]["load"]]
        if loads:
            line += "  load %.1f-%.1f" % (min(loads), max(loads))
        for p, e in skip.items():
            line += "  [%s: %s]" % (LABEL[p], e)
        print(line, flush=True)
        write_markdown(args.out, summary, progs, header)
    csv.close()
    print("\n".join(write_markdown(args.out, summary, progs, header)))
    print("CSV: %s\nMarkdown: %s" % (csvpath, os.path.join(args.out, "side_by_side.md")))


def medians(res, progs, skip):
    """Per program, the median wall, CPU, RSS and rays/s of its runs and the range of loads."""
    med = {}
    for p in progs:
        ok = [r for r in res.get(p, []) if "error" not in r]
        if p in skip or not ok:
            continue
        med[p] = {key: statistics.median([r[key] for r in ok]) if all(r[key] is not None for r in ok)
                  else None for key in ("wall", "cpu", "rss", "rps")}
        med[p]["load"] = (min(r["load"] for r in ok), max(r["load"] for r in ok))
        med[p]["runs"] = len(ok)
    return med


def write_markdown(outdir, summary, progs, header):
    others = [p for p in progs if p != "lsc" and "lsc" in progs]
    md = [header, "",
          "| scene | settings | " + " | ".join("%s wall / CPU s" % LABEL[p] for p in progs) +
          "".join(" | %s/lsc wall / CPU" % p for p in others) +
          " | Mrays/s " + " / ".join(p for p in progs) + " | RSS MB " + " / ".join(p for p in progs) + " | load |",
          "|" + "---|" * (5 + len(progs) + len(others))]
    for sid, settings, med, skip in summary:
        cells = [sid, settings.replace("|", "/")]
        for p in progs:
            cells.append("%.2f / %.2f" % (med[p]["wall"], med[p]["cpu"]) if p in med else
                         ("skipped: " + skip[p].split(" (")[0] if p in skip else "-"))
        for p in others:
            if p in med and "lsc" in med:
                cells.append("%.2fx / %.2fx" % (med[p]["wall"] / med["lsc"]["wall"], med[p]["cpu"] / med["lsc"]["cpu"]))
            else:
                cells.append("-")
        cells.append(" / ".join(fmt(med[p]["rps"] / 1e6 if p in med and med[p]["rps"] else None, ".2f")
                                for p in progs))
        cells.append(" / ".join(fmt(med[p]["rss"] if p in med else None, ".0f") for p in progs))
        loads = [l for p in med for l in med[p]["load"]]
        cells.append("%.1f-%.1f" % (min(loads), max(loads)) if loads else "-")
        md.append("| " + " | ".join(cells) + " |")
    with open(os.path.join(outdir, "side_by_side.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    return md


def summary_from_csv(paths, settings_of, outdir):
    """The table again from earlier runs' CSVs; a scene is taken from the last CSV that has it."""
    by_scene, order = {}, []
    for path in paths:
        recs = {}
        with open(path) as f:
            next(f)
            for line in f:
                c = line.rstrip("\n").split(",", 10)
                sid, prog = c[0], {v: k for k, v in LABEL.items()}[c[2]]
                num = lambda x: float(x) if x not in ("", "-") else None
                r = dict(wall=num(c[4]), cpu=num(c[5]), rss=num(c[6]), rps=num(c[8]), load=float(c[9]))
                if c[10]:
                    r["error"] = c[10]
                recs.setdefault(sid, {}).setdefault(prog, []).append(r)
        for sid, res in recs.items():
            if sid not in by_scene:
                order.append(sid)
            by_scene[sid] = res
    progs = [p for p in PROGRAMS if any(p in res for res in by_scene.values())]
    summary = []
    for sid in order:
        res = by_scene[sid]
        skip = {p: r[-1]["error"] for p, r in res.items() if r and "error" in r[-1]}
        summary.append((sid, settings_of.get(sid, ""), medians(res, progs, skip), skip))
    header = ("Side by side from %s; median of the alternating runs; load = 1-minute load average before "
              "the runs (2 cores, shared machine)." % ", ".join(os.path.relpath(p, ROOT) for p in paths))
    return write_markdown(outdir, summary, progs, header)


if __name__ == "__main__":
    main()
