"""Opens report pages in headless Chromium (the distribution's package,
driven by Playwright) with the network disabled and checks each one: no
request leaves the page's own file, no console error, the answer, every
table with the row counts of its Parquet file, every plot drawn, the 3-D
canvas not blank, a click on a table header that reorders the rows, and a
click on a row that shows its design. Saves a screenshot of each page
(its top, as loaded) and of its 3-D view (after the row click).

usage: check_reports.py STEWART_BIN SCREENSHOT_DIR RESULTS_DIR...
(each RESULTS_DIR's page is written afresh with `stewart report` into
SCREENSHOT_DIR, so a results directory from before the page existed is
tested too). The first page (a study with a 3-D view) is also doctored
three ways (a request, a console error, a blank 3-D canvas) and each copy
must be refused.
"""

import math
import os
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
    if len(headline) < 20:
        fail.append(f"no answer in the header: {headline!r}")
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
        elif int(box.get_attribute("data-points")) == 0:
            fail.append(f"plot {p['id']} has no points")
    # The 3-D canvas: rendered and not blank.
    if data.get("view"):
        colours = page.evaluate("""() => {
            const c = document.getElementById('view3d-canvas');
            if (!c) return -1;
            const d = document.createElement('canvas');
            d.width = c.width; d.height = c.height;
            const x = d.getContext('2d');
            x.drawImage(c, 0, 0);
            const px = x.getImageData(0, 0, d.width, d.height).data;
            const seen = new Set();
            for (let i = 0; i < px.length; i += 4 * 7) seen.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
            return seen.size;
        }""")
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
        if sorted_ok or fail:
            break
    if not sorted_ok and not any("sorting" in f for f in fail):
        fail.append("no table column to sort")
    # A row click shows its design in the 3-D view.
    if data.get("view") and len(data["view"]["designs"]) > 1:
        keys = {d["key"] for d in data["view"]["designs"]}
        row = None
        for r in page.query_selector_all("tr[data-key]"):
            if r.get_attribute("data-key") in keys and r.get_attribute("data-key") != page.eval_on_selector("#design-select", "s => s.value"):
                row = r
                break
        if row is not None:
            key = row.get_attribute("data-key")
            row.click()
            if page.eval_on_selector("#design-select", "s => s.value") != key:
                fail.append(f"clicking the row of {key} did not show its design")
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
}


def self_test(browser, html, results_dir, shots):
    """The checks refuse each doctored copy of `html`; returns what they missed."""
    missed = []
    text = open(html, encoding="utf-8").read()
    for what, (edits, expect) in SABOTAGE.items():
        doctored = text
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
            if d == dirs[0]:
                os.makedirs(os.path.join(shots, "doctored"), exist_ok=True)
                missed = self_test(browser, html, d, shots)
                for m in missed:
                    print(f"FAIL self-test: {m}")
                failed += len(missed)
                passed += len(SABOTAGE) - len(missed)
                if not missed:
                    print(f"ok   the checks refuse a page with {', '.join(SABOTAGE)}")
        browser.close()
    print(f"browser: {passed} passed, {failed} failed")
    print(f"({time.time() - t0:.1f} s; screenshots in {shots})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
