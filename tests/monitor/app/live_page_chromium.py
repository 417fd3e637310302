#!/usr/bin/python3
"""The live page in headless Chromium against a running twin (ctest live_page_chromium).

Starts `twin run SCENARIO --http PORT`, opens http://127.0.0.1:PORT/ in headless Chromium (driven over
the DevTools protocol on a pipe: --remote-debugging-pipe, no extra package) while the run goes on,
and checks:
  * the page updates itself as scans arrive (the scan count it shows grows without a reload), shows
    the three processes alive at some point and the filter set's events (published, applied);
  * once the run ended, every before/after RMS the page shows (per axis) and every per-scan,
    per-region RMS equal the monitor's report.json (RUN/report/report.json) exactly (the full value
    is in data-value) and to the digits shown;
  * the page loaded nothing from anywhere but the monitor (every request to 127.0.0.1:PORT);
  * the spectrum of the designed axis is drawn (a non-empty SVG path);
  * every section of every axis' cascade (peaks and lead/lag) is a row of the filter table, the latest
    set's filtered axes have Bode curves, and the rejected-sample counts equal report.json's;
  * alpha after every cascade stage of every set (report.json alpha_stages) is a cell of the stage
    table, exactly (none for a single filter).
Exit 0 when all hold; 1 with the reasons otherwise; 77 (ctest: skipped) without Chromium.
"""
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

