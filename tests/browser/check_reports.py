"""Opens report pages in headless Chromium (the distribution's package,
driven by Playwright) with the network disabled and checks each one: no
request leaves the page's own file, no console error, the answer, every
table with the row counts of its Parquet file, every plot drawn with
points, the 3-D canvas not blank, the workspace solid drawn, every
embedded picture decoded, a click on a table header that reorders the
rows, and a click on a row that shows its design. The answer is checked
against the study's tables read here (the largest volume, the best
feasible objective and the front's size, the worst tracking errors, the
most reliable FK combination, the paper comparisons that agree). Saves a screenshot of each page
(its top, as loaded) and of its 3-D view (after the row click).

usage: check_reports.py STEWART_BIN SCREENSHOT_DIR RESULTS_DIR...
(each RESULTS_DIR's page is written afresh with `stewart report` into
SCREENSHOT_DIR, so a results directory from before the page existed is
tested too). The first page with a 3-D view of several designs, a plot
and a picture is also doctored
in each of the ways `SABOTAGE` lists (a request, a console error, a blank
3-D canvas, a wrong answer, a short table page, a plot without points, a
header click that does not sort, a row click that does nothing, a hidden
workspace solid) and each copy must be refused.
"""

import json
import math
import os
import re
import subprocess
import sys
import time

import pyarrow.parquet as pq
from playwright.sync_api import sync_playwright

MAX_EMBEDDED_ROWS = 2000
PAGE_ROWS = 25
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


def expected_rows(total):
    stride = max(1, math.ceil(total / MAX_EMBEDDED_ROWS))
    return math.ceil(total / stride) if total else 0


def canvas_pixels(page):
    """The 3-D canvas's pixels as (distinct colours among every 7th pixel,
    a digest of them all); None without a canvas."""
    return page.evaluate("""() => {
        const c = document.getElementById('view3d-canvas');
        if (!c) return null;
        const d = document.createElement('canvas');
        d.width = c.width; d.height = c.height;
        const x = d.getContext('2d');
        x.drawImage(c, 0, 0);
        const px = x.getImageData(0, 0, d.width, d.height).data;
        const seen = new Set();
        for (let i = 0; i < px.length; i += 4 * 7) seen.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
        let h = 0;
        for (let i = 0; i < px.length; i++) h = (h * 31 + px[i]) | 0;
        return [seen.size, h];
    }""")


