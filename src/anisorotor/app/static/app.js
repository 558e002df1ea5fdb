// anisorotor's web app: the case editor, the analyses, their plots. Plain JavaScript: the server checks
// everything (the command line's case schema and limits); this page only sends the case and the forms.
"use strict";

const S = { info: null, case: null, job: null, poll: null, checkTimer: null, session: tabSession() };

// one id per page load, kept in memory only: the server keeps each tab's jobs apart (a tab duplicated by the
// browser copies its sessionStorage, so the id cannot live there; the case does, for a reload)
function tabSession() {
  const b = new Uint8Array(16);
  crypto.getRandomValues(b);
  return Array.from(b, (x) => x.toString(16).padStart(2, "0")).join("");
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "text") e.textContent = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c !== null && c !== undefined) e.append(c);
  return e;
}

async function api(path, body) {
  const opts = body === undefined ? { headers: { "X-Session": S.session } } : {
    method: "POST", headers: { "Content-Type": "application/json", "X-Session": S.session },
    body: JSON.stringify(body) };
  const r = await fetch(path, opts);
  const type = r.headers.get("content-type") || "";
  const data = type.includes("json") ? await r.json() : await r.text();
  if (!r.ok) throw (data && data.error) || { key: "", message: String(data) };
  return data;
}

// ------------------------------------------------------------------ the case
function setCase(raw, check) {
  S.case = raw;
  sessionStorage.setItem("anisorotor-case", JSON.stringify(raw));
  document.getElementById("case-area").hidden = false;
  document.getElementById("analyses").hidden = false;
  document.getElementById("download").disabled = false;
  prefillKeys();
  renderEditor();
  if (check) showCheck(check); else scheduleCheck(0);
}

function getPath(path) {
  let node = S.case;
  for (const p of path) { if (node === undefined || node === null) return undefined; node = node[p]; }
  return node;
}

function setPath(path, value) {
  let node = S.case;
  for (const p of path.slice(0, -1)) {
    if (node[p] === undefined || typeof node[p] !== "object") node[p] = {};
    node = node[p];
  }
  const last = path[path.length - 1];
  if (value === undefined) { if (Array.isArray(node)) node.splice(last, 1); else delete node[last]; }
  else node[last] = value;
  sessionStorage.setItem("anisorotor-case", JSON.stringify(S.case));
  if (path[0] === "bearings") drawCoefficients(path[1]);  // a tabulated bearing's plot (and table) as edited
  scheduleCheck();
}

const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

function parseValue(field, text) {
  if (field.kind === "bool") return text === "" ? undefined : text === "true";
  if (field.kind === "choice" && text === "") return undefined;
  if (field.kind === "text") return text;
  const t = text.trim();
  if (t === "") return undefined;
  if (field.kind === "other") { try { return JSON.parse(t); } catch (e) { return text; } }
  if (field.kind === "numbers" || t.includes(",")) {  // a list: "a, b, c" (brackets optional)
    const parts = t.replace(/^\[|\]$/g, "").split(",").map((x) => x.trim());
    return parts.every((x) => NUMBER.test(x)) ? parts.map(Number) : text;
  }
  return NUMBER.test(t) ? Number(t) : text;  // not a number: sent as text, and the schema says why
}

function shown(field, value) {
  if (value === undefined) return "";
  if (field.kind === "other") return JSON.stringify(value);
  return Array.isArray(value) ? value.join(", ") : String(value);
}

function fieldInput(path, field, value) {
  const key = path.join(".");
  let input;
  if (field.kind === "choice" || field.kind === "bool") {
    const opts = field.kind === "bool" ? ["true", "false"] : field.options;
    input = el("select", { "data-path": key },
      el("option", { value: "", text: field.default !== null ? `(default ${field.default})` : "" }),
      ...opts.map((o) => el("option", { value: String(o), text: String(o) })));
    input.value = value === undefined ? "" : String(value);
    if (value !== undefined && input.value !== String(value)) {  // a value the schema will refuse
      input.append(el("option", { value: String(value), text: String(value) }));
      input.value = String(value);
    }
  } else {
    input = el("input", { "data-path": key, value: shown(field, value),
      placeholder: field.default !== null && field.default !== undefined ? String(field.default) : "" });
  }
  const onEdit = () => setPath(path, parseValue(field, input.value));
  input.addEventListener(input.tagName === "SELECT" ? "change" : "input", onEdit);
  return input;
}

function fieldBox(path, field, value) {
  const label = field.name + (field.unit ? ` [${field.unit}]` : "") + (field.required ? " *" : "");
  return el("div", { class: "field" }, el("label", { text: label }), fieldInput(path, field, value));
}

function unknownBox(path, value, rerender) {
  const key = path.join(".");
  const box = el("div", { class: "field unknown" }, el("label", { text: path[path.length - 1] + " (not a key)" }));
  const row = el("span", {}, el("input", { "data-path": key, value: JSON.stringify(value), readonly: true }),
    el("button", { type: "button", title: "remove this key", text: "✕",
      onclick: () => { setPath(path, undefined); rerender(); } }));
  box.append(row);
  return box;
}

function tableFields(table) { return S.info.schema[table].fields; }

