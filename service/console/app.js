// taskkb web console (issue 6 part 3): plain JavaScript over the public HTTP API.
// No framework, no build step; every error shows the service's {"detail"} text.
"use strict";

const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";

// ---------------------------------------------------------------- HTTP
function token() { return sessionStorage.getItem("taskkb-token") || ""; }

async function api(method, path, body, accept) {
  const headers = { "Accept": accept || "application/json" };
  if (token()) headers["Authorization"] = "Bearer " + token();
  const init = { method, headers };
  if (body !== undefined) {
    headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let resp;
  try {
    resp = await fetch(path, init);
  } catch (e) {
    throw new Error("the service did not answer (" + e.message + ")");
  }
  const text = await resp.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch (e) { data = text; }
  if (!resp.ok) {
    const detail = data && typeof data === "object" && data.detail !== undefined
      ? (typeof data.detail === "string" ? data.detail : JSON.stringify(data.detail))
      : (text || resp.statusText);
    throw new Error(resp.status + ": " + detail);
  }
  return data;
}

function showError(e) {
  const box = $("error");
  box.textContent = e && e.message ? e.message : String(e);
  box.hidden = false;
}
function clearError() { $("error").hidden = true; $("error").textContent = ""; }

// wrap an async handler: clears the last error, shows a new one
function guarded(fn) {
  return async (ev) => {
    if (ev && ev.preventDefault) ev.preventDefault();
    clearError();
    try { await fn(ev); } catch (e) { showError(e); }
  };
}

function el(tag, attrs, ...children) {
  const n = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "class") n.className = v; else n.setAttribute(k, v);
  }
  for (const c of children) n.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return n;
}

function fillTable(table, head, rows) {
  table.replaceChildren();
  const tr = el("tr");
  for (const h of head) tr.append(el("th", {}, h));
  table.append(tr);
  for (const row of rows) {
    const r = el("tr");
    for (const c of row) r.append(el("td", {}, c === null || c === undefined ? "" : c));
    table.append(r);
  }
}

function fillSelect(select, values, keep) {
  const old = select.value;
  select.replaceChildren(...values.map((v) => el("option", { value: v }, v)));
  if (keep && values.includes(old)) select.value = old;
}

// ---------------------------------------------------------------- tabs
function showTab(name) {
  for (const b of document.querySelectorAll("#tabs button"))
    b.classList.toggle("active", b.dataset.tab === name);
  for (const s of document.querySelectorAll("section.tab")) s.hidden = s.id !== name;
  const load = { browse: loadActivities, infer: loadGraphs, run: loadRunChoices }[name];
  if (load) guarded(load)();
}

// ---------------------------------------------------------------- Teach
const teach = { session: null, at: null, world: null, view: null };

function say(cls, text) {
  const chat = $("chat");
  chat.append(el("div", { class: cls }, text));
  chat.scrollTop = chat.scrollHeight;
}

async function newDialog() {
  const world = $("teach-world").value || "lab";
  const r = await api("POST", "/dialog", { world });
  teach.session = r.session;
  $("chat").replaceChildren();
  say("note", "(new dialog " + r.session + " in the " + world + " world)");
}

async function sendUtterance() {
  const text = $("chat-text").value.trim();
  if (!text) return;
  if (!teach.session) await newDialog();
  const body = { text };
  if (teach.at) body.teacher_at = teach.at;
  say("you", text);
  $("chat-text").value = "";
  let r;
  try {
    r = await api("POST", "/dialog/" + encodeURIComponent(teach.session), body);
  } catch (e) {
    if (e.message.startsWith("404")) teach.session = null;  // the session is gone: start anew next time
    throw e;
  }
  for (const line of r.replies) say("robot", line);
  $("chat-mode").textContent = r.mode;
  $("chat-training").textContent = r.training === null ? "-" : r.training;
}

async function loadWorld(name) {
  teach.world = await api("GET", "/console/api/worlds/" + encodeURIComponent(name));
  drawMap();
}

function mapView(world, canvas) {
  const pts = [];
  for (const xy of Object.values(world.locations)) pts.push(xy);
  for (const o of world.obstacles) pts.push(o.from, o.to);
  for (const t of world.targets) pts.push(t.at);
  if (Array.isArray(world.robot.at)) pts.push(world.robot.at);
  if (!pts.length) pts.push([0, 0], [1, 1]);
  let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
  for (const [x, y] of pts) { x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y); }
  const pad = 1;
  x0 -= pad; y0 -= pad; x1 += pad; y1 += pad;
  const s = Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
  const ox = (canvas.width - s * (x1 - x0)) / 2, oy = (canvas.height - s * (y1 - y0)) / 2;
  return {
    toPx: ([x, y]) => [ox + (x - x0) * s, canvas.height - oy - (y - y0) * s],
    toWorld: (px, py) => [x0 + (px - ox) / s, y0 + (canvas.height - oy - py) / s],
  };
}

