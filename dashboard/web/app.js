// AMR fleet dashboard: draws /api/site (static layers) and /api/live (SSE) onto one canvas
// and keeps the side panel in sync. Plain ES2020, no dependencies, works offline.
'use strict';
(() => {
  const $ = (id) => document.getElementById(id);
  // Identity colours avoid the state colours (green, amber, red, grey) so the two never mix up.
  const PALETTE = ['#1f6feb', '#8e44ad', '#0aa5b8', '#d6336c', '#8c564b', '#3b3f9c',
    '#127a6a', '#b5651d', '#5c7cfa', '#a61e4d', '#6741d9', '#0b7285'];
  const CAT_COLOR = { driving: '#2fbf71', waiting: '#f0a400', failed: '#e5484d', idle: '#7d8fa3',
    unknown: '#b8c0c8', lost: '#a3a8ae' };
  const REGION_STYLE = {
    free: { stroke: '#1f9d55', fill: 'rgba(47,191,113,0.14)', dash: [], fg: '#fff' },
    held: { stroke: '#e69500', fill: 'rgba(240,164,0,0.22)', dash: [], fg: '#1b1f24' },
    unconfirmed: { stroke: '#e69500', fill: 'rgba(240,164,0,0.10)', dash: [7, 5], fg: '#1b1f24' },
    lost: { stroke: '#d62f35', fill: 'rgba(229,72,77,0.25)', dash: [], fg: '#fff' },
  };
  const TOKEN_KEY = 'amrDashboardToken';
  const LAT_KEEP = 5000;

  const S = {
    site: null, siteVersion: null, siteLoading: false, siteLastFetch: 0, siteRetry: null,
    layers: { map: null, keepout: null, lanes: null },
    live: null, robots: [], colors: new Map(), regionLive: new Map(),
    selected: null, view: { s: 40, tx: 0, ty: 0 }, userMovedView: false, fitKey: '',
    cssW: 0, cssH: 0, drawScheduled: false,
    lastStamp: new Map(), pendingPoses: new Map(),
    drag: null, lastGoal: null, eventsKey: '', ready: false, liveSeen: false,
  };

  // ---------- small helpers ----------
  const esc = (s) => String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
  const pad = (n, w = 2) => String(n).padStart(w, '0');
  function fmtTime(tNs) {
    const d = new Date(Number(tNs) / 1e6);
    if (isNaN(d.getTime())) return '--:--:--.---';
    return `${pad(d.getHours())}:${pad(d.getMinutes())}:${pad(d.getSeconds())}.${pad(d.getMilliseconds(), 3)}`;
  }
  // Touch the DOM only on change: the panel is refreshed up to 10x/s.
  const setText = (el, text) => { if (el.textContent !== text) el.textContent = text; };
  const setAttr = (el, name, value) => { if (el.getAttribute(name) !== value) el.setAttribute(name, value); };

  function stateCategory(robot) {
    if (robot.alive === false) return 'lost';
    const st = robot.status && robot.status.state;
    if (!st) return 'unknown';
    if (st.startsWith('waiting')) return 'waiting';
    if (st === 'failed' || st === 'stopped') return 'failed';
    if (st === 'idle') return 'idle';
    return 'driving'; // planning, driving, dwelling, recovering: the robot is working its mission
  }

  function regionStatus(id) {
    const r = S.regionLive.get(id);
    if (!r || !r.holder) return 'free';
    if (r.holder_lost) return 'lost';
    if (r.holder_unconfirmed) return 'unconfirmed';
    return 'held';
  }

  // ---------- view transform (world: x right, y up; screen: y down) ----------
  const w2s = (x, y) => [S.view.tx + x * S.view.s, S.view.ty - y * S.view.s];
  const s2w = (px, py) => [(px - S.view.tx) / S.view.s, (S.view.ty - py) / S.view.s];

  function worldBounds() {
    const m = S.site && S.site.map;
    if (m) return [m.origin[0], m.origin[1], m.origin[0] + m.width * m.resolution_m, m.origin[1] + m.height * m.resolution_m];
    const pts = [];
    for (const r of (S.site && S.site.regions) || []) pts.push(...(r.polygon || []));
    for (const r of S.robots) pts.push([r.x, r.y]);
    if (!pts.length) return [-5, -5, 5, 5];
    const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
    return [Math.min(...xs) - 2, Math.min(...ys) - 2, Math.max(...xs) + 2, Math.max(...ys) + 2];
  }

  function fitView() {
    if (!S.cssW || !S.cssH) return;
    const [x0, y0, x1, y1] = worldBounds();
    const w = Math.max(x1 - x0, 0.5), h = Math.max(y1 - y0, 0.5);
    const top = 40, availH = Math.max(50, S.cssH - 70); // keep clear of the legend and help overlays
    const s = Math.min(S.cssW / w, availH / h) * 0.96;
    S.view = { s, tx: S.cssW / 2 - ((x0 + x1) / 2) * s, ty: top + availH / 2 + ((y0 + y1) / 2) * s };
    requestDraw();
  }

  // Refit automatically only until the operator has zoomed/panned, and when the map extent changes.
  function maybeAutoFit() {
    // Without a map the bounds follow the robots; keying on them would refit on every move.
    const hasMap = !!(S.site && S.site.map);
    const key = hasMap ? `m${worldBounds().map((v) => v.toFixed(2)).join(',')}`
      : `n${((S.site && S.site.regions) || []).length},${S.robots.length > 0}`;
    if (key === S.fitKey) return;
    const hadMap = S.fitKey.startsWith('m');
    S.fitKey = key;
    if (!S.userMovedView || !hadMap) fitView();
  }

  // ---------- static layers: each grid rendered once into an offscreen canvas ----------
  function decodeCells(b64) {
    const bin = atob(b64 || ''), out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  // lut: 256 RGBA entries. Written as bytes and read back as Uint32 so it is endian-neutral.
  function buildLayer(grid, lutFn) {
    try { return gridToCanvas(grid, lutFn); } catch (e) { console.warn('bad grid layer:', e.message); return null; }
  }
  function gridToCanvas(grid, lutFn) {
    if (!grid || !grid.width || !grid.height) return null;
    const { width: W, height: H } = grid;
    const cells = decodeCells(grid.cells);
    if (cells.length < W * H) console.warn(`grid has ${cells.length} cells, expected ${W * H}`);
    const lut8 = new Uint8ClampedArray(256 * 4);
    for (let v = 0; v < 256; v++) lut8.set(lutFn(v), v * 4);
    const lut = new Uint32Array(lut8.buffer);
    const cv = document.createElement('canvas');
    cv.width = W; cv.height = H;
    const cx = cv.getContext('2d');
    const img = cx.createImageData(W, H);
    const px = new Uint32Array(img.data.buffer);
    // Grid row 0 is the bottom row; it is stored as image row 0 because the world
    // transform used for drawImage already flips y.
    const n = Math.min(cells.length, W * H);
    for (let i = 0; i < n; i++) px[i] = lut[cells[i]];
    cx.putImageData(img, 0, 0);
    return { canvas: cv, x: grid.origin[0], y: grid.origin[1], w: W * grid.resolution_m, h: H * grid.resolution_m };
  }

  const mapLut = (v) => {
    if (v === 0) return [255, 255, 255, 255];
    if (v === 255) return [160, 164, 170, 255];
    if (v === 254) return [38, 42, 48, 255];
    if (v === 253) return [105, 110, 118, 255];
    const g = Math.round(244 - v * 0.28); // graded cost: light to mid grey
    return [g, g, g, 255];
  };
  const keepoutLut = (v) => (v ? [255, 64, 160, 105] : [0, 0, 0, 0]);
  const laneLut = (v) => (v === 1 ? [40, 130, 255, 62] : [0, 0, 0, 0]);

  function applySite(site) {
    S.site = site;
    S.siteVersion = site.site_version;
    S.layers.map = buildLayer(site.map, mapLut);
    S.layers.keepout = buildLayer(site.keepout, keepoutLut);
    S.layers.lanes = buildLayer(site.lanes, laneLut);
    $('map-empty').hidden = !!site.map;
    const ops = !!site.operator_actions;
    $('ops').hidden = !ops;
    $('help-goal').hidden = !ops;
    if (!ops) selectRobot(null);
    maybeAutoFit();
    renderPanel();
    requestDraw();
  }

  const needSite = () => S.siteVersion === null || !!(S.live && S.live.site_version !== undefined && S.live.site_version !== S.siteVersion);

  async function fetchSite() {
    // Rate-limited (a live message with a newer site_version arrives up to 10x/s), with a
    // deferred retry so a change is not missed when live messages then stop.
    const now = Date.now();
    if (S.siteLoading) return;
    if (now - S.siteLastFetch < 1000) {
      if (!S.siteRetry) S.siteRetry = setTimeout(() => { S.siteRetry = null; if (needSite()) fetchSite(); }, 1000);
      return;
    }
    S.siteLoading = true; S.siteLastFetch = now;
    try {
      const res = await fetch('/api/site', { cache: 'no-store' });
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      applySite(await res.json());
    } catch (e) {
      console.warn('site fetch failed:', e.message);
      setTimeout(() => { if (needSite()) fetchSite(); }, 2000);
    } finally {
      S.siteLoading = false;
    }
  }

  // ---------- canvas rendering ----------
  const canvas = $('map');
  const ctx = canvas.getContext('2d');

  function requestDraw() {
    if (S.drawScheduled) return;
    S.drawScheduled = true;
    requestAnimationFrame(frame);
  }

  // Latency samples are taken here, right after the frame that shows the new poses.
  function frame() {
    S.drawScheduled = false;
    draw();
    recordLatency();
    if (!S.ready && S.site && S.live) S.ready = window.amrDashboard.ready = true;
  }

  // Only the grid images are drawn in world units; everything else in CSS pixels so that
  // line widths, text and markers keep their size at any zoom.
  function setWorldTransform() {
    const d = window.devicePixelRatio || 1, v = S.view;
    ctx.setTransform(d * v.s, 0, 0, -d * v.s, d * v.tx, d * v.ty);
  }
  const setScreenTransform = () => { const d = window.devicePixelRatio || 1; ctx.setTransform(d, 0, 0, d, 0, 0); };
  function tracePath(points, close) {
    ctx.beginPath();
    points.forEach(([x, y], i) => { const [px, py] = w2s(x, y); i ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    if (close) ctx.closePath();
  }

  function draw() {
    setScreenTransform();
    ctx.fillStyle = '#d9dde2';
    ctx.fillRect(0, 0, S.cssW, S.cssH);
    drawGridLayers();
    drawLaneArrows();
    drawRegions();
    drawPlans();
    drawRobots();
    drawGoalPreview();
  }

  function drawGridLayers() {
    setWorldTransform();
    ctx.imageSmoothingEnabled = false;
    for (const L of [S.layers.map, S.layers.lanes, S.layers.keepout]) if (L) ctx.drawImage(L.canvas, L.x, L.y, L.w, L.h);
  }

  function drawLaneArrows() {
    const arrows = S.site && S.site.lanes && S.site.lanes.arrows;
    if (!arrows || !arrows.length) return;
    setScreenTransform();
    const len = Math.min(14, Math.max(6, 0.35 * S.view.s));
    const cell = len * 1.6, taken = new Set(); // thin out arrows that would overlap on screen
    ctx.strokeStyle = 'rgba(20,90,200,0.85)'; ctx.fillStyle = ctx.strokeStyle; ctx.lineWidth = 1.5;
    ctx.beginPath();
    for (const [x, y, yaw] of arrows) {
      const [px, py] = w2s(x, y);
      if (px < -20 || py < -20 || px > S.cssW + 20 || py > S.cssH + 20) continue;
      const key = `${Math.floor(px / cell)},${Math.floor(py / cell)}`;
      if (taken.has(key)) continue;
      taken.add(key);
      const dx = Math.cos(yaw), dy = -Math.sin(yaw);
      const hx = px + dx * len / 2, hy = py + dy * len / 2;
      ctx.moveTo(px - dx * len / 2, py - dy * len / 2); ctx.lineTo(hx, hy);
      ctx.moveTo(hx - dx * 4 - dy * 3, hy - dy * 4 + dx * 3); ctx.lineTo(hx, hy);
      ctx.lineTo(hx - dx * 4 + dy * 3, hy - dy * 4 - dx * 3);
    }
    ctx.stroke();
  }

  // Labels are kept inside the canvas; `alt` is the x to right-align to when `px` overflows.
  function label(text, px, py, { bg = 'rgba(255,255,255,0.9)', fg = '#1b1f24', bold = false, align = 'left', alt = null } = {}) {
    ctx.font = `${bold ? '600 ' : ''}12px system-ui, sans-serif`;
    const w = ctx.measureText(text).width + 8;
    let x = align === 'center' ? px - w / 2 : px;
    if (x + w > S.cssW - 2 && alt !== null) x = alt - w;
    if (px >= 0 && px <= S.cssW && py >= 0 && py <= S.cssH) { // never pin labels of off-screen things
      x = Math.max(2, Math.min(x, S.cssW - w - 2));
      py = Math.max(11, Math.min(py, S.cssH - 10));
    }
    ctx.fillStyle = bg; ctx.fillRect(x, py - 9, w, 17);
    ctx.fillStyle = fg; ctx.textBaseline = 'middle'; ctx.fillText(text, x + 4, py);
  }

  function drawRegions() {
    const regions = (S.site && S.site.regions) || [];
    for (const reg of regions) {
      const poly = reg.polygon || [];
      if (poly.length < 2) continue;
      const status = regionStatus(reg.id), st = REGION_STYLE[status];
      setScreenTransform();
      tracePath(poly, true);
      ctx.fillStyle = st.fill; ctx.fill();
      ctx.setLineDash(st.dash); ctx.strokeStyle = st.stroke; ctx.lineWidth = 2.5; ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = st.stroke;
      for (const [x, y] of reg.wait_points || []) { const [px, py] = w2s(x, y); ctx.fillRect(px - 3, py - 3, 6, 6); }
      const xs = poly.map((p) => p[0]), ys = poly.map((p) => p[1]);
      const [lx, ly] = w2s(Math.max(...xs), Math.max(...ys)), [ax, ay] = w2s(Math.min(...xs), Math.min(...ys));
      if (Math.max(lx - ax, ay - ly) < 12) continue; // zoomed far out: labels would only pile up
      const r = S.regionLive.get(reg.id) || {};
      const q = (r.queue || []).join(', ');
      const text = `${reg.id}: ${r.holder || 'free'}${q ? ` | queue ${q}` : ''}`;
      label(text, lx + 4, ly + 2, { bg: st.stroke, fg: st.fg, bold: true, alt: ax - 4 });
    }
  }

  function drawPlans() {
    setScreenTransform();
    ctx.lineJoin = 'round'; ctx.lineWidth = 2.5;
    for (const r of S.robots) {
      if (!r.plan || r.plan.length < 2) continue;
      ctx.strokeStyle = r.alive === false ? '#9aa0a6' : S.colors.get(r.id);
      ctx.globalAlpha = 0.85;
      ctx.setLineDash(r.alive === false ? [4, 4] : []);
      tracePath(r.plan, false);
      ctx.stroke();
      const [ex, ey] = w2s(...r.plan[r.plan.length - 1]);
      ctx.setLineDash([]); ctx.beginPath(); ctx.arc(ex, ey, 4, 0, 2 * Math.PI); ctx.stroke();
    }
    ctx.globalAlpha = 1; ctx.setLineDash([]);
  }

  function drawRobots() {
    setScreenTransform();
    for (const r of S.robots) {
      if (!Number.isFinite(r.x) || !Number.isFinite(r.y)) continue;
      const cat = stateCategory(r), lost = cat === 'lost';
      const [px, py] = w2s(r.x, r.y);
      const rad = Math.max(5, (r.radius_m || 0.3) * S.view.s);
      if (r.id === S.selected) {
        ctx.beginPath(); ctx.arc(px, py, rad + 6, 0, 2 * Math.PI);
        ctx.strokeStyle = '#4aa3ff'; ctx.lineWidth = 3; ctx.stroke();
      }
      ctx.beginPath(); ctx.arc(px, py, rad, 0, 2 * Math.PI);
      ctx.fillStyle = CAT_COLOR[cat]; ctx.globalAlpha = lost ? 0.55 : 0.8; ctx.fill(); ctx.globalAlpha = 1;
      ctx.setLineDash(lost ? [4, 3] : []);
      ctx.strokeStyle = lost ? '#555' : S.colors.get(r.id); ctx.lineWidth = 3; ctx.stroke();
      ctx.setLineDash([]);
      const yaw = r.yaw || 0;
      ctx.beginPath(); ctx.moveTo(px, py);
      ctx.lineTo(px + Math.cos(yaw) * rad * 1.25, py - Math.sin(yaw) * rad * 1.25);
      ctx.strokeStyle = lost ? '#555' : '#11161c'; ctx.lineWidth = 2.5; ctx.stroke();
      let text = r.id;
      if (lost) text += ' LOST';
      else if (cat === 'waiting' && r.status.waiting_for) text += ` \u2192 ${r.status.waiting_for}`;
      else if (cat === 'failed') text += ` ${r.status.state}`;
      label(text, px, py - rad - 12, {
        align: 'center', bold: true, fg: '#fff',
        bg: lost ? '#6b7077' : cat === 'failed' ? '#c9363b' : S.colors.get(r.id),
      });
    }
    if (S.lastGoal && Date.now() - S.lastGoal.t < 4000) {
      const [gx, gy] = w2s(S.lastGoal.x, S.lastGoal.y);
      ctx.strokeStyle = '#4aa3ff'; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(gx - 7, gy - 7); ctx.lineTo(gx + 7, gy + 7); ctx.moveTo(gx + 7, gy - 7); ctx.lineTo(gx - 7, gy + 7); ctx.stroke();
    }
  }

  function drawGoalPreview() {
    const d = S.drag;
    if (!d || d.mode !== 'goal') return;
    setScreenTransform();
    const [ax, ay] = w2s(d.wx, d.wy);
    const robot = S.robots.find((r) => r.id === S.selected);
    const rad = Math.max(5, ((robot && robot.radius_m) || 0.3) * S.view.s);
    ctx.setLineDash([5, 4]); ctx.strokeStyle = '#4aa3ff'; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(ax, ay, rad, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
    const yaw = goalYaw(d);
    const ex = ax + Math.cos(yaw) * rad * 1.6, ey = ay - Math.sin(yaw) * rad * 1.6;
    ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(ex, ey); ctx.lineWidth = 3; ctx.stroke();
  }

  // ---------- latency: recorded right after the frame that shows a new pose ----------
  const lat = { e2e: [], rx: [], e2eI: 0, rxI: 0 };
  function pushSample(arr, idxKey, v) {
    if (arr.length < LAT_KEEP) arr.push(v);
    else { arr[lat[idxKey]] = v; lat[idxKey] = (lat[idxKey] + 1) % LAT_KEEP; }
  }
  function recordLatency() {
    if (!S.pendingPoses.size) return;
    const now = Date.now();
    for (const p of S.pendingPoses.values()) {
      const e2e = now - p.stamp / 1e6;
      // Simulated clocks produce stamps far from wall time: those are not latencies.
      if (e2e >= -5 && e2e <= 60000) pushSample(lat.e2e, 'e2eI', e2e);
      if (p.rx > 0) pushSample(lat.rx, 'rxI', now - p.rx / 1e6);
    }
    S.pendingPoses.clear();
  }
  function percentile(sorted, p) {
    if (!sorted.length) return null;
    return sorted[Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1))];
  }
  function latency() {
    const a = [...lat.e2e].sort((x, y) => x - y), b = [...lat.rx].sort((x, y) => x - y);
    return { count: a.length, p50_ms: percentile(a, 50), p99_ms: percentile(a, 99),
      rx_count: b.length, rx_p50_ms: percentile(b, 50), rx_p99_ms: percentile(b, 99) };
  }

  // ---------- live data ----------
  function handleLive(msg) {
    S.live = msg;
    if (msg.site_version !== undefined && msg.site_version !== S.siteVersion) fetchSite();
    const robots = Array.isArray(msg.robots) ? msg.robots.filter((r) => r && r.id) : [];
    robots.sort((a, b) => (a.id < b.id ? -1 : a.id > b.id ? 1 : 0));
    S.robots = robots;
    S.colors = new Map(robots.map((r, i) => [r.id, PALETTE[i % PALETTE.length]]));
    S.regionLive = new Map((msg.regions || []).filter((r) => r && r.id).map((r) => [r.id, r]));
    // The first message only sets the baseline: a stale pose (a lost robot) is not a new one.
    const baseline = !S.liveSeen;
    S.liveSeen = true;
    for (const r of robots) {
      const stamp = r.pose_stamp_ns;
      if (stamp == null || stamp === S.lastStamp.get(r.id)) continue;
      S.lastStamp.set(r.id, stamp);
      if (!baseline) S.pendingPoses.set(r.id, { stamp: Number(stamp), rx: Number(r.pose_rx_ns) || 0 });
    }
    if (!S.site || !S.site.map) maybeAutoFit();
    renderPanel();
    requestDraw();
  }

  function setConnection(live) {
    $('connection').className = live ? 'live' : 'reconnecting';
    setText($('connection'), live ? 'live' : 'reconnecting');
  }

  function connectLive() {
    const es = new EventSource('/api/live');
    const onMsg = (ev) => {
      setConnection(true);
      let msg;
      try { msg = JSON.parse(ev.data); } catch (e) { return console.warn('bad live message', e); }
      handleLive(msg);
    };
    es.addEventListener('live', onMsg);
    es.onmessage = onMsg; // unnamed events too, in case the server omits "event: live"
    es.onopen = () => setConnection(true);
    es.onerror = () => {
      setConnection(false);
      // EventSource gives up for good on HTTP errors or a wrong content type: start over.
      if (es.readyState === EventSource.CLOSED) setTimeout(connectLive, 2000);
    };
  }

  // ---------- side panel ----------
  const ROBOT_TEMPLATE = `
    <div class="head"><span class="dot" data-f="dot"></span><span class="id" data-f="id"></span>
      <span class="lost-tag" data-f="lost" hidden>LOST</span><span class="state" data-f="state"></span>
      <span class="wait" data-f="wait"></span><span class="step" data-f="step"></span></div>
    <div class="row">loc <b data-f="loc"></b> <b class="warn" data-f="unc" hidden>UNCERTAIN</b>
      &middot; &sigma;xy <b data-f="std"></b> &middot; expl <b data-f="expl"></b> &middot; v <b data-f="v"></b></div>
    <div class="row">safety <b data-f="safety"></b> &middot; stop <b data-f="stop"></b></div>
    <div class="faults" data-f="faults" hidden></div>
    <div class="problem" data-f="problem" hidden></div>`;

  function makeItem(cls, html, id) {
    const el = document.createElement('div');
    el.className = cls;
    el.innerHTML = html;
    el.dataset.id = id;
    el._f = {};
    for (const n of el.querySelectorAll('[data-f]')) el._f[n.dataset.f] = n;
    return el;
  }
  const robotElement = (id) => makeItem('robot', ROBOT_TEMPLATE, id);
  const regionElement = (id) => makeItem('region', '<span class="id"></span><span class="st"></span><span class="info"></span>', id);

  // Elements are kept and patched in place so clicks are never lost to a re-render.
  function syncList(container, items, make, update) {
    const existing = new Map([...container.children].map((c) => [c.dataset.id, c]));
    items.forEach((item, i) => {
      const el = existing.get(item.id) || make(item.id);
      existing.delete(item.id);
      update(el, item);
      if (container.children[i] !== el) container.insertBefore(el, container.children[i] || null);
    });
    for (const el of existing.values()) el.remove();
  }

  function updateRobot(el, r) {
    const s = r.status || {}, f = el._f, cat = stateCategory(r);
    const state = s.state || 'unknown', known = !!r.status;
    el.className = `robot cat-${cat}${r.id === S.selected ? ' selected' : ''}`;
    setAttr(el, 'data-state', state);
    setAttr(el, 'data-waiting-for', s.waiting_for || '');
    setAttr(el, 'data-alive', String(r.alive !== false));
    f.dot.style.background = S.colors.get(r.id);
    setText(f.id, r.id);
    f.lost.hidden = r.alive !== false;
    setText(f.state, state);
    setText(f.wait, s.waiting_for ? `\u2192 ${s.waiting_for}` : '');
    setText(f.step, s.steps ? `step ${s.step}/${s.steps}${s.mission_done ? ' done' : ''}` : '');
    setText(f.loc, !known ? '?' : s.localized ? 'ok' : 'NOT localized');
    f.loc.className = known && !s.localized ? 'bad' : '';
    f.unc.hidden = !s.loc_uncertain;
    setText(f.std, Number.isFinite(s.loc_std_xy_m) ? `${(s.loc_std_xy_m * 100).toFixed(1)} cm` : '?');
    setText(f.expl, Number.isFinite(s.loc_explained) ? `${Math.round(s.loc_explained * 100)}%` : '?');
    setText(f.v, Number.isFinite(s.v_mps) ? `${s.v_mps.toFixed(2)} m/s` : '?');
    setText(f.safety, s.safety || '?');
    f.safety.className = s.safety === 'fault' ? 'bad' : s.safety === 'stopping' || s.safety === 'booting' ? 'warn' : '';
    setText(f.stop, s.stop_reason || '?');
    f.stop.className = s.stop_reason && s.stop_reason !== 'none' ? 'bad' : '';
    f.faults.hidden = !s.faults;
    setText(f.faults, s.faults ? `faults: ${s.faults}` : '');
    f.problem.hidden = !s.last_problem;
    setText(f.problem, s.last_problem ? `last problem: ${s.last_problem}` : '');
  }

  function updateRegion(el, reg) {
    const status = regionStatus(reg.id), live = S.regionLive.get(reg.id) || {};
    const holder = status === 'free' ? '' : live.holder;
    const queue = (live.queue || []).filter(Boolean);
    setAttr(el, 'data-holder', holder);
    setAttr(el, 'data-queue', queue.join(','));
    setAttr(el, 'data-status', status);
    const [idEl, stEl, infoEl] = el.children;
    setText(idEl, reg.id);
    setText(stEl, status === 'lost' ? 'holder lost' : status);
    const html = `${holder ? `holder <b>${esc(holder)}</b>` : ''}${queue.length ? `${holder ? ' | ' : ''}queue <b>${esc(queue.join(', '))}</b>` : ''}`;
    if (infoEl.innerHTML !== html) infoEl.innerHTML = html;
    const wantButton = status === 'lost' && !!(S.site && S.site.operator_actions);
    const btn = el.querySelector('button.release');
    if (wantButton && !btn) {
      el.insertAdjacentHTML('beforeend', `<button class="release" type="button" data-region="${esc(reg.id)}" title="Release from its lost holder">Release</button>`);
    } else if (!wantButton && btn) btn.remove();
  }

  function renderEvents(events) {
    const last = events[events.length - 1];
    const key = `${events.length}|${last ? `${last.t_ns}|${last.text}` : ''}`;
    if (key === S.eventsKey) return;
    S.eventsKey = key;
    let html = '';
    for (let i = events.length - 1; i >= 0; i--) {
      const e = events[i] || {};
      const text = e.text || [e.kind, e.robot, e.region].filter(Boolean).join(' ');
      html += `<div class="event k-${esc(e.kind || '')}"><span class="t">${fmtTime(e.t_ns)}</span><span class="x">${esc(text)}</span></div>`;
    }
    $('event-list').innerHTML = html;
  }

  function renderPanel() {
    const live = S.live || {};
    setText($('robot-count'), String(S.robots.length));
    syncList($('robot-list'), S.robots, robotElement, updateRobot);
    const regions = ((S.site && S.site.regions) || []).filter((r) => r && r.id).slice();
    for (const id of S.regionLive.keys()) if (!regions.some((r) => r.id === id)) regions.push({ id });
    syncList($('region-list'), regions, regionElement, updateRegion);
    renderEvents(Array.isArray(live.events) ? live.events : []);
    const srv = $('server');
    const present = live.server ? !!live.server.present : null;
    srv.className = present === null ? 'unknown' : present ? 'present' : 'absent';
    setText(srv, present === null ? 'server ?' : present ? 'server present' : 'server ABSENT');
    const lag = live.sent_ns ? Math.round(Date.now() - live.sent_ns / 1e6) : null;
    setText($('site-info'), `site v${S.siteVersion ?? '?'} \u00b7 seq ${live.seq ?? '-'}${lag !== null ? ` \u00b7 lag ${lag} ms` : ''}`);
  }

  // ---------- operator actions ----------
  function showResult(ok, text) {
    $('action-result').className = ok ? 'ok' : 'err';
    $('action-result').textContent = `${fmtTime(Date.now() * 1e6)} ${text}`;
  }

  async function postAction(path, body) {
    const token = $('token').value.trim();
    try {
      const headers = { 'Content-Type': 'application/json', Authorization: `Bearer ${token}` };
      const res = await fetch(path, { method: 'POST', headers, body: JSON.stringify(body) });
      let data = null;
      try { data = await res.json(); } catch (_) { /* non-JSON error page */ }
      const ok = res.ok && (!data || data.ok !== false);
      const text = (data && (ok ? data.message : data.error)) || `HTTP ${res.status} ${res.statusText}`;
      showResult(ok, `${path.replace('/api/', '')}: ${ok ? text || 'ok' : text}`);
    } catch (e) {
      showResult(false, `${path}: ${e.message}`);
    }
  }

  function selectRobot(id) {
    S.selected = id;
    for (const el of $('robot-list').children) el.classList.toggle('selected', el.dataset.id === id);
    canvas.classList.toggle('goal', goalMode());
    setText($('goal-hint'), id ? `Goal for ${id}: click the map (drag to set heading). Esc cancels.` : 'Select a robot below, then click the map to send a goal.');
    requestDraw();
  }
  const goalMode = () => !!(S.selected && S.site && S.site.operator_actions);

  function goalYaw(d) {
    const dx = d.cx - d.wx, dy = d.cy - d.wy;
    if (Math.hypot(dx, dy) > 0.2) return Math.atan2(dy, dx);
    const r = S.robots.find((x) => x.id === S.selected);
    return r && Number.isFinite(r.yaw) ? r.yaw : 0;
  }

  function setupActions() {
    const tok = $('token');
    tok.value = sessionStorage.getItem(TOKEN_KEY) || '';
    tok.addEventListener('input', () => sessionStorage.setItem(TOKEN_KEY, tok.value));
    $('robot-list').addEventListener('click', (ev) => {
      const el = ev.target.closest('.robot');
      if (el) selectRobot(S.selected === el.dataset.id ? null : el.dataset.id);
    });
    $('region-list').addEventListener('click', (ev) => {
      const btn = ev.target.closest('button.release');
      if (btn) postAction('/api/release', { region: btn.dataset.region });
    });
    window.addEventListener('keydown', (ev) => { if (ev.key === 'Escape') { S.drag = null; selectRobot(null); } });
  }

  // ---------- pan / zoom / goal input ----------
  function setupInput() {
    const pos = (ev) => { const b = canvas.getBoundingClientRect(); return [ev.clientX - b.left, ev.clientY - b.top]; };
    canvas.addEventListener('wheel', (ev) => {
      ev.preventDefault();
      const [mx, my] = pos(ev), [wx, wy] = s2w(mx, my);
      const f = Math.exp(-ev.deltaY * (ev.deltaMode === 1 ? 0.05 : 0.0015));
      const s = Math.min(5000, Math.max(0.5, S.view.s * f));
      S.view = { s, tx: mx - wx * s, ty: my + wy * s };
      S.userMovedView = true;
      requestDraw();
    }, { passive: false });
    canvas.addEventListener('contextmenu', (ev) => ev.preventDefault());
    canvas.addEventListener('pointerdown', (ev) => {
      const [mx, my] = pos(ev), [wx, wy] = s2w(mx, my);
      const mode = ev.button === 0 && goalMode() ? 'goal' : 'pan';
      S.drag = { mode, id: ev.pointerId, lx: mx, ly: my, wx, wy, cx: wx, cy: wy };
      canvas.setPointerCapture(ev.pointerId);
      if (mode === 'pan') canvas.classList.add('panning');
      ev.preventDefault();
    });
    canvas.addEventListener('pointermove', (ev) => {
      const d = S.drag;
      if (!d || d.id !== ev.pointerId) return;
      const [mx, my] = pos(ev);
      if (d.mode === 'goal') [d.cx, d.cy] = s2w(mx, my);
      else { S.view.tx += mx - d.lx; S.view.ty += my - d.ly; d.lx = mx; d.ly = my; S.userMovedView = true; }
      requestDraw();
    });
    const end = (ev, cancelled) => {
      const d = S.drag;
      if (!d || d.id !== ev.pointerId) return;
      S.drag = null;
      canvas.classList.remove('panning');
      if (d.mode === 'goal' && !cancelled && S.selected) {
        const round = (v, k) => Math.round(v * k) / k;
        const goal = { robot: S.selected, x: round(d.wx, 1000), y: round(d.wy, 1000), yaw: round(goalYaw(d), 10000) };
        S.lastGoal = { x: goal.x, y: goal.y, t: Date.now() };
        setTimeout(requestDraw, 4100); // clear the marker even when no live data arrives
        postAction('/api/goal', goal);
      }
      requestDraw();
    };
    canvas.addEventListener('pointerup', (ev) => end(ev, false));
    canvas.addEventListener('pointercancel', (ev) => end(ev, true));
    const refit = () => { S.userMovedView = false; fitView(); };
    canvas.addEventListener('dblclick', () => { if (!goalMode()) refit(); });
    $('fit').addEventListener('click', refit);

    new ResizeObserver(() => {
      const wrap = $('map-wrap'), d = window.devicePixelRatio || 1;
      const first = !S.cssW;
      S.cssW = wrap.clientWidth; S.cssH = wrap.clientHeight;
      canvas.width = Math.max(1, Math.round(S.cssW * d)); canvas.height = Math.max(1, Math.round(S.cssH * d));
      if (first || !S.userMovedView) fitView(); else requestDraw();
    }).observe($('map-wrap'));
  }

  // ---------- start ----------
  window.amrDashboard = { latency, robots: () => (S.live && Array.isArray(S.live.robots) ? S.live.robots : []), ready: false };
  setupActions();
  setupInput();
  fetchSite();
  connectLive();
  requestDraw();
})();