function scalarsForm(legend, table, path, fieldsFilter) {
  const obj = getPath(path) || {};
  const fs = el("fieldset", { id: `form-${table || "general"}`, "data-path": table || null },
    el("legend", { text: legend }));
  const fields = tableFields(table).filter(fieldsFilter || (() => true));
  const known = new Set(tableFields(table).map((f) => f.name));
  for (const f of fields) fs.append(fieldBox([...path, f.name], f, obj[f.name]));
  for (const [k, v] of Object.entries(obj)) {
    if (!known.has(k) && !(table === "" && k in S.info.schema)) fs.append(unknownBox([...path, k], v, renderEditor));
  }
  return fs;
}

function sectionsForm() {
  const fs = el("fieldset", { id: "form-sections", "data-path": "sections" }, el("legend", { text: "Sections" }));
  const secs = S.case.sections || {};
  const fields = Object.fromEntries(tableFields("sections").map((f) => [f.name, f]));
  for (const [name, sec] of Object.entries(secs)) {
    const box = el("div", { class: "section-box", "data-section": name });
    const nameInput = el("input", { value: name, "data-path": `sections.${name}`, size: 10 });
    nameInput.addEventListener("change", () => renameSection(name, nameInput.value.trim()));
    box.append(el("div", {}, el("b", { text: "section " }), nameInput,
      el("button", { type: "button", text: "✕", title: "remove the section",
        onclick: () => { setPath(["sections", name], undefined); renderEditor(); } })));
    const shape = sec && sec.shape;
    const shapeSel = fieldInput(["sections", name, "shape"], fields.shape, shape);
    shapeSel.addEventListener("change", renderEditor);
    box.append(el("div", { class: "field" }, el("label", { text: "shape *" }), shapeSel));
    const keys = (S.info.section_keys[shape] || []).filter((k) => k !== "shape");
    for (const k of keys) box.append(fieldBox(["sections", name, k], fields[k], sec[k]));
    for (const [k, v] of Object.entries(sec || {})) {
      if (k === "shape" || keys.includes(k)) continue;
      box.append(k in fields ? fieldBox(["sections", name, k], fields[k], v)
        : unknownBox(["sections", name, k], v, renderEditor));
    }
    const svg = document.createElementNS("http://www.w3.org/2000/svg", "svg");
    svg.setAttribute("class", "section-svg");
    svg.setAttribute("data-section", name);
    box.append(el("div", {}, svg, el("span", { class: "mu", "data-section": name })));
    fs.append(box);
  }
  fs.append(el("div", {}, el("button", { type: "button", text: "+ section", onclick: addSection })));
  return fs;
}

function addSection() {
  S.case.sections = S.case.sections || {};
  let n = Object.keys(S.case.sections).length, name;
  do { name = `section${n++}`; } while (name in S.case.sections);
  S.case.sections[name] = { shape: "circle", diameter: 0.01 };
  setPath(["sections", name], S.case.sections[name]);
  renderEditor();
}

function renameSection(old, name) {
  if (!name || name === old || (name in S.case.sections)) { renderEditor(); return; }
  const out = {};
  for (const [k, v] of Object.entries(S.case.sections)) out[k === old ? name : k] = v;
  S.case.sections = out;
  for (const e of S.case.elements || []) if (e.section === old) e.section = name;
  setPath(["sections"], out);
  renderEditor();
}

const ONE = { elements: "element", disks: "disk", bearings: "bearing", point_masses: "point mass", cracks: "crack",
  contacts: "contact" };

const NEW_ITEM = {
  elements: () => ({ length: 0.1, section: Object.keys(S.case.sections || {})[0] || "" }),
  disks: () => ({ node: 1, mass: 1.0 }),
  bearings: () => ({ node: 0, kind: "rigid" }),
  point_masses: () => ({ node: 1, mass: 0.1 }),
  cracks: () => ({ element: 0, depth: 0.2 }),
  contacts: () => ({ node: (S.case.disks || [{ node: 1 }])[0].node, clearance: 0.001, stiffness: 1e7 }),
};

function listForm(legend, table) {
  const fs = el("fieldset", { id: `form-${table}`, "data-path": table }, el("legend", { text: legend }));
  const items = S.case[table] || [];
  const fields = tableFields(table);
  const head = el("tr", {}, el("th", { text: "#" }),
    ...fields.map((f) => el("th", { text: f.name + (f.unit ? ` [${f.unit}]` : "") + (f.required ? " *" : "") })),
    el("th", {}));
  const tbl = el("table", { class: "items" }, head);
  items.forEach((item, i) => {
    const tr = el("tr", { "data-path": `${table}.${i}` }, el("td", { text: String(i) }));
    for (const f of fields) {
      let input;
      if (table === "elements" && f.name === "section") {
        input = fieldInput([table, i, f.name], { ...f, kind: "choice", options: Object.keys(S.case.sections || {}) },
          item[f.name]);
      } else input = fieldInput([table, i, f.name], f, item[f.name]);
      tr.append(el("td", {}, input));
    }
    const extra = el("td", {});
    for (const [k, v] of Object.entries(item || {})) {
      if (!fields.some((f) => f.name === k)) extra.append(unknownBox([table, i, k], v, renderEditor));
    }
    extra.append(el("button", { type: "button", text: "✕", title: "remove",
      onclick: () => { setPath([table, i], undefined); renderEditor(); } }));
    tr.append(extra);
    tbl.append(tr);
  });
  fs.append(tbl, el("button", { type: "button", text: `+ ${ONE[table]}`,
    onclick: () => { S.case[table] = [...items, NEW_ITEM[table]()]; setPath([table], S.case[table]); renderEditor(); } }));
  return fs;
}

