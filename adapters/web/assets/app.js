// geosem's page: play mode (drive the robot from its ego view) and watch
// mode (a robot episode live and as a replay). Plain JavaScript, no build.
"use strict";

const $ = (id) => document.getElementById(id);
const setState = (s) => { document.body.dataset.state = s; };

async function getJson(url, options) {
  const r = await fetch(url, options);
  const body = await r.json().catch(() => ({}));
  if (!r.ok) throw new Error(body.error || r.status);
  return body;
}

// Blue (0) to red (1), as geosem-sim's score_colour.
function scoreColour(s) {
  const k = Math.max(0, Math.min(1, Number.isFinite(s) ? s : 0));
  return `rgb(${Math.round(255 * k)},40,${Math.round(255 * (1 - k))})`;
}

// ---------------------------------------------------------------- play

const play = { id: null, over: false, queue: Promise.resolve(), info: null };

const KEYS = {
  ArrowUp: "forward", w: "forward",
  ArrowDown: "backward", s: "backward",
  ArrowLeft: "rotate_left", a: "rotate_left",
  ArrowRight: "rotate_right", d: "rotate_right",
  " ": "stop_found", Enter: "stop_found",
  Escape: "stop_not_found",
};

async function startPlay() {
  $("play").hidden = false;
  $("mode-name").textContent = "play";
  const info = await getJson("/api/play/info");
  play.info = info;
  $("target").textContent = info.target;
  $("world").textContent = info.world;
  $("max-steps").textContent = info.max_steps;
  const ego = $("ego");
  ego.width = info.image[0];
  ego.height = info.image[1];
  const params = new URLSearchParams(location.search);
  $("player").value = params.get("player") || localStorage.getItem("geosem-player") || "";
  $("start").onclick = () => newGame();
  document.querySelectorAll(".pad button").forEach((b) => {
    b.onclick = () => act(b.dataset.action);
  });
  document.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "INPUT") return;
    const action = KEYS[e.key];
    if (!action) return;
    e.preventDefault();
    if (!e.repeat || action === "forward" || action === "backward" ||
        action === "rotate_left" || action === "rotate_right") act(action);
  });
  await newGame();
}

async function newGame() {
  const player = $("player").value.trim();
  localStorage.setItem("geosem-player", player);
  const r = await getJson("/api/play/new", {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ player }),
  });
  play.id = r.id;
  play.over = false;
  play.queue = Promise.resolve();
  $("over").hidden = true;
  showStatus(r.status);
  $("ego").src = `/api/play/${r.id}/frame.png?step=0`;
  document.activeElement && document.activeElement.blur && document.activeElement.blur();
  setState("playing");
}

// Actions go to the server one after another, in the order pressed.
function act(action) {
  if (play.id === null) return;
  const id = play.id;
  play.queue = play.queue.then(async () => {
    if (play.over || id !== play.id) return;
    const r = await getJson(`/api/play/${id}/act`, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ action }),
    });
    showStatus(r.status);
    $("ego").src = `/api/play/${id}/frame.png?step=${r.status.step}`;
    if (r.status.over) gameOver(id, r.status.over, r.saved);
  }).catch((e) => { $("blocked").textContent = `error: ${e.message}`; });
}

function showStatus(st) {
  $("step").textContent = st.step;
  $("time").textContent = st.sim_time.toFixed(1);
  $("blocked").textContent = st.outcome === "blocked" ? "blocked!" : "";
}

const ENDINGS = {
  found: "FOUND",
  wrong_stop: "NOT FOUND: the target is not in view within the success distance",
  gave_up: "NOT FOUND: you gave up",
  step_limit: "NOT FOUND: step limit reached",
};

async function gameOver(id, rec, saved) {
  play.over = true;
  setState("over");
  const over = $("over");
  over.hidden = false;
  over.className = rec.found ? "found" : "lost";
  $("verdict").textContent = ENDINGS[rec.ending] || rec.ending;
  let text = `${rec.player}: ${rec.steps} actions, ${rec.sim_time.toFixed(1)} s simulated ` +
    `(${rec.motion_time.toFixed(1)} s moving, ${rec.think_time.toFixed(1)} s deciding), ` +
    `path ${rec.path_length.toFixed(2)} m, SPL ${rec.spl.toFixed(3)}.`;
  if (saved && saved.Ok) text += ` Saved to ${saved.Ok}.`;
  if (saved && saved.Err) text += ` NOT SAVED: ${saved.Err}`;
  $("summary").textContent = text;
  $("map-player").src = `/api/play/${id}/map.png`;
  for (let i = 0; i < 600; i++) {
    const r = await fetch("/api/play/robot");
    if (r.ok) {
      const run = await r.json();
      $("map-robot").src = "/api/play/robot/map.png";
      $("robot-caption").textContent = `the robot from the same start: ` +
        `${run.found ? "found" : "not found"} in ${run.steps} actions, ` +
        `${run.sim_time.toFixed(1)} s simulated, SPL ${run.spl.toFixed(3)}`;
      return;
    }
    if (r.status !== 503) {
      $("robot-caption").textContent = "the robot's run failed: " + ((await r.json()).error || r.status);
      return;
    }
    await new Promise((ok) => setTimeout(ok, 500));
  }
}