def numbers(text):
    """Every number written in `text` (12, -3.5, 4.285e-14)."""
    return [float(m) for m in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", text)]


def near(x, values, rel):
    return any(abs(v - x) <= rel * max(abs(x), 1e-300) for v in values)


def answer_problems(kind, headline, results_dir):
    """The answer in the header against the study's own tables, read here
    with pyarrow (not through the page's data)."""
    table = lambda n: pq.read_table(os.path.join(results_dir, f"{n}.parquet")).to_pydict()
    nums = numbers(headline)
    fail = []
    if kind == "workspace":
        t = table("designs")
        vols = [v for v, st in zip(t["volume"], t.get("status", ["ok"] * len(t["volume"])))
                if st == "ok" and v is not None]
        if not vols:
            if not headline.startswith("No design"):
                fail.append(f"the answer {headline!r} does not say that no design could be built")
        elif not near(max(vols), nums, 1e-5):
            fail.append(f"the answer {headline!r} does not give the largest volume {max(vols)}")
    elif kind == "optimize":
        e = table("evaluations")
        feasible = [i for i, f in enumerate(e["feasible"]) if f]
        if f"{len(feasible)} of {len(e['feasible'])} evaluations feasible" not in headline:
            fail.append(f"the answer {headline!r} does not count {len(feasible)} of {len(e['feasible'])} feasible")
        front = table("pareto")
        m = re.search(r"evaluation (\d+)", headline)
        if m is None or int(m.group(1)) not in front["eval_id"]:
            fail.append(f"the answer {headline!r} does not name an evaluation of the front")
        if "Pareto front of" in headline:
            if f"Pareto front of {len(front['eval_id'])} designs" not in headline:
                fail.append(f"the answer {headline!r} does not count the front's {len(front['eval_id'])} designs")
        elif feasible:
            name = re.search(r"with (\w+) = ", headline).group(1)
            # Minimised or maximised, as the study file says.
            study = json.load(open(os.path.join(results_dir, "run.json")))["study_yaml"]
            pick = max if re.search(r"maximi[sz]e:\s*\[?\s*" + name + r"\b", study) else min
            best = pick(e[name][i] for i in feasible)
            if not near(best, nums, 1e-5):
                fail.append(f"the answer {headline!r} does not give the best feasible {name} {best}")
    elif kind == "track":
        t = table("track_summary")
        pos = max(max(v for v in t[c] if v is not None) for c in ("max_err_x", "max_err_y", "max_err_z"))
        ang = max(max(v for v in t[c] if v is not None)
                  for c in ("max_err_roll_deg", "max_err_pitch_deg", "max_err_yaw_deg"))
        switches = sum(t["branch_switches"])
        if not (near(pos, nums, 1e-3) and near(ang, nums, 1e-3)):
            fail.append(f"the answer {headline!r} does not give the worst errors {pos}, {ang}")
        if (switches == 0) != ("No branch switch" in headline):
            fail.append(f"the answer {headline!r} does not say the {switches} branch switches")
    elif kind == "fk_static":
        t = table("fk_static_summary")
        m = re.search(r"Most reliable: (\w+) \+ (\w+) \+ (\w+):", headline)
        rows = [i for i in range(len(t["method"]))
                if m and (t["formulation"][i], t["method"][i], t["start"][i]) == m.groups()]
        if not rows:
            fail.append(f"the answer {headline!r} names no combination of the summary")
        elif t["success_rate"][rows[0]] != max(t["success_rate"]) or not near(t["median_us"][rows[0]], nums, 1e-3):
            fail.append(f"the answer {headline!r} is not the combination with the highest success rate")
    elif kind == "reproduce":
        t = table("paper_vs_ours")
        agree = sum(1 for v in t["verdict"] if v and v.startswith("agrees"))
        if f"{len(t['verdict'])} comparisons, {agree} of them agree" not in headline:
            fail.append(f"the answer {headline!r} does not count {len(t['verdict'])} comparisons, {agree} agreeing")
    else:
        fail.append(f"no answer check for the kind {kind!r}")
    return fail


def check(page, html_path, results_dir, shots):
    name = os.path.basename(os.path.normpath(results_dir))
    errors, requests = [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    url = "file://" + os.path.abspath(html_path)

    def route(r):
        if r.request.url == url:
            r.continue_()
        else:
            requests.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']", timeout=30000)
    fail = []
    page.screenshot(path=os.path.join(shots, f"{name}.png"))
    data = page.evaluate("JSON.parse(document.getElementById('report-data').textContent)")
    headline = page.inner_text("#headline").strip()
    fail.extend(answer_problems(data["kind"], headline, results_dir))
    # Tables: row counts against the Parquet files.
    for t in data["tables"]:
        path = os.path.join(results_dir, t["file"])
        total = pq.read_metadata(path).num_rows
        el = page.query_selector(f"#table-{t['id']}")
        if el is None:
            fail.append(f"table {t['id']} missing")
            continue
        got_total = int(el.get_attribute("data-rows-total"))
        got = int(el.get_attribute("data-rows"))
        shown = len(el.query_selector_all("tbody tr"))
        if got_total != total or got != expected_rows(total) or shown != min(PAGE_ROWS, got):
            fail.append(f"table {t['id']}: {got_total}/{got}/{shown} rows, expected {total}/{expected_rows(total)}/{min(PAGE_ROWS, got)}")
    # Plots: one uPlot canvas each, with points.
    for p in data["plots"]:
        box = page.query_selector(f"#plotbox-{p['id']}")
        if box is None or box.query_selector("canvas") is None:
            fail.append(f"plot {p['id']} not drawn")
        else:
            # The values uPlot itself holds, not the page's count of them.
            plotted = page.eval_on_selector(
                f"#plotbox-{p['id']}",
                "b => b.uplot.data.slice(1).reduce((n, ys) => n + ys.filter((y) => y !== null && Number.isFinite(y)).length, 0)")
            if plotted == 0 or int(box.get_attribute("data-points")) == 0:
                fail.append(f"plot {p['id']} has no points")
    # The 3-D canvas: rendered and not blank.
    if data.get("view"):
        pixels = canvas_pixels(page)
        colours = pixels[0] if pixels else -1
        if colours < 8:
            fail.append(f"the 3-D canvas is blank ({colours} colours)")
    # A header click reorders the rows of the first table with two distinct values in a column.
    # (A table of text alone, such as reproduce's, is sorted by a text column
    # of distinct values: descending is then ascending reversed.)
    sorted_ok = False
    for t in data["tables"]:
        texts = [j for j, c in enumerate(t["columns"])
                 if all(isinstance(v, str) for v in c["values"]) and len(set(c["values"])) == len(c["values"]) > 1]
        if not any(isinstance(v, (int, float)) and not isinstance(v, bool) for c in t["columns"] for v in c["values"]) and texts:
            j = texts[0]
            sel = f"#table-{t['id']}"
            col = lambda: page.eval_on_selector_all(f"{sel} tbody tr", f"rs => rs.map(r => r.children[{j}].textContent)")
            before = col()
            page.click(f"{sel} thead th:nth-child({j + 1})")
            asc = col()
            page.click(f"{sel} thead th:nth-child({j + 1})")
            desc = col()
            if asc == desc or desc != list(reversed(asc)) or len(asc) < len(before):
                fail.append(f"sorting {t['id']} by text gave {asc[:3]} / {desc[:3]}")
            else:
                sorted_ok = True
            break
        for j, c in enumerate(t["columns"]):
            vals = [v for v in c["values"] if isinstance(v, (int, float)) and not isinstance(v, bool)]
            if len(set(vals)) < 2:
                continue
            sel = f"#table-{t['id']}"
            col = lambda: page.eval_on_selector_all(f"{sel} tbody tr", f"rs => rs.map(r => r.children[{j}].textContent)")
            before = col()
            page.click(f"{sel} thead th:nth-child({j + 1})")
            asc = col()
            page.click(f"{sel} thead th:nth-child({j + 1})")
            desc = col()
            nums = lambda xs: [float(x) for x in xs if x not in ("", "NaN")]
            if asc == before and desc == before:
                fail.append(f"sorting {t['id']}.{c['name']} changed nothing")
            elif nums(asc) != sorted(nums(asc)) or nums(desc) != sorted(nums(desc), reverse=True):
                fail.append(f"sorting {t['id']}.{c['name']} gave {asc[:5]} / {desc[:5]}")
            else:
                sorted_ok = True
            break
        if sorted_ok or any("sorting" in f for f in fail):
            break
    sortable = any(len({json.dumps(v) for v in c["values"]}) > 1 for t in data["tables"] for c in t["columns"])
    if sortable and not sorted_ok and not any("sorting" in f for f in fail):
        fail.append("no table column to sort")
    # A row click shows its design in the 3-D view.
    if data.get("view") and len(data["view"]["designs"]) > 1:
        keys = {d["key"] for d in data["view"]["designs"]}
        row = None
        for r in page.query_selector_all("tr[data-key]"):
            if r.get_attribute("data-key") in keys and r.get_attribute("data-key") != page.eval_on_selector("#design-select", "s => s.value"):
                row = r
                break
        if row is None:
            fail.append("no table row names another design of the 3-D view")
        else:
            key = row.get_attribute("data-key")
            row.click()
            if page.eval_on_selector("#design-select", "s => s.value") != key:
                fail.append(f"clicking the row of {key} did not show its design")
            # Back to the chosen design (the one with the workspace solid).
            page.select_option("#design-select", data["view"]["selected"])
    # The workspace solid: drawn (the canvas changes when it is hidden).
    solid = (data.get("view") or {}).get("solid")
    if data.get("view") and data["view"]["designs"] and not solid \
            and not any("no workspace solid" in n for n in data["notes"]):
        fail.append("the 3-D view has no workspace solid and the page does not say why")
    if solid:
        want = len(solid["triangles"]) // 3
        got = int(page.get_attribute("#view3d-canvas", "data-solid-triangles") or 0)
        with_solid = canvas_pixels(page)[1]
        page.click("#solid-toggle")
        without = canvas_pixels(page)[1]
        page.click("#solid-toggle")
        if want == 0 or got != want:
            fail.append(f"the workspace solid has {got} triangles drawn of {want}")
        elif with_solid == without:
            fail.append("the workspace solid changes nothing on the 3-D canvas")
    # Embedded pictures: decoded.
    for k, pic in enumerate(data.get("pictures", [])):
        ok = page.eval_on_selector(f"#picture-{k}", "i => i.complete && i.naturalWidth > 0") \
            if page.query_selector(f"#picture-{k}") else False
        if not ok:
            fail.append(f"picture {pic['file']} not shown")
    if data.get("view"):
        page.locator("#view").screenshot(path=os.path.join(shots, f"{name}-3d.png"))
    if errors:
        fail.append(f"console errors: {errors[:3]}")
    if requests:
        fail.append(f"network requests: {requests[:3]}")
    return fail


# Doctored copies of a page, each of which the checks must refuse: they
# prove that the test fails on a request, a console error and a blank canvas.
# (The page's Content-Security-Policy would block the request and log a
# console error; the first copy drops it, so the request itself is caught.)
SABOTAGE = {
    "a request": ([("http-equiv=\"Content-Security-Policy\"", "name=\"x-dropped\""),
                   ("</body>", '<img src="http://127.0.0.1:9/x.png"></body>')], "network requests"),
    "a console error": ([("</body>", "<script>console.error('doctored')</script></body>")], "console errors"),
    "a blank 3-D canvas": ([("const draw = () => renderer.render(scene, camera);", "const draw = () => {};")],
                           "3-D canvas is blank"),
    "a wrong answer": (lambda html: re.sub(
        r'(id="headline">)([^<]*)',
        lambda m: m.group(1) + re.sub(r"\d", lambda d: str((int(d.group()) + 1) % 10), m.group(2)),
        html, count=1), "the answer"),
    "a table page one row short": ([("const PAGE_ROWS = 25;", "const PAGE_ROWS = 24;")], "rows, expected"),
    "a plot without points": ([("const u = new uPlot(opts, [xs].concat(cols), box);",
                                "const u = new uPlot(opts, [xs].concat(cols.map((c) => c.map(() => null))), box);")],
                              "has no points"),
    "a header click that does not sort": ([("        rows.sort((a, b) => {", "        [].sort((a, b) => {")], "sorting"),
    "a row click that does not show the design": ([("tr.addEventListener(\"click\", () => select(key));", "")],
                                                   "did not show its design"),
    "a hidden workspace solid": ([("if (solidBox.checked) group.add(m);", "")], "workspace solid"),
    "a picture that does not decode": ([("src: p.data_uri,", "src: \"data:image/png;base64,AAAA\",")], "not shown"),
}


def qualifies(html):
    """Whether a page has everything the doctored copies break: a 3-D view
    of several designs with its solid, a plot, a picture and a table longer
    than a page."""
    text = open(html, encoding="utf-8").read()
    m = re.search(r'<script type="application/json" id="report-data">(.*?)</script>', text, re.S)
    data = json.loads(m.group(1))
    view = data.get("view") or {}
    long_table = any(t["columns"] and len(t["columns"][0]["values"]) > PAGE_ROWS for t in data["tables"])
    return len(view.get("designs", [])) > 1 and view.get("solid") and data["plots"] and data["pictures"] and long_table


def self_test(browser, html, results_dir, shots):
    """The checks refuse each doctored copy of `html`; returns what they missed."""
    missed = []
    text = open(html, encoding="utf-8").read()
    for what, (edits, expect) in SABOTAGE.items():
        doctored = text
        if callable(edits):
            doctored = edits(doctored)
            assert doctored != text, f"{what}: nothing to doctor"
        else:
            for old, new in edits:
                assert old in doctored, f"the page has no {old!r} to doctor"
                doctored = doctored.replace(old, new, 1)
        bad = os.path.join(shots, "doctored.html")
        with open(bad, "w", encoding="utf-8") as f:
            f.write(doctored)
        ctx = browser.new_context(viewport={"width": 1280, "height": 1000}, offline=True)
        try:
            fail = check(ctx.new_page(), bad, results_dir, os.path.join(shots, "doctored"))
        finally:
            ctx.close()
        if not any(expect in f for f in fail):
            missed.append(f"a page with {what} passed ({fail})")
    os.remove(os.path.join(shots, "doctored.html"))
    return missed


def main():
    stewart, shots, dirs = sys.argv[1], sys.argv[2], sys.argv[3:]
    os.makedirs(shots, exist_ok=True)
    t0 = time.time()
    failed = passed = 0
    tested = False
    with sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
        )
        for d in dirs:
            name = os.path.basename(os.path.normpath(d))
            html = os.path.join(shots, f"{name}.html")
            subprocess.run([stewart, "report", d, "--out", html], check=True, stdout=subprocess.DEVNULL)
            ctx = browser.new_context(viewport={"width": 1280, "height": 1000}, offline=True)
            page = ctx.new_page()
            try:
                fail = check(page, html, d, shots)
            except Exception as e:  # a timeout or a missing element
                fail = [f"{type(e).__name__}: {e}"]
            ctx.close()
            if fail:
                failed += 1
                print(f"FAIL {name}: " + "; ".join(fail))
            else:
                passed += 1
                print(f"ok   {name} ({os.path.getsize(html) / 1000:.0f} kB)")
            if not tested and qualifies(html):
                tested = True
                os.makedirs(os.path.join(shots, "doctored"), exist_ok=True)
                missed = self_test(browser, html, d, shots)
                for m in missed:
                    print(f"FAIL self-test: {m}")
                failed += len(missed)
                passed += len(SABOTAGE) - len(missed)
                if not missed:
                    print(f"ok   the checks refuse a page with {', '.join(SABOTAGE)}")
        browser.close()
    if not tested:
        print("FAIL self-test: no page has a 3-D view of several designs, a plot and pictures to doctor")
        failed += 1
    print(f"browser: {passed} passed, {failed} failed")
    print(f"({time.time() - t0:.1f} s; screenshots in {shots})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