// ------------------------------------------------------------------ coefficient tables over speed
// a bearing whose coefficients are tabulated over speed: its table as rows of speeds (each cell one value of the
// case's lists), rows added or removed together, and each coefficient drawn against speed as it is edited
function coefficientTables() {
  const out = [];
  (S.case.bearings || []).forEach((b, i) => {
    if (!b || !Array.isArray(b.speeds)) return;
    const keys = Object.keys(b).filter((k) => k !== "speeds" && Array.isArray(b[k]));
    const fs = el("fieldset", { class: "coefficients", id: `table-bearings-${i}`, "data-path": `bearings.${i}` },
      el("legend", { text: `Bearing ${i} (node ${b.node}): coefficients over speed` }));
    const tbl = el("table", { class: "items" },
      el("tr", {}, el("th", { text: "speed [rad/s]" }), ...keys.map((k) => el("th", { text: k }))));
    b.speeds.forEach((_, r) => {
      const tr = el("tr", { "data-row": r });
      for (const k of ["speeds", ...keys]) {
        const input = el("input", { "data-path": `bearings.${i}.${k}.${r}`, value: String(b[k][r] ?? "") });
        input.addEventListener("input", () => {
          const t = input.value.trim();
          setPath(["bearings", i, k, r], NUMBER.test(t) ? Number(t) : input.value);  // the schema says why not
          const list = document.querySelector(`[data-path="bearings.${i}.${k}"]`);  // the same list, as "a, b, c"
          if (list) list.value = b[k].join(", ");
        });
        tr.append(el("td", {}, input));
      }
      tr.append(el("td", {}, el("button", { type: "button", text: "✕", title: "remove this speed", onclick: () => {
        for (const k of ["speeds", ...keys]) b[k].splice(r, 1);
        setPath(["bearings", i], b); renderEditor();
      } })));
      tbl.append(tr);
    });
    fs.append(el("div", { class: "table-scroll" }, tbl), el("button", { type: "button", text: "+ speed", onclick: () => {
      for (const k of ["speeds", ...keys]) b[k].push(b[k].length ? b[k][b[k].length - 1] : 0);
      setPath(["bearings", i], b); renderEditor();
    } }), el("div", { class: "plot coefficient-plot", id: `plot-bearings-${i}` }));
    out.push(fs);
  });
  return out;
}

function drawCoefficients(i) {
  const b = S.case.bearings[i];
  const div = document.getElementById(`plot-bearings-${i}`);
  if (!div || !b || !Array.isArray(b.speeds)) return;
  const keys = Object.keys(b).filter((k) => k !== "speeds" && Array.isArray(b[k]));
  const trace = (k) => ({ x: b.speeds, y: b[k], name: k, mode: "lines+markers",
    yaxis: k.startsWith("damping") ? "y2" : "y" });
  for (const k of ["speeds", ...keys]) {  // the table's cells follow an edit of the list as "a, b, c"
    b[k].forEach((v, r) => {
      const cell = document.querySelector(`[data-path="bearings.${i}.${k}.${r}"]`);
      if (cell && cell !== document.activeElement) cell.value = String(v);
    });
  }
  Plotly.react(div, keys.map(trace), { height: 280, margin: { l: 60, r: 60, t: 30, b: 40 },
    title: { text: `bearing ${i}: coefficients against speed`, font: { size: 12 } },
    xaxis: { title: { text: "speed [rad/s]" } }, yaxis: { title: { text: "stiffness [N/m]" } },
    yaxis2: { title: { text: "damping [N s/m]" }, overlaying: "y", side: "right" }, legend: { font: { size: 10 } } },
  { displaylogo: false, responsive: true });
}

function renderEditor() {
  const ed = document.getElementById("editor");
  ed.replaceChildren(
    scalarsForm("Case", "", []),
    scalarsForm("Material", "material", ["material"]),
    sectionsForm(),
    listForm("Elements (node k to k + 1)", "elements"),
    listForm("Disks", "disks"),
    listForm("Bearings", "bearings"),
    ...coefficientTables(),
    listForm("Point masses", "point_masses"),
    listForm("Cracks (breathing, on an element)", "cracks"),
    listForm("Contacts (safety bearings, seals: time simulation)", "contacts"),
    scalarsForm("Damping", "damping", ["damping"]),
    scalarsForm("Model", "model", ["model"]));
  for (const k of Object.keys(S.case)) {  // a top-level key that is no key of the schema: shown with its error
    if (!(k in S.info.schema) && !tableFields("").some((f) => f.name === k)) {
      document.getElementById("form-general").append(unknownBox([k], S.case[k], renderEditor));
    }
  }
  (S.case.bearings || []).forEach((_, i) => drawCoefficients(i));
  if (S.lastCheck) showCheck(S.lastCheck);
}