AXES = ["x", "y", "tz", "z", "tx", "ty"]


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Cdp:
    """Chrome DevTools protocol over --remote-debugging-pipe (fd 3 in, fd 4 out, NUL-separated JSON)."""

    def __init__(self, chromium, profile_dir):
        self.to_r, self.to_w = os.pipe()
        self.from_r, self.from_w = os.pipe()
        # In the child, fd 3 = what we write, fd 4 = where it writes (dup2 in the child; 3 and 4 kept
        # open by pass_fds, which is applied after preexec_fn).
        def setup():
            r, w = os.dup(self.to_r), os.dup(self.from_w)  # never clobbered by the first dup2
            os.dup2(r, 3)
            os.dup2(w, 4)
        self.proc = subprocess.Popen(
            [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-extensions", "--disable-sync",
             "--user-data-dir=" + profile_dir, "--remote-debugging-pipe", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=setup, pass_fds=(3, 4))
        os.close(self.to_r)
        os.close(self.from_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self.buf:
            if time.time() > deadline:
                raise TimeoutError("no answer from Chromium")
            chunk = os.read(self.from_r, 1 << 16)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, session=None, timeout=30):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_w, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def evaluate(cdp, session, expression):
    r = cdp.call("Runtime.evaluate", {"expression": expression, "returnByValue": True}, session=session)
    if "exceptionDetails" in r:
        raise RuntimeError(f"page script failed: {r['exceptionDetails']}")
    return r["result"].get("value")


PROBE = """(function () {
  var cells = {};
  document.querySelectorAll('[data-key]').forEach(function (td) {
    cells[td.getAttribute('data-key')] = [td.getAttribute('data-value'), td.textContent];
  });
  var alive = [];
  document.querySelectorAll('#processes-table tr[data-process]').forEach(function (tr) {
    if (tr.querySelector('.alive')) alive.push(tr.getAttribute('data-process'));
  });
  var events = [];
  document.querySelectorAll('#events-table tr[data-event]').forEach(function (tr) { events.push(tr.getAttribute('data-event')); });
  var sp = document.querySelector('#spectrum-svg path');
  var sections = [];
  document.querySelectorAll('#filters-table tr[data-kind]').forEach(function (tr) {
    sections.push(tr.getAttribute('data-axis') + ':' + tr.getAttribute('data-kind'));
  });
  var bode = [];
  document.querySelectorAll('#bode-mag-svg path[data-axis], #bode-phase-svg path[data-axis]').forEach(function (p) {
    bode.push([p.getAttribute('data-axis'), p.getAttribute('d').length]);
  });
  var rejected = {};
  document.querySelectorAll('#rejected-samples-table td[data-key]').forEach(function (td) {
    rejected[td.getAttribute('data-key')] = Number(td.getAttribute('data-value'));
  });
  return JSON.stringify({
    updates: Number(document.body.getAttribute('data-updates') || 0),
    final: document.body.getAttribute('data-final') === '1',
    scans: Number(document.getElementById('scan-count').getAttribute('data-value')),
    conn: document.getElementById('conn').textContent,
    cells: cells, alive: alive, events: events,
    spectrum_path: sp ? sp.getAttribute('d').length : 0,
    sections: sections, bode: bode, rejected: rejected,
    text: document.body.innerText.slice(0, 4000)
  });
})()"""


def js_fixed(v, digits=3):
    """The page's fmt(): toFixed(digits), exponent form outside 1e-3..1e5."""
    a = abs(v)
    if a != 0 and (a >= 1e5 or a < 1e-3):
        return None  # exponent form: not compared by text
    return f"{v:.{digits}f}"


def main():
    if len(sys.argv) < 3:
        print("usage: live_page_chromium.py TWIN SCENARIO [TWIN RUN FLAGS, e.g. --design-config design.yaml]",
              file=sys.stderr)
        return 2
    twin, scenario, extra = sys.argv[1], sys.argv[2], sys.argv[3:]
    chromium = os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        print("chromium is not installed (apt-get install chromium): skipped")
        return 77
    work = tempfile.mkdtemp(prefix="scantwin-live-")
    run_dir = os.path.join(work, "run")
    port = free_port()
    problems = []
    log = open(os.path.join(work, "twin.out"), "w")
    twin_proc = subprocess.Popen([twin, "run", scenario, "--http", str(port), "--run-dir", run_dir] + extra,
                                 stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # never through a proxy
    deadline = time.time() + 60
    while True:
        try:
            with opener.open(url + "api/state", timeout=2) as r:
                if r.status == 200:
                    break
        except Exception:
            pass
        if twin_proc.poll() is not None or time.time() > deadline:
            print(f"the page never came up on {url} (twin exit {twin_proc.poll()}; {work}/twin.out)")
            return 1
        time.sleep(0.2)
    try:
        cdp = Cdp(chromium, os.path.join(work, "profile"))
    except Exception:
        twin_proc.kill()
        raise
    try:
        target = cdp.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = cdp.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        cdp.call("Network.enable", session=session)
        cdp.call("Page.enable", session=session)
        cdp.call("Page.navigate", {"url": url}, session=session)
        seen_scans, seen_alive, seen_events, updates = [], set(), set(), 0
        conn_history = []  # (s since navigation, the page's connection line) at every change
        t_nav = time.time()
        probe = None
        end = time.time() + 150
        twin_rc = None
        while time.time() < end:
            time.sleep(0.5)
            try:
                probe = json.loads(evaluate(cdp, session, PROBE))
            except RuntimeError as e:
                if "Cannot find context" in str(e) or "getAttribute" in str(e):
                    continue  # page still loading
                raise
            if not seen_scans or probe["scans"] != seen_scans[-1]:
                seen_scans.append(probe["scans"])
            seen_alive.update(probe["alive"])
            seen_events.update(probe["events"])
            updates = max(updates, probe["updates"])
            if not conn_history or conn_history[-1][1] != probe["conn"]:
                conn_history.append((round(time.time() - t_nav, 1), probe["conn"]))
            if twin_rc is None:
                twin_rc = twin_proc.poll()
            if twin_rc is not None and probe["final"]:
                break
        if twin_rc is None:
            twin_rc = twin_proc.wait(timeout=120)
        requests = [m["params"]["request"]["url"] for m in cdp.events if m.get("method") == "Network.requestWillBeSent"]
    except BaseException:
        twin_proc.kill()
        twin_proc.wait()
        raise
    finally:
        cdp.close()
        log.close()
    if twin_rc != 0:
        problems.append(f"twin run exited {twin_rc} ({work}/twin.out)")
    if not probe or not probe["final"]:
        problems.append(f"the page never showed the final state (last: {probe and probe['conn']})")
    # Live: the page showed a growing scan count in one load (no reload: one navigation).
    if len([s for s in seen_scans if s > 0]) < 2 or seen_scans != sorted(seen_scans):
        problems.append(f"the scan count did not grow live on the page: {seen_scans}")
    if updates < 3:
        problems.append(f"only {updates} state updates reached the page")
    for p in ("monitor", "designer", "stage_sim"):
        if p not in seen_alive:
            problems.append(f"{p} never shown alive (seen alive: {sorted(seen_alive)})")
    for e in ("design_published", "filter_applied"):
        if e not in seen_events:
            problems.append(f"no '{e}' event on the page (seen: {sorted(seen_events)})")
    outside = [u for u in requests if not u.startswith(url)]
    if outside:
        problems.append(f"the page requested something not from the monitor: {outside}")
    if probe and probe["spectrum_path"] < 20:
        problems.append("the spectrum of the designed axis is not drawn")
    report_path = os.path.join(run_dir, "report", "report.json")
    try:
        report = json.load(open(report_path))
    except OSError as e:
        problems.append(f"no report.json: {e}")
        report = None
    compared = 0
    if report and probe:
        cells = probe["cells"]
        if not report["changes"]:
            problems.append("report.json has no before/after change to compare")
        for i, ch in enumerate(report["changes"]):
            for a in AXES:
                for side, key in (("before", "rms_before"), ("after", "rms_after")):
                    k = f"change{i}-{a}-{side}"
                    want = ch[key][a]
                    if k not in cells:
                        problems.append(f"page has no cell {k}")
                        continue
                    value, text = cells[k]
                    if float(value) != want:
                        problems.append(f"{k}: page {value} != report.json {want!r}")
                    t = js_fixed(want)
                    if t is not None and text != t:
                        problems.append(f"{k}: page shows '{text}', report.json {want!r} -> '{t}'")
                    compared += 1
        for sc in report["scans"]:
            rows = [("whole", sc)] + [(str(r["region"]), r) for r in sc["regions"]]
            for region, r in rows:
                for a in AXES:
                    k = f"scan{sc['scan_id']}-{region}-{a}"
                    if k not in cells:
                        problems.append(f"page has no cell {k}")
                    elif float(cells[k][0]) != r["rms"][a]:
                        problems.append(f"{k}: page {cells[k][0]} != report.json {r['rms'][a]!r}")
                    else:
                        compared += 1
        # Every section of every axis' cascade (peaks, then the lead/lag) is a row of the filter table,
        # and the latest set's filtered axes each have a magnitude and a phase curve.
        want_sections = []
        for fs in report["filters"]:
            for a in AXES:
                ax = fs["axes"][a]
                want_sections += [f"{a}:peak"] * len(ax["filters"])
                if ax.get("compensator"):
                    want_sections.append(f"{a}:{ax['compensator']['kind']}")
        if probe["sections"] != want_sections:
            problems.append(f"filter table rows {probe['sections']} != report.json's sections {want_sections}")
        if report["filters"]:
            last = report["filters"][-1]["axes"]
            want_axes = sorted(a for a in AXES if last[a]["filters"] or last[a].get("compensator"))
            got = sorted(a for a, n in probe["bode"] if n > 200)
            if got != sorted(want_axes * 2):
                problems.append(f"Bode curves drawn for {got}, expected magnitude and phase of {want_axes}")
        # alpha per cascade stage: one cell per stage of every set and axis, the full value exact.
        want_stages = {f"stage-{fs['design_id']}-{a}-{k}": st["alpha"] for fs in report["filters"] for a in AXES
                       for k, st in enumerate(fs["axes"][a].get("alpha_stages", []))}
        got_stages = {k: float(v[0]) for k, v in cells.items() if k.startswith("stage-")}
        if got_stages != want_stages:
            problems.append(f"stage alphas on the page {got_stages} != report.json's {want_stages}")
        compared += len(want_stages)
        # The rejected-sample counts per process and topic, as report.json's.
        want_rej = {f"rejected-{p}-{t}": n for p, topics in report.get("rejected_samples_by_process", {}).items()
                    for t, n in topics.items()}
        if probe["rejected"] != want_rej:
            problems.append(f"rejected samples on the page {probe['rejected']} != report.json {want_rej}")
        if probe["scans"] != len(report["scans"]):
            problems.append(f"page shows {probe['scans']} scans, report.json has {len(report['scans'])}")
    print(f"live page {url}: {updates} updates, scan counts seen {seen_scans}, alive seen {sorted(seen_alive)}, "
          f"events {sorted(seen_events)}, {len(requests)} requests (all to the monitor: {not outside}), "
          f"{compared} numbers compared with {report_path}")
    if problems:
        for p in problems:
            print("FAIL:", p)
        print("connection line of the page over time (s since it was opened):")
        for t, c in conn_history:
            print(f"  {t:6.1f} {c}")
        print(f"(work folder kept: {work})")
        return 1
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
