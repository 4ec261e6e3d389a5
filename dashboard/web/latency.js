// The latency recorder behind window.amrDashboard.latency() (docs/dashboard.md, "Update
// latency"): for each pose that changed in a live message (AMR.S.pendingPoses, filled by
// state.js), sampled by render.js right after the frame that draws it, Date.now() minus the
// pose stamp (end to end) and minus the dashboard's receipt time. The newest LAT_KEEP of each.
'use strict';
(() => {
  const { S } = AMR;
  const LAT_KEEP = 5000;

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

  Object.assign(AMR, { recordLatency, latency });
})();
