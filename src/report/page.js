// The report page's glue: tables (sort, filter, pages), plots (uPlot) and
// the 3-D view (three.js) drawn from the JSON the page carries. Numbers
// arrive exactly; NaN and ±∞ arrive as the strings "NaN", "inf", "-inf",
// missing values as null.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("report-data").textContent);
  const main = document.getElementById("main");
  const PAGE_ROWS = 25;
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
    "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"];
  const listeners = [];          // called with the key of the design shown
  let selectedKey = data.view ? data.view.selected : null;

  function num(v) {
    if (v === null || v === undefined) return null;
    if (typeof v === "number") return v;
    if (v === "NaN") return NaN;
    if (v === "inf") return Infinity;
    if (v === "-inf") return -Infinity;
    if (typeof v === "boolean") return v ? 1 : 0;
    return null;
  }
  function text(v) {
    if (v === null || v === undefined) return "";
    if (typeof v === "number") {
      if (Number.isInteger(v)) return String(v);
      const a = Math.abs(v);
      return (a !== 0 && (a < 1e-3 || a >= 1e9)) ? v.toExponential(4) : String(+v.toPrecision(8));
    }
    return String(v);
  }
  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) {
      if (k === "text") e.textContent = attrs[k]; else e.setAttribute(k, attrs[k]);
    }
    for (const c of children || []) e.appendChild(c);
    return e;
  }
  function section(id, title) {
    const s = el("section", { id: id }, [el("h2", { text: title })]);
    main.appendChild(s);
    const toc = document.getElementById("toc");
    toc.appendChild(el("a", { href: "#" + id, text: title }));
    return s;
  }
  function tableById(id) { return data.tables.find((t) => t.id === id); }
  function column(t, name) { return t.columns.find((c) => c.name === name); }

  // ---- tables -------------------------------------------------------------
  function drawTable(t) {
    const s = section("sec-" + t.id, t.title);
    const n = t.columns.length ? t.columns[0].values.length : 0;
    let note = `${t.rows_total} rows in ${t.file}`;
    if (t.stride > 1) note += `; every ${t.stride}th row is shown here (${n} rows)`;
    s.appendChild(el("p", { class: "muted", text: note }));
    const filter = el("input", { type: "search", placeholder: "filter rows (text in any cell)", id: "filter-" + t.id });
    const info = el("span", { class: "muted", id: "count-" + t.id });
    const prev = el("button", { text: "◀ previous" });
    const next = el("button", { text: "next ▶" });
    s.appendChild(el("div", { class: "tbl-bar" }, [filter, prev, next, info]));
    const table = el("table", { class: "data", id: "table-" + t.id, "data-rows": String(n), "data-rows-total": String(t.rows_total) });
    const head = el("tr");
    const numeric = t.columns.map((c) => c.values.every((v) => v === null || typeof v !== "string" || ["NaN", "inf", "-inf"].includes(v)));
    t.columns.forEach((c, j) => {
      const th = el("th", { "data-col": c.name }, [document.createTextNode(c.name)]);
      if (c.unit) th.appendChild(el("span", { class: "unit", text: " (" + c.unit + ")" }));
      th.addEventListener("click", () => {
        state.dir = state.col === j ? -state.dir : 1;
        state.col = j;
        head.querySelectorAll("th").forEach((h) => h.classList.remove("asc", "desc"));
        th.classList.add(state.dir > 0 ? "asc" : "desc");
        apply();
      });
      head.appendChild(th);
    });
    const body = el("tbody");
    table.appendChild(el("thead", {}, [head]));
    table.appendChild(body);
    s.appendChild(el("div", { class: "tbl-wrap" }, [table]));
    const state = { col: -1, dir: 1, page: 0, rows: [...Array(n).keys()] };
    const keyCol = t.key ? column(t, t.key) : null;
    function apply() {
      const q = filter.value.trim().toLowerCase();
      let rows = [...Array(n).keys()];
      if (q) rows = rows.filter((i) => t.columns.some((c) => text(c.values[i]).toLowerCase().includes(q)));
      if (state.col >= 0) {
        const c = t.columns[state.col];
        const isNum = numeric[state.col];
        rows.sort((a, b) => {
          const x = c.values[a], y = c.values[b];
          if (x === null && y === null) return a - b;
          if (x === null) return 1;
          if (y === null) return -1;
          let d;
          if (isNum) {
            const p = num(x), q2 = num(y);
            d = Number.isNaN(p) ? (Number.isNaN(q2) ? 0 : 1) : Number.isNaN(q2) ? -1 : p - q2;
            if (Number.isNaN(p) || Number.isNaN(q2)) return d || a - b;
          } else d = String(x).localeCompare(String(y), undefined, { numeric: true });
          return state.dir * d || a - b;
        });
      }
      state.rows = rows;
      state.page = Math.min(state.page, Math.max(0, Math.ceil(rows.length / PAGE_ROWS) - 1));
      render();
    }
    function render() {
      body.textContent = "";
      const start = state.page * PAGE_ROWS;
      for (const i of state.rows.slice(start, start + PAGE_ROWS)) {
        const tr = el("tr", { "data-row": String(i) });
        t.columns.forEach((c, j) => {
          tr.appendChild(el("td", { class: numeric[j] ? "" : "text", text: text(c.values[i]) }));
        });
        if (keyCol) {
          const key = text(keyCol.values[i]);
          tr.setAttribute("data-key", key);
          if (key === selectedKey) tr.classList.add("selected");
          tr.addEventListener("click", () => select(key));
        }
        body.appendChild(tr);
      }
      const pages = Math.max(1, Math.ceil(state.rows.length / PAGE_ROWS));
      info.textContent = `${state.rows.length} rows; page ${state.page + 1} of ${pages}`;
    }
    filter.addEventListener("input", () => { state.page = 0; apply(); });
    prev.addEventListener("click", () => { state.page = Math.max(0, state.page - 1); render(); });
    next.addEventListener("click", () => {
      state.page = Math.min(Math.ceil(state.rows.length / PAGE_ROWS) - 1, state.page + 1); render();
    });
    listeners.push(() => render());
    apply();
  }

  // ---- plots --------------------------------------------------------------
  function layerSeries(layer) {
    const t = tableById(layer.table);
    if (!t) return [];
    const x = column(t, layer.x);
    const ys = layer.y.map((c) => column(t, c)).filter(Boolean);
    if (!x || ys.length === 0) return [];
    const n = x.values.length;
    const f = layer.filter ? column(t, layer.filter[0]) : null;
    const g = layer.group ? column(t, layer.group) : null;
    const link = layer.link ? column(t, layer.link) : null;
    const groups = new Map();
    for (let i = 0; i < n; i++) {
      if (f && f.values[i] !== layer.filter[1]) continue;
      const xv = num(x.values[i]);
      let yv;
      if (ys.length === 1) yv = num(ys[0].values[i]);
      else {
        yv = null;
        for (const c of ys) {
          const v = num(c.values[i]);
          if (v !== null && !Number.isNaN(v)) yv = yv === null ? Math.abs(v) : Math.max(yv, Math.abs(v));
        }
      }
      if (xv === null || !Number.isFinite(xv)) continue;
      const gk = g ? text(g.values[i]) : "";
      if (!groups.has(gk)) groups.set(gk, []);
      groups.get(gk).push([xv, yv !== null && Number.isFinite(yv) ? yv : null, link ? text(link.values[i]) : null]);
    }
    const out = [];
    for (const [gk, pts] of groups) {
      if (layer.running) {
        let best = null;
        for (const p of pts) {
          if (p[1] !== null) best = best === null ? p[1] : layer.running === "min" ? Math.min(best, p[1]) : Math.max(best, p[1]);
          p[1] = best;
        }
      }
      out.push({ label: layer.group ? `${layer.label} ${gk}` : layer.label, points: layer.points, pts });
    }
    return out;
  }

  function drawPlot(p) {
    const s = section("plot-" + p.id, p.title);
    const box = el("div", { class: "plot", id: "plotbox-" + p.id, "data-plot": p.id });
    s.appendChild(box);
    const series = p.layers.flatMap(layerSeries);
    const all = [];
    series.forEach((se, k) => se.pts.forEach((pt) => all.push([pt[0], k, pt[1], pt[2]])));
    all.sort((a, b) => a[0] - b[0]);
    const xs = all.map((a) => a[0]);
    const keys = all.map((a) => a[3]);
    const cols = series.map(() => new Array(all.length).fill(null));
    all.forEach((a, i) => {
      let y = a[2];
      if (p.log_y && y !== null && y <= 0) y = null;
      cols[a[1]][i] = y;
    });
    box.setAttribute("data-points", String(all.length));
    const width = Math.min(1100, main.clientWidth || 1000);
    const opts = {
      width: width, height: 340,
      scales: { x: { time: false }, y: p.log_y ? { distr: 3 } : {} },
      axes: [{ label: p.x_label }, p.log_y
        ? { label: p.y_label, size: 70, values: (u, splits) => splits.map((v) => (v === null ? "" : v.toExponential(0))) }
        : { label: p.y_label, size: 70 }],
      cursor: { focus: { prox: 16 } },
      series: [{ label: p.x_label }].concat(series.map((se, k) => {
        const c = COLORS[k % COLORS.length];
        return se.points
          ? { label: se.label, stroke: c, fill: c, width: 0, paths: () => null, points: { show: true, size: 6, stroke: c, fill: c } }
          : { label: se.label, stroke: c, width: 1.5, spanGaps: true, points: { show: false } };
      })),
    };
    // eslint-disable-next-line no-undef
    const u = new uPlot(opts, [xs].concat(cols), box);
    box.uplot = u;
    if (keys.some((k) => k !== null)) {
      u.over.addEventListener("click", () => {
        const i = u.cursor.idx;
        if (i !== null && i !== undefined && keys[i] !== null) select(keys[i]);
      });
    }
  }

  // ---- sections -----------------------------------------------------------
  function levelColor(level, n) {
    if (level < -1) return null;
    if (level === -1) return "#e4e6eb";
    const t = n <= 1 ? 1 : level / (n - 1);
    const r = Math.round(30 + 200 * (1 - t)), g = Math.round(90 + 110 * t), b = Math.round(200 - 120 * t);
    return `rgb(${r},${g},${b})`;
  }
  function drawSections(list) {
    const s = section("sections", "Workspace sections");
    s.appendChild(el("p", { class: "muted", text: "Each design's saved section: the colour is the largest tool tilt ϑ every direction of which is reachable at the node; grey: not even the vertical tool." }));
    const wrap = el("div", { class: "sections" });
    s.appendChild(wrap);
    for (const sec of list) {
      const nu = sec.u.length, nv = sec.v.length;
      const px = Math.max(2, Math.floor(260 / Math.max(nu, nv, 1)));
      const c = el("canvas", { width: String(nu * px), height: String(nv * px), "data-key": sec.key });
      const ctx = c.getContext("2d");
      for (let i = 0; i < nu; i++) for (let j = 0; j < nv; j++) {
        const col = levelColor(sec.levels[i * nv + j], sec.rings_deg.length);
        if (!col) continue;
        ctx.fillStyle = col;
        ctx.fillRect(i * px, (nv - 1 - j) * px, px, px);
      }
      const legend = el("div", { class: "muted" });
      sec.rings_deg.forEach((d, k) => {
        legend.appendChild(el("span", { class: "legend-box", style: "background:" + levelColor(k, sec.rings_deg.length) }));
        legend.appendChild(document.createTextNode(`ϑ ≤ ${d}°`));
      });
      const [a, b] = ["x", "y", "z"].filter((q) => q !== sec.axis);
      const fig = el("div", { class: "section-fig" }, [
        el("div", { text: `${sec.title}: ${sec.axis} = ${sec.value} (${a} across, ${b} up)` }), c, legend,
        el("div", { class: "muted", text: sec.file })]);
      fig.addEventListener("click", () => select(sec.key));
      wrap.appendChild(fig);
    }
  }

  function drawPictures(list) {
    const s = section("pictures", "Pictures of the chosen design");
    s.appendChild(el("p", { class: "muted", text: "The pictures the study saved that no table of the page draws (each with its title, legend and units, as written by the study)." }));
    const wrap = el("div", { class: "sections" });
    s.appendChild(wrap);
    list.forEach((p, k) => {
      wrap.appendChild(el("div", { class: "section-fig" }, [
        el("div", { text: p.title }),
        el("img", { src: p.data_uri, alt: p.title, id: "picture-" + k, class: "picture" }),
        el("div", { class: "muted", text: p.file })]));
    });
  }

  // ---- 3-D view -----------------------------------------------------------
  function drawView(view) {
    const s = section("view", "3-D view");
    s.appendChild(el("p", { class: "muted", text: "The design at its home pose: base (grey), platform (blue), struts (orange)" + (view.solid ? ", the workspace solid of the chosen design (translucent green, computed when the page was written)" : "") + (data.sections.length ? ", and its saved workspace section at the chosen ϑ level (green)" : "") + ". Drag to orbit, wheel to zoom; choose a row of a table (or a point of the front) to show its design." }));
    const pick = el("select", { id: "design-select" });
    view.designs.forEach((d) => pick.appendChild(el("option", { value: d.key, text: d.label })));
    const level = el("select", { id: "level-select" });
    const bar = el("div", { class: "tbl-bar" }, [el("span", { text: "design" }), pick]);
    if (data.sections.length) {
      const rings = data.sections[0].rings_deg;
      rings.forEach((d, k) => level.appendChild(el("option", { value: String(k), text: `ϑ ≤ ${d}°` })));
      level.value = "0";
      bar.appendChild(el("span", { text: "workspace level" }));
      bar.appendChild(level);
    }
    const solidBox = el("input", { type: "checkbox", id: "solid-toggle" });
    solidBox.checked = true;
    if (view.solid) {
      bar.appendChild(el("label", {}, [solidBox, el("span", { text: ` workspace solid, ϑ ≤ ${view.solid.theta_deg}°` })]));
    }
    const caption = el("span", { class: "muted", id: "view-caption" });
    bar.appendChild(caption);
    s.appendChild(bar);
    const box = el("div", { id: "view3d" });
    s.appendChild(el("div", { class: "view-wrap" }, [box]));
    /* global THREE */
    const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(720, 480);
    renderer.domElement.id = "view3d-canvas";
    box.appendChild(renderer.domElement);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xfbfbfd);
    scene.add(new THREE.AmbientLight(0xffffff, 0.7));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(1, -2, 3);
    scene.add(sun);
    const camera = new THREE.PerspectiveCamera(40, 720 / 480, 0.1, 1e6);
    camera.up.set(0, 0, 1);
    const controls = new THREE.OrbitControls(camera, renderer.domElement);
    const draw = () => renderer.render(scene, camera);
    controls.addEventListener("change", draw);
    let group = null;
    const v3 = (p) => new THREE.Vector3(p[0], p[1], p[2]);
    function loop(points, color) {
      const c = points.reduce((a, p) => [a[0] + p[0] / points.length, a[1] + p[1] / points.length], [0, 0]);
      const sorted = points.slice().sort((a, b) => Math.atan2(a[1] - c[1], a[0] - c[0]) - Math.atan2(b[1] - c[1], b[0] - c[0]));
      const pos = [];
      sorted.forEach((p, i) => { const q = sorted[(i + 1) % sorted.length]; pos.push(...p, ...q); });
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
      return new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: color }));
    }
    function ordered(points) {
      const c = points.reduce((a, p) => [a[0] + p[0] / points.length, a[1] + p[1] / points.length, a[2] + p[2] / points.length], [0, 0, 0]);
      return { c: c, pts: points.slice().sort((a, b) => Math.atan2(a[1] - c[1], a[0] - c[0]) - Math.atan2(b[1] - c[1], b[0] - c[0])) };
    }
    function plate(points, color) {
      const o = ordered(points);
      const pos = [];
      o.pts.forEach((p, i) => { const q = o.pts[(i + 1) % o.pts.length]; pos.push(...o.c, ...p, ...q); });
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
      return new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: color, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false }));
    }
    function rod(a, b, r, color) {
      const A = v3(a), B = v3(b);
      const len = A.distanceTo(B);
      const m = new THREE.Mesh(new THREE.CylinderGeometry(r, r, len, 12), new THREE.MeshLambertMaterial({ color: color }));
      m.position.copy(A.clone().add(B).multiplyScalar(0.5));
      m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), B.clone().sub(A).normalize());
      return m;
    }
    function ball(p, r, color) {
      const m = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 12), new THREE.MeshLambertMaterial({ color: color }));
      m.position.copy(v3(p));
      return m;
    }
    function sectionMesh(sec, minLevel) {
      const nu = sec.u.length, nv = sec.v.length;
      const du = nu > 1 ? sec.u[1] - sec.u[0] : 1, dv = nv > 1 ? sec.v[1] - sec.v[0] : 1;
      const pos = [];
      const put = (a, b) => {
        if (sec.axis === "x") pos.push(sec.value, a, b);
        else if (sec.axis === "y") pos.push(a, sec.value, b);
        else pos.push(a, b, sec.value);
      };
      for (let i = 0; i < nu; i++) for (let j = 0; j < nv; j++) {
        if (sec.levels[i * nv + j] < minLevel) continue;
        const a0 = sec.u[i] - du / 2, a1 = sec.u[i] + du / 2, b0 = sec.v[j] - dv / 2, b1 = sec.v[j] + dv / 2;
        put(a0, b0); put(a1, b0); put(a1, b1); put(a0, b0); put(a1, b1); put(a0, b1);
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(pos, 3));
      return { mesh: new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: 0x2ca02c, transparent: true, opacity: 0.45, side: THREE.DoubleSide, depthWrite: false })), cells: pos.length / 18 };
    }
    let solidMesh = null;
    let framed = null;          // the design the camera was last set for
    function solid() {
      if (!solidMesh) {
        const g = new THREE.BufferGeometry();
        g.setAttribute("position", new THREE.Float32BufferAttribute(view.solid.positions, 3));
        g.setIndex(view.solid.triangles);
        g.computeVertexNormals();
        solidMesh = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: 0x3a9a3a, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false }));
        g.computeBoundingBox();
      }
      return solidMesh;
    }
    function show(key) {
      const d = view.designs.find((x) => x.key === key);
      if (!d) {
        caption.textContent = `no 3-D view of ${key}: the view holds ${view.designs.length} designs`;
        return;
      }
      pick.value = key;
      if (group) scene.remove(group);
      group = new THREE.Group();
      const all = d.base.concat(d.platform);
      const box3 = new THREE.Box3();
      all.forEach((p) => box3.expandByPoint(v3(p)));
      d.guideways.forEach((g) => { box3.expandByPoint(v3(g[0])); box3.expandByPoint(v3(g[1])); });
      const size = box3.getSize(new THREE.Vector3()).length() || 1;
      const r = size * 0.008;
      group.add(loop(d.base, 0x555555));
      group.add(loop(d.platform, 0x1f5fbf));
      group.add(plate(d.base, 0x888888));
      group.add(plate(d.platform, 0x1f5fbf));
      d.guideways.forEach((g) => group.add(rod(g[0], g[1], r * 0.6, 0x999999)));
      for (let i = 0; i < d.base.length; i++) {
        group.add(rod(d.base[i], d.platform[i], r, 0xe07b00));
        group.add(ball(d.base[i], r * 1.8, 0x555555));
        group.add(ball(d.platform[i], r * 1.8, 0x1f5fbf));
      }
      group.add(ball(d.tool, r * 2.2, 0xd62728));
      let note = `${d.label}`;
      const sec = data.sections.find((x) => x.key === key);
      if (sec) {
        const m = sectionMesh(sec, Number(level.value || 0));
        group.add(m.mesh);
        note += `; section ${sec.axis} = ${sec.value}: ${m.cells} cells at ϑ ≤ ${sec.rings_deg[Number(level.value || 0)]}°`;
        const at = (a, b) => (sec.axis === "x" ? [sec.value, a, b] : sec.axis === "y" ? [a, sec.value, b] : [a, b, sec.value]);
        box3.expandByPoint(v3(at(sec.u[0], sec.v[0])));
        box3.expandByPoint(v3(at(sec.u[sec.u.length - 1], sec.v[sec.v.length - 1])));
      } else if (data.sections.length) {
        note += "; no saved section for this design";
      }
      const hasSolid = view.solid && view.solid.key === key;
      if (hasSolid) {
        // The camera frames the solid whether it is shown or not, so that
        // the switch changes nothing but the solid.
        const m = solid();
        box3.union(m.geometry.boundingBox);
        if (solidBox.checked) group.add(m);
        const st = view.solid;
        note += `; workspace solid at ϑ ≤ ${st.theta_deg}°: V = ${text(st.volume)} ${view.length_unit}³ on a grid of step ${text(st.grid_step)}` +
          (!st.from_study ? " with the default workspace settings (the study has none)"
            : st.grid_step > st.study_grid_step ? ` (the study's grid step is ${text(st.study_grid_step)})` : "");
      } else if (view.solid) {
        note += hasSolid ? "" : `; the workspace solid is drawn for ${view.designs.find((x) => x.key === view.solid.key)?.label || view.solid.key} only`;
      }
      caption.textContent = note + ` (lengths in ${view.length_unit})`;
      scene.add(group);
      // What the scene holds, for the browser test.
      const drawn = group.children.find((c) => c === solidMesh);
      renderer.domElement.setAttribute("data-solid-triangles", drawn ? String(drawn.geometry.index.count / 3) : "0");
      if (key === framed) { draw(); return; }
      framed = key;
      const c = box3.getCenter(new THREE.Vector3());
      const span = box3.getSize(new THREE.Vector3()).length() || 1;
      controls.target.copy(c);
      camera.position.set(c.x + span * 1.1, c.y - span * 1.3, c.z + span * 0.8);
      camera.near = span / 1000; camera.far = span * 100;
      camera.updateProjectionMatrix();
      controls.update();
      draw();
    }
    pick.addEventListener("change", () => select(pick.value));
    level.addEventListener("change", () => show(pick.value));
    solidBox.addEventListener("change", () => show(pick.value));
    listeners.push(show);
    show(view.selected);
  }

  function select(key) {
    selectedKey = key;
    for (const f of listeners) f(key);
  }

  try {
    // The main plot, the 3-D view and the main table first; then the rest.
    if (data.plots.length) drawPlot(data.plots[0]);
    if (data.view) drawView(data.view);
    if (data.tables.length) drawTable(data.tables[0]);
    for (const p of data.plots.slice(1)) drawPlot(p);
    if (data.sections.length) drawSections(data.sections);
    if (data.pictures.length) drawPictures(data.pictures);
    for (const t of data.tables.slice(1)) drawTable(t);
    document.body.setAttribute("data-ready", "1");
  } catch (e) {
    console.error("report page: " + (e && e.stack ? e.stack : e));
    throw e;
  }
})();