function scheduleCheck(delay = 250) {
  clearTimeout(S.checkTimer);
  document.getElementById("case-status").textContent = "checking...";
  S.checkTimer = setTimeout(async () => {
    try { showCheck(await api("/api/check", { case: S.case })); }
    catch (err) { showError(err); }
  }, delay);
}

function showError(err) {
  document.querySelectorAll(".field-error").forEach((e) => e.remove());
  const box = document.getElementById("case-error");
  box.hidden = !err;
  if (!err) return;
  box.textContent = err.key ? `${err.key}: ${err.message}` : err.message;
  let parts = err.key ? err.key.split(".") : [];
  while (parts.length) {
    const target = document.querySelector(`#editor [data-path="${CSS.escape(parts.join("."))}"]`);
    if (target) {
      const span = el("span", { class: "field-error", "data-for": err.key, text: err.message });
      const inside = target.tagName === "TR" || target.tagName === "FIELDSET";
      (target.tagName === "TR" ? target.lastElementChild : target).insertAdjacentElement(
        inside ? "beforeend" : "afterend", span);
      break;
    }
    parts = parts.slice(0, -1);
  }
}

function showCheck(check) {
  S.lastCheck = check;
  const status = document.getElementById("case-status");
  status.textContent = check.ok ? `valid: ${check.summary.name || "(unnamed)"}` : "the case has an error";
  status.dataset.valid = check.ok ? "true" : "false";
  showError(check.ok ? null : check.error);
  if (check.ok) {
    document.getElementById("sketch").src = check.sketch;
    const s = check.summary;
    document.getElementById("summary").textContent =
      `${s.elements} elements, ${s.disks} disks, ${s.bearings} bearings, length ${s.total_length.toPrecision(4)} m; ` +
      `natural frequencies at rest ${s.natural_frequencies.map((w) => w.toFixed(2)).join(", ")} rad/s`;
  }
  document.getElementById("sketch").style.opacity = check.ok ? 1 : 0.35;
  for (const [name, v] of Object.entries(check.sections || {})) drawSection(name, v);
}

function drawSection(name, v) {
  const svg = document.querySelector(`svg.section-svg[data-section="${CSS.escape(name)}"]`);
  const mu = document.querySelector(`span.mu[data-section="${CSS.escape(name)}"]`);
  if (!svg || !mu) return;
  svg.replaceChildren();
  if (v.error) { mu.textContent = v.error; return; }
  const pts = v.outline;
  const r = Math.max(...pts.map(([x, y]) => Math.max(Math.abs(x), Math.abs(y)))) || 1;
  const ns = "http://www.w3.org/2000/svg";
  svg.setAttribute("viewBox", `${-1.15 * r} ${-1.15 * r} ${2.3 * r} ${2.3 * r}`);
  const poly = document.createElementNS(ns, "polygon");
  poly.setAttribute("points", pts.map(([x, y]) => `${x},${-y}`).join(" "));  // zeta* up
  poly.setAttribute("fill", "#9ab"); poly.setAttribute("stroke", "#234"); poly.setAttribute("stroke-width", r / 40);
  svg.append(poly);
  for (const [x1, y1, x2, y2] of [[-1.1 * r, 0, 1.1 * r, 0], [0, -1.1 * r, 0, 1.1 * r]]) {
    const ln = document.createElementNS(ns, "line");
    Object.entries({ x1, y1, x2, y2, stroke: "#c33", "stroke-width": r / 80 }).forEach(([k, val]) => ln.setAttribute(k, val));
    svg.append(ln);
  }
  mu.textContent = `mu_W = ${v.anisotropy.toFixed(4)}` + (v.equivalent ? " (drawn: the rectangle of its moments)" : "")
    + `; I = ${v.i_min.toExponential(3)} .. ${v.i_max.toExponential(3)} m^4`;
}

function prefillKeys() {
  const secs = Object.entries((S.case && S.case.sections) || {});
  const aniso = secs.find(([, s]) => s && s.anisotropy !== undefined);
  for (const f of document.querySelectorAll('form.panel input[name="key"]')) {
    if (!f.value && aniso) f.value = `sections.${aniso[0]}.anisotropy`;
  }
}

async function downloadCase() {
  try {
    const text = await api("/api/toml", { case: S.case });
    const a = el("a", { href: URL.createObjectURL(new Blob([text], { type: "application/toml" })),
      download: `${(S.case.name || "case").replace(/[^A-Za-z0-9_.-]+/g, "-")}.toml` });
    document.body.append(a); a.click(); a.remove();
  } catch (err) { showError(err); }
}

async function upload(ev) {
  const file = ev.target.files[0];
  ev.target.value = "";
  if (!file) return;
  if (file.size > S.info.max_upload) {
    showError({ key: "", message: `upload: ${file.size} bytes, more than the ${S.info.max_upload / 1024} kB a case file may have` });
    return;
  }
  try {
    const out = await api("/api/upload", { text: await file.text() });
    S.lastCheck = null;
    setCase(out.case, out.check);
    markResultsStale();
  } catch (err) { showError(err); }
}

