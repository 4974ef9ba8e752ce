#!/usr/bin/env python3
"""tests/bench/report.py - turns the CSV of one `make bench` run into
BENCHMARKS.md and two SVG charts. Standard library only.

Usage: report.py OUTDIR BENCHMARKS.md CHARTDIR

Every number written comes from the CSV files of OUTDIR (written by the
bench programs in the same run) or from disassembling the bench programs of
that run (the operation counts); nothing is typed in here.
"""
import csv
import math
import os
import re
import subprocess
import sys

out_dir, md_path, chart_dir = sys.argv[1], sys.argv[2], sys.argv[3]


def read_csv(name):
    p = os.path.join(out_dir, name)
    if not os.path.exists(p):
        return []
    with open(p, newline="") as f:
        return list(csv.DictReader(f))


def read_kv(name):
    d = {}
    p = os.path.join(out_dir, name)
    if os.path.exists(p):
        for line in open(p):
            if "=" in line:
                k, v = line.rstrip("\n").split("=", 1)
                d[k] = v
    return d


machine = read_kv("machine.txt")
peak = read_csv("peak.csv")
prim = read_csv("prim_double.csv") + read_csv("prim_float.csv")
render = read_csv("render_double.csv") + read_csv("render_float.csv")
image = read_csv("image_double.csv")
peers = read_csv("peers_double.csv") + read_csv("peers_float.csv")
versions = {}
vp = os.path.join(out_dir, "peers_versions.txt")
if os.path.exists(vp):
    for line in open(vp):
        if "," in line:
            k, v = line.strip().split(",", 1)
            versions[k] = v
quick = machine.get("quick") == "1"
chart_link = os.path.relpath(chart_dir, os.path.dirname(os.path.abspath(md_path)))


def f(x, nd=3):
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return "%.2e" % x
    return ("%." + str(nd) + "g") % x


# ---- operation counts from the disassembly ---------------------------------
ARITH = re.compile(r"^v?(add|sub|mul|div|sqrt|min|max)(ss|sd|ps|pd)$")
FMA = re.compile(r"^vf(n?)m(add|sub)(132|213|231)(ss|sd|ps|pd)$")


def lanes(suffix, operands):
    if suffix in ("ss", "sd"):
        return 1
    wide = "ymm" in operands
    n = 4 if suffix == "ps" else 2
    return n * (2 if wide else 1)


def disassemble(binary):
    funcs, cur = {}, None
    try:
        text = subprocess.run(["objdump", "-d", "--no-show-raw-insn", binary], capture_output=True, text=True,
                              check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    for line in text.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
        if m:
            cur = m.group(1)
            funcs[cur] = []
            continue
        if cur is None or "\t" not in line:
            continue
        parts = line.split("\t")
        ins = parts[-1].strip() if len(parts) >= 2 else ""
        if not ins:
            continue
        tok = ins.split(None, 1)
        funcs[cur].append((tok[0], tok[1] if len(tok) > 1 else ""))
    return funcs


def op_count(funcs, name, seen=None):
    """FP arithmetic operations (flops) in the code of name and of every
    function it calls (all branches: an upper bound for one call); a call
    into libm (@plt) counts as one operation."""
    if funcs is None or name not in funcs:
        return None
    seen = seen if seen is not None else set()
    if name in seen:
        return 0
    seen.add(name)
    n = 0
    for mn, ops in funcs[name]:
        m = ARITH.match(mn)
        if m:
            n += lanes(m.group(2), ops)
            continue
        m = FMA.match(mn)
        if m:
            n += 2 * lanes(m.group(4), ops)
            continue
        if mn.startswith("call") or (mn.startswith("jmp") and "<" in ops):
            t = re.search(r"<([^>+]+)>", ops)
            if not t:
                continue
            tgt = t.group(1)
            whole = "+" not in ops  # a jump to another function's start: a tail call
            if tgt.endswith("@plt"):
                n += 1
            elif tgt in funcs and tgt != name and (mn.startswith("call") or whole):
                n += op_count(funcs, tgt, seen) or 0
    return n


OPFUNC = {
    ("sphere", "textbook"): "uvt_sphere_hit_textbook",
    ("sphere", "robust"): "uvt_sphere_hit",
    ("triangle", "Moeller-Trumbore"): "uvt_triangle_hit_mt",
    ("triangle", "watertight"): "uvt_triangle_hit",
    ("quad", "bilinear patch"): "uvt_quad_hit",
    ("quad", "two triangles"): "quad_two_tris|k_quad_tris",
    ("inverse bilin.", "stable (library)"): "uvt_bilinear_inverse",
    ("inverse bilin.", "textbook |k2|<1e-3"): "inverse_textbook|k_inv_text",
    ("sphere uv", "atan2 (library)"): "uvt_sphere_uv",
    ("sphere uv", "chapter acos"): "uvt_sphere_uv_chapter",
    ("sampling", "nearest"): "uvt_image_sample",
    ("sampling", "bilinear"): "uvt_image_sample",
    ("sampling", "nearest (textbook)"): "uvt_image_sample_chapter",
    ("sampling", "bilinear (textbook)"): "uvt_image_sample_chapter",
    ("sampling", "textbook bil. moved"): "uvt_image_sample_chapter",
}
dis = {p: disassemble(os.path.join(out_dir, p, "bench_prim")) for p in ("double", "float")}


def ops_of(precision, prim_name, variant):
    names = OPFUNC.get((prim_name, variant), "").split("|")
    for nm in names:
        c = op_count(dis.get(precision), nm)
        if c is not None:
            return c
    return None


peak_by = {(r["kind"], r["precision"]): float(r["gflops_median"]) for r in peak}

# ---- SVG charts ------------------------------------------------------------
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"]


def esc(s):
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def log_axis(vals, floor):
    vals = [max(v, floor) for v in vals]
    lo, hi = math.floor(math.log10(min(vals))), math.ceil(math.log10(max(vals)))
    if hi <= lo:
        hi = lo + 1
    return lo, hi


def panel(svg, x0, y0, w, h, title, series, xlabel, ylabel, yfloor, lines=False):
    """series: list of (label, colour, [(x, y, tag)]). Log-log axes."""
    xs = [p[0] for s in series for p in s[2]]
    ys = [p[1] for s in series for p in s[2]]
    if not xs:
        return
    xlo, xhi = log_axis(xs, 1e-9)
    ylo, yhi = log_axis(ys, yfloor)
    L, R, T, B = 58, 10, 24, 38
    pw, ph = w - L - R, h - T - B

    def X(v):
        return x0 + L + (math.log10(max(v, 1e-9)) - xlo) / (xhi - xlo) * pw

    def Y(v):
        return y0 + T + ph - (math.log10(max(v, yfloor)) - ylo) / (yhi - ylo) * ph

    svg.append('<text x="%.1f" y="%.1f" font-size="13" font-weight="bold">%s</text>' % (x0 + L, y0 + 16, esc(title)))
    svg.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="none" stroke="#888"/>' %
               (x0 + L, y0 + T, pw, ph))
    for e in range(xlo, xhi + 1):
        xx = X(10 ** e)
        svg.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#eee"/>' % (xx, y0 + T, xx, y0 + T + ph))
        svg.append('<text x="%.1f" y="%.1f" font-size="10" text-anchor="middle">1e%d</text>' %
                   (xx, y0 + T + ph + 13, e))
    step = 1 if yhi - ylo <= 8 else 2
    for e in range(ylo, yhi + 1, step):
        yy = Y(10 ** e)
        svg.append('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" stroke="#eee"/>' % (x0 + L, yy, x0 + L + pw, yy))
        svg.append('<text x="%.1f" y="%.1f" font-size="10" text-anchor="end">1e%d</text>' % (x0 + L - 4, yy + 3, e))
    svg.append('<text x="%.1f" y="%.1f" font-size="11" text-anchor="middle">%s</text>' %
               (x0 + L + pw / 2, y0 + h - 6, esc(xlabel)))
    svg.append('<text x="%.1f" y="%.1f" font-size="11" text-anchor="middle" transform="rotate(-90 %.1f %.1f)">%s</text>'
               % (x0 + 12, y0 + T + ph / 2, x0 + 12, y0 + T + ph / 2, esc(ylabel)))
    ly = y0 + T + 12
    for label, col, pts in series:
        if lines and len(pts) > 1:
            svg.append('<polyline fill="none" stroke="%s" stroke-width="1.5" points="%s"/>' %
                       (col, " ".join("%.1f,%.1f" % (X(p[0]), Y(p[1])) for p in pts)))
        for p in pts:
            svg.append('<circle cx="%.1f" cy="%.1f" r="4" fill="%s" fill-opacity="0.8"/>' % (X(p[0]), Y(p[1]), col))
            if p[2]:
                svg.append('<text x="%.1f" y="%.1f" font-size="9" fill="%s">%s</text>' %
                           (X(p[0]) + 5, Y(p[1]) - 4, col, esc(p[2])))
        svg.append('<text x="%.1f" y="%.1f" font-size="10" fill="%s">&#9679; %s</text>' %
                   (x0 + L + pw - 4 - 6.0 * len(label), ly, col, esc(label)))
        ly += 13


