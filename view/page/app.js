// The live view: one EventSource; each event carries the whole state.
"use strict";
const $ = (id) => document.getElementById(id);
let shownFrame = 0;

function text(tag, content, className) {
  const el = document.createElement(tag);
  el.textContent = content;
  if (className) el.className = className;
  return el;
}

function showTree(rows) {
  const list = $("tree");
  list.replaceChildren(...rows.map((row) => {
    const shown = row.kind === "action" ? `[${row.label}]` : row.kind === "condition" ? `(${row.label})` : row.label;
    const li = text("li", shown, `kind-${row.kind}` + (row.status ? ` status-${row.status}` : ""));
    li.style.marginLeft = `${row.depth * 1.1}em`;
    li.dataset.id = row.id;
    li.dataset.status = row.status || "";
    return li;
  }));
}

function showLegend(legend) {
  $("legend-symbols").replaceChildren(...legend.symbols.map((s) => text("li", `${s.symbol}  ${s.meaning}`)));
  $("legend-colours").replaceChildren(...legend.colours.map((c) => {
    const li = text("li", c.meaning);
    const swatch = text("span", "", "swatch");
    swatch.style.background = c.colour;
    li.prepend(swatch);
    li.dataset.status = c.status;
    return li;
  }));
}

function show(state) {
  document.body.dataset.version = state.version;
  $("title").textContent = `BTUF — ${state.title}`;
  showTree(state.rows);
  showLegend(state.legend);
  const outcome = $("outcome");
  outcome.textContent = state.outcome ? `(${state.outcome})` : "";
  outcome.className = state.outcome ? `outcome-${state.outcome}` : "";
  const failure = $("failure");
  failure.hidden = !state.failure;
  failure.textContent = state.failure ? `${state.failure.step} failed: ${state.failure.reason}` : "";
  if (state.failure) {
    const li = document.querySelector(`#tree li[data-id="${CSS.escape(state.failure.node)}"]`);
    if (li) li.append(text("span", ` — ${state.failure.reason}`, "reason"));
  }
  $("dialogue").replaceChildren(...state.dialogue.map((d) => text("li", d.text, `who-${d.who}`)));
  $("dialogue").scrollTop = $("dialogue").scrollHeight;
  if (state.frame && state.frame !== shownFrame) {
    shownFrame = state.frame;
    $("camera").src = `camera.png?n=${state.frame}`;
    $("camera").hidden = false;
    $("no-camera").hidden = true;
  }
}

const events = new EventSource("events");
events.addEventListener("state", (e) => show(JSON.parse(e.data)));
events.onopen = () => { $("connection").textContent = "live"; $("connection").className = "online"; };
events.onerror = () => { $("connection").textContent = "reconnecting…"; $("connection").className = "offline"; };