// --------------------------------------------------------------- watch

const watch = { header: null, steps: [], end: null, shown: 0, frames: new Map(), backdrop: null };

function startWatch() {
  $("watch").hidden = false;
  $("mode-name").textContent = "watch";
  const slider = $("slider");
  slider.addEventListener("input", () => {
    $("w-follow").checked = Number(slider.value) === watch.steps.length && !watch.end;
    show(Number(slider.value));
  });
  $("w-prev").onclick = () => { $("w-follow").checked = false; show(Math.max(1, watch.shown - 1)); };
  $("w-next").onclick = () => show(Math.min(watch.steps.length, watch.shown + 1));
  const es = new EventSource("/api/events");
  es.addEventListener("header", (e) => {
    const d = JSON.parse(e.data);
    watch.header = d.header;
    watch.steps = [];
    watch.end = null;
    watch.frames = new Map();
    watch.backdrop = null;
    const h = d.header || {};
    $("w-world").textContent = h.world ? `world ${h.world}:` : (h.source || "");
    $("w-target").textContent = h.target || "?";
    $("w-state").textContent = "live";
    $("w-end").textContent = "";
    if (h.map) {
      const img = new Image();
      img.onload = () => { watch.backdrop = img; drawMap(); };
      img.src = `/api/map.png?g=${d.generation}`;
    }
    setState("live");
    updateSlider();
  });
  es.addEventListener("step", (e) => {
    watch.steps.push(JSON.parse(e.data));
    updateSlider();
    if ($("w-follow").checked) show(watch.steps.length);
  });
  es.addEventListener("end", (e) => {
    watch.end = JSON.parse(e.data);
    const x = watch.end;
    $("w-state").textContent = "finished: replay with the slider";
    $("w-end").textContent = `${x.verdict}: ${x.steps} actions, ${x.time.toFixed(1)} s` +
      (x.spl !== null && x.spl !== undefined ? `, SPL ${x.spl.toFixed(3)}` : "");
    setState("replay");
  });
}

function updateSlider() {
  const n = watch.steps.length;
  const slider = $("slider");
  slider.max = Math.max(1, n);
  $("w-steps").textContent = n;
}

// Each step's ego view, fetched once (a failed fetch is tried again the
// next time the step is shown).
function frame(k) {
  if (!watch.frames.has(k)) {
    const p = fetch(`/api/frame/${k}.png`)
      .then((r) => { if (!r.ok) throw new Error(r.status); return r.blob(); })
      .then((b) => createImageBitmap(b));
    p.catch(() => watch.frames.delete(k));
    watch.frames.set(k, p);
  }
  return watch.frames.get(k);
}

function show(k) {
  const st = watch.steps[k - 1];
  if (!st) return;
  watch.shown = k;
  $("slider").value = k;
  $("w-step").textContent = k;
  $("w-action").textContent = st.action;
  $("w-outcome").textContent = st.outcome === "blocked" ? "(blocked)" : "";
  $("w-rule").textContent = st.rule;
  $("w-priority").textContent = st.priority;
  $("w-plan").textContent = st.plan ? `, plan ${st.plan}` : "";
  $("w-because").textContent = st.because;
  $("w-zone").textContent = st.zone ? `${st.zone.zone} (P(target) ${st.zone.p.toFixed(2)})` : "none";
  $("w-landmark").textContent = st.landmark.toFixed(3);
  fillTable("w-facts", st.facts.map((f) =>
    [f.class, f.confidence.toFixed(2), f.area, f.rp.toFixed(2)]));
  fillTable("w-runners", st.runners_up.map((c) =>
    [c.rule, c.action, c.priority, c.score.toFixed(3), c.because]));
  $("w-caption").textContent = `step ${k}: ${st.action} [${st.rule}], t = ${st.time.toFixed(1)} s`;
  frame(k).then((bmp) => { if (watch.shown === k) drawEgo(bmp, st, k); }).catch(() => {});
  drawMap();
}

