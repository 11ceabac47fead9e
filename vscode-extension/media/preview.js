// The preview pane: shows each frame the extension posts, keeps the last
// picture while the text is broken (problems listed under it), and turns
// the controls' changes into messages for the extension.
(function () {
  const vscode = acquireVsCodeApi();
  const frame = document.getElementById("frame");
  const problems = document.getElementById("problems");
  const parameters = document.getElementById("parameters");
  const play = document.getElementById("play");
  const time = document.getElementById("time");
  const timeText = document.getElementById("timeText");
  let playing = true;
  let shownKeys = "";

  function isColour(p) {
    return (p.type === "clampf3" || p.type === "clampf4") && p.value.length >= 3;
  }

  function hex(v) {
    return "#" + v.slice(0, 3).map((x) => Math.round(Math.min(1, Math.max(0, x)) * 255).toString(16).padStart(2, "0")).join("");
  }

  function send(p, value) {
    vscode.postMessage({ type: "setParameter", object: p.object, name: p.name, value });
  }

  /** One row per parameter: a slider, a colour picker or number fields. */
  function control(p) {
    const row = document.createElement("div");
    row.className = "row";
    const label = document.createElement("label");
    label.textContent = `${p.object}.${p.name}`;
    const kind = document.createElement("span");
    kind.className = "kind";
    kind.textContent = `${p.type} · ${p.frequency}`;
    row.append(label, kind);
    if (p.value.length === 1) {
      const slider = document.createElement("input");
      slider.type = "range";
      slider.min = String(p.range[0]);
      slider.max = String(p.range[1]);
      slider.step = String((p.range[1] - p.range[0]) / 1000);
      slider.value = String(p.value[0]);
      slider.dataset.object = p.object;
      slider.dataset.name = p.name;
      slider.setAttribute("aria-label", p.name);
      const out = document.createElement("span");
      out.textContent = p.value[0].toFixed(3);
      slider.addEventListener("input", () => {
        out.textContent = Number(slider.value).toFixed(3);
        send(p, [Number(slider.value)]);
      });
      row.append(slider, out);
    } else if (isColour(p)) {
      const colour = document.createElement("input");
      colour.type = "color";
      colour.value = hex(p.value);
      colour.dataset.object = p.object;
      colour.dataset.name = p.name;
      colour.setAttribute("aria-label", p.name);
      colour.addEventListener("input", () => {
        const c = [1, 3, 5].map((i) => parseInt(colour.value.slice(i, i + 2), 16) / 255);
        send(p, p.value.length === 4 ? [...c, p.value[3]] : c);
      });
      row.append(colour);
    } else {
      const fields = p.value.map((x, i) => {
        const f = document.createElement("input");
        f.type = "number";
        f.step = "0.01";
        f.value = String(x);
        f.dataset.object = p.object;
        f.dataset.name = `${p.name}[${i}]`;
        f.addEventListener("change", () => send(p, fields.map((g) => Number(g.value))));
        return f;
      });
      row.append(...fields);
    }
    return row;
  }

  function show(m) {
    if (m.png) {
      frame.src = "data:image/png;base64," + m.png;
      frame.width = m.width;
      frame.height = m.height;
      frame.classList.remove("stale");
    } else {
      // The text is broken: the last good picture stays, dimmed.
      frame.classList.add("stale");
    }
    problems.textContent = (m.problems || []).join("\n");
    if (typeof m.time === "number") {
      time.value = String(m.time % Number(time.max));
      timeText.textContent = m.time.toFixed(2) + " s";
    }
    const params = m.parameters || [];
    const keys = params.map((p) => `${p.object}.${p.name}:${p.type}`).join(",");
    if (m.png && keys !== shownKeys) {
      shownKeys = keys;
      parameters.replaceChildren(...params.map(control));
    }
  }

  window.addEventListener("message", (e) => {
    if (e.data && e.data.type === "frame") show(e.data);
  });
  play.addEventListener("click", () => {
    playing = !playing;
    play.textContent = playing ? "pause" : "play";
    vscode.postMessage({ type: playing ? "play" : "pause" });
  });
  time.addEventListener("input", () => {
    vscode.postMessage({ type: "time", time: Number(time.value) });
  });
  vscode.postMessage({ type: "ready" });
})();