// ------------------------------------------------------------------ the analyses
function formParams(form) {
  const out = {};
  for (const i of form.querySelectorAll("[name]")) out[i.name] = i.type === "checkbox" ? i.checked : i.value;
  return out;
}

function setJobUi(running) {
  document.getElementById("cancel").disabled = !running;
  document.querySelectorAll("form.panel button[type=submit]").forEach((b) => { b.disabled = running; });
}

async function run(form) {
  const analysis = form.dataset.analysis;
  form.querySelectorAll(".field-error").forEach((e) => e.remove());
  const status = document.getElementById("job-status");
  try {
    const params = formParams(form);
    const job = await api("/api/jobs", { session: S.session, analysis, case: S.case, params });
    // what the result will be labelled with: its case, the analysis's settings, when it was asked for
    S.labels = S.labels || {};
    S.labels[job.id] = { caseName: S.case.name || "(unnamed case)", params, at: new Date(),
      case: structuredClone(S.case) };  // the case as run: what a Campbell result's mode shapes are asked of
    S.job = job; setJobUi(true); showJob(job);
    clearInterval(S.poll);
    S.poll = setInterval(pollJob, 150);
  } catch (err) {
    status.textContent = `refused: ${err.key ? err.key + ": " : ""}${err.message}`;
    status.dataset.state = "refused";
    const target = err.key && form.querySelector(`[name="${CSS.escape(err.key)}"]`);
    const span = el("span", { class: "field-error", "data-for": err.key || "", text:
      `${err.key ? err.key + ": " : ""}${err.message}` });
    if (target) { target.insertAdjacentElement("afterend", span); target.focus(); } else form.append(span);
  }
}

async function pollJob() {
  if (!S.job) return;
  try {
    const job = await api(`/api/jobs/${S.job.id}`);
    showJob(job);
    if (!["queued", "running"].includes(job.state)) { clearInterval(S.poll); setJobUi(false); }
  } catch (err) { clearInterval(S.poll); setJobUi(false); document.getElementById("job-status").textContent = err.message; }
}

function showJob(job) {
  const bar = document.getElementById("progress");
  bar.value = job.fraction;
  bar.dataset.state = job.state;
  document.getElementById("progress-text").textContent = `${Math.round(100 * job.fraction)} %` +
    (job.total ? ` (${job.done}/${job.total})` : "") +
    (job.note && ["queued", "running"].includes(job.state) ? ` - ${job.note}` : "");  // a first compilation
  const status = document.getElementById("job-status");
  status.dataset.state = job.state;
  status.textContent = `${job.analysis}: ${job.state}` + (job.state === "done" ? ` in ${job.elapsed.toFixed(2)} s` : "")
    + (job.error ? ` - ${job.error.key ? job.error.key + ": " : ""}${job.error.message}` : "");
  if (job.state === "error") {
    const form = document.querySelector(`form.panel[data-analysis="${job.analysis}"]`);
    form.querySelectorAll(".field-error").forEach((e) => e.remove());
    const target = job.error.key && form.querySelector(`[name="${CSS.escape(job.error.key)}"]`);
    const span = el("span", { class: "field-error", "data-for": job.error.key, text:
      `${job.error.key ? job.error.key + ": " : ""}${job.error.message}` });
    if (target) target.insertAdjacentElement("afterend", span); else form.append(span);
  }
  if (job.state === "done" && job.view) { showResult(job); remember(job); }
}

// ------------------------------------------------------------------ the runs remembered
// every finished run since the page was opened: shown again, downloaded, or overlaid on the one on screen
function remember(job) {
  S.history = S.history || [];
  if (!S.history.some((h) => h.id === job.id)) S.history.push(job);
  renderHistory();
}

function renderHistory() {
  const list = document.getElementById("history-list");
  const shownId = (document.querySelector("#results .result") || { dataset: {} }).dataset.job;
  const shown = S.history.find((h) => h.id === shownId);
  list.replaceChildren(...S.history.map((job) => {
    const li = el("li", { "data-job": job.id, class: job.id === shownId ? "current" : "" },
      resultLabel(job).textContent);
    li.append(el("button", { class: "show", text: "show", onclick: () => { showResult(job); renderHistory(); } }));
    if (shown && job.id !== shownId && job.analysis === shown.analysis && Object.keys(job.view.figures).length) {
      li.append(el("button", { class: "overlay", text: "overlay", onclick: () => overlay(job) }));
    }
    for (const part of job.downloads) {
      li.append(el("a", { href: `/api/jobs/${job.id}/${part}.nc?session=${S.session}`, download:
        `${job.analysis}-${part}.nc`, text: ` ${part}.nc` }));
    }
    return li;
  }));
  document.getElementById("history").hidden = !S.history.length;
}

