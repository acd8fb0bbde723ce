// taskkb web console (issues 6 and 15): plain JavaScript over the public HTTP API.
// No framework, no build step; every error shows the service's {"detail"} text.
"use strict";

const $ = (id) => document.getElementById(id);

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

// every tab has its own error box: an error belongs to the request that made it, shows on
// the tab that made it, and the next request from that tab clears it
function currentTab() { const t = document.querySelector("section.tab:not([hidden])"); return t ? t.id : "teach"; }
function errorBox(tab) { return document.querySelector("#" + tab + " .error"); }
function showError(e, tab) {
  const box = errorBox(tab || currentTab());
  box.textContent = e && e.message ? e.message : String(e);
  box.hidden = false;
}
function clearError(tab) { const box = errorBox(tab || currentTab()); box.hidden = true; box.textContent = ""; }

// wrap an async handler: clears its tab's last error, shows a new one there
function guarded(fn, fixedTab) {
  return async (ev) => {
    if (ev && ev.preventDefault) ev.preventDefault();
    const tab = fixedTab || currentTab();
    clearError(tab);
    try { await fn(ev); } catch (e) { showError(e, tab); }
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
  if (load) guarded(load, name)();
}

// ---------------------------------------------------------------- Teach
const teach = { session: null, at: null, world: null, view: null, lines: [] };
const CHAT = "taskkb-chat";

// the dialog's id, world, lines and state live in sessionStorage: a reload picks the chat up
function keepChat() {
  sessionStorage.setItem(CHAT, JSON.stringify({ session: teach.session, world: $("teach-world").value, at: teach.at,
    lines: teach.lines, mode: $("chat-mode").textContent, training: $("chat-training").textContent }));
}
function keptChat() { try { return JSON.parse(sessionStorage.getItem(CHAT) || "null"); } catch (e) { return null; } }

function sayLine(cls, text) {
  const chat = $("chat");
  chat.append(el("div", { class: cls }, text));
  chat.scrollTop = chat.scrollHeight;
}
function say(cls, text) { teach.lines.push([cls, text]); sayLine(cls, text); keepChat(); }

// the world each task was taught in (this browser), so the Run tab starts there
function taughtWorlds() { try { return JSON.parse(localStorage.getItem("taskkb-taught-worlds") || "{}"); } catch (e) { return {}; } }
function rememberTaught(label, world) {
  const w = taughtWorlds(); w[label] = world;
  localStorage.setItem("taskkb-taught-worlds", JSON.stringify(w));
}

async function newDialog() {
  const world = $("teach-world").value || "lab";
  const r = await api("POST", "/dialog", { world });
  teach.session = r.session;
  teach.lines = [];
  $("chat").replaceChildren();
  $("chat-mode").textContent = "-"; $("chat-training").textContent = "-";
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
    if (e.message.startsWith("404")) { teach.session = null; keepChat(); }  // the session is gone: start anew next time
    throw e;
  }
  $("chat-mode").textContent = r.mode;
  $("chat-training").textContent = r.training === null ? "-" : r.training;
  if (r.training) rememberTaught(r.training, $("teach-world").value);
  for (const line of r.replies) say("robot", line);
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

// the world's walls, places and targets (and people, on the Run map) on a canvas
function drawWorld(canvas, w, v, people) {
  const g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  g.strokeStyle = "#7a6e64"; g.lineWidth = 3;
  for (const o of w.obstacles) {
    const [a, b] = [v.toPx(o.from), v.toPx(o.to)];
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
  }
  g.font = "12px 'DejaVu Sans', sans-serif";
  for (const [label, xy] of Object.entries(w.locations)) {
    const [px, py] = v.toPx(xy);
    g.fillStyle = "#222"; g.beginPath(); g.arc(px, py, 4, 0, 2 * Math.PI); g.fill();
    g.fillText(label, px + 7, py - 4);
  }
  for (const t of w.targets || []) {
    const [px, py] = v.toPx(t.at);
    g.fillStyle = t.color || "#999"; g.fillRect(px - 5, py - 5, 10, 10);
  }
  if (people) for (const p of w.people || []) {
    const xy = Array.isArray(p.at) ? p.at : w.locations[p.at];
    if (!xy) continue;
    const [px, py] = v.toPx(xy);
    g.fillStyle = "#d9480f"; g.beginPath(); g.arc(px, py, 6, 0, 2 * Math.PI); g.fill();
    g.fillText(p.name, px + 8, py + 12);
  }
  return g;
}

function drawMap() {
  const canvas = $("map"), w = teach.world;
  if (!w) { canvas.getContext("2d").clearRect(0, 0, canvas.width, canvas.height); return; }
  const v = teach.view = mapView(w, canvas);
  const g = drawWorld(canvas, w, v, false);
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
  keepChat();
  drawMap();
}

// ---------------------------------------------------------------- structures as pictures
// The service draws every structure (GET /pictures/..., Graphviz's dot layout: no edge label
// over a box, no edge through one); the page shows its SVG inline and says what the colours mean.
function structureLegend(s) {
  if (s.edges && s.name !== undefined) return "edge labels: weight (demonstrations that went that way) and the properties changed; ? = a variable, dashed";
  if (s.links) return "links: red permanent, green enabling, blue dashed ordering (legend in the picture); * = salient";
  if (s.steps) return "a task map: its steps in order, then the final state";
  if (s.max_num_tries !== undefined) return "a todolist: its items, tried in turn";
  if (s.items) return "yes/no at ifs and whiles, dashed red: failure, purple: a contingency (meanwhile)";
  return "";
}

async function drawPicture(container, url) {
  const svg = await api("GET", url, undefined, "image/svg+xml");
  const text = String(svg);
  container.innerHTML = text.slice(text.indexOf("<svg"));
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
  // aria-busy while any selection is still arriving: the description and versions come last
  // and move what is below them, so a reader (or a test's click) knows when the page is still
  const section = $("browse");
  browse.loading = (browse.loading || 0) + 1;
  section.setAttribute("aria-busy", "true");
  try {
    await showStructure(a);
  } finally {
    if (--browse.loading === 0) section.removeAttribute("aria-busy");
  }
}

// the picture of the entry shown (``version``: an earlier one's number)
function pictureUrl(a, version) {
  return "/pictures" + a.path + encodeURIComponent(a.label) + (version ? "?version=" + version : "");
}

async function drawStructure(s, a, version) {
  $("legend").textContent = structureLegend(s);
  await drawPicture($("graph"), pictureUrl(a, version));
}

async function showStructure(a) {
  const seq = ++browse.seq;
  browse.vseq++;
  let s;
  try {
    s = await api("GET", a.path + encodeURIComponent(a.label));
  } catch (e) {
    // 422 "... is broken (tks:Shape, ...)": a raw update tore it; say so instead of drawing it
    if (seq === browse.seq && /^422: .* is broken/.test(e.message)) return showBroken(a, e.message);
    throw e;
  }
  if (seq !== browse.seq) return;
  Object.assign(browse, { entry: a, current: s, versions: [] });
  $("browse-title").textContent = a.label + " (" + a.kind + ")";
  $("browse-desc").textContent = "";
  $("browse-desc").hidden = false;
  $("version-caption").hidden = true;
  $("graph").replaceChildren();
  await drawStructure(s, a);
  if (seq !== browse.seq) return;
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

// a stored structure that breaks its SHACL shapes (kb/validation.py): a badge naming the shapes
// in the title and on its list entry, the service's detail as the description, nothing drawn
function showBroken(a, message) {
  const shapes = [...new Set(message.match(/tks:\w+/g) || [])];
  const badge = () => el("span", { class: "broken", title: message }, "broken: " + (shapes.join(", ") || "unreadable"));
  Object.assign(browse, { entry: a, current: null, versions: [] });
  $("browse-title").replaceChildren(a.label + " (" + a.kind + ") ", badge());
  $("browse-desc").textContent = message.replace(/^422: /, "");
  $("browse-desc").hidden = false;
  for (const id of ["provenance", "version-caption", "history"]) $(id).hidden = true;
  $("graph").replaceChildren();
  $("legend").textContent = "";
  for (const li of $("activity-list").children)
    if (li.dataset.label === a.label && li.dataset.path === a.path && !li.querySelector(".broken")) li.append(" ", badge());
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
  await drawStructure(s, a, meta.number);
  markShown(v);
}

async function showCurrent() {
  browse.vseq++;
  if (!browse.current) return;
  $("version-caption").hidden = true;
  $("browse-desc").hidden = false;
  $("provenance").hidden = false;
  await drawStructure(browse.current, browse.entry);
  markShown(browse.versions.find((v) => v.reason === "current"));
}

// ---------------------------------------------------------------- Infer
// result: the service's answer; activities: the sequence as the user edits it (fig. 5b's
// "replace": an activity of the inferred structure swapped for another, e.g. Unwrap for Wipe);
// chosen: the step selected for replacing.
const infer = { result: null, activities: [], chosen: null, graph: null };

async function loadGraphs() {
  const graphs = await api("GET", "/graphs");
  fillSelect($("infer-graph"), graphs.map((g) => g.name), true);
}

function hideInferResult() {
  infer.result = null;
  $("infer-result").replaceChildren();
  $("replace-form").hidden = true;
  $("save-form").hidden = true;
  $("save-status").textContent = "";
  $("infer-picture").hidden = true;
}

async function runInfer() {
  hideInferResult();
  const name = $("infer-graph").value;
  if (!name) throw new Error("no task graph stored yet: teach one by demonstrations first");
  const body = { key: $("infer-key").value.trim(), stop: $("infer-stop").value.trim() };
  if ($("infer-start").value.trim()) body.start = $("infer-start").value.trim();
  const objs = $("infer-objects").value.split(",").map((s) => s.trim()).filter(Boolean);
  if (objs.length) body.objects = objs;
  const r = await api("POST", "/graphs/" + encodeURIComponent(name) + "/infer", body);
  Object.assign(infer, { result: r, activities: r.activities.slice(), graph: name, requested: body.key });
  const km = r.key_match || {};
  // the key activity found stands preselected for replacing when it is not what was asked for
  const at = r.activities.indexOf(km.activity);
  infer.chosen = at >= 0 ? at : null;
  renderInfer();
  $("replace-with").value = km.method && km.method !== "exact" ? body.key : "";
  $("replace-form").hidden = false;
  $("save-form").hidden = false;
}

function renderInfer() {
  const r = infer.result, out = $("infer-result");
  out.replaceChildren();
  const km = r.key_match || {}, sm = r.stop_match || {};
  const match = (m) => (m.activity || "?") + " (" + fmt(m.similarity) + (m.method ? ", " + m.method : "") + (m.path ? ": " + m.path.join(" → ") : "") + ")";
  out.append(el("p", { id: "infer-matches" }, "key ≈ " + match(km) + ", stop ≈ " + match(sm)));
  out.append(el("p", { id: "infer-activities" }, "activities: " + infer.activities.join(" → ")));
  const steps = el("p", { id: "infer-steps", class: "steps" }, "select a step to replace: ");
  infer.activities.forEach((a, i) => {
    const b = el("button", { type: "button", class: "step", "data-index": String(i) }, a);
    if (i === infer.chosen) b.classList.add("chosen");
    if (a !== r.activities[i]) b.classList.add("replaced");
    b.addEventListener("click", () => { infer.chosen = i; renderInfer(); });
    steps.append(b);
  });
  out.append(steps);
  const table = el("table", { class: "results vars", id: "infer-vars" });
  table.append(el("tr", {}, el("th", {}, "activity"), el("th", {}, "property"), el("th", {}, "value")));
  const old = [...document.querySelectorAll("#infer-vars [data-var]")].map((x) => x.value);
  r.variables.forEach((v, i) => {
    // a choice among the candidates the sensors see; none seen: the value is typed (shown)
    const sel = v.candidates.length ? el("select", { "data-var": String(i) })
      : el("input", { "data-var": String(i), placeholder: "none seen: type the value" });
    for (const c of v.candidates) {
      const value = typeof c === "string" ? c : (c.name || c.value || JSON.stringify(c));
      sel.append(el("option", { value }, value));
    }
    if (old[i] !== undefined) sel.value = old[i];
    table.append(el("tr", {}, el("td", {}, v.activity), el("td", {}, v.property), el("td", {}, sel)));
  });
  if (r.variables.length) out.append(table); else out.append(el("p", {}, "no variables to fill in"));
  const img = $("infer-picture");
  img.src = "/pictures/graphs/" + encodeURIComponent(infer.graph) + "?format=svg&highlight=" + encodeURIComponent(r.activities.join(","));
  img.alt = "the task graph with the inferred path";
  img.hidden = false;
}

// fig. 5b's "replace": the chosen step becomes the activity typed (the one to demonstrate)
function replaceStep() {
  if (!infer.result) throw new Error("infer a task first");
  if (infer.chosen === null) throw new Error("select the step to replace first");
  const cls = $("replace-with").value.trim();
  if (!cls) throw new Error("type the activity class to put in its place, e.g. Wipe");
  infer.activities[infer.chosen] = cls;
  renderInfer();
  $("save-status").textContent = "";
}

function fmt(x) { return typeof x === "number" ? x.toFixed(3) : String(x); }
function secs(x) { return typeof x === "number" ? x.toFixed(1) : String(x); }

async function saveInferred() {
  const r = infer.result;
  if (!r) throw new Error("infer a task first");
  const values = r.variables.map((v, i) => ({ activity: infer.activities[v.position] || v.activity, property: v.property, position: v.position,
    value: document.querySelector(`#infer-vars [data-var="${i}"]`).value.trim() }));
  const label = $("save-label").value.trim();
  const body = { label, activities: infer.activities, values };
  const objs = $("infer-objects").value.split(",").map((s) => s.trim()).filter(Boolean);
  if (objs.length) body.object = objs[0];
  $("save-status").textContent = "";
  const saved = await api("POST", "/graphs/" + encodeURIComponent(infer.graph) + "/tasks", body);
  const replaced = infer.activities.filter((a, i) => a !== r.activities[i]);
  $("save-status").textContent = "saved as " + (saved.label || label) +
    (replaced.length ? " (with " + replaced.join(", ") + " in place of " + r.activities.filter((a, i) => a !== infer.activities[i]).join(", ") + "; the graph learned the new branch)" : "");
}

// ---------------------------------------------------------------- Run
// The run streams (POST /run, Accept: text/event-stream): the map arrives first, then each
// EVENT as it happens and the robot's place every half sim second; the path is drawn as it
// grows, the progress line gives the sim time; Stop asks the service to end the run.
const runView = { id: null, ctrl: null, world: null, view: null, path: [], max: 0, stopping: false };

function lastWorlds() { return { taught: taughtWorlds(), last: localStorage.getItem("taskkb-run-world") }; }

// the world to offer for an activity: the one it was taught in, else the last used, else lab
function worldFor(label, names) {
  const { taught, last } = lastWorlds();
  for (const w of [taught[label], last, $("teach-world").value, "lab"]) if (w && names.includes(w)) return w;
  return names[0];
}

async function loadRunChoices() {
  const [acts, worldNames] = await Promise.all([api("GET", "/activities"), api("GET", "/console/api/worlds")]);
  $("run-activities").replaceChildren(...acts.map((a) => el("option", { value: a.label })));
  if (!$("run-activity").value && acts.length) $("run-activity").value = acts[0].label;
  const chosen = $("run-world").dataset.chosen;  // a world the user picked here stays
  fillSelect($("run-world"), worldNames, true);
  $("run-world").value = chosen && worldNames.includes(chosen) ? chosen : worldFor($("run-activity").value.trim(), worldNames);
}

function activityChanged() {
  const names = [...$("run-world").options].map((o) => o.value);
  const taught = taughtWorlds()[$("run-activity").value.trim()];
  if (taught && names.includes(taught)) { $("run-world").value = taught; delete $("run-world").dataset.chosen; }
}

function transcriptRow(ev) {
  const rest = Object.entries(ev).filter(([k]) => k !== "t" && k !== "event").map(([k, v]) => k + "=" + (typeof v === "string" ? v : JSON.stringify(v)));
  return el("tr", {}, el("td", {}, secs(ev.t)), el("td", {}, ev.event), el("td", {}, rest.join(" ")));
}

function drawRun() {
  const canvas = $("run-map"), w = runView.world;
  if (!w) return;
  const v = runView.view = runView.view || mapView({ ...w, targets: w.targets || [], robot: w.robot || {} }, canvas);
  const g = drawWorld(canvas, w, v, true);
  const pts = runView.path;
  g.lineWidth = 2.5;
  for (let i = 1; i < pts.length; i++) {
    const f = runView.max ? Math.min(pts[i].t / runView.max, 1) : 0;
    g.strokeStyle = `hsl(${240 - 200 * f}, 70%, 45%)`;  // blue early, yellow-green late
    const [a, b] = [v.toPx([pts[i - 1].x, pts[i - 1].y]), v.toPx([pts[i].x, pts[i].y])];
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
  }
  const last = pts[pts.length - 1];
  if (last) {
    const [px, py] = v.toPx([last.x, last.y]);
    g.fillStyle = "#1c5d99"; g.beginPath(); g.arc(px, py, 7, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#1c5d99"; g.fillText("robot", px + 9, py - 6);
  }
}

function showProgress(t) {
  $("run-progress").hidden = false;
  $("run-bar").max = runView.max || 1;
  $("run-bar").value = Math.min(t, runView.max || t);
  $("run-time").textContent = "sim time " + t.toFixed(1) + " s of " + (runView.max || "?") + " s";
}

// read a text/event-stream body: calls on(event, data) per event
async function readEvents(resp, on) {
  const reader = resp.body.getReader(), decoder = new TextDecoder();
  let buf = "";
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buf += decoder.decode(value, { stream: true });
    let cut;
    while ((cut = buf.indexOf("\n\n")) >= 0) {
      const block = buf.slice(0, cut); buf = buf.slice(cut + 2);
      let name = "message"; const data = [];
      for (const line of block.split("\n")) {
        if (line.startsWith("event:")) name = line.slice(6).trim();
        else if (line.startsWith("data:")) data.push(line.slice(5).trim());
      }
      if (data.length) on(name, JSON.parse(data.join("\n")));
    }
  }
}

function clearRun() {
  $("run-status").textContent = "";
  $("transcript").replaceChildren();
  $("run-picture").hidden = true; $("run-picture").removeAttribute("src");
  $("run-progress").hidden = true;
  Object.assign(runView, { id: null, world: null, view: null, path: [], max: 0, stopping: false });
  const c = $("run-map"); c.getContext("2d").clearRect(0, 0, c.width, c.height);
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
  clearRun();
  const worldName = $("run-world").value;
  const body = { activity: $("run-activity").value.trim(), world: runScenario(worldName), picture: true };
  if ($("run-max").value !== "") body.max_time = Number($("run-max").value);
  localStorage.setItem("taskkb-run-world", worldName);
  $("run-status").textContent = "starting " + body.activity + " in " + worldName + "…";
  $("run-go").disabled = true;
  $("run-stop").hidden = false;
  const ctrl = runView.ctrl = new AbortController();
  const headers = { "Accept": "text/event-stream", "Content-Type": "application/json" };
  if (token()) headers["Authorization"] = "Bearer " + token();
  let result = null;
  try {
    let resp;
    try {
      resp = await fetch("/run", { method: "POST", headers, body: JSON.stringify(body), signal: ctrl.signal });
    } catch (e) {
      throw new Error(e.name === "AbortError" ? "stopped before the run began" : "the service did not answer (" + e.message + ")");
    }
    if (!resp.ok) {
      const text = await resp.text();
      let detail = text;
      try { const d = JSON.parse(text); detail = typeof d.detail === "string" ? d.detail : JSON.stringify(d.detail); } catch (e) { /* not JSON */ }
      throw new Error(resp.status + ": " + detail);
    }
    const rows = $("transcript");
    fillTable(rows, ["t", "event", "details"], []);
    try {
      await readEvents(resp, (name, d) => {
        if (name === "run") {
          Object.assign(runView, { id: d.run, world: d.world, max: d.max_time });
          $("run-status").textContent = "running " + d.activity + " in " + worldName + "…";
          drawRun();
        } else if (name === "progress") {
          runView.path.push(d);
          showProgress(d.t);
          drawRun();
        } else if (name === "message") {
          rows.append(transcriptRow(d));
        } else if (name === "result") {
          result = d;
        } else if (name === "error") {
          throw new Error(d.detail);
        }
      });
    } catch (e) {
      if (e.name !== "AbortError") throw e;
    }
    if (!result) throw new Error(runView.stopping ? "stopped; the service did not send the result" : "the run's stream ended without a result");
    $("run-status").textContent = "status: " + result.status + (result.reason ? " (" + result.reason + ")" : "") + " after " + secs(result.sim_time) + " sim seconds";
    showProgress(result.sim_time);
    const img = $("run-picture");
    if (result.picture) { img.src = result.picture; img.alt = "the robot's path"; img.hidden = false; }
  } catch (e) {
    if (!result) $("run-status").textContent = "";
    throw e;
  } finally {
    $("run-go").disabled = false;
    $("run-stop").hidden = true;
    runView.ctrl = null;
  }
}

async function stopRun() {
  runView.stopping = true;
  $("run-status").textContent = "stopping…";
  if (runView.id) {
    try { await api("DELETE", "/run/" + encodeURIComponent(runView.id)); return; } catch (e) { /* it ended meanwhile: fall through */ }
  }
  if (runView.ctrl) runView.ctrl.abort();  // closing the stream ends the run too
}

// ---------------------------------------------------------------- SPARQL
function termText(t) {
  if (!t) return "";
  if (t.type === "uri") return t.value.replace("http://taskkb.org/ontology#", "tk:");
  return t.value;
}

async function runSparql() {
  const q = $("sparql-query").value;
  const table = $("sparql-results");
  $("sparql-status").textContent = "";  // the last answer goes: what shows is this query's
  table.replaceChildren();
  const r = await api("GET", "/sparql?query=" + encodeURIComponent(q), undefined, "application/sparql-results+json");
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
    keepChat();
    await loadWorld($("teach-world").value);
  }));
  $("browse-refresh").addEventListener("click", guarded(loadActivities));
  $("version-back").addEventListener("click", guarded(showCurrent));
  $("infer-form").addEventListener("submit", guarded(runInfer));
  $("save-form").addEventListener("submit", guarded(saveInferred));
  $("replace-form").addEventListener("submit", guarded(replaceStep));
  $("run-form").addEventListener("submit", guarded(runActivity));
  $("run-stop").addEventListener("click", guarded(stopRun));
  $("run-activity").addEventListener("change", activityChanged);
  $("run-world").addEventListener("change", () => { $("run-world").dataset.chosen = $("run-world").value; });
  $("sparql-form").addEventListener("submit", guarded(runSparql));
  guarded(async () => {
    const names = await api("GET", "/console/api/worlds");
    fillSelect($("teach-world"), names);
    if (names.includes("lab")) $("teach-world").value = "lab";
    const kept = keptChat();  // a reload: the same dialog, where it was
    if (kept) {
      if (names.includes(kept.world)) $("teach-world").value = kept.world;
      Object.assign(teach, { session: kept.session, at: kept.at, lines: kept.lines || [] });
      for (const [cls, text] of teach.lines) sayLine(cls, text);
      $("chat-mode").textContent = kept.mode || "-";
      $("chat-training").textContent = kept.training || "-";
      if (Array.isArray(teach.at)) $("teacher-at").textContent = "[" + teach.at.join(", ") + "]";
    }
    await loadWorld($("teach-world").value);
  }, "teach")();
}

document.addEventListener("DOMContentLoaded", init);
