// The live page (docs/live-monitor.md): plain HTML, CSS and one script, all from the monitor's
// own server; charts are inline SVG drawn by the script. Every number the page shows carries its
// full-precision value in data-value (what tests/monitor/app compares with report.json).
#include "monitor/app/live_http.h"

namespace scantwin::monitor {

const std::string& live_page_html() {
  static const std::string page = R"html(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>ScanTwin monitor (live)</title>
<style>
body{font-family:"DejaVu Sans",sans-serif;margin:1em 2em;color:#222;background:#fff}
h1{font-size:1.3em;margin:.2em 0}h2{font-size:1.05em;margin:1.2em 0 .3em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.9em}td,th{padding:.15em .6em;border-bottom:1px solid #eee;text-align:left}
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}
.better{color:#1a7f37}.worse{color:#b42318}.muted{color:#777}
#conn{font-weight:bold}#conn.live{color:#1a7f37}#conn.ended{color:#333}#conn.lost{color:#b42318}
.alive{color:#1a7f37;font-weight:bold}.dead{color:#b42318;font-weight:bold}
.scroll{max-height:22em;overflow-y:auto;display:inline-block;border:1px solid #eee}
svg text{font-family:"DejaVu Sans",sans-serif;font-size:11px}
.legend span{margin-right:1.2em}
</style></head>
<body>
<h1>ScanTwin monitor &mdash; live</h1>
<p><span id="conn" class="lost">connecting&hellip;</span> &middot; <span id="clock"></span> &middot;
scans: <span id="scan-count" data-value="0">0</span> <span id="target" class="muted"></span></p>
<p class="muted">Units: x, y, z in nm; &theta;x, &theta;y, &theta;z in nrad (1 count = 1 nm or 1 nrad); RMS = sqrt(mean e&sup2;) over the scan&rsquo;s samples; frequencies in Hz. Read-only page, served by the monitor on this machine.</p>

<h2>RMS before / after each filter change</h2>
<div id="changes"><p class="muted">no filter change yet</p></div>

<h2>RMS per scan (whole scan)</h2>
<div id="rms-chart"></div>

<h2>Error spectrum of the designed axis</h2>
<div id="spectrum"><p class="muted">no scan yet</p></div>

<h2>Filter sets</h2>
<div id="filters"><p class="muted">none published yet</p></div>
<h3 style="font-size:.95em">&alpha; per cascade stage (how each cascade was reached)</h3>
<div id="stages"><p class="muted">no cascade yet</p></div>
<h3 style="font-size:.95em">Bode plot of the latest set&rsquo;s cascades</h3>
<div id="bode"><p class="muted">no filter set yet</p></div>
<h3 style="font-size:.95em">Events of the filter sets</h3>
<div id="events"><p class="muted">none yet</p></div>

<h2>Processes</h2>
<div id="processes"><p class="muted">no status yet</p></div>
<h3 style="font-size:.95em">Received samples rejected, per process and topic</h3>
<div id="rejected-samples"><p class="muted">none</p></div>

<h2>RMS per axis, region and scan</h2>
<div id="scans" class="scroll"></div>
<script src="/live.js"></script>
</body></html>
)html";
  return page;
}

const std::string& live_page_js() {
  static const std::string js = R"js("use strict";
(function () {
  var AX = ["x", "y", "tz", "z", "tx", "ty"];
  var LABEL = {x: "x", y: "y", tz: "\u03b8z", z: "z", tx: "\u03b8x", ty: "\u03b8y"};
  var UNIT = {x: "nm", y: "nm", tz: "nrad", z: "nm", tx: "nrad", ty: "nrad"};
  var COLOR = {x: "#1f77b4", y: "#ff7f0e", tz: "#2ca02c", z: "#d62728", tx: "#9467bd", ty: "#8c564b"};
  var SVGNS = "http://www.w3.org/2000/svg";
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function svg(tag, attrs, text) {
    var e = document.createElementNS(SVGNS, tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function fmt(v, digits) {
    if (v === null || v === undefined || !isFinite(v)) return "\u2013";
    var a = Math.abs(v);
    if (a !== 0 && (a >= 1e5 || a < 1e-3)) return v.toExponential(3);
    return v.toFixed(digits === undefined ? 3 : digits);
  }
  function num(v, key, digits, cls) {  // a number cell: text formatted, full value in data-value
    var td = el("td", {"class": "num" + (cls ? " " + cls : "")}, fmt(v, digits));
    td.setAttribute("data-value", String(v));
    if (key) td.setAttribute("data-key", key);
    return td;
  }
  function replace(id, node) { var c = document.getElementById(id); c.innerHTML = ""; c.appendChild(node); }
  function head(cells) {
    var tr = el("tr");
    cells.forEach(function (c) { tr.appendChild(el("th", {"class": c.num ? "num" : ""}, c.t || c)); });
    return tr;
  }

  function renderChanges(s) {
    if (!s.changes.length) { replace("changes", el("p", {"class": "muted"}, "no filter change yet")); return; }
    var div = el("div");
    s.changes.forEach(function (c, i) {
      div.appendChild(el("p", {}, "design " + c.from_design + " \u2192 " + c.to_design + ": " + c.scans_before +
                                  " scan(s) before, " + c.scans_after + " after"));
      var t = el("table", {id: "change-" + i});
      t.appendChild(head(["axis", {t: "RMS before", num: 1}, {t: "RMS after", num: 1}, {t: "change %", num: 1}, "unit"]));
      AX.forEach(function (a) {
        var tr = el("tr", {"data-axis": a});
        tr.appendChild(el("td", {}, LABEL[a]));
        tr.appendChild(num(c.rms_before[a], "change" + i + "-" + a + "-before"));
        tr.appendChild(num(c.rms_after[a], "change" + i + "-" + a + "-after"));
        var p = c.change_pct[a];
        tr.appendChild(num(p, "change" + i + "-" + a + "-pct", 1, p < -0.5 ? "better" : (p > 0.5 ? "worse" : "")));
        tr.appendChild(el("td", {"class": "muted"}, UNIT[a]));
        t.appendChild(tr);
      });
      div.appendChild(t);
    });
    replace("changes", div);
  }

  function axisScale(lo, hi, a, b, log) {
    if (log) { lo = Math.log10(lo); hi = Math.log10(hi); }
    if (hi <= lo) hi = lo + 1;
    return function (v) { if (log) v = Math.log10(v); return a + (v - lo) / (hi - lo) * (b - a); };
  }

  function renderRmsChart(s) {
    var W = 760, H = 260, L = 60, R = 110, T = 10, B = 34;
    var g = svg("svg", {width: W, height: H, viewBox: "0 0 " + W + " " + H, id: "rms-svg"});
    var scans = s.scans;
    if (!scans.length) { replace("rms-chart", el("p", {"class": "muted"}, "no scan yet")); return; }
    var hi = 0;
    scans.forEach(function (sc) { AX.forEach(function (a) { hi = Math.max(hi, sc.rms[a]); }); });
    var x0 = scans[0].scan_id, x1 = scans[scans.length - 1].scan_id;
    var X = axisScale(x0, Math.max(x1, x0 + 1), L, W - R, false), Y = axisScale(0, hi * 1.05 || 1, H - B, T, false);
    g.appendChild(svg("line", {x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#444"}));
    g.appendChild(svg("line", {x1: L, y1: T, x2: L, y2: H - B, stroke: "#444"}));
    for (var k = 0; k <= 4; ++k) {
      var v = hi * 1.05 * k / 4;
      g.appendChild(svg("text", {x: L - 4, y: Y(v) + 4, "text-anchor": "end"}, fmt(v, 2)));
    }
    g.appendChild(svg("text", {x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle"}, "scan id (filled: a filter set active)"));
    g.appendChild(svg("text", {x: 12, y: T + 80, transform: "rotate(-90 12 " + (T + 80) + ")"}, "RMS, nm / nrad"));
    scans.forEach(function (sc) {
      g.appendChild(svg("text", {x: X(sc.scan_id), y: H - B + 13, "text-anchor": "middle"}, String(sc.scan_id)));
    });
    AX.forEach(function (a, i) {
      var d = "";
      scans.forEach(function (sc, j) { d += (j ? "L" : "M") + X(sc.scan_id).toFixed(1) + " " + Y(sc.rms[a]).toFixed(1); });
      g.appendChild(svg("path", {d: d, fill: "none", stroke: COLOR[a], "stroke-width": 1.5}));
      scans.forEach(function (sc) {
        g.appendChild(svg("circle", {cx: X(sc.scan_id), cy: Y(sc.rms[a]), r: 3, stroke: COLOR[a],
                                     fill: sc.design_id ? COLOR[a] : "#fff"}));
      });
      g.appendChild(svg("text", {x: W - R + 10, y: T + 14 + 16 * i, fill: COLOR[a]}, LABEL[a] + " (" + UNIT[a] + ")"));
    });
    replace("rms-chart", g);
  }

  function renderSpectrum(s) {
    var sp = s.spectrum;
    if (!sp.last) { replace("spectrum", el("p", {"class": "muted"}, "no scan yet")); return; }
    var W = 760, H = 280, L = 60, R = 20, T = 10, B = 40;
    var f = sp.f_hz, lines = [];
    if (sp.unfiltered && (!sp.last || sp.unfiltered.scan_id !== sp.last.scan_id))
      lines.push({d: sp.unfiltered, color: "#999", name: "scan " + sp.unfiltered.scan_id + " (no filter)"});
    lines.push({d: sp.last, color: COLOR[sp.last.axis] || "#1f77b4",
                name: "scan " + sp.last.scan_id + (sp.last.design_id ? " (design " + sp.last.design_id + ")" : " (no filter)")});
    var hi = 0, lo = Infinity;
    lines.forEach(function (l) { l.d.amplitude.forEach(function (v) { if (v > 0) { hi = Math.max(hi, v); lo = Math.min(lo, v); } }); });
    if (!(hi > 0)) { replace("spectrum", el("p", {"class": "muted"}, "spectrum empty")); return; }
    lo = Math.max(lo, hi * 1e-4);
    var X = axisScale(f[0], f[f.length - 1], L, W - R, true), Y = axisScale(lo, hi * 1.5, H - B, T, true);
    var g = svg("svg", {width: W, height: H, viewBox: "0 0 " + W + " " + H, id: "spectrum-svg"});
    g.appendChild(svg("line", {x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#444"}));
    g.appendChild(svg("line", {x1: L, y1: T, x2: L, y2: H - B, stroke: "#444"}));
    [1, 2, 5, 10, 20, 50, 100].forEach(function (v) {
      if (v < f[0] || v > f[f.length - 1]) return;
      g.appendChild(svg("line", {x1: X(v), y1: T, x2: X(v), y2: H - B, stroke: "#eee"}));
      g.appendChild(svg("text", {x: X(v), y: H - B + 13, "text-anchor": "middle"}, String(v)));
    });
    for (var e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi * 1.5)); ++e) {
      var v = Math.pow(10, e);
      if (v < lo || v > hi * 1.5) continue;
      g.appendChild(svg("text", {x: L - 4, y: Y(v) + 4, "text-anchor": "end"}, fmt(v, e < 0 ? -e : 0)));
    }
    var unit = UNIT[sp.axis] || "count";
    g.appendChild(svg("text", {x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle"}, "frequency, Hz"));
    g.appendChild(svg("text", {x: 12, y: T + 110, transform: "rotate(-90 12 " + (T + 110) + ")"}, "amplitude, " + unit));
    lines.forEach(function (l) {
      var d = "", started = false;
      l.d.amplitude.forEach(function (v, k) {
        if (!(v > 0)) return;
        d += (started ? "L" : "M") + X(f[k]).toFixed(1) + " " + Y(Math.max(v, lo)).toFixed(1);
        started = true;
      });
      g.appendChild(svg("path", {d: d, fill: "none", stroke: l.color, "stroke-width": 1.5}));
    });
    // The peak filters of the designed axis (latest set), as vertical marks.
    var fs = s.filters.length ? s.filters[s.filters.length - 1] : null;
    if (fs && fs.axes[sp.axis]) fs.axes[sp.axis].filters.forEach(function (pf) {
      var fh = pf.omega_rad_s / (2 * Math.PI);
      g.appendChild(svg("line", {x1: X(fh), y1: T, x2: X(fh), y2: H - B, stroke: "#b42318", "stroke-dasharray": "4 3"}));
      g.appendChild(svg("text", {x: X(fh) + 4, y: T + 12, fill: "#b42318"}, "peak filter " + fmt(fh, 2) + " Hz"));
    });
    var div = el("div");
    div.appendChild(el("p", {}, "axis " + (LABEL[sp.axis] || sp.axis) + " (" + unit +
                                 "): Hann-windowed amplitude spectrum of the scan\u2019s error, averaged over its regions"));
    div.appendChild(g);
    var leg = el("p", {"class": "legend"});
    lines.forEach(function (l) { var sp2 = el("span", {style: "color:" + l.color}, "\u2014 " + l.name); leg.appendChild(sp2); });
    div.appendChild(leg);
    replace("spectrum", div);
  }

  // One axis' cascade as sections in series: the peaks (eq. 1), then the lead/lag (report.json "compensator").
  function sections(ax) {
    var out = ax.filters.map(function (pf) { return {kind: "peak", p: pf}; });
    if (ax.compensator) out.push({kind: ax.compensator.kind, c: ax.compensator});
    return out;
  }
  // F(j w) of one section: [re, im].
  function sectionFrf(sec, w) {
    var nr, ni, dr, di;
    if (sec.kind === "peak") {
      var o = sec.p.omega_rad_s;
      nr = o * o - w * w; ni = 2 * sec.p.rho * o * w; dr = nr; di = 2 * sec.p.eta * o * w;
    } else {
      nr = 1; ni = w / sec.c.w_z_rad_s; dr = 1; di = w / sec.c.w_p_rad_s;
    }
    var d = dr * dr + di * di;
    return [(nr * dr + ni * di) / d, (ni * dr - nr * di) / d];
  }

  function renderFilters(s) {
    if (s.filters.length) {
      var t = el("table", {id: "filters-table"});
      t.appendChild(head(["design", "designer", "based on scan", "axis", "#", "section", {t: "f, Hz", num: 1},
                          {t: "\u03c9 or w_z, rad/s", num: 1}, {t: "\u03c1 or w_p, rad/s", num: 1}, {t: "\u03b7", num: 1},
                          {t: "gain, dB", num: 1}, {t: "\u03b1, 1/count", num: 1},
                          {t: "eq. 29 RMS without", num: 1}, {t: "eq. 29 RMS with", num: 1}]));
      s.filters.forEach(function (fs) {
        AX.forEach(function (a) {
          var ax = fs.axes[a];
          sections(ax).forEach(function (sec, k) {
            var tr = el("tr", {"data-axis": a, "data-kind": sec.kind});
            [String(fs.design_id), fs.designer, String(fs.based_on_scan), LABEL[a], String(k + 1)].forEach(function (c) {
              tr.appendChild(el("td", {}, c));
            });
            if (sec.kind === "peak") {
              tr.appendChild(el("td", {}, "peak (eq. 1)"));
              tr.appendChild(num(sec.p.omega_rad_s / (2 * Math.PI), null, 3));
              tr.appendChild(num(sec.p.omega_rad_s, null, 2));
              tr.appendChild(num(sec.p.rho, null, 4));
              tr.appendChild(num(sec.p.eta, null, 4));
              tr.appendChild(num(20 * Math.log10(sec.p.rho / sec.p.eta), null, 1));  // rho/eta at omega
            } else {
              tr.appendChild(el("td", {}, sec.kind + " (1 + s/w_z)/(1 + s/w_p)"));
              tr.appendChild(num(Math.sqrt(sec.c.w_z_rad_s * sec.c.w_p_rad_s) / (2 * Math.PI), null, 3));  // centre
              tr.appendChild(num(sec.c.w_z_rad_s, null, 2));
              tr.appendChild(num(sec.c.w_p_rad_s, null, 2));
              tr.appendChild(el("td", {"class": "num muted"}, "\u2013"));
              tr.appendChild(num(20 * Math.log10(sec.c.w_p_rad_s / sec.c.w_z_rad_s), null, 1));  // high-frequency gain
            }
            tr.appendChild(num(ax.alpha, null, 4));
            tr.appendChild(num(ax.predicted_rms.without, null, 3));
            tr.appendChild(num(ax.predicted_rms.with, null, 3));
            t.appendChild(tr);
          });
        });
      });
      var div = el("div");
      div.appendChild(t);
      div.appendChild(el("p", {"class": "muted"}, "Each axis\u2019 filter is its sections in series: peak filters " +
          "(s\u00b2 + 2\u03c1\u03c9s + \u03c9\u00b2)/(s\u00b2 + 2\u03b7\u03c9s + \u03c9\u00b2) (gain \u03c1/\u03b7 at \u03c9), then an optional " +
          "lead/lag (1 + s/w_z)/(1 + s/w_p) (f: its centre \u221a(w_z w_p)/2\u03c0; gain: w_p/w_z at high frequency)."));
      replace("filters", div);
      renderStages(s);
      renderBode(s.filters[s.filters.length - 1]);
    }
    if (s.events.length) {
      var te = el("table", {id: "events-table"});
      te.appendChild(head([{t: "t, s", num: 1}, "process", "event", "design", "scan", "what / why"]));
      s.events.forEach(function (e) {
        var tr = el("tr", {"data-event": e.event});
        tr.appendChild(num(e.t_s, null, 1));
        [e.process, e.event.replace(/_/g, " "), String(e.design_id), String(e.scan_id), e.text].forEach(function (c, i) {
          tr.appendChild(el("td", {"class": i === 1 && /rejected|failed|reverted/.test(e.event) ? "worse" : ""}, c));
        });
        te.appendChild(tr);
      });
      replace("events", te);
    }
  }

  // alpha after each stage of every set's cascades (report.json "alpha_stages"): the design's added
  // sections, then the peaks the running designer added or removed on the twin; alpha / alpha of the
  // first stage (the paper's single filter) as the designer's report shows it.
  function renderStages(s) {
    var t = el("table", {id: "stages-table"}), rows = 0;
    t.appendChild(head(["design", "axis", "#", "stage", {t: "sections", num: 1}, {t: "\u03b1, 1/count", num: 1},
                        {t: "\u03b1 / \u03b1 of the first stage", num: 1}]));
    s.filters.forEach(function (fs) {
      AX.forEach(function (a) {
        var st = fs.axes[a].alpha_stages || [];
        st.forEach(function (g, k) {
          var tr = el("tr", {"data-design": String(fs.design_id), "data-axis": a});
          [String(fs.design_id), LABEL[a], String(k + 1), g.what].forEach(function (c) { tr.appendChild(el("td", {}, c)); });
          tr.appendChild(num(g.sections, null, 0));
          tr.appendChild(num(g.alpha, "stage-" + fs.design_id + "-" + a + "-" + k, 4));
          tr.appendChild(st[0].alpha > 0 ? num(g.alpha / st[0].alpha, null, 3) : el("td", {"class": "num muted"}, "\u2013"));
          t.appendChild(tr);
          ++rows;
        });
      });
    });
    replace("stages", rows ? t : el("p", {"class": "muted"}, "no cascade stages in the sets (a single filter each)"));
  }

  // Magnitude (dB) and phase (deg) over f (Hz, log) of every filtered axis' whole cascade in the set.
  function renderBode(fs) {
    var axes = AX.filter(function (a) { return sections(fs.axes[a]).length > 0; });
    if (!axes.length) { replace("bode", el("p", {"class": "muted"}, "set " + fs.design_id + " has no filter")); return; }
    var W = 760, H = 200, L = 60, R = 110, T = 10, B = 34, f0 = 1, f1 = 500, n = 500;
    var f = [], curves = {};
    for (var k = 0; k <= n; ++k) f.push(f0 * Math.pow(f1 / f0, k / n));
    axes.forEach(function (a) {
      var ss = sections(fs.axes[a]);
      ss.forEach(function (sec) { if (sec.kind === "peak") f.push(sec.p.omega_rad_s / (2 * Math.PI)); });
    });
    f.sort(function (u, v) { return u - v; });
    var mlo = 0, mhi = 0, plo = 0, phi = 0;
    axes.forEach(function (a) {
      var ss = sections(fs.axes[a]), mag = [], ph = [];
      f.forEach(function (fh) {
        var m = 0, p = 0;
        ss.forEach(function (sec) {
          var z = sectionFrf(sec, 2 * Math.PI * fh);
          m += 10 * Math.log10(z[0] * z[0] + z[1] * z[1]);
          p += Math.atan2(z[1], z[0]) * 180 / Math.PI;  // each section within (-90, 90) deg: the sum does not wrap
        });
        mag.push(m); ph.push(p);
        mlo = Math.min(mlo, m); mhi = Math.max(mhi, m); plo = Math.min(plo, p); phi = Math.max(phi, p);
      });
      curves[a] = {mag: mag, ph: ph};
    });
    var div = el("div");
    div.appendChild(el("p", {}, "design " + fs.design_id + ": F = \u03a0 F_k per axis (continuous model)"));
    [["mag", "magnitude |F|, dB", Math.floor(mlo / 10) * 10 - 5, Math.ceil(mhi / 10) * 10 + 5, "bode-mag-svg"],
     ["ph", "phase \u2220F, deg", Math.floor(plo / 30) * 30, Math.ceil(phi / 30) * 30, "bode-phase-svg"]].forEach(function (spec) {
      var g = svg("svg", {width: W, height: H, viewBox: "0 0 " + W + " " + H, id: spec[4]});
      var X = axisScale(f0, f1, L, W - R, true), Y = axisScale(spec[2], spec[3], H - B, T, false);
      g.appendChild(svg("line", {x1: L, y1: H - B, x2: W - R, y2: H - B, stroke: "#444"}));
      g.appendChild(svg("line", {x1: L, y1: T, x2: L, y2: H - B, stroke: "#444"}));
      [1, 2, 5, 10, 20, 50, 100, 200, 500].forEach(function (v) {
        g.appendChild(svg("line", {x1: X(v), y1: T, x2: X(v), y2: H - B, stroke: "#eee"}));
        g.appendChild(svg("text", {x: X(v), y: H - B + 13, "text-anchor": "middle"}, String(v)));
      });
      for (var k2 = 0; k2 <= 4; ++k2) {
        var v = spec[2] + (spec[3] - spec[2]) * k2 / 4;
        g.appendChild(svg("text", {x: L - 4, y: Y(v) + 4, "text-anchor": "end"}, fmt(v, 0)));
      }
      g.appendChild(svg("line", {x1: L, y1: Y(0), x2: W - R, y2: Y(0), stroke: "#999", "stroke-dasharray": "2 3"}));
      g.appendChild(svg("text", {x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle"}, "frequency, Hz"));
      g.appendChild(svg("text", {x: 12, y: T + 140, transform: "rotate(-90 12 " + (T + 140) + ")"}, spec[1]));
      axes.forEach(function (a, i) {
        var d = "";
        curves[a][spec[0]].forEach(function (y, k3) { d += (k3 ? "L" : "M") + X(f[k3]).toFixed(1) + " " + Y(y).toFixed(1); });
        g.appendChild(svg("path", {d: d, fill: "none", stroke: COLOR[a], "stroke-width": 1.6, "data-axis": a}));
        g.appendChild(svg("text", {x: W - R + 10, y: T + 14 + 16 * i, fill: COLOR[a]}, LABEL[a] + ": " + sections(fs.axes[a]).length + " section(s)"));
      });
      div.appendChild(g);
    });
    replace("bode", div);
  }

  function renderRejectedSamples(s) {
    var by = s.rejected_samples_by_process || {}, rows = [];
    Object.keys(by).sort().forEach(function (p) {
      Object.keys(by[p]).sort().forEach(function (topic) { rows.push([p, topic, by[p][topic]]); });
    });
    if (!rows.length) { replace("rejected-samples", el("p", {"class": "muted"}, "none")); return; }
    var t = el("table", {id: "rejected-samples-table"});
    t.appendChild(head(["process", "topic", {t: "samples rejected", num: 1}]));
    rows.forEach(function (r) {
      var tr = el("tr", {"data-process": r[0], "data-topic": r[1]});
      tr.appendChild(el("td", {}, r[0]));
      tr.appendChild(el("td", {}, "scantwin/" + r[1]));
      tr.appendChild(num(r[2], "rejected-" + r[0] + "-" + r[1], 0, "worse"));
      t.appendChild(tr);
    });
    replace("rejected-samples", t);
  }

  function renderProcesses(s, ended) {
    if (!s.processes.length) return;
    var t = el("table", {id: "processes-table"});
    t.appendChild(head(["process", "pid", "state", {t: "last sample, s ago", num: 1}, "alive", "last status"]));
    s.processes.forEach(function (p) {
      var alive = !ended && p.state !== "failed" && p.state !== "stopping" && p.last_sample_age_s < 3.0;
      var tr = el("tr", {"data-process": p.process});
      [p.process, String(p.pid), p.state].forEach(function (c) { tr.appendChild(el("td", {}, c)); });
      tr.appendChild(num(p.last_sample_age_s, null, 1));
      tr.appendChild(el("td", {"class": alive ? "alive" : "dead"}, alive ? "alive" : (ended ? "run ended" : "silent")));
      tr.appendChild(el("td", {"class": "muted"}, p.last_event_text || p.last_text));
      t.appendChild(tr);
    });
    var div = el("div");
    div.appendChild(t);
    div.appendChild(el("p", {"class": "muted"}, "DDS liveliness of the status writers (1 s lease): " + s.status_writers.alive +
                                              " alive of " + s.status_writers.matched + " matched; heartbeats every second"));
    replace("processes", div);
  }

  function renderScans(s) {
    var t = el("table", {id: "scans-table"});
    var cells = ["scan", "design", "region", {t: "samples", num: 1}];
    AX.forEach(function (a) { cells.push({t: LABEL[a] + ", " + UNIT[a], num: 1}); });
    t.appendChild(head(cells));
    s.scans.slice().reverse().forEach(function (sc) {
      var rows = [{region: "whole", r: sc}].concat(sc.regions.map(function (r) { return {region: String(r.region), r: r}; }));
      rows.forEach(function (row) {
        var tr = el("tr", {"data-scan": sc.scan_id, "data-region": row.region});
        [String(sc.scan_id), String(sc.design_id), row.region].forEach(function (c) { tr.appendChild(el("td", {}, c)); });
        tr.appendChild(num(row.r.samples, null, 0));
        AX.forEach(function (a) { tr.appendChild(num(row.r.rms[a], "scan" + sc.scan_id + "-" + row.region + "-" + a)); });
        t.appendChild(tr);
      });
    });
    replace("scans", t);
  }

  var last = null, ended = false, updates = 0;
  function render(s) {
    last = s;
    updates += 1;
    document.body.setAttribute("data-updates", String(updates));
    document.body.setAttribute("data-final", s.final ? "1" : "0");
    var c = document.getElementById("scan-count");
    c.textContent = String(s.scans_total);
    c.setAttribute("data-value", String(s.scans_total));
    document.getElementById("target").textContent = s.target.scans ? "(run ends after " + s.target.scans + ", " +
        s.target.scans_with_filter + " of them with a filter)" : "";
    document.getElementById("clock").textContent = "monitor time " + fmt(s.t_s, 1) + " s";
    renderChanges(s); renderRmsChart(s); renderSpectrum(s); renderFilters(s); renderProcesses(s, s.final); renderRejectedSamples(s); renderScans(s);
  }
  function conn(cls, text) { var c = document.getElementById("conn"); c.className = cls; c.textContent = text; }
  var es = new EventSource("/api/events");
  es.addEventListener("state", function (ev) {
    var s = JSON.parse(ev.data);
    render(s);
    if (s.final) {
      // Kept open: the monitor confirms the final state's delivery by a later write, then ends the
      // stream itself (onerror below closes it for good).
      ended = true;
      conn("ended", s.timed_out ? "run ended (monitor timed out): final numbers, as in report.json"
                                : "run ended: final numbers, as in report.json");
    } else {
      conn("live", "live");
    }
  });
  es.onerror = function () {
    if (ended) { es.close(); return; }
    conn("lost", last ? "monitor not reachable (stopped?): last numbers shown, reconnecting\u2026"
                                  : "monitor not reachable, retrying\u2026");
  };
})();
)js";
  return js;
}

}  // namespace scantwin::monitor
