#!/usr/bin/env python3
"""Issue 17 part 3: peak force against approach speed on the seed-000 scenario, where the 0.06 m cover
bottoms out. Runs hs-tool's own sweep (hybrid 0.045 s release and rigid, link 3 at 0.5 m), puts the
closed form of tests/cli/expected/closed_form_seed000.py beside it (rigid: the damped oscillator with
the bottoming kink; hybrid: only where the cover does not bottom out; "soft law": the closed form
without the kink, i.e. what hs-tool reported before issue 17), and writes a Markdown table (stdout)
and docs/bottoming-sweep.svg.

Run from the source tree:  python3 scripts/bottoming_sweep.py build/apps/hs-tool/hs-tool
"""
import csv, io, os, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
sys.path.insert(0, os.path.join(root, "tests", "cli", "expected"))
import closed_form_seed000 as cf  # noqa: E402

speeds = [round(0.1 * i, 1) for i in range(1, 16)]


def closed(strategy, v, kb):
    cf.v, cf.kb = v, kb
    cf._t1.clear()
    Fm, _, Sm, _, _ = cf.peaks(strategy, 0.5)
    return Fm, Sm


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "apps", "hs-tool", "hs-tool")
    out = subprocess.run([exe, "impact", "--config", os.path.join(root, "configs", "scenarios", "seed000-link3-hybrid.json"),
                          "--format", "csv", "--sweep", "impact.human.speed=0.1:1.5:0.1", "--sweep", "impact.strategy=hybrid,rigid"],
                         capture_output=True, text=True)
    if out.returncode not in (0, 4):
        sys.exit(out.stderr)
    rows = list(csv.DictReader(io.StringIO(out.stdout)))
    got = {(round(float(r["impact.human.speed"]), 1), r["impact.strategy"]): r for r in rows}
    table = []
    print("| v (m/s) | hybrid: peak F hs-tool (N) | hybrid closed form (N) | hybrid soft law, before (N) | hybrid max compression (mm) |"
          " rigid: peak F hs-tool (N) | rigid closed form (N) | rigid soft law, before (N) | rigid max compression (mm) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for v in speeds:
        h, r = got[(v, "hybrid")], got[(v, "rigid")]
        Fh_soft, Sh_soft = closed("hybrid", v, 0.0)
        Fr, _ = closed("rigid", v, 150000.0)
        Fr_soft, _ = closed("rigid", v, 0.0)
        hb = h["bottomed_out"] == "true"
        Fh_cf = "n/a (bottoms out)" if Sh_soft >= 0.06 else "%.3f" % Fh_soft
        table.append((v, float(h["peak_force_N"]), Fh_soft, float(r["peak_force_N"]), Fr, Fr_soft))
        print("| %.1f | %.3f%s | %s | %.3f | %.2f | %.3f%s | %.3f | %.3f | %.2f |" % (
            v, float(h["peak_force_N"]), " (bottomed out)" if hb else "", Fh_cf, Fh_soft, 1000 * float(h["max_compression_m"]),
            float(r["peak_force_N"]), " (bottomed out)" if r["bottomed_out"] == "true" else "", Fr, Fr_soft,
            1000 * float(r["max_compression_m"])))
    with open(os.path.join(root, "docs", "bottoming-sweep.svg"), "w") as f:
        f.write(svg(table))


def svg(table):
    W, H, L, B, R, T = 640, 420, 70, 50, 20, 40
    xmax, ymax = 1.5, max(max(t[1], t[3]) for t in table) * 1.05
    X = lambda v: L + (W - L - R) * v / xmax
    Y = lambda f: H - B - (H - B - T) * f / ymax
    s = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="12">' % (W, H),
         '<rect width="100%" height="100%" fill="white"/>',
         '<text x="%d" y="20" font-size="14">seed 000, link 3 at 0.5 m, 0.06 m cover: peak force vs approach speed</text>' % L,
         '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, H - B, W - R, H - B),
         '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>' % (L, H - B, L, T)]
    for i in range(0, 16, 3):
        v = 0.1 * i
        s.append('<text x="%.1f" y="%d" text-anchor="middle">%.1f</text>' % (X(v), H - B + 16, v))
    step = 500 if ymax > 2000 else 200
    f = 0
    while f <= ymax:
        s.append('<text x="%d" y="%.1f" text-anchor="end">%d</text>' % (L - 6, Y(f) + 4, f))
        s.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>' % (L, Y(f), W - R, Y(f)))
        f += step
    s.append('<text x="%d" y="%d" text-anchor="middle">approach speed (m/s)</text>' % ((L + W - R) // 2, H - 12))
    s.append('<text x="16" y="%d" transform="rotate(-90 16 %d)" text-anchor="middle">peak force (N)</text>' % ((T + H - B) // 2,
                                                                                                         (T + H - B) // 2))
    series = [(1, "#1f77b4", "", "hybrid (0.045 s release), hs-tool"), (3, "#d62728", "", "rigid, hs-tool"),
              (2, "#1f77b4", "5,4", "hybrid, soft law (before issue 17)"), (5, "#d62728", "5,4", "rigid, soft law (before)")]
    for k, (col, color, dash, name) in enumerate(series):
        pts = " ".join("%.1f,%.1f" % (X(t[0]), Y(t[col])) for t in table)
        s.append('<polyline fill="none" stroke="%s" stroke-width="2" stroke-dasharray="%s" points="%s"/>' % (color, dash or "none", pts))
        s.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="2" stroke-dasharray="%s"/>' % (
            L + 10, T + 10 + 16 * k, L + 40, T + 10 + 16 * k, color, dash or "none"))
        s.append('<text x="%d" y="%d">%s</text>' % (L + 46, T + 14 + 16 * k, name))
    for t in table:  # the rigid closed form with the kink, as markers
        s.append('<circle cx="%.1f" cy="%.1f" r="3" fill="none" stroke="black"/>' % (X(t[0]), Y(t[4])))
    s.append('<circle cx="%d" cy="%d" r="3" fill="none" stroke="black"/><text x="%d" y="%d">rigid, closed form with the kink</text>' % (
        L + 25, T + 10 + 16 * 4, L + 46, T + 14 + 16 * 4))
    s.append('</svg>\n')
    return "\n".join(s)


if __name__ == "__main__":
    main()
