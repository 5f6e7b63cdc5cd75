// The page of `grasp view`: a plan's grasps in 3D (three.js, inlined above this script), a table
// of them and σ over the chosen task for the selected grasp. Everything it shows is in the JSON
// block #grasp-data; nothing is fetched.
"use strict";

(function () {
  const data = JSON.parse(document.getElementById("grasp-data").textContent);
  const started = performance.now();
  // for tests and scripts: the page's state and a way to step (filled in at the end)
  const view = (window.graspView = { ready: false, lastSelectMs: 0 });

  // ---------------------------------------------------------------- typed arrays from base64
  function bytes(text) {
    const raw = atob(text);
    const out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    return out.buffer;
  }
  const f32 = (t) => (t ? new Float32Array(bytes(t)) : new Float32Array(0));
  const u32 = (t) => (t ? new Uint32Array(bytes(t)) : new Uint32Array(0));
  const u16 = (t) => (t ? new Uint16Array(bytes(t)) : new Uint16Array(0));

  const G = data.grasps;
  const offsets = u32(G.offsets);
  const points = f32(G.points);
  const normals = f32(G.normals);
  const limits = f32(G.limits);
  const poses = G.poses ? f32(G.poses) : null;
  // patch contacts: the polygon of each contact (0 vertices for a point)
  const patchCounts = G.patches ? u32(G.patches.counts) : null;
  const patchVertices = G.patches ? f32(G.patches.vertices) : null;
  const patchStart = patchCounts ? new Uint32Array(patchCounts.length + 1) : null;
  if (patchCounts) for (let c = 0; c < patchCounts.length; c++) patchStart[c + 1] = patchStart[c] + patchCounts[c];
  const perTask = {};
  for (const t of data.tasks) {
    const e = G.tasks[t.name];
    perTask[t.name] = {
      forces: f32(e.forces),
      sigma: u16(e.sigma),
      scale: f32(e.sigma_scale),
      points: e.sigma_points,
    };
  }
  const unit = data.units.length || "";

  // ---------------------------------------------------------------- the 3D scene
  const canvas = document.getElementById("scene");
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  const size = data.size || 1;
  const centre = new THREE.Vector3(...data.centre);
  const camera = new THREE.PerspectiveCamera(40, 1, size / 1000, size * 100);
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.enableDamping = false;
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 1.1);
  scene.add(sun);
  const axes = new THREE.AxesHelper(0.25 * size);
  scene.add(axes);

  function geometry(mesh) {
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(f32(mesh.positions), 3));
    g.setIndex(new THREE.BufferAttribute(u32(mesh.indices), 1));
    g.computeVertexNormals();
    return g;
  }
  function material(colour, opacity) {
    return new THREE.MeshLambertMaterial({
      color: colour, transparent: opacity < 1, opacity, side: THREE.DoubleSide,
      depthWrite: opacity >= 1,
    });
  }

  const trueGroup = new THREE.Group();
  for (const m of data.object.true) trueGroup.add(new THREE.Mesh(geometry(m), material(0x9fb4c7, 0.55)));
  scene.add(trueGroup);
  const pieceGroup = new THREE.Group();
  const palette = [0xd98f5f, 0x5fa8d9, 0x8fd95f, 0xd95fb6, 0xd9c85f, 0x5fd9c1];
  data.object.pieces.forEach((m, k) => {
    pieceGroup.add(new THREE.Mesh(geometry(m), material(palette[k % palette.length], 0.45)));
  });
  pieceGroup.visible = false;
  scene.add(pieceGroup);
  // what stands around the object: the table (sand) and the scene's bodies (grey), faint
  for (const m of data.scene || []) {
    const table = m.name === "table";
    scene.add(new THREE.Mesh(geometry(m), material(table ? 0xd8c8a8 : 0x9a9a9a, table ? 0.35 : 0.25)));
  }

  // the hand: a URDF's own link meshes where it has them (collision shapes on a toggle), else
  // the links' collision shapes; the fingertips as the planner sees them
  const hasVisuals = data.shapes.some((m) => m.kind === "visual");
  const looks = { tip: [0xe3a857, 0.85], visual: [0xb8bcc4, 0.45], link: [0xa4a4a4, 0.35] };
  const hand = data.shapes.map((m) => {
    const [colour, opacity] = looks[m.kind] || looks.link;
    const mesh = new THREE.Mesh(geometry(m), material(colour, opacity));
    mesh.matrixAutoUpdate = false;
    mesh.visible = false;
    mesh.userData.kind = m.kind;
    scene.add(mesh);
    return mesh;
  });
  const shown = (mesh) => document.getElementById("hand").checked && !!poses &&
    (mesh.userData.kind !== "link" || !hasVisuals || document.getElementById("collision").checked);

  const contactGroup = new THREE.Group();
  scene.add(contactGroup);
  const dot = new THREE.SphereGeometry(0.018 * size, 12, 8);
  // contacts, normals and forces are drawn over everything, so a hand never hides them
  const dotMaterial = new THREE.MeshBasicMaterial({ color: 0x111111, depthTest: false, transparent: true });
  const labels = document.getElementById("labels");
  const onTop = (object) => {
    object.renderOrder = 10;
    // transparent, so they are drawn after the see-through object and hand, and last of those
    object.traverse((o) => { if (o.material) Object.assign(o.material, { depthTest: false, transparent: true }); });
    return object;
  };

  // ---------------------------------------------------------------- the view's state
  const state = { task: data.tasks.length ? data.tasks[0].name : null, row: 0, order: [], shown: [] };

  function placeHand(i) {
    const count = hand.length;
    for (let s = 0; s < count; s++) {
      const mesh = hand[s];
      if (!poses) { mesh.visible = false; continue; }
      const o = (i * count + s) * 12;
      const r = poses.subarray(o, o + 12);
      mesh.matrix.set(r[0], r[1], r[2], r[9], r[3], r[4], r[5], r[10], r[6], r[7], r[8], r[11], 0, 0, 0, 1);
      mesh.matrixWorldNeedsUpdate = true;
      mesh.visible = shown(mesh);
    }
  }

  function drawContacts(i) {
    for (const child of contactGroup.children.slice()) {
      contactGroup.remove(child);
      if (child.geometry && child.geometry !== dot) child.geometry.dispose();
    }
    const t = perTask[state.task];
    const normalLength = 0.18 * size;
    const forceLength = 0.3 * size; // a force at its contact's limit
    for (let c = offsets[i]; c < offsets[i + 1]; c++) {
      const p = new THREE.Vector3(points[3 * c], points[3 * c + 1], points[3 * c + 2]);
      const n = new THREE.Vector3(normals[3 * c], normals[3 * c + 1], normals[3 * c + 2]);
      const ball = new THREE.Mesh(dot, dotMaterial);
      ball.position.copy(p);
      ball.renderOrder = 10;
      contactGroup.add(ball);
      contactGroup.add(onTop(new THREE.ArrowHelper(n, p, normalLength, 0x2a6fdb, 0.2 * normalLength, 0.1 * normalLength)));
      if (t) {
        const f = new THREE.Vector3(t.forces[3 * c], t.forces[3 * c + 1], t.forces[3 * c + 2]);
        const length = f.length();
        if (Number.isFinite(length) && length > 0) {
          const scaled = (forceLength * length) / limits[c];
          const arrow = new THREE.ArrowHelper(f.normalize(), p, scaled, 0xd62728, 0.18 * scaled, 0.09 * scaled);
          contactGroup.add(onTop(arrow));
        }
      }
    }
    if (patchCounts) {
      for (let c = offsets[i]; c < offsets[i + 1]; c++) {
        const n = patchCounts[c];
        if (n < 2) continue;
        const ring = [];
        for (let v = 0; v <= n; v++) {
          const k = 3 * (patchStart[c] + (v % n));
          ring.push(patchVertices[k], patchVertices[k + 1], patchVertices[k + 2]);
        }
        const g = new THREE.BufferGeometry();
        g.setAttribute("position", new THREE.Float32BufferAttribute(ring, 3));
        contactGroup.add(onTop(new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0x111111 }))));
      }
    }
    labels.replaceChildren(...G.bodies[i].map((body) => {
      const tag = document.createElement("span");
      tag.textContent = body;
      return tag;
    }));
  }

  // each contact's body named beside it on the screen
  function placeLabels() {
    const i = state.row, w = canvas.clientWidth, h = canvas.clientHeight;
    [...labels.children].forEach((tag, k) => {
      const c = offsets[i] + k;
      const v = new THREE.Vector3(points[3 * c], points[3 * c + 1], points[3 * c + 2]).project(camera);
      tag.style.left = `${((v.x + 1) / 2) * w + 6}px`;
      tag.style.top = `${((1 - v.y) / 2) * h - 8}px`;
      tag.hidden = !document.getElementById("names").checked || v.z > 1;
    });
  }

  function resize() {
    const box = canvas.parentElement.getBoundingClientRect();
    const w = Math.max(200, Math.floor(box.width)), h = Math.max(200, Math.floor(box.height));
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }

  // from the side of the selected grasp: across its contacts' mean normal, a little above
  function resetView() {
    const d = 2.4 * size, i = state.row;
    const n = new THREE.Vector3();
    for (let c = offsets[i]; c < offsets[i + 1]; c++) n.add(new THREE.Vector3(normals[3 * c], normals[3 * c + 1], normals[3 * c + 2]));
    const up = new THREE.Vector3(0, 0, 1);
    let across = n.clone().cross(up);
    if (across.lengthSq() < 1e-12) across = new THREE.Vector3(1, 0, 0);
    across.normalize().multiplyScalar(0.9 * d).add(up.clone().multiplyScalar(0.4 * d));
    camera.position.copy(centre).add(across);
    camera.up.copy(up);
    controls.target.copy(centre);
    controls.update();
  }

  function render() {
    sun.position.copy(camera.position);
    renderer.render(scene, camera);
    drawScaleBar();
    placeLabels();
  }

  // a scale bar of a round length, about 100 px long at the orbit's centre
  function drawScaleBar() {
    const bar = document.getElementById("scale-bar");
    const distance = camera.position.distanceTo(controls.target);
    const height = renderer.domElement.clientHeight || 1;
    const perUnit = height / (2 * distance * Math.tan((camera.fov * Math.PI) / 360));
    const want = 100 / perUnit;
    const power = Math.pow(10, Math.floor(Math.log10(want)));
    const nice = [1, 2, 5, 10].map((m) => m * power).filter((v) => v <= want).pop() || power;
    bar.style.width = `${nice * perUnit}px`;
    document.getElementById("scale-label").textContent = `${+nice.toPrecision(3)} ${unit}`.trim();
  }

  controls.addEventListener("change", render);
  window.addEventListener("resize", () => { resize(); render(); });

  // ---------------------------------------------------------------- σ over the task
  function sigmaOf(i) {
    const t = perTask[state.task];
    if (!t || !t.points) return [];
    const out = new Array(t.points);
    const s = t.scale[i];
    for (let k = 0; k < t.points; k++) {
      const code = t.sigma[i * t.points + k];
      out[k] = code === 65535 ? NaN : (code / 32767 - 1) * s;
    }
    return out;
  }

  function drawSigma(i) {
    const plot = document.getElementById("sigma");
    const box = plot.getBoundingClientRect();
    const ratio = window.devicePixelRatio || 1;
    plot.width = Math.max(100, box.width * ratio);
    plot.height = Math.max(80, box.height * ratio);
    const ctx = plot.getContext("2d");
    ctx.scale(ratio, ratio);
    const w = plot.width / ratio, h = plot.height / ratio;
    ctx.clearRect(0, 0, w, h);
    const task = data.tasks.find((t) => t.name === state.task);
    const sigma = sigmaOf(i);
    const caption = document.getElementById("sigma-caption");
    if (!task || !sigma.length) { caption.textContent = ""; return; }
    const finite = sigma.filter((v) => Number.isFinite(v) && v >= 0);
    const top = Math.max(1.1, ...finite.map((v) => 1.08 * v));
    const left = 40, right = 8, up = 8, down = 22;
    const x = (k) => left + ((w - left - right) * k) / Math.max(1, sigma.length - 1);
    const y = (v) => h - down - ((h - up - down) * v) / top;
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(left, up); ctx.lineTo(left, h - down); ctx.lineTo(w - right, h - down); ctx.stroke();
    ctx.fillStyle = "#333"; ctx.font = "11px sans-serif";
    for (const v of [0, 0.5, 1].concat(top > 2 ? [Math.floor(top)] : [])) {
      ctx.fillText(v.toFixed(v % 1 ? 1 : 0), 6, y(v) + 4);
    }
    ctx.strokeStyle = "#d62728"; ctx.setLineDash([5, 4]);
    ctx.beginPath(); ctx.moveTo(left, y(1)); ctx.lineTo(w - right, y(1)); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "#d62728"; ctx.fillText("limit", w - right - 30, y(1) - 4);
    ctx.strokeStyle = "#1f4e9c"; ctx.lineWidth = 1.6;
    ctx.beginPath();
    let open = false;
    sigma.forEach((v, k) => {
      if (!Number.isFinite(v) || v < 0) { open = false; return; }
      if (open) ctx.lineTo(x(k), y(v)); else { ctx.moveTo(x(k), y(v)); open = true; }
    });
    ctx.stroke();
    ctx.fillStyle = "#1f4e9c"; // a sample with no finite neighbour draws no line: a dot
    const drawn = (v) => Number.isFinite(v) && v >= 0;
    sigma.forEach((v, k) => {
      if (drawn(v) && !drawn(sigma[k - 1]) && !drawn(sigma[k + 1])) ctx.fillRect(x(k) - 2, y(v) - 2, 4, 4);
    });
    ctx.fillStyle = "#c03030";
    sigma.forEach((v, k) => { if (v === -1) ctx.fillRect(x(k) - 2, h - down - 6, 4, 6); });
    ctx.fillStyle = "#333";
    const axis = task.kind === "box" ? "box vertex" : "sample";
    const binned = perTask[state.task].points < task.samples;
    const span = task.span ? `, t from ${+task.span[0].toPrecision(3)} to ${+task.span[1].toPrecision(3)}` : "";
    ctx.fillText(`${axis} (${task.samples}${span})${binned ? ", each point the largest σ of its bin (−1 if one cannot be balanced)" : ""}`, left, h - 6);
    const e = G.tasks[state.task];
    const q = e.quality[i];
    const limiting = e.limiting[i].length ? `limited by ${e.limiting[i].join(", ")}` : "";
    const peak = e.peak[i] != null ? ` at ${axis} ${e.peak[i]}` : "";
    caption.textContent = q == null ? `${state.task}: not computed` :
      q < 0 ? `${state.task}: cannot be balanced (${e.note[i]})` :
        `${state.task}: Q = ${q.toFixed(4)}${peak}; ${limiting}`;
  }

  // ---------------------------------------------------------------- the table
  const table = document.getElementById("grasps");
  const optima = {};
  for (const t of data.tasks) {
    if (t.optimal != null) (optima[String(t.optimal)] ||= []).push(`${t.name}`);
    if (t.robust_optimal != null) (optima[String(t.robust_optimal)] ||= []).push(`${t.name} (robust)`);
  }
  const hasRobust = data.tasks.some((t) => G.tasks[t.name].robust.some((v) => v != null));
  const metricNames = Object.keys(G.metrics);
  const fmt = (v) => (v == null ? "—" : v < 0 ? "−1" : v.toFixed(4));

  function buildTable() {
    const head = ["", "id", "placement"]
      .concat(data.tasks.map((t) => `Q ${t.name}`))
      .concat(hasRobust ? data.tasks.map((t) => `robust Q ${t.name}`) : [])
      .concat(metricNames);
    table.tHead.innerHTML = "<tr>" + head.map((h) => `<th>${escape(h)}</th>`).join("") + "</tr>";
    const rows = [];
    for (let i = 0; i < G.count; i++) {
      const id = String(G.ids[i]);
      const star = optima[id] ? `<span class="star" title="optimum of ${escape(optima[id].join(", "))}">★</span>` : "";
      const cells = [star, escape(id), escape(G.placement[i])]
        .concat(data.tasks.map((t) => fmt(G.tasks[t.name].quality[i])))
        .concat(hasRobust ? data.tasks.map((t) => fmt(G.tasks[t.name].robust[i])) : [])
        .concat(metricNames.map((m) => (G.metrics[m][i] == null ? "—" : G.metrics[m][i].toPrecision(4))));
      rows.push(`<tr data-i="${i}">` + cells.map((c) => `<td>${c}</td>`).join("") + "</tr>");
    }
    table.tBodies[0].innerHTML = rows.join("");
  }

  function escape(text) {
    return String(text).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  }

  // rows in the order of the chosen task's Q (balanced first, smallest first), then filtered
  function arrange() {
    const q = state.task ? G.tasks[state.task].quality : [];
    const key = (i) => (q[i] == null ? 3e300 : q[i] < 0 ? 2e300 : q[i]);
    const order = [...Array(G.count).keys()].sort((a, b) => key(a) - key(b) || a - b);
    const text = document.getElementById("filter").value.trim().toLowerCase();
    const balanced = document.getElementById("balanced").checked;
    state.shown = order.filter((i) => {
      if (balanced && !(q[i] >= 0)) return false;
      if (!text) return true;
      return String(G.ids[i]).toLowerCase().includes(text) || G.placement[i].toLowerCase().includes(text) ||
        (optima[String(G.ids[i])] || []).join(" ").toLowerCase().includes(text);
    });
    const body = table.tBodies[0];
    const byIndex = new Map([...body.rows].map((r) => [Number(r.dataset.i), r]));
    const fragment = document.createDocumentFragment();
    const visible = new Set(state.shown);
    for (const i of state.shown) fragment.appendChild(byIndex.get(i));
    for (const i of order) if (!visible.has(i)) { const r = byIndex.get(i); r.hidden = true; fragment.appendChild(r); }
    for (const i of state.shown) byIndex.get(i).hidden = false;
    body.appendChild(fragment);
    document.getElementById("count").textContent = `${state.shown.length} of ${G.count} grasps`;
  }

  function select(i) {
    const t0 = performance.now();
    state.row = i;
    for (const r of table.querySelectorAll("tr.selected")) r.classList.remove("selected");
    const row = table.tBodies[0].querySelector(`tr[data-i="${i}"]`);
    if (row) { row.classList.add("selected"); row.scrollIntoView({ block: "nearest" }); }
    placeHand(i);
    drawContacts(i);
    drawSigma(i);
    const id = String(G.ids[i]);
    document.getElementById("selected").textContent =
      `grasp ${id}` + (optima[id] ? ` — optimum of ${optima[id].join(", ")}` : "") + ` — ${G.placement[i]}`;
    render();
    view.lastSelectMs = performance.now() - t0;
  }

  function step(delta) {
    const at = state.shown.indexOf(state.row);
    const next = state.shown[Math.min(state.shown.length - 1, Math.max(0, (at < 0 ? 0 : at) + delta))];
    if (next != null) select(next);
  }

  table.tBodies[0].addEventListener("click", (ev) => {
    const row = ev.target.closest("tr");
    if (row) select(Number(row.dataset.i));
  });
  document.addEventListener("keydown", (ev) => {
    if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
    if (ev.key === "ArrowDown" || ev.key === "j") { step(1); ev.preventDefault(); }
    if (ev.key === "ArrowUp" || ev.key === "k") { step(-1); ev.preventDefault(); }
  });

  // ---------------------------------------------------------------- the controls
  const taskSelect = document.getElementById("task");
  for (const t of data.tasks) taskSelect.add(new Option(`${t.name} (${t.kind}, ${t.samples})`, t.name));
  taskSelect.addEventListener("change", () => {
    state.task = taskSelect.value;
    arrange();
    select(state.shown.length ? state.shown[0] : state.row);
  });
  document.getElementById("filter").addEventListener("input", arrange);
  document.getElementById("balanced").addEventListener("change", arrange);
  document.getElementById("pieces").addEventListener("change", (ev) => { pieceGroup.visible = ev.target.checked; render(); });
  document.getElementById("mesh").addEventListener("change", (ev) => { trueGroup.visible = ev.target.checked; render(); });
  for (const id of ["hand", "collision"]) {
    document.getElementById(id).addEventListener("change", () => {
      for (const m of hand) m.visible = shown(m);
      render();
    });
  }
  document.getElementById("collision-box").hidden = !hasVisuals;
  document.getElementById("reset").addEventListener("click", () => { resetView(); render(); });
  document.getElementById("names").addEventListener("change", render);
  document.getElementById("shot").addEventListener("click", () => {
    render();
    const link = document.createElement("a");
    link.download = `${data.scenario.name}-grasp-${G.ids[state.row]}.png`;
    link.href = renderer.domElement.toDataURL("image/png");
    link.click();
  });

  // ---------------------------------------------------------------- the header
  document.getElementById("title").textContent = `${data.scenario.name}: ${G.count} grasps`;
  document.getElementById("about").textContent =
    `${data.generator} · scenario ${data.scenario.file || data.scenario.name} (${data.scenario.fingerprint.slice(0, 12)}) · ` +
    `plan ${data.plan.file}` + (G.count < data.plan.grasps ? ` (${G.count} of its ${data.plan.grasps} grasps kept)` : "");
  document.getElementById("settings").textContent = JSON.stringify(data.plan.settings, null, 2);
  const notes = document.getElementById("notes");
  for (const n of data.notes) { const li = document.createElement("li"); li.textContent = n; notes.appendChild(li); }

  buildTable();
  arrange();
  resize();
  const first = data.tasks.length && data.tasks[0].optimal != null
    ? G.ids.findIndex((id) => String(id) === String(data.tasks[0].optimal)) : state.shown[0] ?? 0;
  state.row = first < 0 ? 0 : first;
  resetView();
  select(state.row);

  Object.defineProperties(view, {
    selected: { get: () => state.row },
    shown: { get: () => state.shown.length },
    task: { get: () => state.task },
  });
  Object.assign(view, { select, step, loadMs: performance.now() - started, ready: true });
})();