// an earlier run's curves drawn into the plots on screen (same analysis), dotted and named by their case
function overlay(job) {
  const lab = (S.labels || {})[job.id] || { caseName: "?", at: new Date() };
  const tag = `${lab.caseName} ${lab.at.toLocaleTimeString()}`;
  for (const [name, fig] of Object.entries(job.view.figures)) {
    const div = document.getElementById(`plot-${job.analysis}-${name}`);
    if (!div) continue;
    const traces = fig.data.filter((t) => t.type === undefined || t.type === "scatter").map((t) => ({
      ...t, name: `${t.name || ""} [${tag}]`, line: { ...(t.line || {}), dash: "dot" }, legendgroup: `overlay-${job.id}`,
      meta: { overlay: job.id } }));
    Plotly.addTraces(div, traces);
  }
  const box = document.querySelector("#results .result");
  box.append(el("p", { class: "overlaid", "data-job": job.id, text: `overlaid (dotted): ${resultLabel(job).textContent}` }));
}

const SUMMARY = {
  modal: (s) => el("div", {}, el("p", { text: `${s.frame} frame; ${s.stable ? "stable" : "UNSTABLE: max Re(lambda) = " + s.max_growth.toPrecision(4) + " 1/s"}` }),
    valuesTable(["mode", "Re(lambda) [1/s]", "Im(lambda) [rad/s]", "whirl", "fixed-frame [rad/s]"],
      s.rows.map((r) => [r.mode, r.re.toPrecision(6), r.im.toPrecision(6), r.whirl, r.fixed.toPrecision(6)]))),
  campbell: (s) => el("p", { text: `${s.speeds} speeds, ${s.frame} frame, omega_1 = ${s.omega1.toFixed(3)} rad/s` }),
  stability: (s) => el("div", {}, el("p", { text: `natural frequencies at rest [rad/s]: ${s.natural_frequencies.map((w) => w.toFixed(2)).join(", ")} (${s.method})` }),
    el("ul", { id: "unstable-intervals" }, ...(s.unstable.length ? s.unstable.map(([a, b, x, y]) =>
      el("li", { class: "interval", "data-from": a, "data-to": b,
        text: `unstable ${a.toPrecision(6)} .. ${b.toPrecision(6)} rad/s (${x.toFixed(4)} .. ${y.toFixed(4)} omega_1)` }))
      : [el("li", { text: `stable in [${s.range[0]}, ${s.range[1]}] rad/s` })]))),
  chart: (s) => el("p", { text: `${s.values} x ${s.speeds} chart (${s.method}): ${s.unstable_points} unstable points` }),
  floquet: (s) => el("div", {}, el("p", { text: `spectral radius ${s.spectral_radius.toFixed(9)}: ${s.classification}; T = ${s.period.toPrecision(6)} s, ${s.steps} steps per period, ${s.frame} frame` }),
    valuesTable(["k", "Re(mu)", "Im(mu)", "|mu|", "Re(lambda) [1/s]", "Im(lambda) [rad/s]"],
      s.rows.map((r) => [r.k, r.re.toFixed(9), r.im.toFixed(9), r.abs.toFixed(9), r.lre.toPrecision(6), r.lim.toPrecision(6)])),
    dominantLine(s)),
  simulation: (s) => el("p", { text: `${s.mode}: ${s.status} at t = ${s.end_time.toPrecision(4)} s, speed ${s.end_speed.toPrecision(5)} rad/s; peak radial amplitude ${s.peak_amplitude.map((a) => a.toPrecision(4)).join(", ")} m` }),
  response: (s) => (s.kind === "speed" ? responseAtSpeed(s) : responseSweep(s)),
};
SUMMARY["floquet-chart"] = SUMMARY.chart;
SUMMARY.hill = (s) => el("div", {}, el("p", { class: "truncation", "data-truncation": s.truncation,
  text: `spectral radius ${s.spectral_radius.toFixed(9)}: ${s.classification}; T = ${s.period.toPrecision(6)} s; harmonics -${s.truncation}..${s.truncation}` +
    (s.truncation_change === null ? "" : ` (change of the exponents from the truncation before: ${s.truncation_change.toExponential(1)} 1/s)`) + `, ${s.frame} frame` }),
  valuesTable(["k", "Re(mu)", "Im(mu)", "|mu|", "Re(lambda) [1/s]", "Im(lambda) [rad/s]"],
    s.rows.map((r) => [r.k, r.re.toFixed(9), r.im.toFixed(9), r.abs.toFixed(9), r.lre.toPrecision(6), r.lim.toPrecision(6)])),
  dominantLine(s));

// a Floquet or Hill result's dominant multiplier: its solution is drawn below as a mode shape, with its whirl
function dominantLine(s) {
  const d = s.dominant;
  if (!d) return el("p", { class: "dominant", text: "no shape of the dominant multiplier (a reduction's left-out mode, an estimate)" });
  return el("p", { class: "dominant", "data-whirl": d.whirl || "none", text: `dominant multiplier ${d.re.toFixed(6)} ${d.im < 0 ? "-" : "+"} ${Math.abs(d.im).toFixed(6)}i (|mu| = ${d.abs.toFixed(9)}): ` +
    (d.whirl ? `${d.whirl} whirl` : "no whirl (the solution does not turn)") + ` (${s.frame} frame); its shape at phase 0 is drawn below` +
    (s.classification === "metastable" ? " (every multiplier is on the unit circle: round-off picks this one)" : "") });
}

