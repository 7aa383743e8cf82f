// gpt-console page: the operator's GUI of thesis Fig. 3.5, live.
// Uses only the console's HTTP API and its WebSocket (docs/console.md).
'use strict';

(function () {
  const WINDOW_S = 10;  // plot and stance strip: the last 10 s
  const $ = (id) => document.getElementById(id);

  const ui = {
    state: $('state'), trial: $('trial'), elapsed: $('elapsed'), subjectNow: $('subject-now'),
    footR: $('foot-r'), footUR: $('foot-ur'), daemon: $('daemon'), result: $('result'),
    faults: $('faults'), log: $('log'), trials: $('trials').querySelector('tbody'),
    forceNow: $('force-now'), forcePreview: $('force-preview'), strip: $('strip'),
    subject: $('subject'), percent: $('percent'), baseline: $('baseline'),
    buttons: {
      start: $('btn-start'), stop: $('btn-stop'), reel: $('btn-reel'),
      manual_reel_start: $('btn-manual-start'), manual_reel_stop: $('btn-manual-stop'), set: $('btn-apply'),
    },
    settings: [$('ramp'), $('reel-speed'), $('reel-tau0')],
  };

  // ---------------------------------------------------------------- state
  const st = {
    daemon: null,        // Status JSON or null
    allowed: [],         // commands the daemon accepts in its current state
    latest: null,        // newest telemetry (screen form)
    busy: false,         // a command is waiting for its acknowledgement
    wsOpen: false,
    series: [],          // {t, des, meas, r, ur}
    eventIds: new Set(),
    trialsTable: [],
  };

  // ---------------------------------------------------------------- plot
  let chart = null;
  function makeChart() {
    if (typeof Chart === 'undefined') return null;
    return new Chart($('force-chart').getContext('2d'), {
      type: 'line',
      data: {
        datasets: [
          { label: 'intended (N)', data: [], borderColor: '#1d4ed8', borderWidth: 2.5, pointRadius: 0, parsing: false },
          { label: 'measured (N)', data: [], borderColor: '#c2410c', borderWidth: 2, pointRadius: 0, parsing: false,
            spanGaps: false },
        ],
      },
      options: {
        animation: false, responsive: true, maintainAspectRatio: false, normalized: true,
        interaction: { mode: 'nearest', intersect: false },
        plugins: { legend: { display: false }, tooltip: { enabled: false } },
        scales: {
          x: { type: 'linear', min: -WINDOW_S, max: 0, title: { display: true, text: 'time (s, 0 = now)' },
               ticks: { font: { size: 13 } } },
          y: { min: 0, suggestedMax: 80, title: { display: true, text: 'force (N)' }, ticks: { font: { size: 13 } } },
        },
      },
    });
  }

  function redrawPlot() {
    if (!chart || st.series.length === 0) return;
    const now = st.series[st.series.length - 1].t;
    const des = [], meas = [];
    for (const s of st.series) {
      des.push({ x: s.t - now, y: s.des });
      meas.push({ x: s.t - now, y: s.meas });
    }
    chart.data.datasets[0].data = des;
    chart.data.datasets[1].data = meas;
    const max = st.daemon ? st.daemon.max_force_N : 140;
    chart.options.scales.y.suggestedMax = Math.min(max, Math.max(40, ...st.series.map((s) => Math.max(s.des, s.meas || 0))) * 1.1);
    chart.update('none');
  }

  function redrawStrip() {
    const c = ui.strip;
    const w = c.clientWidth, h = c.clientHeight;
    if (c.width !== w) c.width = w;
    const g = c.getContext('2d');
    g.clearRect(0, 0, w, h);
    const labelW = 90, rowH = (h - 6) / 2;
    g.font = '13px system-ui, sans-serif';
    g.textBaseline = 'middle';
    const rows = [['Resisted', 'r', '#b45309'], ['Other', 'ur', '#1d4ed8']];
    rows.forEach(([name, key, color], i) => {
      const y = 2 + i * (rowH + 2);
      g.fillStyle = '#111827';
      g.fillText(name, 4, y + rowH / 2);
      g.strokeStyle = '#d1d5db';
      g.strokeRect(labelW, y, w - labelW - 2, rowH);
      if (st.series.length < 2) return;
      const now = st.series[st.series.length - 1].t;
      const x = (t) => labelW + (w - labelW - 2) * (1 - (now - t) / WINDOW_S);
      g.fillStyle = color;
      for (let k = 1; k < st.series.length; k++) {
        const a = st.series[k - 1], b = st.series[k];
        if (a[key]) g.fillRect(x(a.t), y + 1, Math.max(1, x(b.t) - x(a.t)), rowH - 2);
      }
    });
  }

  // ---------------------------------------------------------------- view
  const fmt = (v, d) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(d));
  const ms = (s) => fmt(s * 1e3, 2) + '\u00a0ms';
  function clock(wall_s) {
    const d = new Date(wall_s * 1000);
    return d.toLocaleTimeString([], { hour12: false });
  }
  function elapsed(s) {
    if (!Number.isFinite(s)) return '–';
    const m = Math.floor(s / 60);
    return `${m}:${(s - 60 * m).toFixed(1).padStart(4, '0')}`;
  }
  const WALKING = new Set(['NonResisting', 'Resisting', 'ResistingTimer']);
  const STATE_WORDS = {
    Idle: 'IDLE', NonResisting: 'NON-RESISTING', Resisting: 'RESISTING', ResistingTimer: 'RESISTING (TIMER)',
    Reeling: 'REELING', ManualReel: 'MANUAL REEL', MotorError: 'MOTOR ERROR',
  };

  const statesSeen = [];  // the sequence of states the page has shown
  function renderState() {
    const t = st.latest;
    const name = !st.daemon ? null : t ? t.state : st.daemon.state;
    if (name && statesSeen[statesSeen.length - 1] !== name) {
      statesSeen.push(name);
      if (statesSeen.length > 200) statesSeen.shift();
    }
    ui.state.className = 'state ' + (name ? 'state-' + name : 'state-none');
    const words = t && t.calibrating && name === 'Resisting' ? 'CALIBRATING' : STATE_WORDS[name] || name;
    ui.state.textContent = name ? words : st.wsOpen ? 'NO DAEMON' : 'CONSOLE OFFLINE';
    ui.state.dataset.state = name || '';
    document.body.dataset.state = name || '';
    if (st.daemon) {
      ui.daemon.className = 'daemon';
      ui.daemon.textContent = `gptd ${st.daemon.software_version} · ${st.daemon.backend} · ${st.daemon.device_profile}` +
        ` · ${st.daemon.control_rate_Hz} Hz`;
    } else {
      ui.daemon.className = 'daemon absent';
      ui.daemon.textContent = st.wsOpen ? 'no daemon on this DDS domain' : 'console connection lost — retrying';
    }
    if (t) {
      ui.trial.textContent = t.trial > 0 ? String(t.trial) : '–';
      ui.elapsed.textContent = t.trial > 0 && (t.trial_running || t.trial_elapsed_s > 0) ? elapsed(t.trial_elapsed_s) : '–';
      ui.subjectNow.textContent = t.trial > 0 ? String(t.subject) : '–';
      setFoot(ui.footR, t.r_stance);
      setFoot(ui.footUR, t.ur_stance);
      ui.forceNow.textContent = `intended ${fmt(t.force_des_N, 1)} N · measured ` +
        (t.force_measured_N === null ? 'n/a' : fmt(t.force_measured_N, 1) + ' N (' + t.force_measured_source + ')');
      renderFaults(t.fault_words);
      renderHealth(t);
      fillSettings(t);
    } else if (st.daemon) {
      renderFaults(st.daemon.fault_words);
    } else {
      renderFaults(null);
      for (const id of ['h-lat', 'h-latmax', 'h-runmax', 'h-exec', 'h-over', 'h-missed', 'h-rt', 'h-link']) $(id).textContent = '–';
      $('rt-status').textContent = '';
    }
    renderButtons();
  }

  function setFoot(el, stance) {
    el.classList.toggle('stance', !!stance);
    el.querySelector('b').textContent = stance ? 'STANCE' : 'swing';
  }

  function renderFaults(words) {
    if (!st.daemon) {
      ui.faults.className = 'faults bad';
      ui.faults.textContent = 'No daemon: no commands can be sent.';
      return;
    }
    if (!words || words.length === 0) {
      ui.faults.className = 'faults ok';
      ui.faults.textContent = 'No faults';
    } else {
      ui.faults.className = 'faults bad';
      ui.faults.textContent = words.join('; ');
    }
  }

  function renderHealth(t) {
    const L = t.loop;
    $('h-lat').textContent = `${ms(L.latency_p50_s)} / ${ms(L.latency_p99_s)}`;
    $('h-latmax').textContent = ms(L.latency_max_s);
    $('h-runmax').textContent = ms(L.run_max_latency_s);
    $('h-exec').textContent = ms(L.exec_p99_s);
    $('h-over').textContent = String(L.overruns);
    $('h-missed').textContent = String(L.missed_cycles);
    const rt = $('h-rt');
    rt.textContent = L.degraded ? 'DEGRADED' : 'ok';
    rt.classList.toggle('warn', !!L.degraded);
    $('rt-status').textContent = st.daemon ? st.daemon.rt_status : '';
    const link = $('h-link');
    link.textContent = t.link_ok ? `ok (${ms(t.link_age_s)})` : 'LOST';
    link.classList.toggle('warn', !t.link_ok);
  }

  // Settings fields follow the daemon's values unless the operator is editing them.
  const dirty = new Set();
  ui.settings.forEach((el) => el.addEventListener('input', () => dirty.add(el)));
  function fillSettings(t) {
    for (const el of ui.settings) {
      if (dirty.has(el) || document.activeElement === el) continue;
      const v = t[el.dataset.param];
      if (Number.isFinite(v)) el.value = String(+v.toFixed(4));
    }
  }

  function renderButtons() {
    for (const [kind, btn] of Object.entries(ui.buttons)) {
      btn.disabled = st.busy || !st.daemon || !st.allowed.includes(kind);
    }
  }

  function logEvent(e) {
    if (st.eventIds.has(e.id)) return;
    st.eventIds.add(e.id);
    let text = e.text, cls = '';
    switch (e.kind) {
      case 'HeelStrike': case 'ToeOff': return;
      case 'StateChanged':
        // Steps switch NonResisting / Resisting / ResistingTimer several times
        // a second: the log keeps the changes into and out of walking.
        if (WALKING.has(e.from) && WALKING.has(e.to)) return;
        text = `${e.from} → ${e.to}`;
        break;
      case 'FaultRaised': text = 'Fault: ' + (e.fault_words || []).join('; '); cls = 'bad'; break;
      case 'FaultCleared': text = 'Fault cleared: ' + (e.fault_words || []).join('; '); cls = 'good'; break;
      case 'CommandRejected': text = `${e.command} refused: ${e.reason}` + (e.own ? '' : ` (from ${e.sender || 'script'})`); cls = 'bad'; break;
      case 'CommandAccepted': text = `${e.command} accepted` + (e.own ? '' : ` (from ${e.sender || 'script'})`); cls = 'good'; break;
      case 'TrialStarted': text = `Trial ${e.trial} recording: ${e.text.split('/').pop()}`; break;
      case 'TrialSaved': text = `Trial ${e.trial} saved: ${e.text.split('/').pop()}`; cls = 'good'; break;
      case 'EventsDropped': cls = 'bad'; break;
      default: break;
    }
    const li = document.createElement('li');
    if (cls) li.className = cls;
    const tm = document.createElement('time');
    tm.textContent = clock(e.wall_time_s);
    li.append(tm, document.createTextNode(text));
    ui.log.prepend(li);
    while (ui.log.children.length > 150) ui.log.lastChild.remove();
  }

  function renderTrials(trials) {
    st.trialsTable = trials;
    ui.trials.textContent = '';
    if (!trials.length) {
      const tr = document.createElement('tr');
      tr.className = 'empty';
      tr.innerHTML = '<td colspan="4">No trials announced yet.</td>';
      ui.trials.append(tr);
      return;
    }
    for (const t of trials.slice().reverse()) {
      const tr = document.createElement('tr');
      tr.dataset.trialId = t.id;
      const cells = [String(t.trial), t.name, t.state === 'saved' ? 'saved' : 'recording…'];
      for (const c of cells) {
        const td = document.createElement('td');
        td.textContent = c;
        tr.append(td);
      }
      const td = document.createElement('td');
      if (t.csv) {
        for (const [href, label, ext] of [[t.csv, 'CSV', 'csv'], [t.yaml, 'YAML', 'yaml']]) {
          const a = document.createElement('a');
          a.href = href;
          a.textContent = label;
          a.download = `${t.name}.${ext}`;
          a.className = 'dl-' + ext;
          td.append(a);
        }
      } else {
        td.textContent = '–';
      }
      tr.append(td);
      ui.trials.append(tr);
    }
  }

  // ---------------------------------------------------------------- data in
  function onStatus(s) {
    st.daemon = s.daemon;
    st.allowed = s.allowed || [];
    if (s.telemetry) {
      st.latest = s.telemetry;
      lastTelemetryMs = Math.max(lastTelemetryMs, Date.now() - 1000 * (s.telemetry_age_s || 0));
    }
    if (!s.daemon) st.latest = null;
    renderState();
  }

  let lastTelemetryMs = 0;
  function onTelemetry(m) {
    lastTelemetryMs = Date.now();
    st.latest = m.latest;

    st.allowed = m.latest.allowed;
    const s = m.series;
    for (let i = 0; i < s.t_s.length; i++) {
      st.series.push({ t: s.t_s[i], des: s.force_des_N[i], meas: s.force_measured_N[i], r: s.r_stance[i], ur: s.ur_stance[i] });
    }
    if (st.series.length) {
      const now = st.series[st.series.length - 1].t;
      // a new daemon run restarts its clock: drop what lies ahead of "now"
      st.series = st.series.filter((p) => p.t >= now - WINDOW_S && p.t <= now);
    }
    plotDirty = true;
    renderState();
  }

  function connect() {
    const ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`);
    ws.onopen = () => { st.wsOpen = true; renderState(); };
    ws.onmessage = (msg) => {
      const m = JSON.parse(msg.data);
      if (m.type === 'hello') {
        onStatus(m.status);
        m.events.forEach(logEvent);
        renderTrials(m.trials);
      } else if (m.type === 'telemetry') {
        onTelemetry(m);
      } else if (m.type === 'status') {
        onStatus(m.status);
      } else if (m.type === 'event') {
        logEvent(m.event);
      } else if (m.type === 'trials') {
        renderTrials(m.trials);
      }
    };
    ws.onclose = () => {
      st.wsOpen = false;
      st.daemon = null;
      st.latest = null;
      renderState();
      // A session that ended (logout elsewhere, expiry) brings the login form back.
      fetch('/api/session').then((r) => {
        if (r.status === 401) location.reload();
        else setTimeout(connect, 1000);
      }).catch(() => setTimeout(connect, 1000));
    };
  }

  // A daemon that stopped publishing (killed, hung) still has a status until
  // its DDS lease ends: say so instead of showing a frozen state as live.
  let staleShown = false;
  function checkStale() {
    const stale = st.daemon && st.latest && Date.now() - lastTelemetryMs > 2000;
    if (stale) {
      ui.state.classList.add('stale');
      ui.daemon.className = 'daemon absent';
      ui.daemon.textContent = `no telemetry for ${((Date.now() - lastTelemetryMs) / 1000).toFixed(0)} s`;
    } else if (staleShown) {
      ui.state.classList.remove('stale');
      renderState();
    }
    staleShown = !!stale;
  }
  setInterval(checkStale, 500);

  let plotDirty = true;
  function frame() {
    if (plotDirty) {
      plotDirty = false;
      redrawPlot();
      redrawStrip();
    }
    requestAnimationFrame(frame);
  }
  window.addEventListener('resize', () => { plotDirty = true; });

  // ---------------------------------------------------------------- commands
  function showResult(cls, text) {
    ui.result.className = 'result ' + cls;
    ui.result.textContent = `${new Date().toLocaleTimeString([], { hour12: false })} ${text}`;
  }

  async function send(body) {
    const r = await fetch('/api/command', {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body),
    });
    let j;
    try { j = await r.json(); } catch (e) { j = { result: 'invalid', reason: `HTTP ${r.status}` }; }
    return j;
  }

  const LABEL = {
    start: 'Start', stop: 'Stop', reel: 'Reel', manual_reel_start: 'Manual reel',
    manual_reel_stop: 'End manual reel', set: 'Set',
  };

  async function command(body, label) {
    st.busy = true;
    renderButtons();
    try {
      const j = await send(body);
      const what = label || LABEL[body.kind];
      if (j.result === 'accepted') showResult('accepted', `${what}: accepted`);
      else if (j.result === 'rejected') showResult('rejected', `${what} refused by the daemon: ${j.reason}`);
      else if (j.result === 'no_daemon' && (body.kind === 'stop' || body.kind === 'manual_reel_stop'))
        showResult('no_daemon alarm', `${what.toUpperCase()} NOT ACKNOWLEDGED: the device may still be running. ` +
          `Stop it at the rig. (${j.reason})`);
      else if (j.result === 'no_daemon') showResult('no_daemon', `${what}: no daemon (${j.reason})`);
      else showResult('invalid', `${what}: ${j.reason}`);
      return j;
    } catch (e) {
      showResult('invalid', `${label || body.kind}: console unreachable (${e.message})`);
      return { result: 'invalid' };
    } finally {
      st.busy = false;
      renderButtons();
    }
  }

  function num(el) {
    const v = el.valueAsNumber;
    return Number.isFinite(v) ? v : null;
  }

  function updatePreview() {
    const p = num(ui.percent), b = num(ui.baseline);
    ui.forcePreview.textContent = p !== null && b !== null ? `${(p / 100 * b).toFixed(1)} N` : '–';
  }
  [ui.percent, ui.baseline].forEach((el) => el.addEventListener('input', updatePreview));

  $('start-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const subject = num(ui.subject), percent = num(ui.percent), baseline = num(ui.baseline);
    if (subject === null || !Number.isInteger(subject) || percent === null || baseline === null) {
      showResult('invalid', 'Start: subject (a whole number), resistance and baseline are needed');
      return;
    }
    command({ kind: 'start', subject, percent_bl: percent, baseline_N: baseline });
  });
  ui.buttons.stop.addEventListener('click', () => command({ kind: 'stop' }));
  ui.buttons.reel.addEventListener('click', () => command({ kind: 'reel' }));
  ui.buttons.manual_reel_start.addEventListener('click', () => command({ kind: 'manual_reel_start' }));
  ui.buttons.manual_reel_stop.addEventListener('click', () => command({ kind: 'manual_reel_stop' }));
  $('settings-form').addEventListener('submit', async (ev) => {
    ev.preventDefault();
    const fields = ui.settings.filter((el) => dirty.has(el));
    if (!fields.length) { showResult('accepted', 'Settings: nothing changed'); return; }
    for (const el of fields) {
      const v = num(el);
      if (v === null) { showResult('invalid', `${el.dataset.param}: a number is needed`); return; }
      const j = await command({ kind: 'set', param: el.dataset.param, value: v }, `Set ${el.dataset.param} = ${v}`);
      if (j.result !== 'accepted') return;
      dirty.delete(el);
    }
  });

  // ---------------------------------------------------------------- login
  // With operator logins (gpt-console --users) the page first asks for a
  // name and password; the session cookie is HttpOnly, so the page learns
  // who is logged in from /api/session.
  $('login-form').addEventListener('submit', async (ev) => {
    ev.preventDefault();
    const res = $('login-result');
    res.className = 'result';
    res.textContent = 'Logging in…';
    try {
      const r = await fetch('/api/login', {
        method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ name: $('login-name').value, password: $('login-password').value }),
      });
      const j = await r.json();
      if (r.status === 200) { location.reload(); return; }
      res.className = 'result invalid';
      res.textContent = j.reason || `HTTP ${r.status}`;
    } catch (e) {
      res.className = 'result invalid';
      res.textContent = `console unreachable (${e.message})`;
    }
    $('login-password').value = '';
    $('login-password').focus();
  });
  $('btn-logout').addEventListener('click', async () => {
    try { await fetch('/api/logout', { method: 'POST' }); } catch (e) { /* reload shows the state */ }
    location.reload();
  });

  function run() {
    $('main').hidden = false;
    $('login').hidden = true;
    chart = makeChart();
    updatePreview();
    fetch('/api/status').then((r) => r.json()).then(onStatus).catch(() => {});
    connect();
    requestAnimationFrame(frame);
  }

  // ---------------------------------------------------------------- start
  window.addEventListener('load', async () => {
    let r = null, j = null;
    try {
      r = await fetch('/api/session');
      j = await r.json();
    } catch (e) { /* an older console without /api/session: no logins */ }
    if (r && r.status === 401) {
      ui.state.textContent = 'LOG IN';
      ui.daemon.textContent = '';
      $('main').hidden = true;
      $('login').hidden = false;
      $('login-name').focus();
      return;
    }
    if (j && j.user) {
      $('who-name').textContent = `${j.user} (${j.identity})`;
      $('who').hidden = false;
    }
    run();
  });

  // Read-only view of the page's state, for tests and for the browser console.
  window.gptConsole = {
    get state() { return st.latest ? st.latest.state : null; },
    get allowed() { return st.allowed.slice(); },
    get statesSeen() { return statesSeen.slice(); },
    get plotLastT() { return st.series.length ? st.series[st.series.length - 1].t : null; },
    get plotPoints() { return chart ? chart.data.datasets.map((d) => d.data.length) : [0, 0]; },
    get plotMax() {
      return chart ? chart.data.datasets.map((d) => d.data.reduce((m, p) => Math.max(m, p.y || 0), 0)) : [0, 0];
    },
  };
})();
