// AMR fleet dashboard: draws /api/site (static layers) and /api/live (SSE) onto one canvas
// and keeps the side panel in sync. Plain ES2020, no dependencies, works offline.
//
// The page is split into classic scripts that index.html loads in this order:
//   state.js   shared state, constants, small helpers, /api/site fetch, /api/live stream
//   view.js    view transform, fit, canvas input (zoom, pan, goal drag), resize
//   render.js  grid layers and canvas drawing
//   panel.js   side panel DOM: robots, regions, events, top bar
//   actions.js operator token, release and goal requests, robot selection
//   latency.js the latency recorder behind window.amrDashboard.latency()
//   main.js    window.amrDashboard and start-up
// They share one namespace, window.AMR: each file ends with Object.assign(AMR, {...}) of what
// it offers. A file takes what earlier files offer when it loads (const { S, ... } = AMR);
// functions of later files are called as AMR.name() at call time, once main.js has run.
'use strict';
(() => {
  const AMR = (window.AMR = {});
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
    // A holder restored from the journal is also "lost" until its pose is heard again, so
    // unconfirmed is asked first or it could never show.
    if (r.holder_unconfirmed) return 'unconfirmed';
    if (r.holder_lost) return 'lost';
    return 'held';
  }

  // ---------- /api/site ----------
  function applySite(site) {
    S.site = site;
    S.siteVersion = site.site_version;
    S.layers.map = AMR.buildLayer(site.map, AMR.mapLut);
    S.layers.keepout = AMR.buildLayer(site.keepout, AMR.keepoutLut);
    S.layers.lanes = AMR.buildLayer(site.lanes, AMR.laneLut);
    $('map-empty').hidden = !!site.map;
    const ops = !!site.operator_actions;
    $('ops').hidden = !ops;
    $('help-goal').hidden = !ops;
    if (!ops) AMR.selectRobot(null);
    AMR.maybeAutoFit();
    AMR.renderPanel();
    AMR.requestDraw();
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

  // ---------- /api/live ----------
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
    if (!S.site || !S.site.map) AMR.maybeAutoFit();
    AMR.renderPanel();
    AMR.requestDraw();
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

  Object.assign(AMR, { $, PALETTE, CAT_COLOR, REGION_STYLE, S, esc, fmtTime, setText, setAttr,
    stateCategory, regionStatus, fetchSite, connectLive });
})();