// the steady state at one speed: the harmonics of every disk (as `anisorotor response --speed`), or none
function responseAtSpeed(s) {
  const rho = `spectral radius ${s.spectral_radius.toPrecision(6)}`;
  if (!s.stable) {
    return el("p", { id: "response-unstable", class: "unstable",
      text: `speed ${s.speed} rad/s: UNSTABLE (${rho}): the motion grows, there is no steady state` });
  }
  const conv = s.convergence === null ? "" : ` (change from H/2: ${s.convergence.toExponential(1)})`;
  const out = el("div", {}, el("p", { text: `speed ${s.speed} rad/s: stable (${rho}); harmonic balance with H = ${s.harmonics}${conv}` }));
  for (const d of s.disks) {
    out.append(el("p", { text: `disk at node ${d.node}: peak radial amplitude ${d.peak.toPrecision(6)} m` }));
    const t = valuesTable(["order", "z amplitude [m]", "z phase [rad]", "y amplitude [m]", "y phase [rad]"],
      d.harmonics.map((h) => [h.order, h.z[0].toExponential(6), h.z[1].toFixed(6), h.y[0].toExponential(6), h.y[1].toFixed(6)]));
    t.id = `harmonics-node-${d.node}`;
    out.append(t);
  }
  return out;
}

// a sweep: the unstable speeds (no steady state there) and each disk's largest peak
function responseSweep(s) {
  return el("div", {}, el("p", { text: `${s.speeds} speeds from ${s.range[0]} to ${s.range[1]} rad/s, ${s.unstable_speeds} unstable (no steady state there)` }),
    el("ul", { id: "response-unstable" }, ...s.unstable.map(([a, b]) => el("li", { class: "interval", "data-from": a, "data-to": b,
      text: `unstable ${a === b ? "at " + a.toPrecision(6) : a.toPrecision(6) + " .. " + b.toPrecision(6)} rad/s: no steady state` }))),
    el("ul", { id: "response-peaks" }, ...s.peaks.map((p) => el("li", { text: p.peak === null
      ? `disk at node ${p.node}: unstable at every speed` : `disk at node ${p.node}: largest peak radial amplitude ${p.peak.toPrecision(4)} m at ${p.speed.toPrecision(5)} rad/s` }))),
    s.json_sent ? null : el("p", { text: "the sweep is too long for its JSON on the page: download it (response.nc, response.csv)" }));
}

function valuesTable(head, rows) {
  return el("table", { class: "values" }, el("tr", {}, ...head.map((h) => el("th", { text: h }))),
    ...rows.map((r) => el("tr", {}, ...r.map((c) => el("td", { text: String(c) })))));
}

// the line that says which case and settings a result belongs to, and when it was run
function resultLabel(job) {
  const lab = (S.labels || {})[job.id] || { caseName: "?", params: {}, at: new Date() };
  const settings = Object.entries(lab.params).filter(([, v]) => v !== "" && v !== false)
    .map(([k, v]) => (v === true ? k : `${k} ${v}`)).join(", ");
  return el("p", { class: "result-label", "data-case": lab.caseName,
    text: `case ${lab.caseName} · ${job.analysis}${settings ? " · " + settings : ""} · ${lab.at.toLocaleTimeString()}` });
}

// another case opened: a result on screen says it belongs to the case before
function markResultsStale() {
  for (const box of document.querySelectorAll("#results .result")) {
    if (box.querySelector(".stale")) continue;
    const was = box.querySelector(".result-label");
    box.prepend(el("p", { class: "stale", text: `not the case now open: this result is of case ${was ? was.dataset.case : "?"}` }));
  }
}

function showResult(job) {
  const box = el("div", { id: `result-${job.analysis}`, class: "result", "data-job": job.id });
  box.append(el("h3", { text: job.analysis }), resultLabel(job), SUMMARY[job.analysis](job.view.summary));
  const links = el("p", { class: "downloads" }, "download: ");
  for (const part of job.downloads) {
    for (const fmt of ["nc", "csv", "png", "svg"]) {
      links.append(el("a", { href: `/api/jobs/${job.id}/${part}.${fmt}?session=${S.session}`,
        download: `${job.analysis}-${part}.${fmt}`, text: `${part}.${fmt}` }));
    }
  }
  box.append(links);
  if (job.view.json) box.append(el("details", {}, el("summary", { text: "as JSON (anisorotor ... --json)" }),
    el("pre", { class: "json", id: `json-${job.analysis}`, text: JSON.stringify(job.view.json, null, 2) })));
  const results = document.getElementById("results");
  results.replaceChildren(box);
  for (const [name, fig] of Object.entries(job.view.figures)) {
    const div = el("div", { class: "plot", id: `plot-${job.analysis}-${name}` });
    if (name === "shape3d") {  // a mode shape: the modal tab's modes, or a Floquet or Hill dominant multiplier's
      const dominant = job.view.summary.dominant;
      Object.assign(div.dataset, { testid: "mode-shape", shape: dominant ? "dominant-multiplier" : "modes" });
      if (dominant) div.dataset.whirl = dominant.whirl || "none";
    }
    box.append(div);
    Plotly.newPlot(div, fig.data, fig.layout, { responsive: true, displaylogo: false });
  }
  if (job.view.shape) campbellShapes(job, box);
}