def write_svg(path, width, height, body):
    with open(path, "w") as fh:
        fh.write('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" '
                 'font-family="sans-serif">\n<rect width="100%%" height="100%%" fill="white"/>\n' %
                 (width, height, width, height))
        fh.write("\n".join(body))
        fh.write("\n</svg>\n")


os.makedirs(chart_dir, exist_ok=True)
prims_order = []
for r in prim:
    if r["primitive"] not in prims_order:
        prims_order.append(r["primitive"])

# chart 1: speed against error, one panel per primitive, every (variant,
# precision) on every input set
body = []
PW, PH = 420, 300
for i, pn in enumerate(prims_order):
    rows = [r for r in prim if r["primitive"] == pn]
    series = []
    keys = []
    for r in rows:
        k = (r["variant"], r["precision"])
        if k not in keys:
            keys.append(k)
    for j, k in enumerate(keys):
        pts = [(float(r["ns_median"]), float(r["err_max"]), r["inputs"]) for r in rows
               if (r["variant"], r["precision"]) == k]
        series.append(("%s (%s)" % k, COLORS[j % len(COLORS)], pts))
    unit = rows[0]["err_unit"] if rows else ""
    panel(body, (i % 2) * PW, (i // 2) * PH, PW, PH, pn, series, "ns per call (median)",
          "max error (%s)" % unit, 1e-2)
write_svg(os.path.join(chart_dir, "speed_vs_error.svg"), 2 * PW, ((len(prims_order) + 1) // 2) * PH, body)

# chart 2: image RMSE against render time
body = []
series = []
for j, flt in enumerate(("nearest", "bilinear")):
    pts = [(float(r["seconds"]), float(r["rmse"]), r["spp"] + " spp") for r in image
           if r["filter"] == flt and float(r["rmse"]) > 0]
    series.append((flt, COLORS[j], pts))
panel(body, 0, 0, 640, 400, "Grazing floor + distant sphere: RMSE against render time", series,
      "render time, seconds (all cores)", "RMSE against the filter's own reference", 1e-5, lines=True)
write_svg(os.path.join(chart_dir, "image_rmse_vs_time.svg"), 640, 400, body)

# chart 3 and section 4b: the texture filters (tests/bench/bench_filter.c)
def filter_section(w, rows, chart_dir, chart_link):
    """Image error against time for nearest, bilinear, trilinear and EWA
    against one bilinear reference per scene; the issue 9 targets."""
    if not rows:
        return

    def interp(x, y, at):
        if at <= x[0]:
            return y[0]
        for i in range(1, len(x)):
            if at <= x[i]:
                t = (math.log(at) - math.log(x[i - 1])) / (math.log(x[i]) - math.log(x[i - 1]))
                return math.exp(math.log(y[i - 1]) + t * (math.log(y[i]) - math.log(y[i - 1])))
        return y[-1]

    def time_to(t, e, target):
        if e[0] <= target:
            return t[0]
        for i in range(1, len(t)):
            if e[i] <= target:
                a = (math.log(target) - math.log(e[i - 1])) / (math.log(e[i]) - math.log(e[i - 1]))
                return math.exp(math.log(t[i - 1]) + a * (math.log(t[i]) - math.log(t[i - 1])))
        return None

    scenes = []
    for r in rows:
        if r["scene"] not in scenes:
            scenes.append(r["scene"])
    filters = ["nearest", "bilinear", "trilinear", "ewa"]
    body = []
    for i, sc in enumerate(scenes):
        series = []
        for j, flt in enumerate(filters):
            pts = [(float(r["seconds"]), float(r["rmse_tex"]), r["spp"]) for r in rows
                   if r["scene"] == sc and r["filter"] == flt and float(r["rmse_tex"]) > 0]
            series.append((flt, COLORS[j], pts))
        panel(body, i * 400, 0, 400, 340, "%s: RMSE (textured pixels) against time" % sc, series,
              "render time, s (all cores)", "RMSE vs bilinear reference", 1e-5, lines=True)
    write_svg(os.path.join(chart_dir, "filter_rmse_vs_time.svg"), 400 * max(1, len(scenes)), 340, body)

    any_row = rows[0]
    w("## 4b. Texture filters: image error against time")
    w("")
    w("tests/bench/bench_filter.c. Scenes of %s x %s pixels: a checker floor to the horizon, a distant "
      "earth-mapped globe, Spot seen small. ONE reference per scene for every filter: a bilinear render at %s "
      "spp (the pixel-box average). RMSE of linear RGB over the whole image, and over the pixels wholly on one "
      "textured object (`tex`: a silhouette against the background aliases alike in every filter). Renders on "
      "all cores. The `warp` rows: a 1024 x 1024 checker of 3-pixel squares scaled by 0.2 and turned 0.3 "
      "radians (uvt_warp, one thread); N spp there is an n x n times larger output box-averaged down, the "
      "reference a bilinear warp at 64 x 64 per pixel." % (any_row["width"], any_row["height"], any_row["ref_spp"]))
    w("")
    w("| scene | filter | spp | RMSE | RMSE tex | render s |")
    w("|---|---|--:|--:|--:|--:|")
    for r in rows:
        if r["filter"] == "reference":
            continue
        w("| %s | %s | %s | %s | %s | %s |" % (r["scene"], r["filter"], r["spp"], f(r["rmse"], 4),
                                               f(r["rmse_tex"], 4), f(r["seconds"])))
    w("")
    w("Targets (bilinear against EWA; \"equal time\": bilinear's RMSE interpolated log-log at EWA's 1-spp "
      "render time):")
    w("")
    for sc in scenes:
        for col in ("rmse", "rmse_tex") if sc != "warp" else ("rmse",):
            b = [r for r in rows if r["scene"] == sc and r["filter"] == "bilinear"]
            e = [r for r in rows if r["scene"] == sc and r["filter"] == "ewa"]
            if not b or not e:
                continue
            bt, be = [float(r["seconds"]) for r in b], [float(r[col]) for r in b]
            et, ee = [float(r["seconds"]) for r in e], [float(r[col]) for r in e]
            ratio = interp(bt, be, et[0]) / ee[0] if ee[0] > 0 else float("inf")
            tb, te = time_to(bt, be, 0.01), time_to(et, ee, 0.01)
            if tb and te:
                tt = "%.1fx shorter (bilinear %s s, EWA %s s)" % (tb / te, f(tb), f(te))
                met = tb / te >= 10
            elif te:
                tt = "more than %.1fx shorter (bilinear does not reach 0.01 by 64 spp)" % (bt[-1] / te)
                met = bt[-1] / te >= 10
            else:
                tt = "EWA does not reach 0.01 by 64 spp"
                met = False
            w("- %s, %s: at equal time EWA's RMSE is %.1fx lower (target >= 4: %s); time to RMSE 0.01: %s "
              "(target >= 10: %s)." % (sc, col.replace("rmse_tex", "RMSE tex").replace("rmse", "RMSE"), ratio,
                                        "met" if ratio >= 4 else "NOT met", tt, "met" if met else "NOT met"))
    w("")
    w("![filters: RMSE against time](%s/filter_rmse_vs_time.svg)" % chart_link)
    w("")


filters_rows = read_csv("filter_double.csv")

# ---- BENCHMARKS.md ---------------------------------------------------------
md = []
w = md.append
w("# uvtrace benchmarks")
w("")
w("Written by `make bench%s` (tests/bench/) on %s; every number below comes from that one run "
  "(raw CSV in `%s/`). Regenerate with `make bench` (full, about 15 minutes on two cores) "
  "or `make bench QUICK=1` (under a minute, fewer inputs and repetitions; CI runs it)." %
  (" QUICK=1" if quick else "", machine.get("date", "?"), out_dir))
w("")
if quick:
    w("**This is a QUICK run**: small input sets, 5 repetitions, no 10^6 meshes, no float renders; "
      "use it to see that the bench works, not for the figures.")
    w("")
w("## The machine")
w("")
w("| | |")
w("|---|---|")
w("| CPU | %s (%s online cores; %s) |" % (machine.get("cpu", "?"), machine.get("cores", "?"),
                                         machine.get("flags_cpu", "").strip()))
w("| OS | %s |" % machine.get("kernel", "?"))
w("| C compiler | %s |" % machine.get("cc", "?"))
w("| C++ compiler | %s |" % machine.get("cxx", "?"))
w("| flags | `%s` |" % machine.get("cflags", "?").strip())
w("| peers | Embree %s; OpenImageIO %s |" % (versions.get("embree", "missing"), versions.get("openimageio", "missing")))
w("| load average | %s at the start, %s at the end (%s users logged in) |" %
  (machine.get("load", "?"), machine.get("load_end", "?"), machine.get("users", "?")))
w("| run time | %s s |" % machine.get("seconds", "?"))
w("")
w("The machine was shared with other engineers during the run (see the load average): the spread "
  "[min max] of the repetitions is shown everywhere and the medians are noisy, most of all on all cores.")
w("")
for k in ("embree", "openimageio"):
    if versions.get(k, "missing").startswith(("missing", "unavailable")):
        w("**%s is MISSING**: its comparison was skipped (`make deps` installs it)." % k)
        w("")

w("## 1. Primitives: speed and error on the same inputs")
w("")
w("ns per call: median of the repetitions [min max], one thread, after a warm-up. Error against a binary128 "
  "(`__float128`) evaluation of the same rounded inputs: **ulp** = distance of o + t d (with the returned t) "
  "from the true surface, in ulps of the coordinates' magnitude (the geometric residual of docs/NUMERICS.md); "
  "**eps** = absolute error of (alpha, beta) or (u, v) in units of UVT_REAL_EPSILON; **float eps** = "
  "colour error in units of FLT_EPSILON. *wrong* = hit/miss decisions (or preimages, or u = 1 seam "
  "outputs, or colours off by more than 1/1024) that differ from the reference outside an ambiguity band "
  "(4 ulps of the silhouette for spheres, 64 eps of a triangle's edge, 1e-4 of a quad's). *leaks* = "
  "edge-aimed rays that pass through a closed mesh without hitting any of its faces (512-triangle and "
  "256-quad generated closed meshes). *hits* = fraction of calls returning true.")
w("")
for prec in ("double", "float"):
    rows = [r for r in prim if r["precision"] == prec]
    if not rows:
        continue
    w("### uvt_real = %s" % prec)
    w("")
    w("| primitive | variant | inputs | n | ns median [min max] | err max | err p99.99 | unit | wrong | leaks | NaN | hits |")
    w("|---|---|---|--:|--:|--:|--:|---|--:|--:|--:|--:|")
    for r in rows:
        w("| %s | %s | %s | %s | %s [%s %s] | %s | %s | %s | %s | %s | %s | %.3f |" %
          (r["primitive"], r["variant"].replace("|", "\\|"), r["inputs"], r["n"], f(r["ns_median"]), f(r["ns_min"]),
           f(r["ns_max"]), f(r["err_max"]), f(r["err_p9999"]), r["err_unit"], r["wrong"], r["leaks"], r["nans"],
           float(r["hit_rate"])))
    w("")
w("![speed against error](%s/speed_vs_error.svg)" % chart_link)
w("")
w("*Speed against error, one panel per primitive: each point is one (variant, precision) on one input "
  "set; down and to the left is better.*")
w("")

# robust against textbook, on the hard inputs
PAIRS = [("sphere", "textbook", "robust"), ("triangle", "Moeller-Trumbore", "watertight"),
         ("quad", "two triangles", "bilinear patch"), ("inverse bilin.", "textbook |k2|<1e-3", "stable (library)"),
         ("sphere uv", "chapter acos", "atan2 (library)"), ("sampling", "nearest", "bilinear")]
w("### Robust against textbook, per input set")
w("")
w("| precision | primitive | inputs | textbook: err max, wrong, leaks | robust: err max, wrong, leaks | "
  "error ratio | cost of robust (ns) |")
w("|---|---|---|---|---|--:|--:|")
for prec in ("double", "float"):
    for pn, a, b in PAIRS:
        if pn == "sampling":
            continue
        sets = []
        for r in prim:
            if r["precision"] == prec and r["primitive"] == pn and r["inputs"] not in sets:
                sets.append(r["inputs"])
        for s in sets:
            ra = [r for r in prim if r["precision"] == prec and r["primitive"] == pn and r["variant"] == a and r["inputs"] == s]
            rb = [r for r in prim if r["precision"] == prec and r["primitive"] == pn and r["variant"] == b and r["inputs"] == s]
            if not ra or not rb:
                continue
            ra, rb = ra[0], rb[0]
            ea, eb = float(ra["err_max"]), float(rb["err_max"])
            ratio = "%s" % f(ea / eb) if eb > 0 else "-"
            w("| %s | %s | %s | %s %s, %s, %s | %s %s, %s, %s | %s | %+.1f |" %
              (prec, pn, s, f(ea), ra["err_unit"], ra["wrong"], ra["leaks"], f(eb), rb["err_unit"], rb["wrong"],
               rb["leaks"], ratio, float(rb["ns_median"]) - float(ra["ns_median"])))
w("")
w("(For quads the 'textbook' column is the two-triangle split: its error is the distance between the two "
  "triangles and the true bilinear patch, an approximation error rather than rounding.)")
w("")

# the textbook sampler (uvt_image_sample_chapter) against the exact one
w("### Texture sampling: the textbook version against the exact one")
w("")
w("| precision | inputs | filter | exact: ns, err max, wrong | textbook: ns, err max, wrong | "
  "textbook moved by half a texel: err max |")
w("|---|---|---|---|---|--:|")
for prec in ("double", "float"):
    for s_ in ("random", "edges/far"):
        for flt in ("nearest", "bilinear"):
            row = lambda v: next((r for r in prim if (r["precision"], r["primitive"], r["variant"], r["inputs"]) ==
                                  (prec, "sampling", v, s_)), None)
            ra, rb, rm = row(flt), row(flt + " (textbook)"), row("textbook bil. moved")
            if not ra or not rb:
                continue
            w("| %s | %s | %s | %s, %s, %s | %s, %s, %s | %s |" %
              (prec, s_, flt, f(ra["ns_median"]), f(ra["err_max"]), ra["wrong"], f(rb["ns_median"]),
               f(rb["err_max"]), rb["wrong"], f(rm["err_max"]) if rm and flt == "bilinear" else "-"))
w("")
w("(Errors in float epsilons against binary128 of the exact sampler's definition, 512 x 512 RGB, repeat; "
  "wrong = a channel off by more than 1/1024. The textbook bilinear puts texel i at x = i instead of i + 0.5, "
  "half a texel away, so every lookup differs; moved back by that half texel, what is left is its rounding: "
  "x = u W and (1 - v) H in uvt_real. The textbook nearest differs at texel boundaries (rows closed at the "
  "top, floor of a product rounded onto an integer) and, in float, where 1 - v rounds. include/uvtrace/image.h, "
  "\"THE TEXTBOOK VERSION\".)")
w("")

# ---- the limit
w("## 2. The limit: operations per call against the machine's peak")
w("")
w("Peak of one core, measured in this run with independent multiply-add chains (tests/bench/peak.c), GFLOP/s:")
w("")
w("| kind | precision | GFLOP/s median [min max] |")
w("|---|---|--:|")
for r in peak:
    w("| %s | %s | %s [%s %s] |" % (r["kind"], r["precision"], f(r["gflops_median"]), f(r["gflops_min"]),
                                    f(r["gflops_max"])))
w("")
w("*ops* = floating-point arithmetic operations in the compiled code of the kernel and of everything it calls, "
  "counted from the disassembly of this run's bench_prim (objdump; all branches, so an upper bound for one "
  "call; a libm call such as atan2, fma or sqrt counts as one). Achieved = ops / ns on the 'random' inputs.")
w("")
w("| precision | primitive | variant | ops | ns | achieved GFLOP/s | % of scalar peak | % of AVX2-FMA peak |")
w("|---|---|---|--:|--:|--:|--:|--:|")
for r in prim:
    if r["inputs"] != "random":
        continue
    ops = ops_of(r["precision"], r["primitive"], r["variant"])
    if ops is None:
        continue
    ns = float(r["ns_median"])
    gf = ops / ns
    ps = peak_by.get(("scalar", r["precision"]))
    pv = peak_by.get(("avx2fma", r["precision"]))
    w("| %s | %s | %s | %d | %s | %s | %s | %s |" %
      (r["precision"], r["primitive"], r["variant"].replace("|", "\\|"), ops, f(ns), f(gf),
       ("%.1f%%" % (100 * gf / ps)) if ps else "-", ("%.1f%%" % (100 * gf / pv)) if pv else "-"))
w("")
w("Scalar code with -ffp-contract=off uses one lane of one port: even a kernel that retires only arithmetic "
  "stays far below the vector FMA peak. The distance to the scalar peak is latency (dependent chains, "
  "divisions and square roots), branches and the cost of the call itself (structs passed by value).")
w("")

# ---- renders
w("## 3. Whole renders: rays per second, BVH build, growth with primitive count")
w("")
w("Primary rays: a %s camera at 2.5 bounding radii; shadow rays: from each primary hit (moved off the "
  "surface) to a point light (uvt_renderer_occluded), misses from the eye. Mrays/s median [min max]; "
  "ns/ray is per thread (threads / rate). Generated meshes: closed bumpy spheres of triangles, or of "
  "non-planar bilinear quads (with triangle fans at the poles)." % ("128 x 128" if quick else "384 x 384"))
w("")
w("| precision | mesh | faces | rays | threads | Mrays/s median [min max] | ns/ray | hit rate | BVH build s | BVH bytes/face | depth |")
w("|---|---|--:|---|--:|--:|--:|--:|--:|--:|--:|")
for r in render:
    thr = int(r["threads"])
    w("| %s | %s | %s | %s | %d | %s [%s %s] | %s | %.3f | %s | %.1f | %s |" %
      (r["precision"], r["mesh"], r["primitives"], r["rays"], thr, f(r["mrays_median"]), f(r["mrays_min"]),
       f(r["mrays_max"]), f(1e3 * thr / float(r["mrays_median"])), float(r["hit_rate"]), f(r["build_s"]),
       int(r["bvh_bytes"]) / int(r["primitives"]), r["bvh_depth"]))
w("")
w("### How the cost grows")
w("")
w("ns per primary ray on one thread against log2(faces), for the generated meshes (same camera, same hit "
  "rate): a constant last column means the cost per ray grows logarithmically.")
w("")
w("| precision | kind | faces | log2(faces) | ns/ray | ns/ray / log2(faces) |")
w("|---|---|--:|--:|--:|--:|")
for r in render:
    if not r["mesh"].startswith("generated") or r["rays"] != "primary" or r["threads"] != "1":
        continue
    n = int(r["primitives"])
    ns = 1e3 / float(r["mrays_median"])
    w("| %s | %s | %d | %.1f | %s | %s |" % (r["precision"], "quads" if "quads" in r["mesh"] else "triangles", n,
                                            math.log2(n), f(ns), f(ns / math.log2(n))))
w("")

# ---- image error
w("## 4. Image error against time")
w("")
if image:
    ref = [r for r in image if r["rmse"] == "0"]
    w("A checker floor (one 2000 x 2000 quad, the 8 x 8 checker repeated 500 times) seen from 1.5 above it, "
      "to the horizon, and a distant earth-mapped sphere; %s x %s pixels, all cores. Each filter is compared "
      "with its own %s-spp render (what that filter converges to, i.e. the aliasing and noise left at a given "
      "spp); the RMSE between the two converged images is given below the table." %
      (image[0]["width"], image[0]["height"], ref[0]["spp"] if ref else "?"))
    w("")
    w("| filter | spp | RMSE | render s | ")
    w("|---|--:|--:|--:|")
    for r in image:
        if r["filter"] == "nearest-vs-bilinear":
            continue
        w("| %s | %s | %s | %s |" % (r["filter"], r["spp"], "(reference)" if r["rmse"] == "0" else f(r["rmse"], 4),
                                     f(r["seconds"])))
    w("")
    for r in image:
        if r["filter"] == "nearest-vs-bilinear":
            w("Converged nearest against converged bilinear (%s spp each): RMSE %s - the two filters converge to "
              "different images (nearest keeps the texels' hard edges where the texture is magnified)." %
              (r["spp"], f(r["rmse"], 4)))
    w("")
    w("![image RMSE against time](%s/image_rmse_vs_time.svg)" % chart_link)
    w("")

filter_section(w, filters_rows, chart_dir, chart_link)

# ---- peers
w("## 5. Peers, in the same run")
w("")
emb = [r for r in peers if r["peer"] == "embree"]
if emb:
    w("### Embree %s, rtcIntersect1 (single ray)" % versions.get("embree", "?"))
    w("")
    w("The same meshes (Embree gets the vertices as float; the generated meshes are float-exact) and the same "
      "primary rays; Embree's quads are two triangles (v0 v1 v3, v2 v3 v1), uvtrace's are bilinear patches. "
      "Leaks: edge-aimed rays (within an ulp of shared edges and vertices, crossing the closed surface there) "
      "that hit nothing, for uvtrace / Embree default / Embree with RTC_SCENE_FLAG_ROBUST. *disagree* = primary "
      "rays where one reports a hit and the other does not. uvtrace's closest-hit rays go through "
      "uvt_renderer_closest, which returns what rtcIntersect1 does (t, the primitive's coordinates, its number); "
      "the rows *primary with record* go through uvt_renderer_intersect, which makes the whole record as well.")
    w("")
    w("| precision | mesh | faces | threads | uvtrace Mrays/s | Embree Mrays/s | uvtrace / Embree | leaks uvtrace / Embree / robust | n leak rays | disagree | build s uvtrace / Embree |")
    w("|---|---|--:|--:|--:|--:|--:|---|--:|--:|---|")
    for r in emb:
        lk = "-" if r["uvt_leaks"] == "-1" else "%s / %s / %s" % (r["uvt_leaks"], r["peer_leaks"], r["peer_robust_leaks"])
        w("| %s | %s | %s | %s | %s [%s %s] | %s [%s %s] | **%.2f** | %s | %s | %s | %s / %s |" %
          (r["precision"], r["test"], r["primitives"], r["threads"], f(r["uvt_median"]), f(r["uvt_min"]),
           f(r["uvt_max"]), f(r["peer_median"]), f(r["peer_min"]), f(r["peer_max"]), float(r["ratio"]), lk,
           "-" if r["uvt_leaks"] == "-1" else ("%d" % (20000 if quick else 100000)), r["hit_disagreements"],
           f(r["uvt_build_s"]), f(r["peer_build_s"])))
    w("")
else:
    w("Embree: **missing** in this run.")
    w("")
oi = [r for r in peers if r["peer"] == "oiio"]
if oi:
    w("### OpenImageIO %s TextureSystem" % versions.get("openimageio", "?"))
    w("")
    w("The same 1024 x 1024 RGB float texture (written as a tiled float EXR for OIIO, kept in memory for uvtrace), "
      "the same uniformly random (u, v), bilinear, no MIP mapping, periodic wrap; OIIO is called with "
      "(s, t) = (u, 1 - v) and zero derivatives through a texture handle and per-thread info. Millions of "
      "lookups per second; max diff = largest channel difference from uvt_image_sample over all lookups.")
    w("")
    w("| precision | threads | uvtrace M/s | OIIO M/s | uvtrace / OIIO | max diff |")
    w("|---|--:|--:|--:|--:|--:|")
    for r in oi:
        w("| %s | %s | %s [%s %s] | %s [%s %s] | **%.2f** | %s |" %
          (r["precision"], r["threads"], f(r["uvt_median"]), f(r["uvt_min"]), f(r["uvt_max"]), f(r["peer_median"]),
           f(r["peer_min"]), f(r["peer_max"]), float(r["ratio"]), f(r["max_diff"])))
    w("")
else:
    w("OpenImageIO TextureSystem: **missing** in this run.")
    w("")

# ---- targets
w("## Targets (issue 5), as measured in this run")
w("")


def first(rows, **kw):
    for r in rows:
        if all(r.get(k) == v for k, v in kw.items()):
            return r
    return None


for prec in ("float", "double"):
    for pn, a, b, s in (("sphere", "textbook", "robust", "far 1e3-1e6"), ("triangle", "Moeller-Trumbore", "watertight", "edge-aimed"),
                        ("quad", "two triangles", "bilinear patch", "nearly planar"),
                        ("inverse bilin.", "textbook |k2|<1e-3", "stable (library)", "small/skew/far"),
                        ("sphere uv", "chapter acos", "atan2 (library)", "poles/seam")):
        ra = first(prim, precision=prec, primitive=pn, variant=a, inputs=s)
        rb = first(prim, precision=prec, primitive=pn, variant=b, inputs=s)
        if ra and rb:
            w("- %s, %s, %s inputs: %s error %s %s (wrong %s, leaks %s) against %s %s %s (wrong %s, leaks %s); "
              "%s costs %+.1f ns per call (%s against %s ns)." %
              (prec, pn, s, b, f(rb["err_max"]), rb["err_unit"], rb["wrong"], rb["leaks"], a, f(ra["err_max"]),
               ra["err_unit"], ra["wrong"], ra["leaks"], b, float(rb["ns_median"]) - float(ra["ns_median"]),
               f(rb["ns_median"]), f(ra["ns_median"])))
# The BVH targets of issue 15: triangles >= 1.0 of Embree in the float build
# and >= 0.8 in double (closest hit and occlusion), bilinear patches >= 0.7
# of Embree's quads, at most 64 / 112 bytes per face (float / double).
for r in emb:
    if r["threads"] == "1" and "with record" not in r["test"]:
        target = 0.7 if "quads" in r["test"] else (1.0 if r["precision"] == "float" else 0.8)
        w("- BVH vs Embree (rtcIntersect1 / rtcOccluded1), one thread, %s, %s: uvtrace / Embree = %.2f "
          "(target >= %.1f: %s)." % (r["precision"], r["test"], float(r["ratio"]), target,
                                     "met" if float(r["ratio"]) >= target else "NOT met"))
for r in render:
    if r["threads"] == "1" and r["rays"] == "primary" and "quad" not in r["mesh"]:
        bpf, limit = int(r["bvh_bytes"]) / int(r["primitives"]), 64 if r["precision"] == "float" else 112
        w("- BVH memory, %s, %s: %.1f bytes per face (target <= %d: %s)." %
          (r["precision"], r["mesh"], bpf, limit, "met" if bpf <= limit else "NOT met"))
for r in oi:
    w("- Bilinear lookups vs OIIO TextureSystem, %s, %s thread(s): ratio %.2f (target >= 10: %s); max diff %s." %
      (r["precision"], r["threads"], float(r["ratio"]), "met" if float(r["ratio"]) >= 10 else "NOT met",
       f(r["max_diff"])))
w("")
if emb:
    w("Where the gap to Embree comes from: both traverse a 4-wide BVH with SIMD box tests in float; Embree "
      "also intersects a leaf's triangles four or eight at a time (AVX2 here; the AVX2 peak above is about "
      "%s times the scalar one), with FMA and no exactness constraint. uvtrace tests four triangles at once "
      "with SSE2 (two __m128d in double) and the operations of its scalar watertight test (no FMA, the "
      "exact-zero fallback kept), picks the winner by the tie rule, checks a widened, conservative box "
      "interval. The closest-hit rows time uvt_renderer_closest, which returns what rtcIntersect1 does (t, the "
      "primitive's coordinates, its number); the rows *with record* time uvt_renderer_intersect, which also "
      "makes the point, the unit normal, uv and the shading normal. Embree's quads are two flat triangles; uvtrace solves the "
      "bilinear patch." % f(peak_by.get(("avx2fma", "float"), 0) / peak_by.get(("scalar", "float"), 1)))
    w("")
if oi:
    pf = [r for r in prim if r["precision"] == "float" and r["primitive"] == "sampling" and r["variant"] == "bilinear"
          and r["inputs"] == "random"]
    w("On OIIO: its TextureSystem looks texels up through a tile cache (per-thread tile pointers, a hash on a "
      "miss) and computes in float. Its API takes (s, t) as float, so in the double build the lookups it gets "
      "are the double (u, v) rounded to float: up to 3e-8 x 1024 texels of position, times the texture's "
      "gradient, which is the size of the double build's max diff. uvtrace forms its texel coordinates "
      "u W - 0.5 and v H - 0.5 in double in both builds (bench_prim's float bilinear error against binary128 "
      "on the same kind of inputs: %s float eps), so in the float build the rest is the (s, t) handed to "
      "OIIO, t = 1 - v formed in float (it loses the low bits of a small v), and OIIO's float arithmetic. "
      "A swapped V or a half-texel shift would instead give differences of the order of the texture's contrast (0.2 and more)." %
      (f(pf[0]["err_max"]) if pf else "?"))
    w("")


def section_filtered_lookups():
    """Issue 9: MIP pyramid build, filtered lookups, OpenImageIO's filtered modes (bench_mip)."""
    rows = read_csv("mip_double.csv")
    if not rows:
        return
    w("## Filtered texture lookups (MIP pyramid, trilinear, EWA), beside OpenImageIO")
    w("")
    w("tests/bench/bench_mip.cpp, double build, one thread, a 1024 x 1024 RGB float texture, repeat wrap. "
      "*random*: uniform (u, v), footprints of 0.5 to 64 texels, axis ratio 1 to 8, any angle; *floor*: a "
      "512 x 256 view of a floor to the horizon in scanline order (coherent; anisotropy up to 32); "
      "*isotropic*: round axis-aligned footprints of 1 to 64 texels. OIIO gets the same (s, t) = (u, 1 - v) "
      "and derivatives (dt = -dv) on a tiled MIP file made by its make_texture (box-filtered levels), "
      "anisotropic = %d. Millions of lookups per second (median [min max]); diff = channel difference from "
      "uvtrace's lookup of the same filter (OIIO aniso against uvtrace EWA)." % 16)
    w("")
    build = [r for r in rows if r["filter"] == "build"]
    if build:
        w("| pyramid build | Mtexel/s | ms per megatexel | memory / base |")
        w("|---|--:|--:|--:|")
        for r in build:
            w("| %s | %s [%s %s] | %s | %s |" % (r["set"], f(r["median"]), f(r["min"]), f(r["max"]),
                                                 f(1e3 / float(r["median"])), f(r["max_diff"], 5)))
        w("")
    look = [r for r in rows if r["filter"] not in ("build", "trilinear-same-pyramid")]
    w("| lookups | system | filter | M/s | cost / uvtrace bilinear | max diff | mean diff |")
    w("|---|---|---|--:|--:|--:|--:|")
    for r in look:
        base = first(rows, system="uvtrace", filter="bilinear", set=r["set"])
        cost = float(base["median"]) / float(r["median"]) if base and float(r["median"]) > 0 else 0
        w("| %s | %s | %s | %s [%s %s] | %.2f | %s | %s |" %
          (r["set"], r["system"], r["filter"], f(r["median"]), f(r["min"]), f(r["max"]), cost,
           "-" if float(r["max_diff"]) < 0 else f(r["max_diff"]), "-" if float(r["mean_diff"]) < 0 else f(r["mean_diff"])))
    w("")
    same = [r for r in rows if r["filter"] == "trilinear-same-pyramid"]
    for r in same:
        w("- %s: OIIO trilinear against uvtrace's trilinear lookup on OIIO's own pyramid: max %s, mean %s." %
          (r["set"], f(r["max_diff"]), f(r["mean_diff"])))
    w("")
    w("Where they differ: (1) the pyramid: uvtrace reduces with a tent (1/8 3/8 3/8 1/8), OIIO with a box, "
      "so uvtrace's coarser levels are smoother; on OIIO's own pyramid the difference shrinks (the line above). "
      "(2) The blend between two levels: uvtrace's weight is log2(L) - floor(log2(L)), OIIO's is linear in the "
      "width, L / 2^l - 1: at L = 3 texels 0.585 against 0.5 of the coarser level; at powers of two both read "
      "one level and agree to float rounding (1e-6). (3) OIIO's footprint size is the largest derivative "
      "component, uvtrace's the largest derivative length (a diagonal footprint: up to half a level apart). "
      "(4) Anisotropic: OIIO takes several bilinear probes along the major axis, uvtrace the Gaussian-weighted "
      "sum of every texel in the ellipse (Heckbert's EWA).")
    w("")
    for st in ("random", "floor", "isotropic"):
        ub = first(rows, system="uvtrace", filter="bilinear", set=st)
        ut = first(rows, system="uvtrace", filter="trilinear", set=st)
        ue = first(rows, system="uvtrace", filter="ewa", set=st)
        ot = first(rows, system="oiio", filter="trilinear", set=st)
        oa = first(rows, system="oiio", filter="aniso", set=st)
        if ub and ut and ue:
            w("- %s: trilinear costs %.2f bilinear lookups, EWA %.2f (target <= 3: %s / %s)." %
              (st, float(ub["median"]) / float(ut["median"]), float(ub["median"]) / float(ue["median"]),
               "met" if float(ub["median"]) / float(ut["median"]) <= 3 else "NOT met",
               "met" if float(ub["median"]) / float(ue["median"]) <= 3 else "NOT met"))
        if ut and ot and ue and oa:
            w("- %s: uvtrace / OIIO, trilinear %.2f, EWA / aniso %.2f (target >= 2: %s / %s)." %
              (st, float(ut["median"]) / float(ot["median"]), float(ue["median"]) / float(oa["median"]),
               "met" if float(ut["median"]) / float(ot["median"]) >= 2 else "NOT met",
               "met" if float(ue["median"]) / float(oa["median"]) >= 2 else "NOT met"))
    w("")


def md_table(name):
    """The first Markdown table of a bench program's output in DIR/name, as
    dicts keyed by the header row; [] when the file is missing."""
    try:
        with open(os.path.join(out_dir, name)) as fh:
            lines = [l.rstrip("\n") for l in fh]
    except OSError:
        return [], []
    rows, head = [], None
    for l in lines:
        if not l.startswith("|"):
            if head: break
            continue
        cells = [c.strip() for c in l.strip().strip("|").split("|")]
        if head is None:
            head = cells
        elif not set(cells[0]) <= set("-:"):
            rows.append(dict(zip(head, cells)))
    return lines, rows


def ratio_of(cell):
    """The last number of a cell such as "0.5353 / 0.4641 = 1.15" or
    "**1.83** (min/min 1.92)": the ratio, or None."""
    nums = re.findall(r"[0-9]+(?:\.[0-9]+)?", cell.replace("**", " ").split("(")[0])
    return float(nums[-1]) if nums else None


def section_build_threads():
    w("## BVH build and thread scaling (issue 15)")
    w("")
    w("Printed by `bench_build` (tests/bench/bench_build.cpp) and `bench_threads` (tests/bench/bench_threads.c) "
      "in this run and quoted here; their own comments define every column. Targets of issue 15: the BVH "
      "build in at most 2x Embree's time, and 2 threads at least 1.8x one thread.")
    w("")
    for real in ("double", "float"):
        for name, title in (("build_%s.md" % real, "BVH build, %s" % real),
                            ("threads_%s.md" % real, "Whole renders on 1 and 2 threads, %s" % real)):
            lines, _ = md_table(name)
            if not lines:
                continue
            w("### " + title)
            w("")
            w("\n".join(lines))
            w("")
    w("### Targets")
    w("")
    for real in ("double", "float"):
        _, rows = md_table("build_%s.md" % real)
        for r in rows:
            cpu = ratio_of(r.get("CPU s renderer / embree 1 thr", ""))
            if cpu is not None:
                w("- BVH build, %s, %s: CPU time of the renderer's build / Embree's, one thread = %.2f "
                  "(target <= 2: %s)." % (real, r.get("mesh", "?"), cpu, "met" if cpu <= 2 else "NOT met"))
        _, rows = md_table("threads_%s.md" % real)
        for r in rows:
            sp = ratio_of(r.get("speed-up", ""))
            if sp is not None:
                w("- Render, %s, %s: 2 threads / 1 thread = %.2f (target >= 1.8: %s)." %
                  (real, os.path.basename(r.get("scene", "?")), sp, "met" if sp >= 1.8 else "NOT met"))
    w("")


section_filtered_lookups()
section_build_threads()
with open(md_path, "w") as fh:
    fh.write("\n".join(md) + "\n")
print("report: wrote %s, %s/speed_vs_error.svg, %s/image_rmse_vs_time.svg" % (md_path, chart_dir, chart_dir))