function drawMap() {
  const canvas = $("map"), g = canvas.getContext("2d"), w = teach.world;
  g.clearRect(0, 0, canvas.width, canvas.height);
  if (!w) return;
  const v = teach.view = mapView(w, canvas);
  g.strokeStyle = "#555"; g.lineWidth = 3;
  for (const o of w.obstacles) {
    const [a, b] = [v.toPx(o.from), v.toPx(o.to)];
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
  }
  g.font = "12px sans-serif";
  for (const [label, xy] of Object.entries(w.locations)) {
    const [px, py] = v.toPx(xy);
    g.fillStyle = "#1c5d99"; g.beginPath(); g.arc(px, py, 5, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#222"; g.fillText(label, px + 7, py - 4);
  }
  for (const t of w.targets) {
    const [px, py] = v.toPx(t.at);
    g.fillStyle = t.color || "#999"; g.fillRect(px - 5, py - 5, 10, 10);
  }
  const robot = Array.isArray(w.robot.at) ? w.robot.at : w.locations[w.robot.at];
  if (robot) {
    const [px, py] = v.toPx(robot);
    g.strokeStyle = "#d9480f"; g.lineWidth = 2;
    g.beginPath(); g.arc(px, py, 8, 0, 2 * Math.PI); g.stroke();
    g.fillStyle = "#d9480f"; g.fillText("robot", px + 9, py + 14);
  }
  if (Array.isArray(teach.at)) {
    const [px, py] = v.toPx(teach.at);
    g.fillStyle = "#2b8a3e"; g.beginPath(); g.arc(px, py, 7, 0, 2 * Math.PI); g.fill();
    g.fillText("you", px + 9, py + 4);
  }
}

function mapClick(ev) {
  if (!teach.view) return;
  const canvas = $("map"), r = canvas.getBoundingClientRect();
  const px = (ev.clientX - r.left) * canvas.width / r.width;
  const py = (ev.clientY - r.top) * canvas.height / r.height;
  const [x, y] = teach.view.toWorld(px, py);
  teach.at = [Math.round(x * 100) / 100, Math.round(y * 100) / 100];
  $("teacher-at").textContent = "[" + teach.at.join(", ") + "]";
  drawMap();
}

// ---------------------------------------------------------------- structures as graphs
// Every structure becomes {nodes: [{id, label, shape}], edges: [{from, to, label, color, dash}]}.
const LINK_COLORS = { permanent: "#c92a2a", enabling: "#2b8a3e", ordering: "#1c5d99" };

function condText(c) { return c ? (c.text || ((c.negated ? "not " : "") + c.predicate + " " + (c.subject || ""))) : ""; }

function taskGraph(s) {
  const nodes = [], edges = [];
  nodes.push({ id: "@start", label: "start", shape: "end" });
  if (s.first) edges.push({ from: "@start", to: s.first });
  const ends = new Set();
  const target = (t) => {
    if (t === "exit" || t === "fail") { ends.add(t); return "@" + t; }
    return t;
  };
  for (const it of s.items) {
    // an item's own words ("go to the door") tell its parameters; the bare activity does not
    let label = it.text || it.activity || it.kind;
    if (it.kind !== "activity") label = it.kind + (it.condition ? ": " + condText(it.condition) : "") + (it.activity ? " " + it.activity : "");
    if (it.permanent && it.permanent.length) label += " [while " + it.permanent.map(condText).join(", ") + "]";
    if (it.enabling && it.enabling.length) label += " [if " + it.enabling.map(condText).join(", ") + "]";
    nodes.push({ id: it.id, label, shape: ["exit", "fail"].includes(it.kind) ? "end" : (it.kind === "activity" ? "box" : "diamond") });
    if (it.on_success) edges.push({ from: it.id, to: target(it.on_success), label: "success", color: "#2b8a3e" });
    if (it.on_failure) edges.push({ from: it.id, to: target(it.on_failure), label: "failure", color: "#c92a2a", dash: true });
  }
  for (const e of ends) nodes.push({ id: "@" + e, label: e, shape: "end" });
  (s.contingencies || []).forEach((c, i) => {
    const id = "@c" + i;
    nodes.push({ id, label: "meanwhile if " + condText(c.event) + ": " + c.activity + (c.resume ? " (resume)" : ""), shape: "diamond" });
    edges.push({ from: "@start", to: id, label: "meanwhile", color: "#9c36b5", dash: true });
  });
  return { nodes, edges, legend: "green: success · red dashed: failure · purple: contingency" };
}

function todoGraph(s) {
  const nodes = [{ id: "@t", label: s.label + " (round robin, " + s.max_num_tries + " tries)", shape: "end" }];
  const edges = [];
  s.items.forEach((it, i) => {
    nodes.push({ id: "i" + i, label: it.activity, shape: "box" });
    edges.push({ from: "@t", to: "i" + i, label: String(i + 1) });
  });
  return { nodes, edges, legend: "a todolist: its items, tried in turn" };
}

function networkGraph(s) {
  const nodes = s.nodes.map((n) => ({ id: n.id, label: n.behavior + (n.salient ? " *" : ""), shape: "box" }));
  const edges = s.links.map((l) => ({ from: l.from, to: l.to, color: LINK_COLORS[l.type] || "#555", label: l.type, dash: l.type === "ordering" }));
  return { nodes, edges, legend: "red: permanent · green: enabling · blue dashed: ordering · * salient" };
}

function taskgraphGraph(s) {
  const nodes = s.nodes.map((n) => ({ id: n, label: n, shape: ["Start", "End"].includes(n) ? "end" : "box" }));
  const edges = s.edges.map((e) => ({
    from: e.from, to: e.to, label: String(e.weight) + (e.properties && e.properties.length ? " " + e.properties.map((p) => p.property + (p.variable ? "?" : "")).join(",") : ""),
  }));
  return { nodes, edges, legend: "edge labels: weight (times seen) and properties changed; ? = variable" };
}

function taskmapGraph(s) {
  const nodes = [{ id: "@s", label: "start", shape: "end" }], edges = [];
  let prev = "@s";
  s.steps.forEach((st, i) => {
    nodes.push({ id: "s" + i, label: st.primitive + " " + st.object + " @ " + st.zone, shape: "box" });
    edges.push({ from: prev, to: "s" + i }); prev = "s" + i;
  });
  nodes.push({ id: "@f", label: "final state", shape: "end" });
  edges.push({ from: prev, to: "@f" });
  return { nodes, edges, legend: "a task map: its steps in order" };
}

function structureGraph(s) {
  if (s.edges && s.name !== undefined) return taskgraphGraph(s);
  if (s.links) return networkGraph(s);
  if (s.steps) return taskmapGraph(s);
  if (s.max_num_tries !== undefined) return todoGraph(s);
  if (s.items) return taskGraph(s);
  return { nodes: [{ id: "x", label: s.label || "?", shape: "box" }], edges: [], legend: "" };
}

// break a label into at most `most` lines of about `width` characters, at spaces
function wrap(text, width, most) {
  const lines = [];
  let line = "";
  for (const word of text.split(/\s+/)) {
    if (line && (line + " " + word).length > width) { lines.push(line); line = word; } else line = line ? line + " " + word : word;
  }
  if (line) lines.push(line);
  if (lines.length > most) { lines.length = most; lines[most - 1] = lines[most - 1].slice(0, width - 1) + "…"; }
  return lines;
}

// layered layout: a node's layer is its depth in a BFS from the roots; back edges curve
function drawGraph(container, g) {
  const layer = {}, order = [];
  const incoming = new Set(g.edges.map((e) => e.to));
  const roots = g.nodes.filter((n) => !incoming.has(n.id)).map((n) => n.id);
  if (!roots.length && g.nodes.length) roots.push(g.nodes[0].id);
  const queue = roots.map((r) => { layer[r] = 0; return r; });
  while (queue.length) {
    const id = queue.shift(); order.push(id);
    for (const e of g.edges) if (e.from === id && layer[e.to] === undefined) { layer[e.to] = layer[id] + 1; queue.push(e.to); }
    if (!queue.length) {
      const rest = g.nodes.find((n) => layer[n.id] === undefined);
      if (rest) { layer[rest.id] = 0; queue.push(rest.id); }
    }
  }
  const layers = [];
  for (const id of order) (layers[layer[id]] = layers[layer[id]] || []).push(id);
  const W = 200, H = 90, BW = 180, BH = 46;
  const pos = {};
  const M = 70;  // room on the left for loops
  const width = Math.max(1, ...layers.map((l) => l.length)) * W + M + 20;
  layers.forEach((ids, li) => ids.forEach((id, i) => {
    pos[id] = [M + (width - M - 20 - ids.length * W) / 2 + i * W + W / 2, 30 + li * H + BH / 2];
  }));
  const svg = document.createElementNS(SVGNS, "svg");
  svg.setAttribute("width", width); svg.setAttribute("height", layers.length * H + 40);
  const mk = (tag, attrs, text) => {
    const n = document.createElementNS(SVGNS, tag);
    for (const [k, v] of Object.entries(attrs)) n.setAttribute(k, v);
    if (text !== undefined) n.textContent = text;
    svg.append(n); return n;
  };
  const defs = mk("defs", {});
  const colors = new Set(g.edges.map((e) => e.color || "#555"));
  const markerId = (c) => "arrow" + c.replace("#", "");
  for (const c of colors) {
    const m = document.createElementNS(SVGNS, "marker");
    for (const [k, v] of Object.entries({ id: markerId(c), viewBox: "0 0 10 10", refX: 10, refY: 5, markerWidth: 7, markerHeight: 7, orient: "auto" })) m.setAttribute(k, v);
    const p = document.createElementNS(SVGNS, "path"); p.setAttribute("d", "M0,0 L10,5 L0,10 z"); p.setAttribute("fill", c);
    m.append(p); defs.append(m);
  }
  for (const e of g.edges) {
    const a = pos[e.from], b = pos[e.to];
    if (!a || !b) continue;
    const c = e.color || "#555";
    let d, lx, ly;
    if (e.from === e.to) {
      d = `M${a[0] + BW / 2},${a[1]} C${a[0] + BW / 2 + 50},${a[1] - 40} ${a[0] + BW / 2 + 50},${a[1] + 40} ${a[0] + BW / 2},${a[1] + 5}`;
      lx = a[0] + BW / 2 + 30; ly = a[1];
    } else if (layer[e.to] > layer[e.from]) {
      d = `M${a[0]},${a[1] + BH / 2} L${b[0]},${b[1] - BH / 2}`;
      lx = (a[0] + b[0]) / 2 + 4; ly = (a[1] + b[1]) / 2;
    } else if (layer[e.to] === layer[e.from]) {  // within a layer: side to side
      const dir = b[0] > a[0] ? 1 : -1;
      d = `M${a[0] + dir * BW / 2},${a[1]} L${b[0] - dir * BW / 2},${b[1]}`;
      lx = null;  // the gap is too narrow for a label: the colour says the type
    } else {  // back edge (a loop): curve round the left side, clear of the layer's other nodes
      const bend = Math.min(a[0], b[0]) - BW / 2 - 50;
      d = `M${a[0] - BW / 2},${a[1]} C${bend},${a[1]} ${bend},${b[1]} ${b[0] - BW / 2},${b[1]}`;
      lx = bend + 2; ly = (a[1] + b[1]) / 2;
    }
    mk("path", { d, fill: "none", stroke: c, "stroke-width": 1.6, "stroke-dasharray": e.dash ? "5,3" : "", "marker-end": `url(#${markerId(c)})`, class: "edge" });
    if (e.label && lx !== null) mk("text", { x: lx, y: ly, "font-size": 11, fill: c }, e.label);
  }
  for (const n of g.nodes) {
    const p = pos[n.id]; if (!p) continue;
    const fill = n.shape === "end" ? "#eef1f4" : n.shape === "diamond" ? "#fff4e0" : "#e8f0f8";
    mk("rect", { x: p[0] - BW / 2, y: p[1] - BH / 2, width: BW, height: BH, rx: n.shape === "end" ? 18 : 4, fill, stroke: "#667", class: "node", "data-label": n.label });
    svg.lastChild.append(Object.assign(document.createElementNS(SVGNS, "title"), { textContent: n.label }));
    const lines = wrap(n.label, 27, 3);
    lines.forEach((t, i) => mk("text", { x: p[0], y: p[1] + 4 + (i - (lines.length - 1) / 2) * 12, "text-anchor": "middle", "font-size": 11 }, t));
  }
  container.replaceChildren(svg);
}

// ---------------------------------------------------------------- Browse
// entry: {label, kind, path, iri}; current: the live structure; versions: GET .../versions.
// seq/vseq number the requests so a slow answer for an earlier click never overwrites a later one.
const browse = { entries: [], entry: null, current: null, versions: [], seq: 0, vseq: 0 };

async function loadActivities() {
  const [acts, graphs] = await Promise.all([api("GET", "/activities"), api("GET", "/graphs")]);
  const list = $("activity-list");
  list.replaceChildren();
  const entries = browse.entries = acts.map((a) => ({ label: a.label, kind: a.kind, path: "/activities/", iri: a.iri }))
    .concat(graphs.map((g) => ({ label: g.name, kind: "task graph", path: "/graphs/", iri: g.iri })));
  for (const a of entries) {
    const li = el("li", {}, el("span", { class: "kind" }, a.kind), a.label);
    li.dataset.label = a.label;
    li.dataset.path = a.path;
    li.addEventListener("click", guarded(() => selectEntry(a)));
    list.append(li);
  }
  if (!entries.length) list.append(el("li", {}, "(nothing stored yet)"));
}

async function selectEntry(a) {
  for (const x of $("activity-list").children)
    x.classList.toggle("selected", x.dataset.label === a.label && x.dataset.path === a.path);
  await showStructure(a);
}

function drawStructure(s) {
  const g = structureGraph(s);
  drawGraph($("graph"), g);
  $("legend").textContent = g.legend;
}

async function showStructure(a) {
  const seq = ++browse.seq;
  browse.vseq++;
  const s = await api("GET", a.path + encodeURIComponent(a.label));
  if (seq !== browse.seq) return;
  Object.assign(browse, { entry: a, current: s, versions: [] });
  $("browse-title").textContent = a.label + " (" + a.kind + ")";
  $("browse-desc").textContent = "";
  $("browse-desc").hidden = false;
  $("version-caption").hidden = true;
  drawStructure(s);
  $("history").hidden = true;
  const isActivity = a.path === "/activities/";
  // a task graph's answer carries no provenance: ask the KB by SPARQL (PROV-O triples)
  const prov = isActivity ? s.provenance : await graphProvenance(a.iri);
  if (seq !== browse.seq) return;
  renderProvenance(prov, a);
  if (!isActivity) {
    showHistoryNote("Earlier versions of a task graph are kept in the KB (tk:versionOf, see SPARQL) but not served over HTTP, so they are not drawn here.");
    return;
  }
  const [versions, desc] = await Promise.all([
    api("GET", "/activities/" + encodeURIComponent(a.label) + "/versions").catch(() => null),
    api("GET", "/activities/" + encodeURIComponent(a.label) + "/description").catch(() => null),  // not every kind has one
  ]);
  if (seq !== browse.seq) return;
  if (desc) $("browse-desc").textContent = desc.text;
  if (versions) renderVersions(versions.versions);
}

function when(iso) { return iso ? iso.replace("T", " ").replace(/Z$/, " UTC") : "an unknown time"; }

function shortIri(iri) { return iri.replace("http://taskkb.org/kb/", "kb:").replace("http://taskkb.org/ontology#", "tk:"); }

// a link that selects a stored activity or task graph in the list
function entryLink(e) {
  const a = el("a", { href: "#", class: "ref", "data-label": e.label, "data-path": e.path }, e.label + " (" + e.kind + ")");
  a.addEventListener("click", guarded(() => selectEntry(e)));
  return a;
}

// what one prov:wasDerivedFrom IRI was: a stored structure (a link), a demonstration record
// (its position, teacher and time; a link to its structure unless that is the one shown), or an IRI
function sourceNodes(iri, p, selected) {
  const byIri = (x) => browse.entries.find((e) => e.iri === x);
  const e = byIri(iri);
  if (e) return [entryLink(e)];
  const m = /^(.*)\/demonstration\/(\d+)$/.exec(iri);
  const demo = (p.demonstrations || []).find((d) => d.iri === iri);
  if (m || demo) {
    const d = demo || {};
    const bits = [];
    if (d.agent) bits.push("by " + d.agent);
    if (d.time) bits.push(when(d.time));
    if (d.steps !== null && d.steps !== undefined) bits.push(d.steps + " steps");
    const out = ["demonstration " + (d.position !== undefined ? d.position : m[2]) + (bits.length ? " (" + bits.join(", ") + ")" : "")];
    const root = m && byIri(m[1]);
    if (root && root.iri !== selected.iri) out.push(" of ", entryLink(root));
    return out;
  }
  return [el("code", {}, shortIri(iri))];
}

function renderProvenance(p, a) {
  const box = $("provenance");
  box.replaceChildren();
  box.hidden = false;
  if (!p) {
    box.append(el("p", { id: "prov-who" }, "no provenance recorded (stored before taskkb kept it)"));
    return;
  }
  box.append(el("p", { id: "prov-who" }, "taught by ", el("b", { class: "agent" }, p.agent || "unknown"),
    " on " + when(p.time) + ", by ", el("b", { class: "how" }, p.how || "unknown means")));
  const from = p.derived_from || [];
  if (!from.length) return;
  const line = el("p", { id: "prov-from" }, "derived from: ");
  const LIMIT = 8;  // a graph may have learned from hundreds of demonstrations
  from.slice(0, LIMIT).forEach((iri, i) => {
    if (i) line.append("; ");
    line.append(...sourceNodes(iri, p, a));
  });
  if (from.length > LIMIT) line.append("; … and " + (from.length - LIMIT) + " more");
  box.append(line);
}

function sparqlValue(b, v) { return b[v] ? b[v].value : null; }
// the KB writes xsd:dateTime in UTC without a zone (as tk:createdAt always was)
function utc(t) { return t && !/(Z|[+-]\d\d:\d\d)$/.test(t) ? t + "Z" : t; }

async function graphProvenance(iri) {
  if (!iri || /[<>"\s{}]/.test(iri)) return null;
  const ask = (q) => api("GET", "/sparql?query=" + encodeURIComponent(q), undefined, "application/sparql-results+json");
  const [root, demos] = await Promise.all([
    ask(`SELECT ?who ?when ?how WHERE { OPTIONAL { <${iri}> prov:wasAttributedTo ?a . ?a rdfs:label ?who } ` +
        `OPTIONAL { <${iri}> prov:generatedAtTime ?when } OPTIONAL { <${iri}> tk:learnedBy ?how } } ORDER BY ?when LIMIT 1`),
    ask(`SELECT ?d ?k ?who ?when ?steps WHERE { <${iri}> prov:wasDerivedFrom ?d . OPTIONAL { ?d tk:position ?k } ` +
        `OPTIONAL { ?d prov:wasAttributedTo ?a . ?a rdfs:label ?who } OPTIONAL { ?d prov:generatedAtTime ?when } ` +
        `OPTIONAL { ?d tk:stepCount ?steps } } ORDER BY ?k`),
  ]);
  const r = root.results.bindings[0] || {};
  if (!r.who && !r.when && !r.how) return null;
  const seen = new Set(), demonstrations = [];
  for (const b of demos.results.bindings) {
    const d = sparqlValue(b, "d");
    if (seen.has(d)) continue;
    seen.add(d);
    const k = sparqlValue(b, "k"), steps = sparqlValue(b, "steps");
    demonstrations.push({ iri: d, position: k === null ? undefined : Number(k), agent: sparqlValue(b, "who"),
      time: utc(sparqlValue(b, "when")), steps: steps === null ? null : Number(steps) });
  }
  return { agent: sparqlValue(r, "who"), time: utc(sparqlValue(r, "when")), how: sparqlValue(r, "how"),
    derived_from: demonstrations.map((d) => d.iri), demonstrations };
}

function showHistoryNote(text) {
  $("versions").replaceChildren();
  $("history-note").textContent = text;
  $("history").hidden = false;
}

function versionStatus(v) {
  return v.reason === "current" ? "current" : v.reason + " at " + when(v.invalidated);
}

function renderVersions(versions) {
  browse.versions = versions;
  const table = $("versions");
  table.replaceChildren(el("tr", {}, ...["version", "taught by", "how", "stored", "status"].map((h) => el("th", {}, h))));
  for (const v of versions) {
    const b = el("button", { type: "button", class: "version-link", "data-number": String(v.number) }, "version " + v.number);
    b.addEventListener("click", guarded(() => (v.reason === "current" ? showCurrent() : showVersion(v))));
    const tr = el("tr", { "data-number": String(v.number), "data-reason": v.reason },
      el("td", {}, b), el("td", {}, v.agent || ""), el("td", {}, v.how || ""), el("td", {}, when(v.time)), el("td", {}, versionStatus(v)));
    if (v.reason === "current") tr.classList.add("current");
    table.append(tr);
  }
  $("history-note").textContent = versions.length > 1
    ? "Click a version to draw it."
    : "Only one version so far: replacing or deleting it keeps this one here.";
  $("history").hidden = false;
  markShown(versions.find((v) => v.reason === "current"));
}

function markShown(v) {
  for (const tr of $("versions").querySelectorAll("tr[data-number]"))
    tr.classList.toggle("shown", !!v && tr.dataset.number === String(v.number));
}

async function showVersion(v) {
  const a = browse.entry, seq = browse.seq, vseq = ++browse.vseq;
  const s = await api("GET", "/activities/" + encodeURIComponent(a.label) + "/versions/" + v.number);
  if (seq !== browse.seq || vseq !== browse.vseq) return;
  const meta = s.version || v;
  $("version-text").textContent = "version " + meta.number + " of " + browse.versions.length + " — " + versionStatus(meta) +
    " (taught by " + (meta.agent || "unknown") + ", by " + (meta.how || "unknown means") + ", stored " + when(meta.time) + ")";
  $("version-caption").hidden = false;
  // the description and the provenance line are the live version's; the caption tells this one's
  $("browse-desc").hidden = true;
  $("provenance").hidden = true;
  drawStructure(s);
  markShown(v);
}

function showCurrent() {
  browse.vseq++;
  if (!browse.current) return;
  $("version-caption").hidden = true;
  $("browse-desc").hidden = false;
  $("provenance").hidden = false;
  drawStructure(browse.current);
  markShown(browse.versions.find((v) => v.reason === "current"));
}

// ---------------------------------------------------------------- Infer
const infer = { result: null };

async function loadGraphs() {
  const graphs = await api("GET", "/graphs");
  fillSelect($("infer-graph"), graphs.map((g) => g.name), true);
}

async function runInfer() {
  const name = $("infer-graph").value;
  if (!name) throw new Error("no task graph stored yet: teach one by demonstrations first");
  const body = { key: $("infer-key").value.trim(), stop: $("infer-stop").value.trim() };
  if ($("infer-start").value.trim()) body.start = $("infer-start").value.trim();
  const objs = $("infer-objects").value.split(",").map((s) => s.trim()).filter(Boolean);
  if (objs.length) body.objects = objs;
  const r = infer.result = await api("POST", "/graphs/" + encodeURIComponent(name) + "/infer", body);
  const out = $("infer-result");
  out.replaceChildren();
  const km = r.key_match || {}, sm = r.stop_match || {};
  const match = (m) => (m.activity || "?") + " (" + fmt(m.similarity) + (m.method ? ", " + m.method : "") + (m.path ? ": " + m.path.join(" → ") : "") + ")";
  out.append(el("p", { id: "infer-matches" }, "key ≈ " + match(km) + ", stop ≈ " + match(sm)));
  out.append(el("p", { id: "infer-activities" }, "activities: " + r.activities.join(" → ")));
  const table = el("table", { class: "results vars", id: "infer-vars" });
  table.append(el("tr", {}, el("th", {}, "activity"), el("th", {}, "property"), el("th", {}, "value")));
  r.variables.forEach((v, i) => {
    const sel = el("select", { "data-var": String(i) });
    for (const c of v.candidates) sel.append(el("option", { value: typeof c === "string" ? c : (c.name || c.value || JSON.stringify(c)) }, typeof c === "string" ? c : (c.name || c.value || JSON.stringify(c))));
    table.append(el("tr", {}, el("td", {}, v.activity), el("td", {}, v.property), el("td", {}, sel)));
  });
  if (r.variables.length) out.append(table); else out.append(el("p", {}, "no variables to fill in"));
  $("save-form").hidden = false;
  $("save-status").textContent = "";
}

function fmt(x) { return typeof x === "number" ? x.toFixed(3) : String(x); }

async function saveInferred() {
  const r = infer.result;
  if (!r) throw new Error("infer a task first");
  const values = r.variables.map((v, i) => ({ activity: v.activity, property: v.property, value: document.querySelector(`select[data-var="${i}"]`).value }));
  const label = $("save-label").value.trim();
  const body = { label, activities: r.activities, values };
  const objs = $("infer-objects").value.split(",").map((s) => s.trim()).filter(Boolean);
  if (objs.length) body.object = objs[0];
  const saved = await api("POST", "/graphs/" + encodeURIComponent($("infer-graph").value) + "/tasks", body);
  $("save-status").textContent = "saved as " + (saved.label || label);
}

// ---------------------------------------------------------------- Run
async function loadRunChoices() {
  const [acts, worldNames] = await Promise.all([api("GET", "/activities"), api("GET", "/console/api/worlds")]);
  $("run-activities").replaceChildren(...acts.map((a) => el("option", { value: a.label })));
  if (!$("run-activity").value && acts.length) $("run-activity").value = acts[0].label;
  fillSelect($("run-world"), worldNames, true);
}

// the SCENARIO's seed and fault probabilities (seed 001 section V-B), when any is given
function runScenario(worldName) {
  const faults = {};
  for (const [id, name] of [["run-crowded", "crowded_grasp"], ["run-drop", "drop"], ["run-slip", "slip"]]) {
    if ($(id).value !== "") faults[name] = Number($(id).value);
  }
  const seed = $("run-seed").value;
  if (seed === "" && !Object.keys(faults).length) return worldName;
  const world = { world: worldName };
  if (Object.keys(faults).length) world.faults = faults;
  if (seed !== "") world.seed = Number(seed);
  return world;
}

async function runActivity() {
  const worldName = $("run-world").value;
  const body = { activity: $("run-activity").value.trim(), world: runScenario(worldName), picture: true };
  const max = Number($("run-max").value);
  if ($("run-max").value !== "") body.max_time = max;
  $("run-status").textContent = "running " + body.activity + " in " + worldName + "…";
  $("run-go").disabled = true;
  try {
    const r = await api("POST", "/run", body);
    $("run-status").textContent = "status: " + r.status + " after " + fmt(r.sim_time) + " sim seconds" + (r.reason ? " (" + r.reason + ")" : "");
    fillTable($("transcript"), ["t", "event", "details"], r.transcript.map((ev) => {
      const rest = Object.entries(ev).filter(([k]) => k !== "t" && k !== "event").map(([k, v]) => k + "=" + (typeof v === "string" ? v : JSON.stringify(v)));
      return [fmt(ev.t), ev.event, rest.join(" ")];
    }));
    const img = $("run-picture");
    if (r.picture) { img.src = r.picture; img.alt = "the robot's path"; img.hidden = false; } else img.hidden = true;
  } catch (e) {
    $("run-status").textContent = "";
    throw e;
  } finally {
    $("run-go").disabled = false;
  }
}

// ---------------------------------------------------------------- SPARQL
function termText(t) {
  if (!t) return "";
  if (t.type === "uri") return t.value.replace("http://taskkb.org/ontology#", "tk:");
  return t.value;
}

async function runSparql() {
  const q = $("sparql-query").value;
  const r = await api("GET", "/sparql?query=" + encodeURIComponent(q), undefined, "application/sparql-results+json");
  const table = $("sparql-results");
  if (r && typeof r.boolean === "boolean") {
    $("sparql-status").textContent = "ASK: " + r.boolean;
    fillTable(table, ["boolean"], [[String(r.boolean)]]);
    return;
  }
  if (!r || !r.head) {
    $("sparql-status").textContent = "the answer is not a results table (CONSTRUCT/DESCRIBE answer Turtle)";
    table.replaceChildren();
    return;
  }
  const vars = r.head.vars || [];
  const rows = r.results.bindings.map((b) => vars.map((v) => termText(b[v])));
  $("sparql-status").textContent = rows.length + " row" + (rows.length === 1 ? "" : "s");
  fillTable(table, vars, rows);
}

// ---------------------------------------------------------------- wiring
function init() {
  for (const b of document.querySelectorAll("#tabs button")) b.addEventListener("click", () => showTab(b.dataset.tab));
  const tok = $("token");
  tok.value = token();
  tok.addEventListener("input", () => sessionStorage.setItem("taskkb-token", tok.value.trim()));
  $("chat-form").addEventListener("submit", guarded(sendUtterance));
  $("chat-new").addEventListener("click", guarded(newDialog));
  $("map").addEventListener("click", mapClick);
  $("teach-world").addEventListener("change", guarded(async () => {
    // places are the world's: the next utterance opens a dialog in the new world
    teach.session = null; teach.at = null;
    $("teacher-at").textContent = "not set";
    await loadWorld($("teach-world").value);
  }));
  $("browse-refresh").addEventListener("click", guarded(loadActivities));
  $("version-back").addEventListener("click", guarded(showCurrent));
  $("infer-form").addEventListener("submit", guarded(runInfer));
  $("save-form").addEventListener("submit", guarded(saveInferred));
  $("run-form").addEventListener("submit", guarded(runActivity));
  $("sparql-form").addEventListener("submit", guarded(runSparql));
  guarded(async () => {
    const names = await api("GET", "/console/api/worlds");
    fillSelect($("teach-world"), names);
    if (names.includes("lab")) $("teach-world").value = "lab";
    await loadWorld($("teach-world").value);
  })();
}

document.addEventListener("DOMContentLoaded", init);