// a Campbell result: the shape of a chosen mode at a chosen speed of the diagram, both planes, with its whirl: the
// modal analysis there (the modal tab's, /api/shape), of the case as it was run, in the diagram's frame; chosen
// with the slider and the menu, or by a click on a curve (its speed, and its mode's number there)
function campbellShapes(job, box) {
  const sh = job.view.shape;
  const lab = (S.labels || {})[job.id];
  const slider = el("input", { type: "range", name: "shape-speed", "data-testid": "shape-speed", min: 0,
    max: sh.speeds.length - 1, step: 1, value: Math.floor((sh.speeds.length - 1) / 2) });
  const speedText = el("span", { class: "shape-speed-value" });
  const mode = el("select", { name: "shape-mode", "data-testid": "shape-mode" },
    ...Array.from({ length: sh.modes }, (_, k) => el("option", { value: String(k + 1), text: `mode ${k + 1}` })));
  const status = el("p", { class: "shape-status" });
  const plot = el("div", { class: "plot", id: "plot-campbell-shape3d", "data-testid": "mode-shape", "data-shape": "campbell" });
  box.append(el("fieldset", { class: "shape-chooser", id: "campbell-shape" },
    el("legend", { text: "Mode shape at a speed of the diagram (click a curve, or choose)" }),
    el("label", {}, "speed ", slider, speedText), el("label", {}, " mode ", mode, " (numbered as the modal table at that speed)"),
    status, plot));
  const diagram = document.getElementById("plot-campbell-campbell");
  let asked = 0, timer = null;
  const draw = async () => {
    const speed = sh.speeds[Number(slider.value)], n = ++asked;
    status.textContent = `computing the modes at ${speed} rad/s...`;
    try {
      const out = await api("/api/shape", { session: S.session, case: lab ? lab.case : S.case,
        params: { speed, mode: mode.value, frame: sh.frame } });
      if (n !== asked) return;  // a later choice is on its way
      status.textContent = `mode ${out.mode} of ${out.modes} at ${out.speed} rad/s: Im(lambda) = ${out.im.toPrecision(6)} rad/s, ` +
        `Re(lambda) = ${out.re.toPrecision(4)} 1/s, ${out.whirl} whirl, fixed-frame ${out.fixed.toPrecision(6)} rad/s (${out.frame} frame)`;
      Plotly.react(plot, out.figure.data, out.figure.layout, { responsive: true, displaylogo: false });
      Object.assign(plot.dataset, { speed: out.speed, mode: out.mode, whirl: out.whirl, drawn: `${out.speed}:${out.mode}` });
      Plotly.relayout(diagram, { shapes: [{ type: "line", xref: "x", yref: "paper", x0: out.speed, x1: out.speed, y0: 0, y1: 1,
        line: { color: "#444", dash: "dash", width: 1 } }] });
    } catch (err) {
      if (n === asked) status.textContent = `refused: ${err.key ? err.key + ": " : ""}${err.message}`;
    }
  };
  const soon = () => { speedText.textContent = ` ${sh.speeds[Number(slider.value)]} rad/s`; clearTimeout(timer); timer = setTimeout(draw, 120); };
  slider.addEventListener("input", soon);
  mode.addEventListener("change", soon);
  diagram.on("plotly_click", (ev) => {
    const p = ev.points && ev.points[0];
    if (!p || (p.data.meta && p.data.meta.overlay) || p.data.name === "Omega") return;  // an overlaid run's, or the line
    slider.value = String(p.pointIndex);
    if (p.customdata !== undefined) mode.value = String(p.customdata);
    soon();
  });
  soon();
}

async function cancel() {
  if (!S.job) return;
  try { showJob(await api(`/api/jobs/${S.job.id}/cancel`, {})); } catch (err) { /* finished meanwhile */ }
}

// ------------------------------------------------------------------ start
async function start() {
  S.info = await api("/api/info");
  document.getElementById("version").textContent = `version ${S.info.version}`;
  const sel = document.getElementById("builtin");
  for (const [name, desc] of Object.entries(S.info.cases)) sel.append(el("option", { value: name, text: name, title: desc }));
  document.getElementById("open").onclick = async () => {
    try { S.lastCheck = null; setCase((await api(`/api/cases/${encodeURIComponent(sel.value)}`)).case); markResultsStale(); }
    catch (err) { showError(err); }
  };
  document.getElementById("empty").onclick = () => { S.lastCheck = null; setCase(structuredClone(S.info.empty)); markResultsStale(); };
  document.getElementById("upload").addEventListener("change", upload);
  document.getElementById("download").onclick = downloadCase;
  document.getElementById("cancel").onclick = cancel;
  for (const b of document.querySelectorAll("#tabs button[data-tab]")) {
    b.onclick = () => {
      document.querySelectorAll("#tabs button").forEach((x) => x.classList.toggle("active", x === b));
      document.querySelectorAll("form.panel").forEach((f) => { f.hidden = f.dataset.analysis !== b.dataset.tab; });
    };
  }
  for (const f of document.querySelectorAll("form.panel")) f.addEventListener("submit", (e) => { e.preventDefault(); run(f); });
  const saved = sessionStorage.getItem("anisorotor-case");
  if (saved) setCase(JSON.parse(saved));
  document.body.dataset.ready = "true";
}

start();
