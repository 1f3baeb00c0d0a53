// Draws one frame of GET /v1/jobs/{id}/frames/{k} on a canvas: discs to scale in the
// periodic cell (periodic images across the edges, shifted by the Lees-Edwards offset
// across the top and bottom), coloured by blocked/rotating or by |omega|, contact normal
// forces as lines whose width follows |f_n|. Only geometry for drawing is computed here.

const BLOCKED = "#d62728", ROTATING = "#6baed6", WALL = "#9e9e9e";

function rampColor(t) {  // 0 -> dark blue, 1 -> yellow
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const x = Math.max(0, Math.min(1, t)) * (stops.length - 1);
  const k = Math.min(Math.floor(x), stops.length - 2), f = x - k;
  const c = stops[k].map((v, i) => Math.round(v + f * (stops[k + 1][i] - v)));
  return `rgb(${c[0]}, ${c[1]}, ${c[2]})`;
}

export function drawPacking(canvas, frame, { colorBy = "blocked", showContacts = true } = {}) {
  const ctx = canvas.getContext("2d");
  const [lx, height] = frame.box.edges;
  const walls = frame.box.boundary === "walls";
  const radii = frame.radius;
  const rmax = radii.reduce((a, r) => Math.max(a, r), 0);
  const y0 = walls ? frame.box.bottom_y - rmax : 0;
  const y1 = walls ? frame.box.top_y + rmax : height;
  const pad = 12;
  const scale = Math.min((canvas.width - 2 * pad) / lx, (canvas.height - 2 * pad) / (y1 - y0));
  const ox = (canvas.width - lx * scale) / 2;
  const oy = (canvas.height + (y1 - y0) * scale) / 2;
  const X = (x) => ox + x * scale;
  const Y = (y) => oy - (y - y0) * scale;
  const offset = frame.lees_edwards_offset || 0;

  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.save();
  ctx.beginPath();
  ctx.rect(X(0), Y(y1), lx * scale, (y1 - y0) * scale);
  ctx.clip();
  ctx.fillStyle = "#f7f7f2";
  ctx.fillRect(X(0), Y(y1), lx * scale, (y1 - y0) * scale);

  // The colour scale ends at the 90th percentile of |omega|: a few fast spinners would
  // otherwise leave every other disc at the dark end.
  const spins = frame.angular_velocity.filter((_, i) => frame.kind[i] === 0).map(Math.abs).sort((a, b) => a - b);
  const omegaMax = spins[Math.floor(0.9 * (spins.length - 1))] || spins[spins.length - 1] || 1;
  const colorOf = (i) => {
    if (frame.kind[i] !== 0) return WALL;
    if (colorBy === "omega") return rampColor(Math.abs(frame.angular_velocity[i]) / omegaMax);
    return frame.blocked && frame.blocked[i] ? BLOCKED : ROTATING;
  };
  // Images: across x always; across y for periodic cells (shifted by the offset).
  const images = walls ? [[0, 0]] : [[0, 0], [offset, height], [-offset, -height]];
  frame.position.forEach(([x, y], i) => {
    const r = radii[i];
    ctx.fillStyle = colorOf(i);
    for (const [sx, sy] of images) {
      for (const kx of [-1, 0, 1]) {
        const cx = x + sx + kx * lx, cy = y + sy;
        if (cx + r < 0 || cx - r > lx || cy + r < y0 || cy - r > y1) continue;
        ctx.beginPath();
        ctx.arc(X(cx), Y(cy), r * scale, 0, 2 * Math.PI);
        ctx.fill();
      }
    }
  });

  if (showContacts && frame.contacts) {
    const fn = frame.contacts.normal_force;
    const fmax = fn.reduce((a, f) => Math.max(a, f), 0) || 1;
    ctx.strokeStyle = "rgba(20, 20, 20, 0.85)";
    ctx.lineCap = "round";
    frame.contacts.pair.forEach(([i, j], k) => {
      const [xi, yi] = frame.position[i];
      let [xj, yj] = frame.position[j];
      // The image of j nearest to i (through the sheared top/bottom when periodic).
      if (!walls && Math.abs(yj - yi) > height / 2) {
        const s = yj > yi ? -1 : 1;
        yj += s * height;
        xj += s * offset;
      }
      xj -= lx * Math.round((xj - xi) / lx);
      ctx.lineWidth = Math.max(0.5, 4 * fn[k] / fmax);
      // A contact across an edge is drawn at both ends of the cell (the clip trims it).
      const shifts = [[0, 0]];
      if (Math.min(xi, xj) < 0) shifts.push([lx, 0]);
      if (Math.max(xi, xj) > lx) shifts.push([-lx, 0]);
      if (!walls && yj > height) shifts.push([-offset, -height]);
      if (!walls && yj < 0) shifts.push([offset, height]);
      for (const [sx, sy] of shifts) {
        ctx.beginPath();
        ctx.moveTo(X(xi + sx), Y(yi + sy));
        ctx.lineTo(X(xj + sx), Y(yj + sy));
        ctx.stroke();
      }
    });
  }
  ctx.restore();

  // The cell, and where the Lees-Edwards image row starts along its top edge.
  ctx.strokeStyle = "#333";
  ctx.lineWidth = 1.5;
  ctx.strokeRect(X(0), Y(y1), lx * scale, (y1 - y0) * scale);
  if (frame.lees_edwards_offset != null) {
    ctx.strokeStyle = "#e6550d";
    ctx.lineWidth = 3;
    ctx.beginPath();
    ctx.moveTo(X(offset), Y(y1) - 8);
    ctx.lineTo(X(offset), Y(y1) + 8);
    ctx.stroke();
  }
}
