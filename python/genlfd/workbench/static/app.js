// The genlfd workbench page: plain JavaScript, no build step. Every request carries the token
// from the address the server printed.
"use strict";
const TOKEN = new URLSearchParams(location.search).get("token") || "";
const $ = (id) => document.getElementById(id);
let state = null;
let sceneVersion = -1;

function url(path) { return path + (path.includes("?") ? "&" : "?") + "token=" + encodeURIComponent(TOKEN); }

async function api(path, options = {}) {
  const headers = Object.assign({"X-Workbench-Token": TOKEN}, options.headers || {});
  let body = options.body;
  if (body !== undefined && !(body instanceof Blob)) {
    headers["Content-Type"] = "application/json";
    body = JSON.stringify(body);
  }
  const response = await fetch(path, {method: options.method || (body === undefined ? "GET" : "POST"), headers, body});
  let data = null;
  try { data = await response.json(); } catch (e) { data = {error: "the server sent no answer (" + response.status + ")"}; }
  if (!response.ok) throw new Error(data.error || ("error " + response.status));
  return data;
}

function say(id, text, kind) {
  const el = $(id);
  el.textContent = text || "";
  el.className = "msg" + (kind ? " " + kind : "");
}

// --- tabs ------------------------------------------------------------------------------------
function showTab(name) {
  for (const b of document.querySelectorAll("#tabs button")) b.classList.toggle("active", b.dataset.tab === name);
  for (const s of document.querySelectorAll("main .panel")) s.hidden = s.id !== name;
  if (name === "record") drawScene();
  if (name === "photos") drawPhoto();
}
for (const b of document.querySelectorAll("#tabs button")) b.addEventListener("click", () => showTab(b.dataset.tab));

// --- shared: points on an image shown at any size ----------------------------------------------
function imagePoint(canvas, event) {
  const r = canvas.getBoundingClientRect();
  return {u: (event.clientX - r.left) * canvas.width / r.width, v: (event.clientY - r.top) * canvas.height / r.height};
}
function displayScale(canvas) { const r = canvas.getBoundingClientRect(); return r.width ? canvas.width / r.width : 1; }

// --- 1 record in the workcell ------------------------------------------------------------------
let waypoints = [];
let history = [];
let preview = null;
let dragging = -1;

function remember() { history.push(JSON.stringify(waypoints)); if (history.length > 200) history.shift(); }

