#!/usr/bin/env python3
"""`sera report` in a real browser (headless Chromium over the DevTools pipe).

For the report of a small tune: the page loads with no console error and no
network request; the drawn front points are pareto.csv's flying rows;
hovering a point shows its row; clicking the knee shows gains equal to
pareto.csv's knee row and draws its response plots. The same for a run whose
folder, config path and plant name hold markup, quotes and shell words (no
script of theirs runs, the text shows as written), and for a `sera analyze`
folder and hand-made analysis and validation folders. Screenshots are kept under --artifacts.

Exit status 0 passed, 1 failed, 77 skipped (no chromium: ctest's
SKIP_RETURN_CODE).
"""

import argparse
import csv
import json
import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

EVIL = "ev'il\" ; $(touch pwned) | <b>x</b> </script><script>alert(1)</script>"
FAILURES = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what, flush=True)
    if not condition:
        FAILURES.append(what)


def sera(binary, *args):
    r = subprocess.run([binary] + list(args), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        raise RuntimeError("sera %s: exit %d\n%s" % (" ".join(args), r.returncode, r.stdout))
    return r.stdout


def small_tune(binary, out, config_path, plant_name=None):
    with open(config_path, "w") as f:
        f.write("scenario:\n  duration_s: 4\ntuning:\n  population: 16\n  generations: 5\n")
        if plant_name is not None:
            f.write("  plants:\n    - {name: %s, payload_kg: 0.0}\n" % json.dumps(plant_name))
    sera(binary, "tune", "--config", config_path, "--quiet", "--threads", "1", "--out", out)


def read_front(folder):
    with open(os.path.join(folder, "pareto.csv"), newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def tiny_png(path, width=40, height=20):
    raw = b"".join(b"\0" + bytes([200, 80, 40]) * width for _ in range(height))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def center_of(page, selector):
    return page.evaluate("(function(){var e=document.querySelector(%s); if(!e) return null; e.scrollIntoView({block:'center'});"
                         "var r=e.getBoundingClientRect(); return [r.left+r.width/2, r.top+r.height/2];})()" % json.dumps(selector))


def tune_page(browser, binary, folder, artifacts, name):
    report = os.path.join(folder, "report.html")
    sera(binary, "report", folder, "--threads", "1")
    size = os.path.getsize(report)
    page = browser.open("file://" + report)
    ready = page.evaluate("document.body.getAttribute('data-ready')")
    timing = page.evaluate("(function(){var n=performance.getEntriesByType('navigation')[0]; return [n.domContentLoadedEventEnd, n.loadEventEnd];})()")
    print("     %s: %d bytes, DOMContentLoaded %.0f ms, load %.0f ms after navigation start" % (name, size, timing[0], timing[1]))
    check(ready == "true", name + ": the script ran to its end")
    header, rows = read_front(folder)
    status = header.index("status")
    flying = [k for k, r in enumerate(rows) if r[status] == "completed"]
    drawn = page.evaluate("Array.prototype.map.call(document.querySelectorAll('#front-plot circle.pt'), function(c){return Number(c.getAttribute('data-row'));})")
    check(sorted(drawn) == flying, "%s: %d front points drawn, pareto.csv has %d flying rows (of %d)" % (name, len(drawn), len(flying), len(rows)))
    check(len(page.evaluate("Array.prototype.slice.call(document.querySelectorAll('#rowtable tbody tr')).map(function(r){return 1;})")) == len(rows),
          name + ": the table lists every row")
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    knee = summary["knee"]["front_row"]
    gain_names = [c for c in header if c.startswith(("kp_", "ki_", "kd_"))]
    gains_shown = "(function(){var o={}; document.querySelectorAll('#gains td[data-gain]').forEach(function(td){o[td.getAttribute('data-gain')]=td.textContent;}); return o;})()"
    # The page opens on the knee; click another row first, so that the knee's gains below come from the click.
    other = next((k for k in flying if k != knee), None)
    if other is not None:
        xy = center_of(page, "#front-plot circle.pt[data-row='%d']" % other)
        page.click(xy[0], xy[1])
        shown = page.evaluate(gains_shown)
        check(shown == {g: rows[other][header.index(g)] for g in gain_names}, "%s: clicking row %d shows its gains" % (name, other))
    xy = center_of(page, "#front-plot circle.pt[data-row='%d']" % knee)
    page.hover(xy[0], xy[1])
    tip = page.evaluate("document.getElementById('tip').textContent")
    check(tip.startswith("row %d (" % knee) and "knee" in tip.split("\n")[0] and "hard goals" in tip and "lowest altitude" in tip,
          name + ": hovering the knee names its row, hard goals and feasibility: " + tip.replace("\n", " | "))
    page.click(xy[0], xy[1])
    shown = page.evaluate(gains_shown)
    expected = {g: rows[knee][header.index(g)] for g in gain_names}
    check(len(shown) == len(gain_names) and shown == expected,
          "%s: clicking the knee (row %d) shows its %d gains as pareto.csv holds them" % (name, knee, len(gain_names)))
    check(all(float(shown[g]) == float(expected[g]) for g in shown), name + ": the knee's gains equal pareto.csv's as numbers")
    title = page.evaluate("document.getElementById('detail-title').textContent")
    check(title.startswith("row %d" % knee) and "knee" in title, name + ": the detail names the knee: " + title)
    plots = page.evaluate("document.querySelectorAll('#responses svg').length")
    check(plots >= 4, name + ": %d response plots drawn (position error, z, joints, rotor forces)" % plots)
    page.screenshot(os.path.join(artifacts, name + ".png"))
    page.collect()
    check(not page.errors, name + ": no console error %s" % page.errors)
    check(not page.requests, name + ": no network request %s" % page.requests)
    check(not page.dialogs, name + ": no dialog %s" % page.dialogs)
    return page


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sera", required=True)
    ap.add_argument("--artifacts", required=True)
    args = ap.parse_args()
    if cdp.find_chromium() is None:
        print("SKIPPED: no chromium on PATH; install Debian's (make deps, or apt-get install --no-install-recommends chromium) "
              "to run the browser tests of sera report")
        return 77
    artifacts = os.path.abspath(args.artifacts)
    work = os.path.join(artifacts, "work")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    tune = os.path.join(work, "tune")
    small_tune(args.sera, tune, os.path.join(work, "short.yaml"))
    # A run whose folder, config path and plant name hold markup, quotes and shell words.
    evil_dir = os.path.join(work, "dir " + EVIL)
    os.makedirs(evil_dir)
    evil_tune = os.path.join(evil_dir, "run " + EVIL)
    small_tune(args.sera, evil_tune, os.path.join(evil_dir, "c " + EVIL.replace("/", "_") + ".yaml"), plant_name=EVIL + "\nline 2")

    # Hand-made analysis and validation folders, as sera analyze and validate will write them.
    analysis = os.path.join(work, "analysis")
    os.makedirs(analysis)
    loops = [{"name": "x", "gain_margin_db": 12.5, "phase_margin_deg": 48.0, "delay_margin_s": 0.061, "disk_margin": 0.71, "crossover_rad_s": 4.2},
             {"name": "eta1 " + EVIL, "gain_margin_db": None, "phase_margin_deg": 61.0, "delay_margin_s": 0.2, "disk_margin": 0.8, "crossover_rad_s": 2.0}]
    with open(os.path.join(analysis, "analysis.json"), "w") as f:
        json.dump({"command": "analyze", "closed_loop_stable": True, "spectral_radius": 0.987,
                   "modes": [{"magnitude": 0.987, "frequency_rad_s": 1.2, "damping": 0.3}], "loops": loops}, f)
    tiny_png(os.path.join(analysis, "analysis.png"))
    validation = os.path.join(work, "validation")
    os.makedirs(validation)
    with open(os.path.join(validation, "validation.csv"), "w") as f:
        f.write("row,scenario,tracking,smoothness,meets_hard_goals,within_rotor_limits\n"
                "0,nominal,2.1,0.03,true,true\n0,\"gust " + EVIL.replace('"', '""') + "\",2.9,0.05,false,true\n3,nominal,1.9,0.2,true,false\n")

    with cdp.Browser() as browser:
        tune_page(browser, args.sera, tune, artifacts, "tune")
        page = tune_page(browser, args.sera, evil_tune, artifacts, "escaping")
        shown_dir = page.evaluate("document.querySelector('table.meta td').textContent")
        check(shown_dir == evil_tune, "escaping: the page shows the run folder's path as written: " + shown_dir)
        check(page.evaluate("document.querySelectorAll('script').length") == 2, "escaping: the page holds its two scripts and no other")
        check(page.evaluate("document.querySelectorAll('b').length") == 0, "escaping: no markup from the names became elements")
        plant = page.evaluate("document.querySelector('#detail h4:last-of-type') ? Array.prototype.map.call(document.querySelectorAll('#detail h4'), function(e){return e.textContent;}).join('|') : ''")
        check(EVIL in plant, "escaping: the plant's name shows as written in the responses' heading")
        check(not os.path.exists(os.path.join(os.getcwd(), "pwned")), "escaping: no shell word ran")

        sera(args.sera, "report", analysis)
        page = browser.open("file://" + os.path.join(analysis, "report.html"))
        n = page.evaluate("document.querySelectorAll('#looptable tbody tr').length")
        check(n == len(loops), "analysis: the loops table has %d rows" % n)
        check(page.evaluate("document.querySelectorAll('figure img').length") == 1, "analysis: analysis.png inline")
        page.screenshot(os.path.join(artifacts, "analysis.png"))
        page.collect()
        check(not page.errors and not page.requests and not page.dialogs, "analysis: no error, request or dialog %s %s" % (page.errors, page.requests))

        # A real sera analyze folder (the knee of the small tune).
        real = os.path.join(work, "analyze")
        sera(args.sera, "analyze", "--run", tune, "--row", "knee", "--out", real)
        with open(os.path.join(real, "analysis.json")) as f:
            real_loops = json.load(f).get("loops", [])
        sera(args.sera, "report", real)
        page = browser.open("file://" + os.path.join(real, "report.html"))
        n = page.evaluate("document.querySelectorAll('#looptable tbody tr').length")
        check(n == len(real_loops) and n > 0, "sera analyze's folder: the loops table has analysis.json's %d loops" % n)
        page.screenshot(os.path.join(artifacts, "analyze.png"))
        page.collect()
        check(not page.errors and not page.requests and not page.dialogs, "sera analyze's folder: no error, request or dialog %s %s" % (page.errors, page.requests))

        sera(args.sera, "report", validation)
        page = browser.open("file://" + os.path.join(validation, "report.html"))
        n = page.evaluate("document.querySelectorAll('#validationtable tbody tr').length")
        check(n == 3, "validation: the table has the csv's 3 rows")
        page.screenshot(os.path.join(artifacts, "validation.png"))
        page.collect()
        check(not page.errors and not page.requests and not page.dialogs, "validation: no error, request or dialog %s %s" % (page.errors, page.requests))

    print("screenshots in " + artifacts)
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