function fillTable(id, rows) {
  const body = $(id).querySelector("tbody");
  body.replaceChildren();
  for (const row of rows) {
    const tr = document.createElement("tr");
    for (const v of row) {
      const td = document.createElement("td");
      td.textContent = v;
      tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  if (!rows.length) {
    const tr = document.createElement("tr");
    const td = document.createElement("td");
    td.colSpan = 5;
    td.textContent = "none";
    tr.appendChild(td);
    body.appendChild(tr);
  }
}

function drawEgo(img, st, k) {
  const c = $("w-ego");
  const s = Math.max(1, Math.floor(640 / img.width));
  c.width = img.width * s;
  c.height = img.height * s;
  c.dataset.step = k;
  const g = c.getContext("2d");
  g.imageSmoothingEnabled = false;
  g.drawImage(img, 0, 0, c.width, c.height);
  g.font = "12px monospace";
  g.textBaseline = "top";
  for (const b of st.boxes) {
    const isTarget = watch.header && b.class === watch.header.target;
    const col = isTarget ? "rgb(255,220,0)" : "#fff";
    const x = b.x0 * s, y = b.y0 * s, w = (b.x1 - b.x0) * s, h = (b.y1 - b.y0) * s;
    g.lineWidth = 4; g.strokeStyle = "#000"; g.strokeRect(x, y, w, h);
    g.lineWidth = 2; g.strokeStyle = col; g.strokeRect(x, y, w, h);
    const label = `${b.class} ${b.confidence.toFixed(2)}`;
    const tw = g.measureText(label).width + 6;
    const ly = y >= 16 ? y - 16 : y + 2;
    g.fillStyle = col; g.fillRect(Math.max(0, x), ly, tw, 15);
    g.fillStyle = "#000"; g.fillText(label, Math.max(0, x) + 3, ly + 1);
  }
}

// The GeoSem map so far: each visited place with its latest landmark score
// (the map keeps the last score computed there), the path, the robot.
function drawMap() {
  const c = $("w-map");
  const g = c.getContext("2d");
  const h = watch.header;
  if (!h) return;
  const upto = watch.steps.slice(0, watch.shown);
  const cells = new Map();
  for (const st of upto) cells.set(`${st.at[0].toFixed(2)},${st.at[1].toFixed(2)}`, st);
  let max = 0;
  for (const st of cells.values()) max = Math.max(max, st.landmark);
  $("w-max").textContent = max > 0 ? max.toFixed(2) : "max";
  let toPx;
  if (h.map && watch.backdrop) {
    const m = h.map, img = watch.backdrop;
    c.width = img.naturalWidth; c.height = img.naturalHeight;
    g.drawImage(img, 0, 0);
    toPx = (x, y) => [(x - m.lo_x) * m.px_per_m, m.height - (y - m.lo_y) * m.px_per_m];
  } else {
    // No world picture (a real robot): fit the path into the canvas.
    const pts = [h.start, ...upto.map((s) => s.pose)];
    const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
    const lo = [Math.min(...xs) - 1, Math.min(...ys) - 1], hi = [Math.max(...xs) + 1, Math.max(...ys) + 1];
    const k = Math.min(c.width / (hi[0] - lo[0]), c.height / (hi[1] - lo[1]));
    g.fillStyle = "#fff"; g.fillRect(0, 0, c.width, c.height);
    g.strokeStyle = "#eee";
    for (let x = Math.ceil(lo[0]); x <= hi[0]; x++) { g.beginPath(); g.moveTo((x - lo[0]) * k, 0); g.lineTo((x - lo[0]) * k, c.height); g.stroke(); }
    for (let y = Math.ceil(lo[1]); y <= hi[1]; y++) { g.beginPath(); g.moveTo(0, c.height - (y - lo[1]) * k); g.lineTo(c.width, c.height - (y - lo[1]) * k); g.stroke(); }
    toPx = (x, y) => [(x - lo[0]) * k, c.height - (y - lo[1]) * k];
  }
  g.strokeStyle = "rgb(20,20,200)"; g.lineWidth = 2;
  g.beginPath();
  g.moveTo(...toPx(h.start[0], h.start[1]));
  for (const st of upto) g.lineTo(...toPx(st.pose[0], st.pose[1]));
  g.stroke();
  for (const st of cells.values()) {
    const [x, y] = toPx(st.at[0], st.at[1]);
    g.beginPath(); g.arc(x, y, 5, 0, 2 * Math.PI);
    g.fillStyle = scoreColour(max > 0 ? st.landmark / max : 0); g.fill();
    g.strokeStyle = "#000"; g.lineWidth = 1; g.stroke();
  }
  const last = upto.length ? upto[upto.length - 1].pose : h.start;
  const [rx, ry] = toPx(last[0], last[1]);
  g.beginPath(); g.arc(rx, ry, 7, 0, 2 * Math.PI); g.fillStyle = "rgb(220,0,0)"; g.fill();
  g.beginPath(); g.moveTo(rx, ry); g.lineTo(rx + 14 * Math.cos(last[2]), ry - 14 * Math.sin(last[2]));
  g.strokeStyle = "#000"; g.lineWidth = 2; g.stroke();
}

// ---------------------------------------------------------------- start

getJson("/api/mode").then((m) => (m.mode === "play" ? startPlay() : startWatch()))
  .catch((e) => { document.body.textContent = `geosem: ${e.message}`; setState("error"); });
