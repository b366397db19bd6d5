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

// Each event carries the whole state; the page redraws only what changed in it, so a run's
// twenty status events a second touch a few class names, not the whole list.
let shownShape = "";
let shownLegend = "";
let shownFailure = "";

function showTree(rows) {
  const list = $("tree");
  const shape = JSON.stringify(rows.map((row) => [row.id, row.depth, row.kind, row.label]));
  if (shape !== shownShape) {
    shownShape = shape;
    shownFailure = "";
    list.replaceChildren(...rows.map((row) => {
      const shown = row.kind === "action" ? `[${row.label}]` : row.kind === "condition" ? `(${row.label})` : row.label;
      const li = text("li", shown);
      li.style.marginLeft = `${row.depth * 1.1}em`;
      li.dataset.id = row.id;
      return li;
    }));
  }
  rows.forEach((row, index) => {
    const li = list.children[index];
    const className = `kind-${row.kind}` + (row.status ? ` status-${row.status}` : "");
    if (li.className !== className) li.className = className;
    if (li.dataset.status !== (row.status || "")) li.dataset.status = row.status || "";
  });
}

function showFailure(failure) {
  const key = failure ? JSON.stringify(failure) : "";
  if (key === shownFailure) return;
  shownFailure = key;
  const box = $("failure");
  box.hidden = !failure;
  box.textContent = failure ? `${failure.step} failed: ${failure.reason}` : "";
  for (const old of document.querySelectorAll("#tree .reason")) old.remove();
  if (failure) {
    const li = document.querySelector(`#tree li[data-id="${CSS.escape(failure.node)}"]`);
    if (li) li.append(text("span", ` — ${failure.reason}`, "reason"));
  }
}

function showDialogue(lines) {
  const list = $("dialogue");
  const same = list.children.length <= lines.length && [...list.children].every((li, i) => li.textContent === lines[i].text);
  if (!same) list.replaceChildren();
  for (const d of lines.slice(list.children.length)) list.append(text("li", d.text, `who-${d.who}`));
  list.scrollTop = list.scrollHeight;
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
  const legend = JSON.stringify(state.legend);
  if (legend !== shownLegend) { shownLegend = legend; showLegend(state.legend); }
  const outcome = $("outcome");
  outcome.textContent = state.outcome ? `(${state.outcome})` : "";
  outcome.className = state.outcome ? `outcome-${state.outcome}` : "";
  showFailure(state.failure);
  showDialogue(state.dialogue);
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