function drawScene() {
  const canvas = $("scene-canvas");
  if (!state || !state.sim) return;
  canvas.width = state.sim.width; canvas.height = state.sim.height;
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const s = displayScale(canvas);
  if (preview) {
    ctx.lineWidth = 3 * s;
    for (let i = 0; i + 1 < preview.pixels.length; i++) {
      ctx.strokeStyle = preview.gripper[i] >= 0.5 ? "#e62828" : "#2878e6";
      ctx.beginPath(); ctx.moveTo(...preview.pixels[i]); ctx.lineTo(...preview.pixels[i + 1]); ctx.stroke();
    }
  }
  waypoints.forEach((w, i) => {
    ctx.fillStyle = w.g >= 0.5 ? "#e62828" : "#2878e6";
    ctx.strokeStyle = "#fff"; ctx.lineWidth = 2 * s;
    ctx.beginPath(); ctx.arc(w.u, w.v, 9 * s, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.fillStyle = "#fff"; ctx.font = `bold ${12 * s}px sans-serif`; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    ctx.fillText(String(i + 1), w.u, w.v);
  });
}

function renderWaypoints() {
  const body = document.querySelector("#waypoints tbody");
  body.innerHTML = "";
  waypoints.forEach((w, i) => {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${i + 1}</td><td><input class="wp-height" type="number" step="0.5" min="-5" max="100"></td>
      <td><select class="wp-grip"><option value="0">open</option><option value="1">closed</option></select></td>
      <td><button class="wp-arm" title="show the arm at this point">show</button></td>
      <td><button class="wp-del" title="remove this point">&times;</button></td>`;
    const h = tr.querySelector(".wp-height"); h.value = (w.z * 100).toFixed(1);
    h.addEventListener("change", () => { remember(); w.z = parseFloat(h.value) / 100; updatePreview(); });
    const g = tr.querySelector(".wp-grip"); g.value = w.g >= 0.5 ? "1" : "0";
    g.addEventListener("change", () => { remember(); w.g = parseFloat(g.value); updatePreview(); });
    tr.querySelector(".wp-del").addEventListener("click", () => { remember(); waypoints.splice(i, 1); changed(); });
    tr.querySelector(".wp-arm").addEventListener("click", () => showArm(i));
    body.appendChild(tr);
  });
}

async function updatePreview() {
  if (waypoints.length < 2) { preview = null; drawScene(); return; }
  try { preview = await api("api/sim/preview", {body: {waypoints}}); say("record-msg", ""); }
  catch (e) { preview = null; say("record-msg", e.message, "error"); }
  drawScene();
}
function changed() { renderWaypoints(); updatePreview(); }

// The arm render: the same camera with the arm posed at one point (the server solves its IK).
let armUrl = null;
async function showArm(i) {
  try {
    const response = await fetch("api/sim/arm", {method: "POST", headers: {"X-Workbench-Token": TOKEN, "Content-Type": "application/json"},
                                                 body: JSON.stringify({waypoints, point: i})});
    if (!response.ok) throw new Error((await response.json()).error);
    if (armUrl) URL.revokeObjectURL(armUrl);
    armUrl = URL.createObjectURL(await response.blob());
    $("scene-img").src = armUrl;
    $("arm-point").textContent = String(i + 1); $("arm-note").hidden = false;
    say("record-msg", "");
  } catch (e) { say("record-msg", e.message, "error"); }
}
function showCamera() {
  $("arm-note").hidden = true;
  if (state && state.sim) $("scene-img").src = url("api/sim/image?v=" + state.sim.version);
}
$("btn-camera").addEventListener("click", showCamera);

function nearest(p) {
  const s = displayScale($("scene-canvas"));
  let best = -1, bestD = 14 * s;
  waypoints.forEach((w, i) => { const d = Math.hypot(w.u - p.u, w.v - p.v); if (d < bestD) { best = i; bestD = d; } });
  return best;
}

// A click adds a point (also on top of another: the grasp under the pre-grasp); pressing on a
// point and moving drags it.
let pressed = null;
async function addWaypoint(p) {
  try {
    const world = await api("api/sim/pick", {body: p});
    remember();
    const last = waypoints[waypoints.length - 1];
    waypoints.push({u: p.u, v: p.v, z: Math.round((world.z + 0.10) * 1000) / 1000, g: last ? last.g : 0});
    changed();
  } catch (e) { say("record-msg", e.message, "error"); }
}
$("scene-canvas").addEventListener("pointerdown", (event) => {
  const p = imagePoint(event.currentTarget, event);
  pressed = {p, hit: nearest(p)};
  event.currentTarget.setPointerCapture(event.pointerId);
});
$("scene-canvas").addEventListener("pointermove", (event) => {
  if (!pressed || pressed.hit < 0) return;
  const canvas = event.currentTarget, p = imagePoint(canvas, event);
  if (dragging < 0) {
    if (Math.hypot(p.u - pressed.p.u, p.v - pressed.p.v) < 4 * displayScale(canvas)) return;
    remember(); dragging = pressed.hit;
  }
  waypoints[dragging].u = Math.min(Math.max(p.u, 0), canvas.width - 1);
  waypoints[dragging].v = Math.min(Math.max(p.v, 0), canvas.height - 1);
  drawScene();
});
$("scene-canvas").addEventListener("pointerup", () => {
  const was = pressed;
  pressed = null;
  if (dragging >= 0) { dragging = -1; changed(); return; }
  if (was) addWaypoint(was.p);
});
$("btn-undo").addEventListener("click", () => { if (history.length) { waypoints = JSON.parse(history.pop()); changed(); } });
$("btn-clear").addEventListener("click", () => { remember(); waypoints = []; changed(); });
$("btn-shuffle").addEventListener("click", shuffle);
$("btn-test-shuffle").addEventListener("click", shuffle);

async function shuffle() {
  try { waypoints = []; history = []; changed(); state = await api("api/sim/shuffle", {method: "POST"}); render(); }
  catch (e) { say("record-msg", e.message, "error"); say("test-msg", e.message, "error"); }
}

$("btn-save").addEventListener("click", async () => {
  const button = $("btn-save");
  button.disabled = true;
  try {
    const r = await api("api/sim/save", {body: {waypoints}});
    say("record-msg", `Saved demonstration ${r.index}. Shuffle the objects for the next one.`, "ok");
    waypoints = []; history = []; changed();
    await refresh();
  } catch (e) { say("record-msg", e.message, "error"); }
  button.disabled = false;
});

// --- 2 photos -----------------------------------------------------------------------------------
let photos = [];      // {id, width, height, name}
let stroke = [];
let strokeHistory = [];
let drawingStroke = false;

function photoCamera() {
  const kind = document.querySelector("input[name=cam-kind]:checked").value;
  if (kind === "simple") return {type: "simple", height_m: parseFloat($("cam-height").value), view_angle_deg: parseFloat($("cam-angle").value)};
  try { return JSON.parse($("cam-json").value); } catch (e) { throw new Error("the calibration is not valid JSON: " + e.message); }
}

function drawPhoto() {
  const canvas = $("photo-canvas"), photo = photos[0];
  $("photo-img").hidden = canvas.hidden = !photo;
  if (!photo) { $("photo-img").removeAttribute("src"); $("photo-img").dataset.id = ""; $("photo-count").textContent = "no photo waiting"; return; }
  if ($("photo-img").dataset.id !== photo.id) { $("photo-img").src = url("api/photos/" + photo.id); $("photo-img").dataset.id = photo.id; }
  canvas.width = photo.width; canvas.height = photo.height;
  $("photo-count").textContent = `${photos.length} photo(s) waiting: ${photo.name}`;
  const ctx = canvas.getContext("2d"), s = displayScale(canvas);
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.strokeStyle = "#ff2d95"; ctx.lineWidth = 4 * s; ctx.lineJoin = "round";
  ctx.beginPath(); stroke.forEach((p, i) => i ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])); ctx.stroke();
  ctx.fillStyle = "#ff2d95";
  for (const p of stroke) { ctx.beginPath(); ctx.arc(p[0], p[1], 4 * s, 0, 2 * Math.PI); ctx.fill(); }
}

$("photo-files").addEventListener("change", async (event) => {
  for (const file of event.target.files) {
    try {
      const r = await api("api/photos", {body: file, headers: {"X-Filename": file.name, "Content-Type": "application/octet-stream"}});
      photos.push({id: r.id, width: r.width, height: r.height, name: file.name});
      say("photo-msg", `Uploaded ${file.name} (${r.width} x ${r.height}). Draw its path.`, "ok");
    } catch (e) { say("photo-msg", e.message.startsWith(file.name) ? e.message : `${file.name}: ${e.message}`, "error"); }
  }
  event.target.value = "";
  drawPhoto();
});
$("photo-canvas").addEventListener("pointerdown", (event) => {
  if (!photos.length) return;
  const p = imagePoint(event.currentTarget, event);
  strokeHistory.push(stroke.length); stroke.push([p.u, p.v]); drawingStroke = true;
  event.currentTarget.setPointerCapture(event.pointerId); drawPhoto();
});
$("photo-canvas").addEventListener("pointermove", (event) => {
  if (!drawingStroke || !(event.buttons & 1)) return;
  const p = imagePoint(event.currentTarget, event), last = stroke[stroke.length - 1];
  if (Math.hypot(p.u - last[0], p.v - last[1]) > 6 * displayScale(event.currentTarget)) { stroke.push([p.u, p.v]); drawPhoto(); }
});
$("photo-canvas").addEventListener("pointerup", () => { drawingStroke = false; });
$("photo-undo").addEventListener("click", () => { if (strokeHistory.length) { stroke = stroke.slice(0, strokeHistory.pop()); drawPhoto(); } });
$("photo-clear").addEventListener("click", () => { stroke = []; strokeHistory = []; drawPhoto(); });
$("photo-save").addEventListener("click", async () => {
  if (!photos.length) { say("photo-msg", "Upload a photo first.", "error"); return; }
  try {
    const r = await api(`api/photos/${photos[0].id}/save`, {body: {points: stroke, camera: photoCamera(), name: $("photo-name").value}});
    say("photo-msg", `Saved demonstration ${r.index} (a 2-D path: no height, no gripper).`, "ok");
    photos.shift(); stroke = []; strokeHistory = []; drawPhoto(); await refresh();
  } catch (e) { say("photo-msg", e.message, "error"); }
});

// --- 3 train ------------------------------------------------------------------------------------
$("btn-train").addEventListener("click", async () => {
  try { await api("api/train", {method: "POST"}); say("train-msg", ""); poll(); }
  catch (e) { say("train-msg", e.message, "error"); }
});

function renderTraining() {
  const t = state.training;
  $("train-result").hidden = !t;
  if (!t) return;
  $("train-words").innerHTML = "";
  for (const line of t.explanation) { const li = document.createElement("li"); li.textContent = line; $("train-words").appendChild(li); }
  const loo = document.querySelector("#train-loo tbody"); loo.innerHTML = "";
  $("train-loo").hidden = !t.loo.length;
  for (const r of t.loo) {
    const tr = document.createElement("tr");
    for (const v of [r.frames.join(", "), r.orientation_less.join(", ") || "-", r.error_mm.toFixed(1)]) {
      const td = document.createElement("td"); td.textContent = v; tr.appendChild(td);
    }
    loo.appendChild(tr);
  }
  const box = $("train-pictures"); box.innerHTML = "";
  if (!t.pictures.length) box.textContent = "The task model was loaded from the folder; train again to see the demonstrations reproduced.";
  for (const index of t.pictures) {
    const f = document.createElement("figure");
    f.innerHTML = `<a target="_blank"><img alt="demonstration ${index} reproduced"></a><figcaption>demonstration ${index}</figcaption>`;
    const src = url(`api/training/${index}.png?job=${state.job.id}`);
    f.querySelector("img").src = src; f.querySelector("a").href = src;
    box.appendChild(f);
  }
}

// --- 4 test -------------------------------------------------------------------------------------
$("btn-test-sim").addEventListener("click", async () => {
  try { await api("api/test/sim", {method: "POST"}); say("test-msg", ""); poll(); }
  catch (e) { say("test-msg", e.message, "error"); }
});
$("test-photo-file").addEventListener("change", async (event) => {
  const file = event.target.files[0];
  if (!file) return;
  try {
    const r = await api("api/photos", {body: file, headers: {"X-Filename": file.name, "Content-Type": "application/octet-stream"}});
    await api(`api/test/photo/${r.id}`, {method: "POST"});
    say("test-msg", ""); await refresh();
  } catch (e) { say("test-msg", e.message.startsWith(file.name) ? e.message : `${file.name}: ${e.message}`, "error"); }
  event.target.value = "";
});

let testShown = "";
let filmTimer = null;
function renderTest() {
  const t = state.test, words = $("test-words");
  if (!t) { words.textContent = ""; return; }
  words.textContent = t.words;
  words.className = "verdict " + (t.success ? "ok" : "fail");
  const key = JSON.stringify(t) + state.job.id;
  if (key === testShown) return;
  testShown = key;
  const box = $("test-pictures"); box.innerHTML = "";
  if (filmTimer) { clearInterval(filmTimer); filmTimer = null; }
  const captions = {before: "frames found and the planned path", after: "after the robot moved"};
  const figure = (which) => {
    const f = document.createElement("figure");
    f.innerHTML = `<a target="_blank"><img alt="${captions[which]}"></a><figcaption>${captions[which]}</figcaption>`;
    const src = url(`api/test/${which}.png?v=${Date.now()}`);
    f.querySelector("img").src = src; f.querySelector("a").href = src;
    box.appendChild(f);
  };
  if (t.pictures.includes("before")) figure("before");
  if (t.film > 0) {  // the arm executing the path, played in a loop
    const f = document.createElement("figure"), frames = [];
    f.innerHTML = `<img id="test-film" alt="the arm executing the path"><figcaption>the arm executing the path</figcaption>`;
    for (let k = 0; k < t.film; k++) { const img = new Image(); img.src = url(`api/test/film/${k}.jpg?v=${Date.now()}`); frames.push(img); }
    let k = 0;
    const show = () => { f.querySelector("img").src = frames[k].src; k = (k + 1) % frames.length; };
    show(); filmTimer = setInterval(show, 400);
    box.appendChild(f);
  }
  if (t.pictures.includes("after")) figure("after");
}

// --- the page's state ------------------------------------------------------------------------
function renderProgress(prefix, kind) {
  const job = state.job, running = job.state === "running" && job.kind === kind;
  $(prefix + "-progress").hidden = !running;
  if (running) $(prefix + "-stage").textContent = `${job.stage} (${job.elapsed_s.toFixed(0)} s)`;
  return running;
}

function render() {
  $("folder").textContent = "folder: " + state.folder;
  const sim = state.sim;
  $("record-nosim").hidden = !!sim; $("record-sim").hidden = !sim; $("test-sim").hidden = !sim;
  for (const el of document.querySelectorAll(".sim-only")) el.hidden = !sim;
  if (sim && sim.version !== sceneVersion) {
    if (sceneVersion >= 0 && waypoints.length) {  // clicked on a scene that is gone
      waypoints = []; history = []; renderWaypoints(); preview = null;
      say("record-msg", "The objects were moved (shuffled, or after a test): click the path again on the new scene.");
    }
    sceneVersion = sim.version;
    $("arm-note").hidden = true;
    $("scene-img").src = url("api/sim/image?v=" + sim.version);
    $("test-scene-img").src = url("api/sim/image?v=" + sim.version);
  }
  const listing = state.listing;
  $("folder-error").hidden = !listing.error; $("folder-error").textContent = listing.error || "";
  $("demo-count").textContent = `${listing.demos.length} saved`;
  const list = $("demo-list");
  if (list.dataset.n !== String(listing.demos.length)) {
    list.dataset.n = String(listing.demos.length); list.innerHTML = "";
    for (const d of listing.demos) {
      const f = document.createElement("figure");
      f.innerHTML = `<img alt="demonstration ${d.index}"><figcaption>demonstration ${d.index}</figcaption>`;
      f.querySelector("img").src = url(`api/demos/${d.index}/image`);
      list.appendChild(f);
    }
  }
  const training = renderProgress("train", "training"), testing = renderProgress("test", "test");
  $("btn-train").disabled = training; $("btn-test-sim").disabled = testing || !state.trained;
  const job = state.job;
  if (job.state === "failed" && job.kind === "training") say("train-msg", "Training failed: " + job.message, "error");
  if (job.state === "failed" && job.kind === "test") say("test-msg", "The test failed: " + job.message, "error");
  if (job.state === "done" && job.kind === "training" && $("train-msg").className !== "msg error") say("train-msg", `Trained in ${job.elapsed_s.toFixed(0)} s.`, "ok");
  renderTraining(); renderTest();
  for (const [id, name] of [["export-model", "task.model"], ["export-csv", "path.csv"], ["export-json", "path.json"]]) $(id).href = url("api/export/" + name);
  $("export-msg").textContent = state.trained ? (state.test && state.test.has_path ? "" : "The path files hold the last path planned in Test.") : "Train first: nothing to export yet.";
  drawScene();
}

async function refresh() {
  try { state = await api("api/state"); render(); }
  catch (e) { say("record-msg", e.message, "error"); }
}

let polling = false;
async function poll() {
  if (polling) return;
  polling = true;
  try {
    for (;;) {
      await refresh();
      if (state.job.state !== "running") break;
      await new Promise((r) => setTimeout(r, 500));
    }
  } finally { polling = false; }
}

window.addEventListener("resize", () => { drawScene(); drawPhoto(); });
showTab("record");
poll();

// Ctrl+Z (Cmd+Z) undoes the last click on the tab shown, outside text fields.
document.addEventListener("keydown", (event) => {
  if (!(event.ctrlKey || event.metaKey) || event.key.toLowerCase() !== "z") return;
  if (["INPUT", "TEXTAREA", "SELECT"].includes(document.activeElement.tagName)) return;
  if (!$("record").hidden) $("btn-undo").click();
  else if (!$("photos").hidden) $("photo-undo").click();
  else return;
  event.preventDefault();
});
