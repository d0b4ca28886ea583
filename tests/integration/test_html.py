"""The HTML report in a real browser: four simulated tests (0, 2, 5, 10 %
fines, the paper's Fig. 3) overlaid in one report, rendered by headless
Chromium over its DevTools pipe.  Checks: a screenshot; no console errors;
the plots' SVG elements with the expected number of points; no request
leaves the page.  Static checks of the file run first, without a browser.
Skipped (exit 77, with a message) where Debian's chromium is absent."""
import base64
import json
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from common import check, finish, fracrig, load_json, read, tmpdir, write  # noqa: E402

work = tmpdir()
dbp = os.path.join(work, "h.db")
ids = []
for frac in ("0 %", "2 %", "5 %", "10 %"):
    text = read("etc/recipes/fines-10pct-3-27.ini").replace("fraction = 10 %", "fraction = " + frac)
    text = re.sub(r"(?m)^name = .*$", "name = %s fines, 20/40, 3-27 MPa" % frac, text)
    rp = write(os.path.join(work, "f%s.ini" % frac.split()[0]), text)
    p = fracrig("run", rp, "--db", dbp, "--reports", work, "-q")
    check(p.returncode == 0, "run with %s fines (%s)" % (frac, p.stderr.strip()))
    ids.append(str(len(ids) + 1))
html = os.path.join(work, "overlay.html")
p = fracrig("report", *ids, "--db", dbp, "--format", "html", "-o", html)
check(p.returncode == 0 and os.path.exists(html), "report 1 2 3 4 --format html (%s)" % p.stderr.strip())
page = read(html) if os.path.exists(html) else ""
kw = [[s["conductivity_um2cm"] for s in load_json(os.path.join(work, "test-%s.json" % i))["stages"]]
      for i in ids]

# --- static: self-contained ---
urls = set(re.findall(r"(?:https?:)?//[\w.-]+[^\s\"'<>)]*", page))
check(urls <= {"http://www.w3.org/2000/svg"}, "no URL but the SVG namespace (%s)" % sorted(urls)[:5])
for bad in ("<script", "<link", "<img", "url(", "@import", "<iframe"):
    check(bad not in page, "no %s in the page" % bad)
# per test: kw, width, time, and the model's embedment; the retained-fines
# profile for the three tests with fines (0 % has nothing retained)
n_plots = 2 + 4 * len(ids) + 3
check(page.count("<svg") == n_plots, "overlay 2 plots + 4 per test + 3 profiles (%d)" % page.count("<svg"))
sections = page.split('<section class="test')[1:]
check(len(sections) == len(ids), "a section per test (%d)" % len(sections))
for frac, sec in zip(("0", "2", "5", "10"), sections):
    m = sec[sec.find('<div class="model-state">'):sec.find("<h3>Events</h3>")]
    check("Model state of the virtual sample (re-computed from scene etc/scenes/paper.ini and "
          "this test's schedule, continuum tier; not measured)" in m,
          "%s %% fines: the model-state section, labelled" % frac)
    check(m.count('data-name="embedment per face, continuum tier" data-n="5"') == 1
          and m.count('class="pt"') == 5, "%s %% fines: 5 embedment points" % frac)
    lines = re.findall(r'data-name="after stage (\d) \([\d.]+ MPa\)" data-n="(\d+)"', m)
    if frac == "0":
        check(not lines and "no fines: nothing retained" in m,
              "0 %% fines: no profile, the note (%s)" % lines)
    else:
        check([a for a, _ in lines] == ["1", "2", "3", "4", "5"] and all(n == "50" for _, n in lines),
              "%s %% fines: a 50-cell profile after each of 5 stages (%s)" % (frac, lines))
check("@media print" in page and "break-before:page" in page, "print CSS with page breaks")
check(kw[0][4] > 10 * kw[3][4], "Fig. 3 shape: at 27 MPa 10 %% fines loses > 90 %% (%.1f vs %.1f)"
      % (kw[0][4], kw[3][4]))
check(all(a[k] > b[k] for a, b in zip(kw, kw[1:]) for k in range(5)),
      "Fig. 3 shape: more fines, lower kw at every stress")

# meson says which browser (-Dbrowser, tests/meson.build): '' is none.
if "FRACRIG_CHROMIUM" in os.environ:
    chrome = os.environ["FRACRIG_CHROMIUM"] or None
else:
    chrome = shutil.which("chromium") or shutil.which("chromium-browser")
if chrome is None:
    from common import _failures  # noqa: E402
    print("SKIP: browser checks: no chromium in this build (-Dbrowser=disabled, or Debian's "
          "chromium not installed: .ci/install-deps installs it); static checks: %d failed"
          % len(_failures))
    sys.exit(1 if _failures else 77)


