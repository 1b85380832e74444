// The formation page: draws a run from window.BPE_DATA (formation.html of a finished run) or,
// served by bpe-monitor --dashboard, from /api/state and then the Server-Sent Events of
// /api/events (each one what changed since the previous). three.js projects the scene (an
// orthographic camera in 2-D, a perspective one turned by dragging in 3-D) onto a 2-D canvas,
// so that the page needs no WebGL; Chart.js draws the error curves on a log axis.
(function () {
  'use strict';
  const run = { series: { t: [], err_p: [], err_v: [], track_p: [], track_v: [], agents: [] },
                pos: { t: [], s: [] }, head: {}, updates: 0, prevLinks: {}, recent: {} };
  const $ = (id) => document.getElementById(id);
  const fmt = (x, k) => (x === null || x === undefined) ? '-' : Number(x).toPrecision(k || 3);

  function merge(msg) {
    for (const key of ['settings', 'n', 'd', 'leader', 'edges', 'pe', 'pe_level_load',
                       'bpe_level_load', 'pe_threshold', 'faults']) {
      if (msg[key] !== undefined) run[key] = msg[key];
    }
    const s = msg.series;
    if (s) {
      for (const k of ['t', 'err_p', 'err_v', 'track_p', 'track_v', 'agents']) {
        run.series[k].length = Math.min(run.series[k].length, s.from);
        run.series[k].push(...s[k]);
      }
    }
    const p = msg.positions;
    if (p) {
      run.pos.t.length = Math.min(run.pos.t.length, p.from);
      run.pos.s.length = Math.min(run.pos.s.length, p.from);
      run.pos.t.push(...p.t);
      run.pos.s.push(...p.s);
    }
    if (msg.head) {
      // Recent delivery per link: the change since the previous head.
      for (const l of msg.head.links || []) {
        const key = l.to + '<' + l.from, prev = run.prevLinks[key];
        if (prev && l.received > prev.received) {
          run.recent[key] = (l.delivered - prev.delivered) / (l.received - prev.received);
        } else if (!prev && l.received > 0) {
          run.recent[key] = l.delivered / l.received;
        }
        run.prevLinks[key] = l;
      }
      run.head = msg.head;
    }
    run.updates += 1;
    document.body.dataset.updates = String(run.updates);
  }

  // ---- the scene
  let camera = null, yaw = 0.6, pitch = 0.5, sliderFollows = true;
  function bounds() {
    const d = run.d, n = run.n, lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const s of run.pos.s) {
      for (let k = 0; k < 3 * n * d; ++k) {
        const c = k % d, x = s[k];
        if (x === null || !isFinite(x) || Math.abs(x) > 1e6) continue;
        lo[c] = Math.min(lo[c], x); hi[c] = Math.max(hi[c], x);
      }
    }
    for (let c = d; c < 3; ++c) { lo[c] = 0; hi[c] = 0; }
    return { lo, hi };
  }
  function vec(s, which, i) {
    const d = run.d, o = which * run.n * d + i * d;
    return new THREE.Vector3(s[o], s[o + 1], d === 3 ? s[o + 2] : 0);
  }
  function edgeColour(k) {
    const [i, j] = run.edges[k];
    // The worst recent delivery of the edge's two neighbour links.
    let worst = 1;
    for (const key of [(i + 1) + '<' + (j + 1), (j + 1) + '<' + (i + 1)]) {
      if (run.recent[key] !== undefined) worst = Math.min(worst, run.recent[key]);
    }
    if (worst < 0.9) return '#c62828';
    const online = (run.head.excitation || {}).edges;
    if (online && online[k] !== undefined && online[k] !== null) {
      return online[k] >= run.pe_threshold ? '#2e7d32' : '#9e9e9e';
    }
    return run.pe[k] ? '#2e7d32' : '#9e9e9e';
  }
  function drawScene() {
    const canvas = $('scene'), g = canvas.getContext('2d');
    const W = canvas.width, H = canvas.height;
    g.clearRect(0, 0, W, H);
    if (!run.pos.s.length) return;
    const { lo, hi } = bounds();
    const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
    const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-6) * 0.6;
    if (run.d === 2) {
      const a = W / H;
      camera = new THREE.OrthographicCamera(-span * a, span * a, span, -span, -10, 10);
      camera.position.set(centre.x, centre.y, 1);
      camera.lookAt(centre.x, centre.y, 0);
    } else {
      camera = new THREE.PerspectiveCamera(40, W / H, span * 0.01, span * 100);
      const r = span * 3.2;
      camera.up.set(0, 0, 1);
      camera.position.set(centre.x + r * Math.cos(pitch) * Math.cos(yaw),
                          centre.y + r * Math.cos(pitch) * Math.sin(yaw), centre.z + r * Math.sin(pitch));
      camera.lookAt(centre);
    }
    camera.updateMatrixWorld();
    camera.updateProjectionMatrix();
    const px = (v) => { const q = v.clone().project(camera); return [(q.x + 1) / 2 * W, (1 - q.y) / 2 * H]; };
    const slider = $('time');
    const at = Math.min(Number(slider.value), run.pos.s.length - 1);
    const now = run.pos.s[at], tnow = run.pos.t[at];
    const trail = Number($('trail').value) || 0;
    g.lineWidth = 1;
    // trails of the last seconds: true (blue) and estimated (orange)
    for (let i = 0; i < run.n; ++i) {
      for (const [which, colour] of [[0, 'rgba(21,101,192,0.45)'], [1, 'rgba(230,81,0,0.45)'], [2, 'rgba(117,117,117,0.35)']]) {
        g.strokeStyle = colour; g.beginPath();
        let first = true;
        for (let k = at; k >= 0 && run.pos.t[k] >= tnow - trail; --k) {
          const [x, y] = px(vec(run.pos.s[k], which, i));
          if (first) g.moveTo(x, y); else g.lineTo(x, y);
          first = false;
        }
        g.stroke();
      }
    }
    g.lineWidth = 2.5;
    run.edges.forEach((e, k) => {
      const [a, b] = [px(vec(now, 0, e[0])), px(vec(now, 0, e[1]))];
      g.strokeStyle = edgeColour(k); g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
    });
    let drawn = 0;
    const lost = new Set(((run.head.processes) || []).filter((p) => p.lost).map((p) => p.id));
    for (let i = 0; i < run.n; ++i) {
      const [dx, dy] = px(vec(now, 2, i));
      g.strokeStyle = '#757575'; g.lineWidth = 1.5; g.beginPath();
      g.moveTo(dx - 6, dy); g.lineTo(dx + 6, dy); g.moveTo(dx, dy - 6); g.lineTo(dx, dy + 6); g.stroke();
      const [ex, ey] = px(vec(now, 1, i));
      g.strokeStyle = '#e65100'; g.lineWidth = 2; g.beginPath(); g.arc(ex, ey, 7, 0, 2 * Math.PI); g.stroke();
      const [tx, ty] = px(vec(now, 0, i));
      g.fillStyle = lost.has(i + 1) ? '#c62828' : '#1565c0';
      g.beginPath(); g.arc(tx, ty, i === run.leader ? 6 : 4.5, 0, 2 * Math.PI); g.fill();
      g.fillStyle = '#222'; g.font = '12px sans-serif';
      g.fillText(String(i + 1) + (i === run.leader ? ' (leader)' : ''), tx + 7, ty - 7);
      ++drawn;
    }
    g.fillStyle = '#555'; g.fillText('t = ' + fmt(tnow, 4) + ' s' + (run.d === 3 ? '   (drag to turn)' : ''), 8, H - 8);
    $('vehicles').dataset.count = String(drawn);
    $('vehicles').textContent = '(' + drawn + ' vehicles, ' + run.edges.length + ' edges, d = ' + run.d + ')';
  }

  // ---- the curves
  let chart = null, chartAgent = '';
  const faultShading = {
    id: 'faults',
    beforeDatasetsDraw(c) {
      const x = c.scales.x, area = c.chartArea, g = c.ctx;
      g.save();
      for (const f of run.faults || []) {
        const a = Math.max(x.getPixelForValue(f.from), area.left), b = Math.min(x.getPixelForValue(f.until), area.right);
        if (b <= a) continue;
        g.fillStyle = 'rgba(244,199,195,0.5)'; g.fillRect(a, area.top, b - a, area.bottom - area.top);
        g.fillStyle = '#b71c1c'; g.font = '10px sans-serif'; g.fillText(f.kind, a + 2, area.top + 10);
      }
      g.restore();
    },
  };
  function points(ys) {
    const out = [], t = run.series.t;
    for (let k = 0; k < t.length; ++k) if (ys[k] > 0) out.push({ x: t[k], y: ys[k] });
    return out;
  }
  function drawCurves() {
    const s = run.series, sel = $('agent').value;
    let sets;
    if (sel === '') {
      sets = [['|δp|', s.err_p, '#1565c0'], ['|δv|', s.err_v, '#e65100']];
      if (run.settings && run.settings.motion === 'controlled') {
        sets.push(['|p - p*|', s.track_p, '#2e7d32'], ['|v - v*|', s.track_v, '#6a1b9a']);
      }
    } else {
      const i = Number(sel);
      sets = [['|δp| vehicle ' + (i + 1), s.agents.map((a) => a[i]), '#1565c0'], ['|δp| all', s.err_p, '#9e9e9e']];
    }
    const datasets = sets.map(([label, ys, colour]) => ({ label, data: points(ys), borderColor: colour,
      backgroundColor: colour, borderWidth: 1.5, pointRadius: 0, fill: false }));
    if (!chart || chartAgent !== sel) {
      if (chart) chart.destroy();
      chartAgent = sel;
      chart = new Chart($('curve').getContext('2d'), {
        type: 'line', data: { datasets }, plugins: [faultShading],
        options: { animation: false, responsive: true, maintainAspectRatio: false, parsing: false,
          normalized: true, scales: { x: { type: 'linear', min: 0, max: run.settings.duration, title: { display: true, text: 't (s)' } },
                    y: { type: 'logarithmic' } } },
      });
    } else {
      chart.data.datasets.forEach((d, k) => { d.data = datasets[k].data; });
      chart.update('none');
    }
    $('curve').dataset.points = String(datasets[0].data.length);
  }

  // ---- the tables
  function rows(id, list) {
    const body = $(id).tBodies[0];
    body.innerHTML = list.map((r) => '<tr>' + r.map((c) => '<td' + (String(c).startsWith('!') ? ' class="bad">' + String(c).slice(1) : '>' + c) + '</td>').join('') + '</tr>').join('');
  }
  function drawTables() {
    const h = run.head;
    rows('links', (h.links || []).map((l) => {
      const r = run.recent[l.to + '<' + l.from];
      const pct = r === undefined ? '-' : (r < 0.9 ? '!' : '') + (100 * r).toFixed(1);
      return [l.to, l.from, l.delivered, l.received, l.dropped, l.rejected, pct,
        fmt(1000 * l.latency_p50), fmt(1000 * l.latency_p99), fmt(1000 * l.aoi_mean)];
    }));
    rows('processes', (h.processes || []).map((p) => [p.id, p.role, p.state === 'failed' ? '!failed' : p.state, p.tick,
      p.overruns, p.lost ? '!lost' : 'no', p.losses > 0 ? '!' + p.losses : 0]));
    rows('rejects', Object.entries(h.rejects || {}).map(([k, v]) => [k, v]));
    const ex = h.excitation || {};
    rows('excitation', (run.edges || []).map((e, k) => [(e[0] + 1) + '-' + (e[1] + 1), run.pe[k] ? 'yes' : 'no',
      fmt(run.pe_level_load[k]), ex.edges && ex.edges[k] !== undefined && ex.edges[k] !== null
        ? (ex.edges[k] < run.pe_threshold && run.pe[k] ? '!' : '') + fmt(ex.edges[k]) : '-']));
    $('bpe').textContent = 'BPE level at load ' + fmt(run.bpe_level_load) +
      (ex.bpe !== undefined && ex.bpe !== null ? ', online ' + fmt(ex.bpe) : '');
    $('events').textContent = (h.events || []).map((e) => 'vehicle ' + e.agent + ' ' + e.event + ' at ' + fmt(e.t, 4) + ' s').join('; ') || 'none';
    $('warnings').textContent = (h.warnings || []).length ? 'Warnings: ' + h.warnings.join('; ') : '';
    const st = run.settings || {};
    $('name').textContent = st.scenario || 'bpe';
    $('settings').textContent = ['seed ' + st.seed, st.mode || st.producer, st.time_model, st.rate_hz + ' Hz',
      st.observer, st.motion, 'noise ' + (st.noise ? 'on' : 'off')].filter((x) => x).join(' · ');
    const pr = h.progress || {}, t = pr.t || 0;
    $('progress').firstElementChild.style.width = (100 * Math.min(1, t / st.duration)) + '%';
    $('clock').textContent = fmt(t, 4) + ' / ' + st.duration + ' s';
    $('status').textContent = pr.finished ? 'finished' : 'running';
    $('outputs').textContent = pr.outputs ? 'outputs: ' + pr.outputs : '';
    const sel = $('agent');
    if (sel.options.length === 1 && run.series.agents.length) {
      for (let i = 0; i < run.n; ++i) sel.add(new Option('vehicle ' + (i + 1), String(i)));
    }
  }

  function draw() {
    const slider = $('time'), last = Math.max(0, run.pos.s.length - 1);
    slider.max = String(last);
    if (sliderFollows) slider.value = String(last);
    drawScene(); drawCurves(); drawTables();
  }

  function start() {
    $('time').addEventListener('input', () => { sliderFollows = Number($('time').value) >= Number($('time').max); drawScene(); });
    $('trail').addEventListener('input', drawScene);
    $('agent').addEventListener('change', drawCurves);
    let drag = null;
    $('scene').addEventListener('mousedown', (e) => { drag = [e.clientX, e.clientY]; });
    window.addEventListener('mouseup', () => { drag = null; });
    window.addEventListener('mousemove', (e) => {
      if (!drag || run.d !== 3) return;
      yaw -= (e.clientX - drag[0]) * 0.01;
      pitch = Math.max(-1.5, Math.min(1.5, pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY]; drawScene();
    });
    if (window.BPE_DATA) {
      merge(window.BPE_DATA); draw();
      return;
    }
    // A snapshot (?once): the run so far from /api/state, no live updates (a page that ends
    // loading, for a screenshot or a headless browser).
    if (new URLSearchParams(location.search).has('once')) {
      fetch('/api/state').then((r) => r.json()).then((j) => { merge(j); draw(); });
      return;
    }
    // Live: the events carry the whole run first, then what changed.
    const es = new EventSource('/api/events');
    es.onmessage = (e) => {
      merge(JSON.parse(e.data)); draw();
      // The run is over: its final state stays on the page.
      if (run.head.progress && run.head.progress.finished) es.close();
    };
    es.onerror = () => { $('status').textContent = run.head.progress && run.head.progress.finished ? 'finished (server gone)' : 'disconnected, retrying'; };
  }
  start();
})();
