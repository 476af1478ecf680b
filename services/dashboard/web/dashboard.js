// dashboard.js: the fleet page and the actuator page of phm-dashboard. Each page opens one
// Server-Sent-Events stream (/events): its first event is a snapshot of everything the dashboard
// holds (the fleet table, and on an actuator page that actuator's whole bounded history), and every
// later event is the update of one sample. EventSource reconnects by itself and gets a new snapshot.
'use strict';

const fmt = (v, digits) => (v === null || v === undefined || Number.isNaN(v)) ? '–' : Number(v).toFixed(digits);
const STATE_TEXT = { healthy: 'healthy', detected: 'detected', near_end_of_life: 'near end of life' };
let clockOffsetMs = 0;  // browser clock minus the dashboard's, from the snapshot
let staleS = 5;
let updates = 0;

function ageText(unixMs) {
  if (!unixMs) return '–';
  const s = Math.max(0, (Date.now() - clockOffsetMs - unixMs) / 1000);
  return s < 120 ? s.toFixed(0) + ' s' : (s / 60).toFixed(0) + ' min';
}

function cell(tr, field, text, cls) {
  const td = document.createElement('td');
  td.dataset.field = field;
  td.textContent = text;
  if (cls) td.className = cls;
  tr.appendChild(td);
  return td;
}

function stateBadge(td, state) {
  td.textContent = '';
  const span = document.createElement('span');
  span.className = 'state ' + state;
  span.textContent = STATE_TEXT[state] || state;
  td.appendChild(span);
}

// One actuator's cells, shared by the fleet table and the actuator page's summary.
function actuatorCells(tr, r, withId) {
  if (withId) {
    const td = cell(tr, 'actuator_id', '', 'text');
    const a = document.createElement('a');
    a.href = '/actuators/' + encodeURIComponent(r.actuator_id);
    a.textContent = r.actuator_id;
    td.appendChild(a);
  }
  cell(tr, 'surface_id', r.surface_id || '–', 'text');
  stateBadge(cell(tr, 'state', ''), r.state);
  cell(tr, 'confidence', fmt(r.confidence, 3));
  cell(tr, 'detection_flight_hours', fmt(r.detection_flight_hours, 1));
  cell(tr, 'rul_p05_h', fmt(r.rul_p05_h, 1));
  cell(tr, 'rul_p50_h', fmt(r.rul_p50_h, 1));
  cell(tr, 'rul_p95_h', fmt(r.rul_p95_h, 1));
  cell(tr, 'eol_p50_h', fmt(r.eol_p50_h, 1));
  cell(tr, 'flight_hours', fmt(r.flight_hours, 1));
  cell(tr, 'age', ageText(r.last_update_unix_ms));
}

// The order of phm-watch: lowest valid median RUL first, then detected, then the rest, each by id.
function urgency(a, b) {
  const rank = (r) => (r.rul_valid && r.rul_p50_h !== null) ? [0, r.rul_p50_h] : (r.detected ? [1, 0] : [2, 0]);
  const ra = rank(a), rb = rank(b);
  if (ra[0] !== rb[0]) return ra[0] - rb[0];
  if (ra[1] !== rb[1]) return ra[1] - rb[1];
  return a.actuator_id < b.actuator_id ? -1 : (a.actuator_id > b.actuator_id ? 1 : 0);
}

function connect(url, onSnapshot, onUpdate) {
  const live = document.getElementById('live');
  const es = new EventSource(url);
  es.addEventListener('open', () => { live.textContent = 'live'; live.className = 'live'; });
  es.addEventListener('error', () => { live.textContent = 'reconnecting'; live.className = 'live off'; });
  es.addEventListener('snapshot', (e) => {
    const snap = JSON.parse(e.data);
    clockOffsetMs = Date.now() - snap.fleet.now_unix_ms;
    staleS = snap.service_stale_s || staleS;
    onSnapshot(snap);
  });
  es.addEventListener('update', (e) => {
    updates += 1;
    document.body.dataset.updates = String(updates);
    onUpdate(JSON.parse(e.data));
  });
}

// ---- the fleet page ----------------------------------------------------------------------------
function fleetPage() {
  const rows = new Map();
  const services = new Map();
  let pending = null;
  const render = () => {
    pending = null;
    const tbody = document.querySelector('#fleet tbody');
    tbody.textContent = '';
    for (const r of [...rows.values()].sort(urgency)) {
      const tr = document.createElement('tr');
      tr.dataset.actuator = r.actuator_id;
      tr.dataset.state = r.state;
      actuatorCells(tr, r, true);
      tbody.appendChild(tr);
    }
    document.getElementById('empty').hidden = rows.size > 0;
    const sbody = document.querySelector('#services tbody');
    sbody.textContent = '';
    for (const s of [...services.values()].sort((a, b) => (a.service + a.instance).localeCompare(b.service + b.instance))) {
      const tr = document.createElement('tr');
      tr.dataset.service = s.service + '/' + s.instance;
      const up = s.up && (Date.now() - clockOffsetMs - s.last_update_unix_ms) / 1000 <= staleS;
      if (!up) tr.className = 'gone';
      cell(tr, 'service', s.service, 'text');
      cell(tr, 'instance', s.instance, 'text');
      const st = cell(tr, 'state', '');
      const badge = document.createElement('span');
      badge.className = 'state ' + (up ? 'up' : 'down');
      badge.textContent = up ? s.state : (s.gone ? 'gone' : s.state + ', silent');
      st.appendChild(badge);
      cell(tr, 'received', String(s.received));
      cell(tr, 'rejected', String(s.rejected));
      cell(tr, 'published', String(s.published));
      cell(tr, 'last_rejection', s.last_rejection || '–', 'text');
      cell(tr, 'age', ageText(s.last_update_unix_ms));
      sbody.appendChild(tr);
    }
  };
  const schedule = () => { if (!pending) pending = setTimeout(render, 100); };
  connect('/events', (snap) => {
    rows.clear();
    services.clear();
    for (const r of snap.fleet.actuators) rows.set(r.actuator_id, r);
    for (const s of snap.fleet.services) services.set(s.service + '/' + s.instance, s);
    render();
  }, (u) => {
    if (u.row) rows.set(u.row.actuator_id, u.row);
    if (u.service) services.set(u.service.service + '/' + u.service.instance, u.service);
    schedule();
  });
  setInterval(schedule, 1000);  // the ages
}