class Pipe:
    """Chrome DevTools protocol over --remote-debugging-pipe: JSON messages
    separated by NUL, we write fd 3 and read fd 4 of the browser."""

    def __init__(self, argv):
        r3, self.w = os.pipe()
        self.r, w4 = os.pipe()
        os.set_inheritable(r3, True)
        os.set_inheritable(w4, True)

        def fds():
            os.dup2(r3, 3)
            os.dup2(w4, 4)
        # pass_fds names the fds to keep after preexec_fn: the targets 3, 4
        self.proc = subprocess.Popen(argv, preexec_fn=fds, pass_fds=(3, 4, r3, w4),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(r3)
        os.close(w4)
        self.buf, self.n, self.events = b"", 0, []

    def send(self, method, params=None, session=None, deadline=None):
        self.n += 1
        msg = {"id": self.n, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.w, json.dumps(msg).encode() + b"\0")
        return self.wait(lambda m: m.get("id") == self.n, deadline)

    def wait(self, pred, deadline):
        while True:
            while b"\0" in self.buf:
                raw, self.buf = self.buf.split(b"\0", 1)
                m = json.loads(raw)
                if "method" in m:
                    self.events.append(m)
                if pred(m):
                    return m
            left = deadline - time.time()
            if left <= 0 or not select.select([self.r], [], [], left)[0]:
                raise TimeoutError("no answer from chromium")
            chunk = os.read(self.r, 1 << 20)
            if not chunk:
                raise EOFError("chromium closed the pipe")
            self.buf += chunk


prof = tempfile.mkdtemp(prefix="fracrig-chromium-")
argv = [chrome, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--user-data-dir=" + prof, "--remote-debugging-pipe", "--window-size=1100,900",
        "about:blank"]
# Bounds a hung browser only: a loaded machine may take long to start one.
deadline = time.time() + 300
b = Pipe(argv)
try:
    tgt = b.send("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["result"]["targetId"]
    sess = b.send("Target.attachToTarget", {"targetId": tgt, "flatten": True},
                  deadline=deadline)["result"]["sessionId"]
    for m in ("Runtime.enable", "Log.enable", "Network.enable", "Page.enable"):
        b.send(m, session=sess, deadline=deadline)
    b.send("Page.navigate", {"url": "file://" + html}, session=sess, deadline=deadline)
    b.wait(lambda m: m.get("method") == "Page.loadEventFired", deadline)
    js = """JSON.stringify({
      plots: document.querySelectorAll('svg.plot').length,
      overlay: [...document.querySelectorAll('section.overlay svg.plot')].map(s =>
        [...s.querySelectorAll('g.series')].map(g => [g.dataset.n, g.querySelectorAll('circle.pt').length])),
      lines: [...document.querySelectorAll('polyline.line')].filter(p => !p.closest('.model-state'))
        .map(p => p.points.numberOfItems),
      model: [...document.querySelectorAll('.model-state')].map(d =>
        [d.querySelectorAll('svg.plot').length, d.querySelectorAll('circle.pt').length,
         [...d.querySelectorAll('polyline.line')].map(p => p.points.numberOfItems)]),
      rows: document.querySelectorAll('table.results tr').length,
      width: document.documentElement.scrollWidth})"""
    r = b.send("Runtime.evaluate", {"expression": js, "returnByValue": True}, session=sess,
               deadline=deadline)
    dom = json.loads(r["result"]["result"]["value"])
    shot = b.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True},
                  session=sess, deadline=deadline)
    png = base64.b64decode(shot["result"]["data"])
    b.send("Browser.close", deadline=deadline)
finally:
    try:
        b.proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        b.proc.kill()
    shutil.rmtree(prof, ignore_errors=True)

out = os.environ.get("FRACRIG_SCREENSHOT", os.path.join(work, "overlay.png"))
with open(out, "wb") as f:
    f.write(png)
print("screenshot: " + out)
check(png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000, "a PNG screenshot (%d bytes)" % len(png))
errors = [e for e in b.events if
          (e["method"] == "Runtime.consoleAPICalled" and e["params"]["type"] in ("error", "assert")) or
          e["method"] == "Runtime.exceptionThrown" or
          (e["method"] == "Log.entryAdded" and e["params"]["entry"]["level"] == "error")]
check(not errors, "no console errors (%s)" % errors[:2])
reqs = [e["params"]["request"]["url"] for e in b.events if e["method"] == "Network.requestWillBeSent"]
external = [u for u in reqs if not u.startswith(("file://", "data:", "about:"))]
check(not external, "no external requests (%s)" % external[:3])
check(dom["plots"] == n_plots, "%d SVG plots rendered" % dom["plots"])
check(dom["model"] == [[1, 5, []]] + [[2, 5, [50] * 5]] * 3,
      "model plots rendered: 5 embedment points per test, 5 profile lines of 50 points "
      "per test with fines (%s)" % dom["model"])
want = [[str(len([k for k in t if k])), len([k for k in t if k])] for t in kw]
check(len(dom["overlay"]) == 2 and all(p == want for p in dom["overlay"]),
      "overlay plots: 4 series of 5 points each (%s)" % dom["overlay"])
# the time plot draws each of its 612 pixel columns' lowest and highest value
check(len(dom["lines"]) == 2 * len(ids) and all(100 < n <= 2 * 612 for n in dom["lines"]),
      "time plots: dp and stress lines of 100..1224 points (%s)" % dom["lines"])
check(dom["rows"] == len(ids) * 6, "results tables: a header and 5 rows per test (%d)" % dom["rows"])
finish()