// ---- the actuator page -------------------------------------------------------------------------
function actuatorPage() {
  const id = decodeURIComponent(location.pathname.replace(/^\/actuators\//, ''));
  document.getElementById('actuator').textContent = id;
  document.title = 'phm ' + id;
  let row = null;
  let historySize = 2048;
  const xy = (x, y) => ({ x, y });
  const common = (xTitle, yTitle) => ({
    animation: false, responsive: true, maintainAspectRatio: false, parsing: false, normalized: true,
    scales: { x: { type: 'linear', title: { display: true, text: xTitle } }, y: { title: { display: true, text: yTitle } } },
    plugins: { legend: { position: 'bottom' } }, elements: { point: { radius: 0 } },
  });
  const rulChart = new Chart(document.getElementById('rul-chart'), {
    type: 'line',
    data: { datasets: [
      { label: 'RUL 5 %', data: [], borderColor: 'rgba(214,96,77,0.6)', borderWidth: 1, fill: false },
      { label: 'RUL 95 %', data: [], borderColor: 'rgba(214,96,77,0.6)', borderWidth: 1, backgroundColor: 'rgba(214,96,77,0.18)', fill: '-1' },
      { label: 'RUL median', data: [], borderColor: '#b2182b', borderWidth: 2, fill: false },
    ] },
    options: common('flight hours since the detection', 'RUL (flight hours)'),
  });
  const featureChart = new Chart(document.getElementById('feature-chart'), {
    type: 'line',
    data: { datasets: [
      { label: 'feature', data: [], borderColor: '#2166ac', borderWidth: 1.5, fill: false },
      { label: 'failure threshold', data: [], borderColor: '#b2182b', borderDash: [6, 4], borderWidth: 1.5, fill: false },
    ] },
    options: common('flight hours', 'feature'),
  });
  const anomalyChart = new Chart(document.getElementById('anomaly-chart'), {
    type: 'line',
    data: { datasets: [{ label: 'confidence', data: [], borderColor: '#5e3c99', borderWidth: 1.5, fill: false, stepped: true }] },
    options: common('flight hours', 'confidence'),
  });
  anomalyChart.options.scales.y.min = 0;
  anomalyChart.options.scales.y.max = 1;

  let rulRows = [];  // [test_id, flight_hours, p05, p50, p95, valid, eol]
  const origin = () => (row && row.detection_flight_hours !== null) ? row.detection_flight_hours
    : (rulRows.length ? rulRows[0][1] : 0);
  const cap = (arr) => { while (arr.length > historySize) arr.shift(); };
  const redrawRul = () => {
    const o = origin();
    const valid = rulRows.filter((p) => p[5]);
    rulChart.data.datasets[0].data = valid.map((p) => xy(p[1] - o, p[2]));
    rulChart.data.datasets[1].data = valid.map((p) => xy(p[1] - o, p[4]));
    rulChart.data.datasets[2].data = valid.map((p) => xy(p[1] - o, p[3]));
    rulChart.update('none');
  };
  const threshold = () => {
    const d = featureChart.data.datasets[0].data;
    const t = row ? row.threshold : null;
    featureChart.data.datasets[1].data = (t === null || !d.length) ? [] : [xy(d[0].x, t), xy(d[d.length - 1].x, t)];
  };
  const summary = () => {
    const tr = document.querySelector('#summary tbody tr');
    tr.textContent = '';
    tr.dataset.actuator = row.actuator_id;
    actuatorCells(tr, row, false);
  };
  connect('/events?actuator=' + encodeURIComponent(id), (snap) => {
    const a = snap.actuator;
    if (!a) return;
    row = a.row;
    historySize = a.history_size;
    document.getElementById('feature-name').textContent = a.feature.name;
    featureChart.data.datasets[0].label = a.feature.name;
    featureChart.data.datasets[0].data = a.feature.rows.filter((p) => p[2] !== null).map((p) => xy(p[1], p[2]));
    threshold();
    featureChart.update('none');
    anomalyChart.data.datasets[0].data = a.anomaly.rows.map((p) => xy(p[1], p[2]));
    anomalyChart.update('none');
    rulRows = a.rul.rows;
    redrawRul();
    summary();
  }, (u) => {
    if (!u.row || u.row.actuator_id !== id) return;
    row = u.row;
    if (u.kind === 'feature' && u.point[2] !== null) {
      const d = featureChart.data.datasets[0].data;
      d.push(xy(u.point[1], u.point[2]));
      cap(d);
      threshold();
      featureChart.update('none');
    } else if (u.kind === 'anomaly') {
      const d = anomalyChart.data.datasets[0].data;
      d.push(xy(u.point[1], u.point[2]));
      cap(d);
      anomalyChart.update('none');
    } else if (u.kind === 'rul') {
      rulRows.push(u.point);
      cap(rulRows);
      redrawRul();
    }
    summary();
  });
  setInterval(() => { if (row) summary(); }, 1000);
}

if (document.body.dataset.page === 'fleet') fleetPage(); else actuatorPage();
